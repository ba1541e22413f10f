//! Grid refinement by shape-preserving splines on every grid line plus a bilinearly blended
//! Coons patch in every cell: the report's second interpolating mechanism (§2.2, Figs.
//! 2.2.1–2.2.3; McAllister, Dodd & Roulier, IEEE CG&A 3(6), 1983; algorithms.md §3).
//!
//! 1. Every row `j` gets the [`QuadraticSpline`] `c_j(x)` through `(x_i, z_ij)`; every column
//!    `i` gets `d_i(y)` through `(y_j, z_ij)`.
//! 2. In the cell `[x_i, x_{i+1}] × [y_j, y_{j+1}]` with `u = (x − x_i)/hₓ`, `v = (y − y_j)/h_y`:
//!    `z = (1−v)c_j(x) + v·c_{j+1}(x) + (1−u)d_i(y) + u·d_{i+1}(y) − B(u, v)`, where `B` is the
//!    bilinear interpolant of the four corners. The report's "points 1–4" around p* (Fig. 2.2.2)
//!    are the four boundary-curve values `c_j(x*), c_{j+1}(x*), d_i(y*), d_{i+1}(y*)` (A16).
//! 3. Each cell is split into `kx × ky` equal sub-cells (the report's uniform "intermediate
//!    sampling"); nodes on original grid lines take the spline values directly, original nodes
//!    keep their values exactly.
//!
//! The result is C⁰ (neighbouring cells share their boundary curves), not C¹ in general.
//!
//! **Missing values** (choice recorded): a grid line is split into runs of consecutive nodes
//! that have values; each run of ≥ 2 nodes gets its own spline. A refined node on a grid line
//! has a value when its segment lies in such a run; an interior node of a cell has a value only
//! when all four corners do. So a hole in the coarse grid stays exactly the same hole.

use crate::error::{Error, Result};
use crate::grid::Grid;
use crate::quadratic_spline::QuadraticSpline;

/// For a refined axis: each refined coordinate's coarse interval `i` and sub-step `s` (`s = 0`
/// means the coordinate is the coarse coordinate `c[i]`; the last one is `(n−1, 0)`).
fn refine_axis(c: &[f64], k: usize) -> (Vec<f64>, Vec<(usize, usize)>) {
    let n = c.len();
    let mut coords = Vec::with_capacity((n - 1) * k + 1);
    let mut index = Vec::with_capacity((n - 1) * k + 1);
    for i in 0..n - 1 {
        for s in 0..k {
            let u = s as f64 / k as f64;
            coords.push(if s == 0 {
                c[i]
            } else {
                c[i] + (c[i + 1] - c[i]) * u
            });
            index.push((i, s));
        }
    }
    coords.push(c[n - 1]);
    index.push((n - 1, 0));
    (coords, index)
}

/// Values of the splines along one grid line (values `z` over coordinates `c`, `NaN` = missing)
/// at the refined coordinates `fine` (with their `(interval, step)` indices).
/// Says on which grid line (`axis = value`) a spline failed, instead of naming the spline's
/// internal arrays: values near the largest doubles overflow the slopes.
fn on_line(e: Error, axis: &str, value: f64) -> Error {
    match e {
        Error::NotFinite { what, value: v, .. } => Error::NotFinite {
            what,
            value: v,
            location: format!(
                "the grid line {axis} = {value} (the grid's values are too large to refine; scale them down)"
            ),
        },
        e => e,
    }
}

fn line_values(c: &[f64], z: &[f64], fine: &[f64], index: &[(usize, usize)]) -> Result<Vec<f64>> {
    let n = c.len();
    // Run id per coarse node (usize::MAX for missing) and one spline per run of ≥ 2 nodes.
    let mut splines: Vec<Option<(usize, QuadraticSpline)>> = Vec::new();
    let mut run_of = vec![usize::MAX; n];
    let mut start = 0;
    while start < n {
        if z[start].is_nan() {
            start += 1;
            continue;
        }
        let mut end = start;
        while end + 1 < n && !z[end + 1].is_nan() {
            end += 1;
        }
        let id = splines.len();
        run_of[start..=end].iter_mut().for_each(|r| *r = id);
        splines.push(if end > start {
            Some((
                start,
                QuadraticSpline::new(&c[start..=end], &z[start..=end])?,
            ))
        } else {
            None
        });
        start = end + 1;
    }
    Ok(fine
        .iter()
        .zip(index)
        .map(|(&t, &(i, s))| {
            if s == 0 {
                z[i]
            } else if run_of[i] != usize::MAX && run_of[i] == run_of[i + 1] {
                splines[run_of[i]]
                    .as_ref()
                    .map_or(f64::NAN, |(_, sp)| sp.value(t))
            } else {
                f64::NAN
            }
        })
        .collect())
}

/// Refines `grid` by splitting every cell into `kx × ky` sub-cells with splines along the grid
/// lines and Coons patches inside (see the module docs). `kx, ky ≥ 1`; a factor of 1 leaves that
/// direction unrefined. The result has `(nx−1)·kx + 1` × `(ny−1)·ky + 1` nodes.
pub fn refine(grid: &Grid, kx: usize, ky: usize) -> Result<Grid> {
    if kx == 0 || ky == 0 {
        return Err(Error::InvalidParameter(format!(
            "refinement factors must be ≥ 1, got {kx} × {ky}"
        )));
    }
    let (nx, ny) = (grid.nx(), grid.ny());
    let kx = if nx < 2 { 1 } else { kx };
    let ky = if ny < 2 { 1 } else { ky };
    // (n − 1)·k + 1 nodes per axis, checked: a factor near usize::MAX must not wrap.
    let fine = |n: usize, k: usize| (n - 1).checked_mul(k).and_then(|v| v.checked_add(1));
    let (fnx, fny) = (
        fine(nx, kx).unwrap_or(usize::MAX),
        fine(ny, ky).unwrap_or(usize::MAX),
    );
    if crate::grid::check_node_count(fnx, fny).is_err() {
        return Err(Error::TooManyNodes {
            what: format!("refining a {nx} × {ny} grid by {kx} × {ky}"),
            nx: fnx,
            ny: fny,
            max: crate::grid::MAX_NODES,
        });
    }
    let (fx, ix) = if nx < 2 {
        (grid.x().to_vec(), vec![(0, 0)])
    } else {
        refine_axis(grid.x(), kx)
    };
    let (fy, iy) = if ny < 2 {
        (grid.y().to_vec(), vec![(0, 0)])
    } else {
        refine_axis(grid.y(), ky)
    };
    let z = grid.values();
    // c_j at every refined x, for every row j; d_i at every refined y, for every column i.
    let rows: Vec<Vec<f64>> = if nx < 2 {
        (0..ny).map(|j| vec![z[j * nx]]).collect()
    } else {
        (0..ny)
            .map(|j| {
                line_values(grid.x(), &z[j * nx..(j + 1) * nx], &fx, &ix)
                    .map_err(|e| on_line(e, "y", grid.y()[j]))
            })
            .collect::<Result<_>>()?
    };
    let cols: Vec<Vec<f64>> = if ny < 2 {
        (0..nx).map(|i| vec![z[i]]).collect()
    } else {
        (0..nx)
            .map(|i| {
                let col: Vec<f64> = (0..ny).map(|j| z[j * nx + i]).collect();
                line_values(grid.y(), &col, &fy, &iy).map_err(|e| on_line(e, "x", grid.x()[i]))
            })
            .collect::<Result<_>>()?
    };
    let mut out = Vec::with_capacity(fx.len() * fy.len());
    for (fj, &(j, t)) in iy.iter().enumerate() {
        let v = t as f64 / ky as f64;
        for (fi, &(i, s)) in ix.iter().enumerate() {
            out.push(if t == 0 {
                rows[j][fi]
            } else if s == 0 {
                cols[i][fj]
            } else {
                let u = s as f64 / kx as f64;
                let (c0, c1) = (rows[j][fi], rows[j + 1][fi]);
                let (d0, d1) = (cols[i][fj], cols[i + 1][fj]);
                let (z00, z10, z01, z11) = (
                    z[j * nx + i],
                    z[j * nx + i + 1],
                    z[(j + 1) * nx + i],
                    z[(j + 1) * nx + i + 1],
                );
                let ruled_x = (1.0 - v) * c0 + v * c1;
                let ruled_y = (1.0 - u) * d0 + u * d1;
                let corners = (1.0 - u) * (1.0 - v) * z00
                    + u * (1.0 - v) * z10
                    + (1.0 - u) * v * z01
                    + u * v * z11;
                // NaN in any input propagates: a cell with a missing corner stays missing.
                ruled_x + ruled_y - corners
            });
        }
    }
    Grid::new(fx, fy, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Round-off allowed when a patch reproduces bilinear data (a few ulps of O(10) values).
    const REPRODUCTION_TOL: f64 = 1e-12;

    #[test]
    fn factors_that_overflow_or_exceed_the_node_limit_are_errors() {
        let g = sample_grid();
        let e = refine(&g, usize::MAX, 1).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!(
                "refining a 5 × 4 grid by {} × 1: {} × 4 nodes is more than the 16777216",
                usize::MAX,
                usize::MAX
            )),
            "{e}"
        );
        let e = refine(&g, 2048, 2048).unwrap_err();
        assert!(
            matches!(
                e,
                Error::TooManyNodes {
                    nx: 8193,
                    ny: 6145,
                    ..
                }
            ),
            "{e}"
        );
        // (5 − 1)·1024 + 1 = 4097 > 4096 columns: one too many for 4096 rows.
        let e = refine(&g, 1024, 1365).unwrap_err();
        assert!(
            matches!(
                e,
                Error::TooManyNodes {
                    nx: 4097,
                    ny: 4096,
                    ..
                }
            ),
            "{e}"
        );
        assert_eq!(refine(&g, 8, 8).unwrap().nx(), 33);
    }

    #[test]
    fn overflowing_values_name_the_grid_line() {
        let g = Grid::new(
            vec![0.0, 1.0, 2.0],
            vec![0.0, 1.0],
            vec![1.7e308, -1.7e308, 1.7e308, 0.0, 1.0, 2.0],
        )
        .unwrap();
        let e = refine(&g, 2, 2).unwrap_err().to_string();
        assert!(
            e.contains("at the grid line y = 0 (the grid's values are too large"),
            "{e}"
        );
        assert!(!e.contains("slope["), "{e}");
    }

    fn sample_grid() -> Grid {
        Grid::from_fn(
            vec![0.0, 0.5, 1.5, 2.0, 3.0],
            vec![0.0, 1.0, 1.7, 3.0],
            |x, y| (x * 1.3).sin() * (y + 1.0).ln() + 0.2 * x * y,
        )
        .unwrap()
    }

    #[test]
    fn nodes_exact_and_grid_lines_are_the_splines() {
        let g = sample_grid();
        let r = refine(&g, 4, 3).unwrap();
        assert_eq!((r.nx(), r.ny()), (17, 10));
        for j in 0..g.ny() {
            for i in 0..g.nx() {
                assert_eq!(r.z(4 * i, 3 * j), g.z(i, j));
            }
            let row: Vec<f64> = (0..g.nx()).map(|i| g.z(i, j)).collect();
            let sp = QuadraticSpline::new(g.x(), &row).unwrap();
            for fi in 0..r.nx() {
                assert_eq!(r.z(fi, 3 * j), sp.value(r.x()[fi]));
            }
        }
    }

    #[test]
    fn bilinear_data_reproduced_and_transpose_symmetric() {
        let f = |x: f64, y: f64| 1.0 - 2.0 * x + 0.5 * y + 0.75 * x * y;
        let g = Grid::from_fn(vec![0.0, 1.0, 2.5, 3.0], vec![-1.0, 0.0, 2.0], f).unwrap();
        let r = refine(&g, 5, 6).unwrap();
        for j in 0..r.ny() {
            for i in 0..r.nx() {
                assert!((r.z(i, j) - f(r.x()[i], r.y()[j])).abs() < REPRODUCTION_TOL);
            }
        }
        let h = sample_grid();
        let a = refine(&h, 3, 5).unwrap().transposed();
        let b = refine(&h.transposed(), 5, 3).unwrap();
        for (p, q) in a.values().iter().zip(b.values()) {
            assert!((p - q).abs() < REPRODUCTION_TOL);
        }
    }

    #[test]
    fn ridge_data_keep_their_profile_everywhere() {
        // z_ij = g(x_i) for every j ⇒ z(x, y) = c(x): the 1-D spline's shape carries over.
        let xs = vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let prof = [0.0, 0.0, 0.1, 5.0, 5.2, 5.2];
        let g = Grid::new(
            xs.clone(),
            vec![0.0, 1.0, 2.0],
            prof.iter().cycle().take(18).copied().collect(),
        )
        .unwrap();
        let r = refine(&g, 10, 4).unwrap();
        let sp = QuadraticSpline::new(&xs, &prof).unwrap();
        for j in 0..r.ny() {
            for i in 0..r.nx() {
                assert!((r.z(i, j) - sp.value(r.x()[i])).abs() < REPRODUCTION_TOL);
            }
            assert!((1..r.nx()).all(|i| r.z(i, j) >= r.z(i - 1, j) - REPRODUCTION_TOL));
        }
    }

    #[test]
    fn holes_stay_holes() {
        let mut z: Vec<f64> = (0..16).map(|k| k as f64).collect();
        z[5] = f64::NAN; // node (1, 1)
        let g = Grid::new(vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 1.0, 2.0, 3.0], z).unwrap();
        let r = refine(&g, 2, 2).unwrap();
        assert!(r.z(2, 2).is_nan());
        assert!(r.z(1, 1).is_nan()); // interior of cell (0,0), which touches the hole
        assert!(r.z(5, 5).is_finite()); // cell (2,2) is complete
        assert!(r.z(1, 0).is_finite()); // bottom row segment has both ends
        assert!(r.z(1, 2).is_nan()); // row 1 segment between nodes 0 and 1: node 1 missing
        assert!(refine(&g, 0, 2).is_err());
    }
}
