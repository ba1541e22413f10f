//! `tunnelvis`: the command-line front end. Thin by design: every subcommand parses its
//! arguments, calls the library crates and writes files; the work lives in `crates/*`.

use clap::{Parser, Subcommand};

mod cmd;
mod movie;
// Shared by every writer; parts are unused until each command is moved onto it (issue 8).
#[allow(dead_code)]
mod output;

/// Wind-tunnel data to pictures: pressure-tap grids and particle-volume renders, written as PNG
/// or as Tektronix 4115 command streams (.tek), which `view` and `transcript` read back.
///
/// A re-creation of Luan & Martin, "Two Computer Graphics Systems for the Visualization of
/// Pressure Distributions and Airflow in Wind Tunnel Experimentation" (UVa RM-85-01, 1985).
#[derive(Parser)]
#[command(name = "tunnelvis", version, propagate_version = true)]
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
    /// Refine a grid with shape-preserving splines and Coons patches (report §2.2).
    Refine(cmd::refine::RefineArgs),
    /// Render a particle-density volume with obstacles (report Ch. 3–4) to PNG or .tek.
    Volume(cmd::volume::VolumeArgs),
    /// Render a time sequence of volumes as a movie (report Ch. 5.3): GIF, APNG, numbered PNGs
    /// or a .tek stream with a PAGE before each frame.
    Animate(cmd::animate::AnimateArgs),
    /// Emulate a Tektronix 4115B: decode a .tek stream and save the screen as PNG.
    View(cmd::view::ViewArgs),
    /// List the commands of a .tek stream, one per line.
    Transcript(cmd::transcript::TranscriptArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo(a) => cmd::demo::run(a),
        Command::Grid(a) => cmd::grid::run(a),
        Command::Refine(a) => cmd::refine::run(a),
        Command::Volume(a) => cmd::volume::run(a),
        Command::Animate(a) => cmd::animate::run(a),
        Command::View(a) => cmd::view::run(a),
        Command::Transcript(a) => cmd::transcript::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tunnelvis: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
