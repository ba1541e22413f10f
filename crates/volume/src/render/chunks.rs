//! The column state cut into chunks of consecutive columns, run on all cores.

use crate::particles::SlabColumn;
use kernel::{ColumnState, Hit};
use rayon::prelude::*;

use super::*;

/// One parallel work item: a chunk of consecutive columns' state.
pub(super) struct ColumnChunk<'a> {
    /// Chunk number (the first column is `index · chunk`).
    pub(super) index: usize,
    /// The chunk's columns.
    pub(super) columns: ColumnState<'a>,
}

/// Run `work` on every chunk of `chunk` columns of the column state (reflected, transmitted,
/// returned, hits), on all cores when `parallel`. Each column belongs to exactly one call, so the
/// result does not depend on `parallel` or on the scheduling.
pub(super) fn for_each_column_chunk<W>(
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
pub(super) fn for_each_chunk_with_slots<W>(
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
