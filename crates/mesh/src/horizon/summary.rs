//! The bounds one node of the envelopes' segment tree keeps (the horizon's module docs,
//! "Segment tree").

/// What a node of the segment tree over the buckets knows of one envelope (s·v) over its u
/// range [a, b]: a chord c(u) from `(a, cl)` to `(b, cr)` (the envelope's values at a and b
/// when both are defined, else 0) and bounds `lo ≤ s·v(u) − c(u) ≤ hi` wherever the envelope
/// is defined in the range, allowing for the rounding of every value and interpolation. A
/// line above `hi` (below `lo`) at both ends, relative to the chord, is above (below) the
/// whole envelope there: both differences are linear in u.
#[derive(Debug, Clone, Copy)]
pub(super) struct Summary {
    pub(super) cl: f64,
    pub(super) cr: f64,
    /// The envelope's values at a and b, where defined.
    pub(super) vl: Option<f64>,
    pub(super) vr: Option<f64>,
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// Defined somewhere in the range / everywhere in it.
    pub(super) any: bool,
    pub(super) full: bool,
}

impl Summary {
    pub(super) const EMPTY: Summary = Summary {
        cl: 0.0,
        cr: 0.0,
        vl: None,
        vr: None,
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
        any: false,
        full: false,
    };

    /// The chord at u of the range [a, b].
    pub(super) fn chord(&self, a: f64, b: f64, u: f64) -> f64 {
        if u <= a {
            self.cl
        } else if u >= b {
            self.cr
        } else {
            self.cl + (u - a) * ((self.cr - self.cl) / (b - a))
        }
    }

    /// The chord's ends from the envelope's values at the ends, where both are defined.
    pub(super) fn with_chord(mut self) -> Self {
        (self.cl, self.cr) = match (self.vl, self.vr) {
            (Some(l), Some(r)) => (l, r),
            _ => (0.0, 0.0),
        };
        self
    }

    /// Whether a line with values `sa`, `sb` (s·v) at the range's ends lies above the
    /// envelope over the whole range by more than `margin` (true where it is undefined).
    pub(super) fn above(&self, sa: f64, sb: f64, margin: f64) -> bool {
        !self.any || (sa - self.cl > self.hi + margin && sb - self.cr > self.hi + margin)
    }

    /// Whether a line with values `sa`, `sb` at the range's ends lies below the envelope over
    /// the whole range by more than `margin`, the envelope defined throughout.
    pub(super) fn below(&self, sa: f64, sb: f64, margin: f64) -> bool {
        self.full && sa - self.cl < self.lo - margin && sb - self.cr < self.lo - margin
    }
}
