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
