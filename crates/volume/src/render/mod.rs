//! The streamed front-to-back renderer (report Ch. 3.2 and Ch. 4, last paragraph).
//!
//! Planes are consumed in viewing order; each column (display unit) keeps its running sum of
//! reflections R, its transmitted light T and (option A3) its back-transmittance B. When a column
//! meets its first obstacle voxel (+∞) at depth S, the light reaching it (Iₜ,S−1) is remembered and
//! the column stops. After the last plane the obstacle surface S is shaded row by row with
//! [`ObstacleShader`](crate::obstacle::ObstacleShader) (five rows held, as in the report) and the display intensity is
//! I·(R + G·Iₜ,S−1·B) (A12).
//!
//! Memory: the column state (≈ 40 bytes per display unit) plus the planes of one slab. Along ±z
//! the display is nx × ny, so nothing grows with the number of planes; along ±x (ny × nz) and ±y
//! (nz × nx) the display, and with it the column state, grows linearly with nz.
//!
//! ## Depth bricks
//! Every column is cut into the runs of the fixed 64-cube bricks of [`crate::bricks`] along its
//! depth axis (fixed in the lattice: looking along −z the first run is the far, possibly partial
//! brick). Each run starts from the identity (ΣIᵣ = 0, Iₜ = 1, B = 1) and takes the kernel's
//! loop; the runs are folded by the binary-counter tree. A column of at most 64 cubes is one
//! run and equals [`column_serial`] bit for bit; deeper columns equal the serial loop per run
//! folded by the tree (they differ from one serial loop over the whole column by rounding only).
//!
//! Threads: the columns of a slab are split into chunks that run in parallel with rayon, and
//! nothing depends on where slabs start, so results depend neither on the number of threads nor
//! on `slab_planes`. Along z whole brick ranges can also be rendered apart and composed
//! ([`slab`]: one range per core for a raw file in [`render_source`], or per MPI rank).
//!
//! ## View axes
//! The light and eye lie on one axis of the data (Ch. 5.2 without full rotation). Streaming stays
//! in file order for every axis: along z a column takes one voxel from each plane; along x or y a
//! column lies inside one plane. The display frame (u = display i, v = display j, w = depth) is
//! a cyclic permutation of (x, y, z), so it stays left-handed like the report's Fig. 3.2.1:
//! z: (x, y, z); x: (y, z, x); y: (z, x, y). Looking along the negative axis reverses w and
//! mirrors u, keeping the frame left-handed.
//!
//! ## Files
//! | file | idea |
//! |---|---|
//! | this file | the options, the picture ([`Rendering`]), the entry points [`render_source`] and [`render_volume`] |
//! | `renderer` | [`Renderer`]: planes pushed in viewing order, runs of the depth bricks, the finish |
//! | `chunks` | the column state cut into chunks for the cores |
//! | `fold` | the streaming binary-counter fold of whole arrays of columns, chunk by chunk |
//! | `shade` | obstacle shading (Ch. 4) and the display intensity of finished columns |
//! | `frame` | view axes and the display frame |
//! | `kernel` | the per-plane column update and the fast kernel |
//! | [`slab`] | brick ranges rendered apart and composed; the raw-file column-block workers |
//! | [`tinted`] | `--color-by` along ±z in one pass: three channels per column |
//!
//! [`column_serial`]: crate::particles::column_serial

mod chunks;
mod fold;
mod frame;
mod kernel;
mod renderer;
mod shade;
pub mod slab;
#[cfg(test)]
mod tests;
pub mod tinted;

use frame::natural_to_display_from;
pub use frame::{Axis, ViewAxis, display_shape};
pub use renderer::Renderer;
use shade::ShadeInputs;

use crate::error::VolumeError;
use crate::model::ReportReadings;
use formats::source::{PlaneSource, Volume};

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
    /// S: depth of the first obstacle voxel from the eye, or [`NO_SURFACE`](crate::obstacle::NO_SURFACE).
    pub surface: Vec<u32>,
    /// The readings it was made with (display orientation, source intensity).
    pub readings: ReportReadings,
}

/// Planes smaller than this are read sequentially even from a concurrent source: their
/// positioned reads would be too small to pay for themselves (a block is at most one plane).
pub const MIN_CONCURRENT_COLUMNS: usize = 4096;

/// Render any plane source, reading one slab of planes at a time into a reused buffer.
/// `progress(planes_done, planes_total)` is called after every slab.
///
/// A view along z of a source that several threads can read ([`PlaneSource::concurrent`]: a raw
/// file), [`MIN_CONCURRENT_COLUMNS`] wide, with `parallel` set and more than one rayon thread,
/// is split into blocks of columns: every thread takes the next free block, reads, converts,
/// checks and renders it through the whole depth ([`slab::WORKER_COLUMNS`]); the result is the
/// same bit for bit.
pub fn render_source(
    source: &mut dyn PlaneSource,
    options: &RenderOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Rendering, VolumeError> {
    let dims = source.dims();
    let workers = rayon::current_num_threads();
    if options.parallel
        && options.view.axis == Axis::Z
        && workers > 1
        && dims.plane_len() >= MIN_CONCURRENT_COLUMNS
        && let Some(shared) = source.concurrent()
    {
        options.readings.validate()?;
        // On an error, fall through to the sequential loop below: it reports exactly the
        // sequential error (the first bad voxel in viewing order).
        if let Ok(inputs) = slab::render_concurrent(shared, dims, options, workers, progress) {
            return Ok(inputs.finish());
        }
    }
    let mut renderer = Renderer::new(dims, *options)?;
    renderer.push_source(source, progress)?;
    Ok(renderer.finish())
}

/// Render an in-memory volume without copying it (plane-major: every slab of planes across all
/// columns, the columns in parallel chunks; in memory this measured faster than the raw-file
/// workers' column blocks, see docs/volume.md "Speed").
pub fn render_volume(volume: &Volume, options: &RenderOptions) -> Result<Rendering, VolumeError> {
    let mut renderer = Renderer::new(volume.dims(), *options)?;
    let order: Vec<usize> = renderer.plane_order().collect();
    for ks in order.chunks(options.slab_planes.max(1)) {
        let planes: Vec<&[f32]> = ks.iter().map(|&k| volume.plane(k)).collect();
        renderer.push_planes(&planes);
    }
    Ok(renderer.finish())
}
