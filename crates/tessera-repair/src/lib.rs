//! # tessera-repair
//!
//! The *repair* step of Tessera's pipeline (load → **repair** → segment → paint → arrange →
//! export): turn what people download into a closed, consistently oriented, outward solid
//! whenever that can be done without guessing geometry, and say exactly what was done.
//!
//! The steps, in order (each switchable in [`RepairOptions`], each counted in
//! [`RepairReport`]):
//! 1. **weld** vertices exactly (or within [`RepairOptions::weld_tolerance`]);
//! 2. drop **degenerate** and **duplicate** triangles ([`clean`]);
//! 3. close **cracks**: when boundary edges are left, weld boundary vertices within a
//!    tolerance chosen from the mesh's scale ([`crack`]), reported with the tolerance;
//! 4. split **non-manifold** edges and vertices into manifold sheets, re-stitched where
//!    orientation allows ([`sheets`]);
//! 5. fill **holes** of any size: CDT of a simple projection, refined to the neighbours'
//!    edge length; minimal-area or advancing-front fills otherwise, checked not to cross
//!    themselves ([`fold`]) and refined without moving their surface ([`holes`]);
//! 6. **orient** each shell consistently and outward by winding number ([`orient`]);
//! 7. remove **zero-area** triangles by edge flips ([`clean`]); drop unreferenced vertices.
//!
//! With [`RepairOptions::strict`] nothing is repaired: [`try_repair`] refuses a mesh that
//! is not already a solid, naming its defects ([`RepairError::Strict`]).
//!
//! What repair does **not** do: it does not detect or resolve self-intersections or
//! overlapping shells (a hole fill may even cross another part of the mesh). That is the
//! exact self-union's job (the `tessera-union` crate), which runs on repair's output.
//! [`RepairReport::remaining`] names what is left open; a mesh that is closed after repair
//! may still self-intersect.
//!
//! Complexity: O(n log n) for n triangles (the duplicate sort); on a clean mesh one
//! topology pass and one orientation pass, nothing else. Hole filling is O(k²) per loop of
//! k edges (plus O(k³) for the minimal-area fallback on loops up to 200 edges).

pub mod clean;
pub mod crack;
pub mod fold;
pub mod holes;
pub mod orient;
pub mod sheets;

use tessera_mesh::topology::TopologyReport;
use tessera_mesh::Mesh;

/// Which repair steps run. The defaults finish the job: every step on, holes of any size
/// filled; `strict` off.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RepairOptions {
    /// Weld vertices with bit-identical coordinates (default on).
    pub weld: bool,
    /// Weld within this distance (mm) instead of exactly; closes cracked CAD exports.
    pub weld_tolerance: Option<f64>,
    /// When boundary edges are left after welding, weld boundary vertices within a
    /// tolerance chosen from the mesh ([`crack::crack_tolerance`]; default on).
    pub close_cracks: bool,
    /// Drop triangles with a repeated vertex (default on).
    pub drop_degenerate: bool,
    /// Drop duplicate triangles (default on).
    pub drop_duplicates: bool,
    /// Split non-manifold edges and vertices into manifold sheets (default on).
    pub split_nonmanifold: bool,
    /// Make orientation consistent within each shell (default on).
    pub orient: bool,
    /// Remove zero-area triangles (exactly collinear corners) by flipping their longest edge
    /// (default on). Flat slivers break cross-sections: a cut through one makes a cap vertex
    /// lie on another cap edge.
    pub flip_zero_area: bool,
    /// Make closed shells face outward by winding number (default on).
    pub flip_inside_out: bool,
    /// Fill holes: absent (the default) fills every hole whatever its size; a number fills
    /// holes whose boundary has at most that many edges (0: no filling).
    pub fill_holes: Option<usize>,
    /// Refine CDT hole fills so their triangles match the neighbours' size (default on).
    pub refine_fills: bool,
    /// Repair nothing: refuse a mesh that is not already a closed, oriented solid
    /// ([`try_repair`]). Exact welding still runs (it only indexes the file's vertices).
    pub strict: bool,
    /// When the exact self-union (tessera-union) runs before cutting (default `auto`).
    /// Not a repair step: the pipeline runs it after repair.
    pub union: UnionMode,
}

/// When the pipeline resolves self-intersections and overlapping shells (recipe key
/// `repair.union`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UnionMode {
    /// When the repaired mesh is closed and some of its triangles cross or a shell lies
    /// inside another; if the union cannot be done the cut goes on without it, with a
    /// warning.
    #[default]
    Auto,
    /// Always (even on open input: flaps are trimmed); a failure stops the job.
    Always,
    /// Never: overlapping shells are cut as they are.
    Never,
}

impl Default for RepairOptions {
    fn default() -> Self {
        RepairOptions {
            weld: true,
            weld_tolerance: None,
            close_cracks: true,
            drop_degenerate: true,
            drop_duplicates: true,
            split_nonmanifold: true,
            orient: true,
            flip_zero_area: true,
            flip_inside_out: true,
            fill_holes: None,
            refine_fills: true,
            strict: false,
            union: UnionMode::Auto,
        }
    }
}

impl RepairOptions {
    /// No step at all.
    pub fn none() -> Self {
        RepairOptions {
            weld: false,
            weld_tolerance: None,
            close_cracks: false,
            drop_degenerate: false,
            drop_duplicates: false,
            split_nonmanifold: false,
            orient: false,
            flip_zero_area: false,
            flip_inside_out: false,
            fill_holes: Some(0),
            refine_fills: false,
            strict: false,
            union: UnionMode::Never,
        }
    }
}

/// What repair changed, step by step, and what is left.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct RepairReport {
    /// Vertices merged by welding.
    pub welded_vertices: usize,
    /// Tolerance (mm) of the automatic crack weld, when it ran and closed something.
    pub crack_tolerance: Option<f64>,
    /// Boundary vertices merged by the crack weld.
    pub crack_vertices_welded: usize,
    /// Boundary edges the crack weld closed.
    pub crack_edges_closed: usize,
    /// Degenerate triangles removed.
    pub degenerate_removed: usize,
    /// Duplicate triangles removed.
    pub duplicates_removed: usize,
    /// Non-manifold edges split into sheets.
    pub nonmanifold_edges_split: usize,
    /// Sheet pairs re-stitched along a split edge.
    pub sheets_restitched: usize,
    /// Vertex copies made to separate sheets (pinched vertices and split edges' ends).
    pub vertices_split: usize,
    /// Triangles flipped to agree with their shell.
    pub triangles_reoriented: usize,
    /// Zero-area triangles removed by an edge flip.
    pub zero_area_flipped: usize,
    /// Edges where no consistent orientation exists (non-orientable shell).
    pub orientation_conflicts: usize,
    /// Closed shells flipped to face outward.
    pub shells_flipped: usize,
    /// Holes filled.
    pub holes_filled: usize,
    /// Of those, by the CDT of a simple projection / minimal area / advancing front.
    pub holes_by_method: [usize; 3],
    /// Edges of the longest hole filled.
    pub longest_hole: usize,
    /// Triangles added by hole filling.
    pub fill_triangles: usize,
    /// Vertices added by refining the fills.
    pub fill_vertices: usize,
    /// Holes left open (above the `fill_holes` limit, or no fill method could close them).
    pub holes_left: usize,
    /// Holes whose fill (a fallback: minimal area or advancing front) crosses itself
    /// whichever fallback is used: closed, and left for the self-union to resolve.
    pub fills_crossing: usize,
    /// Loose triangles (all three edges open) removed instead of being closed onto
    /// themselves.
    pub loose_triangles_removed: usize,
    /// Unreferenced vertices dropped.
    pub unreferenced_removed: usize,
    /// Nothing was repaired because `strict` was asked for.
    pub strict: bool,
    /// Defects left after repair ("" when the mesh is closed).
    pub remaining: String,
}

impl RepairReport {
    /// Lines describing each change, for people (the same lines `tessera repair` and
    /// `tessera info` print).
    pub fn lines(&self) -> Vec<String> {
        let mut l = Vec::new();
        let mut add = |n: usize, what: &str| {
            if n > 0 {
                l.push(format!("{n} {what}"));
            }
        };
        add(self.welded_vertices, "vertices welded");
        if let Some(t) = self.crack_tolerance {
            l.push(format!(
                "cracks closed: {} boundary vertices welded within {} mm (chosen from the \
                 mesh's size), {} boundary edges closed",
                self.crack_vertices_welded,
                tessera_mesh::fmt_num(t),
                self.crack_edges_closed
            ));
        }
        let mut add = |n: usize, what: &str| {
            if n > 0 {
                l.push(format!("{n} {what}"));
            }
        };
        add(self.degenerate_removed, "degenerate triangles removed");
        add(self.duplicates_removed, "duplicate triangles removed");
        add(
            self.nonmanifold_edges_split,
            "non-manifold edges split into manifold sheets",
        );
        add(self.sheets_restitched, "sheet pairs re-stitched");
        add(self.vertices_split, "vertices split between sheets");
        add(self.triangles_reoriented, "triangles re-oriented");
        add(
            self.zero_area_flipped,
            "zero-area triangles removed by edge flips",
        );
        add(
            self.orientation_conflicts,
            "edges with no consistent orientation",
        );
        add(self.shells_flipped, "shells flipped to face outward");
        if self.holes_filled > 0 {
            let [c, m, f] = self.holes_by_method;
            let mut how = Vec::new();
            for (n, w) in [(c, "CDT"), (m, "minimal area"), (f, "advancing front")] {
                if n > 0 {
                    how.push(format!("{n} by {w}"));
                }
            }
            l.push(format!(
                "{} holes filled ({}; the longest had {} edges): {} triangles, {} vertices added",
                self.holes_filled,
                how.join(", "),
                self.longest_hole,
                self.fill_triangles,
                self.fill_vertices
            ));
        }
        let mut add = |n: usize, what: &str| {
            if n > 0 {
                l.push(format!("{n} {what}"));
            }
        };
        add(self.holes_left, "holes left open");
        add(
            self.fills_crossing,
            "hole fills cross themselves (closed; the self-union resolves them)",
        );
        add(self.loose_triangles_removed, "loose triangles removed");
        add(self.unreferenced_removed, "unreferenced vertices removed");
        if self.strict {
            l.push("strict: nothing repaired".into());
        }
        l
    }
}

/// Errors of repair.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RepairError {
    /// `strict` was asked for and the mesh is not a closed, oriented solid as given. How to
    /// fix: repair it (leave out `--strict` / `repair.strict`), or fix the file.
    #[error("the mesh needs repair and --strict refuses to repair it: {defects}")]
    Strict {
        /// The defects, in words.
        defects: String,
    },
}

/// Every defect a strict check refuses, in words ("" for a clean solid).
pub fn strict_defects(r: &TopologyReport) -> String {
    let mut d = Vec::new();
    let base = r.defects();
    if !base.is_empty() {
        d.push(base);
    }
    let mut add = |n: usize, what: &str| {
        if n > 0 {
            d.push(format!("{n} {what}"));
        }
    };
    add(r.nonmanifold_vertices, "non-manifold (pinched) vertices");
    add(r.duplicate_triangles, "duplicate triangles");
    add(r.zero_area_triangles, "zero-area triangles");
    add(r.inside_out_shells, "inside-out shells");
    if d.is_empty() && !r.solid {
        d.push(format!(
            "negative volume {}",
            tessera_mesh::fmt_num(r.volume)
        ));
    }
    d.join("; ")
}

/// [`repair`], refusing with [`RepairError::Strict`] when `strict` is set and the mesh is
/// not a solid as given.
///
/// ```
/// use tessera_mesh::demo;
/// use tessera_repair::{try_repair, RepairError, RepairOptions};
/// let strict = RepairOptions { strict: true, ..Default::default() };
/// let mut m = demo::cube(10.0);
/// assert!(try_repair(&mut m, &strict).is_ok());
/// m.triangles.pop();
/// assert!(matches!(try_repair(&mut m, &strict), Err(RepairError::Strict { .. })));
/// ```
pub fn try_repair(mesh: &mut Mesh, opts: &RepairOptions) -> Result<RepairReport, RepairError> {
    let r = repair(mesh, opts);
    if opts.strict && !r.remaining.is_empty() {
        return Err(RepairError::Strict {
            defects: r.remaining,
        });
    }
    Ok(r)
}

/// Runs the enabled steps in place (see the crate docs for the order).
///
/// ```
/// use tessera_mesh::{demo, Mesh};
/// use tessera_repair::{repair, RepairOptions};
/// // A cube as triangle soup, inside-out: repair welds and flips it.
/// let c = demo::cube(10.0);
/// let mut soup = Mesh::default();
/// for t in &c.triangles {
///     let b = soup.positions.len() as u32;
///     for &v in t { soup.positions.push(c.positions[v as usize]); }
///     soup.triangles.push([b, b + 2, b + 1]);
/// }
/// let report = repair(&mut soup, &RepairOptions::default());
/// assert_eq!(report.shells_flipped, 1);
/// assert!(report.remaining.is_empty());
/// assert!((soup.volume() - 1000.0).abs() < 1e-9);
/// ```
pub fn repair(mesh: &mut Mesh, opts: &RepairOptions) -> RepairReport {
    let mut r = RepairReport::default();
    if opts.weld || opts.weld_tolerance.is_some() {
        let tol = if opts.strict {
            None
        } else {
            opts.weld_tolerance
        };
        r.welded_vertices = tessera_mesh::weld::weld(mesh, tol);
    }
    if opts.strict {
        r.strict = true;
        r.remaining = strict_defects(&TopologyReport::of(mesh));
        return r;
    }
    // One topology pass decides which steps are needed. On a clean mesh it is also the final
    // report, and its edge table and shells serve the orientation step: nothing is built twice.
    // `fresh`: the analysis still describes the mesh (no triangle changed since).
    let mut a = TopologyReport::analyze(mesh);
    if a.report.degenerate_triangles > 0 || a.report.duplicate_triangles > 0 {
        if opts.drop_degenerate {
            r.degenerate_removed = clean::drop_degenerate(mesh);
        }
        if opts.drop_duplicates {
            r.duplicates_removed = clean::drop_duplicates(mesh);
        }
        if r.degenerate_removed + r.duplicates_removed > 0 {
            a = TopologyReport::analyze(mesh);
        }
    }
    let mut fresh = true;
    let mut changed = false;
    if opts.close_cracks && a.report.boundary_edges > 0 {
        if let Some(w) = crack::close_cracks(mesh) {
            r.crack_tolerance = Some(w.tolerance);
            r.crack_vertices_welded = w.welded;
            r.crack_edges_closed = w.edges_closed;
            r.degenerate_removed += w.degenerate_removed;
            if opts.drop_duplicates {
                r.duplicates_removed += clean::drop_duplicates(mesh);
            }
            changed = true;
            a = TopologyReport::analyze(mesh);
        }
    }
    let topo = &a.report;
    if opts.split_nonmanifold && (topo.nonmanifold_edges > 0 || topo.nonmanifold_vertices > 0) {
        let s = sheets::split_sheets(mesh);
        r.nonmanifold_edges_split = s.edges_split;
        r.sheets_restitched = s.restitched;
        r.vertices_split = s.vertices_added;
        changed = true;
        fresh = false;
    }
    let may_have_holes = topo.boundary_edges > 0 || r.nonmanifold_edges_split > 0;
    let fill = opts.fill_holes != Some(0) && may_have_holes;
    // Holes are walked along boundary edges in their triangles' direction, so a shell is
    // made consistent before its holes are filled, and faces outward once it is closed.
    if opts.orient && fill {
        let o = orient::orient(mesh, true, false);
        r.triangles_reoriented = o.triangles_reoriented;
        r.orientation_conflicts = o.conflicts;
        fresh = false;
    }
    if fill {
        let f = holes::fill_holes(mesh, opts.fill_holes, opts.refine_fills);
        r.holes_filled = f.filled;
        r.holes_by_method = [f.by_cdt, f.by_min_area, f.by_front];
        r.longest_hole = f.longest_loop;
        r.fill_triangles = f.triangles;
        r.fill_vertices = f.vertices;
        r.holes_left = f.left_open;
        r.fills_crossing = f.crossing_fills;
        r.loose_triangles_removed = f.loose_removed;
        changed |= f.filled > 0 || f.loose_removed > 0;
        fresh = false;
    }
    // Only flips happen from here on: the zero-area count of a fresh analysis stays valid.
    let zero_area_known_absent = fresh && topo.zero_area_triangles == 0;
    let (consistent, outward) = (opts.orient && !fill, opts.flip_inside_out);
    if consistent || outward {
        let o = if fresh {
            orient::orient_with(mesh, &a.edges, &a.labels, a.shells, consistent, outward)
        } else {
            orient::orient(mesh, consistent, outward)
        };
        r.triangles_reoriented += o.triangles_reoriented;
        if consistent {
            r.orientation_conflicts = o.conflicts;
        }
        r.shells_flipped = o.shells_flipped;
    }
    // re-orienting changes the edge counts only where edges were inconsistent
    changed |= topo.inconsistent_edges > 0;
    if opts.flip_zero_area && !zero_area_known_absent {
        r.zero_area_flipped = clean::flip_zero_area(mesh);
    }
    r.unreferenced_removed = mesh.compact();
    r.remaining = if changed {
        TopologyReport::of(mesh).defects()
    } else {
        a.report.defects()
    };
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use tessera_mesh::{demo, topology::TopologyReport};

    #[test]
    fn reorients_flipped_faces() {
        let mut m = demo::sphere(10.0, 16);
        for t in (0..m.triangles.len()).step_by(3) {
            m.triangles[t].swap(1, 2);
        }
        let v0 = demo::sphere(10.0, 16).volume();
        let r = repair(&mut m, &RepairOptions::default());
        assert!(r.remaining.is_empty(), "{}", r.remaining);
        assert!((m.volume() - v0).abs() < 1e-9);
    }

    #[test]
    fn nested_shells_keep_cavity_negative() {
        let mut outer = demo::sphere(10.0, 24);
        let mut inner = demo::sphere(5.0, 24);
        inner.translate([0.0, 0.0, 5.0]);
        inner.flip(); // a proper cavity
        outer.append(&inner);
        let good = outer.volume();
        // Turn both inside out: repair restores outer positive, cavity negative.
        outer.flip();
        let r = repair(&mut outer, &RepairOptions::default());
        assert_eq!(r.shells_flipped, 2);
        assert!((outer.volume() - good).abs() < 1e-9);
    }

    #[test]
    fn duplicates_dropped_and_double_walls_cancel() {
        let mut m = demo::cube(1.0);
        let t0 = m.triangles[0];
        m.triangles.push(t0);
        m.triangles.push([0, 1, 2]);
        m.triangles.push([0, 2, 1]);
        let r = repair(&mut m, &RepairOptions::default());
        assert_eq!(r.duplicates_removed, 3);
        assert!(r.remaining.is_empty(), "{}", r.remaining);
    }

    #[test]
    fn fills_a_planar_hole() {
        let m = demo::cube_grid(10.0, 3);
        let vol = m.volume();
        // Remove the two triangles of one face cell: a square hole with 4 edges.
        let top: Vec<usize> = (0..m.triangles.len())
            .filter(|&t| m.corners(t).iter().all(|p| p[2] == 10.0))
            .take(2)
            .collect();
        let keep: Vec<usize> = (0..m.triangles.len())
            .filter(|t| !top.contains(t))
            .collect();
        let mut open = m.submesh(&keep);
        assert!(!TopologyReport::of(&open).closed);
        let r = repair(
            &mut open,
            &RepairOptions {
                fill_holes: Some(8),
                ..Default::default()
            },
        );
        assert_eq!(r.holes_filled, 1);
        assert!(r.remaining.is_empty(), "{}", r.remaining);
        assert!((open.volume() - vol).abs() < 1e-9);
    }
}
