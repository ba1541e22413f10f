//! Issue 23's refusals end to end (the library tests hold the rest; `tools/hostile.py` runs
//! the whole hostile set on the release binary): multi-file outputs that replace nothing when a
//! part cannot be written, and the messages of the "Messages" category.

use crate::common::{Outcome, Scratch, tunnelvis};

/// The one `tunnelvis: error:` line of a failed run (asserting there is exactly one).
fn error_line(r: &Outcome) -> &str {
    assert!(!r.ok, "expected a failure; stderr: {}", r.stderr);
    let lines: Vec<&str> = r
        .stderr
        .lines()
        .filter(|l| l.starts_with("tunnelvis: error:") || l.starts_with("error:"))
        .collect();
    assert_eq!(lines.len(), 1, "one error line: {}", r.stderr);
    lines[0]
}

/// Run `tunnelvis ARGS` in `dir`.
fn run(dir: &Scratch, args: &[&str]) -> Outcome {
    tunnelvis(Some(&dir.0), args, None)
}

fn no_temporaries(dir: &Scratch) {
    let left: Vec<String> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tunnelvis-"))
        .collect();
    assert!(left.is_empty(), "temporaries left: {left:?}");
}

fn vti(extent: &str, n: usize) -> Vec<u8> {
    let values = vec!["1"; n].join(" ");
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"0.1\" byte_order=\"LittleEndian\">\n\
         <ImageData WholeExtent=\"{extent}\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n\
         <Piece Extent=\"{extent}\"><PointData Scalars=\"d\">\n\
         <DataArray type=\"Float32\" Name=\"d\" format=\"ascii\">{values}</DataArray>\n\
         </PointData></Piece></ImageData></VTKFile>\n"
    )
    .into_bytes()
}

#[test]
fn frames_of_different_sizes_replace_no_frame() {
    let dir = Scratch::new("hostile-frames");
    dir.write("a.vti", &vti("0 3 0 3 0 3", 64));
    dir.write("b.vti", &vti("0 3 0 3 0 3", 64));
    dir.write("c.vti", &vti("0 5 0 5 0 3", 144));
    for n in 0..3 {
        dir.write(&format!("f{n:04}.png"), b"PREVIOUS");
    }
    let r = run(
        &dir,
        &["animate", "a.vti", "b.vti", "c.vti", "-o", "f%04d.png"],
    );
    let line = error_line(&r);
    assert!(
        line.contains("frame 2") && line.contains("same dimensions"),
        "{line}"
    );
    for n in 0..3 {
        let frame = std::fs::read(dir.path(&format!("f{n:04}.png"))).unwrap();
        assert_eq!(frame, b"PREVIOUS", "frame {n} was replaced");
    }
    no_temporaries(&dir);
    // the same frames of one size are all written
    dir.write("c.vti", &vti("0 3 0 3 0 3", 64));
    let r = run(
        &dir,
        &["animate", "a.vti", "b.vti", "c.vti", "-o", "f%04d.png"],
    );
    assert!(r.ok, "{}", r.stderr);
    for n in 0..3 {
        let frame = std::fs::read(dir.path(&format!("f{n:04}.png"))).unwrap();
        assert!(frame.starts_with(b"\x89PNG"), "frame {n} not written");
    }
    no_temporaries(&dir);
}

#[test]
fn a_frame_path_that_is_a_directory_is_refused_before_any_work() {
    let dir = Scratch::new("hostile-frame-dir");
    dir.write("f0000.png", b"PREVIOUS");
    std::fs::create_dir(dir.path("f0002.png")).unwrap();
    let r = run(
        &dir,
        &[
            "animate",
            "--synthetic",
            "sphere",
            "--size",
            "8",
            "--frame-count",
            "4",
            "-o",
            "f%04d.png",
        ],
    );
    let line = error_line(&r);
    assert!(line.contains("f0002.png: is a directory"), "{line}");
    assert!(
        !r.stderr.contains("animate:"),
        "no frame rendered: {}",
        r.stderr
    );
    assert_eq!(std::fs::read(dir.path("f0000.png")).unwrap(), b"PREVIOUS");
    assert!(!dir.path("f0001.png").exists());
    no_temporaries(&dir);
}

#[test]
fn a_raw_whose_header_cannot_be_written_keeps_the_previous_raw() {
    let dir = Scratch::new("hostile-nhdr");
    dir.write("in.raw", &[0u8; 256]);
    dir.write("o.raw", b"PREVIOUS");
    std::fs::create_dir(dir.path("o.nhdr")).unwrap();
    let r = run(
        &dir,
        &["convert", "in.raw", "--dims", "4,4,4", "-o", "o.raw"],
    );
    let line = error_line(&r);
    assert!(line.contains("o.nhdr: is a directory"), "{line}");
    assert_eq!(std::fs::read(dir.path("o.raw")).unwrap(), b"PREVIOUS");
    no_temporaries(&dir);
    // both parts are written together
    std::fs::remove_dir(dir.path("o.nhdr")).unwrap();
    let r = run(
        &dir,
        &["convert", "in.raw", "--dims", "4,4,4", "-o", "o.raw"],
    );
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(std::fs::read(dir.path("o.raw")).unwrap().len(), 256);
    let header = std::fs::read_to_string(dir.path("o.nhdr")).unwrap();
    assert!(
        header.starts_with("NRRD") && header.contains("o.raw"),
        "{header}"
    );
}

#[test]
fn view_pages_with_a_directory_for_a_page_replace_nothing() {
    let dir = Scratch::new("hostile-pages");
    let stream = std::fs::read(crate::common::fixture("protocol/gnuplot/lines.tek")).unwrap();
    dir.write("s.tek", &stream);
    dir.write("o.png", b"PREVIOUS");
    std::fs::create_dir_all(dir.path("p/page-0001.png")).unwrap();
    let r = run(&dir, &["view", "s.tek", "--pages", "p", "-o", "o.png"]);
    let line = error_line(&r);
    assert!(line.contains("page-0001.png"), "{line}");
    assert_eq!(std::fs::read(dir.path("o.png")).unwrap(), b"PREVIOUS");
    no_temporaries(&dir);
}

#[test]
fn a_negative_number_for_a_positive_flag_names_the_flag() {
    let dir = Scratch::new("hostile-negative");
    for (flag, args) in [
        (
            "--nx -5",
            &["contour", "t.csv", "--nx", "-5", "-o", "o.png"][..],
        ),
        (
            "--zoom -1",
            &[
                "volume",
                "--synthetic",
                "sphere",
                "--zoom",
                "-1",
                "-o",
                "o.png",
            ],
        ),
        (
            "--baud -9600",
            &["send", "s.tek", "--port", "/dev/null", "--baud", "-9600"],
        ),
        ("--buffer -1", &["term", "--pty", "--buffer", "-1"]),
    ] {
        let r = run(&dir, args);
        let line = error_line(&r);
        assert!(line.contains(flag) && line.contains("negative"), "{line}");
        assert!(!r.stderr.contains("-- -"), "clap's tip: {}", r.stderr);
    }
}

#[test]
fn limits_and_empty_files_are_stated() {
    let dir = Scratch::new("hostile-messages");
    dir.write("s.tek", b"\x1b\x0c");
    let r = run(
        &dir,
        &[
            "send",
            "s.tek",
            "--port",
            "/dev/null",
            "--timeout",
            "99999999999999s",
        ],
    );
    let line = error_line(&r);
    assert!(
        line.contains("--timeout") && line.contains("at most"),
        "{line}"
    );
    for (name, args) in [
        ("e.vti", &["info", "e.vti"][..]),
        ("e.vtk", &["convert", "e.vtk", "-o", "o.vti"]),
        (
            "e.raw",
            &["volume", "e.raw", "--dims", "4,4,4", "-o", "o.png"],
        ),
    ] {
        dir.write(name, b"");
        let r = run(&dir, args);
        let line = error_line(&r);
        assert!(line.contains(name) && line.contains("empty"), "{line}");
    }
    let r = run(
        &dir,
        &["send", "s.tek", "--port", "/dev/tunnelvis-no-such-port"],
    );
    let line = error_line(&r);
    assert!(line.contains("/dev/tunnelvis-no-such-port"), "{line}");
    let reason = line.rsplit("no-such-port: ").next().unwrap();
    assert_eq!(line.matches(reason).count(), 1, "said twice: {line}");
}

#[test]
fn flag_errors_name_their_flag_and_map_errors_their_file() {
    let dir = Scratch::new("hostile-flags");
    let r = run(
        &dir,
        &[
            "volume",
            "--synthetic",
            "sphere",
            "--size",
            "16",
            "--rotate",
            "30,20",
            "--method",
            "nearest",
            "--oversample",
            "100000",
            "-o",
            "o.png",
        ],
    );
    assert!(error_line(&r).contains("--oversample"), "{}", r.stderr);
    let mut grid = String::from("x,y,z\n");
    for j in 0..6 {
        for i in 0..6 {
            let z = if (i + j) % 2 == 1 { "1e308" } else { "-1e308" };
            grid.push_str(&format!("{},{},{z}\n", i as f64 / 5.0, j as f64 / 5.0));
        }
    }
    dir.write("g.csv", grid.as_bytes());
    let r = run(&dir, &["contour", "g.csv", "-o", "o.png"]);
    assert!(error_line(&r).contains("g.csv"), "{}", r.stderr);
    dir.write(
        "t.csv",
        b"x,y,z\n0,0,1\n1,0,2\n0,1,3\n1,1,4\n0.5,0.3,2\n0.2,0.7,3\n",
    );
    let r = run(
        &dir,
        &[
            "contour", "t.csv", "--input", "taps", "--factor", "1000000", "-o", "o.png",
        ],
    );
    assert!(error_line(&r).contains("--factor"), "{}", r.stderr);
}
