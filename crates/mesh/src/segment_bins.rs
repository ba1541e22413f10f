//! A uniform screen-space bin grid of line segments with a **conservative cover**: a segment is
//! listed in every bin its closed extent passes through (not every bin of its bounding box), so
//! a long slanted segment costs bins along its length, not its box's area. A query walks the
//! bins along another segment the same way; two segments that share a point share a bin both
//! visit, so every item touching the query is reported (some more than once: callers dedupe).
//!
//! **Cover.** In bin units (`(u − u₀)·cols/w`), the segment is walked along its major axis one
//! bin column (or row) at a time; in each the minor coordinate's interval over that column is
//! computed from the line equation and both ends are widened by [`BinCover::slack`] bins. The
//! slack bounds the rounding of the bin-unit coordinates and of the interpolation (a few units in
//! the last place of the largest coordinate, in bins, with a floor of 10⁻⁹), so the bins a
//! segment truly passes through are always among those visited: a shared point is in a bin both
//! covers, whatever the rounding.
//!
//! **Size.** Bins are square in view units; the side is the median longer box side of the items
//! (so the many short edges of a thin or graded grid are not crowded by its few long ones),
//! raised until the covers of all items make at most [`MAX_LISTINGS_PER_ITEM`] listings per item
//! and there are at most [`MAX_BINS_PER_ITEM`] bins per item (memory linear in the items), and
//! at most 2¹⁶ a side.

/// Bins per listed segment at most (the side grows to keep the count below this).
pub const MAX_BINS_PER_ITEM: f64 = 4.0;

/// The largest number of bins along either side.
const MAX_BINS_PER_SIDE: usize = 1 << 16;

/// A line segment in the (u, v) plane: its two end points.
pub type PlaneSegment = ([f64; 2], [f64; 2]);

/// The grid geometry: bin units and the slack that makes covers conservative.
#[derive(Debug, Clone, Copy)]
struct BinCover {
    origin: (f64, f64),
    inv: (f64, f64),
    cols: usize,
    rows: usize,
    /// Fraction of a bin by which every computed coordinate may be off (module docs).
    slack: f64,
}

impl BinCover {
    fn new(extent: (f64, f64, f64, f64), mean_side: f64, items: usize) -> Self {
        let (w, h) = (
            (extent.2 - extent.0).max(0.0),
            (extent.3 - extent.1).max(0.0),
        );
        let max_bins = (MAX_BINS_PER_ITEM * items as f64).max(1.0);
        let mut side = if mean_side > 0.0 && mean_side.is_finite() {
            mean_side
        } else {
            w.max(h)
        };
        if side > 0.0 && (w / side + 1.0) * (h / side + 1.0) > max_bins {
            side = ((w * h) / max_bins).sqrt().max(w.max(h) / max_bins);
        }
        let count = |len: f64| {
            if side > 0.0 && len > 0.0 {
                ((len / side).ceil() as usize).clamp(1, MAX_BINS_PER_SIDE)
            } else {
                1
            }
        };
        let (cols, rows) = (count(w), count(h));
        let inv = (
            if w > 0.0 { cols as f64 / w } else { 0.0 },
            if h > 0.0 { rows as f64 / h } else { 0.0 },
        );
        // the largest bin-unit coordinate any computation sees, and its rounding in bins
        let magnitude = [extent.0, extent.1, extent.2, extent.3]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let in_bins = magnitude * inv.0.max(inv.1) + (cols + rows) as f64;
        let slack = (64.0 * f64::EPSILON * in_bins).max(1e-9);
        if slack >= 0.25 {
            // coordinates too large for their spread: one bin, every item in it
            return Self {
                origin: (extent.0, extent.1),
                inv: (0.0, 0.0),
                cols: 1,
                rows: 1,
                slack: 0.0,
            };
        }
        Self {
            origin: (extent.0, extent.1),
            inv,
            cols,
            rows,
            slack,
        }
    }

    /// Position in bin units (NaN and infinities are clamped by the callers' `floor`s).
    fn in_bins(&self, p: [f64; 2]) -> (f64, f64) {
        (
            (p[0] - self.origin.0) * self.inv.0,
            (p[1] - self.origin.1) * self.inv.1,
        )
    }

    /// The bin indices `floor(x ∓ slack)` clamped to `0..n` (for x ≥ 0 the conversion
    /// truncates, which is the floor; anything below 0, or NaN, is bin 0).
    fn span(&self, lo: f64, hi: f64, n: usize) -> (usize, usize) {
        let clamp = |x: f64| {
            if x >= 0.0 { (x as usize).min(n - 1) } else { 0 }
        };
        (clamp(lo - self.slack), clamp(hi + self.slack))
    }

    /// Calls `bin(index)` for every bin the closed segment `a`–`b` may pass through (module
    /// docs), each once.
    fn cover(&self, a: [f64; 2], b: [f64; 2], mut bin: impl FnMut(usize)) {
        let (pa, pb) = (self.in_bins(a), self.in_bins(b));
        // walk along the major axis (x: columns, else rows) so the minor slope is at most 1
        let major_x = (pb.0 - pa.0).abs() >= (pb.1 - pa.1).abs();
        let (p, q, n_major, n_minor) = if major_x {
            (pa, pb, self.cols, self.rows)
        } else {
            ((pa.1, pa.0), (pb.1, pb.0), self.rows, self.cols)
        };
        let (x0, x1) = (p.0.min(q.0), p.0.max(q.0));
        let (y_lo, y_hi) = (p.1.min(q.1), p.1.max(q.1));
        let (c0, c1) = self.span(x0, x1, n_major);
        let (r0, r1) = self.span(y_lo, y_hi, n_minor);
        if c0 == c1 || r0 == r1 {
            // one column or row of bins: the box is the cover
            for c in c0..=c1 {
                for r in r0..=r1 {
                    bin(if major_x {
                        r * self.cols + c
                    } else {
                        c * self.cols + r
                    });
                }
            }
            return;
        }
        let slope = if q.0 != p.0 {
            (q.1 - p.1) / (q.0 - p.0)
        } else {
            0.0
        };
        let at = |x: f64| (p.1 + (x - p.0) * slope).clamp(y_lo, y_hi);
        for c in c0..=c1 {
            // the part of the segment over column c (widened by the slack), then its rows
            let xa = x0.max(c as f64 - self.slack);
            let xb = x1.min((c + 1) as f64 + self.slack);
            let (ya, yb) = if xa <= xb {
                (at(xa), at(xb))
            } else {
                (at(x0), at(x1))
            };
            let (r0, r1) = self.span(ya.min(yb) - self.slack, ya.max(yb) + self.slack, n_minor);
            for r in r0..=r1 {
                bin(if major_x {
                    r * self.cols + c
                } else {
                    c * self.cols + r
                });
            }
        }
    }
}

/// The bin side for `segments`: the median of their longer box sides (a few long segments do not
/// coarsen the bins of many short ones), raised until the listings along the long ones number at
/// most [`MAX_LISTINGS_PER_ITEM`] per segment.
fn bin_side(segments: &[PlaneSegment], listings: f64) -> f64 {
    let mut sides: Vec<f64> = segments
        .iter()
        .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
        .filter(|s| s.is_finite())
        .collect();
    if sides.is_empty() {
        return 0.0;
    }
    let mid = sides.len() / 2;
    let (_, &mut median, _) = sides.select_nth_unstable_by(mid, f64::total_cmp);
    let total: f64 = sides.iter().sum();
    // a segment of longer side s is listed in about s/side + 2 bins along its major axis
    let budget = (listings - 2.0).max(1.0) * sides.len() as f64;
    median.max(total / budget)
}

/// Listings per segment aimed at, at most, by [`SegmentBins::new`] (module docs, "Size").
pub const MAX_LISTINGS_PER_ITEM: f64 = 8.0;

/// Segments listed in the bins their conservative covers pass through (module docs).
#[derive(Debug, Clone)]
pub struct SegmentBins {
    cover: BinCover,
    /// `start[b]..start[b + 1]` indexes `items` for bin b.
    start: Vec<u32>,
    /// Item indices, bin by bin.
    items: Vec<u32>,
}

impl SegmentBins {
    /// Bins over `extent = (u_min, v_min, u_max, v_max)` for `segments`, which must lie inside
    /// it (points outside are clamped to the edge bins, so they are still found, only slower).
    pub fn new(extent: (f64, f64, f64, f64), segments: &[PlaneSegment]) -> Self {
        Self::with_listings(extent, segments, MAX_LISTINGS_PER_ITEM)
    }

    /// [`Self::new`] aiming at most `listings` listings per segment instead of
    /// [`MAX_LISTINGS_PER_ITEM`]: smaller bins (more memory) for queries along short pieces.
    pub fn with_listings(
        extent: (f64, f64, f64, f64),
        segments: &[PlaneSegment],
        listings: f64,
    ) -> Self {
        Self::with_side(extent, segments, bin_side(segments, listings))
    }

    /// Bins whose side is the segments' mean longer box side over `listings` (at most
    /// [`MAX_BINS_PER_ITEM`] bins per segment): about `listings` listings per segment on
    /// average, however the lengths are distributed — fine bins along long segments for
    /// queries along short pieces of them, where the median side of [`Self::with_listings`]
    /// would make bins as large as the long segments when they are the majority.
    pub fn by_mean_length(
        extent: (f64, f64, f64, f64),
        segments: &[PlaneSegment],
        listings: f64,
    ) -> Self {
        let total: f64 = segments
            .iter()
            .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
            .filter(|s| s.is_finite())
            .sum();
        let side = total / (listings.max(1.0) * segments.len().max(1) as f64);
        Self::with_side(extent, segments, side)
    }

    fn with_side(extent: (f64, f64, f64, f64), segments: &[PlaneSegment], side: f64) -> Self {
        let cover = BinCover::new(extent, side, segments.len());
        let bins = cover.cols * cover.rows;
        let mut start = vec![0u32; bins + 1];
        for &(a, b) in segments {
            cover.cover(a, b, |k| start[k + 1] += 1);
        }
        for k in 0..bins {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[bins] as usize];
        for (i, &(a, b)) in segments.iter().enumerate() {
            cover.cover(a, b, |k| {
                items[fill[k] as usize] = i as u32;
                fill[k] += 1;
            });
        }
        Self {
            cover,
            start,
            items,
        }
    }

    /// Calls `f(item)` for every listed segment in a bin the closed segment `a`–`b` may pass
    /// through: every listed segment that touches it is reported at least once.
    pub fn for_each_near(&self, a: [f64; 2], b: [f64; 2], mut f: impl FnMut(u32)) {
        self.cover.cover(a, b, |k| {
            for &item in &self.items[self.start[k] as usize..self.start[k + 1] as usize] {
                f(item);
            }
        });
    }

    /// [`Self::for_each_near`] that leaves a bin at the first item for which `f` returns
    /// `false` (the rest of that bin is skipped, the walk goes on with the next bin): for items
    /// numbered so that, in every bin, those a query wants come first (they are listed in
    /// increasing item order).
    pub fn for_each_near_while(&self, a: [f64; 2], b: [f64; 2], mut f: impl FnMut(u32) -> bool) {
        self.cover.cover(a, b, |k| {
            for &item in &self.items[self.start[k] as usize..self.start[k + 1] as usize] {
                if !f(item) {
                    break;
                }
            }
        });
    }

    /// Number of bins.
    pub fn bin_count(&self) -> usize {
        self.cover.cols * self.cover.rows
    }

    /// Number of listings (a segment counts once per bin it is listed in).
    pub fn listing_count(&self) -> usize {
        self.items.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact closed-segment intersection for the test (robust predicates).
    fn touch(s: &PlaneSegment, t: &PlaneSegment) -> bool {
        use robust::{Coord, orient2d};
        let c = |p: [f64; 2]| Coord { x: p[0], y: p[1] };
        let o = |a, b, p| orient2d(c(a), c(b), c(p));
        let (d1, d2) = (o(s.0, s.1, t.0), o(s.0, s.1, t.1));
        let (d3, d4) = (o(t.0, t.1, s.0), o(t.0, t.1, s.1));
        if d1 == 0.0 && d2 == 0.0 && d3 == 0.0 && d4 == 0.0 {
            let ov = |k: usize| {
                s.0[k].min(s.1[k]) <= t.0[k].max(t.1[k]) && t.0[k].min(t.1[k]) <= s.0[k].max(s.1[k])
            };
            return ov(0) && ov(1);
        }
        d1 * d2 <= 0.0 && d3 * d4 <= 0.0
    }

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn every_touching_segment_is_found() {
        let mut s = 7u64;
        for (scale, offset) in [(1.0, 0.0), (1e-6, 3.0), (1e6, -2e6), (1.0, 1e9)] {
            // long and short segments, some sharing end points, some along bin lines
            let mut segs: Vec<PlaneSegment> = Vec::new();
            for k in 0..300 {
                let a = [
                    offset + scale * lcg(&mut s) * 10.0,
                    offset + scale * lcg(&mut s) * 10.0,
                ];
                let len = if k % 3 == 0 { 8.0 } else { 0.3 };
                let b = [
                    a[0] + scale * (lcg(&mut s) - 0.5) * len,
                    a[1] + scale * (lcg(&mut s) - 0.5) * len,
                ];
                segs.push((a, b));
                if k % 5 == 0 {
                    segs.push((b, [b[0], b[1] + scale * 2.0])); // vertical, shares b
                }
            }
            let lo = segs
                .iter()
                .fold((f64::INFINITY, f64::INFINITY), |m, (a, b)| {
                    (m.0.min(a[0]).min(b[0]), m.1.min(a[1]).min(b[1]))
                });
            let hi = segs
                .iter()
                .fold((f64::NEG_INFINITY, f64::NEG_INFINITY), |m, (a, b)| {
                    (m.0.max(a[0]).max(b[0]), m.1.max(a[1]).max(b[1]))
                });
            let bins = SegmentBins::new((lo.0, lo.1, hi.0, hi.1), &segs);
            assert!(bins.bin_count() > 1 || offset == 1e9);
            for q in &segs {
                let mut seen = vec![false; segs.len()];
                bins.for_each_near(q.0, q.1, |i| seen[i as usize] = true);
                for (i, t) in segs.iter().enumerate() {
                    if touch(q, t) {
                        assert!(
                            seen[i],
                            "{q:?} touches {t:?} (scale {scale}, offset {offset})"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_walk_that_stops_early_sees_each_bins_leading_items() {
        // ten parallel horizontal segments over one row of bins; a query along them stops at
        // item 4 in every bin, so it sees items 0..=4 and nothing after
        let segs: Vec<PlaneSegment> = (0..10)
            .map(|k| ([0.0, 0.01 * f64::from(k)], [1.0, 0.01 * f64::from(k)]))
            .collect();
        let bins = SegmentBins::with_side((0.0, 0.0, 1.0, 0.09), &segs, 0.1);
        assert!(bins.bin_count() >= 10);
        let mut seen = Vec::new();
        bins.for_each_near_while([0.0, 0.0], [1.0, 0.09], |i| {
            seen.push(i);
            i < 4
        });
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen, vec![0, 1, 2, 3, 4]);
        let mut all = Vec::new();
        bins.for_each_near([0.0, 0.0], [1.0, 0.09], |i| all.push(i));
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), 10);
    }

    #[test]
    fn a_long_diagonal_visits_bins_along_it_not_its_box() {
        let segs: Vec<PlaneSegment> = (0..2000)
            .map(|k| {
                let x = f64::from(k) / 2000.0;
                ([x, x], [x + 0.0005, x + 0.0005])
            })
            .collect();
        let bins = SegmentBins::new((0.0, 0.0, 1.01, 1.01), &segs);
        let mut visited = 0;
        bins.cover.cover([0.0, 0.0], [1.01, 1.01], |_| visited += 1);
        let side = bins.cover.cols;
        assert!(side >= 50, "{side}");
        assert!(visited <= 4 * side, "{visited} bins of {}", side * side);
    }
}
