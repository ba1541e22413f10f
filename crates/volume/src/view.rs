//! The viewing geometry of report Ch. 5.2: an eye turned about the fixed volume, and the picture
//! grid that fits the turned bounding box.
//!
//! * The default view (rotation 0, 0, 0) is the report's: the eye looks along +k, display rows
//!   follow i and display columns follow j (frame U = x̂, V = ŷ, W = ẑ, W pointing away from
//!   the eye, so the eye direction is E = −W).
//! * `yaw, pitch, roll` (degrees) turn that frame: yaw about the lattice's j axis, then pitch
//!   about the turned i axis, then roll about the turned view axis; F = R_j(yaw)·R_i(pitch)·R_k(roll)
//!   with right-handed rotation matrices in (i, j, k), and (U, V, W) are the columns of F.
//!   So yaw 90 looks along +i (U = −k, V = j), pitch 90 along −j (U = i, V = k).
//! * A view direction d (from the volume toward the eye) is the rotation with W = −d/|d|,
//!   pitch = asin(−W_j), yaw = atan2(W_i, W_k), roll 0.
//! * Physical coordinates: voxel (i, j, k) is the box [i·sx, (i+1)·sx] × … (`spacing`,
//!   (1, 1, 1) = lattice index space). Lengths along rays are measured in units of the cube edge
//!   h = (sx·sy·sz)^{1/3}, the edge of a cube of the voxel's volume, which is 1 in index space.
//! * The picture: display units of `ray_spacing · h` along U and V; the rows and columns are the
//!   fewest that cover the projection of the 8 box corners, starting at its least u and v,
//!   with rays through the unit centres. Rotation 0 at spacing 1 gives nx × ny rays through the
//!   voxel centres (i + ½, j + ½), the axis-aligned renderer's columns.
//!
//! Sines and cosines of multiples of 90° are exact (0, ±1), so quarter turns permute the lattice
//! exactly and the 90° acceptance tests can compare bit for bit.

use crate::error::VolumeError;
use formats::source::Dims;
use glam::{DMat3, DVec3};

/// Turning of the eye about the volume, degrees (module docs for the convention).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rotation {
    /// About the lattice's j axis.
    pub yaw: f64,
    /// About the turned i axis.
    pub pitch: f64,
    /// About the turned view axis.
    pub roll: f64,
}

impl Rotation {
    /// The rotation whose eye direction (from the volume toward the eye) is `toward_eye`, with
    /// roll 0. Fails on a zero or non-finite vector.
    pub fn from_view_dir(toward_eye: DVec3) -> Result<Self, VolumeError> {
        let len = toward_eye.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(VolumeError::InvalidView(format!(
                "view direction {toward_eye:?} must be a finite non-zero vector"
            )));
        }
        let w = -toward_eye / len;
        Ok(Self {
            yaw: w.x.atan2(w.z).to_degrees(),
            pitch: (-w.y).clamp(-1.0, 1.0).asin().to_degrees(),
            roll: 0.0,
        })
    }

    /// True for the report's view (all angles 0).
    pub fn is_identity(&self) -> bool {
        self.yaw == 0.0 && self.pitch == 0.0 && self.roll == 0.0
    }

    /// F = R_j(yaw)·R_i(pitch)·R_k(roll); its columns are U, V, W.
    pub fn matrix(&self) -> DMat3 {
        let (sy, cy) = sin_cos_degrees(self.yaw);
        let (sp, cp) = sin_cos_degrees(self.pitch);
        let (sr, cr) = sin_cos_degrees(self.roll);
        let r_j = DMat3::from_cols(DVec3::new(cy, 0.0, -sy), DVec3::Y, DVec3::new(sy, 0.0, cy));
        let r_i = DMat3::from_cols(DVec3::X, DVec3::new(0.0, cp, sp), DVec3::new(0.0, -sp, cp));
        let r_k = DMat3::from_cols(DVec3::new(cr, sr, 0.0), DVec3::new(-sr, cr, 0.0), DVec3::Z);
        r_j * r_i * r_k
    }
}

/// (sin, cos) of an angle in degrees, exact (0, ±1) at multiples of 90°.
pub fn sin_cos_degrees(deg: f64) -> (f64, f64) {
    let turns = deg / 90.0;
    if turns == turns.round() && turns.abs() < 1e15 {
        match (turns as i64).rem_euclid(4) {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        }
    } else {
        deg.to_radians().sin_cos()
    }
}

/// Everything that fixes a rotated view besides the data and the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewSetup {
    /// The eye's turning.
    pub rotation: Rotation,
    /// Voxel edge lengths (sx, sy, sz); (1, 1, 1) is lattice index space.
    pub spacing: DVec3,
    /// Distance between neighbouring rays (display units) in units of the cube edge h.
    pub ray_spacing: f64,
}

impl Default for ViewSetup {
    fn default() -> Self {
        Self {
            rotation: Rotation::default(),
            spacing: DVec3::ONE,
            ray_spacing: 1.0,
        }
    }
}

/// The picture grid of a view: frame, origin and extents (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewGrid {
    /// Display rows' direction (unit, physical).
    pub u: DVec3,
    /// Display columns' direction.
    pub v: DVec3,
    /// Viewing direction, away from the eye.
    pub w: DVec3,
    /// Least u, v, w of the box's corners.
    pub min: DVec3,
    /// Display rows.
    pub rows: usize,
    /// Display columns.
    pub cols: usize,
    /// Depth of the turned box in display units (rounded up).
    pub depth: usize,
    /// Distance between rays, physical units.
    pub step: f64,
    /// h = (sx·sy·sz)^{1/3}: the unit of path length for plane counts.
    pub cube_edge: f64,
    /// Voxel edge lengths.
    pub spacing: DVec3,
    /// Lattice dimensions.
    pub dims: Dims,
}

/// Largest display extent accepted (rows or columns), to catch absurd `ray_spacing` values.
pub const MAX_DISPLAY_UNITS: usize = 1 << 15;

impl ViewGrid {
    /// The grid of `setup` over a lattice of `dims`.
    pub fn new(dims: Dims, setup: &ViewSetup) -> Result<Self, VolumeError> {
        let s = setup.spacing;
        if !(s.is_finite() && s.min_element() > 0.0) {
            return Err(VolumeError::InvalidView(format!(
                "--spacing {},{},{}: the voxel edges must be three finite positive numbers",
                s.x, s.y, s.z
            )));
        }
        if !(setup.ray_spacing.is_finite() && setup.ray_spacing > 0.0) {
            return Err(VolumeError::InvalidView(format!(
                "--ray-spacing {}: must be a finite positive number",
                setup.ray_spacing
            )));
        }
        let rot = setup.rotation;
        if !(rot.yaw.is_finite() && rot.pitch.is_finite() && rot.roll.is_finite()) {
            return Err(VolumeError::InvalidView(format!(
                "rotation {rot:?} must be finite"
            )));
        }
        let f = rot.matrix();
        let (u, v, w) = (f.x_axis, f.y_axis, f.z_axis);
        let size = DVec3::new(dims.nx as f64, dims.ny as f64, dims.nz as f64) * s;
        let mut min = DVec3::splat(f64::INFINITY);
        let mut max = DVec3::splat(f64::NEG_INFINITY);
        for c in 0..8 {
            let corner = DVec3::new(
                if c & 1 == 0 { 0.0 } else { size.x },
                if c & 2 == 0 { 0.0 } else { size.y },
                if c & 4 == 0 { 0.0 } else { size.z },
            );
            let p = DVec3::new(corner.dot(u), corner.dot(v), corner.dot(w));
            min = min.min(p);
            max = max.max(p);
        }
        let cube_edge = (s.x * s.y * s.z).cbrt();
        // In index space cbrt(1) is 1 exactly; keep it so for any isotropic spacing too.
        let cube_edge = if s.x == s.y && s.y == s.z {
            s.x
        } else {
            cube_edge
        };
        let step = setup.ray_spacing * cube_edge;
        let count = |extent: f64| -> Result<usize, VolumeError> {
            let n = (extent / step - EXTENT_SLACK).ceil().max(1.0);
            if n > MAX_DISPLAY_UNITS as f64 {
                return Err(VolumeError::InvalidView(format!(
                    "--ray-spacing {}: the picture would be {n} display units across (at most \
                     {MAX_DISPLAY_UNITS}); use a larger ray spacing",
                    setup.ray_spacing
                )));
            }
            Ok(n as usize)
        };
        let extent = max - min;
        Ok(Self {
            u,
            v,
            w,
            min,
            rows: count(extent.x)?,
            cols: count(extent.y)?,
            depth: count(extent.z)?,
            step,
            cube_edge,
            spacing: s,
            dims,
        })
    }

    /// Physical origin of the ray of display unit (row, col): on the near plane w = min.w.
    #[inline]
    pub fn ray_origin(&self, row: usize, col: usize) -> DVec3 {
        let a = self.min.x + (row as f64 + 0.5) * self.step;
        let b = self.min.y + (col as f64 + 0.5) * self.step;
        self.u * a + self.v * b + self.w * self.min.z
    }

    /// The eye direction E (from the volume toward the eye), physical.
    pub fn toward_eye(&self) -> DVec3 {
        -self.w
    }

    /// A physical direction in the display frame (u, v, w components).
    pub fn to_display(&self, d: DVec3) -> DVec3 {
        DVec3::new(d.dot(self.u), d.dot(self.v), d.dot(self.w))
    }
}

/// Rounding slack when counting display units: a box edge of exactly 150 units at step 1 is
/// 150 rows even if the corner projections carry a few ulps of rounding from a rotation.
const EXTENT_SLACK: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_spacings_name_their_flags() {
        let dims = Dims::new(4, 3, 2).unwrap();
        for (setup, flag) in [
            (
                ViewSetup {
                    ray_spacing: 0.0,
                    ..Default::default()
                },
                "--ray-spacing 0:",
            ),
            (
                ViewSetup {
                    ray_spacing: 1e-9,
                    ..Default::default()
                },
                "--ray-spacing 0.000000001:",
            ),
            (
                ViewSetup {
                    spacing: DVec3::new(1.0, f64::INFINITY, 1.0),
                    ..Default::default()
                },
                "--spacing 1,inf,1:",
            ),
        ] {
            let e = ViewGrid::new(dims, &setup).unwrap_err().to_string();
            assert!(e.contains(flag), "{e}");
        }
    }

    #[test]
    fn identity_is_the_report_view() {
        let g = ViewGrid::new(Dims::new(4, 3, 2).unwrap(), &ViewSetup::default()).unwrap();
        assert_eq!((g.rows, g.cols, g.depth), (4, 3, 2));
        assert_eq!(g.ray_origin(1, 2), DVec3::new(1.5, 2.5, 0.0));
        assert_eq!(g.w, DVec3::Z);
    }

    #[test]
    fn quarter_turns_are_exact_and_follow_the_convention() {
        let yaw = Rotation {
            yaw: 90.0,
            ..Default::default()
        }
        .matrix();
        assert_eq!(yaw.z_axis, DVec3::X);
        assert_eq!(yaw.x_axis, DVec3::new(0.0, 0.0, -1.0));
        let pitch = Rotation {
            pitch: 90.0,
            ..Default::default()
        }
        .matrix();
        assert_eq!(pitch.z_axis, DVec3::new(0.0, -1.0, 0.0));
        assert_eq!(pitch.y_axis, DVec3::Z);
        let roll = Rotation {
            roll: 90.0,
            ..Default::default()
        }
        .matrix();
        assert_eq!(roll.x_axis, DVec3::Y);
        let g = ViewGrid::new(
            Dims::new(4, 3, 2).unwrap(),
            &ViewSetup {
                rotation: Rotation {
                    yaw: 90.0,
                    ..Default::default()
                },
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!((g.rows, g.cols, g.depth), (2, 3, 4));
    }

    #[test]
    fn view_dir_round_trips() {
        for d in [
            DVec3::new(0.0, 0.0, -1.0),
            DVec3::new(1.0, 2.0, -3.0),
            DVec3::new(-1.0, 0.5, 2.0),
        ] {
            let r = Rotation::from_view_dir(d).unwrap();
            let e = -r.matrix().z_axis;
            assert!((e - d.normalize()).length() < 1e-12, "{d:?} → {e:?}");
        }
        assert!(Rotation::from_view_dir(DVec3::ZERO).is_err());
        assert!(
            Rotation::from_view_dir(DVec3::new(0.0, 0.0, -1.0))
                .unwrap()
                .is_identity()
        );
    }
}
