//! The per-plane column update of the report's loop (Ch. 3.2, Eq. 3.2–3.3) and the fast
//! bit-identical kernel for the literal readings.

use crate::obstacle::NO_SURFACE;
use crate::particles::CubeOptics;

/// A block with fewer than 1/8 of its cubes holding planes takes the branching update loop:
/// below that density the branch predicts well and skipping beats the branch-free pass.
const SPARSE_BLOCK_FRACTION: usize = 8;
/// Columns tested together for "no cube holds a plane" and updated together across the fused
/// planes (smaller skips more of thin smoke, larger costs less per test). 128: 16 planes × 128
/// columns of table indices (8 KiB) stay in L1 beside the column state; 64 was no faster and
/// wider blocks were slower (bench `render`, log in `benches/README.md`).
const SKIP_BLOCK: usize = 128;

/// Where a column met its first obstacle voxel, and the light that reached it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Hit {
    /// S: planes in front of the obstacle voxel ([`NO_SURFACE`] = none met).
    pub(super) depth: u32,
    /// Iₜ,S−1: the light transmitted to the surface (relative to the source).
    pub(super) transmitted: f64,
    /// B at the surface: the back-transmittance of the cubes in front (1 without A3).
    pub(super) returned: f64,
}

/// The hit of a column that met no obstacle.
pub(super) const NO_HIT: Hit = Hit {
    depth: NO_SURFACE,
    transmitted: 0.0,
    returned: 0.0,
};

/// The state of a run of columns (the renderer's column arrays or a slice of them).
pub(super) struct ColumnState<'a> {
    /// ΣIᵣ of each column.
    pub(super) reflected: &'a mut [f64],
    /// Iₜ of each column (0 once stopped by an obstacle).
    pub(super) transmitted: &'a mut [f64],
    /// B, the back-transmittance of the cubes in front (option A3).
    pub(super) returned: &'a mut [f64],
    /// First obstacle voxel of each column.
    pub(super) hits: &'a mut [Hit],
}

impl ColumnState<'_> {
    /// The same columns for the fast kernel, which only reads B.
    pub(super) fn run(&mut self) -> ColumnRun<'_> {
        ColumnRun {
            reflected: self.reflected,
            transmitted: self.transmitted,
            returned: self.returned,
            hits: self.hits,
        }
    }
}

/// A run of columns as the fast kernel sees it (no return attenuation: B is only read).
pub(super) struct ColumnRun<'a> {
    reflected: &'a mut [f64],
    transmitted: &'a mut [f64],
    returned: &'a [f64],
    hits: &'a mut [Hit],
}

/// One plane's step for a run of columns: the report's loop body (Iᵣ = R·Iₜ; Iₜ −= Iᵣ; sum Iᵣ),
/// or the first obstacle of a column (remember Iₜ, stop the column by setting Iₜ = 0).
/// `RETURN_ATTENUATION` is reading A3 ([`crate::model::ReportReadings::return_attenuation`]).
#[inline]
pub(super) fn step_columns<const RETURN_ATTENUATION: bool>(
    optics: &CubeOptics,
    floor: Option<&FloorKernel>,
    depth: u32,
    densities: &[f32],
    columns: &mut ColumnState<'_>,
) {
    match floor {
        Some(kernel) if !RETURN_ATTENUATION => kernel.step(depth, densities, columns.run()),
        _ => step_columns_general::<RETURN_ATTENUATION>(optics, depth, densities, columns),
    }
}

/// Table slots that hold R(N) before the padding with R(∞) when the table is short (α ≥
/// 0.0046; α = 0.005 saturates at N = 3805): 32 KiB of the table are touched, so they stay in L1
/// beside the column state.
const SMALL_TABLE_SLOTS: usize = 1 << 12;
/// Slots of the padded table: [`crate::particles::MAX_TABLE_PLANES`] = 2¹⁶, so a `u16` index
/// needs neither a mask nor a bounds check.
const TABLE_SLOTS: usize = crate::particles::MAX_TABLE_PLANES;
const _: () = assert!(TABLE_SLOTS == u16::MAX as usize + 1);
/// Runs shorter than this take the scalar loop (views along x step one column at a time).
const SHORT_RUN: usize = 32;

/// R(N) for N = 0 … `top`, padded past saturation with R(∞) up to `top`, in a 2¹⁶-slot array
/// so that any `u16` index is in bounds. The slots past `top` are never read (N is clamped to
/// `top`); they stay zero pages that are never touched. Shared between the renderers of the
/// column blocks of one view.
#[derive(Debug)]
struct PaddedTable {
    slots: Box<[f64; TABLE_SLOTS]>,
    /// The last slot read: [`SMALL_TABLE_SLOTS`] − 1 for a short table, else 2¹⁶ − 1.
    top: u16,
}

impl PaddedTable {
    fn new(table: &[f64]) -> Option<Self> {
        let last = *table.last()?;
        let used = if table.len() <= SMALL_TABLE_SLOTS {
            SMALL_TABLE_SLOTS
        } else {
            TABLE_SLOTS
        };
        // Zeroed memory comes from fresh pages; only the `used` slots are written.
        let mut slots = vec![0.0; TABLE_SLOTS];
        slots.get_mut(..used)?.fill(last);
        slots.get_mut(..table.len())?.copy_from_slice(table);
        Some(Self {
            slots: slots.into_boxed_slice().try_into().ok()?,
            top: (used - 1) as u16,
        })
    }
}

/// The kernel for the report's defaults (N = ⌊D·s/a⌋ with the floor, no A3, a saturating
/// table): per block of columns a plane-count pass, then a branch-free column update.
/// Bit-identical to [`step_columns_general`] and so to `column_serial`:
/// - N is ⌊D·s/a⌋ clamped to the table (the table is flat past saturation, so clamping to the
///   padded size gives the same R), NaN and negative products give N = 0, like `as u64`;
/// - obstacle voxels get N = 0 in the update and are recorded afterwards (a column meets at
///   most one voxel per plane, so the order inside a plane does not matter);
/// - R(0) = +0 and a stopped column has Iₜ = +0, so updating an empty cube or a stopped column
///   adds +0 and subtracts +0: no bit changes, and the update needs no branch;
/// - the update is the serial loop's `Iᵣ = R·Iₜ; ΣIᵣ += Iᵣ; Iₜ −= Iᵣ` in f64, in that order.
#[derive(Debug, Clone)]
pub(super) struct FloorKernel {
    /// s/a.
    scale: f64,
    /// s/a as f32 when it is a power of two within f32's normal range: then D·(s/a) is exact in
    /// f32 (or overflows to +∞, which clamps the same way), so four lanes per SSE2 register
    /// give the same N as the f64 product.
    scale_f32: Option<f32>,
    table: std::sync::Arc<PaddedTable>,
    /// (R(a), R(b)) for every two plane counts a, b < [`PAIR_COUNTS`] ([`PairTable`]), made
    /// when a block first needs it (a small frame of a movie may never need it).
    pairs: std::sync::Arc<std::sync::OnceLock<PairTable>>,
    /// The same for a, b < [`WIDE_PAIR_COUNTS`], for blocks with counts of 64 … 127.
    wide_pairs: std::sync::Arc<std::sync::OnceLock<PairTable>>,
    /// The vector unit [`Self::step_planes`] runs on, detected once.
    arch: pulp::Arch,
}

impl FloorKernel {
    pub(super) fn new(optics: &CubeOptics) -> Option<Self> {
        let (scale, table) = optics.floor_table()?;
        let table = std::sync::Arc::new(PaddedTable::new(table)?);
        let (pairs, wide_pairs) = Default::default();
        let narrow = scale as f32;
        let exact_power_of_two = scale.is_finite()
            && narrow.is_normal()
            && narrow as f64 == scale
            && narrow.to_bits() & 0x007f_ffff == 0
            && (2f32.powi(-64)..=2f32.powi(64)).contains(&narrow);
        Some(Self {
            scale,
            scale_f32: exact_power_of_two.then_some(narrow),
            table,
            pairs,
            wide_pairs,
            arch: pulp::Arch::new(),
        })
    }

    fn step(
        &self,
        depth: u32,
        densities: &[f32],
        ColumnRun {
            reflected,
            transmitted,
            returned,
            hits,
        }: ColumnRun<'_>,
    ) {
        let n = densities.len();
        let (reflected, transmitted, returned, hits) = (
            &mut reflected[..n],
            &mut transmitted[..n],
            &returned[..n],
            &mut hits[..n],
        );
        let table = &self.table;
        if n < SHORT_RUN {
            step_scalar(
                self.scale,
                table,
                depth,
                densities,
                ColumnRun {
                    reflected,
                    transmitted,
                    returned,
                    hits,
                },
            );
            return;
        }
        let mut index = [0u16; SKIP_BLOCK];
        for start in (0..n).step_by(SKIP_BLOCK) {
            let end = (start + SKIP_BLOCK).min(n);
            let block = &densities[start..end];
            // All cubes without planes (N = 0, no obstacle)? Empty smoke stops here.
            if self.is_clear(block) {
                continue;
            }
            let idx = &mut index[..block.len()];
            let PlaneCounts {
                occupied, solid, ..
            } = self.plane_counts::<true>(block, idx);
            let refl = &mut reflected[start..end];
            let trans = &mut transmitted[start..end];
            let sparse = (occupied as usize) * SPARSE_BLOCK_FRACTION < idx.len();
            update_plane(&table.slots, idx, sparse, refl, trans);
            if solid {
                record_hits(
                    depth,
                    block,
                    trans,
                    &returned[start..end],
                    &mut hits[start..end],
                );
            }
        }
    }

    /// True when no cube of the block holds a plane (N = 0 and no obstacle) and no density is
    /// NaN or negative: a cheaper test than [`Self::plane_counts`], for empty smoke. (A block
    /// with a bad density is not clear, so that [`Self::plane_counts`] reports it.)
    #[inline(always)]
    fn is_clear(&self, block: &[f32]) -> bool {
        match self.scale_f32 {
            Some(1.0) => block
                .iter()
                .fold(true, |clear, &d| clear & (0.0..1.0).contains(&d)),
            Some(s) => block
                .iter()
                .fold(true, |clear, &d| clear & (d >= 0.0) & (d * s < 1.0)),
            None => block.iter().fold(true, |clear, &d| {
                clear & (d >= 0.0) & ((d as f64 * self.scale) < 1.0)
            }),
        }
    }

    /// The pair table of counts below `counts` held in `slot`, made on first use.
    #[inline(always)]
    fn pair_table<'s>(
        &self,
        slot: &'s std::sync::OnceLock<PairTable>,
        counts: usize,
    ) -> &'s PairTable {
        slot.get_or_init(|| PairTable::new(&self.table, counts))
    }

    /// The narrowest pair table that covers a group whose plane counts OR to `counts_or`
    /// (every count is ≤ the OR), if any does.
    #[inline(always)]
    fn pairs_for(&self, counts_or: u32) -> Option<&PairTable> {
        let counts_or = counts_or as usize;
        if counts_or < PAIR_COUNTS {
            Some(self.pair_table(&self.pairs, PAIR_COUNTS))
        } else if counts_or < WIDE_PAIR_COUNTS {
            Some(self.pair_table(&self.wide_pairs, WIDE_PAIR_COUNTS))
        } else {
            None
        }
    }

    /// Table indices of a block ([`plane_counts_by`] with [`floor_f32`] or [`floor_f64`]).
    ///
    /// Without `COUNT` the block first takes [`plane_counts_plain`], which only notes the
    /// largest bit pattern; a block whose densities are all finite, ≥ +0 and not −0 (bit
    /// patterns below that of +∞) is then done, and any other block is counted again by
    /// [`plane_counts_by`], which sorts obstacles from NaN and negatives.
    #[inline(always)]
    fn plane_counts<const COUNT: bool>(&self, block: &[f32], idx: &mut [u16]) -> PlaneCounts {
        let top = self.table.top as f64;
        let narrow = top as f32;
        match self.scale_f32 {
            Some(1.0) => counts_with::<COUNT>(block, idx, |d| floor_f32::<false>(d, 1.0, narrow)),
            Some(s) => counts_with::<COUNT>(block, idx, |d| floor_f32::<true>(d, s, narrow)),
            None => counts_with::<COUNT>(block, idx, |d| floor_f64(d, self.scale, top)),
        }
    }

    /// All planes of a slab for one parallel chunk of columns (view along z) starting at
    /// column `start`. Per block of columns the plane counts of up to [`FUSED_PLANES`] planes
    /// are computed first; if none of them holds an obstacle, each column then takes those
    /// planes' updates one after the other in registers, in depth order (the same operations
    /// in the same order as plane by plane, so the same bits), else plane by plane.
    ///
    /// Dispatched at run time to the widest vector unit ([`pulp`]: AVX2 + FMA on x86-64 when
    /// present); Rust never fuses a multiply and an add, so every unit gives the same bits.
    ///
    /// Returns false when a density of the planes' part is NaN or negative (the check of
    /// [`formats::source::check_plane`], done in the same pass; the columns' state is then
    /// meaningless and the caller re-reads to name the voxel).
    pub(super) fn step_planes(
        &self,
        depth0: u32,
        planes: &[&[f32]],
        start: usize,
        columns: ColumnRun<'_>,
    ) -> bool {
        self.step_planes_on(self.arch, depth0, planes, start, columns)
    }

    /// [`Self::step_planes`] on the vector unit `arch` (the tests compare every unit with the
    /// scalar one).
    pub(super) fn step_planes_on(
        &self,
        arch: pulp::Arch,
        depth0: u32,
        planes: &[&[f32]],
        start: usize,
        columns: ColumnRun<'_>,
    ) -> bool {
        arch.dispatch(StepPlanes {
            kernel: self,
            depth0,
            planes,
            start,
            columns,
        })
    }

    #[inline(always)]
    fn step_planes_with(
        &self,
        depth0: u32,
        planes: &[&[f32]],
        start: usize,
        ColumnRun {
            reflected,
            transmitted,
            returned,
            hits,
        }: ColumnRun<'_>,
    ) -> bool {
        let n = reflected.len();
        let (transmitted, returned, hits) = (&mut transmitted[..n], &returned[..n], &mut hits[..n]);
        let table = &self.table;
        let mut valid = true;
        if n < SHORT_RUN {
            for (p, plane) in planes.iter().enumerate() {
                let densities = &plane[start..start + n];
                let columns = ColumnRun {
                    reflected: &mut reflected[..],
                    transmitted: &mut transmitted[..],
                    returned,
                    hits: &mut hits[..],
                };
                valid &= step_scalar(self.scale, table, depth0 + p as u32, densities, columns);
            }
            return valid;
        }
        let mut index = [[0u16; SKIP_BLOCK]; FUSED_PLANES];
        // Scratch of update_fused_pairs (each entry read was written for the same group).
        let mut pair_index = [[0u16; SKIP_BLOCK / 2]; FUSED_PLANES];
        for b0 in (0..n).step_by(SKIP_BLOCK) {
            let b1 = (b0 + SKIP_BLOCK).min(n);
            let len = b1 - b0;
            let refl = &mut reflected[b0..b1];
            let trans = &mut transmitted[b0..b1];
            // Skip the "clear" test while blocks are not clear (dense data).
            let mut try_clear = true;
            for (g, group) in planes.chunks(FUSED_PLANES).enumerate() {
                let mut active = [0usize; FUSED_PLANES];
                let mut n_active = 0;
                let mut solid = false;
                // The OR of every index of the group: below 2ᵇ when all are.
                let mut counts_or = 0u32;
                for (q, (plane, idx)) in group.iter().zip(index.iter_mut()).enumerate() {
                    let block = &plane[start + b0..start + b1];
                    if try_clear && self.is_clear(block) {
                        continue;
                    }
                    let counts = self.plane_counts::<false>(block, &mut idx[..len]);
                    valid &= counts.valid;
                    try_clear = counts.occupied == 0 && !counts.solid;
                    if !try_clear {
                        active[n_active] = q;
                        n_active += 1;
                        solid |= counts.solid;
                        counts_or |= counts.occupied;
                    }
                }
                let active = &active[..n_active];
                if !solid {
                    if let Some(pairs) = self.pairs_for(counts_or) {
                        update_fused_pairs(
                            pairs,
                            &table.slots,
                            &index,
                            &mut pair_index,
                            active,
                            refl,
                            trans,
                        );
                    } else {
                        update_fused(&table.slots, &index, active, refl, trans);
                    }
                    continue;
                }
                for &q in active {
                    update_plane(&table.slots, &index[q][..len], false, refl, trans);
                    let depth = depth0 + (g * FUSED_PLANES + q) as u32;
                    record_hits(
                        depth,
                        &group[q][start + b0..start + b1],
                        trans,
                        &returned[b0..b1],
                        &mut hits[b0..b1],
                    );
                }
            }
        }
        valid
    }
}

/// [`FloorKernel::step_planes`] as a [`pulp::WithSimd`] operation: the whole fused pass
/// inlines into the function compiled for the vector unit found.
struct StepPlanes<'k, 'p, 'c> {
    kernel: &'k FloorKernel,
    depth0: u32,
    planes: &'p [&'p [f32]],
    start: usize,
    columns: ColumnRun<'c>,
}

impl pulp::WithSimd for StepPlanes<'_, '_, '_> {
    type Output = bool;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> bool {
        let Self {
            kernel,
            depth0,
            planes,
            start,
            columns,
        } = self;
        kernel.step_planes_with(depth0, planes, start, columns)
    }
}

/// Planes whose updates a column takes in registers before its state goes back to memory.
const FUSED_PLANES: usize = 16;
/// Columns updated together in the fused loop: four SSE2 registers each of R and Iₜ, enough
/// independent chains to hide the multiply–subtract latency of one column.
const FUSED_LANES: usize = 8;

/// One plane's update of a block: Iᵣ = R(N)·Iₜ; ΣIᵣ += Iᵣ; Iₜ −= Iᵣ (branch-free, or with a
/// branch over N = 0 for sparse blocks; the same bits either way).
#[inline(always)]
fn update_plane(
    table: &[f64; TABLE_SLOTS],
    idx: &[u16],
    sparse: bool,
    refl: &mut [f64],
    trans: &mut [f64],
) {
    if sparse {
        for ((r, t), &i) in refl.iter_mut().zip(trans.iter_mut()).zip(idx) {
            if i != 0 {
                let ir = table[i as usize] * *t;
                *r += ir;
                *t -= ir;
            }
        }
    } else {
        for ((r, t), &i) in refl.iter_mut().zip(trans.iter_mut()).zip(idx) {
            let ir = table[i as usize] * *t;
            *r += ir;
            *t -= ir;
        }
    }
}

/// The updates of the planes `active` (indices into `index`, in depth order) for every column
/// of the block, column state held in registers across the planes.
#[inline(always)]
fn update_fused(
    table: &[f64; TABLE_SLOTS],
    index: &[[u16; SKIP_BLOCK]; FUSED_PLANES],
    active: &[usize],
    refl: &mut [f64],
    trans: &mut [f64],
) {
    update_fused_by(table, index, active, refl, trans, |q, c| {
        let i: [u16; FUSED_LANES] = index[q][c..c + FUSED_LANES].try_into().unwrap_or_default();
        std::array::from_fn(|l| table[i[l] as usize])
    });
}

/// The fused loop of [`update_fused`] and [`update_fused_pairs`]: for each run of
/// [`FUSED_LANES`] columns starting at c, the planes `active` in depth order take
/// Iᵣ = R·Iₜ; ΣIᵣ += Iᵣ; Iₜ −= Iᵣ with the R that `lane_r(q, c)` fetches for plane q
/// (q < [`FUSED_PLANES`]); the last `len % FUSED_LANES` columns take [`update_plane`].
#[inline(always)]
fn update_fused_by(
    table: &[f64; TABLE_SLOTS],
    index: &[[u16; SKIP_BLOCK]; FUSED_PLANES],
    active: &[usize],
    refl: &mut [f64],
    trans: &mut [f64],
    lane_r: impl Fn(usize, usize) -> [f64; FUSED_LANES],
) {
    if active.is_empty() {
        return;
    }
    let len = refl.len();
    let whole = len - len % FUSED_LANES;
    for c in (0..whole).step_by(FUSED_LANES) {
        // The slices are exactly FUSED_LANES long, so the conversions cannot fail (the default
        // is never taken; it only avoids a panic path in the hot loop).
        let mut r: [f64; FUSED_LANES] = refl[c..c + FUSED_LANES].try_into().unwrap_or_default();
        let mut t: [f64; FUSED_LANES] = trans[c..c + FUSED_LANES].try_into().unwrap_or_default();
        for &q in active {
            let rr = lane_r(q & (FUSED_PLANES - 1), c);
            for l in 0..FUSED_LANES {
                let ir = rr[l] * t[l];
                r[l] += ir;
                t[l] -= ir;
            }
        }
        refl[c..c + FUSED_LANES].copy_from_slice(&r);
        trans[c..c + FUSED_LANES].copy_from_slice(&t);
    }
    for &q in active {
        update_plane(
            table,
            &index[q][whole..len],
            false,
            &mut refl[whole..],
            &mut trans[whole..],
        );
    }
}

/// Plane counts covered by [`PairTable`]: N < 64, six bits each. 32 counts would not cover
/// denser smoke, and one 128-count table alone was slower on small counts (the cause was not
/// isolated), so 128 counts are only the second, wide table (bench `render` on the dense
/// volume scaled to N ≤ 20, ≤ 62 and ≤ 124; log in `benches/README.md`).
const PAIR_COUNTS: usize = 64;
/// Plane counts covered by the wide [`PairTable`] (N < 128; 256 KiB, in L2), for the blocks
/// that the narrow one does not cover.
const WIDE_PAIR_COUNTS: usize = 128;
const _: () = assert!(2 * WIDE_PAIR_COUNTS * WIDE_PAIR_COUNTS <= TABLE_SLOTS);

/// R(N) of two neighbouring columns at once: pair p = a + 2ᵇ·b holds (R(a), R(b)) for a, b < 2ᵇ
/// (b = 6: 64 KiB, of which the pairs of the counts present are touched, 8 KiB for N ≤ 20;
/// b = 7 for the wide table). A group of planes whose plane counts are all below 2ᵇ in a block
/// (the OR of the counts tells)
/// fetches two columns' R with one 16-byte load at a pair index computed in a vector pass,
/// instead of two index loads and two table loads: the same R, so the same bits, and faster on
/// dense smoke (bench `render`, `volume_512`; log in `benches/README.md`).
#[derive(Debug)]
struct PairTable {
    /// Counts covered: a, b < 2^`bits`.
    bits: u32,
    /// Flat: pair p is `slots[2p]`, `slots[2p + 1]`. 2¹⁶ + 1 slots so that for any `u16`
    /// index i both i and i + 1 are in bounds without a mask; only the first 2·4ᵇⁱᵗˢ are written
    /// (the rest stay untouched zero pages).
    slots: Box<[f64; TABLE_SLOTS + 1]>,
}

impl PairTable {
    /// The pairs of counts below `counts` (a power of two, 2·counts² ≤ 2¹⁶).
    fn new(table: &PaddedTable, counts: usize) -> Self {
        let mut slots: Box<[f64; TABLE_SLOTS + 1]> = vec![0.0; TABLE_SLOTS + 1]
            .into_boxed_slice()
            .try_into()
            .unwrap_or_else(|_| unreachable!("the vector has the array's length"));
        for p in 0..counts * counts {
            slots[2 * p] = table.slots[p % counts];
            slots[2 * p + 1] = table.slots[p / counts];
        }
        Self {
            bits: counts.trailing_zeros(),
            slots,
        }
    }
}

/// [`update_fused`] for a block whose plane counts are all below 2^`pairs.bits`: per plane a
/// vector pass turns the `u16` indices of columns 2k and 2k + 1 into one pair index, then each
/// column pair of the block takes its planes' updates with one [`PairTable`] load per plane.
#[inline(always)]
fn update_fused_pairs(
    pairs: &PairTable,
    table: &[f64; TABLE_SLOTS],
    index: &[[u16; SKIP_BLOCK]; FUSED_PLANES],
    pair_index: &mut [[u16; SKIP_BLOCK / 2]; FUSED_PLANES],
    active: &[usize],
    refl: &mut [f64],
    trans: &mut [f64],
) {
    let whole = refl.len() - refl.len() % FUSED_LANES;
    for &q in active {
        let q = q & (FUSED_PLANES - 1);
        let (counts, out) = (&index[q], &mut pair_index[q]);
        for (o, two) in out.iter_mut().zip(counts[..whole].chunks_exact(2)) {
            // Both < 2^bits, so 2p < 2·4^bits (the written slots).
            *o = (two[0] | (two[1] << pairs.bits)) << 1;
        }
    }
    const HALF: usize = FUSED_LANES / 2;
    let pair_index = &*pair_index;
    update_fused_by(table, index, active, refl, trans, |q, c| {
        let p: [u16; HALF] = pair_index[q][c / 2..c / 2 + HALF]
            .try_into()
            .unwrap_or_default();
        std::array::from_fn(|l| pairs.slots[p[l / 2] as usize + l % 2])
    });
}

/// 2²³: adding it to an f32 in [0, 2²³) leaves the nearest integer in the mantissa.
const ROUND_F32: f32 = 8_388_608.0;
/// 2⁵²: the same for f64.
const ROUND_F64: f64 = 4_503_599_627_370_496.0;

/// What a block's plane-count pass found besides the indices.
struct PlaneCounts {
    /// Cubes with N > 0 if counted, else a value that is 0 exactly when there are none.
    occupied: u32,
    /// Any obstacle voxel (+∞).
    solid: bool,
    /// No density NaN or negative.
    valid: bool,
}

/// The table indices of a block, N = `floor(D)` (≤ 2¹⁶ − 1) with obstacle voxels (+∞) given
/// N = 0, and what the pass found ([`PlaneCounts`]; `COUNT`: count the cubes with N > 0).
#[inline(always)]
fn plane_counts_by<const COUNT: bool>(
    block: &[f32],
    idx: &mut [u16],
    floor: impl Fn(f32) -> u32,
) -> PlaneCounts {
    let mut occupied = 0u32;
    let mut solid = false;
    let mut valid = true;
    for (o, &d) in idx.iter_mut().zip(block) {
        let i = floor(d);
        let obstacle = d == f32::INFINITY;
        let i = if obstacle { 0 } else { i };
        // i ≤ top < 2¹⁶.
        *o = i as u16;
        if COUNT {
            occupied += (i != 0) as u32;
        } else {
            occupied |= i;
        }
        solid |= obstacle;
        valid &= d >= 0.0;
    }
    PlaneCounts {
        occupied,
        solid,
        valid,
    }
}

/// [`FloorKernel::plane_counts`] for one floor: without `COUNT`, [`plane_counts_plain`] first
/// and [`plane_counts_by`] only for a block with a special density; with `COUNT`, the exact
/// pass.
#[inline(always)]
fn counts_with<const COUNT: bool>(
    block: &[f32],
    idx: &mut [u16],
    floor: impl Fn(f32) -> u32 + Copy,
) -> PlaneCounts {
    if !COUNT {
        let (occupied, highest) = plane_counts_plain(block, idx, floor);
        if highest < f32::INFINITY.to_bits() {
            return PlaneCounts {
                occupied,
                solid: false,
                valid: true,
            };
        }
    }
    plane_counts_by::<COUNT>(block, idx, floor)
}

/// The table indices of a block as [`plane_counts_by`] gives them when no density is +∞, NaN,
/// negative or −0, with the OR of the indices (0 exactly when no cube holds a plane) and the
/// largest bit pattern of the densities as `u32`: every such special density has a pattern ≥
/// that of +∞ (the sign bit, or an exponent of all ones), every other density one below it. One
/// unsigned maximum per eight densities replaces the obstacle and validity tests.
#[inline(always)]
fn plane_counts_plain(block: &[f32], idx: &mut [u16], floor: impl Fn(f32) -> u32) -> (u32, u32) {
    let mut occupied = 0u32;
    let mut highest = 0u32;
    for (o, &d) in idx.iter_mut().zip(block) {
        let i = floor(d);
        // i ≤ top < 2¹⁶.
        *o = i as u16;
        occupied |= i;
        highest = highest.max(d.to_bits());
    }
    (occupied, highest)
}

/// N = ⌊D·s⌋ clamped to [0, top] (NaN → 0) for s a power of two (exact in f32; `SCALED`
/// false: s = 1).
#[inline(always)]
fn floor_f32<const SCALED: bool>(d: f32, scale: f32, top: f32) -> u32 {
    let x = if SCALED { d * scale } else { d };
    let x = if x > 0.0 { x } else { 0.0 };
    let x = if x < top { x } else { top };
    // ⌊x⌋ for 0 ≤ x < 2²³ without a saturating cast (which SSE2 cannot vectorise): x + 2²³
    // rounds x to the nearest integer in the low mantissa bits; one less if that rounded up.
    let y = x + ROUND_F32;
    let rounded_up = (y - ROUND_F32 > x) as u32;
    y.to_bits().wrapping_sub(ROUND_F32.to_bits()) - rounded_up
}

/// [`floor_f32`] for any s/a: the product in f64, as in `CubeOptics::plane_count`.
#[inline(always)]
fn floor_f64(d: f32, scale: f64, top: f64) -> u32 {
    let x = d as f64 * scale;
    let x = if x > 0.0 { x } else { 0.0 };
    let x = if x < top { x } else { top };
    // ⌊x⌋ as in floor_f32, with 2⁵² (0 ≤ x < 2⁵²).
    let y = x + ROUND_F64;
    let rounded_up = (y - ROUND_F64 > x) as u32;
    (y.to_bits().wrapping_sub(ROUND_F64.to_bits()) as u32) - rounded_up
}

/// The first obstacle voxel of each column: remember Iₜ in front of it and stop the column.
#[inline(always)]
fn record_hits(
    depth: u32,
    densities: &[f32],
    transmitted: &mut [f64],
    returned: &[f64],
    hits: &mut [Hit],
) {
    for (((&d, t), &b), hit) in densities
        .iter()
        .zip(transmitted.iter_mut())
        .zip(returned)
        .zip(hits)
    {
        if d == f32::INFINITY && hit.depth == NO_SURFACE {
            *hit = Hit {
                depth,
                transmitted: *t,
                returned: b,
            };
            *t = 0.0;
        }
    }
}

/// The kernel's scalar loop for short runs (same arithmetic, one column at a time); false when
/// a density is NaN or negative.
#[inline(always)]
fn step_scalar(
    scale: f64,
    table: &PaddedTable,
    depth: u32,
    densities: &[f32],
    ColumnRun {
        reflected,
        transmitted,
        returned,
        hits,
    }: ColumnRun<'_>,
) -> bool {
    let top = table.top as f64;
    let mut valid = true;
    for ((((&d, r), t), &b), hit) in densities
        .iter()
        .zip(reflected.iter_mut())
        .zip(transmitted.iter_mut())
        .zip(returned)
        .zip(hits.iter_mut())
    {
        valid &= d >= 0.0;
        let x = d as f64 * scale;
        #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must skip too, like N = 0
        if !(x >= 1.0) {
            continue; // N = 0: R = 0, nothing changes
        }
        if d == f32::INFINITY {
            if hit.depth == NO_SURFACE {
                *hit = Hit {
                    depth,
                    transmitted: *t,
                    returned: b,
                };
                *t = 0.0;
            }
            continue;
        }
        let i = if x < top { x as u16 } else { table.top };
        let ir = table.slots[i as usize] * *t;
        *r += ir;
        *t -= ir;
    }
    valid
}

#[inline]
fn step_columns_general<const RETURN_ATTENUATION: bool>(
    optics: &CubeOptics,
    depth: u32,
    densities: &[f32],
    columns: &mut ColumnState<'_>,
) {
    let ColumnState {
        reflected,
        transmitted,
        returned,
        hits,
    } = columns;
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
        if RETURN_ATTENUATION {
            reflected[c] += ir * returned[c];
            returned[c] *= optics.back_transmittance(d);
        } else {
            reflected[c] += ir;
        }
        transmitted[c] -= ir;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ReportReadings;

    /// Marsaglia's xorshift64 from `seed` (≠ 0): the tests' reproducible random numbers.
    fn xorshift(mut seed: u64) -> impl FnMut() -> u64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        }
    }

    /// The fused pass reports every NaN and negative density (−0 is not negative, as in
    /// `check_plane`), wherever it sits: in the short scalar loop, in a clear block of empty
    /// smoke, in a dense block, beside an obstacle, in any plane of a group; on every vector
    /// unit. Valid planes (zeros, smoke, +∞ obstacles) pass.
    #[test]
    fn the_fused_pass_finds_every_nan_and_negative() {
        for alpha in [0.005, 0.3] {
            let readings = ReportReadings {
                alpha,
                ..ReportReadings::default()
            };
            let kernel = FloorKernel::new(&CubeOptics::new(&readings)).expect("fast kernel");
            for n in [7usize, 31, 32, 200, 1000] {
                for fill in [0.0f32, 0.5, 7.3] {
                    let base: Vec<Vec<f32>> = (0..20)
                        .map(|p| {
                            (0..n)
                                .map(|c| {
                                    if (c + p) % 97 == 5 {
                                        f32::INFINITY
                                    } else {
                                        fill
                                    }
                                })
                                .collect()
                        })
                        .collect();
                    let run = |planes: &[Vec<f32>], arch: pulp::Arch| {
                        let refs: Vec<&[f32]> = planes.iter().map(Vec::as_slice).collect();
                        let (mut reflected, mut transmitted) = (vec![0.0; n], vec![1.0; n]);
                        let returned = vec![1.0; n];
                        let mut hits = vec![NO_HIT; n];
                        let columns = ColumnRun {
                            reflected: &mut reflected,
                            transmitted: &mut transmitted,
                            returned: &returned,
                            hits: &mut hits,
                        };
                        kernel.step_planes_on(arch, 0, &refs, 0, columns)
                    };
                    for arch in [pulp::Arch::new(), pulp::Arch::Scalar] {
                        assert!(run(&base, arch), "n {n} fill {fill}");
                        let mut negative_zero = base.clone();
                        negative_zero[3][n / 2] = -0.0;
                        assert!(run(&negative_zero, arch));
                        for bad in [f32::NAN, -1.0, -1e-45, f32::NEG_INFINITY] {
                            for (p, c) in [(0, 0), (19, n - 1), (7, n / 3), (16, n / 2)] {
                                let mut planes = base.clone();
                                planes[p][c] = bad;
                                assert!(
                                    !run(&planes, arch),
                                    "{bad} at plane {p} column {c} of {n}, fill {fill}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    /// The plain count pass with its fall-back gives exactly the indices, obstacle flag and
    /// validity of the exact pass, whatever one density of the block is: every special value
    /// (+∞, −∞, NaN, −0, negatives down to the smallest subnormal) and the finite values beside
    /// them (0, the smallest subnormal, the largest f32), at every place, for s/a = 1, a power of
    /// two and any other factor, with both table sizes.
    #[test]
    fn the_plain_count_pass_and_its_fall_back_equal_the_exact_pass() {
        let specials = [
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            -0.0,
            -1e-45,
            -3.5,
            0.0,
            1e-45,
            f32::MAX,
            4095.9,
            65_536.0,
        ];
        for (alpha, density_scale) in [(0.5, 1.0), (0.3, 4.0), (0.3, 0.37), (0.002, 1.0)] {
            let readings = ReportReadings {
                alpha,
                density_scale,
                ..ReportReadings::default()
            };
            let kernel = FloorKernel::new(&CubeOptics::new(&readings)).expect("fast kernel");
            for len in [1usize, 9, 128] {
                for &special in &specials {
                    for at in [0, len / 2, len - 1] {
                        let block: Vec<f32> = (0..len)
                            .map(|c| {
                                if c == at {
                                    special
                                } else {
                                    (c % 5) as f32 * 0.7
                                }
                            })
                            .collect();
                        let (mut fast_idx, mut exact_idx) = (vec![7u16; len], vec![9u16; len]);
                        let fast = kernel.plane_counts::<false>(&block, &mut fast_idx);
                        // With COUNT the kernel takes the exact pass alone.
                        let want = kernel.plane_counts::<true>(&block, &mut exact_idx);
                        let what =
                            format!("{special} at {at} of {len}, α {alpha} s {density_scale}");
                        assert_eq!(fast_idx, exact_idx, "{what}");
                        assert_eq!(fast.solid, want.solid, "{what}");
                        assert_eq!(fast.valid, want.valid, "{what}");
                        assert_eq!(fast.occupied == 0, want.occupied == 0, "{what}");
                    }
                }
            }
        }
    }

    /// The pair-table update gives every column the bits of the one-column update, for plane
    /// counts below [`PAIR_COUNTS`] (and [`WIDE_PAIR_COUNTS`], the wide table) in any mix, any
    /// set of active planes (in depth order, with gaps) and
    /// block lengths with and without a tail of fewer than eight columns; both table sizes.
    #[test]
    fn the_pair_table_update_equals_the_one_column_update() {
        let mut next = xorshift(0x9A1B_5EED_u64);
        for alpha in [0.5, 0.3, 0.002] {
            let readings = ReportReadings {
                alpha,
                ..ReportReadings::default()
            };
            let kernel = FloorKernel::new(&CubeOptics::new(&readings)).expect("fast kernel");
            for (pairs, counts) in [
                (kernel.pair_table(&kernel.pairs, PAIR_COUNTS), PAIR_COUNTS),
                (
                    kernel.pair_table(&kernel.wide_pairs, WIDE_PAIR_COUNTS),
                    WIDE_PAIR_COUNTS,
                ),
            ] {
                for len in [8usize, 9, 15, 16, 64, 127, 128] {
                    for round in 0..8 {
                        let mut index = [[0u16; SKIP_BLOCK]; FUSED_PLANES];
                        for row in index.iter_mut() {
                            for i in row.iter_mut() {
                                // Mostly thin smoke, some empty cubes, now and then the
                                // largest count the pairs cover.
                                *i = match next() % 8 {
                                    0 => 0,
                                    1 => (counts - 1) as u16,
                                    2 => (next() % counts as u64) as u16,
                                    _ => (next() % 21) as u16,
                                };
                            }
                        }
                        let active: Vec<usize> = (0..FUSED_PLANES)
                            .filter(|_| round == 0 || !next().is_multiple_of(3))
                            .collect();
                        let refl0: Vec<f64> = (0..len).map(|c| c as f64 * 1e-3).collect();
                        let trans0: Vec<f64> = (0..len).map(|c| 1.0 - c as f64 * 1e-3).collect();
                        let (mut refl_a, mut trans_a) = (refl0.clone(), trans0.clone());
                        let (mut refl_b, mut trans_b) = (refl0.clone(), trans0.clone());
                        update_fused(
                            &kernel.table.slots,
                            &index,
                            &active,
                            &mut refl_a,
                            &mut trans_a,
                        );
                        update_fused_pairs(
                            pairs,
                            &kernel.table.slots,
                            &index,
                            &mut [[0u16; SKIP_BLOCK / 2]; FUSED_PLANES],
                            &active,
                            &mut refl_b,
                            &mut trans_b,
                        );
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        let what = format!(
                            "α {alpha}, counts < {counts}, {len} columns, planes {active:?}"
                        );
                        assert_eq!(bits(&refl_a), bits(&refl_b), "ΣIᵣ, {what}");
                        assert_eq!(bits(&trans_a), bits(&trans_b), "Iₜ, {what}");
                        assert_ne!(bits(&refl_a), bits(&refl0), "something was updated, {what}");
                    }
                }
            }
        }
    }

    /// The fused pass dispatched to the widest vector unit found (AVX2 and FMA on this
    /// machine) leaves every column's state bit for bit as the scalar unit does: 16 planes of
    /// smoke of every plane count, empty blocks, NaN, negative densities and obstacles, column
    /// runs of several lengths (a partial block and the short scalar loop included), both table
    /// sizes.
    #[test]
    fn every_vector_unit_steps_the_same_bits() {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            assert!(matches!(pulp::Arch::new(), pulp::Arch::V3(_)));
        }
        let mut next = xorshift(0x0005_DEEC_E66D_u64);
        for (alpha, density_scale) in [(0.5, 1.0), (0.005, 1.0), (0.3, 0.37), (0.002, 2.0)] {
            let readings = ReportReadings {
                alpha,
                density_scale,
                ..ReportReadings::default()
            };
            let optics = CubeOptics::new(&readings);
            let kernel = FloorKernel::new(&optics).expect("the fast kernel applies");
            for n in [7usize, 31, 32, 129, 1000, 1024] {
                let planes: Vec<Vec<f32>> = (0..16)
                    .map(|p| {
                        (0..n)
                            .map(|c| match next() % 64 {
                                0 if p > 3 => f32::INFINITY,
                                1 => f32::NAN,
                                2 => -1.0,
                                3..=20 => 0.0,
                                _ if (c / 128) % 3 == 2 => 0.0,
                                h => (h % 32) as f32 * 0.65,
                            })
                            .collect()
                    })
                    .collect();
                let plane_refs: Vec<&[f32]> = planes.iter().map(Vec::as_slice).collect();
                let run = |arch: pulp::Arch| {
                    let (mut reflected, mut transmitted) = (vec![0.0; n], vec![1.0; n]);
                    let returned = vec![1.0; n];
                    let mut hits = vec![NO_HIT; n];
                    for depth0 in [0u32, 16] {
                        let columns = ColumnRun {
                            reflected: &mut reflected,
                            transmitted: &mut transmitted,
                            returned: &returned,
                            hits: &mut hits,
                        };
                        kernel.step_planes_on(arch, depth0, &plane_refs, 0, columns);
                    }
                    let bits: Vec<u64> = reflected
                        .iter()
                        .chain(&transmitted)
                        .chain(hits.iter().flat_map(|h| [&h.transmitted, &h.returned]))
                        .map(|x| x.to_bits())
                        .chain(hits.iter().map(|h| h.depth as u64))
                        .collect();
                    bits
                };
                let (fast, scalar) = (run(pulp::Arch::new()), run(pulp::Arch::Scalar));
                assert_eq!(fast, scalar, "α {alpha}, s {density_scale}, {n} columns");
                assert!(fast.iter().take(n).any(|&b| f64::from_bits(b) > 0.0));
            }
        }
    }
}
