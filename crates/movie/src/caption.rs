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
//!
//! A `.tek` movie's page carries the same caption as terminal primitives
//! ([`caption_primitives`]): the black box as a panel and the text as a graphic-text label of
//! the same character height, at the same place on the picture's raster. The terminal draws the
//! strokes with its own font, so its pixels are the emulator's (and the page's direct render),
//! not the DDA's above: the text, its height and the box are the same.

use crate::frame::GreyFrame;
use scene::font::{TextStyle, layout_text};
use scene::{IndexedRaster, Panel, Point, Primitive, TextLabel};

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

/// The caption of a `.tek` page (module docs): a panel of index [`CAPTION_PAPER`] and the text
/// in index [`CAPTION_INK`], at the top-left corner of `picture` (the page's raster of the
/// frame; screen coordinates, y up), sized by the raster's height in pixels as
/// [`GreyFrame::caption`] sizes it. Paint them after the raster.
pub fn caption_primitives(picture: &IndexedRaster, text: &str) -> [Primitive; 2] {
    let zoom = picture.pixel_size.max(1);
    let (width, height) = (
        f64::from(picture.width * zoom),
        f64::from(picture.height * zoom),
    );
    let h = caption_height(height as usize) as f64;
    let margin = (h / 3.0).ceil();
    let n = text.len() as f64;
    let box_w = (n * (h * 2.0 / 3.0 + h / 3.0) - h / 3.0 + 2.0 * margin)
        .ceil()
        .min(width);
    let box_h = (h + 2.0 * margin).ceil().min(height);
    let (left, top) = (
        f64::from(picture.left),
        f64::from(picture.bottom) + height - 1.0,
    );
    let corner = |x: f64, y: f64| Point::new(left + x, top - y);
    let right = (box_w - 1.0).max(0.0);
    let lower = (box_h - 1.0).max(0.0);
    [
        Primitive::Panel(Panel {
            points: vec![
                corner(0.0, 0.0),
                corner(right, 0.0),
                corner(right, lower),
                corner(0.0, lower),
            ],
            fill: CAPTION_PAPER,
            outline: None,
        }),
        Primitive::Text(TextLabel {
            origin: corner(margin, margin + h),
            height: h,
            rotation_degrees: 0.0,
            color: CAPTION_INK,
            text: text.to_string(),
        }),
    ]
}

/// Caption a `.tek` movie's page: [`caption_primitives`] at the top-left corner of the page's
/// first raster (the frame's picture; a colour bar's raster comes later), painted last. A page
/// without a raster is left as it is.
pub fn caption_page(page: &mut scene::Scene, text: &str) {
    let picture = page.items.iter().find_map(|item| match item {
        Primitive::Raster(r) => Some(r.clone()),
        _ => None,
    });
    if let Some(picture) = picture {
        page.items.extend(caption_primitives(&picture, text));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_page_caption_is_a_box_and_the_text_at_the_rasters_top_left() {
        let raster = IndexedRaster::new(100, 50, 80, 60, 2, vec![9; 80 * 60]).unwrap();
        let [panel, label] = caption_primitives(&raster, "t = 0.25 s");
        let h = caption_height(120) as f64; // 8
        let Primitive::Panel(p) = panel else {
            panic!("a panel first")
        };
        assert_eq!(p.fill, CAPTION_PAPER);
        // the box hangs from the raster's top-left pixel (50 + 120 − 1 = 169)
        assert_eq!(p.points[0], Point::new(100.0, 169.0));
        let ys: Vec<f64> = p.points.iter().map(|q| q.y).collect();
        assert!(ys.iter().all(|&y| y <= 169.0 && y >= 169.0 - h - 8.0));
        let Primitive::Text(t) = label else {
            panic!("the text second")
        };
        assert_eq!(
            (t.text.as_str(), t.height, t.color),
            ("t = 0.25 s", h, CAPTION_INK)
        );
        // the text sits inside the box
        let xs: Vec<f64> = p.points.iter().map(|q| q.x).collect();
        let (x0, x1) = (
            xs.iter().cloned().fold(f64::MAX, f64::min),
            xs.iter().cloned().fold(f64::MIN, f64::max),
        );
        assert!(t.origin.x > x0 && t.origin.x < x1);
        assert!(t.origin.y > 169.0 - h - 8.0 && t.origin.y < 169.0 - h / 2.0);
    }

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
