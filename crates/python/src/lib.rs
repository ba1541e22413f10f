//! `import tunnelvis` (issue 27): the tunnelvis library from Python — numpy arrays in, grids and
//! [`picture::Picture`]s out — through the same library job functions the CLI calls, so that
//! grid values, PNG pixels and `.tek` bytes are identical to the CLI's for the same input.
//!
//! The extension module is `tunnelvis._tunnelvis`; the package `tunnelvis` (`python/tunnelvis`)
//! re-exports it with its type stubs. The API is documented in `docs/python.md`.

mod animate;
mod errors;
mod grid;
mod maps;
mod picture;
mod readers;
mod send;
mod tek;
mod volume;

use pyo3::prelude::*;

/// The extension module `tunnelvis._tunnelvis`.
#[pymodule]
fn _tunnelvis(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add(
        "TunnelvisError",
        m.py().get_type::<errors::TunnelvisError>(),
    )?;
    m.add_class::<grid::Grid>()?;
    m.add_class::<picture::Picture>()?;
    m.add_function(wrap_pyfunction!(grid::grid, m)?)?;
    m.add_function(wrap_pyfunction!(grid::refine, m)?)?;
    m.add_function(wrap_pyfunction!(grid::read_grid, m)?)?;
    m.add_function(wrap_pyfunction!(grid::read_taps, m)?)?;
    m.add_function(wrap_pyfunction!(maps::contour_picture, m)?)?;
    m.add_function(wrap_pyfunction!(maps::mesh_picture, m)?)?;
    m.add_function(wrap_pyfunction!(readers::read_volume, m)?)?;
    m.add_function(wrap_pyfunction!(readers::read_plot3d, m)?)?;
    m.add_function(wrap_pyfunction!(send::send, m)?)?;
    m.add_function(wrap_pyfunction!(tek::decode, m)?)?;
    m.add_function(wrap_pyfunction!(tek::transcript, m)?)?;
    m.add_function(wrap_pyfunction!(tek::view, m)?)?;
    m.add_function(wrap_pyfunction!(volume::volume_picture, m)?)?;
    m.add_function(wrap_pyfunction!(animate::movie_part, m)?)?;
    m.add_function(wrap_pyfunction!(animate::movie_join, m)?)?;
    m.add_function(wrap_pyfunction!(volume::borrowed_address, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
