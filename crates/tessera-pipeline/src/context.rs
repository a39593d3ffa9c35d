//! What a front end hands the pipeline: a progress sink and a cancellation token.
//!
//! The pipeline never prints and never touches process-wide state; a front end maps
//! [`Progress`] to its own display (the CLI to a terminal bar, the web server to events, the
//! batch runner to its manifest) and cancels through a [`CancelToken`] it keeps a clone of.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The stages of the pipeline, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Reading the input mesh (or building a demo model).
    Read,
    /// Repairing it (weld, orient, fill, ...).
    Repair,
    /// Cutting it into pieces.
    Cut,
    /// Painting the pieces.
    Paint,
    /// Placing them (assembled, exploded, plates).
    Layout,
    /// Writing the output files and the summary.
    Write,
    /// Drawing the previews.
    Preview,
}

impl Stage {
    /// Every stage, in order.
    pub const ALL: [Stage; 7] = [
        Stage::Read,
        Stage::Repair,
        Stage::Cut,
        Stage::Paint,
        Stage::Layout,
        Stage::Write,
        Stage::Preview,
    ];

    /// A short present-tense description ("cutting").
    pub fn verb(self) -> &'static str {
        match self {
            Stage::Read => "reading",
            Stage::Repair => "repairing",
            Stage::Cut => "cutting",
            Stage::Paint => "painting",
            Stage::Layout => "laying out",
            Stage::Write => "writing",
            Stage::Preview => "drawing previews",
        }
    }
}

/// Where the pipeline reports what it is doing. Every method has a no-op default, so a
/// front end implements only what it shows. Implementations must be cheap: `count` may be
/// called once per file written.
pub trait Progress: Send + Sync {
    /// A stage begins.
    fn stage(&self, _stage: Stage) {}
    /// `done` of `total` units of the current stage are finished (files, previews, ...).
    fn count(&self, _stage: Stage, _done: u64, _total: u64) {}
    /// Something the user should read: a repair step, a warning. One line, no prefix.
    fn message(&self, _level: Level, _text: &str) {}
}

/// How much a [`Progress::message`] matters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Level {
    /// What was done (repair steps, files written).
    Info,
    /// Something the user should look at; the job still succeeded.
    Warning,
}

/// A [`Progress`] that ignores everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Progress for Silent {}

/// A cancellation flag shared between a front end and a running job. Cloning shares it.
///
/// ```
/// let token = tessera_pipeline::CancelToken::new();
/// let job_side = token.clone();
/// token.cancel();
/// assert!(job_side.is_cancelled());
/// ```
#[derive(Clone, Debug, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    /// A token not yet cancelled.
    pub fn new() -> Self {
        Self::default()
    }
    /// Asks the job to stop at its next check (between stages and between files).
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
    /// Whether [`cancel`](Self::cancel) was called on this token or a clone.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// A job's surroundings: where progress goes and how it is cancelled.
#[derive(Clone)]
pub struct Context {
    /// Progress sink.
    pub progress: Arc<dyn Progress>,
    /// Cancellation.
    pub cancel: CancelToken,
}

impl Context {
    /// No progress output, never cancelled (tests, libraries).
    pub fn quiet() -> Self {
        Context {
            progress: Arc::new(Silent),
            cancel: CancelToken::new(),
        }
    }
    /// A context reporting to `progress`.
    pub fn new(progress: Arc<dyn Progress>) -> Self {
        Context {
            progress,
            cancel: CancelToken::new(),
        }
    }
    /// Starts `stage` unless cancelled.
    pub(crate) fn enter(&self, stage: Stage) -> Result<(), crate::PipelineError> {
        self.check()?;
        self.progress.stage(stage);
        Ok(())
    }
    /// Fails with [`crate::PipelineError::Cancelled`] once cancelled.
    pub(crate) fn check(&self) -> Result<(), crate::PipelineError> {
        if self.cancel.is_cancelled() {
            Err(crate::PipelineError::Cancelled)
        } else {
            Ok(())
        }
    }
    pub(crate) fn info(&self, text: &str) {
        self.progress.message(Level::Info, text);
    }
    pub(crate) fn warn(&self, text: &str) {
        self.progress.message(Level::Warning, text);
    }
}

impl std::fmt::Debug for Context {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context")
            .field("cancelled", &self.cancel.is_cancelled())
            .finish_non_exhaustive()
    }
}
