//! A kill at a random moment (issue 23, category 7): a verb is started, SIGINT or SIGTERM comes
//! after a random delay, and afterwards each output path holds either the previous file or the
//! complete new one — for a multi-file output (`.raw` + `.nhdr`, numbered frames) all of them
//! the one or all the other — and no temporary file is left. The exit code is 130 / 143, or 0
//! when the run finished before the signal.
//!
//! The "complete new one" is the file an uninterrupted run writes, byte for byte (the verbs are
//! deterministic). Delays are drawn uniformly from 0 to 1.2 × that run's duration, so some
//! kills come before any output is written, most during the work, some after the renames.
//! `TUNNELVIS_KILL_CASES` (default 4) kills per verb; `TUNNELVIS_KILL_SEED` picks the delays
//! (the seed and each delay are in the failure message).

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;

use crate::common::{BIN, Scratch, data};

/// What the previous outputs hold before each killed run.
const PREVIOUS: &[u8] = b"PREVIOUS";

/// A verb and the outputs it writes (relative to its folder).
struct Workload {
    name: &'static str,
    args: Vec<String>,
    outputs: Vec<String>,
}

fn workloads() -> Vec<Workload> {
    let comb = |f: &str| data(&format!("combustor/{f}")).display().to_string();
    let frames: Vec<String> = (0..6).map(|n| format!("f{n:04}.png")).collect();
    vec![
        Workload {
            name: "convert .raw + .nhdr",
            args: [
                "convert",
                &comb("combxyz.bin"),
                "--q",
                &comb("combq.bin"),
                "--resample",
                "64,64,64",
                "-o",
                "o.raw",
            ]
            .map(String::from)
            .to_vec(),
            outputs: vec!["o.raw".into(), "o.nhdr".into()],
        },
        Workload {
            name: "animate numbered frames",
            args: [
                "animate",
                "--synthetic",
                "sphere",
                "--size",
                "40",
                "--frame-count",
                "6",
                "-o",
                "f%04d.png",
            ]
            .map(String::from)
            .to_vec(),
            outputs: frames,
        },
        Workload {
            name: "volume rotated and lit",
            args: [
                "volume",
                "--synthetic",
                "sphere",
                "--size",
                "64",
                "--rotate",
                "30,20",
                "--light",
                "1,1,1",
                "-o",
                "o.png",
            ]
            .map(String::from)
            .to_vec(),
            outputs: vec!["o.png".into()],
        },
    ]
}

/// The workload's command in `dir`, with no standard input or output.
fn quiet(w: &Workload, dir: &Scratch) -> Command {
    let mut command = Command::new(BIN);
    command
        .args(&w.args)
        .current_dir(&dir.0)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    command
}

/// Every file in `dir` by name, with its bytes.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .expect("read scratch")
        .map(|e| {
            let e = e.expect("entry");
            let name = e.file_name().to_string_lossy().into_owned();
            (name, std::fs::read(e.path()).expect("read output"))
        })
        .collect()
}

/// A small deterministic generator (xorshift64*), so a failing delay can be replayed.
struct Delays(u64);

impl Delays {
    fn next_unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn env_number(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn a_kill_at_any_moment_keeps_the_previous_output_or_the_complete_new_one() {
    let cases = env_number("TUNNELVIS_KILL_CASES", 4);
    let seed = env_number("TUNNELVIS_KILL_SEED", 0x5eed_2023).max(1);
    let mut delays = Delays(seed);
    for w in workloads() {
        // the complete new output, and how long a whole run takes
        let reference = Scratch::new("kill-reference");
        let started = Instant::now();
        let status = quiet(&w, &reference).status().expect("run tunnelvis");
        let whole = started.elapsed();
        assert!(status.success(), "{}: the uninterrupted run failed", w.name);
        let complete = files(&reference.0);
        let previous: BTreeMap<String, Vec<u8>> = w
            .outputs
            .iter()
            .map(|o| (o.clone(), PREVIOUS.to_vec()))
            .collect();
        for o in &w.outputs {
            assert!(complete.contains_key(o), "{}: no {o} written", w.name);
        }
        let mut outcomes = BTreeMap::<&str, usize>::new();
        for case in 0..cases {
            let delay = whole.mul_f64(1.2 * delays.next_unit());
            let signal = if case % 2 == 0 {
                Signal::SIGTERM
            } else {
                Signal::SIGINT
            };
            let what = format!(
                "{} killed by {signal:?} after {:.3} s of {:.3} s (TUNNELVIS_KILL_SEED={seed}, case {case})",
                w.name,
                delay.as_secs_f64(),
                whole.as_secs_f64()
            );
            let dir = Scratch::new("kill-case");
            for (name, bytes) in &previous {
                std::fs::write(dir.path(name), bytes).expect("previous output");
            }
            let mut child = quiet(&w, &dir).spawn().expect("spawn tunnelvis");
            std::thread::sleep(delay);
            let _ = kill(Pid::from_raw(child.id() as i32), signal);
            let deadline = Instant::now() + Duration::from_secs(120);
            let status = loop {
                if let Some(s) = child.try_wait().expect("wait") {
                    break s;
                }
                if Instant::now() > deadline {
                    let _ = child.kill();
                    panic!("{what}: still running two minutes after the signal");
                }
                std::thread::sleep(Duration::from_millis(5));
            };
            let code = status.code();
            let expected = 128 + signal as i32;
            assert!(
                code == Some(expected) || code == Some(0),
                "{what}: exit {code:?}, expected {expected} (or 0 if it had finished)"
            );
            let after = files(&dir.0);
            let temporaries: Vec<&String> =
                after.keys().filter(|n| n.contains(".tunnelvis-")).collect();
            assert!(temporaries.is_empty(), "{what}: left {temporaries:?}");
            let outputs: BTreeMap<String, Vec<u8>> = after
                .into_iter()
                .filter(|(n, _)| complete.contains_key(n) || previous.contains_key(n))
                .collect();
            *outcomes
                .entry(match (code == Some(0), outputs == previous) {
                    (true, _) => "finished before the signal",
                    (false, true) => "killed, previous kept",
                    (false, false) => "killed after the renames",
                })
                .or_default() += 1;
            if code == Some(0) {
                assert!(
                    outputs == complete,
                    "{what}: exit 0 without the complete output"
                );
            } else {
                assert!(
                    outputs == previous || outputs == complete,
                    "{what}: the outputs are neither all the previous files nor all the new \
                     ones: {:?}",
                    outputs
                        .iter()
                        .map(|(n, b)| (n, if b == PREVIOUS { "previous" } else { "new" }))
                        .collect::<Vec<_>>()
                );
            }
        }
        eprintln!(
            "{}: a whole run {:.2} s; {outcomes:?}",
            w.name,
            whole.as_secs_f64()
        );
    }
}
