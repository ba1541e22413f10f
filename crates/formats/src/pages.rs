//! Sample storage in fresh anonymous memory, with transparent huge pages asked for.
//!
//! Every 4 KiB page a process writes for the first time costs a page fault, and in this
//! project's VM (2-core AMD EPYC) a fault costs ≈ 3–4.5 µs. A 256³ f32 volume is 64 MiB:
//! 16 384 faults, ≈ 47 ms of CPU just to touch the memory it is read into (measured with a
//! Python `mmap` loop: 47 ms for 4 KiB pages, 8–10 ms with `MADV_HUGEPAGE`, i.e. 32 faults of
//! 2 MiB). [`PageSamples`] maps its storage anonymously (`memmap2::MmapMut::map_anon`, a safe
//! call: nothing else can see anonymous memory) and advises the kernel to back it by huge pages
//! (`MADV_HUGEPAGE`, Linux; where that advice is refused or unknown the pages are ordinary).
//! This is not mapping a file: reading still goes through `read`/`pread`, and no `unsafe` is
//! written in our crates.
//!
//! The mapping starts on a page boundary, so positioned reads can fill it directly (see
//! [`crate::aligned`] for why the destination's alignment matters).

/// Smallest storage worth a mapping of its own (bytes): below this the allocator's pages are
/// already few.
pub const MIN_MAPPED_BYTES: usize = 4 << 20;

/// `len` f32 samples in an anonymous mapping (zeroed by the kernel, page-aligned).
pub struct PageSamples {
    map: memmap2::MmapMut,
    len: usize,
}

impl PageSamples {
    /// `len` zero samples, or `None` when `len` samples are fewer than [`MIN_MAPPED_BYTES`] or
    /// the mapping fails (the caller then uses an ordinary `Vec`).
    pub fn zeroed(len: usize) -> Option<Self> {
        let bytes = len.checked_mul(4)?;
        if bytes < MIN_MAPPED_BYTES {
            return None;
        }
        let map = memmap2::MmapMut::map_anon(bytes).ok()?;
        #[cfg(target_os = "linux")]
        {
            // Only advice: if the kernel has no transparent huge pages, 4 KiB pages it is.
            let _ = map.advise(memmap2::Advice::HugePage);
        }
        Some(Self { map, len })
    }

    /// The samples.
    pub fn as_slice(&self) -> &[f32] {
        // A mapping starts on a page boundary, so the cast's alignment check always passes.
        bytemuck::cast_slice(&self.map[..self.len * 4])
    }

    /// The samples, writable.
    pub fn as_mut_slice(&mut self) -> &mut [f32] {
        bytemuck::cast_slice_mut(&mut self.map[..self.len * 4])
    }
}

/// The samples of a [`crate::Volume`]: an ordinary vector (in-memory and small volumes) or a
/// [`PageSamples`] mapping (large volumes read from a source). Dereferences to `[f32]`.
pub enum Samples {
    /// Samples in an ordinary vector.
    Heap(Vec<f32>),
    /// Samples in an anonymous mapping with huge pages asked for.
    Pages(PageSamples),
}

impl Samples {
    /// `len` zero samples: a mapping when large enough, else a vector.
    pub fn zeroed(len: usize) -> Self {
        match PageSamples::zeroed(len) {
            Some(pages) => Self::Pages(pages),
            None => Self::Heap(vec![0.0; len]),
        }
    }

    /// True when the samples sit in an anonymous mapping (so the first one is page-aligned).
    pub fn is_mapped(&self) -> bool {
        matches!(self, Self::Pages(_))
    }
}

impl std::ops::Deref for Samples {
    type Target = [f32];
    fn deref(&self) -> &[f32] {
        match self {
            Self::Heap(v) => v,
            Self::Pages(p) => p.as_slice(),
        }
    }
}

impl std::ops::DerefMut for Samples {
    fn deref_mut(&mut self) -> &mut [f32] {
        match self {
            Self::Heap(v) => v,
            Self::Pages(p) => p.as_mut_slice(),
        }
    }
}

impl Clone for Samples {
    /// A copy in an ordinary vector.
    fn clone(&self) -> Self {
        Self::Heap(self.to_vec())
    }
}

impl PartialEq for Samples {
    /// The same samples, wherever they are stored.
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl std::fmt::Debug for Samples {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        (**self).fmt(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Large storage is a page-aligned mapping that reads and writes like a vector, compares
    /// and clones by value; small storage stays a vector.
    #[test]
    fn mapped_samples_behave_as_a_vector() {
        let n = MIN_MAPPED_BYTES / 4 + 1000;
        let mut mapped = Samples::zeroed(n);
        assert!(mapped.is_mapped());
        assert_eq!(mapped.len(), n);
        assert_eq!(mapped.as_ptr() as usize % 4096, 0);
        assert!(mapped.iter().all(|&d| d == 0.0));
        for (i, d) in mapped.iter_mut().enumerate() {
            *d = i as f32;
        }
        let heap = Samples::Heap((0..n).map(|i| i as f32).collect());
        assert_eq!(mapped, heap);
        assert_eq!(mapped.clone(), heap);
        assert_eq!(mapped[n - 1], (n - 1) as f32);
        assert!(!Samples::zeroed(10).is_mapped());
        assert_eq!(Samples::zeroed(10).len(), 10);
        assert!(PageSamples::zeroed(usize::MAX).is_none());
    }
}
