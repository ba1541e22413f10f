//! Curvilinear → lattice resampling rate (lattice points/s) for a 1-M-node block (100³, bent
//! and sheared), onto the default lattice (about 1 M points), all cores; beside, in the same
//! run, the floor of the work: trilinear interpolation at lattice points whose cell and
//! parametric coordinates are found by division on a uniform grid (no search, no Newton).
//!
//! `cargo bench -p tunnelvis-formats --features bench --bench resample -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use formats::resample::{CurvilinearBlock, Outside, default_lattice, resample};
use rayon::prelude::*;
use std::hint::black_box;

const N: usize = 100;

fn bent_grid() -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let h = 1.0 / (N - 1) as f64;
    let (mut x, mut y, mut z, mut f) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..N {
        for j in 0..N {
            for i in 0..N {
                let (u, v, w) = (i as f64 * h, j as f64 * h, k as f64 * h);
                let px = u + 0.2 * v;
                let py = v + 0.1 * (std::f64::consts::PI * u).sin();
                let pz = w * (1.0 + 0.3 * u);
                x.push(px);
                y.push(py);
                z.push(pz);
                f.push(1.0 + px + 2.0 * py - pz);
            }
        }
    }
    (x, y, z, f)
}

fn bench(c: &mut Criterion) {
    let (x, y, z, f) = bent_grid();
    let block = CurvilinearBlock {
        dims: [N, N, N],
        x: &x,
        y: &y,
        z: &z,
        iblank: None,
    };
    let lattice = default_lattice(&[block]).unwrap();
    let points = lattice.dims.len() as u64;
    let mut g = c.benchmark_group("resample_1M_nodes");
    g.throughput(Throughput::Elements(points));
    g.sample_size(10);
    g.bench_function("bent_block_point_location", |b| {
        b.iter(|| black_box(resample(&block, &f, &lattice, Outside::Empty).unwrap()))
    });
    // Baseline: the same number of trilinear interpolations with the cell known by division.
    let d = lattice.dims;
    g.bench_function("baseline_known_cell_trilinear", |b| {
        b.iter(|| {
            let mut out = vec![0.0f32; d.len()];
            out.par_chunks_mut(d.plane_len())
                .enumerate()
                .for_each(|(k, plane)| {
                    let s = (N - 1) as f64;
                    for (m, o) in plane.iter_mut().enumerate() {
                        let p = [
                            (m % d.nx) as f64 / (d.nx - 1) as f64 * s,
                            (m / d.nx) as f64 / (d.ny - 1) as f64 * s,
                            k as f64 / (d.nz - 1).max(1) as f64 * s,
                        ];
                        let c = p.map(|v| (v.floor() as usize).min(N - 2));
                        let t = [p[0] - c[0] as f64, p[1] - c[1] as f64, p[2] - c[2] as f64];
                        let mut v = 0.0;
                        for corner in 0..8 {
                            let (a, bb, cc) = (corner & 1, (corner >> 1) & 1, corner >> 2);
                            let w = (if a == 1 { t[0] } else { 1.0 - t[0] })
                                * (if bb == 1 { t[1] } else { 1.0 - t[1] })
                                * (if cc == 1 { t[2] } else { 1.0 - t[2] });
                            v += w * f[(c[0] + a) + N * ((c[1] + bb) + N * (c[2] + cc))];
                        }
                        *o = v as f32;
                    }
                });
            black_box(out)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
