//! The `peridigm` command's allocator: the system allocator, except that on Linux every
//! allocation of 4 MiB or more is its own anonymous mapping, aligned to 2 MiB and marked for
//! transparent huge pages (`madvise(MADV_HUGEPAGE)`).
//!
//! Why: a model's large arrays (bond families, the implicit solvers' tangents and
//! preconditioners, half a gigabyte at 18,000 points) are read in patterns that miss the TLB
//! on every few pages when the pages are 4 KiB, and in a VM each miss walks two page tables;
//! a tangent assembled anew every Newton iteration also faults in, zeroes and, when freed,
//! unmaps (shooting down every core's TLB) 130,000 small pages. Run with glibc's own
//! huge-page switch (`GLIBC_TUNABLES=glibc.malloc.hugetlb=1`), the 51,200-point QuasiStatic
//! bar's tangent assembly took 1.9 s instead of 4.8 s and its system time fell from 7.3 s to
//! 2.9 s (docs/PERFORMANCE.md, "Huge pages"). Many systems default transparent huge pages to
//! `madvise`, where nothing gets them unless asked: this asks for the arrays that gain.
//!
//! Small allocations go to the system allocator unchanged. The advice is only advice: where
//! the kernel has no huge pages (or another OS), the memory is ordinary memory. The
//! library's tests and benches keep their own allocators (`tests/zero_allocation.rs`,
//! `benches/memory.rs`): this one is the binary's.
use std::alloc::{GlobalAlloc, Layout, System};

/// Allocations of at least this many bytes are mapped here (on Linux).
const LARGE: usize = 4 << 20;

/// A transparent huge page on x86-64 and AArch64 with 4 KiB base pages.
#[cfg(target_os = "linux")]
const HUGE_PAGE: usize = 2 << 20;

/// The system allocator with huge pages for large allocations (module docs).
pub struct HugePageAllocator;

/// Whether a block of `layout` is mapped here: large, and aligned to no more than a page
/// (which every mapping is).
fn mapped(layout: Layout) -> bool {
    cfg!(target_os = "linux") && layout.size() >= LARGE && layout.align() <= 4096
}

/// Large blocks as their own anonymous mappings: zero from the start without a write (the
/// kernel zeroes a page when it is first touched, as for `calloc`), aligned to a huge page and
/// advised `MADV_HUGEPAGE`, grown by `mremap` without a copy, and unmapped when freed.
#[cfg(target_os = "linux")]
mod mapping {
    use super::HUGE_PAGE;

    /// The system's page size.
    fn page() -> usize {
        // SAFETY: sysconf has no preconditions.
        let size = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
        usize::try_from(size).unwrap_or(4096).max(4096)
    }

    fn round_up(n: usize, to: usize) -> usize {
        n.div_ceil(to) * to
    }

    /// A new zeroed block of `size` bytes, null where the system has no memory.
    pub fn map(size: usize) -> *mut u8 {
        let page = page();
        let (len, total) = (round_up(size, page), round_up(size, page) + HUGE_PAGE);
        // SAFETY: an anonymous private mapping with no address hint touches no existing memory.
        let raw = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                total,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            )
        };
        if raw == libc::MAP_FAILED {
            return std::ptr::null_mut();
        }
        let raw = raw.cast::<u8>();
        let head = raw.align_offset(HUGE_PAGE).min(HUGE_PAGE);
        // SAFETY: `head` and the tail lie inside the mapping just made and are whole pages
        // (the mapping and `HUGE_PAGE` are page-aligned, `len` a number of pages); the block
        // [raw + head, raw + head + len) stays mapped. The advice changes no contents.
        unsafe {
            let start = raw.add(head);
            if head > 0 {
                libc::munmap(raw.cast(), head);
            }
            if total - head > len {
                libc::munmap(start.add(len).cast(), total - head - len);
            }
            libc::madvise(start.cast(), len, libc::MADV_HUGEPAGE);
            start
        }
    }

    /// Frees a block of `size` bytes from [`map`] or [`remap`].
    ///
    /// # Safety
    /// `ptr` is such a block of that size, not freed before.
    pub unsafe fn unmap(ptr: *mut u8, size: usize) {
        // SAFETY: the caller's contract; the mapping holds `round_up(size, page)` bytes.
        unsafe { libc::munmap(ptr.cast(), round_up(size, page())) };
    }

    /// The block `ptr` of `old` bytes resized to `new` bytes (both large), its contents kept,
    /// null (the block untouched) where the system has no memory.
    ///
    /// # Safety
    /// `ptr` is a block of [`map`] or `remap` of `old` bytes.
    pub unsafe fn remap(ptr: *mut u8, old: usize, new: usize) -> *mut u8 {
        let page = page();
        // SAFETY: the caller's contract; a moved mapping keeps its pages.
        unsafe {
            let moved = libc::mremap(
                ptr.cast(),
                round_up(old, page),
                round_up(new, page),
                libc::MREMAP_MAYMOVE,
            );
            if moved == libc::MAP_FAILED {
                return std::ptr::null_mut();
            }
            libc::madvise(moved, round_up(new, page), libc::MADV_HUGEPAGE);
            moved.cast()
        }
    }
}

// SAFETY: a block is mapped here exactly when `mapped` holds for its layout (a function of the
// layout the caller allocated, freed or resized it with), else it is the system allocator's;
// mappings are page-aligned, at least the alignment `mapped` admits, and zero when new.
unsafe impl GlobalAlloc for HugePageAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        #[cfg(target_os = "linux")]
        if mapped(layout) {
            return mapping::map(layout.size());
        }
        // SAFETY: the caller's layout, as `GlobalAlloc::alloc` requires.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        #[cfg(target_os = "linux")]
        if mapped(layout) {
            return mapping::map(layout.size());
        }
        // SAFETY: the caller's layout.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        #[cfg(target_os = "linux")]
        if mapped(layout) {
            // SAFETY: a block of `map` or `remap` of this size (the impl's invariant).
            return unsafe { mapping::unmap(ptr, layout.size()) };
        }
        // SAFETY: a block of `System` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: `GlobalAlloc::realloc`'s contract: `new_size` > 0 and a valid layout with
        // the old alignment.
        let new_layout = unsafe { Layout::from_size_align_unchecked(new_size, layout.align()) };
        match (mapped(layout), mapped(new_layout)) {
            // SAFETY: a block of `System` with `layout`.
            (false, false) => unsafe { System.realloc(ptr, layout, new_size) },
            #[cfg(target_os = "linux")]
            // SAFETY: a mapped block of `layout.size()` bytes.
            (true, true) => unsafe { mapping::remap(ptr, layout.size(), new_size) },
            // Across the threshold: a new block, the contents copied, the old one freed.
            // SAFETY: both blocks are live and at least `min(old, new)` bytes long.
            _ => unsafe {
                let new = self.alloc(new_layout);
                if !new.is_null() {
                    std::ptr::copy_nonoverlapping(ptr, new, layout.size().min(new_size));
                    self.dealloc(ptr, layout);
                }
                new
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Small and large blocks, zeroed or not, grown across the threshold, grown while large
    /// and shrunk back: huge-page alignment where large, the contents kept, new blocks zero.
    #[test]
    fn blocks_keep_their_alignment_and_contents_across_the_threshold() {
        let a = HugePageAllocator;
        unsafe {
            let small = Layout::from_size_align(1000, 8).unwrap();
            let p = a.alloc(small);
            assert!(!p.is_null());
            for k in 0..1000 {
                *p.add(k) = (k % 251) as u8;
            }
            let q = a.realloc(p, small, 6 << 20);
            #[cfg(target_os = "linux")]
            assert_eq!(q as usize % HUGE_PAGE, 0);
            assert!((0..1000).all(|k| *q.add(k) == (k % 251) as u8));
            let big = Layout::from_size_align(6 << 20, 8).unwrap();
            let r = a.realloc(q, big, 500);
            assert!((0..500).all(|k| *r.add(k) == (k % 251) as u8));
            a.dealloc(r, Layout::from_size_align(500, 8).unwrap());
            let zeroed = a.alloc_zeroed(big);
            #[cfg(target_os = "linux")]
            assert_eq!(zeroed as usize % HUGE_PAGE, 0);
            assert!(
                std::slice::from_raw_parts(zeroed, 6 << 20)
                    .iter()
                    .all(|&b| b == 0)
            );
            // Grown large to larger (mremap), the contents kept.
            *zeroed.add(12345) = 7;
            let grown = a.realloc(zeroed, big, 40 << 20);
            assert_eq!(*grown.add(12345), 7);
            assert!(
                std::slice::from_raw_parts(grown, 40 << 20)
                    .iter()
                    .filter(|&&b| b != 0)
                    .count()
                    == 1
            );
            a.dealloc(grown, Layout::from_size_align(40 << 20, 8).unwrap());
        }
    }
}
