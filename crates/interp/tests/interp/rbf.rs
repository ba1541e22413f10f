//! `--method rbf` (partition of unity of local polyharmonic splines): accuracy on Franke's node
//! sets against committed figures, polynomial reproduction, C¹ across patches, data
//! reproduction and order independence, and the degenerate tap sets.

use interp::akima::Evaluation;
use interp::franke::{COUNT, franke, scattered_points};
use interp::rbf::{RbfInterpolant, RbfOptions};
use interp::{DuplicatePolicy, Error, Sample, Samples, linspace};

/// Franke's node sets (`fixtures/interp/franke_nodes.csv`): (set size, points).
fn franke_node_sets() -> Vec<(usize, Vec<(f64, f64)>)> {
    let text = include_str!("../../../../fixtures/interp/franke_nodes.csv");
    let mut sets: Vec<(usize, Vec<(f64, f64)>)> = vec![(100, Vec::new()), (33, Vec::new())];
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let set: usize = f[0].parse().unwrap();
        let p = (f[1].parse().unwrap(), f[2].parse().unwrap());
        sets.iter_mut().find(|s| s.0 == set).unwrap().1.push(p);
    }
    assert_eq!((sets[0].1.len(), sets[1].1.len()), (100, 33));
    sets
}

fn samples(pts: &[(f64, f64)], f: impl Fn(f64, f64) -> f64) -> Samples {
    Samples::new(
        pts.iter()
            .map(|&(x, y)| Sample { x, y, z: f(x, y) })
            .collect(),
    )
    .unwrap()
}

/// RMS error against Franke function `k` over the grid's nodes that have values, and their count.
fn rms(g: &interp::Grid, k: usize) -> (f64, usize) {
    let (mut sum, mut n) = (0.0, 0);
    for (j, &y) in g.y().iter().enumerate() {
        for (i, &x) in g.x().iter().enumerate() {
            let z = g.z(i, j);
            if !z.is_nan() {
                sum += (z - franke(k, x, y)).powi(2);
                n += 1;
            }
        }
    }
    ((sum / n as f64).sqrt(), n)
}

/// scipy 1.17.1 `griddata(method="cubic")` (Clough–Tocher) RMS errors on the same protocol
/// (`tools/rbf_compare.py` prints them): F1…F6 on Franke's 100-node set, then on the 33-node
/// set. Facts carried over from scipy, not recomputed here.
const CLOUGH_TOCHER_RMS: [[f64; COUNT]; 2] = [
    [
        9.591227e-03,
        3.646718e-03,
        1.668972e-03,
        7.233114e-04,
        2.328722e-03,
        1.570163e-03,
    ],
    [
        4.440125e-02,
        1.459498e-02,
        1.648601e-02,
        5.550491e-03,
        2.269880e-02,
        4.817940e-03,
    ],
];

/// Nodes of the 33 × 33 grid inside each set's convex hull (scipy's count too).
const INSIDE: [usize; 2] = [1076, 1089];

/// Our RMS errors on that protocol, committed: a change of the method that moves any of them by
/// more than 0.1 % fails here (and must update `docs/interp.md`).
const RBF_RMS: [[f64; COUNT]; 2] = [
    [
        3.538737e-3,
        2.984392e-3,
        4.646444e-4,
        7.296421e-5,
        6.229552e-4,
        1.875042e-4,
    ],
    [
        3.289939e-2,
        1.305401e-2,
        6.871858e-3,
        7.702408e-4,
        2.020243e-2,
        1.271637e-3,
    ],
];

/// The protocol: F1–F6 on Franke's 100- and 33-node sets, RMS error on the 33 × 33 grid
/// of the unit square over the nodes inside the hull, against Clough–Tocher. Acceptance:
/// geometric mean of the 12 ratios ≤ 0.37, every ratio ≤ 1.0.
#[test]
fn franke_node_sets_beat_clough_tocher() {
    let axis = linspace(0.0, 1.0, 33);
    let mut log_sum = 0.0;
    let mut worst: f64 = 0.0;
    for (s, (_, pts)) in franke_node_sets().iter().enumerate() {
        for k in 1..=COUNT {
            let rbf =
                RbfInterpolant::new(&samples(pts, |x, y| franke(k, x, y)), RbfOptions::default())
                    .unwrap();
            let (g, report) = rbf.grid(axis.clone(), axis.clone()).unwrap();
            let (e, n) = rms(&g, k);
            assert_eq!(n, INSIDE[s]);
            assert_eq!(report.inside, INSIDE[s]);
            let expected = RBF_RMS[s][k - 1];
            assert!(
                (e - expected).abs() <= 1e-3 * expected,
                "set {} F{k}: RMS {e:.6e}, committed {expected:.6e}",
                pts.len()
            );
            let ratio = e / CLOUGH_TOCHER_RMS[s][k - 1];
            eprintln!(
                "set {} F{k}: RMS {e:.6e}, ratio to Clough–Tocher {ratio:.3} ({:?})",
                pts.len(),
                rbf.fallbacks()
            );
            log_sum += ratio.ln();
            worst = worst.max(ratio);
        }
    }
    let geo = (log_sum / 12.0).exp();
    eprintln!("geometric mean {geo:.3}, worst {worst:.3}");
    assert!(
        geo <= 0.37 && worst <= 1.0,
        "geometric mean {geo}, worst {worst}"
    );
}

fn franke_samples(n: usize, k: usize) -> Samples {
    samples(&scattered_points(n, 1), |x, y| franke(k, x, y))
}

/// Tap stations: `stations` straight chordwise lines of `per` taps each (the ONERA M6 layout).
fn stations(stations: usize, per: usize) -> Vec<(f64, f64)> {
    (0..stations)
        .flat_map(|s| {
            let eta = 0.1 + 0.8 * s as f64 / (stations - 1) as f64;
            (0..per).map(move |i| {
                let t = i as f64 / (per - 1) as f64;
                (0.5 - 0.5 * (std::f64::consts::PI * t).cos(), eta)
            })
        })
        .collect()
}

fn quadratic(x: f64, y: f64) -> f64 {
    0.7 - 1.3 * x + 2.1 * y + 1.7 * x * x - 0.9 * x * y - 2.3 * y * y
}

/// Every polynomial of degree ≤ 2 is reproduced to 1e-12 at every node: on scattered points,
/// and on tap stations (whose patches must widen to reach the next station).
#[test]
fn quadratics_are_reproduced_exactly() {
    for (name, pts) in [
        ("scattered", scattered_points(400, 3)),
        ("stations", stations(5, 60)),
    ] {
        let rbf = RbfInterpolant::new(&samples(&pts, quadratic), RbfOptions::default()).unwrap();
        let axis = linspace(0.0, 1.0, 61);
        let (g, report) = rbf.grid(axis.clone(), axis.clone()).unwrap();
        assert!(report.inside > 1000, "{name}");
        let mut worst: f64 = 0.0;
        for (j, &y) in g.y().iter().enumerate() {
            for (i, &x) in g.x().iter().enumerate() {
                if let Some(z) = g.get(i, j) {
                    worst = worst.max((z - quadratic(x, y)).abs());
                }
            }
        }
        eprintln!(
            "{name}: max error {worst:.2e}, fallbacks {:?}",
            rbf.fallbacks()
        );
        assert!(worst <= 1e-12, "{name}: {worst}");
        if name == "stations" {
            assert!(rbf.fallbacks().widened > 0, "station patches widen");
        }
    }
}

/// Data are reproduced bit for bit (taps on nodes and single evaluations), and the grid does not
/// depend on the input order.
#[test]
fn data_reproduced_and_order_ignored() {
    let s = franke_samples(300, 1);
    let rbf = RbfInterpolant::new(&s, RbfOptions::default()).unwrap();
    for p in rbf.points() {
        assert_eq!(rbf.evaluate(p.x, p.y), Evaluation::Inside(p.z));
    }
    let mut shuffled = s.points().to_vec();
    shuffled.reverse();
    shuffled.rotate_left(77);
    let b = RbfInterpolant::new(&Samples::new(shuffled).unwrap(), RbfOptions::default()).unwrap();
    let axis = linspace(0.0, 1.0, 50);
    let (g1, _) = rbf.grid(axis.clone(), axis.clone()).unwrap();
    let (g2, _) = b.grid(axis.clone(), axis).unwrap();
    assert!(
        g1.values()
            .iter()
            .zip(g2.values())
            .all(|(p, q)| p.to_bits() == q.to_bits())
    );
    // A grid through the corner taps keeps them, and single evaluations agree with the grid.
    assert_eq!(g1.z(0, 0), franke(1, 0.0, 0.0));
    for (i, j) in [(3, 4), (17, 31), (49, 2)] {
        let v = rbf.evaluate(g1.x()[i], g1.y()[j]).value().unwrap();
        assert!((v - g1.z(i, j)).abs() < 1e-13, "{v} {}", g1.z(i, j));
    }
}

/// C¹ across patch boundaries, by finite differences on a line that crosses many of them: the
/// jump between the left and right difference quotients shrinks in proportion to the step (a
/// kink would keep it at the kink's size), at every sample of the line.
#[test]
fn c1_across_patch_boundaries() {
    let rbf = RbfInterpolant::new(&franke_samples(2000, 1), RbfOptions::default()).unwrap();
    let line = |t: f64| (0.05 + 0.9 * t, 0.1 + 0.75 * t);
    let f = |t: f64| {
        let (x, y) = line(t);
        rbf.evaluate(x, y).value().unwrap()
    };
    // Patch supports the line enters or leaves: sign changes of (distance − radius).
    let ts = linspace(0.0, 1.0, 20001);
    let crossings: usize = rbf
        .patches()
        .iter()
        .map(|p| {
            ts.windows(2)
                .filter(|w| {
                    let d = |t: f64| {
                        let (x, y) = line(t);
                        (x - p.cx).hypot(y - p.cy) - p.radius
                    };
                    d(w[0]).signum() != d(w[1]).signum()
                })
                .count()
        })
        .sum();
    assert!(
        crossings > 60,
        "the line crosses {crossings} patch boundaries"
    );
    let jump = |h: f64| {
        let n = (1.0 / h) as usize;
        (1..n)
            .map(|i| {
                let t = i as f64 * h;
                let (a, b, c) = (f(t - h), f(t), f(t + h));
                ((c - b) / h - (b - a) / h).abs()
            })
            .fold(0.0f64, f64::max)
    };
    let (coarse, fine) = (jump(4e-5), jump(1e-5));
    eprintln!(
        "largest slope jump: {coarse:.3e} at h = 4e-5, {fine:.3e} at h = 1e-5 ({crossings} crossings)"
    );
    assert!(fine < coarse / 3.0, "{coarse} → {fine}: not O(h)");
}

/// Degenerate tap sets: collinear → error; duplicates → error naming both (or merged);
/// two clusters → the gap is bridged by the patches between them (finite, data kept);
/// taps on two lines (a degenerate conic) → the stated degree-1 fallback, planes still exact;
/// taps 1e-13 apart → finite values through the kernel/ridge fallback; 3 taps → their plane.
#[test]
fn degenerate_tap_sets() {
    let line: Vec<(f64, f64)> = (0..20).map(|i| (i as f64, 2.0 * i as f64)).collect();
    let e = RbfInterpolant::new(&samples(&line, |x, _| x), RbfOptions::default()).unwrap_err();
    assert!(matches!(e, Error::TooFewPoints(_)), "{e}");
    assert!(e.to_string().contains("collinear"), "{e}");

    let dup = Samples::from_xyz(
        &[0.0, 1.0, 0.0, 1.0, 0.0],
        &[0.0, 0.0, 1.0, 1.0, 0.0],
        &[1.0, 2.0, 3.0, 4.0, 5.0],
    )
    .unwrap();
    let e = RbfInterpolant::new(&dup, RbfOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("sample #0") && e.to_string().contains("sample #4"),
        "{e}"
    );
    let merged = RbfInterpolant::new(
        &dup,
        RbfOptions {
            duplicates: DuplicatePolicy::Average,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(merged.evaluate(0.0, 0.0), Evaluation::Inside(3.0));

    let two_clusters: Vec<(f64, f64)> = scattered_points(150, 9)
        .into_iter()
        .map(|(x, y)| (0.05 * x, 0.05 * y))
        .chain(
            scattered_points(150, 10)
                .into_iter()
                .map(|(x, y)| (0.95 + 0.05 * x, 0.95 + 0.05 * y)),
        )
        .collect();
    let f = |x: f64, y: f64| (3.0 * x).sin() + y;
    let rbf = RbfInterpolant::new(&samples(&two_clusters, f), RbfOptions::default()).unwrap();
    let (g, report) = rbf
        .grid(linspace(0.0, 1.0, 41), linspace(0.0, 1.0, 41))
        .unwrap();
    assert!(report.inside > 40 && g.values().iter().all(|v| v.is_nan() || v.abs() < 10.0));
    for p in rbf.points() {
        assert!((rbf.evaluate(p.x, p.y).value().unwrap() - p.z).abs() == 0.0);
    }
    let mid = rbf.evaluate(0.5, 0.5).value().unwrap();
    assert!((mid - f(0.5, 0.5)).abs() < 0.5, "the gap: {mid}");
    assert!(
        rbf.patches()
            .iter()
            .all(|p| p.points <= 2 * RbfOptions::default().patch_points + 1)
    );

    let two_lines: Vec<(f64, f64)> = (0..15)
        .flat_map(|i| [(i as f64 / 14.0, 0.0), (i as f64 / 14.0, 1.0)])
        .collect();
    let plane = |x: f64, y: f64| 1.0 + 2.0 * x - 3.0 * y;
    let rbf = RbfInterpolant::new(&samples(&two_lines, plane), RbfOptions::default()).unwrap();
    assert!(rbf.fallbacks().linear);
    for (x, y) in [(0.3, 0.5), (0.77, 0.1)] {
        assert!((rbf.evaluate(x, y).value().unwrap() - plane(x, y)).abs() < 1e-12);
    }

    let mut near = scattered_points(60, 4);
    near.push((near[10].0 + 1e-13, near[10].1));
    let rbf = RbfInterpolant::new(&samples(&near, f), RbfOptions::default()).unwrap();
    let fb = rbf.fallbacks();
    assert!(fb.kernel_dropped + fb.ridge > 0, "{fb:?}");
    let (g, _) = rbf
        .grid(linspace(0.0, 1.0, 30), linspace(0.0, 1.0, 30))
        .unwrap();
    assert!(g.values().iter().all(|v| v.is_finite()));
    let err = (rbf
        .evaluate(near[10].0 + 0.5e-13, near[10].1)
        .value()
        .unwrap()
        - f(near[10].0, near[10].1))
    .abs();
    assert!(err < 1e-3, "{err}");

    let tri = RbfInterpolant::new(
        &samples(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)], plane),
        RbfOptions::default(),
    )
    .unwrap();
    assert!((tri.evaluate(0.2, 0.3).value().unwrap() - plane(0.2, 0.3)).abs() < 1e-14);
    assert!(matches!(
        RbfInterpolant::new(
            &samples(&[(0.0, 0.0), (1.0, 0.0)], plane),
            RbfOptions::default()
        ),
        Err(Error::TooFewPoints(_))
    ));
    assert!(matches!(
        RbfInterpolant::new(
            &samples(&near, f),
            RbfOptions {
                patch_points: 3,
                ..Default::default()
            }
        ),
        Err(Error::InvalidParameter(_))
    ));
}

/// Extrapolation: every node gets a value, planes stay exact beyond the hull and the box, the
/// values are continuous across the box's edge, and the mask flags exactly the nodes outside.
#[test]
fn extrapolation_is_continuous_and_keeps_planes() {
    let plane = |x: f64, y: f64| 0.5 - x + 4.0 * y;
    let pts = scattered_points(200, 5);
    let opts = RbfOptions {
        extrapolate: true,
        ..Default::default()
    };
    let rbf = RbfInterpolant::new(&samples(&pts, plane), opts).unwrap();
    let axis = linspace(-0.5, 1.5, 41);
    let (g, report) = rbf.grid(axis.clone(), axis.clone()).unwrap();
    assert_eq!(report.missing, 0);
    assert_eq!(report.inside + report.extrapolated, 41 * 41);
    for (j, &y) in axis.iter().enumerate() {
        for (i, &x) in axis.iter().enumerate() {
            assert!((g.z(i, j) - plane(x, y)).abs() < 1e-10, "({x}, {y})");
            assert_eq!(
                report.extrapolated_mask[j * 41 + i],
                !rbf.hull().contains(x, y)
            );
        }
    }
    let wavy = |x: f64, y: f64| (4.0 * x).sin() * (3.0 * y).cos();
    let rbf = RbfInterpolant::new(&samples(&pts, wavy), opts).unwrap();
    let ((x0, _), _) = pts.iter().fold(((1.0f64, 0.0f64), ()), |((a, b), ()), p| {
        ((a.min(p.0), b), ())
    });
    for y in [0.2, 0.5, 0.8] {
        let (a, b) = (
            rbf.evaluate(x0 + 1e-9, y).value().unwrap(),
            rbf.evaluate(x0 - 1e-9, y).value().unwrap(),
        );
        assert!(
            (a - b).abs() < 1e-6,
            "across the box edge at y = {y}: {a} vs {b}"
        );
    }
    let no = RbfInterpolant::new(&samples(&pts, wavy), RbfOptions::default()).unwrap();
    assert_eq!(no.evaluate(-0.1, 0.5), Evaluation::Outside);
}

/// Shape (issue 30, item 2), on the step data of `shape_and_accuracy.rs` (a 11 × 5 lattice of
/// taps, 0 left of x = 4.5 and 1 right of it): unlimited rbf rings like Akima does; with the
/// limiter it stays in the data range [0, 1]; and `refine` of an rbf coarse grid keeps its
/// guarantee (the refined grid stays within the coarse grid's range), limited or not.
#[test]
fn step_data_limiter_and_refine_after_rbf() {
    let xs: Vec<f64> = (0..11).map(|i| i as f64).collect();
    let ys = linspace(0.0, 4.0, 5);
    let step = |x: f64| if x < 4.5 { 0.0 } else { 1.0 };
    let pts: Vec<(f64, f64)> = ys
        .iter()
        .flat_map(|&y| xs.iter().map(move |&x| (x, y)))
        .collect();
    let taps = samples(&pts, |x, _| step(x));
    let fine = |limit: bool| {
        let rbf = RbfInterpolant::new(
            &taps,
            RbfOptions {
                limit,
                ..Default::default()
            },
        )
        .unwrap();
        let (g, _) = rbf
            .grid(linspace(0.0, 10.0, 201), linspace(0.0, 4.0, 41))
            .unwrap();
        let (coarse, _) = rbf.grid(xs.clone(), ys.clone()).unwrap();
        (g.z_range().unwrap(), coarse)
    };
    let ((lo, hi), coarse) = fine(false);
    let ((llo, lhi), lcoarse) = fine(true);
    eprintln!("step data: rbf range [{lo:.4}, {hi:.4}], limited [{llo:.4}, {lhi:.4}]");
    assert!(
        lo < -1e-3 || hi > 1.0 + 1e-3,
        "the unlimited quintic rings at a step"
    );
    assert!(llo >= 0.0 && lhi <= 1.0, "[{llo}, {lhi}]");
    for c in [coarse, lcoarse] {
        let (clo, chi) = c.z_range().unwrap();
        let (rlo, rhi) = interp::refine(&c, 20, 10).unwrap().z_range().unwrap();
        assert!(
            rlo >= clo - 1e-12 && rhi <= chi + 1e-12,
            "refine [{rlo}, {rhi}] vs coarse [{clo}, {chi}]"
        );
    }
}

/// The limiter's cost in accuracy on the Franke protocol (printed for `docs/interp.md`; the bound
/// only says the limited method still beats Clough–Tocher in geometric mean).
#[test]
fn limiter_accuracy_on_franke_node_sets() {
    let axis = linspace(0.0, 1.0, 33);
    let mut log_sum = 0.0;
    let mut worst: f64 = 0.0;
    for (s, (_, pts)) in franke_node_sets().iter().enumerate() {
        for k in 1..=COUNT {
            let opts = RbfOptions {
                limit: true,
                ..Default::default()
            };
            let (g, _) = RbfInterpolant::new(&samples(pts, |x, y| franke(k, x, y)), opts)
                .unwrap()
                .grid(axis.clone(), axis.clone())
                .unwrap();
            let ratio = rms(&g, k).0 / CLOUGH_TOCHER_RMS[s][k - 1];
            log_sum += ratio.ln();
            worst = worst.max(ratio);
        }
    }
    let geo = (log_sum / 12.0).exp();
    eprintln!("limited: geometric mean {geo:.3}, worst {worst:.3}");
    assert!(geo < 1.0, "{geo}");
}
