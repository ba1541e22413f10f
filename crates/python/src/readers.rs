//! Volume and PLOT3D files from Python: [`read_volume`] (one array on a regular lattice, the
//! values as stored: `formats::open::open_lattice`, what `tunnelvis convert` reads) and
//! [`read_plot3d`] (a grid file and its solution, block by block, as numpy arrays).
//!
//! Arrays are C-ordered with the slowest axis first: a lattice or block of `nx × ny × nz`
//! nodes (i fastest in the file) is an array of shape `(nz, ny, nx)`, so `a[k, j, i]` is node
//! (i, j, k) — numpy's view of the files' own order, with no transposition.

use std::path::{Path, PathBuf};

use formats::lattice::ResampleOptions;
use formats::plot3d::{self, LayoutHints};
use formats::raw::SampleType;
use formats::resample::Outside;
use formats::samples::Endian;
use formats::{Dims, OpenOptions};
use numpy::ndarray::{Array3, Array4};
use numpy::{IntoPyArray, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{invalid, to_py};

/// `--type`'s names (and numpy's) for a raw sample type.
pub(crate) fn sample_type(name: &str) -> PyResult<SampleType> {
    match name {
        "f32" | "float32" => Ok(SampleType::F32),
        "u8" | "uint8" => Ok(SampleType::U8),
        "u16" | "uint16" => Ok(SampleType::U16),
        _ => Err(invalid(format!(
            "type={name:?}: a raw sample type is \"f32\", \"u8\" or \"u16\""
        ))),
    }
}

/// `--endian`'s names for a byte order.
pub(crate) fn endian(name: &str) -> PyResult<Endian> {
    match name {
        "little" => Ok(Endian::Little),
        "big" => Ok(Endian::Big),
        _ => Err(invalid(format!(
            "endian={name:?}: the byte order is \"little\" or \"big\""
        ))),
    }
}

fn outside(name: &str) -> PyResult<Outside> {
    match name {
        "empty" => Ok(Outside::Empty),
        "solid" => Ok(Outside::Solid),
        _ => Err(invalid(format!(
            "outside={name:?}: points outside the grid are \"empty\" or \"solid\""
        ))),
    }
}

/// An `(n0, n1, n2)` node count as an array shape `(n2, n1, n0)`.
fn shape([ni, nj, nk]: [usize; 3]) -> (usize, usize, usize) {
    (nk, nj, ni)
}

/// `values` (i fastest) as an array of shape `(nk, nj, ni)`.
fn block_array<'py, T: numpy::Element>(
    py: Python<'py>,
    dims: [usize; 3],
    values: Vec<T>,
    path: &Path,
) -> PyResult<Bound<'py, PyArray3<T>>> {
    let array = Array3::from_shape_vec(shape(dims), values).map_err(|e| {
        invalid(format!(
            "{}: {} values do not fill {dims:?} nodes ({e})",
            path.display(),
            dims.iter().product::<usize>()
        ))
    })?;
    Ok(array.into_pyarray(py))
}

/// read_volume(path, dims=None, type="f32", endian="little", array=None, resample=None,
/// outside="empty", block=None) -> (numpy.ndarray, dict)
///
/// One array of a volume file on its regular lattice, as stored (no density checks, no
/// clamping; an obstacle's +inf stays +inf): raw (needs `dims=(nx, ny, nz)`, `type`,
/// `endian`), VTK legacy, `.vti`, or a PLOT3D grid with its solution `q` (the CLI's `--q`;
/// `array` names a Q variable, default `"density"`; `block` picks one block, default all).
/// Curvilinear grids are resampled onto `resample=(nx, ny, nz)` (default: about the grid's
/// node count, equal spacing), points outside the grid being `outside`.
///
/// Returns the float32 array of shape `(nz, ny, nx)` (`a[k, j, i]`) and a dict with `name`
/// (the array's), `dims` (nx, ny, nz), `origin` and `spacing` (x, y, z).
#[pyfunction]
#[pyo3(signature = (path, dims = None, r#type = "f32", endian = "little", array = None,
    resample = None, outside = "empty", q = None, block = None))]
#[allow(clippy::too_many_arguments)]
pub fn read_volume<'py>(
    py: Python<'py>,
    path: PathBuf,
    dims: Option<(usize, usize, usize)>,
    r#type: &str,
    endian: &str,
    array: Option<String>,
    resample: Option<(usize, usize, usize)>,
    outside: &str,
    q: Option<PathBuf>,
    block: Option<usize>,
) -> PyResult<(Bound<'py, PyArray3<f32>>, Bound<'py, PyDict>)> {
    let dims = dims
        .map(|(nx, ny, nz)| Dims::new(nx, ny, nz))
        .transpose()
        .map_err(to_py)?;
    let mut options = OpenOptions {
        dims,
        sample: sample_type(r#type)?,
        endian: self::endian(endian)?,
        array,
        resample: ResampleOptions {
            lattice: resample.map(|(nx, ny, nz)| [nx, ny, nz]),
            outside: self::outside(outside)?,
        },
        ..OpenOptions::default()
    };
    options.plot3d.q = q;
    options.plot3d.block = block;
    let read = py.detach(|| formats::open::open_lattice(&path, &options, &mut |_| {}));
    let lattice = read.map_err(to_py)?;
    let d = lattice.lattice.dims;
    let values = block_array(py, [d.nx, d.ny, d.nz], lattice.values, &path)?;
    let meta = PyDict::new(py);
    meta.set_item("name", &lattice.name)?;
    meta.set_item("dims", (d.nx, d.ny, d.nz))?;
    let [ox, oy, oz] = lattice.lattice.origin;
    let [sx, sy, sz] = lattice.lattice.spacing;
    meta.set_item("origin", (ox, oy, oz))?;
    meta.set_item("spacing", (sx, sy, sz))?;
    Ok((values, meta))
}

/// read_plot3d(xyz, q=None) -> list[dict]
///
/// The blocks of a PLOT3D grid file (layout detected as by the CLI: byte order, precision,
/// Fortran records, IBLANK, 2-D/3-D, multi-block) and, with `q`, of its solution file, which
/// must describe the same blocks. Each block is a dict:
///
/// - `dims`: (ni, nj, nk);
/// - `x`, `y`, `z`: float64 arrays of shape `(nk, nj, ni)` (`x[k, j, i]`);
/// - `iblank`: an int32 array of that shape, or None when the file has no IBLANK;
/// - with `q`: `q`, a float64 array of shape `(nq, nk, nj, ni)` (ρ, ρu, ρv, ρw, e₀ in 3-D), and
///   `mach`, `alpha` (degrees), `reynolds`, `time`.
#[pyfunction]
#[pyo3(signature = (xyz, q = None))]
pub fn read_plot3d<'py>(
    py: Python<'py>,
    xyz: PathBuf,
    q: Option<PathBuf>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let hints = LayoutHints::default();
    let read = py.detach(|| -> Result<_, plot3d::Plot3dError> {
        let grid = plot3d::read_grid(&xyz, &hints)?;
        let solution = match &q {
            Some(q) => {
                let s = plot3d::read_solution(q, &hints)?;
                let dims: Vec<[usize; 3]> = s.blocks.iter().map(|b| b.dims).collect();
                plot3d::check_matches(&grid.blocks, &dims, &xyz, q)?;
                Some(s)
            }
            None => None,
        };
        Ok((grid, solution))
    });
    let (grid, solution) = read.map_err(to_py)?;
    let mut solution_blocks = solution.map(|s| s.blocks.into_iter());
    let q_path = q.unwrap_or_default();
    let mut blocks = Vec::with_capacity(grid.blocks.len());
    for b in grid.blocks {
        let dict = PyDict::new(py);
        dict.set_item("dims", (b.dims[0], b.dims[1], b.dims[2]))?;
        dict.set_item("x", block_array(py, b.dims, b.x, &xyz)?)?;
        dict.set_item("y", block_array(py, b.dims, b.y, &xyz)?)?;
        dict.set_item("z", block_array(py, b.dims, b.z, &xyz)?)?;
        match b.iblank {
            Some(iblank) => dict.set_item("iblank", block_array(py, b.dims, iblank, &xyz)?)?,
            None => dict.set_item("iblank", py.None())?,
        }
        if let Some(s) = solution_blocks.as_mut().and_then(Iterator::next) {
            let (nk, nj, ni) = shape(s.dims);
            let nq = s.q.len();
            let flat: Vec<f64> = s.q.into_iter().flatten().collect();
            let q = Array4::from_shape_vec((nq, nk, nj, ni), flat).map_err(|e| {
                invalid(format!(
                    "{}: the Q arrays do not fill {:?} nodes ({e})",
                    q_path.display(),
                    s.dims
                ))
            })?;
            dict.set_item("q", q.into_pyarray(py))?;
            let [mach, alpha, reynolds, time] = s.freestream;
            dict.set_item("mach", mach)?;
            dict.set_item("alpha", alpha)?;
            dict.set_item("reynolds", reynolds)?;
            dict.set_item("time", time)?;
        }
        blocks.push(dict);
    }
    Ok(blocks)
}
