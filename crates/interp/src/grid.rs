//! [`Grid`]: z values over a rectilinear lattice (report §2.1, Fig. 2.1.1: "the projection of
//! these data points on an x-y plane is a set of intersection points of orthogonal lines").
//!
//! Coordinates are strictly increasing and may be non-uniformly spaced. Values are stored
//! **x fastest**: `z[j * nx + i]` is the value at `(x[i], y[j])`. A missing value (outside the
//! convex hull of the data, or absent in a file) is `NaN`; [`Grid::get`] turns it into `None`.

use crate::error::{Error, Result};

/// z values on the nodes of a rectilinear lattice `x[0] < … < x[nx−1]` × `y[0] < … < y[ny−1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
}

/// Checks that `c` is finite and strictly increasing; `axis` names it in the error.
pub(crate) fn check_increasing(axis: &'static str, c: &[f64]) -> Result<()> {
    for (i, &v) in c.iter().enumerate() {
        if !v.is_finite() {
            return Err(Error::NotFinite {
                what: axis,
                value: v,
                location: format!("{axis}[{i}]"),
            });
        }
        if i > 0 && v <= c[i - 1] {
            return Err(Error::NotIncreasing {
                axis,
                index: i,
                value: v,
                previous: c[i - 1],
            });
        }
    }
    Ok(())
}

/// `n` equally spaced values from `a` to `b` inclusive (`n ≥ 2`; `n = 1` gives `[a]`). The end
/// points are exact: `a` and `b` themselves, not `a + (n−1)·h`.
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![a],
        _ => (0..n)
            .map(|i| {
                if i == n - 1 {
                    b
                } else {
                    a + (b - a) * (i as f64) / ((n - 1) as f64)
                }
            })
            .collect(),
    }
}

/// Most nodes any grid may have: 2²⁴ (4096 × 4096). A node costs 8 bytes in memory and about
/// 30 bytes of CSV, so the largest grid takes 128 MB in memory (more while it is computed) and
/// about 0.5 GB as a file, well past a screen's 1280 × 1024 pixels.
pub const MAX_NODES: usize = 1 << 24;

/// Checks that an `nx × ny` grid has at most [`MAX_NODES`] nodes (no overflow in the product).
pub fn check_node_count(nx: usize, ny: usize) -> Result<usize> {
    match nx.checked_mul(ny) {
        Some(n) if n <= MAX_NODES => Ok(n),
        _ => Err(Error::TooManyNodes {
            what: "the grid".into(),
            nx,
            ny,
            max: MAX_NODES,
        }),
    }
}

impl Grid {
    /// A grid from its axes and values (x fastest). Errors if an axis is empty, not finite or not
    /// strictly increasing, or if `z.len() != x.len() * y.len()`. `NaN` in `z` means missing;
    /// infinite z values are rejected.
    pub fn new(x: Vec<f64>, y: Vec<f64>, z: Vec<f64>) -> Result<Self> {
        if x.is_empty() || y.is_empty() {
            return Err(Error::InvalidParameter(format!(
                "a grid needs at least one x and one y coordinate (got {} × {})",
                x.len(),
                y.len()
            )));
        }
        check_increasing("x", &x)?;
        check_increasing("y", &y)?;
        if z.len() != x.len() * y.len() {
            return Err(Error::LengthMismatch(format!(
                "{} z values for {} × {} nodes",
                z.len(),
                x.len(),
                y.len()
            )));
        }
        if let Some(k) = z.iter().position(|v| v.is_infinite()) {
            return Err(Error::NotFinite {
                what: "z",
                value: z[k],
                location: format!("node (i = {}, j = {})", k % x.len(), k / x.len()),
            });
        }
        Ok(Self { x, y, z })
    }

    /// A grid whose value at `(x, y)` is `f(x, y)` (x fastest).
    pub fn from_fn(x: Vec<f64>, y: Vec<f64>, mut f: impl FnMut(f64, f64) -> f64) -> Result<Self> {
        let z = y
            .iter()
            .flat_map(|&yy| x.iter().map(move |&xx| (xx, yy)))
            .map(|(a, b)| f(a, b))
            .collect();
        Self::new(x, y, z)
    }

    /// The x coordinates (strictly increasing).
    pub fn x(&self) -> &[f64] {
        &self.x
    }
    /// The y coordinates (strictly increasing).
    pub fn y(&self) -> &[f64] {
        &self.y
    }
    /// All values, x fastest; `NaN` = missing.
    pub fn values(&self) -> &[f64] {
        &self.z
    }
    /// Number of x coordinates.
    pub fn nx(&self) -> usize {
        self.x.len()
    }
    /// Number of y coordinates.
    pub fn ny(&self) -> usize {
        self.y.len()
    }
    /// The raw value at node `(i, j)` (`NaN` if missing). Panics if out of range.
    pub fn z(&self, i: usize, j: usize) -> f64 {
        self.z[j * self.x.len() + i]
    }
    /// The value at node `(i, j)`, `None` if missing or out of range.
    pub fn get(&self, i: usize, j: usize) -> Option<f64> {
        if i >= self.nx() || j >= self.ny() {
            return None;
        }
        let v = self.z(i, j);
        (!v.is_nan()).then_some(v)
    }
    /// Number of nodes without a value.
    pub fn missing_count(&self) -> usize {
        self.z.iter().filter(|v| v.is_nan()).count()
    }
    /// `(min, max)` over the nodes that have a value; `None` if all are missing.
    pub fn z_range(&self) -> Option<(f64, f64)> {
        let mut it = self.z.iter().copied().filter(|v| !v.is_nan());
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), v| (lo.min(v), hi.max(v))))
    }
    /// The same surface with x and y exchanged (`z'(i, j) = z(j, i)`).
    pub fn transposed(&self) -> Self {
        let (nx, ny) = (self.nx(), self.ny());
        let mut z = vec![0.0; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                z[i * ny + j] = self.z[j * nx + i];
            }
        }
        Self {
            x: self.y.clone(),
            y: self.x.clone(),
            z,
        }
    }
    /// Consumes the grid, giving `(x, y, z)`.
    pub fn into_parts(self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        (self.x, self.y, self.z)
    }
}

/// Index `i` of the interval `[c[i], c[i+1]]` holding `t`, for strictly increasing `c` with at
/// least 2 entries, clamped to `0..=c.len()−2` (so points outside fall into the end intervals).
pub(crate) fn interval_index(c: &[f64], t: f64) -> usize {
    let n = c.len();
    debug_assert!(n >= 2);
    // partition_point gives the first index with c[k] > t.
    let k = c.partition_point(|&v| v <= t);
    k.saturating_sub(1).min(n - 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_non_monotone_axes() {
        let e = Grid::new(vec![0.0, 1.0, 1.0], vec![0.0], vec![0.0; 3]).unwrap_err();
        assert!(
            matches!(
                e,
                Error::NotIncreasing {
                    axis: "x",
                    index: 2,
                    ..
                }
            ),
            "{e}"
        );
        let e = Grid::new(vec![0.0], vec![1.0, 0.0], vec![0.0; 2]).unwrap_err();
        assert!(
            matches!(
                e,
                Error::NotIncreasing {
                    axis: "y",
                    index: 1,
                    ..
                }
            ),
            "{e}"
        );
        assert!(Grid::new(vec![0.0, f64::NAN], vec![0.0], vec![0.0; 2]).is_err());
        assert!(Grid::new(vec![0.0, 1.0], vec![0.0], vec![0.0; 3]).is_err());
    }

    #[test]
    fn layout_is_x_fastest_and_transpose_swaps() {
        let g = Grid::from_fn(vec![0.0, 1.0, 2.0], vec![10.0, 20.0], |x, y| x + 100.0 * y).unwrap();
        assert_eq!(
            g.values(),
            &[1000.0, 1001.0, 1002.0, 2000.0, 2001.0, 2002.0]
        );
        let t = g.transposed();
        assert_eq!(t.x(), &[10.0, 20.0]);
        assert_eq!(t.z(1, 2), g.z(2, 1));
        assert_eq!(t.transposed(), g);
    }

    #[test]
    fn linspace_hits_end_points_and_interval_index_clamps() {
        let v = linspace(0.1, 0.7, 7);
        assert_eq!(v[0], 0.1);
        assert_eq!(v[6], 0.7);
        let c = [0.0, 1.0, 3.0];
        assert_eq!(interval_index(&c, -5.0), 0);
        assert_eq!(interval_index(&c, 1.0), 1);
        assert_eq!(interval_index(&c, 2.0), 1);
        assert_eq!(interval_index(&c, 3.0), 1);
        assert_eq!(interval_index(&c, 9.0), 1);
    }
}
