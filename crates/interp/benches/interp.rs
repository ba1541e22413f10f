//! Throughput of the Chapter-2 pipeline: Akima (1978, 1996) and rbf gridding of 10⁴ scattered
//! points onto 500×500,
//! refinement of 100×100 by 8, and the whole taps → 450×450 display chain.
//! Run: `cargo bench -p tunnelvis-interp -- --warm-up-time 1 --measurement-time 3`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use interp::akima::{AkimaInterpolant, AkimaOptions};
use interp::franke::{franke, scattered_points};
use interp::{Grid, RbfInterpolant, RbfOptions, Sample, Samples, linspace, refine, sample_lattice};

fn franke_samples(n: usize) -> Samples {
    Samples::new(
        scattered_points(n, 1)
            .into_iter()
            .map(|(x, y)| Sample {
                x,
                y,
                z: franke(1, x, y),
            })
            .collect(),
    )
    .unwrap()
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("interp");
    g.sample_size(10);

    let s = franke_samples(10_000 - 4);
    g.throughput(Throughput::Elements(500 * 500));
    g.bench_function("akima_10k_points_to_500x500", |b| {
        b.iter(|| {
            AkimaInterpolant::new(&s, AkimaOptions::default())
                .unwrap()
                .grid(linspace(0.0, 1.0, 500), linspace(0.0, 1.0, 500))
                .unwrap()
        })
    });

    g.bench_function("akima1996_10k_points_to_500x500", |b| {
        let opts = AkimaOptions {
            method: interp::AkimaMethod::Akima1996,
            ..Default::default()
        };
        b.iter(|| {
            AkimaInterpolant::new(&s, opts)
                .unwrap()
                .grid(linspace(0.0, 1.0, 500), linspace(0.0, 1.0, 500))
                .unwrap()
        })
    });

    // Issue 30's speed goal: rbf in at most twice akima1996's time (the two run back to back).
    g.bench_function("rbf_10k_points_to_500x500", |b| {
        b.iter(|| {
            RbfInterpolant::new(&s, RbfOptions::default())
                .unwrap()
                .grid(linspace(0.0, 1.0, 500), linspace(0.0, 1.0, 500))
                .unwrap()
        })
    });

    let coarse = Grid::from_fn(linspace(0.0, 1.0, 100), linspace(0.0, 1.0, 100), |x, y| {
        franke(1, x, y)
    })
    .unwrap();
    g.throughput(Throughput::Elements(793 * 793));
    g.bench_function("refine_100x100_by_8", |b| {
        b.iter(|| refine(&coarse, 8, 8).unwrap())
    });

    // Report Ch. 2 end to end: ~200 taps → 41×41 Akima grid → ×8 splines + Coons → 450×450
    // bilinear pixels.
    let taps = franke_samples(196);
    g.throughput(Throughput::Elements(450 * 450));
    g.bench_function("pipeline_200_taps_to_450x450", |b| {
        b.iter(|| {
            let (grid, _) = AkimaInterpolant::new(&taps, AkimaOptions::default())
                .unwrap()
                .grid(linspace(0.0, 1.0, 41), linspace(0.0, 1.0, 41))
                .unwrap();
            let fine = refine(&grid, 8, 8).unwrap();
            sample_lattice(&fine, linspace(0.0, 1.0, 450), linspace(0.0, 1.0, 450)).unwrap()
        })
    });
    g.finish();
}

criterion_group!(interp_benches, benches);
criterion_main!(interp_benches);
