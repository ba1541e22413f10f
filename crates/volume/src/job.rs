//! [`PictureJob`]: one volume picture composed from any [`PlaneSource`], as values — the
//! report's readings (Ch. 3–4), the view (an axis, or a rotated / lit view of Ch. 5.2 and the
//! renderer that draws it, [`crate::method`]), the picture options of issue 24 (window,
//! exposure, upsampling, palette, annotations: [`crate::picture`]) and how the picture is drawn
//! ([`Drawing`]: zoom, PNG depth, screen, placement). The CLI's `volume` and `animate` (one
//! process and MPI) and the Python package's `volume()` all compose their pictures here, so
//! their PNG pixels and `.tek` scenes are the same for the same input; what stays theirs is
//! where the volume comes from, flags, progress bars, files and the `.tek` encoding.
//!
//! The steps, in order: [`PictureJob::upsampled`] (and, for a resampled curvilinear input,
//! [`PictureJob::min_edge_upsample`]), [`PictureJob::check_picture`] before the render,
//! [`PictureJob::render`] (transfer, then the renderer), then [`PictureJob::page`] (the 4115
//! scene) or [`PictureJob::png_picture`] (what the PNG holds).

use formats::trilinear::{Trilinear, upsampled_dims};
use formats::{Dims, PlaneSource, Volume};
use scene::Scene;

use crate::VolumeError;
use crate::annotate::{self, Annotations, AxesRequest};
use crate::axes::PictureGeometry;
use crate::display::{self, BitDepth, DisplayImage, Placement};
use crate::method::{self, ShearWarpOptions};
use crate::model::ReportReadings;
use crate::picture::PictureOptions;
use crate::render::{RenderOptions, Rendering, ViewAxis, render_source};
use crate::rotated::{RotatedOptions, render_rotated_with_stats};

/// A plane source a picture is composed from: a file's (`formats::open::BoxedSource`, which
/// owns everything) or one that borrows its samples (a numpy array's,
/// `formats::raw_slice::RawSlice`).
pub type Source<'a> = Box<dyn PlaneSource + Send + 'a>;

/// Pixels on the long side of a picture of a resampled curvilinear input, by default (issue 24).
pub const MIN_PICTURE_EDGE: usize = 400;

/// Largest factor [`PictureJob::min_edge_upsample`] upsamples a resampled curvilinear input by.
pub const MAX_AUTO_UPSAMPLE: usize = 8;

/// Largest zoom: a display unit of more pixels than the screen's height cannot be shown
/// (`.tek`, `--screen`), and the viewport PNG is bounded by [`display::MAX_VIEWPORT_EDGE`].
pub const MAX_ZOOM: usize = 1024;

/// How the rendered picture is drawn (the `.tek` encoding is the caller's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Drawing {
    /// Pixels per display unit (1 to [`MAX_ZOOM`]).
    pub zoom: usize,
    /// The grey viewport PNG's bits per sample.
    pub depth: BitDepth,
    /// A PNG of the whole 1280×1024 screen instead of the viewport.
    pub screen: bool,
    /// Where the raster sits on the screen.
    pub placement: Placement,
}

impl Default for Drawing {
    /// The report's picture: zoom 3, 8-bit viewport, centred.
    fn default() -> Self {
        Self {
            zoom: 3,
            depth: BitDepth::Eight,
            screen: false,
            placement: Placement::Centred,
        }
    }
}

/// A rotated / lit view (Ch. 5.2): the renderer's options (the voxel spacing resolved) and
/// how its method is chosen.
#[derive(Debug, Clone, Copy)]
pub struct RotatedView {
    /// The renderer's options.
    pub options: RotatedOptions,
    /// `--method auto` and the other shear-warp choices.
    pub shear_warp: ShearWarpOptions,
}

/// One volume picture, as checked values.
#[derive(Debug, Clone)]
pub struct PictureJob {
    /// The report's parameters, validated.
    pub readings: ReportReadings,
    /// The axis of the streamed renderer (when no rotated view is asked for).
    pub view_axis: ViewAxis,
    /// A rotated / lit view, when asked for.
    pub rotated: Option<RotatedView>,
    /// How the picture is drawn.
    pub drawing: Drawing,
    /// The picture options of issue 24.
    pub picture: PictureOptions,
}

/// What a PNG of the picture holds: the grey viewport (encoded by [`display::encode_png`] at
/// the job's zoom), or RGB pixels (a palette, annotations, or the whole screen).
pub enum PngPicture {
    /// The grey viewport at this depth.
    Grey(BitDepth),
    /// These pixels.
    Rgb(image::RgbImage),
}

/// A picture as colour indices and the colour of each (what GIF and APNG movie frames hold):
/// the viewport PNG's pixels, without quantisation.
#[derive(Debug, Clone, PartialEq)]
pub struct IndexedPicture {
    /// Pixels across.
    pub width: usize,
    /// Pixels down.
    pub height: usize,
    /// One colour index per pixel, row-major, top row first.
    pub indices: Vec<u8>,
    /// The 256 colours of the indices (the page's 4115 colour map).
    pub colors: Vec<[u8; 3]>,
}

/// What a render reports as it goes. Every method does nothing by default.
pub trait RenderProgress {
    /// Values `auto` chose, as the flags that reproduce them (`--window LO:HI
    /// --density-scale S`), before the picture is rendered with them.
    fn chosen(&mut self, _flags: &str) {}
    /// The streamed axis renderer starts on `planes` planes.
    fn start(&mut self, _planes: usize) {}
    /// `done` planes of the streamed axis renderer are composited.
    fn advance(&mut self, _done: usize) {}
    /// The streamed axis renderer ended (with its picture or an error).
    fn finish(&mut self) {}
}

/// A [`RenderProgress`] that reports nothing.
pub struct Quiet;

impl RenderProgress for Quiet {}

impl PictureJob {
    /// `source` upsampled trilinearly K× per axis (`upsample`, [`upsampled_dims`]), streamed
    /// ([`formats::trilinear`]); unchanged at K = 1.
    pub fn upsampled<'a>(&self, source: Source<'a>) -> Result<Source<'a>, VolumeError> {
        if self.picture.upsample <= 1 {
            return Ok(source);
        }
        let dims = upsampled_dims(source.dims(), self.picture.upsample)?;
        Ok(Box::new(Trilinear::new(source, dims)))
    }

    /// Issue 24: the factor K and lattice a curvilinear input resampled onto its default
    /// lattice (PLOT3D) is upsampled to — the least K ≤ [`MAX_AUTO_UPSAMPLE`] that makes the
    /// picture's long side, at the job's zoom and view, at least [`MIN_PICTURE_EDGE`] pixels
    /// (the caller blends with [`Trilinear::outside_empty`] and says so). `None` when the
    /// lattice is large enough or an upsampling factor was chosen.
    pub fn min_edge_upsample(&self, from: Dims) -> Result<Option<(usize, Dims)>, VolumeError> {
        if self.picture.upsample > 1 {
            return Ok(None);
        }
        let long_side = |dims: Dims| -> Result<usize, VolumeError> {
            let (w, h) = self.picture_size(dims)?;
            Ok(w.max(h) * self.drawing.zoom)
        };
        if long_side(from)? >= MIN_PICTURE_EDGE {
            return Ok(None);
        }
        for k in 2..=MAX_AUTO_UPSAMPLE {
            let dims = upsampled_dims(from, k)?;
            if long_side(dims)? >= MIN_PICTURE_EDGE || k == MAX_AUTO_UPSAMPLE {
                return Ok(Some((k, dims)));
            }
        }
        Ok(None)
    }

    /// The rotated view's options with the method `--method auto` chooses for a `dims` volume,
    /// and the method's name for the summary line; `None` for an axis view.
    pub fn resolved_rotated_options(
        &self,
        dims: Dims,
    ) -> Result<Option<(RotatedOptions, String)>, VolumeError> {
        let Some(view) = &self.rotated else {
            return Ok(None);
        };
        let options = view.shear_warp.resolve(dims, view.options)?;
        Ok(Some((options, view.shear_warp.label(options.method))))
    }

    /// The palette and annotations of the picture ([`PictureOptions::annotations`]) with the
    /// axes box of `picture.axes` in the job's view: the axis view's frame, or the rotated
    /// grid of the lattice (Ch. 5.2).
    pub fn annotations(&self) -> Result<Annotations, VolumeError> {
        let mut annotations = self.picture.annotations();
        if let Some(lattice) = &self.picture.axes {
            let geometry = match &self.rotated {
                Some(view) => PictureGeometry::Rotated(crate::view::ViewGrid::new(
                    lattice.dims,
                    &view.options.view,
                )?),
                None => PictureGeometry::Axis {
                    dims: lattice.dims,
                    view: self.view_axis,
                },
            };
            annotations.axes = Some(AxesRequest {
                geometry,
                orientation: self.readings.orientation,
                world: lattice.world.clone(),
            });
        }
        Ok(annotations)
    }

    /// The picture's display units (width, height on screen) for a volume of `dims`, known
    /// before the render: the rotated grid of Ch. 5.2 or the axis view's frame.
    pub fn picture_size(&self, dims: Dims) -> Result<(usize, usize), VolumeError> {
        let (rows, cols) = match &self.rotated {
            Some(view) => {
                let grid = crate::view::ViewGrid::new(dims, &view.options.view)?;
                (grid.rows, grid.cols)
            }
            None => {
                let (rows, cols, _) = crate::render::display_shape(dims, self.view_axis);
                (rows, cols)
            }
        };
        Ok(display::display_size(rows, cols, self.readings.orientation))
    }

    /// Fail before the render if the picture of a `dims` volume cannot be drawn at this zoom:
    /// the annotated page on the screen, the viewport PNG (`png` without `screen`) within
    /// [`display::MAX_VIEWPORT_EDGE`], else the picture on the screen (`.tek`, `--screen`).
    pub fn check_picture(&self, dims: Dims, png: bool) -> Result<(), VolumeError> {
        let (width, height) = self.picture_size(dims)?;
        let annotations = self.annotations()?;
        let zoom = self.drawing.zoom;
        if annotations.decorates() {
            // the annotated page must fit the screen: lay it out for an empty picture
            let blank = DisplayImage {
                width,
                height,
                intensity: vec![0.0; width * height],
                rgb: None,
            };
            annotate::annotated_scene(&blank, zoom, &annotations)?;
        } else if png && !self.drawing.screen {
            display::viewport_pixels(width, height, zoom)?;
        } else {
            display::check_fits_screen(width, height, zoom)?;
        }
        Ok(())
    }

    /// Render one volume: the screen image and the summary line ([`render_summary`]). The
    /// picture options ([`PictureOptions::transfer`]: window, exposure) apply first, and the
    /// values `auto` chose go to [`RenderProgress::chosen`]; then the rotated / lit renderer
    /// (Ch. 5.2) runs for a rotated view, else the streamed axis renderer, which reports its
    /// planes to `progress`.
    pub fn render(
        &self,
        source: Source<'_>,
        progress: &mut dyn RenderProgress,
    ) -> Result<(DisplayImage, String), VolumeError> {
        let transferred = self
            .picture
            .transfer(self.readings, source, &mut |vol, r| {
                self.render_rendering(vol, r)
            })?;
        if let Some(flags) = &transferred.chosen {
            progress.chosen(flags);
        }
        self.render_with(transferred.source, transferred.readings, progress)
    }

    /// Issue 24's `--color-by` ([`crate::tint`]): `source` (the density) tinted by `values`
    /// (C, on the same lattice, read without the density checks). The window and `auto`
    /// apply to the density first, as in [`Self::render`]; C's range is `--color-range` or its
    /// min–max over the non-obstacle voxels; the values chosen go to
    /// [`RenderProgress::chosen`] as the flags that reproduce them (`--color-by NAME
    /// --color-range LO:HI`, after any `--window`/`--density-scale`). Each channel is then one
    /// grey render of its channel volume by the job's renderer. Returns the picture, the
    /// summary line and the range used (for the colour bar: set it in
    /// `picture.color_by.range` before [`Self::page`] or [`Self::png_picture`]).
    pub fn render_color_by(
        &self,
        source: Source<'_>,
        mut values: Source<'_>,
        progress: &mut dyn RenderProgress,
    ) -> Result<(DisplayImage, String, (f64, f64)), VolumeError> {
        let Some(color_by) = &self.picture.color_by else {
            return Err(VolumeError::Request(
                "render_color_by needs picture.color_by".into(),
            ));
        };
        crate::tint::check_readings(&self.readings)?;
        let (dims, value_dims) = (source.dims(), values.dims());
        if dims != value_dims {
            return Err(VolumeError::Picture(format!(
                "--color-by {}: its lattice is {}×{}×{}, the density's {}×{}×{}",
                color_by.name,
                value_dims.nx,
                value_dims.ny,
                value_dims.nz,
                dims.nx,
                dims.ny,
                dims.nz
            )));
        }
        let transferred = self
            .picture
            .transfer(self.readings, source, &mut |vol, r| {
                self.render_rendering(vol, r)
            })?;
        let readings = transferred.readings;
        let mut density_source = transferred.source;
        let density = Volume::read_from(density_source.as_mut())?;
        drop(density_source);
        let plane = dims.plane_len();
        let mut c = vec![0.0f32; dims.len()];
        for (k, out) in c.chunks_exact_mut(plane).enumerate() {
            values.read_plane(k, out)?;
        }
        drop(values);
        let range = match color_by.range {
            Some(r) => r,
            None => {
                // 4 significant digits, as `--window auto`: the printed flag reproduces it
                let (lo, hi) = crate::tint::value_range(&density, &c)?;
                let digits = crate::transfer::AUTO_DIGITS;
                use crate::transfer::round_significant;
                (round_significant(lo, digits), round_significant(hi, digits))
            }
        };
        let mut chosen: Vec<String> = transferred.chosen.into_iter().collect();
        chosen.push(format!(
            "--color-by {} {}",
            color_by.name,
            crate::tint::range_flag(range)
        ));
        progress.chosen(&chosen.join(" "));
        let start = std::time::Instant::now();
        let channels = crate::tint::channel_volumes(
            &density,
            &c,
            &readings,
            &color_by.palette,
            range,
            self.rotated.is_some(),
        )?;
        drop((density, c));
        let channel_readings = crate::tint::channel_readings(&readings);
        let mut images = Vec::with_capacity(3);
        let mut first = String::new();
        for (n, vol) in channels.into_iter().enumerate() {
            let (image, summary) = if n == 0 {
                self.render_with(Box::new(vol), channel_readings, progress)?
            } else {
                self.render_with(Box::new(vol), channel_readings, &mut Quiet)?
            };
            if n == 0 {
                first = summary;
            }
            images.push(image);
        }
        let Ok(images) = <[DisplayImage; 3]>::try_from(images) else {
            unreachable!("three channels")
        };
        let summary = format!(
            "{first}; tinted by {} over {}:{} (3 channel renders, {:.3} s in all)",
            color_by.name,
            range.0,
            range.1,
            start.elapsed().as_secs_f64()
        );
        Ok((DisplayImage::from_channels(images), summary, range))
    }

    /// Render `source` with `readings` (the job's, or the exposure's): the screen image and
    /// the summary line.
    fn render_with(
        &self,
        mut source: Source<'_>,
        readings: ReportReadings,
        progress: &mut dyn RenderProgress,
    ) -> Result<(DisplayImage, String), VolumeError> {
        let dims = source.dims();
        let start = std::time::Instant::now();
        let (rendering, rate) = match self.resolved_rotated_options(dims)? {
            Some((mut options, label)) => {
                options.readings = readings;
                let (rendering, stats) = method::render_rotated(source.as_mut(), &options)?;
                let seconds = start.elapsed().as_secs_f64().max(1e-9);
                let rate = format!(
                    "{label}: {:.1} M samples/s over {} rays",
                    stats.samples as f64 / seconds / 1e6,
                    stats.rays
                );
                (rendering, rate)
            }
            None => {
                let options = RenderOptions {
                    readings,
                    view: self.view_axis,
                    ..Default::default()
                };
                progress.start(dims.nz);
                let rendering = render_source(source.as_mut(), &options, &mut |done, _| {
                    progress.advance(done)
                });
                progress.finish();
                let seconds = start.elapsed().as_secs_f64().max(1e-9);
                let rate = format!("{:.1} Mvoxel/s", dims.len() as f64 / seconds / 1e6);
                (rendering?, rate)
            }
        };
        let seconds = start.elapsed().as_secs_f64();
        let summary = render_summary(dims, &rendering, seconds, &rate);
        Ok((DisplayImage::from_owned_rendering(rendering), summary))
    }

    /// The job's view of an in-memory volume with `readings`, as a [`Rendering`] (the renders
    /// of `--exposure auto`).
    pub fn render_rendering(
        &self,
        vol: &Volume,
        readings: ReportReadings,
    ) -> Result<Rendering, VolumeError> {
        Ok(match self.resolved_rotated_options(vol.dims())? {
            Some((mut options, _label)) => {
                options.readings = readings;
                render_rotated_with_stats(vol, &options)
                    .map_err(VolumeError::rotated_view)?
                    .0
            }
            None => crate::render::render_volume(
                vol,
                &RenderOptions {
                    readings,
                    view: self.view_axis,
                    ..Default::default()
                },
            )?,
        })
    }

    /// The 4115 page of `image`: the grey raster as the report draws it, or through the
    /// palette with the annotations ([`PictureOptions`]); `.tek` and `--screen` show it.
    pub fn page(&self, image: &DisplayImage) -> Result<Scene, VolumeError> {
        let annotations = self.annotations()?;
        let Drawing {
            zoom, placement, ..
        } = self.drawing;
        Ok(if annotations.decorates() {
            annotate::annotated_scene(image, zoom, &annotations)?.0
        } else if let Some(palette) = &annotations.palette {
            annotate::palette_scene(image, zoom, placement, Some(palette))?
        } else {
            display::to_scene(image, zoom, placement)?
        })
    }

    /// What the PNG of `image` holds, as `tunnelvis volume -o X.png` writes it: the whole
    /// screen ([`Self::page`]) with `screen`; with annotations the page cut to the picture and
    /// its annotations; with a palette the viewport in its colours; else the grey viewport.
    pub fn png_picture(&self, image: &DisplayImage) -> Result<PngPicture, VolumeError> {
        let annotations = self.annotations()?;
        let zoom = self.drawing.zoom;
        Ok(if self.drawing.screen {
            PngPicture::Rgb(self.page(image)?.render_rgb())
        } else if annotations.decorates() {
            let (page, block) = annotate::annotated_scene(image, zoom, &annotations)?;
            PngPicture::Rgb(annotate::annotated_picture_rgb(image, &page, block))
        } else if let Some(palette) = &annotations.palette {
            display::viewport_pixels(image.width, image.height, zoom)?;
            PngPicture::Rgb(annotate::palette_rgb(image, zoom, Some(palette)))
        } else {
            PngPicture::Grey(self.drawing.depth)
        })
    }
}

impl PictureJob {
    /// The viewport PNG of `image` ([`Self::png_picture`]) as colour indices and their colours:
    /// with annotations the page's indices cut to the picture and its annotations, with a
    /// palette the display units' grey levels enlarged by the zoom under the palette's colour
    /// map; `None` for the report's grey picture (its indices are its grey levels).
    pub fn indexed_picture(
        &self,
        image: &DisplayImage,
    ) -> Result<Option<IndexedPicture>, VolumeError> {
        if image.rgb.is_some() {
            return Err(VolumeError::Request(
                "a tinted (--color-by) picture has no indexed movie frame yet".into(),
            ));
        }
        let annotations = self.annotations()?;
        let zoom = self.drawing.zoom;
        let colors = |map: &scene::ColorMap| -> Vec<[u8; 3]> {
            map.entries().iter().map(|c| [c.r, c.g, c.b]).collect()
        };
        Ok(if annotations.decorates() {
            let (page, block) = annotate::annotated_scene(image, zoom, &annotations)?;
            let [x, y, w, h] = annotate::crop_box(block);
            let all = page.render_indices();
            let page_w = page.width as usize;
            let (x, y, w, h) = (x as usize, y as usize, w as usize, h as usize);
            let indices = (y..y + h)
                .flat_map(|r| all[r * page_w + x..][..w].iter().copied())
                .collect();
            Some(IndexedPicture {
                width: w,
                height: h,
                indices,
                colors: colors(&page.colors),
            })
        } else if let Some(palette) = &annotations.palette {
            let (w, h) = display::viewport_pixels(image.width, image.height, zoom)?;
            let levels = image.levels();
            let (w, h) = (w as usize, h as usize);
            let indices = (0..h)
                .flat_map(|y| {
                    let row = &levels[(y / zoom) * image.width..][..image.width];
                    (0..w).map(move |x| row[x / zoom])
                })
                .collect();
            Some(IndexedPicture {
                width: w,
                height: h,
                indices,
                colors: colors(&annotate::palette_color_map(Some(palette))),
            })
        } else {
            None
        })
    }
}

/// What [`check_drawing`] checks: the drawing asked for, before any lattice is known (`--axes`
/// is a flag then, its lattice comes with the source).
#[derive(Debug, Clone, Copy)]
pub struct DrawingRequest<'a> {
    /// `--bits`: 8 or 16.
    pub bits: u8,
    /// A palette or annotations (`--palette`, `--colorbar`, `--title`, `--axes`).
    pub draws: bool,
    /// Annotations (`--colorbar`, `--title`, `--axes`).
    pub annotates: bool,
    /// `--title`.
    pub title: Option<&'a str>,
    /// `--placement`.
    pub placement: Placement,
    /// The output is a `.tek` stream or a whole-screen PNG.
    pub tek_or_screen: bool,
}

/// Refuse a drawing that cannot be made (before the picture is rendered): a palette or
/// annotations with 16-bit samples (an annotated picture is an 8-bit RGB PNG), annotations
/// anywhere but centred, a title the 4115 stroke font cannot draw, and 16-bit samples in a
/// `.tek` stream or a whole-screen PNG.
pub fn check_drawing(request: DrawingRequest<'_>) -> Result<(), VolumeError> {
    let bits = request.bits;
    if bits != 8 && request.draws {
        return Err(VolumeError::Request(format!(
            "--bits {bits}: a picture with --palette, --colorbar, --title or --axes is an 8-bit RGB PNG"
        )));
    }
    if request.annotates {
        if request.placement != Placement::Centred {
            return Err(VolumeError::Request(
                "--placement: an annotated picture (--colorbar, --title, --axes) is always centred with its annotations".into(),
            ));
        }
        if let Some(t) = request.title
            && !t.chars().all(|c| c.is_ascii_graphic() || c == ' ')
        {
            return Err(VolumeError::Request(format!(
                "--title {t:?}: the 4115 stroke font has printable ASCII only"
            )));
        }
    }
    if bits != 8 && request.tek_or_screen {
        return Err(VolumeError::Request(format!(
            "--bits {bits}: only the viewport PNG has 16-bit samples (the .tek stream and --screen use the terminal's 256 grey levels)"
        )));
    }
    Ok(())
}

impl PictureJob {
    /// The [`DrawingRequest`] of this job at `bits` per sample, for a `.tek` stream or a
    /// whole-screen PNG when `tek_or_screen`.
    pub fn drawing_request(&self, bits: u8, tek_or_screen: bool) -> DrawingRequest<'_> {
        DrawingRequest {
            bits,
            draws: self.picture.draws(),
            annotates: self.picture.annotates(),
            title: self.picture.title.as_deref(),
            placement: self.drawing.placement,
            tek_or_screen,
        }
    }
}

/// The line `volume` prints after rendering (size, obstacle units, time and rate).
pub fn render_summary(dims: Dims, rendering: &Rendering, seconds: f64, rate: &str) -> String {
    let solid = rendering
        .surface
        .iter()
        .filter(|&&s| s != crate::obstacle::NO_SURFACE)
        .count();
    format!(
        "volume {}×{}×{}: {} display units, {} on an obstacle, rendered in {:.3} s ({rate})",
        dims.nx,
        dims.ny,
        dims.nz,
        rendering.rows * rendering.cols,
        solid,
        seconds,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::InvalidReading;
    use scene::palette::Palette;

    fn report_job() -> PictureJob {
        PictureJob {
            readings: ReportReadings::default(),
            view_axis: ViewAxis::default(),
            rotated: None,
            drawing: Drawing::default(),
            picture: PictureOptions::default(),
        }
    }

    fn plume() -> Volume {
        formats::synthetic::plume(&formats::synthetic::PlumeParams {
            size: 24,
            ..Default::default()
        })
    }

    struct Recorder(Vec<String>);

    impl RenderProgress for Recorder {
        fn chosen(&mut self, flags: &str) {
            self.0.push(format!("chosen {flags}"));
        }
        fn start(&mut self, planes: usize) {
            self.0.push(format!("start {planes}"));
        }
        fn finish(&mut self) {
            self.0.push("finish".into());
        }
    }

    #[test]
    fn the_report_job_is_the_plain_render_and_reports_its_planes() {
        let vol = plume();
        let plain = crate::render::render_volume(&vol, &RenderOptions::default()).unwrap();
        let mut progress = Recorder(Vec::new());
        let (image, summary) = report_job().render(Box::new(vol), &mut progress).unwrap();
        assert_eq!(
            image.levels(),
            DisplayImage::from_rendering(&plain).levels()
        );
        assert!(
            summary.starts_with("volume 24×24×24: 576 display units"),
            "{summary}"
        );
        assert_eq!(progress.0, ["start 24", "finish"]);
        assert!(matches!(
            report_job().png_picture(&image).unwrap(),
            PngPicture::Grey(BitDepth::Eight)
        ));
    }

    #[test]
    fn indexed_pictures_are_the_rgb_png_through_their_colours() {
        let vol = plume();
        let (image, _) = report_job().render(Box::new(vol), &mut Quiet).unwrap();
        assert_eq!(report_job().indexed_picture(&image).unwrap(), None);
        let mut palette = report_job();
        palette.picture.palette = Palette::by_name("viridis");
        let mut annotated = palette.clone();
        annotated.picture.title = Some("plume".into());
        annotated.picture.colorbar = true;
        annotated.picture.axes = Some(crate::axes::AxesLattice {
            dims: Dims::new(24, 24, 24).unwrap(),
            world: crate::axes::WorldLattice::index_space(),
        });
        for job in [palette, annotated] {
            let PngPicture::Rgb(rgb) = job.png_picture(&image).unwrap() else {
                panic!("an RGB PNG")
            };
            let indexed = job.indexed_picture(&image).unwrap().unwrap();
            assert_eq!(
                (indexed.width as u32, indexed.height as u32),
                rgb.dimensions()
            );
            for (p, &i) in rgb.pixels().zip(&indexed.indices) {
                assert_eq!(p.0, indexed.colors[usize::from(i)]);
            }
        }
    }

    #[test]
    fn auto_values_are_reported_as_flags_before_the_render() {
        let mut job = report_job();
        job.picture.auto_exposure = true;
        let mut progress = Recorder(Vec::new());
        job.render(Box::new(plume()), &mut progress).unwrap();
        assert!(
            progress.0[0].starts_with("chosen --density-scale "),
            "{:?}",
            progress.0
        );
        assert_eq!(progress.0[1..], ["start 24", "finish"]);
    }

    #[test]
    fn pictures_too_large_are_refused_before_the_render() {
        let mut job = report_job();
        job.drawing.zoom = 60;
        let dims = Dims::new(24, 24, 24).unwrap();
        // 1440 pixels: beyond the screen, within the viewport PNG's bound
        assert!(job.check_picture(dims, true).is_ok());
        let e = job.check_picture(dims, false).unwrap_err();
        assert!(e.to_string().contains("the screen is 1280×1024"), "{e}");
        let mut bad = report_job();
        bad.readings.alpha = 2.0;
        let e = bad.render(Box::new(plume()), &mut Quiet).unwrap_err();
        assert!(
            matches!(e, VolumeError::Reading(InvalidReading { .. })),
            "{e}"
        );
    }
}
