//! End-to-end tests of PLOT3D input (`volume`, `info`, `convert`) and of the VTK/NRRD writers:
//! the real combustor checked against values decoded by hand from its bytes, round trips
//! through every layout written here, convert → our readers bit for bit, detection errors, and
//! an independent reader (Python `vtk`) in an ignored test.

use std::path::PathBuf;

use formats::plot3d::writer::{grid_bytes, solution_bytes};
use formats::plot3d::{GridBlock, Layout, LayoutHints, Precision, Records, SolutionBlock};
use formats::raw::Endian;
use formats::vti;

use crate::common::{Scratch, tunnelvis};

fn combustor(name: &str) -> String {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/data/combustor/"
    ))
    .join(name)
    .display()
    .to_string()
}

fn run_ok(args: &[&str]) -> crate::common::Outcome {
    let out = tunnelvis(None, args, None);
    assert!(out.ok, "tunnelvis {args:?}: {}", out.stderr);
    out
}

fn run_fails(args: &[&str]) -> String {
    let out = tunnelvis(None, args, None);
    assert!(!out.ok, "tunnelvis {args:?} should fail");
    out.stderr
}

/// Big-endian f32 number `index` of the array that starts at byte `start` — decoded by hand,
/// independently of the reader.
fn be_f32(bytes: &[u8], start: usize, index: usize) -> f32 {
    let o = start + 4 * index;
    f32::from_be_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]])
}

fn value_of<'a>(stdout: &'a str, key: &str) -> &'a str {
    stdout
        .lines()
        .find_map(|l| l.strip_prefix(&format!("{key}: ")))
        .unwrap_or_else(|| panic!("no {key:?} line in\n{stdout}"))
}

fn range_of(stdout: &str, key: &str) -> (f64, f64) {
    let v: Vec<f64> = value_of(stdout, key)
        .split(' ')
        .map(|t| t.parse().unwrap())
        .collect();
    (v[0], v[1])
}

#[test]
fn combustor_info_matches_the_bytes() {
    let xyz = std::fs::read(combustor("combxyz.bin")).unwrap();
    let q = std::fs::read(combustor("combq.bin")).unwrap();
    // header: three big-endian int32 57, 33, 25
    assert_eq!(&xyz[..12], &[0, 0, 0, 57, 0, 0, 0, 33, 0, 0, 0, 25]);
    let n = 57 * 33 * 25;
    assert_eq!(xyz.len(), 12 + 3 * 4 * n);
    assert_eq!(q.len(), 12 + 16 + 5 * 4 * n);
    let minmax = |bytes: &[u8], start: usize| {
        (0..n)
            .map(|m| be_f32(bytes, start, m) as f64)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            })
    };
    let out = run_ok(&[
        "info",
        &combustor("combxyz.bin"),
        "--q",
        &combustor("combq.bin"),
    ]);
    let s = &out.stdout;
    assert_eq!(value_of(s, "format"), "plot3d grid");
    assert_eq!(value_of(s, "dimensions"), "57 33 25");
    assert_eq!(value_of(s, "nodes"), "47025");
    assert_eq!(value_of(s, "endian"), "big");
    assert_eq!(value_of(s, "records"), "none");
    assert_eq!(value_of(s, "iblank"), "no");
    assert_eq!(range_of(s, "block 0 z range"), minmax(&xyz, 12 + 8 * n));
    assert_eq!(range_of(s, "block 0 density range"), minmax(&q, 28));
    assert_eq!(
        range_of(s, "block 0 momentum-z range"),
        minmax(&q, 28 + 12 * n)
    );
    // the .q alone gives its dimensions and ranges
    let out = run_ok(&["info", &combustor("combq.bin"), "--json"]);
    assert!(
        out.stdout.contains("\"format\": \"plot3d solution\""),
        "{}",
        out.stdout
    );
    assert!(
        out.stdout.contains("\"dimensions\": [57, 33, 25]"),
        "{}",
        out.stdout
    );
    let (lo, hi) = minmax(&q, 28);
    assert!(
        out.stdout
            .contains(&format!("\"block 0 density range\": [{lo:?}, {hi:?}]")),
        "{}",
        out.stdout
    );
}

#[test]
fn combustor_renders_and_a_region_outside_the_grid_is_black() {
    let dir = Scratch::new("combustor_render");
    let png = dir.path("comb.png");
    let out = run_ok(&[
        "volume",
        &combustor("combxyz.bin"),
        "--q",
        &combustor("combq.bin"),
        "--array",
        "density",
        "--resample",
        "40,30,30",
        "--fractional-planes",
        "--density-scale",
        "4",
        "--zoom",
        "1",
        "--orientation",
        "xy",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.stderr.contains("resampled 1 block(s) onto 40×30×30"),
        "{}",
        out.stderr
    );
    let img = image::open(&png).unwrap().to_luma8();
    assert_eq!((img.width(), img.height()), (40, 30));
    // Independent geometry: the grid's x range is 0…16.51 and at x = 0 its |y| ≤ y_max(x=0)
    // < 5.66 (the sector widens with x, read from the bytes below); the lattice corner column
    // (i = 0, j = 0) at (x = 0, y = −5.66) is outside every cell: black. A central column is
    // inside the flow for all z: grey.
    let xyz = std::fs::read(combustor("combxyz.bin")).unwrap();
    let n = 57 * 33 * 25;
    let y_at_x0: f32 = (0..n)
        .filter(|&m| be_f32(&xyz, 12, m) == 0.0)
        .map(|m| be_f32(&xyz, 12 + 4 * n, m).abs())
        .fold(0.0, f32::max);
    assert!(y_at_x0 < 5.6, "{y_at_x0}");
    // orientation xy: i to the right, j up → lattice (0, 0) is the bottom-left pixel
    assert_eq!(img.get_pixel(0, 29).0[0], 0);
    assert!(img.get_pixel(20, 15).0[0] > 0);
}

/// A pixel region of the combustor picture against grey levels computed here, independently of
/// the renderer, from the resampled lattice that `convert` writes (float32 LE, i fastest): along
/// each +z column, N_k = s·D_k/a (fractional planes), R(N) = (1 − (1−α)^{2N})/(2 − α) (Eq. 3.2
/// in closed form), I_t,k = I_t,k−1·(1 − R(N_k)) from I = 255 (Eq. 3.3), pixel = round(Σ I_r,k).
#[test]
fn combustor_pixel_region_matches_the_report_model_computed_by_hand() {
    let dir = Scratch::new("combustor_region");
    let png = dir.path("comb.png");
    let raw = dir.path("comb.raw");
    let (grid, solution) = (combustor("combxyz.bin"), combustor("combq.bin"));
    let common = [
        "--q",
        &solution[..],
        "--array",
        "density",
        "--resample",
        "40,30,30",
    ];
    let mut render = vec!["volume", &grid[..]];
    render.extend(common);
    let png_s = png.to_str().unwrap().to_string();
    render.extend([
        "--fractional-planes",
        "--density-scale",
        "4",
        "--zoom",
        "1",
        "--orientation",
        "xy",
        "-o",
        &png_s,
    ]);
    run_ok(&render);
    let mut convert = vec!["convert", &grid[..]];
    convert.extend(common);
    let raw_s = raw.to_str().unwrap().to_string();
    convert.extend(["-o", &raw_s]);
    run_ok(&convert);
    let bytes = std::fs::read(&raw).unwrap();
    let (nx, ny, nz) = (40usize, 30usize, 30usize);
    assert_eq!(bytes.len(), nx * ny * nz * 4);
    let d = |i: usize, j: usize, k: usize| {
        let o = 4 * (i + nx * (j + ny * k));
        f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap())
    };
    let img = image::open(&png).unwrap().to_luma8();
    let (alpha, scale) = (0.005f64, 4.0f64);
    let mut lit = 0;
    // a 6×6 block of columns in the middle of the flow
    for i in 17..23 {
        for j in 12..18 {
            let mut transmitted = 255.0f64;
            let mut reflected = 0.0f64;
            for k in 0..nz {
                let n = scale * f64::from(d(i, j, k)) / 1.0;
                let r = (1.0 - (1.0 - alpha).powf(2.0 * n)) / (2.0 - alpha);
                reflected += transmitted * r;
                transmitted -= transmitted * r;
            }
            let expect = reflected.clamp(0.0, 255.0).round() as i32;
            // orientation xy: i to the right, j up
            let got = i32::from(img.get_pixel(i as u32, (ny - 1 - j) as u32).0[0]);
            assert!(
                (got - expect).abs() <= 1,
                "column ({i}, {j}): picture {got}, computed {expect}"
            );
            lit += usize::from(expect > 0);
        }
    }
    assert!(
        lit > 30,
        "the region lies in the flow ({lit} of 36 columns lit)"
    );
}

fn identity_grid(layout: Layout, dims: [usize; 3]) -> (Vec<GridBlock>, Vec<SolutionBlock>) {
    let n = dims[0] * dims[1] * dims[2];
    let mut x = Vec::new();
    let mut y = Vec::new();
    let mut z = Vec::new();
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                x.push(0.5 + 0.25 * i as f64);
                y.push(-1.0 + 0.5 * j as f64);
                z.push(if layout.dim == 3 { 2.0 * k as f64 } else { 0.0 });
            }
        }
    }
    let g = GridBlock {
        dims,
        x,
        y,
        z,
        iblank: layout.iblank.then(|| vec![1; n]),
    };
    let nq = usize::from(layout.dim) + 2;
    let s = SolutionBlock {
        dims,
        freestream: [0.8, 3.0, 1e6, 0.0],
        q: (0..nq)
            .map(|v| {
                (0..n)
                    .map(|m| 1.0 + (m * 7 % 13) as f64 / 3.0 + v as f64)
                    .collect()
            })
            .collect(),
    };
    (vec![g], vec![s])
}

#[test]
fn convert_gives_our_readers_the_values_bit_for_bit_in_every_layout() {
    let dir = Scratch::new("convert_layouts");
    let mut seen = 0;
    for layout in LayoutHints::default().candidates(formats::plot3d::Kind::Grid) {
        if layout.multi_block || (layout.dim == 2 && layout.iblank) {
            continue; // multi-block and 2-D IBLANK are covered by the library round trips
        }
        let dims = if layout.dim == 3 {
            [4, 3, 2]
        } else {
            [5, 3, 1]
        };
        let (g, s) = identity_grid(layout, dims);
        let xyz = dir.write("g.xyz", &grid_bytes(&g, layout));
        let q = dir.write(
            "s.q",
            &solution_bytes(
                &s,
                Layout {
                    iblank: false,
                    ..layout
                },
            ),
        );
        let vti_out = dir.path("out.vti");
        run_ok(&[
            "convert",
            &xyz,
            "--q",
            &q,
            "--array",
            "energy",
            "-o",
            vti_out.to_str().unwrap(),
        ]);
        let img = vti::read_vti(
            &vti_out,
            &vti::ArraySelection {
                name: Some("energy".into()),
                clamp_negative: false,
            },
        )
        .unwrap();
        let want: Vec<u32> = s[0]
            .q
            .last()
            .unwrap()
            .iter()
            .map(|&v| (v as f32).to_bits())
            .collect();
        let got: Vec<u32> = img.volume.data().iter().map(|v| v.to_bits()).collect();
        assert_eq!(got, want, "[{layout}]");
        assert_eq!(img.origin, [0.5, -1.0, 0.0]);
        assert_eq!(
            img.spacing,
            [0.25, 0.5, if layout.dim == 3 { 2.0 } else { 1.0 }]
        );
        // legacy .vtk
        let vtk_out = dir.path("out.vtk");
        run_ok(&[
            "convert",
            &xyz,
            "--q",
            &q,
            "--array",
            "energy",
            "-o",
            vtk_out.to_str().unwrap(),
        ]);
        let grid = formats::vtk_legacy::read_vtk_legacy(&vtk_out, &["energy"]).unwrap();
        let got: Vec<u32> = grid.arrays["energy"].iter().map(|v| v.to_bits()).collect();
        assert_eq!(got, want, "[{layout}] .vtk");
        seen += 1;
    }
    assert_eq!(seen, 24);
}

#[test]
fn raw_output_gets_a_detached_nrrd_header() {
    let dir = Scratch::new("convert_raw");
    let layout = Layout::default();
    let (g, s) = identity_grid(layout, [4, 3, 2]);
    let xyz = dir.write("g.xyz", &grid_bytes(&g, layout));
    let q = dir.write("s.q", &solution_bytes(&s, layout));
    let raw = dir.path("d.raw");
    run_ok(&["convert", &xyz, "--q", &q, "-o", raw.to_str().unwrap()]);
    let bytes = std::fs::read(&raw).unwrap();
    let want: Vec<u8> = s[0].q[0]
        .iter()
        .flat_map(|&v| (v as f32).to_le_bytes())
        .collect();
    assert_eq!(bytes, want);
    let nhdr = std::fs::read_to_string(dir.path("d.nhdr")).unwrap();
    for line in [
        "NRRD0004",
        "content: density",
        "type: float",
        "sizes: 4 3 2",
        "space directions: (0.25,0,0) (0,0.5,0) (0,0,2.0)",
        "space origin: (0.5,-1.0,0.0)",
        "endian: little",
        "data file: d.raw",
    ] {
        assert!(
            nhdr.lines().any(|l| l == line),
            "{line:?} missing in\n{nhdr}"
        );
    }
    // and the raw reads back through `volume` as a raw input
    let out = run_ok(&["info", raw.to_str().unwrap(), "--dims", "4,3,2"]);
    assert_eq!(value_of(&out.stdout, "format"), "raw");
}

/// Issue 24: `convert` of a curvilinear or non-uniform grid resamples it onto the default
/// lattice (before, it failed asking for `--resample`), saying so.
#[test]
fn curvilinear_or_non_uniform_grids_are_resampled_for_image_data_by_default() {
    let dir = Scratch::new("convert_needs_resample");
    let out = dir.path("c.vti");
    let done = run_ok(&[
        "convert",
        &combustor("combxyz.bin"),
        "--q",
        &combustor("combq.bin"),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(done.stderr.contains("resampled"), "{}", done.stderr);
    let img = vti::read_vti(&out, &vti::ArraySelection::default()).unwrap();
    // the default lattice: about the grid's 57×33×25 = 47 025 nodes, one spacing on every axis
    let n = img.volume.dims().len() as f64;
    assert!((n / 47_025.0 - 1.0).abs() < 0.25, "{:?}", img.volume.dims());
    assert!(img.volume.data().iter().any(|&d| d > 0.0));
    let kitchen = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/data/kitchen.vtk"
    );
    let k = dir.path("k.vti");
    let done = run_ok(&[
        "convert",
        kitchen,
        "--array",
        "c1",
        "-o",
        k.to_str().unwrap(),
    ]);
    assert!(done.stderr.contains("resampled"), "{}", done.stderr);
    let img = vti::read_vti(
        &k,
        &vti::ArraySelection {
            clamp_negative: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(img.arrays.contains(&"c1".to_string()));
    // with --resample both convert
    run_ok(&[
        "convert",
        &combustor("combxyz.bin"),
        "--q",
        &combustor("combq.bin"),
        "--resample",
        "30,20,20",
        "-o",
        out.to_str().unwrap(),
    ]);
    let img = vti::read_vti(&out, &vti::ArraySelection::default()).unwrap();
    assert_eq!(img.volume.dims().tuple(), (30, 20, 20));
    assert!(img.arrays.contains(&"density".to_string()));
}

#[test]
fn fortran_records_iblank_and_blocks_through_the_cli() {
    let dir = Scratch::new("fortran_blocks");
    let layout = Layout {
        endian: Endian::Little,
        precision: Precision::Double,
        records: Records::Fortran,
        iblank: true,
        dim: 3,
        multi_block: true,
    };
    let (mut g, mut s) = identity_grid(layout, [4, 3, 2]);
    // a second block beside the first, one node blanked
    let mut g2 = g[0].clone();
    g2.x.iter_mut().for_each(|x| *x += 10.0);
    g2.iblank.as_mut().unwrap()[0] = 0;
    g.push(g2);
    s.push(s[0].clone());
    let xyz = dir.write("g.x", &grid_bytes(&g, layout));
    let q = dir.write(
        "s.q",
        &solution_bytes(
            &s,
            Layout {
                iblank: false,
                ..layout
            },
        ),
    );
    let out = run_ok(&["info", &xyz, "--q", &q]);
    assert_eq!(value_of(&out.stdout, "records"), "fortran");
    assert_eq!(value_of(&out.stdout, "precision"), "double");
    assert_eq!(value_of(&out.stdout, "blocks"), "2");
    assert_eq!(value_of(&out.stdout, "block 1 iblank 0"), "1");
    assert_eq!(value_of(&out.stdout, "block 0 iblank 0"), "0");
    // --block 1 converts the second block alone (uniform: no resampling), 0-based
    let vti_out = dir.path("b1.vti");
    run_ok(&[
        "convert",
        &xyz,
        "--q",
        &q,
        "--block",
        "1",
        "-o",
        vti_out.to_str().unwrap(),
    ]);
    let img = vti::read_vti(&vti_out, &vti::ArraySelection::default()).unwrap();
    assert_eq!(img.origin[0], 10.5);
    let e = run_fails(&["info", &xyz, "--block", "2"]);
    assert!(e.contains("--block 2") && e.contains("2 block(s)"), "{e}");
    // both blocks rendered together, the blanked cell solid
    let png = dir.path("v.png");
    let out = run_ok(&[
        "volume",
        &xyz,
        "--q",
        &q,
        "--resample",
        "12,5,3",
        "--outside",
        "solid",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.stderr.contains("resampled 2 block(s)"),
        "{}",
        out.stderr
    );
    // The blanked cell is solid: on a lattice of 0.25 steps (x 0.5 … 11.25, y −1 … 0, z 0 … 2)
    // its columns x 10.5 … 10.75, y −1 … −0.5 lie inside block 1 for the whole depth, so
    // without IBLANK they hold particles only and with it they meet a solid surface: the
    // pictures differ there.
    let mut open = g.clone();
    open[1].iblank.as_mut().unwrap()[0] = 1;
    let xyz_open = dir.write("open.x", &grid_bytes(&open, layout));
    let render = |grid: &str, name: &str| {
        let png = dir.path(name);
        run_ok(&[
            "volume",
            grid,
            "--q",
            &q,
            "--resample",
            "44,5,3",
            "--outside",
            "solid",
            "-o",
            png.to_str().unwrap(),
        ]);
        crate::common::rgb(&png)
    };
    let blanked = render(&xyz, "blanked.png");
    let unblanked = render(&xyz_open, "unblanked.png");
    assert_eq!(blanked.dimensions(), unblanked.dimensions());
    assert!(
        crate::common::max_channel_difference(&blanked, &unblanked) > 0,
        "IBLANK 0 changed no pixel: the blanked cell is not solid"
    );
}

#[test]
fn surplus_is_a_warning_and_bad_files_are_errors_with_offsets() {
    let dir = Scratch::new("surplus");
    let layout = Layout::default();
    let (g, s) = identity_grid(layout, [4, 3, 2]);
    let mut bytes = grid_bytes(&g, layout);
    let exact = bytes.len();
    bytes.extend_from_slice(b"junk");
    let xyz = dir.write("g.xyz", &bytes);
    let q = dir.write("s.q", &solution_bytes(&s, layout));
    let out = run_ok(&["info", &xyz, "--q", &q]);
    assert!(out.stderr.contains("4 surplus byte(s)"), "{}", out.stderr);
    assert!(
        out.stderr.contains(&format!("byte offsets {exact}…")),
        "{}",
        out.stderr
    );
    // truncated solution
    let sol = solution_bytes(&s, layout);
    let cut = dir.write("cut.q", &sol[..sol.len() - 10]);
    let e = run_fails(&[
        "info",
        &xyz,
        "--q",
        &cut,
        "--plot3d-endian",
        "big",
        "--plot3d-precision",
        "single",
        "--plot3d-records",
        "none",
        "--plot3d-dim",
        "3",
        "--plot3d-blocks",
        "whole",
    ]);
    assert!(e.contains("byte offset") && e.contains("truncated"), "{e}");
    let e = run_fails(&["volume", &xyz, "-o", dir.path("x.png").to_str().unwrap()]);
    assert!(e.contains("--q"), "{e}");
}

#[test]
fn unknown_q_variables_are_named() {
    let e = run_fails(&[
        "volume",
        &combustor("combxyz.bin"),
        "--q",
        &combustor("combq.bin"),
        "--array",
        "vorticity",
        "-o",
        "/tmp/never.png",
    ]);
    assert!(e.contains("vorticity") && e.contains("momentum-x"), "{e}");
}

/// Python's `vtk` (the PyPI wheel, installed by `.ci/run`) reads our `.vti` with the same
/// dimensions, origin, spacing and values.
#[test]
#[ignore = "needs python vtk"]
fn python_vtk_reads_our_vti() {
    let dir = Scratch::new("python_vtk");
    let out = dir.path("comb.vti");
    run_ok(&[
        "convert",
        &combustor("combxyz.bin"),
        "--q",
        &combustor("combq.bin"),
        "--resample",
        "20,15,12",
        "-o",
        out.to_str().unwrap(),
    ]);
    let ours = vti::read_vti(&out, &vti::ArraySelection::default()).unwrap();
    let script = format!(
        "import vtk\nr = vtk.vtkXMLImageDataReader()\nr.SetFileName({path:?})\nr.Update()\n\
         d = r.GetOutput()\nprint(*d.GetDimensions())\nprint(*d.GetOrigin())\nprint(*d.GetSpacing())\n\
         a = d.GetPointData().GetArray('density')\n\
         print(*[repr(a.GetValue(i)) for i in range(a.GetNumberOfTuples())])\n",
        path = out.display().to_string()
    );
    let py = std::process::Command::new("python3")
        .args(["-c", &script])
        .output()
        .expect("python3");
    assert!(
        py.status.success(),
        "{}",
        String::from_utf8_lossy(&py.stderr)
    );
    let text = String::from_utf8(py.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "20 15 12");
    let nums = |l: &str| {
        l.split(' ')
            .map(|t| t.parse::<f64>().unwrap())
            .collect::<Vec<_>>()
    };
    assert_eq!(nums(lines[1]), ours.origin.to_vec());
    assert_eq!(nums(lines[2]), ours.spacing.to_vec());
    let values: Vec<f32> = nums(lines[3]).iter().map(|&v| v as f32).collect();
    assert_eq!(values, ours.volume.data().to_vec());
}

/// A curvilinear legacy STRUCTURED_GRID (refused before) goes through the same resampler.
#[test]
fn curvilinear_vtk_structured_grid_is_resampled() {
    let dir = Scratch::new("vtk_curvilinear");
    let n = 6;
    let mut text = format!(
        "# vtk DataFile Version 3.0\nbent\nASCII\nDATASET STRUCTURED_GRID\nDIMENSIONS {n} {n} {n}\nPOINTS {} float\n",
        n * n * n
    );
    let mut field = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let (u, v, w) = (i as f64 / 5.0, j as f64 / 5.0, k as f64 / 5.0);
                let (x, y, z) = (u + 0.3 * v, v + 0.1 * u * u, w);
                text.push_str(&format!("{x} {y} {z}\n"));
                field.push(2.0 + x + y + z); // linear: exact on the affine parts, close elsewhere
            }
        }
    }
    text.push_str(&format!(
        "POINT_DATA {}\nSCALARS f float 1\nLOOKUP_TABLE default\n",
        n * n * n
    ));
    for f in &field {
        text.push_str(&format!("{f}\n"));
    }
    let vtk = dir.write("bent.vtk", text.as_bytes());
    let out = dir.path("bent.vti");
    // without --resample: the default lattice (issue 24; it used to be an error)
    let done = run_ok(&["convert", &vtk, "-o", out.to_str().unwrap()]);
    assert!(done.stderr.contains("resampled"), "{}", done.stderr);
    run_ok(&[
        "convert",
        &vtk,
        "--resample",
        "9,9,9",
        "-o",
        out.to_str().unwrap(),
    ]);
    let img = vti::read_vti(&out, &vti::ArraySelection::default()).unwrap();
    assert_eq!(img.volume.dims().tuple(), (9, 9, 9));
    let mut inside = 0;
    for k in 0..9 {
        for j in 0..9 {
            for i in 0..9 {
                let v = img.volume.get(i, j, k) as f64;
                if v == 0.0 {
                    continue; // outside the bent block
                }
                inside += 1;
                let p = [
                    img.origin[0] + i as f64 * img.spacing[0],
                    img.origin[1] + j as f64 * img.spacing[1],
                    img.origin[2] + k as f64 * img.spacing[2],
                ];
                // second-order error of trilinear interpolation on cells of size 0.2 with the
                // 0.1·u² bend: below 0.01
                assert!(
                    (v - (2.0 + p[0] + p[1] + p[2])).abs() < 0.01,
                    "({i},{j},{k}): {v}"
                );
            }
        }
    }
    assert!(inside > 300, "{inside}");
    let png = dir.path("bent.png");
    run_ok(&[
        "volume",
        &vtk,
        "--resample",
        "12,12,12",
        "--outside",
        "solid",
        "-o",
        png.to_str().unwrap(),
    ]);
    // like PLOT3D, a resampled curvilinear VTK grid says so and is upsampled for a picture of
    // at least 400 pixels on its long side (issue 24), unless --resample or --upsample chooses
    let done = run_ok(&["volume", &vtk, "-o", png.to_str().unwrap()]);
    assert!(
        done.stderr.contains("resampled 1 block(s)")
            && done.stderr.contains("for a picture of at least 400 pixels"),
        "{}",
        done.stderr
    );
    // the least K that reaches 400 pixels, at most MAX_AUTO_UPSAMPLE (this tiny grid needs it)
    let (w, h) = image::image_dimensions(&png).unwrap();
    let k: usize = done
        .stderr
        .split(" lattice ")
        .nth(1)
        .and_then(|t| t.split('×').next())
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or_else(|| panic!("no factor in {}", done.stderr));
    assert!(
        w.max(h) >= 400 || k == volume::job::MAX_AUTO_UPSAMPLE,
        "{w}×{h} at {k}×"
    );
    assert!(k >= 2, "{w}×{h} at {k}×");
    let default_png = std::fs::read(&png).unwrap();
    let chosen = run_ok(&[
        "volume",
        &vtk,
        "--upsample",
        "2",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(!chosen.stderr.contains("at least 400"), "{}", chosen.stderr);
    // VTK 9 writes dataset field data before the geometry (version 5.1): read as without it
    let vtk9 = text.replacen("Version 3.0", "Version 5.1", 1).replacen(
        "DATASET STRUCTURED_GRID\n",
        "DATASET STRUCTURED_GRID\nFIELD FieldData 1\nTimeValue 1 1 double\n0.5\n",
        1,
    );
    let vtk9 = dir.write("bent9.vtk", vtk9.as_bytes());
    let png9 = dir.path("bent9.png");
    run_ok(&["volume", &vtk9, "-o", png9.to_str().unwrap()]);
    assert!(
        std::fs::read(&png9).unwrap() == default_png,
        "the VTK 9 file renders differently"
    );
}

#[test]
fn function_files_and_grid_csv_convert() {
    let dir = Scratch::new("function_csv");
    let layout = Layout {
        endian: Endian::Little,
        records: Records::Fortran,
        ..Layout::default()
    };
    let (g, s) = identity_grid(layout, [4, 3, 2]);
    let xyz = dir.write("g.xyz", &grid_bytes(&g, layout));
    let functions = vec![formats::plot3d::FunctionBlock {
        dims: [4, 3, 2],
        functions: vec![s[0].q[0].clone(), s[0].q[2].clone()],
    }];
    let f = dir.write(
        "v.f",
        &formats::plot3d::writer::function_bytes(&functions, layout),
    );
    let out = dir.path("f1.vti");
    run_ok(&[
        "convert",
        &xyz,
        "--function",
        &f,
        "--array",
        "1",
        "-o",
        out.to_str().unwrap(),
    ]);
    let img = vti::read_vti(&out, &vti::ArraySelection::default()).unwrap();
    assert_eq!(img.arrays, vec!["function-1".to_string()]);
    let want: Vec<f32> = s[0].q[2].iter().map(|&v| v as f32).collect();
    assert_eq!(img.volume.data(), &want[..]);
    let e = run_fails(&[
        "convert",
        &xyz,
        "--function",
        &f,
        "--array",
        "2",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(e.contains("no function 2"), "{e}");
    let info = run_ok(&["info", &f]);
    assert_eq!(value_of(&info.stdout, "format"), "plot3d function");
    assert_eq!(value_of(&info.stdout, "block 0 functions"), "2");

    // a pressure grid CSV (as `grid` writes it) becomes 2-D image data
    let csv = dir.write(
        "p.csv",
        b"x,y,z\n0,10,1.5\n0.5,10,-2\n1,10,3\n0,12,4\n0.5,12,NaN\n1,12,6\n",
    );
    let out = dir.path("p.vti");
    run_ok(&["convert", &csv, "-o", out.to_str().unwrap()]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("WholeExtent=\"0 2 0 1 0 0\"") && text.contains("Spacing=\"0.5 2.0 1.0\""),
        "{text}"
    );
    assert!(
        text.contains("Origin=\"0.0 10.0 0.0\"") && text.contains("Name=\"z\""),
        "{text}"
    );
}
