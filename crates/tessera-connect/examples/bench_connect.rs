//! Times a cut into ten slabs of a ~1M-triangle model with and without automatic dowels, side
//! by side in one run (`scripts/bench_connectors.sh` builds it in release and runs it).
//!
//! Usage: `bench_connect [MODEL] [RUNS]` (MODEL a demo spelling, default
//! `totem?triangles=1000000`; RUNS default 3). Prints the medians and the ratio.

use std::time::Instant;
use tessera_connect::{connect, ConnectorSpec};
use tessera_cut::{cut, CutOptions, CutSet};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = args
        .get(1)
        .map_or("totem?triangles=1000000", |s| s.as_str());
    let runs: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3);
    let mesh = match tessera_mesh::demo::build(model) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{model}: {e}");
            std::process::exit(2);
        }
    };
    let sets = [CutSet::parse("slabs", "z:10").expect("slabs z:10")];
    let spec = ConnectorSpec::parse("dowel:d=5,depth=6,clearance=0.15").expect("spec");
    let opts = CutOptions::default();
    let (mut plain, mut with, mut conn_only) = (Vec::new(), Vec::new(), Vec::new());
    let mut placed = 0;
    for _ in 0..runs {
        let t = Instant::now();
        let r = cut(&mesh, &sets, &opts).expect("cut");
        plain.push(t.elapsed().as_secs_f64());
        drop(r);
        let t = Instant::now();
        let mut r = cut(&mesh, &sets, &opts).expect("cut");
        let t2 = Instant::now();
        let rep = connect(&mut r, std::slice::from_ref(&spec)).expect("connect");
        conn_only.push(t2.elapsed().as_secs_f64());
        with.push(t.elapsed().as_secs_f64());
        placed = rep.connectors.len();
    }
    let (a, b, c) = (median(plain), median(with), median(conn_only));
    println!(
        "model demo:{model} ({} triangles), slabs z:10, {runs} runs, medians:",
        mesh.triangles.len()
    );
    println!("  cut                 {a:.3} s");
    println!("  cut + dowels        {b:.3} s  ({placed} dowels; connect alone {c:.3} s)");
    println!(
        "  ratio               {:.3} (+{:.1} %)",
        b / a,
        100.0 * (b / a - 1.0)
    );
}
