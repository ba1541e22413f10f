//! Classification of every display unit of the map area (report §2.3, issue 9 §1, §6).
//!
//! The map area is `width × height` display units. Unit `(c, r)` (`r = 0` at the top) shows the
//! value at the centre of its cell in display coordinates:
//! `x = xmin + (c + ½)/W·(xmax − xmin)`, `y = ymax − (r + ½)/H·(ymax − ymin)`.
//! On a grid's own coordinates that point is evaluated directly; in the planform view
//! `(x, y)` is a physical position, mapped back to `(x/c, η)` by
//! [`interp::planform::Planform::to_parameters`] first. The value is the fine grid's bilinear
//! form `Z = C1·X + C2·Y + C3·XY + C4` in the cell around the point ([`interp::sample`]); points
//! outside the grid or next to a missing node have no value.

use interp::Grid;
use interp::planform::Planform;

use crate::levels::Levels;

/// What one display unit shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// A level `0..K`.
    Level(u16),
    /// No value here (outside the data, or next to a missing node).
    NoData,
    /// Outside the map's domain (off the wing in the planform view): page background.
    Outside,
}

/// The display area: size in units and the coordinate rectangle it covers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapArea {
    /// Units across.
    pub width: u32,
    /// Units down.
    pub height: u32,
    /// `(xmin, xmax)` of the displayed coordinates.
    pub x_range: (f64, f64),
    /// `(ymin, ymax)`.
    pub y_range: (f64, f64),
}

impl MapArea {
    /// The coordinates of the centre of unit `(c, r)` (module docs).
    #[inline]
    pub fn centre(&self, c: u32, r: u32) -> (f64, f64) {
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        (
            x0 + (f64::from(c) + 0.5) / f64::from(self.width) * (x1 - x0),
            y1 - (f64::from(r) + 0.5) / f64::from(self.height) * (y1 - y0),
        )
    }
}

/// The value shown by every unit, row 0 at the top (`NaN` = no value, `-∞` = outside the
/// planform): evaluated once, so that the level range can follow the values drawn.
pub fn sample_area(fine: &Grid, area: &MapArea, planform: Option<&Planform>) -> Vec<f64> {
    let (w, h) = (area.width as usize, area.height as usize);
    let mut out = Vec::with_capacity(w * h);
    match planform {
        None => {
            // one located lattice: x increasing, y increasing (flip rows afterwards)
            let xs: Vec<f64> = (0..area.width).map(|c| area.centre(c, 0).0).collect();
            let ys: Vec<f64> = (0..area.height)
                .rev()
                .map(|r| area.centre(0, r).1)
                .collect();
            let strictly = |v: &[f64]| v.windows(2).all(|p| p[0] < p[1]);
            if strictly(&xs)
                && strictly(&ys)
                && let Ok(lattice) = interp::sample_lattice(fine, xs, ys)
            {
                let vals = lattice.values();
                for r in (0..h).rev() {
                    out.extend_from_slice(&vals[r * w..(r + 1) * w]);
                }
                return out;
            }
            for r in 0..area.height {
                for c in 0..area.width {
                    let (x, y) = area.centre(c, r);
                    out.push(interp::sample(fine, x, y).unwrap_or(f64::NAN));
                }
            }
        }
        Some(p) => {
            let (gx, gy) = (fine.x(), fine.y());
            let (xa, xb) = (gx[0], gx[gx.len() - 1]);
            let (ya, yb) = (gy[0], gy[gy.len() - 1]);
            for r in 0..area.height {
                for c in 0..area.width {
                    let (x, y) = area.centre(c, r);
                    let (xc, eta) = p.to_parameters(x, y);
                    let inside = xc >= xa && xc <= xb && eta >= ya && eta <= yb;
                    out.push(if inside {
                        interp::sample(fine, xc, eta).unwrap_or(f64::NAN)
                    } else {
                        f64::NEG_INFINITY
                    });
                }
            }
        }
    }
    out
}

/// The range `(min, max)` of the finite values in `values`, or `None` if there are none.
pub fn value_range(values: &[f64]) -> Option<(f64, f64)> {
    values
        .iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, &v| match acc {
            None => Some((v, v)),
            Some((a, b)) => Some((v.min(a), v.max(b))),
        })
}

/// Classify sampled values ([`sample_area`]) into units.
pub fn classify_values(values: &[f64], levels: &Levels) -> Vec<Unit> {
    values
        .iter()
        .map(|&z| {
            if z == f64::NEG_INFINITY {
                Unit::Outside
            } else {
                match levels.classify(z) {
                    Some(l) => Unit::Level(l as u16),
                    None => Unit::NoData,
                }
            }
        })
        .collect()
}
