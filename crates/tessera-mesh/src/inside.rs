//! Point-in-solid test for closed meshes: the parity of exact ray–triangle crossings.
//!
//! A ray from `q` to a far point is tested against every triangle with exact orientation
//! predicates ([`tessera_predicates::orient3d`]): a crossing needs `q` and the far point
//! strictly on opposite sides of the triangle's plane and the ray's line strictly inside the
//! triangle's three edges. A ray that touches an edge, a vertex or lies in a triangle's plane
//! is degenerate and another direction is tried; after several degenerate directions the
//! answer is `None` (the caller reports it). Nested shells (cavities) count correctly.
//!
//! Complexity: O(n) exact predicates per direction tried.

use crate::Mesh;
use tessera_predicates::{orient3d, Sign};

/// Ray directions tried in turn (irrational-looking, pairwise far apart).
const DIRS: [[f64; 3]; 6] = [
    [0.577_215_664_9, 0.618_033_988_7, 0.534_819_4],
    [-0.311_029_995_7, 0.683_147_180_5, -0.654_321_9],
    [0.881_373_587, -0.267_949_192, 0.389_056_1],
    [-0.717_106_781, -0.404_213_562, 0.572_357_8],
    [0.123_456_789, -0.987_654_321, -0.097_531_1],
    [-0.953_674_316, 0.186_813_2, -0.236_067_9],
];

/// Whether `q` lies inside the closed mesh; `None` when every ray tried was degenerate.
///
/// ```
/// let cube = tessera_mesh::demo::cube(10.0);
/// let c = cube.bbox().center();
/// assert_eq!(tessera_mesh::inside::contains(&cube, c), Some(true));
/// assert_eq!(tessera_mesh::inside::contains(&cube, [100.0, 0.0, 0.0]), Some(false));
/// ```
pub fn contains(mesh: &Mesh, q: [f64; 3]) -> Option<bool> {
    contains_in(&mesh.positions, &mesh.triangles, q)
}

/// Is `p` inside the shell made of the triangles `tris` of `mesh` (exact ray parity;
/// undecidable probes count as outside)? For a closed shell this is the magnitude of its
/// winding number at `p`.
///
/// ```
/// let cube = tessera_mesh::demo::cube(10.0);
/// let all: Vec<usize> = (0..cube.triangles.len()).collect();
/// assert!(tessera_mesh::inside::shell_contains(&cube, &all, cube.bbox().center()));
/// ```
pub fn shell_contains(mesh: &Mesh, tris: &[usize], p: [f64; 3]) -> bool {
    let sub: Vec<[u32; 3]> = tris.iter().map(|&t| mesh.triangles[t]).collect();
    contains_in(&mesh.positions, &sub, p) == Some(true)
}

/// [`contains`] for the triangles `tris` over `pos` (a part of a bigger vertex array).
pub fn contains_in(pos: &[[f64; 3]], tris: &[[u32; 3]], q: [f64; 3]) -> Option<bool> {
    let mut b = crate::Aabb::EMPTY;
    for t in tris {
        for &v in t {
            b.include(pos[v as usize]);
        }
    }
    let reach = 4.0
        * (b.diagonal()
            + (q[0] - b.min[0]).abs()
            + (q[1] - b.min[1]).abs()
            + (q[2] - b.min[2]).abs()
            + 1.0);
    'dirs: for d in DIRS {
        let far = [
            q[0] + reach * d[0],
            q[1] + reach * d[1],
            q[2] + reach * d[2],
        ];
        let mut crossings = 0usize;
        for t in tris {
            let (a, bb, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
            let s1 = orient3d(a, bb, c, q);
            let s2 = orient3d(a, bb, c, far);
            if s1 == Sign::Zero && s2 == Sign::Zero {
                // the ray lies in the triangle's plane: degenerate, try another direction
                continue 'dirs;
            }
            if s1 == s2 {
                continue;
            }
            let o1 = orient3d(q, far, a, bb);
            let o2 = orient3d(q, far, bb, c);
            let o3 = orient3d(q, far, c, a);
            if o1 == o2 && o2 == o3 && o1 != Sign::Zero {
                if s1 == Sign::Zero || s2 == Sign::Zero {
                    // q itself lies on the mesh
                    continue 'dirs;
                }
                crossings += 1;
            } else {
                let signs = [o1, o2, o3];
                let nz: Vec<Sign> = signs.iter().copied().filter(|s| *s != Sign::Zero).collect();
                if nz.len() < 3 && nz.windows(2).all(|w| w[0] == w[1]) {
                    // through an edge or a vertex
                    continue 'dirs;
                }
            }
        }
        return Some(crossings % 2 == 1);
    }
    None
}
