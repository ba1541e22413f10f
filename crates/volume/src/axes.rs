//! The axes box of a volume picture (issue 24 §5, `--axes`): the lattice's bounding box drawn
//! over the picture in the view it was rendered with, its edges behind the volume dashed, and
//! world-coordinate ticks along three of its outline edges.
//!
//! * **Geometry.** [`PictureGeometry`] says where the display units of a picture lie in the
//!   lattice: an axis view ([`ViewAxis`], the cyclic display frame of `render::frame`, u
//!   mirrored and the eye at the far end when reversed) or a turned view ([`ViewGrid`], rows
//!   along U and columns along V from the least corner, `ray_spacing · h` apart). A point of
//!   index space (voxel (i, j, k) is the cube [i, i+1] × [j, j+1] × [k, k+1], as in
//!   `crate::view`) maps to continuous display coordinates (row, column); the picture's
//!   [`Orientation`] then puts rows and columns on screen exactly as
//!   [`crate::display::DisplayImage::from_rendering`] does.
//! * **World coordinates.** [`WorldLattice`]: sample (i, j, k) sits at origin + (i, j, k)∘spacing
//!   (VTK's image data, a resampled PLOT3D lattice, or index space for raw input). The box is
//!   the cubes' extent, world origin − ½·spacing to origin + (n − ½)·spacing on each axis, so
//!   the tick of a sample's coordinate passes through the centre of its display unit.
//! * **Edges.** The 12 box edges; an edge is *front* when one of its two faces faces the eye
//!   (outward normal · toward-eye > 0), else it lies behind the volume and is drawn dashed
//!   ([`DASH`] px on, [`GAP`] px off, as separate short vectors, so the PNG, the `.tek` stream
//!   and the emulator show the same dashes). Edges seen end-on (under 1 px long, the view axis
//!   of an axis view) are left out.
//! * **Ticks.** For each axis whose edges are at least [`MIN_TICK_EDGE`] px long on screen: the
//!   one of its four edges lowest on screen when it runs more across than up, else the one
//!   leftmost; ticks point away from the box's projected centre, perpendicular to the edge.
//!   Values are nice 1-2-5 steps of the world range ([`scene::ticks::axis_ticks`]); the
//!   placement and overlap rules are [`scene::axis_labels`]'s (shared with the mesh's box).
//!   Titles are the axis names of the [`WorldLattice`].

use crate::model::Orientation;
use crate::render::{Axis, ViewAxis, display_shape};
use crate::view::ViewGrid;
use formats::Dims;
use glam::DVec3;
use scene::axis_labels::{AxisEdge, AxisTick, label_axes};
use scene::ticks::{axis_ticks, decimals_for};
use scene::{LineStyle, Point, Polyline, Primitive, TextLabel};

/// Length of a dash of a hidden edge, pixels.
pub const DASH: f64 = 6.0;
/// Gap between the dashes of a hidden edge, pixels.
pub const GAP: f64 = 4.0;
/// Shortest edge on screen that carries ticks, pixels.
pub const MIN_TICK_EDGE: f64 = 16.0;
/// Cap height of tick labels and axis titles, pixels.
pub const TEXT_HEIGHT: f64 = 12.0;

/// World coordinates of a lattice: sample (i, j, k) at `origin + (i, j, k)∘spacing`.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldLattice {
    /// World position of sample (0, 0, 0).
    pub origin: [f64; 3],
    /// World distance between neighbouring samples along i, j, k.
    pub spacing: [f64; 3],
    /// Axis titles along i, j, k.
    pub names: [String; 3],
}

impl WorldLattice {
    /// Index space: sample (i, j, k) at (i, j, k), axes titled `i`, `j`, `k` (raw input, the
    /// synthetic plume).
    pub fn index_space() -> Self {
        Self {
            origin: [0.0; 3],
            spacing: [1.0; 3],
            names: ["i".into(), "j".into(), "k".into()],
        }
    }

    /// A lattice of world `origin` and `spacing` with axes titled `x`, `y`, `z`.
    pub fn xyz(origin: [f64; 3], spacing: [f64; 3]) -> Self {
        Self {
            origin,
            spacing,
            names: ["x".into(), "y".into(), "z".into()],
        }
    }

    /// The lattice after packing `pack` samples into one along every axis (the packed sample
    /// m covers samples m·pack … m·pack + pack − 1, centred at (m + ½)·pack − ½).
    pub fn packed(&self, pack: usize) -> Self {
        let p = pack.max(1) as f64;
        let mut w = self.clone();
        for a in 0..3 {
            w.origin[a] = self.origin[a] + 0.5 * (p - 1.0) * self.spacing[a];
            w.spacing[a] = self.spacing[a] * p;
        }
        w
    }

    /// The same box sampled node on node by `to` points instead of `from` along each axis (a
    /// trilinear resampling or upsampling keeps the first and last samples where they were):
    /// spacing × (from − 1)/(to − 1).
    pub fn resampled(&self, from: Dims, to: Dims) -> Self {
        let mut w = self.clone();
        let (f, t) = (from.tuple(), to.tuple());
        for (a, (f, t)) in [(f.0, t.0), (f.1, t.1), (f.2, t.2)].into_iter().enumerate() {
            if f > 1 && t > 1 {
                w.spacing[a] = self.spacing[a] * (f - 1) as f64 / (t - 1) as f64;
            }
        }
        w
    }

    /// World coordinate along axis `a` of the index-space coordinate `c` (cube edges at
    /// integers, sample centres at halves).
    pub fn world(&self, a: usize, c: f64) -> f64 {
        self.origin[a] + (c - 0.5) * self.spacing[a]
    }
}

/// The lattice a picture is rendered from, with its world coordinates: what `--axes` labels.
#[derive(Debug, Clone, PartialEq)]
pub struct AxesLattice {
    /// The rendered lattice (after packing, resampling and upsampling).
    pub dims: Dims,
    /// Its world coordinates.
    pub world: WorldLattice,
}

/// Where a picture's display units lie in the lattice (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PictureGeometry {
    /// The streamed renderer's view along a lattice axis, over a lattice of `dims`.
    Axis {
        /// The rendered lattice.
        dims: Dims,
        /// The axis and direction.
        view: ViewAxis,
    },
    /// A turned view.
    Rotated(ViewGrid),
}

impl PictureGeometry {
    /// The rendered lattice.
    pub fn dims(&self) -> Dims {
        match self {
            Self::Axis { dims, .. } => *dims,
            Self::Rotated(g) => g.dims,
        }
    }

    /// (rows, columns) of the rendering.
    pub fn shape(&self) -> (usize, usize) {
        match self {
            Self::Axis { dims, view } => {
                let (r, c, _) = display_shape(*dims, *view);
                (r, c)
            }
            Self::Rotated(g) => (g.rows, g.cols),
        }
    }

    /// Continuous (row, column) of the index-space point `c`.
    pub fn row_col(&self, c: DVec3) -> (f64, f64) {
        match self {
            Self::Axis { dims, view } => {
                let (rows, _, _) = display_shape(*dims, *view);
                let (u, v) = match view.axis {
                    Axis::Z => (c.x, c.y),
                    Axis::X => (c.y, c.z),
                    Axis::Y => (c.z, c.x),
                };
                let u = if view.reversed { rows as f64 - u } else { u };
                (u, v)
            }
            Self::Rotated(g) => {
                let p = c * g.spacing;
                (
                    (p.dot(g.u) - g.min.x) / g.step,
                    (p.dot(g.v) - g.min.y) / g.step,
                )
            }
        }
    }

    /// The direction from the volume toward the eye, in index-space axes (only its signs per
    /// axis matter for which faces face the eye).
    pub fn toward_eye(&self) -> DVec3 {
        match self {
            Self::Axis { view, .. } => {
                let along = match view.axis {
                    Axis::X => DVec3::X,
                    Axis::Y => DVec3::Y,
                    Axis::Z => DVec3::Z,
                };
                if view.reversed { along } else { -along }
            }
            Self::Rotated(g) => -g.w,
        }
    }
}

/// Where the picture's raster sits on the page: its lower-left corner, pixels per display
/// unit, and the arrangement of rows and columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RasterPlacement {
    /// Left edge, screen pixels.
    pub left: f64,
    /// Bottom edge, screen pixels (y up).
    pub bottom: f64,
    /// Pixels per display unit.
    pub zoom: f64,
    /// Where display rows and columns go.
    pub orientation: Orientation,
}

impl RasterPlacement {
    /// Screen pixel (x, y up) of continuous display coordinates (row, column) of a rendering
    /// of `rows × cols`.
    pub fn pixel(&self, (row, col): (f64, f64), (rows, cols): (usize, usize)) -> (f64, f64) {
        let (x, y_top, height) = match self.orientation {
            Orientation::IRowsJColumns => (col, row, rows as f64),
            Orientation::IRightJUp => (row, cols as f64 - col, cols as f64),
        };
        (
            self.left + x * self.zoom,
            self.bottom + (height - y_top) * self.zoom,
        )
    }
}

/// The drawn axes box, in screen pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct VolumeAxes {
    /// Edges with a face toward the eye, solid.
    pub front_edges: Vec<[(f64, f64); 2]>,
    /// Edges behind the volume (drawn dashed).
    pub back_edges: Vec<[(f64, f64); 2]>,
    /// Ticks of the axes that carry them, with their labels.
    pub ticks: Vec<AxisTick>,
    /// Axis titles that were kept.
    pub titles: Vec<TextLabel>,
}

/// Corner `n` of the index-space box of `dims`: bit 0 → i, bit 1 → j, bit 2 → k.
fn corner(dims: Dims, n: usize) -> DVec3 {
    DVec3::new(
        if n & 1 == 0 { 0.0 } else { dims.nx as f64 },
        if n & 2 == 0 { 0.0 } else { dims.ny as f64 },
        if n & 4 == 0 { 0.0 } else { dims.nz as f64 },
    )
}

/// The axes box of a picture of `geometry` placed at `placement`, in `world` coordinates;
/// lines and text get colour index `color` (module docs).
pub fn volume_axes(
    geometry: &PictureGeometry,
    placement: &RasterPlacement,
    world: &WorldLattice,
    color: u8,
) -> VolumeAxes {
    let dims = geometry.dims();
    let shape = geometry.shape();
    let px = |c: DVec3| placement.pixel(geometry.row_col(c), shape);
    let eye = geometry.toward_eye();
    let eps = 1e-12;
    let corners: [(f64, f64); 8] = std::array::from_fn(|n| px(corner(dims, n)));
    let centre = corners
        .iter()
        .fold((0.0, 0.0), |s, p| (s.0 + p.0 / 8.0, s.1 + p.1 / 8.0));

    let mut front_edges = Vec::new();
    let mut back_edges = Vec::new();
    // (axis, the corner at its low end) of the four edges along each axis
    let mut along: [Vec<usize>; 3] = Default::default();
    for (a, edges) in along.iter_mut().enumerate() {
        for n in (0..8usize).filter(|n| n & (1 << a) == 0) {
            edges.push(n);
            let (p, q) = (corners[n], corners[n | 1 << a]);
            if (q.0 - p.0).hypot(q.1 - p.1) < 1.0 {
                continue;
            }
            // the two faces through the edge: the other axes, on this corner's side
            let front = (0..3).filter(|&b| b != a).any(|b| {
                let outward = if n & (1 << b) == 0 { -1.0 } else { 1.0 };
                outward * eye[b] > eps
            });
            if front {
                front_edges.push([p, q]);
            } else {
                back_edges.push([p, q]);
            }
        }
    }

    let mut edges = Vec::new();
    for (a, lows) in along.iter().enumerate() {
        let ends = |n: usize| (corners[n], corners[n | 1 << a]);
        let (p, q) = ends(lows[0]);
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let len = dx.hypot(dy);
        if len < MIN_TICK_EDGE {
            continue;
        }
        let across = dx.abs() >= dy.abs();
        let mid = |n: usize| {
            let (p, q) = ends(n);
            (0.5 * (p.0 + q.0), 0.5 * (p.1 + q.1))
        };
        // lowest (across) or leftmost (up), ties to the first
        let score = |n: usize| if across { mid(n).1 } else { mid(n).0 };
        let n = lows.iter().copied().fold(lows[0], |best, n| {
            if score(n) < score(best) - 1e-9 {
                n
            } else {
                best
            }
        });
        let (p, q) = ends(n);
        let m = mid(n);
        let mut out = (-dy / len, dx / len);
        if (m.0 - centre.0) * out.0 + (m.1 - centre.1) * out.1 < 0.0 {
            out = (-out.0, -out.1);
        }
        let (lo, hi) = (
            world.world(a, 0.0),
            world.world(a, dims_along(dims, a) as f64),
        );
        let (wlo, whi) = (lo.min(hi), lo.max(hi));
        let (values, step) = axis_ticks(wlo, whi);
        let at = move |v: f64| {
            let t = if hi == lo { 0.0 } else { (v - lo) / (hi - lo) };
            (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1))
        };
        edges.push(AxisEdge {
            values,
            decimals: decimals_for(step),
            at: Box::new(at),
            outward: out,
            range: (wlo, whi),
            title: world.names[a].clone(),
        });
    }
    let (ticks, titles) = label_axes(&edges, TEXT_HEIGHT, color);
    VolumeAxes {
        front_edges,
        back_edges,
        ticks,
        titles,
    }
}

fn dims_along(dims: Dims, a: usize) -> usize {
    [dims.nx, dims.ny, dims.nz][a]
}

/// The dashes of the segment p–q: [`DASH`] px on, [`GAP`] px off, from p.
pub fn dashes(p: (f64, f64), q: (f64, f64)) -> Vec<[(f64, f64); 2]> {
    let len = (q.0 - p.0).hypot(q.1 - p.1);
    let mut out = Vec::new();
    let mut s = 0.0;
    while s < len {
        let e = (s + DASH).min(len);
        let at = |t: f64| (p.0 + (q.0 - p.0) * t / len, p.1 + (q.1 - p.1) * t / len);
        out.push([at(s), at(e)]);
        s += DASH + GAP;
    }
    out
}

impl VolumeAxes {
    /// The box as scene primitives in colour index `color`: dashed back edges first, then the
    /// front edges, tick marks and labels. Line ends are rounded to whole pixels, so the
    /// direct render and the terminal (which maps pixels to its 4096-unit space and back)
    /// draw the same pixels.
    pub fn primitives(&self, color: u8) -> Vec<Primitive> {
        let seg = |[p, q]: [(f64, f64); 2]| {
            Primitive::Polyline(Polyline {
                points: vec![
                    Point::new(p.0.round(), p.1.round()),
                    Point::new(q.0.round(), q.1.round()),
                ],
                color,
                style: LineStyle(0),
            })
        };
        let mut out: Vec<Primitive> = self
            .back_edges
            .iter()
            .flat_map(|&[p, q]| dashes(p, q))
            .map(seg)
            .collect();
        out.extend(self.front_edges.iter().copied().map(seg));
        out.extend(self.ticks.iter().map(|t| seg(t.mark)));
        out.extend(
            self.ticks
                .iter()
                .filter_map(|t| t.label.clone())
                .chain(self.titles.iter().cloned())
                .map(Primitive::Text),
        );
        out
    }

    /// The pixel bounds (x0, y0, x1, y1) of everything drawn, labels included.
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        let mut b = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        let mut add = |x: f64, y: f64| b = (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y));
        for [p, q] in self
            .front_edges
            .iter()
            .chain(&self.back_edges)
            .chain(self.ticks.iter().map(|t| &t.mark))
        {
            add(p.0, p.1);
            add(q.0, q.1);
        }
        for l in self
            .ticks
            .iter()
            .filter_map(|t| t.label.as_ref())
            .chain(&self.titles)
        {
            let (x0, y0, x1, y1) = scene::axis_labels::label_box(l, 0.0);
            add(x0, y0);
            add(x1, y1);
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::{Rotation, ViewSetup};

    fn place(orientation: Orientation) -> RasterPlacement {
        RasterPlacement {
            left: 100.0,
            bottom: 50.0,
            zoom: 2.0,
            orientation,
        }
    }

    #[test]
    fn an_axis_view_draws_the_picture_outline_with_i_and_j_ticks() {
        let dims = Dims::new(40, 30, 20).unwrap();
        let geometry = PictureGeometry::Axis {
            dims,
            view: ViewAxis::default(),
        };
        // rows follow i (40 rows, 80 px tall), columns follow j (30 columns, 60 px wide)
        let axes = volume_axes(
            &geometry,
            &place(Orientation::IRowsJColumns),
            &WorldLattice::index_space(),
            255,
        );
        // 8 edges in the picture plane, 4 of the front face (k = 0 faces the eye), 4 behind
        assert_eq!(axes.front_edges.len(), 4);
        assert_eq!(axes.back_edges.len(), 4);
        for [p, q] in &axes.front_edges {
            for (x, y) in [p, q] {
                assert!(*x == 100.0 || *x == 160.0, "{x}");
                assert!(*y == 50.0 || *y == 130.0, "{y}");
            }
        }
        // i runs down the picture (ticks on the left), j across (ticks at the bottom)
        let i_ticks: Vec<&AxisTick> = axes.ticks.iter().filter(|t| t.axis == 0).collect();
        let j_ticks: Vec<&AxisTick> = axes.ticks.iter().filter(|t| t.axis == 1).collect();
        assert!(
            i_ticks
                .iter()
                .all(|t| t.at.0 == 100.0 && t.mark[1].0 < 100.0)
        );
        assert!(j_ticks.iter().all(|t| t.at.1 == 50.0 && t.mark[1].1 < 50.0));
        // sample i = 10 at the centre of row 10: 10.5 units below the top
        let t10 = i_ticks
            .iter()
            .find(|t| t.value == 10.0)
            .expect("a tick at i = 10");
        assert!((t10.at.1 - (130.0 - 10.5 * 2.0)).abs() < 1e-9);
        assert!(axes.titles.iter().any(|t| t.text == "i"));
        assert!(axes.titles.iter().any(|t| t.text == "j"));
        let b = axes.bounds();
        assert!(b.0 < 100.0 && b.1 < 50.0 && b.2 >= 160.0 && b.3 >= 130.0);
    }

    #[test]
    fn orientations_and_reversal_move_the_box_as_the_display_does() {
        let dims = Dims::new(40, 30, 20).unwrap();
        let fwd = PictureGeometry::Axis {
            dims,
            view: ViewAxis::default(),
        };
        // i right, j up: voxel (i, j) at column i, row from the bottom j
        let p = place(Orientation::IRightJUp);
        let (x, y) = p.pixel(fwd.row_col(DVec3::new(3.5, 7.5, 0.0)), fwd.shape());
        assert_eq!((x, y), (100.0 + 3.5 * 2.0, 50.0 + 7.5 * 2.0));
        // looking from the far end mirrors the rows
        let rev = PictureGeometry::Axis {
            dims,
            view: ViewAxis {
                axis: Axis::Z,
                reversed: true,
            },
        };
        assert_eq!(rev.row_col(DVec3::new(3.5, 7.5, 0.0)), (36.5, 7.5));
        assert_eq!(rev.toward_eye(), DVec3::Z);
    }

    #[test]
    fn a_turned_view_dashes_the_three_edges_behind_the_volume() {
        let dims = Dims::new(32, 32, 32).unwrap();
        let setup = ViewSetup {
            rotation: Rotation {
                yaw: 35.0,
                pitch: 25.0,
                roll: 0.0,
            },
            ..Default::default()
        };
        let grid = ViewGrid::new(dims, &setup).unwrap();
        let geometry = PictureGeometry::Rotated(grid);
        let axes = volume_axes(
            &geometry,
            &place(Orientation::IRowsJColumns),
            &WorldLattice::xyz([0.0; 3], [0.5; 3]),
            255,
        );
        // a general view: three faces toward the eye, the three edges of the far corner behind
        assert_eq!(axes.front_edges.len(), 9);
        assert_eq!(axes.back_edges.len(), 3);
        // … which meet at the corner farthest from the eye
        let far = (0..8)
            .min_by(|&a, &b| {
                let d = |n| (corner(dims, n) * grid.spacing).dot(-grid.w);
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let p = place(Orientation::IRowsJColumns);
        let far_px = p.pixel(geometry.row_col(corner(dims, far)), geometry.shape());
        for [a, b] in &axes.back_edges {
            assert!(
                *a == far_px || *b == far_px,
                "{a:?}–{b:?} misses {far_px:?}"
            );
        }
        // every corner lies inside the picture's raster (the grid covers the turned box)
        let (w, h) = (grid.cols as f64 * 2.0, grid.rows as f64 * 2.0);
        for [p, q] in axes.front_edges.iter().chain(&axes.back_edges) {
            for (x, y) in [p, q] {
                assert!(*x >= 100.0 - 1e-9 && *x <= 100.0 + w + 1e-9);
                assert!(*y >= 50.0 - 1e-9 && *y <= 50.0 + h + 1e-9);
            }
        }
        // world ticks: 0 … 16 (32 samples 0.5 apart, box from −0.25 to 15.75)
        assert!(
            axes.ticks
                .iter()
                .all(|t| t.value >= -0.25 && t.value <= 15.75)
        );
        assert_eq!(
            (0..3)
                .filter(|&a| axes.ticks.iter().any(|t| t.axis == a))
                .count(),
            3
        );
        // marks point away from the box
        let centre = (100.0 + w / 2.0, 50.0 + h / 2.0);
        for t in &axes.ticks {
            let (a, e) = (t.mark[0], t.mark[1]);
            let d0 = (a.0 - centre.0).hypot(a.1 - centre.1);
            let d1 = (e.0 - centre.0).hypot(e.1 - centre.1);
            assert!(d1 > d0, "{t:?}");
        }
    }

    #[test]
    fn packing_keeps_world_positions() {
        let w = WorldLattice::xyz([10.0, 0.0, 0.0], [0.1, 1.0, 1.0]);
        let p = w.packed(2);
        // packed sample 0 covers samples 0 and 1: its centre is at 10.05
        assert!((p.world(0, 0.5) - 10.05).abs() < 1e-12);
        // the box edge stays at the first sample's cube edge
        assert!((p.world(0, 0.0) - w.world(0, 0.0)).abs() < 1e-12);
    }

    #[test]
    fn resampling_keeps_the_end_samples() {
        let w = WorldLattice::xyz([1.0, 2.0, 3.0], [0.5, 1.0, 2.0]);
        let (from, to) = (Dims::new(5, 3, 1).unwrap(), Dims::new(17, 9, 1).unwrap());
        let r = w.resampled(from, to);
        // sample 0 and the last sample stay where they were
        for (a, (n, m)) in [(5, 17), (3, 9)].into_iter().enumerate() {
            assert_eq!(r.world(a, 0.5), w.world(a, 0.5));
            assert!((r.world(a, m as f64 - 0.5) - w.world(a, n as f64 - 0.5)).abs() < 1e-12);
        }
        assert_eq!(r.spacing[2], 2.0, "a one-sample axis keeps its spacing");
    }

    #[test]
    fn dashes_cover_the_segment_with_gaps() {
        let d = dashes((0.0, 0.0), (25.0, 0.0));
        assert_eq!(d.len(), 3);
        assert_eq!(d[0], [(0.0, 0.0), (6.0, 0.0)]);
        assert_eq!(d[2], [(20.0, 0.0), (25.0, 0.0)]);
    }
}
