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

mod blocks;
mod xml;

use crate::error::FormatError;
use crate::samples::{Endian, ScalarType, narrow_density};
use crate::source::{Dims, MaskGrid, Volume, check_plane};
use blocks::{BlockFormat, decode_base64_block, decode_raw_block, strip_ws};
use std::path::Path;
use xml::{Parser, Tag, find};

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

/// Largest |index| accepted in an extent: keeps every extent sum and difference exact in i64
/// (a dimension holds at most 2³² − 2 samples anyway, see [`Dims::new`]).
const MAX_EXTENT_INDEX: i64 = 1 << 32;

/// Parse extents "x0 x1 y0 y1 z0 z1".
fn extent(p: &Parser, tag: &Tag, key: &str) -> Result<[i64; 6], FormatError> {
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
    if v.iter().any(|x| x.abs() > MAX_EXTENT_INDEX) {
        return Err(p.err(
            tag.start,
            format!("{key}=\"{s}\": indices beyond ±2³² are not supported"),
        ));
    }
    Ok([v[0], v[1], v[2], v[3], v[4], v[5]])
}

fn triple(p: &Parser, tag: &Tag, key: &str, default: f64) -> Result<[f64; 3], FormatError> {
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
    if v.iter().any(|x| !x.is_finite()) {
        return Err(p.err(
            tag.start,
            format!("{key}=\"{s}\": expected three finite numbers"),
        ));
    }
    // a spacing of 0 (or one too small to step: subnormal) puts every sample at one place,
    // a negative one flips an axis (VTK expresses that with Direction, which this reader does
    // not take): both would give a wrong picture, not an error
    if key == "Spacing" && v.iter().any(|&x| x < f64::MIN_POSITIVE) {
        return Err(p.err(
            tag.start,
            format!("{key}=\"{s}\": expected three positive numbers (a spacing of 0 or below puts samples on top of each other or flips an axis)"),
        ));
    }
    Ok([v[0], v[1], v[2]])
}

/// Where a `<DataArray>` is and how it is stored (nothing decoded yet).
#[derive(Debug, Clone)]
struct ArrayRef {
    name: String,
    scalar: ScalarType,
    components: usize,
    format: String,
    /// `offset` into the appended data.
    offset: Option<usize>,
    /// Byte range of the element's content (inline data).
    content: std::ops::Range<usize>,
    tag_start: usize,
    /// The `Extent` of its `<Piece>`.
    piece: [i64; 6],
    /// In `<CellData>` (else `<PointData>`).
    cell: bool,
}

/// Samples along one extent `a … b`.
fn extent_len(a: i64, b: i64) -> usize {
    usize::try_from(b - a + 1).unwrap_or(0)
}

/// A `.vti` file scanned once: its block layout, geometry and where every `<DataArray>` is.
/// Arrays are decoded on demand ([`VtiFile::image`]), so a density and a mask array of one file
/// cost one read and one scan.
pub struct VtiFile<'a> {
    p: Parser<'a>,
    format: BlockFormat,
    whole: [i64; 6],
    origin: [f64; 3],
    spacing: [f64; 3],
    point_scalars: Option<String>,
    arrays: Vec<ArrayRef>,
    /// (first byte after the `_` marker, base64?)
    appended: Option<(usize, bool)>,
}

/// Read a `.vti` file.
pub fn read_vti(path: &Path, select: &ArraySelection) -> Result<ImageData, FormatError> {
    let bytes = crate::input_file::read(path)?;
    parse_vti(&bytes, path, select)
}

/// Parse `.vti` bytes (`path` names them in errors).
pub fn parse_vti(
    bytes: &[u8],
    path: &Path,
    select: &ArraySelection,
) -> Result<ImageData, FormatError> {
    VtiFile::parse(bytes, path)?.image(select)
}

impl<'a> VtiFile<'a> {
    /// Scan the XML structure of `bytes` (`path` names them in errors). The file must end with
    /// `</VTKFile>`: a file cut short is an error, never a silently smaller volume.
    pub fn parse(bytes: &'a [u8], path: &Path) -> Result<Self, FormatError> {
        let p = Parser {
            path: path.to_path_buf(),
            bytes,
        };
        if bytes.trim_ascii().is_empty() {
            return Err(p.err(
                0,
                format!(
                    "the file is empty ({} bytes{}); a .vti file is XML, <VTKFile type=\"ImageData\"> …",
                    bytes.len(),
                    if bytes.is_empty() { "" } else { ", all white space" }
                ),
            ));
        }
        if !bytes.trim_ascii_end().ends_with(b"</VTKFile>") {
            return Err(p.err(
                bytes.len(),
                "the file does not end with </VTKFile> (truncated?)",
            ));
        }
        let mut pos = 0;
        let mut format = None;
        let mut whole = None;
        let mut origin = [0.0; 3];
        let mut spacing = [1.0; 3];
        let mut piece = None;
        let mut in_cell = false;
        let mut point_scalars: Option<String> = None;
        let mut arrays: Vec<ArrayRef> = Vec::new();
        let mut appended = None;
        while let Some(tag) = p.next_tag(pos)? {
            pos = tag.end;
            match (tag.name.as_str(), tag.closing) {
                ("VTKFile", false) => format = Some(block_format(&p, &tag)?),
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
                    let (array, close) = data_array(&p, &tag, piece, in_cell)?;
                    arrays.push(array);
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
        Ok(Self {
            p,
            format,
            whole,
            origin,
            spacing,
            point_scalars,
            arrays,
            appended,
        })
    }

    /// The image's Origin and Spacing attributes (world position of sample (0, 0, 0) and the
    /// distance between neighbouring samples).
    pub fn origin_spacing(&self) -> ([f64; 3], [f64; 3]) {
        (self.origin, self.spacing)
    }

    /// Names of every array (point and cell data), in file order.
    pub fn array_names(&self) -> Vec<String> {
        self.arrays.iter().map(|a| a.name.clone()).collect()
    }

    /// Decode the selected array as a checked density volume. Every piece is decoded first
    /// (each decode is bounded by the bytes of the file), so the volume is allocated only once
    /// data that fill it exist: a small file declaring a huge `WholeExtent` is an error, not
    /// an allocation.
    pub fn image(&self, select: &ArraySelection) -> Result<ImageData, FormatError> {
        let (dims, mut data) = self.samples(select.name.as_deref())?;
        if select.clamp_negative {
            crate::source::clamp_negative(&mut data);
        }
        for (k, plane) in data.chunks_exact(dims.plane_len()).enumerate() {
            check_plane(&self.p.path, dims, k, plane, None)?;
        }
        Ok(ImageData {
            volume: Volume::new(dims, data)?,
            origin: self.origin,
            spacing: self.spacing,
            arrays: self.array_names(),
        })
    }

    /// The array `name` as an obstacle mask (values as read, unchecked; cell data on the grid
    /// of cells).
    pub fn mask(&self, name: &str) -> Result<MaskGrid, FormatError> {
        let (dims, data) = self.samples(Some(name))?;
        MaskGrid::new(dims, data)
    }

    /// The samples of an array (`None` = the `Scalars` attribute, else the first array) on its
    /// grid (points, or cells for `<CellData>`).
    fn samples(&self, name: Option<&str>) -> Result<(Dims, Vec<f32>), FormatError> {
        let p = &self.p;
        let names = self.array_names();
        let wanted = match (name, &self.point_scalars) {
            (Some(n), _) => n.to_string(),
            (None, Some(s)) => s.clone(),
            (None, None) => self
                .arrays
                .first()
                .map(|a| a.name.clone())
                .ok_or_else(|| p.err(0, "the file has no DataArray"))?,
        };
        let chosen: Vec<&ArrayRef> = self.arrays.iter().filter(|a| a.name == wanted).collect();
        let Some(first) = chosen.first() else {
            return Err(p.err(
                0,
                format!("no array named {wanted:?}; the file has {names:?}"),
            ));
        };
        let cell = first.cell;
        let cells = |e: [i64; 6]| {
            if cell {
                [e[0], e[1] - 1, e[2], e[3] - 1, e[4], e[5] - 1]
            } else {
                e
            }
        };
        let w = cells(self.whole);
        let dims = Dims::new(
            extent_len(w[0], w[1]),
            extent_len(w[2], w[3]),
            extent_len(w[4], w[5]),
        )
        .map_err(|e| p.err(0, format!("WholeExtent: {e}")))?;
        let mut pieces = Vec::with_capacity(chosen.len());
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
            if e[0] < w[0]
                || e[1] > w[1]
                || e[2] < w[2]
                || e[3] > w[3]
                || e[4] < w[4]
                || e[5] > w[5]
            {
                return Err(p.err(a.tag_start, "Piece Extent lies outside WholeExtent"));
            }
            let (px, py, pz) = (
                extent_len(e[0], e[1]),
                extent_len(e[2], e[3]),
                extent_len(e[4], e[5]),
            );
            // Inside WholeExtent, whose product Dims::new checked: no overflow.
            let count = px * py * pz;
            let values = read_array(p, &self.format, a, count, self.appended)?;
            filled = filled.saturating_add(count);
            pieces.push((a, e, px, py, values));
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
        let mut data = vec![0.0f32; dims.len()];
        for (a, e, px, py, values) in pieces {
            for (n, v) in values.into_iter().enumerate() {
                let (i, j, k) = (n % px, n / px % py, n / (px * py));
                let gi = (e[0] - w[0]) as usize + i;
                let gj = (e[2] - w[2]) as usize + j;
                let gk = (e[4] - w[4]) as usize + k;
                data[gi + dims.nx * (gj + dims.ny * gk)] = narrow_density(v).ok_or_else(|| {
                    p.err(
                        a.tag_start,
                        format!(
                            "array {:?}: value {v} at (i={gi}, j={gj}, k={gk}) is too large for \
                             f32 and would read as +∞, an obstacle",
                            a.name
                        ),
                    )
                })?;
            }
        }
        Ok((dims, data))
    }
}

/// The block layout `<VTKFile>` declares.
fn block_format(p: &Parser, tag: &Tag) -> Result<BlockFormat, FormatError> {
    if tag.attr("type") != Some("ImageData") {
        return Err(p.err(
            tag.start,
            format!(
                "VTKFile type=\"{}\": only ImageData (.vti) is supported",
                tag.attr("type").unwrap_or("")
            ),
        ));
    }
    let order = match tag.attr("byte_order").unwrap_or("LittleEndian") {
        "LittleEndian" => Endian::Little,
        "BigEndian" => Endian::Big,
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
    let zlib = match tag.attr("compressor") {
        None | Some("") => false,
        Some("vtkZLibDataCompressor") => true,
        Some(o) => {
            return Err(p.err(
                tag.start,
                format!("compressor=\"{o}\" is not supported (only vtkZLibDataCompressor)"),
            ));
        }
    };
    Ok(BlockFormat {
        order,
        header64,
        zlib,
    })
}

/// A `<DataArray>` start tag: where its data are, and the position to scan on from.
fn data_array(
    p: &Parser,
    tag: &Tag,
    piece: Option<[i64; 6]>,
    cell: bool,
) -> Result<(ArrayRef, usize), FormatError> {
    let piece = piece.ok_or_else(|| p.err(tag.start, "DataArray outside a Piece"))?;
    let scalar = tag
        .attr("type")
        .and_then(ScalarType::from_xml_name)
        .ok_or_else(|| {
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
        (tag.end..tag.end, tag.end)
    } else {
        let c = find(p.bytes, tag.end, b"</DataArray")
            .ok_or_else(|| p.err(tag.start, "DataArray without </DataArray>"))?;
        (tag.end..c, c)
    };
    let offset = tag
        .attr("offset")
        .map(|o| o.trim().parse::<usize>())
        .transpose()
        .map_err(|_| p.err(tag.start, "offset is not an integer"))?;
    let array = ArrayRef {
        name: tag.attr("Name").unwrap_or("").to_string(),
        scalar,
        components,
        format: tag.attr("format").unwrap_or("ascii").to_string(),
        offset,
        content,
        tag_start: tag.start,
        piece,
        cell,
    };
    Ok((array, close))
}

fn read_array(
    p: &Parser,
    f: &BlockFormat,
    a: &ArrayRef,
    count: usize,
    appended: Option<(usize, bool)>,
) -> Result<Vec<f64>, FormatError> {
    let need = count
        .checked_mul(a.scalar.size())
        .ok_or_else(|| p.err(a.tag_start, "array too large"))?;
    let raw: Vec<u8> = match a.format.as_str() {
        "ascii" => {
            let text = String::from_utf8_lossy(&p.bytes[a.content.clone()]);
            let vals: Vec<f64> = text
                .split_ascii_whitespace()
                .map(|t| {
                    t.parse::<f64>().map_err(|_| {
                        p.err(
                            a.content.start,
                            format!("array {:?}: {t:?} is not a number", a.name),
                        )
                    })
                })
                .collect::<Result<_, _>>()?;
            if vals.len() != count {
                return Err(p.err(
                    a.content.start,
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
            let text = strip_ws(&p.bytes[a.content.clone()]);
            decode_base64_block(p, f, a.content.start, &text, need)?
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
    Ok(a.scalar.decode_all(&raw[..need], f.order))
}

#[cfg(test)]
mod tests {
    use super::*;
    use base64::Engine;
    use flate2::Compression;
    use flate2::write::ZlibEncoder;
    use proptest::prelude::*;
    use std::io::Write;
    use std::path::PathBuf;

    fn data_dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/data")
    }

    fn tiny_vti(spacing: &str, origin: &str) -> String {
        format!(
            r#"<?xml version="1.0"?>
<VTKFile type="ImageData" version="0.1" byte_order="LittleEndian">
<ImageData WholeExtent="0 1 0 1 0 1" Origin="{origin}" Spacing="{spacing}">
<Piece Extent="0 1 0 1 0 1"><PointData Scalars="d">
<DataArray type="Float32" Name="d" format="ascii">1 1 1 1 1 1 1 1</DataArray>
</PointData></Piece></ImageData></VTKFile>
"#
        )
    }

    #[test]
    fn non_finite_zero_and_negative_spacings_are_errors() {
        let path = Path::new("s.vti");
        assert!(
            parse_vti(
                tiny_vti("1 2 3", "0 0 0").as_bytes(),
                path,
                &ArraySelection::default()
            )
            .is_ok()
        );
        for (spacing, origin, key) in [
            ("1 inf 1", "0 0 0", "Spacing"),
            ("0 0 0", "0 0 0", "Spacing"),
            ("1 -1 1", "0 0 0", "Spacing"),
            ("nan 1 1", "0 0 0", "Spacing"),
            ("1e-320 1 1", "0 0 0", "Spacing"),
            ("1 1 1", "inf 0 0", "Origin"),
        ] {
            let e = parse_vti(
                tiny_vti(spacing, origin).as_bytes(),
                path,
                &ArraySelection::default(),
            )
            .unwrap_err()
            .to_string();
            assert!(
                e.starts_with("s.vti: byte offset ") && e.contains(key),
                "{e}"
            );
        }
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
        for empty in [&b""[..], b" \n"] {
            let e = parse_vti(empty, Path::new("e.vti"), &ArraySelection::default())
                .unwrap_err()
                .to_string();
            assert!(e.contains("e.vti: byte offset 0: the file is empty"), "{e}");
        }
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

    #[test]
    fn silent_acceptance_and_huge_extents_are_errors() {
        let values: Vec<f32> = (0..8).map(|x| x as f32).collect();
        let file = make_vti(&values, (2, 2, 2), "ascii", false, false);
        let s = String::from_utf8(file).unwrap();
        // No </VTKFile>: a file cut after its last DataArray used to read fine.
        let cut = s.replace("</VTKFile>", "");
        let e = parse_vti(
            cut.as_bytes(),
            Path::new("t.vti"),
            &ArraySelection::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("</VTKFile>"), "{e}");
        // A value beyond f32 used to become +∞ (an obstacle).
        let big = s
            .replace("type=\"Float32\"", "type=\"Float64\"")
            .replacen(">0 ", ">1e39 ", 1);
        let e = parse_vti(
            big.as_bytes(),
            Path::new("t.vti"),
            &ArraySelection::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("too large for f32"), "{e}");
        // A 300-byte file declaring 10¹⁴ samples is an error, not an allocation.
        let huge = s.replace("0 1 0 1 0 1", "0 99999 0 99999 0 9999");
        let e = parse_vti(
            huge.as_bytes(),
            Path::new("t.vti"),
            &ArraySelection::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("8 values, expected"), "{e}");
        let overflow = s.replace("0 1 0 1 0 1", "0 4294967293 0 4294967293 0 1");
        let e = parse_vti(
            overflow.as_bytes(),
            Path::new("t.vti"),
            &ArraySelection::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("WholeExtent") && e.contains("overflows"), "{e}");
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
