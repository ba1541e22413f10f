//! The slices of the principal axis as the compositor reads them: a batch of up to
//! [`BATCH_SLICES`] consecutive slices, each turned into plane counts N (Eq. 3.1: ⌊s·D/a⌋, or
//! s·D/a with the fractional reading A5; 0 in a solid cube) with a one-voxel border of empty
//! cubes, a solid mask, and per row a flag "holds a plane" and a flag "holds a solid cube", so
//! the compositor skips empty rows and tests for solids only where there are some.
//!
//! The compositor works in bands of intermediate rows, each band through a batch of slices; a
//! band reads, of every slice, the rows its pixels' rays cross (the band's rows shifted by the
//! slice's shear, plus one), so the worker fetches just those rows ([`SliceRows::rows`]),
//! converts them into its own [`BandSlices`] and composites from there while they are in its
//! cache. Neighbouring bands share one row per slice, converted by both.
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
use crate::normals::SolidRecorder;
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

/// Eq. 3.1 for the slices: N = ⌊s·D/a⌋ (or s·D/a, A5) as [`PathOptics::planes`] computes it
/// (f64 product; 0 for NaN and negative densities; at most 2⁶⁴), 0 in a solid cube.
#[derive(Debug, Clone, Copy)]
pub struct PlaneRule {
    /// s/a.
    planes_per_density: f64,
    /// The floor of Eq. 3.1 (false: the fractional reading A5).
    floor: bool,
    /// s/a is a power of two (1 by default): the f32 product is exact, so the conversion runs
    /// in f32 (eight lanes) with the same N as the f64 product.
    exact_in_f32: bool,
}

/// 2⁶⁴: the plane count's ceiling ([`PathOptics::planes`]).
const MAX_PLANES: f64 = 18_446_744_073_709_551_616.0;

impl PlaneRule {
    /// The rule of `readings` (the same N as [`PathOptics::planes`]).
    pub fn new(readings: &ReportReadings) -> Self {
        let planes_per_density = readings.density_scale / readings.approx;
        // A power of two within f32's normal range: a zero mantissa.
        let power_of_two = planes_per_density.is_finite()
            && planes_per_density > 0.0
            && planes_per_density.to_bits() & ((1u64 << 52) - 1) == 0
            && (2f64.powi(-100)..2f64.powi(100)).contains(&planes_per_density);
        Self {
            planes_per_density,
            floor: readings.planes == PlaneCount::Floor,
            exact_in_f32: power_of_two,
        }
    }

    /// Plane counts and the solid mask of one row of densities; returns (any N > 0, any
    /// solid, any NaN or negative density). Branch-free, so it vectorises (run it under
    /// [`pulp`]'s dispatch).
    #[inline(always)]
    fn convert_row(&self, densities: &[f32], planes: &mut [f32], solid: &mut [u8]) -> RowFlags {
        // Two loops of one width each (f64 → f32, f32 → u8), with integer OR reductions (a
        // float max reduction would not vectorise), so both vectorise.
        let mut any = 0u32;
        let mut bad = 0u32;
        // One monomorphic loop per reading (the floor a constant, not a branch in the loop).
        match (self.exact_in_f32, self.floor) {
            (true, true) => self.convert_row_f32::<true>(densities, planes, &mut any, &mut bad),
            (true, false) => self.convert_row_f32::<false>(densities, planes, &mut any, &mut bad),
            (false, true) => self.convert_row_f64::<true>(densities, planes, &mut any, &mut bad),
            (false, false) => self.convert_row_f64::<false>(densities, planes, &mut any, &mut bad),
        }
        RowFlags {
            occupied: any != 0,
            has_solid: Self::solid_row(densities, solid),
            bad: bad != 0,
        }
    }

    /// The solid mask of one row of densities; returns whether it holds a solid cube.
    #[inline(always)]
    fn solid_row(densities: &[f32], solid: &mut [u8]) -> bool {
        let mut solids = 0u8;
        for (&d, m) in densities.iter().zip(solid.iter_mut()) {
            let is_solid = u8::from(d == f32::INFINITY);
            *m = is_solid;
            solids |= is_solid;
        }
        solids != 0
    }

    /// [`Self::convert_row`] without the plane counts (a row read for its checks and solids
    /// only): the solid mask, and the flags with `occupied` false.
    #[inline(always)]
    fn check_row(densities: &[f32], solid: &mut [u8]) -> RowFlags {
        let mut wrong = 0u32;
        for &d in densities {
            wrong |= u32::from(d.is_nan() || d < 0.0);
        }
        RowFlags {
            occupied: false,
            has_solid: Self::solid_row(densities, solid),
            bad: wrong != 0,
        }
    }

    /// [`Self::convert_row`]'s plane counts through the f32 product (s/a a power of two, so
    /// the product is exact): `FLOOR` is the floor of Eq. 3.1, else the fractional reading A5.
    #[inline(always)]
    fn convert_row_f32<const FLOOR: bool>(
        &self,
        densities: &[f32],
        planes: &mut [f32],
        any: &mut u32,
        bad: &mut u32,
    ) {
        let scale = self.planes_per_density as f32;
        let (mut seen, mut wrong) = (0u32, 0u32);
        for (&d, n) in densities.iter().zip(planes.iter_mut()) {
            // NaN and negatives (not −0): flagged, as the readers' check does.
            wrong |= u32::from(d.is_nan() || d < 0.0);
            let x = d * scale;
            let x = if FLOOR { x.floor() } else { x };
            let x = if x > 0.0 { x } else { 0.0 };
            // The floor's ceiling of 2⁶⁴ (the fractional reading passes x on).
            let x = if !FLOOR || x < MAX_PLANES as f32 {
                x
            } else {
                MAX_PLANES as f32
            };
            let count = if d == f32::INFINITY { 0.0 } else { x };
            *n = count;
            // count ≥ +0, so its bits are non-zero exactly when N > 0.
            seen |= count.to_bits();
        }
        *any |= seen;
        *bad |= wrong;
    }

    /// [`Self::convert_row`]'s plane counts through the f64 product (any s/a).
    #[inline(always)]
    fn convert_row_f64<const FLOOR: bool>(
        &self,
        densities: &[f32],
        planes: &mut [f32],
        any: &mut u32,
        bad: &mut u32,
    ) {
        let (mut seen, mut wrong) = (0u32, 0u32);
        for (&d, n) in densities.iter().zip(planes.iter_mut()) {
            let x = d as f64 * self.planes_per_density;
            let x = if FLOOR { x.floor() } else { x };
            // NaN and negatives compare false: 0 (and flagged, as the readers' check does).
            wrong |= u32::from(d.is_nan() || d < 0.0);
            let x = if x > 0.0 { x } else { 0.0 };
            let x = if !FLOOR || x < MAX_PLANES {
                x
            } else {
                MAX_PLANES
            };
            let count = if d == f32::INFINITY { 0.0 } else { x as f32 };
            *n = count;
            // count ≥ +0, so its bits are non-zero exactly when N > 0.
            seen |= count.to_bits();
        }
        *any |= seen;
        *bad |= wrong;
    }
}

/// What [`PlaneRule::convert_row`] found in a row.
#[derive(Debug, Clone, Copy)]
struct RowFlags {
    occupied: bool,
    has_solid: bool,
    bad: bool,
}

/// The rows of a batch's slices that one band of intermediate rows reads (module docs): per
/// slice the border-padded rows `first[slot] …` (at most `rows_per_slice` of them), each
/// `nb + 2` long with its empty border, as plane counts, a solid mask and T_in, with the
/// row flags. A worker keeps one and refills it for every band it composites.
#[derive(Debug)]
pub struct BandSlices {
    /// Voxels along b and c, without the border.
    extent: [usize; 2],
    /// Rows held per slice.
    rows_per_slice: usize,
    /// Lattice slices of the batch, ascending.
    slices: Range<usize>,
    /// First border-padded row held, per slot.
    first: [usize; BATCH_SLICES],
    /// Plane counts, `[slot][row][b]` with borders.
    planes: Vec<f32>,
    /// 1 where the cube is solid, same layout.
    solid: Vec<u8>,
    /// T_in under a separate light (empty otherwise), same layout, border 1.
    light: Vec<f32>,
    /// Per (slot, row): does the row hold a plane (N > 0)?
    occupied: Vec<bool>,
    /// Per (slot, row): does the row hold a solid cube?
    has_solid: Vec<bool>,
    /// Rows copied or read for the band.
    buffer: RowBuffer,
    /// Rows of T_in copied for the band.
    light_buffer: RowBuffer,
}

/// The rows of one slice that a tap reads: a row of plane counts, of the solid mask and of
/// T_in (empty without a separate light), each `nb + 2` long with its border.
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

impl BandSlices {
    /// Room for `rows_per_slice` rows of each of [`BATCH_SLICES`] slices of `extent` = (nb,
    /// nc) voxels, with T_in when `lit`.
    pub fn new(extent: [usize; 2], rows_per_slice: usize, lit: bool) -> Self {
        let rows = BATCH_SLICES * rows_per_slice;
        let len = rows * (extent[0] + 2);
        Self {
            extent,
            rows_per_slice,
            slices: 0..0,
            first: [0; BATCH_SLICES],
            planes: vec![0.0; len],
            solid: vec![0; len],
            light: if lit { vec![1.0; len] } else { Vec::new() },
            occupied: vec![false; rows],
            has_solid: vec![false; rows],
            buffer: RowBuffer::default(),
            light_buffer: RowBuffer::default(),
        }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.planes.len() * 4
            + self.solid.len()
            + self.light.len() * 4
            + self.occupied.len() * 2
            + self.buffer.bytes()
            + self.light_buffer.bytes()
    }

    /// Border-padded row `c` of lattice slice `s` (one of the rows filled).
    #[inline(always)]
    pub fn row(&self, s: usize, c: usize) -> SliceRow<'_> {
        let slot = s - self.slices.start;
        let flag = slot * self.rows_per_slice + (c - self.first[slot]);
        let width = self.extent[0] + 2;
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

    /// Fill the rows `rows(slot)` (border-padded, at most `rows_per_slice`, clipped to the
    /// slice) of every slice of `slices` (lattice, ≤ [`BATCH_SLICES`]): densities from
    /// `densities` (and T_in from `light` if lit), plane counts by `rule`. Call it under
    /// [`pulp`]'s dispatch (the conversion vectorises). Rows holding a solid cube are recorded
    /// in `solids` if given (smooth normals of a streamed render). Without `convert` the rows
    /// are read, checked and their solids recorded, but no plane count is made (every row
    /// then reads as empty).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn fill(
        &mut self,
        slices: Range<usize>,
        rows: impl Fn(usize) -> Range<usize>,
        densities: &dyn SliceRows,
        light: Option<&dyn SliceRows>,
        rule: PlaneRule,
        solids: Option<SolidRecording<'_>>,
        convert: bool,
    ) -> Result<(), FormatError> {
        let [nb, nc] = self.extent;
        let width = nb + 2;
        self.slices = slices.clone();
        for (slot, s) in slices.enumerate() {
            let padded = rows(slot);
            let padded = padded.start.min(nc + 2)..padded.end.min(nc + 2);
            debug_assert!(padded.len() <= self.rows_per_slice);
            self.first[slot] = padded.start;
            let lattice = padded.start.max(1) - 1..padded.end.min(nc + 1).max(1) - 1;
            let lattice = lattice.start..lattice.end.max(lattice.start);
            let values = densities.rows(s, lattice.clone(), &mut self.buffer)?;
            let mut bad = false;
            let field = match light {
                Some(l) => Some(l.rows(s, lattice.clone(), &mut self.light_buffer)?),
                None => None,
            };
            for (r, c) in padded.enumerate() {
                let flag = slot * self.rows_per_slice + r;
                let at = flag * width;
                if c == 0 || c > nc {
                    // The border rows: empty, unobstructed light.
                    self.planes[at..at + width].fill(0.0);
                    self.solid[at..at + width].fill(0);
                    if !self.light.is_empty() {
                        self.light[at..at + width].fill(1.0);
                    }
                    self.occupied[flag] = false;
                    self.has_solid[flag] = false;
                    continue;
                }
                let n = c - 1 - lattice.start;
                let found = if convert {
                    rule.convert_row(
                        &values[n * nb..(n + 1) * nb],
                        &mut self.planes[at + 1..at + 1 + nb],
                        &mut self.solid[at + 1..at + 1 + nb],
                    )
                } else {
                    PlaneRule::check_row(
                        &values[n * nb..(n + 1) * nb],
                        &mut self.solid[at + 1..at + 1 + nb],
                    )
                };
                bad |= found.bad;
                if found.has_solid
                    && let Some(record) = solids
                {
                    record.recorder.record(
                        s * record.stride[0] + (c - 1) * record.stride[2],
                        record.stride[1],
                        &self.solid[at + 1..at + 1 + nb],
                    );
                }
                self.occupied[flag] = found.occupied;
                self.has_solid[flag] = found.has_solid;
                if let Some(field) = field {
                    self.light[at + 1..at + 1 + nb].copy_from_slice(&field[n * nb..(n + 1) * nb]);
                }
            }
            if bad {
                // A NaN or negative density read unchecked: the source names it.
                densities.check(s, lattice, &mut self.buffer)?;
            }
        }
        Ok(())
    }
}

/// Where [`BandSlices::fill`] records the solid cubes it converts: the recorder and the voxel
/// index strides (i fastest) of the principal axis, b and c.
#[derive(Debug, Clone, Copy)]
pub struct SolidRecording<'a> {
    /// The mask being recorded.
    pub recorder: &'a SolidRecorder,
    /// Voxel index strides of a slice, a row's b and a slice's c.
    pub stride: [usize; 3],
}

/// A worker's buffers for rows it copies or reads.
pub struct RowBuffer {
    /// Densities, page-aligned (the kernel's copy of a positioned read into an unaligned
    /// buffer is several times slower, [`formats::aligned`]).
    values: AlignedBuffer<f32>,
    /// Bytes of a positioned read.
    scratch: Option<AlignedBuffer<u8>>,
}

impl std::fmt::Debug for RowBuffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RowBuffer")
            .field("values", &self.values.len())
            .finish_non_exhaustive()
    }
}

impl Default for RowBuffer {
    fn default() -> Self {
        Self {
            values: AlignedBuffer::zeroed(0),
            scratch: None,
        }
    }
}

impl RowBuffer {
    /// Bytes held.
    fn bytes(&self) -> usize {
        self.values.len() * 4 + self.scratch.as_ref().map_or(0, |s| s.len())
    }
}

/// Rows of densities of a batch, as a [`SliceFeed`] gives them.
pub trait SliceRows: Sync {
    /// Rows `c` (lattice) of lattice slice `s`, b fastest (`c.len()·nb` densities): borrowed
    /// from memory, or copied or read into `buffer`. A source read without its NaN/negative
    /// check may return such densities; the caller then asks [`SliceRows::check`].
    fn rows<'a>(
        &'a self,
        s: usize,
        c: Range<usize>,
        buffer: &'a mut RowBuffer,
    ) -> Result<&'a [f32], FormatError>;

    /// The source's own error for a NaN or negative density in rows `c` of slice `s` (the
    /// voxel named), for rows [`SliceRows::rows`] returned unchecked. Sources in memory were
    /// checked when made: nothing to do.
    fn check(
        &self,
        _s: usize,
        _c: Range<usize>,
        _buffer: &mut RowBuffer,
    ) -> Result<(), FormatError> {
        Ok(())
    }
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
        let width = if self.axis == 0 {
            self.dims.ny
        } else {
            self.dims.nx
        };
        buffer.values.resize(c.len() * width);
        for (out, c) in buffer.values.chunks_exact_mut(width.max(1)).zip(c) {
            out.copy_from_slice(self.row(s, c));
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
        buffer.values.resize(len);
        let scratch = buffer
            .scratch
            .get_or_insert_with(|| AlignedBuffer::zeroed(0));
        // Unchecked: the conversion flags NaN and negatives in its own pass.
        self.shared
            .read_part_unchecked_at(s, c.start * self.nx, scratch, &mut buffer.values)?;
        Ok(&buffer.values)
    }

    fn check(&self, s: usize, c: Range<usize>, buffer: &mut RowBuffer) -> Result<(), FormatError> {
        buffer.values.resize(c.len() * self.nx);
        let scratch = buffer
            .scratch
            .get_or_insert_with(|| AlignedBuffer::zeroed(0));
        self.shared
            .read_part_at(s, c.start * self.nx, scratch, &mut buffer.values)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::PathOptics;

    /// Both conversion paths (f32 for a power-of-two s/a, f64 otherwise) give the N of
    /// `PathOptics::planes` (the exact method's), 0 and the solid mask for +∞, and flag NaN
    /// and negatives as the readers' check does.
    #[test]
    fn plane_counts_are_the_exact_methods_in_both_paths() {
        let densities = [
            0.0f32,
            -0.0,
            0.5,
            0.999_999_9,
            1.0,
            1.000_000_1,
            2.5,
            3.0,
            19.999_998,
            20.0,
            123.456,
            1e7,
            16_777_217.0,
            4.6e15,
            1e20,
            3e38,
            f32::MIN_POSITIVE,
            f32::INFINITY,
        ];
        for scale in [1.0, 2.0, 0.5, 0.25, 60.0, 0.37, 1.0 / 3.0] {
            for planes in [PlaneCount::Floor, PlaneCount::Fractional] {
                let readings = ReportReadings {
                    density_scale: scale,
                    planes,
                    ..Default::default()
                };
                let rule = PlaneRule::new(&readings);
                assert_eq!(
                    rule.exact_in_f32,
                    [1.0, 2.0, 0.5, 0.25].contains(&scale),
                    "{scale}"
                );
                let optics = PathOptics::new(&readings, 1.0);
                let mut out = vec![0.0; densities.len()];
                let mut solid = vec![0; densities.len()];
                let flags = rule.convert_row(&densities, &mut out, &mut solid);
                for ((&d, &n), &m) in densities.iter().zip(&out).zip(&solid) {
                    let want = if d == f32::INFINITY {
                        0.0
                    } else {
                        optics.planes(d) as f32
                    };
                    // (−0 as +0: the fractional reading passes −0 on, and R(−0) = R(0) = 0.)
                    assert!(
                        n == want && n.is_sign_positive(),
                        "D = {d}, s = {scale}, {planes:?}: {n} vs {want}"
                    );
                    assert_eq!(m == 1, d == f32::INFINITY);
                }
                assert!(flags.occupied && flags.has_solid && !flags.bad);
                for bad in [f32::NAN, -1.0, f32::NEG_INFINITY] {
                    let flags = rule.convert_row(&[1.0, bad], &mut out[..2], &mut solid[..2]);
                    assert!(flags.bad && !flags.has_solid);
                }
                let flags = rule.convert_row(&[0.0, 0.0], &mut out[..2], &mut solid[..2]);
                assert!(!flags.occupied && !flags.bad);
            }
        }
    }
}
