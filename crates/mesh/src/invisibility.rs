//! Hidden-line removal by **quantitative invisibility** (Appel 1967) over the silhouette and
//! boundary edges, with exact predicates: the default method, output-sensitive, and equal bit for
//! bit to the per-triangle test of [`crate::hidden`] wherever it applies (below).
//!
//! **Model.** For a point X of a grid-line segment S, let QI(X) be the number of surface layers
//! strictly in front of it (triangles other than S's own whose projection covers X and whose
//! plane is nearer there). X is hidden exactly when QI(X) ≥ 1 — the per-triangle rule of
//! [`crate::hidden`]. Along S, QI changes only where S passes behind a **contour edge**: an edge
//! of the triangulation (grid line or cell diagonal) whose adjacent triangles do not lie on both
//! sides of it on the screen — a boundary edge (one triangle, also beside missing nodes) or a
//! fold (both triangles on the same side, a silhouette). Crossing behind a contour edge E from
//! one side of it to the other changes QI by the number of E's triangles on the side entered
//! minus those on the side left (a triangle seen edge-on counts on neither side: it hides
//! nothing). Crossing an ordinary edge changes nothing: one triangle of the layer hands over to
//! the next. So a segment needs only
//!
//! * QI at its start node A (propagated node to node along each grid row, from one count by
//!   brute force at the first node),
//! * the triangles around A and around its end B (the 1-ring) that cover it near the node —
//!   none at a **proper** node, whose six triangles all face the same way and wind once around
//!   it (checked exactly: the orientations and the winding number of the link polygon), and
//! * its crossings with the contour edges (found through [`SegmentBins`], typically none or a
//!   few), each decided exactly: the crossing by `orient2d`, which one is nearer by one
//!   `orient3d` (the plane through S and one end of E against E's other end).
//!
//! A piece ends where QI leaves 0, at the cut t = o_A/(o_A − o_B) of the contour edge computed
//! with the edge's end points in node-index order — the cut the per-triangle test computes for
//! that edge, so the pieces are the same numbers.
//!
//! **Where it applies.** The argument needs a surface that does not pass through itself: a
//! segment and a triangle that share no node never meet in 3-D. That holds for a grid of z over
//! a rectilinear (x, y) lattice ([`Surface::new`]; orthographic or perspective, which maps lines
//! to lines and keeps depth order) whose smallest spacing is not lost in the rounding of the
//! coordinates (more than 10⁻⁹ of their magnitude). A placed grid ([`Surface::with_positions`])
//! uses the per-triangle test throughout.
//!
//! **Ties go to the per-triangle test.** Every decision above is a sign; when one is zero — S
//! through a contour node, along a contour edge, collinear with an edge at A or B, touching E in
//! 3-D, or a seed node on a triangle's boundary — that segment is computed by the per-triangle
//! test ([`crate::hidden`], uniform bins) instead, and QI is counted afresh at the next node.
//! Every y-direction segment also checks its end: QI propagated along it must equal the row's
//! value at its end node, or the segment is recomputed the same way (counted in
//! [`HiddenLineStats::mismatches`]; none is expected). The cuts can differ from the per-triangle
//! union only where a segment passes within rounding (a few units in the last place) of a contour
//! node: there the per-triangle union takes the larger of two nearly equal cuts and this method
//! the contour edge's.
//!
//! **Cost.** O(N) to classify the triangles, edges and nodes of an N-node grid, then per segment
//! O(1) at proper nodes plus the contour edges near it: for a smooth surface the contour edges
//! are the boundary and the silhouette curves, O(√N), so the whole is O(N) whatever the shape of
//! the cells; a long thin grid no longer tests every strip that crosses a long segment.
//!
//! (Over 600 lines, not split: the classification, the 1-ring terms, the crossings, the seeds and
//! the row and column passes all read one private state, `Invisibility`, which the horizon
//! ([`crate::horizon`]) reuses piece by piece.)

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;
use robust::{Coord, Coord3D, orient2d, orient3d};

use crate::bins::BinGrid;
use crate::hidden::{
    HiddenLineStats, MIN_PIECE_PARAMETER, Occluder, Visibility, VisiblePiece, complement,
    hidden_intervals, prepare_occluders,
};
use crate::segment_bins::{PlaneSegment, SegmentBins};
use crate::surface::{NodeId, Segment, Surface};

/// Vertex QI not known (not reached, or its count was a tie).
const UNKNOWN: i32 = i32::MIN;
/// No triangles in this cell.
const NO_CELL: u32 = u32::MAX;
/// Segments handed to one parallel task in the y pass.
const SEGMENTS_PER_TASK: usize = 512;
/// Seeds counted by a linear scan of the triangles before the uniform bins are built.
const LINEAR_SEEDS: u64 = 16;
/// A grid whose smallest spacing is below this fraction of its coordinates' magnitude uses the
/// per-triangle test (module docs).
const MIN_RELATIVE_SPACING: f64 = 1e-9;

/// A decision had a zero sign: the caller uses the per-triangle test (module docs).
pub(crate) struct Tie;

/// A contour edge: nodes `p < q` and the change of QI when a segment passes behind it from
/// the side where `orient2d(p, q, ·) < 0` to the side where it is `> 0`.
#[derive(Debug, Clone, Copy)]
struct ContourEdge {
    p: NodeId,
    q: NodeId,
    delta: i32,
}

fn c2(p: [f64; 3]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}
fn c3(p: [f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}
fn sign(x: f64) -> i32 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// Whether [`visible_pieces`] applies to `surface` (module docs, "Where it applies").
pub fn applies(surface: &Surface) -> bool {
    surface.is_rectilinear_graph(MIN_RELATIVE_SPACING)
}

/// The per-triangle machinery for ties, built on first use.
struct PerTriangle {
    occluders: Vec<Occluder>,
    bins: BinGrid,
}

/// Counters shared by the parallel passes.
#[derive(Default)]
struct Counters {
    pairs: AtomicU64,
    crossing_tests: AtomicU64,
    ties: AtomicU64,
    seeds: AtomicU64,
    mismatches: AtomicU64,
}

impl Counters {
    fn add(c: &AtomicU64, n: u64) {
        if n > 0 {
            c.fetch_add(n, Ordering::Relaxed);
        }
    }
}

/// Per-task scratch space.
#[derive(Default)]
pub(crate) struct Scratch {
    near: Vec<u32>,
    /// Per contour edge, the stamp of the last segment that listed it (dedupes `near`).
    seen: Vec<u32>,
    stamp: u32,
    /// The QI changes of the last [`Invisibility::crossings_near`]: (parameter, change).
    pub(crate) crossings: Vec<(f64, i32)>,
    hidden: Vec<(f64, f64)>,
    /// The pieces of the last [`Invisibility::segment`].
    pub(crate) pieces: Vec<VisiblePiece>,
    pairs: u64,
    crossing_tests: u64,
}

pub(crate) struct Invisibility<'s> {
    surface: &'s Surface,
    nodes: &'s [[f64; 3]],
    nx: usize,
    ny: usize,
    /// Index of cell (i, j)'s first triangle (the second follows), or [`NO_CELL`].
    cell_triangle: Vec<u32>,
    /// Sign of `orient2d` of each triangle's nodes as listed (0: seen edge-on).
    orientation: Vec<i8>,
    /// Nodes whose 1-ring hides no segment leaving them (module docs).
    proper: Vec<bool>,
    contours: Vec<ContourEdge>,
    /// Each contour edge's depth key when built by [`Self::with_depth_keys`] (the contour
    /// edges then in decreasing key order), else empty.
    keys: Vec<u32>,
    bins: SegmentBins,
    per_triangle: OnceLock<PerTriangle>,
    counters: Counters,
}

impl<'s> Invisibility<'s> {
    pub(crate) fn new(surface: &'s Surface) -> Self {
        Self::with_listings(surface, crate::segment_bins::MAX_LISTINGS_PER_ITEM)
    }

    /// [`Self::new`] with the contour edges' bins sized for at most `listings` listings per
    /// edge ([`SegmentBins::with_listings`]): finer bins for many short queries.
    pub(crate) fn with_listings(surface: &'s Surface, listings: f64) -> Self {
        Self::build(surface, listings, None)
    }

    /// [`Self::with_listings`] with a **depth key** per contour edge, `key(p, q)` for the edge
    /// p–q: the caller guarantees that an edge of key < k is never in front of a segment it
    /// passes [`Self::crossings_near`] with `front_of = Some(k)` (the horizon's cell keys:
    /// cells of smaller key lie behind). The contour edges are numbered in decreasing key, so
    /// every bin lists them that way and a walk leaves a bin at the first edge behind.
    pub(crate) fn with_depth_keys(
        surface: &'s Surface,
        listings: f64,
        key: impl Fn(NodeId, NodeId) -> u32,
    ) -> Self {
        Self::build(surface, listings, Some(&key))
    }

    fn build(
        surface: &'s Surface,
        listings: f64,
        key: Option<&dyn Fn(NodeId, NodeId) -> u32>,
    ) -> Self {
        let (nx, ny) = (surface.nx(), surface.ny());
        let nodes = surface.nodes();
        let cells_x = nx.saturating_sub(1);
        let mut cell_triangle = vec![NO_CELL; cells_x * ny.saturating_sub(1)];
        // the surface lists two triangles per valid cell, cells in order (j outer, i inner)
        let tris = surface.triangles();
        for (k, t) in tris.iter().enumerate().step_by(2) {
            let p1 = t.nodes[0] as usize;
            cell_triangle[(p1 / nx) * cells_x + p1 % nx] = k as u32;
        }
        let orientation: Vec<i8> = tris
            .par_iter()
            .map(|t| {
                let [a, b, c] = t.nodes.map(|n| c2(nodes[n as usize]));
                sign(orient2d(a, b, c)) as i8
            })
            .collect();
        let mut inv = Self {
            surface,
            nodes,
            nx,
            ny,
            cell_triangle,
            orientation,
            proper: Vec::new(),
            contours: Vec::new(),
            keys: Vec::new(),
            bins: SegmentBins::new((0.0, 0.0, 0.0, 0.0), &[]),
            per_triangle: OnceLock::new(),
            counters: Counters::default(),
        };
        inv.proper = (0..nx * ny)
            .into_par_iter()
            .map(|n| inv.is_proper(n))
            .collect();
        inv.contours = inv.contour_edges();
        if let Some(key) = key {
            // decreasing key, the fixed order within a key (a stable sort)
            let mut keyed: Vec<(u32, ContourEdge)> =
                inv.contours.iter().map(|&e| (key(e.p, e.q), e)).collect();
            keyed.sort_by_key(|x| std::cmp::Reverse(x.0));
            (inv.keys, inv.contours) = keyed.into_iter().unzip();
        }
        let segs: Vec<PlaneSegment> = inv
            .contours
            .iter()
            .map(|e| {
                let (p, q) = (nodes[e.p as usize], nodes[e.q as usize]);
                ([p[0], p[1]], [q[0], q[1]])
            })
            .collect();
        inv.bins = if listings > crate::segment_bins::MAX_LISTINGS_PER_ITEM {
            SegmentBins::by_mean_length(surface.view_bounds(), &segs, listings)
        } else {
            SegmentBins::with_listings(surface.view_bounds(), &segs, listings)
        };
        inv
    }

    /// Triangle index of cell (i, j)'s triangle `k` (0: the one with the cell's (i+1, j), 1: the
    /// one with (i, j+1)), if the cell has triangles.
    fn triangle(&self, i: usize, j: usize, k: u32) -> Option<u32> {
        if i + 1 >= self.nx || j + 1 >= self.ny {
            return None;
        }
        let t = self.cell_triangle[j * (self.nx - 1) + i];
        (t != NO_CELL).then(|| t + k)
    }

    /// The triangles with node (i, j) as a vertex (at most six).
    fn star(&self, n: usize) -> impl Iterator<Item = u32> + '_ {
        let (i, j) = (n % self.nx, n / self.nx);
        let cell = |di: isize, dj: isize, k: u32| {
            let (ci, cj) = (i as isize + di, j as isize + dj);
            if ci < 0 || cj < 0 {
                None
            } else {
                self.triangle(ci as usize, cj as usize, k)
            }
        };
        [
            cell(0, 0, 0),
            cell(0, 0, 1),
            cell(-1, 0, 0),
            cell(-1, -1, 0),
            cell(-1, -1, 1),
            cell(0, -1, 1),
        ]
        .into_iter()
        .flatten()
    }

    /// Whether node n is interior with all six triangles facing the same way and winding once
    /// around it (exact: the orientations and the link polygon's winding number).
    fn is_proper(&self, n: usize) -> bool {
        let (nx, ny) = (self.nx, self.ny);
        let (i, j) = (n % nx, n / nx);
        if i == 0 || j == 0 || i + 1 >= nx || j + 1 >= ny {
            return false;
        }
        let mut star = 0;
        let mut facing = 0i8;
        for t in self.star(n) {
            let o = self.orientation[t as usize];
            if o == 0 || (facing != 0 && o != facing) {
                return false;
            }
            facing = o;
            star += 1;
        }
        if star != 6 {
            return false;
        }
        // link polygon counter-clockwise in the index plane
        let link = [n + 1, n + nx + 1, n + nx, n - 1, n - nx - 1, n - nx];
        let v = self.nodes[n];
        let mut winding = 0i32;
        for k in 0..6 {
            let (p, q) = (self.nodes[link[k]], self.nodes[link[(k + 1) % 6]]);
            let straddles_up = p[1] <= v[1] && q[1] > v[1];
            let straddles_down = p[1] > v[1] && q[1] <= v[1];
            if straddles_up || straddles_down {
                let o = orient2d(c2(p), c2(q), c2(v));
                if o == 0.0 {
                    return false;
                }
                if straddles_up && o > 0.0 {
                    winding += 1;
                } else if straddles_down && o < 0.0 {
                    winding -= 1;
                }
            }
        }
        winding == i32::from(facing)
    }

    /// Every contour edge (module docs) with its QI change, in a fixed order.
    fn contour_edges(&self) -> Vec<ContourEdge> {
        let (nx, ny) = (self.nx, self.ny);
        let ori = |t: Option<u32>| t.map_or(0, |t| i32::from(self.orientation[t as usize]));
        let rows: Vec<Vec<ContourEdge>> = (0..ny)
            .into_par_iter()
            .map(|j| {
                let mut out = Vec::new();
                let mut push = |p: usize, q: usize, plus: i32, minus: i32| {
                    // plus/minus: the sides (orient2d(p, q, ·) signs) of the two triangles
                    let count = |s: i32| i32::from(plus == s) + i32::from(minus == s);
                    let delta = count(1) - count(-1);
                    if delta != 0 {
                        out.push(ContourEdge {
                            p: p as NodeId,
                            q: q as NodeId,
                            delta,
                        });
                    }
                };
                for i in 0..nx {
                    let n = j * nx + i;
                    // x edge (i, j)–(i+1, j): cell (i, j)'s first triangle lists it p→q, cell
                    // (i, j−1)'s second lists it q→p
                    if i + 1 < nx && self.surface.has_value(n) && self.surface.has_value(n + 1) {
                        let above = ori(self.triangle(i, j, 0));
                        let below = if j > 0 {
                            -ori(self.triangle(i, j - 1, 1))
                        } else {
                            0
                        };
                        push(n, n + 1, above, below);
                    }
                    // y edge (i, j)–(i, j+1): cell (i, j)'s second lists it q→p, cell
                    // (i−1, j)'s first lists it p→q
                    if j + 1 < ny && self.surface.has_value(n) && self.surface.has_value(n + nx) {
                        let right = -ori(self.triangle(i, j, 1));
                        let left = if i > 0 {
                            ori(self.triangle(i - 1, j, 0))
                        } else {
                            0
                        };
                        push(n, n + nx, right, left);
                    }
                    // diagonal (i, j)–(i+1, j+1): the first triangle lists it q→p, the second
                    // p→q
                    if let Some(t) = self.triangle(i, j, 0) {
                        push(n, n + nx + 1, -ori(Some(t)), ori(Some(t + 1)));
                    }
                }
                out
            })
            .collect();
        rows.into_iter().flatten().collect()
    }

    pub(crate) fn node(&self, n: NodeId) -> [f64; 3] {
        self.nodes[n as usize]
    }

    /// The triangles of node `v`'s 1-ring (not containing `other`) that cover the segment
    /// v→other just after v and are in front of it.
    pub(crate) fn local(
        &self,
        v: NodeId,
        other: NodeId,
        scratch: &mut Scratch,
    ) -> Result<i32, Tie> {
        if self.proper[v as usize] {
            return Ok(0);
        }
        let tris = self.surface.triangles();
        let (pv, pb) = (self.node(v), self.node(other));
        let mut count = 0;
        for t in self.star(v as usize) {
            let nodes = tris[t as usize].nodes;
            let o = self.orientation[t as usize];
            if o == 0 || nodes.contains(&other) {
                continue; // seen edge-on (hides nothing), or one of the segment's own
            }
            scratch.pairs += 1;
            // counter-clockwise on the screen, starting at v
            let [a, b, c] = if o > 0 {
                nodes
            } else {
                [nodes[0], nodes[2], nodes[1]]
            };
            let (p, q) = if a == v {
                (b, c)
            } else if b == v {
                (c, a)
            } else {
                (a, b)
            };
            let (pp, pq) = (self.node(p), self.node(q));
            let op = orient2d(c2(pv), c2(pp), c2(pb));
            let oq = orient2d(c2(pv), c2(pq), c2(pb));
            if op == 0.0 || oq == 0.0 {
                return Err(Tie);
            }
            if op > 0.0 && oq < 0.0 {
                let g = orient3d(c3(pv), c3(pp), c3(pq), c3(pb));
                if g == 0.0 {
                    return Err(Tie);
                }
                if g > 0.0 {
                    count += 1; // the segment leaves v behind this triangle
                }
            }
        }
        Ok(count)
    }

    /// The QI changes along `seg` where it passes behind contour edges, unsorted.
    fn crossings(&self, seg: Segment, scratch: &mut Scratch) -> Result<(), Tie> {
        let (a, b) = (self.node(seg.a), self.node(seg.b));
        self.crossings_near(seg, [a[0], a[1]], [b[0], b[1]], None, None, scratch)
    }

    /// [`Self::crossings`] with the contour edges found along the part `from`–`to` of `seg`
    /// only (a piece of it, on the screen): every crossing on that part is reported (with
    /// possibly some beyond it), each computed exactly as for the whole segment.
    ///
    /// With `keep` = (t0, t1) (a window strictly inside `from`–`to` by more than the rounding
    /// of those two points), only the crossings at parameters in [t0, t1] are wanted: an edge
    /// whose line leaves `from` and `to` on one side, by more than the rounding bound of the
    /// side test, is passed over before the exact predicates, and the depth test (`orient3d`)
    /// runs only for crossings in [t0, t1]. The crossings kept are those of the whole
    /// segment's test; a tie found is one of it too, but ties outside the window go unseen.
    ///
    /// With `front_of` = Some(k) (only after [`Self::with_depth_keys`]), the contour edges of
    /// key < k, which cannot be in front of `seg`, are not looked at: each bin's walk stops at
    /// the first of them. They would only give crossings the depth test drops, or a tie that
    /// sends the segment to the per-triangle test; without them the count decides it, exactly
    /// as well.
    pub(crate) fn crossings_near(
        &self,
        seg: Segment,
        from: [f64; 2],
        to: [f64; 2],
        keep: Option<(f64, f64)>,
        front_of: Option<u32>,
        scratch: &mut Scratch,
    ) -> Result<(), Tie> {
        let (a, b) = (self.node(seg.a), self.node(seg.b));
        scratch.near.clear();
        scratch.crossings.clear();
        if scratch.seen.len() != self.contours.len() {
            scratch.seen = vec![0; self.contours.len()];
        }
        scratch.stamp = scratch.stamp.wrapping_add(1);
        if scratch.stamp == 0 {
            scratch.seen.fill(0);
            scratch.stamp = 1;
        }
        let (near, seen, stamp) = (&mut scratch.near, &mut scratch.seen, scratch.stamp);
        let mut note = |e: u32| {
            let mark = &mut seen[e as usize];
            if *mark != stamp {
                *mark = stamp;
                near.push(e);
            }
        };
        match front_of {
            Some(k) if !self.keys.is_empty() => {
                let keys = &self.keys;
                self.bins.for_each_near_while(from, to, |e| {
                    let in_front = keys[e as usize] >= k;
                    if in_front {
                        note(e);
                    }
                    in_front
                });
            }
            _ => self.bins.for_each_near(from, to, note),
        }
        // only the walked part can meet the edges wanted
        let (umin, umax) = (from[0].min(to[0]), from[0].max(to[0]));
        let (vmin, vmax) = (from[1].min(to[1]), from[1].max(to[1]));
        // the rounding of `from` and `to` (interpolated on the segment), per unit of edge length
        let scale = [a[0], a[1], b[0], b[1]]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let placed = 8.0 * f64::EPSILON * scale;
        // strictly on one side of the line p–q, allowing for all rounding (no exact test)
        let one_side = |p: [f64; 3], q: [f64; 3]| {
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let side = |x: [f64; 2]| {
                let (l, r) = (dx * (x[1] - p[1]), dy * (x[0] - p[0]));
                let bound = 8.0 * f64::EPSILON * (l.abs() + r.abs())
                    + placed * (dx.abs() + dy.abs())
                    + f64::MIN_POSITIVE;
                let o = l - r;
                if o > bound {
                    1
                } else if o < -bound {
                    -1
                } else {
                    0
                }
            };
            let (sf, st) = (side(from), side(to));
            sf != 0 && sf == st
        };
        for &e in near.iter() {
            let edge = self.contours[e as usize];
            if edge.p == seg.a || edge.p == seg.b || edge.q == seg.a || edge.q == seg.b {
                continue; // incident: the 1-ring terms at the ends cover it
            }
            let (p, q) = (self.node(edge.p), self.node(edge.q));
            if p[0].max(q[0]) < umin
                || p[0].min(q[0]) > umax
                || p[1].max(q[1]) < vmin
                || p[1].min(q[1]) > vmax
            {
                continue; // boxes apart: cannot touch
            }
            if keep.is_some() && one_side(p, q) {
                continue; // the line p–q misses the window's part of the segment
            }
            scratch.crossing_tests += 1;
            // the edge's end points in node-index order (p < q): the per-triangle test's cut
            let oa = orient2d(c2(p), c2(q), c2(a));
            let ob = orient2d(c2(p), c2(q), c2(b));
            if (oa > 0.0 && ob > 0.0) || (oa < 0.0 && ob < 0.0) {
                continue;
            }
            let sp = orient2d(c2(a), c2(b), c2(p));
            let sq = orient2d(c2(a), c2(b), c2(q));
            if (sp > 0.0 && sq > 0.0) || (sp < 0.0 && sq < 0.0) {
                continue;
            }
            if oa == 0.0 && ob == 0.0 {
                // collinear on the screen: apart (boxes on the line) or a tie; the boxes
                // overlap here, so only a zero-length touch along the line separates them
                return Err(Tie);
            }
            if oa == 0.0 || ob == 0.0 || sp == 0.0 || sq == 0.0 {
                return Err(Tie); // through an end point
            }
            let t = oa / (oa - ob);
            if keep.is_some_and(|(t0, t1)| t < t0 || t > t1) {
                continue; // a crossing outside the window wanted
            }
            // a proper crossing: the plane through S and p against q says which is nearer
            let g = orient3d(c3(a), c3(b), c3(p), c3(q));
            if g == 0.0 {
                return Err(Tie);
            }
            let edge_behind = (g > 0.0) == (sp > 0.0);
            if edge_behind {
                continue;
            }
            let delta = if oa < 0.0 { edge.delta } else { -edge.delta };
            scratch.crossings.push((t, delta));
        }
        Ok(())
    }

    /// The visible pieces of segment `index` starting with QI `qi_a` at its first node, into
    /// `scratch.pieces`; returns QI at its last node.
    pub(crate) fn segment(
        &self,
        index: u32,
        seg: Segment,
        qi_a: i32,
        scratch: &mut Scratch,
    ) -> Result<i32, Tie> {
        let mut qi = qi_a + self.local(seg.a, seg.b, scratch)?;
        self.crossings(seg, scratch)?;
        let at_b = self.local(seg.b, seg.a, scratch)?;
        scratch
            .crossings
            .sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
        scratch.pieces.clear();
        let push = |t0: f64, t1: f64, out: &mut Vec<VisiblePiece>| {
            if t1 - t0 > MIN_PIECE_PARAMETER {
                out.push(VisiblePiece {
                    segment: index,
                    t0,
                    t1,
                });
            }
        };
        let mut start = 0.0;
        for &(t, delta) in &scratch.crossings {
            let before = qi;
            qi += delta;
            if qi < 0 {
                return Err(Tie); // cannot happen on a surface that does not meet itself
            }
            if before == 0 && qi > 0 {
                push(start, t, &mut scratch.pieces);
            } else if before > 0 && qi == 0 {
                start = t;
            }
        }
        if qi == 0 {
            push(start, 1.0, &mut scratch.pieces);
        }
        let qi_b = qi - at_b;
        if qi_b < 0 {
            return Err(Tie);
        }
        Ok(qi_b)
    }

    fn per_triangle(&self) -> &PerTriangle {
        self.per_triangle.get_or_init(|| {
            let (occluders, bins) = prepare_occluders(self.surface, crate::Bucketing::Uniform);
            PerTriangle { occluders, bins }
        })
    }

    /// The pieces of segment `index` by the per-triangle test, appended to `out`.
    pub(crate) fn per_triangle_segment(
        &self,
        index: u32,
        seg: Segment,
        scratch: &mut Scratch,
        out: &mut Vec<VisiblePiece>,
    ) {
        let pt = self.per_triangle();
        scratch.hidden.clear();
        scratch.pairs += hidden_intervals(
            self.nodes,
            &pt.occluders,
            &pt.bins,
            seg,
            &mut scratch.hidden,
        );
        complement(index, &mut scratch.hidden, out);
        Counters::add(&self.counters.ties, 1);
    }

    /// QI of node `v` counted directly: triangles not at v that cover it strictly inside and
    /// strictly in front; `None` when v lies on the boundary of (or in) a triangle in front.
    pub(crate) fn seed(&self, v: NodeId) -> Option<i32> {
        let seeds = self.counters.seeds.fetch_add(1, Ordering::Relaxed);
        let pv = self.node(v);
        let mut count = 0;
        let mut tie = false;
        let mut test = |nodes: [NodeId; 3]| {
            if tie || nodes.contains(&v) {
                return;
            }
            let [a, b, c] = nodes.map(|n| self.node(n));
            let o = orient2d(c2(a), c2(b), c2(c));
            if o == 0.0 {
                return;
            }
            let (a, b, c) = if o > 0.0 { (a, b, c) } else { (a, c, b) };
            let e = [
                orient2d(c2(a), c2(b), c2(pv)),
                orient2d(c2(b), c2(c), c2(pv)),
                orient2d(c2(c), c2(a), c2(pv)),
            ];
            if e.iter().any(|&x| x < 0.0) {
                return;
            }
            let g = orient3d(c3(a), c3(b), c3(c), c3(pv));
            if e.iter().all(|&x| x > 0.0) {
                if g > 0.0 {
                    count += 1;
                } else if g == 0.0 {
                    tie = true;
                }
            } else if g >= 0.0 {
                tie = true; // on the boundary of a triangle in front (or in its plane)
            }
        };
        if seeds < LINEAR_SEEDS && self.per_triangle.get().is_none() {
            for t in self.surface.triangles() {
                let [a, b, c] = t.nodes.map(|n| self.node(n));
                if a[0].min(b[0]).min(c[0]) > pv[0]
                    || a[0].max(b[0]).max(c[0]) < pv[0]
                    || a[1].min(b[1]).min(c[1]) > pv[1]
                    || a[1].max(b[1]).max(c[1]) < pv[1]
                    || a[2].max(b[2]).max(c[2]) <= pv[2]
                {
                    continue;
                }
                test(t.nodes);
            }
        } else {
            let pt = self.per_triangle();
            pt.bins
                .for_each_candidate_in_front(&(pv[0], pv[1], pv[0], pv[1]), pv[2], |t| {
                    test(pt.occluders[t as usize].nodes)
                });
        }
        (!tie).then_some(count)
    }

    /// QI at the first node of every row, propagated down column 0 (seeded where it breaks).
    fn row_starts(&self) -> Vec<i32> {
        let nx = self.nx;
        let mut starts = vec![UNKNOWN; self.ny];
        let mut scratch = Scratch::default();
        let mut qi: Option<i32> = None;
        for (j, start) in starts.iter_mut().enumerate() {
            let n = (j * nx) as NodeId;
            if !self.surface.has_value(n as usize) {
                qi = None;
                continue;
            }
            if qi.is_none() {
                qi = self.seed(n);
            }
            *start = qi.unwrap_or(UNKNOWN);
            if j + 1 < self.ny && self.surface.has_value(n as usize + nx) {
                let seg = Segment {
                    a: n,
                    b: n + nx as NodeId,
                };
                qi = qi.and_then(|q| self.segment(0, seg, q, &mut scratch).ok());
            } else {
                qi = None;
            }
        }
        self.flush(&scratch);
        starts
    }

    /// The counts of this run, for `segments` segments and `pieces` pieces.
    pub(crate) fn stats(&self, segments: usize, pieces: usize) -> HiddenLineStats {
        let load = |c: &AtomicU64| c.load(Ordering::Relaxed);
        HiddenLineStats {
            segments: segments as u64,
            triangles: self.orientation.iter().filter(|&&o| o != 0).count() as u64,
            bins: self.bins.bin_count() as u64,
            pairs_tested: load(&self.counters.pairs),
            visible_pieces: pieces as u64,
            contour_edges: self.contours.len() as u64,
            crossing_tests: load(&self.counters.crossing_tests),
            tie_segments: load(&self.counters.ties),
            seeds: load(&self.counters.seeds),
            mismatches: load(&self.counters.mismatches),
            ..HiddenLineStats::default()
        }
    }

    pub(crate) fn flush(&self, scratch: &Scratch) {
        Counters::add(&self.counters.pairs, scratch.pairs);
        Counters::add(&self.counters.crossing_tests, scratch.crossing_tests);
    }

    /// One row: its x-direction segments `segs` (indices from `first`), propagating QI from the
    /// row start; writes the row's node QIs into `qi_row`.
    fn row(
        &self,
        first: usize,
        segs: &[Segment],
        start: i32,
        qi_row: &mut [i32],
    ) -> Vec<VisiblePiece> {
        let nx = self.nx as NodeId;
        let mut scratch = Scratch::default();
        let mut out = Vec::with_capacity(segs.len());
        let mut qi = (start != UNKNOWN).then_some(start);
        let mut prev_end: Option<NodeId> = segs.first().map(|s| s.a - s.a % nx);
        for (k, &seg) in segs.iter().enumerate() {
            if prev_end != Some(seg.a) {
                qi = None; // a gap in the row (missing values): count afresh
            }
            if qi.is_none() {
                qi = self.seed(seg.a);
            }
            qi_row[(seg.a % nx) as usize] = qi.unwrap_or(UNKNOWN);
            let index = (first + k) as u32;
            qi = match qi.map(|q| self.segment(index, seg, q, &mut scratch)) {
                Some(Ok(end)) => {
                    out.extend_from_slice(&scratch.pieces);
                    Some(end)
                }
                _ => {
                    self.per_triangle_segment(index, seg, &mut scratch, &mut out);
                    None
                }
            };
            qi_row[(seg.b % nx) as usize] = qi.unwrap_or(UNKNOWN);
            prev_end = Some(seg.b);
        }
        self.flush(&scratch);
        out
    }

    /// y-direction segments `segs` (indices from `first`) with the node QIs of the rows.
    fn columns(&self, first: usize, segs: &[Segment], qi: &[i32]) -> Vec<VisiblePiece> {
        let mut scratch = Scratch::default();
        let mut out = Vec::with_capacity(segs.len());
        for (k, &seg) in segs.iter().enumerate() {
            let index = (first + k) as u32;
            let start = match qi[seg.a as usize] {
                UNKNOWN => self.seed(seg.a),
                q => Some(q),
            };
            let done = start.map(|q| self.segment(index, seg, q, &mut scratch));
            match done {
                Some(Ok(end)) if qi[seg.b as usize] == UNKNOWN || qi[seg.b as usize] == end => {
                    out.extend_from_slice(&scratch.pieces);
                }
                other => {
                    if let Some(Ok(_)) = other {
                        Counters::add(&self.counters.mismatches, 1);
                    }
                    self.per_triangle_segment(index, seg, &mut scratch, &mut out);
                }
            }
        }
        self.flush(&scratch);
        out
    }
}

/// Remove hidden lines from `surface` by quantitative invisibility (module docs); the caller
/// checks [`applies`].
pub fn visible_pieces(surface: &Surface) -> Visibility {
    let inv = Invisibility::new(surface);
    let nx = surface.nx();
    let segments = surface.segments();
    let xs = surface.x_segment_count();
    // x segments row by row: contiguous runs of equal row
    let mut row_ranges = vec![(0usize, 0usize); surface.ny()];
    let mut k = 0;
    while k < xs {
        let row = segments[k].a as usize / nx;
        let s = k;
        while k < xs && segments[k].a as usize / nx == row {
            k += 1;
        }
        row_ranges[row] = (s, k);
    }
    let starts = inv.row_starts();
    let mut qi = vec![UNKNOWN; nx * surface.ny()];
    let row_pieces: Vec<Vec<VisiblePiece>> = qi
        .par_chunks_mut(nx)
        .enumerate()
        .map(|(j, qi_row)| {
            let (s, e) = row_ranges[j];
            inv.row(s, &segments[s..e], starts[j], qi_row)
        })
        .collect();
    let column_pieces: Vec<Vec<VisiblePiece>> = segments[xs..]
        .par_chunks(SEGMENTS_PER_TASK)
        .enumerate()
        .map(|(c, segs)| inv.columns(xs + c * SEGMENTS_PER_TASK, segs, &qi))
        .collect();
    let mut pieces = Vec::with_capacity(segments.len());
    for p in row_pieces.into_iter().chain(column_pieces) {
        pieces.extend(p);
    }
    let stats = inv.stats(segments.len(), pieces.len());
    Visibility { pieces, stats }
}
