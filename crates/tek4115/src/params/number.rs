//! Integers, reals, integer arrays and character arrays (`docs/tek4100-protocol.md` §2.1–§2.3):
//! encoders and streaming parsers.

use nom::Parser;

use super::{
    EncodeError, Grammar, INT_EXPECTED, PResult, ParamErrorKind, fail, is_filler, param_byte,
};
use crate::command::Real;

use super::INT_MAGNITUDE_MAX;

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

/// Parse an integer (§2.1) in any form: minimal, ZB-padded (any number of leading zero Hi-I
/// bytes), and PLplot's negative zero `20` (read as 0). Magnitudes above 32767 fail with
/// [`ParamErrorKind::IntegerOverflow`] at the byte that overflows.
pub fn parse_int(input: &[u8]) -> PResult<'_, i16> {
    parse_int_in(input, Grammar::Strict)
}

/// [`parse_int`] in either [`Grammar`].
pub fn parse_int_in(input: &[u8], grammar: Grammar) -> PResult<'_, i16> {
    let mut acc: u32 = 0;
    let mut rest = input;
    loop {
        let at = rest;
        let (r, b) = param_byte(rest, INT_EXPECTED, grammar)?;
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
    parse_real_in(input, Grammar::Strict)
}

/// [`parse_real`] in either [`Grammar`].
pub fn parse_real_in(input: &[u8], grammar: Grammar) -> PResult<'_, Real> {
    let int = |i| parse_int_in(i, grammar);
    (int, int)
        .map(|(mantissa, exponent)| Real { mantissa, exponent })
        .parse(input)
}

/// A non-negative count (of an array), as `usize`, in either [`Grammar`].
pub(crate) fn parse_count_in(input: &[u8], grammar: Grammar) -> PResult<'_, usize> {
    let (rest, n) = parse_int_in(input, grammar)?;
    if n < 0 {
        // point at the count's first non-filler byte
        let at = &input[input.iter().position(|b| !is_filler(*b)).unwrap_or(0)..];
        return fail(at, ParamErrorKind::NegativeCount);
    }
    Ok((rest, n as usize))
}

/// Parse an integer array: a non-negative count, then that many integers (§2.3).
pub fn parse_int_array(input: &[u8]) -> PResult<'_, Vec<i16>> {
    parse_int_array_in(input, Grammar::Strict)
}

/// [`parse_int_array`] in either [`Grammar`].
pub fn parse_int_array_in(input: &[u8], grammar: Grammar) -> PResult<'_, Vec<i16>> {
    nom::multi::length_count(|i| parse_count_in(i, grammar), |i| parse_int_in(i, grammar))
        .parse(input)
}

/// Parse a character array: a non-negative count, then that many bytes 0x20..=0x7F (filler
/// between them skipped, §7).
pub fn parse_char_array(input: &[u8]) -> PResult<'_, Vec<u8>> {
    parse_char_array_in(input, Grammar::Strict)
}

/// [`parse_char_array`] in either [`Grammar`].
pub fn parse_char_array_in(input: &[u8], grammar: Grammar) -> PResult<'_, Vec<u8>> {
    nom::multi::length_count(
        |i| parse_count_in(i, grammar),
        |i| param_byte(i, "a character (0x20..0x7F)", grammar),
    )
    .parse(input)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ParamError, ParamErrorKind};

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
}
