//! Hidden-line removal throughput (visible grid-line segments per second) of the methods —
//! quantitative invisibility over the silhouettes (the default), the same behind the
//! front-to-back horizon (3000 × 3 and 200² only, where it is not the default), the
//! per-triangle test over uniform bins, and all pairs (Janssen's O(S·T) cost, 50² only: it is
//! quadratic) as the same-run baseline — on the smooth two-bump surface at the CLI's default view: squares of
//! 50², 200² and 500², a graded 400 × 100 grid (x clustered towards the leading edge) and a
//! thin 3000 × 3 grid; and the grid CSV reader's bytes per second on the 500² file. The
//! whole-process comparison with gnuplot's `set hidden3d` is `crates/mesh/benches/vs_gnuplot.sh`
//! (docs/mesh.md).
//!
//! `cargo bench -p tunnelvis-mesh --features bench --bench mesh -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use interp::{ColumnSpec, Grid, linspace};
use mesh::{Bucketing, Surface, View, visible_pieces_with};

/// The benchmark surface (also the gnuplot comparison's): two Gaussian bumps on [−1, 1]², x
/// optionally graded (cosine clustering towards x = −1).
fn two_bumps(nx: usize, ny: usize, graded: bool) -> Grid {
    let x: Vec<f64> = if graded {
        (0..nx)
            .map(|i| {
                let t = i as f64 / (nx - 1) as f64;
                -1.0 + 2.0 * (1.0 - (t * std::f64::consts::FRAC_PI_2).cos())
            })
            .collect()
    } else {
        linspace(-1.0, 1.0, nx)
    };
    Grid::from_fn(x, linspace(-1.0, 1.0, ny), |x, y| {
        (-((x - 0.35).powi(2) + (y - 0.2).powi(2)) * 8.0).exp()
            - 0.7 * (-((x + 0.4).powi(2) + (y + 0.3).powi(2)) * 6.0).exp()
    })
    .expect("valid grid")
}

fn hidden_lines(c: &mut Criterion) {
    let mut group = c.benchmark_group("hidden_lines");
    group.sample_size(10);
    let view = View::default();
    let grids = [
        ("50x50", two_bumps(50, 50, false)),
        ("200x200", two_bumps(200, 200, false)),
        ("500x500", two_bumps(500, 500, false)),
        ("graded400x100", two_bumps(400, 100, true)),
        ("3000x3", two_bumps(3000, 3, false)),
    ];
    for (name, grid) in &grids {
        let segments = 2 * grid.nx() * grid.ny() - grid.nx() - grid.ny();
        group.throughput(Throughput::Elements(segments as u64));
        let mut methods = vec![
            ("silhouettes", Bucketing::Silhouettes),
            ("uniform", Bucketing::Uniform),
        ];
        if *name == "50x50" {
            methods.push(("all_pairs", Bucketing::AllPairs));
        }
        if *name == "3000x3" || *name == "200x200" {
            methods.push(("horizon", Bucketing::Horizon));
        }
        for (method, bucketing) in methods {
            group.bench_with_input(BenchmarkId::new(method, name), grid, |b, g| {
                b.iter(|| {
                    let s = Surface::new(black_box(g), &view).expect("surface");
                    visible_pieces_with(&s, bucketing).pieces.len()
                })
            });
        }
    }
    group.finish();
}

fn grid_csv(c: &mut Criterion) {
    let mut group = c.benchmark_group("grid_csv");
    group.sample_size(10);
    let text = interp::csv::grid_to_csv(&two_bumps(500, 500, false));
    group.throughput(Throughput::Bytes(text.len() as u64));
    let spec = ColumnSpec::default();
    group.bench_function("grid_text_500x500", |b| {
        b.iter(|| {
            interp::csv::GridText::parse(black_box(&text), "bench.csv")
                .and_then(|g| g.grid(&spec))
                .expect("grid")
                .nx()
        })
    });
    group.bench_function("table_500x500", |b| {
        b.iter(|| {
            interp::csv::Table::parse(black_box(&text), "bench.csv")
                .and_then(|t| interp::csv::grid_from_table(&t, &spec))
                .expect("grid")
                .nx()
        })
    });
    group.finish();
}

criterion_group!(benches, hidden_lines, grid_csv);
criterion_main!(benches);
