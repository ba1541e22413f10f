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
        if ![bounds.0, bounds.1, bounds.2, bounds.3]
            .iter()
            .all(|b| b.is_finite())
        {
            return Err(MeshError::NonFiniteBounds {
                u_min: bounds.0,
                v_min: bounds.1,
                u_max: bounds.2,
                v_max: bounds.3,
            });
        }
        // Half extents and half sums: finite for any finite bounds (a full extent of
        // −1e308…1e308 overflows to ∞ and made the scale 0, the mesh a dot).
        let (half_du, half_dv) = (
            0.5 * bounds.2 - 0.5 * bounds.0,
            0.5 * bounds.3 - 0.5 * bounds.1,
        );
        let half_avail = (
            0.5 * w * (1.0 - 2.0 * margin),
            0.5 * h * (1.0 - 2.0 * margin),
        );
        let scale = match (half_du > 0.0, half_dv > 0.0) {
            (true, true) => (half_avail.0 / half_du).min(half_avail.1 / half_dv),
            (true, false) => half_avail.0 / half_du,
            (false, true) => half_avail.1 / half_dv,
            (false, false) => 1.0,
        };
        let (cu, cv) = (
            0.5 * bounds.0 + 0.5 * bounds.2,
            0.5 * bounds.1 + 0.5 * bounds.3,
        );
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_near_the_largest_double_still_fill_the_viewport() {
        // u from −1e308 to 1e308: the extent overflowed to ∞ and the scale became 0 (a dot)
        let f = Fit::new((-1e308, -1.0, 1e308, 1.0), 1000, 1000, 0.05).unwrap();
        let (x0, _) = f.apply(-1e308, 0.0);
        let (x1, _) = f.apply(1e308, 0.0);
        assert!(
            (x0 - 50.0).abs() < 1e-6 && (x1 - 950.0).abs() < 1e-6,
            "{x0} {x1}"
        );
        // the ordinary case is unchanged
        let g = Fit::new((0.0, 0.0, 2.0, 1.0), 100, 100, 0.0).unwrap();
        assert_eq!((g.scale, g.offset_x, g.offset_y), (50.0, 0.0, 25.0));
    }

    #[test]
    fn non_finite_bounds_are_an_error() {
        for b in [(0.0, 0.0, f64::INFINITY, 1.0), (f64::NAN, 0.0, 1.0, 1.0)] {
            assert!(matches!(
                Fit::new(b, 100, 100, 0.05),
                Err(MeshError::NonFiniteBounds { .. })
            ));
        }
    }
}
