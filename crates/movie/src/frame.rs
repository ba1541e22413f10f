//! A movie frame: 8-bit grey pixels, each display unit enlarged to `zoom`×`zoom` pixels as the
//! viewport PNG has them.

/// A frame's grey pixels, row-major, top row first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GreyFrame {
    /// Pixels across.
    pub width: usize,
    /// Pixels down.
    pub height: usize,
    /// One grey level per pixel.
    pub pixels: Vec<u8>,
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
}
