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

/// One element of a glob pattern.
#[derive(Debug, Clone, PartialEq, Eq)]
enum GlobToken {
    /// `*`: any run of characters (consecutive stars are one).
    Star,
    /// `?`: any one character.
    Any,
    /// `[set]` / `[!set]` / `[^set]`: one character in (or not in) the set of
    /// `(first, last)` ranges (a single character is the range `(c, c)`).
    Set(bool, Vec<(char, char)>),
    /// A character that must be there.
    Literal(char),
}

fn glob_tokens(pattern: &str) -> Vec<GlobToken> {
    let p: Vec<char> = pattern.chars().collect();
    let mut tokens = Vec::with_capacity(p.len());
    let mut k = 0;
    while k < p.len() {
        match p[k] {
            '*' => {
                if tokens.last() != Some(&GlobToken::Star) {
                    tokens.push(GlobToken::Star);
                }
                k += 1;
            }
            '?' => {
                tokens.push(GlobToken::Any);
                k += 1;
            }
            '[' => match p[k + 1..].iter().position(|&c| c == ']') {
                // an unclosed `[` is a literal bracket
                None => {
                    tokens.push(GlobToken::Literal('['));
                    k += 1;
                }
                Some(len) => {
                    let mut set = &p[k + 1..k + 1 + len];
                    let negate = matches!(set.first(), Some('!') | Some('^'));
                    if negate {
                        set = &set[1..];
                    }
                    let mut ranges = Vec::new();
                    let mut m = 0;
                    while m < set.len() {
                        if m + 2 < set.len() && set[m + 1] == '-' {
                            ranges.push((set[m], set[m + 2]));
                            m += 3;
                        } else {
                            ranges.push((set[m], set[m]));
                            m += 1;
                        }
                    }
                    tokens.push(GlobToken::Set(negate, ranges));
                    k += len + 2;
                }
            },
            c => {
                tokens.push(GlobToken::Literal(c));
                k += 1;
            }
        }
    }
    tokens
}

impl GlobToken {
    /// Whether this one-character token takes `c` (never called for [`GlobToken::Star`]).
    fn takes(&self, c: char) -> bool {
        match self {
            GlobToken::Star => true,
            GlobToken::Any => true,
            GlobToken::Set(negate, ranges) => {
                ranges.iter().any(|&(a, b)| a <= c && c <= b) != *negate
            }
            GlobToken::Literal(l) => *l == c,
        }
    }
}

/// True if `name` matches the glob `pattern` (`*`, `?`, `[set]`, `[a-z]`, `[!set]`).
///
/// No backtracking search: the classic greedy matcher that remembers only the last `*` (a
/// later star never needs an earlier one to take more, since every other token takes exactly
/// one character), so a match costs at most (pattern length + 1) × (name length + 1) token
/// steps, whatever the number of stars (a pattern of 40 `*` against a 100-character name is
/// ≈ 4 000 steps, not 100⁴⁰).
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let tokens = glob_tokens(pattern);
    let n: Vec<char> = name.chars().collect();
    let (mut t, mut i) = (0, 0);
    // (token after the last star, name position that star's run ends at)
    let mut star: Option<(usize, usize)> = None;
    while i < n.len() {
        match tokens.get(t) {
            Some(GlobToken::Star) => {
                star = Some((t + 1, i));
                t += 1;
            }
            Some(token) if token.takes(n[i]) => {
                t += 1;
                i += 1;
            }
            _ => match star {
                // let the last star take one more character and retry after it
                Some((after, end)) => {
                    star = Some((after, end + 1));
                    t = after;
                    i = end + 1;
                }
                None => return false,
            },
        }
    }
    tokens[t..].iter().all(|token| *token == GlobToken::Star)
}

/// True if the text has glob characters.
pub fn is_glob(s: &str) -> bool {
    s.contains(['*', '?', '['])
}

/// The widest `%0Nd` field a numbered pattern may have: 20 digits hold every `u64` frame
/// number, and a wider field only pads with zeros (the formatter itself refuses widths past
/// 65 535, and file names end at 255 bytes).
pub const MAX_PATTERN_WIDTH: usize = 20;

/// Why a name with a `%` is not a usable numbered pattern.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PatternError {
    /// `%0Nd` with N above [`MAX_PATTERN_WIDTH`].
    #[error("the frame number field %0{width}d is wider than {MAX_PATTERN_WIDTH} digits")]
    TooWide {
        /// The width written (its digits, leading zeros dropped).
        width: String,
    },
    /// More than one `%…d` field.
    #[error("a numbered pattern has one %d or %0Nd field, this one has more")]
    TwoFields,
}

/// The printf field of a numbered pattern: (prefix, width, suffix) for `…%0Nd…` / `…%d…`;
/// `Ok(None)` when the name holds no such field (a `%` not followed by digits and `d` is
/// literal). A width over [`MAX_PATTERN_WIDTH`] or a second field is an error.
pub fn parse_numbered_pattern(s: &str) -> Result<Option<(String, usize, String)>, PatternError> {
    let Some((at, digits)) = s.match_indices('%').find_map(|(at, _)| {
        let rest = &s[at + 1..];
        let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
        rest[digits..].starts_with('d').then_some((at, digits))
    }) else {
        return Ok(None);
    };
    let field = &s[at + 1..at + 1 + digits];
    let suffix = &s[at + digits + 2..];
    if numbered_field_in(suffix) {
        return Err(PatternError::TwoFields);
    }
    let width = if field.is_empty() {
        0
    } else {
        match field.parse::<usize>() {
            Ok(w) if w <= MAX_PATTERN_WIDTH => w,
            _ => {
                return Err(PatternError::TooWide {
                    width: field.trim_start_matches('0').to_string(),
                });
            }
        }
    };
    Ok(Some((s[..at].to_string(), width, suffix.to_string())))
}

fn numbered_field_in(s: &str) -> bool {
    s.match_indices('%').any(|(at, _)| {
        let rest = &s[at + 1..];
        let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
        rest[digits..].starts_with('d')
    })
}

/// [`parse_numbered_pattern`] for names already checked (an invalid pattern is `None`).
pub fn numbered_pattern(s: &str) -> Option<(String, usize, String)> {
    parse_numbered_pattern(s).ok().flatten()
}

/// Fill a numbered pattern with frame `n` (the width is at most [`MAX_PATTERN_WIDTH`] when the
/// pattern came from [`parse_numbered_pattern`]).
pub fn fill_pattern(pattern: &(String, usize, String), n: usize) -> String {
    let width = pattern.1.min(MAX_PATTERN_WIDTH);
    format!("{}{:0width$}{}", pattern.0, n, pattern.2)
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
    let pattern = parse_numbered_pattern(&text).map_err(|e| FormatError::Input {
        path: input.to_path_buf(),
        message: e.to_string(),
    })?;
    if let Some(pattern) = pattern {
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
    fn globs_with_many_stars_match_in_bounded_time() {
        // 40 stars against 60-character names: the backtracking matcher took 60^40 steps
        let pattern = format!("{}b", "a*".repeat(40));
        let name = "a".repeat(60);
        assert!(!glob_match(&pattern, &name));
        assert!(glob_match(&pattern, &format!("{name}b")));
        let sets = "*?*?*?*?*?*?*?*?*?*?*?*?*?*[!a]";
        assert!(!glob_match(sets, &"a".repeat(120)));
        assert!(glob_match(sets, &format!("{}c", "a".repeat(120))));
        // the same answers as the definition on small cases
        assert!(glob_match("*", ""));
        assert!(glob_match("a*b*c", "aXbYc"));
        assert!(!glob_match("a*b*c", "aXbY"));
        assert!(glob_match("*.raw", ".raw"));
        assert!(glob_match("f[0-.raw", "f[0-.raw"));
        assert!(!glob_match("f[0-.raw", "f0.raw"));
        assert!(glob_match("**x", "x"));
        assert!(glob_match("a?c*", "abc"));
        assert!(!glob_match("a?c", "ac"));
    }

    #[test]
    fn pattern_widths_are_bounded() {
        assert!(matches!(
            parse_numbered_pattern("f%099999d.png"),
            Err(PatternError::TooWide { .. })
        ));
        assert!(parse_numbered_pattern("f%099999999999999999999999d.png").is_err());
        assert_eq!(
            parse_numbered_pattern("f%020d.png").unwrap(),
            Some(("f".into(), 20, ".png".into()))
        );
        assert!(matches!(
            parse_numbered_pattern("f%d_%02d.png"),
            Err(PatternError::TwoFields)
        ));
        // a literal % before the field is kept
        assert_eq!(
            parse_numbered_pattern("100%_%03d.png").unwrap(),
            Some(("100%_".into(), 3, ".png".into()))
        );
        // never a panic in the formatter, even for a hand-made wide pattern
        let wide = ("f".to_string(), 70_000, ".png".to_string());
        assert_eq!(fill_pattern(&wide, 3).len(), 1 + MAX_PATTERN_WIDTH + 4);
        let e = list_frames(Path::new("f%099999d.raw"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("f%099999d.raw") && e.contains("wider than 20"),
            "{e}"
        );
    }

    #[test]
    fn an_empty_directory_is_said_once() {
        let dir = std::env::temp_dir().join(format!("tunnelvis-seq-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = list_frames(&dir).unwrap_err().to_string();
        assert_eq!(e.matches("no frame files").count(), 1, "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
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
