//! The bin grid only prunes: bucketed and all-pairs hidden-line removal give the same pieces,
//! bit for bit (same predicates on the same candidates in a different order, united).

use interp::{Grid, linspace};
use mesh::{Bucketing, Surface, View, visible_pieces_with};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn bucketed_equals_all_pairs(
        seed in 0u64..1000,
        az in -180.0f64..180.0,
        el in -89.0f64..89.0,
        n in 3usize..12,
    ) {
        let x = linspace(0.0, 1.0, n);
        let g = Grid::from_fn(x.clone(), x, |x, y| {
            let h = ((x * 7.3 + y * 3.1 + seed as f64 * 0.37).sin() * 43758.5453).fract();
            0.4 * h + 0.3 * (5.0 * x).sin() * (4.0 * y).cos()
        }).unwrap();
        let v = View { azimuth_deg: az, elevation_deg: el, ..View::default() };
        let s = Surface::new(&g, &v).unwrap();
        let a = visible_pieces_with(&s, Bucketing::Uniform);
        let b = visible_pieces_with(&s, Bucketing::AllPairs);
        prop_assert_eq!(a.pieces, b.pieces);
    }
}
