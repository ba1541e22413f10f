//! Iso-line labels (`--isoline-labels`, `contour::labels`) on synthetic grids: the expected
//! count, texts, positions and angles on a ramp whose iso-lines are known exactly; the lines cut
//! open under the text; and on a crowded field, drawn pixels checked directly: no two labels
//! share a pixel, no label touches the colour bar or leaves the map, no iso-line pixel lies on a
//! label's pixels.

use std::collections::HashSet;

use contour::map::{BAR_GAP, ISOLINE_LABEL_HEIGHT, MAP_LEFT};
use contour::{ContourOptions, LevelChoice, contour_map};
use interp::{Grid, linspace};
use scene::{Primitive, Scene, TextLabel};

pub fn options(levels: LevelChoice, range: Option<(f64, f64)>, size: (u32, u32)) -> ContourOptions {
    ContourOptions {
        levels,
        range,
        palette: scene::palette::DIVERGING,
        size,
        isolines: true,
        isoline_labels: true,
        taps: Vec::new(),
        planform: None,
        title: "P".into(),
        x_label: "x".into(),
        y_label: "y".into(),
    }
}

/// The pixels a label's strokes cover, exactly as `Scene::render_indices` draws them.
pub fn label_pixels(t: &TextLabel) -> HashSet<(i64, i64)> {
    let mut px = HashSet::new();
    let (origin, style) = scene::address::label_text_style(t).expect("label on the screen");
    let origin = (f64::from(origin.0), f64::from(origin.1));
    scene::font::layout_text(origin, &style, &scene::address::label_bytes(t), |stroke| {
        let mut prev = None;
        for q in stroke.iter().map(|&q| scene::address::terminal_to_pixel(q)) {
            scene::bresenham(prev.unwrap_or(q), q, |x, y| {
                px.insert((x, y));
            });
            prev = Some(q);
        }
    });
    px
}

pub fn texts(scene: &Scene) -> Vec<&TextLabel> {
    scene
        .items
        .iter()
        .filter_map(|i| match i {
            Primitive::Text(t) => Some(t),
            _ => None,
        })
        .collect()
}

#[test]
fn a_ramp_gets_two_labels_on_each_straight_iso_line_at_the_expected_places() {
    // z = x on [0, 1]²: iso-lines at 0.25, 0.5, 0.75 are vertical lines across the 600-px map
    let g = Grid::from_fn(linspace(0.0, 1.0, 11), linspace(0.0, 1.0, 9), |x, _| x).unwrap();
    let map = contour_map(
        &g,
        &options(LevelChoice::Count(4), Some((0.0, 1.0)), (600, 600)),
    )
    .unwrap();
    assert_eq!(map.isoline_count, 3);
    // 600 px of line per 300 px of LABEL_REPEAT: two labels per line, at 150 and 450 px along
    assert_eq!(map.labels.len(), 6);
    let (lf, bf) = (f64::from(map.origin.0), f64::from(map.origin.1));
    assert_eq!(map.origin.0, MAP_LEFT);
    let mut got: Vec<(String, i64, i64, f64)> = map
        .labels
        .iter()
        .map(|l| {
            (
                l.text.clone(),
                (l.centre.0 - lf).round() as i64,
                (l.centre.1 - bf).round() as i64,
                l.rotation_degrees,
            )
        })
        .collect();
    got.sort_by_key(|a| (a.1, a.2));
    let want: Vec<(String, i64, i64, f64)> = [("0.25", 150), ("0.50", 300), ("0.75", 450)]
        .iter()
        .flat_map(|&(t, x)| [(t.to_string(), x, 150, 90.0), (t.to_string(), x, 450, 90.0)])
        .collect();
    assert_eq!(got, want);
    for l in &map.labels {
        // exactly on the line, centred on the aim
        let x = lf + 600.0 * l.text.parse::<f64>().unwrap();
        assert!((l.centre.0 - x).abs() < 1e-9, "{l:?}");
        let gap = l.gap.1 - l.gap.0;
        let want = contour::labels::text_width(4, ISOLINE_LABEL_HEIGHT)
            + 2.0 * contour::labels::LABEL_PADDING;
        assert!((gap - want).abs() < 1e-9);
    }
    // the scene's texts are the labels (plus the axis and bar labels, all unrotated but the y
    // axis title), origins snapped within half a terminal unit
    let turned: Vec<&TextLabel> = texts(&map.scene)
        .into_iter()
        .filter(|t| t.height == ISOLINE_LABEL_HEIGHT)
        .collect();
    assert_eq!(turned.len(), 6);
    for (t, l) in turned.iter().zip(&map.labels) {
        assert_eq!(t.text, l.text);
        assert_eq!(t.rotation_degrees, 90.0);
        assert!((t.origin.x - l.origin.0).abs() <= 0.5 && (t.origin.y - l.origin.1).abs() <= 0.5);
    }
    // each vertical line is cut into three pieces, the cuts at the labels' gaps
    let pieces: Vec<&scene::Polyline> = map
        .scene
        .items
        .iter()
        .filter_map(|i| match i {
            Primitive::Polyline(p) => Some(p),
            _ => None,
        })
        .filter(|p| {
            p.points.iter().all(|q| {
                [150.0, 300.0, 450.0]
                    .iter()
                    .any(|&x| (q.x - lf - x).abs() < 0.5)
                    && q.y > bf - 1.0
                    && q.y < bf + 601.0
            })
        })
        .collect();
    assert_eq!(pieces.len(), 9);
    for p in &pieces {
        let (y0, y1) = (p.points[0].y - bf, p.points[p.points.len() - 1].y - bf);
        let (lo, hi) = (y0.min(y1), y0.max(y1));
        // no piece runs through a label's gap (150 ± 19.7 or 450 ± 19.7 px)
        for c in [150.0, 450.0] {
            assert!(hi < c - 15.0 || lo > c + 15.0, "piece {lo}..{hi} over {c}");
        }
    }
}

#[test]
fn without_the_flag_the_lines_are_whole_and_unlabelled() {
    let g = Grid::from_fn(linspace(0.0, 1.0, 11), linspace(0.0, 1.0, 9), |x, _| x).unwrap();
    let mut o = options(LevelChoice::Count(4), Some((0.0, 1.0)), (600, 600));
    o.isoline_labels = false;
    let plain = contour_map(&g, &o).unwrap();
    assert!(plain.labels.is_empty());
    o.isoline_labels = true;
    let labelled = contour_map(&g, &o).unwrap();
    // the labelled scene is the plain one with the lines cut and the labels added
    let count = |s: &Scene| {
        (
            s.items
                .iter()
                .filter(|i| matches!(i, Primitive::Polyline(_)))
                .count(),
            texts(s).len(),
        )
    };
    let (pl, pt) = count(&plain.scene);
    let (ll, lt) = count(&labelled.scene);
    assert_eq!((ll, lt), (pl + 6, pt + 6));
}

#[test]
fn crowded_labels_never_share_pixels_with_each_other_the_bar_or_other_lines() {
    let f = |x: f64, y: f64| (3.0 * x).sin() * (2.0 * y).cos() + 0.3 * x * y;
    let g = Grid::from_fn(linspace(0.0, 2.0, 41), linspace(-1.0, 1.0, 41), f).unwrap();
    let fine = interp::refine(&g, 4, 4).unwrap();
    let (w, h) = (500u32, 420u32);
    let map = contour_map(&fine, &options(LevelChoice::Count(30), None, (w, h))).unwrap();
    assert!(map.isoline_count >= 29, "{}", map.isoline_count);
    assert!(map.labels.len() >= 10, "{} labels", map.labels.len());
    let labels: Vec<&TextLabel> = texts(&map.scene)
        .into_iter()
        .filter(|t| t.height == ISOLINE_LABEL_HEIGHT)
        .collect();
    assert_eq!(labels.len(), map.labels.len());
    let pixels: Vec<HashSet<(i64, i64)>> = labels.iter().map(|t| label_pixels(t)).collect();
    let (l, b) = (i64::from(map.origin.0), i64::from(map.origin.1));
    let bar_left = i64::from(MAP_LEFT + w + BAR_GAP);
    for (i, p) in pixels.iter().enumerate() {
        for q in p {
            assert!(
                q.0 > l && q.0 < l + i64::from(w) && q.1 > b && q.1 < b + i64::from(h),
                "{:?} leaves the map at {q:?}",
                labels[i].text
            );
            assert!(q.0 < bar_left, "on the colour bar");
        }
        for (j, o) in pixels.iter().enumerate().skip(i + 1) {
            assert!(
                p.is_disjoint(o),
                "labels {:?} and {:?} share pixels",
                labels[i].text,
                labels[j].text
            );
        }
    }
    // every iso-line pixel (the cut lines, as the direct render draws them) is off every label
    let mut line_px = HashSet::new();
    for item in &map.scene.items {
        if let Primitive::Polyline(p) = item {
            for s in p.points.windows(2) {
                let r = |q: scene::Point| (q.x.round() as i64, q.y.round() as i64);
                scene::bresenham(r(s[0]), r(s[1]), |x, y| {
                    line_px.insert((x, y));
                });
            }
        }
    }
    for (t, p) in labels.iter().zip(&pixels) {
        assert!(p.is_disjoint(&line_px), "a line runs through {:?}", t.text);
    }
}
