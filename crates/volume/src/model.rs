//! The one place where every ambiguity of the report's Ch. 3–4 is resolved
//! (`algorithms.md` §11, items A3–A14).
//!
//! [`ReportReadings::default()`] is the report read literally; every alternative reading that is
//! also defensible is a field you can change. Nothing else in the crate makes an interpretive
//! choice: the particle kernel ([`crate::particles`]), the obstacle shader ([`crate::obstacle`])
//! and the renderer ([`crate::render`]) only read these fields.
//!
//! | item | question | default (literal) | option |
//! |---|---|---|---|
//! | A1/A2 | exponent 2N or 2i in Eq. 3.2 | 2p for plane p = 0…N−1 (the formula) | — |
//! | A3 | is light reflected at cube k dimmed by cubes 1…k−1 on its way back? | no: plain sum of Iᵣₖ | [`ReportReadings::return_attenuation`] multiplies Iᵣₖ by Π_{q<k}(1−α)^{N_q} |
//! | A4 | Iₜ = I − Iᵣ or (1−α)^N | Eq. 3.3, Iₜ = I − Iᵣ | — |
//! | A5 | D < a gives N = 0 | N = ⌊D/a⌋ | [`PlaneCount::Fractional`]: N = D/a in the closed form |
//! | A6 | 1-based indices | 0-based; a neighbour index < 0 is "outside" | — |
//! | A7 | sign of n·e in left-handed coordinates | \|n·e\|, β ∈ [0, π/2] | — |
//! | A8 | facets from S or from T | T (the 2×2 average) | [`FacetHeights::Surface`] |
//! | A9 | ∞ heights in a facet | β = π/2 | — |
//! | A10 | w₂ "cuts off the invisible range" | w₂ for β < β_c, else 0; β_c = π/2 | [`ReportReadings::cutoff`] |
//! | A11 | σ, w₁, w₂, units of β | radians, σ = 0.35, w₁ = 1, w₂ = σ√(2π) (peak gain 1) | any values |
//! | A12 | particles and the obstacle | particle terms for k < S, then I_obs with I = Iₜ,S−1, stop | [`ObstacleLight::Source`]: I = the source intensity |
//! | A14 | file format, sentinel of ∞ | raw f32, +∞ is solid (sentinels configurable in [`formats::raw`]) | u8/u16 with a sentinel |
//! | — | which screen direction is i | Ch. 4: "i < 3 … top edge", "j < 3 … left edge": i counts rows from the top, j columns from the left | [`Orientation::IRightJUp`] |

/// How many translucent planes a cube of density D holds (Eq. 3.1, ambiguity A5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlaneCount {
    /// N = ⌊D/a⌋ (Eq. 3.1 literally): densities below `a` are invisible.
    #[default]
    Floor,
    /// N = D/a, a real number, in the closed form R(N) = (1 − (1−α)^{2N})/(2 − α).
    Fractional,
}

/// Which surface heights the facets are built from (ambiguity A8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FacetHeights {
    /// T, the 2×2 average of S (the report's anti-aliased reading; twelve points per facet).
    #[default]
    Smoothed,
    /// S itself (three points per facet, Fig. 4.1.2 without Fig. 4.1.3).
    Surface,
}

/// Which light intensity the obstacle surface reflects (ambiguity A12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ObstacleLight {
    /// I = Iₜ,S−1: the light transmitted by the particles in front of the surface.
    #[default]
    Transmitted,
    /// I = the source intensity, ignoring the particles in front.
    Source,
}

/// How the display frame (i, j) maps onto the screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Orientation {
    /// Ch. 4 literally: i counts display rows from the top, j display columns from the left
    /// (with k into the screen this is left-handed, as Fig. 3.2.1 requires).
    #[default]
    IRowsJColumns,
    /// i to the right, j up (x right, y up, z into the screen; also left-handed).
    IRightJUp,
}

/// Every interpretive choice of the renderer, with the report's literal reading as default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportReadings {
    /// α, the reflection coefficient of one translucent plane (Ch. 3.2: 0.005).
    pub alpha: f64,
    /// a, the approximation coefficient of Eq. 3.1 (Ch. 3.2: 1.0).
    pub approx: f64,
    /// s, a factor applied to every density before Eq. 3.1: N = ⌊s·D/a⌋. 1 reproduces the
    /// report; real data in other units (kitchen `c1` is 0–0.208) need a larger one.
    pub density_scale: f64,
    /// I, the source intensity in grey levels (Ch. 3.2: white, 255).
    pub source: f64,
    /// Eq. 3.1 floor or fractional plane counts (A5).
    pub planes: PlaneCount,
    /// A3: attenuate the light reflected at cube k by (1−α)^{N_q} for every cube q in front.
    pub return_attenuation: bool,
    /// A8: facets from T (default) or S.
    pub facets: FacetHeights,
    /// σ of the Gaussian facet-slope distribution, radians (A11: 0.35).
    pub sigma: f64,
    /// w₁ of Ch. 4 (A11: 1).
    pub w1: f64,
    /// w₂ of Ch. 4, applied for β < [`Self::cutoff`] (A11: σ√(2π), so w₁·w₂/(σ√(2π)) = 1).
    pub w2: f64,
    /// β_c: facets with β ≥ β_c reflect nothing (A10: π/2).
    pub cutoff: f64,
    /// A12: which intensity the obstacle reflects.
    pub obstacle_light: ObstacleLight,
    /// Display orientation of (i, j).
    pub orientation: Orientation,
}

/// σ of the facet-slope Gaussian when the report gives none (A11), radians.
pub const DEFAULT_SIGMA: f64 = 0.35;

impl Default for ReportReadings {
    fn default() -> Self {
        Self {
            alpha: 0.005,
            approx: 1.0,
            density_scale: 1.0,
            source: 255.0,
            planes: PlaneCount::Floor,
            return_attenuation: false,
            facets: FacetHeights::Smoothed,
            sigma: DEFAULT_SIGMA,
            w1: 1.0,
            w2: unit_peak_w2(DEFAULT_SIGMA),
            cutoff: std::f64::consts::FRAC_PI_2,
            obstacle_light: ObstacleLight::Transmitted,
            orientation: Orientation::IRowsJColumns,
        }
    }
}

/// The w₂ that makes the Torrance–Sparrow peak gain w₁·w₂/(σ√(2π)) equal 1 when w₁ = 1 (A11).
pub fn unit_peak_w2(sigma: f64) -> f64 {
    sigma * (2.0 * std::f64::consts::PI).sqrt()
}

/// A reading that cannot be used (checked once before rendering).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid parameter {name} = {value}: {expected}")]
pub struct InvalidReading {
    /// Parameter name.
    pub name: &'static str,
    /// The offending value.
    pub value: f64,
    /// What is allowed.
    pub expected: &'static str,
}

impl ReportReadings {
    /// Check every parameter's range: 0 < α < 1, a > 0, s > 0, I ≥ 0, σ > 0, w₁, w₂ ≥ 0,
    /// β_c ∈ (0, π/2] — all finite.
    pub fn validate(&self) -> Result<(), InvalidReading> {
        let check = |name, value: f64, ok: bool, expected| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(InvalidReading {
                    name,
                    value,
                    expected,
                })
            }
        };
        check(
            "alpha",
            self.alpha,
            self.alpha > 0.0 && self.alpha < 1.0,
            "0 < α < 1",
        )?;
        check("approx", self.approx, self.approx > 0.0, "a > 0")?;
        check(
            "density_scale",
            self.density_scale,
            self.density_scale > 0.0,
            "s > 0",
        )?;
        check("source", self.source, self.source >= 0.0, "I ≥ 0")?;
        check("sigma", self.sigma, self.sigma > 0.0, "σ > 0")?;
        check("w1", self.w1, self.w1 >= 0.0, "w1 ≥ 0")?;
        check("w2", self.w2, self.w2 >= 0.0, "w2 ≥ 0")?;
        check(
            "cutoff",
            self.cutoff,
            self.cutoff > 0.0 && self.cutoff <= std::f64::consts::FRAC_PI_2,
            "0 < β_c ≤ π/2",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_report_and_valid() {
        let r = ReportReadings::default();
        assert_eq!(r.alpha, 0.005);
        assert_eq!(r.approx, 1.0);
        assert_eq!(r.source, 255.0);
        r.validate().unwrap();
        let peak = r.w1 * r.w2 / (r.sigma * (2.0 * std::f64::consts::PI).sqrt());
        assert!((peak - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bad_values_are_named() {
        let r = ReportReadings {
            alpha: 1.5,
            ..Default::default()
        };
        assert_eq!(r.validate().unwrap_err().name, "alpha");
        let r = ReportReadings {
            approx: f64::NAN,
            ..Default::default()
        };
        assert_eq!(r.validate().unwrap_err().name, "approx");
    }
}
