//! Rotated views (report Ch. 5.2): the eye anywhere around the volume, light at the eye (case 1)
//! or a separate light (case 2, [`crate::lighting`] and [`crate::phase`]), by either of the
//! report's two methods.
//!
//! ## (a) `exact`: march each ray through the original lattice
//! Every display unit casts a ray along the view direction ([`crate::view`]) and the 3-D DDA
//! ([`crate::dda`]) gives each cube it crosses with the ray's length ℓ inside it, in cube edges.
//! **Plane rule:** a cube of density D holds N = ⌊s·D/a⌋ planes (Eq. 3.1; N = s·D/a with the
//! fractional reading A5) spread through its volume, so a path of ℓ cube edges crosses N·ℓ of
//! them; the cube reflects R(N·ℓ) = (1 − (1−α)^{2Nℓ})/(2 − α), the closed form of Eq. 3.2 at a
//! real plane count, so a corner clipped by the ray contributes its fraction instead of being
//! floored away. At ℓ = 1 (every cube of an axis-aligned ray) this is the report's R(N)
//! exactly. The column loop is the report's: Iᵣ = R·Iₜ, ΣIᵣ += Iᵣ, Iₜ −= Iᵣ, and option A3 dims
//! the return by (1−α)^{N·ℓ}. The ray stops at its first solid cube; S is the distance from the
//! near plane of the turned box to the point where the ray enters that cube, in display units,
//! and the surface is shaded by [`ObstacleShader::push_heights`] (T, facets, Torrance–Sparrow of
//! Ch. 4 on the picture grid).
//!
//! ## (b) `nearest`: rotate the lattice, then render along an axis
//! The centre of every cube (or of each of its m³ sub-cubes, `oversample` m) is rotated into a
//! lattice of cubes of edge `ray_spacing` aligned with the view, and its share of the density
//! added to the cube it falls in (nearest cell, mass conserving: D' = Σ D·V/(m³·V') in planes
//! per new cube edge); a solid centre makes its cell solid. The axis-aligned renderer
//! ([`crate::render`]) then renders the new lattice along +k. Cells that receive no centre are
//! empty (the method's known speckle at 45°, which oversampling removes).
//!
//! ## Separate light (case 2)
//! With a light direction L, each crossed cube scatters toward the eye
//! I·T_in·R(N·ℓ)·4πp(θ) where T_in is the light reaching it ([`crate::lighting::LightField`]),
//! 4πp(θ) the phase function relative to isotropic ([`crate::phase`]), and the result is dimmed
//! on its way to the eye by B = Π(1−α)^{N·ℓ} over the cubes in front (option A3's rule, always on
//! under a separate light). A solid cube's surface reflects I·T_in·G(β_H)·B, β_H the angle
//! between the facet normal and the half vector of L and E, zero for facets turned from the
//! light ([`crate::obstacle::FacetLighting`]). **Coincidence with Ch. 3:** with L = E, the
//! isotropic phase function (or g = 0), `ObstacleLight::Transmitted` and an axis-aligned view,
//! T_in is the report's Iₜ,ₖ₋₁, θ = π gives factor 1, β_H = β, and the picture equals the
//! Ch. 3–4 render with option A3 (`return_attenuation`) to the f32 rounding of T_in.

use crate::dda::Lattice;
use crate::error::VolumeError;
use crate::lighting::LightField;
use crate::model::{ObstacleLight, PlaneCount, ReportReadings};
use crate::obstacle::{FacetLighting, NO_SURFACE, ObstacleShader};
use crate::particles::CubeOptics;
use crate::phase::PhaseFunction;
use crate::render::{RenderOptions, Rendering, render_volume};
use crate::source::{Dims, Volume};
use crate::view::{ViewGrid, ViewSetup};
use glam::DVec3;
use rayon::prelude::*;

/// Which of the report's two methods renders a rotated view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// March rays through the original lattice (3-D DDA, fractional plane counts).
    #[default]
    Exact,
    /// Rotate cube centres into a view-aligned lattice, then the axis-aligned renderer.
    Nearest,
}

/// A light source apart from the eye.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// Direction from the volume toward the light (physical; any length).
    pub toward: DVec3,
    /// Phase function of single scattering.
    pub phase: PhaseFunction,
}

/// Everything a rotated render needs besides the data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotatedOptions {
    /// Model parameters and readings.
    pub readings: ReportReadings,
    /// Eye, spacing and ray spacing.
    pub view: ViewSetup,
    /// Exact or nearest.
    pub method: Method,
    /// A separate light (`None`: the light at the eye, case 1).
    pub light: Option<Light>,
    /// Sub-cubes per axis per cube for `nearest` (1: the cube centres only).
    pub oversample: usize,
    /// Use all cores (results do not depend on it).
    pub parallel: bool,
}

impl Default for RotatedOptions {
    fn default() -> Self {
        Self {
            readings: ReportReadings::default(),
            view: ViewSetup::default(),
            method: Method::Exact,
            light: None,
            oversample: 1,
            parallel: true,
        }
    }
}

/// Largest `oversample` accepted (m³ sub-cubes per cube).
pub const MAX_OVERSAMPLE: usize = 16;

/// R and B for a path of ℓ cube edges through a cube, by the plane rule of the module docs.
#[derive(Debug, Clone)]
pub struct PathOptics {
    optics: CubeOptics,
    /// ℓ, in cube edges (1 uses the report's table).
    length: f64,
    planes_per_density: f64,
    floor: bool,
    /// ln(1−α).
    log_keep: f64,
    /// 2 − α.
    denominator: f64,
}

impl PathOptics {
    /// Optics for paths of `length` cube edges under `readings`.
    pub fn new(readings: &ReportReadings, length: f64) -> Self {
        Self {
            optics: CubeOptics::new(readings),
            length,
            planes_per_density: readings.density_scale / readings.approx,
            floor: readings.planes == PlaneCount::Floor,
            log_keep: (-readings.alpha).ln_1p(),
            denominator: 2.0 - readings.alpha,
        }
    }

    /// N: planes in a cube of density `d` (⌊s·D/a⌋ or s·D/a).
    #[inline]
    pub fn planes(&self, d: f32) -> f64 {
        let x = d as f64 * self.planes_per_density;
        if self.floor { x as u64 as f64 } else { x }
    }

    /// R(N·ℓ) for this optics' ℓ.
    #[inline]
    pub fn reflectance(&self, d: f32) -> f64 {
        self.reflectance_over(d, self.length)
    }

    /// R(N·ℓ) for a path of `length` cube edges (the table's R(N) at ℓ = 1).
    #[inline]
    pub fn reflectance_over(&self, d: f32, length: f64) -> f64 {
        if length == 1.0 {
            return self.optics.reflectance(d);
        }
        let planes = self.planes(d) * length;
        -(2.0 * planes * self.log_keep).exp_m1() / self.denominator
    }

    /// (1−α)^{N·ℓ} for a path of `length` cube edges.
    #[inline]
    pub fn back_over(&self, d: f32, length: f64) -> f64 {
        if length == 1.0 {
            return self.optics.back_transmittance(d);
        }
        (self.planes(d) * length * self.log_keep).exp()
    }
}

/// One ray's result: the particles' ΣIᵣ/I and, at a solid cube, its distance and the light
/// there (times the return dimming).
#[derive(Debug, Clone, Copy, PartialEq)]
struct RayResult {
    reflected: f64,
    /// Distance to the first solid cube (physical), or +∞.
    hit: f64,
    /// Light the surface reflects, before G: (Iₜ or T_in or 1)·B.
    surface_light: f64,
}

/// Cubes visited per second of rotated rendering are counted from this (benchmarks and the CLI
/// summary line): the number of DDA crossings of the last render.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MarchStats {
    /// Rays cast.
    pub rays: u64,
    /// Cubes crossed (samples).
    pub samples: u64,
}

/// Render `volume` from the view of `options` (module docs).
pub fn render_rotated(volume: &Volume, options: &RotatedOptions) -> Result<Rendering, VolumeError> {
    render_rotated_with_stats(volume, options).map(|(r, _)| r)
}

/// [`render_rotated`] and the number of rays and samples it took.
pub fn render_rotated_with_stats(
    volume: &Volume,
    options: &RotatedOptions,
) -> Result<(Rendering, MarchStats), VolumeError> {
    options.readings.validate()?;
    if let Some(light) = &options.light {
        light.phase.validate()?;
    }
    let grid = ViewGrid::new(volume.dims(), &options.view)?;
    match options.method {
        Method::Exact => render_exact(volume, &grid, options),
        Method::Nearest => {
            if options.oversample == 0 || options.oversample > MAX_OVERSAMPLE {
                return Err(VolumeError::InvalidView(format!(
                    "oversample {} must be 1…{MAX_OVERSAMPLE}",
                    options.oversample
                )));
            }
            let aligned = resample_nearest(volume, &grid, options.oversample);
            match options.light {
                None => {
                    let r = render_volume(
                        &aligned,
                        &RenderOptions {
                            readings: options.readings,
                            parallel: options.parallel,
                            ..Default::default()
                        },
                    )?;
                    let d = aligned.dims();
                    let stats = MarchStats {
                        rays: (d.nx * d.ny) as u64,
                        samples: d.len() as u64,
                    };
                    Ok((r, stats))
                }
                Some(light) => {
                    let local = RotatedOptions {
                        view: ViewSetup::default(),
                        light: Some(Light {
                            toward: grid.to_display(light.toward),
                            ..light
                        }),
                        ..*options
                    };
                    let g = ViewGrid::new(aligned.dims(), &local.view)?;
                    render_exact(&aligned, &g, &local)
                }
            }
        }
    }
}

/// Method (a) over `grid`.
fn render_exact(
    volume: &Volume,
    grid: &ViewGrid,
    options: &RotatedOptions,
) -> Result<(Rendering, MarchStats), VolumeError> {
    let readings = options.readings;
    let optics = PathOptics::new(&readings, 1.0);
    let lattice = Lattice {
        dims: volume.dims(),
        spacing: grid.spacing,
    };
    let data = volume.data();
    let (rows, cols) = (grid.rows, grid.cols);
    let inv_edge = 1.0 / grid.cube_edge;
    let light = match options.light {
        None => None,
        Some(l) => {
            let toward = l.toward.normalize_or_zero();
            let field = LightField::compute(
                volume,
                grid.spacing,
                grid.cube_edge,
                toward,
                &readings,
                options.parallel,
            )?;
            let phase = l.phase.relative(-toward.dot(grid.toward_eye()));
            Some((field, phase, toward))
        }
    };
    let a3 = readings.return_attenuation;
    let obstacle_source = readings.obstacle_light == ObstacleLight::Source;
    let march_row = |row: usize, out: &mut [RayResult]| -> u64 {
        let mut samples = 0u64;
        for (col, result) in out.iter_mut().enumerate() {
            let origin = grid.ray_origin(row, col);
            let mut reflected = 0.0f64;
            let mut transmitted = 1.0f64;
            let mut returned = 1.0f64;
            let mut hit = f64::INFINITY;
            let mut surface_light = 0.0;
            match &light {
                None => lattice.march(origin, grid.w, f64::NEG_INFINITY, |x| {
                    samples += 1;
                    let d = data[x.voxel];
                    if d == f32::INFINITY {
                        hit = x.entry;
                        surface_light = if obstacle_source { 1.0 } else { transmitted } * returned;
                        return false;
                    }
                    if optics.planes(d) == 0.0 {
                        return true;
                    }
                    let length = x.length * inv_edge;
                    let ir = optics.reflectance_over(d, length) * transmitted;
                    reflected += ir * returned;
                    transmitted -= ir;
                    if a3 {
                        returned *= optics.back_over(d, length);
                    }
                    true
                }),
                Some((field, phase, _)) => lattice.march(origin, grid.w, f64::NEG_INFINITY, |x| {
                    samples += 1;
                    let d = data[x.voxel];
                    let lit = field.incoming[x.voxel] as f64;
                    if d == f32::INFINITY {
                        hit = x.entry;
                        surface_light = if obstacle_source { 1.0 } else { lit } * returned;
                        return false;
                    }
                    if optics.planes(d) == 0.0 {
                        return true;
                    }
                    let length = x.length * inv_edge;
                    let ir = optics.reflectance_over(d, length) * lit * phase;
                    reflected += ir * returned;
                    returned *= optics.back_over(d, length);
                    true
                }),
            }
            *result = RayResult {
                reflected,
                hit,
                surface_light,
            };
        }
        samples
    };
    let mut rays = vec![
        RayResult {
            reflected: 0.0,
            hit: f64::INFINITY,
            surface_light: 0.0
        };
        rows * cols
    ];
    let samples: u64 = if options.parallel {
        rays.par_chunks_mut(cols.max(1))
            .enumerate()
            .map(|(r, out)| march_row(r, out))
            .sum()
    } else {
        rays.chunks_mut(cols.max(1))
            .enumerate()
            .map(|(r, out)| march_row(r, out))
            .sum()
    };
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
    let mut shader = match &light {
        None => ObstacleShader::new(cols, &readings),
        Some((_, _, toward)) => ObstacleShader::with_lighting(
            cols,
            &readings,
            FacetLighting::toward(grid.to_display(*toward)),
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
    Ok((
        Rendering {
            rows,
            cols,
            depth: grid.depth,
            intensity,
            particles,
            surface,
            readings,
        },
        MarchStats {
            rays: n as u64,
            samples,
        },
    ))
}

/// Method (b): the view-aligned lattice of `grid` (rows × cols × depth, i = row, j = column,
/// k = depth) holding the densities of `volume` moved to their nearest cell (module docs).
pub fn resample_nearest(volume: &Volume, grid: &ViewGrid, oversample: usize) -> Volume {
    let src = volume.dims();
    let dims = Dims {
        nx: grid.rows,
        ny: grid.cols,
        nz: grid.depth,
    };
    let m = oversample.max(1);
    let s = grid.spacing;
    // D' = D·(V/m³)/V'·(step/h): mass per new cube, in planes per new cube edge.
    let volume_ratio = (s.x * s.y * s.z) / (grid.step * grid.step * grid.step);
    let weight = (volume_ratio * (grid.step / grid.cube_edge) / (m * m * m) as f64) as f32;
    let inv_step = 1.0 / grid.step;
    let mut out = vec![0.0f32; dims.len()];
    let data = volume.data();
    let sub = |c: usize, a: usize| c as f64 + (a as f64 + 0.5) / m as f64;
    for k in 0..src.nz {
        for j in 0..src.ny {
            for i in 0..src.nx {
                let d = data[i + src.nx * (j + src.ny * k)];
                if d == 0.0 {
                    continue;
                }
                let share = if d == f32::INFINITY { d } else { d * weight };
                for ck in 0..m {
                    for cj in 0..m {
                        for ci in 0..m {
                            let p =
                                DVec3::new(sub(i, ci) * s.x, sub(j, cj) * s.y, sub(k, ck) * s.z);
                            let r = ((p.dot(grid.u) - grid.min.x) * inv_step).floor();
                            let c = ((p.dot(grid.v) - grid.min.y) * inv_step).floor();
                            let w = ((p.dot(grid.w) - grid.min.z) * inv_step).floor();
                            if r < 0.0 || c < 0.0 || w < 0.0 {
                                continue;
                            }
                            let (r, c, w) = (r as usize, c as usize, w as usize);
                            if r < dims.nx && c < dims.ny && w < dims.nz {
                                out[r + dims.nx * (c + dims.ny * w)] += share;
                            }
                        }
                    }
                }
            }
        }
    }
    Volume::new(dims, out).unwrap_or_else(|e| unreachable!("sums of valid densities: {e}"))
}
