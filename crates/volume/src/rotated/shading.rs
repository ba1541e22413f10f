//! Ray results → the rotated picture: obstacle shading on the picture grid and intensities.

use crate::model::ReportReadings;
use crate::obstacle::{FacetLighting, NO_SURFACE, ObstacleShader};
use crate::render::Rendering;
use crate::view::ViewGrid;
use glam::DVec3;

use super::*;

/// The picture from the ray results of `grid` (picture order): obstacle shading on the picture
/// grid (lit from `light_toward`, a unit direction, or from the eye) and the intensities.
pub(super) fn shade_picture(
    rays: &[RayResult],
    grid: &ViewGrid,
    readings: ReportReadings,
    light_toward: Option<DVec3>,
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
    let mut shader = match light_toward {
        None => ObstacleShader::new(cols, &readings),
        Some(toward) => ObstacleShader::with_lighting(
            cols,
            &readings,
            FacetLighting::toward(grid.to_display(toward)),
        ),
    };
    let mut gains = vec![0.0; cols];
    let mut intensity = particles.clone();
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
