//! Iso-lines: marching squares on the fine grid at a value `t`, segments chained into
//! polylines (issue 9 §3).
//!
//! Each cell with four values is cut where `z` crosses `t` along its edges; a corner is "high"
//! when `z ≥ t`. The crossing on an edge is linear between its two corners (the bilinear form
//! restricted to the edge, so the lines lie exactly where the classified colours change along
//! grid lines). The two saddle cases (high corners diagonal) are resolved by the cell-centre
//! value `(z₀₀ + z₁₀ + z₀₁ + z₁₁)/4`, which is the bilinear form at the centre. Segments are
//! chained through the edge they share (every crossing belongs to at most two cells), so chains
//! are exact: open lines end on the grid boundary or at a missing node, closed lines repeat
//! their first point at the end.

use std::collections::HashMap;

use interp::Grid;

/// An edge of the grid: `(i, j, vertical)` — the edge from node `(i, j)` to `(i+1, j)`
/// (horizontal) or to `(i, j+1)` (vertical).
type EdgeId = (usize, usize, bool);

/// The iso-lines of `grid` at value `t`, each a polyline of grid coordinates `(x, y)`.
pub fn isolines(grid: &Grid, t: f64) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (grid.nx(), grid.ny());
    let (gx, gy) = (grid.x(), grid.y());
    let z = |i: usize, j: usize| grid.z(i, j);
    let point = |e: EdgeId| -> (f64, f64) {
        let (i, j, vertical) = e;
        let (a, b, (ax, ay), (bx, by)) = if vertical {
            (z(i, j), z(i, j + 1), (gx[i], gy[j]), (gx[i], gy[j + 1]))
        } else {
            (z(i, j), z(i + 1, j), (gx[i], gy[j]), (gx[i + 1], gy[j]))
        };
        let s = ((t - a) / (b - a)).clamp(0.0, 1.0);
        (ax + s * (bx - ax), ay + s * (by - ay))
    };
    let mut segments: Vec<(EdgeId, EdgeId)> = Vec::new();
    for j in 0..ny.saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            let (z00, z10, z01, z11) = (z(i, j), z(i + 1, j), z(i, j + 1), z(i + 1, j + 1));
            if [z00, z10, z01, z11].iter().any(|v| v.is_nan()) {
                continue;
            }
            let bottom = (i, j, false);
            let top = (i, j + 1, false);
            let left = (i, j, true);
            let right = (i + 1, j, true);
            let code = usize::from(z00 >= t)
                | usize::from(z10 >= t) << 1
                | usize::from(z11 >= t) << 2
                | usize::from(z01 >= t) << 3;
            let centre_high = (z00 + z10 + z01 + z11) / 4.0 >= t;
            match code {
                0 | 15 => {}
                1 | 14 => segments.push((left, bottom)),
                2 | 13 => segments.push((bottom, right)),
                3 | 12 => segments.push((left, right)),
                4 | 11 => segments.push((right, top)),
                6 | 9 => segments.push((bottom, top)),
                7 | 8 => segments.push((left, top)),
                5 => {
                    // high at (0,0) and (1,1)
                    if centre_high {
                        segments.push((left, top));
                        segments.push((bottom, right));
                    } else {
                        segments.push((left, bottom));
                        segments.push((right, top));
                    }
                }
                10 => {
                    // high at (1,0) and (0,1)
                    if centre_high {
                        segments.push((left, bottom));
                        segments.push((right, top));
                    } else {
                        segments.push((left, top));
                        segments.push((bottom, right));
                    }
                }
                _ => {}
            }
        }
    }
    chain(&segments)
        .into_iter()
        .map(|edges| edges.into_iter().map(point).collect())
        .collect()
}

/// Chain segments sharing an edge into polylines of edges.
fn chain(segments: &[(EdgeId, EdgeId)]) -> Vec<Vec<EdgeId>> {
    let mut at: HashMap<EdgeId, Vec<usize>> = HashMap::with_capacity(segments.len() * 2);
    for (k, &(a, b)) in segments.iter().enumerate() {
        at.entry(a).or_default().push(k);
        at.entry(b).or_default().push(k);
    }
    let mut used = vec![false; segments.len()];
    let mut lines = Vec::new();
    let other = |k: usize, e: EdgeId| {
        let (a, b) = segments[k];
        if a == e { b } else { a }
    };
    let next_unused = |e: EdgeId, used: &[bool]| -> Option<usize> {
        at.get(&e)?.iter().copied().find(|&k| !used[k])
    };
    // open chains first (start at an edge with one segment), then the closed loops
    let mut starts: Vec<usize> = (0..segments.len()).collect();
    starts.sort_by_key(|&k| {
        let (a, b) = segments[k];
        usize::from(at[&a].len() != 1 && at[&b].len() != 1)
    });
    for k0 in starts {
        if used[k0] {
            continue;
        }
        used[k0] = true;
        let (a, b) = segments[k0];
        let (first, mut end) = if at[&b].len() == 1 && at[&a].len() != 1 {
            (b, a)
        } else {
            (a, b)
        };
        let mut line = vec![first, end];
        while let Some(k) = next_unused(end, &used) {
            used[k] = true;
            end = other(k, end);
            line.push(end);
        }
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use interp::linspace;

    #[test]
    fn a_cone_gives_one_closed_circle_at_the_right_radius() {
        let g = Grid::from_fn(linspace(-1.0, 1.0, 81), linspace(-1.0, 1.0, 81), |x, y| {
            (x * x + y * y).sqrt()
        })
        .unwrap();
        let lines = isolines(&g, 0.5);
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        assert_eq!(l.first(), l.last(), "closed");
        // linear interpolation of a cone along grid edges: within a cell's sagitta
        const CHORD_ERROR: f64 = 2e-3;
        for &(x, y) in l {
            assert!(
                ((x * x + y * y).sqrt() - 0.5).abs() < CHORD_ERROR,
                "({x}, {y})"
            );
        }
    }

    #[test]
    fn a_ramp_gives_one_open_line_across() {
        let g = Grid::from_fn(linspace(0.0, 1.0, 11), linspace(0.0, 2.0, 5), |x, _| x).unwrap();
        let lines = isolines(&g, 0.35);
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].len(), 5);
        for &(x, _) in &lines[0] {
            assert!((x - 0.35).abs() < 1e-12);
        }
    }
}
