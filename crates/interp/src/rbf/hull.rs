//! The convex hull of the data, for "inside the data" (the nodes a grid fills without
//! extrapolation, as for Akima): Andrew's monotone chain over the points sorted by (x, y), with
//! the exact `orient2d` of the `robust` crate, so a node on the hull's border is inside and the
//! answer never depends on round-off.

use robust::{Coord, orient2d};

/// A convex polygon, counter-clockwise, without collinear vertices.
#[derive(Debug, Clone)]
pub struct ConvexHull {
    vertices: Vec<(f64, f64)>,
}

fn c((x, y): (f64, f64)) -> Coord<f64> {
    Coord { x, y }
}

impl ConvexHull {
    /// The hull of points sorted by (x, y) without duplicates; `None` if they are collinear.
    pub fn of_sorted(points: &[(f64, f64)]) -> Option<Self> {
        if points.len() < 3 {
            return None;
        }
        let mut lower: Vec<(f64, f64)> = Vec::new();
        for &p in points {
            while lower.len() >= 2
                && orient2d(c(lower[lower.len() - 2]), c(lower[lower.len() - 1]), c(p)) <= 0.0
            {
                lower.pop();
            }
            lower.push(p);
        }
        let mut upper: Vec<(f64, f64)> = Vec::new();
        for &p in points.iter().rev() {
            while upper.len() >= 2
                && orient2d(c(upper[upper.len() - 2]), c(upper[upper.len() - 1]), c(p)) <= 0.0
            {
                upper.pop();
            }
            upper.push(p);
        }
        lower.pop();
        upper.pop();
        lower.extend(upper);
        (lower.len() >= 3).then_some(Self { vertices: lower })
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[(f64, f64)] {
        &self.vertices
    }

    /// Whether (x, y) is inside or on the border (exact).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let n = self.vertices.len();
        (0..n).all(|i| {
            orient2d(
                c(self.vertices[i]),
                c(self.vertices[(i + 1) % n]),
                c((x, y)),
            ) >= 0.0
        })
    }

    /// For every node of the lattice `xs × ys` (x fastest), whether it is inside (exact for
    /// every node: nodes well inside a row's interval are accepted without a test, the few
    /// near its ends are tested with [`Self::contains`]).
    pub fn lattice_mask(&self, xs: &[f64], ys: &[f64]) -> Vec<bool> {
        let (nx, ny) = (xs.len(), ys.len());
        let mut mask = vec![false; nx * ny];
        let n = self.vertices.len();
        let span = self
            .vertices
            .iter()
            .fold(0.0f64, |m, &(x, y)| m.max(x.abs()).max(y.abs()))
            .max(f64::MIN_POSITIVE);
        let margin = 1e-9 * span;
        let (ymin, ymax) = self
            .vertices
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v.1), b.max(v.1))
            });
        for (j, &y) in ys.iter().enumerate() {
            // Rows near the lowest or highest vertex are tested node by node.
            let deep = y > ymin + margin && y < ymax - margin;
            // The row's chord through the polygon, approximately.
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for i in 0..n {
                let (a, b) = (self.vertices[i], self.vertices[(i + 1) % n]);
                let (ylo, yhi) = (a.1.min(b.1), a.1.max(b.1));
                if y < ylo - margin || y > yhi + margin {
                    continue;
                }
                let x = if a.1 == b.1 {
                    lo = lo.min(a.0.min(b.0));
                    hi = hi.max(a.0.max(b.0));
                    continue;
                } else {
                    a.0 + (b.0 - a.0) * ((y - a.1) / (b.1 - a.1)).clamp(0.0, 1.0)
                };
                lo = lo.min(x);
                hi = hi.max(x);
            }
            if lo > hi {
                continue;
            }
            let row = &mut mask[j * nx..(j + 1) * nx];
            let start = xs.partition_point(|&x| x < lo - margin);
            let end = xs.partition_point(|&x| x <= hi + margin);
            for i in start..end {
                let x = xs[i];
                row[i] = if deep && x > lo + margin && x < hi - margin {
                    true
                } else {
                    self.contains(x, y)
                };
            }
        }
        mask
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_and_mask_agree_with_the_exact_test() {
        let mut pts = vec![
            (0.0, 0.0),
            (1.0, 0.0),
            (0.5, 0.5),
            (0.0, 1.0),
            (0.3, 0.3),
            (1.0, 1.0),
            (0.5, 0.0),
        ];
        pts.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let h = ConvexHull::of_sorted(&pts).unwrap();
        assert_eq!(h.vertices().len(), 4, "{:?}", h.vertices());
        assert!(h.contains(0.5, 0.0) && h.contains(1.0, 1.0) && !h.contains(1.0 + 1e-15, 0.5));
        // A triangle with slanted sides: the mask equals the exact test node by node.
        let tri = ConvexHull::of_sorted(&[(0.0, 0.0), (0.3, 1.0), (1.0, 0.2)]).unwrap();
        let xs = crate::linspace(-0.1, 1.1, 97);
        let ys = crate::linspace(-0.1, 1.1, 89);
        let m = tri.lattice_mask(&xs, &ys);
        for (j, &y) in ys.iter().enumerate() {
            for (i, &x) in xs.iter().enumerate() {
                assert_eq!(m[j * xs.len() + i], tri.contains(x, y), "({x}, {y})");
            }
        }
        assert!(ConvexHull::of_sorted(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)]).is_none());
    }
}
