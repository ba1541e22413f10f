//! gnuplot interop: the emulator's picture of gnuplot's `tek410x` output of a plot has its lines
//! where gnuplot's own raster terminal (`png`, libgd, not antialiased) draws the same plot.
//!
//! Geometry. gnuplot's `tek410x` plots into terminal coordinates 0..4095 × 0..3130 (its
//! `T410XXMAX`/`T410XYMAX`, the 4107's 4096 × 3131); the emulator shows them through the
//! default window 4096 × 3277 units on 1280 × 1024 pixels (`coords.rs`), i.e. 3.2 units per
//! pixel on both axes, so gnuplot's plot covers the bottom 1280 × 978.4 pixels. The `png`
//! terminal is therefore asked for **1280 × 978** pixels: the same scale to within 0.04 %, so
//! a screen fraction lands on the same pixel column in both pictures and on the same row counted
//! from the bottom (±0.4 px at the top). Margins are fixed in screen fractions so that both
//! terminals place the border identically (their character sizes differ); tics and key are off
//! so only lines are compared.
//!
//! Needs `gnuplot` (Debian `gnuplot-nox`), so it is `#[ignore]`d: `cargo test` lists it as
//! ignored, and `.ci/run` installs gnuplot and runs it with `cargo test -- --ignored`.

use std::path::Path;

use super::common::{TempDir, gnuplot as run_gnuplot, unmatched};

/// How far (Chebyshev distance, pixels) a line pixel of one picture may be from the nearest line
/// pixel of the other. Budget: emulator rounding of a 12-bit address to a pixel (½), gnuplot's
/// own rounding to integer png coordinates (½), the 978 vs 978.4 row scale (≤ 0.4), and two
/// different line rasterisers (Bresenham vs libgd) each within ½ pixel of the ideal line:
/// about 2 pixels.
const LINE_POSITION_TOLERANCE_PX: i64 = 2;

/// The plot: the border, a straight line and a curve with strong slope changes, both in line
/// type 1: `tek410x` maps further line types to dashed SET LINE STYLEs (which the emulator draws
/// dashed, as the terminal would) while `png` draws every type solid.
const PLOT: &str = "set lmargin at screen 0.08; set rmargin at screen 0.96; \
    set bmargin at screen 0.08; set tmargin at screen 0.94; \
    unset key; unset tics; set samples 60; \
    plot [0:1] [-0.1:1.1] x with lines lt 1, 0.5 + 0.45 * sin(12 * x) * exp(-x) with lines lt 1";

fn gnuplot(terminal: &str, out: &Path) {
    let script = format!(
        "set terminal {terminal}; set output '{}'; {PLOT}",
        out.display()
    );
    let dir = out.parent().unwrap_or(Path::new("."));
    run_gnuplot(dir, &["-e".as_ref(), script.as_ref()]);
}

/// Lit pixels as a mask in bottom-up rows: `mask[y][x]`, `y` from the bottom.
fn mask(img: &image::RgbImage, lit: impl Fn(&image::Rgb<u8>) -> bool) -> Vec<Vec<bool>> {
    let h = img.height();
    (0..h)
        .map(|yb| {
            (0..img.width())
                .map(|x| lit(img.get_pixel(x, h - 1 - yb)))
                .collect()
        })
        .collect()
}

#[test]
#[ignore = "needs gnuplot"]
fn emulated_tek410x_lines_are_where_gnuplot_png_draws_them() {
    let dir = TempDir::new("emulator-gnuplot");
    let (tek, png) = (dir.0.join("plot.tek"), dir.0.join("plot.png"));
    gnuplot("tek410x", &tek);
    gnuplot("png size 1280,978 background '#ffffff'", &png);

    let bytes = std::fs::read(&tek).unwrap();
    let mut emu = tek4115::emulator::Emulator::new();
    emu.run_stream(&bytes).unwrap();
    assert_eq!(emu.summary().decode_errors, 0, "{}", emu.summary());
    let screen = emu.screen_rgb();
    let reference = image::open(&png).unwrap().to_rgb8();
    assert_eq!(reference.dimensions(), (1280, 978));

    // emulator: anything not background black; png: anything not white paper
    let e = mask(&screen, |p| p.0 != [0, 0, 0]);
    let g = mask(&reference, |p| p.0 != [255, 255, 255]);
    let (ne, ng) = (
        e.iter().flatten().filter(|&&b| b).count(),
        g.iter().flatten().filter(|&&b| b).count(),
    );
    // the border alone is ~2·(1126 + 880) pixels
    assert!(
        ne > 4000 && ng > 4000,
        "too few line pixels: emulator {ne}, png {ng}"
    );

    let r = LINE_POSITION_TOLERANCE_PX;
    let stray = unmatched(&e, &g, r, |_, _| true);
    let missing = unmatched(&g, &e, r, |_, _| true);
    assert!(
        stray.is_empty(),
        "{} emulator line pixels are more than {LINE_POSITION_TOLERANCE_PX} px from any gnuplot \
         png line, e.g. {:?}",
        stray.len(),
        &stray[..stray.len().min(10)]
    );
    assert!(
        missing.is_empty(),
        "{} gnuplot png line pixels have no emulator line within {LINE_POSITION_TOLERANCE_PX} px, \
         e.g. {:?}",
        missing.len(),
        &missing[..missing.len().min(10)]
    );
}
