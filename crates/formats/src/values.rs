//! A second named array on the lattice [`open`](fn@crate::open::open) renders, with its values as
//! stored (issue 24 `--color-by ARRAY`: the smoke is tinted by a scalar C of the same lattice).
//!
//! The density is a checked density (≥ 0 or +∞); C is any finite scalar — a pressure or a
//! velocity component is negative — so it is read without the density checks, but on exactly
//! the density's lattice, node on node:
//!
//! | input | C |
//! |---|---|
//! | VTK legacy lattice (STRUCTURED_POINTS, RECTILINEAR_GRID) | the point array, node for node (an uneven rectilinear grid's nodes taken as lattice samples, as the density's) |
//! | VTK legacy STRUCTURED_GRID | the point array resampled onto the density's lattice ([`crate::resample`], `--resample`, `--outside`) |
//! | `.vti` | the array |
//! | PLOT3D grid + `--q`/`--function` | the Q variable or function, resampled as the density ([`crate::lattice::resample_values`]) |
//! | raw | a second raw file of the same `--dims`, `--type`, `--endian` (its size checked) |
//!
//! The obstacle mask of the density (`--obstacle FILE`, `--obstacle-array NAME` with
//! `--solid-value`) marks the same voxels +∞ in C, so packing (`--pack`) and trilinear
//! resampling treat the solids of both alike; `--obstacle-threshold` and `--sentinel` depend on
//! the density's own samples and are not applied to C. Packing then averages C as it averages
//! the density. What the caller adds after [`open`](fn@crate::open::open) (`--resample` of a
//! lattice, `--upsample`) it adds to both.

use crate::detect::Format;
use crate::error::FormatError;
use crate::lattice::resample_values;
use crate::open::{BoxedSource, MaskSource, OpenOptions};
use crate::plot3d::Kind;
use crate::plot3d::paired::load_node_values;
use crate::raw::{RawFormat, RawReader, decode_samples};
use crate::source::{Dims, MaskGrid, MaskedObstacles, Packed, PlaneSource};
use crate::{vti, vtk_legacy};
use std::path::Path;

/// The scalar C of `--color-by`: for a raw density, `values` is the path of a second raw file
/// read with the density's `--dims/--type/--endian`; for every other input `values` names an
/// array (VTK/`.vti` array, PLOT3D Q variable or function) of the density's file `path`.
/// Unchecked values (NaN is an error: it has no colour), the density's mask applied, packed
/// like the density.
pub fn open_values(
    path: &Path,
    values: &str,
    options: &OpenOptions,
) -> Result<BoxedSource, FormatError> {
    options.validate()?;
    let format = options.format_of(path);
    let array_mask = match &options.mask {
        Some(MaskSource::Array(name)) => Some(name.as_str()),
        _ => None,
    };
    let (base, mask): (MaskGrid, Option<MaskGrid>) = match format {
        Format::Raw => {
            let dims = options.raw_dims(path)?;
            (raw_values(Path::new(values), dims, options)?, None)
        }
        Format::VtkLegacy => {
            let mut keep = vec![values];
            keep.extend(array_mask);
            let grid = vtk_legacy::read_vtk_legacy(path, &keep)?;
            let base = match &grid.curvilinear {
                None => grid.mask(values)?,
                Some([x, y, z]) => {
                    let field = grid.arrays.get(values).ok_or_else(|| FormatError::Parse {
                        path: path.to_path_buf(),
                        location: "POINT_DATA".into(),
                        message: format!(
                            "no point array {values:?}; the file has {:?}",
                            grid.available
                        ),
                    })?;
                    let field: Vec<f64> = field.iter().map(|&v| f64::from(v)).collect();
                    let block = crate::resample::CurvilinearBlock {
                        dims: [grid.dims.nx, grid.dims.ny, grid.dims.nz],
                        x,
                        y,
                        z,
                        iblank: None,
                    };
                    let lattice = match options.resample.lattice {
                        Some(n) => crate::resample::lattice_with(&[block], n),
                        None => crate::resample::default_lattice(&[block]),
                    }
                    .map_err(|e| e.in_file(path))?;
                    let r = crate::resample::resample(
                        &block,
                        &field,
                        &lattice,
                        options.resample.outside,
                    )
                    .map_err(|e| e.in_file(path))?;
                    MaskGrid::new(lattice.dims, r.values)?
                }
            };
            let mask = match array_mask {
                Some(m) if grid.curvilinear.is_none() => Some(grid.mask(m)?),
                _ => None,
            };
            (base, mask)
        }
        Format::Vti => {
            let bytes = crate::input_file::read(path)?;
            let file = vti::VtiFile::parse(&bytes, path)?;
            let mask = array_mask.map(|m| file.mask(m)).transpose()?;
            (file.mask(values)?, mask)
        }
        Format::Plot3d(Kind::Grid) => {
            let nodes = load_node_values(path, &options.plot3d, Some(values), &mut |_| {})?;
            let lv = resample_values(&nodes, &options.resample, &mut |_| {})
                .map_err(|e| e.in_file(path))?;
            (MaskGrid::new(lv.lattice.dims, lv.values)?, None)
        }
        Format::Plot3d(_) => {
            return Err(FormatError::Input {
                path: path.to_path_buf(),
                message: "give the PLOT3D grid file as the input (the values come with --q or --function)".into(),
            });
        }
    };
    let dims = base.dims();
    check_finite(path, values, &base)?;
    let mask: Option<BoxedSource> = match (&options.mask, mask) {
        (_, Some(m)) => Some(Box::new(m)),
        (Some(MaskSource::RawFile { path, sample }), None) => Some(Box::new(RawReader::open(
            path,
            dims,
            RawFormat {
                sample: *sample,
                endian: options.endian,
                obstacle_sentinel: None,
                clamp_negative: false,
            },
        )?)),
        _ => None,
    };
    let masked: BoxedSource = match mask {
        Some(m) => Box::new(MaskedObstacles::new(base, m, options.solid_value)?),
        None => Box::new(base),
    };
    Ok(if options.pack > 1 {
        Box::new(Packed::new(masked, options.pack)?)
    } else {
        masked
    })
}

/// A second raw file of `dims` samples in the density's sample type and byte order, as stored.
fn raw_values(path: &Path, dims: Dims, options: &OpenOptions) -> Result<MaskGrid, FormatError> {
    let bytes = crate::input_file::read(path)?;
    let sample = options.sample;
    let expected = dims.len() as u64 * sample.size() as u64;
    if bytes.len() as u64 != expected {
        return Err(FormatError::Input {
            path: path.to_path_buf(),
            message: format!(
                "--color-by: the file has {} bytes; {}×{}×{} {} samples (the density's --dims and --type) are {expected} bytes",
                bytes.len(),
                dims.nx,
                dims.ny,
                dims.nz,
                sample.name()
            ),
        });
    }
    let mut data = vec![0.0f32; dims.len()];
    decode_samples(
        &bytes,
        RawFormat {
            sample,
            endian: options.endian,
            obstacle_sentinel: None,
            clamp_negative: false,
        },
        &mut data,
    );
    MaskGrid::new(dims, data)
}

/// NaN has no colour: name the first one.
fn check_finite(path: &Path, name: &str, grid: &MaskGrid) -> Result<(), FormatError> {
    let dims = grid.dims();
    if let Some(n) = grid.samples().iter().position(|v| v.is_nan()) {
        let (i, j, k) = (n % dims.nx, (n / dims.nx) % dims.ny, n / dims.plane_len());
        return Err(FormatError::Input {
            path: path.to_path_buf(),
            message: format!(
                "--color-by {name}: NaN at (i={i}, j={j}, k={k}); every value needs a colour"
            ),
        });
    }
    Ok(())
}
