//! VTK legacy (`.vtk`) reader for regular grids: `STRUCTURED_POINTS`, `RECTILINEAR_GRID` and
//! `STRUCTURED_GRID` whose points are in fact rectilinear (the kitchen data set), ASCII or BINARY;
//! a curvilinear `STRUCTURED_GRID` keeps its points ([`LegacyGrid::curvilinear`]) and becomes a
//! volume by the same resampling as PLOT3D blocks ([`crate::resample`])
//! (big-endian, as the format requires).
//!
//! Attribute sections `POINT_DATA n` / `CELL_DATA n` with `SCALARS name type [ncomp]` (+
//! `LOOKUP_TABLE`), `VECTORS`, `NORMALS`, `TENSORS`, `TEXTURE_COORDINATES`, `COLOR_SCALARS`,
//! `LOOKUP_TABLE` and `FIELD` arrays are understood; the requested point arrays are kept, the
//! rest skipped. Types: bit (0/1 in ASCII, packed MSB-first bits in BINARY), (unsigned_)char,
//! short, int, long, vtktypeint64/uint64, float, double. Version-5 `METADATA` blocks are skipped.
//!
//! A hand-written tokenizer (not nom: the format switches between text tokens and binary runs
//! whose length only the preceding header knows); every error names the line.

use crate::error::FormatError;
use crate::samples::{Endian, ScalarType, narrow_density};
use crate::source::{Dims, Volume};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Relative tolerance for "these STRUCTURED_GRID points are rectilinear": coordinates written
/// with 8 significant digits (the kitchen file) agree to ~1e-7 of the extent.
const RECTILINEAR_TOLERANCE: f64 = 1e-5;

/// A legacy VTK grid with the point arrays asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct LegacyGrid {
    /// Grid dimensions.
    pub dims: Dims,
    /// Axis coordinates (x, y, z); uniform grids get origin + index·spacing.
    pub axes: [Vec<f64>; 3],
    /// The requested arrays, by name, i fastest.
    pub arrays: BTreeMap<String, Vec<f32>>,
    /// Names of every point array in the file (for error messages and `--help`).
    pub available: Vec<String>,
    /// The file it came from (named in errors).
    pub path: PathBuf,
    /// The points (x, y, z per node) of a STRUCTURED_GRID that is curvilinear (not
    /// rectilinear); `axes` are then the node indices and the grid must be resampled
    /// ([`LegacyGrid::resampled`]) before it is a volume.
    pub curvilinear: Option<[Vec<f64>; 3]>,
}

impl LegacyGrid {
    /// The array `name` as a density volume (checked: ≥ 0 or +∞; negatives read as 0 when
    /// `clamp_negative`).
    pub fn volume(&self, name: &str, clamp_negative: bool) -> Result<Volume, FormatError> {
        if self.curvilinear.is_some() {
            return self.resampled(name, None, crate::resample::Outside::Empty, clamp_negative);
        }
        self.node_volume(name, clamp_negative)
    }

    /// A curvilinear STRUCTURED_GRID's array `name` resampled onto a lattice of `n` points per
    /// axis (default: about the node count) by [`crate::resample`]; outside points get
    /// `outside`. A grid that is not curvilinear is returned node for node.
    pub fn resampled(
        &self,
        name: &str,
        n: Option<[usize; 3]>,
        outside: crate::resample::Outside,
        clamp_negative: bool,
    ) -> Result<Volume, FormatError> {
        Ok(self
            .resampled_with_report(name, n, outside, clamp_negative)?
            .0)
    }

    /// [`Self::resampled`], and the resampling's report for a curvilinear grid (`None` for a
    /// lattice), which `formats::open` hands on as [`crate::Notice::Resampled`].
    pub fn resampled_with_report(
        &self,
        name: &str,
        n: Option<[usize; 3]>,
        outside: crate::resample::Outside,
        clamp_negative: bool,
    ) -> Result<(Volume, Option<crate::notice::ResampleReport>), FormatError> {
        let Some([x, y, z]) = &self.curvilinear else {
            return Ok((self.node_volume(name, clamp_negative)?, None));
        };
        let start = std::time::Instant::now();
        let values = self.arrays.get(name).ok_or_else(|| FormatError::Parse {
            path: self.path.clone(),
            location: "POINT_DATA".into(),
            message: format!("no point array {name:?}; the file has {:?}", self.available),
        })?;
        let field: Vec<f64> = values.iter().map(|&v| f64::from(v)).collect();
        let block = crate::resample::CurvilinearBlock {
            dims: [self.dims.nx, self.dims.ny, self.dims.nz],
            x,
            y,
            z,
            iblank: None,
        };
        let lattice = match n {
            Some(n) => crate::resample::lattice_with(&[block], n),
            None => crate::resample::default_lattice(&[block]),
        }
        .map_err(|e| e.in_file(&self.path))?;
        let mut r = crate::resample::resample(&block, &field, &lattice, outside)
            .map_err(|e| e.in_file(&self.path))?;
        if clamp_negative {
            crate::source::clamp_negative(&mut r.values);
        }
        for (k, plane) in r.values.chunks_exact(lattice.dims.plane_len()).enumerate() {
            crate::source::check_plane(&self.path, lattice.dims, k, plane, None)?;
        }
        let report = crate::notice::ResampleReport {
            blocks: 1,
            dims: lattice.dims,
            inside: r.inside,
            blanked: r.blanked,
            outside: r.outside,
            seconds: start.elapsed().as_secs_f64(),
        };
        Ok((Volume::new(lattice.dims, r.values)?, Some(report)))
    }

    /// The array on the nodes, indexed as a lattice.
    fn node_volume(&self, name: &str, clamp_negative: bool) -> Result<Volume, FormatError> {
        let mut data = self
            .arrays
            .get(name)
            .ok_or_else(|| FormatError::Parse {
                path: self.path.clone(),
                location: "POINT_DATA".into(),
                message: format!("no point array {name:?}; the file has {:?}", self.available),
            })?
            .clone();
        if clamp_negative {
            crate::source::clamp_negative(&mut data);
        }
        for (k, plane) in data.chunks_exact(self.dims.plane_len()).enumerate() {
            crate::source::check_plane(&self.path, self.dims, k, plane, None)?;
        }
        Volume::new(self.dims, data)
    }
}

impl LegacyGrid {
    /// The point array `name` as an obstacle mask (values as read, unchecked).
    pub fn mask(&self, name: &str) -> Result<crate::source::MaskGrid, FormatError> {
        let data = self.arrays.get(name).ok_or_else(|| FormatError::Parse {
            path: self.path.clone(),
            location: "POINT_DATA".into(),
            message: format!("no point array {name:?}; the file has {:?}", self.available),
        })?;
        crate::source::MaskGrid::new(self.dims, data.clone())
    }
}

struct Cursor<'a> {
    path: PathBuf,
    b: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Cursor<'a> {
    fn err(&self, msg: impl Into<String>) -> FormatError {
        FormatError::at_line(&self.path, self.line, msg)
    }

    fn skip_ws(&mut self) {
        while self.pos < self.b.len() && self.b[self.pos].is_ascii_whitespace() {
            if self.b[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
    }

    fn token(&mut self) -> Option<&'a str> {
        self.skip_ws();
        let s = self.pos;
        while self.pos < self.b.len() && !self.b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        (self.pos > s).then(|| std::str::from_utf8(&self.b[s..self.pos]).unwrap_or("\u{fffd}"))
    }

    fn expect_token(&mut self, what: &str) -> Result<&'a str, FormatError> {
        self.token()
            .ok_or_else(|| self.err(format!("file ends where {what} was expected")))
    }

    fn number<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, FormatError> {
        let t = self.expect_token(what)?;
        t.parse()
            .map_err(|_| self.err(format!("{t:?} is not {what}")))
    }

    /// A VTK data type token.
    fn data_type(&mut self) -> Result<VtkType, FormatError> {
        let t = self.expect_token("a data type")?;
        VtkType::parse(t).ok_or_else(|| self.err(format!("{t:?} is not a VTK data type")))
    }

    /// The next token if it is on the current line (the cursor stays before the newline).
    fn line_token(&mut self) -> Option<&'a str> {
        while self.pos < self.b.len()
            && (self.b[self.pos] == b' ' || self.b[self.pos] == b'\t' || self.b[self.pos] == b'\r')
        {
            self.pos += 1;
        }
        if self.pos < self.b.len() && self.b[self.pos] == b'\n' {
            return None;
        }
        self.token()
    }

    /// The rest of the current line (for titles).
    fn rest_of_line(&mut self) -> &'a str {
        let s = self.pos;
        while self.pos < self.b.len() && self.b[self.pos] != b'\n' {
            self.pos += 1;
        }
        let text = std::str::from_utf8(&self.b[s..self.pos]).unwrap_or("");
        if self.pos < self.b.len() {
            self.pos += 1;
            self.line += 1;
        }
        text
    }

    /// Skip to the start of the next line (binary data follows its header line).
    fn next_line(&mut self) {
        self.rest_of_line();
    }
}

/// A legacy data type: `bit`, or one of the byte-sized numeric types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum VtkType {
    /// Packed bits, most significant first (0/1 in ASCII).
    Bit,
    /// `char` … `double`.
    Number(ScalarType),
}

impl VtkType {
    fn parse(s: &str) -> Option<Self> {
        if s.eq_ignore_ascii_case("bit") {
            Some(VtkType::Bit)
        } else {
            ScalarType::from_legacy_name(s).map(VtkType::Number)
        }
    }
}

/// Read `count` values of `ty` at the cursor (ASCII tokens, or big-endian binary starting on the
/// next line). `keep = false` skips them without storing.
fn read_values(
    c: &mut Cursor,
    binary: bool,
    ty: VtkType,
    count: usize,
    keep: bool,
) -> Result<Vec<f64>, FormatError> {
    let mut out = Vec::new();
    if !binary {
        if keep {
            out.reserve(count.min(c.b.len() / 2 + 1));
        }
        for n in 0..count {
            let t = c
                .token()
                .ok_or_else(|| c.err(format!("file ends after {n} of {count} values")))?;
            let v: f64 = t
                .parse()
                .map_err(|_| c.err(format!("{t:?} is not a number (value {n} of {count})")))?;
            if keep {
                out.push(v);
            }
        }
        return Ok(out);
    }
    c.next_line();
    let bytes = match ty {
        VtkType::Bit => count.div_ceil(8),
        VtkType::Number(s) => count
            .checked_mul(s.size())
            .ok_or_else(|| c.err("array too large"))?,
    };
    let data = c.b.get(c.pos..c.pos.saturating_add(bytes)).ok_or_else(|| {
        c.err(format!(
            "binary data needs {bytes} bytes, the file has {} left",
            c.b.len() - c.pos
        ))
    })?;
    c.pos += bytes;
    if !keep {
        return Ok(out);
    }
    Ok(match ty {
        VtkType::Bit => (0..count)
            .map(|n| ((data[n / 8] >> (7 - n % 8)) & 1) as f64)
            .collect(),
        VtkType::Number(s) => s.decode_all(data, Endian::Big),
    })
}

/// Values as f32 densities; a finite value too large for f32 is an error at `line` (it would
/// read as +∞, which marks an obstacle).
fn narrow_array(
    path: &Path,
    line: usize,
    name: &str,
    values: Vec<f64>,
) -> Result<Vec<f32>, FormatError> {
    values
        .into_iter()
        .enumerate()
        .map(|(n, v)| {
            narrow_density(v).ok_or_else(|| {
                FormatError::at_line(
                    path,
                    line,
                    format!(
                        "array {name}: value {v} (value {n}) is too large for f32 and would read as +∞, an obstacle"
                    ),
                )
            })
        })
        .collect()
}

/// Read a legacy `.vtk` file, keeping the point arrays named in `keep`.
pub fn read_vtk_legacy(path: &Path, keep: &[&str]) -> Result<LegacyGrid, FormatError> {
    let bytes = crate::input_file::read(path)?;
    parse_vtk_legacy(&bytes, path, keep)
}

/// Parse legacy `.vtk` bytes; `keep` lists the point arrays to return (empty = the first
/// SCALARS array only).
pub fn parse_vtk_legacy(
    bytes: &[u8],
    path: &Path,
    keep: &[&str],
) -> Result<LegacyGrid, FormatError> {
    let mut c = Cursor {
        path: path.to_path_buf(),
        b: bytes,
        pos: 0,
        line: 1,
    };
    if bytes.is_empty() {
        return Err(FormatError::at_line(
            path,
            1,
            "the file is empty (0 bytes); a legacy VTK file starts with \"# vtk DataFile Version …\"",
        ));
    }
    let head = c.rest_of_line();
    if !head.starts_with("# vtk DataFile") {
        return Err(FormatError::at_line(
            path,
            1,
            format!(
                "expected \"# vtk DataFile Version …\", found {:?}",
                head.chars().take(40).collect::<String>()
            ),
        ));
    }
    let _title = c.rest_of_line();
    let binary = match c
        .expect_token("ASCII or BINARY")?
        .to_ascii_uppercase()
        .as_str()
    {
        "ASCII" => false,
        "BINARY" => true,
        o => return Err(c.err(format!("{o:?}: expected ASCII or BINARY"))),
    };
    if !c.expect_token("DATASET")?.eq_ignore_ascii_case("DATASET") {
        return Err(c.err("expected DATASET"));
    }
    let kind = c.expect_token("a dataset type")?.to_ascii_uppercase();
    let mut dims = None;
    let mut origin = [0.0; 3];
    let mut spacing = [1.0; 3];
    let mut axes: [Option<Vec<f64>>; 3] = [None, None, None];
    let mut curvilinear: Option<[Vec<f64>; 3]> = None;
    let mut arrays: BTreeMap<String, Vec<f32>> = BTreeMap::new();
    let mut available = Vec::new();
    let mut section: Option<(bool, usize)> = None; // (point data?, count)
    let first_scalars_only = keep.is_empty();
    while let Some(tok) = c.token() {
        let upper = tok.to_ascii_uppercase();
        match upper.as_str() {
            "DIMENSIONS" => {
                let nx: usize = c.number("an integer")?;
                let ny: usize = c.number("an integer")?;
                let nz: usize = c.number("an integer")?;
                let d = Dims::new(nx, ny, nz).map_err(|e| c.err(format!("DIMENSIONS: {e}")))?;
                // Every point needs at least one bit of data (a `bit` array) and STRUCTURED_POINTS
                // axes are built from DIMENSIONS: bound them by what the file can hold.
                if d.len() > bytes.len().saturating_mul(8) {
                    return Err(c.err(format!(
                        "DIMENSIONS {nx} {ny} {nz} make {} points, more than a file of {} bytes can hold",
                        d.len(),
                        bytes.len()
                    )));
                }
                dims = Some(d);
            }
            "ORIGIN" => {
                for o in origin.iter_mut() {
                    *o = c.number("a number")?;
                }
            }
            "SPACING" | "ASPECT_RATIO" => {
                for s in spacing.iter_mut() {
                    *s = c.number("a number")?;
                }
            }
            "X_COORDINATES" | "Y_COORDINATES" | "Z_COORDINATES" => {
                let a = (upper.as_bytes()[0] - b'X') as usize;
                let n: usize = c.number("a count")?;
                let ty = c.data_type()?;
                axes[a] = Some(read_values(&mut c, binary, ty, n, true)?);
            }
            "POINTS" => {
                let n: usize = c.number("a count")?;
                let ty = c.data_type()?;
                let d = dims.ok_or_else(|| c.err("POINTS before DIMENSIONS"))?;
                if n != d.len() {
                    return Err(c.err(format!("POINTS {n}, but DIMENSIONS make {}", d.len())));
                }
                let pts = read_values(&mut c, binary, ty, 3 * n, true)?;
                match rectilinear_axes(&pts, d) {
                    Ok(a) => axes = a,
                    Err(_) => {
                        // curvilinear: keep the points, index the axes
                        let coord = |a: usize| pts.iter().skip(a).step_by(3).copied().collect();
                        curvilinear = Some([coord(0), coord(1), coord(2)]);
                        let n = [d.nx, d.ny, d.nz];
                        for a in 0..3 {
                            axes[a] = Some((0..n[a]).map(|i| i as f64).collect());
                        }
                    }
                }
            }
            "POINT_DATA" | "CELL_DATA" => {
                let n: usize = c.number("a count")?;
                section = Some((upper == "POINT_DATA", n));
            }
            "METADATA" => {
                // Skip until an empty line.
                loop {
                    let l = c.rest_of_line();
                    if l.trim().is_empty() || c.pos >= c.b.len() {
                        break;
                    }
                }
            }
            "SCALARS"
            | "VECTORS"
            | "NORMALS"
            | "TENSORS"
            | "TEXTURE_COORDINATES"
            | "COLOR_SCALARS"
            | "LOOKUP_TABLE"
            | "FIELD" => {
                if section.is_none() && upper == "FIELD" {
                    // dataset field data (VTK 9 writes it before the geometry, e.g. a
                    // TimeValue): arrays of any tuple count that belong to no point; skipped
                    c.expect_token("a field name")?;
                    let na: usize = c.number("an array count")?;
                    for _ in 0..na {
                        c.expect_token("an array name")?;
                        let ncomp: usize = c.number("a component count")?;
                        let nt: usize = c.number("a tuple count")?;
                        let ty = c.data_type()?;
                        read_values(&mut c, binary, ty, ncomp.saturating_mul(nt), false)?;
                    }
                    continue;
                }
                let (point, n) =
                    section.ok_or_else(|| c.err(format!("{tok} outside POINT_DATA/CELL_DATA")))?;
                match upper.as_str() {
                    "SCALARS" => {
                        let name = c.expect_token("an array name")?.to_string();
                        let ty = c.data_type()?;
                        // optional component count on the same line, then an optional
                        // LOOKUP_TABLE line (required before version 5)
                        let mut ncomp = 1usize;
                        if let Some(t) = c.line_token() {
                            ncomp = t
                                .parse()
                                .map_err(|_| c.err(format!("{t:?} is not a component count")))?;
                        }
                        let save = (c.pos, c.line);
                        if c.token()
                            .is_some_and(|t| t.eq_ignore_ascii_case("LOOKUP_TABLE"))
                        {
                            c.expect_token("a lookup table name")?;
                        } else {
                            (c.pos, c.line) = save;
                        }
                        if ncomp != 1 {
                            return Err(c.err(format!(
                                "SCALARS {name} has {ncomp} components; densities need 1"
                            )));
                        }
                        let wanted = point
                            && (keep.contains(&name.as_str())
                                || (first_scalars_only && arrays.is_empty()));
                        let line = c.line;
                        let v = read_values(&mut c, binary, ty, n, wanted)?;
                        if point {
                            available.push(name.clone());
                        }
                        if wanted {
                            let v = narrow_array(path, line, &name, v)?;
                            arrays.insert(name, v);
                        }
                    }
                    "VECTORS" | "NORMALS" => {
                        c.expect_token("an array name")?;
                        let ty = c.data_type()?;
                        read_values(&mut c, binary, ty, 3 * n, false)?;
                    }
                    "TENSORS" => {
                        c.expect_token("an array name")?;
                        let ty = c.data_type()?;
                        read_values(&mut c, binary, ty, 9 * n, false)?;
                    }
                    "TEXTURE_COORDINATES" => {
                        c.expect_token("an array name")?;
                        let k: usize = c.number("a dimension")?;
                        let ty = c.data_type()?;
                        read_values(&mut c, binary, ty, k.saturating_mul(n), false)?;
                    }
                    "COLOR_SCALARS" => {
                        c.expect_token("an array name")?;
                        let k: usize = c.number("a count")?;
                        let ty = VtkType::Number(if binary {
                            ScalarType::U8
                        } else {
                            ScalarType::F32
                        });
                        read_values(&mut c, binary, ty, k.saturating_mul(n), false)?;
                    }
                    "LOOKUP_TABLE" => {
                        c.expect_token("a table name")?;
                        let k: usize = c.number("a count")?;
                        let ty = VtkType::Number(if binary {
                            ScalarType::U8
                        } else {
                            ScalarType::F32
                        });
                        read_values(&mut c, binary, ty, k.saturating_mul(4), false)?;
                    }
                    _ => {
                        // FIELD name nArrays, then per array: name ncomp ntuples type values
                        c.expect_token("a field name")?;
                        let na: usize = c.number("an array count")?;
                        for _ in 0..na {
                            let name = c.expect_token("an array name")?.to_string();
                            let ncomp: usize = c.number("a component count")?;
                            let nt: usize = c.number("a tuple count")?;
                            let ty = c.data_type()?;
                            let wanted =
                                point && ncomp == 1 && nt == n && keep.contains(&name.as_str());
                            let line = c.line;
                            let v =
                                read_values(&mut c, binary, ty, ncomp.saturating_mul(nt), wanted)?;
                            if point && ncomp == 1 {
                                available.push(name.clone());
                            }
                            if wanted {
                                let v = narrow_array(path, line, &name, v)?;
                                arrays.insert(name, v);
                            }
                        }
                    }
                }
            }
            _ => return Err(c.err(format!("unexpected keyword {tok:?} in a {kind} file"))),
        }
    }
    let dims = dims.ok_or_else(|| c.err("no DIMENSIONS"))?;
    match kind.as_str() {
        "STRUCTURED_POINTS" => {
            let n = [dims.nx, dims.ny, dims.nz];
            for a in 0..3 {
                axes[a] = Some((0..n[a]).map(|i| origin[a] + i as f64 * spacing[a]).collect());
            }
        }
        "RECTILINEAR_GRID" | "STRUCTURED_GRID" => {}
        other => return Err(c.err(format!("DATASET {other}: only STRUCTURED_POINTS, RECTILINEAR_GRID and STRUCTURED_GRID are volumes"))),
    }
    let n = [dims.nx, dims.ny, dims.nz];
    let mut out_axes: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for a in 0..3 {
        let ax = axes[a].take().ok_or_else(|| {
            c.err(format!(
                "{kind}: missing coordinates for axis {}",
                ["x", "y", "z"][a]
            ))
        })?;
        if ax.len() != n[a] {
            return Err(c.err(format!(
                "axis {} has {} coordinates, DIMENSIONS say {}",
                ["x", "y", "z"][a],
                ax.len(),
                n[a]
            )));
        }
        out_axes[a] = ax;
    }
    for (name, v) in &arrays {
        if v.len() != dims.len() {
            return Err(c.err(format!(
                "array {name} has {} values, the grid {}",
                v.len(),
                dims.len()
            )));
        }
    }
    for k in keep {
        if !arrays.contains_key(*k) {
            return Err(c.err(format!("no point array {k:?}; the file has {available:?}")));
        }
    }
    Ok(LegacyGrid {
        dims,
        axes: out_axes,
        arrays,
        available,
        path: path.to_path_buf(),
        curvilinear,
    })
}

/// Axes of a STRUCTURED_GRID whose points are rectilinear (x depends on i only, …).
#[allow(clippy::needless_range_loop)] // three nested lattice indices read clearer than zipped iterators
fn rectilinear_axes(pts: &[f64], d: Dims) -> Result<[Option<Vec<f64>>; 3], String> {
    let p = |i: usize, j: usize, k: usize, a: usize| pts[3 * (i + d.nx * (j + d.ny * k)) + a];
    let x: Vec<f64> = (0..d.nx).map(|i| p(i, 0, 0, 0)).collect();
    let y: Vec<f64> = (0..d.ny).map(|j| p(0, j, 0, 1)).collect();
    let z: Vec<f64> = (0..d.nz).map(|k| p(0, 0, k, 2)).collect();
    let extent = pts.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-30);
    let tol = RECTILINEAR_TOLERANCE * extent;
    for k in 0..d.nz {
        for j in 0..d.ny {
            for i in 0..d.nx {
                if (p(i, j, k, 0) - x[i]).abs() > tol
                    || (p(i, j, k, 1) - y[j]).abs() > tol
                    || (p(i, j, k, 2) - z[k]).abs() > tol
                {
                    return Err(format!(
                        "STRUCTURED_GRID point ({i}, {j}, {k}) is off the rectilinear lattice: curvilinear grids are not volumes this renderer reads"
                    ));
                }
            }
        }
    }
    Ok([Some(x), Some(y), Some(z)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn data_dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/data")
    }

    #[test]
    fn kitchen_vtk_matches_the_derived_raw_files() {
        let dir = data_dir();
        let g = read_vtk_legacy(&dir.join("kitchen.vtk"), &["c1", "vpor"]).unwrap();
        assert_eq!(g.dims.tuple(), (28, 24, 17));
        let raw = std::fs::read(dir.join("kitchen_c1_28x24x17_f32le.raw")).unwrap();
        let c1: Vec<f32> = raw
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(g.arrays["c1"], c1);
        let solid = std::fs::read(dir.join("kitchen_solid_vpor0_28x24x17_u8.raw")).unwrap();
        let from_vpor: Vec<u8> = g.arrays["vpor"].iter().map(|&v| (v == 0.0) as u8).collect();
        assert_eq!(from_vpor, solid);
        assert_eq!(solid.iter().filter(|&&s| s == 1).count(), 288);
        assert!((g.axes[0][27] - 7.0).abs() < 1e-6);
        assert!(g.available.contains(&"c1".to_string()));
    }

    fn structured_points(binary: bool) -> Vec<u8> {
        let mut f = format!(
            "# vtk DataFile Version 3.0\ntest\n{}\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\nORIGIN 0 0 0\nSPACING 1 1 2\nPOINT_DATA 8\nSCALARS d float 1\nLOOKUP_TABLE default\n",
            if binary { "BINARY" } else { "ASCII" }
        )
        .into_bytes();
        let vals: Vec<f32> = (0..8).map(|x| x as f32 * 0.5).collect();
        if binary {
            for v in &vals {
                f.extend(v.to_be_bytes());
            }
            f.extend(b"\nSCALARS m bit\nLOOKUP_TABLE default\n");
            f.push(0b1010_0000);
            f.extend(b"\n");
        } else {
            for v in &vals {
                f.extend(format!("{v}\n").bytes());
            }
            f.extend(b"SCALARS m bit\nLOOKUP_TABLE default\n1 0 1 0 0 0 0 0\n");
        }
        f
    }

    #[test]
    fn structured_points_ascii_and_binary() {
        for binary in [false, true] {
            let g = parse_vtk_legacy(&structured_points(binary), Path::new("t.vtk"), &["d", "m"])
                .unwrap();
            assert_eq!(
                g.arrays["d"],
                (0..8).map(|x| x as f32 * 0.5).collect::<Vec<_>>()
            );
            assert_eq!(g.arrays["m"], vec![1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
            assert_eq!(g.axes[2], vec![0.0, 2.0]);
        }
    }

    /// VTK 9's writers put dataset field data (a `FIELD` block such as a TimeValue) before the
    /// geometry: it is skipped, in ASCII and binary, and the file reads as without it.
    #[test]
    fn dataset_field_data_before_the_geometry_is_skipped() {
        for binary in [false, true] {
            let plain = structured_points(binary);
            let at = plain.windows(8).position(|w| w == b"DIMENSIO").unwrap();
            let mut with_field = plain[..at].to_vec();
            with_field.extend(b"FIELD FieldData 2\nTimeValue 1 1 double\n");
            if binary {
                with_field.extend(2.5f64.to_be_bytes());
                with_field.extend(b"\nnames 2 2 int\n");
                for v in [1i32, 2, 3, 4] {
                    with_field.extend(v.to_be_bytes());
                }
                with_field.extend(b"\n");
            } else {
                with_field.extend(b"2.5\nnames 2 2 int\n1 2 3 4\n");
            }
            with_field.extend(&plain[at..]);
            let a = parse_vtk_legacy(&plain, Path::new("t.vtk"), &["d"]).unwrap();
            let b = parse_vtk_legacy(&with_field, Path::new("t.vtk"), &["d"]).unwrap();
            assert_eq!(a.arrays, b.arrays, "binary {binary}");
            assert_eq!(a.axes, b.axes);
            assert_eq!(a.available, b.available);
        }
    }

    #[test]
    fn rectilinear_grid_and_errors() {
        let f = b"# vtk DataFile Version 2.0\nr\nASCII\nDATASET RECTILINEAR_GRID\nDIMENSIONS 2 1 1\nX_COORDINATES 2 float\n0 3\nY_COORDINATES 1 float\n0\nZ_COORDINATES 1 float\n0\nPOINT_DATA 2\nSCALARS d double\nLOOKUP_TABLE default\n1 2\n";
        let g = parse_vtk_legacy(f, Path::new("r.vtk"), &[]).unwrap();
        assert_eq!(g.arrays["d"], vec![1.0, 2.0]);
        assert_eq!(g.axes[0], vec![0.0, 3.0]);
        let cut = &f[..f.len() - 3];
        let e = parse_vtk_legacy(cut, Path::new("r.vtk"), &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("r.vtk: line 15") && e.contains("1 of 2"), "{e}");
        let e = parse_vtk_legacy(f, Path::new("r.vtk"), &["zz"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("no point array \"zz\""), "{e}");
        let bad = String::from_utf8_lossy(f).replace("0 3\n", "0 x\n");
        let e = parse_vtk_legacy(bad.as_bytes(), Path::new("r.vtk"), &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 7") && e.contains("\"x\""), "{e}");
        let e = parse_vtk_legacy(b"", Path::new("e.vtk"), &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("e.vtk: line 1") && e.contains("empty"), "{e}");
    }

    #[test]
    fn huge_dimensions_and_f32_overflow_are_errors() {
        let f = b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 4000000000 4000000000 1\nPOINT_DATA 2\nSCALARS d float\nLOOKUP_TABLE default\n1 2\n";
        let e = parse_vtk_legacy(f, Path::new("h.vtk"), &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("h.vtk: line 5") && e.contains("can hold"), "{e}");
        let f = b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 1 1\nPOINT_DATA 2\nSCALARS d double\nLOOKUP_TABLE default\n1 1e39\n";
        let e = parse_vtk_legacy(f, Path::new("o.vtk"), &[])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 8") && e.contains("too large for f32"),
            "{e}"
        );
        // An explicit infinity is an obstacle, as documented.
        let f = String::from_utf8_lossy(f).replace("1e39", "inf");
        let g = parse_vtk_legacy(f.as_bytes(), Path::new("o.vtk"), &[]).unwrap();
        assert_eq!(g.arrays["d"], vec![1.0, f32::INFINITY]);
    }

    proptest! {
        #[test]
        fn corrupted_files_never_panic(cut in 0usize..200, flip in 0usize..200, byte in any::<u8>(), binary in any::<bool>()) {
            let mut f = structured_points(binary);
            if flip < f.len() { f[flip] = byte; }
            f.truncate(f.len().saturating_sub(cut));
            let _ = parse_vtk_legacy(&f, Path::new("f.vtk"), &["d"]);
        }
        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            let mut f = b"# vtk DataFile Version 3.0\nt\n".to_vec();
            f.extend(bytes);
            let _ = parse_vtk_legacy(&f, Path::new("f.vtk"), &[]);
        }
    }
}
