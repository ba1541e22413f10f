//! Property tests: the readers never panic on arbitrary text, grids round-trip through CSV
//! bit for bit, the spline preserves monotonicity, Akima reproduces data and ignores order.

use interp::akima::{AkimaInterpolant, AkimaOptions, Evaluation};
use interp::csv::{Table, grid_from_table, grid_to_csv};
use interp::tecplot::TecplotData;
use interp::{ColumnSpec, Grid, QuadraticSpline, RowFilter, Sample, Samples, linspace};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

/// Whether all the distinct positions of `pts` lie on one line (exact orientation tests).
fn all_collinear(pts: &[(f64, f64, f64)]) -> bool {
    let c = |p: &(f64, f64, f64)| robust::Coord { x: p.0, y: p.1 };
    let a = &pts[0];
    let Some(b) = pts.iter().find(|p| (p.0, p.1) != (a.0, a.1)) else {
        return true;
    };
    pts.iter()
        .all(|p| robust::orient2d(c(a), c(b), c(p)) == 0.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn csv_reader_never_panics(text in "(?s)[x-z0-9,;\\t .eE+\\-\"#\\n\u{feff}NaN]{0,200}") {
        if let Ok(t) = Table::parse(&text, "p.csv") {
            let _ = t.samples(&ColumnSpec::default(), &[]);
            let _ = grid_from_table(&t, &ColumnSpec::default());
        }
    }

    #[test]
    fn csv_reader_never_panics_on_any_unicode(text in "\\PC{0,120}") {
        if let Ok(t) = Table::parse(&text, "p.csv") {
            let _ = t.samples(&ColumnSpec::default(), &[]);
        }
        let _ = RowFilter::parse(&text);
    }

    #[test]
    fn tecplot_reader_never_panics(body in "[0-9 .,*eEdD+\\-\\n]{0,200}", i in 0usize..5, j in 0usize..3, block in any::<bool>()) {
        let text = format!("TITLE = \"t\"\nVARIABLES = \"a\", \"b\" \"c\"\nZONE T=\"z\", I={i}, J={j}, F={}\n{body}", if block { "BLOCK" } else { "POINT" });
        if let Ok(d) = TecplotData::parse(&text, "p.tec") {
            let spec = ColumnSpec { x: "a".into(), y: "b".into(), z: "c".into() };
            let _ = d.samples(&spec, &[RowFilter::parse("zone=1").unwrap()]);
        }
    }

    #[test]
    fn tecplot_reader_never_panics_on_any_text(text in "\\PC{0,150}") {
        let _ = TecplotData::parse(&text, "p.tec");
        let _ = TecplotData::parse(&format!("VARIABLES = \"a\"\nZONE I=99999999999999999999\n{text}"), "p.tec");
        let _ = TecplotData::parse(&format!("VARIABLES = \"a\"\nZONE I=4294967296, J=4294967296, K=4294967296\n{text}"), "p.tec");
    }

    #[test]
    fn grid_csv_round_trips_bit_for_bit(
        dx in prop::collection::vec(1e-9f64..10.0, 1..6),
        dy in prop::collection::vec(1e-9f64..10.0, 1..6),
        x0 in -1e6f64..1e6, y0 in -1e6f64..1e6,
        seed in any::<u64>(),
    ) {
        let cum = |o: f64, d: &[f64]| {
            let mut v = vec![o];
            for s in d { let n = v[v.len() - 1] + s; if n > v[v.len() - 1] { v.push(n) } }
            v
        };
        let (xs, ys) = (cum(x0, &dx), cum(y0, &dy));
        let mut s = seed;
        let g = Grid::from_fn(xs, ys, |x, y| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            if s >> 60 == 0 { f64::NAN } else { (x * 1e-3 + y).sin() * ((s >> 11) as f64) }
        }).unwrap();
        let back = grid_from_table(&Table::parse(&grid_to_csv(&g), "g.csv").unwrap(), &ColumnSpec::default()).unwrap();
        prop_assert_eq!(back.x(), g.x());
        prop_assert_eq!(back.y(), g.y());
        prop_assert!(back.values().iter().zip(g.values()).all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn spline_of_monotone_data_is_monotone(steps in prop::collection::vec((1e-3f64..2.0, 0.0f64..5.0), 1..12)) {
        let mut x = vec![0.0];
        let mut y = vec![0.0];
        for (dx, dy) in steps {
            x.push(x[x.len() - 1] + dx);
            y.push(y[y.len() - 1] + dy);
        }
        let s = QuadraticSpline::new(&x, &y).unwrap();
        for k in 0..x.len() {
            prop_assert_eq!(s.value(x[k]), y[k]);
        }
        let v: Vec<f64> = linspace(0.0, x[x.len() - 1], 4001).iter().map(|&t| s.value(t)).collect();
        // Round-off tolerance: values are O(60); allow a few ulps.
        prop_assert!(v.windows(2).all(|w| w[1] >= w[0] - 1e-12 * (1.0 + w[0].abs())));
    }

    #[test]
    fn akima_reproduces_data_and_ignores_order(pts in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0, -5.0f64..5.0), 4..40), rot in 0usize..40) {
        let samples: Vec<Sample> = pts.iter().map(|&(x, y, z)| Sample { x, y, z }).collect();
        // Only a draw whose distinct points are all collinear may be refused (decided here,
        // independently of the code under test); every other error fails the property.
        prop_assume!(!all_collinear(&pts));
        let a = AkimaInterpolant::new(&Samples::new(samples.clone()).unwrap(), AkimaOptions { duplicates: interp::DuplicatePolicy::Average, ..Default::default() })
            .map_err(|e| TestCaseError::fail(format!("a non-collinear draw was refused: {e}")))?;
        for p in a.points() {
            prop_assert_eq!(a.evaluate(p.x, p.y), Evaluation::Inside(p.z));
        }
        let mut rotated = samples;
        let r = rot % rotated.len();
        rotated.rotate_left(r);
        // With duplicates averaged, summation order could differ; compare on distinct inputs only.
        if a.points().len() == rotated.len() {
            let b = AkimaInterpolant::new(&Samples::new(rotated).unwrap(), AkimaOptions::default()).unwrap();
            let xs = linspace(0.0, 1.0, 9);
            let (g1, _) = a.grid(xs.clone(), xs.clone()).unwrap();
            let (g2, _) = b.grid(xs.clone(), xs).unwrap();
            prop_assert!(g1.values().iter().zip(g2.values()).all(|(p, q)| p.to_bits() == q.to_bits()));
        }
    }
}
