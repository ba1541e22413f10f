//! Fitting view coordinates to a pixel viewport, for drawing only (the CSV output and the
//! hidden-line computation stay in view coordinates, [`crate::view`]).

use crate::error::MeshError;

/// Fraction of the viewport left free on each side of the fitted mesh.
pub const DEFAULT_MARGIN: f64 = 0.05;

/// A uniform scale plus offset from view (u, v) to pixels (origin lower-left, y up), keeping the
/// aspect ratio and centring the bounds in the viewport.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// Pixels per view unit.
    pub scale: f64,
    /// Pixel x of u = 0.
    pub offset_x: f64,
    /// Pixel y of v = 0.
    pub offset_y: f64,
}

impl Fit {
    /// Fit `bounds = (u_min, v_min, u_max, v_max)` into `width × height` pixels with `margin`
    /// (fraction of each side) around.
    pub fn new(
        bounds: (f64, f64, f64, f64),
        width: u32,
        height: u32,
        margin: f64,
    ) -> Result<Self, MeshError> {
        if width == 0 || height == 0 {
            return Err(MeshError::EmptyViewport { width, height });
        }
        let (w, h) = (f64::from(width), f64::from(height));
        let (du, dv) = (bounds.2 - bounds.0, bounds.3 - bounds.1);
        let avail = (w * (1.0 - 2.0 * margin), h * (1.0 - 2.0 * margin));
        let scale = match (du > 0.0, dv > 0.0) {
            (true, true) => (avail.0 / du).min(avail.1 / dv),
            (true, false) => avail.0 / du,
            (false, true) => avail.1 / dv,
            (false, false) => 1.0,
        };
        let (cu, cv) = (0.5 * (bounds.0 + bounds.2), 0.5 * (bounds.1 + bounds.3));
        Ok(Self {
            scale,
            offset_x: 0.5 * w - cu * scale,
            offset_y: 0.5 * h - cv * scale,
        })
    }

    /// Pixel position of view point (u, v).
    pub fn apply(&self, u: f64, v: f64) -> (f64, f64) {
        (
            self.offset_x + u * self.scale,
            self.offset_y + v * self.scale,
        )
    }
}
