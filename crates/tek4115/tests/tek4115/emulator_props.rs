//! Property tests of the emulator: untrusted bytes and arbitrary command sequences never panic
//! or fail in lenient mode, chunked streaming gives the same screen, and random panels and
//! polylines paint exactly what the direct scene render paints.

use proptest::prelude::*;
use scene::{ColorMap, LineStyle, Panel, Point, Polyline, Primitive, Scene};
use tek4115::emulator::{Emulator, EmulatorOptions};
use tek4115::{ColorMapEntry, Command, Real, StreamDecoder, Xy};

fn xy() -> impl Strategy<Value = Xy> {
    (0u16..=4095, 0u16..=4095).prop_map(|(x, y)| Xy::new(x, y))
}

fn command() -> impl Strategy<Value = Command> {
    let i = any::<i16>();
    prop_oneof![
        xy().prop_map(Command::Move),
        xy().prop_map(Command::Draw),
        xy().prop_map(Command::DrawMarker),
        xy().prop_map(Command::VectorAddress),
        Just(Command::EnterVectorMode),
        Just(Command::EnterMarkerMode),
        Just(Command::EnterAlphaMode),
        Just(Command::Page),
        Just(Command::EndPanel),
        (xy(), i).prop_map(|(start, draw_boundary)| Command::BeginPanelBoundary {
            start,
            draw_boundary
        }),
        i.prop_map(Command::SetLineIndex),
        i.prop_map(Command::SetLineStyle),
        i.prop_map(Command::SetMarkerType),
        i.prop_map(Command::SetFillPattern),
        i.prop_map(Command::SetTextIndex),
        (i, i, i).prop_map(|(width, height, spacing)| Command::SetGraphtextSize {
            width,
            height,
            spacing
        }),
        (i, -40i16..40).prop_map(|(mantissa, exponent)| Command::SetGraphtextRotation(Real {
            mantissa,
            exponent
        })),
        proptest::collection::vec(any::<u8>(), 0..20).prop_map(Command::GraphicText),
        (xy(), xy()).prop_map(|(lower_left, upper_right)| Command::SetWindow {
            lower_left,
            upper_right
        }),
        (i, i, i).prop_map(|(coordinates, overlay, grey)| Command::SetColorMode {
            coordinates,
            overlay,
            grey
        }),
        proptest::collection::vec((i, i, i, i), 0..4).prop_map(|v| Command::SetSurfaceColorMap {
            surface: 1,
            entries: v
                .into_iter()
                .map(|(index, c1, c2, c3)| ColorMapEntry { index, c1, c2, c3 })
                .collect()
        }),
        (i, i, i).prop_map(|(surface, alu_mode, bits_per_pixel)| {
            Command::BeginPixelOperations {
                surface,
                alu_mode,
                bits_per_pixel,
            }
        }),
        (xy(), xy()).prop_map(|(first, second)| Command::SetPixelViewport { first, second }),
        xy().prop_map(Command::SetPixelBeamPosition),
        (i, proptest::collection::vec(any::<u8>(), 0..40)).prop_map(|(pixel_count, packed)| {
            Command::RasterWrite {
                pixel_count,
                packed,
            }
        }),
        proptest::collection::vec(i, 0..10).prop_map(Command::RunlengthWrite),
        proptest::collection::vec(i, 0..4).prop_map(Command::SetSurfaceDefinitions),
    ]
}

/// The emulator properties' proptest configuration: [`DEFAULT_CASES`] cases, or
/// `PROPTEST_CASES` when set.
fn config() -> ProptestConfig {
    ProptestConfig {
        cases: super::common::cases(DEFAULT_CASES),
        ..ProptestConfig::default()
    }
}

/// Cases per emulator property when `PROPTEST_CASES` is not set (each case emulates a whole
/// 1280 × 1024 screen, so the default stays small; CI raises it once).
const DEFAULT_CASES: u32 = 32;

/// The properties below run exactly as many cases as `PROPTEST_CASES` asks for (32 without it):
/// a fixed `with_cases` would silently ignore the variable.
#[test]
fn case_count_follows_proptest_cases() {
    let expected = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(DEFAULT_CASES);
    let mut runner = proptest::test_runner::TestRunner::new(config());
    let ran = std::cell::Cell::new(0u32);
    runner
        .run(&any::<u8>(), |_| {
            ran.set(ran.get() + 1);
            Ok(())
        })
        .unwrap();
    assert_eq!(ran.get(), expected);
}

proptest! {
    // 32 cases unless PROPTEST_CASES says otherwise (`.ci/run` raises it for one pass)
    #![proptest_config(config())]

    #[test]
    fn arbitrary_bytes_never_panic_and_are_all_counted(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        let mut emu = Emulator::new();
        prop_assert!(emu.run_stream(&bytes).is_ok());
        prop_assert_eq!(emu.summary().bytes, bytes.len() as u64);
        prop_assert_eq!(emu.screen_indices().len(), 1280 * 1024);
    }

    #[test]
    fn arbitrary_commands_never_fail_when_lenient(cmds in proptest::collection::vec(command(), 0..60)) {
        let mut emu = Emulator::new();
        for c in &cmds {
            prop_assert!(emu.execute(c).is_ok());
        }
        prop_assert_eq!(emu.summary().commands(), cmds.len() as u64);
        let _ = emu.screen_rgb();
    }

    #[test]
    fn chunked_streaming_gives_the_same_screen(cuts in proptest::collection::vec(1usize..300, 1..20)) {
        let bytes = super::common::fixture_bytes("emulator/gnuplot-demo.tek");
        let mut whole = Emulator::new();
        whole.run_stream(&bytes).unwrap();
        let mut emu = Emulator::new();
        let mut dec = StreamDecoder::new();
        let mut pos = 0;
        for c in cuts.iter().cycle() {
            if pos >= bytes.len() { break; }
            let end = (pos + c).min(bytes.len());
            dec.push(&bytes[pos..end]);
            pos = end;
            while let Some(item) = dec.next_item() {
                emu.execute_decoded(item).unwrap();
            }
        }
        dec.finish();
        while let Some(item) = dec.next_item() {
            emu.execute_decoded(item).unwrap();
        }
        prop_assert!(emu.screen_indices() == whole.screen_indices());
    }

    #[test]
    fn random_panels_and_lines_match_the_scene_render(
        polys in proptest::collection::vec(
            (proptest::collection::vec((0u16..200, 0u16..150), 3..9), 1u8..6, proptest::option::of(1u8..6)),
            1..4),
        lines in proptest::collection::vec(proptest::collection::vec((0u16..200, 0u16..150), 2..6), 0..4),
    ) {
        let mut s = Scene::tek4115(ColorMap::grey_ramp(8).unwrap());
        // one terminal unit per pixel, so scene pixels and addresses coincide
        let mut cmds = vec![Command::SetWindow { lower_left: Xy::new(0, 0), upper_right: Xy::new(1279, 1023) }];
        let pt = |&(x, y): &(u16, u16)| Point::new(f64::from(x), f64::from(y));
        for (v, fill, outline) in &polys {
            s.items.push(Primitive::Panel(Panel { points: v.iter().map(pt).collect(), fill: *fill, outline: *outline }));
            cmds.push(Command::SetFillPattern(-i16::from(*fill)));
            if let Some(o) = outline { cmds.push(Command::SetLineIndex(i16::from(*o))); }
            cmds.push(Command::BeginPanelBoundary { start: Xy::new(v[0].0, v[0].1), draw_boundary: i16::from(outline.is_some()) });
            for p in &v[1..] { cmds.push(Command::Draw(Xy::new(p.0, p.1))); }
            cmds.push(Command::EndPanel);
        }
        for (k, v) in lines.iter().enumerate() {
            s.items.push(Primitive::Polyline(Polyline { points: v.iter().map(pt).collect(), color: 7 - k as u8, style: LineStyle(0) }));
            cmds.push(Command::SetLineIndex(7 - k as i16));
            cmds.push(Command::Move(Xy::new(v[0].0, v[0].1)));
            for p in &v[1..] { cmds.push(Command::Draw(Xy::new(p.0, p.1))); }
        }
        let mut emu = Emulator::with_options(EmulatorOptions { strict: true, ..Default::default() });
        for c in &cmds { emu.execute(c).unwrap(); }
        prop_assert!(emu.screen_indices() == s.render_indices().as_slice());
    }
}
