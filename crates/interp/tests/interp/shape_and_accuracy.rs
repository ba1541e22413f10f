//! Shape preservation (report §2.1: Akima "is not too successful in preserving the original
//! shape of data", hence the spline stage) and accuracy on Franke's test functions.

use interp::akima::{AkimaInterpolant, AkimaOptions};
use interp::franke::{COUNT, franke, scattered_points};
use interp::{Grid, QuadraticSpline, Sample, Samples, linspace, refine};

/// Overshoot that counts as real (well above round-off, well below what Akima/cubic produce).
const OVERSHOOT: f64 = 1e-3;
/// Round-off allowed on the bounds of shape-preserving results.
const BOUND_TOL: f64 = 1e-12;

/// Natural cubic spline through (x, y) evaluated at t (the classical C² interpolant, for
/// comparison only).
fn natural_cubic(x: &[f64], y: &[f64], t: f64) -> f64 {
    let n = x.len();
    let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
    // Tridiagonal system for the second derivatives M (M0 = Mn-1 = 0).
    let mut a = vec![0.0; n];
    let mut b = vec![1.0; n];
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    for i in 1..n - 1 {
        a[i] = h[i - 1];
        b[i] = 2.0 * (h[i - 1] + h[i]);
        c[i] = h[i];
        d[i] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
    }
    for i in 1..n {
        let m = a[i] / b[i - 1];
        b[i] -= m * c[i - 1];
        d[i] -= m * d[i - 1];
    }
    let mut mm = vec![0.0; n];
    mm[n - 1] = d[n - 1] / b[n - 1];
    for i in (0..n - 1).rev() {
        mm[i] = (d[i] - c[i] * mm[i + 1]) / b[i];
    }
    let i = x.partition_point(|&v| v <= t).clamp(1, n - 1) - 1;
    let (s, r) = (t - x[i], x[i + 1] - t);
    (mm[i] * r.powi(3) + mm[i + 1] * s.powi(3)) / (6.0 * h[i])
        + (y[i] / h[i] - mm[i] * h[i] / 6.0) * r
        + (y[i + 1] / h[i] - mm[i + 1] * h[i] / 6.0) * s
}

#[test]
fn step_data_no_overshoot_where_akima_and_cubic_do() {
    let xs: Vec<f64> = (0..11).map(|i| i as f64).collect();
    let step = |x: f64| if x < 4.5 { 0.0 } else { 1.0 };
    let ys: Vec<f64> = xs.iter().map(|&x| step(x)).collect();
    let dense: Vec<f64> = linspace(0.0, 10.0, 2001);
    // 1-D: the cubic spline overshoots, the quadratic spline does not.
    let cubic = dense
        .iter()
        .map(|&t| natural_cubic(&xs, &ys, t))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let q = QuadraticSpline::new(&xs, &ys).unwrap();
    let quad = dense
        .iter()
        .map(|&t| q.value(t))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    eprintln!(
        "step data, 1-D: natural cubic range [{:.4}, {:.4}], quadratic spline range [{:.4}, {:.4}]",
        cubic.0, cubic.1, quad.0, quad.1
    );
    assert!(cubic.0 < -OVERSHOOT && cubic.1 > 1.0 + OVERSHOOT);
    assert!(quad.0 >= -BOUND_TOL && quad.1 <= 1.0 + BOUND_TOL);
    // 2-D: the same step on a lattice of taps.
    let ygrid = linspace(0.0, 4.0, 5);
    let pts: Vec<Sample> = ygrid
        .iter()
        .flat_map(|&y| xs.iter().map(move |&x| Sample { x, y, z: step(x) }))
        .collect();
    let akima =
        AkimaInterpolant::new(&Samples::new(pts).unwrap(), AkimaOptions::default()).unwrap();
    let (fine_akima, _) = akima
        .grid(linspace(0.0, 10.0, 201), linspace(0.0, 4.0, 41))
        .unwrap();
    let (alo, ahi) = fine_akima.z_range().unwrap();
    let coarse = Grid::from_fn(xs.clone(), ygrid.clone(), |x, _| step(x)).unwrap();
    let fine = refine(&coarse, 20, 10).unwrap();
    let (rlo, rhi) = fine.z_range().unwrap();
    eprintln!(
        "step data, 2-D: Akima range [{alo:.4}, {ahi:.4}], spline + Coons range [{rlo:.4}, {rhi:.4}]"
    );
    assert!(
        alo < -OVERSHOOT || ahi > 1.0 + OVERSHOOT,
        "Akima did not overshoot: [{alo}, {ahi}]"
    );
    assert!(rlo >= -BOUND_TOL && rhi <= 1.0 + BOUND_TOL);
}

#[test]
fn spline_monotone_and_convex_on_dense_sampling() {
    // Monotone but wildly uneven data (a pressure rise through a shock).
    let x = [0.0, 0.1, 0.15, 0.4, 0.41, 0.6, 1.0];
    let y = [-1.2, -1.19, -1.1, -1.05, 0.2, 0.25, 0.3];
    let s = QuadraticSpline::new(&x, &y).unwrap();
    let v: Vec<f64> = linspace(0.0, 1.0, 100_001)
        .iter()
        .map(|&t| s.value(t))
        .collect();
    assert!(v.windows(2).all(|w| w[1] >= w[0]), "not monotone");
    // Convex data: chords increasing.
    let x = [0.0, 1.0, 1.5, 3.0, 3.2, 5.0];
    let y: Vec<f64> = x
        .iter()
        .map(|&t: &f64| t * t + 0.3 * (t - 2.0).abs())
        .collect();
    let s = QuadraticSpline::new(&x, &y).unwrap();
    let v: Vec<f64> = linspace(0.0, 5.0, 100_001)
        .iter()
        .map(|&t| s.value(t))
        .collect();
    let scale = 25.0 * BOUND_TOL;
    assert!(
        v.windows(3).all(|w| w[0] - 2.0 * w[1] + w[2] >= -scale),
        "not convex"
    );
}

/// Max and RMS error of `g` against Franke function `k`, over the nodes that have values.
fn errors(g: &Grid, k: usize) -> (f64, f64, usize) {
    let (mut max, mut sum, mut n) = (0.0f64, 0.0, 0);
    for (j, &y) in g.y().iter().enumerate() {
        for (i, &x) in g.x().iter().enumerate() {
            let z = g.z(i, j);
            if z.is_nan() {
                continue;
            }
            let e = (z - franke(k, x, y)).abs();
            max = max.max(e);
            sum += e * e;
            n += 1;
        }
    }
    (max, (sum / n as f64).sqrt(), n)
}

/// Franke accuracy: 100 scattered points + 4 corners; Akima straight to 65×65, and Akima to a
/// 17×17 coarse grid refined ×4 by splines + Coons to the same 65×65 nodes.
/// Bounds are about 1.5–2× the measured max errors (F1 0.19, F2 0.077, F3 0.056, F4 0.024,
/// F5 0.053, F6 0.041) so that the test catches real breakage
/// (a wrong coefficient gives errors of order 1) without depending on round-off.
#[test]
fn franke_accuracy() {
    const MAX_ERR_BOUND: [f64; COUNT] = [0.3, 0.15, 0.11, 0.05, 0.1, 0.08];
    let pts = scattered_points(100, 1);
    let fine = linspace(0.0, 1.0, 65);
    eprintln!("Franke | Akima 65² max / RMS | Akima 17² + refine×4 max / RMS | Akima 1996 65²");
    let (mut rms_1978, mut rms_1996) = (0.0, 0.0);
    for k in 1..=COUNT {
        let s = Samples::new(
            pts.iter()
                .map(|&(x, y)| Sample {
                    x,
                    y,
                    z: franke(k, x, y),
                })
                .collect(),
        )
        .unwrap();
        let a = AkimaInterpolant::new(&s, AkimaOptions::default()).unwrap();
        let (direct, rep) = a.grid(fine.clone(), fine.clone()).unwrap();
        assert_eq!(rep.missing, 0);
        let (coarse, _) = a
            .grid(linspace(0.0, 1.0, 17), linspace(0.0, 1.0, 17))
            .unwrap();
        let refined = refine(&coarse, 4, 4).unwrap();
        assert_eq!(refined.x().len(), 65);
        let (dm, dr, _) = errors(&direct, k);
        let (rm, rr, _) = errors(&refined, k);
        let b = AkimaInterpolant::new(
            &s,
            AkimaOptions {
                method: interp::AkimaMethod::Akima1996,
                ..Default::default()
            },
        )
        .unwrap();
        let (revised, _) = b.grid(fine.clone(), fine.clone()).unwrap();
        let (vm, vr, _) = errors(&revised, k);
        eprintln!("F{k} | {dm:.4} / {dr:.5} | {rm:.4} / {rr:.5} | 1996: {vm:.4} / {vr:.5}");
        rms_1978 += dr;
        rms_1996 += vr;
        assert!(
            dm < MAX_ERR_BOUND[k - 1] && rm < MAX_ERR_BOUND[k - 1],
            "F{k}: {dm} {rm}"
        );
        assert!(dr < dm && rr < rm);
    }
    // The 1996 revision's cubic precision shows on average over the six functions.
    assert!(rms_1996 < rms_1978, "1996 {rms_1996} vs 1978 {rms_1978}");
}
