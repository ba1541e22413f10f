//! A `.tek` stream sent to a serial port while it is produced ([`PortWriter`], through
//! [`wire::Sender`] with the serial flags), the resumable [`LineFailure`] and the send's progress
//! bar and last line.

use anyhow::Context;

use crate::flags::serial::SerialArgs;

/// The line to the terminal failed part-way (exit code 3: resumable). The message says how
/// many bytes and whole commands were delivered and how to resume.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LineFailure {
    /// The whole message (several lines).
    pub message: String,
}

impl std::fmt::Display for LineFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for LineFailure {}

/// The exit code of a [`LineFailure`].
pub const EXIT_RESUMABLE: u8 = 3;

/// A `.tek` stream sent to a port as it is produced, with a progress bar on stderr.
pub struct PortWriter {
    sender: wire::Sender<wire::Port>,
    serial: SerialArgs,
    path: String,
    bar: indicatif::ProgressBar,
}

impl PortWriter {
    /// Open the port with the line settings.
    pub fn open(serial: &SerialArgs) -> anyhow::Result<Self> {
        let path = serial
            .port()
            .context("no --port given")?
            .display()
            .to_string();
        let port = serial
            .settings()
            .open(&path, std::time::Duration::from_millis(20))?;
        let mut sender = wire::Sender::new(port, serial.send_options());
        let bar = progress_bar(None);
        let b = bar.clone();
        sender.on_progress(move |p| {
            b.set_position(p.delivered);
            b.set_message(format!("{} commands, {} XOFF", p.commands, p.xoff_pauses));
        });
        Ok(Self {
            sender,
            serial: serial.clone(),
            path,
            bar,
        })
    }

    /// The failure as a [`LineFailure`] (resume through a file: the stream is not kept).
    pub(super) fn line_failure(&mut self) -> Option<anyhow::Error> {
        let e = self.sender.take_failure()?;
        Some(self.resumable(&e))
    }

    fn resumable(&self, e: &wire::SendError) -> anyhow::Error {
        self.bar.abandon();
        anyhow::Error::new(LineFailure {
            message: format!(
                "{}: {}\ndelivered: {} bytes, {} whole commands\nresume: write the same stream \
                 to a file (this command with -o FILE.tek instead of --port), then run\n  \
                 tunnelvis send FILE.tek --port {} {} --resume-from {}",
                self.path,
                e.failure,
                e.delivered,
                e.commands,
                crate::flags::serial::shell_word(&self.path),
                self.serial.to_flags(),
                e.delivered
            ),
        })
    }

    /// Wait for the line to drain; the sent line on stderr.
    pub(super) fn finish(mut self) -> anyhow::Result<()> {
        match self.sender.finish() {
            Ok(p) => {
                self.bar.finish_and_clear();
                eprintln!("{}", sent_line(&p, &self.path));
                Ok(())
            }
            Err(e) => Err(self.resumable(&e)),
        }
    }
}

impl std::io::Write for PortWriter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.sender.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.sender.write_all(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.sender.flush()
    }
}

/// The progress bar of a send: bytes, rate, ETA (spinner when the total is unknown). Hidden when
/// stderr is not a terminal.
pub fn progress_bar(total: Option<u64>) -> indicatif::ProgressBar {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    let bar = match total {
        Some(t) => ProgressBar::with_draw_target(Some(t), ProgressDrawTarget::stderr()),
        None => ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr()),
    };
    let template = if total.is_some() {
        "{bytes}/{total_bytes} [{bar:30}] {bytes_per_sec}, ETA {eta} ({msg})"
    } else {
        "{spinner} {bytes} sent, {bytes_per_sec} ({msg})"
    };
    bar.set_style(
        ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// `sent: N bytes, M commands to PORT in T s (R bytes/s); XOFF pauses: K (P s)`.
pub fn sent_line(p: &wire::Progress, port: &str) -> String {
    format!(
        "sent: {} bytes, {} commands to {port} in {:.2} s ({:.0} bytes/s); XOFF pauses: {} ({:.2} s)",
        p.delivered,
        p.commands,
        p.elapsed.as_secs_f64(),
        p.rate(),
        p.xoff_pauses,
        p.paused.as_secs_f64()
    )
}
