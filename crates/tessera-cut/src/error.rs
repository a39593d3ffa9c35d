//! The crate's error type.

/// Everything that can make a cut fail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CutError {
    /// A cutting-set spelling could not be parsed. How to fix: use one of the forms listed in
    /// the message.
    #[error("cannot read --{kind} '{text}': {message}")]
    Spec {
        /// The option kind (`plane`, `slabs`, …).
        kind: String,
        /// The text given.
        text: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// A cutting set is well-formed but unusable for this mesh (zero count, zero step, too
    /// many planes, …). How to fix: change the numbers as the message says.
    #[error("cutting set {}: {message}", .set + 1)]
    BadSet {
        /// Index of the set (0-based).
        set: usize,
        /// The problem.
        message: String,
    },
    /// A Voronoi set could not be cut consistently even after moving its seeds slightly
    /// (seeds in special position, or a Voronoi vertex on the surface). How to fix: change
    /// the random seed or the count, or move the explicit seeds.
    #[error("cutting set {} (voronoi): {message}; try another seed= or count=", .set + 1)]
    Voronoi {
        /// Index of the set (0-based).
        set: usize,
        /// What is degenerate, and where.
        message: String,
    },
    /// The mesh has invalid indices or non-finite coordinates.
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// The mesh is not closed or not manifold, so its cross-sections cannot be capped.
    /// How to fix: repair it first (weld with a tolerance, fill holes, drop degenerate
    /// triangles) or cut with `allow_open` and accept open pieces.
    #[error(
        "the mesh cannot be capped: {boundary_edges} boundary edge(s), {nonmanifold_edges} \
         non-manifold or inconsistently oriented edge(s), {degenerate_triangles} degenerate \
         triangle(s){}; {hint}",
        fmt_edges(examples)
    )]
    NotClosed {
        /// Directed edges with no opposite twin.
        boundary_edges: usize,
        /// Directed edges used more than once (non-manifold or flipped neighbours).
        nonmanifold_edges: usize,
        /// Triangles with a repeated vertex.
        degenerate_triangles: usize,
        /// Where: the first few defective edges (their endpoints).
        examples: Vec<[[f64; 3]; 2]>,
        /// The repair options that may help.
        hint: String,
    },
    /// A cutting set does not meet the model: none of its surfaces has a cross-section (a set
    /// some of whose surfaces cut is no miss: the others are a [`crate::CutWarning::Miss`]).
    /// How to fix: move the plane inside the model's extent, or pass `allow_miss`.
    #[error("cutting set {} misses the model: {message}", .set + 1)]
    Miss {
        /// Index of the set (0-based; messages number sets from 1).
        set: usize,
        /// Which planes and why.
        message: String,
    },
    /// The cross-section loops on a plane could not be triangulated (crossing loops from a
    /// self-intersecting input, or two cut vertices at identical coordinates).
    /// How to fix: repair self-intersections, or shift the plane slightly.
    #[error("cutting set {}, surface {}: {message}", .set + 1, .plane + 1)]
    Cap {
        /// Index of the set.
        set: usize,
        /// Plane index within the set.
        plane: u32,
        /// What kind of failure (what the cut's retries decide on).
        kind: crate::cap::CapFailureKind,
        /// The triangulator's message.
        message: String,
        /// Where, when known: the endpoints of the loop edges involved.
        at: Vec<[f64; 3]>,
    },
    /// A piece would not be closed as written (after `f32` rounding and welding by
    /// position), and no split into pieces makes it so: one connected sheet of it touches
    /// itself along an edge (usually the input does, with separate vertex copies there), or
    /// rounding opened it. Never written. How to fix: repair the input where it touches
    /// itself (`tessera info` shows it after a weld), or move the cut.
    #[error(
        "the piece in cell {} (box {lo} to {hi}) cannot be written as a closed solid: \
         {defect}",
        fmt_cell(cell)
    )]
    PieceNotClosed {
        /// The piece's cell index per cutting set.
        cell: Vec<u32>,
        /// Its bounding box' smallest corner, formatted.
        lo: String,
        /// Its bounding box' largest corner, formatted.
        hi: String,
        /// What is wrong, and where.
        defect: Box<crate::written::PieceDefect>,
    },
    /// A curved cut would need more triangles than allowed to follow its surface within the
    /// chord tolerance (the model refined near it, or its cap): refused before the work, with
    /// the estimate. The count grows with the surface's area inside the model over the
    /// tolerance (and its curvature). How to fix: a larger chord tolerance (the message says
    /// about which), a longer wavelength, fewer or smaller surfaces, or a larger
    /// [`crate::CutOptions::max_curved_triangles`].
    #[error(
        "cutting set {}, surface {}: following it within the chord tolerance of \
         {chord_tolerance} mm would take about {triangles} triangles ({part}), over the limit of \
         {limit}; use a larger chord tolerance (about {} mm would fit), a longer wavelength or \
         fewer surfaces",
        .set + 1,
        .surface + 1,
        suggest_tolerance(*chord_tolerance, *triangles, *limit)
    )]
    RefinementLimit {
        /// Index of the set.
        set: usize,
        /// Surface index within the set.
        surface: u32,
        /// What would grow: `"model"` (refinement near the surface) or `"cap"`.
        part: &'static str,
        /// The estimated (or reached) triangle count.
        triangles: usize,
        /// The limit.
        limit: usize,
        /// The chord tolerance asked for (mm).
        chord_tolerance: f64,
    },
    /// A cutting set would cost more than a named limit allows (it would run for hours or
    /// exhaust memory): a wave whose wavelength is far below the chord tolerance or the
    /// model's size, or a radial count whose cost explodes on this model. Refused before any
    /// cutting. How to fix: what `hint` says.
    #[error(
        "cutting set {}: {what} is {}, beyond the limit of {} ({hint})",
        .set + 1,
        tessera_mesh::fmt_num(*value),
        tessera_mesh::fmt_num(*limit)
    )]
    SetLimit {
        /// Index of the set.
        set: usize,
        /// The quantity limited, in words.
        what: &'static str,
        /// Its value for this cut.
        value: f64,
        /// The limit.
        limit: f64,
        /// What to change.
        hint: &'static str,
    },
    /// The request is valid but not supported yet.
    #[error("not supported: {0}")]
    Unsupported(String),
    /// The output would exceed the `u32` index range.
    #[error("result too large: {0}")]
    TooLarge(String),
    /// An option of the cut is out of range (e.g. a chord tolerance that is not positive).
    #[error("bad cut option: {0}")]
    BadOption(String),
    /// The [`crate::CutObserver`] asked the cut to stop (see [`crate::observe`]).
    #[error("cancelled")]
    Cancelled,
}

/// A chord tolerance under which about `limit` triangles would do, when `triangles` are
/// needed at `tol` (cap triangles grow as 1 / tol), rounded up to two significant digits.
fn suggest_tolerance(tol: f64, triangles: usize, limit: usize) -> String {
    let t = tol * (triangles as f64 / (limit.max(1) as f64)).max(1.0) * 1.2;
    if !(t.is_finite() && t > 0.0) {
        return "a larger value".into();
    }
    let mag = t.log10().floor() as i32 - 1;
    let e = 10f64.powi(mag);
    let v = (t / e).ceil() * e;
    format!("{:.*}", (-mag).max(0) as usize, v)
}

/// A piece's cell for messages, numbered from 1 per cutting set: `(1, 3)`.
pub fn fmt_cell(cell: &[u32]) -> String {
    let c: Vec<String> = cell.iter().map(|c| (*c as u64 + 1).to_string()).collect();
    format!("({})", c.join(", "))
}

/// Example edges for messages: ` (e.g. edges (0, 0, 1) - (1, 0, 1), …)`, empty for none.
pub fn fmt_edges(examples: &[[[f64; 3]; 2]]) -> String {
    if examples.is_empty() {
        return String::new();
    }
    let e: Vec<String> = examples
        .iter()
        .map(|e| {
            format!(
                "{} - {}",
                tessera_mesh::fmt_point(e[0]),
                tessera_mesh::fmt_point(e[1])
            )
        })
        .collect();
    format!(" (e.g. edges {})", e.join(", "))
}
