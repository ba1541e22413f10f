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
use crate::pixel::{
    self, ALU_REPLACE, PIXEL_SURFACE, SCENE_BITS_PER_PIXEL, pack_pixels, runlength_code,
    viewport_corners,
};
use scene::{IndexedRaster, TEK4115_HEIGHT, TEK4115_WIDTH};

/// When the encoder may leave out xy bytes the terminal already holds (§2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum XyOmission {
    /// Always send all five bytes.
    Never,
    /// Omit only in vector-mode addresses that follow another vector-mode address with no ESC
    /// command, alpha text or US in between (the spec's safe policy; default).
    WithinVectorRuns,
    /// Omit wherever the registers are known, also in ESC-command parameters (gnuplot's
    /// practice, tested by GP on real terminals \[C1\]; depends on Q9 for pixel parameters).
    Always,
}

/// The colour coordinates the encoder programs colour maps in (see [`crate::color_mode`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColorCoordinates {
    /// RGB 0..100 percent, SET COLOR MODE code 1 (confirmed, default; 101 levels per component).
    RgbPercent,
    /// Machine RGB 0..255, SET COLOR MODE code 4 (inferred; exact 8-bit levels).
    MachineRgb,
}

impl ColorCoordinates {
    /// The SET COLOR MODE coordinates code.
    pub fn code(self) -> i16 {
        match self {
            ColorCoordinates::RgbPercent => color_mode::RGB_PERCENT,
            ColorCoordinates::MachineRgb => color_mode::MACHINE_RGB,
        }
    }
}

/// Encoder behaviour. Build with [`EncoderOptions::compact`] (the default) or
/// [`EncoderOptions::plain`] and adjust fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct EncoderOptions {
    /// Where xy bytes may be omitted.
    pub xy_omission: XyOmission,
    /// `draw_to`/`polyline` merge consecutive draws into GS vector runs (else `ESC L G` each).
    pub merge_draws: bool,
    /// Colour coordinates for [`Encoder::program_color_map`] and [`Encoder::color_mode_command`].
    pub color_coordinates: ColorCoordinates,
    /// Quadruples per SET SURFACE COLOR MAP command (at least 1). The drivers seen send one per
    /// command \[C2\]; that a long array is accepted in one command is inferred (the parameter is
    /// an ordinary integer array).
    pub color_map_entries_per_command: usize,
}

impl EncoderOptions {
    /// Never omits a byte, never merges: one command per move/draw, five bytes per address,
    /// one colour-map entry per command. Maximally compatible, for debugging and comparisons.
    pub const fn plain() -> Self {
        Self {
            xy_omission: XyOmission::Never,
            merge_draws: false,
            color_coordinates: ColorCoordinates::RgbPercent,
            color_map_entries_per_command: 1,
        }
    }

    /// The default: GS vector runs with byte omission inside runs, the whole colour map in one
    /// command, RGB percent colours.
    pub const fn compact() -> Self {
        Self {
            xy_omission: XyOmission::WithinVectorRuns,
            merge_draws: true,
            color_coordinates: ColorCoordinates::RgbPercent,
            color_map_entries_per_command: scene::MAX_COLORS,
        }
    }
}

impl Default for EncoderOptions {
    fn default() -> Self {
        Self::compact()
    }
}

/// How [`Encoder::paint_raster`] sends pixel rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum RasterEncoding {
    /// Per raster row, whichever of RASTER WRITE and RUNLENGTH WRITE (maximal runs) is fewer
    /// bytes (ties go to RUNLENGTH WRITE).
    #[default]
    Auto,
    /// RUNLENGTH WRITE only. `max_runs_per_command: None` sends each screen row as one command
    /// of maximal runs (equal neighbours merged). `Some(n)` reproduces the report's scheme
    /// (Ch. 3.2, "50 display units at a time"): every raster *element* becomes its own run of
    /// `pixel_size` pixels (neighbours are not merged) and each command carries at most `n`
    /// runs; each element row is sent `pixel_size` times.
    Runlength {
        /// Runs per command (`None` = one command per row, maximal runs).
        max_runs_per_command: Option<usize>,
    },
    /// RASTER WRITE only, one command per screen row.
    RasterWrite,
}

/// Counts of what an encoder wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct EncodeStats {
    /// Bytes written.
    pub bytes: u64,
    /// Commands written (each ESC command, mode byte, vector address and text run is one).
    pub commands: u64,
    /// RASTER WRITE and RUNLENGTH WRITE commands.
    pub raster_commands: u64,
    /// MOVE, DRAW, DRAW MARKER commands and vector-mode addresses.
    pub vector_commands: u64,
    /// Screen pixels painted by raster commands.
    pub raster_pixels: u64,
}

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
                if self.mode.takes_addresses() {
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

/// The RUNLENGTH WRITE codes of `(length, colour)` runs; a run the format cannot carry is an
/// error (never left out of the row).
fn runlength_codes(runs: &[(u16, u8)], bpp: pixel::BitsPerPixel) -> Result<Vec<i16>, EncodeError> {
    runs.iter()
        .map(|&(len, c)| Ok(runlength_code(u32::from(len), c, bpp)?))
        .collect()
}

/// The commands for one screen row of pixel values (`pixel_size` = pixels per raster element,
/// used by the report's runlength scheme).
fn row_commands(
    row: &[u8],
    pixel_size: u64,
    encoding: RasterEncoding,
) -> Result<Vec<Command>, EncodeError> {
    let bpp = SCENE_BITS_PER_PIXEL;
    let count = i16::try_from(row.len()).map_err(|_| EncodeError::ArrayTooLong(row.len()))?;
    let raster_write = || Command::RasterWrite {
        pixel_count: count,
        packed: pack_pixels(row, bpp),
    };
    let codes_of = |runs: &[(u16, u8)]| runlength_codes(runs, bpp);
    Ok(match encoding {
        RasterEncoding::RasterWrite => vec![raster_write()],
        RasterEncoding::Runlength {
            max_runs_per_command: None,
        } => vec![Command::RunlengthWrite(codes_of(&pixel::runs(row, bpp))?)],
        RasterEncoding::Runlength {
            max_runs_per_command: Some(n),
        } => {
            // one run per element: the row's pixels in pieces of `pixel_size`, each split at
            // the maximum run length (only matters for pixel_size > 127)
            let max = u64::from(pixel::max_run_length(bpp));
            let mut runs = Vec::new();
            for chunk in row.chunks(pixel_size.max(1) as usize) {
                let mut left = chunk.len() as u64;
                while left > 0 {
                    let l = left.min(max);
                    runs.push((l as u16, chunk[0]));
                    left -= l;
                }
            }
            codes_of(&runs)?
                .chunks(n.max(1))
                .map(|c| Command::RunlengthWrite(c.to_vec()))
                .collect()
        }
        RasterEncoding::Auto => {
            // sizes by arithmetic (ESC + 2 opcode bytes + parameters), build only the winner
            let codes = codes_of(&pixel::runs(row, bpp))?;
            let chars = pixel::packed_len(row.len(), bpp);
            let rl_len = 3
                + params::int_len(codes.len() as i16)
                + codes.iter().map(|&c| params::int_len(c)).sum::<usize>();
            let rp_len = 3 + params::int_len(count) + params::int_len(chars as i16) + chars;
            if rl_len <= rp_len {
                vec![Command::RunlengthWrite(codes)]
            } else {
                vec![raster_write()]
            }
        }
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    fn bytes(
        opts: EncoderOptions,
        f: impl FnOnce(&mut Encoder<Vec<u8>>) -> Result<(), EncodeError>,
    ) -> Vec<u8> {
        let mut e = Encoder::new(Vec::new(), opts);
        f(&mut e).unwrap();
        e.finish().unwrap()
    }

    fn one(cmd: Command) -> Vec<u8> {
        bytes(EncoderOptions::plain(), |e| e.command(&cmd))
    }

    #[test]
    fn worked_examples_exact_bytes() {
        // §2.3 GRAPHIC TEXT "Hi"
        assert_eq!(
            one(Command::GraphicText(b"Hi".to_vec())),
            [0x1B, 0x4C, 0x54, 0x32, 0x48, 0x69]
        );
        // §2.5 RASTER WRITE rows
        let rp = |bpp: u8, px: &[u8]| Command::RasterWrite {
            pixel_count: px.len() as i16,
            packed: pack_pixels(px, pixel::BitsPerPixel::new(bpp).unwrap()),
        };
        assert_eq!(
            one(rp(4, &[1, 2, 3])),
            [0x1B, 0x52, 0x50, 0x33, 0x32, 0x24, 0x43]
        );
        assert_eq!(
            one(rp(4, &[0, 5, 10, 15, 1])),
            [0x1B, 0x52, 0x50, 0x35, 0x34, 0x21, 0x3A, 0x5C, 0x30]
        );
        assert_eq!(
            one(rp(1, &[1, 0, 1, 1, 0, 0, 1, 1])),
            [0x1B, 0x52, 0x50, 0x38, 0x32, 0x4C, 0x50]
        );
        assert_eq!(
            one(rp(8, &[255, 0, 128])),
            [0x1B, 0x52, 0x50, 0x33, 0x34, 0x5F, 0x50, 0x22, 0x20]
        );
        // §2.6 RUNLENGTH WRITE rows
        let b8 = pixel::BitsPerPixel::new(8).unwrap();
        let b4 = pixel::BitsPerPixel::new(4).unwrap();
        let rl = |runs: &[(u32, u8)], b| {
            Command::RunlengthWrite(
                runs.iter()
                    .map(|&(l, c)| runlength_code(l, c, b).unwrap())
                    .collect(),
            )
        };
        assert_eq!(one(rl(&[(3, 5)], b8)), [0x1B, 0x52, 0x4C, 0x31, 0x70, 0x35]);
        assert_eq!(
            one(rl(&[(3, 5), (2, 200), (3, 7)], b8)),
            [0x1B, 0x52, 0x4C, 0x33, 0x70, 0x35, 0x6C, 0x38, 0x70, 0x37]
        );
        assert_eq!(one(rl(&[(6, 0)], b4)), [0x1B, 0x52, 0x4C, 0x31, 0x46, 0x30]);
        assert_eq!(
            one(rl(&[(3, 1), (2, 2), (1, 3)], b4)),
            [0x1B, 0x52, 0x4C, 0x33, 0x43, 0x31, 0x42, 0x32, 0x41, 0x33]
        );
        let runs300: Vec<(u32, u8)> = pixel::runs(&[9; 300], b8)
            .into_iter()
            .map(|(l, c)| (u32::from(l), c))
            .collect();
        assert_eq!(
            one(rl(&runs300, b8)),
            [
                0x1B, 0x52, 0x4C, 0x33, 0x5F, 0x70, 0x39, 0x5F, 0x70, 0x39, 0x4B, 0x60, 0x39
            ]
        );
        // §4 colour map entry 3 <- RGB(100,50,0), surface definitions, colour mode
        assert_eq!(
            one(Command::SetSurfaceColorMap {
                surface: 1,
                entries: vec![ColorMapEntry {
                    index: 3,
                    c1: 100,
                    c2: 50,
                    c3: 0
                }]
            }),
            [
                0x1B, 0x54, 0x47, 0x31, 0x34, 0x33, 0x46, 0x34, 0x43, 0x32, 0x30
            ]
        );
        assert_eq!(
            one(Command::SetSurfaceDefinitions(vec![8])),
            [0x1B, 0x52, 0x44, 0x31, 0x38]
        );
        // §5 MC B7C;< = 39, 59, 12
        assert_eq!(
            one(Command::SetGraphtextSize {
                width: 39,
                height: 59,
                spacing: 12
            }),
            b"\x1bMCB7C;<"
        );
        // §2.2 rotated text as GP sends it
        assert_eq!(
            one(Command::SetGraphtextRotation(
                crate::Real::from_f64(90.0).unwrap()
            )),
            b"\x1bMRE:0"
        );
        // §6 init recipe
        let init = bytes(EncoderOptions::plain(), |e| {
            e.command(&Command::SelectCode(0))?;
            e.command(&Command::SetColorMode {
                coordinates: 1,
                overlay: 1,
                grey: 1,
            })?;
            e.command(&Command::SetDialogAreaVisibility(0))?;
            e.command(&Command::Page)
        });
        assert_eq!(
            init,
            [
                0x1B, 0x25, 0x21, 0x30, 0x1B, 0x54, 0x4D, 0x31, 0x31, 0x31, 0x1B, 0x4C, 0x56, 0x30,
                0x1B, 0x0C
            ]
        );
        // §6 RUNLENGTH image header (surface -1, ALU 11, 8 bpp)
        assert_eq!(
            one(Command::BeginPixelOperations {
                surface: -1,
                alu_mode: 11,
                bits_per_pixel: 8
            }),
            [0x1B, 0x52, 0x55, 0x21, 0x3B, 0x38]
        );
        // §6 filled polygon in colour 3
        let panel = bytes(EncoderOptions::compact(), |e| {
            e.command(&Command::SetFillPattern(-3))?;
            e.command(&Command::BeginPanelBoundary {
                start: Xy::new(0, 0),
                draw_boundary: 0,
            })?;
            e.command(&Command::EnterVectorMode)?;
            e.command(&Command::VectorAddress(Xy::new(4, 0)))?;
            e.command(&Command::VectorAddress(Xy::new(4, 4)))?;
            e.command(&Command::EnterAlphaMode)?;
            e.command(&Command::EndPanel)
        });
        assert_eq!(
            panel,
            [
                0x1B, 0x4D, 0x50, 0x23, 0x1B, 0x4C, 0x50, 0x20, 0x60, 0x60, 0x20, 0x40, 0x30, 0x1D,
                0x20, 0x60, 0x60, 0x20, 0x41, 0x61, 0x41, 0x1F, 0x1B, 0x4C, 0x45
            ]
        );
        // 4115B max pixel in a viewport
        assert_eq!(
            one(Command::SetPixelBeamPosition(Xy::new(1279, 1023))),
            [0x1B, 0x52, 0x48, 0x27, 0x6F, 0x7F, 0x29, 0x5F]
        );
    }

    #[test]
    fn compact_polyline_is_one_vector_run_with_omission() {
        let pts = [
            Xy::new(0, 0),
            Xy::new(4, 0),
            Xy::new(4, 4),
            Xy::new(132, 4),
            Xy::new(133, 4),
            Xy::new(133, 5),
        ];
        let b = bytes(EncoderOptions::compact(), |e| e.polyline(&pts));
        let mut want = vec![0x1D, 0x20, 0x60, 0x60, 0x20, 0x40];
        want.extend_from_slice(&[
            0x41, 0x61, 0x41, 0x61, 0x21, 0x41, 0x61, 0x61, 0x41, 0x65, 0x61, 0x41, 0x1F,
        ]);
        assert_eq!(b, want);
        let plain = bytes(EncoderOptions::plain(), |e| e.polyline(&pts));
        assert_eq!(plain.len(), 6 * 8);
        assert_eq!(&plain[..8], b"\x1bLF\x20\x60\x60\x20\x40");
        assert_eq!(&plain[8..16], b"\x1bLG\x20\x60\x60\x20\x41");
    }

    #[test]
    fn second_polyline_reopens_with_gs_without_us() {
        let b = bytes(EncoderOptions::compact(), |e| {
            e.polyline(&[Xy::new(0, 0), Xy::new(4, 0)])?;
            e.polyline(&[Xy::new(8, 0), Xy::new(12, 0)])?;
            // continuing from the current position needs no GS
            e.move_to(Xy::new(12, 0))?;
            e.draw_to(Xy::new(16, 0))
        });
        assert_eq!(
            b,
            [
                0x1D, 0x20, 0x60, 0x60, 0x20, 0x40, 0x41, 0x1D, 0x42, 0x43, 0x44, 0x1F
            ]
        );
    }

    #[test]
    fn commands_close_auto_runs_and_flush_moves() {
        let b = bytes(EncoderOptions::compact(), |e| {
            e.polyline(&[Xy::new(0, 0), Xy::new(4, 0)])?;
            e.command(&Command::SetLineIndex(2))?;
            e.move_to(Xy::new(0, 0))?;
            e.command(&Command::GraphicText(b"A".to_vec()))
        });
        assert_eq!(
            b,
            [
                0x1D, 0x20, 0x60, 0x60, 0x20, 0x40, 0x41, 0x1F, 0x1B, b'M', b'L', 0x32, 0x1B, b'L',
                b'F', 0x20, 0x60, 0x60, 0x20, 0x40, 0x1B, b'L', b'T', 0x31, b'A'
            ]
        );
    }

    /// Issue 8: these were silent (a raster drawn as nothing, an error length of 0, a write
    /// failure as an `io::Error` wrapping the typed one): each is now an `EncodeError`.
    #[test]
    fn bad_rasters_lengths_and_failing_writers_are_typed_errors() {
        let bad = IndexedRaster {
            left: 0,
            bottom: 0,
            width: 4,
            height: 2,
            pixel_size: 1,
            pixels: vec![1; 7],
        };
        let mut e = Encoder::new(Vec::new(), EncoderOptions::compact());
        assert_eq!(
            e.paint_raster(&bad, RasterEncoding::RasterWrite),
            Err(EncodeError::InvalidRaster {
                width: 4,
                height: 2,
                pixels: 7
            })
        );
        assert_eq!(e.bytes_written(), 0);
        assert_eq!(
            encoded_len(&Command::SetLineIndex(i16::MIN)),
            Err(EncodeError::IntegerOutOfRange(-32768))
        );
        assert_eq!(encoded_len(&Command::SetLineIndex(1)), Ok(4));
        let mut full = Encoder::new(
            std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .expect("/dev/full"),
            EncoderOptions::compact(),
        );
        let err = full.command(&Command::Page).unwrap_err();
        assert!(
            matches!(
                err,
                EncodeError::Write {
                    kind: io::ErrorKind::StorageFull,
                    ..
                }
            ),
            "{err:?}"
        );
    }

    /// Runs the RUNLENGTH WRITE format cannot carry are errors, never dropped from the row.
    #[test]
    fn runlength_codes_that_cannot_be_encoded_are_errors() {
        let bpp = SCENE_BITS_PER_PIXEL;
        let too_long = (u32::from(pixel::max_run_length(bpp)) + 1) as u16;
        let codes = runlength_codes(&[(3, 1), (too_long, 2)], bpp);
        assert!(matches!(codes, Err(EncodeError::Run(_))), "{codes:?}");
        assert_eq!(runlength_codes(&[(3, 1), (1, 2)], bpp).unwrap().len(), 2);
    }

    #[test]
    fn invalid_commands_are_refused_and_write_nothing() {
        let mut e = Encoder::new(Vec::new(), EncoderOptions::compact());
        let err = e
            .command(&Command::VectorAddress(Xy::new(1, 1)))
            .unwrap_err();
        assert_eq!(err, EncodeError::AddressOutsideVectorMode);
        assert!(e.command(&Command::SetLineIndex(i16::MIN)).is_err());
        assert!(e.command(&Command::GraphicText(b"\x1b".to_vec())).is_err());
        assert!(e.command(&Command::AlphaText(vec![])).is_err());
        e.command(&Command::Unknown {
            opcode: b"QQ".to_vec(),
            params: b"xyz".to_vec(),
        })
        .unwrap();
        assert!(e.command(&Command::AlphaText(b"a".to_vec())).is_err());
        assert_eq!(e.finish().unwrap(), b"\x1bQQxyz");
    }

    #[test]
    fn color_map_programming() {
        let map = scene::ColorMap::new(vec![
            scene::Rgb8::new(0, 0, 0),
            scene::Rgb8::new(255, 128, 0),
        ])
        .unwrap();
        let plain = bytes(EncoderOptions::plain(), |e| e.program_color_map(&map));
        assert_eq!(plain, b"\x1bTG140000\x1bTG141F4C20".to_vec());
        let compact = bytes(EncoderOptions::compact(), |e| e.program_color_map(&map));
        assert_eq!(compact, b"\x1bTG1800001F4C20".to_vec());
        let mut o = EncoderOptions::compact();
        o.color_coordinates = ColorCoordinates::MachineRgb;
        let e = Encoder::new(Vec::new(), o);
        assert_eq!(
            e.color_mode_command(),
            Command::SetColorMode {
                coordinates: 4,
                overlay: 1,
                grey: 1
            }
        );
    }

    #[test]
    fn raster_painting_chooses_the_shorter_row_form() {
        // 2 rows x 6 px: a flat row (runlength wins) and a noisy row (raster write wins)
        let r = IndexedRaster::new(0, 0, 6, 2, 1, vec![7, 7, 7, 7, 7, 7, 1, 200, 3, 90, 5, 60])
            .unwrap();
        let mut e = Encoder::new(Vec::new(), EncoderOptions::compact());
        e.paint_raster(&r, RasterEncoding::Auto).unwrap();
        let stats = e.stats();
        let b = e.finish().unwrap();
        let mut want = b"\x1bRU!;8\x1bRS".to_vec();
        want.extend_from_slice(&[0x20, 0x64, 0x60, 0x20, 0x40]); // (0,1)
        want.extend_from_slice(&[0x20, 0x61, 0x60, 0x20, 0x41]); // (5,0)
        want.extend_from_slice(b"\x1bRL1\x41\x60\x37"); // 6 x 7 = 1543
        want.extend_from_slice(b"\x1bRP68");
        want.extend_from_slice(&pack_pixels(&[1, 200, 3, 90, 5, 60], SCENE_BITS_PER_PIXEL));
        assert_eq!(b, want);
        assert_eq!(stats.raster_commands, 2);
        assert_eq!(stats.raster_pixels, 12);
    }

    #[test]
    fn auto_row_choice_uses_exact_sizes() {
        // rows of every kind: the chosen command is never longer than the other form
        for seed in 0..40u32 {
            let row: Vec<u8> = (0..(seed * 7 + 1))
                .map(|i| {
                    if seed % 3 == 0 {
                        5
                    } else {
                        (i.wrapping_mul(seed).wrapping_mul(2_654_435_761) >> 13) as u8
                            % (seed as u8 + 1)
                    }
                })
                .collect();
            let auto = row_commands(&row, 1, RasterEncoding::Auto).unwrap();
            let rl = row_commands(
                &row,
                1,
                RasterEncoding::Runlength {
                    max_runs_per_command: None,
                },
            )
            .unwrap();
            let rp = row_commands(&row, 1, RasterEncoding::RasterWrite).unwrap();
            let (a, l, p) = (
                encoded_len(&auto[0]).unwrap(),
                encoded_len(&rl[0]).unwrap(),
                encoded_len(&rp[0]).unwrap(),
            );
            assert_eq!(a, l.min(p), "seed {seed}");
        }
    }

    #[test]
    fn report_runlength_scheme() {
        // 60 x 1 elements of 3x3 pixels, 50 runs per command: each screen row = 2 commands
        // (50 + 10 runs of length 3), sent 3 times
        let r = IndexedRaster::new(10, 10, 60, 1, 3, vec![4; 60]).unwrap();
        let mut e = Encoder::new(Vec::new(), EncoderOptions::compact());
        e.paint_raster(
            &r,
            RasterEncoding::Runlength {
                max_runs_per_command: Some(50),
            },
        )
        .unwrap();
        let s = e.stats();
        assert_eq!(s.raster_commands, 6);
        assert_eq!(s.raster_pixels, 180 * 3);
        let b = e.finish().unwrap();
        let code = runlength_code(3, 4, SCENE_BITS_PER_PIXEL).unwrap();
        let mut cmd50 = b"\x1bRL".to_vec();
        encode_int_array(&[code; 50], &mut cmd50).unwrap();
        assert_eq!(
            b.windows(cmd50.len()).filter(|w| *w == &cmd50[..]).count(),
            3
        );
    }

    #[test]
    fn off_screen_rasters_are_clipped() {
        let r = IndexedRaster::new(1278, 1022, 4, 4, 1, (0..16).collect()).unwrap();
        let mut e = Encoder::new(Vec::new(), EncoderOptions::compact());
        e.paint_raster(&r, RasterEncoding::RasterWrite).unwrap();
        assert_eq!(e.stats().raster_pixels, 4);
        // display units of 3 pixels cut by the right and top edges: 2 of the first unit's
        // 3 columns remain, and 1 of the top unit row's 3 rows
        let big = IndexedRaster::new(1278, 1020, 2, 2, 3, vec![7, 8, 9, 10]).unwrap();
        let mut e2 = Encoder::new(Vec::new(), EncoderOptions::compact());
        e2.paint_raster(
            &big,
            RasterEncoding::Runlength {
                max_runs_per_command: None,
            },
        )
        .unwrap();
        let cmds: Vec<Command> = crate::decoder::decode(&e2.finish().unwrap())
            .into_iter()
            .map(|r| r.unwrap().command)
            .collect();
        let b8 = SCENE_BITS_PER_PIXEL;
        assert_eq!(
            cmds[1],
            Command::SetPixelViewport {
                first: Xy::new(1278, 1023),
                second: Xy::new(1279, 1020)
            }
        );
        let rl = |c| Command::RunlengthWrite(vec![runlength_code(2, c, b8).unwrap()]);
        assert_eq!(cmds[2..], [rl(7), rl(9), rl(9), rl(9)]);
        let off = IndexedRaster::new(1280, 0, 4, 4, 1, vec![0; 16]).unwrap();
        e.paint_raster(&off, RasterEncoding::RasterWrite).unwrap();
        assert_eq!(e.stats().raster_commands, 2);
    }
}
