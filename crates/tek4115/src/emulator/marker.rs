//! Markers: DRAW MARKER (`ESC L H`) and marker-mode (FS) addresses draw the marker chosen by
//! SET MARKER TYPE (0..=10, `docs/tek4100-protocol.md` §5 [C1 GP]).
//!
//! No public source shows the glyphs; ours ([INF], documented in `docs/emulator.md`) follow
//! the usual GKS/4100 set: 0 dot, 1 small plus, 2 plus, 3 asterisk, 4 circle, 5 diagonal cross,
//! 6 square, 7 diamond, 8 square with centre dot, 9 circle with centre dot, 10 upward triangle.
//! Markers are hardware glyphs of a fixed size in screen pixels ([`MARKER_HALF_SIZE`]),
//! independent of the window, drawn solid in the line index.

use super::framebuffer::Framebuffer;

/// Half the marker size in pixels: markers span `2·4 + 1 = 9` pixels, large enough to tell the
/// shapes apart at 1280 × 1024 and small next to gnuplot's 4096-unit point size.
pub const MARKER_HALF_SIZE: i64 = 4;

/// Number of marker types (0..=10).
pub const MARKER_TYPES: usize = 11;

/// Draw marker `kind` centred on pixel `(cx, cy)` in `index`.
pub fn draw_marker(fb: &mut Framebuffer, kind: usize, cx: i64, cy: i64, index: u8) {
    let h = MARKER_HALF_SIZE;
    let mut line = |a: (i64, i64), b: (i64, i64)| {
        scene::bresenham((cx + a.0, cy + a.1), (cx + b.0, cy + b.1), |x, y| {
            fb.put(x, y, index)
        });
    };
    match kind {
        0 => line((0, 0), (0, 0)),
        1 => {
            line((-h / 2, 0), (h / 2, 0));
            line((0, -h / 2), (0, h / 2));
        }
        2 => {
            line((-h, 0), (h, 0));
            line((0, -h), (0, h));
        }
        3 => {
            line((-h, 0), (h, 0));
            line((0, -h), (0, h));
            line((-h + 1, -h + 1), (h - 1, h - 1));
            line((-h + 1, h - 1), (h - 1, -h + 1));
        }
        5 => {
            line((-h, -h), (h, h));
            line((-h, h), (h, -h));
        }
        6 | 8 => {
            line((-h, -h), (h, -h));
            line((h, -h), (h, h));
            line((h, h), (-h, h));
            line((-h, h), (-h, -h));
            if kind == 8 {
                line((0, 0), (0, 0));
            }
        }
        7 => {
            line((0, -h), (h, 0));
            line((h, 0), (0, h));
            line((0, h), (-h, 0));
            line((-h, 0), (0, -h));
        }
        10 => {
            line((-h, -h), (h, -h));
            line((h, -h), (0, h));
            line((0, h), (-h, -h));
        }
        // 4 and 9 (and anything else, clamped by the caller): circles.
        _ => {
            circle(fb, cx, cy, h, index);
            if kind == 9 {
                fb.put(cx, cy, index);
            }
        }
    }
}

/// Midpoint circle of radius `r` (Foley & van Dam §3.3), all eight octants.
fn circle(fb: &mut Framebuffer, cx: i64, cy: i64, r: i64, index: u8) {
    let (mut x, mut y, mut d) = (0, r, 1 - r);
    while x <= y {
        for (dx, dy) in [
            (x, y),
            (y, x),
            (-x, y),
            (-y, x),
            (x, -y),
            (y, -x),
            (-x, -y),
            (-y, -x),
        ] {
            fb.put(cx + dx, cy + dy, index);
        }
        if d < 0 {
            d += 2 * x + 3;
        } else {
            d += 2 * (x - y) + 5;
            y -= 1;
        }
        x += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pixels(kind: usize) -> Vec<(i64, i64)> {
        let mut fb = Framebuffer::new();
        draw_marker(&mut fb, kind, 20, 20, 1);
        let mut v = Vec::new();
        for y in 10..=30 {
            for x in 10..=30 {
                if fb.get(x, y) == Some(1) {
                    v.push((x - 20, y - 20));
                }
            }
        }
        v
    }

    #[test]
    fn every_marker_is_distinct_and_fits_its_box() {
        let all: Vec<_> = (0..MARKER_TYPES).map(pixels).collect();
        assert_eq!(all[0], vec![(0, 0)]);
        for (k, p) in all.iter().enumerate() {
            assert!(!p.is_empty());
            assert!(
                p.iter()
                    .all(|&(x, y)| x.abs() <= MARKER_HALF_SIZE && y.abs() <= MARKER_HALF_SIZE),
                "marker {k}"
            );
            for (j, q) in all.iter().enumerate().skip(k + 1) {
                assert_ne!(p, q, "markers {k} and {j}");
            }
        }
    }
}
