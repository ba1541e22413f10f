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

use crate::error::VolumeError;
use crate::model::{ObstacleLight, ReportReadings};
use crate::obstacle::{NO_SURFACE, ObstacleShader};
use crate::particles::CubeOptics;
use crate::source::{Dims, PlaneSource, Volume};
use rayon::prelude::*;

/// A data axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Axis {
    /// i.
    X,
    /// j.
    Y,
    /// k (the report's light direction).
    #[default]
    Z,
}

/// The axis the light and the eye look along, and in which direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ViewAxis {
    /// The axis.
    pub axis: Axis,
    /// Look from the far end (towards decreasing index).
    pub reversed: bool,
}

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
/// A block with fewer than 1/8 of its cubes holding planes takes the branching update loop:
/// below that density the branch predicts well and skipping beats the branch-free pass.
const SPARSE_BLOCK_FRACTION: usize = 8;
/// Columns tested together for "no cube holds a plane" (smaller skips more of thin smoke,
/// larger costs less per test).
const SKIP_BLOCK: usize = 256;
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

#[derive(Debug, Clone, Copy)]
struct Hit {
    depth: u32,
    transmitted: f64,
    returned: f64,
}

const NO_HIT: Hit = Hit {
    depth: NO_SURFACE,
    transmitted: 0.0,
    returned: 0.0,
};

/// One work item of the zipped column-state iterators: (index, (((R, T), B), hits)).
type ChunkItem<'a, F, H> = (usize, (((&'a mut F, &'a mut F), &'a mut F), &'a mut H));

/// Incremental renderer: push planes in [`Renderer::plane_order`], then [`Renderer::finish`].
pub struct Renderer {
    dims: Dims,
    options: RenderOptions,
    optics: CubeOptics,
    /// Column state in "natural" layout (see [`Renderer::natural_to_display`]).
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
        let columns = match options.view.axis {
            Axis::Z => dims.nx * dims.ny,
            Axis::X => dims.ny * dims.nz,
            Axis::Y => dims.nx * dims.nz,
        };
        Ok(Self {
            dims,
            optics: CubeOptics::new(&options.readings),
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

    fn push_z<const A3: bool>(&mut self, planes: &[&[f32]]) {
        let optics = &self.optics;
        let depth0 = self.planes_done as u32;
        let work = |(c, (((refl, trans), back), hits)): ChunkItem<'_, [f64], [Hit]>| {
            let start = c * CHUNK_COLUMNS;
            for (p, plane) in planes.iter().enumerate() {
                let plane = &plane[start..start + refl.len()];
                step_columns::<A3>(optics, depth0 + p as u32, plane, refl, trans, back, hits);
            }
        };
        if self.options.parallel {
            self.reflected
                .par_chunks_mut(CHUNK_COLUMNS)
                .zip(self.transmitted.par_chunks_mut(CHUNK_COLUMNS))
                .zip(self.returned.par_chunks_mut(CHUNK_COLUMNS))
                .zip(self.hits.par_chunks_mut(CHUNK_COLUMNS))
                .enumerate()
                .for_each(work);
        } else {
            self.reflected
                .chunks_mut(CHUNK_COLUMNS)
                .zip(self.transmitted.chunks_mut(CHUNK_COLUMNS))
                .zip(self.returned.chunks_mut(CHUNK_COLUMNS))
                .zip(self.hits.chunks_mut(CHUNK_COLUMNS))
                .enumerate()
                .for_each(work);
        }
    }

    /// View along x: column (y, z) is row y of plane z, folded along x.
    fn push_x(&mut self, plane: &[f32]) {
        let Dims { nx, ny, .. } = self.dims;
        let z = self.planes_done;
        let optics = &self.optics;
        let readings = self.options.readings;
        let reversed = self.options.view.reversed;
        let range = z * ny..(z + 1) * ny;
        let work = |(y, (((refl, trans), back), hit)): ChunkItem<'_, f64, Hit>| {
            let row = &plane[y * nx..(y + 1) * nx];
            let (r, t, b, h) = (
                std::slice::from_mut(refl),
                std::slice::from_mut(trans),
                std::slice::from_mut(back),
                std::slice::from_mut(hit),
            );
            for step in 0..nx {
                let x = if reversed { nx - 1 - step } else { step };
                let d = std::slice::from_ref(&row[x]);
                if readings.return_attenuation {
                    step_columns::<true>(optics, step as u32, d, r, t, b, h);
                } else {
                    step_columns::<false>(optics, step as u32, d, r, t, b, h);
                }
            }
        };
        let refl = &mut self.reflected[range.clone()];
        let trans = &mut self.transmitted[range.clone()];
        let back = &mut self.returned[range.clone()];
        let hits = &mut self.hits[range];
        if self.options.parallel {
            refl.par_iter_mut()
                .zip(trans.par_iter_mut())
                .zip(back.par_iter_mut())
                .zip(hits.par_iter_mut())
                .enumerate()
                .for_each(work);
        } else {
            refl.iter_mut()
                .zip(trans.iter_mut())
                .zip(back.iter_mut())
                .zip(hits.iter_mut())
                .enumerate()
                .for_each(work);
        }
    }

    /// View along y: column (x, z) lies in plane z, folded over the rows y.
    fn push_y(&mut self, plane: &[f32]) {
        let Dims { nx, ny, .. } = self.dims;
        let z = self.planes_done;
        let optics = &self.optics;
        let readings = self.options.readings;
        let reversed = self.options.view.reversed;
        let range = z * nx..(z + 1) * nx;
        let refl = &mut self.reflected[range.clone()];
        let trans = &mut self.transmitted[range.clone()];
        let back = &mut self.returned[range.clone()];
        let hits = &mut self.hits[range];
        for step in 0..ny {
            let y = if reversed { ny - 1 - step } else { step };
            let row = &plane[y * nx..(y + 1) * nx];
            if readings.return_attenuation {
                step_columns::<true>(optics, step as u32, row, refl, trans, back, hits);
            } else {
                step_columns::<false>(optics, step as u32, row, refl, trans, back, hits);
            }
        }
    }

    /// (rows, cols, depth) of the display frame.
    pub fn display_shape(&self) -> (usize, usize, usize) {
        let Dims { nx, ny, nz } = self.dims;
        match self.options.view.axis {
            Axis::Z => (nx, ny, nz),
            Axis::X => (ny, nz, nx),
            Axis::Y => (nz, nx, ny),
        }
    }

    /// Display-frame index (u·cols + v) of natural column `n`.
    fn natural_to_display(&self, n: usize) -> usize {
        let Dims { nx, ny, nz } = self.dims;
        let (rows, cols, _) = self.display_shape();
        let rev = self.options.view.reversed;
        let mirror = |u: usize| if rev { rows - 1 - u } else { u };
        let (u, v) = match self.options.view.axis {
            Axis::Z => (n % nx, n / nx),
            Axis::X => (n % ny, n / ny),
            Axis::Y => (n / nx, n % nx),
        };
        let _ = nz;
        mirror(u) * cols + v
    }

    /// Shade the obstacle surface and produce the view.
    pub fn finish(self) -> Rendering {
        let (rows, cols, depth) = self.display_shape();
        let readings = self.options.readings;
        let n = rows * cols;
        let mut surface = vec![NO_SURFACE; n];
        let mut particles = vec![0.0; n];
        let mut hit_light = vec![0.0; n];
        for c in 0..n {
            let d = self.natural_to_display(c);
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

/// One plane's step for a run of columns: the report's loop body (Iᵣ = R·Iₜ; Iₜ −= Iᵣ; sum Iᵣ),
/// or the first obstacle of a column (remember Iₜ, stop the column by setting Iₜ = 0).
#[inline]
fn step_columns<const A3: bool>(
    optics: &CubeOptics,
    depth: u32,
    densities: &[f32],
    reflected: &mut [f64],
    transmitted: &mut [f64],
    returned: &mut [f64],
    hits: &mut [Hit],
) {
    match optics.floor_table() {
        Some((planes_per_density, table)) if !A3 => step_columns_floor(
            planes_per_density,
            table,
            depth,
            densities,
            reflected,
            transmitted,
            returned,
            hits,
        ),
        _ => step_columns_general::<A3>(
            optics,
            depth,
            densities,
            reflected,
            transmitted,
            returned,
            hits,
        ),
    }
}

/// [`step_columns`] for the report's defaults (floor, no A3) with one table lookup per voxel;
/// bit-identical to the general path (same R values, same operations in the same order).
#[inline]
#[allow(clippy::too_many_arguments)]
fn step_columns_floor(
    planes_per_density: f64,
    table: &[f64],
    depth: u32,
    densities: &[f32],
    reflected: &mut [f64],
    transmitted: &mut [f64],
    returned: &mut [f64],
    hits: &mut [Hit],
) {
    let n = densities.len();
    let (reflected, transmitted, returned, hits) = (
        &mut reflected[..n],
        &mut transmitted[..n],
        &mut returned[..n],
        &mut hits[..n],
    );
    let last = table.len() - 1;
    let last_f = last as f64;
    // Obstacle voxels are rare: a chunk without any goes through two branch-free passes (plane
    // counts, then the column update), which the compiler vectorises in part; R(0) = 0 makes the
    // update of an empty cube an exact no-op, so the result is the same bit for bit.
    if !densities
        .iter()
        .fold(false, |any, &d| any | (d == f32::INFINITY))
    {
        let mut index = [0u32; SKIP_BLOCK];
        let last_u32 = last as u32;
        for (start, block) in (0..n)
            .step_by(SKIP_BLOCK)
            .map(|s| (s, &densities[s..(s + SKIP_BLOCK).min(n)]))
        {
            // All cubes without planes (N = 0)? This test vectorises; empty smoke stops here.
            if block.iter().fold(true, |clear, &d| {
                clear & ((d as f64 * planes_per_density) < 1.0)
            }) {
                continue;
            }
            let idx = &mut index[..block.len()];
            for (o, &d) in idx.iter_mut().zip(block) {
                let x = d as f64 * planes_per_density;
                // `as` saturates (NaN → 0, as on the general path); min keeps it in the table.
                *o = (x as u32).min(last_u32);
            }
            let refl = &mut reflected[start..start + block.len()];
            let trans = &mut transmitted[start..start + block.len()];
            // Smoke is mostly empty: skip empty blocks, branch over sparse ones, and run dense
            // ones without branches (all three give the same bits).
            let occupied = idx.iter().fold(0usize, |n, &i| n + (i != 0) as usize);
            if occupied == 0 {
                continue;
            }
            if occupied * SPARSE_BLOCK_FRACTION < idx.len() {
                for ((r, t), &i) in refl.iter_mut().zip(trans.iter_mut()).zip(idx.iter()) {
                    if i != 0 {
                        let ir = table[i as usize] * *t;
                        *r += ir;
                        *t -= ir;
                    }
                }
            } else {
                for ((r, t), &i) in refl.iter_mut().zip(trans.iter_mut()).zip(idx.iter()) {
                    let ir = table[i as usize] * *t;
                    *r += ir;
                    *t -= ir;
                }
            }
        }
        return;
    }
    for c in 0..n {
        let d = densities[c];
        let x = d as f64 * planes_per_density;
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must skip too, like N = 0
        if !(x >= 1.0) {
            continue; // N = 0: R = 0, nothing changes
        }
        if d == f32::INFINITY {
            if hits[c].depth == NO_SURFACE {
                hits[c] = Hit {
                    depth,
                    transmitted: transmitted[c],
                    returned: returned[c],
                };
                transmitted[c] = 0.0;
            }
            continue;
        }
        let index = if x < last_f { x as usize } else { last };
        let ir = table[index] * transmitted[c];
        reflected[c] += ir;
        transmitted[c] -= ir;
    }
}

#[inline]
fn step_columns_general<const A3: bool>(
    optics: &CubeOptics,
    depth: u32,
    densities: &[f32],
    reflected: &mut [f64],
    transmitted: &mut [f64],
    returned: &mut [f64],
    hits: &mut [Hit],
) {
    let n = densities.len();
    let (reflected, transmitted, returned, hits) = (
        &mut reflected[..n],
        &mut transmitted[..n],
        &mut returned[..n],
        &mut hits[..n],
    );
    for c in 0..n {
        let d = densities[c];
        if d == f32::INFINITY {
            if hits[c].depth == NO_SURFACE {
                hits[c] = Hit {
                    depth,
                    transmitted: transmitted[c],
                    returned: returned[c],
                };
                transmitted[c] = 0.0;
            }
            continue;
        }
        if optics.is_clear(d) {
            continue;
        }
        let ir = optics.reflectance(d) * transmitted[c];
        if A3 {
            reflected[c] += ir * returned[c];
            returned[c] *= optics.back_transmittance(d);
        } else {
            reflected[c] += ir;
        }
        transmitted[c] -= ir;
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
