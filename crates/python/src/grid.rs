//! Grids from Python: [`Grid`] (values `ny × nx`, row `j` at `y[j]`, column `i` at `x[i]`),
//! [`grid()`] (scattered taps → grid, `tunnelvis grid`), [`refine()`] (`tunnelvis refine`) and
//! the readers [`read_grid()`] / [`read_taps()`].

use std::path::{Path, PathBuf};

use interp::akima::DEFAULT_NCP;
use interp::csv::GridText;
use interp::pressure_input::{GriddingChoice, MethodName, TapGridding, grid_samples};
use interp::{ColumnSpec, RowFilter, Samples};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use crate::errors::{invalid, to_py};

/// The name arrays stand under in messages, where the CLI names the taps file.
pub const ARRAYS: &str = "<arrays>";

/// A regular grid: `values[j, i]` is the value at `(x[i], y[j])` (`NaN` = no value), with the
/// names of its x, y and value columns (`names`, for titles and axis labels).
#[pyclass(module = "tunnelvis", frozen)]
#[derive(Clone)]
pub struct Grid {
    /// The grid.
    pub inner: interp::Grid,
    /// The x, y and value column names.
    pub names: (String, String, String),
}

#[pymethods]
impl Grid {
    /// Grid(x, y, values, names=("x", "y", "z")): `values` of shape `(len(y), len(x))`,
    /// `x` and `y` finite and strictly increasing.
    #[new]
    #[pyo3(signature = (x, y, values, names = (String::from("x"), String::from("y"), String::from("z"))))]
    fn py_new(
        x: PyReadonlyArray1<'_, f64>,
        y: PyReadonlyArray1<'_, f64>,
        values: PyReadonlyArray2<'_, f64>,
        names: (String, String, String),
    ) -> PyResult<Self> {
        let (nx, ny) = (x.len(), y.len());
        let shape = values.shape();
        if shape != [ny, nx] {
            return Err(invalid(format!(
                "values has shape {shape:?}; need (len(y), len(x)) = ({ny}, {nx})"
            )));
        }
        let z: Vec<f64> = values.as_array().iter().copied().collect();
        let inner = interp::Grid::new(x.to_vec()?, y.to_vec()?, z).map_err(to_py)?;
        Ok(Self { inner, names })
    }

    /// The x coordinates (`nx`).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.x())
    }

    /// The y coordinates (`ny`).
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.y())
    }

    /// The values, a new `(ny, nx)` float64 array (`NaN` = no value).
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        PyArray1::from_slice(py, self.inner.values()).reshape([self.inner.ny(), self.inner.nx()])
    }

    /// The x, y and value column names.
    #[getter]
    fn names(&self) -> (String, String, String) {
        self.names.clone()
    }

    /// `(ny, nx)`.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.inner.ny(), self.inner.nx())
    }

    fn __repr__(&self) -> String {
        format!(
            "Grid({}×{} nodes, {} without value, names={:?})",
            self.inner.nx(),
            self.inner.ny(),
            self.inner.missing_count(),
            self.names
        )
    }
}

/// The gridding of `tunnelvis grid`'s flags, as keyword arguments (the same checks).
#[allow(clippy::too_many_arguments)]
pub fn gridding(
    nx: usize,
    ny: usize,
    method: &str,
    xrange: Option<(f64, f64)>,
    yrange: Option<(f64, f64)>,
    extrapolate: bool,
    limit: bool,
    ncp: usize,
    merge_duplicates: bool,
) -> PyResult<TapGridding> {
    let method = GriddingChoice {
        method: match method {
            "akima1978" => MethodName::Akima1978,
            "akima1996" => MethodName::Akima1996,
            "rbf" => MethodName::Rbf,
            other => {
                return Err(invalid(format!(
                    "method {other:?}: use one of akima1978, akima1996, rbf"
                )));
            }
        },
        ncp,
        extrapolate,
        limit,
        merge_duplicates,
    }
    .method()
    .map_err(to_py)?;
    let range = |r: Option<(f64, f64)>, what: &str| match r {
        Some((a, b)) if !(a.is_finite() && b.is_finite() && a < b) => {
            Err(invalid(format!("{what} {a}:{b}: need finite A < B")))
        }
        r => Ok(r),
    };
    Ok(TapGridding {
        columns: ColumnSpec::default(),
        filters: Vec::new(),
        filter_text: Vec::new(),
        xrange: range(xrange, "--xrange")?,
        yrange: range(yrange, "--yrange")?,
        nx,
        ny,
        method,
    })
}

/// Samples from parallel 1-D arrays (any float dtype numpy can cast to float64).
pub fn samples(x: &[f64], y: &[f64], z: &[f64]) -> PyResult<Samples> {
    Samples::from_xyz(x, y, z).map_err(to_py)
}

/// Taps as three 1-D float64 arrays, copied out of numpy (any order, any stride).
pub type TapArrays<'py> = (
    PyReadonlyArray1<'py, f64>,
    PyReadonlyArray1<'py, f64>,
    PyReadonlyArray1<'py, f64>,
);

/// The three tap arrays as vectors.
pub fn tap_vectors(taps: &TapArrays<'_>) -> PyResult<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let v = |a: &PyReadonlyArray1<'_, f64>| a.as_array().to_vec();
    Ok((v(&taps.0), v(&taps.1), v(&taps.2)))
}

/// grid(x, y, z, nx=41, ny=41, method="akima1978", xrange=None, yrange=None,
/// extrapolate=False, limit=False, ncp=DEFAULT_NCP, merge_duplicates=False, names=("x","y","z"))
///
/// Scattered taps → regular grid, as `tunnelvis grid`: Akima 1978 (TOMS 526, report §2.1),
/// Akima 1996 (TOMS 761) or the partition-of-unity RBF. The GIL is released while gridding.
#[pyfunction]
#[pyo3(signature = (x, y, z, nx = 41, ny = 41, method = "akima1978", xrange = None, yrange = None,
    extrapolate = false, limit = false, ncp = DEFAULT_NCP, merge_duplicates = false,
    names = (String::from("x"), String::from("y"), String::from("z"))))]
#[allow(clippy::too_many_arguments)]
pub fn grid(
    py: Python<'_>,
    x: PyReadonlyArray1<'_, f64>,
    y: PyReadonlyArray1<'_, f64>,
    z: PyReadonlyArray1<'_, f64>,
    nx: usize,
    ny: usize,
    method: &str,
    xrange: Option<(f64, f64)>,
    yrange: Option<(f64, f64)>,
    extrapolate: bool,
    limit: bool,
    ncp: usize,
    merge_duplicates: bool,
    names: (String, String, String),
) -> PyResult<Grid> {
    let options = gridding(
        nx,
        ny,
        method,
        xrange,
        yrange,
        extrapolate,
        limit,
        ncp,
        merge_duplicates,
    )?;
    let (x, y, z) = tap_vectors(&(x, y, z))?;
    let taps = samples(&x, &y, &z)?;
    let gridded = py
        .detach(|| grid_samples(taps, Path::new(ARRAYS), &options))
        .map_err(to_py)?;
    Ok(Grid {
        inner: gridded.grid,
        names,
    })
}

/// refine(grid, factor=8, fx=None, fy=None)
///
/// Refine every cell into `fx × fy` (default `factor` each) by McAllister–Roulier splines and
/// Coons patches (report §2.2), as `tunnelvis refine`.
#[pyfunction]
#[pyo3(signature = (grid, factor = 8, fx = None, fy = None))]
pub fn refine(
    py: Python<'_>,
    grid: &Grid,
    factor: usize,
    fx: Option<usize>,
    fy: Option<usize>,
) -> PyResult<Grid> {
    let (kx, ky) = (fx.unwrap_or(factor), fy.unwrap_or(factor));
    if kx == 0 || ky == 0 {
        return Err(invalid(format!(
            "refinement factors must be at least 1 (got {kx} × {ky})"
        )));
    }
    let fine = py
        .detach(|| interp::refine(&grid.inner, kx, ky))
        .map_err(to_py)?;
    Ok(Grid {
        inner: fine,
        names: grid.names.clone(),
    })
}

/// read_grid(path, x="x", y="y")
///
/// A grid CSV (`x,y,<value>` as `tunnelvis grid`/`refine` write, rows in any order) as a
/// [`Grid`] whose value name is the file's value column.
#[pyfunction]
#[pyo3(signature = (path, x = "x", y = "y"))]
pub fn read_grid(path: PathBuf, x: &str, y: &str) -> PyResult<Grid> {
    let text = interp::csv::read_text(&path).map_err(to_py)?;
    let table = GridText::parse(&text, &path.display().to_string()).map_err(to_py)?;
    let z = table.value_column(x, y).map_err(to_py)?;
    let spec = ColumnSpec {
        x: x.into(),
        y: y.into(),
        z: z.clone(),
    };
    let inner = table.grid(&spec).map_err(to_py)?;
    Ok(Grid {
        inner,
        names: (x.into(), y.into(), z),
    })
}

/// read_taps(path, x="x", y="y", z="z", filter=())
///
/// The taps of a CSV/TSV/whitespace or Tecplot ASCII file as three float64 arrays `(x, y, z)`,
/// with the CLI's column names and row filters (`"surface=upper"`, `"zone<=4"`, …).
#[pyfunction]
#[pyo3(signature = (path, x = "x", y = "y", z = "z", filter = Vec::new()))]
#[allow(clippy::type_complexity)]
pub fn read_taps<'py>(
    py: Python<'py>,
    path: PathBuf,
    x: &str,
    y: &str,
    z: &str,
    filter: Vec<String>,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let filters = filter
        .iter()
        .map(|f| RowFilter::parse(f))
        .collect::<Result<Vec<_>, _>>()
        .map_err(to_py)?;
    let spec = ColumnSpec {
        x: x.into(),
        y: y.into(),
        z: z.into(),
    };
    let taps = interp::read_scattered(&path, &spec, &filters).map_err(to_py)?;
    let column =
        |f: fn(&interp::Sample) -> f64| PyArray1::from_iter(py, taps.points().iter().map(f));
    Ok((column(|p| p.x), column(|p| p.y), column(|p| p.z)))
}
