//! Named limits instead of hangs: slabs thinner than anything prints are refused (exit 2,
//! the limit named, nothing written) instead of cut for minutes;
//! thin ones are warned about.

use super::common::*;

#[test]
fn absurdly_thin_slabs_are_refused_with_the_limit_named() {
    let dir = tempdir("thin").join("out");
    let out = dir.display().to_string();
    let o = tessera(&["cut", "demo:torus", "--slabs", "z:100000", "-o", &out]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("below the limit") && e.contains("slabs"), "{e}");
    assert!(!dir.exists());
}

#[test]
fn thin_slabs_are_cut_with_a_warning() {
    let dir = tempdir("thin-warn").join("out");
    let out = dir.display().to_string();
    let o = tessera(&[
        "cut",
        "demo:cube",
        "--slabs",
        "z:200",
        "--no-preview",
        "-o",
        &out,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("warning") && e.contains("0.100 mm thick"), "{e}");
}
