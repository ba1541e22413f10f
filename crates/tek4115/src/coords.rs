//! Terminal space ↔ pixel space (`docs/tek4100-protocol.md` §3, open question Q1).
//!
//! Vectors, panels and text are addressed in 12-bit terminal space; SET WINDOW picks the
//! terminal-space rectangle that fills the 1280×1024 screen. The 4115B's power-up window is not
//! documented in any public source (Q1). **Our choice, kept here and nowhere else:** the default
//! window is `(0, 0)–(4095, 3276)`, i.e. 4096 × 3277 units, the 12-bit width at the screen's 5:4
//! aspect (3.2 units per pixel on both axes, to within 0.01 %). Streams we write set this window
//! explicitly, so they do not depend on the choice; only foreign streams (gnuplot, which plots
//! into 4096 × 3131) do.

use crate::Xy;
use scene::{TEK4115_HEIGHT, TEK4115_WIDTH};

/// A terminal-space window: the inclusive rectangle of SET WINDOW (`ESC R W`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Window {
    /// Lower-left corner in terminal space.
    pub lower_left: Xy,
    /// Upper-right corner in terminal space (inclusive).
    pub upper_right: Xy,
}

/// The window assumed at power-up and set by every stream tunnelvis writes (see module docs).
pub const DEFAULT_WINDOW: Window = Window {
    lower_left: Xy { x: 0, y: 0 },
    upper_right: Xy { x: 4095, y: 3276 },
};

impl Window {
    /// Terminal units per screen pixel along x and y: the window's extent (inclusive, so
    /// `upper − lower + 1`) divided by 1280 and 1024 pixels. Degenerate or inverted windows are
    /// treated as one unit wide.
    pub fn units_per_pixel(&self) -> (f64, f64) {
        let w = (f64::from(self.upper_right.x) - f64::from(self.lower_left.x) + 1.0).max(1.0);
        let h = (f64::from(self.upper_right.y) - f64::from(self.lower_left.y) + 1.0).max(1.0);
        (w / f64::from(TEK4115_WIDTH), h / f64::from(TEK4115_HEIGHT))
    }

    /// The continuous screen-pixel position (origin lower-left, y up) of a terminal address:
    /// `(t − lower_left) / units_per_pixel`. Rasterisers round it to the nearest pixel.
    pub fn to_pixel(&self, t: Xy) -> (f64, f64) {
        let (ux, uy) = self.units_per_pixel();
        (
            (f64::from(t.x) - f64::from(self.lower_left.x)) / ux,
            (f64::from(t.y) - f64::from(self.lower_left.y)) / uy,
        )
    }

    /// The terminal address nearest to a screen-pixel position: `round(p · units_per_pixel) +
    /// lower_left`, clamped to 0..=4095. For the default window `to_pixel(from_pixel(p))` rounds
    /// back to `p` for every integer pixel (tested below).
    pub fn from_pixel(&self, px: f64, py: f64) -> Xy {
        let (ux, uy) = self.units_per_pixel();
        let clamp = |v: f64| v.round().clamp(0.0, f64::from(Xy::MAX)) as u16;
        Xy::new(
            clamp(px * ux + f64::from(self.lower_left.x)),
            clamp(py * uy + f64::from(self.lower_left.y)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_address_grid_is_this_window() {
        assert_eq!(
            DEFAULT_WINDOW.units_per_pixel(),
            scene::address::UNITS_PER_PIXEL
        );
        assert_eq!(DEFAULT_WINDOW.lower_left, Xy::new(0, 0));
    }

    #[test]
    fn every_integer_pixel_round_trips_through_the_default_window() {
        let w = DEFAULT_WINDOW;
        for px in 0..TEK4115_WIDTH {
            let t = w.from_pixel(f64::from(px), 0.0);
            assert_eq!(w.to_pixel(t).0.round() as u32, px);
        }
        for py in 0..TEK4115_HEIGHT {
            let t = w.from_pixel(0.0, f64::from(py));
            assert_eq!(w.to_pixel(t).1.round() as u32, py);
        }
        assert_eq!(w.from_pixel(1279.0, 1023.0), Xy::new(4093, 3274));
    }
}
