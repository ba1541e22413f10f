//! The decoder: bytes → [`Command`]s, streaming, built on the nom parameter parsers of
//! [`crate::params`] and the opcode table of [`crate::opcode`].
//!
//! Entry points: [`decode`] (a whole buffer → every command and error in order), [`iter`]
//! (the same, lazily), and [`StreamDecoder`] (push bytes in chunks of any size, pull commands;
//! the results do not depend on the chunking).
//!
//! What it accepts besides what our encoder writes (`docs/tek4100-protocol.md` §7, §8):
//! * filler NUL, SYN, CR, LF between the bytes of a parameter and between commands (in alpha
//!   mode CR and LF are text), DEL between commands in alpha mode;
//! * integers in minimal and padded forms, PLplot's negative zero `20`;
//! * xy addresses with omitted bytes, resolved against remembered registers that persist
//!   across commands (GP relies on it); 4-byte addresses without Extra;
//! * gnuplot's `ESC % % ! 0` (extra `%` skipped);
//! * a command cut short by ESC/GS/US/FS (gnuplot's `ESC M C B 7 C ;` then `ESC`): it becomes
//!   [`Command::Unknown`] with the opcode and the bytes that arrived — lossless, not an error —
//!   and decoding continues with the ESC;
//! * unknown ESC sequences: [`Command::Unknown`], parameters up to the next ESC/GS/US/FS.
//!
//! On bytes that fit nowhere (a control byte inside a parameter, an xy address breaking the
//! grammar, an integer above 32767, a negative count) it yields a [`DecodeError`] naming the
//! byte offset and what was expected, then skips to the next ESC, GS, US or FS and goes on.
//! A stream that ends inside a command yields an error naming the end offset.

use std::fmt;

use crate::command::{Command, StreamMode};

mod core;
#[cfg(test)]
mod tests;
mod wait;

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

/// Bytes that fit nowhere: where, what was expected, what was there.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("byte offset {offset}: expected {expected}{}, found {found}", in_command(.command))]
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
}

impl DecodeError {
    /// The message without its `byte offset N: ` prefix (`expected …, found …`), for callers
    /// that print the offset themselves.
    pub fn detail(&self) -> String {
        format!(
            "expected {}{}, found {}",
            self.expected,
            in_command(&self.command),
            self.found
        )
    }
}

fn in_command(c: &Option<&'static str>) -> String {
    c.map(|n| format!(" in {n}")).unwrap_or_default()
}

/// Decode a whole buffer: every command and every error, in stream order.
pub fn decode(bytes: &[u8]) -> Vec<Result<Decoded, DecodeError>> {
    iter(bytes).collect()
}

/// Decode a whole buffer lazily.
pub fn iter(bytes: &[u8]) -> DecodeIter<'_> {
    DecodeIter {
        bytes,
        pos: 0,
        core: Core::default(),
    }
}

/// Iterator returned by [`iter`].
#[derive(Debug)]
pub struct DecodeIter<'a> {
    bytes: &'a [u8],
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
    /// A decoder at offset 0 in alpha mode with zeroed xy registers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Append input bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        if self.start > COMPACT_THRESHOLD && self.start * 2 > self.buf.len() {
            self.buf.drain(..self.start);
            self.base += self.start;
            self.start = 0;
        }
        if let Some(wait) = &mut self.wait
            && bytes.iter().any(|&b| wait.arrive(b))
        {
            self.wait = None;
        }
        self.buf.extend_from_slice(bytes);
    }

    /// Mark the end of the input.
    pub fn finish(&mut self) {
        self.finished = true;
    }

    /// The next command or error, or `None` if more input is needed (or, after `finish`,
    /// everything has been decoded).
    pub fn next_item(&mut self) -> Option<Result<Decoded, DecodeError>> {
        if self.wait.is_some() && !self.finished {
            return None;
        }
        self.wait = None;
        loop {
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
