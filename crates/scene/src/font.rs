//! The stroke font for text labels: our own single-stroke ("simplex") vector glyphs for
//! printable ASCII 0x20..=0x7E, shared by the `tek4115` emulator (GRAPHIC TEXT) and the direct
//! render ([`crate::Scene::render_indices`]), so both draw exactly the same pixels.
//!
//! Glyph coordinates live on a small grid: x from 0 (left of the character box) to
//! [`GLYPH_WIDTH`] = 4 (right), y from 0 (baseline) to [`GLYPH_HEIGHT`] = 6 (cap height),
//! lowercase x-height 4, descenders to −2, brackets to ±½ outside. SET GRAPHTEXT SIZE's width
//! and height scale the box (`docs/emulator.md`). Each glyph is a list of strokes, each stroke a
//! polyline; the table below spells a glyph as `"x,y x,y …; x,y …"` (strokes separated by `;`).
//! Fractions are allowed (dots are half-unit strokes).

use std::sync::OnceLock;

/// Width of the glyph grid (left edge 0, right edge 4).
pub const GLYPH_WIDTH: f64 = 4.0;
/// Cap height of the glyph grid (baseline 0).
pub const GLYPH_HEIGHT: f64 = 6.0;

/// One glyph: strokes, each a polyline of grid points.
pub type Glyph = Vec<Vec<(f64, f64)>>;

/// The glyph table, index `c − 0x20` for printable ASCII `c`.
const GLYPH_SOURCE: [&str; 95] = [
    "",                                                                     // ' '
    "2,6 2,2; 2,0 2,0.5",                                                   // !
    "1,6 1,4.5; 3,6 3,4.5",                                                 // "
    "1,0 1,6; 3,0 3,6; 0,2 4,2; 0,4 4,4",                                   // #
    "4,4.5 3,5 1,5 0,4.5 0,3.5 1,3 3,3 4,2.5 4,1.5 3,1 1,1 0,1.5; 2,6 2,0", // $
    "0,6 1,6 1,5 0,5 0,6; 4,6 0,0; 3,1 4,1 4,0 3,0 3,1",                    // %
    "4,0 1,4 1,5 2,6 3,5 3,4 0,2 0,1 1,0 2,0 4,2",                          // &
    "2,6 2,4.5",                                                            // '
    "3,6.5 2,5 1.5,3 2,1 3,-0.5",                                           // (
    "1,6.5 2,5 2.5,3 2,1 1,-0.5",                                           // )
    "2,5 2,1; 0,4 4,2; 0,2 4,4",                                            // *
    "2,5 2,1; 0,3 4,3",                                                     // +
    "2,0.5 2,0 1,-1",                                                       // ,
    "0,3 4,3",                                                              // -
    "2,0 2,0.5",                                                            // .
    "0,0 4,6",                                                              // /
    "1,0 0,1 0,5 1,6 3,6 4,5 4,1 3,0 1,0; 4,5 0,1",                         // 0
    "1,5 2,6 2,0; 1,0 3,0",                                                 // 1
    "0,5 1,6 3,6 4,5 4,4 0,0 4,0",                                          // 2
    "0,5 1,6 3,6 4,5 4,4 3,3 4,2 4,1 3,0 1,0 0,1; 1,3 3,3",                 // 3
    "3,0 3,6 0,2 4,2",                                                      // 4
    "4,6 0,6 0,3 3,3 4,2 4,1 3,0 1,0 0,1",                                  // 5
    "4,5 3,6 1,6 0,5 0,1 1,0 3,0 4,1 4,2 3,3 0,3",                          // 6
    "0,6 4,6 1,0",                                                          // 7
    "1,3 0,4 0,5 1,6 3,6 4,5 4,4 3,3 1,3 0,2 0,1 1,0 3,0 4,1 4,2 3,3",      // 8
    "0,1 1,0 3,0 4,1 4,5 3,6 1,6 0,5 0,4 1,3 4,3",                          // 9
    "2,4 2,3.5; 2,0.5 2,0",                                                 // :
    "2,4 2,3.5; 2,0.5 2,0 1,-1",                                            // ;
    "4,5 0,3 4,1",                                                          // <
    "0,4 4,4; 0,2 4,2",                                                     // =
    "0,5 4,3 0,1",                                                          // >
    "0,5 1,6 3,6 4,5 4,4 2,3 2,2; 2,0 2,0.5",                               // ?
    "3,2 1,2 1,4 3,4 3,1 4,1 4,5 3,6 1,6 0,5 0,1 1,0 4,0",                  // @
    "0,0 0,4 2,6 4,4 4,0; 0,3 4,3",                                         // A
    "0,0 0,6 3,6 4,5 4,4 3,3 0,3; 3,3 4,2 4,1 3,0 0,0",                     // B
    "4,5 3,6 1,6 0,5 0,1 1,0 3,0 4,1",                                      // C
    "0,0 0,6 2,6 4,4 4,2 2,0 0,0",                                          // D
    "4,0 0,0 0,6 4,6; 0,3 3,3",                                             // E
    "0,0 0,6 4,6; 0,3 3,3",                                                 // F
    "4,5 3,6 1,6 0,5 0,1 1,0 3,0 4,1 4,3 2,3",                              // G
    "0,0 0,6; 4,0 4,6; 0,3 4,3",                                            // H
    "1,0 3,0; 2,0 2,6; 1,6 3,6",                                            // I
    "0,1 1,0 2,0 3,1 3,6; 2,6 4,6",                                         // J
    "0,0 0,6; 4,6 0,2; 1,3 4,0",                                            // K
    "0,6 0,0 4,0",                                                          // L
    "0,0 0,6 2,3 4,6 4,0",                                                  // M
    "0,0 0,6 4,0 4,6",                                                      // N
    "1,0 0,1 0,5 1,6 3,6 4,5 4,1 3,0 1,0",                                  // O
    "0,0 0,6 3,6 4,5 4,4 3,3 0,3",                                          // P
    "1,0 0,1 0,5 1,6 3,6 4,5 4,1 3,0 1,0; 2,2 4,0",                         // Q
    "0,0 0,6 3,6 4,5 4,4 3,3 0,3; 2,3 4,0",                                 // R
    "4,5 3,6 1,6 0,5 0,4 1,3 3,3 4,2 4,1 3,0 1,0 0,1",                      // S
    "0,6 4,6; 2,6 2,0",                                                     // T
    "0,6 0,1 1,0 3,0 4,1 4,6",                                              // U
    "0,6 2,0 4,6",                                                          // V
    "0,6 1,0 2,4 3,0 4,6",                                                  // W
    "0,0 4,6; 0,6 4,0",                                                     // X
    "0,6 2,3 4,6; 2,3 2,0",                                                 // Y
    "0,6 4,6 0,0 4,0",                                                      // Z
    "3,6.5 1,6.5 1,-0.5 3,-0.5",                                            // [
    "0,6 4,0",                                                              // backslash
    "1,6.5 3,6.5 3,-0.5 1,-0.5",                                            // ]
    "0,4 2,6 4,4",                                                          // ^
    "0,-1 4,-1",                                                            // _
    "1,6 2,4.5",                                                            // `
    "1,4 3,4 4,3 4,0; 4,2 1,2 0,1 1,0 3,0 4,1",                             // a
    "0,6 0,0; 0,3 1,4 3,4 4,3 4,1 3,0 1,0 0,1",                             // b
    "4,3 3,4 1,4 0,3 0,1 1,0 3,0 4,1",                                      // c
    "4,6 4,0; 4,3 3,4 1,4 0,3 0,1 1,0 3,0 4,1",                             // d
    "0,2 4,2 4,3 3,4 1,4 0,3 0,1 1,0 4,0",                                  // e
    "4,5 3,6 2,6 1,5 1,0; 0,4 3,4",                                         // f
    "4,4 4,-1 3,-2 1,-2 0,-1; 4,3 3,4 1,4 0,3 0,1 1,0 3,0 4,1",             // g
    "0,6 0,0; 0,3 1,4 3,4 4,3 4,0",                                         // h
    "2,0 2,4; 2,5 2,5.5",                                                   // i
    "3,4 3,-1 2,-2 1,-2 0,-1; 3,5 3,5.5",                                   // j
    "0,6 0,0; 4,4 0,1.5; 1.5,2.5 4,0",                                      // k
    "1,6 2,6 2,0; 1,0 3,0",                                                 // l
    "0,0 0,4; 0,3 1,4 2,3 2,0; 2,3 3,4 4,3 4,0",                            // m
    "0,0 0,4; 0,3 1,4 3,4 4,3 4,0",                                         // n
    "1,0 0,1 0,3 1,4 3,4 4,3 4,1 3,0 1,0",                                  // o
    "0,4 0,-2; 0,3 1,4 3,4 4,3 4,1 3,0 1,0 0,1",                            // p
    "4,4 4,-2; 4,3 3,4 1,4 0,3 0,1 1,0 3,0 4,1",                            // q
    "0,0 0,4; 0,3 1,4 3,4 4,3",                                             // r
    "4,3 3,4 1,4 0,3 1,2 3,2 4,1 3,0 1,0 0,1",                              // s
    "1,6 1,1 2,0 3,0 4,1; 0,4 3,4",                                         // t
    "0,4 0,1 1,0 3,0 4,1; 4,4 4,0",                                         // u
    "0,4 2,0 4,4",                                                          // v
    "0,4 1,0 2,3 3,0 4,4",                                                  // w
    "0,0 4,4; 0,4 4,0",                                                     // x
    "0,4 2,0; 4,4 2,0 1,-2 0,-2",                                           // y
    "0,4 4,4 0,0 4,0",                                                      // z
    "3,6.5 2,6 2,3.5 1,3 2,2.5 2,0 3,-0.5",                                 // {
    "2,6.5 2,-1",                                                           // |
    "1,6.5 2,6 2,3.5 3,3 2,2.5 2,0 1,-0.5",                                 // }
    "0,3 1,4 3,3 4,4",                                                      // ~
];

/// Character cell width per height of the GRAPHIC TEXT that sinks send for a
/// [`crate::TextLabel`]: 39/59, the proportions of the `ESC M C B 7 C ; <` (39, 59, 12) size
/// RAL and BRL send (`docs/tek4100-protocol.md` §5).
pub const TEXT_WIDTH_PER_HEIGHT: f64 = 39.0 / 59.0;
/// Inter-character spacing per height, 12/59 from the same command.
pub const TEXT_SPACING_PER_HEIGHT: f64 = 12.0 / 59.0;

/// Width of `n` characters of cap height `h` laid out by [`layout_text`] with the sinks'
/// proportions ([`TEXT_WIDTH_PER_HEIGHT`], [`TEXT_SPACING_PER_HEIGHT`]): `n` boxes and the
/// `n − 1` gaps between them, in the units of `h`.
pub fn text_width(n: usize, h: f64) -> f64 {
    if n == 0 {
        return 0.0;
    }
    n as f64 * h * (TEXT_WIDTH_PER_HEIGHT + TEXT_SPACING_PER_HEIGHT) - h * TEXT_SPACING_PER_HEIGHT
}

/// The size and direction of a run of text, in the units of its origin (terminal units for the
/// 4115): SET GRAPHTEXT SIZE's width, height and spacing, and SET GRAPHTEXT ROTATION.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextStyle {
    /// Character box width.
    pub width: f64,
    /// Character box (cap) height.
    pub height: f64,
    /// Gap between character boxes.
    pub spacing: f64,
    /// Rotation, degrees counter-clockwise.
    pub rotation_degrees: f64,
}

/// Lay `text` out from `origin` and call `stroke` with each glyph stroke's points, in the units
/// of `origin` and `style`; returns the position after the last character.
///
/// Character `k` has its box's lower-left corner (on the baseline) at
/// `origin + R(θ)·(k·(width + spacing), 0)`; a glyph point `(gx, gy)` lands at
/// `corner + R(θ)·(gx·width/4, gy·height/6)`. Bytes outside printable ASCII draw as `?`.
pub fn layout_text(
    origin: (f64, f64),
    style: &TextStyle,
    text: &[u8],
    mut stroke: impl FnMut(&[(f64, f64)]),
) -> (f64, f64) {
    let (sin, cos) = style.rotation_degrees.to_radians().sin_cos();
    let rot = |x: f64, y: f64| (x * cos - y * sin, x * sin + y * cos);
    let advance = style.width + style.spacing;
    let (sx, sy) = (style.width / GLYPH_WIDTH, style.height / GLYPH_HEIGHT);
    let mut pts = Vec::new();
    for (k, &c) in text.iter().enumerate() {
        let cell = k as f64 * advance;
        for s in glyph(c) {
            pts.clear();
            pts.extend(s.iter().map(|&(gx, gy)| {
                let (dx, dy) = rot(cell + gx * sx, gy * sy);
                (origin.0 + dx, origin.1 + dy)
            }));
            stroke(&pts);
        }
    }
    let (dx, dy) = rot(text.len() as f64 * advance, 0.0);
    (origin.0 + dx, origin.1 + dy)
}

/// Parse one glyph spelling; `None` if it is malformed (the unit tests prove none is).
fn parse_glyph(src: &str) -> Option<Glyph> {
    let mut strokes = Vec::new();
    for stroke in src.split(';') {
        let mut pts = Vec::new();
        for pair in stroke.split_whitespace() {
            let (x, y) = pair.split_once(',')?;
            pts.push((x.parse().ok()?, y.parse().ok()?));
        }
        if !pts.is_empty() {
            strokes.push(pts);
        }
    }
    Some(strokes)
}

fn table() -> &'static [Glyph] {
    static TABLE: OnceLock<Vec<Glyph>> = OnceLock::new();
    TABLE.get_or_init(|| {
        GLYPH_SOURCE
            .iter()
            .map(|s| parse_glyph(s).unwrap_or_default())
            .collect()
    })
}

/// The glyph for byte `c`; bytes outside printable ASCII are drawn as `?`.
pub fn glyph(c: u8) -> &'static Glyph {
    let c = if (0x20..=0x7E).contains(&c) { c } else { b'?' };
    &table()[usize::from(c - 0x20)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_glyph_parses_and_stays_in_its_box() {
        for (i, src) in GLYPH_SOURCE.iter().enumerate() {
            let g = parse_glyph(src).unwrap_or_else(|| panic!("glyph {:#x} malformed", i + 0x20));
            if i > 0 {
                assert!(!g.is_empty(), "glyph {:?} empty", (i as u8 + 0x20) as char);
            }
            for &(x, y) in g.iter().flatten() {
                assert!((0.0..=GLYPH_WIDTH).contains(&x), "{i}");
                assert!((-2.0..=GLYPH_HEIGHT + 0.5).contains(&y), "{i}");
            }
        }
    }

    #[test]
    fn glyphs_are_pairwise_distinct() {
        for a in 0x21u8..=0x7E {
            for b in a + 1..=0x7E {
                assert_ne!(glyph(a), glyph(b), "{} and {}", a as char, b as char);
            }
        }
    }

    #[test]
    fn non_printables_fall_back_to_question_mark() {
        assert_eq!(glyph(0x07), glyph(b'?'));
        assert_eq!(glyph(0xC3), glyph(b'?'));
    }
}
