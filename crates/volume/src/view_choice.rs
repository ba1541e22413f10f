//! [`ViewChoice`]: a rotated / lit view of Ch. 5.2 as a caller asks for it — the CLI's
//! `--rotate`, `--view-dir`, `--method`, `--spacing`, `--ray-spacing`, `--oversample`,
//! `--light`, `--phase`, `--g` and `--normals`, the Python package's keywords of the same names
//! — checked and turned into the [`RotatedView`] a [`crate::job::PictureJob`] renders. Without
//! any of them the axis-aligned streamed renderer runs (the report's view).

use glam::DVec3;

use crate::VolumeError;
use crate::job::RotatedView;
use crate::method::ShearWarpOptions;
use crate::model::ReportReadings;
use crate::normals::Normals;
use crate::phase::PhaseFunction;
use crate::rotated::{Light, Method, RotatedOptions};
use crate::view::{Rotation, ViewSetup};

/// The phase function of the single scattering under a separate light (`--phase`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PhaseChoice {
    /// p = 1/4π.
    Isotropic,
    /// Henyey–Greenstein, with the asymmetry `g` (default 0).
    HenyeyGreenstein,
}

/// A rotated / lit view as asked for. `Default` asks for none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewChoice {
    /// `--rotate YAW,PITCH[,ROLL]` (degrees).
    pub rotate: Option<Rotation>,
    /// `--view-dir X,Y,Z`: from the volume toward the eye (lattice axes).
    pub view_dir: Option<DVec3>,
    /// `--method`: `None` is `auto` (shear-warp when its bound holds, else exact).
    pub method: Option<Method>,
    /// `--spacing SX,SY,SZ`: the voxel edge lengths (default 1, 1, 1).
    pub spacing: Option<DVec3>,
    /// `--ray-spacing`: the distance between rays in cube edges.
    pub ray_spacing: f64,
    /// `--oversample`: sub-cubes per axis of `nearest`.
    pub oversample: usize,
    /// `--light X,Y,Z`: toward a separate light.
    pub light: Option<DVec3>,
    /// `--phase`.
    pub phase: Option<PhaseChoice>,
    /// `--g`: the Henyey–Greenstein asymmetry (implies it).
    pub g: Option<f64>,
    /// `--normals`: `None` chooses (smooth in a turned view or under a light, else facets).
    pub normals: Option<Normals>,
}

impl Default for ViewChoice {
    fn default() -> Self {
        Self {
            rotate: None,
            view_dir: None,
            method: None,
            spacing: None,
            ray_spacing: 1.0,
            oversample: 1,
            light: None,
            phase: None,
            g: None,
            normals: None,
        }
    }
}

impl ViewChoice {
    /// True when any choice asks for the rotated / lit renderer (`--method exact` alone, or
    /// `auto`, does not; `--normals smooth` does: smooth normals are rendered by rays).
    pub fn active(&self) -> bool {
        self.rotate.is_some()
            || self.view_dir.is_some()
            || self.light.is_some()
            || self.phase.is_some()
            || self.g.is_some()
            || self.spacing.is_some()
            || matches!(self.method, Some(Method::Nearest | Method::ShearWarp))
            || self.ray_spacing != 1.0
            || self.oversample != 1
            || self.normals == Some(Normals::Smooth)
    }

    /// The rotated view for `readings`, checked; `None` when none is asked for
    /// ([`Self::active`]).
    pub fn rotated_view(
        &self,
        readings: ReportReadings,
    ) -> Result<Option<RotatedView>, VolumeError> {
        if !self.active() {
            return Ok(None);
        }
        let rotation = match (self.rotate, self.view_dir) {
            (Some(r), _) => r,
            (None, Some(d)) => Rotation::from_view_dir(d)?,
            (None, None) => Rotation::default(),
        };
        let phase = match (self.phase, self.g) {
            (Some(PhaseChoice::Isotropic), Some(g)) if g != 0.0 => {
                return Err(VolumeError::Request(format!(
                    "--g {g} needs --phase hg (isotropic scattering has no asymmetry)"
                )));
            }
            (Some(PhaseChoice::Isotropic), _) | (None, None) => PhaseFunction::Isotropic,
            (Some(PhaseChoice::HenyeyGreenstein), g) | (None, g @ Some(_)) => {
                PhaseFunction::HenyeyGreenstein {
                    g: g.unwrap_or(0.0),
                }
            }
        };
        if (self.phase.is_some() || self.g.is_some()) && self.light.is_none() {
            return Err(VolumeError::Request(
                "--phase and --g apply to a separate light: give --light X,Y,Z".into(),
            ));
        }
        phase.validate()?;
        let light = self.light.map(|toward| Light { toward, phase });
        let normals = match self.normals {
            Some(n) => n,
            None if !rotation.is_identity() || light.is_some() => Normals::Smooth,
            None => Normals::Facets,
        };
        Ok(Some(RotatedView {
            options: RotatedOptions {
                readings,
                view: ViewSetup {
                    rotation,
                    spacing: self.spacing.unwrap_or(DVec3::ONE),
                    ray_spacing: self.ray_spacing,
                },
                // `auto` is resolved per volume (`ShearWarpOptions::resolve`): exact until then
                method: self.method.unwrap_or(Method::Exact),
                light,
                oversample: self.oversample,
                parallel: true,
                normals,
            },
            shear_warp: ShearWarpOptions {
                auto: self.method.is_none(),
            },
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_choice_is_the_axis_view_and_a_turn_is_smooth() {
        let r = ReportReadings::default();
        assert!(ViewChoice::default().rotated_view(r).unwrap().is_none());
        let exact = ViewChoice {
            method: Some(Method::Exact),
            ..Default::default()
        };
        assert!(exact.rotated_view(r).unwrap().is_none());
        let turned = ViewChoice {
            rotate: Some(Rotation {
                yaw: 30.0,
                pitch: 10.0,
                roll: 0.0,
            }),
            ..Default::default()
        };
        let view = turned.rotated_view(r).unwrap().unwrap();
        assert_eq!(view.options.normals, Normals::Smooth);
        assert!(view.shear_warp.auto);
        let smooth = ViewChoice {
            normals: Some(Normals::Smooth),
            ..Default::default()
        };
        let view = smooth.rotated_view(r).unwrap().unwrap();
        assert!(view.options.view.rotation.is_identity());
        assert_eq!(view.options.normals, Normals::Smooth);
    }

    #[test]
    fn a_phase_without_a_light_is_refused() {
        let r = ReportReadings::default();
        let hg = ViewChoice {
            g: Some(0.5),
            ..Default::default()
        };
        let e = hg.rotated_view(r).unwrap_err().to_string();
        assert_eq!(
            e,
            "--phase and --g apply to a separate light: give --light X,Y,Z"
        );
        let iso = ViewChoice {
            phase: Some(PhaseChoice::Isotropic),
            g: Some(0.5),
            light: Some(DVec3::X),
            ..Default::default()
        };
        assert!(
            iso.rotated_view(r)
                .unwrap_err()
                .to_string()
                .contains("--phase hg")
        );
    }
}
