//! Unit tests of the rotated views: the scatter against its serial form, the vector units
//! against the scalar one, the march's pieces.

use super::exact::*;
use super::nearest::*;
use super::*;
use crate::phase::PhaseFunction;
use crate::view::{ViewGrid, ViewSetup};
use formats::source::{Dims, Volume};
use glam::DVec3;

/// The serial scatter as first written: every source point in order, one output array.
fn resample_nearest_serial(volume: &Volume, grid: &ViewGrid, m: usize) -> Vec<f32> {
    let src = volume.dims();
    let dims = Dims {
        nx: grid.rows,
        ny: grid.cols,
        nz: grid.depth,
    };
    let s = grid.spacing;
    let volume_ratio = (s.x * s.y * s.z) / (grid.step * grid.step * grid.step);
    let weight = (volume_ratio * (grid.step / grid.cube_edge) / (m * m * m) as f64) as f32;
    let inv_step = 1.0 / grid.step;
    let mut out = vec![0.0f32; dims.len()];
    let sub = |c: usize, a: usize| c as f64 + (a as f64 + 0.5) / m as f64;
    for k in 0..src.nz {
        for j in 0..src.ny {
            for i in 0..src.nx {
                let d = volume.data()[i + src.nx * (j + src.ny * k)];
                if d == 0.0 {
                    continue;
                }
                let share = if d == f32::INFINITY { d } else { d * weight };
                for ck in 0..m {
                    for cj in 0..m {
                        for ci in 0..m {
                            let p =
                                DVec3::new(sub(i, ci) * s.x, sub(j, cj) * s.y, sub(k, ck) * s.z);
                            let r = ((p.dot(grid.u) - grid.min.x) * inv_step).floor();
                            let c = ((p.dot(grid.v) - grid.min.y) * inv_step).floor();
                            let w = ((p.dot(grid.w) - grid.min.z) * inv_step).floor();
                            if r < 0.0 || c < 0.0 || w < 0.0 {
                                continue;
                            }
                            let (r, c, w) = (r as usize, c as usize, w as usize);
                            if r < dims.nx && c < dims.ny && w < dims.nz {
                                out[r + dims.nx * (c + dims.ny * w)] += share;
                            }
                        }
                    }
                }
            }
        }
    }
    out
}

#[test]
fn parallel_nearest_scatter_equals_the_serial_pass_bit_for_bit() {
    let dims = Dims::new(23, 17, 29).unwrap();
    let data: Vec<f32> = (0..dims.len())
        .map(|n| match n % 37 {
            0 => f32::INFINITY,
            x if x < 9 => 0.0,
            x => x as f32 * 0.37,
        })
        .collect();
    let vol = Volume::new(dims, data).unwrap();
    for (yaw, pitch, roll, spacing, ray_spacing, m) in [
        (33.0, 21.0, 10.0, DVec3::ONE, 1.0, 1),
        (45.0, 0.0, 0.0, DVec3::ONE, 0.5, 2),
        (-70.0, 50.0, 0.0, DVec3::new(1.0, 0.5, 2.0), 0.75, 3),
        (90.0, 0.0, 0.0, DVec3::ONE, 1.0, 1),
        (0.0, 0.0, 0.0, DVec3::ONE, 1.0, 2),
    ] {
        let grid = ViewGrid::new(
            dims,
            &ViewSetup {
                rotation: crate::view::Rotation { yaw, pitch, roll },
                spacing,
                ray_spacing,
            },
        )
        .unwrap();
        let want = resample_nearest_serial(&vol, &grid, m);
        for parallel in [true, false] {
            let got = resample_nearest_with(&vol, &grid, m, parallel);
            assert!(
                got.data()
                    .iter()
                    .zip(&want)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "yaw {yaw} pitch {pitch} m {m} parallel {parallel}"
            );
        }
    }
}

/// The march dispatched to the widest vector unit found (AVX2 and FMA on this machine)
/// gives the scalar unit's ray results bit for bit: light at the eye and a separate light,
/// a view off every axis, smoke of every plane count, a solid block.
#[test]
fn every_vector_unit_marches_the_same_bits() {
    let n = 24;
    let dims = Dims::new(n, n - 3, n + 5).unwrap();
    let data: Vec<f32> = (0..dims.len())
        .map(|idx| {
            let (i, j, k) = (
                idx % dims.nx,
                idx / dims.nx % dims.ny,
                idx / dims.plane_len(),
            );
            if (9..14).contains(&i) && (8..12).contains(&j) && (10..16).contains(&k) {
                f32::INFINITY
            } else {
                ((idx as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 59) as f32 * 0.65
            }
        })
        .collect();
    let volume = Volume::new(dims, data).unwrap();
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        assert!(matches!(pulp::Arch::new(), pulp::Arch::V3(_)));
    }
    for light in [
        None,
        Some(Light {
            toward: DVec3::new(1.0, 0.3, -0.2),
            phase: PhaseFunction::HenyeyGreenstein { g: 0.4 },
        }),
    ] {
        let options = RotatedOptions {
            view: ViewSetup {
                rotation: crate::view::Rotation {
                    yaw: 31.0,
                    pitch: -17.0,
                    roll: 5.0,
                },
                ..Default::default()
            },
            light,
            ..Default::default()
        };
        let grid = ViewGrid::new(dims, &options.view).unwrap();
        let (fast, fast_samples, _) =
            march_exact_on(pulp::Arch::new(), &volume, &grid, &options).unwrap();
        let (scalar, scalar_samples, _) =
            march_exact_on(pulp::Arch::Scalar, &volume, &grid, &options).unwrap();
        assert_eq!(fast_samples, scalar_samples);
        assert!(fast_samples > 10_000);
        let bits = |r: &RayResult| [r.reflected, r.hit, r.surface_light].map(f64::to_bits);
        assert!(fast.iter().map(bits).eq(scalar.iter().map(bits)));
        assert!(fast.iter().any(|r| r.hit.is_finite()));
    }
}
