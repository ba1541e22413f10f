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
//! [`vector`] (line styles), [`marker`], [`panel`] (even-odd fill), [`font`] + [`text`] (graphic
//! text), [`summary`] (what was seen). Terminal-space addresses go through the current
//! [`crate::Window`] (`coords.rs`) and are rounded to the nearest pixel.
//!
//! Nothing is dropped silently: every command is counted by kind; commands that are not (fully)
//! modelled or carry out-of-range parameters are counted in [`Summary::unmodelled`], unknown
//! opcodes in [`Summary::unknown`]; with [`EmulatorOptions::strict`] the first of them is an
//! error.

mod alpha;
pub mod colour;
mod execute;
pub use scene::font;
pub mod framebuffer;
pub mod marker;
pub mod panel;
pub mod pixel_ops;
pub mod summary;
pub mod text;
pub mod vector;

use crate::{DEFAULT_WINDOW, Window, Xy};
use colour::{COLOR_MAP_SIZE, ColorCoordinates, grey_of, power_up_color_map};
use framebuffer::Framebuffer;
use panel::Panel;
use pixel_ops::PixelOps;
use scene::Rgb8;
pub use summary::{Note, Summary, command_kind};
use text::TextStyle;
use vector::Pen;

/// How the emulator treats what it cannot model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EmulatorOptions {
    /// Make unknown/unmodelled commands and decode errors an error instead of a counted note.
    pub strict: bool,
    /// Keep a snapshot of every drawn page that PAGE (or a full clear) erases, for `--pages`.
    pub keep_pages: bool,
    /// Start with the dialog area disabled, as after ENABLE DIALOG AREA 0, so that alpha-mode
    /// text (4010/4014-style labels) is drawn on the graphics at the current position instead of
    /// going to the dialog area. Power-up default: enabled [INF].
    pub dialog_area_disabled: bool,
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

/// Alpha, vector (GS) or marker (FS) mode of the 4010-style stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Alpha,
    /// `dark` = the next address is a dark move (the first after GS).
    Vector {
        dark: bool,
    },
    Marker,
}

/// How END PANEL fills.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fill {
    /// Solid in the current line index: the power-up fill [INF] (RAL's GKS fill-area routine
    /// sends panels without SET FILL PATTERN).
    LineIndex,
    /// Solid in this colour index (SET FILL PATTERN `−index`, `index ≥ 0`).
    Solid(u8),
}

/// A page kept for `--pages`: the indices and the colour map at the moment it was erased.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PageSnapshot {
    /// Framebuffer indices, row 0 = top.
    pub indices: Vec<u8>,
    /// Displayed colour of each index.
    pub palette: Vec<Rgb8>,
}

impl PageSnapshot {
    /// The page as an RGB image.
    pub fn to_rgb(&self) -> image::RgbImage {
        indices_to_rgb(&self.indices, &self.palette)
    }
}

/// What [`Emulator::line_state`] reports.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LineState {
    /// Alpha, vector or marker mode.
    pub mode: crate::StreamMode,
    /// In vector mode: the next address is a dark move (nothing was addressed since GS).
    pub next_address_is_move: bool,
    /// Current graphics position, terminal space.
    pub position: Xy,
    /// A BEGIN PANEL BOUNDARY has not been closed yet.
    pub panel_open: bool,
    /// Pixel viewport, beam, bits per pixel.
    pub pixel: PixelOps,
}

/// The emulated 4115B.
#[derive(Debug, Clone)]
pub struct Emulator {
    options: EmulatorOptions,
    fb: Framebuffer,
    colors: [Rgb8; COLOR_MAP_SIZE],
    coordinates: ColorCoordinates,
    grey_display: bool,
    window: Window,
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
    /// ENABLE DIALOG AREA state: when false, alpha text is drawn on the graphics.
    dialog_enabled: bool,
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

    /// A terminal at power-up with options.
    pub fn with_options(options: EmulatorOptions) -> Self {
        Self {
            options,
            fb: Framebuffer::new(),
            colors: power_up_color_map(),
            coordinates: ColorCoordinates::Hls,
            grey_display: false,
            window: DEFAULT_WINDOW,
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
            dialog_enabled: !options.dialog_area_disabled,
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

    /// The framebuffer's colour-map indices, 1280 per row, row 0 = top of the screen.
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

    /// The screen as it looks now: 1280×1024 RGB, row 0 = top of the screen.
    pub fn screen_rgb(&self) -> image::RgbImage {
        indices_to_rgb(self.fb.indices(), &self.palette())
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

    /// The current terminal window.
    pub fn window(&self) -> Window {
        self.window
    }

    /// The state a resumed stream has to restore that no single command sets: the stream mode,
    /// the current graphics position, whether a panel is open and the pixel beam
    /// ([`crate::resume`]).
    pub fn line_state(&self) -> LineState {
        let (mode, next_address_is_move) = match self.mode {
            Mode::Alpha => (crate::StreamMode::Alpha, false),
            Mode::Vector { dark } => (crate::StreamMode::Vector, dark),
            Mode::Marker => (crate::StreamMode::Marker, false),
        };
        LineState {
            mode,
            next_address_is_move,
            position: self.position,
            panel_open: self.panel.is_some(),
            pixel: self.pixel.clone(),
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

    /// Decode `bytes` with [`crate::decoder::iter`] and execute every command in order; decode
    /// errors are counted with their offsets (and, in strict mode, returned). The bytes are added
    /// to [`Summary::bytes`]. Call it once per stream: decoder state (mode, remembered xy bytes)
    /// starts fresh, emulator state carries on.
    pub fn run_stream(&mut self, bytes: &[u8]) -> Result<(), EmulatorError> {
        self.add_bytes(bytes.len());
        for item in crate::decoder::iter(bytes) {
            self.execute_decoded(item)?;
        }
        self.offset = None;
        Ok(())
    }

    /// Execute one item of a decoder ([`crate::decode`], [`crate::StreamDecoder`]): a command
    /// (its offset is used in notes) or a decode error (counted).
    pub fn execute_decoded(
        &mut self,
        item: Result<crate::Decoded, crate::DecodeError>,
    ) -> Result<(), EmulatorError> {
        match item {
            Ok(d) => {
                self.offset = Some(d.offset);
                self.execute(&d.command)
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

    /// Record an approximation; an error in strict mode.
    fn not_modelled(&mut self, kind: &str, detail: String) -> Result<(), EmulatorError> {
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

    /// Terminal address → nearest pixel through the current window.
    fn px(&self, t: Xy) -> (i64, i64) {
        let (x, y) = self.window.to_pixel(t);
        (x.round() as i64, y.round() as i64)
    }

    fn erase(&mut self) {
        if self.fb.is_drawn() {
            self.summary.pages += 1;
            if self.options.keep_pages {
                self.pages.push(PageSnapshot {
                    indices: self.fb.indices().to_vec(),
                    palette: self.palette(),
                });
            }
        }
        self.fb.erase();
    }

    fn line_to(&mut self, to: Xy) {
        let (from, to_px) = (self.px(self.position), self.px(to));
        self.pen
            .segment(&mut self.fb, from, to_px, self.line_index, self.line_style);
        self.position = to;
    }

    fn move_to(&mut self, to: Xy) {
        self.position = to;
        self.pen.restart();
    }

    /// An address in vector mode (or a DRAW): a vertex inside a panel, else a move or a line.
    fn vector_address(&mut self, xy: Xy, dark: bool) {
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

    fn marker_at(&mut self, xy: Xy) {
        let (x, y) = self.px(xy);
        marker::draw_marker(&mut self.fb, self.marker_type, x, y, self.line_index);
        self.move_to(xy);
    }
}
