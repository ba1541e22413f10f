//! The upper and lower screen envelopes of the cells in front, kept exactly as pieces of the
//! cells' edges in buckets of u (the horizon's module docs, "Envelopes").

use super::Status;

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
}

/// The upper and lower envelopes of the cells added so far (module docs, "Envelopes").
pub(super) struct Envelopes {
    u0: f64,
    width: f64,
    count: usize,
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
        }
    }

    /// s·v of line `id` at u.
    fn value(&self, lines: &[Line], id: u32, u: f64) -> f64 {
        self.sign * lines[id as usize].at(u)
    }

    /// Merges line `id` over `[cl, cr]` into bucket b, whose right edge is `right`.
    fn insert(&mut self, lines: &[Line], b: usize, id: u32, cl: f64, cr: f64, right: f64) {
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
            return;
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
    pub(super) fn new(bounds: (f64, f64, f64, f64), count: usize) -> Self {
        let magnitude = [bounds.0, bounds.1, bounds.2, bounds.3]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let pad = 1e-6 * (bounds.2 - bounds.0) + ROUNDING * magnitude;
        let u0 = bounds.0 - pad;
        let width = (bounds.2 + pad - u0) / count as f64;
        let edge = |b: usize| u0 + b as f64 * width;
        Self {
            u0,
            width,
            count,
            rounding: ROUNDING * magnitude.max(f64::MIN_POSITIVE),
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

    /// Calls `f(bucket, clip)` for every bucket the line meets.
    pub(super) fn for_each_clip(&self, l: &Line, mut f: impl FnMut(usize, Clip)) {
        for b in self.buckets_of(l) {
            if let Some(c) = self.clip(l, b) {
                f(b, c);
            }
        }
    }

    /// Adds one edge of a cell in front (an edge seen end-on adds nothing: its end nodes lie
    /// on the cell's other edges).
    pub(super) fn add(&mut self, p: [f64; 3], q: [f64; 3]) {
        let line = self.line(p, q);
        if line.qu <= line.pu {
            return;
        }
        let id = self.lines.len() as u32;
        self.lines.push(line);
        for b in self.buckets_of(&line) {
            let Some(c) = self.clip(&line, b) else {
                continue;
            };
            if c.u1 <= c.u0 {
                continue;
            }
            let right = self.edge(b + 1);
            if c.v_hi >= self.upper.min[b] {
                self.upper.insert(&self.lines, b, id, c.u0, c.u1, right);
            }
            if -c.v_lo >= self.lower.min[b] {
                self.lower.insert(&self.lines, b, id, c.u0, c.u1, right);
            }
        }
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
    pub(super) fn point_clear(&self, p: [f64; 3]) -> bool {
        let b = self.bucket(p[0]);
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
