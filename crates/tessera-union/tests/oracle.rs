//! Differential test against manifold3d: our self-union of overlapping shells against
//! manifold3d's union of the same shells given separately (peer script
//! `scripts/union_manifold.py`, run with the Python the build probe found: `$TESSERA_PEERS_PY`,
//! else the project-local `.venv-peers`; see tools/probe). Ignored when the peers are missing.

use std::process::Command;
use tessera_mesh::{demo, Mesh, TopologyReport};

fn rotate_x90(m: &mut Mesh, t: [f64; 3]) {
    m.transform([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]], t);
}

#[test]
#[cfg_attr(
    tessera_missing_peers,
    ignore = "needs manifold3d in .venv-peers: sh tools/interop/install.sh --peers"
)]
fn union_volumes_match_manifold3d() {
    let py = env!("TESSERA_PEERS_PYTHON");
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scripts/union_manifold.py"
    );
    let dir = std::env::temp_dir().join(format!("tessera-union-oracle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut s2 = demo::sphere(10.0, 64);
    s2.translate([7.3, 1.1, 0.7]);
    let mut t2 = demo::torus(10.0, 3.0, 64);
    rotate_x90(&mut t2, [5.0, 0.3, 3.1]);
    let mut c2 = demo::cube(10.0);
    c2.translate([3.3, 2.7, 4.1]);
    let mut s3 = demo::sphere(6.0, 48);
    s3.translate([-4.0, 2.0, 5.0]);
    let cases: Vec<(&str, Vec<Mesh>)> = vec![
        ("spheres", vec![demo::sphere(10.0, 64), s2]),
        ("tori", vec![demo::torus(10.0, 3.0, 64), t2]),
        ("cubes and a sphere", vec![demo::cube(10.0), c2, s3]),
    ];
    for (name, shells) in cases {
        let mut joined = Mesh::default();
        let mut args = Vec::new();
        for (i, s) in shells.iter().enumerate() {
            let path = dir.join(format!("{}-{i}.stl", name.replace(' ', "-")));
            tessera_io::write_path(&path, s, &tessera_io::WriteOptions::default()).unwrap();
            // union what manifold3d reads: the f32-rounded, welded shells
            let mut m = tessera_io::read_path(&path).unwrap().mesh;
            tessera_mesh::weld::weld(&mut m, None);
            joined.append(&m);
            args.push(path);
        }
        tessera_mesh::weld::weld(&mut joined, None);
        let (u, _) = tessera_union::union(&joined, &Default::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let t = TopologyReport::of(&u);
        assert!(t.closed && t.oriented, "{name}: {}", t.defects());
        let out = Command::new(py)
            .arg(script)
            .args(&args)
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
        let theirs = v["volume"]
            .as_f64()
            .unwrap_or_else(|| panic!("no volume in {line}"));
        let ours = u.volume();
        assert!(
            (ours - theirs).abs() <= 1e-6 * theirs,
            "{name}: our union {ours} vs manifold3d {theirs}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
