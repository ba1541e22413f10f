//! Smooth obstacle normals (issue 24, `--normals smooth`): the gradient of a smoothed
//! solid-occupancy field, in place of the report's depth-map facets (Ch. 4) in rotated and lit
//! views.
//!
//! * χ(v) = 1 for a solid voxel v (D = ∞), 0 otherwise and outside the lattice; voxel v is the
//!   cube [v, v + 1] in index space, its centre c_v = v + ½.
//! * The smoothed occupancy is φ = K ∗ χ with the separable kernel
//!   K(t) = B₃(tₓ/w)·B₃(t_y/w)·B₃(t_z/w), B₃ the cubic B-spline (support |t| < 2, C²) and
//!   w = [`KERNEL_WIDTH`] voxels, so φ(p) = Σ_v χ(v)·K(p − c_v) over the (4w)³ voxels around p.
//! * Its gradient is taken analytically, ∇φ(p) = Σ_v χ(v)·∇K(p − c_v) (no finite-difference
//!   step), converted to physical coordinates by the chain rule (∂/∂x = (1/sₓ)·∂/∂i, …), and the
//!   outward normal is n = −∇φ/|∇φ| (φ grows into the solid).
//! * The ray meets an obstacle on a face of its first solid cube (`hit`, [`crate::rotated`]); n is
//!   evaluated at that point, so a staircase of cube faces gets the normal of the smooth surface
//!   the staircase approximates. Where ∇φ vanishes (a symmetric configuration) the normal is the
//!   direction toward the eye.
//! * Torrance–Sparrow then uses β = ∠(n, H) with H = (L + E)/|L + E| ([`FacetLighting`]; L = E
//!   with the light at the eye), and a surface turned away from the light (n·L ≤ 0) reflects
//!   nothing, exactly as the facets do under a separate light.
//!
//! Accuracy (tested): the smooth normal is within [`SPHERE_NORMAL_BOUND_DEGREES`] (6°) of the
//! analytic sphere normal at the centre of every exposed cube face of a voxelised sphere of
//! radius 12 (measured 4.27° at w = 2.5, against 6.68° at w = 2 and 30.5° at w = 1) and at every
//! hit point of a turned view of a sphere of radius 20 (measured 5.24°), so its
//! Torrance–Sparrow gain is within 6° × e^{−½}/σ (0.18 of the peak at σ = 0.35) of the analytic
//! sphere's (`rotated::tests::smooth_normals_shade_a_sphere_like_the_analytic_sphere`; the
//! facets miss by 0.60).
//!
//! Cost: (4w)³ = 1000 kernel products per shaded pixel (per-axis weights computed once per
//! pixel); memory: one bit per voxel for χ ([`SolidMask`]), recorded while a streamed render reads
//! the planes ([`SolidRecorder`]), so smooth normals need no second read and no volume in memory.

use crate::error::VolumeError;
use crate::model::ReportReadings;
use crate::obstacle::{FacetLighting, torrance_sparrow_gain};
use formats::source::{Dims, PlaneSource, Volume};
use glam::DVec3;
use std::sync::atomic::{AtomicU64, Ordering};

/// Which normals shade obstacles in rotated and lit views.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Normals {
    /// The report's facets through the smoothed depth map T (Ch. 4, [`crate::obstacle`]).
    #[default]
    Facets,
    /// The gradient of the smoothed occupancy field (module docs).
    Smooth,
}

/// Width w of the smoothing kernel, in voxels: B₃(t/w) has support |t| < 2w.
pub const KERNEL_WIDTH: f64 = 2.5;

/// The tested bound on the angle between the smooth normal and the analytic one on a
/// voxelised sphere (module docs), degrees.
pub const SPHERE_NORMAL_BOUND_DEGREES: f64 = 6.0;

/// χ: which voxels are solid (D = +∞), one bit per voxel, i fastest (16 MiB at 512³).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SolidMask {
    dims: Dims,
    /// Bit v % 64 of word v / 64 for voxel index v.
    bits: Vec<u64>,
}

impl SolidMask {
    /// The solid voxels of an in-memory volume.
    pub fn from_volume(volume: &Volume) -> Self {
        let mut mask = Self::empty(volume.dims());
        for (k, plane) in volume
            .data()
            .chunks_exact(volume.dims().plane_len())
            .enumerate()
        {
            mask.record_plane(k, plane);
        }
        mask
    }

    /// The solid voxels of every plane of `source`, read once front to back (one plane in
    /// memory besides the mask).
    pub fn from_source(source: &mut dyn PlaneSource) -> Result<Self, VolumeError> {
        let dims = source.dims();
        let mut buffer = vec![0.0f32; dims.plane_len()];
        let mut mask = Self::empty(dims);
        for k in 0..dims.nz {
            source.read_plane(k, &mut buffer)?;
            mask.record_plane(k, &buffer);
        }
        Ok(mask)
    }

    /// A mask of `dims` with no solid voxel, to be filled plane by plane ([`Self::record_plane`]).
    pub fn empty(dims: Dims) -> Self {
        Self {
            dims,
            bits: vec![0; dims.len().div_ceil(64)],
        }
    }

    /// Record the solid voxels of plane `k` (nx·ny densities, i fastest).
    pub fn record_plane(&mut self, k: usize, plane: &[f32]) {
        let n = self.dims.plane_len();
        if k >= self.dims.nz || plane.len() != n {
            return;
        }
        for (m, &d) in plane.iter().enumerate() {
            let v = k * n + m;
            let bit = 1u64 << (v % 64);
            if d == f32::INFINITY {
                self.bits[v / 64] |= bit;
            } else {
                self.bits[v / 64] &= !bit;
            }
        }
    }

    /// True when voxel index `v` (i fastest) is solid.
    #[inline(always)]
    fn is_solid(&self, v: usize) -> bool {
        self.bits[v / 64] >> (v % 64) & 1 != 0
    }

    /// The lattice dimensions.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        8 * self.bits.len()
    }

    /// True when any voxel is solid.
    pub fn any(&self) -> bool {
        self.bits.iter().any(|&w| w != 0)
    }

    /// ∇φ at `p` (index space, module docs).
    pub fn occupancy_gradient(&self, p: DVec3) -> DVec3 {
        let d = self.dims;
        let n = [d.nx, d.ny, d.nz];
        let reach = 2.0 * KERNEL_WIDTH;
        // Per axis: the voxel range whose centres lie within the support, and B, B′ there.
        let mut first = [0usize; 3];
        let mut weights = [[0.0f64; 16]; 3];
        let mut slopes = [[0.0f64; 16]; 3];
        let mut count = [0usize; 3];
        for a in 0..3 {
            let lo = (p[a] - 0.5 - reach).ceil().max(0.0);
            let hi = (p[a] - 0.5 + reach).floor().min(n[a] as f64 - 1.0);
            if lo > hi || lo.is_nan() || hi.is_nan() {
                return DVec3::ZERO;
            }
            first[a] = lo as usize;
            count[a] = ((hi - lo) as usize + 1).min(16);
            for m in 0..count[a] {
                let t = (p[a] - (lo + m as f64 + 0.5)) / KERNEL_WIDTH;
                weights[a][m] = cubic_bspline(t);
                slopes[a][m] = cubic_bspline_slope(t) / KERNEL_WIDTH;
            }
        }
        let mut g = DVec3::ZERO;
        for mk in 0..count[2] {
            let k = first[2] + mk;
            for mj in 0..count[1] {
                let j = first[1] + mj;
                let row = (k * d.ny + j) * d.nx;
                let (wj, sj) = (weights[1][mj], slopes[1][mj]);
                let (wk, sk) = (weights[2][mk], slopes[2][mk]);
                for mi in 0..count[0] {
                    if !self.is_solid(row + first[0] + mi) {
                        continue;
                    }
                    let (wi, si) = (weights[0][mi], slopes[0][mi]);
                    g += DVec3::new(si * wj * wk, wi * sj * wk, wi * wj * sk);
                }
            }
        }
        g
    }

    /// The outward unit normal n = −∇φ/|∇φ| at the physical point `p` of a lattice with voxel
    /// edges `spacing`, physical frame; `None` where ∇φ vanishes.
    pub fn normal_at(&self, p: DVec3, spacing: DVec3) -> Option<DVec3> {
        let g = self.occupancy_gradient(p / spacing) / spacing;
        let len = g.length();
        (len > 1e-12 && len.is_finite()).then(|| -g / len)
    }
}

/// A [`SolidMask`] recorded by several workers at once while they read a lattice's rows (the
/// streamed shear-warp sweep, whose bands read overlapping rows): bits set with an atomic OR,
/// so a row recorded twice changes nothing and the order does not matter.
#[derive(Debug)]
pub struct SolidRecorder {
    dims: Dims,
    bits: Vec<AtomicU64>,
}

impl SolidRecorder {
    /// No solid voxel yet in a lattice of `dims`.
    pub fn new(dims: Dims) -> Self {
        Self {
            dims,
            bits: (0..dims.len().div_ceil(64))
                .map(|_| AtomicU64::new(0))
                .collect(),
        }
    }

    /// The lattice dimensions.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// Record the voxels `start + n·stride` (voxel indices, i fastest) for which `solid[n]` is
    /// non-zero; indices past the lattice are ignored.
    pub fn record(&self, start: usize, stride: usize, solid: &[u8]) {
        let len = self.dims.len();
        for (n, &m) in solid.iter().enumerate() {
            let v = start + n * stride;
            if m != 0 && v < len {
                self.bits[v / 64].fetch_or(1u64 << (v % 64), Ordering::Relaxed);
            }
        }
    }

    /// The mask recorded.
    pub fn finish(self) -> SolidMask {
        SolidMask {
            dims: self.dims,
            bits: self.bits.into_iter().map(AtomicU64::into_inner).collect(),
        }
    }
}

/// The Torrance–Sparrow gain of a surface with outward unit normal `normal` (display frame,
/// [`FacetLighting`]'s convention: the eye at (0, 0, −1)) lit by `lighting`: 0 when n·L ≤ 0,
/// else G(∠(n, H)).
pub fn smooth_gain(normal: DVec3, lighting: &FacetLighting, readings: &ReportReadings) -> f64 {
    if normal.dot(lighting.light) <= 0.0 {
        return 0.0;
    }
    torrance_sparrow_gain(normal.dot(lighting.half).clamp(-1.0, 1.0).acos(), readings)
}

/// B₃(t): the centred cubic B-spline, (4 − 6t² + 3|t|³)/6 on |t| < 1, (2 − |t|)³/6 on
/// 1 ≤ |t| < 2, 0 beyond.
fn cubic_bspline(t: f64) -> f64 {
    let a = t.abs();
    if a < 1.0 {
        (4.0 - 6.0 * a * a + 3.0 * a * a * a) / 6.0
    } else if a < 2.0 {
        let b = 2.0 - a;
        b * b * b / 6.0
    } else {
        0.0
    }
}

/// B₃′(t).
fn cubic_bspline_slope(t: f64) -> f64 {
    let a = t.abs();
    let s = t.signum();
    if a < 1.0 {
        -2.0 * t + 1.5 * t * a
    } else if a < 2.0 {
        let b = 2.0 - a;
        -s * b * b / 2.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A solid sphere of radius `r` about `centre` (index space) in an n³ lattice.
    fn sphere(n: usize, centre: DVec3, r: f64) -> Volume {
        let dims = Dims::new(n, n, n).unwrap();
        let mut data = vec![1.0f32; dims.len()];
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let c = DVec3::new(i as f64, j as f64, k as f64) + 0.5;
                    if (c - centre).length() <= r {
                        data[(k * n + j) * n + i] = f32::INFINITY;
                    }
                }
            }
        }
        Volume::new(dims, data).unwrap()
    }

    #[test]
    fn the_spline_and_its_slope_agree_with_finite_differences() {
        for m in -250..=250 {
            let t = m as f64 / 100.0 + 0.003;
            let h = 1e-6;
            let fd = (cubic_bspline(t + h) - cubic_bspline(t - h)) / (2.0 * h);
            assert!((fd - cubic_bspline_slope(t)).abs() < 1e-6, "t {t}");
        }
        // partition of unity of the integer shifts
        let s: f64 = (-3..=3).map(|m| cubic_bspline(0.3 + m as f64)).sum();
        assert!((s - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_normals_of_every_exposed_face_of_a_voxel_sphere_are_within_the_bound() {
        let (n, r) = (40usize, 12.0);
        let centre = DVec3::splat(20.0);
        let vol = sphere(n, centre, r);
        let mask = SolidMask::from_volume(&vol);
        let solid = |i: isize, j: isize, k: isize| {
            let inside = |x: isize| x >= 0 && (x as usize) < n;
            inside(i)
                && inside(j)
                && inside(k)
                && mask.is_solid((k as usize * n + j as usize) * n + i as usize)
        };
        let mut worst = 0.0f64;
        let mut faces = 0;
        for k in 0..n as isize {
            for j in 0..n as isize {
                for i in 0..n as isize {
                    if !solid(i, j, k) {
                        continue;
                    }
                    for (a, s) in [(0, -1), (0, 1), (1, -1), (1, 1), (2, -1), (2, 1)] {
                        let mut q = [i, j, k];
                        q[a] += s;
                        if solid(q[0], q[1], q[2]) {
                            continue;
                        }
                        let mut p = DVec3::new(i as f64, j as f64, k as f64) + 0.5;
                        p[a] += 0.5 * s as f64;
                        let exact = (p - centre).normalize();
                        let got = mask.normal_at(p, DVec3::ONE).expect("a surface normal");
                        worst = worst.max(got.dot(exact).clamp(-1.0, 1.0).acos().to_degrees());
                        faces += 1;
                    }
                }
            }
        }
        assert!(faces > 1000, "{faces}");
        assert!(worst < SPHERE_NORMAL_BOUND_DEGREES, "worst {worst:.2}°");
    }

    #[test]
    fn anisotropic_spacing_turns_the_normal_by_the_chain_rule() {
        // a half space i ≥ 10 is solid: the normal is −x whatever the spacing; a slanted plane
        // i + j ≥ 20 in index space has physical normal ∝ −(1/sx, 1/sy, 0)
        let n = 24usize;
        let dims = Dims::new(n, n, n).unwrap();
        let mut data = vec![0.0f32; dims.len()];
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    if i + j >= 24 {
                        data[(k * n + j) * n + i] = f32::INFINITY;
                    }
                }
            }
        }
        let mask = SolidMask::from_volume(&Volume::new(dims, data).unwrap());
        let spacing = DVec3::new(1.0, 2.0, 1.0);
        let p = DVec3::new(12.0, 12.0, 12.0) * spacing;
        let got = mask.normal_at(p, spacing).unwrap();
        let expect = -DVec3::new(1.0, 0.5, 0.0).normalize();
        assert!(got.dot(expect) > 0.9999, "{got:?}");
    }

    #[test]
    fn a_source_gives_the_same_mask_and_an_empty_lattice_no_normal() {
        let vol = sphere(16, DVec3::splat(8.0), 5.0);
        let mut src = vol.clone();
        assert_eq!(
            SolidMask::from_source(&mut src).unwrap(),
            SolidMask::from_volume(&vol)
        );
        let mut rec = SolidMask::empty(vol.dims());
        for (k, plane) in vol.data().chunks_exact(16 * 16).enumerate() {
            rec.record_plane(k, plane);
        }
        assert_eq!(rec, SolidMask::from_volume(&vol));
        let empty = SolidMask::empty(vol.dims());
        assert!(!empty.any());
        assert_eq!(empty.normal_at(DVec3::splat(8.0), DVec3::ONE), None);
    }
}
