//! A PLOT3D grid with its values: the grid file paired with a solution (`.q`, a Q variable by
//! name) or a function file (`.f`, a function by index), the blocks selected, the values
//! checked against the grid, and — for rendering — resampled onto a lattice as densities.

use std::path::{Path, PathBuf};

use super::{LayoutHints, Plot3dFile, qvars};
use crate::error::FormatError;
use crate::lattice::{NodeValues, ResampleOptions, resample_values};
use crate::notice::Notice;
use crate::source::Volume;

/// The PLOT3D inputs besides the grid: its values, the block, γ and the layout flags (every
/// field names its `tunnelvis` flag).
#[derive(Debug, Clone, PartialEq)]
pub struct Plot3dOptions {
    /// Solution file whose Q variable gives the values (`--q`).
    pub q: Option<PathBuf>,
    /// Function file whose function gives the values (`--function`).
    pub function: Option<PathBuf>,
    /// The block to use, 0-based (`--block`); `None` = every block, resampled together.
    pub block: Option<usize>,
    /// Ratio of specific heats γ of `pressure` and `mach` (`--gamma`).
    pub gamma: f64,
    /// Known parts of the layout (`--plot3d-*`); `None` parts are detected.
    pub hints: LayoutHints,
}

impl Default for Plot3dOptions {
    fn default() -> Self {
        Self {
            q: None,
            function: None,
            block: None,
            gamma: qvars::DEFAULT_GAMMA,
            hints: LayoutHints::default(),
        }
    }
}

impl Plot3dOptions {
    /// Whether values are given, which makes the input a PLOT3D grid whatever its name.
    pub fn paired(&self) -> bool {
        self.q.is_some() || self.function.is_some()
    }

    /// The layout hints of solution and function files (IBLANK is a grid-only attribute).
    pub fn value_hints(&self) -> LayoutHints {
        LayoutHints {
            iblank: None,
            ..self.hints
        }
    }
}

fn surplus<B>(file: &Plot3dFile<B>, notice: &mut dyn FnMut(Notice)) {
    if let Some(w) = file.surplus_warning() {
        notice(Notice::Surplus(w));
    }
}

/// Read the grid `grid_path` and the values `options` and `array` select: a Q variable of the
/// solution (default `density`), or function N (`N` or `function-N`, default 0) of the function
/// file; every selected block, checked to match the grid. Surplus bytes are reported to
/// `notice`.
pub fn load_node_values(
    grid_path: &Path,
    options: &Plot3dOptions,
    array: Option<&str>,
    notice: &mut dyn FnMut(Notice),
) -> Result<NodeValues, FormatError> {
    let grid = super::read_grid(grid_path, &options.hints)?;
    surplus(&grid, notice);
    let selected: Vec<usize> = match options.block {
        Some(b) => {
            grid.block(b)?;
            vec![b]
        }
        None => (0..grid.blocks.len()).collect(),
    };
    let value_hints = options.value_hints();
    let (fields, name) = match (&options.q, &options.function) {
        (Some(_), Some(_)) => return Err(FormatError::BothValueFiles),
        (Some(q), None) => {
            let sol = super::read_solution(q, &value_hints)?;
            surplus(&sol, notice);
            let dims: Vec<[usize; 3]> = sol.blocks.iter().map(|b| b.dims).collect();
            super::check_matches(&grid.blocks, &dims, grid_path, q)?;
            let name = array.unwrap_or("density").to_string();
            let mut fields = Vec::new();
            for &b in &selected {
                fields.push(
                    qvars::q_variable(&sol.blocks[b], &name, options.gamma).map_err(|source| {
                        FormatError::InBlock {
                            path: q.clone(),
                            block: b,
                            source,
                        }
                    })?,
                );
            }
            (fields, name)
        }
        (None, Some(f)) => {
            let fun = super::read_function(f, &value_hints)?;
            surplus(&fun, notice);
            let dims: Vec<[usize; 3]> = fun.blocks.iter().map(|b| b.dims).collect();
            super::check_matches(&grid.blocks, &dims, grid_path, f)?;
            let index: usize = match array {
                None => 0,
                Some(a) => a
                    .strip_prefix("function-")
                    .unwrap_or(a)
                    .parse()
                    .map_err(|source| FormatError::FunctionIndex {
                        array: a.to_string(),
                        source,
                    })?,
            };
            let mut fields = Vec::new();
            for &b in &selected {
                let block = &fun.blocks[b];
                let values = block
                    .functions
                    .get(index)
                    .ok_or_else(|| FormatError::Input {
                        path: f.clone(),
                        message: format!(
                            "block {b} has {} function(s), numbered 0 to {}; no function {index}",
                            block.functions.len(),
                            block.functions.len().saturating_sub(1)
                        ),
                    })?;
                fields.push(values.clone());
            }
            (fields, format!("function-{index}"))
        }
        (None, None) => {
            return Err(FormatError::Input {
                path: grid_path.to_path_buf(),
                message: "a PLOT3D grid holds coordinates only; give --q SOLUTION.q or --function FILE.f for the values".into(),
            });
        }
    };
    let blocks = grid
        .blocks
        .into_iter()
        .enumerate()
        .filter(|(b, _)| selected.contains(b))
        .map(|(_, g)| g)
        .collect();
    Ok(NodeValues {
        blocks,
        fields,
        name,
    })
}

/// A PLOT3D grid with its values as a density volume for rendering: resampled onto the
/// lattice of `resample`, negatives read as 0 with `clamp_negative`, every value checked to be
/// a density (≥ 0 or +∞).
pub fn load_volume(
    grid_path: &Path,
    options: &Plot3dOptions,
    resample: &ResampleOptions,
    array: Option<&str>,
    clamp_negative: bool,
    notice: &mut dyn FnMut(Notice),
) -> Result<Volume, FormatError> {
    let nodes = load_node_values(grid_path, options, array, notice)?;
    let mut lv = resample_values(&nodes, resample, notice).map_err(|e| e.in_file(grid_path))?;
    if clamp_negative {
        crate::source::clamp_negative(&mut lv.values);
    }
    Volume::new(lv.lattice.dims, lv.values).map_err(|source| FormatError::ResampledDensity {
        path: grid_path.to_path_buf(),
        array: lv.name,
        source: Box::new(source),
    })
}
