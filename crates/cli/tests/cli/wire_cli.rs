//! The wire end to end (issue 11), on pseudo-terminals and loopback only: `send` → pty →
//! `term`, XON/XOFF with a small terminal buffer, a receiver killed mid-stream and the resume,
//! `volume --port`, `contour --port` (and its resumable failure), and the live page in a real headless Chromium (ignored without it).
//!
//! The tests share ptys, CPU and timing, so they run one at a time ([`SERIAL`]).

use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use crate::common::{Scratch, tunnelvis};
use sha2::{Digest, Sha256};

static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// Longest any scenario may take before the test fails instead of hanging.
const SCENARIO_LIMIT: Duration = Duration::from_secs(120);

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_tunnelvis")
}

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A running `tunnelvis term`, its first stdout lines read.
struct Term {
    child: Child,
    pty: String,
    http: Option<String>,
    rest: Arc<Mutex<String>>,
    reader: Option<std::thread::JoinHandle<()>>,
}

impl Term {
    fn start(dir: &Path, args: &[&str]) -> Term {
        let mut child = Command::new(bin())
            .current_dir(dir)
            .arg("term")
            .arg("--pty")
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn term");
        let mut out = BufReader::new(child.stdout.take().expect("stdout"));
        let mut pty = None;
        let mut http = None;
        let want_http = args.contains(&"--http");
        while pty.is_none() || (want_http && http.is_none()) {
            let mut line = String::new();
            assert!(
                out.read_line(&mut line).expect("read term stdout") > 0,
                "term ended early"
            );
            if let Some(p) = line.trim().strip_prefix("pty: ") {
                pty = Some(p.to_string());
            } else if let Some(h) = line.trim().strip_prefix("http: ") {
                http = Some(h.to_string());
            }
        }
        let rest = Arc::new(Mutex::new(String::new()));
        let r = Arc::clone(&rest);
        let reader = std::thread::spawn(move || {
            let mut s = String::new();
            let _ = out.read_to_string(&mut s);
            if let Ok(mut g) = r.lock() {
                *g = s;
            }
        });
        Term {
            child,
            pty: pty.unwrap_or_default(),
            http,
            rest,
            reader: Some(reader),
        }
    }

    fn signal(&self, sig: nix::sys::signal::Signal) {
        let pid = nix::unistd::Pid::from_raw(i32::try_from(self.child.id()).expect("pid"));
        nix::sys::signal::kill(pid, sig).expect("signal term");
    }

    /// Wait for the end (within the limit); (exit ok, rest of stdout, stderr).
    fn wait(mut self) -> (bool, String, String) {
        let t = Instant::now();
        let status = loop {
            if let Some(s) = self.child.try_wait().expect("try_wait") {
                break s;
            }
            if t.elapsed() > SCENARIO_LIMIT {
                let _ = self.child.kill();
                panic!("term did not end within {SCENARIO_LIMIT:?}");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        if let Some(r) = self.reader.take() {
            let _ = r.join();
        }
        let mut err = String::new();
        if let Some(mut e) = self.child.stderr.take() {
            let _ = e.read_to_string(&mut err);
        }
        let out = self.rest.lock().map(|g| g.clone()).unwrap_or_default();
        (status.success(), out, err)
    }
}

/// `received: N bytes, sha256 HEX` from term's stdout.
fn received(stdout: &str) -> (u64, String) {
    let line = stdout
        .lines()
        .rev()
        .find(|l| l.starts_with("received: "))
        .unwrap_or_else(|| panic!("no received line in {stdout:?}"));
    let rest = line.trim_start_matches("received: ");
    let (n, hex) = rest
        .split_once(" bytes, sha256 ")
        .expect("received line form");
    (n.parse().expect("byte count"), hex.to_string())
}

/// `flow control: K XOFF sent, J XON sent` from term's stderr.
fn term_xoffs(stderr: &str) -> u64 {
    let at = stderr.find("flow control: ").expect("flow control line");
    stderr[at + 14..]
        .split(' ')
        .next()
        .and_then(|n| n.parse().ok())
        .expect("XOFF count")
}

/// `XOFF pauses: K` from send's stderr.
fn sender_pauses(stderr: &str) -> u64 {
    let at = stderr.find("XOFF pauses: ").expect("sent line");
    stderr[at + 13..]
        .split(' ')
        .next()
        .and_then(|n| n.parse().ok())
        .expect("pause count")
}

fn rgb(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

/// A raster stream (the report's RUNLENGTH WRITE scheme) and a vector-and-text stream.
fn streams(dir: &Path) -> Vec<PathBuf> {
    let plume = dir.join("plume.tek");
    let o = tunnelvis(
        Some(dir),
        &[
            "volume",
            "--synthetic",
            "sphere",
            "--size",
            "48",
            "--zoom",
            "3",
            "-o",
            "plume.tek",
        ],
        None,
    );
    assert!(o.ok, "{}", o.stderr);
    vec![plume, fixture("fixtures/emulator/gnuplot-demo.tek")]
}

fn view_png(dir: &Path, tek: &Path, name: &str) -> PathBuf {
    let out = dir.join(name);
    let o = tunnelvis(
        None,
        &[
            "view",
            &tek.display().to_string(),
            "-o",
            &out.display().to_string(),
            "-q",
        ],
        None,
    );
    assert!(o.ok, "{}", o.stderr);
    out
}

#[test]
fn send_through_a_pty_to_term_ends_on_the_view_picture() {
    let _g = serial();
    let s = Scratch::new("send-term");
    for (i, tek) in streams(&s.0).iter().enumerate() {
        let bytes = std::fs::read(tek).unwrap();
        let snaps = format!("snaps{i}");
        let term = Term::start(
            &s.0,
            &["--once", "--snapshots", &snaps, "--drain", "400000"],
        );
        let o = tunnelvis(
            None,
            &["send", &tek.display().to_string(), "--port", &term.pty],
            None,
        );
        assert!(o.ok, "send: {}", o.stderr);
        assert!(
            o.stderr.contains(&format!("sent: {} bytes", bytes.len())),
            "{}",
            o.stderr
        );
        let (ok, out, err) = term.wait();
        assert!(ok, "term: {err}");
        assert_eq!(received(&out), (bytes.len() as u64, sha256_hex(&bytes)));
        let view = view_png(&s.0, tek, &format!("view{i}.png"));
        assert!(
            rgb(&s.0.join(&snaps).join("final.png")) == rgb(&view),
            "{}: term's final screen differs from view's",
            tek.display()
        );
        // the pages as `view --pages` names them
        assert!(s.0.join(&snaps).join("page-0001.png").is_file());
    }
}

#[test]
fn a_small_terminal_buffer_pauses_the_sender_many_times_and_loses_nothing() {
    let _g = serial();
    let s = Scratch::new("xoff");
    let tek = &streams(&s.0)[0];
    let bytes = std::fs::read(tek).unwrap();
    // 256-byte buffer (the pty's own holds kilobytes), drawn at 8000 bytes/s, fed at 23 040
    // bytes/s: the terminal must stop the sender again and again.
    let term = Term::start(&s.0, &["--once", "--buffer", "256", "--drain", "8000"]);
    let o = tunnelvis(
        None,
        &[
            "send",
            &tek.display().to_string(),
            "--port",
            &term.pty,
            "--pace",
            "--baud",
            "230400",
        ],
        None,
    );
    assert!(o.ok, "send: {}", o.stderr);
    let (ok, out, err) = term.wait();
    assert!(ok, "term: {err}");
    let xoffs = term_xoffs(&err);
    let pauses = sender_pauses(&o.stderr);
    assert!(xoffs >= 20, "only {xoffs} XOFF: {err}");
    // the sender sees every XOFF but perhaps the last, sent after its last byte
    assert!(
        pauses + 1 >= xoffs && pauses <= xoffs,
        "{pauses} pauses, {xoffs} XOFF"
    );
    assert_eq!(received(&out), (bytes.len() as u64, sha256_hex(&bytes)));
}

/// `delivered: D of N bytes, C whole commands` and the resume command from send's stderr.
fn resumable(stderr: &str) -> (u64, u64, String) {
    let line = stderr
        .lines()
        .find(|l| l.starts_with("delivered: "))
        .unwrap_or_else(|| panic!("no delivered line: {stderr}"));
    let mut w = line.split_whitespace();
    let d: u64 = w
        .nth(1)
        .and_then(|n| n.parse().ok())
        .expect("delivered bytes");
    let c: u64 = w
        .nth(3)
        .and_then(|n| n.parse().ok())
        .expect("whole commands");
    let cmd = stderr
        .lines()
        .find_map(|l| l.strip_prefix("resume with: "))
        .unwrap_or_else(|| panic!("no resume command: {stderr}"))
        .to_string();
    (d, c, cmd)
}

#[test]
fn killing_the_receiver_is_resumable_and_the_resume_completes_the_picture() {
    let _g = serial();
    let s = Scratch::new("resume");
    let tek = streams(&s.0)[0].clone();
    let bytes = std::fs::read(&tek).unwrap();
    // A paced line at 38400 baud (3840 bytes/s) into a terminal drawing 2000 bytes/s, so the
    // kill lands mid-stream with the sender held by XOFF now and then.
    let term1 = Term::start(&s.0, &["--snapshots", "first", "--drain", "2000"]);
    let sender = Command::new(bin())
        .args([
            "send",
            &tek.display().to_string(),
            "--port",
            &term1.pty,
            "--timeout",
            "20s",
            "--pace",
            "--baud",
            "38400",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn send");
    std::thread::sleep(Duration::from_millis(1500));
    term1.signal(nix::sys::signal::Signal::SIGTERM);
    let pty1 = term1.pty.clone();
    let (ok1, out1, err1) = term1.wait();
    assert!(ok1, "term: {err1}");
    let out = sender.wait_with_output().expect("send");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "resumable exit code: {stderr}");
    assert!(stderr.contains("the line failed"), "{stderr}");
    let (delivered, commands, cmd) = resumable(&stderr);
    assert!(delivered > 0 && delivered < bytes.len() as u64, "{stderr}");
    assert_eq!(
        commands as usize,
        tek4115::resume::whole_commands_before(&bytes, delivered as usize)
    );
    // the terminal received exactly what the sender says it delivered
    let (got, hex) = received(&out1);
    assert_eq!(got, delivered);
    assert_eq!(hex, sha256_hex(&bytes[..delivered as usize]));
    assert_eq!(
        cmd,
        format!(
            "tunnelvis send {} --port {} --baud 38400 --flow xonxoff --data-bits 8 --parity none \
             --stop-bits 1 --pace --timeout 20s --resume-from {delivered}",
            tek.display(),
            pty1
        )
    );

    // A fresh terminal (state and screen lost); the printed command, on its port.
    let term2 = Term::start(
        &s.0,
        &["--once", "--snapshots", "second", "--drain", "400000"],
    );
    let mut words: Vec<String> = cmd.split_whitespace().map(String::from).collect();
    assert_eq!(words[0], "tunnelvis");
    let port_at = words.iter().position(|w| w == "--port").unwrap() + 1;
    words[port_at] = term2.pty.clone();
    let o = Command::new(bin())
        .args(&words[1..])
        .output()
        .expect("resume");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok2, _out2, err2) = term2.wait();
    assert!(ok2, "term: {err2}");

    // The first screen with the second drawn over it is the whole picture.
    let first = rgb(&s.0.join("first/final.png"));
    let second = rgb(&s.0.join("second/final.png"));
    let background = *second.get_pixel(0, 0);
    let composite = image::RgbImage::from_fn(first.width(), first.height(), |x, y| {
        let p = *second.get_pixel(x, y);
        if p != background {
            p
        } else {
            *first.get_pixel(x, y)
        }
    });
    let view = rgb(&view_png(&s.0, &tek, "view.png"));
    assert!(
        composite == view,
        "resumed picture differs from the whole stream's"
    );
    assert!(
        first != view,
        "the kill came after the end: nothing was resumed"
    );
}

#[test]
fn volume_sends_to_a_port_while_rendering_and_stdout_pipes_into_send() {
    let _g = serial();
    let s = Scratch::new("volume-port");
    let args = ["volume", "--synthetic", "sphere", "--size", "32"];
    let file = tunnelvis(Some(&s.0), &[&args[..], &["-o", "v.tek"]].concat(), None);
    assert!(file.ok, "{}", file.stderr);
    let bytes = std::fs::read(s.0.join("v.tek")).unwrap();

    let term = Term::start(&s.0, &["--once", "--drain", "400000"]);
    let o = tunnelvis(
        Some(&s.0),
        &[&args[..], &["--port", &term.pty]].concat(),
        None,
    );
    assert!(o.ok, "{}", o.stderr);
    let (ok, out, err) = term.wait();
    assert!(ok, "{err}");
    assert_eq!(received(&out), (bytes.len() as u64, sha256_hex(&bytes)));

    // -o - | send -
    let piped = tunnelvis(Some(&s.0), &[&args[..], &["-o", "-"]].concat(), None);
    assert!(piped.ok, "{}", piped.stderr);
    assert_eq!(piped.stdout.as_bytes(), &bytes[..]);
    let term = Term::start(&s.0, &["--once", "--drain", "400000"]);
    let o = tunnelvis(None, &["send", "-", "--port", &term.pty], Some(&bytes));
    assert!(o.ok, "{}", o.stderr);
    let (ok, out, err) = term.wait();
    assert!(ok, "{err}");
    assert_eq!(received(&out), (bytes.len() as u64, sha256_hex(&bytes)));

    // both -o and --port is an error, as is neither
    let both = tunnelvis(
        Some(&s.0),
        &[&args[..], &["-o", "x.tek", "--port", "/dev/null"]].concat(),
        None,
    );
    assert!(!both.ok);
}

#[test]
fn send_errors_name_what_is_wrong() {
    let _g = serial();
    let s = Scratch::new("send-errors");
    let tek = fixture("fixtures/emulator/gnuplot-demo.tek");
    let t = tek.display().to_string();
    let o = tunnelvis(None, &["send", &t], None);
    assert!(!o.ok && o.stderr.contains("--port"), "{}", o.stderr);
    let o = tunnelvis(None, &["send", &t, "--port", "/dev/no-such-port"], None);
    assert!(
        !o.ok && o.stderr.contains("/dev/no-such-port"),
        "{}",
        o.stderr
    );
    let o = tunnelvis(None, &["send", "missing.tek", "--port", "/dev/null"], None);
    assert!(!o.ok && o.stderr.contains("missing.tek"), "{}", o.stderr);
    let o = tunnelvis(
        None,
        &["send", &t, "--port", "/dev/null", "--timeout", "x"],
        None,
    );
    assert!(!o.ok && o.stderr.contains("duration"), "{}", o.stderr);
    let o = tunnelvis(
        None,
        &["send", &t, "--port", "/dev/null", "--resume-from", "999999"],
        None,
    );
    assert!(
        !o.ok && o.stderr.contains("has only 4156 bytes"),
        "{}",
        o.stderr
    );
    drop(s);
}

/// A GET on loopback: (status line, body).
fn http_get(url: &str, path: &str) -> (String, Vec<u8>) {
    let hostport = url
        .trim_start_matches("http://")
        .trim_end_matches('/')
        .to_string();
    let mut c = std::net::TcpStream::connect(&hostport).expect("connect");
    c.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    write!(c, "GET {path} HTTP/1.0\r\nHost: {hostport}\r\n\r\n").unwrap();
    let mut all = Vec::new();
    c.read_to_end(&mut all).unwrap();
    let split = all
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("header end");
    let head = String::from_utf8_lossy(&all[..split]).to_string();
    (
        head.lines().next().unwrap_or_default().to_string(),
        all[split + 4..].to_vec(),
    )
}

/// Tolerance of the browser comparison: the screenshot is a PNG of a PNG drawn 1:1 with
/// `image-rendering: pixelated`, so only colour management may move a channel, by a level or
/// two; allow 3 levels per channel and at most 0.5 % of pixels beyond that.
const BROWSER_CHANNEL_TOLERANCE: i32 = 3;
const BROWSER_OUTLIER_FRACTION: f64 = 0.005;

#[test]
#[ignore = "needs chromium"]
fn the_live_page_in_headless_chromium_shows_the_picture() {
    let _g = serial();
    let s = Scratch::new("chromium");
    let tek = fixture("fixtures/emulator/gnuplot-demo.tek");
    let bytes = std::fs::read(&tek).unwrap();
    let term = Term::start(&s.0, &["--http", "127.0.0.1:0", "--drain", "400000"]);
    let url = term.http.clone().expect("http line");
    let o = tunnelvis(
        None,
        &["send", &tek.display().to_string(), "--port", &term.pty],
        None,
    );
    assert!(o.ok, "{}", o.stderr);
    // wait until everything is received and drawn
    let t = Instant::now();
    loop {
        let (status, body) = http_get(&url, "/status.json");
        assert!(status.contains("200"), "{status}");
        let j = String::from_utf8_lossy(&body).to_string();
        if j.contains(&format!("\"bytes\":{}", bytes.len())) && j.contains("\"queued\":0") {
            break;
        }
        assert!(t.elapsed() < SCENARIO_LIMIT, "never drawn: {j}");
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_millis(500));
    let (status, png) = http_get(&url, "/screen.png");
    assert!(status.contains("200"), "{status}");
    let screen = image::load_from_memory(&png).expect("screen.png").to_rgb8();
    assert_eq!(screen.dimensions(), (1280, 1024));
    let view = rgb(&view_png(&s.0, &tek, "view.png"));
    assert!(screen == view, "/screen.png is not the emulated picture");
    let (status, page) = http_get(&url, "/");
    assert!(status.contains("200") && String::from_utf8_lossy(&page).contains("screen.png"));

    let shot = s.0.join("shot.png");
    let profile = s.0.join("chromium-profile");
    let out = Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--force-color-profile=srgb",
            "--window-size=1280,1100",
            "--virtual-time-budget=3000",
            &format!("--user-data-dir={}", profile.display()),
            &format!("--screenshot={}", shot.display()),
            &url,
        ])
        .output()
        .expect("run chromium");
    assert!(
        shot.is_file(),
        "no screenshot: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    term.signal(nix::sys::signal::Signal::SIGTERM);
    let (ok, _, err) = term.wait();
    assert!(ok, "{err}");

    let shot = rgb(&shot);
    assert!(
        shot.width() >= 1280 && shot.height() >= 1024,
        "{:?}",
        shot.dimensions()
    );
    let mut outliers = 0usize;
    for (x, y, p) in screen.enumerate_pixels() {
        let q = shot.get_pixel(x, y);
        if (0..3).any(|c| (i32::from(p[c]) - i32::from(q[c])).abs() > BROWSER_CHANNEL_TOLERANCE) {
            outliers += 1;
        }
    }
    let fraction = outliers as f64 / f64::from(1280u32 * 1024);
    assert!(
        fraction <= BROWSER_OUTLIER_FRACTION,
        "{outliers} pixels ({:.2} %) differ by more than {BROWSER_CHANNEL_TOLERANCE} levels",
        fraction * 100.0
    );
}

#[test]
fn ctrl_c_ends_the_terminal_cleanly_with_its_snapshot() {
    let _g = serial();
    let s = Scratch::new("sigint");
    let term = Term::start(&s.0, &["--snapshots", "shots"]);
    std::thread::sleep(Duration::from_millis(300));
    term.signal(nix::sys::signal::Signal::SIGINT);
    let (ok, out, err) = term.wait();
    assert!(ok, "{err}");
    assert!(err.contains("stopped by a signal"), "{err}");
    assert_eq!(received(&out), (0, sha256_hex(b"")));
    let shot = rgb(&s.0.join("shots/final.png"));
    assert_eq!(shot.dimensions(), (1280, 1024));
    assert!(s.0.join("shots/page-0001.png").is_file());
}

/// The contour map of the tests below: a smooth field on a grid, 300×300 display units.
fn contour_grid(dir: &Path) -> (String, Vec<String>) {
    let mut csv = String::from("x,y,cp\n");
    for i in 0..21 {
        for j in 0..17 {
            let (x, y) = (f64::from(i) / 20.0, f64::from(j) / 16.0);
            let z = (3.0 * x).sin() * (2.0 * y).cos() + 0.3 * x * y;
            csv.push_str(&format!("{x},{y},{z}\n"));
        }
    }
    let path = dir.join("field.csv");
    std::fs::write(&path, csv).unwrap();
    let args = [
        "contour",
        "--size",
        "300x300",
        "--isolines",
        "--title",
        "Cp",
    ];
    let mut v = vec!["contour".to_string(), path.display().to_string()];
    v.extend(args[1..].iter().map(|s| s.to_string()));
    (path.display().to_string(), v)
}

#[test]
fn contour_sends_to_a_port_while_rendering() {
    let _g = serial();
    let s = Scratch::new("contour-port");
    let (_, args) = contour_grid(&s.0);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let file = tunnelvis(Some(&s.0), &[&args[..], &["-o", "c.tek"]].concat(), None);
    assert!(file.ok, "{}", file.stderr);
    let bytes = std::fs::read(s.0.join("c.tek")).unwrap();

    let term = Term::start(
        &s.0,
        &["--once", "--drain", "400000", "--snapshots", "shots"],
    );
    let o = tunnelvis(
        Some(&s.0),
        &[&args[..], &["--port", &term.pty]].concat(),
        None,
    );
    assert!(o.ok, "{}", o.stderr);
    assert!(
        o.stderr.contains(&format!("sent: {} bytes", bytes.len())),
        "{}",
        o.stderr
    );
    // the stream summary line is printed as for a file
    assert!(
        o.stderr.contains(&format!("{} bytes", bytes.len())),
        "{}",
        o.stderr
    );
    let (ok, out, err) = term.wait();
    assert!(ok, "{err}");
    assert_eq!(received(&out), (bytes.len() as u64, sha256_hex(&bytes)));
    let view = view_png(&s.0, &s.0.join("c.tek"), "view.png");
    assert!(rgb(&s.0.join("shots/final.png")) == rgb(&view));

    // both -o and --port is an error, as is --port with a PNG or SVG output
    for extra in [
        &["-o", "x.tek", "--port", "/dev/null"][..],
        &["-o", "x.png", "--port", "/dev/null"][..],
    ] {
        let o = tunnelvis(Some(&s.0), &[&args[..], extra].concat(), None);
        assert!(!o.ok && o.stderr.contains("--port"), "{}", o.stderr);
    }
    let o = tunnelvis(Some(&s.0), &args, None);
    assert!(!o.ok && o.stderr.contains("--output"), "{}", o.stderr);
    let o = tunnelvis(
        Some(&s.0),
        &[&args[..], &["--port", "/dev/no-such-port"]].concat(),
        None,
    );
    assert!(
        !o.ok && o.stderr.contains("/dev/no-such-port"),
        "{}",
        o.stderr
    );
}

#[test]
fn contour_port_failure_is_resumable_and_the_resume_completes_the_picture() {
    let _g = serial();
    let s = Scratch::new("contour-port-resume");
    let (_, args) = contour_grid(&s.0);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let file = tunnelvis(Some(&s.0), &[&args[..], &["-o", "c.tek"]].concat(), None);
    assert!(file.ok, "{}", file.stderr);
    let tek = s.0.join("c.tek");
    let bytes = std::fs::read(&tek).unwrap();
    // 9600 baud paced: 960 bytes/s, so the stream takes well over the time before the kill
    assert!(bytes.len() > 12_000, "{} bytes", bytes.len());

    let term1 = Term::start(&s.0, &["--snapshots", "first", "--drain", "400000"]);
    let sender = Command::new(bin())
        .current_dir(&s.0)
        .args(&args)
        .args([
            "--port",
            &term1.pty,
            "--pace",
            "--baud",
            "9600",
            "--timeout",
            "20s",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn contour");
    std::thread::sleep(Duration::from_millis(5000));
    term1.signal(nix::sys::signal::Signal::SIGTERM);
    let pty1 = term1.pty.clone();
    let (ok1, out1, err1) = term1.wait();
    assert!(ok1, "term: {err1}");
    let out = sender.wait_with_output().expect("contour");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "resumable exit code: {stderr}");
    let line = stderr
        .lines()
        .find(|l| l.starts_with("delivered: "))
        .unwrap_or_else(|| panic!("no delivered line: {stderr}"));
    let words: Vec<&str> = line.split_whitespace().collect();
    let delivered: u64 = words[1].parse().expect("delivered bytes");
    let commands: usize = words[3].parse().expect("whole commands");
    assert!(delivered > 0 && delivered < bytes.len() as u64, "{stderr}");
    // the stream sent is the file's stream: what the terminal got is its prefix
    assert_eq!(
        commands,
        tek4115::resume::whole_commands_before(&bytes, delivered as usize)
    );
    let (got, hex) = received(&out1);
    assert_eq!(got, delivered);
    assert_eq!(hex, sha256_hex(&bytes[..delivered as usize]));
    assert!(
        stderr.contains("with -o FILE.tek instead of --port"),
        "{stderr}"
    );
    let cmd = stderr
        .lines()
        .find_map(|l| l.trim().strip_prefix("tunnelvis send FILE.tek "))
        .unwrap_or_else(|| panic!("no resume command: {stderr}"));
    assert_eq!(
        cmd,
        format!(
            "--port {pty1} --baud 9600 --flow xonxoff --data-bits 8 --parity none --stop-bits 1 \
             --pace --timeout 20s --resume-from {delivered}"
        )
    );

    // the resume, as printed (FILE.tek = the same command's -o stream), into a fresh terminal
    let term2 = Term::start(
        &s.0,
        &["--once", "--snapshots", "second", "--drain", "400000"],
    );
    let mut words: Vec<String> = cmd.split_whitespace().map(String::from).collect();
    let port_at = words.iter().position(|w| w == "--port").unwrap() + 1;
    words[port_at] = term2.pty.clone();
    // unpaced: the test need not wait for 9600 baud
    words.retain(|w| w != "--pace");
    let o = Command::new(bin())
        .arg("send")
        .arg(&tek)
        .args(&words)
        .output()
        .expect("resume");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok2, _out2, err2) = term2.wait();
    assert!(ok2, "term: {err2}");
    let first = rgb(&s.0.join("first/final.png"));
    let second = rgb(&s.0.join("second/final.png"));
    let view = rgb(&view_png(&s.0, &tek, "view.png"));
    // the resumed part drawn over the first screen: the whole picture (the map's white page is
    // the background of both)
    let background = *view.get_pixel(0, 0);
    let composite = image::RgbImage::from_fn(first.width(), first.height(), |x, y| {
        let p = *second.get_pixel(x, y);
        if p != background {
            p
        } else {
            *first.get_pixel(x, y)
        }
    });
    assert!(
        first != view,
        "the kill came after the end: nothing resumed"
    );
    assert!(
        composite == view,
        "resumed picture differs from the whole stream's"
    );
}

/// `animate` writes its movie to a file: `--port` is refused with a message saying what to do.
#[test]
fn animate_refuses_a_port_and_says_how_to_send_the_movie() {
    let o = tunnelvis(
        None,
        &["animate", "--synthetic", "sphere", "--port", "/dev/null"],
        None,
    );
    assert!(!o.ok, "{}", o.stderr);
    assert!(
        o.stderr.contains("-o movie.tek") && o.stderr.contains("tunnelvis send movie.tek --port"),
        "{}",
        o.stderr
    );
}
