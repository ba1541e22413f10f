//! `tunnelvis refine`: refine a grid with McAllister–Roulier shape-preserving splines along
//! every grid line and Coons patches in every cell (report §2.2). Reads and writes grid CSV
//! (`x,y,z`, one row per node; rows in any order on input, x fastest on output).

use std::path::PathBuf;

use anyhow::{Context, bail};
use interp::ColumnSpec;
use interp::csv::{read_grid_csv, write_grid_csv};

use crate::output::{Destination, check_output, write_with};

/// Arguments of `tunnelvis refine`.
#[derive(clap::Args, Debug)]
pub struct RefineArgs {
    /// Input grid CSV (as written by `tunnelvis grid`).
    pub input: PathBuf,
    /// Output grid CSV; `-` writes standard output.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Split every cell into FACTOR × FACTOR sub-cells. The refined grid, ((nx − 1)·FX + 1) ×
    /// ((ny − 1)·FY + 1) nodes, may have at most 16777216 (4096²).
    #[arg(long, default_value_t = 8)]
    pub factor: usize,
    /// Factor in x only (overrides --factor).
    #[arg(long)]
    pub fx: Option<usize>,
    /// Factor in y only (overrides --factor).
    #[arg(long)]
    pub fy: Option<usize>,
    /// Column names of the grid file, `X,Y,Z` (default `x,y,z`).
    #[arg(long, value_name = "X,Y,Z", default_value = "x,y,z")]
    pub columns: String,
}

/// Run `tunnelvis refine`.
pub fn run(args: RefineArgs) -> anyhow::Result<()> {
    let cols: Vec<&str> = args.columns.split(',').map(str::trim).collect();
    let [x, y, z] = cols[..] else {
        bail!("--columns {:?}: expected three names X,Y,Z", args.columns);
    };
    let spec = ColumnSpec {
        x: x.into(),
        y: y.into(),
        z: z.into(),
    };
    let (kx, ky) = (
        args.fx.unwrap_or(args.factor),
        args.fy.unwrap_or(args.factor),
    );
    if kx == 0 || ky == 0 {
        bail!("refinement factors must be at least 1 (got {kx} × {ky})");
    }
    check_output(&args.output, &["csv"], Some("csv"))?;
    let grid = read_grid_csv(&args.input, &spec)?;
    let fine = interp::refine(&grid, kx, ky)
        .with_context(|| format!("{}: --factor/--fx/--fy {kx} × {ky}", args.input.display()))?;
    let destination = Destination::from_arg(&args.output);
    write_with(&destination, |w| Ok(write_grid_csv(&fine, w)?))?;
    eprintln!(
        "tunnelvis refine: {}×{} → {}×{} grid {} ({} nodes without value)",
        grid.nx(),
        grid.ny(),
        fine.nx(),
        fine.ny(),
        destination.display(),
        fine.missing_count()
    );
    Ok(())
}
