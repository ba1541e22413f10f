//! Rendering a range of depth bricks of a view along z, and composing such ranges: the pieces
//! of distributed rendering (one k-slab per thread or MPI rank) under the brick rule of
//! [`crate::bricks`].
//!
//! Along z the runs of every column are the k-bricks (run 0 is the brick nearest the eye:
//! brick 0 looking along +z, the last brick along −z). A worker owning the lattice bricks
//! [b₀, b₁) owns a contiguous range of runs; it computes the maximal fold-tree nodes inside
//! it ([`FoldTree::nodes_within`]), each as the streaming fold of that node's runs, which is the
//! node's value in the whole tree. [`compose`] evaluates the tree's root from the nodes of all
//! workers, so the composed columns are bit for bit those of one [`super::Renderer`] over the
//! whole depth, and [`super::Renderer::finish_from`] shades them into the same [`Rendering`].
//!
//! On one machine, [`render_source`](super::render_source) splits a view along z the other way
//! when the source can be read from several threads ([`PlaneSource::concurrent`], a raw file):
//! by blocks of columns, each rendered through the whole depth by whichever core is free
//! ([`WORKER_COLUMNS`]), reading its part of every plane with positioned reads (so the data
//! stays in cache), so that reading, conversion, checks and rendering overlap across the cores
//! and nothing needs composing.
//!
//! [`Rendering`]: super::Rendering

use super::{Axis, RenderOptions, Renderer, ShadeInputs, ViewAxis};
use crate::bricks::{BRICK_EDGE, FoldNode, FoldTree, bricks_along};
use crate::error::VolumeError;
use crate::particles::SlabColumn;
use formats::source::{ConcurrentPlanes, Dims, PlaneSource};
use std::collections::HashMap;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The fold-tree nodes of a range of runs of a view along z, each with one [`SlabColumn`] per
/// column (natural layout: i fastest, `n = i + nx·j`). A column's hit carries the obstacle's
/// depth S from the eye; its segment is ΣIᵣ in front of it and the Iₜ,S−1 and B that reach it.
#[derive(Debug, Clone, PartialEq)]
pub struct SlabImage {
    /// The volume's dimensions.
    pub dims: Dims,
    /// The view (along z, either direction).
    pub view: ViewAxis,
    /// The runs covered (0 = nearest the eye).
    pub runs: Range<usize>,
    /// The maximal tree nodes inside `runs`, front to back, with their columns.
    pub nodes: Vec<(FoldNode, Vec<SlabColumn>)>,
}

/// The view steps (0 = nearest the eye) of run `run` of a view along z.
pub fn run_steps(nz: usize, reversed: bool, run: usize) -> Range<usize> {
    let bricks = bricks_along(nz);
    if reversed {
        let brick = bricks - 1 - run;
        nz - ((brick + 1) * BRICK_EDGE).min(nz)..nz - brick * BRICK_EDGE
    } else {
        run * BRICK_EDGE..((run + 1) * BRICK_EDGE).min(nz)
    }
}

/// The runs (0 = nearest the eye) of the lattice k-bricks `k_bricks` in a view along z.
pub fn runs_of_bricks(nz: usize, reversed: bool, k_bricks: Range<usize>) -> Range<usize> {
    let bricks = bricks_along(nz);
    let (b0, b1) = (k_bricks.start.min(bricks), k_bricks.end.min(bricks));
    if b0 >= b1 {
        return 0..0;
    }
    if reversed {
        bricks - b1..bricks - b0
    } else {
        b0..b1
    }
}

fn check_z_view(options: &RenderOptions) -> Result<(), VolumeError> {
    if options.view.axis != Axis::Z {
        return Err(VolumeError::InvalidView(format!(
            "brick ranges are rendered along z only, not along {:?}",
            options.view.axis
        )));
    }
    Ok(())
}

/// Render the lattice k-bricks `k_bricks` (brick b holds planes 64·b … 64·b + 63) of a view
/// along z: every column of every maximal tree node inside their runs. Reads only those
/// planes, in viewing order, one slab (`options.slab_planes`) at a time.
pub fn render_brick_range(
    source: &mut dyn PlaneSource,
    k_bricks: Range<usize>,
    options: &RenderOptions,
) -> Result<SlabImage, VolumeError> {
    check_z_view(options)?;
    let dims = source.dims();
    let runs = runs_of_bricks(dims.nz, options.view.reversed, k_bricks.clone());
    if runs.is_empty() {
        return Err(VolumeError::InvalidView(format!(
            "bricks {}..{}: a volume of {} planes has bricks 0..{}",
            k_bricks.start,
            k_bricks.end,
            dims.nz,
            bricks_along(dims.nz)
        )));
    }
    let plen = dims.plane_len();
    let mut buffer =
        formats::aligned::AlignedBuffer::<f32>::zeroed(plen * options.slab_planes.max(1));
    render_runs(
        dims,
        runs,
        options,
        &mut |k, out| Ok(source.read_plane(k, out)?),
        &mut buffer,
    )
}

/// Reads plane k into a buffer.
type ReadPlane<'a> = dyn FnMut(usize, &mut [f32]) -> Result<(), VolumeError> + 'a;

/// The nodes of `runs`, reading plane k into a buffer with `read(k, buffer)`.
fn render_runs(
    dims: Dims,
    runs: Range<usize>,
    options: &RenderOptions,
    read: &mut ReadPlane<'_>,
    buffer: &mut [f32],
) -> Result<SlabImage, VolumeError> {
    let tree = FoldTree::new(bricks_along(dims.nz));
    let reversed = options.view.reversed;
    let plen = dims.plane_len();
    let slab = (buffer.len() / plen).max(1);
    let mut nodes = Vec::new();
    for node in tree.nodes_within(runs.clone()) {
        let r = node.range();
        let steps = run_steps(dims.nz, reversed, r.start).start
            ..run_steps(dims.nz, reversed, r.end - 1).end;
        let mut renderer = Renderer::for_steps(dims, *options, steps)?;
        let order: Vec<usize> = renderer.plane_order().collect();
        for ks in order.chunks(slab) {
            for (p, &k) in ks.iter().enumerate() {
                read(k, &mut buffer[p * plen..(p + 1) * plen])?;
            }
            let planes: Vec<&[f32]> = buffer.chunks_exact(plen).take(ks.len()).collect();
            renderer.push_planes(&planes);
        }
        nodes.push((node, renderer.finish_columns()));
    }
    Ok(SlabImage {
        dims,
        view: options.view,
        runs,
        nodes,
    })
}

/// Compose the slab images of workers that together cover every run of the view: the fold
/// tree's root from their nodes, column by column (natural layout), ready for
/// [`Renderer::finish_from`]. Errors when the parts disagree on dims or view or leave a run out.
pub fn compose(parts: &[SlabImage]) -> Result<Vec<SlabColumn>, VolumeError> {
    compose_owned(parts.to_vec())
}

/// [`compose`] taking the parts (no copy of their columns).
pub fn compose_owned(parts: Vec<SlabImage>) -> Result<Vec<SlabColumn>, VolumeError> {
    let Some(first) = parts.first() else {
        return Err(VolumeError::InvalidView("no slab images to compose".into()));
    };
    let (dims, view) = (first.dims, first.view);
    if let Some(bad) = parts.iter().find(|p| p.dims != dims || p.view != view) {
        return Err(VolumeError::InvalidView(format!(
            "slab images of different volumes or views ({:?} {:?} vs {:?} {:?})",
            dims, view, bad.dims, bad.view
        )));
    }
    let columns = dims.plane_len();
    let tree = FoldTree::new(bricks_along(dims.nz));
    let mut known: HashMap<FoldNode, Vec<SlabColumn>> = HashMap::new();
    for (node, cols) in parts.into_iter().flat_map(|p| p.nodes) {
        if cols.len() != columns || !tree.contains(node) {
            return Err(VolumeError::InvalidView(format!(
                "slab node {:?} with {} columns does not belong to a {}-run tree of {columns} columns",
                node.range(),
                cols.len(),
                tree.runs()
            )));
        }
        known.insert(node, cols);
    }
    let root = tree
        .root()
        .ok_or_else(|| VolumeError::InvalidView("a volume without planes".into()))?;
    // Every node is asked for at most once, so its columns can be moved out.
    tree.evaluate_node(root, &mut |node| known.remove(&node), &|mut front: Vec<
        SlabColumn,
    >,
                                                                back: Vec<
        SlabColumn,
    >| {
        for (a, &b) in front.iter_mut().zip(&back) {
            *a = a.then(b);
        }
        front
    })
    .ok_or_else(|| {
        VolumeError::InvalidView(format!(
            "the slab images do not cover all {} runs of the view",
            tree.runs()
        ))
    })
}

/// Columns in each block that a worker of [`super::render_source`] renders: the column state
/// (≈ 40 B each, 320 KiB) and one slab of 16 planes of their densities (32 KiB per plane) stay
/// in cache while the worker goes through all planes, so the positioned reads land in cache and
/// the kernel reads them from there. Smaller blocks were slower on the 512³ raw file and larger
/// ones no faster (bench `render`, `volume_512/render raw file`, and the whole-process log in
/// `benches/README.md`).
pub const WORKER_COLUMNS: usize = 8192;

/// Voxels a worker renders between two progress messages: each message wakes the thread that
/// reports progress, so they are sent per 4 Mi voxels rather than per slab.
const PROGRESS_VOXELS: usize = 1 << 22;

/// What a worker of [`render_concurrent_blocks`] tells the thread that started it.
enum WorkerNews {
    /// Voxels rendered since the last news (for progress).
    Voxels(usize),
    /// A finished block: its first natural column and its columns.
    Block(usize, Vec<SlabColumn>),
}

/// [`super::render_source`] for a source that several threads can read: the columns are cut
/// into blocks of [`WORKER_COLUMNS`]; `workers` threads take the blocks one after the other
/// (whoever is free takes the next), and each renders its block through the whole depth,
/// reading the block's part of every plane with positioned reads into its reused buffer
/// (conversion and the NaN/negative check happen right there, on cached data). A view along z
/// treats every column alone, so a block renders exactly as inside the whole plane: bit for bit
/// the single-threaded result, with nothing to compose. Each finished block goes to the calling
/// thread, which puts it into the shading inputs and frees it while the workers go on.
///
/// On any error (bad voxel, I/O) the caller re-reads sequentially so that the error reported
/// is exactly the sequential one (the first bad voxel in viewing order).
pub(super) fn render_concurrent(
    source: &dyn ConcurrentPlanes,
    dims: Dims,
    options: &RenderOptions,
    workers: usize,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<ShadeInputs, VolumeError> {
    render_concurrent_blocks(source, dims, options, workers, WORKER_COLUMNS, progress)
}

/// [`render_concurrent`] with `block` columns per block.
pub(super) fn render_concurrent_blocks(
    source: &dyn ConcurrentPlanes,
    dims: Dims,
    options: &RenderOptions,
    workers: usize,
    block: usize,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<ShadeInputs, VolumeError> {
    let plen = dims.plane_len();
    let block = block.clamp(1, plen.max(1));
    let blocks = plen.div_ceil(block);
    let workers = workers.clamp(1, blocks.max(1));
    let inner = RenderOptions {
        parallel: false,
        ..*options
    };
    // The readings' tables, built once (R(N) costs an expm1 per entry).
    let template = Renderer::for_steps(Dims::new(1, 1, dims.nz)?, inner, 0..0)?;
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let (tx, rx) = std::sync::mpsc::channel::<WorkerNews>();
    let (results, inputs): (Vec<Result<(), VolumeError>>, _) = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                let (tx, next, failed, template) = (tx.clone(), &next, &failed, &template);
                scope.spawn(move || {
                    let r = worker(source, dims, template, block, next, failed, &tx);
                    if r.is_err() {
                        failed.store(true, Ordering::Relaxed);
                    }
                    r
                })
            })
            .collect();
        drop(tx);
        // Made while the workers start (its arrays are written, so paged in, here).
        let mut inputs = ShadeInputs::new(dims, options);
        let mut voxels = 0;
        let mut reported = 0;
        for news in rx {
            match news {
                WorkerNews::Voxels(n) => {
                    voxels += n;
                    let planes = voxels / plen;
                    if planes >= reported + options.slab_planes.max(1) || planes == dims.nz {
                        reported = planes;
                        progress(planes, dims.nz);
                    }
                }
                WorkerNews::Block(first, columns) => inputs.put(first, columns),
            }
        }
        let results = handles
            .into_iter()
            .map(|h| {
                h.join().unwrap_or_else(|_| {
                    Err(VolumeError::InvalidView("a render worker panicked".into()))
                })
            })
            .collect();
        (results, inputs)
    });
    for r in results {
        r?;
    }
    // The blocks cut the columns into disjoint ranges, so all came in when all are filled.
    if inputs.filled() != inputs.len() {
        return Err(VolumeError::InvalidView(
            "the render workers left a column block out".into(),
        ));
    }
    Ok(inputs)
}

/// One worker of [`render_concurrent_blocks`]: takes the next free block until none is left,
/// renders it through every plane and sends it on.
fn worker(
    source: &dyn ConcurrentPlanes,
    dims: Dims,
    template: &Renderer,
    block: usize,
    next: &AtomicUsize,
    failed: &AtomicBool,
    news: &std::sync::mpsc::Sender<WorkerNews>,
) -> Result<(), VolumeError> {
    let plen = dims.plane_len();
    let options = template.options;
    let slab = options.slab_planes.max(1);
    let mut buffer = formats::aligned::AlignedBuffer::<f32>::zeroed(block.min(plen) * slab);
    let mut scratch = formats::aligned::AlignedBuffer::default();
    let (optics, floor) = template.optics();
    let whole = Dims::new(block.min(plen), 1, dims.nz)?;
    let mut renderer = Renderer::with_optics(whole, options, 0..dims.nz, optics, floor);
    let order: Vec<usize> = renderer.plane_order().collect();
    let mut unreported = 0;
    // The receiver lives until every worker is done, so sending cannot fail.
    loop {
        let b = next.fetch_add(1, Ordering::Relaxed);
        let first = b * block;
        if first >= plen {
            if unreported > 0 {
                let _ = news.send(WorkerNews::Voxels(unreported));
            }
            return Ok(());
        }
        let len = block.min(plen - first);
        // A view along z treats every column alone: a block of natural columns renders as a
        // volume of len × 1 columns (the same bits as inside the whole plane). The renderer
        // starts afresh for every block, in the same storage.
        renderer.restart_z(Dims::new(len, 1, dims.nz)?);
        // The fast kernel checks for NaN and negatives in its own pass over the densities.
        let kernel_checks = renderer.checks_densities();
        for ks in order.chunks(slab) {
            if failed.load(Ordering::Relaxed) {
                return Err(VolumeError::InvalidView(
                    "stopped: another worker failed".into(),
                ));
            }
            for (p, &k) in ks.iter().enumerate() {
                let out = &mut buffer[p * len..(p + 1) * len];
                if kernel_checks {
                    source.read_part_unchecked_at(k, first, &mut scratch, out)?;
                } else {
                    source.read_part_at(k, first, &mut scratch, out)?;
                }
            }
            let planes: Vec<&[f32]> = buffer.chunks_exact(len).take(ks.len()).collect();
            renderer.push_planes(&planes);
            if kernel_checks && renderer.saw_invalid_density() {
                // The caller reads again plane by plane, which names the first bad voxel.
                return Err(VolumeError::InvalidView(
                    "a NaN or negative density in a column block".into(),
                ));
            }
            unreported += len * ks.len();
            if unreported >= PROGRESS_VOXELS {
                let _ = news.send(WorkerNews::Voxels(std::mem::take(&mut unreported)));
            }
        }
        let _ = news.send(WorkerNews::Block(first, renderer.take_z_columns()));
    }
}
