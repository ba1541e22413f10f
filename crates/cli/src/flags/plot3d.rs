//! PLOT3D inputs of `volume`, `convert` and `info`: the flags (`--q`, `--function`, `--block`,
//! `--resample`, `--outside`, `--gamma` and the `--plot3d-*` layout overrides), turned into
//! the formats crate's [`Plot3dOptions`] and [`ResampleOptions`].

use std::path::PathBuf;

use clap::ValueEnum;
use formats::Dims;
use formats::lattice::ResampleOptions;
use formats::plot3d::paired::Plot3dOptions;
use formats::plot3d::{LayoutHints, Precision, Records, qvars};
use formats::resample::Outside;

use super::raw::{EndianArg, parse_dims};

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
    /// grid's node count, equal spacing on every axis; `volume` then upsamples it trilinearly
    /// until the picture is at least 400 pixels on its long side); a lattice
    /// input (raw, VTK, .vti, the synthetic plume) is resampled onto it trilinearly.
    #[arg(long, value_name = "NX,NY,NZ", value_parser = parse_dims)]
    pub resample: Option<Dims>,
    /// What lattice points outside the grid or in blanked cells (any node IBLANK = 0) become:
    /// `empty` (density 0) or `solid` (an obstacle).
    #[arg(long, value_enum, default_value = "empty")]
    pub outside: OutsideArg,
    /// Ratio of specific heats γ for pressure and mach.
    #[arg(long, default_value_t = qvars::DEFAULT_GAMMA)]
    pub gamma: f64,
    /// PLOT3D byte order (default: detected).
    #[arg(long, value_enum)]
    pub plot3d_endian: Option<EndianArg>,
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

impl Plot3dArgs {
    /// The layout hints these flags give.
    pub fn hints(&self) -> LayoutHints {
        LayoutHints {
            endian: self.plot3d_endian.map(EndianArg::endian),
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

    /// The PLOT3D options these flags give.
    pub fn options(&self) -> Plot3dOptions {
        Plot3dOptions {
            q: self.q.clone(),
            function: self.function.clone(),
            block: self.block,
            gamma: self.gamma,
            hints: self.hints(),
        }
    }

    /// The resampling these flags ask for.
    pub fn resample_options(&self) -> ResampleOptions {
        ResampleOptions {
            lattice: self.resample.map(|d| [d.nx, d.ny, d.nz]),
            outside: self.outside(),
        }
    }
}
