//! Liang–Barsky line clipping (Liang & Barsky 1984; Foley & van Dam §3.12), shared by the
//! encoder (segments clipped to the 12-bit address space) and the emulator (segments with far
//! off-screen endpoints clipped before Bresenham).

/// An axis-aligned clip rectangle `xmin ≤ x ≤ xmax`, `ymin ≤ y ≤ ymax`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ClipRect {
    /// Smallest x kept.
    pub xmin: f64,
    /// Largest x kept.
    pub xmax: f64,
    /// Smallest y kept.
    pub ymin: f64,
    /// Largest y kept.
    pub ymax: f64,
}

/// The parameter interval `[t0, t1] ⊆ [0, 1]` of the segment `a + t·(b − a)` that lies inside
/// `rect` (closed), or `None` if no part of it does.
pub(crate) fn liang_barsky(a: (f64, f64), b: (f64, f64), rect: ClipRect) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - rect.xmin),
        (dx, rect.xmax - a.0),
        (-dy, a.1 - rect.ymin),
        (dy, rect.ymax - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;

    const UNIT: ClipRect = ClipRect {
        xmin: 0.0,
        xmax: 1.0,
        ymin: 0.0,
        ymax: 1.0,
    };

    #[test]
    fn inside_crossing_and_outside() {
        assert_eq!(
            liang_barsky((0.25, 0.5), (0.75, 0.5), UNIT),
            Some((0.0, 1.0))
        );
        assert_eq!(
            liang_barsky((-1.0, 0.5), (3.0, 0.5), UNIT),
            Some((0.25, 0.5))
        );
        assert_eq!(liang_barsky((-1.0, 2.0), (2.0, 2.0), UNIT), None);
        assert_eq!(liang_barsky((2.0, -1.0), (3.0, 2.0), UNIT), None);
        // touching a corner is inside (closed rectangle)
        assert_eq!(
            liang_barsky((-1.0, 1.0), (1.0, -1.0), UNIT),
            Some((0.5, 0.5))
        );
    }
}
