//! The gradient and explicit paint rules from the command line (`--gradient`, `--color`),
//! the defaults and choices `--help` states, and progress inside a long cut.

use super::common::*;

fn summary(args: &[&str]) -> serde_json::Value {
    let o = tessera(args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).expect("summary JSON")
}

fn hexes(s: &serde_json::Value) -> Vec<String> {
    s["pieces"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["color_hex"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn gradient_runs_through_its_stops_bottom_to_top() {
    let dir = tempdir("gradient");
    let out = dir.join("g").display().to_string();
    let s = summary(&[
        "-q",
        "cut",
        "demo:cube",
        "--slabs",
        "z:5",
        "--gradient",
        "z:#ff0000,#ffffff,#0000ff",
        "--no-preview",
        "--json",
        "-o",
        &out,
    ]);
    // Slabs are numbered bottom to top: red, half way to white, white, half way to blue, blue.
    assert_eq!(
        hexes(&s),
        ["#ff0000", "#ff8080", "#ffffff", "#8080ff", "#0000ff"]
    );
    // Reversed axis, two stops.
    let s = summary(&[
        "-q",
        "cut",
        "demo:cube",
        "--slabs",
        "z:3",
        "--gradient",
        "-z:#000000,#ffffff",
        "--no-preview",
        "--json",
        "-o",
        &out,
    ]);
    assert_eq!(hexes(&s), ["#ffffff", "#808080", "#000000"]);
}

#[test]
fn color_gives_pieces_their_colours_and_explicit_needs_them_all() {
    let dir = tempdir("color");
    let out = dir.join("c").display().to_string();
    let s = summary(&[
        "-q",
        "cut",
        "demo:cube",
        "--slabs",
        "z:4",
        "--color",
        "1=#ff0000",
        "--color",
        "4=#00ff00",
        "--no-preview",
        "--json",
        "-o",
        &out,
    ]);
    let h = hexes(&s);
    assert_eq!((h[0].as_str(), h[3].as_str()), ("#ff0000", "#00ff00"));
    // explicit: every piece from --color (a range too)
    let s = summary(&[
        "-q",
        "cut",
        "demo:cube",
        "--slabs",
        "z:4",
        "--rule",
        "explicit",
        "--color",
        "1-3=#123456",
        "--color",
        "4=#abcdef",
        "--no-preview",
        "--json",
        "-o",
        &out,
    ]);
    assert_eq!(hexes(&s), ["#123456", "#123456", "#123456", "#abcdef"]);
    let o = tessera(&[
        "cut",
        "demo:cube",
        "--slabs",
        "z:4",
        "--rule",
        "explicit",
        "--color",
        "1=red",
        "--no-preview",
        "-o",
        &out,
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("2, 3, 4") && e.contains("--color"), "{e}");
}

#[test]
fn bad_gradient_and_color_spellings_are_usage_errors() {
    for (flag, value, needle) in [
        ("--gradient", "red,blue", "AXIS:COLOUR"),
        ("--gradient", "w:red,blue", "unknown axis 'w'"),
        ("--gradient", "z:red", "two or more colours"),
        ("--color", "0=red", "from 1"),
        ("--color", "red", "PIECE=COLOUR"),
        ("--color", "3-1=red", "PIECE=COLOUR"),
    ] {
        let o = tessera(&[
            "cut",
            "demo:cube",
            "--slabs",
            "z:2",
            flag,
            value,
            "-o",
            "/tmp/never-written",
        ]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}");
        let e = stderr(&o);
        assert!(e.contains(&format!("{flag} {value}")), "{e}");
        assert!(e.contains(needle), "{e}");
    }
    let o = tessera(&[
        "cut",
        "demo:cube",
        "--slabs",
        "z:2",
        "--rule",
        "gradient",
        "-o",
        "/tmp/never-written",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--gradient z:"), "{}", stderr(&o));
    let o = tessera(&[
        "cut",
        "demo:cube",
        "--slabs",
        "z:2",
        "--rule",
        "cycle",
        "--gradient",
        "z:red,blue",
        "-o",
        "/tmp/never-written",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("disagree"), "{}", stderr(&o));
}

#[test]
fn help_states_defaults_and_choices() {
    let o = tessera(&["cut", "--help"]);
    let h = stdout(&o);
    // each option's own entry: from its name to the next option
    let entry = |opt: &str| -> String {
        let i = h
            .find(&format!("      {opt} "))
            .unwrap_or_else(|| panic!("{opt} in\n{h}"));
        let rest = &h[i + 6..];
        let end = rest[2..].find("\n      --").map_or(rest.len(), |j| j + 2);
        rest[..end].to_string()
    };
    let rule = entry("--rule");
    assert!(rule.contains("[default: cycle"), "{rule}");
    assert!(
        rule.contains("possible values: cycle, neighbors-differ, gradient, explicit"),
        "{rule}"
    );
    assert!(
        rule.contains("--gradient") && rule.contains("--color"),
        "{rule}"
    );
    let layout = entry("--layout");
    assert!(layout.contains("[default: assembled]"), "{layout}");
    assert!(layout.contains("assembled, exploded, plates"), "{layout}");
    let slicer = entry("--slicer");
    assert!(slicer.contains("[default: none"), "{slicer}");
    assert!(
        slicer.contains("prusa, bambu, orca, cura, generic"),
        "{slicer}"
    );
    let flavor = entry("--flavor");
    assert!(flavor.contains("[default: universal]"), "{flavor}");
    let fill = entry("--fill-holes");
    assert!(fill.contains("every") && fill.contains("hole"), "{fill}");
    assert!(entry("--gradient").contains("z:red,blue"));
    assert!(entry("--color").contains("3=red"));
}

#[test]
fn a_long_cut_reports_its_count_when_piped_and_nothing_when_quiet() {
    let dir = tempdir("progress");
    let out = dir.join("p").display().to_string();
    let args = [
        "cut",
        "demo:torus",
        "--slabs",
        "z:40",
        "--no-preview",
        "-o",
        &out,
    ];
    let o = tessera(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    // one line for the cut's count, when it is done (stderr is a pipe here)
    assert_eq!(e.matches("cutting 39/39").count(), 1, "{e}");
    let mut quiet = vec!["-q"];
    quiet.extend_from_slice(&args);
    let o = tessera(&quiet);
    assert!(o.status.success());
    assert_eq!(stderr(&o), "");
}
