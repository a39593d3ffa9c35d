//! Usage errors: a bad option value, an impossible combination. They exit with code 2, like
//! clap's own argument errors; everything else that fails exits 1 (see `exit_code`).

/// An error in what the user typed (not in their files or in the job).
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// `usage!("--size {s}: bad width")`: an [`anyhow::Error`] holding a [`UsageError`].
macro_rules! usage {
    ($($t:tt)*) => {
        anyhow::Error::new($crate::usage::UsageError(format!($($t)*)))
    };
}
pub(crate) use usage;

/// `ensure_usage!(cond, "...")`: returns a usage error unless `cond`.
macro_rules! ensure_usage {
    ($cond:expr, $($t:tt)*) => {
        if !$cond {
            return Err($crate::usage::usage!($($t)*));
        }
    };
}
pub(crate) use ensure_usage;

/// A message already in the user's terms, with its exit code (see [`exit_code`]); made by
/// `terms::rephrase`.
#[derive(Debug)]
pub struct Phrased {
    /// The text; lines after the first are indented by the printer.
    pub text: String,
    /// The process exit code.
    pub code: u8,
}

impl std::fmt::Display for Phrased {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

impl std::error::Error for Phrased {}

/// The exit code for an error: 2 for usage errors (a bad value, a bad recipe, a cutting set
/// that cannot be read), 1 for everything else. Decided on the typed errors in the chain.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    for cause in e.chain() {
        if let Some(p) = cause.downcast_ref::<Phrased>() {
            return p.code;
        }
        if cause.downcast_ref::<UsageError>().is_some() {
            return 2;
        }
        if let Some(p) = cause.downcast_ref::<tessera_pipeline::PipelineError>() {
            return match p.kind() {
                tessera_pipeline::ErrorKind::Usage => 2,
                _ => 1,
            };
        }
        if cause
            .downcast_ref::<tessera_design::DesignError>()
            .is_some()
        {
            return 2;
        }
        if let Some(c) = cause.downcast_ref::<tessera_cut::CutError>() {
            return match c {
                tessera_cut::CutError::Spec { .. }
                | tessera_cut::CutError::BadSet { .. }
                | tessera_cut::CutError::BadOption(_)
                | tessera_cut::CutError::SetLimit { .. } => 2,
                _ => 1,
            };
        }
        if cause
            .downcast_ref::<tessera_render::RenderError>()
            .is_some()
        {
            // parse_view and friends: a bad --view spelling
            return 2;
        }
    }
    1
}
