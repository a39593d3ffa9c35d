//! Differential test against manifold3d's `split_by_plane` (peer script in
//! `../shared/peers/cut_manifold.py`), with the Python the build probe found
//! (`$TESSERA_PEERS_PY`, else the project-local `.venv-peers`; see tools/probe). Ignored when
//! the peers or `../shared` are missing.

use std::path::PathBuf;
use std::process::Command;
use tessera_cut::{cut, CutOptions, CutSet};

#[path = "../support/peer_planes.rs"]
mod peer_planes;

fn peers_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/peers"
    ))
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared beside the repo (its peer scripts)"
)]
#[cfg_attr(
    tessera_missing_peers,
    ignore = "needs manifold3d in .venv-peers: sh tools/interop/install.sh --peers"
)]
fn piece_volumes_match_manifold3d() {
    let py = env!("TESSERA_PEERS_PYTHON");
    let dir = std::env::temp_dir().join(format!("tessera-cut-oracle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let models = [
        ("sphere", tessera_mesh::demo::sphere(25.0, 96)),
        ("torus", tessera_mesh::demo::torus(30.0, 10.0, 96)),
        ("vase", tessera_mesh::demo::vase(96)),
    ];
    for (name, m) in models {
        let path = dir.join(format!("{name}.stl"));
        // write f32 STL and cut what manifold3d reads: the f32-rounded, welded mesh
        tessera_io::write_path(&path, &m, &tessera_io::WriteOptions::default()).unwrap();
        let mut m = tessera_io::read_path(&path).unwrap().mesh;
        tessera_mesh::weld::weld(&mut m, None);
        for planes in [1usize, 9] {
            let out = Command::new(py)
                .arg(peers_dir().join("cut_manifold.py"))
                .arg(&path)
                .arg("--planes")
                .arg(planes.to_string())
                .arg("--check")
                .output()
                .expect("run the peer python");
            let text = String::from_utf8_lossy(&out.stdout);
            let line = text
                .lines()
                .rev()
                .find(|l| l.starts_with('{'))
                .unwrap_or_else(|| {
                    panic!(
                        "no JSON from peer: {text} {}",
                        String::from_utf8_lossy(&out.stderr)
                    )
                });
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            let theirs: Vec<f64> = v["piece_volumes"]
                .as_array()
                .unwrap_or_else(|| panic!("no volumes in {line}"))
                .iter()
                .filter_map(|x| x.as_f64())
                .collect();
            let offsets = peer_planes::peer_offsets(&m, planes);
            let text = format!(
                "z:{}",
                offsets
                    .iter()
                    .map(|o| format!("{o:?}"))
                    .collect::<Vec<_>>()
                    .join(",")
            );
            let r = cut(
                &m,
                &[CutSet::parse("offsets", &text).unwrap()],
                &CutOptions::default(),
            )
            .unwrap();
            let mut ours: Vec<f64> = r.pieces.iter().map(|p| p.mesh.volume()).collect();
            let mut theirs = theirs;
            ours.sort_by(f64::total_cmp);
            theirs.sort_by(f64::total_cmp);
            assert_eq!(
                ours.len(),
                theirs.len(),
                "{name} {planes}: {ours:?} vs {theirs:?}"
            );
            for (a, b) in ours.iter().zip(&theirs) {
                assert!(
                    (a - b).abs() <= 1e-6 * a.abs().max(1.0),
                    "{name}: {a} vs {b}"
                );
            }
            eprintln!(
                "{name} planes={planes}: {} pieces agree with manifold3d",
                ours.len()
            );
        }
    }
}
