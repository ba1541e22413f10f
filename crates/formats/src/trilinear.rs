//! Trilinear resampling of a lattice onto another lattice, streamed (issue 24: `--resample`
//! for every volume input, `--upsample K`).
//!
//! The two lattices span the same box, node on node at the corners: output node
//! (i′, j′, k′) of N′ nodes per axis sits at source coordinate x = i′·(N − 1)/(N′ − 1) (the
//! middle, x = (N − 1)/2, when N′ = 1). Its density is the trilinear blend of the 8 source
//! nodes around x; a linear field therefore comes out exact up to the rounding of one f64
//! blend to f32, and [`upsampled_dims`] = K·(N − 1) + 1 keeps every source node.
//!
//! Obstacles: an output node is solid (+∞) when its **nearest** source node is solid, so solid
//! bodies keep their shape; otherwise the blend runs over the non-solid corners only, their
//! weights renormalised (so a solid corner never leaks +∞ or a made-up density into the smoke).
//!
//! [`Trilinear::outside_empty`] treats a density of 0 the same way: the points of a resampled
//! curvilinear grid that lie outside it are 0 ("no data"), so blending them in would draw a
//! shell of made-up low densities round the grid (and pull `--window auto`'s low percentile
//! toward 0). There the blend runs over the corners that are neither solid nor 0, and an output
//! node is 0 where their weights sum to less than ½ (so the edge of the data follows the
//! trilinear 50 % level of "has data", not the blocks of the nearest node).
//!
//! Memory: two source planes and one output plane; the rows of an output plane are blended
//! in parallel. Output plane k′ reads source planes
//! ⌊z⌋ and ⌊z⌋ + 1 once each when the planes are asked for in order (either direction); the
//! planes are cached, so each source plane is read about once per pass.

use crate::error::FormatError;
use crate::source::{Dims, PlaneSource};
use rayon::prelude::*;

/// The dims of upsampling `dims` K× per axis node on node: K·(N − 1) + 1 (an axis of one node
/// stays one node).
pub fn upsampled_dims(dims: Dims, factor: usize) -> Result<Dims, FormatError> {
    let up = |n: usize| if n <= 1 { 1 } else { factor * (n - 1) + 1 };
    Dims::new(up(dims.nx), up(dims.ny), up(dims.nz))
}

/// One axis' sampling: for every output index, the lower source index and the weight of the
/// upper one.
fn axis_map(source: usize, output: usize) -> Vec<(usize, f64)> {
    (0..output)
        .map(|o| {
            let x = if output == 1 {
                (source - 1) as f64 / 2.0
            } else {
                o as f64 * (source - 1) as f64 / (output - 1) as f64
            };
            let lower = (x.floor() as usize).min(source.saturating_sub(2));
            (lower, x - lower as f64)
        })
        .collect()
}

/// A plane source resampled trilinearly onto `dims` (module docs).
pub struct Trilinear<S> {
    inner: S,
    source: Dims,
    dims: Dims,
    x: Vec<(usize, f64)>,
    y: Vec<(usize, f64)>,
    z: Vec<(usize, f64)>,
    /// The two cached source planes and their indices.
    cache: [(Option<usize>, Vec<f32>); 2],
    /// 0 is "no data", kept out of the blend ([`Self::outside_empty`]).
    zero_is_empty: bool,
}

impl<S: PlaneSource> Trilinear<S> {
    /// `inner` resampled onto `dims`.
    pub fn new(inner: S, dims: Dims) -> Self {
        let source = inner.dims();
        let plane = source.plane_len();
        Self {
            x: axis_map(source.nx, dims.nx),
            y: axis_map(source.ny, dims.ny),
            z: axis_map(source.nz, dims.nz),
            inner,
            source,
            dims,
            cache: [(None, vec![0.0; plane]), (None, vec![0.0; plane])],
            zero_is_empty: false,
        }
    }

    /// `inner` resampled onto `dims` with 0 as "no data" (module docs): for the lattice of a
    /// resampled curvilinear grid, whose outside points are 0.
    pub fn outside_empty(inner: S, dims: Dims) -> Self {
        Self {
            zero_is_empty: true,
            ..Self::new(inner, dims)
        }
    }

    /// Make source planes `k` and `k + 1` (clamped) the cached two, reading only what is new.
    fn load(&mut self, k: usize) -> Result<(), FormatError> {
        let k1 = (k + 1).min(self.source.nz - 1);
        for want in [k, k1] {
            if self.cache.iter().any(|(c, _)| *c == Some(want)) {
                continue;
            }
            // evict the slot that holds neither k nor k1
            let slot = if self.cache[0].0 != Some(k) && self.cache[0].0 != Some(k1) {
                0
            } else {
                1
            };
            let (tag, buf) = &mut self.cache[slot];
            self.inner.read_plane(want, buf)?;
            *tag = Some(want);
        }
        Ok(())
    }

    fn plane(&self, k: usize) -> &[f32] {
        let slot = usize::from(self.cache[0].0 != Some(k));
        &self.cache[slot].1
    }
}

impl<S: PlaneSource> PlaneSource for Trilinear<S> {
    fn dims(&self) -> Dims {
        self.dims
    }

    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        let (k0, wz) = self.z[k];
        self.load(k0)?;
        let k1 = (k0 + 1).min(self.source.nz - 1);
        let (p0, p1) = (self.plane(k0), self.plane(k1));
        let nx = self.source.nx;
        let (x1max, y1max) = (nx - 1, self.source.ny - 1);
        let (xs, empty) = (&self.x, self.zero_is_empty);
        // rows in parallel (each output row is its own blend of the same two source planes)
        out.par_chunks_mut(self.dims.nx)
            .zip(self.y.par_iter())
            .for_each(|(row, &(j0, wy))| {
                let j1 = (j0 + 1).min(y1max);
                for (o, &(i0, wx)) in row.iter_mut().zip(xs) {
                    let i1 = (i0 + 1).min(x1max);
                    let corners = [
                        (p0[j0 * nx + i0], (1.0 - wx) * (1.0 - wy) * (1.0 - wz)),
                        (p0[j0 * nx + i1], wx * (1.0 - wy) * (1.0 - wz)),
                        (p0[j1 * nx + i0], (1.0 - wx) * wy * (1.0 - wz)),
                        (p0[j1 * nx + i1], wx * wy * (1.0 - wz)),
                        (p1[j0 * nx + i0], (1.0 - wx) * (1.0 - wy) * wz),
                        (p1[j0 * nx + i1], wx * (1.0 - wy) * wz),
                        (p1[j1 * nx + i0], (1.0 - wx) * wy * wz),
                        (p1[j1 * nx + i1], wx * wy * wz),
                    ];
                    *o = blend(&corners, wx, wy, wz, empty);
                }
            });
        Ok(())
    }
}

/// One output node from its 8 corners (density, weight) and the fractions toward the upper
/// corners (module docs: obstacles by the nearest corner, the blend over the corners with data,
/// 0 kept out of it when `empty`).
#[inline]
fn blend(corners: &[(f32, f64); 8], wx: f64, wy: f64, wz: f64, empty: bool) -> f32 {
    let nearest = usize::from(wx > 0.5) + 2 * usize::from(wy > 0.5) + 4 * usize::from(wz > 0.5);
    if corners[nearest].0 == f32::INFINITY {
        return f32::INFINITY;
    }
    let (mut sum, mut weight) = (0.0f64, 0.0f64);
    for &(d, w) in corners {
        if d != f32::INFINITY && !(empty && d == 0.0) {
            sum += d as f64 * w;
            weight += w;
        }
    }
    if empty && weight < 0.5 {
        0.0 // mostly outside the data: the edge of the data is the 50 % level
    } else if weight > 0.0 {
        (sum / weight) as f32
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::Volume;

    fn linear(i: f64, j: f64, k: f64) -> f64 {
        0.5 + 0.25 * i + 0.125 * j + 2.0 * k
    }

    fn volume(dims: Dims, f: impl Fn(usize, usize, usize) -> f32) -> Volume {
        let data = (0..dims.len())
            .map(|n| f(n % dims.nx, n / dims.nx % dims.ny, n / dims.plane_len()))
            .collect();
        Volume::new(dims, data).unwrap()
    }

    #[test]
    fn upsampling_a_linear_field_is_exact_in_either_plane_order() {
        let src = Dims::new(5, 4, 3).unwrap();
        let vol = volume(src, |i, j, k| linear(i as f64, j as f64, k as f64) as f32);
        for factor in [1, 2, 4] {
            let dims = upsampled_dims(src, factor).unwrap();
            assert_eq!(
                dims.tuple(),
                (4 * factor + 1, 3 * factor + 1, 2 * factor + 1)
            );
            let mut up = Trilinear::new(vol.clone(), dims);
            let mut plane = vec![0.0; dims.plane_len()];
            let f = factor as f64;
            for k in (0..dims.nz).rev().chain(0..dims.nz) {
                up.read_plane(k, &mut plane).unwrap();
                for (n, &v) in plane.iter().enumerate() {
                    let (i, j) = (n % dims.nx, n / dims.nx);
                    let want = linear(i as f64 / f, j as f64 / f, k as f64 / f) as f32;
                    assert_eq!(v, want, "K={factor} ({i},{j},{k})");
                }
            }
        }
    }

    #[test]
    fn obstacles_follow_the_nearest_node_and_never_leak() {
        let src = Dims::new(4, 4, 4).unwrap();
        let vol = volume(src, |i, _, _| if i >= 2 { f32::INFINITY } else { 3.0 });
        let dims = upsampled_dims(src, 4).unwrap();
        let mut up = Trilinear::new(vol, dims);
        let mut plane = vec![0.0; dims.plane_len()];
        up.read_plane(5, &mut plane).unwrap();
        for (n, &v) in plane.iter().enumerate() {
            let x = (n % dims.nx) as f64 / 4.0;
            if x > 1.5 {
                assert_eq!(v, f32::INFINITY, "x = {x}");
            } else {
                assert_eq!(v, 3.0, "x = {x}");
            }
        }
    }

    #[test]
    fn outside_empty_keeps_zeros_out_of_the_blend() {
        // a field of 5…6 on i < 3, no data (0) beyond
        let src = Dims::new(6, 2, 2).unwrap();
        let vol = volume(
            src,
            |i, _, _| if i < 3 { 5.0 + i as f32 / 2.0 } else { 0.0 },
        );
        let dims = upsampled_dims(src, 4).unwrap();
        let mut plain = Trilinear::new(vol.clone(), dims);
        let mut empty = Trilinear::outside_empty(vol, dims);
        let (mut a, mut b) = (vec![0.0; dims.plane_len()], vec![0.0; dims.plane_len()]);
        plain.read_plane(1, &mut a).unwrap();
        empty.read_plane(1, &mut b).unwrap();
        // the plain blend makes densities between 0 and 5; outside_empty never does
        assert!(a.iter().any(|&d| d > 0.0 && d < 5.0));
        assert!(
            b.iter().all(|&d| d == 0.0 || (5.0..=6.0).contains(&d)),
            "{b:?}"
        );
        // and inside the field both are the same blend
        for x in 0..=8 {
            assert_eq!(a[x], b[x], "x = {x}");
        }
    }

    #[test]
    fn any_size_keeps_the_corners() {
        let src = Dims::new(6, 5, 4).unwrap();
        let vol = volume(src, |i, j, k| (i + 10 * j + 100 * k) as f32);
        let dims = Dims::new(11, 3, 7).unwrap();
        let mut r = Trilinear::new(vol, dims);
        let mut plane = vec![0.0; dims.plane_len()];
        r.read_plane(6, &mut plane).unwrap();
        assert_eq!(plane[0], 300.0);
        assert_eq!(plane[dims.plane_len() - 1], 5.0 + 40.0 + 300.0);
    }
}
