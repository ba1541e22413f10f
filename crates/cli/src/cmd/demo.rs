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
//! 4. readable transcripts of the streams.
//!
//! Contour maps and hidden-line meshes of the pressure grids come with their own issues; the
//! demo lists them as not yet built rather than pretending.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Parser;

/// The ONERA M6 taps (AGARD AR-138 test 2308), one row per tap.
const ONERA_CSV: &[u8] = include_bytes!("../../../../fixtures/data/onera_m6_test2308_cp.csv");
/// The kitchen pollutant concentration c1, 28×24×17 float32 little-endian, x fastest.
const KITCHEN_C1: &[u8] = include_bytes!("../../../../fixtures/data/kitchen_c1_28x24x17_f32le.raw");
/// The kitchen solid mask (1 where `vpor == 0`), 28×24×17 bytes.
const KITCHEN_SOLID: &[u8] =
    include_bytes!("../../../../fixtures/data/kitchen_solid_vpor0_28x24x17_u8.raw");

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
    Volume(super::volume::VolumeArgs),
    Animate(super::animate::AnimateArgs),
    View(super::view::ViewArgs),
    Transcript(super::transcript::TranscriptArgs),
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
        StepCommand::Volume(a) => super::volume::run(a),
        StepCommand::Animate(a) => super::animate::run(a),
        StepCommand::View(a) => super::view::run(a),
        StepCommand::Transcript(a) => transcript_to_file(a),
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
    std::fs::write(&out, text).with_context(|| format!("cannot write {}", out.display()))?;
    eprintln!("   wrote {}", out.display());
    Ok(())
}

fn write_input(dir: &Path, name: &str, bytes: &[u8]) -> anyhow::Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// Largest per-channel difference between two same-sized PNGs.
fn max_channel_difference(a: &Path, b: &Path) -> anyhow::Result<u8> {
    let load = |p: &Path| {
        image::open(p)
            .with_context(|| format!("cannot read {}", p.display()))
            .map(|i| i.to_rgb8())
    };
    let (a, b) = (load(a)?, load(b)?);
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
    write_input(dir, "kitchen_solid_28x24x17_u8.raw", KITCHEN_SOLID)?;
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
            &["-o", "plume.tek", "--runlength", "report"],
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
        "Ch. 5.2: the plume seen from yaw 35, pitch 25 (rays through the lattice, 3-D DDA)",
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
    let diff = max_channel_difference(
        &dir.join("plume_screen.png"),
        &dir.join("plume_direct_screen.png"),
    )?;
    eprintln!("   emulator screen vs direct render: largest channel difference {diff} (of 255)");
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
            &["-o", "kitchen.tek", "--runlength", "auto"],
        ]
        .concat(),
    )?;
    step(
        dir,
        "decode it with the emulator",
        &["view", "kitchen.tek", "-o", "kitchen_screen.png"],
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

    eprintln!(
        "\nDone. Open {0}/plume.png, {0}/plume_screen.png, {0}/kitchen.png; \
         the grids are {0}/onera_grid.csv and {0}/onera_fine.csv.\n\
         Not built yet (later issues): contour maps and hidden-line meshes of the grids, \
         serial streaming, rotated views.",
        dir.display()
    );
    Ok(())
}
