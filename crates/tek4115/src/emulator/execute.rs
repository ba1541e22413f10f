//! [`Emulator::execute`]: one command, dispatched by concern to a small method each — stream
//! modes and page, terminal set-up, colour, vectors and markers, panels and fill, text, pixel
//! operations here; the dialog area (`dialog.rs`), fill-pattern definitions
//! (`fill_pattern.rs`), the 4014 commands (`tek4014.rs`), segments and views (`retained.rs`)
//! beside their state. Every method counts what it cannot model (`not_modelled`), so nothing is
//! dropped silently.
//!
//! Around the dispatch [`Emulator::execute`] keeps the 4010/4014 rule (the first 4100-series
//! command ends it) and records the graphics commands of an open segment.

use super::colour::ColorCoordinates;
use super::framebuffer::ClipRect;
use super::panel::Panel;
use super::pixel_ops::{ALU_REPLACE, MAX_BITS_PER_PIXEL, unpack_raster};
use super::segments::is_retained;
use super::summary::{Note, ansi_kind, command_kind};
use super::{Emulator, EmulatorError, Fill, Mode, home_position, marker};
use crate::pixel::{BitsPerPixel, split_runlength, unpack_pixels};
use crate::{Command, Window, Xy};

/// Shorthand for the result of a command.
pub(super) type Done = Result<(), EmulatorError>;

/// A clip rectangle no pixel is inside: the graphics of an invisible open segment.
const NOWHERE: ClipRect = ClipRect {
    left: 0,
    bottom: 0,
    right: -1,
    top: -1,
};

impl Emulator {
    /// Execute one command.
    pub fn execute(&mut self, command: &Command) -> Done {
        if command.is_4100_series() {
            self.seen_4100 = true;
        }
        if let Command::Unknown { opcode, params } = command {
            return self.unknown(opcode, params);
        }
        let kind = command_kind(command);
        *self.summary.by_kind.entry(kind.to_string()).or_default() += 1;
        let open = self
            .segments
            .open_segment()
            .map(|s| (s.look.visible, s.transform()));
        let Some((visible, transform)) = open.filter(|_| is_retained(command)) else {
            return self.dispatch(kind, command);
        };
        // inside an open segment: drawn through its transform (nowhere if it is invisible) and
        // kept, alpha text only if it goes on the graphics
        let keep = !matches!(command, Command::AlphaText(_)) || self.alpha_text_on_graphics_now();
        let clip = self.fb.clip();
        if !visible {
            self.fb.set_clip(NOWHERE);
        }
        self.transform = Some(transform);
        let done = self.dispatch(kind, command);
        self.transform = None;
        self.fb.set_clip(clip);
        if keep && let Some(s) = self.segments.open_mut() {
            s.commands.push(command.clone());
        }
        done
    }

    /// Execute one command by its concern (no counting, no recording: segment replays come
    /// here directly).
    pub(super) fn dispatch(&mut self, kind: &str, command: &Command) -> Done {
        use Command as C;
        match command {
            C::SelectCode(_)
            | C::Page
            | C::EnterVectorMode
            | C::EnterMarkerMode
            | C::EnterAlphaMode
            | C::EnterIncrementalPlotMode
            | C::VectorAddress(_)
            | C::IncrementalPlot(_)
            | C::AlphaText(_)
            | C::Cancel
            | C::ClearView(_) => self.mode_command(kind, command),
            C::Select4014CharacterSize(n) => {
                self.char_size = usize::from(*n).min(3);
                Ok(())
            }
            C::Select4014LineStyle(code) => self.line_style_4014(kind, *code),
            C::HardCopy | C::EnterGinMode | C::StatusEnquiry | C::EndTekMode => {
                self.ignored(format!("{kind} (no effect on the screen)"));
                Ok(())
            }
            C::AnsiSequence(bytes) => {
                self.ignored(ansi_kind(bytes));
                Ok(())
            }
            C::EnableDialogArea(_)
            | C::SetDialogAreaVisibility(_)
            | C::SetDialogAreaLines(_)
            | C::SetDialogAreaChars(_)
            | C::SetDialogAreaIndex { .. }
            | C::SetDialogAreaColorMap(_)
            | C::ClearDialogScroll => self.dialog_command(kind, command),
            C::BeginSegment(_)
            | C::EndSegment
            | C::SetPivotPoint(_)
            | C::SetSegmentPosition { .. }
            | C::SetSegmentImageTransform { .. }
            | C::SetSegmentVisibility { .. }
            | C::SetSegmentHighlighting { .. }
            | C::SetSegmentPriority { .. }
            | C::SetSegmentDetectability { .. }
            | C::SetSegmentWritingMode { .. }
            | C::RenameSegment { .. }
            | C::DeleteSegment(_)
            | C::RenewView(_) => self.segment_command(kind, command),
            C::SelectView(_) | C::SetViewport { .. } | C::SetViewAttributes { .. } => {
                self.view_command(kind, command)
            }
            C::BeginFillPattern { .. } | C::EndFillPattern => self.pattern_command(kind, command),
            C::SetFlaggingMode(_)
            | C::SetQueueSize(_)
            | C::SetIgnoreDeletes(_)
            | C::SetEcho(_)
            | C::SetBorderVisibility(_)
            | C::SetFixupLevel(_)
            | C::SetGinCursorColor(..)
            | C::SetBackgroundIndices(..) => Ok(()),
            C::SetColorMode { .. }
            | C::SetSurfaceColorMap { .. }
            | C::SetBackgroundColor(..)
            | C::SetSurfaceDefinitions(_) => self.colour_command(kind, command),
            C::SetWindow { .. }
            | C::SetLineIndex(_)
            | C::SetLineStyle(_)
            | C::SetMarkerType(_)
            | C::Move(_)
            | C::Draw(_)
            | C::DrawMarker(_) => self.vector_command(kind, command),
            C::BeginPanelBoundary { .. } | C::EndPanel | C::SetFillPattern(_) => {
                self.panel_command(kind, command)
            }
            C::GraphicText(_)
            | C::SetTextIndex(_)
            | C::SetGraphtextSize { .. }
            | C::SetGraphtextRotation(_)
            | C::SetGraphtextPrecision(_)
            | C::SetGraphtextFont(_)
            | C::SetCharacterPath(_)
            | C::SetGraphicsAreaWritingMode(_) => self.text_command(kind, command),
            C::BeginPixelOperations { .. }
            | C::SetPixelViewport { .. }
            | C::SetPixelBeamPosition(_)
            | C::RasterWrite { .. }
            | C::RunlengthWrite(_) => self.pixel_command(kind, command),
            C::Unknown { .. } => Ok(()),
        }
    }

    /// An opcode we do not decode, or a modelled command cut short by ESC/GS/US/FS (gnuplot's
    /// `ESC M C B 7 C ;`): counted as unknown by its opcode.
    fn unknown(&mut self, opcode: &[u8], params: &[u8]) -> Done {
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
        Ok(())
    }

    /// SELECT CODE, PAGE, GS/FS/US, addresses and text outside ESC commands, CANCEL, view
    /// clears.
    fn mode_command(&mut self, kind: &str, command: &Command) -> Done {
        use Command as C;
        match command {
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
            C::EnterIncrementalPlotMode => {
                self.mode = Mode::Incremental;
                self.pen_down = false;
            }
            C::IncrementalPlot(b) => {
                if self.mode == Mode::Incremental {
                    self.incremental_byte(*b);
                } else {
                    self.not_modelled(kind, "outside incremental plot mode, ignored".into())?;
                }
            }
            C::VectorAddress(xy) => match self.mode {
                Mode::Vector { dark } => {
                    self.vector_address(*xy, dark);
                    self.mode = Mode::Vector { dark: false };
                }
                Mode::Marker => self.marker_at(*xy),
                Mode::Alpha | Mode::Incremental => {
                    self.not_modelled(kind, "address in alpha mode, taken as a move".into())?;
                    self.move_to(*xy);
                }
            },
            C::AlphaText(bytes) => {
                if self.alpha_text_on_graphics_now() {
                    self.alpha_text_on_graphics(bytes);
                } else {
                    self.dialog.write(bytes);
                }
            }
            C::Cancel => {
                self.panel = None;
                self.mode = Mode::Alpha;
            }
            // CLEAR VIEW (gnuplot's init) erases the screen; no segment is redrawn
            C::ClearView(_) => self.erase(),
            _ => {}
        }
        Ok(())
    }

    /// SET COLOR MODE, the colour map, the background colour, surfaces.
    fn colour_command(&mut self, kind: &str, command: &Command) -> Done {
        use Command as C;
        match command {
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
            _ => {}
        }
        Ok(())
    }

    fn set_color(&mut self, index: i16, c1: i16, c2: i16, c3: i16) -> Done {
        let i = self.index_param("SET SURFACE COLOR MAP", index)?;
        self.colors[usize::from(i)] = self.coordinates.to_rgb8(c1, c2, c3);
        Ok(())
    }

    /// SET WINDOW, line and marker attributes, MOVE, DRAW, DRAW MARKER.
    fn vector_command(&mut self, kind: &str, command: &Command) -> Done {
        use Command as C;
        match command {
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
                self.views.current_mut().window = self.window;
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
            _ => {}
        }
        Ok(())
    }

    /// BEGIN PANEL BOUNDARY, END PANEL, SET FILL PATTERN.
    fn panel_command(&mut self, kind: &str, command: &Command) -> Done {
        use Command as C;
        match command {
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
                Some(panel) => self.fill_panel(&panel),
                None => self.not_modelled(kind, "END PANEL without BEGIN PANEL BOUNDARY".into())?,
            },
            C::SetFillPattern(p) => {
                if *p <= 0 {
                    let i = self.index_param(kind, p.saturating_neg())?;
                    self.fill = Fill::Solid(i);
                } else if self.patterns.contains_key(p) {
                    self.fill = Fill::Pattern(*p);
                } else {
                    self.not_modelled(
                        kind,
                        format!(
                            "pattern {p} not defined (BEGIN FILL PATTERN), panels filled solid \
                             in the line index"
                        ),
                    )?;
                    self.fill = Fill::LineIndex;
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// END PANEL: fill by the current fill, then the outline if the panel asked for one.
    fn fill_panel(&mut self, panel: &Panel) {
        match self.fill {
            Fill::LineIndex => panel.fill(&mut self.fb, self.line_index),
            Fill::Solid(i) => panel.fill(&mut self.fb, i),
            Fill::Pattern(n) => {
                if let Some(pattern) = self.patterns.get(&n) {
                    let fb = &mut self.fb;
                    panel.fill_with(|x0, x1, y| {
                        for x in x0..=x1 {
                            fb.put(x, y, pattern.at(x, y));
                        }
                    });
                }
            }
        }
        if panel.draw_boundary {
            for (a, b) in panel.outline_edges() {
                self.pen.restart();
                self.pen
                    .segment(&mut self.fb, a, b, self.line_index, self.line_style);
            }
        }
        self.pen.restart();
    }

    /// GRAPHIC TEXT and the graphtext attributes.
    fn text_command(&mut self, kind: &str, command: &Command) -> Done {
        use Command as C;
        match command {
            C::GraphicText(bytes) => {
                let origin = (f64::from(self.position.x), f64::from(self.position.y));
                let mapping = self.mapping();
                let end = super::text::draw_text(
                    &mut self.fb,
                    |x, y| mapping.to_pixel(x, y),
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
            // 1 = string, 2 = stroke: both are drawn with the stroke font.
            C::SetGraphtextPrecision(p) if !(1..=2).contains(p) => {
                self.not_modelled(kind, format!("precision {p} unknown, stroke used"))?;
            }
            C::SetGraphtextFont(f) if *f != 0 => {
                self.not_modelled(kind, format!("font {f}: the built-in stroke font is used"))?;
            }
            C::SetCharacterPath(p) if *p != 0 => {
                self.not_modelled(kind, format!("path {p}: only normal (0) is modelled"))?;
            }
            // 0 replace / 1 overstrike: identical for strokes and pixels we draw.
            C::SetGraphicsAreaWritingMode(m) if !(0..=1).contains(m) => {
                self.not_modelled(kind, format!("writing mode {m}: overstrike used"))?;
            }
            _ => {}
        }
        Ok(())
    }

    /// BEGIN PIXEL OPERATIONS, the pixel viewport and beam, RASTER WRITE, RUNLENGTH WRITE.
    fn pixel_command(&mut self, kind: &str, command: &Command) -> Done {
        use Command as C;
        match command {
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
            } => self.raster_write(kind, *pixel_count, packed)?,
            C::RunlengthWrite(codes) => self.runlength_write(kind, codes)?,
            _ => {}
        }
        Ok(())
    }

    /// RASTER WRITE: unpack at the current bits per pixel; a short or damaged array paints the
    /// pixels it holds and is reported.
    fn raster_write(&mut self, kind: &str, pixel_count: i16, packed: &[u8]) -> Done {
        let count = usize::try_from(pixel_count).unwrap_or(0);
        if pixel_count < 0 {
            self.not_modelled(kind, format!("negative pixel count {pixel_count}"))?;
        }
        let bpp = self.pixel.bits_per_pixel;
        let exact = BitsPerPixel::new(bpp as u8).map(|b| unpack_pixels(packed, count, b));
        match exact {
            Some(Ok(values)) => self.paint_values(&values),
            Some(Err(e)) => {
                let (values, _) = unpack_raster(packed, bpp, count);
                let painted = values.len();
                self.paint_values(&values);
                self.not_modelled(kind, format!("{e}; painted the {painted} pixels present"))?;
            }
            None => {}
        }
        Ok(())
    }

    /// RUNLENGTH WRITE: `code = length · 2^bpp + index`; a code that does not split is skipped
    /// and reported.
    fn runlength_write(&mut self, kind: &str, codes: &[i16]) -> Done {
        let Some(bpp) = BitsPerPixel::new(self.pixel.bits_per_pixel as u8) else {
            return Ok(());
        };
        for &code in codes {
            match split_runlength(code, bpp) {
                Ok((len, index)) => match self.defining_pattern.as_mut() {
                    Some(d) => d.push(std::iter::repeat_n(index, usize::from(len))),
                    None => self.pixel.paint_run(&mut self.fb, index, u64::from(len)),
                },
                Err(e) => self.not_modelled(kind, format!("{e}; code skipped"))?,
            }
        }
        Ok(())
    }

    /// Pixel values at the beam, or into the fill pattern being defined.
    fn paint_values(&mut self, values: &[u8]) {
        match self.defining_pattern.as_mut() {
            Some(d) => d.push(values.iter().copied()),
            None => self.pixel.paint_values(&mut self.fb, values),
        }
    }
}
