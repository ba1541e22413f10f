//! Method (b), `nearest`: the densities moved to their nearest cell of a view-aligned lattice.

use crate::view::ViewGrid;
use formats::source::{Dims, Volume};
use glam::DVec3;
use rayon::prelude::*;

/// Output depth planes per task of the parallel nearest-cell scatter: each task also visits the
/// source points within a margin of ≈ 3–5 cells of its slab, so thicker slabs waste less.
pub(super) const SCATTER_SLAB_PLANES: usize = 32;

/// ⌊x⌋ for finite |x| < 2⁶³ through the signed conversion (one instruction; `f64::floor` is a
/// library call on baseline x86-64): the same value as `x.floor()`.
#[inline(always)]
pub(super) fn floor_finite(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

/// Method (b): the view-aligned lattice of `grid` (rows × cols × depth, i = row, j = column,
/// k = depth) holding the densities of `volume` moved to their nearest cell (module docs).
///
/// Parallel over slabs of output depth: each task visits, in the serial order (k, j, i and the
/// sub-cubes), only the source points that can land in its slab (an i-range per source line,
/// from the line's linear depth with a margin) and keeps those that do, so every cell sums the
/// same shares in the same order as a serial pass: the result does not depend on threads.
pub fn resample_nearest(volume: &Volume, grid: &ViewGrid, oversample: usize) -> Volume {
    resample_nearest_with(volume, grid, oversample, true)
}

pub(super) fn resample_nearest_with(
    volume: &Volume,
    grid: &ViewGrid,
    oversample: usize,
    parallel: bool,
) -> Volume {
    let src = volume.dims();
    let dims = Dims {
        nx: grid.rows,
        ny: grid.cols,
        nz: grid.depth,
    };
    let m = oversample.max(1);
    let s = grid.spacing;
    // D' = D·(V/m³)/V'·(step/h): mass per new cube, in planes per new cube edge.
    let volume_ratio = (s.x * s.y * s.z) / (grid.step * grid.step * grid.step);
    let weight = (volume_ratio * (grid.step / grid.cube_edge) / (m * m * m) as f64) as f32;
    let inv_step = 1.0 / grid.step;
    let mut out = vec![0.0f32; dims.len()];
    let data = volume.data();
    let sub = |c: usize, a: usize| c as f64 + (a as f64 + 0.5) / m as f64;
    let plane = dims.nx * dims.ny;
    // Depth (in cells) of a voxel centre along its source line: base + i·dw; sub-cube points
    // are within `slack` of it. The margin of 2 cells covers the rounding of both.
    let dw = s.x * grid.w.x * inv_step;
    let slack =
        0.5 * (s.x * grid.w.x.abs() + s.y * grid.w.y.abs() + s.z * grid.w.z.abs()) * inv_step + 2.0;
    let scatter = |(slab, cells): (usize, &mut [f32])| {
        let w0 = slab * SCATTER_SLAB_PLANES;
        let w1 = w0 + cells.len() / plane.max(1);
        for k in 0..src.nz {
            for j in 0..src.ny {
                let centre = DVec3::new(0.5 * s.x, (j as f64 + 0.5) * s.y, (k as f64 + 0.5) * s.z);
                let base = (centre.dot(grid.w) - grid.min.z) * inv_step;
                let (lo, hi) = (w0 as f64 - slack, w1 as f64 + slack);
                let (i0, i1) = if dw == 0.0 {
                    if base >= lo && base <= hi {
                        (0, src.nx)
                    } else {
                        (0, 0)
                    }
                } else {
                    let (a, b) = ((lo - base) / dw, (hi - base) / dw);
                    let (a, b) = (a.min(b), a.max(b));
                    (
                        a.floor().clamp(0.0, src.nx as f64) as usize,
                        (b.ceil() + 1.0).clamp(0.0, src.nx as f64) as usize,
                    )
                };
                let row = i0 + src.nx * (j + src.ny * k);
                for (i, &d) in (i0..i1).zip(&data[row..row + (i1 - i0)]) {
                    if d == 0.0 {
                        continue;
                    }
                    let share = if d == f32::INFINITY { d } else { d * weight };
                    for ck in 0..m {
                        for cj in 0..m {
                            for ci in 0..m {
                                let p = DVec3::new(
                                    sub(i, ci) * s.x,
                                    sub(j, cj) * s.y,
                                    sub(k, ck) * s.z,
                                );
                                let r = floor_finite((p.dot(grid.u) - grid.min.x) * inv_step);
                                let c = floor_finite((p.dot(grid.v) - grid.min.y) * inv_step);
                                let w = floor_finite((p.dot(grid.w) - grid.min.z) * inv_step);
                                if r < 0.0 || c < 0.0 || w < w0 as f64 || w >= w1 as f64 {
                                    continue;
                                }
                                let (r, c, w) = (r as usize, c as usize, w as usize);
                                if r < dims.nx && c < dims.ny {
                                    cells[r + dims.nx * (c + dims.ny * (w - w0))] += share;
                                }
                            }
                        }
                    }
                }
            }
        }
    };
    let slab_len = (plane * SCATTER_SLAB_PLANES).max(1);
    if parallel {
        out.par_chunks_mut(slab_len).enumerate().for_each(scatter);
    } else {
        out.chunks_mut(slab_len).enumerate().for_each(scatter);
    }
    Volume::new(dims, out).unwrap_or_else(|e| unreachable!("sums of valid densities: {e}"))
}
