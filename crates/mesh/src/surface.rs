//! The surface of a grid: nodes projected once, grid-line segments, two triangles per cell
//! (report §2.4, Fig. 2.4.1; `algorithms.md` §6–7.2).
//!
//! * Every node with a value is projected **once** ([`crate::view::Projector`]); segments and
//!   triangles refer to nodes by index, so a vertex shared by several triangles and segments is
//!   the same bits everywhere — the exact predicates of [`crate::hidden`] rely on it.
//! * Cell (i, j) with corners (i, j), (i+1, j), (i+1, j+1), (i, j+1) is split by the diagonal
//!   from node (i, j) to node (i+1, j+1) into the triangles [(i, j), (i+1, j), (i+1, j+1)] and
//!   [(i, j), (i+1, j+1), (i, j+1)] — Janssen's P1P2P3 and P1P3P4 with P1 = (i, j). A cell with
//!   a corner without a value (NaN) has no triangles.
//! * The mesh lines are the **grid-line segments** between adjacent nodes that both have values,
//!   first every x-direction segment (row j = 0, 1, … ; i increasing), then every y-direction
//!   segment (column i = 0, 1, … ; j increasing). Diagonals hide but are never drawn.

use glam::DVec3;
use interp::Grid;

use crate::error::MeshError;
use crate::view::{Projector, View};

/// A node index: `j · nx + i`.
pub type NodeId = u32;

/// A drawn grid-line segment between two adjacent nodes with values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Segment {
    /// Start node (the smaller i or j).
    pub a: NodeId,
    /// End node.
    pub b: NodeId,
}

/// A triangle of a cell, vertices as the cell split gives them (not yet oriented on screen).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Triangle {
    /// The three nodes.
    pub nodes: [NodeId; 3],
}

/// A grid's mesh in view coordinates (module docs).
#[derive(Debug, Clone)]
pub struct Surface {
    nx: usize,
    ny: usize,
    /// `[u, v, w]` per node (NaN for nodes without a value).
    view: Vec<[f64; 3]>,
    /// Data z per node (NaN = missing), for colouring by height.
    z: Vec<f64>,
    segments: Vec<Segment>,
    /// Number of x-direction segments (they come first in `segments`).
    x_segments: usize,
    triangles: Vec<Triangle>,
    /// The data's bounding box `(lo, hi)` in placed (x, y) and data z, unexaggerated.
    bounds: (DVec3, DVec3),
    /// The projection every node went through.
    projector: Projector,
    /// The smallest spacing of the grid's x and y coordinates when the nodes are the grid's own
    /// (not placed, [`Surface::new`]); `None` for a placed grid.
    lattice_spacing: Option<f64>,
}

impl Surface {
    /// Project `grid` with `view` and build its segments and triangles.
    pub fn new(grid: &Grid, view: &View) -> Result<Self, MeshError> {
        let mut s = Self::with_positions(grid, view, |x, y| (x, y))?;
        let spacing = |c: &[f64]| {
            c.windows(2)
                .map(|w| w[1] - w[0])
                .fold(f64::INFINITY, f64::min)
        };
        s.lattice_spacing = Some(spacing(grid.x()).min(spacing(grid.y())));
        Ok(s)
    }

    /// [`Surface::new`] with every node (x, y) of the grid placed at `place(x, y)` in the
    /// plane first — e.g. the physical wing planform of (x/c, η) nodes (`interp::planform`).
    /// The topology (segments, cells, diagonals) stays the grid's; hidden-line removal does
    /// not assume a rectilinear lattice.
    pub fn with_positions(
        grid: &Grid,
        view: &View,
        place: impl Fn(f64, f64) -> (f64, f64),
    ) -> Result<Self, MeshError> {
        let (nx, ny) = (grid.nx(), grid.ny());
        let n = nx * ny;
        if n >= u32::MAX as usize {
            return Err(MeshError::TooLarge(n));
        }
        let (zlo, zhi) = grid.z_range().unwrap_or((0.0, 0.0));
        let (x, y) = (grid.x(), grid.y());
        let z = grid.values().to_vec();
        let mut placed = Vec::with_capacity(n);
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for &yy in y {
            for &xx in x {
                let (px, py) = place(xx, yy);
                placed.push((px, py));
                lo = lo.min(DVec3::new(px, py, zlo));
                hi = hi.max(DVec3::new(px, py, zhi));
            }
        }
        check_range(lo, hi, view.exaggeration, place_spacing(&placed, nx, ny))?;
        let projector = Projector::new(view, lo, hi)?;
        let mut coords = Vec::with_capacity(n);
        for (k, &(px, py)) in placed.iter().enumerate() {
            let zz = z[k];
            coords.push(if zz.is_nan() || !px.is_finite() || !py.is_finite() {
                [f64::NAN; 3]
            } else {
                projector.project(px, py, zz)?
            });
        }
        let valid = |i: usize, j: usize| !coords[j * nx + i][0].is_nan();
        let id = |i: usize, j: usize| (j * nx + i) as NodeId;
        let mut segments = Vec::new();
        for j in 0..ny {
            for i in 0..nx.saturating_sub(1) {
                if valid(i, j) && valid(i + 1, j) {
                    segments.push(Segment {
                        a: id(i, j),
                        b: id(i + 1, j),
                    });
                }
            }
        }
        let x_segments = segments.len();
        for i in 0..nx {
            for j in 0..ny.saturating_sub(1) {
                if valid(i, j) && valid(i, j + 1) {
                    segments.push(Segment {
                        a: id(i, j),
                        b: id(i, j + 1),
                    });
                }
            }
        }
        if segments.is_empty() {
            return Err(MeshError::NoSegments);
        }
        let mut triangles = Vec::new();
        for j in 0..ny.saturating_sub(1) {
            for i in 0..nx.saturating_sub(1) {
                if valid(i, j) && valid(i + 1, j) && valid(i + 1, j + 1) && valid(i, j + 1) {
                    let (p1, p2, p3, p4) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                    triangles.push(Triangle {
                        nodes: [p1, p2, p3],
                    });
                    triangles.push(Triangle {
                        nodes: [p1, p3, p4],
                    });
                }
            }
        }
        Ok(Self {
            nx,
            ny,
            view: coords,
            z,
            segments,
            x_segments,
            triangles,
            bounds: (lo, hi),
            projector,
            lattice_spacing: None,
        })
    }

    /// Nodes along x.
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Nodes along y.
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// Whether node `n` (index `j · nx + i`) has a value.
    pub fn has_value(&self, n: usize) -> bool {
        !self.view[n][0].is_nan()
    }
    /// Whether the surface is the graph of z over the grid's own rectilinear (x, y) lattice
    /// ([`Surface::new`], not placed) whose smallest spacing exceeds `relative` times the
    /// largest coordinate (x, y or exaggerated z) of the data box: then it does not pass through
    /// itself, even after rounding of the projected coordinates.
    pub fn is_rectilinear_graph(&self, relative: f64) -> bool {
        let Some(spacing) = self.lattice_spacing else {
            return false;
        };
        let (lo, hi) = self.bounds;
        let s = self.projector.exaggeration();
        let magnitude = [lo.x, lo.y, hi.x, hi.y, s * lo.z, s * hi.z]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        spacing.is_finite() && magnitude.is_finite() && spacing > relative * magnitude
    }
    /// View coordinates `[u, v, w]` of node `n` (NaN if it has no value).
    pub fn node(&self, n: NodeId) -> [f64; 3] {
        self.view[n as usize]
    }
    /// All nodes' view coordinates, index `j · nx + i`.
    pub fn nodes(&self) -> &[[f64; 3]] {
        &self.view
    }
    /// Data value z of node `n` (NaN if missing).
    pub fn height(&self, n: NodeId) -> f64 {
        self.z[n as usize]
    }
    /// The grid-line segments (module docs for the order).
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }
    /// How many of [`Self::segments`] run along x (they come first).
    pub fn x_segment_count(&self) -> usize {
        self.x_segments
    }
    /// The triangles, two per cell with four values.
    pub fn triangles(&self) -> &[Triangle] {
        &self.triangles
    }
    /// The bounding box `(u_min, v_min, u_max, v_max)` of every node with a value.
    pub fn view_bounds(&self) -> (f64, f64, f64, f64) {
        let mut b = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for p in self.view.iter().filter(|p| !p[0].is_nan()) {
            b = (b.0.min(p[0]), b.1.min(p[1]), b.2.max(p[0]), b.3.max(p[1]));
        }
        b
    }
    /// The data's bounding box `(lo, hi)`: placed x and y of every node, the grid's z range
    /// (unexaggerated data values).
    pub fn data_bounds(&self) -> (DVec3, DVec3) {
        self.bounds
    }
    /// The projection of the nodes, for other points of the same scene (e.g. an axes box).
    pub fn projector(&self) -> &Projector {
        &self.projector
    }
    /// The depth range `(w_min, w_max)` of every node with a value.
    pub fn depth_range(&self) -> (f64, f64) {
        self.view
            .iter()
            .filter(|p| !p[0].is_nan())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[2]), hi.max(p[2]))
            })
    }
    /// The point at parameter `t` of segment `s` in view coordinates: exactly the end nodes'
    /// coordinates at t = 0 and t = 1, `a + t·(b − a)` between.
    pub fn point_on(&self, s: Segment, t: f64) -> [f64; 3] {
        let (a, b) = (self.node(s.a), self.node(s.b));
        if t <= 0.0 {
            a
        } else if t >= 1.0 {
            b
        } else {
            std::array::from_fn(|k| a[k] + t * (b[k] - a[k]))
        }
    }
    /// The data value at parameter `t` of segment `s` (linear between its nodes).
    pub fn height_on(&self, s: Segment, t: f64) -> f64 {
        let (a, b) = (self.height(s.a), self.height(s.b));
        a + t * (b - a)
    }
}

/// The largest magnitude of a coordinate (x, y, exaggerated z; and so of the view
/// coordinates, a rotation of them) for which the exact predicates cannot overflow: orient3d
/// multiplies three differences of coordinates.
pub const MAX_COORDINATE: f64 = 1e100;
/// The smallest spacing of grid nodes for which products of differences cannot underflow.
pub const MIN_SPACING: f64 = 1e-100;

/// The smallest positive spacing between neighbouring placed nodes along the rows and columns.
fn place_spacing(placed: &[(f64, f64)], nx: usize, ny: usize) -> f64 {
    let mut min = f64::INFINITY;
    let mut see = |a: (f64, f64), b: (f64, f64)| {
        let d = (a.0 - b.0).abs().max((a.1 - b.1).abs());
        if d > 0.0 {
            min = min.min(d);
        }
    };
    for j in 0..ny {
        for i in 0..nx {
            let k = j * nx + i;
            if i + 1 < nx {
                see(placed[k], placed[k + 1]);
            }
            if j + 1 < ny {
                see(placed[k], placed[k + nx]);
            }
        }
    }
    min
}

/// The data box `lo..hi` (z unexaggerated) within [`MAX_COORDINATE`] and the spacing at least
/// [`MIN_SPACING`] (module docs: the predicates are exact only without overflow or underflow).
fn check_range(lo: DVec3, hi: DVec3, exaggeration: f64, spacing: f64) -> Result<(), MeshError> {
    let s = exaggeration.abs();
    let largest = [lo.x, lo.y, hi.x, hi.y, s * lo.z, s * hi.z]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let err = |what, value| MeshError::OutOfRange {
        what,
        value,
        max: MAX_COORDINATE,
        min: MIN_SPACING,
    };
    if largest.is_nan() || largest > MAX_COORDINATE {
        return Err(err("largest coordinate", largest));
    }
    if spacing.is_finite() && spacing < MIN_SPACING {
        return Err(err("smallest spacing", spacing));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_removes_its_cells_but_not_the_other_segments() {
        let x = vec![0.0, 1.0, 2.0];
        let y = vec![0.0, 1.0];
        let mut z = vec![0.0; 6];
        z[2] = f64::NAN; // node (2, 0)
        let g = Grid::new(x, y, z).unwrap();
        let s = Surface::new(&g, &View::default()).unwrap();
        // x segments: row 0: (0,0)-(1,0) only; row 1: two. y segments: i = 0, 1 (i = 2 missing).
        assert_eq!(s.segments().len(), 1 + 2 + 2);
        assert_eq!(s.x_segment_count(), 3);
        assert_eq!(s.triangles().len(), 2);
        assert_eq!(s.triangles()[0].nodes, [0, 1, 4]);
        assert_eq!(s.triangles()[1].nodes, [0, 4, 3]);
    }

    #[test]
    fn huge_or_tiny_coordinates_are_errors_not_a_dot() {
        let g = Grid::new(
            vec![0.0, 1.0],
            vec![0.0, 1.0],
            vec![-1e308, 1e308, 0.0, 1.0],
        )
        .unwrap();
        let e = Surface::new(&g, &View::default()).unwrap_err();
        assert!(e.to_string().contains("largest coordinate is 1e308"), "{e}");
        let big = View {
            exaggeration: 1e99,
            ..View::default()
        };
        let g = Grid::new(vec![0.0, 1.0], vec![0.0, 1.0], vec![0.0, 50.0, 0.0, 1.0]).unwrap();
        assert!(Surface::new(&g, &big).is_err());
        let g = Grid::new(vec![0.0, 1e-200], vec![0.0, 1.0], vec![0.0; 4]).unwrap();
        let e = Surface::new(&g, &View::default()).unwrap_err();
        assert!(e.to_string().contains("smallest spacing is 1e-200"), "{e}");
        // the largest allowed still draws
        let g = Grid::new(vec![0.0, 1.0], vec![0.0, 1.0], vec![-1e99, 1e99, 0.0, 1.0]).unwrap();
        let s = Surface::new(&g, &View::default()).unwrap();
        assert!(!crate::visible_pieces(&s).pieces.is_empty());
    }

    #[test]
    fn all_missing_is_an_error() {
        let g = Grid::new(vec![0.0, 1.0], vec![0.0, 1.0], vec![f64::NAN; 4]).unwrap();
        assert_eq!(
            Surface::new(&g, &View::default()).unwrap_err(),
            MeshError::NoSegments
        );
    }
}
