//! Ticks, tick labels and titles along the edges of a projected axes box: the placement rules
//! the mesh's axes box (`mesh::axes`) and the volume pictures' (`volume::axes`) share. The
//! caller chooses, for each axis, the edge that carries its ticks and the outward direction on
//! screen; this module places the marks and labels and resolves overlaps.
//!
//! * **Ticks**: at each value, a mark [`TICK_LENGTH`] px long from the edge point outward. The
//!   label (horizontal text of the given cap height, [`decimals_for`]-style decimals chosen by
//!   the caller) is centred beyond the mark's end so that its box stays [`LABEL_GAP`] px clear
//!   of it.
//! * **Titles**: beyond the labels, off the middle of the edge along the same direction, moved
//!   out by half text heights (at most [`TITLE_TRIES`] times) until [`TITLE_GAP`] px clear of
//!   every label.
//! * **No overlaps**: labels are kept per axis every k-th tick for the smallest k with no two of
//!   that axis's labels (boxes grown by [`LABEL_GAP`]) overlapping; then a label or title that
//!   overlaps one kept before it (axes in order; labels before titles) is dropped.
//!
//! Coordinates are scene pixels (y up); a [`TextLabel`]'s origin is its lower-left corner.
//!
//! [`decimals_for`]: crate::ticks::decimals_for

use crate::{Point, TextLabel};

/// Length of a tick mark, pixels.
pub const TICK_LENGTH: f64 = 8.0;
/// Clearance between a tick mark's end and its label, between neighbouring labels, and between
/// labels and a title, pixels.
pub const LABEL_GAP: f64 = 4.0;
/// Clearance between an axis title and every label, pixels (a little more than a text height,
/// so a title reads as apart from the numbers).
pub const TITLE_GAP: f64 = 16.0;
/// Steps of half a text height a title is moved outward at most to clear the labels.
pub const TITLE_TRIES: usize = 24;

/// One axis to label: its tick values, where each lies on screen, and which way is out.
pub struct AxisEdge<'a> {
    /// The tick values, in order.
    pub values: Vec<f64>,
    /// Decimals of the labels.
    pub decimals: usize,
    /// The screen point (pixels) of a value on the edge that carries the ticks.
    pub at: Box<dyn Fn(f64) -> (f64, f64) + 'a>,
    /// Unit screen direction the marks and labels point to.
    pub outward: (f64, f64),
    /// The axis's value range (its title sits at the middle).
    pub range: (f64, f64),
    /// The axis title (empty: none).
    pub title: String,
}

/// One labelled tick.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisTick {
    /// The axis's position in the list given to [`label_axes`].
    pub axis: usize,
    /// The data value.
    pub value: f64,
    /// The tick's point on its edge, pixels.
    pub at: (f64, f64),
    /// The mark, from `at` outward.
    pub mark: [(f64, f64); 2],
    /// The label (horizontal text); `None` when it was dropped for an overlap.
    pub label: Option<TextLabel>,
}

/// Half the text box's width and height, pixels.
fn half_size(text: &str, h: f64) -> (f64, f64) {
    (
        crate::font::text_width(text.chars().count(), h) / 2.0,
        h / 2.0,
    )
}

/// Distance from a box's centre to its edge along unit direction `d`.
fn extent_along(half: (f64, f64), d: (f64, f64)) -> f64 {
    let ex = if d.0.abs() > 0.0 {
        half.0 / d.0.abs()
    } else {
        f64::INFINITY
    };
    let ey = if d.1.abs() > 0.0 {
        half.1 / d.1.abs()
    } else {
        f64::INFINITY
    };
    ex.min(ey)
}

/// A horizontal label of `text` centred at `c`.
fn label_at(text: &str, c: (f64, f64), h: f64, color: u8) -> TextLabel {
    let half = half_size(text, h);
    TextLabel {
        origin: Point::new(c.0 - half.0, c.1 - half.1),
        height: h,
        rotation_degrees: 0.0,
        color,
        text: text.to_string(),
    }
}

/// A label's box `(x0, y0, x1, y1)` grown by `grow`.
pub fn label_box(l: &TextLabel, grow: f64) -> (f64, f64, f64, f64) {
    let (hw, hh) = half_size(&l.text, l.height);
    (
        l.origin.x - grow,
        l.origin.y - grow,
        l.origin.x + 2.0 * hw + grow,
        l.origin.y + 2.0 * hh + grow,
    )
}

fn overlap(a: (f64, f64, f64, f64), b: (f64, f64, f64, f64)) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Whether two labels (boxes grown by half the gap each) overlap.
pub fn labels_overlap(a: &TextLabel, b: &TextLabel) -> bool {
    overlap(label_box(a, LABEL_GAP / 2.0), label_box(b, LABEL_GAP / 2.0))
}

/// Place the ticks, labels and titles of `axes` (module docs); text of cap height `h` in colour
/// index `color`. Returns the ticks (axis order, then value order) and the titles kept.
pub fn label_axes(axes: &[AxisEdge<'_>], h: f64, color: u8) -> (Vec<AxisTick>, Vec<TextLabel>) {
    let mut ticks = Vec::new();
    let mut kept: Vec<TextLabel> = Vec::new();
    let mut title_candidates = Vec::new();
    for (k, axis) in axes.iter().enumerate() {
        let d = axis.outward;
        let mut placed = Vec::new();
        let mut candidates = Vec::new();
        for &v in &axis.values {
            let at = (axis.at)(v);
            let end = (at.0 + d.0 * TICK_LENGTH, at.1 + d.1 * TICK_LENGTH);
            let text = crate::ticks::format_number(v, axis.decimals);
            let r = extent_along(half_size(&text, h), d);
            let centre = (end.0 + d.0 * (LABEL_GAP + r), end.1 + d.1 * (LABEL_GAP + r));
            placed.push((v, at, [at, end]));
            candidates.push(label_at(&text, centre, h, color));
        }
        // every k-th label, the smallest k without overlaps on this axis
        let n = candidates.len();
        let every = (1..=n.max(1))
            .find(|&step| {
                let chosen: Vec<&TextLabel> = candidates.iter().step_by(step).collect();
                chosen
                    .iter()
                    .enumerate()
                    .all(|(i, a)| chosen[i + 1..].iter().all(|b| !labels_overlap(a, b)))
            })
            .unwrap_or(1);
        let mut deepest = 0.0f64;
        for (i, ((v, at, mark), l)) in placed.into_iter().zip(candidates).enumerate() {
            let keep = i % every == 0 && !kept.iter().any(|o| labels_overlap(o, &l));
            let label = keep.then(|| {
                let r = extent_along(half_size(&l.text, h), d);
                deepest = deepest.max(2.0 * r);
                kept.push(l.clone());
                l
            });
            ticks.push(AxisTick {
                axis: k,
                value: v,
                at,
                mark,
                label,
            });
        }
        // the title beyond the labels at the middle of the edge, moved out until it is
        // TITLE_GAP clear of every label
        let title = &axis.title;
        if !title.is_empty() {
            let at = (axis.at)(0.5 * (axis.range.0 + axis.range.1));
            let r = extent_along(half_size(title, h), d);
            let mut dist = TICK_LENGTH + LABEL_GAP + deepest + TITLE_GAP + r;
            let place =
                |dist: f64| label_at(title, (at.0 + d.0 * dist, at.1 + d.1 * dist), h, color);
            let clear = |t: &TextLabel| {
                let tb = label_box(t, TITLE_GAP / 2.0);
                !kept
                    .iter()
                    .any(|o| overlap(label_box(o, TITLE_GAP / 2.0), tb))
            };
            let mut t = place(dist);
            for _ in 0..TITLE_TRIES {
                if clear(&t) {
                    break;
                }
                dist += h / 2.0;
                t = place(dist);
            }
            title_candidates.push(t);
        }
    }
    let mut titles = Vec::new();
    for t in title_candidates {
        if !kept.iter().any(|o| labels_overlap(o, &t)) {
            kept.push(t.clone());
            titles.push(t);
        }
    }
    (ticks, titles)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn horizontal(values: Vec<f64>, title: &str) -> AxisEdge<'static> {
        AxisEdge {
            values,
            decimals: 0,
            at: Box::new(|v| (100.0 + 10.0 * v, 50.0)),
            outward: (0.0, -1.0),
            range: (0.0, 10.0),
            title: title.into(),
        }
    }

    #[test]
    fn marks_point_outward_and_labels_clear_them() {
        let (ticks, titles) = label_axes(&[horizontal(vec![0.0, 5.0, 10.0], "x")], 12.0, 7);
        assert_eq!(ticks.len(), 3);
        for t in &ticks {
            assert_eq!(t.mark, [t.at, (t.at.0, t.at.1 - TICK_LENGTH)]);
            let l = t.label.as_ref().expect("room for every label");
            let (x0, _, x1, y1) = label_box(l, 0.0);
            // centred on the tick, below the mark's end by the gap
            assert!((0.5 * (x0 + x1) - t.at.0).abs() < 1e-9);
            assert!((y1 - (t.at.1 - TICK_LENGTH - LABEL_GAP)).abs() < 1e-9);
            assert_eq!(l.color, 7);
        }
        assert_eq!(titles.len(), 1);
        let lowest_label = ticks
            .iter()
            .map(|t| label_box(t.label.as_ref().unwrap(), 0.0).1)
            .fold(f64::INFINITY, f64::min);
        assert!(label_box(&titles[0], 0.0).3 <= lowest_label - TITLE_GAP + 1e-9);
    }

    #[test]
    fn crowded_labels_are_thinned_and_never_overlap() {
        let values: Vec<f64> = (0..=100).map(f64::from).collect();
        let mut axis = horizontal(values, "");
        axis.at = Box::new(|v| (100.0 + 2.0 * v, 50.0));
        let (ticks, _) = label_axes(&[axis], 12.0, 1);
        let labels: Vec<&TextLabel> = ticks.iter().filter_map(|t| t.label.as_ref()).collect();
        assert!(labels.len() > 1 && labels.len() < 101);
        for (i, a) in labels.iter().enumerate() {
            for b in &labels[i + 1..] {
                assert!(!labels_overlap(a, b), "{a:?} overlaps {b:?}");
            }
        }
    }
}
