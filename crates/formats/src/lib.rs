//! # formats — volume inputs and outputs of wind-tunnel data
//!
//! Everything tunnelvis reads a particle-density volume from, and writes a lattice to, with one
//! [`open`](fn@open::open) that detects every input by name (and PLOT3D by content) and returns a
//! ready [`PlaneSource`]: the report's raw samples (i fastest, then j, then k: Ch. 3.2), VTK
//! legacy (rectilinear and curvilinear), VTK XML ImageData `.vti`, PLOT3D grid + solution or
//! function files in every layout, curvilinear → lattice resampling, obstacle masks, thresholds
//! and Ch. 5.1 packing, time sequences (Ch. 5.3), the `.vti` / `.vtk` / raw + NRRD writers and the
//! synthetic smoke plume of the demo. The renderer (`volume`) pulls planes through
//! [`PlaneSource`] and never parses a file itself.
//!
//! | module | idea |
//! |---|---|
//! | [`source`] | [`Dims`], [`PlaneSource`], in-memory [`Volume`], mask/threshold obstacles, Ch. 5.1 packing |
//! | [`describe`] | what a volume file holds as ordered `key: value` lines or JSON (`tunnelvis info`) |
//! | [`detect`] | [`Format`]: which format a path holds (extension, PLOT3D pairing, PLOT3D content) |
//! | [`open`](mod@open) | [`open::open`](fn@open::open): every volume input → one [`open::BoxedSource`] (density and mask arrays, sentinel, threshold, resampling, packing); [`open::open_lattice`]: one named array on its lattice, for converters |
//! | [`raw`] | the report's raw file (i fastest), f32/u8/u16, either byte order, streamed |
//! | [`raw_slice`] | raw samples borrowed from memory (a numpy array): read as a raw file's bytes are, without a copy of the volume |
//! | [`vtk_legacy`] | VTK legacy STRUCTURED_POINTS / RECTILINEAR_GRID / STRUCTURED_GRID |
//! | [`vti`] | VTK XML ImageData (.vti): XML scan (`vti::xml`), binary blocks (`vti::blocks`), inline or appended, raw or base64, zlib |
//! | [`samples`] | the one decoder of VTK numeric samples (both byte orders) shared by `vti` and `vtk_legacy` |
//! | [`plot3d`] | PLOT3D grid / solution / function files: every layout, detection, Q variables, pairing a grid with its values ([`plot3d::paired`]) |
//! | [`resample`] | curvilinear blocks → regular lattice by Newton inversion of trilinear cells |
//! | [`lattice`] | named arrays on grid nodes and on lattices: uniform-lattice detection, resampling with a report |
//! | [`notice`] | what a reader reports without failing (surplus bytes, a resampling), handed to a callback |
//! | [`vti_writer`] | write one lattice array as `.vti`, legacy `.vtk` or raw + NRRD `.nhdr` |
//! | [`sequence`] | Ch. 5.3 time sequences: frames from a directory, glob or numbered pattern, natural order |
//! | [`trilinear`] | a lattice resampled trilinearly onto another (`--resample` of lattices, `--upsample`), streamed with two planes |
//! | [`values`] | a second named array (`--color-by`) on the density's lattice, values as stored |
//! | [`synthetic`] | a smoke plume past an obstacle in potential flow, for the demo |
//! | [`pages`], [`aligned`] | page-backed sample storage and page-aligned read buffers of the raw reader |
//! | [`input_file`] | inputs are regular files: a FIFO or a device is refused before it is opened |
//! | [`error`] | [`FormatError`]: every variant names the file, the position and what was expected |
//!
//! ```no_run
//! use formats::open::{OpenOptions, open};
//! let source = open(std::path::Path::new("kitchen.vtk"), &OpenOptions {
//!     array: Some("c1".into()),
//!     ..Default::default()
//! })?;
//! assert_eq!(source.dims().nx, 28);
//! # Ok::<(), formats::FormatError>(())
//! ```

pub mod aligned;
pub mod describe;
pub mod detect;
pub mod error;
pub mod input_file;
pub mod lattice;
pub mod notice;
pub mod open;
pub mod pages;
pub mod plot3d;
pub mod raw;
pub mod raw_slice;
pub mod resample;
pub mod samples;
pub mod sequence;
pub mod source;
pub mod synthetic;
pub mod trilinear;
pub mod values;
pub mod vti;
pub mod vti_writer;
pub mod vtk_legacy;

pub use detect::Format;
pub use error::FormatError;
pub use notice::Notice;
pub use open::{BoxedSource, OpenOptions, open, open_with};
pub use source::{Dims, PlaneSource, Volume};
