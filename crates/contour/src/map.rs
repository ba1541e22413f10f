//! The contour map as a [`Scene`] (issue 9 §3, §6): the classified map raster, iso-lines, tap
//! markers, planform outline, axes with tick labels in data units, and a colour bar with the
//! level boundaries as numeric tick labels and a title — all scene primitives, with every line
//! vertex and text origin snapped to terminal addresses so the PNG and the 4115 share them.
//!
//! ## Colour map
//! | index | colour |
//! |---|---|
//! | [`BACKGROUND`] = 0 | white page |
//! | [`INK`] = 1 | black: iso-lines, axes, text, markers |
//! | [`NO_DATA`] = 2 | [`scene::palette::no_data_colour`] of the level colours, white and black |
//! | [`FIRST_LEVEL`] + L | level L's palette colour, L = 0..K |
//!
//! so at most [`MAX_LEVELS`] = 253 levels.
//!
//! ## Layout of the decorated map (1280 × 1024, the 4115B screen)
//! The map area's left edge is at pixel [`MAP_LEFT`]; its size is `--size` (default
//! [`DEFAULT_MAP_SIZE`]), at most [`MAX_DECORATED_MAP_SIZE`]. In the planform view the area keeps
//! the wing's aspect ratio inside that size (square display units in physical units). The colour
//! bar stands [`BAR_GAP`] px right of the map, [`BAR_WIDTH`] px wide and as tall as the map; the
//! title is above the map. Vertically the drawing — from the x-axis title ([`BELOW_MAP`] px
//! under the map) to the top of the title ([`ABOVE_MAP`] px over it) — is centred on the page
//! ([`map_bottom`]), so the page keeps equal empty bands above the title and below the axis
//! title whatever the map's height.

use interp::Grid;
use interp::planform::Planform;
use scene::palette::{Palette, no_data_colour};
use scene::{
    ColorMap, IndexedRaster, LineStyle, MAX_COLORS, Point, Polyline, Primitive, Rgb8, Scene,
    TEK4115_HEIGHT, TEK4115_WIDTH, TextLabel,
};

use crate::ContourError;
use crate::classify::{MapArea, Unit, classify_values, sample_area, value_range};
use crate::isolines::isolines;
use crate::labels::{Rect, cut_line, place_labels, text_width};
use crate::levels::Levels;
use crate::ticks::{axis_ticks, decimals_for, format_number};

/// Colour-map index of the page.
pub const BACKGROUND: u8 = 0;
/// Colour-map index of lines and text.
pub const INK: u8 = 1;
/// Colour-map index of "no data".
pub const NO_DATA: u8 = 2;
/// Colour-map index of level 0.
pub const FIRST_LEVEL: u8 = 3;
/// The most levels the colour map holds after the fixed colours.
pub const MAX_LEVELS: usize = MAX_COLORS - FIRST_LEVEL as usize;
/// Map-area size of the decorated map when `--size` is not given.
pub const DEFAULT_MAP_SIZE: (u32, u32) = (720, 720);
/// Size of a `--map-only` PNG when `--size` is not given (issue 9 §6).
pub const DEFAULT_MAP_ONLY_SIZE: (u32, u32) = (450, 450);
/// Left edge of the map area on the screen.
pub const MAP_LEFT: u32 = 150;
/// Room below the map area for the x axis (its ticks, labels and title) and a margin: the map
/// is never lower than this ([`map_bottom`] centres it).
pub const MAP_BOTTOM: u32 = 110;
/// Height of the drawing below the map area: tick marks, labels and the x-axis title.
pub const BELOW_MAP: u32 = TICK_LENGTH as u32 + 20 + 2 * LABEL_HEIGHT as u32;
/// Height of the drawing above the map area: the gap to the title and the title.
pub const ABOVE_MAP: u32 = TITLE_GAP as u32 + TITLE_HEIGHT as u32;
/// Gap between the map and the colour bar.
pub const BAR_GAP: u32 = 50;
/// Width of the colour bar.
pub const BAR_WIDTH: u32 = 28;
/// Room right of the bar for its labels.
const BAR_LABEL_ROOM: u32 = 150;
/// Room above the map for the title.
const TITLE_ROOM: u32 = 70;
/// The largest map area that fits beside the bar on the screen.
pub const MAX_DECORATED_MAP_SIZE: (u32, u32) = (
    TEK4115_WIDTH - MAP_LEFT - BAR_GAP - BAR_WIDTH - BAR_LABEL_ROOM,
    TEK4115_HEIGHT - MAP_BOTTOM - TITLE_ROOM,
);
/// Cell height of tick labels, pixels.
const LABEL_HEIGHT: f64 = 13.0;
/// Cell height of the title, pixels.
const TITLE_HEIGHT: f64 = 22.0;
/// Gap between the top of the map and the title's baseline, pixels.
const TITLE_GAP: f64 = 30.0;
/// Length of tick marks, pixels.
const TICK_LENGTH: f64 = 6.0;
/// Smallest distance between two colour-bar labels, pixels.
const BAR_LABEL_SPACING: f64 = 2.0 * LABEL_HEIGHT;
/// Half size of a tap marker, pixels.
const MARKER_HALF: f64 = 3.0;
/// Cap height of iso-line value labels, pixels (a little smaller than the tick labels, so they
/// fit between neighbouring lines more often).
pub const ISOLINE_LABEL_HEIGHT: f64 = 11.0;

/// How the levels are chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum LevelChoice {
    /// `N` uniform levels over `--range` or the range of the values drawn.
    Count(usize),
    /// Explicit boundaries (`--levels-at`).
    At(Vec<f64>),
}

/// What to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct ContourOptions {
    /// Levels.
    pub levels: LevelChoice,
    /// `--range LO:HI` (uniform levels only).
    pub range: Option<(f64, f64)>,
    /// Palette of the levels.
    pub palette: Palette,
    /// Map area size in display units (= pixels).
    pub size: (u32, u32),
    /// Draw iso-lines at the level boundaries.
    pub isolines: bool,
    /// Label the iso-lines with their values ([`crate::labels`]; implies iso-lines).
    pub isoline_labels: bool,
    /// Tap positions in grid coordinates to mark (empty: none).
    pub taps: Vec<(f64, f64)>,
    /// Draw on the physical planform.
    pub planform: Option<Planform>,
    /// Colour-bar title.
    pub title: String,
    /// x axis title.
    pub x_label: String,
    /// y axis title.
    pub y_label: String,
}

/// A built map.
#[derive(Debug, Clone)]
pub struct ContourMap {
    /// The scene (1280 × 1024 for the decorated map, `W × H` for map-only).
    pub scene: Scene,
    /// The levels used.
    pub levels: Levels,
    /// The display area and the coordinates it covers.
    pub area: MapArea,
    /// Lower-left pixel of the map area in the scene.
    pub origin: (u32, u32),
    /// Every unit's classification, row 0 at the top.
    pub units: Vec<Unit>,
    /// Number of iso-lines drawn (polylines as traced, before any cut under a label).
    pub isoline_count: usize,
    /// The iso-line labels placed (empty without `isoline_labels`).
    pub labels: Vec<crate::labels::IsolineLabel>,
}

impl ContourMap {
    /// Units with no value.
    pub fn no_data_units(&self) -> usize {
        self.units.iter().filter(|u| **u == Unit::NoData).count()
    }
}

/// The colour map of a `k`-level map in `palette` (module docs); `k ≤` [`MAX_LEVELS`].
pub fn colour_map(palette: &Palette, k: usize) -> Result<ColorMap, ContourError> {
    let levels = palette.sample(k);
    let white = Rgb8::grey(255);
    let black = Rgb8::grey(0);
    let mut used = levels.clone();
    used.extend([white, black]);
    let mut entries = vec![white, black, no_data_colour(&used)];
    entries.extend(levels);
    ColorMap::new(entries)
        .ok_or_else(|| ContourError::Levels(format!("{k} levels: at most {MAX_LEVELS}")))
}

fn resolve_levels(values: &[f64], opts: &ContourOptions) -> Result<Levels, ContourError> {
    let levels = match &opts.levels {
        LevelChoice::Count(n) => {
            if *n == 0 {
                return Err(ContourError::Levels(
                    "--levels 0: need at least 1 level".into(),
                ));
            }
            if *n > MAX_LEVELS {
                return Err(ContourError::Levels(format!(
                    "--levels {n}: at most {MAX_LEVELS} (256 colour-map entries minus {FIRST_LEVEL} fixed colours)"
                )));
            }
            let (lo, hi) = match opts.range {
                Some((lo, hi)) => (lo, hi),
                None => {
                    let (lo, hi) = value_range(values).ok_or(ContourError::NoValues)?;
                    // a constant field: one unit around its value
                    if lo == hi {
                        (lo - 0.5, hi + 0.5)
                    } else {
                        (lo, hi)
                    }
                }
            };
            Levels::uniform(lo, hi, *n)
                .map_err(|e| ContourError::Levels(format!("--range: {e}")))?
        }
        LevelChoice::At(b) => {
            let l = Levels::explicit(b.clone())?;
            if l.count() > MAX_LEVELS {
                return Err(ContourError::Levels(format!(
                    "--levels-at: {} levels, at most {MAX_LEVELS}",
                    l.count()
                )));
            }
            l
        }
    };
    Ok(levels)
}

fn raster_pixels(units: &[Unit]) -> Vec<u8> {
    units
        .iter()
        .map(|u| match *u {
            Unit::Level(l) => FIRST_LEVEL + l as u8,
            Unit::NoData => NO_DATA,
            Unit::Outside => BACKGROUND,
        })
        .collect()
}

fn grid_range(fine: &Grid) -> ((f64, f64), (f64, f64)) {
    let (gx, gy) = (fine.x(), fine.y());
    ((gx[0], gx[gx.len() - 1]), (gy[0], gy[gy.len() - 1]))
}

/// The map area: the grid's own rectangle, or the planform's bounding box fitted into `size`
/// with square units.
fn map_area(fine: &Grid, size: (u32, u32), planform: Option<&Planform>) -> MapArea {
    let ((x0, x1), (y0, y1)) = grid_range(fine);
    match planform {
        None => MapArea {
            width: size.0,
            height: size.1,
            x_range: (x0, x1),
            y_range: (y0, y1),
        },
        Some(p) => {
            let o = p.outline((x0, x1), (y0, y1));
            let xs = o.iter().map(|c| c.0);
            let ys = o.iter().map(|c| c.1);
            let (xa, xb) = (
                xs.clone().fold(f64::INFINITY, f64::min),
                xs.fold(f64::NEG_INFINITY, f64::max),
            );
            let (ya, yb) = (
                ys.clone().fold(f64::INFINITY, f64::min),
                ys.fold(f64::NEG_INFINITY, f64::max),
            );
            let scale = (f64::from(size.0) / (xb - xa)).min(f64::from(size.1) / (yb - ya));
            let w = ((xb - xa) * scale).round().clamp(1.0, f64::from(size.0)) as u32;
            let h = ((yb - ya) * scale).round().clamp(1.0, f64::from(size.1)) as u32;
            MapArea {
                width: w,
                height: h,
                x_range: (xa, xa + f64::from(w) / scale),
                y_range: (ya, ya + f64::from(h) / scale),
            }
        }
    }
}

/// Just the map area, `W × H` display units, no decorations (issue 9 §6): a `W × H` scene whose
/// pixel `(c, r)` shows unit `(c, r)` of [`MapArea::centre`] over the grid's range.
pub fn map_only(fine: &Grid, opts: &ContourOptions) -> Result<ContourMap, ContourError> {
    if opts.planform.is_some() {
        return Err(ContourError::Options(
            "--map-only works in the grid's own coordinates, not with --planform".into(),
        ));
    }
    check_size(opts.size, None)?;
    check_grid(fine)?;
    let area = map_area(fine, opts.size, None);
    let values = sample_area(fine, &area, None);
    let levels = resolve_levels(&values, opts)?;
    let units = classify_values(&values, &levels);
    let raster = IndexedRaster::new(0, 0, area.width, area.height, 1, raster_pixels(&units))
        .ok_or_else(|| ContourError::Options("empty map".into()))?;
    let scene = Scene {
        width: area.width,
        height: area.height,
        colors: colour_map(&opts.palette, levels.count())?,
        background: BACKGROUND,
        items: vec![Primitive::Raster(raster)],
    };
    Ok(ContourMap {
        scene,
        levels,
        area,
        origin: (0, 0),
        units,
        isoline_count: 0,
        labels: Vec::new(),
    })
}

/// The largest magnitude of a grid value the map evaluates: the bilinear form and the level
/// formula stay finite below it (a sum of four weighted values, a difference of two).
pub const MAX_VALUE_MAGNITUDE: f64 = 1e300;

/// The grid must span an area, and its values must leave the evaluation finite
/// ([`MAX_VALUE_MAGNITUDE`]): otherwise a clear error, never a wrong picture. [`contour_map`]
/// and [`map_only`] check it; a caller that knows the grid's file checks it first to name it.
pub fn check_grid(fine: &Grid) -> Result<(), ContourError> {
    let ((x0, x1), (y0, y1)) = grid_range(fine);
    if !((x1 - x0).is_finite() && (y1 - y0).is_finite()) || x1 <= x0 || y1 <= y0 {
        return Err(ContourError::Options(format!(
            "the grid spans x {x0}…{x1}, y {y0}…{y1}: a map needs at least two nodes in x and in y, and a finite extent"
        )));
    }
    if let Some((lo, hi)) = fine.z_range() {
        let m = lo.abs().max(hi.abs());
        if m > MAX_VALUE_MAGNITUDE {
            return Err(ContourError::Options(format!(
                "the grid's values reach {m:e}: beyond {MAX_VALUE_MAGNITUDE:e} the map's evaluation would overflow; rescale the data"
            )));
        }
    }
    Ok(())
}

fn check_size(size: (u32, u32), max: Option<(u32, u32)>) -> Result<(), ContourError> {
    if size.0 == 0 || size.1 == 0 {
        return Err(ContourError::Options(format!(
            "--size {}x{}: both sides must be at least 1",
            size.0, size.1
        )));
    }
    if let Some(m) = max
        && (size.0 > m.0 || size.1 > m.1)
    {
        return Err(ContourError::Options(format!(
            "--size {}x{}: the decorated map must fit {}x{} beside its colour bar on the 1280x1024 screen (use --map-only for larger maps)",
            size.0, size.1, m.0, m.1
        )));
    }
    if u64::from(size.0) * u64::from(size.1) > 1 << 26 {
        return Err(ContourError::Options(format!(
            "--size {}x{}: at most 2^26 display units",
            size.0, size.1
        )));
    }
    Ok(())
}

struct Builder {
    items: Vec<Primitive>,
}

impl Builder {
    fn line(&mut self, pts: &[(f64, f64)]) {
        self.items.push(Primitive::Polyline(Polyline {
            points: pts.iter().map(|&(x, y)| Point::new(x, y)).collect(),
            color: INK,
            style: LineStyle(0),
        }));
    }
    fn text(&mut self, s: &str, x: f64, y: f64, h: f64, rot: f64) {
        self.items.push(Primitive::Text(TextLabel {
            origin: Point::new(x, y),
            height: h,
            rotation_degrees: rot,
            color: INK,
            text: s.into(),
        }));
    }
}

/// The bottom edge of a decorated map `height` px tall: the drawing from the x-axis title to the
/// top of the title centred on the 1024-px page (module docs).
pub fn map_bottom(height: u32) -> u32 {
    let drawing = BELOW_MAP + height + ABOVE_MAP;
    TEK4115_HEIGHT.saturating_sub(drawing) / 2 + BELOW_MAP
}

/// The decorated map on a 1280 × 1024 page (module docs).
pub fn contour_map(fine: &Grid, opts: &ContourOptions) -> Result<ContourMap, ContourError> {
    check_size(opts.size, Some(MAX_DECORATED_MAP_SIZE))?;
    check_grid(fine)?;
    let planform = opts.planform.as_ref();
    let area = map_area(fine, opts.size, planform);
    let values = sample_area(fine, &area, planform);
    let levels = resolve_levels(&values, opts)?;
    let units = classify_values(&values, &levels);
    let (left, bottom) = (MAP_LEFT, map_bottom(area.height));
    let (lf, bf) = (f64::from(left), f64::from(bottom));
    let (wf, hf) = (f64::from(area.width), f64::from(area.height));
    let to_px = |x: f64, y: f64| {
        (
            lf + (x - area.x_range.0) / (area.x_range.1 - area.x_range.0) * wf,
            bf + (y - area.y_range.0) / (area.y_range.1 - area.y_range.0) * hf,
        )
    };
    let grid_to_px = |x: f64, y: f64| match planform {
        None => to_px(x, y),
        Some(p) => {
            let (px, py) = p.to_physical(x, y);
            to_px(px, py)
        }
    };
    let mut b = Builder { items: Vec::new() };
    let raster = IndexedRaster::new(
        left,
        bottom,
        area.width,
        area.height,
        1,
        raster_pixels(&units),
    )
    .ok_or_else(|| ContourError::Options("empty map".into()))?;
    b.items.push(Primitive::Raster(raster));

    // colour-bar geometry and label decimals (the iso-line labels use the bar's)
    let k = levels.count();
    let bar_left = left + area.width + BAR_GAP;
    let (bl, br) = (f64::from(bar_left), f64::from(bar_left + BAR_WIDTH));
    let level_px = hf / k as f64;
    let every = (BAR_LABEL_SPACING / level_px).ceil().max(1.0) as usize;
    let step = match &levels {
        Levels::Uniform { lo, hi, count } => (hi - lo) / *count as f64,
        Levels::Explicit(v) => v
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min),
    };
    let bd = decimals_for(step * every as f64).max(decimals_for(step).min(3));

    // iso-lines at the interior level boundaries, labelled on request
    let bounds = levels.boundaries();
    let mut traced: Vec<(Vec<(f64, f64)>, String)> = Vec::new();
    if opts.isolines || opts.isoline_labels {
        for &t in &bounds[1..bounds.len() - 1] {
            for line in isolines(fine, t) {
                let pts: Vec<(f64, f64)> = line.iter().map(|&(x, y)| grid_to_px(x, y)).collect();
                traced.push((pts, format_number(t, bd)));
            }
        }
    }
    let isoline_count = traced.len();
    let ((gx0, gx1), (gy0, gy1)) = grid_range(fine);
    let labels = if opts.isoline_labels {
        let allowed: Vec<(f64, f64)> = match planform {
            None => vec![(lf, bf), (lf + wf, bf), (lf + wf, bf + hf), (lf, bf + hf)],
            Some(p) => p
                .outline((gx0, gx1), (gy0, gy1))
                .iter()
                .map(|&(x, y)| to_px(x, y))
                .collect(),
        };
        let mut avoid = vec![Rect {
            x0: bl,
            y0: bf,
            x1: br,
            y1: bf + hf,
        }];
        for &(x, y) in &opts.taps {
            if x >= gx0 && x <= gx1 && y >= gy0 && y <= gy1 {
                let (px, py) = grid_to_px(x, y);
                avoid.push(Rect {
                    x0: px - MARKER_HALF,
                    y0: py - MARKER_HALF,
                    x1: px + MARKER_HALF,
                    y1: py + MARKER_HALF,
                });
            }
        }
        place_labels(&traced, ISOLINE_LABEL_HEIGHT, &allowed, &avoid)
    } else {
        Vec::new()
    };
    for (i, (pts, _)) in traced.iter().enumerate() {
        let gaps: Vec<(f64, f64)> = labels
            .iter()
            .filter(|l| l.line == i)
            .map(|l| l.gap)
            .collect();
        if gaps.is_empty() {
            b.line(pts);
        } else {
            for piece in cut_line(pts, &gaps) {
                b.line(&piece);
            }
        }
    }
    for l in &labels {
        b.text(
            &l.text,
            l.origin.0,
            l.origin.1,
            ISOLINE_LABEL_HEIGHT,
            l.rotation_degrees,
        );
    }
    // tap markers
    for &(x, y) in &opts.taps {
        if !(x >= gx0 && x <= gx1 && y >= gy0 && y <= gy1) {
            continue;
        }
        let (px, py) = grid_to_px(x, y);
        b.line(&[(px - MARKER_HALF, py), (px + MARKER_HALF, py)]);
        b.line(&[(px, py - MARKER_HALF), (px, py + MARKER_HALF)]);
    }
    // frame or planform outline, and axes
    let (r, t) = (lf + wf, bf + hf);
    match planform {
        None => b.line(&[(lf, bf), (r, bf), (r, t), (lf, t), (lf, bf)]),
        Some(p) => {
            let mut o: Vec<(f64, f64)> = p
                .outline((gx0, gx1), (gy0, gy1))
                .iter()
                .map(|&(x, y)| to_px(x, y))
                .collect();
            o.push(o[0]);
            b.line(&o);
            b.line(&[(lf, t), (lf, bf), (r, bf)]);
        }
    }
    let (xt, xstep) = axis_ticks(area.x_range.0, area.x_range.1);
    let xd = decimals_for(xstep);
    for v in xt {
        let (px, _) = to_px(v, area.y_range.0);
        b.line(&[(px, bf), (px, bf - TICK_LENGTH)]);
        let s = format_number(v, xd);
        b.text(
            &s,
            px - text_width(s.len(), LABEL_HEIGHT) / 2.0,
            bf - TICK_LENGTH - 6.0 - LABEL_HEIGHT,
            LABEL_HEIGHT,
            0.0,
        );
    }
    let (yt, ystep) = axis_ticks(area.y_range.0, area.y_range.1);
    let yd = decimals_for(ystep);
    let mut widest = 0.0f64;
    for v in yt {
        let (_, py) = to_px(area.x_range.0, v);
        b.line(&[(lf, py), (lf - TICK_LENGTH, py)]);
        let s = format_number(v, yd);
        let w = text_width(s.len(), LABEL_HEIGHT);
        widest = widest.max(w);
        b.text(
            &s,
            lf - TICK_LENGTH - 6.0 - w,
            py - LABEL_HEIGHT / 2.0,
            LABEL_HEIGHT,
            0.0,
        );
    }
    let xl = &opts.x_label;
    b.text(
        xl,
        lf + wf / 2.0 - text_width(xl.len(), LABEL_HEIGHT) / 2.0,
        bf - TICK_LENGTH - 20.0 - 2.0 * LABEL_HEIGHT,
        LABEL_HEIGHT,
        0.0,
    );
    let yl = &opts.y_label;
    b.text(
        yl,
        lf - TICK_LENGTH - 24.0 - widest,
        bf + hf / 2.0 - text_width(yl.len(), LABEL_HEIGHT) / 2.0,
        LABEL_HEIGHT,
        90.0,
    );

    // colour bar: a raster of the levels, bottom = level 0, with its boundaries labelled
    let bar_h = area.height;
    let bar_px: Vec<u8> = (0..bar_h)
        .flat_map(|row| {
            let from_bottom = u64::from(bar_h - 1 - row);
            let l = (from_bottom * k as u64 / u64::from(bar_h)) as u8;
            std::iter::repeat_n(FIRST_LEVEL + l, BAR_WIDTH as usize)
        })
        .collect();
    if let Some(bar) = IndexedRaster::new(bar_left, bottom, BAR_WIDTH, bar_h, 1, bar_px) {
        b.items.push(Primitive::Raster(bar));
    }
    b.line(&[(bl, bf), (br, bf), (br, t), (bl, t), (bl, bf)]);
    for (i, &v) in bounds.iter().enumerate() {
        if i % every != 0 && i != k {
            continue;
        }
        if i == k && k % every != 0 && (k % every) as f64 * level_px < BAR_LABEL_SPACING {
            continue; // too close to the previous label
        }
        let py = bf + (i as f64 * level_px).round();
        b.line(&[(br, py), (br + TICK_LENGTH, py)]);
        b.text(
            &format_number(v, bd),
            br + TICK_LENGTH + 6.0,
            py - LABEL_HEIGHT / 2.0,
            LABEL_HEIGHT,
            0.0,
        );
    }
    // title above the map, and a no-data swatch above the bar when some units have no value
    b.text(&opts.title, lf, t + TITLE_GAP, TITLE_HEIGHT, 0.0);
    if units.contains(&Unit::NoData) {
        let (sb, st) = (t + 14.0, t + 14.0 + LABEL_HEIGHT);
        b.items.push(Primitive::Panel(scene::Panel {
            points: vec![
                Point::new(bl, sb),
                Point::new(br, sb),
                Point::new(br, st),
                Point::new(bl, st),
            ],
            fill: NO_DATA,
            outline: Some(INK),
        }));
        b.text("no data", br + TICK_LENGTH + 6.0, sb, LABEL_HEIGHT, 0.0);
    }
    let mut scene = Scene::tek4115(colour_map(&opts.palette, k)?);
    scene.background = BACKGROUND;
    scene.items = b.items;
    scene.snap_to_terminal_addresses();
    Ok(ContourMap {
        scene,
        levels,
        area,
        origin: (left, bottom),
        units,
        isoline_count,
        labels,
    })
}
