//! Rotated views (report Ch. 5.2) and time-sequence frames (Ch. 5.3), each beside a same-run
//! baseline:
//! * `rotated_N` (N = 256, or `ROTATED_N=512`): exact (3-D DDA) samples/s (cubes crossed, all
//!   cores) at yaw 30°, pitch 20°, light at the eye and a separate light, and `nearest`, on a
//!   dense random volume (N = 0…20 planes in every cube, a solid sphere); rays and samples per
//!   render are printed (rays/s = rays / time). Baselines in the same group: a plain pass
//!   summing every voxel of the volume (the memory read pass) and the axis-aligned renderer
//!   (voxels/s = samples/s of a view along k).
//! * `rotated_plume_N`: exact, light at the eye, on the synthetic plume at N³ (smoke in part of
//!   the box, a sphere), beside the same two baselines on the plume.
//! * `sequence_150`: frames/s of the synthetic 150³ time sequence (plume at advance ½ + render);
//!   baseline: the render alone.
//!
//! `cargo bench -p tunnelvis-volume --features bench --bench rotated -- --warm-up-time 1 --measurement-time 3`
//! (`ROTATED_N=512` for the 512³ case.)

use criterion::measurement::WallTime;
use criterion::{
    BenchmarkGroup, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main,
};
use formats::synthetic::{PlumeParams, plume};
use glam::DVec3;
use rayon::prelude::*;
use std::hint::black_box;
use volume::phase::PhaseFunction;
use volume::render::{RenderOptions, render_volume};
use volume::rotated::{Light, Method, RotatedOptions, render_rotated_with_stats};
use volume::view::{Rotation, ViewSetup};
use volume::{Dims, Volume};

/// Smoke-like densities 0…20 everywhere (every cube is sampled) and a solid sphere.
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
                let h = (idx as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 59;
                h as f32 * 0.65
            }
        })
        .collect();
    Volume::new(dims, data).unwrap()
}

/// The same-run baselines of a group, per voxel: a plain pass summing every voxel (all cores) and
/// the axis-aligned render.
fn baselines(g: &mut BenchmarkGroup<'_, WallTime>, vol: &Volume) {
    g.throughput(Throughput::Elements(vol.dims().len() as u64));
    g.bench_function(BenchmarkId::new("baseline sum pass", "voxels"), |b| {
        b.iter(|| {
            let sum: f64 = vol
                .data()
                .par_chunks(1 << 16)
                .map(|c| c.iter().map(|&d| d.min(1e30) as f64).sum::<f64>())
                .sum();
            black_box(sum)
        })
    });
    g.bench_function(BenchmarkId::new("baseline axis-aligned", "voxels"), |b| {
        b.iter(|| black_box(render_volume(vol, &RenderOptions::default()).unwrap()))
    });
}

fn bench(c: &mut Criterion) {
    let n: usize = std::env::var("ROTATED_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256);
    let vol = dense_volume(n);
    let mut g = c.benchmark_group(format!("rotated_{n}"));
    g.sample_size(10);
    baselines(&mut g, &vol);
    let rotation = Rotation {
        yaw: 30.0,
        pitch: 20.0,
        roll: 0.0,
    };
    let cases = [
        ("exact eye-light", Method::Exact, None),
        (
            "exact side light",
            Method::Exact,
            Some(Light {
                toward: DVec3::new(1.0, 0.3, 0.0),
                phase: PhaseFunction::HenyeyGreenstein { g: 0.3 },
            }),
        ),
        ("nearest eye-light", Method::Nearest, None),
    ];
    for (label, method, light) in cases {
        let options = RotatedOptions {
            view: ViewSetup {
                rotation,
                ..Default::default()
            },
            method,
            light,
            ..Default::default()
        };
        let (_, stats) = render_rotated_with_stats(&vol, &options).unwrap();
        eprintln!(
            "{label}: {} rays, {} samples per render",
            stats.rays, stats.samples
        );
        g.throughput(Throughput::Elements(stats.samples));
        g.bench_function(BenchmarkId::new(label, "samples"), |b| {
            b.iter(|| black_box(render_rotated_with_stats(&vol, &options).unwrap()))
        });
    }
    g.finish();

    let plume_volume = plume(&PlumeParams {
        size: n,
        ..Default::default()
    });
    let mut p = c.benchmark_group(format!("rotated_plume_{n}"));
    p.sample_size(10);
    baselines(&mut p, &plume_volume);
    let options = RotatedOptions {
        view: ViewSetup {
            rotation,
            ..Default::default()
        },
        ..Default::default()
    };
    let (_, stats) = render_rotated_with_stats(&plume_volume, &options).unwrap();
    eprintln!(
        "plume exact eye-light: {} rays, {} samples per render",
        stats.rays, stats.samples
    );
    p.throughput(Throughput::Elements(stats.samples));
    p.bench_function(BenchmarkId::new("exact eye-light", "samples"), |b| {
        b.iter(|| black_box(render_rotated_with_stats(&plume_volume, &options).unwrap()))
    });
    p.finish();

    let mut s = c.benchmark_group("sequence_150");
    s.sample_size(10);
    s.throughput(Throughput::Elements(1));
    let frame = plume(&PlumeParams {
        advance: 0.5,
        ..Default::default()
    });
    s.bench_function(BenchmarkId::new("baseline render only", "frames"), |b| {
        b.iter(|| black_box(render_volume(&frame, &RenderOptions::default()).unwrap()))
    });
    s.bench_function(BenchmarkId::new("plume + render", "frames"), |b| {
        b.iter(|| {
            let v = plume(&PlumeParams {
                advance: 0.5,
                ..Default::default()
            });
            black_box(render_volume(&v, &RenderOptions::default()).unwrap())
        })
    });
    s.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
