//! `tunnelvis term --pty | --port PATH`: an emulated 4115 on the other end of a serial line.
//!
//! * `--pty` opens a pseudo-terminal pair and prints its slave on stdout (`pty: /dev/pts/N`)
//!   for any program to write to; `--port PATH` listens on a serial device. The line is raw (no
//!   echo, no CR/LF translation, no kernel IXON).
//! * Bytes go into an input buffer of `--buffer BYTES` (2048) that the drawing drains at
//!   `--drain BYTES_PER_S` (3840, a 38400-baud line) into the decoder and emulator; with XON/XOFF
//!   flow control it sends XOFF at ¾ full and XON at ¼ ([`wire::InputBuffer`]), counted, and
//!   reads the line as bytes come (what arrives while the buffer is full is kept and counted as
//!   overrun); with `--flow rtscts` on a port it drops and raises RTS at the same levels.
//! * `--snapshots DIR` writes `page-0001.png`, … as `view --pages` names them (each page erased
//!   by PAGE, then the last screen) and `final.png`; `--http ADDR` serves the live view
//!   ([`crate::live`]).
//! * Ends cleanly — XOFF to hold the sender, what is still on the line taken in, everything
//!   drawn, the final snapshot written — on SIGINT/SIGTERM, when a `--port` line fails, or with
//!   `--once` when the first sender hangs up. Last line on stdout:
//!   `received: N bytes, sha256 HEX` for everything received.

use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use sha2::{Digest, Sha256};
use tek4115::emulator::{Emulator, EmulatorOptions};
use wire::{DrainClock, Flow, FlowSignal, InputBuffer, Line};

use crate::flags::serial::LineArgs;
use crate::live::{LiveScreen, LiveServer};

/// Arguments of `tunnelvis term`.
#[derive(clap::Args, Debug)]
pub struct TermArgs {
    /// Open a pseudo-terminal and print its path (`pty: /dev/pts/N`) for a sender.
    #[arg(long, required_unless_present = "port", conflicts_with = "port")]
    pub pty: bool,
    #[command(flatten)]
    pub line: LineArgs,
    /// Input buffer of the emulated terminal, bytes (XOFF at ¾, XON at ¼).
    #[arg(long, value_name = "BYTES", default_value_t = 2048)]
    pub buffer: usize,
    /// Drawing speed: bytes per second taken from the buffer (3840 = a 38400-baud line).
    #[arg(long, value_name = "BYTES_PER_S", default_value_t = 3840.0)]
    pub drain: f64,
    /// Save every page as DIR/page-0001.png, … (as `view --pages`) and the last screen as
    /// DIR/final.png.
    #[arg(long, value_name = "DIR")]
    pub snapshots: Option<PathBuf>,
    /// End when the first sender hangs up.
    #[arg(long)]
    pub once: bool,
    /// Serve a live view of the screen at ADDR (default 127.0.0.1:8115; loopback unless told
    /// otherwise; port 0 picks a free port, printed as `http: URL`).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8115")]
    pub http: Option<String>,
    /// Start with the dialog area disabled, so 4010/4014-style alpha text is drawn.
    #[arg(long)]
    pub no_dialog: bool,
}

/// Smallest accepted `--buffer`.
const MIN_BUFFER: usize = 16;

/// Longest wait on the line per loop turn: short enough to drain smoothly at 3840 bytes/s.
const READ_WAIT: Duration = Duration::from_millis(5);

/// Live view publications while bytes arrive: at most one per this interval (5 a second).
const PUBLISH_INTERVAL: Duration = Duration::from_millis(200);

/// A sender that ignores XOFF is read until the buffer holds this many times its capacity;
/// then the line is left to the kernel's own flow control.
const OVERRUN_LIMIT: usize = 16;

/// On shutdown, after XOFF, how long bytes still in flight are waited for.
const SHUTDOWN_GRACE: Duration = Duration::from_millis(150);

/// The line the terminal listens on.
enum TermLine {
    #[cfg(target_os = "linux")]
    Pty(wire::pty::Pty),
    Port(wire::Port),
}

/// What one read found.
enum Got {
    Data(usize),
    Idle,
    /// Pty: no sender has it open (none yet, or hung up).
    NoSender,
}

impl TermLine {
    fn read(&mut self, buf: &mut [u8], wait: Duration) -> io::Result<Got> {
        match self {
            #[cfg(target_os = "linux")]
            TermLine::Pty(p) => Ok(match p.read_some(buf, wait)? {
                wire::pty::Incoming::Data(n) => Got::Data(n),
                wire::pty::Incoming::Idle => Got::Idle,
                wire::pty::Incoming::NoSender => Got::NoSender,
            }),
            TermLine::Port(p) => Ok(match p.read_some(buf, wait)? {
                0 => Got::Idle,
                n => Got::Data(n),
            }),
        }
    }

    fn signal(&mut self, flow: Flow, s: FlowSignal) {
        // A signal nobody hears (no sender connected) is not an error of the terminal's.
        let _ = match (self, flow) {
            (_, Flow::None) => Ok(()),
            #[cfg(target_os = "linux")]
            (TermLine::Pty(p), _) => p.write_all(&[s.byte()]),
            (TermLine::Port(p), Flow::RtsCts) => p
                .write_request_to_send(s == FlowSignal::Xon)
                .map_err(io::Error::from),
            (TermLine::Port(p), _) => p.write_all(&[s.byte()]),
        };
    }
}

/// The terminal's state besides the line.
struct Terminal {
    emu: Emulator,
    decoder: tek4115::StreamDecoder,
    buffer: InputBuffer,
    hasher: Sha256,
    received: u64,
    /// Bytes that arrived while the buffer was full (kept; a real terminal would lose them).
    overrun: u64,
    commands: u64,
    pages_saved: usize,
    snapshots: Option<PathBuf>,
    live: Option<LiveServer>,
    last_publish: Option<Instant>,
    dirty: bool,
    version: u64,
}

impl Terminal {
    /// Decode and draw bytes taken from the buffer.
    fn draw(&mut self, bytes: &[u8]) -> anyhow::Result<()> {
        if bytes.is_empty() {
            return Ok(());
        }
        self.emu.add_bytes(bytes.len());
        self.decoder.push(bytes);
        self.run_decoder();
        self.dirty = true;
        self.save_pages()
    }

    fn run_decoder(&mut self) {
        while let Some(item) = self.decoder.next_item() {
            if item.is_ok() {
                self.commands += 1;
            }
            // Lenient emulation: everything is counted, nothing fails.
            let _ = self.emu.execute_decoded(item);
        }
    }

    fn save_pages(&mut self) -> anyhow::Result<()> {
        let Some(dir) = self.snapshots.clone() else {
            return Ok(());
        };
        for page in self.emu.take_pages() {
            self.pages_saved += 1;
            crate::output::write_png(&page.to_rgb(), &page_path(&dir, self.pages_saved))?;
        }
        Ok(())
    }

    fn publish(&mut self, force: bool, done: bool) {
        let Some(live) = &self.live else { return };
        let due = self
            .last_publish
            .is_none_or(|t| t.elapsed() >= PUBLISH_INTERVAL);
        if !(force || (self.dirty && due)) {
            return;
        }
        if self.dirty {
            self.version += 1;
        }
        live.publish(LiveScreen {
            version: self.version,
            indices: Arc::new(self.emu.screen_indices().to_vec()),
            palette: self.emu.palette(),
            bytes: self.received,
            commands: self.commands,
            queued: self.buffer.len() as u64,
            pages: self.emu.summary().pages,
            xoffs: self.buffer.xoffs,
            done,
        });
        self.dirty = false;
        self.last_publish = Some(Instant::now());
    }
}

fn page_path(dir: &Path, n: usize) -> PathBuf {
    dir.join(format!("page-{n:04}.png"))
}

/// Why the terminal stopped.
enum End {
    Signal,
    SenderHungUp,
    LineFailed(io::Error),
}

/// Run `tunnelvis term`.
pub fn run(args: TermArgs) -> anyhow::Result<()> {
    if args.buffer < MIN_BUFFER {
        bail!("--buffer {}: at least {MIN_BUFFER} bytes", args.buffer);
    }
    if args.buffer > wire::input_buffer::MAX_CAPACITY {
        bail!(
            "--buffer {}: at most {} bytes (16 MiB)",
            args.buffer,
            wire::input_buffer::MAX_CAPACITY
        );
    }
    if !(args.drain.is_finite() && args.drain >= 1.0) {
        bail!("--drain {}: at least 1 byte per second", args.drain);
    }
    let settings = args.line.settings();
    settings.validate()?;
    if let Some(dir) = &args.snapshots {
        // Each snapshot is its own complete file, renamed into place when its page is erased:
        // a session has no end known in advance, so its pages are not held back as one group
        // (as `view --pages` does); the folder is checked before the session starts.
        crate::output::group::FileGroup::check_page_folder(dir)?;
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create snapshot folder {}", dir.display()))?;
    }
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop)).context("cannot handle signals")?;
    }

    let mut line = open_line(&args)?;
    let mut out = io::stdout().lock();
    let live = match &args.http {
        Some(addr) => {
            let s = LiveServer::start(addr)?;
            if !is_loopback(addr) {
                eprintln!("note: --http {addr} is reachable from other machines");
            }
            Some(s)
        }
        None => None,
    };
    if let Some(l) = &live {
        writeln!(out, "http: {}", l.url)?;
    }
    out.flush()?;

    let mut term = Terminal {
        emu: Emulator::with_options(EmulatorOptions {
            strict: false,
            keep_pages: args.snapshots.is_some(),
            dialog_area_disabled: args.no_dialog,
        }),
        decoder: tek4115::StreamDecoder::new(),
        buffer: InputBuffer::new(args.buffer),
        hasher: Sha256::new(),
        received: 0,
        overrun: 0,
        commands: 0,
        pages_saved: 0,
        snapshots: args.snapshots.clone(),
        live,
        last_publish: None,
        dirty: true,
        version: 0,
    };
    term.publish(true, false);
    let mut drain = DrainClock::new(args.drain, args.buffer);
    let mut tmp = vec![0u8; 4096];
    let mut connected = false;

    let end = loop {
        if stop.load(Ordering::Relaxed) {
            break End::Signal;
        }
        // With flow control the line is read as bytes come (a real terminal's UART does not
        // wait), so the pty's own buffer stays empty and the level seen is the sender's;
        // without it, only what fits (the kernel then holds the sender back).
        let room = if settings.flow == Flow::None {
            term.buffer.room()
        } else if term.buffer.len() < term.buffer.capacity() * OVERRUN_LIMIT {
            tmp.len()
        } else {
            0
        }
        .min(tmp.len());
        if room > 0 {
            match line.read(&mut tmp[..room], READ_WAIT) {
                Ok(Got::Data(n)) => {
                    connected = true;
                    term.received += n as u64;
                    term.hasher.update(&tmp[..n]);
                    term.overrun += term.buffer.push(&tmp[..n]) as u64;
                    // XOFF as soon as the level is reached, before any drawing.
                    if settings.flow != Flow::None
                        && let Some(s) = term.buffer.flow()
                    {
                        line.signal(settings.flow, s);
                    }
                }
                Ok(Got::Idle) => {}
                Ok(Got::NoSender) => {
                    if connected && args.once {
                        break End::SenderHungUp;
                    }
                    std::thread::sleep(Duration::from_millis(2));
                }
                Err(e) => break End::LineFailed(e),
            }
        } else {
            std::thread::sleep(
                drain
                    .time_per_byte()
                    .clamp(Duration::from_micros(200), READ_WAIT),
            );
        }
        let allowance = drain.allowance();
        if allowance > 0 && !term.buffer.is_empty() {
            let bytes = term.buffer.take(allowance);
            drain.spend(bytes.len());
            term.draw(&bytes)?;
        }
        if settings.flow != Flow::None
            && let Some(s) = term.buffer.flow()
        {
            line.signal(settings.flow, s);
        }
        term.publish(false, false);
    };

    // Shut down: hold the sender, take in what is still on its way, draw everything.
    if let End::Signal = end {
        if settings.flow != Flow::None
            && let Some(s) = term.buffer.hold()
        {
            line.signal(settings.flow, s);
        }
        let deadline = Instant::now() + SHUTDOWN_GRACE;
        while Instant::now() < deadline {
            match line.read(&mut tmp, READ_WAIT) {
                Ok(Got::Data(n)) => {
                    term.received += n as u64;
                    term.hasher.update(&tmp[..n]);
                    term.buffer.push(&tmp[..n]);
                }
                Ok(Got::Idle) => {}
                Ok(Got::NoSender) | Err(_) => break,
            }
        }
    }
    let rest = term.buffer.take_all();
    term.draw(&rest)?;
    term.decoder.finish();
    term.run_decoder();
    term.save_pages()?;
    if let Some(dir) = &term.snapshots {
        if term.emu.screen_is_drawn() || term.pages_saved == 0 {
            term.pages_saved += 1;
            crate::output::write_png(&term.emu.screen_rgb(), &page_path(dir, term.pages_saved))?;
        }
        crate::output::write_png(&term.emu.screen_rgb(), &dir.join("final.png"))?;
    }
    term.dirty = true;
    term.publish(true, true);

    match &end {
        End::Signal => eprintln!("term: stopped by a signal"),
        End::SenderHungUp => eprintln!("term: the sender hung up (--once)"),
        End::LineFailed(e) => eprintln!("term: the line failed: {e}"),
    }
    eprintln!(
        "term: {} commands, {} pages; flow control: {} XOFF sent, {} XON sent; buffer high \
         water {} of {} bytes, {} bytes overrun",
        term.commands,
        term.emu.summary().pages,
        term.buffer.xoffs,
        term.buffer.xons,
        term.buffer.high_water,
        term.buffer.capacity(),
        term.overrun
    );
    if let Some(dir) = &term.snapshots {
        eprintln!(
            "term: {} page(s) and final.png written to {}",
            term.pages_saved,
            dir.display()
        );
    }
    let digest = term.hasher.finalize();
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    writeln!(out, "received: {} bytes, sha256 {hex}", term.received)?;
    out.flush()?;
    Ok(())
}

fn open_line(args: &TermArgs) -> anyhow::Result<TermLine> {
    let mut out = io::stdout().lock();
    if args.pty {
        #[cfg(target_os = "linux")]
        {
            if args.line.settings().flow == Flow::RtsCts {
                bail!("--flow rtscts: a pseudo-terminal has no RTS/CTS lines; use xonxoff or none");
            }
            let pty = wire::pty::Pty::open().context("cannot open a pseudo-terminal")?;
            writeln!(out, "pty: {}", pty.slave_path())?;
            out.flush()?;
            return Ok(TermLine::Pty(pty));
        }
        #[cfg(not(target_os = "linux"))]
        bail!("--pty is implemented on Linux only; use --port PATH");
    }
    let path = args
        .line
        .port
        .as_ref()
        .context("give --pty or --port PATH")?
        .display()
        .to_string();
    // The terminal drives RTS itself at its own buffer levels: open without driver handshake.
    let mut settings = args.line.settings();
    if settings.flow == Flow::RtsCts {
        settings.flow = Flow::None;
    }
    let port = settings.open(&path, READ_WAIT)?;
    writeln!(out, "port: {path}")?;
    out.flush()?;
    Ok(TermLine::Port(port))
}

fn is_loopback(addr: &str) -> bool {
    let host = addr.rsplit_once(':').map_or(addr, |(h, _)| h);
    let host = host.trim_start_matches('[').trim_end_matches(']');
    host == "localhost"
        || host
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_addresses_are_recognised() {
        assert!(is_loopback("127.0.0.1:8115"));
        assert!(is_loopback("[::1]:80"));
        assert!(is_loopback("localhost:1"));
        assert!(!is_loopback("0.0.0.0:8115"));
    }
}
