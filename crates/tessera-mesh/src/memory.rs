//! Process memory policy for Tessera's programs.
//!
//! glibc's allocator gives each thread that allocates its own heap arena. Memory a worker
//! thread frees stays in its arena, so the big temporary arrays of one phase (the input
//! check's edge table on the main thread, vertex maps on the workers) are not reused by the
//! next phase running on another thread: with rayon's workers this added about 25 MB to the
//! peak of a cut of a 1M-triangle mesh. [`single_heap_arena`] makes every thread share one
//! arena: freed blocks are reused across threads (it was also slightly faster in our cut
//! benchmarks; our hot loops do not allocate, so the shared lock is not contended). Fixing
//! the mmap threshold instead (big blocks returned to the system at once) lowered the peak
//! further but cost about 20 % of the cut's time in page faults, so it is not done.
//! Binaries call it once at start; libraries never change process state on their own.

/// Makes all threads share one glibc heap arena (see the module docs). Returns whether the
/// setting was applied (false on other platforms or allocators, where it does nothing).
///
/// ```
/// let applied = tessera_mesh::memory::single_heap_arena();
/// assert!(applied || !cfg!(all(target_os = "linux", target_env = "gnu")));
/// ```
pub fn single_heap_arena() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        // SAFETY: mallopt only adjusts allocator parameters; M_ARENA_MAX takes a count.
        unsafe { libc::mallopt(libc::M_ARENA_MAX, 1) == 1 }
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    {
        false
    }
}

/// Bytes the allocator has handed out and not yet taken back (glibc's `mallinfo2`: in-use
/// heap blocks plus mmapped blocks), for profiles that tell live memory from retained pages.
/// `None` on other platforms.
///
/// ```
/// let v = vec![1u8; 1 << 20];
/// if let Some(n) = tessera_mesh::memory::heap_in_use() {
///     assert!(n >= v.len());
/// }
/// ```
pub fn heap_in_use() -> Option<usize> {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        // SAFETY: mallinfo2 only reads the allocator's statistics.
        let m = unsafe { libc::mallinfo2() };
        Some(m.uordblks + m.hblkhd)
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    {
        None
    }
}

/// Returns the allocator's free pages to the system (glibc `malloc_trim`: whole free pages
/// anywhere in the heap, not only at its top). Phases that free big temporaries call it so
/// the process's resident memory follows what is live instead of keeping the old peak's
/// pages for later reuse. Returns whether anything was released; a no-op elsewhere.
///
/// ```
/// let big = vec![1u8; 8 << 20];
/// drop(big);
/// let _released = tessera_mesh::memory::release_free_memory();
/// ```
pub fn release_free_memory() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        // SAFETY: malloc_trim only returns unused pages; it touches no live allocation.
        unsafe { libc::malloc_trim(0) == 1 }
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    {
        false
    }
}

/// Asks the kernel to back the 2 MiB-aligned part of `region` with transparent huge pages
/// (`madvise(MADV_HUGEPAGE)`; Linux only, a no-op elsewhere and for regions under 4 MiB).
/// Meant for big arrays about to be filled or probed at random, such as hash tables and
/// edge lists: a fault then maps 2 MiB instead of 4 KiB, and random probes miss the TLB far
/// less. Contents are unchanged; the advice only affects how pages are backed. Returns
/// whether the kernel took the advice.
///
/// ```
/// let table = vec![0u32; 4 << 20];
/// let _advised = tessera_mesh::memory::advise_huge_pages(&table);
/// assert!(table.iter().all(|&x| x == 0));
/// ```
pub fn advise_huge_pages<T>(region: &[T]) -> bool {
    advise_range(region.as_ptr() as usize, std::mem::size_of_val(region))
}

/// [`advise_huge_pages`] for a vector's whole allocation, including the capacity not yet
/// filled (call it right after `Vec::with_capacity`, before the pushes fault the pages in).
///
/// ```
/// let mut v: Vec<u64> = Vec::with_capacity(1 << 20);
/// let _advised = tessera_mesh::memory::advise_huge_capacity(&v);
/// v.extend(0..1000);
/// assert_eq!(v[999], 999);
/// ```
pub fn advise_huge_capacity<T>(v: &Vec<T>) -> bool {
    advise_range(v.as_ptr() as usize, v.capacity() * std::mem::size_of::<T>())
}

fn advise_range(start: usize, len: usize) -> bool {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let end = start + len;
        let (lo, hi) = (start.next_multiple_of(HUGE), end / HUGE * HUGE);
        if len < 2 * HUGE || hi <= lo {
            return false;
        }
        // SAFETY: [lo, hi) lies inside one live allocation (the caller's slice or vector);
        // MADV_HUGEPAGE changes only how its pages are backed, never their contents or the
        // mapping's permissions.
        unsafe { libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE) == 0 }
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = (start, len);
        false
    }
}
