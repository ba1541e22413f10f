//! The annotated volume picture of issue 24: the display units through a palette, with a
//! title above and a colour bar beside, as one 4115 [`Scene`] (so `.tek`, `--screen` and the
//! PNG all show the same page).
//!
//! * **Palette.** The raster's indices stay the grey levels 0…255 of [`crate::display`]; the
//!   colour map becomes the palette at t = level/255 ([`palette_color_map`]). Grey is the
//!   report's ramp, so without a palette nothing changes.
//! * **Layout.** The block of picture, bar and labels is centred on the 1280×1024 screen; the
//!   bar ([`BAR_WIDTH`] px, up to 256 px or the picture's height) stands [`BAR_GAP`] px right
//!   of the picture with nice ticks ([`scene::ticks`]) of the values at its ends; the title
//!   ([`TITLE_HEIGHT`] px text) sits above the picture. Lines and text use colour index 255
//!   (the top of the palette: white for grey), the page the colour of level 0.
//! * **PNG.** [`crop_box`] is the block with a [`MARGIN`]: the viewport PNG of an annotated
//!   picture is the direct render of the scene cut to it.

use crate::axes::{PictureGeometry, RasterPlacement, VolumeAxes, WorldLattice, volume_axes};
use crate::display::{DisplayImage, check_fits_screen};
use crate::error::VolumeError;
use crate::model::Orientation;
use scene::font::text_width;
use scene::palette::Palette;
use scene::ticks::{axis_ticks, decimals_for, format_number};
use scene::{
    ColorMap, IndexedRaster, LineStyle, Point, Polyline, Primitive, Rgb8, Scene, TEK4115_HEIGHT,
    TEK4115_WIDTH, TextLabel,
};

/// Width of the colour bar, pixels.
pub const BAR_WIDTH: u32 = 24;
/// Gap between the picture and the colour bar, pixels.
pub const BAR_GAP: u32 = 24;
/// Tallest colour bar, pixels (one row per grey level).
pub const BAR_MAX_HEIGHT: u32 = 256;
/// Height of the colour bar's tick labels, pixels.
pub const LABEL_HEIGHT: f64 = 12.0;
/// Height of the title, pixels.
pub const TITLE_HEIGHT: f64 = 16.0;
/// Gap between the picture and the title, pixels.
pub const TITLE_GAP: u32 = 12;
/// Margin around the annotated block in the PNG, pixels.
pub const MARGIN: u32 = 12;
/// The colour index of lines and text.
pub const INK: u8 = 255;

/// What the colour bar shows: the values at grey level 0 and 255 and their name.
#[derive(Debug, Clone, PartialEq)]
pub struct ColorBar {
    /// The name written above the bar (e.g. `intensity` or the `--color-by` array).
    pub label: String,
    /// The value at the bottom (level 0).
    pub lo: f64,
    /// The value at the top (level 255).
    pub hi: f64,
}

/// The annotations of one picture.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Annotations {
    /// `--palette`: the colours of the grey levels (`None`: the report's grey ramp).
    pub palette: Option<Palette>,
    /// `--title`.
    pub title: Option<String>,
    /// `--colorbar`.
    pub colorbar: Option<ColorBar>,
    /// `--axes`: the lattice's box in the picture's view ([`crate::axes`]).
    pub axes: Option<AxesRequest>,
}

/// What `--axes` needs to know of a picture: where its display units lie in the lattice, how
/// rows and columns go on screen, and the lattice's world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct AxesRequest {
    /// The view the picture was rendered in.
    pub geometry: PictureGeometry,
    /// Where display rows and columns go.
    pub orientation: Orientation,
    /// World coordinates of the rendered lattice.
    pub world: WorldLattice,
}

impl Annotations {
    /// True when the page has anything besides the raster (then the PNG is the cropped page).
    pub fn decorates(&self) -> bool {
        self.title.is_some() || self.colorbar.is_some() || self.axes.is_some()
    }
}

/// The 256-entry colour map of grey level → `palette` colour at t = level/255 (the grey ramp
/// for `None`).
pub fn palette_color_map(palette: Option<&Palette>) -> ColorMap {
    match palette {
        None => crate::display::grey_color_map(),
        Some(p) => {
            let entries: Vec<Rgb8> = (0..256).map(|l| p.at(l as f64 / 255.0)).collect();
            ColorMap::new(entries).unwrap_or_else(|| unreachable!("256 entries fit the map"))
        }
    }
}

/// The viewport image of a picture through a palette without annotations: every display unit
/// a `zoom × zoom` block of its level's colour ([`palette_color_map`]).
pub fn palette_rgb(
    image: &DisplayImage,
    zoom: usize,
    palette: Option<&Palette>,
) -> image::RgbImage {
    let (w, h) = ((image.width * zoom) as u32, (image.height * zoom) as u32);
    if let Some(colors) = image.colors() {
        // a tinted picture: its own colours, full RGB
        return image::RgbImage::from_fn(w, h, |x, y| {
            image::Rgb(colors[(y as usize / zoom) * image.width + x as usize / zoom])
        });
    }
    let map = palette_color_map(palette);
    let levels = image.levels();
    image::RgbImage::from_fn(w, h, |x, y| {
        let l = levels[(y as usize / zoom) * image.width + x as usize / zoom];
        let c = map.get(l);
        image::Rgb([c.r, c.g, c.b])
    })
}

/// The colour indices of a picture's display units, the page's colour map and the index the
/// colour bar draws level l (0…255) with: the grey levels under `palette`'s map, or for a
/// tinted picture its median-cut map ([`crate::quantise`]) with the bar in `palette`'s steps.
pub fn page_raster(
    image: &DisplayImage,
    palette: Option<&Palette>,
) -> (Vec<u8>, ColorMap, fn(u8) -> u8) {
    match image.colors() {
        Some(colors) => {
            let q = crate::quantise::quantise(
                &colors,
                palette.unwrap_or(&crate::tint::DEFAULT_PALETTE),
            );
            (q.indices, q.colors, crate::quantise::bar_index)
        }
        None => (image.levels(), palette_color_map(palette), |l| l),
    }
}

/// The plain page of [`crate::display::to_scene`] (placement kept) with the palette's colour
/// map: what `.tek` and `--screen` show for `--palette` without annotations.
pub fn palette_scene(
    image: &DisplayImage,
    zoom: usize,
    placement: crate::display::Placement,
    palette: Option<&Palette>,
) -> Result<Scene, VolumeError> {
    let mut page = crate::display::to_scene(image, zoom, placement)?;
    let (indices, colors, _) = page_raster(image, palette);
    if image.rgb.is_some()
        && let Some(Primitive::Raster(r)) = page.items.first_mut()
    {
        r.pixels = indices;
    }
    page.colors = colors;
    Ok(page)
}

/// Pixels right of the picture that the colour bar and its labels take (0 without a bar).
fn bar_room(bar: Option<&ColorBar>) -> u32 {
    bar.map_or(0, |b| {
        let (ticks, step) = axis_ticks(b.lo.min(b.hi), b.lo.max(b.hi));
        let d = decimals_for(step);
        let widest = ticks
            .iter()
            .map(|&v| format_number(v, d).len())
            .max()
            .unwrap_or(1);
        let label = text_width(widest, LABEL_HEIGHT).ceil() as u32 + 8;
        let name = text_width(b.label.len(), LABEL_HEIGHT).ceil() as u32;
        BAR_GAP + (BAR_WIDTH + label).max(name)
    })
}

/// Where the title goes, relative to the picture's lower-left corner (x of its first cell,
/// y of its baseline), or `None` without one. It is centred over the picture, [`TITLE_GAP`]
/// above the picture and its axes; a title wider than the picture that would reach into the
/// colour bar's column while standing as low as the bar's name is lifted above that name (a
/// small picture with a long title: the two texts never overlap).
fn title_place(annotations: &Annotations, pw: u32, ph: u32, axes: [u32; 4]) -> Option<(f64, f64)> {
    let title = annotations.title.as_ref()?;
    let [_, _, axes_right, axes_top] = axes;
    let w = text_width(title.len(), TITLE_HEIGHT);
    let x = (f64::from(pw) - w).max(0.0) / 2.0;
    let mut y = f64::from(ph + axes_top + TITLE_GAP);
    if annotations.colorbar.is_some() {
        let bar_x = f64::from(pw + axes_right + BAR_GAP);
        // the bar's name: baseline 8 px above the bar's top row, LABEL_HEIGHT tall
        let name_top = f64::from(ph.clamp(2, BAR_MAX_HEIGHT) - 1) + 8.0 + LABEL_HEIGHT;
        if x + w > bar_x && y < name_top + 4.0 {
            y = name_top + f64::from(TITLE_GAP) / 2.0;
        }
    }
    Some((x, y))
}

/// Pixels above the picture (and its axes) that the title and the bar's name take (0 with
/// neither).
fn title_room(annotations: &Annotations, pw: u32, ph: u32, axes: [u32; 4]) -> u32 {
    let bar_name = annotations.colorbar.is_some() as u32 * (LABEL_HEIGHT as u32 + 8);
    let title = title_place(annotations, pw, ph, axes).map_or(0, |(_, y)| {
        ((y + TITLE_HEIGHT).ceil() as u32).saturating_sub(ph + axes[3])
    });
    title.max(bar_name)
}

fn text(s: &str, x: f64, y: f64, height: f64) -> Primitive {
    Primitive::Text(TextLabel {
        origin: Point::new(x, y),
        height,
        rotation_degrees: 0.0,
        color: INK,
        text: s.to_string(),
    })
}

fn line(points: &[(f64, f64)]) -> Primitive {
    Primitive::Polyline(Polyline {
        points: points.iter().map(|&(x, y)| Point::new(x, y)).collect(),
        color: INK,
        style: LineStyle(0),
    })
}

/// The axes box of a picture whose raster's lower-left corner is at (left, bottom).
fn axes_at(request: &AxesRequest, zoom: usize, left: f64, bottom: f64) -> VolumeAxes {
    let placement = RasterPlacement {
        left,
        bottom,
        zoom: zoom as f64,
        orientation: request.orientation,
    };
    volume_axes(&request.geometry, &placement, &request.world, INK)
}

/// Pixels the axes box and its labels reach beyond the picture: (left, bottom, right, top).
fn axes_room(request: Option<&AxesRequest>, zoom: usize, pw: u32, ph: u32) -> [u32; 4] {
    request.map_or([0; 4], |r| {
        let (x0, y0, x1, y1) = axes_at(r, zoom, 0.0, 0.0).bounds();
        let out = |v: f64| {
            if v.is_finite() {
                v.max(0.0).ceil() as u32
            } else {
                0
            }
        };
        [
            out(-x0),
            out(-y0),
            out(x1 - f64::from(pw)),
            out(y1 - f64::from(ph)),
        ]
    })
}

/// The annotated page and the block it fills (left, bottom, width, height in screen pixels).
pub fn annotated_scene(
    image: &DisplayImage,
    zoom: usize,
    annotations: &Annotations,
) -> Result<(Scene, [u32; 4]), VolumeError> {
    check_fits_screen(image.width, image.height, zoom)?;
    let (pw, ph) = ((image.width * zoom) as u32, (image.height * zoom) as u32);
    let axes = axes_room(annotations.axes.as_ref(), zoom, pw, ph);
    let [axes_left, axes_bottom, axes_right, axes_top] = axes;
    let right = axes_right + bar_room(annotations.colorbar.as_ref());
    let top = axes_top + title_room(annotations, pw, ph, axes);
    let title_w = annotations
        .title
        .as_ref()
        .map_or(0, |t| text_width(t.len(), TITLE_HEIGHT).ceil() as u32);
    let (bw, bh) = (
        (axes_left + pw + right).max(title_w),
        axes_bottom + ph + top,
    );
    if bw > TEK4115_WIDTH || bh > TEK4115_HEIGHT {
        let flags = if annotations.axes.is_some() {
            "--title/--colorbar/--axes"
        } else {
            "--title/--colorbar"
        };
        return Err(VolumeError::Picture(format!(
            "the annotated picture needs {bw}×{bh} pixels; the screen is {TEK4115_WIDTH}×{TEK4115_HEIGHT} (use a smaller --zoom, or leave out {flags})"
        )));
    }
    let block_left = (TEK4115_WIDTH - bw) / 2;
    let block_bottom = (TEK4115_HEIGHT - bh) / 2;
    let (left, bottom) = (block_left + axes_left, block_bottom + axes_bottom);
    let (indices, colors, bar_index) = page_raster(image, annotations.palette.as_ref());
    let mut page = Scene::tek4115(colors);
    let raster = IndexedRaster::new(
        left,
        bottom,
        image.width as u32,
        image.height as u32,
        zoom as u32,
        indices,
    )
    .ok_or_else(|| VolumeError::Picture("an empty picture".into()))?;
    page.items.push(Primitive::Raster(raster));
    if let Some(request) = &annotations.axes {
        let axes = axes_at(request, zoom, f64::from(left), f64::from(bottom));
        page.items.extend(axes.primitives(INK));
    }
    if let (Some(title), Some((x, y))) =
        (&annotations.title, title_place(annotations, pw, ph, axes))
    {
        page.items.push(text(
            title,
            f64::from(left) + x,
            f64::from(bottom) + y,
            TITLE_HEIGHT,
        ));
    }
    if let Some(bar) = &annotations.colorbar {
        push_bar(
            &mut page,
            bar,
            [left + pw + axes_right + BAR_GAP, bottom, ph],
            bar_index,
        );
    }
    Ok((page, [block_left, block_bottom, bw, bh]))
}

/// The colour bar at (x, bottom), as tall as the picture up to [`BAR_MAX_HEIGHT`].
fn push_bar(
    page: &mut Scene,
    bar: &ColorBar,
    [x, bottom, picture_height]: [u32; 3],
    bar_index: fn(u8) -> u8,
) {
    let h = picture_height.clamp(2, BAR_MAX_HEIGHT);
    let pixels: Vec<u8> = (0..h)
        .flat_map(|r| {
            let level = ((h - 1 - r) as f64 / (h - 1) as f64 * 255.0).round() as u8;
            std::iter::repeat_n(bar_index(level), BAR_WIDTH as usize)
        })
        .collect();
    if let Some(r) = IndexedRaster::new(x, bottom, BAR_WIDTH, h, 1, pixels) {
        page.items.push(Primitive::Raster(r));
    }
    let (x0, x1) = (f64::from(x), f64::from(x + BAR_WIDTH));
    let (y0, y1) = (f64::from(bottom), f64::from(bottom + h - 1));
    page.items
        .push(line(&[(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]));
    let (lo, hi) = (bar.lo, bar.hi);
    let (ticks, step) = axis_ticks(lo.min(hi), lo.max(hi));
    let d = decimals_for(step);
    for v in ticks {
        let t = if hi == lo { 0.0 } else { (v - lo) / (hi - lo) };
        // whole pixels, so that the terminal draws the ticks where the direct render does
        let y = (y0 + t * (y1 - y0)).round();
        page.items.push(line(&[(x1, y), (x1 + 4.0, y)]));
        page.items.push(text(
            &format_number(v, d),
            x1 + 8.0,
            y - LABEL_HEIGHT / 2.0,
            LABEL_HEIGHT,
        ));
    }
    page.items
        .push(text(&bar.label, x0, y1 + 8.0, LABEL_HEIGHT));
}

/// The block of [`annotated_scene`] with [`MARGIN`] around it, clipped to the screen, as an
/// image rectangle (x, y from the top, width, height) of the page's direct render.
pub fn crop_box(block: [u32; 4]) -> [u32; 4] {
    let [left, bottom, w, h] = block;
    let x0 = left.saturating_sub(MARGIN);
    let y_bottom = bottom.saturating_sub(MARGIN);
    let x1 = (left + w + MARGIN).min(TEK4115_WIDTH);
    let y_top = (bottom + h + MARGIN).min(TEK4115_HEIGHT);
    [x0, TEK4115_HEIGHT - y_top, x1 - x0, y_top - y_bottom]
}

/// The viewport PNG's image of an annotated picture of `image`: [`annotated_rgb`], except that
/// the display units of a tinted picture keep their full RGB colours wherever the page shows
/// the raster (not where a line or text is drawn over it).
pub fn annotated_picture_rgb(
    image: &DisplayImage,
    scene: &Scene,
    block: [u32; 4],
) -> image::RgbImage {
    let (Some(colors), Some(Primitive::Raster(r))) = (image.colors(), scene.items.first()) else {
        return annotated_rgb(scene, block);
    };
    let [x0, y0, w, h] = crop_box(block);
    let indices = scene.render_indices();
    let page_w = scene.width as usize;
    let zoom = r.pixel_size as usize;
    let (rl, rw, rh) = (
        r.left as usize,
        r.screen_width() as usize,
        r.screen_height() as usize,
    );
    // the raster's top row on the page image (rows from the top)
    let rt = TEK4115_HEIGHT as usize - (r.bottom as usize + rh);
    image::RgbImage::from_fn(w, h, |x, y| {
        let (px, py) = (x0 as usize + x as usize, y0 as usize + y as usize);
        let i = indices[py * page_w + px];
        if (rl..rl + rw).contains(&px) && (rt..rt + rh).contains(&py) {
            let unit = ((py - rt) / zoom) * r.width as usize + (px - rl) / zoom;
            if r.pixels[unit] == i {
                return image::Rgb(colors[unit]);
            }
        }
        let c = scene.colors.get(i);
        image::Rgb([c.r, c.g, c.b])
    })
}

/// The viewport PNG's image of an annotated picture: the page's direct render cut to its block
/// ([`crop_box`]).
pub fn annotated_rgb(scene: &Scene, block: [u32; 4]) -> image::RgbImage {
    let [x, y, w, h] = crop_box(block);
    image::imageops::crop_imm(&scene.render_rgb(), x, y, w, h).to_image()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(w: usize, h: usize) -> DisplayImage {
        DisplayImage {
            width: w,
            height: h,
            intensity: (0..w * h)
                .map(|n| (n % w) as f64 * 255.0 / (w - 1) as f64)
                .collect(),
            rgb: None,
        }
    }

    #[test]
    fn grey_palette_is_the_report_ramp_and_others_follow_the_palette() {
        assert_eq!(palette_color_map(None), crate::display::grey_color_map());
        let v = Palette::by_name("viridis").unwrap();
        let map = palette_color_map(Some(&v));
        assert_eq!(map.get(0), v.at(0.0));
        assert_eq!(map.get(255), v.at(1.0));
    }

    #[test]
    fn the_page_holds_the_picture_bar_and_title_in_its_block() {
        let image = ramp(60, 40);
        let ann = Annotations {
            palette: Palette::by_name("viridis"),
            title: Some("ramp".into()),
            colorbar: Some(ColorBar {
                label: "intensity".into(),
                lo: 0.0,
                hi: 255.0,
            }),
            axes: None,
        };
        let (page, block) = annotated_scene(&image, 3, &ann).unwrap();
        let rgb = annotated_rgb(&page, block);
        let [_, _, w, h] = crop_box(block);
        assert_eq!(rgb.dimensions(), (w, h));
        assert!(w >= 180 + BAR_GAP + BAR_WIDTH && h >= 120 + TITLE_HEIGHT as u32);
        // the picture's left column is level 0, its right column level 255 of the palette
        let v = Palette::by_name("viridis").unwrap();
        let [left, bottom, _, bh] = block;
        let [cx, cy, _, _] = crop_box(block);
        let row = TEK4115_HEIGHT - (bottom + 10) - cy - 1;
        let _ = bh;
        let px = |x: u32| rgb.get_pixel(x - cx, row).0;
        let c0 = v.at(0.0);
        let c1 = v.at(1.0);
        assert_eq!(px(left + 1), [c0.r, c0.g, c0.b]);
        assert_eq!(px(left + 178), [c1.r, c1.g, c1.b]);
        // ink (level 255) somewhere right of the bar: the tick labels
        let ink = (left + 180 + BAR_GAP + BAR_WIDTH + 8..cx + w)
            .any(|x| (0..h).any(|y| rgb.get_pixel(x - cx, y).0 == [c1.r, c1.g, c1.b]));
        assert!(ink);
    }

    /// The text boxes (x0, y0, x1, y1) of a page's labels, in screen pixels.
    fn text_boxes(page: &Scene) -> Vec<(String, [f64; 4])> {
        page.items
            .iter()
            .filter_map(|item| match item {
                Primitive::Text(t) => {
                    let w = text_width(t.text.len(), t.height);
                    let (x, y) = (t.origin.x, t.origin.y);
                    Some((t.text.clone(), [x, y, x + w, y + t.height]))
                }
                _ => None,
            })
            .collect()
    }

    #[test]
    fn the_title_never_overlaps_the_colour_bars_name() {
        let bar = ColorBar {
            label: "intensity".into(),
            lo: 0.0,
            hi: 255.0,
        };
        let mut lifted = 0;
        for (w, h, zoom) in [
            (8, 6, 1),
            (20, 12, 2),
            (30, 30, 3),
            (60, 40, 3),
            (200, 150, 1),
        ] {
            for title in [
                "t",
                "combustor density",
                "a long title over a small picture",
            ] {
                let ann = Annotations {
                    palette: None,
                    title: Some(title.into()),
                    colorbar: Some(bar.clone()),
                    axes: None,
                };
                let (page, [bx, by, bw, bh]) = annotated_scene(&ramp(w, h), zoom, &ann).unwrap();
                let boxes = text_boxes(&page);
                let find = |s: &str| boxes.iter().find(|(t, _)| t == s).unwrap().1;
                let (t, n) = (find(title), find("intensity"));
                let apart = t[2] <= n[0] || n[2] <= t[0] || t[3] <= n[1] || n[3] <= t[1];
                assert!(
                    apart,
                    "{w}×{h} at {zoom}, {title:?}: title {t:?} over name {n:?}"
                );
                // both stay inside the block
                for b in [t, n] {
                    assert!(b[0] >= f64::from(bx) - 0.5 && b[2] <= f64::from(bx + bw) + 0.5);
                    assert!(b[1] >= f64::from(by) - 0.5 && b[3] <= f64::from(by + bh) + 0.5);
                }
                let top = f64::from(by) + (h * zoom) as f64 + f64::from(TITLE_GAP);
                lifted += usize::from(t[1] > top + 1.0);
            }
        }
        // small pictures with long titles are the ones lifted
        assert!(lifted > 0);
    }

    #[test]
    fn palette_viewport_is_the_palette_page_cut_out() {
        let image = ramp(20, 10);
        let v = Palette::by_name("diverging");
        let rgb = palette_rgb(&image, 2, v.as_ref());
        let page = palette_scene(&image, 2, crate::display::Placement::LowerLeft, v.as_ref())
            .unwrap()
            .render_rgb();
        let cut = image::imageops::crop_imm(&page, 0, TEK4115_HEIGHT - 20, 40, 20).to_image();
        assert_eq!(rgb, cut);
    }

    #[test]
    fn too_large_annotated_pictures_are_errors() {
        let image = ramp(420, 300);
        let ann = Annotations {
            colorbar: Some(ColorBar {
                label: "x".into(),
                lo: 0.0,
                hi: 1.0,
            }),
            ..Default::default()
        };
        let e = annotated_scene(&image, 3, &ann).unwrap_err().to_string();
        assert!(e.contains("needs") || e.contains("screen"), "{e}");
    }

    #[test]
    fn the_axes_box_moves_the_picture_inside_a_block_that_holds_its_labels() {
        let image = ramp(60, 40);
        let dims = formats::Dims::new(40, 60, 10).unwrap();
        let axes = AxesRequest {
            geometry: PictureGeometry::Axis {
                dims,
                view: crate::render::ViewAxis::default(),
            },
            orientation: Orientation::IRowsJColumns,
            world: WorldLattice::xyz([0.0; 3], [0.25; 3]),
        };
        let plain = Annotations {
            colorbar: Some(ColorBar {
                label: "grey level".into(),
                lo: 0.0,
                hi: 255.0,
            }),
            ..Default::default()
        };
        let with_axes = Annotations {
            axes: Some(axes),
            ..plain.clone()
        };
        let (page, block) = annotated_scene(&image, 3, &with_axes).unwrap();
        let (_, plain_block) = annotated_scene(&image, 3, &plain).unwrap();
        assert!(block[2] > plain_block[2] && block[3] > plain_block[3]);
        let Primitive::Raster(r) = &page.items[0] else {
            panic!("the raster comes first")
        };
        // the picture's outline is the box's front face, in ink
        let outline = page.items.iter().filter(|p| {
            matches!(p, Primitive::Polyline(l) if l.color == INK && l.points.len() == 2
                && l.points.iter().all(|q| (q.x == f64::from(r.left) || q.x == f64::from(r.left + 180))
                    && (q.y == f64::from(r.bottom) || q.y == f64::from(r.bottom + 120))))
        });
        assert!(outline.count() >= 4);
        // every text label lies inside the block
        let [bl, bb, bw, bh] = block;
        for p in &page.items {
            if let Primitive::Text(t) = p {
                let (x0, y0, x1, y1) = scene::axis_labels::label_box(t, 0.0);
                assert!(
                    x0 >= f64::from(bl) - 1e-9 && x1 <= f64::from(bl + bw) + 1e-9,
                    "{t:?}"
                );
                assert!(
                    y0 >= f64::from(bb) - 1e-9 && y1 <= f64::from(bb + bh) + 1e-9,
                    "{t:?}"
                );
            }
        }
        // world ticks: i (rows, 40 samples 0.25 apart: −0.125 … 9.875) in steps of 2 up to 8,
        // j (columns, 60 samples: … 14.875) in steps of 5 up to 10
        let has = |s: &str| {
            page.items
                .iter()
                .any(|p| matches!(p, Primitive::Text(t) if t.text == s))
        };
        let texts: Vec<&str> = page
            .items
            .iter()
            .filter_map(|p| match p {
                Primitive::Text(t) => Some(t.text.as_str()),
                _ => None,
            })
            .collect();
        assert!(
            has("8.0") && has("10.0") && has("x") && has("y"),
            "{texts:?}"
        );
        assert!(!has("z"), "the view axis has no ticks");
    }
}
