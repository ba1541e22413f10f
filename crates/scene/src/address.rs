//! Terminal addresses in scene space: the 12-bit grid every vector, panel vertex and text
//! origin of the 4115 lands on, and the quantisation every sink applies to it.
//!
//! The 4115 sink maps scene pixels to terminal units with the window `(0, 0)–(4095, 3276)`
//! (`tek4115::coords::DEFAULT_WINDOW`, tested equal to [`UNITS_PER_PIXEL`]): 4096/1280 units per
//! pixel in x, 3277/1024 in y; a pixel position goes to the nearest address
//! `round(p·u)` and back to the pixel `round(t/u)`. A vertex that is not already the image of
//! an address can therefore end on a different pixel in the emulator than in the direct render
//! (which rounds `p` itself). [`snap`] moves a point onto the exact pixel position of its
//! nearest address, and [`crate::Scene::snap_to_terminal_addresses`] does so for a whole scene,
//! so that the PNG and the emulator's screen share every end point.
//!
//! Text labels are quantised the way the 4115 sink sends them ([`label_text_style`]): origin at
//! the nearest address, cell height in whole terminal units, width and spacing from it by the
//! fixed proportions of [`crate::font`].

use crate::font::{TEXT_SPACING_PER_HEIGHT, TEXT_WIDTH_PER_HEIGHT, TextStyle};
use crate::{Point, TEK4115_HEIGHT, TEK4115_WIDTH, TextLabel};

/// The largest 12-bit terminal address on either axis.
pub const ADDRESS_MAX: f64 = 4095.0;

/// Terminal units per screen pixel `(x, y)` of the window the 4115 sink sets: 4096 units over
/// 1280 pixels and 3277 units over 1024 pixels.
pub const UNITS_PER_PIXEL: (f64, f64) = (
    4096.0 / TEK4115_WIDTH as f64,
    3277.0 / TEK4115_HEIGHT as f64,
);

/// A scene point in continuous terminal units (`p · u`).
pub fn to_terminal(p: Point) -> (f64, f64) {
    (p.x * UNITS_PER_PIXEL.0, p.y * UNITS_PER_PIXEL.1)
}

/// The nearest terminal address of a continuous terminal position, clamped to `0..=4095`.
pub fn nearest_address(t: (f64, f64)) -> (u16, u16) {
    let c = |v: f64| v.round().clamp(0.0, ADDRESS_MAX) as u16;
    (c(t.0), c(t.1))
}

/// The screen pixel a terminal position lands on (`round(t/u)`, the emulator's rule).
pub fn terminal_to_pixel(t: (f64, f64)) -> (i64, i64) {
    (
        (t.0 / UNITS_PER_PIXEL.0).round() as i64,
        (t.1 / UNITS_PER_PIXEL.1).round() as i64,
    )
}

/// The exact scene position of a terminal address (`t/u`).
pub fn address_to_point(a: (u16, u16)) -> Point {
    Point::new(
        f64::from(a.0) / UNITS_PER_PIXEL.0,
        f64::from(a.1) / UNITS_PER_PIXEL.1,
    )
}

/// `p` moved onto the scene position of its nearest terminal address. Points outside the
/// address space (or not finite) are returned unchanged: sinks clip them.
pub fn snap(p: Point) -> Point {
    let t = to_terminal(p);
    let inside = |v: f64| (0.0..=ADDRESS_MAX).contains(&v);
    if inside(t.0) && inside(t.1) {
        address_to_point(nearest_address(t))
    } else {
        p
    }
}

/// A label's origin address and text style in terminal units, exactly as the 4115 sink sends
/// them (SET GRAPHTEXT SIZE with height `round(h·u_y)` clamped to 1..=4095, width
/// `round(height·39/59)` at least 1, spacing `round(height·12/59)`; MOVE to the nearest address),
/// or `None` when the origin lies off the address space or the text is empty.
pub fn label_text_style(label: &TextLabel) -> Option<((u16, u16), TextStyle)> {
    let (ox, oy) = to_terminal(label.origin);
    if !(0.0..=ADDRESS_MAX).contains(&ox) || !(0.0..=ADDRESS_MAX).contains(&oy) {
        return None;
    }
    if label.text.is_empty() {
        return None;
    }
    let h = (label.height * UNITS_PER_PIXEL.1)
        .round()
        .clamp(1.0, ADDRESS_MAX);
    Some((
        nearest_address((ox, oy)),
        TextStyle {
            width: (h * TEXT_WIDTH_PER_HEIGHT).round().max(1.0),
            height: h,
            spacing: (h * TEXT_SPACING_PER_HEIGHT).round(),
            rotation_degrees: label.rotation_degrees.rem_euclid(360.0),
        },
    ))
}

/// The label's text as the bytes sinks draw: printable ASCII kept, everything else `?`.
pub fn label_bytes(label: &TextLabel) -> Vec<u8> {
    label
        .text
        .chars()
        .map(|c| {
            if (' '..='~').contains(&c) {
                c as u8
            } else {
                b'?'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snapped_points_round_trip_through_addresses() {
        for i in 0..2000 {
            let p = Point::new(i as f64 * 0.613, 1023.0 - i as f64 * 0.4999);
            let s = snap(p);
            let a = nearest_address(to_terminal(s));
            assert_eq!(address_to_point(a), s);
            // the direct render's rounding and the emulator's agree on a snapped point
            let px = terminal_to_pixel((f64::from(a.0), f64::from(a.1)));
            assert_eq!(px, (s.x.round() as i64, s.y.round() as i64), "{p:?}");
            assert!((s.x - p.x).abs() <= 0.5 / UNITS_PER_PIXEL.0 + 1e-12);
        }
        let off = Point::new(-3.0, 5.0);
        assert_eq!(snap(off), off);
    }
}
