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

use anyhow::bail;
use clap::ValueEnum;
use formats::open::{MaskSource, OpenOptions};
use formats::synthetic::{Body, PlumeParams};
use volume::display::BitDepth;
use volume::exposure::GreyDiagnostics;
use volume::job::{Drawing, DrawingRequest, PictureJob, check_drawing};
use volume::model::{FacetHeights, ObstacleLight, Orientation, PlaneCount, ReportReadings};
use volume::render::{Axis, ViewAxis};

use crate::flags::picture::NormalsArg;
use crate::flags::raw::{RawInputArgs, SampleArg};
use crate::flags::tek::{ColorCoordinatesArg, PlacementArg, RunlengthArg};
use crate::job::volume::{MAX_ZOOM, TekStyle, VolumeJob};
use crate::output::{self, Destination};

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
    pub serial: crate::flags::serial::SerialArgs,
    /// Raw samples: dimensions, type and byte order.
    #[command(flatten)]
    pub raw: RawInputArgs,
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
    /// Fractional plane counts N = D/a in Eq. 3.1, so a cube with D < a still reflects
    /// (default: the report's whole planes, N = ⌊D/a⌋).
    #[arg(long)]
    pub fractional_planes: bool,
    /// Dim the light each cube reflects on its way back through the cubes in front of it
    /// (default: the report's plain sum of the reflections).
    #[arg(long)]
    pub return_attenuation: bool,
    /// Heights the obstacle facets are cut from: `t`, the 2×2 averages of the surface depths
    /// (the report's smoothing), or `s`, the depths themselves.
    #[arg(long, value_enum, default_value = "t")]
    pub facets: FacetArg,
    /// σ of the Torrance–Sparrow facet-slope Gaussian, in radians (the report gives no value).
    #[arg(long, default_value_t = volume::model::DEFAULT_SIGMA)]
    pub sigma: f64,
    /// w₁, the weight of the Torrance–Sparrow term: G(β) = w₁·w₂·exp(−β²/2σ²)/(σ√(2π)).
    #[arg(long, default_value_t = 1.0)]
    pub w1: f64,
    /// w₂ of the Torrance–Sparrow term (default σ√(2π), so that the peak gain is w₁).
    #[arg(long)]
    pub w2: Option<f64>,
    /// β_c in degrees: facets turned this far or further from the light reflect nothing.
    #[arg(long, default_value_t = 90.0)]
    pub cutoff_degrees: f64,
    /// Light the obstacle surface reflects: `transmitted`, what the particles in front let
    /// through (the report's reading), or `source`, the source intensity itself.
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
    pub plot3d: crate::flags::plot3d::Plot3dArgs,
    /// Rotated views and a separate light (report Ch. 5.2).
    #[command(flatten)]
    pub chapter5: crate::flags::view::ViewFlags,
    /// Transfer window and exposure (issue 24).
    #[command(flatten)]
    pub picture: crate::flags::picture::PictureArgs,
    /// Run distributed under `mpirun -np N` / `srun` (docs/mpi.md): `volume` splits
    /// the volume into k-slabs of 64-plane bricks over the ranks and composes them (sort-last);
    /// `animate` renders frame f on rank f mod N. Needs a build with
    /// `cargo build --release -p tunnelvis --features mpi`.
    #[arg(long)]
    pub mpi: bool,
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

/// The formats crate's open options for these flags.
pub(crate) fn open_options(args: &VolumeArgs) -> OpenOptions {
    OpenOptions {
        format: None,
        dims: args.raw.dims,
        sample: args.raw.sample.sample_type(),
        endian: args.raw.endian.endian(),
        array: args.array.clone(),
        sentinel: args.sentinel,
        clamp_negative: args.clamp_negative,
        mask: match (&args.obstacle, &args.obstacle_array) {
            (Some(path), _) => Some(MaskSource::RawFile {
                path: path.clone(),
                sample: args.obstacle_type.sample_type(),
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
fn synthetic_params(args: &VolumeArgs) -> anyhow::Result<Option<PlumeParams>> {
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

impl VolumeArgs {
    /// The job these flags describe: the readings validated, the synthetic plume's flags and
    /// the rotated view's checked (every check of the flags alone, before any file is read).
    pub fn job(&self) -> anyhow::Result<VolumeJob> {
        let readings = self.readings();
        readings.validate()?;
        if self.mpi && self.picture.color_by.is_some() {
            bail!(
                "--color-by is not available under --mpi (the ranks render slabs of a volume none of them holds whole); render without --mpi: every method (the axis view, shear-warp, exact, nearest, --light) tints"
            );
        }
        if self.mpi && self.picture.active() {
            bail!(
                "--window, --exposure, --upsample, --palette, --colorbar, --title and --axes are not available under --mpi yet (the ranks render slabs of a volume none of them holds whole); render without --mpi"
            );
        }
        if self.picture.color_by.is_some() {
            volume::tint::check_readings(&readings)?;
        }
        let synthetic = synthetic_params(self)?;
        let rotated = self
            .chapter5
            .choice(self.picture.normals.map(NormalsArg::normals))?
            .rotated_view(readings)?;
        Ok(VolumeJob {
            input: self.input.clone(),
            synthetic,
            open: open_options(self),
            spacing_from_file: self.chapter5.spacing.as_deref() == Some("file"),
            picture_job: PictureJob {
                readings,
                view_axis: self.view_axis,
                rotated,
                drawing: Drawing {
                    zoom: self.zoom,
                    depth: if self.bits == 16 {
                        BitDepth::Sixteen
                    } else {
                        BitDepth::Eight
                    },
                    screen: self.screen,
                    placement: self.placement.placement(),
                },
                picture: self.picture.options(),
            },
            tek: TekStyle {
                runlength: self.runlength,
                color_coordinates: self.color_coordinates,
            },
        })
    }

    /// The output path (or `--port`), its extension and the flag combination, checked before
    /// any long work: the output type (`png` or `tek`) and where it goes.
    pub fn output(&self) -> anyhow::Result<(String, Destination)> {
        let (ext, destination) = match self.output.as_deref() {
            Some(p) if p.as_os_str() != "-" && output::extension(p) != "tek" => (
                output::check_output(p, &["png", "tek"], Some("tek"))?,
                Destination::from_arg(p),
            ),
            // `.tek` to a file, standard output or a port
            path => ("tek".to_string(), Destination::for_tek(path, &self.serial)?),
        };
        check_output_type(self, &ext)?;
        Ok((ext, destination))
    }
}

/// The flag combinations that depend on the output type (`png` or `tek`).
pub(crate) fn check_output_type(args: &VolumeArgs, ext: &str) -> anyhow::Result<()> {
    if ext == "tek" && args.screen {
        bail!("--screen applies to .png output (a .tek stream always paints the whole screen)");
    }
    Ok(check_drawing(DrawingRequest {
        bits: args.bits,
        draws: args.picture.draws(),
        annotates: args.picture.annotates(),
        title: args.picture.title.as_deref(),
        placement: args.placement.placement(),
        tek_or_screen: ext == "tek" || args.screen,
    })?)
}

/// `animate` does not tint yet: `--color-by` is refused there with what does work.
pub(crate) fn refuse_color_by_in_animate(args: &VolumeArgs) -> anyhow::Result<()> {
    if let Some(name) = &args.picture.color_by {
        bail!(
            "--color-by {name} is not available in animate yet (each frame would need its second array); render single frames with `tunnelvis volume --color-by {name}`"
        );
    }
    Ok(())
}

/// Run `tunnelvis volume`.
pub fn run(args: VolumeArgs) -> anyhow::Result<()> {
    if args.mpi && args.picture.color_by.is_some() {
        // before MPI starts (every rank refuses alike), in builds with and without MPI
        args.job()?;
    }
    if args.mpi {
        return crate::mpi::volume(
            args.output()
                .and_then(|(ext, destination)| Ok((ext, destination, args.job()?))),
        );
    }
    let (ext, destination) = args.output()?;
    if let crate::output::Destination::File(out) = &destination {
        let inputs: Vec<&std::path::Path> = [
            args.input.as_ref(),
            args.obstacle.as_ref(),
            args.plot3d.q.as_ref(),
            args.plot3d.function.as_ref(),
        ]
        .into_iter()
        .flatten()
        .map(|p| p.as_path())
        .collect();
        let mut inputs = inputs;
        let raw_values = match (&args.input, &args.picture.color_by) {
            (Some(input), Some(values))
                if open_options(&args).format_of(input) == formats::Format::Raw =>
            {
                Some(std::path::PathBuf::from(values))
            }
            _ => None,
        };
        inputs.extend(raw_values.as_deref());
        crate::output::inputs::check_not_inputs(&[out], &inputs)?;
    }
    let mut job = args.job()?;
    let (source, opened, values) = job.open_with_values()?;
    if args.picture.axes {
        job.picture_job.picture.axes = Some(job.axes_lattice(opened, source.dims())?);
    }
    // The picture's size is known before the render: fail now, not after it.
    job.check_picture(source.dims(), &ext)?;
    let (image, summary) = match values {
        Some(values) => job.render_color_by(source, values, true)?,
        None => job.render(source, true)?,
    };
    eprintln!("{summary}");
    for warning in GreyDiagnostics::of_levels(&image.levels()).warnings() {
        eprintln!("tunnelvis: warning: {warning}");
    }
    job.write_picture(&ext, &destination, &image)
}
