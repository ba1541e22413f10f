//! `tunnelvis info FILE [--q Q] [--json]`: what a file holds, as `key: value` lines (or one
//! JSON object with the same keys), for every format tunnelvis reads: PLOT3D grid, solution and
//! function files (layout detected, blocks, dimensions, coordinate and variable ranges, IBLANK
//! counts), VTK legacy, `.vti`, raw samples with `--dims`, tap and grid tables (CSV/text,
//! Tecplot) and `.tek` streams (the stream summary). Keys are documented in `docs/formats.md`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use formats::describe::Info;
use formats::open::OpenOptions;

use crate::flags::plot3d::Plot3dArgs;
use crate::flags::raw::RawInputArgs;
use crate::output::{self, StreamSummary, print_notice};

/// Arguments of `tunnelvis info`.
#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    /// The file: PLOT3D (.xyz, .x, .q, .f, or any name: detected), .vtk, .vti, raw (with
    /// --dims), a table (.csv, .txt, .dat, .tec) or a .tek stream.
    pub input: PathBuf,
    /// One JSON object instead of `key: value` lines.
    #[arg(long)]
    pub json: bool,
    /// Raw samples: dimensions, type and byte order.
    #[command(flatten)]
    pub raw: RawInputArgs,
    /// PLOT3D flags (--q, --function, --block, layout overrides, --gamma).
    #[command(flatten)]
    pub plot3d: Plot3dArgs,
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
    let bytes = crate::output::inputs::read_file(path)?;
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

/// Gather the info lines of `args.input`: tables and `.tek` streams here, every volume format
/// by `formats::describe` (the format detected by the formats crate's one rule).
pub fn gather(args: &InfoArgs) -> anyhow::Result<Info> {
    let path = args.input.as_path();
    let mut info = Info::default();
    info.text("file", path.display().to_string());
    match output::extension(path).as_str() {
        "tek" => tek_lines(&mut info, path)?,
        "csv" | "txt" | "dat" | "tec" | "plt" | "tsv" => table_lines(&mut info, path)?,
        _ => {
            let options = OpenOptions {
                dims: args.raw.dims,
                sample: args.raw.sample.sample_type(),
                endian: args.raw.endian.endian(),
                plot3d: args.plot3d.options(),
                ..OpenOptions::default()
            };
            formats::describe::describe(&mut info, path, &options, &mut print_notice)?;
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
