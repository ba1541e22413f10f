//! Axis-aligned views over the ranks: sort-last compositing of fixed z-bricks.
//!
//! * **Decomposition.** The volume's planes are cut into the fixed 64-plane z-bricks of
//!   [`crate::bricks`] (B = ⌈NZ/64⌉). Rank r of P owns bricks ⌊rB/P⌋ … ⌊(r+1)B/P⌋ − 1
//!   ([`rank_bricks`]), a contiguous k-slab fixed by brick index; ranks beyond the brick count
//!   own none, idle while the others render, and still own a picture strip. A rank reads only
//!   its own planes.
//! * **Along ±z** every column crosses every brick: run q of a column is its part in the q-th
//!   brick from the eye. The runs are combined by the fixed binary-counter tree
//!   ([`FoldTree`] over B runs), the same tree the single-process renderer folds, so the
//!   picture is bit for bit the same for every rank count. A rank computes the maximal complete
//!   tree nodes inside its run range ([`FoldTree::nodes_within`]) with
//!   [`slab::render_brick_range`], reading only its planes.
//! * **Direct-send by picture strips.** The display's columns are cut into P strips
//!   ([`strip`]); rank s owns strip s. In a pairwise exchange (partner = r XOR d for
//!   d = 1 … 2^⌈log₂P⌉ − 1) every rank sends each partner that partner's strip of all its nodes
//!   ([`super::codec::COLUMN_BYTES`] per column and node) and receives its own strip of the
//!   partner's nodes. Each strip owner then evaluates the tree for its strip
//!   ([`FoldTree::evaluate_node`]) and sends the composed strip to rank 0.
//! * **Obstacle shading on rank 0.** Rank 0 shades the obstacle surface on the whole composed
//!   S map ([`Renderer::finish_from`]): a facet reads the depths S of the ±2 neighbouring
//!   columns in both display directions (the report's 5 rows held), so strip-distributed
//!   shading would need a halo of 2 display rows of S from each neighbouring strip; on one rank
//!   it needs none.
//! * **Along ±x / ±y** a column lies inside one plane, so a k-slab holds whole columns: each
//!   rank renders its planes' columns completely and rank 0 gathers them (no compositing).

use std::collections::HashMap;
use std::time::Instant;

use formats::source::PlaneWindow;
use formats::{Dims, PlaneSource};

use super::codec::{COLUMN_BYTES, RankStats, decode_columns, encode_columns};
use super::comm::{Communicator, Tag};
use super::error::DistributedError;
use super::gather::{GatherReport, PartCodec, gather_on_rank_0};
use crate::bricks::{BRICK_EDGE, FoldNode, FoldTree, bricks_along};
use crate::particles::SlabColumn;
use crate::render::{Axis, RenderOptions, Renderer, Rendering, slab};

/// The z-bricks of rank `rank` of `ranks` over `bricks` bricks: ⌊rB/P⌋ … ⌊(r+1)B/P⌋ (balanced,
/// contiguous, empty for some ranks when P > B).
pub fn rank_bricks(rank: usize, ranks: usize, bricks: usize) -> std::ops::Range<usize> {
    rank * bricks / ranks..(rank + 1) * bricks / ranks
}

/// Display column strip `strip` of `ranks` over `columns` columns (natural layout).
pub fn strip(strip: usize, ranks: usize, columns: usize) -> std::ops::Range<usize> {
    strip * columns / ranks..(strip + 1) * columns / ranks
}

/// The partners of rank `rank` of `size` in the pairwise exchange, in order: r XOR d for
/// d = 1 … 2^⌈log₂P⌉ − 1, those that exist (every pair of ranks meets once, in the same round
/// on both sides).
pub fn exchange_partners(rank: usize, size: usize) -> impl Iterator<Item = usize> {
    (1..size.next_power_of_two())
        .map(move |d| rank ^ d)
        .filter(move |&partner| partner < size)
}

/// The planes of the bricks `bricks` along an axis of `nz` planes.
pub fn brick_planes(bricks: std::ops::Range<usize>, nz: usize) -> std::ops::Range<usize> {
    (bricks.start * BRICK_EDGE).min(nz)..(bricks.end * BRICK_EDGE).min(nz)
}

/// The planes rank `rank` of `ranks` reads of a volume of `nz` planes.
pub fn rank_planes(rank: usize, ranks: usize, nz: usize) -> std::ops::Range<usize> {
    brick_planes(rank_bricks(rank, ranks, bricks_along(nz)), nz)
}

/// Render planes `planes` of `source` as a sub-volume and return its columns (natural layout
/// of the sub-volume, which along ±x/±y is the whole volume's from column planes.start·L).
fn render_window(
    source: &mut dyn PlaneSource,
    options: &RenderOptions,
    planes: std::ops::Range<usize>,
) -> Result<Vec<SlabColumn>, DistributedError> {
    let mut window = PlaneWindow::new(source, planes)?;
    let mut renderer = Renderer::new(window.dims(), *options)?;
    renderer.push_source(&mut window, &mut |_, _| {})?;
    Ok(renderer.finish_columns())
}

/// The message to a strip's owner: strip `strip` of each of a rank's node values, in node
/// order.
fn strip_message(values: &[Vec<SlabColumn>], strip: std::ops::Range<usize>) -> Vec<u8> {
    let mut message = Vec::with_capacity(values.len() * strip.len() * COLUMN_BYTES);
    for v in values {
        encode_columns(&v[strip.clone()], &mut message);
    }
    message
}

/// Read a [`strip_message`] of the nodes `nodes` (`strip_len` columns each) into `known`.
fn read_strip_message(
    bytes: &[u8],
    nodes: &[FoldNode],
    strip_len: usize,
    known: &mut HashMap<FoldNode, Vec<SlabColumn>>,
) -> Result<(), DistributedError> {
    let got = decode_columns(bytes)?;
    if got.len() != nodes.len() * strip_len {
        return Err(DistributedError::Malformed(format!(
            "{} columns; expected {} nodes × {strip_len} columns",
            got.len(),
            nodes.len()
        )));
    }
    for (node, columns) in nodes.iter().zip(got.chunks_exact(strip_len.max(1))) {
        known.insert(*node, columns.to_vec());
    }
    if strip_len == 0 {
        for node in nodes {
            known.insert(*node, Vec::new());
        }
    }
    Ok(())
}

/// The tree's root for one strip from every rank's node values of that strip.
fn compose_strip(
    tree: &FoldTree,
    mut known: HashMap<FoldNode, Vec<SlabColumn>>,
) -> Result<Vec<SlabColumn>, DistributedError> {
    let missing =
        || DistributedError::Malformed("the ranks' tree nodes do not cover every brick".into());
    let root = tree.root().ok_or_else(missing)?;
    tree.evaluate_node(
        root,
        &mut |n| known.remove(&n),
        &|mut front: Vec<SlabColumn>, back: Vec<SlabColumn>| {
            for (a, &b) in front.iter_mut().zip(&back) {
                *a = a.then(b);
            }
            front
        },
    )
    .ok_or_else(missing)
}

/// This rank's part: along ±z its strip of the composed columns, along ±x/±y the columns of its
/// planes; with its statistics.
pub fn rank_part(
    comm: &dyn Communicator,
    source: &mut dyn PlaneSource,
    options: &RenderOptions,
) -> Result<(Vec<SlabColumn>, RankStats), DistributedError> {
    let (rank, size) = (comm.rank(), comm.size());
    let dims = source.dims();
    let bricks = bricks_along(dims.nz);
    let mine = rank_bricks(rank, size, bricks);
    let mut stats = RankStats::default();
    let start = Instant::now();
    if options.view.axis != Axis::Z {
        let planes = brick_planes(mine, dims.nz);
        stats.planes_read = planes.len() as u64;
        let columns = if planes.is_empty() {
            Vec::new()
        } else {
            render_window(source, options, planes)?
        };
        stats.render_seconds = start.elapsed().as_secs_f64();
        return Ok((columns, stats));
    }
    let tree = FoldTree::new(bricks);
    let reversed = options.view.reversed;
    let nodes_of = |r: usize| {
        tree.nodes_within(slab::runs_of_bricks(
            dims.nz,
            reversed,
            rank_bricks(r, size, bricks),
        ))
    };
    let (my_nodes, values): (Vec<FoldNode>, Vec<Vec<SlabColumn>>) = if mine.is_empty() {
        (Vec::new(), Vec::new())
    } else {
        slab::render_brick_range(source, mine.clone(), options)?
            .nodes
            .into_iter()
            .unzip()
    };
    if my_nodes != nodes_of(rank) {
        return Err(DistributedError::Malformed(format!(
            "rank {rank}: the renderer's tree nodes are not the fold tree's"
        )));
    }
    stats.nodes = my_nodes.len() as u64;
    stats.planes_read = brick_planes(mine, dims.nz).len() as u64;
    stats.render_seconds = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let columns = dims.plane_len();
    let mine_strip = strip(rank, size, columns);
    // my strip of every node, mine and (after the exchange) everyone's
    let mut known: HashMap<FoldNode, Vec<SlabColumn>> = my_nodes
        .iter()
        .zip(&values)
        .map(|(&n, v)| (n, v[mine_strip.clone()].to_vec()))
        .collect();
    for partner in exchange_partners(rank, size) {
        let message = strip_message(&values, strip(partner, size, columns));
        stats.bytes_sent += message.len() as u64;
        let got = comm.exchange(partner, Tag::Strip, &message)?;
        read_strip_message(&got, &nodes_of(partner), mine_strip.len(), &mut known)
            .map_err(|e| e.within(format!("strips from rank {partner}")))?;
    }
    drop(values);
    let composed = compose_strip(&tree, known)?;
    stats.exchange_seconds = start.elapsed().as_secs_f64();
    Ok((composed, stats))
}

/// What rank 0 has after a distributed axis-aligned render.
#[derive(Debug, Clone)]
pub struct AxisPicture {
    /// The picture, bit for bit the single process's.
    pub rendering: Rendering,
    /// The ranks' statistics, the bytes gathered and the gather's seconds.
    pub report: GatherReport,
}

/// Render `source` along `options`' axis over the ranks of `comm` (module docs): every rank
/// renders its part and sends it to rank 0, which composes and shades the picture. Rank 0 gets
/// the picture, every other rank `None`.
pub fn render_axis(
    comm: &dyn Communicator,
    source: &mut dyn PlaneSource,
    options: &RenderOptions,
) -> Result<Option<AxisPicture>, DistributedError> {
    let dims: Dims = source.dims();
    let (part, stats) = rank_part(comm, source, options)?;
    let codec = PartCodec {
        item_bytes: COLUMN_BYTES,
        encode: &encode_columns,
        decode: &|bytes, _| decode_columns(bytes),
    };
    let Some(gathered) = gather_on_rank_0(comm, stats, part, &codec)? else {
        return Ok(None);
    };
    let rendering = Renderer::finish_from(dims, options, &gathered.parts)?;
    Ok(Some(AxisPicture {
        rendering,
        report: gathered.report,
    }))
}
