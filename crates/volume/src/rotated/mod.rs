//! Rotated views (report Ch. 5.2): the eye anywhere around the volume, the light at the eye
//! (case 1) or apart from it (case 2, [`crate::lighting`], [`crate::phase`]), by either of the
//! report's two methods. The model is in `docs/volume.md` ("Chapter 5: rotated views, a separate
//! light, time sequences"), the speed in its "Speed" section.
//!
//! | module | idea |
//! |---|---|
//! | this file | the options ([`RotatedOptions`], [`Method`], [`Light`]), a ray's result, [`render_rotated`] |
//! | `exact` | method (a): each ray marched through the original lattice by the 3-D DDA ([`crate::dda`]); a cube crossed over ℓ cube edges reflects R(N·ℓ) = (1 − (1−α)^{2Nℓ})/(2 − α) (Eq. 3.2 at a real plane count; the report's R(N) at ℓ = 1, so rotation 0 is the axis-aligned render bit for bit); the ray's runs cut and folded by the depth-brick rule ([`crate::bricks`]); bands of 16 rows on all cores, each dispatched to the widest vector unit (the same bits) |
//! | `slab` | the same march restricted to one z-slab of whole bricks, and the composition of a ray's slab parts into the serial result (`volume --mpi`; [`crate::distributed`]) |
//! | `shading` | ray results → picture: S on the picture grid shaded by [`crate::obstacle::ObstacleShader`] (Ch. 4), lit from the eye or the separate light |
//! | `nearest` | method (b): cube (or sub-cube) centres moved to their nearest cell of a view-aligned lattice (mass conserving), then the axis-aligned renderer ([`crate::render`]) |
//!
//! Case 2 (separate light L): a crossed cube scatters I·T_in·R(N·ℓ)·4πp(θ) toward the eye,
//! dimmed by B = Π(1−α)^{N·ℓ} in front (A3's rule); a solid surface reflects I·T_in·G(β_H)·B.
//! With L = E, the isotropic phase function, `ObstacleLight::Transmitted` and an axis-aligned
//! view this is the Ch. 3–4 render with A3, to the f32 rounding of T_in.

use crate::error::VolumeError;
use crate::model::ReportReadings;
use crate::normals::Normals;
use crate::particles::ColumnSegment;
use crate::phase::PhaseFunction;
use crate::render::{RenderOptions, Rendering, render_volume};
use crate::view::{ViewGrid, ViewSetup};
use formats::source::Volume;
use glam::DVec3;

mod exact;
mod nearest;
mod shading;
pub(crate) use shading::shade_picture;
mod slab;
#[cfg(test)]
mod tests;

use exact::render_exact;
pub use nearest::resample_nearest;
use nearest::resample_nearest_with;
pub use slab::{
    SlabRay, compose_slab_rays, exact_ray_results, march_exact_slab, picture_from_ray_results,
    picture_from_ray_results_with_solid,
};

/// Which of the report's two methods renders a rotated view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// March rays through the original lattice (3-D DDA, fractional plane counts).
    #[default]
    Exact,
    /// Rotate cube centres into a view-aligned lattice, then the axis-aligned renderer.
    Nearest,
    /// Shear the slices across the principal axis, composite, warp ([`crate::shear_warp`]).
    ShearWarp,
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
    /// Obstacle normals: the report's facets (default) or smooth ([`crate::normals`]).
    pub normals: Normals,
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
            normals: Normals::Facets,
        }
    }
}

/// Largest `oversample` accepted (m³ sub-cubes per cube).
pub const MAX_OVERSAMPLE: usize = 16;

/// One ray's result: the particles' ΣIᵣ/I and, at a solid cube, its distance and the light
/// there (times the return dimming).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayResult {
    /// ΣIᵣ/I of the particles in front of the solid cube (or along the whole ray).
    pub reflected: f64,
    /// Distance to the first solid cube (physical), or +∞.
    pub hit: f64,
    /// Light the surface reflects, before G: (Iₜ or T_in or 1)·B.
    pub surface_light: f64,
}

impl RayResult {
    /// A ray that crossed nothing.
    pub const EMPTY: Self = Self {
        reflected: 0.0,
        hit: f64::INFINITY,
        surface_light: 0.0,
    };

    /// The result of a ray whose runs folded to `column`, with the solid cube at `hit` (+∞:
    /// none) lit by `incident` (Iₜ, T_in or 1).
    fn from_column(column: ColumnSegment, hit: f64, incident: f64) -> Self {
        Self {
            reflected: column.reflected,
            hit,
            surface_light: if hit.is_finite() {
                incident * column.returned
            } else {
                0.0
            },
        }
    }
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
        Method::ShearWarp => {
            crate::shear_warp::render_shear_warp(volume, options).map(|(r, s)| (r, s.march()))
        }
        Method::Nearest => {
            if options.oversample == 0 || options.oversample > MAX_OVERSAMPLE {
                return Err(VolumeError::InvalidView(format!(
                    "--oversample {} must be 1…{MAX_OVERSAMPLE}",
                    options.oversample
                )));
            }
            let aligned =
                resample_nearest_with(volume, &grid, options.oversample, options.parallel);
            match options.light {
                None if options.normals == Normals::Smooth => {
                    // the axis-aligned renderer has the report's facets only; rotation 0 of
                    // `exact` is that renderer bit for bit, with smooth normals at its hits
                    let local = RotatedOptions {
                        view: ViewSetup::default(),
                        ..*options
                    };
                    let g = ViewGrid::new(aligned.dims(), &local.view)?;
                    render_exact(&aligned, &g, &local)
                }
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
