//! The shear-warp factorisation of a rotated view (Lacroute & Levoy 1994, §3) in the lattice:
//! the principal axis, the per-slice shear, the intermediate image and the warp to the display.
//!
//! In lattice coordinates (voxel (i, j, k) is the cube [i, i+1] × [j, j+1] × [k, k+1]) a ray
//! moving a physical distance t along the view direction W moves t·d with d = W / spacing
//! (component by component). The **principal axis** a is the axis of the largest |dₐ|; the two
//! others are b (the faster in memory) and c. Every ray crosses the slices x_a = s … s + 1 of
//! the lattice, s = 0 … nₐ − 1, in the order of sign(dₐ), each over the same physical length
//! 1/|dₐ|, which is ℓ = 1/(|dₐ|·h) cube edges (h the cube edge of [`crate::view`]).
//!
//! A ray is named by the point where it crosses the plane x_a = 0: (y_b, y_c) = (x_b − x_a·σ_b,
//! x_c − x_a·σ_c), σ = d/dₐ the shear. It crosses the mid-plane x_a = s + ½ of slice s at
//! x_b = y_b + (s + ½)·σ_b. The **intermediate image** has its pixel (p, q) at
//! (y_b, y_c) = (Y_b + p, Y_c + q): for a fixed slice every pixel samples the slice at the same
//! fractional offset from the voxel grid, so the weights of a slice are four constants, and the
//! slices are resampled row by row. Y is chosen so that one intermediate pixel's ray is the ray
//! of the picture's centre display unit (near-axis views then sample almost at the display
//! rays, and an axis view exactly at them: through the voxel centres), with a margin of two
//! pixels around every slice's footprint.
//!
//! The **warp**: the display unit (row, col) of [`ViewGrid`] casts its ray from
//! [`ViewGrid::ray_origin`]; the point where that ray crosses x_a = 0 is an affine function of
//! (row, col), and the display unit takes the intermediate image there, bilinearly
//! ([`super::warp`]).

use crate::bricks::{BRICK_EDGE, bricks_along};
use crate::view::ViewGrid;
use glam::DVec3;
use std::ops::Range;

/// The shear-warp frame of one view over one lattice (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearGeometry {
    /// Principal axis a (0 = i, 1 = j, 2 = k).
    pub axis: usize,
    /// The intermediate image's axes: b (along its rows, the faster in memory) and c.
    pub across: [usize; 2],
    /// True when the rays meet the slices in increasing index (dₐ > 0).
    pub ascending: bool,
    /// Slices along the principal axis (nₐ).
    pub slices: usize,
    /// Voxels of a slice along b and c.
    pub slice_extent: [usize; 2],
    /// σ = (d_b/dₐ, d_c/dₐ): how far a ray moves along b and c per slice.
    pub shear: [f64; 2],
    /// (Y_b, Y_c): the ray of intermediate pixel (p, q) crosses x_a = 0 at (Y_b + p, Y_c + q).
    pub origin: [f64; 2],
    /// Intermediate pixels along b (row length) and c (rows).
    pub image: [usize; 2],
    /// ℓ: the path through one slice, in cube edges.
    pub path: f64,
    /// d = W / spacing: lattice units per physical unit along the ray.
    direction: DVec3,
    /// Voxel edge lengths.
    spacing: DVec3,
    /// The view direction W (physical, unit).
    view: DVec3,
    /// The display frame's least w (the near plane of [`ViewGrid`]).
    near: f64,
}

/// How the rays cross one slice: intermediate pixel (p, q)'s ray crosses the slab
/// x_a ∈ [s, s + 1] inside the 2 × 2 cubes (p + shift_b + {0, 1}, q + shift_c + {0, 1}), the
/// same for every pixel, spending the fractions `weights` of its path ℓ in them. So
/// Σ weight·N is the exact path integral of the plane counts through the slab, as the `exact`
/// method's Σ N_c·ℓ_c for the cubes the ray crosses ([`ShearGeometry::slice_offset`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliceOffset {
    /// Lattice index of the lower cube along b and c for pixel (0, 0).
    pub shift: [isize; 2],
    /// Path fractions in the cubes (0, 0), (1, 0), (0, 1), (1, 1) (b offset + 2·c offset);
    /// they sum to 1.
    pub weights: [f64; 4],
    /// The cubes the ray crosses in order (1 to 3 of them): (cube as above, fraction of ℓ
    /// before it enters, fraction inside).
    pub pieces: [(usize, f64, f64); 3],
    /// Number of `pieces` used.
    pub piece_count: usize,
}

impl SliceOffset {
    /// The intermediate pixels p (or q, `along` = 0 or 1) whose ray crosses a cube of this
    /// slice's `extent` voxels (or the border cube before the first), clipped to an image of
    /// `pixels`: the only ones whose taps can be non-zero.
    pub fn pixels(&self, along: usize, extent: usize, pixels: usize) -> Range<usize> {
        let shift = self.shift[along];
        let lo = (-1 - shift).max(0) as usize;
        let hi = (extent as isize - shift).clamp(0, pixels as isize) as usize;
        lo.min(hi)..hi
    }
}

impl ShearGeometry {
    /// The factorisation of `grid`'s view (module docs).
    pub fn new(grid: &ViewGrid) -> Self {
        let direction = grid.w / grid.spacing;
        let axis = direction.abs().max_position();
        let across = match axis {
            0 => [1, 2],
            1 => [0, 2],
            _ => [0, 1],
        };
        let n = [grid.dims.nx, grid.dims.ny, grid.dims.nz];
        let da = direction[axis];
        let shear = across.map(|m| direction[m] / da);
        let slices = n[axis];
        let slice_extent = across.map(|m| n[m]);
        // Where the ray of the picture's centre unit crosses x_a = 0: the intermediate grid is
        // placed so that one of its pixels lies exactly there.
        let centre = grid.ray_origin(grid.rows / 2, grid.cols / 2) / grid.spacing;
        let mut origin = [0.0; 2];
        let mut image = [0; 2];
        for e in 0..2 {
            // y = x_m − x_a·σ over the box corners: its extremes.
            let corners = [0.0, slice_extent[e] as f64]
                .into_iter()
                .flat_map(|x| [0.0, slices as f64].map(|xa| x - xa * shear[e]));
            let (lo, hi) = corners.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| {
                (l.min(y), h.max(y))
            });
            // Y ≡ the centre ray's crossing (mod 1), at least two pixels below the least y: a
            // pixel of margin on each side plus the taps' reach.
            let y = centre[across[e]] - centre[axis] * shear[e];
            origin[e] = y - ((y - lo).ceil() + 2.0);
            image[e] = ((hi - origin[e]).ceil() as usize) + 2;
        }
        Self {
            axis,
            across,
            ascending: da > 0.0,
            slices,
            slice_extent,
            shear,
            origin,
            image,
            path: 1.0 / (da.abs() * grid.cube_edge),
            direction,
            spacing: grid.spacing,
            view: grid.w,
            near: grid.min.z,
        }
    }

    /// Pixels of the intermediate image.
    pub fn image_len(&self) -> usize {
        self.image[0] * self.image[1]
    }

    /// How the rays cross slice `s` (lattice index along the principal axis): the ray of
    /// pixel (0, 0) runs from (x_b, x_c) = Y + s·σ to Y + (s + 1)·σ across the slab; its
    /// crossings of the cube boundaries along b and c (at most one each, since |σ| ≤ 1 on the
    /// principal axis) cut it into at most three pieces.
    pub fn slice_offset(&self, s: usize) -> SliceOffset {
        let at = |e: usize, t: f64| self.origin[e] + (s as f64 + t) * self.shear[e];
        let mut shift = [0isize; 2];
        let mut cuts = [0.0f64, 1.0, 1.0, 1.0];
        let mut n_cuts = 1;
        for (e, shift) in shift.iter_mut().enumerate() {
            let (x0, x1) = (at(e, 0.0), at(e, 1.0));
            let low = x0.min(x1).floor();
            *shift = low as isize;
            // Where the ray crosses the boundary low + 1, if inside the slab.
            if self.shear[e] != 0.0 {
                let t = (low + 1.0 - x0) / (x1 - x0);
                if t > 0.0 && t < 1.0 {
                    cuts[n_cuts] = t;
                    n_cuts += 1;
                }
            }
        }
        cuts[n_cuts] = 1.0;
        cuts[1..n_cuts].sort_by(f64::total_cmp);
        let mut weights = [0.0; 4];
        let mut pieces = [(0, 0.0, 0.0); 3];
        let mut piece_count = 0;
        for w in cuts[..=n_cuts].windows(2) {
            let (t0, t1) = (w[0], w[1]);
            if t1 <= t0 {
                continue;
            }
            let mid = 0.5 * (t0 + t1);
            let cube: [usize; 2] = [0, 1].map(|e| {
                let off = at(e, mid).floor() as isize - shift[e];
                off.clamp(0, 1) as usize
            });
            let cube = cube[0] + 2 * cube[1];
            weights[cube] += t1 - t0;
            pieces[piece_count] = (cube, t0, t1 - t0);
            piece_count += 1;
        }
        SliceOffset {
            shift,
            weights,
            pieces,
            piece_count,
        }
    }

    /// Runs of the brick rule along the principal axis ([`crate::bricks`]): every ray's slices
    /// are cut at the fixed 64-slice bricks.
    pub fn runs(&self) -> usize {
        bricks_along(self.slices)
    }

    /// The lattice slices of run `run` (0 = the run nearest the eye), ascending.
    pub fn run_slices(&self, run: usize) -> Range<usize> {
        let brick = if self.ascending {
            run
        } else {
            self.runs() - 1 - run
        };
        (brick * BRICK_EDGE).min(self.slices)..((brick + 1) * BRICK_EDGE).min(self.slices)
    }

    /// The slices of `range` (lattice, ascending) in the order the rays meet them.
    pub fn view_order(&self, range: Range<usize>) -> impl Iterator<Item = usize> {
        let ascending = self.ascending;
        let (a, b) = (range.start, range.end);
        (0..b - a).map(move |n| if ascending { a + n } else { b - 1 - n })
    }

    /// The lattice point where the ray of intermediate pixel (p, q) crosses x_a = 0.
    fn pixel_point(&self, p: usize, q: usize) -> DVec3 {
        let mut x = DVec3::ZERO;
        x[self.across[0]] = self.origin[0] + p as f64;
        x[self.across[1]] = self.origin[1] + q as f64;
        x
    }

    /// Distance from the display's near plane to where the ray of intermediate pixel (p, q)
    /// enters the cube `voxel` (lattice index), physical units: the `exact` method's hit
    /// distance for that cube ([`crate::rotated::RayResult::hit`]).
    pub fn entry_depth(&self, p: usize, q: usize, voxel: [usize; 3]) -> f64 {
        let x = self.pixel_point(p, q);
        let mut entry = f64::NEG_INFINITY;
        for m in 0..3 {
            let d = self.direction[m];
            if d != 0.0 {
                let lo = (voxel[m] as f64 - x[m]) / d;
                let hi = (voxel[m] as f64 + 1.0 - x[m]) / d;
                entry = entry.max(lo.min(hi));
            }
        }
        // Along the ray the display depth grows at unit speed (d·spacing = W).
        (x * self.spacing).dot(self.view) + entry - self.near
    }

    /// The intermediate image coordinates (p, q), real, of the ray of display unit (`row`,
    /// `col`) of `grid`: the warp's source point.
    pub fn warp_point(&self, grid: &ViewGrid, row: usize, col: usize) -> [f64; 2] {
        let x = grid.ray_origin(row, col) / self.spacing;
        let xa = x[self.axis];
        [0, 1].map(|e| x[self.across[e]] - xa * self.shear[e] - self.origin[e])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::{Rotation, ViewSetup};
    use formats::source::Dims;

    fn grid(dims: Dims, yaw: f64, pitch: f64, spacing: DVec3) -> ViewGrid {
        ViewGrid::new(
            dims,
            &ViewSetup {
                rotation: Rotation {
                    yaw,
                    pitch,
                    roll: 0.0,
                },
                spacing,
                ray_spacing: 1.0,
            },
        )
        .unwrap()
    }

    #[test]
    fn an_axis_view_crosses_one_cube_per_slice_at_unit_path() {
        let dims = Dims::new(5, 4, 3).unwrap();
        let v = grid(dims, 0.0, 0.0, DVec3::ONE);
        let g = ShearGeometry::new(&v);
        assert_eq!((g.axis, g.across, g.ascending), (2, [0, 1], true));
        assert_eq!(g.path, 1.0);
        for s in 0..3 {
            let o = g.slice_offset(s);
            assert_eq!(o.weights, [1.0, 0.0, 0.0, 0.0]);
            assert_eq!(o.piece_count, 1);
        }
        // Display unit (row, col) reads exactly the intermediate pixel whose ray runs through
        // voxel column (row, col).
        let o = g.slice_offset(0);
        let [p, q] = g.warp_point(&v, 2, 3);
        assert_eq!((p.fract(), q.fract()), (0.0, 0.0));
        assert_eq!(p as isize + o.shift[0], 2);
        assert_eq!(q as isize + o.shift[1], 3);
    }

    /// The four weights are the fractions of the ray's path through the slab in each cube:
    /// compared with a fine subdivision of the segment.
    #[test]
    fn slice_weights_are_the_path_fractions_in_the_four_cubes() {
        let dims = Dims::new(20, 16, 24).unwrap();
        for (yaw, pitch) in [
            (35.0, 25.0),
            (-40.0, 12.0),
            (10.0, -5.0),
            (44.9, 44.9),
            (0.0, 30.0),
        ] {
            let g = ShearGeometry::new(&grid(dims, yaw, pitch, DVec3::ONE));
            for s in 0..g.slices {
                let o = g.slice_offset(s);
                let mut want = [0.0f64; 4];
                let steps = 20_000;
                for n in 0..steps {
                    let t = (n as f64 + 0.5) / steps as f64;
                    let cube: Vec<isize> = (0..2)
                        .map(|e| {
                            let x = g.origin[e] + (s as f64 + t) * g.shear[e];
                            x.floor() as isize - o.shift[e]
                        })
                        .collect();
                    assert!(cube.iter().all(|&c| (0..2).contains(&c)), "{cube:?}");
                    want[(cube[0] + 2 * cube[1]) as usize] += 1.0 / steps as f64;
                }
                for (w, v) in o.weights.iter().zip(want) {
                    assert!(
                        (w - v).abs() < 1e-3,
                        "{yaw} {pitch} s {s}: {:?} vs {want:?}",
                        o.weights
                    );
                }
                let total: f64 = o.pieces[..o.piece_count].iter().map(|p| p.2).sum();
                assert!((total - 1.0).abs() < 1e-12);
                // The pieces run front to back without gaps.
                for w in o.pieces[..o.piece_count].windows(2) {
                    assert!((w[0].1 + w[0].2 - w[1].1).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn the_principal_axis_follows_the_largest_lattice_component() {
        let dims = Dims::new(8, 8, 8).unwrap();
        assert_eq!(
            ShearGeometry::new(&grid(dims, 60.0, 10.0, DVec3::ONE)).axis,
            0
        );
        assert_eq!(
            ShearGeometry::new(&grid(dims, 20.0, 60.0, DVec3::ONE)).axis,
            1
        );
        assert_eq!(
            ShearGeometry::new(&grid(dims, 35.0, 25.0, DVec3::ONE)).axis,
            2
        );
        // Stretched voxels along k make k principal at a larger angle: d = W / spacing.
        let g = ShearGeometry::new(&grid(dims, 50.0, 0.0, DVec3::new(1.0, 1.0, 0.5)));
        assert_eq!(g.axis, 2);
        let g = ShearGeometry::new(&grid(dims, 180.0, 0.0, DVec3::ONE));
        assert!(!g.ascending);
    }

    /// Every slice's footprint (with the taps' one-voxel reach) lies inside the image, and
    /// every display unit's source point too.
    #[test]
    fn slices_and_display_units_land_inside_the_intermediate_image() {
        let dims = Dims::new(23, 17, 31).unwrap();
        for (yaw, pitch) in [
            (35.0, 25.0),
            (-44.0, 40.0),
            (10.0, -5.0),
            (70.0, 30.0),
            (0.0, 89.0),
        ] {
            let v = grid(dims, yaw, pitch, DVec3::new(1.0, 0.8, 1.3));
            let g = ShearGeometry::new(&v);
            for s in 0..g.slices {
                let o = g.slice_offset(s);
                for e in 0..2 {
                    // Pixel 0 lies before the slice's first cube, the last pixel past its last.
                    assert!(o.shift[e] <= -1, "{yaw} {pitch}");
                    assert!(o.shift[e] + g.image[e] as isize >= g.slice_extent[e] as isize);
                }
            }
            // Every display unit whose ray meets the box warps from inside the image, with a
            // pixel to spare for the taps.
            let n = [dims.nx, dims.ny, dims.nz].map(|x| x as f64);
            let d = v.w / v.spacing;
            let mut hits = 0;
            for row in 0..v.rows {
                for col in 0..v.cols {
                    let o = v.ray_origin(row, col) / v.spacing;
                    let (mut enter, mut leave) = (f64::NEG_INFINITY, f64::INFINITY);
                    for m in 0..3 {
                        let (a, b) = ((0.0 - o[m]) / d[m], (n[m] - o[m]) / d[m]);
                        enter = enter.max(a.min(b));
                        leave = leave.min(a.max(b));
                    }
                    if enter >= leave {
                        continue;
                    }
                    hits += 1;
                    let [p, q] = g.warp_point(&v, row, col);
                    assert!(p >= 1.0 && q >= 1.0, "{p} {q}");
                    assert!(p <= g.image[0] as f64 - 2.0 && q <= g.image[1] as f64 - 2.0);
                }
            }
            assert!(hits > v.rows * v.cols / 2);
        }
    }

    /// The entry depth into a cube is where the display ray through the same lattice line
    /// enters it: a display unit whose ray is the intermediate pixel's has the same depth.
    #[test]
    fn entry_depth_is_the_distance_along_the_ray_from_the_near_plane() {
        let dims = Dims::new(10, 10, 10).unwrap();
        let v = grid(dims, 30.0, 20.0, DVec3::ONE);
        let g = ShearGeometry::new(&v);
        let (row, col) = (5, 6);
        let origin = v.ray_origin(row, col);
        let [p, q] = g.warp_point(&v, row, col);
        // The cube the display ray is in at depth 7.3.
        let x = origin + v.w * 7.3;
        let voxel = [x.x as usize, x.y as usize, x.z as usize];
        // The same line through a pixel-aligned point: shift the geometry's origin.
        let shifted = ShearGeometry {
            origin: [g.origin[0] + p, g.origin[1] + q],
            ..g
        };
        let depth = shifted.entry_depth(0, 0, voxel);
        assert!(depth <= 7.3 && depth > 7.3 - 3f64.sqrt(), "{depth}");
        // The entry point lies on the cube's surface.
        let e = origin + v.w * depth;
        let inside =
            (0..3).all(|m| e[m] >= voxel[m] as f64 - 1e-9 && e[m] <= voxel[m] as f64 + 1.0 + 1e-9);
        let on_face = (0..3).any(|m| {
            (e[m] - voxel[m] as f64).abs() < 1e-9 || (e[m] - voxel[m] as f64 - 1.0).abs() < 1e-9
        });
        assert!(inside && on_face, "{e:?} {voxel:?}");
    }
}
