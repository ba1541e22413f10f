//! Named arrays on grid nodes and on regular lattices: the common ground of PLOT3D blocks,
//! curvilinear and rectilinear VTK grids and pressure-grid tables on their way to image data
//! (`.vti`, `.vtk` STRUCTURED_POINTS, raw + NRRD) or to the renderer.
//!
//! * [`NodeValues`]: one array on the nodes of one or more structured blocks (coordinates per
//!   node, i fastest), e.g. a PLOT3D grid with a Q variable ([`crate::plot3d::paired`]).
//! * [`LatticeValues`]: one array on a regular lattice (origin + index ∘ spacing).
//! * From nodes to a lattice: [`uniform_lattice`] when the nodes already are one (no
//!   resampling, the values exactly), else [`resample_values`] (Newton inversion of trilinear
//!   cells, [`crate::resample`]); [`to_lattice`] chooses as the converters do.

use std::path::Path;

use crate::error::FormatError;
use crate::notice::{Notice, ResampleReport};
use crate::plot3d::GridBlock;
use crate::resample::{self, CurvilinearBlock, Lattice, Outside};
use crate::source::Dims;

/// Where the lattice of a resampling comes from and what points outside the grid become.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ResampleOptions {
    /// Points along i, j, k (`--resample NX,NY,NZ`); `None` = about the grid's node count,
    /// equal spacing on every axis ([`resample::default_lattice`]).
    pub lattice: Option<[usize; 3]>,
    /// What lattice points outside the grid or in blanked cells become (`--outside`).
    pub outside: Outside,
}

/// One named array on the nodes of structured blocks.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeValues {
    /// The blocks (coordinates per node, IBLANK if any), in the order they are used.
    pub blocks: Vec<GridBlock>,
    /// One field per block, one value per node (i fastest).
    pub fields: Vec<Vec<f64>>,
    /// The array's name (`density`, `function-0`, a VTK array, a table column …).
    pub name: String,
}

impl NodeValues {
    /// The nodes of a rectilinear grid (one coordinate list per axis) with their values.
    pub fn from_axes(axes: [&[f64]; 3], values: Vec<f64>, name: String) -> Self {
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
        Self {
            blocks: vec![GridBlock {
                dims,
                x,
                y,
                z,
                iblank: None,
            }],
            fields: vec![values],
            name,
        }
    }

    /// The blocks as the resampler takes them.
    pub fn curvilinear_blocks(&self) -> Vec<CurvilinearBlock<'_>> {
        self.blocks
            .iter()
            .map(|g| CurvilinearBlock {
                dims: g.dims,
                x: &g.x,
                y: &g.y,
                z: &g.z,
                iblank: g.iblank.as_deref(),
            })
            .collect()
    }
}

/// One named array on a regular lattice.
#[derive(Debug, Clone, PartialEq)]
pub struct LatticeValues {
    /// The array's name.
    pub name: String,
    /// Where the points are.
    pub lattice: Lattice,
    /// One value per point, i fastest.
    pub values: Vec<f32>,
}

/// Resample the blocks onto `options`' lattice; the [`Notice::Resampled`] report goes to
/// `notice`.
pub fn resample_values(
    nodes: &NodeValues,
    options: &ResampleOptions,
    notice: &mut dyn FnMut(Notice),
) -> Result<LatticeValues, FormatError> {
    let blocks = nodes.curvilinear_blocks();
    let lattice = match options.lattice {
        Some(n) => resample::lattice_with(&blocks, n)?,
        None => resample::default_lattice(&blocks)?,
    };
    let pairs: Vec<(CurvilinearBlock<'_>, &[f64])> = blocks
        .iter()
        .zip(&nodes.fields)
        .map(|(b, f)| (*b, f.as_slice()))
        .collect();
    let start = std::time::Instant::now();
    let r = resample::resample_blocks(&pairs, &lattice, options.outside)?;
    notice(Notice::Resampled(ResampleReport {
        blocks: blocks.len(),
        dims: lattice.dims,
        inside: r.inside,
        blanked: r.blanked,
        outside: r.outside,
        seconds: start.elapsed().as_secs_f64(),
    }));
    Ok(LatticeValues {
        name: nodes.name.clone(),
        lattice,
        values: r.values,
    })
}

/// If the nodes are one uniform axis-aligned lattice (x depends on i only, etc., with equal
/// steps, within [`UNIFORM_TOLERANCE`] of the extent), that lattice with the node values: they
/// need no resampling.
pub fn uniform_lattice(nodes: &NodeValues) -> Option<LatticeValues> {
    let [g] = nodes.blocks.as_slice() else {
        return None;
    };
    let [ni, nj, nk] = g.dims;
    let coords = [&g.x, &g.y, &g.z];
    let (lo, hi) = resample::bounds_of(&nodes.curvilinear_blocks());
    let extent = (0..3)
        .map(|a| hi[a] - lo[a])
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let steps = [ni, nj, nk];
    let mut spacing = [1.0; 3];
    for a in 0..3 {
        if steps[a] > 1 {
            spacing[a] = (hi[a] - lo[a]) / (steps[a] - 1) as f64;
            // several nodes at one coordinate (spacing 0) or an overflowing extent (±∞, NaN)
            // is no lattice a .vti can describe: resampling decides what it is
            if !(spacing[a].is_finite() && spacing[a] >= f64::MIN_POSITIVE) {
                return None;
            }
        }
    }
    if !(lo.iter().all(|v| v.is_finite()) && extent.is_finite()) {
        return None;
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

/// A lattice from node values as the converters make it: resampled when `options` give a
/// lattice, else the nodes themselves when they are uniform, else resampled onto the default
/// lattice (about the grid's node count, one spacing on every axis; issue 24 — before, this
/// was an error asking for `--resample`). `what` names the grid in errors.
pub fn to_lattice(
    input: &Path,
    nodes: &NodeValues,
    options: &ResampleOptions,
    what: &str,
    notice: &mut dyn FnMut(Notice),
) -> Result<LatticeValues, FormatError> {
    if options.lattice.is_some() {
        return resample_values(nodes, options, notice).map_err(|e| e.in_file(input));
    }
    match uniform_lattice(nodes) {
        Some(lattice) => Ok(lattice),
        None => resample_values(nodes, options, notice).map_err(|e| FormatError::Input {
            path: input.to_path_buf(),
            message: format!(
                "{what} is not a uniform lattice and resampling it onto the default lattice failed ({e}); pass --resample NX,NY,NZ"
            ),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_axes_are_their_own_lattice_and_bent_ones_are_not() {
        let nodes = NodeValues::from_axes(
            [&[0.0, 0.5, 1.0], &[10.0, 12.0], &[0.0]],
            vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            "z".into(),
        );
        let lattice = uniform_lattice(&nodes).unwrap();
        assert_eq!(lattice.lattice.dims.tuple(), (3, 2, 1));
        assert_eq!(lattice.lattice.origin, [0.0, 10.0, 0.0]);
        assert_eq!(lattice.lattice.spacing, [0.5, 2.0, 1.0]);
        assert_eq!(lattice.values, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let bent = NodeValues::from_axes(
            [&[0.0, 0.1, 1.0], &[0.0, 1.0], &[0.0]],
            vec![0.0; 6],
            "z".into(),
        );
        assert!(uniform_lattice(&bent).is_none());
        // a bent grid is resampled onto the default lattice (issue 24), with a notice
        let mut notices = 0;
        let resampled = to_lattice(
            Path::new("b.csv"),
            &bent,
            &ResampleOptions::default(),
            "the grid",
            &mut |n| notices += usize::from(matches!(n, Notice::Resampled(_))),
        )
        .unwrap();
        assert_eq!(notices, 1);
        assert!(
            resampled.lattice.dims.nx >= 2
                && resampled.values.len() == resampled.lattice.dims.len()
        );
    }

    #[test]
    fn a_flat_or_overflowing_axis_is_no_uniform_lattice() {
        // three nodes at x = 0 (spacing 0) and an axis spanning ±1e308 (spacing ∞) used to be
        // written as Spacing="0 …" / "inf …"
        for axis in [[0.0, 0.0, 0.0], [-1e308, 0.0, 1e308]] {
            let nodes =
                NodeValues::from_axes([&axis, &[0.0, 1.0], &[0.0]], vec![1.0; 6], "z".into());
            assert!(uniform_lattice(&nodes).is_none(), "{axis:?}");
        }
    }
}
