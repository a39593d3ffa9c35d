//! Files that neither collide nor go stale: side files named after a file output, and a
//! re-run into a folder removing exactly what the previous run listed and did not write again.

use super::common::*;

fn cut(args: &[&str]) {
    let mut all = vec!["cut"];
    all.extend_from_slice(args);
    all.push("--quiet");
    let o = tessera(&all);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
}

fn names(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

#[test]
fn two_outputs_in_one_folder_keep_their_own_side_files() {
    let dir = tempdir("side-files");
    let totem = dir.join("totem.3mf").display().to_string();
    let vase = dir.join("vase.3mf").display().to_string();
    cut(&["demo:totem", "--slabs", "z:2", "-o", &totem]);
    cut(&["demo:vase", "--slabs", "z:3", "-o", &vase]);
    assert_eq!(
        names(&dir),
        [
            "totem.3mf",
            "totem.assembly.png",
            "totem.preview.png",
            "totem.summary.json",
            "vase.3mf",
            "vase.assembly.png",
            "vase.preview.png",
            "vase.summary.json",
        ]
    );
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("totem.summary.json")).unwrap())
            .unwrap();
    assert_eq!(t["pieces"].as_array().unwrap().len(), 2);
    assert_eq!(t["output"]["files"].as_array().unwrap().len(), 4);
}

#[test]
fn re_cutting_into_a_folder_removes_only_the_previous_runs_files() {
    let dir = tempdir("stale");
    let out = dir.join("out");
    let o = out.display().to_string();
    cut(&["demo:vase", "--slabs", "z:5", "--no-preview", "-o", &o]);
    let mine = out.join("notes.txt");
    std::fs::write(&mine, "my own file").unwrap();
    cut(&["demo:vase", "--slabs", "z:2", "--no-preview", "-o", &o]);
    assert_eq!(
        names(&out),
        [
            "notes.txt",
            "piece-001.stl",
            "piece-002.stl",
            "summary.json"
        ]
    );
    // Colour names in the file names replace the plain ones instead of joining them.
    cut(&[
        "demo:vase",
        "--slabs",
        "z:2",
        "--palette",
        "bauhaus",
        "-o",
        &o,
    ]);
    let now = names(&out);
    assert!(!now.contains(&"piece-001.stl".to_string()), "{now:?}");
    assert_eq!(
        now.iter().filter(|n| n.starts_with("piece-")).count(),
        2,
        "{now:?}"
    );
    assert!(now.contains(&"preview.png".to_string()), "{now:?}");
    assert_eq!(std::fs::read_to_string(&mine).unwrap(), "my own file");
    // A summary that lists a path outside the folder is not followed.
    let outside = dir.join("keep.stl");
    std::fs::write(&outside, "x").unwrap();
    let summary = out.join("summary.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    v["output"]["files"]
        .as_array_mut()
        .unwrap()
        .push("../keep.stl".into());
    std::fs::write(&summary, v.to_string()).unwrap();
    cut(&["demo:vase", "--slabs", "z:2", "--no-preview", "-o", &o]);
    assert!(outside.exists());
}

/// `--save-recipe` writes paths relative to the recipe's folder: the folder of recipe, mesh
/// and outputs can be moved or shared, and `tessera run` from anywhere does the same job.
#[test]
fn a_saved_recipe_is_relative_to_its_folder_and_runs_anywhere() {
    let base = tempdir("save-recipe-rel");
    let job = base.join("job");
    std::fs::create_dir_all(job.join("meshes")).unwrap();
    // a mesh file of our own: the demo cube written as STL
    let mesh = job.join("meshes/cube.stl");
    let o = tessera(&[
        "-q",
        "repair",
        "demo:cube",
        "-o",
        &mesh.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_tessera"))
        .current_dir(&job)
        .args([
            "-q",
            "cut",
            "meshes/cube.stl",
            "--slabs",
            "z:3",
            "--gradient",
            "z:red,white,blue",
            "--color",
            "2=#00ff00",
            "--no-preview",
            "--json",
            "-o",
            "out/first",
            "--save-recipe",
            "recipes/cube.toml",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let first: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let text = std::fs::read_to_string(job.join("recipes/cube.toml")).unwrap();
    assert!(text.contains("mesh = \"../meshes/cube.stl\""), "{text}");
    assert!(text.contains("path = \"../out/first\""), "{text}");
    assert!(!text.contains(&base.display().to_string()), "{text}");
    assert!(!text.contains("\n\n\n"), "doubled blank lines:\n{text}");
    // move the whole folder, run from elsewhere
    let moved = base.join("moved");
    std::fs::rename(&job, &moved).unwrap();
    let o = tessera(&[
        "-q",
        "run",
        &moved.join("recipes/cube.toml").display().to_string(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let second: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(first["pieces"].as_array().unwrap().len(), 3);
    for (a, b) in first["pieces"]
        .as_array()
        .unwrap()
        .iter()
        .zip(second["pieces"].as_array().unwrap())
    {
        assert_eq!(a["color_hex"], b["color_hex"]);
        assert_eq!(a["volume"], b["volume"]);
    }
    assert!(moved.join("out/first/summary.json").exists());
}
