//! An SVG sink for a [`Scene`]: vectors for papers.
//!
//! The document is `width × height` user units (one per scene pixel), y flipped (SVG's y grows
//! down: `y_svg = height − y`). Items are written in painting order:
//!
//! * the page: a full-size `<rect>` in the background colour;
//! * rasters ([`SvgRasters`]): either one `<image>` holding the raster as an embedded PNG
//!   (`data:image/png;base64,…`, one PNG pixel per raster element, scaled by `pixel_size` with
//!   `image-rendering: pixelated`), or cell polygons: one `<rect>` per horizontal run of equal
//!   elements in each raster row (a contour map is mostly long runs);
//! * polylines: `<polyline fill="none">` with `stroke-width="1"`, line styles other than solid
//!   as `stroke-dasharray` with the emulator's dash lengths in pixels;
//! * panels: `<polygon fill-rule="evenodd">`, with a stroke for an outline;
//! * text labels: `<text>` in a monospace font, anchored at the label origin, rotated by the
//!   label's angle, `font-size` = cell height / [`SVG_CAP_HEIGHT_PER_EM`] and `textLength` set to
//!   the stroke font's advance so the label occupies the same box as in the PNG.
//!
//! Colours are written as `#rrggbb` from the colour map.

use std::io::{self, Write};

use crate::font::{TEXT_SPACING_PER_HEIGHT, TEXT_WIDTH_PER_HEIGHT};
use crate::{IndexedRaster, Point, Primitive, Rgb8, Scene};

/// How rasters are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SvgRasters {
    /// One embedded PNG `<image>` per raster (small files, exact pixels).
    #[default]
    EmbeddedPng,
    /// One `<rect>` per run of equal elements in each raster row (pure vectors).
    CellPolygons,
}

/// Cap height per em of the monospace fonts SVG viewers substitute (about 0.7 for DejaVu Sans
/// Mono, Courier and Liberation Mono), so a label's cap height matches the stroke font's.
pub const SVG_CAP_HEIGHT_PER_EM: f64 = 0.7;

/// Dash lengths (on, off, …) in pixels of the eight line styles, as the emulator draws them.
const DASHES: [&str; 8] = [
    "",
    "1 3",
    "10 3 1 3",
    "5 4",
    "14 5",
    "10 3 1 3 1 3 1 3",
    "1 3 18 3",
    "6 12",
];

fn colour(c: Rgb8) -> String {
    format!("#{:02x}{:02x}{:02x}", c.r, c.g, c.b)
}

/// Write `scene` as an SVG document to `out` (module docs).
pub fn write_svg(scene: &Scene, rasters: SvgRasters, mut out: impl Write) -> io::Result<()> {
    let (w, h) = (scene.width, scene.height);
    let hf = f64::from(h);
    let xy = |p: Point| format!("{},{}", num(p.x), num(hf - p.y));
    let col = |i: u8| colour(scene.colors.get(i));
    writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#
    )?;
    writeln!(
        out,
        r#"<rect x="0" y="0" width="{w}" height="{h}" fill="{}"/>"#,
        col(scene.background)
    )?;
    for item in &scene.items {
        match item {
            Primitive::Raster(r) => match rasters {
                SvgRasters::EmbeddedPng => embedded_png(scene, r, &mut out)?,
                SvgRasters::CellPolygons => cell_polygons(scene, r, &mut out)?,
            },
            Primitive::Polyline(p) if p.points.len() >= 2 => {
                let pts: Vec<String> = p.points.iter().map(|&q| xy(q)).collect();
                let dash = DASHES[usize::from(p.style.0).min(7)];
                let dash = if dash.is_empty() {
                    String::new()
                } else {
                    format!(r#" stroke-dasharray="{dash}""#)
                };
                writeln!(
                    out,
                    r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1"{dash}/>"#,
                    pts.join(" "),
                    col(p.color)
                )?;
            }
            Primitive::Polyline(_) => {}
            Primitive::Panel(p) if p.points.len() >= 3 => {
                let pts: Vec<String> = p.points.iter().map(|&q| xy(q)).collect();
                let stroke = match p.outline {
                    Some(c) => format!(r#" stroke="{}" stroke-width="1""#, col(c)),
                    None => String::new(),
                };
                writeln!(
                    out,
                    r#"<polygon points="{}" fill="{}" fill-rule="evenodd"{stroke}/>"#,
                    pts.join(" "),
                    col(p.fill)
                )?;
            }
            Primitive::Panel(_) => {}
            Primitive::Text(t) if !t.text.is_empty() => {
                let (x, y) = (num(t.origin.x), num(hf - t.origin.y));
                let n = t.text.chars().count() as f64;
                let advance = t.height * (TEXT_WIDTH_PER_HEIGHT + TEXT_SPACING_PER_HEIGHT);
                let length = (n * advance - t.height * TEXT_SPACING_PER_HEIGHT).max(0.0);
                let rotate = if t.rotation_degrees == 0.0 {
                    String::new()
                } else {
                    format!(
                        r#" transform="rotate({} {x} {y})""#,
                        num(-t.rotation_degrees)
                    )
                };
                writeln!(
                    out,
                    r#"<text x="{x}" y="{y}" font-family="monospace" font-size="{}" textLength="{}" lengthAdjust="spacingAndGlyphs" fill="{}"{rotate}>{}</text>"#,
                    num(t.height / SVG_CAP_HEIGHT_PER_EM),
                    num(length),
                    col(t.color),
                    escape(&t.text)
                )?;
            }
            Primitive::Text(_) => {}
            Primitive::Pixels(path) => {
                // each run of one colour along a row as one rectangle of whole pixels
                for (x, y, colors) in crate::pixels::horizontal_runs(&path.points) {
                    let mut k = 0;
                    while k < colors.len() {
                        let n = colors[k..].iter().take_while(|&&c| c == colors[k]).count();
                        writeln!(
                            out,
                            r#"<rect x="{}" y="{}" width="{n}" height="1" fill="{}"/>"#,
                            x as usize + k,
                            num(hf - 1.0 - f64::from(y)),
                            col(colors[k])
                        )?;
                        k += n;
                    }
                }
            }
        }
    }
    writeln!(out, "</svg>")
}

/// The scene as an SVG string ([`write_svg`]).
pub fn to_svg_string(scene: &Scene, rasters: SvgRasters) -> String {
    let mut v = Vec::new();
    // writing to a Vec cannot fail
    let _ = write_svg(scene, rasters, &mut v);
    String::from_utf8_lossy(&v).into_owned()
}

/// A number with at most 3 decimals and no trailing zeros.
fn num(v: f64) -> String {
    let s = format!("{:.3}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// XML character escaping for text content and attribute values; control characters other
/// than tab and newline (not allowed in XML 1.0) become `?`.
pub fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => s.push('?'),
            c => s.push(c),
        }
    }
    s
}

fn raster_top(scene: &Scene, r: &IndexedRaster) -> f64 {
    f64::from(scene.height) - f64::from(r.bottom) - f64::from(r.screen_height())
}

fn embedded_png(scene: &Scene, r: &IndexedRaster, out: &mut impl Write) -> io::Result<()> {
    use base64::Engine;
    let mut img = image::RgbImage::new(r.width, r.height);
    for (px, &i) in img.pixels_mut().zip(r.pixels.iter()) {
        let c = scene.colors.get(i);
        *px = image::Rgb([c.r, c.g, c.b]);
    }
    let mut png = Vec::new();
    img.write_to(&mut io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(io::Error::other)?;
    let data = base64::engine::general_purpose::STANDARD.encode(&png);
    writeln!(
        out,
        r#"<image x="{}" y="{}" width="{}" height="{}" preserveAspectRatio="none" style="image-rendering:pixelated" href="data:image/png;base64,{data}"/>"#,
        r.left,
        num(raster_top(scene, r)),
        r.screen_width(),
        r.screen_height()
    )
}

fn cell_polygons(scene: &Scene, r: &IndexedRaster, out: &mut impl Write) -> io::Result<()> {
    let s = r.pixel_size;
    let top = raster_top(scene, r);
    writeln!(out, r#"<g shape-rendering="crispEdges">"#)?;
    for row in 0..r.height {
        let cells = r.row(row);
        let mut start = 0usize;
        while start < cells.len() {
            let v = cells[start];
            let end = cells[start..]
                .iter()
                .position(|&c| c != v)
                .map_or(cells.len(), |k| start + k);
            writeln!(
                out,
                r#"<rect x="{}" y="{}" width="{}" height="{s}" fill="{}"/>"#,
                r.left + start as u32 * s,
                num(top + f64::from(row * s)),
                (end - start) as u32 * s,
                colour(scene.colors.get(v))
            )?;
            start = end;
        }
    }
    writeln!(out, "</g>")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ColorMap, LineStyle, Panel, Polyline, TextLabel};

    fn scene() -> Scene {
        let mut s = Scene {
            width: 40,
            height: 30,
            colors: ColorMap::grey_ramp(4).unwrap(),
            background: 3,
            items: vec![],
        };
        s.items.push(Primitive::Raster(
            IndexedRaster::new(2, 4, 3, 2, 2, vec![0, 0, 1, 2, 2, 2]).unwrap(),
        ));
        s.items.push(Primitive::Polyline(Polyline {
            points: vec![Point::new(0.0, 0.0), Point::new(10.5, 20.0)],
            color: 0,
            style: LineStyle(3),
        }));
        s.items.push(Primitive::Panel(Panel {
            points: vec![
                Point::new(1.0, 1.0),
                Point::new(5.0, 1.0),
                Point::new(5.0, 5.0),
            ],
            fill: 1,
            outline: Some(0),
        }));
        s.items.push(Primitive::Text(TextLabel {
            origin: Point::new(3.0, 25.0),
            height: 5.0,
            rotation_degrees: 90.0,
            color: 0,
            text: "Cp <x & y>".into(),
        }));
        s
    }

    #[test]
    fn cell_polygons_merge_runs_and_flip_y() {
        let svg = to_svg_string(&scene(), SvgRasters::CellPolygons);
        // raster top = 30 - 4 - 4 = 22; row 0: run of two 0s then one 1
        assert!(svg.contains(r##"<rect x="2" y="22" width="4" height="2" fill="#000000"/>"##));
        assert!(svg.contains(r##"<rect x="6" y="22" width="2" height="2" fill="#555555"/>"##));
        assert!(svg.contains(r##"<rect x="2" y="24" width="6" height="2" fill="#aaaaaa"/>"##));
        assert!(svg.contains(r#"points="0,30 10.5,10""#));
        assert!(svg.contains(r#"stroke-dasharray="5 4""#));
        assert!(svg.contains("Cp &lt;x &amp; y&gt;"));
        assert!(svg.contains(r#"transform="rotate(-90 3 5)""#));
        assert!(svg.trim_end().ends_with("</svg>"));
    }

    #[test]
    fn embedded_png_is_base64_png() {
        let svg = to_svg_string(&scene(), SvgRasters::EmbeddedPng);
        let start = svg.find("base64,").unwrap() + 7;
        let end = start + svg[start..].find('"').unwrap();
        use base64::Engine;
        let png = base64::engine::general_purpose::STANDARD
            .decode(&svg[start..end])
            .unwrap();
        let img = image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (3, 2));
        assert_eq!(img.get_pixel(2, 0).0, [85, 85, 85]);
        assert!(svg.contains(r#"<image x="2" y="22" width="6" height="4""#));
    }
}
