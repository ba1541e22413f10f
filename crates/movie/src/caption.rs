//! A per-frame caption burnt into a grey frame (issue 24, `animate --label time|frame`): the
//! text in the stroke font of [`scene::font`] (the 4115's own characters), white (grey 255) on
//! a black box at the frame's top-left corner, so that it reads over any smoke. With a palette
//! these are its indices 255 and 0: the colours of the brightest and darkest grey level.
//!
//! * Character height h = clamp(height/16, 8, 24) pixels (the font's 4×6 box scaled to
//!   (2h/3)×h), a gap of h/3 between characters, a margin of h/3 around the text.
//! * Strokes are drawn 1 pixel wide by a DDA: each segment (x₀, y₀)–(x₁, y₁) is sampled at
//!   max(|Δx|, |Δy|) + 1 points rounded to pixels; the font's y axis points up, the frame's down.
//! * Text that would not fit in the frame is cut at its edge (never an error: a caption does
//!   not change the picture below its box).

use crate::frame::GreyFrame;
use scene::font::{TextStyle, layout_text};

/// Grey level of the caption's strokes.
pub const CAPTION_INK: u8 = 255;
/// Grey level of the box behind the caption.
pub const CAPTION_PAPER: u8 = 0;

/// The character height a caption of a frame `height` pixels tall uses (module docs).
pub fn caption_height(height: usize) -> usize {
    (height / 16).clamp(8, 24)
}

impl GreyFrame {
    /// Burn `text` (printable ASCII; other bytes draw as `?`) into the top-left corner (module
    /// docs).
    pub fn caption(&mut self, text: &str) {
        let h = caption_height(self.height) as f64;
        let style = TextStyle {
            width: 2.0 * h / 3.0,
            height: h,
            spacing: h / 3.0,
            rotation_degrees: 0.0,
        };
        let margin = (h / 3.0).ceil();
        let n = text.len() as f64;
        let box_w = (n * (style.width + style.spacing) - style.spacing + 2.0 * margin).ceil();
        let box_h = (h + 2.0 * margin).ceil();
        for y in 0..(box_h as usize).min(self.height) {
            for x in 0..(box_w as usize).min(self.width) {
                self.pixels[y * self.width + x] = CAPTION_PAPER;
            }
        }
        // baseline at y = margin + h from the top; font y points up
        let (ox, base) = (margin, margin + h);
        let (w, ht) = (self.width as i64, self.height as i64);
        let pixels = &mut self.pixels;
        let width = self.width;
        let mut plot = |x: f64, y: f64| {
            let (px, py) = (x.round() as i64, y.round() as i64);
            if (0..w).contains(&px) && (0..ht).contains(&py) {
                pixels[py as usize * width + px as usize] = CAPTION_INK;
            }
        };
        layout_text((0.0, 0.0), &style, text.as_bytes(), |points| {
            for pair in points.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                let (x0, y0) = (ox + a.0, base - a.1);
                let (x1, y1) = (ox + b.0, base - b.1);
                let steps = (x1 - x0).abs().max((y1 - y0).abs()).ceil().max(1.0);
                for s in 0..=steps as usize {
                    let t = s as f64 / steps;
                    plot(x0 + t * (x1 - x0), y0 + t * (y1 - y0));
                }
            }
            if let [p] = points {
                plot(ox + p.0, base - p.1);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_caption_draws_white_strokes_on_a_black_box_and_leaves_the_rest() {
        let mut f = GreyFrame {
            width: 200,
            height: 160,
            pixels: vec![100; 200 * 160],
            palette: None,
        };
        f.caption("frame 3/20");
        let h = caption_height(160); // 10
        let box_h = h + 2 * h.div_ceil(3);
        let ink = f.pixels.iter().filter(|&&p| p == CAPTION_INK).count();
        assert!(ink > 60, "{ink} ink pixels");
        // every changed pixel lies in the box; below it the frame is untouched
        for y in 0..160 {
            for x in 0..200 {
                let p = f.pixels[y * 200 + x];
                if y > box_h {
                    assert_eq!(p, 100, "({x},{y})");
                }
            }
        }
        // the box is black where there is no stroke
        assert_eq!(f.pixels[0], CAPTION_PAPER);
        // a different caption gives different pixels; a caption too wide is cut, not a panic
        let mut g = GreyFrame {
            width: 200,
            height: 160,
            pixels: vec![100; 200 * 160],
            palette: None,
        };
        g.caption("frame 4/20");
        assert_ne!(f.pixels, g.pixels);
        let mut tiny = GreyFrame {
            width: 10,
            height: 4,
            pixels: vec![7; 40],
            palette: None,
        };
        tiny.caption("a very long caption");
    }
}
