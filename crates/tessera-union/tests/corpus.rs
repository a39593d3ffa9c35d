//! The corpus (`../shared/corpus` and `../shared/corpus/thingi-dev`): every mesh that is PWN
//! after the default repair and has crossing triangles, coplanar overlaps or nested shells is
//! unioned — no refusal allowed; the result must be closed (or PWN with touching edges, which
//! are split into sheets and moved apart for writing, as the pipeline does) and oriented, and
//! cutting it by the six kinds of cutting set must give pieces closed as written
//! whose volumes sum to the union's (1e-9 relative), or a typed refusal — never a miss, in
//! the cap only the named ones ([`CAP_REFUSED`]), and otherwise only those listed in
//! [`KNOWN_REFUSALS`] (neither list can grow). The meshes that stay open are named
//! ([`NOT_PWN`]) and checked to be not PWN.

use tessera_cut::cap::CapFailureKind;
use tessera_cut::{cut, CutError, CutOptions, CutSet};
use tessera_mesh::{Mesh, TopologyReport, WrittenCheck};

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/corpus");

/// Corpus files that stay open after repair because they are not PWN (the test checks that
/// they are not): no solid can be recovered from them without guessing, and the cut refuses
/// them naming the defect.
/// - `42722.stl` (thingi-dev, "holes"): coplanar faces overlapping in the plane z = 7.54 with
///   walls hanging off their edges; after the weld, edges lie on three faces (run twice one
///   way, once the other) and 4 loops of boundary edges remain: the winding number jumps
///   across sheets that end in the open, so "inside" is not defined there.
/// - `soup.stl`: nothing but degenerate triangles (no triangles left after repair).
const NOT_PWN: &[&str] = &["42722.stl", "soup.stl"];

/// The cuts of the corpus test still refused (file, cutting set), each with what the refusal
/// names. The test fails when a cut not listed here is refused (the list cannot grow), when a
/// listed cut is refused for another reason, and when a listed cut now succeeds (remove it:
/// the list only shrinks). Touching sheets are moved apart for writing
/// (`tessera_mesh::pinch`); what is left:
/// - 3DBenchy: the union's touching edge, (-27.747, 3.944..3.963, 5.87), lies between a wedge
///   and two sliver faces whose far corners sit within 2.5e-5 mm of the edge's own line: every
///   shift tried either leaves the copies on one f32 point or folds a sliver over the other
///   sheet, so the separation refuses (`StillJoined`, `WouldCross`) and each piece holding the
///   edge is refused naming it (the pipeline's `auto` then cuts the repaired mesh, a warning).
/// - 61457: the cylinder leaves two cut vertices 1e-5 mm apart on one f32 point with an edge
///   between them shorter than the file's precision (`StillJoined`). (Its slabs leave a piece
///   thinner than f32 precision, which is merged into its neighbour: cut.)
///
/// The cap's own refusals are [`CAP_REFUSED`]; misses are not allowed.
const KNOWN_REFUSALS: &[(&str, &str, &str)] = &[
    ("3DBenchy.stl", "union", "cannot be moved apart"),
    ("3DBenchy.stl", "plane", "touches itself along an edge"),
    ("3DBenchy.stl", "slabs", "touches itself along an edge"),
    ("3DBenchy.stl", "radial", "touches itself along an edge"),
    (
        "3DBenchy.stl",
        "shells cylinder",
        "touches itself along an edge",
    ),
    (
        "3DBenchy.stl",
        "shells sphere",
        "touches itself along an edge",
    ),
    ("3DBenchy.stl", "wave", "touches itself along an edge"),
    (
        "61457.stl",
        "shells cylinder",
        "shorter than the file's precision",
    ),
];

/// The key of a refused cut in [`KNOWN_REFUSALS`]: the kind, and for shells the surface.
fn set_key(kind: &str, text: &str) -> String {
    if kind == "shells" {
        format!("shells {}", text.split(':').next().unwrap_or(""))
    } else {
        kind.to_string()
    }
}

/// The corpus after the default repair: the meshes repair closed, plus those it left with
/// only edges on more than two faces but PWN (overlapping sheets, thingi-dev 49888: the union
/// settles them, and the pipeline's `auto` runs it). Panics on an open mesh not in
/// [`NOT_PWN`].
fn meshes() -> Vec<(String, Mesh)> {
    let mut out = Vec::new();
    let mut open = Vec::new();
    for dir in [CORPUS.to_string(), format!("{CORPUS}/thingi-dev")] {
        let rd = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{dir}: {e}"));
        let mut paths: Vec<_> = rd.filter_map(|e| e.ok()).map(|e| e.path()).collect();
        paths.sort();
        for p in paths {
            if p.is_dir() || p.extension().is_some_and(|e| e == "tsv" || e == "md") {
                continue;
            }
            let Ok(l) = tessera_io::read_path(&p) else {
                continue;
            };
            if l.mesh.triangles.len() > 300_000 {
                continue;
            }
            let mut m = l.mesh;
            let r = tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
            m.compact();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            if r.remaining.is_empty() || tessera_union::is_pwn(&m) {
                out.push((name, m));
            } else {
                open.push(name);
            }
        }
    }
    open.sort();
    let mut want: Vec<String> = NOT_PWN.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(open, want, "open after repair and not PWN");
    out
}

/// The cuts of a union refused in the cap, and why: the teapot's lid rests on its body, and
/// the union keeps both faces of that contact — 52 mm² of the lid's underside lying on the
/// body's rim at z = 23.0002, facing opposite ways (a crack of zero width). A surface through
/// it meets a cross-section that runs back along itself (the plane of `radial z:4`: refused
/// as a face contact), or loops on one circle of the cylinder that cross however finely the
/// model is refined there (`shells cylinder:z:2`). No piece cut there can be closed as
/// written while the union keeps those faces. Every other cap on a union is made: loops
/// touching at a point (a vertex on another loop's edge) are capped, and walls closer than
/// the chords' sagitta (449816's wall 8e-5 mm above another, `shells sphere:1`) are told
/// apart by refining the model around the crossings.
const CAP_REFUSED: &[(&str, &str, &str, CapFailureKind)] = &[
    ("teapot.stl", "radial", "z:4", CapFailureKind::FaceContact),
    (
        "teapot.stl",
        "shells",
        "cylinder:z:2",
        CapFailureKind::LoopsCross,
    ),
];

fn sets(m: &Mesh) -> Vec<(&'static str, String)> {
    let b = m.bbox();
    let c = b.center();
    let d = b.diagonal();
    vec![
        ("plane", format!("{},{},{}:0.3,0.5,1", c[0], c[1], c[2])),
        ("slabs", "z:4".into()),
        ("radial", "z:4".into()),
        ("shells", "cylinder:z:2".into()),
        ("shells", "sphere:1".into()),
        (
            "wave",
            format!("z:amplitude={},wavelength={}", d / 25.0, d / 3.0),
        ),
    ]
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo"
)]
fn corpus_unions_are_closed_and_cut_closed() {
    let mut unioned = 0;
    let mut refused = Vec::new();
    let mut cap_refused: Vec<(String, &str, String, CapFailureKind)> = Vec::new();
    for (name, m) in meshes() {
        let i = tessera_union::inspect(&m);
        let closed = TopologyReport::of(&m).closed;
        if !i.needs_union() {
            assert!(
                closed,
                "{name}: open after repair and nothing for the union to do"
            );
            continue;
        }
        // every corpus mesh that is PWN after repair is unioned: no refusal is left (the
        // coincident points, coplanar contacts and the large coplanar cluster of issue 12)
        let (mut u, rep) = match tessera_union::union(&m, &Default::default()) {
            Ok(x) => x,
            Err(e) => panic!("{name}: the union failed on a PWN mesh: {e}"),
        };
        if rep.touching_edges > 0 {
            // parts of the solid touching along edges become separate sheets again, as repair
            // leaves touching input, and their copies are moved apart so that the solid is a
            // 2-manifold as written (what the pipeline does before cutting)
            tessera_repair::sheets::split_sheets(&mut u);
            let t = TopologyReport::of(&u);
            assert!(t.closed, "{name}: sheets after the union: {}", t.defects());
            match tessera_mesh::pinch::separate_touching(&u) {
                Ok(s) => {
                    eprintln!(
                        "{name}: {} touching edges split into sheets and moved apart: {:?}",
                        rep.touching_edges, s.report
                    );
                    assert!(s.report.volume_moved <= 1e-10 * u.volume(), "{name}");
                    u = s.mesh;
                }
                // the cut's written step gets the sheets (what `always` does)
                Err(e) => refused.push((name.clone(), "union".to_string(), e.to_string())),
            }
        }
        unioned += 1;
        let t = TopologyReport::of(&u);
        assert!(
            t.boundary_edges == 0 && t.inconsistent_edges == 0 && u.volume() > 0.0,
            "{name}: {}",
            t.defects()
        );
        assert!(rep.changed, "{name}");
        let w = WrittenCheck::of(&u);
        if !w.manifold {
            // touching sheets: the cut's written check must separate or refuse, never lie
            eprintln!("{name}: union not a 2-manifold as written: {}", w.defects());
        }
        let vol = u.volume();
        for (kind, text) in sets(&u) {
            let set = CutSet::parse(kind, &text).unwrap_or_else(|e| panic!("{kind} {text}: {e}"));
            match cut(&u, &[set], &CutOptions::default()) {
                Ok(r) => {
                    let mut sum = 0.0;
                    for (k, p) in r.pieces.iter().enumerate() {
                        let w = WrittenCheck::of(&p.mesh);
                        assert!(w.closed, "{name} {kind} {text}: piece {k}: {}", w.defects());
                        sum += p.mesh.volume();
                    }
                    assert!(
                        (sum - vol).abs() <= 1e-9 * vol,
                        "{name} {kind} {text}: volumes {sum} vs {vol}"
                    );
                }
                Err(e) => match &e {
                    CutError::Miss { .. } => {
                        panic!("{name} {kind} {text}: a set of the union misses: {e}")
                    }
                    CutError::Cap { kind: k, .. } => {
                        cap_refused.push((name.clone(), kind, text.clone(), *k))
                    }
                    _ => refused.push((name.clone(), set_key(kind, &text), e.to_string())),
                },
            }
        }
    }
    for (name, key, why) in &refused {
        eprintln!("refused: {name} {key}: {why}");
        let known = KNOWN_REFUSALS
            .iter()
            .find(|(f, k, _)| f == name && k == key)
            .unwrap_or_else(|| panic!("{name} {key}: a refusal not in KNOWN_REFUSALS: {why}"));
        assert!(
            why.contains(known.2),
            "{name} {key}: refused for another reason than \"{}\": {why}",
            known.2
        );
    }
    for (f, k, _) in KNOWN_REFUSALS {
        assert!(
            refused.iter().any(|(n, key, _)| n == f && key == k),
            "{f} {k} is cut now: remove it from KNOWN_REFUSALS"
        );
    }
    let want: Vec<(String, &str, String, CapFailureKind)> = CAP_REFUSED
        .iter()
        .map(|&(n, k, t, f)| (n.to_string(), k, t.to_string(), f))
        .collect();
    assert_eq!(cap_refused, want, "cap refusals beyond the named ones");
    assert!(
        unioned >= 4,
        "only {unioned} corpus meshes needed the union"
    );
}
