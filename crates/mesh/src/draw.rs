//! A mesh's visible pieces as a [`scene::Scene`], with the report's two line mechanisms (§2.4):
//!
//! * **hardware lines** — [`LineKind::Hardware`]: one [`scene::Polyline`] per chain of visible
//!   pieces ([`crate::chain`]), which the `tek4115` encoder sends as MOVE/DRAW vectors with
//!   byte omission; one colour per polyline (per grid-line segment when colouring by height);
//! * **software lines** — [`LineKind::Software`]: every visible piece rasterised here with
//!   [`scene::bresenham`] between its rounded pixel end points, each pixel with its own colour
//!   (depth-cued grey by default: nearer = brighter; or the height palette at that very point),
//!   as one [`scene::PixelPath`], which the encoder sends as SET PIXEL BEAM POSITION + RASTER
//!   WRITE per run of horizontally adjacent pixels.
//!
//! Pixels are the fitted view coordinates ([`crate::fit`]) on a `width × height` canvas.

use scene::{ColorMap, LineStyle, PixelPath, PixelPoint, Point, Polyline, Primitive, Rgb8, Scene};

use crate::axes::{AXES_MARGIN, AxesOptions, axes_box, bounds_with_box};
use crate::chain::{chain_pieces, chain_points};
use crate::error::MeshError;
use crate::fit::{DEFAULT_MARGIN, Fit};
use crate::hidden::{Visibility, VisiblePiece};
use crate::surface::Surface;

/// Grey levels of the software lines' depth cue (colour-map entries 1..=DEPTH_CUE_LEVELS).
pub const DEPTH_CUE_LEVELS: usize = 32;
/// Brightness of the farthest depth-cue level relative to the nearest.
pub const DEPTH_CUE_FAR_BRIGHTNESS: f64 = 0.3;

/// Which line mechanism draws the mesh (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineKind {
    /// MOVE/DRAW vectors.
    #[default]
    Hardware,
    /// Bresenham pixels, RASTER WRITE.
    Software,
}

/// How lines are coloured.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Coloring {
    /// One line colour; software lines are depth-cued in it.
    #[default]
    Single,
    /// By data height z: `palette[0]` at `range.0`, the last entry at `range.1` (at most 255
    /// entries), per segment for hardware lines, per pixel for software lines.
    ByHeight {
        /// Colours from low to high.
        palette: Vec<Rgb8>,
        /// The z range the palette spans.
        range: (f64, f64),
    },
}

/// Options of [`draw_mesh`].
#[derive(Debug, Clone, PartialEq)]
pub struct DrawOptions {
    /// Canvas width in pixels.
    pub width: u32,
    /// Canvas height in pixels.
    pub height: u32,
    /// Line mechanism.
    pub lines: LineKind,
    /// Colouring.
    pub coloring: Coloring,
    /// Colour of the lines for [`Coloring::Single`].
    pub line_color: Rgb8,
    /// Background colour (colour-map index 0).
    pub background: Rgb8,
    /// Fraction of the canvas left free on each side.
    pub margin: f64,
    /// The axes box with tick labels ([`crate::axes`]), drawn in [`DrawOptions::line_color`]
    /// with the same line mechanism; `None` = no box.
    pub axes: Option<AxesOptions>,
}

impl Default for DrawOptions {
    /// 1280×1024 (the 4115B screen), hardware lines, white on black.
    fn default() -> Self {
        Self {
            width: scene::TEK4115_WIDTH,
            height: scene::TEK4115_HEIGHT,
            lines: LineKind::Hardware,
            coloring: Coloring::Single,
            line_color: Rgb8::new(255, 255, 255),
            background: Rgb8::new(0, 0, 0),
            margin: DEFAULT_MARGIN,
            axes: None,
        }
    }
}

/// The fit [`draw_mesh`] uses for `surface` and `opts`: the surface's view bounds, or with
/// axes the bounds of the surface and the box with [`AXES_MARGIN`] more room for the labels.
pub fn fit_for(surface: &Surface, opts: &DrawOptions) -> Result<Fit, MeshError> {
    match opts.axes {
        None => Fit::new(surface.view_bounds(), opts.width, opts.height, opts.margin),
        Some(_) => Fit::new(
            bounds_with_box(surface)?,
            opts.width,
            opts.height,
            opts.margin + AXES_MARGIN,
        ),
    }
}

fn palette_index(z: f64, palette_len: usize, range: (f64, f64)) -> u8 {
    let n = palette_len.clamp(1, 255);
    let f = if range.1 > range.0 {
        ((z - range.0) / (range.1 - range.0)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let f = if f.is_nan() { 0.5 } else { f };
    1 + (f * (n - 1) as f64).round() as u8
}

/// The scene of the visible pieces of `surface` (module docs).
pub fn draw_mesh(
    surface: &Surface,
    visibility: &Visibility,
    opts: &DrawOptions,
) -> Result<Scene, MeshError> {
    let fit = fit_for(surface, opts)?;
    let mut entries = vec![opts.background];
    match (&opts.coloring, opts.lines) {
        (Coloring::ByHeight { palette, .. }, _) => {
            entries.extend(palette.iter().take(255).copied());
            if palette.is_empty() {
                entries.push(opts.line_color);
            }
        }
        (Coloring::Single, LineKind::Hardware) => entries.push(opts.line_color),
        (Coloring::Single, LineKind::Software) => {
            for k in 0..DEPTH_CUE_LEVELS {
                let f = DEPTH_CUE_FAR_BRIGHTNESS
                    + (1.0 - DEPTH_CUE_FAR_BRIGHTNESS) * k as f64 / (DEPTH_CUE_LEVELS - 1) as f64;
                let c = opts.line_color;
                let s = |v: u8| (f64::from(v) * f).round() as u8;
                entries.push(Rgb8::new(s(c.r), s(c.g), s(c.b)));
            }
        }
    }
    // the axes' colour: the line colour as one more entry (the palette gives up its last one
    // when it fills the map)
    let axes_color = opts.axes.as_ref().map(|_| {
        entries.truncate(255);
        entries.push(opts.line_color);
        (entries.len() - 1) as u8
    });
    let colors = ColorMap::new(entries).unwrap_or_else(|| {
        ColorMap::new(vec![opts.background, opts.line_color]).expect("two entries")
    });
    let mut scene = Scene {
        width: opts.width,
        height: opts.height,
        colors,
        background: 0,
        items: Vec::new(),
    };
    let segs = surface.segments();
    let pieces = &visibility.pieces;
    let height_index = |p: &VisiblePiece, t: f64| -> u8 {
        match &opts.coloring {
            Coloring::ByHeight { palette, range } => palette_index(
                surface.height_on(segs[p.segment as usize], t),
                palette.len(),
                *range,
            ),
            Coloring::Single => 1,
        }
    };
    match opts.lines {
        LineKind::Hardware => {
            let chains = chain_pieces(surface, pieces, |p| height_index(p, 0.5 * (p.t0 + p.t1)));
            for r in chains {
                let color = height_index(
                    &pieces[r.start],
                    0.5 * (pieces[r.start].t0 + pieces[r.start].t1),
                );
                let points = chain_points(surface, &pieces[r])
                    .into_iter()
                    .map(|q| {
                        let (x, y) = fit.apply(q[0], q[1]);
                        Point::new(x, y)
                    })
                    .collect();
                scene.items.push(Primitive::Polyline(Polyline {
                    points,
                    color,
                    style: LineStyle(0),
                }));
            }
        }
        LineKind::Software => {
            let (wlo, whi) = surface.depth_range();
            let depth_index = |w: f64| -> u8 {
                let f = if whi > wlo {
                    ((w - wlo) / (whi - wlo)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                1 + (f * (DEPTH_CUE_LEVELS - 1) as f64).round() as u8
            };
            let (cw, ch) = (i64::from(opts.width), i64::from(opts.height));
            let mut path = PixelPath::default();
            let mut last_end: Option<(i64, i64)> = None;
            for p in pieces {
                let s = segs[p.segment as usize];
                let (a, b) = (surface.point_on(s, p.t0), surface.point_on(s, p.t1));
                let (ax, ay) = fit.apply(a[0], a[1]);
                let (bx, by) = fit.apply(b[0], b[1]);
                let from = (ax.round() as i64, ay.round() as i64);
                let to = (bx.round() as i64, by.round() as i64);
                let n = (to.0 - from.0).abs().max((to.1 - from.1).abs()).max(1) as f64;
                let mut k = 0i64;
                let skip_first = last_end == Some(from);
                scene::bresenham(from, to, |x, y| {
                    let f = k as f64 / n;
                    k += 1;
                    if (skip_first && k == 1) || x < 0 || y < 0 || x >= cw || y >= ch {
                        return;
                    }
                    let t = p.t0 + f * (p.t1 - p.t0);
                    let color = match opts.coloring {
                        Coloring::Single => depth_index(a[2] + f * (b[2] - a[2])),
                        Coloring::ByHeight { .. } => height_index(p, t),
                    };
                    path.points.push(PixelPoint {
                        x: x as u32,
                        y: y as u32,
                        color,
                    });
                });
                last_end = Some(to);
            }
            if !path.points.is_empty() {
                scene.items.push(Primitive::Pixels(path));
            }
        }
    }
    if let (Some(axes), Some(color)) = (&opts.axes, axes_color) {
        let drawn = axes_box(surface, &fit, axes, color)?;
        let mut lines: Vec<[(f64, f64); 2]> = drawn.edges.clone();
        lines.extend(drawn.ticks.iter().map(|t| t.mark));
        match opts.lines {
            LineKind::Hardware => {
                for [a, b] in lines {
                    scene.items.push(Primitive::Polyline(Polyline {
                        points: vec![Point::new(a.0, a.1), Point::new(b.0, b.1)],
                        color,
                        style: LineStyle(0),
                    }));
                }
            }
            LineKind::Software => {
                let (cw, ch) = (i64::from(opts.width), i64::from(opts.height));
                let mut path = PixelPath::default();
                for [a, b] in lines {
                    let r = |p: (f64, f64)| (p.0.round() as i64, p.1.round() as i64);
                    scene::bresenham(r(a), r(b), |x, y| {
                        if x >= 0 && y >= 0 && x < cw && y < ch {
                            path.points.push(PixelPoint {
                                x: x as u32,
                                y: y as u32,
                                color,
                            });
                        }
                    });
                }
                if !path.points.is_empty() {
                    scene.items.push(Primitive::Pixels(path));
                }
            }
        }
        for l in drawn.labels() {
            scene.items.push(Primitive::Text(l.clone()));
        }
    }
    Ok(scene)
}
