//! The Chapter 5.2 flags of `tunnelvis volume` and `tunnelvis animate`: rotated views
//! (`--rotate`, `--view-dir`, `--method`, `--spacing`, `--ray-spacing`, `--oversample`) and a
//! separate light (`--light`, `--phase`, `--g`). Without any of them the axis-aligned streamed
//! renderer runs as before.

use anyhow::bail;
use clap::ValueEnum;
use glam::DVec3;
use volume::normals::Normals;
use volume::rotated::Method;
use volume::view::Rotation;
use volume::view_choice::{PhaseChoice, ViewChoice};

/// Rotated views and a separate light (report Ch. 5.2).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct ViewFlags {
    /// Turn the eye about the volume: yaw about j, then pitch about the turned i axis, then roll
    /// about the view axis, in degrees (`0,0` is the default view along +k).
    #[arg(long, value_name = "YAW,PITCH[,ROLL]", value_parser = parse_rotation,
          allow_hyphen_values = true, conflicts_with_all = ["view_axis", "view_dir"])]
    pub rotate: Option<Rotation>,
    /// View direction x,y,z pointing from the volume toward the eye (lattice i, j, k axes).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vector, allow_hyphen_values = true,
          conflicts_with = "view_axis")]
    pub view_dir: Option<DVec3>,
    /// Rotated-view method: `auto` (shear-warp when its accuracy bound against exact holds
    /// for the view, else exact), `exact` (rays through the lattice, 3-D DDA), `nearest`
    /// (rotate cube centres into a view-aligned lattice, then the axis-aligned renderer) or
    /// `shear-warp` (the lattice's slices sheared and composited, the image warped).
    #[arg(long, value_enum, default_value = "auto")]
    pub method: MethodArg,
    /// Voxel edge lengths SX,SY,SZ (physical units, e.g. metres), or `file` for the VTK file's
    /// own spacing; default lattice index space (1,1,1).
    #[arg(long, value_name = "SX,SY,SZ|file")]
    pub spacing: Option<String>,
    /// Distance between rays (display units) in cube edges: 1 puts one ray through each cube
    /// of an axis-aligned view; 0.5 doubles the picture's resolution.
    #[arg(long, default_value_t = 1.0)]
    pub ray_spacing: f64,
    /// `--method nearest`: sub-cubes per axis whose centres are moved (1 = the cube centres).
    #[arg(long, default_value_t = 1)]
    pub oversample: usize,
    /// A light apart from the eye: direction x,y,z from the volume toward the light (lattice
    /// i, j, k axes). Particles scatter once toward the eye; obstacles cast shadows.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vector, allow_hyphen_values = true)]
    pub light: Option<DVec3>,
    /// Phase function of the scattering under --light (default isotropic; `hg` with --g).
    #[arg(long, value_enum)]
    pub phase: Option<PhaseArg>,
    /// Henyey–Greenstein asymmetry g (−1 < g < 1; > 0 forward); implies --phase hg.
    #[arg(long, allow_hyphen_values = true)]
    pub g: Option<f64>,
}

/// Rotated-view method.
#[derive(Debug, Clone, Copy, ValueEnum, Default, PartialEq, Eq)]
pub enum MethodArg {
    /// Shear-warp when its accuracy bound against exact holds for the view, else exact.
    #[default]
    Auto,
    /// 3-D DDA through the original lattice.
    Exact,
    /// Nearest cell of a view-aligned lattice.
    Nearest,
    /// Sheared slices along the principal axis composited front to back, the image warped.
    ShearWarp,
}

impl MethodArg {
    /// The renderer's method; `None` for `auto` (resolved for each volume).
    pub fn method(self) -> Option<Method> {
        match self {
            Self::Auto => None,
            Self::Exact => Some(Method::Exact),
            Self::Nearest => Some(Method::Nearest),
            Self::ShearWarp => Some(Method::ShearWarp),
        }
    }
}

/// Phase function.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum PhaseArg {
    /// p = 1/4π.
    Isotropic,
    /// Henyey–Greenstein (needs --g, default 0).
    Hg,
}

fn numbers(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|_| format!("{s:?}: expected comma-separated numbers"))
        .and_then(|v| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(v)
            } else {
                Err(format!("{s:?}: numbers must be finite"))
            }
        })
}

fn parse_rotation(s: &str) -> Result<Rotation, String> {
    let v = numbers(s)?;
    match v.as_slice() {
        [yaw, pitch] => Ok(Rotation {
            yaw: *yaw,
            pitch: *pitch,
            roll: 0.0,
        }),
        [yaw, pitch, roll] => Ok(Rotation {
            yaw: *yaw,
            pitch: *pitch,
            roll: *roll,
        }),
        _ => Err(format!(
            "{s:?}: expected YAW,PITCH or YAW,PITCH,ROLL in degrees"
        )),
    }
}

fn parse_vector(s: &str) -> Result<DVec3, String> {
    let v = numbers(s)?;
    match v.as_slice() {
        [x, y, z] if (x * x + y * y + z * z) > 0.0 => Ok(DVec3::new(*x, *y, *z)),
        [_, _, _] => Err(format!("{s:?}: the direction must not be zero")),
        _ => Err(format!("{s:?}: expected three numbers X,Y,Z")),
    }
}

impl ViewFlags {
    /// The view these flags ask for, with the obstacle normals `--normals` gives
    /// (`volume::view_choice`, which checks it); `--spacing file` stands as (1, 1, 1) until
    /// the job reads the input's own spacing.
    pub fn choice(&self, normals: Option<Normals>) -> anyhow::Result<ViewChoice> {
        let spacing = match self.spacing.as_deref() {
            None => None,
            Some("file") => Some(DVec3::ONE),
            Some(s) => {
                let v = numbers(s).map_err(anyhow::Error::msg)?;
                match v.as_slice() {
                    [x, y, z] if *x > 0.0 && *y > 0.0 && *z > 0.0 => Some(DVec3::new(*x, *y, *z)),
                    _ => {
                        bail!("--spacing {s:?}: expected three positive numbers SX,SY,SZ or `file`")
                    }
                }
            }
        };
        Ok(ViewChoice {
            rotate: self.rotate,
            view_dir: self.view_dir,
            method: self.method.method(),
            spacing,
            ray_spacing: self.ray_spacing,
            oversample: self.oversample,
            light: self.light,
            phase: self.phase.map(|p| match p {
                PhaseArg::Isotropic => PhaseChoice::Isotropic,
                PhaseArg::Hg => PhaseChoice::HenyeyGreenstein,
            }),
            g: self.g,
            normals,
        })
    }
}
