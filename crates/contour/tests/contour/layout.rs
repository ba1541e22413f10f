//! The decorated page (1280 × 1024): the drawing, from the x-axis title at the bottom to the top
//! of the title, is centred vertically, so no empty band is left above the title — for the
//! default map, the largest, a small one and a planform-shaped (shorter) one.

use contour::map::{ABOVE_MAP, BELOW_MAP, MAX_DECORATED_MAP_SIZE, map_bottom};
use contour::{LevelChoice, contour_map};
use interp::{Grid, linspace};
use scene::{Primitive, TEK4115_HEIGHT};

use crate::isoline_labels::options;

#[test]
fn the_drawing_is_centred_between_equal_empty_bands() {
    let g = Grid::from_fn(linspace(0.0, 1.0, 9), linspace(0.0, 2.0, 9), |x, y| x * y).unwrap();
    for size in [(720, 720), MAX_DECORATED_MAP_SIZE, (300, 200), (800, 400)] {
        let mut o = options(LevelChoice::Count(6), None, size);
        o.isoline_labels = false;
        let map = contour_map(&g, &o).unwrap();
        let bottom = map.origin.1;
        assert_eq!(bottom, map_bottom(size.1));
        // the highest and lowest ink of the scene's lines and texts
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for item in &map.scene.items {
            match item {
                Primitive::Polyline(p) => {
                    for q in &p.points {
                        (lo, hi) = (lo.min(q.y), hi.max(q.y));
                    }
                }
                Primitive::Text(t) => {
                    let rows = if t.rotation_degrees == 0.0 {
                        t.height
                    } else {
                        0.0
                    };
                    (lo, hi) = (lo.min(t.origin.y), hi.max(t.origin.y + rows));
                }
                _ => {}
            }
        }
        let page = f64::from(TEK4115_HEIGHT);
        let (below, above) = (lo, page - hi);
        // the title's top and the x title's baseline bound the drawing: equal bands, to the
        // rounding of one pixel and the half-unit snapping of text origins
        assert!(
            (above - below).abs() <= 2.5,
            "{size:?}: {below} below, {above} above"
        );
        let drawing = f64::from(BELOW_MAP + size.1 + ABOVE_MAP);
        assert!(
            (hi - lo - drawing).abs() <= 1.5,
            "{size:?}: {} vs {drawing}",
            hi - lo
        );
    }
}
