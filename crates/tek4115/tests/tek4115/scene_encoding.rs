//! Property tests of `encode_scene` on arbitrary scenes — points far off the canvas, NaN and
//! infinite coordinates, degenerate panels, non-ASCII text, rasters partly or wholly off
//! screen: encoding never fails, the stream decodes without error, every address is in the
//! 12-bit space, and the raster commands paint exactly the on-screen part of each raster.

use proptest::prelude::*;
use scene::{
    ColorMap, IndexedRaster, LineStyle, Panel, Point, Polyline, Primitive, Rgb8, Scene, TextLabel,
};
use tek4115::{Command, EncoderOptions, RasterEncoding, SceneEncodeOptions, decode, encode_scene};

fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -200.0f64..1500.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => -1.0e9f64..1.0e9,
    ]
}

fn point() -> impl Strategy<Value = Point> {
    (coord(), coord()).prop_map(|(x, y)| Point::new(x, y))
}

fn primitive() -> impl Strategy<Value = Primitive> {
    prop_oneof![
        (prop::collection::vec(point(), 0..8), any::<u8>(), 0u8..8).prop_map(
            |(points, color, s)| {
                Primitive::Polyline(Polyline {
                    points,
                    color,
                    style: LineStyle(s),
                })
            }
        ),
        (
            prop::collection::vec(point(), 0..8),
            any::<u8>(),
            prop::option::of(any::<u8>())
        )
            .prop_map(|(points, fill, outline)| Primitive::Panel(Panel {
                points,
                fill,
                outline
            })),
        (
            point(),
            0.0f64..100.0,
            -720.0f64..720.0,
            any::<u8>(),
            ".{0,12}"
        )
            .prop_map(
                |(origin, height, rotation_degrees, color, text)| Primitive::Text(TextLabel {
                    origin,
                    height,
                    rotation_degrees,
                    color,
                    text,
                })
            ),
        (
            0u32..1400,
            0u32..1100,
            1u32..12,
            1u32..8,
            1u32..5,
            any::<u8>()
        )
            .prop_map(|(left, bottom, w, h, s, seed)| {
                let px = (0..w * h).map(|i| (i as u8).wrapping_mul(seed)).collect();
                Primitive::Raster(IndexedRaster::new(left, bottom, w, h, s, px).unwrap())
            }),
    ]
}

fn encoding() -> impl Strategy<Value = RasterEncoding> {
    prop_oneof![
        Just(RasterEncoding::Auto),
        Just(RasterEncoding::RasterWrite),
        Just(RasterEncoding::Runlength {
            max_runs_per_command: None
        }),
        (1usize..60).prop_map(|n| RasterEncoding::Runlength {
            max_runs_per_command: Some(n)
        }),
    ]
}

/// Screen pixels of a raster inside 1280×1024.
fn visible_pixels(r: &IndexedRaster) -> u64 {
    let s = u64::from(r.pixel_size);
    let w = (u64::from(r.left) + u64::from(r.width) * s).min(1280);
    let h = (u64::from(r.bottom) + u64::from(r.height) * s).min(1024);
    w.saturating_sub(u64::from(r.left)) * h.saturating_sub(u64::from(r.bottom))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: super::common::cases(200), ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_scenes_encode_to_clean_streams(
        items in prop::collection::vec(primitive(), 0..12),
        background in 0u8..3,
        raster in encoding(),
        plain in any::<bool>(),
    ) {
        let colors = ColorMap::new((0..=255).map(Rgb8::grey).collect()).unwrap();
        let mut scene = Scene::tek4115(colors);
        scene.background = background;
        scene.items = items;
        let opts = SceneEncodeOptions {
            encoder: if plain { EncoderOptions::plain() } else { EncoderOptions::compact() },
            raster,
            init: true,
        };
        let mut bytes = Vec::new();
        let stats = encode_scene(&scene, &opts, &mut bytes).unwrap();
        prop_assert_eq!(stats.bytes, bytes.len() as u64);
        let mut painted = 0u64;
        let mut bpp = 8;
        for r in decode(&bytes) {
            let c = r.map_err(|e| TestCaseError::fail(e.to_string()))?.command;
            match &c {
                Command::Move(p) | Command::Draw(p) | Command::VectorAddress(p) => {
                    prop_assert!(p.x <= 4095 && p.y <= 4095);
                }
                Command::BeginPixelOperations { bits_per_pixel, .. } => bpp = *bits_per_pixel,
                Command::RasterWrite { pixel_count, .. } => painted += *pixel_count as u64,
                Command::RunlengthWrite(codes) => {
                    painted += codes.iter().map(|&c| u64::from(c as u16 >> bpp)).sum::<u64>()
                }
                Command::Unknown { .. } => prop_assert!(false, "unknown command {:?}", c),
                _ => {}
            }
        }
        let want: u64 = scene
            .items
            .iter()
            .map(|i| match i {
                Primitive::Raster(r) => visible_pixels(r),
                _ => 0,
            })
            .sum();
        prop_assert_eq!(painted, want);
        prop_assert_eq!(stats.raster_pixels, want);
    }
}
