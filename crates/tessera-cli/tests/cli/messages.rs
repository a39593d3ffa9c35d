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
    assert!(e.contains("cutting set 1 (--plane z=50) misses"), "{e}");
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

/// Recipe spellings a command-line user must never see.
const RECIPE_TERMS: [&str; 9] = [
    "cut_options",
    "layout.",
    "paint.",
    "output.",
    "[[",
    "[paint",
    "allow_open",
    "fit_bed",
    "rule = ",
];

#[test]
fn cut_errors_speak_in_options_not_recipe_keys() {
    let dir = tempdir("cli-terms");
    let out = dir.join("o").display().to_string();
    for (extra, needle) in [
        (
            vec!["--cylinder", "z:r=5", "--chord-tolerance", "0"],
            "--chord-tolerance 0",
        ),
        (vec!["--layout", "exploded", "--gap", "-5"], "--gap -5"),
        (vec!["--density", "-1"], "--density -1"),
        (
            vec!["--layout", "plates", "--bed", "10,10,10"],
            "--bed 10,10,10",
        ),
        (vec!["--layout", "plates", "--bed", "20,20,20"], "--fit-bed"),
        (vec!["--rule", "explicit"], "--color N=COLOUR"),
        (vec!["--color", "2=bleu"], "--color 2=bleu"),
        (vec!["--color", "1-2=bleu"], "--color 1-2=bleu"),
        (vec!["--color", "9=red"], "there is no piece 9"),
        (vec!["--gradient", "z:red,bleu"], "--gradient z:red,bleu"),
        (vec!["--palette", "nope"], "--palette nope"),
        (
            vec!["--rule", "neighbors-differ", "--palette", "red"],
            "--palette",
        ),
    ] {
        let mut args = vec![
            "cut",
            "demo:cube",
            "--slabs",
            "z:3",
            "--no-preview",
            "-o",
            &out,
        ];
        args.extend_from_slice(&extra);
        let o = tessera(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(needle), "{extra:?}: {e}");
        for t in RECIPE_TERMS {
            assert!(!e.contains(t), "{extra:?} shows the recipe term {t}: {e}");
        }
        // said once: one error line, no "caused by" repeating it
        assert_eq!(e.matches("tessera: error:").count(), 1, "{e}");
        assert!(!e.contains("caused by"), "{e}");
    }
}

#[test]
fn a_miss_names_the_option_and_the_way_out() {
    let dir = tempdir("cli-miss").join("out");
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
    assert!(
        e.contains("(--plane z=50)") && e.contains("--allow-miss"),
        "{e}"
    );
    // the diagnosis and the way out on separate lines
    assert!(e.contains("\n  --allow-miss"), "{e}");
}

#[test]
#[cfg_attr(
    tessera_missing_corpus,
    ignore = "needs ../shared/corpus beside the repo (see tools/probe)"
)]
fn an_open_mesh_is_diagnosed_on_several_lines_in_option_terms() {
    let f = corpus().join("teapot.stl").display().to_string();
    let dir = tempdir("cli-open").join("out");
    // repair fills the teapot's holes by default: keep them open to see the diagnosis
    let o = tessera(&[
        "cut",
        &f,
        "--fill-holes",
        "0",
        "--plane",
        "z=2",
        "-o",
        &dir.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    let lines: Vec<&str> = e
        .lines()
        .skip_while(|l| !l.starts_with("tessera: error"))
        .collect();
    assert!(lines.len() >= 3, "{e}");
    assert!(lines.iter().skip(1).all(|l| l.starts_with("  ")), "{e}");
    assert!(
        e.contains("--allow-open") && e.contains("--weld-tolerance"),
        "{e}"
    );
    for t in RECIPE_TERMS {
        assert!(!e.contains(t), "shows the recipe term {t}: {e}");
    }
    // coordinates rounded: no float noise such as 23.000200000000003 or -3.39e-7
    let noisy = e
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
        .any(|w| w.contains("e-") || w.split('.').nth(1).is_some_and(|d| d.len() > 6));
    assert!(!noisy, "{e}");
}

#[test]
fn warnings_number_sets_from_one() {
    let dir = tempdir("warn-numbers").join("out");
    let o = tessera(&[
        "cut",
        "demo:cube",
        "--fit-bed",
        "500,500,500",
        "--slabs",
        "z:2",
        "--no-preview",
        "-o",
        &dir.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("cutting set 1: the model already fits"), "{e}");
    assert!(!e.contains("cutting set 0"), "{e}");
}
