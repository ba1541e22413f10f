//! Inputs whose arithmetic would leave the finite numbers: a clear error, never a wrong
//! picture with success (issue 23, category 4).

use contour::{ContourError, LevelChoice, contour_map, map_only};
use interp::{Grid, linspace};

use crate::isoline_labels::options;

fn error(g: &Grid, range: Option<(f64, f64)>) -> String {
    let o = options(LevelChoice::Count(8), range, (300, 300));
    let a = contour_map(g, &o).err().map(|e| e.to_string());
    let b = map_only(g, &o).err().map(|e| e.to_string());
    assert_eq!(a, b, "the decorated map and the map alone agree");
    a.expect("an error")
}

#[test]
fn overflowing_ranges_values_and_empty_extents_are_errors() {
    let g = Grid::from_fn(linspace(0.0, 1.0, 5), linspace(0.0, 1.0, 5), |x, y| x + y).unwrap();
    // --range whose width overflows
    let e = error(&g, Some((-1e308, 1e308)));
    assert!(e.contains("HI − LO overflows"), "{e}");
    // values near the largest number: the bilinear form would overflow
    let huge = Grid::from_fn(linspace(0.0, 1.0, 5), linspace(0.0, 1.0, 5), |x, _| {
        if x > 0.5 { 1.7e308 } else { -1.7e308 }
    })
    .unwrap();
    let e = error(&huge, None);
    assert!(e.contains("values reach 1.7e308"), "{e}");
    // one column of nodes has no area
    let line = Grid::new(vec![0.5], linspace(0.0, 1.0, 4), vec![1.0, 2.0, 3.0, 4.0]).unwrap();
    let e = error(&line, None);
    assert!(e.contains("at least two nodes in x and in y"), "{e}");
    // a large but finite field still maps, over its whole range
    let big = Grid::from_fn(linspace(0.0, 1.0, 5), linspace(0.0, 1.0, 5), |x, y| {
        1e299 * (x - y)
    })
    .unwrap();
    let map = contour_map(&big, &options(LevelChoice::Count(8), None, (300, 300))).unwrap();
    assert_eq!(map.no_data_units(), 0);
    assert!(matches!(
        contour::Levels::uniform(f64::MIN, f64::MAX, 3),
        Err(ContourError::Levels(_))
    ));
}
