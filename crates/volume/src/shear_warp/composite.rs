//! Compositing the sheared slices front to back into the intermediate image (Lacroute & Levoy's
//! "shear and composite"), with the report's column loop per intermediate pixel.
//!
//! Every intermediate pixel is one ray (geometry in [`super::geometry`]). At slice s it takes
//! N = bilinear interpolation of the four plane counts around its mid-slice point (the weights
//! are the slice's constants), and the slice reflects R(N·ℓ) = −expm1(2Nℓ·ln(1−α))/(2 − α) with
//! ℓ = 1/|cos| the path through one slice in cube edges: the plane rule of `--method exact`
//! applied to a slab of one slice instead of a cube. Then the report's loop:
//!
//! ```text
//! light at the eye:   Iᵣ = R·Iₜ;  ΣIᵣ += Iᵣ·B;  Iₜ −= Iᵣ;  B *= (1−α)^{Nℓ} (A3 only)
//! separate light:     ΣIᵣ += R·T_in·4πp(θ)·B;  B *= (1−α)^{Nℓ}       (T_in bilinear too)
//! ```
//!
//! **Obstacles.** A ray stops in the first slice whose cube containing its mid-slice point is
//! solid (the nearest of the four taps; solid cubes count as empty in the interpolation). The
//! pixel records the distance from the display's near plane to where its ray enters that cube
//! ([`ShearGeometry::entry_depth`], the `exact` method's hit distance), the light reaching it and
//! B; its Iₜ and B become 0, so later slices add nothing and need no test.
//!
//! **Brick rule.** The slices are cut at the fixed 64-slice bricks of the principal axis
//! ([`crate::bricks`]); each brick's run starts from the identity (ΣIᵣ = 0, Iₜ = 1, B = 1) and
//! the runs of a pixel are folded by the binary-counter tree with (R₁ + T₁·B₁·R₂, T₁·T₂, B₁·B₂)
//! (first hit wins), image by image ([`ImageFold`]). So any cut of the principal axis into
//! brick ranges (threads, MPI ranks) gives the same bits.
//!
//! **Opaque front.** The fold also keeps the front segment's values where its T·B is below
//! [`OPAQUE_BELOW`] (2⁻¹⁶): whatever lies behind would add at most that fraction of the
//! incident light (times the phase factor under a separate light), a 256th of one of the
//! picture's 256 grey levels at exposure 1. It is part of the fold, so every cut of the axis
//! gives the same bits; and because of it a single sweep front to back skips the pixels whose
//! front runs already decide them ([`FrontDone`]): their later runs are discarded by the fold
//! whatever they hold, so leaving them uncomposited changes no bit.
//!
//! Arithmetic in f32 (eight lanes of AVX2, through [`pulp`]'s run-time dispatch): the slice loop
//! is vectorised over the pixels of an intermediate row; its rounding (≈ 10⁻⁵ of I after a
//! thousand slices) is far below the method's resampling error.

use super::fast_exp32::exp2m1_neg;
use super::geometry::{ShearGeometry, SliceOffset};
use super::slices::{BATCH_SLICES, BandSlices, PlaneRule, SliceRow, SliceRows, SolidRecording};
use crate::bricks::FoldTree;
use crate::model::ReportReadings;
use crate::normals::SolidRecorder;
use formats::FormatError;
use rayon::prelude::*;
use std::ops::Range;
use std::sync::Mutex;

/// Rows of the intermediate image one task composites through a whole batch of slices: the
/// band's state (3 × 4 bytes per pixel) and the slice rows it reads (9 rows of 16 slices,
/// 5 bytes per cube: 370 KiB at 512 cubes a row) stay in the core's 512 KiB L2 across the
/// batch.
pub const BAND_ROWS: usize = 8;

/// Pixels whose solid masks [`BatchContext::stop_at_solids`] tests at once before looking at
/// each pixel.
const SOLID_SCAN: usize = 32;

/// The fold's opaque front (module docs): a front segment whose T·B is below this keeps its
/// values, as a hit does.
pub const OPAQUE_BELOW: f32 = 1.0 / 65536.0;

/// True when the segment values `hit`, `transmitted` and `returned` of a front segment decide
/// the pixel whatever lies behind ([`RayImage::then`]: a hit, or the opaque front).
#[inline(always)]
fn decides(hit: f32, transmitted: f32, returned: f32) -> bool {
    hit.is_finite() || transmitted * returned < OPAQUE_BELOW
}

/// The pixels that the runs folded so far decide (a hit, or T·B below [`OPAQUE_BELOW`]): every
/// later run's values there are discarded by the fold, so a sweep front to back need not
/// composite them. Per intermediate row, the columns still live ([`LiveSpans`]).
#[derive(Debug, Clone)]
pub struct FrontDone {
    width: usize,
    decided: Vec<bool>,
    live: Vec<LiveSpans>,
}

/// Stretches of undecided pixels of one intermediate row, at most [`LiveSpans::MAX`]: gaps of
/// fewer than [`LiveSpans::MIN_GAP`] decided pixels are not cut out, and the last stretch takes
/// in any beyond the maximum (so they cover every undecided pixel, and some decided ones).
#[derive(Debug, Clone, Copy, Default)]
pub struct LiveSpans {
    count: usize,
    spans: [(usize, usize); LiveSpans::MAX],
}

impl LiveSpans {
    /// Stretches kept per row.
    pub const MAX: usize = 4;
    /// Decided pixels a gap needs to be cut out (shorter ones cost less to composite than a
    /// second loop).
    pub const MIN_GAP: usize = 16;

    /// The whole row of `width` pixels.
    fn whole(width: usize) -> Self {
        let mut s = Self::default();
        s.push(0, width);
        s
    }

    /// Add the stretch `lo..hi` (to the right of every one before).
    fn push(&mut self, lo: usize, hi: usize) {
        if lo >= hi {
            return;
        }
        if self.count > 0 {
            let last = &mut self.spans[self.count - 1];
            if lo < last.1 + Self::MIN_GAP || self.count == Self::MAX {
                last.1 = hi;
                return;
            }
        }
        self.spans[self.count] = (lo, hi);
        self.count += 1;
    }

    /// The stretches, left to right.
    pub fn spans(&self) -> &[(usize, usize)] {
        &self.spans[..self.count]
    }
}

impl FrontDone {
    /// Nothing decided in an image of `width` × `height` pixels.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            decided: vec![false; width * height],
            live: vec![LiveSpans::whole(width); height],
        }
    }

    /// Add the pixels that `front`, a segment in front of every run still to come (the
    /// fold's newest entry: the ones before it were added already), decides.
    pub fn add(&mut self, front: &RayImage) {
        let w = self.width;
        for q in front.rows.clone() {
            let row = q * w..(q + 1) * w;
            let mut spans = LiveSpans::default();
            let mut start = None;
            for (x, (((d, &h), &t), &b)) in self.decided[row.clone()]
                .iter_mut()
                .zip(&front.hit[row.clone()])
                .zip(&front.transmitted[row.clone()])
                .zip(&front.returned[row])
                .enumerate()
            {
                *d = *d || decides(h, t, b);
                match (*d, start) {
                    (false, None) => start = Some(x),
                    (true, Some(lo)) => {
                        spans.push(lo, x);
                        start = None;
                    }
                    _ => {}
                }
            }
            if let Some(lo) = start {
                spans.push(lo, w);
            }
            self.live[q] = spans;
        }
    }

    /// Per intermediate row, the columns still live.
    pub fn live(&self) -> &[LiveSpans] {
        &self.live
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.decided.len() + self.live.len() * std::mem::size_of::<LiveSpans>()
    }
}

/// What each sample does with the light (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lighting {
    /// Light at the eye, without A3: Iᵣ = R·Iₜ; ΣIᵣ += Iᵣ; Iₜ −= Iᵣ.
    Eye,
    /// Light at the eye with A3's return dimming B.
    EyeDimmed,
    /// A separate light: single scattering of T_in times the phase factor, dimmed by B.
    Separate {
        /// 4πp(θ) for the angle between the light and the eye.
        phase: f32,
    },
}

/// The per-sample constants of one view.
#[derive(Debug, Clone, Copy)]
pub struct SampleOptics {
    /// 2ℓ·ln(1−α)·log₂e: R(Nℓ) = −(2^{N·this} − 1)/(2 − α).
    exponent_log2: f32,
    /// −1/(2 − α).
    minus_inv_denominator: f32,
    lighting: Lighting,
}

impl SampleOptics {
    /// The constants for `readings` and a path of `path` cube edges per slice.
    pub fn new(readings: &ReportReadings, path: f64, lighting: Lighting) -> Self {
        Self {
            exponent_log2: (2.0 * path * (-readings.alpha).ln_1p() * std::f64::consts::LOG2_E)
                as f32,
            minus_inv_denominator: (-1.0 / (2.0 - readings.alpha)) as f32,
            lighting,
        }
    }
}

/// One image of per-pixel column state: a run being composited, or a folded segment.
///
/// In a run being composited, a pixel that has stopped keeps Iₜ and B at 0, its values at the
/// hit being in the run's [`LiveHits`]. In a finished segment ([`RayImage::close`])
/// `transmitted` and `returned` are the values at the hit for a pixel that stopped (the
/// segment in front of the solid cube), as in [`crate::particles::SlabColumn`].
#[derive(Debug, Clone, PartialEq)]
pub struct RayImage {
    /// Pixels along b (row length).
    pub width: usize,
    /// ΣIᵣ/I.
    pub reflected: Vec<f32>,
    /// Iₜ/I.
    pub transmitted: Vec<f32>,
    /// B.
    pub returned: Vec<f32>,
    /// Distance from the near plane to the solid cube (physical), or +∞.
    pub hit: Vec<f32>,
    /// T_in at the solid cube (a separate light; 0 otherwise).
    pub hit_light: Vec<f32>,
    /// The rows that may differ from the identity (outside them every pixel is ΣIᵣ = 0,
    /// Iₜ = 1, B = 1, no hit): a run touches only its slices' footprint, and the fold skips
    /// the rest, an exact no-op (x.then(identity) = x bit for bit).
    pub rows: Range<usize>,
}

/// Iₜ and B of a run's pixels at their hits, while the run is composited (its pixels' Iₜ and
/// B are 0 after a hit, so later slices add nothing without a test). Kept from run to run.
#[derive(Debug, Clone, Default)]
pub struct LiveHits {
    transmitted: Vec<f32>,
    returned: Vec<f32>,
}

impl LiveHits {
    /// Room for `len` pixels.
    pub fn new(len: usize) -> Self {
        Self {
            transmitted: vec![0.0; len],
            returned: vec![0.0; len],
        }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        4 * (self.transmitted.len() + self.returned.len())
    }
}

impl RayImage {
    /// The identity image (ΣIᵣ = 0, Iₜ = 1, B = 1, no hit) of `width` × `height` pixels.
    pub fn identity(width: usize, height: usize) -> Self {
        let n = width * height;
        Self {
            width,
            reflected: vec![0.0; n],
            transmitted: vec![1.0; n],
            returned: vec![1.0; n],
            hit: vec![f32::INFINITY; n],
            hit_light: vec![0.0; n],
            rows: 0..0,
        }
    }

    /// The pixels of rows `rows`.
    fn pixels(&self, rows: &Range<usize>) -> Range<usize> {
        rows.start * self.width..rows.end * self.width
    }

    /// Make this image the identity again (an image recycled for the next run: no
    /// allocation, no page faults).
    pub fn reset(&mut self) {
        let p = self.pixels(&self.rows.clone());
        self.reflected[p.clone()].fill(0.0);
        self.transmitted[p.clone()].fill(1.0);
        self.returned[p.clone()].fill(1.0);
        self.hit[p.clone()].fill(f32::INFINITY);
        self.hit_light[p].fill(0.0);
        self.rows = 0..0;
    }

    /// Mark rows `rows` as possibly changed.
    pub fn touch(&mut self, rows: Range<usize>) {
        self.rows = hull(&self.rows, &rows);
    }

    /// Pixels.
    pub fn len(&self) -> usize {
        self.reflected.len()
    }

    /// True for an image of no pixels.
    pub fn is_empty(&self) -> bool {
        self.reflected.is_empty()
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        4 * 5 * self.reflected.len()
    }

    /// End a run composited with `live`: a stopped pixel's Iₜ and B become their values at
    /// the hit (segment form).
    pub fn close(mut self, live: &LiveHits) -> Self {
        let p = self.pixels(&self.rows.clone());
        for (((t, b), &h), (&th, &bh)) in self.transmitted[p.clone()]
            .iter_mut()
            .zip(self.returned[p.clone()].iter_mut())
            .zip(&self.hit[p.clone()])
            .zip(live.transmitted[p.clone()].iter().zip(&live.returned[p]))
        {
            if h.is_finite() {
                *t = th;
                *b = bh;
            }
        }
        self
    }

    /// The image of rows `window` alone (a strip of an MPI composite): its changed rows are
    /// `self`'s within the window, shifted to start at 0.
    pub fn window(&self, window: Range<usize>) -> Self {
        let p = self.pixels(&window);
        let rows = self.rows.start.clamp(window.start, window.end) - window.start
            ..self.rows.end.clamp(window.start, window.end) - window.start;
        Self {
            width: self.width,
            reflected: self.reflected[p.clone()].to_vec(),
            transmitted: self.transmitted[p.clone()].to_vec(),
            returned: self.returned[p.clone()].to_vec(),
            hit: self.hit[p.clone()].to_vec(),
            hit_light: self.hit_light[p].to_vec(),
            rows: if rows.is_empty() { 0..0 } else { rows },
        }
    }

    /// The strips `strips` (each a [`RayImage::window`] of the same width, top to bottom) as
    /// one image.
    pub fn stack(strips: &[RayImage]) -> Self {
        let width = strips.first().map_or(0, |s| s.width);
        let mut out = Self::identity(width, 0);
        let mut first_row = 0;
        let mut rows: Option<Range<usize>> = None;
        for s in strips {
            out.reflected.extend_from_slice(&s.reflected);
            out.transmitted.extend_from_slice(&s.transmitted);
            out.returned.extend_from_slice(&s.returned);
            out.hit.extend_from_slice(&s.hit);
            out.hit_light.extend_from_slice(&s.hit_light);
            if !s.rows.is_empty() {
                let r = first_row + s.rows.start..first_row + s.rows.end;
                rows = Some(rows.map_or(r.clone(), |q| hull(&q, &r)));
            }
            first_row += s.reflected.len().checked_div(width).unwrap_or(0);
        }
        out.rows = rows.unwrap_or(0..0);
        out
    }

    /// `self` in front of `behind` (both segments), pixel by pixel: (R₁ + T₁·B₁·R₂, T₁·T₂,
    /// B₁·B₂), and a pixel that stopped in front keeps its values (first hit wins), as does one
    /// whose T₁·B₁ is below [`OPAQUE_BELOW`] (the opaque front, module docs).
    pub fn then(mut self, behind: &RayImage, parallel: bool) -> Self {
        debug_assert_eq!(self.len(), behind.len());
        // Only `behind`'s rows: elsewhere it is the identity and changes nothing.
        let span = self.pixels(&behind.rows.clone());
        self.rows = hull(&self.rows, &behind.rows);
        let chunk = (BAND_ROWS * self.width).max(1);
        let rows: Vec<SegmentRows<'_>> = self.reflected[span.clone()]
            .chunks_mut(chunk)
            .zip(self.transmitted[span.clone()].chunks_mut(chunk))
            .zip(self.returned[span.clone()].chunks_mut(chunk))
            .zip(self.hit[span.clone()].chunks_mut(chunk))
            .zip(self.hit_light[span.clone()].chunks_mut(chunk))
            .map(
                |((((reflected, transmitted), returned), hit), hit_light)| SegmentRows {
                    reflected,
                    transmitted,
                    returned,
                    hit,
                    hit_light,
                },
            )
            .collect();
        let fold = |(n, rows): (usize, SegmentRows<'_>)| {
            let range = span.start + n * chunk..span.start + n * chunk + rows.reflected.len();
            let (r2, t2, b2) = (
                &behind.reflected[range.clone()],
                &behind.transmitted[range.clone()],
                &behind.returned[range.clone()],
            );
            let (h2, l2) = (&behind.hit[range.clone()], &behind.hit_light[range]);
            // Branch-free (selects), so it vectorises.
            for x in 0..rows.reflected.len() {
                let (r, t, b) = (rows.reflected[x], rows.transmitted[x], rows.returned[x]);
                let front = decides(rows.hit[x], t, b);
                rows.reflected[x] = if front { r } else { r + t * b * r2[x] };
                rows.transmitted[x] = if front { t } else { t * t2[x] };
                rows.returned[x] = if front { b } else { b * b2[x] };
                rows.hit_light[x] = if front { rows.hit_light[x] } else { l2[x] };
                rows.hit[x] = if front { rows.hit[x] } else { h2[x] };
            }
        };
        if parallel {
            rows.into_par_iter().enumerate().for_each(fold);
        } else {
            rows.into_iter().enumerate().for_each(fold);
        }
        self
    }
}

/// The smallest range holding both `a` and `b` (an empty one holds nothing).
fn hull(a: &Range<usize>, b: &Range<usize>) -> Range<usize> {
    if a.is_empty() {
        b.clone()
    } else if b.is_empty() {
        a.clone()
    } else {
        a.start.min(b.start)..a.end.max(b.end)
    }
}

/// Rows of a segment image, for one task of [`RayImage::then`].
struct SegmentRows<'a> {
    reflected: &'a mut [f32],
    transmitted: &'a mut [f32],
    returned: &'a mut [f32],
    hit: &'a mut [f32],
    hit_light: &'a mut [f32],
}

/// The binary-counter fold of the brick rule over whole images ([`crate::bricks::TreeFold`]'s
/// order): push the runs front to back, then finish. Holds at most ⌊log₂ runs⌋ + 1 images,
/// and the last one a combination used up ([`ImageFold::spare`]).
#[derive(Debug, Default)]
pub struct ImageFold {
    stack: Vec<(u32, RayImage)>,
    spare: Option<RayImage>,
    parallel: bool,
}

impl ImageFold {
    /// An empty fold (its combinations on all cores when `parallel`).
    pub fn new(parallel: bool) -> Self {
        Self {
            stack: Vec::new(),
            spare: None,
            parallel,
        }
    }

    /// Bytes held by the images on the stack (and the spare).
    pub fn bytes(&self) -> usize {
        self.stack.iter().map(|(_, i)| i.bytes()).sum::<usize>()
            + self.spare.as_ref().map_or(0, RayImage::bytes)
    }

    /// The newest entry: the fold of the runs pushed last, in front of every run to come
    /// (for [`FrontDone::add`]).
    pub fn newest(&self) -> Option<&RayImage> {
        self.stack.last().map(|(_, image)| image)
    }

    /// An image the fold no longer needs, for the next run to reuse.
    pub fn spare(&mut self) -> Option<RayImage> {
        self.spare.take()
    }

    /// Push the next run's segment image (behind every one pushed before).
    pub fn push(&mut self, run: RayImage) {
        let mut level = 0;
        let mut value = run;
        while self.stack.last().is_some_and(|(top, _)| *top == level) {
            let (_, lower) = self.stack.pop().unwrap_or_else(|| unreachable!());
            let combined = lower.then(&value, self.parallel);
            self.spare = Some(value);
            value = combined;
            level += 1;
        }
        self.stack.push((level, value));
    }

    /// The fold of every run pushed (None when none was).
    pub fn finish(self) -> Option<RayImage> {
        let parallel = self.parallel;
        let mut entries = self.stack.into_iter().rev();
        let (_, mut acc) = entries.next()?;
        for (_, x) in entries {
            acc = x.then(&acc, parallel);
        }
        Some(acc)
    }
}

/// The images of the nodes of `tree` a worker computed, folded into the root by the tree
/// (`evaluate_node` with [`RayImage::then`]); None when a run is missing.
pub fn evaluate_tree(
    tree: &FoldTree,
    mut known: impl FnMut(crate::bricks::FoldNode) -> Option<RayImage>,
    parallel: bool,
) -> Option<RayImage> {
    let root = tree.root()?;
    tree.evaluate_node(root, &mut known, &|a: RayImage, b: RayImage| {
        a.then(&b, parallel)
    })
}

/// A band of rows of a live image, for one compositing task.
struct Band<'a> {
    /// First row.
    first_row: usize,
    reflected: &'a mut [f32],
    transmitted: &'a mut [f32],
    returned: &'a mut [f32],
    hit: &'a mut [f32],
    hit_light: &'a mut [f32],
    hit_transmitted: &'a mut [f32],
    hit_returned: &'a mut [f32],
}

/// What the tasks of one batch share.
struct BatchContext<'a> {
    geometry: &'a ShearGeometry,
    /// The batch's lattice slices, ascending.
    slices: Range<usize>,
    densities: &'a dyn SliceRows,
    light: Option<&'a dyn SliceRows>,
    rule: PlaneRule,
    optics: SampleOptics,
    width: usize,
    solids: Option<SolidRecording<'a>>,
    /// [`ShearGeometry::slice_offset`] of each slice of the batch (computed once, not per
    /// band).
    offsets: [SliceOffset; BATCH_SLICES],
    /// Per intermediate row, the columns not decided by the runs in front ([`FrontDone`]);
    /// None: all.
    live: Option<&'a [LiveSpans]>,
}

impl BatchContext<'_> {
    /// The offset of lattice slice `s` of the batch.
    #[inline(always)]
    fn offset(&self, s: usize) -> &SliceOffset {
        &self.offsets[s - self.slices.start]
    }

    /// The columns of intermediate row `q` still to composite, as stretches.
    #[inline(always)]
    fn live_columns(&self, q: usize) -> &[(usize, usize)] {
        const ALL: [(usize, usize); 1] = [(0, usize::MAX)];
        self.live.map_or(&ALL, |l| l[q].spans())
    }
}

/// Every worker's [`BandSlices`], one per thread of the pool, kept from batch to batch (fresh
/// buffers per band would cost page faults).
#[derive(Debug)]
pub struct BandPool {
    slots: Vec<Mutex<BandSlices>>,
    /// Intermediate rows per band.
    band_rows: usize,
}

impl BandPool {
    /// Buffers for bands of [`BAND_ROWS`] rows over slices of `extent`, with T_in when `lit`.
    pub fn new(extent: [usize; 2], lit: bool) -> Self {
        let band_rows = BAND_ROWS;
        let slots = (0..rayon::current_num_threads().max(1))
            .map(|_| Mutex::new(BandSlices::new(extent, band_rows + 1, lit)))
            .collect();
        Self { slots, band_rows }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.slots
            .iter()
            .map(|m| m.lock().unwrap_or_else(|e| e.into_inner()).bytes())
            .sum()
    }
}

/// Composite the lattice slices `slices` (one batch, in view order) into the live run image
/// `image` (its pixels' values at their hits in `live`), the rows of every slice from `densities` (and T_in from `light`), each band of
/// intermediate rows converting the rows it reads into a buffer of `pool`; returns the samples
/// taken (pixel × slice pairs in occupied rows). The solid cubes of the rows read are
/// recorded in `solids` if given. Only the columns `undecided[q]` of each row q are composited when
/// `undecided` is given (the pixels the runs in front have not decided, [`FrontDone`]); a band
/// with none still reads its rows (checking them, recording their solids) but converts and
/// composites nothing.
#[allow(clippy::too_many_arguments)]
pub fn composite_batch(
    image: &mut RayImage,
    live: &mut LiveHits,
    geometry: &ShearGeometry,
    slices: Range<usize>,
    densities: &dyn SliceRows,
    light: Option<&dyn SliceRows>,
    rule: PlaneRule,
    optics: SampleOptics,
    pool: &BandPool,
    parallel: bool,
    solids: Option<&SolidRecorder>,
    undecided: Option<&[LiveSpans]>,
) -> Result<u64, FormatError> {
    let width = image.width;
    let band_rows = pool.band_rows;
    let chunk = (band_rows * width).max(1);
    debug_assert!(slices.len() <= BATCH_SLICES);
    let mut offsets = [geometry.slice_offset(slices.start); BATCH_SLICES];
    for (slot, s) in slices.clone().enumerate() {
        let offset = geometry.slice_offset(s);
        offsets[slot] = offset;
        if !offset.pixels(0, geometry.slice_extent[0], width).is_empty() {
            image.touch(offset.pixels(1, geometry.slice_extent[1], geometry.image[1]));
        }
    }
    let context = BatchContext {
        geometry,
        slices,
        densities,
        light,
        rule,
        optics,
        width,
        solids: solids.map(|recorder| {
            let dims = recorder.dims();
            let strides = [1, dims.nx, dims.nx * dims.ny];
            SolidRecording {
                recorder,
                stride: [
                    strides[geometry.axis],
                    strides[geometry.across[0]],
                    strides[geometry.across[1]],
                ],
            }
        }),
        offsets,
        live: undecided,
    };
    let bands: Vec<Band<'_>> = image
        .reflected
        .chunks_mut(chunk)
        .zip(image.transmitted.chunks_mut(chunk))
        .zip(image.returned.chunks_mut(chunk))
        .zip(image.hit.chunks_mut(chunk))
        .zip(image.hit_light.chunks_mut(chunk))
        .zip(live.transmitted.chunks_mut(chunk))
        .zip(live.returned.chunks_mut(chunk))
        .enumerate()
        .map(
            |(n, ((((((reflected, transmitted), returned), hit), hit_light), ht), hr))| Band {
                first_row: n * band_rows,
                reflected,
                transmitted,
                returned,
                hit,
                hit_light,
                hit_transmitted: ht,
                hit_returned: hr,
            },
        )
        .collect();
    let arch = pulp::Arch::new();
    let run = |band: Band<'_>| -> Result<u64, FormatError> {
        let slot = rayon::current_thread_index().unwrap_or(0) % pool.slots.len();
        let mut local = pool.slots[slot].lock().unwrap_or_else(|e| e.into_inner());
        arch.dispatch(BandJob {
            context: &context,
            band,
            local: &mut local,
        })
    };
    if parallel {
        bands
            .into_par_iter()
            .map(run)
            .try_reduce(|| 0, |a, b| Ok(a + b))
    } else {
        bands.into_iter().map(run).sum()
    }
}

/// One band through one batch, for [`pulp::Arch::dispatch`]: the rows it reads converted
/// into `local`, then composited, compiled for the widest vector unit found at run time.
struct BandJob<'c, 'a> {
    context: &'c BatchContext<'a>,
    band: Band<'c>,
    local: &'c mut BandSlices,
}

impl pulp::WithSimd for BandJob<'_, '_> {
    type Output = Result<u64, FormatError>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Result<u64, FormatError> {
        let BandJob {
            context,
            mut band,
            local,
        } = self;
        let g = context.geometry;
        let rows = band.reflected.len() / context.width.max(1);
        let (first_row, last_row) = (band.first_row, band.first_row + rows);
        let first_slice = context.slices.start;
        // A band whose pixels the runs in front all decided only reads (and checks, and
        // records the solids of) its rows.
        let convert = (first_row..last_row).any(|q| !context.live_columns(q).is_empty());
        // Of every slice, the rows the band's pixels read: (border-padded) lower taps of the
        // band's rows inside the slice's footprint, and one more for the upper taps.
        local.fill(
            context.slices.clone(),
            |slot| {
                let offset = context.offset(first_slice + slot);
                let inside = offset.pixels(1, g.slice_extent[1], g.image[1]);
                let (q0, q1) = (inside.start.max(first_row), inside.end.min(last_row));
                if q0 >= q1 {
                    return 0..0;
                }
                let lower = |q: usize| (q as isize + offset.shift[1] + 1) as usize;
                lower(q0)..lower(q1 - 1) + 2
            },
            context.densities,
            context.light,
            context.rule,
            context.solids,
            convert,
        )?;
        if !convert {
            return Ok(0);
        }
        Ok(match context.optics.lighting {
            Lighting::Eye => context.band::<EYE>(&mut band, local),
            Lighting::EyeDimmed => context.band::<EYE_DIMMED>(&mut band, local),
            Lighting::Separate { .. } => context.band::<SEPARATE>(&mut band, local),
        })
    }
}

/// [`Lighting`] as a constant for the compiled loops.
const EYE: u8 = 0;
const EYE_DIMMED: u8 = 1;
const SEPARATE: u8 = 2;

impl SampleOptics {
    /// What multiplies Σ weight·N (planes per cube edge times the path fraction) into the
    /// argument y of [`Self::step`]: 2ℓ·ln(1−α)·log₂e with the light at the eye (y for
    /// 2^y − 1 = expm1(2Nℓ·ln(1−α))), half of it otherwise (y for the one exponential of B).
    /// The compositor folds it into its tap weights.
    #[inline(always)]
    fn log2_scale<const MODE: u8>(&self) -> f32 {
        if MODE == EYE {
            self.exponent_log2
        } else {
            0.5 * self.exponent_log2
        }
    }

    /// The report's loop for one pixel through a slab path whose planes give the argument
    /// `y` ([`Self::log2_scale`] times Σ weight·N), lit by `lit` (T_in; only under a separate
    /// light): R = −expm1(2Nℓ·ln(1−α))/(2 − α), then the step of the module docs.
    #[inline(always)]
    fn step<const MODE: u8>(&self, y: f32, lit: f32, r: &mut f32, t: &mut f32, b: &mut f32) {
        if MODE == EYE {
            let reflect = exp2m1_neg(y) * self.minus_inv_denominator;
            let ir = reflect * *t;
            *r += ir;
            *t -= ir;
            return;
        }
        // One exponential for both: with m = expm1(Nℓ·ln(1−α)), B = 1 + m and
        // expm1(2Nℓ·ln(1−α)) = m·(m + 2), which keeps its relative precision for small m.
        let m = exp2m1_neg(y);
        let reflect = m * (m + 2.0) * self.minus_inv_denominator;
        let back = 1.0 + m;
        match MODE {
            EYE_DIMMED => {
                let ir = reflect * *t;
                *r += ir * *b;
                *t -= ir;
                *b *= back;
            }
            _ => {
                let phase = match self.lighting {
                    Lighting::Separate { phase } => phase,
                    _ => 1.0,
                };
                *r += reflect * lit * phase * *b;
                *b *= back;
            }
        }
    }
}

impl BatchContext<'_> {
    /// Every slice of the batch, front first, over the rows of `band`.
    #[inline(always)]
    fn band<const MODE: u8>(&self, band: &mut Band<'_>, local: &BandSlices) -> u64 {
        let g = self.geometry;
        let width = self.width;
        let rows = band.reflected.len() / width.max(1);
        let mut samples = 0;
        for s in g.view_order(self.slices.clone()) {
            let offset = self.offset(s);
            let columns = offset.pixels(0, g.slice_extent[0], width);
            let slice_rows = offset.pixels(1, g.slice_extent[1], g.image[1]);
            let first = slice_rows.start.max(band.first_row);
            let last = slice_rows.end.min(band.first_row + rows);
            if columns.is_empty() {
                continue;
            }
            let taps = Taps::of(offset);
            // Border-padded index of pixel `columns.start`'s lower cube along b.
            let tap = (columns.start as isize + offset.shift[0] + 1) as usize;
            for q in first..last {
                // Border-padded rows c0 and c0 + 1 hold the lower and upper cubes.
                let c0 = (q as isize + offset.shift[1] + 1) as usize;
                let rows = [local.row(s, c0), local.row(s, c0 + 1)];
                let local = (q - band.first_row) * width;
                // Only the columns the runs in front left undecided.
                for &(from, to) in self.live_columns(q) {
                    let (lo, hi) = (columns.start.max(from), columns.end.min(to));
                    if lo >= hi {
                        continue;
                    }
                    let tap = tap + (lo - columns.start);
                    let pixels = local + lo..local + hi;
                    if rows[0].has_solid || rows[1].has_solid {
                        self.stop_at_solids::<MODE>(
                            band,
                            s,
                            q,
                            offset,
                            lo,
                            tap,
                            &rows,
                            pixels.clone(),
                        );
                    }
                    if !(rows[0].occupied || rows[1].occupied) {
                        continue;
                    }
                    samples += pixels.len() as u64;
                    self.row::<MODE>(band, pixels, tap, &rows, &taps);
                }
            }
        }
        samples
    }

    /// The pixels `pixels` of a band row (intermediate row `q`, first column `first_column`,
    /// whose lower cube along b has padded index `tap`) that have not stopped and whose ray
    /// meets a solid cube in slice `s`: the slab's path in front of that cube is composited,
    /// the hit recorded (entry distance, Iₜ, B, T_in) and the pixel stopped (Iₜ = B = 0).
    /// Stretches of [`SOLID_SCAN`] pixels whose cubes hold no solid one are skipped after a
    /// vectorised OR over the masks.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn stop_at_solids<const MODE: u8>(
        &self,
        band: &mut Band<'_>,
        s: usize,
        q: usize,
        offset: &SliceOffset,
        first_column: usize,
        tap: usize,
        rows: &[SliceRow<'_>; 2],
        pixels: std::ops::Range<usize>,
    ) {
        let pieces = &offset.pieces[..offset.piece_count];
        let len = pixels.len();
        let any_solid = |row: &SliceRow<'_>, from: usize, to: usize| {
            row.solid[tap + from..tap + to + 1]
                .iter()
                .fold(0u8, |a, &m| a | m)
                != 0
        };
        for start in (0..len).step_by(SOLID_SCAN) {
            let end = (start + SOLID_SCAN).min(len);
            if !any_solid(&rows[0], start, end) && !any_solid(&rows[1], start, end) {
                continue;
            }
            for n in start..end {
                let x = pixels.start + n;
                if band.hit[x].is_finite() {
                    continue;
                }
                self.stop_pixel::<MODE>(
                    band,
                    s,
                    q,
                    offset,
                    pieces,
                    first_column + n,
                    tap + n,
                    rows,
                    x,
                );
            }
        }
    }

    /// One pixel of [`Self::stop_at_solids`]: its lower cube at padded index `tap`, its state
    /// at band index `x`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn stop_pixel<const MODE: u8>(
        &self,
        band: &mut Band<'_>,
        s: usize,
        q: usize,
        offset: &SliceOffset,
        pieces: &[(usize, f64, f64)],
        p: usize,
        tap: usize,
        rows: &[SliceRow<'_>; 2],
        x: usize,
    ) {
        let g = self.geometry;
        let mut planes = 0.0f32;
        let mut lit = 0.0f32;
        let mut before = 0.0f64;
        for &(cube, _, fraction) in pieces {
            let (db, dc) = (cube & 1, cube >> 1);
            let row = &rows[dc];
            let t = tap + db;
            if row.solid[t] == 0 {
                planes += fraction as f32 * row.planes[t];
                if !row.light.is_empty() {
                    lit += fraction as f32 * row.light[t];
                }
                before += fraction;
                continue;
            }
            // The path in front of the solid cube (T_in averaged over it).
            if before > 0.0 {
                let lit = lit / before as f32;
                let (r, t_, b) = (
                    &mut band.reflected[x],
                    &mut band.transmitted[x],
                    &mut band.returned[x],
                );
                let y = planes * self.optics.log2_scale::<MODE>();
                self.optics.step::<MODE>(y, lit, r, t_, b);
            }
            let mut voxel = [0; 3];
            voxel[g.axis] = s;
            voxel[g.across[0]] = t - 1;
            voxel[g.across[1]] = (q as isize + offset.shift[1] + dc as isize) as usize;
            band.hit[x] = g.entry_depth(p, q, voxel) as f32;
            band.hit_transmitted[x] = band.transmitted[x];
            band.hit_returned[x] = band.returned[x];
            if !row.light.is_empty() {
                band.hit_light[x] = row.light[t];
            }
            band.transmitted[x] = 0.0;
            band.returned[x] = 0.0;
            return;
        }
    }

    /// One row of one slice: Σ weight·N over the cubes the rays cross (1 to 3 of the four),
    /// R and the report's loop for the band's pixels `pixels`, whose lower cubes start at
    /// padded index `tap`.
    #[inline(always)]
    fn row<const MODE: u8>(
        &self,
        band: &mut Band<'_>,
        pixels: std::ops::Range<usize>,
        tap: usize,
        rows: &[SliceRow<'_>; 2],
        taps: &Taps,
    ) {
        match taps.count {
            1 => self.row_taps::<MODE, 1>(band, pixels, tap, rows, taps),
            2 => self.row_taps::<MODE, 2>(band, pixels, tap, rows, taps),
            _ => self.row_taps::<MODE, 3>(band, pixels, tap, rows, taps),
        }
    }

    /// [`Self::row`] over the first `K` taps of `taps`.
    #[inline(always)]
    fn row_taps<const MODE: u8, const K: usize>(
        &self,
        band: &mut Band<'_>,
        pixels: std::ops::Range<usize>,
        tap: usize,
        rows: &[SliceRow<'_>; 2],
        taps: &Taps,
    ) {
        let n = pixels.len();
        let at = |k: usize| tap + (taps.cube[k] & 1);
        let row = |k: usize| &rows[taps.cube[k] >> 1];
        // Named slices (not an array of them), so that the loop vectorises; taps past K are
        // never read (the `K >` tests are constants).
        let tap_of = |k: usize| {
            let k = if k < K { k } else { 0 };
            &row(k).planes[at(k)..at(k) + n]
        };
        let (p0, p1, p2) = (tap_of(0), tap_of(1), tap_of(2));
        // The path fractions times the exponent's scale: Σ w·N is the argument y itself.
        let scale = self.optics.log2_scale::<MODE>();
        let [w0, w1, w2] = taps.weight.map(|w| w * scale);
        let r = &mut band.reflected[pixels.clone()];
        let t = &mut band.transmitted[pixels.clone()];
        let b = &mut band.returned[pixels];
        let optics = &self.optics;
        if MODE == SEPARATE {
            let light_of = |k: usize| {
                let k = if k < K { k } else { 0 };
                &row(k).light[at(k)..at(k) + n]
            };
            let (l0, l1, l2) = (light_of(0), light_of(1), light_of(2));
            let [f0, f1, f2] = taps.weight;
            for i in 0..n {
                let mut sum = w0 * p0[i];
                let mut lit = f0 * l0[i];
                if K > 1 {
                    sum = w1.mul_add(p1[i], sum);
                    lit = f1.mul_add(l1[i], lit);
                }
                if K > 2 {
                    sum = w2.mul_add(p2[i], sum);
                    lit = f2.mul_add(l2[i], lit);
                }
                optics.step::<MODE>(sum, lit, &mut r[i], &mut t[i], &mut b[i]);
            }
        } else {
            for i in 0..n {
                let mut sum = w0 * p0[i];
                if K > 1 {
                    sum = w1.mul_add(p1[i], sum);
                }
                if K > 2 {
                    sum = w2.mul_add(p2[i], sum);
                }
                optics.step::<MODE>(sum, 0.0, &mut r[i], &mut t[i], &mut b[i]);
            }
        }
    }
}

/// The cubes a slice's rays cross, in order ([`SliceOffset::pieces`]), with their path
/// fractions in f32: cube = b offset + 2·c offset from the lower cube.
#[derive(Debug, Clone, Copy)]
struct Taps {
    cube: [usize; 3],
    weight: [f32; 3],
    count: usize,
}

impl Taps {
    fn of(offset: &SliceOffset) -> Self {
        let mut taps = Self {
            cube: [0; 3],
            weight: [0.0; 3],
            count: offset.piece_count.max(1),
        };
        for (k, &(cube, _, fraction)) in offset.pieces[..offset.piece_count].iter().enumerate() {
            taps.cube[k] = cube;
            taps.weight[k] = fraction as f32;
        }
        taps
    }
}
