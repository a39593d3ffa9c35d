//! The crate's single error type.

/// Everything that can go wrong in this crate. Indices are indices into the caller's point array.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TriangulateError {
    /// A coordinate is NaN or infinite. How to fix: drop or repair that point.
    #[error("point {index} has a non-finite coordinate ({x}, {y})")]
    NonFinite {
        /// Index of the offending point.
        index: u32,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// A coordinate's magnitude exceeds [`crate::MAX_COORDINATE`]: beyond it the exact
    /// predicates could overflow. How to fix: translate/scale the input.
    #[error("point {index} has a coordinate of magnitude {value:e}, above the limit 1e64")]
    CoordinateTooLarge {
        /// Index of the offending point.
        index: u32,
        /// The offending coordinate.
        value: f64,
    },
    /// Fewer than three distinct points, or all points exactly collinear: no triangle exists.
    #[error("degenerate input: {reason} ({distinct} distinct points)")]
    Degenerate {
        /// Number of distinct points found (after merging duplicates and tolerance merges).
        distinct: usize,
        /// Human-readable explanation.
        reason: String,
    },
    /// More points than `u32` indices can address (the limit is `u32::MAX - 1`).
    #[error("too many points: {count} (limit {})", u32::MAX - 1)]
    TooManyPoints {
        /// Number of points given.
        count: usize,
    },
    /// A loop or constraint refers to a point that does not exist.
    #[error("index {index} out of range (only {len} points)")]
    IndexOutOfRange {
        /// The bad index.
        index: u32,
        /// Number of points.
        len: usize,
    },
    /// Two loop vertices with different indices have identical coordinates. `a` is the index
    /// kept by the triangulation, `b` the one that coincides with it. How to fix: weld the
    /// vertices (use one index) before building the loops.
    #[error("points {a} and {b} have identical coordinates")]
    DuplicatePoint {
        /// The first (kept) index.
        a: u32,
        /// The coinciding index.
        b: u32,
    },
    /// Two constraint segments cross (at a point that is not a shared endpoint).
    #[error("constraint segments {seg_a:?} and {seg_b:?} cross")]
    ConstraintsCross {
        /// The segment being inserted.
        seg_a: (u32, u32),
        /// An already inserted segment it crosses (smaller index first).
        seg_b: (u32, u32),
    },
    /// A constraint segment passes exactly through another input point (or overlaps a collinear
    /// constraint). How to fix: split the segment at that point.
    #[error("constraint segment {seg:?} passes through point {point}")]
    ConstraintThroughPoint {
        /// The segment.
        seg: (u32, u32),
        /// The point lying strictly inside it.
        point: u32,
    },
    /// A loop is unusable (fewer than 3 distinct vertices).
    #[error("loop {loop_index} is invalid: {reason}")]
    InvalidLoop {
        /// Position of the loop in the input list.
        loop_index: usize,
        /// What is wrong.
        reason: String,
    },
    /// An option value is out of its domain (negative tolerance, empty clip box, ...).
    #[error("invalid option: {0}")]
    InvalidOption(String),
    /// A text line of a points file could not be parsed.
    #[error("line {line}: {message}")]
    Parse {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// An internal consistency check failed. This is a bug; please report the input.
    #[error("internal error: {0}")]
    Internal(&'static str),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, TriangulateError>;
