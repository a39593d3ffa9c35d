//! Messages in the user's terms. A job typed on the command line (`tessera cut`) is told
//! about in option spellings (`--chord-tolerance 0: …`, `--color 3=bleu: …`); a recipe's job
//! (`tessera run`) in recipe keys (`cut_options.allow_open = true`). The library errors name
//! recipe keys; this module rephrases them for the command line.
//!
//! Decided on the typed errors only — the variant and its fields (a key such as
//! `layout.gap` is data of [`DesignError::Invalid`]) — never on message text. Errors this
//! module does not know pass through unchanged, with their exit code.
//!
//! Conventions: said once (the rephrased message replaces the library's chain), numbered
//! from 1, numbers rounded by [`tessera_mesh::fmt_num`], long diagnoses on several lines
//! (the first line says what, the following lines, indented, say where and what to try).

use tessera_cut::CutError;
use tessera_design::{DesignError, Recipe};
use tessera_mesh::fmt_num;
use tessera_pipeline::PipelineError;

/// Where the job came from, which decides the words of its messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Options of `tessera cut`.
    Cli,
    /// A recipe file (`tessera run`, `tessera batch`).
    Recipe,
}

pub use crate::usage::Phrased;

/// Rephrases `e` for a job from `origin` built as `recipe`; unknown errors are returned
/// unchanged.
pub fn rephrase(e: anyhow::Error, recipe: &Recipe, origin: Origin) -> anyhow::Error {
    let code = crate::usage::exit_code(&e);
    let text = e.chain().find_map(|c| {
        if let Some(p) = c.downcast_ref::<PipelineError>() {
            return pipeline(p, recipe, origin);
        }
        if let Some(d) = c.downcast_ref::<DesignError>() {
            return design(d, recipe, origin);
        }
        if let Some(x) = c.downcast_ref::<CutError>() {
            return cut(x, recipe, origin);
        }
        None
    });
    match text {
        Some(text) => anyhow::Error::new(Phrased { text, code }),
        None => e,
    }
}

fn pipeline(p: &PipelineError, recipe: &Recipe, origin: Origin) -> Option<String> {
    match p {
        PipelineError::Recipe(d) | PipelineError::Design(d) => design(d, recipe, origin),
        PipelineError::Cut { input, source } => {
            cut(source, recipe, origin).map(|m| format!("cannot cut {input}: {m}"))
        }
        PipelineError::NotClosedAsWritten {
            piece,
            boundary_edges,
            nonmanifold_edges,
            inconsistent_edges,
        } => Some(format!(
            "piece {piece} would not be closed as written; nothing was written\n\
             {boundary_edges} open edge(s), {nonmanifold_edges} edge(s) on more than two \
             faces, {inconsistent_edges} edge(s) used twice in one direction\n\
             {} writes it anyway, marked closed: false",
            allow_open(origin)
        )),
        PipelineError::SlabsTooThin {
            set,
            kind,
            text,
            thickness,
            limit,
        } if origin == Origin::Cli => Some(format!(
            "--{} {text}: slabs {} mm thick, below the limit of {} mm (nothing prints that \
             thin); use fewer slabs or a larger spacing (cutting set {set})",
            cli_kind(kind),
            fmt_num(*thickness),
            fmt_num(*limit)
        )),
        _ => None,
    }
}

fn allow_open(origin: Origin) -> &'static str {
    match origin {
        Origin::Cli => "--allow-open",
        Origin::Recipe => "cut_options.allow_open = true",
    }
}

/// A recipe kind's option name (`fit_bed` → `fit-bed`).
fn cli_kind(kind: &str) -> String {
    kind.replace('_', "-")
}

/// The command-line spelling of the cutting set `set` (0-based): `--slabs z:5`.
fn set_option(recipe: &Recipe, set: usize) -> Option<String> {
    recipe
        .cuts
        .get(set)
        .map(|c| format!("--{} {}", c.kind.cli_name(), c.text))
}

fn cut(c: &CutError, recipe: &Recipe, origin: Origin) -> Option<String> {
    match c {
        CutError::NotClosed {
            boundary_edges,
            nonmanifold_edges,
            degenerate_triangles,
            examples,
            ..
        } => {
            let fix = match origin {
                Origin::Cli => {
                    "try --weld-tolerance 0.001 (weld near-coincident vertices), --fill-holes, \
                     or cut anyway with --allow-open (holes stay open)"
                }
                Origin::Recipe => {
                    "try [repair] weld_tolerance = 0.001, fill_holes = 64, or cut anyway with \
                     cut_options.allow_open = true (holes stay open)"
                }
            };
            let at: Vec<String> = examples
                .iter()
                .map(|e| {
                    format!(
                        "{} - {}",
                        tessera_mesh::fmt_point(e[0]),
                        tessera_mesh::fmt_point(e[1])
                    )
                })
                .collect();
            let at = if at.is_empty() {
                String::new()
            } else {
                format!("e.g. edges {}", at.join(", "))
            };
            let mut m = format!(
                "the mesh is not closed, so its cut faces cannot be rebuilt\n\
                 {boundary_edges} boundary edge(s), {nonmanifold_edges} non-manifold or \
                 inconsistently oriented edge(s), {degenerate_triangles} degenerate triangle(s)"
            );
            if !at.is_empty() {
                m.push('\n');
                m.push_str(&at);
            }
            m.push('\n');
            m.push_str(fix);
            Some(m)
        }
        CutError::Miss { set, message } if origin == Origin::Cli => Some(format!(
            "cutting set {} ({}) misses the model: {message}\n\
             --allow-miss makes this a warning",
            set + 1,
            set_option(recipe, *set).unwrap_or_default()
        )),
        CutError::BadSet { set, message } if origin == Origin::Cli => Some(format!(
            "{}: {message}",
            set_option(recipe, *set).unwrap_or_else(|| format!("cutting set {}", set + 1))
        )),
        CutError::PieceNotClosed {
            cell,
            lo,
            hi,
            defect,
        } => Some(format!(
            "a piece cannot be written as a closed solid (cell {} of the cutting sets, box {lo} \
             to {hi})\n{defect}\n{}",
            tessera_cut::fmt_cell(cell),
            if defect.kind == tessera_cut::written::PieceDefectKind::Collapsed {
                "move the cut a little (it passes a hair away from the model's surface)"
            } else {
                "repair the input where it touches itself (`tessera info` shows it after a \
                 weld), or move the cut"
            }
        )),
        CutError::BadOption(m) if origin == Origin::Cli => Some(format!(
            "{m} (--chord-tolerance {})",
            fmt_num(recipe.cut_options.chord_tolerance)
        )),
        _ => None,
    }
}

fn design(d: &DesignError, recipe: &Recipe, origin: Origin) -> Option<String> {
    if origin == Origin::Recipe {
        return None;
    }
    match d {
        DesignError::Invalid {
            key,
            value,
            allowed,
        } => Some(invalid(key, value, allowed, recipe)),
        DesignError::Cut {
            key, text, message, ..
        } => {
            let kind = key.rsplit('.').next().unwrap_or(key);
            Some(format!("--{} {text}: {message}", cli_kind(kind)))
        }
        DesignError::UnknownColor {
            key,
            value,
            allowed,
        } => Some(format!(
            "{}: '{value}' is not a colour\nuse {allowed}",
            option_of_key(key, value, recipe)
        )),
        DesignError::UnknownPalette { name, allowed } => Some(format!(
            "--palette {name}: no such palette; built-in palettes: {allowed}, or give a list of \
             colours, e.g. --palette red,#1b3a6b,yellow"
        )),
        DesignError::NotEnoughColors {
            needed,
            available,
            palette,
        } => Some(format!(
            "neighbors-differ needs {needed} colours for these pieces but palette '{palette}' \
             has only {available}\ngive a --palette with at least {needed} colours, a larger \
             --max-colors, or another --rule"
        )),
        DesignError::NoSuchPiece { key, piece, count } => Some(format!(
            "{}: there is no piece {piece} (the cut made {count} piece(s), numbered from 1)",
            option_of_key(key, "", recipe)
        )),
        DesignError::Uncoloured { pieces } => Some(format!(
            "--rule explicit, but piece(s) {pieces} have no colour\ngive every piece one with \
             --color N=COLOUR (e.g. --color {}=red), or use another --rule",
            pieces.split(',').next().unwrap_or("1").trim()
        )),
        DesignError::PieceTooBig {
            piece,
            size,
            bed,
            margin,
        } => Some(format!(
            "piece {piece} does not fit the bed in any flat orientation\nbed {} x {} mm, {} mm \
             high, keeping a {} mm margin; the piece's smallest footprint is {} x {} mm, {} mm \
             high\ncut it smaller (e.g. --fit-bed {},{},{} as the first cutting set) or give a \
             larger --bed",
            fmt_num(bed[0]),
            fmt_num(bed[1]),
            fmt_num(bed[2]),
            fmt_num(*margin),
            fmt_num(round1(size[0])),
            fmt_num(round1(size[1])),
            fmt_num(round1(size[2])),
            fmt_num(bed[0] - 2.0 * margin),
            fmt_num(bed[1] - 2.0 * margin),
            fmt_num(bed[2]),
        )),
        _ => None,
    }
}

/// Millimetres to 0.1 mm, for sizes in messages.
fn round1(x: f64) -> f64 {
    (x * 10.0).round() / 10.0
}

/// `key = value: allowed` in option terms.
fn invalid(key: &str, value: &str, allowed: &str, recipe: &Recipe) -> String {
    match key {
        "layout.margin" => {
            let b = recipe.layout.bed;
            format!(
                "--bed {},{},{}: too small; pieces keep a {} mm margin from the bed's edges, so \
                 the bed must be more than {} mm each way",
                fmt_num(b[0]),
                fmt_num(b[1]),
                fmt_num(b[2]),
                value,
                fmt_num(2.0 * recipe.layout.margin)
            )
        }
        "layout.bed" => {
            let b = recipe.layout.bed;
            format!(
                "--bed {},{},{}: give three positive sizes in mm, X,Y,Z (Z the highest print)",
                fmt_num(b[0]),
                fmt_num(b[1]),
                fmt_num(b[2])
            )
        }
        _ => format!("{}: {allowed}", option_of_key(key, value, recipe)),
    }
}

/// The command-line option (with its value) that sets a recipe key.
fn option_of_key(key: &str, value: &str, recipe: &Recipe) -> String {
    let v = value.trim_matches('"');
    let with = |opt: &str| {
        if v.is_empty() {
            opt.to_string()
        } else {
            format!("{opt} {v}")
        }
    };
    if let Some(p) = key.strip_prefix("paint.pieces.") {
        // The --color that gave this piece its colour (a range names all of its pieces).
        let n: Option<usize> = p.parse().ok();
        let given = recipe
            .paint
            .pieces
            .iter()
            .find(|(k, _)| match (k.split_once('-'), n) {
                (Some((a, b)), Some(n)) => {
                    a.trim().parse::<usize>().is_ok_and(|a| a <= n)
                        && b.trim().parse::<usize>().is_ok_and(|b| n <= b)
                }
                _ => k.as_str() == p,
            });
        return match given {
            Some((k, c)) => format!("--color {k}={c}"),
            None => format!("--color {p}=…"),
        };
    }
    if key.starts_with("paint.gradient") {
        return match &recipe.paint.gradient {
            Some(g) => {
                let mut stops = vec![g.from.clone()];
                stops.extend(g.via.iter().cloned());
                stops.push(g.to.clone());
                let axis = toml::Value::try_from(g.axis)
                    .ok()
                    .and_then(|a| a.as_str().map(str::to_string))
                    .unwrap_or_default();
                format!("--gradient {axis}:{}", stops.join(","))
            }
            None => "--gradient".to_string(),
        };
    }
    if let Some(rest) = key.strip_prefix("cut[") {
        if let Some(i) = rest.split(']').next().and_then(|n| n.parse::<usize>().ok()) {
            if let Some(o) = recipe.cuts.get(i.wrapping_sub(1)) {
                return format!("--{} {}", o.kind.cli_name(), o.text);
            }
        }
    }
    let opt = match key {
        "cut_options.chord_tolerance" => "--chord-tolerance",
        "layout.gap" => "--gap",
        "layout.mode" => "--layout",
        "paint.palette" => "--palette",
        "paint.rule" => "--rule",
        "paint.max_colors" => "--max-colors",
        "output.density" => "--density",
        "output.path" => "-o",
        "output.flavor" => "--flavor",
        "output.slicer" => "--slicer",
        "repair.weld_tolerance" => "--weld-tolerance",
        "repair.fill_holes" => "--fill-holes",
        "input.mesh" => "the input",
        // A key without an option of its own: said as the key, which docs/recipe.md lists.
        other => return format!("{other} = {value}"),
    };
    with(opt)
}
