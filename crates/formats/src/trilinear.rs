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
//! **Separable blend.** Where none of a node's 8 corners is solid (or "no data" under
//! [`Trilinear::outside_empty`]), the blend is the plain trilinear one and runs axis by axis:
//! the two source planes around the output plane are blended along z once per source node,
//! every source row of that is blended along x once per output column, and each output node is
//! the blend along y of the two rows around it (two multiply-adds per output node instead of
//! eight corners). All in f64, the result rounded to f32 once, so it is the 8-corner blend up to
//! f64 rounding (a linear field stays exact). Nodes with a solid or empty corner take the
//! 8-corner rule above; a flag per source node and output column finds them.
//!
//! Memory: two source planes, their z blend, its x blend (source rows × output columns, f64)
//! and one output plane; the rows of a large output plane ([`PARALLEL_PLANE_NODES`]) are
//! blended in parallel. Output plane k′
//! reads source planes ⌊z⌋ and ⌊z⌋ + 1 once each when the planes are asked for in order
//! (either direction); the planes are cached, so each source plane is read about once per
//! pass.

use crate::error::FormatError;
use crate::source::{Dims, PlaneSource};
use rayon::prelude::*;

/// The dims of upsampling `dims` K× per axis node on node: K·(N − 1) + 1 (an axis of one node
/// stays one node).
pub fn upsampled_dims(dims: Dims, factor: usize) -> Result<Dims, FormatError> {
    let up = |n: usize| if n <= 1 { 1 } else { factor * (n - 1) + 1 };
    Dims::new(up(dims.nx), up(dims.ny), up(dims.nz))
}

/// Output planes of at least this many nodes have their rows blended in parallel; smaller
/// ones on the calling thread (a plane of 253² nodes takes about 0.1 ms, less than waking the
/// pool on a loaded machine: in the `pictures` bench, parallel rows made `--upsample 4` of 64³
/// 2.6× slower than blending on one thread).
pub const PARALLEL_PLANE_NODES: usize = 1 << 18;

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
    /// The z blend of the cached planes for the output plane being made, per source node.
    along_z: Vec<f64>,
    /// Per source node: solid, or "no data", in either cached plane.
    special: Vec<bool>,
    /// The x blend of `along_z`, `[source row][output column]`.
    along_x: Vec<f64>,
    /// Per source row and output column: a corner of the x pair is special.
    special_x: Vec<bool>,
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
            along_z: Vec::new(),
            special: Vec::new(),
            along_x: Vec::new(),
            special_x: Vec::new(),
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
        let (snx, sny) = (self.source.nx, self.source.ny);
        let (x1max, y1max) = (snx - 1, sny - 1);
        let nx = self.dims.nx;
        let empty = self.zero_is_empty;
        let is_special = |d: f32| d == f32::INFINITY || (empty && d == 0.0);
        // Along z, once per source node (module docs).
        {
            let slot0 = usize::from(self.cache[0].0 != Some(k0));
            let slot1 = usize::from(self.cache[0].0 != Some(k1));
            let (p0, p1) = (&self.cache[slot0].1, &self.cache[slot1].1);
            self.along_z.clear();
            self.special.clear();
            for (&a, &b) in p0.iter().zip(p1) {
                self.along_z.push(a as f64 * (1.0 - wz) + b as f64 * wz);
                self.special.push(is_special(a) || is_special(b));
            }
        }
        // Along x, once per source row and output column.
        self.along_x.clear();
        self.special_x.clear();
        for j in 0..sny {
            let (row, flags) = (
                &self.along_z[j * snx..(j + 1) * snx],
                &self.special[j * snx..(j + 1) * snx],
            );
            for &(i0, wx) in &self.x {
                let i1 = (i0 + 1).min(x1max);
                self.along_x.push(row[i0] * (1.0 - wx) + row[i1] * wx);
                self.special_x.push(flags[i0] || flags[i1]);
            }
        }
        let (p0, p1) = (self.plane(k0), self.plane(k1));
        let (xs, along_x, special_x) = (&self.x, &self.along_x, &self.special_x);
        // Per source row: any special node in the x blend's pairs.
        let row_special: Vec<bool> = special_x
            .chunks(nx.max(1))
            .map(|r| r.contains(&true))
            .collect();
        // Along y: each output row is its own blend of two x-blended rows.
        let blend_row = |(row, &(j0, wy)): (&mut [f32], &(usize, f64))| {
            let j1 = (j0 + 1).min(y1max);
            let (a, b) = (
                &along_x[j0 * nx..(j0 + 1) * nx],
                &along_x[j1 * nx..(j1 + 1) * nx],
            );
            let (fa, fb) = (
                &special_x[j0 * nx..(j0 + 1) * nx],
                &special_x[j1 * nx..(j1 + 1) * nx],
            );
            // The plain blend everywhere (branch-free, so it vectorises), then the nodes with
            // a special corner again by the 8-corner rule.
            for ((o, &x0), &x1) in row.iter_mut().zip(a).zip(b) {
                *o = (x0 * (1.0 - wy) + x1 * wy) as f32;
            }
            if !(row_special[j0] || row_special[j1]) {
                return;
            }
            for (c, o) in row.iter_mut().enumerate() {
                if !(fa[c] || fb[c]) {
                    continue;
                }
                let (i0, wx) = xs[c];
                let i1 = (i0 + 1).min(x1max);
                let corners = [
                    (p0[j0 * snx + i0], (1.0 - wx) * (1.0 - wy) * (1.0 - wz)),
                    (p0[j0 * snx + i1], wx * (1.0 - wy) * (1.0 - wz)),
                    (p0[j1 * snx + i0], (1.0 - wx) * wy * (1.0 - wz)),
                    (p0[j1 * snx + i1], wx * wy * (1.0 - wz)),
                    (p1[j0 * snx + i0], (1.0 - wx) * (1.0 - wy) * wz),
                    (p1[j0 * snx + i1], wx * (1.0 - wy) * wz),
                    (p1[j1 * snx + i0], (1.0 - wx) * wy * wz),
                    (p1[j1 * snx + i1], wx * wy * wz),
                ];
                *o = blend(&corners, wx, wy, wz, empty);
            }
        };
        if out.len() >= PARALLEL_PLANE_NODES {
            out.par_chunks_mut(nx)
                .zip(self.y.par_iter())
                .for_each(blend_row);
        } else {
            out.chunks_mut(nx).zip(self.y.iter()).for_each(blend_row);
        }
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

    /// The 8-corner rule of the module docs for output node (i, j, k), as written out.
    fn eight_corner(up: &Trilinear<Volume>, vol: &Volume, i: usize, j: usize, k: usize) -> f32 {
        let s = vol.dims();
        let (i0, wx) = up.x[i];
        let (j0, wy) = up.y[j];
        let (k0, wz) = up.z[k];
        let (i1, j1, k1) = (
            (i0 + 1).min(s.nx - 1),
            (j0 + 1).min(s.ny - 1),
            (k0 + 1).min(s.nz - 1),
        );
        let d = |i: usize, j: usize, k: usize| vol.data()[i + s.nx * (j + s.ny * k)];
        let corners = [
            (d(i0, j0, k0), (1.0 - wx) * (1.0 - wy) * (1.0 - wz)),
            (d(i1, j0, k0), wx * (1.0 - wy) * (1.0 - wz)),
            (d(i0, j1, k0), (1.0 - wx) * wy * (1.0 - wz)),
            (d(i1, j1, k0), wx * wy * (1.0 - wz)),
            (d(i0, j0, k1), (1.0 - wx) * (1.0 - wy) * wz),
            (d(i1, j0, k1), wx * (1.0 - wy) * wz),
            (d(i0, j1, k1), (1.0 - wx) * wy * wz),
            (d(i1, j1, k1), wx * wy * wz),
        ];
        blend(&corners, wx, wy, wz, up.zero_is_empty)
    }

    /// The separable blend is the 8-corner one to f32 rounding (one unit in the last place at
    /// most; measured: equal on all but a few nodes), and bit for bit at every node with a
    /// solid or empty corner, for either rule and any resampled size.
    #[test]
    fn the_separable_blend_is_the_eight_corner_blend() {
        let src = Dims::new(9, 7, 6).unwrap();
        let vol = volume(src, |i, j, k| {
            let h = (i * 73 + j * 151 + k * 283) % 17;
            match h {
                0 => f32::INFINITY,
                1 => 0.0,
                _ => h as f32 * 0.37 + 1.0 + (i as f32).sin(),
            }
        });
        for dims in [
            upsampled_dims(src, 3).unwrap(),
            Dims::new(20, 5, 11).unwrap(),
        ] {
            for empty in [false, true] {
                let mut up = if empty {
                    Trilinear::outside_empty(vol.clone(), dims)
                } else {
                    Trilinear::new(vol.clone(), dims)
                };
                let mut plane = vec![0.0; dims.plane_len()];
                let (mut special, mut differ) = (0, 0);
                for k in 0..dims.nz {
                    up.read_plane(k, &mut plane).unwrap();
                    for (n, &got) in plane.iter().enumerate() {
                        let (i, j) = (n % dims.nx, n / dims.nx);
                        let want = eight_corner(&up, &vol, i, j, k);
                        if got.to_bits() != want.to_bits() {
                            differ += 1;
                            assert!(
                                want.is_finite() && (got - want).abs() <= want.abs() * 1.2e-7,
                                "{dims:?} empty {empty} ({i},{j},{k}): {got} vs {want}"
                            );
                        }
                        if want == f32::INFINITY || want == 0.0 {
                            special += 1;
                            assert_eq!(got.to_bits(), want.to_bits());
                        }
                    }
                }
                assert!(
                    special > 0 && differ * 100 < dims.len(),
                    "{special} {differ}"
                );
            }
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
