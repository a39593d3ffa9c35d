//! Phase timing for development: [`Prof`] prints each phase's wall time, resident / peak
//! memory and live heap to stderr when `TESSERA_CUT_PROFILE` is set, and does nothing
//! otherwise (one environment read per cut). A leaf: it depends on nothing else in the crate.
//!
//! Complexity: O(1) per lap (one read of `/proc/self/status` when enabled).

/// Prints phase times to stderr when `TESSERA_CUT_PROFILE` is set (development aid).
pub(crate) struct Prof(Option<std::time::Instant>);

impl Prof {
    pub(crate) fn new() -> Prof {
        Prof(std::env::var_os("TESSERA_CUT_PROFILE").map(|_| std::time::Instant::now()))
    }
    pub(crate) fn lap(&mut self, what: &str) {
        if let Some(t) = self.0 {
            // resident and peak memory (Linux), to see which phase sets the peak
            let mem = std::fs::read_to_string("/proc/self/status")
                .map(|s| {
                    s.lines()
                        .filter(|l| l.starts_with("VmRSS:") || l.starts_with("VmHWM:"))
                        .map(|l| l.split_whitespace().nth(1).unwrap_or("?").to_string())
                        .collect::<Vec<_>>()
                        .join("/")
                })
                .unwrap_or_default();
            let heap = tessera_mesh::memory::heap_in_use().unwrap_or(0) >> 10;
            eprintln!(
                "  {what}: {:.1} ms (peak/rss {mem} KiB, heap {heap} KiB)",
                t.elapsed().as_secs_f64() * 1e3
            );
            self.0 = Some(std::time::Instant::now());
        }
    }
}
