fn main() {
    for path in std::env::args().skip(1) {
        let l = tessera_io::read_path(std::path::Path::new(&path)).unwrap();
        let mut m = l.mesh;
        let r = tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
        for l in r.lines() {
            println!("  {l}");
        }
        println!("  remaining: {}", r.remaining);
        let mut by: std::collections::HashMap<(u32, u32), Vec<usize>> = Default::default();
        for (t, tri) in m.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                by.entry((a.min(b), a.max(b))).or_default().push(t);
            }
        }
        for (e, ts) in &by {
            if ts.len() > 2 {
                println!(
                    "edge {e:?} {:?} {:?}",
                    m.positions[e.0 as usize], m.positions[e.1 as usize]
                );
                for &t in ts {
                    let tri = m.triangles[t];
                    println!("   t{t} {tri:?} {:?}", tri.map(|v| m.positions[v as usize]));
                }
            }
        }
    }
}
