//! GRAPHIC TEXT layout: characters from the [`scene::font`] stroke table placed at the current
//! position with SET GRAPHTEXT SIZE (width, height, spacing in terminal units) and SET GRAPHTEXT
//! ROTATION (degrees, counter-clockwise), drawn solid in the text index.
//!
//! [`scene::font::layout_text`] places the strokes in terminal space; each point goes through
//! the view's mapping (window → viewport, and a segment's image transform when one is replayed)
//! to a pixel, rounded to nearest, and strokes are drawn with [`scene::bresenham`] — the same
//! code path as the direct render's text ([`scene::Scene::render_indices`]). Afterwards the
//! current position is the next character's corner, so consecutive GRAPHIC TEXTs continue the
//! line (the 4100 advances its graphics position the same way [INF]).
//!
//! Alpha-mode text of 4010/4014 programs uses the 4014's character grid in one of its four sizes
//! ([`alpha_style`], [`alpha_line_spacing`]).

use super::framebuffer::Framebuffer;
use super::vector::{Pen, nearest_pixel};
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

/// The alpha font used for alpha-mode text on the graphics in the 4014's large size (`ESC 8`, the
/// power-up size) [INF]: the 4014's large character grid (74 columns in 4096 units: 56-unit
/// advance), with the glyph box of the power-up graphtext size (39 × 59) and 17 units between
/// boxes.
pub const ALPHA_TEXT: TextStyle = TextStyle {
    width: 39.0,
    height: 59.0,
    spacing: 17.0,
    rotation_degrees: 0.0,
};

/// Line feed distance of alpha text in the large size: the 4014's 35 lines in 3120 units, 89 units.
pub const ALPHA_LINE_SPACING: f64 = 89.0;

/// The 4014's four character sizes (`ESC 8` … `ESC ;`) as (characters per line, lines per
/// screen) [C2: xterm's `TekChar` table, the Tektronix 4010 article's 74 × 35, 81 × 38,
/// 121 × 58, 133 × 64].
pub const ALPHA_GRIDS: [(u32, u32); 4] = [(74, 35), (81, 38), (121, 58), (133, 64)];

/// Character advance of 4014 size `size` (0 large … 3 small) in terminal units: the 4096-unit
/// line divided by the characters per line, rounded up (56, 51, 34, 31 — xterm's `hsize`).
pub fn alpha_advance(size: usize) -> f64 {
    let (columns, _) = ALPHA_GRIDS[size.min(3)];
    (4096.0 / f64::from(columns)).ceil()
}

/// Line feed distance of 4014 size `size` in terminal units: the 4014's 3120-unit screen divided
/// by its lines, rounded down (89, 82, 53, 48).
pub fn alpha_line_spacing(size: usize) -> f64 {
    let (_, lines) = ALPHA_GRIDS[size.min(3)];
    (3120.0 / f64::from(lines)).floor()
}

/// The glyph box of alpha text in 4014 size `size`: [`ALPHA_TEXT`] scaled by the size's advance
/// (width and spacing) and line spacing (height); size 0 is [`ALPHA_TEXT`] exactly.
pub fn alpha_style(size: usize) -> TextStyle {
    let sx = alpha_advance(size) / alpha_advance(0);
    let sy = alpha_line_spacing(size) / alpha_line_spacing(0);
    TextStyle {
        width: ALPHA_TEXT.width * sx,
        height: ALPHA_TEXT.height * sy,
        spacing: ALPHA_TEXT.spacing * sx,
        rotation_degrees: 0.0,
    }
}

/// A continuous terminal-space position to the nearest screen pixel, with the same formula as
/// [`Window::to_pixel`].
pub fn terminal_to_pixel(window: &Window, tx: f64, ty: f64) -> (i64, i64) {
    let (ux, uy) = window.units_per_pixel();
    (
        nearest_pixel((tx - f64::from(window.lower_left.x)) / ux),
        nearest_pixel((ty - f64::from(window.lower_left.y)) / uy),
    )
}

/// Draw `text` starting at terminal position `origin`, each stroke point mapped to a pixel by
/// `to_pixel`; returns the terminal position after the last character.
pub fn draw_text(
    fb: &mut Framebuffer,
    to_pixel: impl Fn(f64, f64) -> (i64, i64),
    origin: (f64, f64),
    style: &TextStyle,
    index: u8,
    text: &[u8],
) -> (f64, f64) {
    scene::font::layout_text(origin, style, text, |stroke| {
        let mut prev = None;
        for p in stroke.iter().map(|&(x, y)| to_pixel(x, y)) {
            let from = prev.unwrap_or(p);
            Pen::default().segment(fb, from, p, index, 0);
            prev = Some(p);
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_four_4014_grids() {
        let advances: Vec<f64> = (0..4).map(alpha_advance).collect();
        let lines: Vec<f64> = (0..4).map(alpha_line_spacing).collect();
        assert_eq!(advances, [56.0, 51.0, 34.0, 31.0]);
        assert_eq!(lines, [89.0, 82.0, 53.0, 48.0]);
        assert_eq!(alpha_style(0), ALPHA_TEXT);
        assert_eq!(alpha_line_spacing(0), ALPHA_LINE_SPACING);
        for size in 0..4 {
            let s = alpha_style(size);
            assert_eq!(s.width + s.spacing, alpha_advance(size), "size {size}");
        }
    }
}
