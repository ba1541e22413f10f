//! `tunnelvis convert IN -o OUT.vti|OUT.vtk|OUT.raw`: write what we read, so ParaView, VisIt and
//! 3D Slicer open our lattices (`volume::vti_writer`).
//!
//! Inputs: raw samples (`--dims`, `--type`, `--endian`), VTK legacy `.vtk`, VTK XML `.vti`, a
//! PLOT3D grid with `--q` or `--function` (one block or all, resampled with `--resample`), and a
//! pressure grid CSV from `grid`/`refine` (`x,y,z`, written as 2-D image data). The array name,
//! origin and spacing are kept. A raw output gets a detached NRRD header (`OUT.nhdr`) beside it.
//! A grid that is not a uniform lattice (curvilinear PLOT3D, non-uniform rectilinear VTK,
//! non-uniform CSV axes) needs `--resample NX,NY,NZ`: image data has one spacing per axis.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use interp::ColumnSpec;
use volume::plot3d::{GridBlock, Layout, Plot3dFile};
use volume::raw::{Endian, RawFormat};
use volume::resample::Lattice;
use volume::vti_writer::{self, ImageArray};
use volume::{Dims, vti, vtk_legacy};

use crate::cmd::plot3d_input::{self, LatticeValues, NodeValues, Plot3dArgs};
use crate::cmd::volume::{EndianArg, SampleArg};
use crate::output::{self, Destination};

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
    /// Raw input dimensions NX,NY,NZ.
    #[arg(long, value_name = "NX,NY,NZ", value_parser = plot3d_input::parse_triple)]
    pub dims: Option<[usize; 3]>,
    /// Raw input sample type.
    #[arg(long = "type", value_enum, default_value = "f32")]
    pub sample: SampleArg,
    /// Raw input byte order.
    #[arg(long, value_enum, default_value = "little")]
    pub endian: EndianArg,
    /// PLOT3D and resampling flags.
    #[command(flatten)]
    pub plot3d: Plot3dArgs,
}

/// Outputs `convert` writes.
pub const CONVERT_OUTPUTS: [&str; 3] = ["vti", "vtk", "raw"];

fn nodes_from_axes(path: &Path, axes: [&[f64]; 3], values: Vec<f64>, name: String) -> NodeValues {
    let dims = [axes[0].len(), axes[1].len(), axes[2].len()];
    let n = dims[0] * dims[1] * dims[2];
    let (mut x, mut y, mut z) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for &zk in axes[2] {
        for &yj in axes[1] {
            for &xi in axes[0] {
                x.push(xi);
                y.push(yj);
                z.push(zk);
            }
        }
    }
    NodeValues {
        grid: Plot3dFile {
            path: path.to_path_buf(),
            layout: Layout::default(),
            surplus: 0,
            data_end: 0,
            blocks: vec![GridBlock {
                dims,
                x,
                y,
                z,
                iblank: None,
            }],
        },
        selected: vec![0],
        fields: vec![values],
        name,
    }
}

/// A lattice from node values: directly when the nodes are uniform, resampled with
/// --resample, else the documented error.
fn to_lattice(
    input: &Path,
    nodes: &NodeValues,
    args: &Plot3dArgs,
    what: &str,
) -> anyhow::Result<LatticeValues> {
    if args.resample.is_some() {
        return plot3d_input::resample_values(nodes, args);
    }
    plot3d_input::uniform_lattice(nodes).with_context(|| {
        format!(
            "{}: {what} is not a uniform lattice; image data (.vti, .vtk STRUCTURED_POINTS, .raw + .nhdr) has one spacing per axis: pass --resample NX,NY,NZ",
            input.display()
        )
    })
}

/// Load any supported input as one named array on a regular lattice.
pub fn load_lattice(args: &ConvertArgs) -> anyhow::Result<LatticeValues> {
    let input = &args.input;
    if args.plot3d.applies_to(input) {
        let nodes = plot3d_input::load_node_values(input, &args.plot3d, args.array.as_deref())?;
        return to_lattice(input, &nodes, &args.plot3d, "the curvilinear PLOT3D grid");
    }
    match output::extension(input).as_str() {
        "vtk" => {
            let keep: Vec<&str> = args.array.iter().map(String::as_str).collect();
            let grid = vtk_legacy::read_vtk_legacy(input, &keep)?;
            let name = match &args.array {
                Some(a) => a.clone(),
                None => grid
                    .available
                    .first()
                    .cloned()
                    .with_context(|| format!("{}: no point SCALARS", input.display()))?,
            };
            let values = grid.arrays.get(&name).with_context(|| {
                format!(
                    "{}: no point array {name:?}; the file has {:?}",
                    input.display(),
                    grid.available
                )
            })?;
            let values: Vec<f64> = values.iter().map(|&v| f64::from(v)).collect();
            let nodes = match &grid.curvilinear {
                Some([x, y, z]) => NodeValues {
                    grid: Plot3dFile {
                        path: input.to_path_buf(),
                        layout: Layout::default(),
                        surplus: 0,
                        data_end: 0,
                        blocks: vec![GridBlock {
                            dims: [grid.dims.nx, grid.dims.ny, grid.dims.nz],
                            x: x.clone(),
                            y: y.clone(),
                            z: z.clone(),
                            iblank: None,
                        }],
                    },
                    selected: vec![0],
                    fields: vec![values],
                    name,
                },
                None => nodes_from_axes(
                    input,
                    [&grid.axes[0], &grid.axes[1], &grid.axes[2]],
                    values,
                    name,
                ),
            };
            let mut lv = to_lattice(input, &nodes, &args.plot3d, "the grid")?;
            if args.plot3d.resample.is_none() && grid.curvilinear.is_none() {
                // exact samples, not f32 → f64 → f32 (which is exact anyway) of a uniform grid
                lv.values = grid.arrays[&lv.name].clone();
            }
            Ok(lv)
        }
        "vti" => {
            let img = vti::read_vti(
                input,
                &vti::ArraySelection {
                    name: args.array.clone(),
                    clamp_negative: false,
                },
            )?;
            let name = match &args.array {
                Some(a) => a.clone(),
                None => img
                    .arrays
                    .first()
                    .cloned()
                    .unwrap_or_else(|| "values".into()),
            };
            let dims = img.volume.dims();
            Ok(LatticeValues {
                name,
                lattice: Lattice {
                    dims,
                    origin: img.origin,
                    spacing: img.spacing,
                },
                values: img.volume.data().to_vec(),
            })
        }
        "csv" | "txt" => {
            let spec = ColumnSpec {
                z: args.array.clone().unwrap_or_else(|| "z".into()),
                ..ColumnSpec::default()
            };
            let grid = interp::csv::read_grid_csv(input, &spec)?;
            let nodes = nodes_from_axes(
                input,
                [grid.x(), grid.y(), &[0.0]],
                grid.values().to_vec(),
                spec.z.clone(),
            );
            to_lattice(input, &nodes, &args.plot3d, "the grid")
        }
        _ => {
            let [nx, ny, nz] = args.dims.with_context(|| {
                format!(
                    "{}: not a .vtk, .vti, PLOT3D or .csv input; a raw volume needs --dims NX,NY,NZ",
                    input.display()
                )
            })?;
            let dims = Dims::new(nx, ny, nz)?;
            let format = RawFormat {
                sample: crate::cmd::volume::sample_type(args.sample),
                endian: match args.endian {
                    EndianArg::Little => Endian::Little,
                    EndianArg::Big => Endian::Big,
                },
                obstacle_sentinel: None,
                clamp_negative: false,
            };
            let vol = volume::raw::read_volume(input, dims, format)?;
            let name = input
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "values".into());
            Ok(LatticeValues {
                name,
                lattice: Lattice {
                    dims,
                    origin: [0.0; 3],
                    spacing: [1.0; 3],
                },
                values: vol.data().to_vec(),
            })
        }
    }
}

/// Run `tunnelvis convert`.
pub fn run(args: ConvertArgs) -> anyhow::Result<()> {
    let ext = output::check_output(&args.output, &CONVERT_OUTPUTS, None)?;
    if args.output == args.input {
        bail!(
            "{}: the output would overwrite the input",
            args.output.display()
        );
    }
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
            let header = args.output.with_extension("nhdr");
            let data_file = args
                .output
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            output::write_with(&dest, |w| Ok(vti_writer::write_raw(&array, w)?))?;
            let text = vti_writer::nhdr_text(&array, &data_file);
            output::write_with(&Destination::File(header.clone()), |w| {
                use std::io::Write;
                Ok(w.write_all(text.as_bytes())?)
            })?;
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
