//! The tap-column flags of every command that reads tap files (`grid`, `contour`, `mesh`):
//! columns, filters, ranges and the gridding method's options ([`TapOptions`]), the grid's node counts
//! ([`GridNodes`]) and a map's pressure input ([`PressureInputArgs`]: taps or a grid, with
//! `--input grid|taps` and `--factor`), turned into `interp::pressure_input`'s options.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use interp::akima::{AkimaMethod, AkimaOptions, DEFAULT_NCP};
use interp::pressure_input::{GriddingMethod, InputKind, PressureOptions, Ringing, TapGridding};
use interp::{ColumnSpec, DuplicatePolicy, RbfOptions, RowFilter};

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

/// The grid's node counts `--nx`, `--ny`.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct GridNodes {
    /// Number of grid nodes in x (at least 2; nx × ny at most 16777216 = 4096²).
    #[arg(long, default_value_t = 41)]
    pub nx: usize,
    /// Number of grid nodes in y (at least 2; nx × ny at most 16777216 = 4096²).
    #[arg(long, default_value_t = 41)]
    pub ny: usize,
}

/// Parses `A:B` with finite `A < B`.
pub fn parse_range(text: &str, what: &str) -> anyhow::Result<(f64, f64)> {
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

impl TapOptions {
    /// The x, y, z column names.
    pub fn spec(&self) -> ColumnSpec {
        ColumnSpec {
            x: self.x_column.clone(),
            y: self.y_column.clone(),
            z: self.z_column.clone(),
        }
    }

    /// How these flags grid taps onto `nodes` (ranges and filters parsed).
    pub fn gridding(&self, nodes: GridNodes) -> anyhow::Result<TapGridding> {
        if self.limit && self.method != Method::Rbf {
            bail!("--limit applies to --method rbf only");
        }
        let duplicates = if self.merge_duplicates {
            DuplicatePolicy::Average
        } else {
            DuplicatePolicy::Reject
        };
        let akima = |method| {
            GriddingMethod::Akima(AkimaOptions {
                method,
                ncp: self.ncp,
                extrapolate: self.extrapolate,
                duplicates,
            })
        };
        let range = |r: &Option<String>, what| r.as_deref().map(|r| parse_range(r, what));
        Ok(TapGridding {
            columns: self.spec(),
            filters: self
                .filters
                .iter()
                .map(|f| RowFilter::parse(f))
                .collect::<Result<_, _>>()?,
            filter_text: self.filters.clone(),
            xrange: range(&self.xrange, "--xrange").transpose()?,
            yrange: range(&self.yrange, "--yrange").transpose()?,
            nx: nodes.nx,
            ny: nodes.ny,
            method: match self.method {
                Method::Akima1978 => akima(AkimaMethod::Akima1978),
                Method::Akima1996 => akima(AkimaMethod::Akima1996),
                Method::Rbf => GriddingMethod::Rbf(RbfOptions {
                    extrapolate: self.extrapolate,
                    limit: self.limit,
                    duplicates,
                    ..Default::default()
                }),
            },
        })
    }
}

/// Warns on stderr when the rbf grid of the taps in `input` rings beyond their range.
pub fn warn_on_ringing(input: &Path, ringing: Option<Ringing>) {
    let Some(Ringing {
        grid: (glo, ghi),
        taps: (lo, hi),
    }) = ringing
    else {
        return;
    };
    eprintln!(
        "tunnelvis: warning: {}: the rbf grid spans [{glo:.4}, {ghi:.4}] while the taps span [{lo:.4}, {hi:.4}]: the splines ring between widely spaced taps (such as tap stations); --limit bounds each patch to its taps' range, --method akima1978 follows the triangulation",
        input.display()
    );
}

/// Which kind of file `--input` names.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputArg {
    /// A regular grid CSV (`x,y,<value>`), as `tunnelvis grid` and `refine` write.
    Grid,
    /// Scattered taps, gridded with Akima first.
    Taps,
}

/// The input arguments of a map command (flatten into its clap struct).
#[derive(clap::Args, Debug, Clone)]
pub struct PressureInputArgs {
    /// Pressure taps (CSV/TSV/whitespace text or Tecplot ASCII) or a grid CSV (`x,y,<value>`).
    pub input: PathBuf,
    /// What the input is (default: detected, see `docs/contour.md`).
    #[arg(long = "input", value_enum, value_name = "grid|taps")]
    pub input_kind: Option<InputArg>,
    /// Grid nodes when gridding taps.
    #[command(flatten)]
    pub nodes: GridNodes,
    /// Refine every grid cell into FACTOR × FACTOR (splines + Coons; default 8 for `contour`
    /// and 4 for `mesh` on taps, 1 on a grid).
    #[arg(long)]
    pub factor: Option<usize>,
    /// Columns, filters and gridding options for taps (as `tunnelvis grid`).
    #[command(flatten)]
    pub taps: TapOptions,
}

impl PressureInputArgs {
    /// The pressure-input options of these flags.
    pub fn options(&self) -> anyhow::Result<PressureOptions> {
        Ok(PressureOptions {
            kind: self.input_kind.map(|k| match k {
                InputArg::Grid => InputKind::Grid,
                InputArg::Taps => InputKind::Taps,
            }),
            gridding: self.taps.gridding(self.nodes)?,
            factor: self.factor,
        })
    }
}
