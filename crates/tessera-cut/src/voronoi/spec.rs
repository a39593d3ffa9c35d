//! A Voronoi set as the user spells it: [`VoronoiSpec`] and its parser (`count=40,seed=7`,
//! `place=`, `lloyd=`, `density=`, `seeds=FILE`, `gap=`), and the seed-file reader.
//! Pure parsing, no geometry; errors are messages in the option's own terms.

use serde::{Deserialize, Serialize};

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
