//! `--mpi` in a default build (no `mpi` feature): a clear error that says how to rebuild and run
//! under mpirun, a non-zero exit, and no output file.

#[cfg(not(feature = "mpi"))]
use crate::common::Scratch;
use crate::common::tunnelvis;

#[cfg(not(feature = "mpi"))]
#[test]
fn mpi_flag_without_the_feature_says_how_to_rebuild() {
    let dir = Scratch::new("flag");
    for args in [
        vec![
            "volume",
            "--synthetic",
            "sphere",
            "--size",
            "8",
            "-o",
            "v.png",
            "--mpi",
        ],
        vec![
            "animate",
            "--synthetic",
            "sphere",
            "--size",
            "8",
            "--frame-count",
            "2",
            "-o",
            "m.gif",
            "--mpi",
        ],
    ] {
        let out = tunnelvis(Some(&dir.0), &args, None);
        assert!(!out.ok, "{args:?} must fail in a build without MPI");
        for needle in [
            "built without MPI",
            "cargo build --release -p tunnelvis --features mpi",
            "mpirun -np N",
        ] {
            assert!(out.stderr.contains(needle), "{args:?}: {}", out.stderr);
        }
        assert!(!dir.path("v.png").exists() && !dir.path("m.gif").exists());
    }
}

#[cfg(feature = "mpi")]
#[test]
fn mpi_build_lists_the_flag() {
    let out = tunnelvis(None, &["volume", "--help"], None);
    assert!(out.ok && out.stdout.contains("--mpi"), "{}", out.stdout);
}
