//! Fuzz PLOT3D grids through resampling (issue 23): any bytes as a grid under layout
//! detection, then every block that reads resampled onto the default lattice and onto a small
//! lattice chosen by the input, with a field derived from the coordinates. Never a panic, never
//! an allocation beyond the documented bounds (the lattice limit, the cell index's buckets and
//! entries), and a refusal (too many cell tests for a tangled grid) instead of unbounded work.
#![no_main]

use formats::plot3d::{LayoutHints, parse_grid};
use formats::resample::{
    CurvilinearBlock, MAX_LATTICE_POINTS, Outside, default_lattice, lattice_with, resample_blocks,
};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|bytes: &[u8]| {
    let Ok(file) = parse_grid(bytes, Path::new("<fuzz>"), &LayoutHints::default()) else {
        return;
    };
    let fields: Vec<Vec<f64>> = file
        .blocks
        .iter()
        .map(|b| b.x.iter().zip(&b.y).map(|(x, y)| x - y).collect())
        .collect();
    let blocks: Vec<CurvilinearBlock<'_>> = file
        .blocks
        .iter()
        .map(|g| CurvilinearBlock {
            dims: g.dims,
            x: &g.x,
            y: &g.y,
            z: &g.z,
            iblank: g.iblank.as_deref(),
        })
        .collect();
    let pairs: Vec<(CurvilinearBlock<'_>, &[f64])> = blocks
        .iter()
        .zip(&fields)
        .map(|(b, f)| (*b, f.as_slice()))
        .collect();
    let small = bytes.last().copied().unwrap_or(0);
    let n = [
        usize::from(small % 7) + 1,
        usize::from(small / 7 % 7) + 1,
        usize::from(small / 49 % 3) + 1,
    ];
    let mut lattices = Vec::new();
    if let Ok(l) = default_lattice(&blocks) {
        assert!(l.dims.len() <= MAX_LATTICE_POINTS);
        lattices.push(l);
    }
    if let Ok(l) = lattice_with(&blocks, n) {
        lattices.push(l);
    }
    for lattice in lattices {
        if let Ok(r) = resample_blocks(&pairs, &lattice, Outside::Solid) {
            assert_eq!(r.values.len(), lattice.dims.len());
            assert_eq!(r.inside + r.blanked + r.outside, r.values.len());
            for v in &r.values {
                assert!(!v.is_nan() || fields.iter().flatten().any(|f| f.is_nan() || f.is_infinite()));
            }
        }
    }
});
