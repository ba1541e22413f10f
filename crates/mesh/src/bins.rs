//! Uniform screen-space bucketing of triangles (`algorithms.md` §7.2 "a uniform screen-space
//! bin grid"): each triangle is listed in every bin its (u, v) bounding box overlaps, in a
//! compressed-row layout. A query visits the bins of a segment's bounding box and reports each
//! overlapping triangle **once** without a visited set: a triangle is reported only from the
//! first bin (lowest column, then row) of the overlap of its bin range with the query's.
//!
//! Each listing carries a copy of its triangle's box and nearest depth in `f32`, rounded
//! **outward** (boxes grow, the depth rounds up), so the walk rejects most far-away or
//! wholly-behind triangles from the bin's own contiguous memory, without loading the
//! triangle's record. The rounding is outward, so a rejected triangle is one the exact `f64`
//! tests of the caller would reject too: the candidates that reach the caller are a subset
//! that contains every triangle passing those exact tests, and the result is unchanged.

/// Bins per triangle aimed at: the bin side is the mean triangle bounding-box side, which keeps
/// a short grid-line segment inside about 2 × 2 bins and a bin at a few triangles; the total
/// bin count is capped at this many times the triangle count so memory stays linear.
const MAX_BINS_PER_TRIANGLE: f64 = 4.0;

/// A closed axis-aligned box `(u_min, v_min, u_max, v_max)`.
pub type Bounds = (f64, f64, f64, f64);

/// The bin grid.
#[derive(Debug, Clone)]
pub struct BinGrid {
    origin: (f64, f64),
    inv_size: (f64, f64),
    cols: usize,
    rows: usize,
    /// `start[b]..start[b+1]` indexes `items` for bin b = row · cols + col.
    start: Vec<u32>,
    /// Per listing: the triangle and its first bin column and row (kept beside it so the
    /// once-only test needs no second lookup).
    items: Vec<Entry>,
}

/// One listing of a triangle in a bin.
#[derive(Debug, Clone, Copy, Default)]
struct Entry {
    triangle: u32,
    first_col: u16,
    first_row: u16,
    /// The triangle's box, rounded outward to `f32` (module docs).
    bounds: [f32; 4],
    /// The triangle's nearest depth, rounded up to `f32` (+∞ when not given).
    nearest: f32,
}

/// The largest `f32` not above `x` (`x` not NaN).
fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x { f.next_down() } else { f }
}

/// The smallest `f32` not below `x` (`x` not NaN).
fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x { f.next_up() } else { f }
}

/// The outward-rounded copy of a box and a nearest depth kept in every listing.
fn rounded(b: &Bounds, nearest: f64) -> ([f32; 4], f32) {
    (
        [f32_down(b.0), f32_down(b.1), f32_up(b.2), f32_up(b.3)],
        f32_up(nearest),
    )
}

impl BinGrid {
    /// Bins over `extent` for triangles with bounding boxes `boxes`.
    pub fn new(extent: Bounds, boxes: &[Bounds]) -> Self {
        Self::with_nearest_depths(extent, boxes, &vec![f64::INFINITY; boxes.len()])
    }

    /// [`Self::new`] with each triangle's nearest depth (largest vertex depth), for
    /// [`Self::for_each_candidate_in_front`]. `nearest` has one entry per box.
    pub fn with_nearest_depths(extent: Bounds, boxes: &[Bounds], nearest: &[f64]) -> Self {
        let (w, h) = (
            (extent.2 - extent.0).max(0.0),
            (extent.3 - extent.1).max(0.0),
        );
        let n = boxes.len().max(1) as f64;
        let mean_side = if boxes.is_empty() {
            1.0
        } else {
            boxes
                .iter()
                .map(|b| 0.5 * ((b.2 - b.0) + (b.3 - b.1)))
                .sum::<f64>()
                / n
        };
        let mut side = if mean_side > 0.0 {
            mean_side
        } else {
            w.max(h).max(1.0)
        };
        // cap the bin count
        let max_bins = (MAX_BINS_PER_TRIANGLE * n).max(1.0);
        if (w / side + 1.0) * (h / side + 1.0) > max_bins {
            side = ((w * h) / max_bins)
                .sqrt()
                .max(w.max(h) / max_bins)
                .max(f64::MIN_POSITIVE);
        }
        let cols = ((w / side).floor() as usize + 1).clamp(1, 1 << 16);
        let rows = ((h / side).floor() as usize + 1).clamp(1, 1 << 16);
        // (at most 2^16 columns and rows: indices 0..=65535 fit the u16 of an Entry)
        let inv_size = (
            if w > 0.0 { cols as f64 / w } else { 0.0 },
            if h > 0.0 { rows as f64 / h } else { 0.0 },
        );
        let mut grid = Self {
            origin: (extent.0, extent.1),
            inv_size,
            cols,
            rows,
            start: vec![0; cols * rows + 1],
            items: Vec::new(),
        };
        let ranges: Vec<_> = boxes.iter().map(|b| grid.range(b)).collect();
        for &(c0, r0, c1, r1) in &ranges {
            for r in r0..=r1 {
                for c in c0..=c1 {
                    grid.start[r * cols + c + 1] += 1;
                }
            }
        }
        for b in 0..cols * rows {
            grid.start[b + 1] += grid.start[b];
        }
        let mut fill = grid.start.clone();
        grid.items = vec![Entry::default(); grid.start[cols * rows] as usize];
        for (t, &(c0, r0, c1, r1)) in ranges.iter().enumerate() {
            // the same rounded copies go into every bin the triangle is listed in
            let (bounds, nearest) = rounded(&boxes[t], nearest[t]);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    let slot = &mut fill[r * cols + c];
                    // cols, rows ≤ 2^16, so bin indices fit u16
                    grid.items[*slot as usize] = Entry {
                        triangle: t as u32,
                        first_col: c0 as u16,
                        first_row: r0 as u16,
                        bounds,
                        nearest,
                    };
                    *slot += 1;
                }
            }
        }
        grid
    }

    /// One bin holding every triangle (all-pairs testing), with each triangle's nearest depth
    /// (as [`Self::with_nearest_depths`]).
    pub fn single_with_nearest_depths(boxes: &[Bounds], nearest: &[f64]) -> Self {
        Self {
            origin: (0.0, 0.0),
            inv_size: (0.0, 0.0),
            cols: 1,
            rows: 1,
            start: vec![0, boxes.len() as u32],
            items: boxes
                .iter()
                .zip(nearest)
                .enumerate()
                .map(|(t, (b, &d))| {
                    let (bounds, nearest) = rounded(b, d);
                    Entry {
                        triangle: t as u32,
                        first_col: 0,
                        first_row: 0,
                        bounds,
                        nearest,
                    }
                })
                .collect(),
        }
    }

    fn cell(&self, value: f64, origin: f64, inv: f64, n: usize) -> usize {
        let k = ((value - origin) * inv).floor();
        if k.is_nan() || k < 0.0 {
            0
        } else {
            (k as usize).min(n - 1)
        }
    }

    /// Inclusive bin range `(c0, r0, c1, r1)` of a box (clamped to the grid).
    fn range(&self, b: &Bounds) -> (usize, usize, usize, usize) {
        (
            self.cell(b.0, self.origin.0, self.inv_size.0, self.cols),
            self.cell(b.1, self.origin.1, self.inv_size.1, self.rows),
            self.cell(b.2, self.origin.0, self.inv_size.0, self.cols),
            self.cell(b.3, self.origin.1, self.inv_size.1, self.rows),
        )
    }

    /// Calls `f(triangle)` once for every triangle listed in a bin overlapped by `query`
    /// whose box may overlap `query` (every triangle whose box does is reported).
    pub fn for_each_candidate(&self, query: &Bounds, f: impl FnMut(u32)) {
        self.for_each_candidate_in_front(query, f64::NEG_INFINITY, f);
    }

    /// [`Self::for_each_candidate`] skipping, too, triangles whose nearest depth is known to be
    /// at most `depth` (wholly at or behind it): every triangle whose box overlaps `query` and
    /// whose nearest depth exceeds `depth` is reported, once.
    pub fn for_each_candidate_in_front(&self, query: &Bounds, depth: f64, mut f: impl FnMut(u32)) {
        let (c0, r0, c1, r1) = self.range(query);
        for r in r0..=r1 {
            for c in c0..=c1 {
                let b = r * self.cols + c;
                for e in &self.items[self.start[b] as usize..self.start[b + 1] as usize] {
                    // outward-rounded copies: a rejection here is an exact rejection
                    let [u0, v0, u1, v1] = e.bounds.map(f64::from);
                    if u0 > query.2
                        || u1 < query.0
                        || v0 > query.3
                        || v1 < query.1
                        || f64::from(e.nearest) <= depth
                    {
                        continue;
                    }
                    if (e.first_col as usize).max(c0) == c && (e.first_row as usize).max(r0) == r {
                        f(e.triangle);
                    }
                }
            }
        }
    }

    /// Number of bins.
    pub fn bin_count(&self) -> usize {
        self.cols * self.rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_f32_copies_round_outward() {
        for x in [
            0.1,
            -0.1,
            1.0 / 3.0,
            -7.3e-12,
            1e300,
            -1e300,
            0.0,
            16_777_217.0,
        ] {
            assert!(
                f64::from(f32_down(x)) <= x && f64::from(f32_up(x)) >= x,
                "{x}"
            );
        }
    }

    #[test]
    fn every_overlapping_box_is_reported_exactly_once() {
        let boxes: Vec<Bounds> = (0..200)
            .map(|k| {
                let u = (k * 37 % 101) as f64 * 0.1;
                let v = (k * 53 % 89) as f64 * 0.1;
                (u, v, u + (k % 7) as f64 * 0.3, v + (k % 5) as f64 * 0.4)
            })
            .collect();
        let grid = BinGrid::new((0.0, 0.0, 13.0, 11.0), &boxes);
        for q in [
            (1.0, 1.0, 2.0, 3.0),
            (0.0, 0.0, 13.0, 11.0),
            (5.5, 5.5, 5.5, 5.5),
        ] {
            let mut seen = vec![0; boxes.len()];
            grid.for_each_candidate(&q, |t| seen[t as usize] += 1);
            for (t, b) in boxes.iter().enumerate() {
                let overlaps = b.0 <= q.2 && q.0 <= b.2 && b.1 <= q.3 && q.1 <= b.3;
                assert!(seen[t] <= 1);
                if overlaps {
                    assert_eq!(seen[t], 1, "box {t} {b:?} vs {q:?}");
                }
            }
        }
    }
}
