//! Fill patterns: BEGIN FILL PATTERN defines pattern `n` of `width × height` pixels, whose
//! colour indices the following RASTER WRITE or RUNLENGTH WRITE data supply, END FILL PATTERN
//! stores it, and SET FILL PATTERN `n` fills later panels with it.
//!
//! ## Conventions (the one place they are decided; see `docs/emulator.md` and `docs/protocol.md`)
//! No public driver defines 4100 fill patterns, so the opcodes (`ESC M D`, `ESC M E`) and this
//! model are our reading [INF]:
//! - the pattern's pixels arrive in the beam order of pixel operations (`pixel::BEAM_ORDER`):
//!   the top row first, each row left to right; values beyond `width × height` are dropped and
//!   reported, missing ones stay 0;
//! - the pattern is tiled over the screen from its top-left pixel: screen pixel `(x, y)` (lower
//!   left origin) takes cell `(x mod width, (1023 − y) mod height)`;
//! - every cell is painted, index 0 included (it is the background colour, not transparency).

use super::Emulator;
use super::execute::Done;
use super::framebuffer::HEIGHT;
use crate::Command;

/// The largest pattern side accepted (pixels).
pub const MAX_SIDE: i16 = 256;

/// A stored fill pattern.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FillPattern {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Colour indices, row 0 = top, `width` per row.
    pub cells: Vec<u8>,
}

impl FillPattern {
    /// An all-0 pattern of `width × height` (each 1..=[`MAX_SIDE`]).
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            cells: vec![0; width * height],
        }
    }

    /// The index the pattern gives screen pixel `(x, y)` (module docs).
    pub fn at(&self, x: i64, y: i64) -> u8 {
        let col = x.rem_euclid(self.width as i64) as usize;
        let row = (HEIGHT - 1 - y).rem_euclid(self.height as i64) as usize;
        self.cells[row * self.width + col]
    }
}

/// A pattern between BEGIN and END FILL PATTERN.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PatternDefinition {
    /// The pattern's number.
    pub number: i16,
    /// Its pixels so far.
    pub pattern: FillPattern,
    /// Cells written.
    pub written: usize,
    /// Values that did not fit.
    pub dropped: usize,
}

impl PatternDefinition {
    /// Start pattern `number`.
    pub fn new(number: i16, width: usize, height: usize) -> Self {
        Self {
            number,
            pattern: FillPattern::new(width, height),
            written: 0,
            dropped: 0,
        }
    }

    /// Append pixel values in beam order.
    pub fn push(&mut self, values: impl IntoIterator<Item = u8>) {
        for v in values {
            match self.pattern.cells.get_mut(self.written) {
                Some(cell) => {
                    *cell = v;
                    self.written += 1;
                }
                None => self.dropped += 1,
            }
        }
    }
}

/// BEGIN and END FILL PATTERN on the emulator.
impl Emulator {
    /// BEGIN and END FILL PATTERN.
    pub(super) fn pattern_command(&mut self, kind: &str, command: &Command) -> Done {
        match command {
            Command::BeginFillPattern {
                pattern,
                width,
                height,
            } => {
                if self.defining_pattern.is_some() {
                    self.not_modelled(kind, "a pattern was still being defined; dropped".into())?;
                }
                let side = 1..=MAX_SIDE;
                if *pattern <= 0 || !side.contains(width) || !side.contains(height) {
                    self.defining_pattern = None;
                    return self.not_modelled(
                        kind,
                        format!(
                            "pattern {pattern} of {width} × {height}: numbers are > 0 and sides \
                             1..={MAX_SIDE}; ignored"
                        ),
                    );
                }
                self.defining_pattern = Some(PatternDefinition::new(
                    *pattern,
                    *width as usize,
                    *height as usize,
                ));
            }
            Command::EndFillPattern => match self.defining_pattern.take() {
                Some(d) => {
                    if d.dropped > 0 || d.written < d.pattern.cells.len() {
                        self.not_modelled(
                            kind,
                            format!(
                                "pattern {}: {} of {} pixels given, {} more dropped; missing \
                                 ones are 0",
                                d.number,
                                d.written,
                                d.pattern.cells.len(),
                                d.dropped
                            ),
                        )?;
                    }
                    self.patterns.insert(d.number, d.pattern);
                }
                None => {
                    self.not_modelled(kind, "END FILL PATTERN without BEGIN FILL PATTERN".into())?
                }
            },
            _ => {}
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_tile_from_the_top_left() {
        let mut d = PatternDefinition::new(3, 2, 2);
        d.push([1, 2, 3, 4, 5]);
        assert_eq!((d.written, d.dropped), (4, 1));
        let p = d.pattern;
        // the top screen row (y = 1023) is pattern row 0: 1 2 1 2 …
        assert_eq!([p.at(0, 1023), p.at(1, 1023), p.at(2, 1023)], [1, 2, 1]);
        // the next row down is pattern row 1: 3 4 …, then row 0 again
        assert_eq!([p.at(0, 1022), p.at(1, 1022), p.at(0, 1021)], [3, 4, 1]);
        // y = 0 is row 1023 from the top: odd, pattern row 1
        assert_eq!(p.at(0, 0), 3);
    }
}
