//! Every command-line value may start with '-': coordinates, offsets, angles, radii centres
//! (issue: `--plane -12.5,0,0:1,0,0` was rejected as an unknown argument).

use super::common::*;

/// `demo:sphere` is centred at (0, 0, 25) with radius 25: each value below starts with '-'
/// and still meets the model, so the cut must succeed.
#[test]
fn values_starting_with_a_minus_are_values() {
    let cases: &[(&str, &str)] = &[
        ("--plane", "-12.5,0,0:1,0,0"),
        ("--plane", "0,0,10:-0.2,0.3,1"),
        ("--slabs", "-1,0,1:3"),
        ("--spacing", "z:10@-2.5"),
        ("--spacing", "-0,0,1:10"),
        ("--offsets", "x:-10,5"),
        ("--radial", "-1,0,0:z:3"),
        ("--radial", "z:4@-30"),
        ("--grid", "x:2,y:2"),
        ("--cylinder", "-5,0,0:z:r=10"),
        ("--sphere", "-5,0,20:r=10"),
        ("--wave", "z:amplitude=2,wavelength=20,phase=-45"),
    ];
    for (i, (opt, value)) in cases.iter().enumerate() {
        let dir = tempdir(&format!("hyphen-{i}"));
        let out = dir.join("out").display().to_string();
        let o = tessera(&[
            "cut",
            "demo:sphere",
            opt,
            value,
            "--no-preview",
            "--quiet",
            "-o",
            &out,
        ]);
        assert!(o.status.success(), "{opt} {value}: {}", stderr(&o));
        let summary = std::fs::read_to_string(dir.join("out/summary.json")).expect("summary");
        assert!(summary.contains("\"pieces\""), "{opt} {value}");
    }
}

/// Options outside the cutting sets that take numbers: a negative value reaches the value
/// check (and is refused there by name) instead of being read as an unknown flag.
#[test]
fn negative_numbers_reach_the_value_checks() {
    let dir = tempdir("hyphen-values");
    let out = dir.join("out").display().to_string();
    for args in [
        vec![
            "cut",
            "demo:cube",
            "--slabs",
            "z:2",
            "--weld-tolerance",
            "-1",
        ],
        vec![
            "cut",
            "demo:cube",
            "--slabs",
            "z:2",
            "--chord-tolerance",
            "-0.1",
        ],
        vec![
            "cut",
            "demo:cube",
            "--slabs",
            "z:2",
            "--layout",
            "exploded",
            "--gap",
            "-3",
        ],
    ] {
        let mut all = args.clone();
        all.extend_from_slice(&["--no-preview", "--quiet", "-o", &out]);
        let o = tessera(&all);
        let e = stderr(&o);
        assert!(!e.contains("unexpected argument"), "{args:?}: {e}");
        assert!(!o.status.success(), "{args:?} should be refused: {e}");
    }
    let o = tessera(&[
        "render",
        "demo:cube",
        "--view",
        "-30,20",
        "-o",
        &format!("{out}.png"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}
