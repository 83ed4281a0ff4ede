//! Large parameter and optimizer-state arrays, in memory that Linux may back with 2 MB
//! transparent huge pages.
//!
//! The update streams about 28 MB per step at the paper's sizes (five networks and the Adam
//! moments), more than the core's TLB covers with 4 kB pages; with huge pages the update runs a
//! few per cent faster (measured; see the crate README). Linux grants huge pages to anonymous
//! memory only where the program asks (`madvise(MADV_HUGEPAGE)`, the `madvise` mode most
//! distributions ship), so arrays of at least [`Buffer::MIN_MAPPED_BYTES`] are allocated as their
//! own anonymous mapping aligned to 2 MB and advised so. Smaller arrays, other systems, and any
//! failure of the mapping fall back to an ordinary `Vec`. The contents never depend on where the
//! array lives.

use std::fmt;
use std::ops::{Deref, DerefMut};

use faer::traits::pulp::bytemuck::{self, Pod};

/// A fixed-length array of plain numbers, possibly backed by huge pages (module docs).
pub struct Buffer<T: Pod> {
    storage: Storage<T>,
}

enum Storage<T> {
    Heap(Vec<T>),
    #[cfg(target_os = "linux")]
    Mapped {
        map: memmap2::MmapMut,
        offset: usize,
        len: usize,
    },
}

/// Size of a transparent huge page on x86-64 and most arm64 kernels.
#[cfg(target_os = "linux")]
const HUGE_PAGE_BYTES: usize = 2 << 20;

impl<T: Pod> Buffer<T> {
    /// Arrays of at least this many bytes get their own huge-page mapping.
    pub const MIN_MAPPED_BYTES: usize = 1 << 20;

    /// `len` zeros.
    pub fn zeroed(len: usize) -> Self {
        #[cfg(target_os = "linux")]
        if let Some(b) = Self::mapped(len) {
            return b;
        }
        Self {
            storage: Storage::Heap(vec![T::zeroed(); len]),
        }
    }

    /// A copy of `values`.
    pub fn from_slice(values: &[T]) -> Self {
        let mut b = Self::zeroed(values.len());
        b.copy_from_slice(values);
        b
    }

    /// Whether the array lives in its own (huge-page advised) mapping rather than on the heap.
    pub fn is_mapped(&self) -> bool {
        !matches!(self.storage, Storage::Heap(_))
    }

    /// An anonymous mapping (zero-filled by the kernel) with its start aligned to a huge page,
    /// advised for huge pages; `None` if the array is small or the mapping fails.
    #[cfg(target_os = "linux")]
    fn mapped(len: usize) -> Option<Self> {
        let bytes = len.checked_mul(std::mem::size_of::<T>())?;
        if bytes < Self::MIN_MAPPED_BYTES {
            return None;
        }
        // Room to move the start to the next 2 MB boundary, and whole huge pages after it.
        let map_len = bytes.next_multiple_of(HUGE_PAGE_BYTES) + HUGE_PAGE_BYTES;
        let map = memmap2::MmapMut::map_anon(map_len).ok()?;
        let addr = map.as_ptr() as usize;
        let offset = addr.next_multiple_of(HUGE_PAGE_BYTES) - addr;
        // Advice is a hint: without it (or without THP in the kernel) the array still works.
        if let Err(e) = map.advise(memmap2::Advice::HugePage) {
            tracing::debug!("madvise(MADV_HUGEPAGE) failed: {e}");
        }
        Some(Self {
            storage: Storage::Mapped { map, offset, len },
        })
    }
}

impl<T: Pod> Deref for Buffer<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        match &self.storage {
            Storage::Heap(v) => v,
            #[cfg(target_os = "linux")]
            Storage::Mapped { map, offset, len } => {
                bytemuck::cast_slice(&map[*offset..*offset + *len * std::mem::size_of::<T>()])
            }
        }
    }
}

impl<T: Pod> DerefMut for Buffer<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        match &mut self.storage {
            Storage::Heap(v) => v,
            #[cfg(target_os = "linux")]
            Storage::Mapped { map, offset, len } => bytemuck::cast_slice_mut(
                &mut map[*offset..*offset + *len * std::mem::size_of::<T>()],
            ),
        }
    }
}

impl<T: Pod> From<Vec<T>> for Buffer<T> {
    fn from(v: Vec<T>) -> Self {
        if std::mem::size_of_val(v.as_slice()) < Self::MIN_MAPPED_BYTES {
            Self {
                storage: Storage::Heap(v),
            }
        } else {
            Self::from_slice(&v)
        }
    }
}

impl<T: Pod> Clone for Buffer<T> {
    fn clone(&self) -> Self {
        Self::from_slice(self)
    }
}

impl<T: Pod + PartialEq> PartialEq for Buffer<T> {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl<T: Pod + fmt::Debug> fmt::Debug for Buffer<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        (**self).fmt(f)
    }
}

impl<T: Pod> Default for Buffer<T> {
    fn default() -> Self {
        Self {
            storage: Storage::Heap(Vec::new()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_arrays_stay_on_the_heap_and_large_ones_are_mapped_and_aligned() {
        let small = Buffer::<f32>::zeroed(1000);
        assert!(!small.is_mapped());
        assert_eq!(small.len(), 1000);
        assert!(small.iter().all(|&x| x == 0.0));
        let n = Buffer::<f32>::MIN_MAPPED_BYTES / 4 + 3;
        let mut big = Buffer::<f32>::zeroed(n);
        assert_eq!(big.len(), n);
        assert!(big.iter().all(|&x| x == 0.0));
        if cfg!(target_os = "linux") {
            assert!(big.is_mapped());
            assert_eq!(big.as_ptr() as usize % (2 << 20), 0, "2 MB aligned");
        }
        big[n - 1] = 7.5;
        big[0] = -1.0;
        let copy = big.clone();
        assert_eq!(copy, big);
        assert_eq!((copy[0], copy[n - 1]), (-1.0, 7.5));
        big[1] = 2.0;
        assert_ne!(copy, big);
    }

    #[test]
    fn from_vec_keeps_the_values() {
        for n in [5usize, 300_000] {
            let v: Vec<f64> = (0..n).map(|i| i as f64 * 0.5).collect();
            let b = Buffer::from(v.clone());
            assert_eq!(&*b, v.as_slice());
            assert_eq!(b.is_mapped(), cfg!(target_os = "linux") && n == 300_000);
        }
    }
}
