//! Shared helpers: corpus paths, temp dirs, small mesh builders.

use std::path::PathBuf;

use tessera_io::Mesh;

/// The shared corpus directory.
pub fn corpus_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/corpus"
    ))
}

/// A corpus file.
pub fn corpus(name: &str) -> PathBuf {
    corpus_dir().join(name)
}

/// A fresh temporary directory unique to this test.
pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tessera-io-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create temp dir");
    d
}

/// A closed tetrahedron.
pub fn tetra() -> Mesh {
    Mesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    )
}

/// A binary STL from triangles given as corner coordinates.
pub fn binary_stl(header: &[u8], tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut b = vec![b' '; 80];
    b[..header.len().min(80)].copy_from_slice(&header[..header.len().min(80)]);
    b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend_from_slice(&[0u8; 12]);
        for p in t {
            for c in p {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

/// The corners of every triangle, rounded to f32 (what an STL stores).
pub fn corners_f32(m: &Mesh) -> Vec<[[f32; 3]; 3]> {
    (0..m.triangles.len())
        .map(|t| m.corners(t).map(|p| p.map(|c| c as f32)))
        .collect()
}
