//! PNG through a checked writer (the `image` crate's `save` does not surface a failing final
//! flush).

use std::io::Write;
use std::path::Path;

use anyhow::Context;

use super::destination::{Destination, write_with};

/// Encode an RGB image as PNG into `w`, surfacing every write error.
pub fn encode_png(image: &image::RgbImage, w: &mut impl Write) -> anyhow::Result<()> {
    use image::ImageEncoder;
    image::codecs::png::PngEncoder::new(&mut *w)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgb8,
        )
        .context("PNG encoding failed")?;
    w.flush().context("flush failed")
}

/// Write an RGB image as a PNG file, atomically.
pub fn write_png(image: &image::RgbImage, path: &Path) -> anyhow::Result<()> {
    write_with(&Destination::File(path.to_path_buf()), |w| {
        encode_png(image, w)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[cfg(target_os = "linux")]
    fn png_to_a_full_device_is_an_error() {
        let img = image::RgbImage::new(64, 64);
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        assert!(encode_png(&img, &mut f).is_err());
    }
}
