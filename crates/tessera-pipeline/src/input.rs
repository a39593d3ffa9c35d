//! Resolving a mesh argument — a file path or `demo:NAME?params` — and reading it, welded
//! and repaired as the recipe asks.

use crate::PipelineError;
use std::path::Path;
use tessera_mesh::Mesh;

type Result<T> = std::result::Result<T, PipelineError>;

/// A loaded input mesh.
pub struct Input {
    /// The mesh as read (not welded, not repaired).
    pub mesh: Mesh,
    /// Format name.
    pub format: String,
    /// Triangles in the input after polygon triangulation, before repair.
    pub input_triangles: usize,
    /// Quirks noticed while reading.
    pub notes: Vec<String>,
    /// The reader has already welded bit-identical vertices (see [`load_with`]).
    pub welded: bool,
    /// Vertices as the file listed them, before any welding.
    pub vertices_read: usize,
}

/// Loads `spec`: `demo:NAME[?k=v&...]` or a path.
pub fn load(spec: &str) -> Result<Input> {
    load_with(spec, false)
}

/// [`load`]; with `weld_exact`, STL files are welded exactly while they are parsed (faster
/// than welding afterwards, and the same result), and [`Input::welded`] says so.
pub fn load_with(spec: &str, weld_exact: bool) -> Result<Input> {
    if let Some(demo) = spec.strip_prefix("demo:") {
        let mesh = tessera_mesh::demo::build(demo).map_err(|source| PipelineError::Demo {
            input: spec.to_string(),
            source,
        })?;
        return Ok(Input {
            input_triangles: mesh.triangles.len(),
            vertices_read: mesh.positions.len(),
            mesh,
            format: "demo".into(),
            notes: Vec::new(),
            welded: false,
        });
    }
    let path = Path::new(spec);
    let loaded = tessera_io::read_path_with(path, &tessera_io::ReadOptions { weld_exact })
        .map_err(|source| PipelineError::Read {
            input: spec.to_string(),
            source,
        })?;
    let welded = weld_exact
        && matches!(
            loaded.kind,
            tessera_io::Format::StlBinary | tessera_io::Format::StlAscii
        );
    Ok(Input {
        welded,
        vertices_read: loaded.vertices_read,
        mesh: loaded.mesh,
        format: loaded.format,
        input_triangles: loaded.input_triangles,
        notes: loaded.notes,
    })
}

/// Loads `spec` and repairs it with `opts`. The exact weld `opts` asks for is done while an
/// STL is parsed (faster: both halves of a big file at once) and counted in the report as if
/// repair had done it (the vertices merged are those the file listed minus those left); the
/// other steps run as [`tessera_repair::repair`] runs them. The same mesh and report either
/// way.
pub fn load_repaired(
    spec: &str,
    opts: &tessera_repair::RepairOptions,
) -> Result<(Input, tessera_repair::RepairReport)> {
    let exact = opts.weld && opts.weld_tolerance.is_none();
    let mut inp = load_with(spec, exact)?;
    let strict = |e| PipelineError::Strict {
        input: spec.to_string(),
        source: e,
    };
    if !inp.welded {
        let report = tessera_repair::try_repair(&mut inp.mesh, opts).map_err(strict)?;
        return Ok((inp, report));
    }
    let merged = inp.vertices_read.saturating_sub(inp.mesh.positions.len());
    let rest = tessera_repair::RepairOptions {
        weld: false,
        ..opts.clone()
    };
    let mut report = tessera_repair::try_repair(&mut inp.mesh, &rest).map_err(strict)?;
    report.welded_vertices = merged;
    Ok((inp, report))
}

/// The self-union step (recipe key `repair.union`), run on a repaired mesh: resolves crossing
/// triangles and overlapping shells into one solid by winding number (see tessera-union).
///
/// `Never` does nothing; `Auto` runs only when repair left the mesh closed, or left only
/// edges on more than two faces with every edge used as often each way (PWN: overlapping
/// sheets repair cannot tell apart, which the winding number settles; corpus 49888), and the
/// union itself returns at once, unchanged, when nothing crosses and no shell lies inside another;
/// `Always` runs whatever repair left. Where the union's parts touch along an edge, the edge
/// is split into sheets and each copy moved a few f32 steps into its own side
/// ([`tessera_mesh::pinch::separate_touching`], reported as `touching_separated`), so the
/// result is a 2-manifold as written; when that is refused, `Auto` fails with
/// [`tessera_union::UnionError::TouchingEdges`] (the caller keeps the repaired mesh) and
/// `Always` keeps the sheets. When the mesh changes, `repair.remaining` is recomputed for it.
/// Errors are the union's; the caller decides whether `Auto` goes on
/// without it.
pub fn self_union(
    mesh: &mut Mesh,
    repair: &mut tessera_repair::RepairReport,
    mode: tessera_repair::UnionMode,
) -> std::result::Result<Option<tessera_union::UnionReport>, tessera_union::UnionError> {
    use tessera_repair::UnionMode;
    match mode {
        UnionMode::Never => return Ok(None),
        UnionMode::Auto if !repair.remaining.is_empty() && !tessera_union::is_pwn(mesh) => {
            return Ok(None)
        }
        _ => {}
    }
    let (mut out, mut report) = tessera_union::union(mesh, &Default::default())?;
    if report.changed && report.touching_edges > 0 {
        // parts of the solid touching along edges (3DBenchy's hull and deck): split into
        // sheets (one copy of each touching vertex per sheet), then each copy moved a few
        // f32 steps into its own side, so the solid is a 2-manifold as written too
        tessera_repair::sheets::split_sheets(&mut out);
        match tessera_mesh::pinch::separate_touching(&out) {
            Ok(s) => {
                out = s.mesh;
                report.touching_separated = Some(s.report);
            }
            // `auto` must not make a cuttable mesh uncuttable: the repaired mesh is kept,
            // with the reason; `always` keeps the sheets for the cut's written check
            Err(tessera_mesh::MeshError::Touching { kind, .. }) if mode == UnionMode::Auto => {
                return Err(tessera_union::UnionError::TouchingEdges {
                    edges: report.touching_edges,
                    kind,
                });
            }
            Err(_) => {}
        }
    }
    if report.changed {
        *mesh = out;
        let topo = tessera_mesh::TopologyReport::of(mesh);
        repair.remaining = if topo.closed {
            String::new()
        } else {
            topo.defects()
        };
    }
    Ok(Some(report))
}

/// The input paths that are real files (for "never overwrite an input" checks).
pub fn file_inputs<'a>(specs: impl IntoIterator<Item = &'a str>) -> Vec<&'a Path> {
    specs
        .into_iter()
        .filter(|s| !s.starts_with("demo:"))
        .map(Path::new)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two overlapping cubes: `auto` and `always` union them (one shell, the union's volume,
    /// the report says so); `never` leaves them; `auto` skips a mesh repair left open.
    #[test]
    fn self_union_modes() {
        use tessera_repair::{RepairReport, UnionMode};
        let mut two = tessera_mesh::demo::cube(2.0);
        let mut b = two.clone();
        b.translate([1.0, 1.0, 1.0]);
        two.append(&b);
        let opts = tessera_repair::RepairOptions::default();
        let mut rep = two.clone();
        let report = tessera_repair::repair(&mut rep, &opts);
        assert!(report.remaining.is_empty());
        for mode in [UnionMode::Auto, UnionMode::Always] {
            let (mut m, mut r) = (rep.clone(), report.clone());
            let u = self_union(&mut m, &mut r, mode).unwrap().unwrap();
            assert!(u.changed && u.inspection.intersecting_pairs > 0);
            assert!((m.volume() - 15.0).abs() < 1e-9, "{}", m.volume());
            assert!(r.remaining.is_empty());
            assert_eq!(tessera_mesh::TopologyReport::of(&m).shells, 1);
        }
        let mut m = rep.clone();
        let mut r = report.clone();
        assert!(self_union(&mut m, &mut r, UnionMode::Never)
            .unwrap()
            .is_none());
        assert_eq!(m, rep);
        let mut open = rep.clone();
        open.triangles.pop();
        let mut r = RepairReport {
            remaining: "1 hole".into(),
            ..Default::default()
        };
        assert!(self_union(&mut open, &mut r, UnionMode::Auto)
            .unwrap()
            .is_none());
    }

    /// A box from corner `lo` with sides `s` (mm).
    fn boxm(lo: [f64; 3], s: [f64; 3]) -> tessera_mesh::Mesh {
        let mut c = tessera_mesh::demo::cube(1.0);
        c.transform(
            [[s[0], 0.0, 0.0], [0.0, s[1], 0.0], [0.0, 0.0, s[2]]],
            [lo[0] + s[0] / 2.0, lo[1] + s[1] / 2.0, lo[2]],
        );
        c
    }

    /// `auto` also runs on a mesh repair left with edges on more than two faces when it is
    /// PWN (every edge used as often each way): two cubes sharing an edge, a third box
    /// crossing that edge along its whole length, welded and not split. The union makes one
    /// closed solid of them (inclusion–exclusion: 8 + 8 + 12 − 2 − 2), and `remaining` is
    /// recomputed. An open mesh (not PWN) is still skipped.
    #[test]
    fn auto_unions_a_pwn_mesh_with_overlapping_sheets() {
        use tessera_mesh::TopologyReport;
        use tessera_repair::{RepairReport, UnionMode};
        let mut m = boxm([0.0; 3], [2.0; 3]);
        m.append(&boxm([2.0, 2.0, 0.0], [2.0; 3]));
        m.append(&boxm([1.0, 1.0, -0.5], [2.0, 2.0, 3.0]));
        tessera_mesh::weld::weld(&mut m, None);
        let t = TopologyReport::of(&m);
        assert!(!t.closed && t.nonmanifold_edges > 0 && t.boundary_edges == 0);
        let mut r = RepairReport {
            remaining: t.defects(),
            ..Default::default()
        };
        let u = self_union(&mut m, &mut r, UnionMode::Auto)
            .unwrap()
            .expect("auto runs on a PWN mesh");
        assert!(u.changed && r.remaining.is_empty(), "{}", r.remaining);
        assert!((m.volume() - 24.0).abs() < 1e-9, "{}", m.volume());
        let mut open = m.clone();
        open.triangles.pop();
        let mut r = RepairReport {
            remaining: "1 hole".into(),
            ..Default::default()
        };
        assert!(self_union(&mut open, &mut r, UnionMode::Auto)
            .unwrap()
            .is_none());
    }

    /// A union whose parts touch along an edge (two boxes sharing an edge, one of them
    /// crossed by a third): `auto` keeps the union (no fallback to the overlapping shells),
    /// its touching edge split into sheets and moved apart, so it is a 2-manifold as written
    /// with the union's volume (8 + 8 + the 1 mm³ of the third box above the first).
    #[test]
    fn auto_separates_a_union_whose_parts_touch() {
        use tessera_mesh::{TopologyReport, WrittenCheck};
        use tessera_repair::{RepairReport, UnionMode};
        let mut m = boxm([0.0; 3], [2.0; 3]);
        m.append(&boxm([2.0, 2.0, 0.0], [2.0; 3]));
        m.append(&boxm([0.5, 0.5, 1.0], [1.0, 1.0, 2.0]));
        let mut r = RepairReport::default();
        let u = self_union(&mut m, &mut r, UnionMode::Auto)
            .unwrap()
            .expect("auto runs");
        assert!(u.changed && u.touching_edges == 1, "{u:?}");
        let s = u
            .touching_separated
            .as_ref()
            .expect("the touching edge is moved apart");
        assert!(s.points == 2 && s.shift > 0.0 && s.shift < 1e-5, "{s:?}");
        assert!(TopologyReport::of(&m).closed && r.remaining.is_empty());
        let w = WrittenCheck::of(&m);
        assert!(w.manifold, "{}", w.defects());
        assert!((m.volume() - 17.0).abs() < 1e-9, "{}", m.volume());
        assert!(u.lines().iter().any(|l| l.contains("moved apart")));
    }

    /// `load_repaired` (weld while parsing) gives the mesh and report of load-then-repair,
    /// for binary STL, ASCII STL with a quad facet (fan-triangulated: four corners, two
    /// triangles) and a format that is not welded while reading.
    #[test]
    fn load_repaired_matches_load_then_repair() {
        let dir =
            std::env::temp_dir().join(format!("tessera-load-repaired-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let quad = "solid q\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0 1 0\n\
                    vertex 1 1 0\nvertex 1 0 0\nendloop\nendfacet\n"
            .to_string()
            + &[
                ["0 0 0", "1 0 0"],
                ["1 0 0", "1 1 0"],
                ["1 1 0", "0 1 0"],
                ["0 1 0", "0 0 0"],
            ]
            .iter()
            .map(|[a, b]| {
                format!(
                    "facet normal 0 0 0\nouter loop\nvertex {a}\nvertex {b}\n\
                     vertex 0.5 0.5 1\nendloop\nendfacet\n"
                )
            })
            .collect::<String>()
            + "endsolid q\n";
        let ascii = dir.join("quad.stl");
        std::fs::write(&ascii, quad).unwrap();
        let torus = tessera_mesh::demo::build("torus").unwrap();
        let binary = dir.join("torus.stl");
        tessera_io::write_path(&binary, &torus, &Default::default()).unwrap();
        let obj = dir.join("torus.obj");
        tessera_io::write_path(&obj, &torus, &Default::default()).unwrap();
        for path in [&ascii, &binary, &obj] {
            let spec = path.to_str().unwrap();
            for opts in [
                tessera_repair::RepairOptions::default(),
                tessera_repair::RepairOptions {
                    weld_tolerance: Some(1e-3),
                    ..Default::default()
                },
            ] {
                let mut plain = load(spec).unwrap();
                let want = tessera_repair::repair(&mut plain.mesh, &opts);
                let (got_in, got) = load_repaired(spec, &opts).unwrap();
                assert_eq!(got, want, "{spec}");
                assert_eq!(got_in.mesh, plain.mesh, "{spec}");
            }
        }
        assert!(load_with(ascii.to_str().unwrap(), true).unwrap().welded);
        assert!(!load_with(obj.to_str().unwrap(), true).unwrap().welded);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
