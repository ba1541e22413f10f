//! # PLOT3D grid (`.xyz`, `.x`), solution (`.q`) and function (`.f`) files
//!
//! PLOT3D (Walatka, Buning, Pierce & Elson, *PLOT3D User's Manual*, NASA TM-101067, 1990, §8)
//! stores curvilinear structured blocks as a few header integers followed by whole arrays, i
//! fastest, then j, then k:
//!
//! | file | header | per block |
//! |---|---|---|
//! | grid | \[nblocks\], (ni, nj\[, nk\]) per block | x, y\[, z\]\[, IBLANK (4-byte ints)\] |
//! | solution | \[nblocks\], (ni, nj\[, nk\]) per block | mach, α, Re, time; then ρ, ρu, ρv\[, ρw\], e₀ |
//! | function | \[nblocks\], (ni, nj\[, nk\], nvars) per block | nvars arrays |
//!
//! The same sequence is written either as plain binary ("C" or stream files) or as Fortran
//! unformatted records: the block count, the dimension list, and each block's arrays (and a
//! solution's four free-stream values) are one record each, framed by a 4-byte length before
//! and after. Integers are 4 bytes; reals 4 (single) or 8 (double); either byte order; 2-D
//! files have no k dimension and no z (read as z = 0); "whole" files have no block count.
//!
//! [`Layout`] names one combination; [`detect`] tries every combination allowed by
//! [`LayoutHints`] against the header words, the record markers and the file size, and picks
//! the one that fits exactly, or, when none does, the one that leaves the fewest surplus bytes
//! after its last array (reported in [`Plot3dFile::surplus`], which the CLI prints as a
//! warning). Among equal fits, a layout whose Fortran record markers all check out beats plain
//! binary ones (the markers are evidence beyond the size; sizes alone can coincide). Two
//! layouts that still tie are an error that names them and the flag that decides. Sizes are checked against the bytes present before anything is allocated, so no
//! header, however wrong, makes the reader allocate more than the file holds.

mod cursor;
pub mod paired;
pub mod qvars;
pub mod writer;

use cursor::Cursor;
pub use cursor::MARKER_BYTES;

use crate::samples::Endian;
use std::path::{Path, PathBuf};

/// Errors of the PLOT3D readers: each names the file and a byte offset or what was tried.
#[derive(Debug, thiserror::Error)]
pub enum Plot3dError {
    /// The operating system refused a read. The OS error is part of the message, not a
    /// `source` in the chain (so `{:#}` does not print it twice).
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        error: std::io::Error,
    },
    /// Something at a byte offset is not what the layout needs.
    #[error("{path}: byte offset {offset}: {message}")]
    At {
        /// The file.
        path: PathBuf,
        /// Where the offending item starts.
        offset: u64,
        /// What was found and what was expected.
        message: String,
    },
    /// No layout fits the file.
    #[error(
        "{path}: not a PLOT3D {kind} file in any layout tried ({tried} layouts: {tried_list}); the layouts that read furthest failed with: {closest}"
    )]
    NoLayout {
        /// The file.
        path: PathBuf,
        /// Grid, solution or function.
        kind: Kind,
        /// Number of layouts tried.
        tried: usize,
        /// What varied among them.
        tried_list: String,
        /// The errors of the layouts that got furthest.
        closest: String,
    },
    /// Several layouts fit equally well.
    #[error("{path}: ambiguous PLOT3D {kind} layout: {candidates} all fit; {decide}")]
    Ambiguous {
        /// The file.
        path: PathBuf,
        /// Grid, solution or function.
        kind: Kind,
        /// The layouts that fit.
        candidates: String,
        /// Which flag decides.
        decide: String,
    },
    /// Two files that must describe the same blocks do not.
    #[error("{message}")]
    Mismatch {
        /// What differs.
        message: String,
    },
    /// A block index beyond the file's blocks.
    #[error("{path}: --block {block}: the file has {blocks} block(s), numbered 0 to {}", blocks - 1)]
    NoSuchBlock {
        /// The file.
        path: PathBuf,
        /// The block asked for (0-based).
        block: usize,
        /// Blocks in the file.
        blocks: usize,
    },
    /// A variable name that the file does not hold.
    #[error("{0}")]
    Variable(String),
}

/// Which of the three PLOT3D files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Grid coordinates (`.xyz`, `.x`, `.g`).
    Grid,
    /// Q solution (`.q`).
    Solution,
    /// Function file (`.f`).
    Function,
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Kind::Grid => "grid",
            Kind::Solution => "solution (Q)",
            Kind::Function => "function",
        })
    }
}

/// Bytes per real.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// 4-byte IEEE reals.
    Single,
    /// 8-byte IEEE reals.
    Double,
}

impl Precision {
    /// Bytes of one real.
    pub fn bytes(self) -> u64 {
        match self {
            Precision::Single => 4,
            Precision::Double => 8,
        }
    }
}

/// Record framing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Records {
    /// Plain binary: the values back to back.
    None,
    /// Fortran unformatted sequential: 4-byte length markers around every record.
    Fortran,
}

/// One complete description of how a PLOT3D file is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Byte order of every integer, real and record marker.
    pub endian: Endian,
    /// Size of the reals.
    pub precision: Precision,
    /// Plain binary or Fortran records.
    pub records: Records,
    /// A grid file carries an IBLANK array per block (always false for solution and function
    /// files).
    pub iblank: bool,
    /// 2 or 3 dimensions.
    pub dim: u8,
    /// The file starts with a block count (multi-block) or not (whole, one block).
    pub multi_block: bool,
}

impl Default for Layout {
    /// The combustor's layout: big-endian, single precision, plain binary, no IBLANK, 3-D, whole.
    fn default() -> Self {
        Self {
            endian: Endian::Big,
            precision: Precision::Single,
            records: Records::None,
            iblank: false,
            dim: 3,
            multi_block: false,
        }
    }
}

impl std::fmt::Display for Layout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}-endian {} {}, {}, {}-D, {}",
            match self.endian {
                Endian::Little => "little",
                Endian::Big => "big",
            },
            match self.precision {
                Precision::Single => "single",
                Precision::Double => "double",
            },
            match self.records {
                Records::None => "plain binary",
                Records::Fortran => "Fortran records",
            },
            if self.iblank { "IBLANK" } else { "no IBLANK" },
            self.dim,
            if self.multi_block {
                "multi-block"
            } else {
                "whole"
            }
        )
    }
}

/// Known parts of the layout (from flags); `None` = detect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LayoutHints {
    /// `--plot3d-endian`.
    pub endian: Option<Endian>,
    /// `--plot3d-precision`.
    pub precision: Option<Precision>,
    /// `--plot3d-records`.
    pub records: Option<Records>,
    /// `--plot3d-iblank` (grid files only).
    pub iblank: Option<bool>,
    /// `--plot3d-dim`.
    pub dim: Option<u8>,
    /// `--plot3d-blocks`.
    pub multi_block: Option<bool>,
}

impl LayoutHints {
    /// Every layout these hints allow for a file of `kind`.
    pub fn candidates(&self, kind: Kind) -> Vec<Layout> {
        let pick = |hint: Option<bool>| match hint {
            Some(v) => vec![v],
            None => vec![false, true],
        };
        let endians = match self.endian {
            Some(e) => vec![e],
            None => vec![Endian::Big, Endian::Little],
        };
        let precisions = match self.precision {
            Some(p) => vec![p],
            None => vec![Precision::Single, Precision::Double],
        };
        let records = match self.records {
            Some(r) => vec![r],
            None => vec![Records::None, Records::Fortran],
        };
        let iblanks = if kind == Kind::Grid {
            pick(self.iblank)
        } else {
            vec![false]
        };
        let dims = match self.dim {
            Some(d) => vec![d],
            None => vec![3, 2],
        };
        let mut out = Vec::new();
        for &endian in &endians {
            for &precision in &precisions {
                for &records in &records {
                    for &iblank in &iblanks {
                        for &dim in &dims {
                            for &multi_block in &pick(self.multi_block) {
                                out.push(Layout {
                                    endian,
                                    precision,
                                    records,
                                    iblank,
                                    dim,
                                    multi_block,
                                });
                            }
                        }
                    }
                }
            }
        }
        out
    }
}

/// One block of a grid file.
#[derive(Debug, Clone, PartialEq)]
pub struct GridBlock {
    /// Nodes along i, j, k (k = 1 for 2-D).
    pub dims: [usize; 3],
    /// x of every node, i fastest.
    pub x: Vec<f64>,
    /// y of every node.
    pub y: Vec<f64>,
    /// z of every node (zeros for 2-D files).
    pub z: Vec<f64>,
    /// IBLANK per node (0 = blanked, hole or body) when the file has it.
    pub iblank: Option<Vec<i32>>,
}

/// One block of a solution file.
#[derive(Debug, Clone, PartialEq)]
pub struct SolutionBlock {
    /// Nodes along i, j, k.
    pub dims: [usize; 3],
    /// Free-stream Mach number, angle of attack α (degrees), Reynolds number, time.
    pub freestream: [f64; 4],
    /// ρ, ρu, ρv, \[ρw,\] e₀ (4 arrays in 2-D, 5 in 3-D).
    pub q: Vec<Vec<f64>>,
}

/// One block of a function file.
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionBlock {
    /// Nodes along i, j, k.
    pub dims: [usize; 3],
    /// The functions, each one value per node.
    pub functions: Vec<Vec<f64>>,
}

/// A PLOT3D file read whole.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot3dFile<B> {
    /// The file.
    pub path: PathBuf,
    /// The layout it was read with.
    pub layout: Layout,
    /// Bytes after the last array (0 for a file that fits exactly).
    pub surplus: u64,
    /// Byte offset just past the last array (where any surplus starts).
    pub data_end: u64,
    /// Its blocks.
    pub blocks: Vec<B>,
}

impl<B> Plot3dFile<B> {
    /// Block `index` (0-based), or an error naming the block count.
    pub fn block(&self, index: usize) -> Result<&B, Plot3dError> {
        self.blocks.get(index).ok_or(Plot3dError::NoSuchBlock {
            path: self.path.clone(),
            block: index,
            blocks: self.blocks.len(),
        })
    }

    /// The surplus warning, when there are surplus bytes.
    pub fn surplus_warning(&self) -> Option<String> {
        (self.surplus > 0).then(|| {
            format!(
                "{}: {} surplus byte(s) after the last array (byte offsets {}…{}) ignored; header and arrays are consistent ({})",
                self.path.display(),
                self.surplus,
                self.data_end,
                self.data_end + self.surplus - 1,
                self.layout
            )
        })
    }
}

/// The header of one block: node counts and number of arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockHeader {
    /// Nodes along i, j, k (k = 1 in 2-D).
    pub dims: [usize; 3],
    /// Arrays per node: coordinates (2 or 3), Q variables (4 or 5) or functions.
    pub nvars: usize,
}

impl BlockHeader {
    /// Nodes in the block.
    pub fn nodes(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }
}

/// What one walk over the file produced.
struct Walk {
    headers: Vec<BlockHeader>,
    arrays: Vec<Vec<Vec<f64>>>,
    iblank: Vec<Option<Vec<i32>>>,
    freestream: Vec<[f64; 4]>,
    surplus: u64,
    data_end: u64,
}

/// Read the header: block count and dimensions, checked against the bytes that remain.
fn read_headers(
    c: &mut Cursor<'_>,
    kind: Kind,
    layout: Layout,
) -> Result<Vec<BlockHeader>, Plot3dError> {
    let nblocks = if layout.multi_block {
        c.record("the block count", |c| c.count("the block count"))?
    } else {
        1
    };
    let words = u64::from(layout.dim) + u64::from(kind == Kind::Function);
    let at = c.pos();
    if (nblocks as u64).saturating_mul(words * 4) > c.remaining() {
        let need = (nblocks as u64).saturating_mul(words * 4);
        return Err(c.error_at(
            at,
            if layout.multi_block {
                format!(
                    "the block count {nblocks} needs {need} header bytes, but only {} remain (the block count lies?)",
                    c.remaining()
                )
            } else {
                format!(
                    "truncated: the dimensions need {need} bytes, but only {} remain",
                    c.remaining()
                )
            },
        ));
    }
    let dim = layout.dim;
    c.record("the block dimensions", |c| {
        let mut headers = Vec::with_capacity(nblocks);
        for b in 0..nblocks {
            let at = c.pos();
            let ni = c.count(&format!("ni of block {b}"))?;
            let nj = c.count(&format!("nj of block {b}"))?;
            let nk = if dim == 3 {
                c.count(&format!("nk of block {b}"))?
            } else {
                1
            };
            let nvars = match kind {
                Kind::Grid => usize::from(dim),
                Kind::Solution => usize::from(dim) + 2,
                Kind::Function => c.count(&format!("the function count of block {b}"))?,
            };
            let nodes = ni.checked_mul(nj).and_then(|n| n.checked_mul(nk));
            let values = nodes.and_then(|n| n.checked_mul(nvars));
            match values {
                Some(v) if (v as u64).checked_mul(layout.precision.bytes()).is_some() => {}
                _ => {
                    return Err(c.error_at(
                        at,
                        format!("block {b}: {ni}×{nj}×{nk} nodes × {nvars} arrays overflow"),
                    ));
                }
            }
            headers.push(BlockHeader {
                dims: [ni, nj, nk],
                nvars,
            });
        }
        Ok(headers)
    })
}

fn walk(
    bytes: &[u8],
    path: &Path,
    kind: Kind,
    layout: Layout,
    decode: bool,
) -> Result<Walk, Plot3dError> {
    let mut c = Cursor::new(path, bytes, layout);
    let headers = read_headers(&mut c, kind, layout)?;
    let mut arrays = Vec::new();
    let mut iblank = Vec::new();
    let mut freestream = Vec::new();
    for (b, h) in headers.iter().enumerate() {
        let n = h.nodes();
        if kind == Kind::Solution {
            let fs = c.record(&format!("the free-stream values of block {b}"), |c| {
                let mut fs = [0.0; 4];
                for (v, name) in fs.iter_mut().zip(["mach", "alpha", "reynolds", "time"]) {
                    *v = c.real(&format!("{name} of block {b}"))?;
                }
                Ok(fs)
            })?;
            freestream.push(fs);
        }
        let what = match kind {
            Kind::Grid => format!("the coordinates of block {b}"),
            Kind::Solution => format!("the Q arrays of block {b}"),
            Kind::Function => format!("the functions of block {b}"),
        };
        let (a, ib) = c.record(&what, |c| {
            let mut block = Vec::new();
            for v in 0..h.nvars {
                let mut values = Vec::new();
                c.reals(
                    n,
                    &format!("array {v} of block {b}"),
                    decode.then_some(&mut values),
                )?;
                block.push(values);
            }
            let mut ib = None;
            if kind == Kind::Grid && layout.iblank {
                let mut values = Vec::new();
                c.ints(
                    n,
                    &format!("IBLANK of block {b}"),
                    decode.then_some(&mut values),
                )?;
                ib = Some(values);
            }
            Ok((block, ib))
        })?;
        arrays.push(a);
        iblank.push(ib);
    }
    Ok(Walk {
        headers,
        arrays,
        iblank,
        freestream,
        surplus: c.remaining(),
        data_end: c.pos(),
    })
}

/// The layout [`detect`] chose and the surplus it leaves.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Detection {
    /// The layout.
    pub layout: Layout,
    /// Bytes after the last array.
    pub surplus: u64,
    /// The block headers under that layout.
    pub headers: Vec<BlockHeader>,
}

/// Find the layout of a PLOT3D file of `kind` among those `hints` allow (module docs).
pub fn detect(
    bytes: &[u8],
    path: &Path,
    kind: Kind,
    hints: &LayoutHints,
) -> Result<Detection, Plot3dError> {
    if bytes.is_empty() {
        return Err(Plot3dError::At {
            path: path.to_path_buf(),
            offset: 0,
            message: format!(
                "the file is empty (0 bytes); a PLOT3D {kind} file starts with its dimensions"
            ),
        });
    }
    let candidates = hints.candidates(kind);
    let mut fits: Vec<Detection> = Vec::new();
    let mut failures: Vec<(u64, Layout, Plot3dError)> = Vec::new();
    for &layout in &candidates {
        match walk(bytes, path, kind, layout, false) {
            // Surplus is tolerated only as a tail shorter than one array of the last block:
            // more than that is not "trailing bytes after complete arrays" but a sign that the
            // layout does not explain the file (a truncated 3-D grid read as a 2-D one, a
            // solution read as a grid).
            Ok(w) if w.surplus >= surplus_limit(&w.headers, layout) => {
                let message = format!(
                    "its arrays end at byte offset {} but the file has {} bytes: {} surplus bytes, at least one whole array more than this layout explains",
                    w.data_end,
                    bytes.len(),
                    w.surplus
                );
                failures.push((
                    w.data_end,
                    layout,
                    Plot3dError::At {
                        path: path.to_path_buf(),
                        offset: w.data_end,
                        message,
                    },
                ));
            }
            Ok(w) => fits.push(Detection {
                layout,
                surplus: w.surplus,
                headers: w.headers,
            }),
            Err(e) => {
                let reached = match &e {
                    Plot3dError::At { offset, .. } => *offset,
                    _ => 0,
                };
                failures.push((reached, layout, e));
            }
        }
    }
    if kind == Kind::Grid && fits.iter().all(|d| d.surplus > 0) {
        // not exactly a grid: is it exactly a solution (a `.q` given where the grid goes)?
        let solution = LayoutHints {
            iblank: None,
            ..*hints
        }
        .candidates(Kind::Solution);
        if let Some(layout) = solution
            .into_iter()
            .find(|&l| walk(bytes, path, Kind::Solution, l, false).is_ok_and(|w| w.surplus == 0))
        {
            return Err(Plot3dError::At {
                path: path.to_path_buf(),
                offset: 0,
                message: format!(
                    "this is a PLOT3D solution (Q) file [{layout}], not a grid: give the grid file as the input and this one with --q"
                ),
            });
        }
    }
    if candidates.len() == 1 {
        return match (fits.pop(), failures.pop()) {
            (Some(d), _) => Ok(d),
            (None, Some((_, _, e))) => Err(e),
            (None, None) => unreachable_layout(path, kind),
        };
    }
    let best = fits.iter().map(|d| d.surplus).min();
    let Some(best) = best else {
        failures.sort_by_key(|(reached, _, _)| std::cmp::Reverse(*reached));
        let closest: Vec<String> = failures
            .iter()
            .take(3)
            .map(|(_, l, e)| format!("[{l}] {}", strip_path(&e.to_string(), path)))
            .collect();
        return Err(Plot3dError::NoLayout {
            path: path.to_path_buf(),
            kind,
            tried: candidates.len(),
            tried_list: varied(&candidates),
            closest: closest.join("; "),
        });
    };
    let mut winners: Vec<Detection> = fits.into_iter().filter(|d| d.surplus == best).collect();
    // Fortran record markers that all check out are evidence beyond the size: prefer them.
    if winners.iter().any(|d| d.layout.records == Records::Fortran) {
        winners.retain(|d| d.layout.records == Records::Fortran);
    }
    if winners.len() == 1 {
        return Ok(winners.remove(0));
    }
    let layouts: Vec<Layout> = winners.iter().map(|d| d.layout).collect();
    Err(Plot3dError::Ambiguous {
        path: path.to_path_buf(),
        kind,
        candidates: layouts
            .iter()
            .map(|l| format!("[{l}]"))
            .collect::<Vec<_>>()
            .join(", "),
        decide: format!("{} decides", deciding_flags(&layouts)),
    })
}

/// The surplus a layout may leave: less than one real array of the last block (at least one
/// byte, so that an exact fit is always possible).
fn surplus_limit(headers: &[BlockHeader], layout: Layout) -> u64 {
    let last = headers.last().map_or(0, BlockHeader::nodes) as u64;
    last.saturating_mul(layout.precision.bytes()).max(1)
}

fn unreachable_layout(path: &Path, kind: Kind) -> Result<Detection, Plot3dError> {
    Err(Plot3dError::NoLayout {
        path: path.to_path_buf(),
        kind,
        tried: 0,
        tried_list: "none".into(),
        closest: "the flags allow no layout".into(),
    })
}

fn strip_path(message: &str, path: &Path) -> String {
    let prefix = format!("{}: ", path.display());
    message.strip_prefix(&prefix).unwrap_or(message).to_string()
}

/// The attributes that vary among `layouts`, as flag names.
fn varying(layouts: &[Layout]) -> Vec<&'static str> {
    let first = layouts[0];
    let mut flags = Vec::new();
    let differs = |f: fn(&Layout) -> u8| layouts.iter().any(|l| f(l) != f(&first));
    if differs(|l| l.endian as u8) {
        flags.push("--plot3d-endian little|big");
    }
    if differs(|l| l.precision as u8) {
        flags.push("--plot3d-precision single|double");
    }
    if differs(|l| l.records as u8) {
        flags.push("--plot3d-records none|fortran");
    }
    if differs(|l| l.iblank as u8) {
        flags.push("--plot3d-iblank yes|no");
    }
    if differs(|l| l.dim) {
        flags.push("--plot3d-dim 2|3");
    }
    if differs(|l| l.multi_block as u8) {
        flags.push("--plot3d-blocks whole|multi");
    }
    flags
}

fn deciding_flags(layouts: &[Layout]) -> String {
    varying(layouts).join(" or ")
}

fn varied(layouts: &[Layout]) -> String {
    let v = varying(layouts);
    if v.is_empty() {
        format!("[{}]", layouts[0])
    } else {
        format!("every combination of {}", v.join(", "))
    }
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, Plot3dError> {
    let regular = std::fs::metadata(path).map(|m| m.is_file() || m.is_dir());
    if let Ok(false) = regular {
        return Err(Plot3dError::Io {
            path: path.to_path_buf(),
            error: crate::input_file::not_regular(),
        });
    }
    std::fs::read(path).map_err(|source| Plot3dError::Io {
        path: path.to_path_buf(),
        error: source,
    })
}

fn parse_kind(
    bytes: &[u8],
    path: &Path,
    kind: Kind,
    hints: &LayoutHints,
) -> Result<(Detection, Walk), Plot3dError> {
    let d = detect(bytes, path, kind, hints)?;
    let w = walk(bytes, path, kind, d.layout, true)?;
    Ok((d, w))
}

/// Parse grid-file bytes (`path` is named in errors).
pub fn parse_grid(
    bytes: &[u8],
    path: &Path,
    hints: &LayoutHints,
) -> Result<Plot3dFile<GridBlock>, Plot3dError> {
    let (d, w) = parse_kind(bytes, path, Kind::Grid, hints)?;
    let blocks = w
        .headers
        .iter()
        .zip(w.arrays)
        .zip(w.iblank)
        .map(|((h, mut a), iblank)| {
            let z = if a.len() == 3 {
                a.pop().unwrap_or_default()
            } else {
                vec![0.0; h.nodes()]
            };
            let y = a.pop().unwrap_or_default();
            let x = a.pop().unwrap_or_default();
            GridBlock {
                dims: h.dims,
                x,
                y,
                z,
                iblank,
            }
        })
        .collect();
    Ok(Plot3dFile {
        path: path.to_path_buf(),
        layout: d.layout,
        surplus: w.surplus,
        data_end: w.data_end,
        blocks,
    })
}

/// Parse solution-file bytes.
pub fn parse_solution(
    bytes: &[u8],
    path: &Path,
    hints: &LayoutHints,
) -> Result<Plot3dFile<SolutionBlock>, Plot3dError> {
    let (d, w) = parse_kind(bytes, path, Kind::Solution, hints)?;
    let blocks = w
        .headers
        .iter()
        .zip(w.arrays)
        .zip(w.freestream)
        .map(|((h, q), freestream)| SolutionBlock {
            dims: h.dims,
            freestream,
            q,
        })
        .collect();
    Ok(Plot3dFile {
        path: path.to_path_buf(),
        layout: d.layout,
        surplus: w.surplus,
        data_end: w.data_end,
        blocks,
    })
}

/// Parse function-file bytes.
pub fn parse_function(
    bytes: &[u8],
    path: &Path,
    hints: &LayoutHints,
) -> Result<Plot3dFile<FunctionBlock>, Plot3dError> {
    let (d, w) = parse_kind(bytes, path, Kind::Function, hints)?;
    let blocks = w
        .headers
        .iter()
        .zip(w.arrays)
        .map(|(h, functions)| FunctionBlock {
            dims: h.dims,
            functions,
        })
        .collect();
    Ok(Plot3dFile {
        path: path.to_path_buf(),
        layout: d.layout,
        surplus: w.surplus,
        data_end: w.data_end,
        blocks,
    })
}

/// Read a grid file.
pub fn read_grid(path: &Path, hints: &LayoutHints) -> Result<Plot3dFile<GridBlock>, Plot3dError> {
    parse_grid(&read_bytes(path)?, path, hints)
}

/// Read a solution file.
pub fn read_solution(
    path: &Path,
    hints: &LayoutHints,
) -> Result<Plot3dFile<SolutionBlock>, Plot3dError> {
    parse_solution(&read_bytes(path)?, path, hints)
}

/// Read a function file.
pub fn read_function(
    path: &Path,
    hints: &LayoutHints,
) -> Result<Plot3dFile<FunctionBlock>, Plot3dError> {
    parse_function(&read_bytes(path)?, path, hints)
}

/// Check that a solution or function file describes the grid's blocks (same count and node
/// counts).
pub fn check_matches(
    grid: &[GridBlock],
    other: &[[usize; 3]],
    grid_path: &Path,
    other_path: &Path,
) -> Result<(), Plot3dError> {
    let g: Vec<[usize; 3]> = grid.iter().map(|b| b.dims).collect();
    if g != other {
        return Err(Plot3dError::Mismatch {
            message: format!(
                "{} has blocks {:?} but {} has {:?}; they do not describe the same grid",
                grid_path.display(),
                g,
                other_path.display(),
                other
            ),
        });
    }
    Ok(())
}

/// Which kind of PLOT3D file `bytes` are, for files whose name does not say: every kind is
/// tried with [`detect`]; the kind whose layout leaves the fewest surplus bytes wins (a Q file
/// also reads as a grid with surplus, never exactly), grid before solution before function on
/// a tie.
pub fn detect_kind(
    bytes: &[u8],
    path: &Path,
    hints: &LayoutHints,
) -> Result<(Kind, Detection), Plot3dError> {
    let mut best: Option<(Kind, Detection)> = None;
    let mut first_error = None;
    for kind in [Kind::Grid, Kind::Solution, Kind::Function] {
        match detect(bytes, path, kind, hints) {
            Ok(d) => {
                if best.as_ref().is_none_or(|(_, b)| d.surplus < b.surplus) {
                    best = Some((kind, d));
                }
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    match (best, first_error) {
        (Some(b), _) => Ok(b),
        (None, Some(e)) => Err(e),
        (None, None) => unreachable_layout(path, Kind::Grid).map(|d| (Kind::Grid, d)),
    }
}

/// A heuristic file-kind guess from the extension: `.q` solution, `.f`/`.fun` function,
/// anything else PLOT3D-looking (`.xyz`, `.x`, `.g`, `.grd`, `.p3d`, `.bin`) a grid.
pub fn kind_from_extension(path: &Path) -> Option<Kind> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "q" | "sol" => Some(Kind::Solution),
        "f" | "fun" | "func" => Some(Kind::Function),
        "xyz" | "x" | "g" | "grd" | "p3d" => Some(Kind::Grid),
        _ => None,
    }
}

#[cfg(test)]
mod tests;
