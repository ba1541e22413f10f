//! Volumes as sources of k-planes (the report's storage order: i fastest, then j, then k —
//! Ch. 3.2), the in-memory [`Volume`], and adapters that turn masks or thresholds into the
//! report's obstacle marker D = +∞ (Ch. 4) or pack blocks of voxels (Ch. 5.1).
//!
//! Every renderer of the `volume` crate pulls planes through [`PlaneSource::read_plane`] into one
//! reused buffer, so the input side never grows with the number of planes (the renderer's column
//! state is per display unit: see the `volume` crate's `render`).

use crate::error::{BadDensity, FormatError};
use std::path::{Path, PathBuf};

/// Sample counts along i (fastest), j and k (slowest).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Dims {
    /// Samples along i.
    pub nx: usize,
    /// Samples along j.
    pub ny: usize,
    /// Samples along k.
    pub nz: usize,
}

impl Dims {
    /// Checked dimensions: all positive and nx·ny·nz fits in a `usize`.
    pub fn new(nx: usize, ny: usize, nz: usize) -> Result<Self, FormatError> {
        let bad = |reason| FormatError::BadDims { nx, ny, nz, reason };
        if nx == 0 || ny == 0 || nz == 0 {
            return Err(bad("every dimension must be at least 1"));
        }
        nx.checked_mul(ny)
            .and_then(|p| p.checked_mul(nz))
            .ok_or_else(|| bad("nx·ny·nz overflows"))?;
        if nz > u32::MAX as usize - 1 || nx > u32::MAX as usize || ny > u32::MAX as usize {
            return Err(bad("a dimension exceeds 2³² − 2"));
        }
        Ok(Self { nx, ny, nz })
    }

    /// Voxels in one k-plane.
    pub fn plane_len(&self) -> usize {
        self.nx * self.ny
    }

    /// Voxels in the volume.
    pub fn len(&self) -> usize {
        self.nx * self.ny * self.nz
    }

    /// Always false (dimensions are at least 1).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// (nx, ny, nz).
    pub fn tuple(&self) -> (usize, usize, usize) {
        (self.nx, self.ny, self.nz)
    }
}

/// Something that yields k-planes of densities (+∞ = obstacle), in any order.
pub trait PlaneSource {
    /// The volume's dimensions.
    fn dims(&self) -> Dims;
    /// Fill `out` (length nx·ny, i fastest) with plane `k`.
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError>;
    /// The same planes for several threads at once (positioned reads), when the source can
    /// give them: the renderer then lets every core read and render its own depth bricks
    /// (`volume::render::render_source`). None by default.
    fn concurrent(&self) -> Option<&dyn ConcurrentPlanes> {
        None
    }
}

/// A plane source that many threads may read at once, each into its own buffers (a file read
/// with positioned reads), in pieces of planes. The densities and checks are those of the
/// source's [`PlaneSource::read_plane`]; errors name the same voxel.
pub trait ConcurrentPlanes: Sync {
    /// Fill `out` with the `out.len()` samples of plane `k` that start at sample `first`
    /// (natural order, i fastest); `scratch` is the caller's reused byte buffer.
    fn read_part_at(
        &self,
        k: usize,
        first: usize,
        scratch: &mut crate::aligned::AlignedBuffer<u8>,
        out: &mut [f32],
    ) -> Result<(), FormatError>;

    /// [`ConcurrentPlanes::read_part_at`] without the NaN/negative check of [`check_plane`],
    /// for a caller that checks the samples in its own pass over them (the renderer's kernel)
    /// and reads again with `read_part_at` (or plane by plane) to name a bad voxel. Read and
    /// format errors are reported as by `read_part_at`. By default it is `read_part_at`.
    fn read_part_unchecked_at(
        &self,
        k: usize,
        first: usize,
        scratch: &mut crate::aligned::AlignedBuffer<u8>,
        out: &mut [f32],
    ) -> Result<(), FormatError> {
        self.read_part_at(k, first, scratch, out)
    }
}

impl<S: PlaneSource + ?Sized> PlaneSource for &mut S {
    fn dims(&self) -> Dims {
        (**self).dims()
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        (**self).read_plane(k, out)
    }
    fn concurrent(&self) -> Option<&dyn ConcurrentPlanes> {
        (**self).concurrent()
    }
}

impl<S: PlaneSource + ?Sized> PlaneSource for Box<S> {
    fn dims(&self) -> Dims {
        (**self).dims()
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        (**self).read_plane(k, out)
    }
    fn concurrent(&self) -> Option<&dyn ConcurrentPlanes> {
        (**self).concurrent()
    }
}

/// Every plane of `shared` read by all cores (see [`Volume::read_from`]), or None at the first
/// error of any (the caller then reads sequentially for the exact error). The NaN/negative
/// check is the one `read_part_at` does ([`ConcurrentPlanes`]: the source's own checks).
fn read_concurrently(shared: &dyn ConcurrentPlanes, dims: Dims) -> Option<crate::pages::Samples> {
    use rayon::prelude::*;
    let plen = dims.plane_len();
    let mut data = crate::pages::Samples::zeroed(dims.len());
    // In a mapping, plane k starts at k·plen·4 bytes from a page boundary.
    let direct = data.is_mapped() && (plen * 4).is_multiple_of(crate::aligned::READ_ALIGNMENT);
    data.par_chunks_mut(plen).enumerate().try_for_each_init(
        || {
            (
                crate::aligned::AlignedBuffer::<f32>::zeroed(if direct { 0 } else { plen }),
                crate::aligned::AlignedBuffer::<u8>::zeroed(0),
            )
        },
        |(plane, scratch), (k, out)| {
            if direct {
                shared.read_part_at(k, 0, scratch, out).ok()?;
            } else {
                shared.read_part_at(k, 0, scratch, plane).ok()?;
                out.copy_from_slice(plane);
            }
            Some(())
        },
    )?;
    Some(data)
}

/// Reject NaN and negative densities of plane `k`, naming the voxel (i, j, k) and, for files
/// read sample by sample, its byte offset (`bytes = Some((plane_offset, sample_bytes))`).
pub fn check_plane(
    path: &Path,
    dims: Dims,
    k: usize,
    plane: &[f32],
    bytes: Option<(u64, u64)>,
) -> Result<(), FormatError> {
    check_plane_part(path, dims, k, 0, plane, bytes)
}

/// [`check_plane`] for the samples of plane `k` that start at sample `first` (i fastest): the
/// error names the voxel within the whole plane and its byte offset from `bytes`' plane offset.
pub fn check_plane_part(
    path: &Path,
    dims: Dims,
    k: usize,
    first: usize,
    plane: &[f32],
    bytes: Option<(u64, u64)>,
) -> Result<(), FormatError> {
    // Fast path: a branch-free (vectorisable) pass per 4096 samples; `d >= 0` is false for NaN
    // and for negatives.
    if plane
        .chunks(4096)
        .all(|c| c.iter().fold(true, |ok, &d| ok & (d >= 0.0)))
    {
        return Ok(());
    }
    let local = plane
        .iter()
        .position(|&d| d.is_nan() || d < 0.0)
        .unwrap_or(0);
    let value = plane[local];
    let index = first + local;
    Err(FormatError::BadDensity {
        path: path.to_path_buf(),
        i: index % dims.nx,
        j: index / dims.nx,
        k,
        offset: bytes.map(|(base, size)| base + index as u64 * size),
        value,
        kind: if value.is_nan() {
            BadDensity::NaN
        } else {
            BadDensity::Negative
        },
    })
}

/// Replace negative densities (including −∞) by 0; NaN is left for [`check_plane`] to report.
pub fn clamp_negative(plane: &mut [f32]) {
    for d in plane.iter_mut() {
        if *d < 0.0 {
            *d = 0.0;
        }
    }
}

/// In-memory samples must number exactly nx·ny·nz (the error reads as for a `<memory>` file of
/// f32 samples).
fn check_in_memory_len(dims: Dims, data: &[f32]) -> Result<(), FormatError> {
    if data.len() == dims.len() {
        return Ok(());
    }
    Err(FormatError::SizeMismatch {
        path: PathBuf::from("<memory>"),
        expected: dims.len() as u64 * 4,
        actual: data.len() as u64 * 4,
        nx: dims.nx,
        ny: dims.ny,
        nz: dims.nz,
        sample: "f32",
    })
}

/// A whole volume in memory (i fastest), for generated data, VTK files and tests.
#[derive(Debug, Clone, PartialEq)]
pub struct Volume {
    dims: Dims,
    data: crate::pages::Samples,
}

impl Volume {
    /// A volume from its samples; checks the length and that every density is ≥ 0 or +∞.
    pub fn new(dims: Dims, data: Vec<f32>) -> Result<Self, FormatError> {
        check_in_memory_len(dims, &data)?;
        for (k, plane) in data.chunks_exact(dims.plane_len()).enumerate() {
            check_plane(
                Path::new("<memory>"),
                dims,
                k,
                plane,
                Some(((k * dims.plane_len() * 4) as u64, 4)),
            )?;
        }
        Ok(Self {
            dims,
            data: crate::pages::Samples::Heap(data),
        })
    }

    /// Every plane of `source` read into memory (rotated rays need random access). A large
    /// volume is stored in an anonymous mapping with huge pages asked for
    /// ([`crate::pages`]: 32 page faults instead of 16 384 for 64 MiB). Each plane is read into
    /// one page-aligned buffer ([`crate::aligned`]: the kernel's copy into a large `Vec` at the
    /// allocator's 16-byte offset is several times slower) and copied on by the C library's
    /// `memcpy`, which avoids that aliasing itself.
    ///
    /// A source that offers positioned reads ([`PlaneSource::concurrent`], a raw file) is read
    /// by all cores at once: straight into the mapping when every plane starts on a page
    /// boundary, else each plane into a core's own page-aligned buffer; if any plane fails
    /// there, everything is read again plane by plane, so the error is exactly the one the
    /// sequential read reports (the first bad plane in order).
    pub fn read_from(source: &mut dyn PlaneSource) -> Result<Self, FormatError> {
        let dims = source.dims();
        if rayon::current_num_threads() >= 2
            && dims.nz >= 2
            && let Some(shared) = source.concurrent()
            && let Some(data) = read_concurrently(shared, dims)
        {
            return Ok(Self { dims, data });
        }
        let plen = dims.plane_len();
        let mut data = crate::pages::Samples::zeroed(dims.len());
        let mut plane = crate::aligned::AlignedBuffer::<f32>::zeroed(plen);
        for (k, out) in data.chunks_exact_mut(plen).enumerate() {
            source.read_plane(k, &mut plane)?;
            // The same check as [`Volume::new`], on the plane while it is in cache.
            check_plane(
                Path::new("<memory>"),
                dims,
                k,
                &plane,
                Some(((k * plen * 4) as u64, 4)),
            )?;
            out.copy_from_slice(&plane);
        }
        Ok(Self { dims, data })
    }

    /// The dimensions.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// All samples, i fastest.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// D(i, j, k).
    pub fn get(&self, i: usize, j: usize, k: usize) -> f32 {
        self.data[i + self.dims.nx * (j + self.dims.ny * k)]
    }

    /// Plane k.
    pub fn plane(&self, k: usize) -> &[f32] {
        let n = self.dims.plane_len();
        &self.data[k * n..(k + 1) * n]
    }

    /// A [`PlaneSource`] over this volume.
    pub fn planes(&self) -> VolumePlanes<'_> {
        VolumePlanes { volume: self }
    }

    /// Mark every voxel where `solid` is true as an obstacle (D = +∞).
    pub fn mark_obstacles(&mut self, solid: impl Fn(usize, usize, usize) -> bool) {
        let Dims { nx, ny, .. } = self.dims;
        for (n, d) in self.data.iter_mut().enumerate() {
            if solid(n % nx, n / nx % ny, n / (nx * ny)) {
                *d = f32::INFINITY;
            }
        }
    }
}

/// An owned [`Volume`] is a plane source too (for generated and VTK volumes behind
/// [`crate::open::BoxedSource`]).
impl PlaneSource for Volume {
    fn dims(&self) -> Dims {
        self.dims
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        out.copy_from_slice(self.plane(k));
        Ok(())
    }
}

/// Mask samples in memory, unchecked (a mask is not a density: any value may mark solid, see
/// [`MaskedObstacles`]), i fastest.
#[derive(Debug, Clone, PartialEq)]
pub struct MaskGrid {
    dims: Dims,
    data: Vec<f32>,
}

impl MaskGrid {
    /// A mask from its samples; the length must be nx·ny·nz.
    pub fn new(dims: Dims, data: Vec<f32>) -> Result<Self, FormatError> {
        check_in_memory_len(dims, &data)?;
        Ok(Self { dims, data })
    }

    /// The samples, i fastest (as read, unchecked).
    pub fn samples(&self) -> &[f32] {
        &self.data
    }
}

impl PlaneSource for MaskGrid {
    fn dims(&self) -> Dims {
        self.dims
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        let n = self.dims.plane_len();
        out.copy_from_slice(&self.data[k * n..(k + 1) * n]);
        Ok(())
    }
}

/// [`PlaneSource`] borrowing a [`Volume`].
#[derive(Debug, Clone, Copy)]
pub struct VolumePlanes<'a> {
    volume: &'a Volume,
}

impl PlaneSource for VolumePlanes<'_> {
    fn dims(&self) -> Dims {
        self.volume.dims
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        out.copy_from_slice(self.volume.plane(k));
        Ok(())
    }
}

/// Planes `first … first + nz − 1` of a source, seen as a volume of their own (a z-slab: what
/// one rank of a distributed render reads).
pub struct PlaneWindow<'a> {
    inner: &'a mut dyn PlaneSource,
    first: usize,
    dims: Dims,
}

impl<'a> PlaneWindow<'a> {
    /// The planes `planes` of `inner` (which must lie inside it).
    pub fn new(
        inner: &'a mut dyn PlaneSource,
        planes: std::ops::Range<usize>,
    ) -> Result<Self, FormatError> {
        let full = inner.dims();
        if planes.end > full.nz {
            return Err(FormatError::BadDims {
                nx: full.nx,
                ny: full.ny,
                nz: planes.end,
                reason: "a plane window reaches beyond the volume",
            });
        }
        let dims = Dims::new(full.nx, full.ny, planes.len())?;
        Ok(Self {
            inner,
            first: planes.start,
            dims,
        })
    }

    /// The source's plane that is plane 0 of the window.
    pub fn first(&self) -> usize {
        self.first
    }
}

impl PlaneSource for PlaneWindow<'_> {
    fn dims(&self) -> Dims {
        self.dims
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        self.inner.read_plane(self.first + k, out)
    }
}

/// Marks an obstacle (+∞) wherever a second volume, the mask, is non-zero (or equals a given
/// value), plane by plane (`--obstacle mask.raw`).
pub struct MaskedObstacles<D, M> {
    density: D,
    mask: M,
    solid_value: Option<f32>,
    buffer: Vec<f32>,
}

impl<D: PlaneSource, M: PlaneSource> MaskedObstacles<D, M> {
    /// Combine; the dimensions must agree. `solid_value`: `None` = solid where the mask is
    /// non-zero; `Some(v)` = solid where the mask equals `v` (e.g. VTK `vpor` = 0).
    pub fn new(density: D, mask: M, solid_value: Option<f32>) -> Result<Self, FormatError> {
        if density.dims() != mask.dims() {
            return Err(FormatError::DimsDiffer {
                what: "density volume and obstacle mask".into(),
                a: density.dims().tuple(),
                b: mask.dims().tuple(),
            });
        }
        let n = density.dims().plane_len();
        Ok(Self {
            density,
            mask,
            solid_value,
            buffer: vec![0.0; n],
        })
    }
}

impl<D: PlaneSource, M: PlaneSource> PlaneSource for MaskedObstacles<D, M> {
    fn dims(&self) -> Dims {
        self.density.dims()
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        self.density.read_plane(k, out)?;
        self.mask.read_plane(k, &mut self.buffer)?;
        for (d, &m) in out.iter_mut().zip(&self.buffer) {
            let solid = match self.solid_value {
                None => m != 0.0,
                Some(v) => m == v,
            };
            if solid {
                *d = f32::INFINITY;
            }
        }
        Ok(())
    }
}

/// Marks an obstacle wherever D ≥ a threshold (`--obstacle-threshold`).
pub struct ThresholdObstacles<S> {
    inner: S,
    threshold: f32,
}

impl<S: PlaneSource> ThresholdObstacles<S> {
    /// Densities at or above `threshold` become +∞.
    pub fn new(inner: S, threshold: f32) -> Self {
        Self { inner, threshold }
    }
}

impl<S: PlaneSource> PlaneSource for ThresholdObstacles<S> {
    fn dims(&self) -> Dims {
        self.inner.dims()
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        self.inner.read_plane(k, out)?;
        for d in out.iter_mut() {
            if *d >= self.threshold {
                *d = f32::INFINITY;
            }
        }
        Ok(())
    }
}

/// Ch. 5.1 "pack data": each packed cube holds the average density of a p×p×p block (blocks at
/// the far edges average only the voxels they have). A block containing an obstacle voxel
/// averages to +∞, so it is an obstacle. Reads p source planes per packed plane.
pub struct Packed<S> {
    inner: S,
    factor: usize,
    dims: Dims,
    buffer: Vec<f32>,
    sums: Vec<f64>,
}

impl<S: PlaneSource> Packed<S> {
    /// Pack by `factor` ≥ 1 along all three axes.
    pub fn new(inner: S, factor: usize) -> Result<Self, FormatError> {
        let d = inner.dims();
        let factor = factor.max(1);
        let dims = Dims::new(
            d.nx.div_ceil(factor),
            d.ny.div_ceil(factor),
            d.nz.div_ceil(factor),
        )?;
        Ok(Self {
            buffer: vec![0.0; d.plane_len()],
            sums: vec![0.0; dims.plane_len()],
            inner,
            factor,
            dims,
        })
    }
}

impl<S: PlaneSource> PlaneSource for Packed<S> {
    fn dims(&self) -> Dims {
        self.dims
    }
    fn read_plane(&mut self, k: usize, out: &mut [f32]) -> Result<(), FormatError> {
        let src = self.inner.dims();
        let p = self.factor;
        self.sums.iter_mut().for_each(|s| *s = 0.0);
        let k0 = k * p;
        let k1 = (k0 + p).min(src.nz);
        for ks in k0..k1 {
            self.inner.read_plane(ks, &mut self.buffer)?;
            for (j, row) in self.buffer.chunks_exact(src.nx).enumerate() {
                let out_row = &mut self.sums[(j / p) * self.dims.nx..][..self.dims.nx];
                for (i, &d) in row.iter().enumerate() {
                    out_row[i / p] += d as f64;
                }
            }
        }
        for (n, (o, &s)) in out.iter_mut().zip(&self.sums).enumerate() {
            let (bi, bj) = (n % self.dims.nx, n / self.dims.nx);
            let cx = (src.nx - bi * p).min(p);
            let cy = (src.ny - bj * p).min(p);
            let count = cx * cy * (k1 - k0);
            *o = (s / count as f64) as f32;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A raw file loads by all cores into exactly the sequential read's data, and a bad file
    /// fails with exactly the sequential read's error: the first bad plane in order (a NaN
    /// behind a negative, planes far apart), and a file cut short after it was opened (so the
    /// concurrent reads fail and the plane-by-plane read names the error). Three sizes: a small
    /// volume (an ordinary vector), and two large enough for a huge-page mapping
    /// ([`crate::pages`]), one whose planes are whole pages (read straight into the mapping),
    /// one whose planes are not (read through a page-aligned buffer).
    #[test]
    fn concurrent_loads_equal_the_sequential_read_and_its_first_error() {
        use crate::raw::{RawFormat, RawReader};
        let dir = std::env::temp_dir().join(format!("volume-source-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (nx, ny, nz) in [(37, 29, 41), (128, 128, 70), (100, 100, 110)] {
            let dims = Dims::new(nx, ny, nz).unwrap();
            let mapped = dims.len() * 4 >= crate::pages::MIN_MAPPED_BYTES;
            assert_eq!(
                crate::pages::Samples::zeroed(dims.len()).is_mapped(),
                mapped
            );
            let good: Vec<f32> = (0..dims.len()).map(|i| (i % 97) as f32 * 0.25).collect();
            // Write `data` as `name`, open it, cut `cut` bytes off its end, and load it on
            // `threads` threads (one thread: `read_from` takes the plane-by-plane loop).
            let load = |name: &str, data: &[f32], cut: u64, threads: usize| {
                let bytes: Vec<u8> = data.iter().flat_map(|d| d.to_le_bytes()).collect();
                // The same path for both thread counts (rewritten each time): errors name it.
                let path = dir.join(name);
                std::fs::write(&path, &bytes).unwrap();
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                pool.install(|| {
                    let mut reader = RawReader::open(&path, dims, RawFormat::default()).unwrap();
                    assert!(reader.concurrent().is_some());
                    let file = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
                    file.set_len(bytes.len() as u64 - cut).unwrap();
                    Volume::read_from(&mut reader)
                })
            };
            let (a, b) = (load("good.raw", &good, 0, 1), load("good.raw", &good, 0, 3));
            let (a, b) = (a.unwrap(), b.unwrap());
            assert_eq!(a.data(), &good[..]);
            assert_eq!(b.data(), &good[..]);
            assert_eq!(a, Volume::new(dims, good.clone()).unwrap());
            let mut bad = good.clone();
            bad[3 + nx * (4 + ny * 35)] = f32::NAN;
            bad[1 + nx * (2 + ny * 12)] = -1.0;
            let (a, b) = (load("bad.raw", &bad, 0, 1), load("bad.raw", &bad, 0, 3));
            let (a, b) = (a.unwrap_err().to_string(), b.unwrap_err().to_string());
            assert_eq!(a, b);
            assert!(b.contains("negative"), "{b}");
            let (a, b) = (
                load("short.raw", &good, 400, 1),
                load("short.raw", &good, 400, 3),
            );
            let (a, b) = (a.unwrap_err().to_string(), b.unwrap_err().to_string());
            assert_eq!(a, b);
            assert!(b.contains(&format!("truncated: plane k={}", nz - 1)), "{b}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn dims_are_checked() {
        assert!(Dims::new(0, 1, 1).is_err());
        assert!(Dims::new(usize::MAX, 2, 1).is_err());
        assert_eq!(Dims::new(3, 4, 5).unwrap().len(), 60);
    }

    #[test]
    fn bad_densities_name_the_voxel() {
        let d = Dims::new(2, 2, 2).unwrap();
        let mut v = vec![0.0f32; 8];
        v[5] = f32::NAN;
        match Volume::new(d, v.clone()) {
            Err(FormatError::BadDensity {
                i,
                j,
                k,
                kind,
                offset,
                ..
            }) => {
                assert_eq!(
                    (i, j, k, kind, offset),
                    (1, 0, 1, BadDensity::NaN, Some(20))
                );
            }
            other => panic!("{other:?}"),
        }
        v[5] = -1.0;
        let e = Volume::new(d, v.clone()).unwrap_err().to_string();
        assert!(
            e.contains("(i=1, j=0, k=1)") && e.contains("negative"),
            "{e}"
        );
        v[5] = f32::INFINITY;
        assert!(Volume::new(d, v).is_ok());
    }

    #[test]
    fn packing_averages_blocks_and_edges() {
        let d = Dims::new(3, 2, 3).unwrap();
        let data: Vec<f32> = (0..18).map(|x| x as f32).collect();
        let v = Volume::new(d, data).unwrap();
        let mut p = Packed::new(v.planes(), 2).unwrap();
        assert_eq!(p.dims().tuple(), (2, 1, 2));
        let mut out = vec![0.0; 2];
        p.read_plane(0, &mut out).unwrap();
        // block (0,0,0): i 0..2, j 0..2, k 0..2 → values 0,1,3,4,6,7,9,10 → mean 5
        assert_eq!(out[0], 5.0);
        // block (1,0,0): i = 2 only → 2,5,8,11 → 6.5
        assert_eq!(out[1], 6.5);
        p.read_plane(1, &mut out).unwrap();
        // k = 2 only: 12,13,15,16 → 14
        assert_eq!(out[0], 14.0);
    }

    #[test]
    fn masks_and_thresholds_mark_obstacles() {
        let d = Dims::new(2, 1, 1).unwrap();
        let v = Volume::new(d, vec![1.0, 9.0]).unwrap();
        let m = Volume::new(d, vec![0.0, 1.0]).unwrap();
        let mut out = vec![0.0; 2];
        MaskedObstacles::new(v.planes(), m.planes(), None)
            .unwrap()
            .read_plane(0, &mut out)
            .unwrap();
        assert_eq!(out, vec![1.0, f32::INFINITY]);
        MaskedObstacles::new(v.planes(), m.planes(), Some(0.0))
            .unwrap()
            .read_plane(0, &mut out)
            .unwrap();
        assert_eq!(out, vec![f32::INFINITY, 9.0]);
        ThresholdObstacles::new(v.planes(), 5.0)
            .read_plane(0, &mut out)
            .unwrap();
        assert_eq!(out, vec![1.0, f32::INFINITY]);
    }
}
