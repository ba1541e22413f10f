//! The light reaching every cube from a separate source (report Ch. 5.2, case 2), by the
//! Section-3.1 transmission rule Iₜ = I − Iᵣ applied along the light's direction, with solid
//! cubes casting shadows.
//!
//! A directional light (unit L toward the light) travels along −L. Its lattice direction
//! L' = (Lx/sx, Ly/sy, Lz/sz) has a dominant axis a (largest |L'ₐ|); the planes across a are
//! swept in the order the light meets them. The light entering cube p is the light leaving the
//! previous plane at the point q = p + L'/|L'ₐ| (one plane toward the light), interpolated
//! bilinearly between the four cube centres around q (points past the lattice's side see the
//! unobstructed source, 1); the first plane sees 1. The cube then passes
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
//! R(N·ℓ) off ℓ = 1 comes from [`crate::rotated::PathOptics::path`] (the fast exponential,
//! within [`crate::rotated::PATH_RELATIVE_TOLERANCE`] of the closed form; ℓ = 1 uses the report's
//! table exactly). An empty cube (N = 0) passes T_in unchanged, exactly as R = 0 does.
//!
//! Cost: one pass over the volume, each plane's rows in parallel; memory: one f32 per cube plus
//! three planes.

use crate::error::VolumeError;
use crate::model::ReportReadings;
use crate::rotated::PathOptics;
use crate::source::Volume;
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
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        let dims = volume.dims();
        let n = [dims.nx, dims.ny, dims.nz];
        let stride = [1, dims.nx, dims.nx * dims.ny];
        let la = lattice_dir[a];
        let (off_b, off_c) = (lattice_dir[b] / la.abs(), lattice_dir[c] / la.abs());
        let path = PathOptics::new(readings, (1.0 / la.abs()) / cube_edge);
        let data = volume.data();
        let mut incoming = vec![0.0f32; dims.len()];
        let (nb, nc) = (n[b], n[c]);
        let mut prev = vec![1.0f64; nb * nc];
        let mut cur = vec![0.0f64; nb * nc];
        // T_in of one plane as stored (f32), for the planes across x or y, whose voxels are not
        // contiguous: filled in parallel, then copied to their places.
        let mut plane_in = if a == 2 {
            Vec::new()
        } else {
            vec![0.0f32; nb * nc]
        };
        // The light travels towards −sign(L'ₐ): the plane nearest the light comes first.
        let order: Box<dyn Iterator<Item = usize>> = if la > 0.0 {
            Box::new((0..n[a]).rev())
        } else {
            Box::new(0..n[a])
        };
        let plane_len = nb * nc;
        for (step, m) in order.enumerate() {
            let first = step == 0;
            // One row (fixed c) of the plane: T_in from the previous plane (bilinear; 1 on the
            // first plane), stored, and T_out = T_in − R(N·ℓ)·T_in (0 behind a solid cube).
            let previous = &prev;
            let row = |ic: usize, out: &mut [f64], stored: &mut [f32]| {
                for (ib, (t_out, t_store)) in out.iter_mut().zip(stored.iter_mut()).enumerate() {
                    let t_in = if first {
                        1.0
                    } else {
                        bilinear(previous, nb, nc, ib as f64 + off_b, ic as f64 + off_c)
                    };
                    *t_store = t_in as f32;
                    let voxel = m * stride[a] + ib * stride[b] + ic * stride[c];
                    let d = data[voxel];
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
            let stored: &mut [f32] = if a == 2 {
                &mut incoming[m * plane_len..(m + 1) * plane_len]
            } else {
                &mut plane_in
            };
            if parallel {
                cur.par_chunks_mut(nb)
                    .zip(stored.par_chunks_mut(nb))
                    .enumerate()
                    .for_each(|(ic, (out, st))| row(ic, out, st));
            } else {
                cur.chunks_mut(nb)
                    .zip(stored.chunks_mut(nb))
                    .enumerate()
                    .for_each(|(ic, (out, st))| row(ic, out, st));
            }
            if a != 2 {
                for ic in 0..nc {
                    for ib in 0..nb {
                        incoming[m * stride[a] + ib * stride[b] + ic * stride[c]] =
                            plane_in[ib + nb * ic];
                    }
                }
            }
            std::mem::swap(&mut prev, &mut cur);
        }
        Ok(Self { incoming })
    }
}

/// Bilinear interpolation of `plane` (nb × nc, b fastest) at (x, y) in cube-centre index units;
/// neighbours outside the plane count as 1 (the unobstructed source). Written as two lerps, so
/// an integer (x, y) returns the stored value exactly.
fn bilinear(plane: &[f64], nb: usize, nc: usize, x: f64, y: f64) -> f64 {
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let at = |i: f64, j: f64| -> f64 {
        if i < 0.0 || j < 0.0 || i >= nb as f64 || j >= nc as f64 {
            1.0
        } else {
            plane[i as usize + nb * j as usize]
        }
    };
    let lerp = |a: f64, b: f64, f: f64| if f == 0.0 { a } else { a + f * (b - a) };
    let lower = lerp(at(x0, y0), at(x0 + 1.0, y0), fx);
    let upper = lerp(at(x0, y0 + 1.0), at(x0 + 1.0, y0 + 1.0), fx);
    lerp(lower, upper, fy)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::{CubeOptics, column_serial};
    use crate::source::Dims;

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
