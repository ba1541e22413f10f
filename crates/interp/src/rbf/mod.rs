//! Scattered → grid with a **partition of unity of local polyharmonic splines** (`--method
//! rbf`): smooth (C¹; C² in fact), local, and more accurate than Akima on smooth data.
//!
//! `s(x) = Σⱼ wⱼ(x)·sⱼ(x)`, with
//! * **patches** j (centre cⱼ, radius ρⱼ) laid out by [`patches`]: an adaptive split of the
//!   data's bounding box, each patch sized from its k nearest points (k = 30 by default);
//! * **local interpolants** sⱼ ([`local`]): the polyharmonic spline `r⁵` plus a quadratic
//!   polynomial through every data point of the patch (or `r³` plus the quadratic where its
//!   leave-one-out error is smaller, at cliffs), solved stably by QR and Cholesky;
//! * **Shepard weights** `wⱼ = φ(‖x − cⱼ‖/ρⱼ) / Σₖ φ(‖x − cₖ‖/ρₖ)` with Wendland's compactly
//!   supported C² function φ ([`patches::wendland`]) (Wendland 2002, "Fast evaluation of radial
//!   basis functions: methods based on partition of unity"; Cavoretto & De Rossi 2015).
//!
//! Since the weights are C² and sum to one and every sⱼ is C², s is C² and reproduces what every
//! sⱼ reproduces: the data (a point with a non-zero weight in patch j is one of patch j's
//! points) and every polynomial of degree ≤ 2.
//!
//! **Inside the data** means inside the convex hull ([`hull`]), as for Akima: other grid nodes
//! are missing unless [`RbfOptions::extrapolate`] is set. Extrapolated nodes inside the data's
//! bounding box get the same C² blend; beyond it every radius is scaled by
//! `λ(x) = max(1, 1.3·minⱼ ‖x − cⱼ‖/ρⱼ)`, which is 1 wherever the patches reach and makes the
//! weights continuous and positive everywhere, so the extrapolation is continuous (C¹ up to the
//! box and a margin beyond it).
//!
//! **Limiter** ([`RbfOptions::limit`]): each sⱼ is clamped to the range of its patch's data
//! values before blending. The grid then never leaves the local data range (no overshoot at a
//! step); where a clamp acts the surface is only C⁰, and true extrema between taps are cut.
//!
//! A grid node that coincides with a tap takes the tap's value itself. Everything depends on
//! the point set only (the points are sorted first), so shuffled input gives the same bits.

pub mod hull;
pub mod local;
pub mod patches;

use crate::akima::{Evaluation, GridReport};
use crate::error::{Error, Result};
use crate::grid::Grid;
use crate::samples::{DuplicatePolicy, Sample, Samples};
use hull::ConvexHull;
use local::{Degree, Kernel};
use patches::{COVER, Patch, wendland};

pub use patches::DEFAULT_PATCH_POINTS;

/// Options for [`RbfInterpolant`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RbfOptions {
    /// k: the nearest points that size a patch (at least 6, at most 200; default
    /// [`DEFAULT_PATCH_POINTS`]).
    pub patch_points: usize,
    /// Fill grid nodes outside the convex hull of the data instead of leaving them missing.
    pub extrapolate: bool,
    /// Clamp every local interpolant to its patch's data range (module docs).
    pub limit: bool,
    /// What to do with two samples at the same position.
    pub duplicates: DuplicatePolicy,
}

impl Default for RbfOptions {
    fn default() -> Self {
        Self {
            patch_points: DEFAULT_PATCH_POINTS,
            extrapolate: false,
            limit: false,
            duplicates: DuplicatePolicy::Reject,
        }
    }
}

/// Most nearest points a patch may be sized from (the local solves cost k³).
pub const MAX_PATCH_POINTS: usize = 200;

/// Counts of the fallbacks the patches needed (module [`patches`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FallbackCounts {
    /// Patches widened beyond k points for a unisolvent quadratic.
    pub widened: usize,
    /// Patches fitted with one kernel because the other's factorisation failed.
    pub kernel_dropped: usize,
    /// Patches that needed the ridge.
    pub ridge: usize,
    /// Patches that kept `r³` over `r⁵` by the leave-one-out test.
    pub cubic: usize,
    /// Whether every patch uses the degree-1 fallback (data not unisolvent for quadratics).
    pub linear: bool,
}

/// A partition-of-unity polyharmonic interpolant of scattered data (module docs).
#[derive(Debug, Clone)]
pub struct RbfInterpolant {
    points: Vec<Sample>,
    patches: Vec<Patch>,
    hull: ConvexHull,
    bbox: ((f64, f64), (f64, f64)),
    options: RbfOptions,
}

impl RbfInterpolant {
    /// Builds the interpolant: sorts and checks the samples, lays out the patches and solves
    /// each one. Errors: fewer than 3 distinct points, all collinear, duplicates (unless
    /// merged), `patch_points` outside 6..=200.
    pub fn new(samples: &Samples, options: RbfOptions) -> Result<Self> {
        if !(6..=MAX_PATCH_POINTS).contains(&options.patch_points) {
            return Err(Error::InvalidParameter(format!(
                "the patch size must be in 6..={MAX_PATCH_POINTS} points, got {}",
                options.patch_points
            )));
        }
        let points = samples.sorted_unique(options.duplicates)?;
        let n = points.len();
        if n < 3 {
            return Err(Error::TooFewPoints(format!("{n} distinct point(s)")));
        }
        let xy: Vec<(f64, f64)> = points.iter().map(|p| (p.x, p.y)).collect();
        let collinear = || Error::TooFewPoints(format!("all {n} distinct points are collinear"));
        let hull = ConvexHull::of_sorted(&xy).ok_or_else(collinear)?;
        let degree = patches::global_degree(&points).ok_or_else(collinear)?;
        let patches = patches::build(&points, options.patch_points, degree);
        let bbox = crate::samples::bounds(xy.iter().copied());
        Ok(Self {
            points,
            patches,
            hull,
            bbox,
            options,
        })
    }

    /// The data points (sorted by x, then y; duplicates merged if so chosen).
    pub fn points(&self) -> &[Sample] {
        &self.points
    }

    /// The patches: centre, radius, local fit.
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }

    /// The convex hull of the data.
    pub fn hull(&self) -> &ConvexHull {
        &self.hull
    }

    /// How many patches needed which fallback.
    pub fn fallbacks(&self) -> FallbackCounts {
        let mut c = FallbackCounts::default();
        for p in &self.patches {
            c.widened += p.fallback.widened as usize;
            c.kernel_dropped += p.fallback.kernel_dropped as usize;
            c.ridge += p.fallback.ridge as usize;
            c.cubic += (p.fit.kernel == Kernel::Cubic) as usize;
            c.linear |= p.fit.degree == Degree::Linear;
        }
        c
    }

    fn in_box(&self, x: f64, y: f64) -> bool {
        let ((x0, x1), (y0, y1)) = self.bbox;
        x >= x0 && x <= x1 && y >= y0 && y <= y1
    }

    /// The local value of patch `p` at (x, y), clamped when limiting.
    #[inline]
    fn local_value(&self, p: &Patch, x: f64, y: f64) -> f64 {
        let v = p.fit.value(x, y);
        if self.options.limit {
            v.clamp(p.range.0, p.range.1)
        } else {
            v
        }
    }

    /// The blend at (x, y) with every radius scaled by λ (module docs); λ = 1 inside the box.
    fn blend(&self, x: f64, y: f64) -> f64 {
        let lambda = if self.in_box(x, y) {
            1.0
        } else {
            let tau = self
                .patches
                .iter()
                .map(|p| (x - p.cx).hypot(y - p.cy) / p.radius)
                .fold(f64::INFINITY, f64::min);
            (COVER * tau).max(1.0)
        };
        let (mut num, mut den) = (0.0, 0.0);
        for p in &self.patches {
            let (dx, dy) = (x - p.cx, y - p.cy);
            let r = p.radius * lambda;
            let d2 = dx * dx + dy * dy;
            if d2 < r * r {
                let w = wendland(d2.sqrt() / r);
                if w > 0.0 {
                    num += w * self.local_value(p, x, y);
                    den += w;
                }
            }
        }
        num / den
    }

    /// The data value if (x, y) is a data point.
    fn tap_at(&self, x: f64, y: f64) -> Option<f64> {
        let order = |a: f64, b: f64| a.partial_cmp(&b).unwrap_or(std::cmp::Ordering::Less);
        self.points
            .binary_search_by(|p| order(p.x, x).then(order(p.y, y)))
            .ok()
            .map(|k| self.points[k].z)
    }

    /// The interpolant at one point (O(number of patches); use [`Self::grid`] for lattices).
    pub fn evaluate(&self, x: f64, y: f64) -> Evaluation {
        if self.hull.contains(x, y) {
            Evaluation::Inside(self.tap_at(x, y).unwrap_or_else(|| self.blend(x, y)))
        } else if self.options.extrapolate {
            Evaluation::Extrapolated(self.blend(x, y))
        } else {
            Evaluation::Outside
        }
    }

    /// Values on the lattice `xs × ys` (strictly increasing). Each patch adds its weighted
    /// values to the nodes of its disc, row by row; nodes outside the hull are missing unless
    /// extrapolating (then flagged in the report's mask).
    pub fn grid(&self, xs: Vec<f64>, ys: Vec<f64>) -> Result<(Grid, GridReport)> {
        crate::grid::check_increasing("x", &xs)?;
        crate::grid::check_increasing("y", &ys)?;
        let (nx, ny) = (xs.len(), ys.len());
        crate::grid::check_node_count(nx, ny)?;
        let inside = self.hull.lattice_mask(&xs, &ys);
        let mut num = vec![0.0f64; nx * ny];
        let mut den = vec![0.0f64; nx * ny];
        let mut values = vec![0.0f64; nx];
        let mut weights = vec![0.0f64; nx];
        for p in &self.patches {
            let r2 = p.radius * p.radius;
            let j0 = ys.partition_point(|&y| y <= p.cy - p.radius);
            let j1 = ys.partition_point(|&y| y < p.cy + p.radius);
            for j in j0..j1 {
                let dy = ys[j] - p.cy;
                let dy2 = dy * dy;
                if dy2 >= r2 {
                    continue;
                }
                let half = (r2 - dy2).sqrt();
                let i0 = xs.partition_point(|&x| x < p.cx - half).saturating_sub(1);
                let i1 = (xs.partition_point(|&x| x <= p.cx + half) + 1).min(nx);
                let row = &xs[i0..i1];
                let (w, v) = (&mut weights[..row.len()], &mut values[..row.len()]);
                for (wi, &x) in w.iter_mut().zip(row) {
                    let dx = x - p.cx;
                    let d2 = dx * dx + dy2;
                    *wi = if d2 < r2 {
                        wendland(d2.sqrt() / p.radius)
                    } else {
                        0.0
                    };
                }
                p.fit.values_on_row(row, ys[j], v);
                if self.options.limit {
                    v.iter_mut()
                        .for_each(|x| *x = x.clamp(p.range.0, p.range.1));
                }
                let base = j * nx + i0;
                for (k, (&wi, &vi)) in w.iter().zip(v.iter()).enumerate() {
                    if wi > 0.0 {
                        num[base + k] += wi * vi;
                        den[base + k] += wi;
                    }
                }
            }
        }
        let mut z = vec![f64::NAN; nx * ny];
        let mut mask = vec![false; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let k = j * nx + i;
                if inside[k] {
                    z[k] = num[k] / den[k];
                } else if self.options.extrapolate {
                    mask[k] = true;
                    z[k] = if self.in_box(xs[i], ys[j]) && den[k] > 0.0 {
                        num[k] / den[k]
                    } else {
                        self.blend(xs[i], ys[j])
                    };
                }
            }
        }
        // Taps on nodes keep their own values.
        for p in &self.points {
            let order = |a: &f64, b: f64| a.partial_cmp(&b).unwrap_or(std::cmp::Ordering::Less);
            if let (Ok(i), Ok(j)) = (
                xs.binary_search_by(|v| order(v, p.x)),
                ys.binary_search_by(|v| order(v, p.y)),
            ) {
                z[j * nx + i] = p.z;
            }
        }
        let overflowed: Vec<usize> = (0..nx * ny)
            .filter(|&k| (inside[k] || mask[k]) && !z[k].is_finite())
            .collect();
        if let Some(&first) = overflowed.first() {
            return Err(Error::Overflow {
                nodes: overflowed.len(),
                x: xs[first % nx],
                y: ys[first / nx],
            });
        }
        let n_inside = inside.iter().filter(|&&b| b).count();
        let report = GridReport {
            inside: n_inside,
            extrapolated: mask.iter().filter(|&&b| b).count(),
            missing: z.iter().filter(|v| v.is_nan()).count(),
            extrapolated_mask: mask,
            data_points: self.points.len(),
            triangles: 0,
            patches: self.patches.len(),
        };
        Ok((Grid::new(xs, ys, z)?, report))
    }
}

/// RBF gridding in one call: the interpolant of `samples` evaluated on `xs × ys`.
pub fn grid_rbf(
    samples: &Samples,
    xs: Vec<f64>,
    ys: Vec<f64>,
    options: RbfOptions,
) -> Result<(Grid, GridReport)> {
    RbfInterpolant::new(samples, options)?.grid(xs, ys)
}
