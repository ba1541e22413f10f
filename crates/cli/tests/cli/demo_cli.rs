//! End-to-end test of `tunnelvis demo --out DIR --size 24`: it exits 0, writes every promised
//! file, the emulator's screens equal the direct renders, the grids have the printed sizes, and
//! every command line it prints re-runs from the output folder alone to the same files.

use std::collections::BTreeMap;
use std::path::Path;

use image::RgbImage;

/// Edge of the demo's synthetic plume volume here (small, so the test is fast).
const PLUME_SIZE: u32 = 24;
/// Pixels per display unit of the plume (the report's 3×3) and of the kitchen (`--zoom 12`).
const PLUME_ZOOM: u32 = 3;
const KITCHEN_ZOOM: u32 = 12;
/// Kitchen display units looking along −x at 28×24×17 with `--orientation xy`: y right, z up.
const KITCHEN_UNITS: (u32, u32) = (24, 17);

use crate::common::Scratch;

fn tunnelvis(dir: Option<&Path>, args: &[&str]) -> (bool, String, String) {
    let o = crate::common::tunnelvis(dir, args, None);
    (o.ok, o.stdout, o.stderr)
}

fn rgb(path: &Path) -> RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("cannot open {}: {e}", path.display()))
        .to_rgb8()
}

/// The contour map's stream uses RGB 0–100: each colour-map entry rounds to a percent, one
/// level of 255 at most after the emulator's rounding back.
const RGB_PERCENT_ROUNDING: u8 = 1;

fn max_channel_difference(a: &RgbImage, b: &RgbImage) -> u8 {
    assert_eq!(a.dimensions(), b.dimensions());
    a.as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap_or(0)
}

/// Every file of the folder with its bytes.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .expect("read output folder")
        .map(|e| {
            let e = e.expect("entry");
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).expect("read output file"),
            )
        })
        .collect()
}

/// `img` (a grey display image) sits centred on the 1280×1024 `screen`, pixel for pixel, and the
/// rest of the screen is black.
fn assert_centred_on_screen(img: &RgbImage, screen: &RgbImage, what: &str) {
    assert_eq!(screen.dimensions(), (1280, 1024), "{what}");
    let (w, h) = img.dimensions();
    let (x0, y0) = ((1280 - w) / 2, (1024 - h) / 2);
    for (x, y, p) in screen.enumerate_pixels() {
        let inside = (x0..x0 + w).contains(&x) && (y0..y0 + h).contains(&y);
        let expected = if inside {
            *img.get_pixel(x - x0, y - y0)
        } else {
            image::Rgb([0, 0, 0])
        };
        assert_eq!(*p, expected, "{what}: screen pixel ({x}, {y})");
    }
}

#[test]
fn demo_writes_everything_and_its_commands_rerun() {
    let scratch = Scratch::unborn("demo");
    let out = &scratch.0;
    let size = PLUME_SIZE.to_string();
    let (ok, stdout, stderr) = tunnelvis(
        None,
        &["demo", "--out", out.to_str().unwrap(), "--size", &size],
    );
    assert!(ok, "demo failed:\n{stderr}");
    assert!(stdout.is_empty(), "{stdout}");

    for name in [
        "plume.png",
        "plume.tek",
        "plume_screen.png",
        "plume_direct_screen.png",
        "plume_rotated.png",
        "plume_lit.png",
        "plume.gif",
        "plume.transcript.txt",
        "kitchen.png",
        "kitchen.tek",
        "kitchen_screen.png",
        "combustor.png",
        "kitchen_best.png",
        "kitchen_color_by.png",
        "combustor_window.png",
        "onera_grid.csv",
        "onera_fine.csv",
    ] {
        let p = out.join(name);
        let len = std::fs::metadata(&p)
            .unwrap_or_else(|e| panic!("{name} missing: {e}"))
            .len();
        assert!(len > 0, "{name} is empty");
    }

    // The emulator's screen of plume.tek against the direct render of the same scene.
    let emulated = rgb(&out.join("plume_screen.png"));
    let direct = rgb(&out.join("plume_direct_screen.png"));
    // Exactly equal: the demo's streams use machine RGB (0..255 per channel), which names every
    // grey the colour map holds, and the demo itself fails on any difference.
    let diff = max_channel_difference(&emulated, &direct);
    assert_eq!(diff, 0, "plume screens differ by {diff}");
    assert!(
        stderr.contains(&format!(
            "emulator screen vs direct render: largest channel difference {diff} (of 255)"
        )),
        "{stderr}"
    );
    // The picture is the PNG (3×3-pixel display units) centred on the screen.
    let plume = rgb(&out.join("plume.png"));
    assert_eq!(
        plume.dimensions(),
        (PLUME_SIZE * PLUME_ZOOM, PLUME_SIZE * PLUME_ZOOM)
    );
    assert_centred_on_screen(&plume, &direct, "plume");
    let kitchen = rgb(&out.join("kitchen.png"));
    assert_eq!(
        kitchen.dimensions(),
        (
            KITCHEN_UNITS.0 * KITCHEN_ZOOM,
            KITCHEN_UNITS.1 * KITCHEN_ZOOM
        )
    );
    assert_centred_on_screen(&kitchen, &rgb(&out.join("kitchen_screen.png")), "kitchen");

    // Grids: a header and one line per node, 41×41 and (40·8 + 1)².
    for (name, nodes) in [("onera_grid.csv", 41 * 41), ("onera_fine.csv", 321 * 321)] {
        let text = std::fs::read_to_string(out.join(name)).expect("grid csv");
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("x,y,cp"), "{name}");
        assert_eq!(lines.count(), nodes, "{name}");
    }

    // The contour map (Ch. 2.3): PNG, SVG and stream, whose emulated screen is the direct render.
    let map = rgb(&out.join("onera_cp.png"));
    assert_eq!(map.dimensions(), (1280, 1024));
    assert!(
        max_channel_difference(&map, &rgb(&out.join("onera_cp_screen.png")))
            <= RGB_PERCENT_ROUNDING
    );
    let svg = std::fs::read_to_string(out.join("onera_cp.svg")).expect("svg");
    assert!(svg.contains("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(
        stderr.contains("stream: ") && stderr.contains("onera_cp.tek"),
        "{stderr}"
    );

    // The transcript file is what `tunnelvis transcript` prints.
    let transcript = std::fs::read_to_string(out.join("plume.transcript.txt")).unwrap();
    assert!(
        transcript.starts_with("       0  %! SELECT CODE 0\n"),
        "{transcript}"
    );

    // Every printed command re-runs from the folder's contents alone and remakes the same files.
    let before = contents(out);
    let commands: Vec<&str> = stderr
        .lines()
        .filter_map(|l| l.strip_prefix("$ tunnelvis "))
        .collect();
    assert!(commands.len() >= 9, "{stderr}");
    for line in &commands {
        let args: Vec<&str> = line.split(' ').collect();
        let (ok, stdout, err) = tunnelvis(Some(out), &args);
        assert!(ok, "re-running `tunnelvis {line}` failed: {err}");
        if args[0] == "transcript" {
            let file = Path::new(args[1]).with_extension("transcript.txt");
            let saved = String::from_utf8_lossy(&before[file.to_str().unwrap()]).into_owned();
            assert_eq!(stdout, saved, "tunnelvis {line}");
        }
    }
    let after = contents(out);
    assert_eq!(
        before.keys().collect::<Vec<_>>(),
        after.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &before {
        assert!(
            after[name] == *bytes,
            "{name} differs after re-running the demo's commands"
        );
    }
}

#[test]
fn demo_rejects_a_tiny_volume() {
    let scratch = Scratch::unborn("tiny");
    let (ok, _, stderr) = tunnelvis(
        None,
        &["demo", "--out", scratch.0.to_str().unwrap(), "--size", "7"],
    );
    assert!(!ok);
    assert!(stderr.contains("--size 7: use 8..=512"), "{stderr}");
    assert!(!scratch.0.exists(), "the folder was created anyway");
}
