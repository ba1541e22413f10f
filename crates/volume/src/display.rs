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
use std::path::Path;

/// The view as an image of intensities, top row first.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayImage {
    /// Display units across.
    pub width: usize,
    /// Display units down.
    pub height: usize,
    /// Intensities in grey levels, `row · width + col`, row 0 at the top.
    pub intensity: Vec<f64>,
}

impl DisplayImage {
    /// Arrange a [`Rendering`] on screen according to its readings' orientation.
    pub fn from_rendering(r: &Rendering) -> Self {
        match r.readings.orientation {
            Orientation::IRowsJColumns => Self {
                width: r.cols,
                height: r.rows,
                intensity: r.intensity.clone(),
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
                }
            }
        }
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
    let zoom = zoom.max(1);
    let (sw, sh) = (TEK4115_WIDTH as usize, TEK4115_HEIGHT as usize);
    let (pw, ph) = (image.width * zoom, image.height * zoom);
    let too_large = || VolumeError::TooLarge {
        width: image.width,
        height: image.height,
        zoom,
        screen_w: sw,
        screen_h: sh,
    };
    if pw > sw || ph > sh {
        return Err(too_large());
    }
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

/// Write the viewport (display units enlarged to `zoom × zoom` pixels) as a grey PNG.
pub fn write_png(
    image: &DisplayImage,
    zoom: usize,
    depth: BitDepth,
    path: &Path,
) -> Result<(), VolumeError> {
    let zoom = zoom.max(1);
    let (w, h) = (image.width * zoom, image.height * zoom);
    let sample = |x: usize, y: usize| image.intensity[(y / zoom) * image.width + x / zoom];
    let err = |e: image::ImageError| VolumeError::io(path, std::io::Error::other(e));
    match depth {
        BitDepth::Eight => {
            let img = image::GrayImage::from_fn(w as u32, h as u32, |x, y| {
                image::Luma([grey_level(sample(x as usize, y as usize))])
            });
            img.save_with_format(path, image::ImageFormat::Png)
                .map_err(err)
        }
        BitDepth::Sixteen => {
            let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(
                w as u32,
                h as u32,
                |x, y| {
                    let i = sample(x as usize, y as usize);
                    let v = if i.is_nan() {
                        0.0
                    } else {
                        (i / 255.0).clamp(0.0, 1.0)
                    };
                    image::Luma([(v * 65535.0).round() as u16])
                },
            );
            img.save_with_format(path, image::ImageFormat::Png)
                .map_err(err)
        }
    }
}

/// A rendered volume in every form a caller needs: the view, its screen image, its 4115 scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Picture {
    /// Intensities and obstacle depths in the display frame.
    pub rendering: Rendering,
    /// The same, arranged on screen (top row first).
    pub image: DisplayImage,
    /// The 4115 page (grey colour map + one raster of `zoom`-pixel display units, centred).
    pub scene: Scene,
}

/// Render an in-memory volume and build its image and centred scene (the demo's one call).
pub fn picture(
    volume: &crate::Volume,
    options: &crate::RenderOptions,
    zoom: usize,
) -> Result<Picture, VolumeError> {
    let rendering = crate::render_volume(volume, options)?;
    let image = DisplayImage::from_rendering(&rendering);
    let scene = to_scene(&image, zoom, Placement::Centred)?;
    Ok(Picture {
        rendering,
        image,
        scene,
    })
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
    fn report_viewport_is_centred_450() {
        let img = DisplayImage {
            width: 150,
            height: 150,
            intensity: vec![300.0; 150 * 150],
        };
        let s = to_scene(&img, 3, Placement::Centred).unwrap();
        let Primitive::Raster(r) = &s.items[0] else {
            panic!()
        };
        assert_eq!((r.screen_width(), r.screen_height()), (450, 450));
        assert_eq!((r.left, r.bottom), (415, 287));
        assert!(r.pixels.iter().all(|&p| p == 255));
        assert!(to_scene(&img, 9, Placement::Centred).is_err());
        assert_eq!(grey_level(1.275), 1);
        assert_eq!(grey_level(-3.0), 0);
    }
}
