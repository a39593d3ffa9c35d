//! Tests of reading, validating and writing recipes.

use super::*;
use proptest::prelude::*;

fn any_text() -> impl Strategy<Value = String> {
    proptest::string::string_regex("[ -~\n\t'\"\\\\é]{0,12}").unwrap()
}

fn any_recipe() -> impl Strategy<Value = Recipe> {
    let cuts = proptest::collection::vec((0usize..11, any_text()), 0..4);
    let palette = prop_oneof![
        any_text().prop_map(PaletteSpec::Named),
        proptest::collection::vec((proptest::option::of(any_text()), any_text()), 0..4).prop_map(
            |v| PaletteSpec::Colors(
                v.into_iter()
                    .map(|(name, color)| ColorEntry { name, color })
                    .collect()
            )
        ),
    ];
    let pieces = proptest::collection::btree_map(any_text(), any_text(), 0..3);
    let groups = proptest::collection::vec(
        (
            any_text(),
            proptest::collection::vec(0usize..50, 0..4),
            proptest::option::of(any_text()),
        ),
        0..3,
    );
    let nums = (
        -1e6f64..1e6,
        -1e3f64..1e3,
        0.0f64..1e3,
        proptest::option::of(0.0f64..50.0),
    );
    let flags = (
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        0usize..4,
        0usize..3,
        0usize..3,
    );
    (
        any_text(),
        cuts,
        palette,
        pieces,
        groups,
        nums,
        flags,
        proptest::option::of((any_text(), any_text(), proptest::option::of(0u32..9))),
    )
        .prop_map(|(mesh, cuts, palette, pieces, groups, nums, flags, grad)| {
            let mut r = Recipe::new(mesh);
            r.cuts = cuts
                .into_iter()
                .map(|(k, t)| CutEntry::new(CutKind::ALL[k], t))
                .collect();
            r.paint.palette = palette;
            r.paint.pieces = pieces;
            r.paint.group = groups
                .into_iter()
                .map(|(name, pieces, color)| GroupSpec {
                    name,
                    pieces,
                    color,
                })
                .collect();
            r.paint.rule = [
                Rule::Cycle,
                Rule::NeighborsDiffer,
                Rule::Gradient,
                Rule::Explicit,
            ][flags.3];
            r.paint.groups = [GroupMode::ByColor, GroupMode::Single, GroupMode::PerPiece][flags.4];
            r.paint.gradient = grad.map(|(from, to, steps)| GradientSpec {
                axis: Axis::NegY,
                from,
                to,
                via: Vec::new(),
                steps,
            });
            r.layout.gap = nums.0;
            r.layout.margin = nums.1;
            r.layout.bed = [nums.2, nums.1, nums.0];
            r.layout.spacing = nums.3;
            r.layout.mode = [
                LayoutMode::Assembled,
                LayoutMode::Exploded,
                LayoutMode::Plates,
            ][flags.5];
            r.cut_options.allow_open = flags.0;
            r.cut_options.allow_miss = flags.1;
            r.output.preview = flags.2;
            r.output.density = nums.2;
            r.repair = flags.0.then(|| RepairOptions {
                fill_holes: Some(flags.3),
                weld_tolerance: nums.3,
                ..RepairOptions::default()
            });
            r
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Writing then reading gives the same recipe, whatever the strings and numbers hold.
    #[test]
    fn toml_round_trip(r in any_recipe()) {
        let text = r.to_toml_string().unwrap();
        let mut back: Recipe = toml::from_str(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        back.base_dir = r.base_dir.clone();
        prop_assert_eq!(back, r, "{}", text);
    }
}

fn parse(t: &str) -> Result<Recipe, DesignError> {
    Recipe::from_toml_str(t, "/base")
}

const MIN: &str = "[input]\nmesh = \"demo:cube\"\n";

#[test]
fn slicer_picks_the_flavour_and_the_default_is_universal() {
    // The bug: the default file was the standard flavour (PrusaSlicer: loose objects,
    // no extruders). The default is now the universal file.
    assert_eq!(parse(MIN).unwrap().output.flavor, Flavor::Prusa);
    for (s, f) in [
        ("prusa", Flavor::Prusa),
        ("bambu", Flavor::Standard),
        ("orca", Flavor::Standard),
        ("cura", Flavor::Standard),
        ("generic", Flavor::Standard),
    ] {
        let r = parse(&format!("{MIN}[output]\nslicer = \"{s}\"\n")).unwrap();
        assert_eq!(r.output.flavor, f, "{s}");
        assert_eq!(r.output.slicer.map(Slicer::name), Some(s));
    }
    let r = parse(&format!("{MIN}[output]\nflavor = \"universal\"\n")).unwrap();
    assert_eq!(r.output.flavor, Flavor::Prusa);
    // flavor keeps working; agreeing with slicer is fine, disagreeing is an error.
    let r = parse(&format!("{MIN}[output]\nflavor = \"standard\"\n")).unwrap();
    assert_eq!(r.output.flavor, Flavor::Standard);
    assert!(parse(&format!(
        "{MIN}[output]\nflavor = \"standard\"\nslicer = \"cura\"\n"
    ))
    .is_ok());
    let e = parse(&format!(
        "{MIN}[output]\nflavor = \"standard\"\nslicer = \"prusa\"\n"
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("output.slicer"), "{e}");
    assert!(parse(&format!("{MIN}[output]\nslicer = \"simplify3d\"\n")).is_err());
}

#[test]
fn minimal_defaults() {
    let r = parse(MIN).unwrap();
    assert_eq!(r.paint.rule, Rule::Cycle);
    assert_eq!(r.layout, LayoutSpec::default());
    assert_eq!(r.input_source(), InputSource::Demo("cube".into()));
    assert_eq!(r.output_path(), PathBuf::from("/base/out/model.3mf"));
    assert_eq!(r.output_format(), OutputFormat::ThreeMf);
    assert_eq!(r.repair_options(), RepairOptions::default());
}

#[test]
fn relative_input_joins_base() {
    let r = parse("[input]\nmesh = \"models/a.stl\"\n").unwrap();
    assert_eq!(
        r.input_source(),
        InputSource::File(PathBuf::from("/base/models/a.stl"))
    );
    let r = parse("[input]\nmesh = \"/abs/a.stl\"\n").unwrap();
    assert_eq!(
        r.input_source(),
        InputSource::File(PathBuf::from("/abs/a.stl"))
    );
}

#[test]
fn unknown_keys_are_named() {
    for (text, key) in [
        ("[input]\nmesh = \"a.stl\"\nmeshh = 1\n", "meshh"),
        (
            "[input]\nmesh = \"a.stl\"\n[paint]\npallete = \"x\"\n",
            "pallete",
        ),
        ("[input]\nmesh = \"a.stl\"\n[layout]\nbedd = 1\n", "bedd"),
        (
            "[input]\nmesh = \"a.stl\"\n[[cut]]\nslab = \"z:3\"\n",
            "slab",
        ),
        (
            "[input]\nmesh = \"a.stl\"\n[repair]\nweld_tol = 1\n",
            "weld_tol",
        ),
        ("[input]\nmesh = \"a.stl\"\n[extra]\n", "extra"),
    ] {
        let e = parse(text).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains("line"), "{e}");
    }
}

#[test]
fn cut_tables_take_one_key() {
    let e = parse(&format!(
        "{MIN}[[cut]]\nslabs = \"z:3\"\nradial = \"z:4\"\n"
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("exactly one key") && e.contains("slabs, radial"),
        "{e}"
    );
    let e = parse(&format!("{MIN}[[cut]]\n")).unwrap_err().to_string();
    assert!(e.contains("exactly one key"), "{e}");
    let r = parse(&format!("{MIN}[[cut]]\nfit-bed = \"100,100,100\"\n")).unwrap();
    assert_eq!(r.cuts[0].kind, CutKind::FitBed);
}

#[test]
fn bad_cut_text_names_entry() {
    let e = parse(&format!(
        "{MIN}[[cut]]\nslabs = \"z:3\"\n[[cut]]\nslabs = \"w:3\"\n"
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("cut[2].slabs") && e.contains("w:3"), "{e}");
}

#[test]
fn curved_kinds_parse_into_cut_sets() {
    for (k, v) in [
        ("cylinder", "z:r=10,20"),
        ("sphere", "0,0,20:r=15"),
        ("shells", "cylinder:z:4"),
        ("wave", "z:amplitude=2,wavelength=15"),
    ] {
        let r = parse(&format!("{MIN}[[cut]]\n{k} = \"{v}\"\n")).unwrap();
        assert_eq!(r.cut_sets().unwrap().len(), 1, "{k}");
    }
    assert!(parse(&format!("{MIN}[[cut]]\nwave = \" \"\n")).is_err());
    let e = parse(&format!("{MIN}[[cut]]\nwave = \"z:amplitude=2\"\n"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("wavelength"), "{e}");
}

#[test]
fn value_errors_name_key_value_and_allowed() {
    for (extra, key, value) in [
        ("[layout]\ngap = -1.0\n", "layout.gap", "-1"),
        ("[layout]\nmargin = 200.0\n", "layout.margin", "200"),
        ("[layout]\nbed = [0.0, 10.0, 10.0]\n", "layout.bed", "0.0"),
        ("[paint]\npalette = \"nope\"\n", "nope", "pastel"),
        ("[paint]\npalette = [\"#12\"]\n", "paint.palette[1]", "#12"),
        ("[paint]\npieces = { 3 = \"reddish\" }\n", "paint.pieces.3", "reddish"),
        ("[paint]\npieces = { x = \"red\" }\n", "paint.pieces.x", "piece numbers"),
        ("[paint]\nrule = \"gradient\"\n", "paint.rule", "gradient"),
        ("[paint]\nrule = \"random\"\n", "rule", "neighbors-differ"),
        ("[output]\nflavor = \"bambu\"\n", "flavor", "prusa"),
        ("[output]\npath = \"x.docx\"\n", "output.path", "x.docx"),
        ("[output]\ndensity = 0.0\n", "output.density", "0"),
        ("[cut_options]\nchord_tolerance = 0.0\n", "chord_tolerance", "0"),
        (
            "[[paint.group]]\nname = \"a\"\npieces = [1]\n[[paint.group]]\nname = \"b\"\npieces = [1]\n",
            "paint.group[2].pieces",
            "one group",
        ),
        (
            "[[paint.group]]\nname = \"a b\"\npieces = [1]\n",
            "paint.group[1].name",
            "a b",
        ),
    ] {
        let e = parse(&format!("{MIN}{extra}")).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(value), "{extra}: {e}");
    }
}

#[test]
fn palette_forms() {
    let r = parse(&format!(
        "{MIN}[paint]\npalette = [\"red\", \"#1b3a6b\", {{ name = \"sky\", color = \"#87ceeb\" }}]\n"
    ))
    .unwrap();
    let p = r.palette().unwrap();
    assert_eq!(p.names(), vec!["red", "1b3a6b", "sky"]);
    let r = parse(&format!(
        "{MIN}[paint]\npalette = {{ zeta = \"#000\", alpha = \"#fff\" }}\n"
    ))
    .unwrap();
    assert_eq!(r.palette().unwrap().names(), vec!["zeta", "alpha"]);
    let e = parse(&format!("{MIN}[paint]\npalette = 3\n"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("built-in palette name"), "{e}");
    assert!(parse(&format!("{MIN}[paint]\npalette = [\"red\", \"red\"]\n")).is_err());
}

#[test]
fn piece_ranges() {
    let r = parse(&format!(
        "{MIN}[paint]\npieces = {{ \"2-4\" = \"red\", 7 = \"blue\" }}\n"
    ))
    .unwrap();
    let got: Vec<usize> = r
        .paint
        .explicit_pieces()
        .unwrap()
        .iter()
        .map(|x| x.0)
        .collect();
    assert_eq!(got, vec![2, 3, 4, 7]);
    assert!(parse(&format!(
        "{MIN}[paint]\npieces = {{ \"2-4\" = \"red\", 3 = \"blue\" }}\n"
    ))
    .is_err());
    assert!(parse(&format!("{MIN}[paint]\npieces = {{ \"0\" = \"red\" }}\n")).is_err());
    assert!(parse(&format!("{MIN}[paint]\npieces = {{ \"5-2\" = \"red\" }}\n")).is_err());
}

#[test]
fn output_formats() {
    for (p, f) in [
        ("out", Some(OutputFormat::Folder)),
        ("out/", Some(OutputFormat::Folder)),
        ("a/b.3MF", Some(OutputFormat::ThreeMf)),
        ("x.obj", Some(OutputFormat::Obj)),
        ("x.ply", Some(OutputFormat::Ply)),
        ("x.glb", Some(OutputFormat::Glb)),
        ("x.stl", Some(OutputFormat::Stl)),
        ("x.zip", None),
        ("x.png", None),
        ("run.v2", Some(OutputFormat::Folder)),
        ("out/2026.12.22", Some(OutputFormat::Folder)),
    ] {
        assert_eq!(OutputFormat::of_path(p), f, "{p}");
    }
}

#[test]
fn round_trip_full() {
    let text = r##"
[input]
mesh = "demo:vase?segments=64"
[repair]
fill_holes = 64
weld_tolerance = 0.001
[[cut]]
slabs = "z:5"
[[cut]]
radial = "z:6@15"
[[cut]]
sphere = "r=15,30"
[cut_options]
allow_open = true
chord_tolerance = 0.02
[paint]
palette = ["red", { name = "deep", color = "#1b3a6b" }]
rule = "neighbours-differ"
gradient = { axis = "-x", from = "red", to = "deep", via = ["#ffffff"], steps = 4 }
pieces = { 3 = "red", "5-6" = "#00f" }
groups = "per-piece"
[[paint.group]]
name = "base"
pieces = [1, 2]
color = "#123456"
[layout]
mode = "plates"
gap = 3.5
bed = [180.0, 180.0, 180.0]
margin = 2.0
spacing = 4.0
[output]
path = "out/vase.3mf"
flavor = "prusa"
preview = false
density = 1.27
"##;
    let r = parse(text).unwrap();
    assert_eq!(r.paint.rule, Rule::NeighborsDiffer);
    assert_eq!(r.paint.gradient.as_ref().unwrap().axis, Axis::NegX);
    assert_eq!(r.paint.gradient.as_ref().unwrap().via, ["#ffffff"]);
    assert_eq!(r.cuts.len(), 3);
    let out = r.to_toml_string().unwrap();
    let back = parse(&out).unwrap();
    assert_eq!(back, r, "{out}");
    // one blank line between tables, never two
    assert!(!out.contains("\n\n\n"), "{out}");
    assert!(out.contains("\n\n[paint]"), "{out}");
    let min = parse(MIN).unwrap();
    assert_eq!(parse(&min.to_toml_string().unwrap()).unwrap(), min);
}
