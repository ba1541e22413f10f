//! xy addresses (`docs/tek4100-protocol.md` §2.4): the remembered registers, the encoder with
//! byte omission, and the streaming parser of one address's bytes.

use super::{EncodeError, Grammar, PResult, ParamErrorKind, fail, param_byte};
use crate::command::Xy;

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
        let (r, b) = param_byte(rest, XY_EXPECTED, Grammar::Strict)?;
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

/// What an xy parameter byte can be.
const XY_EXPECTED: &str = "an xy byte (0x20..0x7F)";

/// Parse one xy address in either [`Grammar`]; the flag says the bytes broke the strict grammar
/// and were read by their tags (lenient only). The lenient reading is the terminal's, as
/// xterm's 4014 decoder implements it: a 0x20..0x3F byte is Hi-X once a 0x60..0x7F byte has
/// been seen in this address, else Hi-Y (a repeated one replaces the earlier); a 0x60..0x7F byte
/// after another makes the earlier one the Extra byte and itself the Lo-Y; Lo-X ends the
/// address. On strict-grammar input both readings give the same bytes.
pub fn parse_xy_in(input: &[u8], grammar: Grammar) -> PResult<'_, (XyBytes, bool)> {
    if grammar == Grammar::Strict {
        return parse_xy_bytes(input).map(|(rest, b)| (rest, (b, false)));
    }
    let mut bytes = XyBytes::default();
    let mut seen_low = false;
    let mut out_of_order = false;
    let mut rest = input;
    loop {
        let (r, b) = param_byte(rest, XY_EXPECTED, grammar)?;
        rest = r;
        let v = b & 0x1F;
        match b {
            0x40..=0x5F => {
                bytes.lo_x = v;
                return Ok((rest, (bytes, out_of_order)));
            }
            0x60..=0x7F if seen_low => {
                out_of_order |= bytes.extra.is_some() || bytes.hi_x.is_some();
                bytes.extra = bytes.lo_y;
                bytes.lo_y = Some(v);
            }
            0x60..=0x7F => {
                bytes.lo_y = Some(v);
                seen_low = true;
            }
            _ if seen_low => {
                out_of_order |= bytes.hi_x.replace(v).is_some();
            }
            _ => {
                out_of_order |= bytes.hi_y.replace(v).is_some();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ParamError, ParamErrorKind};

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

    #[test]
    fn lenient_reading_by_tag_agrees_with_strict_and_reads_the_rest() {
        let lenient = |b: &[u8]| parse_xy_in(b, Grammar::Lenient).unwrap().1;
        // strict-grammar input: identical bytes, no flag
        for bytes in [
            &b"\x20\x60\x60\x20\x40"[..],
            b"\x41",
            b"\x61\x21\x41",
            b"\x26\x68\x23\x44",
        ] {
            let (_, strict) = parse_xy_bytes(bytes).unwrap();
            assert_eq!(lenient(bytes), (strict, false), "{bytes:?}");
        }
        // two Hi-Y: the second replaces the first
        let (b, flag) = lenient(b"\x21\x22\x40");
        assert!(flag);
        assert_eq!(XyRegisters::default().apply(b), Xy::new(0, 2 << 7));
        // three low bytes: the last is Lo-Y, the one before it Extra
        let (b, flag) = lenient(b"\x61\x62\x63\x40");
        assert!(flag);
        assert_eq!((b.extra, b.lo_y), (Some(2), Some(3)));
        // a low byte after Hi-X: the earlier Lo-Y becomes Extra, Hi-X stays
        let (b, flag) = lenient(b"\x65\x23\x66\x41");
        assert!(flag);
        assert_eq!(
            (b.extra, b.lo_y, b.hi_x, b.lo_x),
            (Some(5), Some(6), Some(3), 1)
        );
        // stray control bytes are skipped, the end of input is still incomplete
        assert!(!lenient(b"\x20\x07\x60\x08\x40").1);
        assert!(matches!(
            parse_xy_in(b"\x20\x60", Grammar::Lenient),
            Err(nom::Err::Incomplete(_))
        ));
        assert!(matches!(
            parse_xy_in(b"\x20\x1e", Grammar::Lenient),
            Err(nom::Err::Error(ParamError {
                kind: ParamErrorKind::CutShort,
                ..
            }))
        ));
    }
}
