//! The streamed front-to-back renderer (report Ch. 3.2 and Ch. 4, last paragraph).
//!
//! Planes are consumed in viewing order; each column (display unit) keeps its running sum of
//! reflections R, its transmitted light T and (option A3) its back-transmittance B. When a column
//! meets its first obstacle voxel (+∞) at depth S, the light reaching it (Iₜ,S−1) is remembered and
//! the column stops. After the last plane the obstacle surface S is shaded row by row with
//! [`ObstacleShader`] (five rows held, as in the report) and the display intensity is
//! I·(R + G·Iₜ,S−1·B) (A12).
//!
//! Memory: the column state (≈ 40 bytes per display unit) plus the planes of one slab. Along ±z
//! the display is nx × ny, so nothing grows with the number of planes; along ±x (ny × nz) and ±y
//! (nz × nx) the display, and with it the column state, grows linearly with nz.
//!
//! ## Depth bricks
//! Every column is cut into the runs of the fixed 64-cube bricks of [`crate::bricks`] along its
//! depth axis (fixed in the lattice: looking along −z the first run is the far, possibly partial
//! brick). Each run starts from the identity (ΣIᵣ = 0, Iₜ = 1, B = 1) and takes the kernel's
//! loop; the runs are folded by the binary-counter tree. A column of at most 64 cubes is one
//! run and equals [`column_serial`] bit for bit; deeper columns equal the serial loop per run
//! folded by the tree (they differ from one serial loop over the whole column by rounding only).
//!
//! Threads: the columns of a slab are split into chunks that run in parallel with rayon, and
//! nothing depends on where slabs start, so results depend neither on the number of threads nor
//! on `slab_planes`. Along z whole brick ranges can also be rendered apart and composed
//! ([`slab`]: one range per core for a raw file in [`render_source`], or per MPI rank).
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

mod frame;
mod kernel;
pub mod slab;

use frame::natural_to_display_from;
pub use frame::{Axis, ViewAxis, display_shape};

use crate::bricks::{BRICK_EDGE, TreeFold, brick_of, depth_runs};
use crate::error::VolumeError;
use crate::model::{ObstacleLight, ReportReadings};
use crate::obstacle::NO_SURFACE;
use crate::obstacle::ObstacleShader;
use crate::particles::{ColumnSegment, CubeOptics, SlabColumn};
use formats::source::{Dims, PlaneSource, Volume};
use kernel::{ColumnState, FloorKernel, Hit, NO_HIT, step_columns};
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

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

/// One parallel work item: a chunk of consecutive columns' state.
struct ColumnChunk<'a> {
    /// Chunk number (the first column is `index · chunk`).
    index: usize,
    /// The chunk's columns.
    columns: ColumnState<'a>,
}

/// Run `work` on every chunk of `chunk` columns of the column state (reflected, transmitted,
/// returned, hits), on all cores when `parallel`. Each column belongs to exactly one call, so the
/// result does not depend on `parallel` or on the scheduling.
fn for_each_column_chunk<W>(
    parallel: bool,
    chunk: usize,
    (refl, trans, back, hits): (&mut [f64], &mut [f64], &mut [f64], &mut [Hit]),
    work: W,
) where
    W: Fn(ColumnChunk<'_>) + Sync + Send,
{
    let item = |(index, (((reflected, transmitted), returned), hits))| ColumnChunk {
        index,
        columns: ColumnState {
            reflected,
            transmitted,
            returned,
            hits,
        },
    };
    if parallel {
        refl.par_chunks_mut(chunk)
            .zip(trans.par_chunks_mut(chunk))
            .zip(back.par_chunks_mut(chunk))
            .zip(hits.par_chunks_mut(chunk))
            .enumerate()
            .map(item)
            .for_each(work);
    } else {
        refl.chunks_mut(chunk)
            .zip(trans.chunks_mut(chunk))
            .zip(back.chunks_mut(chunk))
            .zip(hits.chunks_mut(chunk))
            .enumerate()
            .map(item)
            .for_each(work);
    }
}

/// [`for_each_column_chunk`] over chunks of [`CHUNK_COLUMNS`] columns, each with its
/// [`ChunkedFold`] slots (`chunk_len` entries per chunk).
fn for_each_chunk_with_slots<W>(
    parallel: bool,
    (refl, trans, back, hits): (&mut [f64], &mut [f64], &mut [f64], &mut [Hit]),
    slots: &mut [SlabColumn],
    chunk_len: usize,
    work: W,
) where
    W: Fn(usize, ColumnState<'_>, &mut [SlabColumn]) + Sync + Send,
{
    type Parts<'a> = (
        (
            ((&'a mut [f64], &'a mut [f64]), &'a mut [f64]),
            &'a mut [Hit],
        ),
        &'a mut [SlabColumn],
    );
    let item =
        |(index, ((((reflected, transmitted), returned), hits), slots)): (usize, Parts<'_>)| {
            let columns = ColumnState {
                reflected,
                transmitted,
                returned,
                hits,
            };
            work(index, columns, slots)
        };
    let c = CHUNK_COLUMNS;
    if parallel {
        refl.par_chunks_mut(c)
            .zip(trans.par_chunks_mut(c))
            .zip(back.par_chunks_mut(c))
            .zip(hits.par_chunks_mut(c))
            .zip(slots.par_chunks_mut(chunk_len))
            .enumerate()
            .for_each(item);
    } else {
        refl.chunks_mut(c)
            .zip(trans.chunks_mut(c))
            .zip(back.chunks_mut(c))
            .zip(hits.chunks_mut(c))
            .zip(slots.chunks_mut(chunk_len))
            .enumerate()
            .for_each(item);
    }
}

/// Incremental renderer: push planes in [`Renderer::plane_order`], then [`Renderer::finish`].
///
/// Every column is cut into the runs of the fixed depth bricks ([`crate::bricks`]): each run is
/// computed by the kernel from the identity state and the runs are folded by the binary-counter
/// tree, so the result depends neither on `slab_planes` nor on threads.
pub struct Renderer {
    dims: Dims,
    options: RenderOptions,
    optics: CubeOptics,
    /// The fast kernel when the readings allow it (floor, saturating table).
    floor: Option<FloorKernel>,
    /// Column state in "natural" layout (see [`frame::natural_to_display_from`]): along z the current
    /// run's state; along x and y the finished columns (see [`run_column`]).
    reflected: Vec<f64>,
    transmitted: Vec<f64>,
    returned: Vec<f64>,
    hits: Vec<Hit>,
    /// Planes pushed so far.
    planes_done: usize,
    /// The view steps (0 = nearest the eye) this renderer covers: the whole depth, or for a view
    /// along z a range of whole runs ([`slab::render_brick_range`]).
    steps: Range<usize>,
    /// Along z: the finished runs, folded so far (chunk by chunk, next to the column state).
    fold: ChunkedFold,
    /// Along z: planes of the current run pushed so far.
    run_planes: usize,
    /// The fast kernel met a NaN or negative density (see [`Renderer::checks_densities`]).
    invalid_density: bool,
}

/// The streaming binary-counter fold ([`crate::bricks::TreeFold`]) of whole arrays of columns
/// (a view along z; along y the columns of one plane), kept chunk by chunk ([`CHUNK_COLUMNS`]
/// columns) so that a run's end is folded in the same parallel task that computed the run's
/// last planes, while the chunk's state is in cache (a separate pass over whole-plane arrays
/// cost about a third of the kernel's time at 512³).
///
/// Every column takes the same tree, so the slots' levels are shared. After k runs the stack
/// holds popcount(k) slots, so ⌊log₂(R + 1)⌋ slots per column suffice for R runs. Chunk c's slot
/// s of column x is `data[(c·slots + s)·CHUNK_COLUMNS + x]`.
#[derive(Debug)]
struct ChunkedFold {
    /// Level of every stack slot, bottom first.
    levels: Vec<u32>,
    /// Slots per chunk.
    slots: usize,
    /// Columns.
    columns: usize,
    /// The slots (see the type's docs); allocated at the first run's end.
    data: Vec<SlabColumn>,
}

/// How one run's end changes the stack: the run, combined with the top `merged` slots, goes to
/// slot `target` (= stack size − `merged`).
#[derive(Debug, Clone, Copy)]
struct FoldStep {
    target: usize,
    merged: usize,
}

impl ChunkedFold {
    /// The fold of `columns` columns over `runs` runs.
    fn new(columns: usize, runs: usize) -> Self {
        let slots = (usize::BITS - (runs + 1).leading_zeros())
            .saturating_sub(1)
            .max(1) as usize;
        Self {
            levels: Vec::new(),
            slots,
            columns,
            data: Vec::new(),
        }
    }

    /// The same fold, emptied, for `columns` columns: the slots' storage is kept (a slot is
    /// always written before it is read, so what it held does not matter).
    fn restart(&mut self, columns: usize) {
        self.levels.clear();
        self.columns = columns;
        if self.data.len() < self.chunks() * self.chunk_len() {
            self.data = Vec::new();
        }
    }

    /// Allocate the slots (identities) if not yet done.
    fn ensure_storage(&mut self) {
        if self.data.is_empty() {
            self.data = vec![SlabColumn::IDENTITY; self.chunks() * self.chunk_len()];
        }
    }

    /// Chunk `c`'s slots, `slots · CHUNK_COLUMNS` long.
    fn chunk_len(&self) -> usize {
        self.slots * CHUNK_COLUMNS
    }

    /// The next run's step of the binary counter (and the storage for it).
    fn next_step(&mut self) -> FoldStep {
        let mut merged = 0;
        while merged < self.levels.len()
            && self.levels[self.levels.len() - 1 - merged] == merged as u32
        {
            merged += 1;
        }
        let target = self.levels.len() - merged;
        if target >= self.slots {
            // More runs than the renderer was made for: regrow (keeps the slots' contents).
            let old = std::mem::take(&mut self.data);
            let old_len = self.chunk_len();
            self.slots = target + 1;
            self.data = vec![SlabColumn::IDENTITY; self.chunks() * self.chunk_len()];
            for (new, old) in self
                .data
                .chunks_mut(self.slots * CHUNK_COLUMNS)
                .zip(old.chunks(old_len))
            {
                new[..old.len()].copy_from_slice(old);
            }
        }
        self.ensure_storage();
        self.levels.truncate(target);
        self.levels.push(merged as u32);
        FoldStep { target, merged }
    }

    /// Number of chunks.
    fn chunks(&self) -> usize {
        self.columns.div_ceil(CHUNK_COLUMNS)
    }

    /// Fold column `x`'s run `run` into one chunk's slots by `step` (top slots first: the same
    /// order of [`SlabColumn::then`] as [`crate::bricks::TreeFold::push`]).
    #[inline]
    fn fold_column(slots: &mut [SlabColumn], step: FoldStep, x: usize, run: SlabColumn) {
        let mut value = run;
        for s in (step.target..step.target + step.merged).rev() {
            value = slots[s * CHUNK_COLUMNS + x].then(value);
        }
        slots[step.target * CHUNK_COLUMNS + x] = value;
    }

    /// The folded columns (identities when no run was pushed), as
    /// [`crate::bricks::TreeFold::finish`].
    fn finish(&self, parallel: bool) -> Vec<SlabColumn> {
        let n = self.columns;
        let depth = self.levels.len();
        if depth == 0 {
            return vec![SlabColumn::IDENTITY; n];
        }
        let mut out = vec![SlabColumn::IDENTITY; n];
        let chunk_len = self.chunk_len();
        let finish_chunk = |(out, slots): (&mut [SlabColumn], &[SlabColumn])| {
            for (x, o) in out.iter_mut().enumerate() {
                let mut acc = slots[(depth - 1) * CHUNK_COLUMNS + x];
                for s in (0..depth - 1).rev() {
                    acc = slots[s * CHUNK_COLUMNS + x].then(acc);
                }
                *o = acc;
            }
        };
        if parallel {
            out.par_chunks_mut(CHUNK_COLUMNS)
                .zip(self.data.par_chunks(chunk_len))
                .for_each(finish_chunk);
        } else {
            out.chunks_mut(CHUNK_COLUMNS)
                .zip(self.data.chunks(chunk_len))
                .for_each(finish_chunk);
        }
        out
    }
}

/// Runs (depth bricks) of a view along z that the view steps `steps` cover (1 for other views).
fn runs_within(dims: Dims, view: ViewAxis, steps: &Range<usize>) -> usize {
    if view.axis != Axis::Z {
        return 1;
    }
    let mut runs = 0;
    let mut step = steps.start;
    while step < steps.end {
        step = run_end_step(step, dims.nz, view.reversed);
        runs += 1;
    }
    runs
}

/// Turn a chunk's current run into [`SlabColumn`]s, fold them into its slots and reset the
/// run to the identity.
fn end_chunk_run(columns: &mut ColumnState<'_>, slots: &mut [SlabColumn], step: FoldStep) {
    for x in 0..columns.reflected.len() {
        let run = run_column(
            columns.reflected[x],
            columns.transmitted[x],
            columns.returned[x],
            columns.hits[x],
        );
        ChunkedFold::fold_column(slots, step, x, run);
        columns.reflected[x] = 0.0;
        columns.transmitted[x] = 1.0;
        columns.returned[x] = 1.0;
        columns.hits[x] = NO_HIT;
    }
}

/// A column's state as a [`SlabColumn`]: stopped at an obstacle, the segment is ΣIᵣ with the
/// Iₜ and B that reached the obstacle; otherwise (ΣIᵣ, Iₜ, B).
#[inline]
fn run_column(reflected: f64, transmitted: f64, returned: f64, hit: Hit) -> SlabColumn {
    if hit.depth == NO_SURFACE {
        SlabColumn {
            segment: ColumnSegment {
                reflected,
                transmitted,
                returned,
            },
            hit: None,
        }
    } else {
        SlabColumn {
            segment: ColumnSegment {
                reflected,
                transmitted: hit.transmitted,
                returned: hit.returned,
            },
            hit: Some(hit.depth),
        }
    }
}

/// The inverse of [`run_column`]: (ΣIᵣ, Iₜ, B, hit) to store for a finished column.
#[inline]
fn column_state(c: SlabColumn) -> (f64, f64, f64, Hit) {
    let s = c.segment;
    match c.hit {
        None => (s.reflected, s.transmitted, s.returned, NO_HIT),
        Some(depth) => (
            s.reflected,
            0.0,
            s.returned,
            Hit {
                depth,
                transmitted: s.transmitted,
                returned: s.returned,
            },
        ),
    }
}

/// The view step one past the end of the run holding `step` along an axis of `extent` cubes.
fn run_end_step(step: usize, extent: usize, reversed: bool) -> usize {
    if reversed {
        extent - brick_of(extent - 1 - step) * BRICK_EDGE
    } else {
        ((brick_of(step) + 1) * BRICK_EDGE).min(extent)
    }
}

/// Fold one column's cubes (view order, step 0 first, `step0` the absolute step of the first)
/// run by run with the kernel and the tree: the x view's columns.
fn fold_single_column(
    optics: &CubeOptics,
    floor: Option<&FloorKernel>,
    return_attenuation: bool,
    extent: usize,
    reversed: bool,
    density: impl Fn(usize) -> f32,
) -> SlabColumn {
    let mut tree = TreeFold::new();
    for run in depth_runs(extent, reversed) {
        let (mut r, mut t, mut b, mut h) = ([0.0], [1.0], [1.0], [NO_HIT]);
        let mut columns = ColumnState {
            reflected: &mut r,
            transmitted: &mut t,
            returned: &mut b,
            hits: &mut h,
        };
        for step in run {
            let d = [density(step)];
            if return_attenuation {
                step_columns::<true>(optics, floor, step as u32, &d, &mut columns);
            } else {
                step_columns::<false>(optics, floor, step as u32, &d, &mut columns);
            }
        }
        tree.push(run_column(r[0], t[0], b[0], h[0]));
    }
    tree.finish()
}

impl Renderer {
    /// A renderer for a volume of `dims`.
    pub fn new(dims: Dims, options: RenderOptions) -> Result<Self, VolumeError> {
        let (_, _, depth) = display_shape(dims, options.view);
        Self::for_steps(dims, options, 0..depth)
    }

    /// Push every plane of `source` (whose dimensions are the renderer's) in viewing order, one
    /// slab of planes at a time through one reused buffer; `progress(planes_done,
    /// planes_total)` after every slab.
    pub fn push_source(
        &mut self,
        source: &mut dyn PlaneSource,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<(), VolumeError> {
        let dims = source.dims();
        let slab = self.options.slab_planes.max(1);
        let plen = dims.plane_len();
        let mut buffer = formats::aligned::AlignedBuffer::<f32>::zeroed(plen * slab);
        let order: Vec<usize> = self.plane_order().collect();
        for ks in order.chunks(slab) {
            for (p, &k) in ks.iter().enumerate() {
                source.read_plane(k, &mut buffer[p * plen..(p + 1) * plen])?;
            }
            let planes: Vec<&[f32]> = buffer.chunks_exact(plen).take(ks.len()).collect();
            self.push_planes(&planes);
            progress(self.planes_done(), dims.nz);
        }
        Ok(())
    }

    /// A renderer for the view steps `steps` only (whole runs; views along z).
    fn for_steps(
        dims: Dims,
        options: RenderOptions,
        steps: Range<usize>,
    ) -> Result<Self, VolumeError> {
        options.readings.validate()?;
        let optics = CubeOptics::new(&options.readings);
        let floor = FloorKernel::new(&optics);
        Ok(Self::with_optics(dims, options, steps, optics, floor))
    }

    /// [`Renderer::for_steps`] with the readings' tables already built (validated readings).
    fn with_optics(
        dims: Dims,
        options: RenderOptions,
        steps: Range<usize>,
        optics: CubeOptics,
        floor: Option<FloorKernel>,
    ) -> Self {
        let (rows, cols, _) = display_shape(dims, options.view);
        let columns = rows * cols;
        let runs = runs_within(dims, options.view, &steps);
        Self {
            dims,
            floor,
            optics,
            options,
            reflected: vec![0.0; columns],
            transmitted: vec![1.0; columns],
            returned: vec![1.0; columns],
            hits: vec![NO_HIT; columns],
            planes_done: 0,
            steps,
            fold: ChunkedFold::new(columns, runs),
            run_planes: 0,
            invalid_density: false,
        }
    }

    /// The readings' tables (for renderers of parts of the same view).
    fn optics(&self) -> (CubeOptics, Option<FloorKernel>) {
        (self.optics.clone(), self.floor.clone())
    }

    /// True when every plane pushed is checked for NaN and negative densities by the kernel's own
    /// pass (the fast kernel along z), so that a reader may skip its separate check and ask
    /// [`Renderer::saw_invalid_density`] instead.
    fn checks_densities(&self) -> bool {
        self.options.view.axis == Axis::Z
            && self.floor.is_some()
            && !self.options.readings.return_attenuation
    }

    /// A plane pushed so far held a NaN or negative density (meaningful when
    /// [`Renderer::checks_densities`]; the picture is then meaningless).
    fn saw_invalid_density(&self) -> bool {
        self.invalid_density
    }

    /// The order in which planes k must be pushed.
    pub fn plane_order(&self) -> Box<dyn Iterator<Item = usize>> {
        let nz = self.dims.nz;
        if self.options.view.axis == Axis::Z {
            let steps = self.steps.clone();
            if self.options.view.reversed {
                Box::new(steps.map(move |s| nz - 1 - s))
            } else {
                Box::new(steps)
            }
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
                let nz = self.dims.nz;
                let reversed = self.options.view.reversed;
                let mut rest = planes;
                while !rest.is_empty() {
                    let step = self.steps.start + self.planes_done;
                    let run_end = run_end_step(step, nz, reversed);
                    let n = (run_end - step).min(rest.len());
                    let (now, later) = rest.split_at(n);
                    let end_of_run = step + n == run_end;
                    if self.options.readings.return_attenuation {
                        self.push_z::<true>(now, end_of_run)
                    } else {
                        self.push_z::<false>(now, end_of_run)
                    }
                    self.planes_done += n;
                    self.run_planes = if end_of_run { 0 } else { self.run_planes + n };
                    rest = later;
                }
            }
            Axis::X => {
                for plane in planes {
                    self.push_x(plane);
                    self.planes_done += 1;
                }
            }
            Axis::Y => {
                for plane in planes {
                    self.push_y(plane);
                    self.planes_done += 1;
                }
            }
        }
    }

    /// Along z: fold the current run of every column into the tree and restart from identity
    /// (a run cut short; a whole run is folded by [`Renderer::push_z`] itself).
    fn end_run(&mut self) {
        self.fold.ensure_storage();
        let step = self.fold.next_step();
        let chunk_len = self.fold.chunk_len();
        for_each_chunk_with_slots(
            self.options.parallel,
            (
                &mut self.reflected,
                &mut self.transmitted,
                &mut self.returned,
                &mut self.hits,
            ),
            &mut self.fold.data,
            chunk_len,
            |_, mut columns, slots| end_chunk_run(&mut columns, slots, step),
        );
        self.run_planes = 0;
    }

    /// View along z: every plane gives each column one cube. `RETURN_ATTENUATION` is A3. When
    /// `end_of_run`, the planes end the current run: each chunk folds it into the tree and
    /// restarts from the identity right after its last plane.
    fn push_z<const RETURN_ATTENUATION: bool>(&mut self, planes: &[&[f32]], end_of_run: bool) {
        let optics = &self.optics;
        let floor = self.floor.as_ref();
        let depth0 = (self.steps.start + self.planes_done) as u32;
        self.fold.ensure_storage();
        let step = end_of_run.then(|| self.fold.next_step());
        let chunk_len = self.fold.chunk_len();
        let invalid = AtomicBool::new(false);
        let work = |index: usize, mut columns: ColumnState<'_>, slots: &mut [SlabColumn]| {
            let start = index * CHUNK_COLUMNS;
            if let (Some(kernel), false) = (floor, RETURN_ATTENUATION) {
                if !kernel.step_planes(depth0, planes, start, columns.run()) {
                    invalid.store(true, Ordering::Relaxed);
                }
            } else {
                for (p, plane) in planes.iter().enumerate() {
                    let plane = &plane[start..start + columns.reflected.len()];
                    step_columns::<RETURN_ATTENUATION>(
                        optics,
                        floor,
                        depth0 + p as u32,
                        plane,
                        &mut columns,
                    );
                }
            }
            if let Some(step) = step {
                end_chunk_run(&mut columns, slots, step);
            }
        };
        for_each_chunk_with_slots(
            self.options.parallel,
            (
                &mut self.reflected,
                &mut self.transmitted,
                &mut self.returned,
                &mut self.hits,
            ),
            &mut self.fold.data,
            chunk_len,
            work,
        );
        self.invalid_density |= invalid.into_inner();
    }

    /// View along x: column (y, z) is row y of plane z, folded along x run by run (x-bricks).
    fn push_x(&mut self, plane: &[f32]) {
        let Dims { nx, ny, .. } = self.dims;
        let z = self.planes_done;
        let optics = &self.optics;
        let floor = self.floor.as_ref();
        let a3 = self.options.readings.return_attenuation;
        let reversed = self.options.view.reversed;
        let range = z * ny..(z + 1) * ny;
        // one column per chunk: chunk y is the column of row y
        let work = |chunk: ColumnChunk<'_>| {
            let y = chunk.index;
            let row = &plane[y * nx..(y + 1) * nx];
            let folded = fold_single_column(optics, floor, a3, nx, reversed, |step| {
                row[if reversed { nx - 1 - step } else { step }]
            });
            let c = chunk.columns;
            (c.reflected[0], c.transmitted[0], c.returned[0], c.hits[0]) = column_state(folded);
        };
        let refl = &mut self.reflected[range.clone()];
        let trans = &mut self.transmitted[range.clone()];
        let back = &mut self.returned[range.clone()];
        let hits = &mut self.hits[range];
        for_each_column_chunk(self.options.parallel, 1, (refl, trans, back, hits), work);
    }

    /// View along y: column (x, z) lies in plane z, folded over the rows y run by run (y-bricks).
    fn push_y(&mut self, plane: &[f32]) {
        let Dims { nx, ny, .. } = self.dims;
        let z = self.planes_done;
        let optics = &self.optics;
        let floor = self.floor.as_ref();
        let a3 = self.options.readings.return_attenuation;
        let reversed = self.options.view.reversed;
        let mut fold = ChunkedFold::new(nx, depth_runs(ny, reversed).count());
        fold.ensure_storage();
        // The run state starts at the identity; each run's end folds it and resets it.
        let (mut r, mut t, mut b, mut h) = (
            vec![0.0; nx],
            vec![1.0; nx],
            vec![1.0; nx],
            vec![NO_HIT; nx],
        );
        for run in depth_runs(ny, reversed) {
            let mut columns = ColumnState {
                reflected: &mut r,
                transmitted: &mut t,
                returned: &mut b,
                hits: &mut h,
            };
            for step in run {
                let y = if reversed { ny - 1 - step } else { step };
                let row = &plane[y * nx..(y + 1) * nx];
                if a3 {
                    step_columns::<true>(optics, floor, step as u32, row, &mut columns);
                } else {
                    step_columns::<false>(optics, floor, step as u32, row, &mut columns);
                }
            }
            let step = fold.next_step();
            let chunk_len = fold.chunk_len();
            for_each_chunk_with_slots(
                false,
                (&mut r, &mut t, &mut b, &mut h),
                &mut fold.data,
                chunk_len,
                |_, mut columns, slots| end_chunk_run(&mut columns, slots, step),
            );
        }
        let range = z * nx..(z + 1) * nx;
        for (c, col) in range.zip(fold.finish(false)) {
            (
                self.reflected[c],
                self.transmitted[c],
                self.returned[c],
                self.hits[c],
            ) = column_state(col);
        }
    }

    /// (rows, cols, depth) of the display frame ([`display_shape`]).
    pub fn display_shape(&self) -> (usize, usize, usize) {
        display_shape(self.dims, self.options.view)
    }

    /// Every column's fold so far in natural layout (z: i fastest), as [`SlabColumn`]s: the
    /// tree over the runs pushed (a partial last run counts as a run).
    pub fn finish_columns(mut self) -> Vec<SlabColumn> {
        if self.options.view.axis == Axis::Z {
            return self.take_z_columns();
        }
        self.reflected
            .iter()
            .zip(&self.transmitted)
            .zip(&self.returned)
            .zip(&self.hits)
            .map(|(((&r, &t), &b), &h)| run_column(r, t, b, h))
            .collect()
    }

    /// Along z: [`Renderer::finish_columns`], keeping the renderer's storage for
    /// [`Renderer::restart_z`].
    fn take_z_columns(&mut self) -> Vec<SlabColumn> {
        if self.run_planes > 0 {
            self.end_run();
        }
        self.fold.finish(self.options.parallel)
    }

    /// Along z: the renderer as new for a volume of `dims` (the same readings, view and steps),
    /// keeping its allocations: for the column blocks of [`slab::render_concurrent`], which
    /// would otherwise take fresh pages for every block.
    fn restart_z(&mut self, dims: Dims) {
        let columns = dims.plane_len();
        self.dims = dims;
        for (state, identity) in [
            (&mut self.reflected, 0.0),
            (&mut self.transmitted, 1.0),
            (&mut self.returned, 1.0),
        ] {
            state.clear();
            state.resize(columns, identity);
        }
        self.hits.clear();
        self.hits.resize(columns, NO_HIT);
        self.planes_done = 0;
        self.run_planes = 0;
        self.invalid_density = false;
        self.fold.restart(columns);
    }

    /// Shade the obstacle surface and produce the view.
    pub fn finish(self) -> Rendering {
        let (dims, options) = (self.dims, self.options);
        let columns = self.finish_columns();
        shade(dims, &options, columns.into_iter())
    }

    /// Finish a picture from composed columns (natural layout, as [`Renderer::finish_columns`]
    /// or [`slab::compose`] give them): obstacle shading and intensity, exactly as
    /// [`Renderer::finish`] does for the same columns.
    pub fn finish_from(
        dims: Dims,
        options: &RenderOptions,
        composed: &[SlabColumn],
    ) -> Result<Rendering, VolumeError> {
        options.readings.validate()?;
        let (rows, cols, _) = display_shape(dims, options.view);
        if composed.len() != rows * cols {
            return Err(VolumeError::InvalidView(format!(
                "{} composed columns for a {rows}×{cols} display",
                composed.len()
            )));
        }
        Ok(shade(dims, options, composed.iter().copied()))
    }
}

/// Obstacle shading (Ch. 4, five rows held) and display intensity I·(R + G·Iₜ,S−1·B) (A12) of
/// finished columns in natural layout.
fn shade(
    dims: Dims,
    options: &RenderOptions,
    columns: impl Iterator<Item = SlabColumn>,
) -> Rendering {
    let mut inputs = ShadeInputs::new(dims, options);
    inputs.put(0, columns);
    inputs.finish()
}

/// What obstacle shading and the display intensity need of every finished column, in the
/// display frame: ΣIᵣ·I, the obstacle depth S and the light reaching the obstacle. Filled from
/// columns in natural layout, all at once or block by block in any order
/// ([`slab::render_concurrent`] puts each block in as it is done), then shaded by
/// [`ShadeInputs::finish`].
pub(super) struct ShadeInputs {
    dims: Dims,
    options: RenderOptions,
    surface: Vec<u32>,
    particles: Vec<f64>,
    hit_light: Vec<f64>,
    /// Columns put in so far.
    filled: usize,
}

impl ShadeInputs {
    /// Empty inputs (no obstacle, no particle light) for the display of `dims` under `options`.
    pub(super) fn new(dims: Dims, options: &RenderOptions) -> Self {
        let (rows, cols, _) = display_shape(dims, options.view);
        let n = rows * cols;
        Self {
            dims,
            options: *options,
            surface: vec![NO_SURFACE; n],
            particles: vec![0.0; n],
            hit_light: vec![0.0; n],
            filled: 0,
        }
    }

    /// The display columns number.
    pub(super) fn len(&self) -> usize {
        self.particles.len()
    }

    /// Columns put in so far.
    pub(super) fn filled(&self) -> usize {
        self.filled
    }

    /// Put in the finished columns that start at natural column `first` (at most up to the last
    /// column; each column once).
    pub(super) fn put(&mut self, first: usize, columns: impl IntoIterator<Item = SlabColumn>) {
        let readings = self.options.readings;
        let display = natural_to_display_from(self.dims, self.options.view, first);
        for (column, d) in columns.into_iter().zip(display) {
            self.filled += 1;
            self.particles[d] = readings.source * column.segment.reflected;
            if let Some(depth) = column.hit {
                self.surface[d] = depth;
                self.hit_light[d] = match readings.obstacle_light {
                    ObstacleLight::Transmitted => column.segment.transmitted,
                    ObstacleLight::Source => 1.0,
                } * column.segment.returned;
            }
        }
    }

    /// Shade the obstacles and add their light: the picture.
    pub(super) fn finish(self) -> Rendering {
        let Self {
            dims,
            options,
            surface,
            particles,
            hit_light,
            ..
        } = self;
        let (rows, cols, depth) = display_shape(dims, options.view);
        let readings = options.readings;
        let mut shader = ObstacleShader::new(cols, &readings);
        let mut gains = vec![0.0; cols];
        // I = particles + source·G·light, written over the light (its memory is already
        // touched: no fresh 2 MiB to fault in and copy at the end of a 512² render).
        let mut intensity = hit_light;
        for u in 0..rows {
            let row = u * cols..(u + 1) * cols;
            shader.push_row(&surface[row.clone()], &mut gains);
            for ((out, &g), &p) in intensity[row.clone()]
                .iter_mut()
                .zip(&gains)
                .zip(&particles[row])
            {
                let light = *out;
                *out = p + readings.source * g * light;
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

/// Planes smaller than this are read sequentially even from a concurrent source: their
/// positioned reads would be too small to pay for themselves (a block is at most one plane).
pub const MIN_CONCURRENT_COLUMNS: usize = 4096;

/// Render any plane source, reading one slab of planes at a time into a reused buffer.
/// `progress(planes_done, planes_total)` is called after every slab.
///
/// A view along z of a source that several threads can read ([`PlaneSource::concurrent`]: a raw
/// file), [`MIN_CONCURRENT_COLUMNS`] wide, with `parallel` set and more than one rayon thread,
/// is split into blocks of columns: every thread takes the next free block, reads, converts,
/// checks and renders it through the whole depth ([`slab::WORKER_COLUMNS`]); the result is the
/// same bit for bit.
pub fn render_source(
    source: &mut dyn PlaneSource,
    options: &RenderOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Rendering, VolumeError> {
    let dims = source.dims();
    let workers = rayon::current_num_threads();
    if options.parallel
        && options.view.axis == Axis::Z
        && workers > 1
        && dims.plane_len() >= MIN_CONCURRENT_COLUMNS
        && let Some(shared) = source.concurrent()
    {
        options.readings.validate()?;
        // On an error, fall through to the sequential loop below: it reports exactly the
        // sequential error (the first bad voxel in viewing order).
        if let Ok(inputs) = slab::render_concurrent(shared, dims, options, workers, progress) {
            return Ok(inputs.finish());
        }
    }
    let mut renderer = Renderer::new(dims, *options)?;
    renderer.push_source(source, progress)?;
    Ok(renderer.finish())
}

/// Render an in-memory volume without copying it (plane-major: every slab of planes across all
/// columns, the columns in parallel chunks; in memory this measured faster than the raw-file
/// workers' column blocks, see docs/volume.md "Speed").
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

    /// The chunked fold gives every column exactly the binary-counter tree of
    /// [`crate::bricks::TreeFold`]: partial last chunk, 1…40 runs, fewer slots than needed
    /// (regrowth), serial and parallel finish; obstacle hits included.
    #[test]
    fn chunked_fold_equals_the_tree_fold_per_column() {
        use crate::bricks::TreeFold;
        let columns = 2 * CHUNK_COLUMNS + 37;
        let run_of = |r: usize, x: usize| {
            let h = ((r * 7919 + x * 104_729) % 1000) as f64 / 1000.0;
            SlabColumn {
                segment: ColumnSegment {
                    reflected: 0.3 * h,
                    transmitted: 1.0 - 0.5 * h,
                    returned: 1.0 - 0.25 * h,
                },
                hit: (r + x).is_multiple_of(11).then_some(r as u32),
            }
        };
        for runs in 1..=40 {
            for planned in [runs, 1] {
                for parallel in [false, true] {
                    let mut fold = ChunkedFold::new(columns, planned);
                    fold.ensure_storage();
                    for r in 0..runs {
                        let step = fold.next_step();
                        let len = fold.chunk_len();
                        for (c, slots) in fold.data.chunks_mut(len).enumerate() {
                            for x in 0..CHUNK_COLUMNS.min(columns - c * CHUNK_COLUMNS) {
                                let run = run_of(r, c * CHUNK_COLUMNS + x);
                                ChunkedFold::fold_column(slots, step, x, run);
                            }
                        }
                    }
                    let got = fold.finish(parallel);
                    for (x, g) in got.iter().enumerate() {
                        let mut tree = TreeFold::new();
                        for r in 0..runs {
                            tree.push(run_of(r, x));
                        }
                        assert_eq!(
                            *g,
                            tree.finish(),
                            "runs {runs} planned {planned} column {x}"
                        );
                    }
                }
            }
        }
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

    /// The brick rule's reference for one column given in viewing order: every run (the
    /// depth bricks, fixed in the lattice) by the literal serial loop, runs folded by the tree.
    fn reference_column(optics: &CubeOptics, a3: bool, col: &[f32], reversed: bool) -> SlabColumn {
        let mut tree = TreeFold::new();
        for run in depth_runs(col.len(), reversed) {
            let mut part = column_serial(optics, a3, &col[run.clone()]);
            part.hit = part.hit.map(|h| h + run.start as u32);
            tree.push(part);
        }
        tree.finish()
    }

    /// The column of display unit (u, w) in viewing order (as `every_axis_matches_explicit_columns`).
    fn view_column(
        planes: &[Vec<f32>],
        dims: Dims,
        r: &Rendering,
        view: ViewAxis,
        u: usize,
        w: usize,
    ) -> Vec<f32> {
        let at = |i: usize, j: usize, k: usize| planes[k][i + dims.nx * j];
        let uu = if view.reversed { r.rows - 1 - u } else { u };
        (0..r.depth)
            .map(|s| {
                let s = if view.reversed { r.depth - 1 - s } else { s };
                match view.axis {
                    Axis::Z => at(uu, w, s),
                    Axis::X => at(s, uu, w),
                    Axis::Y => at(w, s, uu),
                }
            })
            .collect()
    }

    #[test]
    fn deep_columns_follow_the_brick_rule_on_all_six_axes() {
        // 150 × 70 × 131: along every axis more than one brick, reversed views start with a
        // partial brick (150 → 22, 70 → 6, 131 → 3 cubes), obstacles in some runs only.
        let dims = Dims::new(150, 70, 131).unwrap();
        let planes = awkward_planes(dims);
        let mut deep_differs = 0;
        let mut grey_steps = 0;
        for a3 in [false, true] {
            let readings = ReportReadings {
                return_attenuation: a3,
                ..Default::default()
            };
            let optics = CubeOptics::new(&readings);
            for axis in [Axis::X, Axis::Y, Axis::Z] {
                for reversed in [false, true] {
                    let view = ViewAxis { axis, reversed };
                    let render = |parallel: bool, slab: usize| {
                        let mut r = Renderer::new(
                            dims,
                            RenderOptions {
                                readings,
                                view,
                                slab_planes: slab,
                                parallel,
                            },
                        )
                        .unwrap();
                        let order: Vec<usize> = r.plane_order().collect();
                        for ks in order.chunks(slab) {
                            let refs: Vec<&[f32]> =
                                ks.iter().map(|&k| planes[k].as_slice()).collect();
                            r.push_planes(&refs);
                        }
                        r.finish()
                    };
                    let reference = render(false, 1);
                    for (parallel, slab) in [(true, 16), (true, 7), (false, 64), (true, 200)] {
                        assert_eq!(render(parallel, slab), reference, "{view:?} a3={a3}");
                    }
                    for u in 0..reference.rows {
                        for w in 0..reference.cols {
                            let col = view_column(&planes, dims, &reference, view, u, w);
                            let expect = reference_column(&optics, a3, &col, reversed);
                            let idx = u * reference.cols + w;
                            assert_eq!(
                                reference.particles[idx],
                                255.0 * expect.segment.reflected,
                                "{view:?} a3={a3} ({u}, {w})"
                            );
                            assert_eq!(reference.surface[idx], expect.hit.unwrap_or(NO_SURFACE));
                            // against the serial loop over the whole column: rounding only
                            let whole = column_serial(&optics, a3, &col);
                            assert_eq!(whole.hit, expect.hit);
                            let diff = (whole.segment.reflected - expect.segment.reflected).abs();
                            assert!(diff < 1e-12, "{diff}");
                            deep_differs += usize::from(diff != 0.0);
                            let grey = |r: f64| crate::display::grey_level(255.0 * r) as i32;
                            let step = (grey(whole.segment.reflected)
                                - grey(expect.segment.reflected))
                            .abs();
                            assert!(step <= 1, "{step} grey levels");
                            grey_steps += usize::from(step != 0);
                        }
                    }
                }
            }
        }
        // The rule is not the serial loop over the whole column: some columns round differently,
        // by far less than a grey level (a level flips only for values within 10⁻¹⁰ of a half).
        assert!(deep_differs > 0);
        eprintln!("{deep_differs} columns round differently, {grey_steps} by one grey level");
    }

    /// A valid volume (no NaN or negatives) deep along z, with obstacles in some bricks.
    fn deep_clean_volume(dims: Dims) -> Volume {
        volume(dims, |i, j, k| {
            let h = ((i * 31 + j * 17 + k * 7) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 45;
            if (100..103).contains(&k) && i % 5 == 0 && j > 3 {
                f32::INFINITY
            } else if h.is_multiple_of(5) {
                0.0
            } else {
                (h % 3000) as f32 * 0.05
            }
        })
    }

    #[test]
    fn brick_ranges_compose_to_the_whole_render() {
        let dims = Dims::new(37, 29, 300).unwrap(); // 5 bricks, the last 44 planes
        let v = deep_clean_volume(dims);
        for reversed in [false, true] {
            for a3 in [false, true] {
                let options = RenderOptions {
                    view: ViewAxis {
                        axis: Axis::Z,
                        reversed,
                    },
                    readings: ReportReadings {
                        return_attenuation: a3,
                        ..Default::default()
                    },
                    ..Default::default()
                };
                let whole = render_volume(&v, &options).unwrap();
                for cuts in [
                    vec![0, 5],
                    vec![0, 2, 5],
                    vec![0, 1, 3, 4, 5],
                    vec![0, 3, 5],
                ] {
                    let parts: Vec<slab::SlabImage> = cuts
                        .windows(2)
                        .map(|w| {
                            slab::render_brick_range(&mut v.planes(), w[0]..w[1], &options).unwrap()
                        })
                        .collect();
                    // parts in any order
                    let mut shuffled = parts.clone();
                    shuffled.reverse();
                    let composed = slab::compose(&shuffled).unwrap();
                    let r = Renderer::finish_from(dims, &options, &composed).unwrap();
                    assert_eq!(r, whole, "reversed={reversed} a3={a3} cuts={cuts:?}");
                    // a missing part is an error, not a wrong picture
                    if parts.len() > 1 {
                        assert!(slab::compose(&parts[1..]).is_err());
                    }
                }
            }
        }
        let options = RenderOptions::default();
        assert!(slab::render_brick_range(&mut v.planes(), 5..6, &options).is_err());
        let x = RenderOptions {
            view: ViewAxis {
                axis: Axis::X,
                reversed: false,
            },
            ..Default::default()
        };
        assert!(slab::render_brick_range(&mut v.planes(), 0..1, &x).is_err());
        assert!(Renderer::finish_from(dims, &options, &[]).is_err());
    }

    fn scratch_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("volume-render-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        path
    }

    #[test]
    fn concurrent_raw_reads_render_the_same_bits_and_the_same_first_error() {
        use formats::raw::{RawFormat, RawReader};
        let dims = Dims::new(37, 29, 300).unwrap();
        let v = deep_clean_volume(dims);
        let bytes: Vec<u8> = v.data().iter().flat_map(|d| d.to_le_bytes()).collect();
        let path = scratch_file("deep.raw", &bytes);
        for reversed in [false, true] {
            let options = RenderOptions {
                view: ViewAxis {
                    axis: Axis::Z,
                    reversed,
                },
                ..Default::default()
            };
            let serial = render_volume(
                &v,
                &RenderOptions {
                    parallel: false,
                    slab_planes: 1,
                    ..options
                },
            )
            .unwrap();
            let reader = RawReader::open(&path, dims, RawFormat::default()).unwrap();
            let shared = reader.concurrent().unwrap();
            for (workers, block) in [(1, 4096), (2, 4096), (3, 100), (5, 1), (8, 333)] {
                let mut calls = 0;
                let cols = slab::render_concurrent_blocks(
                    shared,
                    dims,
                    &options,
                    workers,
                    block,
                    &mut |_, _| calls += 1,
                )
                .unwrap();
                let r = cols.finish();
                assert_eq!(r, serial, "workers={workers} reversed={reversed}");
                assert!(calls > 0);
            }
            let mut reader = RawReader::open(&path, dims, RawFormat::default()).unwrap();
            let r = render_source(&mut reader, &options, &mut |_, _| {}).unwrap();
            assert_eq!(r, serial);
        }
        // Wide enough for render_source to take the column blocks itself.
        let wide = Dims::new(64, 64, 130).unwrap();
        let wv = deep_clean_volume(wide);
        let wbytes: Vec<u8> = wv.data().iter().flat_map(|d| d.to_le_bytes()).collect();
        let wpath = scratch_file("wide.raw", &wbytes);
        for reversed in [false, true] {
            let options = RenderOptions {
                view: ViewAxis {
                    axis: Axis::Z,
                    reversed,
                },
                ..Default::default()
            };
            let mut reader = RawReader::open(&wpath, wide, RawFormat::default()).unwrap();
            let mut calls = 0;
            let r = render_source(&mut reader, &options, &mut |_, _| calls += 1).unwrap();
            let serial = RenderOptions {
                parallel: false,
                slab_planes: 1,
                ..options
            };
            assert_eq!(r, render_volume(&wv, &serial).unwrap());
            assert!(calls > 0);
        }
        // The same wide file with a negative density in the last plane and a NaN in a middle
        // one, both in the second column block: render_source's own fallback names the voxel
        // the sequential reader names (the front-most in viewing order).
        let mut wbad = wbytes.clone();
        let wat = |i: usize, j: usize, k: usize| 4 * (i + wide.nx * (j + wide.ny * k));
        wbad[wat(5, 40, 129)..wat(5, 40, 129) + 4].copy_from_slice(&(-0.5f32).to_le_bytes());
        wbad[wat(60, 33, 70)..wat(60, 33, 70) + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        let wbad_path = scratch_file("wide-bad.raw", &wbad);
        for (reversed, named) in [(false, "NaN"), (true, "negative")] {
            let options = RenderOptions {
                view: ViewAxis {
                    axis: Axis::Z,
                    reversed,
                },
                ..Default::default()
            };
            let sequential = RenderOptions {
                parallel: false,
                ..options
            };
            let mut reader = RawReader::open(&wbad_path, wide, RawFormat::default()).unwrap();
            let expect = render_source(&mut reader, &sequential, &mut |_, _| {})
                .unwrap_err()
                .to_string();
            assert!(expect.contains(named), "{expect}");
            let mut reader = RawReader::open(&wbad_path, wide, RawFormat::default()).unwrap();
            let err = slab::render_concurrent_blocks(
                reader.concurrent().unwrap(),
                wide,
                &options,
                2,
                slab::WORKER_COLUMNS.min(2048),
                &mut |_, _| {},
            );
            assert!(err.is_err());
            let err = render_source(&mut reader, &options, &mut |_, _| {}).unwrap_err();
            assert_eq!(err.to_string(), expect);
        }
        // NaN at (3, 4, 250) and a negative at (1, 2, 40): the front-most bad voxel in viewing
        // order is named, as by the sequential reader.
        let mut bad = bytes.clone();
        let at = |i: usize, j: usize, k: usize| 4 * (i + dims.nx * (j + dims.ny * k));
        bad[at(3, 4, 250)..at(3, 4, 250) + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        bad[at(1, 2, 40)..at(1, 2, 40) + 4].copy_from_slice(&(-2.0f32).to_le_bytes());
        let path = scratch_file("bad.raw", &bad);
        // Default readings: the kernel's own pass finds the bad voxel; A3: the reader's check.
        for (reversed, return_attenuation) in [(false, false), (true, false), (false, true)] {
            let options = RenderOptions {
                view: ViewAxis {
                    axis: Axis::Z,
                    reversed,
                },
                readings: crate::model::ReportReadings {
                    return_attenuation,
                    ..Default::default()
                },
                ..Default::default()
            };
            let mut sequential = RawReader::open(&path, dims, RawFormat::default()).unwrap();
            let expect = render_source(
                &mut sequential,
                &RenderOptions {
                    parallel: false,
                    ..options
                },
                &mut |_, _| {},
            )
            .unwrap_err()
            .to_string();
            assert!(
                expect.contains(if reversed { "NaN" } else { "negative" }),
                "{expect}"
            );
            let reader = RawReader::open(&path, dims, RawFormat::default()).unwrap();
            for workers in [2, 3, 5] {
                let concurrent = slab::render_concurrent(
                    reader.concurrent().unwrap(),
                    dims,
                    &options,
                    workers,
                    &mut |_, _| {},
                );
                assert!(concurrent.is_err());
            }
            let mut reader = RawReader::open(&path, dims, RawFormat::default()).unwrap();
            let err = render_source(&mut reader, &options, &mut |_, _| {}).unwrap_err();
            assert_eq!(err.to_string(), expect);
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
        fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), formats::FormatError> {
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
