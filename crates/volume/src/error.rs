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

/// Errors of the volume readers and renderer.
#[derive(Debug, thiserror::Error)]
pub enum VolumeError {
    /// The operating system refused a read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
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
    /// The file's length does not match the stated dimensions and sample type.
    #[error(
        "{path}: {actual} bytes, but {nx}×{ny}×{nz} samples of {sample} need exactly {expected} bytes \
         (wrong --dims or --type?)"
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
    /// The viewport PNG would be larger than [`crate::display::MAX_VIEWPORT_EDGE`] each way.
    #[error(
        "a {width}×{height} view at zoom {zoom} makes a PNG larger than {max}×{max} pixels (use a smaller --zoom or --pack)"
    )]
    ViewportTooLarge {
        /// Display units across.
        width: usize,
        /// Display units down.
        height: usize,
        /// Pixels per display unit.
        zoom: usize,
        /// The largest edge.
        max: usize,
    },
    /// PNG encoding or writing failed.
    #[error("PNG encoding failed: {0}")]
    Png(#[source] image::ImageError),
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
    /// Invalid rendering parameters.
    #[error(transparent)]
    Reading(#[from] crate::model::InvalidReading),
    /// The rendered view does not fit the screen at this zoom.
    #[error("a {width}×{height} view at zoom {zoom} needs {}×{} pixels; the screen is {screen_w}×{screen_h} (use a smaller --zoom or --pack)", width.saturating_mul(*zoom), height.saturating_mul(*zoom))]
    TooLarge {
        /// Display units across.
        width: usize,
        /// Display units down.
        height: usize,
        /// Pixels per display unit.
        zoom: usize,
        /// Screen width.
        screen_w: usize,
        /// Screen height.
        screen_h: usize,
    },
    /// A rotated view, light or phase function that cannot be used (Ch. 5.2).
    #[error("invalid view: {0}")]
    InvalidView(String),
}

impl VolumeError {
    /// Wrap an I/O error with its file.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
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
