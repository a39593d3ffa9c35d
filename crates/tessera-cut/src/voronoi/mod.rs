//! Voronoi segmentation: a cutting set whose pieces are the solid ∩ one 3D Voronoi cell.
//!
//! - [`VoronoiSpec`]: the set as the user spells it (`--voronoi count=40,seed=7`, see
//!   [`VoronoiSpec::parse`]).
//! - [`seeds`]: where the seeds go (uniformly inside the solid, near its surface, denser
//!   around a point or axis, from a file) and Lloyd relaxation on the solid's cells.
//! - [`diagram`]: the Voronoi diagram of the seeds in a box (faces, edges, vertices with
//!   canonical names and positions).
//! - [`clip`]: the one-pass cut of a mesh by the whole diagram (labels by nearest seed,
//!   mixed triangles split at the bisectors, caps on the Voronoi faces by our CDT).
//! - [`hollow`]: the Voronoi hollow-out (`--hollow voronoi:count=60,rib=2`): a window
//!   through the wall in every cell, ribs along the Voronoi faces, one closed lattice.
//!
//! Design: not one boolean per cell. Every vertex learns its nearest seed; only triangles
//! whose corners disagree are split, and each cap (the face polygon inside the solid) is
//! triangulated once and emitted into both of its cells. Cost grows with mesh size plus
//! cells (O(n + s·k² + n_cells·k log k), s mixed triangles, k neighbours), not their product.
//!
//! Grout (`gap=G`): each cell's piece is then re-cut by the planes parallel to its Voronoi
//! faces, `G/2` toward its seed, with the plane engine ([`crate::engine`]) on the piece alone,
//! keeping the seed's side; the removed volume is reported as [`CutWarning::Grout`]. The
//! grout itself (the lattice) is what [`hollow`] keeps.
//!
//! Degeneracies (a vertex equidistant from two seeds, a Voronoi edge through a mesh edge, a
//! Voronoi vertex on the surface, seeds in special position) are detected; the seeds are then
//! moved by a few steps of their snapping grid (2⁻²⁴ of the scene's size, far below a
//! printer's resolution) and the cut is retried, with a warning. Seeds given explicitly are
//! moved the same way only when they must be.
//!
//! ```
//! use tessera_cut::{cut, CutOptions, CutSet};
//! let cube = tessera_mesh::demo::cube(20.0);
//! let set = CutSet::parse("voronoi", "count=6,seed=1").unwrap();
//! let r = cut(&cube, &[set], &CutOptions::default()).unwrap();
//! assert_eq!(r.pieces.len(), 6);
//! let v: f64 = r.pieces.iter().map(|p| p.mesh.volume()).sum();
//! assert!((v - 8000.0).abs() < 1e-6);
//! assert!(r.pieces.iter().all(|p| tessera_mesh::topology::check_closed(&p.mesh).is_ok()));
//! ```

pub mod clip;
pub mod diagram;
pub mod hollow;
pub mod seeds;

use crate::engine::Work;
use crate::{CapInfo, CutError, CutWarning};
pub use diagram::{Degenerate, Diagram};
use serde::{Deserialize, Serialize};
use tessera_mesh::Mesh;

/// Largest seed count of one set.
pub const MAX_SEEDS: u32 = 20_000;

/// Where generated seeds go.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// Uniformly inside the solid (by volume).
    Inside,
    /// On the surface (by area): cells that reach the surface, for a mosaic look.
    Surface,
}

/// Where the seeds crowd: weight `exp(−distance / falloff)` around a point or an axis line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Density {
    /// A point, or a point on the axis (`None`: the bounding-box centre).
    pub center: Option<[f64; 3]>,
    /// The axis direction, for a line (`None`: a point).
    pub axis: Option<[f64; 3]>,
    /// Falloff distance (mm, > 0).
    pub falloff: f64,
}

/// A Voronoi cutting set as specified.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VoronoiSpec {
    /// Number of seeds to generate (ignored with explicit seeds).
    pub count: u32,
    /// Random seed of the generator.
    pub seed: u64,
    /// Where generated seeds go.
    pub place: Placement,
    /// Lloyd relaxation steps (seeds moved to their cells' centroids in the solid).
    pub lloyd: u32,
    /// Optional crowding of the seeds.
    pub density: Option<Density>,
    /// Explicit seeds (read from `seeds=FILE` when parsed).
    pub seeds: Option<Vec<[f64; 3]>>,
    /// Grout width between cells (mm); 0 for none.
    pub gap: f64,
}

impl VoronoiSpec {
    /// Parses `count=N,seed=S,place=inside|surface,lloyd=K,density=X,Y,Z:F|AXIS:F,seeds=FILE`
    /// (every key optional: count 40, seed 1). `seeds=FILE` reads one point `x y z` (or
    /// `x,y,z`) per line, `#` starting a comment, relative to the working directory.
    ///
    /// ```
    /// use tessera_cut::voronoi::{Placement, VoronoiSpec};
    /// let s = VoronoiSpec::parse("count=60,seed=3,place=surface,density=0,0,10:15").unwrap();
    /// assert_eq!((s.count, s.seed, s.place), (60, 3, Placement::Surface));
    /// assert_eq!(s.density.unwrap().center, Some([0.0, 0.0, 10.0]));
    /// assert!(VoronoiSpec::parse("count=1").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<VoronoiSpec, String> {
        let mut s = VoronoiSpec {
            count: 40,
            seed: 1,
            place: Placement::Inside,
            lloyd: 0,
            density: None,
            seeds: None,
            gap: 0.0,
        };
        // values may contain commas (density=X,Y,Z:F): a piece without '=' continues the last
        let mut items: Vec<String> = Vec::new();
        for part in text.split(',') {
            match items.last_mut() {
                Some(last) if !part.contains('=') => {
                    last.push(',');
                    last.push_str(part);
                }
                _ => items.push(part.to_string()),
            }
        }
        let form = "count=N,seed=S,place=inside|surface,lloyd=K,density=X,Y,Z:FALLOFF or \
                    AXIS:FALLOFF,seeds=FILE,gap=MM";
        for item in items.iter().filter(|i| !i.trim().is_empty()) {
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| format!("'{item}' is not KEY=VALUE; expected {form}"))?;
            let v = v.trim();
            let whole = |what: &str| -> Result<u64, String> {
                v.parse::<u64>()
                    .map_err(|_| format!("'{v}' is not a whole number ({what})"))
            };
            match k.trim() {
                "count" => {
                    let n = whole("the number of cells")?;
                    if !(2..=MAX_SEEDS as u64).contains(&n) {
                        return Err(format!("count must be between 2 and {MAX_SEEDS}, got {n}"));
                    }
                    s.count = n as u32;
                }
                "seed" => s.seed = whole("the random seed")?,
                "lloyd" => {
                    let n = whole("the number of relaxation steps")?;
                    if n > 50 {
                        return Err(format!("lloyd must be at most 50 steps, got {n}"));
                    }
                    s.lloyd = n as u32;
                }
                "place" => {
                    s.place = match v {
                        "inside" | "volume" => Placement::Inside,
                        "surface" => Placement::Surface,
                        other => {
                            return Err(format!(
                                "place '{other}' is unknown; use place=inside or place=surface"
                            ))
                        }
                    }
                }
                "gap" => {
                    let g: f64 = v
                        .parse()
                        .ok()
                        .filter(|g: &f64| g.is_finite() && *g >= 0.0)
                        .ok_or_else(|| format!("gap '{v}' is not a width in mm (≥ 0)"))?;
                    s.gap = g;
                }
                "density" => s.density = Some(parse_density(v)?),
                "seeds" => {
                    let text = std::fs::read_to_string(v)
                        .map_err(|e| format!("cannot read the seeds file '{v}': {e}"))?;
                    s.seeds =
                        Some(parse_points(&text).map_err(|m| format!("seeds file '{v}': {m}"))?);
                }
                other => return Err(format!("unknown key '{other}'; expected {form}")),
            }
        }
        if let Some(p) = &s.seeds {
            if p.len() < 2 {
                return Err("the seeds file must list at least two points".into());
            }
            if p.len() > MAX_SEEDS as usize {
                return Err(format!(
                    "at most {MAX_SEEDS} seeds, the file has {}",
                    p.len()
                ));
            }
        }
        Ok(s)
    }

    /// The recipe / command-line spelling of this set (explicit seeds are written inline as
    /// `seeds=` is a file name; use [`VoronoiSpec::parse`] on a file instead).
    pub fn describe(&self) -> String {
        let mut t = format!("count={},seed={}", self.count, self.seed);
        if self.place == Placement::Surface {
            t.push_str(",place=surface");
        }
        if self.lloyd > 0 {
            t.push_str(&format!(",lloyd={}", self.lloyd));
        }
        t
    }
}

fn parse_density(v: &str) -> Result<Density, String> {
    let (a, f) = v
        .rsplit_once(':')
        .ok_or_else(|| format!("density '{v}' must be X,Y,Z:FALLOFF or AXIS:FALLOFF"))?;
    let falloff: f64 = f
        .trim()
        .parse()
        .ok()
        .filter(|x: &f64| x.is_finite() && *x > 0.0)
        .ok_or_else(|| format!("density falloff '{f}' must be a positive distance in mm"))?;
    let axis = match a.trim() {
        "x" | "X" => Some([1.0, 0.0, 0.0]),
        "y" | "Y" => Some([0.0, 1.0, 0.0]),
        "z" | "Z" => Some([0.0, 0.0, 1.0]),
        _ => None,
    };
    if axis.is_some() {
        return Ok(Density {
            center: None,
            axis,
            falloff,
        });
    }
    let p = parse_point(a)
        .ok_or_else(|| format!("density '{a}' is not a point X,Y,Z or an axis x, y or z"))?;
    Ok(Density {
        center: Some(p),
        axis: None,
        falloff,
    })
}

fn parse_point(s: &str) -> Option<[f64; 3]> {
    let v: Vec<f64> = s
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|x| !x.is_empty())
        .map(|x| x.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()?;
    (v.len() == 3).then(|| [v[0], v[1], v[2]])
}

/// Reads points, one `x y z` or `x,y,z` per line (`#` comments, blank lines skipped).
pub fn parse_points(text: &str) -> Result<Vec<[f64; 3]>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.split('#').next().unwrap_or("").trim();
        if l.is_empty() {
            continue;
        }
        out.push(
            parse_point(l).ok_or_else(|| format!("line {}: '{l}' is not three numbers", i + 1))?,
        );
    }
    Ok(out)
}

/// Resolves a spec against a mesh: the seeds (generated, relaxed) and their diagram.
pub fn resolve(spec: &VoronoiSpec, mesh: &Mesh, set: usize) -> Result<Diagram, CutError> {
    let bad = |message: String| CutError::BadSet { set, message };
    let mut prof = crate::engine::Prof::new();
    let (lo, hi) = seeds::scene_box(mesh, spec.seeds.as_deref());
    let step = diagram::snap_step(
        lo.iter()
            .chain(hi.iter())
            .fold(0.0, |m, c| f64::max(m, c.abs())),
    );
    let raw = match &spec.seeds {
        Some(p) => p.clone(),
        None => seeds::generate(mesh, spec).map_err(bad)?,
    };
    let mut pts = seeds::snap_distinct(&raw, step);
    if pts.len() < 2 {
        return Err(bad("fewer than two distinct seeds".into()));
    }
    prof.lap("voronoi seeds");
    let mut d = build_retrying(pts.clone(), lo, hi, step).map_err(|e| voronoi_err(set, e))?;
    prof.lap("voronoi diagram");
    for _ in 0..spec.lloyd {
        let cut = cut_retrying(mesh, None, &[], &d, set as u16)
            .map_err(|e| voronoi_err(set, e))?
            .0;
        let cents = seeds::centroids(&cut.works, d.len());
        for (k, c) in cents.into_iter().enumerate() {
            if let Some(c) = c {
                pts[k] = diagram::snap(c, step);
            }
        }
        pts = seeds::snap_distinct(&pts, step);
        d = build_retrying(pts.clone(), lo, hi, step).map_err(|e| voronoi_err(set, e))?;
    }
    d.gap = spec.gap;
    if d.faces.len() >= crate::origin::MAX_SURFACES_PER_SET {
        return Err(bad(format!("{} Voronoi faces in one set", d.faces.len())));
    }
    Ok(d)
}

fn voronoi_err(set: usize, e: Degenerate) -> CutError {
    CutError::Voronoi { set, message: e.0 }
}

/// The seeds moved by up to `attempt` grid steps per coordinate (deterministic).
fn jitter(seeds: &[[f64; 3]], step: f64, attempt: u32) -> Vec<[f64; 3]> {
    let mut rng = seeds::Rng::new(0x9e37_79b9 ^ attempt as u64);
    let a = attempt as f64;
    seeds
        .iter()
        .map(|s| {
            s.map(|c| {
                let k = (rng.next_f64() * (2.0 * a + 1.0)).floor() - a;
                c + k * step
            })
        })
        .collect()
}

const ATTEMPTS: u32 = 6;

fn build_retrying(
    seeds: Vec<[f64; 3]>,
    lo: [f64; 3],
    hi: [f64; 3],
    step: f64,
) -> Result<Diagram, Degenerate> {
    let mut last = None;
    for attempt in 0..ATTEMPTS {
        let s = if attempt == 0 {
            seeds.clone()
        } else {
            jitter(&seeds, step, attempt)
        };
        match Diagram::build(s, lo, hi, step) {
            Ok(d) => return Ok(d),
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or_else(|| Degenerate("no attempt".into())))
}

/// Cuts by `diag`, retrying with slightly moved seeds on a degeneracy; returns the cut and
/// the number of retries.
pub(crate) fn cut_retrying(
    mesh: &Mesh,
    origins: Option<&[crate::OriginCode]>,
    cells: &[u32],
    diag: &Diagram,
    set: u16,
) -> Result<(clip::VoronoiCut, u32), Degenerate> {
    let mut last = None;
    for attempt in 0..ATTEMPTS {
        let moved;
        let d = if attempt == 0 {
            diag
        } else {
            match Diagram::build(
                jitter(&diag.seeds, diag.step, attempt),
                diag.lo,
                diag.hi,
                diag.step,
            ) {
                Ok(x) => {
                    moved = x;
                    &moved
                }
                Err(e) => {
                    last = Some(e);
                    continue;
                }
            }
        };
        match clip::cut_by_diagram(mesh, origins, cells, d, set) {
            Ok(c) => return Ok((c, attempt)),
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or_else(|| Degenerate("no attempt".into())))
}

/// What one step gives: new cells, caps, warnings.
type StepOut = (Vec<Work>, Vec<CapInfo>, Vec<CutWarning>);
/// One cell after the grout is removed, with its grout caps.
type Grouted = Result<(Option<Work>, Vec<CapInfo>), CutError>;

/// One Voronoi step of [`crate::cut`] on one cell.
pub(crate) fn cut_step(
    mesh: &Mesh,
    origins: Option<&[crate::OriginCode]>,
    cells: &[u32],
    diag: &Diagram,
    set: usize,
    allow_open: bool,
    watch: &crate::observe::Watch<'_>,
) -> Result<StepOut, CutError> {
    watch.check()?;
    let (c, retries) =
        cut_retrying(mesh, origins, cells, diag, set as u16).map_err(|e| voronoi_err(set, e))?;
    let mut warn = if retries > 0 {
        vec![CutWarning::SeedsMoved {
            set,
            by: retries as f64 * diag.step,
        }]
    } else {
        Vec::new()
    };
    if diag.gap > 0.0 {
        let before: f64 = c.works.iter().map(|w| w.mesh.volume()).sum();
        let (works, caps) = grout(c.works, diag, set, allow_open, watch)?;
        let after: f64 = works.iter().map(|w| w.mesh.volume()).sum();
        warn.push(CutWarning::Grout {
            set,
            volume: before - after,
        });
        return Ok((works, caps, warn));
    }
    Ok((c.works, c.caps, warn))
}

/// Removes the grout: each cell's piece is cut by the planes parallel to its Voronoi faces,
/// `gap / 2` inside, keeping the side toward its seed (the plane engine, one plane at a
/// time, on the piece alone: O(faces × piece) per cell, O(n · faces per cell) in all). The
/// Voronoi caps lie in the grout and go with it; each grout plane's cap closes one piece.
fn grout(
    works: Vec<Work>,
    diag: &Diagram,
    set: usize,
    allow_open: bool,
    watch: &crate::observe::Watch<'_>,
) -> Result<(Vec<Work>, Vec<CapInfo>), CutError> {
    use rayon::prelude::*;
    let mut faces_of: Vec<Vec<(usize, u32)>> = vec![Vec::new(); diag.len()];
    for (fi, ((i, j), _)) in diag.faces.iter().enumerate() {
        faces_of[*i as usize].push((fi, *j));
        faces_of[*j as usize].push((fi, *i));
    }
    let out: Vec<Grouted> = works
        .into_par_iter()
        .map(|w| {
            let k = *w.cells.last().unwrap_or(&0) as usize;
            let cells = w.cells.clone();
            let prefix = &cells[..cells.len().saturating_sub(1)];
            let mut cur = Some(w);
            let mut caps = Vec::new();
            for &(fi, m) in &faces_of[k] {
                let Some(piece) = cur.take() else { break };
                let (n, d) = diagram::bisector(diag.seeds[k], diag.seeds[m as usize]);
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                let plane = crate::Plane {
                    normal: n.map(|x| x / len),
                    offset: d / len - diag.gap / 2.0,
                };
                let fam = crate::PlaneFamily::single(plane);
                let ids = [fi as u32];
                let names = crate::engine::CapNames {
                    set: set as u16,
                    plane_ids: &ids,
                    chord: crate::DEFAULT_CHORD_TOLERANCE,
                    max_triangles: crate::DEFAULT_MAX_CURVED_TRIANGLES,
                    watch,
                };
                let r = crate::engine::cut_family(
                    &piece.mesh,
                    Some(&piece.origins),
                    prefix,
                    &fam,
                    &names,
                    allow_open,
                )?;
                caps.extend(r.caps);
                cur = r.slabs.into_iter().next().flatten().map(|mut w| {
                    w.cells = cells.clone();
                    w
                });
            }
            Ok((cur, caps))
        })
        .collect();
    let mut works = Vec::new();
    let mut caps = Vec::new();
    for r in out {
        let (w, c) = r?;
        works.extend(w);
        caps.extend(c);
    }
    Ok((works, caps))
}

/// The Lloyd energy of `diag` on the solid: Σ over cells of ∫ |x − seed|² over the cell's
/// part of the solid (mm⁵). Lloyd steps never increase it.
pub fn energy(mesh: &Mesh, diag: &Diagram) -> Result<f64, CutError> {
    let (c, _) = cut_retrying(mesh, None, &[], diag, 0).map_err(|e| voronoi_err(0, e))?;
    Ok(c.works
        .iter()
        .map(|w| {
            let k = *w.cells.last().unwrap_or(&0) as usize;
            seeds::second_moment_about(&w.mesh, diag.seeds[k])
        })
        .sum())
}
