//! Issue 24's `--color-by ARRAY`: the smoke tinted by a second scalar C of the same lattice.
//!
//! Each channel c ∈ {R, G, B} follows Eq. 3.1–3.3 with the reflection coefficient of a cube
//! scaled by that channel of the palette colour at the cube's value of C:
//!
//! ```text
//! α_c(voxel) = α · p_c(t),   t = clamp((C − LO)/(HI − LO), 0, 1),   p_c ∈ [0, 1]
//! R_c = (1 − (1 − α_c)^{2N}) / (2 − α_c),   Iₜ,c = Iₜ,c − I·R_c   (Eq. 3.2, 3.3 per channel)
//! ```
//!
//! N still comes from the density (the window, `--density-scale`, Eq. 3.1), and the obstacle is
//! shaded by Torrance–Sparrow (Ch. 4) with the light each channel transmits to it. The palette
//! is read at the nearest of its 256 levels, q = round(255·t) (the levels the colour bar and
//! `--palette` show).
//!
//! ## One grey render per channel
//! A cube of α_c is drawn as a cube of the job's α holding x_c planes, a real plane count of
//! the closed form (reading A5's fractional rule); [`channel_volumes`] writes x_c for every cube
//! (+∞ stays an obstacle), and every renderer then draws channel c as a grey picture of that
//! volume with [`channel_readings`] (fractional planes, s = a = 1, the job's α): the axis view,
//! shear-warp, `exact`, `nearest` and a separate light all tint through the same code.
//!
//! * **Axis view** (every path one cube edge): x_c gives the same R, so each channel is
//!   Eq. 3.1–3.3 with α_c exactly (to the f32 rounding of x_c) — [`channel_planes`]:
//!
//!   ```text
//!   R(x, α) = R(N, α_c)  ⇔  x_c = ln(1 − (2 − α)·R(N, α_c)) / (2·ln(1 − α))
//!   ```
//!
//! * **Turned views** (a path of ℓ edges reflects R(N·ℓ, α_c) in the model): R-matching
//!   saturates in x and is far off at short paths, so the exponent is matched instead,
//!   x_c = N·ln(1 − α_c)/ln(1 − α) ([`channel_planes_turned`]): then (1 − α)^{2x_c·ℓ} =
//!   (1 − α_c)^{2N·ℓ} on every path and R(x_c·ℓ, α) = R(N·ℓ, α_c)·(2 − α_c)/(2 − α), within
//!   a relative α(1 − p_c)/(2 − α) ≤ 0.25 % (α = 0.005) of the model for every N and ℓ, exact at
//!   p_c = 0 and 1 (tested in `tests`).
//!
//! Both give 0 ≤ x_c ≤ N, x_c = N at p_c = 1 and 0 at p_c = 0.
//!
//! The three renders hold the three channel volumes (one f32 per voxel each) besides the
//! density and C in memory. Reading A3 (`--return-attenuation`) is refused: its
//! back-transmittance (1 − α)^{x_c} is not (1 − α_c)^N.

use formats::source::{Dims, Volume};
use rayon::prelude::*;
use scene::palette::Palette;

use crate::error::VolumeError;
use crate::model::{PlaneCount, ReportReadings};

/// The palette `--color-by` uses when no `--palette` is given: red high, blue low (the
/// report's §2.3 convention, ColorBrewer RdBu reversed).
pub const DEFAULT_PALETTE: Palette = scene::palette::DIVERGING;

/// What colours the smoke: C's name (for the colour bar and the summary), the palette and the
/// range of C that maps onto it.
#[derive(Debug, Clone, PartialEq)]
pub struct ColorBy {
    /// The array's name (`--color-by ARRAY`; a raw file's path).
    pub name: String,
    /// The palette (`--palette`, else [`DEFAULT_PALETTE`]).
    pub palette: Palette,
    /// `--color-range LO:HI`; `None`: min–max of C over the non-obstacle voxels.
    pub range: Option<(f64, f64)>,
}

/// The flag that reproduces a range: `--color-range LO:HI`.
pub fn range_flag(range: (f64, f64)) -> String {
    format!("--color-range {}:{}", range.0, range.1)
}

/// The readings a channel volume is rendered with: the job's, with fractional plane counts
/// and s = a = 1, so that a cube's plane count is its sample x_c.
pub fn channel_readings(readings: &ReportReadings) -> ReportReadings {
    ReportReadings {
        planes: PlaneCount::Fractional,
        density_scale: 1.0,
        approx: 1.0,
        ..*readings
    }
}

/// Refuse the readings `--color-by` cannot tint exactly (reading A3).
pub fn check_readings(readings: &ReportReadings) -> Result<(), VolumeError> {
    if readings.return_attenuation {
        return Err(VolumeError::Request(
            "--return-attenuation with --color-by: the back-transmittance (1 − α_c)^N of a tinted channel is not available; leave one of them out".into(),
        ));
    }
    Ok(())
}

/// Min–max of C over the voxels whose density is not an obstacle (+∞); an error when there is
/// none, or C is constant there and no range is given (`--color-range` then chooses).
pub fn value_range(density: &Volume, values: &[f32]) -> Result<(f64, f64), VolumeError> {
    let (lo, hi) = density
        .data()
        .par_iter()
        .zip(values.par_iter())
        .filter(|(d, c)| **d != f32::INFINITY && c.is_finite())
        .map(|(_, &c)| (c, c))
        .reduce(
            || (f32::INFINITY, f32::NEG_INFINITY),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        );
    if lo > hi {
        return Err(VolumeError::Picture(
            "--color-by: every voxel is an obstacle; there is no value to colour by".into(),
        ));
    }
    Ok((f64::from(lo), f64::from(hi)))
}

/// Per palette level q: p_c(q/255) for each channel, in [0, 1].
fn palette_levels(palette: &Palette) -> Vec<[f64; 3]> {
    (0..256)
        .map(|q| {
            let c = palette.at(q as f64 / 255.0);
            [c.r, c.g, c.b].map(|v| f64::from(v) / 255.0)
        })
        .collect()
}

/// x_c, the plane count with the job's α that reflects what N planes of α_c = α·p reflect
/// (the module docs): ln(1 − (2 − α)·R(N, α_c)) / (2·ln(1 − α)), clamped to [0, N].
pub fn channel_planes(alpha: f64, p: f64, planes: f64) -> f64 {
    if planes.is_nan() || planes <= 0.0 || p.is_nan() || p <= 0.0 {
        return 0.0;
    }
    if p >= 1.0 {
        return planes;
    }
    let alpha_c = alpha * p;
    let reflected = -(2.0 * planes * (-alpha_c).ln_1p()).exp_m1() / (2.0 - alpha_c);
    let y = 1.0 - (2.0 - alpha) * reflected;
    if y.is_nan() || y <= 0.0 {
        return planes;
    }
    (y.ln() / (2.0 * (-alpha).ln_1p())).clamp(0.0, planes)
}

/// x_c of a turned view (the module docs): N·ln(1 − α·p)/ln(1 − α), the exponent of every
/// path matched.
pub fn channel_planes_turned(alpha: f64, p: f64, planes: f64) -> f64 {
    if planes.is_nan() || planes <= 0.0 || p.is_nan() || p <= 0.0 {
        return 0.0;
    }
    if p >= 1.0 {
        return planes;
    }
    (planes * ((-alpha * p).ln_1p() / (-alpha).ln_1p())).clamp(0.0, planes)
}

/// The palette level of C: round(255·clamp((C − LO)/(HI − LO), 0, 1)); the middle level for
/// an empty range (LO = HI).
#[inline]
fn level(c: f32, lo: f64, inv_span: f64) -> usize {
    let t = if inv_span.is_finite() {
        (f64::from(c) - lo) * inv_span
    } else {
        0.5
    };
    (t.clamp(0.0, 1.0) * 255.0).round() as usize
}

/// The three channel volumes of the module docs: x_c for every cube of `density` (the windowed
/// density the job renders) tinted by `values` (C, on the same lattice) through `palette` over
/// `range`, for a turned view when `turned` ([`channel_planes_turned`], else
/// [`channel_planes`]); obstacle voxels stay +∞ in every channel.
pub fn channel_volumes(
    density: &Volume,
    values: &[f32],
    readings: &ReportReadings,
    palette: &Palette,
    range: (f64, f64),
    turned: bool,
) -> Result<[Volume; 3], VolumeError> {
    let dims: Dims = density.dims();
    if values.len() != dims.len() {
        return Err(VolumeError::Picture(format!(
            "--color-by: the array has {} values, the density {}×{}×{} = {}",
            values.len(),
            dims.nx,
            dims.ny,
            dims.nz,
            dims.len()
        )));
    }
    let levels = palette_levels(palette);
    let (lo, hi) = range;
    let inv_span = 1.0 / (hi - lo);
    let per_density = readings.density_scale / readings.approx;
    let floor = readings.planes == PlaneCount::Floor;
    let alpha = readings.alpha;
    let rule = if turned {
        channel_planes_turned
    } else {
        channel_planes
    };
    let mut channels = [
        vec![0.0f32; dims.len()],
        vec![0.0f32; dims.len()],
        vec![0.0f32; dims.len()],
    ];
    let [r, g, b] = &mut channels;
    let plane = dims.plane_len();
    r.par_chunks_mut(plane)
        .zip(g.par_chunks_mut(plane))
        .zip(b.par_chunks_mut(plane))
        .zip(density.data().par_chunks(plane))
        .zip(values.par_chunks(plane))
        .for_each(|((((r, g), b), d), c)| {
            for n in 0..d.len() {
                if d[n] == f32::INFINITY {
                    (r[n], g[n], b[n]) = (f32::INFINITY, f32::INFINITY, f32::INFINITY);
                    continue;
                }
                let x = f64::from(d[n]) * per_density;
                let planes = if floor { x.floor() } else { x };
                if planes.is_nan() || planes <= 0.0 {
                    continue;
                }
                let p = &levels[level(c[n], lo, inv_span)];
                r[n] = rule(alpha, p[0], planes) as f32;
                g[n] = rule(alpha, p[1], planes) as f32;
                b[n] = rule(alpha, p[2], planes) as f32;
            }
        });
    let [r, g, b] = channels;
    Ok([
        Volume::new(dims, r)?,
        Volume::new(dims, g)?,
        Volume::new(dims, b)?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::cube_reflectance;

    #[test]
    fn channel_planes_reflect_what_the_tinted_cube_reflects() {
        let alpha = 0.005;
        for &n in &[1.0, 2.0, 7.0, 100.0, 1000.0, 5000.0, 1e6] {
            for &p in &[0.0, 0.01, 0.2, 0.5, 0.77, 0.999, 1.0] {
                let x = channel_planes(alpha, p, n);
                assert!((0.0..=n).contains(&x), "{n} {p} {x}");
                let want = cube_reflectance(alpha * p, n);
                let got = cube_reflectance(alpha, x);
                assert!(
                    (got - want).abs() <= 1e-12 * want.max(1e-300) + 1e-300,
                    "N {n} p {p}: R {got} vs {want}"
                );
            }
        }
        assert_eq!(channel_planes(alpha, 1.0, 37.0), 37.0);
        assert_eq!(channel_planes(alpha, 0.0, 37.0), 0.0);
    }

    #[test]
    fn turned_paths_are_within_the_stated_relative_bound() {
        // R(x_c·ℓ, α) against the model's R(N·ℓ, α_c), for paths of 0…√3 cube edges
        let alpha = 0.005;
        let bound = alpha / (2.0 - alpha) * (1.0 + 1e-9);
        let mut worst: f64 = 0.0;
        for &n in &[1.0, 3.0, 40.0, 400.0, 4000.0, 40000.0] {
            for &p in &[0.05, 0.3, 0.6, 0.9] {
                let x = channel_planes_turned(alpha, p, n);
                for l in [0.1, 0.5, 1.0, 1.2, 1.5, 3f64.sqrt()] {
                    let got = cube_reflectance(alpha, x * l);
                    let want = cube_reflectance(alpha * p, n * l);
                    worst = worst.max((got - want).abs() / want);
                }
            }
        }
        assert!(worst <= bound, "worst relative error {worst} > {bound}");
        assert!(worst > bound / 10.0, "the bound is not loose: {worst}");
    }

    #[test]
    fn ranges_skip_obstacles_and_levels_clamp() {
        let dims = Dims::new(4, 1, 1).unwrap();
        let density = Volume::new(dims, vec![1.0, f32::INFINITY, 2.0, 0.0]).unwrap();
        let values = [-3.0, 100.0, 5.0, 1.0];
        assert_eq!(value_range(&density, &values).unwrap(), (-3.0, 5.0));
        assert_eq!(level(-3.0, -3.0, 1.0 / 8.0), 0);
        assert_eq!(level(5.0, -3.0, 1.0 / 8.0), 255);
        assert_eq!(level(99.0, -3.0, 1.0 / 8.0), 255);
        assert_eq!(level(1.0, 1.0, f64::INFINITY), 128);
        let solid = Volume::new(dims, vec![f32::INFINITY; 4]).unwrap();
        assert!(value_range(&solid, &values).is_err());
    }
}
