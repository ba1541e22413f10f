//! Retained segments: BEGIN SEGMENT … END SEGMENT keep the graphics commands between them; SET
//! SEGMENT VISIBILITY, HIGHLIGHTING, DISPLAY PRIORITY, IMAGE TRANSFORM and POSITION change how a
//! segment is shown, SET PIVOT POINT the pivot of segments begun later; DELETE and RENAME SEGMENT
//! manage them; RENEW VIEW erases a view and redraws its visible segments in priority order
//! [C1 RAL 4107 and 4200 GKS drivers `GK1TSH`, `GK4TSH`, `GK4TSD`].
//!
//! ## Conventions (the one place they are decided; see `docs/emulator.md`)
//! - **What a segment keeps**: the vector, marker, panel, text and attribute commands between
//!   BEGIN and END SEGMENT ([`is_retained`]), with the drawing attributes in effect at BEGIN
//!   SEGMENT. Pixel operations are not part of segments [INF].
//! - **Drawing**: while a segment is open its graphics are drawn at once if the segment is
//!   visible (through its transform), and only kept if not.
//! - **Changes show at RENEW VIEW**: visibility, transform, position, priority, deletion and
//!   renaming change the segment store; the screen follows at the next RENEW VIEW, as at fixup
//!   level 0 (the level RAL sets before every such change, then renewing the view itself). The
//!   terminal's automatic fixup levels are not modelled. PAGE erases the screen and keeps the
//!   segments, without redrawing them [INF].
//! - **Image transform**: `p' = position + R(rotation)·S(x_scale, y_scale)·(p − pivot)` for every
//!   terminal-space point, text strokes included; markers keep their pixel size [C1 RAL: it sends
//!   the pivot's image as the position].
//! - **Priority**: lower priorities are drawn first, so higher ones end on top; equal priorities
//!   in the order the segments were begun.
//! - **Highlighting**: a 4115B highlights by blinking; a still screen shows the segment as drawn
//!   (the blink's on phase) [INF].
//! - **Numbers**: −1 addresses every existing segment, −2 the defaults of segments begun later
//!   (RAL sets its defaults with −2).

use std::collections::BTreeMap;

use super::views::Affine;
use crate::{Command, Real, Xy};

/// Attributes a segment is shown with; also the defaults of future segments (number −2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentLook {
    /// Drawn by RENEW VIEW.
    pub visible: bool,
    /// Highlighted (blinking on a terminal).
    pub highlighted: bool,
    /// Display priority.
    pub priority: i16,
    /// x scale of the image transform.
    pub x_scale: f64,
    /// y scale of the image transform.
    pub y_scale: f64,
    /// Rotation of the image transform, degrees.
    pub rotation_degrees: f64,
    /// Where the pivot goes (`None`: where it is).
    pub position: Option<Xy>,
}

impl Default for SegmentLook {
    fn default() -> Self {
        Self {
            visible: true,
            highlighted: false,
            priority: 0,
            x_scale: 1.0,
            y_scale: 1.0,
            rotation_degrees: 0.0,
            position: None,
        }
    }
}

/// One retained segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment<S> {
    /// Its pivot point (the pivot in effect when it was begun).
    pub pivot: Xy,
    /// How it is shown.
    pub look: SegmentLook,
    /// The drawing state at BEGIN SEGMENT.
    pub start: S,
    /// The retained commands, in order.
    pub commands: Vec<Command>,
    /// Creation order (ties of priority are drawn in it).
    pub created: u64,
}

impl<S> Segment<S> {
    /// The segment's image transform.
    pub fn transform(&self) -> Affine {
        let pivot = (f64::from(self.pivot.x), f64::from(self.pivot.y));
        let position = self
            .look
            .position
            .map_or(pivot, |p| (f64::from(p.x), f64::from(p.y)));
        Affine {
            pivot,
            scale: (self.look.x_scale, self.look.y_scale),
            rotation_degrees: self.look.rotation_degrees,
            position,
        }
    }
}

/// Every segment, the open one, the pivot and the defaults for new segments. `S` is the
/// emulator's drawing state, captured at BEGIN SEGMENT.
#[derive(Debug, Clone, PartialEq)]
pub struct Segments<S> {
    /// Segments by number.
    pub segments: BTreeMap<i16, Segment<S>>,
    /// The segment between BEGIN and END SEGMENT.
    pub open: Option<i16>,
    /// SET PIVOT POINT: the pivot of segments begun from now on (power-up (0, 0) [INF]).
    pub pivot: Xy,
    /// Defaults of segments begun from now on (segment −2).
    pub future: SegmentLook,
    created: u64,
}

impl<S> Default for Segments<S> {
    fn default() -> Self {
        Self {
            segments: BTreeMap::new(),
            open: None,
            pivot: Xy::new(0, 0),
            future: SegmentLook::default(),
            created: 0,
        }
    }
}

/// What a segment command addressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// Every existing segment (−1).
    All,
    /// The defaults of future segments (−2).
    Future,
    /// One segment.
    One(i16),
}

impl Target {
    /// The target a segment number names.
    pub fn of(n: i16) -> Self {
        match n {
            -1 => Target::All,
            -2 => Target::Future,
            n => Target::One(n),
        }
    }
}

impl<S> Segments<S> {
    /// BEGIN SEGMENT `n` with drawing state `start`: a new, empty segment (replacing one of the
    /// same number); `true` if one was replaced.
    pub fn begin(&mut self, n: i16, start: S) -> bool {
        self.created += 1;
        let replaced = self
            .segments
            .insert(
                n,
                Segment {
                    pivot: self.pivot,
                    look: self.future,
                    start,
                    commands: Vec::new(),
                    created: self.created,
                },
            )
            .is_some();
        self.open = Some(n);
        replaced
    }

    /// The open segment, to record into.
    pub fn open_mut(&mut self) -> Option<&mut Segment<S>> {
        let n = self.open?;
        self.segments.get_mut(&n)
    }

    /// The open segment.
    pub fn open_segment(&self) -> Option<&Segment<S>> {
        self.segments.get(&self.open?)
    }

    /// Change the look of the target; the number of segments changed (a future default counts
    /// as one).
    pub fn update(&mut self, target: Target, f: impl Fn(&mut SegmentLook)) -> usize {
        match target {
            Target::All => {
                self.segments.values_mut().for_each(|s| f(&mut s.look));
                self.segments.len()
            }
            Target::Future => {
                f(&mut self.future);
                1
            }
            Target::One(n) => match self.segments.get_mut(&n) {
                Some(s) => {
                    f(&mut s.look);
                    1
                }
                None => 0,
            },
        }
    }

    /// DELETE SEGMENT: the number of segments removed.
    pub fn delete(&mut self, n: i16) -> usize {
        let removed = match Target::of(n) {
            Target::All => std::mem::take(&mut self.segments).len(),
            Target::Future => 0,
            Target::One(n) => usize::from(self.segments.remove(&n).is_some()),
        };
        if self.open.is_some_and(|o| !self.segments.contains_key(&o)) {
            self.open = None;
        }
        removed
    }

    /// RENAME SEGMENT: `false` if `old` does not exist.
    pub fn rename(&mut self, old: i16, new: i16) -> bool {
        let Some(s) = self.segments.remove(&old) else {
            return false;
        };
        self.segments.insert(new, s);
        if self.open == Some(old) {
            self.open = Some(new);
        }
        true
    }

    /// The visible segments in drawing order: priority, then creation.
    pub fn drawing_order(&self) -> Vec<&Segment<S>> {
        let mut v: Vec<&Segment<S>> = self.segments.values().filter(|s| s.look.visible).collect();
        v.sort_by_key(|s| (s.look.priority, s.created));
        v
    }
}

/// The commands a segment keeps (module docs).
pub fn is_retained(c: &Command) -> bool {
    use Command as C;
    matches!(
        c,
        C::EnterVectorMode
            | C::EnterMarkerMode
            | C::EnterAlphaMode
            | C::EnterIncrementalPlotMode
            | C::VectorAddress(_)
            | C::IncrementalPlot(_)
            | C::AlphaText(_)
            | C::Move(_)
            | C::Draw(_)
            | C::DrawMarker(_)
            | C::BeginPanelBoundary { .. }
            | C::EndPanel
            | C::SetFillPattern(_)
            | C::GraphicText(_)
            | C::SetLineIndex(_)
            | C::SetLineStyle(_)
            | C::SetMarkerType(_)
            | C::SetTextIndex(_)
            | C::SetGraphtextSize { .. }
            | C::SetGraphtextRotation(_)
            | C::Select4014LineStyle(_)
            | C::Select4014CharacterSize(_)
    )
}

/// A real parameter as a finite float, or `None`.
pub fn finite(r: Real) -> Option<f64> {
    Some(r.to_f64()).filter(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_priorities_and_renames() {
        let mut s: Segments<()> = Segments::default();
        s.future.priority = 5;
        assert!(!s.begin(1, ()));
        s.open = None;
        s.begin(2, ());
        assert_eq!(s.update(Target::One(2), |l| l.priority = -3), 1);
        assert_eq!(s.update(Target::One(9), |l| l.visible = false), 0);
        let order: Vec<u64> = s.drawing_order().iter().map(|x| x.created).collect();
        assert_eq!(order, [2, 1]); // priority -3 before 5
        assert!(s.rename(2, 7));
        assert_eq!(s.open, Some(7));
        assert_eq!(s.update(Target::All, |l| l.visible = false), 2);
        assert!(s.drawing_order().is_empty());
        assert_eq!(s.delete(-1), 2);
        assert_eq!(s.open, None);
    }
}
