//! Times read + weld + report of one mesh file, phase by phase (median of N runs), to compare
//! versions side by side on a machine whose speed drifts (the criterion bench is `load`).
//!
//! `cargo run --release -p tessera-cli --example load_phases -- MESH [RUNS]`

use std::time::Instant;
use tessera_io::{read_path_with, ReadOptions};
use tessera_mesh::topology::TopologyReport;

fn main() {
    tessera_mesh::memory::single_heap_arena();
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: load_phases MESH [RUNS]");
        std::process::exit(2);
    };
    let n: usize = match args.next().map(|s| s.parse()) {
        None => 9,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("RUNS must be a positive whole number");
            std::process::exit(2);
        }
    };
    let (mut read, mut report, mut total) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..n {
        let t0 = Instant::now();
        let l = match read_path_with(
            std::path::Path::new(&path),
            &ReadOptions { weld_exact: true },
        ) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        };
        let t1 = Instant::now();
        let r = TopologyReport::of(&l.mesh);
        let t2 = Instant::now();
        std::hint::black_box(r.closed);
        drop(l);
        read.push((t1 - t0).as_secs_f64() * 1e3);
        report.push((t2 - t1).as_secs_f64() * 1e3);
        total.push((t2 - t0).as_secs_f64() * 1e3);
    }
    for v in [&mut read, &mut report, &mut total] {
        v.sort_by(|a, b| a.total_cmp(b));
    }
    println!(
        "read+weld {:.1} ms, report {:.1} ms, total {:.1} ms (medians of {n}; total min {:.1})",
        read[n / 2],
        report[n / 2],
        total[n / 2],
        total[0]
    );
}
