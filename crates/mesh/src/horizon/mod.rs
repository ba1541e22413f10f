//! A **front-to-back horizon** in front of quantitative invisibility ([`crate::invisibility`]):
//! segments wholly clear of, or wholly inside, the screen envelopes of the cells in front of them
//! are decided without an exact test; the rest is decided by the exact crossings near the
//! envelopes only. The pieces are the quantitative-invisibility method's, bit for bit.
//!
//! **Model.** Orthographic view of a complete grid of z over a rectilinear lattice (no missing
//! node), seen with a horizontal view direction (e_x, e_y) off both axes. Mirror the cell
//! indices so that the viewer lies toward growing indices and give cell (i, j) the **key**
//! i + j. A screen column u = const is, in the data plane, a line along (e_x, e_y); walking it
//! toward the viewer, the cell indices never decrease. So for a grid-line segment S whose
//! **own cell** (the adjacent cell on the viewer's side) has key k, every point X of S sees,
//! along its line of sight, first its own cell and then only cells of key > k, and the cells of
//! key > k meet the column of X in one connected piece lying in front of X. The surface over
//! that piece is continuous, so its screen cross-section is the interval
//! [lower(u), upper(u)] between the lower and upper **envelopes** of the cells of key > k:
//! X is hidden by them exactly when lower(u) < v(X) < upper(u) (ties aside), whatever the
//! depths. The own cell's other triangle can hide S too (from the node it shares with S up to
//! where S leaves it: exact `orient2d`/`orient3d`), and a node's own cell can hide the node when
//! the cell's diagonal does not end there; both are looked at separately.
//!
//! **Envelopes.** Both envelopes are kept exactly, as pieces of the cells' edges (each piece
//! remembers its edge, so a value is one interpolation of an original edge, never of an
//! earlier intersection), in buckets of the screen's u range; every comparison allows for the
//! rounding bound of its interpolations, so the claims hold for the exact geometry of the
//! rounded view coordinates. Cells are added key by key, from the viewer back; before a key's
//! cells are added, its nodes are marked clear or not and its segments are classified bucket
//! by bucket as **visible** (above the upper or below the lower envelope), **hidden**
//! (strictly between them, both defined) or **near** (touching, crossing, or the own
//! triangle's edge).
//!
//! **Exactness.** A segment wholly visible or wholly hidden gets the pieces quantitative
//! invisibility gives it ([0, 1] or none): its QI is 0, or at least 1, everywhere. A stretch
//! near the envelope is a **window**: starting from a point known visible (QI = 0: the end of
//! a visible stretch, or a clear end node plus its 1-ring term) on either side, the exact
//! crossings with the contour edges in the window alone (`Invisibility::crossings_near`, the
//! same predicates and cut formula) give the QI along it and so its cuts, the same numbers as
//! the whole segment's count gives. A window with no visible neighbour, or whose count
//! disagrees with a neighbouring stretch, is recomputed whole by quantitative invisibility from
//! a counted seed (`Invisibility::seed`); ties (a zero sign) go to the per-triangle test as in
//! [`crate::invisibility`], and the 1-ring terms at both ends are always evaluated so their ties
//! are seen. The property tests (`tests/mesh/methods.rs`) check the pieces against the
//! all-pairs reference on rough, thin, graded and smooth grids from random views.
//!
//! **Segment tree.** Over the buckets (a power of two) sits a segment tree whose nodes bound
//! each envelope by a chord and two offsets, widened by the rounding of every value and
//! interpolation (`envelope::Summary`). A line whose ends lie above (below) those bounds at a
//! node's two ends lies above (below) the whole envelope there, since both differences are
//! linear in u; so a segment is classified node by node, descending only where the bounds do
//! not decide, and buckets are compared piece by piece only there. Merging an edge skips the
//! nodes it stays below, and one it lies above throughout is written into the node lazily (the
//! one piece per bucket the exact merge would leave, pushed down on the way to a bucket). The
//! envelopes' contents are those of a bucket-by-bucket merge: the tree only skips work whose
//! outcome it has proved.
//!
//! **Cost.** The exact work is the crossings inside the windows, which lie where segments pass
//! the visible outline, not every fold behind it: a long thin grid's millions of crossings
//! between hidden layers are skipped, and inside a window only the contour edges whose lines
//! meet the window's part of the segment reach the exact predicates (the depth test only for
//! crossings inside it; `Invisibility::crossings_near`). The contour edges are numbered by
//! decreasing key (an edge's key: the largest of its cells'), so each bin lists them front to
//! back and a window's walk leaves a bin at the first edge of key below its segment's own
//! cell, which lies behind it ([`Order::edge_key`]). The envelope costs about a
//! logarithm per edge and per segment away from the places they touch it. What remains at
//! 20 000 × 3 is walking the contour bins under the windows, where thousands of long, nearly
//! parallel fold edges pass; on square grids the windows' bin walks and the envelope cost
//! more than quantitative invisibility alone, which is why
//! [`Bucketing::Silhouettes`](crate::Bucketing::Silhouettes) uses this method only for long
//! thin grids ([`worthwhile`]).

use rayon::prelude::*;
use robust::{Coord, Coord3D, orient2d, orient3d};

mod envelope;
mod summary;
mod window;

use envelope::Envelopes;
use window::Resolver;

use crate::hidden::{HiddenLineStats, Visibility, VisiblePiece};
use crate::invisibility::{Invisibility, Scratch, Tie};
use crate::surface::{NodeId, Segment, Surface};

/// Buckets of the envelopes (the segment tree's leaves) at most; there are about eight per
/// node of the longer grid side, rounded up to a power of two (finer buckets make shorter
/// windows; the tree keeps their number out of the envelope's cost).
const MAX_BUCKETS: usize = 8192;
/// Listings per contour edge in the bins the windows search (finer than the whole-segment
/// method's: a window is a short piece of its segment).
const CONTOUR_LISTINGS: f64 = 64.0;
/// Segments handed to one parallel task when resolving.
const SEGMENTS_PER_TASK: usize = 256;

/// How a stretch of a segment relates to the cells in front of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Status {
    Visible,
    Hidden,
    Near,
}

/// A stretch `[t0, t1]` of a segment with one status (approximate bounds: only windows use
/// them, widened).
#[derive(Debug, Clone, Copy)]
pub(super) struct Stretch {
    pub(super) t0: f64,
    pub(super) t1: f64,
    pub(super) status: Status,
}

/// What the classification found for one segment.
#[derive(Debug, Clone, Copy)]
pub(super) enum Plan {
    Visible,
    Hidden,
    /// Stretches `start..start + len` of the shared list; whether the end nodes are clear of
    /// everything in front (QI 0).
    Mixed {
        start: u32,
        len: u32,
        a_clear: bool,
        b_clear: bool,
    },
}

/// Cells along the long side per cell along the short side from which the default method
/// puts the horizon in front of quantitative invisibility ([`worthwhile`]).
pub const THIN_RATIO: usize = 500;

/// Whether the default method ([`crate::Bucketing::Silhouettes`]) uses the horizon: it applies
/// and the grid is very long and thin (at least [`THIN_RATIO`] cells along one side per cell
/// along the other), where quantitative invisibility alone grows with the square of the long
/// side (`crates/mesh/benches/README.md`).
pub fn worthwhile(surface: &Surface) -> bool {
    let (cx, cy) = (
        surface.nx().saturating_sub(1),
        surface.ny().saturating_sub(1),
    );
    let (long, short) = (cx.max(cy), cx.min(cy));
    short > 0 && long >= THIN_RATIO * short && applies(surface)
}

/// Whether [`visible_pieces`] applies to `surface` (module docs, "Model"): quantitative
/// invisibility applies, the view is orthographic, every node has a value, and the screen
/// coordinate u is strictly monotone along every row and every column in the direction the
/// view's azimuth gives (checked exactly on the rounded coordinates).
pub fn applies(surface: &Surface) -> bool {
    let (nx, ny) = (surface.nx(), surface.ny());
    if nx < 2
        || ny < 2
        || !surface.projector().is_orthographic()
        || !crate::invisibility::applies(surface)
        || !(0..nx * ny).all(|n| surface.has_value(n))
    {
        return false;
    }
    let e = surface.projector().basis().toward_viewer;
    if e.x == 0.0 || e.y == 0.0 || !e.x.is_finite() || !e.y.is_finite() {
        return false;
    }
    let nodes = surface.nodes();
    // u = −x·sinθ + y·cosθ: along a row it moves against e_y, along a column with e_x
    let row_sign = if e.y > 0.0 { -1.0 } else { 1.0 };
    let column_sign = if e.x > 0.0 { 1.0 } else { -1.0 };
    let rows = (0..ny).into_par_iter().all(|j| {
        (0..nx - 1).all(|i| (nodes[j * nx + i + 1][0] - nodes[j * nx + i][0]) * row_sign > 0.0)
    });
    rows && (0..nx).into_par_iter().all(|i| {
        (0..ny - 1).all(|j| (nodes[(j + 1) * nx + i][0] - nodes[j * nx + i][0]) * column_sign > 0.0)
    })
}

/// The grid in the mirrored index order of the view (module docs, "Model").
struct Order {
    nx: usize,
    ny: usize,
    /// The viewer lies toward growing i (j).
    ahead_x: bool,
    ahead_y: bool,
}

impl Order {
    fn mi(&self, ci: isize) -> isize {
        if self.ahead_x {
            ci
        } else {
            self.nx as isize - 2 - ci
        }
    }
    fn mj(&self, cj: isize) -> isize {
        if self.ahead_y {
            cj
        } else {
            self.ny as isize - 2 - cj
        }
    }
    /// The key of (possibly virtual, one beyond the grid) cell (ci, cj), shifted to be ≥ 0.
    fn key(&self, ci: isize, cj: isize) -> usize {
        (self.mi(ci) + self.mj(cj) + 2) as usize
    }
    /// The view's order of `surface`'s grid.
    fn of(surface: &Surface) -> Self {
        let e = surface.projector().basis().toward_viewer;
        Order {
            nx: surface.nx(),
            ny: surface.ny(),
            ahead_x: e.x > 0.0,
            ahead_y: e.y > 0.0,
        }
    }
    /// The depth key of the grid edge p–q (p < q: a row edge, a column edge or a cell
    /// diagonal): the largest key of the cells beside it (virtual ones included, which only
    /// raises it). No part of the edge lies in front of a segment whose own cell has a larger
    /// key, since it belongs to cells behind that segment (module docs, "Model").
    fn edge_key(&self, p: NodeId, q: NodeId) -> u32 {
        let nx = self.nx;
        let (p, q) = (p as usize, q as usize);
        let (i, j) = ((p % nx) as isize, (p / nx) as isize);
        let key = if q == p + 1 {
            self.key(i, j).max(self.key(i, j - 1))
        } else if q == p + nx {
            self.key(i, j).max(self.key(i - 1, j))
        } else {
            self.key(i, j)
        };
        key as u32
    }
    /// The own cell of `seg` (module docs) and its key; the cell only if it exists.
    fn own_cell(&self, seg: Segment) -> (Option<(usize, usize)>, usize) {
        let nx = self.nx;
        let (a, b) = (seg.a as usize, seg.b as usize);
        let (i, j) = ((a % nx) as isize, (a / nx) as isize);
        let (ci, cj) = if b == a + 1 {
            (i, if self.ahead_y { j } else { j - 1 })
        } else {
            (if self.ahead_x { i } else { i - 1 }, j)
        };
        let exists =
            ci >= 0 && cj >= 0 && (ci as usize) + 1 < self.nx && (cj as usize) + 1 < self.ny;
        (
            exists.then_some((ci as usize, cj as usize)),
            self.key(ci, cj),
        )
    }
    /// The node ids of cell (ci, cj): (i, j), (i+1, j), (i+1, j+1), (i, j+1).
    fn corners(&self, ci: usize, cj: usize) -> [NodeId; 4] {
        let n = cj * self.nx + ci;
        [n, n + 1, n + self.nx + 1, n + self.nx].map(|n| n as NodeId)
    }
    /// The edges of cell (ci, cj) the envelopes need: the diagonal, the two on the side away
    /// from the viewer, and those toward the viewer on the grid's boundary (the others belong
    /// to cells added before).
    fn cell_edges(&self, ci: usize, cj: usize) -> impl Iterator<Item = (NodeId, NodeId)> {
        let [p1, p2, p3, p4] = self.corners(ci, cj);
        let last_x = self.mi(ci as isize) as usize + 2 == self.nx;
        let last_y = self.mj(cj as isize) as usize + 2 == self.ny;
        let (behind_row, ahead_row) = if self.ahead_y {
            ((p1, p2), (p4, p3))
        } else {
            ((p4, p3), (p1, p2))
        };
        let (behind_col, ahead_col) = if self.ahead_x {
            ((p1, p4), (p2, p3))
        } else {
            ((p2, p3), (p1, p4))
        };
        [
            Some((p1, p3)),
            Some(behind_row),
            Some(behind_col),
            last_y.then_some(ahead_row),
            last_x.then_some(ahead_col),
        ]
        .into_iter()
        .flatten()
    }
}

/// Remove hidden lines from `surface` with the horizon in front of quantitative invisibility
/// (module docs); the caller checks [`applies`].
pub fn visible_pieces(surface: &Surface) -> Visibility {
    let order = Order::of(surface);
    // the sweep is sequential; the contour edges and their bins are built beside it
    let (inv, (plans, stretches, decided)) = rayon::join(
        || Invisibility::with_depth_keys(surface, CONTOUR_LISTINGS, |p, q| order.edge_key(p, q)),
        || classify(surface, &order),
    );
    let segments = surface.segments();
    let results: Vec<(Vec<VisiblePiece>, u64, u64)> = segments
        .par_chunks(SEGMENTS_PER_TASK)
        .enumerate()
        .map(|(c, segs)| {
            let mut scratch = Scratch::default();
            let mut out = Vec::with_capacity(segs.len());
            let (mut windows, mut fallbacks) = (0, 0);
            for (k, &seg) in segs.iter().enumerate() {
                let index = c * SEGMENTS_PER_TASK + k;
                let resolved = Resolver {
                    inv: &inv,
                    seg,
                    key: order.own_cell(seg).1 as u32,
                    index: index as u32,
                    stretches: &stretches,
                }
                .resolve(plans[index], &mut scratch, &mut windows);
                match resolved {
                    Ok(Some(())) => out.extend_from_slice(&scratch.pieces),
                    Ok(None) => {
                        fallbacks += 1;
                        let start = inv.seed(seg.a);
                        match start.map(|q| inv.segment(index as u32, seg, q, &mut scratch)) {
                            Some(Ok(_)) => out.extend_from_slice(&scratch.pieces),
                            _ => {
                                inv.per_triangle_segment(index as u32, seg, &mut scratch, &mut out)
                            }
                        }
                    }
                    Err(Tie) => inv.per_triangle_segment(index as u32, seg, &mut scratch, &mut out),
                }
            }
            inv.flush(&scratch);
            (out, windows, fallbacks)
        })
        .collect();
    let mut pieces = Vec::with_capacity(segments.len());
    let (mut windows, mut fallbacks) = (0, 0);
    for (p, w, f) in results {
        pieces.extend(p);
        windows += w;
        fallbacks += f;
    }
    let stats = HiddenLineStats {
        horizon_decided: decided,
        horizon_windows: windows,
        horizon_fallbacks: fallbacks,
        ..inv.stats(segments.len(), pieces.len())
    };
    Visibility { pieces, stats }
}

/// Classifies every segment against the envelopes of the cells in front of it, key by key
/// from the viewer back: the plans, their shared stretches, and how many segments were wholly
/// decided.
fn classify(surface: &Surface, order: &Order) -> (Vec<Plan>, Vec<Stretch>, u64) {
    let (nx, ny) = (surface.nx(), surface.ny());
    let nodes = surface.nodes();
    let segments = surface.segments();
    let keys = nx + ny + 1;
    // segments by key (a counting sort), each with its own cell
    let own: Vec<(Option<(usize, usize)>, usize)> =
        segments.par_iter().map(|&s| order.own_cell(s)).collect();
    let mut start = vec![0u32; keys + 1];
    for &(_, k) in &own {
        start[k + 1] += 1;
    }
    for k in 0..keys {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut by_key = vec![0u32; segments.len()];
    for (s, &(_, k)) in own.iter().enumerate() {
        by_key[fill[k] as usize] = s as u32;
        fill[k] += 1;
    }
    let buckets = (nx.max(ny) * 8).clamp(16, MAX_BUCKETS).next_power_of_two();
    let mut env = Envelopes::new(surface.view_bounds(), buckets);
    let mut plans = vec![Plan::Hidden; segments.len()];
    let mut stretches = Vec::new();
    let mut decided = 0u64;
    let mut parts: Vec<Stretch> = Vec::new();
    // whether each node is clear of everything in front of it: decided at the key of the cell
    // its line of sight enters first (its own key), before that cell is added
    let mut clear = vec![false; nx * ny];
    for key in (0..keys).rev() {
        if key >= 2 {
            let k = key - 2;
            for mi in k.saturating_sub(ny - 1)..=k.min(nx - 1) {
                let mj = k - mi;
                let i = if order.ahead_x { mi } else { nx - 1 - mi };
                let j = if order.ahead_y { mj } else { ny - 1 - mj };
                let n = j * nx + i;
                clear[n] = env.point_clear(nodes[n]) && !own_cell_covers(order, nodes, i, j);
            }
        }
        for &s in &by_key[start[key] as usize..start[key + 1] as usize] {
            let seg = segments[s as usize];
            let (cell, _) = own[s as usize];
            let cover = cell.and_then(|(ci, cj)| {
                let [p1, p2, p3, p4] = order.corners(ci, cj);
                let tri = if [p1, p2, p3].contains(&seg.a) && [p1, p2, p3].contains(&seg.b) {
                    [p1, p3, p4]
                } else {
                    [p1, p2, p3]
                };
                own_cover(nodes, tri, seg)
            });
            let ends = (clear[seg.a as usize], clear[seg.b as usize]);
            let plan = classify_segment(
                &mut env,
                nodes,
                seg,
                cover,
                ends,
                &mut parts,
                &mut stretches,
            );
            if !matches!(plan, Plan::Mixed { .. }) {
                decided += 1;
            }
            plans[s as usize] = plan;
        }
        // then the cells of this key (shifted key − 2 = mi + mj)
        if key < 2 {
            continue;
        }
        let k = key - 2;
        let lo = k.saturating_sub(ny - 2);
        let hi = k.min(nx - 2);
        for mi in lo..=hi {
            let mj = k - mi;
            if mj > ny - 2 {
                continue;
            }
            let ci = if order.ahead_x { mi } else { nx - 2 - mi };
            let cj = if order.ahead_y { mj } else { ny - 2 - mj };
            for (p, q) in order.cell_edges(ci, cj) {
                env.add(nodes[p as usize], nodes[q as usize]);
            }
        }
    }
    (plans, stretches, decided)
}

/// Whether the cell node (i, j)'s line of sight enters first has a triangle without that node
/// covering it on the screen (closed, exact `orient2d`): when the cell's diagonal does not end
/// at the node, its other triangle may hide the node.
fn own_cell_covers(order: &Order, nodes: &[[f64; 3]], i: usize, j: usize) -> bool {
    let (Some(ci), Some(cj)) = (
        if order.ahead_x {
            Some(i)
        } else {
            i.checked_sub(1)
        },
        if order.ahead_y {
            Some(j)
        } else {
            j.checked_sub(1)
        },
    ) else {
        return false; // no cell ahead
    };
    if ci + 1 >= order.nx || cj + 1 >= order.ny {
        return false;
    }
    let n = (j * order.nx + i) as NodeId;
    let [p1, p2, p3, p4] = order.corners(ci, cj);
    let tri = if [p1, p2, p3].contains(&n) {
        if [p1, p3, p4].contains(&n) {
            return false; // on the diagonal: both triangles have the node
        }
        [p1, p3, p4]
    } else {
        [p1, p2, p3]
    };
    let c = |m: NodeId| {
        let p = nodes[m as usize];
        Coord { x: p[0], y: p[1] }
    };
    let [a, b, d] = tri.map(c);
    let x = c(n);
    let o = orient2d(a, b, d);
    if o == 0.0 {
        return false; // seen edge-on: hides nothing
    }
    let s = o.signum();
    [orient2d(a, b, x), orient2d(b, d, x), orient2d(d, a, x)]
        .iter()
        .all(|&e| e * s >= 0.0)
}

/// How the own cell's other triangle `tri` hides `seg`, which shares one vertex n with it:
/// `None` if it hides nothing; else `(lo, hi, slack)`: it hides the parameters between lo and
/// hi, one of them the shared end (0 or 1), the other known to within `slack` ((0, 1): all). Exact where it matters: the segment meets the triangle
/// beyond n only when it leaves n into the triangle's closed wedge (`orient2d`), and then its
/// part inside is strictly behind the triangle's plane all along or nowhere (n lies in the
/// plane; `orient3d` of the other end decides).
fn own_cover(nodes: &[[f64; 3]], tri: [NodeId; 3], seg: Segment) -> Option<(f64, f64, f64)> {
    let c = |n: NodeId| {
        let p = nodes[n as usize];
        Coord { x: p[0], y: p[1] }
    };
    let c3 = |n: NodeId| {
        let p = nodes[n as usize];
        Coord3D {
            x: p[0],
            y: p[1],
            z: p[2],
        }
    };
    let (n, m) = if tri.contains(&seg.a) {
        (seg.a, seg.b)
    } else {
        (seg.b, seg.a)
    };
    let k = tri.iter().position(|&x| x == n).unwrap_or(0);
    let (p, q) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
    // the wedge counter-clockwise: n, p, q
    let turn = orient2d(c(n), c(p), c(q));
    if turn == 0.0 {
        return None; // seen edge-on: hides nothing
    }
    let (p, q) = if turn > 0.0 { (p, q) } else { (q, p) };
    if orient2d(c(n), c(p), c(m)) < 0.0 || orient2d(c(n), c(q), c(m)) > 0.0 {
        return None;
    }
    // > 0: m strictly below the plane of the counter-clockwise triangle, farther away
    if orient3d(c3(n), c3(p), c3(q), c3(m)) <= 0.0 {
        return None;
    }
    let (on, om) = (orient2d(c(p), c(q), c(n)), orient2d(c(p), c(q), c(m)));
    if om >= 0.0 {
        return Some((0.0, 1.0, 0.0)); // m inside the triangle or on its far edge
    }
    // the exit through the far edge p–q, and a bound of its rounding
    let t = on / (on - om);
    let (pp, pq, pn, pm) = (
        nodes[p as usize],
        nodes[q as usize],
        nodes[n as usize],
        nodes[m as usize],
    );
    let len = |x: [f64; 3], y: [f64; 3]| (x[0] - y[0]).abs() + (x[1] - y[1]).abs();
    let bound = 64.0 * f64::EPSILON * len(pp, pq) * (len(pn, pq) + len(pm, pq) + len(pp, pq));
    let slack = (bound / (on - om) + 1e-12).min(1.0);
    Some(if n == seg.a {
        (0.0, t, slack)
    } else {
        (1.0 - t, 1.0, slack)
    })
}

/// The plan of one segment (module docs, "Envelopes"); `cover`: the part its own cell's other
/// triangle hides ([`own_cover`]).
fn classify_segment(
    env: &mut Envelopes,
    nodes: &[[f64; 3]],
    seg: Segment,
    cover: Option<(f64, f64, f64)>,
    (a_clear, b_clear): (bool, bool),
    parts: &mut Vec<Stretch>,
    stretches: &mut Vec<Stretch>,
) -> Plan {
    if cover.is_some_and(|(lo, hi, _)| lo == 0.0 && hi == 1.0) {
        return Plan::Hidden;
    }
    let (a, b) = (nodes[seg.a as usize], nodes[seg.b as usize]);
    parts.clear();
    let du = b[0] - a[0];
    // the rounding of the parameters computed from u below
    let t_err = if du != 0.0 {
        8.0 * f64::EPSILON * a[0].abs().max(b[0].abs()) / du.abs() + 1e-15
    } else {
        0.0
    };
    let line = env.line(a, b);
    let to_t = |u: f64| if du != 0.0 { (u - a[0]) / du } else { 0.0 };
    // the tree splits down to buckets where the own triangle's cover ends inside the segment
    let refine = cover.and_then(|(lo, hi, slack)| {
        let end = if lo > 0.0 { lo } else { hi };
        let slack = slack + t_err;
        (du != 0.0 && end > 0.0 && end < 1.0).then(|| {
            let (x, y) = (a[0] + (end - slack) * du, a[0] + (end + slack) * du);
            (x.min(y) - env.bucket_width(), x.max(y) + env.bucket_width())
        })
    });
    env.for_each_stretch(&line, refine, &mut |u0, u1, by_envelope| {
        let (t0, t1) = if du != 0.0 {
            let (x, y) = (to_t(u0), to_t(u1));
            (x.min(y).clamp(0.0, 1.0), x.max(y).clamp(0.0, 1.0))
        } else {
            (0.0, 1.0)
        };
        let status = match cover {
            _ if by_envelope == Status::Hidden => Status::Hidden,
            Some((lo, hi, slack)) => {
                let slack = slack + t_err;
                let (lo_in, hi_in) = (
                    if lo > 0.0 { lo + slack } else { 0.0 },
                    if hi < 1.0 { hi - slack } else { 1.0 },
                );
                if lo_in <= t0 && t1 <= hi_in {
                    Status::Hidden
                } else if t1 < lo - slack || t0 > hi + slack {
                    by_envelope
                } else {
                    Status::Near
                }
            }
            None => by_envelope,
        };
        parts.push(Stretch { t0, t1, status });
    });
    if du < 0.0 {
        parts.reverse();
    }
    if parts.iter().all(|p| p.status == Status::Visible) {
        return Plan::Visible;
    }
    if parts.iter().all(|p| p.status == Status::Hidden) {
        return Plan::Hidden;
    }
    let first = stretches.len();
    for &p in parts.iter() {
        let n = stretches.len();
        if n > first && stretches[n - 1].status == p.status {
            stretches[n - 1].t1 = stretches[n - 1].t1.max(p.t1);
        } else {
            stretches.push(p);
        }
    }
    Plan::Mixed {
        start: first as u32,
        len: (stretches.len() - first) as u32,
        a_clear,
        b_clear,
    }
}
