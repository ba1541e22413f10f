//! Contour-map speed (issue 9): display units per second classified (bilinear value on the
//! refined surface + level) and encoded as a 4115 stream (per-row RASTER/RUNLENGTH choice), for
//! a 450×450 and a 1280×1024 map, beside a same-run baseline: filling the raster's bytes
//! (`memset`). Run: `cargo bench -p tunnelvis --features bench --bench contour`.

use std::hint::black_box;

use contour::{ContourOptions, LevelChoice, map_only};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use interp::{Grid, linspace};

fn fine_grid() -> Grid {
    // a smooth Cp-like field on the report's 41×41 grid, refined ×8 as the demo does
    let g = Grid::from_fn(linspace(0.0, 1.0, 41), linspace(0.0, 1.0, 41), |x, y| {
        -1.2 * (-8.0 * (x - 0.1 - 0.3 * y).powi(2)).exp() + 0.3 * x - 0.2 * y * y
    })
    .expect("grid");
    interp::refine(&g, 8, 8).expect("refine")
}

fn bench(c: &mut Criterion) {
    let fine = fine_grid();
    for (w, h) in [(450u32, 450u32), (1280, 1024)] {
        let opts = ContourOptions {
            levels: LevelChoice::Count(16),
            range: None,
            palette: scene::palette::DIVERGING,
            size: (w, h),
            isolines: false,
            isoline_labels: false,
            taps: Vec::new(),
            planform: None,
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
        };
        let mut g = c.benchmark_group(format!("contour {w}x{h}"));
        g.throughput(Throughput::Elements(u64::from(w) * u64::from(h)));
        g.bench_function("baseline: memset of the raster", |b| {
            let mut buf = vec![0u8; (w * h) as usize];
            b.iter(|| {
                buf.fill(black_box(7));
                black_box(&buf);
            })
        });
        g.bench_function("classify", |b| {
            b.iter(|| black_box(map_only(black_box(&fine), &opts).expect("map")))
        });
        let map = map_only(&fine, &opts).expect("map");
        g.bench_function("encode .tek", |b| {
            let mut out = Vec::with_capacity(1 << 20);
            b.iter(|| {
                out.clear();
                tek4115::encode_scene(
                    &map.scene,
                    &tek4115::SceneEncodeOptions::default(),
                    &mut out,
                )
                .expect("encode");
                black_box(out.len())
            })
        });
        g.bench_function("classify + encode", |b| {
            let mut out = Vec::with_capacity(1 << 20);
            b.iter(|| {
                out.clear();
                let m = map_only(black_box(&fine), &opts).expect("map");
                tek4115::encode_scene(&m.scene, &tek4115::SceneEncodeOptions::default(), &mut out)
                    .expect("encode");
                black_box(out.len())
            })
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
