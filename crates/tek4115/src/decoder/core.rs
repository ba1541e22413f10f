//! The decoder's state machine, shared by [`super::decode`], [`super::iter`] and
//! [`super::StreamDecoder`]: one element (command, error, or skipped filler) per step.

use std::borrow::Cow;

use super::wait::Wait;
use super::{DecodeError, Decoded, Found};
use crate::command::{Command, StreamMode};
use crate::opcode::{self, OpcodeInfo, ParamType, ParamValue};
use crate::params::{
    self, ESC, FF, FS, GS, ParamError, ParamErrorKind, US, XyRegisters, is_alpha_text, is_filler,
    is_sync,
};

/// Decoder state shared by both front ends.
#[derive(Debug, Default, Clone)]
pub(super) struct Core {
    pub(super) mode: StreamMode,
    regs: XyRegisters,
    /// After an error: skip to the next ESC/GS/US/FS.
    skipping: bool,
}

pub(super) enum Step {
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
    pub(super) fn step(&mut self, input: &[u8], at: usize, eof: bool) -> Step {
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
