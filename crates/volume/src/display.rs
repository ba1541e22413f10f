//! From display intensities to pictures (report Ch. 3.2): grey levels, the 4115 scene with its
//! grey colour map and an [`IndexedRaster`] of display units, and 8- or 16-bit grey PNGs.
//!
//! * Grey level = round(clamp(Iᵣ, 0, 255)) (algorithms.md §8 step 5); index k of
//!   [`ColorMap::grey_ramp`]`(256)` is grey k, so the level is the colour index.
//! * The report's 150×150 display units of 3×3 pixels make a 450×450 viewport; `zoom` is the
//!   pixels per display unit (IndexedRaster::pixel_size) for any other size.
//! * [`Orientation`] decides where display i and j go; the raster is placed centred on the
//!   1280×1024 screen by default ([`Placement`]).

use crate::error::VolumeError;
use crate::model::Orientation;
use crate::render::Rendering;
use scene::{ColorMap, IndexedRaster, Primitive, Scene, TEK4115_HEIGHT, TEK4115_WIDTH};
use std::io::Write;

/// The view as an image of intensities, top row first.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayImage {
    /// Display units across.
    pub width: usize,
    /// Display units down.
    pub height: usize,
    /// Intensities in grey levels, `row · width + col`, row 0 at the top (of a tinted
    /// picture: the luma 0.299·R + 0.587·G + 0.114·B of [`Self::rgb`]).
    pub intensity: Vec<f64>,
    /// A tinted picture's (`--color-by`, [`crate::tint`]) red, green and blue intensities per
    /// display unit, in the same order; `None` for a grey picture.
    pub rgb: Option<Vec<[f64; 3]>>,
}

impl DisplayImage {
    /// [`DisplayImage::from_rendering`] taking the rendering: in the readings' default
    /// orientation the intensities move over instead of being copied.
    pub fn from_owned_rendering(r: Rendering) -> Self {
        match r.readings.orientation {
            Orientation::IRowsJColumns => Self {
                width: r.cols,
                height: r.rows,
                intensity: r.intensity,
                rgb: None,
            },
            Orientation::IRightJUp => Self::from_rendering(&r),
        }
    }

    /// Arrange a [`Rendering`] on screen according to its readings' orientation.
    pub fn from_rendering(r: &Rendering) -> Self {
        match r.readings.orientation {
            Orientation::IRowsJColumns => Self {
                width: r.cols,
                height: r.rows,
                intensity: r.intensity.clone(),
                rgb: None,
            },
            Orientation::IRightJUp => {
                let (w, h) = (r.rows, r.cols);
                let mut intensity = vec![0.0; w * h];
                for u in 0..r.rows {
                    for v in 0..r.cols {
                        intensity[(h - 1 - v) * w + u] = r.intensity[u * r.cols + v];
                    }
                }
                Self {
                    width: w,
                    height: h,
                    intensity,
                    rgb: None,
                }
            }
        }
    }

    /// A tinted picture from the grey pictures of its red, green and blue channels (same size).
    pub fn from_channels([r, g, b]: [DisplayImage; 3]) -> Self {
        let rgb: Vec<[f64; 3]> = r
            .intensity
            .iter()
            .zip(&g.intensity)
            .zip(&b.intensity)
            .map(|((&r, &g), &b)| [r, g, b])
            .collect();
        Self {
            width: r.width,
            height: r.height,
            intensity: rgb
                .iter()
                .map(|[r, g, b]| 0.299 * r + 0.587 * g + 0.114 * b)
                .collect(),
            rgb: Some(rgb),
        }
    }

    /// A tinted picture's colours, each channel round(clamp(I, 0, 255)); `None` for grey.
    pub fn colors(&self) -> Option<Vec<[u8; 3]>> {
        self.rgb
            .as_ref()
            .map(|rgb| rgb.iter().map(|c| c.map(grey_level)).collect())
    }

    /// Grey levels 0…255 (the colour indices of [`grey_color_map`]).
    pub fn levels(&self) -> Vec<u8> {
        self.intensity.iter().map(|&i| grey_level(i)).collect()
    }
}

/// round(clamp(I, 0, 255)).
pub fn grey_level(intensity: f64) -> u8 {
    if intensity.is_nan() {
        0
    } else {
        intensity.clamp(0.0, 255.0).round() as u8
    }
}

/// The 256-grey colour map the scene programs into the terminal.
pub fn grey_color_map() -> ColorMap {
    ColorMap::grey_ramp(256).unwrap_or_else(|| unreachable!("256 is a valid ramp size"))
}

/// Where the raster goes on the 1280×1024 screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Placement {
    /// Centred (left = ⌊(1280 − w)/2⌋, bottom = ⌊(1024 − h)/2⌋).
    #[default]
    Centred,
    /// At the screen's lower-left corner.
    LowerLeft,
    /// Lower-left corner of the raster at these screen pixels.
    At {
        /// Left edge.
        left: u32,
        /// Bottom edge.
        bottom: u32,
    },
}

/// The view as a 4115 page: the grey colour map, background black, one [`IndexedRaster`] of
/// display units of `zoom × zoom` pixels.
pub fn to_scene(
    image: &DisplayImage,
    zoom: usize,
    placement: Placement,
) -> Result<Scene, VolumeError> {
    check_fits_screen(image.width, image.height, zoom)?;
    let (sw, sh) = (TEK4115_WIDTH as usize, TEK4115_HEIGHT as usize);
    let (pw, ph) = (image.width * zoom, image.height * zoom);
    let too_large = || VolumeError::TooLarge {
        width: image.width,
        height: image.height,
        zoom,
        screen_w: sw,
        screen_h: sh,
    };
    let (left, bottom) = match placement {
        Placement::Centred => (((sw - pw) / 2) as u32, ((sh - ph) / 2) as u32),
        Placement::LowerLeft => (0, 0),
        Placement::At { left, bottom } => {
            if left as usize + pw > sw || bottom as usize + ph > sh {
                return Err(too_large());
            }
            (left, bottom)
        }
    };
    let raster = IndexedRaster::new(
        left,
        bottom,
        image.width as u32,
        image.height as u32,
        zoom as u32,
        image.levels(),
    )
    .ok_or_else(too_large)?;
    let mut scene = Scene::tek4115(grey_color_map());
    scene.items.push(Primitive::Raster(raster));
    Ok(scene)
}

/// Bits per grey sample of a PNG.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BitDepth {
    /// 0…255: exactly the terminal's grey levels.
    #[default]
    Eight,
    /// 0…65535: round(clamp(I/255, 0, 1)·65535), the unquantised intensity.
    Sixteen,
}

/// Largest PNG viewport edge in pixels: keeps the image buffer of a viewport PNG within 1 GiB
/// (8-bit) or 2 GiB (16-bit); the picture is built in memory before it is encoded.
pub const MAX_VIEWPORT_EDGE: usize = 32_768;

/// Width and height in display units of a view of `rows × cols` (the rendering's u × v) in an
/// orientation (see [`DisplayImage::from_rendering`]).
pub fn display_size(rows: usize, cols: usize, orientation: Orientation) -> (usize, usize) {
    match orientation {
        Orientation::IRowsJColumns => (cols, rows),
        Orientation::IRightJUp => (rows, cols),
    }
}

/// The viewport PNG's size in pixels for `width × height` display units at `zoom`: checked,
/// at most [`MAX_VIEWPORT_EDGE`] each way (call it before rendering to fail early).
pub fn viewport_pixels(
    width: usize,
    height: usize,
    zoom: usize,
) -> Result<(u32, u32), VolumeError> {
    let too_large = || VolumeError::ViewportTooLarge {
        width,
        height,
        zoom,
        max: MAX_VIEWPORT_EDGE,
    };
    let w = width.checked_mul(zoom).filter(|&w| w <= MAX_VIEWPORT_EDGE);
    let h = height.checked_mul(zoom).filter(|&h| h <= MAX_VIEWPORT_EDGE);
    match (w, h, zoom) {
        (Some(w), Some(h), 1..) => Ok((w as u32, h as u32)),
        _ => Err(too_large()),
    }
}

/// Check that `width × height` display units at `zoom` fit the 1280×1024 screen (the `.tek`
/// stream and `--screen` PNG; call it before rendering to fail early).
pub fn check_fits_screen(width: usize, height: usize, zoom: usize) -> Result<(), VolumeError> {
    let (sw, sh) = (TEK4115_WIDTH as usize, TEK4115_HEIGHT as usize);
    let fits = |n: usize, screen: usize| n.checked_mul(zoom).is_some_and(|p| p <= screen);
    if zoom >= 1 && fits(width, sw) && fits(height, sh) {
        Ok(())
    } else {
        Err(VolumeError::TooLarge {
            width,
            height,
            zoom,
            screen_w: sw,
            screen_h: sh,
        })
    }
}

/// A PNG encoder's error as [`VolumeError::Png`].
fn png_error(e: png::EncodingError) -> VolumeError {
    VolumeError::Png(match e {
        png::EncodingError::IoError(io) => image::ImageError::IoError(io),
        other => image::ImageError::Encoding(image::error::EncodingError::new(
            image::ImageFormat::Png.into(),
            other,
        )),
    })
}

/// Encode the viewport (display units enlarged to `zoom × zoom` pixels) as a grey PNG into `w`
/// (the caller owns the file: the CLI writes it atomically), surfacing every write error.
pub fn encode_png(
    image: &DisplayImage,
    zoom: usize,
    depth: BitDepth,
    w: &mut impl Write,
) -> Result<(), VolumeError> {
    use image::ImageEncoder;
    let (pw, ph) = viewport_pixels(image.width, image.height, zoom)?;
    let sample =
        |x: u32, y: u32| image.intensity[(y as usize / zoom) * image.width + x as usize / zoom];
    match depth {
        BitDepth::Eight => {
            // Grey levels once per display unit; each pixel row is built once per row of units
            // and streamed `zoom` times to the encoder (no whole-image buffer: its fresh pages
            // cost more than the compression). Fast compression and adaptive filters, as the
            // image crate's default encoder.
            let levels = image.levels();
            let mut encoder = png::Encoder::new(&mut *w, pw, ph);
            encoder.set_color(png::ColorType::Grayscale);
            encoder.set_depth(png::BitDepth::Eight);
            encoder.set_compression(png::Compression::Fast);
            encoder.set_filter(png::Filter::Adaptive);
            let mut writer = encoder.write_header().map_err(png_error)?;
            let mut stream = writer.stream_writer().map_err(png_error)?;
            let mut row = Vec::with_capacity(pw as usize);
            for units in levels.chunks_exact(image.width.max(1)) {
                row.clear();
                for &l in units {
                    row.extend(std::iter::repeat_n(l, zoom));
                }
                for _ in 0..zoom {
                    stream
                        .write_all(&row)
                        .map_err(|e| VolumeError::Png(image::ImageError::IoError(e)))?;
                }
            }
            stream.finish().map_err(png_error)?;
            writer.finish().map_err(png_error)?;
        }
        BitDepth::Sixteen => {
            // The image crate takes 16-bit samples in native byte order (PNG stores them
            // big-endian; the encoder converts).
            let bytes: Vec<u8> = (0..ph)
                .flat_map(|y| (0..pw).map(move |x| (x, y)))
                .flat_map(|(x, y)| {
                    let i = sample(x, y);
                    let v = if i.is_nan() {
                        0.0
                    } else {
                        (i / 255.0).clamp(0.0, 1.0)
                    };
                    ((v * 65535.0).round() as u16).to_ne_bytes()
                })
                .collect();
            image::codecs::png::PngEncoder::new(&mut *w)
                .write_image(&bytes, pw, ph, image::ExtendedColorType::L16)
                .map_err(VolumeError::Png)?;
        }
    }
    w.flush()
        .map_err(|e| VolumeError::Png(image::ImageError::IoError(e)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ReportReadings;

    fn rendering(rows: usize, cols: usize, orientation: Orientation) -> Rendering {
        let n = rows * cols;
        Rendering {
            rows,
            cols,
            depth: 1,
            intensity: (0..n).map(|x| x as f64).collect(),
            particles: vec![0.0; n],
            surface: vec![crate::obstacle::NO_SURFACE; n],
            readings: ReportReadings {
                orientation,
                ..Default::default()
            },
        }
    }

    #[test]
    fn orientations() {
        let a = DisplayImage::from_rendering(&rendering(2, 3, Orientation::IRowsJColumns));
        assert_eq!((a.width, a.height), (3, 2));
        assert_eq!(a.intensity, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        let b = DisplayImage::from_rendering(&rendering(2, 3, Orientation::IRightJUp));
        assert_eq!((b.width, b.height), (2, 3));
        // top row is v = 2: (u=0,v=2)=2, (u=1,v=2)=5
        assert_eq!(b.intensity, vec![2.0, 5.0, 1.0, 4.0, 0.0, 3.0]);
    }

    #[test]
    fn huge_zooms_are_errors_not_wrapped_products() {
        // 64 × 67108865 wraps a 32-bit product; 2⁶³ wraps 64 bits.
        for zoom in [67_108_865usize, 1 << 63, usize::MAX] {
            assert!(check_fits_screen(64, 64, zoom).is_err());
            assert!(viewport_pixels(64, 64, zoom).is_err());
        }
        assert_eq!(viewport_pixels(150, 100, 3).unwrap(), (450, 300));
        assert!(viewport_pixels(2, 2, 0).is_err());
        assert!(viewport_pixels(MAX_VIEWPORT_EDGE + 1, 1, 1).is_err());
        let img = DisplayImage {
            width: 64,
            height: 64,
            intensity: vec![1.0; 64 * 64],
            rgb: None,
        };
        let mut out = Vec::new();
        assert!(encode_png(&img, 67_108_865, BitDepth::Eight, &mut out).is_err());
        assert!(out.is_empty());
    }

    #[test]
    fn png_round_trips_both_depths_and_write_errors_surface() {
        let img = DisplayImage {
            width: 3,
            height: 2,
            intensity: vec![0.0, 127.5, 255.0, 300.0, -1.0, 51.0],
            rgb: None,
        };
        let mut out = Vec::new();
        encode_png(&img, 2, BitDepth::Eight, &mut out).unwrap();
        let back = image::load_from_memory(&out).unwrap().to_luma8();
        assert_eq!(back.dimensions(), (6, 4));
        assert_eq!(back.get_pixel(2, 0).0, [128]);
        assert_eq!(back.get_pixel(5, 3).0, [51]);
        // every pixel is its display unit's grey level (zoom 1 and 3)
        for zoom in [1usize, 3] {
            let mut out = Vec::new();
            encode_png(&img, zoom, BitDepth::Eight, &mut out).unwrap();
            let back = image::load_from_memory(&out).unwrap().to_luma8();
            assert_eq!(back.dimensions(), (3 * zoom as u32, 2 * zoom as u32));
            for (x, y, p) in back.enumerate_pixels() {
                let unit = (y as usize / zoom) * 3 + x as usize / zoom;
                assert_eq!(
                    p.0,
                    [grey_level(img.intensity[unit])],
                    "({x}, {y}) zoom {zoom}"
                );
            }
        }
        let mut out = Vec::new();
        encode_png(&img, 1, BitDepth::Sixteen, &mut out).unwrap();
        let back = image::load_from_memory(&out).unwrap().to_luma16();
        assert_eq!(back.get_pixel(1, 0).0, [32768]);
        assert_eq!(back.get_pixel(0, 1).0, [65535]);
        /// A writer that always fails, like a full disk.
        struct Full;
        impl Write for Full {
            fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
                Err(std::io::Error::other("disk full"))
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Err(std::io::Error::other("disk full"))
            }
        }
        assert!(encode_png(&img, 1, BitDepth::Eight, &mut Full).is_err());
    }

    #[test]
    fn report_viewport_is_centred_450() {
        let img = DisplayImage {
            width: 150,
            height: 150,
            intensity: vec![300.0; 150 * 150],
            rgb: None,
        };
        let s = to_scene(&img, 3, Placement::Centred).unwrap();
        let Primitive::Raster(r) = &s.items[0] else {
            panic!()
        };
        assert_eq!((r.screen_width(), r.screen_height()), (450, 450));
        assert_eq!((r.left, r.bottom), (415, 287));
        assert!(r.pixels.iter().all(|&p| p == 255));
        assert!(to_scene(&img, 9, Placement::Centred).is_err());
        assert!(to_scene(&img, 0, Placement::Centred).is_err());
        assert_eq!(grey_level(1.275), 1);
        assert_eq!(grey_level(-3.0), 0);
    }
}
