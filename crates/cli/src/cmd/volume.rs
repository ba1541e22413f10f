//! `tunnelvis volume`: render a particle-density volume with solid obstacles (report Ch. 3–4)
//! to PNG (the viewport, 8- or 16-bit grey, or the whole 1280×1024 screen) or to a Tektronix
//! 4115 stream (`.tek`) painted with RUNLENGTH WRITE.
//!
//! Inputs: the report's raw format (`--dims`, `--type`, `--endian`; read plane by plane, so
//! memory does not grow with NZ), VTK legacy `.vtk` and VTK XML `.vti` (read whole), or a
//! synthetic smoke plume (`--synthetic sphere`). Obstacles: +∞ in f32 data, a `--sentinel`
//! sample value, a mask volume (`--obstacle mask.raw` or `--obstacle-array NAME` in a VTK file),
//! or `--obstacle-threshold`. Every model choice is a flag whose default is the report's literal
//! reading (`volume::model`).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use volume::display::{self, BitDepth, DisplayImage, Placement};
use volume::model::{FacetHeights, ObstacleLight, Orientation, PlaneCount, ReportReadings};
use volume::raw::{Endian, RawFormat, RawReader, SampleType};
use volume::render::{Axis, RenderOptions, Rendering, ViewAxis, render_source};
use volume::source::{MaskedObstacles, Packed, PlaneSource, ThresholdObstacles, Volume};
use volume::synthetic::{Body, PlumeParams};
use volume::{Dims, vti, vtk_legacy};

/// Arguments of `tunnelvis volume`.
#[derive(clap::Args, Debug, Clone)]
pub struct VolumeArgs {
    /// Density volume: raw samples (needs --dims), `.vtk` (legacy) or `.vti` (XML ImageData).
    /// Omit it with --synthetic.
    pub input: Option<PathBuf>,
    /// Output: `.png` (viewport, or the whole screen with --screen) or `.tek` (4115 stream).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Raw dimensions NX,NY,NZ (i fastest, then j, then k).
    #[arg(long, value_name = "NX,NY,NZ", value_parser = parse_dims)]
    pub dims: Option<Dims>,
    /// Raw sample type.
    #[arg(long = "type", value_enum, default_value = "f32")]
    pub sample: SampleArg,
    /// Raw byte order.
    #[arg(long, value_enum, default_value = "little")]
    pub endian: EndianArg,
    /// A raw sample value that marks an obstacle voxel (besides +∞ in f32 data), e.g. 255 for
    /// u8 data.
    #[arg(long, allow_negative_numbers = true)]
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
    /// Mask value meaning solid (default: any non-zero value is solid).
    #[arg(long, allow_negative_numbers = true)]
    pub solid_value: Option<f32>,
    /// Densities at or above this value are solid.
    #[arg(long)]
    pub obstacle_threshold: Option<f32>,
    /// Generate the demo's smoke plume past this body instead of reading a file.
    #[arg(long, value_enum)]
    pub synthetic: Option<BodyArg>,
    /// Edge of the synthetic volume.
    #[arg(long, default_value_t = 150)]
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
    /// Pixels per display unit (report: 3 → 150 units make a 450×450 viewport).
    #[arg(long, default_value_t = 3)]
    pub zoom: usize,
    /// Ch. 5.1 "pack data": average P×P×P blocks into one cube first.
    #[arg(long, default_value_t = 1)]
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
    /// Colour coordinates of the .tek colour map: `machine` RGB 0–255 (the report's
    /// "[255, 255, 255]", exact greys) or `percent` RGB 0–100.
    #[arg(long, value_enum, default_value = "machine")]
    pub color_coordinates: ColorCoordinatesArg,
    /// Raster placement on the screen.
    #[arg(long, value_enum, default_value = "centre")]
    pub placement: PlacementArg,
    /// Rotated views and a separate light (report Ch. 5.2).
    #[command(flatten)]
    pub chapter5: super::volume_view::ViewFlags,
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

fn sample_type(s: SampleArg) -> SampleType {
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

fn extension(p: &Path) -> String {
    p.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Build the plane source the flags describe (boxed adapters: mask, threshold, packing).
pub(crate) fn open_source(args: &VolumeArgs) -> anyhow::Result<Box<dyn PlaneSource>> {
    let base = open_base(args)?;
    wrap_source(args, base)
}

/// The density source alone (file or synthetic), before the obstacle and packing adapters.
fn open_base(args: &VolumeArgs) -> anyhow::Result<Box<dyn PlaneSource>> {
    Ok(if let Some(body) = args.synthetic {
        if args.input.is_some() {
            bail!("give either an input file or --synthetic, not both");
        }
        let params = PlumeParams {
            size: args.size,
            seed: args.seed,
            advance: args.advance,
            body: match body {
                BodyArg::Sphere => Body::Sphere,
                BodyArg::Cylinder => Body::Cylinder,
                BodyArg::None => Body::None,
            },
            ..Default::default()
        };
        Box::new(OwnedPlanes(volume::synthetic::plume(&params)))
    } else {
        let input = args
            .input
            .as_ref()
            .context("no input: give a volume file or --synthetic sphere|cylinder|none")?;
        match extension(input).as_str() {
            "vtk" => {
                let density = args.array.clone();
                let mut keep: Vec<&str> = Vec::new();
                if let Some(d) = &density {
                    keep.push(d);
                }
                if let Some(o) = &args.obstacle_array {
                    keep.push(o);
                }
                let grid = vtk_legacy::read_vtk_legacy(input, &keep)?;
                let name = match &density {
                    Some(d) => d.clone(),
                    None => grid
                        .available
                        .first()
                        .cloned()
                        .context("the VTK file has no point SCALARS")?,
                };
                let vol = grid.volume(&name, args.clamp_negative)?;
                match &args.obstacle_array {
                    Some(o) => {
                        let mask = grid.arrays.get(o).with_context(|| {
                            format!("{}: no point array {o:?}", input.display())
                        })?;
                        Box::new(OwnedPlanes(apply_mask(vol, mask, args.solid_value)))
                    }
                    None => Box::new(OwnedPlanes(vol)),
                }
            }
            "vti" => {
                if args.obstacle_array.is_some() {
                    let dens = vti::read_vti(
                        input,
                        &vti::ArraySelection {
                            name: args.array.clone(),
                            clamp_negative: args.clamp_negative,
                        },
                    )?;
                    let mask = vti::read_vti(
                        input,
                        &vti::ArraySelection {
                            name: args.obstacle_array.clone(),
                            clamp_negative: true,
                        },
                    )?;
                    Box::new(OwnedPlanes(apply_mask(
                        dens.volume,
                        mask.volume.data(),
                        args.solid_value,
                    )))
                } else {
                    let img = vti::read_vti(
                        input,
                        &vti::ArraySelection {
                            name: args.array.clone(),
                            clamp_negative: args.clamp_negative,
                        },
                    )?;
                    Box::new(OwnedPlanes(img.volume))
                }
            }
            _ => {
                let dims = args.dims.with_context(|| {
                    format!("{}: a raw volume needs --dims NX,NY,NZ", input.display())
                })?;
                let format = RawFormat {
                    sample: sample_type(args.sample),
                    endian: match args.endian {
                        EndianArg::Little => Endian::Little,
                        EndianArg::Big => Endian::Big,
                    },
                    obstacle_sentinel: args.sentinel,
                    clamp_negative: args.clamp_negative,
                };
                Box::new(RawReader::open(input, dims, format)?)
            }
        }
    })
}

/// The raw sample format the flags describe.
pub(crate) fn raw_format(args: &VolumeArgs) -> RawFormat {
    RawFormat {
        sample: sample_type(args.sample),
        endian: match args.endian {
            EndianArg::Little => Endian::Little,
            EndianArg::Big => Endian::Big,
        },
        obstacle_sentinel: args.sentinel,
        clamp_negative: args.clamp_negative,
    }
}

/// Apply the obstacle mask, threshold and packing flags to a density source.
pub(crate) fn wrap_source(
    args: &VolumeArgs,
    base: Box<dyn PlaneSource>,
) -> anyhow::Result<Box<dyn PlaneSource>> {
    let with_mask: Box<dyn PlaneSource> = match &args.obstacle {
        Some(mask_path) => {
            let dims = base.dims();
            let mask = RawReader::open(
                mask_path,
                dims,
                RawFormat {
                    sample: sample_type(args.obstacle_type),
                    endian: match args.endian {
                        EndianArg::Little => Endian::Little,
                        EndianArg::Big => Endian::Big,
                    },
                    obstacle_sentinel: None,
                    clamp_negative: false,
                },
            )?;
            Box::new(MaskedObstacles::new(base, mask, args.solid_value)?)
        }
        None => base,
    };
    let with_threshold: Box<dyn PlaneSource> = match args.obstacle_threshold {
        Some(t) => Box::new(ThresholdObstacles::new(with_mask, t)),
        None => with_mask,
    };
    Ok(if args.pack > 1 {
        Box::new(Packed::new(with_threshold, args.pack)?)
    } else {
        with_threshold
    })
}

fn apply_mask(mut vol: Volume, mask: &[f32], solid_value: Option<f32>) -> Volume {
    let nx = vol.dims().nx;
    let ny = vol.dims().ny;
    vol.mark_obstacles(|i, j, k| {
        let m = mask[i + nx * (j + ny * k)];
        match solid_value {
            Some(v) => m == v,
            None => m != 0.0,
        }
    });
    vol
}

/// A [`PlaneSource`] owning its in-memory volume.
struct OwnedPlanes(Volume);

impl PlaneSource for OwnedPlanes {
    fn dims(&self) -> Dims {
        self.0.dims()
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), volume::VolumeError> {
        out.copy_from_slice(self.0.plane(k));
        Ok(())
    }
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

/// The file's own voxel spacing for `--spacing file` (VTK legacy: the axis steps, which must be
/// uniform; `.vti`: its Spacing; the pack factor multiplies it).
fn file_spacing(args: &VolumeArgs) -> anyhow::Result<glam::DVec3> {
    let input = args
        .input
        .as_ref()
        .context("--spacing file needs an input file (VTK legacy or .vti)")?;
    let s = match extension(input).as_str() {
        "vti" => {
            let img = vti::read_vti(
                input,
                &vti::ArraySelection {
                    name: args.array.clone(),
                    clamp_negative: true,
                },
            )?;
            img.spacing
        }
        "vtk" => {
            let grid = vtk_legacy::read_vtk_legacy(input, &[])?;
            let mut s = [1.0; 3];
            for (a, axis) in grid.axes.iter().enumerate() {
                if axis.len() >= 2 {
                    let step = axis[1] - axis[0];
                    let uniform = axis
                        .windows(2)
                        .all(|w| ((w[1] - w[0]) - step).abs() <= 1e-6 * step.abs().max(1e-30));
                    if !uniform {
                        bail!(
                            "{}: axis {a} is not uniformly spaced; give --spacing SX,SY,SZ",
                            input.display()
                        );
                    }
                    s[a] = step.abs();
                }
            }
            s
        }
        _ => bail!(
            "{}: --spacing file needs a VTK file; a raw file has no spacing (give SX,SY,SZ)",
            input.display()
        ),
    };
    Ok(glam::DVec3::from_array(s) * args.pack.max(1) as f64)
}

/// Render one volume with these flags: the screen image and the summary line. The rotated /
/// lit renderer (Ch. 5.2) runs when any of its flags is given, else the streamed axis renderer.
pub(crate) fn render_image(
    args: &VolumeArgs,
    mut source: Box<dyn PlaneSource>,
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
        (rendering, format!("{:.1} Mvoxel/s", dims.len() as f64 / seconds / 1e6))
    };
    let seconds = start.elapsed().as_secs_f64();
    let image = DisplayImage::from_rendering(&rendering);
    let solid = rendering
        .surface
        .iter()
        .filter(|&&s| s != volume::obstacle::NO_SURFACE)
        .count();
    let summary = format!(
        "volume {}×{}×{}: {} display units, {} on an obstacle, rendered in {:.3} s ({rate})",
        dims.nx,
        dims.ny,
        dims.nz,
        image.width * image.height,
        solid,
        seconds,
    );
    Ok((image, summary))
}

/// Where the flags place the raster on the screen.
pub(crate) fn placement(args: &VolumeArgs) -> Placement {
    match args.placement {
        PlacementArg::Centre => Placement::Centred,
        PlacementArg::LowerLeft => Placement::LowerLeft,
    }
}

/// Write a PNG of `image` as `tunnelvis volume -o X.png` does (viewport or --screen).
pub(crate) fn write_png_output(
    args: &VolumeArgs,
    image: &DisplayImage,
    path: &Path,
) -> anyhow::Result<()> {
    if args.screen {
        let scene = display::to_scene(image, args.zoom, placement(args))?;
        scene.save_png(path)?;
    } else {
        if args.bits != 8 && args.bits != 16 {
            bail!("--bits {}: PNG grey samples are 8 or 16 bits", args.bits);
        }
        let depth = if args.bits == 16 {
            BitDepth::Sixteen
        } else {
            BitDepth::Eight
        };
        display::write_png(image, args.zoom, depth, path)?;
    }
    Ok(())
}

/// Run `tunnelvis volume`.
pub fn run(args: VolumeArgs) -> anyhow::Result<()> {
    let source = open_source(&args)?;
    let (image, summary) = render_image(&args, source, true)?;
    eprintln!("{summary}");
    let placement = placement(&args);
    match extension(&args.output).as_str() {
        "png" => write_png_output(&args, &image, &args.output)?,
        "tek" => {
            let scene = display::to_scene(&image, args.zoom, placement)?;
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
            let file = File::create(&args.output)
                .with_context(|| format!("cannot create {}", args.output.display()))?;
            let mut w = BufWriter::new(file);
            tek4115::encode_scene(
                &scene,
                &scene_options(args.runlength, args.color_coordinates),
                &mut w,
            )
            .and_then(|_| w.flush())
            .with_context(|| format!("cannot write {}", args.output.display()))?;
        }
        other => bail!(
            "{}: unknown output type {other:?}; use .png or .tek",
            args.output.display()
        ),
    }
    Ok(())
}
