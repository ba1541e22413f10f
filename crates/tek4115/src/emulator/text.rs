//! GRAPHIC TEXT layout: characters from the [`scene::font`] stroke table placed at the current
//! position with SET GRAPHTEXT SIZE (width, height, spacing in terminal units) and SET GRAPHTEXT
//! ROTATION (degrees, counter-clockwise), drawn solid in the text index.
//!
//! [`scene::font::layout_text`] places the strokes in terminal space; each point goes through
//! the window to a pixel (rounded to nearest) and strokes are drawn with [`scene::bresenham`] —
//! the same code path as the direct render's text ([`scene::Scene::render_indices`]).
//! Afterwards the current position is the next character's corner, so consecutive GRAPHIC TEXTs
//! continue the line (the 4100 advances its graphics position the same way [INF]).

use super::framebuffer::Framebuffer;
use super::vector::Pen;
use crate::Window;
pub use scene::font::TextStyle;

/// Power-up size 39 × 59, spacing 12 (what RAL and BRL send as their initial graphtext size,
/// `MCB7C;<`), no rotation [INF].
pub const POWER_UP: TextStyle = TextStyle {
    width: 39.0,
    height: 59.0,
    spacing: 12.0,
    rotation_degrees: 0.0,
};

/// The alpha font used for alpha-mode text when the dialog area is disabled [INF]: the 4014's
/// large character grid (74 columns in 4096 units: 56-unit advance), with the glyph box of the
/// power-up graphtext size (39 × 59) and 17 units between boxes.
pub const ALPHA_TEXT: TextStyle = TextStyle {
    width: 39.0,
    height: 59.0,
    spacing: 17.0,
    rotation_degrees: 0.0,
};

/// Line feed distance of alpha text: the 4014's 35 lines in 3120 units, 89 units.
pub const ALPHA_LINE_SPACING: f64 = 89.0;

/// A continuous terminal-space position to the nearest screen pixel, with the same formula as
/// [`Window::to_pixel`].
pub fn terminal_to_pixel(window: &Window, tx: f64, ty: f64) -> (i64, i64) {
    let (ux, uy) = window.units_per_pixel();
    (
        ((tx - f64::from(window.lower_left.x)) / ux).round() as i64,
        ((ty - f64::from(window.lower_left.y)) / uy).round() as i64,
    )
}

/// Draw `text` starting at terminal position `origin`; returns the terminal position after the
/// last character.
pub fn draw_text(
    fb: &mut Framebuffer,
    window: &Window,
    origin: (f64, f64),
    style: &TextStyle,
    index: u8,
    text: &[u8],
) -> (f64, f64) {
    scene::font::layout_text(origin, style, text, |stroke| {
        let mut prev = None;
        for p in stroke.iter().map(|&(x, y)| terminal_to_pixel(window, x, y)) {
            let from = prev.unwrap_or(p);
            Pen::default().segment(fb, from, p, index, 0);
            prev = Some(p);
        }
    })
}
