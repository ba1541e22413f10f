//! One z-slab of an `exact` rotated view (light at the eye) and the composition of a ray's slab
//! parts into the serial ray result, bit for bit (`volume --mpi`).

use crate::bricks::TreeFold;
use crate::error::VolumeError;
use crate::model::{ObstacleLight, ReportReadings};
use crate::particles::{PathOptics, SlabColumn};
use crate::render::Rendering;
use crate::view::ViewGrid;
use formats::source::{Dims, Volume};
use rayon::prelude::*;

use super::exact::*;
use super::shading::shade_picture;
use super::*;
use crate::normals::SolidMask;

/// One ray's part inside one z-slab of the lattice (`exact`, light at the eye): its runs in the
/// order the ray crosses them, each from the identity (the last marked `hit` if the ray stops
/// at a solid cube in the slab), the distance to that cube, and the cubes crossed in the slab.
/// The runs are a contiguous stretch of the serial renderer's run sequence for the ray: slab
/// boundaries are brick boundaries, so no run spans two slabs.
#[derive(Debug, Clone, PartialEq)]
pub struct SlabRay {
    /// The runs, front first; empty if the ray misses the slab.
    pub runs: Vec<SlabColumn>,
    /// Distance to the solid cube where the ray stops in this slab, or +∞.
    pub hit: f64,
    /// Cubes crossed inside the slab (up to and including the solid one).
    pub crossings: u64,
}

impl SlabRay {
    /// The part of a ray that misses the slab (or of any ray in a slab of no planes).
    pub const MISSED: Self = Self {
        runs: Vec::new(),
        hit: f64::INFINITY,
        crossings: 0,
    };
}

/// Compose one ray from its slab parts in the order the ray meets the slabs: the runs pushed in
/// order into a [`TreeFold`] up to and including the first run that carries a hit (the serial
/// march stops there), finished as the serial renderer finishes a ray (light at the eye). Also
/// returns the cubes the serial march crosses: the parts' crossings up to the hit.
pub fn compose_slab_rays<'a>(
    parts: impl IntoIterator<Item = &'a SlabRay>,
    readings: &ReportReadings,
) -> (RayResult, u64) {
    let mut fold = TreeFold::new();
    let mut hit = f64::INFINITY;
    let mut crossings = 0;
    'parts: for part in parts {
        crossings += part.crossings;
        for run in &part.runs {
            fold.push(*run);
            if run.hit.is_some() {
                hit = part.hit;
                break 'parts;
            }
        }
    }
    let column = fold.finish().segment;
    let incident = if readings.obstacle_light == ObstacleLight::Source {
        1.0
    } else {
        column.transmitted
    };
    (RayResult::from_column(column, hit, incident), crossings)
}

/// Check that `options` ask for what [`march_exact_slab`] renders: `exact`, light at the eye.
pub(super) fn check_slab_options(options: &RotatedOptions) -> Result<(), VolumeError> {
    options.readings.validate()?;
    if options.method != Method::Exact || options.light.is_some() {
        return Err(VolumeError::InvalidView(
            "a z-slab of a rotated view is rendered by `exact` with the light at the eye only"
                .into(),
        ));
    }
    Ok(())
}

/// The parts of every ray of the rotated view of a `full`-sized lattice inside the z-slab held
/// by `slab` (planes `first_plane …` of the lattice, all of i and j), picture order
/// (`row·cols + col`); `exact` with the light at the eye only. Composing every slab's parts
/// with [`compose_slab_rays`] gives the serial renderer's ray results bit for bit.
pub fn march_exact_slab(
    slab: &Volume,
    first_plane: usize,
    full: Dims,
    options: &RotatedOptions,
) -> Result<Vec<SlabRay>, VolumeError> {
    check_slab_options(options)?;
    let sd = slab.dims();
    if sd.nx != full.nx || sd.ny != full.ny || first_plane + sd.nz > full.nz {
        return Err(VolumeError::InvalidView(format!(
            "a slab of {}×{}×{} from plane {first_plane} does not fit a {}×{}×{} lattice",
            sd.nx, sd.ny, sd.nz, full.nx, full.ny, full.nz
        )));
    }
    let grid = ViewGrid::new(full, &options.view)?;
    let readings = options.readings;
    let optics = PathOptics::new(&readings, 1.0);
    let context = ExactContext::new(
        &grid,
        slab.data(),
        full,
        first_plane * full.plane_len(),
        &optics,
        &readings,
        None,
    );
    let planes = first_plane..first_plane + sd.nz;
    let (rows, cols) = (grid.rows, grid.cols);
    let mut rays = vec![SlabRay::MISSED; rows * cols];
    let band_len = (BAND_ROWS * cols).max(1);
    let march = |(b, out): (usize, &mut [SlabRay])| {
        context.for_each_in_band(out.len(), |r, c| {
            out[r * cols + c] = context.march_slab_ray(b * BAND_ROWS + r, c, &planes);
        });
    };
    if options.parallel {
        rays.par_chunks_mut(band_len).enumerate().for_each(march);
    } else {
        rays.chunks_mut(band_len).enumerate().for_each(march);
    }
    Ok(rays)
}

/// The serial `exact` ray results of `volume` in picture order (light at the eye), and the
/// cubes crossed: what [`render_rotated`] shades into its picture.
pub fn exact_ray_results(
    volume: &Volume,
    options: &RotatedOptions,
) -> Result<(Vec<RayResult>, u64), VolumeError> {
    check_slab_options(options)?;
    let grid = ViewGrid::new(volume.dims(), &options.view)?;
    let (rays, samples, _) = march_exact(volume, &grid, options)?;
    Ok((rays, samples))
}

/// The picture of the rotated view of a `dims` lattice from its ray results (picture order,
/// light at the eye): the obstacle shading on the picture grid and the display intensities,
/// exactly as [`render_rotated`] makes them. The facets of a pixel read the S of its
/// neighbouring pixels ([`ObstacleShader::push_heights`](crate::obstacle::ObstacleShader::push_heights)), so all ray results are needed.
pub fn picture_from_ray_results(
    rays: &[RayResult],
    dims: Dims,
    options: &RotatedOptions,
) -> Result<Rendering, VolumeError> {
    picture_from_ray_results_with_solid(rays, dims, options, None)
}

/// [`picture_from_ray_results`] with the lattice's solid voxels for `--normals smooth`
/// (`Some`: smooth normals, [`crate::normals`]; `None`: the report's facets).
pub fn picture_from_ray_results_with_solid(
    rays: &[RayResult],
    dims: Dims,
    options: &RotatedOptions,
    solid: Option<&SolidMask>,
) -> Result<Rendering, VolumeError> {
    check_slab_options(options)?;
    let grid = ViewGrid::new(dims, &options.view)?;
    if rays.len() != grid.rows * grid.cols {
        return Err(VolumeError::InvalidView(format!(
            "{} ray results for a picture of {}×{}",
            rays.len(),
            grid.rows,
            grid.cols
        )));
    }
    Ok(shade_picture(rays, &grid, options.readings, None, solid))
}
