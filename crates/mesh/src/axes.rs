//! The optional axes box with tick labels (issue 10 §5, `tunnelvis mesh --axes`).
//!
//! The box is the data's bounding box `[x0, x1] × [y0, y1] × [z0, z1]` ([`Surface::data_bounds`]:
//! placed x, y and the data z range), projected by the surface's own [`crate::Projector`] (so it
//! follows the exaggeration and the perspective) and fitted with the mesh.
//!
//! * **Edges**: the edges of the box's *back* faces — a face whose outward normal n has
//!   n·e ≤ 0 (facing away from the viewer or edge-on) — i.e. the "room corner" behind the
//!   surface, nine edges in a general view. They go through the same exact hidden-line test as
//!   the grid lines ([`crate::hidden::visible_parts`]): where the surface is strictly in front,
//!   they are hidden.
//! * **Ticks**: nice 1-2-5 values ([`scene::ticks::axis_ticks`]) along three edges of the
//!   horizontal back face (the floor z0 seen from above, the top z1 seen from below): x along
//!   its edge nearer the viewer (larger depth), y along its other near edge, and z along the
//!   vertical edge leftmost on screen. A tick mark [`TICK_LENGTH`] px long points outward: for x
//!   (and y) away from the opposite edge of the face on screen, for z to the left. The label
//!   (data units, just enough decimals, [`scene::ticks::decimals_for`]; horizontal text of cap
//!   height [`AxesOptions::text_height`]) is centred beyond the mark's end so that its box
//!   stays [`LABEL_GAP`] px clear of it; the axis title goes beyond the labels, off the middle of
//!   the edge along the same direction, moved out by half text heights until it is
//!   [`TITLE_GAP`] px clear of every label.
//! * **No overlaps**: labels are kept per axis every k-th tick for the smallest k with no two of
//!   that axis's labels (boxes grown by [`LABEL_GAP`]) overlapping; then a label or title that
//!   overlaps one kept before it (x, then y, then z; labels before titles) is dropped.
//!
//! The three near edges lie on the box's screen outline in every view with θ, φ off the axes
//! directions, and the surface projects inside the box's outline, so ticks and labels (outside
//! it) are never hidden by the surface.

use glam::DVec3;
use scene::TextLabel;
use scene::axis_labels::{AxisEdge, label_axes};
use scene::ticks::{axis_ticks, decimals_for};

use crate::error::MeshError;
use crate::fit::Fit;
use crate::hidden::visible_parts;
use crate::surface::Surface;

pub use scene::axis_labels::{AxisTick, LABEL_GAP, TICK_LENGTH, TITLE_GAP, labels_overlap};

/// Extra fraction of the canvas each side left for the labels when the box is fitted.
pub const AXES_MARGIN: f64 = 0.08;

/// What the axes box shows.
#[derive(Debug, Clone, PartialEq)]
pub struct AxesOptions {
    /// Axis titles, x, y, z (e.g. the column names).
    pub titles: [String; 3],
    /// Cap height of the labels and titles, pixels.
    pub text_height: f64,
}

impl Default for AxesOptions {
    /// Titles `x`, `y`, `z`; 13-px text (the contour maps' tick labels).
    fn default() -> Self {
        Self {
            titles: ["x".into(), "y".into(), "z".into()],
            text_height: 13.0,
        }
    }
}

/// The drawn axes box in pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct AxesBox {
    /// Visible pieces of the back-face edges.
    pub edges: Vec<[(f64, f64); 2]>,
    /// Ticks of the three axes, in axis order then value order.
    pub ticks: Vec<AxisTick>,
    /// Axis titles that were kept.
    pub titles: Vec<TextLabel>,
}

impl AxesBox {
    /// Every text label (tick labels, then titles).
    pub fn labels(&self) -> impl Iterator<Item = &TextLabel> {
        self.ticks
            .iter()
            .filter_map(|t| t.label.as_ref())
            .chain(&self.titles)
    }
}

/// The eight corners of the data box in data coordinates; corner `k` takes bit 0 → x, bit 1 →
/// y, bit 2 → z (0 = low, 1 = high).
fn corners(surface: &Surface) -> [DVec3; 8] {
    let (lo, hi) = surface.data_bounds();
    std::array::from_fn(|k| {
        DVec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// View coordinates of the data point `p`.
fn project(surface: &Surface, p: DVec3) -> Result<[f64; 3], MeshError> {
    surface.projector().project(p.x, p.y, p.z)
}

/// The view-coordinate bounds `(u_min, v_min, u_max, v_max)` of the box corners together with
/// the surface's.
pub fn bounds_with_box(surface: &Surface) -> Result<(f64, f64, f64, f64), MeshError> {
    let mut b = surface.view_bounds();
    for c in corners(surface) {
        let p = project(surface, c)?;
        b = (b.0.min(p[0]), b.1.min(p[1]), b.2.max(p[0]), b.3.max(p[1]));
    }
    Ok(b)
}

/// The axes box of `surface` drawn with `fit` (module docs); labels get colour index `color`.
pub fn axes_box(
    surface: &Surface,
    fit: &Fit,
    opts: &AxesOptions,
    color: u8,
) -> Result<AxesBox, MeshError> {
    let (lo, hi) = surface.data_bounds();
    let c = corners(surface);
    let view: Vec<[f64; 3]> = c
        .iter()
        .map(|&p| project(surface, p))
        .collect::<Result<_, _>>()?;
    let px = |p: [f64; 3]| fit.apply(p[0], p[1]);
    let e = surface.projector().basis().toward_viewer;

    // edges: corner pairs differing in one bit, kept when one of their two faces is a back face
    let normal_back = |axis: usize, high: bool| {
        let n = if high { 1.0 } else { -1.0 };
        n * e[axis] <= 0.0
    };
    let mut edge_list = Vec::new();
    for a in 0..8usize {
        for bit in 0..3 {
            let b = a | 1 << bit;
            if b == a {
                continue;
            }
            // the two faces containing edge a–b: the other two axes at a's side
            let back = (0..3)
                .filter(|&k| k != bit)
                .any(|k| normal_back(k, a & 1 << k != 0));
            if back {
                edge_list.push((view[a], view[b]));
            }
        }
    }
    let parts = visible_parts(surface, &edge_list);
    let mut edges = Vec::new();
    for ((a, b), ps) in edge_list.iter().zip(&parts) {
        for &(t0, t1) in ps {
            let at = |t: f64| std::array::from_fn::<f64, 3, _>(|k| a[k] + t * (b[k] - a[k]));
            edges.push([px(at(t0)), px(at(t1))]);
        }
    }

    // the horizontal back face and its near edges
    let z_face = if e.z >= 0.0 { lo.z } else { hi.z };
    let depth = |p: DVec3| -> Result<f64, MeshError> { Ok(project(surface, p)?[2]) };
    let mid = DVec3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), z_face);
    let y_near =
        if depth(DVec3::new(mid.x, hi.y, z_face))? >= depth(DVec3::new(mid.x, lo.y, z_face))? {
            (hi.y, lo.y)
        } else {
            (lo.y, hi.y)
        };
    let x_near =
        if depth(DVec3::new(hi.x, mid.y, z_face))? >= depth(DVec3::new(lo.x, mid.y, z_face))? {
            (hi.x, lo.x)
        } else {
            (lo.x, hi.x)
        };
    // z along the vertical edge leftmost on screen
    let mut z_corner = (lo.x, lo.y);
    let mut leftmost = f64::INFINITY;
    for (x, y) in [(lo.x, lo.y), (hi.x, lo.y), (lo.x, hi.y), (hi.x, hi.y)] {
        let u = px(project(surface, DVec3::new(x, y, z_face))?).0;
        if u < leftmost {
            leftmost = u;
            z_corner = (x, y);
        }
    }
    let unit = |d: (f64, f64), fallback: (f64, f64)| {
        let n = d.0.hypot(d.1);
        if n > 1e-9 {
            (d.0 / n, d.1 / n)
        } else {
            fallback
        }
    };
    let pa = px(project(surface, DVec3::new(mid.x, y_near.0, z_face))?);
    let pb = px(project(surface, DVec3::new(mid.x, y_near.1, z_face))?);
    let x_out = unit((pa.0 - pb.0, pa.1 - pb.1), (0.0, -1.0));
    let pa = px(project(surface, DVec3::new(x_near.0, mid.y, z_face))?);
    let pb = px(project(surface, DVec3::new(x_near.1, mid.y, z_face))?);
    let y_out = unit((pa.0 - pb.0, pa.1 - pb.1), (0.0, -1.0));
    // points on the box's edges project whenever its corners do (`view` above): a perspective
    // eye outside the box sees every convex combination of the corners
    let (yn, xn, zc) = (y_near.0, x_near.0, z_corner);
    let point_px = move |k: usize, v: f64| -> (f64, f64) {
        let p = match k {
            0 => DVec3::new(v, yn, z_face),
            1 => DVec3::new(xn, v, z_face),
            _ => DVec3::new(zc.0, zc.1, v),
        };
        project(surface, p).map_or((f64::NAN, f64::NAN), px)
    };
    let axes: Vec<AxisEdge<'_>> = [(lo.x, hi.x), (lo.y, hi.y), (lo.z, hi.z)]
        .iter()
        .enumerate()
        .map(|(k, &(a, b))| {
            let (values, step) = axis_ticks(a, b);
            AxisEdge {
                values,
                decimals: decimals_for(step),
                at: Box::new(move |v| point_px(k, v)),
                outward: [x_out, y_out, (-1.0, 0.0)][k],
                range: (a, b),
                title: opts.titles[k].clone(),
            }
        })
        .collect();
    let (ticks, titles) = label_axes(&axes, opts.text_height, color);
    Ok(AxesBox {
        edges,
        ticks,
        titles,
    })
}
