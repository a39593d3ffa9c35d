//! Orientation: consistent within each shell, and outward by winding number.
//!
//! 1. *Consistent*: breadth-first over the edges used by exactly two triangles, each
//!    triangle made to run every shared edge opposite to its neighbour. Then each shell keeps
//!    the orientation of the larger part of its area as given (the author's intent), so a
//!    file with a few flipped triangles is mended by flipping the few.
//! 2. *Outward*: for each closed shell the innermost other closed shell containing it is
//!    found (the winding number of a closed shell at a point of another is its exact ray
//!    parity, [`tessera_mesh::inside::shell_contains`]; up to [`MAX_NESTING_SHELLS`] closed
//!    shells). A shell contained in none must have positive volume (winding number 1
//!    inside): it is flipped otherwise. A contained shell keeps its orientation *relative to
//!    its container* as the file gave it: it is flipped exactly when its container is. So an
//!    inverted cavity stays a cavity (winding number 0 inside it), a whole file written
//!    inside out comes out right with its cavities, and a solid shell inside another solid
//!    stays solid — what a slicer filling by non-zero winding prints.
//!
//! Guarantee: only triangle orientations change. Complexity: O(n) for the breadth-first
//! pass; O(k·n) exact ray tests for k > 1 closed shells.

use tessera_mesh::topology::{shell_labels, EdgeTable};
use tessera_mesh::vec3::{cross, dot, sub};
use tessera_mesh::Mesh;

/// At most this many closed shells are nested by ray tests; beyond, every shell is made
/// positive on its own.
pub const MAX_NESTING_SHELLS: usize = 256;

/// What [`orient`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Orientation {
    /// Triangles flipped to agree with their shell.
    pub triangles_reoriented: usize,
    /// Edges where no consistent orientation exists (a non-orientable shell).
    pub conflicts: usize,
    /// Closed shells flipped to face outward (or to stay a cavity of a flipped container).
    pub shells_flipped: usize,
}

/// Runs the steps the flags ask for (see the module docs).
///
/// ```
/// use tessera_mesh::demo;
/// let mut m = demo::cube(10.0);
/// m.flip();
/// let o = tessera_repair::orient::orient(&mut m, true, true);
/// assert_eq!(o.shells_flipped, 1);
/// assert!((m.volume() - 1000.0).abs() < 1e-9);
/// ```
pub fn orient(mesh: &mut Mesh, consistent: bool, outward: bool) -> Orientation {
    if mesh.triangles.is_empty() {
        return Orientation::default();
    }
    let edges = EdgeTable::new(mesh);
    let (labels, n) = shell_labels(mesh, &edges);
    orient_with(mesh, &edges, &labels, n, consistent, outward)
}

/// [`orient`] over an edge table and shell labels already built for this mesh as it is
/// (e.g. by [`tessera_mesh::TopologyReport::analyze`]); the result is the same.
pub fn orient_with(
    mesh: &mut Mesh,
    edges: &EdgeTable,
    labels: &[u32],
    n: usize,
    consistent: bool,
    outward: bool,
) -> Orientation {
    let mut out = Orientation::default();
    if mesh.triangles.is_empty() {
        return out;
    }
    if consistent {
        let (flipped, conflicts) = bfs(mesh, edges, labels, n);
        out.triangles_reoriented = flipped;
        out.conflicts = conflicts;
    }
    if outward {
        out.shells_flipped = outward_shells(mesh, edges, labels, n);
    }
    out
}

/// Breadth-first orientation, then each shell keeps its majority (by area) orientation.
fn bfs(mesh: &mut Mesh, edges: &EdgeTable, labels: &[u32], shells: usize) -> (usize, usize) {
    let nt = mesh.triangles.len();
    let mut deg = vec![0u32; nt + 1];
    let mut pairs = Vec::new();
    edges.for_each_edge(|_, _, uses| {
        if uses.len() == 2 {
            let (a, b) = (uses[0].1 >> 3, uses[1].1 >> 3);
            if a != b {
                let same = (uses[0].1 & 1) == (uses[1].1 & 1);
                pairs.push((a, b, same));
                deg[a as usize + 1] += 1;
                deg[b as usize + 1] += 1;
            }
        }
    });
    if !pairs.iter().any(|p| p.2) {
        // every shared edge already runs opposite ways: nothing to flip, nothing in conflict
        return (0, 0);
    }
    for i in 0..nt {
        deg[i + 1] += deg[i];
    }
    let mut fill = deg.clone();
    let mut adj = vec![(0u32, false); deg[nt] as usize];
    for &(a, b, s) in &pairs {
        adj[fill[a as usize] as usize] = (b, s);
        fill[a as usize] += 1;
        adj[fill[b as usize] as usize] = (a, s);
        fill[b as usize] += 1;
    }
    drop(pairs);
    let mut state = vec![u8::MAX; nt]; // 0 keep, 1 flip
    let mut conflicts = 0usize;
    let mut queue = std::collections::VecDeque::new();
    for seed in 0..nt {
        if state[seed] != u8::MAX {
            continue;
        }
        state[seed] = 0;
        queue.push_back(seed as u32);
        while let Some(t) = queue.pop_front() {
            let ft = state[t as usize];
            for &(nb, same) in &adj[deg[t as usize] as usize..deg[t as usize + 1] as usize] {
                let want = ft ^ same as u8;
                match state[nb as usize] {
                    u8::MAX => {
                        state[nb as usize] = want;
                        queue.push_back(nb);
                    }
                    s if s != want => conflicts += 1,
                    _ => {}
                }
            }
        }
    }
    if !state.contains(&1) {
        return (0, conflicts / 2);
    }
    // Majority by area per shell (one breadth-first tree per shell when the shell is
    // orientable; a non-orientable one keeps the tree's choice).
    let mut area = vec![[0.0f64; 2]; shells];
    for (t, &s) in state.iter().enumerate() {
        area[labels[t] as usize][s as usize] += mesh.triangle_area(t);
    }
    let mut flipped = 0;
    for (t, s) in state.iter().enumerate() {
        let [keep, flip] = area[labels[t] as usize];
        let invert = flip > keep;
        if (*s == 1) != invert {
            mesh.triangles[t].swap(1, 2);
            flipped += 1;
        }
    }
    (flipped, conflicts / 2)
}

/// Makes closed shells face outward (see the module docs); returns the shells flipped.
fn outward_shells(mesh: &mut Mesh, edges: &EdgeTable, labels: &[u32], n: usize) -> usize {
    let mut open = vec![false; n];
    // The table's direction bits predate the breadth-first flips, so closedness is judged
    // on the use counts, and consistency on the flipped triangles below.
    edges.for_each_edge(|_, _, uses| {
        if uses.len() != 2 {
            open[labels[(uses[0].1 >> 3) as usize] as usize] = true;
        }
    });
    let mut tris: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (t, &l) in labels.iter().enumerate() {
        tris[l as usize].push(t);
    }
    let c = mesh.bbox().center();
    let vol = |ts: &[usize]| -> f64 {
        ts.iter()
            .map(|&t| {
                let [a, b, d] = mesh.corners(t);
                dot(sub(a, c), cross(sub(b, c), sub(d, c)))
            })
            .sum::<f64>()
    };
    let closed: Vec<usize> = (0..n)
        .filter(|&s| !open[s] && !tris[s].is_empty())
        .collect();
    let volumes: Vec<f64> = closed.iter().map(|&s| vol(&tris[s])).collect();
    // innermost container of each closed shell (index into `closed`)
    let mut container: Vec<Option<usize>> = vec![None; closed.len()];
    if closed.len() > 1 && closed.len() <= MAX_NESTING_SHELLS {
        for (i, &s) in closed.iter().enumerate() {
            // probe: the centroid of the shell's largest triangle (on this shell only)
            let t = tris[s]
                .iter()
                .copied()
                .max_by(|&a, &b| mesh.triangle_area(a).total_cmp(&mesh.triangle_area(b)))
                .unwrap_or(tris[s][0]);
            let [a, b, d] = mesh.corners(t);
            let p = [
                (a[0] + b[0] + d[0]) / 3.0,
                (a[1] + b[1] + d[1]) / 3.0,
                (a[2] + b[2] + d[2]) / 3.0,
            ];
            container[i] = (0..closed.len())
                .filter(|&j| {
                    j != i
                        && volumes[j].abs() > volumes[i].abs()
                        && tessera_mesh::inside::shell_contains(mesh, &tris[closed[j]], p)
                })
                .min_by(|&x, &y| volumes[x].abs().total_cmp(&volumes[y].abs()));
        }
    }
    // decide outermost first: by decreasing |volume|, containers come before contents
    let mut order: Vec<usize> = (0..closed.len()).collect();
    order.sort_by(|&x, &y| volumes[y].abs().total_cmp(&volumes[x].abs()));
    let mut flip = vec![false; closed.len()];
    for &i in &order {
        flip[i] = match container[i] {
            Some(j) => flip[j],
            None => volumes[i] < 0.0,
        };
    }
    let mut count = 0;
    for (i, &s) in closed.iter().enumerate() {
        if flip[i] {
            count += 1;
            for &t in &tris[s] {
                mesh.triangles[t].swap(1, 2);
            }
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use tessera_mesh::demo;

    #[test]
    fn a_few_flipped_triangles_are_the_ones_mended() {
        let mut m = demo::sphere(10.0, 16);
        let want = m.volume();
        for t in (0..m.triangles.len()).step_by(7) {
            m.triangles[t].swap(1, 2);
        }
        let o = orient(&mut m, true, false);
        assert_eq!(o.triangles_reoriented, m.triangles.len().div_ceil(7));
        assert!((m.volume() - want).abs() < 1e-9);
    }

    #[test]
    fn inverted_file_with_cavity_keeps_the_cavity() {
        let mut outer = demo::sphere(10.0, 24);
        let mut inner = demo::sphere(5.0, 24);
        inner.translate([0.0, 0.0, 2.0]);
        inner.flip();
        outer.append(&inner);
        let good = outer.volume();
        outer.flip();
        let o = orient(&mut outer, true, true);
        assert_eq!(o.shells_flipped, 2);
        assert!((outer.volume() - good).abs() < 1e-9);
    }

    #[test]
    fn a_solid_inside_a_solid_stays_solid_and_a_cavity_stays_a_cavity() {
        let mut outer = demo::sphere(10.0, 24);
        let inner = demo::sphere(4.0, 24);
        let mut m = outer.clone();
        m.append(&inner);
        let v = m.volume();
        assert_eq!(orient(&mut m, true, true).shells_flipped, 0);
        assert!((m.volume() - v).abs() < 1e-9);
        let mut cav = inner.clone();
        cav.flip();
        outer.append(&cav);
        let v = outer.volume();
        assert_eq!(orient(&mut outer, true, true).shells_flipped, 0);
        assert!((outer.volume() - v).abs() < 1e-9);
    }
}
