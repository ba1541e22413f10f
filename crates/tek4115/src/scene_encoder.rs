//! A [`scene::Scene`] as a 4115B command stream: [`encode_scene`].
//!
//! Stream layout (each part sourced in `docs/tek4100-protocol.md` §6, choices in
//! `docs/protocol.md`):
//!
//! 1. init (if [`SceneEncodeOptions::init`]): SELECT CODE 0 (Tek) · SET COLOR MODE (the
//!    encoder's colour coordinates, opaque, colour) · SET DIALOG AREA VISIBILITY 0 · SET WINDOW
//!    [`DEFAULT_WINDOW`] · PAGE · SET SURFACE DEFINITIONS `[8]` (one surface, eight planes) ·
//!    SET SURFACE COLOR MAP (the scene's colours) · SET BACKGROUND COLOR (colour of index 0)
//!    and, if the scene's background index is not 0, a full-window panel in that index.
//! 2. the items in painting order:
//!    * polylines: SET LINE STYLE / SET LINE INDEX when they change, then vectors (one GS run
//!      per connected piece in compact mode), clipped to the 12-bit address space;
//!    * panels: SET FILL PATTERN −fill (solid), SET LINE INDEX for an outline, BEGIN PANEL
//!      BOUNDARY at the first vertex, the other vertices (GS run in compact mode, DRAW each in
//!      plain mode), END PANEL; clipped to the address space;
//!    * rasters: [`Encoder::paint_raster`] with [`SceneEncodeOptions::raster`];
//!    * pixel paths ("software lines"): BEGIN PIXEL OPERATIONS (as for rasters), SET PIXEL
//!      VIEWPORT = the whole 1280×1024 screen, then per run of horizontally adjacent pixels
//!      ([`scene::pixels::horizontal_runs`]) SET PIXEL BEAM POSITION at the run's left pixel
//!      and RASTER WRITE of its colours. The viewport's lower-left corner is (0, 0), so the
//!      beam position is the same whether the terminal reads it relative to the viewport (our
//!      decision, [`crate::pixel::BEAM_POSITION_IS_ABSOLUTE`]) or absolute;
//!    * text: MOVE to the origin, SET TEXT INDEX, SET GRAPHTEXT SIZE / ROTATION when they
//!      change, SET GRAPHTEXT PRECISION 2 (stroke) once, GRAPHIC TEXT.
//!
//! Scene pixel coordinates map to terminal space exactly as [`crate::Window::from_pixel`] of
//! [`DEFAULT_WINDOW`] does; rasters are placed in pixel space directly.

use std::io;

use crate::clip::{ClipRect, liang_barsky};
use crate::command::{Command, Real, Xy};
use crate::coords::DEFAULT_WINDOW;
use crate::encoder::{EncodeStats, Encoder, EncoderOptions, RasterEncoding};
use crate::params::EncodeError;
use scene::{Point, Primitive, Scene};

/// Options of [`encode_scene`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SceneEncodeOptions {
    /// Encoder behaviour (compact by default).
    pub encoder: EncoderOptions,
    /// How rasters are sent (Auto by default).
    pub raster: RasterEncoding,
    /// Write the init sequence and colour map first (default true); false appends the items
    /// only, for a stream that continues an earlier one.
    pub init: bool,
}

impl Default for SceneEncodeOptions {
    fn default() -> Self {
        Self {
            encoder: EncoderOptions::compact(),
            raster: RasterEncoding::Auto,
            init: true,
        }
    }
}

pub use scene::font::{TEXT_SPACING_PER_HEIGHT, TEXT_WIDTH_PER_HEIGHT};
/// SET GRAPHTEXT PRECISION 2 = stroke text, which scales and rotates (§5).
pub const TEXT_PRECISION_STROKE: i16 = 2;

/// The 12-bit address space every coordinate is clipped to, inclusive.
const ADDRESS_MAX: f64 = Xy::MAX as f64;

/// Encode `scene` to `out` (module docs) and report what was written.
pub fn encode_scene(
    scene: &Scene,
    opts: &SceneEncodeOptions,
    out: impl io::Write,
) -> Result<EncodeStats, EncodeError> {
    let mut enc = Encoder::new(out, opts.encoder);
    let mut attrs = Attributes::default();
    if opts.init {
        enc.command(&Command::SelectCode(0))?;
        let mode = enc.color_mode_command();
        enc.command(&mode)?;
        enc.command(&Command::SetDialogAreaVisibility(0))?;
        enc.command(&Command::SetWindow {
            lower_left: DEFAULT_WINDOW.lower_left,
            upper_right: DEFAULT_WINDOW.upper_right,
        })?;
        enc.command(&Command::Page)?;
        enc.command(&Command::SetSurfaceDefinitions(vec![8]))?;
        enc.program_color_map(&scene.colors)?;
        let code = enc.options().color_coordinates.code();
        let (r, g, b) = crate::color_mode::components(code, scene.colors.get(0)).ok_or(
            EncodeError::ColorCoordinates {
                index: 0,
                coordinates: code,
            },
        )?;
        enc.command(&Command::SetBackgroundColor(r, g, b))?;
        if scene.background != 0 {
            let (ll, ur) = (DEFAULT_WINDOW.lower_left, DEFAULT_WINDOW.upper_right);
            let corners = [ll, Xy::new(ur.x, ll.y), ur, Xy::new(ll.x, ur.y)];
            panel(&mut enc, &mut attrs, &corners, scene.background, None)?;
        }
    }
    for item in &scene.items {
        match item {
            Primitive::Polyline(p) => {
                if p.points.len() < 2 {
                    continue;
                }
                attrs.line_style(&mut enc, i16::from(p.style.0))?;
                attrs.line_index(&mut enc, i16::from(p.color))?;
                let mut last: Option<Xy> = None;
                for seg in p.points.windows(2) {
                    match clip_segment(to_terminal(seg[0]), to_terminal(seg[1])) {
                        Some((a, b)) => {
                            let (a, b) = (round(a), round(b));
                            if last != Some(a) {
                                enc.move_to(a)?;
                            }
                            enc.draw_to(b)?;
                            last = Some(b);
                        }
                        None => last = None,
                    }
                }
            }
            Primitive::Panel(p) => {
                let poly: Vec<(f64, f64)> = p.points.iter().map(|&q| to_terminal(q)).collect();
                let clipped = clip_polygon(&poly);
                let mut verts: Vec<Xy> = clipped.into_iter().map(round).collect();
                verts.dedup();
                if verts.len() > 1 && verts.first() == verts.last() {
                    verts.pop();
                }
                if verts.len() >= 3 {
                    panel(&mut enc, &mut attrs, &verts, p.fill, p.outline)?;
                }
            }
            Primitive::Raster(r) => enc.paint_raster(r, opts.raster)?,
            Primitive::Text(t) => text(&mut enc, &mut attrs, t)?,
            Primitive::Pixels(path) => pixel_path(&mut enc, path)?,
        }
    }
    Ok(enc.finish_with_stats()?.1)
}

/// A [`scene::PixelPath`] as beam positions and RASTER WRITEs (module docs); pixels off the
/// 1280×1024 screen are dropped, runs crossing its right edge are cut.
fn pixel_path<W: io::Write>(
    enc: &mut Encoder<W>,
    path: &scene::PixelPath,
) -> Result<(), EncodeError> {
    use crate::pixel::{ALU_REPLACE, PIXEL_SURFACE, SCENE_BITS_PER_PIXEL, pack_pixels_into};
    let (w, h) = (scene::TEK4115_WIDTH, scene::TEK4115_HEIGHT);
    let Some((ul, lr)) = crate::pixel::viewport_corners(0, 0, w, h) else {
        return Ok(());
    };
    let bpp = SCENE_BITS_PER_PIXEL;
    // one colour buffer and one packed buffer for all runs (the RASTER WRITE command lends
    // its array back after each write): a software mesh has ~10⁵ runs
    let mut colors = Vec::new();
    let mut packed = Vec::new();
    let mut started = false;
    let on_screen = scene::pixels::run_spans(&path.points).filter(|r| r.x_left < w && r.y < h);
    for run in on_screen {
        if !started {
            enc.command(&Command::BeginPixelOperations {
                surface: PIXEL_SURFACE,
                alu_mode: ALU_REPLACE,
                bits_per_pixel: i16::from(bpp.get()),
            })?;
            enc.command(&Command::SetPixelViewport {
                first: ul,
                second: lr,
            })?;
            started = true;
        }
        run.colors_into(&path.points, &mut colors);
        let n = colors.len().min((w - run.x_left) as usize);
        // x < 1280, y < 1024 and n ≤ 1280 fit the 12-bit and i16 ranges
        enc.command(&Command::SetPixelBeamPosition(Xy::new(
            run.x_left as u16,
            run.y as u16,
        )))?;
        packed.clear();
        pack_pixels_into(&colors[..n], bpp, &mut packed);
        let write = Command::RasterWrite {
            pixel_count: n as i16,
            packed: std::mem::take(&mut packed),
        };
        enc.command(&write)?;
        if let Command::RasterWrite { packed: lent, .. } = write {
            packed = lent;
        }
    }
    Ok(())
}

/// Attribute values already sent, so unchanged ones are not repeated.
#[derive(Debug, Default)]
struct Attributes {
    line_index: Option<i16>,
    line_style: Option<i16>,
    fill: Option<i16>,
    text_index: Option<i16>,
    text_size: Option<(i16, i16, i16)>,
    rotation: Option<Real>,
    precision_sent: bool,
}

impl Attributes {
    fn line_index<W: io::Write>(
        &mut self,
        enc: &mut Encoder<W>,
        v: i16,
    ) -> Result<(), EncodeError> {
        if self.line_index != Some(v) {
            enc.command(&Command::SetLineIndex(v))?;
            self.line_index = Some(v);
        }
        Ok(())
    }
    fn line_style<W: io::Write>(
        &mut self,
        enc: &mut Encoder<W>,
        v: i16,
    ) -> Result<(), EncodeError> {
        // the power-up style is solid; send it anyway the first time, to be explicit
        if self.line_style != Some(v) {
            enc.command(&Command::SetLineStyle(v))?;
            self.line_style = Some(v);
        }
        Ok(())
    }
}

fn panel<W: io::Write>(
    enc: &mut Encoder<W>,
    attrs: &mut Attributes,
    verts: &[Xy],
    fill: u8,
    outline: Option<u8>,
) -> Result<(), EncodeError> {
    let pattern = -i16::from(fill);
    if attrs.fill != Some(pattern) {
        enc.command(&Command::SetFillPattern(pattern))?;
        attrs.fill = Some(pattern);
    }
    if let Some(c) = outline {
        attrs.line_index(enc, i16::from(c))?;
    }
    let Some((first, rest)) = verts.split_first() else {
        return Ok(());
    };
    enc.command(&Command::BeginPanelBoundary {
        start: *first,
        draw_boundary: i16::from(outline.is_some()),
    })?;
    if enc.options().merge_draws {
        enc.command(&Command::EnterVectorMode)?;
        for &v in rest {
            enc.command(&Command::VectorAddress(v))?;
        }
        enc.command(&Command::EnterAlphaMode)?;
    } else {
        for &v in rest {
            enc.command(&Command::Draw(v))?;
        }
    }
    enc.command(&Command::EndPanel)
}

fn text<W: io::Write>(
    enc: &mut Encoder<W>,
    attrs: &mut Attributes,
    t: &scene::TextLabel,
) -> Result<(), EncodeError> {
    // origin off the address space (or NaN), or nothing to draw: no text
    let Some((origin, style)) = scene::address::label_text_style(t) else {
        return Ok(());
    };
    let size = (
        style.width as i16,
        style.height as i16,
        style.spacing as i16,
    );
    let rotation = Real::from_f64(style.rotation_degrees).unwrap_or_default();
    let bytes = scene::address::label_bytes(t);
    if attrs.text_index != Some(i16::from(t.color)) {
        enc.command(&Command::SetTextIndex(i16::from(t.color)))?;
        attrs.text_index = Some(i16::from(t.color));
    }
    if attrs.text_size != Some(size) {
        enc.command(&Command::SetGraphtextSize {
            width: size.0,
            height: size.1,
            spacing: size.2,
        })?;
        attrs.text_size = Some(size);
    }
    if attrs.rotation != Some(rotation) {
        enc.command(&Command::SetGraphtextRotation(rotation))?;
        attrs.rotation = Some(rotation);
    }
    if !attrs.precision_sent {
        enc.command(&Command::SetGraphtextPrecision(TEXT_PRECISION_STROKE))?;
        attrs.precision_sent = true;
    }
    enc.command(&Command::Move(Xy::new(origin.0, origin.1)))?;
    for chunk in bytes.chunks(i16::MAX as usize) {
        enc.command(&Command::GraphicText(chunk.to_vec()))?;
    }
    Ok(())
}

/// Scene pixel → continuous terminal units (the unrounded [`crate::Window::from_pixel`]).
fn to_terminal(p: Point) -> (f64, f64) {
    let (ux, uy) = DEFAULT_WINDOW.units_per_pixel();
    (
        p.x * ux + f64::from(DEFAULT_WINDOW.lower_left.x),
        p.y * uy + f64::from(DEFAULT_WINDOW.lower_left.y),
    )
}

fn round(p: (f64, f64)) -> Xy {
    let c = |v: f64| v.round().clamp(0.0, ADDRESS_MAX) as u16;
    Xy::new(c(p.0), c(p.1))
}

/// Liang–Barsky clipping of a segment to `[0, 4095]²`; `None` if nothing remains (or a
/// coordinate is not finite).
fn clip_segment(a: (f64, f64), b: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    if ![a.0, a.1, b.0, b.1].iter().all(|v| v.is_finite()) {
        return None;
    }
    let space = ClipRect {
        xmin: 0.0,
        xmax: ADDRESS_MAX,
        ymin: 0.0,
        ymax: ADDRESS_MAX,
    };
    let (t0, t1) = liang_barsky(a, b, space)?;
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Sutherland–Hodgman clipping of a polygon to `[0, 4095]²` (non-finite vertices dropped).
fn clip_polygon(poly: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = poly
        .iter()
        .copied()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    // each edge: inside test and intersection along one axis
    type Edge = (usize, f64, bool); // (axis, bound, keep >= bound)
    let edges: [Edge; 4] = [
        (0, 0.0, true),
        (0, ADDRESS_MAX, false),
        (1, 0.0, true),
        (1, ADDRESS_MAX, false),
    ];
    for (axis, bound, keep_ge) in edges {
        let coord = |p: (f64, f64)| if axis == 0 { p.0 } else { p.1 };
        let inside = |p: (f64, f64)| {
            if keep_ge {
                coord(p) >= bound
            } else {
                coord(p) <= bound
            }
        };
        let mut out = Vec::with_capacity(pts.len() + 4);
        for i in 0..pts.len() {
            let cur = pts[i];
            let prev = pts[(i + pts.len() - 1) % pts.len()];
            let cross = |p: (f64, f64), q: (f64, f64)| {
                let t = (bound - coord(p)) / (coord(q) - coord(p));
                (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1))
            };
            match (inside(prev), inside(cur)) {
                (true, true) => out.push(cur),
                (true, false) => out.push(cross(prev, cur)),
                (false, true) => {
                    out.push(cross(prev, cur));
                    out.push(cur);
                }
                (false, false) => {}
            }
        }
        pts = out;
        if pts.is_empty() {
            break;
        }
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;
    use scene::{ColorMap, IndexedRaster, LineStyle, Panel, Polyline, Rgb8, TextLabel};

    fn scene() -> Scene {
        Scene::tek4115(
            ColorMap::new(vec![Rgb8::grey(0), Rgb8::grey(255), Rgb8::new(255, 0, 0)]).unwrap(),
        )
    }

    #[test]
    fn init_sequence_bytes() {
        let mut out = Vec::new();
        let stats = encode_scene(&scene(), &SceneEncodeOptions::default(), &mut out).unwrap();
        let mut want = b"\x1b%!0\x1bTM111\x1bLV0\x1bRW".to_vec();
        want.extend_from_slice(&[0x20, 0x60, 0x60, 0x20, 0x40]); // (0,0)
        want.extend_from_slice(&[0x39, 0x63, 0x73, 0x3F, 0x5F]); // (4095,3276)
        want.extend_from_slice(b"\x1b\x0c\x1bRD18");
        want.extend_from_slice(b"\x1bTG1<\x30\x30\x30\x30\x31F4F4F4\x32F4\x30\x30"); // 12 ints
        want.extend_from_slice(b"\x1bTB000");
        assert_eq!(out, want);
        assert_eq!(stats.bytes, want.len() as u64);
        assert_eq!(stats.commands, 8);
    }

    #[test]
    fn polylines_are_clipped_and_attributes_not_repeated() {
        let mut s = scene();
        for color in [1, 1, 2] {
            s.items.push(Primitive::Polyline(Polyline {
                points: vec![
                    Point::new(-10.0, 0.0),
                    Point::new(10.0, 0.0),
                    Point::new(10.0, 10.0),
                ],
                color,
                style: LineStyle(0),
            }));
        }
        let opts = SceneEncodeOptions {
            init: false,
            ..Default::default()
        };
        let mut out = Vec::new();
        let stats = encode_scene(&s, &opts, &mut out).unwrap();
        let d: Vec<Command> = crate::decoder::decode(&out)
            .into_iter()
            .map(|r| r.unwrap().command)
            .collect();
        let ml = d
            .iter()
            .filter(|c| matches!(c, Command::SetLineIndex(_)))
            .count();
        assert_eq!(ml, 2);
        assert_eq!(
            d.iter()
                .filter(|c| matches!(c, Command::SetLineStyle(_)))
                .count(),
            1
        );
        // the clipped start is x = 0 (pixel -10 lies off the address space)
        let first = d.iter().find_map(|c| match c {
            Command::VectorAddress(p) => Some(*p),
            _ => None,
        });
        assert_eq!(first, Some(Xy::new(0, 0)));
        assert!(d.contains(&Command::VectorAddress(
            DEFAULT_WINDOW.from_pixel(10.0, 10.0)
        )));
        assert_eq!(stats.vector_commands, 9);
    }

    #[test]
    fn panels_text_and_rasters_decode_back() {
        let mut s = scene();
        s.background = 2;
        s.items.push(Primitive::Panel(Panel {
            points: vec![
                Point::new(10.0, 10.0),
                Point::new(100.0, 10.0),
                Point::new(50.0, 90.0),
            ],
            fill: 2,
            outline: Some(1),
        }));
        s.items.push(Primitive::Text(TextLabel {
            origin: Point::new(20.0, 30.0),
            height: 12.0,
            rotation_degrees: 90.0,
            color: 1,
            text: "Cp é".into(),
        }));
        s.items.push(Primitive::Raster(
            IndexedRaster::new(100, 100, 2, 2, 3, vec![0, 1, 2, 1]).unwrap(),
        ));
        for opts in [
            SceneEncodeOptions::default(),
            SceneEncodeOptions {
                encoder: EncoderOptions::plain(),
                ..Default::default()
            },
        ] {
            let mut out = Vec::new();
            let stats = encode_scene(&s, &opts, &mut out).unwrap();
            let d: Vec<Command> = crate::decoder::decode(&out)
                .into_iter()
                .map(|r| r.unwrap().command)
                .collect();
            assert!(d.contains(&Command::GraphicText(b"Cp ?".to_vec())));
            assert!(d.contains(&Command::SetGraphtextRotation(Real {
                mantissa: 90,
                exponent: 0
            })));
            assert!(d.contains(&Command::SetGraphtextSize {
                width: 25,
                height: 38,
                spacing: 8
            }));
            assert!(d.contains(&Command::BeginPanelBoundary {
                start: DEFAULT_WINDOW.from_pixel(10.0, 10.0),
                draw_boundary: 1
            }));
            assert_eq!(d.iter().filter(|c| **c == Command::EndPanel).count(), 2);
            assert!(d.contains(&Command::SetPixelViewport {
                first: Xy::new(100, 105),
                second: Xy::new(105, 100)
            }));
            assert_eq!(stats.raster_pixels, 36);
        }
    }

    #[test]
    fn clipping_helpers() {
        assert_eq!(clip_segment((-1.0, -1.0), (-5.0, 3.0)), None);
        let (a, b) = clip_segment((-100.0, 50.0), (5000.0, 50.0)).unwrap();
        assert_eq!((a, b), ((0.0, 50.0), (4095.0, 50.0)));
        let sq = clip_polygon(&[(-10.0, -10.0), (10.0, -10.0), (10.0, 10.0), (-10.0, 10.0)]);
        let mut r: Vec<Xy> = sq.into_iter().map(round).collect();
        r.dedup();
        assert_eq!(r.len(), 4);
        assert!(r.contains(&Xy::new(0, 0)) && r.contains(&Xy::new(10, 10)));
        assert!(clip_polygon(&[(-10.0, -10.0), (-1.0, -10.0), (-1.0, -1.0)]).is_empty());
    }
}
