//! Non-manifold sheets: edges used by more than two triangles and pinched vertices split into
//! 2-manifold sheets, re-stitched where orientation allows — repair's sheet step, which lives
//! in [`tessera_mesh::sheets`] (the written-pinch separation below repair needs it too) and is
//! re-exported here.

pub use tessera_mesh::sheets::{split_sheets, SheetSplit};
