//! Which renderer draws a rotated view (`--method auto|exact|nearest|shear-warp`): `auto`, the
//! default, runs shear-warp when its tested accuracy bound against `exact` holds for the view
//! ([`crate::shear_warp::bound_holds`]: the intermediate image at least as fine as the display)
//! and `exact` otherwise; the summary line names the method that ran.

use formats::{Dims, PlaneSource};

use crate::VolumeError;
use crate::render::Rendering;
use crate::rotated::{MarchStats, Method, RotatedOptions, render_rotated_with_stats};

/// The shear-warp choices of a rotated view (kept apart from the other view options).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ShearWarpOptions {
    /// `--method auto`: choose shear-warp or exact for each volume's view.
    pub auto: bool,
}

impl ShearWarpOptions {
    /// `options` with the method `--method auto` chooses for a `dims` lattice (unchanged when
    /// a method was named).
    pub fn resolve(
        &self,
        dims: Dims,
        mut options: RotatedOptions,
    ) -> Result<RotatedOptions, VolumeError> {
        if self.auto {
            options.method = crate::shear_warp::auto_method(dims, &options)?;
        }
        Ok(options)
    }

    /// The method as the summary line names it: `shear-warp`, or `shear-warp (auto)` when
    /// `--method auto` chose it.
    pub fn label(&self, method: Method) -> String {
        let name = method_name(method);
        if self.auto {
            format!("{name} (auto)")
        } else {
            name.to_string()
        }
    }
}

/// The method's name on the command line.
pub fn method_name(method: Method) -> &'static str {
    match method {
        Method::Exact => "exact",
        Method::Nearest => "nearest",
        Method::ShearWarp => "shear-warp",
    }
}

/// The method named on the command line (`exact`, `nearest`, `shear-warp`); `None` for any
/// other name (`auto` is [`ShearWarpOptions::auto`], not a method).
pub fn method_by_name(name: &str) -> Option<Method> {
    [Method::Exact, Method::Nearest, Method::ShearWarp]
        .into_iter()
        .find(|&m| method_name(m) == name)
}

/// Render the rotated / lit view `options` of `source` by its method: shear-warp streams the
/// planes when its principal axis is k and the light is at the eye (else reads the volume);
/// `exact` and `nearest` need every plane in memory. A renderer's refusal is wrapped as
/// [`VolumeError::RotatedView`].
pub fn render_rotated(
    source: &mut dyn PlaneSource,
    options: &RotatedOptions,
) -> Result<(Rendering, MarchStats), VolumeError> {
    if options.method == Method::ShearWarp {
        let (rendering, stats) = crate::shear_warp::render_shear_warp_source(source, options)
            .map_err(VolumeError::rotated_view)?;
        return Ok((rendering, stats.march()));
    }
    // rotated rays need random access: every plane in memory
    let vol = formats::Volume::read_from(source)?;
    render_rotated_with_stats(&vol, options).map_err(VolumeError::rotated_view)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for m in [Method::Exact, Method::Nearest, Method::ShearWarp] {
            assert_eq!(method_by_name(method_name(m)), Some(m));
        }
        assert_eq!(method_by_name("auto"), None);
        let auto = ShearWarpOptions { auto: true };
        assert_eq!(auto.label(Method::ShearWarp), "shear-warp (auto)");
        assert_eq!(ShearWarpOptions::default().label(Method::Exact), "exact");
    }
}
