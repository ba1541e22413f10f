//! `--method shear-warp` (issue 28) beside its same-run baselines, on the dense volume of the
//! other benches (N = 0…20 planes in every cube, a solid sphere of radius 0.15·n):
//! * `shear_warp_N` (in memory): shear-warp at (yaw, pitch) = (35°, 25°) and (10°, 5°), beside
//!   `baseline read pass` (a 16-lane sum over every voxel, all cores) and `baseline
//!   axis-aligned` (the axis-aligned renderer on the same volume); at N = 256 also `exact` at
//!   (35°, 25°) for the ratio between the two rotated methods;
//! * `shear_warp_N_file`: the same views from the volume as a raw f32 file in the page cache
//!   (`render_shear_warp_source`: the planes streamed, read by the band workers with positioned
//!   reads, as `tunnelvis volume --method shear-warp` does), beside `baseline read file` (read
//!   the file once through a 128 KiB buffer, as `cat` does) and `baseline axis-aligned file`
//!   (`render_source` on the same file, the path of `tunnelvis volume`).
//!
//! Throughput is in voxels of the volume. The samples each render composites and the state it
//! held are printed on stderr.
//!
//! `cargo bench -p tunnelvis-volume --features bench --bench shear_warp -- --warm-up-time 1 --measurement-time 3`
//! (`SHEAR_WARP_N=256` or `512` for one size; both by default; the files go to the temporary
//! directory and are removed at the end).

use criterion::measurement::WallTime;
use criterion::{
    BenchmarkGroup, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main,
};
use formats::raw::{RawFormat, RawReader};
use rayon::prelude::*;
use std::hint::black_box;
use std::io::Read;
use std::path::{Path, PathBuf};
use volume::render::{RenderOptions, render_source, render_volume};
use volume::rotated::{Method, RotatedOptions, render_rotated};
use volume::shear_warp::{render_shear_warp, render_shear_warp_source};
use volume::view::{Rotation, ViewSetup};
use volume::{Dims, Volume};

/// The benches' dense volume: N = ⌊0.65·h⌋, h = 0…31 a hash of the voxel index, and a solid
/// sphere (the same bytes as `test_volume` of `render.rs` and `dense_volume` of `rotated.rs`).
fn dense_volume(n: usize) -> Volume {
    let dims = Dims::new(n, n, n).unwrap();
    let c = (n as f64 - 1.0) / 2.0;
    let r2 = (0.15 * n as f64).powi(2);
    let data = (0..dims.len())
        .into_par_iter()
        .map(|idx| {
            let (i, j, k) = (idx % n, idx / n % n, idx / (n * n));
            let d2 = (i as f64 - c).powi(2) + (j as f64 - c).powi(2) + (k as f64 - c).powi(2);
            if d2 < r2 {
                f32::INFINITY
            } else {
                ((idx as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 59) as f32 * 0.65
            }
        })
        .collect();
    Volume::new(dims, data).unwrap()
}

/// The two views of the issue.
const VIEWS: [(f64, f64); 2] = [(35.0, 25.0), (10.0, 5.0)];

fn view(yaw: f64, pitch: f64, method: Method) -> RotatedOptions {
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

/// 16 independent lanes, so the loop vectorises and runs at memory speed.
fn lane_sum(data: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 16];
    let chunks = data.chunks_exact(16);
    let tail: f32 = chunks.remainder().iter().sum();
    for c in chunks {
        for (l, &v) in lanes.iter_mut().zip(c) {
            *l += v.min(1e30);
        }
    }
    lanes.iter().sum::<f32>() + tail
}

/// Read a file once through a 128 KiB buffer (what `cat FILE > /dev/null` does).
fn read_file(path: &Path) -> u64 {
    let mut f = std::fs::File::open(path).unwrap();
    let mut buf = vec![0u8; 128 << 10];
    let mut acc = 0u64;
    loop {
        let n = f.read(&mut buf).unwrap();
        if n == 0 {
            return acc;
        }
        acc += buf[n - 1] as u64;
    }
}

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("tunnelvis-bench-{}-{name}", std::process::id()))
}

fn in_memory(g: &mut BenchmarkGroup<'_, WallTime>, vol: &Volume) {
    g.bench_function(BenchmarkId::new("baseline read pass", "all cores"), |b| {
        b.iter(|| black_box(vol.data().par_chunks(1 << 18).map(lane_sum).sum::<f32>()))
    });
    g.bench_function(
        BenchmarkId::new("baseline axis-aligned", "all cores"),
        |b| b.iter(|| black_box(render_volume(vol, &RenderOptions::default()).unwrap())),
    );
    for (yaw, pitch) in VIEWS {
        let o = view(yaw, pitch, Method::ShearWarp);
        let (_, stats) = render_shear_warp(vol, &o).unwrap();
        eprintln!(
            "shear-warp ({yaw}, {pitch}): {} samples, {} rays, principal axis {}, state {:.1} MiB",
            stats.samples,
            stats.rays,
            stats.axis,
            stats.state_bytes as f64 / (1 << 20) as f64
        );
        g.bench_function(
            BenchmarkId::new("shear-warp", format!("({yaw}, {pitch})")),
            |b| b.iter(|| black_box(render_shear_warp(vol, &o).unwrap())),
        );
    }
    if vol.dims().nx <= 256 {
        let o = view(35.0, 25.0, Method::Exact);
        g.bench_function(BenchmarkId::new("exact", "(35, 25)"), |b| {
            b.iter(|| black_box(render_rotated(vol, &o).unwrap()))
        });
    }
}

fn from_file(g: &mut BenchmarkGroup<'_, WallTime>, path: &Path, dims: Dims) {
    g.bench_function(BenchmarkId::new("baseline read file", "cat"), |b| {
        b.iter(|| black_box(read_file(path)))
    });
    g.bench_function(
        BenchmarkId::new("baseline axis-aligned file", "all cores"),
        |b| {
            b.iter(|| {
                let mut reader = RawReader::open(path, dims, RawFormat::default()).unwrap();
                black_box(
                    render_source(&mut reader, &RenderOptions::default(), &mut |_, _| {}).unwrap(),
                )
            })
        },
    );
    for (yaw, pitch) in VIEWS {
        let o = view(yaw, pitch, Method::ShearWarp);
        let mut reader = RawReader::open(path, dims, RawFormat::default()).unwrap();
        let (_, stats) = render_shear_warp_source(&mut reader, &o).unwrap();
        eprintln!(
            "shear-warp file ({yaw}, {pitch}): streamed {}, state {:.1} MiB",
            stats.streamed,
            stats.state_bytes as f64 / (1 << 20) as f64
        );
        g.bench_function(
            BenchmarkId::new("shear-warp file", format!("({yaw}, {pitch})")),
            |b| {
                b.iter(|| {
                    let mut reader = RawReader::open(path, dims, RawFormat::default()).unwrap();
                    black_box(render_shear_warp_source(&mut reader, &o).unwrap())
                })
            },
        );
    }
}

fn bench(c: &mut Criterion) {
    let sizes: Vec<usize> = match std::env::var("SHEAR_WARP_N") {
        Ok(v) => v.split(',').filter_map(|s| s.trim().parse().ok()).collect(),
        Err(_) => vec![256, 512],
    };
    for n in sizes {
        let vol = dense_volume(n);
        let voxels = vol.dims().len() as u64;
        {
            let mut g = c.benchmark_group(format!("shear_warp_{n}"));
            g.sample_size(10);
            g.throughput(Throughput::Elements(voxels));
            in_memory(&mut g, &vol);
            g.finish();
        }
        let path = scratch(&format!("dense{n}.raw"));
        let bytes: Vec<u8> = vol.data().iter().flat_map(|d| d.to_le_bytes()).collect();
        std::fs::write(&path, bytes).unwrap();
        let dims = vol.dims();
        drop(vol);
        {
            let mut g = c.benchmark_group(format!("shear_warp_{n}_file"));
            g.sample_size(10);
            g.throughput(Throughput::Elements(voxels));
            from_file(&mut g, &path, dims);
            g.finish();
        }
        let _ = std::fs::remove_file(&path);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
