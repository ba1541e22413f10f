//! The slices of the principal axis as the compositor reads them: a batch of up to
//! [`BATCH_SLICES`] consecutive slices, each turned into plane counts N (Eq. 3.1: ⌊s·D/a⌋, or
//! s·D/a with the fractional reading A5; 0 in a solid cube) with a one-voxel border of empty
//! cubes, a solid mask, and per row a flag "holds a plane" and a flag "holds a solid cube", so
//! the compositor skips empty rows and tests for solids only where there are some.
//!
//! Layout: rows of the slices interleaved, `[c][slice][b]` (row c of every slice of the batch
//! together), so that a worker owning a range of rows fills them for every slice of the batch
//! at once: it fetches its rows of each slice ([`SliceRows::rows`]) and converts them while
//! they are in its cache.
//!
//! Where the densities come from ([`SliceFeed`]):
//! - principal axis k and a [`PlaneSource`] ([`PlaneSlices`]): the planes front to back, a
//!   batch at a time. A source with positioned reads (a raw file) is read by the workers
//!   themselves, each its rows of every plane of the batch, each byte once; any other source
//!   plane by plane;
//! - a volume in memory ([`LatticeSlices`]), any principal axis: k- and j-slices are rows of
//!   the lattice; the i-slices of a batch are gathered first by a blocked transpose (each
//!   lattice row's 16 voxels of the batch are one cache line, scattered to the 16 slices).
//!
//! Under a separate light the light field T_in ([`crate::lighting::LightField`]) is resampled
//! with the same layout and taps; its border is the unobstructed source (1).

use crate::error::VolumeError;
use crate::model::{PlaneCount, ReportReadings};
#[cfg(doc)]
use crate::particles::PathOptics;
use formats::FormatError;
use formats::aligned::AlignedBuffer;
use formats::source::{ConcurrentPlanes, Dims, PlaneSource};
use rayon::prelude::*;
use std::ops::Range;

/// Slices per batch: 16 lattice slices, aligned to multiples of 16, so a batch never straddles
/// a 64-slice brick (the brick rule) and an i-principal batch reads whole 64-byte lines.
pub const BATCH_SLICES: usize = 16;

/// Rows of a batch one worker fills at a time (16 rows of 512 f32: 32 KiB positioned reads).
const FILL_ROWS: usize = 16;

/// Eq. 3.1 for the slices: N = ⌊s·D/a⌋ (or s·D/a, A5) as [`PathOptics::planes`] computes it
/// (f64 product; 0 for NaN and negative densities; at most 2⁶⁴), 0 in a solid cube.
#[derive(Debug, Clone, Copy)]
pub struct PlaneRule {
    /// s/a.
    planes_per_density: f64,
    /// The floor of Eq. 3.1 (false: the fractional reading A5).
    floor: bool,
}

/// 2⁶⁴: the plane count's ceiling ([`PathOptics::planes`]).
const MAX_PLANES: f64 = 18_446_744_073_709_551_616.0;

impl PlaneRule {
    /// The rule of `readings` (the same N as [`PathOptics::planes`]).
    pub fn new(readings: &ReportReadings) -> Self {
        Self {
            planes_per_density: readings.density_scale / readings.approx,
            floor: readings.planes == PlaneCount::Floor,
        }
    }

    /// Plane counts and the solid mask of one row of densities; returns (any N > 0, any
    /// solid). Branch-free, so it vectorises (run it under [`pulp`]'s dispatch).
    #[inline(always)]
    fn convert_row(&self, densities: &[f32], planes: &mut [f32], solid: &mut [u8]) -> (bool, bool) {
        // Two loops of one width each (f64 → f32, f32 → u8), with integer OR reductions (a
        // float max reduction would not vectorise), so both vectorise.
        let mut any = 0u32;
        for (&d, n) in densities.iter().zip(planes.iter_mut()) {
            let x = d as f64 * self.planes_per_density;
            let x = if self.floor { x.floor() } else { x };
            // NaN and negatives compare false: 0.
            let x = if x > 0.0 { x } else { 0.0 };
            let x = if x < MAX_PLANES { x } else { MAX_PLANES };
            let count = if d == f32::INFINITY { 0.0 } else { x as f32 };
            *n = count;
            // count ≥ +0, so its bits are non-zero exactly when N > 0.
            any |= count.to_bits();
        }
        let mut solids = 0u8;
        for (&d, m) in densities.iter().zip(solid.iter_mut()) {
            let is_solid = u8::from(d == f32::INFINITY);
            *m = is_solid;
            solids |= is_solid;
        }
        (any != 0, solids != 0)
    }
}

/// One batch of slices (module docs for the layout).
#[derive(Debug)]
pub struct SliceBatch {
    /// Voxels along b and c, without the border.
    extent: [usize; 2],
    /// Lattice slices held, ascending (`start` a multiple of [`BATCH_SLICES`]).
    slices: Range<usize>,
    /// Plane counts, `[c][slot][b]` with borders: (nc + 2) × [`BATCH_SLICES`] × (nb + 2).
    planes: Vec<f32>,
    /// 1 where the cube is solid, same layout.
    solid: Vec<u8>,
    /// T_in under a separate light (empty otherwise), same layout, border 1.
    light: Vec<f32>,
    /// Per (c, slot): does the row hold a plane (N > 0)?
    occupied: Vec<bool>,
    /// Per (c, slot): does the row hold a solid cube?
    has_solid: Vec<bool>,
}

/// The rows of one slice of a batch that a tap reads: a row of plane counts, of the solid
/// mask and of T_in (empty without a separate light), each `nb + 2` long with its border.
#[derive(Debug, Clone, Copy)]
pub struct SliceRow<'a> {
    /// N, border included.
    pub planes: &'a [f32],
    /// Solid mask.
    pub solid: &'a [u8],
    /// T_in (empty without a separate light).
    pub light: &'a [f32],
    /// Any N > 0 in the row.
    pub occupied: bool,
    /// Any solid cube in the row.
    pub has_solid: bool,
}

impl SliceBatch {
    /// An empty batch for slices of `extent` = (nb, nc) voxels, with T_in when `lit`.
    pub fn new(extent: [usize; 2], lit: bool) -> Self {
        let len = (extent[1] + 2) * BATCH_SLICES * (extent[0] + 2);
        let flags = (extent[1] + 2) * BATCH_SLICES;
        Self {
            extent,
            slices: 0..0,
            planes: vec![0.0; len],
            solid: vec![0; len],
            light: if lit { vec![1.0; len] } else { Vec::new() },
            occupied: vec![false; flags],
            has_solid: vec![false; flags],
        }
    }

    /// Lattice slices held.
    pub fn slices(&self) -> Range<usize> {
        self.slices.clone()
    }

    /// Bytes held (the batch's share of the peak memory).
    pub fn bytes(&self) -> usize {
        self.planes.len() * 4 + self.solid.len() + self.light.len() * 4 + self.occupied.len() * 2
    }

    /// Row `c` (border-padded: 0 and nc + 1 are the empty border) of lattice slice `s`.
    #[inline(always)]
    pub fn row(&self, s: usize, c: usize) -> SliceRow<'_> {
        let slot = s - self.slices.start;
        let width = self.extent[0] + 2;
        let flag = c * BATCH_SLICES + slot;
        let at = flag * width;
        SliceRow {
            planes: &self.planes[at..at + width],
            solid: &self.solid[at..at + width],
            light: if self.light.is_empty() {
                &[]
            } else {
                &self.light[at..at + width]
            },
            occupied: self.occupied[flag],
            has_solid: self.has_solid[flag],
        }
    }

    /// Fill the batch with lattice slices `slices` (≤ [`BATCH_SLICES`], starting at a multiple
    /// of it): densities from `feed` (and T_in from `light` if the batch is lit), plane counts
    /// by `rule`. Rows are filled in parallel when `parallel`.
    pub fn fill(
        &mut self,
        slices: Range<usize>,
        feed: &mut dyn SliceFeed,
        mut light: Option<&mut dyn SliceFeed>,
        rule: PlaneRule,
        parallel: bool,
    ) -> Result<(), VolumeError> {
        debug_assert!(slices.len() <= BATCH_SLICES && slices.start.is_multiple_of(BATCH_SLICES));
        self.slices = slices.clone();
        feed.with_rows(
            slices.clone(),
            parallel,
            &mut |rows| match light.as_deref_mut() {
                Some(l) => l.with_rows(slices.clone(), parallel, &mut |field| {
                    self.fill_from(rows, Some(field), rule, parallel)
                }),
                None => self.fill_from(rows, None, rule, parallel),
            },
        )
    }

    /// [`Self::fill`] from the rows of the batch's slices (and of the light field).
    fn fill_from(
        &mut self,
        rows: &dyn SliceRows,
        light_rows: Option<&dyn SliceRows>,
        rule: PlaneRule,
        parallel: bool,
    ) -> Result<(), VolumeError> {
        let slices = self.slices.clone();
        let [nb, nc] = self.extent;
        let per_row = BATCH_SLICES * (nb + 2);
        // Workers own FILL_ROWS rows of c (border rows stay as they are: empty, light 1).
        let chunk = FILL_ROWS * per_row;
        let flags = FILL_ROWS * BATCH_SLICES;
        let count = self.planes.len().div_ceil(chunk);
        let lights: Vec<&mut [f32]> = if self.light.is_empty() {
            (0..count).map(|_| <&mut [f32]>::default()).collect()
        } else {
            self.light.chunks_mut(chunk).collect()
        };
        let parts: Vec<FillRows<'_>> = self
            .planes
            .chunks_mut(chunk)
            .zip(self.solid.chunks_mut(chunk))
            .zip(lights)
            .zip(self.occupied.chunks_mut(flags))
            .zip(self.has_solid.chunks_mut(flags))
            .map(
                |((((planes, solid), light), occupied), has_solid)| FillRows {
                    planes,
                    solid,
                    light,
                    occupied,
                    has_solid,
                },
            )
            .collect();
        let arch = pulp::Arch::new();
        let fill = |(n, part): (usize, FillRows<'_>)| -> Result<(), FormatError> {
            arch.dispatch(FillJob {
                part,
                first_row: n * FILL_ROWS,
                slices: slices.clone(),
                rows,
                light: light_rows,
                rule,
                extent: [nb, nc],
            })
        };
        if parallel {
            parts.into_par_iter().enumerate().try_for_each(fill)?;
        } else {
            parts.into_iter().enumerate().try_for_each(fill)?;
        }
        Ok(())
    }
}

/// The rows of a batch one worker fills: [`FILL_ROWS`] border-padded rows of c of every array.
struct FillRows<'b> {
    planes: &'b mut [f32],
    solid: &'b mut [u8],
    light: &'b mut [f32],
    occupied: &'b mut [bool],
    has_solid: &'b mut [bool],
}

/// One worker's rows of a batch, for [`pulp::Arch::dispatch`] (the conversion compiled for the
/// widest vector unit).
struct FillJob<'b, 'r> {
    part: FillRows<'b>,
    /// Border-padded index of the part's first row.
    first_row: usize,
    slices: Range<usize>,
    rows: &'r dyn SliceRows,
    light: Option<&'r dyn SliceRows>,
    rule: PlaneRule,
    extent: [usize; 2],
}

impl pulp::WithSimd for FillJob<'_, '_> {
    type Output = Result<(), FormatError>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Result<(), FormatError> {
        let FillJob {
            part,
            first_row,
            slices,
            rows,
            light,
            rule,
            extent: [nb, nc],
        } = self;
        let width = nb + 2;
        let per_row = BATCH_SLICES * width;
        // The part's lattice rows (border rows excluded).
        let held = part.planes.len() / per_row;
        let lattice = first_row.max(1) - 1..(first_row + held).min(nc + 1) - 1;
        if lattice.is_empty() {
            return Ok(());
        }
        let mut buffer = RowBuffer::default();
        let mut light_buffer = RowBuffer::default();
        for (slot, s) in slices.enumerate() {
            let densities = rows.rows(s, lattice.clone(), &mut buffer)?;
            let field = match light {
                Some(l) => Some(l.rows(s, lattice.clone(), &mut light_buffer)?),
                None => None,
            };
            for (n, c) in lattice.clone().enumerate() {
                // Border-padded row c + 1, local to the part.
                let r = c + 1 - first_row;
                let at = r * per_row + slot * width + 1;
                let (any, solids) = rule.convert_row(
                    &densities[n * nb..(n + 1) * nb],
                    &mut part.planes[at..at + nb],
                    &mut part.solid[at..at + nb],
                );
                part.occupied[r * BATCH_SLICES + slot] = any;
                part.has_solid[r * BATCH_SLICES + slot] = solids;
                if let Some(field) = field {
                    part.light[at..at + nb].copy_from_slice(&field[n * nb..(n + 1) * nb]);
                }
            }
        }
        Ok(())
    }
}

/// A worker's buffers for rows it copies or reads.
#[derive(Default)]
pub struct RowBuffer {
    /// Densities.
    values: Vec<f32>,
    /// Bytes of a positioned read.
    scratch: Option<AlignedBuffer<u8>>,
}

/// Rows of densities of a batch, as a [`SliceFeed`] gives them.
pub trait SliceRows: Sync {
    /// Rows `c` (lattice) of lattice slice `s`, b fastest (`c.len()·nb` densities): borrowed
    /// from memory, or copied or read into `buffer`.
    fn rows<'a>(
        &'a self,
        s: usize,
        c: Range<usize>,
        buffer: &'a mut RowBuffer,
    ) -> Result<&'a [f32], FormatError>;
}

/// Where a batch's densities come from (module docs).
pub trait SliceFeed {
    /// Make lattice slices `slices` available (reading or gathering them if need be) and call
    /// `f` with their rows.
    fn with_rows(
        &mut self,
        slices: Range<usize>,
        parallel: bool,
        f: &mut dyn FnMut(&dyn SliceRows) -> Result<(), VolumeError>,
    ) -> Result<(), VolumeError>;
}

/// The slices of a lattice in memory (`data` i fastest, `dims`) across principal axis `axis`:
/// rows of k- and j-slices are lattice rows, i-slices are gathered per batch.
#[derive(Debug)]
pub struct LatticeSlices<'a> {
    data: &'a [f32],
    dims: Dims,
    axis: usize,
    /// i-slices of the current batch, `[k][slot][j]`; empty for other axes.
    gathered: Vec<f32>,
    /// First slice of the current batch.
    first: usize,
}

impl<'a> LatticeSlices<'a> {
    /// The slices of `data` (a lattice of `dims`, i fastest) across principal axis `axis`.
    pub fn new(data: &'a [f32], dims: Dims, axis: usize) -> Self {
        Self {
            data,
            dims,
            axis,
            gathered: Vec::new(),
            first: 0,
        }
    }

    /// Gather the i-slices `slices` (module docs).
    fn gather(&mut self, slices: Range<usize>, parallel: bool) {
        let Dims { nx, ny, nz } = self.dims;
        let width = slices.len();
        let per_k = BATCH_SLICES * ny;
        self.gathered.resize(per_k * nz, 0.0);
        self.first = slices.start;
        let data = self.data;
        let rows = |(k, out): (usize, &mut [f32])| {
            for j in 0..ny {
                let start = slices.start + nx * (j + ny * k);
                for (slot, &d) in data[start..start + width].iter().enumerate() {
                    out[slot * ny + j] = d;
                }
            }
        };
        if parallel {
            self.gathered
                .par_chunks_mut(per_k)
                .enumerate()
                .for_each(rows);
        } else {
            self.gathered.chunks_mut(per_k).enumerate().for_each(rows);
        }
    }

    /// Row `c` of lattice slice `s`.
    #[inline]
    fn row(&self, s: usize, c: usize) -> &[f32] {
        let Dims { nx, ny, .. } = self.dims;
        let at = match self.axis {
            // j-slice s, row k = c: voxels (·, s, c).
            1 => nx * (s + ny * c),
            // i-slice s, row k = c: gathered (s, ·, c).
            0 => (c * BATCH_SLICES + (s - self.first)) * ny,
            // k-slice s, row j = c: voxels (·, c, s).
            _ => nx * (c + ny * s),
        };
        let len = if self.axis == 0 { ny } else { nx };
        if self.axis == 0 {
            &self.gathered[at..at + len]
        } else {
            &self.data[at..at + len]
        }
    }
}

impl SliceRows for LatticeSlices<'_> {
    fn rows<'a>(
        &'a self,
        s: usize,
        c: Range<usize>,
        buffer: &'a mut RowBuffer,
    ) -> Result<&'a [f32], FormatError> {
        if self.axis == 2 {
            // The rows of a k-slice are consecutive in memory.
            let (nx, ny) = (self.dims.nx, self.dims.ny);
            return Ok(&self.data[nx * (c.start + ny * s)..nx * (c.end + ny * s)]);
        }
        buffer.values.clear();
        for c in c {
            buffer.values.extend_from_slice(self.row(s, c));
        }
        Ok(&buffer.values)
    }
}

impl SliceFeed for LatticeSlices<'_> {
    fn with_rows(
        &mut self,
        slices: Range<usize>,
        parallel: bool,
        f: &mut dyn FnMut(&dyn SliceRows) -> Result<(), VolumeError>,
    ) -> Result<(), VolumeError> {
        if self.axis == 0 {
            self.gather(slices, parallel);
        }
        f(self)
    }
}

/// The k-slices of a [`PlaneSource`], a batch at a time front to back (module docs).
pub struct PlaneSlices<'s> {
    source: &'s mut dyn PlaneSource,
    read: ReadPlanes,
    /// The rays meet the planes in increasing k.
    ascending: bool,
}

impl<'s> PlaneSlices<'s> {
    /// The k-slices of `source`, met by the rays in increasing k when `ascending`.
    pub fn new(source: &'s mut dyn PlaneSource, ascending: bool) -> Self {
        let dims = source.dims();
        Self {
            source,
            read: ReadPlanes {
                planes: Vec::new(),
                dims,
                first: 0,
            },
            ascending,
        }
    }

    /// Read the planes `slices` whole, front first.
    fn read_planes(&mut self, slices: Range<usize>) -> Result<(), FormatError> {
        let plen = self.read.dims.plane_len();
        self.read.planes.resize(slices.len() * plen, 0.0);
        self.read.first = slices.start;
        let mut order: Vec<usize> = (0..slices.len()).collect();
        if !self.ascending {
            order.reverse();
        }
        for slot in order {
            let plane = &mut self.read.planes[slot * plen..(slot + 1) * plen];
            self.source.read_plane(slices.start + slot, plane)?;
        }
        Ok(())
    }
}

/// The planes of one batch read whole, `[slot][j][i]` (a source without positioned reads).
struct ReadPlanes {
    planes: Vec<f32>,
    dims: Dims,
    first: usize,
}

impl SliceRows for ReadPlanes {
    fn rows<'a>(
        &'a self,
        s: usize,
        c: Range<usize>,
        _: &'a mut RowBuffer,
    ) -> Result<&'a [f32], FormatError> {
        let (nx, plane) = (self.dims.nx, self.dims.plane_len());
        let at = (s - self.first) * plane;
        Ok(&self.planes[at + c.start * nx..at + c.end * nx])
    }
}

/// The rows of a source with positioned reads: read by the worker that asks for them.
struct SharedRows<'a> {
    shared: &'a dyn ConcurrentPlanes,
    nx: usize,
}

impl SliceRows for SharedRows<'_> {
    fn rows<'a>(
        &'a self,
        s: usize,
        c: Range<usize>,
        buffer: &'a mut RowBuffer,
    ) -> Result<&'a [f32], FormatError> {
        let len = c.len() * self.nx;
        buffer.values.resize(len, 0.0);
        let scratch = buffer
            .scratch
            .get_or_insert_with(|| AlignedBuffer::zeroed(0));
        self.shared
            .read_part_at(s, c.start * self.nx, scratch, &mut buffer.values)?;
        Ok(&buffer.values)
    }
}

impl SliceFeed for PlaneSlices<'_> {
    fn with_rows(
        &mut self,
        slices: Range<usize>,
        parallel: bool,
        f: &mut dyn FnMut(&dyn SliceRows) -> Result<(), VolumeError>,
    ) -> Result<(), VolumeError> {
        let nx = self.read.dims.nx;
        if parallel && let Some(shared) = self.source.concurrent() {
            // The workers read their own rows: no copy of the planes here.
            let result = f(&SharedRows { shared, nx });
            if let Err(VolumeError::Format(_)) = result {
                // Which worker failed first is up to the scheduler: read the batch again
                // plane by plane, front first, for the error the sequential reader reports.
                self.read_planes(slices)?;
            }
            return result;
        }
        self.read_planes(slices)?;
        f(&self.read)
    }
}
