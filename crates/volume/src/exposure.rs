//! `--exposure auto` and the picture's grey-level diagnostics (issue 24).
//!
//! Every display unit's particle intensity I·R grows with the density scale s: along a column
//! R = 1 − Π(1 − R(Nₖ)) (Eq. 3.3 makes R + T = 1 per cube, so a column transmits the product)
//! and every R(Nₖ) grows with Nₖ = ⌊s·Dₖ/a⌋. So the brightness percentile
//!
//! ```text
//! L(s) = the [`EXPOSURE_PERCENTILE`]-th percentile of the particle intensities
//! ```
//!
//! is a non-decreasing function of s, and [`auto_exposure`] finds by bisection on log₂ s the
//! smallest s with L(s) ≥ [`EXPOSURE_TARGET`]·L(∞), where L(∞) is L at a scale that saturates
//! every cube ([`SATURATING_PLANES`] planes in the densest cube). The brightest display units
//! then sit near the brightest the data can give while at most 100 − [`EXPOSURE_PERCENTILE`]
//! per cent of them are brighter. The result is rounded to 4 significant digits, so that
//! `--density-scale S` printed in the summary reproduces the run exactly.
//!
//! [`GreyDiagnostics`] counts the grey levels a picture uses and the share of display units at
//! full white, for the warnings of `tunnelvis volume` (fewer than [`FEW_LEVELS`] levels, more
//! than [`SATURATED_SHARE`] saturated).

use crate::error::VolumeError;
use crate::render::Rendering;
use crate::transfer::round_significant;

/// Percentile of the particle intensities that `--exposure auto` brings near full.
pub const EXPOSURE_PERCENTILE: f64 = 99.0;
/// The share of L(∞) that percentile is brought to.
pub const EXPOSURE_TARGET: f64 = 0.9;
/// Planes in the densest cube at the scale that stands for s = ∞.
pub const SATURATING_PLANES: f64 = 1e7;
/// Bisection steps on log₂ s (the bracket is 2⁻⁴…2²⁴ times the one-plane scale).
pub const EXPOSURE_STEPS: usize = 16;
/// Fewer grey levels than this in a picture draws a warning.
pub const FEW_LEVELS: usize = 16;
/// More than this share of display units at grey 255 draws a warning.
pub const SATURATED_SHARE: f64 = 0.25;

/// The p-th percentile (nearest rank) of the finite particle intensities.
fn particle_percentile(rendering: &Rendering, p: f64) -> f64 {
    let mut v: Vec<f64> = rendering
        .particles
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_unstable_by(f64::total_cmp);
    let last = v.len() - 1;
    v[(((p / 100.0) * last as f64).round() as usize).min(last)]
}

/// The chosen exposure: the density scale and what it reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exposure {
    /// s, for `--density-scale`.
    pub density_scale: f64,
    /// L(s) reached, in grey levels.
    pub level: f64,
    /// L(∞), the brightest the percentile can be.
    pub ceiling: f64,
}

/// `--exposure auto`: the smallest density scale s (4 significant digits) whose particle
/// brightness percentile reaches [`EXPOSURE_TARGET`] of its ceiling. `max_density` is the
/// largest finite density of the volume (after any window) and `approx` the readings' a;
/// `render(s)` renders the job's view at density scale s. Runs [`EXPOSURE_STEPS`] + 2 renders.
pub fn auto_exposure(
    max_density: f64,
    approx: f64,
    render: &mut dyn FnMut(f64) -> Result<Rendering, VolumeError>,
) -> Result<Exposure, VolumeError> {
    if !(max_density.is_finite() && max_density > 0.0) {
        return Err(VolumeError::Picture(
            "--exposure auto: the volume has no positive density to expose (after --window)".into(),
        ));
    }
    let one_plane = approx / max_density;
    let level = |s: f64, render: &mut dyn FnMut(f64) -> Result<Rendering, VolumeError>| {
        render(s).map(|r| particle_percentile(&r, EXPOSURE_PERCENTILE))
    };
    let ceiling = level(one_plane * SATURATING_PLANES, render)?;
    if ceiling <= 0.0 {
        return Err(VolumeError::Picture(
            "--exposure auto: no display unit shows any particle at any scale".into(),
        ));
    }
    let target = EXPOSURE_TARGET * ceiling;
    let (mut lo, mut hi) = (-4.0f64, 24.0f64);
    for _ in 0..EXPOSURE_STEPS {
        let mid = 0.5 * (lo + hi);
        if level(one_plane * mid.exp2(), render)? >= target {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let density_scale = round_significant(one_plane * hi.exp2(), 4);
    Ok(Exposure {
        density_scale,
        level: level(density_scale, render)?,
        ceiling,
    })
}

/// What a picture's grey levels say about its exposure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GreyDiagnostics {
    /// Distinct grey levels used.
    pub levels: usize,
    /// Share of display units at grey 255.
    pub saturated: f64,
}

impl GreyDiagnostics {
    /// Count the levels of a picture's grey levels.
    pub fn of_levels(levels: &[u8]) -> Self {
        let mut seen = [false; 256];
        let mut white = 0usize;
        for &l in levels {
            seen[l as usize] = true;
            white += usize::from(l == 255);
        }
        Self {
            levels: seen.iter().filter(|&&s| s).count(),
            saturated: white as f64 / levels.len().max(1) as f64,
        }
    }

    /// The warnings `tunnelvis volume` prints for this picture (none when it is well exposed).
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.levels < FEW_LEVELS {
            out.push(format!(
                "the picture uses only {} grey level{}; try --window auto and --exposure auto (or a larger --density-scale)",
                self.levels,
                if self.levels == 1 { "" } else { "s" }
            ));
        }
        if self.saturated > SATURATED_SHARE {
            out.push(format!(
                "{:.0}% of the display units are saturated white; try --window auto and --exposure auto (or a smaller --density-scale)",
                100.0 * self.saturated
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{RenderOptions, render_volume};
    use formats::{Dims, Volume};

    #[test]
    fn diagnostics_count_levels_and_white() {
        let d = GreyDiagnostics::of_levels(&[0, 0, 255, 255, 255, 7]);
        assert_eq!(d.levels, 3);
        assert_eq!(d.saturated, 0.5);
        assert_eq!(d.warnings().len(), 2);
        let good: Vec<u8> = (0..=200).collect();
        assert!(GreyDiagnostics::of_levels(&good).warnings().is_empty());
    }

    #[test]
    fn auto_exposure_brings_the_bright_units_near_their_ceiling() {
        // a ramp of densities 0…1 along i, 40 cubes deep
        let dims = Dims::new(64, 4, 40).unwrap();
        let data = (0..dims.len())
            .map(|n| (n % 64) as f32 / 63.0)
            .collect::<Vec<_>>();
        let vol = Volume::new(dims, data).unwrap();
        let mut render = |s: f64| {
            let mut o = RenderOptions::default();
            o.readings.density_scale = s;
            render_volume(&vol, &o)
        };
        let e = auto_exposure(1.0, 1.0, &mut render).unwrap();
        assert!(e.level >= EXPOSURE_TARGET * e.ceiling * 0.999, "{e:?}");
        // a tenth less scale falls short of the target: s is the smallest that reaches it
        let below = render(e.density_scale * 0.9).unwrap();
        assert!(particle_percentile(&below, EXPOSURE_PERCENTILE) < EXPOSURE_TARGET * e.ceiling);
    }
}
