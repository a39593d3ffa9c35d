//! Quick timing of binary STL reading strategies (min and median of repeated runs), for
//! comparing implementations on a loaded machine where criterion's means are noisy.
//!
//! Run: `cargo run --release -p tessera-io --example stl_speed [SEGMENTS] [REPS]`.

use std::time::{Duration, Instant};

use rustc_hash::FxHashMap;
use tessera_io::{read_bytes_with, ReadOptions, WriteOptions};

/// CPU time of this thread in ns (Linux `/proc/thread-self/schedstat`), 0 elsewhere.
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|t| t.parse().ok()))
        .unwrap_or(0)
}

fn time(name: &str, reps: usize, mut f: impl FnMut() -> usize) {
    let mut t: Vec<Duration> = Vec::with_capacity(reps);
    let mut cpu: Vec<u64> = Vec::with_capacity(reps);
    let mut check = 0;
    for _ in 0..reps {
        let c = cpu_ns();
        let s = Instant::now();
        check = f();
        t.push(s.elapsed());
        cpu.push(cpu_ns() - c);
    }
    t.sort();
    cpu.sort();
    println!(
        "{name:<28} wall min {:>7.1} ms median {:>7.1} ms | cpu min {:>7.1} ms median {:>7.1} ms ({check})",
        t[0].as_secs_f64() * 1e3,
        t[reps / 2].as_secs_f64() * 1e3,
        cpu[0] as f64 / 1e6,
        cpu[reps / 2] as f64 / 1e6,
    );
}

/// FxHashMap-based exact weld straight from the bytes (the alternative to our table).
fn fx_weld(bytes: &[u8]) -> usize {
    let body = &bytes[84..];
    let n = body.len() / 50;
    let mut map: FxHashMap<[u32; 3], u32> =
        FxHashMap::with_capacity_and_hasher(n / 2 + 16, Default::default());
    let mut pos: Vec<[f64; 3]> = Vec::with_capacity(n / 2 + 16);
    let mut tris: Vec<[u32; 3]> = Vec::with_capacity(n);
    for rec in body.chunks_exact(50) {
        let mut t = [0u32; 3];
        for (k, v) in t.iter_mut().enumerate() {
            let o = 12 + 12 * k;
            let c = |j: usize| {
                f32::from_le_bytes([rec[o + j], rec[o + j + 1], rec[o + j + 2], rec[o + j + 3]])
            };
            let (x, y, z) = (c(0), c(4), c(8));
            let key = [
                (x + 0.0).to_bits(),
                (y + 0.0).to_bits(),
                (z + 0.0).to_bits(),
            ];
            let next = pos.len() as u32;
            *v = *map.entry(key).or_insert(next);
            if *v == next {
                pos.push([x as f64, y as f64, z as f64]);
            }
        }
        tris.push(t);
    }
    pos.len() + tris.len()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let segments: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1000);
    let reps: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(15);
    let dir = std::env::temp_dir().join(format!("tessera-stl-speed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let m = tessera_mesh::demo::sphere(50.0, segments);
    let path = dir.join("sphere.stl");
    tessera_io::write_path(&path, &m, &WriteOptions::default()).expect("write");
    println!(
        "{} triangles, {} bytes",
        m.triangles.len(),
        std::fs::metadata(&path).expect("meta").len()
    );
    drop(m);
    let bytes = std::fs::read(&path).expect("read");
    time("fs::read (floor)", reps, || {
        std::fs::read(&path).expect("read").len()
    });
    time("parse (bytes in memory)", reps, || {
        read_bytes_with(&bytes, "x.stl", &ReadOptions { weld_exact: false })
            .expect("parse")
            .mesh
            .positions
            .len()
    });
    time("read_path", reps, || {
        tessera_io::read_path(&path)
            .expect("read")
            .mesh
            .positions
            .len()
    });
    time("parse+weld table (memory)", reps, || {
        read_bytes_with(&bytes, "x.stl", &ReadOptions { weld_exact: true })
            .expect("parse")
            .mesh
            .positions
            .len()
    });
    time("parse+weld FxHashMap (mem)", reps, || fx_weld(&bytes));
    time("read_path welded", reps, || {
        tessera_io::read_path_with(&path, &ReadOptions { weld_exact: true })
            .expect("read")
            .mesh
            .positions
            .len()
    });
    time("read_path + mesh::weld", reps, || {
        let mut l = tessera_io::read_path(&path).expect("read");
        tessera_mesh::weld::weld(&mut l.mesh, None);
        l.mesh.positions.len()
    });
    let _ = std::fs::remove_dir_all(&dir);
}
