//! The streamed front-to-back renderer (report Ch. 3.2 and Ch. 4, last paragraph).
//!
//! Planes are consumed in viewing order; each column (display unit) keeps its running sum of
//! reflections R, its transmitted light T and (option A3) its back-transmittance B. When a column
//! meets its first obstacle voxel (+∞) at depth S, the light reaching it (Iₜ,S−1) is remembered and
//! the column stops. After the last plane the obstacle surface S is shaded row by row with
//! [`ObstacleShader`] (five rows held, as in the report) and the display intensity is
//! I·(R + G·Iₜ,S−1·B) (A12).
//!
//! Memory: the column state (≈ 40 bytes per display unit) plus the planes of one slab; nothing
//! grows with the number of planes. Threads: the columns of a slab are split into chunks that
//! run in parallel with rayon; every column sees its cubes in the same order as the serial loop,
//! so results do not depend on the number of threads (and equal [`column_serial`] bit for bit).
//! Slabs on separate machines would combine with [`crate::particles::SlabColumn::then`].
//!
//! ## View axes
//! The light and eye lie on one axis of the data (Ch. 5.2 without full rotation). Streaming stays
//! in file order for every axis: along z a column takes one voxel from each plane; along x or y a
//! column lies inside one plane. The display frame (u = display i, v = display j, w = depth) is
//! a cyclic permutation of (x, y, z), so it stays left-handed like the report's Fig. 3.2.1:
//! z: (x, y, z); x: (y, z, x); y: (z, x, y). Looking along the negative axis reverses w and
//! mirrors u, keeping the frame left-handed.
//!
//! [`column_serial`]: crate::particles::column_serial

use crate::error::VolumeError;
use crate::model::{ObstacleLight, ReportReadings};
use crate::obstacle::{NO_SURFACE, ObstacleShader};
use crate::particles::CubeOptics;
use crate::source::{Dims, PlaneSource, Volume};
use rayon::prelude::*;

/// A data axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Axis {
    /// i.
    X,
    /// j.
    Y,
    /// k (the report's light direction).
    #[default]
    Z,
}

/// The axis the light and the eye look along, and in which direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ViewAxis {
    /// The axis.
    pub axis: Axis,
    /// Look from the far end (towards decreasing index).
    pub reversed: bool,
}

/// Everything the renderer needs besides the data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// The model parameters and interpretive choices.
    pub readings: ReportReadings,
    /// View axis.
    pub view: ViewAxis,
    /// Planes processed together per pass over the columns (cache blocking; results do not
    /// depend on it).
    pub slab_planes: usize,
    /// Use rayon's thread pool (results do not depend on it).
    pub parallel: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            readings: ReportReadings::default(),
            view: ViewAxis::default(),
            slab_planes: DEFAULT_SLAB_PLANES,
            parallel: true,
        }
    }
}

/// Planes per slab: 16 planes of a 1024-column chunk are 64 KiB, which with the chunk's column
/// state stays in a core's L2.
pub const DEFAULT_SLAB_PLANES: usize = 16;
/// A block with fewer than 1/8 of its cubes holding planes takes the branching update loop:
/// below that density the branch predicts well and skipping beats the branch-free pass.
const SPARSE_BLOCK_FRACTION: usize = 8;
/// Columns tested together for "no cube holds a plane" and updated together across the fused
/// planes (smaller skips more of thin smoke, larger costs less per test). Measured on 512³ and
/// the plume (bench `render`): 128 beat 64 (same), 256 (−15 %), 512 and 1024 (−20 … −35 %):
/// 16 planes × 128 columns of table indices (8 KiB) stay in L1 beside the column state.
const SKIP_BLOCK: usize = 128;
/// Columns per parallel work item.
const CHUNK_COLUMNS: usize = 1024;

/// The finished view: intensities and obstacle depths in the display frame, u-major
/// (`index = u·cols + v`, u = display i, v = display j).
#[derive(Debug, Clone, PartialEq)]
pub struct Rendering {
    /// Extent of display i (u).
    pub rows: usize,
    /// Extent of display j (v).
    pub cols: usize,
    /// Planes along the view axis.
    pub depth: usize,
    /// Display intensity in grey levels (0 … source intensity; not clamped).
    pub intensity: Vec<f64>,
    /// The particles' part of it alone.
    pub particles: Vec<f64>,
    /// S: depth of the first obstacle voxel from the eye, or [`NO_SURFACE`].
    pub surface: Vec<u32>,
    /// The readings it was made with (display orientation, source intensity).
    pub readings: ReportReadings,
}

#[derive(Debug, Clone, Copy)]
struct Hit {
    depth: u32,
    transmitted: f64,
    returned: f64,
}

const NO_HIT: Hit = Hit {
    depth: NO_SURFACE,
    transmitted: 0.0,
    returned: 0.0,
};

/// One work item of the zipped column-state iterators: (index, (((R, T), B), hits)).
type ChunkItem<'a, F, H> = (usize, (((&'a mut F, &'a mut F), &'a mut F), &'a mut H));

/// Run `work` on every chunk of `chunk` columns of the column state (reflected, transmitted,
/// returned, hits), on all cores when `parallel`. Each column belongs to exactly one call, so the
/// result does not depend on `parallel` or on the scheduling.
fn for_each_column_chunk<W>(
    parallel: bool,
    chunk: usize,
    (refl, trans, back, hits): (&mut [f64], &mut [f64], &mut [f64], &mut [Hit]),
    work: W,
) where
    W: Fn(ChunkItem<'_, [f64], [Hit]>) + Sync + Send,
{
    if parallel {
        refl.par_chunks_mut(chunk)
            .zip(trans.par_chunks_mut(chunk))
            .zip(back.par_chunks_mut(chunk))
            .zip(hits.par_chunks_mut(chunk))
            .enumerate()
            .for_each(work);
    } else {
        refl.chunks_mut(chunk)
            .zip(trans.chunks_mut(chunk))
            .zip(back.chunks_mut(chunk))
            .zip(hits.chunks_mut(chunk))
            .enumerate()
            .for_each(work);
    }
}

/// Incremental renderer: push planes in [`Renderer::plane_order`], then [`Renderer::finish`].
pub struct Renderer {
    dims: Dims,
    options: RenderOptions,
    optics: CubeOptics,
    /// The fast kernel when the readings allow it (floor, saturating table).
    floor: Option<FloorKernel>,
    /// Column state in "natural" layout (see [`Renderer::natural_to_display`]).
    reflected: Vec<f64>,
    transmitted: Vec<f64>,
    returned: Vec<f64>,
    hits: Vec<Hit>,
    planes_done: usize,
}

impl Renderer {
    /// A renderer for a volume of `dims`.
    pub fn new(dims: Dims, options: RenderOptions) -> Result<Self, VolumeError> {
        options.readings.validate()?;
        let columns = match options.view.axis {
            Axis::Z => dims.nx * dims.ny,
            Axis::X => dims.ny * dims.nz,
            Axis::Y => dims.nx * dims.nz,
        };
        let optics = CubeOptics::new(&options.readings);
        Ok(Self {
            dims,
            floor: FloorKernel::new(&optics),
            optics,
            options,
            reflected: vec![0.0; columns],
            transmitted: vec![1.0; columns],
            returned: vec![1.0; columns],
            hits: vec![NO_HIT; columns],
            planes_done: 0,
        })
    }

    /// The order in which planes k must be pushed.
    pub fn plane_order(&self) -> Box<dyn Iterator<Item = usize>> {
        let nz = self.dims.nz;
        if self.options.view.axis == Axis::Z && self.options.view.reversed {
            Box::new((0..nz).rev())
        } else {
            Box::new(0..nz)
        }
    }

    /// Planes pushed so far.
    pub fn planes_done(&self) -> usize {
        self.planes_done
    }

    /// Push the next planes (each nx·ny densities, in [`Renderer::plane_order`]).
    pub fn push_planes(&mut self, planes: &[&[f32]]) {
        if planes.is_empty() {
            return;
        }
        match self.options.view.axis {
            Axis::Z => {
                if self.options.readings.return_attenuation {
                    self.push_z::<true>(planes)
                } else {
                    self.push_z::<false>(planes)
                }
            }
            Axis::X => {
                for plane in planes {
                    self.push_x(plane);
                    self.planes_done += 1;
                }
                return;
            }
            Axis::Y => {
                for plane in planes {
                    self.push_y(plane);
                    self.planes_done += 1;
                }
                return;
            }
        }
        self.planes_done += planes.len();
    }

    fn push_z<const A3: bool>(&mut self, planes: &[&[f32]]) {
        let optics = &self.optics;
        let floor = self.floor.as_ref();
        let depth0 = self.planes_done as u32;
        let work = |(c, (((refl, trans), back), hits)): ChunkItem<'_, [f64], [Hit]>| {
            let start = c * CHUNK_COLUMNS;
            if let (Some(kernel), false) = (floor, A3) {
                kernel.step_planes(depth0, planes, start, (refl, trans, back, hits));
                return;
            }
            for (p, plane) in planes.iter().enumerate() {
                let plane = &plane[start..start + refl.len()];
                step_columns::<A3>(
                    optics,
                    floor,
                    depth0 + p as u32,
                    plane,
                    refl,
                    trans,
                    back,
                    hits,
                );
            }
        };
        for_each_column_chunk(
            self.options.parallel,
            CHUNK_COLUMNS,
            (
                &mut self.reflected,
                &mut self.transmitted,
                &mut self.returned,
                &mut self.hits,
            ),
            work,
        );
    }

    /// View along x: column (y, z) is row y of plane z, folded along x.
    fn push_x(&mut self, plane: &[f32]) {
        let Dims { nx, ny, .. } = self.dims;
        let z = self.planes_done;
        let optics = &self.optics;
        let floor = self.floor.as_ref();
        let readings = self.options.readings;
        let reversed = self.options.view.reversed;
        let range = z * ny..(z + 1) * ny;
        // one column per chunk: chunk y is the column of row y
        let work = |(y, (((r, t), b), h)): ChunkItem<'_, [f64], [Hit]>| {
            let row = &plane[y * nx..(y + 1) * nx];
            for step in 0..nx {
                let x = if reversed { nx - 1 - step } else { step };
                let d = std::slice::from_ref(&row[x]);
                if readings.return_attenuation {
                    step_columns::<true>(optics, floor, step as u32, d, r, t, b, h);
                } else {
                    step_columns::<false>(optics, floor, step as u32, d, r, t, b, h);
                }
            }
        };
        let refl = &mut self.reflected[range.clone()];
        let trans = &mut self.transmitted[range.clone()];
        let back = &mut self.returned[range.clone()];
        let hits = &mut self.hits[range];
        for_each_column_chunk(self.options.parallel, 1, (refl, trans, back, hits), work);
    }

    /// View along y: column (x, z) lies in plane z, folded over the rows y.
    fn push_y(&mut self, plane: &[f32]) {
        let Dims { nx, ny, .. } = self.dims;
        let z = self.planes_done;
        let optics = &self.optics;
        let floor = self.floor.as_ref();
        let readings = self.options.readings;
        let reversed = self.options.view.reversed;
        let range = z * nx..(z + 1) * nx;
        let refl = &mut self.reflected[range.clone()];
        let trans = &mut self.transmitted[range.clone()];
        let back = &mut self.returned[range.clone()];
        let hits = &mut self.hits[range];
        for step in 0..ny {
            let y = if reversed { ny - 1 - step } else { step };
            let row = &plane[y * nx..(y + 1) * nx];
            if readings.return_attenuation {
                step_columns::<true>(optics, floor, step as u32, row, refl, trans, back, hits);
            } else {
                step_columns::<false>(optics, floor, step as u32, row, refl, trans, back, hits);
            }
        }
    }

    /// (rows, cols, depth) of the display frame.
    pub fn display_shape(&self) -> (usize, usize, usize) {
        let Dims { nx, ny, nz } = self.dims;
        match self.options.view.axis {
            Axis::Z => (nx, ny, nz),
            Axis::X => (ny, nz, nx),
            Axis::Y => (nz, nx, ny),
        }
    }

    /// Display-frame index (u·cols + v) of every natural column, in natural order. Natural
    /// column n = a + A·b (a fastest; A = nx, ny, nx along z, x, y) has (u, v) = (a, b) along z
    /// and x, (b, a) along y; u is mirrored when looking along the negative axis.
    fn natural_to_display(&self) -> impl Iterator<Item = usize> {
        let Dims { nx, ny, .. } = self.dims;
        let (rows, cols, _) = self.display_shape();
        let rev = self.options.view.reversed;
        let axis = self.options.view.axis;
        let fastest = if axis == Axis::X { ny } else { nx };
        let columns = rows * cols;
        (0..columns / fastest).flat_map(move |b| {
            (0..fastest).map(move |a| {
                let (u, v) = if axis == Axis::Y { (b, a) } else { (a, b) };
                let u = if rev { rows - 1 - u } else { u };
                u * cols + v
            })
        })
    }

    /// Shade the obstacle surface and produce the view.
    pub fn finish(self) -> Rendering {
        let (rows, cols, depth) = self.display_shape();
        let readings = self.options.readings;
        let n = rows * cols;
        let mut surface = vec![NO_SURFACE; n];
        let mut particles = vec![0.0; n];
        let mut hit_light = vec![0.0; n];
        for (c, d) in self.natural_to_display().enumerate() {
            let hit = self.hits[c];
            surface[d] = hit.depth;
            particles[d] = readings.source * self.reflected[c];
            hit_light[d] = match readings.obstacle_light {
                ObstacleLight::Transmitted => hit.transmitted,
                ObstacleLight::Source => 1.0,
            } * hit.returned;
        }
        let mut shader = ObstacleShader::new(cols, &readings);
        let mut gains = vec![0.0; cols];
        let mut intensity = particles.clone();
        for u in 0..rows {
            let row = u * cols..(u + 1) * cols;
            shader.push_row(&surface[row.clone()], &mut gains);
            for ((out, &g), &light) in intensity[row.clone()]
                .iter_mut()
                .zip(&gains)
                .zip(&hit_light[row])
            {
                *out += readings.source * g * light;
            }
        }
        Rendering {
            rows,
            cols,
            depth,
            intensity,
            particles,
            surface,
            readings,
        }
    }
}

/// One plane's step for a run of columns: the report's loop body (Iᵣ = R·Iₜ; Iₜ −= Iᵣ; sum Iᵣ),
/// or the first obstacle of a column (remember Iₜ, stop the column by setting Iₜ = 0).
#[inline]
#[allow(clippy::too_many_arguments)]
fn step_columns<const A3: bool>(
    optics: &CubeOptics,
    floor: Option<&FloorKernel>,
    depth: u32,
    densities: &[f32],
    reflected: &mut [f64],
    transmitted: &mut [f64],
    returned: &mut [f64],
    hits: &mut [Hit],
) {
    match floor {
        Some(kernel) if !A3 => {
            kernel.step(depth, densities, reflected, transmitted, returned, hits)
        }
        _ => step_columns_general::<A3>(
            optics,
            depth,
            densities,
            reflected,
            transmitted,
            returned,
            hits,
        ),
    }
}

/// Table slots of the small padded table: enough for α ≥ 0.0046 (α = 0.005 saturates at
/// N = 3805); 32 KiB, so it stays in L1 beside the column state.
const SMALL_TABLE_SLOTS: usize = 1 << 12;
/// Table slots of the large padded table: [`crate::particles::MAX_TABLE_PLANES`].
const LARGE_TABLE_SLOTS: usize = crate::particles::MAX_TABLE_PLANES;
/// Runs shorter than this take the scalar loop (views along x step one column at a time).
const SHORT_RUN: usize = 32;

/// The column state of a run of columns: (R, Iₜ, B, hits).
type Columns<'a> = (&'a mut [f64], &'a mut [f64], &'a [f64], &'a mut [Hit]);

/// R(N) for N = 0 … SLOTS − 1, padded past saturation with R(∞): a power-of-two array, so an
/// index masked with SLOTS − 1 needs no bounds check and the column update vectorises.
#[derive(Debug, Clone)]
enum PaddedTable {
    Small(Box<[f64; SMALL_TABLE_SLOTS]>),
    Large(Box<[f64; LARGE_TABLE_SLOTS]>),
}

fn padded<const SLOTS: usize>(table: &[f64]) -> Option<Box<[f64; SLOTS]>> {
    let last = *table.last()?;
    let mut out = vec![last; SLOTS];
    out.get_mut(..table.len())?.copy_from_slice(table);
    out.into_boxed_slice().try_into().ok()
}

/// The kernel for the report's defaults (N = ⌊D·s/a⌋ with the floor, no A3, a saturating
/// table): per block of columns a plane-count pass, then a branch-free column update.
/// Bit-identical to [`step_columns_general`] and so to `column_serial`:
/// - N is ⌊D·s/a⌋ clamped to the table (the table is flat past saturation, so clamping to the
///   padded size gives the same R), NaN and negative products give N = 0, like `as u64`;
/// - obstacle voxels get N = 0 in the update and are recorded afterwards (a column meets at
///   most one voxel per plane, so the order inside a plane does not matter);
/// - R(0) = +0 and a stopped column has Iₜ = +0, so updating an empty cube or a stopped column
///   adds +0 and subtracts +0: no bit changes, and the update needs no branch;
/// - the update is the serial loop's `Iᵣ = R·Iₜ; ΣIᵣ += Iᵣ; Iₜ −= Iᵣ` in f64, in that order.
#[derive(Debug, Clone)]
struct FloorKernel {
    /// s/a.
    scale: f64,
    /// s/a as f32 when it is a power of two within f32's normal range: then D·(s/a) is exact in
    /// f32 (or overflows to +∞, which clamps the same way), so four lanes per SSE2 register
    /// give the same N as the f64 product.
    scale_f32: Option<f32>,
    table: PaddedTable,
}

impl FloorKernel {
    fn new(optics: &CubeOptics) -> Option<Self> {
        let (scale, table) = optics.floor_table()?;
        let table = if table.len() <= SMALL_TABLE_SLOTS {
            PaddedTable::Small(padded(table)?)
        } else {
            PaddedTable::Large(padded(table)?)
        };
        let narrow = scale as f32;
        let exact_power_of_two = scale.is_finite()
            && narrow.is_normal()
            && narrow as f64 == scale
            && narrow.to_bits() & 0x007f_ffff == 0
            && (2f32.powi(-64)..=2f32.powi(64)).contains(&narrow);
        Some(Self {
            scale,
            scale_f32: exact_power_of_two.then_some(narrow),
            table,
        })
    }

    fn step(
        &self,
        depth: u32,
        densities: &[f32],
        reflected: &mut [f64],
        transmitted: &mut [f64],
        returned: &[f64],
        hits: &mut [Hit],
    ) {
        let columns = (reflected, transmitted, returned, hits);
        match &self.table {
            PaddedTable::Small(t) => self.step_with(t, depth, densities, columns),
            PaddedTable::Large(t) => self.step_with(t, depth, densities, columns),
        }
    }

    #[inline]
    fn step_with<const SLOTS: usize>(
        &self,
        table: &[f64; SLOTS],
        depth: u32,
        densities: &[f32],
        (reflected, transmitted, returned, hits): Columns<'_>,
    ) {
        let n = densities.len();
        let (reflected, transmitted, returned, hits) = (
            &mut reflected[..n],
            &mut transmitted[..n],
            &returned[..n],
            &mut hits[..n],
        );
        if n < SHORT_RUN {
            return step_scalar(
                self.scale,
                table,
                depth,
                densities,
                (reflected, transmitted, returned, hits),
            );
        }
        let mut index = [0u32; SKIP_BLOCK];
        for start in (0..n).step_by(SKIP_BLOCK) {
            let end = (start + SKIP_BLOCK).min(n);
            let block = &densities[start..end];
            // All cubes without planes (N = 0, no obstacle)? Empty smoke stops here.
            if self.is_clear(block) {
                continue;
            }
            let idx = &mut index[..block.len()];
            let (occupied, solid) = self.plane_counts::<SLOTS, true>(block, idx);
            let refl = &mut reflected[start..end];
            let trans = &mut transmitted[start..end];
            let sparse = (occupied as usize) * SPARSE_BLOCK_FRACTION < idx.len();
            update_plane(table, idx, sparse, refl, trans);
            if solid {
                record_hits(
                    depth,
                    block,
                    trans,
                    &returned[start..end],
                    &mut hits[start..end],
                );
            }
        }
    }

    /// True when no cube of the block holds a plane (N = 0 and no obstacle): a cheaper test
    /// than [`Self::plane_counts`], for empty smoke.
    #[inline]
    fn is_clear(&self, block: &[f32]) -> bool {
        match self.scale_f32 {
            Some(1.0) => block.iter().fold(true, |clear, &d| clear & (d < 1.0)),
            Some(s) => block.iter().fold(true, |clear, &d| clear & (d * s < 1.0)),
            None => block
                .iter()
                .fold(true, |clear, &d| clear & ((d as f64 * self.scale) < 1.0)),
        }
    }

    /// Table indices of a block (see [`plane_counts_f32`]): (cubes with N > 0 if `COUNT`, else
    /// a value that is 0 exactly when there are none; any obstacle).
    #[inline]
    fn plane_counts<const SLOTS: usize, const COUNT: bool>(
        &self,
        block: &[f32],
        idx: &mut [u32],
    ) -> (u32, bool) {
        let top = (SLOTS - 1) as f64;
        match self.scale_f32 {
            Some(1.0) => plane_counts_f32::<false, COUNT>(block, 1.0, top as f32, idx),
            Some(s) => plane_counts_f32::<true, COUNT>(block, s, top as f32, idx),
            None => plane_counts_f64::<COUNT>(block, self.scale, top, idx),
        }
    }

    /// All planes of a slab for one parallel chunk of columns (view along z) starting at
    /// column `start`. Per block of columns the plane counts of up to [`FUSED_PLANES`] planes
    /// are computed first; if none of them holds an obstacle, each column then takes those
    /// planes' updates one after the other in registers, in depth order (the same operations
    /// in the same order as plane by plane, so the same bits), else plane by plane.
    fn step_planes(&self, depth0: u32, planes: &[&[f32]], start: usize, columns: Columns<'_>) {
        match &self.table {
            PaddedTable::Small(t) => self.step_planes_with(t, depth0, planes, start, columns),
            PaddedTable::Large(t) => self.step_planes_with(t, depth0, planes, start, columns),
        }
    }

    fn step_planes_with<const SLOTS: usize>(
        &self,
        table: &[f64; SLOTS],
        depth0: u32,
        planes: &[&[f32]],
        start: usize,
        (reflected, transmitted, returned, hits): Columns<'_>,
    ) {
        let n = reflected.len();
        let (transmitted, returned, hits) = (&mut transmitted[..n], &returned[..n], &mut hits[..n]);
        if n < SHORT_RUN {
            for (p, plane) in planes.iter().enumerate() {
                let densities = &plane[start..start + n];
                let columns = (
                    &mut reflected[..],
                    &mut transmitted[..],
                    returned,
                    &mut hits[..],
                );
                step_scalar(self.scale, table, depth0 + p as u32, densities, columns);
            }
            return;
        }
        let mut index = [[0u32; SKIP_BLOCK]; FUSED_PLANES];
        for b0 in (0..n).step_by(SKIP_BLOCK) {
            let b1 = (b0 + SKIP_BLOCK).min(n);
            let len = b1 - b0;
            let refl = &mut reflected[b0..b1];
            let trans = &mut transmitted[b0..b1];
            // Skip the "clear" test while blocks are not clear (dense data).
            let mut try_clear = true;
            for (g, group) in planes.chunks(FUSED_PLANES).enumerate() {
                let mut active = [0usize; FUSED_PLANES];
                let mut n_active = 0;
                let mut solid = false;
                for (q, (plane, idx)) in group.iter().zip(index.iter_mut()).enumerate() {
                    let block = &plane[start + b0..start + b1];
                    if try_clear && self.is_clear(block) {
                        continue;
                    }
                    let (occupied, obstacle) =
                        self.plane_counts::<SLOTS, false>(block, &mut idx[..len]);
                    try_clear = occupied == 0 && !obstacle;
                    if !try_clear {
                        active[n_active] = q;
                        n_active += 1;
                        solid |= obstacle;
                    }
                }
                let active = &active[..n_active];
                if !solid {
                    update_fused(table, &index, active, refl, trans);
                    continue;
                }
                for &q in active {
                    update_plane(table, &index[q][..len], false, refl, trans);
                    let depth = depth0 + (g * FUSED_PLANES + q) as u32;
                    record_hits(
                        depth,
                        &group[q][start + b0..start + b1],
                        trans,
                        &returned[b0..b1],
                        &mut hits[b0..b1],
                    );
                }
            }
        }
    }
}

/// Planes whose updates a column takes in registers before its state goes back to memory.
const FUSED_PLANES: usize = 16;
/// Columns updated together in the fused loop: four SSE2 registers each of R and Iₜ, enough
/// independent chains to hide the multiply–subtract latency of one column.
const FUSED_LANES: usize = 8;

/// One plane's update of a block: Iᵣ = R(N)·Iₜ; ΣIᵣ += Iᵣ; Iₜ −= Iᵣ (branch-free, or with a
/// branch over N = 0 for sparse blocks; the same bits either way).
#[inline]
fn update_plane<const SLOTS: usize>(
    table: &[f64; SLOTS],
    idx: &[u32],
    sparse: bool,
    refl: &mut [f64],
    trans: &mut [f64],
) {
    if sparse {
        for ((r, t), &i) in refl.iter_mut().zip(trans.iter_mut()).zip(idx) {
            if i != 0 {
                let ir = table[i as usize & (SLOTS - 1)] * *t;
                *r += ir;
                *t -= ir;
            }
        }
    } else {
        for ((r, t), &i) in refl.iter_mut().zip(trans.iter_mut()).zip(idx) {
            let ir = table[i as usize & (SLOTS - 1)] * *t;
            *r += ir;
            *t -= ir;
        }
    }
}

/// The updates of the planes `active` (indices into `index`, in depth order) for every column
/// of the block, column state held in registers across the planes.
#[inline]
fn update_fused<const SLOTS: usize>(
    table: &[f64; SLOTS],
    index: &[[u32; SKIP_BLOCK]; FUSED_PLANES],
    active: &[usize],
    refl: &mut [f64],
    trans: &mut [f64],
) {
    if active.is_empty() {
        return;
    }
    let len = refl.len();
    let whole = len - len % FUSED_LANES;
    for c in (0..whole).step_by(FUSED_LANES) {
        // The slices are exactly FUSED_LANES long, so the conversions cannot fail (the default
        // is never taken; it only avoids a panic path in the hot loop).
        let mut r: [f64; FUSED_LANES] = refl[c..c + FUSED_LANES].try_into().unwrap_or_default();
        let mut t: [f64; FUSED_LANES] = trans[c..c + FUSED_LANES].try_into().unwrap_or_default();
        for &q in active {
            let lanes = &index[q & (FUSED_PLANES - 1)];
            let i: [u32; FUSED_LANES] = lanes[c..c + FUSED_LANES].try_into().unwrap_or_default();
            for l in 0..FUSED_LANES {
                let ir = table[i[l] as usize & (SLOTS - 1)] * t[l];
                r[l] += ir;
                t[l] -= ir;
            }
        }
        refl[c..c + FUSED_LANES].copy_from_slice(&r);
        trans[c..c + FUSED_LANES].copy_from_slice(&t);
    }
    for &q in active {
        update_plane(
            table,
            &index[q][whole..len],
            false,
            &mut refl[whole..],
            &mut trans[whole..],
        );
    }
}

/// 2²³: adding it to an f32 in [0, 2²³) leaves the nearest integer in the mantissa.
const ROUND_F32: f32 = 8_388_608.0;
/// 2⁵²: the same for f64.
const ROUND_F64: f64 = 4_503_599_627_370_496.0;

/// N = ⌊D·s⌋ clamped to [0, top] (NaN → 0), with obstacle voxels (+∞) given N = 0, for s a
/// power of two (exact in f32). Returns (cubes with N > 0, any obstacle).
#[inline]
fn plane_counts_f32<const SCALED: bool, const COUNT: bool>(
    block: &[f32],
    scale: f32,
    top: f32,
    idx: &mut [u32],
) -> (u32, bool) {
    let mut occupied = 0u32;
    let mut solid = false;
    for (o, &d) in idx.iter_mut().zip(block) {
        let x = if SCALED { d * scale } else { d };
        let x = if x > 0.0 { x } else { 0.0 };
        let x = if x < top { x } else { top };
        // ⌊x⌋ for 0 ≤ x < 2²³ without a saturating cast (which SSE2 cannot vectorise): x + 2²³
        // rounds x to the nearest integer in the low mantissa bits; one less if that rounded up.
        let y = x + ROUND_F32;
        let rounded_up = (y - ROUND_F32 > x) as u32;
        let obstacle = d == f32::INFINITY;
        let i = y.to_bits().wrapping_sub(ROUND_F32.to_bits()) - rounded_up;
        let i = if obstacle { 0 } else { i };
        *o = i;
        if COUNT {
            occupied += (i != 0) as u32;
        } else {
            occupied |= i;
        }
        solid |= obstacle;
    }
    (occupied, solid)
}

/// [`plane_counts_f32`] for any s/a: the product in f64, as in `CubeOptics::plane_count`.
#[inline]
fn plane_counts_f64<const COUNT: bool>(
    block: &[f32],
    scale: f64,
    top: f64,
    idx: &mut [u32],
) -> (u32, bool) {
    let mut occupied = 0u32;
    let mut solid = false;
    for (o, &d) in idx.iter_mut().zip(block) {
        let x = d as f64 * scale;
        let x = if x > 0.0 { x } else { 0.0 };
        let x = if x < top { x } else { top };
        // ⌊x⌋ as in plane_counts_f32, with 2⁵² (0 ≤ x < 2⁵²).
        let y = x + ROUND_F64;
        let rounded_up = (y - ROUND_F64 > x) as u32;
        let obstacle = d == f32::INFINITY;
        let i = (y.to_bits().wrapping_sub(ROUND_F64.to_bits()) as u32) - rounded_up;
        let i = if obstacle { 0 } else { i };
        *o = i;
        if COUNT {
            occupied += (i != 0) as u32;
        } else {
            occupied |= i;
        }
        solid |= obstacle;
    }
    (occupied, solid)
}

/// The first obstacle voxel of each column: remember Iₜ in front of it and stop the column.
#[inline]
fn record_hits(
    depth: u32,
    densities: &[f32],
    transmitted: &mut [f64],
    returned: &[f64],
    hits: &mut [Hit],
) {
    for (((&d, t), &b), hit) in densities
        .iter()
        .zip(transmitted.iter_mut())
        .zip(returned)
        .zip(hits)
    {
        if d == f32::INFINITY && hit.depth == NO_SURFACE {
            *hit = Hit {
                depth,
                transmitted: *t,
                returned: b,
            };
            *t = 0.0;
        }
    }
}

/// The kernel's scalar loop for short runs (same arithmetic, one column at a time).
#[inline]
fn step_scalar<const SLOTS: usize>(
    scale: f64,
    table: &[f64; SLOTS],
    depth: u32,
    densities: &[f32],
    (reflected, transmitted, returned, hits): Columns<'_>,
) {
    let top = (SLOTS - 1) as f64;
    for ((((&d, r), t), &b), hit) in densities
        .iter()
        .zip(reflected.iter_mut())
        .zip(transmitted.iter_mut())
        .zip(returned)
        .zip(hits.iter_mut())
    {
        let x = d as f64 * scale;
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must skip too, like N = 0
        if !(x >= 1.0) {
            continue; // N = 0: R = 0, nothing changes
        }
        if d == f32::INFINITY {
            if hit.depth == NO_SURFACE {
                *hit = Hit {
                    depth,
                    transmitted: *t,
                    returned: b,
                };
                *t = 0.0;
            }
            continue;
        }
        let i = if x < top { x as usize } else { SLOTS - 1 };
        let ir = table[i & (SLOTS - 1)] * *t;
        *r += ir;
        *t -= ir;
    }
}

#[inline]
fn step_columns_general<const A3: bool>(
    optics: &CubeOptics,
    depth: u32,
    densities: &[f32],
    reflected: &mut [f64],
    transmitted: &mut [f64],
    returned: &mut [f64],
    hits: &mut [Hit],
) {
    let n = densities.len();
    let (reflected, transmitted, returned, hits) = (
        &mut reflected[..n],
        &mut transmitted[..n],
        &mut returned[..n],
        &mut hits[..n],
    );
    for c in 0..n {
        let d = densities[c];
        if d == f32::INFINITY {
            if hits[c].depth == NO_SURFACE {
                hits[c] = Hit {
                    depth,
                    transmitted: transmitted[c],
                    returned: returned[c],
                };
                transmitted[c] = 0.0;
            }
            continue;
        }
        if optics.is_clear(d) {
            continue;
        }
        let ir = optics.reflectance(d) * transmitted[c];
        if A3 {
            reflected[c] += ir * returned[c];
            returned[c] *= optics.back_transmittance(d);
        } else {
            reflected[c] += ir;
        }
        transmitted[c] -= ir;
    }
}

/// Render any plane source, reading one slab of planes at a time into a reused buffer.
/// `progress(planes_done, planes_total)` is called after every slab.
pub fn render_source(
    source: &mut dyn PlaneSource,
    options: &RenderOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Rendering, VolumeError> {
    let dims = source.dims();
    let mut renderer = Renderer::new(dims, *options)?;
    let slab = options.slab_planes.max(1);
    let plen = dims.plane_len();
    let mut buffer = vec![0.0f32; plen * slab];
    let order: Vec<usize> = renderer.plane_order().collect();
    for ks in order.chunks(slab) {
        for (p, &k) in ks.iter().enumerate() {
            source.read_plane(k, &mut buffer[p * plen..(p + 1) * plen])?;
        }
        let planes: Vec<&[f32]> = buffer.chunks_exact(plen).take(ks.len()).collect();
        renderer.push_planes(&planes);
        progress(renderer.planes_done(), dims.nz);
    }
    Ok(renderer.finish())
}

/// Render an in-memory volume without copying it.
pub fn render_volume(volume: &Volume, options: &RenderOptions) -> Result<Rendering, VolumeError> {
    let mut renderer = Renderer::new(volume.dims(), *options)?;
    let order: Vec<usize> = renderer.plane_order().collect();
    for ks in order.chunks(options.slab_planes.max(1)) {
        let planes: Vec<&[f32]> = ks.iter().map(|&k| volume.plane(k)).collect();
        renderer.push_planes(&planes);
    }
    Ok(renderer.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::column_serial;

    fn volume(dims: Dims, f: impl Fn(usize, usize, usize) -> f32) -> Volume {
        let data = (0..dims.len())
            .map(|n| f(n % dims.nx, n / dims.nx % dims.ny, n / (dims.nx * dims.ny)))
            .collect();
        Volume::new(dims, data).unwrap()
    }

    fn test_volume() -> Volume {
        let dims = Dims::new(7, 5, 40).unwrap();
        volume(dims, |i, j, k| {
            if k > 30 && i > 2 {
                f32::INFINITY
            } else {
                ((i * 7 + j * 13 + k * 5) % 23) as f32 * 0.7
            }
        })
    }

    #[test]
    fn equals_serial_loop_bit_for_bit_at_any_slab_and_thread_setting() {
        let v = test_volume();
        let d = v.dims();
        for a3 in [false, true] {
            let readings = ReportReadings {
                return_attenuation: a3,
                ..Default::default()
            };
            let optics = CubeOptics::new(&readings);
            let reference = render_volume(
                &v,
                &RenderOptions {
                    readings,
                    slab_planes: 1,
                    parallel: false,
                    ..Default::default()
                },
            )
            .unwrap();
            for (slab, parallel) in [(3, true), (16, false), (100, true)] {
                let r = render_volume(
                    &v,
                    &RenderOptions {
                        readings,
                        slab_planes: slab,
                        parallel,
                        ..Default::default()
                    },
                )
                .unwrap();
                assert_eq!(r, reference);
            }
            for i in 0..d.nx {
                for j in 0..d.ny {
                    let col: Vec<f32> = (0..d.nz).map(|k| v.get(i, j, k)).collect();
                    let s = column_serial(&optics, a3, &col);
                    let idx = i * d.ny + j;
                    assert_eq!(reference.particles[idx], 255.0 * s.segment.reflected);
                    assert_eq!(reference.surface[idx], s.hit.unwrap_or(NO_SURFACE));
                }
            }
        }
    }

    #[test]
    fn every_axis_matches_explicit_columns() {
        let v = test_volume();
        let d = v.dims();
        let optics = CubeOptics::new(&ReportReadings::default());
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            for reversed in [false, true] {
                let opts = RenderOptions {
                    view: ViewAxis { axis, reversed },
                    ..Default::default()
                };
                let r = render_volume(&v, &opts).unwrap();
                let streamed = render_source(&mut v.planes(), &opts, &mut |_, _| {}).unwrap();
                assert_eq!(r, streamed);
                for u in 0..r.rows {
                    for w in 0..r.cols {
                        let uu = if reversed { r.rows - 1 - u } else { u };
                        let col: Vec<f32> = (0..r.depth)
                            .map(|s| {
                                let s = if reversed { r.depth - 1 - s } else { s };
                                match axis {
                                    Axis::Z => v.get(uu, w, s),
                                    Axis::X => v.get(s, uu, w),
                                    Axis::Y => v.get(w, s, uu),
                                }
                            })
                            .collect();
                        let s = column_serial(&optics, false, &col);
                        let idx = u * r.cols + w;
                        assert_eq!(
                            r.particles[idx],
                            255.0 * s.segment.reflected,
                            "{axis:?} {reversed}"
                        );
                        assert_eq!(r.surface[idx], s.hit.unwrap_or(NO_SURFACE));
                    }
                }
                let _ = d;
            }
        }
    }

    /// Densities that exercise every branch of the fast kernel: empty runs (skipped blocks),
    /// sparse and dense blocks, fractional and huge values, NaN, negatives, ±∞.
    fn awkward_planes(dims: Dims) -> Vec<Vec<f32>> {
        (0..dims.nz)
            .map(|k| {
                (0..dims.plane_len())
                    .map(|n| {
                        let h = ((n + k * 7919) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
                        let empty_run = (n / 300 + k) % 3 == 0;
                        // Obstacles in some blocks only, so most blocks take the fused update.
                        let solid_run = (n / 520 + k / 3) % 4 == 1;
                        match h % 97 {
                            _ if empty_run && !h.is_multiple_of(13) => 0.3,
                            0 if solid_run => f32::INFINITY,
                            0 => 2.5,
                            1 => f32::NAN,
                            2 => -5.0,
                            3 => f32::NEG_INFINITY,
                            4 => 1e30,
                            5 => 70_000.5,
                            6..=40 => 0.0,
                            v => (h % 4001) as f32 * 0.125 + v as f32 * 1e-3,
                        }
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn fast_kernel_equals_general_path_and_serial_loop_bit_for_bit() {
        // 2665 columns: several parallel chunks, full and partial blocks, a lane tail.
        let dims = Dims::new(65, 41, 23).unwrap();
        let planes = awkward_planes(dims);
        let cases = [
            ReportReadings::default(), // s/a = 1: the f32 plane counts
            ReportReadings {
                density_scale: 0.5, // a power of two: f32
                ..Default::default()
            },
            ReportReadings {
                density_scale: 3.7, // any other: f64
                approx: 1.3,
                ..Default::default()
            },
            ReportReadings {
                alpha: 0.001, // table longer than 4096: the large padding
                ..Default::default()
            },
        ];
        for readings in cases {
            let optics = CubeOptics::new(&readings);
            assert!(FloorKernel::new(&optics).is_some());
            let render = |fast: bool, parallel: bool, slab: usize| {
                let options = RenderOptions {
                    readings,
                    parallel,
                    slab_planes: slab,
                    ..Default::default()
                };
                let mut r = Renderer::new(dims, options).unwrap();
                if !fast {
                    r.floor = None;
                }
                for slab in planes.chunks(slab) {
                    let refs: Vec<&[f32]> = slab.iter().map(|p| p.as_slice()).collect();
                    r.push_planes(&refs);
                }
                r.finish()
            };
            let reference = render(false, false, 1);
            for (parallel, slab) in [(false, 1), (true, 16), (true, 5), (false, 23)] {
                assert_eq!(render(true, parallel, slab), reference, "{readings:?}");
            }
            for i in 0..dims.nx {
                for j in 0..dims.ny {
                    let n = i + j * dims.nx;
                    let col: Vec<f32> = planes.iter().map(|p| p[n]).collect();
                    let s = column_serial(&optics, false, &col);
                    let idx = i * dims.ny + j;
                    assert_eq!(reference.particles[idx], 255.0 * s.segment.reflected);
                    assert_eq!(reference.surface[idx], s.hit.unwrap_or(NO_SURFACE));
                }
            }
        }
    }

    /// A source that makes planes on the fly: the volume never exists in memory.
    struct Generated {
        dims: Dims,
        largest_request: usize,
    }

    impl PlaneSource for Generated {
        fn dims(&self) -> Dims {
            self.dims
        }
        fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), VolumeError> {
            self.largest_request = self.largest_request.max(out.len());
            for (n, d) in out.iter_mut().enumerate() {
                *d = if n == 0 && k == self.dims.nz - 1 {
                    f32::INFINITY
                } else {
                    1.0
                };
            }
            Ok(())
        }
    }

    #[test]
    fn tall_volume_streams_in_plane_sized_pieces() {
        // 3×2×200000: 1.2 M voxels handed over one plane (6 values) at a time.
        let mut src = Generated {
            dims: Dims::new(3, 2, 200_000).unwrap(),
            largest_request: 0,
        };
        let mut calls = 0;
        let r = render_source(&mut src, &RenderOptions::default(), &mut |_, _| calls += 1).unwrap();
        assert_eq!(src.largest_request, 6);
        assert_eq!(calls, 200_000usize.div_ceil(DEFAULT_SLAB_PLANES));
        // 200000 one-plane cubes reflect 1 − 0.995^200000 = 1 − 10⁻⁴³⁵ of the light: white.
        assert!((r.particles[1] - 255.0).abs() < 1e-9);
        assert_eq!(r.surface[0], 199_999);
        assert_eq!(r.surface[1], NO_SURFACE);
    }

    #[test]
    fn obstacle_at_depth_k_with_particles_in_front() {
        // A flat wall at k = 5 behind 5 one-plane cubes: inside (i, j ≥ 3) the wall is seen at peak
        // gain 1 through Iₜ = 0.995⁵: 255·(R + 0.995⁵) with R = 1 − 0.995⁵ → exactly 255.
        let dims = Dims::new(8, 8, 9).unwrap();
        let v = volume(dims, |_, _, k| if k >= 5 { f32::INFINITY } else { 1.0 });
        let r = render_volume(&v, &RenderOptions::default()).unwrap();
        let t5 = 0.995f64.powi(5);
        for u in 0..8 {
            for w in 0..8 {
                let idx = u * 8 + w;
                assert_eq!(r.surface[idx], 5);
                let expect_particles = 255.0 * (1.0 - t5);
                assert!((r.particles[idx] - expect_particles).abs() < 1e-10);
                let gain = if u >= 3 && w >= 3 { 1.0 } else { 0.0 };
                assert!((r.intensity[idx] - expect_particles - 255.0 * gain * t5).abs() < 1e-10);
            }
        }
    }
}
