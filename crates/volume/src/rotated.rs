//! Rotated views (report Ch. 5.2): the eye anywhere around the volume, light at the eye (case 1)
//! or a separate light (case 2, [`crate::lighting`] and [`crate::phase`]), by either of the
//! report's two methods.
//!
//! ## (a) `exact`: march each ray through the original lattice
//! Every display unit casts a ray along the view direction ([`crate::view`]) and the 3-D DDA
//! ([`crate::dda`]) gives each cube it crosses with the ray's length ℓ inside it, in cube edges.
//! **Plane rule:** a cube of density D holds N = ⌊s·D/a⌋ planes (Eq. 3.1; N = s·D/a with the
//! fractional reading A5) spread through its volume, so a path of ℓ cube edges crosses N·ℓ of
//! them; the cube reflects R(N·ℓ) = (1 − (1−α)^{2Nℓ})/(2 − α), the closed form of Eq. 3.2 at a
//! real plane count, so a corner clipped by the ray contributes its fraction instead of being
//! floored away. At ℓ = 1 (every cube of an axis-aligned ray) this is the report's R(N)
//! exactly. The column loop is the report's: Iᵣ = R·Iₜ, ΣIᵣ += Iᵣ, Iₜ −= Iᵣ, and option A3 dims
//! the return by (1−α)^{N·ℓ}. **Depth bricks** (the batch's common rule, [`crate::bricks`]): the
//! ray's cubes are cut into runs, maximal stretches in one 64³ brick; each run starts from the
//! identity (ΣIᵣ = 0, Iₜ = 1, B = 1) and runs the loop above, and the runs are combined by
//! [`crate::bricks::TreeFold`] (the binary-counter tree over the run sequence), exactly as the
//! axis-aligned renderer does, so rotation 0 equals it bit for bit at any depth. Off ℓ = 1 the
//! closed form is evaluated by [`crate::fast_exp`] (relative error ≤ [`crate::particles::PATH_RELATIVE_TOLERANCE`]
//! against the library's `exp_m1`; ℓ = 1 and N = 0 take the report's table, exactly).
//! The ray stops at its first solid cube; S is the distance from the
//! near plane of the turned box to the point where the ray enters that cube, in display units,
//! and the surface is shaded by [`ObstacleShader::push_heights`] (T, facets, Torrance–Sparrow of
//! Ch. 4 on the picture grid).
//!
//! ## (b) `nearest`: rotate the lattice, then render along an axis
//! The centre of every cube (or of each of its m³ sub-cubes, `oversample` m) is rotated into a
//! lattice of cubes of edge `ray_spacing` aligned with the view, and its share of the density
//! added to the cube it falls in (nearest cell, mass conserving: D' = Σ D·V/(m³·V') in planes
//! per new cube edge); a solid centre makes its cell solid. The axis-aligned renderer
//! ([`crate::render`]) then renders the new lattice along +k. Cells that receive no centre are
//! empty (the method's known speckle at 45°, which oversampling removes).
//!
//! ## z-slabs (`volume --mpi`)
//! [`march_exact_slab`] marches every ray with the same global cursor through one z-slab of
//! whole bricks only (crossings outside it skipped, no data read there) and keeps the ray's runs
//! in the slab in order ([`SlabRay`]); [`compose_slab_rays`] concatenates a ray's slab parts in
//! the order the ray meets the slabs, stops after the first run that carries a hit and folds
//! them with the same [`TreeFold`], so the [`RayResult`]s are the serial ones bit for bit;
//! [`picture_from_ray_results`] shades them into the picture exactly as [`render_rotated`] does.
//! `exact` with the light at the eye only.
//!
//! ## Speed
//! Rays are marched in bands of 16 picture rows (bands in parallel), with the picture
//! direction that moves furthest along i innermost so neighbouring rays share cache lines. The
//! DDA ([`crate::dda::RayCursor`]) has no branch on the ray's direction and walks
//! [`crate::dda::CROSSING_BATCH`] crossings at a time ([`RayCursor::fill`]); per batch the
//! densities are loaded in one loop, the exponentials of the default case (light at the eye, no
//! A3) evaluated in another, and the report's loop runs over the batch with the run in
//! registers: the same operations on the same values as crossing by crossing, so the same bits.
//! The walk prefetches each crossed voxel's cache line (a safe wrapper of `prefetcht0`), and
//! each band's march is dispatched at run time to the widest vector unit ([`pulp`]: AVX2 on
//! x86-64 when present, the same bits as SSE2 — test `every_vector_unit_marches_the_same_bits`).
//!
//! ## Separate light (case 2)
//! With a light direction L, each crossed cube scatters toward the eye
//! I·T_in·R(N·ℓ)·4πp(θ) where T_in is the light reaching it ([`crate::lighting::LightField`]),
//! 4πp(θ) the phase function relative to isotropic ([`crate::phase`]), and the result is dimmed
//! on its way to the eye by B = Π(1−α)^{N·ℓ} over the cubes in front (option A3's rule, always on
//! under a separate light). The brick rule applies here too: each run sums its cubes'
//! I·T_in·R·4πp·B_run with T fixed at 1, so runs fold as R₁ + B₁·R₂. A solid cube's surface reflects I·T_in·G(β_H)·B, β_H the angle
//! between the facet normal and the half vector of L and E, zero for facets turned from the
//! light ([`crate::obstacle::FacetLighting`]). **Coincidence with Ch. 3:** with L = E, the
//! isotropic phase function (or g = 0), `ObstacleLight::Transmitted` and an axis-aligned view,
//! T_in is the report's Iₜ,ₖ₋₁, θ = π gives factor 1, β_H = β, and the picture equals the
//! Ch. 3–4 render with option A3 (`return_attenuation`) to the f32 rounding of T_in.

use crate::bricks::{BRICK_EDGE, TreeFold};
use crate::dda::{CROSSING_BATCH, Crossing, CrossingBatch, Lattice, RayCursor};
use crate::error::VolumeError;
use crate::lighting::LightField;
use crate::model::{ObstacleLight, ReportReadings};
use crate::obstacle::{FacetLighting, NO_SURFACE, ObstacleShader};
use crate::particles::{ColumnSegment, PathOptics, SlabColumn};
use crate::phase::PhaseFunction;
use crate::render::{RenderOptions, Rendering, render_volume};
use crate::view::{ViewGrid, ViewSetup};
use formats::source::{Dims, Volume};
use glam::DVec3;
use rayon::prelude::*;

/// Which of the report's two methods renders a rotated view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// March rays through the original lattice (3-D DDA, fractional plane counts).
    #[default]
    Exact,
    /// Rotate cube centres into a view-aligned lattice, then the axis-aligned renderer.
    Nearest,
    /// Shear the slices across the principal axis, composite, warp ([`crate::shear_warp`]).
    ShearWarp,
}

/// A light source apart from the eye.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// Direction from the volume toward the light (physical; any length).
    pub toward: DVec3,
    /// Phase function of single scattering.
    pub phase: PhaseFunction,
}

/// Everything a rotated render needs besides the data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotatedOptions {
    /// Model parameters and readings.
    pub readings: ReportReadings,
    /// Eye, spacing and ray spacing.
    pub view: ViewSetup,
    /// Exact or nearest.
    pub method: Method,
    /// A separate light (`None`: the light at the eye, case 1).
    pub light: Option<Light>,
    /// Sub-cubes per axis per cube for `nearest` (1: the cube centres only).
    pub oversample: usize,
    /// Use all cores (results do not depend on it).
    pub parallel: bool,
}

impl Default for RotatedOptions {
    fn default() -> Self {
        Self {
            readings: ReportReadings::default(),
            view: ViewSetup::default(),
            method: Method::Exact,
            light: None,
            oversample: 1,
            parallel: true,
        }
    }
}

/// Largest `oversample` accepted (m³ sub-cubes per cube).
pub const MAX_OVERSAMPLE: usize = 16;

/// One ray's result: the particles' ΣIᵣ/I and, at a solid cube, its distance and the light
/// there (times the return dimming).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayResult {
    /// ΣIᵣ/I of the particles in front of the solid cube (or along the whole ray).
    pub reflected: f64,
    /// Distance to the first solid cube (physical), or +∞.
    pub hit: f64,
    /// Light the surface reflects, before G: (Iₜ or T_in or 1)·B.
    pub surface_light: f64,
}

impl RayResult {
    /// A ray that crossed nothing.
    pub const EMPTY: Self = Self {
        reflected: 0.0,
        hit: f64::INFINITY,
        surface_light: 0.0,
    };

    /// The result of a ray whose runs folded to `column`, with the solid cube at `hit` (+∞:
    /// none) lit by `incident` (Iₜ, T_in or 1).
    fn from_column(column: ColumnSegment, hit: f64, incident: f64) -> Self {
        Self {
            reflected: column.reflected,
            hit,
            surface_light: if hit.is_finite() {
                incident * column.returned
            } else {
                0.0
            },
        }
    }
}

/// Cubes visited per second of rotated rendering are counted from this (benchmarks and the CLI
/// summary line): the number of DDA crossings of the last render.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MarchStats {
    /// Rays cast.
    pub rays: u64,
    /// Cubes crossed (samples).
    pub samples: u64,
}

/// Render `volume` from the view of `options` (module docs).
pub fn render_rotated(volume: &Volume, options: &RotatedOptions) -> Result<Rendering, VolumeError> {
    render_rotated_with_stats(volume, options).map(|(r, _)| r)
}

/// [`render_rotated`] and the number of rays and samples it took.
pub fn render_rotated_with_stats(
    volume: &Volume,
    options: &RotatedOptions,
) -> Result<(Rendering, MarchStats), VolumeError> {
    options.readings.validate()?;
    if let Some(light) = &options.light {
        light.phase.validate()?;
    }
    let grid = ViewGrid::new(volume.dims(), &options.view)?;
    match options.method {
        Method::Exact => render_exact(volume, &grid, options),
        Method::ShearWarp => {
            crate::shear_warp::render_shear_warp(volume, options).map(|(r, s)| (r, s.march()))
        }
        Method::Nearest => {
            if options.oversample == 0 || options.oversample > MAX_OVERSAMPLE {
                return Err(VolumeError::InvalidView(format!(
                    "oversample {} must be 1…{MAX_OVERSAMPLE}",
                    options.oversample
                )));
            }
            let aligned =
                resample_nearest_with(volume, &grid, options.oversample, options.parallel);
            match options.light {
                None => {
                    let r = render_volume(
                        &aligned,
                        &RenderOptions {
                            readings: options.readings,
                            parallel: options.parallel,
                            ..Default::default()
                        },
                    )?;
                    let d = aligned.dims();
                    let stats = MarchStats {
                        rays: (d.nx * d.ny) as u64,
                        samples: d.len() as u64,
                    };
                    Ok((r, stats))
                }
                Some(light) => {
                    let local = RotatedOptions {
                        view: ViewSetup::default(),
                        light: Some(Light {
                            toward: grid.to_display(light.toward),
                            ..light
                        }),
                        ..*options
                    };
                    let g = ViewGrid::new(aligned.dims(), &local.view)?;
                    render_exact(&aligned, &g, &local)
                }
            }
        }
    }
}

/// Rays marched together by one task: a band of this many picture rows. Rays next to each other
/// along the picture direction closest to the lattice's i axis (contiguous memory) share most of
/// their cache lines, so a band is marched with that direction innermost. 16 rows: at 256³
/// (bench `rotated`) 64-row bands left one of two cores idle at the end (≈ 7 bands for two
/// workers: 80 M samples/s against 94 M with 16 rows; 8, 24 and 32 rows within noise of 16).
const BAND_ROWS: usize = 16;

/// The brick of a cube (common rule: fixed 64³ bricks), packed into one integer.
#[inline(always)]
fn brick_of(cell: [usize; 3]) -> u64 {
    let e = BRICK_EDGE;
    (cell[0] / e) as u64 | ((cell[1] / e) as u64) << 21 | ((cell[2] / e) as u64) << 42
}

/// A crossing with its brick ([`brick_of`]) in place of its cell.
#[derive(Debug, Clone, Copy)]
struct KeyedCrossing {
    voxel: usize,
    brick: u64,
    entry: f64,
    length: f64,
}

impl KeyedCrossing {
    /// Crossing `i` of a batch filled with the key [`brick_of`].
    #[inline(always)]
    fn of(batch: &CrossingBatch, i: usize) -> Self {
        Self {
            voxel: batch.voxel[i],
            brick: batch.key[i],
            entry: batch.entry[i],
            length: batch.length[i],
        }
    }
}

/// Start a new run when the ray enters brick `b` (the brick rule): the finished run goes to
/// `fold`, the next one starts from the identity.
#[inline(always)]
fn enter_brick<S: RunSink>(fold: &mut S, run: &mut ColumnSegment, brick: &mut u64, b: u64) {
    if b != *brick {
        if *brick != u64::MAX {
            fold.push_run(SlabColumn {
                segment: *run,
                hit: None,
            });
        }
        *run = ColumnSegment::IDENTITY;
        *brick = b;
    }
}

/// The report's loop for one cube reflecting R (Eq. 3.2–3.3, A3's dimming B kept in the run):
/// Iᵣ = R·Iₜ; ΣIᵣ += Iᵣ·B; Iₜ −= Iᵣ.
#[inline(always)]
fn reflect_step(run: &mut ColumnSegment, r: f64) {
    let ir = r * run.transmitted;
    run.reflected += ir * run.returned;
    run.transmitted -= ir;
}

/// One band of an `exact` render, for [`pulp::Arch::dispatch`]: the march compiled for the
/// widest vector unit found at run time (AVX2 and FMA on x86-64 when present; Rust never fuses
/// a multiply and an add on its own, so the same bits on every unit).
struct BandMarch<'c, 'a> {
    context: &'c ExactContext<'a>,
    first_row: usize,
    out: &'c mut [RayResult],
}

impl pulp::WithSimd for BandMarch<'_, '_> {
    type Output = u64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> u64 {
        if self.context.light.is_some() {
            self.context.march_band::<true>(self.first_row, self.out)
        } else {
            self.context.march_band::<false>(self.first_row, self.out)
        }
    }
}

/// What every ray of an `exact` render shares.
struct ExactContext<'a> {
    grid: &'a ViewGrid,
    lattice: Lattice,
    /// The densities from voxel `voxel_offset` on (the whole lattice, or one z-slab of it).
    data: &'a [f32],
    /// Voxel index of `data[0]` (0 for the whole lattice).
    voxel_offset: usize,
    optics: &'a PathOptics,
    /// 1/h: lengths in cube edges.
    inv_edge: f64,
    return_attenuation: bool,
    obstacle_source: bool,
    /// T_in per voxel and the phase factor 4πp(θ), under a separate light.
    light: Option<(&'a [f32], f64)>,
    /// March a band column by column (rows innermost) rather than row by row.
    rows_inner: bool,
}

/// Where a ray's finished runs go: folded at once ([`TreeFold`], the serial renderer) or kept
/// in order (a z-slab's part of the ray, [`march_exact_slab`]).
trait RunSink {
    fn push_run(&mut self, run: SlabColumn);
}

impl RunSink for TreeFold {
    #[inline(always)]
    fn push_run(&mut self, run: SlabColumn) {
        self.push(run);
    }
}

impl RunSink for Vec<SlabColumn> {
    #[inline(always)]
    fn push_run(&mut self, run: SlabColumn) {
        self.push(run);
    }
}

/// The report's loop state of one ray: the runs finished so far and the current one.
struct RayState<S: RunSink = TreeFold> {
    fold: S,
    run: ColumnSegment,
    /// Brick of the current run (`u64::MAX` before the first cube).
    brick: u64,
    /// Distance to the solid cube, or +∞.
    hit: f64,
    /// Light reaching the solid cube under a separate light (T_in).
    lit_at_hit: f64,
}

impl<S: RunSink> RayState<S> {
    /// The state before the ray's first cube, its runs going to `fold`.
    fn new(fold: S) -> Self {
        Self {
            fold,
            run: ColumnSegment::IDENTITY,
            brick: u64::MAX,
            hit: f64::INFINITY,
            lit_at_hit: 0.0,
        }
    }

    /// Push the current run (marked as stopped by the solid cube if the ray hit one) and give
    /// the sink, the hit distance and the light at the hit.
    fn close(self) -> (S, f64, f64) {
        let RayState {
            mut fold,
            run,
            brick,
            hit,
            lit_at_hit,
        } = self;
        if brick != u64::MAX {
            fold.push_run(SlabColumn {
                segment: run,
                hit: hit.is_finite().then_some(0),
            });
        }
        (fold, hit, lit_at_hit)
    }
}

impl<'a> ExactContext<'a> {
    /// The context of rays over `grid` through `data` (planes from `voxel_offset / plane` on),
    /// light at the eye unless `light` gives T_in per voxel and the phase factor.
    fn new(
        grid: &'a ViewGrid,
        data: &'a [f32],
        full: Dims,
        voxel_offset: usize,
        optics: &'a PathOptics,
        readings: &ReportReadings,
        light: Option<(&'a [f32], f64)>,
    ) -> Self {
        Self {
            grid,
            lattice: Lattice {
                dims: full,
                spacing: grid.spacing,
            },
            data,
            voxel_offset,
            optics,
            inv_edge: 1.0 / grid.cube_edge,
            return_attenuation: readings.return_attenuation,
            obstacle_source: readings.obstacle_light == ObstacleLight::Source,
            light,
            // Innermost: the picture direction whose step moves furthest along i (shared lines).
            rows_inner: grid.u.x.abs() > grid.v.x.abs(),
        }
    }

    /// Calls `f(row, col)` for every pixel of a band of `n` pixels (whole picture rows, rows
    /// relative to the band), in marching order: the direction closest to i innermost.
    #[inline(always)]
    fn for_each_in_band(&self, n: usize, mut f: impl FnMut(usize, usize)) {
        for q in 0..n {
            let (r, c) = self.band_pixel(n, q);
            f(r, c);
        }
    }

    /// Pixel `q` (row relative to the band, column) of a band of `n` pixels in marching order.
    #[inline(always)]
    fn band_pixel(&self, n: usize, q: usize) -> (usize, usize) {
        let cols = self.grid.cols.max(1);
        if self.rows_inner {
            let n_rows = n / cols;
            (q % n_rows, q / n_rows)
        } else {
            (q / cols, q % cols)
        }
    }

    /// The walk of the ray of pixel (`row`, `col`) through the whole lattice.
    #[inline(always)]
    fn cursor(&self, row: usize, col: usize) -> RayCursor {
        RayCursor::new(
            &self.lattice,
            self.grid.ray_origin(row, col),
            self.grid.w,
            f64::NEG_INFINITY,
        )
    }
}

impl ExactContext<'_> {
    /// The rays of picture rows `first_row …` whose results fill `out` (whole rows), the
    /// direction closest to i innermost; returns the cubes crossed.
    #[inline(always)]
    fn march_band<const SEPARATE: bool>(&self, first_row: usize, out: &mut [RayResult]) -> u64 {
        let cols = self.grid.cols.max(1);
        let mut samples = 0;
        // A plain loop (no closure), so that the whole march inlines into the vector-unit
        // dispatch of `BandMarch`.
        let n = out.len();
        for q in 0..n {
            let (r, c) = self.band_pixel(n, q);
            let (result, crossed) = self.march_ray::<SEPARATE>(first_row + r, c);
            out[r * cols + c] = result;
            samples += crossed;
        }
        samples
    }

    /// One ray: its cubes cut into runs per brick, each run from the identity by the report's
    /// loop (a `SlabColumn`), the runs folded by the binary-counter tree; and the cubes crossed.
    #[inline(always)]
    fn march_ray<const SEPARATE: bool>(&self, row: usize, col: usize) -> (RayResult, u64) {
        let mut cursor = self.cursor(row, col);
        let mut ray = RayState::new(TreeFold::new());
        let mut samples = 0;
        if !SEPARATE && !self.return_attenuation {
            self.march_eye_lit(&mut cursor, &mut ray, &mut samples);
        } else {
            let mut batch = CrossingBatch::default();
            let mut densities = [0f32; CROSSING_BATCH];
            'ray: while cursor.fill(&mut batch, brick_of, |v| self.prefetch(v)) > 0 {
                let n = batch.len;
                self.load_densities(&batch, &mut densities);
                for (i, &d) in densities[..n].iter().enumerate() {
                    samples += 1;
                    if !self.shade_density::<SEPARATE, _>(&mut ray, KeyedCrossing::of(&batch, i), d)
                    {
                        break 'ray;
                    }
                }
            }
        }
        (self.finish(ray), samples)
    }

    /// Hint the cache line of voxel `v`'s density into the caches (x86-64: `prefetcht0`, a
    /// safe wrapper; elsewhere nothing): the walk names each voxel a few hundred cycles before
    /// its load, and a prefetch, unlike a load, does not hold up the instructions behind it.
    #[inline(always)]
    fn prefetch(&self, v: usize) {
        #[cfg(target_arch = "x86_64")]
        if let Some(d) = self.data.get(v.wrapping_sub(self.voxel_offset)) {
            safe_arch::prefetch_t0(d);
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = v;
    }

    /// The densities of a batch's crossings, in a loop of their own: the loads do not wait
    /// on one another, so cache misses overlap.
    #[inline(always)]
    fn load_densities(&self, batch: &CrossingBatch, densities: &mut [f32; CROSSING_BATCH]) {
        let n = batch.len;
        for (d, &v) in densities[..n].iter_mut().zip(&batch.voxel[..n]) {
            *d = self.data[v - self.voxel_offset];
        }
    }

    /// [`Self::march_ray`] with the light at the eye and without A3 (the default), a batch at
    /// a time: the batch's crossings from [`RayCursor::fill`], then its densities, then the
    /// exponentials of all its off-table cubes in one loop (independent, so they overlap and
    /// vectorise instead of each waiting behind the previous cube's), then the report's loop
    /// over the batch with those R, the run's state in registers. The same operations on the
    /// same values as [`Self::shade`] cube by cube, so the same bits (a ray that stops at a
    /// solid cube has walked the rest of its batch, unread). Measured against issuing the next
    /// batch's loads before this batch's exponentials (software pipelining): no faster.
    #[inline(always)]
    fn march_eye_lit(&self, cursor: &mut RayCursor, ray: &mut RayState, samples: &mut u64) {
        let mut batch = CrossingBatch::default();
        let mut densities = [0f32; CROSSING_BATCH];
        let mut planes = [0f64; CROSSING_BATCH];
        let mut reflect = [0f64; CROSSING_BATCH];
        // The run and its brick in locals (registers) for the whole ray, back in `ray` at the end.
        let mut run = ray.run;
        let mut brick = ray.brick;
        'ray: while cursor.fill(&mut batch, brick_of, |v| self.prefetch(v)) > 0 {
            let n = batch.len;
            self.load_densities(&batch, &mut densities);
            for i in 0..n {
                planes[i] = self.optics.planes(densities[i]);
                reflect[i] = self
                    .optics
                    .exp_argument(planes[i], batch.length[i] * self.inv_edge);
            }
            // All slots (those past n hold stale values and are not read): a fixed trip count
            // vectorises.
            for r in reflect.iter_mut() {
                *r = self.optics.reflectance_of_argument(*r);
            }
            for i in 0..n {
                *samples += 1;
                enter_brick(&mut ray.fold, &mut run, &mut brick, batch.key[i]);
                let d = densities[i];
                if d == f32::INFINITY {
                    ray.hit = batch.entry[i];
                    break 'ray;
                }
                if planes[i] == 0.0 {
                    continue;
                }
                let length = batch.length[i] * self.inv_edge;
                // ℓ = 1 takes the report's table, as in `PathOptics::path`.
                let r = if length == 1.0 {
                    self.optics.table().reflectance(d)
                } else {
                    reflect[i]
                };
                reflect_step(&mut run, r);
            }
        }
        ray.run = run;
        ray.brick = brick;
    }

    /// One crossed cube: a new run when it enters a new brick, the report's loop step (or the
    /// single-scattering step under a separate light); false at a solid cube.
    #[inline(always)]
    fn shade<const SEPARATE: bool, S: RunSink>(&self, ray: &mut RayState<S>, x: Crossing) -> bool {
        let d = self.data[x.voxel - self.voxel_offset];
        let x = KeyedCrossing {
            voxel: x.voxel,
            brick: brick_of(x.cell),
            entry: x.entry,
            length: x.length,
        };
        self.shade_density::<SEPARATE, S>(ray, x, d)
    }

    /// [`Self::shade`] with the cube's brick and density at hand.
    #[inline(always)]
    fn shade_density<const SEPARATE: bool, S: RunSink>(
        &self,
        ray: &mut RayState<S>,
        x: KeyedCrossing,
        d: f32,
    ) -> bool {
        enter_brick(&mut ray.fold, &mut ray.run, &mut ray.brick, x.brick);
        if d == f32::INFINITY {
            ray.hit = x.entry;
            if let (true, Some((field, _))) = (SEPARATE, self.light) {
                ray.lit_at_hit = field[x.voxel] as f64;
            }
            return false;
        }
        let planes = self.optics.planes(d);
        if planes == 0.0 {
            return true;
        }
        let length = x.length * self.inv_edge;
        let run = &mut ray.run;
        match (SEPARATE, self.light) {
            (true, Some((field, phase))) => {
                let (r, back) = self.optics.path(d, planes, length, true);
                // Light from the source, not from the eye: the run's T stays 1, so folding runs
                // gives R₁ + B₁·R₂ (the eye-side dimming by the cubes in front).
                run.reflected += r * field[x.voxel] as f64 * phase * run.returned;
                run.returned *= back;
            }
            _ => {
                let (r, back) = self.optics.path(d, planes, length, self.return_attenuation);
                reflect_step(run, r);
                if self.return_attenuation {
                    run.returned *= back;
                }
            }
        }
        true
    }

    /// The ray's result: its runs folded (the last one up to the solid cube, if any).
    fn finish(&self, ray: RayState) -> RayResult {
        let (fold, hit, lit_at_hit) = ray.close();
        let column = fold.finish().segment;
        let incident = if self.obstacle_source {
            1.0
        } else if self.light.is_some() {
            lit_at_hit
        } else {
            column.transmitted
        };
        RayResult::from_column(column, hit, incident)
    }

    /// The part of the ray through `row`, `col` inside the z-slab of planes `planes` (light at
    /// the eye): the same global cursor as [`Self::march_ray`], crossings outside the slab
    /// skipped without reading data, stopped when the ray leaves the slab or at a solid cube.
    fn march_slab_ray(&self, row: usize, col: usize, planes: &std::ops::Range<usize>) -> SlabRay {
        let mut cursor = self.cursor(row, col);
        let mut ray = RayState::new(Vec::new());
        // Jump over the slabs in front (no data there) to where the ray enters this one: the
        // same cursor state as stepping there (`RayCursor::skip_to_plane`); a ray that starts
        // inside, runs along the planes or never reaches the slab keeps the plain walk.
        let entry_plane = if self.grid.w.z > 0.0 {
            planes.start
        } else {
            planes.end.saturating_sub(1)
        };
        if !planes.is_empty() {
            cursor.skip_to_plane(&self.lattice, entry_plane);
        }
        let mut crossings = 0u64;
        while let Some(x) = cursor.advance() {
            if !planes.contains(&x.cell[2]) {
                if ray.brick != u64::MAX {
                    break; // left the slab (a ray crosses a convex slab once)
                }
                continue;
            }
            crossings += 1;
            if !self.shade::<false, _>(&mut ray, x) {
                break;
            }
        }
        let (runs, hit, _) = ray.close();
        SlabRay {
            runs,
            hit,
            crossings,
        }
    }
}

/// One ray's part inside one z-slab of the lattice (`exact`, light at the eye): its runs in the
/// order the ray crosses them, each from the identity (the last marked `hit` if the ray stops
/// at a solid cube in the slab), the distance to that cube, and the cubes crossed in the slab.
/// The runs are a contiguous stretch of the serial renderer's run sequence for the ray: slab
/// boundaries are brick boundaries, so no run spans two slabs.
#[derive(Debug, Clone, PartialEq)]
pub struct SlabRay {
    /// The runs, front first; empty if the ray misses the slab.
    pub runs: Vec<SlabColumn>,
    /// Distance to the solid cube where the ray stops in this slab, or +∞.
    pub hit: f64,
    /// Cubes crossed inside the slab (up to and including the solid one).
    pub crossings: u64,
}

impl SlabRay {
    /// The part of a ray that misses the slab (or of any ray in a slab of no planes).
    pub const MISSED: Self = Self {
        runs: Vec::new(),
        hit: f64::INFINITY,
        crossings: 0,
    };
}

/// Compose one ray from its slab parts in the order the ray meets the slabs: the runs pushed in
/// order into a [`TreeFold`] up to and including the first run that carries a hit (the serial
/// march stops there), finished as the serial renderer finishes a ray (light at the eye). Also
/// returns the cubes the serial march crosses: the parts' crossings up to the hit.
pub fn compose_slab_rays<'a>(
    parts: impl IntoIterator<Item = &'a SlabRay>,
    readings: &ReportReadings,
) -> (RayResult, u64) {
    let mut fold = TreeFold::new();
    let mut hit = f64::INFINITY;
    let mut crossings = 0;
    'parts: for part in parts {
        crossings += part.crossings;
        for run in &part.runs {
            fold.push(*run);
            if run.hit.is_some() {
                hit = part.hit;
                break 'parts;
            }
        }
    }
    let column = fold.finish().segment;
    let incident = if readings.obstacle_light == ObstacleLight::Source {
        1.0
    } else {
        column.transmitted
    };
    (RayResult::from_column(column, hit, incident), crossings)
}

/// Check that `options` ask for what [`march_exact_slab`] renders: `exact`, light at the eye.
fn check_slab_options(options: &RotatedOptions) -> Result<(), VolumeError> {
    options.readings.validate()?;
    if options.method != Method::Exact || options.light.is_some() {
        return Err(VolumeError::InvalidView(
            "a z-slab of a rotated view is rendered by `exact` with the light at the eye only"
                .into(),
        ));
    }
    Ok(())
}

/// The parts of every ray of the rotated view of a `full`-sized lattice inside the z-slab held
/// by `slab` (planes `first_plane …` of the lattice, all of i and j), picture order
/// (`row·cols + col`); `exact` with the light at the eye only. Composing every slab's parts
/// with [`compose_slab_rays`] gives the serial renderer's ray results bit for bit.
pub fn march_exact_slab(
    slab: &Volume,
    first_plane: usize,
    full: Dims,
    options: &RotatedOptions,
) -> Result<Vec<SlabRay>, VolumeError> {
    check_slab_options(options)?;
    let sd = slab.dims();
    if sd.nx != full.nx || sd.ny != full.ny || first_plane + sd.nz > full.nz {
        return Err(VolumeError::InvalidView(format!(
            "a slab of {}×{}×{} from plane {first_plane} does not fit a {}×{}×{} lattice",
            sd.nx, sd.ny, sd.nz, full.nx, full.ny, full.nz
        )));
    }
    let grid = ViewGrid::new(full, &options.view)?;
    let readings = options.readings;
    let optics = PathOptics::new(&readings, 1.0);
    let context = ExactContext::new(
        &grid,
        slab.data(),
        full,
        first_plane * full.plane_len(),
        &optics,
        &readings,
        None,
    );
    let planes = first_plane..first_plane + sd.nz;
    let (rows, cols) = (grid.rows, grid.cols);
    let mut rays = vec![SlabRay::MISSED; rows * cols];
    let band_len = (BAND_ROWS * cols).max(1);
    let march = |(b, out): (usize, &mut [SlabRay])| {
        context.for_each_in_band(out.len(), |r, c| {
            out[r * cols + c] = context.march_slab_ray(b * BAND_ROWS + r, c, &planes);
        });
    };
    if options.parallel {
        rays.par_chunks_mut(band_len).enumerate().for_each(march);
    } else {
        rays.chunks_mut(band_len).enumerate().for_each(march);
    }
    Ok(rays)
}

/// The serial `exact` ray results of `volume` in picture order (light at the eye), and the
/// cubes crossed: what [`render_rotated`] shades into its picture.
pub fn exact_ray_results(
    volume: &Volume,
    options: &RotatedOptions,
) -> Result<(Vec<RayResult>, u64), VolumeError> {
    check_slab_options(options)?;
    let grid = ViewGrid::new(volume.dims(), &options.view)?;
    let (rays, samples, _) = march_exact(volume, &grid, options)?;
    Ok((rays, samples))
}

/// The picture of the rotated view of a `dims` lattice from its ray results (picture order,
/// light at the eye): the obstacle shading on the picture grid and the display intensities,
/// exactly as [`render_rotated`] makes them. The facets of a pixel read the S of its
/// neighbouring pixels ([`ObstacleShader::push_heights`]), so all ray results are needed.
pub fn picture_from_ray_results(
    rays: &[RayResult],
    dims: Dims,
    options: &RotatedOptions,
) -> Result<Rendering, VolumeError> {
    check_slab_options(options)?;
    let grid = ViewGrid::new(dims, &options.view)?;
    if rays.len() != grid.rows * grid.cols {
        return Err(VolumeError::InvalidView(format!(
            "{} ray results for a picture of {}×{}",
            rays.len(),
            grid.rows,
            grid.cols
        )));
    }
    Ok(shade_picture(rays, &grid, options.readings, None))
}

/// Method (a) over `grid`.
fn render_exact(
    volume: &Volume,
    grid: &ViewGrid,
    options: &RotatedOptions,
) -> Result<(Rendering, MarchStats), VolumeError> {
    let (rays, samples, light_toward) = march_exact(volume, grid, options)?;
    let rendering = shade_picture(&rays, grid, options.readings, light_toward);
    Ok((
        rendering,
        MarchStats {
            rays: rays.len() as u64,
            samples,
        },
    ))
}

/// Method (a)'s rays over `grid`: their results in picture order, the cubes crossed, and the
/// unit direction toward a separate light.
fn march_exact(
    volume: &Volume,
    grid: &ViewGrid,
    options: &RotatedOptions,
) -> Result<(Vec<RayResult>, u64, Option<DVec3>), VolumeError> {
    march_exact_on(pulp::Arch::new(), volume, grid, options)
}

/// [`march_exact`] on the vector unit `arch` (the tests compare every unit with the scalar one).
fn march_exact_on(
    arch: pulp::Arch,
    volume: &Volume,
    grid: &ViewGrid,
    options: &RotatedOptions,
) -> Result<(Vec<RayResult>, u64, Option<DVec3>), VolumeError> {
    let readings = options.readings;
    let optics = PathOptics::new(&readings, 1.0);
    let data = volume.data();
    let (rows, cols) = (grid.rows, grid.cols);
    let light = match options.light {
        None => None,
        Some(l) => {
            let toward = l.toward.normalize_or_zero();
            let field = LightField::compute(
                volume,
                grid.spacing,
                grid.cube_edge,
                toward,
                &readings,
                options.parallel,
            )?;
            let phase = l.phase.relative(-toward.dot(grid.toward_eye()));
            Some((field, phase, toward))
        }
    };
    let context = ExactContext::new(
        grid,
        data,
        volume.dims(),
        0,
        &optics,
        &readings,
        light
            .as_ref()
            .map(|(field, phase, _)| (field.incoming.as_slice(), *phase)),
    );
    let mut rays = vec![RayResult::EMPTY; rows * cols];
    let band_len = (BAND_ROWS * cols).max(1);
    let march = |(b, out): (usize, &mut [RayResult])| -> u64 {
        arch.dispatch(BandMarch {
            context: &context,
            first_row: b * BAND_ROWS,
            out,
        })
    };
    let samples: u64 = if options.parallel {
        rays.par_chunks_mut(band_len).enumerate().map(march).sum()
    } else {
        rays.chunks_mut(band_len).enumerate().map(march).sum()
    };
    Ok((rays, samples, light.map(|(_, _, toward)| toward)))
}

/// The picture from the ray results of `grid` (picture order): obstacle shading on the picture
/// grid (lit from `light_toward`, a unit direction, or from the eye) and the intensities.
pub(crate) fn shade_picture(
    rays: &[RayResult],
    grid: &ViewGrid,
    readings: ReportReadings,
    light_toward: Option<DVec3>,
) -> Rendering {
    let (rows, cols) = (grid.rows, grid.cols);
    let n = rows * cols;
    let heights: Vec<f64> = rays.iter().map(|r| r.hit / grid.step).collect();
    let surface: Vec<u32> = heights
        .iter()
        .map(|&h| {
            if h.is_finite() {
                h.round().max(0.0) as u32
            } else {
                NO_SURFACE
            }
        })
        .collect();
    let particles: Vec<f64> = rays.iter().map(|r| readings.source * r.reflected).collect();
    let mut shader = match light_toward {
        None => ObstacleShader::new(cols, &readings),
        Some(toward) => ObstacleShader::with_lighting(
            cols,
            &readings,
            FacetLighting::toward(grid.to_display(toward)),
        ),
    };
    let mut gains = vec![0.0; cols];
    let mut intensity = particles.clone();
    for u in 0..rows {
        let row = u * cols..(u + 1) * cols;
        shader.push_heights(&heights[row.clone()], &mut gains);
        for ((out, &g), ray) in intensity[row.clone()]
            .iter_mut()
            .zip(&gains)
            .zip(&rays[row])
        {
            *out += readings.source * g * ray.surface_light;
        }
    }
    debug_assert_eq!(intensity.len(), n);
    Rendering {
        rows,
        cols,
        depth: grid.depth,
        intensity,
        particles,
        surface,
        readings,
    }
}

/// Output depth planes per task of the parallel nearest-cell scatter: each task also visits the
/// source points within a margin of ≈ 3–5 cells of its slab, so thicker slabs waste less.
const SCATTER_SLAB_PLANES: usize = 32;

/// ⌊x⌋ for finite |x| < 2⁶³ through the signed conversion (one instruction; `f64::floor` is a
/// library call on baseline x86-64): the same value as `x.floor()`.
#[inline(always)]
fn floor_finite(x: f64) -> f64 {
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

fn resample_nearest_with(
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The serial scatter as first written: every source point in order, one output array.
    fn resample_nearest_serial(volume: &Volume, grid: &ViewGrid, m: usize) -> Vec<f32> {
        let src = volume.dims();
        let dims = Dims {
            nx: grid.rows,
            ny: grid.cols,
            nz: grid.depth,
        };
        let s = grid.spacing;
        let volume_ratio = (s.x * s.y * s.z) / (grid.step * grid.step * grid.step);
        let weight = (volume_ratio * (grid.step / grid.cube_edge) / (m * m * m) as f64) as f32;
        let inv_step = 1.0 / grid.step;
        let mut out = vec![0.0f32; dims.len()];
        let sub = |c: usize, a: usize| c as f64 + (a as f64 + 0.5) / m as f64;
        for k in 0..src.nz {
            for j in 0..src.ny {
                for i in 0..src.nx {
                    let d = volume.data()[i + src.nx * (j + src.ny * k)];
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
                                let r = ((p.dot(grid.u) - grid.min.x) * inv_step).floor();
                                let c = ((p.dot(grid.v) - grid.min.y) * inv_step).floor();
                                let w = ((p.dot(grid.w) - grid.min.z) * inv_step).floor();
                                if r < 0.0 || c < 0.0 || w < 0.0 {
                                    continue;
                                }
                                let (r, c, w) = (r as usize, c as usize, w as usize);
                                if r < dims.nx && c < dims.ny && w < dims.nz {
                                    out[r + dims.nx * (c + dims.ny * w)] += share;
                                }
                            }
                        }
                    }
                }
            }
        }
        out
    }

    #[test]
    fn parallel_nearest_scatter_equals_the_serial_pass_bit_for_bit() {
        let dims = Dims::new(23, 17, 29).unwrap();
        let data: Vec<f32> = (0..dims.len())
            .map(|n| match n % 37 {
                0 => f32::INFINITY,
                x if x < 9 => 0.0,
                x => x as f32 * 0.37,
            })
            .collect();
        let vol = Volume::new(dims, data).unwrap();
        for (yaw, pitch, roll, spacing, ray_spacing, m) in [
            (33.0, 21.0, 10.0, DVec3::ONE, 1.0, 1),
            (45.0, 0.0, 0.0, DVec3::ONE, 0.5, 2),
            (-70.0, 50.0, 0.0, DVec3::new(1.0, 0.5, 2.0), 0.75, 3),
            (90.0, 0.0, 0.0, DVec3::ONE, 1.0, 1),
            (0.0, 0.0, 0.0, DVec3::ONE, 1.0, 2),
        ] {
            let grid = ViewGrid::new(
                dims,
                &ViewSetup {
                    rotation: crate::view::Rotation { yaw, pitch, roll },
                    spacing,
                    ray_spacing,
                },
            )
            .unwrap();
            let want = resample_nearest_serial(&vol, &grid, m);
            for parallel in [true, false] {
                let got = resample_nearest_with(&vol, &grid, m, parallel);
                assert!(
                    got.data()
                        .iter()
                        .zip(&want)
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "yaw {yaw} pitch {pitch} m {m} parallel {parallel}"
                );
            }
        }
    }

    /// The march dispatched to the widest vector unit found (AVX2 and FMA on this machine)
    /// gives the scalar unit's ray results bit for bit: light at the eye and a separate light,
    /// a view off every axis, smoke of every plane count, a solid block.
    #[test]
    fn every_vector_unit_marches_the_same_bits() {
        let n = 24;
        let dims = Dims::new(n, n - 3, n + 5).unwrap();
        let data: Vec<f32> = (0..dims.len())
            .map(|idx| {
                let (i, j, k) = (
                    idx % dims.nx,
                    idx / dims.nx % dims.ny,
                    idx / dims.plane_len(),
                );
                if (9..14).contains(&i) && (8..12).contains(&j) && (10..16).contains(&k) {
                    f32::INFINITY
                } else {
                    ((idx as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 59) as f32 * 0.65
                }
            })
            .collect();
        let volume = Volume::new(dims, data).unwrap();
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            assert!(matches!(pulp::Arch::new(), pulp::Arch::V3(_)));
        }
        for light in [
            None,
            Some(Light {
                toward: DVec3::new(1.0, 0.3, -0.2),
                phase: PhaseFunction::HenyeyGreenstein { g: 0.4 },
            }),
        ] {
            let options = RotatedOptions {
                view: ViewSetup {
                    rotation: crate::view::Rotation {
                        yaw: 31.0,
                        pitch: -17.0,
                        roll: 5.0,
                    },
                    ..Default::default()
                },
                light,
                ..Default::default()
            };
            let grid = ViewGrid::new(dims, &options.view).unwrap();
            let (fast, fast_samples, _) =
                march_exact_on(pulp::Arch::new(), &volume, &grid, &options).unwrap();
            let (scalar, scalar_samples, _) =
                march_exact_on(pulp::Arch::Scalar, &volume, &grid, &options).unwrap();
            assert_eq!(fast_samples, scalar_samples);
            assert!(fast_samples > 10_000);
            let bits = |r: &RayResult| [r.reflected, r.hit, r.surface_light].map(f64::to_bits);
            assert!(fast.iter().map(bits).eq(scalar.iter().map(bits)));
            assert!(fast.iter().any(|r| r.hit.is_finite()));
        }
    }
}
