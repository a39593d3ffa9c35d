//! The corpus sweep: every file of `../shared/corpus/thingi-dev/` (real Thingiverse uploads)
//! after default repair, cut by every kind of cutting set (an oblique plane through the centre,
//! `slabs z:4`, `radial z:4`, `shells cylinder:z:2`, a sphere, a wave). Each cut either gives
//! pieces that are closed as written ([`tessera_mesh::WrittenCheck`]) with volumes adding up
//! to the input's (1e-9 relative), or is refused with a typed error. A cap is refused only
//! on inputs that cross themselves or whose shells overlap (they need the self-union the
//! pipeline runs first), and a set is refused as a miss only when it misses entirely (the
//! one such cut is named). The counts (closed / refused by reason) are printed
//! (`-- --nocapture`). Without the corpus the test is ignored
//! (see `build.rs`), never passed.

use tessera_cut::{cut, CutError, CutOptions, CutSet};
use tessera_mesh::{Mesh, WrittenCheck};

const THINGI: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/corpus/thingi-dev"
);

/// The six cutting-set kinds of issue 12, for a mesh with bounding-box centre `c`.
fn cut_kinds(c: [f64; 3]) -> Vec<(&'static str, CutSet)> {
    let p = |k: &str, t: String| CutSet::parse(k, &t).unwrap_or_else(|e| panic!("{k} {t}: {e}"));
    vec![
        (
            "oblique plane",
            p("plane", format!("{},{},{}:1,0.3,0.7", c[0], c[1], c[2])),
        ),
        ("slabs z:4", p("slabs", "z:4".into())),
        ("radial z:4", p("radial", "z:4".into())),
        ("shells cylinder:z:2", p("shells", "cylinder:z:2".into())),
        ("sphere", p("sphere", "count=1".into())),
        ("wave", p("wave", "z:amplitude=2,wavelength=10".into())),
    ]
}

fn reason(e: &CutError) -> String {
    match e {
        CutError::NotClosed { .. } => "input not closed after repair".into(),
        CutError::Cap { kind, .. } => format!("cap ({kind:?})"),
        CutError::Miss { .. } => "miss".into(),
        CutError::PieceNotClosed { defect, .. } => format!("piece not closed ({:?})", defect.kind),
        CutError::RefinementLimit { .. } => "refinement limit".into(),
        other => format!("other: {other}"),
    }
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "../shared/corpus/thingi-dev is not beside the repository"
)]
fn thingi_dev_sweep() {
    let mut paths: Vec<_> = std::fs::read_dir(THINGI)
        .unwrap_or_else(|e| panic!("{THINGI}: {e}"))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("stl")))
        .collect();
    paths.sort();
    assert!(paths.len() >= 10, "only {} files in {THINGI}", paths.len());
    let mut closed = 0usize;
    let mut pieces = 0usize;
    let mut refused: std::collections::BTreeMap<String, usize> = Default::default();
    let mut by_kind: std::collections::BTreeMap<&str, (usize, usize)> = Default::default();
    let mut failures = Vec::new();
    // (file, kind) of every refusal in the cap or for a miss
    let mut cap_or_miss: Vec<(String, &str, String)> = Vec::new();
    for path in &paths {
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        let l = tessera_io::read_path(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut m: Mesh = l.mesh;
        tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
        m.compact();
        let vin = m.volume();
        let needs_union = tessera_union::inspect(&m).needs_union();
        for (kind, set) in cut_kinds(m.bbox().center()) {
            let entry = by_kind.entry(kind).or_default();
            match cut(&m, std::slice::from_ref(&set), &CutOptions::default()) {
                Ok(r) => {
                    let mut sum = 0.0;
                    for (i, p) in r.pieces.iter().enumerate() {
                        let w = WrittenCheck::of(&p.mesh);
                        if !w.closed {
                            failures.push(format!(
                                "{name} {kind}: piece {i} not closed as written: {}",
                                w.defects()
                            ));
                        }
                        sum += p.mesh.volume();
                    }
                    let scale = vin.abs().max(m.bbox().diagonal().powi(3) * 1e-9);
                    if (sum - vin).abs() > 1e-9 * scale {
                        failures.push(format!(
                            "{name} {kind}: volumes {sum} vs input {vin} (rel {:e})",
                            (sum - vin) / scale
                        ));
                    }
                    closed += 1;
                    entry.0 += 1;
                    pieces += r.pieces.len();
                }
                Err(e) => {
                    let s = e.to_string();
                    if s.contains("Some(") {
                        failures.push(format!("{name} {kind}: message shows Some(..): {s}"));
                    }
                    if !matches!(e, CutError::NotClosed { .. }) {
                        eprintln!("  {name} {kind}: {}", &s[..s.len().min(240)]);
                    }
                    match &e {
                        // a set some of whose surfaces cut is no miss (issue 12)
                        CutError::Miss { .. } => {
                            cap_or_miss.push((name.to_string(), kind, reason(&e)))
                        }
                        // crossing loops, self-contact, loops running back along themselves:
                        // only where the input crosses itself or its shells overlap (the
                        // pipeline unions those first; the union corpus test cuts them after)
                        CutError::Cap { .. } if !needs_union => {
                            cap_or_miss.push((name.to_string(), kind, reason(&e)))
                        }
                        _ => {}
                    }
                    *refused.entry(reason(&e)).or_default() += 1;
                    entry.1 += 1;
                }
            }
        }
    }
    let total = paths.len() * 6;
    eprintln!(
        "thingi-dev sweep: {} files x 6 cuts = {total}: {closed} closed ({pieces} pieces), \
         {} refused",
        paths.len(),
        total - closed
    );
    for (k, (ok, no)) in &by_kind {
        eprintln!("  {k:<22} closed {ok:>3}  refused {no:>3}");
    }
    for (r, n) in &refused {
        eprintln!("  refused: {r}: {n}");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The one miss left is a whole set: 85770's parts lie apart from the planes x = 0 and
    // y = 0 through its box centre (no triangle crosses either), so radial z:4 about the
    // centre meets nothing at all. Partial misses (42293's radial z:4: plane 2 of 4) cut.
    let named = [("85770.stl", "radial z:4", "miss")];
    let got: Vec<(&str, &str, &str)> = cap_or_miss
        .iter()
        .map(|(n, k, r)| (n.as_str(), *k, r.as_str()))
        .collect();
    assert_eq!(
        got, named,
        "cap refusals on inputs that need no union, or misses, beyond the named ones"
    );
    // Default repair closes every thingi-dev upload but two (42722: non-manifold edges whose
    // sheets cannot be oriented, 49888: a fin whose sheets share both ends), 6 cuts each;
    // before repair finished the job (issue 12) it was 17 uploads, 102 cuts.
    let open_after_repair = refused
        .get("input not closed after repair")
        .copied()
        .unwrap_or(0);
    assert!(
        open_after_repair <= 12,
        "{open_after_repair} cuts refused as open after repair (at most 12 expected)"
    );
    assert!(
        !refused.keys().any(|r| r.starts_with("other")),
        "untyped refusals: {refused:?}"
    );
}

/// 449816 (Thingi10K, "non-manifold": coplanar overlapping faces on an internal wall): cut by
/// `shells cylinder:z:2` or a wave, the cutter used to return a piece whose STL has edges on
/// four triangles while reporting it closed (issue 12's "closed that lies"). Now the piece is
/// refused by name — or, if a later change resolves the overlap, closed as written.
#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "../shared/corpus/thingi-dev is not beside the repository"
)]
fn overlapping_wall_is_never_written_open() {
    let path = std::path::Path::new(THINGI).join("449816.stl");
    let mut m = tessera_io::read_path(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .mesh;
    tessera_repair::repair(&mut m, &tessera_repair::RepairOptions::default());
    m.compact();
    for (k, t) in [
        ("shells", "cylinder:z:2"),
        ("wave", "z:amplitude=2,wavelength=10"),
    ] {
        let set = CutSet::parse(k, t).unwrap();
        match cut(&m, &[set], &CutOptions::default()) {
            Ok(r) => {
                for p in &r.pieces {
                    let w = WrittenCheck::of(&p.mesh);
                    assert!(w.closed, "{k} {t}: {}", w.defects());
                }
            }
            Err(CutError::PieceNotClosed { defect, cell, .. }) => {
                assert_eq!(
                    defect.kind,
                    tessera_cut::written::PieceDefectKind::SelfContact
                );
                assert_eq!(cell.len(), 1);
            }
            Err(e) => panic!("{k} {t}: {e}"),
        }
    }
}
