//! Synthetic wind-tunnel smoke for the demo: a rake of smoke nozzles upstream of a solid body in
//! a uniform stream, advected by the potential flow around the body and diffused.
//!
//! * Stream: speed U = 1 voxel per unit time along +j (the report's display columns).
//! * Body: a sphere (3-D potential flow, φ = U(r + R³/(2r²))cos θ, so
//!   v = U·e + (U R³/2)(e/r³ − 3(e·x)x/r⁵)) or a circular cylinder along k (2-D flow,
//!   v = U·e + U R²(e/r² − 2(e·x)x/r⁴)), both with the stagnation points on the axis.
//! * Smoke: particles leave the nozzles with a small Gaussian spread, are moved by second-order
//!   Runge–Kutta steps of the velocity plus a random walk of diffusivity κ (√(2κ·dt) per axis),
//!   and deposit their path (trilinear weights) into the grid: the time-integrated, i.e. steady,
//!   concentration. Deposits are integers summed per batch and then added, so the result is identical for any
//!   number of threads; randomness is a seeded SplitMix64 per particle.
//! * Output densities are scaled so the largest is `peak_density` (in planes per cube, Eq. 3.1);
//!   body voxels (centre inside the body) are +∞ (Ch. 4).

use crate::source::{Dims, Volume};
use rayon::prelude::*;

/// The solid body in the stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Body {
    /// A sphere at the centre.
    #[default]
    Sphere,
    /// A circular cylinder through the centre along k (a 2-D section, like a wing's leading edge).
    Cylinder,
    /// No body: a free stream.
    None,
}

/// Parameters of [`plume`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlumeParams {
    /// Cube edge: the volume is size³ (the report's 150 by default).
    pub size: usize,
    /// PRNG seed.
    pub seed: u64,
    /// The body.
    pub body: Body,
    /// Body radius as a fraction of `size`.
    pub radius: f64,
    /// Smoke nozzles on the rake (spread across i at mid k).
    pub nozzles: usize,
    /// Particles released in all.
    pub particles: usize,
    /// Diffusivity κ in voxel²/unit time at size 150 (scaled with size).
    pub diffusivity: f64,
    /// Largest density of the result (planes per cube at a = 1).
    pub peak_density: f32,
    /// The time axis of Ch. 5.3: the fraction (0, 1] of the full release time that has passed.
    /// Every particle is traced for that fraction of its steps, so the smoke front advances
    /// downstream at the stream speed as `advance` grows; 1 is the steady plume.
    pub advance: f64,
}

impl Default for PlumeParams {
    fn default() -> Self {
        Self {
            size: 150,
            seed: 1985,
            body: Body::Sphere,
            radius: 0.14,
            nozzles: 7,
            particles: 28_000,
            diffusivity: 0.06,
            peak_density: 30.0,
            advance: 1.0,
        }
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny seeded generator.
#[derive(Debug, Clone)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in (0, 1].
    fn unit(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.unit(), self.unit());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Most accumulator volumes alive at once while tracing (memory: this many × 4 bytes × size³).
const PLUME_BATCHES: usize = 4;

/// Fixed-point scale of a deposit weight (weights 0…1 become 0…256).
const DEPOSIT_SCALE: f64 = 256.0;

/// Potential-flow velocity at `p` (voxel units) around the body centred at `c`, radius `r`.
pub fn velocity(body: Body, c: [f64; 3], r: f64, p: [f64; 3]) -> [f64; 3] {
    let e = [0.0, 1.0, 0.0];
    let x = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
    match body {
        Body::None => e,
        Body::Sphere => {
            let r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
            if r2 < 1e-12 {
                return [0.0; 3];
            }
            let r3 = r2 * r2.sqrt();
            let ex = x[1];
            let k = 0.5 * r * r * r;
            let mut v = [0.0; 3];
            for a in 0..3 {
                v[a] = e[a] + k * (e[a] / r3 - 3.0 * ex * x[a] / (r3 * r2));
            }
            v
        }
        Body::Cylinder => {
            let r2 = x[0] * x[0] + x[1] * x[1];
            if r2 < 1e-12 {
                return [0.0; 3];
            }
            let ex = x[1];
            let k = r * r;
            let mut v = [0.0; 3];
            for a in 0..2 {
                v[a] = e[a] + k * (e[a] / r2 - 2.0 * ex * x[a] / (r2 * r2));
            }
            v
        }
    }
}

fn inside(body: Body, c: [f64; 3], r: f64, p: [f64; 3]) -> bool {
    let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
    match body {
        Body::Sphere => d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < r * r,
        Body::Cylinder => d[0] * d[0] + d[1] * d[1] < r * r,
        Body::None => false,
    }
}

/// Largest plume edge the CLI accepts (`--size`): tracing holds five volumes
/// of size³ four-byte values (512³: 2.7 GB).
pub const MAX_SIZE: usize = 512;

/// Generate the plume volume (densities ≥ 0, body voxels +∞) at time `params.advance`.
///
/// Each volume is scaled so its largest density is `peak_density`. The peak sits just past the
/// nozzles, where the smoke is densest, and is complete after the first few per cent of the
/// release time, so the frames of a time sequence share one scale from then on.
pub fn plume(params: &PlumeParams) -> Volume {
    let n = params.size.max(4);
    let dims = Dims {
        nx: n,
        ny: n,
        nz: n,
    };
    let nf = n as f64;
    let centre = [0.5 * (nf - 1.0), 0.5 * (nf - 1.0), 0.5 * (nf - 1.0)];
    let radius = params.radius * nf;
    let body = params.body;
    let kappa = params.diffusivity * nf / 150.0;
    let dt = 0.5;
    let walk = (2.0 * kappa * dt).sqrt();
    let nozzles = params.nozzles.max(1);
    let span = 3.0 * radius;
    let nozzle_i = |m: usize| {
        if nozzles == 1 {
            centre[0]
        } else {
            centre[0] - span + 2.0 * span * m as f64 / (nozzles - 1) as f64
        }
    };
    let nozzle_sigma = 0.012 * nf;
    let start_j = 0.06 * nf;
    let full_steps = (4.0 * nf / dt) as usize;
    let max_steps = (full_steps as f64 * params.advance.clamp(0.0, 1.0)).round() as usize;
    // One integer accumulator per worker batch (at most PLUME_BATCHES), summed afterwards:
    // integer sums do not depend on the order, so the volume is the same for any thread count.
    let batch = params.particles.div_ceil(PLUME_BATCHES).max(1);
    let trace = |acc: &mut Vec<u32>, pidx: usize| {
        let mut rng = SplitMix64(params.seed ^ (pidx as u64).wrapping_mul(0xA24B_AED4_963E_E407));
        let m = pidx % nozzles;
        let mut p = [
            nozzle_i(m) + nozzle_sigma * rng.normal(),
            start_j,
            centre[2] + nozzle_sigma * rng.normal(),
        ];
        for _ in 0..max_steps {
            let v1 = velocity(body, centre, radius, p);
            let mid = [
                p[0] + 0.5 * dt * v1[0],
                p[1] + 0.5 * dt * v1[1],
                p[2] + 0.5 * dt * v1[2],
            ];
            let v2 = velocity(body, centre, radius, mid);
            let mut q = [
                p[0] + dt * v2[0] + walk * rng.normal(),
                p[1] + dt * v2[1] + walk * rng.normal(),
                p[2] + dt * v2[2] + walk * rng.normal(),
            ];
            if inside(body, centre, radius, q) {
                // Diffusion pushed the particle into the body: put it back on the surface.
                let mut d = [q[0] - centre[0], q[1] - centre[1], q[2] - centre[2]];
                if body == Body::Cylinder {
                    d[2] = 0.0;
                }
                let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-9);
                for a in 0..3 {
                    if body == Body::Cylinder && a == 2 {
                        continue;
                    }
                    q[a] = centre[a] + d[a] / len * radius * 1.0001;
                }
            }
            p = q;
            if p.iter().any(|&c| c < 0.0 || c > nf - 1.0) {
                break;
            }
            deposit(acc, dims, p);
        }
    };
    let counts: Vec<u32> = (0..params.particles)
        .into_par_iter()
        .with_min_len(batch)
        .fold(
            || vec![0u32; dims.len()],
            |mut acc, pidx| {
                trace(&mut acc, pidx);
                acc
            },
        )
        .reduce_with(|mut a, b| {
            for (x, y) in a.iter_mut().zip(&b) {
                *x = x.wrapping_add(*y);
            }
            a
        })
        .unwrap_or_else(|| vec![0u32; dims.len()]);
    let max = counts.iter().copied().max().unwrap_or(0).max(1) as f64;
    let scale = params.peak_density as f64 / max;
    let mut data: Vec<f32> = counts.iter().map(|&c| (c as f64 * scale) as f32).collect();
    for (idx, d) in data.iter_mut().enumerate() {
        let p = [
            (idx % n) as f64,
            (idx / n % n) as f64,
            (idx / (n * n)) as f64,
        ];
        if inside(body, centre, radius, p) {
            *d = f32::INFINITY;
        }
    }
    Volume::new(dims, data).unwrap_or_else(|e| unreachable!("generated densities are valid: {e}"))
}

fn deposit(acc: &mut [u32], dims: Dims, p: [f64; 3]) {
    let (i0, j0, k0) = (p[0].floor(), p[1].floor(), p[2].floor());
    let (fx, fy, fz) = (p[0] - i0, p[1] - j0, p[2] - k0);
    let (i0, j0, k0) = (i0 as usize, j0 as usize, k0 as usize);
    for (dk, wz) in [(0, 1.0 - fz), (1, fz)] {
        for (dj, wy) in [(0, 1.0 - fy), (1, fy)] {
            for (di, wx) in [(0, 1.0 - fx), (1, fx)] {
                let (i, j, k) = (i0 + di, j0 + dj, k0 + dk);
                if i < dims.nx && j < dims.ny && k < dims.nz {
                    let w = (wx * wy * wz * DEPOSIT_SCALE).round() as u32;
                    if w > 0 {
                        let a = &mut acc[i + dims.nx * (j + dims.ny * k)];
                        *a = a.wrapping_add(w);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stagnation_points_and_equator_speed() {
        let c = [0.0; 3];
        let v = velocity(Body::Sphere, c, 2.0, [0.0, -2.0, 0.0]);
        assert!(v.iter().all(|x| x.abs() < 1e-12), "{v:?}");
        let v = velocity(Body::Sphere, c, 2.0, [2.0, 0.0, 0.0]);
        assert!((v[1] - 1.5).abs() < 1e-12);
        let v = velocity(Body::Cylinder, c, 2.0, [2.0, 0.0, 5.0]);
        assert!((v[1] - 2.0).abs() < 1e-12);
        let v = velocity(Body::Cylinder, c, 2.0, [0.0, 2.0, 0.0]);
        assert!(v.iter().all(|x| x.abs() < 1e-12));
    }

    #[test]
    fn plume_is_seeded_and_has_its_body() {
        let p = PlumeParams {
            size: 32,
            particles: 2000,
            ..Default::default()
        };
        let a = plume(&p);
        let b = plume(&p);
        assert_eq!(a, b);
        assert_eq!(a.get(16, 16, 16), f32::INFINITY);
        let max = a
            .data()
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .fold(0.0f32, f32::max);
        assert!((max - 30.0).abs() < 1e-4);
        let c = plume(&PlumeParams { seed: 7, ..p });
        assert_ne!(a, c);
    }
}
