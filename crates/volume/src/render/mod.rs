//! The streamed front-to-back renderer (report Ch. 3.2 and Ch. 4, last paragraph).
//!
//! Planes are consumed in viewing order; each column (display unit) keeps its running sum of
//! reflections R, its transmitted light T and (option A3) its back-transmittance B. When a column
//! meets its first obstacle voxel (+∞) at depth S, the light reaching it (Iₜ,S−1) is remembered and
//! the column stops. After the last plane the obstacle surface S is shaded row by row with
//! [`ObstacleShader`] (five rows held, as in the report) and the display intensity is
//! I·(R + G·Iₜ,S−1·B) (A12).
//!
//! Memory: the column state (≈ 40 bytes per display unit) plus the planes of one slab; nothing
//! grows with the number of planes. Threads: the columns of a slab are split into chunks that
//! run in parallel with rayon; every column sees its cubes in the same order as the serial loop,
//! so results do not depend on the number of threads (and equal [`column_serial`] bit for bit).
//! Slabs on separate machines would combine with [`crate::particles::SlabColumn::then`].
//!
//! ## View axes
//! The light and eye lie on one axis of the data (Ch. 5.2 without full rotation). Streaming stays
//! in file order for every axis: along z a column takes one voxel from each plane; along x or y a
//! column lies inside one plane. The display frame (u = display i, v = display j, w = depth) is
//! a cyclic permutation of (x, y, z), so it stays left-handed like the report's Fig. 3.2.1:
//! z: (x, y, z); x: (y, z, x); y: (z, x, y). Looking along the negative axis reverses w and
//! mirrors u, keeping the frame left-handed.
//!
//! [`column_serial`]: crate::particles::column_serial

mod frame;
mod kernel;

use frame::natural_to_display;
pub use frame::{Axis, ViewAxis, display_shape};

use crate::error::VolumeError;
use crate::model::{ObstacleLight, ReportReadings};
use crate::obstacle::NO_SURFACE;
use crate::obstacle::ObstacleShader;
use crate::particles::CubeOptics;
use crate::source::{Dims, PlaneSource, Volume};
use kernel::{ColumnState, FloorKernel, Hit, NO_HIT, step_columns};
use rayon::prelude::*;

/// Everything the renderer needs besides the data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// The model parameters and interpretive choices.
    pub readings: ReportReadings,
    /// View axis.
    pub view: ViewAxis,
    /// Planes processed together per pass over the columns (cache blocking; results do not
    /// depend on it).
    pub slab_planes: usize,
    /// Use rayon's thread pool (results do not depend on it).
    pub parallel: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            readings: ReportReadings::default(),
            view: ViewAxis::default(),
            slab_planes: DEFAULT_SLAB_PLANES,
            parallel: true,
        }
    }
}

/// Planes per slab: 16 planes of a 1024-column chunk are 64 KiB, which with the chunk's column
/// state stays in a core's L2.
pub const DEFAULT_SLAB_PLANES: usize = 16;

/// Columns per parallel work item.
const CHUNK_COLUMNS: usize = 1024;

/// The finished view: intensities and obstacle depths in the display frame, u-major
/// (`index = u·cols + v`, u = display i, v = display j).
#[derive(Debug, Clone, PartialEq)]
pub struct Rendering {
    /// Extent of display i (u).
    pub rows: usize,
    /// Extent of display j (v).
    pub cols: usize,
    /// Planes along the view axis.
    pub depth: usize,
    /// Display intensity in grey levels (0 … source intensity; not clamped).
    pub intensity: Vec<f64>,
    /// The particles' part of it alone.
    pub particles: Vec<f64>,
    /// S: depth of the first obstacle voxel from the eye, or [`NO_SURFACE`].
    pub surface: Vec<u32>,
    /// The readings it was made with (display orientation, source intensity).
    pub readings: ReportReadings,
}

/// One parallel work item: a chunk of consecutive columns' state.
struct ColumnChunk<'a> {
    /// Chunk number (the first column is `index · chunk`).
    index: usize,
    /// The chunk's columns.
    columns: ColumnState<'a>,
}

/// Run `work` on every chunk of `chunk` columns of the column state (reflected, transmitted,
/// returned, hits), on all cores when `parallel`. Each column belongs to exactly one call, so the
/// result does not depend on `parallel` or on the scheduling.
fn for_each_column_chunk<W>(
    parallel: bool,
    chunk: usize,
    (refl, trans, back, hits): (&mut [f64], &mut [f64], &mut [f64], &mut [Hit]),
    work: W,
) where
    W: Fn(ColumnChunk<'_>) + Sync + Send,
{
    let item = |(index, (((reflected, transmitted), returned), hits))| ColumnChunk {
        index,
        columns: ColumnState {
            reflected,
            transmitted,
            returned,
            hits,
        },
    };
    if parallel {
        refl.par_chunks_mut(chunk)
            .zip(trans.par_chunks_mut(chunk))
            .zip(back.par_chunks_mut(chunk))
            .zip(hits.par_chunks_mut(chunk))
            .enumerate()
            .map(item)
            .for_each(work);
    } else {
        refl.chunks_mut(chunk)
            .zip(trans.chunks_mut(chunk))
            .zip(back.chunks_mut(chunk))
            .zip(hits.chunks_mut(chunk))
            .enumerate()
            .map(item)
            .for_each(work);
    }
}

/// Incremental renderer: push planes in [`Renderer::plane_order`], then [`Renderer::finish`].
pub struct Renderer {
    dims: Dims,
    options: RenderOptions,
    optics: CubeOptics,
    /// The fast kernel when the readings allow it (floor, saturating table).
    floor: Option<FloorKernel>,
    /// Column state in "natural" layout (see [`frame::natural_to_display`]).
    reflected: Vec<f64>,
    transmitted: Vec<f64>,
    returned: Vec<f64>,
    hits: Vec<Hit>,
    planes_done: usize,
}

impl Renderer {
    /// A renderer for a volume of `dims`.
    pub fn new(dims: Dims, options: RenderOptions) -> Result<Self, VolumeError> {
        options.readings.validate()?;
        let (rows, cols, _) = display_shape(dims, options.view);
        let columns = rows * cols;
        let optics = CubeOptics::new(&options.readings);
        Ok(Self {
            dims,
            floor: FloorKernel::new(&optics),
            optics,
            options,
            reflected: vec![0.0; columns],
            transmitted: vec![1.0; columns],
            returned: vec![1.0; columns],
            hits: vec![NO_HIT; columns],
            planes_done: 0,
        })
    }

    /// The order in which planes k must be pushed.
    pub fn plane_order(&self) -> Box<dyn Iterator<Item = usize>> {
        let nz = self.dims.nz;
        if self.options.view.axis == Axis::Z && self.options.view.reversed {
            Box::new((0..nz).rev())
        } else {
            Box::new(0..nz)
        }
    }

    /// Planes pushed so far.
    pub fn planes_done(&self) -> usize {
        self.planes_done
    }

    /// Push the next planes (each nx·ny densities, in [`Renderer::plane_order`]).
    pub fn push_planes(&mut self, planes: &[&[f32]]) {
        if planes.is_empty() {
            return;
        }
        match self.options.view.axis {
            Axis::Z => {
                if self.options.readings.return_attenuation {
                    self.push_z::<true>(planes)
                } else {
                    self.push_z::<false>(planes)
                }
            }
            Axis::X => {
                for plane in planes {
                    self.push_x(plane);
                    self.planes_done += 1;
                }
                return;
            }
            Axis::Y => {
                for plane in planes {
                    self.push_y(plane);
                    self.planes_done += 1;
                }
                return;
            }
        }
        self.planes_done += planes.len();
    }

    /// View along z: every plane gives each column one cube. `RETURN_ATTENUATION` is A3.
    fn push_z<const RETURN_ATTENUATION: bool>(&mut self, planes: &[&[f32]]) {
        let optics = &self.optics;
        let floor = self.floor.as_ref();
        let depth0 = self.planes_done as u32;
        let work = |chunk: ColumnChunk<'_>| {
            let start = chunk.index * CHUNK_COLUMNS;
            let mut columns = chunk.columns;
            if let (Some(kernel), false) = (floor, RETURN_ATTENUATION) {
                kernel.step_planes(depth0, planes, start, columns.run());
                return;
            }
            for (p, plane) in planes.iter().enumerate() {
                let plane = &plane[start..start + columns.reflected.len()];
                step_columns::<RETURN_ATTENUATION>(
                    optics,
                    floor,
                    depth0 + p as u32,
                    plane,
                    &mut columns,
                );
            }
        };
        for_each_column_chunk(
            self.options.parallel,
            CHUNK_COLUMNS,
            (
                &mut self.reflected,
                &mut self.transmitted,
                &mut self.returned,
                &mut self.hits,
            ),
            work,
        );
    }

    /// View along x: column (y, z) is row y of plane z, folded along x.
    fn push_x(&mut self, plane: &[f32]) {
        let Dims { nx, ny, .. } = self.dims;
        let z = self.planes_done;
        let optics = &self.optics;
        let floor = self.floor.as_ref();
        let readings = self.options.readings;
        let reversed = self.options.view.reversed;
        let range = z * ny..(z + 1) * ny;
        // one column per chunk: chunk y is the column of row y
        let work = |chunk: ColumnChunk<'_>| {
            let y = chunk.index;
            let mut columns = chunk.columns;
            let row = &plane[y * nx..(y + 1) * nx];
            for step in 0..nx {
                let x = if reversed { nx - 1 - step } else { step };
                let d = std::slice::from_ref(&row[x]);
                if readings.return_attenuation {
                    step_columns::<true>(optics, floor, step as u32, d, &mut columns);
                } else {
                    step_columns::<false>(optics, floor, step as u32, d, &mut columns);
                }
            }
        };
        let refl = &mut self.reflected[range.clone()];
        let trans = &mut self.transmitted[range.clone()];
        let back = &mut self.returned[range.clone()];
        let hits = &mut self.hits[range];
        for_each_column_chunk(self.options.parallel, 1, (refl, trans, back, hits), work);
    }

    /// View along y: column (x, z) lies in plane z, folded over the rows y.
    fn push_y(&mut self, plane: &[f32]) {
        let Dims { nx, ny, .. } = self.dims;
        let z = self.planes_done;
        let optics = &self.optics;
        let floor = self.floor.as_ref();
        let readings = self.options.readings;
        let reversed = self.options.view.reversed;
        let range = z * nx..(z + 1) * nx;
        let mut columns = ColumnState {
            reflected: &mut self.reflected[range.clone()],
            transmitted: &mut self.transmitted[range.clone()],
            returned: &mut self.returned[range.clone()],
            hits: &mut self.hits[range],
        };
        for step in 0..ny {
            let y = if reversed { ny - 1 - step } else { step };
            let row = &plane[y * nx..(y + 1) * nx];
            if readings.return_attenuation {
                step_columns::<true>(optics, floor, step as u32, row, &mut columns);
            } else {
                step_columns::<false>(optics, floor, step as u32, row, &mut columns);
            }
        }
    }

    /// (rows, cols, depth) of the display frame ([`display_shape`]).
    pub fn display_shape(&self) -> (usize, usize, usize) {
        display_shape(self.dims, self.options.view)
    }

    /// Shade the obstacle surface and produce the view.
    pub fn finish(self) -> Rendering {
        let (rows, cols, depth) = self.display_shape();
        let readings = self.options.readings;
        let n = rows * cols;
        let mut surface = vec![NO_SURFACE; n];
        let mut particles = vec![0.0; n];
        let mut hit_light = vec![0.0; n];
        for (c, d) in natural_to_display(self.dims, self.options.view).enumerate() {
            let hit = self.hits[c];
            surface[d] = hit.depth;
            particles[d] = readings.source * self.reflected[c];
            hit_light[d] = match readings.obstacle_light {
                ObstacleLight::Transmitted => hit.transmitted,
                ObstacleLight::Source => 1.0,
            } * hit.returned;
        }
        let mut shader = ObstacleShader::new(cols, &readings);
        let mut gains = vec![0.0; cols];
        let mut intensity = particles.clone();
        for u in 0..rows {
            let row = u * cols..(u + 1) * cols;
            shader.push_row(&surface[row.clone()], &mut gains);
            for ((out, &g), &light) in intensity[row.clone()]
                .iter_mut()
                .zip(&gains)
                .zip(&hit_light[row])
            {
                *out += readings.source * g * light;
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

/// Render any plane source, reading one slab of planes at a time into a reused buffer.
/// `progress(planes_done, planes_total)` is called after every slab.
pub fn render_source(
    source: &mut dyn PlaneSource,
    options: &RenderOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Rendering, VolumeError> {
    let dims = source.dims();
    let mut renderer = Renderer::new(dims, *options)?;
    let slab = options.slab_planes.max(1);
    let plen = dims.plane_len();
    let mut buffer = vec![0.0f32; plen * slab];
    let order: Vec<usize> = renderer.plane_order().collect();
    for ks in order.chunks(slab) {
        for (p, &k) in ks.iter().enumerate() {
            source.read_plane(k, &mut buffer[p * plen..(p + 1) * plen])?;
        }
        let planes: Vec<&[f32]> = buffer.chunks_exact(plen).take(ks.len()).collect();
        renderer.push_planes(&planes);
        progress(renderer.planes_done(), dims.nz);
    }
    Ok(renderer.finish())
}

/// Render an in-memory volume without copying it.
pub fn render_volume(volume: &Volume, options: &RenderOptions) -> Result<Rendering, VolumeError> {
    let mut renderer = Renderer::new(volume.dims(), *options)?;
    let order: Vec<usize> = renderer.plane_order().collect();
    for ks in order.chunks(options.slab_planes.max(1)) {
        let planes: Vec<&[f32]> = ks.iter().map(|&k| volume.plane(k)).collect();
        renderer.push_planes(&planes);
    }
    Ok(renderer.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::column_serial;

    fn volume(dims: Dims, f: impl Fn(usize, usize, usize) -> f32) -> Volume {
        let data = (0..dims.len())
            .map(|n| f(n % dims.nx, n / dims.nx % dims.ny, n / (dims.nx * dims.ny)))
            .collect();
        Volume::new(dims, data).unwrap()
    }

    fn test_volume() -> Volume {
        let dims = Dims::new(7, 5, 40).unwrap();
        volume(dims, |i, j, k| {
            if k > 30 && i > 2 {
                f32::INFINITY
            } else {
                ((i * 7 + j * 13 + k * 5) % 23) as f32 * 0.7
            }
        })
    }

    #[test]
    fn equals_serial_loop_bit_for_bit_at_any_slab_and_thread_setting() {
        let v = test_volume();
        let d = v.dims();
        for a3 in [false, true] {
            let readings = ReportReadings {
                return_attenuation: a3,
                ..Default::default()
            };
            let optics = CubeOptics::new(&readings);
            let reference = render_volume(
                &v,
                &RenderOptions {
                    readings,
                    slab_planes: 1,
                    parallel: false,
                    ..Default::default()
                },
            )
            .unwrap();
            for (slab, parallel) in [(3, true), (16, false), (100, true)] {
                let r = render_volume(
                    &v,
                    &RenderOptions {
                        readings,
                        slab_planes: slab,
                        parallel,
                        ..Default::default()
                    },
                )
                .unwrap();
                assert_eq!(r, reference);
            }
            for i in 0..d.nx {
                for j in 0..d.ny {
                    let col: Vec<f32> = (0..d.nz).map(|k| v.get(i, j, k)).collect();
                    let s = column_serial(&optics, a3, &col);
                    let idx = i * d.ny + j;
                    assert_eq!(reference.particles[idx], 255.0 * s.segment.reflected);
                    assert_eq!(reference.surface[idx], s.hit.unwrap_or(NO_SURFACE));
                }
            }
        }
    }

    #[test]
    fn every_axis_matches_explicit_columns() {
        let v = test_volume();
        let d = v.dims();
        let optics = CubeOptics::new(&ReportReadings::default());
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            for reversed in [false, true] {
                let opts = RenderOptions {
                    view: ViewAxis { axis, reversed },
                    ..Default::default()
                };
                let r = render_volume(&v, &opts).unwrap();
                let streamed = render_source(&mut v.planes(), &opts, &mut |_, _| {}).unwrap();
                assert_eq!(r, streamed);
                for u in 0..r.rows {
                    for w in 0..r.cols {
                        let uu = if reversed { r.rows - 1 - u } else { u };
                        let col: Vec<f32> = (0..r.depth)
                            .map(|s| {
                                let s = if reversed { r.depth - 1 - s } else { s };
                                match axis {
                                    Axis::Z => v.get(uu, w, s),
                                    Axis::X => v.get(s, uu, w),
                                    Axis::Y => v.get(w, s, uu),
                                }
                            })
                            .collect();
                        let s = column_serial(&optics, false, &col);
                        let idx = u * r.cols + w;
                        assert_eq!(
                            r.particles[idx],
                            255.0 * s.segment.reflected,
                            "{axis:?} {reversed}"
                        );
                        assert_eq!(r.surface[idx], s.hit.unwrap_or(NO_SURFACE));
                    }
                }
                let _ = d;
            }
        }
    }

    /// Densities that exercise every branch of the fast kernel: empty runs (skipped blocks),
    /// sparse and dense blocks, fractional and huge values, NaN, negatives, ±∞.
    fn awkward_planes(dims: Dims) -> Vec<Vec<f32>> {
        (0..dims.nz)
            .map(|k| {
                (0..dims.plane_len())
                    .map(|n| {
                        let h = ((n + k * 7919) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40;
                        let empty_run = (n / 300 + k) % 3 == 0;
                        // Obstacles in some blocks only, so most blocks take the fused update.
                        let solid_run = (n / 520 + k / 3) % 4 == 1;
                        match h % 97 {
                            _ if empty_run && !h.is_multiple_of(13) => 0.3,
                            0 if solid_run => f32::INFINITY,
                            0 => 2.5,
                            1 => f32::NAN,
                            2 => -5.0,
                            3 => f32::NEG_INFINITY,
                            4 => 1e30,
                            5 => 70_000.5,
                            6..=40 => 0.0,
                            v => (h % 4001) as f32 * 0.125 + v as f32 * 1e-3,
                        }
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn fast_kernel_equals_general_path_and_serial_loop_bit_for_bit() {
        // 2665 columns: several parallel chunks, full and partial blocks, a lane tail.
        let dims = Dims::new(65, 41, 23).unwrap();
        let planes = awkward_planes(dims);
        let cases = [
            ReportReadings::default(), // s/a = 1: the f32 plane counts
            ReportReadings {
                density_scale: 0.5, // a power of two: f32
                ..Default::default()
            },
            ReportReadings {
                density_scale: 3.7, // any other: f64
                approx: 1.3,
                ..Default::default()
            },
            ReportReadings {
                alpha: 0.001, // table longer than 4096: the large padding
                ..Default::default()
            },
        ];
        for readings in cases {
            let optics = CubeOptics::new(&readings);
            assert!(FloorKernel::new(&optics).is_some());
            let render = |fast: bool, parallel: bool, slab: usize| {
                let options = RenderOptions {
                    readings,
                    parallel,
                    slab_planes: slab,
                    ..Default::default()
                };
                let mut r = Renderer::new(dims, options).unwrap();
                if !fast {
                    r.floor = None;
                }
                for slab in planes.chunks(slab) {
                    let refs: Vec<&[f32]> = slab.iter().map(|p| p.as_slice()).collect();
                    r.push_planes(&refs);
                }
                r.finish()
            };
            let reference = render(false, false, 1);
            for (parallel, slab) in [(false, 1), (true, 16), (true, 5), (false, 23)] {
                assert_eq!(render(true, parallel, slab), reference, "{readings:?}");
            }
            for i in 0..dims.nx {
                for j in 0..dims.ny {
                    let n = i + j * dims.nx;
                    let col: Vec<f32> = planes.iter().map(|p| p[n]).collect();
                    let s = column_serial(&optics, false, &col);
                    let idx = i * dims.ny + j;
                    assert_eq!(reference.particles[idx], 255.0 * s.segment.reflected);
                    assert_eq!(reference.surface[idx], s.hit.unwrap_or(NO_SURFACE));
                }
            }
        }
    }

    /// A source that makes planes on the fly: the volume never exists in memory.
    struct Generated {
        dims: Dims,
        largest_request: usize,
    }

    impl PlaneSource for Generated {
        fn dims(&self) -> Dims {
            self.dims
        }
        fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), VolumeError> {
            self.largest_request = self.largest_request.max(out.len());
            for (n, d) in out.iter_mut().enumerate() {
                *d = if n == 0 && k == self.dims.nz - 1 {
                    f32::INFINITY
                } else {
                    1.0
                };
            }
            Ok(())
        }
    }

    #[test]
    fn tall_volume_streams_in_plane_sized_pieces() {
        // 3×2×200000: 1.2 M voxels handed over one plane (6 values) at a time.
        let mut src = Generated {
            dims: Dims::new(3, 2, 200_000).unwrap(),
            largest_request: 0,
        };
        let mut calls = 0;
        let r = render_source(&mut src, &RenderOptions::default(), &mut |_, _| calls += 1).unwrap();
        assert_eq!(src.largest_request, 6);
        assert_eq!(calls, 200_000usize.div_ceil(DEFAULT_SLAB_PLANES));
        // 200000 one-plane cubes reflect 1 − 0.995^200000 = 1 − 10⁻⁴³⁵ of the light: white.
        assert!((r.particles[1] - 255.0).abs() < 1e-9);
        assert_eq!(r.surface[0], 199_999);
        assert_eq!(r.surface[1], NO_SURFACE);
    }

    #[test]
    fn obstacle_at_depth_k_with_particles_in_front() {
        // A flat wall at k = 5 behind 5 one-plane cubes: inside (i, j ≥ 3) the wall is seen at peak
        // gain 1 through Iₜ = 0.995⁵: 255·(R + 0.995⁵) with R = 1 − 0.995⁵ → exactly 255.
        let dims = Dims::new(8, 8, 9).unwrap();
        let v = volume(dims, |_, _, k| if k >= 5 { f32::INFINITY } else { 1.0 });
        let r = render_volume(&v, &RenderOptions::default()).unwrap();
        let t5 = 0.995f64.powi(5);
        for u in 0..8 {
            for w in 0..8 {
                let idx = u * 8 + w;
                assert_eq!(r.surface[idx], 5);
                let expect_particles = 255.0 * (1.0 - t5);
                assert!((r.particles[idx] - expect_particles).abs() < 1e-10);
                let gain = if u >= 3 && w >= 3 { 1.0 } else { 0.0 };
                assert!((r.intensity[idx] - expect_particles - 255.0 * gain * t5).abs() < 1e-10);
            }
        }
    }
}
