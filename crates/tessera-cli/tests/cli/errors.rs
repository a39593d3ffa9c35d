//! Exit codes, help, and clear errors for bad input.

use super::common::*;

#[test]
fn help_and_version() {
    let o = tessera(&["--help"]);
    assert!(o.status.success());
    assert!(stdout(&o).contains("info"));
    let o = tessera(&["info", "--help"]);
    assert!(o.status.success());
    let o = tessera(&["--version"]);
    assert!(o.status.success());
    assert!(stdout(&o).contains(env!("CARGO_PKG_VERSION")));
}

#[test]
fn usage_error_exits_2() {
    let o = tessera(&["info"]);
    assert_eq!(o.status.code(), Some(2));
    let o = tessera(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn bad_inputs_exit_1_with_the_file_named() {
    let dir = tempdir("bad");
    let empty = dir.join("empty.stl");
    std::fs::write(&empty, b"").unwrap();
    let junk = dir.join("junk.stl");
    std::fs::write(&junk, b"this is not a mesh at all, just some text\n").unwrap();
    let truncated = dir.join("truncated.stl");
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&10u32.to_le_bytes());
    bytes.extend_from_slice(&[0u8; 120]);
    std::fs::write(&truncated, &bytes).unwrap();
    let nan = dir.join("nan.obj");
    std::fs::write(&nan, b"v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n").unwrap();
    let range = dir.join("range.obj");
    std::fs::write(&range, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap();
    let missing = dir.join("missing.stl");
    for p in [&empty, &junk, &truncated, &nan, &range, &missing, &dir] {
        let s = p.display().to_string();
        let o = tessera(&["info", &s]);
        assert_eq!(o.status.code(), Some(1), "{s}: {}", stderr(&o));
        let err = stderr(&o);
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        assert!(
            err.contains(&name),
            "{s}: error does not name the file: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn demo_list_and_demo_input() {
    let o = tessera(&["demo", "list"]);
    assert!(o.status.success());
    for name in ["vase", "totem", "torus", "sphere", "cube"] {
        assert!(stdout(&o).contains(&format!("demo:{name}")));
    }
    let o = tessera(&["info", "--json", "demo:torus?segments=24"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v[0]["closed"], true);
    assert_eq!(v[0]["triangles"], 2 * 24 * 12);
    let o = tessera(&["info", "demo:teapot"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("available"));
}

#[test]
fn repair_never_overwrites_its_input() {
    let dir = tempdir("overwrite");
    let f = dir.join("cube.stl");
    let o = tessera(&["repair", "demo:cube", "-o", &f.display().to_string()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(&f).unwrap();
    let s = f.display().to_string();
    let o = tessera(&["repair", &s, "-o", &s]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read(&f).unwrap(), before);
    // No temporary files are left behind.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}
