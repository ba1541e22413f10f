//! One patch's local interpolant: a polyharmonic spline plus a polynomial,
//! `s(u) = Σᵢ aᵢ·φ(‖u − uᵢ‖) + Σₖ bₖ·pₖ(u)` with `Σᵢ aᵢ·pₖ(uᵢ) = 0`, in coordinates centred on
//! the patch and scaled by its radius (`u = (x − c)/ρ`, so every point lies in the unit disc).
//!
//! **Solve** (the null-space method; Wendland 2005, *Scattered Data Approximation*, Thm 8.21,
//! and Fasshauer 2007, *Meshfree Approximation Methods with MATLAB*, §6.2): Householder QR of
//! the polynomial matrix `P = Q·[R; 0]`; with `Q = [Q₁ Q₂]`, the kernel part lives in the span
//! of `Q₂` (`Pᵀa = 0`), `a = Q₂γ` with `(Q₂ᵀ·σA·Q₂)·γ = σ·Q₂ᵀf`, where `σA` is positive definite
//! on that span (`σ = −1` for `r⁵`, conditionally positive definite of order 3; `σ = +1` for
//! `r³`, order 2), so a Cholesky factorisation solves it; then `R·b = Q₁ᵀ(f − A·a)`. No
//! indefinite saddle-point matrix is ever factorised.
//!
//! **Leave-one-out error** (Rippa 1999, *Adv. Comput. Math.* 11:193–210): for the interpolant
//! with polynomial part, the error at point i of the fit without point i is `aᵢ / Bᵢᵢ`, with
//! `B = Q₂(Q₂ᵀAQ₂)⁻¹Q₂ᵀ` the kernel block of the inverse of the interpolation matrix; it is
//! computed from the same Cholesky factor.
//!
//! **Unisolvency**: the polynomial block is accepted when every diagonal entry of `R` is at
//! least [`RANK_TOLERANCE`] times its column's norm (points on a line, or on two lines or a
//! circle for the quadratic, fail this). A Cholesky pivot below [`PIVOT_TOLERANCE`] times the
//! largest diagonal entry (taps so close that their kernel rows coincide) fails the kernel;
//! [`fit_patch`](super::patches) then tries the next fallback.

/// A polyharmonic kernel `φ(r) = r^β`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// `r⁵`: conditionally positive definite of order 3 (needs the quadratic part).
    Quintic,
    /// `r³`: conditionally positive definite of order 2 (the linear part suffices).
    Cubic,
}

impl Kernel {
    /// `φ(r)` from `r² ` (one square root).
    #[inline]
    pub fn phi_of_r2(self, r2: f64) -> f64 {
        let r = r2.sqrt();
        match self {
            Kernel::Quintic => r2 * r2 * r,
            Kernel::Cubic => r2 * r,
        }
    }
    /// The sign σ that makes `σ·φ` positive definite on the polynomial null space.
    fn sign(self) -> f64 {
        match self {
            Kernel::Quintic => -1.0,
            Kernel::Cubic => 1.0,
        }
    }
}

/// Smallest accepted `|R_kk| / ‖P column k‖` of the polynomial block (1e-8: the polynomial
/// part's condition stays below about 10⁸).
pub const RANK_TOLERANCE: f64 = 1e-8;

/// Smallest accepted Cholesky pivot relative to the largest diagonal entry of `Q₂ᵀσAQ₂`.
pub const PIVOT_TOLERANCE: f64 = 1e-15;

/// The polynomial part: degree 2 (`1, u, v, u², uv, v²`) or the degree-1 fallback (`1, u, v`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Degree {
    /// Quadratic: 6 terms.
    Quadratic,
    /// Linear: 3 terms.
    Linear,
}

impl Degree {
    /// Number of polynomial terms.
    pub fn terms(self) -> usize {
        match self {
            Degree::Quadratic => 6,
            Degree::Linear => 3,
        }
    }
}

/// The monomials at (u, v), the first `q` of `[1, u, v, u², uv, v²]`.
#[inline]
fn monomials(u: f64, v: f64) -> [f64; 6] {
    [1.0, u, v, u * u, u * v, v * v]
}

/// Householder QR of the `m × q` polynomial matrix (column-major `q` columns of length `m`).
/// Returns the reflectors (each a unit-free vector `v` with `H = I − τ·v·vᵀ`, `v[k] = 1`) and
/// `R` (upper triangle, row-major `q × q`), or `None` when a column is dependent.
struct Householder {
    m: usize,
    q: usize,
    /// Reflector k: entries k..m of `vs[k]` (the rest are zero).
    vs: Vec<Vec<f64>>,
    taus: Vec<f64>,
    r: [[f64; 6]; 6],
}

impl Householder {
    fn new(mut cols: Vec<Vec<f64>>, m: usize) -> Option<Self> {
        let q = cols.len();
        if m < q {
            return None;
        }
        let norms: Vec<f64> = cols
            .iter()
            .map(|c| c.iter().map(|v| v * v).sum::<f64>().sqrt())
            .collect();
        let mut vs = Vec::with_capacity(q);
        let mut taus = Vec::with_capacity(q);
        let mut r = [[0.0f64; 6]; 6];
        for k in 0..q {
            let x = &cols[k];
            let alpha = x[k..].iter().map(|v| v * v).sum::<f64>().sqrt();
            if alpha.is_nan() || alpha <= RANK_TOLERANCE * norms[k] {
                return None;
            }
            let beta = if x[k] > 0.0 { -alpha } else { alpha };
            let mut v = vec![0.0; m];
            v[k] = 1.0;
            let scale = x[k] - beta;
            for i in k + 1..m {
                v[i] = x[i] / scale;
            }
            let tau = (beta - x[k]) / beta;
            // Apply H to the remaining columns.
            for cj in cols.iter_mut().skip(k) {
                let dot: f64 = (k..m).map(|i| v[i] * cj[i]).sum();
                let f = tau * dot;
                for i in k..m {
                    cj[i] -= f * v[i];
                }
            }
            for j in k..q {
                r[k][j] = cols[j][k];
            }
            vs.push(v);
            taus.push(tau);
        }
        Some(Self { m, q, vs, taus, r })
    }

    /// `x ← H_k·x`.
    fn reflect(&self, k: usize, x: &mut [f64]) {
        let v = &self.vs[k];
        let dot: f64 = (k..self.m).map(|i| v[i] * x[i]).sum();
        let f = self.taus[k] * dot;
        for i in k..self.m {
            x[i] -= f * v[i];
        }
    }

    /// `x ← Qᵀx` (apply H₁, then H₂, …).
    fn apply_qt(&self, x: &mut [f64]) {
        (0..self.q).for_each(|k| self.reflect(k, x));
    }

    /// `x ← Qx` (apply H_q, …, H₁).
    fn apply_q(&self, x: &mut [f64]) {
        (0..self.q).rev().for_each(|k| self.reflect(k, x));
    }

    /// `S ← QᵀSQ` for a symmetric `m × m` matrix (row-major), one two-sided reflector at a
    /// time: with `w = τSv`, `z = w − (τ/2)(vᵀw)v`, `HSH = S − vzᵀ − zvᵀ`.
    fn similarity(&self, s: &mut [f64]) {
        let m = self.m;
        let mut w = vec![0.0; m];
        for k in 0..self.q {
            let v = &self.vs[k];
            let tau = self.taus[k];
            for i in 0..m {
                let row = &s[i * m..(i + 1) * m];
                w[i] = tau * (k..m).map(|j| row[j] * v[j]).sum::<f64>();
            }
            let kk = 0.5 * tau * (k..m).map(|i| v[i] * w[i]).sum::<f64>();
            for i in 0..m {
                w[i] -= kk * v[i];
            }
            for i in 0..m {
                let (vi, wi) = (v[i], w[i]);
                let row = &mut s[i * m..(i + 1) * m];
                for j in 0..m {
                    row[j] -= vi * w[j] + wi * v[j];
                }
            }
        }
    }
}

/// The solved local interpolant of one patch.
#[derive(Debug, Clone)]
pub struct LocalFit {
    /// Patch centre.
    pub cx: f64,
    /// Patch centre.
    pub cy: f64,
    /// `1/ρ`: the coordinate scale.
    pub inv_scale: f64,
    /// The kernel used.
    pub kernel: Kernel,
    /// The polynomial degree used.
    pub degree: Degree,
    /// Scaled centres `uᵢ`.
    pub us: Vec<f64>,
    /// Scaled centres `vᵢ`.
    pub vs: Vec<f64>,
    /// Kernel coefficients `aᵢ`.
    pub a: Vec<f64>,
    /// Polynomial coefficients (first `degree.terms()` used).
    pub b: [f64; 6],
}

/// A solved fit and its leave-one-out residuals.
pub struct Solved {
    /// The interpolant.
    pub fit: LocalFit,
    /// `eᵢ`: value at point i minus the value of the fit without point i (Rippa's formula).
    pub loo: Vec<f64>,
}

/// Why a local system could not be solved as asked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitFailure {
    /// The polynomial block is rank-deficient (collinear points, or on a conic for degree 2).
    NotUnisolvent,
    /// A Cholesky pivot vanished (near-coincident points).
    NearSingular,
}

impl LocalFit {
    /// Value at (x, y).
    #[inline]
    pub fn value(&self, x: f64, y: f64) -> f64 {
        let u = (x - self.cx) * self.inv_scale;
        let v = (y - self.cy) * self.inv_scale;
        let mut s = 0.0;
        for i in 0..self.a.len() {
            let (du, dv) = (u - self.us[i], v - self.vs[i]);
            s += self.a[i] * self.kernel.phi_of_r2(du * du + dv * dv);
        }
        s + self.poly(u, v)
    }

    #[inline]
    fn poly(&self, u: f64, v: f64) -> f64 {
        let m = monomials(u, v);
        (0..self.degree.terms()).map(|k| self.b[k] * m[k]).sum()
    }

    /// Values at the nodes `xs` of one grid row `y` (added to nothing: written to `out`),
    /// one kernel term at a time over all nodes, so the inner loop runs over independent nodes.
    pub fn values_on_row(&self, xs: &[f64], y: f64, out: &mut [f64]) {
        let v = (y - self.cy) * self.inv_scale;
        for (o, &x) in out.iter_mut().zip(xs) {
            *o = self.poly((x - self.cx) * self.inv_scale, v);
        }
        for i in 0..self.a.len() {
            let (ai, ui) = (self.a[i], self.us[i]);
            let dv = v - self.vs[i];
            let dv2 = dv * dv;
            let (cx, sc) = (self.cx, self.inv_scale);
            match self.kernel {
                Kernel::Quintic => {
                    for (o, &x) in out.iter_mut().zip(xs) {
                        let du = (x - cx) * sc - ui;
                        let r2 = du * du + dv2;
                        *o += ai * r2 * r2 * r2.sqrt();
                    }
                }
                Kernel::Cubic => {
                    for (o, &x) in out.iter_mut().zip(xs) {
                        let du = (x - cx) * sc - ui;
                        let r2 = du * du + dv2;
                        *o += ai * r2 * r2.sqrt();
                    }
                }
            }
        }
    }
}

/// Solves the interpolation problem for the points `(xs[i], ys[i], fs[i])` of a patch with
/// centre `(cx, cy)` and radius `rho`, with the given kernel and degree; `ridge` (≥ 0, relative to
/// the largest diagonal entry) is added to the reduced kernel matrix when a plain solve failed
/// (then the fit is a smoothing spline that reproduces the data to about that relative size).
#[allow(clippy::too_many_arguments)]
pub fn solve(
    xs: &[f64],
    ys: &[f64],
    fs: &[f64],
    (cx, cy): (f64, f64),
    rho: f64,
    kernel: Kernel,
    degree: Degree,
    ridge: f64,
) -> Result<Solved, FitFailure> {
    let m = xs.len();
    let q = degree.terms();
    let inv_scale = 1.0 / rho;
    let us: Vec<f64> = xs.iter().map(|&x| (x - cx) * inv_scale).collect();
    let vs: Vec<f64> = ys.iter().map(|&y| (y - cy) * inv_scale).collect();
    let cols: Vec<Vec<f64>> = (0..q)
        .map(|k| (0..m).map(|i| monomials(us[i], vs[i])[k]).collect())
        .collect();
    let qr = Householder::new(cols, m).ok_or(FitFailure::NotUnisolvent)?;
    // σ·A, then Qᵀ(σA)Q.
    let sigma = kernel.sign();
    let mut s = vec![0.0; m * m];
    for i in 0..m {
        for j in 0..i {
            let (du, dv) = (us[i] - us[j], vs[i] - vs[j]);
            let e = sigma * kernel.phi_of_r2(du * du + dv * dv);
            s[i * m + j] = e;
            s[j * m + i] = e;
        }
    }
    qr.similarity(&mut s);
    let n2 = m - q;
    // Cholesky of the trailing block G = Q₂ᵀσAQ₂ (row-major lower factor in l).
    let mut l = vec![0.0; n2 * n2];
    let gmax = (0..n2)
        .map(|i| s[(q + i) * m + q + i])
        .fold(0.0f64, f64::max);
    let shift = ridge * gmax;
    for i in 0..n2 {
        for j in 0..=i {
            let mut sum = s[(q + i) * m + q + j];
            if i == j {
                sum += shift;
            }
            for k in 0..j {
                sum -= l[i * n2 + k] * l[j * n2 + k];
            }
            if i == j {
                if sum.is_nan() || sum <= PIVOT_TOLERANCE * gmax {
                    return Err(FitFailure::NearSingular);
                }
                l[i * n2 + i] = sum.sqrt();
            } else {
                l[i * n2 + j] = sum / l[j * n2 + j];
            }
        }
    }
    // Qᵀf.
    let mut qtf = fs.to_vec();
    qr.apply_qt(&mut qtf);
    // γ = σ·G⁻¹·(Q₂ᵀf).
    let mut gamma = qtf[q..].to_vec();
    cholesky_solve(&l, n2, &mut gamma);
    for g in gamma.iter_mut() {
        *g *= sigma;
    }
    // R·b = Q₁ᵀf − σ·(QᵀσAQ)₁₂·γ  (the off-diagonal block of the transformed matrix is Q₁ᵀσAQ₂).
    let mut rhs = [0.0f64; 6];
    for k in 0..q {
        let coupling: f64 = (0..n2).map(|j| s[k * m + q + j] * gamma[j]).sum();
        rhs[k] = qtf[k] - sigma * coupling;
    }
    let mut b = [0.0f64; 6];
    for k in (0..q).rev() {
        let t: f64 = (k + 1..q).map(|j| qr.r[k][j] * b[j]).sum();
        b[k] = (rhs[k] - t) / qr.r[k][k];
    }
    // a = Q·[0; γ].
    let mut a = vec![0.0; m];
    a[q..].copy_from_slice(&gamma);
    qr.apply_q(&mut a);
    // Rippa: Bᵢᵢ = σ·‖L⁻¹·Q₂ᵀeᵢ‖².
    let mut loo = vec![0.0; m];
    let mut col = vec![0.0; m];
    for i in 0..m {
        col.iter_mut().for_each(|c| *c = 0.0);
        col[i] = 1.0;
        qr.apply_qt(&mut col);
        let y = &mut col[q..];
        forward_substitute(&l, n2, y);
        let bii = sigma * y.iter().map(|v| v * v).sum::<f64>();
        loo[i] = if bii != 0.0 { a[i] / bii } else { 0.0 };
    }
    let fit = LocalFit {
        cx,
        cy,
        inv_scale,
        kernel,
        degree,
        us,
        vs,
        a,
        b,
    };
    Ok(Solved { fit, loo })
}

/// `y ← L⁻¹y` for the row-major lower-triangular `n × n` factor `l`.
fn forward_substitute(l: &[f64], n: usize, y: &mut [f64]) {
    for i in 0..n {
        let row = &l[i * n..i * n + i];
        let t: f64 = row.iter().zip(&y[..i]).map(|(a, b)| a * b).sum();
        y[i] = (y[i] - t) / l[i * n + i];
    }
}

/// `y ← (LLᵀ)⁻¹y`.
fn cholesky_solve(l: &[f64], n: usize, y: &mut [f64]) {
    forward_substitute(l, n, y);
    for i in (0..n).rev() {
        let t: f64 = (i + 1..n).map(|k| l[k * n + i] * y[k]).sum();
        y[i] = (y[i] - t) / l[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts() -> (Vec<f64>, Vec<f64>) {
        let mut s = 7u64;
        let mut r = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..25).map(|_| (r(), r())).unzip()
    }

    #[test]
    fn interpolates_and_reproduces_quadratics() {
        let (xs, ys) = pts();
        let q = |x: f64, y: f64| 1.0 - 2.0 * x + 0.5 * y + 3.0 * x * x - x * y + 0.25 * y * y;
        let f: Vec<f64> = xs.iter().zip(&ys).map(|(&x, &y)| q(x, y)).collect();
        for kernel in [Kernel::Quintic, Kernel::Cubic] {
            let s = solve(
                &xs,
                &ys,
                &f,
                (0.5, 0.5),
                0.8,
                kernel,
                Degree::Quadratic,
                0.0,
            )
            .unwrap();
            for i in 0..xs.len() {
                assert!((s.fit.value(xs[i], ys[i]) - f[i]).abs() < 1e-12);
                assert!(s.loo[i].abs() < 1e-12, "a quadratic is predicted exactly");
            }
            assert!(s.fit.a.iter().all(|a| a.abs() < 1e-9));
            assert!((s.fit.value(0.3, 0.9) - q(0.3, 0.9)).abs() < 1e-12);
        }
    }

    #[test]
    fn rippa_matches_refitting_without_the_point() {
        let (xs, ys) = pts();
        let f: Vec<f64> = xs
            .iter()
            .zip(&ys)
            .map(|(&x, &y)| (3.0 * x).sin() * (2.0 * y).cos())
            .collect();
        let s = solve(
            &xs,
            &ys,
            &f,
            (0.5, 0.5),
            0.8,
            Kernel::Quintic,
            Degree::Quadratic,
            0.0,
        )
        .unwrap();
        for i in [0, 7, 24] {
            let keep = |v: &[f64]| -> Vec<f64> {
                v.iter()
                    .enumerate()
                    .filter(|&(k, _)| k != i)
                    .map(|(_, &x)| x)
                    .collect()
            };
            let t = solve(
                &keep(&xs),
                &keep(&ys),
                &keep(&f),
                (0.5, 0.5),
                0.8,
                Kernel::Quintic,
                Degree::Quadratic,
                0.0,
            )
            .unwrap();
            let e = f[i] - t.fit.value(xs[i], ys[i]);
            assert!(
                (e - s.loo[i]).abs() < 1e-9 * (1.0 + e.abs()),
                "{e} {}",
                s.loo[i]
            );
        }
    }

    #[test]
    fn collinear_points_are_not_unisolvent() {
        let xs: Vec<f64> = (0..10).map(|i| i as f64 * 0.1).collect();
        let ys = xs.clone();
        let f = xs.clone();
        for d in [Degree::Quadratic, Degree::Linear] {
            assert_eq!(
                solve(&xs, &ys, &f, (0.5, 0.5), 1.0, Kernel::Cubic, d, 0.0).err(),
                Some(FitFailure::NotUnisolvent)
            );
        }
    }
}
