//! The crate's error type: every variant names the file (or `<memory>`), the position and what
//! was expected.

use std::path::PathBuf;

/// Why a density is not acceptable (Ch. 3.1: D ≥ 0; +∞ marks an obstacle, Ch. 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BadDensity {
    /// Not a number.
    NaN,
    /// Below zero (including −∞).
    Negative,
}

impl std::fmt::Display for BadDensity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            BadDensity::NaN => "NaN",
            BadDensity::Negative => "negative",
        })
    }
}

/// Errors of the volume readers, writers and adapters.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The operating system refused a read. The OS error is part of the message, not a
    /// `source` in the chain (so `{:#}` does not print it twice).
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        error: std::io::Error,
    },
    /// A dimension is zero or the product overflows.
    #[error("invalid dimensions {nx}×{ny}×{nz}: {reason}")]
    BadDims {
        /// Samples along i.
        nx: usize,
        /// Samples along j.
        ny: usize,
        /// Samples along k.
        nz: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A file that could not be read at all (the OS error follows in the error chain).
    #[error("cannot read {path}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The file's length does not match the stated dimensions and sample type.
    #[error(
        "{path}: {}, but {nx}×{ny}×{nz} samples of {sample} need exactly {expected} bytes \
         (wrong --dims or --type?)",
        file_size(*.actual)
    )]
    SizeMismatch {
        /// The file.
        path: PathBuf,
        /// Bytes the dimensions require.
        expected: u64,
        /// Bytes in the file.
        actual: u64,
        /// Samples along i.
        nx: usize,
        /// Samples along j.
        ny: usize,
        /// Samples along k.
        nz: usize,
        /// Sample type name.
        sample: &'static str,
    },
    /// The file ended inside plane `k`.
    #[error("{path}: truncated: plane k={k} at byte offset {offset} needs {needed} more bytes")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// The plane being read.
        k: usize,
        /// Byte offset where the plane starts.
        offset: u64,
        /// Bytes missing.
        needed: u64,
    },
    /// A density is NaN or negative.
    #[error("{path}: density {value} at voxel (i={i}, j={j}, k={k}){}, is {kind}; densities must be ≥ 0 (+∞ marks an obstacle){}",
        offset.map(|o| format!(", byte offset {o}")).unwrap_or_default(),
        if *kind == BadDensity::Negative { " (pass --clamp-negative to read negatives as 0)" } else { "" })]
    BadDensity {
        /// The file.
        path: PathBuf,
        /// Voxel index along i.
        i: usize,
        /// Voxel index along j.
        j: usize,
        /// Voxel index along k.
        k: usize,
        /// Byte offset of the sample in its file (None when decoded from a container format).
        offset: Option<u64>,
        /// The value read.
        value: f32,
        /// What is wrong with it.
        kind: BadDensity,
    },
    /// Two volumes that must match (density and obstacle mask) do not.
    #[error("{what}: dimensions {a:?} and {b:?} differ")]
    DimsDiffer {
        /// Which pair.
        what: String,
        /// First volume's dimensions.
        a: (usize, usize, usize),
        /// Second volume's dimensions.
        b: (usize, usize, usize),
    },
    /// A malformed file (VTK legacy or XML).
    #[error("{path}: {location}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// "line L" or "byte offset B".
        location: String,
        /// What was found and what was expected.
        message: String,
    },
    /// An option that cannot apply (a NaN sentinel, a pack factor of 0, an obstacle array for a
    /// raw file, …); `option` names the [`crate::open::OpenOptions`] field and its CLI flag.
    #[error("{option}: {message}")]
    InvalidOption {
        /// The option, as its command-line flag (`--sentinel`, `--pack`, …).
        option: &'static str,
        /// What is wrong and what is expected.
        message: String,
    },
    /// An input path that is a directory, not a file.
    #[error("{path}: is a directory, not a volume file")]
    IsDirectory {
        /// The path.
        path: PathBuf,
    },
    /// A PLOT3D file could not be read or does not fit its grid.
    #[error(transparent)]
    Plot3d(#[from] crate::plot3d::Plot3dError),
    /// A file that cannot be used as asked (a grid without values, a lattice that is not
    /// uniform where image data needs one spacing per axis, …).
    #[error("{path}: {message}")]
    Input {
        /// The file.
        path: PathBuf,
        /// What is wrong and what to give instead.
        message: String,
    },
    /// A PLOT3D variable that one block cannot give (the cause follows in the error chain).
    #[error("{path}: block {block}")]
    InBlock {
        /// The solution file.
        path: PathBuf,
        /// The block (0-based).
        block: usize,
        /// Why the variable is not available there.
        #[source]
        source: crate::plot3d::Plot3dError,
    },
    /// An `--array` that names no function of a function file (N or `function-N`, 0-based).
    #[error("--array {array:?}: a function file's arrays are N or function-N (0-based)")]
    FunctionIndex {
        /// The name given.
        array: String,
        /// Why it is not a number.
        #[source]
        source: std::num::ParseIntError,
    },
    /// Both a solution and a function file were given for one grid.
    #[error("give --q or --function, not both")]
    BothValueFiles,
    /// A curvilinear grid whose cells overlap so much (scrambled or folded nodes) that locating
    /// the lattice points would take more cell tests than the limit
    /// ([`crate::resample::WORK_LIMIT`]); the reader adds the file in the error chain.
    #[error(
        "the grid's cells overlap too much to resample (tangled or folded nodes): {tests} cell tests needed, the limit is {limit}"
    )]
    Tangled {
        /// Candidate cell tests the lattice would need.
        tests: u64,
        /// The limit for this lattice.
        limit: u64,
    },
    /// The values resampled from a curvilinear grid are not densities (negative or NaN).
    #[error(
        "{path}: {array} resampled onto the lattice (pass --clamp-negative, or pick a non-negative --array such as density, speed, pressure or mach)"
    )]
    ResampledDensity {
        /// The grid file.
        path: PathBuf,
        /// The array resampled.
        array: String,
        /// The density check that failed.
        #[source]
        source: Box<FormatError>,
    },
}

impl FormatError {
    /// Wrap an I/O error with its file.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            error: source,
        }
    }

    /// Name `path` in an error that does not name a file yet (a resampling's dimensions or
    /// tangled cells); other errors are returned as they are.
    pub fn in_file(self, path: &std::path::Path) -> Self {
        match self {
            Self::BadDims { .. } | Self::Tangled { .. } => Self::Input {
                path: path.to_path_buf(),
                message: self.to_string(),
            },
            other => other,
        }
    }

    /// A parse error at a line.
    pub fn at_line(path: impl Into<PathBuf>, line: usize, message: impl Into<String>) -> Self {
        Self::Parse {
            path: path.into(),
            location: format!("line {line}"),
            message: message.into(),
        }
    }

    /// A parse error at a byte offset.
    pub fn at_offset(path: impl Into<PathBuf>, offset: usize, message: impl Into<String>) -> Self {
        Self::Parse {
            path: path.into(),
            location: format!("byte offset {offset}"),
            message: message.into(),
        }
    }
}

/// A file's size as [`FormatError::SizeMismatch`] states it: `N bytes`, or that it is empty.
fn file_size(bytes: u64) -> String {
    if bytes == 0 {
        "the file is empty (0 bytes)".to_string()
    } else {
        format!("{bytes} bytes")
    }
}
