//! `grid` and `refine` on hostile input (issue 8): size flags past what a grid can hold, data
//! that overflows, malformed text. Each is a clear error naming the flag or the file (and line
//! and column), exits non-zero, prints the operating system's reason once, and leaves any
//! previous output untouched.

use crate::common::{Scratch, tunnelvis};

/// A small tap file (five taps: a square and its centre).
const TAPS: &[u8] = b"x,y,z\n0,0,1\n1,0,2\n0,1,3\n1,1,4\n0.4,0.6,0\n";

fn fails(args: &[&str]) -> String {
    let out = tunnelvis(None, args, None);
    assert!(!out.ok, "tunnelvis {} succeeded", args.join(" "));
    out.stderr
}

#[test]
fn grid_sizes_past_the_node_limit_are_refused_before_work() {
    let dir = Scratch::new("grid-size");
    let taps = dir.write("taps.csv", TAPS);
    let out = dir.path("g.csv");
    let e = fails(&[
        "grid",
        &taps,
        "-o",
        out.to_str().unwrap(),
        "--nx",
        "100000",
        "--ny",
        "100000",
    ]);
    assert!(
        e.contains("--nx 100000 --ny 100000: at most 16777216 grid nodes"),
        "{e}"
    );
    let e = fails(&[
        "grid",
        &taps,
        "-o",
        out.to_str().unwrap(),
        "--nx",
        "18446744073709551615",
        "--ny",
        "2",
    ]);
    assert!(e.contains("at most 16777216 grid nodes"), "{e}");
    assert!(!out.exists());
}

#[test]
fn refine_factors_that_overflow_name_the_flag_and_file() {
    let dir = Scratch::new("refine-factor");
    let grid = dir.write("g.csv", b"x,y,z\n0,0,1\n1,0,2\n0,1,3\n1,1,4\n");
    let out = dir.path("f.csv");
    std::fs::write(&out, b"previous").unwrap();
    for factor in ["18446744073709551615", "4096"] {
        let e = fails(&[
            "refine",
            &grid,
            "-o",
            out.to_str().unwrap(),
            "--factor",
            factor,
        ]);
        assert!(
            e.contains(&format!("--factor/--fx/--fy {factor} × {factor}")),
            "{e}"
        );
        assert!(
            e.contains("is more than the 16777216 a grid may have"),
            "{e}"
        );
        assert!(e.contains("g.csv"), "{e}");
    }
    assert_eq!(std::fs::read(&out).unwrap(), b"previous");
}

#[test]
fn values_that_overflow_are_an_error_not_nan_nodes() {
    let dir = Scratch::new("overflow");
    let taps = dir.write(
        "big.csv",
        b"x,y,z\n0,0,1.7e308\n1,0,-1.7e308\n0,1,1.7e308\n1,1,-1.7e308\n0.4,0.6,1e308\n",
    );
    let out = dir.path("g.csv");
    let e = fails(&[
        "grid",
        &taps,
        "-o",
        out.to_str().unwrap(),
        "--nx",
        "21",
        "--ny",
        "21",
    ]);
    assert!(e.contains("overflowed to a non-finite value"), "{e}");
    assert!(e.contains("big.csv"), "{e}");
    assert!(!out.exists());
    // A range so wide its grid coordinates overflow names the flag.
    let taps = dir.write("taps.csv", TAPS);
    let e = fails(&[
        "grid",
        &taps,
        "-o",
        out.to_str().unwrap(),
        "--xrange=-1.7e308:1.7e308",
    ]);
    assert!(e.contains("--xrange -17"), "{e}");
    assert!(!e.contains("x[1]"), "{e}");
}

#[test]
fn the_summary_counts_the_nodes_without_value_that_were_written() {
    let dir = Scratch::new("summary");
    let taps = dir.write("taps.csv", TAPS);
    let out = dir.path("g.csv");
    let r = tunnelvis(
        None,
        &[
            "grid",
            &taps,
            "-o",
            out.to_str().unwrap(),
            "--xrange=-1:1",
            "--nx",
            "5",
            "--ny",
            "3",
        ],
        None,
    );
    assert!(r.ok, "{}", r.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    let nan = text.lines().filter(|l| l.ends_with(",NaN")).count();
    assert!(nan > 0, "{text}");
    assert!(
        r.stderr.contains(&format!("{nan} without value")),
        "{}",
        r.stderr
    );
}

#[test]
fn malformed_text_is_reported_at_its_line_and_column() {
    let dir = Scratch::new("malformed");
    let out = dir.path("g.csv");
    let o = out.to_str().unwrap();
    let bad = dir.write("bad.csv", b"x,y,z\n0,0,1\n1,0,\xff\n");
    let e = fails(&["grid", &bad, "-o", o]);
    assert!(e.contains("bad.csv:3:5: not valid UTF-8 text"), "{e}");
    let extra = dir.write("extra.csv", b"x,y,z\n0,0,1\n1,0,2,7\n");
    let e = fails(&["grid", &extra, "-o", o]);
    assert!(
        e.contains("extra.csv:3:7: the line has 4 fields but the header names 3 columns"),
        "{e}"
    );
    let twice = dir.write("twice.csv", b"x,y,Z,z\n0,0,1,1\n");
    let e = fails(&["grid", &twice, "-o", o]);
    assert!(
        e.contains("twice.csv:1:7: column 4 \"z\" repeats column 3 \"Z\""),
        "{e}"
    );
    let e = fails(&["refine", &bad, "-o", o]);
    assert!(e.contains("bad.csv:3:5: not valid UTF-8 text"), "{e}");
    assert!(!out.exists());
}

#[test]
fn missing_files_and_folders_are_named_once() {
    let dir = Scratch::new("missing");
    let out = dir.path("g.csv");
    let o = out.to_str().unwrap();
    let missing = dir.path("none.csv");
    for verb in ["grid", "refine"] {
        let e = fails(&[verb, missing.to_str().unwrap(), "-o", o]);
        assert_eq!(e.matches("No such file or directory").count(), 1, "{e}");
        assert!(e.contains("none.csv"), "{e}");
        let e = fails(&[verb, dir.0.to_str().unwrap(), "-o", o]);
        assert!(e.contains("is a directory"), "{e}");
        assert!(!e.contains("4096"), "{e}");
    }
}

#[test]
fn the_output_is_checked_before_any_work() {
    let dir = Scratch::new("output-check");
    let taps = dir.write("taps.csv", TAPS);
    let e = fails(&["grid", &taps, "-o", dir.path("g.png").to_str().unwrap()]);
    assert!(e.contains("unknown output type \"png\"; use .csv"), "{e}");
    let e = fails(&[
        "grid",
        &taps,
        "-o",
        dir.path("no/such/g.csv").to_str().unwrap(),
    ]);
    assert!(e.contains("does not exist"), "{e}");
    // `-o -` writes the grid to standard output.
    let r = tunnelvis(
        None,
        &["grid", &taps, "-o", "-", "--nx", "2", "--ny", "2"],
        None,
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(r.stdout.lines().count(), 5, "{}", r.stdout);
    assert!(r.stdout.starts_with("x,y,z\n"));
}
