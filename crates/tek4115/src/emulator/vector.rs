//! Vectors: DRAW / vector-mode lines in the line index with the eight line styles of SET LINE
//! STYLE (`docs/tek4100-protocol.md` §5: 0 solid, 1 dotted, 2 dot-dash, 3 short dash [C2];
//! 4 long dash, 5 dash-3-dot, 6 dot-long-dash, 7 long-gap dash [C1 RAL]).
//!
//! Lines are rasterised with [`scene::bresenham`] between endpoints rounded to the nearest pixel
//! (the same convention as [`scene::Scene::render_rgb`], so solid lines match it exactly). Dash
//! patterns are counted in Bresenham steps (pixels) and run on across the joints of a connected
//! polyline; a MOVE (or a dark vector-mode address) restarts the pattern.
//!
//! No source gives the terminal's dash lengths; the patterns in [`LINE_STYLE_PATTERNS`] are our
//! choice, sized to read clearly at 1280 × 1024 and to keep the styles distinguishable.

use super::framebuffer::{Framebuffer, HEIGHT, WIDTH};
use crate::clip::{ClipRect, liang_barsky};

/// On/off run lengths in pixels for line styles 0..=7, starting with "on". An empty pattern is
/// solid.
pub const LINE_STYLE_PATTERNS: [&[u32]; 8] = [
    &[],                        // 0 solid
    &[1, 3],                    // 1 dotted
    &[10, 3, 1, 3],             // 2 dot-dash
    &[5, 4],                    // 3 short dash
    &[14, 5],                   // 4 long dash
    &[10, 3, 1, 3, 1, 3, 1, 3], // 5 dash-3-dot
    &[1, 3, 18, 3],             // 6 dot-long-dash
    &[6, 12],                   // 7 long-gap dash
];

/// Whether step `phase` of a line in `style` is painted.
pub fn is_on(style: usize, phase: u64) -> bool {
    let pattern = LINE_STYLE_PATTERNS[style.min(LINE_STYLE_PATTERNS.len() - 1)];
    if pattern.is_empty() {
        return true;
    }
    let period: u64 = pattern.iter().map(|&v| u64::from(v)).sum();
    let mut p = phase % period;
    for (i, &len) in pattern.iter().enumerate() {
        if p < u64::from(len) {
            return i % 2 == 0;
        }
        p -= u64::from(len);
    }
    true
}

/// A pen that draws connected segments and carries the dash phase between them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Pen {
    /// Pixels stepped since the last restart.
    pub phase: u64,
    /// Whether the next segment continues the previous one (its first pixel was already
    /// stepped as the previous segment's last).
    pub continuing: bool,
}

impl Pen {
    /// Restart the dash pattern (after a move).
    pub fn restart(&mut self) {
        self.phase = 0;
        self.continuing = false;
    }

    /// Draw a segment between two pixel positions in `index` and `style` (0..=7).
    ///
    /// Segments reaching beyond [`OFFSCREEN_GUARD_PX`] are first clipped to the screen (see
    /// [`clip_far_segment`]); all others are rasterised whole, exactly as the scene render does.
    pub fn segment(
        &mut self,
        fb: &mut Framebuffer,
        from: (i64, i64),
        to: (i64, i64),
        index: u8,
        style: usize,
    ) {
        let steps = (to.0 - from.0).abs().max((to.1 - from.1).abs()) as u64;
        let (from, to, skipped) = match clip_far_segment(from, to) {
            Clip::Whole => (from, to, 0),
            Clip::Part {
                from: f,
                to: t,
                skipped,
            } => (f, t, skipped),
            Clip::Outside => {
                self.phase += steps + u64::from(!self.continuing);
                self.continuing = true;
                return;
            }
        };
        // steps of the original segment before the visible part keep the dash phase
        self.phase += skipped;
        let mut first = true;
        let skip_first = self.continuing && skipped == 0;
        scene::bresenham(from, to, |x, y| {
            if first && skip_first {
                first = false;
                return;
            }
            first = false;
            if is_on(style, self.phase) {
                fb.put(x, y, index);
            }
            self.phase += 1;
        });
        self.continuing = true;
    }
}

/// How far outside the screen (pixels) an endpoint may lie before its segment is clipped first.
/// Ordinary drawings (and every stream our encoder writes, whose addresses lie in the window)
/// stay inside it and are rasterised unclipped; a tiny SET WINDOW or huge text can throw
/// endpoints millions of pixels away, and stepping Bresenham through all of them would let one
/// command cost seconds. 4096 px keeps the clip far from anything visible.
pub const OFFSCREEN_GUARD_PX: i64 = 4096;

/// The farthest a mapped position may lie from the origin, in pixels (2^40). A segment image
/// transform with a huge scale (SET SEGMENT IMAGE TRANSFORM takes reals up to 32767 · 2^63)
/// throws points toward ±infinity; clamped here, differences of two positions always fit in an
/// `i64`, and any segment reaching this far is clipped by [`clip_far_segment`] before it is
/// stepped. Nothing within a billion pixels of the screen moves.
pub const FARTHEST_PX: f64 = (1u64 << 40) as f64;

/// The nearest pixel coordinate to `v`, clamped to ±[`FARTHEST_PX`] (NaN gives 0).
pub fn nearest_pixel(v: f64) -> i64 {
    v.round().clamp(-FARTHEST_PX, FARTHEST_PX) as i64
}

/// Result of [`clip_far_segment`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clip {
    /// Both endpoints within the guard band: draw as given.
    Whole,
    /// The part inside the screen (plus a 1-pixel margin), endpoints rounded; `skipped` is the
    /// number of Bresenham steps before it (for the dash phase).
    Part {
        /// Start of the visible part.
        from: (i64, i64),
        /// End of the visible part.
        to: (i64, i64),
        /// Steps of the whole segment before `from`.
        skipped: u64,
    },
    /// The segment misses the screen.
    Outside,
}

/// Liang–Barsky clipping (Foley & van Dam §3.12) of a segment with a far endpoint against the
/// screen grown by one pixel. The visible pixels may differ by one from the unclipped line's,
/// since the clipped endpoints are rounded; only segments beyond the guard band are affected.
pub fn clip_far_segment(from: (i64, i64), to: (i64, i64)) -> Clip {
    let g = OFFSCREEN_GUARD_PX;
    let inside = |p: (i64, i64)| (-g..WIDTH + g).contains(&p.0) && (-g..HEIGHT + g).contains(&p.1);
    if inside(from) && inside(to) {
        return Clip::Whole;
    }
    let (x0, y0) = (from.0 as f64, from.1 as f64);
    let (dx, dy) = ((to.0 - from.0) as f64, (to.1 - from.1) as f64);
    let screen = ClipRect {
        xmin: -1.0,
        xmax: WIDTH as f64,
        ymin: -1.0,
        ymax: HEIGHT as f64,
    };
    let Some((t0, t1)) = liang_barsky((x0, y0), (to.0 as f64, to.1 as f64), screen) else {
        return Clip::Outside;
    };
    let at = |t: f64| ((x0 + t * dx).round() as i64, (y0 + t * dy).round() as i64);
    let steps = dx.abs().max(dy.abs());
    Clip::Part {
        from: at(t0),
        to: at(t1),
        skipped: (t0 * steps).round() as u64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row_pattern(style: usize, len: i64) -> String {
        let mut fb = Framebuffer::new();
        let mut pen = Pen::default();
        pen.segment(&mut fb, (0, 0), (len - 1, 0), 1, style);
        (0..len)
            .map(|x| if fb.get(x, 0) == Some(1) { '#' } else { '.' })
            .collect()
    }

    #[test]
    fn styles_have_their_documented_rhythm() {
        assert_eq!(row_pattern(0, 12), "############");
        assert_eq!(row_pattern(1, 12), "#...#...#...");
        assert_eq!(row_pattern(3, 12), "#####....###");
        assert_eq!(row_pattern(7, 20), "######............##");
        // all eight are pairwise different over one long line
        let all: Vec<String> = (0..8).map(|s| row_pattern(s, 80)).collect();
        for i in 0..8 {
            for j in i + 1..8 {
                assert_ne!(all[i], all[j], "styles {i} and {j} look the same");
            }
        }
    }

    #[test]
    fn far_segments_are_clipped_and_near_ones_are_not() {
        assert_eq!(clip_far_segment((0, 0), (5000, 4000)), Clip::Whole);
        assert_eq!(
            clip_far_segment((-10_000_000, 5), (-9_000_000, 5)),
            Clip::Outside
        );
        match clip_far_segment((-10_000_000, 500), (10_000_000, 500)) {
            Clip::Part { from, to, skipped } => {
                assert_eq!((from, to), ((-1, 500), (1280, 500)));
                assert_eq!(skipped, 9_999_999);
            }
            other => panic!("{other:?}"),
        }
        // a far line paints the same screen pixels as the exact one would on this row
        let mut fb = Framebuffer::new();
        let mut pen = Pen::default();
        pen.segment(&mut fb, (-10_000_000, 500), (10_000_000, 500), 1, 0);
        assert!((0..1280).all(|x| fb.get(x, 500) == Some(1)));
        assert_eq!(fb.indices().iter().filter(|&&c| c == 1).count(), 1280);
    }

    #[test]
    fn pattern_runs_on_across_a_joint() {
        let mut fb = Framebuffer::new();
        let mut pen = Pen::default();
        pen.segment(&mut fb, (0, 0), (5, 0), 1, 3);
        pen.segment(&mut fb, (5, 0), (11, 0), 1, 3);
        let s: String = (0..12)
            .map(|x| if fb.get(x, 0) == Some(1) { '#' } else { '.' })
            .collect();
        assert_eq!(s, row_pattern(3, 12));
    }
}
