//! Golden-image tests of the 4115B emulator (tiny-skia style): each test drives the emulator with
//! a command list, crops the part of the screen it drew and compares it **exactly** with a small
//! PNG in `fixtures/emulator/`. Regenerate with `TUNNELVIS_BLESS=1 cargo test -p tek4115 --test
//! tek4115 emulator_golden` and look at every image before committing it.

use super::common::{check_golden, pixel_window, run_strict};
use tek4115::emulator::{Emulator, EmulatorOptions};
use tek4115::{ColorMapEntry, Command, Real, Xy};

fn xy(x: u16, y: u16) -> Xy {
    Xy::new(x, y)
}

/// RASTER WRITE packing (§2.5), written independently of the crate's encoder.
fn pack(values: &[u8], bpp: u32) -> Vec<u8> {
    let mut bits: Vec<bool> = Vec::new();
    for &v in values {
        for b in (0..bpp).rev() {
            bits.push(v >> b & 1 == 1);
        }
    }
    bits.chunks(6)
        .map(|c| {
            let mut g = 0u8;
            for i in 0..6 {
                g = g << 1 | u8::from(c.get(i).copied().unwrap_or(false));
            }
            0x20 + g
        })
        .collect()
}

#[test]
fn golden_line_styles() {
    let mut cmds = vec![pixel_window()];
    for style in 0..8u16 {
        let y = 10 + style * 10;
        cmds.push(Command::SetLineIndex(1 + style as i16));
        cmds.push(Command::SetLineStyle(style as i16));
        cmds.push(Command::Move(xy(4, y)));
        cmds.push(Command::Draw(xy(150, y)));
        // a diagonal joint, to show the pattern running on across it
        cmds.push(Command::Draw(xy(170, y + 6)));
    }
    let emu = run_strict(&cmds);
    check_golden("line_styles", &emu, 0, 0, 176, 94);
}

#[test]
fn golden_panels() {
    let cmds = vec![
        pixel_window(),
        // a square with a square hole (two boundaries), outlined in white
        Command::SetLineIndex(1),
        Command::SetFillPattern(-2),
        Command::BeginPanelBoundary {
            start: xy(5, 5),
            draw_boundary: 1,
        },
        Command::Draw(xy(55, 5)),
        Command::Draw(xy(55, 55)),
        Command::Draw(xy(5, 55)),
        Command::Move(xy(20, 20)),
        Command::Draw(xy(40, 20)),
        Command::Draw(xy(40, 40)),
        Command::Draw(xy(20, 40)),
        Command::EndPanel,
        // a pentagram in vector mode, no outline: even-odd leaves its centre empty
        Command::SetFillPattern(-4),
        Command::BeginPanelBoundary {
            start: xy(90, 55),
            draw_boundary: 0,
        },
        Command::EnterVectorMode,
        Command::VectorAddress(xy(105, 5)),
        Command::VectorAddress(xy(65, 36)),
        Command::VectorAddress(xy(115, 36)),
        Command::VectorAddress(xy(75, 5)),
        Command::EnterAlphaMode,
        Command::EndPanel,
        // a concave arrow with a dashed outline
        Command::SetLineIndex(7),
        Command::SetLineStyle(3),
        Command::SetFillPattern(-3),
        Command::BeginPanelBoundary {
            start: xy(125, 25),
            draw_boundary: 1,
        },
        Command::Draw(xy(150, 50)),
        Command::Draw(xy(175, 25)),
        Command::Draw(xy(160, 25)),
        Command::Draw(xy(160, 5)),
        Command::Draw(xy(140, 5)),
        Command::Draw(xy(140, 25)),
        Command::EndPanel,
    ];
    let emu = run_strict(&cmds);
    check_golden("panels", &emu, 0, 0, 180, 60);
}

#[test]
fn golden_text() {
    let line = |y: u16| Command::Move(xy(4, y));
    let text = |s: &str| Command::GraphicText(s.as_bytes().to_vec());
    let size = |w: i16, h: i16, s: i16| Command::SetGraphtextSize {
        width: w,
        height: h,
        spacing: s,
    };
    let cmds = vec![
        pixel_window(),
        Command::SetTextIndex(1),
        size(8, 12, 3),
        line(210),
        text("ABCDEFGHIJKLMNOPQRSTUVWXYZ"),
        line(190),
        text("abcdefghijklmnopqrstuvwxyz"),
        line(170),
        text("0123456789 !\"#$%&'()*+,-./"),
        line(150),
        text(":;<=>?@[\\]^_`{|}~"),
        Command::SetTextIndex(7),
        size(5, 8, 2),
        line(130),
        text("Pressure coefficient Cp = -0.42"),
        Command::SetTextIndex(5),
        size(8, 12, 3),
        Command::SetGraphtextRotation(Real {
            mantissa: 30,
            exponent: 0,
        }),
        line(6),
        text("rotated 30 deg"),
        Command::SetGraphtextRotation(Real {
            mantissa: 45,
            exponent: 1,
        }),
        Command::Move(xy(250, 10)),
        text("up 90"),
    ];
    let emu = run_strict(&cmds);
    check_golden("text", &emu, 0, 0, 290, 230);
}

/// A 24 × 12 test image: diagonal colour bands plus a one-pixel frame, values `< 2^bpp`.
fn test_image(bpp: u32) -> Vec<u8> {
    let max = (1u32 << bpp) - 1;
    let (w, h) = (24u32, 12u32);
    (0..h)
        .flat_map(|r| {
            (0..w).map(move |c| {
                if r == 0 || c == 0 || r == h - 1 || c == w - 1 {
                    max as u8
                } else {
                    ((r + c) / 3 % (max + 1)) as u8
                }
            })
        })
        .collect()
}

/// A machine-RGB colour map of scattered hues for indices 2..=255, so neighbouring values differ.
fn ramp_map() -> Command {
    Command::SetSurfaceColorMap {
        surface: 1,
        entries: (2..256)
            .map(|i| ColorMapEntry {
                index: i,
                c1: (i * 37) % 256,
                c2: (i * 91) % 256,
                c3: (i * 53) % 256,
            })
            .collect(),
    }
}

fn machine_rgb() -> Command {
    Command::SetColorMode {
        coordinates: 4,
        overlay: 1,
        grey: 1,
    }
}

#[test]
fn golden_raster_write_1_4_8_bpp() {
    let mut cmds = vec![machine_rgb(), ramp_map()];
    for (k, bpp) in [1u32, 4, 8].into_iter().enumerate() {
        let img = test_image(bpp);
        let left = 2 + 30 * k as u16;
        cmds.push(Command::BeginPixelOperations {
            surface: -1,
            alu_mode: 11,
            bits_per_pixel: bpp as i16,
        });
        // upper-left then lower-right (RAL order)
        cmds.push(Command::SetPixelViewport {
            first: xy(left, 2 + 11),
            second: xy(left + 23, 2),
        });
        // rows in two commands of unequal length: the beam must wrap by itself
        let split = 24 * 5 + 7;
        for part in [&img[..split], &img[split..]] {
            cmds.push(Command::RasterWrite {
                pixel_count: part.len() as i16,
                packed: pack(part, bpp),
            });
        }
    }
    let emu = run_strict(&cmds);
    check_golden("raster_write", &emu, 0, 0, 90, 16);
}

#[test]
fn golden_runlength_write_1_4_8_bpp() {
    let mut cmds = vec![machine_rgb(), ramp_map()];
    for (k, bpp) in [1u32, 4, 8].into_iter().enumerate() {
        let img = test_image(bpp);
        let left = 2 + 30 * k as u16;
        cmds.push(Command::BeginPixelOperations {
            surface: 0,
            alu_mode: 11,
            bits_per_pixel: bpp as i16,
        });
        // lower-left then upper-right (ZB order)
        cmds.push(Command::SetPixelViewport {
            first: xy(left, 2),
            second: xy(left + 23, 13),
        });
        let mut codes = Vec::new();
        let mut i = 0;
        while i < img.len() {
            let mut j = i;
            while j < img.len() && img[j] == img[i] {
                j += 1;
            }
            codes.push((((j - i) as i32) << bpp | i32::from(img[i])) as i16);
            i = j;
        }
        for chunk in codes.chunks(5) {
            cmds.push(Command::RunlengthWrite(chunk.to_vec()));
        }
    }
    let emu = run_strict(&cmds);
    check_golden("runlength_write", &emu, 0, 0, 90, 16);
    // same picture as RASTER WRITE
    let raster = {
        let mut cmds = vec![machine_rgb(), ramp_map()];
        for (k, bpp) in [1u32, 4, 8].into_iter().enumerate() {
            let img = test_image(bpp);
            let left = 2 + 30 * k as u16;
            cmds.push(Command::BeginPixelOperations {
                surface: -1,
                alu_mode: 11,
                bits_per_pixel: bpp as i16,
            });
            cmds.push(Command::SetPixelViewport {
                first: xy(left, 13),
                second: xy(left + 23, 2),
            });
            cmds.push(Command::RasterWrite {
                pixel_count: img.len() as i16,
                packed: pack(&img, bpp),
            });
        }
        run_strict(&cmds)
    };
    assert_eq!(emu.screen_indices(), raster.screen_indices());
}

#[test]
fn golden_color_map_changes_mid_stream() {
    let bar = |index: i16, x: u16| {
        vec![
            Command::SetFillPattern(-index),
            Command::BeginPanelBoundary {
                start: xy(x, 2),
                draw_boundary: 0,
            },
            Command::Draw(xy(x + 10, 2)),
            Command::Draw(xy(x + 10, 22)),
            Command::Draw(xy(x, 22)),
            Command::EndPanel,
        ]
    };
    let mut cmds = vec![pixel_window()];
    // 16 bars in the power-up colours
    for i in 0..16 {
        cmds.extend(bar(i, 2 + 12 * i as u16));
    }
    // a second row of bars 16..23, then re-map them in each colour system
    for i in 16..24 {
        cmds.extend(
            bar(i, 2 + 12 * (i - 16) as u16)
                .into_iter()
                .map(|c| match c {
                    Command::BeginPanelBoundary {
                        start,
                        draw_boundary,
                    } => Command::BeginPanelBoundary {
                        start: xy(start.x, 26),
                        draw_boundary,
                    },
                    Command::Draw(p) => Command::Draw(xy(p.x, p.y + 24)),
                    other => other,
                }),
        );
    }
    let entry = |index, c1, c2, c3| ColorMapEntry { index, c1, c2, c3 };
    let mode = |coordinates| Command::SetColorMode {
        coordinates,
        overlay: 1,
        grey: 1,
    };
    cmds.extend([
        mode(1), // RGB percent
        Command::SetSurfaceColorMap {
            surface: 1,
            entries: vec![entry(16, 100, 50, 0), entry(17, 50, 50, 50)],
        },
        mode(3), // HLS: hue 0 = blue
        Command::SetSurfaceColorMap {
            surface: 1,
            entries: vec![entry(18, 0, 50, 100), entry(19, 180, 50, 100)],
        },
        mode(2), // CMY
        Command::SetSurfaceColorMap {
            surface: 1,
            entries: vec![entry(20, 0, 100, 100), entry(21, 100, 0, 0)],
        },
        mode(4), // machine RGB
        Command::SetSurfaceColorMap {
            surface: 1,
            entries: vec![entry(22, 255, 255, 255), entry(23, 200, 100, 50)],
        },
        // and the background
        Command::SetBackgroundColor(40, 40, 60),
    ]);
    let emu = run_strict(&cmds);
    let p = emu.palette();
    assert_eq!(
        (p[16], p[18], p[19], p[20], p[21], p[22]),
        (
            scene::Rgb8::new(255, 128, 0),
            scene::Rgb8::new(0, 0, 255),
            scene::Rgb8::new(255, 255, 0),
            scene::Rgb8::new(255, 0, 0),
            scene::Rgb8::new(0, 255, 255),
            scene::Rgb8::new(255, 255, 255),
        )
    );
    check_golden("color_map", &emu, 0, 0, 196, 50);
}

#[test]
fn golden_markers() {
    let mut cmds = vec![pixel_window(), Command::SetLineIndex(3)];
    for m in 0..11u16 {
        cmds.push(Command::SetMarkerType(m as i16));
        cmds.push(Command::DrawMarker(xy(8 + 14 * m, 8)));
    }
    // marker mode (FS) with the last type
    cmds.push(Command::SetLineIndex(6));
    cmds.push(Command::EnterMarkerMode);
    for x in [8u16, 22, 36] {
        cmds.push(Command::VectorAddress(xy(x, 22)));
    }
    cmds.push(Command::EnterAlphaMode);
    let emu = run_strict(&cmds);
    check_golden("markers", &emu, 0, 0, 160, 30);
}

#[test]
fn golden_alpha_text_with_the_dialog_area_disabled() {
    // a 4014-style label: GS vectors, US, text with CR LF; then the same with the dialog enabled
    // default window: alpha text is sized in terminal units (4014 grid, 56-unit advance)
    let cmds = vec![
        Command::EnableDialogArea(0),
        Command::SetTextIndex(3),
        Command::EnterVectorMode,
        Command::VectorAddress(xy(40, 200)),
        Command::VectorAddress(xy(600, 200)),
        Command::EnterVectorMode,
        Command::VectorAddress(xy(40, 120)),
        Command::EnterAlphaMode,
        Command::AlphaText(b"4014 label\r\nline 2\x08!".to_vec()),
    ];
    let emu = run_strict(&cmds);
    check_golden("alpha_text", &emu, 0, 0, 200, 70);
    // with the dialog area enabled (power-up) in a 4100 stream (SET TEXT INDEX is a 4100
    // command) the text goes to the dialog area: the graphics show only the vector, the dialog
    // area holds the two lines
    let mut emu = Emulator::new();
    for c in cmds.iter().filter(|c| **c != Command::EnableDialogArea(0)) {
        emu.execute(c).unwrap();
    }
    let lit = emu.screen_indices().iter().filter(|&&i| i != 0).count();
    assert_eq!(
        lit, 176,
        "only the vector from (40, 200) to (600, 200) is on the graphics"
    );
    assert_eq!(emu.dialog().text_lines(), ["4014 label", "line !"]);
    assert!(emu.summary().unmodelled.is_empty(), "{}", emu.summary());
}

#[test]
fn raster_and_runlength_agree_at_every_depth() {
    use tek4115::pixel::{BitsPerPixel, pack_pixels, runlength_code, runs};
    for bpp in 1..=8u8 {
        let depth = BitsPerPixel::new(bpp).unwrap();
        let (w, h) = (37u16, 11u16);
        let img: Vec<u8> = (0..u32::from(w) * u32::from(h))
            .map(|i| ((i / 5 + i * i / 97) % 256) as u8 & depth.max_value())
            .collect();
        let setup = |cmds: &mut Vec<Command>| {
            cmds.push(Command::BeginPixelOperations {
                surface: -1,
                alu_mode: 11,
                bits_per_pixel: i16::from(bpp),
            });
            cmds.push(Command::SetPixelViewport {
                first: xy(100, 200 + h - 1),
                second: xy(100 + w - 1, 200),
            });
        };
        let mut a = Vec::new();
        setup(&mut a);
        a.push(Command::RasterWrite {
            pixel_count: img.len() as i16,
            packed: pack_pixels(&img, depth),
        });
        let mut b = Vec::new();
        setup(&mut b);
        let codes: Vec<i16> = runs(&img, depth)
            .into_iter()
            .map(|(len, c)| runlength_code(u32::from(len), c, depth).unwrap())
            .collect();
        b.push(Command::RunlengthWrite(codes));
        let (ea, eb) = (run_strict(&a), run_strict(&b));
        assert!(ea.screen_indices() == eb.screen_indices(), "{bpp} bpp");
        // and the image is where it should be, top row first
        let idx = ea.screen_indices();
        for r in 0..usize::from(h) {
            let row = 1023 - (200 + usize::from(h) - 1 - r);
            let got = &idx[row * 1280 + 100..row * 1280 + 100 + usize::from(w)];
            assert_eq!(
                got,
                &img[r * usize::from(w)..(r + 1) * usize::from(w)],
                "{bpp} bpp row {r}"
            );
        }
    }
}

#[test]
fn pages_are_kept_when_erased_and_grey_mode_greys_the_palette() {
    let mut emu = Emulator::with_options(EmulatorOptions {
        keep_pages: true,
        ..Default::default()
    });
    let line = |i: i16| {
        [
            Command::SetLineIndex(i),
            Command::Move(xy(0, 0)),
            Command::Draw(xy(4095, 0)),
        ]
    };
    for c in line(2)
        .iter()
        .chain(&[Command::Page, Command::Page])
        .chain(&line(3))
    {
        emu.execute(c).unwrap();
    }
    // the second PAGE erased a blank screen: one page kept, the red one
    assert_eq!(emu.pages().len(), 1);
    assert_eq!(emu.summary().pages, 1);
    let page = emu.pages()[0].to_rgb();
    assert_eq!(page.get_pixel(100, 1023).0, [255, 0, 0]);
    assert_eq!(emu.screen_rgb().get_pixel(100, 1023).0, [0, 255, 0]);
    assert!(emu.screen_is_drawn());
    emu.execute(&Command::SetColorMode {
        coordinates: 1,
        overlay: 1,
        grey: 2,
    })
    .unwrap();
    // green (0, 255, 0) at NTSC weight 0.587
    assert_eq!(emu.screen_rgb().get_pixel(100, 1023).0, [150, 150, 150]);
}

/// `take_pages` hands over the pages erased so far and keeps none, so `view --pages` can write
/// each page as it completes and hold one page in memory, not all of them.
#[test]
fn taken_pages_are_not_kept() {
    let mut emu = Emulator::with_options(EmulatorOptions {
        keep_pages: true,
        ..Default::default()
    });
    let mut taken = 0;
    for k in 0..20 {
        for c in [
            Command::SetLineIndex(1 + (k % 3) as i16),
            Command::Move(xy(0, 4 * k)),
            Command::Draw(xy(4095, 4 * k)),
            Command::Page,
        ] {
            emu.execute(&c).unwrap();
        }
        let pages = emu.take_pages();
        assert_eq!(pages.len(), 1, "page {k}");
        assert!(emu.pages().is_empty());
        taken += pages.len();
    }
    assert_eq!(taken, 20);
    assert_eq!(emu.summary().pages, 20);
    assert!(emu.take_pages().is_empty());
}
