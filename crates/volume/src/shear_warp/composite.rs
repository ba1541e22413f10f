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
//! Arithmetic in f32 (eight lanes of AVX2, through [`pulp`]'s run-time dispatch): the slice loop
//! is vectorised over the pixels of an intermediate row; its rounding (≈ 10⁻⁵ of I after a
//! thousand slices) is far below the method's resampling error.

use super::fast_exp32::expm1_neg;
use super::geometry::{ShearGeometry, SliceOffset};
use super::slices::{SliceBatch, SliceRow};
use crate::bricks::FoldTree;
use crate::model::ReportReadings;
use rayon::prelude::*;

/// Rows of the intermediate image one task composites through a whole batch of slices: the
/// band's state (3 × 4 bytes per pixel) stays in the core's cache across the batch.
const BAND_ROWS: usize = 8;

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
    /// 2ℓ·ln(1−α): R(Nℓ) = −expm1(N·this)/(2 − α).
    exponent: f32,
    /// −1/(2 − α).
    minus_inv_denominator: f32,
    lighting: Lighting,
}

impl SampleOptics {
    /// The constants for `readings` and a path of `path` cube edges per slice.
    pub fn new(readings: &ReportReadings, path: f64, lighting: Lighting) -> Self {
        Self {
            exponent: (2.0 * path * (-readings.alpha).ln_1p()) as f32,
            minus_inv_denominator: (-1.0 / (2.0 - readings.alpha)) as f32,
            lighting,
        }
    }
}

/// One image of per-pixel column state: a run being composited, or a folded segment.
///
/// In a run being composited (`live`), a pixel that has stopped keeps Iₜ and B at 0 and its
/// values at the hit in `hit_transmitted` / `hit_returned`. In a finished segment
/// ([`RayImage::close`]) `transmitted` and `returned` are the values at the hit for a pixel that
/// stopped (the segment in front of the solid cube), as in [`crate::particles::SlabColumn`].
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
    /// While live: Iₜ at the hit.
    hit_transmitted: Vec<f32>,
    /// While live: B at the hit.
    hit_returned: Vec<f32>,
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
            hit_transmitted: vec![0.0; n],
            hit_returned: vec![0.0; n],
        }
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
        4 * (self.reflected.len()
            + self.transmitted.len()
            + self.returned.len()
            + self.hit.len()
            + self.hit_light.len()
            + self.hit_transmitted.len()
            + self.hit_returned.len())
    }

    /// End a run: a stopped pixel's Iₜ and B become their values at the hit (segment form);
    /// the live-only arrays are dropped.
    pub fn close(mut self) -> Self {
        for (((t, b), &h), (&th, &bh)) in self
            .transmitted
            .iter_mut()
            .zip(self.returned.iter_mut())
            .zip(&self.hit)
            .zip(self.hit_transmitted.iter().zip(&self.hit_returned))
        {
            if h.is_finite() {
                *t = th;
                *b = bh;
            }
        }
        self.hit_transmitted = Vec::new();
        self.hit_returned = Vec::new();
        self
    }

    /// `self` in front of `behind` (both segments), pixel by pixel: (R₁ + T₁·B₁·R₂, T₁·T₂,
    /// B₁·B₂), and a pixel that stopped in front keeps its values (first hit wins).
    pub fn then(mut self, behind: &RayImage, parallel: bool) -> Self {
        debug_assert_eq!(self.len(), behind.len());
        let chunk = (BAND_ROWS * self.width).max(1);
        let rows: Vec<SegmentRows<'_>> = self
            .reflected
            .chunks_mut(chunk)
            .zip(self.transmitted.chunks_mut(chunk))
            .zip(self.returned.chunks_mut(chunk))
            .zip(self.hit.chunks_mut(chunk))
            .zip(self.hit_light.chunks_mut(chunk))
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
            let at = n * chunk;
            for x in 0..rows.reflected.len() {
                if rows.hit[x].is_finite() {
                    continue;
                }
                let y = at + x;
                rows.reflected[x] += rows.transmitted[x] * rows.returned[x] * behind.reflected[y];
                rows.transmitted[x] *= behind.transmitted[y];
                rows.returned[x] *= behind.returned[y];
                rows.hit[x] = behind.hit[y];
                rows.hit_light[x] = behind.hit_light[y];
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

/// Rows of a segment image, for one task of [`RayImage::then`].
struct SegmentRows<'a> {
    reflected: &'a mut [f32],
    transmitted: &'a mut [f32],
    returned: &'a mut [f32],
    hit: &'a mut [f32],
    hit_light: &'a mut [f32],
}

/// The binary-counter fold of the brick rule over whole images ([`crate::bricks::TreeFold`]'s
/// order): push the runs front to back, then finish. Holds at most ⌊log₂ runs⌋ + 1 images.
#[derive(Debug, Default)]
pub struct ImageFold {
    stack: Vec<(u32, RayImage)>,
    parallel: bool,
}

impl ImageFold {
    /// An empty fold (its combinations on all cores when `parallel`).
    pub fn new(parallel: bool) -> Self {
        Self {
            stack: Vec::new(),
            parallel,
        }
    }

    /// Bytes held by the images on the stack.
    pub fn bytes(&self) -> usize {
        self.stack.iter().map(|(_, i)| i.bytes()).sum()
    }

    /// Push the next run's segment image (behind every one pushed before).
    pub fn push(&mut self, run: RayImage) {
        let mut level = 0;
        let mut value = run;
        while self.stack.last().is_some_and(|(top, _)| *top == level) {
            let (_, lower) = self.stack.pop().unwrap_or_else(|| unreachable!());
            value = lower.then(&value, self.parallel);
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
    batch: &'a SliceBatch,
    optics: SampleOptics,
    width: usize,
}

/// Composite the slices of `batch` (in view order) into the live run image `image`; returns
/// the samples taken (pixel × slice pairs that read the slice).
pub fn composite_batch(
    image: &mut RayImage,
    geometry: &ShearGeometry,
    batch: &SliceBatch,
    optics: SampleOptics,
    parallel: bool,
) -> u64 {
    let width = image.width;
    let chunk = (BAND_ROWS * width).max(1);
    let context = BatchContext {
        geometry,
        batch,
        optics,
        width,
    };
    let bands: Vec<Band<'_>> = image
        .reflected
        .chunks_mut(chunk)
        .zip(image.transmitted.chunks_mut(chunk))
        .zip(image.returned.chunks_mut(chunk))
        .zip(image.hit.chunks_mut(chunk))
        .zip(image.hit_light.chunks_mut(chunk))
        .zip(image.hit_transmitted.chunks_mut(chunk))
        .zip(image.hit_returned.chunks_mut(chunk))
        .enumerate()
        .map(
            |(n, ((((((reflected, transmitted), returned), hit), hit_light), ht), hr))| Band {
                first_row: n * BAND_ROWS,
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
    let run = |band: Band<'_>| -> u64 {
        arch.dispatch(BandJob {
            context: &context,
            band,
        })
    };
    if parallel {
        bands.into_par_iter().map(run).sum()
    } else {
        bands.into_iter().map(run).sum()
    }
}

/// One band through one batch, for [`pulp::Arch::dispatch`]: compiled for the widest vector
/// unit found at run time.
struct BandJob<'c, 'a> {
    context: &'c BatchContext<'a>,
    band: Band<'c>,
}

impl pulp::WithSimd for BandJob<'_, '_> {
    type Output = u64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> u64 {
        let BandJob { context, mut band } = self;
        match context.optics.lighting {
            Lighting::Eye => context.band::<EYE>(&mut band),
            Lighting::EyeDimmed => context.band::<EYE_DIMMED>(&mut band),
            Lighting::Separate { .. } => context.band::<SEPARATE>(&mut band),
        }
    }
}

/// [`Lighting`] as a constant for the compiled loops.
const EYE: u8 = 0;
const EYE_DIMMED: u8 = 1;
const SEPARATE: u8 = 2;

impl SampleOptics {
    /// The report's loop for one pixel through a slab path holding `planes` planes per cube
    /// edge times the path fraction (Σ weight·N), lit by `lit` (T_in; only under a separate
    /// light): R = −expm1(planes·2ℓ·ln(1−α))/(2 − α), then the step of the module docs.
    #[inline(always)]
    fn step<const MODE: u8>(&self, planes: f32, lit: f32, r: &mut f32, t: &mut f32, b: &mut f32) {
        let reflect = expm1_neg(planes * self.exponent) * self.minus_inv_denominator;
        match MODE {
            EYE => {
                let ir = reflect * *t;
                *r += ir;
                *t -= ir;
            }
            EYE_DIMMED => {
                let back = 1.0 + expm1_neg(planes * (0.5 * self.exponent));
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
                let back = 1.0 + expm1_neg(planes * (0.5 * self.exponent));
                *r += reflect * lit * phase * *b;
                *b *= back;
            }
        }
    }
}

impl BatchContext<'_> {
    /// Every slice of the batch, front first, over the rows of `band`.
    #[inline(always)]
    fn band<const MODE: u8>(&self, band: &mut Band<'_>) -> u64 {
        let g = self.geometry;
        let width = self.width;
        let rows = band.reflected.len() / width.max(1);
        let mut samples = 0;
        for s in g.view_order(self.batch.slices()) {
            let offset = g.slice_offset(s);
            let columns = offset.pixels(0, g.slice_extent[0], width);
            let slice_rows = offset.pixels(1, g.slice_extent[1], g.image[1]);
            let first = slice_rows.start.max(band.first_row);
            let last = slice_rows.end.min(band.first_row + rows);
            if columns.is_empty() {
                continue;
            }
            let weights = Weights::of(&offset);
            // Border-padded index of pixel `columns.start`'s lower cube along b.
            let tap = (columns.start as isize + offset.shift[0] + 1) as usize;
            for q in first..last {
                // Border-padded rows c0 and c0 + 1 hold the lower and upper cubes.
                let c0 = (q as isize + offset.shift[1] + 1) as usize;
                let rows = [self.batch.row(s, c0), self.batch.row(s, c0 + 1)];
                let local = (q - band.first_row) * width;
                let pixels = local + columns.start..local + columns.end;
                if rows[0].has_solid || rows[1].has_solid {
                    self.stop_at_solids::<MODE>(
                        band,
                        s,
                        q,
                        &offset,
                        columns.start,
                        tap,
                        &rows,
                        pixels.clone(),
                    );
                }
                if !(rows[0].occupied || rows[1].occupied) {
                    continue;
                }
                samples += pixels.len() as u64;
                self.row::<MODE>(band, pixels, tap, &rows, &weights);
            }
        }
        samples
    }

    /// The pixels `pixels` of a band row (intermediate row `q`, first column `first_column`,
    /// whose lower cube along b has padded index `tap`) that have not stopped and whose ray
    /// meets a solid cube in slice `s`: the slab's path in front of that cube is composited,
    /// the hit recorded (entry distance, Iₜ, B, T_in) and the pixel stopped (Iₜ = B = 0).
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
        let g = self.geometry;
        let pieces = &offset.pieces[..offset.piece_count];
        for (n, x) in pixels.enumerate() {
            if band.hit[x].is_finite() {
                continue;
            }
            let mut planes = 0.0f32;
            let mut lit = 0.0f32;
            for &(cube, _, fraction) in pieces {
                let (db, dc) = (cube & 1, cube >> 1);
                let row = &rows[dc];
                let t = tap + n + db;
                if row.solid[t] == 0 {
                    planes += fraction as f32 * row.planes[t];
                    if !row.light.is_empty() {
                        lit += fraction as f32 * row.light[t];
                    }
                    continue;
                }
                // The path in front of the solid cube (T_in averaged over it).
                let before: f64 = pieces.iter().take_while(|p| p.0 != cube).map(|p| p.2).sum();
                if before > 0.0 {
                    let lit = lit / before as f32;
                    let (r, t_, b) = (
                        &mut band.reflected[x],
                        &mut band.transmitted[x],
                        &mut band.returned[x],
                    );
                    self.optics.step::<MODE>(planes, lit, r, t_, b);
                }
                let mut voxel = [0; 3];
                voxel[g.axis] = s;
                voxel[g.across[0]] = t - 1;
                voxel[g.across[1]] = (q as isize + offset.shift[1] + dc as isize) as usize;
                band.hit[x] = g.entry_depth(first_column + n, q, voxel) as f32;
                band.hit_transmitted[x] = band.transmitted[x];
                band.hit_returned[x] = band.returned[x];
                if !row.light.is_empty() {
                    band.hit_light[x] = row.light[t];
                }
                band.transmitted[x] = 0.0;
                band.returned[x] = 0.0;
                break;
            }
        }
    }

    /// One row of one slice: Σ weight·N over the four cubes, R and the report's loop for the
    /// band's pixels `pixels`, whose lower cubes start at padded index `tap`.
    #[inline(always)]
    fn row<const MODE: u8>(
        &self,
        band: &mut Band<'_>,
        pixels: std::ops::Range<usize>,
        tap: usize,
        rows: &[SliceRow<'_>; 2],
        w: &Weights,
    ) {
        let n = pixels.len();
        let a0 = &rows[0].planes[tap..tap + n];
        let a1 = &rows[0].planes[tap + 1..tap + 1 + n];
        let b0 = &rows[1].planes[tap..tap + n];
        let b1 = &rows[1].planes[tap + 1..tap + 1 + n];
        let r = &mut band.reflected[pixels.clone()];
        let t = &mut band.transmitted[pixels.clone()];
        let b = &mut band.returned[pixels];
        let optics = &self.optics;
        if MODE == SEPARATE {
            let l0 = &rows[0].light[tap..tap + n];
            let l1 = &rows[0].light[tap + 1..tap + 1 + n];
            let m0 = &rows[1].light[tap..tap + n];
            let m1 = &rows[1].light[tap + 1..tap + 1 + n];
            for i in 0..n {
                let planes = w.w00 * a0[i] + w.w10 * a1[i] + w.w01 * b0[i] + w.w11 * b1[i];
                let lit = w.w00 * l0[i] + w.w10 * l1[i] + w.w01 * m0[i] + w.w11 * m1[i];
                optics.step::<MODE>(planes, lit, &mut r[i], &mut t[i], &mut b[i]);
            }
        } else {
            for i in 0..n {
                let planes = w.w00 * a0[i] + w.w10 * a1[i] + w.w01 * b0[i] + w.w11 * b1[i];
                optics.step::<MODE>(planes, 0.0, &mut r[i], &mut t[i], &mut b[i]);
            }
        }
    }
}

/// The four path fractions of a slice ([`SliceOffset::weights`]) in f32.
#[derive(Debug, Clone, Copy)]
struct Weights {
    w00: f32,
    w10: f32,
    w01: f32,
    w11: f32,
}

impl Weights {
    fn of(offset: &SliceOffset) -> Self {
        let [w00, w10, w01, w11] = offset.weights.map(|w| w as f32);
        Self { w00, w10, w01, w11 }
    }
}
