//! # interp — scattered pressure taps to fine grids (report Ch. 2.1–2.3)
//!
//! The first system of Luan & Martin (1985) turns measured pressure taps into a display-sized
//! grid in three stages, each a module here:
//!
//! 1. [`akima`]: scattered `(x, y, z)` → coarse regular [`Grid`] with Akima's 1978 bivariate
//!    quintic interpolation (TOMS 526; report §2.1), on a Delaunay triangulation (spade).
//! 2. [`coons`]: coarse → intermediate grid, with McAllister–Roulier shape-preserving quadratic
//!    splines ([`quadratic_spline`], TOMS 574) along every grid line and a bilinearly blended
//!    Coons patch in every cell (report §2.2): [`refine`].
//! 3. [`bilinear`]: the final per-pixel step `Z = C1·X + C2·Y + C3·XY + C4` (report §2.3):
//!    [`sample`], [`sample_lattice`].
//!
//! Beside the report's Akima, [`rbf`] grids scattered data with a partition of unity of local
//! polyharmonic splines ([`RbfInterpolant`]): smooth (C¹) and more accurate on smooth data.
//!
//! Inputs and outputs: [`Samples`] (scattered points, from CSV/whitespace text via [`csv`] or
//! Tecplot ASCII POINT zones via [`tecplot`]) and [`Grid`] (CSV `x,y,z`, x fastest; see
//! [`csv::write_grid_csv`] and [`csv::read_grid_csv`]); [`pressure_input`] decides whether a
//! map's input is taps or a grid and makes the fine grid from either. [`franke`] has Franke's (1979) test
//! functions used by the accuracy tests, benches and `tools/`.
//!
//! ```
//! use interp::{AkimaInterpolant, AkimaOptions, Samples, linspace, refine, sample};
//! let taps = Samples::from_xyz(
//!     &[0.0, 1.0, 0.0, 1.0, 0.4],
//!     &[0.0, 0.0, 1.0, 1.0, 0.6],
//!     &[1.0, 2.0, 3.0, 4.0, 0.0],
//! )?;
//! let (coarse, report) = AkimaInterpolant::new(&taps, AkimaOptions::default())?
//!     .grid(linspace(0.0, 1.0, 41), linspace(0.0, 1.0, 41))?;
//! assert_eq!(report.missing, 0);
//! let fine = refine(&coarse, 8, 8)?; // 321 × 321 nodes
//! let z = sample(&fine, 0.3, 0.7).expect("inside the grid");
//! assert!(z.is_finite());
//! # Ok::<(), interp::Error>(())
//! ```
//!
//! All choices made where the report is ambiguous are listed in each module's docs and
//! collected in `docs/interp.md`.

// Numeric kernels index several parallel arrays with one loop variable; iterator chains would
// hide the formulas they transcribe.
#![allow(clippy::needless_range_loop)]

pub mod akima;
pub mod akima1996;
pub mod bilinear;
pub mod coons;
pub mod csv;
pub mod error;
pub mod franke;
pub mod grid;
mod neighbours;
pub mod planform;
pub mod pressure_input;
pub mod quadratic_spline;
pub mod rbf;
pub mod samples;
pub mod scattered;
pub mod tecplot;

pub use akima::{AkimaInterpolant, AkimaMethod, AkimaOptions, GridReport, grid_akima};
pub use bilinear::{BilinearCoefficients, sample, sample_lattice};
pub use coons::refine;
pub use error::{Error, Result};
pub use grid::{Grid, linspace};
pub use pressure_input::{InputKind, PressureInput, PressureOptions, TapGridding};
pub use quadratic_spline::QuadraticSpline;
pub use rbf::{RbfInterpolant, RbfOptions, grid_rbf};
pub use samples::{ColumnSpec, DuplicatePolicy, RowFilter, Sample, Samples};
pub use scattered::{is_tecplot, read_scattered};
