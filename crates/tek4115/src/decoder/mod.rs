//! The decoder: bytes → [`Command`]s, streaming, built on the nom parameter parsers of
//! [`crate::params`] and the opcode table of [`crate::opcode`].
//!
//! Entry points: [`decode`] (a whole buffer → every command and error in order), [`iter`]
//! (the same, lazily), and [`StreamDecoder`] (push bytes in chunks of any size, pull commands;
//! the results do not depend on the chunking); each in the strict grammar, with `_with`
//! variants ([`decode_with`], [`iter_with`], [`StreamDecoder::with_grammar`]) for the lenient
//! one. [`decode_lenient`] returns the commands and the warnings apart, [`decode_strict`] the
//! commands or the first error.
//!
//! ## Strict and lenient
//! The **strict** grammar ([`Grammar::Strict`], the default) is the spec's: a byte that fits
//! nowhere is a [`DecodeError`] of [`Severity::Error`] and decoding skips to the next
//! ESC/GS/US/FS/RS. The **lenient** grammar ([`Grammar::Lenient`]) reads a stream as a 4115B on
//! a 7-bit line does, and reports every problem as a [`Severity::Warning`] naming the offset and
//! what was done: bytes with bit 8 set are masked to 7 bits; the bytes of an xy address update
//! whichever register their tag bits name, in any order; stray control bytes are ignored;
//! ANSI/VT sequences (`ESC [`, `ESC ]`, `ESC P`) are consumed whole as
//! [`Command::AnsiSequence`]; what still cannot be read is skipped as in the strict grammar.
//! Both grammars read the 4010/4014 commands (RS incremental plot mode, the `ESC` single-character
//! codes for line styles and character sizes, `ESC ETB`, `ESC SUB`, `ESC ENQ`, `ESC ETX`).
//!
//! What it accepts besides what our encoder writes (`docs/tek4100-protocol.md` §7, §8):
//! * filler NUL, SYN, CR, LF between the bytes of a parameter and between commands (in alpha
//!   mode CR and LF are text), DEL between commands in alpha mode;
//! * integers in minimal and padded forms, PLplot's negative zero `20`;
//! * xy addresses with omitted bytes, resolved against remembered registers that persist
//!   across commands (GP relies on it); 4-byte addresses without Extra;
//! * gnuplot's `ESC % % ! 0` (extra `%` skipped);
//! * a command cut short by ESC/GS/US/FS/RS (gnuplot's `ESC M C B 7 C ;` then `ESC`): it
//!   becomes [`Command::Unknown`] with the opcode and the bytes that arrived — lossless, not an
//!   error — and decoding continues with the ESC;
//! * unknown ESC sequences: [`Command::Unknown`], parameters up to the next ESC/GS/US/FS/RS.
//!
//! On bytes that fit nowhere (a control byte inside a parameter, an xy address breaking the
//! grammar, an integer above 32767, a negative count) the strict grammar yields a
//! [`DecodeError`] naming the byte offset and what was expected, then skips to the next ESC, GS,
//! US, FS or RS and goes on. A stream that ends inside a command yields an error naming the end
//! offset.

use std::borrow::Cow;
use std::collections::VecDeque;
use std::fmt;

use crate::command::{Command, StreamMode};
pub use crate::params::Grammar;

mod ansi;
mod command_params;
mod core;
#[cfg(test)]
mod tests;
mod wait;

pub use core::is_incremental_byte;
use core::{Core, Step};
use wait::Wait;

/// One decoded command and where it was in the input.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Decoded {
    /// Byte offset of its first byte.
    pub offset: usize,
    /// Bytes it took (filler inside it included, filler between commands not).
    pub len: usize,
    /// The command.
    pub command: Command,
}

/// What the decoder found where it expected something else.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Found {
    /// A byte.
    Byte(u8),
    /// The end of the input.
    EndOfInput,
    /// A value that parsed but is not allowed (described).
    Value(String),
}

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Found::Byte(b) => write!(f, "{}", describe_byte(*b)),
            Found::EndOfInput => f.write_str("end of input"),
            Found::Value(s) => f.write_str(s),
        }
    }
}

/// A byte as `0x41 'A'` or `0x1B ESC`.
pub fn describe_byte(b: u8) -> String {
    const C0: [&str; 32] = [
        "NUL", "SOH", "STX", "ETX", "EOT", "ENQ", "ACK", "BEL", "BS", "HT", "LF", "VT", "FF", "CR",
        "SO", "SI", "DLE", "DC1", "DC2", "DC3", "DC4", "NAK", "SYN", "ETB", "CAN", "EM", "SUB",
        "ESC", "FS", "GS", "RS", "US",
    ];
    match b {
        0..=0x1F => format!("0x{b:02X} {}", C0[b as usize]),
        0x7F => "0x7F DEL".to_string(),
        0x20..=0x7E => format!("0x{b:02X} '{}'", b as char),
        _ => format!("0x{b:02X}"),
    }
}

/// Whether a decode problem stopped the bytes from being read (strict grammar) or was read the
/// terminal's way (lenient grammar).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Severity {
    /// Strict grammar: the bytes are refused.
    Error,
    /// Lenient grammar: the bytes were read as the terminal reads them, or skipped.
    Warning,
}

/// Bytes that fit nowhere: where, what was expected, what was there, and (lenient grammar) what
/// was done about it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "byte offset {offset}: expected {expected}{}, found {found}{}",
    in_command(.command),
    recovered(.recovery)
)]
pub struct DecodeError {
    /// Byte offset of the offending byte (or of the end of input).
    pub offset: usize,
    /// What could have been there.
    pub expected: String,
    /// What was there.
    pub found: Found,
    /// The command being decoded, if any.
    pub command: Option<&'static str>,
    /// Byte offset where that command (or stray address/text) started.
    pub command_offset: usize,
    /// An error (strict grammar) or a warning (lenient grammar).
    pub severity: Severity,
    /// What the lenient grammar did about it (`read as 0x41 'A'`, `ignored`, `skipped to the
    /// next ESC, GS, US, FS or RS`); `None` for errors.
    pub recovery: Option<String>,
}

impl DecodeError {
    /// The message without its `byte offset N: ` prefix (`expected …, found …`), for callers
    /// that print the offset themselves.
    pub fn detail(&self) -> String {
        format!(
            "expected {}{}, found {}{}",
            self.expected,
            in_command(&self.command),
            self.found,
            recovered(&self.recovery)
        )
    }

    /// True for a warning of the lenient grammar.
    pub fn is_warning(&self) -> bool {
        self.severity == Severity::Warning
    }
}

fn in_command(c: &Option<&'static str>) -> String {
    c.map(|n| format!(" in {n}")).unwrap_or_default()
}

fn recovered(r: &Option<String>) -> String {
    r.as_ref().map(|r| format!("; {r}")).unwrap_or_default()
}

/// Decode a whole buffer in the strict grammar: every command and every error, in stream order.
pub fn decode(bytes: &[u8]) -> Vec<Result<Decoded, DecodeError>> {
    iter(bytes).collect()
}

/// Decode a whole buffer in `grammar`: every command and every error or warning, in stream
/// order (a warning about bytes inside a command comes right after the command).
pub fn decode_with(bytes: &[u8], grammar: Grammar) -> Vec<Result<Decoded, DecodeError>> {
    iter_with(bytes, grammar).collect()
}

/// A whole buffer decoded in the lenient grammar: the commands, and the warnings with their
/// offsets.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Decoding {
    /// Every command, in stream order.
    pub commands: Vec<Decoded>,
    /// Every warning, in stream order.
    pub warnings: Vec<DecodeError>,
}

/// Decode like the terminal ([`Grammar::Lenient`]): never fails; what the strict grammar would
/// refuse comes back as warnings.
pub fn decode_lenient(bytes: &[u8]) -> Decoding {
    let mut out = Decoding::default();
    for item in iter_with(bytes, Grammar::Lenient) {
        match item {
            Ok(d) => out.commands.push(d),
            Err(w) => out.warnings.push(w),
        }
    }
    out
}

/// Decode in the strict grammar: every command, or the first error.
pub fn decode_strict(bytes: &[u8]) -> Result<Vec<Decoded>, DecodeError> {
    iter(bytes).collect()
}

/// Decode a whole buffer lazily in the strict grammar.
pub fn iter(bytes: &[u8]) -> DecodeIter<'_> {
    iter_with(bytes, Grammar::Strict)
}

/// Decode a whole buffer lazily in `grammar` (the lenient grammar masks a copy of the bytes
/// when any has bit 8 set).
pub fn iter_with(bytes: &[u8], grammar: Grammar) -> DecodeIter<'_> {
    let mut core = Core::new(grammar);
    let bytes = if grammar == Grammar::Lenient {
        mask_high_bytes(bytes, 0, &mut core.masked)
    } else {
        Cow::Borrowed(bytes)
    };
    DecodeIter {
        bytes,
        pos: 0,
        core,
    }
}

/// `bytes` with bit 8 cleared, recording the offset (from `base`) and value of each changed
/// byte; borrowed when none has it set.
fn mask_high_bytes<'a>(
    bytes: &'a [u8],
    base: usize,
    masked: &mut VecDeque<(usize, u8)>,
) -> Cow<'a, [u8]> {
    if bytes.iter().all(|&b| b < 0x80) {
        return Cow::Borrowed(bytes);
    }
    let mut out = bytes.to_vec();
    for (i, b) in out.iter_mut().enumerate() {
        if *b >= 0x80 {
            masked.push_back((base + i, *b));
            *b &= 0x7F;
        }
    }
    Cow::Owned(out)
}

/// Iterator returned by [`iter`] and [`iter_with`].
#[derive(Debug)]
pub struct DecodeIter<'a> {
    bytes: Cow<'a, [u8]>,
    pos: usize,
    core: Core,
}

impl DecodeIter<'_> {
    /// The stream mode after what has been decoded.
    pub fn mode(&self) -> StreamMode {
        self.core.mode
    }
}

impl Iterator for DecodeIter<'_> {
    type Item = Result<Decoded, DecodeError>;
    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(w) = self.core.queue.pop_front() {
                return Some(Err(w));
            }
            if self.pos >= self.bytes.len() {
                return None;
            }
            match self.core.step(&self.bytes[self.pos..], self.pos, true) {
                Step::Skip(n) => self.pos += n,
                Step::Item(n, item) => {
                    self.pos += n;
                    return Some(item);
                }
                Step::NeedMore(_) => return None, // cannot happen at end of input
            }
        }
    }
}

/// A push decoder: feed bytes as they arrive with [`StreamDecoder::push`], take commands with
/// [`StreamDecoder::next_item`]; call [`StreamDecoder::finish`] at the end of the input so a
/// trailing text run or truncated command is reported.
///
/// A command that is still incomplete when the buffer runs out is parsed again from its first
/// byte only once bytes have arrived that can change the outcome: the decoder records what the
/// pending command waits for ([`Wait`]: so many more array integers or characters, a byte ending
/// a text run or unknown command) and [`push`](Self::push) counts those bytes as they come. So
/// a long command pushed byte by byte is parsed a bounded number of times, and decoding stays
/// linear in the input (the test `long_pending_commands_are_parsed_a_bounded_number_of_times`
/// counts the bytes parsed). Consumed bytes are dropped from the buffer once more than 64 KiB
/// have accumulated.
#[derive(Debug, Default)]
pub struct StreamDecoder {
    buf: Vec<u8>,
    start: usize,
    base: usize,
    finished: bool,
    core: Core,
    /// What the pending command waits for, after a parse that ran out of input.
    wait: Option<Wait>,
    /// Bytes handed to the parser over all attempts (the work the linearity test counts).
    parsed_bytes: u64,
}

/// Consumed bytes kept in the buffer before it is compacted.
const COMPACT_THRESHOLD: usize = 1 << 16;

impl StreamDecoder {
    /// A decoder at offset 0 in alpha mode with zeroed xy registers, in the strict grammar.
    pub fn new() -> Self {
        Self::default()
    }

    /// A decoder in `grammar`.
    pub fn with_grammar(grammar: Grammar) -> Self {
        Self {
            core: Core::new(grammar),
            ..Self::default()
        }
    }

    /// Append input bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        if self.start > COMPACT_THRESHOLD && self.start * 2 > self.buf.len() {
            self.buf.drain(..self.start);
            self.base += self.start;
            self.start = 0;
        }
        let bytes = if self.core.grammar == Grammar::Lenient {
            mask_high_bytes(bytes, self.base + self.buf.len(), &mut self.core.masked)
        } else {
            Cow::Borrowed(bytes)
        };
        if let Some(wait) = &mut self.wait
            && bytes.iter().any(|&b| wait.arrive(b))
        {
            self.wait = None;
        }
        self.buf.extend_from_slice(&bytes);
    }

    /// Mark the end of the input.
    pub fn finish(&mut self) {
        self.finished = true;
    }

    /// The next command or error, or `None` if more input is needed (or, after `finish`,
    /// everything has been decoded).
    pub fn next_item(&mut self) -> Option<Result<Decoded, DecodeError>> {
        if let Some(w) = self.core.queue.pop_front() {
            return Some(Err(w));
        }
        if self.wait.is_some() && !self.finished {
            return None;
        }
        self.wait = None;
        loop {
            if let Some(w) = self.core.queue.pop_front() {
                return Some(Err(w));
            }
            if self.start >= self.buf.len() {
                return None;
            }
            let at = self.base + self.start;
            self.parsed_bytes += (self.buf.len() - self.start) as u64;
            match self.core.step(&self.buf[self.start..], at, self.finished) {
                Step::Skip(n) => self.start += n,
                Step::Item(n, item) => {
                    self.start += n;
                    return Some(item);
                }
                Step::NeedMore(wait) => {
                    self.wait = Some(wait);
                    return None;
                }
            }
        }
    }

    /// Absolute offset of the first byte not yet decoded.
    pub fn offset(&self) -> usize {
        self.base + self.start
    }

    /// The stream mode after what has been decoded.
    pub fn mode(&self) -> StreamMode {
        self.core.mode
    }
}

/// `next` is [`StreamDecoder::next_item`]: `None` means "push more bytes" until
/// [`StreamDecoder::finish`] has been called, after which it means "done".
impl Iterator for StreamDecoder {
    type Item = Result<Decoded, DecodeError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.next_item()
    }
}
