//! Snapshot tests: transcripts of the streams this crate writes for small representative
//! scenes (every primitive, both encoder modes, every raster encoding) and of the captured
//! gnuplot streams. A change in any byte we emit shows up as a reviewed snapshot diff.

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
