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
//! (0x7F) is data. An `ESC`, `GS`, `US` or `FS` where a parameter byte is expected makes them fail
//! with [`ParamErrorKind::CutShort`] (§1: an `ESC` arriving early starts a new command).

use nom::Parser;

use crate::command::{Real, Xy};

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
/// FF, the second byte of PAGE (`ESC FF`).
pub const FF: u8 = 0x0C;

/// Bytes ignored between the bytes of a parameter (§7): NUL and SYN are time fillers (RAL pads
/// with SYN after PAGE), CR and LF may be inserted by hosts that break long lines (VMS). Our
/// encoder never emits them inside a command.
pub const fn is_filler(b: u8) -> bool {
    matches!(b, 0x00 | 0x16 | b'\r' | b'\n')
}

/// Bytes that end a command early (and start the next thing): ESC, GS, US, FS.
pub const fn is_sync(b: u8) -> bool {
    matches!(b, ESC | GS | US | FS)
}

/// Bytes that form [`crate::Command::AlphaText`] in alpha mode: printable ASCII 0x20..=0x7E and
/// the text-layout controls BEL, BS, HT, LF, CR (the terminal acts on them in its dialog area).
/// In vector and marker mode CR and LF are filler instead (§7).
pub const fn is_alpha_text(b: u8) -> bool {
    matches!(b, 0x20..=0x7E | 0x07 | 0x08 | 0x09 | b'\n' | b'\r')
}

/// Why an encoder refused a value. Every variant is a value the wire format cannot carry, or
/// a command the stream's state does not allow.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    /// Integers are sign + 15-bit magnitude, so −32768 has no encoding.
    #[error("integer {0} is outside -32767..=32767")]
    IntegerOutOfRange(i32),
    /// xy coordinates are 12 bits.
    #[error("coordinate ({x}, {y}) is outside 0..=4095")]
    CoordinateOutOfRange {
        /// x as given.
        x: u16,
        /// y as given.
        y: u16,
    },
    /// Arrays are preceded by an integer count.
    #[error("array of {0} elements is longer than 32767")]
    ArrayTooLong(usize),
    /// A character array may only carry bytes 0x20..=0x7F (§1: a 7-bit stream; §7: no
    /// control bytes inside a command).
    #[error("character array byte {index} is 0x{byte:02X}, outside 0x20..=0x7F")]
    ControlInCharArray {
        /// Position in the array.
        index: usize,
        /// The byte.
        byte: u8,
    },
    /// A vector address outside vector and marker mode would be read as alpha text.
    #[error("VECTOR ADDRESS outside vector/marker mode (send GS or FS first)")]
    AddressOutsideVectorMode,
    /// Alpha text in vector or marker mode would be read as xy addresses.
    #[error("ALPHA TEXT in vector/marker mode (send US first)")]
    TextOutsideAlphaMode,
    /// Alpha text may only hold the bytes of [`is_alpha_text`], and at least one.
    #[error("ALPHA TEXT byte {index} is 0x{byte:02X}, not printable ASCII or BEL/BS/HT/LF/CR")]
    InvalidAlphaText {
        /// Position in the text.
        index: usize,
        /// The byte.
        byte: u8,
    },
    /// Empty alpha text writes no bytes and would not decode back.
    #[error("empty ALPHA TEXT")]
    EmptyAlphaText,
    /// Text or addresses right after an UNKNOWN command would be read as its parameters.
    #[error("{0} directly after an UNKNOWN command would be absorbed into its parameters")]
    AfterUnknown(&'static str),
    /// An UNKNOWN command's opcode or parameters contain ESC, GS, US or FS.
    #[error("UNKNOWN command contains the control byte 0x{0:02X} (ESC/GS/US/FS)")]
    SyncInUnknown(u8),
    /// A raster whose pixel array does not hold `width × height` values.
    #[error("raster of {width} × {height} elements has {pixels} pixel values")]
    InvalidRaster {
        /// Elements per row.
        width: u32,
        /// Rows.
        height: u32,
        /// Values in the pixel array.
        pixels: usize,
    },
    /// A raster position the 4115's pixel viewport cannot address.
    #[error("raster at ({left}, {bottom}) cannot be addressed as a pixel viewport")]
    RasterNotAddressable {
        /// Left screen pixel.
        left: u32,
        /// Bottom screen pixel.
        bottom: u32,
    },
    /// A colour-map entry the chosen colour coordinates cannot express.
    #[error("colour map entry {index}: colour coordinates {coordinates} cannot be written")]
    ColorCoordinates {
        /// The entry.
        index: usize,
        /// The SET COLOR MODE coordinate code.
        coordinates: i16,
    },
    /// A colour-map index the wire format cannot carry (entries are 16-bit integers).
    #[error("colour map entry {0} is beyond 32767")]
    ColorIndex(usize),
    /// A RUNLENGTH WRITE run the format cannot carry.
    #[error("runlength run: {0}")]
    Run(#[from] crate::pixel::PixelError),
    /// Writing the encoded bytes failed (the kind and the operating system's message are kept;
    /// `io::Error` itself is neither `Clone` nor `Eq`).
    #[error("cannot write the stream: {message}")]
    Write {
        /// What kind of failure.
        kind: std::io::ErrorKind,
        /// The error's message.
        message: String,
    },
}

impl From<std::io::Error> for EncodeError {
    fn from(e: std::io::Error) -> Self {
        Self::Write {
            kind: e.kind(),
            message: e.to_string(),
        }
    }
}

/// Append an integer in the minimal form GP/RAL/BRL send (§2.1): leading zero Hi-I bytes are
/// omitted, so 0..=15 take one byte, 16..=1023 two, 1024..=32767 three.
pub fn encode_int(v: i16, out: &mut Vec<u8>) -> Result<(), EncodeError> {
    let m = magnitude(v)?;
    if m >= 1024 {
        out.push(0x40 | (m >> 10) as u8);
    }
    if m >= 16 {
        out.push(0x40 | ((m >> 4) & 0x3F) as u8);
    }
    out.push(lo_i(v, m));
    Ok(())
}

/// Append an integer in ZB's padded form: the second Hi-I byte is always sent, so 0 is `40 30`
/// (§2.1 table, "ZB form"). Decoders must accept it; our encoder uses the minimal form.
pub fn encode_int_padded(v: i16, out: &mut Vec<u8>) -> Result<(), EncodeError> {
    let m = magnitude(v)?;
    if m >= 1024 {
        out.push(0x40 | (m >> 10) as u8);
    }
    out.push(0x40 | ((m >> 4) & 0x3F) as u8);
    out.push(lo_i(v, m));
    Ok(())
}

/// Bytes [`encode_int`] writes for `v` (1, 2 or 3), or 3 for unencodable values.
pub const fn int_len(v: i16) -> usize {
    let m = v.unsigned_abs();
    if m >= 1024 {
        3
    } else if m >= 16 {
        2
    } else {
        1
    }
}

fn magnitude(v: i16) -> Result<u16, EncodeError> {
    if v == i16::MIN {
        return Err(EncodeError::IntegerOutOfRange(i32::from(v)));
    }
    Ok(v.unsigned_abs())
}

fn lo_i(v: i16, m: u16) -> u8 {
    0x20 | if v >= 0 { 0x10 } else { 0 } | (m & 0x0F) as u8
}

/// Append a real as its two integers, mantissa then exponent (§2.2).
pub fn encode_real(r: Real, out: &mut Vec<u8>) -> Result<(), EncodeError> {
    encode_int(r.mantissa, out)?;
    encode_int(r.exponent, out)
}

/// How close to an integer the scaled mantissa must be for [`Real::from_f64`] to stop doubling:
/// 2⁻²⁰ is far below the 1/32767 resolution a 15-bit mantissa can express, so it only stops
/// on values that are exact binary fractions (0.5, 1.5, 90.0) and otherwise the doubling runs
/// until the mantissa uses all 15 bits.
pub const REAL_FRACTION_TOLERANCE: f64 = 1.0 / 1_048_576.0;

impl Real {
    /// A real from a float by RAL's normalisation (§2.2): halve while |mantissa| ≥ 32767
    /// (exponent up), double while the mantissa has a fraction above
    /// [`REAL_FRACTION_TOLERANCE`] and doubling keeps it below 32767 (exponent down), then round.
    /// 90.0 → 90·2⁰, 0.5 → 1·2⁻¹, 1.5 → 3·2⁻¹, 0.0 → 0·2⁰. `None` for non-finite values.
    pub fn from_f64(v: f64) -> Option<Real> {
        if !v.is_finite() {
            return None;
        }
        let mut m = v;
        let mut e: i32 = 0;
        while m.abs() >= f64::from(INT_MAGNITUDE_MAX) {
            m /= 2.0;
            e += 1;
        }
        while (m - m.round()).abs() > REAL_FRACTION_TOLERANCE
            && (2.0 * m).abs() < f64::from(INT_MAGNITUDE_MAX)
            && e > -i32::from(INT_MAGNITUDE_MAX)
        {
            m *= 2.0;
            e -= 1;
        }
        let mantissa = m.round().clamp(-32767.0, 32767.0) as i16;
        let exponent = i16::try_from(e).ok()?;
        Some(Real { mantissa, exponent })
    }
}

/// Append an integer array: the count, then each integer (§2.3).
pub fn encode_int_array(values: &[i16], out: &mut Vec<u8>) -> Result<(), EncodeError> {
    encode_count(values.len(), out)?;
    for &v in values {
        encode_int(v, out)?;
    }
    Ok(())
}

/// Append a character array: the count, then the raw bytes (§2.3). Bytes must be 0x20..=0x7F.
pub fn encode_char_array(chars: &[u8], out: &mut Vec<u8>) -> Result<(), EncodeError> {
    if let Some((index, &byte)) = chars
        .iter()
        .enumerate()
        .find(|(_, b)| !(0x20..=0x7F).contains(*b))
    {
        return Err(EncodeError::ControlInCharArray { index, byte });
    }
    encode_count(chars.len(), out)?;
    out.extend_from_slice(chars);
    Ok(())
}

fn encode_count(n: usize, out: &mut Vec<u8>) -> Result<(), EncodeError> {
    let n = i16::try_from(n).map_err(|_| EncodeError::ArrayTooLong(n))?;
    encode_int(n, out)
}

/// The four remembered bytes of an xy address (§2.4), as 5-bit fields without their tag bits.
/// The terminal keeps them between addresses, which is what lets an encoder omit unchanged
/// bytes. (Lo-X is always sent, so it is not remembered.)
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct XyRegisters {
    /// y bits 11..7.
    pub hi_y: u8,
    /// 4·(y mod 4) + (x mod 4).
    pub extra: u8,
    /// y bits 6..2.
    pub lo_y: u8,
    /// x bits 11..7.
    pub hi_x: u8,
}

impl XyRegisters {
    /// The registers after sending `xy` in full, and its Lo-X field.
    pub const fn of(xy: Xy) -> (XyRegisters, u8) {
        let (x, y) = (xy.x, xy.y);
        (
            XyRegisters {
                hi_y: ((y >> 7) & 0x1F) as u8,
                extra: (((y & 3) << 2) | (x & 3)) as u8,
                lo_y: ((y >> 2) & 0x1F) as u8,
                hi_x: ((x >> 7) & 0x1F) as u8,
            },
            ((x >> 2) & 0x1F) as u8,
        )
    }

    /// Update the registers with the bytes of one received address and return the address it
    /// denotes: `x = hx<<7 | lx<<2 | (ex & 3)`, `y = hy<<7 | ly<<2 | (ex>>2 & 3)` (§2.4).
    pub fn apply(&mut self, b: XyBytes) -> Xy {
        if let Some(v) = b.hi_y {
            self.hi_y = v;
        }
        if let Some(v) = b.extra {
            self.extra = v;
        }
        if let Some(v) = b.lo_y {
            self.lo_y = v;
        }
        if let Some(v) = b.hi_x {
            self.hi_x = v;
        }
        let x = u16::from(self.hi_x) << 7 | u16::from(b.lo_x) << 2 | u16::from(self.extra & 3);
        let y = u16::from(self.hi_y) << 7
            | u16::from(self.lo_y) << 2
            | u16::from((self.extra >> 2) & 3);
        Xy { x, y }
    }
}

/// The bytes of one xy address as received, fields without tag bits; `None` = omitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct XyBytes {
    /// Hi-Y if sent.
    pub hi_y: Option<u8>,
    /// Extra if sent.
    pub extra: Option<u8>,
    /// Lo-Y if sent.
    pub lo_y: Option<u8>,
    /// Hi-X if sent.
    pub hi_x: Option<u8>,
    /// Lo-X (always sent).
    pub lo_x: u8,
}

/// Append an xy address with all five bytes (RAL/ZB form; what we send in ESC commands).
pub fn encode_xy_full(xy: Xy, out: &mut Vec<u8>) -> Result<XyRegisters, EncodeError> {
    encode_xy(xy, None, out)
}

/// Append an xy address, omitting the bytes the terminal already holds in `prev` by the rules
/// of §2.4: Hi-Y only if changed; Extra only if changed; Lo-Y if changed or if Extra or Hi-X is
/// sent; Hi-X only if changed; Lo-X always. `prev = None` (state unknown) sends all five bytes.
/// Returns the registers after the address.
pub fn encode_xy(
    xy: Xy,
    prev: Option<&XyRegisters>,
    out: &mut Vec<u8>,
) -> Result<XyRegisters, EncodeError> {
    if xy.x > Xy::MAX || xy.y > Xy::MAX {
        return Err(EncodeError::CoordinateOutOfRange { x: xy.x, y: xy.y });
    }
    let (r, lo_x) = XyRegisters::of(xy);
    match prev {
        None => out.extend_from_slice(&[
            0x20 | r.hi_y,
            0x60 | r.extra,
            0x60 | r.lo_y,
            0x20 | r.hi_x,
            0x40 | lo_x,
        ]),
        Some(p) => {
            let send_extra = r.extra != p.extra;
            let send_hi_x = r.hi_x != p.hi_x;
            if r.hi_y != p.hi_y {
                out.push(0x20 | r.hi_y);
            }
            if send_extra {
                out.push(0x60 | r.extra);
            }
            if r.lo_y != p.lo_y || send_extra || send_hi_x {
                out.push(0x60 | r.lo_y);
            }
            if send_hi_x {
                out.push(0x20 | r.hi_x);
            }
            out.push(0x40 | lo_x);
        }
    }
    Ok(r)
}

// ------------------------------------------------------------------------------------------
// Parsers
// ------------------------------------------------------------------------------------------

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

fn fail<T>(input: &[u8], kind: ParamErrorKind) -> PResult<'_, T> {
    Err(nom::Err::Error(ParamError { input, kind }))
}

fn incomplete<T>() -> PResult<'static, T> {
    Err(nom::Err::Incomplete(nom::Needed::new(1)))
}

/// The next non-filler byte and the input after it; `Incomplete` at the end,
/// [`ParamErrorKind::CutShort`] on ESC/GS/US/FS, `Expected(what)` on other control bytes and
/// on bytes above 0x7F (the protocol is 7-bit, §1).
fn param_byte<'a>(mut input: &'a [u8], what: &'static str) -> PResult<'a, u8> {
    loop {
        match input.first() {
            None => return incomplete(),
            Some(&b) if is_filler(b) => input = &input[1..],
            Some(&b) if is_sync(b) => return fail(input, ParamErrorKind::CutShort),
            Some(&b) if !(0x20..=0x7F).contains(&b) => {
                return fail(input, ParamErrorKind::Expected(what));
            }
            Some(&b) => return Ok((&input[1..], b)),
        }
    }
}

const INT_EXPECTED: &str = "an integer byte (Hi-I 0x40..0x7F or Lo-I 0x20..0x3F)";

/// Parse an integer (§2.1) in any form: minimal, ZB-padded (any number of leading zero Hi-I
/// bytes), and PLplot's negative zero `20` (read as 0). Magnitudes above 32767 fail with
/// [`ParamErrorKind::IntegerOverflow`] at the byte that overflows.
pub fn parse_int(input: &[u8]) -> PResult<'_, i16> {
    let mut acc: u32 = 0;
    let mut rest = input;
    loop {
        let at = rest;
        let (r, b) = param_byte(rest, INT_EXPECTED)?;
        rest = r;
        if b >= 0x40 {
            acc = acc << 6 | u32::from(b & 0x3F);
            // after the Lo-I the value is acc·16 + lo ≤ 32767, so acc ≤ 2047
            if acc > 2047 {
                return fail(at, ParamErrorKind::IntegerOverflow);
            }
        } else {
            let m = (acc << 4 | u32::from(b & 0x0F)) as i16;
            let v = if b & 0x10 != 0 { m } else { -m };
            return Ok((rest, v));
        }
    }
}

/// Parse a real: mantissa and exponent integers (§2.2), kept as sent.
pub fn parse_real(input: &[u8]) -> PResult<'_, Real> {
    (parse_int, parse_int)
        .map(|(mantissa, exponent)| Real { mantissa, exponent })
        .parse(input)
}

/// A non-negative count (of an array), as `usize`.
pub(crate) fn parse_count(input: &[u8]) -> PResult<'_, usize> {
    let (rest, n) = parse_int(input)?;
    if n < 0 {
        // point at the count's first non-filler byte
        let at = &input[input.iter().position(|b| !is_filler(*b)).unwrap_or(0)..];
        return fail(at, ParamErrorKind::NegativeCount);
    }
    Ok((rest, n as usize))
}

/// Parse an integer array: a non-negative count, then that many integers (§2.3).
pub fn parse_int_array(input: &[u8]) -> PResult<'_, Vec<i16>> {
    nom::multi::length_count(parse_count, parse_int).parse(input)
}

/// Parse a character array: a non-negative count, then that many bytes 0x20..=0x7F (filler
/// between them skipped, §7).
pub fn parse_char_array(input: &[u8]) -> PResult<'_, Vec<u8>> {
    nom::multi::length_count(parse_count, |i| param_byte(i, "a character (0x20..0x7F)"))
        .parse(input)
}

/// Parse the bytes of one xy address (§2.4 decoder algorithm) without resolving omitted
/// bytes; resolve them with [`XyRegisters::apply`]. Grammar: `[Hi-Y] [[Extra] Lo-Y [Hi-X]]
/// Lo-X`, where a 0x20..0x3F byte is Hi-X only after a Lo-Y, and of two 0x60..0x7F bytes the
/// first is Extra. Anything else (two Hi-Y, three 0x60..0x7F bytes, two Hi-X) is an error.
pub fn parse_xy_bytes(input: &[u8]) -> PResult<'_, XyBytes> {
    let mut hi_y = None;
    let mut lows: [Option<u8>; 2] = [None, None];
    let mut hi_x = None;
    let mut rest = input;
    loop {
        let at = rest;
        let (r, b) = param_byte(rest, "an xy byte (0x20..0x7F)")?;
        rest = r;
        match b {
            0x40..=0x5F => {
                // `lows` fills in order: two bytes are Extra then Lo-Y, one is Lo-Y
                let (extra, lo_y) = match lows {
                    [Some(e), Some(l)] => (Some(e), Some(l)),
                    [first, _] => (None, first),
                };
                return Ok((
                    rest,
                    XyBytes {
                        hi_y,
                        extra,
                        lo_y,
                        hi_x,
                        lo_x: b & 0x1F,
                    },
                ));
            }
            0x60..=0x7F => {
                if hi_x.is_some() {
                    return fail(at, ParamErrorKind::Expected("Lo-X (0x40..0x5F) after Hi-X"));
                }
                match lows {
                    [None, _] => lows[0] = Some(b & 0x1F),
                    [Some(_), None] => lows[1] = Some(b & 0x1F),
                    _ => {
                        return fail(
                            at,
                            ParamErrorKind::Expected(
                                "Hi-X (0x20..0x3F) or Lo-X (0x40..0x5F) after Extra and Lo-Y",
                            ),
                        );
                    }
                }
            }
            _ => {
                // 0x20..=0x3F
                if lows[0].is_some() {
                    if hi_x.is_some() {
                        return fail(at, ParamErrorKind::Expected("Lo-X (0x40..0x5F) after Hi-X"));
                    }
                    hi_x = Some(b & 0x1F);
                } else if hi_y.is_some() {
                    return fail(
                        at,
                        ParamErrorKind::Expected(
                            "Extra/Lo-Y (0x60..0x7F) or Lo-X (0x40..0x5F) after Hi-Y",
                        ),
                    );
                } else {
                    hi_y = Some(b & 0x1F);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn int(v: i16) -> Vec<u8> {
        let mut o = Vec::new();
        encode_int(v, &mut o).unwrap();
        o
    }
    fn padded(v: i16) -> Vec<u8> {
        let mut o = Vec::new();
        encode_int_padded(v, &mut o).unwrap();
        o
    }

    /// §2.1 table: value, minimal bytes, ZB bytes.
    const INT_TABLE: &[(i16, &[u8], &[u8])] = &[
        (0, &[0x30], &[0x40, 0x30]),
        (1, &[0x31], &[0x40, 0x31]),
        (15, &[0x3F], &[0x40, 0x3F]),
        (16, &[0x41, 0x30], &[0x41, 0x30]),
        (-1, &[0x21], &[0x40, 0x21]),
        (-16, &[0x41, 0x20], &[0x41, 0x20]),
        (1000, &[0x7E, 0x38], &[0x7E, 0x38]),
        (1024, &[0x41, 0x40, 0x30], &[0x41, 0x40, 0x30]),
        (32767, &[0x5F, 0x7F, 0x3F], &[0x5F, 0x7F, 0x3F]),
        (-32767, &[0x5F, 0x7F, 0x2F], &[0x5F, 0x7F, 0x2F]),
    ];

    #[test]
    fn integer_table_exact_bytes_both_forms() {
        for &(v, min, zb) in INT_TABLE {
            assert_eq!(int(v), min, "minimal {v}");
            assert_eq!(padded(v), zb, "ZB {v}");
            assert_eq!(int_len(v), min.len());
            assert_eq!(parse_int(&[min, b"X"].concat()).unwrap(), (&b"X"[..], v));
            assert_eq!(parse_int(&[zb, b"X"].concat()).unwrap(), (&b"X"[..], v));
        }
        assert_eq!(
            encode_int(i16::MIN, &mut Vec::new()),
            Err(EncodeError::IntegerOutOfRange(-32768))
        );
    }

    #[test]
    fn integer_decoder_tolerances() {
        // PLplot's negative zero
        assert_eq!(parse_int(b"\x20").unwrap().1, 0);
        // leading zero Hi-I bytes, filler between bytes
        assert_eq!(parse_int(b"@@@\x16\r\n0").unwrap().1, 0);
        assert_eq!(parse_int(b"A\x00@0").unwrap().1, 1024);
        // 0x7F as data
        assert_eq!(parse_int(&[0x5F, 0x7F, 0x3F]).unwrap().1, 32767);
        // overflow: 32768 would need top Hi-I 0x60
        let e = parse_int(&[0x60, 0x40, 0x30]).unwrap_err();
        assert!(matches!(
            e,
            nom::Err::Error(ParamError {
                kind: ParamErrorKind::IntegerOverflow,
                ..
            })
        ));
        // cut short and incomplete
        let e = parse_int(b"A\x1b").unwrap_err();
        assert!(matches!(
            e,
            nom::Err::Error(ParamError {
                kind: ParamErrorKind::CutShort,
                ..
            })
        ));
        assert!(matches!(parse_int(b"A"), Err(nom::Err::Incomplete(_))));
        assert!(matches!(
            parse_int(b"\x07"),
            Err(nom::Err::Error(ParamError {
                kind: ParamErrorKind::Expected(_),
                ..
            }))
        ));
    }

    #[test]
    fn reals_from_the_spec() {
        let cases: &[(f64, &[u8], i16, i16)] = &[
            (0.0, &[0x30, 0x30], 0, 0),
            (1.0, &[0x31, 0x30], 1, 0),
            (90.0, &[0x45, 0x3A, 0x30], 90, 0),
            (-90.0, &[0x45, 0x2A, 0x30], -90, 0),
            (0.5, &[0x31, 0x21], 1, -1),
            (1.5, &[0x33, 0x21], 3, -1),
            (100.0, &[0x46, 0x34, 0x30], 100, 0),
        ];
        for &(v, bytes, m, e) in cases {
            let r = Real::from_f64(v).unwrap();
            assert_eq!((r.mantissa, r.exponent), (m, e), "{v}");
            let mut o = Vec::new();
            encode_real(r, &mut o).unwrap();
            assert_eq!(o, bytes, "{v}");
            assert!(matches!(
                parse_real(&bytes[..1]),
                Err(nom::Err::Incomplete(_))
            ));
            let (_, back) = parse_real(&[bytes, b"!"].concat()).unwrap();
            assert_eq!(back, r);
            assert_eq!(back.to_f64(), v);
        }
        // 90 as 45·2¹ decodes to the same value
        let (_, r) = parse_real(&[0x42, 0x3D, 0x31, b'X']).unwrap();
        assert_eq!(r.to_f64(), 90.0);
        // large and fractional values keep 15 significant bits
        for v in [1.0e6, -123_456.7, 1.0 / 3.0, 0.001, 359.99] {
            let r = Real::from_f64(v).unwrap();
            assert!((r.to_f64() - v).abs() <= v.abs() / 16384.0, "{v} -> {r:?}");
        }
        assert_eq!(Real::from_f64(f64::NAN), None);
    }

    #[test]
    fn arrays_from_the_spec() {
        let mut o = Vec::new();
        encode_int_array(&[3, 100, 50, 0], &mut o).unwrap();
        assert_eq!(o, [0x34, 0x33, 0x46, 0x34, 0x43, 0x32, 0x30]);
        assert_eq!(
            parse_int_array(&[&o[..], b"!"].concat()).unwrap().1,
            [3, 100, 50, 0]
        );
        let mut o = Vec::new();
        encode_char_array(b"Hi", &mut o).unwrap();
        assert_eq!(o, [0x32, 0x48, 0x69]);
        assert_eq!(parse_char_array(&o).unwrap().1, b"Hi");
        assert_eq!(
            encode_char_array(b"a\rb", &mut Vec::new()),
            Err(EncodeError::ControlInCharArray {
                index: 1,
                byte: b'\r'
            })
        );
        let e = parse_int_array(b"!").unwrap_err();
        assert!(matches!(
            e,
            nom::Err::Error(ParamError {
                kind: ParamErrorKind::NegativeCount,
                ..
            })
        ));
    }

    fn full(x: u16, y: u16) -> Vec<u8> {
        let mut o = Vec::new();
        encode_xy_full(Xy::new(x, y), &mut o).unwrap();
        o
    }

    #[test]
    fn xy_full_form_table() {
        let table: &[((u16, u16), [u8; 5])] = &[
            ((0, 0), [0x20, 0x60, 0x60, 0x20, 0x40]),
            ((1, 2), [0x20, 0x69, 0x60, 0x20, 0x40]),
            ((10, 20), [0x20, 0x62, 0x65, 0x20, 0x42]),
            ((2048, 1536), [0x2C, 0x60, 0x60, 0x30, 0x40]),
            ((1279, 1023), [0x27, 0x6F, 0x7F, 0x29, 0x5F]),
            ((4095, 3071), [0x37, 0x6F, 0x7F, 0x3F, 0x5F]),
        ];
        for &((x, y), bytes) in table {
            assert_eq!(full(x, y), bytes, "({x},{y})");
            let (_, b) = parse_xy_bytes(&bytes).unwrap();
            let mut regs = XyRegisters {
                hi_y: 9,
                extra: 9,
                lo_y: 9,
                hi_x: 9,
            };
            assert_eq!(regs.apply(b), Xy::new(x, y));
        }
        assert_eq!(
            encode_xy_full(Xy { x: 4096, y: 0 }, &mut Vec::new()),
            Err(EncodeError::CoordinateOutOfRange { x: 4096, y: 0 })
        );
    }

    #[test]
    fn xy_omission_example_from_gnuplot() {
        // §2.4 omission example, fresh state
        let seq: &[((u16, u16), &[u8])] = &[
            ((0, 0), &[0x20, 0x60, 0x60, 0x20, 0x40]),
            ((0, 0), &[0x40]),
            ((4, 0), &[0x41]),
            ((4, 4), &[0x61, 0x41]),
            ((132, 4), &[0x61, 0x21, 0x41]),
            ((133, 4), &[0x61, 0x61, 0x41]),
            ((133, 5), &[0x65, 0x61, 0x41]),
        ];
        let mut prev: Option<XyRegisters> = None;
        let mut dec = XyRegisters::default();
        for &((x, y), bytes) in seq {
            let mut o = Vec::new();
            prev = Some(encode_xy(Xy::new(x, y), prev.as_ref(), &mut o).unwrap());
            assert_eq!(o, bytes, "({x},{y})");
            let (rest, b) = parse_xy_bytes(&o).unwrap();
            assert!(rest.is_empty());
            assert_eq!(dec.apply(b), Xy::new(x, y));
        }
    }

    #[test]
    fn four_byte_address_keeps_previous_extra() {
        // ZB's 4-byte (100,200) reads as (400,800) with Extra 0
        let (_, b) = parse_xy_bytes(&[0x26, 0x68, 0x23, 0x44]).unwrap();
        assert_eq!(b.extra, None);
        assert_eq!(XyRegisters::default().apply(b), Xy::new(400, 800));
    }

    #[test]
    fn xy_grammar_errors() {
        for bad in [&b"  @"[..], b"`` `@", b"```@", b"` `!@"] {
            assert!(
                matches!(
                    parse_xy_bytes(bad),
                    Err(nom::Err::Error(ParamError {
                        kind: ParamErrorKind::Expected(_),
                        ..
                    }))
                ),
                "{bad:?}"
            );
        }
        // filler inside an address is skipped
        let (_, b) = parse_xy_bytes(b" \r\n`\x16` @").unwrap();
        assert_eq!(XyRegisters::default().apply(b), Xy::new(0, 0));
    }
}
