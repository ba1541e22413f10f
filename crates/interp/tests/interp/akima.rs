//! Akima (TOMS 526) properties: data reproduction, plane precision, C¹ across triangle edges,
//! input-order independence, gridded input, extrapolation, error cases.

use interp::akima::{AkimaInterpolant, AkimaOptions, Evaluation};
use interp::franke::{SplitMix64, franke, scattered_points};
use interp::{DuplicatePolicy, Error, Sample, Samples, linspace};

/// Round-off allowed when reproducing planes: the quintic's coefficients are built from O(1)
/// data through a few dozen operations (algorithms.md §1 tests: ~1e-12).
const PLANE_TOL: f64 = 1e-11;

fn franke_samples(n: usize, seed: u64, k: usize) -> Samples {
    let pts = scattered_points(n, seed);
    Samples::new(
        pts.iter()
            .map(|&(x, y)| Sample {
                x,
                y,
                z: franke(k, x, y),
            })
            .collect(),
    )
    .unwrap()
}

#[test]
fn reproduces_data_points_exactly() {
    let s = franke_samples(200, 1, 1);
    let a = AkimaInterpolant::new(&s, AkimaOptions::default()).unwrap();
    for p in s.points() {
        assert_eq!(a.evaluate(p.x, p.y), Evaluation::Inside(p.z));
    }
    // and through the gridding path: a lattice that contains some data points
    let g = Samples::new(
        (0..6)
            .flat_map(|j| (0..6).map(move |i| (i as f64 * 0.2, j as f64 * 0.2)))
            .map(|(x, y)| Sample {
                x,
                y,
                z: (3.0 * x).sin() + y * y,
            })
            .collect(),
    )
    .unwrap();
    let a = AkimaInterpolant::new(&g, AkimaOptions::default()).unwrap();
    let xs: Vec<f64> = (0..6).map(|i| i as f64 * 0.2).collect();
    let (grid, report) = a.grid(xs.clone(), xs).unwrap();
    assert_eq!(report.inside, 36);
    for p in g.points() {
        let i = (p.x / 0.2).round() as usize;
        let j = (p.y / 0.2).round() as usize;
        assert_eq!(grid.z(i, j), p.z);
    }
}

#[test]
fn planes_reproduced_inside_and_under_extrapolation() {
    let f = |x: f64, y: f64| 0.3 - 1.7 * x + 2.25 * y;
    let pts = scattered_points(60, 5);
    let s = Samples::new(
        pts.iter()
            .map(|&(x, y)| Sample {
                x: 0.2 + 0.6 * x,
                y: 0.1 + 0.7 * y,
                z: f(0.2 + 0.6 * x, 0.1 + 0.7 * y),
            })
            .collect(),
    )
    .unwrap();
    let opts = AkimaOptions {
        extrapolate: true,
        ..Default::default()
    };
    let a = AkimaInterpolant::new(&s, opts).unwrap();
    let (g, report) = a
        .grid(linspace(0.0, 1.0, 31), linspace(0.0, 1.0, 29))
        .unwrap();
    assert!(report.extrapolated > 0 && report.inside > 0 && report.missing == 0);
    for j in 0..g.ny() {
        for i in 0..g.nx() {
            let e = (g.z(i, j) - f(g.x()[i], g.y()[j])).abs();
            assert!(e < PLANE_TOL, "node ({i},{j}) error {e}");
        }
    }
    let without = AkimaInterpolant::new(&s, AkimaOptions::default()).unwrap();
    let (g2, r2) = without
        .grid(linspace(0.0, 1.0, 31), linspace(0.0, 1.0, 29))
        .unwrap();
    assert_eq!(r2.missing, report.extrapolated);
    assert_eq!(g2.missing_count(), r2.missing);
    assert!(
        report
            .extrapolated_mask
            .iter()
            .zip(g2.values())
            .all(|(&m, z)| m == z.is_nan())
    );
}

/// Finite-difference step as a fraction of the smaller neighbouring triangle's height over the
/// edge. The quintic of a sliver triangle varies on the scale of its height, so the step must
/// be small against that; 1e-5 keeps the O(h²) truncation error below ~1e-5 (measured: on a
/// sliver 1e-3 high the jump estimate falls 100× per 10× smaller step, down to round-off at 1e-6).
const FD_STEP: f64 = 1e-5;
/// Allowed relative difference of the two one-sided normal derivatives (truncation + round-off).
const FD_DERIVATIVE_TOL: f64 = 2e-5;

/// Finite-difference check of value and normal-derivative continuity across shared edges.
#[test]
fn c1_across_triangle_edges() {
    let s = franke_samples(120, 3, 1);
    let a = AkimaInterpolant::new(&s, AkimaOptions::default()).unwrap();
    let pts = a.points();
    let tris = a.triangles();
    let mut edge_owner = std::collections::HashMap::new();
    for (t, tri) in tris.iter().enumerate() {
        for e in 0..3 {
            edge_owner.insert((tri[e], tri[(e + 1) % 3]), t);
        }
    }
    // Points strictly inside a triangle are located in it, so evaluate() gives that
    // triangle's quintic; the triangle index is passed only to document which side is meant.
    let quintic_of = |_triangle: usize, x: f64, y: f64| a.evaluate(x, y).value().unwrap();
    let mut checked = 0;
    let mut rng = SplitMix64::new(11);
    let mut edges: Vec<(&(u32, u32), &usize)> = edge_owner.iter().collect();
    edges.sort();
    for (&(p, q), &t) in edges {
        let Some(&u) = edge_owner.get(&(q, p)) else {
            continue;
        };
        if p > q {
            continue;
        }
        let (pp, qq) = (pts[p as usize], pts[q as usize]);
        let (ex, ey) = (qq.x - pp.x, qq.y - pp.y);
        let len = (ex * ex + ey * ey).sqrt();
        let (nx, ny) = (-ey / len, ex / len); // left normal: into triangle t
        // Height of each neighbouring triangle over the edge: the step must stay well inside
        // both, and small against it so that the finite differences resolve the quintic.
        let height = |tri: usize| {
            let o = tris[tri]
                .iter()
                .find(|&&k| k != p && k != q)
                .copied()
                .unwrap();
            let r = pts[o as usize];
            ((r.x - pp.x) * nx + (r.y - pp.y) * ny).abs()
        };
        let h = FD_STEP * height(t).min(height(u));
        let s = 0.2 + 0.6 * rng.next_f64();
        let (mx, my) = (pp.x + s * ex, pp.y + s * ey);
        let l1 = quintic_of(t, mx + h * nx, my + h * ny);
        let l2 = quintic_of(t, mx + 2.0 * h * nx, my + 2.0 * h * ny);
        let r1 = quintic_of(u, mx - h * nx, my - h * ny);
        let r2 = quintic_of(u, mx - 2.0 * h * nx, my - 2.0 * h * ny);
        let on = a.evaluate(mx, my).value().unwrap();
        // Second-order one-sided differences from each side.
        let dl = (4.0 * l1 - l2 - 3.0 * on) / (2.0 * h);
        let dr = -(4.0 * r1 - r2 - 3.0 * on) / (2.0 * h);
        // C⁰: the two one-sided values differ only by the O(h) slope terms.
        assert!(
            (l1 - r1).abs() <= 2.0 * h * (dl.abs().max(dr.abs()) + 1.0),
            "value jump on edge {p}-{q}"
        );
        // C¹: the normal derivatives agree to finite-difference accuracy.
        assert!(
            (dl - dr).abs() < FD_DERIVATIVE_TOL * (1.0 + dl.abs()),
            "normal-derivative jump {dl} vs {dr} on edge {p}-{q}"
        );
        checked += 1;
    }
    assert!(checked > 100, "only {checked} interior edges");
}

#[test]
fn shuffled_input_gives_bitwise_identical_grid() {
    let s = franke_samples(300, 9, 3);
    let mut pts = s.points().to_vec();
    let mut rng = SplitMix64::new(99);
    for k in (1..pts.len()).rev() {
        let j = (rng.next_u64() % (k as u64 + 1)) as usize;
        pts.swap(k, j);
    }
    let t = Samples::new(pts).unwrap();
    let xs = linspace(0.0, 1.0, 41);
    let (g1, _) = AkimaInterpolant::new(&s, AkimaOptions::default())
        .unwrap()
        .grid(xs.clone(), xs.clone())
        .unwrap();
    let (g2, _) = AkimaInterpolant::new(&t, AkimaOptions::default())
        .unwrap()
        .grid(xs.clone(), xs)
        .unwrap();
    assert!(
        g1.values()
            .iter()
            .zip(g2.values())
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
}

#[test]
fn gridded_input_with_cocircular_ties_is_accepted_and_order_independent() {
    let mut pts: Vec<Sample> = (0..8)
        .flat_map(|j| (0..9).map(move |i| (i as f64 * 0.125, j as f64 / 7.0)))
        .map(|(x, y)| Sample { x, y, z: x * x - y })
        .collect();
    let xs = linspace(0.0, 1.0, 33);
    let (a, _) =
        AkimaInterpolant::new(&Samples::new(pts.clone()).unwrap(), AkimaOptions::default())
            .unwrap()
            .grid(xs.clone(), xs.clone())
            .unwrap();
    pts.reverse();
    let (b, rep) = AkimaInterpolant::new(&Samples::new(pts).unwrap(), AkimaOptions::default())
        .unwrap()
        .grid(xs.clone(), xs)
        .unwrap();
    assert_eq!(rep.missing, 0);
    assert!(
        a.values()
            .iter()
            .zip(b.values())
            .all(|(p, q)| p.to_bits() == q.to_bits())
    );
}

#[test]
fn error_cases() {
    let line = Samples::from_xyz(&[0.0, 1.0, 2.0, 3.0], &[0.0, 1.0, 2.0, 3.0], &[1.0; 4]).unwrap();
    assert!(matches!(
        AkimaInterpolant::new(&line, AkimaOptions::default()),
        Err(Error::TooFewPoints(_))
    ));
    let two = Samples::from_xyz(&[0.0, 1.0], &[0.0, 1.0], &[1.0; 2]).unwrap();
    assert!(matches!(
        AkimaInterpolant::new(&two, AkimaOptions::default()),
        Err(Error::TooFewPoints(_))
    ));
    let dup = Samples::from_xyz(
        &[0.0, 1.0, 0.0, 0.0],
        &[0.0, 0.0, 1.0, 0.0],
        &[1.0, 2.0, 3.0, 5.0],
    )
    .unwrap();
    assert!(matches!(
        AkimaInterpolant::new(&dup, AkimaOptions::default()),
        Err(Error::DuplicatePoint { .. })
    ));
    let merged = AkimaInterpolant::new(
        &dup,
        AkimaOptions {
            duplicates: DuplicatePolicy::Average,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(merged.evaluate(0.0, 0.0), Evaluation::Inside(3.0));
    assert!(
        AkimaInterpolant::new(
            &franke_samples(10, 1, 1),
            AkimaOptions {
                ncp: 1,
                ..Default::default()
            }
        )
        .is_err()
    );
    // three points: a plane
    let tri = Samples::from_xyz(&[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0], &[1.0, 2.0, 3.0]).unwrap();
    let a = AkimaInterpolant::new(&tri, AkimaOptions::default()).unwrap();
    assert!((a.evaluate(0.25, 0.25).value().unwrap() - 1.75).abs() < PLANE_TOL);
    assert_eq!(a.evaluate(2.0, 2.0), Evaluation::Outside);
}

#[test]
fn collinear_stations_still_give_cross_derivatives() {
    // Pressure-tap layout: points along a few lines y = const (like ONERA stations).
    let f = |x: f64, y: f64| 0.5 * x + 2.0 * y;
    let mut pts = Vec::new();
    for &y in &[0.2, 0.44, 0.65, 0.8] {
        for k in 0..12 {
            let x = (k as f64 / 11.0).powi(2);
            pts.push(Sample { x, y, z: f(x, y) });
        }
    }
    let a = AkimaInterpolant::new(&Samples::new(pts).unwrap(), AkimaOptions::default()).unwrap();
    for d in a.partials() {
        assert!(
            (d[0] - 0.5).abs() < PLANE_TOL && (d[1] - 2.0).abs() < PLANE_TOL,
            "{d:?}"
        );
    }
}

/// Tolerance for cubic data under the 1996 method. Exact in exact arithmetic; measured 1.0e-7:
/// the 10-point fits accept condition numbers up to 1.5e5 and the quintics of the sliver
/// triangles along the border amplify round-off further. The 1978 method errs by ~1e-1 here.
const CUBIC_TOL: f64 = 1e-6;

#[test]
fn akima_1996_has_cubic_precision_and_1978_does_not() {
    use interp::AkimaMethod;
    let f = |x: f64, y: f64| {
        0.5 + x - 2.0 * y + 0.7 * x * x - 0.4 * x * y + 0.3 * y * y + 1.1 * x * x * x
            - 0.6 * x * x * y
            + 0.9 * x * y * y
            - 0.8 * y * y * y
    };
    let pts = scattered_points(150, 21);
    let s = Samples::new(
        pts.iter()
            .map(|&(x, y)| Sample { x, y, z: f(x, y) })
            .collect(),
    )
    .unwrap();
    let xs = linspace(0.0, 1.0, 41);
    let max_err = |method| {
        let a = AkimaInterpolant::new(
            &s,
            AkimaOptions {
                method,
                ..Default::default()
            },
        )
        .unwrap();
        for p in a.points() {
            assert_eq!(a.evaluate(p.x, p.y), Evaluation::Inside(p.z));
        }
        let (g, _) = a.grid(xs.clone(), xs.clone()).unwrap();
        let mut e = 0.0f64;
        for j in 0..g.ny() {
            for i in 0..g.nx() {
                e = e.max((g.z(i, j) - f(g.x()[i], g.y()[j])).abs());
            }
        }
        e
    };
    let (e1996, e1978) = (
        max_err(AkimaMethod::Akima1996),
        max_err(AkimaMethod::Akima1978),
    );
    eprintln!("cubic data: max error 1996 {e1996:.2e}, 1978 {e1978:.2e}");
    assert!(e1996 < CUBIC_TOL, "{e1996}");
    assert!(e1978 > 1e3 * CUBIC_TOL, "{e1978}");
    let few = Samples::from_xyz(
        &[0.0, 1.0, 0.0, 1.0, 0.5],
        &[0.0, 0.0, 1.0, 1.0, 0.5],
        &[0.0; 5],
    )
    .unwrap();
    assert!(matches!(
        AkimaInterpolant::new(
            &few,
            AkimaOptions {
                method: AkimaMethod::Akima1996,
                ..Default::default()
            }
        ),
        Err(Error::TooFewPoints(_))
    ));
}

/// Values near the largest doubles overflow the quintic: an error naming the first node, never
/// NaN nodes counted as inside (issue 8: 1676 NaN nodes were written while the summary said 0).
#[test]
fn overflowing_values_are_an_error_not_missing_nodes() {
    let taps = Samples::from_xyz(
        &[0.0, 1.0, 0.0, 1.0, 0.4],
        &[0.0, 0.0, 1.0, 1.0, 0.6],
        &[1.7e308, -1.7e308, 1.7e308, -1.7e308, 1.0e308],
    )
    .unwrap();
    let a = AkimaInterpolant::new(&taps, AkimaOptions::default()).unwrap();
    let e = a
        .grid(linspace(0.0, 1.0, 21), linspace(0.0, 1.0, 21))
        .unwrap_err();
    assert!(matches!(e, interp::Error::Overflow { .. }), "{e}");
    assert!(e.to_string().contains("overflowed"), "{e}");
    // Moderate values grid with every node counted where it is.
    let fine = Samples::from_xyz(
        &[0.0, 1.0, 0.0, 1.0, 0.4],
        &[0.0, 0.0, 1.0, 1.0, 0.6],
        &[1.0e10, -1.0e10, 1.0, 2.0, 3.0],
    )
    .unwrap();
    let (g, report) = AkimaInterpolant::new(&fine, AkimaOptions::default())
        .unwrap()
        .grid(linspace(-0.5, 1.0, 16), linspace(0.0, 1.0, 11))
        .unwrap();
    assert_eq!(report.missing, g.missing_count());
    assert_eq!(
        report.inside + report.extrapolated + report.missing,
        16 * 11
    );
}

#[test]
fn grids_past_the_node_limit_are_refused_before_allocation() {
    let taps = Samples::from_xyz(&[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0], &[1.0, 2.0, 3.0]).unwrap();
    let a = AkimaInterpolant::new(&taps, AkimaOptions::default()).unwrap();
    let e = a
        .grid(linspace(0.0, 1.0, 100_000), linspace(0.0, 1.0, 100_000))
        .unwrap_err();
    assert!(matches!(e, interp::Error::TooManyNodes { .. }), "{e}");
}
