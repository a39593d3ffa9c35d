//! # tessera-design
//!
//! The *paint* and *arrange* steps of Tessera's pipeline (**load → repair → segment → paint →
//! arrange → export**), and the recipe that describes a whole product. Pure library code: no
//! file formats besides TOML recipes, no printing, no command line.
//!
//! ## Catalogue
//! - [`recipe`]: [`Recipe`] — one TOML file for input, repair, cutting sets, paint, layout and
//!   output; strict reading ([`Recipe::from_toml_str`], [`Recipe::validate`]) and writing
//!   ([`Recipe::to_toml_string`]).
//! - [`palette`]: named colours ([`Color`], `#rgb` / `#rrggbb` / base names) and built-in
//!   palettes ([`Palette::builtin`]).
//! - [`paint`]: colouring rules (cycle, explicit, gradient, neighbours differ with the fewest
//!   colours), groups and filament slots — [`paint()`](paint::paint) over [`PieceInfo`]s gives
//!   one [`Assignment`] per piece.
//! - [`layout`]: assembled, exploded and print-plate layouts ([`layout()`](layout::layout)),
//!   place-on-cut, rectangle packing; [`Placement`]s applied with [`layout::apply`].
//! - [`summary`]: per-colour volume and filament mass ([`summary::color_totals`]).
//! - [`variants`]: variant tables for `tessera batch` (CSV, JSON lines, OpenSCAD parameter
//!   sets), overrides by dotted key and `${NAME}` parameters, seeds, shards.
//! - [`DesignError`]: the one error type; every message names the key, value and choices.
//!
//! ## Pipeline
//! ```
//! use tessera_design::{layout, paint, summary, PieceInfo, Recipe};
//! let recipe = Recipe::from_toml_str(
//!     "[input]\nmesh = \"demo:cube\"\n[[cut]]\nslabs = \"z:3\"\n[paint]\npalette = \"bauhaus\"\n",
//!     ".",
//! )
//! .unwrap();
//! let mesh = tessera_mesh::demo::cube(20.0);
//! let cut = tessera_cut::cut(&mesh, &recipe.cut_sets().unwrap(), &recipe.cut_options()).unwrap();
//! let infos = PieceInfo::from_cut(&cut);
//! let colours = paint::paint(&infos, &recipe.paint, &recipe.palette().unwrap()).unwrap();
//! assert_eq!(colours[0].color_name, "red");
//! let placed = layout::layout_cut(&cut.pieces, &colours, &recipe.layout).unwrap();
//! assert_eq!(placed.placements.len(), 3);
//! let volumes: Vec<f64> = cut.pieces.iter().map(|p| p.mesh.volume()).collect();
//! let totals = summary::color_totals(&volumes, &colours, recipe.output.density).unwrap();
//! assert_eq!(totals.len(), 3);
//! ```

mod error;
pub mod layout;
pub mod paint;
pub mod palette;
pub mod recipe;
pub mod summary;
pub mod variants;

pub use error::DesignError;
pub use layout::{Layout, Placement, Plate};
pub use paint::{Assignment, PaintWarning, PieceInfo};
pub use palette::{Color, Palette};
pub use recipe::{
    CutEntry, CutKind, Flavor, LayoutMode, LayoutSpec, LayoutWarning, OutputFormat, PaintSpec,
    Recipe, Rule, Slicer,
};
