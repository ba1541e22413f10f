//! Time sequences of volumes (report Ch. 5.3: "a time sequence of volumes … displayed as a
//! movie"): which files make the frames, in which order, and frames packed in one raw file.
//!
//! * A directory: its regular files (hidden ones skipped) in natural order.
//! * A glob in the last path component (`*` any run, `?` one character, `[abc]`/`[a-z]` a set):
//!   the matching files in natural order.
//! * A numbered pattern with one printf field `%d` or `%0Nd`: frames 0, 1, 2, … (or from 1 when
//!   frame 0 is absent) until the first missing number.
//! * A list of files: natural order too (a shell-expanded glob arrives in byte order).
//!
//! Natural order compares runs of digits by value and everything else byte by byte, so `f2`
//! comes before `f10` and `f02` ties with `f2` broken by the text.

use crate::error::FormatError;
use std::cmp::Ordering;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// Natural order of two names (module docs).
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if a[i].is_ascii_digit() && b[j].is_ascii_digit() {
            let (si, sj) = (i, j);
            while i < a.len() && a[i].is_ascii_digit() {
                i += 1;
            }
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
            let (da, db) = (trim_zeros(&a[si..i]), trim_zeros(&b[sj..j]));
            let by_value = da.len().cmp(&db.len()).then_with(|| da.cmp(db));
            if by_value != Ordering::Equal {
                return by_value;
            }
        } else {
            if a[i] != b[j] {
                return a[i].cmp(&b[j]);
            }
            i += 1;
            j += 1;
        }
    }
    (a.len() - i).cmp(&(b.len() - j)).then_with(|| a.cmp(b))
}

fn trim_zeros(d: &[u8]) -> &[u8] {
    let n = d.iter().take_while(|&&c| c == b'0').count();
    &d[n.min(d.len().saturating_sub(1))..]
}

/// Sort paths by the natural order of their full text.
pub fn sort_natural(paths: &mut [PathBuf]) {
    paths.sort_by(|a, b| natural_cmp(&a.to_string_lossy(), &b.to_string_lossy()));
}

/// True if `name` matches the glob `pattern` (`*`, `?`, `[set]`, `[a-z]`, `[!set]`).
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    glob_at(&p, &n)
}

fn glob_at(p: &[char], n: &[char]) -> bool {
    match p.first() {
        None => n.is_empty(),
        Some('*') => (0..=n.len()).any(|k| glob_at(&p[1..], &n[k..])),
        Some('?') => !n.is_empty() && glob_at(&p[1..], &n[1..]),
        Some('[') => {
            let Some(close) = p.iter().skip(1).position(|&c| c == ']').map(|x| x + 1) else {
                return n.first() == Some(&'[') && glob_at(&p[1..], &n[1..]);
            };
            let Some(&c) = n.first() else { return false };
            let mut set = &p[1..close];
            let negate = matches!(set.first(), Some('!') | Some('^'));
            if negate {
                set = &set[1..];
            }
            let mut hit = false;
            let mut k = 0;
            while k < set.len() {
                if k + 2 < set.len() && set[k + 1] == '-' {
                    hit |= set[k] <= c && c <= set[k + 2];
                    k += 3;
                } else {
                    hit |= set[k] == c;
                    k += 1;
                }
            }
            hit != negate && glob_at(&p[close + 1..], &n[1..])
        }
        Some(&ch) => n.first() == Some(&ch) && glob_at(&p[1..], &n[1..]),
    }
}

/// True if the text has glob characters.
pub fn is_glob(s: &str) -> bool {
    s.contains(['*', '?', '['])
}

/// The printf field of a numbered pattern: (prefix, width, suffix) for `…%0Nd…` / `…%d…`.
pub fn numbered_pattern(s: &str) -> Option<(String, usize, String)> {
    let at = s.find('%')?;
    let rest = &s[at + 1..];
    let digits = rest.chars().take_while(|c| c.is_ascii_digit()).count();
    if rest[digits..].starts_with('d') {
        let width = rest[..digits].parse().unwrap_or(0);
        let suffix = &rest[digits + 1..];
        if suffix.contains('%') {
            return None;
        }
        Some((s[..at].to_string(), width, suffix.to_string()))
    } else {
        None
    }
}

/// Fill a numbered pattern with frame `n`.
pub fn fill_pattern(pattern: &(String, usize, String), n: usize) -> String {
    format!("{}{:0width$}{}", pattern.0, n, pattern.2, width = pattern.1)
}

/// The frame files one input names (module docs); a plain file is one frame.
pub fn list_frames(input: &Path) -> Result<Vec<PathBuf>, FormatError> {
    let text = input.to_string_lossy().into_owned();
    let not_found = |what: &str| {
        FormatError::io(
            input,
            std::io::Error::new(std::io::ErrorKind::NotFound, what.to_string()),
        )
    };
    if input.is_dir() {
        let mut files = Vec::new();
        for entry in std::fs::read_dir(input).map_err(|e| FormatError::io(input, e))? {
            let entry = entry.map_err(|e| FormatError::io(input, e))?;
            let path = entry.path();
            let hidden = entry.file_name().to_string_lossy().starts_with('.');
            if !hidden && path.is_file() {
                files.push(path);
            }
        }
        sort_natural(&mut files);
        if files.is_empty() {
            return Err(not_found("the directory holds no frame files"));
        }
        return Ok(files);
    }
    if let Some(pattern) = numbered_pattern(&text) {
        let first = if Path::new(&fill_pattern(&pattern, 0)).is_file() {
            0
        } else {
            1
        };
        let files: Vec<PathBuf> = (first..)
            .map(|n| PathBuf::from(fill_pattern(&pattern, n)))
            .take_while(|p| p.is_file())
            .collect();
        if files.is_empty() {
            return Err(not_found(
                "no file matches the numbered pattern (tried frames 0 and 1)",
            ));
        }
        return Ok(files);
    }
    let name = input
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    if is_glob(&name) {
        let dir = match input.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let mut files = Vec::new();
        for entry in std::fs::read_dir(&dir).map_err(|e| FormatError::io(&dir, e))? {
            let entry = entry.map_err(|e| FormatError::io(&dir, e))?;
            if glob_match(&name, &entry.file_name().to_string_lossy()) && entry.path().is_file() {
                files.push(entry.path());
            }
        }
        sort_natural(&mut files);
        if files.is_empty() {
            return Err(not_found("no file matches the glob"));
        }
        return Ok(files);
    }
    Ok(vec![input.to_path_buf()])
}

/// A byte window [start, start + len) of a seekable reader, itself seekable from 0: one frame
/// of a multi-frame raw file for [`crate::raw::RawReader::with_length`].
#[derive(Debug)]
pub struct ByteWindow<R> {
    inner: R,
    start: u64,
    len: u64,
    pos: u64,
}

impl<R: Seek> ByteWindow<R> {
    /// The window of `len` bytes at `start`.
    pub fn new(mut inner: R, start: u64, len: u64) -> std::io::Result<Self> {
        inner.seek(SeekFrom::Start(start))?;
        Ok(Self {
            inner,
            start,
            len,
            pos: 0,
        })
    }
}

impl<R: Read> Read for ByteWindow<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let left = self.len.saturating_sub(self.pos);
        let n = (buf.len() as u64).min(left) as usize;
        let got = self.inner.read(&mut buf[..n])?;
        self.pos += got as u64;
        Ok(got)
    }
}

impl<R: Seek> Seek for ByteWindow<R> {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        let target = match to {
            SeekFrom::Start(p) => p as i128,
            SeekFrom::End(d) => self.len as i128 + d as i128,
            SeekFrom::Current(d) => self.pos as i128 + d as i128,
        };
        if target < 0 {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "seek before the start of the frame",
            ));
        }
        let target = target as u64;
        self.inner.seek(SeekFrom::Start(self.start + target))?;
        self.pos = target;
        Ok(target)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_order() {
        let mut v = vec!["f10.raw", "f2.raw", "f1.raw", "f02.raw", "g.raw", "f.raw"];
        v.sort_by(|a, b| natural_cmp(a, b));
        assert_eq!(
            v,
            ["f.raw", "f1.raw", "f02.raw", "f2.raw", "f10.raw", "g.raw"]
        );
        assert_eq!(natural_cmp("a0", "a00"), Ordering::Less);
        assert_eq!(natural_cmp("x9y", "x10y"), Ordering::Less);
    }

    #[test]
    fn globs_and_patterns() {
        assert!(glob_match("f*.raw", "f10.raw"));
        assert!(!glob_match("f*.raw", "f10.vti"));
        assert!(glob_match("f?.raw", "f1.raw"));
        assert!(glob_match("f[0-3].raw", "f2.raw"));
        assert!(!glob_match("f[!0-3].raw", "f2.raw"));
        assert_eq!(
            numbered_pattern("frames/%04d.png"),
            Some(("frames/".to_string(), 4, ".png".to_string()))
        );
        assert_eq!(
            fill_pattern(&numbered_pattern("a%03d.b").unwrap(), 7),
            "a007.b"
        );
        assert_eq!(numbered_pattern("plain.png"), None);
        assert_eq!(numbered_pattern("100%.png"), None);
    }

    #[test]
    fn window_reads_its_frame() {
        let bytes: Vec<u8> = (0..20).collect();
        let mut w = ByteWindow::new(std::io::Cursor::new(bytes), 5, 10).unwrap();
        let mut out = Vec::new();
        w.read_to_end(&mut out).unwrap();
        assert_eq!(out, (5..15).collect::<Vec<u8>>());
        w.seek(SeekFrom::Start(8)).unwrap();
        let mut two = [0u8; 4];
        let n = w.read(&mut two).unwrap();
        assert_eq!(&two[..n], &[13, 14]);
    }
}
