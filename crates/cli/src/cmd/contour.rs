//! `tunnelvis contour`: planar colour contour maps (report §2.3, issue 9): taps or a grid →
//! fine grid (`pressure_input`) → classified map with colour bar, axes and optional iso-lines,
//! tap markers and planform view (`contour` crate) → `.png` (direct render), `.svg` or `.tek`
//! (4115 stream; `-o -` for standard output, `--port PATH` to send it down a serial line while
//! rendering). `--map-only` writes just the map area as a `W × H` PNG. Documentation:
//! `docs/contour.md`.

use std::path::PathBuf;

use anyhow::{Context, bail};
use contour::{ContourOptions, LevelChoice};
use scene::palette::Palette;
use scene::svg::{SvgRasters, write_svg};

use crate::flags::taps::PressureInputArgs;
use crate::output::{Destination, StreamSummary, check_output, encode_png, extension, write_with};

/// Default refinement factor of taps for contour maps (issue 9 §6).
pub const CONTOUR_DEFAULT_FACTOR: usize = 8;

/// Arguments of `tunnelvis contour`.
#[derive(clap::Args, Debug)]
pub struct ContourArgs {
    /// Input taps or grid, columns, filters and gridding.
    #[command(flatten)]
    pub input: PressureInputArgs,
    /// Output: `.png` (direct render), `.svg` or `.tek` (`-` = .tek on standard output).
    #[arg(short, long, required_unless_present = "port", conflicts_with = "port")]
    pub output: Option<PathBuf>,
    /// Send the .tek stream to a serial port instead of -o (send while rendering).
    #[command(flatten)]
    pub serial: crate::flags::serial::SerialArgs,
    /// Number of colour levels (1..=253).
    #[arg(long, default_value_t = 16)]
    pub levels: usize,
    /// Explicit level boundaries `v0,v1,...,vK` (K levels; overrides --levels and --range).
    #[arg(long, value_name = "V0,V1,...", allow_hyphen_values = true)]
    pub levels_at: Option<String>,
    /// Palette: diverging (blue low, red high), viridis or grey.
    #[arg(long, default_value = "diverging", value_name = "NAME")]
    pub palette: String,
    /// Value range `LO:HI` of the levels (default: the range of the values drawn). Use
    /// `--range=-1.5:1` for negative numbers.
    #[arg(long, value_name = "LO:HI", allow_hyphen_values = true)]
    pub range: Option<String>,
    /// Map area size `WxH` in display units (default 720x720, 450x450 with --map-only).
    #[arg(long, value_name = "WxH")]
    pub size: Option<String>,
    /// Draw iso-lines (black) at the level boundaries.
    #[arg(long)]
    pub isolines: bool,
    /// Write each iso-line's value along it (stroke font, on long nearly straight stretches, no
    /// two labels overlapping); implies --isolines.
    #[arg(long)]
    pub isoline_labels: bool,
    /// Mark the taps (input taps only).
    #[arg(long)]
    pub taps: bool,
    /// Draw the map on the physical wing planform (needs taps with x_planform_m, y_span_m,
    /// local_chord_m).
    #[arg(long)]
    pub planform: bool,
    /// Colour-bar title (default: the value column's name).
    #[arg(long)]
    pub title: Option<String>,
    /// Write only the map area as a WxH PNG, no decorations.
    #[arg(long)]
    pub map_only: bool,
    /// SVG rasters as cell polygons (one rect per run) instead of an embedded PNG.
    #[arg(long)]
    pub svg_cells: bool,
    /// How `.tek` raster rows are sent: `auto` (the cheaper of RASTER WRITE and RUNLENGTH WRITE
    /// per row), `raster` (all RASTER WRITE, the naive size) or `runlength` (all RUNLENGTH WRITE).
    #[arg(long, value_enum, default_value_t = RowEncoding::Auto)]
    pub row_encoding: RowEncoding,
}

/// `--row-encoding`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowEncoding {
    /// Per row, whichever is fewer bytes.
    Auto,
    /// RASTER WRITE only.
    Raster,
    /// RUNLENGTH WRITE only (maximal runs, one command per row).
    Runlength,
}

/// Parses `--levels-at v0,v1,...`.
fn parse_levels_at(text: &str) -> anyhow::Result<Vec<f64>> {
    text.split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .with_context(|| format!("--levels-at {text:?}: {v:?} is not a finite number"))
        })
        .collect()
}

/// Parses `--range LO:HI` (an empty range `LO >= HI` is an error naming the flag).
fn parse_value_range(text: &str) -> anyhow::Result<(f64, f64)> {
    let (a, b) = text
        .split_once(':')
        .with_context(|| format!("--range {text:?}: expected LO:HI"))?;
    let num = |v: &str| -> anyhow::Result<f64> {
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .with_context(|| format!("--range {text:?}: {v:?} is not a finite number"))
    };
    let (lo, hi) = (num(a)?, num(b)?);
    if lo >= hi {
        bail!("--range {text:?}: the range is empty; need LO < HI");
    }
    Ok((lo, hi))
}

/// Run `tunnelvis contour`.
pub fn run(args: ContourArgs) -> anyhow::Result<()> {
    // `.tek` to a file, standard output or a port; `.png`/`.svg` by extension: checked first.
    let (ext, dest) = match args.output.as_deref() {
        Some(p) if p.as_os_str() != "-" && extension(p) != "tek" => (
            check_output(p, &["png", "svg", "tek"], Some("tek"))?,
            Destination::from_arg(p),
        ),
        output => (
            "tek".to_string(),
            Destination::for_tek(output, &args.serial)?,
        ),
    };
    if let Destination::File(out) = &dest {
        crate::output::inputs::check_not_inputs(&[out], &[&args.input.input])?;
    }
    if args.map_only && ext != "png" {
        bail!("--map-only writes a PNG; {} is not one", dest.display());
    }
    if args.map_only && args.planform {
        bail!(
            "--map-only works in the grid's own coordinates; it cannot be combined with --planform"
        );
    }
    if args.map_only && args.isoline_labels {
        bail!("--map-only draws no decorations; it cannot be combined with --isoline-labels");
    }
    let palette = Palette::by_name(&args.palette).with_context(|| {
        format!(
            "--palette {:?}: no such palette; use one of {}",
            args.palette,
            Palette::names()
        )
    })?;
    if args.levels == 0 {
        bail!("--levels 0: need at least 1 level");
    }
    let range = args.range.as_deref().map(parse_value_range).transpose()?;
    let levels = match &args.levels_at {
        Some(t) => LevelChoice::At(parse_levels_at(t)?),
        None => LevelChoice::Count(args.levels),
    };
    let size = match &args.size {
        Some(s) => crate::flags::size::parse_size(s, "450x450")?,
        None if args.map_only => contour::map::DEFAULT_MAP_ONLY_SIZE,
        None => contour::map::DEFAULT_MAP_SIZE,
    };
    let pressure = args.input.options()?;
    let loaded =
        interp::pressure_input::load(&args.input.input, &pressure, CONTOUR_DEFAULT_FACTOR)?;
    crate::flags::taps::warn_on_ringing(&args.input.input, loaded.ringing);
    let planform = if args.planform {
        let taps = interp::pressure_input::planform_taps(&args.input.input, &pressure)?;
        Some(interp::planform::Planform::fit(&taps).with_context(|| {
            format!(
                "--planform: fitting the planform of {}",
                args.input.input.display()
            )
        })?)
    } else {
        None
    };
    let taps = match (&loaded.samples, args.taps) {
        (Some(s), true) => s.points().iter().map(|p| (p.x, p.y)).collect(),
        (None, true) => bail!(
            "--taps: {} is a grid; tap markers need the taps file",
            args.input.input.display()
        ),
        _ => Vec::new(),
    };
    let (x_label, y_label) = if planform.is_some() {
        (
            interp::pressure_input::PLANFORM_COLUMNS[0].to_string(),
            interp::pressure_input::PLANFORM_COLUMNS[1].to_string(),
        )
    } else {
        (
            args.input.taps.x_column.clone(),
            args.input.taps.y_column.clone(),
        )
    };
    let opts = ContourOptions {
        levels,
        range,
        palette,
        size,
        isolines: args.isolines || args.isoline_labels,
        isoline_labels: args.isoline_labels,
        taps,
        planform,
        title: args
            .title
            .clone()
            .unwrap_or_else(|| loaded.value_name.clone()),
        x_label,
        y_label,
    };
    // the grid's own faults (a flat or overflowing extent, values beyond ±1e300) name its file
    contour::map::check_grid(&loaded.fine)
        .with_context(|| format!("{}: cannot draw the map", args.input.input.display()))?;
    let map = if args.map_only {
        contour::map_only(&loaded.fine, &opts)?
    } else {
        contour::contour_map(&loaded.fine, &opts)?
    };
    match ext.as_str() {
        "png" => {
            let img = map.scene.render_rgb();
            write_with(&dest, |w| encode_png(&img, w))?;
        }
        "svg" => {
            let rasters = if args.svg_cells {
                SvgRasters::CellPolygons
            } else {
                SvgRasters::EmbeddedPng
            };
            write_with(&dest, |w| Ok(write_svg(&map.scene, rasters, w)?))?;
        }
        _ => {
            let mut stats = None;
            write_with(&dest, |w| {
                let raster = match args.row_encoding {
                    RowEncoding::Auto => tek4115::RasterEncoding::Auto,
                    RowEncoding::Raster => tek4115::RasterEncoding::RasterWrite,
                    RowEncoding::Runlength => tek4115::RasterEncoding::Runlength {
                        max_runs_per_command: None,
                    },
                };
                let opts = tek4115::SceneEncodeOptions {
                    raster,
                    ..Default::default()
                };
                stats = Some(tek4115::encode_scene(&map.scene, &opts, w)?);
                Ok(())
            })?;
            if let Some(s) = stats {
                eprintln!(
                    "{}",
                    StreamSummary {
                        bytes: s.bytes,
                        commands: s.commands,
                    }
                    .line()
                );
            }
        }
    }
    let k = map.levels.count();
    let b = map.levels.boundaries();
    eprintln!(
        "tunnelvis contour: {}x{} {} → {}x{} grid (factor {}) → {}x{} display units, {k} levels {}..{}, {} without value, {} iso-lines{} → {}",
        loaded.coarse.nx(),
        loaded.coarse.ny(),
        match loaded.kind {
            interp::InputKind::Grid => "input grid",
            interp::InputKind::Taps => match args.input.taps.method {
                crate::flags::taps::Method::Rbf => "rbf grid of the taps",
                _ => "Akima grid of the taps",
            },
        },
        loaded.fine.nx(),
        loaded.fine.ny(),
        loaded.factor,
        map.area.width,
        map.area.height,
        b[0],
        b[k],
        map.no_data_units(),
        map.isoline_count,
        if args.isoline_labels {
            format!(", {} labels", map.labels.len())
        } else {
            String::new()
        },
        dest.display()
    );
    Ok(())
}
