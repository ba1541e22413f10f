//! One call from a path to a ready [`PlaneSource`]: the format detected ([`crate::detect`]),
//! the density array, obstacle masks (checked to have the density's dimensions), sentinel,
//! threshold, clamping, the resampling of curvilinear grids (PLOT3D grid + values, VTK
//! `STRUCTURED_GRID`) and Ch. 5.1 packing — every file parsed once. [`open_lattice`] reads the
//! same inputs as one named array on its lattice (no density checks), for converters;
//! [`open_frame`] one frame of a time sequence; [`file_spacing`] a VTK file's own voxel size.
//!
//! ```no_run
//! use formats::open::{OpenOptions, open};
//! let mut source = open(std::path::Path::new("kitchen.vtk"), &OpenOptions {
//!     array: Some("c1".into()),
//!     mask: Some(formats::open::MaskSource::Array("vpor".into())),
//!     solid_value: Some(0.0),
//!     clamp_negative: true,
//!     ..Default::default()
//! })?;
//! # Ok::<(), formats::FormatError>(())
//! ```
//!
//! Adding a format: a [`Format`] variant and its names in [`crate::detect`], a branch in
//! [`open_with`] that returns the density source (and applies an in-file mask array if it has
//! any) and one in [`open_lattice`]; [`compose`] adds the format-independent adapters.

use crate::detect::{DetectHints, Format};
use crate::error::FormatError;
use crate::lattice::{LatticeValues, NodeValues, ResampleOptions, to_lattice};
use crate::notice::Notice;
use crate::plot3d::paired::{Plot3dOptions, load_node_values, load_volume};
use crate::plot3d::{GridBlock, Kind};
use crate::raw::{Endian, RawFormat, RawReader, SampleType};
use crate::resample::Lattice;
use crate::sequence::ByteWindow;
use crate::source::{
    Dims, MaskGrid, MaskedObstacles, Packed, PlaneSource, ThresholdObstacles, Volume,
};
use crate::{vti, vtk_legacy};
use std::path::{Path, PathBuf};

/// A plane source that can move to another thread (every reader of this crate is one).
pub type BoxedSource = Box<dyn PlaneSource + Send>;

/// Where the obstacle mask comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum MaskSource {
    /// A raw file with the density's dimensions, samples of this type (byte order: the
    /// density's, [`OpenOptions::endian`]) — `--obstacle FILE --obstacle-type T`.
    RawFile {
        /// The mask file.
        path: PathBuf,
        /// Its sample type.
        sample: SampleType,
    },
    /// A point array of the same VTK file — `--obstacle-array NAME`.
    Array(String),
}

/// How to open a volume. `Default` is raw f32 little-endian, first VTK scalars, no obstacles
/// besides +∞, no packing, curvilinear grids resampled onto their default lattice with empty
/// outside. Each field names its `tunnelvis volume` flag.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenOptions {
    /// The format; `None` = [`Format::detect`].
    pub format: Option<Format>,
    /// Raw dimensions (`--dims`); required for raw input, ignored for VTK (which says its own).
    pub dims: Option<Dims>,
    /// Raw sample type (`--type`).
    pub sample: SampleType,
    /// Raw byte order (`--endian`), also of a raw mask.
    pub endian: Endian,
    /// The array (`--array`): a VTK array, a Q variable, a function index; `None` = the first
    /// SCALARS / the `Scalars` attribute, `density`, function 0.
    pub array: Option<String>,
    /// A raw sample value marking an obstacle, besides +∞ (`--sentinel`); raw input only.
    pub sentinel: Option<f32>,
    /// Read negative densities as 0 (`--clamp-negative`).
    pub clamp_negative: bool,
    /// The obstacle mask (`--obstacle` or `--obstacle-array`).
    pub mask: Option<MaskSource>,
    /// Mask value meaning solid (`--solid-value`); `None` = any non-zero value.
    pub solid_value: Option<f32>,
    /// Densities at or above this are solid (`--obstacle-threshold`).
    pub threshold: Option<f32>,
    /// Ch. 5.1 packing factor P ≥ 1 (`--pack`).
    pub pack: usize,
    /// A PLOT3D grid's values, block, γ and layout flags.
    pub plot3d: Plot3dOptions,
    /// The lattice a curvilinear grid is resampled onto, and what lies outside it.
    pub resample: ResampleOptions,
}

impl Default for OpenOptions {
    fn default() -> Self {
        Self {
            format: None,
            dims: None,
            sample: SampleType::F32,
            endian: Endian::Little,
            array: None,
            sentinel: None,
            clamp_negative: false,
            mask: None,
            solid_value: None,
            threshold: None,
            pack: 1,
            plot3d: Plot3dOptions::default(),
            resample: ResampleOptions::default(),
        }
    }
}

pub(crate) fn invalid(option: &'static str, message: impl Into<String>) -> FormatError {
    FormatError::InvalidOption {
        option,
        message: message.into(),
    }
}

impl OpenOptions {
    /// `--dims` of a raw volume at `path`, or the error that asks for it.
    pub(crate) fn raw_dims(&self, path: &Path) -> Result<Dims, FormatError> {
        self.dims.ok_or_else(|| {
            invalid(
                "--dims",
                format!("{}: a raw volume needs --dims NX,NY,NZ", path.display()),
            )
        })
    }

    /// Reject options that would silently do nothing: NaN values (NaN equals no sample, and
    /// `D ≥ NaN` is never true) and a pack factor of 0.
    pub fn validate(&self) -> Result<(), FormatError> {
        let nan = "NaN equals no sample, so it would mark nothing; give a number";
        if self.sentinel.is_some_and(f32::is_nan) {
            return Err(invalid("--sentinel", nan));
        }
        if self.solid_value.is_some_and(f32::is_nan) {
            return Err(invalid("--solid-value", nan));
        }
        if self.threshold.is_some_and(f32::is_nan) {
            return Err(invalid("--obstacle-threshold", nan));
        }
        if self.pack == 0 {
            return Err(invalid("--pack", "0: the pack factor is at least 1"));
        }
        Ok(())
    }

    /// What [`Format::detect`] may use of these options.
    pub fn detect_hints(&self) -> DetectHints {
        DetectHints {
            paired: self.plot3d.paired(),
            raw_dims: self.dims.is_some(),
            layout: self.plot3d.hints,
        }
    }

    /// The format of `path` under these options: [`OpenOptions::format`], else detected.
    pub fn format_of(&self, path: &Path) -> Format {
        self.format
            .unwrap_or_else(|| Format::detect(path, &self.detect_hints()))
    }

    /// The raw sample format of these options (no sentinel for a mask).
    pub fn raw_format(&self) -> RawFormat {
        RawFormat {
            sample: self.sample,
            endian: self.endian,
            obstacle_sentinel: self.sentinel,
            clamp_negative: self.clamp_negative,
        }
    }
}

/// Open `path` as a density volume with its obstacles and packing ([`open_with`], notices
/// dropped). Errors name the file and, for a wrong option, the flag.
pub fn open(path: &Path, options: &OpenOptions) -> Result<BoxedSource, FormatError> {
    open_with(path, options, &mut |_| {})
}

/// [`open`], handing every [`Notice`] (surplus bytes ignored, a resampling's report) to
/// `notice` as it happens.
pub fn open_with(
    path: &Path,
    options: &OpenOptions,
    notice: &mut dyn FnMut(Notice),
) -> Result<BoxedSource, FormatError> {
    options.validate()?;
    let meta = std::fs::metadata(path).map_err(|e| FormatError::io(path, e))?;
    if meta.is_dir() {
        return Err(FormatError::IsDirectory {
            path: path.to_path_buf(),
        });
    }
    let format = options.format_of(path);
    if format != Format::Raw && options.sentinel.is_some() {
        return Err(invalid(
            "--sentinel",
            format!(
                "applies to raw samples only; a {} file marks obstacles with +∞ or a mask array",
                format.name()
            ),
        ));
    }
    let array_mask = match &options.mask {
        Some(MaskSource::Array(name)) => Some(name.as_str()),
        _ => None,
    };
    let base: BoxedSource = match format {
        Format::Raw => {
            if options.array.is_some() || array_mask.is_some() {
                return Err(invalid(
                    if options.array.is_some() {
                        "--array"
                    } else {
                        "--obstacle-array"
                    },
                    format!(
                        "{}: a raw file has no named arrays (give a .vtk or .vti file, or a raw mask with --obstacle)",
                        path.display()
                    ),
                ));
            }
            let dims = options.raw_dims(path)?;
            Box::new(RawReader::open(path, dims, options.raw_format())?)
        }
        Format::VtkLegacy => {
            let mut keep: Vec<&str> = Vec::new();
            keep.extend(options.array.as_deref());
            keep.extend(array_mask);
            let grid = vtk_legacy::read_vtk_legacy(path, &keep)?;
            let name = match &options.array {
                Some(d) => d.clone(),
                None => grid.available.first().cloned().ok_or_else(|| {
                    FormatError::at_line(path, 1, "the file has no point SCALARS array")
                })?,
            };
            if grid.curvilinear.is_some() {
                if array_mask.is_some() {
                    return Err(invalid(
                        "--obstacle-array",
                        "not available for a curvilinear STRUCTURED_GRID (use --outside solid)",
                    ));
                }
                let r = &options.resample;
                let (volume, report) = grid.resampled_with_report(
                    &name,
                    r.lattice,
                    r.outside,
                    options.clamp_negative,
                )?;
                if let Some(report) = report {
                    notice(Notice::Resampled(report));
                }
                Box::new(volume)
            } else {
                let density = grid.volume(&name, options.clamp_negative)?;
                match array_mask {
                    Some(m) => {
                        let mask = grid.mask(m)?;
                        with_array_mask(path, &name, m, density, mask, options.solid_value)?
                    }
                    None => Box::new(density),
                }
            }
        }
        Format::Vti => {
            let bytes = crate::input_file::read(path)?;
            let file = vti::VtiFile::parse(&bytes, path)?;
            let density = file
                .image(&vti::ArraySelection {
                    name: options.array.clone(),
                    clamp_negative: options.clamp_negative,
                })?
                .volume;
            match array_mask {
                Some(m) => {
                    let mask = file.mask(m)?;
                    let name = options.array.as_deref().unwrap_or("(default)");
                    with_array_mask(path, name, m, density, mask, options.solid_value)?
                }
                None => Box::new(density),
            }
        }
        Format::Plot3d(Kind::Grid) => {
            if array_mask.is_some() {
                return Err(invalid(
                    "--obstacle-array",
                    "a PLOT3D grid has no named mask arrays; use --outside solid for blanked cells",
                ));
            }
            Box::new(load_volume(
                path,
                &options.plot3d,
                &options.resample,
                options.array.as_deref(),
                options.clamp_negative,
                notice,
            )?)
        }
        Format::Plot3d(kind) => return Err(values_without_grid(path, kind)),
    };
    compose(base, options)
}

/// The error for a PLOT3D solution or function file given where its grid belongs.
fn values_without_grid(path: &Path, kind: Kind) -> FormatError {
    let flag = if kind == Kind::Solution {
        "--q"
    } else {
        "--function"
    };
    FormatError::Input {
        path: path.to_path_buf(),
        message: format!(
            "a PLOT3D {kind} file holds values, not coordinates; give the grid file as the input and this file with {flag}"
        ),
    }
}

/// One frame of a time sequence, as [`crate::sequence`] lists them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Frame {
    /// A file of its own, opened by [`open`].
    File(PathBuf),
    /// Frame `index` of a raw file holding whole frames of `frame_bytes` each, back to back.
    Packed {
        /// The multi-frame raw file.
        path: PathBuf,
        /// The frame (0-based).
        index: usize,
        /// Bytes of one frame (its dimensions times the sample size).
        frame_bytes: u64,
    },
}

/// The frames of a sequence: [`crate::sequence::list_frames`] of `first` and of every path of
/// `more` (then in natural order); a single raw file (not `.vtk`/`.vti`) longer than one frame
/// of `options`' dimensions and a whole number of frames long is that many packed frames.
pub fn list_frames(
    first: &Path,
    more: &[PathBuf],
    options: &OpenOptions,
) -> Result<Vec<Frame>, FormatError> {
    let mut files = crate::sequence::list_frames(first)?;
    if !more.is_empty() {
        for p in more {
            files.extend(crate::sequence::list_frames(p)?);
        }
        crate::sequence::sort_natural(&mut files);
    }
    if let ([path], Some(dims)) = (files.as_slice(), options.dims) {
        let vtk = matches!(
            Format::from_name(path, false),
            Some(Format::VtkLegacy | Format::Vti)
        );
        if !vtk {
            let frame_bytes = dims.len() as u64 * options.sample.size() as u64;
            let len = std::fs::metadata(path)
                .map_err(|e| FormatError::io(path, e))?
                .len();
            if frame_bytes > 0 && len > frame_bytes && len % frame_bytes == 0 {
                return Ok((0..(len / frame_bytes) as usize)
                    .map(|index| Frame::Packed {
                        path: path.clone(),
                        index,
                        frame_bytes,
                    })
                    .collect());
            }
        }
    }
    Ok(files.into_iter().map(Frame::File).collect())
}

/// Open one frame with `options` (as [`open_with`] opens a file; a packed frame is read from
/// its place in the multi-frame raw file).
pub fn open_frame(
    frame: &Frame,
    options: &OpenOptions,
    notice: &mut dyn FnMut(Notice),
) -> Result<BoxedSource, FormatError> {
    match frame {
        Frame::File(path) => open_with(path, options, notice),
        Frame::Packed {
            path,
            index,
            frame_bytes,
        } => {
            let dims = options.dims.ok_or_else(|| {
                invalid(
                    "--dims",
                    format!("{}: a multi-frame raw file needs --dims", path.display()),
                )
            })?;
            let file = crate::input_file::open(path)?;
            let window = ByteWindow::new(
                std::io::BufReader::new(file),
                *index as u64 * frame_bytes,
                *frame_bytes,
            )
            .map_err(|e| FormatError::io(path, e))?;
            let raw =
                RawReader::with_length(window, *frame_bytes, path, dims, options.raw_format())?;
            compose(Box::new(raw), options)
        }
    }
}

/// Read `path` as one named array on a regular lattice, for converters (values as stored: no
/// density checks, no clamping): `.vti` as it is; VTK legacy and PLOT3D grids with values when
/// their nodes are a uniform lattice (a rectilinear VTK grid's samples exactly), else resampled
/// onto `options.resample` when it names a lattice, else an error asking for `--resample`; raw
/// samples (named after the file's stem) with `options.dims`.
pub fn open_lattice(
    path: &Path,
    options: &OpenOptions,
    notice: &mut dyn FnMut(Notice),
) -> Result<LatticeValues, FormatError> {
    let array = options.array.clone();
    match options.format_of(path) {
        Format::Plot3d(Kind::Grid) => {
            let nodes = load_node_values(path, &options.plot3d, array.as_deref(), notice)?;
            to_lattice(
                path,
                &nodes,
                &options.resample,
                "the curvilinear PLOT3D grid",
                notice,
            )
        }
        Format::Plot3d(kind) => Err(values_without_grid(path, kind)),
        Format::VtkLegacy => {
            let keep: Vec<&str> = array.iter().map(String::as_str).collect();
            let grid = vtk_legacy::read_vtk_legacy(path, &keep)?;
            let name = match array {
                Some(a) => a,
                None => grid
                    .available
                    .first()
                    .cloned()
                    .ok_or_else(|| FormatError::Input {
                        path: path.to_path_buf(),
                        message: "no point SCALARS".into(),
                    })?,
            };
            let values = grid.arrays.get(&name).ok_or_else(|| FormatError::Input {
                path: path.to_path_buf(),
                message: format!("no point array {name:?}; the file has {:?}", grid.available),
            })?;
            let values: Vec<f64> = values.iter().map(|&v| f64::from(v)).collect();
            let nodes = match &grid.curvilinear {
                Some([x, y, z]) => NodeValues {
                    blocks: vec![GridBlock {
                        dims: [grid.dims.nx, grid.dims.ny, grid.dims.nz],
                        x: x.clone(),
                        y: y.clone(),
                        z: z.clone(),
                        iblank: None,
                    }],
                    fields: vec![values],
                    name,
                },
                None => NodeValues::from_axes(
                    [&grid.axes[0], &grid.axes[1], &grid.axes[2]],
                    values,
                    name,
                ),
            };
            let uniform = options.resample.lattice.is_none()
                && grid.curvilinear.is_none()
                && crate::lattice::uniform_lattice(&nodes).is_some();
            let mut lv = to_lattice(path, &nodes, &options.resample, "the grid", notice)?;
            if uniform {
                // exact samples, not f32 → f64 → f32 (which is exact anyway) of a uniform grid
                lv.values = grid.arrays[&lv.name].clone();
            }
            Ok(lv)
        }
        Format::Vti => {
            let img = vti::read_vti(
                path,
                &vti::ArraySelection {
                    name: array.clone(),
                    clamp_negative: false,
                },
            )?;
            let name = match array {
                Some(a) => a,
                None => img
                    .arrays
                    .first()
                    .cloned()
                    .unwrap_or_else(|| "values".into()),
            };
            let dims = img.volume.dims();
            Ok(LatticeValues {
                name,
                lattice: Lattice {
                    dims,
                    origin: img.origin,
                    spacing: img.spacing,
                },
                values: img.volume.data().to_vec(),
            })
        }
        Format::Raw => {
            let dims = options.raw_dims(path)?;
            let format = RawFormat {
                obstacle_sentinel: None,
                clamp_negative: false,
                ..options.raw_format()
            };
            let vol = crate::raw::read_volume(path, dims, format)?;
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "values".into());
            Ok(LatticeValues {
                name,
                lattice: Lattice {
                    dims,
                    origin: [0.0; 3],
                    spacing: [1.0; 3],
                },
                values: vol.data().to_vec(),
            })
        }
    }
}

/// The world coordinates of the lattice [`open`] renders from `path`, before packing (issue 24
/// `--axes`): sample (i, j, k) at `origin + (i, j, k)∘spacing`.
///
/// * `.vti`: its Origin and Spacing (the XML is scanned, no array decoded).
/// * Legacy VTK: a lattice's first coordinates and steps; `None` for a rectilinear grid with
///   uneven steps (its nodes are rendered evenly spaced, so no world axis fits them).
/// * Curvilinear grids (VTK `STRUCTURED_GRID`, PLOT3D): the lattice the resampling uses
///   (`options.resample`, or the default lattice of the grid's coordinates); the grid is read
///   once more for it.
/// * Raw samples: `None` (index space).
pub fn file_lattice(
    path: &Path,
    options: &OpenOptions,
) -> Result<Option<crate::resample::Lattice>, FormatError> {
    use crate::resample::{Lattice, default_lattice, lattice_with};
    let resampled =
        |blocks: &[crate::resample::CurvilinearBlock<'_>]| match options.resample.lattice {
            Some(n) => lattice_with(blocks, n),
            None => default_lattice(blocks),
        };
    match options.format_of(path) {
        Format::Raw => Ok(None),
        Format::Plot3d(Kind::Grid) => {
            let grid = crate::plot3d::read_grid(path, &options.plot3d.hints)?;
            let blocks: Vec<crate::resample::CurvilinearBlock<'_>> = grid
                .blocks
                .iter()
                .enumerate()
                .filter(|(b, _)| options.plot3d.block.is_none_or(|only| only == *b))
                .map(|(_, g)| crate::resample::CurvilinearBlock {
                    dims: g.dims,
                    x: &g.x,
                    y: &g.y,
                    z: &g.z,
                    iblank: g.iblank.as_deref(),
                })
                .collect();
            Ok(Some(resampled(&blocks).map_err(|e| e.in_file(path))?))
        }
        Format::Plot3d(kind) => Err(values_without_grid(path, kind)),
        Format::Vti => {
            let bytes = crate::input_file::read(path)?;
            let file = vti::VtiFile::parse(&bytes, path)?;
            let (origin, spacing) = file.origin_spacing();
            let dims = file
                .image(&vti::ArraySelection {
                    name: options.array.clone(),
                    clamp_negative: true,
                })?
                .volume
                .dims();
            Ok(Some(Lattice {
                dims,
                origin,
                spacing,
            }))
        }
        Format::VtkLegacy => {
            let grid = vtk_legacy::read_vtk_legacy(path, &[])?;
            if let Some([x, y, z]) = &grid.curvilinear {
                let block = crate::resample::CurvilinearBlock {
                    dims: [grid.dims.nx, grid.dims.ny, grid.dims.nz],
                    x,
                    y,
                    z,
                    iblank: None,
                };
                return Ok(Some(resampled(&[block]).map_err(|e| e.in_file(path))?));
            }
            let mut origin = [0.0; 3];
            let mut spacing = [1.0; 3];
            for (a, axis) in grid.axes.iter().enumerate() {
                if let Some(&first) = axis.first() {
                    origin[a] = first;
                }
                if axis.len() >= 2 {
                    // uneven steps: no lattice in world coordinates (the picture's samples are
                    // the grid's nodes, evenly spaced on screen)
                    let Some(step) = uniform_step(axis) else {
                        return Ok(None);
                    };
                    spacing[a] = step;
                }
            }
            Ok(Some(Lattice {
                dims: grid.dims,
                origin,
                spacing,
            }))
        }
    }
}

/// A VTK file's own voxel size (`--spacing file`): a legacy file's axis steps, which must be
/// uniform, or a `.vti`'s Spacing. Other formats have none.
pub fn file_spacing(path: &Path, options: &OpenOptions) -> Result<[f64; 3], FormatError> {
    match Format::from_name(path, false) {
        Some(Format::Vti) => Ok(vti::read_vti(
            path,
            &vti::ArraySelection {
                name: options.array.clone(),
                clamp_negative: true,
            },
        )?
        .spacing),
        Some(Format::VtkLegacy) => {
            let grid = vtk_legacy::read_vtk_legacy(path, &[])?;
            let mut s = [1.0; 3];
            for (a, axis) in grid.axes.iter().enumerate() {
                if axis.len() >= 2 {
                    let Some(step) = uniform_step(axis) else {
                        return Err(FormatError::Input {
                            path: path.to_path_buf(),
                            message: format!(
                                "axis {a} is not uniformly spaced; give --spacing SX,SY,SZ"
                            ),
                        });
                    };
                    s[a] = step.abs();
                }
            }
            Ok(s)
        }
        _ => Err(FormatError::Input {
            path: path.to_path_buf(),
            message: "--spacing file needs a VTK file; a raw file has no spacing (give SX,SY,SZ)"
                .into(),
        }),
    }
}

/// The step of an axis of at least two coordinates whose steps all equal the first within
/// [`SPACING_UNIFORMITY`] of it; `None` for uneven steps.
fn uniform_step(axis: &[f64]) -> Option<f64> {
    let step = axis[1] - axis[0];
    axis.windows(2)
        .all(|w| ((w[1] - w[0]) - step).abs() <= SPACING_UNIFORMITY * step.abs())
        .then_some(step)
}

/// Relative difference of axis steps still read as one spacing (coordinates printed with 6–8
/// significant digits).
const SPACING_UNIFORMITY: f64 = 1e-5;

fn with_array_mask(
    path: &Path,
    density_name: &str,
    mask_name: &str,
    density: Volume,
    mask: MaskGrid,
    solid_value: Option<f32>,
) -> Result<BoxedSource, FormatError> {
    if density.dims() != mask.dims() {
        return Err(FormatError::DimsDiffer {
            what: format!(
                "{}: density array {density_name:?} and obstacle array {mask_name:?} \
                 (point and cell data?)",
                path.display()
            ),
            a: density.dims().tuple(),
            b: mask.dims().tuple(),
        });
    }
    Ok(Box::new(MaskedObstacles::new(density, mask, solid_value)?))
}

/// Add the format-independent adapters to a density source: a raw mask file
/// ([`MaskSource::RawFile`], checked to have the same dimensions), the threshold, packing.
/// [`open`] calls it; call it directly for generated volumes.
pub fn compose(base: BoxedSource, options: &OpenOptions) -> Result<BoxedSource, FormatError> {
    options.validate()?;
    let mask: Option<BoxedSource> = match &options.mask {
        Some(MaskSource::RawFile { path, sample }) => {
            let meta = std::fs::metadata(path).map_err(|e| FormatError::io(path, e))?;
            if meta.is_dir() {
                return Err(FormatError::IsDirectory { path: path.clone() });
            }
            Some(Box::new(RawReader::open(
                path,
                base.dims(),
                RawFormat {
                    sample: *sample,
                    endian: options.endian,
                    obstacle_sentinel: None,
                    clamp_negative: false,
                },
            )?))
        }
        _ => None,
    };
    compose_with_mask(base, mask, options)
}

/// The adapters of [`compose`] around a density source that may borrow its samples (a
/// [`crate::raw_slice::RawSlice`] over a caller's array), with `mask` as the obstacle mask
/// (solid where non-zero, or equal to `options.solid_value`) instead of `options.mask`; then
/// the threshold and packing of `options`.
pub fn compose_with_mask<'a>(
    base: Box<dyn PlaneSource + Send + 'a>,
    mask: Option<Box<dyn PlaneSource + Send + 'a>>,
    options: &OpenOptions,
) -> Result<Box<dyn PlaneSource + Send + 'a>, FormatError> {
    options.validate()?;
    let with_mask: Box<dyn PlaneSource + Send + 'a> = match mask {
        Some(mask) => Box::new(MaskedObstacles::new(base, mask, options.solid_value)?),
        None => base,
    };
    let with_threshold: Box<dyn PlaneSource + Send + 'a> = match options.threshold {
        Some(t) => Box::new(ThresholdObstacles::new(with_mask, t)),
        None => with_mask,
    };
    Ok(if options.pack > 1 {
        Box::new(Packed::new(with_threshold, options.pack)?)
    } else {
        with_threshold
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture(name: &str) -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/data")
            .join(name)
    }

    #[test]
    fn file_lattices_are_the_lattices_open_renders() {
        // a .vti: its Origin and Spacing
        let vti = fixture("hydrogen.vti");
        let options = OpenOptions::default();
        let l = file_lattice(&vti, &options).unwrap().unwrap();
        assert_eq!((l.origin, l.spacing), ([0.0; 3], [1.0; 3]));
        assert_eq!(l.dims, open(&vti, &options).unwrap().dims());
        // PLOT3D: the default resampling lattice, the one `open` resamples onto
        let xyz = fixture("combustor/combxyz.bin");
        let options = OpenOptions {
            plot3d: crate::plot3d::paired::Plot3dOptions {
                q: Some(fixture("combustor/combq.bin")),
                ..Default::default()
            },
            ..Default::default()
        };
        let l = file_lattice(&xyz, &options).unwrap().unwrap();
        assert_eq!(l.dims, open(&xyz, &options).unwrap().dims());
        assert!(l.spacing.iter().all(|&s| s > 0.0) && l.origin.iter().all(|o| o.is_finite()));
        // … and the lattice --resample names
        let options = OpenOptions {
            resample: crate::lattice::ResampleOptions {
                lattice: Some([20, 10, 12]),
                ..Default::default()
            },
            ..options
        };
        let l = file_lattice(&xyz, &options).unwrap().unwrap();
        assert_eq!(l.dims, Dims::new(20, 10, 12).unwrap());
        // the kitchen's rectilinear grid has uneven steps: no world lattice
        assert_eq!(
            file_lattice(&fixture("kitchen.vtk"), &OpenOptions::default()).unwrap(),
            None
        );
        // raw samples: index space
        let raw = fixture("kitchen_c1_28x24x17_f32le.raw");
        assert_eq!(file_lattice(&raw, &OpenOptions::default()).unwrap(), None);
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("volume-open-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn useless_options_are_rejected() {
        let bad = [
            OpenOptions {
                sentinel: Some(f32::NAN),
                ..Default::default()
            },
            OpenOptions {
                solid_value: Some(f32::NAN),
                ..Default::default()
            },
            OpenOptions {
                threshold: Some(f32::NAN),
                ..Default::default()
            },
            OpenOptions {
                pack: 0,
                ..Default::default()
            },
        ];
        for (o, flag) in bad.iter().zip([
            "--sentinel",
            "--solid-value",
            "--obstacle-threshold",
            "--pack",
        ]) {
            let e = o.validate().unwrap_err().to_string();
            assert!(e.starts_with(flag), "{e}");
        }
    }

    #[test]
    fn a_directory_is_not_a_volume() {
        let dir = std::env::temp_dir();
        let e = open(
            &dir,
            &OpenOptions {
                dims: Some(Dims::new(16, 16, 16).unwrap()),
                ..Default::default()
            },
        )
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("is a directory"), "{e}");
    }

    #[test]
    fn cell_mask_on_point_density_is_an_error_not_a_panic() {
        // Point data 3×3×3, cell data 2×2×2 in one file.
        let point: String = (0..27).map(|v| format!("{v} ")).collect();
        let cell: String = (0..8).map(|v| format!("{} ", v % 2)).collect();
        let file = format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">\n\
             <ImageData WholeExtent=\"0 2 0 2 0 2\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n<Piece Extent=\"0 2 0 2 0 2\">\n\
             <PointData Scalars=\"d\"><DataArray type=\"Float32\" Name=\"d\" format=\"ascii\">{point}</DataArray></PointData>\n\
             <CellData><DataArray type=\"UInt8\" Name=\"m\" format=\"ascii\">{cell}</DataArray></CellData>\n\
             </Piece>\n</ImageData>\n</VTKFile>\n"
        );
        let path = scratch("cellmask.vti");
        std::fs::write(&path, file).unwrap();
        let e = open(
            &path,
            &OpenOptions {
                mask: Some(MaskSource::Array("m".into())),
                ..Default::default()
            },
        )
        .err()
        .unwrap()
        .to_string();
        assert!(
            e.contains("obstacle array \"m\"")
                && e.contains("(3, 3, 3)")
                && e.contains("(2, 2, 2)"),
            "{e}"
        );
        // The same mask as density works (cell grid), and a point mask applies.
        let mut ok = open(
            &path,
            &OpenOptions {
                array: Some("d".into()),
                mask: Some(MaskSource::Array("d".into())),
                solid_value: Some(13.0),
                ..Default::default()
            },
        )
        .unwrap();
        let mut plane = vec![0.0; 9];
        ok.read_plane(1, &mut plane).unwrap();
        assert_eq!(plane[4], f32::INFINITY);
        assert_eq!(plane[3], 12.0);
    }

    #[test]
    fn raw_input_rejects_named_arrays_and_needs_dims() {
        let path = scratch("a.raw");
        std::fs::write(&path, [0u8; 8]).unwrap();
        let e = open(&path, &OpenOptions::default())
            .err()
            .unwrap()
            .to_string();
        assert!(e.starts_with("--dims") && e.contains("a.raw"), "{e}");
        let e = open(
            &path,
            &OpenOptions {
                dims: Some(Dims::new(2, 1, 1).unwrap()),
                mask: Some(MaskSource::Array("m".into())),
                ..Default::default()
            },
        )
        .err()
        .unwrap()
        .to_string();
        assert!(e.starts_with("--obstacle-array"), "{e}");
    }
}
