//! The union's typed errors ([`UnionError`]): what could not be resolved, where, and how
//! to fix it.

/// Errors of the union.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnionError {
    /// The intersected triangles near `point` could not be re-triangulated (intersection
    /// curves too close to each other for f64 positions, or crossing after the triple points
    /// were added). How to fix: repair the model in a modelling tool around that point, or
    /// cut with `repair.union = "never"` if the overlap does not matter.
    #[error("could not resolve the self-intersections near {}: {reason}", tessera_mesh::fmt_point(*point))]
    Arrangement {
        /// A corner of the face that failed (mm).
        point: [f64; 3],
        /// What the triangulator reported.
        reason: String,
    },
    /// Intersection points, curves or faces of the arrangement near `point` lie closer together
    /// than their 64-bit positions can separate (points a rounding apart, a curve passing
    /// within a rounding of a point, a face too thin for its winding number to be read).
    /// The exact tests decided the topology; the `f64` positions of the points they
    /// construct could not carry it, so the union refuses rather than guess. How to fix:
    /// move one of the touching parts by a visible amount (a micrometre is plenty) in a
    /// modelling tool, or cut with `repair.union = "never"` if the overlap does not matter.
    #[error("could not resolve the self-intersections near {}: {what} (closer than 64-bit coordinates can separate)", tessera_mesh::fmt_point(*point))]
    TooClose {
        /// Where (mm): a corner of the face concerned.
        point: [f64; 3],
        /// What was too close.
        what: Closeness,
    },
    /// The union's solid has edges where two of its parts touch (four faces on one edge),
    /// and moving the touching sheets apart for writing
    /// ([`tessera_mesh::pinch::separate_touching`], run by the pipeline after the union)
    /// failed for the reason `kind`. The pipeline's `auto` mode then keeps the mesh as repair
    /// left it ([`UnionReport::touching_edges`](crate::UnionReport::touching_edges)).
    #[error("the union leaves {edges} edge(s) where two parts of the solid touch, and they could not be moved apart ({kind}); the mesh is cut as repair left it")]
    TouchingEdges {
        /// Edges on four faces.
        edges: usize,
        /// Why they were not moved apart.
        kind: tessera_mesh::pinch::TouchingKind,
    },
    /// More than [`MAX_CLUSTER`](crate::MAX_CLUSTER) coplanar triangles overlap in one place.
    #[error("{triangles} coplanar triangles overlap near {} (the limit is {limit})", tessera_mesh::fmt_point(*point))]
    ClusterTooLarge {
        /// Triangles in the cluster.
        triangles: usize,
        /// The limit.
        limit: usize,
        /// A corner of one of them (mm).
        point: [f64; 3],
    },
    /// More intersecting pairs than [`UnionOptions::max_pairs`](crate::UnionOptions::max_pairs).
    #[error("{pairs} pairs of triangles intersect, more than the limit {limit}")]
    TooManyPairs {
        /// Intersecting pairs found.
        pairs: usize,
        /// The limit.
        limit: usize,
    },
    /// The result is not closed and the input was not PWN (open or overlapping flaps). On PWN
    /// input the same finding is [`UnionError::TooClose`] with [`Closeness::FacesDisagree`].
    #[error("the union is not closed: {boundary_edges} open edges and {nonmanifold_edges} edges on more than two faces (the input has open or overlapping flaps the winding number cannot settle)")]
    NotClosed {
        /// Edges used once.
        boundary_edges: usize,
        /// Edges used more than twice.
        nonmanifold_edges: usize,
    },
}

/// What [`UnionError::TooClose`] found too close.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Closeness {
    /// A curve or edge piece passes through a point it was not split at (the point's rounded
    /// position fell onto it).
    ConstraintThroughPoint,
    /// Two curve or edge pieces cross (their rounded ends moved them across each other).
    ConstraintsCross,
    /// Two distinct points round to one position in the face's plane.
    OnePosition,
    /// Intersection curves still cross after their common points were added.
    CurvesCross,
    /// A face's winding number came out fractional on closed input: it is too thin (or too
    /// near other faces) for the solid-angle sum to tell its sides.
    UnsettledWinding,
    /// The arranged faces of closed, consistent (PWN) input do not close up: faces on two
    /// sides of an edge placed its points differently (nearly coplanar faces whose crossing
    /// points' rounded positions disagree). The union's last check: such a result is never
    /// returned.
    FacesDisagree,
}

impl std::fmt::Display for Closeness {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Closeness::ConstraintThroughPoint => "an intersection curve passes through a point",
            Closeness::ConstraintsCross => "two intersection curves cross",
            Closeness::OnePosition => "two intersection points fall on one position",
            Closeness::CurvesCross => {
                "intersection curves still cross after adding their common points"
            }
            Closeness::UnsettledWinding => "a face too thin to tell inside from outside",
            Closeness::FacesDisagree => "the arranged faces do not close up",
        })
    }
}
