//! `tunnelvis convert IN -o OUT.vti|OUT.vtk|OUT.raw`: write what we read, so ParaView, VisIt and
//! 3D Slicer open our lattices (`formats::vti_writer`).
//!
//! Inputs: raw samples (`--dims`, `--type`, `--endian`), VTK legacy `.vtk`, VTK XML `.vti`, a
//! PLOT3D grid with `--q` or `--function` (one block or all, resampled with `--resample`), and a
//! pressure grid CSV from `grid`/`refine` (`x,y,z`, written as 2-D image data). The array name,
//! origin and spacing are kept. A raw output gets a detached NRRD header (`OUT.nhdr`) beside it.
//! A grid that is not a uniform lattice (curvilinear PLOT3D, non-uniform rectilinear VTK,
//! non-uniform CSV axes) is resampled onto the default lattice (about its node count, one spacing
//! on every axis; `--resample NX,NY,NZ` chooses): image data has one spacing per axis.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, bail};
use formats::detect::Format;
use formats::lattice::{LatticeValues, NodeValues, to_lattice};
use formats::open::OpenOptions;
use formats::vti_writer::{self, ImageArray};
use interp::ColumnSpec;

use crate::flags::plot3d::Plot3dArgs;
use crate::flags::raw::RawInputArgs;
use crate::output::group::{FileGroup, Folders};
use crate::output::{self, Destination, print_notice};

/// Arguments of `tunnelvis convert`.
#[derive(clap::Args, Debug)]
pub struct ConvertArgs {
    /// Input: raw (with --dims), `.vtk`, `.vti`, a PLOT3D grid (`.xyz`, `.x`, … with --q or
    /// --function), or a grid CSV (`.csv`, `x,y,z` from `grid`/`refine`).
    pub input: PathBuf,
    /// Output: `.vti` (VTK XML ImageData), `.vtk` (legacy STRUCTURED_POINTS) or `.raw`
    /// (float32 little-endian, with a detached NRRD header `.nhdr` beside it).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Array to convert: a VTK array name, a Q variable (default density), a function index,
    /// or the value column of a grid CSV (default z).
    #[arg(long)]
    pub array: Option<String>,
    /// Raw samples: dimensions, type and byte order.
    #[command(flatten)]
    pub raw: RawInputArgs,
    /// PLOT3D and resampling flags.
    #[command(flatten)]
    pub plot3d: Plot3dArgs,
}

/// Outputs `convert` writes.
pub const CONVERT_OUTPUTS: [&str; 3] = ["vti", "vtk", "raw"];

/// The formats crate's open options for these flags.
fn open_options(args: &ConvertArgs) -> OpenOptions {
    OpenOptions {
        dims: args.raw.dims,
        sample: args.raw.sample.sample_type(),
        endian: args.raw.endian.endian(),
        array: args.array.clone(),
        plot3d: args.plot3d.options(),
        resample: args.plot3d.resample_options(),
        ..OpenOptions::default()
    }
}

/// Load any supported input as one named array on a regular lattice: a grid CSV (`x,y,z` as
/// `grid`/`refine` write) through `interp`, every volume format through
/// `formats::open::open_lattice`.
pub fn load_lattice(args: &ConvertArgs) -> anyhow::Result<LatticeValues> {
    let input = &args.input;
    let options = open_options(args);
    if !options.plot3d.paired() && matches!(output::extension(input).as_str(), "csv" | "txt") {
        let spec = ColumnSpec {
            z: args.array.clone().unwrap_or_else(|| "z".into()),
            ..ColumnSpec::default()
        };
        let grid = interp::csv::read_grid_csv(input, &spec)?;
        let nodes = NodeValues::from_axes(
            [grid.x(), grid.y(), &[0.0]],
            grid.values().to_vec(),
            spec.z.clone(),
        );
        return Ok(to_lattice(
            input,
            &nodes,
            &options.resample,
            "the grid",
            &mut print_notice,
        )?);
    }
    if options.format_of(input) == Format::Raw && options.dims.is_none() {
        bail!(
            "{}: not a .vtk, .vti, PLOT3D or .csv input; a raw volume needs --dims NX,NY,NZ",
            input.display()
        );
    }
    Ok(formats::open::open_lattice(
        input,
        &options,
        &mut print_notice,
    )?)
}

/// Run `tunnelvis convert`.
pub fn run(args: ConvertArgs) -> anyhow::Result<()> {
    let ext = output::check_output(&args.output, &CONVERT_OUTPUTS, None)?;
    let header = args.output.with_extension("nhdr");
    let mut outputs = vec![args.output.as_path()];
    if ext == "raw" {
        outputs.push(&header);
        FileGroup::check_targets(&[args.output.clone(), header.clone()], Folders::MustExist)?;
    }
    let inputs: Vec<&std::path::Path> = [
        Some(&args.input),
        args.plot3d.q.as_ref(),
        args.plot3d.function.as_ref(),
    ]
    .into_iter()
    .flatten()
    .map(|p| p.as_path())
    .collect();
    output::inputs::check_not_inputs(&outputs, &inputs)?;
    let lv = load_lattice(&args)?;
    let array = ImageArray {
        name: &lv.name,
        dims: lv.lattice.dims,
        origin: lv.lattice.origin,
        spacing: lv.lattice.spacing,
        values: &lv.values,
    };
    let dest = Destination::from_arg(&args.output);
    match ext.as_str() {
        "vti" => output::write_with(&dest, |w| Ok(vti_writer::write_vti(&array, w)?))?,
        "vtk" => output::write_with(&dest, |w| Ok(vti_writer::write_vtk_legacy(&array, w)?))?,
        _ => {
            // the samples and their header are one output: both complete, or neither replaced
            let data_file = args
                .output
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut group = FileGroup::new();
            let raw = group.add(&args.output)?;
            vti_writer::write_raw(&array, raw)
                .with_context(|| format!("cannot write {}", args.output.display()))?;
            let text = vti_writer::nhdr_text(&array, &data_file);
            group
                .add(&header)?
                .write_all(text.as_bytes())
                .with_context(|| format!("cannot write {}", header.display()))?;
            group.commit()?;
            eprintln!("wrote {} (NRRD header)", header.display());
        }
    }
    let d = lv.lattice.dims;
    eprintln!(
        "wrote {}: {} {}×{}×{}, origin {:?}, spacing {:?}",
        args.output.display(),
        lv.name,
        d.nx,
        d.ny,
        d.nz,
        lv.lattice.origin,
        lv.lattice.spacing
    );
    Ok(())
}
