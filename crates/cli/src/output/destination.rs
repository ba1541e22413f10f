//! What `-o` names ([`Destination`]: a file, standard output or a serial port), the writer
//! that goes there ([`OutputWriter`]), and the checks of an output before any long work.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use super::atomic::AtomicFile;
use super::port::PortWriter;
use crate::flags::serial::SerialArgs;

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
            Self::Port(p) => p.write(buf),
        }
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Self::Stdout(w) => w.write_all(buf),
            Self::File(f) => f.write_all(buf),
            Self::Device(w, _) => w.write_all(buf),
            Self::Port(p) => p.write_all(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match self {
            Self::Stdout(w) => w.flush(),
            Self::File(f) => f.flush(),
            Self::Device(w, _) => w.flush(),
            Self::Port(p) => p.flush(),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::scratch;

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
}
