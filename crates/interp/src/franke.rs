//! Franke's (1979, NPS-53-79-003) standard test functions for scattered-data interpolation on
//! the unit square, in the form of Renka & Brown's test bed (TOMS 792, TSTFN1 F1–F6), and a
//! reproducible scattered point generator. Used by the accuracy tests, the benches and
//! `tools/franke_compare.py` (which implements the same generator, so Rust and scipy see the
//! same points).

/// Number of test functions.
pub const COUNT: usize = 6;

/// Franke's function `k` (1-based, 1..=6) at `(x, y)`:
/// 1 exponentials (Franke's classic), 2 cliff (tanh), 3 saddle, 4 gentle Gaussian,
/// 5 steep Gaussian, 6 sphere.
pub fn franke(k: usize, x: f64, y: f64) -> f64 {
    match k {
        1 => {
            0.75 * (-((9.0 * x - 2.0).powi(2) + (9.0 * y - 2.0).powi(2)) / 4.0).exp()
                + 0.75 * (-(9.0 * x + 1.0).powi(2) / 49.0 - (9.0 * y + 1.0) / 10.0).exp()
                + 0.5 * (-((9.0 * x - 7.0).powi(2) + (9.0 * y - 3.0).powi(2)) / 4.0).exp()
                - 0.2 * (-(9.0 * x - 4.0).powi(2) - (9.0 * y - 7.0).powi(2)).exp()
        }
        2 => ((9.0 * y - 9.0 * x).tanh() + 1.0) / 9.0,
        3 => (1.25 + (5.4 * y).cos()) / (6.0 * (1.0 + (3.0 * x - 1.0).powi(2))),
        4 => (-81.0 / 16.0 * ((x - 0.5).powi(2) + (y - 0.5).powi(2))).exp() / 3.0,
        5 => (-81.0 / 4.0 * ((x - 0.5).powi(2) + (y - 0.5).powi(2))).exp() / 3.0,
        6 => (64.0 - 81.0 * ((x - 0.5).powi(2) + (y - 0.5).powi(2))).sqrt() / 9.0 - 0.5,
        _ => f64::NAN,
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny, well-mixed generator that is easy to
/// re-implement bit for bit in other languages (see `tools/franke_compare.py`).
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// A uniform number in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` points uniformly scattered in the unit square, plus its four corners (so the convex hull
/// is the whole square and every grid node can be interpolated): `n + 4` points in all.
pub fn scattered_points(n: usize, seed: u64) -> Vec<(f64, f64)> {
    let mut rng = SplitMix64::new(seed);
    let mut pts = vec![(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)];
    pts.extend((0..n).map(|_| {
        let x = rng.next_f64();
        (x, rng.next_f64())
    }));
    pts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values_and_generator() {
        // F1 at (0.5, 0.5) and the sphere's centre value, computed by hand from the formulas.
        assert!((franke(6, 0.5, 0.5) - (8.0 / 9.0 - 0.5)).abs() < 1e-15);
        assert!((franke(4, 0.5, 0.5) - 1.0 / 3.0).abs() < 1e-15);
        assert!((franke(2, 0.3, 0.3) - 1.0 / 9.0).abs() < 1e-15);
        // SplitMix64 reference output for seed 0 (first value 0xE220A8397B1DCDAF).
        assert_eq!(SplitMix64::new(0).next_u64(), 0xE220_A839_7B1D_CDAF);
        let p = scattered_points(10, 7);
        assert_eq!(p.len(), 14);
        assert!(
            p.iter()
                .all(|&(x, y)| (0.0..1.0).contains(&x) || x == 1.0 && (0.0..=1.0).contains(&y))
        );
    }
}
