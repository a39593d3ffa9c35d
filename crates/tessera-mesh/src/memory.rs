//! Process memory policy for Tessera's programs.
//!
//! glibc's allocator serves blocks above a threshold with `mmap` (returned to the system when
//! freed) but raises that threshold every time such a block is freed, so after the first big
//! temporary array (an edge table, a vertex map) is dropped, later ones come from per-thread
//! heap arenas that keep the memory. With several worker threads this adds tens of MB to the
//! peak of a cut of a 1M-triangle mesh. [`prefer_mmap_for_large_blocks`] fixes the threshold
//! at 1 MiB: big temporaries return to the system as soon as they are dropped. Binaries call
//! it once at start; libraries never change process state on their own.

/// Fixes glibc's mmap threshold at 1 MiB (see the module docs). Returns whether the setting
/// was applied (false on other platforms or allocators, where it does nothing).
///
/// ```
/// let applied = tessera_mesh::memory::prefer_mmap_for_large_blocks();
/// assert!(applied || !cfg!(all(target_os = "linux", target_env = "gnu")));
/// ```
pub fn prefer_mmap_for_large_blocks() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        // SAFETY: mallopt only adjusts allocator parameters; M_MMAP_THRESHOLD takes a size.
        unsafe { libc::mallopt(libc::M_MMAP_THRESHOLD, 1 << 20) == 1 }
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    {
        false
    }
}
