//! Iso-line value labels (issue 9 §3, "optionally labelled"; `--isoline-labels`): the value of
//! each iso-line written along it in the stroke font ([`scene::font`]), on a stretch of the line
//! that is long enough and nearly straight, turned to the line's direction (kept upright), with
//! the line cut open under the text; no two labels overlap, and none overlaps a region to avoid
//! (the colour bar, tap markers) or leaves the region the labels must stay in (the map area, or
//! the planform outline).
//!
//! Everything is in scene pixels (y up). For a line of arc length `S` and a label of text width
//! `w` (stroke-font advance, [`text_width`]) and cap height `h`:
//!
//! * the *window* is a stretch `[c − g/2, c + g/2]` of arc length `g = w + 2·`[`LABEL_PADDING`]
//!   centred at arc length `c`; the text is centred on the chord `AB` of the window, turned to
//!   its angle rounded to whole degrees in `(−90°, 90°]` (so it never reads upside down, and the
//!   4115's SET GRAPHTEXT ROTATION carries the angle exactly), and the window is cut out of the
//!   line;
//! * a window is *straight-ish* when its chord is at least [`MIN_CHORD_FRACTION`] of `g` and no
//!   vertex of the line inside it lies farther than [`STRAIGHTNESS`]`·h` from the chord;
//! * a line gets labels only when `S ≥` [`MIN_LINE_WINDOWS`]`·g`, and then
//!   `n = max(1, ⌊S / `[`LABEL_REPEAT`]`⌋)` labels aimed at arc lengths `(k + ½)·S/n`; each takes
//!   the valid window nearest its aim within its own share `[k·S/n, (k+1)·S/n]`, searched in
//!   steps of [`SEARCH_STEP`] px outwards from the aim, or is dropped when there is none;
//! * a window is *valid* when it is straight-ish, its padded text box (the text's rectangle grown
//!   by [`LABEL_PADDING`]) lies inside the allowed polygon, the box overlaps no region to avoid
//!   and no label placed before it (separating-axis test on the two rectangles), and no line
//!   crosses the text's *clear box* (the text's rectangle grown by [`CLEAR_MARGIN`]) — except
//!   the labelled line itself within [`LABEL_PADDING`] of the window, which is cut there (line
//!   segments are found through a uniform grid of [`BIN_SIZE`]-px bins);
//! * lines are labelled longest first (ties in input order), so crowded maps keep the labels of
//!   their long lines.

/// Width in pixels of `n` characters of cap height `h` in the stroke font (re-exported from
/// [`scene::font::text_width`]).
pub use scene::font::text_width;

/// Space between the text and the cut line ends, and around the text box for overlap tests,
/// pixels: more than the ≤ ½-terminal-unit shift of snapping the origin and quantising the size
/// (`scene::address`), so boxes that do not touch here do not touch on the screen either.
pub const LABEL_PADDING: f64 = 3.0;
/// Largest distance of the line from the label's chord, in cap heights: a quarter of the text
/// height keeps the text visibly on the line.
pub const STRAIGHTNESS: f64 = 0.25;
/// Smallest chord of a window per window length: a line that turns back inside the window is
/// not straight-ish even when it stays near the chord.
pub const MIN_CHORD_FRACTION: f64 = 0.95;
/// A line is labelled only when it is at least this many windows long (shorter lines are small
/// closed loops or stubs where a label would hide most of the line).
pub const MIN_LINE_WINDOWS: f64 = 2.0;
/// Arc length per label on long lines, pixels (about a third of the default 720-px map).
pub const LABEL_REPEAT: f64 = 300.0;
/// Step of the window search along a line, pixels.
pub const SEARCH_STEP: f64 = 2.0;
/// Margin around the text that no other line may enter, pixels: one pixel less than the
/// padding, so a line one pixel clear of the padded box's edge is never reported as crossing.
pub const CLEAR_MARGIN: f64 = LABEL_PADDING - 1.0;
/// Edge of the bins of the line-segment index, pixels (a few label heights).
pub const BIN_SIZE: f64 = 32.0;

/// Bins per side of the segment index at most: 512 × 32 px covers 16 384 px, the largest
/// canvas any sink draws, and bounds the index's memory whatever the coordinates.
const MAX_BINS_PER_SIDE: usize = 512;

/// Every line segment, binned on a uniform grid, with its line and arc-length range.
struct SegmentIndex {
    origin: (f64, f64),
    cols: usize,
    rows: usize,
    bins: Vec<Vec<(usize, usize)>>,
}

impl SegmentIndex {
    fn new(lines: &[(Vec<(f64, f64)>, String)]) -> Self {
        let pts = lines.iter().flat_map(|(l, _)| l.iter());
        let (mut x0, mut y0, mut x1, mut y1) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for p in pts.filter(|p| p.0.is_finite() && p.1.is_finite()) {
            (x0, y0, x1, y1) = (x0.min(p.0), y0.min(p.1), x1.max(p.0), y1.max(p.1));
        }
        if x0 > x1 {
            (x0, y0, x1, y1) = (0.0, 0.0, 0.0, 0.0);
        }
        // at most MAX_BINS_PER_SIDE a side (lines far outside any screen share the edge bins)
        let cols = (((x1 - x0) / BIN_SIZE).floor() as usize + 1).min(MAX_BINS_PER_SIDE);
        let rows = (((y1 - y0) / BIN_SIZE).floor() as usize + 1).min(MAX_BINS_PER_SIDE);
        let mut index = Self {
            origin: (x0, y0),
            cols,
            rows,
            bins: vec![Vec::new(); cols * rows],
        };
        for (i, (line, _)) in lines.iter().enumerate() {
            for j in 0..line.len().saturating_sub(1) {
                let (a, b) = (line[j], line[j + 1]);
                let (c0, r0) = index.cell(a.0.min(b.0), a.1.min(b.1));
                let (c1, r1) = index.cell(a.0.max(b.0), a.1.max(b.1));
                for r in r0..=r1 {
                    for c in c0..=c1 {
                        index.bins[r * cols + c].push((i, j));
                    }
                }
            }
        }
        index
    }

    fn cell(&self, x: f64, y: f64) -> (usize, usize) {
        let c = ((x - self.origin.0) / BIN_SIZE)
            .floor()
            .clamp(0.0, (self.cols - 1) as f64);
        let r = ((y - self.origin.1) / BIN_SIZE)
            .floor()
            .clamp(0.0, (self.rows - 1) as f64);
        (c as usize, r as usize)
    }

    /// The segments in the bins that the box's bounding box touches (some more than once).
    fn near(&self, corners: &[(f64, f64); 4]) -> impl Iterator<Item = (usize, usize)> + '_ {
        let xs = corners.iter().map(|p| p.0);
        let ys = corners.iter().map(|p| p.1);
        let (c0, r0) = self.cell(
            xs.clone().fold(f64::INFINITY, f64::min),
            ys.clone().fold(f64::INFINITY, f64::min),
        );
        let (c1, r1) = self.cell(
            xs.fold(f64::NEG_INFINITY, f64::max),
            ys.fold(f64::NEG_INFINITY, f64::max),
        );
        (r0..=r1).flat_map(move |r| {
            (c0..=c1).flat_map(move |c| self.bins[r * self.cols + c].iter().copied())
        })
    }
}

/// Whether segment `a`–`b` enters the rectangle `|x| ≤ ex, |y| ≤ ey` of the frame centred at
/// `centre` with axes `u`, `v` (Liang–Barsky clipping in that frame).
fn segment_enters(
    a: (f64, f64),
    b: (f64, f64),
    centre: (f64, f64),
    u: (f64, f64),
    v: (f64, f64),
    ex: f64,
    ey: f64,
) -> bool {
    let local = |p: (f64, f64)| {
        let d = (p.0 - centre.0, p.1 - centre.1);
        (d.0 * u.0 + d.1 * u.1, d.0 * v.0 + d.1 * v.1)
    };
    let (p, q) = (local(a), local(b));
    let d = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (num, den) in [
        (p.0 + ex, -d.0),
        (ex - p.0, d.0),
        (p.1 + ey, -d.1),
        (ey - p.1, d.1),
    ] {
        // p + t·d is on the inner side of this edge where den·t ≤ num
        if den == 0.0 {
            if num < 0.0 {
                return false;
            }
        } else {
            let t = num / den;
            if den < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    t0 <= t1
}

/// An axis-aligned rectangle in scene pixels (`x0 ≤ x1`, `y0 ≤ y1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left.
    pub x0: f64,
    /// Bottom.
    pub y0: f64,
    /// Right.
    pub x1: f64,
    /// Top.
    pub y1: f64,
}

impl Rect {
    fn corners(&self) -> [(f64, f64); 4] {
        [
            (self.x0, self.y0),
            (self.x1, self.y0),
            (self.x1, self.y1),
            (self.x0, self.y1),
        ]
    }
}

/// One placed label.
#[derive(Debug, Clone, PartialEq)]
pub struct IsolineLabel {
    /// Index of the labelled line in the input.
    pub line: usize,
    /// The text.
    pub text: String,
    /// Lower-left corner of the first character cell (on the baseline), pixels.
    pub origin: (f64, f64),
    /// Rotation, whole degrees in `(−90, 90]`, counter-clockwise.
    pub rotation_degrees: f64,
    /// Centre of the text, pixels (the midpoint of the window's chord).
    pub centre: (f64, f64),
    /// The padded text box, counter-clockwise from the lower-left corner.
    pub padded_box: [(f64, f64); 4],
    /// Arc-length interval of the line cut out under the text.
    pub gap: (f64, f64),
}

/// Cumulative arc length at each vertex.
fn arc_lengths(line: &[(f64, f64)]) -> Vec<f64> {
    let mut s = Vec::with_capacity(line.len());
    let mut acc = 0.0;
    for (k, p) in line.iter().enumerate() {
        if k > 0 {
            let q = line[k - 1];
            acc += (p.0 - q.0).hypot(p.1 - q.1);
        }
        s.push(acc);
    }
    s
}

/// The point at arc length `t` (clamped to the line).
fn point_at(line: &[(f64, f64)], s: &[f64], t: f64) -> (f64, f64) {
    let k = s.partition_point(|&v| v <= t);
    if k == 0 {
        return line[0];
    }
    if k >= line.len() {
        return line[line.len() - 1];
    }
    let (a, b) = (line[k - 1], line[k]);
    let len = s[k] - s[k - 1];
    let f = if len > 0.0 { (t - s[k - 1]) / len } else { 0.0 };
    (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1))
}

/// Even-odd point-in-polygon test.
fn inside_polygon(p: (f64, f64), poly: &[(f64, f64)]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.1 > p.1) != (b.1 > p.1) {
            let x = a.0 + (p.1 - a.1) / (b.1 - a.1) * (b.0 - a.0);
            if p.0 < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Whether two convex quadrilaterals overlap (separating-axis theorem; touching counts).
pub fn boxes_overlap(a: &[(f64, f64); 4], b: &[(f64, f64); 4]) -> bool {
    let separated_along = |poly: &[(f64, f64); 4]| {
        (0..4).any(|i| {
            let (p, q) = (poly[i], poly[(i + 1) % 4]);
            let axis = (q.1 - p.1, p.0 - q.0);
            let proj = |r: &[(f64, f64); 4]| {
                r.iter()
                    .map(|v| v.0 * axis.0 + v.1 * axis.1)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
                        (lo.min(d), hi.max(d))
                    })
            };
            let (a0, a1) = proj(a);
            let (b0, b1) = proj(b);
            a1 < b0 || b1 < a0
        })
    };
    !(separated_along(a) || separated_along(b))
}

/// Place the labels of `lines` (each a polyline in pixels with its text) with cap height
/// `height`, inside the polygon `allowed`, away from `avoid` (module docs).
pub fn place_labels(
    lines: &[(Vec<(f64, f64)>, String)],
    height: f64,
    allowed: &[(f64, f64)],
    avoid: &[Rect],
) -> Vec<IsolineLabel> {
    let avoid_boxes: Vec<[(f64, f64); 4]> = avoid.iter().map(Rect::corners).collect();
    let lengths: Vec<Vec<f64>> = lines.iter().map(|(l, _)| arc_lengths(l)).collect();
    let index = SegmentIndex::new(lines);
    let crosses = |label: &IsolineLabel| {
        let (sin, cos) = label.rotation_degrees.to_radians().sin_cos();
        let (u, v) = ((cos, sin), (-sin, cos));
        let w = text_width(label.text.chars().count(), height);
        let (ex, ey) = (w / 2.0 + CLEAR_MARGIN, height / 2.0 + CLEAR_MARGIN);
        let (g0, g1) = (label.gap.0 - LABEL_PADDING, label.gap.1 + LABEL_PADDING);
        index.near(&label.padded_box).any(|(i, j)| {
            let s = &lengths[i];
            if i == label.line && s[j + 1] >= g0 && s[j] <= g1 {
                return false; // the labelled line near its cut
            }
            let l = &lines[i].0;
            segment_enters(l[j], l[j + 1], label.centre, u, v, ex, ey)
        })
    };
    let total = |i: usize| lengths[i].last().copied().unwrap_or(0.0);
    let mut order: Vec<usize> = (0..lines.len()).collect();
    order.sort_by(|&a, &b| total(b).total_cmp(&total(a)).then(a.cmp(&b)));
    let mut placed: Vec<IsolineLabel> = Vec::new();
    for i in order {
        let (line, text) = (&lines[i].0, &lines[i].1);
        let s = &lengths[i];
        let length = total(i);
        let w = text_width(text.chars().count(), height);
        let window = w + 2.0 * LABEL_PADDING;
        if text.is_empty() || line.len() < 2 || length < MIN_LINE_WINDOWS * window {
            continue;
        }
        let n = ((length / LABEL_REPEAT).floor() as usize).max(1);
        let share = length / n as f64;
        for k in 0..n {
            let aim = (k as f64 + 0.5) * share;
            let lo = (k as f64 * share).max(window / 2.0);
            let hi = ((k + 1) as f64 * share).min(length - window / 2.0);
            let steps = (share / SEARCH_STEP).ceil() as i64;
            let found = (0..=steps)
                .flat_map(|d| {
                    let off = d as f64 * SEARCH_STEP;
                    [aim + off, aim - off]
                        .into_iter()
                        .take(if d == 0 { 1 } else { 2 })
                })
                .filter(|&c| c >= lo && c <= hi)
                .find_map(|c| {
                    let label = candidate(line, s, c, window, w, height, text, i)?;
                    let ok = label.padded_box.iter().all(|&p| inside_polygon(p, allowed))
                        && !avoid_boxes
                            .iter()
                            .any(|b| boxes_overlap(b, &label.padded_box))
                        && !placed
                            .iter()
                            .any(|o| boxes_overlap(&o.padded_box, &label.padded_box))
                        && !crosses(&label);
                    ok.then_some(label)
                });
            if let Some(label) = found {
                placed.push(label);
            }
        }
    }
    placed
}

/// The label in the window centred at arc length `c`, if the window is straight-ish.
#[allow(clippy::too_many_arguments)]
fn candidate(
    line: &[(f64, f64)],
    s: &[f64],
    c: f64,
    window: f64,
    w: f64,
    h: f64,
    text: &str,
    index: usize,
) -> Option<IsolineLabel> {
    let (s0, s1) = (c - window / 2.0, c + window / 2.0);
    let (a, b) = (point_at(line, s, s0), point_at(line, s, s1));
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let chord = dx.hypot(dy);
    if chord < MIN_CHORD_FRACTION * window {
        return None;
    }
    let tolerance = STRAIGHTNESS * h;
    let first = s.partition_point(|&v| v <= s0);
    let last = s.partition_point(|&v| v < s1);
    for p in &line[first..last] {
        let off = ((p.0 - a.0) * dy - (p.1 - a.1) * dx).abs() / chord;
        if off > tolerance {
            return None;
        }
    }
    let mut degrees = dy.atan2(dx).to_degrees().round();
    if degrees > 90.0 {
        degrees -= 180.0;
    } else if degrees <= -90.0 {
        degrees += 180.0;
    }
    let (sin, cos) = degrees.to_radians().sin_cos();
    let (u, v) = ((cos, sin), (-sin, cos));
    let centre = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
    let at = |along: f64, across: f64| {
        (
            centre.0 + along * u.0 + across * v.0,
            centre.1 + along * u.1 + across * v.1,
        )
    };
    let (hw, hh, pad) = (w / 2.0, h / 2.0, LABEL_PADDING);
    Some(IsolineLabel {
        line: index,
        text: text.to_string(),
        origin: at(-hw, -hh),
        rotation_degrees: degrees,
        centre,
        padded_box: [
            at(-hw - pad, -hh - pad),
            at(hw + pad, -hh - pad),
            at(hw + pad, hh + pad),
            at(-hw - pad, hh + pad),
        ],
        gap: (s0, s1),
    })
}

/// `line` with the arc-length intervals `gaps` cut out: the pieces left, each with at least two
/// points. A closed line (first point = last) with gaps is rejoined across its start, so it
/// yields one piece per gap.
pub fn cut_line(line: &[(f64, f64)], gaps: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    if gaps.is_empty() || line.len() < 2 {
        return vec![line.to_vec()];
    }
    let s = arc_lengths(line);
    let length = s[s.len() - 1];
    let mut gaps = gaps.to_vec();
    gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
    // the kept intervals between the gaps
    let mut keep = Vec::new();
    let mut from = 0.0;
    for &(g0, g1) in &gaps {
        if g0 > from {
            keep.push((from, g0));
        }
        from = from.max(g1);
    }
    if from < length {
        keep.push((from, length));
    }
    let piece = |(t0, t1): (f64, f64)| {
        let mut p = vec![point_at(line, &s, t0)];
        let first = s.partition_point(|&v| v <= t0);
        let last = s.partition_point(|&v| v < t1);
        p.extend_from_slice(&line[first..last.max(first)]);
        p.push(point_at(line, &s, t1));
        p
    };
    let mut pieces: Vec<Vec<(f64, f64)>> = keep.iter().map(|&k| piece(k)).collect();
    let closed = line[0] == line[line.len() - 1];
    let starts_kept = keep.first().is_some_and(|k| k.0 == 0.0);
    let ends_kept = keep.last().is_some_and(|k| k.1 == length);
    if closed && pieces.len() >= 2 && starts_kept && ends_kept {
        let head = pieces.remove(0);
        if let Some(tail) = pieces.last_mut() {
            tail.extend_from_slice(&head[1..]);
        }
    }
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<(f64, f64)> {
        vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    }

    #[test]
    fn a_long_straight_line_gets_labels_at_its_shares() {
        let line: Vec<(f64, f64)> = (0..=60).map(|k| (10.0 * f64::from(k), 100.0)).collect();
        let labels = place_labels(
            &[(line.clone(), "1.5".into())],
            10.0,
            &square(-10.0, 0.0, 700.0, 200.0),
            &[],
        );
        // 600 px: two labels, centred at 150 and 450
        assert_eq!(labels.len(), 2);
        for (l, want) in labels.iter().zip([150.0, 450.0]) {
            assert!((l.centre.0 - want).abs() < 1e-9 && (l.centre.1 - 100.0).abs() < 1e-9);
            assert_eq!(l.rotation_degrees, 0.0);
            let g = l.gap.1 - l.gap.0;
            assert!((g - (text_width(3, 10.0) + 2.0 * LABEL_PADDING)).abs() < 1e-9);
        }
        let pieces = cut_line(&line, &labels.iter().map(|l| l.gap).collect::<Vec<_>>());
        assert_eq!(pieces.len(), 3);
        assert_eq!(pieces[0][0], (0.0, 100.0));
        assert_eq!(*pieces[2].last().unwrap(), (600.0, 100.0));
        assert!((pieces[0].last().unwrap().0 - labels[0].gap.0).abs() < 1e-9);
    }

    #[test]
    fn text_reads_upright_whatever_the_line_direction() {
        for (dir, want) in [
            ((1.0, 0.0), 0.0),
            ((-1.0, 0.0), 0.0),
            ((0.0, -1.0), 90.0),
            ((0.0, 1.0), 90.0),
            ((-1.0, -1.0), 45.0),
            ((1.0, -1.0), -45.0),
        ] {
            let line: Vec<(f64, f64)> = (0..=40)
                .map(|k| {
                    (
                        300.0 + 5.0 * f64::from(k) * dir.0,
                        300.0 + 5.0 * f64::from(k) * dir.1,
                    )
                })
                .collect();
            let labels = place_labels(
                &[(line, "-0.25".into())],
                10.0,
                &square(0.0, 0.0, 600.0, 600.0),
                &[],
            );
            assert_eq!(labels.len(), 1, "{dir:?}");
            assert_eq!(labels[0].rotation_degrees, want, "{dir:?}");
        }
    }

    #[test]
    fn short_bent_or_crowded_lines_get_no_label() {
        let allowed = square(0.0, 0.0, 1000.0, 1000.0);
        // too short: 40 px for a 4-character label of height 10 (window ≈ 37 px)
        let short = vec![(100.0, 100.0), (140.0, 100.0)];
        assert!(place_labels(&[(short, "1.25".into())], 10.0, &allowed, &[]).is_empty());
        // a zig-zag with 8-px teeth every 10 px is never straight within 2.5 px
        let zig: Vec<(f64, f64)> = (0..=50)
            .map(|k| (100.0 + 10.0 * f64::from(k), 200.0 + 8.0 * f64::from(k % 2)))
            .collect();
        assert!(place_labels(&[(zig, "1.25".into())], 10.0, &allowed, &[]).is_empty());
        // a line along an avoided rectangle, and one leaving the allowed area
        let line: Vec<(f64, f64)> = (0..=20)
            .map(|k| (100.0 + 10.0 * f64::from(k), 500.0))
            .collect();
        let bar = Rect {
            x0: 0.0,
            y0: 490.0,
            x1: 1000.0,
            y1: 510.0,
        };
        assert!(place_labels(&[(line.clone(), "1".into())], 10.0, &allowed, &[bar]).is_empty());
        let low = square(0.0, 0.0, 1000.0, 502.0);
        assert!(place_labels(&[(line, "1".into())], 10.0, &low, &[]).is_empty());
    }

    #[test]
    fn parallel_close_lines_do_not_get_overlapping_labels() {
        let lines: Vec<(Vec<(f64, f64)>, String)> = (0..6)
            .map(|j| {
                let y = 100.0 + 12.0 * f64::from(j);
                (
                    (0..=20).map(|k| (100.0 + 10.0 * f64::from(k), y)).collect(),
                    format!("{j}"),
                )
            })
            .collect();
        let labels = place_labels(&lines, 10.0, &square(0.0, 0.0, 1000.0, 1000.0), &[]);
        assert!(!labels.is_empty());
        for (a, la) in labels.iter().enumerate() {
            for lb in &labels[a + 1..] {
                assert!(!boxes_overlap(&la.padded_box, &lb.padded_box));
            }
        }
    }

    #[test]
    fn a_closed_loop_cut_once_stays_one_piece() {
        let ring: Vec<(f64, f64)> = (0..=72)
            .map(|k| {
                let a = f64::from(k % 72) * 5f64.to_radians();
                (500.0 + 100.0 * a.cos(), 500.0 + 100.0 * a.sin())
            })
            .collect();
        let pieces = cut_line(&ring, &[(100.0, 140.0)]);
        assert_eq!(pieces.len(), 1);
        let p = &pieces[0];
        let s = arc_lengths(p);
        let want = arc_lengths(&ring).last().unwrap() - 40.0;
        assert!((s.last().unwrap() - want).abs() < 1e-6);
        // a gap at the very start: one piece, no rejoin needed
        assert_eq!(cut_line(&ring, &[(0.0, 30.0)]).len(), 1);
    }

    #[test]
    fn segments_entering_a_turned_rectangle() {
        let (c, u, v) = ((10.0, 10.0), (1.0, 0.0), (0.0, 1.0));
        assert!(segment_enters((0.0, 10.0), (20.0, 10.0), c, u, v, 2.0, 1.0));
        assert!(!segment_enters(
            (0.0, 12.0),
            (20.0, 12.0),
            c,
            u,
            v,
            2.0,
            1.0
        ));
        assert!(!segment_enters((0.0, 0.0), (7.0, 9.0), c, u, v, 2.0, 1.0));
        assert!(segment_enters(
            (10.5, 10.2),
            (10.6, 10.3),
            c,
            u,
            v,
            2.0,
            1.0
        )); // inside
        // turned by 45°: the box's corner region
        let r = std::f64::consts::FRAC_1_SQRT_2;
        let (u, v) = ((r, r), (-r, r));
        assert!(segment_enters((9.0, 11.5), (11.0, 11.5), c, u, v, 2.0, 1.0));
        assert!(!segment_enters((12.0, 9.0), (14.0, 9.0), c, u, v, 2.0, 1.0));
    }

    #[test]
    fn a_line_crossing_the_text_blocks_the_label() {
        let allowed = square(0.0, 0.0, 1000.0, 1000.0);
        let labelled: Vec<(f64, f64)> = (0..=20)
            .map(|k| (100.0 + 10.0 * f64::from(k), 500.0))
            .collect();
        // a vertical line through the whole stretch every 8 px (the clear box is 10.6 px wide):
        // no window is clear
        let mut lines = vec![(labelled.clone(), "1".to_string())];
        for k in 0..26 {
            let x = 100.0 + 8.0 * f64::from(k);
            lines.push((vec![(x, 400.0), (x, 450.0), (x, 550.0)], String::new()));
        }
        assert!(place_labels(&lines, 10.0, &allowed, &[]).is_empty());
        // one crossing at the aim: the label moves off it
        let lines = vec![
            (labelled, "1".to_string()),
            (vec![(200.0, 400.0), (200.0, 600.0)], String::new()),
        ];
        let l = place_labels(&lines, 10.0, &allowed, &[]);
        assert_eq!(l.len(), 1);
        let half = text_width(1, 10.0) / 2.0 + CLEAR_MARGIN;
        assert!((l[0].centre.0 - 200.0).abs() > half, "{:?}", l[0].centre);
        assert!((l[0].centre.0 - 200.0).abs() <= half + SEARCH_STEP);
    }

    proptest::proptest! {
        /// Arcs of random circles (any radius, start, sweep) and random straight lines: placed
        /// labels never overlap each other or the avoided rectangle, stay inside the allowed
        /// square, sit on straight-ish windows of their own line, and cutting the gaps out
        /// removes exactly their arc length.
        #[test]
        fn placements_keep_every_rule(
            arcs in proptest::collection::vec(
                (100.0..700.0f64, 100.0..700.0f64, 20.0..600.0f64, 0.0..6.3f64, 0.2..6.3f64),
                1..8,
            ),
            bar_x in 0.0..800.0f64,
        ) {
            let lines: Vec<(Vec<(f64, f64)>, String)> = arcs
                .iter()
                .enumerate()
                .map(|(k, &(cx, cy, r, a0, sweep))| {
                    let n = ((r * sweep / 4.0).ceil() as usize).max(2);
                    let pts = (0..=n)
                        .map(|i| {
                            let a = a0 + sweep * i as f64 / n as f64;
                            (cx + r * a.cos(), cy + r * a.sin())
                        })
                        .collect();
                    (pts, format!("{:.2}", k as f64 * 0.37 - 1.0))
                })
                .collect();
            let allowed = square(50.0, 50.0, 750.0, 750.0);
            let bar = Rect { x0: bar_x, y0: 0.0, x1: bar_x + 30.0, y1: 800.0 };
            let labels = place_labels(&lines, 11.0, &allowed, &[bar]);
            for (i, l) in labels.iter().enumerate() {
                proptest::prop_assert!(l.padded_box.iter().all(|&p| inside_polygon(p, &allowed)));
                proptest::prop_assert!(!boxes_overlap(&bar.corners(), &l.padded_box));
                for o in &labels[i + 1..] {
                    proptest::prop_assert!(!boxes_overlap(&o.padded_box, &l.padded_box));
                }
                proptest::prop_assert!(l.rotation_degrees > -90.0 && l.rotation_degrees <= 90.0);
                proptest::prop_assert_eq!(l.rotation_degrees, l.rotation_degrees.round());
                let want = text_width(l.text.chars().count(), 11.0) + 2.0 * LABEL_PADDING;
                proptest::prop_assert!((l.gap.1 - l.gap.0 - want).abs() < 1e-9);
            }
            for (k, (line, _)) in lines.iter().enumerate() {
                let gaps: Vec<(f64, f64)> =
                    labels.iter().filter(|l| l.line == k).map(|l| l.gap).collect();
                let total = *arc_lengths(line).last().unwrap();
                let kept: f64 = cut_line(line, &gaps)
                    .iter()
                    .map(|p| *arc_lengths(p).last().unwrap())
                    .sum();
                let cut: f64 = gaps.iter().map(|g| g.1 - g.0).sum();
                proptest::prop_assert!((kept - (total - cut)).abs() < 1e-6, "{} vs {}", kept, total - cut);
            }
        }
    }

    #[test]
    fn rectangles_overlap_by_separating_axes() {
        let a = [(0.0, 0.0), (10.0, 0.0), (10.0, 5.0), (0.0, 5.0)];
        let b = [(9.0, 4.0), (20.0, 4.0), (20.0, 9.0), (9.0, 9.0)];
        let c = [(11.0, 0.0), (20.0, 0.0), (20.0, 5.0), (11.0, 5.0)];
        assert!(boxes_overlap(&a, &b));
        assert!(!boxes_overlap(&a, &c));
        // a diamond whose bounding box overlaps but which does not
        let d = [(12.0, 4.0), (15.0, 7.0), (12.0, 10.0), (9.0, 7.0)];
        assert!(!boxes_overlap(&a, &d));
    }
}
