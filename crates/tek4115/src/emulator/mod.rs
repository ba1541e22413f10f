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

pub mod colour;
pub mod font;
pub mod framebuffer;
pub mod marker;
pub mod panel;
pub mod pixel_ops;
pub mod summary;
pub mod text;
pub mod vector;

use crate::pixel::{BitsPerPixel, split_runlength, unpack_pixels};
use crate::{Command, DEFAULT_WINDOW, Window, Xy};
use colour::{COLOR_MAP_SIZE, ColorCoordinates, grey_of, power_up_color_map};
use framebuffer::Framebuffer;
use panel::Panel;
use pixel_ops::{ALU_REPLACE, MAX_BITS_PER_PIXEL, PixelOps, unpack_raster};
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
            text_style: TextStyle::POWER_UP,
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

    /// Alpha-mode text with the dialog area disabled: drawn at the current position in the
    /// 4014-sized alpha font ([`text::ALPHA_TEXT`]) in the text index; CR returns to the
    /// window's left edge, LF moves down one line, BS and HT move one character back and forward,
    /// BEL does nothing.
    fn alpha_text_on_graphics(&mut self, bytes: &[u8]) {
        let style = text::ALPHA_TEXT;
        let advance = style.width + style.spacing;
        let mut pos = (f64::from(self.position.x), f64::from(self.position.y));
        let mut run_start = 0;
        let flush = |emu: &mut Self, pos: &mut (f64, f64), run: &[u8]| {
            if !run.is_empty() {
                *pos = text::draw_text(&mut emu.fb, &emu.window, *pos, &style, emu.text_index, run);
            }
        };
        for (i, &b) in bytes.iter().enumerate() {
            if (0x20..=0x7E).contains(&b) {
                continue;
            }
            flush(self, &mut pos, &bytes[run_start..i]);
            run_start = i + 1;
            match b {
                b'\r' => pos.0 = f64::from(self.window.lower_left.x),
                b'\n' => pos.1 -= text::ALPHA_LINE_SPACING,
                0x08 => pos.0 -= advance,
                b'\t' => pos.0 += advance,
                _ => {}
            }
        }
        flush(self, &mut pos, &bytes[run_start..]);
        let clamp = |v: f64| v.round().clamp(0.0, f64::from(Xy::MAX)) as u16;
        self.move_to(Xy::new(clamp(pos.0), clamp(pos.1)));
    }

    fn set_color(&mut self, index: i16, c1: i16, c2: i16, c3: i16) -> Result<(), EmulatorError> {
        let i = self.index_param("SET SURFACE COLOR MAP", index)?;
        self.colors[usize::from(i)] = self.coordinates.to_rgb8(c1, c2, c3);
        Ok(())
    }

    /// Execute one command.
    pub fn execute(&mut self, command: &Command) -> Result<(), EmulatorError> {
        use Command as C;
        let kind = command_kind(command);
        if let C::Unknown { opcode, params } = command {
            let printable: String = opcode
                .iter()
                .map(|&b| {
                    if b.is_ascii_graphic() {
                        char::from(b)
                    } else {
                        '?'
                    }
                })
                .collect();
            let (name, detail) = match crate::opcode::lookup(opcode) {
                // a modelled command cut short by ESC/GS/US/FS (gnuplot's `ESC M C B 7 C ;`)
                Some(info) => (
                    format!("ESC {printable} ({}) cut short", info.name),
                    format!(
                        "parameters incomplete after {} bytes; ignored, as a terminal aborts a \
                         command on ESC",
                        params.len()
                    ),
                ),
                None => (
                    format!("ESC {printable}"),
                    format!("unknown opcode, {} parameter bytes skipped", params.len()),
                ),
            };
            *self.summary.by_kind.entry("unknown".into()).or_default() += 1;
            *self.summary.unknown.entry(name.clone()).or_default() += 1;
            let note = Note {
                offset: self.offset,
                kind: name,
                detail,
            };
            self.summary.note(note.clone());
            if self.options.strict {
                return Err(EmulatorError::NotModelled(note));
            }
            return Ok(());
        }
        *self.summary.by_kind.entry(kind.to_string()).or_default() += 1;
        match command {
            C::Unknown { .. } => {}
            // ----- mode and page -----
            C::SelectCode(code) => {
                // the stream mode rule of `StreamMode::after`: SELECT CODE returns to alpha
                self.mode = Mode::Alpha;
                if !(0..=2).contains(code) {
                    self.not_modelled(kind, format!("code {code}"))?;
                }
            }
            C::Page => {
                self.erase();
                self.panel = None;
                self.mode = Mode::Alpha;
                self.move_to(home_position(&self.window));
            }
            C::EnterVectorMode => self.mode = Mode::Vector { dark: true },
            C::EnterMarkerMode => self.mode = Mode::Marker,
            C::EnterAlphaMode => self.mode = Mode::Alpha,
            C::VectorAddress(xy) => match self.mode {
                Mode::Vector { dark } => {
                    self.vector_address(*xy, dark);
                    self.mode = Mode::Vector { dark: false };
                }
                Mode::Marker => self.marker_at(*xy),
                Mode::Alpha => {
                    self.not_modelled(kind, "address in alpha mode, taken as a move".into())?;
                    self.move_to(*xy);
                }
            },
            C::AlphaText(bytes) => {
                if !self.dialog_enabled {
                    self.alpha_text_on_graphics(bytes);
                } else if bytes.iter().any(|b| b.is_ascii_graphic()) {
                    self.not_modelled(
                        kind,
                        format!(
                            "{} characters for the dialog area, not shown (it is not emulated; \
                             ENABLE DIALOG AREA 0 or --no-dialog draws them on the graphics)",
                            bytes.len()
                        ),
                    )?;
                }
            }
            C::EnableDialogArea(e) => self.dialog_enabled = *e != 0,
            // ----- dialog and set-up: no effect on the graphics picture -----
            C::SetDialogAreaVisibility(_)
            | C::SetDialogAreaLines(_)
            | C::ClearDialogScroll
            | C::SetFlaggingMode(_)
            | C::SetQueueSize(_)
            | C::SetIgnoreDeletes(_)
            | C::SetEcho(_)
            | C::SetBorderVisibility(_)
            | C::SetFixupLevel(_)
            | C::SetGinCursorColor(..)
            | C::SetBackgroundIndices(..)
            | C::DeleteSegment(_) => {}
            C::Cancel => {
                self.panel = None;
                self.mode = Mode::Alpha;
            }
            // Without segments, renewing or clearing the view leaves it erased.
            C::RenewView(_) | C::ClearView(_) => self.erase(),
            // ----- colour -----
            C::SetColorMode {
                coordinates,
                overlay: _,
                grey,
            } => {
                match ColorCoordinates::from_code(*coordinates) {
                    Some(c) => self.coordinates = c,
                    None => self.not_modelled(
                        kind,
                        format!("colour coordinates {coordinates} unknown, mode unchanged"),
                    )?,
                }
                match grey {
                    1 => self.grey_display = false,
                    2 => self.grey_display = true,
                    g => self.not_modelled(kind, format!("grey/colour flag {g} unknown"))?,
                }
            }
            C::SetSurfaceColorMap {
                surface: _,
                entries,
            } => {
                for e in entries {
                    self.set_color(e.index, e.c1, e.c2, e.c3)?;
                }
            }
            C::SetBackgroundColor(c1, c2, c3) => {
                self.colors[0] = self.coordinates.to_rgb8(*c1, *c2, *c3);
            }
            C::SetSurfaceDefinitions(planes) => {
                let total: i32 = planes.iter().map(|&p| i32::from(p)).sum();
                if planes.len() > 1 || total > MAX_BITS_PER_PIXEL as i32 {
                    self.not_modelled(
                        kind,
                        format!("surfaces {planes:?}: one 8-plane surface is modelled"),
                    )?;
                }
            }
            // ----- vectors, markers, panels, text -----
            C::SetWindow {
                lower_left,
                upper_right,
            } => {
                if lower_left.x >= upper_right.x || lower_left.y >= upper_right.y {
                    self.not_modelled(
                        kind,
                        format!("degenerate window {lower_left:?}–{upper_right:?}"),
                    )?;
                }
                self.window = Window {
                    lower_left: *lower_left,
                    upper_right: *upper_right,
                };
            }
            C::SetLineIndex(i) => self.line_index = self.index_param(kind, *i)?,
            C::SetLineStyle(s) => {
                if (0..=7).contains(s) {
                    self.line_style = *s as usize;
                } else {
                    self.not_modelled(kind, format!("style {s} outside 0..=7, drawn solid"))?;
                    self.line_style = 0;
                }
            }
            C::SetMarkerType(m) => {
                if (0..marker::MARKER_TYPES as i16).contains(m) {
                    self.marker_type = *m as usize;
                } else {
                    self.not_modelled(kind, format!("marker {m} outside 0..=10, drawn as a dot"))?;
                    self.marker_type = 0;
                }
            }
            C::Move(xy) => {
                if self.panel.is_some() {
                    let p = self.px(*xy);
                    if let Some(panel) = self.panel.as_mut() {
                        panel.begin_subpanel(p);
                    }
                    self.position = *xy;
                } else {
                    self.move_to(*xy);
                }
            }
            C::Draw(xy) => self.vector_address(*xy, false),
            C::DrawMarker(xy) => self.marker_at(*xy),
            C::BeginPanelBoundary {
                start,
                draw_boundary,
            } => {
                if !(0..=1).contains(draw_boundary) {
                    self.not_modelled(kind, format!("boundary flag {draw_boundary} taken as 1"))?;
                }
                let p = self.px(*start);
                match self.panel.as_mut() {
                    Some(panel) => panel.begin_subpanel(p),
                    None => self.panel = Some(Panel::new(p, *draw_boundary != 0)),
                }
                self.position = *start;
            }
            C::EndPanel => match self.panel.take() {
                Some(panel) => {
                    let index = match self.fill {
                        Fill::LineIndex => self.line_index,
                        Fill::Solid(i) => i,
                    };
                    panel.fill(&mut self.fb, index);
                    if panel.draw_boundary {
                        for (a, b) in panel.outline_edges() {
                            self.pen.restart();
                            self.pen
                                .segment(&mut self.fb, a, b, self.line_index, self.line_style);
                        }
                    }
                    self.pen.restart();
                }
                None => self.not_modelled(kind, "END PANEL without BEGIN PANEL BOUNDARY".into())?,
            },
            C::SetFillPattern(p) => {
                if *p <= 0 {
                    let i = self.index_param(kind, p.saturating_neg())?;
                    self.fill = Fill::Solid(i);
                } else {
                    self.not_modelled(
                        kind,
                        format!("pattern {p} not modelled, panels filled solid in the line index"),
                    )?;
                    self.fill = Fill::LineIndex;
                }
            }
            C::GraphicText(bytes) => {
                let origin = (f64::from(self.position.x), f64::from(self.position.y));
                let end = text::draw_text(
                    &mut self.fb,
                    &self.window,
                    origin,
                    &self.text_style,
                    self.text_index,
                    bytes,
                );
                let clamp = |v: f64| v.round().clamp(0.0, f64::from(Xy::MAX)) as u16;
                self.move_to(Xy::new(clamp(end.0), clamp(end.1)));
            }
            C::SetTextIndex(i) => self.text_index = self.index_param(kind, *i)?,
            C::SetGraphtextSize {
                width,
                height,
                spacing,
            } => {
                if *width < 0 || *height < 0 {
                    self.not_modelled(
                        kind,
                        format!("negative size {width}×{height}, magnitude used"),
                    )?;
                }
                self.text_style.width = f64::from(width.unsigned_abs());
                self.text_style.height = f64::from(height.unsigned_abs());
                self.text_style.spacing = f64::from(*spacing);
            }
            C::SetGraphtextRotation(r) => {
                let degrees = r.to_f64();
                if degrees.is_finite() {
                    self.text_style.rotation_degrees = degrees;
                } else {
                    self.not_modelled(kind, format!("rotation {r:?} is not finite, unchanged"))?;
                }
            }
            C::SetGraphtextPrecision(p) => {
                // 1 = string, 2 = stroke: both are drawn with the stroke font.
                if !(1..=2).contains(p) {
                    self.not_modelled(kind, format!("precision {p} unknown, stroke used"))?;
                }
            }
            C::SetGraphtextFont(f) => {
                if *f != 0 {
                    self.not_modelled(kind, format!("font {f}: the built-in stroke font is used"))?;
                }
            }
            C::SetCharacterPath(p) => {
                if *p != 0 {
                    self.not_modelled(kind, format!("path {p}: only normal (0) is modelled"))?;
                }
            }
            C::SetGraphicsAreaWritingMode(m) => {
                // 0 replace / 1 overstrike: identical for strokes and pixels we draw.
                if !(0..=1).contains(m) {
                    self.not_modelled(kind, format!("writing mode {m}: overstrike used"))?;
                }
            }
            // ----- pixel operations -----
            C::BeginPixelOperations {
                surface,
                alu_mode,
                bits_per_pixel,
            } => {
                self.pixel.surface = *surface;
                self.pixel.alu_mode = *alu_mode;
                if *alu_mode != ALU_REPLACE {
                    self.not_modelled(
                        kind,
                        format!("ALU mode {alu_mode}: painted as replace (11)"),
                    )?;
                }
                if (1..=MAX_BITS_PER_PIXEL as i16).contains(bits_per_pixel) {
                    self.pixel.bits_per_pixel = *bits_per_pixel as u32;
                } else {
                    self.not_modelled(
                        kind,
                        format!("bits per pixel {bits_per_pixel} outside 1..=8, 8 used"),
                    )?;
                    self.pixel.bits_per_pixel = MAX_BITS_PER_PIXEL;
                }
            }
            C::SetPixelViewport { first, second } => {
                self.pixel.set_viewport(
                    (i64::from(first.x), i64::from(first.y)),
                    (i64::from(second.x), i64::from(second.y)),
                );
            }
            C::SetPixelBeamPosition(xy) => self.pixel.set_beam(i64::from(xy.x), i64::from(xy.y)),
            C::RasterWrite {
                pixel_count,
                packed,
            } => {
                let count = usize::try_from(*pixel_count).unwrap_or(0);
                if *pixel_count < 0 {
                    self.not_modelled(kind, format!("negative pixel count {pixel_count}"))?;
                }
                let bpp = self.pixel.bits_per_pixel;
                let exact = BitsPerPixel::new(bpp as u8).map(|b| unpack_pixels(packed, count, b));
                match exact {
                    Some(Ok(values)) => self.pixel.paint_values(&mut self.fb, &values),
                    Some(Err(e)) => {
                        let (values, _) = unpack_raster(packed, bpp, count);
                        let painted = values.len();
                        self.pixel.paint_values(&mut self.fb, &values);
                        self.not_modelled(
                            kind,
                            format!("{e}; painted the {painted} pixels present"),
                        )?;
                    }
                    None => {}
                }
            }
            C::RunlengthWrite(codes) => {
                let Some(bpp) = BitsPerPixel::new(self.pixel.bits_per_pixel as u8) else {
                    return Ok(());
                };
                for &code in codes {
                    match split_runlength(code, bpp) {
                        Ok((len, index)) => {
                            self.pixel.paint_run(&mut self.fb, index, u64::from(len))
                        }
                        Err(e) => self.not_modelled(kind, format!("{e}; code skipped"))?,
                    }
                }
            }
        }
        Ok(())
    }
}
