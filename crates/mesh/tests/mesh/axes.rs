//! The axes box (`mesh::axes`, `tunnelvis mesh --axes`) on synthetic grids: tick counts,
//! values, texts and positions against the viewing formulas of issue 10 computed here; the
//! edges drawn are those of the back faces; labels never share a pixel with each other or with
//! the mesh lines and stay on the canvas, from several views (from below and in perspective
//! too); without axes the scene is what it was.

use std::collections::HashSet;

use interp::{Grid, linspace};
use mesh::axes::{AxesOptions, TICK_LENGTH, axes_box};
use mesh::draw::{DrawOptions, LineKind, draw_mesh, fit_for};
use mesh::{Surface, View, visible_pieces};
use scene::{Primitive, TextLabel};

/// Positions agree to this many pixels: the same formulas evaluated in a different order.
const PIXEL_TOLERANCE: f64 = 1e-9;

fn tilted_plane() -> Grid {
    // z = 0.5·x on [0, 1] × [0, 2]
    Grid::from_fn(linspace(0.0, 1.0, 6), linspace(0.0, 2.0, 9), |x, _| 0.5 * x).unwrap()
}

fn two_bumps() -> Grid {
    crate::surfaces::two_bumps(25)
}

fn with_axes() -> DrawOptions {
    DrawOptions {
        axes: Some(AxesOptions::default()),
        ..DrawOptions::default()
    }
}

/// (u, v) of data point (x, y, z) by the formulas, orthographic, exaggeration 1.
fn uv(az: f64, el: f64, p: (f64, f64, f64)) -> (f64, f64) {
    let (st, ct) = az.to_radians().sin_cos();
    let (sp, cp) = el.to_radians().sin_cos();
    let u = -st * p.0 + ct * p.1;
    let v = -sp * ct * p.0 - sp * st * p.1 + cp * p.2;
    (u, v)
}

#[test]
fn ticks_sit_on_the_near_floor_edges_and_the_left_vertical_edge() {
    let (az, el) = (30.0, 25.0);
    let view = View::default();
    assert_eq!((view.azimuth_deg, view.elevation_deg), (az, el));
    let surface = Surface::new(&tilted_plane(), &view).unwrap();
    let opts = with_axes();
    let fit = fit_for(&surface, &opts).unwrap();
    let axes = axes_box(&surface, &fit, &AxesOptions::default(), 7).unwrap();
    let corners: Vec<(f64, f64)> = (0..8)
        .map(|k| {
            let p = (
                f64::from(k & 1),
                2.0 * f64::from((k >> 1) & 1),
                0.5 * f64::from((k >> 2) & 1),
            );
            let (u, v) = uv(az, el, p);
            fit.apply(u, v)
        })
        .collect();
    let outline = convex_hull(corners);
    // nice steps: x 0..1 by 0.2, y 0..2 by 0.5, z 0..0.5 by 0.1
    let values = |k: usize| -> Vec<f64> {
        axes.ticks
            .iter()
            .filter(|t| t.axis == k)
            .map(|t| t.value)
            .collect()
    };
    let close = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p - q).abs() < 1e-12)
    };
    assert!(
        close(&values(0), &[0.0, 0.2, 0.4, 0.6, 0.8, 1.0]),
        "{:?}",
        values(0)
    );
    assert!(
        close(&values(1), &[0.0, 0.5, 1.0, 1.5, 2.0]),
        "{:?}",
        values(1)
    );
    assert!(
        close(&values(2), &[0.0, 0.1, 0.2, 0.3, 0.4, 0.5]),
        "{:?}",
        values(2)
    );
    // θ = 30°, φ = 25°: e has positive x, y, z, so the floor z = 0 is the horizontal back face,
    // its near edges are y = 2 (x ticks) and x = 1 (y ticks); the leftmost vertical edge on
    // screen is at (x, y) = (1, 0) (u = −x·sinθ + y·cosθ is least there)
    for t in &axes.ticks {
        let p = match t.axis {
            0 => (t.value, 2.0, 0.0),
            1 => (1.0, t.value, 0.0),
            _ => (1.0, 0.0, t.value),
        };
        let (u, v) = uv(az, el, p);
        let want = fit.apply(u, v);
        assert!(
            (t.at.0 - want.0).abs() < PIXEL_TOLERANCE && (t.at.1 - want.1).abs() < PIXEL_TOLERANCE,
            "{t:?} vs {want:?}"
        );
        let m = t.mark;
        let len = (m[1].0 - m[0].0).hypot(m[1].1 - m[0].1);
        assert!((len - TICK_LENGTH).abs() < 1e-9);
        // outward: the mark's end lies outside the box's screen outline
        assert!(!strictly_inside(&outline, m[1]), "{t:?}");
    }
    for l in axes.labels() {
        assert!(
            label_pixels(l)
                .iter()
                .all(|&(x, y)| !strictly_inside(&outline, (x as f64, y as f64))),
            "{l:?} inside the box's outline"
        );
    }
    // every label shows its value; all are kept but z's 0.00, which would overlap y's 0.00 at
    // their shared corner (1, 0, 0) and is dropped (y comes first)
    let texts: Vec<&str> = axes
        .ticks
        .iter()
        .map(|t| t.label.as_ref().map_or("-", |l| l.text.as_str()))
        .collect();
    assert_eq!(
        texts,
        [
            "0.00", "0.20", "0.40", "0.60", "0.80", "1.00", "0.00", "0.50", "1.00", "1.50", "2.00",
            "-", "0.10", "0.20", "0.30", "0.40", "0.50"
        ]
    );
    assert_eq!(
        axes.titles
            .iter()
            .map(|t| t.text.as_str())
            .collect::<Vec<_>>(),
        ["x", "y", "z"]
    );
    // the box edges: pieces of the nine edges of the back faces x = 0, y = 0, z = 0 (none of
    // the three at the front corner (1, 2, 0.5)); the near floor edges y = 2 and x = 1 (on the
    // outline) are drawn whole (which parts the surface hides: `oracle.rs`)
    let back_edges = [
        ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0)),
        ((0.0, 0.0, 0.0), (0.0, 2.0, 0.0)),
        ((0.0, 0.0, 0.0), (0.0, 0.0, 0.5)),
        ((1.0, 0.0, 0.0), (1.0, 2.0, 0.0)),
        ((0.0, 2.0, 0.0), (1.0, 2.0, 0.0)),
        ((1.0, 0.0, 0.0), (1.0, 0.0, 0.5)),
        ((0.0, 2.0, 0.0), (0.0, 2.0, 0.5)),
        ((0.0, 0.0, 0.5), (1.0, 0.0, 0.5)),
        ((0.0, 0.0, 0.5), (0.0, 2.0, 0.5)),
    ];
    let px = |p: (f64, f64, f64)| {
        let (u, v) = uv(az, el, p);
        fit.apply(u, v)
    };
    let on = |q: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        let t = ((q.0 - a.0) * dx + (q.1 - a.1) * dy) / len2;
        let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
        (-1e-9..=1.0 + 1e-9).contains(&t) && (q.0 - cx).hypot(q.1 - cy) < 1e-6
    };
    let mut drawn_on = [0.0f64; 9];
    for e in &axes.edges {
        let k = back_edges
            .iter()
            .position(|&(a, b)| on(e[0], px(a), px(b)) && on(e[1], px(a), px(b)))
            .unwrap_or_else(|| panic!("{e:?} is on no back edge"));
        drawn_on[k] += (e[1].0 - e[0].0).hypot(e[1].1 - e[0].1);
    }
    for (k, &(a, b)) in back_edges.iter().enumerate() {
        let (pa, pb) = (px(a), px(b));
        let full = (pb.0 - pa.0).hypot(pb.1 - pa.1);
        assert!(drawn_on[k] <= full + 1e-6);
        if k == 3 || k == 4 {
            assert!((drawn_on[k] - full).abs() < 1e-6, "near edge {k} not whole");
        }
    }
}

/// The convex hull, counter-clockwise (Andrew's monotone chain).
fn convex_hull(mut p: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let points: Vec<(f64, f64)> = if pass == 0 {
            p.clone()
        } else {
            p.iter().rev().copied().collect()
        };
        for q in points {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// Inside the counter-clockwise convex polygon by more than half a pixel.
fn strictly_inside(poly: &[(f64, f64)], q: (f64, f64)) -> bool {
    (0..poly.len()).all(|i| {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        ((b.0 - a.0) * (q.1 - a.1) - (b.1 - a.1) * (q.0 - a.0)) / len > 0.5
    })
}

/// Pixels of a label as the renderer draws it.
fn label_pixels(t: &TextLabel) -> HashSet<(i64, i64)> {
    let mut px = HashSet::new();
    let (origin, style) = scene::address::label_text_style(t).expect("on the screen");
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

#[test]
fn labels_never_share_pixels_with_each_other_or_the_mesh() {
    let g = two_bumps();
    for v in [
        View::default(),
        View {
            azimuth_deg: -60.0,
            elevation_deg: 10.0,
            ..View::default()
        },
        View {
            azimuth_deg: 30.0,
            elevation_deg: -25.0,
            ..View::default()
        },
        View {
            azimuth_deg: 120.0,
            elevation_deg: 30.0,
            perspective_distance: Some(4.0),
            ..View::default()
        },
        View {
            azimuth_deg: 5.0,
            elevation_deg: 60.0,
            exaggeration: 0.3,
            ..View::default()
        },
    ] {
        let surface = Surface::new(&g, &v).unwrap();
        let vis = visible_pieces(&surface);
        for (w, h) in [(1280, 1024), (640, 480)] {
            let opts = DrawOptions {
                width: w,
                height: h,
                ..with_axes()
            };
            let mut scene = draw_mesh(&surface, &vis, &opts).unwrap();
            scene.snap_to_terminal_addresses();
            let labels: Vec<&TextLabel> = scene
                .items
                .iter()
                .filter_map(|i| match i {
                    Primitive::Text(t) => Some(t),
                    _ => None,
                })
                .collect();
            assert!(labels.len() >= 9, "{v:?}: {} labels", labels.len());
            let mut line_px = HashSet::new();
            for item in &scene.items {
                if let Primitive::Polyline(p) = item {
                    for s in p.points.windows(2) {
                        let r = |q: scene::Point| (q.x.round() as i64, q.y.round() as i64);
                        scene::bresenham(r(s[0]), r(s[1]), |x, y| {
                            line_px.insert((x, y));
                        });
                    }
                }
            }
            let pixels: Vec<HashSet<(i64, i64)>> = labels.iter().map(|t| label_pixels(t)).collect();
            for (i, p) in pixels.iter().enumerate() {
                assert!(
                    p.iter()
                        .all(|q| q.0 >= 0 && q.1 >= 0 && q.0 < i64::from(w) && q.1 < i64::from(h)),
                    "{v:?} {w}x{h}: {:?} leaves the canvas",
                    labels[i].text
                );
                assert!(
                    p.is_disjoint(&line_px),
                    "{v:?} {w}x{h}: a line runs through {:?}",
                    labels[i].text
                );
                for (j, o) in pixels.iter().enumerate().skip(i + 1) {
                    assert!(
                        p.is_disjoint(o),
                        "{v:?} {w}x{h}: {:?} and {:?} share pixels",
                        labels[i].text,
                        labels[j].text
                    );
                }
            }
        }
    }
}

#[test]
fn without_axes_nothing_changes_and_software_lines_draw_the_box_as_pixels() {
    let g = two_bumps();
    let surface = Surface::new(&g, &View::default()).unwrap();
    let vis = visible_pieces(&surface);
    let plain = draw_mesh(&surface, &vis, &DrawOptions::default()).unwrap();
    let fit = fit_for(&surface, &DrawOptions::default()).unwrap();
    let again = draw_mesh(
        &surface,
        &vis,
        &DrawOptions {
            axes: None,
            ..DrawOptions::default()
        },
    )
    .unwrap();
    assert_eq!(plain, again);
    assert_eq!(
        fit,
        mesh::fit::Fit::new(surface.view_bounds(), 1280, 1024, mesh::fit::DEFAULT_MARGIN).unwrap()
    );
    assert!(plain.items.iter().all(|i| !matches!(i, Primitive::Text(_))));
    let soft = draw_mesh(
        &surface,
        &vis,
        &DrawOptions {
            lines: LineKind::Software,
            ..with_axes()
        },
    )
    .unwrap();
    // the mesh's pixels and the box's pixels, then the labels; no vectors
    assert!(
        soft.items
            .iter()
            .all(|i| !matches!(i, Primitive::Polyline(_)))
    );
    let pixel_paths = soft
        .items
        .iter()
        .filter(|i| matches!(i, Primitive::Pixels(_)))
        .count();
    assert_eq!(pixel_paths, 2);
    // the box's colour is the last map entry, the line colour
    let last = (soft.colors.len() - 1) as u8;
    assert_eq!(soft.colors.get(last), DrawOptions::default().line_color);
}
