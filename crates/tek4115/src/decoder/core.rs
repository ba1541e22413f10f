//! The decoder's state machine, shared by [`super::decode`], [`super::iter`] and
//! [`super::StreamDecoder`]: one element (command, problem, or skipped filler) per step, in one
//! of the two [`Grammar`]s.
//!
//! By mode: in alpha mode printable bytes are text; in vector and marker mode they are xy
//! addresses; in incremental plot mode (RS) pen and step bytes. `ESC` starts a command in every
//! mode: a two-letter 4100 opcode from the table, a 4014 single-character code (`ESC FF`, the
//! line styles `` ESC ` `` … `ESC w`, the character sizes `ESC 8` … `ESC ;`, `ESC ETB`,
//! `ESC SUB`, `ESC ENQ`, `ESC ETX`), and in the lenient grammar an ANSI/VT sequence
//! ([`super::ansi`]). A command's parameters are parsed by [`super::command_params`].
//!
//! Problems: in the strict grammar a byte that fits nowhere is an error and decoding skips to
//! the next ESC/GS/US/FS/RS. In the lenient grammar every problem is a warning: stray control
//! bytes are ignored, xy bytes are read by their tags, and what still cannot be read is skipped
//! as in the strict grammar. Warnings found inside a command are queued and reported right after
//! it.

use std::collections::VecDeque;

use super::ansi::{self, AnsiEnd};
use super::command_params::{ParamsEnd, parse_params};
use super::wait::Wait;
use super::{DecodeError, Decoded, Found, Severity, describe_byte};
use crate::command::{Command, StreamMode};
use crate::opcode::{self, OpcodeInfo};
use crate::params::{
    self, ESC, FF, FS, GS, Grammar, ParamErrorKind, RS, US, XyRegisters, is_alpha_text, is_filler,
    is_stray_control, is_sync,
};

/// Decoder state shared by both front ends.
#[derive(Debug, Default, Clone)]
pub(super) struct Core {
    pub(super) mode: StreamMode,
    regs: XyRegisters,
    /// After an error: skip to the next ESC/GS/US/FS/RS.
    skipping: bool,
    /// Strict or lenient.
    pub(super) grammar: Grammar,
    /// Warnings about the last item, reported after it.
    pub(super) queue: VecDeque<DecodeError>,
    /// Bytes with bit 8 set that the lenient front ends masked to 7 bits: absolute offset and the
    /// byte as received, reported when the decoder passes them.
    pub(super) masked: VecDeque<(usize, u8)>,
}

pub(super) enum Step {
    /// Bytes consumed without a result (filler, skipped garbage).
    Skip(usize),
    /// Bytes consumed and a result.
    Item(usize, Result<Decoded, DecodeError>),
    /// The input ends inside something; wait for more (for what, see [`Wait`]).
    NeedMore(Wait),
}

/// What the lenient grammar does about a problem, said in its warnings.
const SKIPPED: &str = "skipped to the next ESC, GS, US, FS or RS";

/// A stray-byte rule and its negation (the negation ends a streaming wait).
type StrayRule = (fn(u8) -> bool, fn(u8) -> bool);

/// Bytes without meaning in alpha mode (not text, not NUL/SYN/DEL, not a mode control).
fn stray_in_alpha(c: u8) -> bool {
    !is_alpha_text(c) && !is_sync(c) && !matches!(c, 0x00 | 0x16 | 0x7F)
}

/// Bytes without meaning in incremental plot mode.
fn stray_in_incremental(c: u8) -> bool {
    !is_incremental_byte(c) && !is_sync(c) && !is_filler(c) && c != 0x7F
}

/// Bytes without meaning between xy addresses.
fn stray_in_address(c: u8) -> bool {
    !(0x20..=0x7F).contains(&c) && !is_sync(c) && !is_filler(c)
}

/// The bytes of incremental plot mode ([`Command::IncrementalPlot`]): pen up, pen down and the
/// eight directions.
pub const fn is_incremental_byte(b: u8) -> bool {
    matches!(
        b,
        b' ' | b'P' | b'A' | b'B' | b'D' | b'E' | b'F' | b'H' | b'I' | b'J'
    )
}

impl Core {
    /// A core for `grammar`.
    pub(super) fn new(grammar: Grammar) -> Self {
        Self {
            grammar,
            ..Self::default()
        }
    }

    fn lenient(&self) -> bool {
        self.grammar == Grammar::Lenient
    }

    /// Decode one element at the start of `input` (absolute offset `at`); `eof` says the input
    /// ends there. Masked bytes inside what the element consumed are reported after it.
    pub(super) fn step(&mut self, input: &[u8], at: usize, eof: bool) -> Step {
        let step = self.element(input, at, eof);
        let consumed = match &step {
            Step::Skip(n) | Step::Item(n, _) => *n,
            Step::NeedMore(_) => 0,
        };
        while let Some(&(offset, byte)) = self.masked.front() {
            if offset >= at + consumed {
                break;
            }
            self.masked.pop_front();
            self.queue.push_back(self.warning(
                offset,
                offset,
                None,
                "a 7-bit byte",
                Found::Byte(byte),
                format!(
                    "read as {} (a 7-bit line drops bit 8)",
                    describe_byte(byte & 0x7F)
                ),
            ));
        }
        step
    }

    fn element(&mut self, input: &[u8], at: usize, eof: bool) -> Step {
        if self.skipping {
            return match input.iter().position(|&b| is_sync(b)) {
                Some(n) => {
                    self.skipping = false;
                    if n == 0 {
                        self.element(input, at, eof)
                    } else {
                        Step::Skip(n)
                    }
                }
                None => Step::Skip(input.len()),
            };
        }
        match input[0] {
            ESC => self.escape(input, at, eof),
            GS => self.ok(at, 1, Command::EnterVectorMode),
            FS => self.ok(at, 1, Command::EnterMarkerMode),
            US => self.ok(at, 1, Command::EnterAlphaMode),
            RS => self.ok(at, 1, Command::EnterIncrementalPlotMode),
            _ => match self.mode {
                StreamMode::Alpha => self.alpha(input, at, eof),
                StreamMode::Incremental => self.incremental(input, at, eof),
                StreamMode::Vector | StreamMode::Marker => self.address(input, at, eof),
            },
        }
    }

    /// Alpha mode: text runs; NUL, SYN and DEL are skipped.
    fn alpha(&mut self, input: &[u8], at: usize, eof: bool) -> Step {
        let b = input[0];
        if matches!(b, 0x00 | 0x16 | 0x7F) {
            return Step::Skip(1);
        }
        if is_alpha_text(b) {
            return match input.iter().position(|&c| !is_alpha_text(c)) {
                Some(n) => self.ok(at, n, Command::AlphaText(input[..n].to_vec())),
                None if eof => self.ok(at, input.len(), Command::AlphaText(input.to_vec())),
                None => Step::NeedMore(Wait::Until(|c| !is_alpha_text(c))),
            };
        }
        self.stray(
            input,
            at,
            eof,
            (stray_in_alpha, |c| !stray_in_alpha(c)),
            "alpha text, ESC, GS, US, FS or RS",
        )
    }

    /// Incremental plot mode: one command per pen or step byte; filler and DEL are skipped.
    fn incremental(&mut self, input: &[u8], at: usize, eof: bool) -> Step {
        let b = input[0];
        if is_filler(b) || b == 0x7F {
            return Step::Skip(1);
        }
        if is_incremental_byte(b) {
            return self.ok(at, 1, Command::IncrementalPlot(b));
        }
        self.stray(
            input,
            at,
            eof,
            (stray_in_incremental, |c| !stray_in_incremental(c)),
            "an incremental plot byte (SP, P, A, B, D, E, F, H, I, J), ESC, GS, US, FS or RS",
        )
    }

    /// Bytes that have no meaning where they are (`rule.0`; `rule.1` is its negation): an error
    /// (strict), or one warning for the run of them, which is ignored (lenient; a run reaching
    /// the end of the buffer waits for its end, so the warnings do not depend on how the input
    /// is chunked).
    fn stray(
        &mut self,
        input: &[u8],
        at: usize,
        eof: bool,
        rule: StrayRule,
        expected: &str,
    ) -> Step {
        let b = input[0];
        if !self.lenient() {
            return self.bad(at, at, None, expected, Found::Byte(b), 1, true);
        }
        let n = match input.iter().position(|&c| !rule.0(c)) {
            Some(n) => n.max(1),
            None if eof => input.len(),
            None => return Step::NeedMore(Wait::Until(rule.1)),
        };
        let what = if n == 1 {
            "ignored".to_string()
        } else {
            format!("ignored with the {} bytes after it", n - 1)
        };
        Step::Item(
            n,
            Err(self.warning(at, at, None, expected, Found::Byte(b), what)),
        )
    }

    /// Vector and marker mode: xy addresses; filler is skipped.
    fn address(&mut self, input: &[u8], at: usize, eof: bool) -> Step {
        let b = input[0];
        if is_filler(b) {
            return Step::Skip(1);
        }
        if !(0x20..=0x7F).contains(&b) {
            return self.stray(
                input,
                at,
                eof,
                (stray_in_address, |c| !stray_in_address(c)),
                "an xy address byte (0x20..0x7F), ESC, GS, US, FS or RS",
            );
        }
        match params::parse_xy_in(input, self.grammar) {
            Ok((rest, (xy, reordered))) => {
                let len = input.len() - rest.len();
                let p = self.regs.apply(xy);
                if reordered {
                    self.queue_reordered(at, at, "VECTOR ADDRESS");
                }
                self.queue_stray_controls(&input[..len], at, at, "VECTOR ADDRESS");
                self.ok(at, len, Command::VectorAddress(p))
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
                true,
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
                let resync = e.kind != ParamErrorKind::CutShort;
                self.bad(
                    at + q,
                    at,
                    Some("VECTOR ADDRESS"),
                    expected,
                    found,
                    consumed,
                    resync,
                )
            }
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

    /// A problem that ends the element: an error (strict) or a warning (lenient). With `resync`
    /// decoding skips to the next ESC/GS/US/FS/RS.
    #[allow(clippy::too_many_arguments)]
    fn bad(
        &mut self,
        offset: usize,
        command_offset: usize,
        command: Option<&'static str>,
        expected: impl Into<String>,
        found: Found,
        consumed: usize,
        resync: bool,
    ) -> Step {
        self.skipping = resync;
        let recovery = if resync { SKIPPED } else { "dropped" };
        let mut e = self.warning(
            offset,
            command_offset,
            command,
            expected,
            found,
            recovery.to_string(),
        );
        if !self.lenient() {
            e.severity = Severity::Error;
            e.recovery = None;
        }
        Step::Item(consumed.max(1), Err(e))
    }

    /// A warning of the lenient grammar.
    fn warning(
        &self,
        offset: usize,
        command_offset: usize,
        command: Option<&'static str>,
        expected: impl Into<String>,
        found: Found,
        recovery: String,
    ) -> DecodeError {
        DecodeError {
            offset,
            expected: expected.into(),
            found,
            command,
            command_offset,
            severity: Severity::Warning,
            recovery: Some(recovery),
        }
    }

    /// Queue a warning for xy bytes that broke the 4014 order (lenient only).
    fn queue_reordered(&mut self, offset: usize, command_offset: usize, command: &'static str) {
        let w = self.warning(
            offset,
            command_offset,
            Some(command),
            "xy bytes in the 4014 order [Hi-Y] [[Extra] Lo-Y [Hi-X]] Lo-X",
            Found::Value("bytes out of that order".into()),
            "read by their tag bits, as the terminal does".into(),
        );
        self.queue.push_back(w);
    }

    /// Queue one warning for the stray control bytes the lenient grammar skipped inside `span`
    /// (which starts at absolute offset `at`).
    fn queue_stray_controls(
        &mut self,
        span: &[u8],
        at: usize,
        command_offset: usize,
        command: &'static str,
    ) {
        if !self.lenient() {
            return;
        }
        let mut stray = span
            .iter()
            .enumerate()
            .filter(|(_, b)| is_stray_control(**b));
        let Some((first, &b)) = stray.next() else {
            return;
        };
        let more = stray.count();
        let recovery = match more {
            0 => "ignored".to_string(),
            n => format!("ignored, with {n} more such bytes in the command"),
        };
        let w = self.warning(
            at + first,
            command_offset,
            Some(command),
            "a parameter byte",
            Found::Byte(b),
            recovery,
        );
        self.queue.push_back(w);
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
        match b1 {
            0x60..=0x77 => return self.ok(at, 2, Command::Select4014LineStyle(b1 - 0x60)),
            b'8'..=b';' => return self.ok(at, 2, Command::Select4014CharacterSize(b1 - b'8')),
            _ => {}
        }
        if b1 < 0x20 {
            return match opcode::lookup(&[b1]) {
                Some(info) => self.known(at, input, info, 2, eof),
                None => self.unknown(at, input, 2, 2, eof),
            };
        }
        if self.lenient() {
            match ansi::introduces(input, eof) {
                Some(true) => return self.ansi(input, at, eof),
                None => return Step::NeedMore(Wait::Bytes(1)),
                Some(false) => {}
            }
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

    /// An ANSI/VT sequence (lenient grammar): consumed whole and ignored; one cut short by a
    /// control byte or the end of the input is ignored too, with a warning.
    fn ansi(&mut self, input: &[u8], at: usize, eof: bool) -> Step {
        let (len, complete) = match ansi::sequence_len(input, eof) {
            AnsiEnd::Complete(n) => (n, true),
            AnsiEnd::CutShort(n) => (n, false),
            AnsiEnd::NeedMore(w) => return Step::NeedMore(w),
        };
        if !complete {
            let found = input
                .get(len)
                .map_or(Found::EndOfInput, |&b| Found::Byte(b));
            let w = self.warning(
                at + len,
                at,
                Some("IGNORED ANSI"),
                "the end of the ANSI sequence",
                found,
                "the sequence so far is ignored".into(),
            );
            self.queue.push_back(w);
        }
        self.ok(at, len, Command::AnsiSequence(input[1..len].to_vec()))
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
        match parse_params(input, params_start, info, self.regs, eof, self.grammar) {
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
            } => self.bad(at + q, at, Some(info.name), expected, found, consumed, true),
            ParamsEnd::Done(values, regs, end, reordered) => {
                match Command::from_params(info, values) {
                    Ok(cmd) => {
                        self.regs = regs;
                        if let Some(q) = reordered {
                            self.queue_reordered(at + q, at, info.name);
                        }
                        self.queue_stray_controls(
                            &input[params_start..end],
                            at + params_start,
                            at,
                            info.name,
                        );
                        self.ok(at, end, cmd)
                    }
                    Err(opcode::BuildError::NotQuadruples(n)) => self.bad(
                        at,
                        at,
                        Some(info.name),
                        "a colour-map array of (index, c1, c2, c3) quadruples",
                        Found::Value(format!("an array of {n} integers")),
                        end,
                        false,
                    ),
                    Err(opcode::BuildError::TypeMismatch) => self.bad(
                        at,
                        at,
                        Some(info.name),
                        "parameters of the table's types",
                        Found::Value("a type mismatch (decoder bug)".into()),
                        end,
                        false,
                    ),
                }
            }
        }
    }
}
