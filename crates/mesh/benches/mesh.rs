//! Hidden-line removal throughput (visible grid-line segments per second) for 50², 200² and
//! 500² grids of a smooth two-bump surface at the CLI's default view, beside the same
//! predicates tested all-pairs (Janssen's O(S·T) cost, 50² only: it is quadratic) as the
//! same-run baseline. The whole-process comparison with gnuplot's `set hidden3d` is
//! `crates/mesh/benches/vs_gnuplot.sh` (docs/mesh.md).
//!
//! `cargo bench -p tunnelvis-mesh --features bench -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use interp::{Grid, linspace};
use mesh::{Bucketing, Surface, View, visible_pieces_with};

/// The benchmark surface (also the gnuplot comparison's): two Gaussian bumps on [−1, 1]².
fn two_bumps(n: usize) -> Grid {
    let x = linspace(-1.0, 1.0, n);
    Grid::from_fn(x.clone(), x, |x, y| {
        (-((x - 0.35).powi(2) + (y - 0.2).powi(2)) * 8.0).exp()
            - 0.7 * (-((x + 0.4).powi(2) + (y + 0.3).powi(2)) * 6.0).exp()
    })
    .expect("valid grid")
}

fn hidden_lines(c: &mut Criterion) {
    let mut group = c.benchmark_group("hidden_lines");
    group.sample_size(10);
    let view = View::default();
    for n in [50usize, 200, 500] {
        let grid = two_bumps(n);
        let segments = 2 * n * (n - 1);
        group.throughput(Throughput::Elements(segments as u64));
        group.bench_with_input(BenchmarkId::new("bucketed", n), &grid, |b, g| {
            b.iter(|| {
                let s = Surface::new(black_box(g), &view).expect("surface");
                visible_pieces_with(&s, Bucketing::Uniform).pieces.len()
            })
        });
        if n == 50 {
            group.bench_with_input(BenchmarkId::new("all_pairs", n), &grid, |b, g| {
                b.iter(|| {
                    let s = Surface::new(black_box(g), &view).expect("surface");
                    visible_pieces_with(&s, Bucketing::AllPairs).pieces.len()
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, hidden_lines);
criterion_main!(benches);
