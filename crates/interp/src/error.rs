//! The crate's one error type: every failure names what was expected and, for files, where.

use std::path::PathBuf;

/// Everything that can go wrong in `interp`. File errors carry the file name and a 1-based
/// line and column (the column is the character position where the offending field starts).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be opened or read (the operating system's reason is the source, so
    /// that an error chain prints it once).
    #[error("cannot read {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A syntax or content error at a known position in a text file.
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        /// The file name as given (or `<input>` for in-memory text).
        file: String,
        /// 1-based line number.
        line: usize,
        /// 1-based character column where the problem starts.
        column: usize,
        /// What was found and what was expected.
        message: String,
    },
    /// A column named on the command line or in the API is not in the header.
    #[error("{file}: no column named {name:?}; the header has {available:?}")]
    MissingColumn {
        /// The file.
        file: String,
        /// The requested column.
        name: String,
        /// The columns that exist.
        available: Vec<String>,
    },
    /// Two samples share the same (x, y) position (and the duplicate policy is `Reject`).
    #[error("duplicate point (x = {x}, y = {y}) at {first} and {second}")]
    DuplicatePoint {
        /// x of the point.
        x: f64,
        /// y of the point.
        y: f64,
        /// Where the first copy came from (file:line or sample index).
        first: String,
        /// Where the second copy came from.
        second: String,
    },
    /// A coordinate or value that must be finite is NaN or infinite.
    #[error("{what} is not a finite number ({value}) at {location}")]
    NotFinite {
        /// Which quantity (x, y, z, a grid coordinate).
        what: &'static str,
        /// The value found.
        value: f64,
        /// Where: file:line:column or an index.
        location: String,
    },
    /// Too few distinct, non-collinear points to triangulate.
    #[error("need at least 3 non-collinear points to triangulate, got {0}")]
    TooFewPoints(String),
    /// Grid or spline abscissae are not strictly increasing.
    #[error(
        "{axis} coordinates must be strictly increasing: {axis}[{index}] = {value} follows {previous}"
    )]
    NotIncreasing {
        /// Name of the axis (`x`, `y`, or `spline x`).
        axis: &'static str,
        /// 0-based index of the offending coordinate.
        index: usize,
        /// Its value.
        value: f64,
        /// The value before it.
        previous: f64,
    },
    /// Grid file rows do not form a complete rectilinear lattice.
    #[error(
        "{file}:{line}: the nodes do not form a complete regular lattice: node (x = {x}, y = {y}) is missing ({nx} x values × {ny} y values expected, {rows} rows found); the node on line {line} shares its x or y with the fewest others"
    )]
    IncompleteLattice {
        /// The file.
        file: String,
        /// Line of the node whose x or y is shared by the fewest other nodes (the likely stray).
        line: usize,
        /// x of the first missing node.
        x: f64,
        /// y of the first missing node.
        y: f64,
        /// Distinct x values found.
        nx: usize,
        /// Distinct y values found.
        ny: usize,
        /// Rows read.
        rows: usize,
    },
    /// A grid file lists the same node twice.
    #[error("{file}:{line}: node (x = {x}, y = {y}) already given on line {first_line}")]
    DuplicateNode {
        /// The file.
        file: String,
        /// Line of the second occurrence.
        line: usize,
        /// Line of the first occurrence.
        first_line: usize,
        /// x of the node.
        x: f64,
        /// y of the node.
        y: f64,
    },
    /// Interpolated values overflowed to infinity or NaN (data values or coordinates too large).
    #[error(
        "{nodes} grid node(s) overflowed to a non-finite value, the first at (x = {x}, y = {y}): the data's values are too large for the interpolant (scale them to well below 1e150)"
    )]
    Overflow {
        /// How many nodes overflowed.
        nodes: usize,
        /// x of the first such node.
        x: f64,
        /// y of the first such node.
        y: f64,
    },
    /// A grid would have more nodes than [`crate::grid::MAX_NODES`].
    #[error("{what}: {nx} × {ny} nodes is more than the {max} a grid may have")]
    TooManyNodes {
        /// What asked for the grid (e.g. `refining 41 × 41 by 8 × 8`).
        what: String,
        /// Nodes along x (saturated at `usize::MAX`).
        nx: usize,
        /// Nodes along y.
        ny: usize,
        /// The limit.
        max: usize,
    },
    /// A parameter outside its documented range.
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
    /// Array lengths that must agree do not.
    #[error("length mismatch: {0}")]
    LengthMismatch(String),
}

/// Shorthand for `Result<T, interp::Error>`.
pub type Result<T> = std::result::Result<T, Error>;

/// The I/O error for an input path that is not a regular file (a FIFO would block the read
/// until something writes to it, a device such as `/dev/zero` never ends): refused before it
/// is opened.
pub fn not_regular() -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        "not a regular file (a FIFO, socket or device): inputs are read from regular files only",
    )
}
