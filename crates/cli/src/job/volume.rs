//! [`VolumeJob`]: what `tunnelvis volume` renders and how, as values — where the densities come
//! from (a file through `formats::open`, or the synthetic plume), the report's readings, the
//! view (an axis, or a rotated / lit view of Ch. 5.2) and how the picture is drawn (zoom, PNG
//! depth, screen, `.tek` encoding). `cmd::volume` makes it from the flags; the single process,
//! each frame of a movie (`job::movie`) and the MPI drivers (`mpi`) all take it.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use formats::open::{BoxedSource, Frame, OpenOptions};
use formats::synthetic::PlumeParams;
use formats::trilinear::{Trilinear, upsampled_dims};
use formats::{Dims, PlaneSource};
use indicatif::{ProgressBar, ProgressStyle};
use volume::annotate;
use volume::display::{self, BitDepth, DisplayImage, Placement};
use volume::model::ReportReadings;
use volume::render::{RenderOptions, Rendering, ViewAxis, render_source};
use volume::rotated::{RotatedOptions, render_rotated_with_stats};

use super::picture::PictureOptions;
use crate::flags::tek::{ColorCoordinatesArg, RunlengthArg, scene_options};
use crate::job::method::{self, ShearWarpOptions};
use crate::output::{self, Destination, StreamSummary};

/// How the picture is drawn and encoded.
#[derive(Debug, Clone)]
pub struct PictureStyle {
    /// Pixels per display unit.
    pub zoom: usize,
    /// PNG bits per grey sample (8 or 16).
    pub bits: u8,
    /// A PNG of the whole screen instead of the viewport.
    pub screen: bool,
    /// The `.tek` raster painting.
    pub runlength: RunlengthArg,
    /// The `.tek` colour coordinates.
    pub color_coordinates: ColorCoordinatesArg,
    /// Where the raster sits on the screen.
    pub placement: Placement,
}

/// A rotated / lit view (Ch. 5.2): its options, with the voxel spacing read from the input
/// file when asked (`--spacing file`, resolved for each input).
#[derive(Debug, Clone)]
pub struct RotatedView {
    /// The renderer's options (spacing as given, or to be read from the file).
    pub options: RotatedOptions,
    /// `--spacing file`: the input's own voxel size, times the pack factor.
    pub spacing_from_file: bool,
    /// `--method auto` and the other shear-warp choices.
    pub shear_warp: ShearWarpOptions,
}

/// One volume picture, as checked values.
#[derive(Debug, Clone)]
pub struct VolumeJob {
    /// The input file (or a movie frame's); `None` with the synthetic plume.
    pub input: Option<PathBuf>,
    /// The synthetic plume (`--synthetic`), instead of a file.
    pub synthetic: Option<PlumeParams>,
    /// How the input is opened: format, arrays, masks, packing, resampling.
    pub open: OpenOptions,
    /// The report's parameters, validated.
    pub readings: ReportReadings,
    /// The axis of the streamed renderer (when no rotated view is asked for).
    pub view_axis: ViewAxis,
    /// A rotated / lit view, when asked for.
    pub rotated: Option<RotatedView>,
    /// How the picture is drawn.
    pub style: PictureStyle,
    /// The picture options of issue 24 (window, exposure).
    pub picture: PictureOptions,
}

/// Pixels on the long side of a picture of a resampled curvilinear input, by default (issue 24).
pub const MIN_PICTURE_EDGE: usize = 400;

/// Largest factor [`VolumeJob`] upsamples a resampled curvilinear input by on its own.
pub const MAX_AUTO_UPSAMPLE: usize = 8;

/// Largest `--zoom`: a display unit of more pixels than the screen's height cannot be shown
/// (`.tek`, `--screen`), and the viewport PNG is bounded by [`display::MAX_VIEWPORT_EDGE`].
pub const MAX_ZOOM: usize = 1024;

impl VolumeJob {
    /// The same job for another input file (a frame of a movie).
    pub fn for_input(&self, input: &Path) -> Self {
        Self {
            input: Some(input.to_path_buf()),
            ..self.clone()
        }
    }

    /// The same job for the synthetic plume at another time (a frame of its movie).
    pub fn at_advance(&self, advance: f64) -> Self {
        let mut job = self.clone();
        if let Some(p) = job.synthetic.as_mut() {
            p.advance = advance;
        }
        job
    }

    /// The plane source: `formats::open` for a file (every format it detects, PLOT3D and
    /// curvilinear VTK resampled as asked), the plume composed with the same adapters for the
    /// synthetic plume.
    pub fn open(&self) -> anyhow::Result<BoxedSource> {
        if let Some(params) = &self.synthetic {
            return self.open_plume(formats::synthetic::plume(params));
        }
        let input = self
            .input
            .as_ref()
            .context("no input: give a volume file or --synthetic sphere|cylinder|none")?;
        let mut resampled = false;
        let source = formats::open_with(input, &self.open, &mut |notice| {
            resampled |= matches!(notice, formats::Notice::Resampled(_));
            output::print_notice(notice)
        })?;
        let source = self.resized(source)?;
        if resampled {
            return self.at_least_min_edge(source);
        }
        Ok(source)
    }

    /// Issue 24: a curvilinear input that reports its resampling (PLOT3D) onto its default
    /// lattice is upsampled trilinearly K× ([`upsampled_dims`]; 0, the points outside the grid,
    /// kept out of the blend: [`Trilinear::outside_empty`]) with the least K that makes the
    /// picture's long side, at the job's zoom and view, at least [`MIN_PICTURE_EDGE`] pixels;
    /// a line says so. `--resample` or `--upsample` chooses instead (then nothing changes).
    fn at_least_min_edge(&self, source: BoxedSource) -> anyhow::Result<BoxedSource> {
        if self.open.resample.lattice.is_some() || self.picture.upsample > 1 {
            return Ok(source);
        }
        let from = source.dims();
        let long_side = |dims: Dims| -> anyhow::Result<usize> {
            let (w, h) = self.picture_size(dims)?;
            Ok(w.max(h) * self.style.zoom)
        };
        if long_side(from)? >= MIN_PICTURE_EDGE {
            return Ok(source);
        }
        for k in 2..=MAX_AUTO_UPSAMPLE {
            let dims = upsampled_dims(from, k)?;
            if long_side(dims)? >= MIN_PICTURE_EDGE || k == MAX_AUTO_UPSAMPLE {
                eprintln!(
                    "upsampled the resampled {}×{}×{} lattice {k}× onto {}×{}×{} (trilinear) for a picture of at least {MIN_PICTURE_EDGE} pixels; --resample or --upsample chooses",
                    from.nx, from.ny, from.nz, dims.nx, dims.ny, dims.nz
                );
                return Ok(Box::new(Trilinear::outside_empty(source, dims)));
            }
        }
        Ok(source)
    }

    /// `source` on the lattice the job asks for: `--resample NX,NY,NZ` for an input that is
    /// a lattice already (PLOT3D and curvilinear VTK are resampled by `formats::open`, and
    /// then have these dims), then `--upsample K`; both trilinear and streamed
    /// ([`formats::trilinear`]).
    pub fn resized(&self, source: BoxedSource) -> anyhow::Result<BoxedSource> {
        let mut source = source;
        if let Some([nx, ny, nz]) = self.open.resample.lattice
            && source.dims().tuple() != (nx, ny, nz)
        {
            let from = source.dims();
            let dims = Dims::new(nx, ny, nz)?;
            eprintln!(
                "resampled the {}×{}×{} lattice onto {nx}×{ny}×{nz} (trilinear)",
                from.nx, from.ny, from.nz
            );
            source = Box::new(Trilinear::new(source, dims));
        }
        if self.picture.upsample > 1 {
            let dims = upsampled_dims(source.dims(), self.picture.upsample)?;
            source = Box::new(Trilinear::new(source, dims));
        }
        Ok(source)
    }

    /// A generated plume volume composed with the adapters the job asks for (as a file would
    /// be).
    pub fn open_plume(&self, plume: formats::Volume) -> anyhow::Result<BoxedSource> {
        self.resized(formats::open::compose(Box::new(plume), &self.open)?)
    }

    /// One frame of a sequence (a file, or a frame of a multi-frame raw file).
    pub fn open_frame(&self, frame: &Frame) -> anyhow::Result<BoxedSource> {
        self.resized(formats::open::open_frame(
            frame,
            &self.open,
            &mut output::print_notice,
        )?)
    }

    /// The rotated view's options for this job's input (`--spacing file` read from it).
    pub fn rotated_options(&self) -> anyhow::Result<Option<RotatedOptions>> {
        let Some(view) = &self.rotated else {
            return Ok(None);
        };
        let mut options = view.options;
        if view.spacing_from_file {
            let input = self
                .input
                .as_ref()
                .context("--spacing file needs an input file (VTK legacy or .vti)")?;
            let s = formats::open::file_spacing(input, &self.open)?;
            options.view.spacing = glam::DVec3::from_array(s) * self.open.pack.max(1) as f64;
        }
        Ok(Some(options))
    }

    /// [`Self::rotated_options`] with the method `--method auto` chooses for a `dims` volume,
    /// and the method's name for the summary line.
    pub fn resolved_rotated_options(
        &self,
        dims: Dims,
    ) -> anyhow::Result<Option<(RotatedOptions, String)>> {
        let (Some(view), Some(options)) = (&self.rotated, self.rotated_options()?) else {
            return Ok(None);
        };
        let options = view.shear_warp.resolve(dims, options)?;
        Ok(Some((options, view.shear_warp.label(options.method))))
    }

    /// The picture's display units (width, height on screen) for a volume of `dims`, known
    /// before the render: the rotated grid of Ch. 5.2 or the axis view's frame.
    pub fn picture_size(&self, dims: Dims) -> anyhow::Result<(usize, usize)> {
        let (rows, cols) = match self.rotated_options()? {
            Some(options) => {
                let grid = volume::view::ViewGrid::new(dims, &options.view)?;
                (grid.rows, grid.cols)
            }
            None => {
                let (rows, cols, _) = volume::render::display_shape(dims, self.view_axis);
                (rows, cols)
            }
        };
        Ok(display::display_size(rows, cols, self.readings.orientation))
    }

    /// Fail before the render if the picture cannot be written as `ext` at this zoom.
    pub fn check_picture(&self, dims: Dims, ext: &str) -> anyhow::Result<()> {
        let (width, height) = self.picture_size(dims)?;
        let annotations = self.picture.annotations();
        if annotations.decorates() {
            // the annotated page must fit the screen: lay it out for an empty picture
            let blank = DisplayImage {
                width,
                height,
                intensity: vec![0.0; width * height],
            };
            annotate::annotated_scene(&blank, self.style.zoom, &annotations)?;
        } else if ext == "png" && !self.style.screen {
            display::viewport_pixels(width, height, self.style.zoom)?;
        } else {
            display::check_fits_screen(width, height, self.style.zoom)?;
        }
        Ok(())
    }

    /// Render one volume: the screen image and the summary line. The picture options
    /// ([`PictureOptions`]: window, exposure) apply first; then the rotated / lit renderer
    /// (Ch. 5.2) runs for a rotated view, else the streamed axis renderer (with a progress bar
    /// on a terminal when `progress`). Values chosen by `auto` are printed as the flags that
    /// reproduce them (`picture: --window LO:HI --density-scale S`).
    pub fn render(
        &self,
        source: BoxedSource,
        progress: bool,
    ) -> anyhow::Result<(DisplayImage, String)> {
        let transferred = self.picture.transfer(self, source)?;
        if let Some(flags) = &transferred.chosen {
            eprintln!("picture: {flags}");
        }
        self.render_with(transferred.source, transferred.readings, progress)
    }

    /// Render `source` with `readings` (the job's, or the exposure's): the screen image and
    /// the summary line.
    fn render_with(
        &self,
        mut source: BoxedSource,
        readings: ReportReadings,
        progress: bool,
    ) -> anyhow::Result<(DisplayImage, String)> {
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
                let rendering = if progress {
                    render_with_progress(source.as_mut(), &options)?
                } else {
                    render_source(source.as_mut(), &options, &mut |_, _| {})?
                };
                let seconds = start.elapsed().as_secs_f64().max(1e-9);
                let rate = format!("{:.1} Mvoxel/s", dims.len() as f64 / seconds / 1e6);
                (rendering, rate)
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
        vol: &formats::Volume,
        readings: ReportReadings,
    ) -> anyhow::Result<Rendering> {
        Ok(match self.resolved_rotated_options(vol.dims())? {
            Some((mut options, _label)) => {
                options.readings = readings;
                render_rotated_with_stats(vol, &options)
                    .context("rotated view")?
                    .0
            }
            None => volume::render::render_volume(
                vol,
                &RenderOptions {
                    readings,
                    view: self.view_axis,
                    ..Default::default()
                },
            )?,
        })
    }

    /// The scene encoder's options of this job's colour coordinates for a raster choice.
    pub fn scene_options(&self, raster: RunlengthArg) -> tek4115::SceneEncodeOptions {
        scene_options(raster.encoding(), self.style.color_coordinates)
    }

    /// The 4115 page of `image`: the grey raster as the report draws it, or through the
    /// palette with the annotations ([`PictureOptions`]); `.tek` and `--screen` show it.
    pub fn page(&self, image: &DisplayImage) -> anyhow::Result<scene::Scene> {
        let annotations = self.picture.annotations();
        Ok(if annotations.decorates() {
            annotate::annotated_scene(image, self.style.zoom, &annotations)?.0
        } else if let Some(palette) = &annotations.palette {
            annotate::palette_scene(image, self.style.zoom, self.style.placement, Some(palette))?
        } else {
            display::to_scene(image, self.style.zoom, self.style.placement)?
        })
    }

    /// Write `image` as `tunnelvis volume -o X.png` does (the viewport, or the whole screen;
    /// with a palette an RGB PNG, with annotations the page cut to the picture and its
    /// annotations).
    pub fn write_png(&self, image: &DisplayImage, destination: &Destination) -> anyhow::Result<()> {
        output::write_with(destination, |w| self.encode_png(image, w))
    }

    /// Encode `image` into `w` as the PNG [`Self::write_png`] writes.
    pub fn encode_png(&self, image: &DisplayImage, w: &mut impl Write) -> anyhow::Result<()> {
        let annotations = self.picture.annotations();
        if self.style.screen {
            let rgb = self.page(image)?.render_rgb();
            output::encode_png(&rgb, w)
        } else if annotations.decorates() {
            let (page, block) = annotate::annotated_scene(image, self.style.zoom, &annotations)?;
            let rgb = annotate::annotated_rgb(&page, block);
            output::encode_png(&rgb, w)
        } else if let Some(palette) = &annotations.palette {
            display::viewport_pixels(image.width, image.height, self.style.zoom)?;
            let rgb = annotate::palette_rgb(image, self.style.zoom, Some(palette));
            output::encode_png(&rgb, w)
        } else {
            let depth = if self.style.bits == 16 {
                BitDepth::Sixteen
            } else {
                BitDepth::Eight
            };
            Ok(display::encode_png(image, self.style.zoom, depth, w)?)
        }
    }

    /// Write the rendered picture as `-o` asks (`png` or `tek`, with the raster statistics and
    /// the stream summary on stderr).
    pub fn write_picture(
        &self,
        ext: &str,
        destination: &Destination,
        image: &DisplayImage,
    ) -> anyhow::Result<()> {
        if ext == "png" {
            return self.write_png(image, destination);
        }
        let scene = self.page(image)?;
        for choice in RunlengthArg::ALL {
            let stats =
                tek4115::encode_scene(&scene, &self.scene_options(choice), std::io::sink())?;
            eprintln!(
                "  raster {:<6} {:>9} bytes, {:>6} raster commands{}",
                choice.name(),
                stats.bytes,
                stats.raster_commands,
                if choice == self.style.runlength {
                    "  ← written"
                } else {
                    ""
                }
            );
        }
        let mut written = None;
        output::write_with(destination, |w| {
            written = Some(tek4115::encode_scene(
                &scene,
                &self.scene_options(self.style.runlength),
                w,
            )?);
            Ok(())
        })?;
        if let Some(stats) = written {
            eprintln!(
                "{}",
                StreamSummary {
                    bytes: stats.bytes,
                    commands: stats.commands,
                }
                .line()
            );
        }
        Ok(())
    }
}

/// Render with a progress bar (drawn only when stderr is a terminal).
fn render_with_progress(
    source: &mut dyn PlaneSource,
    options: &RenderOptions,
) -> anyhow::Result<Rendering> {
    let total = source.dims().nz as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} planes ({eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message("rendering");
    let result = render_source(source, options, &mut |done, _| {
        bar.set_position(done as u64)
    });
    bar.finish_and_clear();
    Ok(result?)
}

/// The line `volume` prints after rendering (size, obstacle units, time and rate).
pub fn render_summary(dims: Dims, rendering: &Rendering, seconds: f64, rate: &str) -> String {
    let solid = rendering
        .surface
        .iter()
        .filter(|&&s| s != volume::obstacle::NO_SURFACE)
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
