//! End-to-end tests of `tunnelvis transcript`: a file and standard input, offsets, the lenient
//! default (warnings with offsets, exit 0) and `--strict` (the non-zero exit, after printing
//! everything, when bytes do not decode).

use std::path::Path;

fn fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/protocol/gnuplot")
        .join(name)
        .display()
        .to_string()
}

fn run(args: &[&str], stdin: Option<&[u8]>) -> (bool, String, String) {
    let o = crate::common::tunnelvis(None, &[&["transcript"], args].concat(), stdin);
    (o.ok, o.stdout, o.stderr)
}

#[test]
fn lists_a_file_with_offsets() {
    let (ok, out, err) = run(&["--offsets", &fixture("lines.tek")], None);
    assert!(ok, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "       0  %! SELECT CODE 0");
    assert!(lines.contains(&"     123  LG DRAW (4094, 3130)"), "{out}");
}

#[test]
fn reads_standard_input() {
    let bytes = std::fs::read(fixture("points.tek")).expect("fixture");
    let (ok, out, err) = run(&["-"], Some(&bytes));
    assert!(ok, "{err}");
    assert!(out.contains("LH DRAW MARKER (409, 626)"), "{out}");
}

#[test]
fn bad_bytes_are_listed_then_the_exit_is_non_zero() {
    let (ok, out, err) = run(&["--strict", "-"], Some(b"\x1bML\x05junk\x1bLV1"));
    assert!(!ok);
    assert_eq!(
        out,
        "!! ERROR byte offset 3: expected an integer byte (Hi-I 0x40..0x7F or Lo-I 0x20..0x3F) \
         (integer parameter 1 of 1) in SET LINE INDEX, found 0x05 ENQ\n\
         LV SET DIALOG AREA VISIBILITY 1\n"
    );
    assert!(
        err.contains("<stdin>: 1 of 2 items did not decode"),
        "{err}"
    );
}

#[test]
fn a_missing_file_names_it() {
    let (ok, _, err) = run(&["/nonexistent/x.tek"], None);
    assert!(!ok);
    assert!(err.contains("cannot read /nonexistent/x.tek"), "{err}");
}

#[test]
fn every_error_is_listed_at_its_place_and_the_first_offset_is_named() {
    // LV 1, LM with ENQ for its integer (error at byte 7), LV 1, LM with BEL (error at byte 19).
    let stream = b"\x1bLV1\x1bML\x05junk\x1bLV1\x1bML\x07";
    let (ok, out, err) = run(&["--strict", "--offsets", "-"], Some(stream));
    assert!(!ok, "garbage accepted");
    let expected_integer = "expected an integer byte (Hi-I 0x40..0x7F or Lo-I 0x20..0x3F) \
                            (integer parameter 1 of 1) in SET LINE INDEX";
    assert_eq!(
        out,
        format!(
            "       0  LV SET DIALOG AREA VISIBILITY 1\n       \
             4  !! ERROR byte offset 7: {expected_integer}, found 0x05 ENQ\n      \
             12  LV SET DIALOG AREA VISIBILITY 1\n      \
             16  !! ERROR byte offset 19: {expected_integer}, found 0x07 BEL\n"
        )
    );
    assert!(
        err.contains(&format!(
            "<stdin>: 2 of 4 items did not decode; first: byte offset 7: {expected_integer}"
        )),
        "{err}"
    );
}

#[test]
fn an_error_in_a_file_names_the_file() {
    let path = std::env::temp_dir().join(format!(
        "tunnelvis-transcript-cli-{}-bad.tek",
        std::process::id()
    ));
    std::fs::write(&path, b"\x1bLV1\x1bML\x05").expect("write");
    let name = path.display().to_string();
    let (ok, out, err) = run(&["--strict", &name], None);
    let _ = std::fs::remove_file(&path);
    assert!(!ok);
    assert!(
        out.starts_with("LV SET DIALOG AREA VISIBILITY 1\n!! ERROR byte offset 7:"),
        "{out}"
    );
    assert!(
        err.contains(&format!(
            "{name}: 1 of 2 items did not decode; first: byte offset 7:"
        )),
        "{err}"
    );
}

#[test]
fn max_values_shortens_long_arrays() {
    use tek4115::Command as Tek;
    use tek4115::encoder::{Encoder, EncoderOptions};
    let mut enc = Encoder::new(Vec::new(), EncoderOptions::default());
    enc.command(&Tek::BeginPixelOperations {
        surface: -1,
        alu_mode: 11,
        bits_per_pixel: 8,
    })
    .unwrap();
    // Runs `length · 2^8 + colour`: 1×7, 2×9, 3×0, 1×255, 4×1.
    enc.command(&Tek::RunlengthWrite(vec![263, 521, 768, 511, 1025]))
        .unwrap();
    let bytes = enc.finish().unwrap();

    let (ok, out, err) = run(&["-", "--max-values", "2"], Some(&bytes));
    assert!(ok, "{err}");
    assert_eq!(
        out,
        "RU BEGIN PIXEL OPERATIONS surface -1, ALU 11, 8 bits/pixel\n\
         RL RUNLENGTH WRITE 5 runs: 1×7 2×9 … (3 more)\n"
    );
    let (ok, full, err) = run(&["-"], Some(&bytes));
    assert!(ok, "{err}");
    assert!(
        full.ends_with("RL RUNLENGTH WRITE 5 runs: 1×7 2×9 3×0 1×255 4×1\n"),
        "{full}"
    );
}

#[test]
fn empty_input_is_an_empty_transcript() {
    let (ok, out, err) = run(&["-"], Some(b""));
    assert!(ok, "{err}");
    assert_eq!(out, "");
}

#[test]
fn unknown_commands_are_listed_and_are_not_errors() {
    let (ok, out, err) = run(&["--offsets", "-"], Some(b"\x1bLV1\x1bZZ1\x1bLV0"));
    assert!(ok, "{err}");
    assert_eq!(
        out,
        "       0  LV SET DIALOG AREA VISIBILITY 1\n       \
         4  ?? UNKNOWN ESC Z Z params \"1\"\n       \
         8  LV SET DIALOG AREA VISIBILITY 0\n"
    );
}

/// Issue 25: by default the transcript reads like the terminal — an 8-bit byte masked, xy bytes
/// out of order read by their tags, an ANSI sequence consumed whole — lists a warning with the
/// offset for each, and exits 0; `--strict` refuses the same bytes.
#[test]
fn lenient_by_default_with_warnings_that_give_offsets() {
    let stream = b"\x1b[?38h\x1bML\xb5\x1d\x21\x22\x40\x1f";
    let (ok, out, err) = run(&["--offsets", "-"], Some(stream));
    assert!(ok, "{err}");
    assert_eq!(
        out,
        "       0  [  IGNORED ANSI ESC \"[?38h\"\n       \
         6  ML SET LINE INDEX 5\n       \
         9  !! WARNING byte offset 9: expected a 7-bit byte, found 0xB5; read as 0x35 '5' (a \
         7-bit line drops bit 8)\n      \
         10  GS ENTER VECTOR MODE\n      \
         11     VECTOR MOVE (0, 256)\n      \
         11  !! WARNING byte offset 11: expected xy bytes in the 4014 order [Hi-Y] [[Extra] \
         Lo-Y [Hi-X]] Lo-X in VECTOR ADDRESS, found bytes out of that order; read by their \
         tag bits, as the terminal does\n      \
         14  US ENTER ALPHA MODE\n"
    );
    assert!(
        err.contains("<stdin>: 2 warnings (bytes read as the terminal reads them; --strict refuses them); first: byte offset 9:"),
        "{err}"
    );
    let (ok, out, err) = run(&["--strict", "-"], Some(stream));
    assert!(!ok);
    assert!(out.starts_with("?? UNKNOWN ESC [ ?"), "{out}");
    assert!(
        err.contains("items did not decode; first: byte offset 9:"),
        "{err}"
    );
}

/// Issue 25: the streams of real programs in `fixtures/emulator/real` and `fixtures/emulator/
/// kermit` list without an error by default; Kermit's ANSI colour sequences are listed as
/// ignored, and only DEMO.TEK's closing SUB is a warning.
#[test]
fn real_program_streams_list_by_default() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/emulator");
    for (name, warnings) in [
        ("real/gnuplot-tek40xx.tek", 0),
        ("real/gnuplot-vttek.tek", 0),
        ("real/gnuplot-tek410x.tek", 0),
        ("real/plotutils-graph.tek", 0),
        ("kermit/USA.TEK", 0),
        ("kermit/tek.tst", 0),
        ("kermit/DEMO.TEK", 1),
    ] {
        let path = root.join(name).display().to_string();
        let (ok, out, err) = run(&[&path], None);
        assert!(ok, "{name}: {err}");
        assert_eq!(out.matches("!! WARNING").count(), warnings, "{name}: {out}");
        assert!(!out.contains("!! ERROR"), "{name}: {out}");
        if name.starts_with("kermit/") {
            assert!(out.contains("IGNORED ANSI"), "{name}: {out}");
        }
    }
}
