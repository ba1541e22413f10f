//! What a pending command waits for in the streaming decoder: a lower bound on the bytes that
//! can change the outcome of parsing it again (see [`super::StreamDecoder`]).

use crate::params;

/// What an incomplete command needs before parsing it again can give a different result. Every
/// rule is a lower bound: until it is met the parse would run out of input again.
#[derive(Debug, Clone, Copy)]
pub(super) enum Wait {
    /// At least this many more bytes of any kind.
    Bytes(usize),
    /// One byte for which the predicate holds (the end of a text run or of an unknown command).
    Until(fn(u8) -> bool),
    /// This many more integers of an array: Lo-I bytes (0x20..0x3F). `acc` is the Hi-I value of
    /// the integer in progress; a Hi-I byte that makes it overflow, or any byte that is neither
    /// filler nor 0x20..0x7F, ends the wait (the parse fails there).
    Integers {
        /// Integers still missing.
        needed: usize,
        /// Hi-I bits of the integer in progress, as [`params::parse_int`] accumulates them.
        acc: u32,
    },
    /// This many more characters (0x20..0x7F) of a character array; any byte that is neither
    /// filler nor a character ends the wait.
    Characters(usize),
}

impl Wait {
    /// Account for one arriving byte; `true` once the wait is over.
    pub(super) fn arrive(&mut self, b: u8) -> bool {
        match self {
            Self::Bytes(n) => {
                *n = n.saturating_sub(1);
                *n == 0
            }
            Self::Until(end) => end(b),
            Self::Integers { needed, acc } => {
                if params::is_filler(b) {
                    return false;
                }
                match b {
                    0x20..=0x3F => {
                        *acc = 0;
                        *needed = needed.saturating_sub(1);
                        *needed == 0
                    }
                    0x40..=0x7F => {
                        *acc = *acc << 6 | u32::from(b & 0x3F);
                        *acc > 2047
                    }
                    _ => true,
                }
            }
            Self::Characters(n) => {
                if params::is_filler(b) {
                    return false;
                }
                if (0x20..=0x7F).contains(&b) {
                    *n = n.saturating_sub(1);
                    *n == 0
                } else {
                    true
                }
            }
        }
    }
}
