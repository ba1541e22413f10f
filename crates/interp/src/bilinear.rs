//! Bilinear cell interpolation, the report's third interpolating scheme (§2.3, Fig. 2.3.1):
//! `Z = C1·X + C2·Y + C3·XY + C4`, with the four coefficients fixed by the cell's corners.
//!
//! The surface is a hyperbolic paraboloid (the report's "quadric surface", algorithms.md §4,
//! A19). [`BilinearCoefficients`] gives the report's global form; [`sample`] and
//! [`sample_lattice`] evaluate the algebraically identical local form
//! `z = z00(1−u)(1−v) + z10·u(1−v) + z01(1−u)v + z11·uv`, which does not lose precision when
//! `|x0| ≫ hₓ` (the global coefficients cancel catastrophically there).
//!
//! Corner numbering (A15): P1 = (i, j), P2 = (i+1, j), P3 = (i+1, j+1), P4 = (i, j+1).

use crate::error::{Error, Result};
use crate::grid::{Grid, interval_index};

/// The report's coefficients of `Z = C1·X + C2·Y + C3·XY + C4` for one cell (algorithms.md §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BilinearCoefficients {
    /// Coefficient of X.
    pub c1: f64,
    /// Coefficient of Y.
    pub c2: f64,
    /// Coefficient of XY.
    pub c3: f64,
    /// Constant term.
    pub c4: f64,
}

impl BilinearCoefficients {
    /// Coefficients for the cell `[x0, x1] × [y0, y1]` (given as its lower-left and upper-right
    /// corners) with corner values `[z00, z10, z01, z11]`, `z00 = z(x0, y0)`,
    /// `z10 = z(x1, y0)`, `z01 = z(x0, y1)`, `z11 = z(x1, y1)`:
    /// `C3 = (z00 − z10 − z01 + z11)/(hₓh_y)`, `C1 = (z10 − z00)/hₓ − C3·y0`,
    /// `C2 = (z01 − z00)/h_y − C3·x0`, `C4 = z00 − C1·x0 − C2·y0 − C3·x0·y0`.
    pub fn from_corners(
        (x0, y0): (f64, f64),
        (x1, y1): (f64, f64),
        [z00, z10, z01, z11]: [f64; 4],
    ) -> Self {
        let (hx, hy) = (x1 - x0, y1 - y0);
        let c3 = (z00 - z10 - z01 + z11) / (hx * hy);
        let c1 = (z10 - z00) / hx - c3 * y0;
        let c2 = (z01 - z00) / hy - c3 * x0;
        let c4 = z00 - c1 * x0 - c2 * y0 - c3 * x0 * y0;
        Self { c1, c2, c3, c4 }
    }
    /// `C1·x + C2·y + C3·x·y + C4`.
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        self.c1 * x + self.c2 * y + self.c3 * x * y + self.c4
    }
}

/// The local bilinear form at `(u, v) ∈ [0, 1]²` of a cell with corners `z00, z10, z01, z11`.
/// At the corners it returns the corner values exactly.
#[inline]
pub fn bilinear_local(z00: f64, z10: f64, z01: f64, z11: f64, u: f64, v: f64) -> f64 {
    let bottom = lerp(z00, z10, u);
    let top = lerp(z01, z11, u);
    let z = lerp(bottom, top, v);
    // (a + (b − a)·1) need not equal b in floating point; make the corners exact.
    match (u == 1.0, v == 1.0) {
        (false, false) => z,
        (true, false) => lerp(z10, z11, v),
        (false, true) => lerp(z01, z11, u),
        (true, true) => z11,
    }
}

/// `a + (b − a)·t`; when `b − a` overflows (finite values near ±1.8e308 of opposite signs) the
/// convex form `a·(1 − t) + b·t`, which stays between `a` and `b` for `t ∈ [0, 1]`.
#[inline]
pub fn lerp(a: f64, b: f64, t: f64) -> f64 {
    let d = b - a;
    if d.is_finite() {
        a + d * t
    } else {
        a * (1.0 - t) + b * t
    }
}

/// Where a coordinate falls along an axis: the interval index and the local parameter in
/// `[0, 1]`. A single-coordinate axis puts everything at index 0, parameter 0.
fn locate(c: &[f64], t: f64) -> (usize, f64) {
    if c.len() < 2 {
        return (0, 0.0);
    }
    let i = interval_index(c, t);
    (i, ((t - c[i]) / (c[i + 1] - c[i])).clamp(0.0, 1.0))
}

fn cell_value(grid: &Grid, (i, u): (usize, f64), (j, v): (usize, f64)) -> f64 {
    let (i1, j1) = ((i + 1).min(grid.nx() - 1), (j + 1).min(grid.ny() - 1));
    let (z00, z10, z01, z11) = (grid.z(i, j), grid.z(i1, j), grid.z(i, j1), grid.z(i1, j1));
    // Corners with zero weight may be missing without spoiling the value on an edge.
    let need = |w: f64, z: f64| w == 0.0 || !z.is_nan();
    if !(need((1.0 - u) * (1.0 - v), z00)
        && need(u * (1.0 - v), z10)
        && need((1.0 - u) * v, z01)
        && need(u * v, z11))
    {
        return f64::NAN;
    }
    let zero_nan = |z: f64| if z.is_nan() { 0.0 } else { z };
    bilinear_local(
        zero_nan(z00),
        zero_nan(z10),
        zero_nan(z01),
        zero_nan(z11),
        u,
        v,
    )
}

/// The bilinear value of `grid` at `(x, y)`: `None` outside `[x₀, x_last] × [y₀, y_last]` or
/// where a corner with non-zero weight is missing.
pub fn sample(grid: &Grid, x: f64, y: f64) -> Option<f64> {
    let (gx, gy) = (grid.x(), grid.y());
    if !(x >= gx[0] && x <= gx[gx.len() - 1] && y >= gy[0] && y <= gy[gy.len() - 1]) {
        return None;
    }
    let z = cell_value(grid, locate(gx, x), locate(gy, y));
    (!z.is_nan()).then_some(z)
}

/// Bilinear values of `grid` on the lattice `xs × ys` (both strictly increasing), as a new
/// [`Grid`]: the report's final per-pixel step (§2.3). Nodes outside the grid or next to missing
/// values are missing (`NaN`). Each coordinate is located once, so the cost is one bilinear
/// evaluation per output node.
pub fn sample_lattice(grid: &Grid, xs: Vec<f64>, ys: Vec<f64>) -> Result<Grid> {
    if xs.is_empty() || ys.is_empty() {
        return Err(Error::InvalidParameter(
            "sample_lattice needs at least one x and one y".into(),
        ));
    }
    let (gx, gy) = (grid.x(), grid.y());
    let inside = |c: &[f64], t: f64| t >= c[0] && t <= c[c.len() - 1];
    let lx: Vec<Option<(usize, f64)>> = xs
        .iter()
        .map(|&t| inside(gx, t).then(|| locate(gx, t)))
        .collect();
    let ly: Vec<Option<(usize, f64)>> = ys
        .iter()
        .map(|&t| inside(gy, t).then(|| locate(gy, t)))
        .collect();
    let mut z = Vec::with_capacity(xs.len() * ys.len());
    for py in &ly {
        for px in &lx {
            z.push(match (px, py) {
                (Some(a), Some(b)) => cell_value(grid, *a, *b),
                _ => f64::NAN,
            });
        }
    }
    Grid::new(xs, ys, z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Round-off allowed between the global C1..C4 form and the local form on O(1) data.
    const FORM_AGREEMENT_TOL: f64 = 1e-12;

    #[test]
    fn global_and_local_forms_agree_and_reproduce_bilinear() {
        let f = |x: f64, y: f64| 0.5 + 2.0 * x - 3.0 * y + 1.5 * x * y;
        let g = Grid::from_fn(vec![0.0, 0.3, 1.0], vec![-1.0, 0.25, 0.5], f).unwrap();
        let c = BilinearCoefficients::from_corners(
            (0.3, 0.25),
            (1.0, 0.5),
            [g.z(1, 1), g.z(2, 1), g.z(1, 2), g.z(2, 2)],
        );
        for k in 0..=10 {
            for l in 0..=10 {
                let (x, y) = (0.3 + 0.07 * k as f64, 0.25 + 0.025 * l as f64);
                let s = sample(&g, x, y).unwrap();
                assert!((s - f(x, y)).abs() < FORM_AGREEMENT_TOL);
                assert!((c.eval(x, y) - s).abs() < FORM_AGREEMENT_TOL);
            }
        }
    }

    #[test]
    fn values_near_the_largest_double_do_not_overflow() {
        // 1e308 − (−1e308) overflows to ∞; the value used to come out ∞ or NaN
        let z = bilinear_local(-1e308, 1e308, 1e308, -1e308, 0.25, 0.5);
        assert!(z.is_finite() && z.abs() <= 1e308, "{z}");
        assert_eq!(bilinear_local(-1e308, 1e308, 1e308, -1e308, 0.5, 0.0), 0.0);
        assert_eq!(lerp(-1e308, 1e308, 1.0), 1e308);
        assert_eq!(lerp(-1e308, 1e308, 0.0), -1e308);
    }

    #[test]
    fn corners_exact_and_values_bounded() {
        let g = Grid::new(vec![0.0, 1.0], vec![0.0, 1.0], vec![0.1, 0.7, -0.3, 0.9]).unwrap();
        assert_eq!(sample(&g, 0.0, 0.0), Some(0.1));
        assert_eq!(sample(&g, 1.0, 0.0), Some(0.7));
        assert_eq!(sample(&g, 0.0, 1.0), Some(-0.3));
        assert_eq!(sample(&g, 1.0, 1.0), Some(0.9));
        for k in 0..=50 {
            for l in 0..=50 {
                let z = sample(&g, k as f64 / 50.0, l as f64 / 50.0).unwrap();
                assert!((-0.3..=0.9).contains(&z));
            }
        }
        assert_eq!(sample(&g, 1.1, 0.5), None);
    }

    #[test]
    fn missing_corners_only_spoil_their_cells() {
        let g = Grid::new(
            vec![0.0, 1.0, 2.0],
            vec![0.0, 1.0],
            vec![1.0, 2.0, f64::NAN, 1.0, 2.0, 3.0],
        )
        .unwrap();
        assert_eq!(sample(&g, 0.5, 0.5), Some(1.5));
        assert_eq!(sample(&g, 1.5, 0.5), None);
        assert_eq!(sample(&g, 1.0, 0.5), Some(2.0));
        let s = sample_lattice(&g, vec![0.0, 0.5, 1.5], vec![0.0, 1.0, 2.0]).unwrap();
        assert_eq!(s.get(1, 0), Some(1.5));
        assert_eq!(s.get(2, 0), None);
        assert_eq!(s.get(2, 1), Some(2.5));
        assert_eq!(s.get(0, 2), None);
    }
}
