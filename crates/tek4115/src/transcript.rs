//! Transcripts: a readable listing of a 4100-series byte stream, one command per line —
//! opcode letters, the spec's name, decoded parameters — used by `tunnelvis transcript` and by
//! snapshot tests of every stream the project writes.
//!
//! ```text
//! %! SELECT CODE 0
//! TM SET COLOR MODE 1 (RGB 0..100), overlay 1, colour 1
//! RW SET WINDOW (0, 0) (4095, 3276)
//! FF PAGE
//! ML SET LINE INDEX 5
//! GS ENTER VECTOR MODE
//!    VECTOR MOVE (10, 20)
//!    VECTOR DRAW (1023, 767)
//! US ENTER ALPHA MODE
//! RL RUNLENGTH WRITE 3 runs: 3×5 2×200 3×7
//! !! ERROR byte offset 812: expected …, found 0x05 ENQ in SET LINE INDEX
//! ```
//!
//! Vector addresses are labelled by what the terminal does with them under our reading of the
//! stream ([`crate::StreamMode`]): the first after GS is a MOVE, later ones DRAW, inside a panel
//! every address is a VERTEX, in marker mode a MARKER. RASTER WRITE pixels and RUNLENGTH WRITE
//! codes are decoded with the bits-per-pixel of the last BEGIN PIXEL OPERATIONS (runs shown as
//! `count×value`). With [`TranscriptOptions::offsets`] every line starts with the decimal byte
//! offset of the command.
//!
//! [`transcript`] and [`write_transcript`] decode in the strict grammar (problems are
//! `!! ERROR` lines); [`write_transcript_with`] takes the grammar, and in the lenient one
//! problems are `!! WARNING` lines that say what was done about them.

use std::fmt::Write as _;
use std::io;

use crate::color_mode;
use crate::command::{Command, Real, StreamMode, Xy};
use crate::decoder::{self, DecodeError, Decoded, Grammar, describe_byte};
use crate::emulator::tek4014;
use crate::pixel::{self, BitsPerPixel};

/// Transcript options.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TranscriptOptions {
    /// Prefix every line with the command's byte offset.
    pub offsets: bool,
    /// Show at most this many values of a long array (pixels, runs, colour-map entries),
    /// then `… (N more)`; `None` shows all.
    pub max_values: Option<usize>,
}

/// Counts from a transcript.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TranscriptStats {
    /// Commands listed.
    pub commands: usize,
    /// Error lines listed (strict grammar).
    pub errors: usize,
    /// Warning lines listed (lenient grammar).
    pub warnings: usize,
}

/// The transcript of `bytes` as a string (one line per command or error, each ending in `\n`).
pub fn transcript(bytes: &[u8], opts: TranscriptOptions) -> String {
    let mut out = Vec::new();
    // writing to a Vec cannot fail
    let _ = write_transcript(bytes, opts, &mut out);
    String::from_utf8_lossy(&out).into_owned()
}

/// Write the transcript of `bytes` (strict grammar) to `out`; returns how many commands and
/// errors it listed.
pub fn write_transcript(
    bytes: &[u8],
    opts: TranscriptOptions,
    out: impl io::Write,
) -> io::Result<TranscriptStats> {
    write_transcript_with(bytes, opts, Grammar::Strict, out)
}

/// Write the transcript of `bytes` decoded in `grammar` to `out`; returns how many commands,
/// errors and warnings it listed.
pub fn write_transcript_with(
    bytes: &[u8],
    opts: TranscriptOptions,
    grammar: Grammar,
    mut out: impl io::Write,
) -> io::Result<TranscriptStats> {
    let mut state = Lister {
        opts,
        ..Lister::default()
    };
    let mut stats = TranscriptStats::default();
    let mut line = String::new();
    for item in decoder::iter_with(bytes, grammar) {
        line.clear();
        match &item {
            Ok(d) => {
                stats.commands += 1;
                state.line(d, &mut line);
            }
            Err(e) => {
                if e.is_warning() {
                    stats.warnings += 1;
                } else {
                    stats.errors += 1;
                }
                state.error(e, &mut line);
            }
        }
        line.push('\n');
        out.write_all(line.as_bytes())?;
    }
    out.flush()?;
    Ok(stats)
}

#[derive(Debug, Default)]
struct Lister {
    opts: TranscriptOptions,
    mode: StreamMode,
    bpp: Option<BitsPerPixel>,
    in_panel: bool,
    first_after_gs: bool,
    coordinates: Option<i16>,
}

impl Lister {
    fn prefix(&self, offset: usize, out: &mut String) {
        if self.opts.offsets {
            let _ = write!(out, "{offset:>8}  ");
        }
    }

    fn error(&mut self, e: &DecodeError, out: &mut String) {
        self.prefix(e.command_offset, out);
        let what = if e.is_warning() { "WARNING" } else { "ERROR" };
        let _ = write!(out, "!! {what} {e}");
    }

    fn line(&mut self, d: &Decoded, out: &mut String) {
        self.prefix(d.offset, out);
        let cmd = &d.command;
        out.push_str(&letters(cmd));
        out.push(' ');
        match cmd {
            Command::VectorAddress(p) => {
                let what = match self.mode {
                    StreamMode::Marker => "MARKER",
                    _ if self.in_panel => "VERTEX",
                    _ if self.first_after_gs => "MOVE",
                    _ => "DRAW",
                };
                let _ = write!(out, "VECTOR {what} {}", xy(*p));
                self.first_after_gs = false;
            }
            Command::IncrementalPlot(b) => {
                let _ = write!(out, "INCREMENTAL {}", incremental(*b));
            }
            Command::Unknown { opcode, params } => {
                out.push_str("UNKNOWN ESC");
                for &b in opcode {
                    out.push(' ');
                    out.push_str(&byte_token(b));
                }
                if let Some(info) = crate::opcode::lookup(opcode) {
                    let _ = write!(out, " ({} cut short)", info.name);
                }
                if !params.is_empty() {
                    let _ = write!(out, " params {}", quoted(params));
                }
            }
            other => {
                out.push_str(other.name());
                let p = self.params(other);
                if !p.is_empty() {
                    out.push(' ');
                    out.push_str(&p);
                }
            }
        }
        // state after the command
        match cmd {
            Command::EnterVectorMode => self.first_after_gs = true,
            Command::BeginPanelBoundary { .. } => self.in_panel = true,
            Command::EndPanel => self.in_panel = false,
            Command::BeginPixelOperations { bits_per_pixel, .. } => {
                self.bpp = BitsPerPixel::from_param(*bits_per_pixel)
            }
            Command::SetColorMode { coordinates, .. } => self.coordinates = Some(*coordinates),
            _ => {}
        }
        self.mode = self.mode.after(cmd);
    }

    fn list<T>(&self, items: &[T], f: impl Fn(&T) -> String) -> String {
        let n = self.opts.max_values.unwrap_or(usize::MAX);
        let mut s: Vec<String> = items.iter().take(n).map(f).collect();
        if items.len() > n {
            s.push(format!("… ({} more)", items.len() - n));
        }
        s.join(" ")
    }

    fn params(&self, cmd: &Command) -> String {
        match cmd {
            Command::SetColorMode {
                coordinates,
                overlay,
                grey,
            } => {
                let name = match *coordinates {
                    color_mode::RGB_PERCENT => " (RGB 0..100)",
                    color_mode::CMY => " (CMY, inferred code)",
                    color_mode::HLS => " (HLS, inferred code)",
                    color_mode::MACHINE_RGB => " (machine RGB 0..255, inferred code)",
                    _ => "",
                };
                format!("{coordinates}{name}, overlay {overlay}, colour {grey}")
            }
            Command::SetSurfaceColorMap { surface, entries } => {
                format!(
                    "surface {surface}, {}: {}",
                    plural(entries.len(), "entry", "entries"),
                    self.list(entries, |e| format!(
                        "{}=({}, {}, {})",
                        e.index, e.c1, e.c2, e.c3
                    ))
                )
            }
            Command::SetBackgroundColor(a, b, c) | Command::SetGinCursorColor(a, b, c) => {
                format!("({a}, {b}, {c})")
            }
            Command::SetWindow {
                lower_left,
                upper_right,
            } => format!("{} {}", xy(*lower_left), xy(*upper_right)),
            Command::SetPixelViewport { first, second } => {
                let (x0, y0, x1, y1) = pixel::viewport_rect(*first, *second);
                format!(
                    "{} {} ({}×{} px)",
                    xy(*first),
                    xy(*second),
                    u32::from(x1 - x0) + 1,
                    u32::from(y1 - y0) + 1
                )
            }
            Command::BeginPanelBoundary {
                start,
                draw_boundary,
            } => format!("{} outline {draw_boundary}", xy(*start)),
            Command::SetFillPattern(v) if *v <= 0 => format!("{v} (solid, index {})", -v),
            Command::SetGraphtextSize {
                width,
                height,
                spacing,
            } => format!("width {width}, height {height}, spacing {spacing}"),
            Command::SetGraphtextRotation(r) => real(*r),
            Command::BeginPixelOperations {
                surface,
                alu_mode,
                bits_per_pixel,
            } => format!("surface {surface}, ALU {alu_mode}, {bits_per_pixel} bits/pixel"),
            Command::GraphicText(t) => quoted(t),
            Command::AlphaText(t) => quoted(t),
            Command::RasterWrite {
                pixel_count,
                packed,
            } => {
                let head = format!("{pixel_count} pixels, {} chars", packed.len());
                match (self.bpp, usize::try_from(*pixel_count)) {
                    (Some(bpp), Ok(n)) => match pixel::unpack_pixels(packed, n, bpp) {
                        Ok(v) => {
                            let runs = pixel::runs(&v, BitsPerPixel::new(1).unwrap_or(bpp));
                            let runs = merge_runs(&runs);
                            format!("{head}: {}", self.list(&runs, run))
                        }
                        Err(e) => format!("{head} (not decodable: {e})"),
                    },
                    _ => format!("{head}: {}", quoted(packed)),
                }
            }
            Command::Select4014CharacterSize(n) => {
                let (columns, lines) = crate::emulator::text::ALPHA_GRIDS[usize::from(*n).min(3)];
                format!("{n} ({columns} × {lines} characters)")
            }
            Command::Select4014LineStyle(code) => {
                let mut s = format!(
                    "{code} ({})",
                    STYLE_NAMES[usize::from(code & tek4014::PATTERN_BITS)]
                );
                if code & tek4014::DEFOCUSED != 0 {
                    s.push_str(", defocused");
                }
                if code & tek4014::WRITE_THROUGH != 0 {
                    s.push_str(", write-through");
                }
                s
            }
            Command::AnsiSequence(bytes) => format!("ESC {}", quoted(bytes)),
            Command::SetDialogAreaColorMap(entries) => format!(
                "{}: {}",
                plural(entries.len(), "entry", "entries"),
                self.list(entries, |e| format!(
                    "{}=({}, {}, {})",
                    e.index, e.c1, e.c2, e.c3
                ))
            ),
            Command::SetSegmentImageTransform {
                segment,
                x_scale,
                y_scale,
                rotation,
                position,
            } => format!(
                "segment {segment}, scale {} × {}, rotation {}°, pivot to {}",
                real(*x_scale),
                real(*y_scale),
                real(*rotation),
                xy(*position)
            ),
            Command::RunlengthWrite(codes) => match self.bpp {
                Some(bpp) => format!(
                    "{}: {}",
                    plural(codes.len(), "run", "runs"),
                    self.list(codes, |&c| match pixel::split_runlength(c, bpp) {
                        Ok((l, v)) => format!("{l}×{v}"),
                        Err(_) => format!("[{c}]"),
                    })
                ),
                None => format!(
                    "{} codes (no BEGIN PIXEL OPERATIONS yet): {}",
                    codes.len(),
                    self.list(codes, |c| c.to_string())
                ),
            },
            other => other
                .to_params()
                .iter()
                .map(|p| match p {
                    crate::opcode::ParamValue::Int(v) => v.to_string(),
                    crate::opcode::ParamValue::Real(r) => real(*r),
                    crate::opcode::ParamValue::Xy(p) => xy(*p),
                    crate::opcode::ParamValue::IntArray(a) => {
                        format!("[{}]", self.list(a, |v| v.to_string()))
                    }
                    crate::opcode::ParamValue::CharArray(c) => quoted(c),
                })
                .collect::<Vec<_>>()
                .join(" "),
        }
    }
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// Runs of equal values without the per-code length limit (for display).
fn merge_runs(runs: &[(u16, u8)]) -> Vec<(usize, u8)> {
    let mut out: Vec<(usize, u8)> = Vec::new();
    for &(l, v) in runs {
        match out.last_mut() {
            Some((n, last)) if *last == v => *n += usize::from(l),
            _ => out.push((usize::from(l), v)),
        }
    }
    out
}

fn run(&(n, v): &(usize, u8)) -> String {
    if n == 1 {
        v.to_string()
    } else {
        format!("{n}×{v}")
    }
}

/// The 4014 line patterns by their three bits (the names of SET LINE STYLE 0..7).
const STYLE_NAMES: [&str; 8] = [
    "solid",
    "dotted",
    "dot-dash",
    "short dash",
    "long dash",
    "dash-3-dot",
    "dot-long-dash",
    "long-gap dash",
];

/// What an incremental plot byte does.
fn incremental(b: u8) -> String {
    match tek4014::step_of(b) {
        None if b == b'P' => "PEN DOWN".into(),
        None => "PEN UP".into(),
        Some((dx, dy)) => {
            let h = [("left", -1), ("", 0), ("right", 1)];
            let v = [("down", -1), ("", 0), ("up", 1)];
            let name = |t: &[(&'static str, i32)], d: i32| {
                t.iter().find(|(_, k)| *k == d).map_or("", |(n, _)| *n)
            };
            let parts: Vec<&str> = [name(&h, dx), name(&v, dy)]
                .into_iter()
                .filter(|n| !n.is_empty())
                .collect();
            format!("STEP {} ({})", parts.join(" "), char::from(b))
        }
    }
}

/// The opcode column: ESC letters (`LG`, `%!`, `FF` for PAGE), `GS`/`US`/`FS`/`RS`, the 4014
/// escape character (`8`, `` ` ``, `^W` for ETB), `[`/`]`/`P` for ANSI sequences, two spaces for
/// addresses, incremental plot bytes and text, `??` for unknown sequences.
pub fn letters(cmd: &Command) -> String {
    match cmd {
        Command::EnterVectorMode => "GS".into(),
        Command::EnterMarkerMode => "FS".into(),
        Command::EnterAlphaMode => "US".into(),
        Command::EnterIncrementalPlotMode => "RS".into(),
        Command::VectorAddress(_) | Command::AlphaText(_) | Command::IncrementalPlot(_) => {
            "  ".into()
        }
        Command::Unknown { .. } => "??".into(),
        Command::Page => "FF".into(),
        Command::HardCopy => "^W".into(),
        Command::EnterGinMode => "^Z".into(),
        Command::StatusEnquiry => "^E".into(),
        Command::EndTekMode => "^C".into(),
        Command::Select4014CharacterSize(n) => format!("{} ", char::from(b'8' + n.min(&3))),
        Command::Select4014LineStyle(c) => format!("{} ", char::from(0x60 + c.min(&23))),
        Command::AnsiSequence(b) => format!("{} ", b.first().map_or('?', |&c| char::from(c))),
        other => other.opcode_info().map_or("??".into(), |i| {
            String::from_utf8_lossy(i.opcode).into_owned()
        }),
    }
}

fn xy(p: Xy) -> String {
    format!("({}, {})", p.x, p.y)
}

fn real(r: Real) -> String {
    let v = r.to_f64();
    if Real::from_f64(v) == Some(r) {
        format!("{v}")
    } else {
        format!("{v} ({}·2^{})", r.mantissa, r.exponent)
    }
}

fn byte_token(b: u8) -> String {
    if (0x21..=0x7E).contains(&b) {
        (b as char).to_string()
    } else {
        describe_byte(b)
    }
}

/// Bytes as a double-quoted string with `\r`, `\n`, `\t`, `\"`, `\\` and `\xNN` escapes.
pub fn quoted(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len() + 2);
    s.push('"');
    for &b in bytes {
        match b {
            b'"' => s.push_str("\\\""),
            b'\\' => s.push_str("\\\\"),
            b'\r' => s.push_str("\\r"),
            b'\n' => s.push_str("\\n"),
            b'\t' => s.push_str("\\t"),
            0x20..=0x7E => s.push(b as char),
            _ => {
                let _ = write!(s, "\\x{b:02X}");
            }
        }
    }
    s.push('"');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_for_common_commands() {
        let b = b"\x1b%%!0\x1bTM111\x1bMCB7C;\x1bML5\x1d\x20\x60\x60\x20\x40\x41\x1f\x1bRU!;8\x1bRL1p5\x1bML\x05";
        let t = transcript(
            b,
            TranscriptOptions {
                offsets: true,
                max_values: None,
            },
        );
        let want = "       0  %! SELECT CODE 0
       5  TM SET COLOR MODE 1 (RGB 0..100), overlay 1, colour 1
      11  ?? UNKNOWN ESC M C (SET GRAPHTEXT SIZE cut short) params \"B7C;\"
      18  ML SET LINE INDEX 5
      22  GS ENTER VECTOR MODE
      23     VECTOR MOVE (0, 0)
      28     VECTOR DRAW (4, 0)
      29  US ENTER ALPHA MODE
      30  RU BEGIN PIXEL OPERATIONS surface -1, ALU 11, 8 bits/pixel
      36  RL RUNLENGTH WRITE 1 run: 3×5
      42  !! ERROR byte offset 45: expected an integer byte (Hi-I 0x40..0x7F or Lo-I 0x20..0x3F) (integer parameter 1 of 1) in SET LINE INDEX, found 0x05 ENQ
";
        assert_eq!(t, want);
    }

    #[test]
    fn long_arrays_are_truncated_on_request() {
        let b = b"\x1bRU!;8\x1bRP68\x5F\x50\x22\x20\x5F\x50\x22\x20";
        let t = transcript(
            b,
            TranscriptOptions {
                offsets: false,
                max_values: Some(2),
            },
        );
        assert_eq!(
            t.lines().nth(1),
            Some("RP RASTER WRITE 6 pixels, 8 chars: 255 0 … (4 more)")
        );
    }
}
