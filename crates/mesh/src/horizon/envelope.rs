//! The upper and lower screen envelopes of the cells in front, kept exactly as pieces of the
//! cells' edges in buckets of u, under a segment tree of bounds (the horizon's module docs,
//! "Envelopes" and "Segment tree").
//!
//! Not split: the exact merge, the tree's upkeep (bounds, lazy overwrites) and the queries
//! all walk the same piece lists, and their rounding allowances are argued together.

use super::Status;
use super::summary::Summary;

/// Rounding bound of one interpolated coordinate, in units of the coordinates' magnitude and
/// of (1 + |slope|).
const ROUNDING: f64 = 16.0 * f64::EPSILON;

/// A straight edge of a cell in front, left to right on the screen.
#[derive(Debug, Clone, Copy)]
pub(super) struct Line {
    pu: f64,
    pv: f64,
    qu: f64,
    qv: f64,
    slope: f64,
    /// Rounding bound of [`Line::at`].
    err: f64,
}

impl Line {
    /// v at u (the end values exactly at and beyond the ends).
    fn at(&self, u: f64) -> f64 {
        if u <= self.pu {
            self.pv
        } else if u >= self.qu {
            self.qv
        } else {
            self.pv + (u - self.pu) * self.slope
        }
    }
}

/// No edge: the envelope is undefined there (nothing in front at that u).
const GAP: u32 = u32::MAX;

/// One envelope (the upper one of s·v, s = ±1) as exact pieces of the edges, bucket by bucket.
struct Envelope {
    sign: f64,
    /// Per bucket, the pieces: (start u, edge or [`GAP`]), starting at the bucket's left edge.
    pieces: Vec<Vec<(f64, u32)>>,
    /// Per bucket, a lower bound of the envelope over the whole bucket (−∞ with a gap).
    min: Vec<f64>,
    /// Per bucket, an upper bound of the envelope over the whole bucket (−∞: all gap).
    max: Vec<f64>,
    /// A spare piece list (reused while rebuilding).
    spare: Vec<(f64, u32)>,
    /// The bounds of the segment tree over the buckets (node 1 the root, node `count + b`
    /// bucket b; [`Summary`]).
    tree: Vec<Summary>,
    /// Per tree node, the line the envelope equals over the node's whole range when that is
    /// not yet written into the buckets below it ([`GAP`]: none; lazy, pushed down on the way
    /// to a bucket).
    overwritten: Vec<u32>,
}

/// The buckets' u geometry, shared by both envelopes.
#[derive(Debug, Clone, Copy)]
struct Buckets {
    u0: f64,
    width: f64,
    count: usize,
    /// Rounding bound of one chord interpolation or difference ([`Envelopes::rounding`]).
    slack: f64,
}

impl Buckets {
    /// The left edge of bucket b (b = count: the right edge of the last).
    fn edge(&self, b: usize) -> f64 {
        self.u0 + b as f64 * self.width
    }

    /// The part of line `l` in bucket b, if any.
    fn clip(&self, l: &Line, b: usize) -> Option<Clip> {
        let (cl, cr) = (l.pu.max(self.edge(b)), l.qu.min(self.edge(b + 1)));
        if cl > cr {
            return None;
        }
        let (vl, vr) = (l.at(cl), l.at(cr));
        Some(Clip {
            u0: cl,
            u1: cr,
            v_lo: (vl.min(vr) - l.err).max(l.pv.min(l.qv)),
            v_hi: (vl.max(vr) + l.err).min(l.pv.max(l.qv)),
        })
    }
}

/// The upper and lower envelopes of the cells added so far (module docs, "Envelopes").
pub(super) struct Envelopes {
    u0: f64,
    width: f64,
    count: usize,
    geometry: Buckets,
    /// Rounding bound of an interpolated v, per unit of (1 + |slope|).
    rounding: f64,
    lines: Vec<Line>,
    upper: Envelope,
    lower: Envelope,
}

/// A piece of a straight line clipped to one bucket: its u range and v bounds, widened by
/// their rounding and kept within the line's own v range.
pub(super) struct Clip {
    pub(super) u0: f64,
    pub(super) u1: f64,
    pub(super) v_lo: f64,
    pub(super) v_hi: f64,
}

impl Envelope {
    fn new(sign: f64, edges: impl Iterator<Item = f64>) -> Self {
        let pieces: Vec<Vec<(f64, u32)>> = edges.map(|l| vec![(l, GAP)]).collect();
        let n = pieces.len();
        Self {
            sign,
            pieces,
            min: vec![f64::NEG_INFINITY; n],
            max: vec![f64::NEG_INFINITY; n],
            spare: Vec::new(),
            tree: vec![Summary::EMPTY; 2 * n],
            overwritten: vec![GAP; 2 * n],
        }
    }

    /// Makes line `id` the whole envelope over tree node n (buckets `lo..hi`): what merging
    /// it gives when it lies above the envelope throughout ([`Envelope::insert`] leaves the
    /// one piece `(bucket's left edge, id)` in each bucket).
    fn overwrite(
        &mut self,
        lines: &[Line],
        g: &Buckets,
        (n, lo, hi): (usize, usize, usize),
        id: u32,
    ) {
        if hi - lo == 1 {
            let list = &mut self.pieces[lo];
            list.clear();
            list.push((g.edge(lo), id));
            self.refresh(lines, lo, g.edge(hi));
            self.summarise_leaf(lines, g, lo);
            return;
        }
        let l = &lines[id as usize];
        let (vl, vr) = (self.sign * l.at(g.edge(lo)), self.sign * l.at(g.edge(hi)));
        let e = l.err + 2.0 * g.slack;
        self.overwritten[n] = id;
        self.tree[n] = Summary {
            cl: vl,
            cr: vr,
            vl: Some(vl),
            vr: Some(vr),
            lo: -e,
            hi: e,
            any: true,
            full: true,
        };
    }

    /// Writes a pending overwrite of node n into its two children.
    fn push_down(&mut self, lines: &[Line], g: &Buckets, (n, lo, hi): (usize, usize, usize)) {
        let id = self.overwritten[n];
        if id == GAP || hi - lo == 1 {
            return;
        }
        self.overwritten[n] = GAP;
        let mid = (lo + hi) / 2;
        self.overwrite(lines, g, (2 * n, lo, mid), id);
        self.overwrite(lines, g, (2 * n + 1, mid, hi), id);
    }

    /// Writes every pending overwrite above bucket b into it.
    fn materialise(&mut self, lines: &[Line], g: &Buckets, b: usize) {
        let (mut n, mut lo, mut hi) = (1, 0, g.count);
        while hi - lo > 1 {
            self.push_down(lines, g, (n, lo, hi));
            let mid = (lo + hi) / 2;
            (n, lo, hi) = if b < mid {
                (2 * n, lo, mid)
            } else {
                (2 * n + 1, mid, hi)
            };
        }
    }

    /// Recomputes the tree's leaf of bucket b from its pieces.
    fn summarise_leaf(&mut self, lines: &[Line], g: &Buckets, b: usize) {
        let (a, right) = (g.edge(b), g.edge(b + 1));
        let list = &self.pieces[b];
        let value = |piece: u32, u: f64| (piece != GAP).then(|| self.value(lines, piece, u));
        let mut leaf = Summary {
            vl: list.first().and_then(|&(_, p)| value(p, a)),
            vr: list.last().and_then(|&(_, p)| value(p, right)),
            full: true,
            ..Summary::EMPTY
        }
        .with_chord();
        for (k, &(start, piece)) in list.iter().enumerate() {
            if piece == GAP {
                leaf.full = false;
                continue;
            }
            leaf.any = true;
            let end = list.get(k + 1).map_or(right, |p| p.0);
            let err = lines[piece as usize].err + g.slack;
            for u in [start, end] {
                let d = self.value(lines, piece, u) - leaf.chord(a, right, u);
                leaf.lo = leaf.lo.min(d - err);
                leaf.hi = leaf.hi.max(d + err);
            }
        }
        leaf.full &= leaf.any;
        self.tree[g.count + b] = leaf;
    }

    /// Recomputes tree node n, over buckets `lo..hi`, from its two children.
    fn summarise_node(&mut self, g: &Buckets, n: usize, lo: usize, hi: usize) {
        let mid = (lo + hi) / 2;
        let (l, r) = (self.tree[2 * n], self.tree[2 * n + 1]);
        let (a, m, b) = (g.edge(lo), g.edge(mid), g.edge(hi));
        let mut node = Summary {
            vl: l.vl,
            vr: r.vr,
            any: l.any || r.any,
            full: l.full && r.full,
            ..Summary::EMPTY
        }
        .with_chord();
        for (child, ca, cb) in [(l, a, m), (r, m, b)] {
            if !child.any {
                continue;
            }
            // the child's chord minus this one's is linear: extremes at the child's ends
            let dl = child.cl - node.chord(a, b, ca);
            let dr = child.cr - node.chord(a, b, cb);
            node.lo = node.lo.min(child.lo + dl.min(dr) - g.slack);
            node.hi = node.hi.max(child.hi + dl.max(dr) + g.slack);
        }
        self.tree[n] = node;
    }

    /// Merges line `id` (`l`) into the buckets `lo..hi` under tree node n, skipping every node
    /// the line stays below by more than `margin`; whether anything changed.
    #[allow(clippy::too_many_arguments)]
    fn insert_tree(
        &mut self,
        lines: &[Line],
        g: &Buckets,
        (n, lo, hi): (usize, usize, usize),
        l: &Line,
        id: u32,
        margin: f64,
        clip: &dyn Fn(usize) -> Option<Clip>,
    ) -> bool {
        let (a, b) = (g.edge(lo), g.edge(hi));
        if l.qu.min(b) <= l.pu.max(a) {
            return false;
        }
        if hi - lo == 1 {
            let Some(c) = clip(lo) else {
                return false;
            };
            let reach = if self.sign > 0.0 { c.v_hi } else { -c.v_lo };
            if c.u1 <= c.u0 || reach < self.min[lo] {
                return false;
            }
            if self.insert(lines, lo, id, c.u0, c.u1, b) {
                self.summarise_leaf(lines, g, lo);
                return true;
            }
            return false;
        }
        if l.pu <= a && b <= l.qu {
            let s = self.sign;
            let (sa, sb) = (s * l.at(a), s * l.at(b));
            if self.tree[n].below(sa, sb, margin) {
                return false;
            }
            if self.tree[n].above(sa, sb, margin) {
                self.overwrite(lines, g, (n, lo, hi), id);
                return true;
            }
        }
        self.push_down(lines, g, (n, lo, hi));
        let mid = (lo + hi) / 2;
        let left = self.insert_tree(lines, g, (2 * n, lo, mid), l, id, margin, clip);
        let right = self.insert_tree(lines, g, (2 * n + 1, mid, hi), l, id, margin, clip);
        if left || right {
            self.summarise_node(g, n, lo, hi);
        }
        left || right
    }

    /// s·v of line `id` at u.
    fn value(&self, lines: &[Line], id: u32, u: f64) -> f64 {
        self.sign * lines[id as usize].at(u)
    }

    /// Merges line `id` over `[cl, cr]` into bucket b, whose right edge is `right`.
    fn insert(&mut self, lines: &[Line], b: usize, id: u32, cl: f64, cr: f64, right: f64) -> bool {
        // most edges behind the front change nothing: look before rebuilding
        let list = &self.pieces[b];
        let changes = list.iter().enumerate().any(|(k, &(start, piece))| {
            let end = list.get(k + 1).map_or(right, |p| p.0);
            let (os, oe) = (start.max(cl), end.min(cr));
            os < oe
                && (piece == GAP
                    || self.value(lines, id, os) > self.value(lines, piece, os)
                    || self.value(lines, id, oe) > self.value(lines, piece, oe))
        });
        if !changes {
            return false;
        }
        let old = std::mem::take(&mut self.pieces[b]);
        let mut out = std::mem::take(&mut self.spare);
        out.clear();
        let mut push = |start: f64, piece: u32| match out.last_mut() {
            Some(last) if last.1 == piece => {}
            Some(last) if last.0 == start => {
                last.1 = piece;
                if out.len() >= 2 && out[out.len() - 2].1 == piece {
                    out.pop();
                }
            }
            _ => out.push((start, piece)),
        };
        for (k, &(start, piece)) in old.iter().enumerate() {
            let end = old.get(k + 1).map_or(right, |p| p.0);
            let (os, oe) = (start.max(cl), end.min(cr));
            if os >= oe {
                push(start, piece);
                continue;
            }
            push(start, piece);
            if piece == GAP {
                push(os, id);
            } else {
                let ds = self.value(lines, id, os) - self.value(lines, piece, os);
                let de = self.value(lines, id, oe) - self.value(lines, piece, oe);
                if ds >= 0.0 && de >= 0.0 {
                    push(os, id);
                } else if ds > 0.0 {
                    push(os, id);
                    push((os + (oe - os) * (ds / (ds - de))).clamp(os, oe), piece);
                } else if de > 0.0 {
                    push((os + (oe - os) * (ds / (ds - de))).clamp(os, oe), id);
                }
            }
            if oe < end {
                push(oe, piece);
            }
        }
        self.pieces[b] = out;
        self.spare = old;
        self.refresh(lines, b, right);
        true
    }

    /// Recomputes the bounds of bucket b.
    fn refresh(&mut self, lines: &[Line], b: usize, right: f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let list = &self.pieces[b];
        for (k, &(start, piece)) in list.iter().enumerate() {
            if piece == GAP {
                lo = f64::NEG_INFINITY;
                continue;
            }
            let end = list.get(k + 1).map_or(right, |p| p.0);
            let err = lines[piece as usize].err;
            for u in [start, end] {
                let v = self.value(lines, piece, u);
                lo = lo.min(v - err);
                hi = hi.max(v + err);
            }
        }
        self.min[b] = lo;
        self.max[b] = hi;
    }

    /// Whether s·(a line: its v range at u `range`, bounds `c`, rounding `err`) exceeds the
    /// envelope over `[c.u0, c.u1]` (`above`), or stays below it with the envelope defined
    /// throughout (`!above`), strictly, allowing for rounding.
    #[allow(clippy::too_many_arguments)]
    fn compare(
        &self,
        lines: &[Line],
        b: usize,
        right: f64,
        range: &dyn Fn(f64) -> (f64, f64),
        err: f64,
        c: &Clip,
        above: bool,
    ) -> bool {
        let (lo, hi) = if self.sign > 0.0 {
            (c.v_lo, c.v_hi)
        } else {
            (-c.v_hi, -c.v_lo)
        };
        if above && lo > self.max[b] {
            return true;
        }
        if !above && hi < self.min[b] {
            return true;
        }
        let list = &self.pieces[b];
        for (k, &(start, piece)) in list.iter().enumerate() {
            let end = list.get(k + 1).map_or(right, |p| p.0);
            let (os, oe) = (start.max(c.u0), end.min(c.u1));
            if os > oe {
                continue;
            }
            if piece == GAP {
                if above {
                    continue;
                }
                return false;
            }
            let margin = err + lines[piece as usize].err;
            for u in [os, oe] {
                let (a, b) = range(u);
                let (smin, smax) = if self.sign > 0.0 { (a, b) } else { (-b, -a) };
                let e = self.value(lines, piece, u);
                if (above && smin - e <= margin) || (!above && smax - e >= -margin) {
                    return false;
                }
            }
        }
        true
    }
}

impl Envelopes {
    /// Empty envelopes over `count` buckets (a power of two: the segment tree's leaves) of the
    /// screen's u range `bounds` (u0, v0, u1, v1).
    pub(super) fn new(bounds: (f64, f64, f64, f64), count: usize) -> Self {
        debug_assert!(count.is_power_of_two());
        let magnitude = [bounds.0, bounds.1, bounds.2, bounds.3]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let pad = 1e-6 * (bounds.2 - bounds.0) + ROUNDING * magnitude;
        let u0 = bounds.0 - pad;
        let width = (bounds.2 + pad - u0) / count as f64;
        let edge = |b: usize| u0 + b as f64 * width;
        let rounding = ROUNDING * magnitude.max(f64::MIN_POSITIVE);
        Self {
            u0,
            width,
            count,
            geometry: Buckets {
                u0,
                width,
                count,
                slack: rounding,
            },
            rounding,
            lines: Vec::new(),
            upper: Envelope::new(1.0, (0..count).map(edge)),
            lower: Envelope::new(-1.0, (0..count).map(edge)),
        }
    }

    /// The bucket holding u (clamped), approximately: callers look one further each side.
    fn bucket(&self, u: f64) -> usize {
        let x = (u - self.u0) / self.width;
        if x >= 0.0 {
            (x as usize).min(self.count - 1)
        } else {
            0
        }
    }

    /// The left edge of bucket b (b = count: the right edge of the last).
    fn edge(&self, b: usize) -> f64 {
        self.u0 + b as f64 * self.width
    }

    /// The line p–q left to right, with its rounding bound.
    pub(super) fn line(&self, p: [f64; 3], q: [f64; 3]) -> Line {
        let (p, q) = if p[0] <= q[0] { (p, q) } else { (q, p) };
        let slope = if q[0] > p[0] {
            (q[1] - p[1]) / (q[0] - p[0])
        } else {
            0.0
        };
        Line {
            pu: p[0],
            pv: p[1],
            qu: q[0],
            qv: q[1],
            slope,
            err: self.rounding * (1.0 + slope.abs()),
        }
    }

    /// The buckets the line may meet (one more each side than its ends' buckets).
    fn buckets_of(&self, l: &Line) -> std::ops::RangeInclusive<usize> {
        self.bucket(l.pu).saturating_sub(1)..=(self.bucket(l.qu) + 1).min(self.count - 1)
    }

    /// The part of line `l` in bucket b, if any.
    fn clip(&self, l: &Line, b: usize) -> Option<Clip> {
        self.geometry.clip(l, b)
    }

    /// Writes the pending overwrites above bucket b into it, in both envelopes.
    fn materialise(&mut self, b: usize) {
        let g = self.geometry;
        self.upper.materialise(&self.lines, &g, b);
        self.lower.materialise(&self.lines, &g, b);
    }

    /// The width of one bucket.
    pub(super) fn bucket_width(&self) -> f64 {
        self.width
    }

    /// Adds one edge of a cell in front (an edge seen end-on adds nothing: its end nodes lie
    /// on the cell's other edges). The segment tree skips the ranges the edge stays below
    /// (above) the upper (lower) envelope in; the buckets it descends to merge it exactly.
    pub(super) fn add(&mut self, p: [f64; 3], q: [f64; 3]) {
        let line = self.line(p, q);
        if line.qu <= line.pu {
            return;
        }
        let id = self.lines.len() as u32;
        self.lines.push(line);
        let margin = self.margin(&line);
        let g = self.geometry;
        let clip = |b: usize| g.clip(&line, b);
        let root = (1, 0, self.count);
        self.upper
            .insert_tree(&self.lines, &g, root, &line, id, margin, &clip);
        self.lower
            .insert_tree(&self.lines, &g, root, &line, id, margin, &clip);
    }

    /// The margin a tree node's decision about line `l` needs beyond the node's bounds: the
    /// rounding of the line's values at the node's ends and of their differences, twice over.
    fn margin(&self, l: &Line) -> f64 {
        2.0 * (l.err + self.rounding)
    }

    /// Calls `f(u0, u1, status)` over the line's u range in order, a stretch per tree node
    /// decided whole (visible: above the upper or below the lower envelope, by the nodes'
    /// bounds; hidden: strictly between both) and per bucket below that
    /// ([`Envelopes::status`]). Nodes meeting `refine` (a u range) are always split down to
    /// buckets.
    pub(super) fn for_each_stretch(
        &mut self,
        l: &Line,
        refine: Option<(f64, f64)>,
        f: &mut dyn FnMut(f64, f64, Status),
    ) {
        if l.qu <= l.pu {
            // seen end-on: bucket by bucket
            for b in self.buckets_of(l) {
                if let Some(c) = self.clip(l, b) {
                    self.materialise(b);
                    f(c.u0, c.u1, self.status(b, l, &c));
                }
            }
            return;
        }
        self.stretches_under((1, 0, self.count), l, self.margin(l), refine, f);
    }

    fn stretches_under(
        &mut self,
        (n, lo, hi): (usize, usize, usize),
        l: &Line,
        margin: f64,
        refine: Option<(f64, f64)>,
        f: &mut dyn FnMut(f64, f64, Status),
    ) {
        let (a, b) = (self.edge(lo), self.edge(hi));
        if l.qu.min(b) < l.pu.max(a) {
            return; // apart (a touch at an end is a stretch of length 0, as a bucket's)
        }
        if hi - lo == 1 {
            if let Some(c) = self.clip(l, lo) {
                f(c.u0, c.u1, self.status(lo, l, &c));
            }
            return;
        }
        let inside = l.pu <= a && b <= l.qu;
        let refined = refine.is_some_and(|(r0, r1)| r0 <= b && a <= r1);
        if inside && !refined {
            let (va, vb) = (l.at(a), l.at(b));
            let (up, low) = (&self.upper.tree[n], &self.lower.tree[n]);
            let status = if up.above(va, vb, margin) || low.above(-va, -vb, margin) {
                Some(Status::Visible)
            } else if up.below(va, vb, margin) && low.below(-va, -vb, margin) {
                Some(Status::Hidden)
            } else {
                None
            };
            if let Some(status) = status {
                f(a, b, status);
                return;
            }
        }
        let g = self.geometry;
        self.upper.push_down(&self.lines, &g, (n, lo, hi));
        self.lower.push_down(&self.lines, &g, (n, lo, hi));
        let mid = (lo + hi) / 2;
        self.stretches_under((2 * n, lo, mid), l, margin, refine, f);
        self.stretches_under((2 * n + 1, mid, hi), l, margin, refine, f);
    }

    /// The status of the part `c` in bucket b of the line `l` (module docs, "Envelopes").
    pub(super) fn status(&self, b: usize, l: &Line, c: &Clip) -> Status {
        let right = self.edge(b + 1);
        // v over the line at u: one value, or the whole range of a line seen end-on
        let at = |u: f64| {
            if l.qu > l.pu {
                (l.at(u), l.at(u))
            } else {
                (c.v_lo, c.v_hi)
            }
        };
        let (up, lo) = (&self.upper, &self.lower);
        if up.compare(&self.lines, b, right, &at, l.err, c, true)
            || lo.compare(&self.lines, b, right, &at, l.err, c, true)
        {
            Status::Visible
        } else if up.compare(&self.lines, b, right, &at, l.err, c, false)
            && lo.compare(&self.lines, b, right, &at, l.err, c, false)
        {
            Status::Hidden
        } else {
            Status::Near
        }
    }

    /// Whether the screen point p is clear of (outside) everything added, strictly.
    pub(super) fn point_clear(&mut self, p: [f64; 3]) -> bool {
        let b = self.bucket(p[0]);
        for b in b.saturating_sub(1)..=(b + 1).min(self.count - 1) {
            self.materialise(b);
        }
        let l = Line {
            pu: p[0],
            pv: p[1],
            qu: p[0],
            qv: p[1],
            slope: 0.0,
            err: 0.0,
        };
        (b.saturating_sub(1)..=(b + 1).min(self.count - 1)).all(|b| {
            let inside = self.edge(b) <= p[0] && p[0] <= self.edge(b + 1);
            let c = Clip {
                u0: p[0],
                u1: p[0],
                v_lo: p[1],
                v_hi: p[1],
            };
            !inside || self.status(b, &l, &c) == Status::Visible
        })
    }
}
