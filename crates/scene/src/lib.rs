//! # scene — the primitives between producers and sinks
//!
//! Every tunnelvis producer (`interp` contour maps, `mesh` hidden-line meshes, `volume` particle
//! renders) emits a [`Scene`]: a fixed-size pixel canvas with a [`ColorMap`] and a list of
//! [`Primitive`]s (polylines, filled panels, indexed rasters, text labels). Every sink consumes
//! one: the `tek4115` encoder turns it into 4100-series command bytes, [`Scene::render_rgb`]
//! paints it directly into an RGB image (the "direct render" the emulator is checked against).
//!
//! ## Coordinates
//! Scene coordinates are **pixel units of the canvas**, origin at the **lower-left** corner,
//! y up — the 4115B's own pixel space (1280×1024, [`TEK4115_WIDTH`]×[`TEK4115_HEIGHT`]).
//! Integer coordinate `(i, j)` addresses pixel column `i`, pixel row `j` counted from the
//! bottom. Vector endpoints may be fractional; sinks round them to the nearest addressable point.
//!
//! Rasters are the exception that proves the rule: an [`IndexedRaster`] is placed by its
//! lower-left pixel, but its `pixels` are stored **top row first** (image order), because every
//! producer thinks in image rows and the 4115 paints a pixel viewport from its top-left corner.

use std::path::Path;

pub mod address;
pub mod axis_labels;
pub mod font;
pub mod palette;
pub mod pixels;
pub mod svg;
pub mod ticks;

pub use pixels::{PixelPath, PixelPoint};

/// Width of the Tektronix 4115B screen in pixels (Programming for the 4115B, UO TR-1984-012).
pub const TEK4115_WIDTH: u32 = 1280;
/// Height of the Tektronix 4115B screen in pixels.
pub const TEK4115_HEIGHT: u32 = 1024;

/// An 8-bit-per-channel colour, the "machine RGB" 0..255 of the 4115B.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Rgb8 {
    /// Red, 0..255.
    pub r: u8,
    /// Green, 0..255.
    pub g: u8,
    /// Blue, 0..255.
    pub b: u8,
}

impl Rgb8 {
    /// A colour from its three components.
    pub const fn new(r: u8, g: u8, b: u8) -> Self {
        Self { r, g, b }
    }
    /// A neutral grey `(v, v, v)`.
    pub const fn grey(v: u8) -> Self {
        Self { r: v, g: v, b: v }
    }
}

/// A colour lookup table: index → colour, at most 256 entries (the 4115B's 8 bit planes).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColorMap {
    entries: Vec<Rgb8>,
}

/// The most entries a colour map can hold (2⁸, one per value of 8 bit planes).
pub const MAX_COLORS: usize = 256;

impl ColorMap {
    /// A colour map from explicit entries; `None` if there are none or more than [`MAX_COLORS`].
    pub fn new(entries: Vec<Rgb8>) -> Option<Self> {
        (!entries.is_empty() && entries.len() <= MAX_COLORS).then_some(Self { entries })
    }

    /// `n` evenly spaced greys from black (index 0) to white (index `n − 1`), `2 ≤ n ≤ 256`.
    /// Entry `k` is `round(255·k/(n−1))`. Used for the report's grey-scale particle images
    /// (Ch. 3.2: "different intensities of grey scale", white = [255, 255, 255]).
    pub fn grey_ramp(n: usize) -> Option<Self> {
        if !(2..=MAX_COLORS).contains(&n) {
            return None;
        }
        let last = (n - 1) as f64;
        Self::new(
            (0..n)
                .map(|k| Rgb8::grey((255.0 * k as f64 / last).round() as u8))
                .collect(),
        )
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Always false: a colour map has at least one entry.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The colour at `index`, or black when the index is beyond the table.
    pub fn get(&self, index: u8) -> Rgb8 {
        self.entries
            .get(index as usize)
            .copied()
            .unwrap_or_default()
    }

    /// All entries in index order.
    pub fn entries(&self) -> &[Rgb8] {
        &self.entries
    }
}

/// A point in scene (pixel) coordinates, origin lower-left, y up.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Point {
    /// Horizontal pixel coordinate.
    pub x: f64,
    /// Vertical pixel coordinate, counted from the bottom.
    pub y: f64,
}

impl Point {
    /// A point from its coordinates.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
}

/// The eight line styles of the 4100 series (SET LINE STYLE, `ESC M V`): 0 solid, 1 dotted,
/// 2 dot-dash, 3 short dash, 4 long dash, 5 dash-3-dot, 6 dot-long-dash, 7 long-gap dash.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct LineStyle(pub u8);

/// A connected chain of straight segments in one colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    /// Vertices in drawing order; fewer than two draws nothing.
    pub points: Vec<Point>,
    /// Colour-map index of the line.
    pub color: u8,
    /// Dash pattern.
    pub style: LineStyle,
}

/// A filled polygon (the 4100 "panel"), closed implicitly from the last vertex to the first.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Boundary vertices.
    pub points: Vec<Point>,
    /// Colour-map index of the solid fill.
    pub fill: u8,
    /// Colour-map index of an outline drawn around it, if any.
    pub outline: Option<u8>,
}

/// A rectangle of colour-map indices placed on the canvas.
///
/// `pixels[row * width + col]`, **row 0 = top row**. Each raster element covers
/// `pixel_size × pixel_size` screen pixels (the report's 3×3-pixel "display units", Ch. 3.2), so
/// the raster occupies `width·pixel_size × height·pixel_size` pixels with its lower-left corner
/// at `(left, bottom)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IndexedRaster {
    /// Screen column of the raster's left edge.
    pub left: u32,
    /// Screen row (from the bottom) of the raster's bottom edge.
    pub bottom: u32,
    /// Elements per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Screen pixels per element along each axis (1 = one element per pixel).
    pub pixel_size: u32,
    /// Colour-map indices, top row first.
    pub pixels: Vec<u8>,
}

impl IndexedRaster {
    /// A raster of `width × height` elements, or `None` if `pixels` has the wrong length or
    /// `pixel_size` is 0.
    pub fn new(
        left: u32,
        bottom: u32,
        width: u32,
        height: u32,
        pixel_size: u32,
        pixels: Vec<u8>,
    ) -> Option<Self> {
        (pixel_size > 0 && pixels.len() == width as usize * height as usize).then_some(Self {
            left,
            bottom,
            width,
            height,
            pixel_size,
            pixels,
        })
    }

    /// Row `r` (0 = top) as a slice of indices.
    pub fn row(&self, r: u32) -> &[u8] {
        let w = self.width as usize;
        &self.pixels[r as usize * w..(r as usize + 1) * w]
    }

    /// Width on screen in pixels.
    pub fn screen_width(&self) -> u32 {
        self.width * self.pixel_size
    }

    /// Height on screen in pixels.
    pub fn screen_height(&self) -> u32 {
        self.height * self.pixel_size
    }
}

/// A text label drawn with the terminal's stroke font (GRAPHIC TEXT).
#[derive(Debug, Clone, PartialEq)]
pub struct TextLabel {
    /// Lower-left corner of the first character cell.
    pub origin: Point,
    /// Character cell height in pixels.
    pub height: f64,
    /// Rotation in degrees, counter-clockwise.
    pub rotation_degrees: f64,
    /// Colour-map index.
    pub color: u8,
    /// Printable ASCII text (other characters are replaced by `?` by sinks).
    pub text: String,
}

/// One drawable item.
#[derive(Debug, Clone, PartialEq)]
pub enum Primitive {
    /// Vectors.
    Polyline(Polyline),
    /// A solid-filled polygon.
    Panel(Panel),
    /// An image of colour indices.
    Raster(IndexedRaster),
    /// A text label.
    Text(TextLabel),
    /// Pixels plotted one by one with their own colours ("software lines", [`pixels`]).
    Pixels(PixelPath),
}

/// One page: a canvas, its colour map and what is drawn on it, in painting order.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Canvas width in pixels.
    pub width: u32,
    /// Canvas height in pixels.
    pub height: u32,
    /// The colour map the primitives' indices refer to.
    pub colors: ColorMap,
    /// Colour-map index the page is erased to.
    pub background: u8,
    /// Items in painting order (later items paint over earlier ones).
    pub items: Vec<Primitive>,
}

impl Scene {
    /// An empty 4115B-sized page (1280×1024) with the given colour map, background index 0.
    pub fn tek4115(colors: ColorMap) -> Self {
        Self {
            width: TEK4115_WIDTH,
            height: TEK4115_HEIGHT,
            colors,
            background: 0,
            items: Vec::new(),
        }
    }

    /// Move every polyline and panel vertex and every text origin onto the scene position of
    /// its nearest 4115 terminal address ([`address::snap`]), so that the direct render and
    /// the emulator's screen of the `.tek` stream share every end point.
    pub fn snap_to_terminal_addresses(&mut self) {
        for item in &mut self.items {
            match item {
                Primitive::Polyline(p) => p.points.iter_mut().for_each(|q| *q = address::snap(*q)),
                Primitive::Panel(p) => p.points.iter_mut().for_each(|q| *q = address::snap(*q)),
                Primitive::Text(t) => t.origin = address::snap(t.origin),
                Primitive::Raster(_) | Primitive::Pixels(_) => {}
            }
        }
    }

    /// Paint the scene into an image of colour-map indices, `width × height`, top row first
    /// (image order). Lines use Bresenham on rounded endpoints, solid style only; panels are
    /// filled with the even-odd rule at pixel centres (vertices rounded to pixels); text labels are drawn with the stroke
    /// font ([`font`]) exactly as the 4115 sink sends them and the emulator draws them
    /// ([`address::label_text_style`]: origin and size quantised to terminal units, each glyph
    /// point rounded to its pixel).
    pub fn render_indices(&self) -> Vec<u8> {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut buf = vec![self.background; w * h];
        let mut put = |x: i64, y: i64, c: u8| {
            if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
                buf[(h - 1 - y as usize) * w + x as usize] = c;
            }
        };
        for item in &self.items {
            match item {
                Primitive::Raster(r) => {
                    let s = r.pixel_size as i64;
                    for row in 0..r.height {
                        // raster row 0 is the top; its screen row index from the bottom:
                        let y0 = r.bottom as i64 + (r.height - 1 - row) as i64 * s;
                        for (col, &c) in r.row(row).iter().enumerate() {
                            let x0 = r.left as i64 + col as i64 * s;
                            for dy in 0..s {
                                for dx in 0..s {
                                    put(x0 + dx, y0 + dy, c);
                                }
                            }
                        }
                    }
                }
                Primitive::Polyline(p) => {
                    for seg in p.points.windows(2) {
                        bresenham(round(seg[0]), round(seg[1]), |x, y| put(x, y, p.color));
                    }
                }
                Primitive::Panel(p) => {
                    fill_even_odd(&p.points, w, h, |x, y| put(x, y, p.fill));
                    if let Some(c) = p.outline {
                        for (a, b) in p.points.iter().zip(p.points.iter().cycle().skip(1)) {
                            bresenham(round(*a), round(*b), |x, y| put(x, y, c));
                        }
                    }
                }
                Primitive::Text(t) => {
                    let Some((origin, style)) = address::label_text_style(t) else {
                        continue;
                    };
                    let origin = (f64::from(origin.0), f64::from(origin.1));
                    font::layout_text(origin, &style, &address::label_bytes(t), |stroke| {
                        let mut prev = None;
                        for q in stroke.iter().map(|&q| address::terminal_to_pixel(q)) {
                            bresenham(prev.unwrap_or(q), q, |x, y| put(x, y, t.color));
                            prev = Some(q);
                        }
                    });
                }
                Primitive::Pixels(path) => {
                    for q in &path.points {
                        put(i64::from(q.x), i64::from(q.y), q.color);
                    }
                }
            }
        }
        buf
    }

    /// [`Scene::render_indices`] looked up through the colour map.
    pub fn render_rgb(&self) -> image::RgbImage {
        let idx = self.render_indices();
        let mut img = image::RgbImage::new(self.width, self.height);
        for (px, &i) in img.pixels_mut().zip(idx.iter()) {
            let c = self.colors.get(i);
            *px = image::Rgb([c.r, c.g, c.b]);
        }
        img
    }

    /// Write [`Scene::render_rgb`] to a PNG file.
    pub fn save_png(&self, path: &Path) -> Result<(), SceneError> {
        self.render_rgb()
            .save_with_format(path, image::ImageFormat::Png)
            .map_err(|source| SceneError::Image {
                path: path.display().to_string(),
                source,
            })
    }
}

/// Errors from scene sinks.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The image could not be encoded or written.
    #[error("cannot write image {path}: {source}")]
    Image {
        /// The file being written.
        path: String,
        /// What the image library reported.
        #[source]
        source: image::ImageError,
    },
}

fn round(p: Point) -> (i64, i64) {
    (p.x.round() as i64, p.y.round() as i64)
}

/// Bresenham's integer line (Foley & van Dam 1983, the report's [5]), all octants, both
/// endpoints plotted: `max(|dx|, |dy|) + 1` points, each 8-adjacent to the next.
pub fn bresenham(from: (i64, i64), to: (i64, i64), mut plot: impl FnMut(i64, i64)) {
    let (mut x, mut y) = from;
    let dx = (to.0 - x).abs();
    let dy = (to.1 - y).abs();
    let sx = if to.0 >= x { 1 } else { -1 };
    let sy = if to.1 >= y { 1 } else { -1 };
    let mut err = dx - dy;
    loop {
        plot(x, y);
        if (x, y) == to {
            break;
        }
        let e2 = 2 * err;
        if e2 > -dy {
            err -= dy;
            x += sx;
        }
        if e2 < dx {
            err += dx;
            y += sy;
        }
    }
}

/// Fill a polygon by the even-odd rule, sampling at pixel centres `(x + ½, y + ½)`, with its
/// vertices at their rounded pixel positions (as lines are, and as the emulator fills panels).
fn fill_even_odd(points: &[Point], w: usize, h: usize, mut plot: impl FnMut(i64, i64)) {
    if points.len() < 3 {
        return;
    }
    let px = |p: &Point| (p.x.round(), p.y.round());
    let edges: Vec<Edge> = points
        .iter()
        .zip(points.iter().cycle().skip(1))
        .map(|(a, b)| (px(a), px(b)))
        .collect();
    even_odd_spans(&edges, w as i64, h as i64, |x0, x1, y| {
        for x in x0..=x1 {
            plot(x, y);
        }
    });
}

/// A polygon edge from one vertex `(x, y)` to the next, in pixel units.
pub type Edge = ((f64, f64), (f64, f64));

/// The even-odd scanline fill shared by every raster sink (the direct render here and the
/// `tek4115` emulator's panels), so that both paint exactly the same pixels.
///
/// `edges` are the closed boundary edges of one or more polygons (holes and self-intersections
/// follow the even-odd rule). A pixel `(x, y)` of a `width × height` canvas (y up) is inside when
/// a ray from its centre `(x + ½, y + ½)` crosses an odd number of edges; an edge counts for
/// scanline `y` when exactly one endpoint lies at or below `y + ½`. Each inside run is reported
/// as `span(x0, x1, y)`, inclusive, clipped to the canvas. A polygon with a non-finite vertex
/// fills nothing.
pub fn even_odd_spans(
    edges: &[Edge],
    width: i64,
    height: i64,
    mut span: impl FnMut(i64, i64, i64),
) {
    let lowest = edges
        .iter()
        .map(|e| e.0.1.min(e.1.1))
        .fold(f64::INFINITY, f64::min);
    let highest = edges
        .iter()
        .map(|e| e.0.1.max(e.1.1))
        .fold(f64::NEG_INFINITY, f64::max);
    // A polygon with a NaN or infinite vertex has no defined inside: nothing is filled (the
    // NaN used to reach the crossing list and fill arbitrary runs).
    let finite = |((ax, ay), (bx, by)): &Edge| {
        ax.is_finite() && ay.is_finite() && bx.is_finite() && by.is_finite()
    };
    if !(lowest.is_finite() && highest.is_finite() && edges.iter().all(finite)) {
        return;
    }
    let ymin = (lowest.floor() as i64).max(0);
    let ymax = (highest.ceil() as i64).min(height - 1);
    let mut xs = Vec::new();
    for y in ymin..=ymax {
        let yc = y as f64 + 0.5;
        xs.clear();
        for &((ax, ay), (bx, by)) in edges {
            if (ay <= yc) != (by <= yc) {
                xs.push(ax + (yc - ay) / (by - ay) * (bx - ax));
            }
        }
        xs.sort_by(f64::total_cmp);
        for pair in xs.chunks_exact(2) {
            let x0 = (pair[0] - 0.5).ceil().max(0.0) as i64;
            let x1 = ((pair[1] - 0.5).floor() as i64).min(width - 1);
            if x0 <= x1 {
                span(x0, x1, y);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bresenham_counts_and_endpoints() {
        for &(a, b) in &[
            ((0, 0), (10, 3)),
            ((5, 5), (-3, 9)),
            ((0, 0), (0, -7)),
            ((2, 2), (9, 9)),
        ] {
            let mut pts = Vec::new();
            bresenham(a, b, |x, y| pts.push((x, y)));
            let n = (b.0 - a.0).abs().max((b.1 - a.1).abs()) + 1;
            assert_eq!(pts.len() as i64, n);
            assert_eq!(pts[0], a);
            assert_eq!(*pts.last().unwrap(), b);
            for w in pts.windows(2) {
                assert!((w[0].0 - w[1].0).abs() <= 1 && (w[0].1 - w[1].1).abs() <= 1);
            }
        }
    }

    fn line(a: (i64, i64), b: (i64, i64)) -> Vec<(i64, i64)> {
        let mut pts = Vec::new();
        bresenham(a, b, |x, y| pts.push((x, y)));
        pts
    }

    /// The line from (0, 0) to (5, 2) in each octant, derived by hand: the ideal line has
    /// y = 0.4·x, so the pixels are (x, round(0.4·x)) = 0, 0, 1, 1, 2, 2 (no ties); the other
    /// octants are its reflections (swap x and y, negate either).
    #[test]
    fn bresenham_pixels_in_every_octant() {
        let base = [(0, 0), (1, 0), (2, 1), (3, 1), (4, 2), (5, 2)];
        type Reflection = fn((i64, i64)) -> (i64, i64);
        let octants: [(&str, Reflection); 8] = [
            ("x-major, +x +y", |(x, y)| (x, y)),
            ("y-major, +x +y", |(x, y)| (y, x)),
            ("y-major, -x +y", |(x, y)| (-y, x)),
            ("x-major, -x +y", |(x, y)| (-x, y)),
            ("x-major, -x -y", |(x, y)| (-x, -y)),
            ("y-major, -x -y", |(x, y)| (-y, -x)),
            ("y-major, +x -y", |(x, y)| (y, -x)),
            ("x-major, +x -y", |(x, y)| (x, -y)),
        ];
        for (name, map) in octants {
            let expected: Vec<(i64, i64)> = base.iter().map(|&p| map(p)).collect();
            assert_eq!(line((0, 0), map((5, 2))), expected, "{name}");
        }
        // Written out for two of them, away from the origin.
        assert_eq!(
            line((10, 10), (8, 15)),
            [(10, 10), (10, 11), (9, 12), (9, 13), (8, 14), (8, 15)]
        );
        assert_eq!(
            line((3, -1), (-2, -3)),
            [(3, -1), (2, -1), (1, -2), (0, -2), (-1, -3), (-2, -3)]
        );
    }

    #[test]
    fn bresenham_horizontal_vertical_diagonal_and_single_points() {
        assert_eq!(line((2, 3), (5, 3)), [(2, 3), (3, 3), (4, 3), (5, 3)]);
        assert_eq!(line((5, 3), (2, 3)), [(5, 3), (4, 3), (3, 3), (2, 3)]);
        assert_eq!(line((-1, 4), (-1, 1)), [(-1, 4), (-1, 3), (-1, 2), (-1, 1)]);
        assert_eq!(line((0, 0), (0, 2)), [(0, 0), (0, 1), (0, 2)]);
        assert_eq!(line((1, 1), (4, 4)), [(1, 1), (2, 2), (3, 3), (4, 4)]);
        assert_eq!(line((0, 0), (-3, 3)), [(0, 0), (-1, 1), (-2, 2), (-3, 3)]);
        assert_eq!(line((2, -2), (0, 0)), [(2, -2), (1, -1), (0, 0)]);
        assert_eq!(line((7, 7), (7, 7)), [(7, 7)]);
        assert_eq!(line((0, 0), (1, 0)), [(0, 0), (1, 0)]);
        assert_eq!(line((0, 0), (1, 1)), [(0, 0), (1, 1)]);
    }

    /// (0, 0) → (4, 1) has y = 0.25·x: at x = 2 the ideal line passes exactly between rows 0
    /// and 1. Bresenham's error term keeps the row of the start point there, so the line and
    /// its reverse differ in that one pixel (as on a terminal drawing each vector from its
    /// start).
    #[test]
    fn bresenham_ties_stay_on_the_start_row() {
        assert_eq!(
            line((0, 0), (4, 1)),
            [(0, 0), (1, 0), (2, 0), (3, 1), (4, 1)]
        );
        assert_eq!(
            line((4, 1), (0, 0)),
            [(4, 1), (3, 1), (2, 1), (1, 0), (0, 0)]
        );
    }

    fn spans(edges: &[Edge], w: i64, h: i64) -> Vec<(i64, i64, i64)> {
        let mut out = Vec::new();
        even_odd_spans(edges, w, h, |x0, x1, y| out.push((x0, x1, y)));
        out
    }

    fn closed(points: &[(f64, f64)]) -> Vec<Edge> {
        points
            .iter()
            .zip(points.iter().cycle().skip(1))
            .map(|(&a, &b)| (a, b))
            .collect()
    }

    /// Spans derived by hand from the rule: row y samples at y + ½, a pixel x is inside when
    /// its centre x + ½ lies between a pair of crossings (centres on an edge count as inside).
    #[test]
    fn even_odd_spans_of_a_square_a_triangle_and_a_hole() {
        // Square 1..5: centres 1.5..4.5 in both axes are inside.
        let square = closed(&[(1.0, 1.0), (5.0, 1.0), (5.0, 5.0), (1.0, 5.0)]);
        assert_eq!(
            spans(&square, 6, 6),
            [(1, 4, 1), (1, 4, 2), (1, 4, 3), (1, 4, 4)]
        );
        // Right triangle (0,0), (4,0), (0,4): row y is crossed at x = 0 and x = 4 − (y + ½), so it
        // covers x + ½ ≤ 3.5 − y: 0..3, 0..2, 0..1, 0..0 (the last centre of each row on the
        // hypotenuse).
        let triangle = closed(&[(0.0, 0.0), (4.0, 0.0), (0.0, 4.0)]);
        assert_eq!(
            spans(&triangle, 8, 8),
            [(0, 3, 0), (0, 2, 1), (0, 1, 2), (0, 0, 3)]
        );
        // A 6×6 square with a 2×2 hole (two closed loops, even-odd): rows 2 and 3 split in two.
        let mut holed = closed(&[(0.0, 0.0), (6.0, 0.0), (6.0, 6.0), (0.0, 6.0)]);
        holed.extend(closed(&[(2.0, 2.0), (4.0, 2.0), (4.0, 4.0), (2.0, 4.0)]));
        assert_eq!(
            spans(&holed, 8, 8),
            [
                (0, 5, 0),
                (0, 5, 1),
                (0, 1, 2),
                (4, 5, 2),
                (0, 1, 3),
                (4, 5, 3),
                (0, 5, 4),
                (0, 5, 5)
            ]
        );
    }

    #[test]
    fn even_odd_spans_of_a_bowtie_clipping_and_degenerate_input() {
        // Self-intersecting bowtie (0,0) → (4,4) → (4,0) → (0,4): two triangles meeting at (2,2).
        let bowtie = closed(&[(0.0, 0.0), (4.0, 4.0), (4.0, 0.0), (0.0, 4.0)]);
        assert_eq!(
            spans(&bowtie, 8, 8),
            [
                (0, 0, 0),
                (3, 3, 0),
                (0, 1, 1),
                (2, 3, 1),
                (0, 1, 2),
                (2, 3, 2),
                (0, 0, 3),
                (3, 3, 3)
            ]
        );
        // Clipped to a 5×3 canvas: x 2..9 → 2..4, y −3..1 → row 0 only.
        let wide = closed(&[(2.0, -3.0), (10.0, -3.0), (10.0, 1.0), (2.0, 1.0)]);
        assert_eq!(spans(&wide, 5, 3), [(2, 4, 0)]);
        // Nothing for a polygon with no area, one entirely off the canvas, or NaN vertices.
        let flat = closed(&[(0.0, 2.0), (5.0, 2.0), (3.0, 2.0)]);
        assert!(spans(&flat, 8, 8).is_empty());
        let off = closed(&[(10.0, 10.0), (12.0, 10.0), (12.0, 12.0)]);
        assert!(spans(&off, 8, 8).is_empty());
        let nan = closed(&[(f64::NAN, 0.0), (4.0, 0.0), (0.0, 4.0)]);
        assert!(spans(&nan, 8, 8).is_empty());
    }

    #[test]
    fn raster_is_placed_bottom_left_with_top_row_first() {
        let map = ColorMap::grey_ramp(4).unwrap();
        let mut s = Scene {
            width: 4,
            height: 4,
            colors: map,
            background: 0,
            items: vec![],
        };
        // 2x1 raster of display units 2x2 at (0,0): indices [1, 2]
        s.items.push(Primitive::Raster(
            IndexedRaster::new(0, 0, 2, 1, 2, vec![1, 2]).unwrap(),
        ));
        let idx = s.render_indices();
        // bottom two image rows (rows 2 and 3 of image order) hold the raster
        assert_eq!(&idx[8..12], &[1, 1, 2, 2]);
        assert_eq!(&idx[12..16], &[1, 1, 2, 2]);
        assert_eq!(&idx[0..8], &[0; 8]);
    }

    #[test]
    fn panel_fill_covers_pixel_centres_inside() {
        let map = ColorMap::grey_ramp(2).unwrap();
        let mut s = Scene {
            width: 6,
            height: 6,
            colors: map,
            background: 0,
            items: vec![],
        };
        let sq = vec![
            Point::new(1.0, 1.0),
            Point::new(5.0, 1.0),
            Point::new(5.0, 5.0),
            Point::new(1.0, 5.0),
        ];
        s.items.push(Primitive::Panel(Panel {
            points: sq,
            fill: 1,
            outline: None,
        }));
        let idx = s.render_indices();
        let filled = idx.iter().filter(|&&c| c == 1).count();
        assert_eq!(filled, 16);
    }

    #[test]
    fn grey_ramp_ends() {
        let m = ColorMap::grey_ramp(256).unwrap();
        assert_eq!(m.get(0), Rgb8::grey(0));
        assert_eq!(m.get(255), Rgb8::grey(255));
        assert_eq!(m.get(128), Rgb8::grey(128));
        assert!(ColorMap::grey_ramp(1).is_none());
    }
}
