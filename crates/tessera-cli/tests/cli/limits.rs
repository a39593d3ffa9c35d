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

#[test]
fn delaunay_random_beyond_the_limit_is_refused_with_the_limit_named() {
    let out = tempdir("random-limit").join("d.svg");
    let o = tessera(&[
        "delaunay",
        "--random",
        "50000000",
        "-o",
        &out.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("limit of 10000000 points"), "{e}");
    assert!(!out.exists());
}

#[test]
fn a_wave_far_finer_than_the_chord_tolerance_is_refused_with_the_limit_named() {
    let dir = tempdir("fine-wave").join("out");
    let out = dir.display().to_string();
    let o = tessera(&[
        "cut",
        "demo:cube",
        "--wave",
        "z:amplitude=1,wavelength=0.001",
        "-o",
        &out,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("beyond the limit") && e.contains("wavelength"),
        "{e}"
    );
    assert!(!dir.exists());
}

/// `--strict` refuses an input that needs repair (naming the defect, nothing written) and
/// accepts a clean one; `tessera info` lists the same repair steps `tessera repair` prints.
#[test]
fn strict_refuses_and_info_shows_the_repair_steps() {
    let dir = tempdir("strict");
    let holed = dir.join("holed.stl");
    let mut m = tessera_mesh::demo::cube(10.0);
    m.triangles.truncate(10);
    tessera_io::write_path(&holed, &m, &Default::default()).unwrap();
    let h = holed.display().to_string();
    let out = dir.join("fixed.stl").display().to_string();
    let o = tessera(&["repair", &h, "--strict", "-o", &out]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("boundary edges"), "{}", stderr(&o));
    assert!(!dir.join("fixed.stl").exists());
    let o = tessera(&["repair", &h, "-o", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rep = stderr(&o);
    assert!(
        rep.contains("1 holes filled") && rep.contains("closed: yes"),
        "{rep}"
    );
    let o = tessera(&["info", &h]);
    let info = stdout(&o);
    assert!(
        info.contains("repair (as `tessera repair` would)"),
        "{info}"
    );
    assert!(
        info.contains("1 holes filled") && info.contains("then: a solid"),
        "{info}"
    );
    let o = tessera(&[
        "repair",
        &out,
        "--strict",
        "-o",
        &dir.join("again.stl").display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}
