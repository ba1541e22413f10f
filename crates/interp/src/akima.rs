//! Akima's 1978 bivariate interpolation of scattered data (ACM TOMS 4(2):148–159, Algorithm
//! 526), the report's first interpolating mechanism (§2.1: "a bivariate fifth-degree polynomial
//! in x and y is applied to interpolate points within a triangle"). algorithms.md §1.
//!
//! 1. **Triangulation** (replaces Lawson's IDTANG): the samples are sorted lexicographically by
//!    `(x, y)` and bulk-loaded into spade's Delaunay triangulation in that order. spade is
//!    deterministic for a given insertion order, so the triangulation — including the diagonal
//!    chosen in every cocircular cell of gridded data — depends only on the point *set*, never
//!    on the input order. (Which diagonal is chosen is spade's rule; nothing here relies on it.)
//! 2. **Neighbours** (IDCLDP): the [`AkimaOptions::ncp`] nearest other points of each data point
//!    (default [`DEFAULT_NCP`] = 4, the middle of the recommended 3–5), ties by sorted index; if
//!    the point and all of them are collinear (every pressure-tap station is a straight line!),
//!    the farthest is replaced by the nearest point off that line.
//! 3. **Derivatives** (IDPDRV): first partials from the area-weighted sum of the normals of all
//!    neighbour-pair triangles; second partials by the same procedure applied to the first
//!    partials; `z_xy` is the mean of the two mixed estimates. Planes give exact gradients.
//! 4. **Quintic per triangle** (IDPTIP): 21 coefficients from the values and the first and
//!    second partials at the vertices, with the normal derivative cubic along each edge, so the
//!    surface is C¹ across triangle edges. Coefficients are computed once per triangle.
//! 5. **Outside the convex hull**: missing (`NaN`, counted in [`GridReport`]) unless
//!    [`AkimaOptions::extrapolate`] is set; then Akima's strips (beyond a border edge:
//!    quintic along the edge, quadratic away from it) and wedges (beyond a border vertex: its
//!    second-order Taylor polynomial) continue the surface C⁰. Following the report ("within
//!    the outermost grid area", A17), only nodes of the requested output grid are extrapolated,
//!    and each is flagged. The strips and wedges of a convex hull partition its exterior; a
//!    point belongs to the strip of the border edge it projects onto from the outside, else to
//!    the wedge of its nearest border vertex.
//!
//! A point on a shared edge belongs to the triangle with the lowest index (exact orientation
//! tests from the `robust` crate), and a grid node that coincides with a data point takes the
//! data value itself, so data are reproduced bit for bit.

use robust::{Coord, orient2d};
use spade::{DelaunayTriangulation, Point2, Triangulation};

use crate::error::{Error, Result};
use crate::grid::Grid;
use crate::neighbours::NeighbourIndex;
use crate::samples::{DuplicatePolicy, Sample, Samples};

/// Default number of neighbours for the derivative estimates. TOMS 526 requires 2 ≤ NCP < n and
/// recommends 3 to 5; 4 is its middle, and gives each point 6 neighbour pairs (normals) to
/// average for the first and for the second partials.
pub const DEFAULT_NCP: usize = 4;

/// TOMS 526's largest NCP (the arrays of IDCLDP are sized for it).
pub const MAX_NCP: usize = 25;

/// How the partial derivatives at the data points are estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AkimaMethod {
    /// TOMS 526 (1978, the report's method): area-weighted normals over `ncp` neighbours;
    /// linear precision.
    #[default]
    Akima1978,
    /// TOMS 761 (1996 revision, [`crate::akima1996`]): weighted local cubic fits; cubic
    /// precision. Needs at least 10 points; `ncp` is not used.
    Akima1996,
}

/// Options for [`AkimaInterpolant`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AkimaOptions {
    /// Derivative estimation: 1978 (default) or the 1996 revision.
    pub method: AkimaMethod,
    /// Neighbours per data point for the partial derivatives (2 ≤ ncp ≤ 25; reduced to n−1
    /// when there are fewer points).
    pub ncp: usize,
    /// Extrapolate outside the convex hull (strips and wedges) instead of leaving nodes missing.
    pub extrapolate: bool,
    /// What to do with two samples at the same position.
    pub duplicates: DuplicatePolicy,
}

impl Default for AkimaOptions {
    fn default() -> Self {
        Self {
            method: AkimaMethod::Akima1978,
            ncp: DEFAULT_NCP,
            extrapolate: false,
            duplicates: DuplicatePolicy::Reject,
        }
    }
}

/// How a value was obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Evaluation {
    /// Inside the convex hull of the data: the C¹ quintic.
    Inside(f64),
    /// Outside the hull, extrapolated (only with [`AkimaOptions::extrapolate`]).
    Extrapolated(f64),
    /// Outside the hull, extrapolation off.
    Outside,
}

impl Evaluation {
    /// The value, if any.
    pub fn value(self) -> Option<f64> {
        match self {
            Self::Inside(z) | Self::Extrapolated(z) => Some(z),
            Self::Outside => None,
        }
    }
}

/// Counts of how the nodes of a grid were filled, plus which ones were extrapolated.
#[derive(Debug, Clone, PartialEq)]
pub struct GridReport {
    /// Nodes inside the convex hull of the data.
    pub inside: usize,
    /// Nodes outside the hull given extrapolated values.
    pub extrapolated: usize,
    /// Nodes outside the hull left missing (`NaN`).
    pub missing: usize,
    /// Per node (x fastest): `true` where the value was extrapolated.
    pub extrapolated_mask: Vec<bool>,
    /// Number of data points after duplicate handling.
    pub data_points: usize,
    /// Number of triangles (Akima; 0 for [`crate::rbf`]).
    pub triangles: usize,
    /// Number of patches ([`crate::rbf`]; 0 for Akima).
    pub patches: usize,
}

/// First and second partial derivatives at a data point: `[z_x, z_y, z_xx, z_xy, z_yy]`.
type Partials = [f64; 5];

/// The 21 coefficients `p_jk` (j + k ≤ 5) of the quintic in a triangle's affine coordinates,
/// plus the transformation from (x, y).
#[derive(Debug, Clone, Copy)]
struct Quintic {
    x0: f64,
    y0: f64,
    /// (u, v) = [ap bp; cp dp]·(x − x0, y − y0).
    inv: [f64; 4],
    /// p[j][k], k ≤ 5 − j.
    p: [[f64; 6]; 6],
}

impl Quintic {
    fn eval(&self, x: f64, y: f64) -> f64 {
        let (dx, dy) = (x - self.x0, y - self.y0);
        let u = self.inv[0] * dx + self.inv[1] * dy;
        let v = self.inv[2] * dx + self.inv[3] * dy;
        let mut acc = 0.0;
        for j in (0..6).rev() {
            let row = &self.p[j];
            let mut pv = 0.0;
            for k in (0..6 - j).rev() {
                pv = pv * v + row[k];
            }
            acc = acc * u + pv;
        }
        acc
    }
}

/// Partial derivatives in the (u, v) system x = x0 + a·u + b·v, y = y0 + c·u + d·v:
/// `[z_u, z_v, z_uu, z_uv, z_vv]`.
fn to_uv(pd: &Partials, a: f64, b: f64, c: f64, d: f64) -> [f64; 5] {
    let [zx, zy, zxx, zxy, zyy] = *pd;
    [
        a * zx + c * zy,
        b * zx + d * zy,
        a * a * zxx + 2.0 * a * c * zxy + c * c * zyy,
        a * b * zxx + (a * d + b * c) * zxy + c * d * zyy,
        b * b * zxx + 2.0 * b * d * zxy + d * d * zyy,
    ]
}

/// IDPTIP's coefficient computation for the triangle (P1, P2, P3) (algorithms.md §1.4).
fn quintic(p: [(f64, f64, f64); 3], pd: [&Partials; 3]) -> Quintic {
    let (x0, y0) = (p[0].0, p[0].1);
    let (a, b, c, d) = (p[1].0 - x0, p[2].0 - x0, p[1].1 - y0, p[2].1 - y0);
    let dlt = a * d - b * c;
    let inv = [d / dlt, -b / dlt, -c / dlt, a / dlt];
    let [zu1, zv1, zuu1, zuv1, zvv1] = to_uv(pd[0], a, b, c, d);
    let [zu2, zv2, zuu2, zuv2, zvv2] = to_uv(pd[1], a, b, c, d);
    let [zu3, zv3, zuu3, zuv3, zvv3] = to_uv(pd[2], a, b, c, d);
    let (z1, z2, z3) = (p[0].2, p[1].2, p[2].2);
    let mut q = [[0.0f64; 6]; 6];
    q[0][0] = z1;
    q[1][0] = zu1;
    q[0][1] = zv1;
    q[2][0] = 0.5 * zuu1;
    q[1][1] = zuv1;
    q[0][2] = 0.5 * zvv1;
    // Edge v = 0 (P1–P2).
    let h1 = z2 - q[0][0] - q[1][0] - q[2][0];
    let h2 = zu2 - q[1][0] - zuu1;
    let h3 = zuu2 - zuu1;
    q[3][0] = 10.0 * h1 - 4.0 * h2 + 0.5 * h3;
    q[4][0] = -15.0 * h1 + 7.0 * h2 - h3;
    q[5][0] = 6.0 * h1 - 3.0 * h2 + 0.5 * h3;
    // Edge u = 0 (P1–P3).
    let h1 = z3 - q[0][0] - q[0][1] - q[0][2];
    let h2 = zv3 - q[0][1] - zvv1;
    let h3 = zvv3 - zvv1;
    q[0][3] = 10.0 * h1 - 4.0 * h2 + 0.5 * h3;
    q[0][4] = -15.0 * h1 + 7.0 * h2 - h3;
    q[0][5] = 6.0 * h1 - 3.0 * h2 + 0.5 * h3;
    let lu = (a * a + c * c).sqrt();
    let lv = (b * b + d * d).sqrt();
    let th_xu = c.atan2(a);
    let th_uv = d.atan2(b) - th_xu;
    let cs_uv = th_uv.cos();
    q[4][1] = 5.0 * lv * cs_uv / lu * q[5][0];
    q[1][4] = 5.0 * lu * cs_uv / lv * q[0][5];
    let h1 = zv2 - q[0][1] - q[1][1] - q[4][1];
    let h2 = zuv2 - q[1][1] - 4.0 * q[4][1];
    q[2][1] = 3.0 * h1 - h2;
    q[3][1] = -2.0 * h1 + h2;
    let h1 = zu3 - q[1][0] - q[1][1] - q[1][4];
    let h2 = zuv3 - q[1][1] - 4.0 * q[1][4];
    q[1][2] = 3.0 * h1 - h2;
    q[1][3] = -2.0 * h1 + h2;
    // Third edge P2–P3.
    let th_us = (d - c).atan2(b - a) - th_xu;
    let th_sv = th_uv - th_us;
    let aa = th_sv.sin() / lu;
    let bb = -th_sv.cos() / lu;
    let cc = th_us.sin() / lv;
    let dd = th_us.cos() / lv;
    let (ac, ad, bc) = (aa * cc, aa * dd, bb * cc);
    let g1 = aa * ac * (3.0 * bc + 2.0 * ad);
    let g2 = cc * ac * (3.0 * ad + 2.0 * bc);
    let h1 = -aa * aa * aa * (5.0 * aa * bb * q[5][0] + (4.0 * bc + ad) * q[4][1])
        - cc * cc * cc * (5.0 * cc * dd * q[0][5] + (4.0 * ad + bc) * q[1][4]);
    let h2 = 0.5 * zvv2 - q[0][2] - q[1][2];
    let h3 = 0.5 * zuu3 - q[2][0] - q[2][1];
    q[2][2] = (g1 * h2 + g2 * h3 - h1) / (g1 + g2);
    q[3][2] = h2 - q[2][2];
    q[2][3] = h3 - q[2][2];
    Quintic { x0, y0, inv, p: q }
}

/// IDPDRV's plane estimate: the gradient of `w` at point `p0` from the area-weighted normals of
/// the triangles (p0, p_j, p_k) over all neighbour pairs. Pairs collinear with p0 are skipped.
fn gradient(p0: (f64, f64, f64), nb: &[(f64, f64, f64)]) -> (f64, f64) {
    let (mut nx, mut ny, mut nz) = (0.0, 0.0, 0.0);
    for j in 0..nb.len() {
        let (dxj, dyj, dwj) = (nb[j].0 - p0.0, nb[j].1 - p0.1, nb[j].2 - p0.2);
        for k in j + 1..nb.len() {
            let (dxk, dyk, dwk) = (nb[k].0 - p0.0, nb[k].1 - p0.1, nb[k].2 - p0.2);
            let cz = dxj * dyk - dyj * dxk;
            if cz == 0.0 {
                continue;
            }
            let cx = dyj * dwk - dwj * dyk;
            let cy = dwj * dxk - dxj * dwk;
            let s = cz.signum();
            nx += s * cx;
            ny += s * cy;
            nz += s * cz;
        }
    }
    if nz == 0.0 {
        (0.0, 0.0)
    } else {
        (-nx / nz, -ny / nz)
    }
}

fn coord((x, y): (f64, f64)) -> Coord<f64> {
    Coord { x, y }
}

/// An Akima (1978) interpolant: triangulation, partial derivatives and per-triangle quintics.
#[derive(Debug, Clone)]
pub struct AkimaInterpolant {
    points: Vec<Sample>,
    partials: Vec<Partials>,
    triangles: Vec<[u32; 3]>,
    quintics: Vec<Quintic>,
    /// Border edges, counter-clockwise (interior on the left).
    border: Vec<[u32; 2]>,
    extrapolate: bool,
    buckets: TriangleBuckets,
}

/// Triangles binned by bounding box for single-point location.
#[derive(Debug, Clone)]
struct TriangleBuckets {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    cw: f64,
    ch: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl TriangleBuckets {
    fn new(points: &[Sample], tris: &[[u32; 3]]) -> Self {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in points {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        let side = ((tris.len() as f64).sqrt().ceil() as usize).max(1);
        let (nx, ny) = (side, side);
        let cw = ((x1 - x0) / nx as f64).max(f64::MIN_POSITIVE);
        let ch = ((y1 - y0) / ny as f64).max(f64::MIN_POSITIVE);
        let cell = |v: f64, o: f64, w: f64, n: usize| (((v - o) / w).max(0.0) as usize).min(n - 1);
        let ranges: Vec<(usize, usize, usize, usize)> = tris
            .iter()
            .map(|t| {
                let xs = t.map(|k| points[k as usize].x);
                let ys = t.map(|k| points[k as usize].y);
                let (a, b) = (
                    xs.iter().copied().fold(f64::INFINITY, f64::min),
                    xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                );
                let (c, d) = (
                    ys.iter().copied().fold(f64::INFINITY, f64::min),
                    ys.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                );
                (
                    cell(a, x0, cw, nx),
                    cell(b, x0, cw, nx),
                    cell(c, y0, ch, ny),
                    cell(d, y0, ch, ny),
                )
            })
            .collect();
        let mut count = vec![0u32; nx * ny + 1];
        for &(i0, i1, j0, j1) in &ranges {
            for j in j0..=j1 {
                for i in i0..=i1 {
                    count[j * nx + i + 1] += 1;
                }
            }
        }
        for k in 1..count.len() {
            count[k] += count[k - 1];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; count[nx * ny] as usize];
        for (t, &(i0, i1, j0, j1)) in ranges.iter().enumerate() {
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let b = j * nx + i;
                    items[fill[b] as usize] = t as u32;
                    fill[b] += 1;
                }
            }
        }
        Self {
            x0,
            y0,
            x1,
            y1,
            cw,
            ch,
            nx,
            ny,
            start: count,
            items,
        }
    }

    fn candidates(&self, x: f64, y: f64) -> &[u32] {
        // Compare with the box itself: (x1 − x0)/cw may round to just above nx.
        if !(x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1) {
            return &[];
        }
        let fx = (x - self.x0) / self.cw;
        let fy = (y - self.y0) / self.ch;
        let b = (fy as usize).min(self.ny - 1) * self.nx + (fx as usize).min(self.nx - 1);
        &self.items[self.start[b] as usize..self.start[b + 1] as usize]
    }
}

impl AkimaInterpolant {
    /// Builds the interpolant (steps 1–4 of the module docs).
    pub fn new(samples: &Samples, options: AkimaOptions) -> Result<Self> {
        if !(2..=MAX_NCP).contains(&options.ncp) {
            return Err(Error::InvalidParameter(format!(
                "ncp must be in 2..={MAX_NCP}, got {}",
                options.ncp
            )));
        }
        let points = samples.sorted_unique(options.duplicates)?;
        let n = points.len();
        if n < 3 {
            return Err(Error::TooFewPoints(format!("{n} distinct point(s)")));
        }
        let vertices: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p.x, p.y)).collect();
        let tri = DelaunayTriangulation::<Point2<f64>>::bulk_load_stable(vertices).map_err(|e| {
            Error::InvalidParameter(format!("coordinates outside what the triangulation accepts ({e}): |x|, |y| must be 0 or in [1e-142, 2^201]"))
        })?;
        let xy: Vec<(f64, f64)> = points.iter().map(|p| (p.x, p.y)).collect();
        let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(tri.num_inner_faces());
        for face in tri.inner_faces() {
            let mut t = face.vertices().map(|v| v.fix().index() as u32);
            let o = orient2d(
                coord(xy[t[0] as usize]),
                coord(xy[t[1] as usize]),
                coord(xy[t[2] as usize]),
            );
            if o < 0.0 {
                t.swap(1, 2);
            } else if o == 0.0 {
                continue; // spade never emits degenerate faces; be safe anyway
            }
            triangles.push(t);
        }
        if triangles.is_empty() {
            return Err(Error::TooFewPoints(format!(
                "all {n} distinct points are collinear"
            )));
        }
        let border = border_edges(&triangles);
        let partials = match options.method {
            AkimaMethod::Akima1978 => estimate_partials(&points, &xy, options.ncp.min(n - 1)),
            AkimaMethod::Akima1996 => {
                if n < 10 {
                    return Err(Error::TooFewPoints(format!(
                        "{n} distinct points; the 1996 method needs at least 10"
                    )));
                }
                crate::akima1996::estimate_partials(&points, &xy)
            }
        };
        let quintics = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|k| k as usize);
                let pt = |k: usize| (points[k].x, points[k].y, points[k].z);
                quintic(
                    [pt(a), pt(b), pt(c)],
                    [&partials[a], &partials[b], &partials[c]],
                )
            })
            .collect();
        let buckets = TriangleBuckets::new(&points, &triangles);
        Ok(Self {
            points,
            partials,
            triangles,
            quintics,
            border,
            extrapolate: options.extrapolate,
            buckets,
        })
    }

    /// The data points (sorted by x, then y; duplicates merged if so chosen).
    pub fn points(&self) -> &[Sample] {
        &self.points
    }
    /// The estimated partials `[z_x, z_y, z_xx, z_xy, z_yy]` at each data point.
    pub fn partials(&self) -> &[[f64; 5]] {
        &self.partials
    }
    /// The triangles, as counter-clockwise indices into [`Self::points`].
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// The convex-hull border edges, counter-clockwise.
    pub fn border(&self) -> &[[u32; 2]] {
        &self.border
    }

    fn xy(&self, k: u32) -> Coord<f64> {
        let p = &self.points[k as usize];
        Coord { x: p.x, y: p.y }
    }

    fn contains(&self, t: usize, q: Coord<f64>) -> bool {
        let [a, b, c] = self.triangles[t];
        let (a, b, c) = (self.xy(a), self.xy(b), self.xy(c));
        orient2d(a, b, q) >= 0.0 && orient2d(b, c, q) >= 0.0 && orient2d(c, a, q) >= 0.0
    }

    /// The value of triangle `t`'s quintic at (x, y), or the data value at a vertex.
    fn value_in(&self, t: usize, x: f64, y: f64) -> f64 {
        for &k in &self.triangles[t] {
            let p = &self.points[k as usize];
            if p.x == x && p.y == y {
                return p.z;
            }
        }
        self.quintics[t].eval(x, y)
    }

    /// The interpolant at one point.
    pub fn evaluate(&self, x: f64, y: f64) -> Evaluation {
        let q = Coord { x, y };
        for &t in self.buckets.candidates(x, y) {
            if self.contains(t as usize, q) {
                return Evaluation::Inside(self.value_in(t as usize, x, y));
            }
        }
        if self.extrapolate {
            Evaluation::Extrapolated(self.extrapolate_at(x, y))
        } else {
            Evaluation::Outside
        }
    }

    /// The extrapolated value at a point outside the hull (strip or wedge; module docs, step 5).
    pub fn extrapolate_at(&self, x: f64, y: f64) -> f64 {
        let q = Coord { x, y };
        let mut nearest = (f64::INFINITY, 0u32);
        for (e, &[a, b]) in self.border.iter().enumerate() {
            let (pa, pb) = (self.xy(a), self.xy(b));
            let (ex, ey) = (pb.x - pa.x, pb.y - pa.y);
            let t = ((x - pa.x) * ex + (y - pa.y) * ey) / (ex * ex + ey * ey);
            if (0.0..=1.0).contains(&t) && orient2d(pa, pb, q) < 0.0 {
                return self.strip_value(e, x, y);
            }
            let d = (x - pa.x).powi(2) + (y - pa.y).powi(2);
            if d < nearest.0 {
                nearest = (d, a);
            }
        }
        let v = &self.points[nearest.1 as usize];
        let [zx, zy, zxx, zxy, zyy] = self.partials[nearest.1 as usize];
        let (dx, dy) = (x - v.x, y - v.y);
        v.z + zx * dx + zy * dy + 0.5 * zxx * dx * dx + zxy * dx * dy + 0.5 * zyy * dy * dy
    }

    /// IDPTIP's strip polynomial beyond border edge `e`: v along the edge (v = 1 at its end),
    /// u the edge rotated 90° clockwise; z = Q0(v) + u·Q1(v) + u²·Q2(v).
    fn strip_value(&self, e: usize, x: f64, y: f64) -> f64 {
        let [i1, i2] = self.border[e].map(|k| k as usize);
        let (p1, p2) = (&self.points[i1], &self.points[i2]);
        let (a, b) = (p2.y - p1.y, p2.x - p1.x);
        let (c, d) = (-b, a);
        let dlt = a * d - b * c;
        let [zu1, zv1, zuu1, zuv1, zvv1] = to_uv(&self.partials[i1], a, b, c, d);
        let [zu2, zv2, zuu2, zuv2, zvv2] = to_uv(&self.partials[i2], a, b, c, d);
        let (p00, p10, p01, p20, p11, p02) = (p1.z, zu1, zv1, 0.5 * zuu1, zuv1, 0.5 * zvv1);
        let h1 = p2.z - p00 - p01 - p02;
        let h2 = zv2 - p01 - zvv1;
        let h3 = zvv2 - zvv1;
        let p03 = 10.0 * h1 - 4.0 * h2 + 0.5 * h3;
        let p04 = -15.0 * h1 + 7.0 * h2 - h3;
        let p05 = 6.0 * h1 - 3.0 * h2 + 0.5 * h3;
        let h1 = zu2 - p10 - p11;
        let h2 = zuv2 - p11;
        let p12 = 3.0 * h1 - h2;
        let p13 = -2.0 * h1 + h2;
        let p23 = zuu1 - zuu2;
        let p22 = -1.5 * p23;
        let (dx, dy) = (x - p1.x, y - p1.y);
        let u = (d * dx - b * dy) / dlt;
        let v = (-c * dx + a * dy) / dlt;
        let q0 = p00 + v * (p01 + v * (p02 + v * (p03 + v * (p04 + v * p05))));
        let q1 = p10 + v * (p11 + v * (p12 + v * p13));
        let q2 = p20 + v * v * (p22 + v * p23);
        q0 + u * (q1 + u * q2)
    }

    /// Values on the lattice `xs × ys` (strictly increasing): every node is located by scanning
    /// each triangle's bounding box once (lowest triangle index wins on shared edges), then
    /// nodes outside the hull are extrapolated or left missing.
    pub fn grid(&self, xs: Vec<f64>, ys: Vec<f64>) -> Result<(Grid, GridReport)> {
        crate::grid::check_increasing("x", &xs)?;
        crate::grid::check_increasing("y", &ys)?;
        let (nx, ny) = (xs.len(), ys.len());
        crate::grid::check_node_count(nx, ny)?;
        let mut z = vec![f64::NAN; nx * ny];
        let mut done = vec![false; nx * ny];
        for (t, tri) in self.triangles.iter().enumerate() {
            let px = tri.map(|k| self.points[k as usize].x);
            let py = tri.map(|k| self.points[k as usize].y);
            let (x0, x1) = (px[0].min(px[1]).min(px[2]), px[0].max(px[1]).max(px[2]));
            let (y0, y1) = (py[0].min(py[1]).min(py[2]), py[0].max(py[1]).max(py[2]));
            let (i0, i1) = (
                xs.partition_point(|&v| v < x0),
                xs.partition_point(|&v| v <= x1),
            );
            let (j0, j1) = (
                ys.partition_point(|&v| v < y0),
                ys.partition_point(|&v| v <= y1),
            );
            for j in j0..j1 {
                for i in i0..i1 {
                    let k = j * nx + i;
                    if !done[k] && self.contains(t, Coord { x: xs[i], y: ys[j] }) {
                        done[k] = true;
                        z[k] = self.value_in(t, xs[i], ys[j]);
                    }
                }
            }
        }
        let inside = done.iter().filter(|&&d| d).count();
        let mut mask = vec![false; nx * ny];
        if self.extrapolate {
            for j in 0..ny {
                for i in 0..nx {
                    let k = j * nx + i;
                    if !done[k] {
                        z[k] = self.extrapolate_at(xs[i], ys[j]);
                        mask[k] = true;
                    }
                }
            }
        }
        let extrapolated = if self.extrapolate {
            nx * ny - inside
        } else {
            0
        };
        // A node that got a value must hold a finite one: data near the largest doubles
        // (±1.7e308) overflow the quintic's products to ±∞ and then NaN, which would be written
        // as "no value" while counted as inside.
        let overflowed: Vec<usize> = (0..nx * ny)
            .filter(|&k| (done[k] || mask[k]) && !z[k].is_finite())
            .collect();
        if let Some(&first) = overflowed.first() {
            return Err(Error::Overflow {
                nodes: overflowed.len(),
                x: xs[first % nx],
                y: ys[first / nx],
            });
        }
        let report = GridReport {
            inside,
            extrapolated,
            missing: z.iter().filter(|v| v.is_nan()).count(),
            extrapolated_mask: mask,
            data_points: self.points.len(),
            triangles: self.triangles.len(),
            patches: 0,
        };
        Ok((Grid::new(xs, ys, z)?, report))
    }
}

/// Border edges of a triangulation given as CCW triangles: the directed edges whose reverse is
/// not an edge of any triangle, sorted into a deterministic order.
fn border_edges(tris: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let mut edges: Vec<(u32, u32)> = tris
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .collect();
    edges.sort_unstable();
    let mut out: Vec<[u32; 2]> = edges
        .iter()
        .filter(|&&(a, b)| edges.binary_search(&(b, a)).is_err())
        .map(|&(a, b)| [a, b])
        .collect();
    out.sort_unstable();
    out
}

/// IDCLDP + IDPDRV: the partials at every data point.
fn estimate_partials(points: &[Sample], xy: &[(f64, f64)], ncp: usize) -> Vec<Partials> {
    let index = NeighbourIndex::new(xy);
    let neighbours: Vec<Vec<usize>> = (0..points.len())
        .map(|p| {
            let mut nb = index.nearest(p, ncp, |_| true);
            let c = |k: usize| coord(xy[k]);
            let collinear = nb.iter().all(|&q| orient2d(c(p), c(nb[0]), c(q)) == 0.0);
            if collinear && !nb.is_empty() {
                let (a, b) = (nb[0], p);
                let off = index.nearest(p, 1, |q| orient2d(c(b), c(a), c(q)) != 0.0);
                if let Some(&q) = off.first() {
                    let last = nb.len() - 1;
                    nb[last] = q;
                }
            }
            nb
        })
        .collect();
    let first: Vec<(f64, f64)> = (0..points.len())
        .map(|p| {
            let nb: Vec<(f64, f64, f64)> = neighbours[p]
                .iter()
                .map(|&q| (points[q].x, points[q].y, points[q].z))
                .collect();
            gradient((points[p].x, points[p].y, points[p].z), &nb)
        })
        .collect();
    (0..points.len())
        .map(|p| {
            let (px, py) = (points[p].x, points[p].y);
            let with = |f: &dyn Fn(usize) -> f64| {
                let nb: Vec<(f64, f64, f64)> = neighbours[p]
                    .iter()
                    .map(|&q| (points[q].x, points[q].y, f(q)))
                    .collect();
                gradient((px, py, f(p)), &nb)
            };
            let (ax, ay) = with(&|q| first[q].0);
            let (bx, by) = with(&|q| first[q].1);
            [first[p].0, first[p].1, ax, 0.5 * (ay + bx), by]
        })
        .collect()
}

/// Akima gridding in one call: the interpolant of `samples` evaluated on `xs × ys`.
pub fn grid_akima(
    samples: &Samples,
    xs: Vec<f64>,
    ys: Vec<f64>,
    options: AkimaOptions,
) -> Result<(Grid, GridReport)> {
    AkimaInterpolant::new(samples, options)?.grid(xs, ys)
}
