//! The viewing transformation (report §2.4; `algorithms.md` §6, with the issue-10 convention).
//!
//! A data point (x, y, z) becomes **P = (x, y, s·z)** with the vertical exaggeration s. With
//! azimuth θ and elevation φ (degrees):
//!
//! * toward-viewer unit vector **e = (cosφ·cosθ, cosφ·sinθ, sinφ)**,
//! * screen right **r = (−sinθ, cosθ, 0)**,
//! * screen up **t = e × r = (−sinφ·cosθ, −sinφ·sinθ, cosφ)**,
//!
//! and the **view coordinates** are u = P·r, v = P·t with **depth** w = P·e (larger = nearer the
//! viewer). (r, t, e) is a right-handed orthonormal frame (r × t = e), so the viewer looks down
//! the −w axis onto the (u, v) plane. Negative elevations look at the underside.
//!
//! Optional **perspective** with distance d: the eye stands at C + d·e, C the centre of the
//! data's bounding box; with (u_c, v_c, w_c) the view coordinates of P − C, the projected point
//! is (d·u_c/(d − w_c), d·v_c/(d − w_c)) + (C·r, C·t) with depth d·w_c/(d − w_c) + C·e. This
//! map is a homography, so straight lines stay straight and planes stay planes; depth order
//! along each line of sight is kept. Hidden-line removal therefore runs unchanged on the
//! projected coordinates. Every node must lie in front of the eye (w_c < d).
//!
//! Fitting to a viewport (pixels) is a separate step ([`crate::fit`]) used for drawing only.

use glam::DVec3;

use crate::error::MeshError;

/// An observer: azimuth, elevation, vertical exaggeration and optional perspective distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Azimuth θ in degrees, counter-clockwise from +x about +z.
    pub azimuth_deg: f64,
    /// Elevation φ in degrees above the x–y plane (negative = from below).
    pub elevation_deg: f64,
    /// Vertical exaggeration s: P = (x, y, s·z).
    pub exaggeration: f64,
    /// Perspective viewing distance from the data's centre; `None` = orthographic (the report).
    pub perspective_distance: Option<f64>,
}

impl Default for View {
    /// The CLI's default observer: θ = 30°, φ = 25°, s = 1, orthographic.
    fn default() -> Self {
        Self {
            azimuth_deg: 30.0,
            elevation_deg: 25.0,
            exaggeration: 1.0,
            perspective_distance: None,
        }
    }
}

/// The orthonormal frame of a [`View`]: screen right, screen up, toward the viewer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewBasis {
    /// Screen right r = (−sinθ, cosθ, 0).
    pub right: DVec3,
    /// Screen up t = e × r = (−sinφ·cosθ, −sinφ·sinθ, cosφ).
    pub up: DVec3,
    /// Toward the viewer e = (cosφ·cosθ, cosφ·sinθ, sinφ).
    pub toward_viewer: DVec3,
}

impl View {
    /// Checks the parameters: finite angles, finite positive exaggeration and distance.
    pub fn validate(&self) -> Result<(), MeshError> {
        let bad = |name, value, expected| {
            Err(MeshError::InvalidView {
                name,
                value,
                expected,
            })
        };
        if !self.azimuth_deg.is_finite() {
            return bad("azimuth", self.azimuth_deg, "a finite angle in degrees");
        }
        if !self.elevation_deg.is_finite() {
            return bad("elevation", self.elevation_deg, "a finite angle in degrees");
        }
        if !(self.exaggeration.is_finite() && self.exaggeration > 0.0) {
            return bad("exaggeration", self.exaggeration, "a finite number > 0");
        }
        if let Some(d) = self.perspective_distance
            && !(d.is_finite() && d > 0.0)
        {
            return bad("distance", d, "a finite distance > 0");
        }
        Ok(())
    }

    /// The frame (module docs), computed from θ and φ exactly by the formulas.
    pub fn basis(&self) -> ViewBasis {
        let (st, ct) = self.azimuth_deg.to_radians().sin_cos();
        let (sp, cp) = self.elevation_deg.to_radians().sin_cos();
        ViewBasis {
            right: DVec3::new(-st, ct, 0.0),
            up: DVec3::new(-sp * ct, -sp * st, cp),
            toward_viewer: DVec3::new(cp * ct, cp * st, sp),
        }
    }
}

impl ViewBasis {
    /// Orthographic view coordinates `[u, v, w]` of P (already exaggerated).
    pub fn project(&self, p: DVec3) -> [f64; 3] {
        [p.dot(self.right), p.dot(self.up), p.dot(self.toward_viewer)]
    }
}

/// Projects many points of one data set with one [`View`]: orthographic, or perspective about
/// the centre of the points given to [`Projector::new`].
#[derive(Debug, Clone, Copy)]
pub struct Projector {
    basis: ViewBasis,
    exaggeration: f64,
    perspective: Option<(f64, DVec3, [f64; 3])>,
}

impl Projector {
    /// A projector for `view` over data whose (unexaggerated) bounding box is `lo..hi`.
    pub fn new(view: &View, lo: DVec3, hi: DVec3) -> Result<Self, MeshError> {
        view.validate()?;
        let basis = view.basis();
        let s = view.exaggeration;
        let perspective = view.perspective_distance.map(|d| {
            let c = DVec3::new(
                0.5 * (lo.x + hi.x),
                0.5 * (lo.y + hi.y),
                0.5 * s * (lo.z + hi.z),
            );
            (d, c, basis.project(c))
        });
        Ok(Self {
            basis,
            exaggeration: s,
            perspective,
        })
    }

    /// The view frame.
    pub fn basis(&self) -> &ViewBasis {
        &self.basis
    }

    /// Whether the projection is orthographic (no perspective distance).
    pub fn is_orthographic(&self) -> bool {
        self.perspective.is_none()
    }

    /// The vertical exaggeration s applied to z.
    pub fn exaggeration(&self) -> f64 {
        self.exaggeration
    }

    /// View coordinates `[u, v, w]` of the data point (x, y, z) (module docs).
    pub fn project(&self, x: f64, y: f64, z: f64) -> Result<[f64; 3], MeshError> {
        let p = DVec3::new(x, y, self.exaggeration * z);
        match self.perspective {
            None => Ok(self.basis.project(p)),
            Some((d, c, cv)) => {
                let [uc, vc, wc] = self.basis.project(p - c);
                if wc >= d {
                    return Err(MeshError::EyeInsideSurface {
                        distance: d,
                        depth: wc,
                    });
                }
                let k = d / (d - wc);
                Ok([uc * k + cv[0], vc * k + cv[1], wc * k + cv[2]])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_right_handed_orthonormal_and_t_is_e_cross_r() {
        for &(a, e) in &[(30.0, 25.0), (-120.0, -40.0), (0.0, 90.0), (200.0, 5.0)] {
            let b = View {
                azimuth_deg: a,
                elevation_deg: e,
                ..View::default()
            }
            .basis();
            assert!((b.toward_viewer.cross(b.right) - b.up).length() < 1e-15);
            assert!((b.right.cross(b.up) - b.toward_viewer).length() < 1e-15);
            for v in [b.right, b.up, b.toward_viewer] {
                assert!((v.length() - 1.0).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn default_view_matches_the_formulas() {
        let b = View::default().basis();
        let (t, p) = (30f64.to_radians(), 25f64.to_radians());
        assert_eq!(b.right, DVec3::new(-t.sin(), t.cos(), 0.0));
        assert_eq!(
            b.toward_viewer,
            DVec3::new(p.cos() * t.cos(), p.cos() * t.sin(), p.sin())
        );
    }

    #[test]
    fn perspective_keeps_the_centre_and_rejects_an_eye_inside() {
        let view = View {
            perspective_distance: Some(10.0),
            ..View::default()
        };
        let pr = Projector::new(&view, DVec3::ZERO, DVec3::new(2.0, 2.0, 2.0)).unwrap();
        let ortho = Projector::new(&View::default(), DVec3::ZERO, DVec3::splat(2.0)).unwrap();
        let c = pr.project(1.0, 1.0, 1.0).unwrap();
        let o = ortho.project(1.0, 1.0, 1.0).unwrap();
        for k in 0..3 {
            assert!((c[k] - o[k]).abs() < 1e-12);
        }
        let near = View {
            perspective_distance: Some(0.5),
            ..View::default()
        };
        let pr = Projector::new(&near, DVec3::ZERO, DVec3::splat(2.0)).unwrap();
        assert!(matches!(
            pr.project(2.0, 2.0, 2.0),
            Err(MeshError::EyeInsideSurface { .. })
        ));
    }

    #[test]
    fn invalid_parameters_are_rejected() {
        let v = View {
            exaggeration: 0.0,
            ..View::default()
        };
        assert!(v.validate().is_err());
        let v = View {
            azimuth_deg: f64::NAN,
            ..View::default()
        };
        assert!(v.validate().is_err());
    }
}
