//! The pipeline library as front ends use it: stages in order, cancellation, re-cutting a
//! loaded input, typed errors, and the files a run writes.

use std::sync::{Arc, Mutex};
use tessera_design::recipe::{CutEntry, CutKind};
use tessera_design::Recipe;
use tessera_pipeline::{
    build, build_from, load_input, run, CancelToken, Context, ErrorKind, Level, PipelineError,
    Progress, RunOptions, Stage,
};

#[derive(Default)]
struct Record {
    stages: Mutex<Vec<Stage>>,
    messages: Mutex<Vec<(Level, String)>>,
    cancel_at: Option<(Stage, CancelToken)>,
}

impl Progress for Record {
    fn stage(&self, stage: Stage) {
        self.stages.lock().unwrap().push(stage);
        if let Some((at, token)) = &self.cancel_at {
            if *at == stage {
                token.cancel();
            }
        }
    }
    fn message(&self, level: Level, text: &str) {
        self.messages
            .lock()
            .unwrap()
            .push((level, text.to_string()));
    }
}

fn recipe(mesh: &str, out: &std::path::Path, slabs: &str) -> Recipe {
    let mut r = Recipe::new(mesh);
    r.cuts.push(CutEntry::new(CutKind::Slabs, slabs));
    r.output.path = out.display().to_string();
    r
}

fn tempdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("tessera-pipeline-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_run_reports_every_stage_in_order_and_writes_its_files() {
    let dir = tempdir("stages");
    let r = recipe("demo:vase", &dir.join("vase.3mf"), "z:3");
    let rec = Arc::new(Record::default());
    let out = run(&r, &RunOptions::default(), &Context::new(rec.clone())).unwrap();
    assert_eq!(*rec.stages.lock().unwrap(), Stage::ALL.to_vec());
    assert_eq!(out.written.summary.pieces.len(), 3);
    assert!(out.written.summary.pieces.iter().all(|p| p.closed));
    for f in [
        "vase.3mf",
        "vase.summary.json",
        "vase.preview.png",
        "vase.assembly.png",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("vase.summary.json")).unwrap())
            .unwrap();
    assert_eq!(v["pieces"].as_array().unwrap().len(), 3);
    // (compared as parsed text: serde_json's float parsing is not bit-exact both ways)
    let again: serde_json::Value =
        serde_json::from_str(&out.written.summary.to_json_string().unwrap()).unwrap();
    assert_eq!(v, again);
}

#[test]
fn cancelling_stops_at_the_next_stage_and_writes_nothing() {
    for at in [Stage::Cut, Stage::Paint, Stage::Write] {
        let dir = tempdir(&format!("cancel-{at:?}"));
        let r = recipe("demo:vase", &dir.join("out"), "z:4");
        let token = CancelToken::new();
        let rec = Arc::new(Record {
            cancel_at: Some((at, token.clone())),
            ..Default::default()
        });
        let ctx = Context {
            progress: rec.clone(),
            cancel: token,
        };
        let err = run(&r, &RunOptions::default(), &ctx).unwrap_err();
        assert!(matches!(err, PipelineError::Cancelled), "{at:?}: {err}");
        assert_eq!(err.kind(), ErrorKind::Cancelled);
        let stages = rec.stages.lock().unwrap();
        assert_eq!(stages.last(), Some(&at), "{at:?}: {stages:?}");
        // Cancelled during the write stage's start: before the first file.
        assert!(!dir.join("out/summary.json").exists(), "{at:?}");
    }
}

#[test]
fn an_input_loaded_once_cuts_like_a_fresh_build() {
    let dir = tempdir("reuse");
    let ctx = Context::quiet();
    let loaded = load_input("demo:totem", &Default::default(), &ctx).unwrap();
    for slabs in ["z:2", "z:5", "x:3"] {
        let r = recipe("demo:totem", &dir.join("o"), slabs);
        let a = build(&r, &ctx).unwrap();
        let b = build_from(&r, &loaded, &ctx).unwrap();
        assert_eq!(a.cut.pieces.len(), b.cut.pieces.len(), "{slabs}");
        for (p, q) in a.cut.pieces.iter().zip(&b.cut.pieces) {
            assert_eq!(p.mesh, q.mesh, "{slabs}");
        }
        assert_eq!(a.assignments, b.assignments);
    }
}

#[test]
fn failures_are_typed() {
    let dir = tempdir("errors");
    let ctx = Context::quiet();
    let missing = recipe(
        &dir.join("nope.stl").display().to_string(),
        &dir.join("o"),
        "z:2",
    );
    let e = build(&missing, &ctx).unwrap_err();
    assert!(matches!(e, PipelineError::Read { .. }), "{e}");
    assert_eq!(e.kind(), ErrorKind::Input);
    let e = build(&recipe("demo:nosuch", &dir.join("o"), "z:2"), &ctx).unwrap_err();
    assert!(matches!(e, PipelineError::Demo { .. }), "{e}");
    let mut none = recipe("demo:cube", &dir.join("o"), "z:2");
    none.cuts.clear();
    let e = build(&none, &ctx).unwrap_err();
    assert!(matches!(e, PipelineError::NoCuttingSet), "{e}");
    assert_eq!(e.kind(), ErrorKind::Usage);
    let e = build(&recipe("demo:cube", &dir.join("o"), "z:0"), &ctx).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Usage, "{e}");
    // A plane that misses the model is about the input, not the spelling.
    let mut miss = Recipe::new("demo:cube");
    miss.cuts.push(CutEntry::new(CutKind::Plane, "z=500"));
    let e = build(&miss, &ctx).unwrap_err();
    assert!(matches!(e, PipelineError::Cut { .. }), "{e}");
}

#[test]
fn repair_steps_and_warnings_arrive_as_messages() {
    let dir = tempdir("messages");
    // An STL with every triangle twice: repair drops the duplicates and says so.
    let cube = tessera_mesh::demo::build("cube").unwrap();
    let mut doubled = cube.clone();
    doubled.append(&cube);
    let path = dir.join("doubled.stl");
    tessera_io::write_path(&path, &doubled, &Default::default()).unwrap();
    let rec = Arc::new(Record::default());
    let ctx = Context::new(rec.clone());
    let loaded = load_input(&path.display().to_string(), &Default::default(), &ctx).unwrap();
    assert_eq!(loaded.mesh.triangles.len(), cube.triangles.len());
    let msgs = rec.messages.lock().unwrap();
    assert!(
        msgs.iter()
            .any(|(l, m)| *l == Level::Info && m.starts_with("repair:") && m.contains("duplicate")),
        "{msgs:?}"
    );
}

/// The assembly sheet shows the connectors: rings in the marking colour on the caps, and the
/// pins moved out of their holes beside their pieces (so the images differ there).
#[test]
fn the_assembly_sheet_marks_connectors_and_shows_the_pins() {
    let dir = tempdir("sheet");
    let ctx = Context::quiet();
    let mut r = recipe("demo:cube?scale=2", &dir.join("o"), "z:2");
    r.connectors
        .push(tessera_connect::ConnectorSpec::parse("dowel:d=5,depth=6").unwrap());
    let prod = build(&r, &ctx).unwrap();
    assert!(prod.connectors.connectors.len() >= 2);
    let pins = prod
        .connectors
        .connectors
        .iter()
        .filter(|c| c.pin.is_some())
        .count();
    assert_eq!(prod.cut.pieces.len(), prod.connectors.cut_pieces + pins);
    let small = |connectors: bool| tessera_pipeline::PreviewOptions {
        size: (320, 240),
        connectors,
        ..tessera_pipeline::PreviewOptions::assembly(r.layout.gap)
    };
    let with = tessera_pipeline::preview(&prod, &small(true)).unwrap();
    let without = tessera_pipeline::preview(&prod, &small(false)).unwrap();
    assert_eq!((with.width, with.height), (without.width, without.height));
    let px = |img: &tessera_render::Image, i: usize| {
        let p = &img.rgba[4 * i..4 * i + 3];
        [p[0] as i32, p[1] as i32, p[2] as i32]
    };
    let n = (with.width * with.height) as usize;
    let differ = (0..n).filter(|&i| px(&with, i) != px(&without, i)).count();
    // the rings' magenta (red and blue well above green) where they differ
    let magenta = (0..n)
        .filter(|&i| px(&with, i) != px(&without, i))
        .filter(|&i| {
            let [r, g, b] = px(&with, i);
            r > g + 60 && b > g + 40
        })
        .count();
    assert!(differ > 100, "{differ} pixels differ");
    assert!(magenta > 20, "{magenta} magenta pixels");
    // without connectors in the product, asking for them changes nothing
    let plain = build(&recipe("demo:cube?scale=2", &dir.join("p"), "z:2"), &ctx).unwrap();
    let a = tessera_pipeline::preview(&plain, &small(true)).unwrap();
    let b = tessera_pipeline::preview(&plain, &small(false)).unwrap();
    assert_eq!(a.rgba, b.rgba);
}

/// The colour budget counts the colours written: pins take the colour of the piece they go
/// into, so a totem in three slabs with dowels (three colours, four pins) is within the
/// default budget of four and gets no "needs N filaments" warning.
#[test]
fn pins_do_not_count_against_the_colour_budget() {
    let dir = tempdir("budget");
    let mut r = recipe("demo:totem", &dir.join("o"), "z:3");
    r.connectors
        .push(tessera_connect::ConnectorSpec::parse("dowel").unwrap());
    let rec = Arc::new(Record::default());
    let prod = build(&r, &Context::new(rec.clone())).unwrap();
    let cut_pieces = prod.connectors.cut_pieces;
    assert!(prod.cut.pieces.len() > cut_pieces + 1, "pins were made");
    let distinct = |a: &[tessera_design::Assignment]| {
        let mut v: Vec<[u8; 3]> = a.iter().map(|a| a.rgb).collect();
        v.sort_unstable();
        v.dedup();
        v.len()
    };
    // every pin has a colour of a cut piece, so the job uses the cut pieces' colours only
    assert_eq!(
        distinct(&prod.assignments),
        distinct(&prod.assignments[..cut_pieces])
    );
    assert!(distinct(&prod.assignments) <= r.paint.color_budget().unwrap());
    let msgs = rec.messages.lock().unwrap();
    assert!(
        !msgs.iter().any(|(_, m)| m.contains("filaments")),
        "{msgs:?}"
    );
    // a budget below the colours really written still warns, with the written count
    let mut tight = r.clone();
    tight.paint.max_colors = Some(2);
    for (k, c) in [("1", "red"), ("2", "green"), ("3", "blue")] {
        tight.paint.pieces.insert(k.into(), c.into());
    }
    let rec2 = Arc::new(Record::default());
    let prod2 = build(&tight, &Context::new(rec2.clone())).unwrap();
    assert_eq!(distinct(&prod2.assignments), 3);
    let msgs2 = rec2.messages.lock().unwrap();
    let budget: Vec<&String> = msgs2
        .iter()
        .filter(|(_, m)| m.contains("filaments"))
        .map(|(_, m)| m)
        .collect();
    assert_eq!(budget.len(), 1, "{msgs2:?}");
    assert!(budget[0].contains("needs 3 filaments"), "{budget:?}");
}

/// A set some of whose planes miss the model is a cut (issue 12): the run writes its pieces
/// and `summary.json`'s warnings name the planes that missed.
#[test]
fn a_set_that_partly_misses_is_a_warning_in_the_summary() {
    let dir = tempdir("partial-miss");
    let mut r = Recipe::new("demo:cube");
    r.cuts.push(CutEntry::new(CutKind::Offsets, "z:5,500"));
    r.output.path = dir.join("cube.3mf").display().to_string();
    let out = run(
        &r,
        &RunOptions::default(),
        &Context::new(Arc::new(Record::default())),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.written.summary.pieces.len(), 2);
    assert!(out.written.summary.pieces.iter().all(|p| p.closed));
    let w = &out.written.summary.warnings;
    assert!(
        w.iter()
            .any(|w| w.contains("plane 2 of 2 meets no cross-section")),
        "{w:?}"
    );
    let json = std::fs::read_to_string(dir.join("cube.summary.json")).unwrap();
    assert!(json.contains("plane 2 of 2"), "{json}");
    // the same set entirely outside the model is still refused
    let mut r = Recipe::new("demo:cube");
    r.cuts.push(CutEntry::new(CutKind::Offsets, "z:400,500"));
    r.output.path = dir.join("cube2.3mf").display().to_string();
    let e = build(&r, &Context::new(Arc::new(Record::default()))).unwrap_err();
    assert!(matches!(e, PipelineError::Cut { .. }), "{e}");
}
