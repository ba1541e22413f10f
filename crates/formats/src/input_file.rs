//! Inputs are regular files. A FIFO blocks the reader until something writes to it, and a
//! device such as `/dev/zero` never ends, so every reader of this crate checks what a path is
//! (by `stat`, which never blocks) before it opens it, and refuses anything but a regular file
//! with an error naming the path. Standard input is not a volume source (`-` is taken only by
//! the verbs that read `.tek` streams or write to standard output).

use std::fs::File;
use std::path::Path;

use crate::error::FormatError;

/// Refuse `path` unless it is a regular file (symbolic links are followed); a directory gets
/// [`FormatError::IsDirectory`], a FIFO, socket or device an I/O error that says so.
pub fn check_regular(path: &Path) -> Result<(), FormatError> {
    let meta = std::fs::metadata(path).map_err(|e| FormatError::io(path, e))?;
    if meta.is_dir() {
        return Err(FormatError::IsDirectory {
            path: path.to_path_buf(),
        });
    }
    if !meta.is_file() {
        return Err(FormatError::io(path, not_regular()));
    }
    Ok(())
}

/// The error for a path that is neither a regular file nor a directory.
pub fn not_regular() -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        "not a regular file (a FIFO, socket or device): inputs are read from regular files only",
    )
}

/// Read a whole regular file.
pub fn read(path: &Path) -> Result<Vec<u8>, FormatError> {
    check_regular(path)?;
    std::fs::read(path).map_err(|e| FormatError::io(path, e))
}

/// Open a regular file for reading.
pub fn open(path: &Path) -> Result<File, FormatError> {
    check_regular(path)?;
    File::open(path).map_err(|e| FormatError::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[cfg(target_os = "linux")]
    fn devices_fifos_and_directories_are_refused_without_blocking() {
        let e = read(Path::new("/dev/zero")).unwrap_err().to_string();
        assert!(e.starts_with("/dev/zero: not a regular file"), "{e}");
        let dir = std::env::temp_dir().join(format!("tunnelvis-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fifo = dir.join("p.raw");
        let _ = std::fs::remove_file(&fifo);
        // mkfifo(1): no libc binding in this crate
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = open(&fifo).unwrap_err().to_string();
            assert!(e.contains("not a regular file"), "{e}");
        }
        assert!(matches!(read(&dir), Err(FormatError::IsDirectory { .. })));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
