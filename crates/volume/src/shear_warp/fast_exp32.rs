//! e^x − 1 for x ≤ 0 in single precision, branch-free and without tables, so that eight
//! samples of a slice row go through it in one AVX2 register: the plane rule
//! R(N·ℓ) = −expm1(2Nℓ·ln(1−α))/(2 − α) of every shear-warp sample.
//!
//! ```text
//! y = x·log₂e,  k = round(y),  f = y − k ∈ [−½, ½]
//! 2^f − 1 ≈ f·(c₁ + c₂f + f²·(c₃ + c₄f + c₅f²))   (near-minimax, < 6·10⁻⁷ relative)
//! expm1(x) = 2ᵏ·(2^f − 1) + (2ᵏ − 1)
//! ```
//!
//! The polynomial is a Chebyshev least-squares fit of (2^f − 1)/f on [−½, ½], evaluated in
//! Estrin's form (two independent halves), so the chain of dependent operations is short; the
//! seventh-degree Taylor series it replaced took 14 operations in one chain. Its error is far
//! below what a picture of 256 grey levels resolves (a sample's R to 10⁻⁶ of itself).
//!
//! For |y| < ½ (k = 0) the result is the polynomial alone, so small arguments keep their
//! relative precision (R(N·ℓ) for a thin wisp of smoke); y below −126 is clamped there
//! (expm1 = −1 to f32 precision). Error, tested against the f64 library over [−100, 0]:
//! [`EXPM1_F32_TOLERANCE`] relative to |expm1(x)| plus 2⁻²⁴ absolute (the rounding of 2ᵏ − 1
//! and of the sum).

/// log₂e.
const LOG2_E: f32 = std::f32::consts::LOG2_E;
/// 1.5·2²³: adding it rounds an f32 of magnitude < 2²² to an integer.
const ROUND_MAGIC: f32 = 12_582_912.0;
/// Below 2⁻¹²⁶ the result is −1 to f32 precision; 2ᵏ stays a normal number.
const LOWEST_OCTAVE: f32 = -126.0;
/// c₁ … c₅ of the module docs (c₁ = ln 2 to f32 precision).
const C: [f32; 5] = [
    std::f32::consts::LN_2,
    0.240_223_48,
    0.055_503_57,
    0.009_666_374,
    0.001_339_086_7,
];

/// Relative error bound of [`expm1_neg`] (besides 2⁻²⁴ absolute), as tested: the
/// polynomial's 6.3·10⁻⁷ and a few f32 roundings (6·10⁻⁸ each) of the reduction, the
/// polynomial and the reconstruction.
pub const EXPM1_F32_TOLERANCE: f32 = 1.2e-6;

/// e^x − 1 for x ≤ 0 (x > 0 is not expected; NaN gives NaN), to [`EXPM1_F32_TOLERANCE`].
#[inline(always)]
pub fn expm1_neg(x: f32) -> f32 {
    exp2m1_neg(x * LOG2_E)
}

/// 2^y − 1 for y ≤ 0 (the reduction of [`expm1_neg`] from y = x·log₂e on: callers that fold
/// log₂e into their own constants save the product), to [`EXPM1_F32_TOLERANCE`]. The
/// polynomial and the reconstruction use fused multiply-adds (one rounding each; `vfmadd`
/// under the AVX2 + FMA dispatch the compositor runs in).
#[inline(always)]
pub fn exp2m1_neg(y: f32) -> f32 {
    // A compare and select (`maxps`): `f32::max` would add NaN handling.
    let y = if y < LOWEST_OCTAVE { LOWEST_OCTAVE } else { y };
    let shifted = y + ROUND_MAGIC;
    let k = shifted - ROUND_MAGIC;
    let f = y - k;
    let f2 = f * f;
    let low = C[1].mul_add(f, C[0]);
    let high = C[4].mul_add(f2, C[3].mul_add(f, C[2]));
    let p = f * f2.mul_add(high, low);
    // 2ᵏ from its exponent bits (k ∈ [−126, 0]): k is the low mantissa bits of `shifted`
    // (integer arithmetic, so it vectorises; Rust's saturating `as i32` would not).
    let k_bits = shifted.to_bits().wrapping_sub(ROUND_MAGIC.to_bits());
    let two_k = f32::from_bits(k_bits.wrapping_add(127) << 23);
    two_k.mul_add(p, two_k - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm1_is_within_tolerance_of_the_library_over_the_whole_range() {
        let mut worst = 0f64;
        let mut x = -100.0f64;
        let mut check = |x: f32| {
            let got = expm1_neg(x) as f64;
            let want = (x as f64).exp_m1();
            let err = (got - want).abs();
            assert!(
                err <= EXPM1_F32_TOLERANCE as f64 * want.abs() + 2f64.powi(-24),
                "x = {x}: {got} against {want}"
            );
            if want.abs() > 1e-3 {
                worst = worst.max(err / want.abs());
            }
        };
        while x < 0.0 {
            check(x as f32);
            x += 0.000_731;
        }
        for e in 0..60 {
            check(-(2f32.powi(-e)));
            check(-1.5 * 2f32.powi(-e));
        }
        check(0.0);
        check(-f32::MAX);
        check(f32::NEG_INFINITY);
        assert_eq!(expm1_neg(0.0), 0.0);
        assert_eq!(expm1_neg(f32::NEG_INFINITY), -1.0);
        assert!(expm1_neg(f32::NAN).is_nan());
        // The bound is not loose by orders of magnitude.
        assert!(
            worst > 1e-8 && worst <= EXPM1_F32_TOLERANCE as f64,
            "{worst:e}"
        );
    }
}
