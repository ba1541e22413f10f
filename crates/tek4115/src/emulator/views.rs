//! Views: SELECT VIEW, SET VIEWPORT, SET VIEW ATTRIBUTES, and a window per view; and the
//! mapping every graphics coordinate goes through (terminal space → segment image transform →
//! window → viewport → pixel).
//!
//! ## Conventions (the one place they are decided; see `docs/emulator.md`)
//! - **Viewport units**: SET VIEWPORT's corners are in the screen's own 4096-wide units, the
//!   extent of the default window: `0..=4095 × 0..=3276` is the whole 1280 × 1024 screen (3.2
//!   units per pixel, the 5:4 screen) [C1 RAL 4200 driver: it scales the viewport by the longer
//!   screen side to 0..4095]. Corners may come in either order.
//! - **Power-up**: view 1 is current, its viewport the whole screen, its window the default
//!   window, wipe index 0; a view selected for the first time starts the same way [INF].
//! - **Clipping**: vectors, markers, panels and text of a view are clipped to its viewport.
//!   Pixel operations have their own pixel viewport and are not clipped by the view.
//! - **Exactness**: for the full-screen viewport the mapping is bit for bit the old
//!   `Window::to_pixel`, so every picture drawn without views is unchanged.

use std::collections::BTreeMap;

use super::framebuffer::{ClipRect, HEIGHT, WIDTH};
use super::vector::nearest_pixel;
use crate::{DEFAULT_WINDOW, Window, Xy};

/// The screen's width in viewport units.
const SCREEN_UNITS_X: f64 = 4096.0;
/// The screen's height in viewport units (the default window's extent).
const SCREEN_UNITS_Y: f64 = 3277.0;

/// One view: where it is on the screen, what part of terminal space it shows, its wipe index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct View {
    /// Lower-left viewport corner, screen units.
    pub viewport_lower_left: Xy,
    /// Upper-right viewport corner (inclusive), screen units.
    pub viewport_upper_right: Xy,
    /// The terminal-space window shown in the viewport.
    pub window: Window,
    /// Colour index RENEW VIEW erases the viewport to.
    pub wipe_index: u8,
}

impl Default for View {
    fn default() -> Self {
        Self {
            viewport_lower_left: Xy::new(0, 0),
            viewport_upper_right: DEFAULT_WINDOW.upper_right,
            window: DEFAULT_WINDOW,
            wipe_index: 0,
        }
    }
}

/// A viewport as a continuous pixel rectangle: left, bottom, width, height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelRect {
    /// Left edge (pixels).
    pub left: f64,
    /// Bottom edge (pixels).
    pub bottom: f64,
    /// Width (pixels).
    pub width: f64,
    /// Height (pixels).
    pub height: f64,
}

impl View {
    /// The viewport in continuous pixels (the whole screen is exactly `0, 0, 1280, 1024`).
    pub fn viewport_px(&self) -> PixelRect {
        let (a, b) = (self.viewport_lower_left, self.viewport_upper_right);
        let (x0, x1) = (a.x.min(b.x), a.x.max(b.x));
        let (y0, y1) = (a.y.min(b.y), a.y.max(b.y));
        // multiply before dividing, so the whole screen is exactly 1280 × 1024
        let px = |v: f64| v * WIDTH as f64 / SCREEN_UNITS_X;
        let py = |v: f64| v * HEIGHT as f64 / SCREEN_UNITS_Y;
        PixelRect {
            left: px(f64::from(x0)),
            bottom: py(f64::from(y0)),
            width: px(f64::from(x1 - x0) + 1.0),
            height: py(f64::from(y1 - y0) + 1.0),
        }
    }

    /// The pixels whose centres lie inside the viewport: what the view's graphics are clipped
    /// to.
    pub fn clip(&self) -> ClipRect {
        let r = self.viewport_px();
        ClipRect {
            left: (r.left - 0.5).ceil() as i64,
            bottom: (r.bottom - 0.5).ceil() as i64,
            right: (r.left + r.width - 0.5).ceil() as i64 - 1,
            top: (r.bottom + r.height - 0.5).ceil() as i64 - 1,
        }
    }

    /// Whether the viewport covers the whole screen.
    pub fn is_full_screen(&self) -> bool {
        self.clip() == ClipRect::SCREEN
    }
}

/// Every view the stream has selected, and the current one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Views {
    /// Views by number.
    pub views: BTreeMap<i16, View>,
    /// The current view's number.
    pub current: i16,
}

impl Default for Views {
    fn default() -> Self {
        Self {
            views: BTreeMap::from([(1, View::default())]),
            current: 1,
        }
    }
}

impl Views {
    /// The current view.
    pub fn current(&self) -> View {
        self.views.get(&self.current).copied().unwrap_or_default()
    }

    /// The current view, to change it.
    pub fn current_mut(&mut self) -> &mut View {
        self.views.entry(self.current).or_default()
    }

    /// SELECT VIEW: make `n` current, creating it at power-up settings if new.
    pub fn select(&mut self, n: i16) {
        self.views.entry(n).or_default();
        self.current = n;
    }
}

/// A segment's image transform as an affine map of terminal space: scale about the pivot,
/// rotate about it, move it to `position` (`p' = position + R(θ)·S·(p − pivot)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine {
    /// The pivot point.
    pub pivot: (f64, f64),
    /// x and y scale.
    pub scale: (f64, f64),
    /// Rotation, degrees counter-clockwise.
    pub rotation_degrees: f64,
    /// Where the pivot goes.
    pub position: (f64, f64),
}

impl Affine {
    /// Apply the transform.
    pub fn apply(&self, x: f64, y: f64) -> (f64, f64) {
        let (sin, cos) = self.rotation_degrees.to_radians().sin_cos();
        let dx = (x - self.pivot.0) * self.scale.0;
        let dy = (y - self.pivot.1) * self.scale.1;
        (
            self.position.0 + dx * cos - dy * sin,
            self.position.1 + dx * sin + dy * cos,
        )
    }

    /// Whether the transform is the identity.
    pub fn is_identity(&self) -> bool {
        self.scale == (1.0, 1.0) && self.rotation_degrees == 0.0 && self.pivot == self.position
    }
}

/// Terminal space to pixels for one view, with an optional segment transform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mapping {
    window: Window,
    rect: PixelRect,
    transform: Option<Affine>,
}

impl Mapping {
    /// The mapping of `view`, with `transform` applied first.
    pub fn new(view: &View, transform: Option<Affine>) -> Self {
        Self {
            window: view.window,
            rect: view.viewport_px(),
            transform: transform.filter(|t| !t.is_identity()),
        }
    }

    /// The continuous pixel position of terminal position `(x, y)`.
    pub fn to_pixel_f(&self, x: f64, y: f64) -> (f64, f64) {
        let (x, y) = match &self.transform {
            Some(t) => t.apply(x, y),
            None => (x, y),
        };
        let w = &self.window;
        let ux = (f64::from(w.upper_right.x) - f64::from(w.lower_left.x) + 1.0).max(1.0)
            / self.rect.width;
        let uy = (f64::from(w.upper_right.y) - f64::from(w.lower_left.y) + 1.0).max(1.0)
            / self.rect.height;
        (
            (x - f64::from(w.lower_left.x)) / ux + self.rect.left,
            (y - f64::from(w.lower_left.y)) / uy + self.rect.bottom,
        )
    }

    /// The nearest pixel to terminal position `(x, y)`.
    pub fn to_pixel(&self, x: f64, y: f64) -> (i64, i64) {
        let (px, py) = self.to_pixel_f(x, y);
        (nearest_pixel(px), nearest_pixel(py))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_full_screen_view_maps_like_the_window() {
        let view = View::default();
        assert!(view.is_full_screen());
        assert_eq!(
            view.viewport_px(),
            PixelRect {
                left: 0.0,
                bottom: 0.0,
                width: 1280.0,
                height: 1024.0
            }
        );
        let m = Mapping::new(&view, None);
        for (x, y) in [
            (0u16, 0u16),
            (1, 1),
            (4095, 3276),
            (2048, 1638),
            (1234, 567),
        ] {
            let (wx, wy) = DEFAULT_WINDOW.to_pixel(Xy::new(x, y));
            assert_eq!(m.to_pixel_f(f64::from(x), f64::from(y)), (wx, wy));
        }
    }

    #[test]
    fn a_quarter_viewport_maps_the_window_into_it() {
        // lower-left quarter of the screen: 2048 × 1638.5 units, 640 × 512 pixels
        let view = View {
            viewport_lower_left: Xy::new(0, 0),
            viewport_upper_right: Xy::new(2047, 1637),
            window: Window {
                lower_left: Xy::new(0, 0),
                upper_right: Xy::new(639, 511),
            },
            wipe_index: 0,
        };
        let c = view.clip();
        assert_eq!((c.left, c.bottom, c.right), (0, 0, 639));
        assert_eq!(c.top, 511);
        let m = Mapping::new(&view, None);
        assert_eq!(m.to_pixel(100.0, 200.0), (100, 200));
    }

    #[test]
    fn affine_scales_and_rotates_about_the_pivot() {
        let t = Affine {
            pivot: (10.0, 10.0),
            scale: (2.0, 2.0),
            rotation_degrees: 90.0,
            position: (100.0, 100.0),
        };
        let (x, y) = t.apply(11.0, 10.0);
        assert!((x - 100.0).abs() < 1e-9 && (y - 102.0).abs() < 1e-9);
        assert!(!t.is_identity());
    }
}
