//! Issue 24's speed bounds, each beside its baseline in the same run:
//! * `upsample_64x4`: `--upsample 4` of a 64³ lattice (the trilinear plane source of
//!   `formats::trilinear`, streamed into `render_source` as `tunnelvis volume` does) beside the
//!   render of the same 253³ lattice (4·63 + 1 nodes per axis) from memory. Bound: ≤ 3×.
//! * `normals_150`: a turned view (yaw 35°, pitch 25°, exact) of a 150³ volume with a solid
//!   sphere, `--normals smooth` beside the report's facets.
//! * `color_by_256`: `--color-by` (the three channel volumes of `volume::tint` and their three
//!   grey renders, as `PictureJob::render_color_by` makes them) beside the grey render of the
//!   same 256³ volume, in the axis view and a turned shear-warp view. Bound: ≤ 2×.
//!
//! `cargo bench -p tunnelvis-volume --features bench --bench pictures -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, criterion_group, criterion_main};
use formats::trilinear::{Trilinear, upsampled_dims};
use rayon::prelude::*;
use std::hint::black_box;
use volume::normals::Normals;
use volume::render::{RenderOptions, render_source, render_volume};
use volume::rotated::{Method, RotatedOptions, render_rotated};
use volume::view::{Rotation, ViewSetup};
use volume::{Dims, Volume};

/// Smoke-like densities 0…20 and a solid sphere of radius 0.15·n.
fn test_volume(n: usize) -> Volume {
    let dims = Dims::new(n, n, n).unwrap();
    let c = (n as f64 - 1.0) / 2.0;
    let r2 = (0.15 * n as f64).powi(2);
    let data = (0..dims.len())
        .into_par_iter()
        .map(|idx| {
            let (i, j, k) = (idx % n, (idx / n) % n, idx / (n * n));
            let (x, y, z) = (i as f64 - c, j as f64 - c, k as f64 - c);
            if x * x + y * y + z * z < r2 {
                f32::INFINITY
            } else {
                (10.0 + 10.0 * (0.21 * x).sin() * (0.13 * y + 0.07 * z).cos()) as f32
            }
        })
        .collect();
    Volume::new(dims, data).unwrap()
}

fn upsample(c: &mut Criterion) {
    let coarse = test_volume(64);
    let fine_dims = upsampled_dims(coarse.dims(), 4).unwrap();
    // the 253³ lattice itself, in memory (made by the same upsampling, outside the timing)
    let mut planes = Trilinear::new(coarse.clone(), fine_dims);
    let fine = Volume::read_from(&mut planes).unwrap();
    let options = RenderOptions::default();
    let mut g = c.benchmark_group("upsample_64x4");
    g.sample_size(10);
    g.bench_function("render 253³ from memory", |b| {
        b.iter(|| black_box(render_volume(&fine, &options).unwrap()))
    });
    g.bench_function("upsample 4 of 64³ alone", |b| {
        let mut plane = vec![0.0f32; fine_dims.plane_len()];
        b.iter(|| {
            let mut source = Trilinear::new(coarse.clone(), fine_dims);
            for k in 0..fine_dims.nz {
                formats::PlaneSource::read_plane(&mut source, k, &mut plane).unwrap();
            }
            black_box(&plane);
        })
    });
    g.bench_function("upsample 4 of 64³ and render", |b| {
        b.iter(|| {
            let mut source = Trilinear::new(coarse.clone(), fine_dims);
            black_box(render_source(&mut source, &options, &mut |_, _| {}).unwrap())
        })
    });
    g.finish();
}

fn normals(c: &mut Criterion) {
    let vol = test_volume(150);
    let options = |normals| RotatedOptions {
        view: ViewSetup {
            rotation: Rotation {
                yaw: 35.0,
                pitch: 25.0,
                roll: 0.0,
            },
            ..Default::default()
        },
        method: Method::Exact,
        normals,
        ..Default::default()
    };
    let mut g = c.benchmark_group("normals_150");
    g.sample_size(10);
    for (name, n) in [("facets", Normals::Facets), ("smooth", Normals::Smooth)] {
        let o = options(n);
        g.bench_function(name, |b| {
            b.iter(|| black_box(render_rotated(&vol, &o).unwrap()))
        });
    }
    g.finish();
}

fn color_by(c: &mut Criterion) {
    let vol = test_volume(256);
    let n = 256;
    // C: a smooth field over the palette
    let values: Vec<f32> = (0..vol.dims().len())
        .map(|idx| {
            let (i, j, k) = (idx % n, (idx / n) % n, idx / (n * n));
            ((0.02 * i as f64).sin() + (0.03 * j as f64 + 0.01 * k as f64).cos()) as f32
        })
        .collect();
    let palette = volume::tint::DEFAULT_PALETTE;
    let readings = volume::ReportReadings::default();
    let channel = volume::tint::channel_readings(&readings);
    let mut g = c.benchmark_group("color_by_256");
    g.sample_size(10);
    let axis = RenderOptions::default();
    g.bench_function("axis grey", |b| {
        b.iter(|| black_box(render_volume(&vol, &axis).unwrap()))
    });
    g.bench_function("axis --color-by (one pass)", |b| {
        b.iter(|| {
            black_box(
                volume::render::tinted::render_tinted_z(
                    &vol,
                    &values,
                    &readings,
                    axis.view,
                    &palette,
                    (-2.0, 2.0),
                )
                .unwrap(),
            )
        })
    });
    g.bench_function("axis --color-by (3 channel renders)", |b| {
        let options = RenderOptions {
            readings: channel,
            ..axis
        };
        b.iter(|| {
            let channels = volume::tint::channel_volumes(
                &vol,
                &values,
                &readings,
                &palette,
                (-2.0, 2.0),
                false,
            )
            .unwrap();
            for v in &channels {
                black_box(render_volume(v, &options).unwrap());
            }
        })
    });
    let turned = RotatedOptions {
        view: ViewSetup {
            rotation: Rotation {
                yaw: 30.0,
                pitch: 20.0,
                roll: 0.0,
            },
            ..Default::default()
        },
        method: Method::ShearWarp,
        ..Default::default()
    };
    g.bench_function("shear-warp grey", |b| {
        b.iter(|| black_box(render_rotated(&vol, &turned).unwrap()))
    });
    g.bench_function("shear-warp --color-by", |b| {
        let options = RotatedOptions {
            readings: channel,
            ..turned
        };
        b.iter(|| {
            let channels = volume::tint::channel_volumes(
                &vol,
                &values,
                &readings,
                &palette,
                (-2.0, 2.0),
                true,
            )
            .unwrap();
            for v in &channels {
                black_box(render_rotated(v, &options).unwrap());
            }
        })
    });
    g.finish();
}

criterion_group!(benches, upsample, normals, color_by);
criterion_main!(benches);
