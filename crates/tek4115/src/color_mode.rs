//! SET COLOR MODE codes and colour-coordinate conversions (§4, open question Q7), kept **here and
//! nowhere else**.
//!
//! `ESC T M` takes three integers: colour coordinates, overlay mode, grey/colour. Only code 1 for
//! the coordinates (RGB, each component 0..100 percent) is confirmed by bytes from real drivers
//! (ZB, RAL, PL all send `TM111`). The 4115B also offers CMY, HLS (its power-up default) and a
//! "machine RGB" 0..255 (UO); their numbers are inferred from the order in which those sources
//! list them and are **not** used by our encoder by default.
//!
//! **Our choice:** the encoder programs colour maps in [`RGB_PERCENT`] (confirmed), converting
//! each 0..255 component with [`percent_from_u8`]. That quantises 256 levels to 101: a grey ramp
//! of 256 levels collapses to 101 distinct greys on a real terminal, and a component read back
//! with [`u8_from_percent`] differs from the original by at most 1 (tested below). The report's
//! own white "[255, 255, 255] Tektronix RGB" suggests machine RGB was used; streams that want
//! the full 256 levels can opt into [`MACHINE_RGB`] (`ColorCoordinates::MachineRgb` in the
//! encoder options), at the risk that code 4 is wrong on a real terminal.

/// Colour coordinates RGB, components 0..100 percent. [C2: ZB, RAL, PL bytes `TM111`]
pub const RGB_PERCENT: i16 = 1;
/// Colour coordinates CMY, 0..100. \[INF\]
pub const CMY: i16 = 2;
/// Colour coordinates HLS: hue degrees (0 = blue, 120 = red, 240 = green), lightness and
/// saturation 0..100. [INF for the code; C1 BRL for the hue origin]
pub const HLS: i16 = 3;
/// "Machine RGB", components 0..255. [INF: UO lists the mode, no source shows its number]
pub const MACHINE_RGB: i16 = 4;

/// Second SET COLOR MODE parameter: opaque colour overlay. [C1: ZB comment; bytes C2]
pub const OVERLAY_OPAQUE: i16 = 1;
/// Third SET COLOR MODE parameter: 1 = colour (2 = grey). [C1: ZB comment; bytes C2]
pub const COLOR_NOT_GREY: i16 = 1;

/// A 0..255 component as RGB percent: `round(100·v/255)`.
pub fn percent_from_u8(v: u8) -> i16 {
    ((u32::from(v) * 100 * 2 + 255) / (255 * 2)) as i16
}

/// A 0..100 percent component as 0..255: `round(255·p/100)`, clamped.
pub fn u8_from_percent(p: i16) -> u8 {
    let p = u32::from(p.clamp(0, 100) as u16);
    ((p * 255 * 2 + 100) / 200) as u8
}

/// A colour's three components in the given SET COLOR MODE coordinates, from 0..255 RGB.
/// `None` for coordinate systems the encoder does not write (CMY, HLS).
pub fn components(coordinates: i16, rgb: scene::Rgb8) -> Option<(i16, i16, i16)> {
    match coordinates {
        RGB_PERCENT => Some((
            percent_from_u8(rgb.r),
            percent_from_u8(rgb.g),
            percent_from_u8(rgb.b),
        )),
        MACHINE_RGB => Some((i16::from(rgb.r), i16::from(rgb.g), i16::from(rgb.b))),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_round_trip_error_is_at_most_one_level() {
        let mut distinct = std::collections::BTreeSet::new();
        for v in 0..=255u8 {
            let p = percent_from_u8(v);
            assert!((0..=100).contains(&p));
            distinct.insert(p);
            let back = u8_from_percent(p);
            assert!(
                (i16::from(back) - i16::from(v)).abs() <= 1,
                "{v} -> {p} -> {back}"
            );
        }
        assert_eq!(distinct.len(), 101);
        assert_eq!(percent_from_u8(255), 100);
        assert_eq!(percent_from_u8(128), 50);
        assert_eq!(u8_from_percent(50), 128);
        for p in 0..=100 {
            assert_eq!(percent_from_u8(u8_from_percent(p)), p);
        }
    }
}
