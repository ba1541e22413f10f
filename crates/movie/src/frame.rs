//! A movie frame: 8-bit colour indices, each display unit enlarged to `zoom`×`zoom` pixels as
//! the viewport PNG has them. Without a palette an index is its grey level (the report's
//! picture); with one (`animate --palette`, or an annotated page) it is the 4115 colour map's
//! entry, so GIF and APNG store the frame as it is, without quantisation.

/// A frame's pixels as colour indices, row-major, top row first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GreyFrame {
    /// Pixels across.
    pub width: usize,
    /// Pixels down.
    pub height: usize,
    /// One colour index per pixel (a grey level without a palette).
    pub pixels: Vec<u8>,
    /// The colour of each index, 256 entries; `None`: index = grey level.
    pub palette: Option<Vec<[u8; 3]>>,
}

impl GreyFrame {
    /// The `width`×`height` grey levels `levels` (one per display unit, row-major) enlarged to
    /// `zoom`×`zoom` pixels each (zoom 0 reads as 1).
    pub fn zoomed(width: usize, height: usize, levels: &[u8], zoom: usize) -> Self {
        let zoom = zoom.max(1);
        let (w, h) = (width * zoom, height * zoom);
        let mut pixels = Vec::with_capacity(w * h);
        for y in 0..h {
            let row = &levels[(y / zoom) * width..][..width];
            for x in 0..w {
                pixels.push(row[x / zoom]);
            }
        }
        Self {
            width: w,
            height: h,
            pixels,
            palette: None,
        }
    }

    /// The same frame with the colours of its indices (`palette[i]` for index i; a table of
    /// fewer than 256 entries is padded with black, a longer one cut).
    pub fn with_palette(mut self, palette: &[[u8; 3]]) -> Self {
        let mut table: Vec<[u8; 3]> = palette.iter().copied().take(256).collect();
        table.resize(256, [0, 0, 0]);
        self.palette = Some(table);
        self
    }

    /// The colour table of the frame's indices: its palette, or the 256 greys.
    pub fn colors(&self) -> Vec<[u8; 3]> {
        match &self.palette {
            Some(p) => p.clone(),
            None => (0..=255u8).map(|g| [g, g, g]).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoom_repeats_every_level_in_a_square() {
        let f = GreyFrame::zoomed(2, 1, &[10, 200], 2);
        assert_eq!((f.width, f.height), (4, 2));
        assert_eq!(f.pixels, vec![10, 10, 200, 200, 10, 10, 200, 200]);
        assert_eq!(GreyFrame::zoomed(2, 1, &[1, 2], 0).pixels, vec![1, 2]);
    }

    #[test]
    fn palettes_are_256_colours_and_grey_is_the_default() {
        let f = GreyFrame::zoomed(1, 1, &[5], 1);
        assert_eq!(f.colors()[200], [200, 200, 200]);
        let f = f.with_palette(&[[1, 2, 3], [4, 5, 6]]);
        let c = f.colors();
        assert_eq!((c.len(), c[1], c[2]), (256, [4, 5, 6], [0, 0, 0]));
    }
}
