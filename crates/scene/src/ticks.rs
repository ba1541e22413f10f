//! Axis ticks and number labels, for every producer's axes (contour maps, mesh axes boxes).
//!
//! Axis ticks are "nice" numbers (1, 2 or 5 × 10ⁿ steps, Heckbert 1990, *Graphics Gems*
//! "Nice numbers for graph labels") chosen for about [`AXIS_TICKS`] intervals. Numbers are
//! printed with just enough decimals to tell neighbouring labels apart: `d = ⌈−log₁₀ step⌉ + 1`
//! clamped to `0..=6` (e.g. step 0.09 → 3 decimals, step 0.25 → 2, step 10 → 0).

/// Target number of intervals on an axis.
pub const AXIS_TICKS: usize = 5;

/// The nice step for `intervals` intervals over `span`.
pub fn nice_step(span: f64, intervals: usize) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / intervals.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    let f = raw / p;
    let nice = if f < 1.5 {
        1.0
    } else if f < 3.0 {
        2.0
    } else if f < 7.0 {
        5.0
    } else {
        10.0
    };
    nice * p
}

/// Tick values `k·step` inside `[a, b]` for the nice step of [`AXIS_TICKS`] intervals.
pub fn axis_ticks(a: f64, b: f64) -> (Vec<f64>, f64) {
    let step = nice_step(b - a, AXIS_TICKS);
    // tolerance of a millionth of a step so that ends exactly on a tick keep it
    let eps = step * 1e-6;
    let first = ((a - eps) / step).ceil() as i64;
    let last = ((b + eps) / step).floor() as i64;
    let ticks = (first..=last).map(|k| k as f64 * step).collect();
    (ticks, step)
}

/// Decimals for labels `step` apart (module docs).
pub fn decimals_for(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 3;
    }
    ((-step.log10()).ceil() + 1.0).clamp(0.0, 6.0) as usize
}

/// `v` with `decimals` decimals, without a negative zero.
pub fn format_number(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ticks_and_labels() {
        let (t, step) = axis_ticks(0.0, 0.98611);
        assert_eq!(step, 0.2);
        assert_eq!(t.len(), 5);
        assert_eq!(decimals_for(0.2), 2);
        assert_eq!(decimals_for(0.09), 3);
        assert_eq!(decimals_for(10.0), 0);
        assert_eq!(format_number(-0.0001, 2), "0.00");
        assert_eq!(format_number(-1.25, 2), "-1.25");
        let (t, _) = axis_ticks(0.2, 0.99);
        assert_eq!(t.first().copied(), Some(0.2));
    }
}
