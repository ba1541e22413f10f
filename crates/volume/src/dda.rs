//! 3-D DDA: the cubes a ray crosses, in order, with the length of the ray inside each
//! (Amanatides & Woo 1987; report Ch. 5.2 method (a), "march the ray through the original
//! lattice").
//!
//! The ray o + t·d (physical coordinates, d a unit vector, t a distance) is clipped to the box
//! [0, nx·sx] × [0, ny·sy] × [0, nz·sz] (slab test); from the entry point the current cube steps
//! to the neighbour across whichever face the ray leaves first. Each boundary distance is
//! recomputed from the cube index, ((c + 1)·s − o)/d or (c·s − o)/d, instead of summing
//! increments, so along an axis from an integer origin every entry distance is an exact
//! integer and every length exactly one cube (the rotation-0 render equals the axis-aligned one
//! bit for bit). A ray that only touches an edge or corner (zero length inside) visits nothing
//! there.

use formats::source::Dims;
use glam::DVec3;

/// One cube crossed by a ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Voxel index i + nx·(j + ny·k).
    pub voxel: usize,
    /// The cube's (i, j, k).
    pub cell: [usize; 3],
    /// Distance along the ray where it enters the cube.
    pub entry: f64,
    /// Length of the ray inside the cube (> 0).
    pub length: f64,
}

/// The lattice a ray marches through.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice {
    /// Cubes per axis.
    pub dims: Dims,
    /// Cube edge lengths.
    pub spacing: DVec3,
}

impl Lattice {
    /// Visit the cubes the ray `origin + t·dir` crosses for t ≥ `t_min`, front to back, until
    /// `visit` returns false or the ray leaves the box. `dir` need not be unit length: lengths
    /// and distances are then in units of |dir|.
    #[inline]
    pub fn march(
        &self,
        origin: DVec3,
        dir: DVec3,
        t_min: f64,
        mut visit: impl FnMut(Crossing) -> bool,
    ) {
        let mut cursor = RayCursor::new(self, origin, dir, t_min);
        while let Some(x) = cursor.advance() {
            if !visit(x) {
                return;
            }
        }
    }
}

/// The distance along the ray at which it leaves cube `c` across its face `c + face` (face 1
/// going up, 0 going down) of an axis with cube edge `spacing`, ray origin `origin` and
/// 1/direction `inv`: ((c + face)·s − o)/d. Every boundary of [`RayCursor`] comes from this one
/// formula, so stepping, jumping and batching land on the same bits (the signed conversion is
/// one instruction and exact for any cell index).
#[inline(always)]
fn boundary_distance(c: usize, face: usize, spacing: f64, origin: f64, inv: f64) -> f64 {
    ((c.wrapping_add(face) as i64) as f64 * spacing - origin) * inv
}

/// Crossings per [`RayCursor::fill`].
pub const CROSSING_BATCH: usize = 32;

/// A batch of crossings in columns ([`RayCursor::fill`]): the first `len` entries are valid.
#[derive(Debug, Clone)]
pub struct CrossingBatch {
    /// Valid entries.
    pub len: usize,
    /// Voxel index of each crossing ([`Crossing::voxel`]).
    pub voxel: [usize; CROSSING_BATCH],
    /// The caller's key of each crossing's cell (e.g. its brick).
    pub key: [u64; CROSSING_BATCH],
    /// Entry distance ([`Crossing::entry`]).
    pub entry: [f64; CROSSING_BATCH],
    /// Length inside the cube ([`Crossing::length`]).
    pub length: [f64; CROSSING_BATCH],
}

impl Default for CrossingBatch {
    fn default() -> Self {
        Self {
            len: 0,
            voxel: [0; CROSSING_BATCH],
            key: [0; CROSSING_BATCH],
            entry: [0.0; CROSSING_BATCH],
            length: [0.0; CROSSING_BATCH],
        }
    }
}

/// One ray's walk through the lattice, a crossing at a time ([`Self::advance`];
/// [`Lattice::march`] is a loop over it) or a batch at a time ([`Self::fill`], what the rotated
/// renderer uses; stepping several cursors in turn was measured no faster).
#[derive(Debug, Clone)]
pub struct RayCursor {
    cell: [usize; 3],
    next: [f64; 3],
    voxel: usize,
    t: f64,
    t_exit: f64,
    done: bool,
    // Per axis, fixed for the ray so stepping has no branch on the direction: the cell and
    // voxel steps (wrapping: −1 is usize::MAX), the cell index past the last one the ray can
    // reach (n or usize::MAX = −1), the offset of the leaving face (c + 1 or c), spacing,
    // origin and 1/d.
    step_cell: [usize; 3],
    step_voxel: [usize; 3],
    end: [usize; 3],
    face: [usize; 3],
    spacing: [f64; 3],
    origin: [f64; 3],
    inv: [f64; 3],
}

impl RayCursor {
    /// The walk of the ray `origin + t·dir`, t ≥ `t_min`, through `lattice` (empty if the ray
    /// misses the box).
    pub fn new(lattice: &Lattice, origin: DVec3, dir: DVec3, t_min: f64) -> Self {
        let n = [lattice.dims.nx, lattice.dims.ny, lattice.dims.nz];
        let s = lattice.spacing.to_array();
        let o = origin.to_array();
        let d = dir.to_array();
        let mut cursor = Self {
            cell: [0; 3],
            next: [f64::INFINITY; 3],
            voxel: 0,
            t: t_min,
            t_exit: f64::INFINITY,
            done: true,
            step_cell: [0; 3],
            step_voxel: [0; 3],
            end: [usize::MAX; 3],
            face: [0; 3],
            spacing: s,
            origin: o,
            inv: [0.0; 3],
        };
        let mut t_enter = t_min;
        let mut t_exit = f64::INFINITY;
        let mut inv = [0.0f64; 3];
        for a in 0..3 {
            let size = n[a] as f64 * s[a];
            if d[a] == 0.0 {
                if o[a] < 0.0 || o[a] > size {
                    return cursor;
                }
                inv[a] = f64::INFINITY;
            } else {
                inv[a] = 1.0 / d[a];
                let t1 = (0.0 - o[a]) * inv[a];
                let t2 = (size - o[a]) * inv[a];
                t_enter = t_enter.max(t1.min(t2));
                t_exit = t_exit.min(t1.max(t2));
            }
        }
        if t_enter.partial_cmp(&t_exit) != Some(std::cmp::Ordering::Less) {
            return cursor;
        }
        let stride = [1, n[0], n[0] * n[1]];
        for a in 0..3 {
            let x = (o[a] + t_enter * d[a]) / s[a];
            let c = if d[a] < 0.0 {
                x.ceil() - 1.0
            } else {
                x.floor()
            };
            cursor.cell[a] = c.clamp(0.0, (n[a] - 1) as f64) as usize;
            if d[a] > 0.0 {
                cursor.step_cell[a] = 1;
                cursor.step_voxel[a] = stride[a];
                cursor.end[a] = n[a];
                cursor.face[a] = 1;
            } else if d[a] < 0.0 {
                cursor.step_cell[a] = usize::MAX;
                cursor.step_voxel[a] = stride[a].wrapping_neg();
            }
            // An axis the ray runs along (d = 0) is never crossed: its next boundary stays ∞.
            if d[a] != 0.0 {
                cursor.next[a] =
                    boundary_distance(cursor.cell[a], cursor.face[a], s[a], o[a], inv[a]);
            }
        }
        cursor.voxel = cursor.cell[0] + stride[1] * cursor.cell[1] + stride[2] * cursor.cell[2];
        cursor.t = t_enter;
        cursor.t_exit = t_exit;
        cursor.inv = inv;
        cursor.done = false;
        cursor
    }

    /// Move the cursor, without visiting the cubes in between, to the state it reaches when it
    /// first enters plane `k` across a face between planes (from plane k − 1 when the ray
    /// moves toward +z, from k + 1 toward −z): bit for bit the state that [`Self::advance`]
    /// reaches crossing by crossing. The distance of that face comes from the same formula as
    /// in `advance`; at equal distances the DDA steps x before y before z, so at that moment
    /// every x and y boundary not beyond the face has been crossed and none beyond it: a
    /// binary search over the monotone boundary distances finds those cells.
    ///
    /// Returns false, leaving the cursor unchanged, when the ray runs parallel to the planes,
    /// is already at or past plane k, or leaves the box first. `lattice` must be the cursor's.
    pub fn skip_to_plane(&mut self, lattice: &Lattice, k: usize) -> bool {
        if self.done || k >= lattice.dims.nz {
            return false;
        }
        let z = self.cell[2];
        let before = match self.step_cell[2] {
            1 if z < k => k - 1,
            usize::MAX if z > k => k + 1,
            _ => return false,
        };
        let t_face = self.boundary(2, before);
        // Not before the exit (a NaN distance is no entry either).
        if t_face.partial_cmp(&self.t_exit) != Some(std::cmp::Ordering::Less) {
            return false;
        }
        let mut cell = self.cell;
        let mut next = self.next;
        for a in 0..2 {
            let step = self.step_cell[a];
            if step == 0 {
                continue;
            }
            let current = cell[a];
            // Cells ahead in the ray's direction, the current one included; the last one's
            // leaving face is at or beyond t_exit > t_face.
            let ahead = if step == 1 {
                self.end[a] - current
            } else {
                current + 1
            };
            let cell_at = |m: usize| current.wrapping_add(step.wrapping_mul(m));
            // The first m with a leaving face beyond t_face (boundaries do not decrease).
            let (mut low, mut high) = (0usize, ahead - 1);
            while low < high {
                let mid = low + (high - low) / 2;
                if self.boundary(a, cell_at(mid)) > t_face {
                    high = mid;
                } else {
                    low = mid + 1;
                }
            }
            cell[a] = cell_at(low);
            next[a] = self.boundary(a, cell[a]);
        }
        cell[2] = k;
        next[2] = self.boundary(2, k);
        let (nx, ny) = (lattice.dims.nx, lattice.dims.ny);
        self.voxel = cell[0] + nx * (cell[1] + ny * cell[2]);
        self.cell = cell;
        self.next = next;
        self.t = t_face;
        true
    }

    /// [`boundary_distance`] of cell `c` along axis `a` of this ray.
    #[inline(always)]
    fn boundary(&self, a: usize, c: usize) -> f64 {
        boundary_distance(
            c,
            self.face[a],
            self.spacing[a],
            self.origin[a],
            self.inv[a],
        )
    }

    /// True once the walk has left the box (or stopped at the last cube of an axis).
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The next crossings of the walk (lengths > 0), up to [`CROSSING_BATCH`] of them, into
    /// `batch`, each with `key(cell)` (e.g. its brick) beside it and its voxel passed to
    /// `touch` as soon as it is known (e.g. a prefetch): the crossings
    /// [`Self::advance`] gives one by one, bit for bit, and the cursor left where they leave
    /// it. Returns how many; fewer than a full batch only when the walk has ended.
    ///
    /// Why a batch: stepping a crossing at a time interleaves the step's chain of comparisons
    /// with whatever the caller does per crossing (a density load that may miss the cache, an
    /// exponential), and the processor's window holds only a few crossings of that work. Here
    /// the walk's state lives in locals (registers) for the whole batch; each axis keeps, beside
    /// its next boundary, the one after it (from the same formula, so the same bits), so a step
    /// only selects and the formula for the axis just stepped runs off the comparison chain;
    /// only that one axis's boundary is computed per step (three per step, vectorised by the
    /// compiler into shuffles, measured slower); and a zero-length crossing (a tie) is written
    /// and then overwritten instead of branched over. Measured on the 256³ view of the `rotated`
    /// bench: 7.4 ns per crossing against 17.7 for `advance` (one core, walk alone). The caller
    /// then loads all densities, evaluates all exponentials and runs its recurrence.
    #[inline(always)]
    pub fn fill(
        &mut self,
        batch: &mut CrossingBatch,
        key: impl Fn([usize; 3]) -> u64,
        touch: impl Fn(usize),
    ) -> usize {
        let mut m = 0;
        if self.done {
            batch.len = 0;
            return 0;
        }
        let [mut c0, mut c1, mut c2] = self.cell;
        let [mut n0, mut n1, mut n2] = self.next;
        let (step_cell, step_voxel, end) = (self.step_cell, self.step_voxel, self.end);
        let (face, spacing, origin, inv) = (self.face, self.spacing, self.origin, self.inv);
        let boundary =
            |a: usize, c: usize| boundary_distance(c, face[a], spacing[a], origin[a], inv[a]);
        // The leaving distance of the cube after the current one along each axis (for an axis
        // with d = 0 a value never used: its next stays ∞ and it is never chosen).
        let [mut f0, mut f1, mut f2] =
            [0, 1, 2].map(|a| boundary(a, self.cell[a].wrapping_add(step_cell[a])));
        let mut voxel = self.voxel;
        let mut t = self.t;
        let t_exit = self.t_exit;
        let mut done = false;
        while m < CROSSING_BATCH {
            // The axis whose face comes first (ties: the lower axis), without branches.
            let low = n1 < n0;
            let nearer = if low { n1 } else { n0 };
            let high = n2 < nearer;
            let nearest = if high { n2 } else { nearer };
            let t_next = nearest.min(t_exit);
            let length = t_next - t;
            batch.voxel[m] = voxel;
            touch(voxel);
            batch.key[m] = key([c0, c1, c2]);
            batch.entry[m] = t;
            batch.length[m] = length;
            m += (length > 0.0) as usize;
            if nearest >= t_exit {
                done = true;
                break;
            }
            t = t_next;
            let a = if high { 2 } else { low as usize };
            let (p0, p1, p2) = (a == 0, a == 1, a == 2);
            let c = if high {
                c2
            } else if low {
                c1
            } else {
                c0
            };
            let c = c.wrapping_add(step_cell[a]);
            c0 = if p0 { c } else { c0 };
            c1 = if p1 { c } else { c1 };
            c2 = if p2 { c } else { c2 };
            let ended = c == end[a];
            n0 = if p0 { f0 } else { n0 };
            n1 = if p1 { f1 } else { n1 };
            n2 = if p2 { f2 } else { n2 };
            let after = boundary(a, c.wrapping_add(step_cell[a]));
            f0 = if p0 { after } else { f0 };
            f1 = if p1 { after } else { f1 };
            f2 = if p2 { after } else { f2 };
            if ended {
                done = true;
                break;
            }
            voxel = voxel.wrapping_add(step_voxel[a]);
        }
        self.cell = [c0, c1, c2];
        self.next = [n0, n1, n2];
        self.voxel = voxel;
        self.t = t;
        self.done = done;
        batch.len = m;
        m
    }

    /// The next cube the ray crosses (with a length > 0), or `None` once it has left the box.
    #[inline(always)]
    pub fn advance(&mut self) -> Option<Crossing> {
        while !self.done {
            let crossing = self.step();
            if crossing.length > 0.0 {
                return Some(crossing);
            }
        }
        None
    }

    /// One step of the DDA: the crossing of the current cube (its length may be 0 at a tie)
    /// and the move across its nearest face (or the end of the walk).
    #[inline(always)]
    fn step(&mut self) -> Crossing {
        let next = self.next;
        // The axis whose face comes first (ties: the lower axis), without branches.
        let low = (next[1] < next[0]) as usize;
        let a = if next[2] < next[low] { 2 } else { low };
        let t_next = next[a].min(self.t_exit);
        let crossing = Crossing {
            voxel: self.voxel,
            cell: self.cell,
            entry: self.t,
            length: t_next - self.t,
        };
        if next[a] >= self.t_exit {
            self.done = true;
        } else {
            self.t = t_next;
            // An axis with d = 0 has next = ∞ and is never chosen (some d ≠ 0 is finite).
            let c = self.cell[a].wrapping_add(self.step_cell[a]);
            self.cell[a] = c;
            if c == self.end[a] {
                self.done = true;
            } else {
                self.voxel = self.voxel.wrapping_add(self.step_voxel[a]);
                self.next[a] = self.boundary(a, c);
            }
        }
        crossing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crossings(l: &Lattice, o: DVec3, d: DVec3) -> Vec<Crossing> {
        let mut v = Vec::new();
        l.march(o, d, f64::NEG_INFINITY, |c| {
            v.push(c);
            true
        });
        v
    }

    /// Uniform numbers in [0, 1) from a xorshift generator (deterministic test inputs).
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Unit spacing every third case, else a random anisotropic one.
    fn test_spacing(case: usize, rand: &mut impl FnMut() -> f64) -> DVec3 {
        if case.is_multiple_of(3) {
            DVec3::ONE
        } else {
            DVec3::new(0.5 + rand(), 0.5 + rand(), 0.25 + rand())
        }
    }

    fn cube(n: usize) -> Lattice {
        Lattice {
            dims: Dims::new(n, n, n).unwrap(),
            spacing: DVec3::ONE,
        }
    }

    /// `skip_to_plane` lands in exactly the state that crossing by crossing reaches, for random
    /// rays (origins on lattice points and planes included, so distances tie), directions with
    /// zero components, anisotropic spacings and every target plane; and from there both
    /// cursors give the same crossings.
    #[test]
    fn skipping_to_a_plane_equals_advancing_crossing_by_crossing() {
        let mut rand = uniform(0x2545_F491_4F6C_DD1D);
        let mut skipped = 0;
        for case in 0..8000 {
            let dims = Dims::new(
                1 + (rand() * 9.0) as usize,
                1 + (rand() * 9.0) as usize,
                2 + (rand() * 30.0) as usize,
            )
            .unwrap();
            let spacing = test_spacing(case, &mut rand);
            let lattice = Lattice { dims, spacing };
            let pick = |r: f64, extent: f64, snap: bool| {
                let v = -1.0 + (extent + 2.0) * r;
                if snap { v.round() } else { v }
            };
            let snap = case % 2 == 0;
            let origin = DVec3::new(
                pick(rand(), dims.nx as f64 * spacing.x, snap),
                pick(rand(), dims.ny as f64 * spacing.y, snap),
                -3.0 + 2.0 * rand(),
            );
            let component = |r: f64, zero: bool| if zero { 0.0 } else { 2.0 * r - 1.0 };
            let mut dir = DVec3::new(
                component(rand(), case % 5 == 1),
                component(rand(), case % 7 == 2),
                0.2 + rand(),
            );
            if case % 4 == 3 {
                dir = DVec3::new(1.0, 1.0, 1.0);
            }
            let (origin, dir) = if case % 2 == 1 {
                // toward −z from beyond the far side
                let far = dims.nz as f64 * spacing.z;
                (DVec3::new(origin.x, origin.y, far + 3.0 - origin.z), -dir)
            } else {
                (origin, dir)
            };
            let start = RayCursor::new(&lattice, origin, dir, f64::NEG_INFINITY);
            for k in 0..dims.nz {
                let mut jumped = start.clone();
                let ok = jumped.skip_to_plane(&lattice, k);
                // Reference: advance until the cursor's cell enters plane k from a neighbour.
                let mut walked = start.clone();
                let mut entered = false;
                if walked.cell[2] != k {
                    while !walked.done {
                        walked.step();
                        if walked.cell[2] == k && !walked.done {
                            entered = true;
                            break;
                        }
                    }
                }
                if !ok {
                    assert_eq!(
                        jumped.cell, start.cell,
                        "case {case} k {k}: a refused skip leaves the cursor"
                    );
                    assert!(
                        !entered,
                        "case {case} k {k}: refused a skip to a plane the ray enters"
                    );
                    continue;
                }
                assert!(
                    entered,
                    "case {case} k {k}: skipped to a plane the ray never enters"
                );
                skipped += 1;
                assert_eq!(jumped.cell, walked.cell, "case {case} k {k}");
                assert_eq!(jumped.voxel, walked.voxel, "case {case} k {k}");
                assert_eq!(jumped.t.to_bits(), walked.t.to_bits(), "case {case} k {k}");
                for a in 0..3 {
                    assert_eq!(
                        jumped.next[a].to_bits(),
                        walked.next[a].to_bits(),
                        "case {case} k {k} axis {a}"
                    );
                }
                assert_eq!(jumped.done, walked.done);
                loop {
                    let (a, b) = (jumped.advance(), walked.advance());
                    assert_eq!(a, b, "case {case} k {k}: crossings after the skip");
                    if a.is_none() {
                        break;
                    }
                }
            }
        }
        assert!(skipped > 5_000, "only {skipped} skips exercised");
    }

    /// `fill` gives, batch after batch, exactly the crossings `advance` gives one by one (bits
    /// of every distance, voxels, cells through the key), for random rays through random
    /// lattices: origins on lattice points and planes (distances tie, zero-length crossings),
    /// directions with zero components and along an axis, anisotropic spacings, both ways
    /// along every axis; also after a `skip_to_plane` and when `advance` and `fill` alternate.
    #[test]
    fn filling_batches_equals_advancing_crossing_by_crossing() {
        let mut rand = uniform(0x9E37_79B9_7F4A_7C15);
        let key = |c: [usize; 3]| (c[0] as u64) | (c[1] as u64) << 21 | (c[2] as u64) << 42;
        let mut total = 0usize;
        let mut ties = 0usize;
        for case in 0..6000 {
            let dims = Dims::new(
                1 + (rand() * 40.0) as usize,
                1 + (rand() * 40.0) as usize,
                1 + (rand() * 40.0) as usize,
            )
            .unwrap();
            let spacing = test_spacing(case, &mut rand);
            let lattice = Lattice { dims, spacing };
            let size = DVec3::new(
                dims.nx as f64 * spacing.x,
                dims.ny as f64 * spacing.y,
                dims.nz as f64 * spacing.z,
            );
            let snap = case % 2 == 0;
            let pick = |r: f64, extent: f64| {
                let v = -2.0 + (extent + 4.0) * r;
                if snap { v.round() } else { v }
            };
            let origin = DVec3::new(
                pick(rand(), size.x),
                pick(rand(), size.y),
                pick(rand(), size.z),
            );
            let component = |r: f64, zero: bool| if zero { 0.0 } else { 2.0 * r - 1.0 };
            let mut dir = DVec3::new(
                component(rand(), case % 5 == 1),
                component(rand(), case % 7 == 2),
                component(rand(), case % 11 == 3),
            );
            match case % 13 {
                4 => dir = DVec3::new(1.0, -1.0, 1.0),
                5 => dir = DVec3::new(0.0, 0.0, -1.0),
                6 => dir = DVec3::new(0.0, 1.0, 0.0),
                _ => {}
            }
            if dir == DVec3::ZERO {
                dir = DVec3::X;
            }
            let start = RayCursor::new(&lattice, origin, dir, f64::NEG_INFINITY);
            let mut reference = Vec::new();
            let mut walked = start.clone();
            while let Some(x) = walked.advance() {
                reference.push(x);
            }
            // Whole walk in batches.
            let mut batched = Vec::new();
            let mut filled = start.clone();
            let mut batch = CrossingBatch::default();
            loop {
                let n = filled.fill(&mut batch, key, |_| ());
                assert_eq!(n, batch.len);
                for i in 0..n {
                    batched.push((
                        batch.voxel[i],
                        batch.key[i],
                        batch.entry[i],
                        batch.length[i],
                    ));
                }
                if n < CROSSING_BATCH {
                    assert!(filled.is_done(), "case {case}: a short batch ends the walk");
                    break;
                }
            }
            assert!(filled.is_done() && filled.advance().is_none());
            assert_eq!(batched.len(), reference.len(), "case {case}");
            for (i, (b, r)) in batched.iter().zip(&reference).enumerate() {
                assert_eq!(b.0, r.voxel, "case {case} crossing {i}");
                assert_eq!(b.1, key(r.cell), "case {case} crossing {i}");
                assert_eq!(b.2.to_bits(), r.entry.to_bits(), "case {case} crossing {i}");
                assert_eq!(
                    b.3.to_bits(),
                    r.length.to_bits(),
                    "case {case} crossing {i}"
                );
            }
            total += reference.len();
            ties += usize::from(snap);
            // Alternating: a few single steps, then a batch, and so on.
            let mut mixed = start.clone();
            let mut got = Vec::new();
            'mixed: loop {
                for _ in 0..(case % 3) {
                    match mixed.advance() {
                        Some(x) => got.push((x.voxel, x.entry.to_bits(), x.length.to_bits())),
                        None => break 'mixed,
                    }
                }
                let n = mixed.fill(&mut batch, key, |_| ());
                for i in 0..n {
                    got.push((
                        batch.voxel[i],
                        batch.entry[i].to_bits(),
                        batch.length[i].to_bits(),
                    ));
                }
                if mixed.is_done() {
                    break;
                }
            }
            let want: Vec<_> = reference
                .iter()
                .map(|x| (x.voxel, x.entry.to_bits(), x.length.to_bits()))
                .collect();
            assert_eq!(got, want, "case {case}: advance and fill alternating");
            // After a jump to a plane.
            let k = (rand() * dims.nz as f64) as usize;
            let mut jumped = start.clone();
            if jumped.skip_to_plane(&lattice, k) {
                let mut stepped = jumped.clone();
                let mut want = Vec::new();
                while let Some(x) = stepped.advance() {
                    want.push((x.voxel, x.entry.to_bits(), x.length.to_bits()));
                }
                let mut got = Vec::new();
                while jumped.fill(&mut batch, key, |_| ()) > 0 {
                    for i in 0..batch.len {
                        got.push((
                            batch.voxel[i],
                            batch.entry[i].to_bits(),
                            batch.length[i].to_bits(),
                        ));
                    }
                }
                assert_eq!(got, want, "case {case}: after skip_to_plane({k})");
            }
        }
        assert!(total > 50_000, "only {total} crossings compared");
        assert!(ties > 2_000);
    }

    /// Sum of the lengths against the chord: each length is a difference of two boundary
    /// distances computed to a few ulps.
    const CHORD_TOLERANCE: f64 = 1e-12;

    #[test]
    fn axis_ray_is_integer_exact() {
        let c = crossings(&cube(5), DVec3::new(1.5, 2.5, 0.0), DVec3::Z);
        assert_eq!(c.len(), 5);
        for (k, x) in c.iter().enumerate() {
            assert_eq!(x.voxel, 1 + 5 * 2 + 25 * k);
            assert_eq!(x.entry, k as f64);
            assert_eq!(x.length, 1.0);
        }
        let back = crossings(&cube(5), DVec3::new(1.5, 2.5, 5.0), -DVec3::Z);
        assert_eq!(back[0].voxel, 1 + 5 * 2 + 25 * 4);
        assert_eq!(back[4].length, 1.0);
    }

    #[test]
    fn diagonal_lengths_sum_to_the_chord_and_cubes_are_neighbours() {
        let l = Lattice {
            dims: Dims::new(7, 5, 3).unwrap(),
            spacing: DVec3::new(1.0, 0.5, 2.0),
        };
        let d = DVec3::new(0.6, 0.3, 0.9).normalize();
        let o = DVec3::new(0.2, 0.1, 0.05) - d * 10.0;
        let c = crossings(&l, o, d);
        assert!(c.len() > 3);
        let total: f64 = c.iter().map(|x| x.length).sum();
        let chord = c.last().map(|x| x.entry + x.length).unwrap() - c[0].entry;
        assert!((total - chord).abs() < CHORD_TOLERANCE);
        for w in c.windows(2) {
            assert!((w[0].entry + w[0].length - w[1].entry).abs() < CHORD_TOLERANCE);
            assert_ne!(w[0].voxel, w[1].voxel);
        }
        // every crossing's midpoint lies inside its cube
        for x in &c {
            let p = o + d * (x.entry + 0.5 * x.length);
            let (i, j, k) = (x.voxel % 7, x.voxel / 7 % 5, x.voxel / 35);
            assert!(p.x >= i as f64 - 1e-9 && p.x <= (i + 1) as f64 + 1e-9);
            assert!(p.y >= j as f64 * 0.5 - 1e-9 && p.y <= (j + 1) as f64 * 0.5 + 1e-9);
            assert!(p.z >= k as f64 * 2.0 - 1e-9 && p.z <= (k + 1) as f64 * 2.0 + 1e-9);
        }
    }

    #[test]
    fn misses_and_stops() {
        assert!(crossings(&cube(3), DVec3::new(5.0, 1.0, 1.0), DVec3::Z).is_empty());
        let mut n = 0;
        cube(4).march(DVec3::new(0.5, 0.5, -1.0), DVec3::Z, 0.0, |_| {
            n += 1;
            n < 2
        });
        assert_eq!(n, 2);
    }
}
