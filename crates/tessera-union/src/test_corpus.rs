//! Test support: the meshes of `../shared/corpus` and `../shared/corpus/thingi-dev` for the
//! unit tests that compare two searches on real uploads (each file as read, then after the
//! default repair).

use std::path::Path;
use tessera_mesh::Mesh;

/// Calls `f` on every readable corpus mesh of at most `max_triangles`, in file order, twice:
/// as read and after the default repair (one mesh in memory at a time). Panics when a corpus
/// folder cannot be listed (the tests calling this are ignored when the corpus is missing).
pub(crate) fn read_and_repaired(max_triangles: usize, mut f: impl FnMut(&Path, &Mesh)) {
    const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/corpus");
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
            if l.mesh.triangles.len() > max_triangles {
                continue;
            }
            let mut m = l.mesh;
            f(&p, &m);
            tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
            f(&p, &m);
        }
    }
}
