//! The light reaching every cube from a separate source (report Ch. 5.2, case 2), by the
//! Section-3.1 transmission rule Iₜ = I − Iᵣ applied along the light's direction, with solid
//! cubes casting shadows.
//!
//! A directional light (unit L toward the light) travels along −L. Its lattice direction
//! L' = (Lx/sx, Ly/sy, Lz/sz) has a dominant axis a (largest |L'ₐ|); the planes across a are
//! swept in the order the light meets them. The light entering cube p is the light leaving the
//! previous plane at the point q = p + L'/|L'ₐ| (one plane toward the light), interpolated
//! bilinearly between the four cube centres around q (points past the lattice's side see the
//! unobstructed source, 1; the weights are the fractional parts of the constant offset, computed
//! once per sweep); the first plane sees 1. The cube then passes
//!
//! ```text
//! T_out = T_in − R(N·ℓ)·T_in,   ℓ = |L|/|L'ₐ| / h   (path per plane step, in cube edges h)
//! ```
//!
//! where N·ℓ is the plane count of the cube's density spread over the path ([`crate::rotated`]),
//! and a solid cube (+∞) passes nothing: it is lit (T_in) but shadows everything behind it.
//! The arithmetic is the report's column loop, so a light along a lattice axis reproduces
//! Iₜ,ₖ₋₁ of Ch. 3.2 exactly (in f64; it is stored as f32). Off-axis the bilinear step blurs
//! shadow edges by up to one cube per plane (documented in docs/volume.md).
//!
//! R(N·ℓ) off ℓ = 1 comes from [`crate::particles::PathOptics::path`] (the fast exponential,
//! within [`crate::particles::PATH_RELATIVE_TOLERANCE`] of the closed form; ℓ = 1 uses the report's
//! table exactly). An empty cube (N = 0) passes T_in unchanged, exactly as R = 0 does.
//!
//! Memory order: planes across z and y are swept in rows along x (contiguous); planes across x
//! have no contiguous in-plane axis, so the densities are first copied plane-major (a blocked
//! transpose) and T_in is transposed back at the end.
//!
//! Cost: one pass over the volume, each plane's rows in parallel (plus two blocked transposes
//! across x); memory: one f32 per cube plus two planes (two more f32 per cube across x).

use crate::error::VolumeError;
use crate::model::ReportReadings;
use crate::particles::PathOptics;
use formats::source::{Dims, Volume};
use glam::DVec3;
use rayon::prelude::*;

/// T_in for every cube (fraction of the source intensity reaching it), voxel order.
#[derive(Debug, Clone, PartialEq)]
pub struct LightField {
    /// Light entering each cube, i fastest.
    pub incoming: Vec<f32>,
}

impl LightField {
    /// Sweep the light `toward_light` (physical direction toward the source) through `volume`
    /// with voxel edges `spacing` and cube edge `cube_edge`.
    pub fn compute(
        volume: &Volume,
        spacing: DVec3,
        cube_edge: f64,
        toward_light: DVec3,
        readings: &ReportReadings,
        parallel: bool,
    ) -> Result<Self, VolumeError> {
        let len = toward_light.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(VolumeError::InvalidView(format!(
                "light direction {toward_light:?} must be a finite non-zero vector"
            )));
        }
        let l = toward_light / len;
        let lattice_dir = l / spacing;
        let a = lattice_dir.abs().max_position();
        let dims = volume.dims();
        let (nx, ny) = (dims.nx, dims.ny);
        let n = [dims.nx, dims.ny, dims.nz];
        // In-plane axes with b the fastest in memory where possible: planes across z and y
        // have x rows; planes across x are first gathered into a plane-major copy (a blocked
        // transpose), since no in-plane axis is contiguous there.
        let (b, c) = match a {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let la = lattice_dir[a];
        let (off_b, off_c) = (lattice_dir[b] / la.abs(), lattice_dir[c] / la.abs());
        let path = PathOptics::new(readings, (1.0 / la.abs()) / cube_edge);
        let (nb, nc) = (n[b], n[c]);
        let step_in = Bilinear::new(nb, nc, off_b, off_c);
        let plane = nb * nc;
        let across_x = a == 0;
        let gathered = across_x.then(|| gather_x_planes(volume.data(), dims, parallel));
        let src: &[f32] = gathered.as_deref().unwrap_or(volume.data());
        // Start of row ic of plane m, in `src` and in `stored` (the same layout).
        let row_start = |m: usize, ic: usize| {
            if a == 1 {
                m * nx + ic * nx * ny
            } else {
                m * plane + ic * nb
            }
        };
        // T_in as stored (f32), voxel order (plane-major across x).
        let mut stored = vec![0.0f32; dims.len()];
        let mut prev = vec![1.0f64; plane];
        let mut cur = vec![0.0f64; plane];
        // The light travels towards −sign(L'ₐ): the plane nearest the light comes first.
        let order: Box<dyn Iterator<Item = usize>> = if la > 0.0 {
            Box::new((0..n[a]).rev())
        } else {
            Box::new(0..n[a])
        };
        for (step, m) in order.enumerate() {
            let first = step == 0;
            // One row (fixed c) of the plane: T_in from the previous plane (bilinear; 1 on the
            // first plane), stored, and T_out = T_in − R(N·ℓ)·T_in (0 behind a solid cube).
            let previous = &prev;
            let row = |ic: usize, out: &mut [f64], kept: &mut [f32]| {
                let start = row_start(m, ic);
                let densities = &src[start..start + nb];
                for (ib, ((t_out, t_kept), &d)) in out
                    .iter_mut()
                    .zip(kept.iter_mut())
                    .zip(densities)
                    .enumerate()
                {
                    let t_in = if first {
                        1.0
                    } else {
                        step_in.at(previous, ib, ic)
                    };
                    *t_kept = t_in as f32;
                    *t_out = if d == f32::INFINITY {
                        0.0
                    } else {
                        let planes = path.planes(d);
                        if planes == 0.0 {
                            t_in
                        } else {
                            t_in - path.path(d, planes, path.length(), false).0 * t_in
                        }
                    };
                }
            };
            if a == 1 {
                // Row ic of plane m (fixed y) lies in the z-slab ic.
                let slab = nx * ny;
                let rows = |(ic, (out, s)): (usize, (&mut [f64], &mut [f32]))| {
                    row(ic, out, &mut s[m * nx..(m + 1) * nx])
                };
                if parallel {
                    cur.par_chunks_mut(nb)
                        .zip(stored.par_chunks_mut(slab))
                        .enumerate()
                        .for_each(rows);
                } else {
                    cur.chunks_mut(nb)
                        .zip(stored.chunks_mut(slab))
                        .enumerate()
                        .for_each(rows);
                }
            } else {
                let kept = &mut stored[m * plane..(m + 1) * plane];
                let rows = |(ic, (out, s)): (usize, (&mut [f64], &mut [f32]))| row(ic, out, s);
                if parallel {
                    cur.par_chunks_mut(nb)
                        .zip(kept.par_chunks_mut(nb))
                        .enumerate()
                        .for_each(rows);
                } else {
                    cur.chunks_mut(nb)
                        .zip(kept.chunks_mut(nb))
                        .enumerate()
                        .for_each(rows);
                }
            }
            std::mem::swap(&mut prev, &mut cur);
        }
        // The gathered copy is done with: free it before the scatter makes the voxel-order
        // field, so at most two volume-sized copies are alive besides the volume (not three).
        drop(gathered);
        let incoming = if across_x {
            scatter_x_planes(&stored, dims, parallel)
        } else {
            stored
        };
        Ok(Self { incoming })
    }
}

impl LightField {
    /// Under `--normals smooth`: the light a solid cube's surface receives, free of
    /// self-shadowing ("acne"). The swept T_in of a solid cube blends its neighbours' T_out
    /// bilinearly, and a solid neighbour passes 0, so cubes of one smooth surface get speckled
    /// light. Here every solid cube with an empty face neighbour takes instead the light at the
    /// point [`RELIGHT_PLANES`] planes from its centre toward the light, interpolated trilinearly
    /// over the non-solid cube centres around it (weights renormalised; points past the
    /// lattice see 1, as the sweep's). Shadows cast by other obstacles are kept: that point
    /// lies in them. Non-solid cubes are unchanged.
    pub fn relight_solid_surfaces(&mut self, volume: &Volume, spacing: DVec3, toward_light: DVec3) {
        let dims = volume.dims();
        let data = volume.data();
        let lattice_dir = toward_light / spacing;
        let longest = lattice_dir.abs().max_element();
        if !(longest.is_finite() && longest > 0.0) || self.incoming.len() != data.len() {
            return;
        }
        let offset = lattice_dir / longest * RELIGHT_PLANES;
        let (nx, ny, nz) = (dims.nx as isize, dims.ny as isize, dims.nz as isize);
        let at = |i: isize, j: isize, k: isize| (i + nx * (j + ny * k)) as usize;
        let inside = |i: isize, j: isize, k: isize| {
            (0..nx).contains(&i) && (0..ny).contains(&j) && (0..nz).contains(&k)
        };
        let solid =
            |i: isize, j: isize, k: isize| inside(i, j, k) && data[at(i, j, k)] == f32::INFINITY;
        let swept = &self.incoming;
        let relit: Vec<(usize, f32)> = (0..data.len())
            .into_par_iter()
            .filter_map(|v| {
                if data[v] != f32::INFINITY {
                    return None;
                }
                let (i, j, k) = (
                    (v % dims.nx) as isize,
                    ((v / dims.nx) % dims.ny) as isize,
                    (v / (dims.nx * dims.ny)) as isize,
                );
                let exposed = [
                    (1, 0, 0),
                    (-1, 0, 0),
                    (0, 1, 0),
                    (0, -1, 0),
                    (0, 0, 1),
                    (0, 0, -1),
                ]
                .iter()
                .any(|&(a, b, c)| !solid(i + a, j + b, k + c));
                if !exposed {
                    return None;
                }
                // q in "centre coordinates": voxel v's centre is at v
                let q = DVec3::new(i as f64, j as f64, k as f64) + offset;
                let base = q.floor();
                let f = q - base;
                let (mut sum, mut weight) = (0.0f64, 0.0f64);
                for corner in 0..8 {
                    let (ci, cj, ck) = (corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
                    let w = (if ci == 1 { f.x } else { 1.0 - f.x })
                        * (if cj == 1 { f.y } else { 1.0 - f.y })
                        * (if ck == 1 { f.z } else { 1.0 - f.z });
                    let (a, b, c) = (
                        base.x as isize + ci as isize,
                        base.y as isize + cj as isize,
                        base.z as isize + ck as isize,
                    );
                    if !inside(a, b, c) {
                        sum += w;
                        weight += w;
                    } else if data[at(a, b, c)] != f32::INFINITY {
                        sum += w * swept[at(a, b, c)] as f64;
                        weight += w;
                    }
                }
                (weight > 1e-9).then(|| (v, (sum / weight) as f32))
            })
            .collect();
        for (v, t) in relit {
            self.incoming[v] = t;
        }
    }
}

/// How far toward the light [`LightField::relight_solid_surfaces`] looks, in planes of the
/// sweep: past the cube's own face and its surface neighbours.
pub const RELIGHT_PLANES: f64 = 1.5;

/// Planes (or rows) a transpose block moves at once: 16 f32 are one 64-byte cache line.
const TRANSPOSE_BLOCK: usize = 16;

/// The volume plane-major across x: out[x·(ny·nz) + y + ny·z] = data[x + nx·(y + ny·z)], a
/// transpose of the (ny·nz) × nx matrix of rows, in blocks of [`TRANSPOSE_BLOCK`] x-planes.
fn gather_x_planes(data: &[f32], dims: Dims, parallel: bool) -> Vec<f32> {
    let (nx, rows) = (dims.nx, dims.ny * dims.nz);
    let mut out = vec![0.0f32; data.len()];
    let block = |(bx, chunk): (usize, &mut [f32])| {
        let x0 = bx * TRANSPOSE_BLOCK;
        let width = chunk.len() / rows.max(1);
        for q in 0..rows {
            for (dx, &v) in data[q * nx + x0..q * nx + x0 + width].iter().enumerate() {
                chunk[dx * rows + q] = v;
            }
        }
    };
    let len = (TRANSPOSE_BLOCK * rows).max(1);
    if parallel {
        out.par_chunks_mut(len).enumerate().for_each(block);
    } else {
        out.chunks_mut(len).enumerate().for_each(block);
    }
    out
}

/// The inverse of [`gather_x_planes`]: voxel order from plane-major across x.
fn scatter_x_planes(planes: &[f32], dims: Dims, parallel: bool) -> Vec<f32> {
    let (nx, rows) = (dims.nx, dims.ny * dims.nz);
    let mut out = vec![0.0f32; planes.len()];
    let block = |(bq, chunk): (usize, &mut [f32])| {
        let q0 = bq * TRANSPOSE_BLOCK;
        let height = chunk.len() / nx.max(1);
        for x in 0..nx {
            for (dq, &v) in planes[x * rows + q0..x * rows + q0 + height]
                .iter()
                .enumerate()
            {
                chunk[dq * nx + x] = v;
            }
        }
    };
    let len = (TRANSPOSE_BLOCK * nx).max(1);
    if parallel {
        out.par_chunks_mut(len).enumerate().for_each(block);
    } else {
        out.chunks_mut(len).enumerate().for_each(block);
    }
    out
}

/// Bilinear interpolation of a plane (nb × nc, b fastest) at (ib + off_b, ic + off_c) for the
/// constant offsets of one sweep: the integer parts and the weights are computed once (so they
/// do not depend on ib, ic), neighbours outside the plane count as 1 (the unobstructed source).
/// Written as two lerps, so an integer offset returns the stored value exactly.
#[derive(Debug, Clone, Copy)]
struct Bilinear {
    nb: isize,
    nc: isize,
    /// ⌊off_b⌋, ⌊off_c⌋.
    shift: (isize, isize),
    /// off − ⌊off⌋ along b and c.
    weight: (f64, f64),
}

impl Bilinear {
    fn new(nb: usize, nc: usize, off_b: f64, off_c: f64) -> Self {
        let (fb, fc) = (off_b.floor(), off_c.floor());
        Self {
            nb: nb as isize,
            nc: nc as isize,
            shift: (fb as isize, fc as isize),
            weight: (off_b - fb, off_c - fc),
        }
    }

    #[inline(always)]
    fn at(&self, plane: &[f64], ib: usize, ic: usize) -> f64 {
        let (x0, y0) = (ib as isize + self.shift.0, ic as isize + self.shift.1);
        let (nb, nc) = (self.nb, self.nc);
        let get = |i: isize, j: isize| -> f64 {
            if i < 0 || j < 0 || i >= nb || j >= nc {
                1.0
            } else {
                plane[(i + nb * j) as usize]
            }
        };
        let lerp = |a: f64, b: f64, f: f64| if f == 0.0 { a } else { a + f * (b - a) };
        let (fx, fy) = self.weight;
        let lower = lerp(get(x0, y0), get(x0 + 1, y0), fx);
        let upper = lerp(get(x0, y0 + 1), get(x0 + 1, y0 + 1), fx);
        lerp(lower, upper, fy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::{CubeOptics, column_serial};

    #[test]
    fn axis_light_is_the_report_column() {
        let dims = Dims::new(3, 2, 6).unwrap();
        let data: Vec<f32> = (0..dims.len()).map(|x| (x * 7 % 13) as f32 * 3.0).collect();
        let vol = Volume::new(dims, data.clone()).unwrap();
        let r = ReportReadings::default();
        // light at −k: travels +k like the report's
        let f = LightField::compute(&vol, DVec3::ONE, 1.0, -DVec3::Z, &r, false).unwrap();
        let optics = CubeOptics::new(&r);
        for j in 0..2 {
            for i in 0..3 {
                for k in 0..6 {
                    let col: Vec<f32> = (0..k).map(|q| data[i + 3 * (j + 2 * q)]).collect();
                    let t = column_serial(&optics, false, &col).segment.transmitted;
                    assert_eq!(f.incoming[i + 3 * (j + 2 * k)], t as f32);
                }
            }
        }
    }

    #[test]
    fn light_along_every_axis_is_the_report_column_along_it() {
        let dims = Dims::new(5, 4, 3).unwrap();
        let data: Vec<f32> = (0..dims.len()).map(|x| (x * 7 % 13) as f32 * 3.0).collect();
        let vol = Volume::new(dims, data.clone()).unwrap();
        let r = ReportReadings::default();
        let optics = CubeOptics::new(&r);
        let n = [5usize, 4, 3];
        let index = |p: [usize; 3]| p[0] + 5 * (p[1] + 4 * p[2]);
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                let mut toward = DVec3::ZERO;
                toward[axis] = sign;
                for parallel in [false, true] {
                    let f =
                        LightField::compute(&vol, DVec3::ONE, 1.0, toward, &r, parallel).unwrap();
                    for v in 0..dims.len() {
                        let p = [v % 5, v / 5 % 4, v / 20];
                        // cubes between p and the light, nearest the light first
                        let mut col = Vec::new();
                        let mut q = p;
                        loop {
                            if sign > 0.0 {
                                if q[axis] + 1 == n[axis] {
                                    break;
                                }
                                q[axis] += 1;
                            } else {
                                if q[axis] == 0 {
                                    break;
                                }
                                q[axis] -= 1;
                            }
                            col.push(data[index(q)]);
                        }
                        col.reverse();
                        let t = column_serial(&optics, false, &col).segment.transmitted;
                        assert_eq!(f.incoming[v], t as f32, "axis {axis} sign {sign} at {p:?}");
                    }
                }
            }
        }
        // the blocked transposes invert each other on a size that is not a block multiple
        let d = Dims::new(37, 5, 3).unwrap();
        let v: Vec<f32> = (0..d.len()).map(|x| x as f32).collect();
        let g = gather_x_planes(&v, d, true);
        // x = 3, y = 2, z = 1: plane 3 of 15 (y, z) cells, cell y + 5·z
        let (x, y, z) = (3, 2, 1);
        assert_eq!(g[x * 15 + y + 5 * z], v[x + 37 * (y + 5 * z)]);
        assert_eq!(scatter_x_planes(&g, d, false), v);
    }

    #[test]
    fn obstacles_cast_shadows_and_side_entry_is_unlit_by_nothing() {
        let dims = Dims::new(4, 1, 4).unwrap();
        let mut data = vec![0.0f32; dims.len()];
        data[3 + 4 * 2] = f32::INFINITY; // solid at i = 3, k = 2
        let vol = Volume::new(dims, data).unwrap();
        let r = ReportReadings::default();
        // light from +i: travels −i
        let f = LightField::compute(&vol, DVec3::ONE, 1.0, DVec3::X, &r, false).unwrap();
        assert_eq!(f.incoming[3 + 4 * 2], 1.0);
        for i in 0..3 {
            assert_eq!(f.incoming[i + 4 * 2], 0.0);
            assert_eq!(f.incoming[i + 4], 1.0);
        }
    }
}
