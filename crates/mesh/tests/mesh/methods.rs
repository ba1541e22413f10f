//! Every occluder search gives the same visible pieces, bit for bit: quantitative invisibility
//! over the silhouettes (the default), the same behind the front-to-back horizon, the
//! per-triangle test over uniform bins, and the per-triangle test against every triangle
//! (Janssen's all pairs, the reference). The bins and the horizon only prune; the silhouette
//! method computes each cut from the same edge with the same formula.

use interp::{Grid, linspace};
use mesh::{Bucketing, Surface, View, visible_pieces_with};
use proptest::prelude::*;

use crate::surfaces::{graded, rough, rough_grid, two_bumps, two_bumps_grid, view};

/// Property-test cases: `PROPTEST_CASES` when set (CI raises it for one pass), else 24.
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(24)
}

/// The pieces of all four methods, asserting they are equal; the silhouette method's stats.
fn same_pieces(g: &Grid, v: &View) -> mesh::HiddenLineStats {
    let s = Surface::new(g, v).unwrap();
    let reference = visible_pieces_with(&s, Bucketing::AllPairs);
    let uniform = visible_pieces_with(&s, Bucketing::Uniform);
    let silhouettes = visible_pieces_with(&s, Bucketing::Silhouettes);
    let horizon = visible_pieces_with(&s, Bucketing::Horizon);
    assert_eq!(uniform.pieces, reference.pieces, "uniform bins, {v:?}");
    assert_eq!(silhouettes.pieces, reference.pieces, "silhouettes, {v:?}");
    assert_eq!(horizon.pieces, reference.pieces, "horizon, {v:?}");
    assert_eq!(silhouettes.stats.mismatches, 0, "{v:?}");
    silhouettes.stats
}

/// The horizon method and quantitative invisibility without it, equal; the horizon's stats
/// (for grids too large for the all-pairs reference).
fn horizon_equals_silhouettes(g: &Grid, v: &View) -> mesh::HiddenLineStats {
    let s = Surface::new(g, v).unwrap();
    assert!(mesh::horizon::applies(&s), "{v:?}");
    let silhouettes = visible_pieces_with(&s, Bucketing::Silhouettes);
    let horizon = visible_pieces_with(&s, Bucketing::Horizon);
    assert_eq!(horizon.pieces, silhouettes.pieces, "horizon, {v:?}");
    horizon.stats
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]
    #[test]
    fn every_method_gives_the_all_pairs_pieces(
        seed in 0u64..1000,
        az in -180.0f64..180.0,
        el in -89.0f64..89.0,
        n in 3usize..12,
        exaggeration in 0.2f64..4.0,
        perspective in proptest::option::of(2.5f64..8.0),
        holes in 0usize..3,
    ) {
        let g = rough(n, seed);
        let z: Vec<f64> = g
            .values()
            .iter()
            .enumerate()
            .map(|(k, &v)| if holes > 0 && (k * 7 + seed as usize).is_multiple_of(5 * holes + 4) {
                f64::NAN
            } else {
                v
            })
            .collect();
        let Ok(g) = Grid::new(g.x().to_vec(), g.y().to_vec(), z) else {
            return Ok(());
        };
        let v = View {
            perspective_distance: perspective,
            ..view(az, el, exaggeration)
        };
        if Surface::new(&g, &v).is_err() {
            return Ok(()); // every node missing, or the eye inside the surface
        }
        same_pieces(&g, &v);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]
    /// The horizon where it applies (complete grids, orthographic, views off the axes): rough
    /// square, rough long and thin (both ways), rough graded and smooth grids give the
    /// all-pairs pieces from any view.
    #[test]
    fn the_horizon_gives_the_all_pairs_pieces(
        seed in 0u64..1000,
        az in -180.0f64..180.0,
        el in -89.0f64..89.0,
        n in 3usize..12,
        long in 12usize..60,
        kind in 0usize..5,
        exaggeration in 0.2f64..4.0,
    ) {
        let unit = |n| linspace(0.0, 1.0, n);
        let g = match kind {
            0 => rough(n, seed),
            1 => rough_grid(unit(long), unit(3), seed),
            2 => rough_grid(unit(2 + n % 3), unit(long), seed),
            3 => rough_grid(graded(long), unit(n), seed),
            _ => two_bumps_grid(long, n),
        };
        let v = view(az, el, exaggeration);
        let s = Surface::new(&g, &v).unwrap();
        prop_assume!(mesh::horizon::applies(&s));
        let reference = visible_pieces_with(&s, Bucketing::AllPairs);
        let horizon = visible_pieces_with(&s, Bucketing::Horizon);
        prop_assert_eq!(&horizon.pieces, &reference.pieces, "{:?}", v);
    }
}

/// Larger thin, graded and square grids from several views: the horizon decides most
/// segments without an exact test and gives quantitative invisibility's pieces.
#[test]
fn the_horizon_on_thin_graded_and_square_grids() {
    let graded_grid = Grid::from_fn(graded(200), linspace(-1.0, 1.0, 30), |x, y| {
        (-((x - 0.35).powi(2) + (y - 0.2).powi(2)) * 8.0).exp()
    })
    .unwrap();
    for (name, g) in [
        ("thin", two_bumps_grid(1000, 3)),
        ("tall", two_bumps_grid(3, 600)),
        ("graded", graded_grid),
        ("square", two_bumps(80)),
        ("rough", rough(40, 7)),
    ] {
        for v in [
            view(30.0, 25.0, 1.0),
            view(-110.0, -20.0, 2.0),
            view(150.0, 40.0, 1.0),
            view(-60.0, 10.0, 0.5),
        ] {
            let stats = horizon_equals_silhouettes(&g, &v);
            assert!(stats.horizon_decided > 0, "{name} {v:?}");
        }
    }
}

/// Long thin, graded and square grids of the smooth surface: the same pieces, and the
/// silhouette method decides every segment itself (no tie sent to the per-triangle test).
#[test]
fn thin_graded_and_square_grids() {
    let graded: Vec<f64> = (0..60)
        .map(|i| -1.0 + 2.0 * (1.0 - (f64::from(i) / 59.0 * std::f64::consts::FRAC_PI_2).cos()))
        .collect();
    let graded = Grid::from_fn(graded, linspace(-1.0, 1.0, 15), |x, y| {
        (-((x - 0.35).powi(2) + (y - 0.2).powi(2)) * 8.0).exp()
    })
    .unwrap();
    for (name, g) in [
        ("thin", two_bumps_grid(300, 3)),
        ("tall", two_bumps_grid(3, 200)),
        ("graded", graded),
        ("square", two_bumps(40)),
    ] {
        for v in [view(30.0, 25.0, 1.0), view(-110.0, -20.0, 2.0)] {
            let stats = same_pieces(&g, &v);
            assert_eq!(stats.tie_segments, 0, "{name} {v:?}");
            assert!(stats.contour_edges > 0 && stats.seeds >= 1, "{name}");
        }
    }
}

/// Views that make the projection exact (azimuth 0 or 90°, elevation 0) put nodes exactly on
/// other edges: those segments are ties, computed by the per-triangle test, with the same
/// pieces.
#[test]
fn exact_projections_send_ties_to_the_per_triangle_test() {
    let g = two_bumps(20);
    for (az, el) in [(0.0, 0.0), (90.0, 0.0), (0.0, 30.0)] {
        let stats = same_pieces(&g, &view(az, el, 1.0));
        assert!(stats.tie_segments > 0, "{az}/{el}");
    }
}
