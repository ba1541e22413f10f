//! Pixel operations: BEGIN PIXEL OPERATIONS, SET PIXEL VIEWPORT, SET PIXEL BEAM POSITION,
//! RASTER WRITE and RUNLENGTH WRITE (`docs/tek4100-protocol.md` §2.5, §2.6, §5, Q2–Q5).
//!
//! ## Conventions (the one place they are decided; see also `docs/emulator.md`)
//! - **Viewport**: SET PIXEL VIEWPORT's two corners may arrive in either order (ZB sends
//!   lower-left/upper-right, RAL upper-left/lower-right); they are normalised to the inclusive
//!   rectangle `left..=right × bottom..=top`, clipped to the screen.
//! - **Beam start**: after SET PIXEL VIEWPORT the beam is at the viewport's **upper-left**
//!   pixel `(left, top)`.
//! - **Painting order**: each pixel is written at the beam, then the beam moves one pixel right;
//!   past `right` it wraps to `left` of the next row **down**; below `bottom` it wraps to `top`.
//!   This is what RAL's "no beam repositioning between rows" RUNLENGTH images need, and it makes
//!   a top-row-first [`scene::IndexedRaster`] come out the right way up.
//! - **SET PIXEL BEAM POSITION** follows the protocol crate's decision (`pixel.rs`,
//!   `BEAM_POSITION_IS_ABSOLUTE` = false): an offset from the viewport's **lower-left** pixel,
//!   clamped into the viewport. The evidence: ZB's 4107 driver sends `(0, row)` after a
//!   viewport at an arbitrary `(x, y)`, commenting "Coords here are relative to the pixel
//!   viewport", with an absolute `y +` commented out. [`BEAM_POSITION_RELATIVE_TO_VIEWPORT`]
//!   mirrors the protocol crate's constant.
//! - **Bits per pixel** (BEGIN PIXEL OPERATIONS' third parameter) applies to both RASTER WRITE
//!   unpacking and the RUNLENGTH multiplier `2^bpp` (Q5, as RAL sends it). Values 1..=8.
//! - **ALU mode**: only 11 (replace) is sourced (ZB "overwrite", RAL); any other mode is
//!   reported as unmodelled and painted as replace.

use super::framebuffer::{Framebuffer, HEIGHT, WIDTH};
use crate::pixel::BEAM_ORDER;

/// Whether SET PIXEL BEAM POSITION addresses are offsets from the viewport's lower-left pixel
/// (ZB's reading, the protocol crate's decision) instead of absolute pixels; see the module docs.
pub const BEAM_POSITION_RELATIVE_TO_VIEWPORT: bool = !crate::pixel::BEAM_POSITION_IS_ABSOLUTE;

/// The one ALU mode sources give: 11 = replace the pixel's planes with the new value.
pub const ALU_REPLACE: i16 = crate::pixel::ALU_REPLACE;

/// Largest bits-per-pixel value: the 4115B's 8 bit planes.
pub const MAX_BITS_PER_PIXEL: u32 = 8;

/// An inclusive pixel rectangle, lower-left origin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PixelViewport {
    /// Leftmost column.
    pub left: i64,
    /// Bottom row.
    pub bottom: i64,
    /// Rightmost column (inclusive).
    pub right: i64,
    /// Top row (inclusive).
    pub top: i64,
}

impl PixelViewport {
    /// The whole screen, the power-up viewport [INF].
    pub const FULL_SCREEN: Self = Self {
        left: 0,
        bottom: 0,
        right: WIDTH - 1,
        top: HEIGHT - 1,
    };

    /// The inclusive rectangle spanned by two opposite corners sent in any order, clipped to the
    /// screen.
    pub fn from_corners(a: (i64, i64), b: (i64, i64)) -> Self {
        let clip_x = |v: i64| v.clamp(0, WIDTH - 1);
        let clip_y = |v: i64| v.clamp(0, HEIGHT - 1);
        Self {
            left: clip_x(a.0.min(b.0)),
            right: clip_x(a.0.max(b.0)),
            bottom: clip_y(a.1.min(b.1)),
            top: clip_y(a.1.max(b.1)),
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> i64 {
        self.right - self.left + 1
    }

    /// Height in pixels.
    pub fn height(&self) -> i64 {
        self.top - self.bottom + 1
    }
}

/// The pixel-operation state: viewport, beam, bits per pixel, ALU mode, surface.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PixelOps {
    /// Current viewport.
    pub viewport: PixelViewport,
    /// Beam column (absolute screen pixel).
    pub beam_x: i64,
    /// Beam row (absolute screen pixel, from the bottom).
    pub beam_y: i64,
    /// Bits per pixel of RASTER WRITE data and of the RUNLENGTH multiplier.
    pub bits_per_pixel: u32,
    /// ALU mode as sent.
    pub alu_mode: i16,
    /// Surface as sent (0 and −1 both mean "all planes" in ZB/RAL usage).
    pub surface: i16,
}

impl Default for PixelOps {
    fn default() -> Self {
        Self::new()
    }
}

impl PixelOps {
    /// Power-up state [INF]: full-screen viewport, beam at its upper-left, 8 bits per pixel
    /// (all planes), replace.
    pub fn new() -> Self {
        Self {
            viewport: PixelViewport::FULL_SCREEN,
            beam_x: 0,
            beam_y: HEIGHT - 1,
            bits_per_pixel: MAX_BITS_PER_PIXEL,
            alu_mode: ALU_REPLACE,
            surface: 0,
        }
    }

    /// SET PIXEL VIEWPORT: normalise the corners and put the beam at the start corner of
    /// [`crate::pixel::BEAM_ORDER`] (the upper-left pixel).
    pub fn set_viewport(&mut self, a: (i64, i64), b: (i64, i64)) {
        self.viewport = PixelViewport::from_corners(a, b);
        self.beam_x = self.row_start();
        self.beam_y = self.first_row();
    }

    /// SET PIXEL BEAM POSITION (see [`BEAM_POSITION_RELATIVE_TO_VIEWPORT`]), clamped into the
    /// viewport.
    pub fn set_beam(&mut self, x: i64, y: i64) {
        let v = self.viewport;
        let (ax, ay) = if BEAM_POSITION_RELATIVE_TO_VIEWPORT {
            (v.left + x, v.bottom + y)
        } else {
            (x, y)
        };
        self.beam_x = ax.clamp(v.left, v.right);
        self.beam_y = ay.clamp(v.bottom, v.top);
    }

    /// The column where every row starts: left, or right for a right-to-left beam order.
    fn row_start(&self) -> i64 {
        if BEAM_ORDER.left_to_right {
            self.viewport.left
        } else {
            self.viewport.right
        }
    }

    /// The row the beam starts on after SET PIXEL VIEWPORT and returns to after the last one.
    fn first_row(&self) -> i64 {
        if BEAM_ORDER.starts_at_top {
            self.viewport.top
        } else {
            self.viewport.bottom
        }
    }

    /// Pixels left in the beam's row, the beam's pixel included.
    fn room(&self) -> i64 {
        if BEAM_ORDER.left_to_right {
            self.viewport.right - self.beam_x + 1
        } else {
            self.beam_x - self.viewport.left + 1
        }
    }

    /// Move the beam `n` pixels along its row (`n` ≤ [`Self::room`]); past the row's end it
    /// returns to the row start of the next row, and after the last row to the first.
    fn advance(&mut self, n: i64) {
        let v = self.viewport;
        self.beam_x += if BEAM_ORDER.left_to_right { n } else { -n };
        if self.beam_x > v.right || self.beam_x < v.left {
            self.beam_x = self.row_start();
            self.beam_y += if BEAM_ORDER.rows_go_down { -1 } else { 1 };
            if self.beam_y < v.bottom || self.beam_y > v.top {
                self.beam_y = self.first_row();
            }
        }
    }

    /// The leftmost column of the next `n` pixels at the beam (they lie in one row).
    fn span_left(&self, n: i64) -> i64 {
        if BEAM_ORDER.left_to_right {
            self.beam_x
        } else {
            self.beam_x - n + 1
        }
    }

    /// Paint `count` pixels of `index` at the beam, advancing and wrapping it.
    ///
    /// Each stretch up to the end of the beam's row is painted as one slice fill.
    pub fn paint_run(&mut self, fb: &mut Framebuffer, index: u8, mut count: u64) {
        while count > 0 {
            let n = (self.room() as u64).min(count) as i64;
            let x0 = self.span_left(n);
            fb.fill_span(x0, x0 + n - 1, self.beam_y, index);
            count -= n as u64;
            self.advance(n);
        }
    }

    /// Paint `values` at the beam in order, advancing and wrapping it (one slice copy per
    /// stretch up to the end of the beam's row).
    pub fn paint_values(&mut self, fb: &mut Framebuffer, mut values: &[u8]) {
        while !values.is_empty() {
            let room = self.room() as usize;
            let (now, rest) = values.split_at(room.min(values.len()));
            let n = now.len() as i64;
            if BEAM_ORDER.left_to_right {
                fb.write_span(self.beam_x, self.beam_y, now);
            } else {
                let reversed: Vec<u8> = now.iter().rev().copied().collect();
                fb.write_span(self.span_left(n), self.beam_y, &reversed);
            }
            values = rest;
            self.advance(n);
        }
    }

    /// Paint one pixel at the beam and advance it.
    #[inline]
    pub fn paint(&mut self, fb: &mut Framebuffer, index: u8) {
        fb.put(self.beam_x, self.beam_y, index);
        self.advance(1);
    }
}

/// What went wrong unpacking pixel data (reported, never fatal unless strict).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PixelDataIssue {
    /// The character array holds fewer bits than `pixel_count × bpp`; `available` pixels were
    /// painted.
    ShortData {
        /// Pixels announced.
        announced: usize,
        /// Pixels the characters actually hold.
        available: usize,
    },
    /// A packed character outside `0x20..=0x5F` (its low six bits were used).
    BadCharacter {
        /// Position in the character array.
        position: usize,
        /// The byte.
        byte: u8,
    },
    /// A negative pixel count.
    NegativeCount(i16),
}

/// Lenient RASTER WRITE unpacking, used when the exact [`crate::pixel::unpack_pixels`] rejects
/// the data (so a short or damaged array still paints what it holds, and the problem is
/// reported). Unpack RASTER WRITE characters (§2.5): each char carries six bits (`char − 0x20`), the bits
/// form one MSB-first stream, cut into `bpp`-bit pixel values. Returns at most `pixel_count`
/// values and the first issue found.
pub fn unpack_raster(
    packed: &[u8],
    bits_per_pixel: u32,
    pixel_count: usize,
) -> (Vec<u8>, Option<PixelDataIssue>) {
    let bpp = bits_per_pixel.clamp(1, MAX_BITS_PER_PIXEL);
    let mut issue = None;
    let mut out = Vec::with_capacity(pixel_count);
    let mut acc: u32 = 0;
    let mut nbits: u32 = 0;
    let mask = (1u32 << bpp) - 1;
    for (position, &byte) in packed.iter().enumerate() {
        if out.len() == pixel_count {
            break;
        }
        if !(0x20..=0x5F).contains(&byte) && issue.is_none() {
            issue = Some(PixelDataIssue::BadCharacter { position, byte });
        }
        acc = (acc << 6) | u32::from(byte.wrapping_sub(0x20) & 0x3F);
        nbits += 6;
        while nbits >= bpp && out.len() < pixel_count {
            nbits -= bpp;
            out.push(((acc >> nbits) & mask) as u8);
        }
        acc &= (1u32 << nbits) - 1;
    }
    if out.len() < pixel_count && issue.is_none() {
        issue = Some(PixelDataIssue::ShortData {
            announced: pixel_count,
            available: out.len(),
        });
    }
    (out, issue)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where the `k`-th pixel after SET PIXEL VIEWPORT lands by [`BEAM_ORDER`] alone (a walker
    /// written from the three flags, independent of `PixelOps`).
    fn by_beam_order(v: PixelViewport, k: i64) -> (i64, i64) {
        let (w, h) = (v.width(), v.height());
        let (col, row) = (k % w, (k / w) % h);
        let x = if BEAM_ORDER.left_to_right {
            v.left + col
        } else {
            v.right - col
        };
        let first = if BEAM_ORDER.starts_at_top {
            v.top
        } else {
            v.bottom
        };
        let y = if BEAM_ORDER.rows_go_down {
            first - row
        } else {
            first + row
        };
        (x, y)
    }

    #[test]
    fn beam_order_is_the_protocol_crates() {
        // paint(), paint_run() and paint_values() put pixel k where BEAM_ORDER says, through a
        // wrap at the row end and a wrap from the last row back to the first
        let v = PixelViewport::from_corners((20, 30), (23, 32));
        let n = 2 * v.width() * v.height() - 5;
        for how in ["paint", "paint_run", "paint_values"] {
            let mut ops = PixelOps::new();
            ops.set_viewport((20, 30), (23, 32));
            let mut fb = Framebuffer::new();
            let value = |k: i64| (k % 200 + 1) as u8;
            match how {
                "paint" => (0..n).for_each(|k| ops.paint(&mut fb, value(k))),
                "paint_run" => (0..n).for_each(|k| ops.paint_run(&mut fb, value(k), 1)),
                _ => ops.paint_values(&mut fb, &(0..n).map(value).collect::<Vec<_>>()),
            }
            let mut want = Framebuffer::new();
            for k in 0..n {
                let (x, y) = by_beam_order(v, k);
                want.put(x, y, value(k));
            }
            assert_eq!(fb, want, "{how}");
            assert_eq!((ops.beam_x, ops.beam_y), by_beam_order(v, n), "{how}: beam");
        }
    }

    #[test]
    fn lenient_unpack_agrees_with_the_exact_one() {
        use crate::pixel::{BitsPerPixel, pack_pixels, unpack_pixels};
        for bpp in 1..=8u8 {
            let d = BitsPerPixel::new(bpp).unwrap();
            let values: Vec<u8> = (0..61u32)
                .map(|i| (i * 29 % 256) as u8 & d.max_value())
                .collect();
            let packed = pack_pixels(&values, d);
            let exact = unpack_pixels(&packed, values.len(), d).unwrap();
            let (lenient, issue) = unpack_raster(&packed, u32::from(bpp), values.len());
            assert_eq!(exact, lenient);
            assert_eq!(issue, None);
        }
    }

    #[test]
    fn unpack_matches_the_spec_table() {
        assert_eq!(unpack_raster(&[0x24, 0x43], 4, 3).0, vec![1, 2, 3]);
        assert_eq!(
            unpack_raster(&[0x21, 0x3A, 0x5C, 0x30], 4, 5).0,
            vec![0, 5, 10, 15, 1]
        );
        assert_eq!(unpack_raster(&[0x3E, 0x30], 4, 2).0, vec![7, 9]);
        assert_eq!(
            unpack_raster(&[0x4C, 0x50], 1, 8).0,
            vec![1, 0, 1, 1, 0, 0, 1, 1]
        );
        assert_eq!(
            unpack_raster(&[0x5F, 0x50, 0x22, 0x20], 8, 3).0,
            vec![255, 0, 128]
        );
    }

    #[test]
    fn unpack_reports_short_and_bad_data() {
        let (v, issue) = unpack_raster(&[0x24], 4, 3);
        assert_eq!(v, vec![1]);
        assert_eq!(
            issue,
            Some(PixelDataIssue::ShortData {
                announced: 3,
                available: 1
            })
        );
        let (_, issue) = unpack_raster(&[0x24, 0x7F], 4, 3);
        assert_eq!(
            issue,
            Some(PixelDataIssue::BadCharacter {
                position: 1,
                byte: 0x7F
            })
        );
    }

    #[test]
    fn viewport_normalises_and_beam_wraps_down() {
        let mut ops = PixelOps::new();
        ops.set_viewport((12, 10), (10, 11)); // upper-right / lower-left in odd order
        assert_eq!(
            ops.viewport,
            PixelViewport {
                left: 10,
                bottom: 10,
                right: 12,
                top: 11
            }
        );
        assert_eq!((ops.beam_x, ops.beam_y), (10, 11));
        let mut fb = Framebuffer::new();
        for i in 1..=7 {
            ops.paint(&mut fb, i);
        }
        assert_eq!(fb.get(10, 11), Some(7)); // 7th pixel wrapped back to the top-left
        assert_eq!(fb.get(12, 11), Some(3));
        assert_eq!(fb.get(10, 10), Some(4));
        assert_eq!(fb.get(12, 10), Some(6));
        // viewport-relative (ZB's reading): (1, 0) is one right of the lower-left pixel
        ops.set_beam(1, 0);
        assert_eq!((ops.beam_x, ops.beam_y), (11, 10));
        ops.set_beam(100, 100);
        assert_eq!((ops.beam_x, ops.beam_y), (12, 11));
        ops.set_beam(0, 1);
        assert_eq!((ops.beam_x, ops.beam_y), (10, 11));
    }

    #[test]
    fn paint_run_equals_repeated_paint() {
        let mut a = PixelOps::new();
        let mut b = PixelOps::new();
        a.set_viewport((3, 3), (9, 6));
        b.set_viewport((3, 3), (9, 6));
        let (mut fa, mut fb) = (Framebuffer::new(), Framebuffer::new());
        for (i, n) in [(1u8, 5u64), (2, 11), (3, 40), (4, 1)] {
            a.paint_run(&mut fa, i, n);
            for _ in 0..n {
                b.paint(&mut fb, i);
            }
        }
        assert_eq!(fa, fb);
        assert_eq!((a.beam_x, a.beam_y), (b.beam_x, b.beam_y));
        // and painting a list of values equals painting them one by one
        let values: Vec<u8> = (0..100u8).collect();
        a.paint_values(&mut fa, &values);
        for &v in &values {
            b.paint(&mut fb, v);
        }
        assert_eq!(fa, fb);
        assert_eq!((a.beam_x, a.beam_y), (b.beam_x, b.beam_y));
    }
}
