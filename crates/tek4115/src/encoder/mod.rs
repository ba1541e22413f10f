//! The encoder: [`Command`]s to bytes on any [`io::Write`] (`docs/tek4100-protocol.md` §1–§6).
//!
//! [`Encoder::command`] writes exactly the command it is given. The high-level calls
//! ([`Encoder::move_to`], [`Encoder::draw_to`], [`Encoder::polyline`]) choose the commands: in
//! [`EncoderOptions::compact`] mode consecutive draws become one GS vector run
//! (`GS <start> <v1> <v2> … US`) whose addresses omit the bytes the terminal already holds
//! (§2.4), which is what makes vector streams small; in [`EncoderOptions::plain`] mode every
//! move is `ESC L F` and every draw `ESC L G` with all five xy bytes.
//!
//! What the encoder tracks, so that the [`crate::decoder`] reads back exactly the commands that
//! were written: the stream mode ([`StreamMode::after`]), the terminal's remembered xy bytes
//! ([`XyRegisters`]), the current position, and whether the last command was an
//! [`Command::Unknown`] (whose raw parameters would swallow following text).
//!
//! Byte omission policy ([`XyOmission`]): by default only *inside* vector runs, relative to the
//! previous address of the run (or of a run directly before it) — the spec's "safe encoder
//! policy" (§2.4), which does not depend on open question Q9 (whether the terminal shares the
//! remembered bytes between terminal-space and pixel-space parameters). [`XyOmission::Always`]
//! also omits in ESC-command parameters across commands, as gnuplot does \[C1\].

use std::io::{self, Write};

use crate::color_mode;
use crate::command::{ColorMapEntry, Command, StreamMode, Xy};
use crate::params::{
    self, EncodeError, FS, GS, US, XyRegisters, encode_char_array, encode_int, encode_int_array,
    encode_real, encode_xy, is_alpha_text, is_sync,
};
use crate::pixel::{ALU_REPLACE, PIXEL_SURFACE, SCENE_BITS_PER_PIXEL, viewport_corners};
use scene::{IndexedRaster, TEK4115_HEIGHT, TEK4115_WIDTH};

mod options;
mod raster;
#[cfg(test)]
mod tests;

pub use options::{ColorCoordinates, EncodeStats, EncoderOptions, RasterEncoding, XyOmission};
use raster::row_commands;

/// Writes 4100-series commands to `W` (module docs).
#[derive(Debug)]
pub struct Encoder<W: Write> {
    out: W,
    opts: EncoderOptions,
    buf: Vec<u8>,
    stats: EncodeStats,
    mode: StreamMode,
    /// The decoder's/terminal's remembered xy bytes, when known.
    regs: Option<XyRegisters>,
    /// The previous command was a vector address (or GS/FS after one): omission allowed.
    in_run: bool,
    /// A GS run opened by `draw_to` that the encoder must close.
    auto_run: bool,
    current: Option<Xy>,
    pending_move: Option<Xy>,
    after_unknown: bool,
}

impl<W: Write> Encoder<W> {
    /// An encoder writing to `out`. It assumes nothing about the terminal's state: the first
    /// address is sent in full.
    pub fn new(out: W, opts: EncoderOptions) -> Self {
        Self {
            out,
            opts,
            buf: Vec::with_capacity(256),
            stats: EncodeStats::default(),
            mode: StreamMode::Alpha,
            regs: None,
            in_run: false,
            auto_run: false,
            current: None,
            pending_move: None,
            after_unknown: false,
        }
    }

    /// The options in use.
    pub fn options(&self) -> &EncoderOptions {
        &self.opts
    }

    /// Bytes written so far.
    pub fn bytes_written(&self) -> u64 {
        self.stats.bytes
    }

    /// Counts so far.
    pub fn stats(&self) -> EncodeStats {
        self.stats
    }

    /// The stream mode after what has been written.
    pub fn mode(&self) -> StreamMode {
        self.mode
    }

    /// Write one command as exactly that command. A pending `move_to` is written first (as
    /// MOVE), and a vector run opened by `draw_to` is closed with US first unless `cmd` is
    /// itself a vector-mode element (GS/FS/US/vector address). Fails with an [`EncodeError`] on
    /// a command the wire format or the current mode cannot carry (nothing is written then), or
    /// when writing fails ([`EncodeError::Write`]).
    pub fn command(&mut self, cmd: &Command) -> Result<(), EncodeError> {
        self.flush_pending_move()?;
        if self.auto_run {
            if matches!(
                cmd,
                Command::VectorAddress(_)
                    | Command::EnterVectorMode
                    | Command::EnterMarkerMode
                    | Command::EnterAlphaMode
            ) {
                self.auto_run = false;
            } else {
                self.close_run()?;
            }
        }
        self.emit(cmd)
    }

    /// Set the current position without drawing. In compact mode this is lazy: a following
    /// `draw_to` starts a vector run there (GS + dark address); anything else writes a MOVE.
    pub fn move_to(&mut self, p: Xy) -> Result<(), EncodeError> {
        if self.opts.merge_draws {
            if self.auto_run && self.current == Some(p) {
                self.pending_move = None;
            } else {
                self.pending_move = Some(p);
            }
            Ok(())
        } else {
            self.command(&Command::Move(p))
        }
    }

    /// Draw a line from the current position to `p` in the current line index and style.
    /// Compact mode extends (or opens) a GS vector run; plain mode writes DRAW. With no known
    /// current position (start of stream, after PAGE or text) it writes DRAW, which draws from
    /// wherever the terminal's position is.
    pub fn draw_to(&mut self, p: Xy) -> Result<(), EncodeError> {
        if !self.opts.merge_draws {
            return self.command(&Command::Draw(p));
        }
        if self.auto_run && self.pending_move.is_none() {
            return self.emit(&Command::VectorAddress(p));
        }
        let start = self.pending_move.take().or(self.current);
        match start {
            Some(s) => {
                if !self.auto_run && self.mode != StreamMode::Alpha {
                    // a run the caller opened: leave it properly before starting ours
                    self.emit(&Command::EnterAlphaMode)?;
                }
                self.emit(&Command::EnterVectorMode)?;
                self.emit(&Command::VectorAddress(s))?;
                self.emit(&Command::VectorAddress(p))?;
                self.auto_run = true;
                Ok(())
            }
            None => self.command(&Command::Draw(p)),
        }
    }

    /// Draw a connected polyline: move to the first point, draw to each following one.
    pub fn polyline(&mut self, points: &[Xy]) -> Result<(), EncodeError> {
        let Some((first, rest)) = points.split_first() else {
            return Ok(());
        };
        self.move_to(*first)?;
        for &p in rest {
            self.draw_to(p)?;
        }
        Ok(())
    }

    /// The SET COLOR MODE command matching [`EncoderOptions::color_coordinates`]
    /// (opaque overlay, colour).
    pub fn color_mode_command(&self) -> Command {
        Command::SetColorMode {
            coordinates: self.opts.color_coordinates.code(),
            overlay: color_mode::OVERLAY_OPAQUE,
            grey: color_mode::COLOR_NOT_GREY,
        }
    }

    /// Program surface 1's colour map with every entry of `map`, in the options' colour
    /// coordinates (the stream must have selected them with [`Self::color_mode_command`]),
    /// [`EncoderOptions::color_map_entries_per_command`] quadruples per SET SURFACE COLOR MAP.
    pub fn program_color_map(&mut self, map: &scene::ColorMap) -> Result<(), EncodeError> {
        let code = self.opts.color_coordinates.code();
        let entries: Vec<ColorMapEntry> = map
            .entries()
            .iter()
            .enumerate()
            .map(|(i, &rgb)| {
                let (c1, c2, c3) =
                    color_mode::components(code, rgb).ok_or(EncodeError::ColorCoordinates {
                        index: i,
                        coordinates: code,
                    })?;
                Ok(ColorMapEntry {
                    index: i16::try_from(i).map_err(|_| EncodeError::ColorIndex(i))?,
                    c1,
                    c2,
                    c3,
                })
            })
            .collect::<Result<_, EncodeError>>()?;
        for chunk in entries.chunks(self.opts.color_map_entries_per_command.max(1)) {
            self.command(&Command::SetSurfaceColorMap {
                surface: 1,
                entries: chunk.to_vec(),
            })?;
        }
        Ok(())
    }

    /// Paint an indexed raster into a pixel viewport (§6 recipes, conventions of
    /// [`crate::pixel`]): BEGIN PIXEL OPERATIONS (surface [`PIXEL_SURFACE`], ALU replace,
    /// [`SCENE_BITS_PER_PIXEL`]), SET PIXEL VIEWPORT (upper-left, lower-right) around the part of
    /// the raster that lies on the 1280×1024 screen, then the screen rows top to bottom as
    /// `encoding` chooses. Each element covers `pixel_size × pixel_size` pixels. A raster
    /// entirely off screen writes nothing.
    pub fn paint_raster(
        &mut self,
        raster: &IndexedRaster,
        encoding: RasterEncoding,
    ) -> Result<(), EncodeError> {
        let s = u64::from(raster.pixel_size.max(1));
        let left = u64::from(raster.left);
        let bottom = u64::from(raster.bottom);
        let right_excl = (left + u64::from(raster.width) * s).min(u64::from(TEK4115_WIDTH));
        let top_excl = (bottom + u64::from(raster.height) * s).min(u64::from(TEK4115_HEIGHT));
        if raster.pixels.len() as u64 != u64::from(raster.width) * u64::from(raster.height) {
            return Err(EncodeError::InvalidRaster {
                width: raster.width,
                height: raster.height,
                pixels: raster.pixels.len(),
            });
        }
        if left >= right_excl || bottom >= top_excl {
            return Ok(()); // entirely off screen: nothing to paint (documented above)
        }
        let (vis_w, vis_h) = ((right_excl - left) as u32, (top_excl - bottom) as u32);
        let (ul, lr) = viewport_corners(raster.left, raster.bottom, vis_w, vis_h).ok_or(
            EncodeError::RasterNotAddressable {
                left: raster.left,
                bottom: raster.bottom,
            },
        )?;
        let bpp = SCENE_BITS_PER_PIXEL;
        self.command(&Command::BeginPixelOperations {
            surface: PIXEL_SURFACE,
            alu_mode: ALU_REPLACE,
            bits_per_pixel: i16::from(bpp.get()),
        })?;
        self.command(&Command::SetPixelViewport {
            first: ul,
            second: lr,
        })?;
        // the raster's top screen row (exclusive bound of the full raster, clipped or not)
        let raster_top_excl = bottom + u64::from(raster.height) * s;
        let mut row_px: Vec<u8> = Vec::with_capacity(vis_w as usize);
        let mut cached: Option<(u64, Vec<Command>)> = None;
        for y in (bottom..top_excl).rev() {
            let elem_row = (raster_top_excl - 1 - y) / s;
            if cached.as_ref().map(|c| c.0) != Some(elem_row) {
                let src = raster.row(elem_row as u32);
                row_px.clear();
                // each element repeated pixel_size times, cut at the visible width
                for &v in src {
                    let room = vis_w as usize - row_px.len();
                    if room == 0 {
                        break;
                    }
                    row_px.extend(std::iter::repeat_n(v, (s as usize).min(room)));
                }
                let cmds = row_commands(&row_px, s, encoding)?;
                cached = Some((elem_row, cmds));
            }
            if let Some((_, cmds)) = &cached {
                for c in cmds {
                    self.command(c)?;
                }
            }
        }
        Ok(())
    }

    /// Close an open vector run, write a pending move, flush and return the writer.
    pub fn finish(self) -> Result<W, EncodeError> {
        self.finish_with_stats().map(|(w, _)| w)
    }

    /// [`Self::finish`], also returning the final counts.
    pub fn finish_with_stats(mut self) -> Result<(W, EncodeStats), EncodeError> {
        self.flush_pending_move()?;
        if self.auto_run {
            self.close_run()?;
        }
        self.out.flush()?;
        Ok((self.out, self.stats))
    }

    fn flush_pending_move(&mut self) -> Result<(), EncodeError> {
        if let Some(p) = self.pending_move.take() {
            if self.auto_run {
                self.close_run()?;
            }
            self.emit(&Command::Move(p))?;
        }
        Ok(())
    }

    fn close_run(&mut self) -> Result<(), EncodeError> {
        self.auto_run = false;
        self.emit(&Command::EnterAlphaMode)
    }

    /// Encode `cmd` into the scratch buffer, write it, update the tracked state.
    fn emit(&mut self, cmd: &Command) -> Result<(), EncodeError> {
        self.buf.clear();
        let regs = self.encode_into(cmd)?;
        self.out.write_all(&self.buf)?;
        self.stats.bytes += self.buf.len() as u64;
        self.stats.commands += 1;
        match cmd {
            Command::RasterWrite { pixel_count, .. } => {
                self.stats.raster_commands += 1;
                self.stats.raster_pixels += u64::from(pixel_count.max(&0).unsigned_abs());
            }
            Command::RunlengthWrite(codes) => {
                self.stats.raster_commands += 1;
                self.stats.raster_pixels += codes
                    .iter()
                    .map(|&c| u64::from(c.max(0) as u16 >> SCENE_BITS_PER_PIXEL.get()))
                    .sum::<u64>();
            }
            Command::Move(_) | Command::Draw(_) | Command::DrawMarker(_) => {
                self.stats.vector_commands += 1
            }
            Command::VectorAddress(_) => self.stats.vector_commands += 1,
            _ => {}
        }
        // state after the command
        self.regs = regs;
        self.in_run = match cmd {
            Command::VectorAddress(_) => true,
            Command::EnterVectorMode | Command::EnterMarkerMode => self.in_run,
            _ => false,
        };
        self.mode = self.mode.after(cmd);
        self.after_unknown = matches!(cmd, Command::Unknown { .. });
        self.current = match cmd {
            Command::Move(p)
            | Command::Draw(p)
            | Command::DrawMarker(p)
            | Command::VectorAddress(p) => Some(*p),
            Command::BeginPanelBoundary { start, .. } => Some(*start),
            Command::Page
            | Command::SelectCode(_)
            | Command::GraphicText(_)
            | Command::AlphaText(_)
            | Command::SetWindow { .. }
            | Command::Unknown { .. } => None,
            _ => self.current,
        };
        Ok(())
    }

    /// Append `cmd`'s bytes to `self.buf`; returns the xy registers after it.
    fn encode_into(&mut self, cmd: &Command) -> Result<Option<XyRegisters>, EncodeError> {
        let mut regs = self.regs;
        match cmd {
            Command::EnterVectorMode => self.buf.push(GS),
            Command::EnterMarkerMode => self.buf.push(FS),
            Command::EnterAlphaMode => self.buf.push(US),
            Command::EnterIncrementalPlotMode => self.buf.push(params::RS),
            Command::IncrementalPlot(b) => {
                if self.mode != StreamMode::Incremental {
                    return Err(EncodeError::IncrementalOutsideIncrementalMode);
                }
                if !crate::decoder::is_incremental_byte(*b) {
                    return Err(EncodeError::InvalidIncrementalByte(*b));
                }
                self.buf.push(*b);
            }
            Command::Select4014CharacterSize(n) => {
                let n = code_4014("SELECT 4014 CHARACTER SIZE", *n, 3)?;
                self.buf.extend_from_slice(&[params::ESC, b'8' + n]);
            }
            Command::Select4014LineStyle(n) => {
                let n = code_4014("SELECT 4014 LINE STYLE", *n, 23)?;
                self.buf.extend_from_slice(&[params::ESC, 0x60 + n]);
            }
            Command::AnsiSequence(bytes) => {
                if !matches!(bytes.first(), Some(b'[' | b']' | b'P')) {
                    return Err(EncodeError::InvalidAnsiSequence(bytes.clone()));
                }
                self.buf.push(params::ESC);
                self.buf.extend_from_slice(bytes);
            }
            Command::VectorAddress(p) => {
                if self.after_unknown {
                    return Err(EncodeError::AfterUnknown("VECTOR ADDRESS"));
                }
                if !self.mode.takes_addresses() {
                    return Err(EncodeError::AddressOutsideVectorMode);
                }
                let omit = match self.opts.xy_omission {
                    XyOmission::Never => false,
                    XyOmission::WithinVectorRuns => self.in_run,
                    XyOmission::Always => true,
                };
                let prev = if omit { regs.as_ref() } else { None };
                regs = Some(encode_xy(*p, prev, &mut self.buf)?);
            }
            Command::AlphaText(t) => {
                if self.after_unknown {
                    return Err(EncodeError::AfterUnknown("ALPHA TEXT"));
                }
                if self.mode != StreamMode::Alpha {
                    return Err(EncodeError::TextOutsideAlphaMode);
                }
                if t.is_empty() {
                    return Err(EncodeError::EmptyAlphaText);
                }
                if let Some((index, &byte)) =
                    t.iter().enumerate().find(|(_, b)| !is_alpha_text(**b))
                {
                    return Err(EncodeError::InvalidAlphaText { index, byte });
                }
                self.buf.extend_from_slice(t);
            }
            Command::Unknown { opcode, params } => {
                if let Some(&b) = opcode.iter().chain(params.iter()).find(|b| is_sync(**b)) {
                    return Err(EncodeError::SyncInUnknown(b));
                }
                self.buf.push(params::ESC);
                self.buf.extend_from_slice(opcode);
                self.buf.extend_from_slice(params);
                // its parameters may have changed the terminal's registers
                regs = None;
            }
            other => {
                let Some(info) = other.opcode_info() else {
                    return Ok(regs);
                };
                self.buf.push(params::ESC);
                self.buf.extend_from_slice(info.opcode);
                let omit = self.opts.xy_omission == XyOmission::Always;
                for p in other.to_params() {
                    match p {
                        crate::opcode::ParamValue::Int(v) => encode_int(v, &mut self.buf)?,
                        crate::opcode::ParamValue::Real(r) => encode_real(r, &mut self.buf)?,
                        crate::opcode::ParamValue::Xy(xy) => {
                            let prev = if omit { regs.as_ref() } else { None };
                            regs = Some(encode_xy(xy, prev, &mut self.buf)?);
                        }
                        crate::opcode::ParamValue::IntArray(a) => {
                            encode_int_array(&a, &mut self.buf)?
                        }
                        crate::opcode::ParamValue::CharArray(c) => {
                            encode_char_array(&c, &mut self.buf)?
                        }
                    }
                }
            }
        }
        Ok(regs)
    }
}

/// A 4014 single-character escape's code, checked against its largest value.
fn code_4014(command: &'static str, value: u8, max: u8) -> Result<u8, EncodeError> {
    if value > max {
        return Err(EncodeError::Invalid4014Code {
            command,
            value,
            max,
        });
    }
    Ok(value)
}

/// Bytes an ESC command takes with all parameters in full (no omission), or why it cannot be
/// encoded.
pub fn encoded_len(cmd: &Command) -> Result<usize, EncodeError> {
    let mut e = Encoder::new(io::sink(), EncoderOptions::plain());
    // a vector address needs vector mode to be encodable
    if matches!(cmd, Command::VectorAddress(_)) {
        e.mode = StreamMode::Vector;
    }
    e.encode_into(cmd)?;
    Ok(e.buf.len())
}
