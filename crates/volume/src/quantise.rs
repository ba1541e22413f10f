//! The 4115's 256-entry colour map of a tinted (`--color-by`) picture: the RGB display units
//! quantised by median cut, deterministic for a picture, beside the colour bar's and the ink's
//! entries.
//!
//! | indices | colour |
//! |---|---|
//! | 0 | black: the page, and smoke that reflects nothing |
//! | 1 … [`PICTURE_COLORS`] − 1 | the picture's median-cut colours |
//! | [`BAR_FIRST`] … [`BAR_FIRST`] + [`BAR_STEPS`] − 1 | the palette at t = s/([`BAR_STEPS`] − 1): the colour bar, in [`BAR_STEPS`] steps |
//! | 255 | white: lines and text ([`crate::annotate::INK`]) |
//!
//! **Median cut** (Heckbert 1982) over the display units' colours (each channel round(clamp(I,
//! 0, 255)), as the PNG has them), weighted by how many units have each: the box with the
//! longest side (ties: the first made) is cut at the weighted median of that side until there
//! are [`PICTURE_COLORS`] − 1 boxes or every box holds one colour; each box's colour is the
//! weighted mean, rounded. Every display unit then takes the nearest entry of 0 …
//! [`PICTURE_COLORS`] − 1 (squared RGB distance, ties the lower index). A picture of at most
//! [`PICTURE_COLORS`] − 1 distinct colours is exact; otherwise the error is what
//! [`QuantisedPicture::max_error`] reports (13 levels at most on a ramp of 40 000 colours; the
//! viewport PNG keeps the full RGB, only the `.tek` stream and `--screen` show the map).

use std::collections::HashMap;

use scene::palette::Palette;
use scene::{ColorMap, Rgb8};

/// Entries 0 … `PICTURE_COLORS` − 1 are the picture's (0 is black).
pub const PICTURE_COLORS: usize = 224;
/// The first entry of the colour bar.
pub const BAR_FIRST: usize = PICTURE_COLORS;
/// Steps of the colour bar of a tinted picture (entries `BAR_FIRST` … 254).
pub const BAR_STEPS: usize = 255 - BAR_FIRST;

/// The distinct colours of a median-cut box and how many display units have each.
type ColorBox = Vec<([u8; 3], u64)>;

/// A tinted picture as colour indices and its colour map.
#[derive(Debug, Clone, PartialEq)]
pub struct QuantisedPicture {
    /// One index per display unit, row-major.
    pub indices: Vec<u8>,
    /// The 256-entry map of the module docs.
    pub colors: ColorMap,
}

impl QuantisedPicture {
    /// The largest difference of any channel between a display unit's colour and its entry's.
    pub fn max_error(&self, colors: &[[u8; 3]]) -> u8 {
        colors
            .iter()
            .zip(&self.indices)
            .map(|(c, &i)| {
                let e = self.colors.get(i);
                (0..3)
                    .map(|k| c[k].abs_diff([e.r, e.g, e.b][k]))
                    .max()
                    .unwrap_or(0)
            })
            .max()
            .unwrap_or(0)
    }
}

/// The grey level (colour index) a colour bar at level l (0 … 255) is drawn with in a tinted
/// picture: the nearest of the bar's [`BAR_STEPS`] entries.
pub fn bar_index(level: u8) -> u8 {
    let step = (f64::from(level) / 255.0 * (BAR_STEPS - 1) as f64).round() as usize;
    (BAR_FIRST + step) as u8
}

/// One channel level: round(clamp(I, 0, 255)).
pub fn channel_level(i: f64) -> u8 {
    crate::display::grey_level(i)
}

/// Median cut of `colors` (one per display unit) into the map of the module docs, with the bar
/// entries of `palette`.
pub fn quantise(colors: &[[u8; 3]], palette: &Palette) -> QuantisedPicture {
    let mut counts: HashMap<[u8; 3], u64> = HashMap::new();
    for c in colors {
        *counts.entry(*c).or_insert(0) += 1;
    }
    let mut unique: Vec<([u8; 3], u64)> = counts.into_iter().collect();
    unique.sort_unstable();
    let wanted = PICTURE_COLORS - 1;
    // each box with its longest side (length, axis); a box of one colour cannot be cut
    let longest = |items: &[([u8; 3], u64)]| -> (u8, usize) {
        let mut best = (0u8, 0usize);
        for axis in 0..3 {
            let lo = items.iter().map(|(c, _)| c[axis]).min().unwrap_or(0);
            let hi = items.iter().map(|(c, _)| c[axis]).max().unwrap_or(0);
            if hi - lo > best.0 {
                best = (hi - lo, axis);
            }
        }
        best
    };
    let first = longest(&unique);
    let mut boxes: Vec<(ColorBox, (u8, usize))> = vec![(unique, first)];
    while boxes.len() < wanted {
        // the box with the longest side (the first made on ties)
        let mut best: Option<usize> = None;
        for (b, (items, (side, _))) in boxes.iter().enumerate() {
            if items.len() >= 2 && *side > 0 && best.is_none_or(|k| *side > boxes[k].1.0) {
                best = Some(b);
            }
        }
        let Some(b) = best else { break };
        let axis = boxes[b].1.1;
        let mut items = std::mem::take(&mut boxes[b].0);
        items.sort_unstable_by_key(|(c, _)| (c[axis], *c));
        let total: u64 = items.iter().map(|(_, n)| n).sum();
        let mut seen = 0;
        let mut cut = 1;
        for (k, (_, n)) in items.iter().enumerate() {
            seen += n;
            if 2 * seen >= total {
                cut = (k + 1).clamp(1, items.len() - 1);
                break;
            }
        }
        let upper = items.split_off(cut);
        let (lower_side, upper_side) = (longest(&items), longest(&upper));
        boxes[b] = (items, lower_side);
        boxes.push((upper, upper_side));
    }
    let mut entries = vec![Rgb8::new(0, 0, 0)];
    entries.extend(boxes.iter().filter(|b| !b.0.is_empty()).map(|(items, _)| {
        let total: u64 = items.iter().map(|(_, n)| n).sum();
        let mean = |k: usize| {
            let s: u64 = items.iter().map(|(c, n)| u64::from(c[k]) * n).sum();
            ((s as f64 / total as f64).round()) as u8
        };
        Rgb8::new(mean(0), mean(1), mean(2))
    }));
    let picture_entries = entries.len();
    entries.resize(BAR_FIRST, Rgb8::new(0, 0, 0));
    entries.extend((0..BAR_STEPS).map(|s| palette.at(s as f64 / (BAR_STEPS - 1) as f64)));
    entries.push(Rgb8::new(255, 255, 255));
    let mut nearest: HashMap<[u8; 3], u8> = HashMap::new();
    let indices = colors
        .iter()
        .map(|c| {
            *nearest.entry(*c).or_insert_with(|| {
                let mut best = (u32::MAX, 0u8);
                for (i, e) in entries[..picture_entries].iter().enumerate() {
                    let d = [e.r, e.g, e.b]
                        .iter()
                        .zip(c)
                        .map(|(&a, &b)| (i32::from(a) - i32::from(b)).pow(2) as u32)
                        .sum::<u32>();
                    if d < best.0 {
                        best = (d, i as u8);
                    }
                }
                best.1
            })
        })
        .collect();
    QuantisedPicture {
        indices,
        colors: ColorMap::new(entries).unwrap_or_else(|| unreachable!("256 entries fit the map")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn few_colours_are_exact_and_the_map_is_laid_out() {
        let colors: Vec<[u8; 3]> = (0..1000u32)
            .map(|n| [(n % 7 * 30) as u8, (n % 5 * 40) as u8, 9])
            .collect();
        let p = Palette::by_name("viridis").unwrap();
        let q = quantise(&colors, &p);
        assert_eq!(q.max_error(&colors), 0);
        assert_eq!(q.colors.get(0), Rgb8::new(0, 0, 0));
        assert_eq!(q.colors.get(255), Rgb8::new(255, 255, 255));
        assert_eq!(q.colors.get(BAR_FIRST as u8), p.at(0.0));
        assert_eq!(q.colors.get(254), p.at(1.0));
        assert_eq!((bar_index(0), bar_index(255)), (BAR_FIRST as u8, 254));
        assert!(q.indices.iter().all(|&i| usize::from(i) < PICTURE_COLORS));
    }

    #[test]
    fn many_colours_are_cut_deterministically_within_a_few_levels() {
        // a smooth 3-channel ramp of 40 000 distinct colours (measured: 13 levels at most)
        let colors: Vec<[u8; 3]> = (0..200u32)
            .flat_map(|y| (0..200u32).map(move |x| [x as u8, y as u8, ((x + y) / 2) as u8]))
            .collect();
        let p = Palette::by_name("diverging").unwrap();
        let a = quantise(&colors, &p);
        assert_eq!(a, quantise(&colors, &p));
        let e = a.max_error(&colors);
        assert!(e <= 16, "max error {e}");
    }
}
