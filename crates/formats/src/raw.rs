//! The report's raw volume file, streamed: D(i, j, k) with i fastest, then j, then k (Ch. 3.2,
//! "D(i,j,k) precedes D(i₁,j₁,k₁) if (k,j,i) is lexicographically less"), no header.
//!
//! Samples are f32 (default; A14), u8 or u16, little- or big-endian. A [`RawReader`] holds one
//! plane of bytes and converts it into the caller's f32 plane, so memory is O(nx·ny) however
//! many planes there are. The file length is checked against the dimensions when it is opened;
//! every plane is checked for NaN and negative values, naming the voxel and byte offset.
//! Obstacles: +∞ in f32 data, or any sample equal to the configured sentinel (for u8/u16 data
//! there is no ∞, so a sentinel such as 255 or 65535 marks solid voxels).

use crate::error::FormatError;
use crate::source::{ConcurrentPlanes, Dims, PlaneSource, check_plane, check_plane_part};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};

/// Sample type of a raw file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SampleType {
    /// IEEE-754 binary32.
    #[default]
    F32,
    /// Unsigned byte.
    U8,
    /// Unsigned 16-bit integer (the report's 2 bytes per voxel, Ch. 5.3).
    U16,
}

impl SampleType {
    /// Bytes per sample.
    pub fn size(self) -> usize {
        match self {
            SampleType::F32 => 4,
            SampleType::U8 => 1,
            SampleType::U16 => 2,
        }
    }

    /// Lower-case name (`f32`, `u8`, `u16`).
    pub fn name(self) -> &'static str {
        match self {
            SampleType::F32 => "f32",
            SampleType::U8 => "u8",
            SampleType::U16 => "u16",
        }
    }
}

/// Byte order of multi-byte samples (the one enum of every reader, [`crate::samples::Endian`]).
pub use crate::samples::Endian;

/// How to read a raw file.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RawFormat {
    /// Sample type.
    pub sample: SampleType,
    /// Byte order.
    pub endian: Endian,
    /// A sample value (after conversion to f32) that marks an obstacle voxel, besides +∞.
    pub obstacle_sentinel: Option<f32>,
    /// Read negative densities as 0 instead of failing (CFD output carries round-off such as
    /// −5·10⁻¹⁶); NaN is always an error.
    pub clamp_negative: bool,
}

/// Streaming reader of a raw volume from any seekable byte source.
pub struct RawReader<R> {
    inner: R,
    path: PathBuf,
    dims: Dims,
    format: RawFormat,
    bytes: crate::aligned::AlignedBuffer<u8>,
    /// Byte position of `inner` (to skip needless seeks when planes come in order).
    position: u64,
    /// A second handle on the file for positioned reads from several threads
    /// ([`ConcurrentPlanes`]); None for other byte sources.
    positioned: Option<PositionedRaw>,
}

/// A raw file read by positioned reads (`pread`), so that several threads can each read their
/// own planes: the [`ConcurrentPlanes`] side of a [`RawReader`] opened on a file.
pub struct PositionedRaw {
    file: File,
    path: PathBuf,
    dims: Dims,
    format: RawFormat,
    plane_bytes: usize,
}

impl RawReader<BufReader<File>> {
    /// Open a file and check its length against `dims` and the sample size.
    pub fn open(path: &Path, dims: Dims, format: RawFormat) -> Result<Self, FormatError> {
        let file = crate::input_file::open(path)?;
        let len = file.metadata().map_err(|e| FormatError::io(path, e))?.len();
        let second = file.try_clone().ok();
        let mut reader = Self::with_length(BufReader::new(file), len, path, dims, format)?;
        reader.positioned = second.map(|file| PositionedRaw {
            file,
            path: path.to_path_buf(),
            dims,
            format,
            plane_bytes: reader.bytes.len(),
        });
        Ok(reader)
    }
}

impl<R: Read + Seek> RawReader<R> {
    /// A reader over `inner`, which holds `len` bytes; `path` names it in errors.
    pub fn with_length(
        inner: R,
        len: u64,
        path: &Path,
        dims: Dims,
        format: RawFormat,
    ) -> Result<Self, FormatError> {
        check_length(len, path, dims, format)?;
        Ok(Self {
            inner,
            path: path.to_path_buf(),
            dims,
            format,
            bytes: crate::aligned::AlignedBuffer::zeroed(dims.plane_len() * format.sample.size()),
            position: 0,
            positioned: None,
        })
    }

    /// Bytes of one plane (the size of the reused buffer).
    pub fn plane_bytes(&self) -> usize {
        self.bytes.len()
    }
}

/// A raw volume of `len` bytes must hold exactly the samples of `dims` in `format`.
pub(crate) fn check_length(
    len: u64,
    path: &Path,
    dims: Dims,
    format: RawFormat,
) -> Result<(), FormatError> {
    let expected = (dims.len() as u64)
        .checked_mul(format.sample.size() as u64)
        .ok_or(FormatError::BadDims {
            nx: dims.nx,
            ny: dims.ny,
            nz: dims.nz,
            reason: "the byte count of the samples overflows 64 bits",
        })?;
    if len != expected {
        return Err(FormatError::SizeMismatch {
            path: path.to_path_buf(),
            expected,
            actual: len,
            nx: dims.nx,
            ny: dims.ny,
            nz: dims.nz,
            sample: format.sample.name(),
        });
    }
    Ok(())
}

impl<R: Read + Seek> PlaneSource for RawReader<R> {
    fn dims(&self) -> Dims {
        self.dims
    }

    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        let offset = k as u64 * self.bytes.len() as u64;
        if offset != self.position {
            self.inner
                .seek(SeekFrom::Start(offset))
                .map_err(|e| FormatError::io(&self.path, e))?;
            self.position = offset;
        }
        let plain = is_plain_f32(self.format) && out.len() * 4 == self.bytes.len();
        let target: &mut [u8] = if plain {
            bytemuck::cast_slice_mut(out)
        } else {
            &mut self.bytes
        };
        let inner = &mut self.inner;
        fill(&self.path, k, offset, target, |buf, _| inner.read(buf))?;
        self.position = offset + self.bytes.len() as u64;
        if plain {
            finish_plain_f32(&self.path, self.dims, self.format, k, offset, out)
        } else {
            convert_plane(&self.path, self.dims, self.format, k, &self.bytes, out)
        }
    }

    fn concurrent(&self) -> Option<&dyn ConcurrentPlanes> {
        self.positioned.as_ref().map(|p| p as &dyn ConcurrentPlanes)
    }
}

impl ConcurrentPlanes for PositionedRaw {
    /// Part of plane `k` by positioned reads of the second file handle (the same bytes, checks
    /// and errors as [`PlaneSource::read_plane`]).
    fn read_part_at(
        &self,
        k: usize,
        first: usize,
        scratch: &mut crate::aligned::AlignedBuffer<u8>,
        out: &mut [f32],
    ) -> Result<(), FormatError> {
        self.read_part_unchecked_at(k, first, scratch, out)?;
        check_raw_part(&self.path, self.dims, self.format, k, first, out)
    }

    /// [`ConcurrentPlanes::read_part_at`] without the NaN/negative check: the bytes read, put in
    /// machine order or converted.
    fn read_part_unchecked_at(
        &self,
        k: usize,
        first: usize,
        scratch: &mut crate::aligned::AlignedBuffer<u8>,
        out: &mut [f32],
    ) -> Result<(), FormatError> {
        let size = self.format.sample.size();
        let plane_offset = k as u64 * self.plane_bytes as u64;
        let offset = plane_offset + (first * size) as u64;
        let n = out.len();
        if first + n > self.dims.plane_len() {
            return Err(FormatError::Truncated {
                path: self.path.clone(),
                k,
                offset,
                needed: ((first + n - self.dims.plane_len()) * size) as u64,
            });
        }
        let target: &mut [u8] = if is_plain_f32(self.format) {
            bytemuck::cast_slice_mut(out)
        } else {
            scratch.resize(n * size);
            &mut scratch[..]
        };
        fill(&self.path, k, offset, target, |buf, at| {
            self.file.read_at(buf, offset + at as u64)
        })?;
        if is_plain_f32(self.format) {
            to_native_f32(self.format.endian, out);
        } else {
            convert_samples(self.format, scratch, out);
        }
        Ok(())
    }
}

/// The NaN/negative check of the samples of plane `k` from sample `first` of a raw volume,
/// naming the voxel and its byte offset in the raw bytes.
pub(crate) fn check_raw_part(
    path: &Path,
    dims: Dims,
    format: RawFormat,
    k: usize,
    first: usize,
    out: &[f32],
) -> Result<(), FormatError> {
    let size = format.sample.size() as u64;
    let plane_offset = k as u64 * dims.plane_len() as u64 * size;
    check_plane_part(path, dims, k, first, out, Some((plane_offset, size)))
}

/// Fill `target` (plane `k`, starting at byte `offset`) with `read(rest, bytes_so_far)`,
/// retrying interrupted reads; a short file is [`FormatError::Truncated`].
fn fill(
    path: &Path,
    k: usize,
    offset: u64,
    target: &mut [u8],
    mut read: impl FnMut(&mut [u8], usize) -> std::io::Result<usize>,
) -> Result<(), FormatError> {
    let mut filled = 0;
    while filled < target.len() {
        match read(&mut target[filled..], filled) {
            Ok(0) => {
                return Err(FormatError::Truncated {
                    path: path.to_path_buf(),
                    k,
                    offset,
                    needed: (target.len() - filled) as u64,
                });
            }
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(FormatError::io(path, e)),
        }
    }
    Ok(())
}

/// f32 samples without sentinel or clamping: read straight into the f32 plane's bytes.
pub(crate) fn is_plain_f32(format: RawFormat) -> bool {
    format.sample == SampleType::F32 && format.obstacle_sentinel.is_none() && !format.clamp_negative
}

/// A plain f32 plane read as bytes into `out`: put the bytes in the machine's order, then the
/// NaN/negative check while the plane is still in cache.
fn finish_plain_f32(
    path: &Path,
    dims: Dims,
    format: RawFormat,
    k: usize,
    offset: u64,
    out: &mut [f32],
) -> Result<(), FormatError> {
    to_native_f32(format.endian, out);
    check_plane(path, dims, k, out, Some((offset, 4)))
}

/// f32 samples read as bytes of `endian` order into `out`, put in the machine's order.
pub(crate) fn to_native_f32(endian: Endian, out: &mut [f32]) {
    let native = if cfg!(target_endian = "little") {
        Endian::Little
    } else {
        Endian::Big
    };
    if endian != native {
        for d in out.iter_mut() {
            *d = f32::from_bits(d.to_bits().swap_bytes());
        }
    }
}

/// Decode samples, sentinel → +∞, optional clamp (everything but the check).
pub(crate) fn convert_samples(format: RawFormat, bytes: &[u8], out: &mut [f32]) {
    decode_samples(bytes, format, out);
    if let Some(s) = format.obstacle_sentinel {
        for d in out.iter_mut() {
            if *d == s {
                *d = f32::INFINITY;
            }
        }
    }
    if format.clamp_negative {
        crate::source::clamp_negative(out);
    }
}

/// Bytes of plane `k` → densities: decode, sentinel → +∞, optional clamp, NaN/negative check
/// naming the voxel and its byte offset.
fn convert_plane(
    path: &Path,
    dims: Dims,
    format: RawFormat,
    k: usize,
    bytes: &[u8],
    out: &mut [f32],
) -> Result<(), FormatError> {
    let size = format.sample.size() as u64;
    let offset = k as u64 * bytes.len() as u64;
    convert_samples(format, bytes, out);
    check_plane(path, dims, k, out, Some((offset, size)))
}

/// Convert raw sample bytes into f32 (`out.len()` samples). The reader then maps sentinels to +∞
/// before the NaN/negative check, so a negative sentinel such as −1 is allowed.
pub fn decode_samples(bytes: &[u8], format: RawFormat, out: &mut [f32]) {
    match (format.sample, format.endian) {
        (SampleType::F32, Endian::Little) => {
            for (o, b) in out.iter_mut().zip(bytes.chunks_exact(4)) {
                *o = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            }
        }
        (SampleType::F32, Endian::Big) => {
            for (o, b) in out.iter_mut().zip(bytes.chunks_exact(4)) {
                *o = f32::from_be_bytes([b[0], b[1], b[2], b[3]]);
            }
        }
        (SampleType::U16, Endian::Little) => {
            for (o, b) in out.iter_mut().zip(bytes.chunks_exact(2)) {
                *o = u16::from_le_bytes([b[0], b[1]]) as f32;
            }
        }
        (SampleType::U16, Endian::Big) => {
            for (o, b) in out.iter_mut().zip(bytes.chunks_exact(2)) {
                *o = u16::from_be_bytes([b[0], b[1]]) as f32;
            }
        }
        (SampleType::U8, _) => {
            for (o, &b) in out.iter_mut().zip(bytes) {
                *o = b as f32;
            }
        }
    }
}

/// Read a whole raw file into memory (small volumes, masks, tests).
pub fn read_volume(
    path: &Path,
    dims: Dims,
    format: RawFormat,
) -> Result<crate::source::Volume, FormatError> {
    let mut reader = RawReader::open(path, dims, format)?;
    crate::source::Volume::read_from(&mut reader)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    fn reader(
        bytes: Vec<u8>,
        dims: Dims,
        format: RawFormat,
    ) -> Result<RawReader<Cursor<Vec<u8>>>, FormatError> {
        let len = bytes.len() as u64;
        RawReader::with_length(Cursor::new(bytes), len, Path::new("t.raw"), dims, format)
    }

    #[test]
    fn reads_all_types_and_orders() {
        let dims = Dims::new(2, 1, 2).unwrap();
        let vals = [0.5f32, 1.0, 2.0, 300.0];
        let mut out = vec![0.0; 2];
        let le: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
        let be: Vec<u8> = vals.iter().flat_map(|v| v.to_be_bytes()).collect();
        let mut r = reader(le, dims, RawFormat::default()).unwrap();
        r.read_plane(1, &mut out).unwrap();
        assert_eq!(out, vec![2.0, 300.0]);
        r.read_plane(0, &mut out).unwrap();
        assert_eq!(out, vec![0.5, 1.0]);
        let fmt = RawFormat {
            endian: Endian::Big,
            ..Default::default()
        };
        let mut r = reader(be, dims, fmt).unwrap();
        r.read_plane(1, &mut out).unwrap();
        assert_eq!(out, vec![2.0, 300.0]);
        let u16s: Vec<u8> = [1u16, 2, 65535, 7]
            .iter()
            .flat_map(|v| v.to_be_bytes())
            .collect();
        let fmt = RawFormat {
            sample: SampleType::U16,
            endian: Endian::Big,
            obstacle_sentinel: Some(65535.0),
            ..Default::default()
        };
        let mut r = reader(u16s, dims, fmt).unwrap();
        r.read_plane(1, &mut out).unwrap();
        assert_eq!(out, vec![f32::INFINITY, 7.0]);
        let fmt = RawFormat {
            sample: SampleType::U8,
            ..Default::default()
        };
        let mut r = reader(vec![1, 2, 3, 255], dims, fmt).unwrap();
        r.read_plane(1, &mut out).unwrap();
        assert_eq!(out, vec![3.0, 255.0]);
    }

    #[test]
    fn wrong_length_is_reported_with_both_sizes() {
        let dims = Dims::new(4, 4, 4).unwrap();
        let e = reader(vec![0; 100], dims, RawFormat::default())
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("100 bytes") && e.contains("256 bytes") && e.contains("4×4×4"),
            "{e}"
        );
        let e = reader(Vec::new(), dims, RawFormat::default())
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("the file is empty") && e.contains("256 bytes"),
            "{e}"
        );
    }

    #[test]
    fn truncation_after_open_is_reported() {
        // Claim a longer length than the data really has (a file shrinking under us).
        let dims = Dims::new(2, 2, 2).unwrap();
        let mut r = RawReader::with_length(
            Cursor::new(vec![0u8; 20]),
            32,
            Path::new("t.raw"),
            dims,
            RawFormat::default(),
        )
        .unwrap();
        let mut out = vec![0.0; 4];
        r.read_plane(0, &mut out).unwrap();
        let e = r.read_plane(1, &mut out).unwrap_err();
        assert!(
            matches!(
                e,
                FormatError::Truncated {
                    k: 1,
                    offset: 16,
                    needed: 12,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn nan_and_negative_are_errors_with_position() {
        let dims = Dims::new(2, 2, 1).unwrap();
        let vals = [0.0f32, 1.0, -2.0, 1.0];
        let bytes: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
        let mut r = reader(bytes, dims, RawFormat::default()).unwrap();
        let e = r.read_plane(0, &mut [0.0; 4]).unwrap_err().to_string();
        assert!(
            e.contains("(i=0, j=1, k=0)") && e.contains("byte offset 8"),
            "{e}"
        );
    }

    #[test]
    fn negative_sentinel_and_clamping() {
        let dims = Dims::new(3, 1, 1).unwrap();
        let vals = [-1.0f32, -5e-16, 2.0];
        let bytes: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
        let fmt = RawFormat {
            obstacle_sentinel: Some(-1.0),
            ..Default::default()
        };
        let mut out = vec![0.0; 3];
        let e = reader(bytes.clone(), dims, fmt)
            .unwrap()
            .read_plane(0, &mut out)
            .unwrap_err();
        assert!(matches!(e, FormatError::BadDensity { i: 1, .. }), "{e}");
        let fmt = RawFormat {
            clamp_negative: true,
            ..fmt
        };
        reader(bytes, dims, fmt)
            .unwrap()
            .read_plane(0, &mut out)
            .unwrap();
        assert_eq!(out, vec![f32::INFINITY, 0.0, 2.0]);
    }

    #[test]
    fn byte_count_overflow_is_an_error() {
        // 2³¹ · 2³¹ · 1 f32 samples: the byte count 2⁶⁴ used to wrap to 0 and pass the size
        // check of an empty file.
        let dims = Dims::new(1 << 31, 1 << 31, 1).unwrap();
        let e = reader(Vec::new(), dims, RawFormat::default())
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("overflows 64 bits"), "{e}");
    }

    #[test]
    fn memory_does_not_grow_with_nz() {
        // A tall thin volume: 4×3×100000 f32 (4.8 MB). The reader's buffer is one plane.
        let dims = Dims::new(4, 3, 100_000).unwrap();
        let bytes = vec![0u8; dims.len() * 4];
        let mut r = reader(bytes, dims, RawFormat::default()).unwrap();
        assert_eq!(r.plane_bytes(), 48);
        let allocated = r.bytes.allocated();
        assert!(
            allocated <= 48 + crate::aligned::READ_ALIGNMENT,
            "{allocated}"
        );
        let mut out = vec![0.0; 12];
        for k in 0..dims.nz {
            r.read_plane(k, &mut out).unwrap();
        }
        // after every plane: still one plane's buffer, never reallocated larger
        assert_eq!(r.plane_bytes(), 48);
        assert_eq!(r.bytes.allocated(), allocated);
    }
}
