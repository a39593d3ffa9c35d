//! Shared generators and invariant checkers.
#![allow(dead_code)]

use tessera_triangulate::predicates::{incircle, orient2d, Sign};
use tessera_triangulate::Triangulation;

/// Small deterministic PRNG (xorshift64*).
pub struct Rng(pub u64);
impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

pub fn random_points(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut r = Rng(seed | 1);
    (0..n).map(|_| [r.f64(), r.f64()]).collect()
}

pub fn area2(pts: &[[f64; 2]], t: &[u32; 3]) -> f64 {
    let (a, b, c) = (pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]);
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Signed shoelace area of a loop.
pub fn loop_area(pts: &[[f64; 2]], lp: &[u32]) -> f64 {
    let mut s = 0.0;
    for i in 0..lp.len() {
        let (p, q) = (pts[lp[i] as usize], pts[lp[(i + 1) % lp.len()] as usize]);
        s += p[0] * q[1] - p[1] * q[0];
    }
    s / 2.0
}

pub fn all_ccw(pts: &[[f64; 2]], tris: &[[u32; 3]]) {
    for t in tris {
        let o = orient2d(pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]);
        assert!(o == Sign::Positive, "triangle {t:?} not strictly CCW");
    }
}

/// Every directed edge at most once; every loop edge present (in some direction).
pub fn check_edges(tris: &[[u32; 3]], loops: &[Vec<u32>]) {
    let mut set = std::collections::HashSet::new();
    for t in tris {
        for k in 0..3 {
            assert!(set.insert((t[k], t[(k + 1) % 3])), "directed edge twice");
        }
    }
    for l in loops {
        for i in 0..l.len() {
            let (a, b) = (l[i], l[(i + 1) % l.len()]);
            assert!(
                set.contains(&(a, b)) || set.contains(&(b, a)),
                "constraint {a}-{b} missing"
            );
        }
    }
}

/// Structural + exact empty-circle check of a Delaunay triangulation.
pub fn check_delaunay(t: &Triangulation) {
    let p = &t.points;
    all_ccw(p, &t.triangles);
    for (i, tri) in t.triangles.iter().enumerate() {
        for k in 0..3 {
            let n = t.neighbors[i][k];
            if n == u32::MAX {
                continue;
            }
            let nt = t.triangles[n as usize];
            let j = (0..3)
                .find(|&j| t.neighbors[n as usize][j] == i as u32)
                .expect("symmetric");
            assert_eq!(nt[(j + 1) % 3], tri[(k + 2) % 3]);
            assert_eq!(nt[(j + 2) % 3], tri[(k + 1) % 3]);
            let d = nt[j];
            let ic = incircle(
                p[tri[0] as usize],
                p[tri[1] as usize],
                p[tri[2] as usize],
                p[d as usize],
            );
            assert!(
                ic != Sign::Positive,
                "edge opposite {k} of triangle {i} not Delaunay"
            );
        }
    }
    // Euler: T = 2V - 2 - H (H hull vertices) for the kept points
    let kept = (0..p.len()).filter(|&i| t.merged[i] == i as u32).count();
    let hull = t.hull_edges().len();
    assert_eq!(t.triangles.len(), 2 * kept - 2 - hull, "Euler count");
    // vertex-triangle CSR consistent
    for (ti, tri) in t.triangles.iter().enumerate() {
        for &v in tri {
            assert!(t.triangles_around(v).contains(&(ti as u32)));
        }
    }
}

pub fn sorted_triples(tris: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut v: Vec<[u32; 3]> = tris
        .iter()
        .map(|t| {
            let mut s = *t;
            s.sort();
            s
        })
        .collect();
    v.sort();
    v
}
