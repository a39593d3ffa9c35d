//! Repairs and unions mesh files, printing what happened (a diagnostic for the corpus).
//!
//! `cargo run --release -p tessera-union --example union_file -- FILE...`

fn main() {
    for path in std::env::args().skip(1) {
        let l = match tessera_io::read_path(std::path::Path::new(&path)) {
            Ok(l) => l,
            Err(e) => {
                println!("{path}: read: {e}");
                continue;
            }
        };
        let mut m = l.mesh;
        let t = std::time::Instant::now();
        let r = tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
        m.compact();
        let tr = t.elapsed().as_secs_f64();
        let topo = tessera_mesh::TopologyReport::of(&m);
        if !r.remaining.is_empty() && (topo.boundary_edges > 0 || topo.inconsistent_edges > 0) {
            println!("{path}: repair leaves {:?} ({tr:.2}s)", r.remaining);
            continue;
        }
        let t = std::time::Instant::now();
        let i = tessera_union::inspect(&m);
        if !i.needs_union() {
            println!("{path}: clean ({} triangles)", m.triangles.len());
            continue;
        }
        match tessera_union::union(&m, &Default::default()) {
            Ok((u, rep)) => {
                let w = tessera_mesh::WrittenCheck::of(&u);
                println!(
                    "{path}: unioned {} -> {} triangles, volume {:.6} -> {:.6}, pairs {}, touching {}, written closed {} manifold {} ({:.2}s)",
                    rep.triangles_in,
                    rep.triangles_out,
                    m.volume(),
                    u.volume(),
                    i.intersecting_pairs,
                    rep.touching_edges,
                    w.closed,
                    w.manifold,
                    t.elapsed().as_secs_f64()
                );
            }
            Err(e) => println!("{path}: union refused: {e:?}"),
        }
    }
}
