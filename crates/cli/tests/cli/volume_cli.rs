//! End-to-end tests of `tunnelvis volume`: raw, VTK legacy and VTK XML inputs, obstacle masks,
//! PNG output equal to the library's render, and clear errors on bad input.

use std::path::PathBuf;
use std::process::{Command, Output};

use volume::display::{DisplayImage, grey_level};
use volume::model::ReportReadings;
use volume::render::{RenderOptions, render_volume};
use volume::{Dims, Volume};

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_tunnelvis"))
}

fn tunnelvis(args: &[&str]) -> Output {
    Command::new(bin())
        .arg("volume")
        .args(args)
        .output()
        .unwrap()
}

fn ok(args: &[&str]) -> Output {
    let out = tunnelvis(args);
    assert!(
        out.status.success(),
        "tunnelvis volume {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn fails(args: &[&str]) -> String {
    let out = tunnelvis(args);
    assert!(
        !out.status.success(),
        "tunnelvis volume {args:?} should fail"
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tunnelvis-volume-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The committed real data (`fixtures/data/`, one folder for every data set).
fn data(_set: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/data")
}

fn write_f32(name: &str, values: &[f32]) -> PathBuf {
    let p = tmp(name);
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(&p, bytes).unwrap();
    p
}

fn grey(path: &PathBuf) -> image::GrayImage {
    image::open(path).unwrap().to_luma8()
}

#[test]
fn hand_computed_columns_through_the_cli() {
    // 2×1×3 volume, i fastest: column i=0 holds one plane per cube (N = 1, 1, 1), column i=1 an
    // obstacle behind one cube of N = 1 (D = ∞ at k = 1).
    let v = [1.0f32, 1.0, 1.0, f32::INFINITY, 1.0, 7.0];
    let raw = write_f32("hand.raw", &v);
    let png = tmp("hand.png");
    ok(&[
        raw.to_str().unwrap(),
        "--dims",
        "2,1,3",
        "--zoom",
        "1",
        "-o",
        png.to_str().unwrap(),
    ]);
    let img = grey(&png);
    // literal orientation: i = rows, j = columns → 1 column, 2 rows.
    assert_eq!(img.dimensions(), (1, 2));
    // α + (1−α)α + (1−α)²α = 1 − 0.995³ → 255·0.014925… = 3.806 → 4
    assert_eq!(img.get_pixel(0, 0).0[0], 4);
    // i = 1: one plane (1.275) then the obstacle at the image edge: β = π/2 → nothing → 1
    assert_eq!(img.get_pixel(0, 1).0[0], 1);
}

#[test]
fn png_equals_library_render_and_16_bit_keeps_precision() {
    let dims = Dims::new(9, 7, 11).unwrap();
    let values: Vec<f32> = (0..dims.len())
        .map(|n| {
            if n % 97 == 5 {
                f32::INFINITY
            } else {
                (n * 7 % 13) as f32 * 1.5
            }
        })
        .collect();
    let raw = write_f32("lib.raw", &values);
    let vol = Volume::new(dims, values).unwrap();
    let view = render_volume(&vol, &RenderOptions::default()).unwrap();
    let img = DisplayImage::from_rendering(&view);
    let png8 = tmp("lib8.png");
    let png16 = tmp("lib16.png");
    ok(&[
        raw.to_str().unwrap(),
        "--dims",
        "9,7,11",
        "-o",
        png8.to_str().unwrap(),
    ]);
    ok(&[
        raw.to_str().unwrap(),
        "--dims",
        "9,7,11",
        "--bits",
        "16",
        "-o",
        png16.to_str().unwrap(),
    ]);
    let g8 = grey(&png8);
    assert_eq!(g8.dimensions(), (7 * 3, 9 * 3));
    let g16 = image::open(&png16).unwrap().to_luma16();
    for r in 0..img.height {
        for c in 0..img.width {
            let i = img.intensity[r * img.width + c];
            assert_eq!(
                g8.get_pixel(c as u32 * 3 + 1, r as u32 * 3 + 2).0[0],
                grey_level(i)
            );
            let expect16 = ((i / 255.0).clamp(0.0, 1.0) * 65535.0).round() as u16;
            assert_eq!(g16.get_pixel(c as u32 * 3, r as u32 * 3).0[0], expect16);
        }
    }
}

#[test]
fn bad_inputs_are_clear_errors() {
    let raw = write_f32("short.raw", &[1.0; 10]);
    let png = tmp("never.png");
    let e = fails(&[
        raw.to_str().unwrap(),
        "--dims",
        "2,2,3",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(e.contains("40 bytes") && e.contains("48 bytes"), "{e}");
    let nan = write_f32("nan.raw", &[0.0, 1.0, f32::NAN, 2.0]);
    let e = fails(&[
        nan.to_str().unwrap(),
        "--dims",
        "2,2,1",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(e.contains("(i=0, j=1, k=0)") && e.contains("NaN"), "{e}");
    let neg = write_f32("neg.raw", &[0.0, -1e-16, 2.0, 2.0]);
    let e = fails(&[
        neg.to_str().unwrap(),
        "--dims",
        "2,2,1",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(
        e.contains("negative") && e.contains("--clamp-negative"),
        "{e}"
    );
    ok(&[
        neg.to_str().unwrap(),
        "--dims",
        "2,2,1",
        "--clamp-negative",
        "-o",
        png.to_str().unwrap(),
    ]);
    let e = fails(&[raw.to_str().unwrap(), "-o", png.to_str().unwrap()]);
    assert!(e.contains("--dims"), "{e}");
    let e = fails(&[
        raw.to_str().unwrap(),
        "--dims",
        "0,2,3",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(e.contains("at least 1"), "{e}");
    let e = fails(&[
        "--synthetic",
        "sphere",
        "--size",
        "8",
        "--alpha",
        "2",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(e.contains("alpha"), "{e}");
    let tall = write_f32("tall.raw", &[1.0; 500]);
    let tek = tmp("never.tek");
    let e = fails(&[
        tall.to_str().unwrap(),
        "--dims",
        "500,1,1",
        "-o",
        tek.to_str().unwrap(),
    ]);
    assert!(e.contains("1500") && e.contains("--zoom"), "{e}");
}

#[test]
fn kitchen_raw_with_mask_equals_kitchen_vtk_with_vpor() {
    let k = data("kitchen");
    let from_raw = tmp("kitchen_raw.png");
    let from_vtk = tmp("kitchen_vtk.png");
    let model = [&crate::common::KITCHEN_MODEL[..], &["--zoom", "4"]].concat();
    ok(&[
        &[
            k.join("kitchen_c1_28x24x17_f32le.raw").to_str().unwrap(),
            "--dims",
            "28,24,17",
            "--obstacle",
            k.join("kitchen_solid_vpor0_28x24x17_u8.raw")
                .to_str()
                .unwrap(),
            "-o",
            from_raw.to_str().unwrap(),
        ][..],
        &model[..],
    ]
    .concat());
    ok(&[
        &[
            k.join("kitchen.vtk").to_str().unwrap(),
            "--array",
            "c1",
            "--obstacle-array",
            "vpor",
            "--solid-value",
            "0",
            "-o",
            from_vtk.to_str().unwrap(),
        ][..],
        &model[..],
    ]
    .concat());
    let (a, b) = (grey(&from_raw), grey(&from_vtk));
    assert_eq!(a.dimensions(), (24 * 4, 17 * 4)); // view along x: u = y, v = z; xy: y right, z up
    assert!(a == b);
    // the obstacle faces are lit, so something is white
    assert!(a.pixels().any(|p| p.0[0] >= 250));
}

#[test]
fn hydrogen_vti_renders_like_its_raw() {
    let h = data("hydrogen");
    let a = tmp("h_vti.png");
    let b = tmp("h_raw.png");
    let model = [
        "--density-scale",
        "40",
        "--fractional-planes",
        "--zoom",
        "2",
    ];
    ok(&[
        &[
            h.join("hydrogen.vti").to_str().unwrap(),
            "-o",
            a.to_str().unwrap(),
        ][..],
        &model[..],
    ]
    .concat());
    ok(&[
        &[
            h.join("hydrogen_probability_density_64x64x64_f32le.raw")
                .to_str()
                .unwrap(),
            "--dims",
            "64,64,64",
            "-o",
            b.to_str().unwrap(),
        ][..],
        &model[..],
    ]
    .concat());
    assert!(grey(&a) == grey(&b));
}

#[test]
fn view_axes_packing_and_options_run() {
    let png = tmp("axes.png");
    for axis in ["z", "-z", "x", "-x", "y", "-y"] {
        ok(&[
            "--synthetic",
            "cylinder",
            "--size",
            "24",
            &format!("--view-axis={axis}"),
            "-o",
            png.to_str().unwrap(),
        ]);
        assert_eq!(grey(&png).dimensions(), (72, 72));
    }
    ok(&[
        "--synthetic",
        "sphere",
        "--size",
        "30",
        "--pack",
        "2",
        "--zoom",
        "6",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(grey(&png).dimensions(), (90, 90));
    ok(&[
        "--synthetic",
        "sphere",
        "--size",
        "24",
        "--return-attenuation",
        "--facets",
        "s",
        "--sigma",
        "0.6",
        "--obstacle-light",
        "source",
        "--cutoff-degrees",
        "80",
        "--orientation",
        "xy",
        "-o",
        png.to_str().unwrap(),
    ]);
    let r = ReportReadings::default();
    assert_eq!(r.alpha, 0.005);
}
