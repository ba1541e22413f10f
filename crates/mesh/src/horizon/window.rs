//! Turning a segment's plan into its pieces: wholly decided segments directly, windows by the
//! exact crossings inside them counted from a visible side (the horizon's module docs,
//! "Exactness").

use super::{Plan, Status, Stretch};
use crate::hidden::{MIN_PIECE_PARAMETER, VisiblePiece};
use crate::invisibility::{Invisibility, Scratch, Tie};
use crate::surface::Segment;

/// Turns one segment's plan into its pieces (in `scratch.pieces`).
pub(super) struct Resolver<'a, 's> {
    pub(super) inv: &'a Invisibility<'s>,
    pub(super) seg: Segment,
    /// The key of the segment's own cell: contour edges of smaller key are behind it.
    pub(super) key: u32,
    pub(super) index: u32,
    pub(super) stretches: &'a [Stretch],
}

/// A visibility change at parameter t: whether the segment becomes visible there.
type Event = (f64, bool);

impl Resolver<'_, '_> {
    /// `Ok(Some(()))`: the pieces are in `scratch.pieces`; `Ok(None)`: recompute the segment
    /// whole; `Err(Tie)`: a zero sign, for the per-triangle test.
    pub(super) fn resolve(
        &self,
        plan: Plan,
        scratch: &mut Scratch,
        windows: &mut u64,
    ) -> Result<Option<()>, Tie> {
        let (seg, inv) = (self.seg, self.inv);
        // the 1-ring terms, as quantitative invisibility evaluates them (and their ties)
        let at_a = inv.local(seg.a, seg.b, scratch)?;
        let at_b = inv.local(seg.b, seg.a, scratch)?;
        scratch.pieces.clear();
        let (start, len, a_clear, b_clear) = match plan {
            Plan::Visible if at_b > 0 => return Err(Tie),
            Plan::Visible => {
                self.push(0.0, 1.0, scratch);
                return Ok(Some(()));
            }
            Plan::Hidden => return Ok(Some(())),
            Plan::Mixed {
                start,
                len,
                a_clear,
                b_clear,
            } => (start as usize, len as usize, a_clear, b_clear),
        };
        let list = &self.stretches[start..start + len];
        let mut events: Vec<Event> = Vec::new();
        // visibility just after 0 and, stretch by stretch, at each stretch's end
        let mut initial = None;
        let mut state: Option<bool> = None;
        for (w, s) in list.iter().enumerate() {
            let (state_in, state_out) = match s.status {
                Status::Visible => (true, true),
                Status::Hidden => (false, false),
                Status::Near => {
                    *windows += 1;
                    let left = if w > 0 {
                        (list[w - 1].status == Status::Visible).then_some(0)
                    } else {
                        a_clear.then_some(at_a)
                    };
                    let right = if w + 1 < len {
                        (list[w + 1].status == Status::Visible).then_some(0)
                    } else {
                        b_clear.then_some(at_b)
                    };
                    let (t0, t1) = if w == 0 { (0.0, s.t1) } else { (s.t0, s.t1) };
                    let t1 = if w + 1 == len { 1.0 } else { t1 };
                    let Some(window) = self.window(t0, t1, left, right, scratch)? else {
                        return Ok(None);
                    };
                    let (inside, state_in, state_out, first_count, last_count) = window;
                    if w == 0 && first_count - at_a < 0 {
                        return Ok(None); // QI < 0 at the first node: count it instead
                    }
                    if w + 1 == len && last_count - at_b < 0 {
                        return Err(Tie);
                    }
                    events.extend(inside);
                    (state_in, state_out)
                }
            };
            if let Some(prev) = state
                && prev != state_in
            {
                return Ok(None); // the stretches disagree: recompute whole
            }
            if initial.is_none() {
                initial = Some(state_in);
            }
            state = Some(state_out);
        }
        if list.last().is_some_and(|s| s.status == Status::Visible) && at_b > 0 {
            return Err(Tie); // quantitative invisibility would find QI < 0 at the end node
        }
        let mut visible = initial.unwrap_or(false);
        let mut from = 0.0;
        for (t, becomes) in events {
            if visible && !becomes {
                self.push(from, t, scratch);
            } else if !visible && becomes {
                from = t;
            }
            visible = becomes;
        }
        if visible {
            self.push(from, 1.0, scratch);
        }
        Ok(Some(()))
    }

    fn push(&self, t0: f64, t1: f64, scratch: &mut Scratch) {
        if t1 - t0 > MIN_PIECE_PARAMETER {
            scratch.pieces.push(VisiblePiece {
                segment: self.index,
                t0,
                t1,
            });
        }
    }

    /// One window `[t0, t1]`, counted from its left (`left`: the QI just inside it) or else
    /// from its right: its events in order, whether it starts and ends visible, and the QI
    /// just inside each end; `None` when neither side is known.
    #[allow(clippy::type_complexity)]
    fn window(
        &self,
        t0: f64,
        t1: f64,
        left: Option<i32>,
        right: Option<i32>,
        scratch: &mut Scratch,
    ) -> Result<Option<(Vec<Event>, bool, bool, i32, i32)>, Tie> {
        if left.is_none() && right.is_none() {
            return Ok(None);
        }
        let inv = self.inv;
        let (a, b) = (inv.node(self.seg.a), inv.node(self.seg.b));
        // the parameters are approximate (bucket edges): widen by their rounding
        let du = (b[0] - a[0]).abs();
        let scale = a[0].abs().max(b[0].abs()).max(a[1].abs()).max(b[1].abs());
        let slack = if du > 0.0 {
            (1e3 * f64::EPSILON * scale / du + 1e-12).min(1.0)
        } else {
            1.0
        };
        let (f0, f1) = ((t0 - slack).max(0.0), (t1 + slack).min(1.0));
        let (w0, w1) = ((t0 - 2.0 * slack).max(0.0), (t1 + 2.0 * slack).min(1.0));
        let at = |t: f64| -> [f64; 2] {
            if t <= 0.0 {
                [a[0], a[1]]
            } else if t >= 1.0 {
                [b[0], b[1]]
            } else {
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            }
        };
        inv.crossings_near(
            self.seg,
            at(w0),
            at(w1),
            Some((f0, f1)),
            Some(self.key),
            scratch,
        )?;
        let crossings = &mut scratch.crossings;
        crossings.retain(|&(t, _)| f0 <= t && t <= f1);
        crossings.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
        let mut events = Vec::new();
        if let Some(q0) = left {
            let mut qi = q0;
            for &(t, delta) in crossings.iter() {
                let before = qi;
                qi += delta;
                if qi < 0 {
                    return Err(Tie);
                }
                if before == 0 && qi > 0 {
                    events.push((t, false));
                } else if before > 0 && qi == 0 {
                    events.push((t, true));
                }
            }
            Ok(Some((events, q0 == 0, qi == 0, q0, qi)))
        } else {
            let q1 = right.unwrap_or(0);
            let mut qi = q1;
            for &(t, delta) in crossings.iter().rev() {
                let after = qi;
                qi -= delta;
                if qi < 0 {
                    return Err(Tie);
                }
                if qi == 0 && after > 0 {
                    events.push((t, false));
                } else if qi > 0 && after == 0 {
                    events.push((t, true));
                }
            }
            events.reverse();
            Ok(Some((events, qi == 0, q1 == 0, qi, q1)))
        }
    }
}
