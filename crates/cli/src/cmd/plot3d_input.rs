//! PLOT3D inputs of `volume`, `convert` and `info`: the flags (`--q`, `--function`, `--block`,
//! `--resample`, `--outside`, `--gamma` and the `--plot3d-*` layout overrides) and loading a
//! grid with its values onto a regular lattice.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::ValueEnum;
use volume::plot3d::{self, GridBlock, LayoutHints, Plot3dFile, Precision, Records, qvars};
use volume::raw::Endian;
use volume::resample::{self, CurvilinearBlock, Lattice, Outside};
use volume::{Dims, Volume};

/// PLOT3D flags shared by `volume`, `convert` and `info`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct Plot3dArgs {
    /// PLOT3D solution file (.q) whose variable (`--array`: density, momentum-x|y|z, energy,
    /// speed, pressure, mach; default density) gives the values on the grid.
    #[arg(long, value_name = "Q")]
    pub q: Option<PathBuf>,
    /// PLOT3D function file (.f); `--array N` or `function-N` picks the function (0-based,
    /// default 0).
    #[arg(long, value_name = "F")]
    pub function: Option<PathBuf>,
    /// PLOT3D block to use, 0-based as in VTK (default: all blocks, resampled together).
    #[arg(long, value_name = "N")]
    pub block: Option<usize>,
    /// Regular lattice NX,NY,NZ the curvilinear grid is resampled onto (default: about the
    /// grid's node count, equal spacing on every axis).
    #[arg(long, value_name = "NX,NY,NZ", value_parser = parse_triple)]
    pub resample: Option<[usize; 3]>,
    /// What lattice points outside the grid or in blanked cells (any node IBLANK = 0) become:
    /// `empty` (density 0) or `solid` (an obstacle).
    #[arg(long, value_enum, default_value = "empty")]
    pub outside: OutsideArg,
    /// Ratio of specific heats γ for pressure and mach.
    #[arg(long, default_value_t = qvars::DEFAULT_GAMMA)]
    pub gamma: f64,
    /// PLOT3D byte order (default: detected).
    #[arg(long, value_enum)]
    pub plot3d_endian: Option<EndianChoice>,
    /// PLOT3D real size (default: detected).
    #[arg(long, value_enum)]
    pub plot3d_precision: Option<PrecisionChoice>,
    /// PLOT3D record framing: `none` (plain binary) or `fortran` (default: detected).
    #[arg(long, value_enum)]
    pub plot3d_records: Option<RecordsChoice>,
    /// Whether the PLOT3D grid has IBLANK (default: detected).
    #[arg(long, value_enum)]
    pub plot3d_iblank: Option<YesNo>,
    /// PLOT3D dimension count, 2 or 3 (default: detected).
    #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub plot3d_dim: Option<u8>,
    /// PLOT3D files with a block count (`multi`) or without (`whole`) (default: detected).
    #[arg(long, value_enum)]
    pub plot3d_blocks: Option<BlocksChoice>,
}

/// `--outside`.
#[derive(Debug, Clone, Copy, ValueEnum, Default, PartialEq, Eq)]
pub enum OutsideArg {
    /// Density 0.
    #[default]
    Empty,
    /// An obstacle.
    Solid,
}

/// `--plot3d-endian`.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum EndianChoice {
    /// Least significant byte first.
    Little,
    /// Most significant byte first.
    Big,
}

/// `--plot3d-precision`.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum PrecisionChoice {
    /// 4-byte reals.
    Single,
    /// 8-byte reals.
    Double,
}

/// `--plot3d-records`.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum RecordsChoice {
    /// Plain binary.
    None,
    /// Fortran unformatted records.
    Fortran,
}

/// Yes or no.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum YesNo {
    /// Yes.
    Yes,
    /// No.
    No,
}

/// `--plot3d-blocks`.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum BlocksChoice {
    /// No block count: one block.
    Whole,
    /// A block count first.
    Multi,
}

/// Parse `NX,NY,NZ`.
pub fn parse_triple(s: &str) -> Result<[usize; 3], String> {
    let v: Vec<usize> = s
        .split([',', 'x', '×'])
        .map(|t| t.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{s:?}: expected NX,NY,NZ (positive integers)"))?;
    match v.as_slice() {
        &[a, b, c] if a > 0 && b > 0 && c > 0 => Ok([a, b, c]),
        _ => Err(format!("{s:?}: expected three positive numbers NX,NY,NZ")),
    }
}

impl Plot3dArgs {
    /// The layout hints these flags give.
    pub fn hints(&self) -> LayoutHints {
        LayoutHints {
            endian: self.plot3d_endian.map(|e| match e {
                EndianChoice::Little => Endian::Little,
                EndianChoice::Big => Endian::Big,
            }),
            precision: self.plot3d_precision.map(|p| match p {
                PrecisionChoice::Single => Precision::Single,
                PrecisionChoice::Double => Precision::Double,
            }),
            records: self.plot3d_records.map(|r| match r {
                RecordsChoice::None => Records::None,
                RecordsChoice::Fortran => Records::Fortran,
            }),
            iblank: self.plot3d_iblank.map(|y| y == YesNo::Yes),
            dim: self.plot3d_dim,
            multi_block: self.plot3d_blocks.map(|b| b == BlocksChoice::Multi),
        }
    }

    /// The `--outside` choice.
    fn outside(&self) -> Outside {
        match self.outside {
            OutsideArg::Empty => Outside::Empty,
            OutsideArg::Solid => Outside::Solid,
        }
    }

    /// True when the input is to be read as PLOT3D.
    pub fn applies_to(&self, input: &Path) -> bool {
        self.q.is_some()
            || self.function.is_some()
            || plot3d::kind_from_extension(input) == Some(plot3d::Kind::Grid)
    }
}

/// Print a surplus warning, if any.
pub fn warn_surplus<B>(file: &Plot3dFile<B>) {
    if let Some(w) = file.surplus_warning() {
        eprintln!("tunnelvis: warning: {w}");
    }
}

/// A grid's values on its nodes, per selected block, with the array's name.
pub struct NodeValues {
    /// The grid file.
    pub grid: Plot3dFile<GridBlock>,
    /// Indices of the selected blocks.
    pub selected: Vec<usize>,
    /// One field per selected block.
    pub fields: Vec<Vec<f64>>,
    /// Array name (`density`, `function-0`, …).
    pub name: String,
}

/// Read the grid and the values `--q`/`--function` and `--array` select.
pub fn load_node_values(
    grid_path: &Path,
    args: &Plot3dArgs,
    array: Option<&str>,
) -> anyhow::Result<NodeValues> {
    let hints = args.hints();
    let grid = plot3d::read_grid(grid_path, &hints)?;
    warn_surplus(&grid);
    let selected: Vec<usize> = match args.block {
        Some(b) => {
            grid.block(b)?;
            vec![b]
        }
        None => (0..grid.blocks.len()).collect(),
    };
    let value_hints = LayoutHints {
        iblank: None,
        ..hints
    };
    let (fields, name) = match (&args.q, &args.function) {
        (Some(_), Some(_)) => bail!("give --q or --function, not both"),
        (Some(q), None) => {
            let sol = plot3d::read_solution(q, &value_hints)?;
            warn_surplus(&sol);
            let dims: Vec<[usize; 3]> = sol.blocks.iter().map(|b| b.dims).collect();
            plot3d::check_matches(&grid.blocks, &dims, grid_path, q)?;
            let name = array.unwrap_or("density").to_string();
            let mut fields = Vec::new();
            for &b in &selected {
                fields.push(
                    qvars::q_variable(&sol.blocks[b], &name, args.gamma)
                        .with_context(|| format!("{}: block {b}", q.display()))?,
                );
            }
            (fields, name)
        }
        (None, Some(f)) => {
            let fun = plot3d::read_function(f, &value_hints)?;
            warn_surplus(&fun);
            let dims: Vec<[usize; 3]> = fun.blocks.iter().map(|b| b.dims).collect();
            plot3d::check_matches(&grid.blocks, &dims, grid_path, f)?;
            let index: usize = match array {
                None => 0,
                Some(a) => a
                    .strip_prefix("function-")
                    .unwrap_or(a)
                    .parse()
                    .with_context(|| {
                        format!(
                            "--array {a:?}: a function file's arrays are N or function-N (0-based)"
                        )
                    })?,
            };
            let mut fields = Vec::new();
            for &b in &selected {
                let block = &fun.blocks[b];
                let values = block.functions.get(index).with_context(|| {
                    format!(
                        "{}: block {b} has {} function(s), numbered 0 to {}; no function {index}",
                        f.display(),
                        block.functions.len(),
                        block.functions.len().saturating_sub(1)
                    )
                })?;
                fields.push(values.clone());
            }
            (fields, format!("function-{index}"))
        }
        (None, None) => bail!(
            "{}: a PLOT3D grid holds coordinates only; give --q SOLUTION.q or --function FILE.f for the values",
            grid_path.display()
        ),
    };
    Ok(NodeValues {
        grid,
        selected,
        fields,
        name,
    })
}

impl NodeValues {
    /// The selected blocks as curvilinear blocks.
    pub fn blocks(&self) -> Vec<CurvilinearBlock<'_>> {
        self.selected
            .iter()
            .map(|&b| {
                let g = &self.grid.blocks[b];
                CurvilinearBlock {
                    dims: g.dims,
                    x: &g.x,
                    y: &g.y,
                    z: &g.z,
                    iblank: g.iblank.as_deref(),
                }
            })
            .collect()
    }
}

/// Values on a regular lattice, named.
pub struct LatticeValues {
    /// Array name.
    pub name: String,
    /// Where the points are.
    pub lattice: Lattice,
    /// One value per point, i fastest.
    pub values: Vec<f32>,
}

/// Resample the selected blocks onto `--resample` (or the default lattice), printing what
/// happened on stderr.
pub fn resample_values(nodes: &NodeValues, args: &Plot3dArgs) -> anyhow::Result<LatticeValues> {
    let blocks = nodes.blocks();
    let lattice = match args.resample {
        Some(n) => resample::lattice_with(&blocks, n)?,
        None => resample::default_lattice(&blocks)?,
    };
    let pairs: Vec<(CurvilinearBlock<'_>, &[f64])> = blocks
        .iter()
        .zip(&nodes.fields)
        .map(|(b, f)| (*b, f.as_slice()))
        .collect();
    let start = std::time::Instant::now();
    let r = resample::resample_blocks(&pairs, &lattice, args.outside())?;
    let d = lattice.dims;
    eprintln!(
        "resampled {} block(s) onto {}×{}×{}: {} points inside, {} blanked, {} outside ({:.3} s)",
        blocks.len(),
        d.nx,
        d.ny,
        d.nz,
        r.inside,
        r.blanked,
        r.outside,
        start.elapsed().as_secs_f64()
    );
    Ok(LatticeValues {
        name: nodes.name.clone(),
        lattice,
        values: r.values,
    })
}

/// If the selected blocks are one uniform axis-aligned lattice (x depends on i only, etc.,
/// with equal steps), that lattice: its node values need no resampling.
pub fn uniform_lattice(nodes: &NodeValues) -> Option<LatticeValues> {
    if nodes.selected.len() != 1 {
        return None;
    }
    let g = &nodes.grid.blocks[nodes.selected[0]];
    let [ni, nj, nk] = g.dims;
    let coords = [&g.x, &g.y, &g.z];
    let (lo, hi) = resample::bounds_of(&nodes.blocks());
    let extent = (0..3)
        .map(|a| hi[a] - lo[a])
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let steps = [ni, nj, nk];
    let mut spacing = [1.0; 3];
    for a in 0..3 {
        if steps[a] > 1 {
            spacing[a] = (hi[a] - lo[a]) / (steps[a] - 1) as f64;
        }
    }
    for k in 0..nk {
        for j in 0..nj {
            for i in 0..ni {
                let m = i + ni * (j + nj * k);
                let idx = [i, j, k];
                for a in 0..3 {
                    let want = lo[a] + idx[a] as f64 * if steps[a] > 1 { spacing[a] } else { 0.0 };
                    if (coords[a][m] - want).abs() > UNIFORM_TOLERANCE * extent {
                        return None;
                    }
                }
            }
        }
    }
    let dims = Dims::new(ni, nj, nk).ok()?;
    Some(LatticeValues {
        name: nodes.name.clone(),
        lattice: Lattice {
            dims,
            origin: lo,
            spacing,
        },
        values: nodes.fields[0].iter().map(|&v| v as f32).collect(),
    })
}

/// Relative tolerance for "these nodes are a uniform lattice": single-precision coordinates
/// carry ~6e-8 relative error; 1e-6 of the extent accepts them and nothing visibly curved.
pub const UNIFORM_TOLERANCE: f64 = 1e-6;

/// Load a PLOT3D grid with its values as a density volume for rendering (resampled; densities
/// checked, negatives read as 0 with `clamp_negative`).
pub fn load_volume(
    grid_path: &Path,
    args: &Plot3dArgs,
    array: Option<&str>,
    clamp_negative: bool,
) -> anyhow::Result<Volume> {
    let nodes = load_node_values(grid_path, args, array)?;
    let mut lv = resample_values(&nodes, args)?;
    if clamp_negative {
        volume::source::clamp_negative(&mut lv.values);
    }
    Volume::new(lv.lattice.dims, lv.values).with_context(|| {
        format!(
            "{}: {} resampled onto the lattice (pass --clamp-negative, or pick a non-negative --array such as density, speed, pressure or mach)",
            grid_path.display(),
            lv.name
        )
    })
}
