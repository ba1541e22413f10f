//! `tunnelvis grid`: scattered pressure taps → regular grid with Akima's 1978 method
//! (report §2.1), or Akima 1996, or the partition-of-unity RBF (`--method`). Input: CSV/whitespace text with a header, or Tecplot ASCII (`.tec`, `.dat`,
//! `.plt`, or any file starting with TITLE/VARIABLES/ZONE). Output: grid CSV `x,y,<z column>`
//! (the value column keeps its input name, e.g. `cp`), one row per node, x fastest, `NaN` where
//! there is no value.

use std::path::PathBuf;

use interp::csv::write_grid_csv_named;
use interp::pressure_input::{GriddedTaps, grid_taps};

use crate::flags::taps::{GridNodes, Method, TapOptions, warn_on_ringing};
use crate::output::{Destination, check_output, write_with};

/// Arguments of `tunnelvis grid`.
#[derive(clap::Args, Debug)]
pub struct GridArgs {
    /// Scattered samples: CSV/TSV/whitespace text with a header, or Tecplot ASCII.
    pub input: PathBuf,
    /// Output grid CSV (`x,y,<value column>`, x fastest; `NaN` = no value); `-` writes
    /// standard output.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Grid nodes.
    #[command(flatten)]
    pub nodes: GridNodes,
    /// Which columns to read, which rows to keep and how to grid them.
    #[command(flatten)]
    pub taps: TapOptions,
}

/// Run `tunnelvis grid`.
pub fn run(args: GridArgs) -> anyhow::Result<()> {
    check_output(&args.output, &["csv"], Some("csv"))?;
    crate::output::inputs::check_not_inputs(&[&args.output], &[&args.input])?;
    let GriddedTaps {
        samples,
        grid,
        report,
        ringing,
    } = grid_taps(&args.input, &args.taps.gridding(args.nodes)?)?;
    warn_on_ringing(&args.input, ringing);
    let destination = Destination::from_arg(&args.output);
    write_with(&destination, |w| {
        Ok(write_grid_csv_named(&grid, &args.taps.z_column, w)?)
    })?;
    let pieces = match args.taps.method {
        Method::Rbf => format!("{} patches", report.patches),
        _ => format!("{} triangles", report.triangles),
    };
    eprintln!(
        "tunnelvis grid: {} samples ({} distinct, {pieces}) → {}×{} grid {}: {} nodes inside the data hull, {} extrapolated, {} without value",
        samples.len(),
        report.data_points,
        args.nodes.nx,
        args.nodes.ny,
        destination.display(),
        report.inside,
        report.extrapolated,
        report.missing
    );
    Ok(())
}
