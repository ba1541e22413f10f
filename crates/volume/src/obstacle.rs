//! Solid obstacles (report Ch. 4): visible-surface depth S, its 2×2 average T, local facets,
//! the angle β to the eye and the Gaussian facet term of Torrance–Sparrow.
//!
//! * S(i, j) = the smallest depth k with D(i, j, k) = ∞, or ∞ if the column has none.
//! * T[m, n] = ¼(S[m−1, n−1] + S[m, n−1] + S[m−1, n] + S[m, n]); an S outside the array is ∞
//!   (so is any T averaging one).
//! * The facet at (i, j) passes through (i, j, T[i, j]), (i−2, j, T[i−2, j]), (i, j−2, T[i, j−2])
//!   (A8: from T by default, from S as an option). With Δ₁ = T[i−2, j] − T[i, j],
//!   Δ₂ = T[i, j−2] − T[i, j]: a = (−2, 0, Δ₁), b = (0, −2, Δ₂), n = a × b.
//! * β = arccos(|n·e| / (|n||e|)) with e along the depth axis (A7: the absolute value, because
//!   in the report's left-handed frame a × b points away from the eye), so tan β = ½√(Δ₁² + Δ₂²).
//!   Any ∞ among the three heights gives β = π/2 (A9); neighbour indices below 0 are outside
//!   (A6; the report's "i < 3 … top edge, j < 3 … left edge" in 1-based counting).
//! * Iᵣ = w₁·w₂·(1/(σ√(2π)))·exp(−β²/(2σ²))·I, with w₂ applied for β < β_c and 0 beyond (A10).
//!
//! [`ObstacleShader`] consumes S one row at a time and keeps exactly the report's five rows
//! (two of S, three of T; three of S with [`FacetHeights::Surface`]).

use crate::model::{FacetHeights, ReportReadings};
use glam::DVec3;

/// S value of a column without obstacle.
pub const NO_SURFACE: u32 = u32::MAX;

/// The Gaussian facet term of Torrance–Sparrow as the report uses it: the gain G with
/// Iᵣ = G·I, G = w₁·w₂·exp(−β²/(2σ²))/(σ√(2π)) for β < β_c, else 0 (A10, A11).
pub fn torrance_sparrow_gain(beta: f64, readings: &ReportReadings) -> f64 {
    if beta >= readings.cutoff || beta.is_nan() {
        return 0.0;
    }
    let sigma = readings.sigma;
    readings.w1 * readings.w2 * (-(beta * beta) / (2.0 * sigma * sigma)).exp()
        / (sigma * (2.0 * std::f64::consts::PI).sqrt())
}

/// β of the facet through (i, j, h), (i−2, j, h_up), (i, j−2, h_left) — heights along the
/// depth axis; β = π/2 if any height is infinite (A9).
pub fn facet_angle(h: f64, h_up: f64, h_left: f64) -> f64 {
    if !(h.is_finite() && h_up.is_finite() && h_left.is_finite()) {
        return std::f64::consts::FRAC_PI_2;
    }
    let a = DVec3::new(-2.0, 0.0, h_up - h);
    let b = DVec3::new(0.0, -2.0, h_left - h);
    let n = a.cross(b);
    let eye = DVec3::Z;
    let cos = (n.dot(eye).abs() / (n.length() * eye.length())).min(1.0);
    cos.acos()
}

/// Streaming shader over rows of S, keeping at most five rows (Ch. 4: "three rows of T and two
/// rows of S"). Feed rows i = 0, 1, 2, … with [`ObstacleShader::push_row`]; each call returns
/// the Torrance–Sparrow gains of that row.
#[derive(Debug, Clone)]
pub struct ObstacleShader {
    readings: ReportReadings,
    width: usize,
    rows_seen: usize,
    /// S of the previous row (for T).
    s_prev: Vec<f64>,
    /// Facet heights (T, or S) of rows i−2, i−1, i (ring, index by row % 3).
    heights: [Vec<f64>; 3],
    /// Reused buffer for an integer row converted to heights.
    scratch: Vec<f64>,
    /// A light apart from the eye (Ch. 5.2 case 2), or `None` for the report's light at the eye.
    lighting: Option<FacetLighting>,
}

/// A light source apart from the eye (report Ch. 5.2, case 2) for Torrance–Sparrow: β becomes the
/// angle between the facet normal and the half vector H = (L + E)/|L + E| (Torrance & Sparrow's
/// off-specular angle), and facets turned away from the light (n·L ≤ 0) reflect nothing. With
/// L = E, H = E and β is the Ch. 4 angle.
///
/// Both vectors are unit vectors in the display frame (u = display i, v = display j, w = depth
/// away from the eye), so the eye is E = (0, 0, −1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FacetLighting {
    /// L: unit vector from the surface toward the light, display frame.
    pub light: DVec3,
    /// H = (L + E)/|L + E|, display frame.
    pub half: DVec3,
}

impl FacetLighting {
    /// The lighting for a light direction `light` (toward the light, display frame, any length).
    /// A light exactly behind the volume (L = −E) has no half vector: H is taken as L, so every
    /// facet the eye sees is turned away from the light and black.
    pub fn toward(light: DVec3) -> Self {
        let light = light.normalize_or_zero();
        let eye = DVec3::new(0.0, 0.0, -1.0);
        let half = (light + eye).normalize_or(light);
        Self { light, half }
    }
}

/// β of the facet through (i, j, h), (i−2, j, h_up), (i, j−2, h_left) under a separate light:
/// the angle between the eye-facing normal and H, or `None` when the facet faces away from the
/// light (n·L ≤ 0) or has an infinite height (A9: no facet).
pub fn facet_angle_lit(h: f64, h_up: f64, h_left: f64, lighting: &FacetLighting) -> Option<f64> {
    if !(h.is_finite() && h_up.is_finite() && h_left.is_finite()) {
        return None;
    }
    let a = DVec3::new(-2.0, 0.0, h_up - h);
    let b = DVec3::new(0.0, -2.0, h_left - h);
    // a × b has w = 4 > 0 (away from the eye, A7); the facet's outward normal is its negation.
    let n = -a.cross(b);
    let len = n.length();
    if n.dot(lighting.light) <= 0.0 {
        return None;
    }
    Some((n.dot(lighting.half) / len).clamp(-1.0, 1.0).acos())
}

impl ObstacleShader {
    /// A shader for rows of `width` columns.
    pub fn new(width: usize, readings: &ReportReadings) -> Self {
        Self {
            readings: *readings,
            width,
            rows_seen: 0,
            s_prev: vec![f64::INFINITY; width],
            heights: [
                vec![f64::INFINITY; width],
                vec![f64::INFINITY; width],
                vec![f64::INFINITY; width],
            ],
            scratch: Vec::with_capacity(width),
            lighting: None,
        }
    }

    /// A shader lit by a separate source (Ch. 5.2 case 2, [`FacetLighting`]).
    pub fn with_lighting(width: usize, readings: &ReportReadings, lighting: FacetLighting) -> Self {
        Self {
            lighting: Some(lighting),
            ..Self::new(width, readings)
        }
    }

    /// Number of f64 rows the shader holds (5 with T, 4 with S — the report's bound).
    pub fn rows_held(&self) -> usize {
        match self.readings.facets {
            FacetHeights::Smoothed => 5,
            FacetHeights::Surface => 4,
        }
    }

    /// Accept S row i (depths, [`NO_SURFACE`] = ∞) and write the gains of row i into `gains`
    /// (0 where the row has no obstacle). Rows must come in order; both slices have `width`
    /// entries.
    pub fn push_row(&mut self, surface: &[u32], gains: &mut [f64]) {
        debug_assert_eq!(surface.len(), self.width);
        self.scratch.clear();
        self.scratch.extend(surface.iter().map(|&v| {
            if v == NO_SURFACE {
                f64::INFINITY
            } else {
                v as f64
            }
        }));
        let heights = std::mem::take(&mut self.scratch);
        self.push_heights(&heights, gains);
        self.scratch = heights;
    }

    /// [`Self::push_row`] for real-valued depths S (+∞ = no obstacle): the rotated views of
    /// Ch. 5.2, whose rays meet the surface at any distance.
    pub fn push_heights(&mut self, surface: &[f64], gains: &mut [f64]) {
        debug_assert_eq!(surface.len(), self.width);
        let i = self.rows_seen;
        let slot = i % 3;
        let w = self.width;
        let mut current = std::mem::take(&mut self.heights[slot]);
        match self.readings.facets {
            FacetHeights::Smoothed => {
                for n in 0..w {
                    let here = surface[n];
                    current[n] = if i == 0 || n == 0 {
                        f64::INFINITY
                    } else {
                        0.25 * (self.s_prev[n - 1] + surface[n - 1] + self.s_prev[n] + here)
                    };
                }
                for (prev, &v) in self.s_prev.iter_mut().zip(surface) {
                    *prev = v;
                }
            }
            FacetHeights::Surface => {
                for (c, &v) in current.iter_mut().zip(surface) {
                    *c = v;
                }
            }
        }
        let up = &self.heights[(i + 1) % 3]; // row i − 2 (∞ while i < 2)
        for n in 0..w {
            gains[n] = if surface[n] == f64::INFINITY {
                0.0
            } else {
                let h_up = if i >= 2 { up[n] } else { f64::INFINITY };
                let h_left = if n >= 2 {
                    current[n - 2]
                } else {
                    f64::INFINITY
                };
                match &self.lighting {
                    None => {
                        torrance_sparrow_gain(facet_angle(current[n], h_up, h_left), &self.readings)
                    }
                    Some(l) => facet_angle_lit(current[n], h_up, h_left, l)
                        .map_or(0.0, |beta| torrance_sparrow_gain(beta, &self.readings)),
                }
            };
        }
        self.heights[slot] = current;
        self.rows_seen += 1;
    }
}

/// Shade a whole S array (`width × height`, row-major, rows i = 0…height−1) with
/// [`ObstacleShader`]; returns the gains.
pub fn shade_surface(
    surface: &[u32],
    width: usize,
    height: usize,
    readings: &ReportReadings,
) -> Vec<f64> {
    let mut shader = ObstacleShader::new(width, readings);
    let mut gains = vec![0.0; width * height];
    if width == 0 {
        return gains;
    }
    for (row, out) in surface
        .chunks_exact(width)
        .zip(gains.chunks_exact_mut(width))
    {
        shader.push_row(row, out);
    }
    gains
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ReportReadings;

    /// β from a cross product and acos vs the closed form tan β = ½√(Δ₁²+Δ₂²): a few ulps of
    /// acos near 0 (where it is ill-conditioned) are ≈ 1e-8 rad.
    const BETA_TOLERANCE: f64 = 1e-7;

    #[test]
    fn flat_face_has_peak_gain_inside_and_black_edges() {
        let r = ReportReadings::default();
        let (w, h) = (8, 6);
        let s = vec![10u32; w * h];
        let g = shade_surface(&s, w, h, &r);
        for i in 0..h {
            for j in 0..w {
                let expect = if i >= 3 && j >= 3 { 1.0 } else { 0.0 };
                assert!(
                    (g[i * w + j] - expect).abs() < 1e-12,
                    "({i},{j}) {}",
                    g[i * w + j]
                );
            }
        }
        let s_mode = ReportReadings {
            facets: FacetHeights::Surface,
            ..r
        };
        let g = shade_surface(&s, w, h, &s_mode);
        assert!((g[2 * w + 2] - 1.0).abs() < 1e-12);
        assert_eq!(g[w + 5], 0.0);
    }

    #[test]
    fn tilted_plane_gives_exact_slope_angle() {
        let r = ReportReadings::default();
        let (w, h) = (10, 10);
        for g_i in [0u32, 1, 2, 3] {
            let s: Vec<u32> = (0..h)
                .flat_map(|i| (0..w).map(move |_| 5 + g_i * i as u32))
                .collect();
            let shader_gain = shade_surface(&s, w, h, &r);
            let beta = (g_i as f64).atan(); // Δ₁ = −2g, Δ₂ = 0 ⇒ tan β = |g|
            let expect = torrance_sparrow_gain(beta, &r);
            for i in 3..h {
                for j in 3..w {
                    assert!((shader_gain[i * w + j] - expect).abs() < 1e-12);
                }
            }
            assert!((facet_angle(5.0, 5.0 - 2.0 * g_i as f64, 5.0) - beta).abs() < BETA_TOLERANCE);
        }
    }

    #[test]
    fn silhouette_is_pi_over_two_and_cut_off() {
        assert_eq!(
            facet_angle(3.0, f64::INFINITY, 3.0),
            std::f64::consts::FRAC_PI_2
        );
        let r = ReportReadings::default();
        assert_eq!(torrance_sparrow_gain(std::f64::consts::FRAC_PI_2, &r), 0.0);
        let wide = ReportReadings {
            cutoff: std::f64::consts::FRAC_PI_2,
            sigma: 1.0,
            w2: crate::model::unit_peak_w2(1.0),
            ..r
        };
        let g = torrance_sparrow_gain(1.0, &wide);
        assert!((g - (-0.5f64).exp()).abs() < 1e-15);
    }

    #[test]
    fn five_rows_are_enough() {
        // Streaming row by row equals a direct evaluation from full T.
        let r = ReportReadings::default();
        let (w, h) = (12, 9);
        let s: Vec<u32> = (0..w * h)
            .map(|x| {
                if x % 7 == 0 {
                    NO_SURFACE
                } else {
                    (x * 37 % 11) as u32
                }
            })
            .collect();
        let streamed = shade_surface(&s, w, h, &r);
        let sv = |i: isize, j: isize| {
            if i < 0 || j < 0 {
                f64::INFINITY
            } else {
                let v = s[i as usize * w + j as usize];
                if v == NO_SURFACE {
                    f64::INFINITY
                } else {
                    v as f64
                }
            }
        };
        let t = |i: isize, j: isize| {
            if i < 0 || j < 0 {
                f64::INFINITY
            } else {
                0.25 * (sv(i - 1, j - 1) + sv(i, j - 1) + sv(i - 1, j) + sv(i, j))
            }
        };
        for i in 0..h as isize {
            for j in 0..w as isize {
                let g = if sv(i, j).is_infinite() {
                    0.0
                } else {
                    torrance_sparrow_gain(facet_angle(t(i, j), t(i - 2, j), t(i, j - 2)), &r)
                };
                assert_eq!(streamed[i as usize * w + j as usize], g);
            }
        }
        assert_eq!(ObstacleShader::new(w, &r).rows_held(), 5);
    }
}
