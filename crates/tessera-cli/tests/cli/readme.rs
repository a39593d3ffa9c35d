//! The README's commands run, and say what they do: every `cargo run --release -- …` line of
//! its shell blocks runs with the built binary (outputs redirected to a temporary folder),
//! and the rings example makes the pieces its comment promises.

use super::common::*;
use std::path::Path;

/// The README's commands (continuation lines joined), without the `cargo run --release --`.
fn readme_commands() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("README.md")).unwrap();
    let mut out = Vec::new();
    let mut in_sh = false;
    let mut pending: Option<String> = None;
    for line in text.lines() {
        if line.starts_with("```") {
            in_sh = !in_sh && line.trim() == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        let line = line.split(" #").next().unwrap_or("").trim_end();
        let line = match pending.take() {
            Some(p) => format!("{p} {}", line.trim()),
            None => match line.strip_prefix("cargo run --release -- ") {
                Some(c) => c.to_string(),
                None => continue,
            },
        };
        match line.strip_suffix('\\') {
            Some(l) => pending = Some(l.trim_end().to_string()),
            None => out.push(line),
        }
    }
    out
}

/// Splits a command line as a POSIX shell would for the README's commands: words separated by
/// blanks, `"..."` and `'...'` quoting (the quotes removed).
fn shell_words(line: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut word: Option<String> = None;
    let mut quote: Option<char> = None;
    for ch in line.chars() {
        match (quote, ch) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => word.get_or_insert_with(String::new).push(c),
            (None, '"' | '\'') => {
                quote = Some(ch);
                word.get_or_insert_with(String::new);
            }
            (None, c) if c.is_whitespace() => words.extend(word.take()),
            (None, c) => word.get_or_insert_with(String::new).push(c),
        }
    }
    words.extend(word);
    words
}

#[test]
fn shell_words_split_like_a_shell() {
    assert_eq!(
        shell_words(r#"cut demo:vase --hollow "voronoi:keep=z<5" -o 'a b.3mf'"#),
        [
            "cut",
            "demo:vase",
            "--hollow",
            "voronoi:keep=z<5",
            "-o",
            "a b.3mf"
        ]
    );
    assert_eq!(shell_words("  run  x.toml "), ["run", "x.toml"]);
}

#[test]
fn readme_commands_run() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = tempdir("readme");
    let out = dir.display().to_string();
    let cmds = readme_commands();
    assert!(cmds.len() >= 10, "{cmds:?}");
    let mut ran = 0;
    for c in &cmds {
        // `serve` does not end by itself.
        if c.starts_with("serve") {
            continue;
        }
        let mut args: Vec<String> = shell_words(c)
            .into_iter()
            .map(|a| {
                a.replace("examples/out/", &format!("{out}/"))
                    // a placeholder for the user's own large model
                    .replace("big.stl", "demo:vase")
            })
            .collect();
        if args[0] == "run" {
            // the recipe's own output path would land in the repository
            args.extend(["-o".to_string(), format!("{out}/run-{ran}.3mf")]);
        }
        args.push("--quiet".to_string());
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_tessera"))
            .current_dir(&root)
            .args(&args)
            .output()
            .unwrap();
        if c.starts_with("batch merge") {
            // README: after one shard of four, merge names the missing variants, exit 1
            assert_eq!(o.status.code(), Some(1), "README: {c}\n{}", stderr(&o));
            assert!(
                stderr(&o).contains("missing"),
                "README: {c}\n{}",
                stderr(&o)
            );
        } else {
            assert!(o.status.success(), "README: {c}\n{}", stderr(&o));
        }
        ran += 1;
    }
    assert!(ran >= 10);
}

#[test]
fn the_rings_example_makes_the_pieces_its_comment_says() {
    let cmds = readme_commands();
    let rings = cmds
        .iter()
        .find(|c| c.contains("rings"))
        .expect("the rings example");
    assert!(
        rings.starts_with("cut demo:vase --shells cylinder:z:2 --slabs z:3"),
        "{rings}"
    );
    let dir = tempdir("readme-rings");
    let o = tessera(&[
        "-q",
        "cut",
        "demo:vase",
        "--shells",
        "cylinder:z:2",
        "--slabs",
        "z:3",
        "--no-preview",
        "--json",
        "-o",
        &dir.join("rings.3mf").display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    // README: "6 pieces, not 9 — the hollow vase's thin wall and solid base leave three
    // ring/band cells empty"
    assert_eq!(s["pieces"].as_array().unwrap().len(), 6);
}
