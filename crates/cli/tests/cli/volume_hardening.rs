//! `tunnelvis volume` on hostile input and flags (issue 8): bounded sizes, rejected silent
//! no-ops, outputs checked before the render, `-o -`, the shared stream summary line. Each test
//! failed before its fix (a panic, an abort, a wrapped product with exit 0, or a silent
//! acceptance).

use crate::common::{Scratch, tunnelvis};

fn volume(dir: &Scratch, args: &[&str]) -> crate::common::Outcome {
    let mut all = vec!["volume"];
    all.extend_from_slice(args);
    tunnelvis(Some(&dir.0), &all, None)
}

fn fails(dir: &Scratch, args: &[&str]) -> String {
    let out = volume(dir, args);
    assert!(!out.ok, "tunnelvis volume {args:?} should fail");
    assert!(
        !out.stderr.contains("panicked"),
        "{args:?} panicked: {}",
        out.stderr
    );
    out.stderr
}

#[test]
fn raw_byte_count_overflow_is_an_error_not_a_panic() {
    let dir = Scratch::new("raw_overflow");
    dir.write("empty.raw", b"");
    let e = fails(
        &dir,
        &[
            "empty.raw",
            "--dims",
            "2147483648,2147483648,1",
            "-o",
            "x.png",
        ],
    );
    assert!(e.contains("overflows 64 bits"), "{e}");
}

#[test]
fn size_flags_are_bounded() {
    let dir = Scratch::new("size_flags");
    // 67108865 × 64 wrapped to a 64×64 image with exit 0.
    let e = fails(
        &dir,
        &[
            "--synthetic",
            "none",
            "--size",
            "8",
            "--zoom",
            "67108865",
            "-o",
            "x.png",
        ],
    );
    assert!(e.contains("--zoom") && e.contains("1024"), "{e}");
    for zoom in ["--zoom=0", "--zoom=-3"] {
        let e = fails(
            &dir,
            &["--synthetic", "none", "--size", "8", zoom, "-o", "x.png"],
        );
        assert!(e.contains("--zoom"), "{e}");
    }
    let e = fails(
        &dir,
        &[
            "--synthetic",
            "sphere",
            "--size",
            "4294967296",
            "-o",
            "x.png",
        ],
    );
    assert!(e.contains("--size") && e.contains("512"), "{e}");
    // A zoom within bounds whose picture exceeds the viewport limit fails before rendering.
    let e = fails(
        &dir,
        &[
            "--synthetic",
            "none",
            "--size",
            "64",
            "--zoom",
            "1000",
            "-o",
            "x.png",
        ],
    );
    assert!(e.contains("32768"), "{e}");
    let e = fails(
        &dir,
        &[
            "--synthetic",
            "none",
            "--size",
            "64",
            "--zoom",
            "20",
            "-o",
            "x.tek",
        ],
    );
    assert!(e.contains("1280×1024"), "{e}");
    assert!(!dir.path("x.png").exists() && !dir.path("x.tek").exists());
}

#[test]
fn options_that_would_do_nothing_are_rejected() {
    let dir = Scratch::new("silent_options");
    let plume = ["--synthetic", "sphere", "--size", "8", "-o", "x.png"];
    for (flag, value) in [
        ("--pack", "0"),
        ("--sentinel", "NaN"),
        ("--solid-value", "nan"),
        ("--obstacle-threshold", "NaN"),
    ] {
        let mut args = plume.to_vec();
        args.extend([flag, value]);
        let e = fails(&dir, &args);
        assert!(e.contains(flag), "{flag} {value}: {e}");
    }
    // A sentinel on a VTK file was silently ignored.
    let vtk = dir.write(
        "t.vtk",
        b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 1 1\nPOINT_DATA 2\nSCALARS d float\nLOOKUP_TABLE default\n1 255\n",
    );
    let e = fails(&dir, &[&vtk, "--sentinel", "255", "-o", "x.png"]);
    assert!(e.contains("--sentinel") && e.contains("raw"), "{e}");
}

#[test]
fn a_directory_input_is_named_as_such() {
    let dir = Scratch::new("dir_input");
    std::fs::create_dir_all(dir.path("vol")).unwrap();
    let e = fails(&dir, &["vol", "--dims", "16,16,16", "-o", "x.png"]);
    assert!(
        e.contains("is a directory") && !e.contains("4096 bytes"),
        "{e}"
    );
}

#[test]
fn vti_without_end_tag_and_overflowing_floats_are_errors() {
    let dir = Scratch::new("vti_silent");
    let good = "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\">\n<ImageData WholeExtent=\"0 1 0 0 0 0\">\n<Piece Extent=\"0 1 0 0 0 0\">\n<PointData Scalars=\"d\"><DataArray type=\"Float64\" Name=\"d\" format=\"ascii\">1 VALUE</DataArray></PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n";
    dir.write("ok.vti", good.replace("VALUE", "2").as_bytes());
    assert!(volume(&dir, &["ok.vti", "-o", "ok.png"]).ok);
    let cut = good.replace("VALUE", "2").replace("</VTKFile>\n", "");
    dir.write("cut.vti", cut.as_bytes());
    let e = fails(&dir, &["cut.vti", "-o", "x.png"]);
    assert!(e.contains("cut.vti") && e.contains("</VTKFile>"), "{e}");
    // 1e39 does not fit f32: it used to become +∞, an obstacle.
    dir.write("big.vti", good.replace("VALUE", "1e39").as_bytes());
    let e = fails(&dir, &["big.vti", "-o", "x.png"]);
    assert!(
        e.contains("big.vti") && e.contains("too large for f32"),
        "{e}"
    );
    let vtk = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 1 1\nPOINT_DATA 2\nSCALARS d double\nLOOKUP_TABLE default\n1 1e39\n";
    dir.write("big.vtk", vtk.as_bytes());
    let e = fails(&dir, &["big.vtk", "-o", "x.png"]);
    assert!(
        e.contains("big.vtk: line 8") && e.contains("too large for f32"),
        "{e}"
    );
}

#[test]
fn huge_declared_grids_fail_without_allocating() {
    let dir = Scratch::new("huge_grids");
    // ~300 bytes declaring 2³²−2 × 2³²−2 × 2 samples (≈ 3·10¹⁹ bytes): aborted on allocation.
    let vti = "<VTKFile type=\"ImageData\">\n<ImageData WholeExtent=\"0 4294967293 0 4294967293 0 1\">\n<Piece Extent=\"0 4294967293 0 4294967293 0 1\">\n<PointData><DataArray type=\"Float32\" Name=\"d\" format=\"ascii\">1 2 3</DataArray></PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n";
    dir.write("huge.vti", vti.as_bytes());
    let e = fails(&dir, &["huge.vti", "-o", "x.png"]);
    assert!(e.contains("huge.vti"), "{e}");
    let e_small = "<VTKFile type=\"ImageData\">\n<ImageData WholeExtent=\"0 99999 0 99999 0 9999\">\n<Piece Extent=\"0 99999 0 99999 0 9999\">\n<PointData><DataArray type=\"Float32\" Name=\"d\" format=\"ascii\">1 2 3</DataArray></PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n";
    dir.write("big.vti", e_small.as_bytes());
    let e = fails(&dir, &["big.vti", "-o", "x.png"]);
    assert!(e.contains("big.vti") && e.contains("3 values"), "{e}");
    let vtk = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 4000000000 4000000000 1\nPOINT_DATA 2\nSCALARS d float\nLOOKUP_TABLE default\n1 2\n";
    dir.write("huge.vtk", vtk.as_bytes());
    let e = fails(&dir, &["huge.vtk", "-o", "x.png"]);
    assert!(
        e.contains("huge.vtk: line 5") && e.contains("can hold"),
        "{e}"
    );
}

#[test]
fn output_is_checked_before_the_input_and_the_render() {
    let dir = Scratch::new("output_first");
    // The input does not even exist: the output error must come first.
    let e = fails(&dir, &["missing.raw", "--dims", "2,2,2", "-o", "x.jpg"]);
    assert!(e.contains("x.jpg") && e.contains(".png, .tek"), "{e}");
    let e = fails(
        &dir,
        &["missing.raw", "--dims", "2,2,2", "-o", "nofolder/x.png"],
    );
    assert!(e.contains("does not exist"), "{e}");
    let e = fails(&dir, &["missing.raw", "--dims", "2,2,2", "-o", "-"]);
    assert!(e.contains("missing.raw"), "{e}"); // -o - is a .tek stream: accepted
    for bad in [
        vec!["--screen", "-o", "x.tek"],
        vec!["--bits", "16", "-o", "x.tek"],
        vec!["--bits", "16", "--screen", "-o", "x.png"],
    ] {
        let mut args = vec!["missing.raw", "--dims", "2,2,2"];
        args.extend(bad.iter().copied());
        let e = fails(&dir, &args);
        assert!(
            e.contains("--screen") || e.contains("--bits"),
            "{bad:?}: {e}"
        );
    }
}

#[test]
fn failed_render_keeps_the_previous_output() {
    let dir = Scratch::new("atomic");
    dir.write("old.png", b"previous");
    dir.write("short.raw", &[0u8; 12]);
    fails(&dir, &["short.raw", "--dims", "2,2,2", "-o", "old.png"]);
    assert_eq!(std::fs::read(dir.path("old.png")).unwrap(), b"previous");
    // No temporary file is left beside it.
    let names: Vec<String> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
}

#[test]
fn synced_and_unsynced_outputs_are_the_same_file_and_leave_no_temporary() {
    let dir = Scratch::new("fsync");
    let render = |name: &str, sync: Option<&str>| {
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_tunnelvis"));
        cmd.current_dir(&dir.0).args([
            "volume",
            "--synthetic",
            "sphere",
            "--size",
            "24",
            "-o",
            name,
        ]);
        cmd.env_remove("TUNNELVIS_FSYNC");
        if let Some(v) = sync {
            cmd.env("TUNNELVIS_FSYNC", v);
        }
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read(dir.path(name)).unwrap()
    };
    let plain = render("plain.png", None);
    assert_eq!(render("synced.png", Some("1")), plain);
    assert_eq!(render("zero.png", Some("0")), plain);
    // Replacing an existing file works in both modes.
    assert_eq!(render("plain.png", Some("1")), plain);
    let names: Vec<String> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
    assert_eq!(names.len(), 3, "{names:?}");
    // The variable is documented where a user looks.
    let help = std::process::Command::new(env!("CARGO_BIN_EXE_tunnelvis"))
        .arg("--help")
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&help.stdout).contains("TUNNELVIS_FSYNC=1"));
}

#[test]
fn tek_to_standard_output_equals_the_file_and_prints_the_summary() {
    let dir = Scratch::new("tek_stdout");
    let args = ["--synthetic", "sphere", "--size", "12", "--zoom", "2"];
    let mut file_args = args.to_vec();
    file_args.extend(["-o", "s.tek"]);
    let to_file = volume(&dir, &file_args);
    assert!(to_file.ok, "{}", to_file.stderr);
    let bytes = std::fs::read(dir.path("s.tek")).unwrap();
    let mut pipe_args = args.to_vec();
    pipe_args.extend(["-o", "-"]);
    let to_stdout = volume(&dir, &pipe_args);
    assert!(to_stdout.ok, "{}", to_stdout.stderr);
    assert_eq!(to_stdout.stdout.as_bytes(), &bytes[..]);
    let summary = to_file
        .stderr
        .lines()
        .find(|l| l.starts_with("stream: "))
        .unwrap_or_else(|| panic!("no summary line in {}", to_file.stderr));
    assert!(
        summary.starts_with(&format!("stream: {} bytes, ", bytes.len()))
            && summary.contains(" commands; ")
            && summary.contains(" s at 9600 baud, ")
            && summary.ends_with(" s at 38400 baud"),
        "{summary}"
    );
    assert!(to_stdout.stderr.contains(summary), "{}", to_stdout.stderr);
}

#[test]
fn tek_colour_mode_defaults_to_rgb_percent() {
    let dir = Scratch::new("tek_colour");
    let base = ["--synthetic", "none", "--size", "8", "--zoom", "1"];
    let transcript = |tek: &str| {
        let out = tunnelvis(Some(&dir.0), &["transcript", tek], None);
        assert!(out.ok, "{}", out.stderr);
        out.stdout
    };
    let mut args = base.to_vec();
    args.extend(["-o", "default.tek"]);
    assert!(volume(&dir, &args).ok);
    let mut args = base.to_vec();
    args.extend(["-o", "machine.tek", "--color-coordinates", "machine"]);
    assert!(volume(&dir, &args).ok);
    let default = transcript("default.tek");
    let machine = transcript("machine.tek");
    let mode = |t: &str| {
        t.lines()
            .find(|l| l.contains("SET COLOR MODE"))
            .map(str::to_string)
            .unwrap_or_else(|| panic!("no colour mode command in {t}"))
    };
    assert_ne!(mode(&default), mode(&machine));
    assert!(
        mode(&default).starts_with("TM SET COLOR MODE 1 "),
        "{}",
        mode(&default)
    );
    assert!(
        mode(&machine).starts_with("TM SET COLOR MODE 4 "),
        "{}",
        mode(&machine)
    );
}
