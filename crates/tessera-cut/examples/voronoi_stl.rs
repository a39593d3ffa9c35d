//! Cuts a binary STL into the 3D Voronoi cells of `--cells N` seeds (uniformly inside the
//! solid, random seed `--seed S`) and prints one JSON line with phase times, the peak
//! resident memory and the pieces' checks, for side-by-side runs with
//! `scripts/voronoi_manifold.py` (which clips the same mesh by the same seeds, read from
//! `--write-seeds FILE`, one cell at a time with manifold3d).
//!
//! `cargo run --release -p tessera-cut --example voronoi_stl -- MESH.stl --cells 200 --seed 1 --write-seeds seeds.txt`
//! (`MESH` may also be `demo:NAME?segments=N`). Memory: `heap_peak_cut` is the live heap's
//! peak during `cut` (input mesh and output pieces included, counted by this program's
//! allocator), `heap_peak_over_mesh` that over the mesh's in-memory size
//! (24 bytes per vertex + 12 per triangle).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use tessera_cut::{cut, CutOptions, CutSet};

/// The system allocator, counting the bytes live and their peak (this program's own memory
/// figure: the live heap, not the resident pages the allocator keeps).
struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to the system allocator unchanged; only counters change.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = System.alloc(l);
        if !p.is_null() {
            let now = LIVE.fetch_add(l.size(), Ordering::Relaxed) + l.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l);
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        let q = System.realloc(p, l, new);
        if !q.is_null() {
            if new >= l.size() {
                let now = LIVE.fetch_add(new - l.size(), Ordering::Relaxed) + new - l.size();
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                LIVE.fetch_sub(l.size() - new, Ordering::Relaxed);
            }
        }
        q
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn peak_rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let l = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    l.split_whitespace().nth(1)?.parse().ok()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut path = None;
    let (mut cells, mut seed, mut write_seeds) = (200u32, 1u64, None::<String>);
    let mut i = 0;
    while i < args.len() {
        let val = |i: usize| args.get(i + 1).cloned().unwrap_or_default();
        match args[i].as_str() {
            "--cells" => {
                cells = val(i).parse().unwrap_or(200);
                i += 1;
            }
            "--seed" => {
                seed = val(i).parse().unwrap_or(1);
                i += 1;
            }
            "--write-seeds" => {
                write_seeds = Some(val(i));
                i += 1;
            }
            other => path = Some(other.to_string()),
        }
        i += 1;
    }
    let Some(path) = path else {
        eprintln!("usage: voronoi_stl MESH.stl [--cells N] [--seed S] [--write-seeds FILE]");
        std::process::exit(2);
    };
    let t0 = Instant::now();
    let m = if let Some(demo) = path.strip_prefix("demo:") {
        match tessera_mesh::demo::build(demo) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{path}: {e}");
                std::process::exit(1);
            }
        }
    } else {
        let opts = tessera_io::ReadOptions { weld_exact: true };
        match tessera_io::read_path_with(std::path::Path::new(&path), &opts) {
            Ok(l) => l.mesh,
            Err(e) => {
                eprintln!("{path}: {e}");
                std::process::exit(1);
            }
        }
    };
    // the mesh's in-memory size: 24 bytes per vertex (3 × f64) and 12 per triangle (3 × u32)
    let mesh_bytes = 24 * m.positions.len() + 12 * m.triangles.len();
    let t_read = t0.elapsed().as_secs_f64();
    let rss_in = peak_rss_kib().unwrap_or(0);
    let set = match CutSet::parse("voronoi", &format!("count={cells},seed={seed}")) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let t1 = Instant::now();
    let CutSet::Voronoi(spec) = &set else {
        unreachable!()
    };
    let diagram = match tessera_cut::voronoi::resolve(spec, &m, 0) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let t_seeds = t1.elapsed().as_secs_f64();
    if let Some(f) = &write_seeds {
        let text: String = diagram
            .seeds
            .iter()
            .map(|s| format!("{:?} {:?} {:?}\n", s[0], s[1], s[2]))
            .collect();
        if let Err(e) = std::fs::write(f, text) {
            eprintln!("{f}: {e}");
            std::process::exit(1);
        }
    }
    let t2 = Instant::now();
    // the cut's peak: everything live while it runs, the input mesh and the output included
    PEAK.store(LIVE.load(Ordering::Relaxed), Ordering::Relaxed);
    let before_cut = LIVE.load(Ordering::Relaxed);
    let r = match cut(&m, &[set], &CutOptions::default()) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    // includes resolving the seeds again inside `cut` (the same work as t.seeds)
    let t_cut = t2.elapsed().as_secs_f64();
    let rss = peak_rss_kib().unwrap_or(0);
    let heap_peak = PEAK.load(Ordering::Relaxed);
    let vol: f64 = r.pieces.iter().map(|p| p.mesh.volume()).sum();
    let closed = r
        .pieces
        .iter()
        .all(|p| tessera_mesh::topology::check_closed(&p.mesh).is_ok());
    println!(
        "{{\"peer\":\"tessera\",\"job\":\"voronoi{cells}\",\"mesh\":\"{}\",\"tris_in\":{},\
         \"pieces\":{},\"closed\":{closed},\"volume_in\":{},\"volume_sum\":{vol},\
         \"t\":{{\"read\":{t_read:.4},\"seeds\":{t_seeds:.4},\"cut\":{t_cut:.4}}},\
         \"peak_rss_kib\":{rss},\"rss_after_read_kib\":{rss_in},\
         \"mesh_bytes\":{mesh_bytes},\"heap_before_cut\":{before_cut},\
         \"heap_peak_cut\":{heap_peak},\"heap_peak_over_mesh\":{:.3}}}",
        std::path::Path::new(&path)
            .file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default(),
        m.triangles.len(),
        r.pieces.len(),
        m.volume(),
        heap_peak as f64 / mesh_bytes.max(1) as f64
    );
}
