//! insta snapshots of the transcripts (`tunnelvis transcript --max-values 6`) of every kind of
//! 4115 stream tunnelvis writes — `tunnelvis volume … -o X.tek` with each raster encoding
//! (`--runlength report|rows|auto`), colour coordinates (`machine|percent`), placement
//! (`centre|lower-left`), body, and the demo's plume and kitchen streams — kept small (12³ and
//! 24³ synthetic volumes, the 28×24×17 kitchen).
//!
//! Besides the snapshot, every stream is decoded and its structure checked against what the
//! report prescribes (Ch. 3.2): the initialisation sequence, a grey colour ramp, a pixel
//! viewport of the raster's size where the placement puts it, and raster rows that cover the
//! viewport exactly, with `zoom`-pixel display units repeated `zoom` times, and at most 50 runs
//! (display units) per RUNLENGTH WRITE in report mode.

use std::path::{Path, PathBuf};
use std::process::Command;

use tek4115::{Command as Tek, Xy};

/// Screen size of the 4115B in pixels.
const SCREEN: (u16, u16) = (1280, 1024);
/// Display units per RUNLENGTH WRITE in the report's scheme (Ch. 3.2).
const REPORT_RUNS_PER_COMMAND: usize = 50;
/// Bits per pixel of the raster data (8 planes).
const BITS_PER_PIXEL: u32 = 8;

/// A scratch folder under the system temp dir, unique per test and process, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!(
            "tunnelvis-stream-snapshots-{}-{test}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create scratch dir");
        Self(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `fixtures/data/`, where the streams are made (so the kitchen's file names are relative and
/// the command lines recorded in the snapshots are the same on every machine).
fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/data")
}

fn run(args: &[String]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_tunnelvis"))
        .current_dir(data_dir())
        .args(args)
        .output()
        .expect("spawn tunnelvis");
    assert!(
        out.status.success(),
        "tunnelvis {} failed: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// Raster encoding asked of `tunnelvis volume --runlength`.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Painting {
    Report,
    Rows,
    Auto,
}

/// Where `--placement` puts the raster.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Placement {
    Centre,
    LowerLeft,
}

/// One stream: the `volume` arguments without `-o`, and what to expect of it.
struct Stream<'a> {
    snapshot: &'a str,
    volume_args: &'a [&'a str],
    zoom: u16,
    painting: Painting,
    percent: bool,
    placement: Placement,
    /// Raster size in display units (width, height).
    units: (u16, u16),
}

/// Write the stream with `tunnelvis volume`, snapshot its transcript, check its structure.
fn check(s: &Stream) {
    let dir = Scratch::new(s.snapshot);
    let tek = dir.0.join("stream.tek");
    let mut args: Vec<String> = std::iter::once("volume")
        .chain(s.volume_args.iter().copied())
        .map(String::from)
        .collect();
    args.extend(["-o".into(), tek.display().to_string()]);
    run(&args);
    let listing = run(&[
        "transcript".into(),
        tek.display().to_string(),
        "--max-values".into(),
        "6".into(),
    ]);
    let command_line = format!("tunnelvis {}", args[..args.len() - 2].join(" "));
    insta::with_settings!({ description => command_line, omit_expression => true }, {
        insta::assert_snapshot!(s.snapshot, listing);
    });
    let bytes = std::fs::read(&tek).expect("read stream");
    check_structure(s, &bytes);
}

fn check_structure(s: &Stream, bytes: &[u8]) {
    let commands: Vec<Tek> = tek4115::decode(bytes)
        .into_iter()
        .map(|r| r.expect("the stream decodes").command)
        .collect();
    let (w, h) = (s.units.0 * s.zoom, s.units.1 * s.zoom);

    // Initialisation: code, colour mode, dialog off, window, page, 8 planes, colour map,
    // black background, pixel operations, viewport — then only raster rows.
    let (head, rows) = commands.split_at(10);
    assert_eq!(head[0], Tek::SelectCode(0));
    let Tek::SetColorMode { coordinates, .. } = head[1] else {
        panic!("expected SET COLOR MODE, got {:?}", head[1]);
    };
    // 1 = RGB percent; 4 = machine RGB 0..255 (docs/protocol.md, inferred code).
    assert_eq!(coordinates, if s.percent { 1 } else { 4 });
    assert_eq!(head[2], Tek::SetDialogAreaVisibility(0));
    assert_eq!(
        head[3],
        Tek::SetWindow {
            lower_left: Xy::new(0, 0),
            upper_right: Xy::new(4095, 3276)
        }
    );
    assert_eq!(head[4], Tek::Page);
    assert_eq!(head[5], Tek::SetSurfaceDefinitions(vec![8]));
    let Tek::SetSurfaceColorMap { surface, entries } = &head[6] else {
        panic!("expected SET SURFACE COLOR MAP, got {:?}", head[6]);
    };
    assert_eq!(*surface, 1);
    assert_eq!(entries.len(), 256);
    for (i, e) in entries.iter().enumerate() {
        let i = i as i16;
        // Grey ramp: index i is grey i/255, in 0..255 or 0..100 (rounded) coordinates.
        let grey = if s.percent {
            ((f64::from(i) * 100.0 / 255.0).round()) as i16
        } else {
            i
        };
        assert_eq!((e.index, e.c1, e.c2, e.c3), (i, grey, grey, grey));
    }
    assert_eq!(head[7], Tek::SetBackgroundColor(0, 0, 0));
    assert!(
        matches!(
            head[8],
            Tek::BeginPixelOperations {
                alu_mode: 11,
                bits_per_pixel: 8,
                ..
            }
        ),
        "{:?}",
        head[8]
    );
    let (x0, y0) = match s.placement {
        Placement::Centre => ((SCREEN.0 - w) / 2, (SCREEN.1 - h) / 2),
        Placement::LowerLeft => (0, 0),
    };
    // Upper-left corner first, then lower-right, inclusive.
    assert_eq!(
        head[9],
        Tek::SetPixelViewport {
            first: Xy::new(x0, y0 + h - 1),
            second: Xy::new(x0 + w - 1, y0)
        }
    );

    // Screen rows, top to bottom, as (length, colour) runs.
    let mut screen_rows: Vec<Vec<(u16, u8)>> = Vec::new();
    let mut row: Vec<(u16, u8)> = Vec::new();
    let mut row_len = 0u16;
    for c in rows {
        match c {
            Tek::RunlengthWrite(codes) => {
                if s.painting == Painting::Report {
                    assert!(
                        codes.len() <= REPORT_RUNS_PER_COMMAND,
                        "{} runs in one command",
                        codes.len()
                    );
                }
                for &code in codes {
                    let code = code as u16;
                    let run = (code >> BITS_PER_PIXEL, (code & 0xff) as u8);
                    assert!(run.0 > 0, "empty run");
                    row_len += run.0;
                    row.push(run);
                }
            }
            Tek::RasterWrite { pixel_count, .. } => {
                assert_eq!(
                    s.painting,
                    Painting::Auto,
                    "RASTER WRITE in {:?}",
                    s.painting
                );
                // Only the length is checked here; the emulator tests check the pixels.
                assert_eq!(*pixel_count as u16, w, "RASTER WRITE of a partial row");
                row_len += w;
                row.push((w, 0));
            }
            other => panic!("unexpected {other:?} among the raster rows"),
        }
        assert!(row_len <= w, "a row runs past the viewport");
        if row_len == w {
            screen_rows.push(std::mem::take(&mut row));
            row_len = 0;
        }
    }
    assert!(row.is_empty(), "the last row is incomplete");
    assert_eq!(screen_rows.len(), usize::from(h));

    for (y, r) in screen_rows.iter().enumerate() {
        match s.painting {
            // Every display unit is its own run of `zoom` pixels.
            Painting::Report => {
                assert_eq!(r.len(), usize::from(s.units.0), "row {y}");
                assert!(r.iter().all(|&(n, _)| n == s.zoom), "row {y}: {r:?}");
            }
            // Maximal runs: whole display units, neighbours of different colours.
            Painting::Rows | Painting::Auto => {
                assert!(r.iter().all(|&(n, _)| n % s.zoom == 0), "row {y}: {r:?}");
                assert!(r.windows(2).all(|p| p[0].1 != p[1].1), "row {y}: {r:?}");
            }
        }
        // Each display-unit row is sent `zoom` times.
        let first_of_unit = y - y % usize::from(s.zoom);
        assert_eq!(r, &screen_rows[first_of_unit], "row {y}");
    }
}

#[test]
fn sphere_12_zoom3_report() {
    check(&Stream {
        snapshot: "sphere_12_zoom3_report",
        volume_args: &[
            "--synthetic",
            "sphere",
            "--size",
            "12",
            "--zoom",
            "3",
            "--color-coordinates",
            "machine",
            "--runlength",
            "report",
        ],
        zoom: 3,
        painting: Painting::Report,
        percent: false,
        placement: Placement::Centre,
        units: (12, 12),
    });
}

#[test]
fn sphere_12_zoom3_auto() {
    check(&Stream {
        snapshot: "sphere_12_zoom3_auto",
        volume_args: &[
            "--synthetic",
            "sphere",
            "--size",
            "12",
            "--zoom",
            "3",
            "--runlength",
            "auto",
        ],
        zoom: 3,
        painting: Painting::Auto,
        percent: true,
        placement: Placement::Centre,
        units: (12, 12),
    });
}

#[test]
fn cylinder_12_zoom2_rows_percent_lower_left() {
    check(&Stream {
        snapshot: "cylinder_12_zoom2_rows_percent_lower_left",
        volume_args: &[
            "--synthetic",
            "cylinder",
            "--size",
            "12",
            "--zoom",
            "2",
            "--runlength",
            "rows",
            "--color-coordinates",
            "percent",
            "--placement",
            "lower-left",
        ],
        zoom: 2,
        painting: Painting::Rows,
        percent: true,
        placement: Placement::LowerLeft,
        units: (12, 12),
    });
}

/// 55 display units per row: the report's scheme splits each row into 50 + 5 runs.
#[test]
fn sphere_55_zoom1_report_splits_rows_at_50_units() {
    check(&Stream {
        snapshot: "sphere_55_zoom1_report",
        volume_args: &[
            "--synthetic",
            "sphere",
            "--size",
            "55",
            "--zoom",
            "1",
            "--runlength",
            "report",
        ],
        zoom: 1,
        painting: Painting::Report,
        percent: true,
        placement: Placement::Centre,
        units: (55, 55),
    });
}

/// `tunnelvis demo --size 24`'s plume.tek.
#[test]
fn demo_plume_24_report() {
    check(&Stream {
        snapshot: "demo_plume_24_report",
        volume_args: &[
            "--synthetic",
            "sphere",
            "--size",
            "24",
            "--runlength",
            "report",
        ],
        zoom: 3,
        painting: Painting::Report,
        percent: true,
        placement: Placement::Centre,
        units: (24, 24),
    });
}

/// The demo's kitchen.tek (flags of `crates/cli/src/cmd/demo.rs`): looking along −x at the
/// 28×24×17 kitchen, so 24 × 17 display units of 12×12 pixels.
#[test]
fn demo_kitchen_auto() {
    let volume_args = [
        &[
            "kitchen_c1_28x24x17_f32le.raw",
            "--dims",
            "28,24,17",
            "--obstacle",
            "kitchen_solid_vpor0_28x24x17_u8.raw",
        ][..],
        &crate::common::KITCHEN_MODEL[..],
        &["--zoom", "12", "--runlength", "auto"],
    ]
    .concat();
    check(&Stream {
        snapshot: "demo_kitchen_auto",
        volume_args: &volume_args,
        zoom: 12,
        painting: Painting::Auto,
        percent: true,
        placement: Placement::Centre,
        units: (24, 17),
    });
}

/// One-pixel display units: a RUNLENGTH WRITE code per pixel costs more than RASTER WRITE's
/// 8 bits in 6-bit characters, so `auto` sends RASTER WRITE rows where runs are short.
#[test]
fn sphere_12_zoom1_auto_uses_raster_write() {
    check(&Stream {
        snapshot: "sphere_12_zoom1_auto",
        volume_args: &[
            "--synthetic",
            "sphere",
            "--size",
            "12",
            "--zoom",
            "1",
            "--color-coordinates",
            "machine",
            "--runlength",
            "auto",
        ],
        zoom: 1,
        painting: Painting::Auto,
        percent: false,
        placement: Placement::Centre,
        units: (12, 12),
    });
}
