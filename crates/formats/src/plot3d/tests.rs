use super::writer::{function_bytes, grid_bytes, solution_bytes};
use super::*;
use proptest::prelude::*;

fn path() -> &'static Path {
    Path::new("<test>")
}

fn all_layouts(kind: Kind) -> Vec<Layout> {
    LayoutHints::default().candidates(kind)
}

/// Values that are exact in single precision, and an ugly double for double precision.
fn value(m: usize, b: usize, a: usize, double: bool) -> f64 {
    let v = (m as f64 * 0.25 + b as f64 * 10.0 + a as f64 * 100.0) - 7.5;
    if double { v + 1.0 / 3.0 } else { v }
}

fn grid_blocks(layout: Layout) -> Vec<GridBlock> {
    let dims: &[[usize; 3]] = if layout.multi_block {
        &[[3, 2, 4], [2, 5, 3]]
    } else {
        &[[4, 3, 2]]
    };
    let double = layout.precision == Precision::Double;
    dims.iter()
        .enumerate()
        .map(|(b, &d)| {
            let d = if layout.dim == 2 { [d[0], d[1], 1] } else { d };
            let n = d[0] * d[1] * d[2];
            GridBlock {
                dims: d,
                x: (0..n).map(|m| value(m, b, 0, double)).collect(),
                y: (0..n).map(|m| value(m, b, 1, double)).collect(),
                z: if layout.dim == 3 {
                    (0..n).map(|m| value(m, b, 2, double)).collect()
                } else {
                    vec![0.0; n]
                },
                iblank: layout
                    .iblank
                    .then(|| (0..n).map(|m| [1, 0, -2, 1][m % 4]).collect()),
            }
        })
        .collect()
}

#[test]
fn grid_round_trips_and_is_detected_in_every_layout() {
    for layout in all_layouts(Kind::Grid) {
        let blocks = grid_blocks(layout);
        let bytes = grid_bytes(&blocks, layout);
        let f = parse_grid(&bytes, path(), &LayoutHints::default())
            .unwrap_or_else(|e| panic!("[{layout}]: {e}"));
        assert_eq!(f.layout, layout);
        assert_eq!(f.surplus, 0);
        for (a, b) in f.blocks.iter().zip(&blocks) {
            assert_eq!(a.dims, b.dims);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a.x), bits(&b.x), "[{layout}]");
            assert_eq!(bits(&a.y), bits(&b.y));
            assert_eq!(bits(&a.z), bits(&b.z));
            assert_eq!(a.iblank, b.iblank);
        }
    }
}

fn solution_blocks(layout: Layout) -> Vec<SolutionBlock> {
    grid_blocks(layout)
        .into_iter()
        .enumerate()
        .map(|(b, g)| {
            let n = g.x.len();
            let nq = usize::from(layout.dim) + 2;
            SolutionBlock {
                dims: g.dims,
                freestream: [0.5, 2.0, 1e6, b as f64],
                q: (0..nq)
                    .map(|a| {
                        (0..n)
                            .map(|m| {
                                value(m, b, a, layout.precision == Precision::Double).abs() + 1.0
                            })
                            .collect()
                    })
                    .collect(),
            }
        })
        .collect()
}

#[test]
fn solution_and_function_files_round_trip_in_every_layout() {
    for layout in all_layouts(Kind::Solution) {
        let blocks = solution_blocks(layout);
        let bytes = solution_bytes(&blocks, layout);
        let f = parse_solution(&bytes, path(), &LayoutHints::default())
            .unwrap_or_else(|e| panic!("[{layout}]: {e}"));
        assert_eq!(f.layout, layout);
        assert_eq!(f.blocks, blocks, "[{layout}]");

        let functions: Vec<FunctionBlock> = blocks
            .iter()
            .map(|b| FunctionBlock {
                dims: b.dims,
                functions: b.q[..3].to_vec(),
            })
            .collect();
        let bytes = function_bytes(&functions, layout);
        let f = parse_function(&bytes, path(), &LayoutHints::default())
            .unwrap_or_else(|e| panic!("[{layout}]: {e}"));
        assert_eq!(f.layout, layout);
        assert_eq!(f.blocks, functions, "[{layout}]");
    }
}

#[test]
fn surplus_bytes_are_read_and_named() {
    let layout = Layout::default();
    let mut bytes = grid_bytes(&grid_blocks(layout), layout);
    bytes.extend_from_slice(&[0xde, 0xad, 0xbe, 0xef, 0, 0, 0]);
    let f = parse_grid(&bytes, path(), &LayoutHints::default()).unwrap();
    assert_eq!((f.layout, f.surplus), (layout, 7));
    let w = f.surplus_warning().unwrap();
    assert!(
        w.contains("7 surplus byte(s)")
            && w.contains(&format!(
                "byte offsets {}…{}",
                bytes.len() - 7,
                bytes.len() - 1
            )),
        "{w}"
    );
}

#[test]
fn exact_ties_name_the_deciding_flag() {
    let hints = LayoutHints {
        endian: Some(Endian::Big),
        records: Some(Records::None),
        iblank: Some(false),
        multi_block: Some(false),
        ..Default::default()
    };
    // Header words 1, 1, 1 then 12 zero bytes (24 in all) are both a 3-D single-precision
    // 1×1×1 grid (12 + 3·4) and a 2-D double-precision 1×1 grid whose x starts with the third
    // word (8 + 2·8): a genuine tie, named with both deciding flags.
    let mut tie = Vec::new();
    for v in [1u32, 1, 1] {
        tie.extend_from_slice(&v.to_be_bytes());
    }
    tie.extend_from_slice(&[0u8; 12]);
    let e = detect(&tie, path(), Kind::Grid, &hints)
        .unwrap_err()
        .to_string();
    assert!(e.contains("ambiguous"), "{e}");
    assert!(
        e.contains("--plot3d-precision") && e.contains("--plot3d-dim"),
        "{e}"
    );
    let pinned = LayoutHints {
        dim: Some(2),
        ..hints
    };
    let d = detect(&tie, path(), Kind::Grid, &pinned).unwrap();
    assert_eq!((d.layout.precision, d.surplus), (Precision::Double, 0));
    // A 1×1×2 grid (12 + 24 bytes) fits only as 3-D single; the 2-D double reading of the
    // same header would leave 12 surplus bytes, so the exact fit wins.
    let mut exact = Vec::new();
    for v in [1u32, 1, 2] {
        exact.extend_from_slice(&v.to_be_bytes());
    }
    exact.extend_from_slice(&[0u8; 24]);
    let d = detect(&exact, path(), Kind::Grid, &hints).unwrap();
    assert_eq!(
        (d.layout.dim, d.layout.precision, d.surplus),
        (3, Precision::Single, 0)
    );
}

#[test]
fn wrong_record_markers_are_named_with_their_offset() {
    let layout = Layout {
        records: Records::Fortran,
        ..Layout::default()
    };
    let mut bytes = grid_bytes(&grid_blocks(layout), layout);
    let last = bytes.len() - 4;
    bytes[last + 3] ^= 1; // trailing marker of the coordinate record
    let hints = LayoutHints {
        records: Some(Records::Fortran),
        endian: Some(Endian::Big),
        precision: Some(Precision::Single),
        iblank: Some(false),
        dim: Some(3),
        multi_block: Some(false),
    };
    let e = parse_grid(&bytes, path(), &hints).unwrap_err().to_string();
    assert!(
        e.contains(&format!("byte offset {last}")) && e.contains("record marker after"),
        "{e}"
    );
    let e = parse_grid(&bytes, path(), &LayoutHints::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("not a PLOT3D grid file") && e.contains(&format!("byte offset {last}")),
        "{e}"
    );
}

#[test]
fn lying_block_counts_and_overflowing_sizes_are_clear_errors() {
    let mut bytes = Vec::new();
    for v in [1_000_000_000u32, 2, 2, 2] {
        bytes.extend_from_slice(&v.to_be_bytes());
    }
    let hints = LayoutHints {
        multi_block: Some(true),
        records: Some(Records::None),
        endian: Some(Endian::Big),
        precision: Some(Precision::Single),
        iblank: Some(false),
        dim: Some(3),
    };
    let e = parse_grid(&bytes, path(), &hints).unwrap_err().to_string();
    assert!(
        e.contains("byte offset 4") && e.contains("block count"),
        "{e}"
    );
    let mut bytes = Vec::new();
    for v in [0x7fff_ffffu32, 0x7fff_ffff, 0x7fff_ffff] {
        bytes.extend_from_slice(&v.to_be_bytes());
    }
    let hints = LayoutHints {
        multi_block: Some(false),
        ..hints
    };
    let e = parse_grid(&bytes, path(), &hints).unwrap_err().to_string();
    assert!(e.contains("byte offset"), "{e}");
    let e = parse_grid(&bytes[..5], path(), &hints)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("byte offset 0") && e.contains("truncated"),
        "{e}"
    );
}

#[test]
fn q_variables_follow_the_documented_formulas() {
    let b = SolutionBlock {
        dims: [1, 1, 1],
        freestream: [0.0; 4],
        q: vec![vec![2.0], vec![2.0], vec![4.0], vec![4.0], vec![20.0]],
    };
    let get = |n| qvars::q_variable(&b, n, 1.4).unwrap()[0];
    assert_eq!(get("density"), 2.0);
    assert_eq!(get("momentum-y"), 4.0);
    // |V| = √(4 + 16 + 16)/2 = 3; p = 0.4·(20 − ½·36/2) = 4.4; c = √(1.4·4.4/2)
    assert_eq!(get("speed"), 3.0);
    assert!((get("pressure") - 4.4).abs() < 1e-12);
    assert!((get("mach") - 3.0 / (1.4f64 * 4.4 / 2.0).sqrt()).abs() < 1e-12);
    assert!(qvars::q_variable(&b, "vorticity", 1.4).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Any bytes: an error or a file, never a panic, and never more values than the bytes hold.
    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        if let Ok(f) = parse_grid(&bytes, path(), &LayoutHints::default()) {
            let values: usize = f.blocks.iter().map(|b| b.x.len()).sum();
            prop_assert!(values * 4 <= bytes.len());
        }
        let _ = parse_solution(&bytes, path(), &LayoutHints::default());
        let _ = parse_function(&bytes, path(), &LayoutHints::default());
    }

    /// A valid file cut anywhere or with one byte changed: an error or a file, never a panic.
    #[test]
    fn damaged_files_never_panic(layout_index in 0usize..64, cut in 0usize..400, flip in 0usize..400, bit in 0u8..8) {
        let layouts = all_layouts(Kind::Grid);
        let layout = layouts[layout_index % layouts.len()];
        let mut bytes = grid_bytes(&grid_blocks(layout), layout);
        let at = flip % bytes.len();
        bytes[at] ^= 1 << bit;
        bytes.truncate(cut.min(bytes.len()));
        let _ = parse_grid(&bytes, path(), &LayoutHints::default());
    }
}

#[test]
fn an_empty_file_says_it_is_empty() {
    for e in [
        parse_grid(&[], path(), &LayoutHints::default()).unwrap_err(),
        parse_solution(&[], path(), &LayoutHints::default()).unwrap_err(),
        parse_function(&[], path(), &LayoutHints::default()).unwrap_err(),
    ] {
        let e = e.to_string();
        assert!(e.contains("byte offset 0") && e.contains("empty"), "{e}");
        assert!(!e.contains("layouts"), "{e}");
    }
}

#[test]
fn a_truncated_grid_is_no_grid_in_any_layout() {
    // A 3-D single-precision 10×10×10 grid cut to half its size used to be read as a 2-D
    // double-precision grid (its k count taken as the first coordinate) with a large surplus.
    let layout = Layout::default();
    let n = 1000;
    let block = GridBlock {
        dims: [10, 10, 10],
        x: (0..n).map(|m| (m % 10) as f64).collect(),
        y: (0..n).map(|m| (m / 10 % 10) as f64).collect(),
        z: (0..n).map(|m| (m / 100) as f64).collect(),
        iblank: None,
    };
    let bytes = grid_bytes(&[block], layout);
    for cut in [bytes.len() / 2, bytes.len() - 1, bytes.len() * 2 / 3] {
        let e = parse_grid(&bytes[..cut], path(), &LayoutHints::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a PLOT3D grid file"), "{cut}: {e}");
    }
    // a short tail after complete arrays is still read, with its surplus named
    let mut tail = bytes.clone();
    tail.extend_from_slice(&[0; 12]);
    assert_eq!(
        parse_grid(&tail, path(), &LayoutHints::default())
            .unwrap()
            .surplus,
        12
    );
}

#[test]
fn a_solution_given_as_a_grid_is_named() {
    let layout = Layout::default();
    let n = 4 * 3 * 2;
    let q = SolutionBlock {
        dims: [4, 3, 2],
        freestream: [0.5, 0.0, 1e6, 0.0],
        q: (0..5)
            .map(|a| (0..n).map(|m| (m + a) as f64).collect())
            .collect(),
    };
    let bytes = solution_bytes(&[q], layout);
    let e = parse_grid(&bytes, path(), &LayoutHints::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("solution (Q) file") && e.contains("--q"), "{e}");
}
