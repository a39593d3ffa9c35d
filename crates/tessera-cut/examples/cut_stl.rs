//! Cuts a binary STL the way the peer scripts do (`--planes K`: K planes along z, equal
//! slabs shifted by 0.00123 of the height) and prints one JSON line with phase times and
//! the peak resident memory, for side-by-side runs with `../shared/peers/cut_*.py`.
//!
//! `cargo run --release -p tessera-cut --example cut_stl -- MESH.stl --planes 9 [--repeat N]`
//!
//! Memory: besides the resident peak it prints the live-heap peak, counted by a global
//! allocator that wraps the system one (two relaxed atomic adds per allocation; the cut's hot
//! loops do not allocate). `--no-check` skips the input check, to see its share.
//!
//! `--cylinders K [--chord MM]` instead cuts by K concentric cylinders around z through the
//! bounding-box centre at radii `r_max·i/(K + 1)` (as `cut_manifold_cylinder.py` does) with
//! that chord tolerance, and also prints the piece volumes.

use std::time::Instant;
use tessera_cut::{cut, CutOptions, CutSet, Offsets};

#[path = "../support/peer_planes.rs"]
mod peer_planes;

/// Counts live heap bytes and their peak, to tell the cut's own allocations from the
/// allocator's retained pages (RSS) in the memory figures.
mod counting {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
    pub static LIVE: AtomicUsize = AtomicUsize::new(0);
    pub static PEAK: AtomicUsize = AtomicUsize::new(0);
    pub struct Counting;
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, l: Layout) -> *mut u8 {
            let n = LIVE.fetch_add(l.size(), Relaxed) + l.size();
            PEAK.fetch_max(n, Relaxed);
            // SAFETY: forwarded unchanged to the system allocator.
            unsafe { System.alloc(l) }
        }
        unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
            LIVE.fetch_sub(l.size(), Relaxed);
            // SAFETY: `p` came from `alloc` with this layout.
            unsafe { System.dealloc(p, l) }
        }
        unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
            if new > l.size() {
                let n = LIVE.fetch_add(new - l.size(), Relaxed) + new - l.size();
                PEAK.fetch_max(n, Relaxed);
            } else {
                LIVE.fetch_sub(l.size() - new, Relaxed);
            }
            // SAFETY: forwarded unchanged to the system allocator.
            unsafe { System.realloc(p, l, new) }
        }
    }
    pub fn reset_peak() {
        PEAK.store(LIVE.load(Relaxed), Relaxed);
    }
}
#[global_allocator]
static ALLOC: counting::Counting = counting::Counting;

fn peak_rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

fn current_rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find(|l| l.starts_with("VmRSS:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

fn main() {
    // as the tessera binary does (see tessera_mesh::memory)
    tessera_mesh::memory::single_heap_arena();
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: cut_stl MESH.stl [--planes K] [--repeat N]");
        std::process::exit(2);
    };
    let flag = |name: &str, default: usize| -> usize {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let k = flag("--planes", 1);
    let cylinders = flag("--cylinders", 0);
    let chord: f64 = args
        .iter()
        .position(|a| a == "--chord")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(tessera_cut::DEFAULT_CHORD_TOLERANCE);
    let repeat = flag("--repeat", 1).max(1);
    let t0 = Instant::now();
    let loaded = match tessera_io::read_path(std::path::Path::new(path)) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let t_read = t0.elapsed().as_secs_f64();
    let mut m = loaded.mesh;
    let t1 = Instant::now();
    tessera_mesh::weld::weld(&mut m, None);
    let t_weld = t1.elapsed().as_secs_f64();
    let rss_loaded = peak_rss_kib();
    // Reset the peak so the figure below is the cut's own peak (Linux clear_refs "5").
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let rss_base = current_rss_kib();
    counting::reset_peak();
    let heap_base = counting::LIVE.load(std::sync::atomic::Ordering::Relaxed);
    let mesh_bytes = m.positions.len() * 24 + m.triangles.len() * 12;
    let sets = if cylinders > 0 {
        let b = m.bbox();
        let (cx, cy) = (0.5 * (b.min[0] + b.max[0]), 0.5 * (b.min[1] + b.max[1]));
        let rmax = m
            .positions
            .iter()
            .map(|p| (p[0] - cx).hypot(p[1] - cy))
            .fold(0.0, f64::max);
        let radii = (1..=cylinders)
            .map(|i| rmax * i as f64 / (cylinders + 1) as f64)
            .collect();
        [CutSet::Cylinder {
            point: Some([cx, cy, 0.0]),
            axis: [0.0, 0.0, 1.0],
            radii: tessera_cut::spec::Radii::Explicit(radii),
        }]
    } else {
        [CutSet::Parallel {
            direction: [0.0, 0.0, 1.0],
            offsets: Offsets::Explicit(peer_planes::peer_offsets(&m, k)),
        }]
    };
    let opts = CutOptions {
        chord_tolerance: chord,
        // `--no-check`: skip the closed/manifold input check (to see its share of time and memory)
        check_input: !args.iter().any(|a| a == "--no-check"),
        ..CutOptions::default()
    };
    let mut times = Vec::new();
    let mut pieces = 0;
    let mut vol = 0.0;
    let mut vols = Vec::new();
    let mut cap_tris = 0;
    for _ in 0..repeat {
        let t = Instant::now();
        let r = match cut(&m, &sets, &opts) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        };
        times.push(t.elapsed().as_secs_f64());
        pieces = r.pieces.len();
        vols = r.pieces.iter().map(|p| p.mesh.volume()).collect::<Vec<_>>();
        vol = vols.iter().sum::<f64>();
        cap_tris = r.caps.iter().map(|c| c.triangles).sum::<usize>();
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{{\"peer\":\"tessera\",\"mesh\":{:?},\"tris_in\":{},\"planes\":{k},\"cylinders\":{cylinders},\
         \"chord\":{chord},\"cap_triangles\":{cap_tris},\"piece_volumes\":{vols:?},\"pieces\":{pieces},\
         \"volume_in\":{},\"volume_sum\":{vol},\"t\":{{\"read\":{t_read:.4},\"weld\":{t_weld:.4},\
         \"cut_median\":{:.4},\"cut_min\":{:.4}}},\"mesh_bytes\":{mesh_bytes},\
         \"rss_after_load_kib\":{},\"rss_before_cut_kib\":{},\"peak_rss_during_cut_kib\":{},\"heap_before_cut_kib\":{},\"peak_heap_during_cut_kib\":{}}}",
        path,
        m.triangles.len(),
        m.volume(),
        times[times.len() / 2],
        times[0],
        rss_loaded.unwrap_or(0),
        rss_base.unwrap_or(0),
        peak_rss_kib().unwrap_or(0),
        heap_base / 1024,
        counting::PEAK.load(std::sync::atomic::Ordering::Relaxed) / 1024
    );
}
