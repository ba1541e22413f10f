//! Acceptance tests of issue 28's `--method shear-warp` (report Ch. 5.2 by the shear-warp
//! factorisation): its accuracy against `--method exact` on smooth data and on the synthetic
//! plume, streaming equal to in memory, threads and brick ranges to the same bits, every
//! principal axis, obstacles, A3 and a separate light.

use formats::PlaneSource;
use formats::synthetic::{PlumeParams, plume};
use glam::DVec3;
use volume::display::grey_level;
use volume::model::{PlaneCount, ReportReadings};
use volume::phase::PhaseFunction;
use volume::render::{RenderOptions, Rendering, render_volume};
use volume::rotated::{Light, Method, RotatedOptions, render_rotated};
use volume::shear_warp::composite::RayImage;
use volume::shear_warp::wire::{decode_part, decode_part_sized, encode_part, encode_part_rows};
use volume::shear_warp::{
    auto_method, bound_holds, compose_parts, fold_parts, image_size, picture_from_image,
    render_run_range, render_shear_warp, render_shear_warp_source, render_source_run_range,
    run_count, run_range_slices,
};
use volume::view::{Rotation, ViewSetup};
use volume::{Dims, Volume};

fn options(yaw: f64, pitch: f64, method: Method) -> RotatedOptions {
    RotatedOptions {
        view: ViewSetup {
            rotation: Rotation {
                yaw,
                pitch,
                roll: 0.0,
            },
            ..Default::default()
        },
        method,
        ..Default::default()
    }
}

/// Smooth smoke: two Gaussian clouds and a rational fall-off, up to 18 planes per cube.
fn analytic_field(dims: Dims) -> Volume {
    let (nx, ny, nz) = (dims.nx as f64, dims.ny as f64, dims.nz as f64);
    let data = (0..dims.len())
        .map(|idx| {
            let (i, j, k) = (
                (idx % dims.nx) as f64 + 0.5,
                (idx / dims.nx % dims.ny) as f64 + 0.5,
                (idx / dims.plane_len()) as f64 + 0.5,
            );
            let g = |cx: f64, cy: f64, cz: f64, r: f64| {
                let d2 = (i - cx * nx).powi(2) + (j - cy * ny).powi(2) + (k - cz * nz).powi(2);
                (-d2 / (r * nx).powi(2)).exp()
            };
            let halo = 1.0 / (1.0 + ((i - 0.5 * nx).powi(2) + (k - 0.6 * nz).powi(2)) / 90.0);
            (12.0 * g(0.4, 0.5, 0.45, 0.18) + 8.0 * g(0.65, 0.35, 0.6, 0.12) + 4.0 * halo) as f32
        })
        .collect();
    Volume::new(dims, data).unwrap()
}

/// Fractions (0…1) of display units whose grey levels of the whole picture and of the
/// particles alone are within `levels` of each other.
fn agreement(a: &Rendering, b: &Rendering, levels: i32) -> (f64, f64) {
    assert_eq!((a.rows, a.cols), (b.rows, b.cols));
    let n = a.intensity.len() as f64;
    let within = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .filter(|&(&p, &q)| (grey_level(p) as i32 - grey_level(q) as i32).abs() <= levels)
            .count() as f64
            / n
    };
    (
        within(&a.intensity, &b.intensity),
        within(&a.particles, &b.particles),
    )
}

fn shear_warp(vol: &Volume, o: &RotatedOptions) -> Rendering {
    render_rotated(
        vol,
        &RotatedOptions {
            method: Method::ShearWarp,
            ..*o
        },
    )
    .unwrap()
}

/// The accuracy bound of the issue: on smooth data at least 99 % of the display units within 2
/// grey levels of `exact`, at yaw and pitch up to 45° (both signs), with the report's plane
/// counts read fractionally (A5: a smooth density gives smooth plane counts; the floor makes
/// a staircase of them, checked at 98 % below).
#[test]
fn shear_warp_matches_exact_on_an_analytic_field() {
    let vol = analytic_field(Dims::new(44, 40, 48).unwrap());
    for planes in [PlaneCount::Fractional, PlaneCount::Floor] {
        let readings = ReportReadings {
            planes,
            ..Default::default()
        };
        for (yaw, pitch) in [
            (35.0, 25.0),
            (10.0, 5.0),
            (45.0, 45.0),
            (-45.0, 30.0),
            (20.0, -45.0),
            (-30.0, -15.0),
            (45.0, 0.0),
            (0.0, 40.0),
        ] {
            let o = RotatedOptions {
                readings,
                ..options(yaw, pitch, Method::Exact)
            };
            let exact = render_rotated(&vol, &o).unwrap();
            let sw = shear_warp(&vol, &o);
            let (all, _) = agreement(&exact, &sw, 2);
            let bound = if planes == PlaneCount::Fractional {
                0.99
            } else {
                0.98
            };
            assert!(
                all >= bound,
                "{planes:?} yaw {yaw} pitch {pitch}: {:.2} % within 2 levels",
                100.0 * all
            );
            assert!(bound_holds(vol.dims(), &o).unwrap());
        }
    }
}

/// The synthetic plume has one-voxel-thin, dense nozzle jets, a sphere and the box's cut-off
/// edges: features at the voxel scale, where `exact`'s picture depends on where each display
/// ray falls (aliasing) and any resampling differs. The particles still agree within 2 levels
/// on ≥ 98 % of the display units off the jets' axis and ≥ 90 % nearly along it (yaw 10°),
/// the whole picture within 8 levels on ≥ 97 %, and the mean difference is below 1.2 levels
/// (measured at 64³: 98.2–99.2 %, 91.0–93.5 %, 97.3–99.2 %, 0.38–1.08; docs/volume.md).
#[test]
fn shear_warp_matches_exact_on_the_synthetic_plume_as_documented() {
    let vol = plume(&PlumeParams {
        size: 64,
        ..Default::default()
    });
    for (yaw, pitch) in [(35.0, 25.0), (-45.0, 45.0), (30.0, -45.0), (10.0, 5.0)] {
        let o = options(yaw, pitch, Method::Exact);
        let exact = render_rotated(&vol, &o).unwrap();
        let sw = shear_warp(&vol, &o);
        let (_, particles) = agreement(&exact, &sw, 2);
        let (all8, _) = agreement(&exact, &sw, 8);
        let mean: f64 = exact
            .intensity
            .iter()
            .zip(&sw.intensity)
            .map(|(&a, &b)| (grey_level(a) as f64 - grey_level(b) as f64).abs())
            .sum::<f64>()
            / exact.intensity.len() as f64;
        let particle_bound = if yaw == 10.0 { 0.90 } else { 0.98 };
        assert!(
            particles >= particle_bound && all8 >= 0.97 && mean < 1.2,
            "yaw {yaw} pitch {pitch}: particles {particles:.4}, all within 8 {all8:.4}, mean {mean:.3}"
        );
    }
}

/// At rotation 0 the rays run through the voxel centres and cross whole cubes: shear-warp is
/// the axis-aligned renderer up to its f32 arithmetic (and the brick fold in f32).
#[test]
fn rotation_zero_is_the_axis_aligned_render_to_f32_rounding() {
    let vol = plume(&PlumeParams {
        size: 40,
        particles: 4000,
        ..Default::default()
    });
    for readings in [
        ReportReadings::default(),
        ReportReadings {
            return_attenuation: true,
            planes: PlaneCount::Fractional,
            ..Default::default()
        },
    ] {
        let axis = render_volume(
            &vol,
            &RenderOptions {
                readings,
                ..Default::default()
            },
        )
        .unwrap();
        let sw = shear_warp(
            &vol,
            &RotatedOptions {
                readings,
                ..options(0.0, 0.0, Method::Exact)
            },
        );
        assert_eq!(sw.surface, axis.surface);
        for (a, b) in axis.intensity.iter().zip(&sw.intensity) {
            assert!((a - b).abs() < 2e-3, "{a} vs {b}");
        }
    }
}

/// Every principal axis, looked at from either side: the same accuracy against `exact`.
#[test]
fn every_principal_axis_and_direction_agrees_with_exact() {
    let vol = analytic_field(Dims::new(36, 40, 32).unwrap());
    let readings = ReportReadings {
        planes: PlaneCount::Fractional,
        ..Default::default()
    };
    // (yaw, pitch) → principal axis and direction.
    for (yaw, pitch, axis) in [
        (30.0, 20.0, 2),
        (150.0, -20.0, 2),
        (70.0, 10.0, 0),
        (-110.0, 15.0, 0),
        (20.0, 65.0, 1),
        (-15.0, -70.0, 1),
    ] {
        let o = RotatedOptions {
            readings,
            ..options(yaw, pitch, Method::ShearWarp)
        };
        let (sw, stats) = render_shear_warp(&vol, &o).unwrap();
        assert_eq!(stats.axis, axis, "yaw {yaw} pitch {pitch}");
        let exact = render_rotated(
            &vol,
            &RotatedOptions {
                method: Method::Exact,
                ..o
            },
        )
        .unwrap();
        let (all, _) = agreement(&exact, &sw, 2);
        assert!(all >= 0.99, "yaw {yaw} pitch {pitch}: {all}");
    }
}

/// A volume deeper than a brick along k (three runs), with obstacles and every plane count.
fn deep_patchwork() -> Volume {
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

/// A plane source that records the planes read from it.
struct PlanesRead<S> {
    inner: S,
    read: Vec<usize>,
}

impl<S: PlaneSource> PlaneSource for PlanesRead<S> {
    fn dims(&self) -> Dims {
        self.inner.dims()
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), formats::FormatError> {
        self.read.push(k);
        self.inner.read_plane(k, out)
    }
}

fn bits(r: &Rendering) -> Vec<u64> {
    r.intensity
        .iter()
        .chain(&r.particles)
        .map(|x| x.to_bits())
        .collect()
}

/// Threads, streaming and brick ranges change nothing: the same bits in memory and streamed
/// from a plane source, on one core and on all, and composed from any cut into run ranges.
#[test]
fn threads_streaming_and_run_ranges_give_the_same_bits() {
    let vol = deep_patchwork();
    for (yaw, pitch) in [(30.0, 20.0), (170.0, -10.0)] {
        let o = options(yaw, pitch, Method::ShearWarp);
        let (whole, stats) = render_shear_warp(&vol, &o).unwrap();
        assert!(!stats.streamed);
        assert!(whole.surface.iter().any(|&s| s != u32::MAX));
        let serial = render_shear_warp(
            &vol,
            &RotatedOptions {
                parallel: false,
                ..o
            },
        )
        .unwrap()
        .0;
        assert_eq!(bits(&serial), bits(&whole));
        let mut planes = vol.planes();
        let (streamed, stats) = render_shear_warp_source(&mut planes, &o).unwrap();
        assert!(stats.streamed);
        assert_eq!(bits(&streamed), bits(&whole));
        assert_eq!(streamed.surface, whole.surface);
        // 3 runs along k: every cut into contiguous ranges.
        // (Cut points between the runs.)
        for cuts in [vec![], vec![1], vec![2], vec![1, 2]] {
            let ends: Vec<usize> = std::iter::once(0).chain(cuts.clone()).chain([3]).collect();
            let mut parts: Vec<_> = ends
                .windows(2)
                .map(|w| render_run_range(&vol, &o, w[0]..w[1]).unwrap())
                .collect();
            parts.reverse();
            let (composed, _) = compose_parts(parts, vol.dims(), &o).unwrap();
            assert_eq!(bits(&composed), bits(&whole), "{cuts:?}");
            assert_eq!(composed.surface, whole.surface);
            // The same from a plane source, each range reading only its own planes (a slab).
            let mut read = Vec::new();
            let parts: Vec<_> = ends
                .windows(2)
                .map(|w| {
                    let mut source = PlanesRead {
                        inner: vol.planes(),
                        read: Vec::new(),
                    };
                    let part = render_source_run_range(&mut source, &o, w[0]..w[1]).unwrap();
                    let mut planes = source.read.clone();
                    planes.sort_unstable();
                    let slab: Vec<usize> = run_range_slices(vol.dims(), &o, w[0]..w[1])
                        .unwrap()
                        .collect();
                    assert_eq!(planes, slab, "{cuts:?}");
                    read.extend(source.read);
                    part
                })
                .collect();
            read.sort_unstable();
            assert_eq!(read, (0..vol.dims().nz).collect::<Vec<_>>(), "{cuts:?}");
            // ... and through the wire form, as MPI ranks send them.
            let parts: Vec<_> = parts
                .iter()
                .map(|p| {
                    let mut bytes = Vec::new();
                    encode_part(p, &mut bytes);
                    // A cut message is an error, not a part.
                    assert!(decode_part(&bytes[..bytes.len() - 1], vol.dims(), &o).is_err());
                    let back = decode_part(&bytes, vol.dims(), &o).unwrap();
                    assert_eq!(&back, p);
                    back
                })
                .collect();
            let (composed, _) = compose_parts(parts, vol.dims(), &o).unwrap();
            assert_eq!(bits(&composed), bits(&whole), "{cuts:?}");
            assert_eq!(composed.surface, whole.surface);
        }
        // A missing run is an error, not a picture.
        let part = render_run_range(&vol, &o, 0..2).unwrap();
        assert!(compose_parts(vec![part], vol.dims(), &o).is_err());
    }
}

/// The MPI composite by strips: each slab's part cut into row strips of the intermediate image
/// (through the wire form), each strip folded alone, the strips stacked and warped: the whole
/// render's bits for any number of slabs and strips.
#[test]
fn strips_of_slab_parts_compose_to_the_same_bits() {
    let vol = deep_patchwork();
    for (yaw, pitch) in [(30.0, 20.0), (170.0, -10.0), (80.0, 10.0)] {
        let o = options(yaw, pitch, Method::ShearWarp);
        let (whole, _) = render_shear_warp(&vol, &o).unwrap();
        let runs = run_count(vol.dims(), &o).unwrap();
        let [width, height] = image_size(vol.dims(), &o).unwrap();
        for slabs in 1..=4usize {
            let parts: Vec<_> = (0..slabs)
                .map(|r| {
                    let range = r * runs / slabs..(r + 1) * runs / slabs;
                    render_run_range(&vol, &o, range).unwrap()
                })
                .collect();
            for strips in [1usize, 3, 7] {
                let windows: Vec<_> = (0..strips)
                    .map(|s| s * height / strips..(s + 1) * height / strips)
                    .collect();
                let folded: Vec<_> = windows
                    .iter()
                    .map(|w| {
                        let received = parts
                            .iter()
                            .map(|p| {
                                let mut bytes = Vec::new();
                                encode_part_rows(p, w.clone(), &mut bytes);
                                decode_part_sized(&bytes, runs, [width, w.len()]).unwrap()
                            })
                            .collect();
                        fold_parts(received, runs, true).unwrap().unwrap()
                    })
                    .collect();
                let image = RayImage::stack(&folded);
                let samples = parts.iter().map(|p| p.samples).sum();
                let (picture, _) = picture_from_image(&image, vol.dims(), &o, samples).unwrap();
                assert_eq!(
                    bits(&picture),
                    bits(&whole),
                    "{yaw} {pitch}: {slabs} slabs, {strips} strips"
                );
                assert_eq!(picture.surface, whole.surface);
            }
        }
    }
}

/// The opaque front (`composite::OPAQUE_BELOW`): a single sweep skips the pixels its front
/// runs decide (a hit, or T·B below 2⁻¹⁶), and that changes no bit: the same picture as the
/// parts of any cut into slabs, which composite every pixel of their runs. The volume is dense
/// enough for the fold of its first four runs (of five) to be opaque for most rays, with
/// obstacles in front (seen) and far behind (hidden), and a thin corner where rays stay
/// transparent.
#[test]
fn the_opaque_front_skips_work_and_changes_no_bit() {
    let dims = Dims::new(60, 50, 320).unwrap();
    let data = (0..dims.len())
        .map(|n| {
            let (i, j, k) = (n % 60, n / 60 % 50, n / (60 * 50));
            let front_block =
                (10..20).contains(&i) && (15..30).contains(&j) && (30..40).contains(&k);
            let hidden_block =
                (30..50).contains(&i) && (20..40).contains(&j) && (280..300).contains(&k);
            if front_block || hidden_block {
                f32::INFINITY
            } else if i + j < 6 {
                0.0
            } else {
                ((i * 7 + j * 3 + k * 5) % 11) as f32 * 4.0 + 20.0
            }
        })
        .collect();
    let vol = Volume::new(dims, data).unwrap();
    for (yaw, pitch) in [(8.0, 5.0), (-6.0, 10.0)] {
        let o = options(yaw, pitch, Method::ShearWarp);
        let (whole, stats) = render_shear_warp(&vol, &o).unwrap();
        let runs = run_count(vol.dims(), &o).unwrap();
        assert_eq!(runs, 5);
        for slabs in 1..=runs {
            let parts: Vec<_> = (0..slabs)
                .map(|r| render_run_range(&vol, &o, r * runs / slabs..(r + 1) * runs / slabs))
                .collect::<Result<_, _>>()
                .unwrap();
            let composited: u64 = parts.iter().map(|p| p.samples).sum();
            // The parts composite every pixel; the sweep skipped most of the last run (the
            // fold's node of the first four is opaque), at least 15 % of the samples.
            assert!(
                20 * stats.samples < 17 * composited,
                "{yaw} {pitch}: {} of {composited}",
                stats.samples
            );
            let (composed, _) = compose_parts(parts, vol.dims(), &o).unwrap();
            assert_eq!(
                bits(&composed),
                bits(&whole),
                "{yaw} {pitch}: {slabs} slabs"
            );
            assert_eq!(composed.surface, whole.surface);
        }
        // The front obstacle is seen, the one behind the opaque smoke is not.
        assert!(whole.surface.iter().any(|&s| s != u32::MAX));
    }
}

fn scratch_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("volume-shear-warp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// A raw file is streamed with positioned reads by all cores and gives the in-memory bits;
/// a file with a NaN and a negative density is an error naming the voxel the sequential
/// reader names (the front-most in viewing order), for either direction along k.
#[test]
fn a_raw_file_streams_to_the_same_bits_and_the_front_most_error() {
    use formats::PlaneSource;
    use formats::raw::{RawFormat, RawReader};
    let vol = deep_patchwork();
    let dims = vol.dims();
    let bytes: Vec<u8> = vol.data().iter().flat_map(|d| d.to_le_bytes()).collect();
    let path = scratch_file("deep.raw", &bytes);
    for (yaw, pitch) in [(30.0, 20.0), (170.0, -10.0)] {
        let o = options(yaw, pitch, Method::ShearWarp);
        let (whole, _) = render_shear_warp(&vol, &o).unwrap();
        let mut reader = RawReader::open(&path, dims, RawFormat::default()).unwrap();
        assert!(reader.concurrent().is_some());
        let (streamed, stats) = render_shear_warp_source(&mut reader, &o).unwrap();
        assert!(stats.streamed);
        assert_eq!(bits(&streamed), bits(&whole));
    }
    let at = |i: usize, j: usize, k: usize| 4 * (i + dims.nx * (j + dims.ny * k));
    let mut bad = bytes.clone();
    bad[at(3, 20, 5)..at(3, 20, 5) + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    bad[at(25, 2, 9)..at(25, 2, 9) + 4].copy_from_slice(&(-2.0f32).to_le_bytes());
    let bad_path = scratch_file("deep-bad.raw", &bad);
    for (yaw, named) in [(30.0, "NaN"), (170.0, "negative")] {
        let o = options(yaw, 10.0, Method::ShearWarp);
        let mut reader = RawReader::open(&bad_path, dims, RawFormat::default()).unwrap();
        let err = render_shear_warp_source(&mut reader, &o)
            .unwrap_err()
            .to_string();
        assert!(err.contains(named), "yaw {yaw}: {err}");
        assert!(err.contains("deep-bad.raw"), "{err}");
    }
}

/// The obstacle: where both methods see it, the depths S agree to a display unit on ≥ 95 % of
/// the units (measured 97 %) and to 6 everywhere (the steep limb, where a ray's entry depth
/// changes fastest), the shaded picture within 8 levels on ≥ 97 %; the silhouettes differ by
/// at most one display unit (a unit only one method hits has a neighbour the other one hits).
#[test]
fn obstacle_depths_and_shading_follow_exact() {
    let vol = plume(&PlumeParams {
        size: 56,
        particles: 6000,
        radius: 0.22,
        ..Default::default()
    });
    for (yaw, pitch) in [(35.0, 25.0), (-20.0, 40.0)] {
        let o = options(yaw, pitch, Method::Exact);
        let exact = render_rotated(&vol, &o).unwrap();
        let sw = shear_warp(&vol, &o);
        let hit = |s: u32| s != u32::MAX;
        let both: Vec<(u32, u32)> = exact
            .surface
            .iter()
            .zip(&sw.surface)
            .filter(|&(&a, &b)| hit(a) && hit(b))
            .map(|(&a, &b)| (a, b))
            .collect();
        assert!(both.len() > 200);
        let close = both.iter().filter(|(a, b)| a.abs_diff(*b) <= 1).count();
        let worst = both.iter().map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
        assert!(
            close as f64 >= 0.95 * both.len() as f64 && worst <= 6,
            "{close} of {} within 1, worst {worst}",
            both.len()
        );
        let (rows, cols) = (exact.rows as isize, exact.cols as isize);
        let hit_near = |r: &Rendering, row: isize, col: isize| {
            (-1..=1).any(|dr| {
                (-1..=1).any(|dc| {
                    let (y, x) = (row + dr, col + dc);
                    (0..rows).contains(&y)
                        && (0..cols).contains(&x)
                        && hit(r.surface[(y * cols + x) as usize])
                })
            })
        };
        for row in 0..rows {
            for col in 0..cols {
                let n = (row * cols + col) as usize;
                if hit(exact.surface[n]) != hit(sw.surface[n]) {
                    let other = if hit(exact.surface[n]) { &sw } else { &exact };
                    assert!(
                        hit_near(other, row, col),
                        "yaw {yaw} pitch {pitch} at {row},{col}"
                    );
                }
            }
        }
        let (all8, _) = agreement(&exact, &sw, 8);
        assert!(all8 >= 0.97, "yaw {yaw} pitch {pitch}: {all8}");
    }
}

/// A3 (the return dimmed by the cubes in front) and the Source reading of the obstacle light
/// follow `exact` as the default readings do.
#[test]
fn return_attenuation_follows_exact() {
    let vol = analytic_field(Dims::new(40, 36, 44).unwrap());
    let readings = ReportReadings {
        planes: PlaneCount::Fractional,
        return_attenuation: true,
        ..Default::default()
    };
    let o = RotatedOptions {
        readings,
        ..options(35.0, 25.0, Method::Exact)
    };
    let exact = render_rotated(&vol, &o).unwrap();
    let sw = shear_warp(&vol, &o);
    assert!(agreement(&exact, &sw, 2).0 >= 0.99);
    // A3 darkens the picture in both.
    let plain = shear_warp(
        &vol,
        &RotatedOptions {
            readings: ReportReadings {
                return_attenuation: false,
                ..readings
            },
            ..o
        },
    );
    let sum = |r: &Rendering| r.intensity.iter().sum::<f64>();
    assert!(sum(&sw) < 0.98 * sum(&plain));
}

/// A separate light: single scattering of the light field through the smoke, the same as
/// `exact` within 2 levels on ≥ 99 % of the units on the smooth field, ≥ 98 % with a solid block
/// casting a sharp shadow into it; the shadow darkens the smoke by the same fraction in both.
#[test]
fn separate_light_and_shadows_follow_exact() {
    let dims = Dims::new(40, 36, 44).unwrap();
    let smooth = analytic_field(dims);
    let mut blocked = smooth.clone();
    // A slab of solid cubes on the light's side of the clouds (the light comes from +i).
    blocked.mark_obstacles(|i, j, k| {
        (30..33).contains(&i) && (10..26).contains(&j) && (12..32).contains(&k)
    });
    let o = RotatedOptions {
        readings: ReportReadings {
            planes: PlaneCount::Fractional,
            ..Default::default()
        },
        light: Some(Light {
            toward: DVec3::new(1.0, 0.2, -0.3),
            phase: PhaseFunction::HenyeyGreenstein { g: 0.3 },
        }),
        ..options(25.0, 20.0, Method::Exact)
    };
    let sum = |r: &Rendering| r.particles.iter().sum::<f64>();
    let mut light_kept = Vec::new();
    for (vol, bound) in [(&smooth, 0.99), (&blocked, 0.98)] {
        let exact = render_rotated(vol, &o).unwrap();
        let sw = shear_warp(vol, &o);
        let (_, particles) = agreement(&exact, &sw, 2);
        assert!(particles >= bound, "{particles}");
        light_kept.push((sum(&exact), sum(&sw)));
    }
    let (ratio_exact, ratio_sw) = (
        light_kept[1].0 / light_kept[0].0,
        light_kept[1].1 / light_kept[0].1,
    );
    assert!(
        ratio_sw < 0.97,
        "the block casts no visible shadow: {ratio_sw}"
    );
    assert!(
        (ratio_sw - ratio_exact).abs() < 0.01,
        "{ratio_sw} {ratio_exact}"
    );
}

/// The bound of `--method auto`: the intermediate image (one pixel per cube across the slices)
/// at least as fine as the display, whatever the direction.
#[test]
fn the_bound_covers_every_direction_and_not_finer_rays() {
    let dims = Dims::new(20, 20, 20).unwrap();
    for yaw in [-45.0, -10.0, 0.0, 30.0, 45.0, 135.0] {
        for pitch in [-45.0, 0.0, 25.0, 35.26, 45.0, 80.0] {
            assert!(bound_holds(dims, &options(yaw, pitch, Method::ShearWarp)).unwrap());
        }
    }
    let mut fine = options(35.0, 25.0, Method::ShearWarp);
    fine.view.ray_spacing = 0.5;
    assert!(!bound_holds(dims, &fine).unwrap());
    fine.view.ray_spacing = 2.0;
    assert!(bound_holds(dims, &fine).unwrap());
    // Voxels three times longer along i than across: a k-principal view's intermediate pixels
    // are 3 apart along i, the rays h = 3^⅓ ≈ 1.44.
    let mut stretched = options(10.0, 0.0, Method::ShearWarp);
    stretched.view.spacing = DVec3::new(3.0, 1.0, 1.0);
    assert!(!bound_holds(dims, &stretched).unwrap());
    stretched.view.ray_spacing = 2.1;
    assert!(bound_holds(dims, &stretched).unwrap());
    // `--method auto` follows the bound.
    assert_eq!(auto_method(dims, &stretched).unwrap(), Method::ShearWarp);
    stretched.view.ray_spacing = 1.0;
    assert_eq!(auto_method(dims, &stretched).unwrap(), Method::Exact);
    assert_eq!(run_count(dims, &fine).unwrap(), 1);
    assert_eq!(
        run_count(Dims::new(30, 26, 150).unwrap(), &fine).unwrap(),
        3
    );
}

/// Bad parameters are errors, not pictures.
#[test]
fn bad_parameters_are_errors() {
    let vol = analytic_field(Dims::new(8, 8, 8).unwrap());
    let mut o = options(30.0, 10.0, Method::ShearWarp);
    o.readings.alpha = 1.5;
    assert!(render_shear_warp(&vol, &o).is_err());
    let mut o = options(30.0, 10.0, Method::ShearWarp);
    o.light = Some(Light {
        toward: DVec3::ZERO,
        phase: PhaseFunction::Isotropic,
    });
    assert!(render_shear_warp(&vol, &o).is_err());
    let mut o = options(30.0, 10.0, Method::ShearWarp);
    o.view.ray_spacing = 0.0;
    assert!(render_shear_warp(&vol, &o).is_err());
}

/// `volume` smoothed by `passes` 3×3×3 box means of its finite cubes (solid cubes stay solid
/// and take no part): the synthetic plume with its shot noise and one-voxel jets spread over a
/// few voxels, as a smooth field made from it.
fn box_smoothed(volume: &Volume, passes: usize) -> Volume {
    let d = volume.dims();
    let at = |i: usize, j: usize, k: usize| i + d.nx * (j + d.ny * k);
    let near = |x: usize, n: usize| x.saturating_sub(1)..(x + 2).min(n);
    let mut data = volume.data().to_vec();
    for _ in 0..passes {
        let src = data.clone();
        for k in 0..d.nz {
            for j in 0..d.ny {
                for i in 0..d.nx {
                    if !src[at(i, j, k)].is_finite() {
                        continue;
                    }
                    let (mut sum, mut n) = (0.0f64, 0.0f64);
                    for c in near(k, d.nz) {
                        for b in near(j, d.ny) {
                            for a in near(i, d.nx) {
                                let v = src[at(a, b, c)];
                                if v.is_finite() {
                                    sum += f64::from(v);
                                    n += 1.0;
                                }
                            }
                        }
                    }
                    data[at(i, j, k)] = (sum / n) as f32;
                }
            }
        }
    }
    Volume::new(d, data).unwrap()
}

/// The synthetic plume made smooth (two box-mean passes): its particles within 2 grey levels
/// of `exact` on ≥ 99 % of the display units at yaw and pitch up to 45°, ≥ 98.5 % nearly along
/// the jets (yaw 10°, pitch 5°: measured 98.7–98.8 %, 99.3–99.7 % elsewhere), with both plane
/// counts; the sphere's silhouette, where the two methods' hit rules differ by a display unit,
/// keeps the whole picture at ≥ 96.5 % (measured 96.7–98.2 %).
#[test]
fn shear_warp_matches_exact_on_the_smoothed_plume() {
    let vol = box_smoothed(
        &plume(&PlumeParams {
            size: 64,
            ..Default::default()
        }),
        2,
    );
    for planes in [PlaneCount::Fractional, PlaneCount::Floor] {
        let readings = ReportReadings {
            planes,
            ..Default::default()
        };
        for (yaw, pitch) in [
            (35.0, 25.0),
            (-45.0, 45.0),
            (30.0, -45.0),
            (45.0, 0.0),
            (10.0, 5.0),
        ] {
            let o = RotatedOptions {
                readings,
                ..options(yaw, pitch, Method::Exact)
            };
            let exact = render_rotated(&vol, &o).unwrap();
            let sw = shear_warp(&vol, &o);
            let (all, particles) = agreement(&exact, &sw, 2);
            let bound = if yaw == 10.0 { 0.985 } else { 0.99 };
            assert!(
                particles >= bound && all >= 0.965,
                "{planes:?} yaw {yaw} pitch {pitch}: particles {particles:.4}, all {all:.4}"
            );
        }
    }
}

/// `--normals smooth` streams: the solid voxels are recorded as the slices are converted (no
/// second read, no volume in memory), and the picture is the in-memory render's, bit for bit,
/// also with solid voxels on every edge and corner of the lattice (rows only one band reads).
#[test]
fn smooth_normals_stream_to_the_in_memory_bits() {
    use formats::raw::{RawFormat, RawReader};
    use volume::normals::Normals;
    let mut vol = deep_patchwork();
    let dims = vol.dims();
    let (nx, ny, nz) = (dims.nx, dims.ny, dims.nz);
    let mut data = vol.data().to_vec();
    for k in [0, 1, 63, 64, nz - 1] {
        for j in 0..ny {
            for i in 0..nx {
                let edge = i == 0 || j == 0 || i == nx - 1 || j == ny - 1;
                if edge && (i + j + k) % 3 != 0 {
                    data[i + nx * (j + ny * k)] = f32::INFINITY;
                }
            }
        }
    }
    vol = Volume::new(dims, data).unwrap();
    let bytes: Vec<u8> = vol.data().iter().flat_map(|d| d.to_le_bytes()).collect();
    let path = scratch_file("smooth.raw", &bytes);
    for (yaw, pitch) in [(30.0, 20.0), (170.0, -10.0), (-40.0, 35.0)] {
        let o = RotatedOptions {
            normals: Normals::Smooth,
            ..options(yaw, pitch, Method::ShearWarp)
        };
        let (whole, stats) = render_shear_warp(&vol, &o).unwrap();
        assert!(!stats.streamed && stats.axis == 2);
        let facets = render_shear_warp(
            &vol,
            &RotatedOptions {
                normals: Normals::Facets,
                ..o
            },
        )
        .unwrap()
        .0;
        assert_ne!(
            bits(&facets),
            bits(&whole),
            "the normals change the picture"
        );
        let mut planes = PlanesRead {
            inner: vol.planes(),
            read: Vec::new(),
        };
        let (streamed, stats) = render_shear_warp_source(&mut planes, &o).unwrap();
        assert!(stats.streamed);
        assert_eq!(planes.read.len(), nz, "each plane read once");
        assert_eq!(bits(&streamed), bits(&whole), "{yaw} {pitch}: plane source");
        let mut reader = RawReader::open(&path, dims, RawFormat::default()).unwrap();
        let (streamed, stats) = render_shear_warp_source(&mut reader, &o).unwrap();
        assert!(stats.streamed);
        assert_eq!(bits(&streamed), bits(&whole), "{yaw} {pitch}: raw file");
    }
}
