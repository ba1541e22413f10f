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

use super::framebuffer::Framebuffer;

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
    pub fn segment(
        &mut self,
        fb: &mut Framebuffer,
        from: (i64, i64),
        to: (i64, i64),
        index: u8,
        style: usize,
    ) {
        let mut first = true;
        let skip_first = self.continuing;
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
