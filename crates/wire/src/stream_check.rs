//! The check `tunnelvis send` applies to a stream before any byte goes on the line: does it
//! decode as 4100-series commands (protocol spec §2–§6, the decoder of `tek4115`)? A stream that
//! does not (a PNG, a truncated command, a stray byte) is still sent by default, with a warning
//! that names the first offending byte offset; `--strict` refuses it.
//!
//! The check decodes the whole buffer once (linear in its length: the decoder never backs up
//! more than one command) and keeps counts and the first error only, so it allocates nothing
//! per error however bad the input.

use tek4115::DecodeError;

/// What the decoder made of a stream.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct StreamCheck {
    /// Commands decoded.
    pub commands: usize,
    /// Places where bytes fit no command (the decoder resynchronises after each).
    pub errors: usize,
    /// The first of them (lowest byte offset).
    pub first_error: Option<DecodeError>,
}

impl StreamCheck {
    /// True when every byte decoded as part of a command.
    pub fn is_clean(&self) -> bool {
        self.errors == 0
    }

    /// `N bytes do not decode as 4100-series commands: first at byte offset O (expected …)`,
    /// or `None` for a clean stream.
    pub fn warning(&self) -> Option<String> {
        let e = self.first_error.as_ref()?;
        Some(format!(
            "{} place{} where the bytes do not decode as 4100-series commands ({} command{} decoded); the first at byte offset {}: {}",
            self.errors,
            if self.errors == 1 { "" } else { "s" },
            self.commands,
            if self.commands == 1 { "" } else { "s" },
            e.offset,
            e.detail()
        ))
    }
}

/// Decode `bytes` and count commands and errors (module docs).
pub fn check_stream(bytes: &[u8]) -> StreamCheck {
    let mut check = StreamCheck::default();
    for item in tek4115::decoder::iter(bytes) {
        match item {
            Ok(_) => check.commands += 1,
            Err(e) => {
                check.errors += 1;
                if check
                    .first_error
                    .as_ref()
                    .is_none_or(|f| e.offset < f.offset)
                {
                    check.first_error = Some(e);
                }
            }
        }
    }
    check
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clean_stream_has_no_warning() {
        // PAGE (ESC FF), then a vector: GS, an address, US
        let c = check_stream(b"\x1b\x0c\x1d\x20\x60\x20\x40\x1f");
        assert!(c.is_clean(), "{c:?}");
        assert!(c.warning().is_none());
        assert!(c.commands >= 1);
    }

    #[test]
    fn the_first_bad_offset_is_named() {
        let mut bytes = b"\x1b\x0c".to_vec();
        bytes.extend_from_slice(b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR");
        let c = check_stream(&bytes);
        assert!(!c.is_clean());
        let w = c.warning().unwrap();
        let first = c.first_error.as_ref().unwrap().offset;
        assert!((2..bytes.len()).contains(&first), "{first}");
        assert!(c.commands >= 1, "{c:?}");
        assert!(w.contains(&format!("byte offset {first}")), "{w}");
    }

    #[test]
    fn a_png_is_not_a_stream() {
        let c = check_stream(b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR");
        assert!(!c.is_clean());
        assert_eq!(c.first_error.unwrap().offset, 0);
    }
}
