//! Obstacle shading (Ch. 4, five rows held) and display intensity I·(R + G·Iₜ,S−1·B) (A12)
//! of finished columns.

use crate::model::ObstacleLight;
use crate::obstacle::NO_SURFACE;
use crate::obstacle::ObstacleShader;
use crate::particles::SlabColumn;
use formats::source::Dims;

use super::*;

/// Obstacle shading (Ch. 4, five rows held) and display intensity I·(R + G·Iₜ,S−1·B) (A12) of
/// finished columns in natural layout.
pub(super) fn shade(
    dims: Dims,
    options: &RenderOptions,
    columns: impl Iterator<Item = SlabColumn>,
) -> Rendering {
    let mut inputs = ShadeInputs::new(dims, options);
    inputs.put(0, columns);
    inputs.finish()
}

/// What obstacle shading and the display intensity need of every finished column, in the
/// display frame: ΣIᵣ·I, the obstacle depth S and the light reaching the obstacle. Filled from
/// columns in natural layout, all at once or block by block in any order
/// ([`slab::render_concurrent`] puts each block in as it is done), then shaded by
/// [`ShadeInputs::finish`].
pub(super) struct ShadeInputs {
    pub(super) dims: Dims,
    pub(super) options: RenderOptions,
    pub(super) surface: Vec<u32>,
    pub(super) particles: Vec<f64>,
    pub(super) hit_light: Vec<f64>,
    /// Columns put in so far.
    pub(super) filled: usize,
}

impl ShadeInputs {
    /// Empty inputs (no obstacle, no particle light) for the display of `dims` under `options`.
    pub(super) fn new(dims: Dims, options: &RenderOptions) -> Self {
        let (rows, cols, _) = display_shape(dims, options.view);
        let n = rows * cols;
        Self {
            dims,
            options: *options,
            surface: vec![NO_SURFACE; n],
            particles: vec![0.0; n],
            hit_light: vec![0.0; n],
            filled: 0,
        }
    }

    /// The display columns number.
    pub(super) fn len(&self) -> usize {
        self.particles.len()
    }

    /// Columns put in so far.
    pub(super) fn filled(&self) -> usize {
        self.filled
    }

    /// Put in the finished columns that start at natural column `first` (at most up to the last
    /// column; each column once).
    pub(super) fn put(&mut self, first: usize, columns: impl IntoIterator<Item = SlabColumn>) {
        let readings = self.options.readings;
        let display = natural_to_display_from(self.dims, self.options.view, first);
        for (column, d) in columns.into_iter().zip(display) {
            self.filled += 1;
            self.particles[d] = readings.source * column.segment.reflected;
            if let Some(depth) = column.hit {
                self.surface[d] = depth;
                self.hit_light[d] = match readings.obstacle_light {
                    ObstacleLight::Transmitted => column.segment.transmitted,
                    ObstacleLight::Source => 1.0,
                } * column.segment.returned;
            }
        }
    }

    /// Shade the obstacles and add their light: the picture.
    pub(super) fn finish(self) -> Rendering {
        let Self {
            dims,
            options,
            surface,
            particles,
            hit_light,
            ..
        } = self;
        let (rows, cols, depth) = display_shape(dims, options.view);
        let readings = options.readings;
        let mut shader = ObstacleShader::new(cols, &readings);
        let mut gains = vec![0.0; cols];
        // I = particles + source·G·light, written over the light (its memory is already
        // touched: no fresh 2 MiB to fault in and copy at the end of a 512² render).
        let mut intensity = hit_light;
        for u in 0..rows {
            let row = u * cols..(u + 1) * cols;
            shader.push_row(&surface[row.clone()], &mut gains);
            for ((out, &g), &p) in intensity[row.clone()]
                .iter_mut()
                .zip(&gains)
                .zip(&particles[row])
            {
                let light = *out;
                *out = p + readings.source * g * light;
            }
        }
        Rendering {
            rows,
            cols,
            depth,
            intensity,
            particles,
            surface,
            readings,
        }
    }
}
