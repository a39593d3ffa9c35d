//! Runs `tessera_union::inspect` on a file many times (for a profiler):
//! `inspect_loop FILE [RUNS]`.

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("a mesh file");
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(10);
    let l = tessera_io::read_path_with(
        std::path::Path::new(&path),
        &tessera_io::ReadOptions { weld_exact: true },
    )
    .expect("read the mesh");
    let mut m = l.mesh;
    tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
    let mut n = 0;
    for _ in 0..runs {
        n += tessera_union::inspect(&m).intersecting_pairs;
    }
    println!("{n}");
}
