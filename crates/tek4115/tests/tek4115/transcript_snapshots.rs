//! Snapshot tests: transcripts of the streams this crate writes for small representative
//! scenes (every primitive, both encoder modes, every raster encoding) and of the captured
//! gnuplot streams, of issue 25's commands, and of a stream only the lenient grammar reads (with
//! its warnings). A change in any byte we emit shows up as a reviewed snapshot diff.

use scene::{
    ColorMap, IndexedRaster, LineStyle, Panel, Point, Polyline, Primitive, Rgb8, Scene, TextLabel,
};
use tek4115::{
    EncoderOptions, RasterEncoding, SceneEncodeOptions, TranscriptOptions, encode_scene, transcript,
};

fn small_scene() -> Scene {
    let colors = ColorMap::new(vec![
        Rgb8::grey(0),
        Rgb8::grey(255),
        Rgb8::new(255, 0, 0),
        Rgb8::new(0, 128, 255),
    ])
    .unwrap();
    let mut s = Scene::tek4115(colors);
    s.items.push(Primitive::Polyline(Polyline {
        points: vec![
            Point::new(10.0, 10.0),
            Point::new(20.0, 10.0),
            Point::new(20.0, 20.0),
            Point::new(21.0, 20.0),
        ],
        color: 1,
        style: LineStyle(0),
    }));
    s.items.push(Primitive::Polyline(Polyline {
        points: vec![Point::new(100.0, 100.0), Point::new(1279.0, 1023.0)],
        color: 2,
        style: LineStyle(3),
    }));
    s.items.push(Primitive::Panel(Panel {
        points: vec![
            Point::new(300.0, 300.0),
            Point::new(400.0, 300.0),
            Point::new(350.0, 380.0),
        ],
        fill: 3,
        outline: Some(1),
    }));
    s.items.push(Primitive::Text(TextLabel {
        origin: Point::new(640.0, 512.0),
        height: 16.0,
        rotation_degrees: 90.0,
        color: 1,
        text: "Cp = -0.5".into(),
    }));
    // 4 × 2 elements of 2 × 2 pixels: a flat row and a varied row
    s.items.push(Primitive::Raster(
        IndexedRaster::new(600, 100, 4, 2, 2, vec![2, 2, 2, 2, 0, 1, 2, 3]).unwrap(),
    ));
    s
}

fn scene_transcript(opts: SceneEncodeOptions) -> String {
    let mut bytes = Vec::new();
    encode_scene(&small_scene(), &opts, &mut bytes).unwrap();
    let t = transcript(
        &bytes,
        TranscriptOptions {
            offsets: true,
            max_values: None,
        },
    );
    assert!(!t.contains("!! ERROR"), "{t}");
    format!("{} bytes\n{t}", bytes.len())
}

#[test]
fn scene_compact() {
    insta::assert_snapshot!(scene_transcript(SceneEncodeOptions::default()));
}

#[test]
fn scene_plain() {
    insta::assert_snapshot!(scene_transcript(SceneEncodeOptions {
        encoder: EncoderOptions::plain(),
        ..Default::default()
    }));
}

#[test]
fn scene_raster_write_only() {
    insta::assert_snapshot!(scene_transcript(SceneEncodeOptions {
        raster: RasterEncoding::RasterWrite,
        init: false,
        ..Default::default()
    }));
}

#[test]
fn scene_report_runlength_three_runs_per_command() {
    insta::assert_snapshot!(scene_transcript(SceneEncodeOptions {
        raster: RasterEncoding::Runlength {
            max_runs_per_command: Some(3),
        },
        init: false,
        ..Default::default()
    }));
}

#[test]
fn gnuplot_fixtures() {
    let dir = super::common::fixtures("protocol/gnuplot");
    for name in ["lines", "points", "text"] {
        let bytes = std::fs::read(dir.join(format!("{name}.tek"))).unwrap();
        insta::assert_snapshot!(
            format!("gnuplot_{name}"),
            transcript(
                &bytes,
                TranscriptOptions {
                    offsets: true,
                    max_values: None
                }
            )
        );
    }
}

/// Issue 25's commands as the encoder writes them: the 4014 escapes, incremental plot, an ANSI
/// sequence, the dialog area, segments, views and fill patterns.
#[test]
fn issue_25_commands() {
    use tek4115::{ColorMapEntry, Command, Encoder, Real, Xy};
    let xy = Xy::new;
    let cmds = vec![
        Command::AnsiSequence(b"[?38h".to_vec()),
        Command::Page,
        Command::Select4014CharacterSize(2),
        Command::Select4014LineStyle(1 + 8),
        Command::EnterVectorMode,
        Command::VectorAddress(xy(100, 100)),
        Command::VectorAddress(xy(200, 100)),
        Command::EnterIncrementalPlotMode,
        Command::IncrementalPlot(b'P'),
        Command::IncrementalPlot(b'A'),
        Command::IncrementalPlot(b' '),
        Command::EnterAlphaMode,
        Command::AlphaText(b"4014".to_vec()),
        Command::HardCopy,
        Command::EnterGinMode,
        Command::StatusEnquiry,
        Command::EnableDialogArea(1),
        Command::SetDialogAreaLines(5),
        Command::SetDialogAreaChars(80),
        Command::SetDialogAreaIndex {
            character: 2,
            character_background: 0,
            background: 4,
        },
        Command::SetDialogAreaColorMap(vec![ColorMapEntry {
            index: 4,
            c1: 0,
            c2: 0,
            c3: 100,
        }]),
        Command::SetPivotPoint(xy(2048, 1638)),
        Command::BeginSegment(3),
        Command::Move(xy(2048, 1638)),
        Command::Draw(xy(3000, 1638)),
        Command::EndSegment,
        Command::SetSegmentImageTransform {
            segment: 3,
            x_scale: Real::from_f64(0.5).unwrap(),
            y_scale: Real::from_f64(2.0).unwrap(),
            rotation: Real::from_f64(90.0).unwrap(),
            position: xy(1000, 1000),
        },
        Command::SetSegmentPosition {
            segment: 3,
            position: xy(1200, 1000),
        },
        Command::SetSegmentVisibility {
            segment: -1,
            visible: 1,
        },
        Command::SetSegmentHighlighting {
            segment: 3,
            highlighted: 1,
        },
        Command::SetSegmentPriority {
            segment: 3,
            priority: 2,
        },
        Command::SetSegmentDetectability {
            segment: -2,
            detectable: 0,
        },
        Command::SetSegmentWritingMode {
            segment: 3,
            mode: 0,
        },
        Command::RenameSegment { old: 3, new: 4 },
        Command::SelectView(2),
        Command::SetViewport {
            lower_left: xy(0, 0),
            upper_right: xy(2047, 1638),
        },
        Command::SetViewAttributes {
            surface: 1,
            wipe_index: 5,
            border_index: 1,
        },
        Command::RenewView(0),
        Command::BeginFillPattern {
            pattern: 1,
            width: 2,
            height: 2,
        },
        Command::RunlengthWrite(vec![256 + 2, 256 + 3, 256 + 4, 256 + 5]),
        Command::EndFillPattern,
        Command::SetFillPattern(1),
        Command::EndTekMode,
    ];
    let mut enc = Encoder::new(Vec::new(), EncoderOptions::plain());
    for c in &cmds {
        enc.command(c).unwrap_or_else(|e| panic!("{c:?}: {e}"));
    }
    let bytes = enc.finish().unwrap();
    let t = transcript(
        &bytes,
        TranscriptOptions {
            offsets: true,
            max_values: None,
        },
    );
    // the strict grammar reads the ANSI sequence as an unknown ESC sequence; the rest decodes
    assert_eq!(t.matches("!! ERROR").count(), 0, "{t}");
    insta::assert_snapshot!(t);
}

/// A stream only the lenient grammar reads, listed with its warnings where they occur: 8-bit
/// bytes, address bytes out of order, stray control bytes, ANSI sequences (CSI, OSC, DCS) and
/// a SUB at the end.
#[test]
fn lenient_reading() {
    let bytes: &[u8] = b"\x1b[?38h\x1b\x0c\x1bML\xb2\x1d\x21\x22\x40\x30\x70\x30\x40\x07\x1f\
        \x1b[1;31mRed\x1b]0;title\x07text\x0bmore\x1bP;1;;q#1!5~-\x1b\\\x1e P\xc1A\x1a";
    let mut out = Vec::new();
    let stats = tek4115::write_transcript_with(
        bytes,
        TranscriptOptions {
            offsets: true,
            max_values: None,
        },
        tek4115::Grammar::Lenient,
        &mut out,
    )
    .unwrap();
    assert_eq!(stats.errors, 0);
    assert!(stats.warnings >= 4, "{stats:?}");
    insta::assert_snapshot!(String::from_utf8(out).unwrap());
}
