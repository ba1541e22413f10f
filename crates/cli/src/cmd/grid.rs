//! `tunnelvis grid`: scattered pressure taps → regular grid with Akima's 1978 method
//! (report §2.1), or Akima 1996, or the partition-of-unity RBF (`--method`). Input: CSV/whitespace text with a header, or Tecplot ASCII (`.tec`, `.dat`,
//! `.plt`, or any file starting with TITLE/VARIABLES/ZONE). Output: grid CSV `x,y,<z column>`
//! (the value column keeps its input name, e.g. `cp`), one row per node, x fastest, `NaN` where
//! there is no value.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use interp::akima::{AkimaInterpolant, AkimaMethod, AkimaOptions, DEFAULT_NCP};
use interp::csv::write_grid_csv_named;
use interp::grid::MAX_NODES;
use interp::{
    ColumnSpec, DuplicatePolicy, RbfInterpolant, RbfOptions, RowFilter, Samples, linspace,
};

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
    /// Number of grid nodes in x (at least 2; nx × ny at most 16777216 = 4096²).
    #[arg(long, default_value_t = 41)]
    pub nx: usize,
    /// Number of grid nodes in y (at least 2; nx × ny at most 16777216 = 4096²).
    #[arg(long, default_value_t = 41)]
    pub ny: usize,
    /// Which columns to read, which rows to keep and how to grid them.
    #[command(flatten)]
    pub taps: TapOptions,
}

/// How scattered taps are read and gridded: the columns and filters of `tunnelvis grid`,
/// shared (flattened) by every command that reads tap files (`contour`, `mesh`).
#[derive(clap::Args, Debug, Clone)]
pub struct TapOptions {
    /// x range `A:B` of the grid (default: the data's bounding box). Use `--xrange=-1:1` for
    /// negative numbers.
    #[arg(long, value_name = "A:B")]
    pub xrange: Option<String>,
    /// y range `C:D` of the grid (default: the data's bounding box).
    #[arg(long, value_name = "C:D")]
    pub yrange: Option<String>,
    /// Extrapolate outside the convex hull of the data (Akima's strips and wedges, or rbf's
    /// own patches); without it such nodes are left empty (`NaN`).
    #[arg(long)]
    pub extrapolate: bool,
    /// Column (or Tecplot variable) holding x.
    #[arg(long = "x", default_value = "x", value_name = "NAME")]
    pub x_column: String,
    /// Column holding y.
    #[arg(long = "y", default_value = "y", value_name = "NAME")]
    pub y_column: String,
    /// Column holding the value z (e.g. `cp`); the output grid's value column keeps this name.
    #[arg(long = "z", default_value = "z", value_name = "NAME")]
    pub z_column: String,
    /// Keep only rows where `COLUMN OP VALUE` holds (OP: = != < <= > >=); repeatable, all must
    /// hold. Examples: `surface=upper`, `Z/L>=0`, `zone<=4` (Tecplot zone number).
    #[arg(long = "filter", value_name = "EXPR")]
    pub filters: Vec<String>,
    /// Gridding method: `akima1978` (TOMS 526, the report's method), `akima1996` (TOMS 761,
    /// cubic precision, needs ≥ 10 points) or `rbf` (local polyharmonic splines blended by a
    /// smooth partition of unity: C¹, reproduces quadratics, the most accurate on smooth data).
    #[arg(long, value_enum, default_value_t = Method::Akima1978)]
    pub method: Method,
    /// With `--method rbf`: clamp each local spline to the range of the taps it interpolates,
    /// so the grid never overshoots the local data (at a shock or a step); costs accuracy where
    /// the true surface peaks between taps, and smoothness where a clamp acts.
    #[arg(long)]
    pub limit: bool,
    /// Neighbours per point for the 1978 derivative estimates (2..=25).
    #[arg(long, default_value_t = DEFAULT_NCP)]
    pub ncp: usize,
    /// Merge samples at identical (x, y) into one with the mean value (default: error).
    #[arg(long)]
    pub merge_duplicates: bool,
}

impl TapOptions {
    /// The x, y, z column names.
    pub fn spec(&self) -> ColumnSpec {
        ColumnSpec {
            x: self.x_column.clone(),
            y: self.y_column.clone(),
            z: self.z_column.clone(),
        }
    }

    /// The parsed `--filter` expressions.
    pub fn row_filters(&self) -> anyhow::Result<Vec<RowFilter>> {
        Ok(self
            .filters
            .iter()
            .map(|f| RowFilter::parse(f))
            .collect::<Result<_, _>>()?)
    }
}

/// Scattered taps gridded onto `nx × ny` nodes (what `tunnelvis grid` writes).
pub struct GriddedTaps {
    /// The samples read (after filters).
    pub samples: Samples,
    /// The grid.
    pub grid: interp::Grid,
    /// What the gridding reported.
    pub report: interp::GridReport,
}

/// Read the taps of `input` with `taps`' columns and filters and grid them onto `nx × ny` nodes.
pub fn grid_taps(
    input: &std::path::Path,
    nx: usize,
    ny: usize,
    taps: &TapOptions,
) -> anyhow::Result<GriddedTaps> {
    if nx < 2 || ny < 2 {
        bail!("--nx and --ny must be at least 2 (got {nx} × {ny})");
    }
    if nx.checked_mul(ny).is_none_or(|n| n > MAX_NODES) {
        bail!("--nx {nx} --ny {ny}: at most {MAX_NODES} grid nodes (4096 × 4096)");
    }
    let filters = taps.row_filters()?;
    let samples = read_samples(input, &taps.spec(), &filters)?;
    let Some(((x0, x1), (y0, y1))) = samples.bounding_box() else {
        bail!(
            "{}: no samples (after filters {:?})",
            input.display(),
            taps.filters
        );
    };
    let shown = input.display();
    let xs = match &taps.xrange {
        Some(r) => {
            let (a, b) = parse_range(r, "--xrange")?;
            grid_axis(a, b, nx, "--xrange")?
        }
        None if x1 > x0 => grid_axis(x0, x1, nx, &format!("{shown}: the data's x range"))?,
        None => bail!("{shown}: all samples have x = {x0}; give --xrange"),
    };
    let ys = match &taps.yrange {
        Some(r) => {
            let (c, d) = parse_range(r, "--yrange")?;
            grid_axis(c, d, ny, "--yrange")?
        }
        None if y1 > y0 => grid_axis(y0, y1, ny, &format!("{shown}: the data's y range"))?,
        None => bail!("{shown}: all samples have y = {y0}; give --yrange"),
    };
    let duplicates = if taps.merge_duplicates {
        DuplicatePolicy::Average
    } else {
        DuplicatePolicy::Reject
    };
    if taps.limit && taps.method != Method::Rbf {
        bail!("--limit applies to --method rbf only");
    }
    let gridding = || format!("gridding {}", input.display());
    let (grid, report) = match taps.method {
        Method::Akima1978 | Method::Akima1996 => {
            let options = AkimaOptions {
                method: if taps.method == Method::Akima1978 {
                    AkimaMethod::Akima1978
                } else {
                    AkimaMethod::Akima1996
                },
                ncp: taps.ncp,
                extrapolate: taps.extrapolate,
                duplicates,
            };
            AkimaInterpolant::new(&samples, options)
                .with_context(gridding)?
                .grid(xs, ys)
                .with_context(gridding)?
        }
        Method::Rbf => {
            let options = RbfOptions {
                extrapolate: taps.extrapolate,
                limit: taps.limit,
                duplicates,
                ..Default::default()
            };
            RbfInterpolant::new(&samples, options)
                .with_context(gridding)?
                .grid(xs, ys)
                .with_context(gridding)?
        }
    };
    if taps.method == Method::Rbf {
        warn_on_ringing(input, &samples, &grid);
    }
    Ok(GriddedTaps {
        samples,
        grid,
        report,
    })
}

/// How far (as a fraction of the taps' value range) an rbf grid may leave that range before a
/// warning: true peaks between taps stay well inside this; ringing between widely spaced taps
/// (tap stations) does not (docs/interp.md).
const RINGING_WARNING: f64 = 0.25;

/// Warns on stderr when the grid leaves the taps' value range by more than [`RINGING_WARNING`].
fn warn_on_ringing(input: &Path, samples: &Samples, grid: &interp::Grid) {
    let (lo, hi) = samples
        .points()
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.z), b.max(p.z))
        });
    let Some((glo, ghi)) = grid.z_range() else {
        return;
    };
    let excess = (lo - glo).max(ghi - hi);
    if excess > RINGING_WARNING * (hi - lo) {
        eprintln!(
            "tunnelvis: warning: {}: the rbf grid spans [{glo:.4}, {ghi:.4}] while the taps span [{lo:.4}, {hi:.4}]: the splines ring between widely spaced taps (such as tap stations); --limit bounds each patch to its taps' range, --method akima1978 follows the triangulation",
            input.display()
        );
    }
}

/// Which Akima variant `--method` selects.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Akima 1978 (ACM TOMS Algorithm 526).
    Akima1978,
    /// Akima 1996 (ACM TOMS Algorithm 761).
    Akima1996,
    /// Partition of unity of local polyharmonic splines (`interp::rbf`).
    Rbf,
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
    check_output(&args.output, &["csv"], Some("csv"))?;
    let GriddedTaps {
        samples,
        grid,
        report,
    } = grid_taps(&args.input, args.nx, args.ny, &args.taps)?;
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
        args.nx,
        args.ny,
        destination.display(),
        report.inside,
        report.extrapolated,
        report.missing
    );
    Ok(())
}
