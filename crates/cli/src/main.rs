//! `tunnelvis`: the command-line front end. Thin by design: every subcommand parses its
//! arguments, calls the library crates and writes files; the work lives in `crates/*`.

use clap::{Parser, Subcommand};

mod cmd;
mod flags;
mod job;
mod live;
mod mpi;
mod output;

/// Wind-tunnel data to pictures: pressure-tap grids and particle-volume renders, written as PNG
/// or as Tektronix 4115 command streams (.tek), which `view` and `transcript` read back.
///
/// A re-creation of Luan & Martin, "Two Computer Graphics Systems for the Visualization of
/// Pressure Distributions and Airflow in Wind Tunnel Experimentation" (UVa RM-85-01, 1985).
#[derive(Parser)]
#[command(
    name = "tunnelvis",
    version,
    propagate_version = true,
    after_help = "Every output file is written to a temporary file beside it and renamed into \
                  place when complete, so a failed run keeps the previous file.\n\
                  Environment: TUNNELVIS_FSYNC=1 also syncs each output to disk before the \
                  rename (off by default: it matters only across an OS crash or power loss)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render every picture tunnelvis can make from embedded and bundled data into a folder.
    Demo(cmd::demo::DemoArgs),
    /// Grid scattered pressure taps onto a regular grid with Akima's 1978 method (report §2.1).
    Grid(cmd::grid::GridArgs),
    /// Surface mesh of a grid from any viewpoint, hidden lines removed exactly (report §2.4).
    Mesh(cmd::mesh::MeshArgs),
    /// Refine a grid with shape-preserving splines and Coons patches (report §2.2).
    Refine(cmd::refine::RefineArgs),
    /// Colour contour map of taps or a grid (report §2.3) to PNG, SVG or .tek.
    Contour(cmd::contour::ContourArgs),
    /// Render a particle-density volume with obstacles (report Ch. 3–4) to PNG or .tek.
    Volume(cmd::volume::VolumeArgs),
    /// Convert a volume, a PLOT3D block (resampled) or a pressure grid to .vti, .vtk or .raw
    /// (+ .nhdr).
    Convert(cmd::convert::ConvertArgs),
    /// Print what a file holds (format, layout, blocks, dimensions, arrays with value ranges) as
    /// `key: value` lines or JSON.
    Info(cmd::info::InfoArgs),
    /// Render a time sequence of volumes as a movie (report Ch. 5.3): GIF, APNG, numbered PNGs
    /// or a .tek stream with a PAGE before each frame.
    Animate(cmd::animate::AnimateArgs),
    /// Emulate a Tektronix 4115B: decode a .tek stream and save the screen as PNG.
    View(cmd::view::ViewArgs),
    /// List the commands of a .tek stream, one per line.
    Transcript(cmd::transcript::TranscriptArgs),
    /// Send a .tek stream to a real or emulated 4115 over a serial line (XON/XOFF, pacing,
    /// resumable: exit code 3 on a line failure, with the command that resumes).
    Send(cmd::send::SendArgs),
    /// Be an emulated 4115 on a serial line or a pseudo-terminal, with snapshots and a live view.
    Term(cmd::term::TermArgs),
}

fn main() -> std::process::ExitCode {
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let cli = match Cli::try_parse_from(&argv) {
        Ok(cli) => cli,
        Err(e) => match flags::negative::message(&e, &argv) {
            Some(message) => {
                eprintln!("tunnelvis: error: {message}");
                return std::process::ExitCode::from(2);
            }
            None => e.exit(),
        },
    };
    // a signal removes the temporaries in flight and exits 130/143 (`term` stops by itself)
    if !matches!(cli.command, Command::Term(_))
        && let Err(e) = output::interrupt::install()
    {
        eprintln!("tunnelvis: error: {e:#}");
        return std::process::ExitCode::FAILURE;
    }
    let result = match cli.command {
        Command::Demo(a) => cmd::demo::run(a),
        Command::Grid(a) => cmd::grid::run(a),
        Command::Mesh(a) => cmd::mesh::run(a),
        Command::Refine(a) => cmd::refine::run(a),
        Command::Contour(a) => cmd::contour::run(a),
        Command::Volume(a) => cmd::volume::run(a),
        Command::Animate(a) => cmd::animate::run(a),
        Command::View(a) => cmd::view::run(a),
        Command::Convert(a) => cmd::convert::run(a),
        Command::Info(a) => cmd::info::run(a),
        Command::Transcript(a) => cmd::transcript::run(a),
        Command::Send(a) => cmd::send::run(a),
        Command::Term(a) => cmd::term::run(a),
    };
    // a signal that arrived during the run wins over its result, even if the handler thread
    // has not woken yet (the check and the exit hold the handler's lock)
    let code = match result {
        Ok(()) => 0,
        Err(e) => {
            if e.downcast_ref::<mpi::Reported>().is_none() {
                eprintln!("tunnelvis: error: {e:#}");
            }
            if e.chain().any(|c| c.is::<output::LineFailure>()) {
                output::EXIT_RESUMABLE
            } else {
                1
            }
        }
    };
    output::interrupt::exit_with(code)
}
