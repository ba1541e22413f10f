//! The 1996 revision of Akima's method (ACM TOMS 22(3):362–371, Algorithm 761, SDBI3P/SDSF3P):
//! the same quintic per triangle as 1978 ([`crate::akima`]), fed with partial derivatives of
//! **cubic precision** (algorithms.md §1.6). Selected with
//! [`AkimaMethod::Akima1996`](crate::akima::AkimaMethod); needs at least 10 data points.
//!
//! For every data point P (routine SDPD3P):
//! 1. **Local fits** (SDCF3P): the cubic (10 coefficients) through P and its 9 nearest
//!    neighbours; if that system is singular or its condition number exceeds
//!    [`MAX_CONDITION_PER_POINT`]·10, the quadratic through P and 5 neighbours (threshold ·6);
//!    then the plane through the 3 nearest neighbours (·3); finally the plane through P and its
//!    nearest neighbour that is level at right angles to the line joining them.
//! 2. **Least-squares plane** (SDLS1P) through the points each fit used.
//! 3. **Primary estimates**: the derivatives at P of every fit whose point set contains P (at
//!    most 25 distinct point sets); if there are fewer than 3, the fits of P's nearest
//!    neighbours are added until there are 6.
//! 4. **Final estimate**: their mean weighted by probability weight
//!    `exp(−½Σ_k (e_k − mean_k)²/var_k)` over the 5 partials, divided by the volatility
//!    `|∇z − ∇z_LS|²·(z_xx² + 2z_xy² + z_yy²)`; estimates of zero volatility, if any, take
//!    precedence (weighted by probability alone).
//!
//! Choices recorded (deviations from the Fortran, each for robustness):
//! * Each fit is computed in coordinates **centred on its point and scaled** by the distance to
//!   its farthest neighbour, and the condition number is the Frobenius one, `‖A‖·‖A⁻¹‖`, of that
//!   matrix. The Fortran fits in raw coordinates (so its choice of fit depended on where the data
//!   sit, e.g. on adding 1000 to every x) and computes its condition number from the already
//!   factorised matrix.
//! * Akima's removal of thin border triangles (SDTRTT) is not done: the triangulation is the
//!   same Delaunay triangulation of the convex hull as for 1978, and extrapolation (when on) uses
//!   the 1978 strips and wedges.

use crate::neighbours::NeighbourIndex;
use crate::samples::Sample;

/// SDCF3P's CNRMX: the largest acceptable condition number per point of a fit's matrix
/// (1.5·10⁴, "selected empirically" by Akima).
pub const MAX_CONDITION_PER_POINT: f64 = 1.5e4;

/// Points used by the cubic fit (P and 9 neighbours).
const CUBIC_POINTS: usize = 10;
/// Points used by the quadratic fit.
const QUADRATIC_POINTS: usize = 6;
/// Most distinct point sets contributing primary estimates (NPEMX).
const MAX_ESTIMATES: usize = 25;
/// Below this many estimates, neighbours' fits are added (NPEAMN) …
const MIN_ESTIMATES: usize = 3;
/// … up to this many (NPEAMX).
const FILL_ESTIMATES: usize = 6;

/// A local polynomial fit around its centre point: `z ≈ z0 + Σ c_k · m_k(ξ, η)` with
/// `ξ = (x − x0)/s`, `η = (y − y0)/s` and the monomials
/// `m = [ξ, ξ², ξ³, η, ξη, ξ²η, η², ξη², η³]` (unused ones have c = 0).
#[derive(Debug, Clone, Copy)]
struct LocalFit {
    x0: f64,
    y0: f64,
    s: f64,
    c: [f64; 9],
    /// The data points the fit used (centre first), sorted for comparing sets.
    set: [u32; CUBIC_POINTS],
    set_len: usize,
    /// Least-squares plane gradient over the fit's points.
    ls_grad: (f64, f64),
}

impl LocalFit {
    /// `[z_x, z_y, z_xx, z_xy, z_yy]` of the fit at (x, y).
    fn partials_at(&self, x: f64, y: f64) -> [f64; 5] {
        let (u, v) = ((x - self.x0) / self.s, (y - self.y0) / self.s);
        let [a10, a20, a30, a01, a11, a21, a02, a12, a03] = self.c;
        let zu = a10 + u * (2.0 * a20 + 3.0 * a30 * u) + v * (a11 + 2.0 * a21 * u + a12 * v);
        let zv = a01 + v * (2.0 * a02 + 3.0 * a03 * v) + u * (a11 + 2.0 * a12 * v + a21 * u);
        let zuu = 2.0 * a20 + 6.0 * a30 * u + 2.0 * a21 * v;
        let zuv = a11 + 2.0 * a21 * u + 2.0 * a12 * v;
        let zvv = 2.0 * a02 + 6.0 * a03 * v + 2.0 * a12 * u;
        let (s, s2) = (self.s, self.s * self.s);
        [zu / s, zv / s, zuu / s2, zuv / s2, zvv / s2]
    }
    fn set(&self) -> &[u32] {
        &self.set[..self.set_len]
    }
}

/// Solves `A·x = b` (n ≤ 10) by Gauss–Jordan elimination with partial pivoting, returning the
/// solution and the Frobenius condition number `‖A‖_F·‖A⁻¹‖_F`; `None` if A is singular.
fn solve_with_condition(a: &[[f64; CUBIC_POINTS]], b: &[f64], n: usize) -> Option<(Vec<f64>, f64)> {
    let mut m: Vec<Vec<f64>> = (0..n).map(|i| a[i][..n].to_vec()).collect();
    let mut inv: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    let norm_a: f64 = m.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    for col in 0..n {
        let piv = (col..n).max_by(|&p, &q| m[p][col].abs().total_cmp(&m[q][col].abs()))?;
        if m[piv][col] == 0.0 {
            return None;
        }
        m.swap(col, piv);
        inv.swap(col, piv);
        let d = m[col][col];
        for j in 0..n {
            m[col][j] /= d;
            inv[col][j] /= d;
        }
        for r in 0..n {
            if r != col && m[r][col] != 0.0 {
                let f = m[r][col];
                for j in 0..n {
                    m[r][j] -= f * m[col][j];
                    inv[r][j] -= f * inv[col][j];
                }
            }
        }
    }
    let norm_inv: f64 = inv.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    let x = (0..n)
        .map(|i| (0..n).map(|j| inv[i][j] * b[j]).sum())
        .collect();
    Some((x, norm_a * norm_inv))
}

/// SDCF3P + SDLS1P for point `p` with neighbours `nb` (nearest first, 9 of them).
fn local_fit(points: &[Sample], p: usize, nb: &[usize]) -> LocalFit {
    let c0 = &points[p];
    let far = nb
        .iter()
        .map(|&q| (points[q].x - c0.x).hypot(points[q].y - c0.y))
        .fold(0.0f64, f64::max);
    let s = if far > 0.0 { far } else { 1.0 };
    let local = |q: usize| {
        (
            (points[q].x - c0.x) / s,
            (points[q].y - c0.y) / s,
            points[q].z - c0.z,
        )
    };
    let mut fit = LocalFit {
        x0: c0.x,
        y0: c0.y,
        s,
        c: [0.0; 9],
        set: [0; CUBIC_POINTS],
        set_len: 0,
        ls_grad: (0.0, 0.0),
    };
    let mut used: Vec<usize> = Vec::new();
    // Cubic, then quadratic: through P and its nearest neighbours.
    for (npts, cubic) in [(CUBIC_POINTS, true), (QUADRATIC_POINTS, false)] {
        if nb.len() + 1 < npts {
            continue;
        }
        let ids: Vec<usize> = std::iter::once(p)
            .chain(nb[..npts - 1].iter().copied())
            .collect();
        let mut a = [[0.0; CUBIC_POINTS]; CUBIC_POINTS];
        let mut b = [0.0; CUBIC_POINTS];
        for (row, &q) in ids.iter().enumerate() {
            let (u, v, z) = local(q);
            a[row][..npts].copy_from_slice(
                &if cubic {
                    [
                        1.0,
                        u,
                        u * u,
                        u * u * u,
                        v,
                        u * v,
                        u * u * v,
                        v * v,
                        u * v * v,
                        v * v * v,
                    ]
                } else {
                    [1.0, u, u * u, v, u * v, v * v, 0.0, 0.0, 0.0, 0.0]
                }[..npts],
            );
            b[row] = z;
        }
        if let Some((x, cond)) = solve_with_condition(&a, &b, npts)
            && cond <= MAX_CONDITION_PER_POINT * npts as f64
        {
            fit.c = if cubic {
                [x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9]]
            } else {
                [x[1], x[2], 0.0, x[3], x[4], 0.0, x[5], 0.0, 0.0]
            };
            used = ids;
            break;
        }
    }
    if used.is_empty() && nb.len() >= 3 {
        // Plane through the three nearest neighbours (P itself is not one of them, as in SDCF3P).
        let mut a = [[0.0; CUBIC_POINTS]; CUBIC_POINTS];
        let mut b = [0.0; CUBIC_POINTS];
        for (row, &q) in nb[..3].iter().enumerate() {
            let (u, v, z) = local(q);
            a[row][..3].copy_from_slice(&[1.0, u, v]);
            b[row] = z;
        }
        if let Some((x, cond)) = solve_with_condition(&a, &b, 3)
            && cond <= MAX_CONDITION_PER_POINT * 3.0
        {
            fit.c = [x[1], 0.0, 0.0, x[2], 0.0, 0.0, 0.0, 0.0, 0.0];
            // SDLS1P then uses P and these 3 neighbours.
            used = std::iter::once(p).chain(nb[..3].iter().copied()).collect();
        }
    }
    if used.is_empty() {
        // Two points: the plane through P and its nearest neighbour, level across their line.
        let q = nb[0];
        let (u, v, z) = local(q);
        let d2 = u * u + v * v;
        fit.c = [u * z / d2, 0.0, 0.0, v * z / d2, 0.0, 0.0, 0.0, 0.0, 0.0];
        used = vec![p, q];
    }
    fit.ls_grad = if used.len() == 2 {
        (fit.c[0] / s, fit.c[3] / s)
    } else {
        let n = used.len() as f64;
        let (mut sx, mut sy, mut sxx, mut sxy, mut syy, mut sz, mut sxz, mut syz) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for &q in &used {
            let (u, v, z) = local(q);
            sx += u;
            sy += v;
            sxx += u * u;
            sxy += u * v;
            syy += v * v;
            sz += z;
            sxz += u * z;
            syz += v * z;
        }
        let (a11, a12, a22) = (n * sxx - sx * sx, n * sxy - sx * sy, n * syy - sy * sy);
        let (b1, b2) = (n * sxz - sx * sz, n * syz - sy * sz);
        let dlt = a11 * a22 - a12 * a12;
        if dlt == 0.0 {
            (0.0, 0.0)
        } else {
            (
                (b1 * a22 - b2 * a12) / dlt / s,
                (b2 * a11 - b1 * a12) / dlt / s,
            )
        }
    };
    let mut set: Vec<u32> = used.iter().map(|&q| q as u32).collect();
    set.sort_unstable();
    fit.set_len = set.len();
    fit.set[..set.len()].copy_from_slice(&set);
    fit
}

/// SDPD3P: the partials `[z_x, z_y, z_xx, z_xy, z_yy]` at every point (`points.len() ≥ 10`).
pub(crate) fn estimate_partials(points: &[Sample], xy: &[(f64, f64)]) -> Vec<[f64; 5]> {
    let n = points.len();
    let index = NeighbourIndex::new(xy);
    let nbrs: Vec<Vec<usize>> = (0..n)
        .map(|p| index.nearest(p, CUBIC_POINTS - 1, |_| true))
        .collect();
    let fits: Vec<LocalFit> = (0..n).map(|p| local_fit(points, p, &nbrs[p])).collect();
    // Which fits contain each point.
    let mut containing: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (f, fit) in fits.iter().enumerate() {
        for &q in fit.set() {
            containing[q as usize].push(f as u32);
        }
    }
    (0..n)
        .map(|p| {
            let mut chosen: Vec<usize> = Vec::new();
            let add = |f: usize, chosen: &mut Vec<usize>| {
                if !chosen.iter().any(|&g| fits[g].set() == fits[f].set()) {
                    chosen.push(f);
                }
            };
            // containing[p] lists fits in increasing index order, as SDPD3P scans them.
            for &f in &containing[p] {
                add(f as usize, &mut chosen);
                if chosen.len() >= MAX_ESTIMATES {
                    break;
                }
            }
            if chosen.len() < MIN_ESTIMATES {
                for &q in &nbrs[p] {
                    add(q, &mut chosen);
                    if chosen.len() >= FILL_ESTIMATES {
                        break;
                    }
                }
            }
            let (x, y) = xy[p];
            let est: Vec<[f64; 5]> = chosen.iter().map(|&f| fits[f].partials_at(x, y)).collect();
            if est.len() == 1 {
                return est[0];
            }
            let m = est.len() as f64;
            let mut mean = [0.0; 5];
            let mut var = [0.0; 5];
            for k in 0..5 {
                mean[k] = est.iter().map(|e| e[k]).sum::<f64>() / m;
                var[k] = (est.iter().map(|e| e[k] * e[k]).sum::<f64>() - m * mean[k] * mean[k])
                    / (m - 1.0);
            }
            let mut finite_sum = [0.0; 5];
            let mut finite_w = 0.0;
            let mut zero_sum = [0.0; 5];
            let mut zero_w = 0.0;
            for (e, &f) in est.iter().zip(&chosen) {
                let alpha: f64 = (0..5)
                    .filter(|&k| var[k] != 0.0)
                    .map(|k| (e[k] - mean[k]).powi(2) / var[k])
                    .sum();
                let pwt = (-alpha / 2.0).exp();
                let (lx, ly) = fits[f].ls_grad;
                let vol = ((e[0] - lx).powi(2) + (e[1] - ly).powi(2))
                    * (e[2] * e[2] + 2.0 * e[3] * e[3] + e[4] * e[4]);
                if vol > 0.0 {
                    let w = pwt / vol;
                    (0..5).for_each(|k| finite_sum[k] += e[k] * w);
                    finite_w += w;
                } else {
                    (0..5).for_each(|k| zero_sum[k] += e[k] * pwt);
                    zero_w += pwt;
                }
            }
            if zero_w > 0.0 {
                zero_sum.map(|v| v / zero_w)
            } else if finite_w > 0.0 {
                finite_sum.map(|v| v / finite_w)
            } else {
                mean
            }
        })
        .collect()
}
