//! The opcode table (`docs/tek4100-protocol.md` §5): for each `ESC` command we model, its opcode
//! bytes, its name and its parameter types — the table a decoder needs because parameters are
//! self-delimiting only by type (§1). The encoder, decoder and transcript all use it, so a
//! command's wire form is defined once: [`Command::to_params`] and [`Command::from_params`].
//!
//! Why one file of ~700 lines: the table, [`Command::opcode_info`], [`Command::to_params`] and
//! [`Command::from_params`] are four exhaustive lists of the same ~70 commands, one arm each;
//! keeping them side by side means a new command is added (and reviewed) in one place, and the
//! compiler's exhaustiveness checks point at this file alone.

use std::borrow::Cow;

use crate::command::{ColorMapEntry, Command, Real, Xy};

/// A parameter type (§2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ParamType {
    /// Integer.
    Int,
    /// Real (two integers).
    Real,
    /// xy address.
    Xy,
    /// Integer array.
    IntArray,
    /// Character array.
    CharArray,
}

/// One parameter value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ParamValue<'a> {
    /// Integer.
    Int(i16),
    /// Real.
    Real(Real),
    /// xy address.
    Xy(Xy),
    /// Integer array.
    IntArray(Cow<'a, [i16]>),
    /// Character array.
    CharArray(Cow<'a, [u8]>),
}

/// The most parameters any command in [`OPCODES`] takes (SET SEGMENT IMAGE TRANSFORM's five).
pub const MAX_PARAMS: usize = 5;

/// A command's parameters in wire order ([`Command::to_params`]), held inline: the encoder asks
/// for them for every command it writes, and a heap list per command showed in the profile.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Params<'a> {
    len: usize,
    items: [ParamValue<'a>; MAX_PARAMS],
}

impl<'a, const N: usize> From<[ParamValue<'a>; N]> for Params<'a> {
    /// The parameters `values` (N ≤ [`MAX_PARAMS`], checked at compile time).
    fn from(values: [ParamValue<'a>; N]) -> Self {
        const { assert!(N <= MAX_PARAMS) };
        let mut items = std::array::from_fn(|_| ParamValue::Int(0));
        for (slot, v) in items.iter_mut().zip(values) {
            *slot = v;
        }
        Params { len: N, items }
    }
}

impl<'a> Params<'a> {
    /// The parameters as a slice.
    pub fn as_slice(&self) -> &[ParamValue<'a>] {
        &self.items[..self.len]
    }
}

impl<'a> std::ops::Deref for Params<'a> {
    type Target = [ParamValue<'a>];
    fn deref(&self) -> &Self::Target {
        self.as_slice()
    }
}

impl<'a> IntoIterator for Params<'a> {
    type Item = ParamValue<'a>;
    type IntoIter = std::iter::Take<std::array::IntoIter<ParamValue<'a>, MAX_PARAMS>>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.into_iter().take(self.len)
    }
}

/// One row of the opcode table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OpcodeInfo {
    /// The bytes after ESC (`b"LG"`, `b"%!"`, `[0x0C]` for PAGE).
    pub opcode: &'static [u8],
    /// The command's name as in the spec (`"DRAW"`).
    pub name: &'static str,
    /// Parameter types in order.
    pub params: &'static [ParamType],
}

use ParamType::{CharArray as CA, Int as I, IntArray as IA, Real as R, Xy as XY};

macro_rules! op {
    ($code:expr, $name:expr, [$($p:expr),*]) => {
        OpcodeInfo { opcode: $code, name: $name, params: &[$($p),*] }
    };
}

/// Every ESC command modelled by [`Command`], in the order of the spec's §5 table.
pub const OPCODES: &[OpcodeInfo] = &[
    op!(b"%!", "SELECT CODE", [I]),
    op!(b"\x0c", "PAGE", []),
    op!(b"LF", "MOVE", [XY]),
    op!(b"LG", "DRAW", [XY]),
    op!(b"LH", "DRAW MARKER", [XY]),
    op!(b"LT", "GRAPHIC TEXT", [CA]),
    op!(b"LP", "BEGIN PANEL BOUNDARY", [XY, I]),
    op!(b"LE", "END PANEL", []),
    op!(b"LV", "SET DIALOG AREA VISIBILITY", [I]),
    op!(b"LL", "SET DIALOG AREA LINES", [I]),
    op!(b"LZ", "CLEAR DIALOG SCROLL", []),
    op!(b"KA", "ENABLE DIALOG AREA", [I]),
    op!(b"ML", "SET LINE INDEX", [I]),
    op!(b"MV", "SET LINE STYLE", [I]),
    op!(b"MM", "SET MARKER TYPE", [I]),
    op!(b"MP", "SET FILL PATTERN", [I]),
    op!(b"MT", "SET TEXT INDEX", [I]),
    op!(b"MC", "SET GRAPHTEXT SIZE", [I, I, I]),
    op!(b"MR", "SET GRAPHTEXT ROTATION", [R]),
    op!(b"MQ", "SET GRAPHTEXT PRECISION", [I]),
    op!(b"MF", "SET GRAPHTEXT FONT", [I]),
    op!(b"MN", "SET CHARACTER PATH", [I]),
    op!(b"MG", "SET GRAPHICS AREA WRITING MODE", [I]),
    op!(b"MB", "SET BACKGROUND INDICES", [I, I]),
    op!(b"TM", "SET COLOR MODE", [I, I, I]),
    op!(b"TG", "SET SURFACE COLOR MAP", [I, IA]),
    op!(b"TB", "SET BACKGROUND COLOR", [I, I, I]),
    op!(b"TC", "SET GIN CURSOR COLOR", [I, I, I]),
    op!(b"RW", "SET WINDOW", [XY, XY]),
    op!(b"RD", "SET SURFACE DEFINITIONS", [IA]),
    op!(b"RE", "SET BORDER VISIBILITY", [I]),
    op!(b"RF", "SET FIXUP LEVEL", [I]),
    op!(b"RU", "BEGIN PIXEL OPERATIONS", [I, I, I]),
    op!(b"RS", "SET PIXEL VIEWPORT", [XY, XY]),
    op!(b"RH", "SET PIXEL BEAM POSITION", [XY]),
    op!(b"RP", "RASTER WRITE", [I, CA]),
    op!(b"RL", "RUNLENGTH WRITE", [IA]),
    op!(b"KN", "RENEW VIEW", [I]),
    op!(b"RK", "CLEAR VIEW", [I]),
    op!(b"SK", "DELETE SEGMENT", [I]),
    op!(b"NF", "SET FLAGGING MODE", [I]),
    op!(b"NQ", "SET QUEUE SIZE", [I]),
    op!(b"KI", "SET IGNORE DELETES", [I]),
    op!(b"KE", "SET ECHO", [I]),
    op!(b"KC", "CANCEL", []),
    // 4014 escapes without parameters
    op!(b"\x17", "MAKE HARD COPY", []),
    op!(b"\x1a", "ENTER GIN MODE", []),
    op!(b"\x05", "ENQUIRE STATUS", []),
    op!(b"\x03", "END TEK MODE", []),
    // dialog area
    op!(b"LI", "SET DIALOG AREA INDEX", [I, I, I]),
    op!(b"TF", "SET DIALOG AREA COLOR MAP", [IA]),
    op!(b"LC", "SET DIALOG AREA CHARS", [I]),
    // segments
    op!(b"SO", "BEGIN SEGMENT", [I]),
    op!(b"SC", "END SEGMENT", []),
    op!(b"SP", "SET PIVOT POINT", [XY]),
    op!(b"SX", "SET SEGMENT POSITION", [I, XY]),
    op!(b"SI", "SET SEGMENT IMAGE TRANSFORM", [I, R, R, R, XY]),
    op!(b"SV", "SET SEGMENT VISIBILITY", [I, I]),
    op!(b"SH", "SET SEGMENT HIGHLIGHTING", [I, I]),
    op!(b"SS", "SET SEGMENT DISPLAY PRIORITY", [I, I]),
    op!(b"SD", "SET SEGMENT DETECTABILITY", [I, I]),
    op!(b"SM", "SET SEGMENT WRITING MODE", [I, I]),
    op!(b"SR", "RENAME SEGMENT", [I, I]),
    // views
    op!(b"RC", "SELECT VIEW", [I]),
    op!(b"RV", "SET VIEWPORT", [XY, XY]),
    op!(b"RA", "SET VIEW ATTRIBUTES", [I, I, I]),
    // fill patterns
    op!(b"MD", "BEGIN FILL PATTERN", [I, I, I]),
    op!(b"ME", "END FILL PATTERN", []),
];

/// The table row for the opcode bytes after ESC, if we model it.
pub fn lookup(opcode: &[u8]) -> Option<&'static OpcodeInfo> {
    OPCODES.iter().find(|o| o.opcode == opcode)
}

/// The index of `opcode`'s row in [`OPCODES`], computed at compile time by
/// [`Command::opcode_info`] (`const { row(b"LG") }`), so the encoder's per-command lookup is a
/// jump table rather than a search; an opcode missing from the table fails the build.
const fn row(opcode: &[u8]) -> usize {
    let mut i = 0;
    while i < OPCODES.len() {
        let code = OPCODES[i].opcode;
        if code.len() == opcode.len() {
            let mut k = 0;
            while k < code.len() && code[k] == opcode[k] {
                k += 1;
            }
            if k == code.len() {
                return i;
            }
        }
        i += 1;
    }
    panic!("opcode missing from OPCODES")
}

/// Why parameters do not form a command (the decoder reports it with the command's offset).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BuildError {
    /// SET SURFACE COLOR MAP's array is not a whole number of quadruples.
    NotQuadruples(usize),
    /// The values do not match the opcode's parameter types (an internal mismatch).
    TypeMismatch,
}

impl Command {
    /// The table row of an ESC command, `None` for GS/US/FS, vector addresses, alpha text and
    /// [`Command::Unknown`].
    pub fn opcode_info(&self) -> Option<&'static OpcodeInfo> {
        let row = match self {
            Command::SelectCode(_) => const { row(b"%!") },
            Command::Page => const { row(b"\x0c") },
            Command::Move(_) => const { row(b"LF") },
            Command::Draw(_) => const { row(b"LG") },
            Command::DrawMarker(_) => const { row(b"LH") },
            Command::GraphicText(_) => const { row(b"LT") },
            Command::BeginPanelBoundary { .. } => const { row(b"LP") },
            Command::EndPanel => const { row(b"LE") },
            Command::SetDialogAreaVisibility(_) => const { row(b"LV") },
            Command::SetDialogAreaLines(_) => const { row(b"LL") },
            Command::ClearDialogScroll => const { row(b"LZ") },
            Command::EnableDialogArea(_) => const { row(b"KA") },
            Command::SetLineIndex(_) => const { row(b"ML") },
            Command::SetLineStyle(_) => const { row(b"MV") },
            Command::SetMarkerType(_) => const { row(b"MM") },
            Command::SetFillPattern(_) => const { row(b"MP") },
            Command::SetTextIndex(_) => const { row(b"MT") },
            Command::SetGraphtextSize { .. } => const { row(b"MC") },
            Command::SetGraphtextRotation(_) => const { row(b"MR") },
            Command::SetGraphtextPrecision(_) => const { row(b"MQ") },
            Command::SetGraphtextFont(_) => const { row(b"MF") },
            Command::SetCharacterPath(_) => const { row(b"MN") },
            Command::SetGraphicsAreaWritingMode(_) => const { row(b"MG") },
            Command::SetBackgroundIndices(..) => const { row(b"MB") },
            Command::SetColorMode { .. } => const { row(b"TM") },
            Command::SetSurfaceColorMap { .. } => const { row(b"TG") },
            Command::SetBackgroundColor(..) => const { row(b"TB") },
            Command::SetGinCursorColor(..) => const { row(b"TC") },
            Command::SetWindow { .. } => const { row(b"RW") },
            Command::SetSurfaceDefinitions(_) => const { row(b"RD") },
            Command::SetBorderVisibility(_) => const { row(b"RE") },
            Command::SetFixupLevel(_) => const { row(b"RF") },
            Command::BeginPixelOperations { .. } => const { row(b"RU") },
            Command::SetPixelViewport { .. } => const { row(b"RS") },
            Command::SetPixelBeamPosition(_) => const { row(b"RH") },
            Command::RasterWrite { .. } => const { row(b"RP") },
            Command::RunlengthWrite(_) => const { row(b"RL") },
            Command::RenewView(_) => const { row(b"KN") },
            Command::ClearView(_) => const { row(b"RK") },
            Command::DeleteSegment(_) => const { row(b"SK") },
            Command::SetFlaggingMode(_) => const { row(b"NF") },
            Command::SetQueueSize(_) => const { row(b"NQ") },
            Command::SetIgnoreDeletes(_) => const { row(b"KI") },
            Command::SetEcho(_) => const { row(b"KE") },
            Command::Cancel => const { row(b"KC") },
            Command::HardCopy => const { row(b"\x17") },
            Command::EnterGinMode => const { row(b"\x1a") },
            Command::StatusEnquiry => const { row(b"\x05") },
            Command::EndTekMode => const { row(b"\x03") },
            Command::SetDialogAreaIndex { .. } => const { row(b"LI") },
            Command::SetDialogAreaColorMap(_) => const { row(b"TF") },
            Command::SetDialogAreaChars(_) => const { row(b"LC") },
            Command::BeginSegment(_) => const { row(b"SO") },
            Command::EndSegment => const { row(b"SC") },
            Command::SetPivotPoint(_) => const { row(b"SP") },
            Command::SetSegmentPosition { .. } => const { row(b"SX") },
            Command::SetSegmentImageTransform { .. } => const { row(b"SI") },
            Command::SetSegmentVisibility { .. } => const { row(b"SV") },
            Command::SetSegmentHighlighting { .. } => const { row(b"SH") },
            Command::SetSegmentPriority { .. } => const { row(b"SS") },
            Command::SetSegmentDetectability { .. } => const { row(b"SD") },
            Command::SetSegmentWritingMode { .. } => const { row(b"SM") },
            Command::RenameSegment { .. } => const { row(b"SR") },
            Command::SelectView(_) => const { row(b"RC") },
            Command::SetViewport { .. } => const { row(b"RV") },
            Command::SetViewAttributes { .. } => const { row(b"RA") },
            Command::BeginFillPattern { .. } => const { row(b"MD") },
            Command::EndFillPattern => const { row(b"ME") },
            Command::EnterVectorMode
            | Command::EnterMarkerMode
            | Command::EnterAlphaMode
            | Command::EnterIncrementalPlotMode
            | Command::IncrementalPlot(_)
            | Command::Select4014CharacterSize(_)
            | Command::Select4014LineStyle(_)
            | Command::AnsiSequence(_)
            | Command::VectorAddress(_)
            | Command::AlphaText(_)
            | Command::Unknown { .. } => return None,
        };
        Some(&OPCODES[row])
    }

    /// The command's name: the spec's name for ESC commands, and "ENTER VECTOR MODE",
    /// "ENTER MARKER MODE", "ENTER ALPHA MODE", "ENTER INCREMENTAL PLOT MODE", "INCREMENTAL
    /// PLOT", "SELECT 4014 CHARACTER SIZE", "SELECT 4014 LINE STYLE", "IGNORED ANSI", "VECTOR
    /// ADDRESS", "ALPHA TEXT", "UNKNOWN".
    pub fn name(&self) -> &'static str {
        match self {
            Command::EnterVectorMode => "ENTER VECTOR MODE",
            Command::EnterMarkerMode => "ENTER MARKER MODE",
            Command::EnterAlphaMode => "ENTER ALPHA MODE",
            Command::EnterIncrementalPlotMode => "ENTER INCREMENTAL PLOT MODE",
            Command::IncrementalPlot(_) => "INCREMENTAL PLOT",
            Command::Select4014CharacterSize(_) => "SELECT 4014 CHARACTER SIZE",
            Command::Select4014LineStyle(_) => "SELECT 4014 LINE STYLE",
            Command::AnsiSequence(_) => "IGNORED ANSI",
            Command::VectorAddress(_) => "VECTOR ADDRESS",
            Command::AlphaText(_) => "ALPHA TEXT",
            Command::Unknown { .. } => "UNKNOWN",
            other => other.opcode_info().map_or("UNKNOWN", |i| i.name),
        }
    }

    /// The parameters of an ESC command in wire order (empty for the others).
    pub fn to_params(&self) -> Params<'_> {
        use ParamValue as P;
        match self {
            Command::SelectCode(v)
            | Command::SetDialogAreaVisibility(v)
            | Command::SetDialogAreaLines(v)
            | Command::EnableDialogArea(v)
            | Command::SetFlaggingMode(v)
            | Command::SetQueueSize(v)
            | Command::SetIgnoreDeletes(v)
            | Command::SetEcho(v)
            | Command::RenewView(v)
            | Command::ClearView(v)
            | Command::DeleteSegment(v)
            | Command::SetBorderVisibility(v)
            | Command::SetFixupLevel(v)
            | Command::SetLineIndex(v)
            | Command::SetLineStyle(v)
            | Command::SetMarkerType(v)
            | Command::SetFillPattern(v)
            | Command::SetTextIndex(v)
            | Command::SetGraphtextPrecision(v)
            | Command::SetGraphtextFont(v)
            | Command::SetCharacterPath(v)
            | Command::SetGraphicsAreaWritingMode(v)
            | Command::SetDialogAreaChars(v)
            | Command::BeginSegment(v)
            | Command::SelectView(v) => Params::from([P::Int(*v)]),
            Command::SetPivotPoint(p) => Params::from([P::Xy(*p)]),
            Command::SetSegmentPosition { segment, position } => {
                Params::from([P::Int(*segment), P::Xy(*position)])
            }
            Command::SetSegmentImageTransform {
                segment,
                x_scale,
                y_scale,
                rotation,
                position,
            } => Params::from([
                P::Int(*segment),
                P::Real(*x_scale),
                P::Real(*y_scale),
                P::Real(*rotation),
                P::Xy(*position),
            ]),
            Command::SetSegmentVisibility {
                segment: a,
                visible: b,
            }
            | Command::SetSegmentHighlighting {
                segment: a,
                highlighted: b,
            }
            | Command::SetSegmentPriority {
                segment: a,
                priority: b,
            }
            | Command::SetSegmentDetectability {
                segment: a,
                detectable: b,
            }
            | Command::SetSegmentWritingMode {
                segment: a,
                mode: b,
            }
            | Command::RenameSegment { old: a, new: b } => Params::from([P::Int(*a), P::Int(*b)]),
            Command::SetViewport {
                lower_left,
                upper_right,
            } => Params::from([P::Xy(*lower_left), P::Xy(*upper_right)]),
            Command::SetViewAttributes {
                surface: a,
                wipe_index: b,
                border_index: c,
            }
            | Command::BeginFillPattern {
                pattern: a,
                width: b,
                height: c,
            }
            | Command::SetDialogAreaIndex {
                character: a,
                character_background: b,
                background: c,
            } => Params::from([P::Int(*a), P::Int(*b), P::Int(*c)]),
            Command::SetDialogAreaColorMap(entries) => {
                let flat: Vec<i16> = entries
                    .iter()
                    .flat_map(|e| [e.index, e.c1, e.c2, e.c3])
                    .collect();
                Params::from([P::IntArray(Cow::Owned(flat))])
            }
            Command::Move(p) | Command::Draw(p) | Command::DrawMarker(p) => {
                Params::from([P::Xy(*p)])
            }
            Command::SetPixelBeamPosition(p) => Params::from([P::Xy(*p)]),
            Command::GraphicText(t) => Params::from([P::CharArray(Cow::Borrowed(t))]),
            Command::BeginPanelBoundary {
                start,
                draw_boundary,
            } => Params::from([P::Xy(*start), P::Int(*draw_boundary)]),
            Command::SetGraphtextSize {
                width,
                height,
                spacing,
            } => Params::from([P::Int(*width), P::Int(*height), P::Int(*spacing)]),
            Command::SetGraphtextRotation(r) => Params::from([P::Real(*r)]),
            Command::SetBackgroundIndices(a, b) => Params::from([P::Int(*a), P::Int(*b)]),
            Command::SetColorMode {
                coordinates,
                overlay,
                grey,
            } => Params::from([P::Int(*coordinates), P::Int(*overlay), P::Int(*grey)]),
            Command::SetSurfaceColorMap { surface, entries } => {
                let flat: Vec<i16> = entries
                    .iter()
                    .flat_map(|e| [e.index, e.c1, e.c2, e.c3])
                    .collect();
                Params::from([P::Int(*surface), P::IntArray(Cow::Owned(flat))])
            }
            Command::SetBackgroundColor(a, b, c) | Command::SetGinCursorColor(a, b, c) => {
                Params::from([P::Int(*a), P::Int(*b), P::Int(*c)])
            }
            Command::SetWindow {
                lower_left,
                upper_right,
            } => Params::from([P::Xy(*lower_left), P::Xy(*upper_right)]),
            Command::SetSurfaceDefinitions(v) => Params::from([P::IntArray(Cow::Borrowed(v))]),
            Command::BeginPixelOperations {
                surface,
                alu_mode,
                bits_per_pixel,
            } => Params::from([P::Int(*surface), P::Int(*alu_mode), P::Int(*bits_per_pixel)]),
            Command::SetPixelViewport { first, second } => {
                Params::from([P::Xy(*first), P::Xy(*second)])
            }
            Command::RasterWrite {
                pixel_count,
                packed,
            } => Params::from([P::Int(*pixel_count), P::CharArray(Cow::Borrowed(packed))]),
            Command::RunlengthWrite(v) => Params::from([P::IntArray(Cow::Borrowed(v))]),
            Command::Page
            | Command::EndPanel
            | Command::ClearDialogScroll
            | Command::Cancel
            | Command::HardCopy
            | Command::EnterGinMode
            | Command::StatusEnquiry
            | Command::EndTekMode
            | Command::EndSegment
            | Command::EndFillPattern
            | Command::EnterVectorMode
            | Command::EnterMarkerMode
            | Command::EnterAlphaMode
            | Command::EnterIncrementalPlotMode
            | Command::IncrementalPlot(_)
            | Command::Select4014CharacterSize(_)
            | Command::Select4014LineStyle(_)
            | Command::AnsiSequence(_)
            | Command::VectorAddress(_)
            | Command::AlphaText(_)
            | Command::Unknown { .. } => Params::from([]),
        }
    }

    /// Build the command for a table row from parameters parsed by its types.
    pub fn from_params(
        info: &OpcodeInfo,
        params: Vec<ParamValue<'static>>,
    ) -> Result<Command, BuildError> {
        use ParamValue as P;
        let mut it = params.into_iter();
        let mut int = || match it.next() {
            Some(P::Int(v)) => Ok(v),
            _ => Err(BuildError::TypeMismatch),
        };
        let code = info.opcode;
        let single_int = |v: i16| -> Option<Command> {
            Some(match code {
                b"%!" => Command::SelectCode(v),
                b"LV" => Command::SetDialogAreaVisibility(v),
                b"LL" => Command::SetDialogAreaLines(v),
                b"KA" => Command::EnableDialogArea(v),
                b"ML" => Command::SetLineIndex(v),
                b"MV" => Command::SetLineStyle(v),
                b"MM" => Command::SetMarkerType(v),
                b"MP" => Command::SetFillPattern(v),
                b"MT" => Command::SetTextIndex(v),
                b"MQ" => Command::SetGraphtextPrecision(v),
                b"MF" => Command::SetGraphtextFont(v),
                b"MN" => Command::SetCharacterPath(v),
                b"MG" => Command::SetGraphicsAreaWritingMode(v),
                b"RE" => Command::SetBorderVisibility(v),
                b"RF" => Command::SetFixupLevel(v),
                b"KN" => Command::RenewView(v),
                b"RK" => Command::ClearView(v),
                b"SK" => Command::DeleteSegment(v),
                b"NF" => Command::SetFlaggingMode(v),
                b"NQ" => Command::SetQueueSize(v),
                b"KI" => Command::SetIgnoreDeletes(v),
                b"KE" => Command::SetEcho(v),
                b"LC" => Command::SetDialogAreaChars(v),
                b"SO" => Command::BeginSegment(v),
                b"RC" => Command::SelectView(v),
                _ => return None,
            })
        };
        if info.params == [ParamType::Int] {
            let v = int()?;
            return single_int(v).ok_or(BuildError::TypeMismatch);
        }
        match code {
            b"\x0c" => Ok(Command::Page),
            b"LE" => Ok(Command::EndPanel),
            b"LZ" => Ok(Command::ClearDialogScroll),
            b"KC" => Ok(Command::Cancel),
            b"\x17" => Ok(Command::HardCopy),
            b"\x1a" => Ok(Command::EnterGinMode),
            b"\x05" => Ok(Command::StatusEnquiry),
            b"\x03" => Ok(Command::EndTekMode),
            b"SC" => Ok(Command::EndSegment),
            b"ME" => Ok(Command::EndFillPattern),
            b"SV" => Ok(Command::SetSegmentVisibility {
                segment: int()?,
                visible: int()?,
            }),
            b"SH" => Ok(Command::SetSegmentHighlighting {
                segment: int()?,
                highlighted: int()?,
            }),
            b"SS" => Ok(Command::SetSegmentPriority {
                segment: int()?,
                priority: int()?,
            }),
            b"SD" => Ok(Command::SetSegmentDetectability {
                segment: int()?,
                detectable: int()?,
            }),
            b"SM" => Ok(Command::SetSegmentWritingMode {
                segment: int()?,
                mode: int()?,
            }),
            b"SR" => Ok(Command::RenameSegment {
                old: int()?,
                new: int()?,
            }),
            b"RA" => Ok(Command::SetViewAttributes {
                surface: int()?,
                wipe_index: int()?,
                border_index: int()?,
            }),
            b"MD" => Ok(Command::BeginFillPattern {
                pattern: int()?,
                width: int()?,
                height: int()?,
            }),
            b"LI" => Ok(Command::SetDialogAreaIndex {
                character: int()?,
                character_background: int()?,
                background: int()?,
            }),
            b"MC" => Ok(Command::SetGraphtextSize {
                width: int()?,
                height: int()?,
                spacing: int()?,
            }),
            b"MB" => Ok(Command::SetBackgroundIndices(int()?, int()?)),
            b"TM" => Ok(Command::SetColorMode {
                coordinates: int()?,
                overlay: int()?,
                grey: int()?,
            }),
            b"TB" => Ok(Command::SetBackgroundColor(int()?, int()?, int()?)),
            b"TC" => Ok(Command::SetGinCursorColor(int()?, int()?, int()?)),
            b"RU" => Ok(Command::BeginPixelOperations {
                surface: int()?,
                alu_mode: int()?,
                bits_per_pixel: int()?,
            }),
            _ => build_mixed(code, it),
        }
    }
}

fn build_mixed(
    code: &[u8],
    mut it: impl Iterator<Item = ParamValue<'static>>,
) -> Result<Command, BuildError> {
    use ParamValue as P;
    let mut next = || it.next().ok_or(BuildError::TypeMismatch);
    let xy = |v: ParamValue<'static>| match v {
        P::Xy(p) => Ok(p),
        _ => Err(BuildError::TypeMismatch),
    };
    let int = |v: ParamValue<'static>| match v {
        P::Int(p) => Ok(p),
        _ => Err(BuildError::TypeMismatch),
    };
    let ia = |v: ParamValue<'static>| match v {
        P::IntArray(p) => Ok(p.into_owned()),
        _ => Err(BuildError::TypeMismatch),
    };
    let ca = |v: ParamValue<'static>| match v {
        P::CharArray(p) => Ok(p.into_owned()),
        _ => Err(BuildError::TypeMismatch),
    };
    Ok(match code {
        b"LF" => Command::Move(xy(next()?)?),
        b"LG" => Command::Draw(xy(next()?)?),
        b"LH" => Command::DrawMarker(xy(next()?)?),
        b"RH" => Command::SetPixelBeamPosition(xy(next()?)?),
        b"SP" => Command::SetPivotPoint(xy(next()?)?),
        b"SX" => Command::SetSegmentPosition {
            segment: int(next()?)?,
            position: xy(next()?)?,
        },
        b"SI" => {
            let segment = int(next()?)?;
            let mut real = || match next()? {
                P::Real(r) => Ok(r),
                _ => Err(BuildError::TypeMismatch),
            };
            Command::SetSegmentImageTransform {
                segment,
                x_scale: real()?,
                y_scale: real()?,
                rotation: real()?,
                position: xy(next()?)?,
            }
        }
        b"RV" => Command::SetViewport {
            lower_left: xy(next()?)?,
            upper_right: xy(next()?)?,
        },
        b"TF" => Command::SetDialogAreaColorMap(quadruples(&ia(next()?)?)?),
        b"LT" => Command::GraphicText(ca(next()?)?),
        b"LP" => Command::BeginPanelBoundary {
            start: xy(next()?)?,
            draw_boundary: int(next()?)?,
        },
        b"MR" => match next()? {
            P::Real(r) => Command::SetGraphtextRotation(r),
            _ => return Err(BuildError::TypeMismatch),
        },
        b"TG" => Command::SetSurfaceColorMap {
            surface: int(next()?)?,
            entries: quadruples(&ia(next()?)?)?,
        },
        b"RW" => Command::SetWindow {
            lower_left: xy(next()?)?,
            upper_right: xy(next()?)?,
        },
        b"RS" => Command::SetPixelViewport {
            first: xy(next()?)?,
            second: xy(next()?)?,
        },
        b"RD" => Command::SetSurfaceDefinitions(ia(next()?)?),
        b"RP" => Command::RasterWrite {
            pixel_count: int(next()?)?,
            packed: ca(next()?)?,
        },
        b"RL" => Command::RunlengthWrite(ia(next()?)?),
        _ => return Err(BuildError::TypeMismatch),
    })
}

/// Colour-map quadruples (index, c1, c2, c3) from a flat integer array.
fn quadruples(flat: &[i16]) -> Result<Vec<ColorMapEntry>, BuildError> {
    if !flat.len().is_multiple_of(4) {
        return Err(BuildError::NotQuadruples(flat.len()));
    }
    Ok(flat
        .chunks_exact(4)
        .map(|q| ColorMapEntry {
            index: q[0],
            c1: q[1],
            c2: q[2],
            c3: q[3],
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opcodes_are_unique_and_every_row_builds() {
        for (i, a) in OPCODES.iter().enumerate() {
            for b in &OPCODES[i + 1..] {
                assert_ne!(a.opcode, b.opcode);
            }
            let params: Vec<ParamValue<'static>> = a
                .params
                .iter()
                .map(|t| match t {
                    ParamType::Int => ParamValue::Int(0),
                    ParamType::Real => ParamValue::Real(Real::default()),
                    ParamType::Xy => ParamValue::Xy(Xy::default()),
                    ParamType::IntArray => ParamValue::IntArray(Cow::Owned(vec![])),
                    ParamType::CharArray => ParamValue::CharArray(Cow::Owned(vec![])),
                })
                .collect();
            let c = Command::from_params(a, params.clone())
                .unwrap_or_else(|e| panic!("{}: {e:?}", a.name));
            assert_eq!(c.opcode_info(), Some(a), "{}", a.name);
            assert_eq!(c.name(), a.name);
            assert_eq!(c.to_params().as_slice(), params.as_slice(), "{}", a.name);
        }
    }
}
