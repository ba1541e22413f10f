//! Every iso-line label reads upright on the screen: the baseline of its text, as the sinks lay
//! out the glyphs (origin snapped to a terminal address, rotation as SET GRAPHTEXT ROTATION
//! carries it), runs left to right — a non-negative x component in screen pixels — on maps whose
//! lines run every way: a pressure map of airfoil taps against angle of attack (its lines near
//! the trailing edge run up and down) and rings (every direction, half of them right to left).

use contour::map::ISOLINE_LABEL_HEIGHT;
use contour::{LevelChoice, contour_map};
use interp::{Grid, linspace};
use scene::TextLabel;

use crate::isoline_labels::{options, texts};

/// The baseline direction of a label in screen pixels (x right, y down), from its first glyph
/// cell to the end of its last.
fn screen_baseline(t: &TextLabel) -> (f64, f64) {
    let (origin, style) = scene::address::label_text_style(t).expect("label on the screen");
    let origin = (f64::from(origin.0), f64::from(origin.1));
    let end = scene::font::layout_text(origin, &style, &scene::address::label_bytes(t), |_| {});
    let (a, b) = (
        scene::address::terminal_to_pixel(origin),
        scene::address::terminal_to_pixel(end),
    );
    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
    // terminal_to_pixel gives pixel rows from the top: y grows downward
    (dx, dy)
}

fn labels_read_upright(fine: &Grid, levels: usize, size: (u32, u32)) -> usize {
    let map = contour_map(fine, &options(LevelChoice::Count(levels), None, size)).unwrap();
    let labels: Vec<&TextLabel> = texts(&map.scene)
        .into_iter()
        .filter(|t| t.height == ISOLINE_LABEL_HEIGHT)
        .collect();
    assert_eq!(labels.len(), map.labels.len());
    for t in &labels {
        let (dx, dy) = screen_baseline(t);
        let len = dx.hypot(dy);
        assert!(len > 0.0, "{:?}", t.text);
        assert!(
            dx >= -1e-9 * len,
            "{:?} at {}° reads right to left: baseline ({dx}, {dy}) px",
            t.text,
            t.rotation_degrees
        );
    }
    for l in &map.labels {
        assert!(
            l.rotation_degrees > -90.0 && l.rotation_degrees <= 90.0,
            "{l:?}"
        );
    }
    labels.len()
}

#[test]
fn taps_against_angle_of_attack() {
    // x/c along the chord, α from −4° to 16°: suction peak at the leading edge growing with α,
    // recovering towards the trailing edge, where the lines run up and down
    let cp = |x: f64, alpha: f64| {
        let a = alpha.to_radians();
        -2.0 * a * ((1.0 - x) / (x + 0.03)).sqrt() - 0.4 * (1.0 - (2.0 * x - 1.0).powi(2))
            + 0.25 * x
    };
    let g = Grid::from_fn(linspace(0.0, 1.0, 41), linspace(-4.0, 16.0, 41), cp).unwrap();
    let fine = interp::refine(&g, 4, 4).unwrap();
    let n = labels_read_upright(&fine, 24, (720, 720));
    assert!(n >= 10, "{n} labels");
}

#[test]
fn rings_in_every_direction() {
    let g = Grid::from_fn(linspace(-1.0, 1.0, 61), linspace(-1.0, 1.0, 61), |x, y| {
        x.hypot(y) + 0.05 * (3.0 * x).sin()
    })
    .unwrap();
    let n = labels_read_upright(&g, 8, (700, 700));
    assert!(n >= 12, "{n} labels");
}
