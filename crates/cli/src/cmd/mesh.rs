//! `tunnelvis mesh`: the report's general surface mesh (§2.4) — grid lines of a pressure surface
//! seen from any azimuth/elevation, hidden lines removed exactly (`crates/mesh`), written by
//! extension: `.tek` (hardware MOVE/DRAW lines or software Bresenham + RASTER WRITE lines, `-o -`
//! for standard output), `.png` (direct render), `.csv` (the visible pieces in view
//! coordinates). See `docs/mesh.md`.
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
use interp::ColumnSpec;
use mesh::draw::{Coloring, DrawOptions, LineKind, draw_mesh};
use mesh::{Surface, View, visible_pieces};

use crate::output::{Destination, StreamSummary, check_output, write_png, write_with};

/// Output types by extension.
const OUTPUT_TYPES: [&str; 3] = ["tek", "png", "csv"];

/// Arguments of `tunnelvis mesh`.
#[derive(clap::Args, Debug)]
pub struct MeshArgs {
    /// Input grid CSV (`x,y,z` as `tunnelvis grid`/`refine` write; NaN = no value).
    pub input: PathBuf,
    /// Output: `.tek`, `.png` or `.csv` (`-` = .tek on standard output).
    #[arg(short, long)]
    pub output: PathBuf,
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
    /// Refine the grid by splines + Coons patches, FACTOR × FACTOR sub-cells per cell (as
    /// `refine`); 1 = draw the grid as given.
    #[arg(long, default_value_t = 1)]
    pub factor: usize,
    /// Canvas size in pixels, `WxH`.
    #[arg(long, default_value = "1280x1024", value_name = "WxH")]
    pub size: String,
    /// Draw −z (the aerodynamic "−Cp up" habit).
    #[arg(long)]
    pub negate: bool,
    /// Colour the lines by height (`z`); default one colour (software lines depth-cued).
    #[arg(long, value_enum)]
    pub color_by: Option<ColorByArg>,
    /// Column names of the grid file, `X,Y,Z`.
    #[arg(long, value_name = "X,Y,Z", default_value = "x,y,z")]
    pub columns: String,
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

/// `--color-coordinates`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorCoordinatesArg {
    /// RGB percent 0–100 (SET COLOR MODE code 1).
    Percent,
    /// Machine RGB 0–255 (code 4).
    Machine,
}

/// Parses `WxH` with both at least 1.
fn parse_size(text: &str) -> anyhow::Result<(u32, u32)> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .with_context(|| format!("--size {text:?}: expected WxH, e.g. 1280x1024"))?;
    let parse = |s: &str, what| -> anyhow::Result<u32> {
        let v: u32 = s
            .trim()
            .parse()
            .with_context(|| format!("--size {text:?}: {what} {s:?} is not a whole number"))?;
        if v == 0 || v > 16384 {
            bail!("--size {text:?}: {what} must be 1..=16384");
        }
        Ok(v)
    };
    Ok((parse(w, "width")?, parse(h, "height")?))
}

/// A colour ramp for `--color-by z` (blue → cyan → green → yellow → red), 64 entries.
fn height_palette() -> Vec<scene::Rgb8> {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [0.0, 0.0, 255.0]),
        (0.25, [0.0, 255.0, 255.0]),
        (0.5, [0.0, 255.0, 0.0]),
        (0.75, [255.0, 255.0, 0.0]),
        (1.0, [255.0, 0.0, 0.0]),
    ];
    (0..64)
        .map(|k| {
            let f = k as f64 / 63.0;
            let s = STOPS.windows(2).find(|w| f <= w[1].0).unwrap_or(&STOPS[3..5]);
            let g = (f - s[0].0) / (s[1].0 - s[0].0);
            let c: [u8; 3] =
                std::array::from_fn(|i| (s[0].1[i] + g * (s[1].1[i] - s[0].1[i])).round() as u8);
            scene::Rgb8::new(c[0], c[1], c[2])
        })
        .collect()
}

/// The scene-encoder options for the colour coordinates chosen.
fn encode_options(coords: ColorCoordinatesArg) -> tek4115::SceneEncodeOptions {
    let mut o = tek4115::SceneEncodeOptions::default();
    o.encoder.color_coordinates = match coords {
        ColorCoordinatesArg::Machine => tek4115::encoder::ColorCoordinates::MachineRgb,
        ColorCoordinatesArg::Percent => tek4115::encoder::ColorCoordinates::RgbPercent,
    };
    o
}

/// Run `tunnelvis mesh`.
pub fn run(args: MeshArgs) -> anyhow::Result<()> {
    let ext = check_output(&args.output, &OUTPUT_TYPES, Some("tek"))?;
    let (width, height) = parse_size(&args.size)?;
    if args.factor == 0 {
        bail!("--factor must be at least 1");
    }
    let cols: Vec<&str> = args.columns.split(',').map(str::trim).collect();
    let [x, y, z] = cols[..] else {
        bail!("--columns {:?}: expected three names X,Y,Z", args.columns);
    };
    let spec = ColumnSpec {
        x: x.into(),
        y: y.into(),
        z: z.into(),
    };
    let mut grid = interp::csv::read_grid_csv(&args.input, &spec)?;
    if args.factor > 1 {
        grid = interp::refine(&grid, args.factor, args.factor)?;
    }
    if args.negate {
        let (gx, gy, gz) = grid.into_parts();
        grid = interp::Grid::new(gx, gy, gz.into_iter().map(|v| -v).collect())?;
    }
    let view = View {
        azimuth_deg: args.azimuth,
        elevation_deg: args.elevation,
        exaggeration: args.exaggerate,
        perspective_distance: args.perspective,
    };
    let started = Instant::now();
    let surface = Surface::new(&grid, &view)
        .with_context(|| format!("{}: cannot build the mesh", args.input.display()))?;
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
    let dest = Destination::from_arg(&args.output);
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
            palette: height_palette(),
            range: grid.z_range().unwrap_or((0.0, 1.0)),
        },
        None => Coloring::Single,
    };
    let opts_for = |lines| DrawOptions {
        width,
        height,
        lines,
        coloring: coloring.clone(),
        ..DrawOptions::default()
    };
    let kind = match args.lines {
        LinesArg::Hardware => LineKind::Hardware,
        LinesArg::Software => LineKind::Software,
    };
    let scene = draw_mesh(&surface, &visibility, &opts_for(kind))?;
    match ext.as_str() {
        "png" => {
            let path = match &dest {
                Destination::File(p) => p,
                Destination::Stdout => bail!("-o -: PNG cannot go to standard output"),
            };
            write_png(&scene.render_rgb(), path)
        }
        _ => {
            let enc = encode_options(args.color_coordinates);
            let mut stats = None;
            write_with(&dest, |w| {
                stats = Some(tek4115::encode_scene(&scene, &enc, w)?);
                Ok(())
            })?;
            let written = stats.map(|s| StreamSummary {
                bytes: s.bytes,
                commands: s.commands,
            });
            if let Some(s) = written {
                eprintln!("{}", s.line());
            }
            // the same mesh with the other line mechanism, for the comparison of §2.4
            let other = match kind {
                LineKind::Hardware => LineKind::Software,
                LineKind::Software => LineKind::Hardware,
            };
            let other_scene = draw_mesh(&surface, &visibility, &opts_for(other))?;
            let o = tek4115::encode_scene(&other_scene, &enc, std::io::sink())?;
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
