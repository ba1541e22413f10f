//! The drawing primitives every command shares: terminal space → pixels through the view being
//! drawn and the active segment transform, moves and lines with the pen's dash phase, vector
//! addresses (inside a panel: vertices), markers (a point in a 4010/4014 program), erasing a page
//! (kept for `--pages`), and the drawing state a segment starts from.

use super::marker;
use super::text::TextStyle;
use super::vector::Pen;
use super::views::{Mapping, View};
use super::{Emulator, Fill, Mode, PageSnapshot};
use crate::Xy;

/// The drawing state a segment starts from and a replay saves and restores.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct DrawState {
    pub(super) mode: Mode,
    pub(super) position: Xy,
    pub(super) pen: Pen,
    pub(super) line_index: u8,
    pub(super) line_style: usize,
    pub(super) marker_type: usize,
    pub(super) text_index: u8,
    pub(super) text_style: TextStyle,
    pub(super) fill: Fill,
    pub(super) char_size: usize,
    pub(super) pen_down: bool,
}

impl Emulator {
    /// The current view, with the window the emulator holds.
    pub(super) fn current_view(&self) -> View {
        View {
            window: self.window,
            ..self.views.current()
        }
    }

    /// Terminal space → pixels now: the view being drawn (the current one, or the one a RENEW
    /// VIEW redraws) and the active segment transform.
    pub(super) fn mapping(&self) -> Mapping {
        let view = self.render_view.unwrap_or_else(|| self.current_view());
        Mapping::new(&view, self.transform)
    }

    /// Terminal address → nearest pixel through the current mapping.
    pub(super) fn px(&self, t: Xy) -> (i64, i64) {
        self.mapping().to_pixel(f64::from(t.x), f64::from(t.y))
    }

    pub(super) fn erase(&mut self) {
        if self.fb.is_drawn() {
            self.summary.pages += 1;
            if self.options.keep_pages {
                self.pages.push(PageSnapshot {
                    indices: self.fb.indices().to_vec(),
                    palette: self.palette(),
                    dialog: self.dialog.shows_anything().then(|| self.dialog.clone()),
                });
            }
        }
        self.fb.erase();
    }

    pub(super) fn line_to(&mut self, to: Xy) {
        let (from, to_px) = (self.px(self.position), self.px(to));
        self.pen
            .segment(&mut self.fb, from, to_px, self.line_index, self.line_style);
        self.position = to;
    }

    pub(super) fn move_to(&mut self, to: Xy) {
        self.position = to;
        self.pen.restart();
    }

    /// An address in vector mode (or a DRAW): a vertex inside a panel, else a move or a line.
    pub(super) fn vector_address(&mut self, xy: Xy, dark: bool) {
        let p = self.px(xy);
        if let Some(panel) = self.panel.as_mut() {
            panel.push(p);
            self.position = xy;
        } else if dark {
            self.move_to(xy);
        } else {
            self.line_to(xy);
        }
    }

    /// A marker at `xy`: the current marker type, or a one-pixel point (the 4014's point plot)
    /// in a 4010/4014 program.
    pub(super) fn marker_at(&mut self, xy: Xy) {
        let (x, y) = self.px(xy);
        let kind = if self.seen_4100 { self.marker_type } else { 0 };
        marker::draw_marker(&mut self.fb, kind, x, y, self.line_index);
        self.move_to(xy);
    }

    /// The drawing state (for segments).
    pub(super) fn draw_state(&self) -> DrawState {
        DrawState {
            mode: self.mode,
            position: self.position,
            pen: self.pen,
            line_index: self.line_index,
            line_style: self.line_style,
            marker_type: self.marker_type,
            text_index: self.text_index,
            text_style: self.text_style,
            fill: self.fill,
            char_size: self.char_size,
            pen_down: self.pen_down,
        }
    }

    pub(super) fn set_draw_state(&mut self, s: &DrawState) {
        self.mode = s.mode;
        self.position = s.position;
        self.pen = s.pen;
        self.line_index = s.line_index;
        self.line_style = s.line_style;
        self.marker_type = s.marker_type;
        self.text_index = s.text_index;
        self.text_style = s.text_style;
        self.fill = s.fill;
        self.char_size = s.char_size;
        self.pen_down = s.pen_down;
    }
}
