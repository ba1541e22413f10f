//! The cover of patches and the fit on each one.
//!
//! **Layout.** The data's bounding box is split in two at the middle of its longer side, again
//! and again, until a cell holds at most [`LEAF_POINTS`] points and the disc of radius
//! [`COVER`]·(half its diagonal) around its centre holds at most `2k` points (so an empty cell
//! beside a dense cluster stays small enough). Every leaf cell is a patch: centred on the cell,
//! with radius `ρ = max(COVER·half-diagonal, distance to the k-th nearest point)` (k =
//! [`RbfOptions::patch_points`](super::RbfOptions), default [`DEFAULT_PATCH_POINTS`]). The disc
//! covers its own cell with a margin, so the patches cover the bounding box and every point of
//! it lies well inside at least one patch. Building costs O(n log n) (the tree) plus
//! O(n/`LEAF_POINTS` · k³) (the fits).
//!
//! **Points of a patch.** All data within `ρ` of the centre: a point where the patch's weight is
//! not zero is always one of its points, which is what makes the blend interpolate.
//!
//! **Fit and fallbacks** (in this order, each stated in `docs/interp.md`):
//! 1. The quadratic part must be unisolvent on the patch's points. If it is not (the points are
//!    on one tap station, or on two), the patch takes twice as many nearest points, and again,
//!    up to all points. If the whole data set is not unisolvent for quadratics (all taps on two
//!    lines or on one conic, or fewer than 6 taps), every patch uses the degree-1 fallback:
//!    `r³` plus a linear polynomial.
//! 2. Both `r⁵` and `r³` (each with the quadratic part) are solved, and the one with the smaller
//!    leave-one-out error, weighted by the patch's own weight at each point, is kept (ties keep
//!    `r⁵`): on smooth data `r⁵` wins; at a cliff or a shock, where the quintic rings, `r³` does.
//!    This selection of the local approximant by cross-validation follows Cavoretto,
//!    De Rossi & Perracchione (2018), *J. Sci. Comput.* 74:1–22.
//! 3. If a Cholesky pivot vanishes (taps so close that their kernel rows coincide), that kernel
//!    is dropped; if both fail, the reduced system gets a ridge of [`RIDGE`] relative to its
//!    largest diagonal entry: a smoothing fit that reproduces the data to about that size.

use super::local::{Degree, FitFailure, Kernel, LocalFit, Solved, solve};
use crate::neighbours::NeighbourIndex;
use crate::samples::{Sample, bounds};

/// Default number of nearest points that size a patch (the 20–40; 30 measured best
/// against cost on Franke's node sets and 10⁴ points, `docs/interp.md`).
pub const DEFAULT_PATCH_POINTS: usize = 30;

/// Most points a leaf cell of the layout holds (leaves hold 6–12 on uniform data: about
/// 3.5 patches cover each point with k = 30).
pub const LEAF_POINTS: usize = 12;

/// Patch radius over the half-diagonal of its cell, at least: 1.3 leaves a margin so the weight
/// of a cell's own patch is at least `φ(1/1.3) ≈ 0.04` anywhere in the cell.
pub const COVER: f64 = 1.3;

/// The relative ridge of the last fallback.
pub const RIDGE: f64 = 1e-12;

/// Deepest split (a cell 2⁻⁶⁰ of the box; only near-coincident points get that far).
const MAX_DEPTH: usize = 60;

/// One patch: centre, radius and its local interpolant.
#[derive(Debug, Clone)]
pub struct Patch {
    /// Centre x.
    pub cx: f64,
    /// Centre y.
    pub cy: f64,
    /// Support radius ρ.
    pub radius: f64,
    /// Smallest and largest data value in the patch (for the limiter).
    pub range: (f64, f64),
    /// The local interpolant.
    pub fit: LocalFit,
    /// Number of data points it interpolates.
    pub points: usize,
    /// Whether a fallback was used (widened, linear degree, one kernel dropped, ridge).
    pub fallback: Fallback,
}

/// Which fallback, if any, a patch needed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Fallback {
    /// The patch took more nearest points than k so that the quadratic was unisolvent.
    pub widened: bool,
    /// A kernel's Cholesky factorisation failed and the other kernel was used alone.
    pub kernel_dropped: bool,
    /// Both kernels failed; the ridge was added.
    pub ridge: bool,
}

/// Wendland's C² function `φ(t) = (1 − t)⁴(4t + 1)` for `0 ≤ t < 1`, 0 beyond (Wendland 1995,
/// *Adv. Comput. Math.* 4:389–396): compactly supported, C² at `t = 1`.
#[inline]
pub fn wendland(t: f64) -> f64 {
    if t >= 1.0 {
        0.0
    } else {
        let s = 1.0 - t;
        let s2 = s * s;
        s2 * s2 * (4.0 * t + 1.0)
    }
}

/// A leaf cell of the layout: centre and half-diagonal.
struct Cell {
    cx: f64,
    cy: f64,
    half_diagonal: f64,
}

/// The layout's leaf cells over the points (module docs).
fn leaf_cells(xy: &[(f64, f64)], index: &NeighbourIndex, k: usize) -> Vec<Cell> {
    let ((x0, x1), (y0, y1)) = bounds(xy.iter().copied());
    let mut leaves = Vec::new();
    let mut stack = vec![(
        x0,
        y0,
        x1,
        y1,
        (0..xy.len()).collect::<Vec<usize>>(),
        0usize,
    )];
    while let Some((x0, y0, x1, y1, ids, depth)) = stack.pop() {
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let half_diagonal = 0.5 * (x1 - x0).hypot(y1 - y0);
        let split = depth < MAX_DEPTH
            && (ids.len() > LEAF_POINTS || {
                let r = COVER * half_diagonal;
                index.within(cx, cy, r * r).len() > 2 * k
            });
        if !split {
            leaves.push(Cell {
                cx,
                cy,
                half_diagonal,
            });
            continue;
        }
        // Children pushed upper half first, so the lower half is laid out first.
        if x1 - x0 >= y1 - y0 {
            let (lo, hi): (Vec<usize>, Vec<usize>) = ids.iter().partition(|&&i| xy[i].0 < cx);
            stack.push((cx, y0, x1, y1, hi, depth + 1));
            stack.push((x0, y0, cx, y1, lo, depth + 1));
        } else {
            let (lo, hi): (Vec<usize>, Vec<usize>) = ids.iter().partition(|&&i| xy[i].1 < cy);
            stack.push((x0, cy, x1, y1, hi, depth + 1));
            stack.push((x0, y0, x1, cy, lo, depth + 1));
        }
    }
    leaves
}

/// Whether the whole point set is unisolvent for `degree` (checked once, O(n)).
fn unisolvent(points: &[Sample], degree: Degree) -> bool {
    // The monomials in coordinates centred on the box and scaled by its half-diagonal.
    let ((x0, x1), (y0, y1)) = bounds(points.iter().map(|p| (p.x, p.y)));
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let s = 0.5 * (x1 - x0).hypot(y1 - y0);
    if s.is_nan() || s <= 0.0 {
        return false;
    }
    let q = degree.terms();
    if points.len() < q {
        return false;
    }
    let mono = |p: &Sample| {
        let (u, v) = ((p.x - cx) / s, (p.y - cy) / s);
        [1.0, u, v, u * u, u * v, v * v]
    };
    // Gram–Schmidt with re-orthogonalisation over the n-vectors of the q columns.
    let cols: Vec<Vec<f64>> = (0..q)
        .map(|k| points.iter().map(|p| mono(p)[k]).collect())
        .collect();
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(q);
    for c in cols {
        let norm0 = c.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut v = c;
        for _ in 0..2 {
            for b in &basis {
                let d: f64 = v.iter().zip(b).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(b).for_each(|(a, b)| *a -= d * b);
            }
        }
        let norm = v.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm.is_nan() || norm <= super::local::RANK_TOLERANCE * norm0 {
            return false;
        }
        v.iter_mut().for_each(|a| *a /= norm);
        basis.push(v);
    }
    true
}

/// The degree every patch starts from: quadratic when the data allow it, else linear. `None`
/// when even a plane is not determined (all points collinear).
pub fn global_degree(points: &[Sample]) -> Option<Degree> {
    if unisolvent(points, Degree::Quadratic) {
        Some(Degree::Quadratic)
    } else if unisolvent(points, Degree::Linear) {
        Some(Degree::Linear)
    } else {
        None
    }
}

/// Sum over the patch's points of `w(xᵢ)·eᵢ²` (LOO residuals weighted by the patch's weight).
fn weighted_loo(s: &Solved, xs: &[f64], ys: &[f64], c: (f64, f64), rho: f64) -> f64 {
    s.loo
        .iter()
        .zip(xs.iter().zip(ys))
        .map(|(e, (&x, &y))| {
            let t = (x - c.0).hypot(y - c.1) / rho;
            wendland(t) * e * e
        })
        .sum()
}

/// Builds every patch (module docs). `degree` comes from [`global_degree`].
pub fn build(points: &[Sample], k: usize, degree: Degree) -> Vec<Patch> {
    let xy: Vec<(f64, f64)> = points.iter().map(|p| (p.x, p.y)).collect();
    let index = NeighbourIndex::new(&xy);
    let n = points.len();
    let k = k.min(n);
    leaf_cells(&xy, &index, k)
        .into_iter()
        .map(|cell| fit_patch(points, &index, &cell, k, degree))
        .collect()
}

/// The fit of one patch with its fallbacks.
fn fit_patch(
    points: &[Sample],
    index: &NeighbourIndex,
    cell: &Cell,
    k: usize,
    degree: Degree,
) -> Patch {
    let n = points.len();
    let c = (cell.cx, cell.cy);
    let mut fallback = Fallback::default();
    let mut want = k;
    loop {
        let near = index.nearest_to(cell.cx, cell.cy, want, |_| true);
        let rk2 = near.last().map_or(0.0, |e| e.0);
        let cover = COVER * cell.half_diagonal;
        let r2 = rk2.max(cover * cover);
        let ids = index.within(cell.cx, cell.cy, r2);
        let rho = r2.sqrt();
        let xs: Vec<f64> = ids.iter().map(|&i| points[i].x).collect();
        let ys: Vec<f64> = ids.iter().map(|&i| points[i].y).collect();
        let fs: Vec<f64> = ids.iter().map(|&i| points[i].z).collect();
        let range = fs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let attempt =
            |kernel: Kernel, ridge: f64| solve(&xs, &ys, &fs, c, rho, kernel, degree, ridge);
        let kernels: &[Kernel] = match degree {
            Degree::Quadratic => &[Kernel::Quintic, Kernel::Cubic],
            Degree::Linear => &[Kernel::Cubic],
        };
        let mut best: Option<(f64, Solved)> = None;
        let mut unisolvent = true;
        for &kernel in kernels {
            match attempt(kernel, 0.0) {
                Ok(s) => {
                    let e = weighted_loo(&s, &xs, &ys, c, rho);
                    if best.as_ref().is_none_or(|(b, _)| e < *b) {
                        best = Some((e, s));
                    }
                }
                Err(FitFailure::NotUnisolvent) => {
                    unisolvent = false;
                    break;
                }
                Err(FitFailure::NearSingular) => fallback.kernel_dropped = true,
            }
        }
        if !unisolvent {
            if ids.len() < n {
                fallback.widened = true;
                want = (2 * want.max(ids.len())).min(n);
                continue;
            }
            // Every point and still not unisolvent: cannot happen after `global_degree`, but
            // degrade to the linear fallback rather than fail.
            return fit_patch(points, index, cell, k, Degree::Linear);
        }
        let solved = match best {
            Some((_, s)) => s,
            None => {
                fallback.ridge = true;
                fallback.kernel_dropped = false;
                let kernel = kernels[kernels.len() - 1];
                match attempt(kernel, RIDGE).or_else(|_| attempt(kernel, 1e3 * RIDGE)) {
                    Ok(s) => s,
                    Err(_) => {
                        attempt(kernel, 1e6 * RIDGE).unwrap_or_else(|_| constant_fit(c, rho, &fs))
                    }
                }
            }
        };
        return Patch {
            cx: cell.cx,
            cy: cell.cy,
            radius: rho,
            range,
            fit: solved.fit,
            points: ids.len(),
            fallback,
        };
    }
}

/// The last resort (never reached in the tests): the mean value as a constant.
fn constant_fit(c: (f64, f64), rho: f64, fs: &[f64]) -> Solved {
    let mean = fs.iter().sum::<f64>() / fs.len().max(1) as f64;
    Solved {
        fit: LocalFit {
            cx: c.0,
            cy: c.1,
            inv_scale: 1.0 / rho,
            kernel: Kernel::Cubic,
            degree: Degree::Linear,
            us: Vec::new(),
            vs: Vec::new(),
            a: Vec::new(),
            b: [mean, 0.0, 0.0, 0.0, 0.0, 0.0],
        },
        loo: Vec::new(),
    }
}
