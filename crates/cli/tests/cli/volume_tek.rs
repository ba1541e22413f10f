//! The `.tek` stream of a volume render, run through our 4115 emulator, shows exactly the
//! picture the scene renders directly (report Ch. 3.2: RUNLENGTH WRITE, 50 display units per
//! command; grey-scale colour map programmed on the terminal).

use std::path::{Path, PathBuf};
use std::process::Command;

use formats::synthetic::{PlumeParams, plume};
use tek4115::emulator::{Emulator, render_stream};
use tek4115::encoder::{ColorCoordinates, RasterEncoding};
use volume::display::{DisplayImage, Placement, to_scene};
use volume::render::{RenderOptions, render_volume};

/// RGB-percent colour maps carry 101 levels per component: grey g is sent as round(100·g/255)
/// percent and comes back as round(2.55·p), at most ⌈1.275 + 0.5⌉ − 1 = 1 level away. The colour
/// *indices* on screen must still be identical.
const PERCENT_QUANTISATION_LEVELS: i32 = 1;

fn encodings() -> [(&'static str, RasterEncoding); 3] {
    [
        (
            "report",
            RasterEncoding::Runlength {
                max_runs_per_command: Some(50),
            },
        ),
        (
            "rows",
            RasterEncoding::Runlength {
                max_runs_per_command: None,
            },
        ),
        ("auto", RasterEncoding::Auto),
    ]
}

#[test]
fn emulated_stream_equals_direct_render_for_every_encoding() {
    let vol = plume(&PlumeParams {
        size: 40,
        particles: 3000,
        ..Default::default()
    });
    let view = render_volume(&vol, &RenderOptions::default()).unwrap();
    let image = DisplayImage::from_rendering(&view);
    let scene = to_scene(&image, 3, Placement::Centred).unwrap();
    let direct_indices = scene.render_indices();
    let direct_rgb = scene.render_rgb();
    for (name, raster) in encodings() {
        for coords in [ColorCoordinates::MachineRgb, ColorCoordinates::RgbPercent] {
            let mut opts = tek4115::SceneEncodeOptions {
                raster,
                ..Default::default()
            };
            opts.encoder.color_coordinates = coords;
            let mut bytes = Vec::new();
            let stats = tek4115::encode_scene(&scene, &opts, &mut bytes).unwrap();
            assert_eq!(stats.bytes as usize, bytes.len());
            if name == "report" {
                // 40 display units per row → one command per screen row of 3×40 pixels.
                assert_eq!(stats.raster_commands, 40 * 3);
            }
            let mut emu = Emulator::new();
            emu.run_stream(&bytes).unwrap();
            assert!(
                emu.screen_indices() == direct_indices.as_slice(),
                "{name} {coords:?}: screen indices differ"
            );
            let rgb = emu.screen_rgb();
            match coords {
                ColorCoordinates::MachineRgb => {
                    assert!(rgb == direct_rgb, "{name}: machine-RGB screen differs")
                }
                ColorCoordinates::RgbPercent => {
                    let worst = rgb
                        .as_raw()
                        .iter()
                        .zip(direct_rgb.as_raw())
                        .map(|(&a, &b)| (a as i32 - b as i32).abs())
                        .max()
                        .unwrap();
                    assert!(
                        worst <= PERCENT_QUANTISATION_LEVELS,
                        "{name}: percent error {worst}"
                    );
                }
            }
        }
    }
}

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_tunnelvis"))
}

fn run(args: &[&str]) -> std::process::Output {
    let out = Command::new(bin())
        .arg("volume")
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "tunnelvis {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tunnelvis-volume-tek-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn emulate_equals_screen_png(tek: &Path, png: &Path) {
    let bytes = std::fs::read(tek).unwrap();
    let emulated = render_stream(&bytes).unwrap();
    let direct = image::open(png).unwrap().to_rgb8();
    assert_eq!(emulated.dimensions(), direct.dimensions());
    assert!(
        emulated == direct,
        "{} differs from {}",
        tek.display(),
        png.display()
    );
}

#[test]
fn cli_tek_emulates_to_the_cli_screen_png() {
    for runlength in ["report", "auto"] {
        let tek = tmp(&format!("plume_{runlength}.tek"));
        let png = tmp("plume_screen.png");
        let common = [
            "--synthetic",
            "sphere",
            "--size",
            "36",
            "--runlength",
            runlength,
        ];
        // Machine RGB: the emulated screen is exact (RGB percent, the default, is within one
        // level: `emulated_stream_equals_direct_render_for_every_encoding`).
        let machine = ["--color-coordinates", "machine"];
        let out = run(&[&common[..], &machine, &["-o", tek.to_str().unwrap()]].concat());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("raster report") && stderr.contains("raster auto"),
            "{stderr}"
        );
        run(&[&common[..], &["--screen", "-o", png.to_str().unwrap()]].concat());
        emulate_equals_screen_png(&tek, &png);
    }
}

#[test]
fn kitchen_tek_emulates_to_the_screen_png() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/data");
    let vtk = dir.join("kitchen.vtk");
    let tek = tmp("kitchen.tek");
    let png = tmp("kitchen_screen.png");
    let common = [
        vtk.to_str().unwrap(),
        "--array",
        "c1",
        "--obstacle-array",
        "vpor",
        "--solid-value",
        "0",
        "--zoom",
        "12",
    ];
    let common = [&common[..], &crate::common::KITCHEN_MODEL[..]].concat();
    let machine = ["--color-coordinates", "machine"];
    run(&[&common[..], &machine, &["-o", tek.to_str().unwrap()]].concat());
    run(&[&common[..], &["--screen", "-o", png.to_str().unwrap()]].concat());
    emulate_equals_screen_png(&tek, &png);
}
