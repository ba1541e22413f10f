//! The typed 4100-series command set (`docs/tek4100-protocol.md` §5).
//!
//! A [`Command`] is one unit of the host → terminal byte stream: an `ESC`-introduced command
//! with its decoded parameters, a 4010/4014-style mode control character (GS/US/FS/RS), an xy
//! address received in vector or marker mode, an incremental-plot byte received in RS mode, a
//! run of plain alpha-mode text, or an ANSI/VT sequence the terminal ignores. The stream-level form
//! is kept (a GS vector run decodes to [`Command::EnterVectorMode`] followed by
//! [`Command::VectorAddress`]es) so that decoding is lossless and transcripts show what was
//! actually sent; [`lower_vectors`] turns it into plain MOVE/DRAW/DRAW MARKER.
//!
//! Parameter value types ([`Xy`], [`Real`], [`ColorMapEntry`]) live here too; their byte
//! encodings are in `params.rs`.

/// An xy address in the terminal's 12-bit space, `0..=4095` on each axis (§2.4).
///
/// The same type carries terminal-space coordinates (MOVE, DRAW, panels, SET WINDOW) and pixel
/// coordinates (SET PIXEL VIEWPORT, SET PIXEL BEAM POSITION): the wire encoding is identical.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Xy {
    /// x, 0..=4095.
    pub x: u16,
    /// y, 0..=4095.
    pub y: u16,
}

impl Xy {
    /// The largest coordinate value an xy address can carry (12 bits).
    pub const MAX: u16 = 4095;

    /// An address; coordinates above [`Xy::MAX`] are clamped to it.
    pub const fn new(x: u16, y: u16) -> Self {
        Self {
            x: if x > Self::MAX { Self::MAX } else { x },
            y: if y > Self::MAX { Self::MAX } else { y },
        }
    }
}

/// A real parameter, `mantissa · 2^exponent` (§2.2), kept as the two integers that were sent so
/// that decoding and re-encoding are lossless (90 may arrive as 45·2¹ or as 90·2⁰).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Real {
    /// Signed mantissa, |m| ≤ 32767.
    pub mantissa: i16,
    /// Signed binary exponent, |e| ≤ 32767.
    pub exponent: i16,
}

impl Real {
    /// The value as a float: `mantissa · 2^exponent`.
    pub fn to_f64(self) -> f64 {
        f64::from(self.mantissa) * 2f64.powi(i32::from(self.exponent))
    }
}

/// One colour-map quadruple of SET SURFACE COLOR MAP: `index` ← `(c1, c2, c3)` in the current
/// colour mode (RGB 0..100, machine RGB 0..255, HLS degrees/percent, CMY 0..100).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct ColorMapEntry {
    /// Colour-map index (0..=255 on the 4115B).
    pub index: i16,
    /// First colour coordinate (R, H or C).
    pub c1: i16,
    /// Second colour coordinate (G, L or M).
    pub c2: i16,
    /// Third colour coordinate (B, S or Y).
    pub c3: i16,
}

/// One decoded element of a 4100-series host stream.
///
/// Integers are 16-bit signed on the wire (|v| ≤ 32767, §2.1), hence `i16`.
/// Opcodes and parameter types follow the spec's §5 command table; each variant names its opcode.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Command {
    // ----- mode and page -----
    /// SELECT CODE, `ESC % !` i: 0 = Tek, 1 = ANSI, 2 = edit.
    SelectCode(i16),
    /// PAGE, `ESC FF`: erase graphics, home, alpha mode.
    Page,
    /// GS (0x1D): enter vector mode; the first following address is a dark move, later ones draw.
    ///
    /// Inside a panel (after BEGIN PANEL BOUNDARY, before END PANEL) every address is a boundary
    /// vertex, including the first one after GS: that is how PL and RAL send panels (§6 recipe
    /// `ESC L P <v1> 0 GS <v2> … <vN> US ESC L E`) and what our encoder writes.
    EnterVectorMode,
    /// FS (0x1C): enter marker mode; each following address draws a marker.
    EnterMarkerMode,
    /// US (0x1F): return to alpha mode.
    EnterAlphaMode,
    /// RS (0x1E): enter the 4014's incremental plot mode; each following byte is a pen command
    /// or a one-unit step ([`Command::IncrementalPlot`]). The pen starts up.
    EnterIncrementalPlotMode,
    /// One byte received in incremental plot mode: `SP` pen up, `P` pen down, or a step of one
    /// terminal unit — `A` right, `E` right and up, `D` up, `F` left and up, `B` left, `J` left and
    /// down, `H` down, `I` right and down (the low four bits: 1 east, 2 west, 4 north, 8 south).
    IncrementalPlot(u8),
    /// An xy address received in vector or marker mode (bytes outside any ESC command).
    VectorAddress(Xy),
    /// Printable characters received in alpha mode, outside any command.
    AlphaText(Vec<u8>),

    // ----- dialog area and terminal set-up -----
    /// 4014 character size, `ESC 8` … `ESC ;`: 0 large (74 × 35 characters per screen), 1 (81 ×
    /// 38), 2 (121 × 58), 3 small (133 × 64). Selects the alpha-mode font of 4010/4014 programs.
    Select4014CharacterSize(u8),
    /// 4014 beam and vector mode, `ESC \`` … `ESC w` (0x60 + code, code 0..=23): bits 0..2 the
    /// line pattern (0 solid, 1 dotted, 2 dot-dash, 3 short dash, 4 long dash, 5..7 as SET LINE
    /// STYLE 5..7), bit 3 the defocused beam, bit 4 write-through.
    Select4014LineStyle(u8),
    /// MAKE HARD COPY, `ESC ETB` (4014): the terminal copies its screen to a hard-copy unit.
    HardCopy,
    /// ENTER GIN MODE, `ESC SUB` (4014): show the crosshair cursor and wait for a key.
    EnterGinMode,
    /// ENQUIRE, `ESC ENQ` (4014): the terminal answers with its status and the beam position.
    StatusEnquiry,
    /// END TEK MODE, `ESC ETX`: xterm's return from its Tek window to VT mode (plotutils and
    /// gnuplot's xterm drivers end their streams with it); a 4115B ignores it.
    EndTekMode,
    /// An ANSI/VT control sequence (CSI `ESC [`, OSC `ESC ]`, DCS `ESC P`), consumed whole by the
    /// lenient decoder and ignored: the bytes after `ESC`, its terminator included (`[?38h`,
    /// `[1;31m`, `P;1;;q…ESC \`).
    AnsiSequence(Vec<u8>),

    /// SET DIALOG AREA VISIBILITY, `ESC L V` i: 0 hide, 1 show.
    SetDialogAreaVisibility(i16),
    /// SET DIALOG AREA LINES, `ESC L L` i.
    SetDialogAreaLines(i16),
    /// CLEAR DIALOG SCROLL, `ESC L Z`.
    ClearDialogScroll,
    /// ENABLE DIALOG AREA, `ESC K A` i.
    EnableDialogArea(i16),
    /// SET DIALOG AREA INDEX, `ESC L I` i i i: character, character-background and dialog-area
    /// background indices in the dialog area's colour map (0 = transparent for the two
    /// backgrounds).
    SetDialogAreaIndex {
        /// Colour of the characters.
        character: i16,
        /// Colour behind each written character.
        character_background: i16,
        /// Colour of the whole dialog area behind the characters.
        background: i16,
    },
    /// SET DIALOG AREA COLOR MAP, `ESC T F` ia of quadruples (index, c1, c2, c3) in the current
    /// colour mode, for the dialog area's own colour map.
    SetDialogAreaColorMap(Vec<ColorMapEntry>),
    /// SET DIALOG AREA CHARS, `ESC L C` i: characters per dialog-area line.
    SetDialogAreaChars(i16),
    /// SET FLAGGING MODE, `ESC N F` i: 1 = DC1/DC3 (XON/XOFF) flow control.
    SetFlaggingMode(i16),
    /// SET QUEUE SIZE, `ESC N Q` i.
    SetQueueSize(i16),
    /// SET IGNORE DELETES, `ESC K I` i.
    SetIgnoreDeletes(i16),
    /// SET ECHO, `ESC K E` i.
    SetEcho(i16),
    /// CANCEL, `ESC K C`.
    Cancel,
    /// RENEW VIEW, `ESC K N` i (−1 = all views).
    RenewView(i16),
    /// CLEAR VIEW (as gnuplot uses it at init), `ESC R K` i.
    ClearView(i16),
    /// DELETE SEGMENT, `ESC S K` i (−1 = all).
    DeleteSegment(i16),

    // ----- segments -----
    /// BEGIN SEGMENT, `ESC S O` i: open segment `i`; the following graphics are kept in it.
    BeginSegment(i16),
    /// END SEGMENT, `ESC S C`: close the open segment.
    EndSegment,
    /// SET PIVOT POINT, `ESC S P` xy: the pivot of segments begun from now on.
    SetPivotPoint(Xy),
    /// SET SEGMENT POSITION, `ESC S X` i xy: move segment `i` so that its pivot is at `xy`.
    SetSegmentPosition {
        /// Segment (−1 all, −2 all future segments).
        segment: i16,
        /// Where the pivot goes.
        position: Xy,
    },
    /// SET SEGMENT IMAGE TRANSFORM, `ESC S I` i r r r xy: scale by (sx, sy) and rotate about the
    /// pivot, then move the pivot to `position`.
    SetSegmentImageTransform {
        /// Segment (−1 all, −2 all future segments).
        segment: i16,
        /// x scale.
        x_scale: Real,
        /// y scale.
        y_scale: Real,
        /// Rotation in degrees, counter-clockwise.
        rotation: Real,
        /// Where the pivot goes.
        position: Xy,
    },
    /// SET SEGMENT VISIBILITY, `ESC S V` i i: 0 invisible, 1 visible.
    SetSegmentVisibility {
        /// Segment (−1 all, −2 all future segments).
        segment: i16,
        /// 0 or 1.
        visible: i16,
    },
    /// SET SEGMENT HIGHLIGHTING, `ESC S H` i i: 0 off, 1 on.
    SetSegmentHighlighting {
        /// Segment (−1 all, −2 all future segments).
        segment: i16,
        /// 0 or 1.
        highlighted: i16,
    },
    /// SET SEGMENT DISPLAY PRIORITY, `ESC S S` i i: higher priorities are drawn on top.
    SetSegmentPriority {
        /// Segment (−1 all, −2 all future segments).
        segment: i16,
        /// −32767..=32767.
        priority: i16,
    },
    /// SET SEGMENT DETECTABILITY, `ESC S D` i i (for pick input).
    SetSegmentDetectability {
        /// Segment (−1 all, −2 all future segments).
        segment: i16,
        /// 0 or 1.
        detectable: i16,
    },
    /// SET SEGMENT WRITING MODE, `ESC S M` i i.
    SetSegmentWritingMode {
        /// Segment (−1 all, −2 all future segments).
        segment: i16,
        /// Writing mode (1 overstrike).
        mode: i16,
    },
    /// RENAME SEGMENT, `ESC S R` i i.
    RenameSegment {
        /// Old number.
        old: i16,
        /// New number.
        new: i16,
    },

    // ----- views -----
    /// SELECT VIEW, `ESC R C` i: make view `i` current (created with the full screen and the
    /// default window if new).
    SelectView(i16),
    /// SET VIEWPORT, `ESC R V` xy xy: the current view's screen area, in the screen's 4096-wide
    /// units.
    SetViewport {
        /// Lower-left corner.
        lower_left: Xy,
        /// Upper-right corner.
        upper_right: Xy,
    },
    /// SET VIEW ATTRIBUTES, `ESC R A` i i i: surface, wipe index (what RENEW VIEW erases to),
    /// border index.
    SetViewAttributes {
        /// Surface.
        surface: i16,
        /// Colour index the view is erased to.
        wipe_index: i16,
        /// Colour index of the view's border.
        border_index: i16,
    },

    // ----- fill patterns -----
    /// BEGIN FILL PATTERN, `ESC M D` i i i: define fill pattern `pattern` of `width × height`
    /// pixels; the following RASTER WRITE / RUNLENGTH WRITE data fill it, top row first.
    BeginFillPattern {
        /// Pattern number (> 0).
        pattern: i16,
        /// Pixels per row.
        width: i16,
        /// Rows.
        height: i16,
    },
    /// END FILL PATTERN, `ESC M E`: store the pattern being defined.
    EndFillPattern,
    /// SET BORDER VISIBILITY, `ESC R E` i.
    SetBorderVisibility(i16),
    /// SET FIXUP LEVEL, `ESC R F` i.
    SetFixupLevel(i16),

    // ----- colour -----
    /// SET COLOR MODE, `ESC T M` i i i: colour coordinates, overlay mode, grey/colour.
    SetColorMode {
        /// Colour coordinate system (1 = RGB 0..100; others see `colors.rs`).
        coordinates: i16,
        /// Colour overlay mode (1 = opaque).
        overlay: i16,
        /// 1 = colour, 2 = grey.
        grey: i16,
    },
    /// SET SURFACE COLOR MAP, `ESC T G` i surface, ia of quadruples.
    SetSurfaceColorMap {
        /// Surface number (1 in every driver seen).
        surface: i16,
        /// Quadruples in order.
        entries: Vec<ColorMapEntry>,
    },
    /// SET BACKGROUND COLOR, `ESC T B` i i i in the current colour mode.
    SetBackgroundColor(i16, i16, i16),
    /// SET GIN CURSOR COLOR, `ESC T C` i i i.
    SetGinCursorColor(i16, i16, i16),
    /// SET SURFACE DEFINITIONS, `ESC R D` ia: bit planes per surface.
    SetSurfaceDefinitions(Vec<i16>),

    // ----- vectors, markers, panels, text -----
    /// SET WINDOW, `ESC R W` xy xy: terminal-space rectangle shown on screen.
    SetWindow {
        /// Lower-left corner.
        lower_left: Xy,
        /// Upper-right corner.
        upper_right: Xy,
    },
    /// SET LINE INDEX, `ESC M L` i: colour index for lines.
    SetLineIndex(i16),
    /// SET LINE STYLE, `ESC M V` i: 0..7.
    SetLineStyle(i16),
    /// SET MARKER TYPE, `ESC M M` i: 0..10.
    SetMarkerType(i16),
    /// MOVE, `ESC L F` xy.
    Move(Xy),
    /// DRAW (DRAW LINE), `ESC L G` xy.
    Draw(Xy),
    /// DRAW MARKER, `ESC L H` xy.
    DrawMarker(Xy),
    /// BEGIN PANEL BOUNDARY, `ESC L P` xy i: first vertex; i = 1 also draws the outline.
    BeginPanelBoundary {
        /// First vertex.
        start: Xy,
        /// 1 = draw the boundary, 0 = fill only.
        draw_boundary: i16,
    },
    /// END PANEL, `ESC L E`: close and fill.
    EndPanel,
    /// SET FILL PATTERN, `ESC M P` i: ≤ 0 solid fill in colour −i, > 0 patterns.
    SetFillPattern(i16),
    /// GRAPHIC TEXT, `ESC L T` ca.
    GraphicText(Vec<u8>),
    /// SET TEXT INDEX, `ESC M T` i.
    SetTextIndex(i16),
    /// SET GRAPHTEXT SIZE, `ESC M C` i i i: width, height, spacing in terminal units.
    SetGraphtextSize {
        /// Character width.
        width: i16,
        /// Character height.
        height: i16,
        /// Inter-character spacing.
        spacing: i16,
    },
    /// SET GRAPHTEXT ROTATION, `ESC M R` r: degrees.
    SetGraphtextRotation(Real),
    /// SET GRAPHTEXT PRECISION, `ESC M Q` i: 1 string, 2 stroke.
    SetGraphtextPrecision(i16),
    /// SET GRAPHTEXT FONT, `ESC M F` i.
    SetGraphtextFont(i16),
    /// SET CHARACTER PATH, `ESC M N` i.
    SetCharacterPath(i16),
    /// SET GRAPHICS AREA WRITING MODE, `ESC M G` i.
    SetGraphicsAreaWritingMode(i16),
    /// SET BACKGROUND INDICES, `ESC M B` i i.
    SetBackgroundIndices(i16, i16),

    // ----- pixel operations -----
    /// BEGIN PIXEL OPERATIONS, `ESC R U` i i i.
    BeginPixelOperations {
        /// Surface (ZB sends 0, RAL −1).
        surface: i16,
        /// ALU mode (11 = replace).
        alu_mode: i16,
        /// Bits per pixel of the following RASTER WRITE / RUNLENGTH WRITE data.
        bits_per_pixel: i16,
    },
    /// SET PIXEL VIEWPORT, `ESC R S` xy xy: two opposite corners, inclusive, pixel space.
    SetPixelViewport {
        /// First corner as sent.
        first: Xy,
        /// Opposite corner as sent.
        second: Xy,
    },
    /// SET PIXEL BEAM POSITION, `ESC R H` xy.
    SetPixelBeamPosition(Xy),
    /// RASTER WRITE, `ESC R P` i ca: pixel count and the packed 6-bit characters as sent
    /// (unpack them with the bits-per-pixel of the last BEGIN PIXEL OPERATIONS, §2.5).
    RasterWrite {
        /// Number of pixels encoded.
        pixel_count: i16,
        /// The character array's bytes, each `0x20 + six bits`.
        packed: Vec<u8>,
    },
    /// RUNLENGTH WRITE, `ESC R L` ia: run codes `length · 2^bpp + colour` (§2.6).
    RunlengthWrite(Vec<i16>),

    /// Any `ESC` sequence this crate does not model, kept byte for byte so that it re-encodes
    /// losslessly: `opcode` are the bytes after `ESC` that name it, `params` the raw bytes up to
    /// (not including) the next `ESC` or mode control character.
    ///
    /// The decoder also yields it for a modelled command whose parameters are cut short by an
    /// ESC/GS/US/FS (gnuplot's `ESC M C B 7 C ;` then `ESC`, §8): the opcode and the bytes that
    /// did arrive, so the stream re-encodes byte for byte and decoding goes on. Opcode rule: two
    /// bytes if the two bytes after ESC are both ≥ 0x20, one byte if only the first is (or the
    /// input ends after it), none if the byte after ESC is itself ESC/GS/US/FS or the input
    /// ends. Because its parameters run to the next
    /// ESC/GS/US/FS, an `Unknown` must not be followed directly by [`Command::AlphaText`] or
    /// [`Command::VectorAddress`] (the encoder refuses that).
    Unknown {
        /// Opcode characters after ESC (usually two letters).
        opcode: Vec<u8>,
        /// Raw parameter bytes.
        params: Vec<u8>,
    },
}

impl Command {
    /// Whether this is a 4100-series command — an ESC command of the opcode table other than
    /// the 4010/4014 ones (PAGE, MAKE HARD COPY, ENTER GIN MODE, ENQUIRE STATUS, END TEK
    /// MODE), or an unknown two-letter opcode starting with an uppercase letter. A stream with
    /// none of them is a 4010/4014 program (the emulator's alpha-text rule).
    pub fn is_4100_series(&self) -> bool {
        match self {
            Command::Page
            | Command::HardCopy
            | Command::EnterGinMode
            | Command::StatusEnquiry
            | Command::EndTekMode => false,
            Command::Unknown { opcode, .. } => opcode.len() == 2 && opcode[0].is_ascii_uppercase(),
            other => other.opcode_info().is_some(),
        }
    }
}

/// The 4010-style mode the stream is in (§1): it decides what bytes outside ESC commands mean
/// (text in alpha mode, xy addresses in vector and marker mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum StreamMode {
    /// Alpha mode (after US, PAGE, SELECT CODE, and at the start): printable bytes are text.
    #[default]
    Alpha,
    /// Vector mode (after GS): xy addresses; the first after GS is a dark move.
    Vector,
    /// Marker mode (after FS): each xy address draws a marker (a point in a 4014 stream).
    Marker,
    /// Incremental plot mode (after RS): pen and step bytes.
    Incremental,
}

impl StreamMode {
    /// The mode after `cmd`: GS → vector, FS → marker, RS → incremental, US, PAGE and SELECT
    /// CODE → alpha, any other command leaves it unchanged (an ESC command inside vector mode does
    /// not end it). Encoder, decoder and emulator all use this one rule.
    pub fn after(self, cmd: &Command) -> StreamMode {
        match cmd {
            Command::EnterVectorMode => StreamMode::Vector,
            Command::EnterMarkerMode => StreamMode::Marker,
            Command::EnterIncrementalPlotMode => StreamMode::Incremental,
            Command::EnterAlphaMode | Command::Page | Command::SelectCode(_) => StreamMode::Alpha,
            _ => self,
        }
    }

    /// True in vector and marker mode, where bytes 0x20..=0x7F are xy addresses.
    pub fn takes_addresses(self) -> bool {
        matches!(self, StreamMode::Vector | StreamMode::Marker)
    }
}

/// The stream with its 4010-style vector and marker modes lowered to ESC commands: the first
/// address after GS becomes [`Command::Move`] and later ones [`Command::Draw`]; inside a panel
/// (BEGIN PANEL BOUNDARY .. END PANEL) every address is a boundary vertex, i.e. a DRAW; an
/// address in marker mode becomes [`Command::DrawMarker`]. GS, FS and US themselves are dropped;
/// every other command is kept in order. Useful to compare streams by what they draw, not by
/// how they were sent.
pub fn lower_vectors(cmds: &[Command]) -> Vec<Command> {
    let mut out = Vec::with_capacity(cmds.len());
    let mut mode = StreamMode::Alpha;
    let mut first_after_gs = false;
    let mut in_panel = false;
    for c in cmds {
        match c {
            Command::EnterVectorMode => first_after_gs = true,
            Command::EnterMarkerMode
            | Command::EnterAlphaMode
            | Command::EnterIncrementalPlotMode => {}
            Command::VectorAddress(p) => {
                out.push(match mode {
                    StreamMode::Marker => Command::DrawMarker(*p),
                    _ if in_panel => Command::Draw(*p),
                    _ if first_after_gs => Command::Move(*p),
                    _ => Command::Draw(*p),
                });
                first_after_gs = false;
            }
            Command::BeginPanelBoundary { .. } => {
                in_panel = true;
                out.push(c.clone());
            }
            Command::EndPanel => {
                in_panel = false;
                out.push(c.clone());
            }
            other => out.push(other.clone()),
        }
        mode = mode.after(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowering_vector_runs_panels_and_markers() {
        let a = Xy::new(1, 2);
        let b = Xy::new(3, 4);
        let cmds = [
            Command::EnterVectorMode,
            Command::VectorAddress(a),
            Command::VectorAddress(b),
            Command::EnterVectorMode,
            Command::VectorAddress(b),
            Command::EnterAlphaMode,
            Command::BeginPanelBoundary {
                start: a,
                draw_boundary: 0,
            },
            Command::EnterVectorMode,
            Command::VectorAddress(b),
            Command::EnterAlphaMode,
            Command::EndPanel,
            Command::EnterMarkerMode,
            Command::VectorAddress(a),
            Command::EnterAlphaMode,
        ];
        assert_eq!(
            lower_vectors(&cmds),
            [
                Command::Move(a),
                Command::Draw(b),
                Command::Move(b),
                Command::BeginPanelBoundary {
                    start: a,
                    draw_boundary: 0
                },
                Command::Draw(b),
                Command::EndPanel,
                Command::DrawMarker(a),
            ]
        );
    }
}
