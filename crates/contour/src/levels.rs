//! Level classification (report §2.3, issue 9 §1): a value `z` falls into one of `K` levels.
//!
//! * **Uniform** levels over `[lo, hi]`: `L = clamp(⌊(z − lo)/(hi − lo)·K⌋, 0, K−1)`; the
//!   boundaries are `lo + i·(hi − lo)/K`, `i = 0..=K`.
//! * **Explicit** boundaries `v₀ < v₁ < … < v_K` (`--levels-at`): `L` = the number of interior
//!   boundaries `v₁..v_{K−1}` that are ≤ `z`, so level `L` covers `[v_L, v_{L+1})` and values
//!   outside `[v₀, v_K]` are clamped to the first or last level, as with uniform levels.
//!
//! NaN has no level (the map shows "no data" there, never a guessed level).

use crate::ContourError;

/// How values are split into levels.
#[derive(Debug, Clone, PartialEq)]
pub enum Levels {
    /// `count` equal levels over `[lo, hi]`.
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// Number of levels `K`.
        count: usize,
    },
    /// Explicit boundaries, strictly increasing, at least two.
    Explicit(Vec<f64>),
}

impl Levels {
    /// `count` uniform levels over `[lo, hi]`; errors on `count = 0`, a non-finite end or
    /// `lo ≥ hi` (an empty range).
    pub fn uniform(lo: f64, hi: f64, count: usize) -> Result<Self, ContourError> {
        if count == 0 {
            return Err(ContourError::Levels("--levels must be at least 1".into()));
        }
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(ContourError::Levels(format!(
                "the range {lo}:{hi} is empty; need finite LO < HI"
            )));
        }
        if !(hi - lo).is_finite() {
            return Err(ContourError::Levels(format!(
                "the range {lo}:{hi} is wider than the largest number (HI − LO overflows); narrow it"
            )));
        }
        Ok(Self::Uniform { lo, hi, count })
    }

    /// Explicit boundaries (at least two, finite, strictly increasing).
    pub fn explicit(bounds: Vec<f64>) -> Result<Self, ContourError> {
        if bounds.len() < 2 {
            return Err(ContourError::Levels(format!(
                "--levels-at needs at least two boundaries, got {}",
                bounds.len()
            )));
        }
        if let Some(w) = bounds
            .windows(2)
            .find(|w| !(w[0].is_finite() && w[1].is_finite() && w[0] < w[1]))
        {
            return Err(ContourError::Levels(format!(
                "--levels-at boundaries must be finite and strictly increasing: {} then {}",
                w[0], w[1]
            )));
        }
        Ok(Self::Explicit(bounds))
    }

    /// Number of levels `K`.
    pub fn count(&self) -> usize {
        match self {
            Self::Uniform { count, .. } => *count,
            Self::Explicit(b) => b.len() - 1,
        }
    }

    /// The `K + 1` boundaries, low to high.
    pub fn boundaries(&self) -> Vec<f64> {
        match self {
            Self::Uniform { lo, hi, count } => (0..=*count)
                .map(|i| {
                    if i == *count {
                        *hi
                    } else if (hi - lo).is_finite() {
                        lo + (hi - lo) * i as f64 / *count as f64
                    } else {
                        // a range wider than the largest double: the convex form
                        let t = i as f64 / *count as f64;
                        lo * (1.0 - t) + hi * t
                    }
                })
                .collect(),
            Self::Explicit(b) => b.clone(),
        }
    }

    /// The level of `z` (module docs); `None` for NaN.
    #[inline]
    pub fn classify(&self, z: f64) -> Option<usize> {
        if z.is_nan() {
            return None;
        }
        Some(match self {
            Self::Uniform { lo, hi, count } => {
                let width = hi - lo;
                let t = if width.is_finite() {
                    (z - lo) / width * *count as f64
                } else {
                    // halved, nothing overflows for finite ends (a range wider than
                    // f64::MAX, e.g. −1e308:1e308)
                    (z * 0.5 - lo * 0.5) / (hi * 0.5 - lo * 0.5) * *count as f64
                };
                // ⌊t⌋ clamped to 0..K−1: below 0 is level 0; for t ≥ 0 truncation is the floor
                // (and saturates for +∞), without a libm floor call per display unit
                if t < 0.0 {
                    0
                } else {
                    (t as usize).min(*count - 1)
                }
            }
            Self::Explicit(b) => b[1..b.len() - 1].partition_point(|&v| v <= z),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_levels_follow_the_formula_and_clamp() {
        let l = Levels::uniform(-1.0, 1.0, 4).unwrap();
        assert_eq!(l.boundaries(), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(l.classify(-1.0), Some(0));
        assert_eq!(l.classify(-0.49), Some(1));
        assert_eq!(l.classify(0.0), Some(2));
        assert_eq!(l.classify(1.0), Some(3));
        assert_eq!(l.classify(7.0), Some(3));
        assert_eq!(l.classify(f64::NEG_INFINITY), Some(0));
        assert_eq!(l.classify(f64::NAN), None);
    }

    #[test]
    fn explicit_levels_count_interior_boundaries() {
        let l = Levels::explicit(vec![-1.0, 0.0, 0.25, 2.0]).unwrap();
        assert_eq!(l.count(), 3);
        assert_eq!(l.classify(-5.0), Some(0));
        assert_eq!(l.classify(0.0), Some(1));
        assert_eq!(l.classify(0.3), Some(2));
        assert_eq!(l.classify(9.0), Some(2));
    }

    #[test]
    fn a_range_wider_than_the_largest_double_is_an_error() {
        // HI − LO overflows: refused with a clear message (the map would be wrong otherwise)
        let e = Levels::uniform(-1e308, 1e308, 4).unwrap_err().to_string();
        assert!(e.contains("HI − LO overflows"), "{e}");
    }

    #[test]
    fn bad_levels_are_errors() {
        assert!(Levels::uniform(0.0, 1.0, 0).is_err());
        assert!(Levels::uniform(1.0, 1.0, 4).is_err());
        assert!(Levels::uniform(2.0, 1.0, 4).is_err());
        assert!(Levels::explicit(vec![1.0]).is_err());
        assert!(Levels::explicit(vec![1.0, 1.0]).is_err());
    }
}
