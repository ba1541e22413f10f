//! End-to-end tests of `tunnelvis transcript`: a file and standard input, offsets, and the
//! non-zero exit (after printing everything) when bytes do not decode.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

fn fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/protocol/gnuplot")
        .join(name)
        .display()
        .to_string()
}

fn run(args: &[&str], stdin: Option<&[u8]>) -> (bool, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tunnelvis"))
        .arg("transcript")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn tunnelvis");
    if let Some(input) = stdin {
        child
            .stdin
            .take()
            .expect("stdin")
            .write_all(input)
            .expect("write stdin");
    }
    drop(child.stdin.take());
    let out = child.wait_with_output().expect("wait");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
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
    let (ok, out, err) = run(&["-"], Some(b"\x1bML\x05junk\x1bLV1"));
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
