//! Times the cut's input check (closed, edge-manifold) alone on a mesh file, to compare
//! versions of `tessera_cut::check` side by side (the cut runs it beside itself).
//!
//! `cargo run --release -p tessera-cut --example check_bench -- MESH [REPEATS]`

use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: check_bench MESH [REPEATS]");
        std::process::exit(2);
    };
    let n: usize = match args.next().map(|s| s.parse()) {
        None => 10,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("REPEATS must be a positive whole number");
            std::process::exit(2);
        }
    };
    let mut m = match tessera_io::read_path(std::path::Path::new(&path)) {
        Ok(l) => l.mesh,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    tessera_mesh::weld::weld(&mut m, None);
    let mut ts = Vec::with_capacity(n);
    let mut clean = true;
    for _ in 0..n {
        let t = Instant::now();
        let d = tessera_cut::check::input_defects(&m);
        ts.push(t.elapsed().as_secs_f64() * 1e3);
        clean = d.is_clean();
    }
    ts.sort_by(|a, b| a.total_cmp(b));
    println!(
        "check: median {:.1} ms, min {:.1} ms over {n} runs ({} triangles, {})",
        ts[n / 2],
        ts[0],
        m.triangles.len(),
        if clean { "clean" } else { "defects found" }
    );
}
