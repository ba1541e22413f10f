//! The correctness oracle of issue 10: ray casting in plain floating point, sharing nothing of
//! `mesh::hidden` but the projected nodes (no orientation predicates, no bins, no interval
//! union). For every grid-line segment, sample points every [`SAMPLE_SPACING_PX`] pixels of
//! the fitted 1280×1024 picture; a sample is hidden for the oracle when some closed triangle
//! covers it (barycentric coordinates ≥ −[`BARYCENTRIC_SLACK`]) with its plane nearer by more
//! than [`DEPTH_SLACK`] of the depth range. A sample the oracle sees must lie on an output
//! piece, a sample it finds hidden must not, **except within [`BAND_PX`] pixels (along the
//! segment) of a place where the oracle's own verdict changes** — the sub-pixel band around
//! silhouettes and surface intersections. The samples at the end nodes themselves are not
//! compared: a node lies on the closed boundary of every triangle incident to it, at equal
//! depth, where "hidden" and "visible" touch (the samples beside it are compared). One rule,
//! the same constants for every case.

use interp::{ColumnSpec, Grid, RowFilter, linspace};
use mesh::draw::{DrawOptions, fit_for};
use mesh::{Surface, View, visible_pieces};

use crate::surfaces::{rough, two_bumps, view};

/// Distance between samples along a segment, in pixels of the 1280×1024 fit.
const SAMPLE_SPACING_PX: f64 = 0.1;
/// The band around oracle verdict changes where disagreement is not counted (a quarter pixel).
const BAND_PX: f64 = 0.25;
/// Samples per segment at least (segments shorter than a pixel).
const MIN_SAMPLES: usize = 8;
/// Closed triangles: barycentric coordinates down to −1e-12 count as inside (float rounding of
/// the coordinates of points on an edge).
const BARYCENTRIC_SLACK: f64 = 1e-12;
/// "Strictly nearer": by more than 1e-9 of the scene's depth range (float rounding of the plane
/// depth at points lying in a triangle's own plane).
const DEPTH_SLACK: f64 = 1e-9;

struct Report {
    samples: usize,
    hidden_samples: usize,
    violations: Vec<String>,
}

fn oracle_hidden(nodes: &[[f64; 3]], tris: &[[usize; 3]], p: [f64; 3], depth_slack: f64) -> bool {
    for t in tris {
        let [a, b, c] = t.map(|k| nodes[k]);
        if p[0] < a[0].min(b[0]).min(c[0]) - 1e-9 * (1.0 + p[0].abs())
            || p[0] > a[0].max(b[0]).max(c[0]) + 1e-9 * (1.0 + p[0].abs())
            || p[1] < a[1].min(b[1]).min(c[1]) - 1e-9 * (1.0 + p[1].abs())
            || p[1] > a[1].max(b[1]).max(c[1]) + 1e-9 * (1.0 + p[1].abs())
        {
            continue;
        }
        let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if area == 0.0 {
            continue;
        }
        let la = ((b[0] - p[0]) * (c[1] - p[1]) - (b[1] - p[1]) * (c[0] - p[0])) / area;
        let lb = ((c[0] - p[0]) * (a[1] - p[1]) - (c[1] - p[1]) * (a[0] - p[0])) / area;
        let lc = 1.0 - la - lb;
        if la < -BARYCENTRIC_SLACK || lb < -BARYCENTRIC_SLACK || lc < -BARYCENTRIC_SLACK {
            continue;
        }
        let depth = la * a[2] + lb * b[2] + lc * c[2];
        if depth > p[2] + depth_slack {
            return true;
        }
    }
    false
}

fn check(grid: &Grid, view: &View) -> Report {
    let surface = Surface::new(grid, view).unwrap();
    let vis = visible_pieces(&surface);
    let fit = fit_for(&surface, &DrawOptions::default()).unwrap();
    let nodes = surface.nodes();
    let tris: Vec<[usize; 3]> = surface
        .triangles()
        .iter()
        .map(|t| t.nodes.map(|n| n as usize))
        .collect();
    let (wlo, whi) = surface.depth_range();
    let depth_slack = DEPTH_SLACK * (whi - wlo).max(f64::MIN_POSITIVE);
    let mut rep = Report {
        samples: 0,
        hidden_samples: 0,
        violations: Vec::new(),
    };
    for (si, seg) in surface.segments().iter().enumerate() {
        let (a, b) = (surface.node(seg.a), surface.node(seg.b));
        let len_px = ((b[0] - a[0]).hypot(b[1] - a[1])) * fit.scale;
        let m = ((len_px / SAMPLE_SPACING_PX).ceil() as usize).max(MIN_SAMPLES);
        let pieces: Vec<(f64, f64)> = vis
            .pieces
            .iter()
            .filter(|p| p.segment as usize == si)
            .map(|p| (p.t0, p.t1))
            .collect();
        let verdict: Vec<bool> = (0..=m)
            .map(|k| {
                let t = k as f64 / m as f64;
                oracle_hidden(nodes, &tris, surface.point_on(*seg, t), depth_slack)
            })
            .collect();
        // the band in samples of this segment (a whole sub-band segment is all band)
        let band = if len_px > 0.0 {
            ((BAND_PX * m as f64 / len_px).ceil() as usize).min(m)
        } else {
            m
        };
        for k in 0..=m {
            rep.samples += 1;
            let t = k as f64 / m as f64;
            let drawn = pieces.iter().any(|&(t0, t1)| t0 <= t && t <= t1);
            if verdict[k] {
                rep.hidden_samples += 1;
            }
            if drawn != verdict[k] || k == 0 || k == m {
                continue;
            }
            let lo = k.saturating_sub(band);
            let hi = (k + band).min(m);
            if verdict[lo..=hi].iter().any(|&v| v != verdict[k]) {
                continue; // within the band of a verdict change
            }
            if rep.violations.len() < 10 {
                rep.violations.push(format!(
                    "segment {si} ({}→{}) t = {t}: oracle {} but output {}",
                    seg.a,
                    seg.b,
                    if verdict[k] { "hidden" } else { "visible" },
                    if drawn { "drawn" } else { "not drawn" }
                ));
            } else {
                rep.violations.push(String::new());
            }
        }
    }
    rep
}

fn assert_clean(name: &str, grid: &Grid, view: &View) -> Report {
    let rep = check(grid, view);
    assert!(
        rep.violations.is_empty(),
        "{name}: {} violations of {} samples, first: {:#?}",
        rep.violations.len(),
        rep.samples,
        &rep.violations[..rep.violations.len().min(10)]
    );
    rep
}

#[test]
fn two_bumps_from_several_views_including_below() {
    let g = two_bumps(14);
    for (az, el) in [
        (30.0, 25.0),
        (-60.0, 10.0),
        (135.0, 40.0),
        (30.0, -25.0),
        (200.0, -60.0),
    ] {
        let rep = assert_clean(&format!("bumps {az}/{el}"), &g, &view(az, el, 1.0));
        assert!(
            rep.hidden_samples > 0 || el > 35.0,
            "{az}/{el}: nothing hidden"
        );
    }
}

#[test]
fn perspective_views() {
    let g = two_bumps(14);
    for (az, el, d) in [(30.0, 25.0, 4.0), (120.0, -35.0, 3.0)] {
        let v = View {
            perspective_distance: Some(d),
            ..view(az, el, 1.0)
        };
        let rep = assert_clean(&format!("perspective {az}/{el}/{d}"), &g, &v);
        assert!(rep.hidden_samples > 0);
    }
}

#[test]
fn a_surface_folding_over_itself_in_view() {
    // ridges seen from low elevation: the projection overlaps itself many times
    let x = linspace(0.0, 1.0, 16);
    let g = Grid::from_fn(x.clone(), x, |x, y| 0.25 * (9.0 * x).sin() * (1.0 + y)).unwrap();
    for (az, el) in [(5.0, 8.0), (170.0, 12.0), (-20.0, -10.0)] {
        let rep = assert_clean("ridges", &g, &view(az, el, 1.0));
        assert!(
            rep.hidden_samples * 10 > rep.samples,
            "{az}/{el}: too little hidden"
        );
    }
}

#[test]
fn very_flat_and_very_steep_cells() {
    let g = two_bumps(12);
    // flat: a bump of 1e-6 seen almost edge-on
    assert_clean("flat", &g, &view(40.0, 1e-4, 1e-6));
    assert_clean("flat, above", &g, &view(40.0, 3.0, 1e-3));
    // steep: exaggerated a thousand times
    assert_clean("steep", &g, &view(40.0, 30.0, 1e3));
    // a step between two plateaus, nearly vertical cells
    let x = linspace(0.0, 1.0, 12);
    let step = Grid::from_fn(
        x.clone(),
        x,
        |x, y| if x + 0.3 * y > 0.6 { 50.0 } else { 0.0 },
    )
    .unwrap();
    assert_clean("step", &step, &view(-30.0, 20.0, 1.0));
    assert_clean("step from below", &step, &view(150.0, -20.0, 1.0));
}

#[test]
fn missing_nodes_remove_their_cells() {
    let x = linspace(-1.0, 1.0, 14);
    let g = two_bumps(14);
    let z: Vec<f64> = g
        .values()
        .iter()
        .enumerate()
        .map(|(k, &v)| {
            // not constant along anti-diagonals, so a cell can lose (i, j+1) and keep (i+1, j)
            if (3 * (k % 14) + k / 14) % 7 == 3 {
                f64::NAN
            } else {
                v
            }
        })
        .collect();
    let g = Grid::new(x.clone(), x, z.clone()).unwrap();
    let v = view(30.0, 20.0, 1.0);
    // the oracle takes its triangles from the surface under test: check them against the grid
    // first, counted here from the z values alone
    let s = Surface::new(&g, &v).unwrap();
    let n = 14;
    let has = |i: usize, j: usize| !z[j * n + i].is_nan();
    let full_cells = (0..n - 1)
        .flat_map(|j| (0..n - 1).map(move |i| (i, j)))
        .filter(|&(i, j)| has(i, j) && has(i + 1, j) && has(i, j + 1) && has(i + 1, j + 1))
        .count();
    assert!(full_cells < (n - 1) * (n - 1), "the pattern removes cells");
    assert_eq!(s.triangles().len(), 2 * full_cells);
    let pairs = (0..n)
        .flat_map(|j| (0..n).map(move |i| (i, j)))
        .map(|(i, j)| {
            usize::from(i + 1 < n && has(i, j) && has(i + 1, j))
                + usize::from(j + 1 < n && has(i, j) && has(i, j + 1))
        })
        .sum::<usize>();
    assert_eq!(s.segments().len(), pairs);
    let valid = |node: u32| !z[node as usize].is_nan();
    for t in s.triangles() {
        assert!(
            t.nodes.iter().all(|&k| valid(k)),
            "{t:?} touches a missing node"
        );
    }
    for seg in s.segments() {
        assert!(
            valid(seg.a) && valid(seg.b),
            "{seg:?} touches a missing node"
        );
    }
    assert_clean("holes", &g, &v);
}

/// A rough surface that folds over itself between almost every pair of cells (where gnuplot's
/// `hidden3d` draws hidden pieces), from above, from below and grazing.
#[test]
fn a_rough_surface() {
    for (seed, az, el) in [(3, 30.0, 25.0), (11, -70.0, 12.0), (5, 150.0, -30.0)] {
        let g = rough(13, seed);
        let rep = assert_clean("rough", &g, &view(az, el, 1.0));
        assert!(
            rep.hidden_samples * 5 > rep.samples,
            "{az}/{el}: too little hidden"
        );
    }
}

/// Janssen's defect (report §2.4): a line along a cell's P1–P3 diagonal is never hidden.
/// Azimuth 0 and elevation 0 make the view exact (u = y, v = z, depth = x): the far grid line
/// at x = 0 has heights chosen so that its segment between y = 1 and y = 2 projects exactly onto
/// the diagonal (i = 2, j = 1)–(3, 2) of the near cell (x = 2…3), which is in front of it.
#[test]
fn a_far_line_on_a_near_cells_diagonal_is_hidden() {
    let x = vec![0.0, 1.0, 2.0, 3.0];
    let y = vec![0.0, 1.0, 2.0, 3.0];
    // z[j][i]
    let rows = [
        [5.0, 5.0, 5.0, 5.0],
        [0.0, 9.0, 0.0, 3.0],
        [1.0, 9.0, -2.0, 1.0],
        [5.0, 5.0, 5.0, 5.0],
    ];
    let z: Vec<f64> = rows.iter().flatten().copied().collect();
    let g = Grid::new(x, y, z).unwrap();
    let v = view(0.0, 0.0, 1.0);
    let s = Surface::new(&g, &v).unwrap();
    let far = s
        .segments()
        .iter()
        .position(|sg| (sg.a, sg.b) == (4, 8))
        .expect("segment (0,1)-(0,2)");
    // it projects exactly onto the diagonal (2,1)-(3,2)
    assert_eq!(s.node(4)[..2], s.node(6)[..2]);
    assert_eq!(s.node(8)[..2], s.node(11)[..2]);
    let vis = visible_pieces(&s);
    assert!(
        vis.pieces.iter().all(|p| p.segment as usize != far),
        "the far line on the diagonal must be hidden: {:?}",
        vis.pieces
            .iter()
            .filter(|p| p.segment as usize == far)
            .collect::<Vec<_>>()
    );
    assert_clean("diagonal", &g, &v);
}

#[test]
fn the_onera_m6_upper_surface() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/data/onera_m6_test2308_cp.csv"
    );
    let table = interp::csv::Table::read(std::path::Path::new(path)).unwrap();
    let spec = ColumnSpec {
        x: "x".into(),
        y: "y".into(),
        z: "cp".into(),
    };
    let samples = table
        .samples(&spec, &[RowFilter::parse("surface=upper").unwrap()])
        .unwrap();
    let ((x0, y0), (x1, y1)) = samples.bounding_box().unwrap();
    let (grid, _) = interp::grid_akima(
        &samples,
        linspace(x0, x1, 16),
        linspace(y0, y1, 14),
        interp::AkimaOptions::default(),
    )
    .unwrap();
    let neg: Vec<f64> = grid.values().iter().map(|v| -v).collect();
    let g = Grid::new(grid.x().to_vec(), grid.y().to_vec(), neg).unwrap();
    for (az, el) in [(30.0, 25.0), (-120.0, -30.0), (250.0, 8.0)] {
        assert_clean("onera", &g, &view(az, el, 0.3));
    }
}

/// The edges of the axes box (`mesh::axes`) go through `hidden::visible_parts`: against the same
/// oracle and rule, on the twelve edges of the data box, from above, below and in perspective.
#[test]
fn axes_box_edges_are_hidden_where_the_oracle_says() {
    let g = two_bumps(14);
    for v in [
        view(30.0, 25.0, 1.0),
        view(-60.0, 10.0, 1.0),
        view(30.0, -25.0, 1.0),
        View {
            perspective_distance: Some(4.0),
            ..view(120.0, 30.0, 1.0)
        },
    ] {
        let surface = Surface::new(&g, &v).unwrap();
        let fit = fit_for(&surface, &DrawOptions::default()).unwrap();
        let (lo, hi) = surface.data_bounds();
        let corner = |k: usize| {
            let x = if k & 1 == 0 { lo.x } else { hi.x };
            let y = if k & 2 == 0 { lo.y } else { hi.y };
            let z = if k & 4 == 0 { lo.z } else { hi.z };
            surface.projector().project(x, y, z).unwrap()
        };
        let mut edges = Vec::new();
        for a in 0..8usize {
            for bit in 0..3 {
                if a & 1 << bit == 0 {
                    edges.push((corner(a), corner(a | 1 << bit)));
                }
            }
        }
        assert_eq!(edges.len(), 12);
        let parts = mesh::hidden::visible_parts(&surface, &edges);
        let nodes = surface.nodes();
        let tris: Vec<[usize; 3]> = surface
            .triangles()
            .iter()
            .map(|t| t.nodes.map(|n| n as usize))
            .collect();
        let (wlo, whi) = surface.depth_range();
        let depth_slack = DEPTH_SLACK * (whi - wlo).max(f64::MIN_POSITIVE);
        let (mut hidden, mut violations) = (0, Vec::new());
        for ((a, b), pieces) in edges.iter().zip(&parts) {
            let len_px = (b[0] - a[0]).hypot(b[1] - a[1]) * fit.scale;
            let m = ((len_px / SAMPLE_SPACING_PX).ceil() as usize).max(MIN_SAMPLES);
            let at = |t: f64| std::array::from_fn::<f64, 3, _>(|k| a[k] + t * (b[k] - a[k]));
            let verdict: Vec<bool> = (0..=m)
                .map(|k| oracle_hidden(nodes, &tris, at(k as f64 / m as f64), depth_slack))
                .collect();
            let band = ((BAND_PX * m as f64 / len_px.max(1e-12)).ceil() as usize).min(m);
            for k in 0..=m {
                let t = k as f64 / m as f64;
                hidden += usize::from(verdict[k]);
                let drawn = pieces.iter().any(|&(t0, t1)| t0 <= t && t <= t1);
                let (l, h) = (k.saturating_sub(band), (k + band).min(m));
                if drawn == verdict[k] && !verdict[l..=h].iter().any(|&x| x != verdict[k]) {
                    violations.push(format!(
                        "{v:?}: t = {t} {}",
                        if drawn { "drawn" } else { "not drawn" }
                    ));
                }
            }
        }
        assert!(
            violations.is_empty(),
            "{:#?}",
            &violations[..violations.len().min(5)]
        );
        assert!(hidden > 0, "{v:?}: the surface hides no part of its box");
    }
}
