//! `tunnelvis grid`: scattered pressure taps → regular grid with Akima's 1978 method
//! (report §2.1). Input: CSV/whitespace text with a header, or Tecplot ASCII (`.tec`, `.dat`,
//! `.plt`, or any file starting with TITLE/VARIABLES/ZONE). Output: grid CSV `x,y,z`, one row per
//! node, x fastest, `NaN` where there is no value.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use interp::akima::{AkimaInterpolant, AkimaMethod, AkimaOptions, DEFAULT_NCP};
use interp::csv::write_grid_csv;
use interp::grid::MAX_NODES;
use interp::{ColumnSpec, DuplicatePolicy, RowFilter, Samples, linspace};

use crate::output::{Destination, check_output, write_with};

/// Arguments of `tunnelvis grid`.
#[derive(clap::Args, Debug)]
pub struct GridArgs {
    /// Scattered samples: CSV/TSV/whitespace text with a header, or Tecplot ASCII.
    pub input: PathBuf,
    /// Output grid CSV (`x,y,z`, x fastest; `NaN` = no value); `-` writes standard output.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Number of grid nodes in x (at least 2; nx × ny at most 16777216 = 4096²).
    #[arg(long, default_value_t = 41)]
    pub nx: usize,
    /// Number of grid nodes in y (at least 2; nx × ny at most 16777216 = 4096²).
    #[arg(long, default_value_t = 41)]
    pub ny: usize,
    /// x range `A:B` of the grid (default: the data's bounding box). Use `--xrange=-1:1` for
    /// negative numbers.
    #[arg(long, value_name = "A:B")]
    pub xrange: Option<String>,
    /// y range `C:D` of the grid (default: the data's bounding box).
    #[arg(long, value_name = "C:D")]
    pub yrange: Option<String>,
    /// Extrapolate outside the convex hull of the data (Akima's strips and wedges); without it
    /// such nodes are left empty (`NaN`).
    #[arg(long)]
    pub extrapolate: bool,
    /// Column (or Tecplot variable) holding x.
    #[arg(long = "x", default_value = "x", value_name = "NAME")]
    pub x_column: String,
    /// Column holding y.
    #[arg(long = "y", default_value = "y", value_name = "NAME")]
    pub y_column: String,
    /// Column holding the value z (e.g. `cp`).
    #[arg(long = "z", default_value = "z", value_name = "NAME")]
    pub z_column: String,
    /// Keep only rows where `COLUMN OP VALUE` holds (OP: = != < <= > >=); repeatable, all must
    /// hold. Examples: `surface=upper`, `Z/L>=0`, `zone<=4` (Tecplot zone number).
    #[arg(long = "filter", value_name = "EXPR")]
    pub filters: Vec<String>,
    /// Derivative estimation: `akima1978` (TOMS 526, the report's method) or `akima1996`
    /// (TOMS 761, cubic precision, needs ≥ 10 points).
    #[arg(long, value_enum, default_value_t = Method::Akima1978)]
    pub method: Method,
    /// Neighbours per point for the 1978 derivative estimates (2..=25).
    #[arg(long, default_value_t = DEFAULT_NCP)]
    pub ncp: usize,
    /// Merge samples at identical (x, y) into one with the mean value (default: error).
    #[arg(long)]
    pub merge_duplicates: bool,
}

/// Which Akima variant `--method` selects.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Akima 1978 (ACM TOMS Algorithm 526).
    Akima1978,
    /// Akima 1996 (ACM TOMS Algorithm 761).
    Akima1996,
}

/// Parses `A:B` with finite `A < B`.
pub(crate) fn parse_range(text: &str, what: &str) -> anyhow::Result<(f64, f64)> {
    let (a, b) = text
        .split_once(':')
        .with_context(|| format!("{what} {text:?}: expected A:B"))?;
    let a: f64 = a
        .trim()
        .parse()
        .with_context(|| format!("{what} {text:?}: {a:?} is not a number"))?;
    let b: f64 = b
        .trim()
        .parse()
        .with_context(|| format!("{what} {text:?}: {b:?} is not a number"))?;
    if !(a.is_finite() && b.is_finite() && a < b) {
        bail!("{what} {text:?}: need finite A < B");
    }
    Ok((a, b))
}

/// Reads scattered samples from CSV or Tecplot with the given columns and filters (the format
/// is detected by [`interp::is_tecplot`]).
pub(crate) fn read_samples(
    path: &Path,
    spec: &ColumnSpec,
    filters: &[RowFilter],
) -> anyhow::Result<Samples> {
    Ok(interp::read_scattered(path, spec, filters)?)
}

/// `n` equally spaced grid coordinates over `a..b`, checked: a range so wide that its length
/// overflows, or so narrow that neighbours coincide, is an error naming `what` (the flag, or the
/// data's range).
fn grid_axis(a: f64, b: f64, n: usize, what: &str) -> anyhow::Result<Vec<f64>> {
    let axis = linspace(a, b, n);
    if axis.iter().any(|v| !v.is_finite()) {
        bail!("{what} {a}:{b}: too wide, its {n} grid coordinates overflow");
    }
    if axis.windows(2).any(|w| w[1] <= w[0]) {
        bail!("{what} {a}:{b}: too narrow for {n} distinct grid coordinates");
    }
    Ok(axis)
}

/// Run `tunnelvis grid`.
pub fn run(args: GridArgs) -> anyhow::Result<()> {
    if args.nx < 2 || args.ny < 2 {
        bail!(
            "--nx and --ny must be at least 2 (got {} × {})",
            args.nx,
            args.ny
        );
    }
    if args.nx.checked_mul(args.ny).is_none_or(|n| n > MAX_NODES) {
        bail!(
            "--nx {} --ny {}: at most {MAX_NODES} grid nodes (4096 × 4096)",
            args.nx,
            args.ny
        );
    }
    check_output(&args.output, &["csv"], Some("csv"))?;
    let spec = ColumnSpec {
        x: args.x_column.clone(),
        y: args.y_column.clone(),
        z: args.z_column.clone(),
    };
    let filters: Vec<RowFilter> = args
        .filters
        .iter()
        .map(|f| RowFilter::parse(f))
        .collect::<Result<_, _>>()?;
    let samples = read_samples(&args.input, &spec, &filters)?;
    let Some(((x0, x1), (y0, y1))) = samples.bounding_box() else {
        bail!(
            "{}: no samples (after filters {:?})",
            args.input.display(),
            args.filters
        );
    };
    let input = args.input.display();
    let (xs, ys) = (
        match &args.xrange {
            Some(r) => {
                let (a, b) = parse_range(r, "--xrange")?;
                grid_axis(a, b, args.nx, "--xrange")?
            }
            None if x1 > x0 => grid_axis(x0, x1, args.nx, &format!("{input}: the data's x range"))?,
            None => bail!("{input}: all samples have x = {x0}; give --xrange"),
        },
        match &args.yrange {
            Some(r) => {
                let (c, d) = parse_range(r, "--yrange")?;
                grid_axis(c, d, args.ny, "--yrange")?
            }
            None if y1 > y0 => grid_axis(y0, y1, args.ny, &format!("{input}: the data's y range"))?,
            None => bail!("{input}: all samples have y = {y0}; give --yrange"),
        },
    );
    let options = AkimaOptions {
        method: match args.method {
            Method::Akima1978 => AkimaMethod::Akima1978,
            Method::Akima1996 => AkimaMethod::Akima1996,
        },
        ncp: args.ncp,
        extrapolate: args.extrapolate,
        duplicates: if args.merge_duplicates {
            DuplicatePolicy::Average
        } else {
            DuplicatePolicy::Reject
        },
    };
    let akima = AkimaInterpolant::new(&samples, options)
        .with_context(|| format!("gridding {}", args.input.display()))?;
    let (grid, report) = akima
        .grid(xs, ys)
        .with_context(|| format!("gridding {}", args.input.display()))?;
    let destination = Destination::from_arg(&args.output);
    write_with(&destination, |w| Ok(write_grid_csv(&grid, w)?))?;
    eprintln!(
        "tunnelvis grid: {} samples ({} distinct, {} triangles) → {}×{} grid {}: {} nodes inside the data hull, {} extrapolated, {} without value",
        samples.len(),
        report.data_points,
        report.triangles,
        args.nx,
        args.ny,
        destination.display(),
        report.inside,
        report.extrapolated,
        report.missing
    );
    Ok(())
}
