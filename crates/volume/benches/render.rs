//! Render throughput (voxels/s) for 150³ and 512³ f32 volumes, single thread and all cores,
//! beside the machine's memory bandwidth measured on the same bytes in the same run
//! (a sum over the f32 samples, one core and all cores).
//!
//! `cargo bench -p tunnelvis-volume --bench render -- --warm-up-time 1 --measurement-time 3`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rayon::prelude::*;
use std::hint::black_box;
use volume::render::{RenderOptions, render_volume};
use volume::{Dims, Volume};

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
        let plume = volume::synthetic::plume(&volume::synthetic::PlumeParams::default());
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
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
