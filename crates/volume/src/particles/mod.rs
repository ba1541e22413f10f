//! The report's particle model (Ch. 3, Eq. 3.1–3.3) and its exact composition law.
//!
//! A cube of density D holds N = ⌊D/a⌋ identical translucent planes (Eq. 3.1). To first order
//! it reflects Iᵣ = I·α·Σ_{p=0}^{N−1}(1−α)^{2p} (Eq. 3.2, ambiguity A1/A2: the exponent is 2p,
//! the report's own summation index renamed), which sums in closed form to
//!
//! ```text
//! R(N) = Iᵣ / I = (1 − (1−α)^{2N}) / (2 − α)
//! ```
//!
//! and transmits Iₜ = I − Iᵣ (Eq. 3.3). Along a column the transmitted light of cube k is the
//! incident light of cube k+1, and the display intensity is the sum of the reflections (Ch. 3.2).
//!
//! ## The column monoid
//! Any run of cubes acts on the light entering it as a pair (R, T): a fraction R comes back
//! towards the eye, a fraction T goes on. Two runs, the first in front, combine as
//!
//! ```text
//! (R₁, T₁) then (R₂, T₂) = (R₁ + T₁·B₁·R₂, T₁·T₂),   B = back-transmittance (A3, 1 by default)
//! ```
//!
//! which is associative with identity (0, 1, 1), so slabs of planes, threads and machines can each
//! fold their own part of every column and combine the parts in depth order ([`ColumnSegment`]).
//! With option A3 the third component B = Π(1−α)^{N_q} dims light on its way back.

mod path;
pub use path::{PATH_RELATIVE_TOLERANCE, PathOptics};

use crate::model::{PlaneCount, ReportReadings};

/// R(N) = (1 − (1−α)^{2N})/(2 − α), the closed form of Eq. 3.2 over I, for real N ≥ 0.
///
/// Computed as −expm1(2N·ln(1−α))/(2 − α), which keeps full relative precision for small N
/// (R(1) = α to within an ulp).
pub fn cube_reflectance(alpha: f64, planes: f64) -> f64 {
    -(2.0 * planes * (-alpha).ln_1p()).exp_m1() / (2.0 - alpha)
}

/// Eq. 3.2 summed term by term: α·Σ_{p=0}^{N−1}(1−α)^{2p} (the oracle for the closed form).
pub fn cube_reflectance_explicit_sum(alpha: f64, planes: u64) -> f64 {
    let q = (1.0 - alpha) * (1.0 - alpha);
    let mut term = 1.0;
    let mut sum = 0.0;
    for _ in 0..planes {
        sum += term;
        term *= q;
    }
    alpha * sum
}

/// (1−α)^N, the fraction of light that crosses N planes without being reflected: the
/// back-transmittance of option A3.
pub fn plane_stack_transmittance(alpha: f64, planes: f64) -> f64 {
    (planes * (-alpha).ln_1p()).exp()
}

/// Largest number of entries [`CubeOptics`] tabulates; beyond it values are computed directly.
pub const MAX_TABLE_PLANES: usize = 1 << 16;

/// Beyond this exponent (1−α)^{2N} < 2⁻⁵⁵, so 1 − (1−α)^{2N} rounds to exactly 1 in f64 and R(N)
/// no longer changes: the table may stop there and answer every larger N with its last entry.
const SATURATION_LOG2: f64 = 55.0;

/// Per-cube optics for one set of readings: density → (R, B), with a table over integer plane
/// counts (the hot path of Eq. 3.1 with floor) or direct evaluation (fractional N, A5).
#[derive(Debug, Clone)]
pub struct CubeOptics {
    /// s/a: N = ⌊D·(s/a)⌋ (or D·(s/a) when fractional).
    planes_per_density: f64,
    alpha: f64,
    planes: PlaneCount,
    /// R(N) for N = 0, 1, …, len − 1.
    reflect: Vec<f64>,
    /// (1−α)^N for the same N.
    back: Vec<f64>,
    /// True when the last table entry is R(∞) to f64 precision.
    saturated: bool,
}

impl CubeOptics {
    /// Tabulate R(N) and (1−α)^N for the readings' α (readings assumed validated).
    pub fn new(readings: &ReportReadings) -> Self {
        let alpha = readings.alpha;
        // Smallest N with (1−α)^{2N} < 2^-55.
        let n_sat = (SATURATION_LOG2 * std::f64::consts::LN_2 / (-2.0 * (-alpha).ln_1p())).ceil();
        let (len, saturated) = if n_sat + 1.0 <= MAX_TABLE_PLANES as f64 {
            (n_sat as usize + 1, true)
        } else {
            (MAX_TABLE_PLANES, false)
        };
        let reflect = (0..len)
            .map(|n| cube_reflectance(alpha, n as f64))
            .collect();
        let back = (0..len)
            .map(|n| plane_stack_transmittance(alpha, n as f64))
            .collect();
        Self {
            planes_per_density: readings.density_scale / readings.approx,
            alpha,
            planes: readings.planes,
            reflect,
            back,
            saturated,
        }
    }

    /// N = ⌊D·s/a⌋ as an integer (saturating at u64::MAX; 0 for NaN).
    #[inline]
    pub fn plane_count(&self, density: f32) -> u64 {
        (density as f64 * self.planes_per_density) as u64
    }

    /// The hot-path view of Eq. 3.1 + 3.2 with the floor (A5 literal) when the table reaches
    /// saturation: (s/a, R(0…len−1)). Then R(⌊D·s/a⌋) = table[min(⌊D·s/a⌋, len − 1)] exactly.
    pub fn floor_table(&self) -> Option<(f64, &[f64])> {
        (self.planes == PlaneCount::Floor && self.saturated)
            .then_some((self.planes_per_density, self.reflect.as_slice()))
    }

    /// True when the cube holds no plane (N = 0, so R = 0 and B = 1 exactly): the renderer
    /// skips it, which changes no bit of the result.
    #[inline]
    pub fn is_clear(&self, density: f32) -> bool {
        let x = density as f64 * self.planes_per_density;
        match self.planes {
            PlaneCount::Floor => x < 1.0,
            PlaneCount::Fractional => x == 0.0,
        }
    }

    /// R for a cube of this density (Eq. 3.1 + 3.2 over I).
    #[inline]
    pub fn reflectance(&self, density: f32) -> f64 {
        match self.planes {
            PlaneCount::Floor => {
                let n = self.plane_count(density);
                match self.reflect.get(n as usize) {
                    Some(&r) => r,
                    None if self.saturated => self.reflect[self.reflect.len() - 1],
                    None => cube_reflectance(self.alpha, n as f64),
                }
            }
            PlaneCount::Fractional => {
                cube_reflectance(self.alpha, density as f64 * self.planes_per_density)
            }
        }
    }

    /// B = (1−α)^N for a cube of this density (option A3).
    #[inline]
    pub fn back_transmittance(&self, density: f32) -> f64 {
        match self.planes {
            PlaneCount::Floor => {
                let n = self.plane_count(density);
                match self.back.get(n as usize) {
                    Some(&b) => b,
                    None => plane_stack_transmittance(self.alpha, n as f64),
                }
            }
            PlaneCount::Fractional => {
                plane_stack_transmittance(self.alpha, density as f64 * self.planes_per_density)
            }
        }
    }

    /// The segment of one cube: (R, 1 − R, B) (B = 1 unless `return_attenuation`).
    pub fn cube(&self, density: f32, return_attenuation: bool) -> ColumnSegment {
        let r = self.reflectance(density);
        ColumnSegment {
            reflected: r,
            transmitted: 1.0 - r,
            returned: if return_attenuation {
                self.back_transmittance(density)
            } else {
                1.0
            },
        }
    }
}

/// What a run of cubes along one column does to the light entering it from the eye's side,
/// as fractions of that light. The monoid of the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnSegment {
    /// R: fraction sent back towards the eye (Σ Iᵣₖ / I).
    pub reflected: f64,
    /// T: fraction transmitted out of the far end (Iₜ / I).
    pub transmitted: f64,
    /// B: fraction of light returning from behind the run that crosses it (A3; 1 when off).
    pub returned: f64,
}

impl ColumnSegment {
    /// The empty run: nothing reflected, everything transmitted.
    pub const IDENTITY: Self = Self {
        reflected: 0.0,
        transmitted: 1.0,
        returned: 1.0,
    };

    /// `self` in front, `behind` after it: (R₁ + T₁·B₁·R₂, T₁·T₂, B₁·B₂).
    #[inline]
    pub fn then(self, behind: Self) -> Self {
        Self {
            reflected: self.reflected + self.transmitted * self.returned * behind.reflected,
            transmitted: self.transmitted * behind.transmitted,
            returned: self.returned * behind.returned,
        }
    }
}

/// A column's part inside one slab: the particle segment up to the first obstacle voxel, and
/// that voxel's depth (absolute, counted from the eye) if the slab has one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlabColumn {
    /// The particles in front of the first obstacle (or the whole slab).
    pub segment: ColumnSegment,
    /// Depth of the first obstacle voxel in the slab, if any: the column stops there.
    pub hit: Option<u32>,
}

impl SlabColumn {
    /// An empty slab.
    pub const IDENTITY: Self = Self {
        segment: ColumnSegment::IDENTITY,
        hit: None,
    };

    /// `self` in front of `behind`: once a column has hit an obstacle nothing behind matters.
    #[inline]
    pub fn then(self, behind: Self) -> Self {
        if self.hit.is_some() {
            self
        } else {
            Self {
                segment: self.segment.then(behind.segment),
                hit: behind.hit,
            }
        }
    }
}

/// Fold the cubes `densities` (front first) of one column whose first cube sits at absolute
/// depth `first_depth`: the particle segment up to the first +∞ (obstacle) and its depth.
///
/// This is the monoid fold ([`ColumnSegment::then`] cube by cube). [`column_serial`] is the
/// report's literal loop; the two agree to rounding (see the tests).
pub fn fold_slab_column(
    optics: &CubeOptics,
    return_attenuation: bool,
    first_depth: u32,
    densities: impl IntoIterator<Item = f32>,
) -> SlabColumn {
    let mut acc = SlabColumn::IDENTITY;
    for (k, d) in densities.into_iter().enumerate() {
        if d == f32::INFINITY {
            acc.hit = Some(first_depth + k as u32);
            break;
        }
        acc.segment = acc.segment.then(optics.cube(d, return_attenuation));
    }
    acc
}

/// The report's column loop (Ch. 3.2) literally: Iₜ,₀ = I; Iᵣₖ = R(Nₖ)·Iₜ,ₖ₋₁ (times the
/// back-transmittance of the cubes in front under A3); Iₜ,ₖ = Iₜ,ₖ₋₁ − Iᵣₖ; stop at the first
/// obstacle. Returns ΣIᵣₖ, Iₜ in front of the obstacle (or at the end) and B as fractions of
/// I, with the obstacle's depth.
pub fn column_serial(
    optics: &CubeOptics,
    return_attenuation: bool,
    densities: &[f32],
) -> SlabColumn {
    let mut reflected = 0.0;
    let mut transmitted = 1.0;
    let mut returned = 1.0;
    let mut hit = None;
    for (k, &d) in densities.iter().enumerate() {
        if d == f32::INFINITY {
            hit = Some(k as u32);
            break;
        }
        let ir = optics.reflectance(d) * transmitted;
        reflected += ir * returned;
        transmitted -= ir;
        if return_attenuation {
            returned *= optics.back_transmittance(d);
        }
    }
    SlabColumn {
        segment: ColumnSegment {
            reflected,
            transmitted,
            returned,
        },
        hit,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Closed form vs term-by-term sum: each of the N terms is rounded once and the sum adds N
    /// roundings, so allow N·4 ε relative (plus the expm1/ln1p few-ulp error).
    fn sum_tolerance(n: u64) -> f64 {
        (n as f64 + 8.0) * 4.0 * f64::EPSILON
    }

    #[test]
    fn closed_form_equals_explicit_sum() {
        for &alpha in &[0.005, 0.01, 0.1, 0.5, 0.9] {
            for n in [0u64, 1, 2, 3, 10, 150, 1000, 5000] {
                let c = cube_reflectance(alpha, n as f64);
                let s = cube_reflectance_explicit_sum(alpha, n);
                assert!(
                    (c - s).abs() <= sum_tolerance(n) * s.max(f64::MIN_POSITIVE),
                    "α={alpha} N={n}: {c} vs {s}"
                );
            }
        }
        assert_eq!(cube_reflectance(0.005, 0.0), 0.0);
        assert!((cube_reflectance(0.005, 1.0) - 0.005).abs() < 4.0 * f64::EPSILON * 0.005);
    }

    #[test]
    fn table_matches_closed_form_and_saturates() {
        let r = ReportReadings::default();
        let optics = CubeOptics::new(&r);
        assert!(optics.saturated);
        for d in [0.0f32, 0.5, 0.999, 1.0, 1.5, 2.0, 149.9, 3000.0, 1e6, 1e30] {
            let n = (d as f64).floor();
            assert_eq!(optics.reflectance(d), cube_reflectance(0.005, n), "D={d}");
        }
        // one dense cube saturates at 1/(2 − α)
        assert_eq!(optics.reflectance(1e30), 1.0 / (2.0 - 0.005));
    }

    #[test]
    fn hand_computed_columns() {
        let optics = CubeOptics::new(&ReportReadings::default());
        // one plane: 255·α
        let one = column_serial(&optics, false, &[1.0]);
        assert!((255.0 * one.segment.reflected - 1.275).abs() < 1e-12);
        // D < a is invisible (A5 literal)
        let thin = column_serial(&optics, false, &[0.99; 150]);
        assert_eq!(thin.segment.reflected, 0.0);
        // N planes in one cube = N cubes of one plane? No: within a cube light is not dimmed by
        // Eq. 3.3 between planes but by (1−α)² per plane pair. Hand values for N = 2:
        // R(2) = α(1 + (1−α)²) = 0.005·(1 + 0.990025) = 0.009950125.
        let two = column_serial(&optics, false, &[2.0]);
        assert!((two.segment.reflected - 0.009_950_125).abs() < 1e-15);
        // two cubes of one plane each: α + (1−α)·α = 0.009975
        let pair = column_serial(&optics, false, &[1.0, 1.0]);
        assert!((pair.segment.reflected - 0.009_975).abs() < 1e-15);
        assert!((pair.segment.transmitted - 0.995 * 0.995).abs() < 1e-15);
        // obstacle at depth 2 stops the column after two particle cubes
        let hit = column_serial(&optics, false, &[1.0, 1.0, f32::INFINITY, 50.0]);
        assert_eq!(hit.hit, Some(2));
        assert_eq!(hit.segment.reflected, pair.segment.reflected);
        assert_eq!(hit.segment.transmitted, pair.segment.transmitted);
    }

    #[test]
    fn return_attenuation_option() {
        let optics = CubeOptics::new(&ReportReadings::default());
        // two one-plane cubes with A3: α + (1−α)·(1−α)·α
        let pair = column_serial(&optics, true, &[1.0, 1.0]);
        let expect = 0.005 + 0.995 * 0.995 * 0.005;
        assert!((pair.segment.reflected - expect).abs() < 1e-15);
    }

    fn dyadic_segment() -> impl Strategy<Value = ColumnSegment> {
        // Multiples of 1/16 in [0, 1]: every product and sum of three of them is exact in f64,
        // so associativity must hold bit for bit.
        (0u32..=16, 0u32..=16, 0u32..=16).prop_map(|(r, t, b)| ColumnSegment {
            reflected: r as f64 / 16.0,
            transmitted: t as f64 / 16.0,
            returned: b as f64 / 16.0,
        })
    }

    fn slab(seg: ColumnSegment, hit: Option<u32>) -> SlabColumn {
        SlabColumn { segment: seg, hit }
    }

    proptest! {
        #[test]
        fn segment_monoid_is_associative_exactly_on_dyadics(
            a in dyadic_segment(), b in dyadic_segment(), c in dyadic_segment()
        ) {
            prop_assert_eq!(a.then(b).then(c), a.then(b.then(c)));
            prop_assert_eq!(ColumnSegment::IDENTITY.then(a), a);
            prop_assert_eq!(a.then(ColumnSegment::IDENTITY), a);
        }

        #[test]
        fn slab_monoid_is_associative(
            a in dyadic_segment(), b in dyadic_segment(), c in dyadic_segment(),
            ha in proptest::option::of(0u32..5), hb in proptest::option::of(5u32..10),
            hc in proptest::option::of(10u32..15),
        ) {
            let (x, y, z) = (slab(a, ha), slab(b, hb), slab(c, hc));
            prop_assert_eq!(x.then(y).then(z), x.then(y.then(z)));
            prop_assert_eq!(SlabColumn::IDENTITY.then(x), x);
            prop_assert_eq!(x.then(SlabColumn::IDENTITY), x);
        }

        #[test]
        fn slabs_equal_serial_loop_within_one_f32_ulp(
            column in proptest::collection::vec(
                prop_oneof![8 => 0.0f32..400.0, 1 => Just(f32::INFINITY)], 1..300),
            cut in 1usize..40,
            attenuate in any::<bool>(),
        ) {
            let optics = CubeOptics::new(&ReportReadings::default());
            let serial = column_serial(&optics, attenuate, &column);
            let mut acc = SlabColumn::IDENTITY;
            for (s, chunk) in column.chunks(cut).enumerate() {
                let part = fold_slab_column(&optics, attenuate, (s * cut) as u32, chunk.iter().copied());
                acc = acc.then(part);
            }
            prop_assert_eq!(acc.hit, serial.hit);
            let ulps = |a: f64, b: f64| ((a as f32).to_bits() as i64 - (b as f32).to_bits() as i64).abs();
            prop_assert!(ulps(acc.segment.reflected, serial.segment.reflected) <= 1);
            prop_assert!(ulps(acc.segment.transmitted, serial.segment.transmitted) <= 1);
            // energy balance of Eq. 3.3 without A3: R + T = 1 to rounding
            if !attenuate && serial.hit.is_none() {
                prop_assert!((serial.segment.reflected + serial.segment.transmitted - 1.0).abs() < 1e-12);
            }
        }

        #[test]
        fn shuffling_a_column_keeps_the_pixel(
            (column, shuffled) in proptest::collection::vec(0.0f32..50.0, 1..100)
                .prop_flat_map(|c| (Just(c.clone()), Just(c).prop_shuffle()))
        ) {
            // ΣIᵣ = 1 − Π(1 − R(Nₖ)) over the column: any order of the cubes, not only the
            // reversed one, gives the same pixel
            let optics = CubeOptics::new(&ReportReadings::default());
            let a = column_serial(&optics, false, &column);
            let b = column_serial(&optics, false, &shuffled);
            prop_assert!((a.segment.reflected - b.segment.reflected).abs() < 1e-12);
        }
    }
}
