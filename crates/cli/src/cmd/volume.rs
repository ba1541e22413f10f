//! `tunnelvis volume`: render a particle-density volume with solid obstacles (report Ch. 3–4)
//! to PNG (the viewport, 8- or 16-bit grey, or the whole 1280×1024 screen) or to a Tektronix
//! 4115 stream (`.tek`) painted with RUNLENGTH WRITE.
//!
//! Inputs, all opened by `formats::open`: the report's raw format (`--dims`, `--type`,
//! `--endian`; read plane by plane, so memory does not grow with NZ along ±z — along ±x/±y the
//! picture, and the column state with it, grows with NZ), VTK legacy `.vtk` and VTK XML `.vti`
//! (read whole), or a synthetic smoke plume (`--synthetic sphere`). Obstacles: +∞ in f32 data, a `--sentinel`
//! sample value, a mask volume (`--obstacle mask.raw` or `--obstacle-array NAME` in a VTK file),
//! or `--obstacle-threshold`. Every model choice is a flag whose default is the report's literal
//! reading (`volume::model`).

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::ValueEnum;
use formats::Dims;
use formats::open::{BoxedSource, MaskSource, OpenOptions};
use formats::raw::{Endian, SampleType};
use formats::source::PlaneSource;
use formats::synthetic::{Body, PlumeParams};
use indicatif::{ProgressBar, ProgressStyle};
use volume::display::{self, BitDepth, DisplayImage, Placement};
use volume::model::{FacetHeights, ObstacleLight, Orientation, PlaneCount, ReportReadings};
use volume::render::{Axis, RenderOptions, Rendering, ViewAxis, render_source};

use crate::output::{self, Destination, StreamSummary};

/// Arguments of `tunnelvis volume`.
#[derive(clap::Args, Debug, Clone)]
pub struct VolumeArgs {
    /// Density volume: raw samples (needs --dims), `.vtk` (legacy) or `.vti` (XML ImageData).
    /// Omit it with --synthetic.
    pub input: Option<PathBuf>,
    /// Output: `.png` (viewport, or the whole screen with --screen) or `.tek` (4115 stream;
    /// `-` for standard output).
    #[arg(short, long, required_unless_present = "port", conflicts_with = "port")]
    pub output: Option<PathBuf>,
    /// Send the .tek stream to a serial port instead of -o (send while rendering).
    #[command(flatten)]
    pub serial: crate::serial_args::SerialArgs,
    /// Raw dimensions NX,NY,NZ (i fastest, then j, then k), each 1 … 2³² − 2; the file must hold
    /// exactly NX·NY·NZ samples.
    #[arg(long, value_name = "NX,NY,NZ", value_parser = parse_dims)]
    pub dims: Option<Dims>,
    /// Raw sample type.
    #[arg(long = "type", value_enum, default_value = "f32")]
    pub sample: SampleArg,
    /// Raw byte order.
    #[arg(long, value_enum, default_value = "little")]
    pub endian: EndianArg,
    /// A raw sample value that marks an obstacle voxel (besides +∞ in f32 data), e.g. 255 for
    /// u8 data. Raw input only; NaN is rejected (it equals no sample).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_not_nan)]
    pub sentinel: Option<f32>,
    /// Read negative densities as 0 (CFD round-off such as −5e−16) instead of failing; NaN is
    /// always an error.
    #[arg(long)]
    pub clamp_negative: bool,
    /// VTK array holding the densities (default: the first SCALARS / the Scalars attribute).
    #[arg(long)]
    pub array: Option<String>,
    /// Raw obstacle mask with the same dimensions (solid where non-zero, or = --solid-value).
    #[arg(long)]
    pub obstacle: Option<PathBuf>,
    /// Sample type of the raw obstacle mask.
    #[arg(long, value_enum, default_value = "u8")]
    pub obstacle_type: SampleArg,
    /// VTK array used as the obstacle mask (e.g. `vpor` with --solid-value 0 for kitchen.vtk).
    #[arg(long)]
    pub obstacle_array: Option<String>,
    /// Mask value meaning solid (default: any non-zero value is solid); not NaN.
    #[arg(long, allow_negative_numbers = true, value_parser = parse_not_nan)]
    pub solid_value: Option<f32>,
    /// Densities at or above this value are solid; not NaN.
    #[arg(long, value_parser = parse_not_nan)]
    pub obstacle_threshold: Option<f32>,
    /// Generate the demo's smoke plume past this body instead of reading a file.
    #[arg(long, value_enum)]
    pub synthetic: Option<BodyArg>,
    /// Edge of the synthetic volume, 4–512 (memory: about 5 × 4 × size³ bytes while tracing).
    #[arg(long, default_value_t = 150, value_parser = parse_size)]
    pub size: usize,
    /// Seed of the synthetic plume.
    #[arg(long, default_value_t = 1985)]
    pub seed: u64,
    /// Time of the synthetic plume as a fraction (0, 1] of its full release (Ch. 5.3: the
    /// smoke advancing; `animate --synthetic` renders frame f of F at (f + 1)/F).
    #[arg(long, default_value_t = 1.0)]
    pub advance: f64,
    /// α, reflection coefficient of one plane (report: 0.005).
    #[arg(long, default_value_t = 0.005)]
    pub alpha: f64,
    /// a, approximation coefficient of Eq. 3.1 (report: 1.0).
    #[arg(long, default_value_t = 1.0)]
    pub approx: f64,
    /// Multiply every density by this before Eq. 3.1 (N = ⌊s·D/a⌋), for data in other units.
    #[arg(long, alias = "scale", default_value_t = 1.0)]
    pub density_scale: f64,
    /// Source intensity in grey levels (report: white, 255).
    #[arg(long, default_value_t = 255.0)]
    pub intensity: f64,
    /// A5 option: fractional plane counts N = D/a (default: the report's floor).
    #[arg(long)]
    pub fractional_planes: bool,
    /// A3 option: dim reflected light on its way back through the cubes in front.
    #[arg(long)]
    pub return_attenuation: bool,
    /// A8: facets from the 2×2 averaged T (report) or from S.
    #[arg(long, value_enum, default_value = "t")]
    pub facets: FacetArg,
    /// σ of the Torrance–Sparrow facet Gaussian, radians (A11).
    #[arg(long, default_value_t = volume::model::DEFAULT_SIGMA)]
    pub sigma: f64,
    /// w₁ (A11).
    #[arg(long, default_value_t = 1.0)]
    pub w1: f64,
    /// w₂ (A11; default σ√(2π), so the peak gain is w₁).
    #[arg(long)]
    pub w2: Option<f64>,
    /// β_c in degrees: facets at or beyond it reflect nothing (A10).
    #[arg(long, default_value_t = 90.0)]
    pub cutoff_degrees: f64,
    /// A12: the obstacle reflects the light transmitted by the particles in front (report) or
    /// the source light.
    #[arg(long, value_enum, default_value = "transmitted")]
    pub obstacle_light: LightArg,
    /// Axis the light and eye look along: z (report), x, y, or -z, -x, -y from the far side.
    #[arg(long, default_value = "z", value_parser = parse_axis, allow_hyphen_values = true)]
    pub view_axis: ViewAxis,
    /// Display orientation: `rows` (report Ch. 4: i down the rows, j across) or `xy` (i right,
    /// j up).
    #[arg(long, value_enum, default_value = "rows")]
    pub orientation: OrientationArg,
    /// Pixels per display unit, 1–1024 (report: 3 → 150 units make a 450×450 viewport). The
    /// picture must fit the 1280×1024 screen (.tek, --screen) or 32768×32768 pixels (PNG
    /// viewport); checked before rendering.
    #[arg(long, default_value_t = 3, value_parser = parse_zoom)]
    pub zoom: usize,
    /// Ch. 5.1 "pack data": average P×P×P blocks into one cube first (P ≥ 1).
    #[arg(long, default_value_t = 1, value_parser = parse_pack)]
    pub pack: usize,
    /// PNG bits per grey sample.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u8).range(8..=16))]
    pub bits: u8,
    /// PNG of the whole 1280×1024 screen (the direct render of the .tek scene) instead of the
    /// viewport alone.
    #[arg(long)]
    pub screen: bool,
    /// Raster painting in .tek output: `report` = RUNLENGTH WRITE of 50 display units per command
    /// (Ch. 3.2), `rows` = one RUNLENGTH WRITE per row with maximal runs, `auto` = per row
    /// whichever of RASTER WRITE and RUNLENGTH WRITE is fewer bytes.
    #[arg(long, value_enum, default_value = "report")]
    pub runlength: RunlengthArg,
    /// Colour coordinates of the .tek colour map: `percent` RGB 0–100 (colour-mode code 1,
    /// which every 4100-series terminal accepts; greys within one level) or `machine` RGB 0–255
    /// (the report's "[255, 255, 255]", exact greys).
    #[arg(long, value_enum, default_value = "percent")]
    pub color_coordinates: ColorCoordinatesArg,
    /// Raster placement on the screen.
    #[arg(long, value_enum, default_value = "centre")]
    pub placement: PlacementArg,
    /// PLOT3D input (a grid with --q or --function) and resampling flags.
    #[command(flatten)]
    pub plot3d: crate::cmd::plot3d_input::Plot3dArgs,
    /// Rotated views and a separate light (report Ch. 5.2).
    #[command(flatten)]
    pub chapter5: super::volume_view::ViewFlags,
    /// Run distributed under `mpirun -np N` / `srun` (issue 14, docs/mpi.md): `volume` splits
    /// the volume into k-slabs of 64-plane bricks over the ranks and composes them (sort-last);
    /// `animate` renders frame f on rank f mod N. Needs a build with
    /// `cargo build --release -p tunnelvis --features mpi`.
    #[arg(long)]
    pub mpi: bool,
}

/// Raw sample type.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SampleArg {
    /// 32-bit float.
    F32,
    /// Unsigned byte.
    U8,
    /// Unsigned 16-bit.
    U16,
}

/// Byte order.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum EndianArg {
    /// Little-endian.
    Little,
    /// Big-endian.
    Big,
}

/// Synthetic body.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum BodyArg {
    /// A sphere.
    Sphere,
    /// A cylinder along k.
    Cylinder,
    /// No body.
    None,
}

/// Facet heights.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum FacetArg {
    /// The 2×2 average T.
    T,
    /// The depths S.
    S,
}

/// Light reaching the obstacle.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum LightArg {
    /// Iₜ at the surface.
    Transmitted,
    /// The source intensity.
    Source,
}

/// Display orientation.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum OrientationArg {
    /// i rows from the top, j columns from the left.
    Rows,
    /// i right, j up.
    Xy,
}

/// Raster encoding of the .tek stream.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum RunlengthArg {
    /// 50 display units per RUNLENGTH WRITE.
    Report,
    /// One RUNLENGTH WRITE per row, maximal runs.
    Rows,
    /// Fewer bytes of RASTER WRITE / RUNLENGTH WRITE per row.
    Auto,
}

/// Colour coordinates.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ColorCoordinatesArg {
    /// Machine RGB 0–255.
    Machine,
    /// RGB percent.
    Percent,
}

/// Raster placement.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum PlacementArg {
    /// Centred on the screen.
    Centre,
    /// Lower-left corner.
    LowerLeft,
}

fn parse_dims(s: &str) -> Result<Dims, String> {
    let v: Vec<usize> = s
        .split([',', 'x', '×'])
        .map(|t| t.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{s:?}: expected NX,NY,NZ (positive integers)"))?;
    if v.len() != 3 {
        return Err(format!("{s:?}: expected three numbers NX,NY,NZ"));
    }
    Dims::new(v[0], v[1], v[2]).map_err(|e| e.to_string())
}

fn parse_zoom(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(z) if (1..=MAX_ZOOM).contains(&z) => Ok(z),
        _ => Err(format!("{s:?}: expected a zoom from 1 to {MAX_ZOOM}")),
    }
}

fn parse_pack(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(p) if p >= 1 => Ok(p),
        _ => Err(format!("{s:?}: expected a pack factor of at least 1")),
    }
}

fn parse_size(s: &str) -> Result<usize, String> {
    let max = formats::synthetic::MAX_SIZE;
    match s.parse::<usize>() {
        Ok(n) if (4..=max).contains(&n) => Ok(n),
        _ => Err(format!(
            "{s:?}: expected a synthetic volume edge from 4 to {max}"
        )),
    }
}

fn parse_not_nan(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if v.is_nan() => Err(format!("{s:?}: NaN equals no sample; give a number")),
        Ok(v) => Ok(v),
        Err(_) => Err(format!("{s:?}: expected a number")),
    }
}

fn parse_axis(s: &str) -> Result<ViewAxis, String> {
    let (reversed, name) = match s.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, s.strip_prefix('+').unwrap_or(s)),
    };
    let axis = match name {
        "x" | "i" => Axis::X,
        "y" | "j" => Axis::Y,
        "z" | "k" => Axis::Z,
        _ => return Err(format!("{s:?}: expected x, y, z, -x, -y or -z")),
    };
    Ok(ViewAxis { axis, reversed })
}

/// The raw sample type of a `--type` choice.
pub fn sample_type(s: SampleArg) -> SampleType {
    match s {
        SampleArg::F32 => SampleType::F32,
        SampleArg::U8 => SampleType::U8,
        SampleArg::U16 => SampleType::U16,
    }
}

impl VolumeArgs {
    /// The model parameters these flags select.
    pub fn readings(&self) -> ReportReadings {
        ReportReadings {
            alpha: self.alpha,
            approx: self.approx,
            density_scale: self.density_scale,
            source: self.intensity,
            planes: if self.fractional_planes {
                PlaneCount::Fractional
            } else {
                PlaneCount::Floor
            },
            return_attenuation: self.return_attenuation,
            facets: match self.facets {
                FacetArg::T => FacetHeights::Smoothed,
                FacetArg::S => FacetHeights::Surface,
            },
            sigma: self.sigma,
            w1: self.w1,
            w2: self
                .w2
                .unwrap_or_else(|| volume::model::unit_peak_w2(self.sigma)),
            cutoff: self.cutoff_degrees.to_radians(),
            obstacle_light: match self.obstacle_light {
                LightArg::Transmitted => ObstacleLight::Transmitted,
                LightArg::Source => ObstacleLight::Source,
            },
            orientation: match self.orientation {
                OrientationArg::Rows => Orientation::IRowsJColumns,
                OrientationArg::Xy => Orientation::IRightJUp,
            },
        }
    }
}

/// The library's open options for these flags.
pub(crate) fn open_options(args: &VolumeArgs) -> OpenOptions {
    OpenOptions {
        format: None,
        dims: args.dims,
        sample: sample_type(args.sample),
        endian: match args.endian {
            EndianArg::Little => Endian::Little,
            EndianArg::Big => Endian::Big,
        },
        array: args.array.clone(),
        sentinel: args.sentinel,
        clamp_negative: args.clamp_negative,
        mask: match (&args.obstacle, &args.obstacle_array) {
            (Some(path), _) => Some(MaskSource::RawFile {
                path: path.clone(),
                sample: sample_type(args.obstacle_type),
            }),
            (None, Some(name)) => Some(MaskSource::Array(name.clone())),
            (None, None) => None,
        },
        solid_value: args.solid_value,
        threshold: args.obstacle_threshold,
        pack: args.pack,
        plot3d: args.plot3d.options(),
        resample: args.plot3d.resample_options(),
    }
}

/// The synthetic plume that `--synthetic`, `--size`, `--seed` and `--advance` describe, after
/// the checks of the flags that go with it; `None` without `--synthetic`.
pub(crate) fn synthetic_params(args: &VolumeArgs) -> anyhow::Result<Option<PlumeParams>> {
    if args.obstacle.is_some() && args.obstacle_array.is_some() {
        bail!("give either --obstacle FILE or --obstacle-array NAME, not both");
    }
    let Some(body) = args.synthetic else {
        return Ok(None);
    };
    if args.input.is_some() {
        bail!("give either an input file or --synthetic, not both");
    }
    if args.obstacle_array.is_some() {
        bail!("--obstacle-array: the synthetic plume has no named arrays");
    }
    Ok(Some(PlumeParams {
        size: args.size,
        seed: args.seed,
        advance: args.advance,
        body: match body {
            BodyArg::Sphere => Body::Sphere,
            BodyArg::Cylinder => Body::Cylinder,
            BodyArg::None => Body::None,
        },
        ..Default::default()
    }))
}

/// A generated plume volume composed with the adapters the flags ask for (as a file would be).
pub(crate) fn open_synthetic(
    args: &VolumeArgs,
    plume: formats::Volume,
) -> anyhow::Result<BoxedSource> {
    let base: BoxedSource = Box::new(plume);
    Ok(formats::open::compose(base, &open_options(args))?)
}

/// Build the plane source the flags describe: `formats::open` for a file (every format it
/// detects, PLOT3D and curvilinear VTK resampled as the flags say), the plume composed with the
/// same adapters for `--synthetic`.
pub(crate) fn open_source(args: &VolumeArgs) -> anyhow::Result<BoxedSource> {
    if let Some(params) = synthetic_params(args)? {
        return open_synthetic(args, formats::synthetic::plume(&params));
    }
    let input = args
        .input
        .as_ref()
        .context("no input: give a volume file or --synthetic sphere|cylinder|none")?;
    Ok(formats::open_with(
        input,
        &open_options(args),
        &mut crate::cmd::plot3d_input::print_notice,
    )?)
}

/// Render with a progress bar (drawn only when stderr is a terminal).
pub fn render_with_progress(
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

/// The encoder options for a raster encoding choice.
pub fn scene_options(
    runlength: RunlengthArg,
    coords: ColorCoordinatesArg,
) -> tek4115::SceneEncodeOptions {
    let mut o = tek4115::SceneEncodeOptions {
        raster: match runlength {
            RunlengthArg::Report => tek4115::encoder::RasterEncoding::Runlength {
                max_runs_per_command: Some(REPORT_UNITS_PER_COMMAND),
            },
            RunlengthArg::Rows => tek4115::encoder::RasterEncoding::Runlength {
                max_runs_per_command: None,
            },
            RunlengthArg::Auto => tek4115::encoder::RasterEncoding::Auto,
        },
        ..Default::default()
    };
    o.encoder.color_coordinates = match coords {
        ColorCoordinatesArg::Machine => tek4115::encoder::ColorCoordinates::MachineRgb,
        ColorCoordinatesArg::Percent => tek4115::encoder::ColorCoordinates::RgbPercent,
    };
    o
}

/// Report Ch. 3.2: "RUNLENGTH WRITE is used to paint 50 display units at a time".
pub const REPORT_UNITS_PER_COMMAND: usize = 50;

/// Largest `--zoom`: a display unit of more pixels than the screen's height cannot be shown
/// (`.tek`, `--screen`), and the viewport PNG is bounded by [`display::MAX_VIEWPORT_EDGE`].
pub const MAX_ZOOM: usize = 1024;

/// Check the output path (or `--port`), its extension and the flag combination before any long
/// work; returns the output type (`png` or `tek`) and where it goes.
pub(crate) fn check_output_and_flags(args: &VolumeArgs) -> anyhow::Result<(String, Destination)> {
    let (ext, destination) = match args.output.as_deref() {
        Some(p) if p.as_os_str() != "-" && output::extension(p) != "tek" => (
            output::check_output(p, &["png", "tek"], Some("tek"))?,
            Destination::from_arg(p),
        ),
        // `.tek` to a file, standard output or a port
        path => ("tek".to_string(), Destination::for_tek(path, &args.serial)?),
    };
    check_flags(args, &ext)?;
    Ok((ext, destination))
}

/// The flag combinations that depend on the output type (`png` or `tek`).
pub(crate) fn check_flags(args: &VolumeArgs, ext: &str) -> anyhow::Result<()> {
    if ext == "tek" && args.screen {
        bail!("--screen applies to .png output (a .tek stream always paints the whole screen)");
    }
    if args.bits != 8 && (ext == "tek" || args.screen) {
        bail!(
            "--bits {}: only the viewport PNG has 16-bit samples (the .tek stream and --screen use the terminal's 256 grey levels)",
            args.bits
        );
    }
    Ok(())
}

/// The file's own voxel spacing for `--spacing file` (VTK legacy: the axis steps, which must be
/// uniform; `.vti`: its Spacing), times the pack factor.
pub(crate) fn file_spacing(args: &VolumeArgs) -> anyhow::Result<glam::DVec3> {
    let input = args
        .input
        .as_ref()
        .context("--spacing file needs an input file (VTK legacy or .vti)")?;
    let s = formats::open::file_spacing(input, &open_options(args))?;
    Ok(glam::DVec3::from_array(s) * args.pack.max(1) as f64)
}

/// The picture's display units (width, height on screen) for these flags, known before the
/// render: the rotated grid of Ch. 5.2 or the axis view's frame.
pub(crate) fn picture_size(args: &VolumeArgs, dims: Dims) -> anyhow::Result<(usize, usize)> {
    let readings = args.readings();
    let (rows, cols) = if args.chapter5.active() {
        let options = args.chapter5.options(readings, || file_spacing(args))?;
        let grid = volume::view::ViewGrid::new(dims, &options.view)?;
        (grid.rows, grid.cols)
    } else {
        let (rows, cols, _) = volume::render::display_shape(dims, args.view_axis);
        (rows, cols)
    };
    Ok(display::display_size(rows, cols, readings.orientation))
}

/// Fail before the render if the picture cannot be written as `ext` at this zoom.
pub(crate) fn check_picture(args: &VolumeArgs, dims: Dims, ext: &str) -> anyhow::Result<()> {
    let (width, height) = picture_size(args, dims)?;
    if ext == "png" && !args.screen {
        display::viewport_pixels(width, height, args.zoom)?;
    } else {
        display::check_fits_screen(width, height, args.zoom)?;
    }
    Ok(())
}

/// Render one volume with these flags: the screen image and the summary line. The rotated /
/// lit renderer (Ch. 5.2) runs when any of its flags is given, else the streamed axis renderer.
pub(crate) fn render_image(
    args: &VolumeArgs,
    mut source: BoxedSource,
    progress: bool,
) -> anyhow::Result<(DisplayImage, String)> {
    let readings = args.readings();
    readings.validate()?;
    let dims = source.dims();
    let start = std::time::Instant::now();
    let (rendering, rate) = if args.chapter5.active() {
        let options = args.chapter5.options(readings, || file_spacing(args))?;
        let (rendering, stats) = super::volume_view::render(source.as_mut(), &options)?;
        let seconds = start.elapsed().as_secs_f64().max(1e-9);
        let rate = format!(
            "{:.1} M samples/s over {} rays",
            stats.samples as f64 / seconds / 1e6,
            stats.rays
        );
        (rendering, rate)
    } else {
        let options = RenderOptions {
            readings,
            view: args.view_axis,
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
    };
    let seconds = start.elapsed().as_secs_f64();
    let summary = render_summary(dims, &rendering, seconds, &rate);
    Ok((DisplayImage::from_owned_rendering(rendering), summary))
}

/// The line `volume` prints after rendering (size, obstacle units, time and rate).
pub(crate) fn render_summary(
    dims: Dims,
    rendering: &Rendering,
    seconds: f64,
    rate: &str,
) -> String {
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

/// Where the flags place the raster on the screen.
pub(crate) fn placement(args: &VolumeArgs) -> Placement {
    match args.placement {
        PlacementArg::Centre => Placement::Centred,
        PlacementArg::LowerLeft => Placement::LowerLeft,
    }
}

/// Write `image` as `tunnelvis volume -o X.png` does (the viewport, or --screen).
pub(crate) fn write_png_output(
    args: &VolumeArgs,
    image: &DisplayImage,
    destination: &Destination,
) -> anyhow::Result<()> {
    if args.screen {
        let scene = display::to_scene(image, args.zoom, placement(args))?;
        let rgb = scene.render_rgb();
        output::write_with(destination, |w| output::encode_png(&rgb, w))?;
    } else {
        let depth = if args.bits == 16 {
            BitDepth::Sixteen
        } else {
            BitDepth::Eight
        };
        output::write_with(destination, |w| {
            Ok(display::encode_png(image, args.zoom, depth, w)?)
        })?;
    }
    Ok(())
}

/// Run `tunnelvis volume`.
pub fn run(args: VolumeArgs) -> anyhow::Result<()> {
    if args.mpi {
        return crate::mpi::volume(args);
    }
    let (ext, destination) = check_output_and_flags(&args)?;
    let readings = args.readings();
    readings.validate()?;
    let source = open_source(&args)?;
    let dims = source.dims();
    // The picture's size is known before the render: fail now, not after it.
    check_picture(&args, dims, &ext)?;
    let (image, summary) = render_image(&args, source, true)?;
    eprintln!("{summary}");
    write_picture(&args, &ext, &destination, &image)
}

/// Write the rendered picture as `-o` asks (`png` or `tek`, with the raster statistics and the
/// stream summary on stderr); shared with `volume --mpi`'s rank 0.
pub(crate) fn write_picture(
    args: &VolumeArgs,
    ext: &str,
    destination: &Destination,
    image: &DisplayImage,
) -> anyhow::Result<()> {
    let placement = placement(args);
    if ext == "png" {
        return write_png_output(args, image, destination);
    }
    let scene = display::to_scene(image, args.zoom, placement)?;
    for choice in [RunlengthArg::Report, RunlengthArg::Rows, RunlengthArg::Auto] {
        let stats = tek4115::encode_scene(
            &scene,
            &scene_options(choice, args.color_coordinates),
            std::io::sink(),
        )?;
        eprintln!(
            "  raster {:<6} {:>9} bytes, {:>6} raster commands{}",
            format!("{choice:?}").to_lowercase(),
            stats.bytes,
            stats.raster_commands,
            if choice == args.runlength {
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
            &scene_options(args.runlength, args.color_coordinates),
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
