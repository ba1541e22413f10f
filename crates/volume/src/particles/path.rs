//! The optics of a path of ℓ cube edges through a cube (report Ch. 5.2's rotated views and
//! the light field of a separate source): a cube of density D holds N = ⌊s·D/a⌋ planes
//! (Eq. 3.1; N = s·D/a with the fractional reading A5) spread through its volume, so a path
//! of ℓ cube edges crosses N·ℓ of them and reflects R(N·ℓ) = (1 − (1−α)^{2Nℓ})/(2 − α), the
//! closed form of Eq. 3.2 at a real plane count, dimming what passes back by (1−α)^{N·ℓ}. At
//! ℓ = 1 both are the report's table ([`CubeOptics`]) exactly; off it [`PathOptics::path`]
//! evaluates the closed form with [`crate::fast_exp`] within [`PATH_RELATIVE_TOLERANCE`].

use super::CubeOptics;
use crate::fast_exp::ExpTable;
use crate::model::{PlaneCount, ReportReadings};

/// R and B for a path of ℓ cube edges through a cube, by the plane rule of the module docs.
#[derive(Debug, Clone)]
pub struct PathOptics {
    optics: CubeOptics,
    /// ℓ, in cube edges (1 uses the report's table).
    length: f64,
    planes_per_density: f64,
    floor: bool,
    /// ln(1−α).
    log_keep: f64,
    /// 2 − α.
    denominator: f64,
    /// −1/(2 − α).
    minus_inv_denominator: f64,
    /// e^x and e^x − 1 for the off-table path lengths.
    exp: ExpTable,
}

impl PathOptics {
    /// Optics for paths of `length` cube edges under `readings`.
    pub fn new(readings: &ReportReadings, length: f64) -> Self {
        Self {
            optics: CubeOptics::new(readings),
            length,
            planes_per_density: readings.density_scale / readings.approx,
            floor: readings.planes == PlaneCount::Floor,
            log_keep: (-readings.alpha).ln_1p(),
            denominator: 2.0 - readings.alpha,
            minus_inv_denominator: -1.0 / (2.0 - readings.alpha),
            exp: ExpTable::new(),
        }
    }

    /// The report's table of this optics (ℓ = 1).
    pub fn table(&self) -> &CubeOptics {
        &self.optics
    }

    /// ℓ of this optics, in cube edges.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// N: planes in a cube of density `d` (⌊s·D/a⌋ or s·D/a).
    #[inline]
    pub fn planes(&self, d: f32) -> f64 {
        let x = d as f64 * self.planes_per_density;
        if !self.floor {
            return x;
        }
        // ⌊x⌋ as `x as u64 as f64` gives it (0 for NaN and negatives, 2⁶⁴ above), through the
        // signed conversions, which are single instructions on x86-64 (the unsigned ones are
        // sequences); every f64 ≥ 2⁵² is already an integer.
        if (0.0..TWO_POW_52).contains(&x) {
            (x as i64) as f64
        } else if x >= TWO_POW_52 {
            x.min(TWO_POW_64)
        } else {
            0.0
        }
    }

    /// R(N·ℓ) for this optics' ℓ.
    #[inline]
    pub fn reflectance(&self, d: f32) -> f64 {
        self.reflectance_over(d, self.length)
    }

    /// R(N·ℓ) for a path of `length` cube edges (the table's R(N) at ℓ = 1).
    #[inline]
    pub fn reflectance_over(&self, d: f32, length: f64) -> f64 {
        if length == 1.0 {
            return self.optics.reflectance(d);
        }
        let planes = self.planes(d) * length;
        -(2.0 * planes * self.log_keep).exp_m1() / self.denominator
    }

    /// (R(N·ℓ), (1−α)^{N·ℓ}) for a cube of density `d` holding `planes` = [`Self::planes`]`(d)`
    /// planes, crossed over `length` cube edges: the rotated march's hot path. At ℓ = 1 both come
    /// from the report's table ([`CubeOptics`]) exactly; otherwise from [`crate::fast_exp`] with
    /// a multiplication by −1/(2 − α) for the division: relative error ≤
    /// [`PATH_RELATIVE_TOLERANCE`] against [`Self::reflectance_over`] and [`Self::back_over`]
    /// (the closed form through the library's `exp_m1`/`exp`). B is only computed when
    /// `with_back` (A3 or a separate light).
    #[inline(always)]
    pub fn path(&self, d: f32, planes: f64, length: f64, with_back: bool) -> (f64, f64) {
        if length == 1.0 {
            let back = if with_back {
                self.optics.back_transmittance(d)
            } else {
                1.0
            };
            return (self.optics.reflectance(d), back);
        }
        let x = self.path_exponent(planes, length);
        let r = self.reflectance_of_argument(2.0 * x);
        let back = if with_back { self.exp.exp(x) } else { 1.0 };
        (r, back)
    }

    /// N·ℓ·ln(1−α) for a cube holding `planes` = [`Self::planes`] planes crossed over `length`
    /// cube edges: ln B, and half the exponent of R.
    #[inline(always)]
    fn path_exponent(&self, planes: f64, length: f64) -> f64 {
        planes * length * self.log_keep
    }

    /// 2·N·ℓ·ln(1−α): the argument of the exponential in [`Self::path`]'s R off ℓ = 1.
    #[inline(always)]
    pub(crate) fn exp_argument(&self, planes: f64, length: f64) -> f64 {
        2.0 * self.path_exponent(planes, length)
    }

    /// R(N·ℓ) from [`Self::exp_argument`] off ℓ = 1 ([`Self::path`] evaluates R this way).
    #[inline(always)]
    pub(crate) fn reflectance_of_argument(&self, x: f64) -> f64 {
        self.exp.exp_m1(x) * self.minus_inv_denominator
    }

    /// (1−α)^{N·ℓ} for a path of `length` cube edges.
    #[inline]
    pub fn back_over(&self, d: f32, length: f64) -> f64 {
        if length == 1.0 {
            return self.optics.back_transmittance(d);
        }
        (self.planes(d) * length * self.log_keep).exp()
    }
}

/// 2⁵²: from here on every f64 is an integer.
const TWO_POW_52: f64 = 4_503_599_627_370_496.0;
/// 2⁶⁴: `as u64` saturates to 2⁶⁴ − 1, which rounds to this.
const TWO_POW_64: f64 = 18_446_744_073_709_551_616.0;

/// Relative error of [`PathOptics::path`] against the closed form: the fast exponential's
/// [`crate::fast_exp::EXPM1_RELATIVE_TOLERANCE`] plus one rounding of −1/(2 − α) and one of the
/// product (2⁻⁵³ each), and the library's own error (an ulp), rounded up.
pub const PATH_RELATIVE_TOLERANCE: f64 = 1.5e-15;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_count_is_the_unsigned_floor() {
        let optics = PathOptics::new(&ReportReadings::default(), 1.0);
        for d in [
            0.0f32,
            -0.0,
            -3.5,
            0.5,
            1.0,
            2.999,
            1e15,
            4.6e15,
            1e16,
            1.8e19,
            1e20,
            3e38,
            f32::INFINITY,
            f32::NAN,
            f32::MIN_POSITIVE,
        ] {
            let want = (d as f64 * optics.planes_per_density) as u64 as f64;
            assert_eq!(optics.planes(d).to_bits(), want.to_bits(), "D = {d}");
        }
    }

    #[test]
    fn fast_path_optics_are_within_the_stated_tolerance_of_the_closed_form() {
        for alpha in [0.005, 0.05, 0.5] {
            for planes in [PlaneCount::Floor, PlaneCount::Fractional] {
                let readings = ReportReadings {
                    alpha,
                    planes,
                    ..Default::default()
                };
                let optics = PathOptics::new(&readings, 1.0);
                for d in [0.3f32, 1.0, 1.5, 2.0, 7.25, 19.9, 150.0, 3000.0, 1e5, 1e9] {
                    let n = optics.planes(d);
                    if n == 0.0 {
                        continue;
                    }
                    for length in [1e-12, 1e-6, 0.01, 0.3, 0.5, 0.999_999, 1.2, 1.732_050_8] {
                        let (r, b) = optics.path(d, n, length, true);
                        let (r0, b0) = (
                            optics.reflectance_over(d, length),
                            optics.back_over(d, length),
                        );
                        let rel = |a: f64, e: f64| if a == e { 0.0 } else { ((a - e) / e).abs() };
                        assert!(
                            rel(r, r0) <= PATH_RELATIVE_TOLERANCE,
                            "R α={alpha} D={d} ℓ={length}: {r} vs {r0}"
                        );
                        // B below e^FLUSH_BELOW is flushed to 0
                        assert!(
                            rel(b, b0) <= PATH_RELATIVE_TOLERANCE
                                || (b == 0.0 && b0 < (-50f64).exp()),
                            "B α={alpha} D={d} ℓ={length}: {b} vs {b0}"
                        );
                    }
                    if planes == PlaneCount::Floor {
                        assert_eq!(n, (d as f64 * optics.planes_per_density) as u64 as f64);
                    }
                    // ℓ = 1: the report's table, bit for bit
                    assert_eq!(
                        optics.path(d, n, 1.0, true),
                        (optics.reflectance_over(d, 1.0), optics.back_over(d, 1.0))
                    );
                }
            }
        }
    }
}
