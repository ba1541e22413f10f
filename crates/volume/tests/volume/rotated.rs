//! Acceptance tests of issue 12 (report Ch. 5.2): rotated views against the axis-aligned
//! renderer, exact against nearest, the separate light against Ch. 3, and shadows.

use formats::synthetic::{PlumeParams, plume};
use glam::DVec3;
use volume::model::{ObstacleLight, PlaneCount, ReportReadings};
use volume::phase::PhaseFunction;
use volume::render::{Axis, RenderOptions, Rendering, ViewAxis, render_volume};
use volume::rotated::{Light, Method, RotatedOptions, render_rotated};
use volume::view::{Rotation, ViewSetup};
use volume::{Dims, Volume};

fn small_plume(size: usize) -> Volume {
    plume(&PlumeParams {
        size,
        particles: 3000,
        ..Default::default()
    })
}

/// A volume with obstacles, empty cubes, dense cubes and an uneven size on every axis.
fn patchwork() -> Volume {
    let dims = Dims::new(13, 11, 9).unwrap();
    let data = (0..dims.len())
        .map(|n| {
            let (i, j, k) = (n % 13, n / 13 % 11, n / 143);
            if (4..8).contains(&i) && (3..6).contains(&j) && k >= 4 {
                f32::INFINITY
            } else {
                ((i * 7 + j * 3 + k * 5) % 11) as f32 * 6.5
            }
        })
        .collect();
    Volume::new(dims, data).unwrap()
}

fn rotated(
    vol: &Volume,
    readings: ReportReadings,
    rotation: Rotation,
    method: Method,
) -> Rendering {
    render_rotated(
        vol,
        &RotatedOptions {
            readings,
            view: ViewSetup {
                rotation,
                ..Default::default()
            },
            method,
            ..Default::default()
        },
    )
    .unwrap()
}

fn axis(vol: &Volume, readings: ReportReadings, axis: Axis, reversed: bool) -> Rendering {
    render_volume(
        vol,
        &RenderOptions {
            readings,
            view: ViewAxis { axis, reversed },
            ..Default::default()
        },
    )
    .unwrap()
}

fn readings_to_try() -> Vec<ReportReadings> {
    let base = ReportReadings {
        density_scale: 1.0,
        ..Default::default()
    };
    vec![
        base,
        ReportReadings {
            return_attenuation: true,
            ..base
        },
        ReportReadings {
            planes: PlaneCount::Fractional,
            ..base
        },
    ]
}

#[test]
fn rotation_zero_equals_the_axis_aligned_render_exactly() {
    for vol in [patchwork(), small_plume(24)] {
        for r in readings_to_try() {
            let reference = axis(&vol, r, Axis::Z, false);
            for method in [Method::Exact, Method::Nearest] {
                let got = rotated(&vol, r, Rotation::default(), method);
                assert_eq!(got.intensity, reference.intensity, "{method:?} {r:?}");
                assert_eq!(got.surface, reference.surface);
                assert_eq!(got.particles, reference.particles);
            }
        }
    }
}

/// (rows, cols, values) → the 8 images of the square's symmetry group.
fn dihedral(rows: usize, cols: usize, v: &[f64]) -> Vec<(usize, usize, Vec<f64>)> {
    let mut out = Vec::new();
    for transpose in [false, true] {
        for flip_r in [false, true] {
            for flip_c in [false, true] {
                let (nr, nc) = if transpose {
                    (cols, rows)
                } else {
                    (rows, cols)
                };
                let mut w = vec![0.0; rows * cols];
                for r in 0..nr {
                    for c in 0..nc {
                        let (sr, sc) = if transpose { (c, r) } else { (r, c) };
                        let sr = if flip_r { rows - 1 - sr } else { sr };
                        let sc = if flip_c { cols - 1 - sc } else { sc };
                        w[r * nc + c] = v[sr * cols + sc];
                    }
                }
                out.push((nr, nc, w));
            }
        }
    }
    out
}

/// True when `a` equals some flip/transposition of `b` exactly.
fn equal_up_to_symmetry(a: &Rendering, b: &Rendering, pick: fn(&Rendering) -> Vec<f64>) -> bool {
    dihedral(b.rows, b.cols, &pick(b))
        .into_iter()
        .any(|(r, c, v)| r == a.rows && c == a.cols && v == pick(a))
}

fn particles(r: &Rendering) -> Vec<f64> {
    r.particles.clone()
}

fn depths(r: &Rendering) -> Vec<f64> {
    r.surface.iter().map(|&s| s as f64).collect()
}

#[test]
fn quarter_turns_equal_the_other_axis_views_up_to_flip_or_transposition() {
    // The 90° views are exact for both methods here (quarter-turn sines and cosines are exact,
    // so every ray runs along a lattice axis through cube centres and crosses whole cubes):
    // the stated tolerance of `exact` at 90° is therefore zero.
    let vol = patchwork();
    let turns = [
        (
            Rotation {
                yaw: 90.0,
                ..Default::default()
            },
            Axis::X,
            false,
        ),
        (
            Rotation {
                yaw: -90.0,
                ..Default::default()
            },
            Axis::X,
            true,
        ),
        (
            Rotation {
                yaw: 180.0,
                ..Default::default()
            },
            Axis::Z,
            true,
        ),
        (
            Rotation {
                pitch: 90.0,
                ..Default::default()
            },
            Axis::Y,
            true,
        ),
        (
            Rotation {
                pitch: -90.0,
                ..Default::default()
            },
            Axis::Y,
            false,
        ),
        (
            Rotation {
                roll: 90.0,
                ..Default::default()
            },
            Axis::Z,
            false,
        ),
    ];
    for r in readings_to_try() {
        for (rotation, ax, reversed) in turns {
            let reference = axis(&vol, r, ax, reversed);
            for method in [Method::Exact, Method::Nearest] {
                let got = rotated(&vol, r, rotation, method);
                assert!(
                    equal_up_to_symmetry(&got, &reference, particles),
                    "{rotation:?} {method:?}: particles differ from view {ax:?} reversed={reversed}"
                );
                assert!(
                    equal_up_to_symmetry(&got, &reference, depths),
                    "{rotation:?} {method:?}: surface depths differ"
                );
            }
        }
    }
}

fn mean_abs_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() / a.len() as f64
}

#[test]
fn exact_and_nearest_agree_as_sampling_is_refined() {
    let vol = plume(&PlumeParams {
        size: 24,
        particles: 4000,
        body: formats::synthetic::Body::None,
        ..Default::default()
    });
    let r = ReportReadings {
        planes: PlaneCount::Fractional,
        ..Default::default()
    };
    let rotation = Rotation {
        yaw: 33.0,
        pitch: 21.0,
        roll: 10.0,
    };
    let mut stats = Vec::new();
    for (ray_spacing, oversample) in [(1.0, 1), (0.5, 2), (0.25, 4)] {
        let options = |method| RotatedOptions {
            readings: r,
            view: ViewSetup {
                rotation,
                ray_spacing,
                ..Default::default()
            },
            method,
            oversample,
            ..Default::default()
        };
        let exact = render_rotated(&vol, &options(Method::Exact)).unwrap();
        let nearest = render_rotated(&vol, &options(Method::Nearest)).unwrap();
        assert_eq!((exact.rows, exact.cols), (nearest.rows, nearest.cols));
        let mean = mean_abs_difference(&exact.intensity, &nearest.intensity);
        let max = exact
            .intensity
            .iter()
            .zip(&nearest.intensity)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        let level = exact.intensity.iter().sum::<f64>() / exact.intensity.len() as f64;
        eprintln!(
            "ray spacing {ray_spacing}, oversample {oversample}: mean |Δ| {mean:.4}, max |Δ| {max:.3}, mean level {level:.3}"
        );
        stats.push((mean, max));
    }
    for w in stats.windows(2) {
        assert!(w[1].0 < w[0].0, "mean difference must shrink: {stats:?}");
    }
    assert!(stats[2].0 < 0.5 * stats[0].0, "{stats:?}");
}

/// Light at the eye against Ch. 3 + A3: T_in is stored as f32, a relative rounding of 2⁻²⁴
/// per cube; summed over a column's reflections of at most I = 255 that is < 255·2⁻²⁴·2.
const LIGHT_AT_EYE_TOLERANCE: f64 = 255.0 * 2.0 / (1u64 << 24) as f64;

#[test]
fn separate_light_at_the_eye_is_the_chapter_3_render_with_return_attenuation() {
    for vol in [patchwork(), small_plume(24)] {
        for planes in [PlaneCount::Floor, PlaneCount::Fractional] {
            let r = ReportReadings {
                return_attenuation: true,
                planes,
                ..Default::default()
            };
            let reference = axis(&vol, r, Axis::Z, false);
            for phase in [
                PhaseFunction::Isotropic,
                PhaseFunction::HenyeyGreenstein { g: 0.0 },
            ] {
                for method in [Method::Exact, Method::Nearest] {
                    let got = render_rotated(
                        &vol,
                        &RotatedOptions {
                            readings: r,
                            method,
                            light: Some(Light {
                                toward: DVec3::new(0.0, 0.0, -1.0),
                                phase,
                            }),
                            ..Default::default()
                        },
                    )
                    .unwrap();
                    assert_eq!(got.surface, reference.surface);
                    for (a, b) in got.intensity.iter().zip(&reference.intensity) {
                        assert!((a - b).abs() <= LIGHT_AT_EYE_TOLERANCE, "{a} vs {b}");
                    }
                }
            }
        }
    }
}

#[test]
fn particles_behind_an_obstacle_lit_from_the_side_are_darker_and_others_unchanged() {
    // Uniform smoke 24×24×24, a solid slab at i 14…17, j 8…15, all k; light from +i, eye at −k.
    let n = 24;
    let dims = Dims::new(n, n, n).unwrap();
    let smoke = vec![3.0f32; dims.len()];
    let mut with_obstacle = smoke.clone();
    for k in 0..n {
        for j in 8..16 {
            for i in 14..18 {
                with_obstacle[i + n * (j + n * k)] = f32::INFINITY;
            }
        }
    }
    let options = RotatedOptions {
        readings: ReportReadings {
            obstacle_light: ObstacleLight::Transmitted,
            ..Default::default()
        },
        light: Some(Light {
            toward: DVec3::X,
            phase: PhaseFunction::Isotropic,
        }),
        ..Default::default()
    };
    let clear = render_rotated(&Volume::new(dims, smoke).unwrap(), &options).unwrap();
    let blocked = render_rotated(&Volume::new(dims, with_obstacle).unwrap(), &options).unwrap();
    for i in 0..n {
        for j in 0..n {
            let p = i * n + j;
            let (a, b) = (clear.intensity[p], blocked.intensity[p]);
            if (8..16).contains(&j) && i < 14 {
                assert!(b < 0.5 * a, "shadowed ({i},{j}): {b} vs {a}");
                assert_eq!(blocked.particles[p], 0.0, "fully shadowed smoke is black");
            } else if !(8..16).contains(&j) || i >= 18 {
                assert_eq!(a, b, "unshadowed ({i},{j}) must not change");
            }
        }
    }
    // Henyey–Greenstein forward scattering at 90° (side light) is dimmer than isotropic for g > 0.
    let hg = render_rotated(
        &Volume::new(dims, vec![3.0f32; dims.len()]).unwrap(),
        &RotatedOptions {
            light: Some(Light {
                toward: DVec3::X,
                phase: PhaseFunction::HenyeyGreenstein { g: 0.6 },
            }),
            ..options
        },
    )
    .unwrap();
    assert!(hg.intensity[0] < clear.intensity[0]);
}

#[test]
fn bad_views_are_errors() {
    let vol = patchwork();
    let bad = |view: ViewSetup| {
        render_rotated(
            &vol,
            &RotatedOptions {
                view,
                ..Default::default()
            },
        )
        .is_err()
    };
    assert!(bad(ViewSetup {
        ray_spacing: 0.0,
        ..Default::default()
    }));
    assert!(bad(ViewSetup {
        spacing: DVec3::new(1.0, -1.0, 1.0),
        ..Default::default()
    }));
    assert!(bad(ViewSetup {
        rotation: Rotation {
            yaw: f64::NAN,
            ..Default::default()
        },
        ..Default::default()
    }));
    let zero_light = RotatedOptions {
        light: Some(Light {
            toward: DVec3::ZERO,
            phase: PhaseFunction::Isotropic,
        }),
        ..Default::default()
    };
    assert!(render_rotated(&vol, &zero_light).is_err());
}

/// Deeper than one brick on every axis it is viewed along (bricks of 64 cubes: 2 along i,
/// 1 along j, 3 along k), with obstacles in front of and behind brick boundaries.
fn deep_patchwork() -> Volume {
    let (nx, ny, nz) = (70, 6, 150);
    let dims = Dims::new(nx, ny, nz).unwrap();
    let data = (0..dims.len())
        .map(|n| {
            let (i, j, k) = (n % nx, n / nx % ny, n / (nx * ny));
            let solid = (j == 2 && (10..20).contains(&i) && k >= 100)
                || (j == 4 && (30..34).contains(&i) && (60..70).contains(&k))
                || (k == 20 && i >= 66);
            if solid {
                f32::INFINITY
            } else {
                ((i * 7 + j * 3 + k * 5) % 13) as f32 * 0.9
            }
        })
        .collect();
    Volume::new(dims, data).unwrap()
}

#[test]
fn deep_volumes_follow_the_brick_rule_like_the_axis_renderer() {
    use volume::bricks::{BRICK_EDGE, TreeFold};
    use volume::particles::{CubeOptics, column_serial};
    let vol = deep_patchwork();
    let d = vol.dims();
    for r in readings_to_try() {
        // rotation 0 = the axis render (which folds k-runs of 64 by the tree), bit for bit
        let reference = axis(&vol, r, Axis::Z, false);
        let got = rotated(&vol, r, Rotation::default(), Method::Exact);
        assert_eq!(got.intensity, reference.intensity, "{r:?}");
        assert_eq!(got.surface, reference.surface);
        assert_eq!(got.particles, reference.particles);
        // yaw 90 looks along +i: runs are x-bricks (64 + 6 cubes)
        let along_i = axis(&vol, r, Axis::X, false);
        let turned = rotated(
            &vol,
            r,
            Rotation {
                yaw: 90.0,
                ..Default::default()
            },
            Method::Exact,
        );
        assert!(equal_up_to_symmetry(&turned, &along_i, particles));
        assert!(equal_up_to_symmetry(&turned, &along_i, depths));
    }
    // An independent reference for rotation 0: each column cut into k-runs of BRICK_EDGE, each
    // run by the report's literal loop, folded by the tree.
    let r = readings_to_try()[0];
    let optics = CubeOptics::new(&r);
    let got = rotated(&vol, r, Rotation::default(), Method::Exact);
    for i in 0..d.nx {
        for j in 0..d.ny {
            let column: Vec<f32> = (0..d.nz)
                .map(|k| vol.data()[i + d.nx * (j + d.ny * k)])
                .collect();
            let mut fold = TreeFold::new();
            for run in column.chunks(BRICK_EDGE) {
                let part = column_serial(&optics, false, run);
                fold.push(part);
                if part.hit.is_some() {
                    break;
                }
            }
            let want = r.source * fold.finish().segment.reflected;
            assert_eq!(got.particles[i * d.ny + j], want, "column ({i}, {j})");
        }
    }
}

/// Oblique rays against a reference march: the DDA's crossings cut into runs per 3-D brick,
/// each run by the report's loop, folded by the tree. With the renderer's optics
/// (`PathOptics::path`) the reference is equal bit for bit (so a serial fold over the whole ray,
/// which rounds differently, would fail); with the closed form through the library's exp_m1 it
/// is within this bound: `PATH_RELATIVE_TOLERANCE` (1.5e-15) per cube over a few hundred cubes.
const OBLIQUE_RELATIVE_TOLERANCE: f64 = 1e-12;

#[test]
fn oblique_rays_fold_their_3d_brick_runs_by_the_tree() {
    use volume::bricks::{BRICK_EDGE, TreeFold};
    use volume::dda::Lattice;
    use volume::particles::PathOptics;
    use volume::particles::{ColumnSegment, SlabColumn};
    use volume::view::ViewGrid;
    let vol = deep_patchwork();
    for r in readings_to_try() {
        let rotation = Rotation {
            yaw: 35.0,
            pitch: 20.0,
            roll: 5.0,
        };
        let got = rotated(&vol, r, rotation, Method::Exact);
        let setup = ViewSetup {
            rotation,
            ..Default::default()
        };
        let grid = ViewGrid::new(vol.dims(), &setup).unwrap();
        let lattice = Lattice {
            dims: vol.dims(),
            spacing: grid.spacing,
        };
        let optics = PathOptics::new(&r, 1.0);
        let a3 = r.return_attenuation;
        let mut multi_run_rays = 0;
        for row in 0..grid.rows {
            for col in 0..grid.cols {
                // [renderer's optics, closed form]
                let mut folds = [TreeFold::new(), TreeFold::new()];
                let mut runs = [ColumnSegment::IDENTITY; 2];
                let mut brick = None;
                let mut hit = false;
                lattice.march(grid.ray_origin(row, col), grid.w, f64::NEG_INFINITY, |x| {
                    let b = x.cell.map(|c| c / BRICK_EDGE);
                    if brick != Some(b) {
                        if brick.is_some() {
                            for (fold, run) in folds.iter_mut().zip(&runs) {
                                fold.push(SlabColumn {
                                    segment: *run,
                                    hit: None,
                                });
                            }
                        }
                        runs = [ColumnSegment::IDENTITY; 2];
                        brick = Some(b);
                    }
                    let d = vol.data()[x.voxel];
                    if d == f32::INFINITY {
                        hit = true;
                        return false;
                    }
                    let planes = optics.planes(d);
                    if planes == 0.0 {
                        return true;
                    }
                    let fast = optics.path(d, planes, x.length, a3);
                    let closed = (
                        optics.reflectance_over(d, x.length),
                        optics.back_over(d, x.length),
                    );
                    for (run, (refl, back)) in runs.iter_mut().zip([fast, closed]) {
                        let ir = refl * run.transmitted;
                        run.reflected += ir * run.returned;
                        run.transmitted -= ir;
                        if a3 {
                            run.returned *= back;
                        }
                    }
                    true
                });
                if brick.is_some() {
                    for (fold, run) in folds.iter_mut().zip(&runs) {
                        fold.push(SlabColumn {
                            segment: *run,
                            hit: hit.then_some(0),
                        });
                    }
                }
                multi_run_rays += (folds[0].runs() > 1) as usize;
                let [fast, closed] = folds.map(|f| r.source * f.finish().segment.reflected);
                let have = got.particles[row * grid.cols + col];
                assert_eq!(have, fast, "ray ({row}, {col}) {r:?}");
                assert!(
                    (have - closed).abs() <= OBLIQUE_RELATIVE_TOLERANCE * closed.abs(),
                    "ray ({row}, {col}) {r:?}: {have} vs {closed}"
                );
            }
        }
        assert!(multi_run_rays > 100, "{multi_run_rays} rays cross bricks");
    }
}
