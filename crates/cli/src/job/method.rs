//! Which renderer draws a rotated view (`--method auto|exact|nearest|shear-warp`): `auto`, the
//! default, runs shear-warp when its tested accuracy bound against `exact` holds for the view
//! (`volume::shear_warp::bound_holds`: the intermediate image at least as fine as the display)
//! and `exact` otherwise; the summary line names the method that ran.

use anyhow::Context;
use formats::{Dims, PlaneSource};
use volume::render::Rendering;
use volume::rotated::{MarchStats, Method, RotatedOptions, render_rotated_with_stats};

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
    ) -> anyhow::Result<RotatedOptions> {
        if self.auto {
            options.method = volume::shear_warp::auto_method(dims, &options)?;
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

/// Render the rotated / lit view `options` of `source` by its method: shear-warp streams the
/// planes when its principal axis is k and the light is at the eye (else reads the volume);
/// `exact` and `nearest` need every plane in memory.
pub fn render_rotated(
    source: &mut dyn PlaneSource,
    options: &RotatedOptions,
) -> anyhow::Result<(Rendering, MarchStats)> {
    if options.method == Method::ShearWarp {
        let (rendering, stats) = volume::shear_warp::render_shear_warp_source(source, options)
            .context("rotated view")?;
        return Ok((rendering, stats.march()));
    }
    // rotated rays need random access: every plane in memory
    let vol = formats::Volume::read_from(source)?;
    render_rotated_with_stats(&vol, options).context("rotated view")
}
