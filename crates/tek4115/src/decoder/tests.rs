//! Unit tests of the decoder: the spec's examples, quirks of real drivers, errors and offsets,
//! and the streaming decoder's cost.

use super::*;
use crate::command::{ColorMapEntry, Real, Xy};

fn cmds(bytes: &[u8]) -> Vec<Command> {
    decode(bytes)
        .into_iter()
        .map(|r| r.unwrap_or_else(|e| panic!("{e}")).command)
        .collect()
}

#[test]
fn decodes_the_spec_examples() {
    assert_eq!(
        cmds(b"\x1b%!0\x1bTM111\x1bLV0\x1b\x0c"),
        [
            Command::SelectCode(0),
            Command::SetColorMode {
                coordinates: 1,
                overlay: 1,
                grey: 1
            },
            Command::SetDialogAreaVisibility(0),
            Command::Page
        ]
    );
    assert_eq!(
        cmds(&[
            0x1B, 0x54, 0x47, 0x31, 0x34, 0x33, 0x46, 0x34, 0x43, 0x32, 0x30
        ]),
        [Command::SetSurfaceColorMap {
            surface: 1,
            entries: vec![ColorMapEntry {
                index: 3,
                c1: 100,
                c2: 50,
                c3: 0
            }]
        }]
    );
    assert_eq!(
        cmds(&[
            0x1B, 0x52, 0x4C, 0x33, 0x5F, 0x70, 0x39, 0x5F, 0x70, 0x39, 0x4B, 0x60, 0x39
        ]),
        [Command::RunlengthWrite(vec![32521, 32521, 11785])]
    );
    assert_eq!(
        cmds(&[0x1B, 0x52, 0x50, 0x33, 0x32, 0x24, 0x43]),
        [Command::RasterWrite {
            pixel_count: 3,
            packed: vec![0x24, 0x43]
        }]
    );
    // ZB's padded ints in RASTER WRITE and BEGIN PIXEL OPERATIONS
    assert_eq!(
        cmds(&[0x1B, 0x52, 0x50, 0x40, 0x33, 0x40, 0x32, 0x24, 0x43]),
        [Command::RasterWrite {
            pixel_count: 3,
            packed: vec![0x24, 0x43]
        }]
    );
    assert_eq!(
        cmds(&[0x1B, 0x52, 0x55, 0x40, 0x30, 0x40, 0x3B, 0x40, 0x34]),
        [Command::BeginPixelOperations {
            surface: 0,
            alu_mode: 11,
            bits_per_pixel: 4
        }]
    );
    assert_eq!(
        cmds(b"\x1bMRE:0"),
        [Command::SetGraphtextRotation(Real {
            mantissa: 90,
            exponent: 0
        })]
    );
}

#[test]
fn vector_runs_and_omission_across_commands() {
    // GP relies on remembered bytes across ESC commands: ESC L G then just Lo-X
    let b = b"\x1bLF\x20\x60\x60\x20\x40\x1bLG\x41\x1dl\x21\x41\x41\x1f";
    assert_eq!(
        cmds(b),
        [
            Command::Move(Xy::new(0, 0)),
            Command::Draw(Xy::new(4, 0)),
            Command::EnterVectorMode,
            Command::VectorAddress(Xy::new(132, 48)),
            Command::VectorAddress(Xy::new(132, 48)),
            Command::EnterAlphaMode
        ]
    );
}

/// Found by `cargo fuzz` (fuzz/, 2026-12-12): a known command cut short by ESC is a lossless
/// `Unknown`, but the same bytes at the end of input are a truncation error. Re-encoding
/// keeps the meaning only while the `Unknown` is still followed by an ESC command.
#[test]
fn cut_short_by_esc_is_unknown_but_cut_short_by_end_is_an_error() {
    let d = decode(b"\x1bLL\x1bRL");
    assert_eq!(
        d[0].as_ref().map(|x| x.command.clone()),
        Ok(Command::Unknown {
            opcode: b"LL".to_vec(),
            params: Vec::new()
        })
    );
    let e = d[1]
        .as_ref()
        .expect_err("RUNLENGTH WRITE is cut off by the end of input");
    assert_eq!((e.offset, e.command_offset), (6, 3));
    let alone = decode(b"\x1bLL");
    assert!(alone[0].as_ref().is_err_and(|e| e.offset == 3));
    let before_page = decode(b"\x1bLL\x1b\x0c");
    assert!(before_page.iter().all(|r| r.is_ok()));
    assert_eq!(before_page.len(), 2);
}

#[test]
fn gnuplot_quirks() {
    // ESC % % ! 0, then MC with only two integers cut short by ESC
    let d = decode(b"\x1b%%!0\x1bMCB7C;\x1bLV0");
    let c: Vec<_> = d.iter().map(|r| r.as_ref().unwrap()).collect();
    assert_eq!(c[0].command, Command::SelectCode(0));
    assert_eq!((c[0].offset, c[0].len), (0, 5));
    assert_eq!(
        c[1].command,
        Command::Unknown {
            opcode: b"MC".to_vec(),
            params: b"B7C;".to_vec()
        }
    );
    assert_eq!((c[1].offset, c[1].len), (5, 7));
    assert_eq!(c[2].command, Command::SetDialogAreaVisibility(0));
}

#[test]
fn filler_everywhere() {
    assert_eq!(
        cmds(b"\x16\x00\x1bML\x16\r\nA\x000\x16\x1d \x16`\r`\n @\x1f"),
        [
            Command::SetLineIndex(16),
            Command::EnterVectorMode,
            Command::VectorAddress(Xy::new(0, 0)),
            Command::EnterAlphaMode
        ]
    );
    // in alpha mode CR/LF are text
    assert_eq!(cmds(b"ab\r\n"), [Command::AlphaText(b"ab\r\n".to_vec())]);
}

#[test]
fn errors_name_offsets_and_resync() {
    let d = decode(b"\x1bML\x05junk\x1bLV1");
    let e = d[0].as_ref().unwrap_err();
    assert_eq!(e.offset, 3);
    assert_eq!(e.found, Found::Byte(5));
    assert_eq!(e.command, Some("SET LINE INDEX"));
    assert!(
        e.to_string()
            .starts_with("byte offset 3: expected an integer byte"),
        "{e}"
    );
    assert!(
        e.to_string().ends_with("in SET LINE INDEX, found 0x05 ENQ"),
        "{e}"
    );
    assert_eq!(
        d[1].as_ref().unwrap().command,
        Command::SetDialogAreaVisibility(1)
    );
    assert_eq!(d.len(), 2);
    // truncated at the end
    let d = decode(b"\x1bRW\x20\x60");
    let e = d[0].as_ref().unwrap_err();
    assert_eq!((e.offset, &e.found), (5, &Found::EndOfInput));
    // xy grammar error in vector mode, resync at US
    let d = decode(b"\x1d  @\x1f");
    assert_eq!(d[0].as_ref().unwrap().command, Command::EnterVectorMode);
    assert_eq!(d[1].as_ref().unwrap_err().offset, 2);
    assert_eq!(d[2].as_ref().unwrap().command, Command::EnterAlphaMode);
    // integer overflow and negative counts
    assert!(decode(b"\x1bML\x60@0").iter().any(|r| r.is_err()));
    assert!(decode(b"\x1bRL!").iter().any(|r| r.is_err()));
    // colour map not in quadruples
    let d = decode(b"\x1bTG1300\x30\x1bLE");
    assert!(d[0].is_err());
    assert_eq!(d[1].as_ref().unwrap().command, Command::EndPanel);
}

#[test]
fn unknown_sequences_pass_through() {
    assert_eq!(
        cmds(b"\x1bQZab c\x1d"),
        [
            Command::Unknown {
                opcode: b"QZ".to_vec(),
                params: b"ab c".to_vec()
            },
            Command::EnterVectorMode
        ]
    );
    assert_eq!(
        cmds(b"\x1b\x1b\x1bLE"),
        [
            Command::Unknown {
                opcode: vec![],
                params: vec![]
            },
            Command::Unknown {
                opcode: vec![],
                params: vec![]
            },
            Command::EndPanel
        ]
    );
    // a lone ESC at the very end is an Unknown without opcode
    assert_eq!(
        cmds(b"\x1b"),
        [Command::Unknown {
            opcode: vec![],
            params: vec![]
        }]
    );
    assert_eq!(
        cmds(b"\x1b\x06xy"),
        [Command::Unknown {
            opcode: vec![6],
            params: b"xy".to_vec()
        }]
    );
    // ESC ENQ is the 4014's status enquiry: two bytes, then the text goes on
    assert_eq!(
        cmds(b"\x1b\x05xy"),
        [Command::StatusEnquiry, Command::AlphaText(b"xy".to_vec())]
    );
    assert_eq!(
        cmds(b"\x1bL"),
        [Command::Unknown {
            opcode: b"L".to_vec(),
            params: vec![]
        }]
    );
}

/// Push `bytes` one at a time; the commands and the bytes the parser was handed in all.
fn byte_by_byte(bytes: &[u8]) -> (Vec<Result<Decoded, DecodeError>>, u64) {
    let mut s = StreamDecoder::new();
    let mut got = Vec::new();
    for b in bytes.chunks(1) {
        s.push(b);
        got.extend(s.by_ref());
    }
    s.finish();
    got.extend(s.by_ref());
    (got, s.parsed_bytes)
}

/// Issue 8: a pending command was parsed again from its first byte after every push, so a
/// long one pushed byte by byte cost O(n²) (here ~ 10⁹ bytes parsed). Now each kind of long
/// command is parsed a few times: the work is a small multiple of its length.
#[test]
fn long_pending_commands_are_parsed_a_bounded_number_of_times() {
    /// Parses per command allowed: the first bytes (opcode, count) arrive one by one and
    /// each is tried, then the array or text is tried again only when it can be complete.
    const PARSES_PER_BYTE: u64 = 4;
    let n = 30_000;
    let mut int_array = b"\x1bRL".to_vec(); // RUNLENGTH WRITE: one integer array
    crate::params::encode_int(n as i16, &mut int_array).unwrap();
    for k in 0..n {
        // values of one, two and three bytes, negative ones and filler between them
        crate::params::encode_int(((k * 37) % 20000) as i16 - 10000, &mut int_array).unwrap();
        if k % 1000 == 0 {
            int_array.extend_from_slice(b"\r\n");
        }
    }
    let mut text_array = b"\x1bLT".to_vec(); // GRAPHIC TEXT: one character array
    crate::params::encode_int(n as i16, &mut text_array).unwrap();
    text_array.extend((0..n).map(|k| b'A' + (k % 26) as u8));
    let alpha_text: Vec<u8> = (0..n).map(|k| b'a' + (k % 26) as u8).collect();
    let mut unknown = b"\x1bZZ".to_vec();
    unknown.extend((0..n).map(|k| 0x20 + (k % 90) as u8));
    // SET LINE INDEX whose integer is preceded by n filler bytes (skipped inside parameters)
    let mut padded = b"\x1bML".to_vec();
    padded.extend((0..n).map(|k| if k % 2 == 0 { b'\r' } else { b'\n' }));
    padded.push(0x31);
    for (name, bytes) in [
        ("integer array", int_array),
        ("character array", text_array),
        ("alpha text", alpha_text),
        ("unknown command", unknown),
        ("integer after filler", padded),
    ] {
        let (got, parsed) = byte_by_byte(&bytes);
        assert_eq!(got, decode(&bytes), "{name}");
        assert_eq!(got.len(), 1, "{name}: {got:?}");
        assert!(got[0].is_ok(), "{name}: {got:?}");
        let len = bytes.len() as u64;
        assert!(
            parsed <= PARSES_PER_BYTE * len,
            "{name}: {parsed} bytes parsed for a {len}-byte command"
        );
    }
    // Followed by more commands, and cut short by ESC: the same as decoding all at once.
    let mut mixed = b"\x1bRL".to_vec();
    crate::params::encode_int(500, &mut mixed).unwrap();
    for k in 0..400 {
        crate::params::encode_int(k * 5 - 999, &mut mixed).unwrap();
    }
    mixed.extend_from_slice(b"\x1bLF\x20\x60\x60\x20\x40\x1bLT");
    crate::params::encode_int(10, &mut mixed).unwrap();
    mixed.extend_from_slice(b"abc\x1fhello");
    let (got, _) = byte_by_byte(&mixed);
    assert_eq!(got, decode(&mixed));
}

/// An integer that overflows while the array waits is reported where it happens, not when
/// the missing integers have arrived.
#[test]
fn an_error_inside_a_pending_array_is_reported_at_once() {
    let mut bytes = b"\x1bRL".to_vec();
    crate::params::encode_int(100, &mut bytes).unwrap();
    crate::params::encode_int(5, &mut bytes).unwrap();
    let mut s = StreamDecoder::new();
    s.push(&bytes);
    assert!(s.next_item().is_none());
    s.push(b"\x7f\x7f"); // Hi-I bits 4095 > 2047: overflow at the second byte
    let e = s.next_item().expect("an error").unwrap_err();
    assert_eq!(e.command, Some("RUNLENGTH WRITE"));
    assert_eq!(s.next_item(), None);
}

#[test]
fn streaming_matches_whole_buffer() {
    let b = b"\x1b%%!0hello\x1bMCB7C;\x1bLF\x20\x60\x60\x20\x40\x1d\x41\x61\x41\x1fxyz\x1bRP68ABCDEFGH\x1bQQ12";
    assert_chunking_does_not_matter(b, Grammar::Strict);
}

/// Every chunking of `b` through a [`StreamDecoder`] gives what the whole buffer gives.
fn assert_chunking_does_not_matter(b: &[u8], grammar: Grammar) {
    let whole = decode_with(b, grammar);
    for chunk in 1..b.len() {
        let mut s = StreamDecoder::with_grammar(grammar);
        let mut got = Vec::new();
        for c in b.chunks(chunk) {
            s.push(c);
            got.extend(s.by_ref());
        }
        s.finish();
        got.extend(s.by_ref());
        assert_eq!(got, whole, "chunk {chunk}");
    }
}

fn lenient(bytes: &[u8]) -> Decoding {
    decode_lenient(bytes)
}

fn commands_of(d: &Decoding) -> Vec<Command> {
    d.commands.iter().map(|d| d.command.clone()).collect()
}

/// The 4014's single-character escapes are complete commands in both grammars: the bytes after
/// them are read on (issue 25: `ESC 8Hello` lost the string, plotutils' `` ESC ` c|7I `` lost its
/// vectors).
#[test]
fn tek4014_escapes_end_after_one_character() {
    assert_eq!(
        cmds(b"\x1b8Hello\x1b;x"),
        [
            Command::Select4014CharacterSize(0),
            Command::AlphaText(b"Hello".to_vec()),
            Command::Select4014CharacterSize(3),
            Command::AlphaText(b"x".to_vec()),
        ]
    );
    // plotutils: GS, an address, ESC ` (solid), the next address of the run, ESC a (dotted),
    // an address omitting everything but Lo-Y and Lo-X
    assert_eq!(
        cmds(b"\x1d$`|(V\x1b`c|7I\x1bakV\x1f"),
        [
            Command::EnterVectorMode,
            Command::VectorAddress(Xy::new(1112, 624)),
            Command::Select4014LineStyle(0),
            Command::VectorAddress(Xy::new(2983, 624)),
            Command::Select4014LineStyle(1),
            Command::VectorAddress(Xy::new(3035, 556)),
            Command::EnterAlphaMode,
        ]
    );
    // the defocused and write-through codes, hard copy, GIN, status enquiry
    assert_eq!(
        cmds(b"\x1bh\x1bw\x1b\x17\x1b\x1a\x1b\x05"),
        [
            Command::Select4014LineStyle(8),
            Command::Select4014LineStyle(23),
            Command::HardCopy,
            Command::EnterGinMode,
            Command::StatusEnquiry,
        ]
    );
}

#[test]
fn rs_is_incremental_plot_mode_in_both_grammars() {
    let b = b"\x1e PAAE\r\nJ\x1bMT1 \x1f";
    let want = [
        Command::EnterIncrementalPlotMode,
        Command::IncrementalPlot(b' '),
        Command::IncrementalPlot(b'P'),
        Command::IncrementalPlot(b'A'),
        Command::IncrementalPlot(b'A'),
        Command::IncrementalPlot(b'E'),
        Command::IncrementalPlot(b'J'),
        Command::SetTextIndex(1),
        Command::IncrementalPlot(b' '),
        Command::EnterAlphaMode,
    ];
    assert_eq!(cmds(b), want);
    assert_eq!(commands_of(&lenient(b)), want);
    // a byte that is no pen or step: an error (strict), ignored with a warning (lenient)
    let d = decode(b"\x1eAXA");
    assert_eq!(d[2].as_ref().unwrap_err().offset, 2);
    let l = lenient(b"\x1eAXA");
    assert_eq!(commands_of(&l).len(), 3);
    assert_eq!(l.warnings.len(), 1);
    assert_eq!(l.warnings[0].offset, 2);
    // RS ends an unknown command's parameters like GS does
    assert_eq!(
        cmds(b"\x1bQZab\x1eA"),
        [
            Command::Unknown {
                opcode: b"QZ".to_vec(),
                params: b"ab".to_vec()
            },
            Command::EnterIncrementalPlotMode,
            Command::IncrementalPlot(b'A'),
        ]
    );
}

/// Issue 25: the lenient grammar reads what the strict one refuses, and says so with offsets.
#[test]
fn lenient_masks_reads_by_tag_and_ignores_strays() {
    // 8-bit bytes: an error (strict); masked, with a warning at the byte (lenient)
    let b = b"\x1bML\xb5ab\xe3";
    assert!(decode(b)[0].as_ref().is_err_and(|e| e.offset == 3));
    let l = lenient(b);
    assert_eq!(
        commands_of(&l),
        [
            Command::SetLineIndex(5),
            Command::AlphaText(b"abc".to_vec())
        ]
    );
    let offsets: Vec<usize> = l.warnings.iter().map(|w| w.offset).collect();
    assert_eq!(offsets, [3, 6]);
    assert!(l.warnings.iter().all(|w| w.severity == Severity::Warning));
    assert!(
        l.warnings[0]
            .to_string()
            .ends_with("found 0xB5; read as 0x35 '5' (a 7-bit line drops bit 8)"),
        "{}",
        l.warnings[0]
    );
    // address bytes out of order: two Hi-Y, then Lo-X
    let b = b"\x1d\x21\x22\x40";
    assert!(decode(b)[1].is_err());
    let l = lenient(b);
    assert_eq!(
        commands_of(&l),
        [
            Command::EnterVectorMode,
            Command::VectorAddress(Xy::new(0, 256))
        ]
    );
    assert_eq!(l.warnings.len(), 1);
    assert_eq!(l.warnings[0].offset, 1);
    // a stray control byte inside a parameter and between addresses
    let b = b"\x1bML\x071\x1d \x07`\x0b`\x05 @\x1f";
    assert!(decode(b).iter().any(|r| r.is_err()));
    let l = lenient(b);
    assert_eq!(
        commands_of(&l),
        [
            Command::SetLineIndex(1),
            Command::EnterVectorMode,
            Command::VectorAddress(Xy::new(0, 0)),
            Command::EnterAlphaMode
        ]
    );
    let offsets: Vec<usize> = l.warnings.iter().map(|w| w.offset).collect();
    assert_eq!(offsets, [3, 7]);
    assert!(
        l.warnings[1].to_string().contains("with 2 more such bytes"),
        "{}",
        l.warnings[1]
    );
    // control bytes in alpha mode: one warning for the run
    let l = lenient(b"a\x0b\x0e\x0fb");
    assert_eq!(
        commands_of(&l),
        [
            Command::AlphaText(b"a".to_vec()),
            Command::AlphaText(b"b".to_vec())
        ]
    );
    assert_eq!(l.warnings.len(), 1);
    assert!(
        l.warnings[0]
            .to_string()
            .contains("ignored with the 2 bytes after it")
    );
    // what still fits nowhere is skipped, as in the strict grammar, but as a warning
    let l = lenient(b"\x1bML\x60@0\x1bLV1");
    assert_eq!(commands_of(&l), [Command::SetDialogAreaVisibility(1)]);
    assert!(
        l.warnings[0]
            .to_string()
            .ends_with("skipped to the next ESC, GS, US, FS or RS")
    );
}

/// Issue 25: ANSI/VT sequences are consumed whole (lenient) and never eat the Tek bytes after
/// them; the strict grammar keeps reading them as unknown ESC sequences.
#[test]
fn ansi_sequences_are_consumed_whole() {
    let b = b"\x1b[?38h\x1b\x0c\x1b[1;31mshallow\x1b]0;title\x07x\x1bP;1;;q#1!5~-\x1b\\\x1d";
    assert_eq!(
        commands_of(&lenient(b)),
        [
            Command::AnsiSequence(b"[?38h".to_vec()),
            Command::Page,
            Command::AnsiSequence(b"[1;31m".to_vec()),
            Command::AlphaText(b"shallow".to_vec()),
            Command::AnsiSequence(b"]0;title\x07".to_vec()),
            Command::AlphaText(b"x".to_vec()),
            Command::AnsiSequence(b"P;1;;q#1!5~-\x1b\\".to_vec()),
            Command::EnterVectorMode,
        ]
    );
    assert!(lenient(b).warnings.is_empty());
    assert_eq!(
        cmds(b"\x1b[1;31mshallow"),
        [Command::Unknown {
            opcode: b"[1".to_vec(),
            params: b";31mshallow".to_vec()
        }]
    );
    // a CSI cut short by a control byte ends before it, with a warning; ESC P + uppercase is a
    // 4100 opcode, not a DCS
    let l = lenient(b"\x1b[12\r\x1bPQ1");
    assert_eq!(commands_of(&l)[0], Command::AnsiSequence(b"[12".to_vec()));
    assert_eq!(l.warnings[0].offset, 4);
    assert!(matches!(
        &commands_of(&l)[2],
        Command::Unknown { opcode, .. } if opcode == b"PQ"
    ));
}

/// The lenient front ends agree for every chunking, warnings included.
#[test]
fn lenient_streaming_matches_whole_buffer() {
    let b = b"\x1b[?38h\xe1\x1bML\x07\xb1\x1d\x21\x22\x40\x1e PA\x1b8Hi\x1bP;q~\x1b\\z\x1f\x0bq";
    assert!(decode_with(b, Grammar::Lenient).iter().any(|r| r.is_err()));
    assert_chunking_does_not_matter(b, Grammar::Lenient);
}
