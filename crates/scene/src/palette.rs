//! Colour palettes for maps of a scalar (report §2.3: "red for high pressure, blue for low"),
//! kept as data with their source, and the rule for the neutral "no data" colour.
//!
//! A [`Palette`] is a list of colour stops at positions `t ∈ [0, 1]` (0 = low, 1 = high),
//! interpolated linearly per sRGB channel between stops. [`Palette::sample`] picks the colours of
//! `K` classified levels: level `k` takes the colour at `t = k/(K−1)` (both ends of the palette
//! are used; `K = 1` takes the middle).
//!
//! | name | stops | source |
//! |---|---|---|
//! | `diverging` | 9 | ColorBrewer 2.0 "RdBu", 9 classes (Brewer, Harrower & The Pennsylvania State University, Apache-2.0), reversed so blue is low and red high |
//! | `viridis` | 17 | matplotlib's viridis (van der Walt & Smith 2015, CC0), entries 0, 16, …, 240, 255 of the published 256-entry table `_viridis_data` in `lib/matplotlib/_cm_listed.py`, ×255 rounded |
//! | `grey` | 2 | a linear sRGB ramp from grey 38 (15 %) to white; it stops short of black so black iso-lines, axes and text stay visible on the lowest level |

use crate::Rgb8;

/// One palette: named colour stops, low to high.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Palette {
    /// The name used on the command line (`--palette NAME`).
    pub name: &'static str,
    /// `(t, colour)` stops, `t` strictly increasing from 0 to 1.
    pub stops: &'static [(f64, Rgb8)],
    /// Where the stops come from.
    pub source: &'static str,
}

const fn hex(v: u32) -> Rgb8 {
    Rgb8::new((v >> 16) as u8, (v >> 8) as u8, v as u8)
}

/// ColorBrewer RdBu (9 classes) reversed: blue (low) → near-white → red (high).
pub const DIVERGING: Palette = Palette {
    name: "diverging",
    stops: &[
        (0.0 / 8.0, hex(0x2166ac)),
        (1.0 / 8.0, hex(0x4393c3)),
        (2.0 / 8.0, hex(0x92c5de)),
        (3.0 / 8.0, hex(0xd1e5f0)),
        (4.0 / 8.0, hex(0xf7f7f7)),
        (5.0 / 8.0, hex(0xfddbc7)),
        (6.0 / 8.0, hex(0xf4a582)),
        (7.0 / 8.0, hex(0xd6604d)),
        (1.0, hex(0xb2182b)),
    ],
    source: "ColorBrewer 2.0 RdBu, 9 classes, reversed (C. Brewer, M. Harrower, Penn State; Apache-2.0)",
};

/// matplotlib's viridis at every 16th entry of its 256-entry table (and the last one).
pub const VIRIDIS: Palette = Palette {
    name: "viridis",
    stops: &[
        (0.0 / 255.0, Rgb8::new(68, 1, 84)),
        (16.0 / 255.0, Rgb8::new(72, 24, 106)),
        (32.0 / 255.0, Rgb8::new(71, 45, 123)),
        (48.0 / 255.0, Rgb8::new(66, 64, 134)),
        (64.0 / 255.0, Rgb8::new(59, 82, 139)),
        (80.0 / 255.0, Rgb8::new(51, 99, 141)),
        (96.0 / 255.0, Rgb8::new(44, 114, 142)),
        (112.0 / 255.0, Rgb8::new(38, 130, 142)),
        (128.0 / 255.0, Rgb8::new(33, 145, 140)),
        (144.0 / 255.0, Rgb8::new(31, 160, 136)),
        (160.0 / 255.0, Rgb8::new(40, 174, 128)),
        (176.0 / 255.0, Rgb8::new(63, 188, 115)),
        (192.0 / 255.0, Rgb8::new(94, 201, 98)),
        (208.0 / 255.0, Rgb8::new(132, 212, 75)),
        (224.0 / 255.0, Rgb8::new(173, 220, 48)),
        (240.0 / 255.0, Rgb8::new(216, 226, 25)),
        (1.0, Rgb8::new(253, 231, 37)),
    ],
    source: "matplotlib viridis (S. van der Walt, N. Smith 2015; CC0), _cm_listed.py entries 0,16,...,240,255",
};

/// A linear grey ramp from 15 % grey to white.
pub const GREY: Palette = Palette {
    name: "grey",
    stops: &[(0.0, Rgb8::grey(38)), (1.0, Rgb8::grey(255))],
    source: "linear sRGB ramp, grey 38 to 255",
};

/// Every palette, in the order `--help` lists them.
pub const PALETTES: [Palette; 3] = [DIVERGING, VIRIDIS, GREY];

impl Palette {
    /// The palette called `name` (case-insensitive), or `None`.
    pub fn by_name(name: &str) -> Option<Self> {
        PALETTES
            .iter()
            .copied()
            .find(|p| p.name.eq_ignore_ascii_case(name))
    }

    /// The comma-separated names of [`PALETTES`], for error messages.
    pub fn names() -> String {
        PALETTES.map(|p| p.name).join(", ")
    }

    /// The colour at `t` (clamped to `[0, 1]`; NaN counts as 0): linear per channel between
    /// the two stops around `t`, rounded to the nearest integer.
    pub fn at(&self, t: f64) -> Rgb8 {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let Some(&(_, first)) = self.stops.first() else {
            return Rgb8::default();
        };
        let mut prev = (0.0, first);
        for &(s, c) in self.stops {
            if t <= s {
                let span = s - prev.0;
                let f = if span > 0.0 { (t - prev.0) / span } else { 1.0 };
                let mix =
                    |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
                return Rgb8::new(mix(prev.1.r, c.r), mix(prev.1.g, c.g), mix(prev.1.b, c.b));
            }
            prev = (s, c);
        }
        prev.1
    }

    /// The colours of `k` levels, low to high: level `i` is [`Palette::at`]`(i/(k−1))`
    /// (`k = 1`: the middle colour; `k = 0`: none).
    pub fn sample(&self, k: usize) -> Vec<Rgb8> {
        match k {
            0 => Vec::new(),
            1 => vec![self.at(0.5)],
            _ => (0..k).map(|i| self.at(i as f64 / (k - 1) as f64)).collect(),
        }
    }
}

/// Candidates for the "no data" colour, in order of preference: neutral greys first (a reader
/// takes grey for "nothing here"), then magenta, which no palette here contains.
pub const NO_DATA_CANDIDATES: [Rgb8; 5] = [
    Rgb8::grey(128),
    Rgb8::grey(96),
    Rgb8::grey(176),
    Rgb8::new(255, 0, 255),
    Rgb8::new(0, 0, 0),
];

/// The smallest Chebyshev distance (largest per-channel difference, 0..255) a no-data colour
/// keeps from every level colour: 24 levels of 255, about 9 % — well above the 4115's RGB 0–100
/// quantisation (one step is 2.55 levels), so the two never become equal on the terminal, and
/// clearly visible by eye.
pub const NO_DATA_MIN_DISTANCE: u8 = 24;

/// The "no data" colour for a map whose level (and other fixed) colours are `used`: the first
/// of [`NO_DATA_CANDIDATES`] at least [`NO_DATA_MIN_DISTANCE`] away (largest per-channel
/// difference) from every colour in `used`; if none is, the candidate farthest from its nearest
/// used colour. It is therefore never equal to any colour in `used` unless `used` holds all
/// candidates.
pub fn no_data_colour(used: &[Rgb8]) -> Rgb8 {
    let nearest = |c: Rgb8| {
        used.iter()
            .map(|u| {
                u.r.abs_diff(c.r)
                    .max(u.g.abs_diff(c.g))
                    .max(u.b.abs_diff(c.b))
            })
            .min()
            .unwrap_or(u8::MAX)
    };
    NO_DATA_CANDIDATES
        .iter()
        .copied()
        .find(|&c| nearest(c) >= NO_DATA_MIN_DISTANCE)
        .unwrap_or_else(|| {
            NO_DATA_CANDIDATES
                .iter()
                .copied()
                .max_by_key(|&c| nearest(c))
                .unwrap_or_default()
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stops_increase_from_zero_to_one() {
        for p in PALETTES {
            assert_eq!(p.stops.first().map(|s| s.0), Some(0.0), "{}", p.name);
            assert_eq!(p.stops.last().map(|s| s.0), Some(1.0), "{}", p.name);
            assert!(p.stops.windows(2).all(|w| w[0].0 < w[1].0), "{}", p.name);
        }
    }

    #[test]
    fn diverging_is_blue_low_white_middle_red_high() {
        let c = DIVERGING.sample(3);
        assert!(c[0].b > c[0].r, "low end is blue: {:?}", c[0]);
        assert!(c[2].r > c[2].b, "high end is red: {:?}", c[2]);
        assert_eq!(c[1], Rgb8::grey(247));
    }

    #[test]
    fn sampling_hits_the_published_entries() {
        assert_eq!(VIRIDIS.at(0.0), Rgb8::new(68, 1, 84));
        assert_eq!(VIRIDIS.at(128.0 / 255.0), Rgb8::new(33, 145, 140));
        assert_eq!(VIRIDIS.at(1.0), Rgb8::new(253, 231, 37));
        assert_eq!(GREY.sample(2), vec![Rgb8::grey(38), Rgb8::grey(255)]);
        assert_eq!(GREY.at(f64::NAN), Rgb8::grey(38));
        assert_eq!(DIVERGING.sample(1), vec![Rgb8::grey(247)]);
        assert!(DIVERGING.sample(0).is_empty());
    }

    #[test]
    fn names_resolve_case_insensitively() {
        assert_eq!(Palette::by_name("Viridis"), Some(VIRIDIS));
        assert_eq!(Palette::by_name("rainbow"), None);
        assert_eq!(Palette::names(), "diverging, viridis, grey");
    }

    #[test]
    fn no_data_is_distinct_from_every_level_of_every_palette() {
        for p in PALETTES {
            for k in [1, 2, 16, 64, 253] {
                let mut used = p.sample(k);
                used.extend([Rgb8::grey(255), Rgb8::grey(0)]);
                let nd = no_data_colour(&used);
                assert!(!used.contains(&nd), "{} k={k}: {nd:?}", p.name);
            }
        }
        // the grey palette pushes no-data off the greys
        let nd = no_data_colour(&GREY.sample(253));
        assert_eq!(nd, Rgb8::new(255, 0, 255));
    }
}
