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

use crate::source::Dims;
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

    /// Distance at which the ray leaves cube `c` along axis `a`.
    #[inline]
    fn boundary(&self, a: usize, c: usize, o: f64, d: f64, inv: f64) -> f64 {
        let s = self.spacing[a];
        if d > 0.0 {
            ((c + 1) as f64 * s - o) * inv
        } else if d < 0.0 {
            (c as f64 * s - o) * inv
        } else {
            f64::INFINITY
        }
    }
}

/// One ray's walk through the lattice, a crossing at a time ([`Lattice::march`] is a loop over
/// it). Several cursors stepped in turn let the processor overlap their independent chains of
/// boundary distances (the rotated renderer marches a few rays at once this way).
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
            cursor.next[a] = lattice.boundary(a, cursor.cell[a], o[a], d[a], inv[a]);
            if d[a] > 0.0 {
                cursor.step_cell[a] = 1;
                cursor.step_voxel[a] = stride[a];
                cursor.end[a] = n[a];
                cursor.face[a] = 1;
            } else if d[a] < 0.0 {
                cursor.step_cell[a] = usize::MAX;
                cursor.step_voxel[a] = stride[a].wrapping_neg();
            }
        }
        cursor.voxel = cursor.cell[0] + stride[1] * cursor.cell[1] + stride[2] * cursor.cell[2];
        cursor.t = t_enter;
        cursor.t_exit = t_exit;
        cursor.inv = inv;
        cursor.done = false;
        cursor
    }

    /// The next cube the ray crosses (with a length > 0), or `None` once it has left the box.
    #[inline(always)]
    pub fn advance(&mut self) -> Option<Crossing> {
        while !self.done {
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
                    // ((c + 1)·s − o)/d going up, (c·s − o)/d going down, as `boundary` (the signed
                    // conversion is one instruction and exact for any cell index).
                    self.next[a] = (((c + self.face[a]) as i64) as f64 * self.spacing[a]
                        - self.origin[a])
                        * self.inv[a];
                }
            }
            if crossing.length > 0.0 {
                return Some(crossing);
            }
        }
        None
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

    fn cube(n: usize) -> Lattice {
        Lattice {
            dims: Dims::new(n, n, n).unwrap(),
            spacing: DVec3::ONE,
        }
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
