//! `--mpi` under `mpirun` (issue 14): the composed picture of `volume --mpi` and the movie of
//! `animate --mpi` are byte for byte what the single-process commands write, for several rank
//! counts (more ranks than cores: `--oversubscribe`; more ranks than bricks: idle ranks).
//!
//! Needs Open MPI (`mpirun`) and a build with the `mpi` feature:
//! `cargo test -p tunnelvis --features mpi --test mpi_cli` (`.ci/run` installs Open MPI).

use std::process::Command;

use crate::common::{Scratch, tunnelvis};

/// Run `mpirun -np N tunnelvis ARGS` in `dir` (oversubscribed, allowed as root, no ssh: every
/// rank runs on this machine); returns stderr, panicking on failure.
fn mpirun(dir: &Scratch, ranks: usize, args: &[&str]) -> String {
    let out = Command::new("mpirun")
        .current_dir(&dir.0)
        .args(["--oversubscribe", "-np", &ranks.to_string()])
        .arg(env!("CARGO_BIN_EXE_tunnelvis"))
        .args(args)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_plm_rsh_agent", "")
        // two rayon threads per rank at most: the test machine has few cores
        .env("RAYON_NUM_THREADS", "2")
        .output()
        .expect("spawn mpirun (install Open MPI: apt-get install openmpi-bin)");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "mpirun -np {ranks} tunnelvis {args:?} failed: {stderr}"
    );
    stderr
}

fn single(dir: &Scratch, args: &[&str]) -> String {
    let out = tunnelvis(Some(&dir.0), args, None);
    assert!(out.ok, "tunnelvis {args:?} failed: {}", out.stderr);
    out.stderr
}

fn read(dir: &Scratch, name: &str) -> Vec<u8> {
    std::fs::read(dir.path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// 48×40×300 f32 (5 z-bricks, the last of 44 planes): densities varying with position, solid
/// blocks in several bricks (so columns stop in different bricks, seen from either end), a
/// slab straddling the brick boundary at k = 128 and a few columns solid at k = 0 and k = 299.
const DIMS: &str = "48,40,300";

fn deep_volume() -> Vec<u8> {
    let (nx, ny, nz) = (48usize, 40usize, 300usize);
    let mut out = Vec::with_capacity(nx * ny * nz * 4);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let solid = ((6..14).contains(&i) && (5..12).contains(&j) && (40..60).contains(&k))
                    || ((20..30).contains(&i) && (18..30).contains(&j) && (120..136).contains(&k))
                    || ((34..44).contains(&i) && (8..20).contains(&j) && (250..262).contains(&k))
                    || (i + j) % 97 == 3 && (k == 0 || k == nz - 1)
                    || (i - i % 8 + 3 * j) % 61 == 5 && k == 199;
                let d = if solid {
                    f32::INFINITY
                } else {
                    ((i * 7 + j * 13 + k * 3) % 23) as f32 * 0.75 + (k % 64) as f32 * 0.01
                };
                out.extend_from_slice(&d.to_le_bytes());
            }
        }
    }
    out
}

#[test]
fn volume_composed_over_ranks_equals_single_process_byte_for_byte() {
    let dir = Scratch::new("volume");
    dir.write("deep.raw", &deep_volume());
    // (view, extra flags): the A3 option composes B too; -z puts the short brick in front
    let cases: [(&str, &[&str]); 6] = [
        ("z", &[]),
        ("-z", &["--return-attenuation"]),
        ("z", &["--fractional-planes", "--facets", "s"]),
        ("x", &[]),
        ("-y", &[]),
        ("-x", &["--return-attenuation"]),
    ];
    for (case, (view, extra)) in cases.iter().enumerate() {
        let axis = format!("--view-axis={view}");
        for ext in ["png", "tek"] {
            let reference = format!("single-{case}.{ext}");
            let mut args = vec!["volume", "deep.raw", "--dims", DIMS, &axis, "--zoom", "1"];
            args.extend_from_slice(extra);
            if ext == "png" {
                // 16-bit greys: a rounding difference in the composition shows
                args.extend(["--bits", "16"]);
            }
            let mut a = args.clone();
            a.extend(["-o", &reference]);
            single(&dir, &a);
            // 1, 2 and 4 ranks on every case; 3 and 7 (two idle ranks: 5 bricks) on the first
            let counts: &[usize] = if case == 0 { &[1, 2, 3, 4, 7] } else { &[2, 4] };
            for &np in counts {
                let name = format!("mpi{np}-{case}.{ext}");
                let mut a = args.clone();
                a.extend(["-o", &name, "--mpi"]);
                let stderr = mpirun(&dir, np, &a);
                assert!(
                    stderr.contains(&format!("volume --mpi: {np} ranks over 5 z-bricks")),
                    "{stderr}"
                );
                assert!(
                    read(&dir, &reference) == read(&dir, &name),
                    "view {view} {extra:?} .{ext}: {np} ranks differ from the single process"
                );
            }
        }
    }
}

#[test]
fn rotated_volume_composed_over_ranks_equals_single_process_byte_for_byte() {
    let dir = Scratch::new("rotated");
    dir.write("deep.raw", &deep_volume());
    // (flags, rank counts): rays toward +k (7 ranks: two own no brick), toward −k (with A3),
    // along a face (w_z = 0) and a finer ray spacing with anisotropic voxels
    let cases: [(&[&str], &[usize]); 4] = [
        (&["--rotate", "30,20"], &[2, 3, 4, 7]),
        (
            &["--view-dir", "0.3,-0.2,1", "--return-attenuation"],
            &[2, 3, 4],
        ),
        (&["--view-dir", "1,0,0"], &[3]),
        (
            &[
                "--rotate",
                "-35,50,10",
                "--ray-spacing",
                "0.75",
                "--spacing",
                "1,0.5,2",
                "--obstacle-light",
                "source",
            ],
            &[2, 4],
        ),
    ];
    let summary = |s: &str| {
        s.lines()
            .find(|l| l.starts_with("volume 48×40×300:"))
            .and_then(|l| l.split(", rendered in").next())
            .map(str::to_string)
    };
    for (case, (extra, counts)) in cases.iter().enumerate() {
        for ext in ["png", "tek"] {
            let reference = format!("single-{case}.{ext}");
            let mut args = vec![
                "volume", "deep.raw", "--dims", DIMS, "--zoom", "1", "--method", "exact",
            ];
            args.extend_from_slice(extra);
            if ext == "png" {
                args.extend(["--bits", "16"]);
            }
            let mut a = args.clone();
            a.extend(["-o", &reference]);
            let one = single(&dir, &a);
            for &np in counts.iter() {
                let name = format!("mpi{np}-{case}.{ext}");
                let mut a = args.clone();
                a.extend(["-o", &name, "--mpi"]);
                let stderr = mpirun(&dir, np, &a);
                assert!(
                    stderr.contains(&format!(
                        "volume --mpi: {np} ranks over 5 z-bricks of 64 planes"
                    )) && stderr.contains("rotated exact view"),
                    "{stderr}"
                );
                // the same summary line up to the time
                assert_eq!(summary(&stderr), summary(&one));
                assert!(summary(&one).is_some(), "{one}");
                assert!(
                    read(&dir, &reference) == read(&dir, &name),
                    "{extra:?} .{ext}: {np} ranks differ from the single process"
                );
            }
        }
    }
}

/// `--method shear-warp` (and `auto`, the default, choosing it) over the ranks: slabs of the
/// principal axis (k both ways, i), the same bytes as the single process for any rank count.
#[test]
fn shear_warp_volume_over_ranks_equals_single_process_byte_for_byte() {
    let dir = Scratch::new("shear-warp");
    dir.write("deep.raw", &deep_volume());
    let cases: [(&[&str], &[usize], &str); 4] = [
        (
            &["--rotate", "30,20", "--method", "shear-warp"],
            &[2, 3, 4, 7],
            "k",
        ),
        (
            &["--view-dir", "0.3,-0.2,-1", "--method", "shear-warp"],
            &[3],
            "k",
        ),
        (
            &["--rotate", "70,10", "--method", "shear-warp"],
            &[2, 3],
            "i",
        ),
        (&["--rotate", "35,25"], &[2, 4], "k"),
    ];
    let summary = |s: &str| {
        s.lines()
            .find(|l| l.starts_with("volume 48×40×300:"))
            .and_then(|l| l.split(", rendered in").next())
            .map(str::to_string)
    };
    for (case, (extra, counts, axis)) in cases.iter().enumerate() {
        let reference = format!("sw-single-{case}.png");
        let mut args = vec![
            "volume", "deep.raw", "--dims", DIMS, "--zoom", "1", "--bits", "16",
        ];
        args.extend_from_slice(extra);
        let mut a = args.clone();
        a.extend(["-o", &reference]);
        let one = single(&dir, &a);
        assert!(one.contains("(shear-warp"), "{one}");
        for &np in counts.iter() {
            let name = format!("sw-mpi{np}-{case}.png");
            let mut a = args.clone();
            a.extend(["-o", &name, "--mpi"]);
            let stderr = mpirun(&dir, np, &a);
            assert!(
                stderr.contains(&format!("volume --mpi: {np} ranks over the {axis}-bricks"))
                    && stderr.contains("shear-warp view"),
                "{stderr}"
            );
            assert_eq!(summary(&stderr), summary(&one));
            assert!(
                read(&dir, &reference) == read(&dir, &name),
                "{extra:?}: {np} ranks differ from the single process"
            );
        }
    }
}

#[test]
fn volume_with_more_ranks_than_columns_of_a_strip() {
    // A 3×2×130 volume has 6 columns and 3 bricks: with 8 ranks most strips are empty and
    // most ranks own no brick.
    let dir = Scratch::new("tiny");
    let mut bytes = Vec::new();
    for k in 0..130usize {
        for n in 0..6usize {
            let d = if n == 4 && k == 70 {
                f32::INFINITY
            } else {
                ((n + k) % 5) as f32
            };
            bytes.extend_from_slice(&d.to_le_bytes());
        }
    }
    dir.write("tiny.raw", &bytes);
    let args = ["volume", "tiny.raw", "--dims", "3,2,130", "--zoom", "1"];
    let mut a = args.to_vec();
    a.extend(["-o", "single.png"]);
    single(&dir, &a);
    let mut a = args.to_vec();
    a.extend(["-o", "mpi.png", "--mpi"]);
    mpirun(&dir, 8, &a);
    assert_eq!(read(&dir, "single.png"), read(&dir, "mpi.png"));
}

#[test]
fn animate_frames_over_ranks_equal_single_process_byte_for_byte() {
    let dir = Scratch::new("animate");
    let base = [
        "animate",
        "--synthetic",
        "sphere",
        "--size",
        "24",
        "--frame-count",
        "7",
        "--fps",
        "12",
    ];
    for out in ["movie.gif", "movie.png", "movie.tek", "frames/%04d.png"] {
        let mut a = base.to_vec();
        let reference = format!("single-{out}");
        a.extend(["-o", &reference]);
        single(&dir, &a);
        for np in [2usize, 4] {
            let name = format!("mpi{np}-{out}");
            let mut a = base.to_vec();
            a.extend(["-o", &name, "--mpi"]);
            let stderr = mpirun(&dir, np, &a);
            assert!(
                stderr.contains(&format!("animate --mpi: {np} ranks")),
                "{stderr}"
            );
            if out.contains('%') {
                for f in 0..7 {
                    let frame = format!("{f:04}.png");
                    assert!(
                        read(&dir, &format!("single-frames/{frame}"))
                            == read(&dir, &format!("mpi{np}-frames/{frame}")),
                        "frame {f} differs with {np} ranks"
                    );
                }
            } else {
                assert!(
                    read(&dir, &reference) == read(&dir, &name),
                    "{out}: {np} ranks differ from the single process"
                );
            }
            if out.ends_with(".tek") {
                // the same summary line as the single process
                let line = |s: &str| {
                    s.lines()
                        .find(|l| l.starts_with("stream:"))
                        .map(str::to_string)
                };
                let one = single(&dir, &{
                    let mut a = base.to_vec();
                    a.extend(["-o", "again.tek"]);
                    a
                });
                assert_eq!(line(&stderr), line(&one));
            }
        }
    }
    // a part of the movie (--frames) over ranks equals the same part from one process
    let mut a = base.to_vec();
    a.extend(["--frames", "2..6", "-o", "part.gif"]);
    single(&dir, &a);
    let mut a = base.to_vec();
    a.extend(["--frames", "2..6", "-o", "mpi-part.gif", "--mpi"]);
    mpirun(&dir, 3, &a);
    assert_eq!(read(&dir, "part.gif"), read(&dir, "mpi-part.gif"));
}

#[test]
fn mpi_refuses_nearest_a_separate_light_and_bad_input_on_every_rank() {
    const RANKS: usize = 3;
    let dir = Scratch::new("refuse");
    let sphere = ["volume", "--synthetic", "sphere", "--size", "16"];
    let with = |extra: &[&'static str]| {
        let mut a = sphere.to_vec();
        a.extend_from_slice(extra);
        a
    };
    for (args, expect) in [
        (
            with(&["--rotate", "10,0,0", "--method", "nearest"]),
            "--method nearest (its resampling needs every voxel of the turned lattice on every \
             rank) is not distributed: run it without --mpi",
        ),
        (with(&["--method", "nearest"]), "--method nearest"),
        (
            with(&["--rotate", "10,0,0", "--light", "1,0,0"]),
            "a separate light (--light, --phase, --g: the light field is a sweep through the \
             whole volume from the light's side) is not distributed: run it without --mpi",
        ),
        (
            with(&["--light", "0,1,0", "--phase", "hg", "--g", "0.3"]),
            "a separate light",
        ),
        (
            vec!["volume", "missing.raw", "--dims", "4,4,4"],
            "missing.raw",
        ),
    ] {
        let mut a = args.clone();
        a.extend(["-o", "x.png", "--mpi"]);
        let out = Command::new("mpirun")
            .current_dir(&dir.0)
            .args(["--oversubscribe", "-np", &RANKS.to_string()])
            .arg(env!("CARGO_BIN_EXE_tunnelvis"))
            .args(&a)
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .env("OMPI_MCA_plm_rsh_agent", "")
            .output()
            .expect("spawn mpirun");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{a:?} should fail");
        // every rank refuses: the message once per rank, not once for the job
        let refusals = stderr.matches(expect).count();
        assert_eq!(refusals, RANKS, "{a:?}: {stderr}");
        assert!(!dir.path("x.png").exists());
    }
}
