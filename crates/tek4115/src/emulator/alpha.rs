//! Alpha-mode text drawn on the graphics (the dialog area disabled, or a 4010/4014 program):
//! the 4014 character grid at the current graphics position, in the character size of the last
//! `ESC 8` … `ESC ;` (large at power-up).

use super::{Emulator, text};
use crate::Xy;

impl Emulator {
    /// Alpha-mode text on the graphics: drawn at the current position in the 4014 alpha font of
    /// the current character size ([`text::alpha_style`]) in the text index. A character that
    /// would pass the window's right edge starts a new line, as on the 4014; CR returns to the
    /// window's left edge, LF moves down one line, BS and HT move one character back and
    /// forward, BEL does nothing.
    pub(super) fn alpha_text_on_graphics(&mut self, bytes: &[u8]) {
        let style = text::alpha_style(self.char_size);
        let line = text::alpha_line_spacing(self.char_size);
        let advance = style.width + style.spacing;
        let left = f64::from(self.window.lower_left.x);
        let right = f64::from(self.window.upper_right.x) + 1.0;
        let mapping = self.mapping();
        let mut pos = (f64::from(self.position.x), f64::from(self.position.y));
        let mut run_start = 0;
        let flush = |emu: &mut Self, pos: &mut (f64, f64), run: &[u8]| {
            if !run.is_empty() {
                *pos = text::draw_text(
                    &mut emu.fb,
                    |x, y| mapping.to_pixel(x, y),
                    *pos,
                    &style,
                    emu.text_index,
                    run,
                );
            }
        };
        for (i, &b) in bytes.iter().enumerate() {
            if (0x20..=0x7E).contains(&b) {
                let start = pos.0 + (i - run_start) as f64 * advance;
                if start + advance > right && start > left {
                    flush(self, &mut pos, &bytes[run_start..i]);
                    run_start = i;
                    pos = (left, pos.1 - line);
                }
                continue;
            }
            flush(self, &mut pos, &bytes[run_start..i]);
            run_start = i + 1;
            match b {
                b'\r' => pos.0 = left,
                b'\n' => pos.1 -= line,
                0x08 => pos.0 -= advance,
                b'\t' => pos.0 += advance,
                _ => {}
            }
        }
        flush(self, &mut pos, &bytes[run_start..]);
        let clamp = |v: f64| v.round().clamp(0.0, f64::from(Xy::MAX)) as u16;
        self.move_to(Xy::new(clamp(pos.0), clamp(pos.1)));
    }
}
