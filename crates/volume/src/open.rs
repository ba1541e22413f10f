//! One call from a path to a ready [`PlaneSource`]: format detection, the density array,
//! obstacle masks (checked to have the density's dimensions), sentinel, threshold, clamping and
//! Ch. 5.1 packing — every file parsed once.
//!
//! ```no_run
//! use volume::open::{OpenOptions, open};
//! let mut source = open(std::path::Path::new("kitchen.vtk"), &OpenOptions {
//!     array: Some("c1".into()),
//!     mask: Some(volume::open::MaskSource::Array("vpor".into())),
//!     solid_value: Some(0.0),
//!     clamp_negative: true,
//!     ..Default::default()
//! })?;
//! # Ok::<(), volume::VolumeError>(())
//! ```
//!
//! Adding a format: a [`Format`] variant, its extension in [`Format::detect`], and a branch in
//! [`open`] that returns the density source (and applies an in-file mask array if it has any);
//! [`compose`] adds the format-independent adapters.

use crate::error::VolumeError;
use crate::raw::{Endian, RawFormat, RawReader, SampleType};
use crate::source::{
    Dims, MaskGrid, MaskedObstacles, Packed, PlaneSource, ThresholdObstacles, Volume,
};
use crate::{vti, vtk_legacy};
use std::path::{Path, PathBuf};

/// A plane source that can move to another thread (every reader of this crate is one).
pub type BoxedSource = Box<dyn PlaneSource + Send>;

/// The volume file formats [`open`] reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The report's headerless samples ([`crate::raw`]); needs [`OpenOptions::dims`].
    Raw,
    /// VTK legacy `.vtk` ([`crate::vtk_legacy`]).
    VtkLegacy,
    /// VTK XML ImageData `.vti` ([`crate::vti`]).
    Vti,
}

impl Format {
    /// The format a path's extension names (case-insensitive): `.vtk`, `.vti`; anything else
    /// is raw.
    pub fn detect(path: &Path) -> Self {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "vtk" => Self::VtkLegacy,
            "vti" => Self::Vti,
            _ => Self::Raw,
        }
    }

    /// A short name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Raw => "raw",
            Self::VtkLegacy => "VTK legacy",
            Self::Vti => "VTK XML ImageData",
        }
    }
}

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
/// besides +∞, no packing. Each field names its `tunnelvis volume` flag.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenOptions {
    /// The format; `None` = [`Format::detect`] from the extension.
    pub format: Option<Format>,
    /// Raw dimensions (`--dims`); required for raw input, ignored for VTK (which says its own).
    pub dims: Option<Dims>,
    /// Raw sample type (`--type`).
    pub sample: SampleType,
    /// Raw byte order (`--endian`), also of a raw mask.
    pub endian: Endian,
    /// VTK density array (`--array`); `None` = the first SCALARS / the `Scalars` attribute.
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
        }
    }
}

fn invalid(option: &'static str, message: impl Into<String>) -> VolumeError {
    VolumeError::InvalidOption {
        option,
        message: message.into(),
    }
}

impl OpenOptions {
    /// Reject options that would silently do nothing: NaN values (NaN equals no sample, and
    /// `D ≥ NaN` is never true) and a pack factor of 0.
    pub fn validate(&self) -> Result<(), VolumeError> {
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
}

/// Open `path` as a density volume with its obstacles and packing. Errors name the file and,
/// for a wrong option, the flag.
pub fn open(path: &Path, options: &OpenOptions) -> Result<BoxedSource, VolumeError> {
    options.validate()?;
    let meta = std::fs::metadata(path).map_err(|e| VolumeError::io(path, e))?;
    if meta.is_dir() {
        return Err(VolumeError::IsDirectory {
            path: path.to_path_buf(),
        });
    }
    let format = options.format.unwrap_or_else(|| Format::detect(path));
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
            let dims = options.dims.ok_or_else(|| {
                invalid(
                    "--dims",
                    format!("{}: a raw volume needs --dims NX,NY,NZ", path.display()),
                )
            })?;
            let format = RawFormat {
                sample: options.sample,
                endian: options.endian,
                obstacle_sentinel: options.sentinel,
                clamp_negative: options.clamp_negative,
            };
            Box::new(RawReader::open(path, dims, format)?)
        }
        Format::VtkLegacy => {
            let mut keep: Vec<&str> = Vec::new();
            keep.extend(options.array.as_deref());
            keep.extend(array_mask);
            let grid = vtk_legacy::read_vtk_legacy(path, &keep)?;
            let name = match &options.array {
                Some(d) => d.clone(),
                None => grid.available.first().cloned().ok_or_else(|| {
                    VolumeError::at_line(path, 1, "the file has no point SCALARS array")
                })?,
            };
            let density = grid.volume(&name, options.clamp_negative)?;
            match array_mask {
                Some(m) => {
                    let mask = grid.mask(m)?;
                    with_array_mask(path, &name, m, density, mask, options.solid_value)?
                }
                None => Box::new(density),
            }
        }
        Format::Vti => {
            let bytes = std::fs::read(path).map_err(|e| VolumeError::io(path, e))?;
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
    };
    compose(base, options)
}

fn with_array_mask(
    path: &Path,
    density_name: &str,
    mask_name: &str,
    density: Volume,
    mask: MaskGrid,
    solid_value: Option<f32>,
) -> Result<BoxedSource, VolumeError> {
    if density.dims() != mask.dims() {
        return Err(VolumeError::DimsDiffer {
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
pub fn compose(base: BoxedSource, options: &OpenOptions) -> Result<BoxedSource, VolumeError> {
    options.validate()?;
    let with_mask: BoxedSource = match &options.mask {
        Some(MaskSource::RawFile { path, sample }) => {
            let meta = std::fs::metadata(path).map_err(|e| VolumeError::io(path, e))?;
            if meta.is_dir() {
                return Err(VolumeError::IsDirectory { path: path.clone() });
            }
            let mask = RawReader::open(
                path,
                base.dims(),
                RawFormat {
                    sample: *sample,
                    endian: options.endian,
                    obstacle_sentinel: None,
                    clamp_negative: false,
                },
            )?;
            Box::new(MaskedObstacles::new(base, mask, options.solid_value)?)
        }
        _ => base,
    };
    let with_threshold: BoxedSource = match options.threshold {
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

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("volume-open-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn detection_by_extension() {
        assert_eq!(Format::detect(Path::new("a.VTK")), Format::VtkLegacy);
        assert_eq!(Format::detect(Path::new("a.vti")), Format::Vti);
        assert_eq!(Format::detect(Path::new("a.raw")), Format::Raw);
        assert_eq!(Format::detect(Path::new("noext")), Format::Raw);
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
