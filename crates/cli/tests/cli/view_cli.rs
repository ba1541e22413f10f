//! End-to-end tests of `tunnelvis view` (the 4115B emulator) run as the built binary: one PNG
//! per page, scaling, `--strict` against garbage and unknown commands, standard input, missing
//! input, non-PNG output, and the summary (bytes, 9600/38400-baud times).

use std::path::Path;

use image::RgbImage;
use tek4115::encoder::{Encoder, EncoderOptions};
use tek4115::{Command as Tek, Xy};

use crate::common::{Outcome, Scratch};

fn tunnelvis(args: &[&str], stdin: Option<&[u8]>) -> Outcome {
    crate::common::tunnelvis(None, args, stdin)
}

fn load(path: &Path) -> RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("cannot open {}: {e}", path.display()))
        .to_rgb8()
}

/// Terminal y (0..3276 in the default window, up) of the horizontal line drawn on each page.
const PAGE_LINE_Y: [u16; 3] = [3000, 1600, 200];

/// A stream of three drawings separated by two PAGEs: a horizontal line near the top, then one
/// in the middle, then one near the bottom (y from [`PAGE_LINE_Y`]), x from 400 to 3600.
fn three_page_stream() -> Vec<u8> {
    let mut enc = Encoder::new(Vec::new(), EncoderOptions::default());
    for (i, &y) in PAGE_LINE_Y.iter().enumerate() {
        if i > 0 {
            enc.command(&Tek::Page).expect("page");
        }
        enc.move_to(Xy::new(400, y)).expect("move");
        enc.draw_to(Xy::new(3600, y)).expect("draw");
    }
    enc.finish().expect("finish")
}

/// Image rows (0 = top) holding any non-black pixel.
fn lit_rows(img: &RgbImage) -> Vec<u32> {
    (0..img.height())
        .filter(|&y| (0..img.width()).any(|x| img.get_pixel(x, y).0 != [0, 0, 0]))
        .collect()
}

/// The screen row a terminal y lands on: 1024 rows for 3277 units (3.2 units per pixel, the
/// default window), row 0 at the top.
fn screen_row(y: u16) -> f64 {
    1023.0 - f64::from(y) / 3.2
}

/// Rows a one-pixel line may land on either side of the exact mapping (rounding of 3.2 units
/// per pixel).
const ROW_TOLERANCE: f64 = 1.0;

#[test]
fn pages_folder_gets_one_png_per_page() {
    let dir = Scratch::new("pages");
    let input = dir.write("three.tek", &three_page_stream());
    let pages = dir.path("pages");
    let screen = dir.path("screen.png");
    let out = tunnelvis(
        &[
            "view",
            &input,
            "-o",
            screen.to_str().unwrap(),
            "--pages",
            pages.to_str().unwrap(),
        ],
        None,
    );
    assert!(out.ok, "{}", out.stderr);
    assert!(
        out.stderr.contains("3 page(s) written to"),
        "{}",
        out.stderr
    );
    assert!(out.stderr.contains(", 2 pages"), "{}", out.stderr);

    let mut names: Vec<String> = std::fs::read_dir(&pages)
        .expect("pages folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["page-0001.png", "page-0002.png", "page-0003.png"]);

    for (name, &y) in names.iter().zip(&PAGE_LINE_Y) {
        let img = load(&pages.join(name));
        assert_eq!(img.dimensions(), (1280, 1024), "{name}");
        let rows = lit_rows(&img);
        assert!(!rows.is_empty(), "{name} is blank");
        // Each page shows its own line and nothing of the others (PAGE erased them).
        for &r in &rows {
            assert!(
                (f64::from(r) - screen_row(y)).abs() <= ROW_TOLERANCE,
                "{name}: lit row {r}, expected only the line at row {:.1}",
                screen_row(y)
            );
        }
    }
    // The last page is the final screen.
    assert_eq!(load(&pages.join("page-0003.png")), load(&screen));
}

#[test]
fn a_stream_without_page_gives_one_page() {
    let dir = Scratch::new("one-page");
    let mut enc = Encoder::new(Vec::new(), EncoderOptions::default());
    enc.move_to(Xy::new(0, 0)).unwrap();
    enc.draw_to(Xy::new(4095, 3276)).unwrap();
    let input = dir.write("diag.tek", &enc.finish().unwrap());
    let pages = dir.path("p");
    let screen = dir.path("s.png");
    let out = tunnelvis(
        &[
            "view",
            &input,
            "-o",
            screen.to_str().unwrap(),
            "--pages",
            pages.to_str().unwrap(),
        ],
        None,
    );
    assert!(out.ok, "{}", out.stderr);
    let n = std::fs::read_dir(&pages).unwrap().count();
    assert_eq!(n, 1);
    assert_eq!(load(&pages.join("page-0001.png")), load(&screen));
}

#[test]
fn scale_half_gives_640_by_512_and_scale_two_is_pixel_exact() {
    let dir = Scratch::new("scale");
    let input = dir.write("three.tek", &three_page_stream());
    let full = dir.path("full.png");
    let half = dir.path("half.png");
    let double = dir.path("double.png");
    let pages = dir.path("pages");
    for (out, scale, pages) in [
        (&full, "1", None),
        (&half, "0.5", Some(&pages)),
        (&double, "2", None),
    ] {
        let mut args = vec![
            "view",
            &input,
            "-o",
            out.to_str().unwrap(),
            "--scale",
            scale,
        ];
        if let Some(p) = pages {
            args.extend(["--pages", p.to_str().unwrap()]);
        }
        let r = tunnelvis(&args, None);
        assert!(r.ok, "--scale {scale}: {}", r.stderr);
    }
    let full = load(&full);
    assert_eq!(full.dimensions(), (1280, 1024));
    let half = load(&half);
    assert_eq!(half.dimensions(), (640, 512));
    // The one-pixel line survives the reduction (triangle filter, not point sampling).
    assert!(
        !lit_rows(&half).is_empty(),
        "the line vanished at --scale 0.5"
    );
    // Pages are scaled too.
    assert_eq!(load(&pages.join("page-0001.png")).dimensions(), (640, 512));
    // Whole enlargements repeat every pixel into a 2×2 block.
    let double = load(&double);
    assert_eq!(double.dimensions(), (2560, 2048));
    for (x, y, p) in full.enumerate_pixels() {
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            assert_eq!(double.get_pixel(2 * x + dx, 2 * y + dy), p, "({x}, {y})");
        }
    }
}

#[test]
fn an_unusable_scale_is_rejected() {
    let dir = Scratch::new("bad-scale");
    let input = dir.write("three.tek", &three_page_stream());
    let out_png = dir.path("x.png");
    for scale in ["0", "-1", "100", "12.8", "4.01"] {
        let out = tunnelvis(
            &[
                "view",
                &input,
                "-o",
                out_png.to_str().unwrap(),
                &format!("--scale={scale}"),
            ],
            None,
        );
        assert!(!out.ok, "--scale {scale} was accepted");
        assert!(
            out.stderr.contains(&format!("--scale {scale} is outside")),
            "{}",
            out.stderr
        );
    }
    assert!(!out_png.exists());
}

/// SET DIALOG AREA VISIBILITY 1, then SET LINE INDEX with an ENQ where its integer should be
/// (a decode error at byte 3), then junk text, then SET DIALOG AREA VISIBILITY 1.
const GARBAGE: &[u8] = b"\x1bLV1\x1bML\x05junk\x1bLV1";
/// Byte offset of the ENQ in [`GARBAGE`].
const GARBAGE_OFFSET: usize = 7;
/// Where the lenient grammar gives up on that SET LINE INDEX: it skips the ENQ like the
/// terminal, reads "ju" as the integer's Hi-I bytes, and the `u` at byte 9 makes it overflow.
const GARBAGE_LENIENT_OFFSET: usize = 9;

/// SET DIALOG AREA VISIBILITY 1, an unknown `ESC Z Z` command at byte 4, then
/// SET DIALOG AREA VISIBILITY 0.
const UNKNOWN: &[u8] = b"\x1bLV1\x1bZZ1\x1bLV0";
/// Byte offset of the unknown command in [`UNKNOWN`].
const UNKNOWN_OFFSET: usize = 4;

#[test]
fn strict_stops_at_a_decode_error_naming_file_and_offset() {
    let dir = Scratch::new("strict-garbage");
    let input = dir.write("garbage.tek", GARBAGE);
    let png = dir.path("g.png");
    let png = png.to_str().unwrap();

    let strict = tunnelvis(&["view", "--strict", &input, "-o", png], None);
    assert!(!strict.ok, "--strict accepted garbage: {}", strict.stderr);
    assert!(
        strict.stderr.contains(&format!(
            "{input}: emulation stopped (--strict): byte {GARBAGE_OFFSET}: cannot decode"
        )),
        "{}",
        strict.stderr
    );
    assert!(
        strict.stderr.contains("SET LINE INDEX"),
        "{}",
        strict.stderr
    );

    let lenient = tunnelvis(&["view", &input, "-o", png], None);
    assert!(lenient.ok, "{}", lenient.stderr);
    assert!(
        lenient.stderr.contains(
            "decode warnings (read as the terminal reads them; --strict refuses them): 1\n"
        ),
        "{}",
        lenient.stderr
    );
    assert!(
        lenient
            .stderr
            .contains(&format!("  byte {GARBAGE_LENIENT_OFFSET}: ")),
        "{}",
        lenient.stderr
    );
    assert!(Path::new(png).exists());
}

#[test]
fn strict_stops_at_an_unknown_command_naming_file_and_offset() {
    let dir = Scratch::new("strict-unknown");
    let input = dir.write("unknown.tek", UNKNOWN);
    let png = dir.path("u.png");
    let png = png.to_str().unwrap();

    let strict = tunnelvis(&["view", "--strict", &input, "-o", png], None);
    assert!(!strict.ok, "--strict accepted ESC ZZ: {}", strict.stderr);
    assert!(
        strict.stderr.contains(&format!(
            "{input}: emulation stopped (--strict): byte {UNKNOWN_OFFSET}: ESC ZZ"
        )),
        "{}",
        strict.stderr
    );

    let lenient = tunnelvis(&["view", &input, "-o", png], None);
    assert!(lenient.ok, "{}", lenient.stderr);
    let e = &lenient.stderr;
    assert!(e.contains("3 commands"), "{e}");
    assert!(
        e.contains("unknown commands (not decoded, skipped):"),
        "{e}"
    );
    assert!(e.contains("          1  ESC ZZ\n"), "{e}");
    assert!(
        e.contains(&format!("note: byte {UNKNOWN_OFFSET}: ESC ZZ")),
        "{e}"
    );
}

#[test]
fn standard_input_gives_the_same_screen_as_the_file() {
    let dir = Scratch::new("stdin");
    let bytes = three_page_stream();
    let input = dir.write("three.tek", &bytes);
    let from_file = dir.path("file.png");
    let from_stdin = dir.path("stdin.png");
    let a = tunnelvis(&["view", &input, "-o", from_file.to_str().unwrap()], None);
    assert!(a.ok, "{}", a.stderr);
    let b = tunnelvis(
        &["view", "-", "-o", from_stdin.to_str().unwrap()],
        Some(&bytes),
    );
    assert!(b.ok, "{}", b.stderr);
    assert!(
        b.stderr
            .contains(&format!("<stdin>: {} bytes", bytes.len())),
        "{}",
        b.stderr
    );
    assert_eq!(load(&from_file), load(&from_stdin));
    assert!(!lit_rows(&load(&from_stdin)).is_empty());
}

#[test]
fn a_missing_input_is_named() {
    let dir = Scratch::new("missing");
    let missing = dir.path("no-such-stream.tek");
    let png = dir.path("x.png");
    let out = tunnelvis(
        &[
            "view",
            missing.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
        ],
        None,
    );
    assert!(!out.ok);
    assert!(
        out.stderr
            .contains(&format!("cannot read {}", missing.display())),
        "{}",
        out.stderr
    );
    assert!(out.stderr.contains("No such file"), "{}", out.stderr);
    assert!(!png.exists());
}

#[test]
fn a_non_png_output_is_rejected_before_anything_is_written() {
    let dir = Scratch::new("not-png");
    let input = dir.write("three.tek", &three_page_stream());
    for name in ["screen.jpg", "screen", "screen.png.txt"] {
        let out_path = dir.path(name);
        let out = tunnelvis(&["view", &input, "-o", out_path.to_str().unwrap()], None);
        assert!(!out.ok, "-o {name} was accepted");
        assert!(
            out.stderr.contains(&format!(
                "{}: the emulator writes PNG screens; give a file name ending in .png",
                out_path.display()
            )),
            "{}",
            out.stderr
        );
        assert!(!out_path.exists(), "{name} was written");
    }
    // Upper-case extensions are PNG too.
    let upper = dir.path("SCREEN.PNG");
    let out = tunnelvis(&["view", &input, "-o", upper.to_str().unwrap()], None);
    assert!(out.ok, "{}", out.stderr);
    assert_eq!(load(&upper).dimensions(), (1280, 1024));
}

#[test]
fn the_summary_gives_bytes_commands_and_line_times() {
    let dir = Scratch::new("summary");
    // 400 draws: long enough that the 9600-baud time is a few seconds.
    let mut enc = Encoder::new(Vec::new(), EncoderOptions::plain());
    for i in 0..400u16 {
        enc.move_to(Xy::new(10 * i, 100)).unwrap();
        enc.draw_to(Xy::new(10 * i, 3000)).unwrap();
    }
    let bytes = enc.finish().unwrap();
    let input = dir.write("bars.tek", &bytes);
    let png = dir.path("bars.png");
    let out = tunnelvis(&["view", &input, "-o", png.to_str().unwrap()], None);
    assert!(out.ok, "{}", out.stderr);
    let e = &out.stderr;
    let n = bytes.len();
    assert!(
        e.contains(&format!("{input}: {n} bytes, 800 commands, 0 pages")),
        "{e}"
    );
    // bytes × 10 bits / baud (8 data bits + start + stop).
    let at = |baud: f64| format!("{:.1} s", n as f64 * 10.0 / baud);
    assert!(
        e.contains(&format!("  at 9600 baud: {}\n", at(9600.0))),
        "{e}"
    );
    assert!(
        e.contains(&format!("  at 38400 baud: {}\n", at(38400.0))),
        "{e}"
    );
    assert!(e.contains("        400  MOVE\n"), "{e}");
    assert!(e.contains("        400  DRAW\n"), "{e}");
    assert!(
        e.contains(&format!("screen saved to {}", png.display())),
        "{e}"
    );
    assert!(out.stdout.is_empty(), "{}", out.stdout);

    let quiet = tunnelvis(&["view", "-q", &input, "-o", png.to_str().unwrap()], None);
    assert!(quiet.ok, "{}", quiet.stderr);
    assert_eq!(quiet.stderr, "");
}

/// Issue 25: a 4010/4014 program's alpha text is drawn at the graphics position; a stream with
/// 4100-series commands sends it to the dialog area, drawn at the bottom of the screen while
/// visible; `--dialog` and `--no-dialog` force either.
#[test]
fn alpha_text_goes_where_the_dialog_rule_says() {
    let dir = Scratch::new("dialog-rule");
    // PAGE (which homes the alpha cursor to the first line), then text: a 4014 program
    let text_4014 = b"\x1b\x0cHello world";
    // the same after SET LINE INDEX 1, a 4100-series command
    let text_4100 = b"\x1bML1\x1b\x0cHello world";
    let view = |name: &str, flags: &[&str], stream: &[u8]| {
        let png = dir.path(name);
        let o = tunnelvis(
            &[&["view"], flags, &["-", "-o", png.to_str().unwrap()]].concat(),
            Some(stream),
        );
        assert!(o.ok, "{}", o.stderr);
        assert!(!o.stderr.contains("not modelled"), "{}", o.stderr);
        lit_rows(&load(&png))
    };
    // at the graphics position: after PAGE the first 4014 alpha line, at the top
    let on_graphics = |rows: &[u32]| !rows.is_empty() && rows.iter().all(|&r| r < 64);
    // in the dialog area: its last line, the bottom 32 rows of the screen
    let in_dialog = |rows: &[u32]| !rows.is_empty() && rows.iter().all(|&r| r >= 1024 - 32);
    let rows = view("4014.png", &[], text_4014);
    assert!(on_graphics(&rows), "{rows:?}");
    let rows = view("4100.png", &[], text_4100);
    assert!(in_dialog(&rows), "{rows:?}");
    let rows = view("4014-dialog.png", &["--dialog"], text_4014);
    assert!(in_dialog(&rows), "{rows:?}");
    let rows = view("4100-no-dialog.png", &["--no-dialog"], text_4100);
    assert!(on_graphics(&rows), "{rows:?}");
    // the two flags exclude each other
    let input = dir.write("4014.tek", text_4014);
    let out = dir.path("both.png");
    let both = tunnelvis(
        &[
            "view",
            "--dialog",
            "--no-dialog",
            &input,
            "-o",
            out.to_str().unwrap(),
        ],
        None,
    );
    assert!(!both.ok);
    assert!(
        both.stderr.contains("cannot be used with"),
        "{}",
        both.stderr
    );
}

#[test]
fn a_truncated_stream_paints_what_arrived_and_strict_names_the_end() {
    let dir = Scratch::new("truncated");
    let full_tek = dir.path("full.tek");
    let made = tunnelvis(
        &[
            "volume",
            "--synthetic",
            "sphere",
            "--size",
            "12",
            "--zoom",
            "3",
            "-o",
            full_tek.to_str().unwrap(),
        ],
        None,
    );
    assert!(made.ok, "{}", made.stderr);
    let bytes = std::fs::read(&full_tek).unwrap();
    // Cut inside the last RUNLENGTH WRITE (the bottom screen row of the 36×36 viewport).
    let cut = bytes.len() - 10;
    let input = dir.write("cut.tek", &bytes[..cut]);
    let full_png = dir.path("full.png");
    let cut_png = dir.path("cut.png");

    let strict = tunnelvis(
        &["view", "--strict", &input, "-o", cut_png.to_str().unwrap()],
        None,
    );
    assert!(!strict.ok);
    assert!(
        strict.stderr.contains(&format!(
            "{input}: emulation stopped (--strict): byte {cut}:"
        )),
        "{}",
        strict.stderr
    );
    assert!(strict.stderr.contains("end of input"), "{}", strict.stderr);

    let a = tunnelvis(
        &[
            "view",
            &full_tek.display().to_string(),
            "-o",
            full_png.to_str().unwrap(),
        ],
        None,
    );
    assert!(a.ok, "{}", a.stderr);
    let b = tunnelvis(&["view", &input, "-o", cut_png.to_str().unwrap()], None);
    assert!(b.ok, "{}", b.stderr);
    assert!(
        b.stderr.contains(
            "decode warnings (read as the terminal reads them; --strict refuses them): 1\n"
        ),
        "{}",
        b.stderr
    );
    let (full, cut) = (load(&full_png), load(&cut_png));
    // Viewport 36×36 centred: bottom pixel row y = (1024 − 36) / 2 = 494 up, image row 529.
    let bottom_row = 1023 - 494;
    let mut differing = 0;
    for (x, y, p) in full.enumerate_pixels() {
        if p != cut.get_pixel(x, y) {
            assert_eq!(y, bottom_row, "pixel ({x}, {y}) differs");
            differing += 1;
        }
    }
    assert!(
        differing > 0,
        "the lost row was blank anyway; cut elsewhere"
    );
}

/// Issue 25: every stream of a real program in `fixtures/emulator/real` and
/// `fixtures/emulator/kermit` is shown by default, with no unknown command save gnuplot
/// tek410x's cut-short ESC MC, and lit pixels save in DEMO.TEK (sixel pictures, which the
/// emulator skips); `--strict` refuses the streams with ANSI sequences.
#[test]
fn real_program_streams_are_shown_by_default() {
    let dir = Scratch::new("real-streams");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/emulator");
    for (name, ansi) in [
        ("real/gnuplot-tek40xx.tek", false),
        ("real/gnuplot-vttek.tek", true),
        ("real/gnuplot-tek410x.tek", false),
        ("real/plotutils-graph.tek", true),
        ("kermit/USA.TEK", true),
        ("kermit/tek.tst", true),
        ("kermit/DEMO.TEK", true),
    ] {
        let input = root.join(name).display().to_string();
        let png = dir.path("screen.png");
        let o = tunnelvis(&["view", &input, "-o", png.to_str().unwrap()], None);
        assert!(o.ok, "{name}: {}", o.stderr);
        let unknown = o.stderr.contains("unknown commands");
        assert_eq!(
            unknown,
            name.ends_with("tek410x.tek"),
            "{name}: {}",
            o.stderr
        );
        let drawn = !lit_rows(&load(&png)).is_empty();
        assert_eq!(drawn, !name.ends_with("DEMO.TEK"), "{name}: {}", o.stderr);
        let strict = tunnelvis(
            &["view", "--strict", &input, "-o", png.to_str().unwrap()],
            None,
        );
        assert_eq!(strict.ok, !ansi && !unknown, "{name}: {}", strict.stderr);
    }
}
