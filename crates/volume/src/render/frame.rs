//! The display frame of a view along one data axis (module docs of [`super`], "View axes").

use formats::source::Dims;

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

#[cfg(test)]
mod tests {
    use super::*;

    /// Starting the mapping at any natural column gives the rest of the whole mapping, for
    /// every view; the whole mapping is a permutation of the display indices.
    #[test]
    fn the_mapping_from_any_column_is_the_rest_of_the_whole() {
        let dims = Dims::new(5, 3, 4).unwrap();
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            for reversed in [false, true] {
                let view = ViewAxis { axis, reversed };
                let whole: Vec<usize> = natural_to_display_from(dims, view, 0).collect();
                let (rows, cols, _) = display_shape(dims, view);
                let mut sorted = whole.clone();
                sorted.sort_unstable();
                assert_eq!(sorted, (0..rows * cols).collect::<Vec<_>>());
                for first in 0..=whole.len() {
                    let rest: Vec<usize> = natural_to_display_from(dims, view, first).collect();
                    assert_eq!(rest, whole[first..], "{view:?} from {first}");
                }
            }
        }
    }
}
