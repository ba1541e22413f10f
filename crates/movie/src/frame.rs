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

impl GreyFrame {
    /// The frame as a PNG into `w`: 8-bit grey when it has no palette (then the pixels are
    /// the bytes `tunnelvis volume` writes for the viewport), else 8-bit RGB through its
    /// palette (the colours of `volume`'s RGB PNG). Numbered frames with a caption use it.
    pub fn encode_png(&self, w: &mut impl std::io::Write) -> Result<(), crate::MovieError> {
        let (width, height) = (
            u32::try_from(self.width).map_err(|_| too_large(self))?,
            u32::try_from(self.height).map_err(|_| too_large(self))?,
        );
        let mut encoder = png::Encoder::new(&mut *w, width, height);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        encoder.set_filter(png::Filter::Adaptive);
        let data = match &self.palette {
            None => {
                encoder.set_color(png::ColorType::Grayscale);
                std::borrow::Cow::Borrowed(&self.pixels[..])
            }
            Some(colors) => {
                encoder.set_color(png::ColorType::Rgb);
                std::borrow::Cow::Owned(
                    self.pixels
                        .iter()
                        .flat_map(|&i| colors.get(usize::from(i)).copied().unwrap_or([0; 3]))
                        .collect(),
                )
            }
        };
        let mut writer = encoder.write_header()?;
        writer.write_image_data(&data)?;
        writer.finish()?;
        w.flush()?;
        Ok(())
    }
}

fn too_large(frame: &GreyFrame) -> crate::MovieError {
    crate::MovieError::Part(format!(
        "a {}×{} frame is too large for a PNG",
        frame.width, frame.height
    ))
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
    fn a_frame_png_holds_its_greys_or_its_palettes_colours() {
        let decode = |bytes: &[u8]| {
            let mut reader = png::Decoder::new(std::io::Cursor::new(bytes.to_vec()))
                .read_info()
                .unwrap();
            let mut buf = vec![0; reader.output_buffer_size().unwrap()];
            let info = reader.next_frame(&mut buf).unwrap();
            buf.truncate(info.buffer_size());
            (info.color_type, info.width, info.height, buf)
        };
        let grey = GreyFrame::zoomed(2, 1, &[10, 200], 1);
        let mut bytes = Vec::new();
        grey.encode_png(&mut bytes).unwrap();
        assert_eq!(
            decode(&bytes),
            (png::ColorType::Grayscale, 2, 1, vec![10, 200])
        );
        let coloured = grey.with_palette(
            &[[0, 0, 0]; 10]
                .iter()
                .chain(&[[1, 2, 3]])
                .copied()
                .collect::<Vec<_>>(),
        );
        let mut bytes = Vec::new();
        coloured.encode_png(&mut bytes).unwrap();
        assert_eq!(
            decode(&bytes),
            (png::ColorType::Rgb, 2, 1, vec![1, 2, 3, 0, 0, 0])
        );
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
