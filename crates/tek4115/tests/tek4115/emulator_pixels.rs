//! Issue 25's commands on the emulator, each checked against pixels worked out by hand from the
//! conventions in `docs/emulator.md`: incremental plot steps, the 4014 line styles and
//! character sizes, the 4014 escapes that leave the screen alone, the dialog area's geometry and
//! colours, segments (renew, visibility, image transform, priority, rename, delete), views
//! (viewport clipping, a window per view, the wipe index), fill patterns, and the lenient
//! grammar drawing what the clean stream draws.
//!
//! Most tests use a window of one terminal unit per pixel ([`pixel_window`]), so a terminal
//! address is the pixel it lands on.

use std::collections::BTreeSet;

use tek4115::emulator::{DialogStart, Emulator, EmulatorOptions};
use tek4115::encoder::{Encoder, EncoderOptions};
use tek4115::{ColorMapEntry, Command, Real, Xy};

use super::common::pixel_window;

/// A pixel, `(x, y)` with y from the bottom of the screen.
type Px = (i64, i64);

/// A strict emulator with the given alpha-text rule that has executed `cmds`.
fn run(start: DialogStart, cmds: &[Command]) -> Emulator {
    let options = EmulatorOptions {
        strict: true,
        ..Default::default()
    };
    let mut emu = Emulator::with_dialog_start(options, start);
    exec(&mut emu, cmds);
    emu
}

/// Execute more commands (a failure names the command).
fn exec(emu: &mut Emulator, cmds: &[Command]) {
    for c in cmds {
        emu.execute(c).unwrap_or_else(|e| panic!("{c:?}: {e}"));
    }
}

/// The colour index of pixel `(x, y)`.
fn index_at(emu: &Emulator, (x, y): Px) -> u8 {
    emu.screen_indices()[((1023 - y) * 1280 + x) as usize]
}

/// Every pixel of a non-zero index.
fn lit(emu: &Emulator) -> BTreeSet<Px> {
    lit_in(emu, |_| true)
}

/// Every pixel of a non-zero index that `keep` accepts.
fn lit_in(emu: &Emulator, keep: impl Fn(Px) -> bool) -> BTreeSet<Px> {
    emu.screen_indices()
        .iter()
        .enumerate()
        .filter(|&(_, &i)| i != 0)
        .map(|(n, _)| ((n % 1280) as i64, 1023 - (n / 1280) as i64))
        .filter(|&p| keep(p))
        .collect()
}

fn xy(x: u16, y: u16) -> Xy {
    Xy::new(x, y)
}

fn real(v: i16) -> Real {
    Real {
        mantissa: v,
        exponent: 0,
    }
}

/// After RS the pen is up; `P` lowers it, `SP` lifts it; each direction byte moves one unit
/// (one pixel here) and draws the step while the pen is down.
#[test]
fn incremental_plot_draws_one_unit_steps_with_the_pen_down() {
    let mut cmds = vec![
        pixel_window(),
        Command::EnterVectorMode,
        Command::VectorAddress(xy(100, 100)),
        Command::EnterIncrementalPlotMode,
    ];
    // east with the pen up (after RS), pen down, east ×2, north ×2, north-east, pen up, east,
    // pen down, south
    cmds.extend(b"APAADDE AP".iter().map(|&b| Command::IncrementalPlot(b)));
    cmds.push(Command::IncrementalPlot(b'H'));
    let emu = run(DialogStart::Auto, &cmds);
    let want: BTreeSet<Px> = [
        (101, 100),
        (102, 100),
        (103, 100),
        (103, 101),
        (103, 102),
        (104, 103),
        (105, 103),
        (105, 102),
    ]
    .into();
    assert_eq!(lit(&emu), want);
    assert!(emu.line_state().pen_down);

    // a 4014 dotted line (code 1: one pixel on, three off) runs on across the one-unit steps
    let mut cmds = vec![
        pixel_window(),
        Command::Select4014LineStyle(1),
        Command::EnterVectorMode,
        Command::VectorAddress(xy(200, 200)),
        Command::EnterIncrementalPlotMode,
        Command::IncrementalPlot(b'P'),
    ];
    cmds.extend(std::iter::repeat_n(Command::IncrementalPlot(b'A'), 12));
    let emu = run(DialogStart::Auto, &cmds);
    let want: BTreeSet<Px> = [(200, 200), (204, 200), (208, 200), (212, 200)].into();
    assert_eq!(lit(&emu), want);
}

/// `` ESC ` `` … `ESC w`: the pattern bits are SET LINE STYLE 0..7, a defocused beam draws the
/// same pixels, and write-through is drawn like a stored vector and counted as not modelled.
#[test]
fn the_4014_line_styles_are_set_line_style_by_pattern_bits() {
    let line = |style: Command| {
        let mut emu = Emulator::new();
        exec(
            &mut emu,
            &[
                pixel_window(),
                style,
                Command::EnterVectorMode,
                Command::VectorAddress(xy(0, 10)),
                Command::VectorAddress(xy(200, 10)),
            ],
        );
        (lit(&emu), emu.summary().unmodelled.clone())
    };
    for code in 0u8..24 {
        let (got, unmodelled) = line(Command::Select4014LineStyle(code));
        let (want, _) = line(Command::SetLineStyle(i16::from(code & 7)));
        assert_eq!(got, want, "code {code}");
        assert_eq!(
            unmodelled.is_empty(),
            code < 16,
            "code {code}: {unmodelled:?}"
        );
    }
    // by hand: dotted (1 on, 3 off) and short dash (5 on, 4 off) from x = 0
    let (dotted, _) = line(Command::Select4014LineStyle(1));
    let want: BTreeSet<Px> = (0..=200).filter(|x| x % 4 == 0).map(|x| (x, 10)).collect();
    assert_eq!(dotted, want);
    let (dashed, _) = line(Command::Select4014LineStyle(3 + 8));
    let want: BTreeSet<Px> = (0..=200).filter(|x| x % 9 < 5).map(|x| (x, 10)).collect();
    assert_eq!(dashed, want);
}

/// Alpha text on the graphics (a 4010/4014 program) in the four 4014 sizes: LF moves down one
/// line of the size (89, 82, 53, 48 units) and the next character is one advance (56, 51, 34,
/// 31 units) along, so the second glyph is the first moved by exactly that.
#[test]
fn the_4014_character_sizes_advance_and_feed_by_the_4014_grid() {
    for (size, advance, line) in [(0u8, 56, 89), (1, 51, 82), (2, 34, 53), (3, 31, 48)] {
        let text = |t: &[u8]| {
            let emu = run(
                DialogStart::Disabled,
                &[
                    pixel_window(),
                    Command::Select4014CharacterSize(size),
                    Command::EnterVectorMode,
                    Command::VectorAddress(xy(100, 500)),
                    Command::EnterAlphaMode,
                    Command::AlphaText(t.to_vec()),
                ],
            );
            lit(&emu)
        };
        let first = text(b"I");
        assert!(!first.is_empty(), "size {size}");
        let both = text(b"I\nI");
        let second: BTreeSet<Px> = both.difference(&first).copied().collect();
        let moved: BTreeSet<Px> = first
            .iter()
            .map(|&(x, y)| (x + advance, y - line))
            .collect();
        assert_eq!(second, moved, "size {size}");
    }
    // a character that would pass the right edge starts a new line at the left edge: 22
    // large characters fit in 1280 units, the 23rd and 24th are where CR LF puts them
    let run_text = |t: &[u8]| {
        let emu = run(
            DialogStart::Disabled,
            &[
                pixel_window(),
                Command::EnterVectorMode,
                Command::VectorAddress(xy(0, 500)),
                Command::EnterAlphaMode,
                Command::AlphaText(t.to_vec()),
            ],
        );
        (lit(&emu), emu.line_state().position)
    };
    let wrapped = run_text(&[b'I'; 24]);
    let by_hand = run_text(&[&[b'I'; 22][..], b"\r\nII"].concat());
    assert_eq!(wrapped, by_hand);
    assert_eq!(wrapped.1, xy(112, 500 - 89));
}

/// A 4010 vector stream (GS and addresses), encoded.
fn vectors(points: &[Xy]) -> Vec<u8> {
    let mut enc = Encoder::new(Vec::new(), EncoderOptions::default());
    enc.command(&Command::EnterVectorMode).expect("GS");
    for &p in points {
        enc.command(&Command::VectorAddress(p)).expect("address");
    }
    enc.finish().expect("finish")
}

/// A default (lenient) run of a byte stream.
fn stream(bytes: &[u8]) -> Emulator {
    let mut emu = Emulator::new();
    emu.run_stream(bytes).expect("lenient runs do not fail");
    emu
}

/// `ESC ETB` (hard copy), `ESC SUB` (GIN), `ESC ENQ` (status) and `ESC ETX` (end of Tek mode)
/// change no pixel and are counted as ignored; `ESC FF` erases the screen.
#[test]
fn the_4014_escapes_that_leave_the_screen_alone() {
    let line = vectors(&[xy(400, 400), xy(2000, 1200)]);
    let before = stream(&line);
    assert!(!lit(&before).is_empty());
    let after = stream(&[&line[..], b"\x1b\x17\x1b\x1a\x1b\x05\x1b\x03"].concat());
    assert_eq!(after.screen_indices(), before.screen_indices());
    let ignored: Vec<&str> = after.summary().ignored.keys().map(String::as_str).collect();
    assert_eq!(ignored.len(), 4, "{ignored:?}");
    let paged = stream(&[&line[..], b"\x1b\x0c"].concat());
    assert!(lit(&paged).is_empty());
    assert_eq!(paged.summary().pages, 1);
}

/// The dialog area at the bottom of the screen, one 32-pixel line per line, 16-pixel cells at
/// 80 characters: its background (LI's third index) over the lines shown (LL), each written
/// character's cell in its background, the glyph in its index, colours from TF; nothing when
/// hidden (LV 0); lines scroll up by 32 pixels; the graphics' indices never change.
#[test]
fn the_dialog_area_is_drawn_where_and_how_its_commands_say() {
    const RED: [u8; 3] = [255, 0, 0];
    const GREEN: [u8; 3] = [0, 255, 0];
    const BLUE: [u8; 3] = [0, 0, 255];
    let entry = |index, c1, c2, c3| ColorMapEntry { index, c1, c2, c3 };
    let mut emu = run(
        DialogStart::Enabled,
        &[
            Command::SetColorMode {
                coordinates: tek4115::color_mode::RGB_PERCENT,
                overlay: 0,
                grey: 1,
            },
            Command::SetDialogAreaColorMap(vec![
                entry(2, 100, 0, 0),
                entry(3, 0, 100, 0),
                entry(4, 0, 0, 100),
            ]),
            Command::SetDialogAreaIndex {
                character: 2,
                character_background: 3,
                background: 4,
            },
            Command::SetDialogAreaLines(2),
            Command::AlphaText(b"A".to_vec()),
        ],
    );
    // image rows (from the top): the two lines are rows 960..1024, the last line 992..1024
    let colour = |emu: &Emulator, x: u32, row: u32| emu.screen_rgb().get_pixel(x, row).0;
    let glyph = |emu: &Emulator, top: u32| -> BTreeSet<(u32, u32)> {
        let img = emu.screen_rgb();
        (top..top + 32)
            .flat_map(|r| (0..16).map(move |x| (x, r)))
            .filter(|&(x, r)| img.get_pixel(x, r).0 == RED)
            .map(|(x, r)| (x, r - top))
            .collect()
    };
    let img = emu.screen_rgb();
    for (x, row, p) in img.enumerate_pixels().map(|(x, r, p)| (x, r, p.0)) {
        let want: &[[u8; 3]] = if row < 960 {
            &[[0, 0, 0]]
        } else if row >= 992 && x < 16 {
            &[RED, GREEN]
        } else {
            &[BLUE]
        };
        assert!(want.contains(&p), "pixel ({x}, row {row}) is {p:?}");
    }
    let a = glyph(&emu, 992);
    assert!(a.len() > 10, "the A is drawn: {a:?}");
    assert_eq!(colour(&emu, 8, 995), GREEN, "the cell's background");
    assert!(lit(&emu).is_empty(), "the graphics are untouched");

    exec(&mut emu, &[Command::SetDialogAreaVisibility(0)]);
    assert!(emu.screen_rgb().pixels().all(|p| p.0 == [0, 0, 0]));

    // CR LF scrolls: the A moves up one line, the B is on the last line (LF alone keeps the
    // column, as on a teletype)
    exec(
        &mut emu,
        &[
            Command::SetDialogAreaVisibility(1),
            Command::AlphaText(b"\r\nB".to_vec()),
        ],
    );
    assert_eq!(glyph(&emu, 960), a);
    let b = glyph(&emu, 992);
    assert!(!b.is_empty() && b != a);
    exec(&mut emu, &[Command::AlphaText(b"\r\nC".to_vec())]);
    assert_eq!(
        glyph(&emu, 960),
        b,
        "the A scrolled out of the two lines shown"
    );
    assert_eq!(emu.dialog().text_lines(), ["B", "C"]);

    // CLEAR DIALOG SCROLL: only the area's background is left
    exec(&mut emu, &[Command::ClearDialogScroll]);
    let img = emu.screen_rgb();
    assert!(
        img.enumerate_pixels()
            .all(|(_, r, p)| p.0 == if r < 960 { [0, 0, 0] } else { BLUE })
    );
}

/// A line in segment 1 from (100, 100) to (200, 100), pivot (100, 100), in index 2.
fn one_segment() -> Vec<Command> {
    vec![
        pixel_window(),
        Command::SetPivotPoint(xy(100, 100)),
        Command::BeginSegment(1),
        Command::SetLineIndex(2),
        Command::Move(xy(100, 100)),
        Command::Draw(xy(200, 100)),
        Command::EndSegment,
    ]
}

fn row(y: i64, xs: std::ops::RangeInclusive<i64>) -> BTreeSet<Px> {
    xs.map(|x| (x, y)).collect()
}

/// A visible segment is drawn as it is defined; visibility and the image transform show at
/// RENEW VIEW: scale and rotation about the pivot, then the pivot moved to the position.
#[test]
fn segments_show_their_look_at_renew_view() {
    let mut emu = run(DialogStart::Auto, &one_segment());
    assert_eq!(lit(&emu), row(100, 100..=200));
    exec(
        &mut emu,
        &[Command::SetSegmentVisibility {
            segment: 1,
            visible: 0,
        }],
    );
    assert_eq!(
        lit(&emu),
        row(100, 100..=200),
        "nothing changes before RENEW VIEW"
    );
    exec(&mut emu, &[Command::RenewView(0)]);
    assert!(lit(&emu).is_empty());
    exec(
        &mut emu,
        &[
            Command::SetSegmentVisibility {
                segment: 1,
                visible: 1,
            },
            Command::RenewView(0),
        ],
    );
    assert_eq!(lit(&emu), row(100, 100..=200));

    let transform = |sx, rotation, position| {
        [
            Command::SetSegmentImageTransform {
                segment: 1,
                x_scale: real(sx),
                y_scale: real(1),
                rotation: real(rotation),
                position,
            },
            Command::RenewView(0),
        ]
    };
    exec(&mut emu, &transform(2, 0, xy(100, 100)));
    assert_eq!(
        lit(&emu),
        row(100, 100..=300),
        "twice as long from the pivot"
    );
    exec(&mut emu, &transform(1, 90, xy(100, 100)));
    let up: BTreeSet<Px> = (100..=200).map(|y| (100, y)).collect();
    assert_eq!(
        lit(&emu),
        up,
        "turned a quarter counter-clockwise about the pivot"
    );
    exec(&mut emu, &transform(1, 0, xy(500, 600)));
    assert_eq!(
        lit(&emu),
        row(600, 500..=600),
        "the pivot moved to (500, 600)"
    );
    assert!(lit(&emu).iter().all(|&p| index_at(&emu, p) == 2));
}

/// Higher priorities are drawn later (on top); highlighting changes no pixel; a renamed
/// segment answers to its new number; a deleted one is gone at the next RENEW VIEW.
#[test]
fn segment_priority_rename_and_delete() {
    let segment = |n: i16, index: i16| {
        [
            Command::BeginSegment(n),
            Command::SetLineIndex(index),
            Command::Move(xy(0, 300)),
            Command::Draw(xy(100, 300)),
            Command::EndSegment,
        ]
    };
    let mut cmds = vec![pixel_window()];
    cmds.extend(segment(1, 2));
    cmds.extend(segment(2, 3));
    let mut emu = run(DialogStart::Auto, &cmds);
    let line = row(300, 0..=100);
    let indices =
        |emu: &Emulator| -> BTreeSet<u8> { lit(emu).iter().map(|&p| index_at(emu, p)).collect() };
    assert_eq!(indices(&emu), [3].into(), "segment 2 was drawn last");
    let priority = |segment, priority| Command::SetSegmentPriority { segment, priority };
    exec(&mut emu, &[priority(1, 5), Command::RenewView(0)]);
    assert_eq!(indices(&emu), [2].into(), "segment 1 above segment 2");
    exec(&mut emu, &[priority(2, 9), Command::RenewView(0)]);
    assert_eq!(indices(&emu), [3].into());
    let before = emu.screen_indices().to_vec();
    exec(
        &mut emu,
        &[
            Command::SetSegmentHighlighting {
                segment: 2,
                highlighted: 1,
            },
            Command::RenewView(0),
        ],
    );
    assert_eq!(emu.screen_indices(), &before[..], "highlighting is a blink");
    exec(
        &mut emu,
        &[
            Command::RenameSegment { old: 2, new: 7 },
            Command::SetSegmentVisibility {
                segment: 7,
                visible: 0,
            },
            Command::RenewView(0),
        ],
    );
    assert_eq!(lit(&emu), line);
    assert_eq!(indices(&emu), [2].into(), "segment 7 (once 2) is hidden");
    exec(
        &mut emu,
        &[Command::DeleteSegment(1), Command::RenewView(0)],
    );
    assert!(lit(&emu).is_empty());
}

/// SET VIEWPORT in screen units (4096 × 3277 is the screen): the lower-left quarter is pixels
/// 0..=639 × 0..=511, and the view's window maps onto it (here 1280 × 1024 units, so half a
/// pixel per unit); lines are clipped to it; RENEW VIEW wipes it to its wipe index; each view
/// keeps its own window.
#[test]
fn views_map_clip_wipe_and_keep_their_windows() {
    let mut emu = run(
        DialogStart::Auto,
        &[
            Command::SetViewport {
                lower_left: xy(0, 0),
                upper_right: xy(2047, 1638),
            },
            pixel_window(),
            // y 512 of 1024 units is 512 · 1639 / 3277 / 1024 · 1024 ≈ 256.08: row 256; x to
            // 4095 units would be pixel 2047, clipped at 639
            Command::Move(xy(0, 512)),
            Command::Draw(xy(4095, 512)),
        ],
    );
    assert_eq!(lit(&emu), row(256, 0..=639));

    // view 2: a new view is the whole screen with the default window (3.2 units per pixel)
    exec(
        &mut emu,
        &[
            Command::SelectView(2),
            Command::Move(xy(0, 3200)),
            Command::Draw(xy(4095, 3200)),
        ],
    );
    assert_eq!(lit_in(&emu, |(_, y)| y > 511), row(1000, 0..=1279));
    exec(&mut emu, &[Command::SelectView(1)]);
    assert_eq!(
        emu.window().upper_right,
        xy(1279, 1023),
        "view 1's window is back"
    );

    // RENEW VIEW of view 1 erases its viewport (and only it) to the wipe index
    exec(
        &mut emu,
        &[
            Command::SetViewAttributes {
                surface: 1,
                wipe_index: 5,
                border_index: 0,
            },
            Command::RenewView(0),
        ],
    );
    for (n, &i) in emu.screen_indices().iter().enumerate() {
        let (x, y) = ((n % 1280) as i64, 1023 - (n / 1280) as i64);
        let want = if x <= 639 && y <= 511 {
            5
        } else if y == 1000 {
            1
        } else {
            0
        };
        assert_eq!(i, want, "pixel ({x}, {y})");
    }
}

/// A 2 × 2 fill pattern given by RUNLENGTH WRITE fills a panel tiled from the screen's top-left
/// pixel: screen pixel (x, y) takes cell (x mod 2, (1023 − y) mod 2), cells given top row first.
#[test]
fn a_fill_pattern_tiles_from_the_top_left() {
    let mut cmds = vec![
        pixel_window(),
        Command::BeginFillPattern {
            pattern: 1,
            width: 2,
            height: 2,
        },
        // one pixel each (length 1 at 8 bits per pixel: 256 + index) of 2, 3 (top row), 4, 5
        Command::RunlengthWrite(vec![256 + 2, 256 + 3, 256 + 4, 256 + 5]),
        Command::EndFillPattern,
        Command::SetFillPattern(1),
        Command::BeginPanelBoundary {
            start: xy(10, 10),
            draw_boundary: 0,
        },
    ];
    cmds.extend([xy(30, 10), xy(30, 30), xy(10, 30)].map(Command::Draw));
    cmds.push(Command::EndPanel);
    let emu = run(DialogStart::Auto, &cmds);
    let cells = [2u8, 3, 4, 5];
    let filled = lit(&emu);
    assert!(filled.len() >= 19 * 19, "{} pixels filled", filled.len());
    for &(x, y) in &filled {
        assert!(
            (10..=30).contains(&x) && (10..=30).contains(&y),
            "({x}, {y})"
        );
        let cell = cells[(((1023 - y) % 2) * 2 + x % 2) as usize];
        assert_eq!(index_at(&emu, (x, y)), cell, "({x}, {y})");
    }
    // by hand: y = 12 is row 1011 from the top, an odd row: cells 4 (even x), 5 (odd x)
    assert_eq!(index_at(&emu, (12, 12)), 4);
    assert_eq!(index_at(&emu, (13, 12)), 5);
    assert_eq!(index_at(&emu, (12, 13)), 2);
    assert_eq!(index_at(&emu, (13, 13)), 3);
}

/// What the lenient grammar reads draws exactly what the clean stream draws: every byte with
/// bit 8 set (a line that does not drop it), ANSI sequences between the addresses, and address
/// bytes in the wrong order (the later Hi-Y wins, as in xterm).
#[test]
fn lenient_readings_draw_what_the_clean_stream_draws() {
    let points = [xy(400, 400), xy(2000, 1200), xy(3000, 400), xy(400, 2800)];
    let clean = vectors(&points);
    let reference = stream(&clean);
    assert!(!lit(&reference).is_empty());
    assert_eq!(reference.summary().decode_warnings, 0);

    let eight_bit: Vec<u8> = clean.iter().map(|b| b | 0x80).collect();
    let masked = stream(&eight_bit);
    assert_eq!(masked.screen_indices(), reference.screen_indices());
    assert!(masked.summary().decode_warnings > 0);

    let mut with_ansi = vectors(&points[..2]);
    with_ansi.extend_from_slice(b"\x1b[1;31m");
    with_ansi.extend_from_slice(&vectors(&points[1..])[1..]);
    let ansi = stream(&with_ansi);
    assert_eq!(ansi.summary().ignored.get("ANSI ESC [1;31m"), Some(&1));
    assert_eq!(ansi.screen_indices(), reference.screen_indices());

    // GS, Hi-Y 1, Hi-Y 2, Lo-X 0 reads as GS, Hi-Y 2, Lo-X 0: a move to (0, 256); then a line
    let tail = &vectors(&[xy(2048, 2048)])[1..];
    let out_of_order = stream(&[&b"\x1d\x21\x22\x40"[..], tail].concat());
    let in_order = stream(&[&b"\x1d\x22\x40"[..], tail].concat());
    assert_eq!(out_of_order.summary().decode_warnings, 1);
    assert!(!lit(&in_order).is_empty());
    assert_eq!(out_of_order.screen_indices(), in_order.screen_indices());
}

/// FS in a 4010/4014 program is the 4014's point plot: one pixel per address; once the stream
/// has used a 4100-series command it is marker mode, drawing the current marker type.
#[test]
fn fs_plots_points_in_a_4014_program_and_markers_in_a_4100_one() {
    let points = [
        Command::EnterMarkerMode,
        Command::VectorAddress(xy(2000, 1600)),
    ];
    let emu = run(DialogStart::Auto, &points);
    // 2000 / 3.2 = 625, 1600 / 3.2 = 500 (the default window, 3.2 units per pixel)
    assert_eq!(lit(&emu), [(625, 500)].into());
    let mut cmds = vec![Command::SetMarkerType(2)];
    cmds.extend(points);
    let emu = run(DialogStart::Auto, &cmds);
    let plus = lit(&emu);
    assert!(plus.len() > 5 && plus.contains(&(625, 500)), "{plus:?}");
    assert!(
        plus.iter().all(|&(x, y)| x == 625 || y == 500),
        "a plus: {plus:?}"
    );
}

/// The 4014's 12-bit addresses: the Extra byte carries the low two bits of x (bits 0–1) and y
/// (bits 2–3), sent before Lo-Y; omitted bytes keep their last value, the Extra byte too. With
/// one unit per pixel: (100, 200) in full, then Extra + Lo-Y + Lo-X for (101, 203), then Lo-X
/// alone for x = 104 + the remembered low bits 1 = 105.
#[test]
fn twelve_bit_addresses_and_omission_land_on_the_exact_pixels() {
    let mut enc = Encoder::new(Vec::new(), EncoderOptions::default());
    enc.command(&pixel_window()).expect("window");
    let mut bytes = enc.finish().expect("finish");
    // (100, 200): Hi-Y 1, Extra 0, Lo-Y 200 >> 2 & 31 = 18, Hi-X 0, Lo-X 100 >> 2 = 25
    bytes.extend_from_slice(&[0x1D, 0x21, 0x60, 0x72, 0x20, 0x59]);
    // (101, 203): Extra 0x60 | 3 << 2 | 1, Lo-Y 18, Lo-X 25
    bytes.extend_from_slice(&[0x6D, 0x72, 0x59]);
    // Lo-X 26 alone: x = 26 << 2 | 1
    bytes.extend_from_slice(&[0x5A, 0x1F]);
    let emu = stream(&bytes);
    assert_eq!(emu.summary().decode_warnings, 0);
    let by_commands = run(
        DialogStart::Auto,
        &[
            pixel_window(),
            Command::Move(xy(100, 200)),
            Command::Draw(xy(101, 203)),
            Command::Draw(xy(105, 203)),
        ],
    );
    assert_eq!(lit(&emu), lit(&by_commands));
    let right = lit(&emu).iter().filter(|p| p.1 == 203).map(|p| p.0).max();
    assert_eq!(right, Some(105), "a 10-bit reading would end at 104");
}

/// RENEW VIEW 0 renews the current view, the reading that makes ZB's `KN 0` and PLplot's
/// `KN 1` the same screen clear at power-up (view 1 current); with view 2 current they differ.
#[test]
fn renew_view_0_is_the_current_view() {
    let setup = |current: i16| {
        vec![
            pixel_window(),
            Command::Move(xy(0, 100)),
            Command::Draw(xy(1279, 100)),
            Command::SelectView(current),
            Command::SetViewAttributes {
                surface: 1,
                wipe_index: 3,
                border_index: 0,
            },
        ]
    };
    let renew = |current: i16, n: i16| {
        let mut cmds = setup(current);
        cmds.push(Command::RenewView(n));
        run(DialogStart::Auto, &cmds).screen_indices().to_vec()
    };
    assert_eq!(renew(1, 0), renew(1, 1));
    assert!(renew(1, 0).iter().all(|&i| i == 3), "view 1 wiped to 3");
    // both views cover the screen; each wipes to its own index: view 2 to 3, view 1 to 0
    assert!(renew(2, 0).iter().all(|&i| i == 3));
    assert!(renew(2, 1).iter().all(|&i| i == 0));
}

/// A segment scaled by 27859 · 2^41 (a real SET SEGMENT IMAGE TRANSFORM can carry) throws its
/// ends ±6 · 10^18 pixels apart, more than an `i64` difference holds: the mapping clamps them
/// (`vector::FARTHEST_PX`), the line is clipped to the screen and crosses it; nothing overflows
/// (the emulator properties found the overflow at 256 cases).
#[test]
fn a_huge_segment_scale_crosses_the_screen() {
    let mut emu = run(
        DialogStart::Auto,
        &[
            pixel_window(),
            Command::SetPivotPoint(xy(100, 100)),
            Command::BeginSegment(1),
            Command::SetLineIndex(2),
            Command::Move(xy(0, 100)),
            Command::Draw(xy(200, 100)),
            Command::EndSegment,
        ],
    );
    assert_eq!(lit(&emu), row(100, 0..=200));
    exec(
        &mut emu,
        &[
            Command::SetSegmentImageTransform {
                segment: 1,
                x_scale: Real {
                    mantissa: 27859,
                    exponent: 41,
                },
                y_scale: real(1),
                rotation: real(0),
                position: xy(100, 100),
            },
            Command::RenewView(0),
        ],
    );
    assert_eq!(lit(&emu), row(100, 0..=1279));
}
