//! The streaming binary-counter fold of whole arrays of columns (a view along z; along y the
//! columns of one plane), kept chunk by chunk next to the column state.

use crate::bricks::{BRICK_EDGE, TreeFold, brick_of, depth_runs};
use crate::obstacle::NO_SURFACE;
use crate::particles::{ColumnSegment, CubeOptics, SlabColumn};
use formats::source::Dims;
use kernel::{ColumnState, FloorKernel, Hit, NO_HIT, step_columns};
use rayon::prelude::*;
use std::ops::Range;

use super::*;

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
pub(super) struct ChunkedFold {
    /// Level of every stack slot, bottom first.
    pub(super) levels: Vec<u32>,
    /// Slots per chunk.
    pub(super) slots: usize,
    /// Columns.
    pub(super) columns: usize,
    /// The slots (see the type's docs); allocated at the first run's end.
    pub(super) data: Vec<SlabColumn>,
}

/// How one run's end changes the stack: the run, combined with the top `merged` slots, goes to
/// slot `target` (= stack size − `merged`).
#[derive(Debug, Clone, Copy)]
pub(super) struct FoldStep {
    pub(super) target: usize,
    pub(super) merged: usize,
}

impl ChunkedFold {
    /// The fold of `columns` columns over `runs` runs.
    pub(super) fn new(columns: usize, runs: usize) -> Self {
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
    pub(super) fn restart(&mut self, columns: usize) {
        self.levels.clear();
        self.columns = columns;
        if self.data.len() < self.chunks() * self.chunk_len() {
            self.data = Vec::new();
        }
    }

    /// Allocate the slots (identities) if not yet done.
    pub(super) fn ensure_storage(&mut self) {
        if self.data.is_empty() {
            self.data = vec![SlabColumn::IDENTITY; self.chunks() * self.chunk_len()];
        }
    }

    /// Chunk `c`'s slots, `slots · CHUNK_COLUMNS` long.
    pub(super) fn chunk_len(&self) -> usize {
        self.slots * CHUNK_COLUMNS
    }

    /// The next run's step of the binary counter (and the storage for it).
    pub(super) fn next_step(&mut self) -> FoldStep {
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
    pub(super) fn chunks(&self) -> usize {
        self.columns.div_ceil(CHUNK_COLUMNS)
    }

    /// Fold column `x`'s run `run` into one chunk's slots by `step` (top slots first: the same
    /// order of [`SlabColumn::then`] as [`crate::bricks::TreeFold::push`]).
    #[inline]
    pub(super) fn fold_column(slots: &mut [SlabColumn], step: FoldStep, x: usize, run: SlabColumn) {
        let mut value = run;
        for s in (step.target..step.target + step.merged).rev() {
            value = slots[s * CHUNK_COLUMNS + x].then(value);
        }
        slots[step.target * CHUNK_COLUMNS + x] = value;
    }

    /// The folded columns (identities when no run was pushed), as
    /// [`crate::bricks::TreeFold::finish`].
    pub(super) fn finish(&self, parallel: bool) -> Vec<SlabColumn> {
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
pub(super) fn runs_within(dims: Dims, view: ViewAxis, steps: &Range<usize>) -> usize {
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
pub(super) fn end_chunk_run(
    columns: &mut ColumnState<'_>,
    slots: &mut [SlabColumn],
    step: FoldStep,
) {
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
pub(super) fn run_column(reflected: f64, transmitted: f64, returned: f64, hit: Hit) -> SlabColumn {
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
pub(super) fn column_state(c: SlabColumn) -> (f64, f64, f64, Hit) {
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
pub(super) fn run_end_step(step: usize, extent: usize, reversed: bool) -> usize {
    if reversed {
        extent - brick_of(extent - 1 - step) * BRICK_EDGE
    } else {
        ((brick_of(step) + 1) * BRICK_EDGE).min(extent)
    }
}

/// Fold one column's cubes (view order, step 0 first, `step0` the absolute step of the first)
/// run by run with the kernel and the tree: the x view's columns.
pub(super) fn fold_single_column(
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
