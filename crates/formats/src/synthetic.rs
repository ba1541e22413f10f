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
///
/// For several times of one plume, [`PlumeTracer`] gives the same volumes without tracing the
/// particles again from the release for each.
pub fn plume(params: &PlumeParams) -> Volume {
    PlumeTracer::new(params).advance_to(params.advance)
}

/// The fixed quantities of one plume (module docs): lattice, body, stream and smoke.
#[derive(Debug, Clone, Copy)]
struct PlumeSetup {
    dims: Dims,
    /// The lattice edge as f64 (positions beyond `[0, n − 1]` have left the volume).
    edge: f64,
    centre: [f64; 3],
    radius: f64,
    body: Body,
    /// Time step of the Runge–Kutta steps (voxels at speed U).
    dt: f64,
    /// √(2κ·dt): the random walk per step and axis.
    walk: f64,
    /// Steps of the full release time (advance 1): four crossings of the volume.
    full_steps: usize,
}

impl PlumeSetup {
    fn new(params: &PlumeParams) -> Self {
        let n = params.size.max(4);
        let nf = n as f64;
        let kappa = params.diffusivity * nf / 150.0;
        let dt = 0.5;
        Self {
            dims: Dims {
                nx: n,
                ny: n,
                nz: n,
            },
            edge: nf,
            centre: [0.5 * (nf - 1.0), 0.5 * (nf - 1.0), 0.5 * (nf - 1.0)],
            radius: params.radius * nf,
            body: params.body,
            dt,
            walk: (2.0 * kappa * dt).sqrt(),
            full_steps: (4.0 * nf / dt) as usize,
        }
    }

    /// Steps every particle has taken at time `advance` (clamped to [0, 1]).
    fn steps_at(&self, advance: f64) -> usize {
        (self.full_steps as f64 * advance.clamp(0.0, 1.0)).round() as usize
    }
}

/// One smoke particle between steps: where it is, its random stream, and whether it is still
/// inside the volume.
#[derive(Debug, Clone)]
struct Particle {
    position: [f64; 3],
    rng: SplitMix64,
    inside: bool,
}

impl Particle {
    /// Particle `pidx` at its nozzle, with the Gaussian spread of the release.
    fn released(params: &PlumeParams, setup: &PlumeSetup, pidx: usize) -> Self {
        let nf = setup.edge;
        let nozzles = params.nozzles.max(1);
        let span = 3.0 * setup.radius;
        let centre = setup.centre;
        let m = pidx % nozzles;
        let nozzle_i = if nozzles == 1 {
            centre[0]
        } else {
            centre[0] - span + 2.0 * span * m as f64 / (nozzles - 1) as f64
        };
        let nozzle_sigma = 0.012 * nf;
        let start_j = 0.06 * nf;
        let mut rng = SplitMix64(params.seed ^ (pidx as u64).wrapping_mul(0xA24B_AED4_963E_E407));
        let position = [
            nozzle_i + nozzle_sigma * rng.normal(),
            start_j,
            centre[2] + nozzle_sigma * rng.normal(),
        ];
        Self {
            position,
            rng,
            inside: true,
        }
    }

    /// `steps` more steps (a second-order Runge–Kutta step of the flow plus the random walk,
    /// put back on the body's surface if the walk went into it), each depositing the new
    /// position into `acc`; stops for good when the particle leaves the volume.
    fn trace(&mut self, setup: &PlumeSetup, steps: usize, acc: &mut [u32]) {
        let PlumeSetup {
            dims,
            edge: nf,
            centre,
            radius,
            body,
            dt,
            walk,
            ..
        } = *setup;
        if !self.inside {
            return;
        }
        let mut p = self.position;
        for _ in 0..steps {
            let v1 = velocity(body, centre, radius, p);
            let mid = [
                p[0] + 0.5 * dt * v1[0],
                p[1] + 0.5 * dt * v1[1],
                p[2] + 0.5 * dt * v1[2],
            ];
            let v2 = velocity(body, centre, radius, mid);
            let rng = &mut self.rng;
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
                self.inside = false;
                break;
            }
            deposit(acc, dims, p);
        }
        self.position = p;
    }
}

/// The plume of [`plume`] traced forward in time, for the frames of a time sequence (Ch. 5.3):
/// [`PlumeTracer::advance_to`] moves every particle on from where the previous frame left it
/// and adds only the new deposits, so a movie of F frames traces the particles once instead of
/// F/2 times on average. Each frame is the volume [`plume`] gives for the same `advance`, bit
/// for bit: every particle takes the same steps with the same random numbers, and the deposits
/// are integers, whose sum does not depend on when or in which batch they were added.
///
/// Memory: [`PLUME_BATCHES`] integer volumes (one per batch of particles, kept between frames)
/// and the frame's f32 volume, about 5 × 4 × size³ bytes, plus ≈ 40 bytes per particle.
#[derive(Debug, Clone)]
pub struct PlumeTracer {
    params: PlumeParams,
    setup: PlumeSetup,
    /// Steps every particle has taken so far.
    steps_done: usize,
    /// The particles, in batches of `batch`, each batch beside its deposits.
    particles: Vec<Particle>,
    /// Particles per batch.
    batch: usize,
    /// The deposits of each batch of particles so far (fixed-point, [`DEPOSIT_SCALE`]).
    deposits: Vec<Vec<u32>>,
}

impl PlumeTracer {
    /// The plume of `params` at its release (`params.advance` is not used: see
    /// [`Self::advance_to`]).
    pub fn new(params: &PlumeParams) -> Self {
        let setup = PlumeSetup::new(params);
        let batch = params.particles.div_ceil(PLUME_BATCHES).max(1);
        let particles: Vec<Particle> = (0..params.particles)
            .map(|pidx| Particle::released(params, &setup, pidx))
            .collect();
        let deposits = vec![vec![0u32; setup.dims.len()]; particles.len().div_ceil(batch)];
        Self {
            params: *params,
            setup,
            steps_done: 0,
            particles,
            batch,
            deposits,
        }
    }

    /// The volume at time `advance` (the fraction (0, 1] of the release time, as
    /// [`PlumeParams::advance`]), equal to `plume` with that `advance`. Times should come in
    /// increasing order; an earlier time than the last starts the plume again from the release.
    pub fn advance_to(&mut self, advance: f64) -> Volume {
        let target = self.setup.steps_at(advance);
        if target < self.steps_done {
            *self = Self::new(&self.params);
        }
        let steps = target - self.steps_done;
        let setup = self.setup;
        if steps > 0 {
            self.particles
                .par_chunks_mut(self.batch)
                .zip(self.deposits.par_iter_mut())
                .for_each(|(particles, acc)| {
                    for particle in particles {
                        particle.trace(&setup, steps, acc);
                    }
                });
        }
        self.steps_done = target;
        self.volume()
    }

    /// The deposits so far as densities: the batches' sum, scaled so the largest is
    /// `peak_density`, with the body voxels +∞.
    fn volume(&self) -> Volume {
        let PlumeSetup {
            dims,
            centre,
            radius,
            body,
            ..
        } = self.setup;
        let n = dims.nx;
        let count = |idx: usize| {
            self.deposits
                .iter()
                .fold(0u32, |sum, acc| sum.wrapping_add(acc[idx]))
        };
        let max = (0..dims.len())
            .into_par_iter()
            .map(count)
            .max()
            .unwrap_or(0)
            .max(1) as f64;
        let scale = self.params.peak_density as f64 / max;
        let data: Vec<f32> = (0..dims.len())
            .into_par_iter()
            .map(|idx| {
                let p = [
                    (idx % n) as f64,
                    (idx / n % n) as f64,
                    (idx / (n * n)) as f64,
                ];
                if inside(body, centre, radius, p) {
                    f32::INFINITY
                } else {
                    (count(idx) as f64 * scale) as f32
                }
            })
            .collect();
        Volume::new(dims, data)
            .unwrap_or_else(|e| unreachable!("generated densities are valid: {e}"))
    }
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

    /// Frames traced on from the previous one equal the plume traced from the release for the
    /// same time, bit for bit, for every body: in increasing order (with a repeated time and
    /// the end), after an earlier time (which starts again), and at time 0 (no smoke).
    #[test]
    fn the_tracer_gives_the_plume_of_every_time() {
        for body in [Body::Sphere, Body::Cylinder, Body::None] {
            let params = PlumeParams {
                size: 24,
                particles: 900,
                body,
                ..Default::default()
            };
            let mut tracer = PlumeTracer::new(&params);
            let mut frames = Vec::new();
            for advance in [0.1, 0.35, 0.35, 0.6, 1.0, 0.2, 0.9, 0.0] {
                let traced = tracer.advance_to(advance);
                // From the release straight to this time: `plume` is a fresh tracer.
                let fresh = plume(&PlumeParams { advance, ..params });
                assert_eq!(traced, fresh, "{body:?} at {advance}");
                frames.push(traced);
            }
            // The smoke front moves between the first frames (so the frames differ at all).
            assert_ne!(frames[0], frames[1], "{body:?}");
            let empty = PlumeTracer::new(&params).advance_to(0.0);
            assert!(
                empty.data().iter().all(|&d| d == 0.0 || d == f32::INFINITY),
                "{body:?}: no smoke at time 0"
            );
        }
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
