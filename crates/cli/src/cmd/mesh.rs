//! `tunnelvis mesh`: the report's general surface mesh (§2.4) — grid lines of a pressure surface
//! seen from any azimuth/elevation, hidden lines removed exactly (`crates/mesh`), written by
//! extension: `.tek` (hardware MOVE/DRAW lines or software Bresenham + RASTER WRITE lines, `-o -`
//! for standard output), `.png` (direct render), `.svg` (vectors), `.csv` (the visible pieces
//! in view coordinates). Input: taps or a grid CSV through [`crate::pressure_input`]. See
//! `docs/mesh.md`.
//!
//! CSV contract (issue 10 §5): header `u0,v0,u1,v1`, then one row per maximal visible piece of
//! one grid-line segment between two adjacent nodes with values (never a cell diagonal), in view
//! coordinates u = P·r, v = P·t before any fit, floats printed shortest round-trip; rows in
//! segment order (x-direction segments row by row, then y-direction segments column by column),
//! pieces along a segment in order from its lower-index node.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use mesh::draw::{Coloring, DrawOptions, LineKind, draw_mesh};
use mesh::{Surface, View, visible_pieces};

use crate::flags::taps::PressureInputArgs;
use crate::flags::tek::ColorCoordinatesArg;
use crate::output::{Destination, StreamSummary, check_output, extension, write_png, write_with};

/// Output types by extension.
const OUTPUT_TYPES: [&str; 4] = ["tek", "png", "svg", "csv"];
/// Default refinement factor on taps (issue 10 §2).
const TAPS_DEFAULT_FACTOR: usize = 4;
/// Colours sampled from the palette for `--color-by z`.
const HEIGHT_COLORS: usize = 64;

/// Arguments of `tunnelvis mesh`.
#[derive(clap::Args, Debug)]
pub struct MeshArgs {
    /// Taps or a grid CSV, with `grid`'s column and filter flags, `--input grid|taps`,
    /// `--nx --ny --factor` (`--factor` defaults to 4 on taps, 1 on a grid).
    #[command(flatten)]
    pub input: PressureInputArgs,
    /// Output: `.tek`, `.png`, `.svg` or `.csv` (`-` = .tek on standard output).
    #[arg(short, long, required_unless_present = "port", conflicts_with = "port")]
    pub output: Option<PathBuf>,
    /// Send the .tek stream to a serial port instead of -o (send while rendering).
    #[command(flatten)]
    pub serial: crate::flags::serial::SerialArgs,
    /// Azimuth θ in degrees (e = (cosφ·cosθ, cosφ·sinθ, sinφ) points toward the viewer).
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub azimuth: f64,
    /// Elevation φ in degrees (negative = from below).
    #[arg(long, default_value_t = 25.0, allow_negative_numbers = true)]
    pub elevation: f64,
    /// Vertical exaggeration s: P = (x, y, s·z).
    #[arg(long, default_value_t = 1.0)]
    pub exaggerate: f64,
    /// Perspective with the eye this far from the centre of the data (default: orthographic).
    #[arg(long, value_name = "DISTANCE")]
    pub perspective: Option<f64>,
    /// Line mechanism of the picture: `hardware` (MOVE/DRAW) or `software` (Bresenham pixels
    /// with RASTER WRITE, depth-cued).
    #[arg(long, value_enum, default_value_t = LinesArg::Hardware)]
    pub lines: LinesArg,
    /// Canvas size in pixels, `WxH`.
    #[arg(long, default_value = "1280x1024", value_name = "WxH")]
    pub size: String,
    /// Draw −z (the aerodynamic "−Cp up" habit).
    #[arg(long)]
    pub negate: bool,
    /// Draw the surface over the physical wing planform (needs taps with the columns
    /// x_planform_m, y_span_m, local_chord_m; the grid's x, y are x/c and η).
    #[arg(long)]
    pub planform: bool,
    /// Draw the axes box (the data's bounding box, back faces, hidden lines removed) with tick
    /// labels in data units and axis titles (the x, y and value column names).
    #[arg(long)]
    pub axes: bool,
    /// Colour the lines by height (`z`); default one colour (software lines depth-cued).
    #[arg(long, value_enum)]
    pub color_by: Option<ColorByArg>,
    /// Palette of `--color-by z`.
    #[arg(long, default_value = "viridis", value_name = "NAME")]
    pub palette: String,
    /// Colour coordinates of the .tek colour map: `percent` RGB 0–100 (default) or `machine`
    /// RGB 0–255.
    #[arg(long, value_enum, default_value_t = ColorCoordinatesArg::Percent)]
    pub color_coordinates: ColorCoordinatesArg,
}

/// `--lines`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinesArg {
    /// MOVE/DRAW vectors, merged polylines, byte omission.
    Hardware,
    /// Bresenham in pixel space, RASTER WRITE per run of pixels, colour per pixel.
    Software,
}

/// `--color-by`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorByArg {
    /// The data value z.
    Z,
}

/// Run `tunnelvis mesh`.
pub fn run(args: MeshArgs) -> anyhow::Result<()> {
    // `.tek` to a file, standard output or a port; other outputs by extension: checked first.
    let (ext, dest) = match args.output.as_deref() {
        Some(p) if p.as_os_str() != "-" && extension(p) != "tek" => (
            check_output(p, &OUTPUT_TYPES, Some("tek"))?,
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
    if ext == "csv" && args.axes {
        bail!("--axes draws on a picture (.tek, .png, .svg); a .csv holds only the visible pieces");
    }
    let (width, height) = crate::flags::size::parse_size(&args.size, "1280x1024")?;
    let palette = scene::palette::Palette::by_name(&args.palette).with_context(|| {
        format!(
            "--palette {:?}: unknown; use one of {}",
            args.palette,
            scene::palette::Palette::names()
        )
    })?;
    let pressure = args.input.options()?;
    let input = interp::pressure_input::load(&args.input.input, &pressure, TAPS_DEFAULT_FACTOR)?;
    crate::flags::taps::warn_on_ringing(&args.input.input, input.ringing);
    let mut grid = input.fine;
    if args.negate {
        let (gx, gy, gz) = grid.into_parts();
        grid = interp::Grid::new(gx, gy, gz.into_iter().map(|v| -v).collect())?;
    }
    let planform = if args.planform {
        Some(interp::planform::Planform::fit(
            &interp::pressure_input::planform_taps(&args.input.input, &pressure)?,
        )?)
    } else {
        None
    };
    let input_name = args.input.input.display().to_string();
    let view = View {
        azimuth_deg: args.azimuth,
        elevation_deg: args.elevation,
        exaggeration: args.exaggerate,
        perspective_distance: args.perspective,
    };
    let started = Instant::now();
    let surface = match &planform {
        Some(p) => Surface::with_positions(&grid, &view, |xc, eta| p.to_physical(xc, eta)),
        None => Surface::new(&grid, &view),
    }
    .with_context(|| format!("{input_name}: cannot build the mesh"))?;
    let visibility = visible_pieces(&surface);
    let st = visibility.stats;
    eprintln!(
        "mesh: {}×{} grid, {} segments, {} triangles, {} visible pieces ({} segment–triangle pairs tested) in {:.3} s",
        surface.nx(),
        surface.ny(),
        st.segments,
        st.triangles,
        st.visible_pieces,
        st.pairs_tested,
        started.elapsed().as_secs_f64()
    );
    if ext == "csv" {
        let segs = surface.segments();
        return write_with(&dest, |w| {
            writeln!(w, "u0,v0,u1,v1")?;
            for p in &visibility.pieces {
                let s = segs[p.segment as usize];
                let a = surface.point_on(s, p.t0);
                let b = surface.point_on(s, p.t1);
                writeln!(w, "{},{},{},{}", a[0], a[1], b[0], b[1])?;
            }
            Ok(())
        });
    }
    let coloring = match args.color_by {
        Some(ColorByArg::Z) => Coloring::ByHeight {
            palette: palette.sample(HEIGHT_COLORS),
            range: grid.z_range().unwrap_or((0.0, 1.0)),
        },
        None => Coloring::Single,
    };
    let axes = args.axes.then(|| {
        let (x, y) = if planform.is_some() {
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
        let z = if args.negate {
            format!("-{}", input.value_name)
        } else {
            input.value_name.clone()
        };
        mesh::axes::AxesOptions {
            titles: [x, y, z],
            ..mesh::axes::AxesOptions::default()
        }
    });
    let opts_for = |lines| DrawOptions {
        width,
        height,
        lines,
        coloring: coloring.clone(),
        axes: axes.clone(),
        ..DrawOptions::default()
    };
    let kind = match args.lines {
        LinesArg::Hardware => LineKind::Hardware,
        LinesArg::Software => LineKind::Software,
    };
    // hardware lines: end points on terminal addresses, so the PNG/SVG and the emulator's
    // screen of the .tek share every one (software lines are whole pixels already)
    let draw = |lines| -> anyhow::Result<scene::Scene> {
        let mut s = draw_mesh(&surface, &visibility, &opts_for(lines))?;
        s.snap_to_terminal_addresses();
        Ok(s)
    };
    let scene = draw(kind)?;
    match ext.as_str() {
        "svg" => write_with(&dest, |w| {
            scene::svg::write_svg(&scene, scene::svg::SvgRasters::CellPolygons, w)?;
            Ok(())
        }),
        "png" => {
            let path = match &dest {
                Destination::File(p) => p,
                Destination::Stdout | Destination::Port(_) => {
                    bail!("a PNG goes to a file, not to standard output or a port")
                }
            };
            write_png(&scene.render_rgb(), path)
        }
        _ => {
            let enc = args.color_coordinates.encode_options();
            // the same mesh with the other line mechanism, for the comparison of §2.4: drawn
            // and counted on a second thread while the stream is written (it only yields two
            // numbers, so the output does not depend on the timing)
            let other = match kind {
                LineKind::Hardware => LineKind::Software,
                LineKind::Software => LineKind::Hardware,
            };
            let (written, other_counts) = std::thread::scope(|scope| {
                let counting = scope.spawn(|| -> anyhow::Result<tek4115::EncodeStats> {
                    let other_scene = draw(other)?;
                    Ok(tek4115::encode_scene(&other_scene, &enc, std::io::sink())?)
                });
                let mut stats = None;
                let wrote = write_with(&dest, |w| {
                    stats = Some(tek4115::encode_scene(&scene, &enc, w)?);
                    Ok(())
                });
                let counted = counting
                    .join()
                    .map_err(|_| anyhow::anyhow!("counting the other line mechanism failed"));
                wrote.map(|()| (stats, counted))
            })?;
            let written = written.map(|s| StreamSummary {
                bytes: s.bytes,
                commands: s.commands,
            });
            if let Some(s) = written {
                eprintln!("{}", s.line());
            }
            let o = other_counts??;
            let other_summary = StreamSummary {
                bytes: o.bytes,
                commands: o.commands,
            };
            if let Some(s) = written {
                let (hw, sw) = match kind {
                    LineKind::Hardware => (s, other_summary),
                    LineKind::Software => (other_summary, s),
                };
                eprintln!("hardware lines: {}", hw.line());
                eprintln!("software lines: {}", sw.line());
                eprintln!(
                    "software/hardware: {:.2}× the bytes (the report: ≈4× the time)",
                    sw.bytes as f64 / hw.bytes.max(1) as f64
                );
            }
            Ok(())
        }
    }
}
