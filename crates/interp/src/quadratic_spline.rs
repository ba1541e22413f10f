//! McAllister–Roulier shape-preserving osculatory quadratic spline (ACM TOMS 7(3):331–347,
//! 1981; Algorithm 574), the report's "McAllister's algorithm" (§2.2, refs [3] [4]).
//!
//! Given abscissae `x₁ < … < xₙ`, values `yᵢ` and slopes `mᵢ`, the spline `s` is a C¹ piecewise
//! quadratic with `s(xᵢ) = yᵢ` and `s′(xᵢ) = mᵢ`. Each data interval gets one extra knot (two in
//! "case 4"), placed so that the spline is monotone and convex wherever the data and the slopes
//! are (algorithms.md §2):
//!
//! * **Slopes** ([`default_slopes`], routine SLOPES): at an interior point the slope is 0 where the
//!   chord slopes change sign (or one is 0), else their harmonic mean `2·s₋·s₊/(s₋ + s₊)`; at the
//!   ends `m₁ = 2s₁ − m₂` (0 if of opposite sign to `s₁`), likewise at `xₙ`; for `n = 2` both
//!   slopes are the chord slope. With these slopes `|mᵢ| ≤ 2·min|s|`, so only cases 1 and 2 occur.
//! * **Case choice** (routine CHOOSE) and **knots and control ordinates** (routine CASES): see
//!   [`SplineCase`]. Every quadratic piece is a Bézier segment whose middle control point sits
//!   at the piece's midpoint abscissa.
//! * **Evaluation** (routine SPLINE): binary search for the interval; at a data abscissa the
//!   data value is returned exactly. Outside `[x₁, xₙ]` the first interval's left piece
//!   (respectively the last interval's right piece) is continued, and [`Evaluation::extrapolated`]
//!   says so. (This uses `m₁` and the first interval on the left, `mₙ₋₁, mₙ` on the right: the
//!   Fortran-90 port's right-end bug, passing `xₙ` as a slope, is not reproduced.)
//!
//! Choice recorded: if round-off ever puts a case-1 or case-3 knot outside the open interval
//! (possible only for nearly equal slopes), the interval falls back to case 2 (midpoint knot),
//! which still interpolates values and slopes.

use crate::error::{Error, Result};
use crate::grid::{check_increasing, interval_index};

/// The relative tolerance `eps` of CHOOSE. Algorithm 574's driver uses 1e-4: slopes within
/// 0.01 % of the chord slope (or of twice it) are treated as equal to it, which keeps nearly
/// linear data in the simple case 2 instead of producing knots crowded against an end.
pub const DEFAULT_EPS: f64 = 1e-4;

/// Which construction Algorithm 574 used on an interval `[P, Q]` (chord slope `s`, end slopes
/// `m₁`, `m₂`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SplineCase {
    /// One knot where the two end tangents meet (one slope steeper than the chord, the other
    /// shallower, or a sign conflict that the other slope dominates).
    TangentIntersection,
    /// One knot at the midpoint of the interval.
    Midpoint,
    /// One knot placed from the half-slope tangents (one end slope more than twice the chord).
    HalfSlope,
    /// Two knots with a straight middle piece (both end slopes about twice the chord or more).
    TwoKnots,
}

/// One quadratic Bézier piece over `[a, g]` with control heights `h0, h1, h2` (the middle one
/// at abscissa `(a+g)/2`): `B(x) = [h0(g−x)² + 2h1(x−a)(g−x) + h2(x−a)²]/(g−a)²`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    a: f64,
    g: f64,
    h0: f64,
    h1: f64,
    h2: f64,
}

impl Piece {
    fn value(&self, x: f64) -> f64 {
        let t = (x - self.a) / (self.g - self.a);
        // h0(1−t)² + 2h1·t(1−t) + h2·t², rearranged so that a constant piece is exactly constant.
        self.h0 + t * (2.0 * (self.h1 - self.h0) * (1.0 - t) + (self.h2 - self.h0) * t)
    }
    fn slope(&self, x: f64) -> f64 {
        let w = self.g - self.a;
        let t = (x - self.a) / w;
        2.0 * ((self.h1 - self.h0) * (1.0 - t) + (self.h2 - self.h1) * t) / w
    }
}

/// The pieces of one data interval.
#[derive(Debug, Clone, PartialEq)]
struct IntervalPieces {
    case: SplineCase,
    pieces: [Piece; 3],
    count: usize,
}

impl IntervalPieces {
    fn piece_for(&self, x: f64) -> &Piece {
        let used = &self.pieces[..self.count];
        used.iter()
            .find(|p| x < p.g)
            .unwrap_or(&used[self.count - 1])
    }
}

/// A value of the spline together with whether it was extrapolated beyond `[x₁, xₙ]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// s(x).
    pub value: f64,
    /// `true` when x lies outside `[x₁, xₙ]` (Algorithm 574's extrapolation flag).
    pub extrapolated: bool,
}

/// A McAllister–Roulier shape-preserving osculatory quadratic spline (TOMS 574).
#[derive(Debug, Clone, PartialEq)]
pub struct QuadraticSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
    intervals: Vec<IntervalPieces>,
}

/// Algorithm 574's SLOPES: default slopes for data `(x, y)` (see the module docs). `x` must be
/// strictly increasing with `n ≥ 2` (not re-checked here; [`QuadraticSpline::new`] checks).
pub fn default_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let chord: Vec<f64> = (0..n - 1)
        .map(|i| (y[i + 1] - y[i]) / (x[i + 1] - x[i]))
        .collect();
    if n == 2 {
        return vec![chord[0]; 2];
    }
    let mut m = vec![0.0; n];
    for i in 1..n - 1 {
        let (a, b) = (chord[i - 1], chord[i]);
        m[i] = if a * b <= 0.0 {
            0.0
        } else {
            2.0 * a * b / (a + b)
        };
    }
    let end = |s: f64, inner: f64| {
        let v = 2.0 * s - inner;
        if v * s < 0.0 { 0.0 } else { v }
    };
    m[0] = end(chord[0], m[1]);
    m[n - 1] = end(chord[n - 2], m[n - 2]);
    m
}

/// Algorithm 574's CHOOSE for the interval from `(p1, p2)` to `(q1, q2)` with end slopes `m1`,
/// `m2` and relative tolerance `eps` (algorithms.md §2.2, checked in that order).
pub fn choose_case(p: (f64, f64), q: (f64, f64), m1: f64, m2: f64, eps: f64) -> SplineCase {
    use SplineCase::*;
    let s = (q.1 - p.1) / (q.0 - p.0);
    if s == 0.0 {
        return if m1 * m2 >= 0.0 {
            Midpoint
        } else {
            TangentIntersection
        };
    }
    let (r, r1, r2) = (s.abs(), m1.abs(), m2.abs());
    let (c1, c2) = (s * m1, s * m2);
    if c1 < 0.0 || c2 < 0.0 {
        return if c1 < 0.0 && c2 < 0.0 {
            Midpoint
        } else if c1 < 0.0 {
            if r2 > (1.0 + eps) * r {
                TangentIntersection
            } else {
                Midpoint
            }
        } else if r1 > (1.0 + eps) * r {
            TangentIntersection
        } else {
            Midpoint
        };
    }
    if (r - r1) * (r - r2) < 0.0 && !((s - m1).abs() <= eps * r || (s - m2).abs() <= eps * r) {
        return TangentIntersection;
    }
    if r1 > 2.0 * r {
        return if r2 > (2.0 - eps) * r {
            TwoKnots
        } else {
            HalfSlope
        };
    }
    if r2 > 2.0 * r {
        return if r1 > (2.0 - eps) * r {
            TwoKnots
        } else {
            HalfSlope
        };
    }
    Midpoint
}

/// The height at abscissa `t` of the line through `v` and `w`.
fn line_at(v: (f64, f64), w: (f64, f64), t: f64) -> f64 {
    v.1 + (w.1 - v.1) / (w.0 - v.0) * (t - v.0)
}

/// Two pieces split at knot `z1`: V and W are the tangent points at the middles of `[p1, z1]`
/// and `[z1, q1]`, the knot height is the height of VW at `z1` (cases 1–3 of CASES).
fn two_pieces(
    case: SplineCase,
    p: (f64, f64),
    q: (f64, f64),
    m1: f64,
    m2: f64,
    z1: f64,
) -> IntervalPieces {
    let v1 = 0.5 * (p.0 + z1);
    let v = (v1, p.1 + m1 * (v1 - p.0));
    let w1 = 0.5 * (z1 + q.0);
    let w = (w1, q.1 + m2 * (w1 - q.0));
    let z2 = line_at(v, w, z1);
    let a = Piece {
        a: p.0,
        g: z1,
        h0: p.1,
        h1: v.1,
        h2: z2,
    };
    let b = Piece {
        a: z1,
        g: q.0,
        h0: z2,
        h1: w.1,
        h2: q.1,
    };
    IntervalPieces {
        case,
        pieces: [a, b, b],
        count: 2,
    }
}

/// Algorithm 574's CASES: the knots and Bézier control heights on one interval.
fn build_interval(p: (f64, f64), q: (f64, f64), m1: f64, m2: f64, eps: f64) -> IntervalPieces {
    use SplineCase::*;
    let inside = |t: f64| t > p.0 && t < q.0 && t.is_finite();
    let midpoint = || two_pieces(Midpoint, p, q, m1, m2, 0.5 * (p.0 + q.0));
    match choose_case(p, q, m1, m2, eps) {
        Midpoint => midpoint(),
        TangentIntersection => {
            let z1 = (p.1 - q.1 + m2 * q.0 - m1 * p.0) / (m2 - m1);
            if !inside(z1) {
                return midpoint();
            }
            let t = p.1 + m1 * (z1 - p.0);
            // V, W: midpoints of P–(z1,t) and (z1,t)–Q, which are the tangent points at the
            // middles of the two pieces, so two_pieces builds exactly this construction.
            debug_assert!(
                (0.5 * (p.1 + t) - (p.1 + m1 * (0.5 * (p.0 + z1) - p.0))).abs()
                    <= 1e-9 * (1.0 + t.abs())
            );
            two_pieces(TangentIntersection, p, q, m1, m2, z1)
        }
        HalfSlope => {
            let k1 = (p.1 - q.1 + q.0 * m2 / 2.0 - p.0 * m1 / 2.0) / ((m2 - m1) / 2.0);
            let z1 = if m1.abs() > m2.abs() {
                0.5 * (k1 + p.0)
            } else {
                0.5 * (k1 + q.0)
            };
            if !inside(z1) {
                return midpoint();
            }
            two_pieces(HalfSlope, p, q, m1, m2, z1)
        }
        TwoKnots => {
            let c1 = p.0 + (q.1 - p.1) / m1;
            let d1 = q.0 + (p.1 - q.1) / m2;
            let y1 = 0.5 * (p.0 + c1);
            let z1 = 0.5 * (d1 + q.0);
            if !(inside(y1) && inside(z1) && y1 < z1) {
                return midpoint();
            }
            let v1 = 0.5 * (p.0 + y1);
            let v = (v1, p.1 + m1 * (v1 - p.0));
            let w1 = 0.5 * (q.0 + z1);
            let w = (w1, q.1 + m2 * (w1 - q.0));
            let y2 = line_at(v, w, y1);
            let z2 = line_at(v, w, z1);
            let e2 = line_at(v, w, 0.5 * (y1 + z1));
            IntervalPieces {
                case: TwoKnots,
                pieces: [
                    Piece {
                        a: p.0,
                        g: y1,
                        h0: p.1,
                        h1: v.1,
                        h2: y2,
                    },
                    Piece {
                        a: y1,
                        g: z1,
                        h0: y2,
                        h1: e2,
                        h2: z2,
                    },
                    Piece {
                        a: z1,
                        g: q.0,
                        h0: z2,
                        h1: w.1,
                        h2: q.1,
                    },
                ],
                count: 3,
            }
        }
    }
}

impl QuadraticSpline {
    /// The spline through `(x, y)` with Algorithm 574's default slopes ([`default_slopes`]) and
    /// [`DEFAULT_EPS`]. Needs `n ≥ 2`, strictly increasing finite `x`, finite `y`.
    pub fn new(x: &[f64], y: &[f64]) -> Result<Self> {
        Self::check(x, y)?;
        let m = default_slopes(x, y);
        Self::with_slopes(x, y, &m, DEFAULT_EPS)
    }

    /// The spline through `(x, y)` with the given slopes `m` and CHOOSE tolerance `eps ≥ 0`.
    /// The slopes alone decide the shape: slopes inconsistent with the data give a spline that
    /// honours the slopes (algorithms.md §2.4).
    pub fn with_slopes(x: &[f64], y: &[f64], m: &[f64], eps: f64) -> Result<Self> {
        Self::check(x, y)?;
        if m.len() != x.len() {
            return Err(Error::LengthMismatch(format!(
                "{} slopes for {} points",
                m.len(),
                x.len()
            )));
        }
        if let Some(k) = m.iter().position(|v| !v.is_finite()) {
            return Err(Error::NotFinite {
                what: "slope",
                value: m[k],
                location: format!("slope[{k}]"),
            });
        }
        if !(0.0..1.0).contains(&eps) {
            return Err(Error::InvalidParameter(format!(
                "eps must be in [0, 1), got {eps}"
            )));
        }
        let intervals = (0..x.len() - 1)
            .map(|i| build_interval((x[i], y[i]), (x[i + 1], y[i + 1]), m[i], m[i + 1], eps))
            .collect();
        Ok(Self {
            x: x.to_vec(),
            y: y.to_vec(),
            m: m.to_vec(),
            intervals,
        })
    }

    fn check(x: &[f64], y: &[f64]) -> Result<()> {
        if x.len() != y.len() {
            return Err(Error::LengthMismatch(format!(
                "{} x values, {} y values",
                x.len(),
                y.len()
            )));
        }
        if x.len() < 2 {
            return Err(Error::InvalidParameter(format!(
                "a spline needs at least 2 points, got {}",
                x.len()
            )));
        }
        check_increasing("spline x", x)?;
        if let Some(k) = y.iter().position(|v| !v.is_finite()) {
            return Err(Error::NotFinite {
                what: "spline y",
                value: y[k],
                location: format!("y[{k}]"),
            });
        }
        Ok(())
    }

    /// The data abscissae.
    pub fn knots_x(&self) -> &[f64] {
        &self.x
    }
    /// The slopes at the data points (given or estimated).
    pub fn slopes(&self) -> &[f64] {
        &self.m
    }
    /// The case used on interval `i` (between `x[i]` and `x[i+1]`).
    pub fn case(&self, i: usize) -> SplineCase {
        self.intervals[i].case
    }
    /// The inserted knots of interval `i` (one, or two in case 4).
    pub fn inserted_knots(&self, i: usize) -> Vec<f64> {
        let iv = &self.intervals[i];
        iv.pieces[..iv.count - 1].iter().map(|p| p.g).collect()
    }

    /// s(x) with the extrapolation flag.
    pub fn evaluate(&self, t: f64) -> Evaluation {
        let n = self.x.len();
        if t < self.x[0] {
            return Evaluation {
                value: self.intervals[0].pieces[0].value(t),
                extrapolated: true,
            };
        }
        if t > self.x[n - 1] {
            let last = &self.intervals[n - 2];
            return Evaluation {
                value: last.pieces[last.count - 1].value(t),
                extrapolated: true,
            };
        }
        let i = interval_index(&self.x, t);
        let value = if t == self.x[i] {
            self.y[i]
        } else if t == self.x[i + 1] {
            self.y[i + 1]
        } else {
            self.intervals[i].piece_for(t).value(t)
        };
        Evaluation {
            value,
            extrapolated: false,
        }
    }

    /// s(x) (extrapolating outside `[x₁, xₙ]` as described in the module docs).
    pub fn value(&self, t: f64) -> f64 {
        self.evaluate(t).value
    }

    /// s′(x). At an inserted knot or data point both one-sided derivatives agree (C¹).
    pub fn derivative(&self, t: f64) -> f64 {
        let n = self.x.len();
        if t < self.x[0] {
            return self.intervals[0].pieces[0].slope(t);
        }
        if t > self.x[n - 1] {
            let last = &self.intervals[n - 2];
            return last.pieces[last.count - 1].slope(t);
        }
        let i = interval_index(&self.x, t);
        self.intervals[i].piece_for(t).slope(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Akima's 1970 data (algorithms.md §2.4 fixture).
    const AKIMA_X: [f64; 11] = [0., 1., 2., 3., 4., 5., 6., 7., 8., 9., 10.];
    const AKIMA_Y: [f64; 11] = [10., 10., 10., 10., 10., 10., 10.5, 15., 50., 60., 85.];
    /// Slopes are printed to 6 decimals in the reference; compare at that precision.
    const PRINTED_SLOPE_TOL: f64 = 5e-7;

    #[test]
    fn akima_1970_slopes_and_cases() {
        let s = QuadraticSpline::new(&AKIMA_X, &AKIMA_Y).unwrap();
        let expected = [
            0., 0., 0., 0., 0., 0., 0.9, 7.974684, 15.555556, 14.285714, 35.714286,
        ];
        for (m, e) in s.slopes().iter().zip(expected) {
            assert!((m - e).abs() < PRINTED_SLOPE_TOL, "{m} vs {e}");
        }
        for i in 0..10 {
            assert!(matches!(
                s.case(i),
                SplineCase::TangentIntersection | SplineCase::Midpoint
            ));
        }
    }

    #[test]
    fn user_slopes_pick_documented_cases() {
        let case = |m1, m2| choose_case((0.0, 0.0), (1.0, 1.0), m1, m2, DEFAULT_EPS);
        assert_eq!(case(3.0, 0.5), SplineCase::TangentIntersection);
        assert_eq!(case(3.0, 2.5), SplineCase::TwoKnots);
        assert_eq!(case(0.2, 0.3), SplineCase::Midpoint);
        assert_eq!(case(-0.5, 2.0), SplineCase::TangentIntersection);
        assert_eq!(case(3.0, 1.5), SplineCase::HalfSlope);
    }

    #[test]
    fn every_case_interpolates_values_and_slopes_and_is_c1() {
        for (m1, m2) in [
            (3.0, 0.5),
            (3.0, 2.5),
            (0.2, 0.3),
            (-0.5, 2.0),
            (3.0, 1.5),
            (0.5, 3.5),
        ] {
            let s = QuadraticSpline::with_slopes(&[0.0, 1.0], &[0.0, 1.0], &[m1, m2], DEFAULT_EPS)
                .unwrap();
            assert_eq!(s.value(0.0), 0.0);
            assert_eq!(s.value(1.0), 1.0);
            assert!((s.derivative(0.0) - m1).abs() < 1e-12);
            assert!((s.derivative(1.0 - 1e-15) - m2).abs() < 1e-9);
            for k in s.inserted_knots(0) {
                let h = 1e-7;
                assert!((s.value(k - h) - s.value(k + h)).abs() < 1e-6, "C0 at {k}");
                assert!(
                    (s.derivative(k - h) - s.derivative(k + h)).abs() < 1e-5,
                    "C1 at {k}"
                );
            }
        }
    }

    #[test]
    fn monotone_and_convex_data_give_monotone_convex_spline() {
        let x = [0.0, 0.5, 0.6, 2.0, 3.1, 3.2, 5.0];
        let y: Vec<f64> = x.iter().map(|&t: &f64| t.exp()).collect();
        let s = QuadraticSpline::new(&x, &y).unwrap();
        let n = 20_000;
        let v: Vec<f64> = (0..=n)
            .map(|k| s.value(5.0 * k as f64 / n as f64))
            .collect();
        assert!(v.windows(2).all(|w| w[1] >= w[0]));
        // Second differences of a convex function are ≥ 0 up to round-off of the values.
        let scale = y[6] * 1e-12;
        assert!(v.windows(3).all(|w| w[0] - 2.0 * w[1] + w[2] >= -scale));
    }

    #[test]
    fn linear_data_reproduced_and_extrapolation_flagged() {
        let x = [0.0, 1.0, 3.0, 4.0];
        let y = [1.0, 3.0, 7.0, 9.0];
        let s = QuadraticSpline::new(&x, &y).unwrap();
        for k in 0..=100 {
            let t = -1.0 + 6.0 * k as f64 / 100.0;
            assert!((s.value(t) - (1.0 + 2.0 * t)).abs() < 1e-12);
        }
        assert!(s.evaluate(-0.5).extrapolated);
        assert!(s.evaluate(4.5).extrapolated);
        assert!(!s.evaluate(2.0).extrapolated);
    }

    #[test]
    fn rejects_bad_input() {
        assert!(QuadraticSpline::new(&[0.0], &[1.0]).is_err());
        assert!(QuadraticSpline::new(&[0.0, 0.0], &[1.0, 2.0]).is_err());
        assert!(QuadraticSpline::new(&[0.0, 1.0], &[1.0, f64::NAN]).is_err());
        assert!(QuadraticSpline::with_slopes(&[0.0, 1.0], &[1.0, 2.0], &[1.0], 0.0).is_err());
    }
}
