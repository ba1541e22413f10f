//! Every file the CLI writes goes through this module, so that no output is ever lost or left
//! half-written:
//!
//! - [`AtomicFile`] writes to a temporary file in the destination's folder and renames it into
//!   place only after every byte was written and flushed ([`AtomicFile::commit`]; synced to
//!   disk first when [`SYNC_ENV`] asks for it, see [`sync_requested`]). A kill, a full disk or
//!   an error mid-way leaves the previous file untouched (the temporary file is removed on
//!   drop).
//! - [`Destination`] is what `-o` names: a path, or `-` for standard output (written directly,
//!   never renamed: for `tunnelvis … -o - | tunnelvis send -`); or, for `.tek` writers,
//!   `--port PATH` (send while rendering, through [`wire::Sender`] with the serial flags of
//!   [`crate::serial_args::SerialArgs`]). A line failure is a [`LineFailure`]: exit code 3,
//!   "resumable".
//! - [`check_output`] validates the path, its extension and its folder *before* long work starts.
//! - [`write_png`] encodes a PNG through a checked writer (the `image` crate's `save` does not
//!   surface a failing final flush).
//! - [`StreamSummary`] is the one summary line every `.tek` writer prints: bytes, commands and the
//!   time on a serial line at 9600 and 38400 baud (bytes × 10 / baud: 8 data bits plus start and
//!   stop bit).

use std::ffi::OsString;
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::{Context, bail};

use crate::serial_args::SerialArgs;

/// Where an output goes: a file (written atomically), standard output (`-o -`) or a serial
/// port (`--port PATH`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Destination {
    /// Standard output, written as the bytes are produced.
    Stdout,
    /// A file, written to a temporary sibling and renamed into place when complete.
    File(PathBuf),
    /// A serial port (or a pseudo-terminal's slave), with the line flags.
    Port(SerialArgs),
}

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

impl Destination {
    /// `-` is standard output; anything else a file path.
    pub fn from_arg(path: &Path) -> Self {
        if path.as_os_str() == "-" {
            Self::Stdout
        } else {
            Self::File(path.to_path_buf())
        }
    }

    /// A `.tek` writer's destination: `--port PATH` when given, else `-o` (checked to be a
    /// `.tek` file or `-`).
    pub fn for_tek(output: Option<&Path>, serial: &SerialArgs) -> anyhow::Result<Self> {
        match (serial.port(), output) {
            (Some(_), None) => {
                serial.settings().validate()?;
                Ok(Self::Port(serial.clone()))
            }
            (Some(_), Some(_)) => bail!("give either -o or --port, not both"),
            (None, Some(p)) => {
                check_output(p, &["tek"], Some("tek"))?;
                Ok(Self::from_arg(p))
            }
            (None, None) => bail!("give -o FILE.tek (or -o - for standard output) or --port PATH"),
        }
    }

    /// How the destination is named in messages.
    pub fn display(&self) -> String {
        match self {
            Self::Stdout => "standard output".to_string(),
            Self::File(p) => p.display().to_string(),
            Self::Port(s) => s.port().map_or_else(
                || "the serial port".to_string(),
                |p| p.display().to_string(),
            ),
        }
    }

    /// Open it for writing. The writer must be finished with [`OutputWriter::finish`]; a writer
    /// dropped without it leaves no file behind (and any previous file as it was).
    pub fn create(&self) -> anyhow::Result<OutputWriter> {
        Ok(match self {
            Self::Stdout => OutputWriter::Stdout(BufWriter::with_capacity(1 << 16, io::stdout())),
            // A device or pipe named by path (`/dev/null`, `/dev/stdout`, a FIFO) is written
            // directly: renaming a temporary file over it would replace the device node.
            Self::File(p) if fs::metadata(p).is_ok_and(|m| !m.is_file() && !m.is_dir()) => {
                let file = fs::OpenOptions::new()
                    .write(true)
                    .open(p)
                    .with_context(|| format!("cannot open {}", p.display()))?;
                OutputWriter::Device(BufWriter::with_capacity(1 << 16, file), p.clone())
            }
            Self::File(p) => OutputWriter::File(AtomicFile::create(p)?),
            Self::Port(s) => OutputWriter::Port(Box::new(PortWriter::open(s)?)),
        })
    }
}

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
    fn line_failure(&mut self) -> Option<anyhow::Error> {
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
                crate::serial_args::shell_word(&self.path),
                self.serial.to_flags(),
                e.delivered
            ),
        })
    }

    /// Wait for the line to drain; the sent line on stderr.
    fn finish(mut self) -> anyhow::Result<()> {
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

/// A writer opened by [`Destination::create`].
pub enum OutputWriter {
    /// Buffered standard output.
    Stdout(BufWriter<io::Stdout>),
    /// An atomic file.
    File(AtomicFile),
    /// A device or pipe named by path, written in place.
    Device(BufWriter<File>, PathBuf),
    /// A serial port.
    Port(Box<PortWriter>),
}

impl OutputWriter {
    /// Flush everything and, for a file, rename it into place. Errors name the destination.
    pub fn finish(self) -> anyhow::Result<()> {
        match self {
            Self::Stdout(mut w) => w.flush().context("cannot write to standard output"),
            Self::File(f) => f.commit(),
            Self::Device(mut w, path) => w
                .flush()
                .with_context(|| format!("cannot write {}", path.display())),
            Self::Port(p) => p.finish(),
        }
    }

    /// After a failed write: the line failure, if the port is what failed.
    pub fn line_failure(&mut self) -> Option<anyhow::Error> {
        match self {
            Self::Port(p) => p.line_failure(),
            _ => None,
        }
    }
}

impl Write for OutputWriter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Self::Stdout(w) => w.write(buf),
            Self::File(f) => f.write(buf),
            Self::Device(w, _) => w.write(buf),
            Self::Port(p) => p.sender.write(buf),
        }
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Self::Stdout(w) => w.write_all(buf),
            Self::File(f) => f.write_all(buf),
            Self::Device(w, _) => w.write_all(buf),
            Self::Port(p) => p.sender.write_all(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match self {
            Self::Stdout(w) => w.flush(),
            Self::File(f) => f.flush(),
            Self::Device(w, _) => w.flush(),
            Self::Port(p) => p.sender.flush(),
        }
    }
}

/// A file written under a temporary name in the destination's folder and renamed into place by
/// [`commit`](Self::commit). Dropping it uncommitted removes the temporary file.
pub struct AtomicFile {
    final_path: PathBuf,
    temp_path: PathBuf,
    writer: Option<BufWriter<File>>,
}

/// The environment variable that asks [`AtomicFile::commit`] to sync every output to disk
/// before the rename.
pub const SYNC_ENV: &str = "TUNNELVIS_FSYNC";

/// Whether outputs are synced to disk before they are renamed into place: only when
/// [`SYNC_ENV`] is set to anything but `0` or the empty string.
///
/// The rename alone makes an output atomic for every failure of the run itself (an error, a
/// kill, a full disk): the final name shows the previous file or the complete new one, never a
/// partial one. A sync adds durability across an operating-system crash or power loss, at a
/// cost of ≈ 10 ms per file on this machine's ext4 (measured on `tunnelvis volume`; 1000
/// frames of `animate -o frames/%04d.png` would pay it 1000 times), so it is asked for, not
/// the default (as for `cp` or an image library's save).
pub fn sync_requested() -> bool {
    static REQUESTED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *REQUESTED.get_or_init(|| std::env::var_os(SYNC_ENV).is_some_and(|v| !v.is_empty() && v != "0"))
}

/// Distinguishes temporary files of one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

impl AtomicFile {
    /// Create the temporary file beside `path` (`.NAME.tunnelvis-PID-N.tmp`).
    pub fn create(path: &Path) -> anyhow::Result<Self> {
        let name = path
            .file_name()
            .with_context(|| format!("{}: not a file name", path.display()))?;
        let mut temp_name = OsString::from(".");
        temp_name.push(name);
        temp_name.push(format!(
            ".tunnelvis-{}-{}.tmp",
            std::process::id(),
            TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let temp_path = path.with_file_name(temp_name);
        let file = File::create(&temp_path)
            .with_context(|| format!("cannot create {}", path.display()))?;
        Ok(Self {
            final_path: path.to_path_buf(),
            temp_path,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// Flush, sync to disk if [`sync_requested`], and rename into place.
    pub fn commit(mut self) -> anyhow::Result<()> {
        let what = || format!("cannot write {}", self.final_path.display());
        let writer = self.writer.take().expect("an AtomicFile is committed once");
        let file = writer
            .into_inner()
            .map_err(|e| e.into_error())
            .with_context(what)?;
        if sync_requested() {
            file.sync_all().with_context(what)?;
        }
        drop(file);
        fs::rename(&self.temp_path, &self.final_path).with_context(what)?;
        Ok(())
    }

    fn writer(&mut self) -> io::Result<&mut BufWriter<File>> {
        self.writer
            .as_mut()
            .ok_or_else(|| io::Error::other("write after commit"))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer()?.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer()?.write_all(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.writer()?.flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            // Not committed: the previous file (if any) stays; the partial one goes.
            let _ = fs::remove_file(&self.temp_path);
        }
    }
}

/// Write a whole output through `body`, atomically for a file; errors name the destination.
pub fn write_with(
    destination: &Destination,
    body: impl FnOnce(&mut OutputWriter) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let mut w = destination.create()?;
    if let Err(e) = body(&mut w) {
        return Err(w
            .line_failure()
            .unwrap_or_else(|| e.context(format!("cannot write {}", destination.display()))));
    }
    w.finish()
}

/// The lower-case extension of a path ("" when it has none).
pub fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// Check an output before any long work: its extension is one of `allowed` (returned
/// lower-case), it is not a directory, and its folder exists. `-` (standard output) is accepted
/// when `stdout_ext` is given, and returns that extension (e.g. `"tek"`).
pub fn check_output(
    path: &Path,
    allowed: &[&str],
    stdout_ext: Option<&str>,
) -> anyhow::Result<String> {
    if path.as_os_str() == "-" {
        return match stdout_ext {
            Some(ext) => Ok(ext.to_string()),
            None => bail!(
                "-o -: this output cannot go to standard output; name a .{} file",
                allowed.join(", .")
            ),
        };
    }
    let ext = extension(path);
    if !allowed.contains(&ext.as_str()) {
        bail!(
            "{}: unknown output type {:?}; use {}",
            path.display(),
            ext,
            allowed
                .iter()
                .map(|e| format!(".{e}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    if path.is_dir() {
        bail!("{}: is a directory, not an output file", path.display());
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !parent.is_dir() {
        bail!(
            "{}: the folder {} does not exist",
            path.display(),
            parent.display()
        );
    }
    Ok(ext)
}

/// Encode an RGB image as PNG into `w`, surfacing every write error.
pub fn encode_png(image: &image::RgbImage, w: &mut impl Write) -> anyhow::Result<()> {
    use image::ImageEncoder;
    image::codecs::png::PngEncoder::new(&mut *w)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgb8,
        )
        .context("PNG encoding failed")?;
    w.flush().context("flush failed")
}

/// Write an RGB image as a PNG file, atomically.
pub fn write_png(image: &image::RgbImage, path: &Path) -> anyhow::Result<()> {
    write_with(&Destination::File(path.to_path_buf()), |w| {
        encode_png(image, w)
    })
}

/// Baud rates every `.tek` summary reports.
pub const SUMMARY_BAUD_RATES: [u32; 2] = [9600, 38400];

/// The size of a written `.tek` stream and its time on a serial line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StreamSummary {
    /// Bytes in the stream.
    pub bytes: u64,
    /// Commands in the stream.
    pub commands: u64,
}

impl StreamSummary {
    /// Seconds on a line at `baud` (10 bits per byte).
    pub fn seconds_at(&self, baud: u32) -> f64 {
        self.bytes as f64 * 10.0 / f64::from(baud.max(1))
    }

    /// The summary line, e.g.
    /// `stream: 143728 bytes, 1034 commands; 149.7 s at 9600 baud, 37.4 s at 38400 baud`.
    pub fn line(&self) -> String {
        let times: Vec<String> = SUMMARY_BAUD_RATES
            .iter()
            .map(|&b| format!("{:.1} s at {b} baud", self.seconds_at(b)))
            .collect();
        format!(
            "stream: {} bytes, {} command{}; {}",
            self.bytes,
            self.commands,
            if self.commands == 1 { "" } else { "s" },
            times.join(", ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("tunnelvis-output-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn uncommitted_file_keeps_the_previous_one_and_leaves_no_temporary() {
        let dir = scratch("keep");
        let path = dir.join("out.tek");
        fs::write(&path, b"old").unwrap();
        {
            let mut f = AtomicFile::create(&path).unwrap();
            f.write_all(b"new, half written").unwrap();
            // dropped without commit
        }
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert_eq!(
            fs::read_dir(&dir).unwrap().count(),
            1,
            "temporary file removed"
        );
    }

    #[test]
    fn committed_file_replaces_the_previous_one() {
        let dir = scratch("commit");
        let path = dir.join("out.csv");
        fs::write(&path, b"old").unwrap();
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"new").unwrap();
        f.commit().unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"new");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
    }

    #[test]
    fn failing_body_keeps_the_previous_file() {
        let dir = scratch("body");
        let path = dir.join("out.png");
        fs::write(&path, b"old").unwrap();
        let err = write_with(&Destination::File(path.clone()), |w| {
            w.write_all(b"partial")?;
            bail!("render failed")
        })
        .unwrap_err();
        assert!(format!("{err:#}").contains("render failed"));
        assert_eq!(fs::read(&path).unwrap(), b"old");
    }

    #[test]
    fn output_checks_happen_before_work() {
        let dir = scratch("check");
        assert_eq!(
            check_output(&dir.join("a.PNG"), &["png", "tek"], None).unwrap(),
            "png"
        );
        let e = check_output(&dir.join("a.jpg"), &["png", "tek"], None).unwrap_err();
        assert!(e.to_string().contains("use .png, .tek"), "{e}");
        let e = check_output(&dir.join("no/such/a.png"), &["png"], None).unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        let d = dir.join("d.png");
        fs::create_dir(&d).unwrap();
        assert!(check_output(&d, &["png"], None).is_err());
        assert_eq!(
            check_output(Path::new("-"), &["tek"], Some("tek")).unwrap(),
            "tek"
        );
        assert!(check_output(Path::new("-"), &["png"], None).is_err());
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn a_device_is_written_in_place_never_replaced() {
        // /dev/full stays the device (no temporary file renamed over it) and the write fails.
        let dest = Destination::File(PathBuf::from("/dev/full"));
        let err = write_with(&dest, |w| {
            w.write_all(&[0u8; 1 << 17])?;
            Ok(())
        })
        .unwrap_err();
        assert!(format!("{err:#}").contains("/dev/full"), "{err:#}");
        let meta = fs::metadata("/dev/full").unwrap();
        assert!(!meta.is_file(), "/dev/full must still be a device");
        // /dev/null accepts the bytes
        write_with(&Destination::File(PathBuf::from("/dev/null")), |w| {
            w.write_all(b"x")?;
            Ok(())
        })
        .unwrap();
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn png_to_a_full_device_is_an_error() {
        let img = image::RgbImage::new(64, 64);
        let mut f = fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        assert!(encode_png(&img, &mut f).is_err());
    }

    #[test]
    fn summary_line_states_bytes_commands_and_line_times() {
        let s = StreamSummary {
            bytes: 143_728,
            commands: 1034,
        };
        assert_eq!(
            s.line(),
            "stream: 143728 bytes, 1034 commands; 149.7 s at 9600 baud, 37.4 s at 38400 baud"
        );
    }
}
