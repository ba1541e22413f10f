//! Colour: the 4115B colour map, its power-up contents and the colour coordinate systems of
//! SET COLOR MODE (`docs/tek4100-protocol.md` §4, open question Q7).
//!
//! The 4115B shows 256 simultaneous colours from 8 bit planes (UO TR-1984-012). Each of the
//! 256 colour-map entries holds an 8-bit-per-channel colour here ("machine RGB", the finest
//! the hardware takes). SET SURFACE COLOR MAP and SET BACKGROUND COLOR send colours in the
//! *current colour coordinate system*, converted by [`ColorCoordinates::to_rgb8`].

use crate::color_mode;
use scene::Rgb8;

/// Number of colour-map entries on the 4115B (8 bit planes, 2⁸).
pub const COLOR_MAP_SIZE: usize = 256;

/// The eight documented power-up colours, indices 0..=7: black, white, red, green, blue, cyan,
/// magenta, yellow (S-PLUS `tek4105` help for the 4105 [C1]; assumed for the 4115B [INF]).
pub const POWER_UP_PRIMARIES: [Rgb8; 8] = [
    Rgb8::new(0, 0, 0),
    Rgb8::new(255, 255, 255),
    Rgb8::new(255, 0, 0),
    Rgb8::new(0, 255, 0),
    Rgb8::new(0, 0, 255),
    Rgb8::new(0, 255, 255),
    Rgb8::new(255, 0, 255),
    Rgb8::new(255, 255, 0),
];

/// Power-up colours 8..=15 [INF, from the 4107/4207 family's 16-colour default map, which no
/// public source in `docs/tek4100-protocol.md` shows]: the six mixed hues between the primaries
/// (Tektronix HLS hues 150, 210, 270, 330, 30, 90 at lightness 50, saturation 100: orange,
/// yellow-green, green-cyan, cyan-blue, blue-magenta, magenta-red), dark grey and light grey.
pub const POWER_UP_MIXED: [Rgb8; 8] = [
    Rgb8::new(255, 128, 0),
    Rgb8::new(128, 255, 0),
    Rgb8::new(0, 255, 128),
    Rgb8::new(0, 128, 255),
    Rgb8::new(128, 0, 255),
    Rgb8::new(255, 0, 128),
    Rgb8::new(85, 85, 85),
    Rgb8::new(170, 170, 170),
];

/// The power-up colour map, decided here and nowhere else: entries 0..=7 are
/// [`POWER_UP_PRIMARIES`], 8..=15 [`POWER_UP_MIXED`], and **our choice for 16..=255** (no source
/// documents them) repeats those sixteen (`i mod 16`), which is what a program written for a
/// 4-plane 4107 sees when its indices are masked to 4 bits. A foreign stream that draws with a
/// high index without loading the map therefore still shows, instead of vanishing into a black
/// default. (gnuplot's `tek410x` draws its border in index 15: light grey.)
pub fn power_up_color_map() -> [Rgb8; COLOR_MAP_SIZE] {
    std::array::from_fn(|i| match i % 16 {
        k @ 0..=7 => POWER_UP_PRIMARIES[k],
        k => POWER_UP_MIXED[k - 8],
    })
}

/// The colour coordinate systems of SET COLOR MODE's first parameter (§4, Q7).
///
/// Only code 1 (RGB) is confirmed by driver bytes [C2]; 2 = CMY, 3 = HLS, 4 = machine RGB are
/// the spec's inference [INF]. The numeric codes are the protocol crate's
/// ([`crate::color_mode`]), so encoder and emulator cannot disagree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColorCoordinates {
    /// Red, green, blue, each 0..=100 percent. Code 1.
    Rgb,
    /// Cyan, magenta, yellow, each 0..=100 percent (subtractive: `R = 100 − C`). Code 2.
    Cmy,
    /// Hue in degrees (0 = blue, 120 = red, 240 = green), lightness and saturation 0..=100.
    /// Code 3; the 4115B's power-up system (UO).
    Hls,
    /// Red, green, blue, each 0..=255 ("machine RGB"; the report's white = [255, 255, 255]).
    /// Code 4.
    MachineRgb,
}

impl ColorCoordinates {
    /// The system a SET COLOR MODE code selects, or `None` for a code no source names.
    pub fn from_code(code: i16) -> Option<Self> {
        match code {
            color_mode::RGB_PERCENT => Some(Self::Rgb),
            color_mode::CMY => Some(Self::Cmy),
            color_mode::HLS => Some(Self::Hls),
            color_mode::MACHINE_RGB => Some(Self::MachineRgb),
            _ => None,
        }
    }

    /// Convert a colour given in this system to 8-bit RGB. Out-of-range components are clamped
    /// to the system's range (hue is taken modulo 360).
    pub fn to_rgb8(self, c1: i16, c2: i16, c3: i16) -> Rgb8 {
        let pct = |v: i16| f64::from(v.clamp(0, 100)) / 100.0;
        match self {
            Self::Rgb => Rgb8::new(
                unit_to_u8(pct(c1)),
                unit_to_u8(pct(c2)),
                unit_to_u8(pct(c3)),
            ),
            Self::Cmy => Rgb8::new(
                unit_to_u8(1.0 - pct(c1)),
                unit_to_u8(1.0 - pct(c2)),
                unit_to_u8(1.0 - pct(c3)),
            ),
            Self::MachineRgb => {
                let b = |v: i16| v.clamp(0, 255) as u8;
                Rgb8::new(b(c1), b(c2), b(c3))
            }
            Self::Hls => {
                let (r, g, b) = tek_hls_to_rgb(f64::from(c1), pct(c2), pct(c3));
                Rgb8::new(unit_to_u8(r), unit_to_u8(g), unit_to_u8(b))
            }
        }
    }
}

/// A fraction 0..=1 to 0..=255, rounded to nearest (so RGB 100 % → 255, 50 % → 128).
fn unit_to_u8(v: f64) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Tektronix HLS → RGB, each 0..=1.
///
/// Tektronix measures hue from blue: 0 = blue, 120 = red, 240 = green (§4; BRL calls
/// (180, 50, 100) yellow). That is the conventional HLS hue (0 = red, Foley & van Dam §17.4)
/// plus 120°, so we subtract 120° and apply the conventional double-hexcone formula:
/// `m2 = L(1+S)` if `L ≤ ½` else `L + S − LS`; `m1 = 2L − m2`; each channel is
/// `value(m1, m2, h + 120°)`, `value(m1, m2, h)`, `value(m1, m2, h − 120°)`.
pub fn tek_hls_to_rgb(tek_hue_degrees: f64, lightness: f64, saturation: f64) -> (f64, f64, f64) {
    let h = (tek_hue_degrees - 120.0).rem_euclid(360.0);
    let (l, s) = (lightness.clamp(0.0, 1.0), saturation.clamp(0.0, 1.0));
    if s == 0.0 {
        return (l, l, l);
    }
    let m2 = if l <= 0.5 {
        l * (1.0 + s)
    } else {
        l + s - l * s
    };
    let m1 = 2.0 * l - m2;
    let value = |hue: f64| {
        let hue = hue.rem_euclid(360.0);
        if hue < 60.0 {
            m1 + (m2 - m1) * hue / 60.0
        } else if hue < 180.0 {
            m2
        } else if hue < 240.0 {
            m1 + (m2 - m1) * (240.0 - hue) / 60.0
        } else {
            m1
        }
    };
    (value(h + 120.0), value(h), value(h - 120.0))
}

/// Luminance used when SET COLOR MODE selects grey display (third parameter 2): the NTSC
/// weights `Y = 0.299 R + 0.587 G + 0.114 B` (the monochrome signal of the period's monitors).
pub fn grey_of(c: Rgb8) -> Rgb8 {
    let y = 0.299 * f64::from(c.r) + 0.587 * f64::from(c.g) + 0.114 * f64::from(c.b);
    Rgb8::grey(y.round().clamp(0.0, 255.0) as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_up_map_starts_with_the_documented_eight_and_repeats() {
        let m = power_up_color_map();
        assert_eq!(m[0], Rgb8::new(0, 0, 0));
        assert_eq!(m[1], Rgb8::new(255, 255, 255));
        assert_eq!(m[2], Rgb8::new(255, 0, 0));
        assert_eq!(m[7], Rgb8::new(255, 255, 0));
        assert_eq!(m[15], Rgb8::grey(170));
        assert_eq!(m[17], m[1]);
        assert_eq!(m[255], m[15]);
    }

    #[test]
    fn mixed_defaults_are_the_stated_hls_hues() {
        let hls = ColorCoordinates::Hls;
        for (k, hue) in [150, 210, 270, 330, 30, 90].into_iter().enumerate() {
            assert_eq!(hls.to_rgb8(hue, 50, 100), POWER_UP_MIXED[k], "hue {hue}");
        }
    }

    #[test]
    fn hls_hue_origin_is_blue() {
        let c = ColorCoordinates::Hls;
        assert_eq!(c.to_rgb8(0, 50, 100), Rgb8::new(0, 0, 255));
        assert_eq!(c.to_rgb8(120, 50, 100), Rgb8::new(255, 0, 0));
        assert_eq!(c.to_rgb8(240, 50, 100), Rgb8::new(0, 255, 0));
        assert_eq!(c.to_rgb8(180, 50, 100), Rgb8::new(255, 255, 0)); // BRL's yellow
        assert_eq!(c.to_rgb8(360, 50, 100), Rgb8::new(0, 0, 255));
        assert_eq!(c.to_rgb8(77, 100, 30), Rgb8::new(255, 255, 255));
        assert_eq!(c.to_rgb8(77, 0, 30), Rgb8::new(0, 0, 0));
        assert_eq!(c.to_rgb8(77, 50, 0), Rgb8::grey(128));
    }

    #[test]
    fn rgb_cmy_machine() {
        assert_eq!(
            ColorCoordinates::Rgb.to_rgb8(100, 50, 0),
            Rgb8::new(255, 128, 0)
        );
        assert_eq!(
            ColorCoordinates::Cmy.to_rgb8(0, 50, 100),
            Rgb8::new(255, 128, 0)
        );
        assert_eq!(
            ColorCoordinates::MachineRgb.to_rgb8(255, 7, 300),
            Rgb8::new(255, 7, 255)
        );
        assert_eq!(
            ColorCoordinates::Rgb.to_rgb8(-5, 120, 100),
            Rgb8::new(0, 255, 255)
        );
    }

    #[test]
    fn codes_round_trip() {
        for code in 1..=4 {
            assert!(ColorCoordinates::from_code(code).is_some());
        }
        assert_eq!(ColorCoordinates::from_code(0), None);
        assert_eq!(ColorCoordinates::from_code(5), None);
    }
}
