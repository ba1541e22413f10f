//! `tunnelvis refine`: refine a grid with McAllister–Roulier shape-preserving splines along
//! every grid line and Coons patches in every cell (report §2.2). Reads and writes grid CSV
//! (`x,y,<value>`, one row per node; rows in any order on input, x fastest on output; the value
//! column keeps its name).

use std::path::PathBuf;

use anyhow::{Context, bail};
use interp::ColumnSpec;
use interp::csv::{Table, grid_from_table, grid_value_column, write_grid_csv_named};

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
    /// Column names of the grid file, `X,Y,Z` (default: `x`, `y` and the one other column,
    /// whose name the output keeps, e.g. `cp`).
    #[arg(long, value_name = "X,Y,Z")]
    pub columns: Option<String>,
}

/// Run `tunnelvis refine`.
pub fn run(args: RefineArgs) -> anyhow::Result<()> {
    check_output(&args.output, &["csv"], Some("csv"))?;
    crate::output::inputs::check_not_inputs(&[&args.output], &[&args.input])?;
    let table = Table::read(&args.input)?;
    let spec = match &args.columns {
        Some(columns) => {
            let cols: Vec<&str> = columns.split(',').map(str::trim).collect();
            let [x, y, z] = cols[..] else {
                bail!("--columns {columns:?}: expected three names X,Y,Z");
            };
            ColumnSpec {
                x: x.into(),
                y: y.into(),
                z: z.into(),
            }
        }
        None => ColumnSpec {
            z: grid_value_column(&table, "x", "y")?,
            ..ColumnSpec::default()
        },
    };
    let (kx, ky) = (
        args.fx.unwrap_or(args.factor),
        args.fy.unwrap_or(args.factor),
    );
    if kx == 0 || ky == 0 {
        bail!("refinement factors must be at least 1 (got {kx} × {ky})");
    }
    let grid = grid_from_table(&table, &spec)?;
    let fine = interp::refine(&grid, kx, ky)
        .with_context(|| format!("{}: --factor/--fx/--fy {kx} × {ky}", args.input.display()))?;
    let destination = Destination::from_arg(&args.output);
    write_with(&destination, |w| {
        Ok(write_grid_csv_named(&fine, &spec.z, w)?)
    })?;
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
