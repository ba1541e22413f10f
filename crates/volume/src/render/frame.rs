//! The display frame of a view along one data axis (module docs of [`super`], "View axes").

use crate::source::Dims;

/// A data axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Axis {
    /// i.
    X,
    /// j.
    Y,
    /// k (the report's light direction).
    #[default]
    Z,
}

/// The axis the light and the eye look along, and in which direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ViewAxis {
    /// The axis.
    pub axis: Axis,
    /// Look from the far end (towards decreasing index).
    pub reversed: bool,
}

/// (rows, cols, depth) of the display frame of a view: the display frame (u, v, w) is the
/// cyclic permutation z: (x, y, z), x: (y, z, x), y: (z, x, y) of the data axes.
pub fn display_shape(dims: Dims, view: ViewAxis) -> (usize, usize, usize) {
    let Dims { nx, ny, nz } = dims;
    match view.axis {
        Axis::Z => (nx, ny, nz),
        Axis::X => (ny, nz, nx),
        Axis::Y => (nz, nx, ny),
    }
}

/// Display-frame index (u·cols + v) of every natural column from natural column `first` on, in
/// natural order. Natural column n = a + A·b (a fastest; A = nx, ny, nx along z, x, y) has
/// (u, v) = (a, b) along z and x, (b, a) along y; u is mirrored when looking along the negative
/// axis.
pub(super) fn natural_to_display_from(
    dims: Dims,
    view: ViewAxis,
    first: usize,
) -> impl Iterator<Item = usize> {
    let Dims { nx, ny, .. } = dims;
    let (rows, cols, _) = display_shape(dims, view);
    let rev = view.reversed;
    let axis = view.axis;
    let fastest = if axis == Axis::X { ny } else { nx };
    let columns = rows * cols;
    let (b0, a0) = (first / fastest, first % fastest);
    (b0..columns / fastest).flat_map(move |b| {
        let start = if b == b0 { a0 } else { 0 };
        (start..fastest).map(move |a| {
            let (u, v) = if axis == Axis::Y { (b, a) } else { (a, b) };
            let u = if rev { rows - 1 - u } else { u };
            u * cols + v
        })
    })
}
