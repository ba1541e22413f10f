//! Property tests of the protocol crate (bounded, so they stay fast in CI):
//!
//! * decode(encode(cmds)) == cmds for arbitrary command sequences, under every encoder option
//!   set (plain, compact, gnuplot-style omission everywhere);
//! * decoding arbitrary bytes never panics, reports in-bounds, increasing offsets, and the
//!   streaming decoder gives the same results for any chunking;
//! * what decodes from foreign bytes re-encodes to a stream that decodes to the same commands
//!   (unknown sequences pass through byte for byte);
//! * xy addresses with byte omission and integers round-trip exhaustively / by property;
//! * all of it in both grammars, strict and lenient (`Grammar`), the 4010/4014 commands, segments,
//!   views, fill patterns and the dialog area included.

use proptest::prelude::*;
use tek4115::params::{self, XyRegisters, is_alpha_text};
use tek4115::{
    ColorMapEntry, Command, Encoder, EncoderOptions, Grammar, Real, StreamDecoder, StreamMode, Xy,
    XyOmission, decode, decode_with, lower_vectors,
};

const GRAMMARS: [Grammar; 2] = [Grammar::Strict, Grammar::Lenient];

fn int() -> impl Strategy<Value = i16> {
    prop_oneof![
        -32767i16..=32767,
        -20i16..=20,
        Just(0),
        Just(32767),
        Just(-32767)
    ]
}

fn xy() -> impl Strategy<Value = Xy> {
    prop_oneof![
        (0u16..=4095, 0u16..=4095).prop_map(|(x, y)| Xy { x, y }),
        // small steps, where omission matters
        (0u16..=8, 0u16..=8).prop_map(|(x, y)| Xy { x, y }),
    ]
}

fn ints(max: usize) -> impl Strategy<Value = Vec<i16>> {
    prop::collection::vec(int(), 0..max)
}

fn chars(max: usize) -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(0x20u8..=0x7F, 0..max)
}

fn unknown() -> impl Strategy<Value = Command> {
    (
        (0x41u8..=0x5A, 0x20u8..=0x7E),
        prop::collection::vec(
            any::<u8>().prop_filter("no sync", |b| !params::is_sync(*b)),
            0..12,
        ),
    )
        .prop_filter("not a modelled opcode", |((a, b), _)| {
            tek4115::opcode::lookup(&[*a, *b]).is_none()
        })
        .prop_map(|((a, b), params)| Command::Unknown {
            opcode: vec![a, b],
            params,
        })
}

fn command() -> impl Strategy<Value = Command> {
    let simple = prop_oneof![
        int().prop_map(Command::SelectCode),
        Just(Command::Page),
        Just(Command::EnterVectorMode),
        Just(Command::EnterMarkerMode),
        Just(Command::EnterAlphaMode),
        int().prop_map(Command::SetDialogAreaVisibility),
        int().prop_map(Command::SetDialogAreaLines),
        Just(Command::ClearDialogScroll),
        int().prop_map(Command::EnableDialogArea),
        int().prop_map(Command::SetFlaggingMode),
        int().prop_map(Command::SetQueueSize),
        int().prop_map(Command::SetIgnoreDeletes),
        int().prop_map(Command::SetEcho),
        Just(Command::Cancel),
        int().prop_map(Command::RenewView),
        int().prop_map(Command::ClearView),
        int().prop_map(Command::DeleteSegment),
        int().prop_map(Command::SetBorderVisibility),
        int().prop_map(Command::SetFixupLevel),
        int().prop_map(Command::SetLineIndex),
        int().prop_map(Command::SetLineStyle),
        int().prop_map(Command::SetMarkerType),
        int().prop_map(Command::SetFillPattern),
        int().prop_map(Command::SetTextIndex),
        int().prop_map(Command::SetGraphtextPrecision),
        int().prop_map(Command::SetGraphtextFont),
        int().prop_map(Command::SetCharacterPath),
        int().prop_map(Command::SetGraphicsAreaWritingMode),
        Just(Command::EndPanel),
        (0u8..=3).prop_map(Command::Select4014CharacterSize),
        (0u8..=23).prop_map(Command::Select4014LineStyle),
        Just(Command::HardCopy),
        Just(Command::EnterGinMode),
        Just(Command::StatusEnquiry),
        Just(Command::EndTekMode),
        Just(Command::EnterIncrementalPlotMode),
        int().prop_map(Command::BeginSegment),
        Just(Command::EndSegment),
        int().prop_map(Command::SelectView),
        Just(Command::EndFillPattern),
        int().prop_map(Command::SetDialogAreaChars),
    ];
    let composite = prop_oneof![
        (int(), int(), int()).prop_map(|(a, b, c)| Command::SetColorMode {
            coordinates: a,
            overlay: b,
            grey: c
        }),
        (
            int(),
            prop::collection::vec((int(), int(), int(), int()), 0..5)
        )
            .prop_map(|(s, q)| {
                Command::SetSurfaceColorMap {
                    surface: s,
                    entries: q
                        .into_iter()
                        .map(|(index, c1, c2, c3)| ColorMapEntry { index, c1, c2, c3 })
                        .collect(),
                }
            }),
        (int(), int(), int()).prop_map(|(a, b, c)| Command::SetBackgroundColor(a, b, c)),
        (int(), int(), int()).prop_map(|(a, b, c)| Command::SetGinCursorColor(a, b, c)),
        ints(6).prop_map(Command::SetSurfaceDefinitions),
        (xy(), xy()).prop_map(|(a, b)| Command::SetWindow {
            lower_left: a,
            upper_right: b
        }),
        xy().prop_map(Command::Move),
        xy().prop_map(Command::Draw),
        xy().prop_map(Command::DrawMarker),
        (xy(), int()).prop_map(|(a, b)| Command::BeginPanelBoundary {
            start: a,
            draw_boundary: b
        }),
        chars(10).prop_map(Command::GraphicText),
        (int(), int(), int()).prop_map(|(a, b, c)| Command::SetGraphtextSize {
            width: a,
            height: b,
            spacing: c
        }),
        (int(), int()).prop_map(|(m, e)| Command::SetGraphtextRotation(Real {
            mantissa: m,
            exponent: e
        })),
        (int(), int()).prop_map(|(a, b)| Command::SetBackgroundIndices(a, b)),
        (int(), int(), int()).prop_map(|(a, b, c)| Command::BeginPixelOperations {
            surface: a,
            alu_mode: b,
            bits_per_pixel: c
        }),
        (xy(), xy()).prop_map(|(a, b)| Command::SetPixelViewport {
            first: a,
            second: b
        }),
        xy().prop_map(Command::SetPixelBeamPosition),
        (int(), chars(12)).prop_map(|(n, p)| Command::RasterWrite {
            pixel_count: n,
            packed: p
        }),
        ints(8).prop_map(Command::RunlengthWrite),
        xy().prop_map(Command::SetPivotPoint),
        (int(), xy())
            .prop_map(|(segment, position)| Command::SetSegmentPosition { segment, position }),
        (int(), int(), int(), int(), xy()).prop_map(|(segment, a, b, c, position)| {
            let r = |m| Real {
                mantissa: m,
                exponent: -1,
            };
            Command::SetSegmentImageTransform {
                segment,
                x_scale: r(a),
                y_scale: r(b),
                rotation: r(c),
                position,
            }
        }),
        (int(), int())
            .prop_map(|(segment, visible)| Command::SetSegmentVisibility { segment, visible }),
        (int(), int()).prop_map(|(segment, highlighted)| Command::SetSegmentHighlighting {
            segment,
            highlighted
        }),
        (int(), int())
            .prop_map(|(segment, priority)| Command::SetSegmentPriority { segment, priority }),
        (int(), int()).prop_map(|(old, new)| Command::RenameSegment { old, new }),
        (xy(), xy()).prop_map(|(lower_left, upper_right)| Command::SetViewport {
            lower_left,
            upper_right
        }),
        (int(), int(), int()).prop_map(|(a, b, c)| Command::SetViewAttributes {
            surface: a,
            wipe_index: b,
            border_index: c
        }),
        (int(), int(), int()).prop_map(|(pattern, width, height)| Command::BeginFillPattern {
            pattern,
            width,
            height
        }),
        (int(), int(), int()).prop_map(|(a, b, c)| Command::SetDialogAreaIndex {
            character: a,
            character_background: b,
            background: c
        }),
        prop::collection::vec((int(), int(), int(), int()), 0..4).prop_map(|q| {
            Command::SetDialogAreaColorMap(
                q.into_iter()
                    .map(|(index, c1, c2, c3)| ColorMapEntry { index, c1, c2, c3 })
                    .collect(),
            )
        }),
    ];
    prop_oneof![
        3 => simple,
        3 => composite,
        // vector runs need many addresses
        6 => xy().prop_map(Command::VectorAddress),
        2 => prop::sample::select(b" PABDEFHIJ".to_vec()).prop_map(Command::IncrementalPlot),
        1 => prop::collection::vec(
            any::<u8>().prop_filter("text byte", |b| is_alpha_text(*b)),
            1..10
        )
        .prop_map(Command::AlphaText),
        1 => unknown(),
    ]
}

/// Make an arbitrary sequence one the stream can carry: addresses only in vector/marker mode,
/// incremental plot bytes only in incremental plot mode, text only in alpha mode, none of them
/// right after an Unknown (whose parameters would absorb them), adjacent text runs merged (they
/// decode as one).
fn canonical(cmds: Vec<Command>) -> Vec<Command> {
    let mut out: Vec<Command> = Vec::new();
    let mut mode = StreamMode::Alpha;
    for c in cmds {
        let after_unknown = matches!(out.last(), Some(Command::Unknown { .. }));
        match &c {
            Command::VectorAddress(_) if !mode.takes_addresses() || after_unknown => continue,
            Command::IncrementalPlot(_) if mode != StreamMode::Incremental || after_unknown => {
                continue;
            }
            Command::AlphaText(_) if mode != StreamMode::Alpha || after_unknown => continue,
            Command::AlphaText(t) => {
                if let Some(Command::AlphaText(prev)) = out.last_mut() {
                    prev.extend_from_slice(t);
                    continue;
                }
            }
            _ => {}
        }
        mode = mode.after(&c);
        out.push(c);
    }
    out
}

fn encode(cmds: &[Command], opts: EncoderOptions) -> Vec<u8> {
    let mut e = Encoder::new(Vec::new(), opts);
    for c in cmds {
        e.command(c).unwrap_or_else(|err| panic!("{c:?}: {err}"));
    }
    e.finish().unwrap()
}

fn decoded(bytes: &[u8]) -> Vec<Command> {
    decoded_in(bytes, Grammar::Strict)
}

fn decoded_in(bytes: &[u8], grammar: Grammar) -> Vec<Command> {
    decode_with(bytes, grammar)
        .into_iter()
        .map(|r| r.unwrap_or_else(|e| panic!("{e}")).command)
        .collect()
}

/// `cmds` without the unknown sequences the lenient grammar reads as ANSI (`ESC P` followed by
/// a byte that is not an uppercase letter is a DCS there): the lenient grammar cannot carry
/// them as unknowns.
fn lenient_carries(cmds: Vec<Command>) -> Vec<Command> {
    canonical(
        cmds.into_iter()
            .filter(|c| {
                !matches!(c, Command::Unknown { opcode, params }
                    if opcode.first() == Some(&b'P') && !opcode.get(1).is_some_and(u8::is_ascii_uppercase)
                        || params.iter().any(|&b| b >= 0x80))
            })
            .collect(),
    )
}

/// `cmds` encoded (plain options) and decoded again, canonical. A command cut short by the
/// next ESC decodes as `Unknown` with the parameters read so far; re-encoded as the *last*
/// command of a stream it would be cut short by the end of the stream instead, which the
/// decoder rightly reports as a truncated stream. So both streams end the same way: a PAGE
/// (ESC FF) is encoded after the commands and must come back as the last command.
fn re_encoded_and_decoded(cmds: &[Command]) -> Vec<Command> {
    let mut with_end = cmds.to_vec();
    with_end.push(Command::Page);
    let mut back = canonical(decoded(&encode(&with_end, EncoderOptions::plain())));
    assert_eq!(back.pop(), Some(Command::Page), "the closing PAGE");
    back
}

/// The minimal stream proptest found: SET BACKGROUND COLOR cut short by ESC (an `Unknown`
/// without parameters), then SET BACKGROUND INDICES cut short by the end of the stream (an
/// error, dropped). The `Unknown` re-encodes as the last command: without the closing PAGE of
/// [`re_encoded_and_decoded`] it would decode as a truncated SET BACKGROUND COLOR.
#[test]
fn a_command_cut_short_by_esc_round_trips_at_the_end_of_a_stream() {
    let bytes = [0x1b, b'T', b'B', 0x1b, b'M', b'B'];
    let cmds = canonical(
        decode(&bytes)
            .into_iter()
            .filter_map(|r| r.ok())
            .map(|d| d.command)
            .collect(),
    );
    assert!(matches!(&cmds[..], [Command::Unknown { params, .. }] if params.is_empty()));
    assert_eq!(re_encoded_and_decoded(&cmds), cmds);
    // Cut short by the end of the stream, the same bytes are an error, not an `Unknown`.
    let alone = encode(&cmds, EncoderOptions::plain());
    assert!(decode(&alone).iter().any(|r| r.is_err()));
}

fn option_sets() -> [EncoderOptions; 3] {
    let mut always = EncoderOptions::compact();
    always.xy_omission = XyOmission::Always;
    [EncoderOptions::plain(), EncoderOptions::compact(), always]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: super::common::cases(400), ..ProptestConfig::default() })]

    #[test]
    fn decode_of_encode_is_identity(cmds in prop::collection::vec(command(), 0..40)) {
        let strict = canonical(cmds.clone());
        let lenient = lenient_carries(cmds);
        for opts in option_sets() {
            let bytes = encode(&strict, opts);
            prop_assert_eq!(&decoded(&bytes), &strict, "options {:?}", opts);
            let bytes = encode(&lenient, opts);
            prop_assert_eq!(&decoded_in(&bytes, Grammar::Lenient), &lenient, "lenient, options {:?}", opts);
        }
    }

    #[test]
    fn arbitrary_bytes_never_panic_and_offsets_are_sane(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        for grammar in GRAMMARS {
            let mut last_end = 0;
            for r in decode_with(&bytes, grammar) {
                match r {
                    Ok(d) => {
                        prop_assert!(d.offset >= last_end && d.len > 0 && d.offset + d.len <= bytes.len());
                        last_end = d.offset + d.len;
                    }
                    Err(e) => {
                        prop_assert!(e.offset <= bytes.len());
                        // strict errors start after the last command; lenient warnings about a
                        // command's own bytes come right after it
                        prop_assert!(e.command_offset >= last_end || e.is_warning());
                        prop_assert_eq!(e.is_warning(), grammar == Grammar::Lenient);
                        let _ = e.to_string();
                    }
                }
            }
            let _ = tek4115::write_transcript_with(&bytes, tek4115::TranscriptOptions::default(), grammar, Vec::new());
        }
    }

    #[test]
    fn chunking_does_not_change_the_result(
        bytes in prop::collection::vec(prop_oneof![any::<u8>(), 0x1Bu8..=0x1F, 0x20u8..=0x7F], 0..400),
        cuts in prop::collection::vec(1usize..40, 1..30),
    ) {
        for grammar in GRAMMARS {
            let whole = decode_with(&bytes, grammar);
            let mut s = StreamDecoder::with_grammar(grammar);
            let mut got = Vec::new();
            let mut rest = &bytes[..];
            let mut i = 0;
            while !rest.is_empty() {
                let n = cuts[i % cuts.len()].min(rest.len());
                s.push(&rest[..n]);
                rest = &rest[n..];
                got.extend(s.by_ref());
                i += 1;
            }
            s.finish();
            got.extend(s.by_ref());
            prop_assert_eq!(got, whole, "{:?}", grammar);
        }
    }

    #[test]
    fn decoded_foreign_streams_re_encode_to_the_same_commands(
        bytes in prop::collection::vec(prop_oneof![
            4 => 0x20u8..=0x7F,
            1 => Just(0x1Bu8),
            1 => prop::sample::select(vec![0x1Cu8, 0x1D, 0x1F, 0x16, 0x0D, 0x0A, 0x00]),
            1 => prop::sample::select(vec![b'L', b'M', b'R', b'T']),
        ], 0..300)
    ) {
        // errors skip bytes up to the next ESC/GS/US/FS/RS, which never changes the mode or
        // the xy registers, so the commands that did decode form a stream of their own
        let cmds = canonical(decode(&bytes).into_iter().filter_map(|r| r.ok()).map(|d| d.command).collect());
        prop_assert_eq!(re_encoded_and_decoded(&cmds), cmds);
    }

    #[test]
    fn lenient_foreign_streams_re_encode_to_the_same_commands(
        bytes in prop::collection::vec(prop_oneof![
            4 => 0x20u8..=0x7F,
            1 => Just(0x1Bu8),
            1 => prop::sample::select(vec![0x1Cu8, 0x1D, 0x1E, 0x1F, 0x16, 0x0D, 0x0A, 0x00, 0x07, 0x0B]),
            1 => prop::sample::select(vec![b'L', b'M', b'R', b'T', b'[', b']', b'P', b'`', b'8']),
            1 => 0x80u8..=0xFF,
        ], 0..300)
    ) {
        // a warning splits the stream into runs whose commands were adjacent: each run
        // re-encodes, closed by a PAGE, to its own commands (a run that starts in vector, marker
        // or incremental plot mode is re-opened in it, as the fuzz target does)
        let mut runs: Vec<(StreamMode, Vec<Command>)> = vec![(StreamMode::Alpha, Vec::new())];
        let mut mode = StreamMode::Alpha;
        for r in decode_with(&bytes, Grammar::Lenient) {
            match r {
                Ok(d) => {
                    mode = mode.after(&d.command);
                    runs.last_mut().unwrap().1.push(d.command);
                }
                Err(_) => runs.push((mode, Vec::new())),
            }
        }
        for (start, cmds) in runs {
            let reopen = match start {
                StreamMode::Alpha => None,
                StreamMode::Vector => Some(Command::EnterVectorMode),
                StreamMode::Marker => Some(Command::EnterMarkerMode),
                StreamMode::Incremental => Some(Command::EnterIncrementalPlotMode),
            };
            let mut all: Vec<Command> = reopen.iter().cloned().chain(cmds.iter().cloned()).collect();
            all.push(Command::Page);
            let back: Vec<Command> = decode_with(&encode(&all, EncoderOptions::plain()), Grammar::Lenient)
                .into_iter()
                .filter_map(|r| r.ok())
                .map(|d| d.command)
                .collect();
            prop_assert_eq!(canonical(back), canonical(all));
        }
    }

    #[test]
    fn xy_omission_round_trips(points in prop::collection::vec(xy(), 1..60)) {
        let mut prev: Option<XyRegisters> = None;
        let mut dec = XyRegisters::default();
        let mut bytes = Vec::new();
        for &p in &points {
            prev = Some(params::encode_xy(p, prev.as_ref(), &mut bytes).unwrap());
        }
        let mut rest = &bytes[..];
        for &p in &points {
            let (r, b) = params::parse_xy_bytes(rest).unwrap();
            prop_assert_eq!(dec.apply(b), p);
            rest = r;
        }
        prop_assert!(rest.is_empty());
    }
}

/// One call on the encoder's high-level API.
#[derive(Debug, Clone)]
enum Op {
    MoveTo(Xy),
    DrawTo(Xy),
    LineIndex(i16),
    Text(Vec<u8>),
}

/// What a sequence draws: segments with the line index in force, and texts with their origin.
#[derive(Debug, Clone, PartialEq)]
enum Drawn {
    Segment(Xy, Xy, i16),
    Text(Xy, Vec<u8>),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        2 => xy().prop_map(Op::MoveTo),
        6 => xy().prop_map(Op::DrawTo),
        1 => (0i16..8).prop_map(Op::LineIndex),
        1 => prop::collection::vec(0x20u8..=0x7E, 1..5).prop_map(Op::Text),
    ]
}

fn intended(start: Xy, ops: &[Op]) -> Vec<Drawn> {
    let (mut pos, mut index, mut out) = (start, 0, Vec::new());
    for o in ops {
        match o {
            Op::MoveTo(p) => pos = *p,
            Op::DrawTo(p) => {
                out.push(Drawn::Segment(pos, *p, index));
                pos = *p;
            }
            Op::LineIndex(i) => index = *i,
            Op::Text(t) => out.push(Drawn::Text(pos, t.clone())),
        }
    }
    out
}

fn replayed(cmds: &[Command]) -> Vec<Drawn> {
    let (mut pos, mut index, mut out) = (Xy::default(), 0, Vec::new());
    for c in lower_vectors(cmds) {
        match c {
            Command::Move(p) => pos = p,
            Command::Draw(p) => {
                out.push(Drawn::Segment(pos, p, index));
                pos = p;
            }
            Command::SetLineIndex(i) => index = i,
            Command::GraphicText(t) => out.push(Drawn::Text(pos, t)),
            _ => {}
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: super::common::cases(300), ..ProptestConfig::default() })]

    /// The high-level calls (lazy moves, merged GS runs, runs closed before other commands)
    /// draw exactly what the calls describe, in plain and compact mode alike.
    #[test]
    fn high_level_calls_draw_what_they_say(start in xy(), ops in prop::collection::vec(op(), 0..60)) {
        // text moves the terminal's position: follow every text by an explicit move
        let mut seq = vec![Op::MoveTo(start)];
        for o in ops {
            let after_text = matches!(o, Op::Text(_));
            seq.push(o);
            if after_text {
                seq.push(Op::MoveTo(start));
            }
        }
        let want = intended(start, &seq);
        for opts in option_sets() {
            let mut e = Encoder::new(Vec::new(), opts);
            for o in &seq {
                match o {
                    Op::MoveTo(p) => e.move_to(*p).unwrap(),
                    Op::DrawTo(p) => e.draw_to(*p).unwrap(),
                    Op::LineIndex(i) => e.command(&Command::SetLineIndex(*i)).unwrap(),
                    Op::Text(t) => e.command(&Command::GraphicText(t.clone())).unwrap(),
                }
            }
            let bytes = e.finish().unwrap();
            prop_assert_eq!(&replayed(&decoded(&bytes)), &want, "{:?}", opts);
        }
    }
}

#[test]
fn every_integer_round_trips_in_both_forms() {
    for v in -32767i16..=32767 {
        for padded in [false, true] {
            let mut b = Vec::new();
            if padded {
                params::encode_int_padded(v, &mut b).unwrap();
            } else {
                params::encode_int(v, &mut b).unwrap();
                assert_eq!(b.len(), params::int_len(v));
            }
            b.push(b'!');
            let (rest, back) = params::parse_int(&b).unwrap();
            assert_eq!((back, rest), (v, &b"!"[..]));
        }
    }
}

#[test]
fn compact_high_level_vectors_decode_to_the_drawn_polylines() {
    let lines: Vec<Vec<Xy>> = (0..50u16)
        .map(|i| {
            (0..5u16)
                .map(|k| Xy::new(i * 80 + k * 3, (i * 37 + k * k * 11) % 3000))
                .collect()
        })
        .collect();
    for opts in option_sets() {
        let mut e = Encoder::new(Vec::new(), opts);
        for l in &lines {
            e.polyline(l).unwrap();
        }
        let bytes = e.finish().unwrap();
        // replay: MOVE/DRAW or GS runs (first address dark)
        let mut got: Vec<Vec<Xy>> = Vec::new();
        let mut first = false;
        for c in decoded(&bytes) {
            match c {
                Command::Move(p) => got.push(vec![p]),
                Command::Draw(p) => got.last_mut().unwrap().push(p),
                Command::EnterVectorMode => first = true,
                Command::VectorAddress(p) if first => {
                    got.push(vec![p]);
                    first = false;
                }
                Command::VectorAddress(p) => got.last_mut().unwrap().push(p),
                _ => {}
            }
        }
        assert_eq!(got, lines, "{opts:?}");
    }
}
