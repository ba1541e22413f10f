//! Read buffers that start on a page boundary.
//!
//! `read()`/`pread()` from the page cache is a kernel copy (`copy_to_user`, `rep movsb`) from
//! page-aligned source pages. Measured on this project's 2-core AMD EPYC machine (512 MiB raw
//! file in the page cache, 32 KiB positioned reads into 16 buffers of 32 KiB each): a
//! destination starting 16 bytes past a page boundary — where the allocator puts every large
//! `Vec` (a 16-byte chunk header in front of an `mmap`ed block) — copies at about 1.2 GB/s,
//! against ≈ 8 GB/s at offsets 0, 48, 64, 112, …, 2032 or 4080 (sys time of the whole pass
//! 417 ms against 65 ms), the store/load address aliasing of the copy loop. The renderer's
//! 512³ end-to-end run spent 48 % of its CPU in that copy. Every buffer that `read` fills
//! directly therefore starts on a 4096-byte boundary.

use bytemuck::Zeroable;
use std::ops::{Deref, DerefMut};

/// Boundary the buffers start on (bytes): a page.
pub const READ_ALIGNMENT: usize = 4096;

/// A zero-initialised buffer of `T` whose first element sits on a [`READ_ALIGNMENT`] boundary
/// (it over-allocates by one page and starts inside). Dereferences to `[T]`.
#[derive(Debug, Clone, Default)]
pub struct AlignedBuffer<T> {
    storage: Vec<T>,
    start: usize,
    len: usize,
}

impl<T: Zeroable + Copy> AlignedBuffer<T> {
    /// `len` zeroed elements, the first on a page boundary.
    ///
    /// `T`'s size must divide [`READ_ALIGNMENT`] (f32, u8, u16, f64, …); otherwise the buffer
    /// is still correct but not aligned.
    pub fn zeroed(len: usize) -> Self {
        let mut buffer = Self {
            storage: Vec::new(),
            start: 0,
            len: 0,
        };
        buffer.resize(len);
        buffer
    }

    /// Make the buffer `len` elements long (reallocating only when it grows past its
    /// capacity; new elements are zero, kept ones keep their values only if no reallocation
    /// happened).
    pub fn resize(&mut self, len: usize) {
        let size = std::mem::size_of::<T>().max(1);
        let pad = READ_ALIGNMENT / size;
        if self.storage.len() < len + pad {
            self.storage = vec![T::zeroed(); len + pad];
            // Only the address is used, never dereferenced: no `unsafe`.
            let address = self.storage.as_ptr() as usize;
            let skip_bytes = (READ_ALIGNMENT - address % READ_ALIGNMENT) % READ_ALIGNMENT;
            self.start = if skip_bytes.is_multiple_of(size) {
                skip_bytes / size
            } else {
                0
            };
        }
        self.len = len;
    }

    /// Elements allocated (the page of padding included): what the buffer holds in memory,
    /// whatever its length.
    pub fn allocated(&self) -> usize {
        self.storage.len()
    }
}

impl<T> Deref for AlignedBuffer<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.storage[self.start..self.start + self.len]
    }
}

impl<T> DerefMut for AlignedBuffer<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.storage[self.start..self.start + self.len]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_start_on_a_page_and_hold_zeros() {
        for len in [0usize, 1, 7, 4096, 131_072, 1 << 20] {
            let b = AlignedBuffer::<f32>::zeroed(len);
            assert_eq!(b.len(), len);
            if len > 0 {
                assert_eq!(b.as_ptr() as usize % READ_ALIGNMENT, 0, "len {len}");
            }
            assert!(b.iter().all(|&x| x == 0.0));
            let u = AlignedBuffer::<u8>::zeroed(len + 3);
            assert_eq!(u.len(), len + 3);
            assert_eq!(u.as_ptr() as usize % READ_ALIGNMENT, 0);
        }
    }

    #[test]
    fn resize_grows_and_shrinks_and_stays_aligned() {
        let mut b = AlignedBuffer::<u8>::zeroed(10);
        b[9] = 7;
        b.resize(5);
        assert_eq!(b.len(), 5);
        b.resize(10);
        assert_eq!(b[9], 7, "within capacity the contents stay");
        b.resize(1 << 16);
        assert_eq!(b.len(), 1 << 16);
        assert_eq!(b.as_ptr() as usize % READ_ALIGNMENT, 0);
        assert!(b.iter().all(|&x| x == 0));
    }
}
