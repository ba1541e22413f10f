//! The emulator's picture of our own streams equals the direct render: a scene with rasters,
//! polylines and panels → `encode_scene` → bytes → decoder → emulator must give exactly
//! `Scene::render_rgb()` (design.md quality bar), in strict mode (nothing unknown or unmodelled).

use scene::{ColorMap, IndexedRaster, LineStyle, Panel, Point, Polyline, Primitive, Rgb8, Scene};
use tek4115::emulator::{Emulator, EmulatorOptions};
use tek4115::{ColorCoordinates, EncoderOptions, RasterEncoding, SceneEncodeOptions, encode_scene};

/// RGB-percent colour maps (the encoder's default, the only confirmed colour mode) carry 101
/// levels per component, so a 0..255 component read back may differ by one level
/// (`color_mode::percent_from_u8` / `u8_from_percent`, tested in the protocol crate).
const RGB_PERCENT_LEVEL_TOLERANCE: i16 = 1;

/// Vertices with fractional coordinates may round to a neighbouring pixel after the trip through
/// 12-bit terminal space (3.2 units per pixel: a coordinate within ~0.16 px of a half pixel can
/// round the other way), so lines drawn from them may sit one pixel off, never more.
const FRACTIONAL_ENDPOINT_TOLERANCE_PX: i64 = 1;

fn palette() -> ColorMap {
    let mut c: Vec<Rgb8> = ColorMap::grey_ramp(200).unwrap().entries().to_vec();
    c.extend([
        Rgb8::new(255, 0, 0),
        Rgb8::new(0, 200, 0),
        Rgb8::new(30, 60, 255),
        Rgb8::new(255, 255, 0),
        Rgb8::new(17, 34, 51),
    ]);
    ColorMap::new(c).unwrap()
}

fn integer_scene(background: u8) -> Scene {
    let mut s = Scene::tek4115(palette());
    s.background = background;
    // a 150×40 raster of 3×3 display units (the report's particle images) with many runs
    let (w, h) = (150u32, 40u32);
    let px: Vec<u8> = (0..w * h)
        .map(|i| ((i % w) * 199 / w + (i / w) % 3) as u8)
        .collect();
    s.items.push(Primitive::Raster(
        IndexedRaster::new(20, 600, w, h, 3, px).unwrap(),
    ));
    // a 1-pixel raster with noise-like content (RASTER WRITE wins over runlength)
    let px: Vec<u8> = (0..97u32 * 31).map(|i| (i * 7919 % 199) as u8).collect();
    s.items.push(Primitive::Raster(
        IndexedRaster::new(700, 900, 97, 31, 1, px).unwrap(),
    ));
    // a raster clipped by the screen's right edge
    s.items.push(Primitive::Raster(
        IndexedRaster::new(1250, 10, 40, 5, 2, vec![201; 200]).unwrap(),
    ));
    // polylines in all directions, integer vertices
    let pts = |v: &[(f64, f64)]| v.iter().map(|&(x, y)| Point::new(x, y)).collect();
    s.items.push(Primitive::Polyline(Polyline {
        points: pts(&[
            (10.0, 10.0),
            (1270.0, 15.0),
            (1270.0, 1000.0),
            (640.0, 512.0),
            (11.0, 1013.0),
            (10.0, 10.0),
        ]),
        color: 200,
        style: LineStyle(0),
    }));
    for k in 0..40 {
        let a = f64::from(k) * std::f64::consts::PI / 20.0;
        let (cx, cy) = (900.0, 300.0);
        s.items.push(Primitive::Polyline(Polyline {
            points: pts(&[
                (cx, cy),
                (
                    (cx + 250.0 * a.cos()).round(),
                    (cy + 250.0 * a.sin()).round(),
                ),
            ]),
            color: 201 + (k % 4) as u8,
            style: LineStyle(0),
        }));
    }
    // panels: a convex one with an outline, a concave self-overlapping one without
    s.items.push(Primitive::Panel(Panel {
        points: pts(&[
            (100.0, 100.0),
            (400.0, 120.0),
            (380.0, 400.0),
            (90.0, 350.0),
        ]),
        fill: 202,
        outline: Some(203),
    }));
    s.items.push(Primitive::Panel(Panel {
        points: pts(&[
            (500.0, 100.0),
            (600.0, 400.0),
            (700.0, 100.0),
            (450.0, 300.0),
            (750.0, 300.0),
        ]),
        fill: 201,
        outline: None,
    }));
    s
}

fn emulate(scene: &Scene, opts: &SceneEncodeOptions) -> Emulator {
    let mut bytes = Vec::new();
    encode_scene(scene, opts, &mut bytes).unwrap();
    let mut emu = Emulator::with_options(EmulatorOptions {
        strict: true,
        ..Default::default()
    });
    emu.run_stream(&bytes)
        .unwrap_or_else(|e| panic!("our own stream is not fully modelled: {e}"));
    assert_eq!(emu.summary().not_modelled(), 0);
    assert_eq!(emu.summary().decode_errors, 0);
    assert_eq!(emu.summary().bytes, bytes.len() as u64);
    emu
}

fn assert_same(name: &str, a: &image::RgbImage, b: &image::RgbImage) {
    assert_eq!(a.dimensions(), b.dimensions());
    let diff: Vec<(u32, u32)> = a
        .enumerate_pixels()
        .filter(|(x, y, p)| b.get_pixel(*x, *y) != *p)
        .map(|(x, y, _)| (x, y))
        .take(10)
        .collect();
    assert!(diff.is_empty(), "{name}: pixels differ, first at {diff:?}");
}

#[test]
fn emulated_stream_equals_direct_render() {
    let machine = |mut o: EncoderOptions| {
        o.color_coordinates = ColorCoordinates::MachineRgb;
        o
    };
    for background in [0u8, 204] {
        let scene = integer_scene(background);
        let direct = scene.render_rgb();
        let direct_indices = scene.render_indices();
        for (label, encoder, raster) in [
            (
                "compact/auto",
                EncoderOptions::compact(),
                RasterEncoding::Auto,
            ),
            ("plain/auto", EncoderOptions::plain(), RasterEncoding::Auto),
            (
                "machine-rgb/runlength-50",
                machine(EncoderOptions::compact()),
                RasterEncoding::Runlength {
                    max_runs_per_command: Some(50),
                },
            ),
            (
                "machine-rgb/runlength-rows",
                machine(EncoderOptions::compact()),
                RasterEncoding::Runlength {
                    max_runs_per_command: None,
                },
            ),
            (
                "machine-rgb/raster-write",
                machine(EncoderOptions::plain()),
                RasterEncoding::RasterWrite,
            ),
        ] {
            let opts = SceneEncodeOptions {
                encoder,
                raster,
                init: true,
            };
            let emu = emulate(&scene, &opts);
            let name = format!("{label}, background {background}");
            assert!(
                emu.screen_indices() == direct_indices.as_slice(),
                "{name}: indices differ"
            );
            let got = emu.screen_rgb();
            if encoder.color_coordinates == ColorCoordinates::MachineRgb {
                assert_same(&name, &got, &direct);
            } else {
                let worst = got
                    .pixels()
                    .zip(direct.pixels())
                    .flat_map(|(a, b)| {
                        (0..3).map(move |k| (i16::from(a[k]) - i16::from(b[k])).abs())
                    })
                    .max()
                    .unwrap_or(0);
                assert!(
                    worst <= RGB_PERCENT_LEVEL_TOLERANCE,
                    "{name}: colour off by {worst}"
                );
            }
        }
    }
}

#[test]
fn fractional_endpoints_land_within_one_pixel() {
    let mut s = Scene::tek4115(palette());
    for k in 0..200 {
        let t = f64::from(k);
        s.items.push(Primitive::Polyline(Polyline {
            points: vec![
                Point::new(13.37 + t * 6.1, 20.5 + t * 0.77),
                Point::new(40.49 + t * 5.3, 900.52 - t * 2.9),
            ],
            color: 201,
            style: LineStyle(0),
        }));
    }
    let direct = s.render_indices();
    let emu = emulate(&s, &SceneEncodeOptions::default());
    let got = emu.screen_indices();
    let w = 1280i64;
    let near = |buf: &[u8], x: i64, y: i64, c: u8| {
        let r = FRACTIONAL_ENDPOINT_TOLERANCE_PX;
        (-r..=r).any(|dy| {
            (-r..=r).any(|dx| {
                let (xx, yy) = (x + dx, y + dy);
                (0..1280).contains(&xx)
                    && (0..1024).contains(&yy)
                    && buf[(yy * w + xx) as usize] == c
            })
        })
    };
    let mut differing = 0;
    for i in 0..direct.len() {
        if direct[i] != got[i] {
            differing += 1;
            let (x, y) = (i as i64 % w, i as i64 / w);
            if direct[i] != 0 {
                assert!(
                    near(got, x, y, direct[i]),
                    "direct pixel ({x},{y}) has no emulated neighbour"
                );
            }
            if got[i] != 0 {
                assert!(
                    near(&direct, x, y, got[i]),
                    "emulated pixel ({x},{y}) has no direct neighbour"
                );
            }
        }
    }
    // most pixels agree exactly; only lines whose endpoints straddle a half pixel move
    let lit = direct.iter().filter(|&&c| c != 0).count();
    assert!(
        differing * 4 < lit,
        "{differing} of {lit} line pixels differ"
    );
}

#[test]
fn snapped_fractional_endpoints_match_exactly() {
    // the same fractional lines as above, snapped to terminal addresses: no pixel may differ
    let mut s = Scene::tek4115(palette());
    for k in 0..200 {
        let t = f64::from(k);
        s.items.push(Primitive::Polyline(Polyline {
            points: vec![
                Point::new(13.37 + t * 6.1, 20.5 + t * 0.77),
                Point::new(40.49 + t * 5.3, 900.52 - t * 2.9),
                Point::new(600.25 + t * 0.5, 700.5),
            ],
            color: 201,
            style: LineStyle(0),
        }));
    }
    s.items.push(Primitive::Panel(Panel {
        points: vec![
            Point::new(900.3, 100.49),
            Point::new(1100.77, 130.5),
            Point::new(1010.5, 400.51),
        ],
        fill: 202,
        outline: Some(203),
    }));
    s.snap_to_terminal_addresses();
    let emu = emulate(&s, &SceneEncodeOptions::default());
    assert!(emu.screen_indices() == s.render_indices().as_slice());
}

#[test]
fn text_labels_match_the_direct_render_exactly() {
    let mut s = Scene::tek4115(palette());
    for (k, (h, rot)) in [
        (12.0, 0.0),
        (18.5, 90.0),
        (7.0, 0.0),
        (30.0, 270.0),
        (15.0, 180.0),
    ]
    .into_iter()
    .enumerate()
    {
        s.items.push(Primitive::Text(scene::TextLabel {
            origin: Point::new(100.3 + 200.0 * k as f64, 500.7 - 37.0 * k as f64),
            height: h,
            rotation_degrees: rot,
            color: 200 + k as u8,
            text: "Cp -0.25 x/c {ONERA} M6 é".into(),
        }));
    }
    let direct = s.render_indices();
    assert!(
        direct.iter().filter(|&&c| c != 0).count() > 1000,
        "text drawn"
    );
    let emu = emulate(&s, &SceneEncodeOptions::default());
    assert!(emu.screen_indices() == direct.as_slice());
}
