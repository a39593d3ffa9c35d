//! Times a cut into ten slabs of a ~1M-triangle model with and without automatic dowels, side
//! by side in one run (`scripts/bench_connectors.sh` builds it in release and runs it).
//!
//! Usage: `bench_connect [MODEL] [RUNS] [SET]` (MODEL a demo spelling, default
//! `totem?triangles=1000000`; RUNS default 3; SET a cutting set as `kind:text`, default
//! `slabs:z:10`, e.g. `shells:cylinder:z:3` for curved caps). Prints the medians and the ratio.

use std::time::Instant;
use tessera_connect::{connect, ConnectorSpec};
use tessera_cut::{cut, CutOptions, CutSet};

/// CPU time (user + system, every thread) of this process so far, in seconds, from
/// /proc/self/stat (clock ticks, assumed 100 per second); 0 where that is not available.
fn cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // fields after the command name in parentheses: state is field 3, utime 14, stime 15
    let rest = s.rsplit_once(')').map_or("", |r| r.1);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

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
    let set_text = args.get(3).map_or("slabs:z:10", |s| s.as_str());
    let Some((kind, text)) = set_text.split_once(':') else {
        eprintln!("{set_text}: a cutting set is `kind:text`, e.g. slabs:z:10");
        std::process::exit(2);
    };
    let sets = match CutSet::parse(kind, text) {
        Ok(s) => [s],
        Err(e) => {
            eprintln!("{set_text}: {e}");
            std::process::exit(2);
        }
    };
    let spec = ConnectorSpec::parse("dowel:d=5,depth=6,clearance=0.15").expect("spec");
    let opts = CutOptions::default();
    let (mut plain, mut with, mut conn_only) = (Vec::new(), Vec::new(), Vec::new());
    let (mut cpu_plain, mut cpu_with, mut cpu_conn) = (Vec::new(), Vec::new(), Vec::new());
    let mut placed = 0;
    for _ in 0..runs {
        let (t, u) = (Instant::now(), cpu_seconds());
        let r = cut(&mesh, &sets, &opts).expect("cut");
        plain.push(t.elapsed().as_secs_f64());
        cpu_plain.push(cpu_seconds() - u);
        drop(r);
        let (t, u) = (Instant::now(), cpu_seconds());
        let mut r = cut(&mesh, &sets, &opts).expect("cut");
        let (t2, u2) = (Instant::now(), cpu_seconds());
        let rep = connect(&mut r, std::slice::from_ref(&spec)).expect("connect");
        conn_only.push(t2.elapsed().as_secs_f64());
        cpu_conn.push(cpu_seconds() - u2);
        with.push(t.elapsed().as_secs_f64());
        cpu_with.push(cpu_seconds() - u);
        placed = rep.connectors.len();
    }
    let (a, b, c) = (median(plain), median(with), median(conn_only));
    let (ca, cb, cc) = (median(cpu_plain), median(cpu_with), median(cpu_conn));
    println!(
        "model demo:{model} ({} triangles), {kind} {text}, {runs} runs, medians:",
        mesh.triangles.len()
    );
    println!("  cut                 {a:.3} s");
    println!("  cut + dowels        {b:.3} s  ({placed} dowels; connect alone {c:.3} s)");
    println!(
        "  ratio               {:.3} (+{:.1} %)",
        b / a,
        100.0 * (b / a - 1.0)
    );
    println!(
        "  CPU time (all threads): cut {ca:.2} s, cut + dowels {cb:.2} s (connect {cc:.2} s), ratio {:.3}",
        cb / ca.max(1e-9)
    );
}
