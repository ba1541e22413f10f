//! The transfer window of issue 24: which band of densities becomes visible smoke.
//!
//! Real CFD densities seldom start at zero (the combustor's run 0.198–0.71): Eq. 3.1 then
//! turns the background into a uniform haze that no `--density-scale` removes. The window maps
//! every density D to
//!
//! ```text
//! D′ = clamp((D − LO)/(HI − LO), 0, 1)
//! ```
//!
//! before Eq. 3.1, which then counts N = ⌊s·D′/a⌋ planes (s = `--density-scale`). Obstacle
//! voxels (+∞) stay obstacles. The map is computed in f64 and rounded once to f32, so a field
//! of integers plus an integer background B under the window B:B+M with M a power of two gives
//! exactly field/M (the acceptance test of issue 24).
//!
//! [`auto_window`] picks LO and HI from percentiles of the non-obstacle, non-zero samples
//! ([`AUTO_LOW_PERCENTILE`], [`AUTO_HIGH_PERCENTILE`]); zero samples are left out because they
//! are "nothing there" (outside a resampled grid, clean air), not a background level. The
//! values are rounded to [`AUTO_DIGITS`] significant digits, so that the printed flag
//! reproduces the run exactly.

use crate::error::VolumeError;
use formats::FormatError;
use formats::source::{Dims, PlaneSource, Volume};

/// Percentile of the non-empty samples that becomes LO under `--window auto`.
pub const AUTO_LOW_PERCENTILE: f64 = 1.0;
/// Percentile of the non-empty samples that becomes HI under `--window auto`.
pub const AUTO_HIGH_PERCENTILE: f64 = 99.9;
/// Significant digits of the automatically chosen LO, HI (and exposure).
pub const AUTO_DIGITS: i32 = 4;
/// At most this many samples (evenly strided) are sorted for the percentiles.
pub const AUTO_MAX_SAMPLES: usize = 1 << 22;

/// The window LO:HI of densities that map onto 0…1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Densities at or below LO become 0.
    pub lo: f64,
    /// Densities at or above HI become 1.
    pub hi: f64,
}

impl Window {
    /// A window with finite LO < HI.
    pub fn new(lo: f64, hi: f64) -> Result<Self, VolumeError> {
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(VolumeError::Picture(format!(
                "--window {lo}:{hi}: expected finite LO < HI"
            )));
        }
        Ok(Self { lo, hi })
    }

    /// D′ = clamp((D − LO)/(HI − LO), 0, 1); +∞ (an obstacle) stays +∞.
    #[inline]
    pub fn apply(&self, density: f32) -> f32 {
        if density == f32::INFINITY {
            return density;
        }
        ((density as f64 - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0) as f32
    }

    /// [`Window::apply`] to every sample of a plane.
    pub fn apply_plane(&self, plane: &mut [f32]) {
        for d in plane {
            *d = self.apply(*d);
        }
    }

    /// The windowed copy of a volume (obstacles kept).
    pub fn apply_volume(&self, volume: &Volume) -> Result<Volume, VolumeError> {
        let data = volume.data().iter().map(|&d| self.apply(d)).collect();
        Ok(Volume::new(volume.dims(), data)?)
    }

    /// The flag that reproduces this window: `--window LO:HI`.
    pub fn flag(&self) -> String {
        format!("--window {}:{}", self.lo, self.hi)
    }
}

/// A plane source seen through a [`Window`] (streamed: one plane at a time).
pub struct Windowed<S> {
    inner: S,
    window: Window,
}

impl<S: PlaneSource> Windowed<S> {
    /// `inner` with every density mapped by `window`.
    pub fn new(inner: S, window: Window) -> Self {
        Self { inner, window }
    }
}

impl<S: PlaneSource> PlaneSource for Windowed<S> {
    fn dims(&self) -> Dims {
        self.inner.dims()
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        self.inner.read_plane(k, out)?;
        self.window.apply_plane(out);
        Ok(())
    }
}

/// `x` rounded to `digits` significant decimal digits (0 and non-finite values unchanged).
pub fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let magnitude = x.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits - 1 - magnitude);
    let rounded = (x * scale).round() / scale;
    // round trip through the decimal text, so that the printed flag parses to this value
    format!("{rounded}").parse().unwrap_or(rounded)
}

/// The p-th percentile (0–100) of sorted samples, nearest rank.
fn percentile(sorted: &[f32], p: f64) -> f64 {
    let last = sorted.len() - 1;
    let rank = ((p / 100.0) * last as f64).round() as usize;
    sorted[rank.min(last)] as f64
}

/// `--window auto`: LO and HI from the [`AUTO_LOW_PERCENTILE`] and [`AUTO_HIGH_PERCENTILE`]
/// of the volume's non-obstacle, non-zero samples (at most [`AUTO_MAX_SAMPLES`] of them, evenly
/// strided), rounded to [`AUTO_DIGITS`] significant digits. An error when the volume has no
/// such sample, or they are all equal (nothing to window).
pub fn auto_window(volume: &Volume) -> Result<Window, VolumeError> {
    let data = volume.data();
    let stride = data.len().div_ceil(AUTO_MAX_SAMPLES).max(1);
    let mut kept: Vec<f32> = data
        .iter()
        .step_by(stride)
        .copied()
        .filter(|&d| d != 0.0 && d.is_finite())
        .collect();
    if kept.is_empty() {
        return Err(VolumeError::Picture(
            "--window auto: the volume has no non-zero density outside its obstacles".into(),
        ));
    }
    kept.sort_unstable_by(f32::total_cmp);
    let lo = round_significant(percentile(&kept, AUTO_LOW_PERCENTILE), AUTO_DIGITS);
    let mut hi = round_significant(percentile(&kept, AUTO_HIGH_PERCENTILE), AUTO_DIGITS);
    if hi <= lo {
        hi = round_significant(kept[kept.len() - 1] as f64, AUTO_DIGITS);
    }
    if hi <= lo {
        return Err(VolumeError::Picture(format!(
            "--window auto: every non-zero density is {lo}; give --window LO:HI or leave the window out"
        )));
    }
    Window::new(lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_maps_and_clamps_and_keeps_obstacles() {
        let w = Window::new(2.0, 6.0).unwrap();
        assert_eq!(w.apply(1.0), 0.0);
        assert_eq!(w.apply(4.0), 0.5);
        assert_eq!(w.apply(9.0), 1.0);
        assert_eq!(w.apply(f32::INFINITY), f32::INFINITY);
        assert!(Window::new(1.0, 1.0).is_err());
        assert!(Window::new(f64::NAN, 1.0).is_err());
    }

    #[test]
    fn rounding_keeps_four_digits_and_prints_back() {
        assert_eq!(round_significant(0.198_213_7, 4), 0.1982);
        assert_eq!(round_significant(12_345.6, 4), 12_350.0);
        assert_eq!(round_significant(-0.0012346, 4), -0.001235);
        let x = round_significant(0.710_003_3, 4);
        assert_eq!(format!("{x}").parse::<f64>().unwrap(), x);
    }

    #[test]
    fn auto_window_takes_percentiles_of_non_empty_samples() {
        // 1000 samples 1..=1000 besides zeros and obstacles
        let mut data: Vec<f32> = (1..=1000).map(|v| v as f32).collect();
        data.extend([0.0; 500]);
        data.extend([f32::INFINITY; 100]);
        let vol = Volume::new(Dims::new(16, 10, 10).unwrap(), data).unwrap();
        let w = auto_window(&vol).unwrap();
        assert_eq!(w.lo, 11.0); // rank round(0.01·999) = 10 → sample 11
        assert_eq!(w.hi, 999.0); // rank round(0.999·999) = 998 → 999
        let empty = Volume::new(Dims::new(2, 2, 2).unwrap(), vec![0.0; 8]).unwrap();
        assert!(auto_window(&empty).is_err());
    }
}
