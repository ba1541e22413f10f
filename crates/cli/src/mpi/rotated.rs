//! `volume --mpi` of rotated views (`--rotate`, `--view-dir`; method `exact`, light at the eye):
//! sort-last compositing of each ray's brick runs over the ranks (issue 14, deliverable 1;
//! docs/mpi.md, "Rotated views").
//!
//! * **Decomposition.** The same z-slabs as the axis-aligned views
//!   ([`super::composite::rank_bricks`]): rank r reads only planes
//!   [64·K0, min(64·K1, NZ)) of its bricks K0 … K1 − 1 (raw files seek to them; the synthetic
//!   plume and VTK/PLOT3D files are built or read whole by their readers, as on the axis path).
//! * **Marching.** Every rank marches every ray of the picture with the serial renderer's global
//!   `RayCursor`, jumped to where the ray enters its slab (`RayCursor::skip_to_plane`: the
//!   state the walk would reach, bit for bit) and skipping any other crossing outside it
//!   without data, and stops when the ray
//!   leaves the slab or hits a solid cube in it (`volume::rotated::march_exact_slab`). A slab
//!   is convex and its faces are brick faces, so a ray's runs (maximal stretches in one 64³
//!   brick) inside it are a contiguous stretch of the serial run sequence, with bit-identical
//!   crossings.
//! * **Direct-send by picture strips.** The picture's pixels (row-major) are cut into P strips;
//!   rank s owns strip s. In the pairwise exchange of the axis path each rank sends each
//!   partner its slab parts of the partner's strip, in the wire form of [`encode_parts`].
//! * **Composition.** A strip owner concatenates, per pixel, the parts in the order the ray meets
//!   the slabs (increasing rank if the ray's w_z ≥ 0, decreasing if < 0; with w_z = 0 only one
//!   slab holds the ray), truncates after the first run that carries a hit and folds them with
//!   `TreeFold` (`volume::rotated::compose_slab_rays`): exactly the serial run sequence and
//!   tree, so the ray results are bit for bit the serial ones for every rank count.
//! * **Picture on rank 0.** Rank 0 gathers the composed ray results and runs the rest of the
//!   serial renderer (`volume::rotated::picture_from_ray_results`): the obstacle facets read the
//!   S of neighbouring pixels, available there after the gather, so no volume halo is needed.
//! * `--method nearest` and a separate light (`--light`) are refused ([`refusal`]).

use std::time::Instant;

use anyhow::{Context, bail};
use formats::source::PlaneSource;
use volume::Volume;
use volume::bricks::bricks_along;
use volume::display::DisplayImage;
use volume::particles::SlabColumn;
use volume::rotated::{
    RayResult, RotatedOptions, SlabRay, compose_slab_rays, march_exact_slab,
    picture_from_ray_results,
};

use super::comm::{Ranks, tag};
use super::composite::{
    COLUMN_BYTES, PlaneWindow, RankStats, brick_planes, decode_columns, encode_columns,
    gather_on_rank_0, rank_bricks, strip,
};
use crate::cmd::volume::{self as volume_cmd, VolumeArgs};
use crate::cmd::volume_view::MethodArg;

/// The error for what `--mpi` does not distribute among the rotated views, if `args` ask for
/// it: `--method nearest` (its resampling scatters every voxel into the new lattice, so each
/// rank would need an all-reduce of the whole turned lattice) and a separate light (`--light`,
/// `--phase`, `--g`: the light field is a sweep through the whole volume from the light's side).
pub fn refusal(args: &VolumeArgs) -> Option<String> {
    let v = &args.chapter5;
    let what = if v.method == MethodArg::Nearest {
        "--method nearest (its resampling needs every voxel of the turned lattice on every rank)"
    } else if v.light.is_some() || v.phase.is_some() || v.g.is_some() {
        "a separate light (--light, --phase, --g: the light field is a sweep through the whole \
         volume from the light's side)"
    } else {
        return None;
    };
    Some(format!(
        "--mpi distributes axis-aligned views and rotated views by --method exact with the light \
         at the eye; {what} is not distributed: run it without --mpi"
    ))
}

/// Bytes of a pixel's part on the wire besides its runs: the run count (u32), the hit distance
/// (f64, +∞ for none) and the cubes crossed in the slab (u64).
pub const PART_FIXED_BYTES: usize = 4 + 8 + 8;

/// Append the slab parts `parts` (one per pixel, in picture order) in the wire form, all
/// little-endian: per pixel the run count n (u32), n runs of [`COLUMN_BYTES`] each (R, T, B as
/// f64 and the hit marker as u32, `u32::MAX` for none: [`encode_columns`]), the hit distance
/// (f64) and the cubes crossed (u64).
pub fn encode_parts(parts: &[SlabRay], out: &mut Vec<u8>) {
    out.reserve(
        parts
            .iter()
            .map(|p| PART_FIXED_BYTES + p.runs.len() * COLUMN_BYTES)
            .sum(),
    );
    for p in parts {
        out.extend_from_slice(&(p.runs.len() as u32).to_le_bytes());
        encode_columns(&p.runs, out);
        out.extend_from_slice(&p.hit.to_le_bytes());
        out.extend_from_slice(&p.crossings.to_le_bytes());
    }
}

/// Read `pixels` slab parts in the wire form of [`encode_parts`]; the bytes must hold exactly
/// them.
pub fn decode_parts(bytes: &[u8], pixels: usize) -> anyhow::Result<Vec<SlabRay>> {
    let mut at = 0usize;
    let mut take = |n: usize| -> anyhow::Result<&[u8]> {
        let piece = bytes
            .get(at..at + n)
            .context("a message of slab parts is cut short")?;
        at += n;
        Ok(piece)
    };
    let mut out = Vec::with_capacity(pixels);
    for _ in 0..pixels {
        let count = u32::from_le_bytes(take(4)?.try_into()?) as usize;
        let runs: Vec<SlabColumn> = decode_columns(take(count * COLUMN_BYTES)?)?;
        let hit = f64::from_le_bytes(take(8)?.try_into()?);
        let crossings = u64::from_le_bytes(take(8)?.try_into()?);
        out.push(SlabRay {
            runs,
            hit,
            crossings,
        });
    }
    if at != bytes.len() {
        bail!(
            "a message of slab parts has {} bytes after its {pixels} pixels",
            bytes.len() - at
        );
    }
    Ok(out)
}

/// Bytes of one composed ray result on the wire: ΣIᵣ, hit distance and surface light (f64).
pub const RAY_BYTES: usize = 24;

/// Append ray results in the wire form ([`RAY_BYTES`] each, little-endian).
pub fn encode_rays(rays: &[RayResult], out: &mut Vec<u8>) {
    for r in rays {
        out.extend_from_slice(&r.reflected.to_le_bytes());
        out.extend_from_slice(&r.hit.to_le_bytes());
        out.extend_from_slice(&r.surface_light.to_le_bytes());
    }
}

/// Read ray results in the wire form; `bytes` must hold a whole number of them.
pub fn decode_rays(bytes: &[u8]) -> anyhow::Result<Vec<RayResult>> {
    if !bytes.len().is_multiple_of(RAY_BYTES) {
        bail!(
            "a ray message of {} bytes is not a whole number of {RAY_BYTES}-byte rays",
            bytes.len()
        );
    }
    Ok(bytes
        .chunks_exact(RAY_BYTES)
        .map(|c| {
            let f = |i: usize| {
                let mut b = [0u8; 8];
                b.copy_from_slice(&c[i..i + 8]);
                f64::from_le_bytes(b)
            };
            RayResult {
                reflected: f(0),
                hit: f(8),
                surface_light: f(16),
            }
        })
        .collect())
}

/// Compose a strip: `parts[r]` holds rank r's slab parts of the strip's pixels; the ranks are
/// taken in the order the rays meet their slabs (`descending`: the rays run toward −k).
/// Returns the ray results and the cubes the serial march crosses.
pub fn compose_strip_rays(
    parts: &[Vec<SlabRay>],
    pixels: usize,
    descending: bool,
    options: &RotatedOptions,
) -> anyhow::Result<(Vec<RayResult>, u64)> {
    if let Some(r) = parts.iter().position(|p| p.len() != pixels) {
        bail!(
            "rank {r} sent {} slab parts for a strip of {pixels} pixels",
            parts[r].len()
        );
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

/// This rank's part: its strip of the composed ray results, with its statistics.
fn rank_part(
    ranks: &Ranks,
    source: &mut dyn PlaneSource,
    options: &RotatedOptions,
    pixels: usize,
    descending: bool,
) -> anyhow::Result<(Vec<RayResult>, RankStats)> {
    let dims = source.dims();
    let planes = brick_planes(
        rank_bricks(ranks.rank, ranks.size, bricks_along(dims.nz)),
        dims.nz,
    );
    let mut stats = RankStats {
        planes_read: planes.len() as u64,
        ..Default::default()
    };
    let start = Instant::now();
    let parts = if planes.is_empty() {
        vec![SlabRay::MISSED; pixels]
    } else {
        let mut window = PlaneWindow {
            inner: source,
            first: planes.start,
            dims: volume::Dims::new(dims.nx, dims.ny, planes.len())?,
        };
        let slab = Volume::read_from(&mut window)?;
        march_exact_slab(&slab, planes.start, dims, options)?
    };
    if parts.len() != pixels {
        bail!("{} rays marched for {pixels} pixels", parts.len());
    }
    stats.render_seconds = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let mine = strip(ranks.rank, ranks.size, pixels);
    let mut from_ranks: Vec<Vec<SlabRay>> = vec![Vec::new(); ranks.size];
    from_ranks[ranks.rank] = parts[mine.clone()].to_vec();
    for d in 1..ranks.size.next_power_of_two() {
        let partner = ranks.rank ^ d;
        if partner >= ranks.size {
            continue;
        }
        let mut message = Vec::new();
        encode_parts(&parts[strip(partner, ranks.size, pixels)], &mut message);
        stats.bytes_sent += message.len() as u64;
        let got = ranks.exchange(partner, tag::RAY_PARTS, &message);
        from_ranks[partner] = decode_parts(&got, mine.len())
            .with_context(|| format!("slab parts from rank {partner}"))?;
    }
    drop(parts);
    let (rays, samples) = compose_strip_rays(&from_ranks, mine.len(), descending, options)?;
    stats.samples = samples;
    stats.exchange_seconds = start.elapsed().as_secs_f64();
    Ok((rays, stats))
}

/// Run `tunnelvis volume --mpi` for a rotated view (the caller has checked [`refusal`]).
pub fn run(args: VolumeArgs) -> anyhow::Result<()> {
    let ranks = Ranks::init()?;
    let prepared = (|| {
        let (ext, destination) = volume_cmd::check_output_and_flags(&args)?;
        let readings = args.readings();
        readings.validate()?;
        let source = volume_cmd::open_source(&args)?;
        volume_cmd::check_picture(&args, source.dims(), &ext)?;
        let options = args
            .chapter5
            .options(readings, || volume_cmd::file_spacing(&args))?;
        let grid = volume::view::ViewGrid::new(source.dims(), &options.view)?;
        Ok((ext, destination, options, grid, source))
    })();
    let (ext, destination, options, grid, mut source) = ranks.agree(prepared)?;
    let dims = source.dims();
    let pixels = grid.rows * grid.cols;
    let descending = grid.w.z < 0.0;
    let start = Instant::now();
    let (part, stats) = rank_part(&ranks, source.as_mut(), &options, pixels, descending)
        .unwrap_or_else(|e| ranks.fail(e));
    let Some(gathered) =
        gather_on_rank_0(&ranks, stats, part, RAY_BYTES, encode_rays, |bytes, r| {
            let strip_rays = decode_rays(bytes)?;
            if strip_rays.len() != strip(r, ranks.size, pixels).len() {
                bail!("{} rays for a strip of the wrong size", strip_rays.len());
            }
            Ok(strip_rays)
        })
    else {
        return ranks.agree(Ok(()));
    };
    let rays = gathered.parts;
    let written = (|| {
        let rendering = picture_from_ray_results(&rays, dims, &options)?;
        let seconds = start.elapsed().as_secs_f64().max(1e-9);
        let samples: u64 = gathered.stats.iter().map(|s| s.samples).sum();
        let rate = format!(
            "{:.1} M samples/s over {} rays",
            samples as f64 / seconds / 1e6,
            rays.len()
        );
        let image = DisplayImage::from_rendering(&rendering);
        eprintln!(
            "{}",
            volume_cmd::render_summary(dims, &rendering, seconds, &rate)
        );
        eprintln!(
            "{}",
            mpi_summary(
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

/// The `volume --mpi:` line of a rotated view: decomposition, bytes and times of the slowest
/// rank.
fn mpi_summary(
    dims: volume::Dims,
    ranks: usize,
    stats: &[RankStats],
    gathered: u64,
    gather_seconds: f64,
) -> String {
    let max = |f: &dyn Fn(&RankStats) -> f64| stats.iter().map(f).fold(0.0, f64::max);
    let mib = |b: f64| b / (1024.0 * 1024.0);
    format!(
        "volume --mpi: {ranks} ranks over {} z-bricks of {} planes (≤ {} planes read per \
         rank); rotated exact view: ray runs per slab, direct-send by {ranks} strips, ≤ {:.2} MiB \
         sent per rank; gather {:.2} MiB to rank 0; slowest rank: march {:.3} s, exchange + \
         compose {:.3} s; gather {:.3} s",
        bricks_along(dims.nz),
        volume::bricks::BRICK_EDGE,
        max(&|s| s.planes_read as f64),
        mib(max(&|s| s.bytes_sent as f64)),
        mib(gathered as f64),
        max(&|s| s.render_seconds),
        max(&|s| s.exchange_seconds),
        gather_seconds
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use volume::Dims;
    use volume::bricks::BRICK_EDGE;
    use volume::model::{ObstacleLight, PlaneCount, ReportReadings};
    use volume::rotated::{exact_ray_results, render_rotated};
    use volume::view::{Rotation, ViewGrid, ViewSetup};

    /// A 31×26×333 volume (6 z-bricks, the last short) of awkward densities with obstacles in
    /// several bricks and at both ends.
    fn deep_volume() -> Volume {
        let (nx, ny, nz) = (31, 26, 333);
        let dims = Dims::new(nx, ny, nz).unwrap();
        let data = (0..dims.len())
            .map(|n| {
                let (i, j, k) = (n % nx, (n / nx) % ny, n / (nx * ny));
                let h = (n as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
                let block = |i0: usize, j0: usize, k0: usize| {
                    (i0..i0 + 7).contains(&i)
                        && (j0..j0 + 6).contains(&j)
                        && (k0..k0 + 9).contains(&k)
                };
                if block(3, 4, 30)
                    || block(14, 12, 124)
                    || block(20, 3, 190)
                    || block(8, 17, 300)
                    || (i + 2 * j) % 41 == 3 && (k == 0 || k == nz - 1)
                    || h.is_multiple_of(9001)
                {
                    f32::INFINITY
                } else {
                    (h % 97) as f32 * 0.031 + (k % 7) as f32 * 0.2
                }
            })
            .collect();
        Volume::new(dims, data).unwrap()
    }

    /// `volume --mpi`'s rotated decomposition and exchange in one process: every rank marches
    /// its slab, every strip owner decodes the others' wire messages and composes.
    fn simulate(v: &Volume, options: &RotatedOptions, ranks: usize) -> (Vec<RayResult>, u64) {
        let dims = v.dims();
        let grid = ViewGrid::new(dims, &options.view).unwrap();
        let pixels = grid.rows * grid.cols;
        let plane = dims.plane_len();
        let parts: Vec<Vec<SlabRay>> = (0..ranks)
            .map(|r| {
                let planes = brick_planes(rank_bricks(r, ranks, bricks_along(dims.nz)), dims.nz);
                if planes.is_empty() {
                    return vec![SlabRay::MISSED; pixels];
                }
                let slab = Volume::new(
                    Dims::new(dims.nx, dims.ny, planes.len()).unwrap(),
                    v.data()[planes.start * plane..planes.end * plane].to_vec(),
                )
                .unwrap();
                march_exact_slab(&slab, planes.start, dims, options).unwrap()
            })
            .collect();
        let mut rays = Vec::new();
        let mut samples = 0;
        for s in 0..ranks {
            let own = strip(s, ranks, pixels);
            let received: Vec<Vec<SlabRay>> = parts
                .iter()
                .map(|p| {
                    let mut bytes = Vec::new();
                    encode_parts(&p[own.clone()], &mut bytes);
                    decode_parts(&bytes, own.len()).unwrap()
                })
                .collect();
            let (strip_rays, n) =
                compose_strip_rays(&received, own.len(), grid.w.z < 0.0, options).unwrap();
            // through the gather's wire form too
            let mut bytes = Vec::new();
            encode_rays(&strip_rays, &mut bytes);
            rays.extend(decode_rays(&bytes).unwrap());
            samples += n;
        }
        (rays, samples)
    }

    fn bits(rays: &[RayResult]) -> Vec<[u64; 3]> {
        rays.iter()
            .map(|r| {
                [
                    r.reflected.to_bits(),
                    r.hit.to_bits(),
                    r.surface_light.to_bits(),
                ]
            })
            .collect()
    }

    #[test]
    fn slab_runs_compose_the_serial_rays_and_picture_bit_for_bit() {
        let v = deep_volume();
        let rotation = |yaw, pitch| Rotation {
            yaw,
            pitch,
            roll: 0.0,
        };
        let toward_minus_k = Rotation::from_view_dir(DVec3::new(0.3, -0.2, 1.0)).unwrap();
        let sideways = Rotation::from_view_dir(DVec3::new(1.0, 0.0, 0.0)).unwrap();
        let a3 = ReportReadings {
            return_attenuation: true,
            planes: PlaneCount::Fractional,
            ..Default::default()
        };
        let source = ReportReadings {
            obstacle_light: ObstacleLight::Source,
            ..Default::default()
        };
        let cases = [
            (
                rotation(30.0, 20.0),
                ReportReadings::default(),
                DVec3::ONE,
                1.0,
            ),
            (
                rotation(0.0, 0.0),
                ReportReadings::default(),
                DVec3::ONE,
                1.0,
            ),
            (rotation(90.0, 0.0), a3, DVec3::ONE, 1.0),
            (rotation(0.0, 90.0), source, DVec3::ONE, 1.0),
            (toward_minus_k, a3, DVec3::new(1.0, 0.5, 2.0), 0.75),
            (sideways, ReportReadings::default(), DVec3::ONE, 1.0),
            (rotation(-35.0, 50.0), source, DVec3::ONE, 0.5),
        ];
        let mut seen_wz = [false; 3];
        for (rotation, readings, spacing, ray_spacing) in cases {
            let options = RotatedOptions {
                readings,
                view: ViewSetup {
                    rotation,
                    spacing,
                    ray_spacing,
                },
                ..Default::default()
            };
            let grid = ViewGrid::new(v.dims(), &options.view).unwrap();
            seen_wz[(grid.w.z.partial_cmp(&0.0).unwrap() as i8 + 1) as usize] = true;
            let (serial, serial_samples) = exact_ray_results(&v, &options).unwrap();
            let (picture, stats) =
                volume::rotated::render_rotated_with_stats(&v, &options).unwrap();
            assert_eq!(stats.samples, serial_samples);
            assert!(serial.iter().any(|r| r.hit.is_finite()), "{rotation:?}");
            for ranks in 1..=7 {
                let (rays, samples) = simulate(&v, &options, ranks);
                assert!(
                    bits(&rays) == bits(&serial),
                    "{rotation:?}: {ranks} ranks differ from the serial rays"
                );
                assert_eq!(samples, serial_samples, "{rotation:?}: {ranks} ranks");
                let composed = picture_from_ray_results(&rays, v.dims(), &options).unwrap();
                let pixel_bits = |r: &volume::render::Rendering| {
                    (
                        r.intensity.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                        r.particles.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                        r.surface.clone(),
                    )
                };
                assert!(
                    pixel_bits(&composed) == pixel_bits(&picture),
                    "{rotation:?}: {ranks} ranks: the picture differs"
                );
            }
            // render_rotated is the same picture (the public path the CLI takes)
            assert_eq!(render_rotated(&v, &options).unwrap(), picture);
        }
        assert_eq!(seen_wz, [true; 3], "views with w_z < 0, = 0 and > 0");
    }

    #[test]
    fn the_test_volume_has_rays_over_two_slabs_that_stop_in_every_slab() {
        // keeps the exactness test from passing vacuously
        let v = deep_volume();
        let options = RotatedOptions {
            view: ViewSetup {
                rotation: Rotation {
                    yaw: 30.0,
                    pitch: 20.0,
                    roll: 0.0,
                },
                ..Default::default()
            },
            ..Default::default()
        };
        let dims = v.dims();
        let plane = dims.plane_len();
        let ranks = 3;
        let parts: Vec<Vec<SlabRay>> = (0..ranks)
            .map(|r| {
                let planes = brick_planes(rank_bricks(r, ranks, bricks_along(dims.nz)), dims.nz);
                let slab = Volume::new(
                    Dims::new(dims.nx, dims.ny, planes.len()).unwrap(),
                    v.data()[planes.start * plane..planes.end * plane].to_vec(),
                )
                .unwrap();
                march_exact_slab(&slab, planes.start, dims, &options).unwrap()
            })
            .collect();
        for (r, p) in parts.iter().enumerate() {
            assert!(
                p.iter().any(|s| s.hit.is_finite()),
                "some ray stops in slab {r}"
            );
            assert!(
                p.iter().any(|s| s.runs.len() >= 2),
                "some ray has two runs in slab {r}"
            );
        }
        let pixels = parts[0].len();
        assert!(
            (0..pixels).any(|q| parts.iter().filter(|p| !p[q].runs.is_empty()).count() >= 2),
            "some ray crosses two slabs"
        );
        assert_eq!(BRICK_EDGE, 64);
    }

    #[test]
    fn parts_and_rays_round_trip_through_the_wire_form() {
        let parts = vec![
            SlabRay::MISSED,
            SlabRay {
                runs: vec![
                    SlabColumn::IDENTITY,
                    SlabColumn {
                        segment: volume::particles::ColumnSegment {
                            reflected: 0.25,
                            transmitted: 1e-300,
                            returned: 0.5,
                        },
                        hit: Some(0),
                    },
                ],
                hit: 12.375,
                crossings: 77,
            },
        ];
        let mut bytes = Vec::new();
        encode_parts(&parts, &mut bytes);
        assert_eq!(bytes.len(), 2 * PART_FIXED_BYTES + 2 * COLUMN_BYTES);
        assert_eq!(decode_parts(&bytes, 2).unwrap(), parts);
        assert!(decode_parts(&bytes[..bytes.len() - 1], 2).is_err());
        assert!(decode_parts(&bytes, 1).is_err());
        let rays = vec![
            RayResult::EMPTY,
            RayResult {
                reflected: 0.1,
                hit: 3.5,
                surface_light: 0.7,
            },
        ];
        let mut bytes = Vec::new();
        encode_rays(&rays, &mut bytes);
        assert_eq!(decode_rays(&bytes).unwrap(), rays);
        assert!(decode_rays(&bytes[1..]).is_err());
    }
}
