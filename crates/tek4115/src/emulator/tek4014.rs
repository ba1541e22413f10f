//! The Tektronix 4010/4014 commands a 4115B keeps for old programs: incremental plot mode (RS),
//! the beam and vector escapes (`` ESC ` `` … `ESC w`) and the character sizes (`ESC 8` …
//! `ESC ;`).
//!
//! ## Conventions (the one place they are decided; see `docs/emulator.md`)
//! - **Incremental plot** [C2: xterm `Tekproc.c`, plotutils `t_tek_md.c`, Kermit `TEKEMU.TXT`]:
//!   after RS the pen is up; `SP` lifts it, `P` lowers it; each direction byte moves the beam one
//!   terminal unit (one 4096th of the screen width) and, with the pen down, draws the step in the
//!   line index and style.
//! - **Line styles**: the pattern bits select SET LINE STYLE 0..7 — the 4014's solid, dotted,
//!   dot-dash, short dash and long dash are the 4100's styles 0..4, and the 4014's unused codes
//!   5..7 give the 4100's other three [INF]. A defocused beam (`ESC h` … `ESC o`) draws the same
//!   pixels: a raster screen has no beam focus [INF]. Write-through (`ESC p` … `ESC w`), which
//!   on the storage tube shows a vector without storing it, is drawn like a stored one and
//!   reported as an approximation.
//! - **Character sizes** set the alpha font of text drawn on the graphics
//!   ([`super::text::alpha_style`]).

use super::{Emulator, EmulatorError};
use crate::Xy;

/// The pattern bits of a 4014 beam-and-vector code.
pub const PATTERN_BITS: u8 = 0x07;
/// The defocused-beam bit.
pub const DEFOCUSED: u8 = 0x08;
/// The write-through bit.
pub const WRITE_THROUGH: u8 = 0x10;

/// The one-unit step of an incremental plot direction byte: bit 0 east, 1 west, 2 north,
/// 3 south; `None` for the pen bytes.
pub fn step_of(byte: u8) -> Option<(i32, i32)> {
    if matches!(byte, b' ' | b'P') {
        return None;
    }
    let dx = i32::from(byte & 1 != 0) - i32::from(byte & 2 != 0);
    let dy = i32::from(byte & 4 != 0) - i32::from(byte & 8 != 0);
    Some((dx, dy))
}

impl Emulator {
    /// One incremental plot byte.
    pub(super) fn incremental_byte(&mut self, byte: u8) {
        match step_of(byte) {
            None => self.pen_down = byte == b'P',
            Some((dx, dy)) => {
                let step = |v: u16, d: i32| (i32::from(v) + d).clamp(0, i32::from(Xy::MAX)) as u16;
                let to = Xy::new(step(self.position.x, dx), step(self.position.y, dy));
                if self.pen_down {
                    self.line_to(to);
                } else {
                    self.move_to(to);
                }
            }
        }
    }

    /// `` ESC ` `` … `ESC w`: the line style from the pattern bits (module docs).
    pub(super) fn line_style_4014(&mut self, kind: &str, code: u8) -> Result<(), EmulatorError> {
        self.line_style = usize::from(code & PATTERN_BITS);
        if code & WRITE_THROUGH != 0 {
            self.not_modelled(
                kind,
                "write-through vectors are drawn like stored ones (a raster screen keeps them)"
                    .into(),
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direction_bytes_step_one_unit() {
        let steps: Vec<_> = b"ABDEFHIJ".iter().map(|&b| step_of(b).unwrap()).collect();
        assert_eq!(
            steps,
            [
                (1, 0),
                (-1, 0),
                (0, 1),
                (1, 1),
                (-1, 1),
                (0, -1),
                (1, -1),
                (-1, -1)
            ]
        );
        assert_eq!(step_of(b' '), None);
        assert_eq!(step_of(b'P'), None);
    }
}
