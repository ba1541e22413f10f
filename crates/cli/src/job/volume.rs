//! [`VolumeJob`]: what `tunnelvis volume` renders and how, as values — where the densities come
//! from (a file through `formats::open`, or the synthetic plume), the picture the library
//! composes from them ([`PictureJob`]: the report's readings, the view, the picture options and
//! the drawing), and the `.tek` encoding. `cmd::volume` makes it from the flags; the single
//! process, each frame of a movie (`job::movie`) and the MPI drivers (`mpi`) all take it. What
//! stays here is the CLI's: files and their notices, `--spacing file`, the progress bar, the
//! output files and the `.tek` stream.

use std::borrow::Cow;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use formats::open::{BoxedSource, Frame, OpenOptions};
use formats::synthetic::PlumeParams;
use formats::trilinear::Trilinear;
use formats::{Dims, Volume};
use indicatif::{ProgressBar, ProgressStyle};
use volume::axes::{AxesLattice, WorldLattice};
use volume::display::{self, DisplayImage};
use volume::job::{MIN_PICTURE_EDGE, PictureJob, PngPicture, RenderProgress};

use crate::flags::tek::{ColorCoordinatesArg, RunlengthArg, scene_options};
use crate::output::{self, Destination, StreamSummary};

pub use volume::job::MAX_ZOOM;

/// How the `.tek` stream is encoded.
#[derive(Debug, Clone, Copy)]
pub struct TekStyle {
    /// The `.tek` raster painting.
    pub runlength: RunlengthArg,
    /// The `.tek` colour coordinates.
    pub color_coordinates: ColorCoordinatesArg,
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
    /// The picture composed from the source (a rotated view's spacing as given, or to be
    /// read from the file: [`Self::spacing_from_file`]).
    pub picture_job: PictureJob,
    /// `--spacing file`: the input's own voxel size, times the pack factor, for the rotated
    /// view (resolved for each input).
    pub spacing_from_file: bool,
    /// How the `.tek` stream is encoded.
    pub tek: TekStyle,
}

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
    /// synthetic plume; and the dims of the lattice as opened (packed, before any resampling
    /// or upsampling of the job), which [`Self::axes_lattice`] needs.
    pub fn open_parts(&self) -> anyhow::Result<(BoxedSource, Dims)> {
        let (source, opened, _) = self.open_resampled()?;
        Ok((source, opened))
    }

    /// [`Self::open_parts`], and whether the input was resampled from a curvilinear grid
    /// (which then gets the automatic upsampling, [`Self::at_least_min_edge`]).
    fn open_resampled(&self) -> anyhow::Result<(BoxedSource, Dims, bool)> {
        if let Some(params) = &self.synthetic {
            let opened =
                formats::open::compose(Box::new(formats::synthetic::plume(params)), &self.open)?;
            let dims = opened.dims();
            return Ok((self.resized(opened)?, dims, false));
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
        let opened = source.dims();
        let source = self.resized(source)?;
        if resampled {
            return Ok((self.at_least_min_edge(source, true)?, opened, true));
        }
        Ok((source, opened, false))
    }

    /// The density and, with `--color-by ARRAY`, the values of C on the same lattice: opened by
    /// `formats::values::open_values` (the array of the same file, a PLOT3D Q variable, or a
    /// second raw file; the density's mask and packing) and then resampled and upsampled as the
    /// density is (`--resample`, `--upsample`, the automatic upsampling of resampled
    /// curvilinear input), so that C lies node on node with the density.
    pub fn open_with_values(&self) -> anyhow::Result<(BoxedSource, Dims, Option<BoxedSource>)> {
        let (source, opened, resampled) = self.open_resampled()?;
        let Some(color_by) = &self.picture_job.picture.color_by else {
            return Ok((source, opened, None));
        };
        if self.synthetic.is_some() {
            anyhow::bail!(
                "--color-by {}: the synthetic plume has one array; give a VTK, .vti, PLOT3D or raw file",
                color_by.name
            );
        }
        let input = self
            .input
            .as_ref()
            .context("--color-by needs an input file")?;
        let values = formats::values::open_values(input, &color_by.name, &self.open)?;
        let values = self.resize(values, false)?;
        let values = if resampled {
            self.at_least_min_edge(values, false)?
        } else {
            values
        };
        Ok((source, opened, Some(values)))
    }

    /// What `--axes` labels: the rendered lattice (`rendered` dims) with world coordinates —
    /// the input's own ([`formats::open::file_lattice`]: `.vti`, uniform VTK, the resampling
    /// lattice of PLOT3D and curvilinear VTK) or sample indices (raw input, the synthetic
    /// plume, uneven rectilinear grids), packed as `--pack` packs (whole blocks), then
    /// stretched node on node onto the rendered lattice (`--resample`, `--upsample` and the
    /// automatic upsampling keep the first and last samples in place).
    pub fn axes_lattice(&self, opened: Dims, rendered: Dims) -> anyhow::Result<AxesLattice> {
        let file = match (&self.input, &self.synthetic) {
            (Some(input), None) => formats::open::file_lattice(input, &self.open)?,
            _ => None,
        };
        let world = match file {
            Some(l) => WorldLattice::xyz(l.origin, l.spacing),
            None => WorldLattice::index_space(),
        }
        .packed(self.open.pack);
        Ok(AxesLattice {
            dims: rendered,
            world: world.resampled(opened, rendered),
        })
    }

    /// Issue 24: a curvilinear input that reports its resampling (PLOT3D) onto its default
    /// lattice is upsampled trilinearly K× (`PictureJob::min_edge_upsample`; 0, the points
    /// outside the grid, kept out of the blend: [`Trilinear::outside_empty`]) so that the
    /// picture's long side is at least [`MIN_PICTURE_EDGE`] pixels; a line says so.
    /// `--resample` or `--upsample` chooses instead (then nothing changes).
    fn at_least_min_edge(&self, source: BoxedSource, say: bool) -> anyhow::Result<BoxedSource> {
        if self.open.resample.lattice.is_some() {
            return Ok(source);
        }
        let from = source.dims();
        let Some((k, dims)) = self.resolved()?.min_edge_upsample(from)? else {
            return Ok(source);
        };
        if say {
            eprintln!(
                "upsampled the resampled {}×{}×{} lattice {k}× onto {}×{}×{} (trilinear) for a picture of at least {MIN_PICTURE_EDGE} pixels; --resample or --upsample chooses",
                from.nx, from.ny, from.nz, dims.nx, dims.ny, dims.nz
            );
        }
        Ok(Box::new(Trilinear::outside_empty(source, dims)))
    }

    /// `source` on the lattice the job asks for: `--resample NX,NY,NZ` for an input that is
    /// a lattice already (PLOT3D and curvilinear VTK are resampled by `formats::open`, and
    /// then have these dims), then `--upsample K`; both trilinear and streamed
    /// ([`formats::trilinear`]).
    pub fn resized(&self, source: BoxedSource) -> anyhow::Result<BoxedSource> {
        self.resize(source, true)
    }

    /// [`Self::resized`], saying so on stderr when `say`.
    fn resize(&self, source: BoxedSource, say: bool) -> anyhow::Result<BoxedSource> {
        let mut source = source;
        if let Some([nx, ny, nz]) = self.open.resample.lattice
            && source.dims().tuple() != (nx, ny, nz)
        {
            let from = source.dims();
            let dims = Dims::new(nx, ny, nz)?;
            if say {
                eprintln!(
                    "resampled the {}×{}×{} lattice onto {nx}×{ny}×{nz} (trilinear)",
                    from.nx, from.ny, from.nz
                );
            }
            source = Box::new(Trilinear::new(source, dims));
        }
        Ok(self.picture_job.upsampled(source)?)
    }

    /// A generated plume volume composed with the adapters the job asks for (as a file would
    /// be).
    /// Also the dims as opened (for [`Self::axes_lattice`]).
    pub fn open_plume_parts(&self, plume: Volume) -> anyhow::Result<(BoxedSource, Dims)> {
        let opened = formats::open::compose(Box::new(plume), &self.open)?;
        let dims = opened.dims();
        Ok((self.resized(opened)?, dims))
    }

    /// One frame of a sequence (a file, or a frame of a multi-frame raw file), and the dims as
    /// opened (for [`Self::axes_lattice`]).
    pub fn open_frame_parts(&self, frame: &Frame) -> anyhow::Result<(BoxedSource, Dims)> {
        let opened = formats::open::open_frame(frame, &self.open, &mut output::print_notice)?;
        let dims = opened.dims();
        Ok((self.resized(opened)?, dims))
    }

    /// The library's picture job for this job's input: `--spacing file` read from it.
    pub fn resolved(&self) -> anyhow::Result<Cow<'_, PictureJob>> {
        let Some(view) = &self.picture_job.rotated else {
            return Ok(Cow::Borrowed(&self.picture_job));
        };
        if !self.spacing_from_file {
            return Ok(Cow::Borrowed(&self.picture_job));
        }
        let input = self
            .input
            .as_ref()
            .context("--spacing file needs an input file (VTK legacy or .vti)")?;
        let s = formats::open::file_spacing(input, &self.open)?;
        let mut view = *view;
        view.options.view.spacing = glam::DVec3::from_array(s) * self.open.pack.max(1) as f64;
        let mut job = self.picture_job.clone();
        job.rotated = Some(view);
        Ok(Cow::Owned(job))
    }

    /// The rotated view's options with the method `--method auto` chooses for a `dims` volume,
    /// and the method's name for the summary line (the MPI driver's).
    #[cfg(feature = "mpi")]
    pub fn resolved_rotated_options(
        &self,
        dims: Dims,
    ) -> anyhow::Result<Option<(volume::rotated::RotatedOptions, String)>> {
        Ok(self.resolved()?.resolved_rotated_options(dims)?)
    }

    /// Fail before the render if the picture cannot be written as `ext` at this zoom.
    pub fn check_picture(&self, dims: Dims, ext: &str) -> anyhow::Result<()> {
        Ok(self.resolved()?.check_picture(dims, ext == "png")?)
    }

    /// Render one volume: the screen image and the summary line (`PictureJob::render`), with
    /// a progress bar on a terminal when `progress`. Values chosen by `auto` are printed as
    /// the flags that reproduce them (`picture: --window LO:HI --density-scale S`).
    pub fn render(
        &self,
        source: BoxedSource,
        progress: bool,
    ) -> anyhow::Result<(DisplayImage, String)> {
        let mut bar = PlanesBar {
            shown: progress,
            bar: None,
        };
        Ok(self.resolved()?.render(source, &mut bar)?)
    }

    /// [`Self::render`] of the density tinted by `values` (`--color-by`,
    /// `PictureJob::render_color_by`); the range of C used becomes the colour bar's.
    pub fn render_color_by(
        &mut self,
        source: BoxedSource,
        values: BoxedSource,
        progress: bool,
    ) -> anyhow::Result<(DisplayImage, String)> {
        let mut bar = PlanesBar {
            shown: progress,
            bar: None,
        };
        let (image, summary, range) = self.resolved()?.render_color_by(source, values, &mut bar)?;
        if let Some(c) = self.picture_job.picture.color_by.as_mut() {
            c.range = Some(range);
        }
        Ok((image, summary))
    }

    /// The scene encoder's options of this job's colour coordinates for a raster choice.
    pub fn scene_options(&self, raster: RunlengthArg) -> tek4115::SceneEncodeOptions {
        scene_options(raster.encoding(), self.tek.color_coordinates)
    }

    /// Write `image` as `tunnelvis volume -o X.png` does (the viewport, or the whole screen;
    /// with a palette an RGB PNG, with annotations the page cut to the picture and its
    /// annotations).
    pub fn write_png(&self, image: &DisplayImage, destination: &Destination) -> anyhow::Result<()> {
        output::write_with(destination, |w| self.encode_png(image, w))
    }

    /// Encode `image` into `w` as the PNG [`Self::write_png`] writes.
    pub fn encode_png(&self, image: &DisplayImage, w: &mut impl Write) -> anyhow::Result<()> {
        match self.resolved()?.png_picture(image)? {
            PngPicture::Rgb(rgb) => output::encode_png(&rgb, w),
            PngPicture::Grey(depth) => Ok(display::encode_png(
                image,
                self.picture_job.drawing.zoom,
                depth,
                w,
            )?),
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
        let scene = self.resolved()?.page(image)?;
        for choice in RunlengthArg::ALL {
            let stats =
                tek4115::encode_scene(&scene, &self.scene_options(choice), std::io::sink())?;
            eprintln!(
                "  raster {:<6} {:>9} bytes, {:>6} raster commands{}",
                choice.name(),
                stats.bytes,
                stats.raster_commands,
                if choice == self.tek.runlength {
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
                &self.scene_options(self.tek.runlength),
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

/// The CLI's [`RenderProgress`]: the values `auto` chose on stderr, and (when `shown`) a bar
/// of the streamed planes, drawn only when stderr is a terminal.
struct PlanesBar {
    shown: bool,
    bar: Option<ProgressBar>,
}

impl RenderProgress for PlanesBar {
    fn chosen(&mut self, flags: &str) {
        eprintln!("picture: {flags}");
    }

    fn start(&mut self, planes: usize) {
        if !self.shown {
            return;
        }
        let bar = ProgressBar::new(planes as u64);
        bar.set_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} planes ({eta})")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_message("rendering");
        self.bar = Some(bar);
    }

    fn advance(&mut self, done: usize) {
        if let Some(bar) = &self.bar {
            bar.set_position(done as u64);
        }
    }

    fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}
