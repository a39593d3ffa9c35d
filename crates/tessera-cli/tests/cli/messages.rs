//! Messages in the user's own terms: said once, in the option's spelling, numbered from 1;
//! options that cannot change the job are warned about; a folder may have a dot in its name.

use super::common::*;

#[test]
fn a_bad_cutting_set_is_named_once_in_its_own_spelling() {
    let o = tessera(&[
        "cut",
        "demo:vase",
        "--slabs",
        "z:0",
        "-o",
        "/tmp/never-written",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert_eq!(e.matches("slab count").count(), 1, "{e}");
    assert!(e.contains("--slabs z:0"), "{e}");
    assert!(!e.contains("cut[1]"), "{e}");
}

#[test]
fn sets_and_planes_are_numbered_from_one() {
    let dir = tempdir("miss-numbers").join("out");
    let o = tessera(&[
        "cut",
        "demo:cube",
        "--plane",
        "z=50",
        "-o",
        &dir.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("cutting set 1 misses"), "{e}");
    assert!(e.contains("plane 1 of 1 meets"), "{e}");
}

#[test]
fn options_without_effect_are_warnings() {
    let dir = tempdir("no-effect");
    for (extra, needle) in [
        (vec!["--gap", "5"], "--gap"),
        (vec!["--bed", "200,200,200"], "--bed"),
    ] {
        let out = dir.join("v.3mf").display().to_string();
        let mut args = vec![
            "cut",
            "demo:vase",
            "--slabs",
            "z:2",
            "--no-preview",
            "-o",
            &out,
        ];
        args.extend_from_slice(&extra);
        let o = tessera(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("warning") && e.contains(needle),
            "{extra:?}: {e}"
        );
    }
    let folder = dir.join("pieces").display().to_string();
    let o = tessera(&[
        "cut",
        "demo:vase",
        "--slabs",
        "z:2",
        "--no-preview",
        "--flavor",
        "prusa",
        "-o",
        &folder,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("--flavor"), "{}", stderr(&o));
}

#[test]
fn an_output_with_an_unknown_extension_is_a_folder() {
    let dir = tempdir("dotted").join("run.v2");
    let o = tessera(&[
        "cut",
        "demo:vase",
        "--slabs",
        "z:2",
        "--no-preview",
        "--quiet",
        "-o",
        &dir.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("piece-001.stl").is_file());
    assert!(dir.join("summary.json").is_file());
    // A picture's extension is still refused as an output for pieces.
    let o = tessera(&["cut", "demo:vase", "--slabs", "z:2", "-o", "/tmp/never.png"]);
    assert_eq!(o.status.code(), Some(2));
}
