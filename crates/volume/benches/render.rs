//! Render throughput (voxels/s) for 150³ and 512³ f32 volumes, single thread and all cores,
//! beside the machine's memory bandwidth measured on the same bytes in the same run
//! (a sum over the f32 samples, one core and all cores), plus two end-to-end groups:
//! * `volume_512/render raw file`: `render_source` on a 512³ raw f32 file in the page cache (the
//!   path of `tunnelvis volume`: column-block workers with positioned reads), beside
//!   `read file` (read the same file once into a 128 KiB buffer, as `cat` does);
//! * `sequence_150`: frames/s of 8 raw 150³ frames rendered as `tunnelvis animate` renders them
//!   (one frame per core in parallel, each opened, rendered and turned into grey levels), beside
//!   reading and summing the same frame files in the same parallel order.
//!
//! `cargo bench -p tunnelvis-volume --features bench --bench render -- --warm-up-time 1 --measurement-time 3`
//! (the files go to the temporary directory and are removed at the end).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use formats::raw::{RawFormat, RawReader};
use rayon::prelude::*;
use std::hint::black_box;
use std::io::Read;
use std::path::{Path, PathBuf};
use volume::render::{RenderOptions, render_source, render_volume};
use volume::{Dims, Volume};

/// Write `vol` as a raw little-endian f32 file.
fn write_raw(vol: &Volume, path: &Path) {
    let bytes: Vec<u8> = vol.data().iter().flat_map(|d| d.to_le_bytes()).collect();
    std::fs::write(path, bytes).unwrap();
}

/// Read a file once through a 128 KiB buffer (what `cat FILE > /dev/null` does), summing one
/// byte per block so nothing is optimised away.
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

/// `render_source` on a raw f32 file, as `tunnelvis volume` does.
fn render_file(path: &Path, dims: Dims) -> volume::Rendering {
    let mut reader = RawReader::open(path, dims, RawFormat::default()).unwrap();
    render_source(&mut reader, &RenderOptions::default(), &mut |_, _| {}).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("tunnelvis-bench-{}-{name}", std::process::id()))
}

/// A volume with smoke-like densities 0…20 and a solid sphere, generated in memory.
fn test_volume(n: usize) -> Volume {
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
                let h = (idx as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 59;
                h as f32 * 0.65
            }
        })
        .collect();
    Volume::new(dims, data).unwrap()
}

/// Sum with 16 independent lanes so the loop vectorises and runs at memory speed: the
/// "read the bytes once" baseline. (A single running f64 sum is bound by add latency instead.)
fn lane_sum(data: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 16];
    let chunks = data.chunks_exact(16);
    let tail: f32 = chunks.remainder().iter().sum();
    for c in chunks {
        for (l, &v) in lanes.iter_mut().zip(c) {
            *l += v;
        }
    }
    lanes.iter().sum::<f32>() + tail
}

fn bench(c: &mut Criterion) {
    {
        let plume = formats::synthetic::plume(&formats::synthetic::PlumeParams::default());
        let mut g = c.benchmark_group("plume_150");
        g.sample_size(10);
        g.throughput(Throughput::Elements(plume.dims().len() as u64));
        for (label, parallel) in [("1 core", false), ("all cores", true)] {
            let opts = RenderOptions {
                parallel,
                ..Default::default()
            };
            g.bench_function(BenchmarkId::new("render", label), |b| {
                b.iter(|| black_box(render_volume(&plume, &opts).unwrap()))
            });
        }
        g.finish();
    }
    for n in [150usize, 512] {
        let vol = test_volume(n);
        let voxels = vol.dims().len() as u64;
        let mut g = c.benchmark_group(format!("volume_{n}"));
        g.sample_size(10);
        g.throughput(Throughput::Elements(voxels));
        g.bench_function(BenchmarkId::new("sum_bytes", "1 core"), |b| {
            b.iter(|| black_box(lane_sum(vol.data())))
        });
        g.bench_function(BenchmarkId::new("sum_bytes", "all cores"), |b| {
            b.iter(|| black_box(vol.data().par_chunks(1 << 18).map(lane_sum).sum::<f32>()))
        });
        for (label, parallel) in [("1 core", false), ("all cores", true)] {
            let opts = RenderOptions {
                parallel,
                ..Default::default()
            };
            g.bench_function(BenchmarkId::new("render", label), |b| {
                b.iter(|| black_box(render_volume(&vol, &opts).unwrap()))
            });
        }
        if n == 512 {
            let path = scratch("512.raw");
            write_raw(&vol, &path);
            let dims = vol.dims();
            assert_eq!(
                render_file(&path, dims),
                render_volume(&vol, &RenderOptions::default()).unwrap()
            );
            g.bench_function(BenchmarkId::new("read file", "cat"), |b| {
                b.iter(|| black_box(read_file(&path)))
            });
            g.bench_function(BenchmarkId::new("render raw file", "all cores"), |b| {
                b.iter(|| black_box(render_file(&path, dims)))
            });
            let _ = std::fs::remove_file(&path);
        }
        g.finish();
    }
    sequence(c);
}

/// Frames/s of a 150³ sequence of raw files along the animate path, beside reading them.
fn sequence(c: &mut Criterion) {
    const FRAMES: usize = 8;
    let base = test_volume(150);
    let dims = base.dims();
    let paths: Vec<PathBuf> = (0..FRAMES)
        .map(|f| {
            // Each frame the smoke shifted by f planes (different bytes, the same work).
            let data: Vec<f32> = (0..dims.len())
                .map(|i| base.data()[(i + f * dims.plane_len()) % dims.len()])
                .collect();
            let path = scratch(&format!("frame{f:02}.raw"));
            write_raw(&Volume::new(dims, data).unwrap(), &path);
            path
        })
        .collect();
    let batch = rayon::current_num_threads().max(1);
    let mut g = c.benchmark_group("sequence_150");
    g.sample_size(10);
    g.throughput(Throughput::Elements(FRAMES as u64));
    g.bench_function(BenchmarkId::new("read frames", "frames"), |b| {
        b.iter(|| {
            for chunk in paths.chunks(batch) {
                black_box(chunk.par_iter().map(|p| read_file(p)).sum::<u64>());
            }
        })
    });
    g.bench_function(BenchmarkId::new("animate path", "frames"), |b| {
        b.iter(|| {
            for chunk in paths.chunks(batch) {
                let levels: Vec<Vec<u8>> = chunk
                    .par_iter()
                    .map(|p| {
                        let view = render_file(p, dims);
                        volume::display::DisplayImage::from_rendering(&view).levels()
                    })
                    .collect();
                black_box(levels);
            }
        })
    });
    g.finish();
    for p in &paths {
        let _ = std::fs::remove_file(p);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
