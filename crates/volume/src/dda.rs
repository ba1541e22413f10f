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
        let n = [self.dims.nx, self.dims.ny, self.dims.nz];
        let s = self.spacing.to_array();
        let o = origin.to_array();
        let d = dir.to_array();
        let mut t_enter = t_min;
        let mut t_exit = f64::INFINITY;
        let mut inv = [0.0f64; 3];
        for a in 0..3 {
            let size = n[a] as f64 * s[a];
            if d[a] == 0.0 {
                if o[a] < 0.0 || o[a] > size {
                    return;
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
            return;
        }
        let mut cell = [0usize; 3];
        let mut next = [f64::INFINITY; 3];
        for a in 0..3 {
            let x = (o[a] + t_enter * d[a]) / s[a];
            let c = if d[a] < 0.0 {
                x.ceil() - 1.0
            } else {
                x.floor()
            };
            cell[a] = c.clamp(0.0, (n[a] - 1) as f64) as usize;
            next[a] = self.boundary(a, cell[a], o[a], d[a], inv[a]);
        }
        let stride = [1, n[0], n[0] * n[1]];
        let mut voxel = cell[0] + stride[1] * cell[1] + stride[2] * cell[2];
        let mut t = t_enter;
        loop {
            let a = if next[0] <= next[1] {
                if next[0] <= next[2] { 0 } else { 2 }
            } else if next[1] <= next[2] {
                1
            } else {
                2
            };
            let t_next = next[a].min(t_exit);
            let length = t_next - t;
            if length > 0.0
                && !visit(Crossing {
                    voxel,
                    entry: t,
                    length,
                })
            {
                return;
            }
            if next[a] >= t_exit {
                return;
            }
            t = t_next;
            if d[a] > 0.0 {
                if cell[a] + 1 >= n[a] {
                    return;
                }
                cell[a] += 1;
                voxel += stride[a];
            } else {
                if cell[a] == 0 {
                    return;
                }
                cell[a] -= 1;
                voxel -= stride[a];
            }
            next[a] = self.boundary(a, cell[a], o[a], d[a], inv[a]);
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
