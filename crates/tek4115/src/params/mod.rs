//! Parameter encodings of the 4100-series protocol (`docs/tek4100-protocol.md` §2), each with
//! an encoder (appending to a `Vec<u8>`) and a streaming [nom] parser.
//!
//! | type | encoder | parser | spec |
//! |---|---|---|---|
//! | integer (Hi-I, Hi-I, Lo-I) | [`encode_int`], [`encode_int_padded`] | [`parse_int`] | §2.1 |
//! | real (mantissa, exponent) | [`encode_real`], [`Real::from_f64`] | [`parse_real`] | §2.2 |
//! | integer array | [`encode_int_array`] | [`parse_int_array`] | §2.3 |
//! | character array | [`encode_char_array`] | [`parse_char_array`] | §2.3 |
//! | xy address (Hi-Y, Extra, Lo-Y, Hi-X, Lo-X) | [`encode_xy`], [`encode_xy_full`] | [`parse_xy_bytes`] + [`XyRegisters::apply`] | §2.4 |
//!
//! Packed pixel arrays (§2.5) and runlength codes (§2.6) are in [`crate::pixel`]; on the wire
//! they are a character array and an integer array.
//!
//! The parsers are *streaming*: they return [`nom::Err::Incomplete`] when the input ends inside
//! a parameter, so a caller holding a partial buffer can wait for more bytes. They skip the
//! filler bytes NUL, SYN, CR and LF between the bytes of a parameter (§7, [`is_filler`]); DEL
//! (0x7F) is data. An `ESC`, `GS`, `US`, `FS` or `RS` where a parameter byte is expected makes
//! them fail with [`ParamErrorKind::CutShort`] (§1: an `ESC` arriving early starts a new command).
//!
//! Each parser exists in two grammars ([`Grammar`]): **strict** (the `parse_*` functions; what
//! our encoder writes and the spec allows) and **lenient** (the `parse_*_in` functions with
//! [`Grammar::Lenient`]; what the terminal does with real streams): a control byte that is not
//! ESC/GS/US/FS/RS is skipped like filler, and the bytes of an xy address update whichever
//! register their tag bits name, in any order ([`parse_xy_in`]). The decoder reports every such
//! reading as a warning with its offset.

mod error;
mod number;
mod xy;

pub use error::EncodeError;
pub(crate) use number::parse_count_in;
pub use number::{
    REAL_FRACTION_TOLERANCE, encode_char_array, encode_int, encode_int_array, encode_int_padded,
    encode_real, int_len, parse_char_array, parse_char_array_in, parse_int, parse_int_array,
    parse_int_array_in, parse_int_in, parse_real, parse_real_in,
};
pub use xy::{XyBytes, XyRegisters, encode_xy, encode_xy_full, parse_xy_bytes, parse_xy_in};

/// Which grammar a parser reads (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Grammar {
    /// The spec's grammar: a byte that fits nowhere is an error.
    #[default]
    Strict,
    /// The terminal's reading: stray control bytes are skipped, xy bytes are read by their tags.
    Lenient,
}

/// The largest integer magnitude on the wire: 15 bits (§2.1).
pub const INT_MAGNITUDE_MAX: i16 = 32767;

/// ESC, the command introducer.
pub const ESC: u8 = 0x1B;
/// GS, enter vector mode.
pub const GS: u8 = 0x1D;
/// US, enter alpha mode.
pub const US: u8 = 0x1F;
/// FS, enter marker mode.
pub const FS: u8 = 0x1C;
/// RS, enter 4014 incremental plot mode.
pub const RS: u8 = 0x1E;
/// FF, the second byte of PAGE (`ESC FF`).
pub const FF: u8 = 0x0C;

/// Bytes ignored between the bytes of a parameter (§7): NUL and SYN are time fillers (RAL pads
/// with SYN after PAGE), CR and LF may be inserted by hosts that break long lines (VMS). Our
/// encoder never emits them inside a command.
pub const fn is_filler(b: u8) -> bool {
    matches!(b, 0x00 | 0x16 | b'\r' | b'\n')
}

/// Bytes that end a command early (and start the next thing): ESC and the mode controls GS, US,
/// FS, RS.
pub const fn is_sync(b: u8) -> bool {
    matches!(b, ESC | GS | US | FS | RS)
}

/// Bytes the lenient grammar skips inside a parameter: control bytes that neither end a command
/// ([`is_sync`]) nor are [`is_filler`] (BEL, BS, HT, VT, FF, SO, XON/XOFF, …).
pub const fn is_stray_control(b: u8) -> bool {
    b < 0x20 && !is_sync(b) && !is_filler(b)
}

/// Bytes that form [`crate::Command::AlphaText`] in alpha mode: printable ASCII 0x20..=0x7E and
/// the text-layout controls BEL, BS, HT, LF, CR (the terminal acts on them in its dialog area).
/// In vector and marker mode CR and LF are filler instead (§7).
pub const fn is_alpha_text(b: u8) -> bool {
    matches!(b, 0x20..=0x7E | 0x07 | 0x08 | 0x09 | b'\n' | b'\r')
}

/// What went wrong in a parameter parser.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamErrorKind {
    /// An ESC, GS, US or FS arrived where a parameter byte was expected (§1).
    CutShort,
    /// A byte that cannot appear here; the string says what could.
    Expected(&'static str),
    /// An integer whose magnitude exceeds 32767 (more significant Hi-I bits than 15 allow).
    IntegerOverflow,
    /// An array or character count below zero.
    NegativeCount,
    /// A nom combinator failed (not produced by this module's parsers).
    Nom(nom::error::ErrorKind),
}

/// A parameter parser's error: the input at the offending byte and the reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParamError<'a> {
    /// The remaining input, starting at the offending byte (empty at end of input).
    pub input: &'a [u8],
    /// The reason.
    pub kind: ParamErrorKind,
}

impl<'a> nom::error::ParseError<&'a [u8]> for ParamError<'a> {
    fn from_error_kind(input: &'a [u8], kind: nom::error::ErrorKind) -> Self {
        ParamError {
            input,
            kind: ParamErrorKind::Nom(kind),
        }
    }
    fn append(_: &'a [u8], _: nom::error::ErrorKind, other: Self) -> Self {
        other
    }
}

/// Result of a parameter parser.
pub type PResult<'a, T> = nom::IResult<&'a [u8], T, ParamError<'a>>;

pub(crate) fn fail<T>(input: &[u8], kind: ParamErrorKind) -> PResult<'_, T> {
    Err(nom::Err::Error(ParamError { input, kind }))
}

pub(crate) fn incomplete<T>() -> PResult<'static, T> {
    Err(nom::Err::Incomplete(nom::Needed::new(1)))
}

/// The next non-filler byte and the input after it; `Incomplete` at the end,
/// [`ParamErrorKind::CutShort`] on ESC/GS/US/FS/RS, `Expected(what)` on other control bytes
/// (skipped instead in the lenient grammar) and on bytes above 0x7F (the protocol is 7-bit, §1).
pub(crate) fn param_byte<'a>(
    mut input: &'a [u8],
    what: &'static str,
    grammar: Grammar,
) -> PResult<'a, u8> {
    loop {
        match input.first() {
            None => return incomplete(),
            Some(&b) if is_filler(b) => input = &input[1..],
            Some(&b) if grammar == Grammar::Lenient && is_stray_control(b) => input = &input[1..],
            Some(&b) if is_sync(b) => return fail(input, ParamErrorKind::CutShort),
            Some(&b) if !(0x20..=0x7F).contains(&b) => {
                return fail(input, ParamErrorKind::Expected(what));
            }
            Some(&b) => return Ok((&input[1..], b)),
        }
    }
}

pub(crate) const INT_EXPECTED: &str = "an integer byte (Hi-I 0x40..0x7F or Lo-I 0x20..0x3F)";
