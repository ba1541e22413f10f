//! A branch-free e^x − 1 and e^x for x ≤ 0, for the plane rule of rotated views
//! (report Ch. 5.2 method (a): R(N·ℓ) = −expm1(2Nℓ·ln(1−α))/(2 − α) at a real plane count, once
//! per crossed cube).
//!
//! Method (Tang's table-driven reduction, then a short Taylor polynomial):
//!
//! ```text
//! x = (32k + j)·ln2/32 + r,   32k + j = round(32x/ln2),   j ∈ [−16, 15],   |r| ≤ ln2/64
//! expm1(r) ≈ r + r²/2! + … + r⁶/6!                 (truncation < 4·10⁻¹⁸·|r|)
//! e^x      = 2ᵏ·2^{j/32}·(1 + expm1(r))
//! expm1(x) = 2ᵏ·(2^{j/32}·expm1(r) + (2^{j/32} − 1)) + (2ᵏ − 1)
//! ```
//!
//! with 2^{j/32} and 2^{j/32} − 1 in two 32-entry tables, so for |x| < ln2/2 (k = 0) the result
//! is a sum of two small terms and keeps its relative precision. ln2/32 is split into a head of
//! 32 significant bits (m·head exact for |m| < 2²¹) and a tail. Arguments below [`FLUSH_BELOW`]
//! give expm1 = −1 (its value to f64 rounding there) and e^x = 0 (e^x < 2⁻⁷²). NaN propagates.
//!
//! Accuracy, tested against the standard library over x ∈ [−80, 0] on a dense grid and near 0:
//! [`EXPM1_RELATIVE_TOLERANCE`]. About 20 flops, two table loads and no branch, so successive
//! cubes of a ray overlap in the pipeline (the library's `exp_m1` is a call that branches on
//! the argument's range; the degree-13 polynomial without a table was measured 1.6× slower in the
//! march for its dependency chain).

/// Below this, e^x < 2⁻⁷²: expm1 rounds to −1 and e^x is flushed to 0.
pub const FLUSH_BELOW: f64 = -50.0;

/// Largest relative error of [`ExpTable::exp_m1`] and [`ExpTable::exp`] against the library's
/// `exp_m1`/`exp` (themselves within an ulp of the true value), as tested: the table's entries
/// are rounded once (½ ulp), the reduction, the polynomial (truncation < 4·10⁻¹⁸ relative) and
/// the reconstruction add a few roundings of ≤ 2⁻⁵³ (1.1·10⁻¹⁶) each. The test sweep's worst is
/// 4.8·10⁻¹⁶ (expm1) and 2.2·10⁻¹⁶ (exp); 10⁻¹⁵ (≈ 9 roundings) leaves a factor 2.
pub const EXPM1_RELATIVE_TOLERANCE: f64 = 1e-15;

/// Table steps per octave: x = (32k + j)·ln2/32 + r.
const STEPS: usize = 32;
/// ln2/32 in a head with 32 significant bits (so m·head is exact for |m| < 2²¹) and a tail.
const LN2_BY_STEPS_HI: f64 = 0.021_660_849_386_535_12;
const LN2_BY_STEPS_LO: f64 = 5.963_171_653_970_586_6e-12;
/// 32/ln2.
const STEPS_BY_LN2: f64 = STEPS as f64 * std::f64::consts::LOG2_E;
/// 1.5·2⁵²: adding it rounds a number of magnitude < 2⁵¹ to an integer (half to even), which
/// then sits in the low mantissa bits.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// Offset added to k so that the octave index is found by a logical shift (k ≥ −73 > −BIAS).
const K_BIAS: usize = 128;

/// e^x − 1 and e^x for x ≤ 0 by table-driven range reduction (module docs); 512 bytes.
#[derive(Debug, Clone)]
pub struct ExpTable {
    /// 2^{j/32} for j = −16 … 15 (index j + 16).
    scale: [f64; STEPS],
    /// 2^{j/32} − 1, rounded from the library's expm1 (keeps relative precision near 0).
    scale_m1: [f64; STEPS],
}

impl Default for ExpTable {
    fn default() -> Self {
        Self::new()
    }
}

impl ExpTable {
    /// Tabulate 2^{j/32} and 2^{j/32} − 1.
    pub fn new() -> Self {
        let mut scale = [0.0; STEPS];
        let mut scale_m1 = [0.0; STEPS];
        for (n, (s, m)) in scale.iter_mut().zip(scale_m1.iter_mut()).enumerate() {
            let y = (n as f64 - (STEPS / 2) as f64) * (std::f64::consts::LN_2 / STEPS as f64);
            *s = y.exp();
            *m = y.exp_m1();
        }
        Self { scale, scale_m1 }
    }

    /// (2ᵏ, 2^{j/32}, 2^{j/32} − 1, expm1(r)) for x = (32k + j)·ln2/32 + r, j ∈ [−16, 15],
    /// |r| ≤ ln2/64, x clamped to [FLUSH_BELOW, 0].
    #[inline(always)]
    fn reduce(&self, x: f64) -> (f64, f64, f64, f64) {
        let x = if x < FLUSH_BELOW { FLUSH_BELOW } else { x };
        let x = if x > 0.0 { 0.0 } else { x };
        let shifted = x * STEPS_BY_LN2 + ROUND_MAGIC;
        let mf = shifted - ROUND_MAGIC;
        let m = shifted.to_bits() as i64 - ROUND_MAGIC.to_bits() as i64;
        let r = (x - mf * LN2_BY_STEPS_HI) - mf * LN2_BY_STEPS_LO;
        // expm1(r) to degree 6 (|r| ≤ 0.0109: the r⁷ term is < 4·10⁻¹⁸·|r|), Estrin's scheme
        // for a short dependency chain.
        let r2 = r * r;
        let low = 0.5 + r * (1.0 / 6.0);
        let high = (1.0 / 24.0 + r * (1.0 / 120.0)) + r2 * (1.0 / 720.0);
        let em1 = r + r2 * (low + r2 * high);
        // m + 16 = 32k + j with j ∈ [0, 31]: j from the low bits (two's complement), k by a
        // logical shift of m + 16 + 32·BIAS ≥ 0 (m ≥ −32·73 − 16 after the clamp), so every
        // step has a packed SSE2 form (SSE2 has no 64-bit arithmetic shift).
        let biased = (m + (STEPS / 2) as i64 + (STEPS * K_BIAS) as i64) as u64;
        let j = biased as usize & (STEPS - 1);
        // k ∈ [−73, 0]: 2ᵏ from its exponent bits (normal range): 1023 + k = biased/32 − BIAS + 1023.
        let two_k = f64::from_bits(((biased >> 5) + (1023 - K_BIAS) as u64) << 52);
        (two_k, self.scale[j], self.scale_m1[j], em1)
    }

    /// e^x − 1 for x ≤ 0 (x > 0 is taken as 0; NaN gives NaN), to
    /// [`EXPM1_RELATIVE_TOLERANCE`]: 2ᵏ·(2^{j/32}·expm1(r) + (2^{j/32} − 1)) + (2ᵏ − 1).
    #[inline(always)]
    pub fn exp_m1(&self, x: f64) -> f64 {
        let (two_k, s, s_m1, em1) = self.reduce(x);
        // NaN flows through r and the polynomial (the table index is masked, 2ᵏ is some value).
        two_k * (s * em1 + s_m1) + (two_k - 1.0)
    }

    /// e^x for x ≤ 0 (x > 0 is taken as 0; NaN gives NaN), to [`EXPM1_RELATIVE_TOLERANCE`] for
    /// x ≥ [`FLUSH_BELOW`] and 0 below it (an absolute error under 2⁻⁷²).
    #[inline(always)]
    pub fn exp(&self, x: f64) -> f64 {
        let (two_k, s, _, em1) = self.reduce(x);
        let e = two_k * (s * em1 + s);
        if x < FLUSH_BELOW { 0.0 } else { e }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        if a == b { 0.0 } else { ((a - b) / b).abs() }
    }

    #[test]
    fn matches_the_library_over_the_whole_range() {
        let t = ExpTable::new();
        let mut worst: f64 = 0.0;
        let mut worst_exp: f64 = 0.0;
        let steps = 400_000;
        for s in 0..=steps {
            let x = -80.0 * s as f64 / steps as f64;
            worst = worst.max(rel(t.exp_m1(x), x.exp_m1()));
            if x >= FLUSH_BELOW {
                worst_exp = worst_exp.max(rel(t.exp(x), x.exp()));
            }
        }
        // near 0, where expm1 must keep relative precision
        for e in 1..=320 {
            for m in [1.0, 1.7, 3.3, 7.9] {
                let x = -m * 10f64.powi(-e);
                worst = worst.max(rel(t.exp_m1(x), x.exp_m1()));
                worst_exp = worst_exp.max(rel(t.exp(x), x.exp()));
            }
        }
        assert!(worst <= EXPM1_RELATIVE_TOLERANCE, "expm1 worst {worst:e}");
        assert!(
            worst_exp <= EXPM1_RELATIVE_TOLERANCE,
            "exp worst {worst_exp:e}"
        );
    }

    #[test]
    fn edges() {
        let t = ExpTable::new();
        assert_eq!(t.exp_m1(0.0), 0.0);
        assert_eq!(t.exp_m1(-0.0), 0.0);
        assert_eq!(t.exp(0.0), 1.0);
        assert_eq!(t.exp_m1(f64::NEG_INFINITY), -1.0);
        assert_eq!(t.exp_m1(-1e300), -1.0);
        assert_eq!(t.exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(t.exp(-51.0), 0.0);
        assert!(t.exp_m1(f64::NAN).is_nan());
        assert_eq!(t.exp_m1(5.0), 0.0);
    }
}
