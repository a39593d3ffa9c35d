//! Painting: one colour, group and filament slot per piece.
//!
//! Colour priority per piece: `paint.pieces` (explicit per piece) > a `[[paint.group]]`'s
//! `color` > the rule:
//! - `cycle`: piece `i` (1-based) gets palette colour `(i − 1) mod n`;
//! - `gradient`: the piece centroid's position along the axis, scaled to 0..1 over all the
//!   pieces' centroids, interpolates between two colours (componentwise in sRGB), or
//!   piecewise through evenly spaced `via` stops between them; `steps`
//!   quantises to that many colours, otherwise each distinct position is its own colour.
//!   Gradient colours are named `gradient-1`, `gradient-2`, … in axis order;
//! - `neighbors-differ`: pieces sharing a cap never share a colour, using the first `k`
//!   palette colours with `k` as small as possible (pieces with explicit colours are fixed and
//!   their colours forbidden to their neighbours). Exact — a DSatur-ordered branch and bound,
//!   proving minimality — for up to [`EXACT_LIMIT`] free pieces and within a search budget;
//!   beyond that DSatur greedy, with a note. A palette smaller than `k` is an error saying how
//!   many colours are needed;
//! - `explicit`: only the explicit colours; a piece without one is an error.
//!
//! Groups: the named `[[paint.group]]`s, then automatic groups for the others (`by-color`:
//! named after the colour; `single`: `all`; `per-piece`: `piece-001`, …). Filament slots number
//! the distinct colours (name and value) by first use in piece order, from 1.
//!
//! Guarantees: deterministic (same input, same output); never panics on user data.
//! Complexity: O(n) for cycle/explicit, O(n log n) for gradient, O(n² + search) for
//! neighbors-differ (the exact search is bounded by a node budget).

use crate::palette::{Color, Palette};
use crate::recipe::{GroupMode, PaintSpec, Rule};
use crate::DesignError;
use serde::Serialize;
use tessera_cut::CutResult;
use tessera_mesh::{Aabb, Mesh};

/// Most free pieces "neighbours differ" colours exactly (proven minimal).
pub const EXACT_LIMIT: usize = 60;

/// Search nodes the exact colouring may visit per colour count before giving up on proof.
const BUDGET: usize = 400_000;

/// What painting needs to know about a piece.
#[derive(Clone, Debug, PartialEq)]
pub struct PieceInfo {
    /// Piece number, 1-based (cut order).
    pub id: usize,
    /// Volume centroid (mm); the bounding-box centre for zero-volume pieces.
    pub centroid: [f64; 3],
    /// Bounding box.
    pub bbox: Aabb,
    /// Numbers (1-based) of the pieces sharing a cap with this one.
    pub neighbors: Vec<usize>,
}

impl PieceInfo {
    /// One info per piece of a cut, numbered from 1 in cut order.
    pub fn from_cut(result: &CutResult) -> Vec<PieceInfo> {
        result
            .pieces
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let n = p.neighbors.iter().map(|&j| j as usize + 1).collect();
                PieceInfo::from_mesh(i + 1, &p.mesh, n)
            })
            .collect()
    }

    /// Info for one mesh with its neighbours' numbers.
    pub fn from_mesh(id: usize, mesh: &Mesh, neighbors: Vec<usize>) -> PieceInfo {
        PieceInfo {
            id,
            centroid: centroid(mesh),
            bbox: mesh.bbox(),
            neighbors,
        }
    }
}

/// Volume centroid of a closed mesh (the bounding-box centre when the volume is ~0 or the
/// mesh is invalid).
pub fn centroid(mesh: &Mesh) -> [f64; 3] {
    let b = mesh.bbox();
    let c = b.center();
    if c.iter().any(|x| !x.is_finite()) {
        return [0.0; 3];
    }
    if mesh.validate().is_err() {
        return c;
    }
    let mut acc = [0.0; 3];
    let mut vol = 0.0;
    for t in 0..mesh.triangles.len() {
        let [a, p, q] = mesh.corners(t);
        let a = sub(a, c);
        let p = sub(p, c);
        let q = sub(q, c);
        let v = dot(a, cross(p, q)) / 6.0;
        vol += v;
        for k in 0..3 {
            acc[k] += v * (a[k] + p[k] + q[k]) / 4.0;
        }
    }
    let scale = b.diagonal().powi(3);
    if vol.abs() <= 1e-12 * scale || !vol.is_finite() {
        return c;
    }
    [
        c[0] + acc[0] / vol,
        c[1] + acc[1] / vol,
        c[2] + acc[2] / vol,
    ]
}

use tessera_mesh::vec3::{cross, dot, sub};

/// One piece's paint.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Assignment {
    /// Piece number (1-based).
    pub piece: usize,
    /// Colour name (file names, materials).
    pub color_name: String,
    /// sRGB.
    pub rgb: [u8; 3],
    /// Group name.
    pub group: String,
    /// Filament slot / extruder (1-based, by first use of the colour in piece order).
    pub slot: u32,
}

impl Assignment {
    /// `#rrggbb`.
    pub fn hex(&self) -> String {
        crate::palette::hex(self.rgb)
    }
}

/// Everything painting decides, with notes for the user.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Painting {
    /// One per piece, in piece order.
    pub assignments: Vec<Assignment>,
    /// The distinct colours in slot order (slot `i + 1` is `colors[i]`).
    #[serde(skip)]
    pub colors: Vec<Color>,
    /// Group names in order of first use.
    pub groups: Vec<String>,
    /// Remarks (e.g. how many colours neighbours-differ needed, and whether that is proven
    /// minimal).
    pub notes: Vec<String>,
    /// Things the user should act on (print them as warnings).
    pub warnings: Vec<PaintWarning>,
}

/// A warning from painting.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum PaintWarning {
    /// The job needs more filaments than the colour budget (`paint.max_colors`).
    OverBudget {
        /// Distinct colours (filaments) the job uses.
        needed: usize,
        /// The budget.
        budget: usize,
    },
    /// Neighbouring pieces share a colour because the budget has too few colours for
    /// neighbours-differ.
    NeighborsShare {
        /// Colours neighbours-differ needs.
        needed: usize,
        /// The budget.
        budget: usize,
    },
}

impl std::fmt::Display for PaintWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PaintWarning::OverBudget { needed, budget } => write!(
                f,
                "the job needs {needed} filaments, more than the colour budget of {budget} \
                 (raise the colour budget, or use fewer colours)"
            ),
            PaintWarning::NeighborsShare { needed, budget } => write!(
                f,
                "neighbouring pieces need {needed} colours to differ but the colour budget is \
                 {budget}: some neighbours share a colour"
            ),
        }
    }
}

/// Paints pieces (see the module docs for the rules). Same as [`paint_detailed`] without
/// the notes.
///
/// ```
/// use tessera_design::{paint, Palette, PaintSpec, PieceInfo, Rule};
/// let cube = tessera_mesh::demo::cube(10.0);
/// // three pieces in a row: 1 - 2 - 3
/// let pieces: Vec<PieceInfo> = (1..=3)
///     .map(|i| {
///         let n = [i - 1, i + 1].into_iter().filter(|&j| j >= 1 && j <= 3).collect();
///         PieceInfo::from_mesh(i, &cube, n)
///     })
///     .collect();
/// let spec = PaintSpec { rule: Rule::NeighborsDiffer, ..PaintSpec::default() };
/// let a = paint::paint(&pieces, &spec, &Palette::builtin("bauhaus").unwrap()).unwrap();
/// let names: Vec<&str> = a.iter().map(|a| a.color_name.as_str()).collect();
/// assert_eq!(names, ["red", "yellow", "red"]); // two colours suffice
/// assert_eq!(a[1].slot, 2);
/// ```
pub fn paint(
    pieces: &[PieceInfo],
    spec: &PaintSpec,
    palette: &Palette,
) -> Result<Vec<Assignment>, DesignError> {
    paint_detailed(pieces, spec, palette).map(|p| p.assignments)
}

/// Paints pieces and reports the colours, groups and notes.
pub fn paint_detailed(
    pieces: &[PieceInfo],
    spec: &PaintSpec,
    palette: &Palette,
) -> Result<Painting, DesignError> {
    let n = pieces.len();
    let index_of = |id: usize| pieces.iter().position(|p| p.id == id);
    let no_piece = |key: String, piece: usize| DesignError::NoSuchPiece {
        key,
        piece,
        count: n,
    };
    let mut notes = Vec::new();
    let mut warnings = Vec::new();

    // Fixed colours: group colours, then explicit pieces.
    let mut fixed: Vec<Option<Color>> = vec![None; n];
    let mut group_of: Vec<Option<String>> = vec![None; n];
    for (gi, g) in spec.group.iter().enumerate() {
        let key = format!("paint.group[{}]", gi + 1);
        let color = match &g.color {
            Some(c) => Some(palette.resolve(c, &format!("{key}.color"))?),
            None => None,
        };
        for &p in &g.pieces {
            let i = index_of(p).ok_or_else(|| no_piece(format!("{key}.pieces"), p))?;
            group_of[i] = Some(g.name.clone());
            if let Some(c) = &color {
                fixed[i] = Some(c.clone());
            }
        }
    }
    for (p, text) in spec.explicit_pieces()? {
        let key = format!("paint.pieces.{p}");
        let i = index_of(p).ok_or_else(|| no_piece(key.clone(), p))?;
        fixed[i] = Some(palette.resolve(text, &key)?);
    }

    let colors: Vec<Color> = match spec.rule {
        Rule::Explicit => {
            let missing: Vec<String> = (0..n)
                .filter(|&i| fixed[i].is_none())
                .map(|i| pieces[i].id.to_string())
                .collect();
            if !missing.is_empty() {
                return Err(DesignError::Uncoloured {
                    pieces: missing.join(", "),
                });
            }
            fixed.iter().flatten().cloned().collect()
        }
        Rule::Cycle => {
            if palette.is_empty() {
                return Err(DesignError::invalid(
                    "paint.palette",
                    "[]",
                    "at least one colour",
                ));
            }
            // The budget's colours: the first `budget` of the palette.
            let budget = spec.color_budget().map(|b| b.clamp(1, palette.len()));
            let pal = match budget {
                Some(b) if b < palette.len() => Palette {
                    name: palette.name.clone(),
                    colors: palette.colors[..b].to_vec(),
                },
                _ => palette.clone(),
            };
            let cycle = |fixed: &[Option<Color>]| -> Vec<Color> {
                (0..n)
                    .map(|i| {
                        fixed[i].clone().unwrap_or_else(|| {
                            pal.colors[(pieces[i].id.max(1) - 1) % pal.len()].clone()
                        })
                    })
                    .collect()
            };
            let free = fixed.iter().filter(|f| f.is_none()).count();
            let cyc = cycle(&fixed);
            // Neighbouring free pieces the cycle gives one colour.
            let clash = pieces.iter().enumerate().any(|(i, p)| {
                fixed[i].is_none()
                    && p.neighbors.iter().any(|&q| {
                        pieces
                            .iter()
                            .position(|x| x.id == q)
                            .is_some_and(|j| j != i && fixed[j].is_none() && cyc[j] == cyc[i])
                    })
            });
            match budget {
                // More pieces than colours and the cycle puts one colour on neighbours:
                // neighbours-differ within the budget.
                Some(b) if free > b && clash => {
                    let mut nd_notes = Vec::new();
                    match neighbors_differ(pieces, &fixed, &pal, &mut nd_notes) {
                        Ok(c) => {
                            notes.push(format!(
                                "{n} pieces, colour budget {b}: neighbouring pieces get \
                                 different colours (neighbours-differ)"
                            ));
                            notes.extend(nd_notes);
                            c
                        }
                        Err(DesignError::NotEnoughColors { needed, .. }) => {
                            warnings.push(PaintWarning::NeighborsShare { needed, budget: b });
                            cyc
                        }
                        Err(e) => return Err(e),
                    }
                }
                _ => cyc,
            }
        }
        Rule::Gradient => {
            let g = spec.gradient.as_ref().ok_or_else(|| {
                DesignError::invalid(
                    "paint.rule",
                    "\"gradient\"",
                    "rule = \"gradient\" needs paint.gradient = { axis = \"z\", from = \"...\", to = \"...\" }",
                )
            })?;
            let from = palette.resolve(&g.from, "paint.gradient.from")?;
            let to = palette.resolve(&g.to, "paint.gradient.to")?;
            let mut stops = vec![from];
            for (i, v) in g.via.iter().enumerate() {
                stops.push(palette.resolve(v, &format!("paint.gradient.via[{}]", i + 1))?);
            }
            stops.push(to);
            let grad = gradient_colors(pieces, g.axis.vector(), &stops, g.steps);
            (0..n)
                .map(|i| fixed[i].clone().unwrap_or_else(|| grad[i].clone()))
                .collect()
        }
        Rule::NeighborsDiffer => neighbors_differ(pieces, &fixed, palette, &mut notes)?,
    };

    // Groups.
    let assign_group = |i: usize, c: &Color| -> String {
        if let Some(g) = &group_of[i] {
            return g.clone();
        }
        match spec.groups {
            GroupMode::ByColor => c.name.clone(),
            GroupMode::Single => "all".to_string(),
            GroupMode::PerPiece => format!("piece-{:03}", pieces[i].id),
        }
    };

    // Slots by first use.
    let mut distinct: Vec<Color> = Vec::new();
    let mut groups: Vec<String> = Vec::new();
    let mut assignments = Vec::with_capacity(n);
    for (i, c) in colors.iter().enumerate() {
        let slot = match distinct.iter().position(|d| d == c) {
            Some(s) => s + 1,
            None => {
                distinct.push(c.clone());
                distinct.len()
            }
        };
        let group = assign_group(i, c);
        if !groups.contains(&group) {
            groups.push(group.clone());
        }
        assignments.push(Assignment {
            piece: pieces[i].id,
            color_name: c.name.clone(),
            rgb: c.rgb,
            group,
            slot: slot as u32,
        });
    }
    if let Some(b) = spec.color_budget() {
        if distinct.len() > b {
            warnings.push(PaintWarning::OverBudget {
                needed: distinct.len(),
                budget: b,
            });
        }
    }
    Ok(Painting {
        assignments,
        colors: distinct,
        groups,
        notes,
        warnings,
    })
}

/// The colour-budget warning for `assignments` as they will be written: the distinct
/// colours they use against the budget of `spec` (none when within it, or without a budget).
/// For callers that change assignments after [`paint_detailed`] (pins take the colour of the
/// piece they go into, so the colours they were painted with are never written).
///
/// ```
/// use tessera_design::paint::over_budget;
/// use tessera_design::{Assignment, PaintWarning};
/// let a = |name: &str, rgb: [u8; 3]| Assignment {
///     piece: 1,
///     color_name: name.into(),
///     rgb,
///     group: name.into(),
///     slot: 1,
/// };
/// let spec = tessera_design::PaintSpec { max_colors: Some(1), ..Default::default() };
/// assert_eq!(over_budget(&[a("red", [255, 0, 0]), a("red", [255, 0, 0])], &spec), None);
/// assert_eq!(
///     over_budget(&[a("red", [255, 0, 0]), a("blue", [0, 0, 255])], &spec),
///     Some(PaintWarning::OverBudget { needed: 2, budget: 1 })
/// );
/// ```
pub fn over_budget(assignments: &[Assignment], spec: &PaintSpec) -> Option<PaintWarning> {
    let budget = spec.color_budget()?;
    let mut distinct: Vec<(&str, [u8; 3])> = Vec::new();
    for a in assignments {
        let key = (a.color_name.as_str(), a.rgb);
        if !distinct.contains(&key) {
            distinct.push(key);
        }
    }
    (distinct.len() > budget).then_some(PaintWarning::OverBudget {
        needed: distinct.len(),
        budget,
    })
}

/// Gradient colours per piece (see the module docs).
fn gradient_colors(
    pieces: &[PieceInfo],
    axis: [f64; 3],
    stops: &[Color],
    steps: Option<u32>,
) -> Vec<Color> {
    let pos: Vec<f64> = pieces.iter().map(|p| dot(p.centroid, axis)).collect();
    let lo = pos.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = pos.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let span = hi - lo;
    let t: Vec<f64> = pos
        .iter()
        .map(|&x| {
            if span > 0.0 && span.is_finite() {
                ((x - lo) / span).clamp(0.0, 1.0)
            } else {
                0.0
            }
        })
        .collect();
    // Piecewise linear through the stops, evenly spaced over 0..1.
    let lerp = |s: f64| -> [u8; 3] {
        let segments = stops.len().saturating_sub(1).max(1);
        let x = s.clamp(0.0, 1.0) * segments as f64;
        let i = (x.floor() as usize).min(segments - 1);
        let f = x - i as f64;
        let a = &stops[i.min(stops.len() - 1)];
        let b = &stops[(i + 1).min(stops.len() - 1)];
        std::array::from_fn(|k| {
            let (a, b) = (a.rgb[k] as f64, b.rgb[k] as f64);
            (a + (b - a) * f).round().clamp(0.0, 255.0) as u8
        })
    };
    match steps {
        Some(s) if s >= 2 => {
            let m = (s - 1) as f64;
            t.iter()
                .map(|&x| {
                    let k = (x * m).round();
                    Color::new(format!("gradient-{}", k as u32 + 1), lerp(k / m))
                })
                .collect()
        }
        _ => {
            // one level per distinct position (within 1e-9 of the span)
            let mut levels: Vec<f64> = t.clone();
            levels.sort_by(|a, b| a.total_cmp(b));
            levels.dedup_by(|a, b| (*a - *b).abs() <= 1e-9);
            t.iter()
                .map(|&x| {
                    let k = levels.partition_point(|&l| l < x - 1e-9);
                    let k = k.min(levels.len().saturating_sub(1));
                    let level = levels.get(k).copied().unwrap_or(0.0);
                    Color::new(format!("gradient-{}", k + 1), lerp(level))
                })
                .collect()
        }
    }
}

fn neighbors_differ(
    pieces: &[PieceInfo],
    fixed: &[Option<Color>],
    palette: &Palette,
    notes: &mut Vec<String>,
) -> Result<Vec<Color>, DesignError> {
    let n = pieces.len();
    let index_of = |id: usize| pieces.iter().position(|p| p.id == id);
    // Free pieces get consecutive indices.
    let free: Vec<usize> = (0..n).filter(|&i| fixed[i].is_none()).collect();
    let mut local = vec![usize::MAX; n];
    for (k, &i) in free.iter().enumerate() {
        local[i] = k;
    }
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); free.len()];
    let mut forbidden: Vec<Vec<usize>> = vec![Vec::new(); free.len()];
    let mut clashes = Vec::new();
    for (i, p) in pieces.iter().enumerate() {
        for &q in &p.neighbors {
            let Some(j) = index_of(q) else { continue };
            if i == j {
                continue;
            }
            match (&fixed[i], &fixed[j]) {
                (None, None) if !adj[local[i]].contains(&local[j]) => {
                    adj[local[i]].push(local[j]);
                    adj[local[j]].push(local[i]);
                }
                (None, Some(c)) => {
                    if let Some(k) = palette.index_of_rgb(c.rgb) {
                        if !forbidden[local[i]].contains(&k) {
                            forbidden[local[i]].push(k);
                        }
                    }
                }
                (Some(a), Some(b)) if a == b && i < j => clashes.push((p.id, pieces[j].id)),
                _ => {}
            }
        }
    }
    for a in &mut adj {
        a.sort_unstable();
    }
    if !clashes.is_empty() {
        notes.push(format!(
            "explicit colours make neighbouring pieces share a colour: {}",
            clashes
                .iter()
                .map(|(a, b)| format!("{a}-{b}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let col = min_coloring(&adj, &forbidden);
    if col.count > palette.len() {
        return Err(DesignError::NotEnoughColors {
            needed: col.count,
            available: palette.len(),
            palette: palette.name.clone(),
        });
    }
    if !free.is_empty() {
        let mut explicit: Vec<&Color> = Vec::new();
        for c in fixed.iter().flatten() {
            if !explicit.contains(&c) {
                explicit.push(c);
            }
        }
        let plus = if explicit.is_empty() {
            String::new()
        } else {
            format!(", besides {} explicit colour(s)", explicit.len())
        };
        notes.push(if col.proven_minimal {
            format!(
                "neighbors-differ: {} palette colour(s) for {} piece(s), the minimum{plus}",
                col.count,
                free.len()
            )
        } else {
            format!(
                "neighbors-differ: {} palette colour(s) for {} piece(s), found by DSatur \
                 (minimality not proven){plus}",
                col.count,
                free.len()
            )
        });
    }
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        match &fixed[i] {
            Some(c) => out.push(c.clone()),
            None => out.push(palette.colors[col.colors[local[i]]].clone()),
        }
    }
    Ok(out)
}

/// A proper vertex colouring.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Coloring {
    /// Colour index per vertex.
    pub colors: Vec<usize>,
    /// Colours used: `1 + max(colors)` (0 for no vertex).
    pub count: usize,
    /// True when no colouring with fewer colours exists (exact search completed).
    pub proven_minimal: bool,
}

/// Colours a graph so adjacent vertices differ and vertex `v` avoids `forbidden[v]`, with the
/// fewest colours `0..count` (exact for ≤ [`EXACT_LIMIT`] vertices within a search budget,
/// DSatur greedy otherwise). `adj` must be symmetric. Without forbidden colours the colours
/// are numbered by first use in vertex order.
///
/// ```
/// use tessera_design::paint::min_coloring;
/// // a 5-cycle needs 3 colours
/// let adj: Vec<Vec<usize>> = (0..5).map(|i| vec![(i + 4) % 5, (i + 1) % 5]).collect();
/// let c = min_coloring(&adj, &vec![vec![]; 5]);
/// assert_eq!((c.count, c.proven_minimal), (3, true));
/// ```
pub fn min_coloring(adj: &[Vec<usize>], forbidden: &[Vec<usize>]) -> Coloring {
    let mut c = min_coloring_raw(adj, forbidden);
    if forbidden.iter().all(|f| f.is_empty()) {
        // Canonical labels: colours numbered by first use in vertex order, so the first
        // piece gets the palette's first colour.
        let mut map: Vec<usize> = Vec::new();
        for col in &mut c.colors {
            let k = match map.iter().position(|&m| m == *col) {
                Some(k) => k,
                None => {
                    map.push(*col);
                    map.len() - 1
                }
            };
            *col = k;
        }
    }
    c
}

fn min_coloring_raw(adj: &[Vec<usize>], forbidden: &[Vec<usize>]) -> Coloring {
    let n = adj.len();
    if n == 0 {
        return Coloring {
            colors: Vec::new(),
            count: 0,
            proven_minimal: true,
        };
    }
    let empty: Vec<usize> = Vec::new();
    let forb = |v: usize| forbidden.get(v).unwrap_or(&empty);
    let greedy = dsatur(adj, &forb);
    let ub = greedy.iter().map(|c| c + 1).max().unwrap_or(0);
    if n > EXACT_LIMIT {
        return Coloring {
            colors: greedy,
            count: ub,
            proven_minimal: false,
        };
    }
    let lb = clique_bound(adj).max(1);
    let symmetric = forbidden.iter().all(|f| f.is_empty());
    let mut proven = true;
    for k in lb..ub {
        let mut s = Search {
            adj,
            forbidden,
            k,
            colors: vec![usize::MAX; n],
            nodes: 0,
            symmetric,
        };
        match s.run(0) {
            Outcome::Found => {
                return Coloring {
                    colors: s.colors,
                    count: k,
                    proven_minimal: proven,
                };
            }
            Outcome::Impossible => {}
            Outcome::Budget => proven = false,
        }
    }
    Coloring {
        colors: greedy,
        count: ub,
        proven_minimal: proven,
    }
}

/// DSatur greedy: repeatedly colour the vertex with the most distinct colours around it (ties:
/// most neighbours, then lowest index) with the lowest colour allowed. O(n² + m·c).
fn dsatur<'a>(adj: &[Vec<usize>], forb: &dyn Fn(usize) -> &'a Vec<usize>) -> Vec<usize> {
    let n = adj.len();
    let mut colors = vec![usize::MAX; n];
    for _ in 0..n {
        let mut best: Option<(usize, usize, usize)> = None; // (sat, deg, v)
        for v in 0..n {
            if colors[v] != usize::MAX {
                continue;
            }
            let mut seen: Vec<usize> = adj[v]
                .iter()
                .map(|&u| colors[u])
                .filter(|&c| c != usize::MAX)
                .chain(forb(v).iter().copied())
                .collect();
            seen.sort_unstable();
            seen.dedup();
            let key = (seen.len(), adj[v].len(), v);
            let better = match best {
                None => true,
                Some((s, d, _)) => key.0 > s || (key.0 == s && key.1 > d),
            };
            if better {
                best = Some(key);
            }
        }
        let Some((_, _, v)) = best else { break };
        let mut c = 0;
        while adj[v].iter().any(|&u| colors[u] == c) || forb(v).contains(&c) {
            c += 1;
        }
        colors[v] = c;
    }
    colors
}

/// Size of a clique found greedily from every vertex (a lower bound on the colours needed).
fn clique_bound(adj: &[Vec<usize>]) -> usize {
    let mut best = 0;
    for v in 0..adj.len() {
        let mut cl = vec![v];
        let mut cand: Vec<usize> = adj[v].clone();
        cand.sort_by_key(|&u| std::cmp::Reverse(adj[u].len()));
        for u in cand {
            if cl.iter().all(|&w| adj[u].binary_search(&w).is_ok()) {
                cl.push(u);
            }
        }
        best = best.max(cl.len());
    }
    best
}

enum Outcome {
    Found,
    Impossible,
    Budget,
}

struct Search<'a> {
    adj: &'a [Vec<usize>],
    forbidden: &'a [Vec<usize>],
    k: usize,
    colors: Vec<usize>,
    nodes: usize,
    symmetric: bool,
}

impl Search<'_> {
    fn allowed(&self, v: usize, c: usize) -> bool {
        !self.adj[v].iter().any(|&u| self.colors[u] == c)
            && !self.forbidden.get(v).is_some_and(|f| f.contains(&c))
    }

    fn run(&mut self, used: usize) -> Outcome {
        self.nodes += 1;
        if self.nodes > BUDGET {
            return Outcome::Budget;
        }
        // DSatur choice among uncoloured vertices.
        let n = self.adj.len();
        let mut pick: Option<(usize, usize, usize)> = None; // (options left (fewest), -deg, v)
        for v in 0..n {
            if self.colors[v] != usize::MAX {
                continue;
            }
            let opts = (0..self.k).filter(|&c| self.allowed(v, c)).count();
            if opts == 0 {
                return Outcome::Impossible;
            }
            let better = match pick {
                None => true,
                Some((o, d, _)) => opts < o || (opts == o && self.adj[v].len() > d),
            };
            if better {
                pick = Some((opts, self.adj[v].len(), v));
            }
        }
        let Some((_, _, v)) = pick else {
            return Outcome::Found;
        };
        let top = if self.symmetric {
            (used + 1).min(self.k)
        } else {
            self.k
        };
        let mut budget_hit = false;
        for c in 0..top {
            if !self.allowed(v, c) {
                continue;
            }
            self.colors[v] = c;
            match self.run(used.max(c + 1)) {
                Outcome::Found => return Outcome::Found,
                Outcome::Impossible => {}
                Outcome::Budget => {
                    budget_hit = true;
                    break;
                }
            }
        }
        self.colors[v] = usize::MAX;
        if budget_hit {
            Outcome::Budget
        } else {
            Outcome::Impossible
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recipe::{Axis, GradientSpec, GroupSpec, PaletteSpec};
    use proptest::prelude::*;

    fn infos(n: usize, edges: &[(usize, usize)]) -> Vec<PieceInfo> {
        let cube = tessera_mesh::demo::cube(1.0);
        (1..=n)
            .map(|i| {
                let mut p = PieceInfo::from_mesh(i, &cube, Vec::new());
                p.centroid = [0.0, 0.0, i as f64];
                for &(a, b) in edges {
                    if a == i {
                        p.neighbors.push(b);
                    }
                    if b == i {
                        p.neighbors.push(a);
                    }
                }
                p
            })
            .collect()
    }

    #[test]
    fn default_palette_keeps_to_a_four_colour_budget() {
        // The bug: a 32-piece cut without --palette cycled the 10-colour palette and asked
        // for 10 filaments (an AMS holds 4, an MMU3 5), without a word.
        let mut e = Vec::new();
        for z in 0..8 {
            for w in 0..4 {
                let id = 1 + z * 4 + w;
                e.push((id, 1 + z * 4 + (w + 1) % 4)); // ring of 4 wedges
                if z + 1 < 8 {
                    e.push((id, id + 4)); // the band above
                }
            }
        }
        let p = infos(32, &e);
        let pal = Palette::builtin("filament-basic").unwrap();
        let spec = PaintSpec::default();
        assert_eq!(spec.color_budget(), Some(4));
        let r = paint_detailed(&p, &spec, &pal).unwrap();
        assert!(r.colors.len() <= 4, "{} colours", r.colors.len());
        assert!(r.warnings.is_empty(), "{:?}", r.warnings);
        for x in &p {
            for &q in &x.neighbors {
                assert_ne!(r.assignments[x.id - 1].rgb, r.assignments[q - 1].rgb);
            }
        }
        // A palette given explicitly is the user's choice: cycled as before, no budget.
        let spec = PaintSpec {
            palette: PaletteSpec::Named("bauhaus".into()),
            ..PaintSpec::default()
        };
        assert_eq!(spec.color_budget(), None);
        let bauhaus = Palette::builtin("bauhaus").unwrap();
        let r = paint_detailed(&p, &spec, &bauhaus).unwrap();
        assert_eq!(r.colors.len(), bauhaus.len());
        // A budget of 2 on a ring of 4 that also has explicit third colour: a typed warning.
        let mut spec = PaintSpec {
            max_colors: Some(2),
            ..PaintSpec::default()
        };
        spec.pieces.insert("1".into(), "#800080".into());
        let r = paint_detailed(&p[..4], &spec, &pal).unwrap();
        assert!(
            r.warnings
                .iter()
                .any(|w| matches!(w, PaintWarning::OverBudget { budget: 2, .. })),
            "{:?}",
            r.warnings
        );
        assert!(r.warnings[0].to_string().contains("colour budget of 2"));
    }

    fn proper(adj: &[Vec<usize>], c: &[usize]) -> bool {
        adj.iter()
            .enumerate()
            .all(|(v, ns)| ns.iter().all(|&u| c[u] != c[v]))
    }

    /// Brute-force chromatic number for tiny graphs.
    fn chromatic(adj: &[Vec<usize>]) -> usize {
        let n = adj.len();
        for k in 1..=n {
            let total = (k as u64).pow(n as u32);
            for code in 0..total {
                let mut c = vec![0; n];
                let mut x = code;
                for slot in c.iter_mut() {
                    *slot = (x % k as u64) as usize;
                    x /= k as u64;
                }
                if proper(adj, &c) {
                    return k;
                }
            }
        }
        n
    }

    #[test]
    fn centroid_of_cube() {
        let c = centroid(&tessera_mesh::demo::cube(10.0));
        let b = tessera_mesh::demo::cube(10.0).bbox().center();
        for k in 0..3 {
            assert!((c[k] - b[k]).abs() < 1e-9);
        }
    }

    #[test]
    fn cycle_and_slots() {
        let p = infos(7, &[]);
        let pal = Palette::builtin("bauhaus").unwrap();
        let spec = PaintSpec {
            palette: PaletteSpec::Named("bauhaus".into()),
            ..PaintSpec::default()
        };
        let a = paint(&p, &spec, &pal).unwrap();
        let names: Vec<&str> = a.iter().map(|x| x.color_name.as_str()).collect();
        assert_eq!(
            names,
            ["red", "yellow", "blue", "black", "white", "red", "yellow"]
        );
        let slots: Vec<u32> = a.iter().map(|x| x.slot).collect();
        assert_eq!(slots, [1, 2, 3, 4, 5, 1, 2]);
        assert_eq!(a[0].group, "red");
    }

    #[test]
    fn explicit_overrides_and_groups() {
        let p = infos(4, &[]);
        let pal = Palette::builtin("bauhaus").unwrap();
        let mut spec = PaintSpec::default();
        spec.pieces.insert("1".into(), "#00ff00".into());
        spec.group.push(GroupSpec {
            name: "top".into(),
            pieces: vec![3, 4],
            color: Some("blue".into()),
        });
        spec.pieces.insert("4".into(), "white".into());
        let a = paint(&p, &spec, &pal).unwrap();
        assert_eq!(a[0].color_name, "lime");
        assert_eq!(a[1].color_name, "yellow");
        assert_eq!(
            (a[2].color_name.as_str(), a[2].group.as_str()),
            ("blue", "top")
        );
        assert_eq!(
            (a[3].color_name.as_str(), a[3].group.as_str()),
            ("white", "top")
        );
        assert_eq!(a.iter().map(|x| x.slot).collect::<Vec<_>>(), [1, 2, 3, 4]);
        spec.rule = Rule::Explicit;
        let e = paint(&p, &spec, &pal).unwrap_err().to_string();
        assert!(e.contains("piece(s) 2 have no colour"), "{e}");
        spec.pieces.insert("9".into(), "red".into());
        let e = paint(&p, &spec, &pal).unwrap_err();
        assert!(
            matches!(
                e,
                DesignError::NoSuchPiece {
                    piece: 9,
                    count: 4,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn group_modes() {
        let p = infos(3, &[]);
        let pal = Palette::builtin("mono").unwrap();
        let spec = PaintSpec {
            groups: GroupMode::PerPiece,
            ..PaintSpec::default()
        };
        let a = paint_detailed(&p, &spec, &pal).unwrap();
        assert_eq!(a.groups, ["piece-001", "piece-002", "piece-003"]);
        let spec = PaintSpec {
            groups: GroupMode::Single,
            ..PaintSpec::default()
        };
        assert_eq!(paint_detailed(&p, &spec, &pal).unwrap().groups, ["all"]);
    }

    #[test]
    fn gradient_levels() {
        let p = infos(5, &[]);
        let pal = Palette::builtin("bauhaus").unwrap();
        let mut spec = PaintSpec {
            rule: Rule::Gradient,
            gradient: Some(GradientSpec {
                axis: Axis::Z,
                from: "#000000".into(),
                to: "#ffffff".into(),
                via: Vec::new(),
                steps: None,
            }),
            ..PaintSpec::default()
        };
        let a = paint(&p, &spec, &pal).unwrap();
        assert_eq!(a[0].rgb, [0, 0, 0]);
        assert_eq!(a[4].rgb, [255, 255, 255]);
        assert_eq!(a[2].rgb, [128, 128, 128]);
        assert_eq!(a[2].color_name, "gradient-3");
        spec.gradient.as_mut().unwrap().steps = Some(2);
        let a = paint(&p, &spec, &pal).unwrap();
        let names: Vec<&str> = a.iter().map(|x| x.color_name.as_str()).collect();
        assert_eq!(
            names,
            [
                "gradient-1",
                "gradient-1",
                "gradient-2",
                "gradient-2",
                "gradient-2"
            ]
        );
        spec.gradient.as_mut().unwrap().axis = Axis::NegZ;
        let a = paint(&p, &spec, &pal).unwrap();
        assert_eq!(a[0].rgb, [255, 255, 255]);
    }

    #[test]
    fn gradient_through_a_middle_stop() {
        // red → white → blue over five pieces: the middle piece is white, the ends the ends,
        // the quarter points halfway along each segment.
        let p = infos(5, &[]);
        let pal = Palette::builtin("bauhaus").unwrap();
        let spec = PaintSpec {
            rule: Rule::Gradient,
            gradient: Some(GradientSpec {
                axis: Axis::Z,
                from: "#ff0000".into(),
                to: "#0000ff".into(),
                via: vec!["#ffffff".into()],
                steps: None,
            }),
            ..PaintSpec::default()
        };
        let a = paint(&p, &spec, &pal).unwrap();
        let rgb: Vec<[u8; 3]> = a.iter().map(|x| x.rgb).collect();
        assert_eq!(
            rgb,
            [
                [255, 0, 0],
                [255, 128, 128],
                [255, 255, 255],
                [128, 128, 255],
                [0, 0, 255]
            ]
        );
    }

    #[test]
    fn neighbors_differ_uses_fewest() {
        // a wheel: hub 1 and a rim of 5 (odd cycle) needs 4 colours
        let mut e = vec![];
        for i in 0..5 {
            e.push((1, 2 + i));
            e.push((2 + i, 2 + (i + 1) % 5));
        }
        let p = infos(6, &e);
        let spec = PaintSpec {
            rule: Rule::NeighborsDiffer,
            ..PaintSpec::default()
        };
        let pal = Palette::builtin("filament-basic").unwrap();
        let r = paint_detailed(&p, &spec, &pal).unwrap();
        assert_eq!(r.colors.len(), 4, "{:?}", r.notes);
        for x in &p {
            for &q in &x.neighbors {
                assert_ne!(r.assignments[x.id - 1].rgb, r.assignments[q - 1].rgb);
            }
        }
        let small = Palette::builtin("bauhaus").unwrap();
        let ok = paint(&p, &spec, &small).unwrap();
        assert!(ok
            .iter()
            .all(|a| ["red", "yellow", "blue", "black"].contains(&a.color_name.as_str())));
        let three = Palette::new("three", small.colors[..3].to_vec(), "p").unwrap();
        let e = paint(&p, &spec, &three).unwrap_err();
        assert_eq!(
            e,
            DesignError::NotEnoughColors {
                needed: 4,
                available: 3,
                palette: "three".into()
            }
        );
        assert!(e.to_string().contains("needs 4 colours"));
    }

    #[test]
    fn neighbors_differ_respects_fixed() {
        // path 1-2-3, piece 2 fixed to the palette's first colour
        let p = infos(3, &[(1, 2), (2, 3)]);
        let mut spec = PaintSpec {
            rule: Rule::NeighborsDiffer,
            ..PaintSpec::default()
        };
        spec.pieces.insert("2".into(), "red".into());
        let pal = Palette::builtin("bauhaus").unwrap();
        let a = paint(&p, &spec, &pal).unwrap();
        assert_eq!(a[1].color_name, "red");
        assert_eq!(a[0].color_name, "yellow");
        assert_eq!(a[2].color_name, "yellow");
    }

    #[test]
    fn large_graph_uses_dsatur() {
        // a 100-piece path: two colours, not proven (over the exact limit)
        let e: Vec<(usize, usize)> = (1..100).map(|i| (i, i + 1)).collect();
        let p = infos(100, &e);
        let spec = PaintSpec {
            rule: Rule::NeighborsDiffer,
            ..PaintSpec::default()
        };
        let r = paint_detailed(&p, &spec, &Palette::builtin("bauhaus").unwrap()).unwrap();
        assert_eq!(r.colors.len(), 2);
        assert!(
            r.notes.iter().any(|n| n.contains("not proven")),
            "{:?}",
            r.notes
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn exact_coloring_is_minimal(n in 1usize..8, bits in proptest::collection::vec(any::<bool>(), 28)) {
            let mut adj = vec![Vec::new(); n];
            let mut k = 0;
            for i in 0..n {
                for j in i + 1..n {
                    if bits[k] {
                        adj[i].push(j);
                        adj[j].push(i);
                    }
                    k += 1;
                }
            }
            for a in &mut adj { a.sort_unstable(); }
            let c = min_coloring(&adj, &vec![Vec::new(); n]);
            prop_assert!(proper(&adj, &c.colors));
            prop_assert!(c.proven_minimal);
            prop_assert_eq!(c.count, chromatic(&adj));
            prop_assert_eq!(c.count, c.colors.iter().max().map_or(0, |m| m + 1));
        }
    }
}
