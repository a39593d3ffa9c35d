//! The planes the peer scripts cut with (`../shared/peers/_common.py`, `planes_for`): `k`
//! planes along z at equal slab heights, shifted by 0.00123 of the height so they miss the
//! generated vertex rings. Shared by the benchmark, the `cut_stl` example and the oracle test,
//! so all three cut exactly what the peers cut.

/// Offsets (along +z) of the peers' `k` planes for `mesh`.
pub fn peer_offsets(mesh: &tessera_mesh::Mesh, k: usize) -> Vec<f64> {
    let b = mesh.bbox();
    let (lo, h) = (b.min[2], b.max[2] - b.min[2]);
    (0..k)
        .map(|i| lo + h * ((i + 1) as f64 / (k + 1) as f64 + 0.00123))
        .collect()
}
