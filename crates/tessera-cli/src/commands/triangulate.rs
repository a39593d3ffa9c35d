//! `tessera delaunay` and `tessera voronoi`: a thin layer over `tessera_triangulate`.

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use tessera_triangulate::points_io::{delaunay_json, parse_points, random_points, voronoi_json};
use tessera_triangulate::svg::{delaunay_svg, steps_svgs, voronoi_svg};
use tessera_triangulate::voronoi::{from_delaunay, Clip};
use tessera_triangulate::{delaunay_with, lloyd, DelaunayOptions};

/// Where the points come from (shared by both commands).
#[derive(clap::Args, Debug, Clone)]
pub struct PointsSource {
    /// Text file of `x y` rows (comma or whitespace separated, `#` comments).
    #[arg(value_name = "POINTS", required_unless_present_any = ["random", "cap"])]
    pub points: Option<PathBuf>,
    /// Use N uniform random points instead of a file.
    #[arg(long, value_name = "N", conflicts_with = "points")]
    pub random: Option<usize>,
    /// Seed of the random points.
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// Box of the random points: `W` or `W,H`.
    #[arg(long = "box", value_name = "W[,H]", default_value = "100")]
    pub box_size: String,
    /// Points closer than D to an accepted point are merged into it.
    #[arg(
        long,
        value_name = "D",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub tolerance: f64,
    /// Write one SVG per construction stage into DIR.
    #[arg(long, value_name = "DIR")]
    pub steps: Option<PathBuf>,
    /// The sites are the boundary vertices of a cap: MESH (a file or demo:NAME) cut by
    /// --cap-plane; --steps then adds the cap's constrained triangulation and its Voronoi
    /// cells restricted to the cap (07-, 08-).
    #[arg(long, value_name = "MESH", conflicts_with_all = ["points", "random"])]
    pub cap: Option<String>,
    /// The plane of --cap, spelled as for `tessera cut --plane` (`z=60`,
    /// `0,0,10:0,0.3,1`) [default: z through the middle of the mesh].
    #[arg(
        long,
        value_name = "PLANE",
        requires = "cap",
        allow_hyphen_values = true
    )]
    pub cap_plane: Option<String>,
}

/// A cap as 2D points (in the plane's frame) and loops over them.
struct CapPoints {
    points: Vec<[f64; 2]>,
    loops: Vec<Vec<u32>>,
    what: String,
}

/// The largest cap of `mesh` cut by `plane` (see [`PointsSource::cap`]).
fn cap_points(mesh: &str, plane: Option<&str>) -> Result<CapPoints> {
    use tessera_mesh::vec3::dot;
    let (inp, _) =
        tessera_pipeline::input::load_repaired(mesh, &tessera_repair::RepairOptions::default())
            .with_context(|| format!("--cap {mesh}"))?;
    let m = inp.mesh;
    let text = match plane {
        Some(p) => p.to_string(),
        None => {
            let b = m.bbox();
            format!("z={}", (b.min[2] + b.max[2]) / 2.0)
        }
    };
    let set = tessera_cut::CutSet::parse("plane", &text)
        .map_err(|e| crate::usage::usage!("--cap-plane {text}: {e}"))?;
    let r = tessera_cut::cut(&m, &[set], &tessera_cut::CutOptions::default())
        .with_context(|| format!("cannot cut {mesh} by --cap-plane {text}"))?;
    let cap = r
        .caps
        .iter()
        .max_by(|a, b| a.area.total_cmp(&b.area))
        .with_context(|| format!("the plane {text} makes no cap of {mesh}"))?;
    let (u, v) = tessera_mesh::vec3::plane_frame(cap.normal);
    let mut points = Vec::new();
    let mut loops = Vec::new();
    for lp in &cap.loops {
        let l: Vec<u32> = lp
            .iter()
            .map(|p| {
                points.push([dot(*p, u), dot(*p, v)]);
                (points.len() - 1) as u32
            })
            .collect();
        loops.push(l);
    }
    crate::usage::ensure_usage!(
        points.len() <= tessera_triangulate::points_io::MAX_RANDOM_POINTS,
        "--cap {mesh}: the cap has {} boundary vertices, more than the figures' limit of {}",
        points.len(),
        tessera_triangulate::points_io::MAX_RANDOM_POINTS
    );
    Ok(CapPoints {
        what: format!(
            "the cap of {mesh} on {text}: {} loops, {} boundary vertices",
            loops.len(),
            points.len()
        ),
        points,
        loops,
    })
}

/// `tessera delaunay POINTS -o OUT`
#[derive(clap::Args, Debug, Clone)]
pub struct DelaunayArgs {
    #[command(flatten)]
    pub source: PointsSource,
    /// Output file: `.json` (points, triangles, adjacency) or `.svg`.
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub output: PathBuf,
}

/// `tessera voronoi POINTS -o OUT`
#[derive(clap::Args, Debug, Clone)]
pub struct VoronoiArgs {
    #[command(flatten)]
    pub source: PointsSource,
    /// Output file: `.json` (vertices, edges, cells) or `.svg`.
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub output: PathBuf,
    /// Clip box `x0,y0,x1,y1` (default: the points' bounding box with a 10% margin).
    #[arg(long, value_name = "x0,y0,x1,y1", allow_hyphen_values = true)]
    pub clip: Option<String>,
    /// Lloyd relaxation iterations before the final diagram.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub lloyd: usize,
}

fn numbers(s: &str, what: &str) -> Result<Vec<f64>> {
    s.split(',')
        .map(|f| {
            f.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .with_context(|| format!("{what}: `{f}` is not a finite number"))
        })
        .collect()
}

fn load(src: &PointsSource) -> Result<Vec<[f64; 2]>> {
    if let Some(m) = &src.cap {
        return Ok(cap_points(m, src.cap_plane.as_deref())?.points);
    }
    if let Some(n) = src.random {
        let b = numbers(&src.box_size, "--box")?;
        let (w, h) = match b.as_slice() {
            [w] => (*w, *w),
            [w, h] => (*w, *h),
            _ => return Err(crate::usage::usage!("--box expects W or W,H")),
        };
        if !(w > 0.0 && h > 0.0) {
            return Err(crate::usage::usage!("--box sizes must be positive"));
        }
        let limit = tessera_triangulate::points_io::MAX_RANDOM_POINTS;
        if n > limit {
            return Err(crate::usage::usage!(
                "--random {n}: more than the limit of {limit} points (the triangulation would \
                 exhaust memory); use fewer points"
            ));
        }
        return Ok(random_points(n, src.seed, w, h));
    }
    let Some(path) = &src.points else {
        return Err(crate::usage::usage!("give a POINTS file or --random N"));
    };
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read points file {}", path.display()))?;
    parse_points(&text).with_context(|| format!("in points file {}", path.display()))
}

fn options(src: &PointsSource) -> DelaunayOptions {
    DelaunayOptions {
        tolerance: src.tolerance,
        ..Default::default()
    }
}

/// Writes `data` atomically: a temporary file in the same directory, then a rename.
fn atomic_write(path: &Path, data: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .with_context(|| format!("{} is not a file path", path.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    std::fs::write(&tmp, data).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot move {} to {}", tmp.display(), path.display())
    })
}

fn write_steps(
    dir: &Path,
    pts: &[[f64; 2]],
    opts: &DelaunayOptions,
    clip: Option<&Clip>,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    for (name, svg) in steps_svgs(pts, opts, clip)? {
        atomic_write(&dir.join(name), svg.as_bytes())?;
    }
    Ok(())
}

enum Format {
    Json,
    Svg,
}

fn format_of(path: &Path) -> Result<Format> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
    {
        Some(e) if e == "json" => Ok(Format::Json),
        Some(e) if e == "svg" => Ok(Format::Svg),
        _ => Err(crate::usage::usage!(
            "{}: output must end in .json or .svg",
            path.display()
        )),
    }
}

/// Runs `tessera delaunay`.
pub fn run_delaunay(args: &DelaunayArgs, quiet: bool) -> Result<()> {
    let fmt = format_of(&args.output)?;
    let pts = load(&args.source)?;
    let opts = options(&args.source);
    let t = delaunay_with(&pts, &opts).context("Delaunay triangulation failed")?;
    let data = match fmt {
        Format::Json => delaunay_json(&t),
        Format::Svg => delaunay_svg(&t, "Delaunay triangulation"),
    };
    atomic_write(&args.output, data.as_bytes())?;
    if let Some(dir) = &args.source.steps {
        write_steps(dir, &pts, &opts, None)?;
    }
    if !quiet {
        let merged = t
            .merged
            .iter()
            .enumerate()
            .filter(|(i, m)| **m != *i as u32)
            .count();
        eprintln!(
            "{} points ({} merged), {} triangles -> {}",
            pts.len(),
            merged,
            t.triangles.len(),
            args.output.display()
        );
    }
    Ok(())
}

/// Runs `tessera voronoi`.
pub fn run_voronoi(args: &VoronoiArgs, quiet: bool) -> Result<()> {
    let fmt = format_of(&args.output)?;
    let mut pts = load(&args.source)?;
    let opts = options(&args.source);
    let clip = match &args.clip {
        Some(s) => match numbers(s, "--clip")?.as_slice() {
            [x0, y0, x1, y1] => Clip::Rect([*x0, *y0, *x1, *y1]),
            _ => return Err(crate::usage::usage!("--clip expects x0,y0,x1,y1")),
        },
        None => Clip::around(&pts, 0.1),
    };
    let poly = clip.polygon()?;
    if args.lloyd > 0 {
        pts = lloyd(&pts, &clip, args.lloyd).context("Lloyd relaxation failed")?;
    }
    let t = delaunay_with(&pts, &opts).context("Delaunay triangulation failed")?;
    let v = from_delaunay(&t, poly);
    let data = match fmt {
        Format::Json => voronoi_json(&v),
        Format::Svg => voronoi_svg(&v, Some(&t), "Voronoi diagram"),
    };
    atomic_write(&args.output, data.as_bytes())?;
    if let Some(dir) = &args.source.steps {
        match &args.source.cap {
            Some(m) => {
                let cap = cap_points(m, args.source.cap_plane.as_deref())?;
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
                let figs = tessera_triangulate::svg::cap_steps_svgs(&cap.points, &cap.loops, &opts)
                    .context("cannot draw the cap's figures")?;
                for (name, svg) in figs {
                    atomic_write(&dir.join(name), svg.as_bytes())?;
                }
                if !quiet {
                    eprintln!("{}", cap.what);
                }
            }
            None => write_steps(dir, &pts, &opts, Some(&clip))?,
        }
    }
    if !quiet {
        eprintln!(
            "{} sites, {} Voronoi vertices, {} edges -> {}",
            pts.len(),
            v.vertices.len(),
            v.edges.len(),
            args.output.display()
        );
    }
    Ok(())
}
