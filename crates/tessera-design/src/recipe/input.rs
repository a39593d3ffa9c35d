//! `[input]`: where the model comes from (a mesh file or a demo model).

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// `[input]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSpec {
    /// A mesh file (STL, OBJ, PLY, OFF, 3MF; relative to the recipe's folder) or a demo model
    /// `demo:NAME?key=value&…`.
    pub mesh: String,
}

/// Where the input mesh comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum InputSource {
    /// A demo model: the text after `demo:` (for `tessera_mesh::demo::build`).
    Demo(String),
    /// A file (already joined with the recipe's folder when relative).
    File(PathBuf),
}
