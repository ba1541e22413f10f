//! The raw-input flags of `volume`, `animate`, `convert` and `info`: `--dims`, `--type`,
//! `--endian` (the report's headerless samples, i fastest).

use clap::ValueEnum;
use formats::Dims;
use formats::raw::{Endian, SampleType};

/// `--dims`, `--type`, `--endian`.
#[derive(clap::Args, Debug, Clone)]
pub struct RawInputArgs {
    /// Raw dimensions NX,NY,NZ (i fastest, then j, then k), each 1 … 2³² − 2; the file must hold
    /// exactly NX·NY·NZ samples.
    #[arg(long, value_name = "NX,NY,NZ", value_parser = parse_dims)]
    pub dims: Option<Dims>,
    /// Raw sample type.
    #[arg(long = "type", value_enum, default_value = "f32")]
    pub sample: SampleArg,
    /// Raw byte order.
    #[arg(long, value_enum, default_value = "little")]
    pub endian: EndianArg,
}

/// A sample type.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SampleArg {
    /// 32-bit float.
    F32,
    /// Unsigned byte.
    U8,
    /// Unsigned 16-bit.
    U16,
}

impl SampleArg {
    /// The formats crate's sample type.
    pub fn sample_type(self) -> SampleType {
        match self {
            Self::F32 => SampleType::F32,
            Self::U8 => SampleType::U8,
            Self::U16 => SampleType::U16,
        }
    }
}

/// A byte order (`--endian`, `--plot3d-endian`).
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum EndianArg {
    /// Least significant byte first.
    Little,
    /// Most significant byte first.
    Big,
}

impl EndianArg {
    /// The formats crate's byte order.
    pub fn endian(self) -> Endian {
        match self {
            Self::Little => Endian::Little,
            Self::Big => Endian::Big,
        }
    }
}

/// `NX,NY,NZ` (also `NXxNYxNZ`, `NX×NY×NZ`): three positive integers that make valid
/// dimensions.
pub fn parse_dims(s: &str) -> Result<Dims, String> {
    let v: Vec<usize> = s
        .split([',', 'x', '×'])
        .map(|t| t.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{s:?}: expected NX,NY,NZ (positive integers)"))?;
    if v.len() != 3 {
        return Err(format!("{s:?}: expected three numbers NX,NY,NZ"));
    }
    Dims::new(v[0], v[1], v[2]).map_err(|e| e.to_string())
}
