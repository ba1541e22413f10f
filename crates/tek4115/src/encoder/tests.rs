//! Unit tests of the encoder: the spec's worked examples as exact bytes, vector runs, refusals,
//! colour maps and raster forms.

use std::io;

use super::raster::{row_commands, runlength_codes};
use super::*;
use crate::command::ColorMapEntry;
use crate::params::encode_int_array;
use crate::pixel::{self, SCENE_BITS_PER_PIXEL, pack_pixels, runlength_code};
use scene::IndexedRaster;

fn bytes(
    opts: EncoderOptions,
    f: impl FnOnce(&mut Encoder<Vec<u8>>) -> Result<(), EncodeError>,
) -> Vec<u8> {
    let mut e = Encoder::new(Vec::new(), opts);
    f(&mut e).unwrap();
    e.finish().unwrap()
}

fn one(cmd: Command) -> Vec<u8> {
    bytes(EncoderOptions::plain(), |e| e.command(&cmd))
}

#[test]
fn worked_examples_exact_bytes() {
    // §2.3 GRAPHIC TEXT "Hi"
    assert_eq!(
        one(Command::GraphicText(b"Hi".to_vec())),
        [0x1B, 0x4C, 0x54, 0x32, 0x48, 0x69]
    );
    // §2.5 RASTER WRITE rows
    let rp = |bpp: u8, px: &[u8]| Command::RasterWrite {
        pixel_count: px.len() as i16,
        packed: pack_pixels(px, pixel::BitsPerPixel::new(bpp).unwrap()),
    };
    assert_eq!(
        one(rp(4, &[1, 2, 3])),
        [0x1B, 0x52, 0x50, 0x33, 0x32, 0x24, 0x43]
    );
    assert_eq!(
        one(rp(4, &[0, 5, 10, 15, 1])),
        [0x1B, 0x52, 0x50, 0x35, 0x34, 0x21, 0x3A, 0x5C, 0x30]
    );
    assert_eq!(
        one(rp(1, &[1, 0, 1, 1, 0, 0, 1, 1])),
        [0x1B, 0x52, 0x50, 0x38, 0x32, 0x4C, 0x50]
    );
    assert_eq!(
        one(rp(8, &[255, 0, 128])),
        [0x1B, 0x52, 0x50, 0x33, 0x34, 0x5F, 0x50, 0x22, 0x20]
    );
    // §2.6 RUNLENGTH WRITE rows
    let b8 = pixel::BitsPerPixel::new(8).unwrap();
    let b4 = pixel::BitsPerPixel::new(4).unwrap();
    let rl = |runs: &[(u32, u8)], b| {
        Command::RunlengthWrite(
            runs.iter()
                .map(|&(l, c)| runlength_code(l, c, b).unwrap())
                .collect(),
        )
    };
    assert_eq!(one(rl(&[(3, 5)], b8)), [0x1B, 0x52, 0x4C, 0x31, 0x70, 0x35]);
    assert_eq!(
        one(rl(&[(3, 5), (2, 200), (3, 7)], b8)),
        [0x1B, 0x52, 0x4C, 0x33, 0x70, 0x35, 0x6C, 0x38, 0x70, 0x37]
    );
    assert_eq!(one(rl(&[(6, 0)], b4)), [0x1B, 0x52, 0x4C, 0x31, 0x46, 0x30]);
    assert_eq!(
        one(rl(&[(3, 1), (2, 2), (1, 3)], b4)),
        [0x1B, 0x52, 0x4C, 0x33, 0x43, 0x31, 0x42, 0x32, 0x41, 0x33]
    );
    let runs300: Vec<(u32, u8)> = pixel::runs(&[9; 300], b8)
        .into_iter()
        .map(|(l, c)| (u32::from(l), c))
        .collect();
    assert_eq!(
        one(rl(&runs300, b8)),
        [
            0x1B, 0x52, 0x4C, 0x33, 0x5F, 0x70, 0x39, 0x5F, 0x70, 0x39, 0x4B, 0x60, 0x39
        ]
    );
    // §4 colour map entry 3 <- RGB(100,50,0), surface definitions, colour mode
    assert_eq!(
        one(Command::SetSurfaceColorMap {
            surface: 1,
            entries: vec![ColorMapEntry {
                index: 3,
                c1: 100,
                c2: 50,
                c3: 0
            }]
        }),
        [
            0x1B, 0x54, 0x47, 0x31, 0x34, 0x33, 0x46, 0x34, 0x43, 0x32, 0x30
        ]
    );
    assert_eq!(
        one(Command::SetSurfaceDefinitions(vec![8])),
        [0x1B, 0x52, 0x44, 0x31, 0x38]
    );
    // §5 MC B7C;< = 39, 59, 12
    assert_eq!(
        one(Command::SetGraphtextSize {
            width: 39,
            height: 59,
            spacing: 12
        }),
        b"\x1bMCB7C;<"
    );
    // §2.2 rotated text as GP sends it
    assert_eq!(
        one(Command::SetGraphtextRotation(
            crate::Real::from_f64(90.0).unwrap()
        )),
        b"\x1bMRE:0"
    );
    // §6 init recipe
    let init = bytes(EncoderOptions::plain(), |e| {
        e.command(&Command::SelectCode(0))?;
        e.command(&Command::SetColorMode {
            coordinates: 1,
            overlay: 1,
            grey: 1,
        })?;
        e.command(&Command::SetDialogAreaVisibility(0))?;
        e.command(&Command::Page)
    });
    assert_eq!(
        init,
        [
            0x1B, 0x25, 0x21, 0x30, 0x1B, 0x54, 0x4D, 0x31, 0x31, 0x31, 0x1B, 0x4C, 0x56, 0x30,
            0x1B, 0x0C
        ]
    );
    // §6 RUNLENGTH image header (surface -1, ALU 11, 8 bpp)
    assert_eq!(
        one(Command::BeginPixelOperations {
            surface: -1,
            alu_mode: 11,
            bits_per_pixel: 8
        }),
        [0x1B, 0x52, 0x55, 0x21, 0x3B, 0x38]
    );
    // §6 filled polygon in colour 3
    let panel = bytes(EncoderOptions::compact(), |e| {
        e.command(&Command::SetFillPattern(-3))?;
        e.command(&Command::BeginPanelBoundary {
            start: Xy::new(0, 0),
            draw_boundary: 0,
        })?;
        e.command(&Command::EnterVectorMode)?;
        e.command(&Command::VectorAddress(Xy::new(4, 0)))?;
        e.command(&Command::VectorAddress(Xy::new(4, 4)))?;
        e.command(&Command::EnterAlphaMode)?;
        e.command(&Command::EndPanel)
    });
    assert_eq!(
        panel,
        [
            0x1B, 0x4D, 0x50, 0x23, 0x1B, 0x4C, 0x50, 0x20, 0x60, 0x60, 0x20, 0x40, 0x30, 0x1D,
            0x20, 0x60, 0x60, 0x20, 0x41, 0x61, 0x41, 0x1F, 0x1B, 0x4C, 0x45
        ]
    );
    // 4115B max pixel in a viewport
    assert_eq!(
        one(Command::SetPixelBeamPosition(Xy::new(1279, 1023))),
        [0x1B, 0x52, 0x48, 0x27, 0x6F, 0x7F, 0x29, 0x5F]
    );
}

/// Issue 25's commands as exact bytes, worked out by hand from `docs/protocol.md`: the 4014
/// escapes, incremental plot, ANSI sequences, the dialog area, segments, views and fill
/// patterns (integers: one byte `0x30 + v` below 16, else `0x40 + (v >> 4)` then `0x30 + (v & 15)`;
/// an address in full: Hi-Y, Extra (the 12-bit low bits), Lo-Y, Hi-X, Lo-X).
#[test]
fn issue_25_commands_exact_bytes() {
    for n in 0..4u8 {
        assert_eq!(one(Command::Select4014CharacterSize(n)), [0x1B, b'8' + n]);
    }
    assert_eq!(one(Command::Select4014LineStyle(0)), b"\x1b`");
    assert_eq!(one(Command::Select4014LineStyle(1)), b"\x1ba");
    assert_eq!(one(Command::Select4014LineStyle(8 + 3)), b"\x1bk");
    assert_eq!(one(Command::Select4014LineStyle(23)), b"\x1bw");
    assert_eq!(one(Command::HardCopy), [0x1B, 0x17]);
    assert_eq!(one(Command::EnterGinMode), [0x1B, 0x1A]);
    assert_eq!(one(Command::StatusEnquiry), [0x1B, 0x05]);
    assert_eq!(one(Command::EndTekMode), [0x1B, 0x03]);
    let plot = bytes(EncoderOptions::plain(), |e| {
        e.command(&Command::EnterIncrementalPlotMode)?;
        for b in *b"PAD " {
            e.command(&Command::IncrementalPlot(b))?;
        }
        Ok(())
    });
    assert_eq!(plot, b"\x1ePAD ");
    assert_eq!(one(Command::AnsiSequence(b"[?38h".to_vec())), b"\x1b[?38h");
    assert_eq!(
        one(Command::SetDialogAreaIndex {
            character: 1,
            character_background: 0,
            background: 0
        }),
        b"\x1bLI100"
    );
    assert_eq!(one(Command::SetDialogAreaChars(80)), b"\x1bLCE0");
    assert_eq!(
        one(Command::SetDialogAreaColorMap(vec![ColorMapEntry {
            index: 2,
            c1: 100,
            c2: 0,
            c3: 0
        }])),
        // 4 integers; 100 = 0x64: F (0x40 + 6), 4 (0x30 + 4)
        b"\x1bTF42F400"
    );
    assert_eq!(one(Command::BeginSegment(1)), b"\x1bSO1");
    assert_eq!(one(Command::EndSegment), b"\x1bSC");
    assert_eq!(
        one(Command::SetPivotPoint(Xy::new(0, 0))),
        b"\x1bSP\x20\x60\x60\x20\x40"
    );
    assert_eq!(
        one(Command::SetSegmentVisibility {
            segment: 1,
            visible: 0
        }),
        b"\x1bSV10"
    );
    // a negative integer's last byte is 0x20 + (|v| & 15): −1 is '!'
    assert_eq!(
        one(Command::SetSegmentPriority {
            segment: -1,
            priority: 5
        }),
        b"\x1bSS!5"
    );
    assert_eq!(one(Command::RenameSegment { old: 2, new: 7 }), b"\x1bSR27");
    assert_eq!(one(Command::SelectView(2)), b"\x1bRC2");
    assert_eq!(
        one(Command::SetViewAttributes {
            surface: 1,
            wipe_index: 5,
            border_index: 0
        }),
        b"\x1bRA150"
    );
    assert_eq!(
        one(Command::BeginFillPattern {
            pattern: 1,
            width: 2,
            height: 2
        }),
        b"\x1bMD122"
    );
    assert_eq!(one(Command::EndFillPattern), b"\x1bME");
}

#[test]
fn compact_polyline_is_one_vector_run_with_omission() {
    let pts = [
        Xy::new(0, 0),
        Xy::new(4, 0),
        Xy::new(4, 4),
        Xy::new(132, 4),
        Xy::new(133, 4),
        Xy::new(133, 5),
    ];
    let b = bytes(EncoderOptions::compact(), |e| e.polyline(&pts));
    let mut want = vec![0x1D, 0x20, 0x60, 0x60, 0x20, 0x40];
    want.extend_from_slice(&[
        0x41, 0x61, 0x41, 0x61, 0x21, 0x41, 0x61, 0x61, 0x41, 0x65, 0x61, 0x41, 0x1F,
    ]);
    assert_eq!(b, want);
    let plain = bytes(EncoderOptions::plain(), |e| e.polyline(&pts));
    assert_eq!(plain.len(), 6 * 8);
    assert_eq!(&plain[..8], b"\x1bLF\x20\x60\x60\x20\x40");
    assert_eq!(&plain[8..16], b"\x1bLG\x20\x60\x60\x20\x41");
}

#[test]
fn second_polyline_reopens_with_gs_without_us() {
    let b = bytes(EncoderOptions::compact(), |e| {
        e.polyline(&[Xy::new(0, 0), Xy::new(4, 0)])?;
        e.polyline(&[Xy::new(8, 0), Xy::new(12, 0)])?;
        // continuing from the current position needs no GS
        e.move_to(Xy::new(12, 0))?;
        e.draw_to(Xy::new(16, 0))
    });
    assert_eq!(
        b,
        [
            0x1D, 0x20, 0x60, 0x60, 0x20, 0x40, 0x41, 0x1D, 0x42, 0x43, 0x44, 0x1F
        ]
    );
}

#[test]
fn commands_close_auto_runs_and_flush_moves() {
    let b = bytes(EncoderOptions::compact(), |e| {
        e.polyline(&[Xy::new(0, 0), Xy::new(4, 0)])?;
        e.command(&Command::SetLineIndex(2))?;
        e.move_to(Xy::new(0, 0))?;
        e.command(&Command::GraphicText(b"A".to_vec()))
    });
    assert_eq!(
        b,
        [
            0x1D, 0x20, 0x60, 0x60, 0x20, 0x40, 0x41, 0x1F, 0x1B, b'M', b'L', 0x32, 0x1B, b'L',
            b'F', 0x20, 0x60, 0x60, 0x20, 0x40, 0x1B, b'L', b'T', 0x31, b'A'
        ]
    );
}

/// Issue 8: these were silent (a raster drawn as nothing, an error length of 0, a write
/// failure as an `io::Error` wrapping the typed one): each is now an `EncodeError`.
#[test]
fn bad_rasters_lengths_and_failing_writers_are_typed_errors() {
    let bad = IndexedRaster {
        left: 0,
        bottom: 0,
        width: 4,
        height: 2,
        pixel_size: 1,
        pixels: vec![1; 7],
    };
    let mut e = Encoder::new(Vec::new(), EncoderOptions::compact());
    assert_eq!(
        e.paint_raster(&bad, RasterEncoding::RasterWrite),
        Err(EncodeError::InvalidRaster {
            width: 4,
            height: 2,
            pixels: 7
        })
    );
    assert_eq!(e.bytes_written(), 0);
    assert_eq!(
        encoded_len(&Command::SetLineIndex(i16::MIN)),
        Err(EncodeError::IntegerOutOfRange(-32768))
    );
    assert_eq!(encoded_len(&Command::SetLineIndex(1)), Ok(4));
    let mut full = Encoder::new(
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .expect("/dev/full"),
        EncoderOptions::compact(),
    );
    let err = full.command(&Command::Page).unwrap_err();
    assert!(
        matches!(
            err,
            EncodeError::Write {
                kind: io::ErrorKind::StorageFull,
                ..
            }
        ),
        "{err:?}"
    );
}

/// Runs the RUNLENGTH WRITE format cannot carry are errors, never dropped from the row.
#[test]
fn runlength_codes_that_cannot_be_encoded_are_errors() {
    let bpp = SCENE_BITS_PER_PIXEL;
    let too_long = (u32::from(pixel::max_run_length(bpp)) + 1) as u16;
    let codes = runlength_codes(&[(3, 1), (too_long, 2)], bpp);
    assert!(matches!(codes, Err(EncodeError::Run(_))), "{codes:?}");
    assert_eq!(runlength_codes(&[(3, 1), (1, 2)], bpp).unwrap().len(), 2);
}

#[test]
fn invalid_commands_are_refused_and_write_nothing() {
    let mut e = Encoder::new(Vec::new(), EncoderOptions::compact());
    let err = e
        .command(&Command::VectorAddress(Xy::new(1, 1)))
        .unwrap_err();
    assert_eq!(err, EncodeError::AddressOutsideVectorMode);
    assert!(e.command(&Command::SetLineIndex(i16::MIN)).is_err());
    assert!(e.command(&Command::GraphicText(b"\x1b".to_vec())).is_err());
    assert!(e.command(&Command::AlphaText(vec![])).is_err());
    e.command(&Command::Unknown {
        opcode: b"QQ".to_vec(),
        params: b"xyz".to_vec(),
    })
    .unwrap();
    assert!(e.command(&Command::AlphaText(b"a".to_vec())).is_err());
    assert_eq!(e.finish().unwrap(), b"\x1bQQxyz");
}

#[test]
fn color_map_programming() {
    let map = scene::ColorMap::new(vec![
        scene::Rgb8::new(0, 0, 0),
        scene::Rgb8::new(255, 128, 0),
    ])
    .unwrap();
    let plain = bytes(EncoderOptions::plain(), |e| e.program_color_map(&map));
    assert_eq!(plain, b"\x1bTG140000\x1bTG141F4C20".to_vec());
    let compact = bytes(EncoderOptions::compact(), |e| e.program_color_map(&map));
    assert_eq!(compact, b"\x1bTG1800001F4C20".to_vec());
    let mut o = EncoderOptions::compact();
    o.color_coordinates = ColorCoordinates::MachineRgb;
    let e = Encoder::new(Vec::new(), o);
    assert_eq!(
        e.color_mode_command(),
        Command::SetColorMode {
            coordinates: 4,
            overlay: 1,
            grey: 1
        }
    );
}

#[test]
fn raster_painting_chooses_the_shorter_row_form() {
    // 2 rows x 6 px: a flat row (runlength wins) and a noisy row (raster write wins)
    let r =
        IndexedRaster::new(0, 0, 6, 2, 1, vec![7, 7, 7, 7, 7, 7, 1, 200, 3, 90, 5, 60]).unwrap();
    let mut e = Encoder::new(Vec::new(), EncoderOptions::compact());
    e.paint_raster(&r, RasterEncoding::Auto).unwrap();
    let stats = e.stats();
    let b = e.finish().unwrap();
    let mut want = b"\x1bRU!;8\x1bRS".to_vec();
    want.extend_from_slice(&[0x20, 0x64, 0x60, 0x20, 0x40]); // (0,1)
    want.extend_from_slice(&[0x20, 0x61, 0x60, 0x20, 0x41]); // (5,0)
    want.extend_from_slice(b"\x1bRL1\x41\x60\x37"); // 6 x 7 = 1543
    want.extend_from_slice(b"\x1bRP68");
    want.extend_from_slice(&pack_pixels(&[1, 200, 3, 90, 5, 60], SCENE_BITS_PER_PIXEL));
    assert_eq!(b, want);
    assert_eq!(stats.raster_commands, 2);
    assert_eq!(stats.raster_pixels, 12);
}

proptest::proptest! {
    /// Issue 9: the per-row choice is never larger than RASTER WRITE alone nor RUNLENGTH
    /// WRITE alone, for rows of runs of any length (a contour map's long runs, noise, and
    /// everything between), checked on the bytes actually written.
    #[test]
    fn auto_row_is_never_larger_than_either_alone(
        runs in proptest::collection::vec((1usize..400, 0u8..=255), 1..40),
    ) {
        let row: Vec<u8> = runs
            .iter()
            .flat_map(|&(n, v)| std::iter::repeat_n(v, n))
            .take(1280)
            .collect();
        let bytes = |enc: RasterEncoding| -> usize {
            row_commands(&row, 1, enc)
                .unwrap()
                .iter()
                .map(|c| encoded_len(c).unwrap())
                .sum()
        };
        let auto = bytes(RasterEncoding::Auto);
        let rl = bytes(RasterEncoding::Runlength { max_runs_per_command: None });
        let rp = bytes(RasterEncoding::RasterWrite);
        proptest::prop_assert!(auto <= rl && auto <= rp, "auto {auto}, runlength {rl}, raster {rp}");
        proptest::prop_assert_eq!(auto, rl.min(rp));
    }
}

#[test]
fn auto_row_choice_uses_exact_sizes() {
    // rows of every kind: the chosen command is never longer than the other form
    for seed in 0..40u32 {
        let row: Vec<u8> = (0..(seed * 7 + 1))
            .map(|i| {
                if seed % 3 == 0 {
                    5
                } else {
                    (i.wrapping_mul(seed).wrapping_mul(2_654_435_761) >> 13) as u8
                        % (seed as u8 + 1)
                }
            })
            .collect();
        let auto = row_commands(&row, 1, RasterEncoding::Auto).unwrap();
        let rl = row_commands(
            &row,
            1,
            RasterEncoding::Runlength {
                max_runs_per_command: None,
            },
        )
        .unwrap();
        let rp = row_commands(&row, 1, RasterEncoding::RasterWrite).unwrap();
        let (a, l, p) = (
            encoded_len(&auto[0]).unwrap(),
            encoded_len(&rl[0]).unwrap(),
            encoded_len(&rp[0]).unwrap(),
        );
        assert_eq!(a, l.min(p), "seed {seed}");
    }
}

#[test]
fn report_runlength_scheme() {
    // 60 x 1 elements of 3x3 pixels, 50 runs per command: each screen row = 2 commands
    // (50 + 10 runs of length 3), sent 3 times
    let r = IndexedRaster::new(10, 10, 60, 1, 3, vec![4; 60]).unwrap();
    let mut e = Encoder::new(Vec::new(), EncoderOptions::compact());
    e.paint_raster(
        &r,
        RasterEncoding::Runlength {
            max_runs_per_command: Some(50),
        },
    )
    .unwrap();
    let s = e.stats();
    assert_eq!(s.raster_commands, 6);
    assert_eq!(s.raster_pixels, 180 * 3);
    let b = e.finish().unwrap();
    let code = runlength_code(3, 4, SCENE_BITS_PER_PIXEL).unwrap();
    let mut cmd50 = b"\x1bRL".to_vec();
    encode_int_array(&[code; 50], &mut cmd50).unwrap();
    assert_eq!(
        b.windows(cmd50.len()).filter(|w| *w == &cmd50[..]).count(),
        3
    );
}

#[test]
fn off_screen_rasters_are_clipped() {
    let r = IndexedRaster::new(1278, 1022, 4, 4, 1, (0..16).collect()).unwrap();
    let mut e = Encoder::new(Vec::new(), EncoderOptions::compact());
    e.paint_raster(&r, RasterEncoding::RasterWrite).unwrap();
    assert_eq!(e.stats().raster_pixels, 4);
    // display units of 3 pixels cut by the right and top edges: 2 of the first unit's
    // 3 columns remain, and 1 of the top unit row's 3 rows
    let big = IndexedRaster::new(1278, 1020, 2, 2, 3, vec![7, 8, 9, 10]).unwrap();
    let mut e2 = Encoder::new(Vec::new(), EncoderOptions::compact());
    e2.paint_raster(
        &big,
        RasterEncoding::Runlength {
            max_runs_per_command: None,
        },
    )
    .unwrap();
    let cmds: Vec<Command> = crate::decoder::decode(&e2.finish().unwrap())
        .into_iter()
        .map(|r| r.unwrap().command)
        .collect();
    let b8 = SCENE_BITS_PER_PIXEL;
    assert_eq!(
        cmds[1],
        Command::SetPixelViewport {
            first: Xy::new(1278, 1023),
            second: Xy::new(1279, 1020)
        }
    );
    let rl = |c| Command::RunlengthWrite(vec![runlength_code(2, c, b8).unwrap()]);
    assert_eq!(cmds[2..], [rl(7), rl(9), rl(9), rl(9)]);
    let off = IndexedRaster::new(1280, 0, 4, 4, 1, vec![0; 16]).unwrap();
    e.paint_raster(&off, RasterEncoding::RasterWrite).unwrap();
    assert_eq!(e.stats().raster_commands, 2);
}
