//! Property tests of the emulator: untrusted bytes (in both grammars) and arbitrary command
//! sequences (issue 25's 4014, dialog, segment, view and fill-pattern commands among them) never
//! panic or fail in lenient mode, chunked streaming gives the same screen in both grammars, and
//! random panels and polylines paint exactly what the direct scene render paints.

use proptest::prelude::*;
use scene::{ColorMap, LineStyle, Panel, Point, Polyline, Primitive, Scene};
use tek4115::emulator::{DialogStart, Emulator, EmulatorOptions};
use tek4115::{ColorMapEntry, Command, Grammar, Real, StreamDecoder, Xy};

fn xy() -> impl Strategy<Value = Xy> {
    (0u16..=4095, 0u16..=4095).prop_map(|(x, y)| Xy::new(x, y))
}

fn real() -> impl Strategy<Value = Real> {
    (any::<i16>(), -40i16..40).prop_map(|(mantissa, exponent)| Real { mantissa, exponent })
}

fn entries() -> impl Strategy<Value = Vec<ColorMapEntry>> {
    let i = any::<i16>();
    proptest::collection::vec((i, i, i, i), 0..4).prop_map(|v| {
        v.into_iter()
            .map(|(index, c1, c2, c3)| ColorMapEntry { index, c1, c2, c3 })
            .collect()
    })
}

/// Issue 25's commands: the 4014 ones, alpha text, ANSI sequences, the dialog area.
fn tek4014_and_dialog_command() -> impl Strategy<Value = Command> {
    let i = any::<i16>();
    let bytes = || proptest::collection::vec(any::<u8>(), 0..20);
    prop_oneof![
        Just(Command::EnterIncrementalPlotMode),
        any::<u8>().prop_map(Command::IncrementalPlot),
        any::<u8>().prop_map(Command::Select4014CharacterSize),
        any::<u8>().prop_map(Command::Select4014LineStyle),
        Just(Command::HardCopy),
        Just(Command::EnterGinMode),
        Just(Command::StatusEnquiry),
        Just(Command::EndTekMode),
        bytes().prop_map(Command::AnsiSequence),
        bytes().prop_map(Command::AlphaText),
        i.prop_map(Command::EnableDialogArea),
        i.prop_map(Command::SetDialogAreaVisibility),
        i.prop_map(Command::SetDialogAreaLines),
        i.prop_map(Command::SetDialogAreaChars),
        (i, i, i).prop_map(|(character, character_background, background)| {
            Command::SetDialogAreaIndex {
                character,
                character_background,
                background,
            }
        }),
        entries().prop_map(Command::SetDialogAreaColorMap),
        Just(Command::ClearDialogScroll),
    ]
}

/// Issue 25's segment, view and fill-pattern commands (small numbers, so that they meet).
fn retained_command() -> impl Strategy<Value = Command> {
    let i = any::<i16>();
    let n = -2i16..5;
    prop_oneof![
        n.clone().prop_map(Command::BeginSegment),
        Just(Command::EndSegment),
        xy().prop_map(Command::SetPivotPoint),
        (n.clone(), xy())
            .prop_map(|(segment, position)| Command::SetSegmentPosition { segment, position }),
        (n.clone(), real(), real(), real(), xy()).prop_map(
            |(segment, x_scale, y_scale, rotation, position)| {
                Command::SetSegmentImageTransform {
                    segment,
                    x_scale,
                    y_scale,
                    rotation,
                    position,
                }
            }
        ),
        (n.clone(), i)
            .prop_map(|(segment, visible)| Command::SetSegmentVisibility { segment, visible }),
        (n.clone(), i).prop_map(|(segment, highlighted)| Command::SetSegmentHighlighting {
            segment,
            highlighted
        }),
        (n.clone(), i)
            .prop_map(|(segment, priority)| Command::SetSegmentPriority { segment, priority }),
        (n.clone(), i).prop_map(|(segment, detectable)| Command::SetSegmentDetectability {
            segment,
            detectable
        }),
        (n.clone(), i).prop_map(|(segment, mode)| Command::SetSegmentWritingMode { segment, mode }),
        (n.clone(), n.clone()).prop_map(|(old, new)| Command::RenameSegment { old, new }),
        n.clone().prop_map(Command::DeleteSegment),
        n.clone().prop_map(Command::RenewView),
        n.clone().prop_map(Command::SelectView),
        (xy(), xy()).prop_map(|(lower_left, upper_right)| Command::SetViewport {
            lower_left,
            upper_right
        }),
        (i, i, i).prop_map(|(surface, wipe_index, border_index)| {
            Command::SetViewAttributes {
                surface,
                wipe_index,
                border_index,
            }
        }),
        (n.clone(), -2i16..20, -2i16..20).prop_map(|(pattern, width, height)| {
            Command::BeginFillPattern {
                pattern,
                width,
                height,
            }
        }),
        Just(Command::EndFillPattern),
        i.prop_map(Command::ClearView),
    ]
}

fn command() -> impl Strategy<Value = Command> {
    prop_oneof![
        3 => classic_command(),
        1 => tek4014_and_dialog_command(),
        1 => retained_command(),
    ]
}

/// The commands the emulator modelled before issue 25.
fn classic_command() -> impl Strategy<Value = Command> {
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
        real().prop_map(Command::SetGraphtextRotation),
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
        entries().prop_map(|entries| Command::SetSurfaceColorMap {
            surface: 1,
            entries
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
        // the strict grammar may stop at the first problem, but never panics
        let mut strict = Emulator::with_options(EmulatorOptions { strict: true, ..Default::default() });
        let _ = strict.run_stream(&bytes);
        let _ = strict.screen_rgb();
    }

    #[test]
    fn arbitrary_commands_never_fail_when_lenient(
        cmds in proptest::collection::vec(command(), 0..60),
        start in prop_oneof![Just(DialogStart::Auto), Just(DialogStart::Enabled), Just(DialogStart::Disabled)],
    ) {
        let mut emu = Emulator::with_dialog_start(EmulatorOptions::default(), start);
        for c in &cmds {
            prop_assert!(emu.execute(c).is_ok());
        }
        prop_assert_eq!(emu.summary().commands(), cmds.len() as u64);
        let _ = emu.screen_rgb();
    }

    #[test]
    fn chunked_streaming_gives_the_same_screen(
        cuts in proptest::collection::vec(1usize..300, 1..20),
        (name, grammar) in prop_oneof![
            Just(("emulator/gnuplot-demo.tek", Grammar::Strict)),
            // ANSI sequences, 4014 escapes and alpha text: the lenient grammar
            Just(("emulator/kermit/tek.tst", Grammar::Lenient)),
        ],
    ) {
        let bytes = super::common::fixture_bytes(name);
        let mut whole = Emulator::new();
        for item in tek4115::decoder::iter_with(&bytes, grammar) {
            whole.execute_decoded(item).unwrap();
        }
        let mut emu = Emulator::new();
        let mut dec = StreamDecoder::with_grammar(grammar);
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
        prop_assert_eq!(emu.summary().by_kind.clone(), whole.summary().by_kind.clone());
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
