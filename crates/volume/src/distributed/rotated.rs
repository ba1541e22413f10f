//! Rotated views over the ranks (method `exact`, light at the eye): sort-last compositing of
//! each ray's brick runs.
//!
//! * **Decomposition.** The same z-slabs as the axis-aligned views
//!   ([`super::axis::rank_bricks`]): rank r reads only planes [64·K0, min(64·K1, NZ)) of its
//!   bricks K0 … K1 − 1.
//! * **Marching.** Every rank marches every ray of the picture with the serial renderer's global
//!   ray cursor, jumped to where the ray enters its slab (the state the walk would reach, bit for
//!   bit) and skipping any other crossing outside it without data, and stops when the ray leaves
//!   the slab or hits a solid cube in it ([`march_exact_slab`]). A slab is convex and its faces
//!   are brick faces, so a ray's runs (maximal stretches in one 64³ brick) inside it are a
//!   contiguous stretch of the serial run sequence, with bit-identical crossings.
//! * **Direct-send by picture strips.** The picture's pixels (row-major) are cut into P strips;
//!   rank s owns strip s. In the pairwise exchange of the axis path each rank sends each
//!   partner its slab parts of the partner's strip ([`super::codec::encode_parts`]).
//! * **Composition.** A strip owner concatenates, per pixel, the parts in the order the ray
//!   meets the slabs (increasing rank if the ray's w_z ≥ 0, decreasing if < 0; with w_z = 0 only
//!   one slab holds the ray), truncates after the first run that carries a hit and folds them
//!   with the serial renderer's tree ([`compose_slab_rays`]): exactly the serial run sequence
//!   and tree, so the ray results are bit for bit the serial ones for every rank count.
//! * **Picture on rank 0.** Rank 0 gathers the composed ray results and runs the rest of the
//!   serial renderer ([`crate::rotated::picture_from_ray_results`]): the obstacle facets read the S of
//!   neighbouring pixels, available there after the gather, so no volume halo is needed.
//! * `--normals smooth`: rank 0 reads the solid voxels of every plane from its source once more
//!   ([`SolidMask::from_source`]) and shades the gathered rays with them, as the single process.
//! * `nearest` and a separate light are not distributed ([`refusal`]).

use std::time::Instant;

use formats::source::PlaneWindow;
use formats::{PlaneSource, Volume};

use super::axis::{exchange_partners, rank_planes, strip};
use super::codec::{RAY_BYTES, RankStats, decode_parts, decode_rays, encode_parts, encode_rays};
use super::comm::{Communicator, Tag};
use super::error::DistributedError;
use super::gather::{GatherReport, PartCodec, gather_on_rank_0};
use crate::normals::{Normals, SolidMask};
use crate::render::Rendering;
use crate::rotated::{
    Method, RayResult, RotatedOptions, SlabRay, compose_slab_rays, march_exact_slab,
    picture_from_ray_results_with_solid,
};
use crate::view::ViewGrid;

/// Why a rotated view is not distributed, if it is not: `nearest` (its resampling scatters
/// every voxel into the new lattice, so each rank would need an all-reduce of the whole turned
/// lattice) and a separate light (`separate_light`: the light field is a sweep through the whole
/// volume from the light's side).
pub fn refusal(method: Method, separate_light: bool) -> Option<String> {
    let what = if method == Method::Nearest {
        "--method nearest (its resampling needs every voxel of the turned lattice on every rank)"
    } else if separate_light {
        "a separate light (--light, --phase, --g: the light field is a sweep through the whole \
         volume from the light's side)"
    } else {
        return None;
    };
    Some(format!(
        "--mpi distributes axis-aligned views and rotated views by --method exact, shear-warp or \
         auto with the light at the eye; {what} is not distributed: run it without --mpi"
    ))
}

/// Compose a strip: `parts[r]` holds rank r's slab parts of the strip's pixels; the ranks are
/// taken in the order the rays meet their slabs (`descending`: the rays run toward −k).
/// Returns the ray results and the cubes the serial march crosses.
pub fn compose_strip_rays(
    parts: &[Vec<SlabRay>],
    pixels: usize,
    descending: bool,
    options: &RotatedOptions,
) -> Result<(Vec<RayResult>, u64), DistributedError> {
    if let Some(r) = parts.iter().position(|p| p.len() != pixels) {
        return Err(DistributedError::Malformed(format!(
            "rank {r} sent {} slab parts for a strip of {pixels} pixels",
            parts[r].len()
        )));
    }
    let mut samples = 0;
    let rays = (0..pixels)
        .map(|q| {
            let (ray, crossed) = if descending {
                compose_slab_rays(parts.iter().rev().map(|p| &p[q]), &options.readings)
            } else {
                compose_slab_rays(parts.iter().map(|p| &p[q]), &options.readings)
            };
            samples += crossed;
            ray
        })
        .collect();
    Ok((rays, samples))
}

/// This rank's part: its strip of the composed ray results (of a picture of `pixels` rays whose
/// rays run toward −k when `descending`), with its statistics.
pub fn rank_part(
    comm: &dyn Communicator,
    source: &mut dyn PlaneSource,
    options: &RotatedOptions,
    pixels: usize,
    descending: bool,
) -> Result<(Vec<RayResult>, RankStats), DistributedError> {
    let (rank, size) = (comm.rank(), comm.size());
    let dims = source.dims();
    let planes = rank_planes(rank, size, dims.nz);
    let mut stats = RankStats {
        planes_read: planes.len() as u64,
        ..Default::default()
    };
    let start = Instant::now();
    let parts = if planes.is_empty() {
        vec![SlabRay::MISSED; pixels]
    } else {
        let first = planes.start;
        let mut window = PlaneWindow::new(source, planes)?;
        let slab = Volume::read_from(&mut window)?;
        march_exact_slab(&slab, first, dims, options)?
    };
    if parts.len() != pixels {
        return Err(DistributedError::Malformed(format!(
            "{} rays marched for {pixels} pixels",
            parts.len()
        )));
    }
    stats.render_seconds = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let mine = strip(rank, size, pixels);
    let mut from_ranks: Vec<Vec<SlabRay>> = vec![Vec::new(); size];
    from_ranks[rank] = parts[mine.clone()].to_vec();
    for partner in exchange_partners(rank, size) {
        let mut message = Vec::new();
        encode_parts(&parts[strip(partner, size, pixels)], &mut message);
        stats.bytes_sent += message.len() as u64;
        let got = comm.exchange(partner, Tag::RayParts, &message)?;
        from_ranks[partner] = decode_parts(&got, mine.len())
            .map_err(|e| e.within(format!("slab parts from rank {partner}")))?;
    }
    drop(parts);
    let (rays, samples) = compose_strip_rays(&from_ranks, mine.len(), descending, options)?;
    stats.samples = samples;
    stats.exchange_seconds = start.elapsed().as_secs_f64();
    Ok((rays, stats))
}

/// What rank 0 has after a distributed rotated render.
#[derive(Debug, Clone)]
pub struct RotatedPicture {
    /// The picture, bit for bit the single process's.
    pub rendering: Rendering,
    /// Rays of the picture.
    pub rays: usize,
    /// Cubes the serial march crosses (summed over the strips).
    pub samples: u64,
    /// The ranks' statistics, the bytes gathered and the gather's seconds.
    pub report: GatherReport,
}

/// Render the rotated view `options` of `source` over the ranks of `comm` (module docs; method
/// `exact` with the light at the eye, else an error). Rank 0 gets the picture, every other rank
/// `None`.
pub fn render_rotated(
    comm: &dyn Communicator,
    source: &mut dyn PlaneSource,
    options: &RotatedOptions,
) -> Result<Option<RotatedPicture>, DistributedError> {
    let dims = source.dims();
    let grid = ViewGrid::new(dims, &options.view)?;
    let pixels = grid.rows * grid.cols;
    let descending = grid.w.z < 0.0;
    let (part, stats) = rank_part(comm, source, options, pixels, descending)?;
    let size = comm.size();
    let decode = |bytes: &[u8], r: usize| {
        let strip_rays = decode_rays(bytes)?;
        if strip_rays.len() != strip(r, size, pixels).len() {
            return Err(DistributedError::Malformed(format!(
                "{} rays for a strip of the wrong size",
                strip_rays.len()
            )));
        }
        Ok(strip_rays)
    };
    let codec = PartCodec {
        item_bytes: RAY_BYTES,
        encode: &encode_rays,
        decode: &decode,
    };
    let Some(gathered) = gather_on_rank_0(comm, stats, part, &codec)? else {
        return Ok(None);
    };
    // smooth normals: rank 0 reads every plane's solid voxels from its source once more
    let solid = match options.normals {
        Normals::Smooth => Some(SolidMask::from_source(source)?),
        Normals::Facets => None,
    };
    let rendering =
        picture_from_ray_results_with_solid(&gathered.parts, dims, options, solid.as_ref())?;
    Ok(Some(RotatedPicture {
        rendering,
        rays: gathered.parts.len(),
        samples: gathered.report.stats.iter().map(|s| s.samples).sum(),
        report: gathered.report,
    }))
}
