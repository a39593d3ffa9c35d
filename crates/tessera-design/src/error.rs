//! The crate's error type.

use tessera_cut::CutError;

/// Everything that can go wrong while reading a recipe, painting or laying out pieces.
///
/// Every message names the key (or piece), the value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// The recipe is not valid TOML, has an unknown key or a value of the wrong type.
    /// The message from the TOML reader names the key path and the line. How to fix: correct
    /// the key as the message says; `docs/recipe.md` lists every key.
    #[error("{origin}: {message}")]
    Toml {
        /// Where the text came from (a file name, or `recipe`).
        origin: String,
        /// The TOML reader's message (key path, line, column, what was expected).
        message: String,
    },
    /// A key has a value outside what is allowed. How to fix: use one of the allowed values.
    #[error("{key} = {value}: {allowed}")]
    Invalid {
        /// Dotted key path, e.g. `layout.gap` or `cut[2].radial`.
        key: String,
        /// The value given, as written.
        value: String,
        /// What is allowed instead.
        allowed: String,
    },
    /// A cutting set of the recipe could not be turned into a cut (bad spelling, or a kind the
    /// cutter does not support yet). How to fix: use a spelling from the message.
    #[error("{key} = {text:?}: {message}")]
    Cut {
        /// Key of the set, e.g. `cut[1].slabs`.
        key: String,
        /// The text given.
        text: String,
        /// What the cutter said.
        message: String,
        /// The cutter's error, when it produced one.
        source: Option<Box<CutError>>,
    },
    /// A colour name or hex code that is neither in the palette, nor a base colour name, nor
    /// `#rgb` / `#rrggbb`.
    #[error("{key}: '{value}' is not a colour; use {allowed}")]
    UnknownColor {
        /// Where the colour was given.
        key: String,
        /// The text given.
        value: String,
        /// The allowed spellings (palette names, base names, hex).
        allowed: String,
    },
    /// A palette name that is not built in.
    #[error("unknown palette '{name}'; built-in palettes: {allowed}, or give a list of colours")]
    UnknownPalette {
        /// The name given.
        name: String,
        /// The built-in names, comma-separated.
        allowed: String,
    },
    /// "neighbours differ" needs more colours than the palette has. How to fix: use a palette
    /// with at least `needed` colours, or another rule.
    #[error(
        "neighbors-differ needs {needed} colours for these pieces but palette '{palette}' has \
         only {available}; add colours or pick a larger palette"
    )]
    NotEnoughColors {
        /// Colours needed (the minimum when it could be proven, otherwise the best found).
        needed: usize,
        /// Colours in the palette.
        available: usize,
        /// The palette's name.
        palette: String,
    },
    /// A piece number in the recipe that does not exist in the cut.
    #[error("{key}: there is no piece {piece} (the cut made {count} piece(s), numbered from 1)")]
    NoSuchPiece {
        /// Where the number was given.
        key: String,
        /// The number given.
        piece: usize,
        /// How many pieces there are.
        count: usize,
    },
    /// The `explicit` rule left pieces without a colour. How to fix: give them a colour in
    /// `paint.pieces` or a group, or use another rule.
    #[error("rule = \"explicit\" but piece(s) {pieces} have no colour; give them one in [paint.pieces] or a [[paint.group]] with a color")]
    Uncoloured {
        /// The pieces (1-based), comma-separated.
        pieces: String,
    },
    /// A piece fits the print bed in none of its flat orientations. How to fix: cut it
    /// smaller (e.g. a `fit_bed` cut), or use a larger bed.
    #[error(
        "piece {piece} does not fit the bed {bed:?} mm with margin {margin} mm in any flat \
         orientation; its smallest footprint is {size:?} mm (x, y, height); cut it smaller \
         (e.g. [[cut]] fit_bed) or use a larger bed"
    )]
    PieceTooBig {
        /// The piece (1-based).
        piece: usize,
        /// Its size in the best orientation tried (x, y, z in mm).
        size: [f64; 3],
        /// The bed (x, y, max height in mm).
        bed: [f64; 3],
        /// The margin used.
        margin: f64,
    },
    /// A piece's mesh has out-of-range indices or non-finite coordinates.
    #[error("piece {piece}: invalid mesh: {message}")]
    InvalidMesh {
        /// The piece (1-based).
        piece: usize,
        /// What is wrong.
        message: String,
    },
    /// Inputs that do not match each other (e.g. different numbers of pieces and assignments).
    #[error("{0}")]
    Mismatch(String),
    /// A recipe file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
}

impl DesignError {
    /// Shorthand for [`DesignError::Invalid`].
    pub fn invalid(
        key: impl Into<String>,
        value: impl Into<String>,
        allowed: impl Into<String>,
    ) -> Self {
        DesignError::Invalid {
            key: key.into(),
            value: value.into(),
            allowed: allowed.into(),
        }
    }
}
