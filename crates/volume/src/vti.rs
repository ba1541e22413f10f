//! VTK XML ImageData (`.vti`) reader, hand-written and careful with untrusted bytes.
//!
//! Supported: `<VTKFile type="ImageData">` with `byte_order` Little/BigEndian, `header_type`
//! UInt32 (default) or UInt64, `compressor` none or `vtkZLibDataCompressor`; one or more
//! `<Piece Extent=…>` inside `WholeExtent`; `<PointData>` arrays (or `<CellData>` arrays, whose
//! grid is the cells) of any VTK numeric type with one component; data `format="ascii"`,
//! `"binary"` (base64, inline) or `"appended"` with `<AppendedData encoding="raw">` or `"base64"`.
//!
//! Binary blocks follow VTK's layout: uncompressed = one header integer (byte count) then the
//! bytes; zlib = `[nblocks, block_size, last_block_size, csize₁ … csizeₙ]` then the compressed
//! blocks (`last_block_size = 0` means the last block is full). In base64 the header and the data
//! are encoded as separate base64 streams (what VTK writes); a single joint stream is also read.
//!
//! The volume is read into memory (VTK files are small compared with the raw streams); errors
//! name the byte offset.

use crate::error::VolumeError;
use crate::source::{Dims, Volume, check_plane};
use base64::Engine;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Which array to read and whether point or cell data.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ArraySelection {
    /// Array `Name`; `None` = the `Scalars` attribute of PointData, else its first array.
    pub name: Option<String>,
    /// Read negative values as 0 (see [`crate::raw::RawFormat::clamp_negative`]).
    pub clamp_negative: bool,
}

/// A parsed `.vti`: the selected array as a [`Volume`], with its geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageData {
    /// The densities (validated: ≥ 0 or +∞).
    pub volume: Volume,
    /// Origin.
    pub origin: [f64; 3],
    /// Spacing.
    pub spacing: [f64; 3],
    /// Names of all arrays in the file (point and cell data).
    pub arrays: Vec<String>,
}

/// An XML start tag: name, attributes, byte range of the tag.
#[derive(Debug, Clone)]
struct Tag {
    name: String,
    attrs: Vec<(String, String)>,
    start: usize,
    end: usize,
    closing: bool,
    self_closing: bool,
}

impl Tag {
    fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

struct Parser<'a> {
    path: PathBuf,
    bytes: &'a [u8],
}

impl<'a> Parser<'a> {
    fn err(&self, offset: usize, msg: impl Into<String>) -> VolumeError {
        VolumeError::at_offset(&self.path, offset, msg)
    }

    /// The next tag at or after `pos` (skipping `<?…?>`, comments and text). `None` at the end.
    fn next_tag(&self, mut pos: usize) -> Result<Option<Tag>, VolumeError> {
        let b = self.bytes;
        loop {
            let Some(lt) = find(b, pos, b"<") else {
                return Ok(None);
            };
            if b[lt..].starts_with(b"<?") {
                pos = find(b, lt, b"?>").ok_or_else(|| self.err(lt, "unterminated <?…?>"))? + 2;
                continue;
            }
            if b[lt..].starts_with(b"<!--") {
                pos = find(b, lt, b"-->").ok_or_else(|| self.err(lt, "unterminated comment"))? + 3;
                continue;
            }
            return self.parse_tag(lt).map(Some);
        }
    }

    fn parse_tag(&self, lt: usize) -> Result<Tag, VolumeError> {
        let b = self.bytes;
        let mut p = lt + 1;
        let closing = b.get(p) == Some(&b'/');
        if closing {
            p += 1;
        }
        let name_start = p;
        while p < b.len() && (b[p].is_ascii_alphanumeric() || b[p] == b'_' || b[p] == b':') {
            p += 1;
        }
        if p == name_start {
            return Err(self.err(lt, "expected a tag name after '<'"));
        }
        let name = String::from_utf8_lossy(&b[name_start..p]).into_owned();
        let mut attrs = Vec::new();
        loop {
            while p < b.len() && b[p].is_ascii_whitespace() {
                p += 1;
            }
            match b.get(p) {
                None => return Err(self.err(lt, format!("unterminated <{name}> tag"))),
                Some(b'>') => {
                    return Ok(Tag {
                        name,
                        attrs,
                        start: lt,
                        end: p + 1,
                        closing,
                        self_closing: false,
                    });
                }
                Some(b'/') if b.get(p + 1) == Some(&b'>') => {
                    return Ok(Tag {
                        name,
                        attrs,
                        start: lt,
                        end: p + 2,
                        closing,
                        self_closing: true,
                    });
                }
                _ => {}
            }
            let ks = p;
            while p < b.len() && !b[p].is_ascii_whitespace() && b[p] != b'=' && b[p] != b'>' {
                p += 1;
            }
            let key = String::from_utf8_lossy(&b[ks..p]).into_owned();
            while p < b.len() && b[p].is_ascii_whitespace() {
                p += 1;
            }
            if b.get(p) != Some(&b'=') {
                return Err(self.err(p, format!("attribute {key} of <{name}>: expected '='")));
            }
            p += 1;
            while p < b.len() && b[p].is_ascii_whitespace() {
                p += 1;
            }
            let quote = match b.get(p) {
                Some(&q) if q == b'"' || q == b'\'' => q,
                _ => {
                    return Err(
                        self.err(p, format!("attribute {key} of <{name}>: expected a quote"))
                    );
                }
            };
            let vs = p + 1;
            let ve = b[vs..]
                .iter()
                .position(|&c| c == quote)
                .map(|x| x + vs)
                .ok_or_else(|| self.err(vs, format!("attribute {key}: unterminated value")))?;
            let value = unescape(&String::from_utf8_lossy(&b[vs..ve]));
            attrs.push((key, value));
            p = ve + 1;
        }
    }
}

fn find(hay: &[u8], from: usize, needle: &[u8]) -> Option<usize> {
    if from >= hay.len() {
        return None;
    }
    hay[from..]
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|x| x + from)
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "Int8" | "Char" => Scalar::I8,
            "UInt8" | "UnsignedChar" => Scalar::U8,
            "Int16" => Scalar::I16,
            "UInt16" => Scalar::U16,
            "Int32" => Scalar::I32,
            "UInt32" => Scalar::U32,
            "Int64" => Scalar::I64,
            "UInt64" => Scalar::U64,
            "Float32" => Scalar::F32,
            "Float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }
    fn decode(self, b: &[u8], big: bool) -> f64 {
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                (if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }) as f64
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => num!(i16, 2),
            Scalar::U16 => num!(u16, 2),
            Scalar::I32 => num!(i32, 4),
            Scalar::U32 => num!(u32, 4),
            Scalar::I64 => num!(i64, 8),
            Scalar::U64 => num!(u64, 8),
            Scalar::F32 => num!(f32, 4),
            Scalar::F64 => num!(f64, 8),
        }
    }
}

struct Format {
    big: bool,
    header64: bool,
    zlib: bool,
}

impl Format {
    fn header_size(&self) -> usize {
        if self.header64 { 8 } else { 4 }
    }
    fn header_word(&self, b: &[u8]) -> u64 {
        if self.header64 {
            Scalar::U64.decode(b, self.big) as u64
        } else {
            Scalar::U32.decode(b, self.big) as u64
        }
    }
}

/// Parse extents "x0 x1 y0 y1 z0 z1".
fn extent(p: &Parser, tag: &Tag, key: &str) -> Result<[i64; 6], VolumeError> {
    let s = tag
        .attr(key)
        .ok_or_else(|| p.err(tag.start, format!("<{}> has no {key}", tag.name)))?;
    let v: Vec<i64> = s
        .split_ascii_whitespace()
        .map(|x| x.parse::<i64>())
        .collect::<Result<_, _>>()
        .map_err(|_| p.err(tag.start, format!("{key}=\"{s}\": expected six integers")))?;
    if v.len() != 6 || v[1] < v[0] || v[3] < v[2] || v[5] < v[4] {
        return Err(p.err(
            tag.start,
            format!("{key}=\"{s}\": expected x0 x1 y0 y1 z0 z1 with x0 ≤ x1 …"),
        ));
    }
    Ok([v[0], v[1], v[2], v[3], v[4], v[5]])
}

fn triple(p: &Parser, tag: &Tag, key: &str, default: f64) -> Result<[f64; 3], VolumeError> {
    let Some(s) = tag.attr(key) else {
        return Ok([default; 3]);
    };
    let v: Vec<f64> = s
        .split_ascii_whitespace()
        .map(|x| x.parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| p.err(tag.start, format!("{key}=\"{s}\": expected three numbers")))?;
    if v.len() != 3 {
        return Err(p.err(tag.start, format!("{key}=\"{s}\": expected three numbers")));
    }
    Ok([v[0], v[1], v[2]])
}

struct ArrayRef {
    name: String,
    scalar: Scalar,
    components: usize,
    format: String,
    offset: Option<usize>,
    content: (usize, usize),
    tag_start: usize,
    piece: [i64; 6],
    cell: bool,
}

/// Read a `.vti` file.
pub fn read_vti(path: &Path, select: &ArraySelection) -> Result<ImageData, VolumeError> {
    let bytes = std::fs::read(path).map_err(|e| VolumeError::io(path, e))?;
    parse_vti(&bytes, path, select)
}

/// Parse `.vti` bytes (`path` names them in errors).
pub fn parse_vti(
    bytes: &[u8],
    path: &Path,
    select: &ArraySelection,
) -> Result<ImageData, VolumeError> {
    let p = Parser {
        path: path.to_path_buf(),
        bytes,
    };
    let mut pos = 0;
    let mut format = None;
    let mut whole = None;
    let mut origin = [0.0; 3];
    let mut spacing = [1.0; 3];
    let mut piece = None;
    let mut in_cell = false;
    let mut point_scalars: Option<String> = None;
    let mut arrays: Vec<ArrayRef> = Vec::new();
    let mut appended: Option<(usize, bool)> = None; // (data start after '_', base64)
    while let Some(tag) = p.next_tag(pos)? {
        pos = tag.end;
        match (tag.name.as_str(), tag.closing) {
            ("VTKFile", false) => {
                if tag.attr("type") != Some("ImageData") {
                    return Err(p.err(
                        tag.start,
                        format!(
                            "VTKFile type=\"{}\": only ImageData (.vti) is supported",
                            tag.attr("type").unwrap_or("")
                        ),
                    ));
                }
                let big = match tag.attr("byte_order").unwrap_or("LittleEndian") {
                    "LittleEndian" => false,
                    "BigEndian" => true,
                    o => {
                        return Err(p.err(
                            tag.start,
                            format!("byte_order=\"{o}\": expected LittleEndian or BigEndian"),
                        ));
                    }
                };
                let header64 = match tag.attr("header_type").unwrap_or("UInt32") {
                    "UInt32" => false,
                    "UInt64" => true,
                    o => {
                        return Err(p.err(
                            tag.start,
                            format!("header_type=\"{o}\": expected UInt32 or UInt64"),
                        ));
                    }
                };
                let zlib =
                    match tag.attr("compressor") {
                        None | Some("") => false,
                        Some("vtkZLibDataCompressor") => true,
                        Some(o) => {
                            return Err(p.err(tag.start, format!(
                            "compressor=\"{o}\" is not supported (only vtkZLibDataCompressor)"
                        )));
                        }
                    };
                format = Some(Format {
                    big,
                    header64,
                    zlib,
                });
            }
            ("ImageData", false) => {
                whole = Some(extent(&p, &tag, "WholeExtent")?);
                origin = triple(&p, &tag, "Origin", 0.0)?;
                spacing = triple(&p, &tag, "Spacing", 1.0)?;
            }
            ("Piece", false) => piece = Some(extent(&p, &tag, "Extent")?),
            ("PointData", false) => {
                in_cell = false;
                if let Some(s) = tag.attr("Scalars") {
                    point_scalars.get_or_insert_with(|| s.to_string());
                }
            }
            ("CellData", false) => in_cell = true,
            ("DataArray", false) => {
                let pc = piece.ok_or_else(|| p.err(tag.start, "DataArray outside a Piece"))?;
                let scalar = tag.attr("type").and_then(Scalar::parse).ok_or_else(|| {
                    p.err(
                        tag.start,
                        format!(
                            "DataArray type=\"{}\" is not a VTK numeric type",
                            tag.attr("type").unwrap_or("")
                        ),
                    )
                })?;
                let components = tag
                    .attr("NumberOfComponents")
                    .map(|c| c.trim().parse::<usize>())
                    .transpose()
                    .map_err(|_| p.err(tag.start, "NumberOfComponents is not an integer"))?
                    .unwrap_or(1);
                let (content, close) = if tag.self_closing {
                    ((tag.end, tag.end), tag.end)
                } else {
                    let c = find(bytes, tag.end, b"</DataArray")
                        .ok_or_else(|| p.err(tag.start, "DataArray without </DataArray>"))?;
                    ((tag.end, c), c)
                };
                let offset = tag
                    .attr("offset")
                    .map(|o| o.trim().parse::<usize>())
                    .transpose()
                    .map_err(|_| p.err(tag.start, "offset is not an integer"))?;
                arrays.push(ArrayRef {
                    name: tag.attr("Name").unwrap_or("").to_string(),
                    scalar,
                    components,
                    format: tag.attr("format").unwrap_or("ascii").to_string(),
                    offset,
                    content,
                    tag_start: tag.start,
                    piece: pc,
                    cell: in_cell,
                });
                pos = close;
            }
            ("AppendedData", false) => {
                let b64 = match tag.attr("encoding").unwrap_or("raw") {
                    "raw" => false,
                    "base64" => true,
                    o => {
                        return Err(p.err(
                            tag.start,
                            format!("AppendedData encoding=\"{o}\": expected raw or base64"),
                        ));
                    }
                };
                let us = find(bytes, tag.end, b"_")
                    .ok_or_else(|| p.err(tag.end, "AppendedData without the '_' marker"))?;
                appended = Some((us + 1, b64));
                break; // what follows may be binary
            }
            _ => {}
        }
    }
    let format = format.ok_or_else(|| p.err(0, "no <VTKFile> element"))?;
    let whole = whole.ok_or_else(|| p.err(0, "no <ImageData WholeExtent=…> element"))?;
    let names: Vec<String> = arrays.iter().map(|a| a.name.clone()).collect();
    let wanted = match (&select.name, &point_scalars) {
        (Some(n), _) => n.clone(),
        (None, Some(s)) => s.clone(),
        (None, None) => arrays
            .first()
            .map(|a| a.name.clone())
            .ok_or_else(|| p.err(0, "the file has no DataArray"))?,
    };
    let chosen: Vec<&ArrayRef> = arrays.iter().filter(|a| a.name == wanted).collect();
    if chosen.is_empty() {
        return Err(p.err(
            0,
            format!("no array named {wanted:?}; the file has {names:?}"),
        ));
    }
    let cell = chosen[0].cell;
    let cells = |e: [i64; 6]| {
        if cell {
            [e[0], e[1] - 1, e[2], e[3] - 1, e[4], e[5] - 1]
        } else {
            e
        }
    };
    let w = cells(whole);
    let dim = |a: i64, b: i64| (b - a + 1).max(0) as usize;
    let dims = Dims::new(dim(w[0], w[1]), dim(w[2], w[3]), dim(w[4], w[5]))?;
    let mut data = vec![0.0f32; dims.len()];
    let mut filled = 0usize;
    for a in &chosen {
        if a.components != 1 {
            return Err(p.err(
                a.tag_start,
                format!(
                    "array {:?} has {} components; a density must have 1",
                    a.name, a.components
                ),
            ));
        }
        let e = cells(a.piece);
        if e[0] < w[0] || e[1] > w[1] || e[2] < w[2] || e[3] > w[3] || e[4] < w[4] || e[5] > w[5] {
            return Err(p.err(a.tag_start, "Piece Extent lies outside WholeExtent"));
        }
        let (px, py, pz) = (dim(e[0], e[1]), dim(e[2], e[3]), dim(e[4], e[5]));
        let count = px * py * pz;
        let values = read_array(&p, &format, a, count, appended)?;
        for (n, v) in values.into_iter().enumerate() {
            let (i, j, k) = (n % px, n / px % py, n / (px * py));
            let gi = (e[0] - w[0]) as usize + i;
            let gj = (e[2] - w[2]) as usize + j;
            let gk = (e[4] - w[4]) as usize + k;
            data[gi + dims.nx * (gj + dims.ny * gk)] = v as f32;
        }
        filled += count;
    }
    if filled != dims.len() {
        return Err(p.err(
            0,
            format!(
                "the pieces of {wanted:?} cover {filled} of {} samples",
                dims.len()
            ),
        ));
    }
    if select.clamp_negative {
        crate::source::clamp_negative(&mut data);
    }
    for (k, plane) in data.chunks_exact(dims.plane_len()).enumerate() {
        check_plane(path, dims, k, plane, None)?;
    }
    Ok(ImageData {
        volume: Volume::new(dims, data)?,
        origin,
        spacing,
        arrays: names,
    })
}

/// Base64 without whitespace.
fn b64(p: &Parser, at: usize, s: &[u8]) -> Result<Vec<u8>, VolumeError> {
    base64::engine::general_purpose::STANDARD
        .decode(s)
        .map_err(|e| p.err(at, format!("invalid base64: {e}")))
}

fn strip_ws(s: &[u8]) -> Vec<u8> {
    s.iter()
        .copied()
        .filter(|c| !c.is_ascii_whitespace())
        .collect()
}

fn read_array(
    p: &Parser,
    f: &Format,
    a: &ArrayRef,
    count: usize,
    appended: Option<(usize, bool)>,
) -> Result<Vec<f64>, VolumeError> {
    let need = count
        .checked_mul(a.scalar.size())
        .ok_or_else(|| p.err(a.tag_start, "array too large"))?;
    let raw: Vec<u8> = match a.format.as_str() {
        "ascii" => {
            let text = String::from_utf8_lossy(&p.bytes[a.content.0..a.content.1]);
            let vals: Vec<f64> = text
                .split_ascii_whitespace()
                .map(|t| {
                    t.parse::<f64>().map_err(|_| {
                        p.err(
                            a.content.0,
                            format!("array {:?}: {t:?} is not a number", a.name),
                        )
                    })
                })
                .collect::<Result<_, _>>()?;
            if vals.len() != count {
                return Err(p.err(
                    a.content.0,
                    format!(
                        "array {:?}: {} values, expected {count}",
                        a.name,
                        vals.len()
                    ),
                ));
            }
            return Ok(vals);
        }
        "binary" => {
            let text = strip_ws(&p.bytes[a.content.0..a.content.1]);
            decode_base64_block(p, f, a.content.0, &text, need)?
        }
        "appended" => {
            let (start, is_b64) = appended
                .ok_or_else(|| p.err(a.tag_start, "format=\"appended\" but no <AppendedData>"))?;
            let off = a
                .offset
                .ok_or_else(|| p.err(a.tag_start, "appended DataArray without offset"))?;
            let at = start
                .checked_add(off)
                .filter(|&x| x <= p.bytes.len())
                .ok_or_else(|| {
                    p.err(
                        a.tag_start,
                        format!("offset {off} lies beyond the end of the file"),
                    )
                })?;
            if is_b64 {
                let end = find(p.bytes, at, b"<").unwrap_or(p.bytes.len());
                let text = strip_ws(&p.bytes[at..end]);
                decode_base64_block(p, f, at, &text, need)?
            } else {
                decode_raw_block(p, f, at, &p.bytes[at..], need)?
            }
        }
        o => {
            return Err(p.err(
                a.tag_start,
                format!("format=\"{o}\": expected ascii, binary or appended"),
            ));
        }
    };
    if raw.len() < need {
        return Err(p.err(
            a.tag_start,
            format!(
                "array {:?}: {} bytes of data, expected {need}",
                a.name,
                raw.len()
            ),
        ));
    }
    Ok(raw[..need]
        .chunks_exact(a.scalar.size())
        .map(|c| a.scalar.decode(c, f.big))
        .collect())
}

/// Parse a (header, data) block from raw bytes; returns the uncompressed data.
fn decode_raw_block(
    p: &Parser,
    f: &Format,
    at: usize,
    b: &[u8],
    need: usize,
) -> Result<Vec<u8>, VolumeError> {
    let h = f.header_size();
    let word = |i: usize| -> Result<u64, VolumeError> {
        b.get(i * h..(i + 1) * h)
            .map(|s| f.header_word(s))
            .ok_or_else(|| p.err(at, "binary block header is truncated"))
    };
    if !f.zlib {
        let n = word(0)? as usize;
        let data = b
            .get(h..h.saturating_add(n))
            .ok_or_else(|| p.err(at, format!("block says {n} bytes, but the file ends first")))?;
        return Ok(data.to_vec());
    }
    let nblocks = word(0)? as usize;
    let block = word(1)? as usize;
    let last = word(2)? as usize;
    if nblocks > b.len() / h {
        return Err(p.err(at, format!("block header claims {nblocks} blocks")));
    }
    let mut sizes = Vec::with_capacity(nblocks);
    for i in 0..nblocks {
        sizes.push(word(3 + i)? as usize);
    }
    let pos = ((3 + nblocks) * h).min(b.len());
    decompress_blocks(p, at, &b[pos..], &sizes, block, last, need)
}

fn decompress_blocks(
    p: &Parser,
    at: usize,
    data: &[u8],
    sizes: &[usize],
    block: usize,
    last: usize,
    need: usize,
) -> Result<Vec<u8>, VolumeError> {
    let total_expected = if sizes.is_empty() {
        0
    } else {
        block
            .saturating_mul(sizes.len() - 1)
            .saturating_add(if last == 0 { block } else { last })
    };
    if total_expected < need {
        return Err(p.err(
            at,
            format!("compressed blocks hold {total_expected} bytes, the array needs {need}"),
        ));
    }
    let mut out = Vec::with_capacity(need);
    let mut pos = 0usize;
    for (n, &cs) in sizes.iter().enumerate() {
        let chunk = data.get(pos..pos.saturating_add(cs)).ok_or_else(|| {
            p.err(
                at,
                format!("compressed block {n} ({cs} bytes) runs past the end of the data"),
            )
        })?;
        pos += cs;
        let expect = if n + 1 == sizes.len() && last != 0 {
            last
        } else {
            block
        };
        let before = out.len();
        flate2::read::ZlibDecoder::new(chunk)
            .take(expect as u64 + 1)
            .read_to_end(&mut out)
            .map_err(|e| p.err(at, format!("zlib block {n}: {e}")))?;
        if out.len() - before != expect {
            return Err(p.err(
                at,
                format!(
                    "zlib block {n} inflates to {} bytes, expected {expect}",
                    out.len() - before
                ),
            ));
        }
        if out.len() >= need {
            break;
        }
    }
    Ok(out)
}

/// Base64 block: header and data as separate streams (VTK), or one joint stream.
fn decode_base64_block(
    p: &Parser,
    f: &Format,
    at: usize,
    text: &[u8],
    need: usize,
) -> Result<Vec<u8>, VolumeError> {
    let h = f.header_size();
    let chars = |bytes: usize| bytes.div_ceil(3) * 4;
    // Separate streams: decode the header's own base64 first.
    let separate = || -> Result<Vec<u8>, VolumeError> {
        let first = text.get(..chars(3 * h).min(text.len())).unwrap_or(&[]);
        let words = if f.zlib {
            let head = b64(p, at, first)?;
            if head.len() < 3 * h {
                return Err(p.err(at, "binary block header is truncated"));
            }
            let nb = f.header_word(&head[..h]) as usize;
            if nb > text.len() {
                return Err(p.err(at, format!("block header claims {nb} blocks")));
            }
            3 + nb
        } else {
            1
        };
        let hl = chars(words * h);
        let head = b64(
            p,
            at,
            text.get(..hl)
                .ok_or_else(|| p.err(at, "binary block header is truncated"))?,
        )?;
        let body = b64(p, at, &text[hl..])?;
        if f.zlib {
            let nb = f.header_word(&head[..h]) as usize;
            let block = f.header_word(&head[h..2 * h]) as usize;
            let last = f.header_word(&head[2 * h..3 * h]) as usize;
            let sizes: Vec<usize> = (0..nb)
                .map(|i| f.header_word(&head[(3 + i) * h..(4 + i) * h]) as usize)
                .collect();
            decompress_blocks(p, at, &body, &sizes, block, last, need)
        } else {
            let n = f.header_word(&head[..h]) as usize;
            body.get(..n).map(|d| d.to_vec()).ok_or_else(|| {
                p.err(
                    at,
                    format!("block says {n} bytes, but only {} follow", body.len()),
                )
            })
        }
    };
    match separate() {
        Ok(v) if v.len() >= need => Ok(v),
        first_try => {
            // One joint stream.
            match b64(p, at, text).and_then(|all| decode_raw_block(p, f, at, &all, need)) {
                Ok(v) if v.len() >= need => Ok(v),
                Ok(v) => Err(p.err(at, format!("{} bytes of data, expected {need}", v.len()))),
                Err(e) => Err(first_try.err().unwrap_or(e)),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::Compression;
    use flate2::write::ZlibEncoder;
    use proptest::prelude::*;
    use std::io::Write;

    fn data_dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/data")
    }

    #[test]
    fn hydrogen_vti_equals_its_raw() {
        let dir = data_dir();
        let vti = dir.join("hydrogen.vti");
        let img = read_vti(&vti, &ArraySelection::default()).unwrap();
        assert_eq!(img.volume.dims().tuple(), (64, 64, 64));
        let raw =
            std::fs::read(dir.join("hydrogen_probability_density_64x64x64_f32le.raw")).unwrap();
        let expect: Vec<f32> = raw
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert!(
            img.volume
                .data()
                .iter()
                .zip(&expect)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        assert_eq!(img.arrays, vec!["probability_density".to_string()]);
    }

    fn header(words: &[u64], h64: bool) -> Vec<u8> {
        words
            .iter()
            .flat_map(|&w| {
                if h64 {
                    w.to_le_bytes().to_vec()
                } else {
                    (w as u32).to_le_bytes().to_vec()
                }
            })
            .collect()
    }

    fn zlib_blocks(data: &[u8], block: usize) -> (Vec<u64>, Vec<u8>) {
        let mut sizes = Vec::new();
        let mut out = Vec::new();
        for c in data.chunks(block) {
            let mut e = ZlibEncoder::new(Vec::new(), Compression::default());
            e.write_all(c).unwrap();
            let z = e.finish().unwrap();
            sizes.push(z.len() as u64);
            out.extend(z);
        }
        let last = data.len() % block;
        let mut words = vec![sizes.len() as u64, block as u64, last as u64];
        words.extend(sizes);
        (words, out)
    }

    /// Build a small .vti in the requested layout.
    fn make_vti(
        values: &[f32],
        dims: (usize, usize, usize),
        layout: &str,
        zlib: bool,
        h64: bool,
    ) -> Vec<u8> {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let (head, body) = if zlib {
            let (w, b) = zlib_blocks(&bytes, 7);
            (header(&w, h64), b)
        } else {
            (header(&[bytes.len() as u64], h64), bytes.clone())
        };
        let e = base64::engine::general_purpose::STANDARD;
        let ext = format!("0 {} 0 {} 0 {}", dims.0 - 1, dims.1 - 1, dims.2 - 1);
        let attrs = format!(
            "type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"{}\"{}",
            if h64 { "UInt64" } else { "UInt32" },
            if zlib {
                " compressor=\"vtkZLibDataCompressor\""
            } else {
                ""
            }
        );
        let (fmt, inline, appended): (&str, Vec<u8>, Vec<u8>) = match layout {
            "ascii" => (
                "format=\"ascii\"",
                values
                    .iter()
                    .map(|v| format!("{v} "))
                    .collect::<String>()
                    .into_bytes(),
                vec![],
            ),
            "binary" => (
                "format=\"binary\"",
                format!("{}{}", e.encode(&head), e.encode(&body)).into_bytes(),
                vec![],
            ),
            "raw" => (
                "format=\"appended\" offset=\"0\"",
                vec![],
                [
                    b"<AppendedData encoding=\"raw\">\n_".to_vec(),
                    head.clone(),
                    body.clone(),
                    b"\n</AppendedData>".to_vec(),
                ]
                .concat(),
            ),
            _ => (
                "format=\"appended\" offset=\"0\"",
                vec![],
                format!(
                    "<AppendedData encoding=\"base64\">\n_{}{}\n</AppendedData>",
                    e.encode(&head),
                    e.encode(&body)
                )
                .into_bytes(),
            ),
        };
        let mut out = format!(
            "<?xml version=\"1.0\"?>\n<!-- test -->\n<VTKFile {attrs}>\n<ImageData WholeExtent=\"{ext}\" Origin=\"0 0 0\" Spacing=\"1 2 3\">\n<Piece Extent=\"{ext}\">\n<PointData Scalars=\"d\">\n<DataArray type=\"Float32\" Name=\"d\" {fmt}>"
        )
        .into_bytes();
        out.extend(inline);
        out.extend_from_slice(b"</DataArray>\n</PointData>\n</Piece>\n</ImageData>\n");
        out.extend(appended);
        out.extend_from_slice(b"\n</VTKFile>\n");
        out
    }

    #[test]
    fn every_layout_round_trips() {
        let dims = (3, 4, 5);
        let values: Vec<f32> = (0..60).map(|x| x as f32 * 0.25).collect();
        for layout in ["ascii", "binary", "raw", "base64"] {
            for zlib in [false, true] {
                for h64 in [false, true] {
                    let file = make_vti(&values, dims, layout, zlib, h64);
                    let img = parse_vti(&file, Path::new("t.vti"), &ArraySelection::default())
                        .unwrap_or_else(|e| panic!("{layout} zlib={zlib} h64={h64}: {e}"));
                    assert_eq!(img.volume.data(), &values[..], "{layout} {zlib} {h64}");
                    assert_eq!(img.spacing, [1.0, 2.0, 3.0]);
                }
            }
        }
    }

    #[test]
    fn errors_are_clear() {
        let values: Vec<f32> = vec![1.0; 8];
        let file = make_vti(&values, (2, 2, 2), "raw", true, false);
        let cut = &file[..file.len() - 40];
        let e = parse_vti(cut, Path::new("t.vti"), &ArraySelection::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.vti: byte offset"), "{e}");
        let e = parse_vti(
            &file,
            Path::new("t.vti"),
            &ArraySelection {
                name: Some("nope".into()),
                ..Default::default()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("no array named \"nope\""), "{e}");
        let mut neg = values.clone();
        neg[3] = -1.0;
        let file = make_vti(&neg, (2, 2, 2), "binary", false, false);
        let e = parse_vti(&file, Path::new("t.vti"), &ArraySelection::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("(i=1, j=1, k=0)"), "{e}");
    }

    proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
            let _ = parse_vti(&bytes, Path::new("f.vti"), &ArraySelection::default());
        }

        #[test]
        fn corrupted_files_never_panic(cut in 0usize..400, flip in 0usize..400, byte in any::<u8>(), layout in 0usize..4) {
            let values: Vec<f32> = (0..24).map(|x| x as f32).collect();
            let l = ["ascii", "binary", "raw", "base64"][layout];
            let mut file = make_vti(&values, (2, 3, 4), l, layout % 2 == 0, false);
            if flip < file.len() { file[flip] = byte; }
            file.truncate(file.len().saturating_sub(cut));
            let _ = parse_vti(&file, Path::new("f.vti"), &ArraySelection::default());
        }
    }
}
