//! Shared helpers: invariant checks and small generators (voxel solids).

use tessera_cut::{CutResult, FaceOrigin};
use tessera_mesh::Mesh;

/// Checks every invariant of a cut of a closed input: each piece closed, oriented, positive
/// volume; volumes sum to the input's (1e-9 relative); each cap's area equals the
/// cross-section area computed independently from its loops (Newell / shoelace with the
/// loops' own orientation, so holes subtract); surface faces cover the input area.
pub fn check_cut(input: &Mesh, r: &CutResult) {
    check_pieces(input, r);
    for c in &r.caps {
        let mut a = [0.0; 3];
        for l in &c.loops {
            for i in 0..l.len() {
                let p = l[i];
                let q = l[(i + 1) % l.len()];
                a[0] += p[1] * q[2] - p[2] * q[1];
                a[1] += p[2] * q[0] - p[0] * q[2];
                a[2] += p[0] * q[1] - p[1] * q[0];
            }
        }
        let section = 0.5 * (a[0] * c.normal[0] + a[1] * c.normal[1] + a[2] * c.normal[2]);
        // The loops run clockwise seen from the positive side: the signed area is negative.
        assert!(
            (section.abs() - c.area).abs() <= 1e-9 * c.area.max(1e-12) + 1e-12,
            "cap set {} plane {}: triangles {} vs loops {}",
            c.set,
            c.plane,
            c.area,
            section
        );
        assert!(section <= 0.0, "loop orientation: {section}");
    }
}

/// The invariants of any cut (planar or curved) of a closed input: each piece closed,
/// oriented, positive volume, one origin per face; volumes sum to the input's (1e-9
/// relative); surface faces cover the input area; cap faces are each cap's area twice;
/// neighbours are symmetric.
pub fn check_pieces(input: &Mesh, r: &CutResult) {
    let vin = input.volume();
    let scale = vin.abs().max(input.bbox().diagonal().powi(3) * 1e-6);
    // Touching sheets moved apart for writing change volumes and areas by what the warning
    // reports (a bound on any subset of faces), itself bounded by what the file's own f32
    // rounding may move: one f32 step at the largest coordinate times the area (volume) or
    // the edge lengths (area).
    let moved = r
        .warnings
        .iter()
        .find_map(|w| match w {
            tessera_cut::CutWarning::TouchingMoved(s) => Some(s.clone()),
            _ => None,
        })
        .unwrap_or_default();
    let big = input
        .positions
        .iter()
        .flat_map(|p| p.iter())
        .fold(0.0f64, |a, &c| a.max(c.abs())) as f32;
    let step = (f32::from_bits(big.to_bits() + 1) - big) as f64;
    let edges: f64 = (0..input.triangles.len())
        .map(|t| {
            let [a, b, c] = input.corners(t);
            tessera_mesh::vec3::norm(tessera_mesh::vec3::sub(b, a))
                + tessera_mesh::vec3::norm(tessera_mesh::vec3::sub(c, b))
                + tessera_mesh::vec3::norm(tessera_mesh::vec3::sub(a, c))
        })
        .sum();
    assert!(
        moved.area_moved <= step * edges && moved.volume_moved <= step * input.area(),
        "touching sheets moved more than f32 rounding would: {moved:?}"
    );
    let mut sum = 0.0;
    for (i, p) in r.pieces.iter().enumerate() {
        if let Err(e) = tessera_mesh::topology::check_closed(&p.mesh) {
            panic!("piece {i} not closed: {e}");
        }
        let w = tessera_mesh::WrittenCheck::of(&p.mesh);
        assert!(w.closed, "piece {i} not closed as written: {}", w.defects());
        let v = p.mesh.volume();
        assert!(v > 0.0, "piece {i} has volume {v}");
        assert_eq!(p.origins.len(), p.mesh.triangles.len());
        sum += v;
    }
    assert!(
        (sum - vin).abs() <= 1e-9 * scale + moved.volume_moved,
        "volumes {sum} vs input {vin} (rel {})",
        (sum - vin) / vin
    );
    // Surface faces' area sums to the input's.
    let mut surf = 0.0;
    for p in &r.pieces {
        for (f, o) in p.origins.iter().enumerate() {
            if let FaceOrigin::Surface { source_face } = o.unpack() {
                assert!((source_face as usize) < input.triangles.len());
                surf += p.mesh.triangle_area(f);
            }
        }
    }
    let ain = input.area();
    assert!(
        (surf - ain).abs() <= 1e-9 * ain + moved.area_moved,
        "surface area {surf} vs {ain}"
    );
    // Each cap area appears once on each side.
    let cap_total: f64 = r.caps.iter().map(|c| c.area).sum();
    let mut cap_faces = 0.0;
    for p in &r.pieces {
        for (f, o) in p.origins.iter().enumerate() {
            if o.is_cap() {
                cap_faces += p.mesh.triangle_area(f);
            }
        }
    }
    // Later sets may cut earlier caps: the areas still add up.
    assert!(
        (cap_faces - 2.0 * cap_total).abs() <= 1e-9 * cap_total.max(1.0) + moved.area_moved,
        "cap faces {cap_faces} vs 2 x {cap_total}"
    );
    // Neighbour relation is symmetric.
    for (i, p) in r.pieces.iter().enumerate() {
        for &n in &p.neighbors {
            assert!(r.pieces[n as usize].neighbors.contains(&(i as u32)));
        }
    }
}

/// A closed mesh of the union of unit voxels (integer coordinates, faces between filled and
/// empty cells, outward normals). Callers avoid edge-only contacts.
pub fn voxels(cells: &[[i32; 3]]) -> Mesh {
    use std::collections::{HashMap, HashSet};
    let filled: HashSet<[i32; 3]> = cells.iter().copied().collect();
    let mut index: HashMap<[i32; 3], u32> = HashMap::new();
    let mut m = Mesh::default();
    let mut vid = |p: [i32; 3], m: &mut Mesh| -> u32 {
        *index.entry(p).or_insert_with(|| {
            m.positions.push([p[0] as f64, p[1] as f64, p[2] as f64]);
            (m.positions.len() - 1) as u32
        })
    };
    let mut sorted: Vec<[i32; 3]> = filled.iter().copied().collect();
    sorted.sort();
    for c in sorted {
        for axis in 0..3 {
            for dir in [-1i32, 1] {
                let mut nb = c;
                nb[axis] += dir;
                if filled.contains(&nb) {
                    continue;
                }
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let mut base = c;
                if dir > 0 {
                    base[axis] += 1;
                }
                let corner = |du: i32, dv: i32| {
                    let mut p = base;
                    p[u] += du;
                    p[v] += dv;
                    p
                };
                let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                let ids: Vec<u32> = q.iter().map(|p| vid(*p, &mut m)).collect();
                // (u, v, axis) is right-handed: CCW in (u, v) faces +axis.
                if dir > 0 {
                    m.triangles.push([ids[0], ids[1], ids[2]]);
                    m.triangles.push([ids[0], ids[2], ids[3]]);
                } else {
                    m.triangles.push([ids[0], ids[2], ids[1]]);
                    m.triangles.push([ids[0], ids[3], ids[2]]);
                }
            }
        }
    }
    m
}

/// Box of voxels `[x0, x1) × [y0, y1) × [z0, z1)`.
pub fn block(x: (i32, i32), y: (i32, i32), z: (i32, i32)) -> Vec<[i32; 3]> {
    let mut v = Vec::new();
    for i in x.0..x.1 {
        for j in y.0..y.1 {
            for k in z.0..z.1 {
                v.push([i, j, k]);
            }
        }
    }
    v
}

/// A small deterministic generator (SplitMix64).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    pub fn unit(&mut self) -> [f64; 3] {
        loop {
            let v = [
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            ];
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if l > 0.1 && l <= 1.0 {
                return [v[0] / l, v[1] / l, v[2] / l];
            }
        }
    }
}
