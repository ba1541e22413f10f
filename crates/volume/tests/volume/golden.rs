//! A tiny golden picture: a 32³ analytic volume (a smoke ball in front of a sphere) rendered with
//! the report's defaults must reproduce `fixtures/volume/ball_sphere_32.png` exactly (grey levels,
//! zoom 1), through the workspace's one golden rule (`testkit::check_luma`). Regenerate with
//! `TUNNELVIS_BLESS=1 cargo test -p tunnelvis-volume --test volume golden::` and look at the picture
//! before committing it.

use std::path::PathBuf;
use volume::display::DisplayImage;
use volume::render::{RenderOptions, render_volume};
use volume::{Dims, Volume};

fn analytic_volume() -> Volume {
    let n = 32;
    let dims = Dims::new(n, n, n).unwrap();
    let data = (0..dims.len())
        .map(|idx| {
            let (i, j, k) = (idx % n, idx / n % n, idx / (n * n));
            let (x, y, z) = (i as f64 - 12.0, j as f64 - 14.0, k as f64 - 8.0);
            let (sx, sy, sz) = (i as f64 - 18.0, j as f64 - 17.0, k as f64 - 20.0);
            if sx * sx + sy * sy + sz * sz < 64.0 {
                f32::INFINITY
            } else {
                // rational fall-off: no libm, so the bytes are the same on every platform
                (60.0 / (1.0 + (x * x + y * y + z * z) / 20.0)) as f32
            }
        })
        .collect();
    Volume::new(dims, data).unwrap()
}

#[test]
fn ball_and_sphere_match_the_golden_png() {
    let view = render_volume(&analytic_volume(), &RenderOptions::default()).unwrap();
    let image = DisplayImage::from_rendering(&view);
    let golden =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/volume/ball_sphere_32.png");
    let levels = image.levels();
    let picture =
        image::GrayImage::from_raw(image.width as u32, image.height as u32, levels.clone())
            .expect("one grey level per display unit");
    assert_eq!(picture.dimensions(), (32, 32));
    testkit::check_luma("ball and sphere", &golden, &picture);
    // the sphere is in the picture and lit at its centre, the ball is visible
    assert!(levels.iter().any(|&l| l > 200));
}
