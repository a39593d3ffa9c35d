//! The crate's one error type.

/// What can go wrong while reading connector settings or adding connectors.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConnectError {
    /// A connector spelling (`--connectors KIND:key=value,...`) could not be read.
    #[error("connector '{text}': {problem}")]
    Spelling {
        /// The text as given.
        text: String,
        /// What is wrong with it, and what is accepted.
        problem: String,
    },
    /// A connector value is out of its range.
    #[error("connector {what} = {value}: {problem}")]
    BadValue {
        /// The parameter (`d`, `depth`, `clearance`, ...).
        what: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range.
        problem: String,
    },
    /// More connectors than a product can record.
    #[error("{count} connectors: at most {limit} fit in one product")]
    TooMany {
        /// How many were placed.
        count: usize,
        /// The limit.
        limit: usize,
    },
}
