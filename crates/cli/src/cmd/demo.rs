//! `tunnelvis demo`: every picture tunnelvis makes today, from data embedded in the binary.
//!
//! The demo is a script of ordinary `tunnelvis` command lines: each step is printed as the
//! exact command a user can re-run, parsed by the same clap definitions and executed by the same
//! subcommand code. Inputs that are not synthetic (the ONERA M6 taps, the kitchen CFD volume)
//! are embedded copies of `fixtures/data/` and are first written into the output folder, so
//! every printed command works from that folder's contents alone.
//!
//! What it makes (in `--out`, default `demo-out/`):
//! 1. the report's Ch. 3–4 picture: a 150³ synthetic smoke plume past a solid sphere, as PNG
//!    (450×450, 3×3-pixel display units), as a 4115 stream painted with RUNLENGTH WRITE 50 display
//!    units per command, and that stream decoded by the emulator (checked against the direct render);
//!    the plume from a turned eye and lit from the side with shadows (Ch. 5.2), and the smoke
//!    advancing as a looping GIF (Ch. 5.3, `tunnelvis animate`);
//! 2. the real kitchen CFD volume (pollutant with a solid counter and hood);
//! 3. the ONERA M6 upper-surface taps gridded by Akima (Ch. 2.1) and refined by splines + Coons
//!    (Ch. 2.2) to CSV grids;
//! 4. the ONERA M6 upper-surface Cp contour map (report §2.3) on the physical planform with
//!    iso-lines, as PNG (direct render), SVG and a 4115 stream, and the emulator's screen of the
//!    stream (checked against the direct render);
//! 5. the ONERA M6 upper-surface −Cp surface mesh (report §2.4) over the planform, hidden lines
//!    removed exactly, from above and from below, as PNG, SVG and hardware- and software-line
//!    4115 streams with the emulator's screens;
//! 6. readable transcripts of the streams.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Parser;

/// The ONERA M6 taps (AGARD AR-138 test 2308), one row per tap.
const ONERA_CSV: &[u8] = include_bytes!("../../../../fixtures/data/onera_m6_test2308_cp.csv");
/// The kitchen pollutant concentration c1, 28×24×17 float32 little-endian, x fastest.
const KITCHEN_C1: &[u8] = include_bytes!("../../../../fixtures/data/kitchen_c1_28x24x17_f32le.raw");
/// The kitchen array h1, 28×24×17 float32 little-endian, x fastest (`--color-by`).
const KITCHEN_H1: &[u8] = include_bytes!("../../../../fixtures/data/kitchen_h1_28x24x17_f32le.raw");
/// The kitchen solid mask (1 where `vpor == 0`), 28×24×17 bytes.
const KITCHEN_SOLID: &[u8] =
    include_bytes!("../../../../fixtures/data/kitchen_solid_vpor0_28x24x17_u8.raw");

/// VTK's PLOT3D combustor grid, 57×33×25, big-endian single precision, whole, no IBLANK.
const COMBUSTOR_XYZ: &[u8] = include_bytes!("../../../../fixtures/data/combustor/combxyz.bin");
/// Its Q solution (ρ, ρu, ρv, ρw, e₀).
const COMBUSTOR_Q: &[u8] = include_bytes!("../../../../fixtures/data/combustor/combq.bin");

/// Arguments of `tunnelvis demo`.
#[derive(clap::Args, Debug)]
pub struct DemoArgs {
    /// Folder for the pictures, streams, grids and transcripts (created if missing).
    #[arg(long, default_value = "demo-out")]
    pub out: PathBuf,
    /// Edge of the synthetic plume volume (the report's 150; smaller is faster).
    #[arg(long, default_value_t = 150)]
    pub size: usize,
}

/// Any subcommand's arguments, parsed from a command line exactly as `tunnelvis` would.
#[derive(Parser)]
#[command(name = "tunnelvis")]
struct Step {
    #[command(subcommand)]
    command: StepCommand,
}

#[derive(clap::Subcommand)]
enum StepCommand {
    Grid(super::grid::GridArgs),
    Refine(super::refine::RefineArgs),
    Contour(super::contour::ContourArgs),
    Volume(super::volume::VolumeArgs),
    Animate(super::animate::AnimateArgs),
    View(super::view::ViewArgs),
    Transcript(super::transcript::TranscriptArgs),
    Mesh(super::mesh::MeshArgs),
}

/// Print a command line, parse it with the real definitions and run it in `dir`.
fn step(dir: &Path, what: &str, args: &[&str]) -> anyhow::Result<()> {
    eprintln!("\n== {what}\n$ tunnelvis {}", args.join(" "));
    let start = Instant::now();
    let argv = std::iter::once("tunnelvis").chain(args.iter().copied());
    let parsed = Step::try_parse_from(argv).context("demo step did not parse")?;
    let here = std::env::current_dir().context("cannot read the current directory")?;
    std::env::set_current_dir(dir).with_context(|| format!("cannot enter {}", dir.display()))?;
    let result = match parsed.command {
        StepCommand::Grid(a) => super::grid::run(a),
        StepCommand::Refine(a) => super::refine::run(a),
        StepCommand::Contour(a) => super::contour::run(a),
        StepCommand::Volume(a) => super::volume::run(a),
        StepCommand::Animate(a) => super::animate::run(a),
        StepCommand::View(a) => super::view::run(a),
        StepCommand::Transcript(a) => transcript_to_file(a),
        StepCommand::Mesh(a) => super::mesh::run(a),
    };
    std::env::set_current_dir(&here).context("cannot return to the starting directory")?;
    result.with_context(|| format!("demo step failed: tunnelvis {}", args.join(" ")))?;
    eprintln!("   ({:.2} s)", start.elapsed().as_secs_f64());
    Ok(())
}

/// `transcript` prints to stdout; the demo keeps it in a file named after the stream.
fn transcript_to_file(args: super::transcript::TranscriptArgs) -> anyhow::Result<()> {
    let bytes = std::fs::read(&args.input)
        .with_context(|| format!("cannot read {}", args.input.display()))?;
    let text = tek4115::transcript::transcript(
        &bytes,
        tek4115::transcript::TranscriptOptions {
            offsets: args.offsets,
            max_values: args.max_values,
        },
    );
    let out = args.input.with_extension("transcript.txt");
    write_input_file(&out, text.as_bytes())?;
    eprintln!("   wrote {}", out.display());
    Ok(())
}

/// Write a whole file atomically through the CLI's output module.
fn write_input_file(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let destination = crate::output::Destination::File(path.to_path_buf());
    crate::output::write_with(&destination, |w| Ok(w.write_all(bytes)?))
}

fn write_input(dir: &Path, name: &str, bytes: &[u8]) -> anyhow::Result<()> {
    write_input_file(&dir.join(name), bytes)
}

/// Largest per-channel difference between two same-sized RGB images.
fn max_channel_difference(a: &image::RgbImage, b: &image::RgbImage) -> anyhow::Result<u8> {
    if a.dimensions() != b.dimensions() {
        bail!(
            "images differ in size: {:?} vs {:?}",
            a.dimensions(),
            b.dimensions()
        );
    }
    Ok(a.as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap_or(0))
}

/// Largest channel difference RGB 0–100 colour coordinates can cause: each map entry is rounded
/// to a percent, 255/100/2 < 1.3, so one level of 255 after the emulator's rounding back.
const RGB_PERCENT_ROUNDING: u8 = 1;

/// The emulator's screen of a machine-RGB stream must equal the direct render exactly: both
/// paint the same indexed raster through the same colour map, and machine RGB (0–255) names every
/// grey the map holds. Any difference fails the demo.
fn check_screen_equals_direct(emulated: &Path, direct: &Path) -> anyhow::Result<()> {
    check_screen_matches_direct(emulated, direct, 0)
}

/// The emulator's screen must match the direct render within `tolerance` levels per channel
/// (0 = exactly; [`RGB_PERCENT_ROUNDING`] for an RGB 0–100 stream). Anything more fails the demo.
fn check_screen_matches_direct(
    emulated: &Path,
    direct: &Path,
    tolerance: u8,
) -> anyhow::Result<()> {
    let load = |p: &Path| {
        image::open(p)
            .with_context(|| format!("cannot read {}", p.display()))
            .map(|i| i.to_rgb8())
    };
    let diff = max_channel_difference(&load(emulated)?, &load(direct)?)
        .with_context(|| format!("{} vs {}", emulated.display(), direct.display()))?;
    eprintln!("   emulator screen vs direct render: largest channel difference {diff} (of 255)");
    if diff > tolerance {
        bail!(
            "the emulator's screen {} differs from the direct render {} by up to {diff} of 255 \
             per channel; at most {tolerance} is allowed",
            emulated.display(),
            direct.display()
        );
    }
    Ok(())
}

/// Run `tunnelvis demo`.
pub fn run(args: DemoArgs) -> anyhow::Result<()> {
    if !(8..=512).contains(&args.size) {
        bail!(
            "--size {}: use 8..=512 (the report's volume is 150)",
            args.size
        );
    }
    let dir = &args.out;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    eprintln!("tunnelvis demo → {}/", dir.display());
    write_input(dir, "onera_m6_test2308_cp.csv", ONERA_CSV)?;
    write_input(dir, "kitchen_c1_28x24x17_f32le.raw", KITCHEN_C1)?;
    write_input(dir, "kitchen_h1_28x24x17_f32le.raw", KITCHEN_H1)?;
    write_input(dir, "kitchen_solid_28x24x17_u8.raw", KITCHEN_SOLID)?;
    write_input(dir, "combxyz.bin", COMBUSTOR_XYZ)?;
    write_input(dir, "combq.bin", COMBUSTOR_Q)?;
    let size = args.size.to_string();

    // 1. The report's particle system: a smoke plume past a solid sphere (Ch. 3 and 4).
    let plume = ["--synthetic", "sphere", "--size", size.as_str()];
    step(
        dir,
        "Ch. 3-4: synthetic smoke plume past a sphere, 3x3-pixel display units (PNG)",
        &[&["volume"], &plume[..], &["-o", "plume.png"]].concat(),
    )?;
    step(
        dir,
        "the same picture as a Tektronix 4115 stream, RUNLENGTH WRITE 50 display units per command",
        &[
            &["volume"],
            &plume[..],
            &[
                "-o",
                "plume.tek",
                "--runlength",
                "report",
                "--color-coordinates",
                "machine",
            ],
        ]
        .concat(),
    )?;
    step(
        dir,
        "the whole 1280x1024 screen as rendered directly",
        &[
            &["volume"],
            &plume[..],
            &["--screen", "-o", "plume_direct_screen.png"],
        ]
        .concat(),
    )?;
    // Ch. 5.2: the eye turned about the volume, and a separate light casting shadows.
    step(
        dir,
        "Ch. 5.2: the plume seen from yaw 35, pitch 25 (--method auto: shear-warp of the slices)",
        &[
            &["volume"],
            &plume[..],
            &["--rotate", "35,25", "-o", "plume_rotated.png"],
        ]
        .concat(),
    )?;
    step(
        dir,
        "Ch. 5.2: lit from the side (+i, a little toward the eye): the sphere shadows the smoke",
        &[
            &["volume"],
            &plume[..],
            &[
                "--rotate",
                "20,10",
                "--light",
                "1,0.3,-0.2",
                "-o",
                "plume_lit.png",
            ],
        ]
        .concat(),
    )?;
    // Ch. 5.3: the smoke advancing as a movie.
    step(
        dir,
        "Ch. 5.3: the plume's time axis, 20 frames at 16 frames/s, looping GIF",
        &[
            &["animate"],
            &plume[..],
            &["--frame-count", "20", "--zoom", "2", "-o", "plume.gif"],
        ]
        .concat(),
    )?;
    step(
        dir,
        "decode the stream with the 4115 emulator",
        &["view", "plume.tek", "-o", "plume_screen.png"],
    )?;
    check_screen_equals_direct(
        &dir.join("plume_screen.png"),
        &dir.join("plume_direct_screen.png"),
    )?;
    step(
        dir,
        "readable transcript of the stream",
        &["transcript", "plume.tek", "--offsets", "--max-values", "8"],
    )?;

    // 2. Real CFD data: the kitchen pollutant with its solid counter and hood.
    let kitchen = [
        "kitchen_c1_28x24x17_f32le.raw",
        "--dims",
        "28,24,17",
        "--obstacle",
        "kitchen_solid_28x24x17_u8.raw",
        "--clamp-negative",
        "--density-scale",
        "60",
        "--fractional-planes",
        "--view-axis=-x",
        "--orientation",
        "xy",
        "--zoom",
        "12",
    ];
    step(
        dir,
        "real CFD volume: kitchen pollutant c1 with solid counter and hood, looking along -x",
        &[&["volume"], &kitchen[..], &["-o", "kitchen.png"]].concat(),
    )?;
    step(
        dir,
        "the kitchen as a 4115 stream (whichever of RASTER/RUNLENGTH is smaller per row)",
        &[
            &["volume"],
            &kitchen[..],
            &[
                "-o",
                "kitchen.tek",
                "--runlength",
                "auto",
                "--color-coordinates",
                "machine",
            ],
        ]
        .concat(),
    )?;
    step(
        dir,
        "decode it with the emulator",
        &["view", "kitchen.tek", "-o", "kitchen_screen.png"],
    )?;

    // 2b. A curvilinear PLOT3D CFD block: the combustor's density, resampled onto a lattice.
    step(
        dir,
        "PLOT3D curvilinear grid: VTK's combustor density (57x33x25 nodes), resampled by point location",
        &[
            "volume",
            "combxyz.bin",
            "--q",
            "combq.bin",
            "--array",
            "density",
            "--resample",
            "120,80,95",
            "--fractional-planes",
            "--density-scale",
            "2",
            "--orientation",
            "xy",
            "--zoom",
            "3",
            "-o",
            "combustor.png",
        ],
    )?;

    // 2c. The same real data as an engineer would show them (issue 24): the kitchen upsampled,
    // turned, obstacles with smooth normals, windowed and exposed from its own densities, in a
    // colour map with its bar; the same view tinted by h1 (--color-by); the combustor with its
    // background removed by --window auto.
    let kitchen_turned = [
        "volume",
        "kitchen_c1_28x24x17_f32le.raw",
        "--dims",
        "28,24,17",
        "--obstacle",
        "kitchen_solid_28x24x17_u8.raw",
        "--clamp-negative",
        "--upsample",
        "4",
        "--view-dir=-1,0.4,0.5",
        "--window",
        "auto",
        "--exposure",
        "auto",
    ];
    step(
        dir,
        "the kitchen at its best: upsampled 4x, turned, smooth obstacles, --window/--exposure auto, viridis with a colour bar",
        &[
            &kitchen_turned[..],
            &[
                "--palette",
                "viridis",
                "--colorbar",
                "--zoom",
                "3",
                "-o",
                "kitchen_best.png",
            ],
        ]
        .concat(),
    )?;
    step(
        dir,
        "the kitchen's pollutant tinted by h1 (--color-by: α scaled per channel by the palette at each voxel's h1), red high, blue low",
        &[
            &kitchen_turned[..],
            &[
                "--color-by",
                "kitchen_h1_28x24x17_f32le.raw",
                "--color-range",
                "19000:24000",
                "--colorbar",
                "-o",
                "kitchen_color_by.png",
            ],
        ]
        .concat(),
    )?;
    step(
        dir,
        "the combustor with its background removed: --window auto --exposure auto (the default lattice upsampled to >= 400 px)",
        &[
            "volume",
            "combxyz.bin",
            "--q",
            "combq.bin",
            "--window",
            "auto",
            "--exposure",
            "auto",
            "--palette",
            "viridis",
            "--colorbar",
            "--orientation",
            "xy",
            "-o",
            "combustor_window.png",
        ],
    )?;

    // 3. The pressure system (Ch. 2.1-2.2) on the ONERA M6 upper surface.
    step(
        dir,
        "Ch. 2.1: Akima gridding of the 185 upper-surface ONERA M6 taps (x/c by eta)",
        &[
            "grid",
            "onera_m6_test2308_cp.csv",
            "--z",
            "cp",
            "--filter",
            "surface=upper",
            "--nx",
            "41",
            "--ny",
            "41",
            "-o",
            "onera_grid.csv",
        ],
    )?;
    step(
        dir,
        "Ch. 2.2: shape-preserving splines + Coons patches, every cell into 8x8",
        &[
            "refine",
            "onera_grid.csv",
            "--factor",
            "8",
            "-o",
            "onera_fine.csv",
        ],
    )?;

    // 4. The contour map (Ch. 2.3) of the same taps, on the physical planform.
    let onera_map = [
        "contour",
        "onera_m6_test2308_cp.csv",
        "--z",
        "cp",
        "--filter",
        "surface=upper",
        "--planform",
        "--isolines",
        "--title",
        "Cp",
    ];
    step(
        dir,
        "Ch. 2.3: ONERA M6 upper-surface Cp contour map on the wing planform, iso-lines (PNG)",
        &[&onera_map[..], &["-o", "onera_cp.png"]].concat(),
    )?;
    step(
        dir,
        "the same map as SVG (vectors and text, the map as an embedded image)",
        &[&onera_map[..], &["-o", "onera_cp.svg"]].concat(),
    )?;
    step(
        dir,
        "the same map as a 4115 stream (cheaper of RASTER/RUNLENGTH WRITE per row)",
        &[&onera_map[..], &["-o", "onera_cp.tek"]].concat(),
    )?;
    step(
        dir,
        "decode it with the emulator",
        &["view", "onera_cp.tek", "-o", "onera_cp_screen.png"],
    )?;
    // RGB 0–100 rounds each colour-map entry to a percent: one level of 255 at most.
    check_screen_matches_direct(
        &dir.join("onera_cp_screen.png"),
        &dir.join("onera_cp.png"),
        RGB_PERCENT_ROUNDING,
    )?;
    step(
        dir,
        "readable transcript of the map's stream",
        &[
            "transcript",
            "onera_cp.tek",
            "--offsets",
            "--max-values",
            "8",
        ],
    )?;

    // 5. The general surface mesh (Ch. 2.4): ONERA upper-surface −Cp over the wing planform,
    // hidden lines removed exactly, from above and from below, every output kind.
    for (name, azimuth, elevation) in [("above", "30", "25"), ("below", "210", "-30")] {
        let base = format!("onera_mesh_{name}");
        let view = [
            "onera_m6_test2308_cp.csv",
            "--z",
            "cp",
            "--filter",
            "surface=upper",
            "--nx",
            "21",
            "--ny",
            "15",
            "--negate",
            "--planform",
            "--exaggerate",
            "0.3",
            "--azimuth",
            azimuth,
            "--elevation",
            elevation,
        ];
        for (ext, lines) in [
            ("png", "hardware"),
            ("svg", "hardware"),
            ("hardware.tek", "hardware"),
            ("software.tek", "software"),
        ] {
            let out = format!("{base}.{ext}");
            let mut args = vec!["mesh"];
            args.extend(view);
            args.extend(["--lines", lines, "-o", &out]);
            step(
                dir,
                &format!("Ch. 2.4: ONERA M6 -Cp mesh from {name}, {lines} lines -> {out}"),
                &args,
            )?;
        }
        for lines in ["hardware", "software"] {
            let tek = format!("{base}.{lines}.tek");
            let screen = format!("{base}.{lines}_screen.png");
            step(
                dir,
                &format!("decode the {lines}-lines stream with the emulator"),
                &["view", &tek, "-o", &screen],
            )?;
        }
    }

    eprintln!(
        "\nDone. Open {0}/plume.png, {0}/plume_screen.png, {0}/plume_rotated.png, \
         {0}/plume_lit.png, {0}/plume.gif, {0}/kitchen.png, {0}/kitchen_best.png, {0}/kitchen_color_by.png, {0}/combustor.png, \
         {0}/combustor_window.png, {0}/onera_cp.png, \
         {0}/onera_cp.svg, {0}/onera_cp_screen.png; \
         the grids are {0}/onera_grid.csv and {0}/onera_fine.csv.\n\
         Hidden-line meshes: {0}/onera_mesh_above.png and {0}/onera_mesh_below.png (also .svg, \
         .hardware.tek, .software.tek and the emulator's _screen.png).\n\
         MPI scale-out (not part of the demo): build with --features mpi and run `volume` or \
         `animate` with --mpi under mpirun (README, docs/mpi.md).",
        dir.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("tunnelvis-demo-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_screen_one_level_off_the_direct_render_fails_the_demo() {
        let dir = scratch("screens");
        let (a, b) = (dir.join("a.png"), dir.join("b.png"));
        let mut img = image::RgbImage::from_pixel(4, 3, image::Rgb([10, 20, 30]));
        crate::output::write_png(&img, &a).unwrap();
        crate::output::write_png(&img, &b).unwrap();
        check_screen_equals_direct(&a, &b).unwrap();
        img.put_pixel(3, 2, image::Rgb([10, 21, 30]));
        crate::output::write_png(&img, &b).unwrap();
        let e = check_screen_equals_direct(&a, &b).unwrap_err();
        assert!(format!("{e:#}").contains("by up to 1 of 255"), "{e:#}");
        let small = image::RgbImage::new(2, 2);
        crate::output::write_png(&small, &b).unwrap();
        assert!(check_screen_equals_direct(&a, &b).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
