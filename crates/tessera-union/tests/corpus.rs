//! The corpus (`../shared/corpus` and `../shared/corpus/thingi-dev`): every mesh that is closed
//! after the default repair and has crossing triangles or nested shells is unioned; the
//! result must be closed and oriented as written, and cutting it by the six kinds of
//! cutting set must give pieces closed as written whose volumes sum to the union's (1e-9
//! relative), or a typed refusal.

use tessera_cut::{cut, CutOptions, CutSet};
use tessera_mesh::{Mesh, TopologyReport, WrittenCheck};

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/corpus");

fn meshes() -> Vec<(String, Mesh)> {
    let mut out = Vec::new();
    for dir in [CORPUS.to_string(), format!("{CORPUS}/thingi-dev")] {
        let rd = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{dir}: {e}"));
        let mut paths: Vec<_> = rd.filter_map(|e| e.ok()).map(|e| e.path()).collect();
        paths.sort();
        for p in paths {
            if p.is_dir() || p.extension().is_some_and(|e| e == "tsv" || e == "md") {
                continue;
            }
            let Ok(l) = tessera_io::read_path(&p) else {
                continue;
            };
            if l.mesh.triangles.len() > 300_000 {
                continue;
            }
            let mut m = l.mesh;
            let r = tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
            m.compact();
            if r.remaining.is_empty() {
                out.push((p.file_name().unwrap().to_string_lossy().into_owned(), m));
            }
        }
    }
    out
}

fn sets(m: &Mesh) -> Vec<(&'static str, String)> {
    let b = m.bbox();
    let c = b.center();
    let d = b.diagonal();
    vec![
        ("plane", format!("{},{},{}:0.3,0.5,1", c[0], c[1], c[2])),
        ("slabs", "z:4".into()),
        ("radial", "z:4".into()),
        ("shells", "cylinder:z:2".into()),
        ("shells", "sphere:1".into()),
        (
            "wave",
            format!("z:amplitude={},wavelength={}", d / 25.0, d / 3.0),
        ),
    ]
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo"
)]
fn corpus_unions_are_closed_and_cut_closed() {
    let mut unioned = 0;
    let mut refused = Vec::new();
    let mut union_refused = Vec::new();
    for (name, m) in meshes() {
        let i = tessera_union::inspect(&m);
        if !i.needs_union() {
            continue;
        }
        let (u, rep) = match tessera_union::union(&m, &Default::default()) {
            Ok(x) => x,
            // a named limit is a refusal with its reason (the pipeline's `auto` then cuts the
            // mesh as it is, with a warning); anything else on a closed mesh is a bug
            Err(
                e @ (tessera_union::UnionError::ClusterTooLarge { .. }
                | tessera_union::UnionError::Arrangement { .. }),
            ) => {
                union_refused.push(format!("{name}: union refused: {e}"));
                continue;
            }
            Err(e) => panic!("{name}: the union failed on a closed (PWN) mesh: {e}"),
        };
        unioned += 1;
        let t = TopologyReport::of(&u);
        assert!(
            t.boundary_edges == 0 && t.inconsistent_edges == 0 && u.volume() > 0.0,
            "{name}: {}",
            t.defects()
        );
        assert!(rep.changed, "{name}");
        let w = WrittenCheck::of(&u);
        if !w.manifold {
            // touching sheets: the cut's written check must separate or refuse, never lie
            eprintln!("{name}: union not a 2-manifold as written: {}", w.defects());
        }
        let vol = u.volume();
        for (kind, text) in sets(&u) {
            let set = CutSet::parse(kind, &text).unwrap_or_else(|e| panic!("{kind} {text}: {e}"));
            match cut(&u, &[set], &CutOptions::default()) {
                Ok(r) => {
                    let mut sum = 0.0;
                    for (k, p) in r.pieces.iter().enumerate() {
                        let w = WrittenCheck::of(&p.mesh);
                        assert!(w.closed, "{name} {kind} {text}: piece {k}: {}", w.defects());
                        sum += p.mesh.volume();
                    }
                    assert!(
                        (sum - vol).abs() <= 1e-9 * vol,
                        "{name} {kind} {text}: volumes {sum} vs {vol}"
                    );
                }
                Err(e) => refused.push(format!("{name} {kind} {text}: {e}")),
            }
        }
    }
    for r in refused.iter().chain(&union_refused) {
        eprintln!("refused: {r}");
    }
    // Known weakness (issue 12, open): on the meshes the finishing repair now hands it, the
    // union refuses six by name and writes nothing wrong: teapot (a hole fill overlapping a
    // face: 171 coplanar triangles, over the cluster limit) and five where two crossing
    // points round onto one point of a face's plane (thingi10k-40921, 42293, 449816, 49883,
    // 49889; the last three unioned with the repair before it). More is a regression.
    assert!(union_refused.len() <= 6, "{union_refused:#?}");
    assert!(
        unioned >= 4,
        "only {unioned} corpus meshes needed the union"
    );
}
