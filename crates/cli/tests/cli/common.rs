//! The small harness shared by the end-to-end CLI tests: run the built `tunnelvis` binary, keep
//! scratch folders, find the fixtures, load pictures. Some helpers serve only some modules (and
//! none the `mpi` ones in a default build).
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The `tunnelvis` binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_tunnelvis");

/// A committed fixture: `fixtures/REL` of the workspace.
pub fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

/// The committed real data: `fixtures/data/REL`.
pub fn data(rel: &str) -> PathBuf {
    fixture("data").join(rel)
}

/// A file `name` in this process's scratch folder for `group` (a test module), kept until the
/// temp folder is cleaned; for tests that write a few named files without a [`Scratch`].
pub fn scratch_file(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tunnelvis-cli-{group}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir.join(name)
}

/// An RGB picture read from `path` (any format the image crate reads).
pub fn rgb(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

/// A grey picture read from `path`.
pub fn grey(path: &Path) -> image::GrayImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_luma8()
}

/// Largest per-channel difference between two same-sized RGB images.
pub fn max_channel_difference(a: &image::RgbImage, b: &image::RgbImage) -> u8 {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes");
    a.as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap_or(0)
}

/// How the demo renders the kitchen CFD volume (`crates/cli/src/cmd/demo.rs`, documented in
/// `docs/volume.md`): negatives from CFD round-off read as 0, densities × 60 with fractional
/// plane counts (c1 is 0–0.208), looking along −x with height up. Tests add input and zoom.
pub const KITCHEN_MODEL: [&str; 7] = [
    "--clamp-negative",
    "--density-scale",
    "60",
    "--fractional-planes",
    "--view-axis=-x",
    "--orientation",
    "xy",
];

/// What a run of the binary did.
pub struct Outcome {
    /// Exit status was success.
    pub ok: bool,
    /// Standard output, lossily decoded.
    pub stdout: String,
    /// Standard error, lossily decoded.
    pub stderr: String,
}

/// Run `tunnelvis ARGS` (in `dir` if given), feeding `stdin` if given (else an empty, closed
/// standard input).
pub fn tunnelvis(dir: Option<&Path>, args: &[&str], stdin: Option<&[u8]>) -> Outcome {
    let mut cmd = Command::new(BIN);
    if let Some(d) = dir {
        cmd.current_dir(d);
    }
    let mut child = cmd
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
    let out = child.wait_with_output().expect("wait for tunnelvis");
    Outcome {
        ok: out.status.success(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A scratch folder under the system temp dir, unique per process and folder made (tests of
/// different modules may use the same name), removed on drop.
pub struct Scratch(pub PathBuf);

/// Distinguishes the scratch folders of one process.
static SCRATCH_COUNTER: AtomicUsize = AtomicUsize::new(0);

impl Scratch {
    fn location(test: &str) -> PathBuf {
        std::env::temp_dir().join(format!(
            "tunnelvis-cli-{}-{}-{test}",
            std::process::id(),
            SCRATCH_COUNTER.fetch_add(1, Ordering::Relaxed)
        ))
    }

    /// A new, empty folder.
    pub fn new(test: &str) -> Self {
        let dir = Self::location(test);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create scratch dir");
        Self(dir)
    }

    /// A path for a folder that does not exist yet (for commands that must create it, or not).
    pub fn unborn(test: &str) -> Self {
        let dir = Self::location(test);
        let _ = std::fs::remove_dir_all(&dir);
        Self(dir)
    }

    /// A path inside the folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// Write `bytes` to `name` inside the folder; its path as a string.
    pub fn write(&self, name: &str, bytes: &[u8]) -> String {
        let p = self.path(name);
        std::fs::write(&p, bytes).expect("write input");
        p.display().to_string()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
