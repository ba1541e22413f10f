//! Shear-warp views over the ranks (`--method shear-warp`, light at the eye): slabs along the
//! principal axis, composed by strips of the intermediate image.
//!
//! * **Decomposition.** The view's runs (the 64-slice bricks of its principal axis, in view
//!   order) are split among the ranks as the axis path splits bricks ([`rank_bricks`]); rank r
//!   composites the fold-tree nodes within its runs
//!   ([`shear_warp::render_source_run_range`]). With principal axis k a rank reads only the
//!   planes of its slab; with i or j every plane holds slices of every slab, so every rank
//!   reads the whole volume (as the single process does) and composites only its slab.
//! * **Direct-send by strips.** The intermediate image's rows are cut into P strips; rank s
//!   owns strip s. In the pairwise exchange of the axis path each rank sends each partner its
//!   nodes' images cut to the partner's strip ([`wire::encode_part_rows`]).
//! * **Composition.** A strip owner folds its strip from every rank's nodes with the fold tree
//!   ([`shear_warp::fold_parts`]): the single process's fold pixel by pixel, so the bits are
//!   its bits for every rank count.
//! * **Picture on rank 0.** Rank 0 gathers the folded strips, stacks them and warps and shades
//!   the image ([`shear_warp::picture_from_image`]).

use std::time::Instant;

use formats::PlaneSource;

use super::axis::{exchange_partners, rank_bricks, strip};
use super::codec::RankStats;
use super::comm::{Communicator, Tag};
use super::error::DistributedError;
use super::gather::{GatherReport, PartCodec, gather_on_rank_0};
use crate::bricks::FoldTree;
use crate::normals::{Normals, SolidMask};
use crate::render::Rendering;
use crate::rotated::RotatedOptions;
use crate::shear_warp::composite::RayImage;
use crate::shear_warp::wire::{decode_part_sized, encode_part, encode_part_rows};
use crate::shear_warp::{
    self, ShearWarpPart, ShearWarpStats, fold_parts, image_size, picture_from_image_with_solid,
    run_count,
};

/// What rank 0 has after a distributed shear-warp render.
#[derive(Debug, Clone)]
pub struct ShearWarpPicture {
    /// The picture, bit for bit the single process's.
    pub rendering: Rendering,
    /// The render's statistics (samples summed over the ranks).
    pub stats: ShearWarpStats,
    /// The ranks' statistics, the bytes gathered and the gather's seconds.
    pub report: GatherReport,
}

/// Render the view `options` of `source` by shear-warp over the ranks of `comm` (module docs;
/// the light at the eye: a separate light is refused by [`super::rotated::refusal`]). Rank 0
/// gets the picture, every other rank `None`.
pub fn render_shear_warp(
    comm: &dyn Communicator,
    source: &mut dyn PlaneSource,
    options: &RotatedOptions,
) -> Result<Option<ShearWarpPicture>, DistributedError> {
    let (rank, size) = (comm.rank(), comm.size());
    let dims = source.dims();
    let runs = run_count(dims, options)?;
    let [width, height] = image_size(dims, options)?;
    let start = Instant::now();
    let streams = shear_warp::streams(dims, options)?;
    let part = shear_warp::render_source_run_range(source, options, rank_bricks(rank, size, runs))?;
    let mut stats = RankStats {
        planes_read: if streams {
            shear_warp::run_range_slices(dims, options, rank_bricks(rank, size, runs))?.len() as u64
        } else {
            dims.nz as u64
        },
        nodes: part.nodes.len() as u64,
        samples: part.samples,
        render_seconds: start.elapsed().as_secs_f64(),
        ..Default::default()
    };
    let start = Instant::now();
    let mine = strip(rank, size, height);
    let window = |p: &ShearWarpPart, rows: std::ops::Range<usize>| {
        let mut message = Vec::new();
        encode_part_rows(p, rows, &mut message);
        message
    };
    let mut received = Vec::with_capacity(size);
    received.push(decode_part_sized(
        &window(&part, mine.clone()),
        runs,
        [width, mine.len()],
    )?);
    for partner in exchange_partners(rank, size) {
        let message = window(&part, strip(partner, size, height));
        stats.bytes_sent += message.len() as u64;
        let got = comm.exchange(partner, Tag::SlabImages, &message)?;
        received.push(
            decode_part_sized(&got, runs, [width, mine.len()]).map_err(|e| {
                DistributedError::from(e).within(format!("slab images from rank {partner}"))
            })?,
        );
    }
    drop(part);
    let folded = fold_parts(received, runs, options.parallel)?
        .unwrap_or_else(|| RayImage::identity(width, mine.len()));
    stats.exchange_seconds = start.elapsed().as_secs_f64();
    // The folded strip goes to rank 0 as a part of one node, the root.
    let root = FoldTree::new(runs)
        .root()
        .ok_or_else(|| DistributedError::Malformed("a shear-warp view of no runs".into()))?;
    let strip_part = ShearWarpPart {
        runs,
        nodes: vec![(root, folded)],
        samples: stats.samples,
    };
    let encode = |parts: &[ShearWarpPart], out: &mut Vec<u8>| {
        for p in parts {
            encode_part(p, out);
        }
    };
    let decode = |bytes: &[u8], r: usize| -> Result<Vec<ShearWarpPart>, DistributedError> {
        Ok(vec![decode_part_sized(
            bytes,
            runs,
            [width, strip(r, size, height).len()],
        )?])
    };
    let codec = PartCodec {
        item_bytes: 20 * width * height.div_ceil(size),
        encode: &encode,
        decode: &decode,
    };
    let Some(gathered) = gather_on_rank_0(comm, stats, vec![strip_part], &codec)? else {
        return Ok(None);
    };
    let samples = gathered.report.stats.iter().map(|s| s.samples).sum();
    let strips: Vec<RayImage> = gathered
        .parts
        .into_iter()
        .flat_map(|p| p.nodes.into_iter().map(|(_, image)| image))
        .collect();
    let image = RayImage::stack(&strips);
    // smooth normals: rank 0 reads every plane's solid voxels from its source once more
    let solid = match options.normals {
        Normals::Smooth => Some(SolidMask::from_source(source)?),
        Normals::Facets => None,
    };
    let (rendering, stats) =
        picture_from_image_with_solid(&image, dims, options, samples, solid.as_ref())?;
    Ok(Some(ShearWarpPicture {
        rendering,
        stats,
        report: gathered.report,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distributed::run_in_process;
    use crate::rotated::Method;
    use crate::view::{Rotation, ViewSetup};
    use formats::{Dims, Volume};

    /// A volume of three 64-slice bricks along k (the last short), with obstacles in the middle
    /// one and every plane count.
    fn deep_volume() -> Volume {
        let dims = Dims::new(30, 26, 150).unwrap();
        let data = (0..dims.len())
            .map(|n| {
                let (i, j, k) = (n % 30, n / 30 % 26, n / (30 * 26));
                if (10..16).contains(&i) && (8..13).contains(&j) && (70..90).contains(&k) {
                    f32::INFINITY
                } else {
                    ((i * 7 + j * 3 + k * 5) % 11) as f32 * 1.5
                }
            })
            .collect();
        Volume::new(dims, data).unwrap()
    }

    fn bits(r: &Rendering) -> (Vec<u64>, Vec<u64>, Vec<u32>) {
        (
            r.intensity.iter().map(|x| x.to_bits()).collect(),
            r.particles.iter().map(|x| x.to_bits()).collect(),
            r.surface.clone(),
        )
    }

    /// Any rank count gives the single process's picture bit for bit, through the real
    /// exchange and gather: k principal both ways (each rank reading only its slab's planes)
    /// and i principal (every rank reading the volume).
    #[test]
    fn any_rank_count_gives_the_single_process_bits() {
        let vol = deep_volume();
        for (yaw, pitch) in [(30.0, 20.0), (170.0, -10.0), (80.0, 10.0)] {
            let options = RotatedOptions {
                view: ViewSetup {
                    rotation: Rotation {
                        yaw,
                        pitch,
                        roll: 0.0,
                    },
                    ..Default::default()
                },
                method: Method::ShearWarp,
                ..Default::default()
            };
            let (single, _) =
                shear_warp::render_shear_warp_source(&mut vol.planes(), &options).unwrap();
            let streams = shear_warp::streams(vol.dims(), &options).unwrap();
            for ranks in 1..=5 {
                let pictures = run_in_process(ranks, |comm| {
                    render_shear_warp(&comm, &mut vol.planes(), &options).unwrap()
                });
                assert!(pictures[1..].iter().all(Option::is_none));
                let picture = pictures.into_iter().next().flatten().unwrap();
                assert_eq!(
                    bits(&picture.rendering),
                    bits(&single),
                    "yaw {yaw} pitch {pitch}, {ranks} ranks"
                );
                let planes: u64 = picture.report.stats.iter().map(|s| s.planes_read).sum();
                if streams {
                    assert_eq!(planes, 150, "every plane read by one rank");
                } else {
                    assert_eq!(planes, 150 * ranks as u64);
                }
            }
        }
    }

    /// `--normals smooth` by shear-warp over the ranks: the single process's smooth picture.
    #[test]
    fn smooth_normals_over_the_ranks_equal_the_single_process() {
        let vol = deep_volume();
        let options = RotatedOptions {
            view: ViewSetup {
                rotation: Rotation {
                    yaw: 30.0,
                    pitch: 20.0,
                    roll: 0.0,
                },
                ..Default::default()
            },
            method: Method::ShearWarp,
            normals: Normals::Smooth,
            ..Default::default()
        };
        let (single, _) =
            shear_warp::render_shear_warp_source(&mut vol.planes(), &options).unwrap();
        let (facets, _) = shear_warp::render_shear_warp_source(
            &mut vol.planes(),
            &RotatedOptions {
                normals: Normals::Facets,
                ..options
            },
        )
        .unwrap();
        assert!(bits(&single) != bits(&facets));
        for ranks in [1, 2, 4] {
            let pictures = run_in_process(ranks, |comm| {
                render_shear_warp(&comm, &mut vol.planes(), &options).unwrap()
            });
            let picture = pictures.into_iter().next().flatten().unwrap();
            assert_eq!(bits(&picture.rendering), bits(&single), "{ranks} ranks");
        }
    }

    /// A rank that sends a strip of the wrong size is an error naming it, not a picture.
    #[test]
    fn a_malformed_strip_is_an_error() {
        let options = RotatedOptions {
            method: Method::ShearWarp,
            ..Default::default()
        };
        let dims = Dims::new(8, 8, 8).unwrap();
        let [width, height] = image_size(dims, &options).unwrap();
        let runs = run_count(dims, &options).unwrap();
        let part = ShearWarpPart {
            runs,
            nodes: vec![(
                FoldTree::new(runs).root().unwrap(),
                RayImage::identity(width, height + 1),
            )],
            samples: 0,
        };
        let mut bytes = Vec::new();
        encode_part(&part, &mut bytes);
        assert!(decode_part_sized(&bytes, runs, [width, height]).is_err());
    }
}
