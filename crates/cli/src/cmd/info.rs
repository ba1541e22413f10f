//! `tunnelvis info FILE [--q Q] [--json]`: what a file holds, as `key: value` lines (or one
//! JSON object with the same keys), for every format tunnelvis reads: PLOT3D grid, solution and
//! function files (layout detected, blocks, dimensions, coordinate and variable ranges, IBLANK
//! counts), VTK legacy, `.vti`, raw samples with `--dims`, tap and grid tables (CSV/text,
//! Tecplot) and `.tek` streams (the stream summary). Keys are documented in `docs/formats.md`.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use volume::plot3d::{self, Kind, Records, qvars};
use volume::raw::{Endian, RawFormat};
use volume::{Dims, vti, vtk_legacy};

use crate::cmd::plot3d_input::{Plot3dArgs, warn_surplus};
use crate::cmd::volume::{EndianArg, SampleArg, sample_type};
use crate::output::{self, StreamSummary};

/// Arguments of `tunnelvis info`.
#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    /// The file: PLOT3D (.xyz, .x, .q, .f, or any name: detected), .vtk, .vti, raw (with
    /// --dims), a table (.csv, .txt, .dat, .tec) or a .tek stream.
    pub input: PathBuf,
    /// One JSON object instead of `key: value` lines.
    #[arg(long)]
    pub json: bool,
    /// Raw dimensions NX,NY,NZ.
    #[arg(long, value_name = "NX,NY,NZ", value_parser = crate::cmd::plot3d_input::parse_triple)]
    pub dims: Option<[usize; 3]>,
    /// Raw sample type.
    #[arg(long = "type", value_enum, default_value = "f32")]
    pub sample: SampleArg,
    /// Raw byte order.
    #[arg(long, value_enum, default_value = "little")]
    pub endian: EndianArg,
    /// PLOT3D flags (--q, --function, --block, layout overrides, --gamma).
    #[command(flatten)]
    pub plot3d: Plot3dArgs,
}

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
    fn push(&mut self, key: impl Into<String>, value: Value) {
        self.lines.push((key.into(), value));
    }
    fn text(&mut self, key: impl Into<String>, value: impl Into<String>) {
        self.push(key, Value::Text(value.into()));
    }
    fn count(&mut self, key: impl Into<String>, value: usize) {
        self.push(key, Value::Count(value as u64));
    }
    fn range(&mut self, key: impl Into<String>, values: impl IntoIterator<Item = f64>) {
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

fn selected(count: usize, block: Option<usize>, path: &Path) -> anyhow::Result<Vec<usize>> {
    match block {
        Some(b) if b >= count => bail!(
            "{}: --block {b}: the file has {count} block(s), numbered 0 to {}",
            path.display(),
            count.saturating_sub(1)
        ),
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
        args: &Plot3dArgs,
        grid_dims: Option<&[[usize; 3]]>,
    ) -> anyhow::Result<Vec<usize>> {
        if let Some(g) = grid_dims
            && self.dims != g
        {
            bail!(
                "{} has blocks {:?}, the grid {g:?}: they do not describe the same grid",
                self.path.display(),
                self.dims
            );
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
        let blocks = selected(self.dims.len(), args.block, self.path)?;
        if grid_dims.is_none() {
            dims_lines(info, self.dims, &blocks);
        }
        Ok(blocks)
    }
}

fn solution_lines(
    info: &mut Info,
    path: &Path,
    args: &Plot3dArgs,
    grid_dims: Option<&[[usize; 3]]>,
) -> anyhow::Result<()> {
    let sol = plot3d::read_solution(path, &args.plot3d_hints_for_values())?;
    warn_surplus(&sol);
    let dims: Vec<[usize; 3]> = sol.blocks.iter().map(|b| b.dims).collect();
    let file = ValuesFile {
        path,
        kind: "q",
        dims: &dims,
        layout: &sol.layout,
        surplus: sol.surplus,
    };
    let blocks = file.header_lines(info, args, grid_dims)?;
    for &b in &blocks {
        let block = &sol.blocks[b];
        for (name, v) in ["mach", "alpha", "reynolds", "time"]
            .iter()
            .zip(block.freestream)
        {
            info.push(format!("block {b} {name}"), Value::Number(v));
        }
        for name in qvars::Q_VARIABLES {
            if let Ok(values) = qvars::q_variable(block, name, args.gamma) {
                info.range(format!("block {b} {name} range"), values);
            }
        }
    }
    Ok(())
}

fn function_lines(
    info: &mut Info,
    path: &Path,
    args: &Plot3dArgs,
    grid_dims: Option<&[[usize; 3]]>,
) -> anyhow::Result<()> {
    let fun = plot3d::read_function(path, &args.plot3d_hints_for_values())?;
    warn_surplus(&fun);
    let dims: Vec<[usize; 3]> = fun.blocks.iter().map(|b| b.dims).collect();
    let file = ValuesFile {
        path,
        kind: "function",
        dims: &dims,
        layout: &fun.layout,
        surplus: fun.surplus,
    };
    let blocks = file.header_lines(info, args, grid_dims)?;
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

fn plot3d_lines(info: &mut Info, path: &Path, kind: Kind, args: &InfoArgs) -> anyhow::Result<()> {
    match kind {
        Kind::Grid => {
            let grid = plot3d::read_grid(path, &args.plot3d.hints())?;
            warn_surplus(&grid);
            info.text("format", "plot3d grid");
            layout_lines(info, "", &grid.layout, grid.surplus, grid.blocks.len());
            info.text("iblank", if grid.layout.iblank { "yes" } else { "no" });
            let blocks = selected(grid.blocks.len(), args.plot3d.block, path)?;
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
                }
            }
            if let Some(q) = &args.plot3d.q {
                solution_lines(info, q, &args.plot3d, Some(&dims))?;
            }
            if let Some(f) = &args.plot3d.function {
                function_lines(info, f, &args.plot3d, Some(&dims))?;
            }
        }
        Kind::Solution => {
            info.text("format", "plot3d solution");
            solution_lines(info, path, &args.plot3d, None)?;
        }
        Kind::Function => {
            info.text("format", "plot3d function");
            function_lines(info, path, &args.plot3d, None)?;
        }
    }
    Ok(())
}

impl Plot3dArgs {
    /// Layout hints for solution and function files (IBLANK is a grid-only attribute).
    pub fn plot3d_hints_for_values(&self) -> plot3d::LayoutHints {
        plot3d::LayoutHints {
            iblank: None,
            ..self.hints()
        }
    }
}

fn vtk_lines(info: &mut Info, path: &Path) -> anyhow::Result<()> {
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
                .any(|(i, &v)| (v - (axis[0] + i as f64 * step)).abs() > 1e-6 * extent)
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

fn vti_lines(info: &mut Info, path: &Path) -> anyhow::Result<()> {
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

fn raw_lines(info: &mut Info, path: &Path, args: &InfoArgs) -> anyhow::Result<()> {
    let [nx, ny, nz] = args.dims.with_context(|| {
        format!(
            "{}: not a recognised format (PLOT3D detection: {}); a raw volume needs --dims NX,NY,NZ",
            path.display(),
            plot3d_failure(path, &args.plot3d)
        )
    })?;
    let dims = Dims::new(nx, ny, nz)?;
    let format = RawFormat {
        sample: sample_type(args.sample),
        endian: match args.endian {
            EndianArg::Little => Endian::Little,
            EndianArg::Big => Endian::Big,
        },
        obstacle_sentinel: None,
        clamp_negative: false,
    };
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let need = dims.len() as u64 * format.sample.size() as u64;
    if bytes.len() as u64 != need {
        bail!(
            "{}: {} bytes, but {nx}×{ny}×{nz} samples of {} need exactly {need} bytes (wrong --dims or --type?)",
            path.display(),
            bytes.len(),
            format.sample.name()
        );
    }
    let mut values = vec![0.0f32; dims.len()];
    volume::raw::decode_samples(&bytes, format, &mut values);
    info.text("format", "raw");
    info.text("sample", format.sample.name());
    info.push("dimensions", Value::Dims(vec![nx, ny, nz]));
    info.count("nodes", dims.len());
    info.range("range", values.iter().map(|&v| f64::from(v)));
    info.count(
        "obstacles",
        values.iter().filter(|v| **v == f32::INFINITY).count(),
    );
    info.count("nan", values.iter().filter(|v| v.is_nan()).count());
    Ok(())
}

fn plot3d_failure(path: &Path, args: &Plot3dArgs) -> String {
    match std::fs::read(path) {
        Ok(bytes) => match plot3d::detect_kind(&bytes, path, &args.hints()) {
            Ok(_) => "fits".into(),
            Err(e) => e.to_string(),
        },
        Err(e) => e.to_string(),
    }
}

fn table_lines(info: &mut Info, path: &Path) -> anyhow::Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let head = text.trim_start().to_ascii_uppercase();
    if head.starts_with("TITLE")
        || head.starts_with("VARIABLES")
        || head.starts_with("ZONE")
        || output::extension(path) == "tec"
    {
        let t = interp::tecplot::TecplotData::parse(&text, &path.display().to_string())?;
        info.text("format", "tecplot ascii");
        info.text("title", t.title.clone());
        info.text("variables", t.variables.join(", "));
        info.count("zones", t.zones.len());
        info.count("points", t.zones.iter().map(|z| z.rows.len()).sum());
        for (v, name) in t.variables.iter().enumerate() {
            info.range(
                format!("column {name} range"),
                t.zones
                    .iter()
                    .flat_map(|z| z.rows.iter().filter_map(move |r| r.get(v).copied())),
            );
        }
        return Ok(());
    }
    let table = interp::csv::Table::parse(&text, &path.display().to_string())?;
    info.text("format", "table");
    info.count("rows", table.rows.len());
    info.text("columns", table.header.join(", "));
    for (c, name) in table.header.iter().enumerate() {
        let values: Option<Vec<f64>> = table
            .rows
            .iter()
            .map(|r| r.fields.get(c).and_then(|f| f.text.parse::<f64>().ok()))
            .collect();
        match values {
            Some(v) => info.range(format!("column {name} range"), v),
            None => {
                let distinct: std::collections::BTreeSet<&str> = table
                    .rows
                    .iter()
                    .filter_map(|r| r.fields.get(c).map(|f| f.text.as_str()))
                    .collect();
                info.count(format!("column {name} distinct"), distinct.len());
            }
        }
    }
    Ok(())
}

fn tek_lines(info: &mut Info, path: &Path) -> anyhow::Result<()> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let items = tek4115::decoder::decode(&bytes);
    let commands = items.iter().filter(|i| i.is_ok()).count();
    let errors = items.len() - commands;
    let summary = StreamSummary {
        bytes: bytes.len() as u64,
        commands: commands as u64,
    };
    info.text("format", "tek4115 stream");
    info.count("bytes", bytes.len());
    info.count("commands", commands);
    info.count("decode errors", errors);
    let line = summary.line();
    info.text("stream", line.strip_prefix("stream: ").unwrap_or(&line));
    Ok(())
}

/// Gather the info lines of `args.input`.
pub fn gather(args: &InfoArgs) -> anyhow::Result<Info> {
    let path = args.input.as_path();
    let mut info = Info::default();
    info.text("file", path.display().to_string());
    let ext = output::extension(path);
    match ext.as_str() {
        "vtk" => vtk_lines(&mut info, path)?,
        "vti" => vti_lines(&mut info, path)?,
        "tek" => tek_lines(&mut info, path)?,
        "csv" | "txt" | "dat" | "tec" | "plt" | "tsv" => table_lines(&mut info, path)?,
        _ => {
            if let Some(kind) = plot3d::kind_from_extension(path) {
                plot3d_lines(&mut info, path, kind, args)?;
            } else if args.dims.is_some() {
                raw_lines(&mut info, path, args)?;
            } else {
                let bytes = std::fs::read(path)
                    .with_context(|| format!("cannot read {}", path.display()))?;
                match plot3d::detect_kind(&bytes, path, &args.plot3d.hints()) {
                    Ok((kind, _)) => plot3d_lines(&mut info, path, kind, args)?,
                    Err(_) => raw_lines(&mut info, path, args)?,
                }
            }
        }
    }
    Ok(info)
}

/// Run `tunnelvis info`.
pub fn run(args: InfoArgs) -> anyhow::Result<()> {
    let info = gather(&args)?;
    let text = if args.json {
        info.to_json()
    } else {
        info.to_lines()
    };
    print!("{text}");
    Ok(())
}
