//! [`AtomicFile`]: an output written under a temporary name in its folder and renamed into
//! place when complete, so a failed run keeps the previous file.

use std::ffi::OsString;
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::Context;

use super::interrupt;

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
        // registered first: a signal right after the create still finds it
        interrupt::register(&temp_path);
        let file = File::create(&temp_path).map_err(|e| {
            interrupt::unregister(&temp_path);
            anyhow::Error::new(e).context(format!("cannot create {}", path.display()))
        })?;
        Ok(Self {
            final_path: path.to_path_buf(),
            temp_path,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// Flush, sync to disk if [`sync_requested`], and rename into place. On any failure
    /// (a full disk at the flush, a rename refused) the temporary file is removed and the
    /// previous file stays.
    pub fn commit(mut self) -> anyhow::Result<()> {
        self.finish_writing()?;
        if let Err(e) = interrupt::rename_into_place(&self.temp_path, &self.final_path) {
            self.discard();
            return Err(anyhow::Error::new(e)
                .context(format!("cannot write {}", self.final_path.display())));
        }
        Ok(())
    }

    /// The file this becomes.
    pub fn final_path(&self) -> &Path {
        &self.final_path
    }

    /// The temporary file being written (empty once removed).
    pub(super) fn temp_path(&self) -> &Path {
        &self.temp_path
    }

    /// Flush, (if asked) sync and close the temporary file, keeping it to be renamed by
    /// [`commit`](Self::commit) or by a [`super::group::FileGroup`] (a group of a thousand
    /// frames holds no open file and no buffer per frame). Later writes fail. A failure
    /// removes the temporary file.
    pub fn finish_writing(&mut self) -> anyhow::Result<()> {
        let what = format!("cannot write {}", self.final_path.display());
        let Some(writer) = self.writer.take() else {
            return Ok(());
        };
        let result = writer
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|file| {
                if sync_requested() {
                    file.sync_all()
                } else {
                    Ok(())
                }
            });
        if let Err(e) = result {
            self.discard();
            return Err(anyhow::Error::new(e).context(what));
        }
        Ok(())
    }

    /// Remove the temporary file (and forget it).
    fn discard(&mut self) {
        self.writer = None;
        let _ = fs::remove_file(&self.temp_path);
        interrupt::unregister(&self.temp_path);
        self.temp_path = PathBuf::new();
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
        // Not committed (or committed and already renamed: then the temporary path no longer
        // exists and the removal does nothing): the previous file (if any) stays; the partial
        // one goes.
        if !self.temp_path.as_os_str().is_empty() && self.temp_path.exists() {
            self.discard();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::scratch;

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
    fn a_failed_rename_removes_its_temporary() {
        // the rename onto a non-empty directory fails after every byte was written: the
        // temporary file used to stay beside it
        let dir = scratch("rename");
        let path = dir.join("out.png");
        fs::create_dir_all(path.join("inside")).unwrap();
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"complete").unwrap();
        let e = f.commit().unwrap_err();
        assert!(format!("{e:#}").contains("out.png"), "{e:#}");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.png")]);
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
}
