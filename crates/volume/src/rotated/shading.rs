//! Ray results → the rotated picture: obstacle shading on the picture grid and intensities.

use crate::model::ReportReadings;
use crate::normals::{SolidMask, smooth_gain};
use crate::obstacle::{FacetLighting, NO_SURFACE, ObstacleShader};
use crate::render::Rendering;
use crate::view::ViewGrid;
use glam::DVec3;

use super::*;

/// The picture from the ray results of `grid` (picture order): obstacle shading on the picture
/// grid (lit from `light_toward`, a unit direction, or from the eye) and the intensities.
///
/// With `solid` (`--normals smooth`) each hit is shaded by the smooth normal of
/// [`crate::normals`] at its hit point; without, by the report's facets of the depth map.
pub(crate) fn shade_picture(
    rays: &[RayResult],
    grid: &ViewGrid,
    readings: ReportReadings,
    light_toward: Option<DVec3>,
    solid: Option<&SolidMask>,
) -> Rendering {
    let (rows, cols) = (grid.rows, grid.cols);
    let n = rows * cols;
    let heights: Vec<f64> = rays.iter().map(|r| r.hit / grid.step).collect();
    let surface: Vec<u32> = heights
        .iter()
        .map(|&h| {
            if h.is_finite() {
                h.round().max(0.0) as u32
            } else {
                NO_SURFACE
            }
        })
        .collect();
    let particles: Vec<f64> = rays.iter().map(|r| readings.source * r.reflected).collect();
    let intensity = match solid {
        Some(solid) => smooth_intensities(rays, grid, &readings, light_toward, solid, &particles),
        None => facet_intensities(rays, grid, &readings, light_toward, &heights, &particles),
    };
    debug_assert_eq!(intensity.len(), n);
    Rendering {
        rows,
        cols,
        depth: grid.depth,
        intensity,
        particles,
        surface,
        readings,
    }
}

/// The display intensities with the report's facets of the depth map `heights` (Ch. 4,
/// [`ObstacleShader`]): particles + I·G(β)·(light at the surface).
fn facet_intensities(
    rays: &[RayResult],
    grid: &ViewGrid,
    readings: &ReportReadings,
    light_toward: Option<DVec3>,
    heights: &[f64],
    particles: &[f64],
) -> Vec<f64> {
    let (rows, cols) = (grid.rows, grid.cols);
    let mut shader = match light_toward {
        None => ObstacleShader::new(cols, readings),
        Some(toward) => ObstacleShader::with_lighting(
            cols,
            readings,
            FacetLighting::toward(grid.to_display(toward)),
        ),
    };
    let mut gains = vec![0.0; cols];
    let mut intensity = particles.to_vec();
    for u in 0..rows {
        let row = u * cols..(u + 1) * cols;
        shader.push_heights(&heights[row.clone()], &mut gains);
        for ((out, &g), ray) in intensity[row.clone()]
            .iter_mut()
            .zip(&gains)
            .zip(&rays[row])
        {
            *out += readings.source * g * ray.surface_light;
        }
    }
    intensity
}

/// The display intensities with every hit shaded by its smooth normal ([`crate::normals`]):
/// particles + I·G(∠(n, H))·(light at the surface), rows in parallel.
fn smooth_intensities(
    rays: &[RayResult],
    grid: &ViewGrid,
    readings: &ReportReadings,
    light_toward: Option<DVec3>,
    solid: &SolidMask,
    particles: &[f64],
) -> Vec<f64> {
    use rayon::prelude::*;
    let cols = grid.cols;
    let lighting = FacetLighting::toward(match light_toward {
        Some(toward) => grid.to_display(toward),
        None => DVec3::new(0.0, 0.0, -1.0),
    });
    let mut intensity = particles.to_vec();
    intensity
        .par_chunks_mut(cols.max(1))
        .enumerate()
        .for_each(|(row, out)| {
            for (col, value) in out.iter_mut().enumerate() {
                let ray = &rays[row * cols + col];
                if !ray.hit.is_finite() {
                    continue;
                }
                let at = grid.ray_origin(row, col) + grid.w * ray.hit;
                let normal = solid
                    .normal_at(at, grid.spacing)
                    .map_or(DVec3::new(0.0, 0.0, -1.0), |n| grid.to_display(n));
                *value +=
                    readings.source * smooth_gain(normal, &lighting, readings) * ray.surface_light;
            }
        });
    intensity
}
