//! The small XML scanner of the `.vti` reader: tags with their attributes and byte ranges,
//! skipping `<?…?>`, comments and text. Hand-written rather than `quick-xml` because a VTK file
//! is not XML after `<AppendedData encoding="raw">_`: the raw bytes that follow may hold any
//! byte, including `<`, and the reader must stop scanning there and address them by offset;
//! every error names the byte offset.

use crate::error::FormatError;
use std::path::PathBuf;

/// An XML start tag: name, attributes, byte range of the tag.
#[derive(Debug, Clone)]
pub(super) struct Tag {
    pub(super) name: String,
    attrs: Vec<(String, String)>,
    pub(super) start: usize,
    pub(super) end: usize,
    pub(super) closing: bool,
    pub(super) self_closing: bool,
}

impl Tag {
    pub(super) fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

pub(super) struct Parser<'a> {
    pub(super) path: PathBuf,
    pub(super) bytes: &'a [u8],
}

impl<'a> Parser<'a> {
    pub(super) fn err(&self, offset: usize, msg: impl Into<String>) -> FormatError {
        FormatError::at_offset(&self.path, offset, msg)
    }

    /// The next tag at or after `pos` (skipping `<?…?>`, comments and text). `None` at the end.
    pub(super) fn next_tag(&self, mut pos: usize) -> Result<Option<Tag>, FormatError> {
        let b = self.bytes;
        loop {
            let Some(lt) = find(b, pos, b"<") else {
                return Ok(None);
            };
            if b[lt..].starts_with(b"<?") {
                pos = find(b, lt, b"?>").ok_or_else(|| self.err(lt, "unterminated <?…?>"))? + 2;
                continue;
            }
            if b[lt..].starts_with(b"<!--") {
                pos = find(b, lt, b"-->").ok_or_else(|| self.err(lt, "unterminated comment"))? + 3;
                continue;
            }
            return self.parse_tag(lt).map(Some);
        }
    }

    fn parse_tag(&self, lt: usize) -> Result<Tag, FormatError> {
        let b = self.bytes;
        let mut p = lt + 1;
        let closing = b.get(p) == Some(&b'/');
        if closing {
            p += 1;
        }
        let name_start = p;
        while p < b.len() && (b[p].is_ascii_alphanumeric() || b[p] == b'_' || b[p] == b':') {
            p += 1;
        }
        if p == name_start {
            return Err(self.err(lt, "expected a tag name after '<'"));
        }
        let name = String::from_utf8_lossy(&b[name_start..p]).into_owned();
        let mut attrs = Vec::new();
        loop {
            while p < b.len() && b[p].is_ascii_whitespace() {
                p += 1;
            }
            match b.get(p) {
                None => return Err(self.err(lt, format!("unterminated <{name}> tag"))),
                Some(b'>') => {
                    return Ok(Tag {
                        name,
                        attrs,
                        start: lt,
                        end: p + 1,
                        closing,
                        self_closing: false,
                    });
                }
                Some(b'/') if b.get(p + 1) == Some(&b'>') => {
                    return Ok(Tag {
                        name,
                        attrs,
                        start: lt,
                        end: p + 2,
                        closing,
                        self_closing: true,
                    });
                }
                _ => {}
            }
            let ks = p;
            while p < b.len() && !b[p].is_ascii_whitespace() && b[p] != b'=' && b[p] != b'>' {
                p += 1;
            }
            let key = String::from_utf8_lossy(&b[ks..p]).into_owned();
            while p < b.len() && b[p].is_ascii_whitespace() {
                p += 1;
            }
            if b.get(p) != Some(&b'=') {
                return Err(self.err(p, format!("attribute {key} of <{name}>: expected '='")));
            }
            p += 1;
            while p < b.len() && b[p].is_ascii_whitespace() {
                p += 1;
            }
            let quote = match b.get(p) {
                Some(&q) if q == b'"' || q == b'\'' => q,
                _ => {
                    return Err(
                        self.err(p, format!("attribute {key} of <{name}>: expected a quote"))
                    );
                }
            };
            let vs = p + 1;
            let ve = b[vs..]
                .iter()
                .position(|&c| c == quote)
                .map(|x| x + vs)
                .ok_or_else(|| self.err(vs, format!("attribute {key}: unterminated value")))?;
            let value = unescape(&String::from_utf8_lossy(&b[vs..ve]));
            attrs.push((key, value));
            p = ve + 1;
        }
    }
}

pub(super) fn find(hay: &[u8], from: usize, needle: &[u8]) -> Option<usize> {
    if from >= hay.len() {
        return None;
    }
    hay[from..]
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|x| x + from)
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}
