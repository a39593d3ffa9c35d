//! The pipeline's typed errors: one variant per way a job can fail, each carrying the
//! lower crate's typed error as its source. Front ends decide on the variant (exit codes,
//! HTTP status), never on message text.

use tessera_cut::CutError;
use tessera_design::DesignError;
use tessera_io::IoError;
use tessera_mesh::MeshError;

/// Why a pipeline job failed.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The recipe (or the options that built it) is invalid.
    #[error(transparent)]
    Recipe(DesignError),
    /// The recipe has no cutting set.
    #[error("the recipe has no cutting set: add a [[cut]] table (e.g. slabs = \"z:5\")")]
    NoCuttingSet,
    /// A cutting set's parallel planes are closer than the named limit
    /// [`crate::MIN_SLAB_MM`].
    #[error(
        "cutting set {set} ({kind} {text}): slabs {thickness:.4} mm thick, below the limit of \
         {limit} mm (nothing prints that thin); use fewer slabs or a larger spacing"
    )]
    SlabsTooThin {
        /// Set number (1-based).
        set: usize,
        /// Its kind.
        kind: String,
        /// Its spelling.
        text: String,
        /// The thinnest slab (mm).
        thickness: f64,
        /// The limit (mm).
        limit: f64,
    },
    /// The input file cannot be read as a mesh.
    #[error("cannot read {input}")]
    Read {
        /// The input as the user named it.
        input: String,
        /// What is wrong with it.
        #[source]
        source: IoError,
    },
    /// `strict` repair was asked for and the input is not a closed, oriented solid as given.
    #[error("{input}")]
    Strict {
        /// The input as the user named it.
        input: String,
        /// The defects that strict mode refuses to repair.
        #[source]
        source: tessera_repair::RepairError,
    },
    /// A `demo:NAME` input cannot be built.
    #[error("{input}: cannot build the demo model (see `tessera demo list`)")]
    Demo {
        /// The input as the user named it.
        input: String,
        /// What is wrong with the name or its parameters.
        #[source]
        source: MeshError,
    },
    /// The self-union (`repair.union = "always"`) failed.
    #[error("cannot resolve the self-intersections of {input}")]
    Union {
        /// The input as the user named it.
        input: String,
        /// Why.
        #[source]
        source: tessera_union::UnionError,
    },
    /// The Voronoi hollow-out (`[hollow]`) cannot be made.
    #[error("cannot hollow out {input}")]
    Hollow {
        /// The input as the user named it.
        input: String,
        /// Why.
        #[source]
        source: tessera_cut::voronoi::hollow::HollowError,
    },
    /// The cut failed.
    #[error("cannot cut {input}")]
    Cut {
        /// The input as the user named it.
        input: String,
        /// Why.
        #[source]
        source: CutError,
    },
    /// A piece would not be closed in the file as written (f32 coordinates, welded by
    /// position): refused rather than written as if it were.
    #[error(
        "piece {piece} would not be closed as written ({boundary_edges} open edge(s), \
         {nonmanifold_edges} edge(s) on more than two faces, {inconsistent_edges} edge(s) \
         used twice in one direction); nothing was written (allowing an open mesh writes it \
         anyway, marked closed: false)"
    )]
    NotClosedAsWritten {
        /// Piece number (1-based).
        piece: usize,
        /// Edges on one face.
        boundary_edges: usize,
        /// Edges on more than two faces.
        nonmanifold_edges: usize,
        /// Edges whose two faces use them in the same direction.
        inconsistent_edges: usize,
    },
    /// The connector settings cannot be used.
    #[error(transparent)]
    Connect(tessera_connect::ConnectError),
    /// Painting or laying out the pieces failed (e.g. a piece bigger than the bed).
    #[error(transparent)]
    Design(DesignError),
    /// Writing an output failed.
    #[error(transparent)]
    Write(#[from] IoError),
    /// Drawing a preview failed.
    #[error(transparent)]
    Render(#[from] tessera_render::RenderError),
    /// The summary could not be encoded (a bug).
    #[error("cannot encode the summary: {0}")]
    Summary(#[from] serde_json::Error),
    /// The job was cancelled through its [`crate::CancelToken`].
    #[error("cancelled")]
    Cancelled,
}

/// What kind of failure a [`PipelineError`] is, for exit codes and status codes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The job as asked cannot be done: a bad value, an impossible option (CLI exit 2).
    Usage,
    /// The input mesh is unreadable or unsuitable.
    Input,
    /// The job failed while running (cut, write, preview).
    Failed,
    /// Cancelled on request.
    Cancelled,
}

impl PipelineError {
    /// The kind of this failure.
    pub fn kind(&self) -> ErrorKind {
        match self {
            PipelineError::Recipe(_)
            | PipelineError::NoCuttingSet
            | PipelineError::SlabsTooThin { .. } => ErrorKind::Usage,
            PipelineError::Read { .. }
            | PipelineError::Demo { .. }
            | PipelineError::Strict { .. }
            | PipelineError::Union { .. } => ErrorKind::Input,
            PipelineError::Cut { source, .. } => match source {
                CutError::Spec { .. }
                | CutError::BadSet { .. }
                | CutError::BadOption(_)
                | CutError::SetLimit { .. } => ErrorKind::Usage,
                _ => ErrorKind::Input,
            },
            PipelineError::Hollow { source, .. } => {
                use tessera_cut::voronoi::hollow::HollowError as H;
                match source {
                    H::Spec { .. } | H::RibTooWide { .. } | H::AllKept { .. } => ErrorKind::Usage,
                    H::Cut(
                        CutError::Spec { .. }
                        | CutError::BadSet { .. }
                        | CutError::BadOption(_)
                        | CutError::SetLimit { .. },
                    ) => ErrorKind::Usage,
                    _ => ErrorKind::Input,
                }
            }
            // The paint and layout options cannot be met for these pieces (too few colours,
            // no such piece, a piece bigger than the bed): the options are the problem.
            PipelineError::Design(_) | PipelineError::Connect(_) => ErrorKind::Usage,
            PipelineError::NotClosedAsWritten { .. }
            | PipelineError::Write(_)
            | PipelineError::Render(_)
            | PipelineError::Summary(_) => ErrorKind::Failed,
            PipelineError::Cancelled => ErrorKind::Cancelled,
        }
    }
}
