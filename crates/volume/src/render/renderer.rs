//! [`Renderer`]: planes pushed in viewing order, each column cut into the runs of the fixed
//! depth bricks, the runs folded by the binary-counter tree, the finish and its shading.

use crate::bricks::depth_runs;
use crate::error::VolumeError;
use crate::particles::{CubeOptics, SlabColumn};
use formats::source::{Dims, PlaneSource};
use kernel::{ColumnState, FloorKernel, Hit, NO_HIT, step_columns};
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

use super::chunks::*;
use super::fold::*;
use super::shade::*;
use super::*;

/// Incremental renderer: push planes in [`Renderer::plane_order`], then [`Renderer::finish`].
///
/// Every column is cut into the runs of the fixed depth bricks ([`crate::bricks`]): each run is
/// computed by the kernel from the identity state and the runs are folded by the binary-counter
/// tree, so the result depends neither on `slab_planes` nor on threads.
pub struct Renderer {
    pub(super) dims: Dims,
    pub(super) options: RenderOptions,
    pub(super) optics: CubeOptics,
    /// The fast kernel when the readings allow it (floor, saturating table).
    pub(super) floor: Option<FloorKernel>,
    /// Column state in "natural" layout (see [`frame::natural_to_display_from`]): along z the current
    /// run's state; along x and y the finished columns (see [`run_column`]).
    pub(super) reflected: Vec<f64>,
    pub(super) transmitted: Vec<f64>,
    pub(super) returned: Vec<f64>,
    pub(super) hits: Vec<Hit>,
    /// Planes pushed so far.
    pub(super) planes_done: usize,
    /// The view steps (0 = nearest the eye) this renderer covers: the whole depth, or for a view
    /// along z a range of whole runs ([`slab::render_brick_range`]).
    pub(super) steps: Range<usize>,
    /// Along z: the finished runs, folded so far (chunk by chunk, next to the column state).
    pub(super) fold: ChunkedFold,
    /// Along z: planes of the current run pushed so far.
    pub(super) run_planes: usize,
    /// The fast kernel met a NaN or negative density (see [`Renderer::checks_densities`]).
    pub(super) invalid_density: bool,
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
    pub(super) fn for_steps(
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
    pub(super) fn with_optics(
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
    pub(super) fn optics(&self) -> (CubeOptics, Option<FloorKernel>) {
        (self.optics.clone(), self.floor.clone())
    }

    /// True when every plane pushed is checked for NaN and negative densities by the kernel's own
    /// pass (the fast kernel along z), so that a reader may skip its separate check and ask
    /// [`Renderer::saw_invalid_density`] instead.
    pub(super) fn checks_densities(&self) -> bool {
        self.options.view.axis == Axis::Z
            && self.floor.is_some()
            && !self.options.readings.return_attenuation
    }

    /// A plane pushed so far held a NaN or negative density (meaningful when
    /// [`Renderer::checks_densities`]; the picture is then meaningless).
    pub(super) fn saw_invalid_density(&self) -> bool {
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
    pub(super) fn end_run(&mut self) {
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
    pub(super) fn push_z<const RETURN_ATTENUATION: bool>(
        &mut self,
        planes: &[&[f32]],
        end_of_run: bool,
    ) {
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
    pub(super) fn push_x(&mut self, plane: &[f32]) {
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
    pub(super) fn push_y(&mut self, plane: &[f32]) {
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
    pub(super) fn take_z_columns(&mut self) -> Vec<SlabColumn> {
        if self.run_planes > 0 {
            self.end_run();
        }
        self.fold.finish(self.options.parallel)
    }

    /// Along z: the renderer as new for a volume of `dims` (the same readings, view and steps),
    /// keeping its allocations: for the column blocks of [`slab::render_concurrent`], which
    /// would otherwise take fresh pages for every block.
    pub(super) fn restart_z(&mut self, dims: Dims) {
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
