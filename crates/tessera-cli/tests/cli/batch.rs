//! `tessera batch`: shards ∪ = unsharded (byte for byte), resume after a partial run and after
//! a real kill, bad rows named, determinism across job counts, `--emit-recipe` = `tessera run`.
//! Previews are off to keep them fast.

use super::common::{stderr, stdout, tempdir, tessera};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

const RECIPE: &str = "[input]\nmesh = \"demo:vase?segments=${seg:-32}\"\n\n[[cut]]\nslabs = \"z:${bands:-3}\"\n\n[paint]\npalette = \"bauhaus\"\n\n[output]\npath = \"out/vase.3mf\"\npreview = false\n";

fn table(n: usize) -> String {
    let palettes = [
        "bauhaus",
        "earth",
        "ocean",
        "\"red,#1b3a6b,gold\"",
        "pastel",
    ];
    let mut t = String::from("name,bands,paint.palette,layout.mode\n");
    for i in 0..n {
        let mode = if i % 4 == 3 { "exploded" } else { "" };
        t.push_str(&format!(
            "v{i:02},{},{},{mode}\n",
            2 + i % 4,
            palettes[i % palettes.len()]
        ));
    }
    t
}

fn setup(name: &str, rows: usize) -> std::path::PathBuf {
    let d = tempdir(name);
    std::fs::write(d.join("vase.toml"), RECIPE).unwrap();
    std::fs::write(d.join("v.csv"), table(rows)).unwrap();
    d
}

fn p(d: &Path, f: &str) -> String {
    d.join(f).display().to_string()
}

/// Every variant file under `out` (not the manifests), path → bytes.
fn outputs(out: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut m = BTreeMap::new();
    for e in std::fs::read_dir(out).unwrap() {
        let e = e.unwrap();
        if !e.file_type().unwrap().is_dir() {
            continue;
        }
        for f in std::fs::read_dir(e.path()).unwrap() {
            let f = f.unwrap();
            let name = format!(
                "{}/{}",
                e.file_name().to_string_lossy(),
                f.file_name().to_string_lossy()
            );
            m.insert(name, std::fs::read(f.path()).unwrap());
        }
    }
    m
}

fn report(o: &std::process::Output) -> serde_json::Value {
    serde_json::from_str(&stdout(o)).unwrap_or_else(|e| {
        panic!("{e}: {}\n{}", stdout(o), stderr(o));
    })
}

/// `tessera batch D/vase.toml D/v.csv -o D/out EXTRA...`.
fn run_batch(d: &Path, extra: &[&str]) -> std::process::Output {
    let (recipe, table, out) = (p(d, "vase.toml"), p(d, "v.csv"), p(d, "out"));
    let mut args = vec!["batch", recipe.as_str(), table.as_str(), "-o", out.as_str()];
    args.extend_from_slice(extra);
    tessera(&args)
}

#[test]
fn shards_union_is_the_unsharded_run_byte_for_byte() {
    let d = setup("batch-shards", 11);
    let whole = tessera(&[
        "batch",
        &p(&d, "vase.toml"),
        &p(&d, "v.csv"),
        "-o",
        &p(&d, "whole"),
        "--jobs",
        "2",
        "--json",
    ]);
    assert!(whole.status.success(), "{}", stderr(&whole));
    assert_eq!(report(&whole)["ok"], 11);
    for i in 1..=3 {
        let o = tessera(&[
            "batch",
            &p(&d, "vase.toml"),
            &p(&d, "v.csv"),
            "-o",
            &p(&d, "sharded"),
            "--shard",
            &format!("{i}/3"),
            "--jobs",
            "1",
            "--json",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(report(&o)["selected"], if i < 3 { 4 } else { 3 });
        assert!(d
            .join(format!("sharded/manifest-shard-{i}-of-3.jsonl"))
            .is_file());
    }
    let a = outputs(&d.join("whole"));
    let b = outputs(&d.join("sharded"));
    assert_eq!(a.len(), 22, "a 3MF and its summary per variant");
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (k, v) in &a {
        assert!(
            b[k] == *v,
            "{k} differs between the sharded and the unsharded run"
        );
    }
    let m = tessera(&["batch", "merge", &p(&d, "sharded"), "--json"]);
    assert!(m.status.success(), "{}", stderr(&m));
    let r = report(&m);
    assert_eq!(
        (r["ok"].as_u64(), r["total"].as_u64()),
        (Some(11), Some(11))
    );
    assert_eq!(r["manifests"].as_array().unwrap().len(), 3);
    let merged = std::fs::read_to_string(d.join("sharded/merged.jsonl")).unwrap();
    assert_eq!(merged.lines().count(), 11);
}

#[test]
fn merge_reports_missing_and_failed() {
    let d = setup("batch-merge", 6);
    let mut csv = table(6);
    csv.push_str("broken,zero,,\n");
    std::fs::write(d.join("v.csv"), csv).unwrap();
    // The broken row 7 (position 6) is in shard 1 of 2: that shard fails, shard 2 does not.
    let o = run_batch(&d, &["--shard", "1/2"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let o = run_batch(&d, &["--shard", "2/2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let m = tessera(&["batch", "merge", &p(&d, "out"), "--json"]);
    assert!(!m.status.success());
    let r = report(&m);
    assert_eq!(r["missing"].as_array().unwrap().len(), 0);
    assert_eq!(r["failed"][0]["name"], "broken");
    // A third of the variants never ran: merge names them.
    let d2 = setup("batch-merge-missing", 6);
    let o = run_batch(&d2, &["--shard", "1/3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let m = tessera(&["batch", "merge", &p(&d2, "out"), "--json"]);
    assert!(!m.status.success());
    let r = report(&m);
    assert_eq!(r["ok"], 2);
    let missing: Vec<&str> = r["missing"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x[0].as_str().unwrap())
        .collect();
    assert_eq!(missing, ["v01", "v02", "v04", "v05"]);
    assert!(
        stderr(&m).contains("missing: v01 (row 2)"),
        "{}",
        stderr(&m)
    );
}

#[test]
fn job_counts_give_the_same_bytes() {
    let d = setup("batch-jobs", 8);
    for (jobs, out) in [("1", "j1"), ("2", "j2")] {
        let o = tessera(&[
            "batch",
            &p(&d, "vase.toml"),
            &p(&d, "v.csv"),
            "-o",
            &p(&d, out),
            "--jobs",
            jobs,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(outputs(&d.join("j1")), outputs(&d.join("j2")));
}

#[test]
fn a_rerun_runs_only_what_is_missing_or_changed() {
    let d = setup("batch-resume", 9);
    // A first run over the first five rows only (as if killed after five variants).
    std::fs::write(d.join("first.csv"), table(5)).unwrap();
    let args = |csv: &str, extra: &[&str]| {
        let mut a: Vec<String> = [
            "batch",
            &p(&d, "vase.toml"),
            &p(&d, csv),
            "-o",
            &p(&d, "out"),
            "--json",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let run = |a: Vec<String>| {
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = tessera(&refs);
        assert!(o.status.success(), "{}", stderr(&o));
        report(&o)
    };
    let r = run(args("first.csv", &[]));
    assert_eq!(r["ok"], 5);
    let r = run(args("v.csv", &[]));
    assert_eq!(
        (r["ok"].as_u64(), r["skipped"].as_u64()),
        (Some(4), Some(5))
    );
    let r = run(args("v.csv", &[]));
    assert_eq!(
        (r["ok"].as_u64(), r["skipped"].as_u64()),
        (Some(0), Some(9))
    );
    // A damaged output is made again, and only that variant.
    let f = d.join("out/v03/vase.3mf");
    let good = std::fs::read(&f).unwrap();
    std::fs::write(&f, b"torn").unwrap();
    let r = run(args("v.csv", &[]));
    assert_eq!(
        (r["ok"].as_u64(), r["skipped"].as_u64()),
        (Some(1), Some(8))
    );
    assert_eq!(std::fs::read(&f).unwrap(), good);
    // A changed row is made again.
    let changed = table(9).replace("v04,2,", "v04,5,");
    std::fs::write(d.join("v.csv"), changed).unwrap();
    let r = run(args("v.csv", &[]));
    assert_eq!(
        (r["ok"].as_u64(), r["skipped"].as_u64()),
        (Some(1), Some(8))
    );
    // --force makes everything again.
    let r = run(args("v.csv", &["--force"]));
    assert_eq!(
        (r["ok"].as_u64(), r["skipped"].as_u64()),
        (Some(9), Some(0))
    );
}

#[test]
fn a_killed_run_resumes_where_it_stopped() {
    let d = setup("batch-kill", 24);
    // Heavier variants so the kill lands mid-run.
    let csv: String = table(24)
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                l.replace("name,", "name,seg,")
            } else {
                let (n, rest) = l.split_once(',').unwrap();
                format!("{n},256,{rest}")
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(d.join("v.csv"), csv + "\n").unwrap();
    let out = d.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["batch", &p(&d, "vase.toml"), &p(&d, "v.csv"), "-o"])
        .arg(&out)
        .args(["--jobs", "1", "--quiet"])
        .spawn()
        .unwrap();
    let manifest = out.join("manifest.jsonl");
    let t = std::time::Instant::now();
    loop {
        let n = std::fs::read_to_string(&manifest)
            .map(|s| s.lines().count())
            .unwrap_or(0);
        if n >= 3 || t.elapsed().as_secs() > 60 {
            break;
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let _ = child.kill(); // SIGKILL
    let status = child.wait().unwrap();
    let done_before = std::fs::read_to_string(&manifest)
        .unwrap()
        .lines()
        .filter(|l| l.contains("\"status\":\"ok\""))
        .count();
    let killed = !status.success();
    let o = run_batch(&d, &["--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = report(&o);
    let (ok, skipped) = (r["ok"].as_u64().unwrap(), r["skipped"].as_u64().unwrap());
    assert_eq!(ok + skipped, 24);
    assert!(
        skipped as usize >= done_before.min(24) && skipped >= 3,
        "{r}"
    );
    if killed {
        assert!(
            ok > 0,
            "the kill landed mid-run, so some variants were left: {r}"
        );
    }
    // The result is the same as one uninterrupted run.
    let o = tessera(&[
        "batch",
        &p(&d, "vase.toml"),
        &p(&d, "v.csv"),
        "-o",
        &p(&d, "clean"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let a = outputs(&d.join("out"));
    let b = outputs(&d.join("clean"));
    let visible: BTreeMap<_, _> = a.into_iter().filter(|(k, _)| !k.contains("/.")).collect();
    assert_eq!(visible, b);
}

#[test]
fn bad_rows_are_named_and_the_others_run() {
    let d = setup("batch-bad", 0);
    let csv = "name,bands,paint.palette,layout.mode,paint.pallete,input.mesh,seg\n\
               good,3,,,,,\n\
               unknown,3,,,earth,,\n\
               badvalue,3,,explode,,,\n\
               badparam,many,,,,,\n\
               missing,3,,,,models/none.stl,\n\
               quoted,3,,,,,\"3\"\"2\"\n\
               good2,4,ocean,,,,\n";
    std::fs::write(d.join("v.csv"), csv).unwrap();
    std::fs::write(d.join("missing.jsonl"), "{\"name\": \"x\"}\n").unwrap();
    std::fs::write(
        d.join("strict.toml"),
        "[input]\nmesh = \"demo:vase?segments=32\"\n[[cut]]\nslabs = \"z:${bands}\"\n[output]\npreview = false\n",
    )
    .unwrap();
    let o = run_batch(&d, &["--json"]);
    assert_eq!(o.status.code(), Some(1), "a failed variant fails the run");
    let err = stderr(&o);
    for needle in [
        "row 2, column `paint.pallete`: unknown key",
        "paint.palette",
        "row 3, column `layout.mode` = \"explode\"",
        "`assembled`, `exploded`, `plates`",
        "row 4, column `bands` = \"many\"",
        "row 5, column `input.mesh`: the mesh file",
        "none.stl does not exist",
        "row 6, column `seg`",
    ] {
        assert!(err.contains(needle), "{needle:?} not in:\n{err}");
    }
    let r = report(&o);
    assert_eq!(r["ok"], 2);
    let kinds: Vec<(&str, &str)> = r["failed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["name"].as_str().unwrap(),
                f["error_kind"].as_str().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        kinds,
        [
            ("unknown", "unknown-key"),
            ("badvalue", "bad-value"),
            ("badparam", "bad-value"),
            ("missing", "missing-mesh"),
            ("quoted", "bad-value"),
        ]
    );
    assert!(d.join("out/good/vase.3mf").is_file() && d.join("out/good2/vase.3mf").is_file());
    let o = tessera(&[
        "batch",
        &p(&d, "strict.toml"),
        &p(&d, "missing.jsonl"),
        "-o",
        &p(&d, "out2"),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("row 1: the recipe uses ${bands} but the row gives no `bands` column"),
        "{}",
        stderr(&o)
    );
    // A table-level problem (a duplicate name) refuses the run before anything runs.
    std::fs::write(d.join("dup.csv"), "name\nAnna\nanna\n").unwrap();
    let o = tessera(&[
        "batch",
        &p(&d, "vase.toml"),
        &p(&d, "dup.csv"),
        "-o",
        &p(&d, "out3"),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("row 2: the name 'anna' is already the name of row 1"));
    assert!(!d.join("out3").exists());
}

#[test]
fn emit_recipe_runs_to_the_same_bytes() {
    let d = setup("batch-emit", 4);
    let o = run_batch(&d, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in ["v00", "v03"] {
        let e = tessera(&[
            "batch",
            "--emit-recipe",
            name,
            &p(&d, "vase.toml"),
            &p(&d, "v.csv"),
            "-o",
            &p(&d, "again"),
        ]);
        assert!(e.status.success(), "{}", stderr(&e));
        let file = d.join(format!("{name}.toml"));
        std::fs::write(&file, stdout(&e)).unwrap();
        let r = tessera(&["run", &file.display().to_string()]);
        assert!(r.status.success(), "{}", stderr(&r));
        for f in ["vase.3mf", "vase.summary.json"] {
            assert_eq!(
                std::fs::read(d.join(format!("out/{name}/{f}"))).unwrap(),
                std::fs::read(d.join(format!("again/{name}/{f}"))).unwrap(),
                "{name}/{f}"
            );
        }
    }
    let e = tessera(&[
        "batch",
        "--emit-recipe",
        "nobody",
        &p(&d, "vase.toml"),
        &p(&d, "v.csv"),
    ]);
    assert_eq!(e.status.code(), Some(1));
    assert!(stderr(&e).contains("no variant named 'nobody'"));
}

#[test]
fn shards_come_from_slurm_and_kubernetes() {
    let d = setup("batch-env", 5);
    let run = |envs: &[(&str, &str)], extra: &[&str]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_tessera"));
        c.args([
            "batch",
            &p(&d, "vase.toml"),
            &p(&d, "v.csv"),
            "-o",
            &p(&d, "out"),
            "--json",
        ])
        .args(extra);
        for k in [
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_MIN",
            "SLURM_ARRAY_TASK_COUNT",
            "SLURM_ARRAY_TASK_STEP",
            "JOB_COMPLETION_INDEX",
        ] {
            c.env_remove(k);
        }
        c.envs(envs.iter().copied());
        c.output().unwrap()
    };
    // Slurm arrays may start at 1: task 2 of --array=1-2 is the second shard.
    let o = run(
        &[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(report(&o)["selected"], 2);
    assert!(d.join("out/manifest-shard-2-of-2.jsonl").is_file());
    assert!(d.join("out/v01").is_dir() && !d.join("out/v00").exists());
    let o = run(&[("JOB_COMPLETION_INDEX", "0")], &["--shards", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(report(&o)["selected"], 3);
    assert!(d.join("out/manifest-shard-1-of-2.jsonl").is_file());
    let o = run(&[("JOB_COMPLETION_INDEX", "0")], &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--shards"), "{}", stderr(&o));
    let m = tessera(&["batch", "merge", &p(&d, "out")]);
    assert!(m.status.success(), "{}", stderr(&m));
}
