//! Curvilinear block → regular lattice, by point location in hexahedral cells.
//!
//! A structured curvilinear block has nodes P(i, j, k); cell (i, j, k) is the hexahedron of the
//! eight nodes (i + a, j + b, k + c), a, b, c ∈ {0, 1}, mapped from the unit cube by the
//! trilinear map X(u, v, w) = Σ N_abc(u, v, w) P_abc with N_abc = uᵃ(1−u)¹⁻ᵃ · vᵇ(1−v)¹⁻ᵇ ·
//! wᶜ(1−w)¹⁻ᶜ. For every lattice point p we find a cell whose inverse map X⁻¹(p) lies in the
//! unit cube (Newton's method on X(u, v, w) − p = 0 with the analytic 3×3 Jacobian, from the
//! cell centre) and interpolate the node values with the same weights N_abc.
//!
//! Candidate cells come from a uniform bucket index over the block's bounding box (each cell is
//! listed in every bucket its bounding box touches, about one bucket per cell), so the work is
//! proportional to lattice points × cells per bucket, never cells × points. Before the index,
//! a walk from the cell of the previous point of the row (up to [`WALK_STEPS`] neighbours, in
//! the direction Newton's parametric coordinates point) usually finds the cell in one or two
//! inversions.
//!
//! A point in no cell, or only in blanked cells (a cell is blanked when any of its eight nodes
//! has IBLANK 0), gets the [`Outside`] value: 0 ("empty", no particles) or +∞ ("solid", the
//! report's obstacle marker, Ch. 4). A 2-D block (one node along k) is extruded into one layer
//! of cells around its plane, so the same code does bilinear inversion.

use crate::error::FormatError;
use crate::source::Dims;
use rayon::prelude::*;

/// Newton stops when the parametric update is below this (parametric coordinates are O(1);
/// 1e-12 is ~10⁴ ulps, well above round-off, far below any visible difference).
pub const NEWTON_TOLERANCE: f64 = 1e-12;
/// Newton gives up after this many iterations (distorted but valid cells converge in < 8).
pub const NEWTON_MAX_ITERATIONS: usize = 30;
/// A point is inside a cell when its parametric coordinates are within this of [0, 1]
/// (covers round-off of points on shared faces, so no lattice point falls through a crack).
pub const INSIDE_TOLERANCE: f64 = 1e-9;
/// Parametric coordinates this close to 0 or 1 are snapped to it, so lattice points on nodes
/// take the node value exactly (identity grids resample exactly).
pub const SNAP_TOLERANCE: f64 = 1e-9;
/// Relative padding of cell bounding boxes in the index (round-off at shared faces).
const BOX_PADDING: f64 = 1e-9;
/// The cell index has at most this many buckets per axis.
pub const MAX_BUCKETS_PER_AXIS: usize = 1024;
/// The cell index has at most this many buckets in all (and at most twice the cell count):
/// 2²² buckets are 32 MiB of list starts.
pub const MAX_BUCKETS: usize = 1 << 22;
/// The cell index lists at most this many bucket entries per cell: a cell whose box spans
/// more buckets (a tangled or degenerate grid) makes the index coarser, down to one bucket.
pub const MAX_ENTRIES_PER_CELL: u64 = 8;
/// A resampling is refused before any work when its candidate cell tests (Σ over buckets of
/// lattice points × cells listed) exceed this plus [`WORK_PER_POINT`] per lattice point: a
/// grid whose cells overlap everywhere (scrambled nodes) would otherwise test every cell for
/// every point. 2²⁸ tests take about a minute on one core in the worst case (each a Newton
/// inversion); a valid grid needs a few tests per point.
pub const WORK_LIMIT: u64 = 1 << 28;
/// Candidate tests allowed per lattice point on top of [`WORK_LIMIT`].
pub const WORK_PER_POINT: u64 = 64;
/// The most lattice points a resampling makes (2²⁸: 1 GiB of f32 samples); `--resample` and
/// the default lattice are checked against it before anything is allocated.
pub const MAX_LATTICE_POINTS: usize = 1 << 28;

/// What a lattice point outside the grid, or in a blanked cell, becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Outside {
    /// Density 0 (nothing there).
    #[default]
    Empty,
    /// +∞: an obstacle (a body in the flow).
    Solid,
}

impl Outside {
    /// The density written for such a point.
    pub fn value(self) -> f32 {
        match self {
            Outside::Empty => 0.0,
            Outside::Solid => f32::INFINITY,
        }
    }
}

/// A curvilinear block: node coordinates (i fastest) and optional IBLANK.
#[derive(Debug, Clone, Copy)]
pub struct CurvilinearBlock<'a> {
    /// Nodes along i, j, k.
    pub dims: [usize; 3],
    /// x per node.
    pub x: &'a [f64],
    /// y per node.
    pub y: &'a [f64],
    /// z per node.
    pub z: &'a [f64],
    /// IBLANK per node (0 = blanked).
    pub iblank: Option<&'a [i32]>,
}

/// A regular lattice: point (i, j, k) is at origin + (i, j, k) ∘ spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice {
    /// Points along each axis.
    pub dims: Dims,
    /// Position of point (0, 0, 0).
    pub origin: [f64; 3],
    /// Distance between neighbouring points along each axis.
    pub spacing: [f64; 3],
}

/// The lattice values and where they came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Resampled {
    /// The lattice.
    pub lattice: Lattice,
    /// One value per lattice point, i fastest.
    pub values: Vec<f32>,
    /// Points found in an unblanked cell.
    pub inside: usize,
    /// Points found only in blanked cells.
    pub blanked: usize,
    /// Points in no cell.
    pub outside: usize,
}

impl CurvilinearBlock<'_> {
    fn check(&self) -> Result<usize, FormatError> {
        let [ni, nj, nk] = self.dims;
        let d = Dims::new(ni, nj, nk)?;
        let n = d.len();
        if self.x.len() != n || self.y.len() != n || self.z.len() != n {
            return Err(FormatError::BadDims {
                nx: ni,
                ny: nj,
                nz: nk,
                reason: "coordinate arrays do not have one value per node",
            });
        }
        if self.iblank.is_some_and(|b| b.len() != n) {
            return Err(FormatError::BadDims {
                nx: ni,
                ny: nj,
                nz: nk,
                reason: "IBLANK does not have one value per node",
            });
        }
        if ni < 2 || nj < 2 {
            return Err(FormatError::BadDims {
                nx: ni,
                ny: nj,
                nz: nk,
                reason: "a block needs at least 2 nodes along i and j to have cells",
            });
        }
        Ok(n)
    }

    /// Bounding box (min, max) of the nodes.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for (a, c) in [self.x, self.y, self.z].iter().enumerate() {
            for &v in c.iter() {
                lo[a] = lo[a].min(v);
                hi[a] = hi[a].max(v);
            }
        }
        (lo, hi)
    }
}

/// Bounding box (min, max) of several blocks.
pub fn bounds_of(blocks: &[CurvilinearBlock<'_>]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for b in blocks {
        let (l, h) = b.bounds();
        for a in 0..3 {
            lo[a] = lo[a].min(l[a]);
            hi[a] = hi[a].max(h[a]);
        }
    }
    (lo, hi)
}

/// The lattice over the blocks' bounding box with `n` points per axis (an axis along which
/// the grid is flat gets spacing 1).
pub fn lattice_with(
    blocks: &[CurvilinearBlock<'_>],
    n: [usize; 3],
) -> Result<Lattice, FormatError> {
    let (lo, hi) = bounds_of(blocks);
    check_lattice_size(n)?;
    let dims = Dims::new(n[0], n[1], n[2])?;
    let mut spacing = [1.0; 3];
    for a in 0..3 {
        if !(lo[a].is_finite() && hi[a].is_finite()) {
            return Err(FormatError::BadDims {
                nx: n[0],
                ny: n[1],
                nz: n[2],
                reason: "the grid has non-finite coordinates",
            });
        }
        if n[a] > 1 {
            spacing[a] = (hi[a] - lo[a]) / (n[a] - 1) as f64;
            if spacing[a] == 0.0 {
                spacing[a] = 1.0;
            }
        }
    }
    Ok(Lattice {
        dims,
        origin: lo,
        spacing,
    })
}

/// Refuse a lattice of more than [`MAX_LATTICE_POINTS`] points (or with an axis of 0 points).
pub fn check_lattice_size(n: [usize; 3]) -> Result<(), FormatError> {
    let points = n.iter().try_fold(1usize, |p, &a| p.checked_mul(a));
    match points {
        _ if n.contains(&0) => Err(FormatError::InvalidOption {
            option: "--resample",
            message: format!(
                "{},{},{}: every axis needs at least 1 point",
                n[0], n[1], n[2]
            ),
        }),
        Some(p) if p <= MAX_LATTICE_POINTS => Ok(()),
        _ => Err(FormatError::InvalidOption {
            option: "--resample",
            message: format!(
                "{},{},{} is more than {MAX_LATTICE_POINTS} lattice points (2^28, 1 GiB of samples)",
                n[0], n[1], n[2]
            ),
        }),
    }
}

/// The default lattice: one spacing d on all axes, chosen so that the lattice has about as
/// many points as the blocks have nodes (Π (extentₐ/d + 1) ≈ nodes, solved by bisection); an
/// axis along which the grid is flat gets one point.
pub fn default_lattice(blocks: &[CurvilinearBlock<'_>]) -> Result<Lattice, FormatError> {
    let mut nodes = 0.0;
    for b in blocks {
        nodes += b.check()? as f64;
    }
    let (lo, hi) = bounds_of(blocks);
    let extents: Vec<f64> = (0..3).map(|a| hi[a] - lo[a]).filter(|&e| e > 0.0).collect();
    if extents.is_empty() || extents.iter().any(|e| !e.is_finite()) {
        return lattice_with(blocks, [1, 1, 1]);
    }
    let count = |d: f64| extents.iter().map(|e| e / d + 1.0).product::<f64>();
    let smallest = extents.iter().cloned().fold(f64::INFINITY, f64::min);
    let largest = extents.iter().cloned().fold(0.0, f64::max);
    let (mut small, mut large) = (smallest * 1e-6, largest * 2.0);
    for _ in 0..200 {
        let mid = 0.5 * (small + large);
        if count(mid) > nodes {
            small = mid;
        } else {
            large = mid;
        }
    }
    let d = 0.5 * (small + large);
    let mut n = [1usize; 3];
    for a in 0..3 {
        let e = hi[a] - lo[a];
        if e > 0.0 {
            n[a] = ((e / d).round() as usize + 1).max(2);
        }
    }
    lattice_with(blocks, n)
}

/// Uniform bucket index of cells over a box.
struct CellIndex {
    lo: [f64; 3],
    size: [f64; 3],
    buckets: [usize; 3],
    start: Vec<usize>,
    cells: Vec<u32>,
}

/// The block as hexahedral cells (a 2-D block extruded to one layer).
struct Cells {
    nodes: [usize; 3],
    points: Vec<[f64; 3]>,
    blank: Option<Vec<bool>>,
    /// For an extruded 2-D block: node index → original node.
    two_d: bool,
}

impl Cells {
    fn new(block: &CurvilinearBlock<'_>) -> Self {
        let [ni, nj, nk] = block.dims;
        let n = ni * nj * nk;
        let point = |m: usize| [block.x[m], block.y[m], block.z[m]];
        if nk > 1 {
            let points = (0..n).map(point).collect();
            Self {
                nodes: block.dims,
                points,
                blank: block.iblank.map(|b| b.iter().map(|&v| v == 0).collect()),
                two_d: false,
            }
        } else {
            let (lo, hi) = block.bounds();
            let extent = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
            let half = if extent > 0.0 { 0.5 * extent } else { 0.5 };
            let mut points = Vec::with_capacity(2 * n);
            for dz in [-half, half] {
                points.extend((0..n).map(|m| {
                    let p = point(m);
                    [p[0], p[1], p[2] + dz]
                }));
            }
            Self {
                nodes: [ni, nj, 2],
                points,
                blank: block
                    .iblank
                    .map(|b| b.iter().chain(b.iter()).map(|&v| v == 0).collect()),
                two_d: true,
            }
        }
    }

    fn cell_count(&self) -> usize {
        (self.nodes[0] - 1) * (self.nodes[1] - 1) * (self.nodes[2] - 1)
    }

    /// The node indices of cell `c`, in N_abc order (a fastest).
    fn corners(&self, c: usize) -> [usize; 8] {
        let [ni, nj, _] = self.nodes;
        let (ci, cj, ck) = (
            c % (ni - 1),
            c / (ni - 1) % (nj - 1),
            c / ((ni - 1) * (nj - 1)),
        );
        let base = ci + ni * (cj + nj * ck);
        let (di, dj, dk) = (1, ni, ni * nj);
        [
            base,
            base + di,
            base + dj,
            base + di + dj,
            base + dk,
            base + di + dk,
            base + dj + dk,
            base + di + dj + dk,
        ]
    }

    fn blanked(&self, corners: &[usize; 8]) -> bool {
        self.blank
            .as_ref()
            .is_some_and(|b| corners.iter().any(|&m| b[m]))
    }

    fn bounds(&self, corners: &[usize; 8]) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &m in corners {
            for a in 0..3 {
                lo[a] = lo[a].min(self.points[m][a]);
                hi[a] = hi[a].max(self.points[m][a]);
            }
        }
        (lo, hi)
    }

    /// Node index of the original block for an (extruded) node index.
    fn original(&self, m: usize) -> usize {
        if self.two_d {
            m % (self.nodes[0] * self.nodes[1])
        } else {
            m
        }
    }
}

impl CellIndex {
    fn new(cells: &Cells) -> Self {
        let count = cells.cell_count();
        let (lo, hi) = {
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for p in &cells.points {
                for a in 0..3 {
                    lo[a] = lo[a].min(p[a]);
                    hi[a] = hi[a].max(p[a]);
                }
            }
            (lo, hi)
        };
        let extent: [f64; 3] = std::array::from_fn(|a| {
            let e = hi[a] - lo[a];
            if e.is_finite() && e > 0.0 { e } else { 0.0 }
        });
        let buckets = Self::bucket_counts(extent, count);
        let mut index = Self {
            lo,
            size: [1.0; 3],
            buckets,
            start: Vec::new(),
            cells: Vec::new(),
        };
        index.set_buckets(buckets, extent);
        // Coarsen until the lists hold at most MAX_ENTRIES_PER_CELL entries per cell (a
        // tangled grid, whose cells each span the box, ends at one bucket holding every cell
        // once): the index never holds more than that many entries, whatever the geometry.
        let budget = (count as u64).saturating_mul(MAX_ENTRIES_PER_CELL) + 1;
        while index.buckets.iter().any(|&b| b > 1) && index.entries(cells, count) > budget {
            let halved = index.buckets.map(|b| b.div_ceil(2));
            index.set_buckets(halved, extent);
        }
        let buckets = index.buckets;
        let total = buckets[0] * buckets[1] * buckets[2];
        let mut counts = vec![0usize; total + 1];
        let ranges = |index: &Self, c: usize| {
            let corners = cells.corners(c);
            let (blo, bhi) = cells.bounds(&corners);
            index.range(blo, bhi)
        };
        for c in 0..count {
            let r = ranges(&index, c);
            for k in r[2].0..=r[2].1 {
                for j in r[1].0..=r[1].1 {
                    for i in r[0].0..=r[0].1 {
                        counts[i + buckets[0] * (j + buckets[1] * k) + 1] += 1;
                    }
                }
            }
        }
        for b in 0..total {
            counts[b + 1] += counts[b];
        }
        let mut fill = counts.clone();
        let mut list = vec![0u32; counts[total]];
        for c in 0..count {
            let r = ranges(&index, c);
            for k in r[2].0..=r[2].1 {
                for j in r[1].0..=r[1].1 {
                    for i in r[0].0..=r[0].1 {
                        let b = i + buckets[0] * (j + buckets[1] * k);
                        list[fill[b]] = c as u32;
                        fill[b] += 1;
                    }
                }
            }
        }
        index.start = counts;
        index.cells = list;
        index
    }

    /// About one bucket per cell over the axes along which the grid has extent (a flat axis
    /// gets one bucket), at most [`MAX_BUCKETS_PER_AXIS`] per axis and [`MAX_BUCKETS`] (and
    /// twice the cell count) in all.
    fn bucket_counts(extent: [f64; 3], count: usize) -> [usize; 3] {
        let axes: Vec<usize> = (0..3).filter(|&a| extent[a] > 0.0).collect();
        let mut buckets = [1usize; 3];
        if axes.is_empty() || count == 0 {
            return buckets;
        }
        // the edge of a cube-shaped bucket holding one cell, over the non-flat axes
        let measure: f64 = axes.iter().map(|&a| extent[a]).product();
        let per = (measure / count as f64).powf(1.0 / axes.len() as f64);
        let cap = (2 * count).min(MAX_BUCKETS) as f64;
        let mut want = [1.0f64; 3];
        for &a in &axes {
            let w = extent[a] / per;
            want[a] = if w.is_finite() {
                w.clamp(1.0, MAX_BUCKETS_PER_AXIS as f64)
            } else {
                1.0
            };
        }
        // an axis far longer than the others can ask for more than the cap in all: shrink
        // every axis by the same factor
        let product: f64 = want.iter().product();
        if product > cap {
            let shrink = (cap / product).powf(1.0 / axes.len() as f64);
            for &a in &axes {
                want[a] = (want[a] * shrink).max(1.0);
            }
        }
        for a in 0..3 {
            buckets[a] = (want[a].floor() as usize).max(1);
        }
        buckets
    }

    fn set_buckets(&mut self, buckets: [usize; 3], extent: [f64; 3]) {
        self.buckets = buckets;
        // a flat axis keeps one bucket of size 1 around its single coordinate
        self.size = std::array::from_fn(|a| {
            if extent[a] > 0.0 {
                extent[a] / buckets[a] as f64
            } else {
                1.0
            }
        });
    }

    /// Entries the bucket lists would hold with the current buckets (saturating).
    fn entries(&self, cells: &Cells, count: usize) -> u64 {
        let mut total = 0u64;
        for c in 0..count {
            let corners = cells.corners(c);
            let (blo, bhi) = cells.bounds(&corners);
            let r = self.range(blo, bhi);
            // a cell whose corners are all NaN has an empty box (lo = +∞ > hi = −∞): no bucket
            let n: u64 = r
                .iter()
                .map(|&(a, b)| (b + 1).saturating_sub(a) as u64)
                .product();
            total = total.saturating_add(n);
        }
        total
    }

    /// Candidate tests a lattice would need: Σ over buckets of (lattice points in the bucket ×
    /// cells listed in it), from the per-axis counts of lattice coordinates per bucket.
    fn work(&self, lattice: &Lattice) -> u64 {
        let n = [lattice.dims.nx, lattice.dims.ny, lattice.dims.nz];
        let per_axis: [Vec<u64>; 3] = std::array::from_fn(|a| {
            let mut h = vec![0u64; self.buckets[a]];
            let pad = BOX_PADDING * (self.size[a] * self.buckets[a] as f64);
            let end = self.lo[a] + self.size[a] * self.buckets[a] as f64 + pad;
            for i in 0..n[a] {
                let v = lattice.origin[a] + i as f64 * lattice.spacing[a];
                if v >= self.lo[a] - pad && v <= end {
                    h[self.bucket_of(v, a)] += 1;
                }
            }
            h
        });
        let mut total = 0u64;
        for k in 0..self.buckets[2] {
            for j in 0..self.buckets[1] {
                let pj = per_axis[1][j] * per_axis[2][k];
                if pj == 0 {
                    continue;
                }
                for (i, &pi) in per_axis[0].iter().enumerate() {
                    let b = i + self.buckets[0] * (j + self.buckets[1] * k);
                    let listed = (self.start[b + 1] - self.start[b]) as u64;
                    total = total.saturating_add(listed.saturating_mul(pj * pi));
                }
            }
        }
        total
    }

    fn bucket_of(&self, v: f64, a: usize) -> usize {
        let t = ((v - self.lo[a]) / self.size[a]).floor();
        if t <= 0.0 {
            0
        } else {
            (t as usize).min(self.buckets[a] - 1)
        }
    }

    fn range(&self, lo: [f64; 3], hi: [f64; 3]) -> [(usize, usize); 3] {
        let mut r = [(0, 0); 3];
        for a in 0..3 {
            let pad = BOX_PADDING * (self.size[a] * self.buckets[a] as f64);
            r[a] = (
                self.bucket_of(lo[a] - pad, a),
                self.bucket_of(hi[a] + pad, a),
            );
        }
        r
    }

    fn candidates(&self, p: [f64; 3]) -> &[u32] {
        let mut b = [0; 3];
        for a in 0..3 {
            let pad = BOX_PADDING * (self.size[a] * self.buckets[a] as f64);
            if p[a] < self.lo[a] - pad
                || p[a] > self.lo[a] + self.size[a] * self.buckets[a] as f64 + pad
            {
                return &[];
            }
            b[a] = self.bucket_of(p[a], a);
        }
        let n = b[0] + self.buckets[0] * (b[1] + self.buckets[1] * b[2]);
        &self.cells[self.start[n]..self.start[n + 1]]
    }
}

/// The trilinear weights N_abc(u, v, w), a fastest.
fn weights(t: [f64; 3]) -> [f64; 8] {
    let [u, v, w] = t;
    let (uu, vv, ww) = (1.0 - u, 1.0 - v, 1.0 - w);
    [
        uu * vv * ww,
        u * vv * ww,
        uu * v * ww,
        u * v * ww,
        uu * vv * w,
        u * vv * w,
        uu * v * w,
        u * v * w,
    ]
}

/// Newton's method on X(u, v, w) = p for the trilinear map of the eight corners `q`, from the
/// cell centre: the parametric coordinates (converged, or clearly outside the unit cube after
/// [`FAR_ITERATIONS`] steps, which is all the cell walk needs); `None` for a singular map.
fn newton(q: &[[f64; 3]; 8], p: [f64; 3]) -> Option<[f64; 3]> {
    let mut t = [0.5; 3];
    for iteration in 0..NEWTON_MAX_ITERATIONS {
        let [u, v, w] = t;
        let (uu, vv, ww) = (1.0 - u, 1.0 - v, 1.0 - w);
        let n = weights(t);
        // ∂N/∂u, ∂N/∂v, ∂N/∂w
        let du = [
            -vv * ww,
            vv * ww,
            -v * ww,
            v * ww,
            -vv * w,
            vv * w,
            -v * w,
            v * w,
        ];
        let dv = [
            -uu * ww,
            -u * ww,
            uu * ww,
            u * ww,
            -uu * w,
            -u * w,
            uu * w,
            u * w,
        ];
        let dw = [
            -uu * vv,
            -u * vv,
            -uu * v,
            -u * v,
            uu * vv,
            u * vv,
            uu * v,
            u * v,
        ];
        let mut f = [-p[0], -p[1], -p[2]];
        let mut j = [[0.0; 3]; 3]; // j[row = coordinate][col = parameter]
        for c in 0..8 {
            for a in 0..3 {
                f[a] += n[c] * q[c][a];
                j[a][0] += du[c] * q[c][a];
                j[a][1] += dv[c] * q[c][a];
                j[a][2] += dw[c] * q[c][a];
            }
        }
        let det3 = |m: &[[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let det = det3(&j);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        // Cramer's rule for J Δ = f
        let solve = |col: usize| {
            let mut m = j;
            for a in 0..3 {
                m[a][col] = f[a];
            }
            det3(&m) / det
        };
        let delta = [solve(0), solve(1), solve(2)];
        for a in 0..3 {
            t[a] -= delta[a];
        }
        if t.iter().any(|v| !v.is_finite()) {
            return None;
        }
        if delta.iter().all(|d| d.abs() < NEWTON_TOLERANCE) {
            break;
        }
        if iteration + 1 >= FAR_ITERATIONS && t.iter().any(|&v| !(-FAR..=1.0 + FAR).contains(&v)) {
            break;
        }
    }
    Some(t)
}

/// After this many Newton steps a point whose parametric coordinates are beyond [`FAR`]
/// outside the unit cube is outside the cell (the map is nearly affine at that scale).
pub const FAR_ITERATIONS: usize = 3;
/// How far outside [0, 1] counts as clearly outside (in cell units).
pub const FAR: f64 = 0.5;
/// Cells visited by the walk from the previous point's cell before falling back to the index.
pub const WALK_STEPS: usize = 8;

fn inside(t: [f64; 3]) -> bool {
    t.iter()
        .all(|&v| (-INSIDE_TOLERANCE..=1.0 + INSIDE_TOLERANCE).contains(&v))
}

fn snap(mut t: [f64; 3]) -> [f64; 3] {
    for v in t.iter_mut() {
        if *v < SNAP_TOLERANCE {
            *v = 0.0;
        } else if *v > 1.0 - SNAP_TOLERANCE {
            *v = 1.0;
        }
    }
    t
}

/// Invert the trilinear map of the eight corners `q` at `p` by Newton's method; the parametric
/// coordinates when they lie in the unit cube (within [`INSIDE_TOLERANCE`]), snapped to 0 and 1
/// within [`SNAP_TOLERANCE`].
pub fn invert_trilinear(q: &[[f64; 3]; 8], p: [f64; 3]) -> Option<[f64; 3]> {
    newton(q, p).filter(|&t| inside(t)).map(snap)
}

enum Found {
    Inside(f64),
    Blanked,
    Outside,
}

/// Resample `field` (one value per node of `block`) onto `lattice` (module docs).
pub fn resample(
    block: &CurvilinearBlock<'_>,
    field: &[f64],
    lattice: &Lattice,
    outside: Outside,
) -> Result<Resampled, FormatError> {
    resample_blocks(&[(*block, field)], lattice, outside)
}

/// Resample several blocks (each with its field) onto one lattice: a point takes the value of
/// the first block, in order, with an unblanked cell containing it.
pub fn resample_blocks(
    blocks: &[(CurvilinearBlock<'_>, &[f64])],
    lattice: &Lattice,
    outside: Outside,
) -> Result<Resampled, FormatError> {
    let mut located = Vec::with_capacity(blocks.len());
    for (block, field) in blocks {
        let n = block.check()?;
        if field.len() != n {
            return Err(FormatError::BadDims {
                nx: block.dims[0],
                ny: block.dims[1],
                nz: block.dims[2],
                reason: "the field does not have one value per node",
            });
        }
        if block.dims[0] * block.dims[1] * block.dims[2].saturating_sub(1).max(1)
            > u32::MAX as usize
        {
            return Err(FormatError::BadDims {
                nx: block.dims[0],
                ny: block.dims[1],
                nz: block.dims[2],
                reason: "more than 2³² cells",
            });
        }
        let cells = Cells::new(block);
        let index = CellIndex::new(&cells);
        located.push((cells, index, *field));
    }
    let d = lattice.dims;
    check_lattice_size([d.nx, d.ny, d.nz])?;
    let work = located.iter().fold(0u64, |w, (_, index, _)| {
        w.saturating_add(index.work(lattice))
    });
    let limit = WORK_LIMIT.saturating_add(WORK_PER_POINT.saturating_mul(d.len() as u64));
    if work > limit {
        return Err(FormatError::Tangled { tests: work, limit });
    }
    let plane = d.plane_len();
    let mut values = vec![0.0f32; d.len()];
    let counts: Vec<[usize; 3]> = values
        .par_chunks_mut(plane)
        .enumerate()
        .map(|(k, out)| {
            let mut hints: Vec<Option<u32>> = vec![None; located.len()];
            let mut count = [0usize; 3];
            for (m, o) in out.iter_mut().enumerate() {
                let (i, j) = (m % d.nx, m / d.nx);
                let p = [
                    lattice.origin[0] + i as f64 * lattice.spacing[0],
                    lattice.origin[1] + j as f64 * lattice.spacing[1],
                    lattice.origin[2] + k as f64 * lattice.spacing[2],
                ];
                let mut found = Found::Outside;
                for ((cells, index, field), hint) in located.iter().zip(hints.iter_mut()) {
                    match locate(cells, index, field, p, hint) {
                        Found::Inside(v) => {
                            found = Found::Inside(v);
                            break;
                        }
                        Found::Blanked => found = Found::Blanked,
                        Found::Outside => {}
                    }
                }
                *o = match found {
                    Found::Inside(v) => {
                        count[0] += 1;
                        v as f32
                    }
                    Found::Blanked => {
                        count[1] += 1;
                        outside.value()
                    }
                    Found::Outside => {
                        count[2] += 1;
                        outside.value()
                    }
                };
            }
            count
        })
        .collect();
    let total = counts
        .iter()
        .fold([0; 3], |a, c| [a[0] + c[0], a[1] + c[1], a[2] + c[2]]);
    Ok(Resampled {
        lattice: *lattice,
        values,
        inside: total[0],
        blanked: total[1],
        outside: total[2],
    })
}

/// Where a point lies relative to one cell: inside (blanked?, value) or the parametric
/// coordinates that point the walk on.
enum InCell {
    Inside(bool, f64),
    Away([f64; 3]),
    Unknown,
}

fn in_cell(cells: &Cells, field: &[f64], c: usize, p: [f64; 3], check_box: bool) -> InCell {
    let corners = cells.corners(c);
    if check_box {
        let (lo, hi) = cells.bounds(&corners);
        for a in 0..3 {
            let pad = BOX_PADDING * (hi[a] - lo[a]).abs().max(1.0);
            if p[a] < lo[a] - pad || p[a] > hi[a] + pad {
                return InCell::Unknown;
            }
        }
    }
    let q = corners.map(|m| cells.points[m]);
    let Some(t) = newton(&q, p) else {
        return InCell::Unknown;
    };
    if !inside(t) {
        return InCell::Away(t);
    }
    let w = weights(snap(t));
    let value = corners
        .iter()
        .zip(w)
        .map(|(&m, w)| {
            if w == 0.0 {
                0.0
            } else {
                w * field[cells.original(m)]
            }
        })
        .sum();
    InCell::Inside(cells.blanked(&corners), value)
}

/// The neighbouring cell in the direction the parametric coordinates point, if any.
fn step(cells: &Cells, c: usize, t: [f64; 3]) -> Option<usize> {
    let n = [cells.nodes[0] - 1, cells.nodes[1] - 1, cells.nodes[2] - 1];
    let mut idx = [c % n[0], c / n[0] % n[1], c / (n[0] * n[1])];
    let mut moved = false;
    for a in 0..3 {
        if t[a] < 0.0 && idx[a] > 0 {
            idx[a] -= 1;
            moved = true;
        } else if t[a] > 1.0 && idx[a] + 1 < n[a] {
            idx[a] += 1;
            moved = true;
        }
    }
    moved.then(|| idx[0] + n[0] * (idx[1] + n[1] * idx[2]))
}

/// Locate `p`: walk from the previous point's cell (a few steps towards where Newton points),
/// then, if that fails, every candidate of the bucket index.
fn locate(
    cells: &Cells,
    index: &CellIndex,
    field: &[f64],
    p: [f64; 3],
    hint: &mut Option<u32>,
) -> Found {
    let mut blanked = false;
    if let Some(start) = *hint {
        let mut c = start as usize;
        for _ in 0..WALK_STEPS {
            match in_cell(cells, field, c, p, false) {
                InCell::Inside(false, v) => {
                    *hint = Some(c as u32);
                    return Found::Inside(v);
                }
                InCell::Inside(true, _) => {
                    blanked = true;
                    break;
                }
                InCell::Away(t) => match step(cells, c, t) {
                    Some(next) => c = next,
                    None => break,
                },
                InCell::Unknown => break,
            }
        }
    }
    for &c in index.candidates(p) {
        match in_cell(cells, field, c as usize, p, true) {
            InCell::Inside(false, v) => {
                *hint = Some(c);
                return Found::Inside(v);
            }
            InCell::Inside(true, _) => blanked = true,
            _ => {}
        }
    }
    if blanked {
        Found::Blanked
    } else {
        Found::Outside
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity(n: [usize; 3], h: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut x = Vec::new();
        let mut y = Vec::new();
        let mut z = Vec::new();
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    x.push(i as f64 * h);
                    y.push(j as f64 * h);
                    z.push(k as f64 * h);
                }
            }
        }
        (x, y, z)
    }

    fn scrambled(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as f64 / (1u64 << 31) as f64
        };
        let m = n * n * n;
        let mut c = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..m {
            c.0.push(next());
            c.1.push(next());
            c.2.push(next());
        }
        c
    }

    #[test]
    fn degenerate_grids_get_a_small_index() {
        // all nodes at one point, on a plane, on a line: the flat axes used to get 1024 buckets
        // each (a 1024³ = 2³⁰-bucket index, 8 GiB of list starts)
        let n = [8, 8, 8];
        let m = 512;
        let cases: [(Vec<f64>, Vec<f64>, Vec<f64>); 3] = [
            (vec![1.0; m], vec![1.0; m], vec![1.0; m]),
            (
                (0..m).map(|p| (p % 8) as f64).collect(),
                (0..m).map(|p| (p / 8 % 8) as f64).collect(),
                vec![0.0; m],
            ),
            (
                (0..m).map(|p| p as f64).collect(),
                vec![0.0; m],
                vec![0.0; m],
            ),
        ];
        for (x, y, z) in &cases {
            let block = CurvilinearBlock {
                dims: n,
                x,
                y,
                z,
                iblank: None,
            };
            let cells = Cells::new(&block);
            let index = CellIndex::new(&cells);
            let buckets: usize = index.buckets.iter().product();
            assert!(buckets <= 2 * cells.cell_count(), "{:?}", index.buckets);
            assert!(
                index.cells.len() as u64 <= MAX_ENTRIES_PER_CELL * cells.cell_count() as u64 + 1
            );
            let field = vec![1.0; m];
            let lattice = default_lattice(&[block]).unwrap();
            resample(&block, &field, &lattice, Outside::Empty).unwrap();
        }
    }

    #[test]
    fn a_tangled_grid_is_refused_before_the_work() {
        // scrambled nodes: every cell's box spans the grid, so every cell is a candidate of
        // every lattice point (40³ points × 59 319 cells)
        let (x, y, z) = scrambled(40);
        let block = CurvilinearBlock {
            dims: [40, 40, 40],
            x: &x,
            y: &y,
            z: &z,
            iblank: None,
        };
        let cells = Cells::new(&block);
        let index = CellIndex::new(&cells);
        assert!(index.cells.len() as u64 <= MAX_ENTRIES_PER_CELL * cells.cell_count() as u64 + 1);
        let field = vec![1.0; x.len()];
        let lattice = default_lattice(&[block]).unwrap();
        let start = std::time::Instant::now();
        let e = resample(&block, &field, &lattice, Outside::Empty).unwrap_err();
        assert!(matches!(e, FormatError::Tangled { .. }), "{e}");
        assert!(start.elapsed().as_secs() < 10);
        // a small lattice over the same grid is still done
        let small = lattice_with(&[block], [4, 4, 4]).unwrap();
        resample(&block, &field, &small, Outside::Empty).unwrap();
    }

    #[test]
    fn nan_nodes_list_their_cells_nowhere() {
        // fuzz find (plot3d_resample): a cell whose eight corners are NaN has the box
        // lo = +∞, hi = −∞, and counting its buckets subtracted with overflow
        let m = 27;
        let mut x: Vec<f64> = (0..m).map(|p| (p % 3) as f64).collect();
        let mut y: Vec<f64> = (0..m).map(|p| (p / 3 % 3) as f64).collect();
        let mut z: Vec<f64> = (0..m).map(|p| (p / 9) as f64).collect();
        for p in [0, 1, 3, 4, 9, 10, 12, 13] {
            x[p] = f64::NAN;
            y[p] = f64::NAN;
            z[p] = f64::NAN;
        }
        let block = CurvilinearBlock {
            dims: [3, 3, 3],
            x: &x,
            y: &y,
            z: &z,
            iblank: None,
        };
        let field = vec![1.0; m];
        let lattice = lattice_with(&[block], [3, 3, 3]).unwrap();
        let r = resample(&block, &field, &lattice, Outside::Empty).unwrap();
        assert_eq!(r.values.len(), 27);
    }

    #[test]
    fn lattice_sizes_are_checked_before_allocating() {
        let (x, y, z) = identity([3, 3, 3], 1.0);
        let block = CurvilinearBlock {
            dims: [3, 3, 3],
            x: &x,
            y: &y,
            z: &z,
            iblank: None,
        };
        for n in [
            [100_000, 100_000, 100_000],
            [1 << 29, 1, 1],
            [usize::MAX, 2, 2],
            [0, 4, 4],
        ] {
            let e = lattice_with(&[block], n).unwrap_err().to_string();
            assert!(e.contains("--resample"), "{e}");
        }
        assert!(lattice_with(&[block], [512, 512, 512]).is_ok());
    }

    #[test]
    fn identity_grid_resamples_exactly_with_the_default_lattice() {
        let n = [7, 5, 4];
        let (x, y, z) = identity(n, 0.25);
        let field: Vec<f64> = (0..x.len()).map(|m| (m as f64 * 0.37).sin()).collect();
        let b = CurvilinearBlock {
            dims: n,
            x: &x,
            y: &y,
            z: &z,
            iblank: None,
        };
        let l = default_lattice(&[b]).unwrap();
        assert_eq!(l.dims.tuple(), (7, 5, 4));
        let r = resample(&b, &field, &l, Outside::Empty).unwrap();
        let expect: Vec<f32> = field.iter().map(|&v| v as f32).collect();
        assert_eq!(r.values, expect);
        assert_eq!((r.inside, r.blanked, r.outside), (140, 0, 0));
    }

    #[test]
    fn newton_inverts_a_bent_cell() {
        let mut q = [[0.0; 3]; 8];
        for (c, corner) in q.iter_mut().enumerate() {
            let (a, b, d) = ((c & 1) as f64, ((c >> 1) & 1) as f64, ((c >> 2) & 1) as f64);
            *corner = [a + 0.3 * b * d, b + 0.2 * a * a, d + 0.1 * a * b];
        }
        let t = [0.3, 0.6, 0.8];
        let w = weights(t);
        let mut p = [0.0; 3];
        for c in 0..8 {
            for a in 0..3 {
                p[a] += w[c] * q[c][a];
            }
        }
        let got = invert_trilinear(&q, p).unwrap();
        for a in 0..3 {
            assert!((got[a] - t[a]).abs() < 1e-10, "{got:?}");
        }
        assert!(invert_trilinear(&q, [5.0, 5.0, 5.0]).is_none());
    }

    #[test]
    fn blanked_cells_and_outside_points_take_the_outside_value() {
        let n = [3, 3, 3];
        let (x, y, z) = identity(n, 1.0);
        let mut ib = vec![1; 27];
        ib[0] = 0; // blanks cell (0,0,0) only
        let field = vec![2.0; 27];
        let b = CurvilinearBlock {
            dims: n,
            x: &x,
            y: &y,
            z: &z,
            iblank: Some(&ib),
        };
        let l = Lattice {
            dims: Dims::new(5, 1, 1).unwrap(),
            origin: [0.25, 0.25, 0.25],
            spacing: [0.5, 1.0, 1.0],
        };
        // x = 0.25 (blanked cell), 0.75 (blanked), 1.25, 1.75 (inside), 2.25 (outside)
        let r = resample(&b, &field, &l, Outside::Solid).unwrap();
        assert_eq!(
            r.values,
            vec![f32::INFINITY, f32::INFINITY, 2.0, 2.0, f32::INFINITY]
        );
        assert_eq!((r.inside, r.blanked, r.outside), (2, 2, 1));
    }

    #[test]
    fn two_d_blocks_resample_bilinearly() {
        let (x, y, z) = identity([4, 3, 1], 1.0);
        let field: Vec<f64> = x
            .iter()
            .zip(&y)
            .map(|(a, b)| 2.0 * a + 3.0 * b + a * b)
            .collect();
        let b = CurvilinearBlock {
            dims: [4, 3, 1],
            x: &x,
            y: &y,
            z: &z,
            iblank: None,
        };
        let l = lattice_with(&[b], [7, 5, 1]).unwrap();
        let r = resample(&b, &field, &l, Outside::Empty).unwrap();
        for j in 0..5 {
            for i in 0..7 {
                let (px, py) = (i as f64 * 0.5, j as f64 * 0.5);
                let want = 2.0 * px + 3.0 * py + px * py;
                assert!((r.values[i + 7 * j] as f64 - want).abs() < 1e-5);
            }
        }
    }

    /// A grid mapped by `map` from the unit cube with n nodes per axis, and the field f at its
    /// nodes.
    fn mapped(n: usize, map: impl Fn(f64, f64, f64) -> [f64; 3]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let h = 1.0 / (n - 1) as f64;
        let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let p = map(i as f64 * h, j as f64 * h, k as f64 * h);
                    x.push(p[0]);
                    y.push(p[1]);
                    z.push(p[2]);
                }
            }
        }
        (x, y, z)
    }

    fn analytic(p: [f64; 3]) -> f64 {
        (1.3 * p[0]).sin() + p[1] * p[1] + 0.5 * p[2]
    }

    /// Largest |resampled − analytic| over the lattice points found inside.
    fn max_error(n: usize, map: impl Fn(f64, f64, f64) -> [f64; 3]) -> f64 {
        let (x, y, z) = mapped(n, map);
        let f: Vec<f64> = (0..x.len()).map(|m| analytic([x[m], y[m], z[m]])).collect();
        let b = CurvilinearBlock {
            dims: [n, n, n],
            x: &x,
            y: &y,
            z: &z,
            iblank: None,
        };
        let l = lattice_with(&[b], [25, 25, 25]).unwrap();
        let r = resample(&b, &f, &l, Outside::Solid).unwrap();
        assert!(r.inside > 1000, "{} inside", r.inside);
        let d = l.dims;
        let mut worst: f64 = 0.0;
        for (m, &v) in r.values.iter().enumerate() {
            if v.is_infinite() {
                continue;
            }
            let p = [
                l.origin[0] + (m % d.nx) as f64 * l.spacing[0],
                l.origin[1] + (m / d.nx % d.ny) as f64 * l.spacing[1],
                l.origin[2] + (m / d.plane_len()) as f64 * l.spacing[2],
            ];
            worst = worst.max((v as f64 - analytic(p)).abs());
        }
        worst
    }

    /// Resampling error bound on distorted grids: trilinear interpolation in parametric space
    /// is second order, |error| ≤ C·h² with C from the field's and the map's second
    /// derivatives; for these fields and maps C·h² < 5·h² (h = 1/(n−1) in parametric units),
    /// and halving h cuts the error by about 4.
    #[test]
    fn analytic_field_on_sheared_and_bent_grids_is_within_the_stated_bound() {
        let sheared = |u: f64, v: f64, w: f64| [u + 0.4 * v + 0.2 * w, v + 0.3 * w, w];
        let bent = |u: f64, v: f64, w: f64| {
            [
                u + 0.2 * v,
                v + 0.15 * (std::f64::consts::PI * u).sin(),
                w * (1.0 + 0.3 * u),
            ]
        };
        for (name, map) in [
            ("sheared", &sheared as &dyn Fn(f64, f64, f64) -> [f64; 3]),
            ("bent", &bent),
        ] {
            let coarse = max_error(11, map);
            let fine = max_error(21, map);
            let bound = |n: usize| 5.0 / ((n - 1) * (n - 1)) as f64;
            assert!(coarse < bound(11), "{name}: {coarse} ≥ {}", bound(11));
            assert!(fine < bound(21), "{name}: {fine} ≥ {}", bound(21));
            assert!(
                coarse / fine > 3.0,
                "{name}: not second order: {coarse} / {fine}"
            );
        }
    }
}
