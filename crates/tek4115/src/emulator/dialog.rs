//! The dialog area: the 4115B's scrolling text region that alpha-mode text goes to while it is
//! enabled (ENABLE DIALOG AREA), drawn over the graphics while it is visible (SET DIALOG AREA
//! VISIBILITY). It has its own colour map (SET DIALOG AREA COLOR MAP) and indices (SET DIALOG
//! AREA INDEX), a number of lines (SET DIALOG AREA LINES) and of characters per line (SET DIALOG
//! AREA CHARS), and scrolls like a teletype.
//!
//! ## Conventions (the one place they are decided; see `docs/emulator.md`) — all [INF]
//! - **Power-up**: enabled, visible, 32 lines of 80 characters, character index 1, character
//!   background 0, dialog background 0; its colour map starts as the graphics' power-up entries
//!   0..15.
//! - **Geometry**: the area is anchored at the bottom of the screen, one line per 32 pixels
//!   (32 lines fill the 1024 rows), each character cell `1280 / chars` pixels wide. Glyphs are
//!   the stroke font ([`scene::font`]) in a box 0.625 of the cell wide and 16 pixels tall on a
//!   baseline 8 pixels above the cell's bottom.
//! - **Transparency**: a background index of 0 (for the whole area and for each character cell)
//!   is transparent: the graphics show through, so an empty dialog area changes no pixel.
//! - **Text**: printable characters are written at the cursor on the last line and advance it;
//!   past the last column the text wraps to a new line. CR returns to column 0, LF starts a new
//!   line (the area scrolls up; 64 lines are kept), BS moves back one column, HT to the next
//!   multiple of 8, BEL does nothing. CLEAR DIALOG SCROLL empties the area.

use std::collections::VecDeque;

use scene::Rgb8;

use super::colour::power_up_color_map;
use super::execute::Done;
use super::framebuffer::{HEIGHT, WIDTH};
use super::text::TextStyle;
use super::{Emulator, EmulatorError};
use crate::Command;

/// Lines of the dialog area at power-up, and the most it shows.
pub const MAX_LINES: usize = 32;
/// Characters per line at power-up.
pub const POWER_UP_CHARS: usize = 80;
/// Height of one dialog line in pixels (32 lines fill the screen).
pub const LINE_HEIGHT_PX: i64 = HEIGHT / MAX_LINES as i64;
/// Entries of the dialog area's colour map.
pub const DIALOG_COLORS: usize = 16;
/// Lines of text kept for scrolling back when SET DIALOG AREA LINES grows the area.
const KEPT_LINES: usize = 64;
/// Columns between tab stops.
const TAB: usize = 8;

/// One written character cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Cell {
    byte: u8,
    index: u8,
    background: u8,
}

/// The dialog area's state and text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Dialog {
    /// ENABLE DIALOG AREA: alpha text goes here (else on the graphics).
    pub enabled: bool,
    /// SET DIALOG AREA VISIBILITY: the area is drawn over the graphics.
    pub visible: bool,
    /// Lines shown, 1..=32.
    pub lines: usize,
    /// Characters per line, 1..=160.
    pub chars: usize,
    /// The dialog area's colour map.
    pub colors: [Rgb8; DIALOG_COLORS],
    /// Index of characters written from now on.
    pub character_index: u8,
    /// Index behind characters written from now on (0 transparent).
    pub character_background: u8,
    /// Index of the whole area (0 transparent).
    pub background: u8,
    /// Lines of text, the last one being written.
    rows: VecDeque<Vec<Cell>>,
    /// Cursor column on the last line.
    column: usize,
}

impl Default for Dialog {
    fn default() -> Self {
        Self::new()
    }
}

impl Dialog {
    /// The dialog area at power-up (module docs).
    pub fn new() -> Self {
        let map = power_up_color_map();
        let mut colors = [Rgb8::default(); DIALOG_COLORS];
        colors.copy_from_slice(&map[..DIALOG_COLORS]);
        Self {
            enabled: true,
            visible: true,
            lines: MAX_LINES,
            chars: POWER_UP_CHARS,
            colors,
            character_index: 1,
            character_background: 0,
            background: 0,
            rows: VecDeque::from([Vec::new()]),
            column: 0,
        }
    }

    /// Write alpha text at the cursor (module docs for the control characters).
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            match b {
                0x20..=0x7E => {
                    if self.column >= self.chars {
                        self.new_line();
                        self.column = 0;
                    }
                    self.put(b);
                    self.column += 1;
                }
                b'\r' => self.column = 0,
                b'\n' => self.new_line(),
                0x08 => self.column = self.column.saturating_sub(1),
                b'\t' => self.column = ((self.column / TAB + 1) * TAB).min(self.chars - 1),
                _ => {}
            }
        }
    }

    fn put(&mut self, byte: u8) {
        let cell = Cell {
            byte,
            index: self.character_index,
            background: self.character_background,
        };
        let blank = Cell { byte: b' ', ..cell };
        let column = self.column;
        if let Some(row) = self.rows.back_mut() {
            if row.len() <= column {
                row.resize(column + 1, blank);
            }
            row[column] = cell;
        }
    }

    fn new_line(&mut self) {
        self.rows.push_back(Vec::new());
        if self.rows.len() > KEPT_LINES {
            self.rows.pop_front();
        }
    }

    /// CLEAR DIALOG SCROLL: an empty area, the cursor at the start of its line.
    pub fn clear(&mut self) {
        self.rows = VecDeque::from([Vec::new()]);
        self.column = 0;
    }

    /// The lines shown, top to bottom, as text (trailing blanks kept as written).
    pub fn text_lines(&self) -> Vec<String> {
        let n = self.lines.min(self.rows.len());
        self.rows
            .iter()
            .skip(self.rows.len() - n)
            .map(|r| r.iter().map(|c| char::from(c.byte)).collect())
            .collect()
    }

    /// Whether drawing the area changes any pixel.
    pub fn shows_anything(&self) -> bool {
        self.visible
            && (self.background != 0
                || self
                    .rows
                    .iter()
                    .rev()
                    .take(self.lines)
                    .any(|r| r.iter().any(|c| c.byte != b' ' || c.background != 0)))
    }

    /// The colour of dialog index `i`.
    fn color(&self, i: u8) -> Rgb8 {
        self.colors[usize::from(i) % DIALOG_COLORS]
    }

    /// Draw the area over `img` (a 1280 × 1024 screen, row 0 = top) when it is visible.
    pub fn draw(&self, img: &mut image::RgbImage) {
        if !self.shows_anything() {
            return;
        }
        let mut set = |x: i64, y: i64, c: Rgb8| {
            if (0..WIDTH).contains(&x) && (0..HEIGHT).contains(&y) {
                img.put_pixel(
                    x as u32,
                    (HEIGHT - 1 - y) as u32,
                    image::Rgb([c.r, c.g, c.b]),
                );
            }
        };
        let lines = self.lines.clamp(1, MAX_LINES) as i64;
        let cell_w = WIDTH as f64 / self.chars.max(1) as f64;
        let fill = |set: &mut dyn FnMut(i64, i64, Rgb8), x0: f64, y0: i64, w: f64, h: i64, c| {
            let (xa, xb) = (x0.round() as i64, (x0 + w).round() as i64);
            for y in y0..y0 + h {
                for x in xa..xb {
                    set(x, y, c);
                }
            }
        };
        if self.background != 0 {
            let c = self.color(self.background);
            fill(&mut set, 0.0, 0, WIDTH as f64, lines * LINE_HEIGHT_PX, c);
        }
        let style = TextStyle {
            width: cell_w * 0.625,
            height: 16.0,
            spacing: cell_w * 0.375,
            rotation_degrees: 0.0,
        };
        for (line, row) in self.rows.iter().rev().take(lines as usize).enumerate() {
            let bottom = line as i64 * LINE_HEIGHT_PX;
            for (column, cell) in row.iter().enumerate() {
                let left = column as f64 * cell_w;
                if cell.background != 0 {
                    let c = self.color(cell.background);
                    fill(&mut set, left, bottom, cell_w, LINE_HEIGHT_PX, c);
                }
                if cell.byte == b' ' {
                    continue;
                }
                let c = self.color(cell.index);
                let origin = (left + cell_w * 0.1875, bottom as f64 + 8.0);
                scene::font::layout_text(origin, &style, &[cell.byte], |stroke| {
                    let px = |p: &(f64, f64)| (p.0.round() as i64, p.1.round() as i64);
                    let mut prev = stroke.first().map(px);
                    for p in stroke.iter().map(px) {
                        if let Some(from) = prev {
                            scene::bresenham(from, p, |x, y| set(x, y, c));
                        }
                        prev = Some(p);
                    }
                });
            }
        }
    }
}

/// The dialog-area commands on the emulator.
impl Emulator {
    /// The dialog area: where alpha text goes, whether and how it is shown.
    pub(super) fn dialog_command(&mut self, kind: &str, command: &Command) -> Done {
        use Command as C;
        match command {
            C::EnableDialogArea(e) => self.dialog.enabled = *e != 0,
            C::SetDialogAreaVisibility(v) => self.dialog.visible = *v != 0,
            C::SetDialogAreaLines(n) => {
                let max = super::dialog::MAX_LINES as i16;
                if !(1..=max).contains(n) {
                    self.not_modelled(kind, format!("{n} lines outside 1..={max}, clamped"))?;
                }
                self.dialog.lines = (*n).clamp(1, max) as usize;
            }
            C::SetDialogAreaChars(n) => {
                if !(1..=160).contains(n) {
                    self.not_modelled(kind, format!("{n} characters outside 1..=160, clamped"))?;
                }
                self.dialog.chars = (*n).clamp(1, 160) as usize;
            }
            C::SetDialogAreaIndex {
                character,
                character_background,
                background,
            } => {
                self.dialog.character_index = self.dialog_index(kind, *character)?;
                self.dialog.character_background =
                    self.dialog_index(kind, *character_background)?;
                self.dialog.background = self.dialog_index(kind, *background)?;
            }
            C::SetDialogAreaColorMap(entries) => {
                for e in entries {
                    let i = self.dialog_index(kind, e.index)?;
                    self.dialog.colors[usize::from(i)] = self.coordinates.to_rgb8(e.c1, e.c2, e.c3);
                }
            }
            C::ClearDialogScroll => self.dialog.clear(),
            _ => {}
        }
        Ok(())
    }

    /// A dialog-area colour index, 0..=15; others are reported and taken modulo 16.
    fn dialog_index(&mut self, kind: &str, v: i16) -> Result<u8, EmulatorError> {
        let n = super::dialog::DIALOG_COLORS as i16;
        if !(0..n).contains(&v) {
            self.not_modelled(
                kind,
                format!("dialog index {v} outside 0..{n}, taken mod {n}"),
            )?;
        }
        Ok(v.rem_euclid(n) as u8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_wraps_scrolls_and_clears() {
        let mut d = Dialog::new();
        d.chars = 4;
        d.lines = 2;
        d.write(b"abcdef\r\nxy\x08Z\tq");
        // "abcd" wrapped to "ef", CR LF, "xZ" (BS overwrote y), HT to column 3 (the last), "q"
        assert_eq!(d.text_lines(), ["ef", "xZ q"]);
        d.lines = 3;
        assert_eq!(d.text_lines(), ["abcd", "ef", "xZ q"]);
        d.clear();
        assert_eq!(d.text_lines(), [""]);
        assert!(!d.shows_anything());
    }

    #[test]
    fn an_empty_or_hidden_area_draws_nothing() {
        let mut img = image::RgbImage::new(1280, 1024);
        let mut d = Dialog::new();
        d.draw(&mut img);
        assert!(img.pixels().all(|p| p.0 == [0, 0, 0]));
        d.write(b"X");
        d.visible = false;
        d.draw(&mut img);
        assert!(img.pixels().all(|p| p.0 == [0, 0, 0]));
        d.visible = true;
        d.draw(&mut img);
        // the X is white, inside the bottom line's first cell (16 × 32 pixels)
        let lit: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0 != [0, 0, 0])
            .map(|(x, y, _)| (x, y))
            .collect();
        assert!(!lit.is_empty());
        assert!(lit.iter().all(|&(x, y)| x < 16 && y >= 1024 - 32));
        assert!(
            lit.iter()
                .all(|&(x, y)| img.get_pixel(x, y).0 == [255, 255, 255])
        );
    }
}
