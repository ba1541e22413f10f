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

/// A solid sphere of radius `r` about `c` (index space) in an n³ lattice of clean air.
fn solid_sphere(n: usize, c: DVec3, r: f64) -> Volume {
    let dims = Dims::new(n, n, n).unwrap();
    let mut data = vec![0.0f32; dims.len()];
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                if (DVec3::new(i as f64, j as f64, k as f64) + 0.5 - c).length() <= r {
                    data[(k * n + j) * n + i] = f32::INFINITY;
                }
            }
        }
    }
    Volume::new(dims, data).unwrap()
}

fn turned(normals: crate::normals::Normals, light: Option<DVec3>) -> RotatedOptions {
    RotatedOptions {
        view: ViewSetup {
            rotation: crate::view::Rotation {
                yaw: 30.0,
                pitch: 20.0,
                roll: 0.0,
            },
            ..Default::default()
        },
        light: light.map(|toward| Light {
            toward,
            phase: PhaseFunction::Isotropic,
        }),
        normals,
        ..Default::default()
    }
}

/// Acceptance (issue 24): on a voxelised sphere of radius 20, the smooth shading of a turned
/// view matches the analytic sphere's Torrance–Sparrow shading (the normal (p − c)/|p − c| at
/// the ray's hit point p, full light) wherever the analytic normal is more than 10° from grazing
/// the eye and the light: the normal within [`SPHERE_NORMAL_BOUND_DEGREES`] (6°) of the
/// analytic one, and so the gain within 5° times the steepest slope of the Gaussian facet term,
/// e^{−½}/σ (0.152 of the peak at σ = 0.35); the facets miss by more. Lit from the eye and by a
/// separate light (no self-shadowing: the light at the surface is 1).
#[test]
fn smooth_normals_shade_a_sphere_like_the_analytic_sphere() {
    use crate::normals::{Normals, SPHERE_NORMAL_BOUND_DEGREES, SolidMask, smooth_gain};
    use crate::obstacle::FacetLighting;
    let bound = SPHERE_NORMAL_BOUND_DEGREES.to_radians();
    let gain_bound = (-0.5f64).exp() / ReportReadings::default().sigma * bound;
    let (n, r) = (56usize, 20.0);
    let c = DVec3::splat(28.0);
    let vol = solid_sphere(n, c, r);
    let mask = SolidMask::from_volume(&vol);
    for light in [None, Some(DVec3::new(1.0, -0.6, -1.0))] {
        let options = turned(Normals::Smooth, light);
        let smooth = render_rotated(&vol, &options).unwrap();
        let facets = render_rotated(&vol, &turned(Normals::Facets, light)).unwrap();
        let grid = ViewGrid::new(vol.dims(), &options.view).unwrap();
        let (rays, _, _) = march_exact(&vol, &grid, &options).unwrap();
        let toward = light.unwrap_or(-grid.w).normalize();
        let lighting = FacetLighting::toward(grid.to_display(toward));
        let grazing = 80f64.to_radians().cos();
        let (mut worst, mut worst_facets, mut compared) = (0.0f64, 0.0f64, 0);
        let mut worst_angle = 0.0f64;
        for row in 0..grid.rows {
            for col in 0..grid.cols {
                let at = row * grid.cols + col;
                if !rays[at].hit.is_finite() {
                    continue;
                }
                let p = grid.ray_origin(row, col) + grid.w * rays[at].hit;
                let normal = (p - c).normalize();
                if normal.dot(-grid.w) < grazing || normal.dot(toward) < grazing {
                    continue;
                }
                let got = mask.normal_at(p, DVec3::ONE).unwrap();
                worst_angle = worst_angle.max(got.dot(normal).clamp(-1.0, 1.0).acos());
                let expect = smooth_gain(
                    grid.to_display(normal),
                    &lighting,
                    &ReportReadings::default(),
                );
                worst = worst.max((smooth.intensity[at] / 255.0 - expect).abs());
                worst_facets = worst_facets.max((facets.intensity[at] / 255.0 - expect).abs());
                compared += 1;
            }
        }
        assert!(compared > 300, "{compared}");
        assert!(
            worst_angle < bound,
            "light {light:?}: normals off by {:.2}°",
            worst_angle.to_degrees()
        );
        assert!(
            worst < gain_bound,
            "light {light:?}: smooth off by {worst:.3}"
        );
        assert!(
            worst_facets > gain_bound,
            "light {light:?}: facets off by only {worst_facets:.3}"
        );
    }
}

/// Acceptance (issue 24): the lit sphere has no isolated dark pixels — no obstacle pixel darker
/// than 0.7 of the darkest of its 8 neighbours — with smooth normals (the facets have some).
#[test]
fn the_smoothly_lit_sphere_has_no_isolated_dark_pixels() {
    use crate::normals::Normals;
    let c = DVec3::splat(24.0);
    let vol = solid_sphere(48, c, 16.0);
    let dark_pixels = |normals| {
        let light = Some(DVec3::new(1.0, -0.6, -1.0));
        let img = render_rotated(&vol, &turned(normals, light)).unwrap();
        let (rows, cols) = (img.rows, img.cols);
        let mut dark = 0;
        for i in 1..rows - 1 {
            for j in 1..cols - 1 {
                let v = img.intensity[i * cols + j];
                let mut least = f64::INFINITY;
                let mut all_solid = true;
                for (di, dj) in [
                    (-1, -1),
                    (-1, 0),
                    (-1, 1),
                    (0, -1),
                    (0, 1),
                    (1, -1),
                    (1, 0),
                    (1, 1),
                ] {
                    let at = (i as isize + di) as usize * cols + (j as isize + dj) as usize;
                    all_solid &= img.surface[at] != crate::obstacle::NO_SURFACE;
                    least = least.min(img.intensity[at]);
                }
                if all_solid
                    && img.surface[i * cols + j] != crate::obstacle::NO_SURFACE
                    && v < 0.7 * least
                {
                    dark += 1;
                }
            }
        }
        dark
    };
    assert_eq!(dark_pixels(Normals::Smooth), 0);
    assert!(dark_pixels(Normals::Facets) > 0);
}
