//! Classification against an independent computation on an analytic field (issue 9
//! acceptance): levels exact away from boundaries, and every colour edge lies where z crosses a
//! level boundary.

use contour::classify::{MapArea, classify_values, sample_area, value_range};
use contour::{Levels, Unit};
use interp::{Grid, linspace};

/// Values this close to a boundary (in units of one level) may round either way.
const BOUNDARY_GUARD_LEVELS: f64 = 1e-9;

fn field(x: f64, y: f64) -> f64 {
    (3.0 * x).sin() * (2.0 * y).cos() + 0.3 * x
}

/// Our own bilinear evaluation on a uniform lattice (not interp's code): cell by floor, weights
/// by the fractional position.
fn bilinear(xs: &[f64], ys: &[f64], z: &[f64], x: f64, y: f64) -> f64 {
    let (nx, ny) = (xs.len(), ys.len());
    let hx = (xs[nx - 1] - xs[0]) / (nx - 1) as f64;
    let hy = (ys[ny - 1] - ys[0]) / (ny - 1) as f64;
    let i = (((x - xs[0]) / hx).floor() as usize).min(nx - 2);
    let j = (((y - ys[0]) / hy).floor() as usize).min(ny - 2);
    let (u, v) = ((x - xs[i]) / hx, (y - ys[j]) / hy);
    let at = |a: usize, b: usize| z[b * nx + a];
    (1.0 - u) * (1.0 - v) * at(i, j)
        + u * (1.0 - v) * at(i + 1, j)
        + (1.0 - u) * v * at(i, j + 1)
        + u * v * at(i + 1, j + 1)
}

#[test]
fn levels_match_an_independent_classification() {
    let (xs, ys) = (linspace(0.0, 2.0, 41), linspace(-1.0, 0.5, 31));
    let grid = Grid::from_fn(xs.clone(), ys.clone(), field).unwrap();
    let fine = interp::refine(&grid, 4, 4).unwrap();
    let area = MapArea {
        width: 173,
        height: 119,
        x_range: (0.0, 2.0),
        y_range: (-1.0, 0.5),
    };
    let values = sample_area(&fine, &area, None);
    let (lo, hi) = value_range(&values).unwrap();
    let k = 13;
    let levels = Levels::uniform(lo, hi, k).unwrap();
    let units = classify_values(&values, &levels);
    let (fx, fy, fz) = (fine.x().to_vec(), fine.y().to_vec(), fine.values().to_vec());
    let mut indep = Vec::new();
    for r in 0..area.height {
        for c in 0..area.width {
            let x = (f64::from(c) + 0.5) / 173.0 * 2.0;
            let y = 0.5 - (f64::from(r) + 0.5) / 119.0 * 1.5;
            indep.push(bilinear(&fx, &fy, &fz, x, y));
        }
    }
    let (ilo, ihi) = indep
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    assert!((ilo - lo).abs() < 1e-12 && (ihi - hi).abs() < 1e-12);
    let level_of = |z: f64| -> Option<usize> {
        let t = (z - ilo) / (ihi - ilo) * k as f64;
        ((t - t.round()).abs() > BOUNDARY_GUARD_LEVELS).then(|| (t.floor() as usize).min(k - 1))
    };
    let mut checked = 0;
    for (u, &z) in units.iter().zip(&indep) {
        if let Some(want) = level_of(z) {
            assert_eq!(*u, Unit::Level(want as u16), "z = {z}");
            checked += 1;
        }
    }
    assert!(checked * 100 > units.len() * 99);
    // colour edges: between neighbours of levels a < b, z crosses boundaries a+1..=b
    let bounds = levels.boundaries();
    let w = area.width as usize;
    let mut edges = 0;
    for idx in 0..units.len() {
        for nb in [idx + 1, idx + w] {
            if nb >= units.len() || (nb == idx + 1 && nb % w == 0) {
                continue;
            }
            let (Unit::Level(a), Unit::Level(b)) = (units[idx], units[nb]) else {
                panic!("every unit has a level here");
            };
            if a == b {
                continue;
            }
            edges += 1;
            let (za, zb) = (indep[idx], indep[nb]);
            let (la, lb, zl, zh) = if a < b {
                (a, b, za, zb)
            } else {
                (b, a, zb, za)
            };
            const ROUNDING: f64 = 1e-12;
            for &bd in &bounds[la as usize + 1..=lb as usize] {
                assert!(
                    zl <= bd + ROUNDING && bd <= zh + ROUNDING,
                    "edge {za}→{zb} vs {bd}"
                );
            }
        }
    }
    assert!(edges > 500, "the field has many colour edges: {edges}");
}

#[test]
fn nan_nodes_and_outside_give_no_data() {
    let xs = linspace(0.0, 1.0, 5);
    let ys = linspace(0.0, 1.0, 5);
    let mut z: Vec<f64> = (0..25).map(f64::from).collect();
    z[12] = f64::NAN;
    let g = Grid::new(xs, ys, z).unwrap();
    // the map reaches half a grid beyond the data on the left: x in [−0.5, 1]
    let area = MapArea {
        width: 30,
        height: 20,
        x_range: (-0.5, 1.0),
        y_range: (0.0, 1.0),
    };
    let units = classify_values(
        &sample_area(&g, &area, None),
        &Levels::uniform(0.0, 24.0, 4).unwrap(),
    );
    let at = |c: usize, r: usize| units[r * 30 + c];
    // unit (c, r) shows x = −0.5 + (c + ½)/30·1.5: columns 0..=9 lie left of the grid
    for r in 0..20 {
        for c in 0..10 {
            assert_eq!(at(c, r), Unit::NoData, "outside at ({c}, {r})");
        }
        for c in 10..30 {
            let x = -0.5 + (c as f64 + 0.5) / 30.0 * 1.5;
            let y = 1.0 - (r as f64 + 0.5) / 20.0;
            // the missing node (0.5, 0.5) takes its four cells with it
            let near_nan = (x - 0.5).abs() < 0.25 && (y - 0.5).abs() < 0.25;
            assert_eq!(
                at(c, r) == Unit::NoData,
                near_nan,
                "({c}, {r}) at ({x}, {y})"
            );
        }
    }
    // top-left of the data (x ≈ 0, y ≈ 1): z ≈ 20 of 0..24, level 3
    assert_eq!(at(10, 0), Unit::Level(3));
}
