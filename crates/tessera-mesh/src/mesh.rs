//! The [`Mesh`] type: f64 positions in millimetres, `u32` triangles, optional per-face tags.
//!
//! Triangles are counter-clockwise seen from outside (right-hand rule gives the outward normal).
//! Measures here are O(n) single passes.

use crate::MeshError;

/// Arrays at least this long are checked and bounded in parallel chunks.
const PARALLEL_MIN: usize = 1 << 16;

/// The most triangles a mesh may have (2^29, about 537 million: edge tables pack a triangle
/// index in 29 bits).
pub const MAX_TRIANGLES: usize = 1 << 29;

/// A triangle mesh.
///
/// ```
/// use tessera_mesh::Mesh;
/// let m = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
/// );
/// assert!((m.volume() - 1.0 / 6.0).abs() < 1e-12);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions in millimetres.
    pub positions: Vec<[f64; 3]>,
    /// Triangles as indices into `positions`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Optional per-face tag (same length as `triangles` when present), e.g. an OBJ group or a
    /// 3MF object index. Carried through welding, repair and cutting.
    pub face_tags: Option<Vec<u32>>,
}

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Aabb {
    /// Smallest corner.
    pub min: [f64; 3],
    /// Largest corner.
    pub max: [f64; 3],
}

impl Aabb {
    /// The empty box (min = +inf, max = -inf).
    pub const EMPTY: Aabb = Aabb {
        min: [f64::INFINITY; 3],
        max: [f64::NEG_INFINITY; 3],
    };

    /// Grows the box to contain `p`.
    #[inline]
    pub fn include(&mut self, p: [f64; 3]) {
        // comparisons rather than f64::min/max (which compile to longer NaN-aware sequences):
        // the same result, as a NaN coordinate compares false and is skipped either way
        for (k, &c) in p.iter().enumerate() {
            if c < self.min[k] {
                self.min[k] = c;
            }
            if c > self.max[k] {
                self.max[k] = c;
            }
        }
    }

    /// The box of `points` (empty for none). Four boxes grow side by side over interleaved
    /// points, so the comparisons do not wait on each other.
    pub fn of_points(points: &[[f64; 3]]) -> Aabb {
        let mut b = [Aabb::EMPTY; 4];
        let mut quads = points.chunks_exact(4);
        for q in quads.by_ref() {
            for (bi, p) in b.iter_mut().zip(q) {
                bi.include(*p);
            }
        }
        for p in quads.remainder() {
            b[0].include(*p);
        }
        b[0].union(&b[1]).union(&b[2].union(&b[3]))
    }

    /// Box containing both.
    pub fn union(&self, o: &Aabb) -> Aabb {
        let mut b = *self;
        for k in 0..3 {
            b.min[k] = b.min[k].min(o.min[k]);
            b.max[k] = b.max[k].max(o.max[k]);
        }
        b
    }

    /// True when nothing was included.
    pub fn is_empty(&self) -> bool {
        (0..3).any(|k| self.min[k] > self.max[k])
    }

    /// Edge lengths (0 for an empty box).
    pub fn size(&self) -> [f64; 3] {
        if self.is_empty() {
            return [0.0; 3];
        }
        [
            self.max[0] - self.min[0],
            self.max[1] - self.min[1],
            self.max[2] - self.min[2],
        ]
    }

    /// Centre point.
    pub fn center(&self) -> [f64; 3] {
        [
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
            0.5 * (self.min[2] + self.max[2]),
        ]
    }

    /// Length of the diagonal.
    pub fn diagonal(&self) -> f64 {
        let s = self.size();
        (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt()
    }
}

impl Mesh {
    /// A mesh from positions and triangles, without tags.
    pub fn new(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Self {
        Mesh {
            positions,
            triangles,
            face_tags: None,
        }
    }

    /// Checks that every index is in range, every coordinate finite and the tags have the
    /// right length. Readers call this; algorithms may assume it.
    pub fn validate(&self) -> Result<(), MeshError> {
        if self.positions.len() > u32::MAX as usize {
            return Err(MeshError::TooLarge(self.positions.len()));
        }
        if self.triangles.len() > MAX_TRIANGLES {
            return Err(MeshError::TooManyTriangles(self.triangles.len()));
        }
        // Fast whole-array tests (in parallel chunks for big meshes); the offending element
        // is looked for only when one fails.
        use rayon::prelude::*;
        let coords = self.positions.as_flattened();
        let finite = |c: &[f64]| c.iter().fold(true, |ok, x| ok & x.is_finite());
        let all_finite = if coords.len() >= PARALLEL_MIN {
            coords.par_chunks(PARALLEL_MIN).all(finite)
        } else {
            finite(coords)
        };
        if !all_finite {
            if let Some((i, p)) = self
                .positions
                .iter()
                .enumerate()
                .find(|(_, p)| !p.iter().all(|c| c.is_finite()))
            {
                return Err(MeshError::NonFinite {
                    vertex: i,
                    position: *p,
                });
            }
        }
        let n = self.positions.len() as u64;
        let idx = self.triangles.as_flattened();
        let max = |c: &[u32]| c.iter().copied().fold(0u32, u32::max);
        let top = if idx.len() >= PARALLEL_MIN {
            idx.par_chunks(PARALLEL_MIN).map(max).max().unwrap_or(0)
        } else {
            max(idx)
        };
        if !idx.is_empty() && top as u64 >= n {
            for (t, tri) in self.triangles.iter().enumerate() {
                for &v in tri {
                    if v as u64 >= n {
                        return Err(MeshError::IndexOutOfRange {
                            triangle: t,
                            index: v,
                            vertices: self.positions.len(),
                        });
                    }
                }
            }
        }
        if let Some(tags) = &self.face_tags {
            if tags.len() != self.triangles.len() {
                return Err(MeshError::TagCount {
                    tags: tags.len(),
                    triangles: self.triangles.len(),
                });
            }
        }
        Ok(())
    }

    /// The three corner positions of triangle `t`.
    #[inline]
    pub fn corners(&self, t: usize) -> [[f64; 3]; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Signed volume (positive for outward-facing closed shells), by the divergence theorem.
    /// Exact for a closed mesh up to rounding; translation-invariant because it is taken about
    /// the bounding-box centre.
    pub fn volume(&self) -> f64 {
        volume_of(&self.positions, &self.triangles)
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| self.triangle_area(t))
            .sum()
    }

    /// Area of triangle `t`.
    pub fn triangle_area(&self, t: usize) -> f64 {
        let [a, b, c] = self.corners(t);
        0.5 * norm(cross(sub(b, a), sub(c, a)))
    }

    /// Unnormalised normal (twice the area, outward for CCW triangles).
    pub fn triangle_normal(&self, t: usize) -> [f64; 3] {
        let [a, b, c] = self.corners(t);
        cross(sub(b, a), sub(c, a))
    }

    /// Bounding box of the referenced and unreferenced vertices alike.
    pub fn bbox(&self) -> Aabb {
        use rayon::prelude::*;
        let of = Aabb::of_points;
        if self.positions.len() >= PARALLEL_MIN {
            // min and max are exact in any order: the same box on any number of cores
            self.positions
                .par_chunks(PARALLEL_MIN / 4)
                .map(of)
                .reduce(|| Aabb::EMPTY, |a, b| a.union(&b))
        } else {
            of(&self.positions)
        }
    }

    /// Appends another mesh (indices shifted). Tags are kept when either side has them
    /// (missing ones become 0).
    pub fn append(&mut self, other: &Mesh) {
        let off = self.positions.len() as u32;
        let had = self.face_tags.is_some() || other.face_tags.is_some();
        if had {
            let n = self.triangles.len();
            let tags = self.face_tags.get_or_insert_with(|| vec![0; n]);
            match &other.face_tags {
                Some(o) => tags.extend_from_slice(o),
                None => tags.extend(std::iter::repeat_n(0, other.triangles.len())),
            }
        }
        self.positions.extend_from_slice(&other.positions);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + off, t[1] + off, t[2] + off]),
        );
    }

    /// Applies an affine map `p -> m * p + t` to every vertex; flips triangle order when the
    /// determinant is negative so the mesh stays outward-facing.
    pub fn transform(&mut self, m: [[f64; 3]; 3], t: [f64; 3]) {
        for p in &mut self.positions {
            let q = *p;
            for (r, row) in m.iter().enumerate() {
                p[r] = row[0] * q[0] + row[1] * q[1] + row[2] * q[2] + t[r];
            }
        }
        let det = dot(m[0], cross(m[1], m[2]));
        if det < 0.0 {
            for tri in &mut self.triangles {
                tri.swap(1, 2);
            }
        }
    }

    /// Moves every vertex by `t`.
    pub fn translate(&mut self, t: [f64; 3]) {
        for p in &mut self.positions {
            p[0] += t[0];
            p[1] += t[1];
            p[2] += t[2];
        }
    }

    /// Reverses the orientation of every triangle.
    pub fn flip(&mut self) {
        for tri in &mut self.triangles {
            tri.swap(1, 2);
        }
    }

    /// Drops unreferenced vertices, renumbering in first-use order. Returns the number removed.
    pub fn compact(&mut self) -> usize {
        let mut map = vec![u32::MAX; self.positions.len()];
        let mut out = Vec::with_capacity(self.positions.len());
        for tri in &mut self.triangles {
            for v in tri.iter_mut() {
                let m = &mut map[*v as usize];
                if *m == u32::MAX {
                    *m = out.len() as u32;
                    out.push(self.positions[*v as usize]);
                }
                *v = *m;
            }
        }
        let removed = self.positions.len() - out.len();
        self.positions = out;
        removed
    }

    /// The sub-mesh made of the given triangles (vertices compacted, tags carried).
    pub fn submesh(&self, tris: &[usize]) -> Mesh {
        let mut m = Mesh {
            positions: self.positions.clone(),
            triangles: tris.iter().map(|&t| self.triangles[t]).collect(),
            face_tags: self
                .face_tags
                .as_ref()
                .map(|tags| tris.iter().map(|&t| tags[t]).collect()),
        };
        m.compact();
        m
    }
}

pub use crate::vec3::{cross, dot, norm, sub};

/// Signed volume of the triangles `tris` over `positions` (a part of a bigger vertex array,
/// e.g. one component), about the bounding-box centre of `positions`: what
/// [`Mesh::volume`] computes for a whole mesh.
pub fn volume_of(positions: &[[f64; 3]], tris: &[[u32; 3]]) -> f64 {
    let c = Aabb::of_points(positions).center();
    let c = if c.iter().all(|x| x.is_finite()) {
        c
    } else {
        [0.0; 3]
    };
    let mut v = 0.0;
    for t in tris {
        let a = sub(positions[t[0] as usize], c);
        let b = sub(positions[t[1] as usize], c);
        let d = sub(positions[t[2] as usize], c);
        v += dot(a, cross(b, d));
    }
    v / 6.0
}

#[cfg(test)]
mod tests {

    #[test]
    fn validate_names_the_first_bad_vertex_and_index_small_and_big() {
        for spec in ["cube", "sphere?triangles=200000"] {
            let m = crate::demo::build(spec).unwrap();
            assert!(m.validate().is_ok(), "{spec}");
            let nv = m.positions.len();
            let mut bad = m.clone();
            bad.positions[nv - 3][1] = f64::NAN;
            bad.positions[nv - 1][2] = f64::INFINITY;
            match bad.validate() {
                Err(MeshError::NonFinite { vertex, .. }) => assert_eq!(vertex, nv - 3, "{spec}"),
                other => panic!("{spec}: {other:?}"),
            }
            let mut bad = m.clone();
            let nt = bad.triangles.len();
            bad.triangles[nt - 2][1] = nv as u32;
            bad.triangles[nt - 1][0] = u32::MAX;
            match bad.validate() {
                Err(MeshError::IndexOutOfRange {
                    triangle, index, ..
                }) => {
                    assert_eq!((triangle, index), (nt - 2, nv as u32), "{spec}")
                }
                other => panic!("{spec}: {other:?}"),
            }
            // the box is the same whichever way it is computed
            let mut b = Aabb::EMPTY;
            for p in &m.positions {
                b.include(*p);
            }
            assert_eq!(m.bbox(), b, "{spec}");
        }
    }

    use super::*;

    #[test]
    fn quantizing_cancels_opposite_fins() {
        // A thin bipyramid whose two apexes round to the same f32 point, beside a tetrahedron:
        // the bipyramid collapses into opposite triangle pairs that cancel; the tetra stays.
        let z = 1000.0;
        let mut m = Mesh::new(
            vec![
                [1000.0, 0.0, z],
                [1001.0, 0.0, z],
                [1000.0, 1.0, z],
                [1000.25, 0.25, z + 1e-7],
                [1000.25, 0.25, z - 1e-7],
            ],
            vec![
                [0, 1, 3],
                [1, 2, 3],
                [2, 0, 3],
                [1, 0, 4],
                [2, 1, 4],
                [0, 2, 4],
            ],
        );
        let t = crate::demo::cube(1.0);
        m.append(&t);
        assert!(crate::topology::check_closed(&m).is_ok());
        let (q, dropped) = m.quantized_f32();
        assert_eq!(dropped, 6);
        assert_eq!(q.triangles.len(), t.triangles.len());
        assert!(crate::topology::check_closed(&q).is_ok());
    }
}
