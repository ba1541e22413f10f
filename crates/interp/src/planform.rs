//! Chordwise/spanwise parameters ↔ the physical wing planform (issue 9 §4; report §2.3 draws
//! the map on the wing).
//!
//! Pressure taps are gridded in the wing's own parameters: `x/c` (fraction of the local chord
//! from the leading edge) and `η` (fraction of the semispan). When the taps also carry their
//! physical position — the ONERA M6 file's `x_planform_m` (chordwise position of the tap on the
//! planform), `y_span_m` (spanwise station) and `local_chord_m` — the planform is recovered by
//! least squares, assuming straight leading and trailing edges (a trapezoidal wing such as the
//! M6):
//!
//! * each tap gives a leading-edge point `x_le = x_planform − (x/c)·c` and a trailing-edge point
//!   `x_te = x_le + c` at its station `y_span`;
//! * `x_le(Y) = a₀ + a₁·Y` and `x_te(Y) = b₀ + b₁·Y` are fitted to those points;
//! * `Y(η) = s₀ + s₁·η` is fitted to the taps' (η, y_span) pairs.
//!
//! Then [`Planform::to_physical`] maps `(x/c, η)` to `(X, Y)` with
//! `Y = s₀ + s₁·η`, `X = x_le(Y) + (x/c)·(x_te(Y) − x_le(Y))`, and [`Planform::to_parameters`]
//! inverts it exactly (`η = (Y − s₀)/s₁`, `x/c = (X − x_le(Y))/(x_te(Y) − x_le(Y))`), which is
//! how a map drawn on the planform finds the `(x/c, η)` of each display unit.

use crate::error::{Error, Result};

/// One tap with both its parameter and its physical coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanformTap {
    /// Chord fraction from the leading edge, `x/c`.
    pub x_over_c: f64,
    /// Span fraction `η`.
    pub eta: f64,
    /// Physical chordwise position of the tap on the planform.
    pub x_planform: f64,
    /// Physical spanwise station.
    pub y_span: f64,
    /// Local chord at that station.
    pub local_chord: f64,
}

/// A straight line `v = c0 + c1·u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Value at `u = 0`.
    pub c0: f64,
    /// Slope.
    pub c1: f64,
}

impl Line {
    /// `c0 + c1·u`.
    pub fn at(&self, u: f64) -> f64 {
        self.c0 + self.c1 * u
    }

    /// Least-squares line through `(u, v)` pairs; `None` with fewer than two distinct `u`.
    pub fn fit(points: impl Iterator<Item = (f64, f64)> + Clone) -> Option<Self> {
        let n = points.clone().count() as f64;
        if n < 2.0 {
            return None;
        }
        let (su, sv) = points
            .clone()
            .fold((0.0, 0.0), |(a, b), (u, v)| (a + u, b + v));
        let (mu, mv) = (su / n, sv / n);
        let (suu, suv) = points.fold((0.0, 0.0), |(a, b), (u, v)| {
            (a + (u - mu) * (u - mu), b + (u - mu) * (v - mv))
        });
        (suu > 0.0).then(|| {
            let c1 = suv / suu;
            Self {
                c0: mv - c1 * mu,
                c1,
            }
        })
    }
}

/// A trapezoidal wing planform fitted to taps (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planform {
    /// Leading edge `x_le(Y)`.
    pub leading_edge: Line,
    /// Trailing edge `x_te(Y)`.
    pub trailing_edge: Line,
    /// Spanwise station `Y(η)`.
    pub span: Line,
}

impl Planform {
    /// Fit the planform to `taps` (module docs). Errors when there are fewer than two distinct
    /// span stations, a chord is not positive, or the fitted edges cross inside `η ∈ [0, 1]`.
    pub fn fit(taps: &[PlanformTap]) -> Result<Self> {
        if let Some(t) = taps.iter().find(|t| {
            ![t.x_over_c, t.eta, t.x_planform, t.y_span, t.local_chord]
                .iter()
                .all(|v| v.is_finite())
                || t.local_chord <= 0.0
        }) {
            return Err(Error::InvalidParameter(format!(
                "planform: tap at x/c = {}, eta = {} has a non-finite coordinate or a chord {} that is not positive",
                t.x_over_c, t.eta, t.local_chord
            )));
        }
        let le = taps
            .iter()
            .map(|t| (t.y_span, t.x_planform - t.x_over_c * t.local_chord));
        let te = taps
            .iter()
            .map(|t| (t.y_span, t.x_planform + (1.0 - t.x_over_c) * t.local_chord));
        let span = taps.iter().map(|t| (t.eta, t.y_span));
        let too_few = || {
            Error::InvalidParameter(format!(
                "planform: need taps at two or more span stations (eta and y_span), got {} taps",
                taps.len()
            ))
        };
        let p = Self {
            leading_edge: Line::fit(le).ok_or_else(too_few)?,
            trailing_edge: Line::fit(te).ok_or_else(too_few)?,
            span: Line::fit(span).ok_or_else(too_few)?,
        };
        if p.span.c1 == 0.0 || !(0..=1).all(|e| p.chord_at_eta(f64::from(e)) > 0.0) {
            return Err(Error::InvalidParameter(
                "planform: the fitted leading and trailing edges cross within the span".into(),
            ));
        }
        Ok(p)
    }

    /// Local chord `x_te(Y) − x_le(Y)` at span fraction `η`.
    pub fn chord_at_eta(&self, eta: f64) -> f64 {
        let y = self.span.at(eta);
        self.trailing_edge.at(y) - self.leading_edge.at(y)
    }

    /// `(x/c, η)` → physical `(X, Y)`.
    pub fn to_physical(&self, x_over_c: f64, eta: f64) -> (f64, f64) {
        let y = self.span.at(eta);
        let le = self.leading_edge.at(y);
        (le + x_over_c * (self.trailing_edge.at(y) - le), y)
    }

    /// Physical `(X, Y)` → `(x/c, η)`, the exact inverse of [`Planform::to_physical`]
    /// (NaN where the chord is zero).
    pub fn to_parameters(&self, x: f64, y: f64) -> (f64, f64) {
        let eta = (y - self.span.c0) / self.span.c1;
        let le = self.leading_edge.at(y);
        let chord = self.trailing_edge.at(y) - le;
        let xc = if chord > 0.0 {
            (x - le) / chord
        } else {
            f64::NAN
        };
        (xc, eta)
    }

    /// The outline of the parameter rectangle `[xc0, xc1] × [eta0, eta1]` on the planform:
    /// leading-edge root, leading-edge tip, trailing-edge tip, trailing-edge root.
    pub fn outline(&self, (xc0, xc1): (f64, f64), (eta0, eta1): (f64, f64)) -> [(f64, f64); 4] {
        [
            self.to_physical(xc0, eta0),
            self.to_physical(xc0, eta1),
            self.to_physical(xc1, eta1),
            self.to_physical(xc1, eta0),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A swept, tapered wing: root chord 0.8 at Y = 0, tip chord 0.45 at Y = 1.2, LE sweep 0.6.
    fn taps() -> Vec<PlanformTap> {
        let mut v = Vec::new();
        for &eta in &[0.2, 0.44, 0.65, 0.8, 0.9, 0.96, 0.99] {
            for &xc in &[0.0, 0.1, 0.3, 0.5, 0.8, 1.0] {
                let y = 1.2 * eta;
                let le = 0.6 * y;
                let c = 0.8 - (0.35 / 1.2) * y;
                v.push(PlanformTap {
                    x_over_c: xc,
                    eta,
                    x_planform: le + xc * c,
                    y_span: y,
                    local_chord: c,
                });
            }
        }
        v
    }

    #[test]
    fn fit_recovers_the_edges_and_round_trips() {
        let p = Planform::fit(&taps()).unwrap();
        // fitting exact data: tolerance for least-squares rounding only
        const EPS: f64 = 1e-12;
        assert!((p.leading_edge.c1 - 0.6).abs() < EPS);
        assert!((p.span.c1 - 1.2).abs() < EPS && p.span.c0.abs() < EPS);
        assert!((p.chord_at_eta(0.0) - 0.8).abs() < EPS);
        assert!((p.chord_at_eta(1.0) - 0.45).abs() < EPS);
        for t in taps() {
            let (x, y) = p.to_physical(t.x_over_c, t.eta);
            assert!((x - t.x_planform).abs() < EPS && (y - t.y_span).abs() < EPS);
            let (xc, eta) = p.to_parameters(x, y);
            assert!((xc - t.x_over_c).abs() < EPS && (eta - t.eta).abs() < EPS);
        }
        let o = p.outline((0.0, 1.0), (0.0, 1.0));
        assert!((o[2].0 - (0.72 + 0.45)).abs() < EPS);
    }

    #[test]
    fn too_few_stations_and_bad_chords_are_errors() {
        let one: Vec<PlanformTap> = taps().into_iter().filter(|t| t.eta == 0.2).collect();
        assert!(Planform::fit(&one).is_err());
        let mut bad = taps();
        bad[3].local_chord = -1.0;
        let e = Planform::fit(&bad).unwrap_err().to_string();
        assert!(e.contains("not positive"), "{e}");
    }
}
