//! `volume --mpi`: sort-last compositing of axis-aligned views over the ranks (issue 14,
//! deliverable 1; docs/mpi.md).
//!
//! * **Decomposition.** The volume's planes are cut into the fixed 64-plane z-bricks of
//!   `volume::bricks` (B = ⌈NZ/64⌉). Rank r of P owns bricks ⌊rB/P⌋ … ⌊(r+1)B/P⌋ − 1, a
//!   contiguous k-slab fixed by brick index; ranks beyond the brick count own none, idle while
//!   the others render, and still own a picture strip. A rank reads only its own planes (raw
//!   files seek to them; the synthetic plume and VTK/PLOT3D files are built or read whole by
//!   their readers on every rank).
//! * **Along ±z** every column crosses every brick: run q of a column is its part in the q-th
//!   brick from the eye. The runs are combined by the fixed binary-counter tree
//!   (`volume::bricks::FoldTree` over B runs), the same tree the single-process renderer folds,
//!   so the picture is bit for bit the same for every rank count. A rank computes the maximal
//!   complete tree nodes inside its run range (`FoldTree::nodes_within`) with
//!   `volume::render::slab::render_brick_range`, reading only its planes.
//! * **Direct-send by picture strips.** The display's columns are cut into P strips; rank s
//!   owns strip s. In a pairwise exchange (partner = r XOR d for d = 1 … 2^⌈log₂P⌉ − 1) every
//!   rank sends each partner that partner's strip of all its nodes (28 bytes per column and
//!   node: R, T, B as f64 and the hit depth as u32) and receives its own strip of the partner's
//!   nodes. Each strip owner then evaluates the tree for its strip (`FoldTree::evaluate_node`)
//!   and sends the composed strip to rank 0 (28 bytes per column).
//! * **Obstacle shading on rank 0.** Rank 0 shades the obstacle surface on the whole composed
//!   S map (`Renderer::finish_from`): a facet reads the depths S of the ±2 neighbouring columns
//!   in both display directions (the report's 5 rows held), so strip-distributed shading would
//!   need a halo of 2 display rows of S from each neighbouring strip; on one rank it needs none.
//! * **Along ±x / ±y** a column lies inside one plane, so a k-slab holds whole columns: each
//!   rank renders its planes' columns completely and rank 0 gathers them (no compositing).
//! * Rotated views (`--rotate`, `--view-dir`; method `exact`, light at the eye) go to
//!   [`super::rotated`] (same z-slabs, each ray's brick runs composed per pixel);
//!   `--method nearest` and a separate light (`--light`) under `--mpi` are an error
//!   ([`super::rotated::refusal`]).

use std::collections::HashMap;
use std::time::Instant;

use anyhow::{Context, bail};
use formats::source::PlaneSource;
use volume::Dims;
use volume::bricks::{BRICK_EDGE, FoldNode, FoldTree, bricks_along};
use volume::display::DisplayImage;
use volume::error::VolumeError;
use volume::particles::{ColumnSegment, SlabColumn};
use volume::render::{Axis, RenderOptions, Renderer, slab};

use super::comm::{Ranks, tag};
use crate::cmd::volume::{self as volume_cmd, VolumeArgs};

/// Bytes of one column on the wire: R, T, B (f64 each) and the hit depth (u32, `u32::MAX` for
/// none).
pub const COLUMN_BYTES: usize = 28;

/// The wire form of a hit-free column's depth.
const NO_HIT_WIRE: u32 = u32::MAX;

/// Append `columns` in the wire form ([`COLUMN_BYTES`] each, little-endian).
pub fn encode_columns(columns: &[SlabColumn], out: &mut Vec<u8>) {
    out.reserve(columns.len() * COLUMN_BYTES);
    for c in columns {
        out.extend_from_slice(&c.segment.reflected.to_le_bytes());
        out.extend_from_slice(&c.segment.transmitted.to_le_bytes());
        out.extend_from_slice(&c.segment.returned.to_le_bytes());
        out.extend_from_slice(&c.hit.unwrap_or(NO_HIT_WIRE).to_le_bytes());
    }
}

/// Read columns in the wire form; `bytes` must hold a whole number of them.
pub fn decode_columns(bytes: &[u8]) -> anyhow::Result<Vec<SlabColumn>> {
    if !bytes.len().is_multiple_of(COLUMN_BYTES) {
        bail!(
            "a column message of {} bytes is not a whole number of {COLUMN_BYTES}-byte columns",
            bytes.len()
        );
    }
    Ok(bytes
        .chunks_exact(COLUMN_BYTES)
        .map(|c| {
            let f = |i: usize| {
                let mut b = [0u8; 8];
                b.copy_from_slice(&c[i..i + 8]);
                f64::from_le_bytes(b)
            };
            let hit = u32::from_le_bytes([c[24], c[25], c[26], c[27]]);
            SlabColumn {
                segment: ColumnSegment {
                    reflected: f(0),
                    transmitted: f(8),
                    returned: f(16),
                },
                hit: (hit != NO_HIT_WIRE).then_some(hit),
            }
        })
        .collect())
}

/// The z-bricks of rank `rank` of `ranks` over `bricks` bricks: ⌊rB/P⌋ … ⌊(r+1)B/P⌋ (balanced,
/// contiguous, empty for some ranks when P > B).
pub fn rank_bricks(rank: usize, ranks: usize, bricks: usize) -> std::ops::Range<usize> {
    rank * bricks / ranks..(rank + 1) * bricks / ranks
}

/// Display column strip `strip` of `ranks` over `columns` columns (natural layout).
pub fn strip(strip: usize, ranks: usize, columns: usize) -> std::ops::Range<usize> {
    strip * columns / ranks..(strip + 1) * columns / ranks
}

/// Planes `first …` of a source, seen as a volume of `dims.nz` planes.
pub(super) struct PlaneWindow<'a> {
    /// The whole source.
    pub(super) inner: &'a mut dyn PlaneSource,
    /// Its plane that is plane 0 of the window.
    pub(super) first: usize,
    /// The window's dimensions.
    pub(super) dims: Dims,
}

impl PlaneSource for PlaneWindow<'_> {
    fn dims(&self) -> Dims {
        self.dims
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), formats::FormatError> {
        self.inner.read_plane(self.first + k, out)
    }
}

/// Render planes `planes` of `source` as a sub-volume and return its columns (natural layout
/// of the sub-volume, which along ±x/±y is the whole volume's from column planes.start·L).
fn render_window(
    source: &mut dyn PlaneSource,
    options: &RenderOptions,
    planes: std::ops::Range<usize>,
) -> Result<Vec<SlabColumn>, VolumeError> {
    let full = source.dims();
    let dims = Dims::new(full.nx, full.ny, planes.len())?;
    let mut window = PlaneWindow {
        inner: source,
        first: planes.start,
        dims,
    };
    let mut renderer = Renderer::new(dims, *options)?;
    let slab = options.slab_planes.max(1);
    let plen = dims.plane_len();
    let mut buffer = vec![0.0f32; plen * slab];
    let order: Vec<usize> = renderer.plane_order().collect();
    for ks in order.chunks(slab) {
        for (p, &k) in ks.iter().enumerate() {
            window.read_plane(k, &mut buffer[p * plen..(p + 1) * plen])?;
        }
        let refs: Vec<&[f32]> = buffer.chunks_exact(plen).take(ks.len()).collect();
        renderer.push_planes(&refs);
    }
    Ok(renderer.finish_columns())
}

/// The planes of the bricks `bricks` along an axis of `nz` planes.
pub(super) fn brick_planes(bricks: std::ops::Range<usize>, nz: usize) -> std::ops::Range<usize> {
    (bricks.start * BRICK_EDGE).min(nz)..(bricks.end * BRICK_EDGE).min(nz)
}

/// What one rank did, sent to rank 0 with its composed strip (both `volume --mpi` paths; each
/// fills the counters that apply to it).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct RankStats {
    /// Planes of the volume this rank read.
    pub(super) planes_read: u64,
    /// Fold-tree nodes this rank rendered (axis-aligned views along z).
    pub(super) nodes: u64,
    /// Cubes of the serial march in this rank's composed strip (rotated views).
    pub(super) samples: u64,
    /// Bytes this rank sent in the exchange.
    pub(super) bytes_sent: u64,
    /// Seconds reading and rendering (or marching).
    pub(super) render_seconds: f64,
    /// Seconds of the exchange and the strip's composition.
    pub(super) exchange_seconds: f64,
}

impl RankStats {
    /// Bytes of the wire form.
    pub(super) const BYTES: usize = 48;

    fn encode(&self, out: &mut Vec<u8>) {
        for w in [self.planes_read, self.nodes, self.samples, self.bytes_sent] {
            out.extend_from_slice(&w.to_le_bytes());
        }
        out.extend_from_slice(&self.render_seconds.to_le_bytes());
        out.extend_from_slice(&self.exchange_seconds.to_le_bytes());
    }

    fn decode(b: &[u8]) -> anyhow::Result<Self> {
        let word = |i: usize| -> anyhow::Result<[u8; 8]> {
            b.get(i * 8..i * 8 + 8)
                .and_then(|w| w.try_into().ok())
                .context("a rank's statistics are cut short")
        };
        Ok(Self {
            planes_read: u64::from_le_bytes(word(0)?),
            nodes: u64::from_le_bytes(word(1)?),
            samples: u64::from_le_bytes(word(2)?),
            bytes_sent: u64::from_le_bytes(word(3)?),
            render_seconds: f64::from_le_bytes(word(4)?),
            exchange_seconds: f64::from_le_bytes(word(5)?),
        })
    }
}

/// Everything rank 0 gathers: the ranks' parts joined in rank order, their statistics, the
/// bytes received and the seconds the gather took.
pub(super) struct Gathered<T> {
    pub(super) parts: Vec<T>,
    pub(super) stats: Vec<RankStats>,
    pub(super) bytes: u64,
    pub(super) seconds: f64,
}

/// Send this rank's statistics and part to rank 0 (`encode` writes the part's wire form;
/// `decode(bytes, rank)` reads one, checking what it must). Rank 0 gets [`Gathered`]; every other
/// rank gets None once its message is sent. A malformed part is fatal for the job.
pub(super) fn gather_on_rank_0<T: Clone>(
    ranks: &Ranks,
    stats: RankStats,
    part: Vec<T>,
    item_bytes: usize,
    encode: impl Fn(&[T], &mut Vec<u8>),
    decode: impl Fn(&[u8], usize) -> anyhow::Result<Vec<T>>,
) -> Option<Gathered<T>> {
    let start = Instant::now();
    if ranks.rank != 0 {
        let mut message = Vec::with_capacity(RankStats::BYTES + part.len() * item_bytes);
        stats.encode(&mut message);
        encode(&part, &mut message);
        ranks.send(0, tag::GATHER, &message);
        return None;
    }
    let mut gathered = Gathered {
        parts: part,
        stats: vec![stats],
        bytes: 0,
        seconds: 0.0,
    };
    for r in 1..ranks.size {
        let got = ranks.receive(r, tag::GATHER);
        gathered.bytes += got.len() as u64;
        let (s, part) = (|| {
            let s = RankStats::decode(&got)?;
            Ok::<_, anyhow::Error>((s, decode(&got[RankStats::BYTES..], r)?))
        })()
        .with_context(|| format!("the part of rank {r}"))
        .unwrap_or_else(|e| ranks.fail(e));
        gathered.stats.push(s);
        gathered.parts.extend_from_slice(&part);
    }
    gathered.seconds = start.elapsed().as_secs_f64();
    Some(gathered)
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
) -> anyhow::Result<()> {
    let got = decode_columns(bytes)?;
    if got.len() != nodes.len() * strip_len {
        bail!(
            "{} columns; expected {} nodes × {strip_len} columns",
            got.len(),
            nodes.len()
        );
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
) -> anyhow::Result<Vec<SlabColumn>> {
    let root = tree.root().context("a volume has at least one brick")?;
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
    .context("the ranks' tree nodes do not cover every brick")
}

/// This rank's part: along ±z its strip of the composed columns, along ±x/±y the columns of its
/// planes; with its statistics.
fn rank_part(
    ranks: &Ranks,
    source: &mut dyn PlaneSource,
    options: &RenderOptions,
) -> anyhow::Result<(Vec<SlabColumn>, RankStats)> {
    let dims = source.dims();
    let bricks = bricks_along(dims.nz);
    let mine = rank_bricks(ranks.rank, ranks.size, bricks);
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
            rank_bricks(r, ranks.size, bricks),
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
    if my_nodes != nodes_of(ranks.rank) {
        bail!(
            "rank {}: the renderer's tree nodes are not the fold tree's",
            ranks.rank
        );
    }
    stats.nodes = my_nodes.len() as u64;
    stats.planes_read = brick_planes(mine, dims.nz).len() as u64;
    stats.render_seconds = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let columns = dims.plane_len();
    let mine_strip = strip(ranks.rank, ranks.size, columns);
    // my strip of every node, mine and (after the exchange) everyone's
    let mut known: HashMap<FoldNode, Vec<SlabColumn>> = my_nodes
        .iter()
        .zip(&values)
        .map(|(&n, v)| (n, v[mine_strip.clone()].to_vec()))
        .collect();
    for d in 1..ranks.size.next_power_of_two() {
        let partner = ranks.rank ^ d;
        if partner >= ranks.size {
            continue;
        }
        let message = strip_message(&values, strip(partner, ranks.size, columns));
        stats.bytes_sent += message.len() as u64;
        let got = ranks.exchange(partner, tag::STRIP, &message);
        read_strip_message(&got, &nodes_of(partner), mine_strip.len(), &mut known)
            .with_context(|| format!("strips from rank {partner}"))?;
    }
    drop(values);
    let composed = compose_strip(&tree, known)?;
    stats.exchange_seconds = start.elapsed().as_secs_f64();
    Ok((composed, stats))
}

/// Run `tunnelvis volume --mpi`.
pub fn run(args: VolumeArgs) -> anyhow::Result<()> {
    if args.chapter5.active() {
        if let Some(refusal) = super::rotated::refusal(&args) {
            bail!(refusal);
        }
        return super::rotated::run(args);
    }
    let ranks = Ranks::init()?;
    let prepared = (|| {
        let (ext, destination) = volume_cmd::check_output_and_flags(&args)?;
        let readings = args.readings();
        readings.validate()?;
        let source = volume_cmd::open_source(&args)?;
        volume_cmd::check_picture(&args, source.dims(), &ext)?;
        Ok((ext, destination, readings, source))
    })();
    let (ext, destination, readings, mut source) = ranks.agree(prepared)?;
    let dims = source.dims();
    let options = RenderOptions {
        readings,
        view: args.view_axis,
        ..Default::default()
    };
    let start = Instant::now();
    let (part, stats) =
        rank_part(&ranks, source.as_mut(), &options).unwrap_or_else(|e| ranks.fail(e));
    let Some(gathered) = gather_on_rank_0(
        &ranks,
        stats,
        part,
        COLUMN_BYTES,
        encode_columns,
        |bytes, _| decode_columns(bytes),
    ) else {
        return ranks.agree(Ok(()));
    };
    let written = (|| {
        let rendering = Renderer::finish_from(dims, &options, &gathered.parts)?;
        let seconds = start.elapsed().as_secs_f64();
        let image = DisplayImage::from_rendering(&rendering);
        let rate = format!(
            "{:.1} Mvoxel/s",
            dims.len() as f64 / seconds.max(1e-9) / 1e6
        );
        eprintln!(
            "{}",
            volume_cmd::render_summary(dims, &rendering, seconds, &rate)
        );
        eprintln!(
            "{}",
            mpi_summary(
                &options,
                dims,
                ranks.size,
                &gathered.stats,
                gathered.bytes,
                gathered.seconds
            )
        );
        volume_cmd::write_picture(&args, &ext, &destination, &image)
    })();
    ranks.agree(written)
}

/// The `volume --mpi:` line: decomposition, bytes and times of the slowest rank.
fn mpi_summary(
    options: &RenderOptions,
    dims: Dims,
    ranks: usize,
    stats: &[RankStats],
    gathered: u64,
    gather_seconds: f64,
) -> String {
    let max = |f: &dyn Fn(&RankStats) -> f64| stats.iter().map(f).fold(0.0, f64::max);
    let bricks = bricks_along(dims.nz);
    let mib = |b: f64| b / (1024.0 * 1024.0);
    let how = if options.view.axis == Axis::Z {
        format!(
            "direct-send by {ranks} strips, ≤ {} tree nodes per rank, ≤ {:.2} MiB sent per rank",
            max(&|s| s.nodes as f64),
            mib(max(&|s| s.bytes_sent as f64))
        )
    } else {
        "whole columns per k-slab, gathered".to_string()
    };
    format!(
        "volume --mpi: {ranks} ranks over {bricks} z-bricks of {BRICK_EDGE} planes \
         (≤ {} planes read per rank); {how}; gather {:.2} MiB to rank 0; slowest rank: \
         render {:.3} s, exchange + compose {:.3} s; gather {:.3} s",
        max(&|s| s.planes_read as f64),
        mib(gathered as f64),
        max(&|s| s.render_seconds),
        max(&|s| s.exchange_seconds),
        gather_seconds
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_round_trip_through_the_wire_form() {
        let columns = vec![
            SlabColumn::IDENTITY,
            SlabColumn {
                segment: ColumnSegment {
                    reflected: 0.123_456_789_012_345_6,
                    transmitted: 1e-300,
                    returned: 0.5,
                },
                hit: Some(0),
            },
            SlabColumn {
                segment: ColumnSegment {
                    reflected: f64::MIN_POSITIVE,
                    transmitted: 0.999,
                    returned: 1.0,
                },
                hit: Some(4_000_000_000),
            },
        ];
        let mut bytes = Vec::new();
        encode_columns(&columns, &mut bytes);
        assert_eq!(bytes.len(), columns.len() * COLUMN_BYTES);
        assert_eq!(decode_columns(&bytes).unwrap(), columns);
        assert!(decode_columns(&bytes[1..]).is_err());
    }

    #[test]
    fn bricks_and_strips_cover_everything_once_for_every_rank_count() {
        for bricks in 1..40 {
            for ranks in 1..20 {
                let mut next = 0;
                for r in 0..ranks {
                    let b = rank_bricks(r, ranks, bricks);
                    assert_eq!(b.start, next);
                    assert!(b.len() <= bricks.div_ceil(ranks));
                    next = b.end;
                    let s = strip(r, ranks, 1000);
                    assert!(s.len() <= 1000usize.div_ceil(ranks));
                }
                assert_eq!(next, bricks);
                // the ranks' tree nodes partition the runs, seen from either end
                let tree = FoldTree::new(bricks);
                let nz = bricks * BRICK_EDGE - 7;
                for reversed in [false, true] {
                    let mut runs: Vec<usize> = (0..ranks)
                        .flat_map(|r| {
                            tree.nodes_within(slab::runs_of_bricks(
                                nz,
                                reversed,
                                rank_bricks(r, ranks, bricks),
                            ))
                        })
                        .flat_map(|n| n.range())
                        .collect();
                    runs.sort_unstable();
                    assert_eq!(runs, (0..bricks).collect::<Vec<_>>());
                }
            }
        }
    }

    /// A 37×23×333 volume (6 bricks, the last short) of awkward densities with obstacles in
    /// several bricks.
    fn deep_volume() -> formats::source::Volume {
        let dims = Dims::new(37, 23, 333).unwrap();
        let data = (0..dims.len())
            .map(|n| {
                let (i, j, k) = (n % 37, (n / 37) % 23, n / (37 * 23));
                let h = (n as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
                if (i + 2 * j) % 29 == 3 && k % 70 == 65 || h.is_multiple_of(4001) {
                    f32::INFINITY
                } else {
                    (h % 997) as f32 * 0.0371 + (k % 7) as f32 * 0.3
                }
            })
            .collect();
        formats::source::Volume::new(dims, data).unwrap()
    }

    /// `volume --mpi`'s decomposition and exchange run in one process: every rank renders its
    /// bricks, every strip owner reads the others' strip messages and composes.
    fn simulate(
        v: &formats::source::Volume,
        options: &RenderOptions,
        ranks: usize,
    ) -> Vec<SlabColumn> {
        let dims = v.dims();
        let bricks = bricks_along(dims.nz);
        let tree = FoldTree::new(bricks);
        let parts: Vec<(Vec<FoldNode>, Vec<Vec<SlabColumn>>)> = (0..ranks)
            .map(|r| {
                let mine = rank_bricks(r, ranks, bricks);
                if mine.is_empty() {
                    return (Vec::new(), Vec::new());
                }
                let mut source = v.clone();
                slab::render_brick_range(&mut source, mine, options)
                    .unwrap()
                    .nodes
                    .into_iter()
                    .unzip()
            })
            .collect();
        let columns = dims.plane_len();
        let mut out = Vec::new();
        for s in 0..ranks {
            let own = strip(s, ranks, columns);
            let mut known = HashMap::new();
            for (nodes, values) in &parts {
                let message = strip_message(values, own.clone());
                read_strip_message(&message, nodes, own.len(), &mut known).unwrap();
            }
            out.extend(compose_strip(&tree, known).unwrap());
        }
        out
    }

    fn serial_columns(v: &formats::source::Volume, options: &RenderOptions) -> Vec<SlabColumn> {
        let mut renderer = Renderer::new(v.dims(), *options).unwrap();
        let order: Vec<usize> = renderer.plane_order().collect();
        for k in order {
            renderer.push_planes(&[v.plane(k)]);
        }
        renderer.finish_columns()
    }

    #[test]
    fn strip_exchange_composes_the_serial_columns_bit_for_bit() {
        let v = deep_volume();
        for (reversed, return_attenuation) in [(false, false), (true, true), (true, false)] {
            let mut options = RenderOptions::default();
            options.view.reversed = reversed;
            options.readings.return_attenuation = return_attenuation;
            let serial = serial_columns(&v, &options);
            for ranks in [1, 2, 3, 4, 5, 6, 9] {
                assert!(
                    simulate(&v, &options, ranks) == serial,
                    "{ranks} ranks, reversed {reversed}, A3 {return_attenuation}"
                );
            }
        }
        // The check can fail: folding the same six bricks left to right instead of by the tree
        // changes some column's bits.
        let options = RenderOptions::default();
        let serial = serial_columns(&v, &options);
        let mut source = v.clone();
        let leaves = slab::render_brick_range(&mut source, 0..6, &options).unwrap();
        assert_eq!(leaves.nodes.len(), 1, "one rank owns the whole tree");
        let per_brick: Vec<Vec<SlabColumn>> = (0..6)
            .map(|b| {
                let mut source = v.clone();
                let part = slab::render_brick_range(&mut source, b..b + 1, &options).unwrap();
                part.nodes.into_iter().next().unwrap().1
            })
            .collect();
        let left_fold: Vec<SlabColumn> = (0..serial.len())
            .map(|c| {
                per_brick
                    .iter()
                    .fold(SlabColumn::IDENTITY, |acc, b| acc.then(b[c]))
            })
            .collect();
        assert!(
            left_fold != serial,
            "the left fold happens to equal the tree"
        );
    }
}
