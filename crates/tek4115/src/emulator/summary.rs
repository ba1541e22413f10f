//! What a run saw: commands by kind, unknown, unmodelled and ignored commands, decode errors and
//! warnings, bytes, and
//! the time the stream takes on a serial line (`bytes × 10 / baud`: 8 data bits plus start and
//! stop bit per byte, design.md "Speed").

use crate::Command;
use std::collections::BTreeMap;
use std::fmt;

/// The most individual decode errors / unmodelled notes kept with their offsets (the counts stay
/// exact); enough to locate a problem without letting a garbage stream grow the summary.
pub const MAX_KEPT_NOTES: usize = 20;

/// Line speeds the summary reports transmission time for.
pub const REPORTED_BAUD_RATES: [u32; 2] = [9600, 38400];

/// A note about something the emulator could not execute faithfully.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Note {
    /// Byte offset of the command in the stream, when known.
    pub offset: Option<usize>,
    /// Command kind (spec name).
    pub kind: String,
    /// What was not modelled or what was wrong.
    pub detail: String,
}

impl fmt::Display for Note {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.offset {
            Some(o) => write!(f, "byte {o}: {}: {}", self.kind, self.detail),
            None => write!(f, "{}: {}", self.kind, self.detail),
        }
    }
}

/// Counters of one emulator run.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Summary {
    /// Commands executed, by spec name (e.g. `"DRAW"`, `"RASTER WRITE"`).
    pub by_kind: BTreeMap<String, u64>,
    /// Commands this crate does not decode (`Command::Unknown`), by opcode.
    pub unknown: BTreeMap<String, u64>,
    /// Commands decoded but not (fully) modelled, or with parameters out of range, by kind.
    pub unmodelled: BTreeMap<String, u64>,
    /// Commands without effect on the screen a terminal would act on otherwise (hard copy, GIN,
    /// status enquiry, ANSI/VT sequences), by what they are.
    pub ignored: BTreeMap<String, u64>,
    /// The first [`MAX_KEPT_NOTES`] unknown/unmodelled notes with offsets.
    pub notes: Vec<Note>,
    /// Number of decode errors.
    pub decode_errors: u64,
    /// The first [`MAX_KEPT_NOTES`] decode errors: (offset, message).
    pub decode_error_samples: Vec<(usize, String)>,
    /// Number of warnings of the lenient decoder (bytes read as the terminal reads them).
    pub decode_warnings: u64,
    /// The first [`MAX_KEPT_NOTES`] decode warnings: (offset, message).
    pub decode_warning_samples: Vec<(usize, String)>,
    /// Stream bytes consumed.
    pub bytes: u64,
    /// Pages erased by PAGE (or a full-screen clear).
    pub pages: u64,
}

impl Summary {
    /// Total commands executed.
    pub fn commands(&self) -> u64 {
        self.by_kind.values().sum()
    }

    /// Total unknown + unmodelled commands.
    pub fn not_modelled(&self) -> u64 {
        self.unknown.values().sum::<u64>() + self.unmodelled.values().sum::<u64>()
    }

    /// Seconds the stream takes at `baud` (10 bits per byte).
    pub fn seconds_at(&self, baud: u32) -> f64 {
        self.bytes as f64 * 10.0 / f64::from(baud.max(1))
    }

    pub(crate) fn note(&mut self, note: Note) {
        if self.notes.len() < MAX_KEPT_NOTES {
            self.notes.push(note);
        }
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let plural =
            |n: u64, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        writeln!(
            f,
            "{} bytes, {}, {} (a page counts once something is drawn on it)",
            self.bytes,
            plural(self.commands(), "command", "commands"),
            plural(self.pages, "page", "pages")
        )?;
        for baud in REPORTED_BAUD_RATES {
            writeln!(f, "  at {baud} baud: {:.1} s", self.seconds_at(baud))?;
        }
        writeln!(f, "commands by kind:")?;
        for (k, n) in &self.by_kind {
            writeln!(f, "  {n:>9}  {k}")?;
        }
        if !self.unknown.is_empty() {
            writeln!(f, "unknown commands (not decoded, skipped):")?;
            for (k, n) in &self.unknown {
                writeln!(f, "  {n:>9}  {k}")?;
            }
        }
        if !self.unmodelled.is_empty() {
            writeln!(
                f,
                "not modelled or out of range (approximated, see docs/emulator.md):"
            )?;
            for (k, n) in &self.unmodelled {
                writeln!(f, "  {n:>9}  {k}")?;
            }
        }
        if !self.ignored.is_empty() {
            writeln!(f, "ignored (no effect on the screen):")?;
            for (k, n) in &self.ignored {
                writeln!(f, "  {n:>9}  {k}")?;
            }
        }
        for n in &self.notes {
            writeln!(f, "  note: {n}")?;
        }
        if self.decode_errors > 0 {
            writeln!(f, "decode errors: {}", self.decode_errors)?;
            for (o, m) in &self.decode_error_samples {
                writeln!(f, "  byte {o}: {m}")?;
            }
        }
        if self.decode_warnings > 0 {
            writeln!(
                f,
                "decode warnings (read as the terminal reads them; --strict refuses them): {}",
                self.decode_warnings
            )?;
            for (o, m) in &self.decode_warning_samples {
                writeln!(f, "  byte {o}: {m}")?;
            }
        }
        Ok(())
    }
}

/// The spec name (§5) of a command's kind.
pub fn command_kind(c: &Command) -> &'static str {
    use Command as C;
    match c {
        C::SelectCode(_) => "SELECT CODE",
        C::Page => "PAGE",
        C::EnterVectorMode => "GS (vector mode)",
        C::EnterMarkerMode => "FS (marker mode)",
        C::EnterAlphaMode => "US (alpha mode)",
        C::VectorAddress(_) => "vector/marker address",
        C::AlphaText(_) => "alpha text",
        C::SetDialogAreaVisibility(_) => "SET DIALOG AREA VISIBILITY",
        C::SetDialogAreaLines(_) => "SET DIALOG AREA LINES",
        C::ClearDialogScroll => "CLEAR DIALOG SCROLL",
        C::EnableDialogArea(_) => "ENABLE DIALOG AREA",
        C::SetFlaggingMode(_) => "SET FLAGGING MODE",
        C::SetQueueSize(_) => "SET QUEUE SIZE",
        C::SetIgnoreDeletes(_) => "SET IGNORE DELETES",
        C::SetEcho(_) => "SET ECHO",
        C::Cancel => "CANCEL",
        C::RenewView(_) => "RENEW VIEW",
        C::ClearView(_) => "CLEAR VIEW",
        C::DeleteSegment(_) => "DELETE SEGMENT",
        C::SetBorderVisibility(_) => "SET BORDER VISIBILITY",
        C::SetFixupLevel(_) => "SET FIXUP LEVEL",
        C::SetColorMode { .. } => "SET COLOR MODE",
        C::SetSurfaceColorMap { .. } => "SET SURFACE COLOR MAP",
        C::SetBackgroundColor(..) => "SET BACKGROUND COLOR",
        C::SetGinCursorColor(..) => "SET GIN CURSOR COLOR",
        C::SetSurfaceDefinitions(_) => "SET SURFACE DEFINITIONS",
        C::SetWindow { .. } => "SET WINDOW",
        C::SetLineIndex(_) => "SET LINE INDEX",
        C::SetLineStyle(_) => "SET LINE STYLE",
        C::SetMarkerType(_) => "SET MARKER TYPE",
        C::Move(_) => "MOVE",
        C::Draw(_) => "DRAW",
        C::DrawMarker(_) => "DRAW MARKER",
        C::BeginPanelBoundary { .. } => "BEGIN PANEL BOUNDARY",
        C::EndPanel => "END PANEL",
        C::SetFillPattern(_) => "SET FILL PATTERN",
        C::GraphicText(_) => "GRAPHIC TEXT",
        C::SetTextIndex(_) => "SET TEXT INDEX",
        C::SetGraphtextSize { .. } => "SET GRAPHTEXT SIZE",
        C::SetGraphtextRotation(_) => "SET GRAPHTEXT ROTATION",
        C::SetGraphtextPrecision(_) => "SET GRAPHTEXT PRECISION",
        C::SetGraphtextFont(_) => "SET GRAPHTEXT FONT",
        C::SetCharacterPath(_) => "SET CHARACTER PATH",
        C::SetGraphicsAreaWritingMode(_) => "SET GRAPHICS AREA WRITING MODE",
        C::SetBackgroundIndices(..) => "SET BACKGROUND INDICES",
        C::BeginPixelOperations { .. } => "BEGIN PIXEL OPERATIONS",
        C::SetPixelViewport { .. } => "SET PIXEL VIEWPORT",
        C::SetPixelBeamPosition(_) => "SET PIXEL BEAM POSITION",
        C::RasterWrite { .. } => "RASTER WRITE",
        C::RunlengthWrite(_) => "RUNLENGTH WRITE",
        C::Unknown { .. } => "unknown",
        C::EnterIncrementalPlotMode => "RS (incremental plot mode)",
        C::IncrementalPlot(_) => "incremental plot byte",
        C::Select4014CharacterSize(_) => "4014 character size",
        C::Select4014LineStyle(_) => "4014 line style",
        C::AnsiSequence(_) => "ignored ANSI",
        other => other.name(),
    }
}
/// How the summary names an ignored ANSI sequence: a CSI by its bytes (they are short: `ANSI
/// ESC [?38h`), a DCS or OSC by its introducer (`ANSI DCS ESC P;1;;q` for a sixel image, `ANSI
/// OSC ESC ]0`).
pub(super) fn ansi_kind(bytes: &[u8]) -> String {
    let text = |b: &[u8]| -> String { b.iter().map(|&c| char::from(c)).collect() };
    match bytes.first() {
        Some(b'[') => format!("ANSI ESC {}", text(&bytes[..bytes.len().min(16)])),
        Some(b'P') => {
            let end = bytes
                .iter()
                .skip(1)
                .position(|c| (0x40..=0x7E).contains(c))
                .map_or(bytes.len().min(16), |i| i + 2);
            format!("ANSI DCS ESC {}", text(&bytes[..end.min(16)]))
        }
        _ => {
            let end = bytes
                .iter()
                .position(|&c| c == b';')
                .unwrap_or(bytes.len().min(8));
            format!("ANSI OSC ESC {}", text(&bytes[..end]))
        }
    }
}
