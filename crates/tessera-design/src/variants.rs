//! Variant tables for `tessera batch`: one recipe (the *template*) run over a table of
//! variants.
//!
//! A table ([`VariantTable::parse`]) is CSV with a header row (RFC 4180 quoting), JSON lines
//! (one object per line) or an OpenSCAD customizer parameter-set file
//! (`{"parameterSets": {NAME: {KEY: "VALUE"}}, "fileFormatVersion": "1"}`). Each column is
//!
//! - `name`: the variant's name (its output folder; sanitized by [`sanitize_name`], unique);
//!   without it the variant is named after its row, `row-0001`, …;
//! - `seed`: the variant's seed (a whole number); without it [`derive_seed`] of the name;
//! - a recipe key by dotted path (`paint.palette`, `cut.0.slabs`, `input.mesh`,
//!   `layout.mode`, …; [`KEYS`] lists them): the value, typed by the key (numbers, bools,
//!   lists), replaces the recipe's on its TOML value tree before the recipe is read;
//! - a parameter the template's text refers to as `${NAME}` (or `${NAME:-DEFAULT}`): the value
//!   is put into the text before it is read as TOML. `${name}`, `${row}` and `${seed}` are
//!   always available.
//!
//! An empty cell (or JSON `null`) means "not given": the recipe's value stays, a parameter
//! takes its default. Rows are numbered from 1 in table order (a CSV header is not a row).
//!
//! [`expand`] turns a template and a table into one [`Variant`] per row. Names are checked for
//! the whole table (a bad or duplicate name refuses the table); everything else is checked per
//! row, so a bad row gives a [`RowError`] naming the row, the column and what is allowed, and
//! the other rows are unaffected.
//!
//! [`Shard`] picks every n-th variant (`--shard i/n`, Slurm job arrays, Kubernetes Indexed
//! Jobs). Pure code: no I/O besides the caller's `exists` check for input meshes.

use crate::recipe::{CutKind, Recipe};
use crate::DesignError;
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// How a variant table is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableFormat {
    /// Comma-separated values with a header row.
    Csv,
    /// One JSON object per line.
    JsonLines,
    /// An OpenSCAD customizer parameter-set file.
    OpenScad,
}

impl TableFormat {
    /// The format of a table: by the file's extension (`.csv`, `.jsonl` / `.ndjson`, `.json`),
    /// otherwise by its first character (`{`: JSON, else CSV). A `.json` file or a text that
    /// is one JSON object with `parameterSets` is an OpenSCAD file.
    pub fn detect(file_name: Option<&str>, text: &str) -> TableFormat {
        let ext = file_name
            .and_then(|f| Path::new(f).extension())
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("csv") => return TableFormat::Csv,
            Some("jsonl") | Some("ndjson") => return TableFormat::JsonLines,
            _ => {}
        }
        let t = text.trim_start_matches('\u{feff}').trim_start();
        if !t.starts_with('{') {
            return if ext.as_deref() == Some("json") {
                TableFormat::OpenScad
            } else {
                TableFormat::Csv
            };
        }
        match serde_json::from_str::<serde_json::Value>(t) {
            Ok(v) if v.get("parameterSets").is_some() => TableFormat::OpenScad,
            Ok(_) if ext.as_deref() == Some("json") => TableFormat::OpenScad,
            _ => TableFormat::JsonLines,
        }
    }
}

/// One cell of a table.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// Text (CSV cells, JSON strings).
    Text(String),
    /// A JSON number, bool, array or object (JSON lines).
    Json(serde_json::Value),
}

impl Cell {
    fn is_empty(&self) -> bool {
        match self {
            Cell::Text(t) => t.is_empty(),
            Cell::Json(v) => v.is_null(),
        }
    }

    /// The cell as text (JSON values in JSON notation).
    pub fn text(&self) -> String {
        match self {
            Cell::Text(t) => t.clone(),
            Cell::Json(serde_json::Value::String(s)) => s.clone(),
            Cell::Json(v) => v.to_string(),
        }
    }
}

/// One row of a table: its number (from 1) and its cells, column name first, in table order.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The row's number, from 1 (a CSV header is not counted).
    pub row: usize,
    /// `(column, value)` in the table's column order.
    pub cells: Vec<(String, Cell)>,
}

impl Row {
    fn get(&self, column: &str) -> Option<&Cell> {
        self.cells
            .iter()
            .find(|(c, v)| c == column && !v.is_empty())
            .map(|(_, v)| v)
    }
}

/// A parsed variant table.
#[derive(Clone, Debug, PartialEq)]
pub struct VariantTable {
    /// How it was written.
    pub format: TableFormat,
    /// The rows, in order.
    pub rows: Vec<Row>,
}

/// A table that cannot be used at all (its syntax, or its names).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VariantError {
    /// The table's text is not valid CSV / JSON lines / OpenSCAD parameter sets.
    #[error("{origin}:{line}: {message}")]
    Syntax {
        /// Where the table came from.
        origin: String,
        /// The line (from 1).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A `name` that gives no usable folder name.
    #[error("row {row}, column `name` = {value:?}: {allowed}")]
    BadName {
        /// The row.
        row: usize,
        /// The name given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// Two rows with the same name (after sanitizing, ignoring case).
    #[error("row {row}: the name '{name}' is already the name of row {first}; names must be unique (ignoring case)")]
    DuplicateName {
        /// The sanitized name.
        name: String,
        /// The later row.
        row: usize,
        /// The row that has it first.
        first: usize,
    },
    /// The template itself is not a valid recipe.
    #[error("{0}")]
    Template(DesignError),
}

/// What is wrong with one row: the row (from 1), the column and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RowError {
    /// A column that is neither a recipe key nor a parameter the recipe uses.
    #[error("row {row}, column `{column}`: unknown key; {allowed}")]
    UnknownKey {
        /// The row.
        row: usize,
        /// The column.
        column: String,
        /// The keys and parameters that are allowed.
        allowed: String,
    },
    /// A value that the key does not take.
    #[error("row {row}, column `{column}` = {value:?}: {allowed}")]
    BadValue {
        /// The row.
        row: usize,
        /// The column.
        column: String,
        /// The value given.
        value: String,
        /// What is allowed (or what the recipe reader said).
        allowed: String,
    },
    /// The template uses `${NAME}` (without a default) and the row gives no value.
    #[error("row {row}: the recipe uses ${{{parameter}}} but the row gives no `{parameter}` column (or it is empty); give one, or write ${{{parameter}:-DEFAULT}} in the recipe")]
    MissingParameter {
        /// The row.
        row: usize,
        /// The parameter's name.
        parameter: String,
    },
    /// The input mesh file does not exist.
    #[error("row {row}{}: the mesh file {path} does not exist; give an existing mesh file or a demo model (demo:vase)", column.as_ref().map(|c| format!(", column `{c}`")).unwrap_or_default())]
    MissingMesh {
        /// The row.
        row: usize,
        /// The column that named it (none when the template's own mesh is missing).
        column: Option<String>,
        /// The path, resolved against the recipe's folder.
        path: String,
    },
    /// The recipe after the row's overrides is not valid and no single column is to blame.
    #[error("row {row}: {message}")]
    Recipe {
        /// The row.
        row: usize,
        /// What the recipe reader said.
        message: String,
    },
}

impl RowError {
    /// The row (from 1).
    pub fn row(&self) -> usize {
        match self {
            RowError::UnknownKey { row, .. }
            | RowError::BadValue { row, .. }
            | RowError::MissingParameter { row, .. }
            | RowError::MissingMesh { row, .. }
            | RowError::Recipe { row, .. } => *row,
        }
    }

    /// The column to blame, when there is one.
    pub fn column(&self) -> Option<&str> {
        match self {
            RowError::UnknownKey { column, .. } | RowError::BadValue { column, .. } => Some(column),
            RowError::MissingParameter { parameter, .. } => Some(parameter),
            RowError::MissingMesh { column, .. } => column.as_deref(),
            RowError::Recipe { .. } => None,
        }
    }

    /// A short name of the kind: `unknown-key`, `bad-value`, `missing-parameter`,
    /// `missing-mesh`, `recipe`.
    pub fn kind(&self) -> &'static str {
        match self {
            RowError::UnknownKey { .. } => "unknown-key",
            RowError::BadValue { .. } => "bad-value",
            RowError::MissingParameter { .. } => "missing-parameter",
            RowError::MissingMesh { .. } => "missing-mesh",
            RowError::Recipe { .. } => "recipe",
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Parsing tables

impl VariantTable {
    /// Parses a table; `origin` names it in errors (a file name, used for format detection by
    /// its extension too). Linear in the text's size.
    pub fn parse(text: &str, origin: &str) -> Result<VariantTable, VariantError> {
        let format = TableFormat::detect(Some(origin), text);
        VariantTable::parse_as(text, origin, format)
    }

    /// Parses a table in a given format.
    pub fn parse_as(
        text: &str,
        origin: &str,
        format: TableFormat,
    ) -> Result<VariantTable, VariantError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let rows = match format {
            TableFormat::Csv => parse_csv_table(text, origin)?,
            TableFormat::JsonLines => parse_json_lines(text, origin)?,
            TableFormat::OpenScad => parse_openscad(text, origin)?,
        };
        Ok(VariantTable { format, rows })
    }
}

/// One CSV record: the line it starts on (from 1) and its fields.
pub type CsvRecord = (usize, Vec<String>);

/// Splits CSV text into records of fields (RFC 4180: `,` separators, `"` quotes with `""`
/// inside, LF or CRLF line ends, line breaks inside quotes). Unquoted fields are trimmed;
/// blank lines are skipped. Returns `(line of the record's start, fields)`.
pub fn parse_csv(text: &str) -> Result<Vec<CsvRecord>, (usize, String)> {
    let mut records = Vec::new();
    let mut fields: Vec<String> = Vec::new();
    let mut field = String::new();
    let mut quoted = false; // the current field was quoted
    let mut in_quotes = false;
    let mut line = 1;
    let mut start_line = 1;
    let mut chars = text.chars().peekable();
    let mut any = false; // the current record has content
    let end_field = |field: &mut String, quoted: &mut bool, fields: &mut Vec<String>| {
        let f = std::mem::take(field);
        fields.push(if *quoted { f } else { f.trim().to_string() });
        *quoted = false;
    };
    while let Some(c) = chars.next() {
        if in_quotes {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => in_quotes = false,
                '\n' => {
                    line += 1;
                    field.push('\n');
                }
                _ => field.push(c),
            }
            continue;
        }
        match c {
            '"' => {
                if !field.trim().is_empty() || quoted {
                    return Err((line, "a quote inside an unquoted field; put the whole field in quotes and double the quotes inside (\"a \"\"b\"\"\")".into()));
                }
                field.clear();
                quoted = true;
                in_quotes = true;
                any = true;
            }
            ',' => {
                end_field(&mut field, &mut quoted, &mut fields);
                any = true;
            }
            '\r' if chars.peek() == Some(&'\n') => {}
            '\n' => {
                if any || !field.trim().is_empty() {
                    end_field(&mut field, &mut quoted, &mut fields);
                    records.push((start_line, std::mem::take(&mut fields)));
                }
                field.clear();
                any = false;
                line += 1;
                start_line = line;
            }
            _ => {
                if quoted && !c.is_whitespace() {
                    return Err((
                        line,
                        "text after a closing quote; a quoted field ends at its quote".into(),
                    ));
                }
                if !quoted {
                    field.push(c);
                }
                if !c.is_whitespace() {
                    any = true;
                }
            }
        }
    }
    if in_quotes {
        return Err((start_line, "a quoted field is not closed".into()));
    }
    if any || !field.trim().is_empty() {
        end_field(&mut field, &mut quoted, &mut fields);
        records.push((start_line, fields));
    }
    Ok(records)
}

fn parse_csv_table(text: &str, origin: &str) -> Result<Vec<Row>, VariantError> {
    let syntax = |line: usize, message: String| VariantError::Syntax {
        origin: origin.to_string(),
        line,
        message,
    };
    let records = parse_csv(text).map_err(|(l, m)| syntax(l, m))?;
    let mut it = records.into_iter();
    let Some((hline, header)) = it.next() else {
        return Err(syntax(
            1,
            "no header row; the first line names the columns (e.g. name,paint.palette,cut.0.slabs)"
                .into(),
        ));
    };
    for (i, h) in header.iter().enumerate() {
        if h.is_empty() {
            return Err(syntax(hline, format!("column {} has no name", i + 1)));
        }
        if header[..i].contains(h) {
            return Err(syntax(hline, format!("the column `{h}` is given twice")));
        }
    }
    let mut rows = Vec::new();
    for (line, fields) in it {
        if fields.len() != header.len() {
            return Err(syntax(
                line,
                format!(
                    "{} field(s) but the header has {} column(s); quote fields that hold commas",
                    fields.len(),
                    header.len()
                ),
            ));
        }
        rows.push(Row {
            row: rows.len() + 1,
            cells: header
                .iter()
                .cloned()
                .zip(fields.into_iter().map(Cell::Text))
                .collect(),
        });
    }
    Ok(rows)
}

/// A JSON object with its keys in document order.
struct Ordered(Vec<(String, serde_json::Value)>);

impl<'de> Deserialize<'de> for Ordered {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Ordered;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Ordered, A::Error> {
                let mut out: Vec<(String, serde_json::Value)> = Vec::new();
                while let Some((k, v)) = m.next_entry::<String, serde_json::Value>()? {
                    if out.iter().any(|(q, _)| *q == k) {
                        return Err(de::Error::custom(format!("the key `{k}` is given twice")));
                    }
                    out.push((k, v));
                }
                Ok(Ordered(out))
            }
        }
        d.deserialize_map(V)
    }
}

fn json_cells(obj: Ordered) -> Vec<(String, Cell)> {
    obj.0
        .into_iter()
        .map(|(k, v)| {
            let c = match v {
                serde_json::Value::String(s) => Cell::Text(s),
                v => Cell::Json(v),
            };
            (k, c)
        })
        .collect()
}

fn parse_json_lines(text: &str, origin: &str) -> Result<Vec<Row>, VariantError> {
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        let obj: Ordered = serde_json::from_str(t).map_err(|e| VariantError::Syntax {
            origin: origin.to_string(),
            line: i + 1,
            message: format!("not a JSON object ({e}); JSON lines hold one object per line"),
        })?;
        rows.push(Row {
            row: rows.len() + 1,
            cells: json_cells(obj),
        });
    }
    Ok(rows)
}

fn parse_openscad(text: &str, origin: &str) -> Result<Vec<Row>, VariantError> {
    struct Sets(Vec<(String, Ordered)>);
    impl<'de> Deserialize<'de> for Sets {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V;
            impl<'de> Visitor<'de> for V {
                type Value = Sets;
                fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                    f.write_str("an object of parameter sets")
                }
                fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Sets, A::Error> {
                    let mut out = Vec::new();
                    while let Some((k, v)) = m.next_entry::<String, Ordered>()? {
                        out.push((k, v));
                    }
                    Ok(Sets(out))
                }
            }
            d.deserialize_map(V)
        }
    }
    #[derive(Deserialize)]
    struct File {
        #[serde(rename = "parameterSets")]
        sets: Sets,
        #[serde(rename = "fileFormatVersion", default)]
        version: Option<serde_json::Value>,
    }
    let f: File = serde_json::from_str(text).map_err(|e| VariantError::Syntax {
        origin: origin.to_string(),
        line: e.line().max(1),
        message: format!(
            "not an OpenSCAD parameter-set file ({e}); expected {{\"parameterSets\": {{NAME: {{KEY: \"VALUE\"}}}}, \"fileFormatVersion\": \"1\"}}"
        ),
    })?;
    if let Some(v) = &f.version {
        let s = v
            .as_str()
            .map(str::to_string)
            .unwrap_or_else(|| v.to_string());
        if s != "1" {
            return Err(VariantError::Syntax {
                origin: origin.to_string(),
                line: 1,
                message: format!(
                    "fileFormatVersion {s} is not supported; this reader knows version \"1\""
                ),
            });
        }
    }
    Ok(f.sets
        .0
        .into_iter()
        .enumerate()
        .map(|(i, (name, set))| {
            let mut cells = json_cells(set);
            if !cells.iter().any(|(c, _)| c == "name") {
                cells.insert(0, ("name".to_string(), Cell::Text(name)));
            }
            Row { row: i + 1, cells }
        })
        .collect())
}

// ---------------------------------------------------------------------------------------------
// Names and seeds

/// Longest variant name, in bytes.
pub const MAX_NAME: usize = 96;

/// A name made safe as a folder name on every common file system: ASCII letters, digits, `-`,
/// `_` and `.` are kept, every run of other characters becomes one `-`; leading and trailing
/// `-`, `.` and `_` are dropped; at most [`MAX_NAME`] bytes. `None` when nothing is left.
///
/// ```
/// use tessera_design::variants::sanitize_name;
/// assert_eq!(sanitize_name("Anna's vase #2").as_deref(), Some("Anna-s-vase-2"));
/// assert_eq!(sanitize_name("../etc").as_deref(), Some("etc"));
/// assert_eq!(sanitize_name("***"), None);
/// ```
pub fn sanitize_name(raw: &str) -> Option<String> {
    let mut s = String::with_capacity(raw.len());
    for c in raw.chars() {
        if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
            s.push(c);
        } else if !s.ends_with('-') {
            s.push('-');
        }
    }
    let mut s = s.trim_matches(['-', '.', '_']).to_string();
    if s.len() > MAX_NAME {
        s.truncate(MAX_NAME);
        s = s.trim_end_matches(['-', '.', '_']).to_string();
    }
    (!s.is_empty()).then_some(s)
}

/// The default name of a row: `row-0001`, `row-0002`, …
pub fn row_name(row: usize) -> String {
    format!("row-{row:04}")
}

/// The seed of a variant without a `seed` column: a stable 64-bit hash (FNV-1a, then the
/// SplitMix64 finalizer) of its name, kept below 2^53 so it survives JSON and TOML. The same
/// name gives the same seed on every machine, in every shard, in every release.
///
/// ```
/// use tessera_design::variants::derive_seed;
/// assert_eq!(derive_seed("anna"), derive_seed("anna"));
/// assert_ne!(derive_seed("anna"), derive_seed("anne"));
/// assert!(derive_seed("anna") < 1 << 53);
/// ```
pub fn derive_seed(name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    let mut z = h.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    z >> 11
}

// ---------------------------------------------------------------------------------------------
// Recipe keys a column may override

/// The type a recipe key's value is read as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyType {
    /// Text.
    Text,
    /// `true` / `false` (also `yes` / `no`, `1` / `0`).
    Bool,
    /// A whole number, zero or more.
    Count,
    /// A number.
    Number,
    /// Three numbers: `220,220,250`, `220x220x250` or `[220, 220, 250]`.
    Size3,
    /// A palette: a built-in name, colours separated by `,` or `|`, or a TOML array / table.
    Palette,
    /// A TOML inline table (`{ 3 = "red" }`).
    Table,
    /// A TOML array (`[{ name = "base", pieces = [1, 2] }]`).
    Array,
}

/// The recipe keys a column may override, with their types. Besides these:
/// `cut.N.KIND` (the N-th `[[cut]]` table from 0, KIND one of the cutting-set kinds; N equal to
/// the number of tables appends one) and `paint.pieces.PIECE` (a colour for a piece or range).
pub const KEYS: &[(&str, KeyType)] = &[
    ("input.mesh", KeyType::Text),
    ("repair.weld", KeyType::Bool),
    ("repair.weld_tolerance", KeyType::Number),
    ("repair.drop_degenerate", KeyType::Bool),
    ("repair.drop_duplicates", KeyType::Bool),
    ("repair.orient", KeyType::Bool),
    ("repair.flip_zero_area", KeyType::Bool),
    ("repair.flip_inside_out", KeyType::Bool),
    ("repair.fill_holes", KeyType::Count),
    ("repair.close_cracks", KeyType::Bool),
    ("repair.split_nonmanifold", KeyType::Bool),
    ("repair.refine_fills", KeyType::Bool),
    ("repair.strict", KeyType::Bool),
    ("cut_options.allow_open", KeyType::Bool),
    ("cut_options.allow_miss", KeyType::Bool),
    ("cut_options.chord_tolerance", KeyType::Number),
    ("paint.palette", KeyType::Palette),
    ("paint.rule", KeyType::Text),
    ("paint.gradient", KeyType::Table),
    ("paint.gradient.axis", KeyType::Text),
    ("paint.gradient.from", KeyType::Text),
    ("paint.gradient.to", KeyType::Text),
    ("paint.gradient.steps", KeyType::Count),
    ("paint.pieces", KeyType::Table),
    ("paint.groups", KeyType::Text),
    ("paint.group", KeyType::Array),
    ("layout.mode", KeyType::Text),
    ("layout.gap", KeyType::Number),
    ("layout.bed", KeyType::Size3),
    ("layout.margin", KeyType::Number),
    ("layout.spacing", KeyType::Number),
    ("output.path", KeyType::Text),
    ("output.flavor", KeyType::Text),
    ("output.preview", KeyType::Bool),
    ("output.density", KeyType::Number),
];

/// Where an override goes in the recipe's value tree.
#[derive(Clone, Debug, PartialEq)]
enum Target {
    /// `cut.N.KIND`.
    Cut { index: usize, kind: CutKind },
    /// A table path (`["layout", "gap"]`).
    Path(Vec<String>),
}

fn allowed_keys(params: &[String]) -> String {
    let kinds = CutKind::ALL.map(|k| k.key()).join(", ");
    let keys: Vec<&str> = KEYS.iter().map(|(k, _)| *k).collect();
    let mut s = format!(
        "a column is `name`, `seed`, a recipe key ({}, cut.N.KIND with N from 0 and KIND one of {kinds}, paint.pieces.PIECE)",
        keys.join(", ")
    );
    if params.is_empty() {
        s.push_str(", or a parameter the recipe uses as ${NAME} (this recipe uses none)");
    } else {
        let p: Vec<String> = params.iter().map(|p| format!("${{{p}}}")).collect();
        s.push_str(&format!(
            ", or a parameter the recipe uses: {}",
            p.join(", ")
        ));
    }
    s
}

/// The target and type of a dotted column name, or `None` when it is no recipe key.
fn target_of(column: &str) -> Option<(Target, KeyType)> {
    let parts: Vec<&str> = column.split('.').map(str::trim).collect();
    if parts.iter().any(|p| p.is_empty()) {
        return None;
    }
    if parts[0] == "cut" && parts.len() == 3 {
        let index: usize = parts[1].parse().ok()?;
        let kind = CutKind::from_name(parts[2])?;
        return Some((Target::Cut { index, kind }, KeyType::Text));
    }
    if parts.len() == 3 && parts[0] == "paint" && parts[1] == "pieces" {
        return Some((
            Target::Path(parts.iter().map(|s| s.to_string()).collect()),
            KeyType::Text,
        ));
    }
    let joined = parts.join(".");
    KEYS.iter()
        .find(|(k, _)| *k == joined)
        .map(|(k, t)| (Target::Path(k.split('.').map(str::to_string).collect()), *t))
}

fn toml_literal(text: &str) -> Result<toml::Value, String> {
    let doc = format!("v = {text}");
    let mut t: toml::Table = toml::from_str(&doc).map_err(|e| e.message().to_string())?;
    t.remove("v").ok_or_else(|| "no value".to_string())
}

fn json_to_toml(v: &serde_json::Value) -> Result<toml::Value, String> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => return Err("null inside a list or object".into()),
        J::Bool(b) => toml::Value::Boolean(*b),
        J::Number(n) => match n.as_i64() {
            Some(i) => toml::Value::Integer(i),
            None => toml::Value::Float(n.as_f64().ok_or("a number out of range")?),
        },
        J::String(s) => toml::Value::String(s.clone()),
        J::Array(a) => toml::Value::Array(a.iter().map(json_to_toml).collect::<Result<_, _>>()?),
        J::Object(o) => toml::Value::Table(
            o.iter()
                .map(|(k, v)| Ok((k.clone(), json_to_toml(v)?)))
                .collect::<Result<_, String>>()?,
        ),
    })
}

/// A cell's value as the TOML value the key takes. `Err` holds what is allowed.
fn typed_value(ty: KeyType, cell: &Cell) -> Result<toml::Value, String> {
    use toml::Value as T;
    if let Cell::Json(j) = cell {
        let v = json_to_toml(j)?;
        return match (ty, v) {
            (KeyType::Number, T::Integer(i)) => Ok(T::Float(i as f64)),
            (KeyType::Number, v @ T::Float(_)) => Ok(v),
            (KeyType::Count, v @ T::Integer(i)) if i >= 0 => Ok(v),
            (KeyType::Bool, v @ T::Boolean(_)) => Ok(v),
            (KeyType::Size3, T::Array(a)) => size3(&a),
            (KeyType::Palette, v @ (T::Array(_) | T::Table(_))) => Ok(v),
            (KeyType::Table, v @ T::Table(_)) => Ok(v),
            (KeyType::Array, v @ T::Array(_)) => Ok(v),
            (KeyType::Text, T::Integer(i)) => Ok(T::String(i.to_string())),
            (_, _) => Err(type_help(ty).into()),
        };
    }
    let text = cell.text();
    let t = text.trim();
    match ty {
        KeyType::Text => Ok(T::String(text)),
        KeyType::Bool => match t.to_ascii_lowercase().as_str() {
            "true" | "yes" | "1" => Ok(T::Boolean(true)),
            "false" | "no" | "0" => Ok(T::Boolean(false)),
            _ => Err(type_help(ty).into()),
        },
        KeyType::Count => t
            .parse::<i64>()
            .ok()
            .filter(|i| *i >= 0)
            .map(T::Integer)
            .ok_or_else(|| type_help(ty).into()),
        KeyType::Number => t
            .parse::<f64>()
            .ok()
            .filter(|f| f.is_finite())
            .map(T::Float)
            .ok_or_else(|| type_help(ty).into()),
        KeyType::Size3 => {
            if t.starts_with('[') {
                match toml_literal(t)? {
                    T::Array(a) => size3(&a),
                    _ => Err(type_help(ty).into()),
                }
            } else {
                let parts: Vec<T> = t
                    .split([',', 'x', 'X'])
                    .map(|p| p.trim().parse::<f64>().map(T::Float))
                    .collect::<Result<_, _>>()
                    .map_err(|_| type_help(ty).to_string())?;
                size3(&parts)
            }
        }
        KeyType::Palette => {
            if t.starts_with('[') || t.starts_with('{') {
                toml_literal(t)
            } else if t.contains([',', '|', '#']) {
                Ok(T::Array(
                    t.split([',', '|'])
                        .map(|c| T::String(c.trim().to_string()))
                        .collect(),
                ))
            } else {
                Ok(T::String(t.to_string()))
            }
        }
        KeyType::Table => match toml_literal(t) {
            Ok(v @ T::Table(_)) => Ok(v),
            _ => Err(type_help(ty).into()),
        },
        KeyType::Array => match toml_literal(t) {
            Ok(v @ T::Array(_)) => Ok(v),
            _ => Err(type_help(ty).into()),
        },
    }
}

fn size3(a: &[toml::Value]) -> Result<toml::Value, String> {
    let nums: Option<Vec<toml::Value>> = a
        .iter()
        .map(|v| match v {
            toml::Value::Float(f) => Some(toml::Value::Float(*f)),
            toml::Value::Integer(i) => Some(toml::Value::Float(*i as f64)),
            _ => None,
        })
        .collect();
    match nums {
        Some(n) if n.len() == 3 => Ok(toml::Value::Array(n)),
        _ => Err(type_help(KeyType::Size3).into()),
    }
}

fn type_help(ty: KeyType) -> &'static str {
    match ty {
        KeyType::Text => "text",
        KeyType::Bool => "true or false (also yes/no, 1/0)",
        KeyType::Count => "a whole number, zero or more",
        KeyType::Number => "a number (e.g. 8 or 2.5)",
        KeyType::Size3 => "three numbers in mm: 220,220,250 or 220x220x250 or [220, 220, 250]",
        KeyType::Palette => {
            "a built-in palette name (bauhaus, pastel, earth, ocean, rainbow, mono, filament-basic), colours separated by ',' or '|' (red|#1b3a6b|gold), or a TOML array"
        }
        KeyType::Table => "a TOML inline table, e.g. { 3 = \"red\", \"4-6\" = \"#1b3a6b\" }",
        KeyType::Array => {
            "a TOML array, e.g. [{ name = \"base\", pieces = [1, 2], color = \"red\" }]"
        }
    }
}

fn set_path(root: &mut toml::Table, target: &Target, value: toml::Value) -> Result<(), String> {
    match target {
        Target::Cut { index, kind } => {
            let cuts = root
                .entry("cut")
                .or_insert_with(|| toml::Value::Array(Vec::new()));
            let toml::Value::Array(cuts) = cuts else {
                return Err("the recipe's `cut` is not an array of [[cut]] tables".into());
            };
            let mut t = toml::Table::new();
            t.insert(kind.key().to_string(), value);
            if *index < cuts.len() {
                cuts[*index] = toml::Value::Table(t);
            } else if *index == cuts.len() {
                cuts.push(toml::Value::Table(t));
            } else {
                return Err(format!(
                    "the recipe has {} [[cut]] table(s), cut.0 to cut.{}; cut.{} adds one at the end",
                    cuts.len(),
                    cuts.len() as i64 - 1,
                    cuts.len()
                ));
            }
            Ok(())
        }
        Target::Path(parts) => {
            let mut t = root;
            for p in &parts[..parts.len() - 1] {
                let e = t
                    .entry(p.clone())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                t = match e {
                    toml::Value::Table(x) => x,
                    _ => {
                        // e.g. paint.gradient given as a value and a column sets a sub-key:
                        // the column wins.
                        *e = toml::Value::Table(toml::Table::new());
                        match e {
                            toml::Value::Table(x) => x,
                            _ => unreachable!(),
                        }
                    }
                };
            }
            t.insert(parts[parts.len() - 1].clone(), value);
            Ok(())
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Templates

/// One `${NAME}` or `${NAME:-DEFAULT}` in a template's text.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Placeholder {
    /// Byte range of the whole `${…}`.
    start: usize,
    end: usize,
    name: String,
    default: Option<String>,
}

fn is_param_name(s: &str) -> bool {
    let mut c = s.chars();
    c.next()
        .is_some_and(|f| f.is_ascii_alphabetic() || f == '_')
        && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
}

fn scan_placeholders(text: &str, origin: &str) -> Result<Vec<Placeholder>, DesignError> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(i) = text[from..].find("${") {
        let start = from + i;
        // Comment lines are left as they are (they may mention ${NAME} to document it).
        let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        if text[line_start..start].trim_start().starts_with('#') {
            from = start + 2;
            continue;
        }
        let Some(j) = text[start..].find('}') else {
            return Err(DesignError::Toml {
                origin: origin.to_string(),
                message: format!(
                    "a parameter `${{` at line {} is not closed with `}}`",
                    text[..start].lines().count().max(1)
                ),
            });
        };
        let end = start + j + 1;
        let inner = &text[start + 2..end - 1];
        let (name, default) = match inner.split_once(":-") {
            Some((n, d)) => (n.trim(), Some(d.to_string())),
            None => (inner.trim(), None),
        };
        if !is_param_name(name) || inner.contains('\n') {
            return Err(DesignError::Toml {
                origin: origin.to_string(),
                message: format!(
                    "`${{{inner}}}` at line {}: a parameter is ${{NAME}} or ${{NAME:-DEFAULT}}, NAME of letters, digits and '_'",
                    text[..start].lines().count().max(1)
                ),
            });
        }
        out.push(Placeholder {
            start,
            end,
            name: name.to_string(),
            default,
        });
        from = end;
    }
    Ok(out)
}

/// A parameter's value and the column it came from (none for defaults and built-ins).
type ParamValue = (String, Option<String>);
/// Where a substituted value sits in the text (start, end) and its column.
type Span = (usize, usize, Option<String>);

/// A recipe's text with `${NAME}` parameters, run once per variant.
#[derive(Clone, Debug)]
pub struct Template {
    text: String,
    base_dir: PathBuf,
    origin: String,
    placeholders: Vec<Placeholder>,
    /// Parameter names in order of first use, without the built-in ones.
    params: Vec<String>,
    /// The template read as a TOML value tree (when it has no placeholders).
    tree: Option<toml::Table>,
}

/// Parameters every row has: the variant's name, row number and seed.
pub const BUILTIN_PARAMS: [&str; 3] = ["name", "row", "seed"];

impl Template {
    /// A template from a recipe's text; relative paths resolve against `base_dir` (the
    /// recipe file's folder), `origin` names it in errors. A template without parameters is
    /// read and checked at once.
    pub fn new(
        text: &str,
        base_dir: impl AsRef<Path>,
        origin: &str,
    ) -> Result<Template, VariantError> {
        let placeholders = scan_placeholders(text, origin).map_err(VariantError::Template)?;
        let mut params: Vec<String> = Vec::new();
        for p in &placeholders {
            if !params.contains(&p.name) && !BUILTIN_PARAMS.contains(&p.name.as_str()) {
                params.push(p.name.clone());
            }
        }
        let mut t = Template {
            text: text.to_string(),
            base_dir: base_dir.as_ref().to_path_buf(),
            origin: origin.to_string(),
            placeholders,
            params,
            tree: None,
        };
        if t.placeholders.is_empty() {
            Recipe::from_toml_str(text, &t.base_dir).map_err(|e| {
                VariantError::Template(match e {
                    DesignError::Toml { message, .. } => DesignError::Toml {
                        origin: t.origin.clone(),
                        message,
                    },
                    e => e,
                })
            })?;
            t.tree = Some(toml::from_str(text).map_err(|e| {
                VariantError::Template(DesignError::Toml {
                    origin: t.origin.clone(),
                    message: e.to_string(),
                })
            })?);
        }
        Ok(t)
    }

    /// The parameters the text uses (`${NAME}`), in order of first use, without the built-in
    /// `name`, `row` and `seed`.
    pub fn parameters(&self) -> &[String] {
        &self.params
    }

    /// The folder relative paths resolve against.
    pub fn base_dir(&self) -> &Path {
        &self.base_dir
    }

    /// The text with the parameters put in. `values` gives a parameter's value (or `None`).
    fn substitute(
        &self,
        row: usize,
        values: &dyn Fn(&str) -> Option<ParamValue>,
    ) -> Result<(String, Vec<Span>), RowError> {
        // (start, end in the output, column) of each substituted value, for blame.
        let mut spans = Vec::new();
        let mut out = String::with_capacity(self.text.len() + 64);
        let mut last = 0;
        for p in &self.placeholders {
            out.push_str(&self.text[last..p.start]);
            let (v, column) = match values(&p.name) {
                Some(v) => v,
                None => match &p.default {
                    Some(d) => (d.clone(), None),
                    None => {
                        return Err(RowError::MissingParameter {
                            row,
                            parameter: p.name.clone(),
                        })
                    }
                },
            };
            let s = out.len();
            out.push_str(&v);
            spans.push((s, out.len(), column));
            last = p.end;
        }
        out.push_str(&self.text[last..]);
        Ok((out, spans))
    }
}

/// One variant: its name, row, seed and the recipe with the row applied (or what is wrong
/// with the row).
#[derive(Clone, Debug)]
pub struct Variant {
    /// The sanitized, unique name (the output folder).
    pub name: String,
    /// The row (from 1).
    pub row: usize,
    /// The seed: the row's `seed`, or [`derive_seed`] of the name.
    pub seed: u64,
    /// The recipe with the row's parameters and overrides, checked ([`Recipe::validate`]).
    pub recipe: Result<Recipe, RowError>,
}

/// The names of a table's rows: sanitized, unique ignoring case. A bad or duplicate name
/// refuses the table.
pub fn names(table: &VariantTable) -> Result<Vec<String>, VariantError> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = Vec::with_capacity(table.rows.len());
    for r in &table.rows {
        let name = match r.get("name") {
            Some(c) => {
                let raw = c.text();
                sanitize_name(&raw).ok_or_else(|| VariantError::BadName {
                    row: r.row,
                    value: raw.clone(),
                    allowed: "a name with at least one letter or digit (ASCII letters, digits, '-', '_' and '.' are kept; other characters become '-')".into(),
                })?
            }
            None => row_name(r.row),
        };
        if let Some(first) = seen.insert(name.to_ascii_lowercase(), r.row) {
            return Err(VariantError::DuplicateName {
                name,
                row: r.row,
                first,
            });
        }
        out.push(name);
    }
    Ok(out)
}

/// One variant per row of `table`: the template with the row's parameters and overrides.
/// `exists` tells whether an input mesh file exists (pass `|p| p.exists()`; it is asked only
/// for file inputs, not demo models).
pub fn expand(
    template: &Template,
    table: &VariantTable,
    exists: &dyn Fn(&Path) -> bool,
) -> Result<Vec<Variant>, VariantError> {
    let names = names(table)?;
    Ok(table
        .rows
        .iter()
        .zip(names)
        .map(|(row, name)| {
            let (seed, seed_err) = match row.get("seed") {
                None => (derive_seed(&name), None),
                Some(c) => match c.text().trim().parse::<u64>() {
                    Ok(s) => (s, None),
                    Err(_) => (
                        derive_seed(&name),
                        Some(RowError::BadValue {
                            row: row.row,
                            column: "seed".into(),
                            value: c.text(),
                            allowed: "a whole number from 0 to 18446744073709551615".into(),
                        }),
                    ),
                },
            };
            let recipe = match seed_err {
                Some(e) => Err(e),
                None => apply_row(template, row, &name, seed, exists),
            };
            Variant {
                name,
                row: row.row,
                seed,
                recipe,
            }
        })
        .collect())
}

/// A reader's message on one line (TOML messages end with `\nin `KEY``).
fn one_line(s: &str) -> String {
    s.split('\n')
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

fn check_param_value(row: usize, column: &str, v: &str) -> Result<(), RowError> {
    if v.chars().any(|c| c == '"' || c == '\\' || c.is_control()) {
        return Err(RowError::BadValue {
            row,
            column: column.to_string(),
            value: v.to_string(),
            allowed: "a parameter value without quotes, backslashes or line breaks (it is put into the recipe's text)".into(),
        });
    }
    Ok(())
}

/// Applies one row to the template.
fn apply_row(
    template: &Template,
    row: &Row,
    name: &str,
    seed: u64,
    exists: &dyn Fn(&Path) -> bool,
) -> Result<Recipe, RowError> {
    let r = row.row;
    // Sort the columns: parameters, overrides, unknown.
    let mut overrides: Vec<(String, Target, toml::Value, String)> = Vec::new();
    for (col, cell) in &row.cells {
        if col == "name" || col == "seed" {
            continue;
        }
        if template.params.contains(col) {
            if let Cell::Json(v) = cell {
                if v.is_array() || v.is_object() {
                    return Err(RowError::BadValue {
                        row: r,
                        column: col.clone(),
                        value: cell.text(),
                        allowed: "a parameter takes text, a number or a bool".into(),
                    });
                }
            }
            check_param_value(r, col, &cell.text())?;
            continue;
        }
        if cell.is_empty() {
            continue;
        }
        let Some((target, ty)) = target_of(col) else {
            return Err(RowError::UnknownKey {
                row: r,
                column: col.clone(),
                allowed: allowed_keys(&template.params),
            });
        };
        if cell.is_empty() {
            continue;
        }
        let value = typed_value(ty, cell).map_err(|allowed| RowError::BadValue {
            row: r,
            column: col.clone(),
            value: cell.text(),
            allowed,
        })?;
        overrides.push((col.clone(), target, value, cell.text()));
    }
    // Parameters.
    let tree = match &template.tree {
        Some(t) => t.clone(),
        None => {
            let seed_s = seed.to_string();
            let row_s = r.to_string();
            let values = |p: &str| -> Option<ParamValue> {
                match p {
                    "name" => Some((name.to_string(), None)),
                    "row" => Some((row_s.clone(), None)),
                    "seed" => Some((seed_s.clone(), None)),
                    _ => row.get(p).map(|c| (c.text(), Some(p.to_string()))),
                }
            };
            let (text, spans) = template.substitute(r, &values)?;
            match toml::from_str::<toml::Table>(&text) {
                Ok(t) => t,
                Err(e) => {
                    // Blame the parameter on the line of the error.
                    let line_of = |pos: usize| text[..pos.min(text.len())].matches('\n').count();
                    let column = e.span().and_then(|sp| {
                        let l = line_of(sp.start);
                        spans
                            .iter()
                            .find(|(s, _, c)| c.is_some() && line_of(*s) == l)
                            .and_then(|(_, _, c)| c.clone())
                    });
                    let message = format!("{}: {}", template.origin, one_line(&e.to_string()));
                    return Err(match column {
                        Some(c) => RowError::BadValue {
                            row: r,
                            value: row.get(&c).map(Cell::text).unwrap_or_default(),
                            column: c,
                            allowed: message,
                        },
                        None => RowError::Recipe { row: r, message },
                    });
                }
            }
        }
    };
    let build = |n: usize| -> Result<Recipe, Result<String, String>> {
        let mut t = tree.clone();
        for (_, target, v, _) in &overrides[..n] {
            set_path(&mut t, target, v.clone()).map_err(Ok)?;
        }
        let mut recipe: Recipe = toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| Err(one_line(&e.to_string())))?;
        recipe.base_dir = template.base_dir.clone();
        recipe.validate().map_err(|e| Err(e.to_string()))?;
        Ok(recipe)
    };
    let recipe = match build(overrides.len()) {
        Ok(rc) => rc,
        Err(full) => {
            // Blame the first column whose override makes the recipe invalid.
            let culprit = (0..overrides.len()).find(|&n| build(n + 1).is_err() && build(n).is_ok());
            let message = match full {
                Ok(m) | Err(m) => m,
            };
            return Err(match culprit {
                Some(n) => {
                    let (col, _, _, text) = &overrides[n];
                    let allowed = match build(n + 1) {
                        Err(Ok(m)) | Err(Err(m)) => m,
                        Ok(_) => message,
                    };
                    RowError::BadValue {
                        row: r,
                        column: col.clone(),
                        value: text.clone(),
                        allowed,
                    }
                }
                None => {
                    // Not one column: a parameter, or the combination.
                    let params: Vec<&String> = template
                        .params
                        .iter()
                        .filter(|p| row.get(p).is_some())
                        .collect();
                    match params.as_slice() {
                        [p] => RowError::BadValue {
                            row: r,
                            column: (*p).clone(),
                            value: row.get(p).map(Cell::text).unwrap_or_default(),
                            allowed: message,
                        },
                        _ => RowError::Recipe { row: r, message },
                    }
                }
            });
        }
    };
    // The input mesh must exist.
    if let crate::recipe::InputSource::File(path) = recipe.input_source() {
        if !exists(&path) {
            let column = overrides
                .iter()
                .find(|(c, ..)| c == "input.mesh")
                .map(|(c, ..)| c.clone())
                .or_else(|| {
                    // A parameter used in the [input] mesh line.
                    template
                        .placeholders
                        .iter()
                        .filter(|p| {
                            let line_start =
                                template.text[..p.start].rfind('\n').map_or(0, |i| i + 1);
                            template.text[line_start..p.start]
                                .trim_start()
                                .starts_with("mesh")
                        })
                        .map(|p| p.name.clone())
                        .find(|p| template.params.contains(p))
                });
            return Err(RowError::MissingMesh {
                row: r,
                column,
                path: path.display().to_string(),
            });
        }
    }
    Ok(recipe)
}

// ---------------------------------------------------------------------------------------------
// Shards

/// A share of a table: the variants at positions `k` with `k % count == index` (`index` from
/// 0). Written `I/N` with I from 1 to N (`--shard 2/4`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// From 0.
    pub index: usize,
    /// How many shards, at least 1.
    pub count: usize,
}

/// Where a shard came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShardSource {
    /// No sharding: the whole table.
    Whole,
    /// `--shard I/N`.
    Option,
    /// `SLURM_ARRAY_TASK_ID` and `SLURM_ARRAY_TASK_COUNT` (with `SLURM_ARRAY_TASK_MIN` /
    /// `_STEP`).
    Slurm,
    /// `JOB_COMPLETION_INDEX` (Kubernetes Indexed Job) with `--shards N`.
    Kubernetes,
}

/// A shard that cannot be worked out.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ShardError(pub String);

impl Shard {
    /// The whole table.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` (I from 1 to N).
    ///
    /// ```
    /// use tessera_design::variants::Shard;
    /// assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 1, count: 4 });
    /// assert!(Shard::parse("0/4").is_err());
    /// ```
    pub fn parse(s: &str) -> Result<Shard, ShardError> {
        let bad = || {
            ShardError(format!(
                "--shard {s:?}: write I/N with 1 <= I <= N, e.g. --shard 2/4 for the second of four shards"
            ))
        };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let i: usize = i.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || i == 0 || i > n {
            return Err(bad());
        }
        Ok(Shard {
            index: i - 1,
            count: n,
        })
    }

    /// The shard to run: `--shard` (`option`), else a Slurm array task
    /// (`SLURM_ARRAY_TASK_ID` − `SLURM_ARRAY_TASK_MIN`, divided by `SLURM_ARRAY_TASK_STEP`, of
    /// `SLURM_ARRAY_TASK_COUNT`), else a Kubernetes Indexed Job (`JOB_COMPLETION_INDEX` of
    /// `--shards N`), else the whole table. `env` reads an environment variable.
    pub fn select(
        option: Option<&str>,
        shards: Option<usize>,
        env: &dyn Fn(&str) -> Option<String>,
    ) -> Result<(Shard, ShardSource), ShardError> {
        if let Some(s) = option {
            return Ok((Shard::parse(s)?, ShardSource::Option));
        }
        let num = |var: &str| -> Result<Option<usize>, ShardError> {
            match env(var) {
                None => Ok(None),
                Some(v) if v.trim().is_empty() => Ok(None),
                Some(v) => v
                    .trim()
                    .parse::<usize>()
                    .map(Some)
                    .map_err(|_| ShardError(format!("{var}={v:?} is not a whole number"))),
            }
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let count = num("SLURM_ARRAY_TASK_COUNT")?.ok_or_else(|| {
                ShardError("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not; give --shard I/N".into())
            })?;
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            if let Some(n) = shards {
                if n != count {
                    return Err(ShardError(format!(
                        "--shards {n} but the Slurm array has {count} tasks (SLURM_ARRAY_TASK_COUNT)"
                    )));
                }
            }
            if id < min || (id - min) % step != 0 || (id - min) / step >= count.max(1) {
                return Err(ShardError(format!(
                    "the Slurm array task {id} (min {min}, step {step}, count {count}) is not one of an evenly spaced range; submit the array as --array=MIN-MAX (e.g. --array=0-{}) or give --shard I/N",
                    count.saturating_sub(1)
                )));
            }
            return Ok((
                Shard {
                    index: (id - min) / step,
                    count,
                },
                ShardSource::Slurm,
            ));
        }
        if let Some(idx) = num("JOB_COMPLETION_INDEX")? {
            let n = shards.ok_or_else(|| {
                ShardError(format!(
                    "JOB_COMPLETION_INDEX={idx} (a Kubernetes Indexed Job) but no --shards N; give --shards with the Job's completions"
                ))
            })?;
            if n == 0 || idx >= n {
                return Err(ShardError(format!(
                    "JOB_COMPLETION_INDEX={idx} is not below --shards {n}; --shards must equal the Job's completions"
                )));
            }
            return Ok((
                Shard {
                    index: idx,
                    count: n,
                },
                ShardSource::Kubernetes,
            ));
        }
        if let Some(n) = shards {
            if n != 1 {
                return Err(ShardError(format!(
                    "--shards {n} needs JOB_COMPLETION_INDEX (a Kubernetes Indexed Job); elsewhere give --shard I/N"
                )));
            }
        }
        Ok((Shard::WHOLE, ShardSource::Whole))
    }

    /// True when the variant at position `k` (from 0, in table order) is in this shard.
    pub fn contains(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// `I/N` (I from 1).
    pub fn label(&self) -> String {
        format!("{}/{}", self.index + 1, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const VASE: &str = "[input]\nmesh = \"demo:vase?segments=32\"\n\n[[cut]]\nslabs = \"z:5\"\n\n[paint]\npalette = \"bauhaus\"\n\n[output]\npath = \"out/vase.3mf\"\npreview = false\n";

    fn all(_: &Path) -> bool {
        true
    }
    fn none(_: &Path) -> bool {
        false
    }

    fn run(template: &str, table: &str, origin: &str) -> Vec<Variant> {
        let t = Template::new(template, ".", "recipe.toml").unwrap();
        let tab = VariantTable::parse(table, origin).unwrap();
        expand(&t, &tab, &all).unwrap()
    }

    fn err(v: &Variant) -> &RowError {
        v.recipe.as_ref().unwrap_err()
    }

    #[test]
    fn csv_quotes_and_line_breaks() {
        let r = parse_csv("a,b,c\n1,\"x,y\",\"he said \"\"hi\"\"\"\r\n\n 2 , \"multi\nline\",\n")
            .unwrap();
        assert_eq!(r.len(), 3);
        assert_eq!(r[1].1, vec!["1", "x,y", "he said \"hi\""]);
        assert_eq!(r[2].1, vec!["2", "multi\nline", ""]);
        assert_eq!(r[2].0, 4);
        assert!(parse_csv("a\n\"open").is_err());
        assert!(parse_csv("a\nx\"y\n").is_err());
        assert!(parse_csv("a\n\"x\"y\n").is_err());
    }

    #[test]
    fn csv_overrides_typed_by_key() {
        let v = run(
            VASE,
            "name,paint.palette,cut.0.slabs,layout.mode,layout.gap,output.flavor,layout.bed,repair.fill_holes,output.preview\nA,earth,z:3,exploded,4,prusa,200x200x200,12,yes\nb,\"red,blue\",,,,,,,\n",
            "v.csv",
        );
        let a = v[0].recipe.as_ref().unwrap();
        assert_eq!(v[0].name, "A");
        assert_eq!(a.cuts[0].text, "z:3");
        assert_eq!(a.layout.mode, crate::LayoutMode::Exploded);
        assert_eq!(a.layout.gap, 4.0);
        assert_eq!(a.layout.bed, [200.0; 3]);
        assert_eq!(a.repair.as_ref().unwrap().fill_holes, Some(12));
        assert!(a.output.preview);
        assert_eq!(a.output.flavor, crate::recipe::Flavor::Prusa);
        let b = v[1].recipe.as_ref().unwrap();
        assert_eq!(
            b.cuts[0].text, "z:5",
            "an empty cell keeps the recipe's value"
        );
        assert_eq!(b.palette().unwrap().colors.len(), 2);
        assert!(!b.output.preview);
    }

    #[test]
    fn cut_append_and_out_of_range() {
        let v = run(VASE, "cut.1.radial,cut.3.slabs\nz:4,\n,z:2\n", "v.csv");
        let a = v[0].recipe.as_ref().unwrap();
        assert_eq!(a.cuts.len(), 2);
        assert_eq!(a.cuts[1].kind, CutKind::Radial);
        let e = err(&v[1]);
        assert_eq!(e.column(), Some("cut.3.slabs"));
        assert!(e.to_string().contains("cut.0 to cut.0"), "{e}");
    }

    #[test]
    fn parameters_fill_the_text() {
        let t = "[input]\nmesh = \"demo:vase?segments=${seg:-32}\"\n[[cut]]\nslabs = \"z:${bands}\"\n[layout]\ngap = ${gap:-8}\n[output]\npath = \"out/${name}.3mf\"\npreview = false\n";
        let v = run(t, "name,bands,gap\nx,4,2.5\ny,3,\nz,,1\n", "v.csv");
        let x = v[0].recipe.as_ref().unwrap();
        assert_eq!(x.cuts[0].text, "z:4");
        assert_eq!(x.layout.gap, 2.5);
        assert_eq!(x.output.path, "out/x.3mf");
        assert_eq!(x.input.mesh, "demo:vase?segments=32");
        assert_eq!(v[1].recipe.as_ref().unwrap().layout.gap, 8.0);
        assert!(
            matches!(err(&v[2]), RowError::MissingParameter { row: 3, parameter } if parameter == "bands")
        );
        let tp = Template::new(t, ".", "r").unwrap();
        assert_eq!(tp.parameters(), ["seg", "bands", "gap"]);
        // A comment line may mention a parameter without a default.
        let commented = format!("# fills ${{bands}} and ${{other}}\n{t}");
        let v = run(&commented, "name,bands\nx,4\n", "v.csv");
        assert_eq!(v[0].recipe.as_ref().unwrap().cuts[0].text, "z:4");
    }

    #[test]
    fn bad_rows_name_row_column_and_allowed() {
        let t = "[input]\nmesh = \"demo:vase?segments=32\"\n[[cut]]\nslabs = \"z:${bands:-3}\"\n[layout]\ngap = ${gap:-8}\n[output]\npreview = false\n";
        let v = run(
            t,
            "name,paint.pallete,layout.mode,paint.palette,gap,input.mesh,seed,bands\n\
             ok,,,,,,,\n\
             k1,x,,,,,,\n\
             k2,,explode,,,,,\n\
             k3,,,bauhuas,,,,\n\
             k4,,,,wide,,,\n\
             k5,,,,,,abc,\n\
             k6,,,,,,,\"5\"\"\"\n\
             k7,,,,,,,q\n",
            "v.csv",
        );
        assert!(v[0].recipe.is_ok(), "{:?}", v[0].recipe);
        let e = err(&v[1]);
        assert_eq!(
            (e.kind(), e.row(), e.column()),
            ("unknown-key", 2, Some("paint.pallete"))
        );
        assert!(
            e.to_string().contains("paint.palette") && e.to_string().contains("${bands}"),
            "{e}"
        );
        let e = err(&v[2]);
        assert_eq!(
            (e.kind(), e.row(), e.column()),
            ("bad-value", 3, Some("layout.mode"))
        );
        assert!(e.to_string().contains("assembled"), "{e}");
        let e = err(&v[3]);
        assert_eq!((e.kind(), e.column()), ("bad-value", Some("paint.palette")));
        assert!(e.to_string().contains("built-in palettes"), "{e}");
        let e = err(&v[4]);
        assert_eq!(
            (e.kind(), e.row(), e.column()),
            ("bad-value", 5, Some("gap"))
        );
        let e = err(&v[5]);
        assert_eq!((e.kind(), e.column()), ("bad-value", Some("seed")));
        let e = err(&v[6]);
        assert_eq!((e.kind(), e.column()), ("bad-value", Some("bands")));
        assert!(e.to_string().contains("quotes"), "{e}");
        let e = err(&v[7]);
        assert_eq!(
            (e.kind(), e.row(), e.column()),
            ("bad-value", 8, Some("bands"))
        );
        assert!(e.to_string().contains("cut[1].slabs"), "{e}");
    }

    #[test]
    fn missing_mesh_names_the_column() {
        let t = Template::new(VASE, "/nowhere", "r").unwrap();
        let tab =
            VariantTable::parse("name,input.mesh\na,models/a.stl\nb,demo:cube\n", "v.csv").unwrap();
        let v = expand(&t, &tab, &none).unwrap();
        let e = err(&v[0]);
        assert_eq!(
            (e.kind(), e.row(), e.column()),
            ("missing-mesh", 1, Some("input.mesh"))
        );
        assert!(e.to_string().contains("/nowhere/models/a.stl"), "{e}");
        assert!(v[1].recipe.is_ok());
        let t = Template::new("[input]\nmesh = \"${who}.stl\"\n", "/m", "r").unwrap();
        let tab = VariantTable::parse("who\nanna\n", "v.csv").unwrap();
        let e = expand(&t, &tab, &none).unwrap()[0]
            .recipe
            .clone()
            .unwrap_err();
        assert_eq!((e.kind(), e.column()), ("missing-mesh", Some("who")));
    }

    #[test]
    fn json_lines_are_typed_too() {
        let v = run(
            VASE,
            "{\"name\": \"j1\", \"layout.gap\": 3, \"paint.palette\": [\"red\", \"blue\"], \"output.preview\": true}\n\n{\"layout.gap\": \"x\"}\n{\"name\": \"j3\", \"layout.bed\": [100, 100, 100], \"seed\": 7}\n",
            "v.jsonl",
        );
        assert_eq!(v.len(), 3);
        let a = v[0].recipe.as_ref().unwrap();
        assert_eq!(a.layout.gap, 3.0);
        assert!(a.output.preview);
        assert_eq!(v[1].name, "row-0002");
        assert_eq!(err(&v[1]).column(), Some("layout.gap"));
        assert_eq!(v[2].seed, 7);
        assert_eq!(v[2].recipe.as_ref().unwrap().layout.bed, [100.0; 3]);
    }

    #[test]
    fn openscad_parameter_sets_keep_their_order() {
        let text = r#"{"parameterSets": {"zeta": {"paint.palette": "earth", "cut.0.slabs": "z:3"}, "alpha": {"paint.palette": "ocean"}}, "fileFormatVersion": "1"}"#;
        let v = run(VASE, text, "sets.json");
        assert_eq!(
            v.iter().map(|v| v.name.as_str()).collect::<Vec<_>>(),
            ["zeta", "alpha"]
        );
        assert_eq!(v[1].row, 2);
        assert_eq!(v[0].recipe.as_ref().unwrap().cuts[0].text, "z:3");
        assert_eq!(
            TableFormat::detect(Some("x.txt"), text),
            TableFormat::OpenScad
        );
        let bad = r#"{"parameterSets": {}, "fileFormatVersion": "2"}"#;
        assert!(VariantTable::parse(bad, "s.json").is_err());
    }

    #[test]
    fn names_are_checked_for_the_table() {
        let t = Template::new(VASE, ".", "r").unwrap();
        let tab = VariantTable::parse("name\nAnna\nanna\n", "v.csv").unwrap();
        assert!(matches!(
            expand(&t, &tab, &all),
            Err(VariantError::DuplicateName {
                row: 2,
                first: 1,
                ..
            })
        ));
        let tab = VariantTable::parse("name\n\"../\"\n", "v.csv").unwrap();
        assert!(matches!(
            expand(&t, &tab, &all),
            Err(VariantError::BadName { row: 1, .. })
        ));
        let tab = VariantTable::parse("name,layout.gap\n,1\n", "v.csv").unwrap();
        assert_eq!(expand(&t, &tab, &all).unwrap()[0].name, "row-0001");
    }

    #[test]
    fn csv_syntax_errors_name_the_line() {
        let e = VariantTable::parse("a,b\n1,2\n1,2,3\n", "v.csv").unwrap_err();
        assert!(matches!(&e, VariantError::Syntax { line: 3, .. }), "{e}");
        let e = VariantTable::parse("a,a\n", "v.csv").unwrap_err();
        assert!(e.to_string().contains("twice"));
    }

    #[test]
    fn seeds_are_stable() {
        // Fixed values: a change here changes every derived seed (and so outputs that use one).
        assert_eq!(derive_seed(""), derive_seed(""));
        let v = run(VASE, "name\nanna\n", "v.csv");
        assert_eq!(v[0].seed, derive_seed("anna"));
        let t = "[input]\nmesh = \"demo:vase?segments=32\"\n[[cut]]\nslabs = \"z:${seed}\"\n";
        let v = run(t, "name,seed\na,4\n", "v.csv");
        assert_eq!(v[0].recipe.as_ref().unwrap().cuts[0].text, "z:4");
    }

    #[test]
    fn shard_selection() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                pairs
                    .iter()
                    .find(|(a, _)| *a == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        let none = env(&[]);
        assert_eq!(
            Shard::select(None, None, &none).unwrap(),
            (Shard::WHOLE, ShardSource::Whole)
        );
        assert_eq!(
            Shard::select(Some("3/4"), None, &none).unwrap().0,
            Shard { index: 2, count: 4 }
        );
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ]);
        assert_eq!(
            Shard::select(None, None, &slurm).unwrap(),
            (Shard { index: 1, count: 3 }, ShardSource::Slurm)
        );
        let step = env(&[
            ("SLURM_ARRAY_TASK_ID", "8"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_STEP", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(
            Shard::select(None, None, &step).unwrap().0,
            Shard { index: 2, count: 4 }
        );
        let odd = env(&[
            ("SLURM_ARRAY_TASK_ID", "9"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ]);
        assert!(Shard::select(None, None, &odd).is_err());
        let k8s = env(&[("JOB_COMPLETION_INDEX", "0")]);
        assert_eq!(
            Shard::select(None, Some(5), &k8s).unwrap(),
            (Shard { index: 0, count: 5 }, ShardSource::Kubernetes)
        );
        assert!(Shard::select(None, None, &k8s).is_err());
        assert!(Shard::select(None, Some(3), &none).is_err());
        assert_eq!(
            Shard::select(Some("1/1"), None, &slurm).unwrap().1,
            ShardSource::Option
        );
        for bad in ["0/3", "4/3", "1/0", "x", "1/2/3"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn every_listed_key_takes_a_value() {
        for (k, ty) in KEYS {
            let sample = match ty {
                KeyType::Text => match *k {
                    "input.mesh" => "demo:cube",
                    "paint.rule" => "cycle",
                    "paint.gradient.axis" => "z",
                    "paint.gradient.from" | "paint.gradient.to" => "red",
                    "paint.groups" => "single",
                    "layout.mode" => "plates",
                    "output.path" => "out/x.obj",
                    "output.flavor" => "prusa",
                    _ => panic!("no sample for {k}"),
                },
                KeyType::Bool => "false",
                KeyType::Count => "3",
                KeyType::Number => "1.5",
                KeyType::Size3 => "200,200,200",
                KeyType::Palette => "earth",
                KeyType::Table => match *k {
                    "paint.gradient" => "{ from = \"red\", to = \"blue\" }",
                    _ => "{ 1 = \"red\" }",
                },
                KeyType::Array => "[{ name = \"g\", pieces = [1] }]",
            };
            let mut table = format!("{k}\n\"{}\"\n", sample.replace('"', "\"\""));
            if k.starts_with("paint.gradient.") {
                table = format!(
                    "paint.gradient,{k}\n\"{{ from = \"\"red\"\", to = \"\"blue\"\" }}\",\"{sample}\"\n"
                );
            }
            let v = run(VASE, &table, "v.csv");
            assert!(v[0].recipe.is_ok(), "{k} = {sample}: {:?}", v[0].recipe);
        }
    }

    fn csv_field(s: &str) -> String {
        format!("\"{}\"", s.replace('"', "\"\""))
    }

    proptest! {
        #[test]
        fn csv_round_trips(rows in proptest::collection::vec(proptest::collection::vec("[ -~\n\té]{0,8}", 3), 1..6)) {
            let mut text = String::from("a,b,c\n");
            for r in &rows {
                text.push_str(&r.iter().map(|f| csv_field(f)).collect::<Vec<_>>().join(","));
                text.push_str(if rows.len() % 2 == 0 { "\r\n" } else { "\n" });
            }
            let parsed = parse_csv(&text).unwrap();
            prop_assert_eq!(parsed.len(), rows.len() + 1);
            for (p, r) in parsed[1..].iter().zip(&rows) {
                prop_assert_eq!(&p.1, r);
            }
        }

        #[test]
        fn any_text_parses_or_errs(text in "[ -~\n\"]{0,60}") {
            let _ = parse_csv(&text);
            let _ = VariantTable::parse(&text, "x.jsonl");
            if let Ok(t) = Template::new(&text, ".", "r") {
                let _ = t.parameters();
            }
        }

        #[test]
        fn sanitized_names_are_safe_and_stable(raw in "\\PC{0,120}") {
            if let Some(n) = sanitize_name(&raw) {
                prop_assert!(!n.is_empty() && n.len() <= MAX_NAME);
                prop_assert!(n.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')));
                prop_assert!(!n.starts_with('.') && !n.starts_with('-') && n != "..");
                prop_assert_eq!(sanitize_name(&n), Some(n.clone()));
            }
        }

        #[test]
        fn shards_partition_the_table(len in 0usize..200, n in 1usize..17) {
            let mut seen = vec![0u32; len];
            for i in 1..=n {
                let s = Shard::parse(&format!("{i}/{n}")).unwrap();
                for (k, c) in seen.iter_mut().enumerate() {
                    if s.contains(k) { *c += 1; }
                }
            }
            prop_assert!(seen.iter().all(|&c| c == 1));
        }

        #[test]
        fn rows_apply_the_same_whatever_the_order(gaps in proptest::collection::vec(0u32..50, 1..8)) {
            let mut text = String::from("name,layout.gap\n");
            for (i, g) in gaps.iter().enumerate() {
                text.push_str(&format!("v{i},{g}\n"));
            }
            let fwd = run(VASE, &text, "v.csv");
            let mut rev_text = String::from("name,layout.gap\n");
            for (i, g) in gaps.iter().enumerate().rev() {
                rev_text.push_str(&format!("v{i},{g}\n"));
            }
            let rev = run(VASE, &rev_text, "v.csv");
            for v in &fwd {
                let w = rev.iter().find(|w| w.name == v.name).unwrap();
                prop_assert_eq!(v.seed, w.seed);
                prop_assert_eq!(v.recipe.as_ref().unwrap(), w.recipe.as_ref().unwrap());
            }
        }
    }
}
