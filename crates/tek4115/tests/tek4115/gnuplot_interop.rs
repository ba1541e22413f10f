//! Interop with a real, independent encoder: gnuplot's `set terminal tek410x`
//! (`docs/tek4100-protocol.md` source GP). Streams gnuplot wrote for plots of known segments,
//! points and text must decode without error, and their MOVE/DRAW/DRAW MARKER coordinates must
//! be the ones gnuplot meant.
//!
//! A stronger check of the xy omission rules (§2.4): re-encoding the decoded commands with
//! [`XyOmission::Always`] (gnuplot's own policy) reproduces gnuplot's bytes exactly, except for
//! its doubled `%` in `ESC % % !` (§8).
//!
//! Two sources of streams: the captured fixtures in `fixtures/protocol/gnuplot/` (Debian
//! gnuplot 5.4.4; these tests always run) and streams produced now from the same scripts by an
//! installed `gnuplot` (that test is `#[ignore = "needs gnuplot"]`; `.ci/run` installs gnuplot and
//! runs the ignored tests).

use std::path::PathBuf;

use super::common::{TempDir, gnuplot};

use tek4115::{Command, Encoder, EncoderOptions, Xy, XyOmission, decode};

/// gnuplot's tek410x plot area with `set margins 0,0,0,0`: x 0..4094, y 0..3130 (its terminal
/// is 4095 × 3131 and gnuplot maps the plot range onto `xmax − 1`, `ymax − 1`).
const GP_X_MAX: f64 = 4094.0;
const GP_Y_MAX: f64 = 3130.0;

/// gnuplot shifts a label's origin by about half its character height (59 units for the
/// `B7C;` size) to centre it vertically, and by a few units horizontally; 40 units covers that
/// and is still far smaller than the distance between the test's labels.
const GP_TEXT_POSITION_TOLERANCE: i32 = 40;

fn fixtures() -> PathBuf {
    super::common::fixtures("protocol/gnuplot")
}

/// The terminal address gnuplot computes for a data point in the scripts' [0, 100]² range.
fn gp(x: f64, y: f64) -> Xy {
    Xy::new(
        (x / 100.0 * GP_X_MAX).round() as u16,
        (y / 100.0 * GP_Y_MAX).round() as u16,
    )
}

fn commands(bytes: &[u8], what: &str) -> Vec<Command> {
    decode(bytes)
        .into_iter()
        .map(|r| r.unwrap_or_else(|e| panic!("{what}: {e}")).command)
        .collect()
}

/// Drawn segments (non-degenerate) from MOVE/DRAW and vector runs.
fn segments(cmds: &[Command]) -> Vec<(Xy, Xy)> {
    let mut out = Vec::new();
    let mut pos: Option<Xy> = None;
    let mut first_in_run = false;
    for c in cmds {
        match c {
            Command::Move(p) => pos = Some(*p),
            Command::Draw(p) => {
                if let Some(a) = pos.filter(|a| a != p) {
                    out.push((a, *p));
                }
                pos = Some(*p);
            }
            Command::EnterVectorMode => first_in_run = true,
            Command::VectorAddress(p) => {
                if !first_in_run && let Some(a) = pos.filter(|a| a != p) {
                    out.push((a, *p));
                }
                first_in_run = false;
                pos = Some(*p);
            }
            _ => {}
        }
    }
    out
}

/// The only command gnuplot sends that we do not model as such: its init's SET GRAPHTEXT
/// SIZE with two of three integers (§8), which must come through as the cut-short Unknown.
fn check_unknowns(cmds: &[Command], what: &str) {
    for c in cmds {
        if let Command::Unknown { opcode, params } = c {
            assert_eq!(
                (opcode.as_slice(), params.as_slice()),
                (&b"MC"[..], &b"B7C;"[..]),
                "{what}: unexpected unknown command"
            );
        }
    }
    assert!(
        cmds.contains(&Command::SelectCode(0)),
        "{what}: ESC %% ! 0 not read as SELECT CODE 0"
    );
}

fn check_lines(bytes: &[u8], what: &str) {
    let cmds = commands(bytes, what);
    check_unknowns(&cmds, what);
    assert_eq!(
        segments(&cmds),
        [
            (gp(0.0, 0.0), gp(100.0, 100.0)),
            (gp(0.0, 100.0), gp(100.0, 0.0)),
            (gp(25.0, 50.0), gp(75.0, 50.0)),
        ],
        "{what}"
    );
}

fn check_points(bytes: &[u8], what: &str) {
    let cmds = commands(bytes, what);
    check_unknowns(&cmds, what);
    let markers: Vec<Xy> = cmds
        .iter()
        .filter_map(|c| match c {
            Command::DrawMarker(p) => Some(*p),
            _ => None,
        })
        .collect();
    let data = [(10.0, 20.0), (50.0, 50.0), (90.0, 80.0)];
    let mut want: Vec<Xy> = data.iter().map(|&(x, y)| gp(x, y)).collect();
    want.extend(data.iter().map(|&(x, y)| gp(x, y / 2.0)));
    assert_eq!(markers, want, "{what}");
    // two point types: marker type set before each
    assert!(cmds.contains(&Command::SetMarkerType(0)) && cmds.contains(&Command::SetMarkerType(1)));
}

fn check_text(bytes: &[u8], what: &str) {
    let cmds = commands(bytes, what);
    check_unknowns(&cmds, what);
    // (text, anchor gnuplot was given, rotation) in order
    let want = [
        ("Hi", gp(50.0, 50.0), 0.0),
        ("Cp", gp(20.0, 80.0), 90.0),
        ("end", gp(90.0, 10.0), 0.0),
    ];
    let mut pos = None;
    let mut rot = 0.0;
    let mut got = Vec::new();
    for c in &cmds {
        match c {
            Command::Move(p) => pos = Some(*p),
            Command::SetGraphtextRotation(r) => rot = r.to_f64(),
            Command::GraphicText(t) => got.push((t.clone(), pos, rot)),
            _ => {}
        }
    }
    assert_eq!(got.len(), want.len(), "{what}: {got:?}");
    for ((text, at, r), (gt, gpos, grot)) in want.iter().zip(&got) {
        assert_eq!(gt.as_slice(), text.as_bytes(), "{what}");
        assert_eq!(*grot, *r, "{what}: rotation of {text}");
        let p = gpos.unwrap_or_else(|| panic!("{what}: {text} without a MOVE"));
        // "end" is right-aligned: gnuplot moves left by its width; check y only
        if *text != "end" {
            assert!(
                (i32::from(p.x) - i32::from(at.x)).abs() <= GP_TEXT_POSITION_TOLERANCE,
                "{what}: {text} at {p:?}, meant {at:?}"
            );
        } else {
            assert!(
                p.x < at.x,
                "{what}: right-aligned {text} should start left of {at:?}"
            );
        }
        assert!(
            (i32::from(p.y) - i32::from(at.y)).abs() <= GP_TEXT_POSITION_TOLERANCE,
            "{what}: {text} at {p:?}, meant {at:?}"
        );
    }
}

fn check_full(bytes: &[u8], what: &str) {
    let cmds = commands(bytes, what);
    check_unknowns(&cmds, what);
    let texts: Vec<&[u8]> = cmds
        .iter()
        .filter_map(|c| match c {
            Command::GraphicText(t) => Some(t.as_slice()),
            _ => None,
        })
        .collect();
    for t in ["tunnelvis", "x/c", "Cp", "sin", "cos"] {
        assert!(texts.contains(&t.as_bytes()), "{what}: no label {t}");
    }
    // a default plot: border, tics, curves — many segments, all inside gnuplot's 12-bit area
    let segs = segments(&cmds);
    assert!(segs.len() > 100, "{what}: {} segments", segs.len());
    for (a, b) in segs {
        for p in [a, b] {
            assert!(
                f64::from(p.x) <= GP_X_MAX && f64::from(p.y) <= GP_Y_MAX,
                "{what}: {p:?}"
            );
        }
    }
    assert!(
        cmds.iter().any(|c| matches!(c, Command::DrawMarker(_))),
        "{what}: no points"
    );
}

/// Decode, re-encode with gnuplot's omission policy, compare bytes.
fn check_reencoding_is_byte_identical(bytes: &[u8], what: &str) {
    let cmds = commands(bytes, what);
    let mut opts = EncoderOptions::plain();
    opts.xy_omission = XyOmission::Always;
    let mut e = Encoder::new(Vec::new(), opts);
    for c in &cmds {
        e.command(c)
            .unwrap_or_else(|err| panic!("{what}: {c:?}: {err}"));
    }
    let ours = e.finish().expect("finish");
    // gnuplot's quirk: ESC % % ! (we write the single % of SELECT CODE)
    let mut theirs = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i..].starts_with(b"\x1b%%!") {
            theirs.extend_from_slice(b"\x1b%!");
            i += 4;
        } else {
            theirs.push(bytes[i]);
            i += 1;
        }
    }
    if let Some(at) = ours.iter().zip(&theirs).position(|(a, b)| a != b) {
        panic!("{what}: re-encoding differs at byte {at}");
    }
    assert_eq!(ours.len(), theirs.len(), "{what}");
}

type Check = fn(&[u8], &str);
const PLOTS: &[(&str, Check)] = &[
    ("lines", check_lines),
    ("points", check_points),
    ("text", check_text),
    ("full", check_full),
];

#[test]
fn captured_gnuplot_streams_decode_to_what_gnuplot_meant() {
    for (name, check) in PLOTS {
        let path = fixtures().join(format!("{name}.tek"));
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        check(&bytes, &path.display().to_string());
        check_reencoding_is_byte_identical(&bytes, &path.display().to_string());
    }
}

#[test]
#[ignore = "needs gnuplot"]
fn live_gnuplot_streams_decode_to_what_gnuplot_meant() {
    let dir = TempDir::new("gnuplot-interop");
    for (name, check) in PLOTS {
        let script = fixtures().join(format!("{name}.gp"));
        gnuplot(&dir.0, &[script.as_os_str()]);
        let out = dir.0.join(format!("{name}.tek"));
        let bytes = std::fs::read(&out).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
        check(&bytes, &format!("live gnuplot {name}"));
        check_reencoding_is_byte_identical(&bytes, &format!("live gnuplot {name}"));
    }
}
