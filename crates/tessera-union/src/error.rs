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
    /// The result is not closed (the input was not PWN, or the arrangement lost an edge).
    #[error("the union is not closed: {boundary_edges} open edges and {nonmanifold_edges} edges on more than two faces (the input has open or overlapping flaps the winding number cannot settle)")]
    NotClosed {
        /// Edges used once.
        boundary_edges: usize,
        /// Edges used more than twice.
        nonmanifold_edges: usize,
    },
}
