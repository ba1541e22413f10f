//! Pixel operations: packed pixel arrays of RASTER WRITE (§2.5), runlength codes of RUNLENGTH
//! WRITE (§2.6), and the pixel-viewport conventions (open questions Q2, Q3, Q5), each decided
//! **here and nowhere else**; the encoder and the emulator both follow these items.
//!
//! # Beam order (Q3) — see [`BEAM_ORDER`]
//! SET PIXEL VIEWPORT is sent as **upper-left corner, then lower-right corner** (RAL's order),
//! both inclusive, in pixel space (origin lower-left, y up). After it the beam stands at the
//! viewport's **upper-left pixel**; RASTER WRITE and RUNLENGTH WRITE paint **left → right**, and
//! on passing the right edge the beam wraps to the **left edge of the next row down**
//! (top → bottom). So an image stored top row first is sent in storage order with no beam
//! repositioning. RAL's comment suggests its terminal started at the base and moved up; ZB
//! repositioned the beam every row, which works under either reading. Our choice matches the
//! screen/image order every producer uses, and an emulator that follows it reproduces our
//! direct PNG render; a stream that also sets the beam explicitly (SET PIXEL BEAM POSITION)
//! is read as coordinates **relative to the viewport's lower-left corner**, as the only source
//! (ZB) does ([`BEAM_POSITION_IS_ABSOLUTE`] is false).

use crate::command::Xy;

/// The beam order after SET PIXEL VIEWPORT, as data (module docs, Q3): start corner and
/// directions. The emulator reads these instead of hard-coding its own.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BeamOrder {
    /// The beam starts at the viewport's top row (largest y) if true, bottom row if false.
    pub starts_at_top: bool,
    /// Pixels within a row go left → right (x increasing) if true.
    pub left_to_right: bool,
    /// After the last pixel of a row the beam moves to the next row *down* (y decreasing) if
    /// true, up if false; it returns to the row's first column.
    pub rows_go_down: bool,
}

/// Our decision on Q3 (module docs): upper-left start, rows left → right, wrapping downwards.
pub const BEAM_ORDER: BeamOrder = BeamOrder {
    starts_at_top: true,
    left_to_right: true,
    rows_go_down: true,
};

/// Q3, second half: SET PIXEL BEAM POSITION is **relative to the pixel viewport** (false here).
/// The one public driver that sends it, ZB (`dev_4107.c`), says so in a comment and sends
/// `(0, row)` after placing viewports that do not start at (0, 0), with the absolute `y +` form
/// commented out; no source reads it as absolute. Our encoder never sends it today, so only
/// foreign streams depend on this; flipping it switches the emulator too.
pub const BEAM_POSITION_IS_ABSOLUTE: bool = false;

/// The surface argument of our BEGIN PIXEL OPERATIONS (Q2): −1, as RAL sends with the same
/// one-surface, eight-plane definition we use (`ESC R D 1 8`). ZB sent 0.
pub const PIXEL_SURFACE: i16 = -1;

/// ALU mode 11 = replace: the only mode both ZB and RAL use (§5, Q2).
pub const ALU_REPLACE: i16 = 11;

/// Bits per pixel our encoder declares in BEGIN PIXEL OPERATIONS: 8, equal to the surface's bit
/// planes (Q2: both sources always set bits-per-pixel = planes; whether the 4115B accepts a
/// smaller value for an 8-plane surface is unknown). It also makes the runlength multiplier
/// 2⁸ regardless of whether the terminal uses bits-per-pixel or planes (Q5).
pub const SCENE_BITS_PER_PIXEL: BitsPerPixel = BitsPerPixel(8);

/// A bits-per-pixel value, 1..=8 (the 4115B has 8 bit planes, §4). Packing is defined for all of
/// them by the continuous 6-bit stream of §2.5 (confirmed for 4 by ZB, inferred for the rest).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BitsPerPixel(u8);

impl BitsPerPixel {
    /// `Some` for 1..=8.
    pub const fn new(bits: u8) -> Option<Self> {
        if bits >= 1 && bits <= 8 {
            Some(Self(bits))
        } else {
            None
        }
    }
    /// From the i16 of BEGIN PIXEL OPERATIONS.
    pub fn from_param(bits: i16) -> Option<Self> {
        u8::try_from(bits).ok().and_then(Self::new)
    }
    /// The number of bits.
    pub const fn get(self) -> u8 {
        self.0
    }
    /// The largest pixel value, `2^bpp − 1`.
    pub const fn max_value(self) -> u8 {
        ((1u16 << self.0) - 1) as u8
    }
}

/// Errors from the pixel helpers.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PixelError {
    /// A packed character outside 0x20..=0x5F (`0x20 + six bits`).
    #[error("packed pixel character {index} is 0x{byte:02X}, expected 0x20..0x5F")]
    BadCharacter {
        /// Position in the character array.
        index: usize,
        /// The byte.
        byte: u8,
    },
    /// The character array is not the `ceil(count·bpp/6)` characters `count` pixels need.
    #[error("{count} pixels at {bpp} bits need {needed} characters, got {got}")]
    WrongLength {
        /// Pixels announced.
        count: usize,
        /// Bits per pixel.
        bpp: u8,
        /// Characters needed.
        needed: usize,
        /// Characters present.
        got: usize,
    },
    /// A pixel count below zero.
    #[error("negative pixel count {0}")]
    NegativeCount(i16),
    /// A run length of 0 or above [`max_run_length`].
    #[error("run length {len} is outside 1..={max} at {bpp} bits per pixel")]
    RunLength {
        /// The length.
        len: u32,
        /// The maximum at this depth.
        max: u16,
        /// Bits per pixel.
        bpp: u8,
    },
    /// A colour index that does not fit the depth.
    #[error("colour {color} does not fit {bpp} bits per pixel")]
    ColorTooWide {
        /// The colour index.
        color: u8,
        /// Bits per pixel.
        bpp: u8,
    },
    /// A negative runlength code.
    #[error("negative runlength code {0}")]
    NegativeCode(i16),
}

/// Characters needed for `count` pixels at `bpp`: `ceil(count·bpp/6)`.
pub const fn packed_len(count: usize, bpp: BitsPerPixel) -> usize {
    (count * bpp.0 as usize).div_ceil(6)
}

/// Pack pixel values for RASTER WRITE (§2.5, ZB): each value's low `bpp` bits, MSB first, into
/// one bit stream, cut into 6-bit groups (the last padded with zero bits on the right), each sent
/// as `0x20 + group`. Bits above `bpp` in a value are ignored.
pub fn pack_pixels(values: &[u8], bpp: BitsPerPixel) -> Vec<u8> {
    let mut out = Vec::with_capacity(packed_len(values.len(), bpp));
    pack_pixels_into(values, bpp, &mut out);
    out
}

/// [`pack_pixels`] appending to `out` (so a caller can reuse one buffer for many writes).
pub fn pack_pixels_into(values: &[u8], bpp: BitsPerPixel, out: &mut Vec<u8>) {
    if bpp.0 == 8 {
        return pack_8bpp(values, out);
    }
    let bits = u32::from(bpp.0);
    let mask = u32::from(bpp.max_value());
    out.reserve(packed_len(values.len(), bpp));
    let mut acc: u32 = 0;
    let mut n: u32 = 0;
    for &v in values {
        acc = acc << bits | (u32::from(v) & mask);
        n += bits;
        while n >= 6 {
            n -= 6;
            out.push(0x20 + ((acc >> n) & 0x3F) as u8);
        }
        acc &= (1 << n) - 1;
    }
    if n > 0 {
        out.push(0x20 + ((acc << (6 - n)) & 0x3F) as u8);
    }
}

/// The 8-bit case of [`pack_pixels_into`] (our streams' depth): 3 pixels → 4 characters at a
/// time.
fn pack_8bpp(values: &[u8], out: &mut Vec<u8>) {
    out.reserve(packed_len(values.len(), BitsPerPixel(8)));
    let mut chunks = values.chunks_exact(3);
    for c in &mut chunks {
        let w = u32::from(c[0]) << 16 | u32::from(c[1]) << 8 | u32::from(c[2]);
        out.extend_from_slice(&[
            0x20 + (w >> 18) as u8,
            0x20 + ((w >> 12) & 0x3F) as u8,
            0x20 + ((w >> 6) & 0x3F) as u8,
            0x20 + (w & 0x3F) as u8,
        ]);
    }
    let rest = chunks.remainder();
    if !rest.is_empty() {
        let w = rest
            .iter()
            .enumerate()
            .fold(0u32, |w, (i, &v)| w | u32::from(v) << (16 - 8 * i));
        let n = packed_len(rest.len(), BitsPerPixel(8));
        for k in 0..n {
            out.push(0x20 + ((w >> (18 - 6 * k)) & 0x3F) as u8);
        }
    }
}

/// Unpack `count` pixels from RASTER WRITE characters (inverse of [`pack_pixels`]). The array
/// must have exactly [`packed_len`] characters, each 0x20..=0x5F; padding bits are ignored.
pub fn unpack_pixels(
    packed: &[u8],
    count: usize,
    bpp: BitsPerPixel,
) -> Result<Vec<u8>, PixelError> {
    let needed = packed_len(count, bpp);
    if packed.len() != needed {
        return Err(PixelError::WrongLength {
            count,
            bpp: bpp.0,
            needed,
            got: packed.len(),
        });
    }
    let bits = u32::from(bpp.0);
    let mut out = Vec::with_capacity(count);
    let mut acc: u32 = 0;
    let mut n: u32 = 0;
    for (index, &byte) in packed.iter().enumerate() {
        if !(0x20..=0x5F).contains(&byte) {
            return Err(PixelError::BadCharacter { index, byte });
        }
        acc = acc << 6 | u32::from(byte - 0x20);
        n += 6;
        while n >= bits && out.len() < count {
            n -= bits;
            out.push(((acc >> n) & ((1 << bits) - 1)) as u8);
        }
        acc &= (1 << n) - 1;
    }
    Ok(out)
}

/// The longest run one code can carry: `32767 / 2^bpp` rounded down, so that
/// `len·2^bpp + colour ≤ 32767` (127 at 8 bpp, 2047 at 4 bpp; §2.6).
pub const fn max_run_length(bpp: BitsPerPixel) -> u16 {
    32767u16 >> bpp.0
}

/// The RUNLENGTH WRITE code of one run: `len · 2^bpp + colour` (§2.6, RAL; Q5: we use
/// bits-per-pixel, which our encoder sets equal to the planes, [`SCENE_BITS_PER_PIXEL`]).
pub fn runlength_code(len: u32, color: u8, bpp: BitsPerPixel) -> Result<i16, PixelError> {
    let max = max_run_length(bpp);
    if len == 0 || len > u32::from(max) {
        return Err(PixelError::RunLength {
            len,
            max,
            bpp: bpp.0,
        });
    }
    if color > bpp.max_value() {
        return Err(PixelError::ColorTooWide { color, bpp: bpp.0 });
    }
    Ok(((len << bpp.0) | u32::from(color)) as i16)
}

/// Split a runlength code into `(run length, colour)`. A length of 0 is returned as is (the
/// terminal's behaviour on it is unknown; the emulator paints nothing).
pub fn split_runlength(code: i16, bpp: BitsPerPixel) -> Result<(u16, u8), PixelError> {
    if code < 0 {
        return Err(PixelError::NegativeCode(code));
    }
    let c = code as u16;
    Ok((c >> bpp.0, (c & u16::from(bpp.max_value())) as u8))
}

/// The maximal runs of equal values in `values`, each split into pieces of at most
/// [`max_run_length`], as `(length, value)`.
pub fn runs(values: &[u8], bpp: BitsPerPixel) -> Vec<(u16, u8)> {
    let max = max_run_length(bpp);
    let mut out = Vec::new();
    let mut i = 0;
    while i < values.len() {
        let v = values[i];
        let mut j = i;
        while j < values.len() && values[j] == v && j - i < usize::from(max) {
            j += 1;
        }
        out.push(((j - i) as u16, v));
        i = j;
    }
    out
}

/// The corners we send in SET PIXEL VIEWPORT for a `width × height` pixel rectangle whose
/// lower-left pixel is `(left, bottom)`: upper-left `(left, bottom + height − 1)` first, then
/// lower-right `(left + width − 1, bottom)` (module docs). `None` for an empty rectangle or one
/// beyond 12-bit coordinates.
pub fn viewport_corners(left: u32, bottom: u32, width: u32, height: u32) -> Option<(Xy, Xy)> {
    if width == 0 || height == 0 {
        return None;
    }
    let right = left.checked_add(width - 1)?;
    let top = bottom.checked_add(height - 1)?;
    let max = u32::from(Xy::MAX);
    if right > max || top > max {
        return None;
    }
    Some((
        Xy::new(left as u16, top as u16),
        Xy::new(right as u16, bottom as u16),
    ))
}

/// The inclusive rectangle `(x_min, y_min, x_max, y_max)` two viewport corners span, in either
/// order (ZB sends lower-left/upper-right, RAL and we upper-left/lower-right).
pub fn viewport_rect(first: Xy, second: Xy) -> (u16, u16, u16, u16) {
    (
        first.x.min(second.x),
        first.y.min(second.y),
        first.x.max(second.x),
        first.y.max(second.y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bpp(n: u8) -> BitsPerPixel {
        BitsPerPixel::new(n).unwrap()
    }

    #[test]
    fn packing_table_from_the_spec() {
        let cases: &[(u8, &[u8], &[u8])] = &[
            (4, &[1, 2, 3], &[0x24, 0x43]),
            (4, &[0, 5, 10, 15, 1], &[0x21, 0x3A, 0x5C, 0x30]),
            (4, &[7, 9], &[0x3E, 0x30]),
            (1, &[1, 0, 1, 1, 0, 0, 1, 1], &[0x4C, 0x50]),
            (8, &[255, 0, 128], &[0x5F, 0x50, 0x22, 0x20]),
        ];
        for &(b, px, chars) in cases {
            assert_eq!(pack_pixels(px, bpp(b)), chars, "{b} bpp {px:?}");
            assert_eq!(unpack_pixels(chars, px.len(), bpp(b)).unwrap(), px);
        }
    }

    #[test]
    fn pixels_per_character_at_every_depth() {
        // §2.5: 1 bpp 6 px/char, 2 bpp 3, 3 bpp 2, 4 bpp 3 per 2, 6 bpp 1, 8 bpp 3 per 4
        for (b, px, chars) in [
            (1, 6, 1),
            (2, 3, 1),
            (3, 2, 1),
            (4, 3, 2),
            (6, 1, 1),
            (8, 3, 4),
        ] {
            assert_eq!(packed_len(px, bpp(b)), chars);
            assert_eq!(pack_pixels(&vec![1; px], bpp(b)).len(), chars);
        }
        for b in 1..=8u8 {
            let d = bpp(b);
            let values: Vec<u8> = (0..97u32)
                .map(|i| ((i * 37 + 11) % 256) as u8 & d.max_value())
                .collect();
            let p = pack_pixels(&values, d);
            assert_eq!(p.len(), packed_len(values.len(), d));
            assert!(p.iter().all(|c| (0x20..=0x5F).contains(c)));
            assert_eq!(
                unpack_pixels(&p, values.len(), d).unwrap(),
                values,
                "{b} bpp"
            );
        }
        assert!(BitsPerPixel::new(0).is_none() && BitsPerPixel::new(9).is_none());
    }

    #[test]
    fn fast_8bpp_packing_equals_the_bit_stream() {
        for n in 0..20usize {
            let v: Vec<u8> = (0..n).map(|i| (i * 97 + 13) as u8).collect();
            // the general bit-stream packer, inlined for 8 bits
            let mut bits = Vec::new();
            for &x in &v {
                bits.extend((0..8).rev().map(|k| (x >> k) & 1));
            }
            while bits.len() % 6 != 0 {
                bits.push(0);
            }
            let want: Vec<u8> = bits
                .chunks(6)
                .map(|g| 0x20 + g.iter().fold(0, |a, &b| a << 1 | b))
                .collect();
            assert_eq!(pack_pixels(&v, bpp(8)), want, "{n}");
        }
    }

    #[test]
    fn unpack_rejects_bad_input() {
        assert_eq!(
            unpack_pixels(&[0x24], 3, bpp(4)),
            Err(PixelError::WrongLength {
                count: 3,
                bpp: 4,
                needed: 2,
                got: 1
            })
        );
        assert_eq!(
            unpack_pixels(&[0x24, 0x60], 3, bpp(4)),
            Err(PixelError::BadCharacter {
                index: 1,
                byte: 0x60
            })
        );
    }

    #[test]
    fn runlength_codes_from_the_spec() {
        assert_eq!(runlength_code(3, 5, bpp(8)), Ok(773));
        assert_eq!(runlength_code(6, 0, bpp(4)), Ok(96));
        assert_eq!(max_run_length(bpp(8)), 127);
        assert_eq!(max_run_length(bpp(4)), 2047);
        assert_eq!(split_runlength(773, bpp(8)), Ok((3, 5)));
        assert_eq!(split_runlength(32767, bpp(8)), Ok((127, 255)));
        assert!(runlength_code(128, 0, bpp(8)).is_err());
        assert!(runlength_code(0, 0, bpp(8)).is_err());
        assert!(runlength_code(1, 16, bpp(4)).is_err());
        assert_eq!(runs(&[9; 300], bpp(8)), [(127, 9), (127, 9), (46, 9)]);
        assert_eq!(runs(&[1, 1, 1, 2, 2, 3], bpp(4)), [(3, 1), (2, 2), (1, 3)]);
    }

    #[test]
    fn viewport_corner_order() {
        let (ul, lr) = viewport_corners(10, 20, 450, 450).unwrap();
        assert_eq!(ul, Xy::new(10, 469));
        assert_eq!(lr, Xy::new(459, 20));
        assert_eq!(viewport_rect(ul, lr), (10, 20, 459, 469));
        assert_eq!(viewport_rect(lr, ul), (10, 20, 459, 469));
        assert!(viewport_corners(0, 0, 0, 5).is_none());
        assert!(viewport_corners(4000, 0, 200, 5).is_none());
    }
}
