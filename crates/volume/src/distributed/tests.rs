//! Exactness of the distributed renders: any rank count gives the single process's bits,
//! through the real exchange and gather over the in-process communicator.

use glam::DVec3;

use super::axis::{brick_planes, rank_bricks, strip};
use super::*;
use crate::bricks::{BRICK_EDGE, FoldTree, bricks_along};
use crate::model::{ObstacleLight, PlaneCount, ReportReadings};
use crate::particles::SlabColumn;
use crate::render::{Axis, RenderOptions, Rendering, ViewAxis, render_volume, slab};
use crate::rotated::{
    RotatedOptions, SlabRay, exact_ray_results, march_exact_slab, render_rotated_with_stats,
};
use crate::view::{Rotation, ViewGrid, ViewSetup};
use formats::{Dims, Volume};

/// The bits of a picture: intensities, particle light and surface depths.
fn bits(r: &Rendering) -> (Vec<u64>, Vec<u64>, Vec<u32>) {
    (
        r.intensity.iter().map(|x| x.to_bits()).collect(),
        r.particles.iter().map(|x| x.to_bits()).collect(),
        r.surface.clone(),
    )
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
fn deep_axis_volume() -> Volume {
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
    Volume::new(dims, data).unwrap()
}

/// The distributed axis-aligned picture of `v` over `ranks` in-process ranks (rank 0's).
fn distributed_axis(v: &Volume, options: &RenderOptions, ranks: usize) -> Rendering {
    let mut pictures = run_in_process(ranks, |comm| {
        let mut source = v.clone();
        render_axis(&comm, &mut source, options).unwrap()
    });
    assert!(
        pictures[1..].iter().all(Option::is_none),
        "only rank 0 holds the picture"
    );
    let picture = pictures.swap_remove(0).expect("rank 0's picture");
    assert_eq!(picture.report.stats.len(), ranks);
    let planes: u64 = picture.report.stats.iter().map(|s| s.planes_read).sum();
    assert_eq!(planes, v.dims().nz as u64, "every plane read once");
    picture.rendering
}

#[test]
fn any_rank_count_gives_the_single_process_picture_along_every_axis() {
    let v = deep_axis_volume();
    let cases = [
        (Axis::Z, false, false),
        (Axis::Z, true, true),
        (Axis::Z, true, false),
        (Axis::X, false, false),
        (Axis::Y, true, true),
    ];
    for (axis, reversed, return_attenuation) in cases {
        let mut options = RenderOptions {
            view: ViewAxis { axis, reversed },
            ..Default::default()
        };
        options.readings.return_attenuation = return_attenuation;
        let serial = render_volume(&v, &options).unwrap();
        assert!(
            serial
                .surface
                .iter()
                .any(|&s| s != crate::obstacle::NO_SURFACE)
        );
        for ranks in [1, 2, 3, 4, 5, 7] {
            assert!(
                bits(&distributed_axis(&v, &options, ranks)) == bits(&serial),
                "{ranks} ranks, {axis:?} reversed {reversed}, A3 {return_attenuation}"
            );
        }
    }
}

#[test]
fn the_axis_exactness_check_can_fail() {
    // Folding the same six bricks left to right instead of by the tree changes some column's
    // bits: the tree is what makes the ranks' parts compose to the serial picture.
    let v = deep_axis_volume();
    let options = RenderOptions::default();
    let serial = {
        let mut renderer = crate::render::Renderer::new(v.dims(), options).unwrap();
        let order: Vec<usize> = renderer.plane_order().collect();
        for k in order {
            renderer.push_planes(&[v.plane(k)]);
        }
        renderer.finish_columns()
    };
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

/// A 31×26×333 volume (6 z-bricks, the last short) of awkward densities with obstacles in
/// several bricks and at both ends.
fn deep_rotated_volume() -> Volume {
    let (nx, ny, nz) = (31, 26, 333);
    let dims = Dims::new(nx, ny, nz).unwrap();
    let data = (0..dims.len())
        .map(|n| {
            let (i, j, k) = (n % nx, (n / nx) % ny, n / (nx * ny));
            let h = (n as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
            let block = |i0: usize, j0: usize, k0: usize| {
                (i0..i0 + 7).contains(&i) && (j0..j0 + 6).contains(&j) && (k0..k0 + 9).contains(&k)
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

#[test]
fn any_rank_count_gives_the_single_process_rotated_picture() {
    let v = deep_rotated_volume();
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
        let (serial_rays, serial_samples) = exact_ray_results(&v, &options).unwrap();
        let (picture, stats) = render_rotated_with_stats(&v, &options).unwrap();
        assert_eq!(stats.samples, serial_samples);
        assert!(
            serial_rays.iter().any(|r| r.hit.is_finite()),
            "{rotation:?}"
        );
        for ranks in 1..=7 {
            let mut pictures = run_in_process(ranks, |comm| {
                let mut source = v.clone();
                render_rotated(&comm, &mut source, &options).unwrap()
            });
            assert!(pictures[1..].iter().all(Option::is_none));
            let got = pictures.swap_remove(0).expect("rank 0's picture");
            assert_eq!(got.rays, serial_rays.len());
            assert_eq!(got.samples, serial_samples, "{rotation:?}: {ranks} ranks");
            assert!(
                bits(&got.rendering) == bits(&picture),
                "{rotation:?}: {ranks} ranks: the picture differs"
            );
        }
        // render_rotated is the same picture (the public path the CLI takes)
        assert_eq!(
            crate::rotated::render_rotated(&v, &options).unwrap(),
            picture
        );
    }
    assert_eq!(seen_wz, [true; 3], "views with w_z < 0, = 0 and > 0");
}

#[test]
fn the_rotated_test_volume_has_rays_over_two_slabs_that_stop_in_every_slab() {
    // keeps the exactness test from passing vacuously
    let v = deep_rotated_volume();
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
fn nearest_and_a_separate_light_are_refused_with_the_reason() {
    use crate::rotated::Method;
    assert!(super::rotated::refusal(Method::Exact, false).is_none());
    let nearest = super::rotated::refusal(Method::Nearest, false).unwrap();
    assert!(nearest.contains("--method nearest"), "{nearest}");
    let light = super::rotated::refusal(Method::Exact, true).unwrap();
    assert!(light.contains("a separate light") && light.ends_with("run it without --mpi"));
}

/// `--normals smooth` over the ranks (rank 0 reads the solid voxels once more): bit for bit the
/// single process's smooth picture, which differs from the facets' on the obstacles.
#[test]
fn smooth_normals_over_the_ranks_equal_the_single_process() {
    let v = deep_rotated_volume();
    for (yaw, pitch) in [(30.0, 20.0), (-35.0, 50.0)] {
        let options = RotatedOptions {
            view: ViewSetup {
                rotation: Rotation {
                    yaw,
                    pitch,
                    roll: 0.0,
                },
                ..Default::default()
            },
            normals: crate::normals::Normals::Smooth,
            ..Default::default()
        };
        let single = crate::rotated::render_rotated(&v, &options).unwrap();
        let facets = crate::rotated::render_rotated(
            &v,
            &RotatedOptions {
                normals: crate::normals::Normals::Facets,
                ..options
            },
        )
        .unwrap();
        assert!(
            bits(&single) != bits(&facets),
            "{yaw},{pitch}: no obstacle shaded"
        );
        for ranks in [1, 3, 5] {
            let mut pictures = run_in_process(ranks, |comm| {
                let mut source = v.clone();
                render_rotated(&comm, &mut source, &options).unwrap()
            });
            let got = pictures.swap_remove(0).expect("rank 0's picture");
            assert!(
                bits(&got.rendering) == bits(&single),
                "{yaw},{pitch}: {ranks} ranks differ"
            );
        }
    }
}
