//! Method (a), `exact`: every ray marched through the original lattice (module docs of
//! [`super`]).

use crate::bricks::{BRICK_EDGE, TreeFold};
use crate::dda::{CROSSING_BATCH, Crossing, CrossingBatch, Lattice, RayCursor};
use crate::error::VolumeError;
use crate::lighting::LightField;
use crate::model::{ObstacleLight, ReportReadings};
use crate::particles::{ColumnSegment, PathOptics, SlabColumn};
use crate::render::Rendering;
use crate::view::ViewGrid;
use formats::source::{Dims, Volume};
use glam::DVec3;
use rayon::prelude::*;

use super::shading::shade_picture;
use super::*;
use crate::normals::{Normals, SolidMask};

/// Rays marched together by one task: a band of this many picture rows. Rays next to each other
/// along the picture direction closest to the lattice's i axis (contiguous memory) share most of
/// their cache lines, so a band is marched with that direction innermost. 16 rows: at 256³
/// (bench `rotated`) 64-row bands left one of two cores idle at the end (≈ 7 bands for two
/// workers: 80 M samples/s against 94 M with 16 rows; 8, 24 and 32 rows within noise of 16).
pub(super) const BAND_ROWS: usize = 16;

/// The brick of a cube (common rule: fixed 64³ bricks), packed into one integer.
#[inline(always)]
pub(super) fn brick_of(cell: [usize; 3]) -> u64 {
    let e = BRICK_EDGE;
    (cell[0] / e) as u64 | ((cell[1] / e) as u64) << 21 | ((cell[2] / e) as u64) << 42
}

/// A crossing with its brick ([`brick_of`]) in place of its cell.
#[derive(Debug, Clone, Copy)]
pub(super) struct KeyedCrossing {
    pub(super) voxel: usize,
    pub(super) brick: u64,
    pub(super) entry: f64,
    pub(super) length: f64,
}

impl KeyedCrossing {
    /// Crossing `i` of a batch filled with the key [`brick_of`].
    #[inline(always)]
    pub(super) fn of(batch: &CrossingBatch, i: usize) -> Self {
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
pub(super) fn enter_brick<S: RunSink>(
    fold: &mut S,
    run: &mut ColumnSegment,
    brick: &mut u64,
    b: u64,
) {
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
pub(super) fn reflect_step(run: &mut ColumnSegment, r: f64) {
    let ir = r * run.transmitted;
    run.reflected += ir * run.returned;
    run.transmitted -= ir;
}

/// One band of an `exact` render, for [`pulp::Arch::dispatch`]: the march compiled for the
/// widest vector unit found at run time (AVX2 and FMA on x86-64 when present; Rust never fuses
/// a multiply and an add on its own, so the same bits on every unit).
pub(super) struct BandMarch<'c, 'a> {
    pub(super) context: &'c ExactContext<'a>,
    pub(super) first_row: usize,
    pub(super) out: &'c mut [RayResult],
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
pub(super) struct ExactContext<'a> {
    pub(super) grid: &'a ViewGrid,
    pub(super) lattice: Lattice,
    /// The densities from voxel `voxel_offset` on (the whole lattice, or one z-slab of it).
    pub(super) data: &'a [f32],
    /// Voxel index of `data[0]` (0 for the whole lattice).
    pub(super) voxel_offset: usize,
    pub(super) optics: &'a PathOptics,
    /// 1/h: lengths in cube edges.
    pub(super) inv_edge: f64,
    pub(super) return_attenuation: bool,
    pub(super) obstacle_source: bool,
    /// T_in per voxel and the phase factor 4πp(θ), under a separate light.
    pub(super) light: Option<(&'a [f32], f64)>,
    /// March a band column by column (rows innermost) rather than row by row.
    pub(super) rows_inner: bool,
}

/// Where a ray's finished runs go: folded at once ([`TreeFold`], the serial renderer) or kept
/// in order (a z-slab's part of the ray, [`march_exact_slab`]).
pub(super) trait RunSink {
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
pub(super) struct RayState<S: RunSink = TreeFold> {
    pub(super) fold: S,
    pub(super) run: ColumnSegment,
    /// Brick of the current run (`u64::MAX` before the first cube).
    pub(super) brick: u64,
    /// Distance to the solid cube, or +∞.
    pub(super) hit: f64,
    /// Light reaching the solid cube under a separate light (T_in).
    pub(super) lit_at_hit: f64,
}

impl<S: RunSink> RayState<S> {
    /// The state before the ray's first cube, its runs going to `fold`.
    pub(super) fn new(fold: S) -> Self {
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
    pub(super) fn close(self) -> (S, f64, f64) {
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
    pub(super) fn new(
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
    pub(super) fn for_each_in_band(&self, n: usize, mut f: impl FnMut(usize, usize)) {
        for q in 0..n {
            let (r, c) = self.band_pixel(n, q);
            f(r, c);
        }
    }

    /// Pixel `q` (row relative to the band, column) of a band of `n` pixels in marching order.
    #[inline(always)]
    pub(super) fn band_pixel(&self, n: usize, q: usize) -> (usize, usize) {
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
    pub(super) fn cursor(&self, row: usize, col: usize) -> RayCursor {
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
    pub(super) fn march_band<const SEPARATE: bool>(
        &self,
        first_row: usize,
        out: &mut [RayResult],
    ) -> u64 {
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
    pub(super) fn march_ray<const SEPARATE: bool>(
        &self,
        row: usize,
        col: usize,
    ) -> (RayResult, u64) {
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
    pub(super) fn prefetch(&self, v: usize) {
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
    pub(super) fn load_densities(
        &self,
        batch: &CrossingBatch,
        densities: &mut [f32; CROSSING_BATCH],
    ) {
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
    pub(super) fn march_eye_lit(
        &self,
        cursor: &mut RayCursor,
        ray: &mut RayState,
        samples: &mut u64,
    ) {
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
    pub(super) fn shade<const SEPARATE: bool, S: RunSink>(
        &self,
        ray: &mut RayState<S>,
        x: Crossing,
    ) -> bool {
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
    pub(super) fn shade_density<const SEPARATE: bool, S: RunSink>(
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
    pub(super) fn finish(&self, ray: RayState) -> RayResult {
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
    pub(super) fn march_slab_ray(
        &self,
        row: usize,
        col: usize,
        planes: &std::ops::Range<usize>,
    ) -> SlabRay {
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

/// Method (a) over `grid`.
pub(super) fn render_exact(
    volume: &Volume,
    grid: &ViewGrid,
    options: &RotatedOptions,
) -> Result<(Rendering, MarchStats), VolumeError> {
    let (rays, samples, light_toward) = march_exact(volume, grid, options)?;
    let solid = (options.normals == Normals::Smooth).then(|| SolidMask::from_volume(volume));
    let rendering = shade_picture(&rays, grid, options.readings, light_toward, solid.as_ref());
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
pub(super) fn march_exact(
    volume: &Volume,
    grid: &ViewGrid,
    options: &RotatedOptions,
) -> Result<(Vec<RayResult>, u64, Option<DVec3>), VolumeError> {
    march_exact_on(pulp::Arch::new(), volume, grid, options)
}

/// [`march_exact`] on the vector unit `arch` (the tests compare every unit with the scalar one).
pub(super) fn march_exact_on(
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
            let mut field = LightField::compute(
                volume,
                grid.spacing,
                grid.cube_edge,
                toward,
                &readings,
                options.parallel,
            )?;
            if options.normals == Normals::Smooth {
                field.relight_solid_surfaces(volume, grid.spacing, toward);
            }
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
