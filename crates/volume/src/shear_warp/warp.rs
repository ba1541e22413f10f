//! The warp: the composited intermediate image to the display units of the view (Lacroute &
//! Levoy's final 2-D affine warp), then the obstacle shading on the display grid.
//!
//! **The warp samples display unit centres.** Display unit (row, col) takes the intermediate
//! image at the point where its own ray (through the unit's centre, [`ViewGrid::ray_origin`])
//! crosses x_a = 0 ([`ShearGeometry::warp_point`]), interpolated between the intermediate
//! pixels around it (pixels outside the image are empty: nothing reflected, no hit):
//! - ΣIᵣ/I: Catmull–Rom cubic convolution over the 4 × 4 pixels around the point (Keys 1981,
//!   a = −½; a negative overshoot is clamped to 0), which keeps the sheared slices' detail
//!   better than bilinear;
//! - the obstacle: when all four pixels hit a solid cube, the hit distance and the light on the
//!   surface are bilinear too (a smooth surface stays smooth for the facets); otherwise the
//!   display unit takes the nearest pixel's hit or its absence (silhouettes stay sharp).
//!
//! The display units then go through the same obstacle shading as `--method exact`
//! ([`shade`]: S = hit / ray step on the picture grid, T, facets, Torrance–Sparrow, lit from the
//! eye or the separate light).

use super::composite::RayImage;
use super::geometry::ShearGeometry;
use crate::model::{ObstacleLight, ReportReadings};
use crate::render::Rendering;
use crate::rotated::RayResult;
use crate::view::ViewGrid;
use glam::DVec3;
use rayon::prelude::*;

/// How a finished intermediate pixel's obstacle is lit before G: I·(this)·G is its surface term.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurfaceLight {
    /// Iₜ in front of the surface (A12 literal), times B.
    Transmitted,
    /// The source itself (A12's option), times B.
    Source,
    /// T_in from the separate light, times B.
    Separate,
}

impl SurfaceLight {
    /// The choice for `readings` with or without a separate light.
    pub fn of(readings: &ReportReadings, separate: bool) -> Self {
        if readings.obstacle_light == ObstacleLight::Source {
            Self::Source
        } else if separate {
            Self::Separate
        } else {
            Self::Transmitted
        }
    }
}

/// One intermediate pixel of a finished image as a ray result.
#[inline]
fn pixel(image: &RayImage, x: usize, light: SurfaceLight) -> RayResult {
    let hit = image.hit[x];
    RayResult {
        reflected: image.reflected[x] as f64,
        hit: hit as f64,
        surface_light: if hit.is_finite() {
            let incident = match light {
                SurfaceLight::Transmitted => image.transmitted[x],
                SurfaceLight::Source => 1.0,
                SurfaceLight::Separate => image.hit_light[x],
            };
            (incident * image.returned[x]) as f64
        } else {
            0.0
        },
    }
}

/// Warp the finished (folded) intermediate `image` of `geometry` to the display units of
/// `grid` (module docs), picture order.
pub fn warp(
    image: &RayImage,
    geometry: &ShearGeometry,
    grid: &ViewGrid,
    light: SurfaceLight,
    parallel: bool,
) -> Vec<RayResult> {
    let [width, height] = geometry.image;
    let at = |p: isize, q: isize| -> RayResult {
        if p < 0 || q < 0 || p >= width as isize || q >= height as isize {
            RayResult::EMPTY
        } else {
            pixel(image, p as usize + width * q as usize, light)
        }
    };
    // ΣIᵣ at (p, q), 0 outside the image.
    let reflected_at = |p: isize, q: isize| -> f64 {
        if p < 0 || q < 0 || p >= width as isize || q >= height as isize {
            0.0
        } else {
            image.reflected[p as usize + width * q as usize] as f64
        }
    };
    // The warp is affine in (row, col): its origin and steps, from three display units.
    let origin = geometry.warp_point(grid, 0, 0);
    let along = |row: usize, col: usize| {
        let p = geometry.warp_point(grid, row, col);
        [p[0] - origin[0], p[1] - origin[1]]
    };
    let (per_row, per_col) = (along(1, 0), along(0, 1));
    let cols = grid.cols;
    let mut rays = vec![RayResult::EMPTY; grid.rows * cols];
    let row = |(r, out): (usize, &mut [RayResult])| {
        for (c, ray) in out.iter_mut().enumerate() {
            let (r, c) = (r as f64, c as f64);
            let pf = origin[0] + r * per_row[0] + c * per_col[0];
            let qf = origin[1] + r * per_row[1] + c * per_col[1];
            let (p0, q0) = (pf.floor(), qf.floor());
            let (fp, fq) = (pf - p0, qf - q0);
            let (p0, q0) = (p0 as isize, q0 as isize);
            // ΣIᵣ: Catmull–Rom over the 4 × 4 pixels around the point (negative overshoot
            // clamped: no intensity is below 0); in the image's interior without tests.
            let (wp, wq) = (catmull_rom(fp), catmull_rom(fq));
            let inside = p0 >= 1 && q0 >= 1 && p0 + 2 < width as isize && q0 + 2 < height as isize;
            let mut reflected = 0.0;
            for (dq, wq) in wq.iter().enumerate() {
                let q = q0 - 1 + dq as isize;
                let line: f64 = if inside {
                    let at = (p0 - 1) as usize + width * q as usize;
                    image.reflected[at..at + 4]
                        .iter()
                        .zip(&wp)
                        .map(|(&v, w)| w * v as f64)
                        .sum()
                } else {
                    (0..4)
                        .map(|dp| wp[dp] * reflected_at(p0 - 1 + dp as isize, q))
                        .sum()
                };
                reflected += wq * line;
            }
            let reflected = reflected.max(0.0);
            let taps = [
                at(p0, q0),
                at(p0 + 1, q0),
                at(p0, q0 + 1),
                at(p0 + 1, q0 + 1),
            ];
            *ray = if taps.iter().all(|t| t.hit.is_finite()) {
                let weights = [
                    (1.0 - fp) * (1.0 - fq),
                    fp * (1.0 - fq),
                    (1.0 - fp) * fq,
                    fp * fq,
                ];
                let blend = |f: fn(&RayResult) -> f64| -> f64 {
                    taps.iter().zip(&weights).map(|(t, w)| w * f(t)).sum()
                };
                RayResult {
                    reflected,
                    hit: blend(|t| t.hit),
                    surface_light: blend(|t| t.surface_light),
                }
            } else {
                let nearest = taps[usize::from(fp >= 0.5) + 2 * usize::from(fq >= 0.5)];
                RayResult {
                    reflected,
                    ..nearest
                }
            };
        }
    };
    let chunk = cols.max(1);
    if parallel {
        rays.par_chunks_mut(chunk).enumerate().for_each(row);
    } else {
        rays.chunks_mut(chunk).enumerate().for_each(row);
    }
    rays
}

/// The Catmull–Rom cubic convolution weights (Keys 1981, a = −½) of the four samples at
/// −1, 0, 1, 2 for a point at `f` ∈ [0, 1): they sum to 1 and reproduce quadratics.
fn catmull_rom(f: f64) -> [f64; 4] {
    let (f2, f3) = (f * f, f * f * f);
    [
        0.5 * (-f3 + 2.0 * f2 - f),
        0.5 * (3.0 * f3 - 5.0 * f2 + 2.0),
        0.5 * (-3.0 * f3 + 4.0 * f2 + f),
        0.5 * (f3 - f2),
    ]
}

/// **The shading seam**: the picture from the warped display units — S from each unit's hit
/// distance, the facets and Torrance–Sparrow of `--method exact` on the picture grid, lit from
/// the eye or from `light_toward` (a unit direction), and the display intensities.
///
/// Smooth obstacle normals (from a solid-occupancy source and the hit point
/// `grid.ray_origin(row, col) + hit·grid.w` of each unit) replace the facets here and nowhere
/// else.
pub fn shade(
    rays: &[RayResult],
    grid: &ViewGrid,
    readings: ReportReadings,
    light_toward: Option<DVec3>,
    solid: Option<&crate::normals::SolidMask>,
) -> Rendering {
    crate::rotated::shade_picture(rays, grid, readings, light_toward, solid)
}
