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

use std::borrow::Cow;
use std::fmt;

use crate::command::{Command, StreamMode};
use crate::opcode::{self, OpcodeInfo, ParamType, ParamValue};
use crate::params::{
    self, ESC, FF, FS, GS, ParamError, ParamErrorKind, US, XyRegisters, is_alpha_text, is_filler,
    is_sync,
};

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

/// What an incomplete command needs before parsing it again can give a different result. Every
/// rule is a lower bound: until it is met the parse would run out of input again.
#[derive(Debug, Clone, Copy)]
enum Wait {
    /// At least this many more bytes of any kind.
    Bytes(usize),
    /// One byte for which the predicate holds (the end of a text run or of an unknown command).
    Until(fn(u8) -> bool),
    /// This many more integers of an array: Lo-I bytes (0x20..0x3F). `acc` is the Hi-I value of
    /// the integer in progress; a Hi-I byte that makes it overflow, or any byte that is neither
    /// filler nor 0x20..0x7F, ends the wait (the parse fails there).
    Integers {
        /// Integers still missing.
        needed: usize,
        /// Hi-I bits of the integer in progress, as [`params::parse_int`] accumulates them.
        acc: u32,
    },
    /// This many more characters (0x20..0x7F) of a character array; any byte that is neither
    /// filler nor a character ends the wait.
    Characters(usize),
}

impl Wait {
    /// Account for one arriving byte; `true` once the wait is over.
    fn arrive(&mut self, b: u8) -> bool {
        match self {
            Self::Bytes(n) => {
                *n = n.saturating_sub(1);
                *n == 0
            }
            Self::Until(end) => end(b),
            Self::Integers { needed, acc } => {
                if params::is_filler(b) {
                    return false;
                }
                match b {
                    0x20..=0x3F => {
                        *acc = 0;
                        *needed = needed.saturating_sub(1);
                        *needed == 0
                    }
                    0x40..=0x7F => {
                        *acc = *acc << 6 | u32::from(b & 0x3F);
                        *acc > 2047
                    }
                    _ => true,
                }
            }
            Self::Characters(n) => {
                if params::is_filler(b) {
                    return false;
                }
                if (0x20..=0x7F).contains(&b) {
                    *n = n.saturating_sub(1);
                    *n == 0
                } else {
                    true
                }
            }
        }
    }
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

/// Decoder state shared by both front ends.
#[derive(Debug, Default, Clone)]
struct Core {
    mode: StreamMode,
    regs: XyRegisters,
    /// After an error: skip to the next ESC/GS/US/FS.
    skipping: bool,
}

enum Step {
    /// Bytes consumed without a result (filler, skipped garbage).
    Skip(usize),
    /// Bytes consumed and a result.
    Item(usize, Result<Decoded, DecodeError>),
    /// The input ends inside something; wait for more (for what, see [`Wait`]).
    NeedMore(Wait),
}

/// How a command's parameters ended.
enum ParamsEnd {
    Done(Vec<ParamValue<'static>>, XyRegisters, usize),
    CutShort(usize),
    Bad {
        at: usize,
        expected: String,
        found: Found,
        consumed: usize,
    },
    NeedMore(Wait),
}

impl Core {
    /// Decode one element at the start of `input` (absolute offset `at`); `eof` says the input
    /// ends there.
    fn step(&mut self, input: &[u8], at: usize, eof: bool) -> Step {
        if self.skipping {
            return match input.iter().position(|&b| is_sync(b)) {
                Some(n) => {
                    self.skipping = false;
                    if n == 0 {
                        self.step(input, at, eof)
                    } else {
                        Step::Skip(n)
                    }
                }
                None => Step::Skip(input.len()),
            };
        }
        let b = input[0];
        match b {
            ESC => self.escape(input, at, eof),
            GS => self.ok(at, 1, Command::EnterVectorMode),
            FS => self.ok(at, 1, Command::EnterMarkerMode),
            US => self.ok(at, 1, Command::EnterAlphaMode),
            _ if self.mode == StreamMode::Alpha => {
                if matches!(b, 0x00 | 0x16 | 0x7F) {
                    Step::Skip(1)
                } else if is_alpha_text(b) {
                    match input.iter().position(|&c| !is_alpha_text(c)) {
                        Some(n) => self.ok(at, n, Command::AlphaText(input[..n].to_vec())),
                        None if eof => self.ok(at, input.len(), Command::AlphaText(input.to_vec())),
                        None => Step::NeedMore(Wait::Until(|c| !is_alpha_text(c))),
                    }
                } else {
                    self.bad(
                        at,
                        at,
                        None,
                        "alpha text, ESC, GS, US or FS",
                        Found::Byte(b),
                        1,
                    )
                }
            }
            _ if is_filler(b) => Step::Skip(1),
            0x20..=0x7F => match params::parse_xy_bytes(input) {
                Ok((rest, xy)) => {
                    let p = self.regs.apply(xy);
                    self.ok(at, input.len() - rest.len(), Command::VectorAddress(p))
                }
                Err(nom::Err::Incomplete(_)) if !eof => {
                    Step::NeedMore(Wait::Until(|c| !params::is_filler(c)))
                }
                Err(nom::Err::Incomplete(_)) => self.bad(
                    at + input.len(),
                    at,
                    Some("VECTOR ADDRESS"),
                    "the rest of the xy address (ending in Lo-X 0x40..0x5F)",
                    Found::EndOfInput,
                    input.len(),
                ),
                Err(nom::Err::Error(e) | nom::Err::Failure(e)) => {
                    let q = input.len() - e.input.len();
                    let (expected, consumed) = match e.kind {
                        ParamErrorKind::CutShort => {
                            ("the rest of the xy address (ending in Lo-X 0x40..0x5F)", q)
                        }
                        ParamErrorKind::Expected(w) => (w, q + 1),
                        _ => ("an xy byte", q + 1),
                    };
                    let found = e
                        .input
                        .first()
                        .map_or(Found::EndOfInput, |&b| Found::Byte(b));
                    let step = self.bad(
                        at + q,
                        at,
                        Some("VECTOR ADDRESS"),
                        expected,
                        found,
                        consumed,
                    );
                    if e.kind == ParamErrorKind::CutShort {
                        self.skipping = false;
                    }
                    step
                }
            },
            _ => self.bad(
                at,
                at,
                None,
                "an xy address byte (0x20..0x7F), ESC, GS, US or FS",
                Found::Byte(b),
                1,
            ),
        }
    }

    fn ok(&mut self, at: usize, len: usize, command: Command) -> Step {
        self.mode = self.mode.after(&command);
        Step::Item(
            len,
            Ok(Decoded {
                offset: at,
                len,
                command,
            }),
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn bad(
        &mut self,
        offset: usize,
        command_offset: usize,
        command: Option<&'static str>,
        expected: impl Into<String>,
        found: Found,
        consumed: usize,
    ) -> Step {
        self.skipping = true;
        Step::Item(
            consumed.max(1),
            Err(DecodeError {
                offset,
                expected: expected.into(),
                found,
                command,
                command_offset,
            }),
        )
    }

    fn escape(&mut self, input: &[u8], at: usize, eof: bool) -> Step {
        let Some(&b1) = input.get(1) else {
            // a lone ESC at the very end: an Unknown without opcode (so that it re-encodes)
            return if eof {
                self.unknown(at, input, 1, 1, eof)
            } else {
                Step::NeedMore(Wait::Bytes(1))
            };
        };
        if b1 == FF {
            return self.ok(at, 2, Command::Page);
        }
        if is_sync(b1) {
            return self.unknown(at, input, 1, 1, eof);
        }
        if b1 < 0x20 {
            return self.unknown(at, input, 2, 2, eof);
        }
        if b1 == b'%' {
            // gnuplot writes ESC % % ! 0: skip repeated '%'
            let extra = input[2..].iter().take_while(|&&c| c == b'%').count();
            match input.get(2 + extra) {
                None if !eof => return Step::NeedMore(Wait::Until(|c| c != b'%')),
                Some(b'!') => {
                    let info = opcode::lookup(b"%!");
                    if let Some(info) = info {
                        return self.known(at, input, info, 3 + extra, eof);
                    }
                }
                _ => {}
            }
        }
        let Some(&b2) = input.get(2) else {
            return if eof {
                self.unknown(at, input, 2, 2, eof)
            } else {
                Step::NeedMore(Wait::Bytes(1))
            };
        };
        if b2 < 0x20 {
            return self.unknown(at, input, 2, 2, eof);
        }
        match opcode::lookup(&input[1..3]) {
            Some(info) => self.known(at, input, info, 3, eof),
            None => self.unknown(at, input, 3, 3, eof),
        }
    }

    /// An Unknown whose opcode is `input[1..opcode_end]` and whose parameters run from
    /// `params_start` to the next sync byte.
    fn unknown(
        &mut self,
        at: usize,
        input: &[u8],
        opcode_end: usize,
        params_start: usize,
        eof: bool,
    ) -> Step {
        let rest = &input[params_start..];
        let end = match rest.iter().position(|&b| is_sync(b)) {
            Some(n) => params_start + n,
            None if eof => input.len(),
            None => return Step::NeedMore(Wait::Until(is_sync)),
        };
        self.ok(
            at,
            end,
            Command::Unknown {
                opcode: input[1..opcode_end].to_vec(),
                params: input[params_start..end].to_vec(),
            },
        )
    }

    fn known(
        &mut self,
        at: usize,
        input: &[u8],
        info: &'static OpcodeInfo,
        params_start: usize,
        eof: bool,
    ) -> Step {
        match parse_params(input, params_start, info, self.regs, eof) {
            ParamsEnd::NeedMore(wait) => Step::NeedMore(wait),
            ParamsEnd::CutShort(end) => {
                // keep the opcode as sent (for ESC % % !, the doubled % is a parameter byte
                // of no command we know; keep it in `params` so the bytes survive)
                let opcode_len = if info.opcode == b"%!" {
                    2
                } else {
                    info.opcode.len()
                };
                self.ok(
                    at,
                    end,
                    Command::Unknown {
                        opcode: input[1..1 + opcode_len].to_vec(),
                        params: input[1 + opcode_len..end].to_vec(),
                    },
                )
            }
            ParamsEnd::Bad {
                at: q,
                expected,
                found,
                consumed,
            } => self.bad(at + q, at, Some(info.name), expected, found, consumed),
            ParamsEnd::Done(values, regs, end) => match Command::from_params(info, values) {
                Ok(cmd) => {
                    self.regs = regs;
                    self.ok(at, end, cmd)
                }
                Err(opcode::BuildError::NotQuadruples(n)) => {
                    let s = self.bad(
                        at,
                        at,
                        Some(info.name),
                        "a colour-map array of (index, c1, c2, c3) quadruples",
                        Found::Value(format!("an array of {n} integers")),
                        end,
                    );
                    self.skipping = false;
                    s
                }
                Err(opcode::BuildError::TypeMismatch) => {
                    let s = self.bad(
                        at,
                        at,
                        Some(info.name),
                        "parameters of the table's types",
                        Found::Value("a type mismatch (decoder bug)".into()),
                        end,
                    );
                    self.skipping = false;
                    s
                }
            },
        }
    }
}

fn type_name(t: ParamType) -> &'static str {
    match t {
        ParamType::Int => "integer",
        ParamType::Real => "real",
        ParamType::Xy => "xy",
        ParamType::IntArray => "integer array",
        ParamType::CharArray => "character array",
    }
}

/// Parse the parameters of `info` from `input[start..]` with the given registers.
fn parse_params(
    input: &[u8],
    start: usize,
    info: &OpcodeInfo,
    mut regs: XyRegisters,
    eof: bool,
) -> ParamsEnd {
    let mut rest = &input[start..];
    let mut values = Vec::with_capacity(info.params.len());
    for (i, &t) in info.params.iter().enumerate() {
        let r = match t {
            ParamType::Int => params::parse_int(rest).map(|(r, v)| (r, ParamValue::Int(v))),
            ParamType::Real => params::parse_real(rest).map(|(r, v)| (r, ParamValue::Real(v))),
            ParamType::Xy => {
                params::parse_xy_bytes(rest).map(|(r, b)| (r, ParamValue::Xy(regs.apply(b))))
            }
            ParamType::IntArray => {
                params::parse_int_array(rest).map(|(r, v)| (r, ParamValue::IntArray(Cow::Owned(v))))
            }
            ParamType::CharArray => params::parse_char_array(rest)
                .map(|(r, v)| (r, ParamValue::CharArray(Cow::Owned(v)))),
        };
        match r {
            Ok((r, v)) => {
                values.push(v);
                rest = r;
            }
            Err(nom::Err::Incomplete(_)) if !eof => return ParamsEnd::NeedMore(wait_in(t, rest)),
            Err(nom::Err::Incomplete(_)) => {
                return ParamsEnd::Bad {
                    at: input.len(),
                    expected: format!(
                        "the rest of {} parameter {} of {}",
                        type_name(t),
                        i + 1,
                        info.params.len()
                    ),
                    found: Found::EndOfInput,
                    consumed: input.len(),
                };
            }
            Err(nom::Err::Error(e) | nom::Err::Failure(e)) => {
                return param_error(input, e, t, i, info);
            }
        }
    }
    ParamsEnd::Done(values, regs, input.len() - rest.len())
}

/// What a parameter of type `t` that ran out of input in `rest` (its bytes so far) waits for.
/// Arrays wait for their missing elements; anything else (a few bytes long) for one more byte
/// that is not filler (filler inside a parameter is skipped, so it cannot change the parse).
fn wait_in(t: ParamType, rest: &[u8]) -> Wait {
    let next_byte = Wait::Until(|c| !params::is_filler(c));
    let Ok((elements, count)) = params::parse_count(rest) else {
        return next_byte;
    };
    match t {
        ParamType::IntArray => {
            // The elements so far parse without error: count their Lo-I bytes and carry the
            // Hi-I bits of the one in progress.
            let (mut done, mut acc) = (0usize, 0u32);
            for &b in elements.iter().filter(|&&b| !params::is_filler(b)) {
                if b < 0x40 {
                    done += 1;
                    acc = 0;
                } else {
                    acc = acc << 6 | u32::from(b & 0x3F);
                }
            }
            Wait::Integers {
                needed: count.saturating_sub(done).max(1),
                acc,
            }
        }
        ParamType::CharArray => {
            let got = elements.iter().filter(|&&b| !params::is_filler(b)).count();
            Wait::Characters(count.saturating_sub(got).max(1))
        }
        _ => next_byte,
    }
}

fn param_error(
    input: &[u8],
    e: ParamError<'_>,
    t: ParamType,
    i: usize,
    info: &OpcodeInfo,
) -> ParamsEnd {
    let q = input.len() - e.input.len();
    let found = e
        .input
        .first()
        .map_or(Found::EndOfInput, |&b| Found::Byte(b));
    let which = format!(
        "{} parameter {} of {}",
        type_name(t),
        i + 1,
        info.params.len()
    );
    let expected = match e.kind {
        ParamErrorKind::CutShort => return ParamsEnd::CutShort(q),
        ParamErrorKind::Expected(w) => format!("{w} ({which})"),
        ParamErrorKind::IntegerOverflow => format!("an integer of magnitude ≤ 32767 ({which})"),
        ParamErrorKind::NegativeCount => format!("a non-negative count ({which})"),
        ParamErrorKind::Nom(k) => format!("{which} ({k:?})"),
    };
    ParamsEnd::Bad {
        at: q,
        expected,
        found,
        consumed: q + 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::{ColorMapEntry, Real, Xy};

    fn cmds(bytes: &[u8]) -> Vec<Command> {
        decode(bytes)
            .into_iter()
            .map(|r| r.unwrap_or_else(|e| panic!("{e}")).command)
            .collect()
    }

    #[test]
    fn decodes_the_spec_examples() {
        assert_eq!(
            cmds(b"\x1b%!0\x1bTM111\x1bLV0\x1b\x0c"),
            [
                Command::SelectCode(0),
                Command::SetColorMode {
                    coordinates: 1,
                    overlay: 1,
                    grey: 1
                },
                Command::SetDialogAreaVisibility(0),
                Command::Page
            ]
        );
        assert_eq!(
            cmds(&[
                0x1B, 0x54, 0x47, 0x31, 0x34, 0x33, 0x46, 0x34, 0x43, 0x32, 0x30
            ]),
            [Command::SetSurfaceColorMap {
                surface: 1,
                entries: vec![ColorMapEntry {
                    index: 3,
                    c1: 100,
                    c2: 50,
                    c3: 0
                }]
            }]
        );
        assert_eq!(
            cmds(&[
                0x1B, 0x52, 0x4C, 0x33, 0x5F, 0x70, 0x39, 0x5F, 0x70, 0x39, 0x4B, 0x60, 0x39
            ]),
            [Command::RunlengthWrite(vec![32521, 32521, 11785])]
        );
        assert_eq!(
            cmds(&[0x1B, 0x52, 0x50, 0x33, 0x32, 0x24, 0x43]),
            [Command::RasterWrite {
                pixel_count: 3,
                packed: vec![0x24, 0x43]
            }]
        );
        // ZB's padded ints in RASTER WRITE and BEGIN PIXEL OPERATIONS
        assert_eq!(
            cmds(&[0x1B, 0x52, 0x50, 0x40, 0x33, 0x40, 0x32, 0x24, 0x43]),
            [Command::RasterWrite {
                pixel_count: 3,
                packed: vec![0x24, 0x43]
            }]
        );
        assert_eq!(
            cmds(&[0x1B, 0x52, 0x55, 0x40, 0x30, 0x40, 0x3B, 0x40, 0x34]),
            [Command::BeginPixelOperations {
                surface: 0,
                alu_mode: 11,
                bits_per_pixel: 4
            }]
        );
        assert_eq!(
            cmds(b"\x1bMRE:0"),
            [Command::SetGraphtextRotation(Real {
                mantissa: 90,
                exponent: 0
            })]
        );
    }

    #[test]
    fn vector_runs_and_omission_across_commands() {
        // GP relies on remembered bytes across ESC commands: ESC L G then just Lo-X
        let b = b"\x1bLF\x20\x60\x60\x20\x40\x1bLG\x41\x1dl\x21\x41\x41\x1f";
        assert_eq!(
            cmds(b),
            [
                Command::Move(Xy::new(0, 0)),
                Command::Draw(Xy::new(4, 0)),
                Command::EnterVectorMode,
                Command::VectorAddress(Xy::new(132, 48)),
                Command::VectorAddress(Xy::new(132, 48)),
                Command::EnterAlphaMode
            ]
        );
    }

    /// Found by `cargo fuzz` (fuzz/, 2026-12-12): a known command cut short by ESC is a lossless
    /// `Unknown`, but the same bytes at the end of input are a truncation error. Re-encoding
    /// keeps the meaning only while the `Unknown` is still followed by an ESC command.
    #[test]
    fn cut_short_by_esc_is_unknown_but_cut_short_by_end_is_an_error() {
        let d = decode(b"\x1bLL\x1bRL");
        assert_eq!(
            d[0].as_ref().map(|x| x.command.clone()),
            Ok(Command::Unknown {
                opcode: b"LL".to_vec(),
                params: Vec::new()
            })
        );
        let e = d[1]
            .as_ref()
            .expect_err("RUNLENGTH WRITE is cut off by the end of input");
        assert_eq!((e.offset, e.command_offset), (6, 3));
        let alone = decode(b"\x1bLL");
        assert!(alone[0].as_ref().is_err_and(|e| e.offset == 3));
        let before_page = decode(b"\x1bLL\x1b\x0c");
        assert!(before_page.iter().all(|r| r.is_ok()));
        assert_eq!(before_page.len(), 2);
    }

    #[test]
    fn gnuplot_quirks() {
        // ESC % % ! 0, then MC with only two integers cut short by ESC
        let d = decode(b"\x1b%%!0\x1bMCB7C;\x1bLV0");
        let c: Vec<_> = d.iter().map(|r| r.as_ref().unwrap()).collect();
        assert_eq!(c[0].command, Command::SelectCode(0));
        assert_eq!((c[0].offset, c[0].len), (0, 5));
        assert_eq!(
            c[1].command,
            Command::Unknown {
                opcode: b"MC".to_vec(),
                params: b"B7C;".to_vec()
            }
        );
        assert_eq!((c[1].offset, c[1].len), (5, 7));
        assert_eq!(c[2].command, Command::SetDialogAreaVisibility(0));
    }

    #[test]
    fn filler_everywhere() {
        assert_eq!(
            cmds(b"\x16\x00\x1bML\x16\r\nA\x000\x16\x1d \x16`\r`\n @\x1f"),
            [
                Command::SetLineIndex(16),
                Command::EnterVectorMode,
                Command::VectorAddress(Xy::new(0, 0)),
                Command::EnterAlphaMode
            ]
        );
        // in alpha mode CR/LF are text
        assert_eq!(cmds(b"ab\r\n"), [Command::AlphaText(b"ab\r\n".to_vec())]);
    }

    #[test]
    fn errors_name_offsets_and_resync() {
        let d = decode(b"\x1bML\x05junk\x1bLV1");
        let e = d[0].as_ref().unwrap_err();
        assert_eq!(e.offset, 3);
        assert_eq!(e.found, Found::Byte(5));
        assert_eq!(e.command, Some("SET LINE INDEX"));
        assert!(
            e.to_string()
                .starts_with("byte offset 3: expected an integer byte"),
            "{e}"
        );
        assert!(
            e.to_string().ends_with("in SET LINE INDEX, found 0x05 ENQ"),
            "{e}"
        );
        assert_eq!(
            d[1].as_ref().unwrap().command,
            Command::SetDialogAreaVisibility(1)
        );
        assert_eq!(d.len(), 2);
        // truncated at the end
        let d = decode(b"\x1bRW\x20\x60");
        let e = d[0].as_ref().unwrap_err();
        assert_eq!((e.offset, &e.found), (5, &Found::EndOfInput));
        // xy grammar error in vector mode, resync at US
        let d = decode(b"\x1d  @\x1f");
        assert_eq!(d[0].as_ref().unwrap().command, Command::EnterVectorMode);
        assert_eq!(d[1].as_ref().unwrap_err().offset, 2);
        assert_eq!(d[2].as_ref().unwrap().command, Command::EnterAlphaMode);
        // integer overflow and negative counts
        assert!(decode(b"\x1bML\x60@0").iter().any(|r| r.is_err()));
        assert!(decode(b"\x1bRL!").iter().any(|r| r.is_err()));
        // colour map not in quadruples
        let d = decode(b"\x1bTG1300\x30\x1bLE");
        assert!(d[0].is_err());
        assert_eq!(d[1].as_ref().unwrap().command, Command::EndPanel);
    }

    #[test]
    fn unknown_sequences_pass_through() {
        assert_eq!(
            cmds(b"\x1bQZab c\x1d"),
            [
                Command::Unknown {
                    opcode: b"QZ".to_vec(),
                    params: b"ab c".to_vec()
                },
                Command::EnterVectorMode
            ]
        );
        assert_eq!(
            cmds(b"\x1b\x1b\x1bLE"),
            [
                Command::Unknown {
                    opcode: vec![],
                    params: vec![]
                },
                Command::Unknown {
                    opcode: vec![],
                    params: vec![]
                },
                Command::EndPanel
            ]
        );
        // a lone ESC at the very end is an Unknown without opcode
        assert_eq!(
            cmds(b"\x1b"),
            [Command::Unknown {
                opcode: vec![],
                params: vec![]
            }]
        );
        assert_eq!(
            cmds(b"\x1b\x05xy"),
            [Command::Unknown {
                opcode: vec![5],
                params: b"xy".to_vec()
            }]
        );
        assert_eq!(
            cmds(b"\x1bL"),
            [Command::Unknown {
                opcode: b"L".to_vec(),
                params: vec![]
            }]
        );
    }

    /// Push `bytes` one at a time; the commands and the bytes the parser was handed in all.
    fn byte_by_byte(bytes: &[u8]) -> (Vec<Result<Decoded, DecodeError>>, u64) {
        let mut s = StreamDecoder::new();
        let mut got = Vec::new();
        for b in bytes.chunks(1) {
            s.push(b);
            got.extend(s.by_ref());
        }
        s.finish();
        got.extend(s.by_ref());
        (got, s.parsed_bytes)
    }

    /// Issue 8: a pending command was parsed again from its first byte after every push, so a
    /// long one pushed byte by byte cost O(n²) (here ~ 10⁹ bytes parsed). Now each kind of long
    /// command is parsed a few times: the work is a small multiple of its length.
    #[test]
    fn long_pending_commands_are_parsed_a_bounded_number_of_times() {
        /// Parses per command allowed: the first bytes (opcode, count) arrive one by one and
        /// each is tried, then the array or text is tried again only when it can be complete.
        const PARSES_PER_BYTE: u64 = 4;
        let n = 30_000;
        let mut int_array = b"\x1bRL".to_vec(); // RUNLENGTH WRITE: one integer array
        crate::params::encode_int(n as i16, &mut int_array).unwrap();
        for k in 0..n {
            // values of one, two and three bytes, negative ones and filler between them
            crate::params::encode_int(((k * 37) % 20000) as i16 - 10000, &mut int_array).unwrap();
            if k % 1000 == 0 {
                int_array.extend_from_slice(b"\r\n");
            }
        }
        let mut text_array = b"\x1bLT".to_vec(); // GRAPHIC TEXT: one character array
        crate::params::encode_int(n as i16, &mut text_array).unwrap();
        text_array.extend((0..n).map(|k| b'A' + (k % 26) as u8));
        let alpha_text: Vec<u8> = (0..n).map(|k| b'a' + (k % 26) as u8).collect();
        let mut unknown = b"\x1bZZ".to_vec();
        unknown.extend((0..n).map(|k| 0x20 + (k % 90) as u8));
        // SET LINE INDEX whose integer is preceded by n filler bytes (skipped inside parameters)
        let mut padded = b"\x1bML".to_vec();
        padded.extend((0..n).map(|k| if k % 2 == 0 { b'\r' } else { b'\n' }));
        padded.push(0x31);
        for (name, bytes) in [
            ("integer array", int_array),
            ("character array", text_array),
            ("alpha text", alpha_text),
            ("unknown command", unknown),
            ("integer after filler", padded),
        ] {
            let (got, parsed) = byte_by_byte(&bytes);
            assert_eq!(got, decode(&bytes), "{name}");
            assert_eq!(got.len(), 1, "{name}: {got:?}");
            assert!(got[0].is_ok(), "{name}: {got:?}");
            let len = bytes.len() as u64;
            assert!(
                parsed <= PARSES_PER_BYTE * len,
                "{name}: {parsed} bytes parsed for a {len}-byte command"
            );
        }
        // Followed by more commands, and cut short by ESC: the same as decoding all at once.
        let mut mixed = b"\x1bRL".to_vec();
        crate::params::encode_int(500, &mut mixed).unwrap();
        for k in 0..400 {
            crate::params::encode_int(k * 5 - 999, &mut mixed).unwrap();
        }
        mixed.extend_from_slice(b"\x1bLF\x20\x60\x60\x20\x40\x1bLT");
        crate::params::encode_int(10, &mut mixed).unwrap();
        mixed.extend_from_slice(b"abc\x1fhello");
        let (got, _) = byte_by_byte(&mixed);
        assert_eq!(got, decode(&mixed));
    }

    /// An integer that overflows while the array waits is reported where it happens, not when
    /// the missing integers have arrived.
    #[test]
    fn an_error_inside_a_pending_array_is_reported_at_once() {
        let mut bytes = b"\x1bRL".to_vec();
        crate::params::encode_int(100, &mut bytes).unwrap();
        crate::params::encode_int(5, &mut bytes).unwrap();
        let mut s = StreamDecoder::new();
        s.push(&bytes);
        assert!(s.next_item().is_none());
        s.push(b"\x7f\x7f"); // Hi-I bits 4095 > 2047: overflow at the second byte
        let e = s.next_item().expect("an error").unwrap_err();
        assert_eq!(e.command, Some("RUNLENGTH WRITE"));
        assert_eq!(s.next_item(), None);
    }

    #[test]
    fn streaming_matches_whole_buffer() {
        let b = b"\x1b%%!0hello\x1bMCB7C;\x1bLF\x20\x60\x60\x20\x40\x1d\x41\x61\x41\x1fxyz\x1bRP68ABCDEFGH\x1bQQ12";
        let whole = decode(b);
        for chunk in 1..b.len() {
            let mut s = StreamDecoder::new();
            let mut got = Vec::new();
            for c in b.chunks(chunk) {
                s.push(c);
                got.extend(s.by_ref());
            }
            s.finish();
            got.extend(s.by_ref());
            assert_eq!(got, whole, "chunk {chunk}");
        }
    }
}
