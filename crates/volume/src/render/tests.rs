//! Unit tests of the axis-aligned renderer: bit identity of the fast kernel, the brick folds,
//! slabs and threads against the serial column loop.

use super::fold::*;
use super::renderer::*;
use super::*;
use crate::bricks::{TreeFold, depth_runs};
use crate::model::ReportReadings;
use crate::obstacle::NO_SURFACE;
use crate::particles::{ColumnSegment, CubeOptics, SlabColumn};
use formats::source::{Dims, PlaneSource, Volume};
use kernel::FloorKernel;

use crate::particles::column_serial;

fn volume(dims: Dims, f: impl Fn(usize, usize, usize) -> f32) -> Volume {
    let data = (0..dims.len())
        .map(|n| f(n % dims.nx, n / dims.nx % dims.ny, n / (dims.nx * dims.ny)))
        .collect();
    Volume::new(dims, data).unwrap()
}

fn test_volume() -> Volume {
    let dims = Dims::new(7, 5, 40).unwrap();
    volume(dims, |i, j, k| {
        if k > 30 && i > 2 {
            f32::INFINITY
        } else {
            ((i * 7 + j * 13 + k * 5) % 23) as f32 * 0.7
        }
    })
}

/// The chunked fold gives every column exactly the binary-counter tree of
/// [`crate::bricks::TreeFold`]: partial last chunk, 1…40 runs, fewer slots than needed
/// (regrowth), serial and parallel finish; obstacle hits included.
#[test]
fn chunked_fold_equals_the_tree_fold_per_column() {
    use crate::bricks::TreeFold;
    let columns = 2 * CHUNK_COLUMNS + 37;
    let run_of = |r: usize, x: usize| {
        let h = ((r * 7919 + x * 104_729) % 1000) as f64 / 1000.0;
        SlabColumn {
            segment: ColumnSegment {
                reflected: 0.3 * h,
                transmitted: 1.0 - 0.5 * h,
                returned: 1.0 - 0.25 * h,
            },
            hit: (r + x).is_multiple_of(11).then_some(r as u32),
        }
    };
    for runs in 1..=40 {
        for planned in [runs, 1] {
            for parallel in [false, true] {
                let mut fold = ChunkedFold::new(columns, planned);
                fold.ensure_storage();
                for r in 0..runs {
                    let step = fold.next_step();
                    let len = fold.chunk_len();
                    for (c, slots) in fold.data.chunks_mut(len).enumerate() {
                        for x in 0..CHUNK_COLUMNS.min(columns - c * CHUNK_COLUMNS) {
                            let run = run_of(r, c * CHUNK_COLUMNS + x);
                            ChunkedFold::fold_column(slots, step, x, run);
                        }
                    }
                }
                let got = fold.finish(parallel);
                for (x, g) in got.iter().enumerate() {
                    let mut tree = TreeFold::new();
                    for r in 0..runs {
                        tree.push(run_of(r, x));
                    }
                    assert_eq!(
                        *g,
                        tree.finish(),
                        "runs {runs} planned {planned} column {x}"
                    );
                }
            }
        }
    }
}

#[test]
fn equals_serial_loop_bit_for_bit_at_any_slab_and_thread_setting() {
    let v = test_volume();
    let d = v.dims();
    for a3 in [false, true] {
        let readings = ReportReadings {
            return_attenuation: a3,
            ..Default::default()
        };
        let optics = CubeOptics::new(&readings);
        let reference = render_volume(
            &v,
            &RenderOptions {
                readings,
                slab_planes: 1,
                parallel: false,
                ..Default::default()
            },
        )
        .unwrap();
        for (slab, parallel) in [(3, true), (16, false), (100, true)] {
            let r = render_volume(
                &v,
                &RenderOptions {
                    readings,
                    slab_planes: slab,
                    parallel,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(r, reference);
        }
        for i in 0..d.nx {
            for j in 0..d.ny {
                let col: Vec<f32> = (0..d.nz).map(|k| v.get(i, j, k)).collect();
                let s = column_serial(&optics, a3, &col);
                let idx = i * d.ny + j;
                assert_eq!(reference.particles[idx], 255.0 * s.segment.reflected);
                assert_eq!(reference.surface[idx], s.hit.unwrap_or(NO_SURFACE));
            }
        }
    }
}

#[test]
fn every_axis_matches_explicit_columns() {
    let v = test_volume();
    let d = v.dims();
    let optics = CubeOptics::new(&ReportReadings::default());
    for axis in [Axis::X, Axis::Y, Axis::Z] {
        for reversed in [false, true] {
            let opts = RenderOptions {
                view: ViewAxis { axis, reversed },
                ..Default::default()
            };
            let r = render_volume(&v, &opts).unwrap();
            let streamed = render_source(&mut v.planes(), &opts, &mut |_, _| {}).unwrap();
            assert_eq!(r, streamed);
            for u in 0..r.rows {
                for w in 0..r.cols {
                    let uu = if reversed { r.rows - 1 - u } else { u };
                    let col: Vec<f32> = (0..r.depth)
                        .map(|s| {
                            let s = if reversed { r.depth - 1 - s } else { s };
                            match axis {
                                Axis::Z => v.get(uu, w, s),
                                Axis::X => v.get(s, uu, w),
                                Axis::Y => v.get(w, s, uu),
                            }
                        })
                        .collect();
                    let s = column_serial(&optics, false, &col);
                    let idx = u * r.cols + w;
                    assert_eq!(
                        r.particles[idx],
                        255.0 * s.segment.reflected,
                        "{axis:?} {reversed}"
                    );
                    assert_eq!(r.surface[idx], s.hit.unwrap_or(NO_SURFACE));
                }
            }
            let _ = d;
        }
    }
}

/// Densities that exercise every branch of the fast kernel: empty runs (skipped blocks),
/// sparse and dense blocks, fractional and huge values, NaN, negatives, ±∞.
fn awkward_planes(dims: Dims) -> Vec<Vec<f32>> {
    (0..dims.nz)
        .map(|k| {
            (0..dims.plane_len())
                .map(|n| {
                    let h = ((n + k * 7919) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
                    let empty_run = (n / 300 + k) % 3 == 0;
                    // Obstacles in some blocks only, so most blocks take the fused update.
                    let solid_run = (n / 520 + k / 3) % 4 == 1;
                    match h % 97 {
                        _ if empty_run && !h.is_multiple_of(13) => 0.3,
                        0 if solid_run => f32::INFINITY,
                        0 => 2.5,
                        1 => f32::NAN,
                        2 => -5.0,
                        3 => f32::NEG_INFINITY,
                        4 => 1e30,
                        5 => 70_000.5,
                        6..=40 => 0.0,
                        v => (h % 4001) as f32 * 0.125 + v as f32 * 1e-3,
                    }
                })
                .collect()
        })
        .collect()
}

#[test]
fn fast_kernel_equals_general_path_and_serial_loop_bit_for_bit() {
    // 2665 columns: several parallel chunks, full and partial blocks, a lane tail.
    let dims = Dims::new(65, 41, 23).unwrap();
    let planes = awkward_planes(dims);
    let cases = [
        ReportReadings::default(), // s/a = 1: the f32 plane counts
        ReportReadings {
            density_scale: 0.5, // a power of two: f32
            ..Default::default()
        },
        ReportReadings {
            density_scale: 3.7, // any other: f64
            approx: 1.3,
            ..Default::default()
        },
        ReportReadings {
            alpha: 0.001, // table longer than 4096: the large padding
            ..Default::default()
        },
    ];
    for readings in cases {
        let optics = CubeOptics::new(&readings);
        assert!(FloorKernel::new(&optics).is_some());
        let render = |fast: bool, parallel: bool, slab: usize| {
            let options = RenderOptions {
                readings,
                parallel,
                slab_planes: slab,
                ..Default::default()
            };
            let mut r = Renderer::new(dims, options).unwrap();
            if !fast {
                r.floor = None;
            }
            for slab in planes.chunks(slab) {
                let refs: Vec<&[f32]> = slab.iter().map(|p| p.as_slice()).collect();
                r.push_planes(&refs);
            }
            r.finish()
        };
        let reference = render(false, false, 1);
        for (parallel, slab) in [(false, 1), (true, 16), (true, 5), (false, 23)] {
            assert_eq!(render(true, parallel, slab), reference, "{readings:?}");
        }
        for i in 0..dims.nx {
            for j in 0..dims.ny {
                let n = i + j * dims.nx;
                let col: Vec<f32> = planes.iter().map(|p| p[n]).collect();
                let s = column_serial(&optics, false, &col);
                let idx = i * dims.ny + j;
                assert_eq!(reference.particles[idx], 255.0 * s.segment.reflected);
                assert_eq!(reference.surface[idx], s.hit.unwrap_or(NO_SURFACE));
            }
        }
    }
}

/// The brick rule's reference for one column given in viewing order: every run (the
/// depth bricks, fixed in the lattice) by the literal serial loop, runs folded by the tree.
fn reference_column(optics: &CubeOptics, a3: bool, col: &[f32], reversed: bool) -> SlabColumn {
    let mut tree = TreeFold::new();
    for run in depth_runs(col.len(), reversed) {
        let mut part = column_serial(optics, a3, &col[run.clone()]);
        part.hit = part.hit.map(|h| h + run.start as u32);
        tree.push(part);
    }
    tree.finish()
}

/// The column of display unit (u, w) in viewing order (as `every_axis_matches_explicit_columns`).
fn view_column(
    planes: &[Vec<f32>],
    dims: Dims,
    r: &Rendering,
    view: ViewAxis,
    u: usize,
    w: usize,
) -> Vec<f32> {
    let at = |i: usize, j: usize, k: usize| planes[k][i + dims.nx * j];
    let uu = if view.reversed { r.rows - 1 - u } else { u };
    (0..r.depth)
        .map(|s| {
            let s = if view.reversed { r.depth - 1 - s } else { s };
            match view.axis {
                Axis::Z => at(uu, w, s),
                Axis::X => at(s, uu, w),
                Axis::Y => at(w, s, uu),
            }
        })
        .collect()
}

#[test]
fn deep_columns_follow_the_brick_rule_on_all_six_axes() {
    // 150 × 70 × 131: along every axis more than one brick, reversed views start with a
    // partial brick (150 → 22, 70 → 6, 131 → 3 cubes), obstacles in some runs only.
    let dims = Dims::new(150, 70, 131).unwrap();
    let planes = awkward_planes(dims);
    let mut deep_differs = 0;
    let mut grey_steps = 0;
    for a3 in [false, true] {
        let readings = ReportReadings {
            return_attenuation: a3,
            ..Default::default()
        };
        let optics = CubeOptics::new(&readings);
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            for reversed in [false, true] {
                let view = ViewAxis { axis, reversed };
                let render = |parallel: bool, slab: usize| {
                    let mut r = Renderer::new(
                        dims,
                        RenderOptions {
                            readings,
                            view,
                            slab_planes: slab,
                            parallel,
                        },
                    )
                    .unwrap();
                    let order: Vec<usize> = r.plane_order().collect();
                    for ks in order.chunks(slab) {
                        let refs: Vec<&[f32]> = ks.iter().map(|&k| planes[k].as_slice()).collect();
                        r.push_planes(&refs);
                    }
                    r.finish()
                };
                let reference = render(false, 1);
                for (parallel, slab) in [(true, 16), (true, 7), (false, 64), (true, 200)] {
                    assert_eq!(render(parallel, slab), reference, "{view:?} a3={a3}");
                }
                for u in 0..reference.rows {
                    for w in 0..reference.cols {
                        let col = view_column(&planes, dims, &reference, view, u, w);
                        let expect = reference_column(&optics, a3, &col, reversed);
                        let idx = u * reference.cols + w;
                        assert_eq!(
                            reference.particles[idx],
                            255.0 * expect.segment.reflected,
                            "{view:?} a3={a3} ({u}, {w})"
                        );
                        assert_eq!(reference.surface[idx], expect.hit.unwrap_or(NO_SURFACE));
                        // against the serial loop over the whole column: rounding only
                        let whole = column_serial(&optics, a3, &col);
                        assert_eq!(whole.hit, expect.hit);
                        let diff = (whole.segment.reflected - expect.segment.reflected).abs();
                        assert!(diff < 1e-12, "{diff}");
                        deep_differs += usize::from(diff != 0.0);
                        let grey = |r: f64| crate::display::grey_level(255.0 * r) as i32;
                        let step =
                            (grey(whole.segment.reflected) - grey(expect.segment.reflected)).abs();
                        assert!(step <= 1, "{step} grey levels");
                        grey_steps += usize::from(step != 0);
                    }
                }
            }
        }
    }
    // The rule is not the serial loop over the whole column: some columns round differently,
    // by far less than a grey level (a level flips only for values within 10⁻¹⁰ of a half).
    assert!(deep_differs > 0);
    eprintln!("{deep_differs} columns round differently, {grey_steps} by one grey level");
}

/// A valid volume (no NaN or negatives) deep along z, with obstacles in some bricks.
fn deep_clean_volume(dims: Dims) -> Volume {
    volume(dims, |i, j, k| {
        let h = ((i * 31 + j * 17 + k * 7) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 45;
        if (100..103).contains(&k) && i % 5 == 0 && j > 3 {
            f32::INFINITY
        } else if h.is_multiple_of(5) {
            0.0
        } else {
            (h % 3000) as f32 * 0.05
        }
    })
}

#[test]
fn brick_ranges_compose_to_the_whole_render() {
    let dims = Dims::new(37, 29, 300).unwrap(); // 5 bricks, the last 44 planes
    let v = deep_clean_volume(dims);
    for reversed in [false, true] {
        for a3 in [false, true] {
            let options = RenderOptions {
                view: ViewAxis {
                    axis: Axis::Z,
                    reversed,
                },
                readings: ReportReadings {
                    return_attenuation: a3,
                    ..Default::default()
                },
                ..Default::default()
            };
            let whole = render_volume(&v, &options).unwrap();
            for cuts in [
                vec![0, 5],
                vec![0, 2, 5],
                vec![0, 1, 3, 4, 5],
                vec![0, 3, 5],
            ] {
                let parts: Vec<slab::SlabImage> = cuts
                    .windows(2)
                    .map(|w| {
                        slab::render_brick_range(&mut v.planes(), w[0]..w[1], &options).unwrap()
                    })
                    .collect();
                // parts in any order
                let mut shuffled = parts.clone();
                shuffled.reverse();
                let composed = slab::compose(&shuffled).unwrap();
                let r = Renderer::finish_from(dims, &options, &composed).unwrap();
                assert_eq!(r, whole, "reversed={reversed} a3={a3} cuts={cuts:?}");
                // a missing part is an error, not a wrong picture
                if parts.len() > 1 {
                    assert!(slab::compose(&parts[1..]).is_err());
                }
            }
        }
    }
    let options = RenderOptions::default();
    assert!(slab::render_brick_range(&mut v.planes(), 5..6, &options).is_err());
    let x = RenderOptions {
        view: ViewAxis {
            axis: Axis::X,
            reversed: false,
        },
        ..Default::default()
    };
    assert!(slab::render_brick_range(&mut v.planes(), 0..1, &x).is_err());
    assert!(Renderer::finish_from(dims, &options, &[]).is_err());
}

fn scratch_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("volume-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn concurrent_raw_reads_render_the_same_bits_and_the_same_first_error() {
    use formats::raw::{RawFormat, RawReader};
    let dims = Dims::new(37, 29, 300).unwrap();
    let v = deep_clean_volume(dims);
    let bytes: Vec<u8> = v.data().iter().flat_map(|d| d.to_le_bytes()).collect();
    let path = scratch_file("deep.raw", &bytes);
    for reversed in [false, true] {
        let options = RenderOptions {
            view: ViewAxis {
                axis: Axis::Z,
                reversed,
            },
            ..Default::default()
        };
        let serial = render_volume(
            &v,
            &RenderOptions {
                parallel: false,
                slab_planes: 1,
                ..options
            },
        )
        .unwrap();
        let reader = RawReader::open(&path, dims, RawFormat::default()).unwrap();
        let shared = reader.concurrent().unwrap();
        for (workers, block) in [(1, 4096), (2, 4096), (3, 100), (5, 1), (8, 333)] {
            let mut calls = 0;
            let cols = slab::render_concurrent_blocks(
                shared,
                dims,
                &options,
                workers,
                block,
                &mut |_, _| calls += 1,
            )
            .unwrap();
            let r = cols.finish();
            assert_eq!(r, serial, "workers={workers} reversed={reversed}");
            assert!(calls > 0);
        }
        let mut reader = RawReader::open(&path, dims, RawFormat::default()).unwrap();
        let r = render_source(&mut reader, &options, &mut |_, _| {}).unwrap();
        assert_eq!(r, serial);
    }
    // Wide enough for render_source to take the column blocks itself.
    let wide = Dims::new(64, 64, 130).unwrap();
    let wv = deep_clean_volume(wide);
    let wbytes: Vec<u8> = wv.data().iter().flat_map(|d| d.to_le_bytes()).collect();
    let wpath = scratch_file("wide.raw", &wbytes);
    for reversed in [false, true] {
        let options = RenderOptions {
            view: ViewAxis {
                axis: Axis::Z,
                reversed,
            },
            ..Default::default()
        };
        let mut reader = RawReader::open(&wpath, wide, RawFormat::default()).unwrap();
        let mut calls = 0;
        let r = render_source(&mut reader, &options, &mut |_, _| calls += 1).unwrap();
        let serial = RenderOptions {
            parallel: false,
            slab_planes: 1,
            ..options
        };
        assert_eq!(r, render_volume(&wv, &serial).unwrap());
        assert!(calls > 0);
    }
    // The same wide file with a negative density in the last plane and a NaN in a middle
    // one, both in the second column block: render_source's own fallback names the voxel
    // the sequential reader names (the front-most in viewing order).
    let mut wbad = wbytes.clone();
    let wat = |i: usize, j: usize, k: usize| 4 * (i + wide.nx * (j + wide.ny * k));
    wbad[wat(5, 40, 129)..wat(5, 40, 129) + 4].copy_from_slice(&(-0.5f32).to_le_bytes());
    wbad[wat(60, 33, 70)..wat(60, 33, 70) + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    let wbad_path = scratch_file("wide-bad.raw", &wbad);
    for (reversed, named) in [(false, "NaN"), (true, "negative")] {
        let options = RenderOptions {
            view: ViewAxis {
                axis: Axis::Z,
                reversed,
            },
            ..Default::default()
        };
        let sequential = RenderOptions {
            parallel: false,
            ..options
        };
        let mut reader = RawReader::open(&wbad_path, wide, RawFormat::default()).unwrap();
        let expect = render_source(&mut reader, &sequential, &mut |_, _| {})
            .unwrap_err()
            .to_string();
        assert!(expect.contains(named), "{expect}");
        let mut reader = RawReader::open(&wbad_path, wide, RawFormat::default()).unwrap();
        let err = slab::render_concurrent_blocks(
            reader.concurrent().unwrap(),
            wide,
            &options,
            2,
            slab::WORKER_COLUMNS.min(2048),
            &mut |_, _| {},
        );
        assert!(err.is_err());
        let err = render_source(&mut reader, &options, &mut |_, _| {}).unwrap_err();
        assert_eq!(err.to_string(), expect);
    }
    // NaN at (3, 4, 250) and a negative at (1, 2, 40): the front-most bad voxel in viewing
    // order is named, as by the sequential reader.
    let mut bad = bytes.clone();
    let at = |i: usize, j: usize, k: usize| 4 * (i + dims.nx * (j + dims.ny * k));
    bad[at(3, 4, 250)..at(3, 4, 250) + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    bad[at(1, 2, 40)..at(1, 2, 40) + 4].copy_from_slice(&(-2.0f32).to_le_bytes());
    let path = scratch_file("bad.raw", &bad);
    // Default readings: the kernel's own pass finds the bad voxel; A3: the reader's check.
    for (reversed, return_attenuation) in [(false, false), (true, false), (false, true)] {
        let options = RenderOptions {
            view: ViewAxis {
                axis: Axis::Z,
                reversed,
            },
            readings: crate::model::ReportReadings {
                return_attenuation,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut sequential = RawReader::open(&path, dims, RawFormat::default()).unwrap();
        let expect = render_source(
            &mut sequential,
            &RenderOptions {
                parallel: false,
                ..options
            },
            &mut |_, _| {},
        )
        .unwrap_err()
        .to_string();
        assert!(
            expect.contains(if reversed { "NaN" } else { "negative" }),
            "{expect}"
        );
        let reader = RawReader::open(&path, dims, RawFormat::default()).unwrap();
        for workers in [2, 3, 5] {
            let concurrent = slab::render_concurrent(
                reader.concurrent().unwrap(),
                dims,
                &options,
                workers,
                &mut |_, _| {},
            );
            assert!(concurrent.is_err());
        }
        let mut reader = RawReader::open(&path, dims, RawFormat::default()).unwrap();
        let err = render_source(&mut reader, &options, &mut |_, _| {}).unwrap_err();
        assert_eq!(err.to_string(), expect);
    }
}

/// A source that makes planes on the fly: the volume never exists in memory.
struct Generated {
    dims: Dims,
    largest_request: usize,
}

impl PlaneSource for Generated {
    fn dims(&self) -> Dims {
        self.dims
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), formats::FormatError> {
        self.largest_request = self.largest_request.max(out.len());
        for (n, d) in out.iter_mut().enumerate() {
            *d = if n == 0 && k == self.dims.nz - 1 {
                f32::INFINITY
            } else {
                1.0
            };
        }
        Ok(())
    }
}

#[test]
fn tall_volume_streams_in_plane_sized_pieces() {
    // 3×2×200000: 1.2 M voxels handed over one plane (6 values) at a time.
    let mut src = Generated {
        dims: Dims::new(3, 2, 200_000).unwrap(),
        largest_request: 0,
    };
    let mut calls = 0;
    let r = render_source(&mut src, &RenderOptions::default(), &mut |_, _| calls += 1).unwrap();
    assert_eq!(src.largest_request, 6);
    assert_eq!(calls, 200_000usize.div_ceil(DEFAULT_SLAB_PLANES));
    // 200000 one-plane cubes reflect 1 − 0.995^200000 = 1 − 10⁻⁴³⁵ of the light: white.
    assert!((r.particles[1] - 255.0).abs() < 1e-9);
    assert_eq!(r.surface[0], 199_999);
    assert_eq!(r.surface[1], NO_SURFACE);
}

#[test]
fn obstacle_at_depth_k_with_particles_in_front() {
    // A flat wall at k = 5 behind 5 one-plane cubes: inside (i, j ≥ 3) the wall is seen at peak
    // gain 1 through Iₜ = 0.995⁵: 255·(R + 0.995⁵) with R = 1 − 0.995⁵ → exactly 255.
    let dims = Dims::new(8, 8, 9).unwrap();
    let v = volume(dims, |_, _, k| if k >= 5 { f32::INFINITY } else { 1.0 });
    let r = render_volume(&v, &RenderOptions::default()).unwrap();
    let t5 = 0.995f64.powi(5);
    for u in 0..8 {
        for w in 0..8 {
            let idx = u * 8 + w;
            assert_eq!(r.surface[idx], 5);
            let expect_particles = 255.0 * (1.0 - t5);
            assert!((r.particles[idx] - expect_particles).abs() < 1e-10);
            let gain = if u >= 3 && w >= 3 { 1.0 } else { 0.0 };
            assert!((r.intensity[idx] - expect_particles - 255.0 * gain * t5).abs() < 1e-10);
        }
    }
}
