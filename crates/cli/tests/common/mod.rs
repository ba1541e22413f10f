//! The small harness shared by the end-to-end CLI tests: run the built `tunnelvis` binary and
//! keep scratch folders. Each test crate uses only part of it.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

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
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_tunnelvis"));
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

/// A scratch folder under the system temp dir, unique per test crate, test and process, removed
/// on drop.
pub struct Scratch(pub PathBuf);

impl Scratch {
    fn location(test: &str) -> PathBuf {
        std::env::temp_dir().join(format!(
            "tunnelvis-{}-{}-{test}",
            env!("CARGO_CRATE_NAME"),
            std::process::id()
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
