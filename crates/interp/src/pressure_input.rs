//! A pressure input of the map commands: a file of scattered taps or a grid table, which of the
//! two, read and turned into the fine grid a picture is drawn from.
//!
//! * **Taps** (CSV/TSV/whitespace text or Tecplot ASCII, with columns and row filters,
//!   [`TapGridding`]): gridded by Akima (1978 or 1996) or the partition-of-unity RBF
//!   ([`GriddingMethod`]) onto `nx × ny` nodes over the data's bounding box or the
//!   ranges given ([`grid_taps`]), then refined by splines + Coons patches (report §2.2)
//!   `factor` times in each direction (default: the caller's).
//! * **Grid table** (`x,y,<value>` as `grid`/`refine` write, rows in any order): used as given;
//!   the factor defaults to 1 (no refinement).
//!
//! **Detection** ([`detect`]), unless the kind is given: the input is a grid when it is a
//! delimited text file (not Tecplot) whose header has exactly three columns, two of them the x
//! and y columns, and no row filter is given — every other file is taps. (A three-column file of
//! scattered points therefore needs the kind given; the error for a grid that is not a regular
//! lattice says so.)
//!
//! The value column's name travels with the grid ([`PressureInput::value_name`]): the taps' z
//! column, or a grid file's value column header.

use std::path::{Path, PathBuf};

use crate::akima::{AkimaInterpolant, AkimaMethod, AkimaOptions};
use crate::csv::GridText;
use crate::grid::MAX_NODES;
use crate::planform::PlanformTap;
use crate::rbf::{RbfInterpolant, RbfOptions};
use crate::{
    ColumnSpec, DuplicatePolicy, Grid, GridReport, RowFilter, Samples, is_tecplot, linspace,
};

/// Which kind of file a pressure input is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// A regular grid table (`x,y,<value>`), as `tunnelvis grid` and `refine` write.
    Grid,
    /// Scattered taps, gridded first.
    Taps,
}

/// How taps are gridded: Akima's triangulation-based method (1978 or 1996, [`crate::akima`])
/// or local polyharmonic splines blended by a partition of unity ([`crate::rbf`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GriddingMethod {
    /// Akima's variant, neighbours, extrapolation and duplicate policy.
    Akima(AkimaOptions),
    /// The RBF's patch size, extrapolation, limiter and duplicate policy.
    Rbf(RbfOptions),
}

/// The gridding methods by name (the CLI's `--method`, Python's `method=`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodName {
    /// Akima 1978 (ACM TOMS Algorithm 526).
    Akima1978,
    /// Akima 1996 (ACM TOMS Algorithm 761).
    Akima1996,
    /// Partition of unity of local polyharmonic splines ([`crate::rbf`]).
    Rbf,
}

/// The gridding options as a user gives them (the CLI's tap flags, Python's keywords), before
/// they become a [`GriddingMethod`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GriddingChoice {
    /// The method.
    pub method: MethodName,
    /// Neighbours per point for the 1978 derivative estimates.
    pub ncp: usize,
    /// Extrapolate outside the data's convex hull.
    pub extrapolate: bool,
    /// Clamp each rbf patch to its taps' range (rbf only).
    pub limit: bool,
    /// Average samples at identical (x, y) instead of rejecting them.
    pub merge_duplicates: bool,
}

impl GriddingChoice {
    /// The [`GriddingMethod`] these options choose; `limit` with an Akima method is an error.
    pub fn method(&self) -> Result<GriddingMethod, PressureInputError> {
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
        if self.limit && self.method != MethodName::Rbf {
            return Err(PressureInputError::LimitNeedsRbf);
        }
        Ok(match self.method {
            MethodName::Akima1978 => akima(AkimaMethod::Akima1978),
            MethodName::Akima1996 => akima(AkimaMethod::Akima1996),
            MethodName::Rbf => GriddingMethod::Rbf(RbfOptions {
                extrapolate: self.extrapolate,
                limit: self.limit,
                duplicates,
                ..Default::default()
            }),
        })
    }
}

/// How far (as a fraction of the taps' value range) an rbf grid may leave that range before
/// [`Ringing`] is reported: true peaks between taps stay well inside this; ringing between
/// widely spaced taps (tap stations) does not (docs/interp.md).
pub const RINGING_WARNING: f64 = 0.25;

/// An rbf grid that leaves the taps' value range by more than [`RINGING_WARNING`] of it: the
/// splines ring between widely spaced taps. The caller warns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ringing {
    /// The grid's value range.
    pub grid: (f64, f64),
    /// The taps' value range.
    pub taps: (f64, f64),
}

impl Ringing {
    /// [`Ringing`] of `grid` against `samples`, or `None` when it stays within
    /// [`RINGING_WARNING`] of their range.
    pub fn check(samples: &Samples, grid: &Grid) -> Option<Ringing> {
        let (lo, hi) = samples
            .points()
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.z), b.max(p.z))
            });
        let (glo, ghi) = grid.z_range()?;
        let excess = (lo - glo).max(ghi - hi);
        (excess > RINGING_WARNING * (hi - lo)).then_some(Ringing {
            grid: (glo, ghi),
            taps: (lo, hi),
        })
    }
}

/// Errors of reading a pressure input: each names the file or the option and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum PressureInputError {
    /// Reading, parsing, gridding or refining failed in the interpolation crate.
    #[error(transparent)]
    Interp(#[from] crate::Error),
    /// The file could not be read (the OS error follows in the chain).
    #[error("reading {path}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// Fewer than two nodes along an axis.
    #[error("--nx and --ny must be at least 2 (got {nx} × {ny})")]
    TooFewNodes {
        /// Nodes in x.
        nx: usize,
        /// Nodes in y.
        ny: usize,
    },
    /// More nodes than a grid may have.
    #[error("--nx {nx} --ny {ny}: at most {MAX_NODES} grid nodes (4096 × 4096)")]
    TooManyNodes {
        /// Nodes in x.
        nx: usize,
        /// Nodes in y.
        ny: usize,
    },
    /// No sample survived the filters.
    #[error("{path}: no samples (after filters {filters:?})")]
    NoSamples {
        /// The taps file.
        path: PathBuf,
        /// The filters as given.
        filters: Vec<String>,
    },
    /// Every sample has the same x (or y), so the data span no range along it.
    #[error("{path}: all samples have {axis} = {value}; give {flag}")]
    NoRange {
        /// The taps file.
        path: PathBuf,
        /// `x` or `y`.
        axis: char,
        /// Their common coordinate.
        value: f64,
        /// The flag that gives the range.
        flag: &'static str,
    },
    /// A grid axis whose coordinates overflow or coincide (the message names the range).
    #[error("{0}")]
    Axis(String),
    /// Akima failed on the taps (the cause follows in the chain).
    #[error("gridding {path}")]
    Gridding {
        /// The taps file.
        path: PathBuf,
        /// Why.
        #[source]
        source: crate::Error,
    },
    /// The refinement failed (the cause follows in the chain).
    #[error("refining {path} by --factor {factor}")]
    Refining {
        /// The input.
        path: PathBuf,
        /// The refinement factor.
        factor: usize,
        /// Why.
        #[source]
        source: crate::Error,
    },
    /// A refinement factor of 0.
    #[error("--factor must be at least 1 (got 0)")]
    ZeroFactor,
    /// `--limit` with an Akima method.
    #[error("--limit applies to --method rbf only")]
    LimitNeedsRbf,
    /// A three-column table that is not a regular lattice.
    #[error("{0} (a file of scattered points needs --input taps)")]
    NotALattice(crate::Error),
    /// The planform needs taps, not a grid.
    #[error("{path}: --planform needs the taps (with columns {}), not a grid", PLANFORM_COLUMNS.join(", "))]
    PlanformNeedsTaps {
        /// The grid file.
        path: PathBuf,
    },
    /// A planform column could not be read (the cause follows in the chain).
    #[error("--planform reads column {column:?}")]
    PlanformColumn {
        /// The column.
        column: &'static str,
        /// Why.
        #[source]
        source: crate::Error,
    },
}

/// How scattered taps are read and gridded.
#[derive(Debug, Clone, PartialEq)]
pub struct TapGridding {
    /// The x, y and value columns.
    pub columns: ColumnSpec,
    /// Rows to keep (all must hold), parsed.
    pub filters: Vec<RowFilter>,
    /// The filters as given, for messages.
    pub filter_text: Vec<String>,
    /// The grid's x range (default: the data's bounding box).
    pub xrange: Option<(f64, f64)>,
    /// The grid's y range (default: the data's bounding box).
    pub yrange: Option<(f64, f64)>,
    /// Grid nodes in x.
    pub nx: usize,
    /// Grid nodes in y.
    pub ny: usize,
    /// The gridding method and its options.
    pub method: GriddingMethod,
}

/// Scattered taps gridded onto `nx × ny` nodes (what `tunnelvis grid` writes).
#[derive(Debug, Clone)]
pub struct GriddedTaps {
    /// The samples read (after filters).
    pub samples: Samples,
    /// The grid.
    pub grid: Grid,
    /// What the gridding reported.
    pub report: GridReport,
    /// Whether an rbf grid rings beyond the taps' range (always `None` for Akima).
    pub ringing: Option<Ringing>,
}

/// `n` equally spaced grid coordinates over `a..b`, checked: a range so wide that its length
/// overflows, or so narrow that neighbours coincide, is an error naming `what` (the flag, or the
/// data's range).
fn grid_axis(a: f64, b: f64, n: usize, what: &str) -> Result<Vec<f64>, PressureInputError> {
    let axis = linspace(a, b, n);
    if axis.iter().any(|v| !v.is_finite()) {
        return Err(PressureInputError::Axis(format!(
            "{what} {a}:{b}: too wide, its {n} grid coordinates overflow"
        )));
    }
    if axis.windows(2).any(|w| w[1] <= w[0]) {
        return Err(PressureInputError::Axis(format!(
            "{what} {a}:{b}: too narrow for {n} distinct grid coordinates"
        )));
    }
    Ok(axis)
}

/// Read the taps of `path` with `gridding`'s columns and filters and grid them onto its nodes.
pub fn grid_taps(path: &Path, gridding: &TapGridding) -> Result<GriddedTaps, PressureInputError> {
    check_nodes(gridding)?;
    let samples = crate::read_scattered(path, &gridding.columns, &gridding.filters)?;
    grid_samples(samples, path, gridding)
}

/// The node counts of `gridding` checked: at least 2 along each axis, at most [`MAX_NODES`].
fn check_nodes(gridding: &TapGridding) -> Result<(), PressureInputError> {
    let (nx, ny) = (gridding.nx, gridding.ny);
    if nx < 2 || ny < 2 {
        return Err(PressureInputError::TooFewNodes { nx, ny });
    }
    if nx.checked_mul(ny).is_none_or(|n| n > MAX_NODES) {
        return Err(PressureInputError::TooManyNodes { nx, ny });
    }
    Ok(())
}

/// Grid taps already in memory onto `gridding`'s nodes (its columns and filters are not used:
/// the samples are taken as given), exactly as [`grid_taps`] grids the taps it reads; `path`
/// names the source in messages (for arrays from Python, a placeholder such as `<arrays>`).
pub fn grid_samples(
    samples: Samples,
    path: &Path,
    gridding: &TapGridding,
) -> Result<GriddedTaps, PressureInputError> {
    check_nodes(gridding)?;
    let (nx, ny) = (gridding.nx, gridding.ny);
    let Some(((x0, x1), (y0, y1))) = samples.bounding_box() else {
        return Err(PressureInputError::NoSamples {
            path: path.to_path_buf(),
            filters: gridding.filter_text.clone(),
        });
    };
    let shown = path.display();
    let axis = |range: Option<(f64, f64)>, (lo, hi): (f64, f64), n, flag, name: char| match range {
        Some((a, b)) => grid_axis(a, b, n, flag),
        None if hi > lo => grid_axis(lo, hi, n, &format!("{shown}: the data's {name} range")),
        None => Err(PressureInputError::NoRange {
            path: path.to_path_buf(),
            axis: name,
            value: lo,
            flag,
        }),
    };
    let xs = axis(gridding.xrange, (x0, x1), nx, "--xrange", 'x')?;
    let ys = axis(gridding.yrange, (y0, y1), ny, "--yrange", 'y')?;
    let gridding_error = |source| PressureInputError::Gridding {
        path: path.to_path_buf(),
        source,
    };
    let (grid, report) = match gridding.method {
        GriddingMethod::Akima(options) => AkimaInterpolant::new(&samples, options)
            .map_err(gridding_error)?
            .grid(xs, ys)
            .map_err(gridding_error)?,
        GriddingMethod::Rbf(options) => RbfInterpolant::new(&samples, options)
            .map_err(gridding_error)?
            .grid(xs, ys)
            .map_err(gridding_error)?,
    };
    let ringing = match gridding.method {
        GriddingMethod::Rbf(_) => Ringing::check(&samples, &grid),
        GriddingMethod::Akima(_) => None,
    };
    Ok(GriddedTaps {
        samples,
        grid,
        report,
        ringing,
    })
}

/// How a pressure input is read: its kind (detected when `None`), the taps' gridding and the
/// refinement factor (default: the caller's for taps, 1 for a grid).
#[derive(Debug, Clone, PartialEq)]
pub struct PressureOptions {
    /// Grid or taps; `None` = [`detect`].
    pub kind: Option<InputKind>,
    /// How taps are read and gridded (and a grid's x and y columns).
    pub gridding: TapGridding,
    /// Refine every grid cell into factor × factor.
    pub factor: Option<usize>,
}

/// What was loaded.
#[derive(Debug, Clone)]
pub struct PressureInput {
    /// The grid drawn from: the refined grid (or the input grid with factor 1).
    pub fine: Grid,
    /// The grid before refinement (Akima's for taps, the file's for a grid).
    pub coarse: Grid,
    /// Name of the value column (`cp`, `z`, …), e.g. for titles.
    pub value_name: String,
    /// The taps, when the input was taps.
    pub samples: Option<Samples>,
    /// Whether the taps' rbf grid rings beyond their range ([`GriddedTaps::ringing`]).
    pub ringing: Option<Ringing>,
    /// What the input was.
    pub kind: InputKind,
    /// The refinement factor used.
    pub factor: usize,
}

/// Whether `path` is a grid or taps (module docs), and the text when detection read a grid file
/// (so that it is read once, not twice: the whole-process speed of `mesh` on a large grid).
pub fn detect(
    path: &Path,
    options: &PressureOptions,
) -> Result<(InputKind, Option<String>), PressureInputError> {
    if let Some(k) = options.kind {
        return Ok((k, None));
    }
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        return Err(PressureInputError::Read {
            path: path.to_path_buf(),
            source: crate::error::not_regular(),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|source| PressureInputError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    if is_tecplot(path, &text) || !options.gridding.filters.is_empty() {
        return Ok((InputKind::Taps, None));
    }
    let header = GridText::parse(&text, &path.display().to_string())?.header;
    let has = |n: &str| header.iter().any(|h| h.trim().eq_ignore_ascii_case(n));
    let columns = &options.gridding.columns;
    Ok(if header.len() == 3 && has(&columns.x) && has(&columns.y) {
        (InputKind::Grid, Some(text))
    } else {
        (InputKind::Taps, None)
    })
}

/// Load `path` and make the fine grid; `default_factor` is the refinement of taps when
/// `options` give none.
pub fn load(
    path: &Path,
    options: &PressureOptions,
    default_factor: usize,
) -> Result<PressureInput, PressureInputError> {
    let (kind, parsed) = detect(path, options)?;
    let factor = options.factor.unwrap_or(match kind {
        InputKind::Taps => default_factor,
        InputKind::Grid => 1,
    });
    if factor == 0 {
        return Err(PressureInputError::ZeroFactor);
    }
    let (coarse, value_name, samples, ringing) = match kind {
        InputKind::Taps => {
            let g = grid_taps(path, &options.gridding)?;
            let z = options.gridding.columns.z.clone();
            (g.grid, z, Some(g.samples), g.ringing)
        }
        InputKind::Grid => {
            let text = match parsed {
                Some(t) => t,
                None => crate::csv::read_text(path)?,
            };
            let table = GridText::parse(&text, &path.display().to_string())?;
            let columns = &options.gridding.columns;
            let z = table.value_column(&columns.x, &columns.y)?;
            let spec = ColumnSpec {
                z: z.clone(),
                ..columns.clone()
            };
            let grid = table.grid(&spec).map_err(PressureInputError::NotALattice)?;
            (grid, z, None, None)
        }
    };
    let fine = fine_grid(&coarse, factor, path)?;
    Ok(PressureInput {
        fine,
        coarse,
        value_name,
        samples,
        ringing,
        kind,
        factor,
    })
}

/// The fine grid a map is drawn from: `coarse` refined `factor × factor` (splines + Coons,
/// report §2.2), or `coarse` itself for factor 1; `path` names the input in messages.
pub fn fine_grid(coarse: &Grid, factor: usize, path: &Path) -> Result<Grid, PressureInputError> {
    match factor {
        0 => Err(PressureInputError::ZeroFactor),
        1 => Ok(coarse.clone()),
        _ => crate::refine(coarse, factor, factor).map_err(|source| PressureInputError::Refining {
            path: path.to_path_buf(),
            factor,
            source,
        }),
    }
}

/// The tap columns holding the physical planform: chordwise position, spanwise station, local
/// chord (the ONERA M6 file's names).
pub const PLANFORM_COLUMNS: [&str; 3] = ["x_planform_m", "y_span_m", "local_chord_m"];

/// The taps of `path` with their physical planform coordinates ([`PLANFORM_COLUMNS`]), read
/// with the same columns and filters as the map, for [`crate::planform::Planform::fit`].
pub fn planform_taps(
    path: &Path,
    options: &PressureOptions,
) -> Result<Vec<PlanformTap>, PressureInputError> {
    if detect(path, options)?.0 == InputKind::Grid {
        return Err(PressureInputError::PlanformNeedsTaps {
            path: path.to_path_buf(),
        });
    }
    let read = |column: &'static str| -> Result<Samples, PressureInputError> {
        let spec = ColumnSpec {
            z: column.into(),
            ..options.gridding.columns.clone()
        };
        crate::read_scattered(path, &spec, &options.gridding.filters)
            .map_err(|source| PressureInputError::PlanformColumn { column, source })
    };
    let [xp, ys, c] = PLANFORM_COLUMNS.map(read);
    let (xp, ys, c) = (xp?, ys?, c?);
    Ok(xp
        .points()
        .iter()
        .zip(ys.points())
        .zip(c.points())
        .map(|((a, b), c)| PlanformTap {
            x_over_c: a.x,
            eta: a.y,
            x_planform: a.z,
            y_span: b.z,
            local_chord: c.z,
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures")
            .join(name)
    }

    fn options(z: &str, filters: &[&str], nx: usize, ny: usize) -> PressureOptions {
        PressureOptions {
            kind: None,
            gridding: TapGridding {
                columns: ColumnSpec {
                    z: z.into(),
                    ..ColumnSpec::default()
                },
                filters: filters
                    .iter()
                    .map(|f| RowFilter::parse(f).unwrap())
                    .collect(),
                filter_text: filters.iter().map(|f| f.to_string()).collect(),
                xrange: None,
                yrange: None,
                nx,
                ny,
                method: GriddingMethod::Akima(AkimaOptions::default()),
            },
            factor: None,
        }
    }

    #[test]
    fn taps_are_gridded_and_refined_and_grids_read_back_with_their_name() {
        let taps = fixture("interp/taps_small.csv");
        let a = options("cp", &["surface=upper"], 5, 4);
        assert_eq!(detect(&taps, &a).unwrap().0, InputKind::Taps);
        assert_eq!(
            detect(&taps, &options("z", &[], 41, 41)).unwrap().0,
            InputKind::Taps,
            "four columns"
        );
        let p = load(&taps, &a, 8).unwrap();
        assert_eq!((p.fine.nx(), p.fine.ny()), (33, 25));
        assert_eq!(p.value_name, "cp");
        assert_eq!(p.factor, 8);
        // the coarse grid written as `grid` does, then read back as a grid: factor 1
        let dir = std::env::temp_dir().join(format!("interp-pi-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let g = dir.join("g.csv");
        std::fs::write(&g, crate::csv::grid_to_csv_named(&p.coarse, "cp")).unwrap();
        let b = options("z", &[], 41, 41);
        assert_eq!(detect(&g, &b).unwrap().0, InputKind::Grid);
        let q = load(&g, &b, 8).unwrap();
        assert_eq!((q.factor, q.value_name.as_str()), (1, "cp"));
        assert_eq!(q.fine.nx(), 5);
        let twice = PressureOptions {
            factor: Some(2),
            ..b.clone()
        };
        assert_eq!(load(&g, &twice, 8).unwrap().fine.nx(), 9);
        // a three-column file that is not a lattice: the error names the file and line
        let bad = dir.join("bad.csv");
        std::fs::write(&bad, "x,y,z\n0,0,1\n1,0,2\n0,1,3\n1,1,4\n1,1.5,4\n").unwrap();
        let e = load(&bad, &b, 8).unwrap_err().to_string();
        assert!(
            e.contains("bad.csv:6:") && e.contains("--input taps"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn gridding_checks_name_what_is_wrong() {
        let taps = fixture("interp/taps_small.csv");
        let mut o = options("cp", &["surface=upper"], 1, 4);
        assert_eq!(
            grid_taps(&taps, &o.gridding).unwrap_err().to_string(),
            "--nx and --ny must be at least 2 (got 1 × 4)"
        );
        o.gridding.nx = 5;
        o.gridding.xrange = Some((1.0, 1.0 + 2e-16));
        let e = grid_taps(&taps, &o.gridding).unwrap_err().to_string();
        assert!(
            e.starts_with("--xrange 1:") && e.contains("too narrow"),
            "{e}"
        );
        let none = options("cp", &["surface=nowhere"], 5, 4);
        let e = grid_taps(&taps, &none.gridding).unwrap_err().to_string();
        assert!(
            e.ends_with("no samples (after filters [\"surface=nowhere\"])"),
            "{e}"
        );
    }
}
