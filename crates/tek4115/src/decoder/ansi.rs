//! ANSI/VT control sequences inside a Tek stream (lenient grammar only). Drivers for xterm-style
//! emulators switch the emulator to Tek mode and back with them (`ESC [ ? 38 h`, `ESC [ ? 38 l`),
//! colour their text (`ESC [ 1 ; 31 m`) or mix in sixel images (`ESC P … q … ESC \`). A 4115B in
//! Tek mode ignores them; the decoder consumes each whole by its ECMA-48 grammar, so it never
//! swallows the Tek bytes after it:
//!
//! * CSI `ESC [`: parameter bytes 0x30..=0x3F and intermediate bytes 0x20..=0x2F, ended by one
//!   final byte 0x40..=0x7E;
//! * OSC `ESC ]`: a string ended by BEL or ST (`ESC \`);
//! * DCS `ESC P` followed by a printable byte that is not an uppercase letter (uppercase is a
//!   4100 opcode, e.g. the port commands): a string ended by ST.
//!
//! A sequence interrupted by a byte its grammar does not allow (for CSI any control byte; for
//! OSC and DCS an ESC that does not start ST) ends before that byte, which is then decoded
//! normally; so does one cut off by the end of the input.

use super::wait::Wait;
use crate::params::ESC;

/// BEL, one terminator of OSC.
const BEL: u8 = 0x07;

/// The longest CSI the decoder waits for before giving up on finding its final byte.
const CSI_MAX_LEN: usize = 256;

/// How an ANSI sequence at the start of the input ends.
pub(super) enum AnsiEnd {
    /// The sequence is complete after this many bytes (ESC included).
    Complete(usize),
    /// The sequence was cut short after this many bytes.
    CutShort(usize),
    /// More input is needed.
    NeedMore(Wait),
}

/// Whether `input` (starting with ESC) starts an ANSI sequence; `None` when one more byte is
/// needed to tell.
pub(super) fn introduces(input: &[u8], eof: bool) -> Option<bool> {
    match input.get(1) {
        Some(b'[' | b']') => Some(true),
        Some(b'P') => match input.get(2) {
            Some(c) => Some((0x20..=0x7E).contains(c) && !c.is_ascii_uppercase()),
            None if eof => Some(false),
            None => None,
        },
        _ => Some(false),
    }
}

/// The length of the ANSI sequence at the start of `input` (which [`introduces`] one).
pub(super) fn sequence_len(input: &[u8], eof: bool) -> AnsiEnd {
    match input[1] {
        b'[' => csi_len(input, eof),
        b']' => string_len(input, eof, true),
        _ => string_len(input, eof, false),
    }
}

fn csi_len(input: &[u8], eof: bool) -> AnsiEnd {
    for (i, &b) in input.iter().enumerate().skip(2) {
        match b {
            0x20..=0x3F if i < CSI_MAX_LEN => {}
            0x40..=0x7E => return AnsiEnd::Complete(i + 1),
            _ => return AnsiEnd::CutShort(i),
        }
    }
    if eof {
        AnsiEnd::CutShort(input.len())
    } else {
        AnsiEnd::NeedMore(Wait::Until(|c| !(0x20..=0x3F).contains(&c)))
    }
}

/// OSC (`bel_ends` = true) and DCS: up to BEL (OSC only) or ST.
fn string_len(input: &[u8], eof: bool, bel_ends: bool) -> AnsiEnd {
    for (i, &b) in input.iter().enumerate().skip(2) {
        if b == BEL && bel_ends {
            return AnsiEnd::Complete(i + 1);
        }
        if b == ESC {
            return match input.get(i + 1) {
                Some(b'\\') => AnsiEnd::Complete(i + 2),
                Some(_) => AnsiEnd::CutShort(i),
                None if eof => AnsiEnd::CutShort(i),
                None => AnsiEnd::NeedMore(Wait::Bytes(1)),
            };
        }
    }
    if eof {
        AnsiEnd::CutShort(input.len())
    } else if bel_ends {
        AnsiEnd::NeedMore(Wait::Until(|c| c == BEL || c == ESC))
    } else {
        AnsiEnd::NeedMore(Wait::Until(|c| c == ESC))
    }
}
