//! Streams from real programs nobody here wrote (issue 25), each against a reference picture
//! its program or a real terminal made (`fixtures/emulator/real/README.md`,
//! `fixtures/emulator/kermit/README.md`):
//!
//! | stream | made by | reference |
//! |---|---|---|
//! | `gnuplot-tek40xx.tek`, `gnuplot-vttek.tek` | gnuplot 5.4 `tek40xx`, `vttek` | gnuplot's `png` at 1280 × 975 |
//! | `gnuplot-tek410x.tek` | gnuplot 5.4 `tek410x` | gnuplot's `png` at 1280 × 978 |
//! | `plotutils-graph.tek` | GNU plotutils 2.6 `graph -T tek` | `graph -T png` at 975 × 975 |
//! | `USA.TEK`, `tek.tst` | MS-DOS Kermit's demo files | screenshots of a DEC VT340 |
//! | `DEMO.TEK` | MS-DOS Kermit's WordPerfect demo (sixels in Tek mode) | — |
//!
//! Every stream decodes in the lenient grammar with no unknown command except the documented
//! ones, and is emulated by the rule `tunnelvis view` uses (a 4010/4014 program's alpha text on
//! the graphics). Pictures are compared as masks of lit pixels (anything not black): every lit
//! pixel of one must have a lit pixel of the other within a stated distance, except where the
//! two draw text in different fonts, where the labels' bounding boxes are compared instead.

use std::path::PathBuf;

use image::{GrayImage, RgbImage};
use tek4115::Grammar;
use tek4115::emulator::{DialogStart, Emulator, EmulatorOptions};

use super::common::{Mask, unmatched};

fn fixture(path: &str) -> PathBuf {
    super::common::fixtures(path)
}

/// The stream emulated as `tunnelvis view` does by default.
fn emulate(bytes: &[u8]) -> Emulator {
    let start = DialogStart::for_stream(bytes, Grammar::Lenient);
    let mut emu = Emulator::with_dialog_start(EmulatorOptions::default(), start);
    emu.run_stream(bytes)
        .expect("lenient emulation never fails");
    emu
}

fn mask_rgb(img: &RgbImage) -> Mask {
    (0..img.height())
        .map(|y| {
            (0..img.width())
                .map(|x| img.get_pixel(x, y).0 != [0, 0, 0])
                .collect()
        })
        .collect()
}

fn mask_luma(img: &GrayImage) -> Mask {
    (0..img.height())
        .map(|y| {
            (0..img.width())
                .map(|x| img.get_pixel(x, y).0[0] > 64)
                .collect()
        })
        .collect()
}

/// The part of a mask from column `left`, row `top` (from the top), `w × h` big.
fn crop(m: &Mask, left: usize, top: usize, w: usize, h: usize) -> Mask {
    m[top..top + h]
        .iter()
        .map(|r| r[left..left + w].to_vec())
        .collect()
}

fn count(m: &Mask, keep: impl Fn(usize, usize) -> bool) -> usize {
    m.iter()
        .enumerate()
        .map(|(y, r)| {
            r.iter()
                .enumerate()
                .filter(|&(x, &on)| on && keep(x, y))
                .count()
        })
        .sum()
}

/// A rectangle (left, top, right, bottom), right and bottom exclusive.
type Rect = (usize, usize, usize, usize);

fn inside(r: &Rect, x: usize, y: usize) -> bool {
    x >= r.0 && x < r.2 && y >= r.1 && y < r.3
}

/// The bounding box (left, top, right, bottom, all inclusive) of the lit pixels inside `r`.
fn bbox(m: &Mask, r: Rect) -> Option<Rect> {
    let mut b: Option<Rect> = None;
    for (y, row) in m.iter().enumerate().take(r.3).skip(r.1) {
        for (x, &on) in row.iter().enumerate().take(r.2).skip(r.0) {
            if on {
                b = Some(match b {
                    None => (x, y, x, y),
                    Some((l, t, r, bo)) => (l.min(x), t.min(y), r.max(x), bo.max(y)),
                });
            }
        }
    }
    b
}

fn centre(b: Rect) -> (f64, f64) {
    ((b.0 + b.2) as f64 / 2.0, (b.1 + b.3) as f64 / 2.0)
}

/// The emulator's unknown commands must be exactly the documented ones.
fn assert_unknown(emu: &Emulator, name: &str, documented: &[&str]) {
    let unknown: Vec<&str> = emu.summary().unknown.keys().map(String::as_str).collect();
    assert_eq!(unknown, documented, "{name}: {}", emu.summary());
}

/// A stream of gnuplot's and its `png` picture at the emulator's scale, as masks (the png is
/// dark on white): the stream emulated, cropped to the png's `1280 × h` bottom rows.
fn gnuplot_pair(bytes: &[u8], png: &RgbImage) -> (Emulator, Mask, Mask) {
    let emu = emulate(bytes);
    let h = png.height() as usize;
    let ours = crop(&mask_rgb(&emu.screen_rgb()), 0, 1024 - h, 1280, h);
    let reference = (0..png.height())
        .map(|y| {
            (0..png.width())
                .map(|x| png.get_pixel(x, y).0 != [255, 255, 255])
                .collect()
        })
        .collect();
    (emu, ours, reference)
}

fn load_rgb(path: &std::path::Path) -> RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

/// The gnuplot terminals compared, the height of their png, and the unknown commands each
/// stream has: gnuplot's tek410x sends ESC MC with two parameters of three (the spec's §8).
const GNUPLOT_TERMINALS: [(&str, u32, &[&str]); 3] = [
    ("tek40xx", 975, &[]),
    ("vttek", 975, &[]),
    ("tek410x", 978, &["ESC MC (SET GRAPHTEXT SIZE) cut short"]),
];

/// gnuplot's `tek40xx` and `vttek` (4010/4014 programs: alpha text on the graphics) and
/// `tek410x` (4100-series commands) against gnuplot's own `png` of the same `plot.gp`: every
/// line pixel within 2 pixels of one of the other picture, each of the 40 point markers where
/// gnuplot's is, each label where gnuplot put it (within what gnuplot's own placement by each
/// terminal's nominal character size explains).
#[test]
fn gnuplot_streams_match_gnuplots_png() {
    for (terminal, h, unknown) in GNUPLOT_TERMINALS {
        let bytes = super::common::fixture_bytes(&format!("emulator/real/gnuplot-{terminal}.tek"));
        let png = load_rgb(&fixture(&format!("emulator/real/gnuplot-png-1280x{h}.png")));
        check_gnuplot(terminal, unknown, &bytes, &png);
    }
}

/// The comparisons of [`gnuplot_streams_match_gnuplots_png`] for one terminal's stream.
fn check_gnuplot(terminal: &str, unknown: &[&str], bytes: &[u8], png: &RgbImage) {
    let h = png.height() as usize;
    let (emu, ours, reference) = gnuplot_pair(bytes, png);
    assert_unknown(&emu, terminal, unknown);
    assert_eq!(emu.summary().decode_warnings, 0, "{terminal}");
    // plot.gp's border, in pixels from the top-left: screen fractions 0.12..0.95 across and
    // 0.12..0.88 up.
    let px = |f: f64| f * 1280.0;
    let py = |f: f64| (1.0 - f) * h as f64;
    let fx = |f: f64| px(f) as usize;
    let fy = |f: f64| py(f) as usize;
    let title: Rect = (fx(0.12), 0, fx(0.95), fy(0.88) - 2);
    let xlabel: Rect = (fx(0.12), fy(0.12) + 2, fx(0.95), h);
    let ylabel: Rect = (0, fy(0.88), fx(0.12) - 12, fy(0.12));
    let label_y = fy(0.12 + 0.76 * 0.8);
    let label: Rect = (
        fx(0.12 + 0.83 * 0.55) - 10,
        label_y - 40,
        fx(0.95) - 5,
        label_y + 24,
    );
    let text = [title, xlabel, ylabel, label];
    // The 40 samples of the first curve, each with a marker; boxes of 12 pixels about them.
    let markers: Vec<Rect> = (0..40)
        .map(|i| {
            let x = f64::from(i) / 39.0;
            let y = 1.1 * (-8.0 * x).exp() + 0.3 * x.sqrt() * (1.0 - x);
            let cx = px(0.12 + 0.83 * x);
            let cy = py(0.12 + 0.76 * (y + 0.6) / 1.8);
            let (l, t) = ((cx - 12.0).max(0.0) as usize, (cy - 12.0).max(0.0) as usize);
            (l, t, (cx + 13.0) as usize, (cy + 13.0) as usize)
        })
        .collect();
    let lines = |x: usize, y: usize| !text.iter().chain(&markers).any(|r| inside(r, x, y));
    let stray = unmatched(&ours, &reference, 2, lines);
    let missing = unmatched(&reference, &ours, 2, lines);
    let drawn = count(&ours, lines);
    eprintln!(
        "{terminal}: {drawn} line pixels ours, {} gnuplot's, outside text and markers",
        count(&reference, lines)
    );
    assert!(
        drawn > 3000,
        "{terminal}: the curves and border are drawn ({drawn} pixels)"
    );
    assert_eq!(
        stray,
        [],
        "{terminal}: our line pixels with none of gnuplot's near"
    );
    assert_eq!(
        missing,
        [],
        "{terminal}: gnuplot's line pixels with none of ours near"
    );
    for m in &markers {
        let (a, b) = (bbox(&ours, *m), bbox(&reference, *m));
        let (a, b) = (
            centre(a.expect("our marker")),
            centre(b.expect("png marker")),
        );
        assert!(
            (a.0 - b.0).abs() <= 3.0 && (a.1 - b.1).abs() <= 3.0,
            "{terminal}: marker in {m:?} centred at {a:?}, gnuplot's at {b:?}"
        );
    }
    // Labels: gnuplot places them from each terminal's nominal character size, so a
    // centred label sits within a 4014 character cell (a large cell is 56 × 89 units,
    // 17.5 × 27.8 pixels) of the png's, the y label (which the png turns upright and the
    // 4014 writes across) within 40 pixels (about two cell widths); the left-justified
    // label starts where gnuplot's does, its bottom within a cell height.
    for (what, r, (tx, ty)) in [
        ("title", title, (18.0, 28.0)),
        ("x label", xlabel, (18.0, 28.0)),
        ("y label", ylabel, (40.0, 28.0)),
    ] {
        let a = centre(bbox(&ours, r).expect("our label"));
        let b = centre(bbox(&reference, r).expect("png label"));
        // the figures of docs/emulator.md (`-- --nocapture` shows them)
        eprintln!(
            "{terminal} {what}: centre off by ({}, {}) px",
            a.0 - b.0,
            a.1 - b.1
        );
        assert!(
            (a.0 - b.0).abs() <= tx && (a.1 - b.1).abs() <= ty,
            "{terminal}: {what} centred at {a:?}, gnuplot's at {b:?}"
        );
    }
    let a = bbox(&ours, label).expect("our label");
    let b = bbox(&reference, label).expect("png label");
    eprintln!(
        "{terminal} label: left edge off by {} px, bottom by {} px",
        a.0 as i64 - b.0 as i64,
        a.3 as i64 - b.3 as i64
    );
    assert!(
        a.0.abs_diff(b.0) <= 3 && a.3.abs_diff(b.3) <= 28,
        "{terminal}: label at {a:?}, gnuplot's at {b:?}"
    );
}

/// GNU plotutils `graph -T tek` (a 4010/4014 program drawing its text as vectors) against its
/// own `-T png` of the same data in the same 3120-unit square: every pixel within 2 of one of
/// the other picture, save one dot where the two dotted zero lines' dash phases end
/// differently; the seven asterisk markers; the zero line dotted in both.
#[test]
fn plotutils_stream_matches_plotutils_png() {
    let bytes = super::common::fixture_bytes("emulator/real/plotutils-graph.tek");
    check_plotutils(
        &bytes,
        &load_rgb(&fixture("emulator/real/plotutils-graph.png")),
    );
}

/// The comparisons of [`plotutils_stream_matches_plotutils_png`].
fn check_plotutils(bytes: &[u8], png: &RgbImage) {
    let emu = emulate(bytes);
    assert_unknown(&emu, "plotutils", &[]);
    assert_eq!(emu.summary().decode_warnings, 0);
    assert_eq!(
        emu.summary().ignored.get("ANSI ESC [?38h"),
        Some(&1),
        "{}",
        emu.summary()
    );
    // graph's square is 3120 units wide from x = 488: pixels 152.5 .. 1127.5.
    let ours = crop(&mask_rgb(&emu.screen_rgb()), 152, 1024 - 975, 975, 975);
    let reference = mask_rgb(png);
    let zero_row = 682;
    let stray = unmatched(&ours, &reference, 2, |_, _| true);
    assert!(
        stray.len() <= 1 && stray.iter().all(|&(x, y)| y == zero_row && x > 770),
        "our pixels with none of plotutils' near: {stray:?}"
    );
    assert_eq!(unmatched(&reference, &ours, 2, |_, _| true), []);
    assert!(count(&ours, |_, _| true) > 6000, "the plot is drawn");
    // The zero line: dotted, about one pixel in four lit between the frame and its end.
    for (who, m) in [("ours", &ours), ("plotutils", &reference)] {
        let lit = (210..770).filter(|&x| m[zero_row][x]).count();
        assert!(
            (100..180).contains(&lit),
            "{who}: {lit} of 560 zero-line pixels lit"
        );
    }
    // Each data point of cp.dat carries an asterisk: a blob of at least 15 lit pixels within 6
    // of where the point falls (x 0..1 over frame pixels 195..779, y -0.2..1.0 over 779..195).
    for (x, y) in [
        (0.0, 0.9),
        (0.1, 0.5),
        (0.2, 0.25),
        (0.4, 0.05),
        (0.6, -0.1),
        (0.8, -0.15),
        (1.0, -0.1),
    ] {
        let cx = (195.0 + x * 584.0) as usize;
        let cy = (779.0 - (y + 0.2) / 1.2 * 584.0) as usize;
        let r = (cx - 6, cy - 6, cx + 7, cy + 7);
        for (who, m) in [("ours", &ours), ("plotutils", &reference)] {
            let n = count(m, |px, py| inside(&r, px, py));
            assert!(n >= 15, "{who}: {n} lit pixels at data point ({x}, {y})");
        }
    }
}

/// A Kermit screen of a VT340 (623 × 480 pixels, 0.479 of the emulator's per terminal
/// pixel): our full screen mapped onto it, lit where any of our pixels lands.
fn onto_vt340(ours: &Mask, w: usize, h: usize) -> Mask {
    let mut small = vec![vec![false; w]; h];
    for (y, row) in ours.iter().enumerate() {
        for (x, &on) in row.iter().enumerate() {
            if on {
                // Fitted on USA.TEK (every pixel of both pictures within 1 of the other): 0.479
                // pixel per emulator pixel, the screen's bottom 6 rows above the picture's.
                let sx = (x as f64 * 0.479).round() as usize;
                let up = (1023 - y) as f64 * 0.479 + 6.0;
                let sy = (h as f64 - 1.0 - up).round();
                if sy >= 0.0 && (sy as usize) < h && sx < w {
                    small[sy as usize][sx] = true;
                }
            }
        }
    }
    small
}

/// MS-DOS Kermit's demonstration files against screenshots of a DEC VT340 (whose Tektronix
/// mode Kermit's emulator follows): every line pixel within 1 of one of the VT340's; the text,
/// in a different font, starting within 2 pixels of where the VT340's does (the glyphs' side
/// bearings differ) with its bottom within 3.
#[test]
fn kermit_streams_match_a_vt340() {
    let vt340 = |name: &str| {
        let png = image::open(fixture(&format!("emulator/kermit/{name}.png")))
            .expect("VT340 screenshot")
            .to_luma8();
        mask_luma(&png)
    };
    let run = |name: &str| {
        emulate(&super::common::fixture_bytes(&format!(
            "emulator/kermit/{name}"
        )))
    };

    let usa = run("USA.TEK");
    assert_unknown(&usa, "USA.TEK", &[]);
    assert_eq!(usa.summary().decode_warnings, 0);
    let reference = vt340("USA.TEK");
    let ours = onto_vt340(
        &mask_rgb(&usa.screen_rgb()),
        reference[0].len(),
        reference.len(),
    );
    assert!(count(&ours, |_, _| true) > 5000, "the map is drawn");
    assert_eq!(unmatched(&ours, &reference, 1, |_, _| true), []);
    assert_eq!(unmatched(&reference, &ours, 1, |_, _| true), []);

    let tst = run("tek.tst");
    assert_unknown(&tst, "tek.tst", &[]);
    assert_eq!(tst.summary().decode_warnings, 0);
    // tek.tst colours its parts with ESC [1;3Nm, which Kermit acts on and the emulator
    // ignores; the VT340 prints what follows "ESC [1" (";31m" top left, ";33m" after "shallow
    // fan") and a dot where point plot mode starts; those places are left out.
    assert_eq!(tst.summary().ignored.get("ANSI ESC [1;31m"), Some(&1));
    let reference = vt340("tek.tst");
    let ours = onto_vt340(
        &mask_rgb(&tst.screen_rgb()),
        reference[0].len(),
        reference.len(),
    );
    let shallow: Rect = (124, 160, 224, 178);
    let steep: Rect = (272, 160, 360, 178);
    let house: Rect = (36, 420, 178, 440);
    let end: Rect = (36, 452, 120, 472);
    let vt340_only: [Rect; 3] = [(0, 0, 40, 40), (224, 160, 262, 178), (25, 452, 36, 472)];
    let text = [shallow, steep, house, end];
    let lines = |x: usize, y: usize| !text.iter().chain(&vt340_only).any(|r| inside(r, x, y));
    assert!(
        count(&ours, lines) > 2500,
        "the fans, circle and boxes are drawn"
    );
    assert_eq!(unmatched(&ours, &reference, 1, lines), []);
    assert_eq!(unmatched(&reference, &ours, 1, lines), []);
    for r in text {
        let a = bbox(&ours, r).expect("our text");
        let b = bbox(&reference, r).expect("VT340 text");
        assert!(
            a.0.abs_diff(b.0) <= 2 && a.3.abs_diff(b.3) <= 3,
            "text in {r:?}: ours {a:?}, the VT340's {b:?}"
        );
    }
}

/// Kermit's WordPerfect demonstration: sixel pictures (DCS) sent in Tektronix mode, which the
/// emulator skips as ignored ANSI sequences, and a closing SUB it reads past with a warning.
#[test]
fn kermit_sixel_demo_is_skipped_with_counts() {
    let bytes = super::common::fixture_bytes("emulator/kermit/DEMO.TEK");
    let emu = emulate(&bytes);
    assert_unknown(&emu, "DEMO.TEK", &[]);
    let s = emu.summary();
    assert_eq!(s.ignored.get("ANSI DCS ESC P;1;;q"), Some(&16), "{s}");
    assert_eq!(s.decode_warnings, 1, "{s}");
    assert_eq!(s.decode_warning_samples[0].0, bytes.len() - 1, "{s}");
    assert!(s.decode_warning_samples[0].1.contains("0x1A SUB"), "{s}");
}

/// The strict grammar takes gnuplot's `tek40xx` and `tek410x` streams whole; in `vttek`'s
/// (which starts by switching a VT terminal to Tektronix mode), plotutils' and Kermit's it reads
/// the first ANSI sequence as an unknown command, at which a strict emulator stops.
#[test]
fn strict_decoding_of_the_real_streams() {
    for name in ["real/gnuplot-tek40xx.tek", "real/gnuplot-tek410x.tek"] {
        let bytes = super::common::fixture_bytes(&format!("emulator/{name}"));
        tek4115::decoder::decode_strict(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    for name in [
        "real/gnuplot-vttek.tek",
        "real/plotutils-graph.tek",
        "kermit/USA.TEK",
        "kermit/tek.tst",
        "kermit/DEMO.TEK",
    ] {
        let bytes = super::common::fixture_bytes(&format!("emulator/{name}"));
        let first_ansi = bytes
            .windows(2)
            .position(|w| w == b"\x1b[" || w == b"\x1bP")
            .expect(name);
        let first_unknown = tek4115::decoder::iter(&bytes)
            .map_while(Result::ok)
            .find(|d| matches!(d.command, tek4115::Command::Unknown { .. }))
            .map(|d| d.offset);
        assert_eq!(first_unknown, Some(first_ansi), "{name}");
        let mut strict = Emulator::with_options(EmulatorOptions {
            strict: true,
            ..Default::default()
        });
        let e = strict.run_stream(&bytes).expect_err(name);
        assert!(
            e.to_string().contains(&format!("byte {first_ansi}")),
            "{name}: {e}"
        );
    }
}

/// The streams and pictures of `fixtures/emulator/real/` made afresh by the installed gnuplot and
/// plotutils (`make.sh` in a temporary folder) pass the same comparisons; with gnuplot 5.4.4 and
/// plotutils 2.6 (the versions that made the fixtures) the streams are byte for byte the
/// committed ones.
#[test]
#[ignore = "needs gnuplot and plotutils"]
fn live_gnuplot_and_plotutils_streams_match_their_pictures() {
    let dir = super::common::TempDir::new("real-streams");
    for name in ["make.sh", "plot.gp", "cp.dat"] {
        std::fs::copy(fixture(&format!("emulator/real/{name}")), dir.0.join(name))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let o = std::process::Command::new("sh")
        .arg("make.sh")
        .current_dir(&dir.0)
        .output()
        .expect("run sh make.sh (apt-get install gnuplot-nox plotutils)");
    assert!(
        o.status.success(),
        "make.sh: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let read = |name: &str| {
        let p = dir.0.join(name);
        std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
    };
    let version = |program: &str| {
        std::process::Command::new(program)
            .arg("--version")
            .output()
            .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
            .unwrap_or_default()
    };
    let same_versions = version("gnuplot").starts_with("gnuplot 5.4 patchlevel 4")
        && version("graph").contains("2.6");
    for (terminal, h, unknown) in GNUPLOT_TERMINALS {
        let tek = format!("gnuplot-{terminal}.tek");
        let bytes = read(&tek);
        if same_versions {
            assert_eq!(
                bytes,
                super::common::fixture_bytes(&format!("emulator/real/{tek}")),
                "{tek}"
            );
        }
        let png = load_rgb(&dir.0.join(format!("gnuplot-png-1280x{h}.png")));
        check_gnuplot(&format!("live {terminal}"), unknown, &bytes, &png);
    }
    let bytes = read("plotutils-graph.tek");
    if same_versions {
        assert_eq!(
            bytes,
            super::common::fixture_bytes("emulator/real/plotutils-graph.tek")
        );
    }
    check_plotutils(&bytes, &load_rgb(&dir.0.join("plotutils-graph.png")));
}
