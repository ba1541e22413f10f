//! [`Sender`]: an `io::Write` onto a [`Line`] that a 4115 can keep up with.
//!
//! * Writes in chunks ([`SendOptions::chunk`] bytes; at most 2 ms of line time when pacing) and,
//!   before each chunk, reads what the terminal sent. With [`Flow::XonXoff`] a DC3 (XOFF) stops
//!   the sender until a DC1 (XON) arrives; each stop is counted with its duration. Other bytes
//!   from the terminal are counted and ignored.
//! * `pace`: at most [`SendOptions::pace_bytes_per_second`] bytes per second on average
//!   (`baud / bits per character`), for lines that do not limit the rate themselves (a
//!   pseudo-terminal never does). After a pause the schedule restarts, so there is no burst.
//! * Failure: the line gone (read or write error), no room to write for [`SendOptions::timeout`],
//!   or XOFF held longer than it. The first failure is kept ([`Sender::failure`]) with the bytes
//!   and whole commands delivered; every later write fails at once.
//! * Delivered = written minus what the driver still holds ([`Line::unsent`]); whole commands =
//!   decoded commands ([`tek4115::StreamDecoder`]) that end at or before that byte.

use std::collections::VecDeque;
use std::io;
use std::time::{Duration, Instant};

use crate::line::Line;
use crate::settings::Flow;
use crate::{XOFF, XON};

/// How long one wait on the line lasts before the sender checks its clocks again.
const POLL_INTERVAL: Duration = Duration::from_millis(20);

/// Line time per chunk when pacing: small enough that the rate is smooth within a second and
/// that a chunk is small beside a terminal buffer's XOFF headroom (46 bytes at 230400 baud).
const PACE_TICK_SECONDS: f64 = 0.002;

/// Being this far behind the pacing schedule (after a stall) restarts the schedule instead of
/// catching up in a burst.
const PACE_SLACK: Duration = Duration::from_millis(100);

/// How often the progress callback is called at most.
const PROGRESS_INTERVAL: Duration = Duration::from_millis(100);

/// How long one read or write on a port opened for sending may block before the sender looks at
/// its clocks (the timeout to give [`crate::LineSettings::open`] for a [`Sender`]).
pub const PORT_POLL: Duration = Duration::from_millis(20);

/// How the sender behaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SendOptions {
    /// Flow control (only [`Flow::XonXoff`] is handled here; RTS/CTS is the driver's).
    pub flow: Flow,
    /// Average rate limit (`--pace`), bytes per second.
    pub pace_bytes_per_second: Option<f64>,
    /// Longest wait for room to write, or for XON after XOFF (`--timeout`).
    pub timeout: Duration,
    /// Bytes per write when not pacing.
    pub chunk: usize,
}

impl Default for SendOptions {
    fn default() -> Self {
        Self {
            flow: Flow::XonXoff,
            pace_bytes_per_second: None,
            timeout: Duration::from_secs(30),
            chunk: 64,
        }
    }
}

/// What went wrong on the line.
#[derive(Debug, thiserror::Error)]
pub enum SendFailure {
    /// A read or write failed: the port or the other end is gone.
    #[error("the line failed: {0}")]
    LineGone(#[source] io::Error),
    /// The port took no byte for the whole timeout.
    #[error("write timeout: the port took nothing for {} s", .0.as_secs_f64())]
    WriteTimeout(Duration),
    /// The terminal sent XOFF and no XON within the timeout.
    #[error("the terminal stayed in XOFF for {} s", .0.as_secs_f64())]
    StuckInXoff(Duration),
}

/// A failure with how far the stream got.
#[derive(Debug, thiserror::Error)]
#[error("{failure} after {delivered} bytes ({commands} whole commands) were delivered")]
pub struct SendError {
    /// What happened.
    #[source]
    pub failure: SendFailure,
    /// Bytes delivered (written and drained) before it, counted from the sender's first byte.
    pub delivered: u64,
    /// Whole commands among them.
    pub commands: u64,
}

/// Counts so far, for a progress bar and the final report.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Progress {
    /// Bytes written to the line.
    pub written: u64,
    /// Bytes delivered (written and drained).
    pub delivered: u64,
    /// Whole commands delivered.
    pub commands: u64,
    /// XOFF pauses so far.
    pub xoff_pauses: u64,
    /// Time spent paused by XOFF.
    pub paused: Duration,
    /// Bytes from the terminal other than XON/XOFF (ignored).
    pub other_input: u64,
    /// Time since the first write.
    pub elapsed: Duration,
}

impl Progress {
    /// Average delivered bytes per second.
    pub fn rate(&self) -> f64 {
        self.delivered as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

/// What [`Sender::on_progress`] keeps.
type ProgressCallback = Box<dyn FnMut(&Progress)>;

/// A flow-controlled, optionally paced writer onto a line (module docs).
pub struct Sender<L: Line> {
    line: L,
    options: SendOptions,
    written: u64,
    decoder: tek4115::StreamDecoder,
    /// Ends of decoded commands beyond the delivered count, in order.
    pending_ends: VecDeque<u64>,
    commands: u64,
    paused_since: Option<Instant>,
    pauses: u64,
    paused: Duration,
    other_input: u64,
    started: Option<Instant>,
    pace_origin: Option<(Instant, u64)>,
    failure: Option<SendError>,
    progress: Option<ProgressCallback>,
    last_progress: Option<Instant>,
}

impl<L: Line> Sender<L> {
    /// A sender on `line`.
    pub fn new(line: L, options: SendOptions) -> Self {
        Self {
            line,
            options,
            written: 0,
            decoder: tek4115::StreamDecoder::new(),
            pending_ends: VecDeque::new(),
            commands: 0,
            paused_since: None,
            pauses: 0,
            paused: Duration::ZERO,
            other_input: 0,
            started: None,
            pace_origin: None,
            failure: None,
            progress: None,
            last_progress: None,
        }
    }

    /// Call `f` with the counts at most every 100 ms while sending.
    pub fn on_progress(&mut self, f: impl FnMut(&Progress) + 'static) {
        self.progress = Some(Box::new(f));
    }

    /// The first failure, if any.
    pub fn failure(&self) -> Option<&SendError> {
        self.failure.as_ref()
    }

    /// Take the first failure out.
    pub fn take_failure(&mut self) -> Option<SendError> {
        self.failure.take()
    }

    /// The line.
    pub fn line_mut(&mut self) -> &mut L {
        &mut self.line
    }

    /// Counts so far.
    pub fn progress(&mut self) -> Progress {
        let delivered = self.delivered();
        self.count_commands(delivered);
        Progress {
            written: self.written,
            delivered,
            commands: self.commands,
            xoff_pauses: self.pauses,
            paused: self.paused + self.paused_since.map_or(Duration::ZERO, |t| t.elapsed()),
            other_input: self.other_input,
            elapsed: self.started.map_or(Duration::ZERO, |t| t.elapsed()),
        }
    }

    fn delivered(&mut self) -> u64 {
        let unsent = self.line.unsent().unwrap_or(0).min(self.written);
        self.written - unsent
    }

    fn count_commands(&mut self, delivered: u64) {
        while let Some(item) = self.decoder.next_item() {
            if let Ok(d) = item {
                self.pending_ends.push_back((d.offset + d.len) as u64);
            }
        }
        while self.pending_ends.front().is_some_and(|&e| e <= delivered) {
            self.pending_ends.pop_front();
            self.commands += 1;
        }
    }

    /// Send a whole stream: write every byte, flush, and [`finish`](Self::finish). The delivery
    /// report, or the line failure with how far the stream got.
    pub fn send_all(&mut self, bytes: &[u8]) -> Result<Progress, SendError> {
        use io::Write;
        match self.write_all(bytes).and_then(|()| self.flush()) {
            Ok(()) => self.finish(),
            // a failed write records its failure; an error without one is the line's own
            Err(e) => Err(match self.failure.take() {
                Some(f) => f,
                None => {
                    let delivered = self.delivered();
                    self.count_commands(delivered);
                    SendError {
                        failure: SendFailure::LineGone(e),
                        delivered,
                        commands: self.commands,
                    }
                }
            }),
        }
    }

    /// Wait until the driver has sent everything (or the timeout), mark the end of the stream,
    /// and return the final counts; the failure if there was one.
    pub fn finish(&mut self) -> Result<Progress, SendError> {
        if let Some(f) = self.failure.take() {
            return Err(f);
        }
        let deadline = Instant::now() + self.options.timeout;
        while self.line.unsent().unwrap_or(0) > 0 && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(5));
        }
        self.decoder.finish();
        Ok(self.progress())
    }

    fn fail(&mut self, failure: SendFailure) -> io::Error {
        let delivered = match failure {
            // The driver's queue cannot be asked any more: what was written before the last
            // successful query is all that is known to have left.
            SendFailure::LineGone(_) => {
                self.written.saturating_sub(self.line.unsent().unwrap_or(0))
            }
            _ => self.delivered(),
        };
        self.count_commands(delivered);
        let err = SendError {
            failure,
            delivered,
            commands: self.commands,
        };
        let message = err.to_string();
        self.failure = Some(err);
        io::Error::other(message)
    }

    /// Read what the terminal sent; act on XON/XOFF.
    fn read_input(&mut self, timeout: Duration) -> Result<(), SendFailure> {
        let mut buf = [0u8; 256];
        let n = self
            .line
            .read_some(&mut buf, timeout)
            .map_err(SendFailure::LineGone)?;
        for &b in &buf[..n] {
            match b {
                XOFF if self.options.flow == Flow::XonXoff => {
                    if self.paused_since.is_none() {
                        self.paused_since = Some(Instant::now());
                        self.pauses += 1;
                    }
                }
                XON if self.options.flow == Flow::XonXoff => {
                    if let Some(t) = self.paused_since.take() {
                        self.paused += t.elapsed();
                        self.pace_origin = None;
                    }
                }
                _ => self.other_input += 1,
            }
        }
        Ok(())
    }

    fn report(&mut self) {
        let due = self
            .last_progress
            .is_none_or(|t| t.elapsed() >= PROGRESS_INTERVAL);
        if due && self.progress.is_some() {
            let p = self.progress();
            if let Some(f) = self.progress.as_mut() {
                f(&p);
            }
            self.last_progress = Some(Instant::now());
        }
    }

    fn send_chunk(&mut self, mut chunk: &[u8]) -> Result<(), SendFailure> {
        let mut stalled = Duration::ZERO;
        while !chunk.is_empty() {
            self.read_input(Duration::ZERO)?;
            while let Some(since) = self.paused_since {
                if since.elapsed() > self.options.timeout {
                    return Err(SendFailure::StuckInXoff(since.elapsed()));
                }
                self.read_input(POLL_INTERVAL)?;
                self.report();
            }
            if let Some(rate) = self.options.pace_bytes_per_second {
                let (origin, base) = *self
                    .pace_origin
                    .get_or_insert((Instant::now(), self.written));
                let due = origin + Duration::from_secs_f64((self.written - base) as f64 / rate);
                let now = Instant::now();
                if due > now {
                    std::thread::sleep(due - now);
                } else if now - due > PACE_SLACK {
                    self.pace_origin = Some((now, self.written));
                }
            }
            let t = Instant::now();
            let n = self
                .line
                .write_some(chunk, POLL_INTERVAL)
                .map_err(SendFailure::LineGone)?;
            if n == 0 {
                stalled += t.elapsed();
                if stalled > self.options.timeout {
                    return Err(SendFailure::WriteTimeout(stalled));
                }
                self.pace_origin = None;
            } else {
                stalled = Duration::ZERO;
            }
            self.decoder.push(&chunk[..n]);
            self.written += n as u64;
            chunk = &chunk[n..];
            self.report();
        }
        Ok(())
    }
}

impl<L: Line> io::Write for Sender<L> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if let Some(f) = &self.failure {
            return Err(io::Error::other(f.to_string()));
        }
        self.started.get_or_insert_with(Instant::now);
        let chunk = match self.options.pace_bytes_per_second {
            Some(rate) => {
                ((rate * PACE_TICK_SECONDS).round() as usize).clamp(1, self.options.chunk.max(1))
            }
            None => self.options.chunk.max(1),
        };
        for c in buf.chunks(chunk) {
            if let Err(failure) = self.send_chunk(c) {
                return Err(self.fail(failure));
            }
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        match &self.failure {
            Some(f) => Err(io::Error::other(f.to_string())),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    /// A line whose far end takes `room` bytes per write and answers with scripted input.
    struct Scripted {
        out: Vec<u8>,
        room: usize,
        /// (after this many bytes written, the terminal sends these bytes)
        script: VecDeque<(usize, Vec<u8>)>,
        gone_after: Option<usize>,
    }

    impl Line for Scripted {
        fn write_some(&mut self, buf: &[u8], _t: Duration) -> io::Result<usize> {
            if self.gone_after.is_some_and(|g| self.out.len() >= g) {
                return Err(io::Error::new(io::ErrorKind::BrokenPipe, "gone"));
            }
            let n = buf.len().min(self.room);
            self.out.extend_from_slice(&buf[..n]);
            Ok(n)
        }
        fn read_some(&mut self, buf: &mut [u8], t: Duration) -> io::Result<usize> {
            match self.script.front() {
                Some((at, _)) if *at <= self.out.len() => {
                    let (_, bytes) = self.script.pop_front().unwrap_or_default();
                    buf[..bytes.len()].copy_from_slice(&bytes);
                    Ok(bytes.len())
                }
                _ => {
                    std::thread::sleep(t);
                    Ok(0)
                }
            }
        }
        fn unsent(&mut self) -> Option<u64> {
            Some(0)
        }
    }

    fn stream() -> Vec<u8> {
        let mut v = Vec::new();
        for i in 0..200u16 {
            v.extend_from_slice(format!("\x1bML{}", i % 10).as_bytes());
        }
        v
    }

    #[test]
    fn xoff_pauses_until_xon_and_every_byte_arrives_once() {
        let data = stream();
        let line = Scripted {
            out: Vec::new(),
            room: 7,
            script: VecDeque::from(vec![
                (100, vec![XOFF]),
                (100, vec![b'?', XON]),
                (300, vec![XOFF, XOFF]),
                (300, vec![XON]),
            ]),
            gone_after: None,
        };
        let mut s = Sender::new(line, SendOptions::default());
        s.write_all(&data).unwrap();
        let p = s.finish().unwrap();
        assert_eq!(s.line_mut().out, data);
        assert_eq!(p.xoff_pauses, 2);
        assert_eq!(p.other_input, 1);
        assert_eq!(p.delivered, data.len() as u64);
        assert_eq!(p.commands, 200);
    }

    #[test]
    fn xoff_without_xon_times_out_with_the_counts() {
        let data = stream();
        let line = Scripted {
            out: Vec::new(),
            room: 1000,
            script: VecDeque::from(vec![(130, vec![XOFF])]),
            gone_after: None,
        };
        let mut s = Sender::new(
            line,
            SendOptions {
                timeout: Duration::from_millis(60),
                chunk: 10,
                ..Default::default()
            },
        );
        assert!(s.write_all(&data).is_err());
        let e = s.take_failure().unwrap();
        assert!(matches!(e.failure, SendFailure::StuckInXoff(_)));
        assert_eq!(e.delivered, 130);
        // commands are 4 bytes ("ESC M L d"): 32 whole ones in 130 bytes
        assert_eq!(e.commands, 32);
        assert!(
            e.to_string()
                .contains("after 130 bytes (32 whole commands)")
        );
    }

    #[test]
    fn a_line_gone_is_reported_and_later_writes_fail_at_once() {
        let data = stream();
        let line = Scripted {
            out: Vec::new(),
            room: 1000,
            script: VecDeque::new(),
            gone_after: Some(64),
        };
        let mut s = Sender::new(line, SendOptions::default());
        assert!(s.write_all(&data).is_err());
        assert!(s.write(b"x").is_err());
        let e = s.finish().unwrap_err();
        assert!(matches!(e.failure, SendFailure::LineGone(_)));
        assert_eq!(e.delivered, 64);
        assert_eq!(e.commands, 16);
    }

    #[test]
    fn flow_none_ignores_xoff() {
        let data = stream();
        let line = Scripted {
            out: Vec::new(),
            room: 1000,
            script: VecDeque::from(vec![(10, vec![XOFF])]),
            gone_after: None,
        };
        let mut s = Sender::new(
            line,
            SendOptions {
                flow: Flow::None,
                timeout: Duration::from_millis(50),
                ..Default::default()
            },
        );
        s.write_all(&data).unwrap();
        assert_eq!(s.finish().unwrap().xoff_pauses, 0);
    }
}
