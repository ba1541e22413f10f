//! Exact hidden-line removal: segment versus triangle with exact predicates and interval union
//! (`algorithms.md` §7.2; the cure for both faults of Janssen's method the report names in §2.4).
//!
//! For every grid-line segment A→B (view coordinates, [`crate::surface`]) and every triangle
//! T the bin grid ([`crate::bins`]) offers:
//!
//! 1. **Screen coverage.** T is put counter-clockwise in (u, v); a triangle seen edge-on (zero
//!    projected area, exact [`robust::orient2d`]) hides nothing. Each edge keeps the parameters
//!    t with orient2d(E0, E1, A + t(B − A)) ≥ 0 — **closed** triangles; the signs are exact and
//!    only the cut t* = o_A/(o_A − o_B) is rounded. An edge's orientation is always evaluated
//!    with its endpoints in node-index order and negated when needed, so the two triangles
//!    sharing an edge (a cell's diagonal) compute bit-identical cuts: the union has no crack.
//! 2. **Depth.** The hidden part is where the segment is **strictly behind** T's plane. The
//!    sign of exact [`robust::orient3d`](T0, T1, T2, X) in (u, v, w), T counter-clockwise, is
//!    positive exactly when X lies below the plane, i.e. at smaller depth w (farther from the
//!    viewer, since w grows toward the viewer). It is affine in t, so a sign change is cut at
//!    its root. A segment lying in T's plane has orient3d ≡ 0 and is never hidden by T: a
//!    segment is not hidden by its own cells (whose triangles also skip it by index).
//! 3. **Union.** The hidden intervals are sorted and united; the drawn pieces are [0, 1] minus
//!    the union, dropping pieces shorter than [`MIN_PIECE_PARAMETER`].
//!
//! No tolerance depends on the data: every decision (inside, outside, in front, behind,
//! coplanar) is an exact sign; rounded numbers are only cut positions. Views from below need
//! nothing special (the underside is a triangle like any other).
//!
//! This module is the rule and the reference ([`Bucketing::Uniform`], [`Bucketing::AllPairs`]);
//! the default method ([`Bucketing::Silhouettes`], `crate::invisibility`) finds the same pieces
//! from the silhouette and boundary edges only, and sends ties back here.
//!
//! **Complexity.** Building the bins is O(T + B) for T triangles and B bins (B ≤ 4T). Each
//! segment tests the triangles listed in the bins its bounding box overlaps: O(S·k) in all for
//! S segments, k the number of triangles near the segment in screen space — for an n×n grid
//! seen obliquely k is about the number of surface layers over a point of the screen (a small
//! constant for a smooth surface), so the cost grows as O(n²), against Janssen's all-pairs
//! O(S·T) = O(n⁴). Triangles entirely behind a segment (largest vertex depth ≤ the segment's
//! smallest) are rejected before any predicate. Segments run in parallel (rayon); the output
//! does not depend on the thread count.

use rayon::prelude::*;
use robust::{Coord, Coord3D, orient2d, orient3d};

use crate::bins::{BinGrid, Bounds};
use crate::surface::{NodeId, Segment, Surface};

/// Visible pieces shorter than this fraction of their segment are dropped. Such slivers arise
/// only where two hidden intervals meet at a cut computed from different edges (rounded cut
/// positions differ in the last bits); 1e-9 of a segment is far below a pixel for any segment
/// shorter than a million pixels, and is relative, so it is the same for every data set.
pub const MIN_PIECE_PARAMETER: f64 = 1e-9;

/// Segments handed to one parallel task.
const SEGMENTS_PER_TASK: usize = 512;

/// One maximal visible piece of one grid-line segment: parameters `t0 < t1` in [0, 1] along
/// the segment from its node `a` to its node `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisiblePiece {
    /// Index into [`Surface::segments`].
    pub segment: u32,
    /// Start parameter.
    pub t0: f64,
    /// End parameter.
    pub t1: f64,
}

/// Counts of one hidden-line run (for the documentation of the complexity reached).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct HiddenLineStats {
    /// Grid-line segments tested.
    pub segments: u64,
    /// Triangles that can hide (non-zero projected area).
    pub triangles: u64,
    /// Bins of the screen-space grid.
    pub bins: u64,
    /// Segment–triangle pairs that reached the exact predicates.
    pub pairs_tested: u64,
    /// Visible pieces output.
    pub visible_pieces: u64,
    /// Contour (silhouette and boundary) edges ([`Bucketing::Silhouettes`]; 0 otherwise).
    pub contour_edges: u64,
    /// Segment–contour-edge pairs that reached the exact crossing test.
    pub crossing_tests: u64,
    /// Segments computed by the per-triangle test because a decision of the silhouette method
    /// was a tie (a zero sign; `crate::invisibility`).
    pub tie_segments: u64,
    /// Nodes whose quantitative invisibility was counted directly (not propagated).
    pub seeds: u64,
    /// Segments whose propagated invisibility disagreed with the row's at their end node, and
    /// were recomputed by the per-triangle test (none expected).
    pub mismatches: u64,
    /// Segments the front-to-back horizon ([`Bucketing::Horizon`], `crate::horizon`) found
    /// wholly visible or wholly hidden without an exact test (0 for the other methods).
    pub horizon_decided: u64,
    /// Stretches of segments near the horizon that the horizon method decided by the exact
    /// crossings there.
    pub horizon_windows: u64,
    /// Segments the horizon method could not anchor, computed whole by quantitative
    /// invisibility from a counted seed.
    pub horizon_fallbacks: u64,
}

/// The result: the visible pieces in segment order and the counts.
#[derive(Debug, Clone, PartialEq)]
pub struct Visibility {
    /// Visible pieces, ordered by segment then parameter.
    pub pieces: Vec<VisiblePiece>,
    /// Counts.
    pub stats: HiddenLineStats,
}

/// A triangle prepared for testing: vertices counter-clockwise on screen, bounds, nearest depth.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Occluder {
    /// The nodes, counter-clockwise on the screen.
    pub(crate) nodes: [NodeId; 3],
    bounds: Bounds,
    max_depth: f64,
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

/// How the occluders of a segment are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Bucketing {
    /// Quantitative invisibility over the silhouette and boundary edges
    /// (`crate::invisibility`), the same pieces as the per-triangle test, output-sensitive; on
    /// a placed grid ([`Surface::with_positions`]) the per-triangle test with uniform bins;
    /// behind the horizon ([`Bucketing::Horizon`]) for very long thin grids
    /// ([`crate::horizon::worthwhile`]).
    #[default]
    Silhouettes,
    /// [`Bucketing::Silhouettes`] behind a front-to-back horizon ([`crate::horizon`]):
    /// segments clear of the cells in front, or inside them, are decided without an exact
    /// test, the rest by the exact crossings near the horizon; the same pieces. Where the
    /// horizon does not apply (perspective, missing nodes, axis-aligned views), as
    /// [`Bucketing::Silhouettes`].
    Horizon,
    /// Every segment against the triangles of the uniform screen-space bin grid (module docs):
    /// O(S·k).
    Uniform,
    /// Every segment against every triangle (one bin): O(S·T), Janssen's cost. The same
    /// predicates in the same order, so the same output bits; the reference for tests and the
    /// benchmark's baseline.
    AllPairs,
}

/// Remove hidden lines from `surface` (module docs) with the default method
/// ([`Bucketing::Silhouettes`]).
pub fn visible_pieces(surface: &Surface) -> Visibility {
    visible_pieces_with(surface, Bucketing::default())
}

/// The visible parts of segments that are not the surface's own (e.g. the edges of an axes
/// box), given by their end points in view coordinates: for each, the parameter intervals
/// `(t0, t1)` in [0, 1] not hidden by the surface, by the same exact test as the grid lines
/// (no vertex is shared, so no own-cell exemption applies).
pub fn visible_parts(surface: &Surface, segments: &[([f64; 3], [f64; 3])]) -> Vec<Vec<(f64, f64)>> {
    let (occluders, bins) = prepare_occluders(surface, Bucketing::Uniform);
    let mut nodes = surface.nodes().to_vec();
    let first = nodes.len();
    let mut out = Vec::with_capacity(segments.len());
    for &(a, b) in segments {
        nodes.truncate(first);
        nodes.extend([a, b]);
        let seg = Segment {
            a: first as NodeId,
            b: first as NodeId + 1,
        };
        let mut hidden = Vec::new();
        hidden_intervals(&nodes, &occluders, &bins, seg, &mut hidden);
        let mut pieces = Vec::new();
        complement(0, &mut hidden, &mut pieces);
        out.push(pieces.iter().map(|p| (p.t0, p.t1)).collect());
    }
    out
}

/// The occluding triangles (counter-clockwise on screen) and their bins (one bin holding all
/// for [`Bucketing::AllPairs`], the uniform grid otherwise).
pub(crate) fn prepare_occluders(
    surface: &Surface,
    bucketing: Bucketing,
) -> (Vec<Occluder>, BinGrid) {
    let nodes = surface.nodes();
    let occluders: Vec<Occluder> = surface
        .triangles()
        .iter()
        .filter_map(|t| {
            let [a, b, c] = t.nodes;
            let (pa, pb, pc) = (nodes[a as usize], nodes[b as usize], nodes[c as usize]);
            let o = orient2d(c2(pa), c2(pb), c2(pc));
            let nodes = if o > 0.0 {
                [a, b, c]
            } else if o < 0.0 {
                [a, c, b]
            } else {
                return None; // edge-on: hides nothing
            };
            Some(Occluder {
                nodes,
                bounds: (
                    pa[0].min(pb[0]).min(pc[0]),
                    pa[1].min(pb[1]).min(pc[1]),
                    pa[0].max(pb[0]).max(pc[0]),
                    pa[1].max(pb[1]).max(pc[1]),
                ),
                max_depth: pa[2].max(pb[2]).max(pc[2]),
            })
        })
        .collect();
    let boxes: Vec<Bounds> = occluders.iter().map(|o| o.bounds).collect();
    let nearest: Vec<f64> = occluders.iter().map(|o| o.max_depth).collect();
    let bins = match bucketing {
        Bucketing::AllPairs => BinGrid::single_with_nearest_depths(&boxes, &nearest),
        Bucketing::Uniform | Bucketing::Silhouettes | Bucketing::Horizon => {
            BinGrid::with_nearest_depths(surface.view_bounds(), &boxes, &nearest)
        }
    };
    (occluders, bins)
}

/// [`visible_pieces`] with a choice of method; all give the same pieces.
pub fn visible_pieces_with(surface: &Surface, bucketing: Bucketing) -> Visibility {
    let bucketing = match bucketing {
        Bucketing::Horizon if crate::horizon::applies(surface) => {
            return crate::horizon::visible_pieces(surface);
        }
        Bucketing::Silhouettes if crate::horizon::worthwhile(surface) => {
            return crate::horizon::visible_pieces(surface);
        }
        Bucketing::Silhouettes | Bucketing::Horizon if crate::invisibility::applies(surface) => {
            return crate::invisibility::visible_pieces(surface);
        }
        Bucketing::Silhouettes | Bucketing::Horizon => Bucketing::Uniform,
        other => other,
    };
    let nodes = surface.nodes();
    let (occluders, bins) = prepare_occluders(surface, bucketing);
    let segments = surface.segments();
    let results: Vec<(Vec<VisiblePiece>, u64)> = segments
        .par_chunks(SEGMENTS_PER_TASK)
        .enumerate()
        .map(|(chunk, segs)| {
            let mut out = Vec::with_capacity(segs.len());
            let mut hidden = Vec::new();
            let mut pairs = 0u64;
            for (k, &seg) in segs.iter().enumerate() {
                let index = (chunk * SEGMENTS_PER_TASK + k) as u32;
                hidden.clear();
                pairs += hidden_intervals(nodes, &occluders, &bins, seg, &mut hidden);
                complement(index, &mut hidden, &mut out);
            }
            (out, pairs)
        })
        .collect();
    let mut pieces = Vec::with_capacity(segments.len());
    let mut pairs_tested = 0;
    for (p, n) in results {
        pieces.extend(p);
        pairs_tested += n;
    }
    let stats = HiddenLineStats {
        segments: segments.len() as u64,
        triangles: occluders.len() as u64,
        bins: bins.bin_count() as u64,
        pairs_tested,
        visible_pieces: pieces.len() as u64,
        ..HiddenLineStats::default()
    };
    Visibility { pieces, stats }
}

/// orient2d of `x` against the directed edge p→q, evaluated with the endpoints in node-index
/// order (module docs, step 1) so both triangles of an edge get the same bits up to sign.
fn edge_orientation(nodes: &[[f64; 3]], p: NodeId, q: NodeId, x: [f64; 3]) -> f64 {
    if p < q {
        orient2d(c2(nodes[p as usize]), c2(nodes[q as usize]), c2(x))
    } else {
        -orient2d(c2(nodes[q as usize]), c2(nodes[p as usize]), c2(x))
    }
}

/// Pushes the parameter intervals of `seg` hidden by each candidate triangle; returns the number
/// of pairs that reached the predicates.
pub(crate) fn hidden_intervals(
    nodes: &[[f64; 3]],
    occluders: &[Occluder],
    bins: &BinGrid,
    seg: Segment,
    hidden: &mut Vec<(f64, f64)>,
) -> u64 {
    let (a, b) = (nodes[seg.a as usize], nodes[seg.b as usize]);
    let query = (
        a[0].min(b[0]),
        a[1].min(b[1]),
        a[0].max(b[0]),
        a[1].max(b[1]),
    );
    let nearest_needed = a[2].min(b[2]);
    let mut pairs = 0;
    // the bins pre-reject by outward-rounded copies of the two tests below (same decisions)
    bins.for_each_candidate_in_front(&query, nearest_needed, |t| {
        let occ = &occluders[t as usize];
        let bb = occ.bounds;
        // closed boxes: anything outside cannot cover; a triangle wholly at or behind the
        // segment's farthest point is never strictly in front of it.
        if bb.0 > query.2 || bb.2 < query.0 || bb.1 > query.3 || bb.3 < query.1 {
            return;
        }
        if occ.max_depth <= nearest_needed {
            return;
        }
        let has = |n: NodeId| occ.nodes.contains(&n);
        if has(seg.a) && has(seg.b) {
            return; // the segment is an edge of this triangle: its own cell
        }
        pairs += 1;
        // 2-D coverage first (orient2d is cheaper than orient3d). Edges through a shared
        // endpoint come first: there the endpoint's orientation is exactly 0 without a
        // predicate, and a segment leaving the triangle's wedge at that vertex is done after
        // one predicate.
        let touches = |e: usize| {
            let (p, q) = (occ.nodes[e], occ.nodes[(e + 1) % 3]);
            [p, q].iter().any(|&n| n == seg.a || n == seg.b)
        };
        // the touching edges first, each group in edge order (a stable partition, no sort call)
        let touching = [touches(0), touches(1), touches(2)];
        let mut edges = [0usize; 3];
        let mut filled = 0;
        for want in [true, false] {
            for (e, &t) in touching.iter().enumerate() {
                if t == want {
                    edges[filled] = e;
                    filled += 1;
                }
            }
        }
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for e in edges {
            let (p, q) = (occ.nodes[e], occ.nodes[(e + 1) % 3]);
            // an endpoint that is a vertex of this edge lies on it: orientation exactly 0
            let on = |n: NodeId| n == p || n == q;
            let oa = if on(seg.a) {
                0.0
            } else {
                edge_orientation(nodes, p, q, a)
            };
            let ob = if on(seg.b) {
                0.0
            } else {
                edge_orientation(nodes, p, q, b)
            };
            if oa < 0.0 && ob < 0.0 {
                return;
            }
            if oa >= 0.0 && ob >= 0.0 {
                continue;
            }
            let cut = oa / (oa - ob);
            if oa < 0.0 {
                lo = lo.max(cut);
            } else {
                hi = hi.min(cut);
            }
            if hi <= lo {
                return;
            }
        }
        // Depth: strictly behind T's plane. An endpoint that is a vertex of T lies in its plane
        // (exactly 0, no predicate needed).
        let [t0, t1, t2] = occ.nodes.map(|n| c3(nodes[n as usize]));
        // > 0: strictly below the plane of the counter-clockwise triangle = farther away
        let ga = if has(seg.a) {
            0.0
        } else {
            orient3d(t0, t1, t2, c3(a))
        };
        let gb = if has(seg.b) {
            0.0
        } else {
            orient3d(t0, t1, t2, c3(b))
        };
        let (s, e) = match (ga > 0.0, gb > 0.0) {
            (true, true) => (lo, hi),
            (false, false) => return,
            (true, false) => (lo, hi.min(ga / (ga - gb))),
            (false, true) => (lo.max(ga / (ga - gb)), hi),
        };
        if e > s {
            hidden.push((s, e));
        }
    });
    pairs
}

/// [0, 1] minus the union of `hidden`, as pieces of segment `index` appended to `out`.
pub(crate) fn complement(index: u32, hidden: &mut [(f64, f64)], out: &mut Vec<VisiblePiece>) {
    hidden.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    let mut start = 0.0;
    let mut push = |t0: f64, t1: f64| {
        if t1 - t0 > MIN_PIECE_PARAMETER {
            out.push(VisiblePiece {
                segment: index,
                t0,
                t1,
            });
        }
    };
    for &(s, e) in hidden.iter() {
        if s > start {
            push(start, s);
        }
        if e > start {
            start = e;
        }
    }
    if start < 1.0 {
        push(start, 1.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::View;
    use interp::Grid;

    #[test]
    fn orient3d_positive_means_farther_from_the_viewer() {
        // counter-clockwise seen from +w (the viewer's side), point at smaller w
        let t = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]].map(c3);
        assert!(orient3d(t[0], t[1], t[2], c3([0.2, 0.2, -1.0])) > 0.0);
        assert!(orient3d(t[0], t[1], t[2], c3([0.2, 0.2, 1.0])) < 0.0);
    }

    #[test]
    fn union_and_complement() {
        let mut out = Vec::new();
        complement(
            3,
            &mut [(0.5, 0.7), (0.1, 0.2), (0.15, 0.3), (0.7, 0.8)],
            &mut out,
        );
        let got: Vec<_> = out.iter().map(|p| (p.t0, p.t1)).collect();
        assert_eq!(got, vec![(0.0, 0.1), (0.3, 0.5), (0.8, 1.0)]);
        out.clear();
        complement(0, &mut [(0.0, 1.0)], &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn a_flat_plane_is_all_visible() {
        let x = interp::linspace(0.0, 1.0, 6);
        let g = Grid::from_fn(x.clone(), x, |x, y| 0.3 * x - 0.2 * y).unwrap();
        for elevation in [25.0, 60.0, -30.0] {
            let view = View {
                elevation_deg: elevation,
                ..View::default()
            };
            let s = Surface::new(&g, &view).unwrap();
            let vis = visible_pieces(&s);
            assert_eq!(vis.pieces.len(), s.segments().len());
            assert!(vis.pieces.iter().all(|p| p.t0 == 0.0 && p.t1 == 1.0));
        }
    }
}
