//! A 4115B emulator: executes decoded [`crate::Command`]s on a 1280×1024, 8-bit-plane
//! framebuffer and renders the screen it would show (issue 3; `docs/emulator.md`).
//!
//! ```
//! use tek4115::{Command, Xy, emulator::Emulator};
//! let mut emu = Emulator::new();
//! for c in [Command::SetLineIndex(2), Command::Move(Xy::new(0, 0)), Command::Draw(Xy::new(4095, 3276))] {
//!     emu.execute(&c).unwrap();
//! }
//! let png = emu.screen_rgb(); // 1280×1024, row 0 = top of the screen
//! assert_eq!(png.get_pixel(0, 1023).0, [255, 0, 0]); // a red diagonal from the lower-left
//! ```
//!
//! The state machine is split by concern: [`colour`] (colour map, colour modes), [`framebuffer`]
//! (the planes), [`pixel_ops`] (BEGIN PIXEL OPERATIONS, viewport, beam, RASTER/RUNLENGTH WRITE),
//! [`vector`] (line styles), [`marker`], [`panel`] (even-odd fill), [`fill_pattern`],
//! [`font`] + [`text`] (graphic text and the 4014 alpha font), [`tek4014`] (incremental plot,
//! 4014 line styles), [`dialog`] (the dialog area), [`views`] (views and the coordinate
//! mapping), [`segments`] (retained segments), [`summary`] (what was seen); `draw.rs` holds the
//! drawing primitives they share (mapping, lines, markers, erase), `execute.rs` dispatches one
//! command to them. Terminal-space addresses go through the current view's window
//! and viewport (and a segment's image transform) and are rounded to the nearest pixel.
//!
//! **4010/4014 programs.** A stream that uses no 4100-series command is a 4010/4014 program: its
//! alpha-mode text is drawn at the graphics position in the 4014 font, as on a 4115B set up for
//! such programs, and FS plots points. [`DialogStart`] picks that rule ([`DialogStart::Auto`]:
//! until the first 4100-series command) or forces either behaviour; `tunnelvis view` decides it
//! for the whole stream with [`uses_4100_commands`].
//!
//! Nothing is dropped silently: every command is counted by kind; commands that are not (fully)
//! modelled or carry out-of-range parameters are counted in [`Summary::unmodelled`], unknown
//! opcodes in [`Summary::unknown`], commands without effect on the screen (hard copy, GIN,
//! status enquiry, ANSI sequences) in [`Summary::ignored`]; with [`EmulatorOptions::strict`]
//! the first unknown or unmodelled one is an error.

mod alpha;
pub mod colour;
pub mod dialog;
mod draw;
mod execute;
pub mod fill_pattern;
mod retained;
pub use scene::font;
pub mod framebuffer;
pub mod marker;
pub mod panel;
pub mod pixel_ops;
pub mod segments;
pub mod summary;
pub mod tek4014;
pub mod text;
pub mod vector;
pub mod views;

use std::collections::BTreeMap;

use crate::decoder::Grammar;
use crate::{DEFAULT_WINDOW, Window, Xy};
use colour::{COLOR_MAP_SIZE, ColorCoordinates, grey_of, power_up_color_map};
use dialog::Dialog;
use draw::DrawState;
use fill_pattern::{FillPattern, PatternDefinition};
use framebuffer::Framebuffer;
use panel::Panel;
use pixel_ops::PixelOps;
use scene::Rgb8;
use segments::Segments;
pub use summary::{Note, Summary, command_kind};
use text::TextStyle;
use vector::Pen;
use views::{Affine, View, Views};

/// How the emulator treats what it cannot model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EmulatorOptions {
    /// Make unknown/unmodelled commands and decode errors an error instead of a counted note,
    /// and decode streams in the strict grammar.
    pub strict: bool,
    /// Keep a snapshot of every drawn page that PAGE (or a full clear) erases, for `--pages`.
    pub keep_pages: bool,
    /// Start with the dialog area disabled, as after ENABLE DIALOG AREA 0, so that alpha-mode
    /// text (4010/4014-style labels) is drawn on the graphics at the current position
    /// ([`DialogStart::Disabled`]; otherwise the emulator starts with [`DialogStart::Auto`]).
    pub dialog_area_disabled: bool,
}

/// Where alpha-mode text goes at power-up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DialogStart {
    /// The 4010/4014 rule: on the graphics until the stream uses a 4100-series command, then in
    /// the dialog area (enabled at power-up).
    #[default]
    Auto,
    /// In the dialog area from the start (ENABLE DIALOG AREA 1, the 4115B's power-up state).
    Enabled,
    /// On the graphics from the start (as after ENABLE DIALOG AREA 0).
    Disabled,
}

impl DialogStart {
    /// The rule `tunnelvis view` applies to a whole stream: [`DialogStart::Enabled`] if it uses
    /// any 4100-series command ([`uses_4100_commands`]), else [`DialogStart::Disabled`] (a
    /// 4010/4014 program, whose alpha text belongs on the graphics).
    pub fn for_stream(bytes: &[u8], grammar: Grammar) -> Self {
        if uses_4100_commands(bytes, grammar) {
            DialogStart::Enabled
        } else {
            DialogStart::Disabled
        }
    }
}

/// Errors of the emulator (only in strict mode, or from the decoder contract).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EmulatorError {
    /// The byte stream could not be decoded at `offset`.
    #[error("byte {offset}: cannot decode: {message}")]
    Decode {
        /// Byte offset in the stream.
        offset: usize,
        /// What the decoder reported.
        message: String,
    },
    /// A command is unknown or not modelled (strict mode only).
    #[error("{0} (not modelled; run without --strict to approximate and count it)")]
    NotModelled(Note),
}

/// Alpha, vector (GS), marker (FS) or incremental plot (RS) mode of the 4010-style stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Alpha,
    /// `dark` = the next address is a dark move (the first after GS).
    Vector {
        dark: bool,
    },
    Marker,
    Incremental,
}

/// How END PANEL fills.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fill {
    /// Solid in the current line index: the power-up fill [INF] (RAL's GKS fill-area routine
    /// sends panels without SET FILL PATTERN).
    LineIndex,
    /// Solid in this colour index (SET FILL PATTERN `−index`, `index ≥ 0`).
    Solid(u8),
    /// A defined fill pattern (SET FILL PATTERN `n > 0` after BEGIN/END FILL PATTERN `n`).
    Pattern(i16),
}

/// A page kept for `--pages`: the indices, the colour map and the dialog area at the moment it
/// was erased.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PageSnapshot {
    /// Framebuffer indices, row 0 = top.
    pub indices: Vec<u8>,
    /// Displayed colour of each index.
    pub palette: Vec<Rgb8>,
    /// The dialog area, when it showed anything.
    pub dialog: Option<Dialog>,
}

impl PageSnapshot {
    /// The page as an RGB image (the dialog area drawn over it).
    pub fn to_rgb(&self) -> image::RgbImage {
        let mut img = indices_to_rgb(&self.indices, &self.palette);
        if let Some(d) = &self.dialog {
            d.draw(&mut img);
        }
        img
    }
}

/// What [`Emulator::line_state`] reports.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LineState {
    /// Alpha, vector, marker or incremental plot mode.
    pub mode: crate::StreamMode,
    /// In vector mode: the next address is a dark move (nothing was addressed since GS).
    pub next_address_is_move: bool,
    /// Current graphics position, terminal space.
    pub position: Xy,
    /// A BEGIN PANEL BOUNDARY has not been closed yet.
    pub panel_open: bool,
    /// Pixel viewport, beam, bits per pixel.
    pub pixel: PixelOps,
    /// In incremental plot mode: the pen is down (steps draw).
    pub pen_down: bool,
}

/// The emulated 4115B.
#[derive(Debug, Clone)]
pub struct Emulator {
    options: EmulatorOptions,
    fb: Framebuffer,
    colors: [Rgb8; COLOR_MAP_SIZE],
    coordinates: ColorCoordinates,
    grey_display: bool,
    /// The current view's window (kept in step with `views`).
    window: Window,
    views: Views,
    mode: Mode,
    /// Current graphics position, terminal space.
    position: Xy,
    pen: Pen,
    line_index: u8,
    line_style: usize,
    marker_type: usize,
    text_index: u8,
    text_style: TextStyle,
    fill: Fill,
    panel: Option<Panel>,
    /// The 4014 character size of alpha text on the graphics (0 large … 3 small).
    char_size: usize,
    /// Incremental plot mode: the pen is down.
    pen_down: bool,
    dialog: Dialog,
    dialog_start: DialogStart,
    /// A 4100-series command has been executed (the stream is not a 4010/4014 program).
    seen_4100: bool,
    segments: Segments<DrawState>,
    patterns: BTreeMap<i16, FillPattern>,
    defining_pattern: Option<PatternDefinition>,
    /// The image transform graphics go through now (an open or replayed segment's).
    transform: Option<Affine>,
    /// The view a RENEW VIEW is redrawing (else the current view).
    render_view: Option<View>,
    /// Replaying a segment: nothing is counted or recorded.
    replaying: bool,
    pixel: PixelOps,
    summary: Summary,
    pages: Vec<PageSnapshot>,
    offset: Option<usize>,
}

impl Default for Emulator {
    fn default() -> Self {
        Self::new()
    }
}

/// Look indices up in a palette.
fn indices_to_rgb(indices: &[u8], palette: &[Rgb8]) -> image::RgbImage {
    let mut img = image::RgbImage::new(scene::TEK4115_WIDTH, scene::TEK4115_HEIGHT);
    for (px, &i) in img.pixels_mut().zip(indices) {
        let c = palette.get(usize::from(i)).copied().unwrap_or_default();
        *px = image::Rgb([c.r, c.g, c.b]);
    }
    img
}

/// Decode and emulate a whole stream with default (lenient) options; the final screen.
pub fn render_stream(bytes: &[u8]) -> Result<image::RgbImage, EmulatorError> {
    let mut emu = Emulator::new();
    emu.run_stream(bytes)?;
    Ok(emu.screen_rgb())
}

/// Whether a stream uses any 4100-series command (so it is not a 4010/4014 program): the rule
/// `tunnelvis view` applies to the whole stream before emulating it ([`DialogStart`]).
pub fn uses_4100_commands(bytes: &[u8], grammar: Grammar) -> bool {
    crate::decoder::iter_with(bytes, grammar)
        .filter_map(Result::ok)
        .any(|d| d.command.is_4100_series())
}

/// The home position PAGE moves to, and where the terminal starts: the first alpha line at the
/// window's upper-left, as on the 4010/4014 whose alpha cursor starts at the top-left [INF].
fn home_position(window: &Window) -> Xy {
    let top = f64::from(window.upper_right.y) + 1.0 - text::ALPHA_LINE_SPACING;
    let home_y = top.clamp(0.0, f64::from(Xy::MAX)) as u16;
    Xy::new(window.lower_left.x, home_y)
}

impl Emulator {
    /// A terminal at power-up (see `docs/emulator.md` for every default).
    pub fn new() -> Self {
        Self::with_options(EmulatorOptions::default())
    }

    /// A terminal at power-up with options; alpha text follows [`DialogStart::Auto`], or
    /// [`DialogStart::Disabled`] with [`EmulatorOptions::dialog_area_disabled`].
    pub fn with_options(options: EmulatorOptions) -> Self {
        let start = if options.dialog_area_disabled {
            DialogStart::Disabled
        } else {
            DialogStart::Auto
        };
        Self::with_dialog_start(options, start)
    }

    /// A terminal at power-up with options and an explicit rule for alpha text.
    pub fn with_dialog_start(options: EmulatorOptions, start: DialogStart) -> Self {
        let mut dialog = Dialog::new();
        dialog.enabled = start != DialogStart::Disabled;
        Self {
            options,
            fb: Framebuffer::new(),
            colors: power_up_color_map(),
            coordinates: ColorCoordinates::Hls,
            grey_display: false,
            window: DEFAULT_WINDOW,
            views: Views::default(),
            mode: Mode::Alpha,
            position: home_position(&DEFAULT_WINDOW),
            pen: Pen::default(),
            line_index: 1,
            line_style: 0,
            marker_type: 0,
            text_index: 1,
            text_style: text::POWER_UP,
            fill: Fill::LineIndex,
            panel: None,
            char_size: 0,
            pen_down: false,
            dialog,
            dialog_start: start,
            seen_4100: false,
            segments: Segments::default(),
            patterns: BTreeMap::new(),
            defining_pattern: None,
            transform: None,
            render_view: None,
            replaying: false,
            pixel: PixelOps::new(),
            summary: Summary::default(),
            pages: Vec::new(),
            offset: None,
        }
    }

    /// What the run has seen so far.
    pub fn summary(&self) -> &Summary {
        &self.summary
    }

    /// The framebuffer's colour-map indices, 1280 per row, row 0 = top of the screen (the
    /// graphics planes; the dialog area is not among them).
    pub fn screen_indices(&self) -> &[u8] {
        self.fb.indices()
    }

    /// The colour each index is displayed in now (grey mode applied).
    pub fn palette(&self) -> Vec<Rgb8> {
        self.colors
            .iter()
            .map(|&c| if self.grey_display { grey_of(c) } else { c })
            .collect()
    }

    /// The screen as it looks now: 1280×1024 RGB, row 0 = top of the screen, with the dialog
    /// area drawn over the graphics while it is visible.
    pub fn screen_rgb(&self) -> image::RgbImage {
        let mut img = indices_to_rgb(self.fb.indices(), &self.palette());
        self.dialog.draw(&mut img);
        img
    }

    /// The dialog area (its text and settings).
    pub fn dialog(&self) -> &Dialog {
        &self.dialog
    }

    /// Pages erased so far and not yet taken (only with [`EmulatorOptions::keep_pages`]); the
    /// screen now is not among them.
    pub fn pages(&self) -> &[PageSnapshot] {
        &self.pages
    }

    /// Take the pages erased since the last call (oldest first), so that a caller writing them
    /// out as they complete holds at most one page in memory (a 1280 × 1024 page is 1.3 MB).
    pub fn take_pages(&mut self) -> Vec<PageSnapshot> {
        std::mem::take(&mut self.pages)
    }

    /// Whether anything was drawn since the last erase.
    pub fn screen_is_drawn(&self) -> bool {
        self.fb.is_drawn()
    }

    /// The current terminal window (the current view's).
    pub fn window(&self) -> Window {
        self.window
    }

    /// The state a resumed stream has to restore that no single command sets: the stream mode,
    /// the current graphics position, whether a panel is open, the pixel beam and the
    /// incremental plot pen ([`crate::resume`]).
    pub fn line_state(&self) -> LineState {
        let (mode, next_address_is_move) = match self.mode {
            Mode::Alpha => (crate::StreamMode::Alpha, false),
            Mode::Vector { dark } => (crate::StreamMode::Vector, dark),
            Mode::Marker => (crate::StreamMode::Marker, false),
            Mode::Incremental => (crate::StreamMode::Incremental, false),
        };
        LineState {
            mode,
            next_address_is_move,
            position: self.position,
            panel_open: self.panel.is_some(),
            pixel: self.pixel.clone(),
            pen_down: self.pen_down,
        }
    }

    /// Record that bytes were consumed (for the summary's byte count and baud times).
    pub fn add_bytes(&mut self, n: usize) {
        self.summary.bytes += n as u64;
    }

    /// Set the byte offset reported with notes for the following commands.
    pub fn set_offset(&mut self, offset: Option<usize>) {
        self.offset = offset;
    }

    /// The grammar this emulator decodes streams in: strict with [`EmulatorOptions::strict`],
    /// else lenient (as the terminal reads them).
    pub fn grammar(&self) -> Grammar {
        if self.options.strict {
            Grammar::Strict
        } else {
            Grammar::Lenient
        }
    }

    /// Decode `bytes` with [`crate::decoder::iter_with`] in [`Emulator::grammar`] and execute
    /// every command in order; decode problems are counted with their offsets (and, in strict
    /// mode, returned). The bytes are added to [`Summary::bytes`]. Call it once per stream:
    /// decoder state (mode, remembered xy bytes) starts fresh, emulator state carries on.
    pub fn run_stream(&mut self, bytes: &[u8]) -> Result<(), EmulatorError> {
        self.add_bytes(bytes.len());
        for item in crate::decoder::iter_with(bytes, self.grammar()) {
            self.execute_decoded(item)?;
        }
        self.offset = None;
        Ok(())
    }

    /// Execute one item of a decoder ([`crate::decode`], [`crate::StreamDecoder`]): a command
    /// (its offset is used in notes), a decode error (counted; an error in strict mode) or a
    /// warning of the lenient grammar (counted).
    pub fn execute_decoded(
        &mut self,
        item: Result<crate::Decoded, crate::DecodeError>,
    ) -> Result<(), EmulatorError> {
        match item {
            Ok(d) => {
                self.offset = Some(d.offset);
                self.execute(&d.command)
            }
            Err(e) if e.is_warning() => {
                self.decode_warning(e.offset, e.detail());
                Ok(())
            }
            Err(e) => self.decode_error(e.offset, e.detail()),
        }
    }

    /// Count a decode error at `offset` (`message` says what was wrong, without the offset:
    /// [`crate::decoder::DecodeError::detail`]); an error in strict mode.
    pub fn decode_error(&mut self, offset: usize, message: String) -> Result<(), EmulatorError> {
        self.summary.decode_errors += 1;
        if self.summary.decode_error_samples.len() < summary::MAX_KEPT_NOTES {
            self.summary
                .decode_error_samples
                .push((offset, message.clone()));
        }
        if self.options.strict {
            return Err(EmulatorError::Decode { offset, message });
        }
        Ok(())
    }

    /// Count a warning of the lenient decoder at `offset`.
    pub fn decode_warning(&mut self, offset: usize, message: String) {
        self.summary.decode_warnings += 1;
        if self.summary.decode_warning_samples.len() < summary::MAX_KEPT_NOTES {
            self.summary.decode_warning_samples.push((offset, message));
        }
    }

    /// Record an approximation; an error in strict mode. Nothing is recorded while a segment is
    /// replayed (it was recorded when the segment was drawn first).
    fn not_modelled(&mut self, kind: &str, detail: String) -> Result<(), EmulatorError> {
        if self.replaying {
            return Ok(());
        }
        *self.summary.unmodelled.entry(kind.to_string()).or_default() += 1;
        let note = Note {
            offset: self.offset,
            kind: kind.to_string(),
            detail,
        };
        self.summary.note(note.clone());
        if self.options.strict {
            return Err(EmulatorError::NotModelled(note));
        }
        Ok(())
    }

    /// Count a command that has no effect on the screen (`name` says which).
    fn ignored(&mut self, name: String) {
        if !self.replaying {
            *self.summary.ignored.entry(name).or_default() += 1;
        }
    }

    /// A colour index parameter: 0..=255 (the 8 bit planes); others are reported and masked
    /// to the low 8 bits (negative ones taken by magnitude).
    fn index_param(&mut self, kind: &str, v: i16) -> Result<u8, EmulatorError> {
        if (0..=255).contains(&v) {
            return Ok(v as u8);
        }
        self.not_modelled(
            kind,
            format!("colour index {v} outside 0..=255, masked to 8 planes"),
        )?;
        Ok((v.unsigned_abs() & 0xFF) as u8)
    }

    /// Whether alpha-mode text goes on the graphics (else to the dialog area): the dialog area
    /// is disabled, or the 4010/4014 rule holds ([`DialogStart::Auto`] before any 4100-series
    /// command), or a segment is being replayed.
    fn alpha_text_on_graphics_now(&self) -> bool {
        self.replaying
            || !self.dialog.enabled
            || (self.dialog_start == DialogStart::Auto && !self.seen_4100)
    }
}
