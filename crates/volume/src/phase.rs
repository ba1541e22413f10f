//! Phase functions for single scattering under a separate light (report Ch. 5.2 case 2, in the
//! spirit of Kajiya & Von Herzen 1984, who scatter once per particle with a phase function).
//!
//! The renderer multiplies the light a cube reflects (Eq. 3.2 with the light that reaches the
//! cube) by the factor 4π·p(θ), θ the scattering angle between the light's direction of travel
//! and the direction toward the eye (cos θ = −L·E for unit L toward the light and E toward the
//! eye). The factor is the phase function relative to isotropic scattering, so:
//!
//! * isotropic: 4π·p = 1 for every θ — the report's plane model unchanged, whatever the light;
//! * Henyey–Greenstein (1941): p(θ) = (1 − g²) / (4π·(1 + g² − 2g·cos θ)^{3/2}), g ∈ (−1, 1);
//!   g > 0 scatters forward (bright when looking toward the light), g < 0 backward, g = 0 is
//!   isotropic. Both integrate to 1 over the sphere.
//!
//! With the light at the eye θ = π (backscatter): the isotropic factor is 1, the HG factor is
//! (1 − g)/(1 + g)², 1 only for g = 0.

use crate::error::VolumeError;

/// A phase function, as used by the separate-light renderer.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PhaseFunction {
    /// p = 1/(4π).
    #[default]
    Isotropic,
    /// Henyey–Greenstein with asymmetry g.
    HenyeyGreenstein {
        /// Mean cosine of the scattering angle, −1 < g < 1.
        g: f64,
    },
}

impl PhaseFunction {
    /// Check g ∈ (−1, 1) and finite.
    pub fn validate(&self) -> Result<(), VolumeError> {
        match *self {
            Self::Isotropic => Ok(()),
            Self::HenyeyGreenstein { g } if g.is_finite() && g > -1.0 && g < 1.0 => Ok(()),
            Self::HenyeyGreenstein { g } => Err(VolumeError::InvalidView(format!(
                "Henyey–Greenstein g = {g}: expected −1 < g < 1"
            ))),
        }
    }

    /// p(θ) for cos θ (per steradian).
    pub fn density(&self, cos_theta: f64) -> f64 {
        self.relative(cos_theta) / (4.0 * std::f64::consts::PI)
    }

    /// 4π·p(θ): the phase function relative to isotropic scattering (module docs).
    pub fn relative(&self, cos_theta: f64) -> f64 {
        match *self {
            Self::Isotropic => 1.0,
            Self::HenyeyGreenstein { g } => {
                let c = cos_theta.clamp(-1.0, 1.0);
                (1.0 - g * g) / (1.0 + g * g - 2.0 * g * c).powf(1.5)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Midpoint rule with 20 000 steps in cos θ on a smooth integrand (|g| ≤ 0.8): error ≪ 1e-6.
    const INTEGRAL_TOLERANCE: f64 = 1e-6;

    #[test]
    fn integrates_to_one_and_reduces_to_isotropic() {
        for phase in [
            PhaseFunction::Isotropic,
            PhaseFunction::HenyeyGreenstein { g: 0.0 },
            PhaseFunction::HenyeyGreenstein { g: 0.5 },
            PhaseFunction::HenyeyGreenstein { g: -0.8 },
        ] {
            let n = 20_000;
            let integral: f64 = (0..n)
                .map(|s| {
                    let c = -1.0 + (s as f64 + 0.5) * 2.0 / n as f64;
                    2.0 * std::f64::consts::PI * phase.density(c) * 2.0 / n as f64
                })
                .sum();
            assert!(
                (integral - 1.0).abs() < INTEGRAL_TOLERANCE,
                "{phase:?}: {integral}"
            );
        }
        assert_eq!(
            PhaseFunction::HenyeyGreenstein { g: 0.0 }.relative(-1.0),
            1.0
        );
        let g = 0.3;
        let back = PhaseFunction::HenyeyGreenstein { g }.relative(-1.0);
        assert!((back - (1.0 - g) / ((1.0 + g) * (1.0 + g))).abs() < 1e-15);
        assert!(
            PhaseFunction::HenyeyGreenstein { g: 1.0 }
                .validate()
                .is_err()
        );
    }
}
