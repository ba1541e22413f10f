//! [`RawSlice`]: the report's raw samples held in memory by someone else (a numpy array of the
//! Python package, a memory map), read plane by plane without copying the whole volume. It is
//! a raw file that is already in memory: the same sample types and byte orders, the same
//! sentinel, clamping and NaN/negative checks, and the same errors (the voxel and its byte
//! offset, with `path` naming the buffer) as [`crate::raw::RawReader`], and, like a raw file,
//! it lets every core read its own planes ([`ConcurrentPlanes`]).

use std::path::{Path, PathBuf};

use crate::aligned::AlignedBuffer;
use crate::error::FormatError;
use crate::raw::{RawFormat, check_raw_part, convert_samples, is_plain_f32, to_native_f32};
use crate::source::{ConcurrentPlanes, Dims, PlaneSource};

/// Raw samples (D(i, j, k), i fastest, then j, then k) borrowed from memory.
pub struct RawSlice<'a> {
    bytes: &'a [u8],
    path: PathBuf,
    dims: Dims,
    format: RawFormat,
}

impl<'a> RawSlice<'a> {
    /// The `bytes` of a `dims` volume of `format` samples; `path` names the buffer in errors
    /// (e.g. `<array>`). The length is checked as a raw file's is.
    pub fn new(
        bytes: &'a [u8],
        path: &Path,
        dims: Dims,
        format: RawFormat,
    ) -> Result<Self, FormatError> {
        crate::raw::check_length(bytes.len() as u64, path, dims, format)?;
        Ok(Self {
            bytes,
            path: path.to_path_buf(),
            dims,
            format,
        })
    }

    /// The borrowed bytes (the caller's buffer itself, not a copy).
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }
}

impl PlaneSource for RawSlice<'_> {
    fn dims(&self) -> Dims {
        self.dims
    }

    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        let mut scratch = AlignedBuffer::zeroed(0);
        self.read_part_at(k, 0, &mut scratch, out)
    }

    fn concurrent(&self) -> Option<&dyn ConcurrentPlanes> {
        Some(self)
    }
}

impl ConcurrentPlanes for RawSlice<'_> {
    /// Part of plane `k`: converted and checked as [`crate::raw::RawReader`] converts and
    /// checks a file's bytes.
    fn read_part_at(
        &self,
        k: usize,
        first: usize,
        scratch: &mut AlignedBuffer<u8>,
        out: &mut [f32],
    ) -> Result<(), FormatError> {
        self.read_part_unchecked_at(k, first, scratch, out)?;
        check_raw_part(&self.path, self.dims, self.format, k, first, out)
    }

    /// [`ConcurrentPlanes::read_part_at`] without the NaN/negative check.
    fn read_part_unchecked_at(
        &self,
        k: usize,
        first: usize,
        _scratch: &mut AlignedBuffer<u8>,
        out: &mut [f32],
    ) -> Result<(), FormatError> {
        let size = self.format.sample.size();
        let plane_len = self.dims.plane_len();
        let offset = ((k * plane_len + first) * size) as u64;
        let n = out.len();
        if k >= self.dims.nz || first + n > plane_len {
            return Err(FormatError::Truncated {
                path: self.path.clone(),
                k,
                offset,
                needed: (n * size) as u64,
            });
        }
        let start = (k * plane_len + first) * size;
        let bytes = &self.bytes[start..start + n * size];
        if is_plain_f32(self.format) {
            bytemuck::cast_slice_mut::<f32, u8>(out).copy_from_slice(bytes);
            to_native_f32(self.format.endian, out);
        } else {
            convert_samples(self.format, bytes, out);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raw::{RawReader, SampleType};
    use crate::samples::Endian;

    fn read_all(source: &mut dyn PlaneSource) -> Result<Vec<f32>, FormatError> {
        let dims = source.dims();
        let mut all = vec![0.0; dims.len()];
        for (k, plane) in all.chunks_mut(dims.plane_len()).enumerate() {
            source.read_plane(k, plane)?;
        }
        Ok(all)
    }

    fn formats() -> Vec<RawFormat> {
        let mut all = Vec::new();
        for sample in [SampleType::F32, SampleType::U8, SampleType::U16] {
            for endian in [Endian::Little, Endian::Big] {
                for (obstacle_sentinel, clamp_negative) in [(None, false), (Some(7.0), true)] {
                    all.push(RawFormat {
                        sample,
                        endian,
                        obstacle_sentinel,
                        clamp_negative,
                    });
                }
            }
        }
        all
    }

    #[test]
    fn a_slice_reads_as_the_same_bytes_in_a_file() {
        let dims = Dims::new(5, 3, 4).unwrap();
        let path = Path::new("<array>");
        for format in formats() {
            let bytes: Vec<u8> = (0..dims.len() * format.sample.size())
                .map(|n| (n * 37 % 61) as u8)
                .collect();
            let cursor = std::io::Cursor::new(bytes.clone());
            let mut file =
                RawReader::with_length(cursor, bytes.len() as u64, path, dims, format).unwrap();
            let mut slice = RawSlice::new(&bytes, path, dims, format).unwrap();
            let expected = read_all(&mut file);
            let got = read_all(&mut slice);
            match (expected, got) {
                (Ok(e), Ok(g)) => assert_eq!(
                    e.iter().map(|d| d.to_bits()).collect::<Vec<_>>(),
                    g.iter().map(|d| d.to_bits()).collect::<Vec<_>>(),
                    "{format:?}"
                ),
                (Err(e), Err(g)) => assert_eq!(e.to_string(), g.to_string(), "{format:?}"),
                (e, g) => panic!("{format:?}: file {e:?}, slice {g:?}"),
            }
            assert!(std::ptr::eq(slice.bytes(), bytes.as_slice()));
        }
    }

    #[test]
    fn bad_samples_and_lengths_are_named_as_in_a_file() {
        let dims = Dims::new(2, 2, 2).unwrap();
        let mut data = [1.0f32; 8];
        data[6] = f32::NAN;
        let bytes: &[u8] = bytemuck::cast_slice(&data);
        let path = Path::new("<array>");
        let mut slice = RawSlice::new(bytes, path, dims, RawFormat::default()).unwrap();
        let e = read_all(&mut slice).unwrap_err().to_string();
        assert!(
            e.contains("<array>") && e.contains("(i=0, j=1, k=1), byte offset 24"),
            "{e}"
        );
        let short = RawSlice::new(&bytes[..28], path, dims, RawFormat::default());
        assert!(matches!(short, Err(FormatError::SizeMismatch { .. })));
    }
}
