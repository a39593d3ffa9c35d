//! Timings of the self-union and repair on clean and dirty meshes (scripts/bench_union.sh).
//!
//! `cargo run --release -p tessera-union --example bench_union -- OUT_DIR [TRIANGLES...]`
//!
//! For each size: a UV sphere of about that many triangles (clean), and the same sphere with a
//! second, small sphere poking into it (dirty: a few hundred crossing triangle pairs). Both
//! are written as binary STL into OUT_DIR (the peer script unions the same files), then read
//! back; it prints, best of three, the load (read + exact weld), the default repair, the
//! intersection test ([`tessera_union::inspect`]) and the union, in wall seconds, then the
//! CPU seconds (user + system, all threads; best of three) of the load, the test and the
//! union, and the test's CPU time over the load's (the target: at most 0.2 at 1M).

use std::time::Instant;
use tessera_mesh::{demo, Mesh};

/// CPU time (user + system) of every thread of this process so far, in seconds: the sum
/// of `/proc/self/task/*/schedstat` (nanoseconds; the rayon pool's threads persist between
/// runs, so differences count their work); 0 where that is not available.
fn cpu_s() -> f64 {
    let Ok(rd) = std::fs::read_dir("/proc/self/task") else {
        return 0.0;
    };
    let ns: u64 = rd
        .filter_map(|e| e.ok())
        .filter_map(|e| std::fs::read_to_string(e.path().join("schedstat")).ok())
        .filter_map(|s| {
            s.split_whitespace()
                .next()
                .and_then(|t| t.parse::<u64>().ok())
        })
        .sum();
    ns as f64 * 1e-9
}

/// Best of three: wall seconds, CPU seconds (each the minimum over the runs), the result.
fn best<T>(mut f: impl FnMut() -> T) -> (f64, f64, T) {
    let (mut b, mut c) = (f64::INFINITY, f64::INFINITY);
    let mut out = None;
    for _ in 0..3 {
        let (t, u) = (Instant::now(), cpu_s());
        let r = f();
        b = b.min(t.elapsed().as_secs_f64());
        c = c.min(cpu_s() - u);
        out = Some(r);
    }
    (b, c, out.expect("three runs"))
}

fn load(path: &std::path::Path) -> Mesh {
    let l = tessera_io::read_path_with(path, &tessera_io::ReadOptions { weld_exact: true })
        .expect("read the file just written");
    l.mesh
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| "target/bench-data".into()));
    let sizes: Vec<usize> = args.filter_map(|a| a.parse().ok()).collect();
    let sizes = if sizes.is_empty() {
        vec![100_000, 1_000_000]
    } else {
        sizes
    };
    std::fs::create_dir_all(&dir).expect("create the output folder");
    println!(
        "mesh\ttriangles\tload_s\trepair_s\tinspect_s\tunion_s\tload_cpu\tinspect_cpu\tunion_cpu\tinspect/load_cpu\tpairs\tunion_triangles\tvolume"
    );
    for n in sizes {
        // segments s gives s * (s/2) * 2 = s^2 triangles (minus the poles' fans)
        let s = ((n as f64).sqrt().round() as usize).max(8);
        let big = demo::sphere(50.0, s);
        let mut small = demo::sphere(8.0, 48);
        small.translate([0.0, 0.0, 95.0]);
        let clean = dir.join(format!("union-clean-{n}.stl"));
        let poke = dir.join(format!("union-poke-{n}.stl"));
        tessera_io::write_path(&clean, &big, &Default::default()).expect("write");
        tessera_io::write_path(&poke, &small, &Default::default()).expect("write");
        let mut dirty_mesh = big.clone();
        dirty_mesh.append(&small);
        let dirty = dir.join(format!("union-dirty-{n}.stl"));
        tessera_io::write_path(&dirty, &dirty_mesh, &Default::default()).expect("write");
        for (name, path) in [("clean", &clean), ("dirty", &dirty)] {
            let (t_load, c_load, m) = best(|| load(path));
            let (t_repair, _, rep) = best(|| {
                let mut r = m.clone();
                tessera_repair::repair(&mut r, &tessera_repair::RepairOptions::default());
                r
            });
            let (t_inspect, c_inspect, i) = best(|| tessera_union::inspect(&rep));
            let (t_union, c_union, u) = best(|| tessera_union::union(&rep, &Default::default()));
            let (ut, vol) = match &u {
                Ok((u, _)) => (u.triangles.len(), u.volume()),
                Err(e) => {
                    eprintln!("{name} {n}: {e}");
                    (0, f64::NAN)
                }
            };
            println!(
                "{name}\t{}\t{t_load:.3}\t{t_repair:.3}\t{t_inspect:.3}\t{t_union:.3}\t{c_load:.3}\t{c_inspect:.3}\t{c_union:.3}\t{:.2}\t{}\t{ut}\t{vol:.6}",
                m.triangles.len(),
                c_inspect / c_load,
                i.intersecting_pairs
            );
        }
    }
}
