//! The opcode table (`docs/tek4100-protocol.md` §5): for each `ESC` command we model, its opcode
//! bytes, its name and its parameter types — the table a decoder needs because parameters are
//! self-delimiting only by type (§1). The encoder, decoder and transcript all use it, so a
//! command's wire form is defined once: [`Command::to_params`] and [`Command::from_params`].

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
];

/// The table row for the opcode bytes after ESC, if we model it.
pub fn lookup(opcode: &[u8]) -> Option<&'static OpcodeInfo> {
    OPCODES.iter().find(|o| o.opcode == opcode)
}

fn info(opcode: &'static [u8]) -> &'static OpcodeInfo {
    // Every opcode passed here is a literal from OPCODES (checked by a test).
    // (the first byte and the length reject almost every row without a slice comparison: the
    // encoder asks for every command it emits)
    OPCODES
        .iter()
        .find(|o| {
            o.opcode.len() == opcode.len()
                && o.opcode.first() == opcode.first()
                && o.opcode == opcode
        })
        .unwrap_or(&OPCODES[0])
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
        let code: &'static [u8] = match self {
            Command::SelectCode(_) => b"%!",
            Command::Page => b"\x0c",
            Command::Move(_) => b"LF",
            Command::Draw(_) => b"LG",
            Command::DrawMarker(_) => b"LH",
            Command::GraphicText(_) => b"LT",
            Command::BeginPanelBoundary { .. } => b"LP",
            Command::EndPanel => b"LE",
            Command::SetDialogAreaVisibility(_) => b"LV",
            Command::SetDialogAreaLines(_) => b"LL",
            Command::ClearDialogScroll => b"LZ",
            Command::EnableDialogArea(_) => b"KA",
            Command::SetLineIndex(_) => b"ML",
            Command::SetLineStyle(_) => b"MV",
            Command::SetMarkerType(_) => b"MM",
            Command::SetFillPattern(_) => b"MP",
            Command::SetTextIndex(_) => b"MT",
            Command::SetGraphtextSize { .. } => b"MC",
            Command::SetGraphtextRotation(_) => b"MR",
            Command::SetGraphtextPrecision(_) => b"MQ",
            Command::SetGraphtextFont(_) => b"MF",
            Command::SetCharacterPath(_) => b"MN",
            Command::SetGraphicsAreaWritingMode(_) => b"MG",
            Command::SetBackgroundIndices(..) => b"MB",
            Command::SetColorMode { .. } => b"TM",
            Command::SetSurfaceColorMap { .. } => b"TG",
            Command::SetBackgroundColor(..) => b"TB",
            Command::SetGinCursorColor(..) => b"TC",
            Command::SetWindow { .. } => b"RW",
            Command::SetSurfaceDefinitions(_) => b"RD",
            Command::SetBorderVisibility(_) => b"RE",
            Command::SetFixupLevel(_) => b"RF",
            Command::BeginPixelOperations { .. } => b"RU",
            Command::SetPixelViewport { .. } => b"RS",
            Command::SetPixelBeamPosition(_) => b"RH",
            Command::RasterWrite { .. } => b"RP",
            Command::RunlengthWrite(_) => b"RL",
            Command::RenewView(_) => b"KN",
            Command::ClearView(_) => b"RK",
            Command::DeleteSegment(_) => b"SK",
            Command::SetFlaggingMode(_) => b"NF",
            Command::SetQueueSize(_) => b"NQ",
            Command::SetIgnoreDeletes(_) => b"KI",
            Command::SetEcho(_) => b"KE",
            Command::Cancel => b"KC",
            Command::EnterVectorMode
            | Command::EnterMarkerMode
            | Command::EnterAlphaMode
            | Command::VectorAddress(_)
            | Command::AlphaText(_)
            | Command::Unknown { .. } => return None,
        };
        Some(info(code))
    }

    /// The command's name: the spec's name for ESC commands, and "ENTER VECTOR MODE",
    /// "ENTER MARKER MODE", "ENTER ALPHA MODE", "VECTOR ADDRESS", "ALPHA TEXT", "UNKNOWN".
    pub fn name(&self) -> &'static str {
        match self {
            Command::EnterVectorMode => "ENTER VECTOR MODE",
            Command::EnterMarkerMode => "ENTER MARKER MODE",
            Command::EnterAlphaMode => "ENTER ALPHA MODE",
            Command::VectorAddress(_) => "VECTOR ADDRESS",
            Command::AlphaText(_) => "ALPHA TEXT",
            Command::Unknown { .. } => "UNKNOWN",
            other => other.opcode_info().map_or("UNKNOWN", |i| i.name),
        }
    }

    /// The parameters of an ESC command in wire order (empty for the others).
    pub fn to_params(&self) -> Vec<ParamValue<'_>> {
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
            | Command::SetGraphicsAreaWritingMode(v) => vec![P::Int(*v)],
            Command::Move(p) | Command::Draw(p) | Command::DrawMarker(p) => vec![P::Xy(*p)],
            Command::SetPixelBeamPosition(p) => vec![P::Xy(*p)],
            Command::GraphicText(t) => vec![P::CharArray(Cow::Borrowed(t))],
            Command::BeginPanelBoundary {
                start,
                draw_boundary,
            } => vec![P::Xy(*start), P::Int(*draw_boundary)],
            Command::SetGraphtextSize {
                width,
                height,
                spacing,
            } => vec![P::Int(*width), P::Int(*height), P::Int(*spacing)],
            Command::SetGraphtextRotation(r) => vec![P::Real(*r)],
            Command::SetBackgroundIndices(a, b) => vec![P::Int(*a), P::Int(*b)],
            Command::SetColorMode {
                coordinates,
                overlay,
                grey,
            } => vec![P::Int(*coordinates), P::Int(*overlay), P::Int(*grey)],
            Command::SetSurfaceColorMap { surface, entries } => {
                let flat: Vec<i16> = entries
                    .iter()
                    .flat_map(|e| [e.index, e.c1, e.c2, e.c3])
                    .collect();
                vec![P::Int(*surface), P::IntArray(Cow::Owned(flat))]
            }
            Command::SetBackgroundColor(a, b, c) | Command::SetGinCursorColor(a, b, c) => {
                vec![P::Int(*a), P::Int(*b), P::Int(*c)]
            }
            Command::SetWindow {
                lower_left,
                upper_right,
            } => vec![P::Xy(*lower_left), P::Xy(*upper_right)],
            Command::SetSurfaceDefinitions(v) => vec![P::IntArray(Cow::Borrowed(v))],
            Command::BeginPixelOperations {
                surface,
                alu_mode,
                bits_per_pixel,
            } => vec![P::Int(*surface), P::Int(*alu_mode), P::Int(*bits_per_pixel)],
            Command::SetPixelViewport { first, second } => vec![P::Xy(*first), P::Xy(*second)],
            Command::RasterWrite {
                pixel_count,
                packed,
            } => vec![P::Int(*pixel_count), P::CharArray(Cow::Borrowed(packed))],
            Command::RunlengthWrite(v) => vec![P::IntArray(Cow::Borrowed(v))],
            Command::Page
            | Command::EndPanel
            | Command::ClearDialogScroll
            | Command::Cancel
            | Command::EnterVectorMode
            | Command::EnterMarkerMode
            | Command::EnterAlphaMode
            | Command::VectorAddress(_)
            | Command::AlphaText(_)
            | Command::Unknown { .. } => Vec::new(),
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
        b"LT" => Command::GraphicText(ca(next()?)?),
        b"LP" => Command::BeginPanelBoundary {
            start: xy(next()?)?,
            draw_boundary: int(next()?)?,
        },
        b"MR" => match next()? {
            P::Real(r) => Command::SetGraphtextRotation(r),
            _ => return Err(BuildError::TypeMismatch),
        },
        b"TG" => {
            let surface = int(next()?)?;
            let flat = ia(next()?)?;
            if flat.len() % 4 != 0 {
                return Err(BuildError::NotQuadruples(flat.len()));
            }
            Command::SetSurfaceColorMap {
                surface,
                entries: flat
                    .chunks_exact(4)
                    .map(|q| ColorMapEntry {
                        index: q[0],
                        c1: q[1],
                        c2: q[2],
                        c3: q[3],
                    })
                    .collect(),
            }
        }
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
            assert_eq!(c.to_params(), params, "{}", a.name);
        }
    }
}
