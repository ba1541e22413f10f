//! What a volume file holds, as ordered `key: value` lines or one JSON object with the same
//! keys (`tunnelvis info`; the keys are documented in `docs/formats.md`): PLOT3D grid,
//! solution and function files (layout detected, blocks, dimensions, coordinate and variable
//! ranges, IBLANK counts), VTK legacy, `.vti` and raw samples. [`describe`] picks the format by
//! [`crate::detect`]'s rule; callers that describe other files (tables, streams) add their lines
//! to the same [`Info`].

use std::path::Path;

use crate::detect::Format;
use crate::error::FormatError;
use crate::notice::Notice;
use crate::open::OpenOptions;
use crate::plot3d::paired::Plot3dOptions;
use crate::plot3d::{self, Kind, Plot3dError, Plot3dFile, Records, qvars};
use crate::raw::{Endian, RawFormat};
use crate::source::Dims;
use crate::{vti, vtk_legacy};

/// One value of an info line.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Text.
    Text(String),
    /// A count.
    Count(u64),
    /// A number.
    Number(f64),
    /// Min and max.
    Range(f64, f64),
    /// Node counts along i, j, k.
    Dims(Vec<usize>),
    /// Three numbers (origin, spacing).
    Triple([f64; 3]),
}

/// A number as text: integers without a fraction, others in Rust's shortest round-trip form
/// (exponent for very small and large magnitudes).
fn number(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e15 {
        format!("{v}")
    } else {
        format!("{v:?}")
    }
}

impl Value {
    fn text(&self) -> String {
        match self {
            Value::Text(t) => t.clone(),
            Value::Count(c) => c.to_string(),
            Value::Number(v) => number(*v),
            Value::Range(a, b) => format!("{} {}", number(*a), number(*b)),
            Value::Dims(d) => d
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(" "),
            Value::Triple(t) => t.map(number).join(" "),
        }
    }

    fn json(&self) -> String {
        let num = |v: f64| {
            if v.is_finite() {
                format!("{v:?}")
            } else {
                format!("\"{v}\"")
            }
        };
        match self {
            Value::Text(t) => json_string(t),
            Value::Count(c) => c.to_string(),
            Value::Number(v) => num(*v),
            Value::Range(a, b) => format!("[{}, {}]", num(*a), num(*b)),
            Value::Dims(d) => format!(
                "[{}]",
                d.iter()
                    .map(|v| v.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Value::Triple(t) => format!("[{}]", t.map(num).join(", ")),
        }
    }
}

fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The ordered `key: value` lines.
#[derive(Debug, Default)]
pub struct Info {
    lines: Vec<(String, Value)>,
}

impl Info {
    /// Append a line.
    pub fn push(&mut self, key: impl Into<String>, value: Value) {
        self.lines.push((key.into(), value));
    }
    /// Append a text line.
    pub fn text(&mut self, key: impl Into<String>, value: impl Into<String>) {
        self.push(key, Value::Text(value.into()));
    }
    /// Append a count.
    pub fn count(&mut self, key: impl Into<String>, value: usize) {
        self.push(key, Value::Count(value as u64));
    }
    /// Append the min and max of the non-NaN `values` (no line when there are none).
    pub fn range(&mut self, key: impl Into<String>, values: impl IntoIterator<Item = f64>) {
        if let Some((a, b)) = range(values) {
            self.push(key, Value::Range(a, b));
        }
    }

    /// `key: value` lines.
    pub fn to_lines(&self) -> String {
        self.lines
            .iter()
            .map(|(k, v)| format!("{k}: {}\n", v.text()))
            .collect()
    }

    /// One JSON object, keys in order.
    pub fn to_json(&self) -> String {
        let body: Vec<String> = self
            .lines
            .iter()
            .map(|(k, v)| format!("  {}: {}", json_string(k), v.json()))
            .collect();
        format!("{{\n{}\n}}\n", body.join(",\n"))
    }
}

/// Min and max of the non-NaN values (infinities included).
fn range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let mut r: Option<(f64, f64)> = None;
    for v in values {
        if v.is_nan() {
            continue;
        }
        r = Some(match r {
            None => (v, v),
            Some((a, b)) => (a.min(v), b.max(v)),
        });
    }
    r
}

fn layout_lines(
    info: &mut Info,
    prefix: &str,
    layout: &plot3d::Layout,
    surplus: u64,
    blocks: usize,
) {
    info.text(format!("{prefix}layout"), layout.to_string());
    info.text(
        format!("{prefix}endian"),
        match layout.endian {
            Endian::Little => "little",
            Endian::Big => "big",
        },
    );
    info.text(
        format!("{prefix}precision"),
        match layout.precision {
            plot3d::Precision::Single => "single",
            plot3d::Precision::Double => "double",
        },
    );
    info.text(
        format!("{prefix}records"),
        match layout.records {
            Records::None => "none",
            Records::Fortran => "fortran",
        },
    );
    info.text(format!("{prefix}dim"), layout.dim.to_string());
    info.text(
        format!("{prefix}multi-block"),
        if layout.multi_block { "yes" } else { "no" },
    );
    info.count(format!("{prefix}blocks"), blocks);
    info.push(format!("{prefix}surplus bytes"), Value::Count(surplus));
}

fn selected(count: usize, block: Option<usize>, path: &Path) -> Result<Vec<usize>, FormatError> {
    match block {
        Some(b) if b >= count => Err(Plot3dError::NoSuchBlock {
            path: path.to_path_buf(),
            block: b,
            blocks: count,
        }
        .into()),
        Some(b) => Ok(vec![b]),
        None => Ok((0..count).collect()),
    }
}

fn dims_lines(info: &mut Info, dims: &[[usize; 3]], blocks: &[usize]) {
    if dims.len() == 1 {
        info.push("dimensions", Value::Dims(dims[0].to_vec()));
        info.count("nodes", dims[0].iter().product());
    }
    for &b in blocks {
        info.push(
            format!("block {b} dimensions"),
            Value::Dims(dims[b].to_vec()),
        );
        info.count(format!("block {b} nodes"), dims[b].iter().product());
    }
}

/// A PLOT3D solution or function file, as its header lines need it.
struct ValuesFile<'a> {
    path: &'a Path,
    /// `q` or `function`: the key prefix when the file is shown beside its grid.
    kind: &'a str,
    dims: &'a [[usize; 3]],
    layout: &'a plot3d::Layout,
    surplus: u64,
}

impl ValuesFile<'_> {
    /// The lines every values file prints (its name beside a grid, its layout, and its
    /// dimensions when shown alone), after checking its blocks against the grid's; returns the
    /// blocks selected by `--block`.
    fn header_lines(
        &self,
        info: &mut Info,
        options: &Plot3dOptions,
        grid_dims: Option<&[[usize; 3]]>,
    ) -> Result<Vec<usize>, FormatError> {
        if let Some(g) = grid_dims
            && self.dims != g
        {
            return Err(Plot3dError::Mismatch {
                message: format!(
                    "{} has blocks {:?}, the grid {g:?}: they do not describe the same grid",
                    self.path.display(),
                    self.dims
                ),
            }
            .into());
        }
        let prefix = match grid_dims {
            None => String::new(),
            Some(_) => {
                info.text(
                    format!("{} file", self.kind),
                    self.path.display().to_string(),
                );
                format!("{} ", self.kind)
            }
        };
        layout_lines(info, &prefix, self.layout, self.surplus, self.dims.len());
        let blocks = selected(self.dims.len(), options.block, self.path)?;
        if grid_dims.is_none() {
            dims_lines(info, self.dims, &blocks);
        }
        Ok(blocks)
    }
}

/// Hand a file's surplus warning, if any, to `notice`.
fn surplus<B>(file: &Plot3dFile<B>, notice: &mut dyn FnMut(Notice)) {
    if let Some(w) = file.surplus_warning() {
        notice(Notice::Surplus(w));
    }
}

/// Distinct IBLANK values listed one by one; more become one `other values` line.
pub const MAX_IBLANK_VALUES: usize = 16;

/// IBLANK counts by kind and by distinct value (PLOT3D manual §8 / overset practice: 1 = field
/// point, 0 = hole, −n = fringe point interpolated from block n, anything else "other"):
/// `block B iblank kinds: field F, hole H, fringe R, other O`, then `block B iblank V: count`
/// for each distinct value in ascending order (0 excepted: `block B iblank 0` already holds
/// it), with a fringe value's donor named in `block B iblank V donor: block n`.
fn iblank_lines(info: &mut Info, b: usize, ib: &[i32]) {
    let mut counts = std::collections::BTreeMap::<i32, usize>::new();
    for &v in ib {
        *counts.entry(v).or_default() += 1;
    }
    let of = |f: &dyn Fn(i32) -> bool| -> usize {
        counts.iter().filter(|(v, _)| f(**v)).map(|(_, c)| c).sum()
    };
    info.text(
        format!("block {b} iblank kinds"),
        format!(
            "field {}, hole {}, fringe {}, other {}",
            of(&|v| v == 1),
            of(&|v| v == 0),
            of(&|v| v < 0),
            of(&|v| v > 1)
        ),
    );
    let nonzero: Vec<(i32, usize)> = counts
        .iter()
        .filter(|(v, _)| **v != 0)
        .map(|(v, c)| (*v, *c))
        .collect();
    for &(v, c) in nonzero.iter().take(MAX_IBLANK_VALUES) {
        info.count(format!("block {b} iblank {v}"), c);
        if v < 0 {
            info.text(
                format!("block {b} iblank {v} donor"),
                format!("block {}", -i64::from(v)),
            );
        }
    }
    if nonzero.len() > MAX_IBLANK_VALUES {
        let rest = &nonzero[MAX_IBLANK_VALUES..];
        info.text(
            format!("block {b} iblank other values"),
            format!(
                "{} nodes with {} more distinct values",
                rest.iter().map(|(_, c)| c).sum::<usize>(),
                rest.len()
            ),
        );
    }
}

fn solution_lines(
    info: &mut Info,
    path: &Path,
    options: &Plot3dOptions,
    grid_dims: Option<&[[usize; 3]]>,
    notice: &mut dyn FnMut(Notice),
) -> Result<(), FormatError> {
    let sol = plot3d::read_solution(path, &options.value_hints())?;
    surplus(&sol, notice);
    let dims: Vec<[usize; 3]> = sol.blocks.iter().map(|b| b.dims).collect();
    let file = ValuesFile {
        path,
        kind: "q",
        dims: &dims,
        layout: &sol.layout,
        surplus: sol.surplus,
    };
    let blocks = file.header_lines(info, options, grid_dims)?;
    for &b in &blocks {
        let block = &sol.blocks[b];
        for (name, v) in ["mach", "alpha", "reynolds", "time"]
            .iter()
            .zip(block.freestream)
        {
            info.push(format!("block {b} {name}"), Value::Number(v));
        }
        for name in qvars::Q_VARIABLES {
            if let Ok(values) = qvars::q_variable(block, name, options.gamma) {
                info.range(format!("block {b} {name} range"), values);
            }
        }
    }
    Ok(())
}

fn function_lines(
    info: &mut Info,
    path: &Path,
    options: &Plot3dOptions,
    grid_dims: Option<&[[usize; 3]]>,
    notice: &mut dyn FnMut(Notice),
) -> Result<(), FormatError> {
    let fun = plot3d::read_function(path, &options.value_hints())?;
    surplus(&fun, notice);
    let dims: Vec<[usize; 3]> = fun.blocks.iter().map(|b| b.dims).collect();
    let file = ValuesFile {
        path,
        kind: "function",
        dims: &dims,
        layout: &fun.layout,
        surplus: fun.surplus,
    };
    let blocks = file.header_lines(info, options, grid_dims)?;
    for &b in &blocks {
        let block = &fun.blocks[b];
        info.count(format!("block {b} functions"), block.functions.len());
        for (f, values) in block.functions.iter().enumerate() {
            info.range(
                format!("block {b} function-{f} range"),
                values.iter().copied(),
            );
        }
    }
    Ok(())
}

fn plot3d_lines(
    info: &mut Info,
    path: &Path,
    kind: Kind,
    options: &Plot3dOptions,
    notice: &mut dyn FnMut(Notice),
) -> Result<(), FormatError> {
    match kind {
        Kind::Grid => {
            let grid = plot3d::read_grid(path, &options.hints)?;
            surplus(&grid, notice);
            info.text("format", "plot3d grid");
            layout_lines(info, "", &grid.layout, grid.surplus, grid.blocks.len());
            info.text("iblank", if grid.layout.iblank { "yes" } else { "no" });
            let blocks = selected(grid.blocks.len(), options.block, path)?;
            let dims: Vec<[usize; 3]> = grid.blocks.iter().map(|b| b.dims).collect();
            dims_lines(info, &dims, &blocks);
            for &b in &blocks {
                let g = &grid.blocks[b];
                info.range(format!("block {b} x range"), g.x.iter().copied());
                info.range(format!("block {b} y range"), g.y.iter().copied());
                info.range(format!("block {b} z range"), g.z.iter().copied());
                if let Some(ib) = &g.iblank {
                    info.count(
                        format!("block {b} iblank 0"),
                        ib.iter().filter(|&&v| v == 0).count(),
                    );
                    info.count(
                        format!("block {b} iblank nonzero"),
                        ib.iter().filter(|&&v| v != 0).count(),
                    );
                    iblank_lines(info, b, ib);
                }
            }
            if let Some(q) = &options.q {
                solution_lines(info, q, options, Some(&dims), notice)?;
            }
            if let Some(f) = &options.function {
                function_lines(info, f, options, Some(&dims), notice)?;
            }
        }
        Kind::Solution => {
            info.text("format", "plot3d solution");
            solution_lines(info, path, options, None, notice)?;
        }
        Kind::Function => {
            info.text("format", "plot3d function");
            function_lines(info, path, options, None, notice)?;
        }
    }
    Ok(())
}

fn vtk_lines(info: &mut Info, path: &Path) -> Result<(), FormatError> {
    let first = vtk_legacy::read_vtk_legacy(path, &[])?;
    let names: Vec<&str> = first.available.iter().map(String::as_str).collect();
    let grid = vtk_legacy::read_vtk_legacy(path, &names)?;
    info.text("format", "vtk legacy");
    info.push(
        "dimensions",
        Value::Dims(vec![grid.dims.nx, grid.dims.ny, grid.dims.nz]),
    );
    info.count("nodes", grid.dims.len());
    let mut uniform = true;
    for (a, axis) in grid.axes.iter().enumerate() {
        let name = ["x", "y", "z"][a];
        info.range(format!("{name} range"), axis.iter().copied());
        if axis.len() > 2 {
            let step = (axis[axis.len() - 1] - axis[0]) / (axis.len() - 1) as f64;
            let extent = (axis[axis.len() - 1] - axis[0])
                .abs()
                .max(f64::MIN_POSITIVE);
            if axis
                .iter()
                .enumerate()
                .any(|(i, &v)| (v - (axis[0] + i as f64 * step)).abs() > AXIS_UNIFORMITY * extent)
            {
                uniform = false;
            }
        }
    }
    info.text("spacing", if uniform { "uniform" } else { "non-uniform" });
    info.text("arrays", grid.available.join(", "));
    for name in &grid.available {
        if let Some(values) = grid.arrays.get(name) {
            info.range(
                format!("array {name} range"),
                values.iter().map(|&v| f64::from(v)),
            );
        }
    }
    Ok(())
}

/// Relative distance (of the axis extent) from equal steps still shown as `spacing: uniform`.
const AXIS_UNIFORMITY: f64 = 1e-6;

fn vti_lines(info: &mut Info, path: &Path) -> Result<(), FormatError> {
    let first = vti::read_vti(
        path,
        &vti::ArraySelection {
            name: None,
            clamp_negative: false,
        },
    );
    let img = match first {
        Ok(img) => img,
        Err(_) => vti::read_vti(
            path,
            &vti::ArraySelection {
                name: None,
                clamp_negative: true,
            },
        )?,
    };
    info.text("format", "vti");
    info.push(
        "dimensions",
        Value::Dims(vec![
            img.volume.dims().nx,
            img.volume.dims().ny,
            img.volume.dims().nz,
        ]),
    );
    info.count("nodes", img.volume.dims().len());
    info.push("origin", Value::Triple(img.origin));
    info.push("spacing", Value::Triple(img.spacing));
    info.text("arrays", img.arrays.join(", "));
    for name in &img.arrays {
        match vti::read_vti(
            path,
            &vti::ArraySelection {
                name: Some(name.clone()),
                clamp_negative: false,
            },
        ) {
            Ok(a) => {
                info.range(
                    format!("array {name} range"),
                    a.volume.data().iter().map(|&v| f64::from(v)),
                );
                let solid = a.volume.data().iter().filter(|v| v.is_infinite()).count();
                if solid > 0 {
                    info.count(format!("array {name} obstacles"), solid);
                }
            }
            Err(e) => info.text(
                format!("array {name}"),
                format!("not a density array ({e})"),
            ),
        }
    }
    Ok(())
}

fn raw_lines(
    info: &mut Info,
    path: &Path,
    dims: Dims,
    format: RawFormat,
) -> Result<(), FormatError> {
    let bytes = read(path)?;
    let need = dims.len() as u64 * format.sample.size() as u64;
    if bytes.len() as u64 != need {
        return Err(FormatError::SizeMismatch {
            path: path.to_path_buf(),
            expected: need,
            actual: bytes.len() as u64,
            nx: dims.nx,
            ny: dims.ny,
            nz: dims.nz,
            sample: format.sample.name(),
        });
    }
    let mut values = vec![0.0f32; dims.len()];
    crate::raw::decode_samples(&bytes, format, &mut values);
    info.text("format", "raw");
    info.text("sample", format.sample.name());
    info.push("dimensions", Value::Dims(vec![dims.nx, dims.ny, dims.nz]));
    info.count("nodes", dims.len());
    info.range("range", values.iter().map(|&v| f64::from(v)));
    info.count(
        "obstacles",
        values.iter().filter(|v| **v == f32::INFINITY).count(),
    );
    info.count("nan", values.iter().filter(|v| v.is_nan()).count());
    Ok(())
}

fn read(path: &Path) -> Result<Vec<u8>, FormatError> {
    crate::input_file::check_regular(path)?;
    std::fs::read(path).map_err(|source| FormatError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// Add the lines of the volume file `path` to `info`, its format found by `options`
/// ([`OpenOptions::format_of`]; raw needs `options.dims`, sample type and byte order; PLOT3D
/// takes `options.plot3d`'s values, block, γ and layout). Surplus warnings go to `notice`.
pub fn describe(
    info: &mut Info,
    path: &Path,
    options: &OpenOptions,
    notice: &mut dyn FnMut(Notice),
) -> Result<(), FormatError> {
    match options.format_of(path) {
        Format::VtkLegacy => vtk_lines(info, path),
        Format::Vti => vti_lines(info, path),
        Format::Plot3d(kind) => plot3d_lines(info, path, kind, &options.plot3d, notice),
        Format::Raw => match options.dims {
            Some(dims) => {
                let format = RawFormat {
                    obstacle_sentinel: None,
                    clamp_negative: false,
                    ..options.raw_format()
                };
                raw_lines(info, path, dims, format)
            }
            None => {
                let bytes = read(path)?;
                let failure = match plot3d::detect_kind(&bytes, path, &options.plot3d.hints) {
                    Ok(_) => "fits".to_string(),
                    Err(e) => e.to_string(),
                };
                Err(FormatError::Input {
                    path: path.to_path_buf(),
                    message: format!(
                        "not a recognised format (PLOT3D detection: {failure}); a raw volume needs --dims NX,NY,NZ"
                    ),
                })
            }
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iblank_counts_every_distinct_value_by_kind() {
        let mut ib = vec![1; 30];
        ib.extend([0; 10]);
        ib.extend([-2; 12]);
        ib.extend([7; 5]);
        ib.extend([-1; 3]);
        let mut info = Info::default();
        iblank_lines(&mut info, 0, &ib);
        let lines: Vec<(String, String)> = info
            .lines
            .iter()
            .map(|(k, v)| (k.clone(), v.text()))
            .collect();
        let get = |k: &str| {
            lines
                .iter()
                .find(|(key, _)| key == k)
                .map(|(_, v)| v.as_str())
        };
        assert_eq!(
            get("block 0 iblank kinds"),
            Some("field 30, hole 10, fringe 15, other 5")
        );
        assert_eq!(get("block 0 iblank -2"), Some("12"));
        assert_eq!(get("block 0 iblank -2 donor"), Some("block 2"));
        assert_eq!(get("block 0 iblank -1"), Some("3"));
        assert_eq!(get("block 0 iblank 1"), Some("30"));
        assert_eq!(get("block 0 iblank 7"), Some("5"));
        // ascending order of values
        let order: Vec<&str> = lines.iter().map(|(k, _)| k.as_str()).collect();
        assert!(
            order.iter().position(|k| *k == "block 0 iblank -2")
                < order.iter().position(|k| *k == "block 0 iblank 7")
        );
    }

    #[test]
    fn many_distinct_iblank_values_are_summarised() {
        let ib: Vec<i32> = (1..=40).collect();
        let mut info = Info::default();
        iblank_lines(&mut info, 3, &ib);
        assert_eq!(info.lines.len(), 1 + MAX_IBLANK_VALUES + 1);
        let last = info.lines.last().unwrap();
        assert_eq!(last.0, "block 3 iblank other values");
        assert_eq!(last.1.text(), "24 nodes with 24 more distinct values");
    }
}
