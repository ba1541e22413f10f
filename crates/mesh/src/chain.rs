//! Visible pieces chained into polylines (report §2.4: fewer MOVEs, "polylines merged").
//!
//! Pieces come in segment order ([`crate::hidden::Visibility::pieces`]), and segments along one
//! grid line are consecutive ([`crate::surface`]), so a piece ending at its segment's end node
//! (t1 = 1) continues into the next piece if that one starts at the same node (t0 = 0) and
//! has the same colour key.

use std::ops::Range;

use crate::hidden::VisiblePiece;
use crate::surface::Surface;

/// Runs of consecutive pieces forming one polyline each: `pieces[range]`.
pub fn chain_pieces(
    surface: &Surface,
    pieces: &[VisiblePiece],
    mut key: impl FnMut(&VisiblePiece) -> u8,
) -> Vec<Range<usize>> {
    let segs = surface.segments();
    let mut out = Vec::new();
    let mut start = 0;
    let mut prev_key = None;
    for (k, p) in pieces.iter().enumerate() {
        let kk = key(p);
        if k > 0 {
            let q = &pieces[k - 1];
            let joins = q.t1 == 1.0
                && p.t0 == 0.0
                && p.segment == q.segment + 1
                && segs[q.segment as usize].b == segs[p.segment as usize].a
                && prev_key == Some(kk);
            if !joins {
                out.push(start..k);
                start = k;
            }
        }
        prev_key = Some(kk);
    }
    if start < pieces.len() {
        out.push(start..pieces.len());
    }
    out
}

/// The view-coordinate vertices `[u, v, w]` of one chain: the first piece's start, then every
/// piece's end.
pub fn chain_points(surface: &Surface, pieces: &[VisiblePiece]) -> Vec<[f64; 3]> {
    let segs = surface.segments();
    let mut pts = Vec::with_capacity(pieces.len() + 1);
    if let Some(first) = pieces.first() {
        pts.push(surface.point_on(segs[first.segment as usize], first.t0));
    }
    for p in pieces {
        pts.push(surface.point_on(segs[p.segment as usize], p.t1));
    }
    pts
}
