//! The parameters of an ESC command from the opcode table, parsed in either grammar with the
//! nom parsers of [`crate::params`]: the values and the xy registers after them, or where they
//! were cut short or went wrong, or what the decoder must wait for before trying again.

use std::borrow::Cow;

use super::Found;
use super::wait::Wait;
use crate::opcode::{OpcodeInfo, ParamType, ParamValue};
use crate::params::{self, Grammar, ParamError, ParamErrorKind, XyRegisters, is_stray_control};

/// How a command's parameters ended.
pub(super) enum ParamsEnd {
    /// Parsed: the values, the registers after them, the end, and the offset (from the command's
    /// start) of the first xy parameter whose bytes were read by their tags.
    Done(Vec<ParamValue<'static>>, XyRegisters, usize, Option<usize>),
    CutShort(usize),
    Bad {
        at: usize,
        expected: String,
        found: Found,
        consumed: usize,
    },
    NeedMore(Wait),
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
pub(super) fn parse_params(
    input: &[u8],
    start: usize,
    info: &OpcodeInfo,
    mut regs: XyRegisters,
    eof: bool,
    grammar: Grammar,
) -> ParamsEnd {
    let mut rest = &input[start..];
    let mut values = Vec::with_capacity(info.params.len());
    let mut reordered = None;
    for (i, &t) in info.params.iter().enumerate() {
        let here = input.len() - rest.len();
        let r = match t {
            ParamType::Int => {
                params::parse_int_in(rest, grammar).map(|(r, v)| (r, ParamValue::Int(v)))
            }
            ParamType::Real => {
                params::parse_real_in(rest, grammar).map(|(r, v)| (r, ParamValue::Real(v)))
            }
            ParamType::Xy => params::parse_xy_in(rest, grammar).map(|(r, (b, out_of_order))| {
                if out_of_order && reordered.is_none() {
                    reordered = Some(here);
                }
                (r, ParamValue::Xy(regs.apply(b)))
            }),
            ParamType::IntArray => params::parse_int_array_in(rest, grammar)
                .map(|(r, v)| (r, ParamValue::IntArray(Cow::Owned(v)))),
            ParamType::CharArray => params::parse_char_array_in(rest, grammar)
                .map(|(r, v)| (r, ParamValue::CharArray(Cow::Owned(v)))),
        };
        match r {
            Ok((r, v)) => {
                values.push(v);
                rest = r;
            }
            Err(nom::Err::Incomplete(_)) if !eof => {
                return ParamsEnd::NeedMore(wait_in(t, rest, grammar));
            }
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
    ParamsEnd::Done(values, regs, input.len() - rest.len(), reordered)
}

/// What a parameter of type `t` that ran out of input in `rest` (its bytes so far) waits for.
/// Arrays wait for their missing elements; anything else (a few bytes long) for one more byte
/// that is not filler (filler inside a parameter is skipped, so it cannot change the parse).
fn wait_in(t: ParamType, rest: &[u8], grammar: Grammar) -> Wait {
    let next_byte = Wait::Until(|c| !params::is_filler(c));
    let Ok((elements, count)) = params::parse_count_in(rest, grammar) else {
        return next_byte;
    };
    let counted = |b: &&u8| !params::is_filler(**b) && !is_stray_control(**b);
    match t {
        ParamType::IntArray => {
            // The elements so far parse without error: count their Lo-I bytes and carry the
            // Hi-I bits of the one in progress.
            let (mut done, mut acc) = (0usize, 0u32);
            for &b in elements.iter().filter(counted) {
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
            let got = elements.iter().filter(counted).count();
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
