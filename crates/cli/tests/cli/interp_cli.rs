//! End-to-end tests of `tunnelvis grid` and `tunnelvis refine` (report §2.1–2.2).

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tunnelvis"))
}

fn real_data(rel: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/data/")).join(rel)
}

fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/interp/"
    ))
    .join(rel)
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tunnelvis-interp-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn run_ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stderr).unwrap()
}

fn run_err(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(!out.status.success(), "unexpectedly succeeded");
    String::from_utf8(out.stderr).unwrap()
}

#[test]
fn onera_upper_surface_from_csv_and_tecplot_agree() {
    let a = tmp("onera_csv.csv");
    let b = tmp("onera_tec.csv");
    let msg = run_ok(
        bin()
            .arg("grid")
            .arg(real_data("onera_m6_test2308_cp.csv"))
            .arg("-o")
            .arg(&a)
            .args([
                "--z",
                "cp",
                "--filter",
                "surface=upper",
                "--nx",
                "21",
                "--ny",
                "11",
            ]),
    );
    assert!(msg.contains("185 samples"), "{msg}");
    run_ok(
        bin()
            .arg("grid")
            .arg(real_data("ONERAb114.tec"))
            .arg("-o")
            .arg(&b)
            .args([
                "--x", "X/L", "--y", "Y/b", "--z", "Cp", "--filter", "Z/L>=0", "--nx", "21",
                "--ny", "11",
            ]),
    );
    let (ta, tb) = (
        std::fs::read_to_string(&a).unwrap(),
        std::fs::read_to_string(&b).unwrap(),
    );
    // the value column keeps the name each input gives it; the nodes are the same
    assert_eq!(
        ta.split_once('\n').unwrap().1,
        tb.split_once('\n').unwrap().1
    );
    assert_eq!(tb.lines().next(), Some("x,y,Cp"));
    let lines: Vec<&str> = ta.lines().collect();
    assert_eq!(lines[0], "x,y,cp");
    assert_eq!(lines.len(), 1 + 21 * 11);
    // x fastest: the second row has the first y and the second x.
    assert!(lines[2].ends_with(&format!(
        ",{},{}",
        0.2,
        lines[2].rsplit(',').next().unwrap()
    )));
    // Cp of the real wing lies within the measured range wherever a value exists.
    for l in &lines[1..] {
        let z = l.rsplit(',').next().unwrap();
        if z != "NaN" {
            let v: f64 = z.parse().unwrap();
            assert!((-2.0..=1.5).contains(&v), "{l}");
        }
    }
    let revised = tmp("onera_1996.csv");
    let msg = run_ok(
        bin()
            .arg("grid")
            .arg(real_data("onera_m6_test2308_cp.csv"))
            .arg("-o")
            .arg(&revised)
            .args([
                "--z",
                "cp",
                "--filter",
                "surface=upper",
                "--nx",
                "21",
                "--ny",
                "11",
                "--method",
                "akima1996",
            ]),
    );
    assert!(msg.contains("185 samples"), "{msg}");
    assert_ne!(std::fs::read_to_string(&revised).unwrap(), ta);
    let fine = tmp("onera_fine.csv");
    let msg = run_ok(
        bin()
            .arg("refine")
            .arg(&a)
            .arg("-o")
            .arg(&fine)
            .args(["--factor", "4"]),
    );
    assert!(msg.contains("21×11 → 81×41"), "{msg}");
    assert_eq!(
        std::fs::read_to_string(&fine).unwrap().lines().count(),
        1 + 81 * 41
    );
}

/// `tunnelvis grid taps_small.csv -o OUT --z cp --filter surface=upper EXTRA…`.
fn grid_small_taps(out: &Path, extra: &[&str]) -> String {
    run_ok(
        bin()
            .arg("grid")
            .arg(fixture("taps_small.csv"))
            .arg("-o")
            .arg(out)
            .args(["--z", "cp", "--filter", "surface=upper"])
            .args(extra),
    )
}

#[test]
fn grid_reproduces_taps_and_extrapolates_on_request() {
    let out = tmp("small.csv");
    grid_small_taps(&out, &["--nx", "5", "--ny", "5"]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("\n0.5,0.5,-0.6\n"), "{text}");
    assert!(text.contains("\n0.25,0.75,-0.2\n"));
    assert!(text.contains("\n1,1,0.2\n"));
    assert!(!text.contains("NaN"));
    let wide = tmp("wide.csv");
    let wider_than_the_taps = [
        "--nx",
        "9",
        "--ny",
        "9",
        "--xrange=-0.5:1.5",
        "--yrange",
        "0:1",
    ];
    let msg = grid_small_taps(&wide, &wider_than_the_taps);
    assert!(
        msg.contains("0 extrapolated") && !msg.contains(" 0 without value"),
        "{msg}"
    );
    let msg = grid_small_taps(
        &wide,
        &[&wider_than_the_taps[..], &["--extrapolate"]].concat(),
    );
    assert!(msg.contains(" 0 without value"), "{msg}");
}

#[test]
fn errors_name_the_problem() {
    // duplicate position (upper and lower tap at 0.5, 0.5) without a filter
    let out = tmp("dup.csv");
    let e = run_err(
        bin()
            .arg("grid")
            .arg(fixture("taps_small.csv"))
            .arg("-o")
            .arg(&out)
            .args(["--z", "cp"]),
    );
    assert!(
        e.contains("duplicate point")
            && e.contains("taps_small.csv:7")
            && e.contains("taps_small.csv:10"),
        "{e}"
    );
    run_ok(
        bin()
            .arg("grid")
            .arg(fixture("taps_small.csv"))
            .arg("-o")
            .arg(&out)
            .args(["--z", "cp", "--merge-duplicates"]),
    );
    let e = run_err(
        bin()
            .arg("grid")
            .arg(fixture("taps_small.csv"))
            .arg("-o")
            .arg(&out)
            .args(["--z", "pressure"]),
    );
    assert!(e.contains("no column named \"pressure\""), "{e}");
    let e = run_err(
        bin()
            .arg("grid")
            .arg(fixture("taps_small.csv"))
            .arg("-o")
            .arg(&out)
            .args([
                "--z",
                "cp",
                "--filter",
                "surface=upper",
                "--method",
                "akima1996",
            ]),
    );
    assert!(e.contains("needs at least 10"), "{e}");
    let bad = tmp("bad.csv");
    std::fs::write(&bad, "x,y,z\n0,0,1\n1,0,2\n0,1,oops\n").unwrap();
    let e = run_err(bin().arg("grid").arg(&bad).arg("-o").arg(&out));
    assert!(e.contains("bad.csv:4:5:"), "{e}");
    let holes = tmp("holes.csv");
    std::fs::write(&holes, "x,y,z\n0,0,1\n1,0,2\n0,1,3\n").unwrap();
    let e = run_err(bin().arg("refine").arg(&holes).arg("-o").arg(&out));
    assert!(e.contains("node (x = 1, y = 1) is missing"), "{e}");
    let e = run_err(
        bin()
            .arg("grid")
            .arg(fixture("taps_small.csv"))
            .arg("-o")
            .arg(&out)
            .args(["--z", "cp", "--filter", "surface=upper", "--xrange", "3:1"]),
    );
    assert!(e.contains("--xrange"), "{e}");
}

/// Writes Franke's F1 on `n` + 4 scattered points as a tap CSV.
fn franke_taps(path: &Path, n: usize) -> interp::Samples {
    let pts = interp::franke::scattered_points(n, 1);
    let mut text = String::from("x,y,z\n");
    let mut s = Vec::new();
    for &(x, y) in &pts {
        let z = interp::franke::franke(1, x, y);
        text.push_str(&format!("{x:?},{y:?},{z:?}\n"));
        s.push(interp::Sample { x, y, z });
    }
    std::fs::write(path, text).unwrap();
    interp::Samples::new(s).unwrap()
}

/// `tunnelvis SUBCOMMAND INPUT -o OUTPUT EXTRA…`.
fn on(subcommand: &str, input: &Path, output: &Path, extra: &[&str]) -> Command {
    let mut c = bin();
    c.arg(subcommand)
        .arg(input)
        .arg("-o")
        .arg(output)
        .args(extra);
    c
}

/// `grid --method rbf` writes exactly the library's grid (the same bits), names its patches in
/// the summary, and `--limit` is refused for the Akima methods.
#[test]
fn grid_method_rbf_writes_the_library_grid() {
    let taps = tmp("franke_taps.csv");
    let samples = franke_taps(&taps, 300);
    let out = tmp("franke_rbf.csv");
    let size = ["--nx", "37", "--ny", "29"];
    let msg = run_ok(&mut on(
        "grid",
        &taps,
        &out,
        &[&size[..], &["--method", "rbf"]].concat(),
    ));
    let rbf = interp::RbfInterpolant::new(&samples, interp::RbfOptions::default()).unwrap();
    let (g, report) = rbf
        .grid(
            interp::linspace(0.0, 1.0, 37),
            interp::linspace(0.0, 1.0, 29),
        )
        .unwrap();
    assert!(
        msg.contains(&format!(
            "304 samples (304 distinct, {} patches)",
            report.patches
        )),
        "{msg}"
    );
    assert!(!msg.contains("warning"), "smooth data do not ring: {msg}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text, interp::csv::grid_to_csv_named(&g, "z"));
    let limited = tmp("franke_rbf_limited.csv");
    let args = [&size[..], &["--method", "rbf", "--limit"]].concat();
    run_ok(&mut on("grid", &taps, &limited, &args));
    assert_ne!(std::fs::read_to_string(&limited).unwrap(), text);
    let e = run_err(&mut on("grid", &taps, &tmp("x.csv"), &["--limit"]));
    assert!(e.contains("--limit applies to --method rbf only"), "{e}");
}

/// `contour` and `mesh` take `--method rbf` from taps end to end on the real ONERA taps; the
/// rings between its stations are reported on stderr, and a collinear tap file is a clear error.
#[test]
fn contour_and_mesh_from_taps_with_rbf() {
    let onera = real_data("onera_m6_test2308_cp.csv");
    let args = ["--z", "cp", "--filter", "surface=upper", "--method", "rbf"];
    let png = tmp("onera_rbf_contour.png");
    let msg = run_ok(&mut on("contour", &onera, &png, &args));
    assert!(
        msg.contains("41x41 rbf grid of the taps → 321x321"),
        "{msg}"
    );
    assert!(
        msg.contains("warning") && msg.contains("ring between widely spaced taps"),
        "{msg}"
    );
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (1280, 1024));
    let mesh = tmp("onera_rbf_mesh.png");
    run_ok(&mut on("mesh", &onera, &mesh, &args));
    assert!(image::open(&mesh).is_ok());
    let line = tmp("collinear.csv");
    std::fs::write(&line, "x,y,z\n0,0,1\n1,1,2\n2,2,3\n3,3,4\n").unwrap();
    let e = run_err(&mut on("grid", &line, &tmp("y.csv"), &["--method", "rbf"]));
    assert!(
        e.contains("collinear.csv") && e.contains("collinear"),
        "{e}"
    );
}
