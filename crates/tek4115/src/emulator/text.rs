//! GRAPHIC TEXT layout: characters from the [`super::font`] stroke table placed at the current
//! position with SET GRAPHTEXT SIZE (width, height, spacing in terminal units) and SET GRAPHTEXT
//! ROTATION (degrees, counter-clockwise), drawn solid in the text index.
//!
//! Character `k` of a string has its box's lower-left corner (on the baseline) at
//! `origin + R(θ)·(k·(width + spacing), 0)`; a glyph point `(gx, gy)` lands at
//! `corner + R(θ)·(gx·width/4, gy·height/6)` in terminal space, then goes through the window to a
//! pixel (rounded to nearest) and strokes are drawn with [`scene::bresenham`]. Afterwards the
//! current position is the next character's corner, so consecutive GRAPHIC TEXTs continue the
//! line (the 4100 advances its graphics position the same way [INF]).

use super::font::{GLYPH_HEIGHT, GLYPH_WIDTH, glyph};
use super::framebuffer::Framebuffer;
use super::vector::Pen;
use crate::Window;

/// The graphtext attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextStyle {
    /// Character box width, terminal units.
    pub width: f64,
    /// Character box (cap) height, terminal units.
    pub height: f64,
    /// Gap between character boxes, terminal units.
    pub spacing: f64,
    /// Rotation, degrees counter-clockwise.
    pub rotation_degrees: f64,
}

impl TextStyle {
    /// Power-up size 39 × 59, spacing 12 (what RAL and BRL send as their initial graphtext size,
    /// `MCB7C;<`), no rotation [INF].
    pub const POWER_UP: Self = Self {
        width: 39.0,
        height: 59.0,
        spacing: 12.0,
        rotation_degrees: 0.0,
    };
}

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
    let (sin, cos) = style.rotation_degrees.to_radians().sin_cos();
    let rot = |x: f64, y: f64| (x * cos - y * sin, x * sin + y * cos);
    let advance = style.width + style.spacing;
    let (sx, sy) = (style.width / GLYPH_WIDTH, style.height / GLYPH_HEIGHT);
    for (k, &c) in text.iter().enumerate() {
        let cell = k as f64 * advance;
        for stroke in glyph(c) {
            let to_px = |&(gx, gy): &(f64, f64)| {
                let (dx, dy) = rot(cell + gx * sx, gy * sy);
                terminal_to_pixel(window, origin.0 + dx, origin.1 + dy)
            };
            let mut prev = None;
            for p in stroke.iter().map(to_px) {
                let from = prev.unwrap_or(p);
                Pen::default().segment(fb, from, p, index, 0);
                prev = Some(p);
            }
        }
    }
    let (dx, dy) = rot(text.len() as f64 * advance, 0.0);
    (origin.0 + dx, origin.1 + dy)
}
