// Shared build-script body (included by the build.rs of the crates whose tests need optional
// things): probes, once per build, what the optional tests need — the real-mesh corpus
// beside the repo (`../shared`), the real 3MF clients (lib3mf in the project-local venv
// `.venv-interop`, PrusaSlicer, Cura's libSavitar) and the peer programs (`.venv-peers`
// with manifold3d). For each missing one it sets a `tessera_missing_*` cfg, under which the
// tests that need it are compiled `#[ignore]` with the reason: `cargo test` then lists them
// as ignored instead of passing them without checking. With `TESSERA_REQUIRE_ALL=1` (CI) a
// missing one is a build error instead.
//
// The probe reruns when this file, the build script or the variables below change; after
// installing something, `touch tools/probe/build_probe.rs` (or set a variable) to re-probe.

use std::path::{Path, PathBuf};
use std::process::Command;

fn probe_python(python: &Path, module: &str) -> bool {
    Command::new(python)
        .args(["-c", &format!("import {module}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let repo = manifest.join("../..");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-changed=../../tools/probe/build_probe.rs");
    for var in ["TESSERA_PYTHON", "TESSERA_PEERS_PY", "TESSERA_REQUIRE_ALL"] {
        println!("cargo::rerun-if-env-changed={var}");
    }
    let interop_py = std::env::var_os("TESSERA_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo.join(".venv-interop/bin/python"));
    let peers_py = std::env::var_os("TESSERA_PEERS_PY")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo.join(".venv-peers/bin/python"));
    println!("cargo::rustc-env=TESSERA_INTEROP_PYTHON={}", interop_py.display());
    println!("cargo::rustc-env=TESSERA_PEERS_PYTHON={}", peers_py.display());
    let checks: [(&str, &str, bool); 5] = [
        (
            "corpus",
            "the real-mesh corpus ../shared/corpus beside the repo",
            repo.join("../shared/corpus/manifest.tsv").is_file(),
        ),
        (
            "lib3mf",
            "lib3mf in .venv-interop (sh tools/interop/install.sh)",
            probe_python(&interop_py, "lib3mf"),
        ),
        (
            "prusaslicer",
            "prusa-slicer on PATH (sh tools/interop/install.sh --apt)",
            Command::new("prusa-slicer").arg("--help").output().is_ok(),
        ),
        (
            "savitar",
            "Cura's libSavitar for /usr/bin/python3 (sh tools/interop/install.sh --apt)",
            probe_python(Path::new("/usr/bin/python3"), "Savitar"),
        ),
        (
            "peers",
            "manifold3d in .venv-peers (sh tools/interop/install.sh --peers)",
            probe_python(&peers_py, "manifold3d"),
        ),
    ];
    let mut missing = Vec::new();
    for (name, what, present) in checks {
        println!("cargo::rustc-check-cfg=cfg(tessera_missing_{name})");
        if !present {
            println!("cargo::rustc-cfg=tessera_missing_{name}");
            println!("cargo::warning=tests needing {what} are ignored: it is missing");
            missing.push(what);
        }
    }
    if std::env::var("TESSERA_REQUIRE_ALL").as_deref() == Ok("1") && !missing.is_empty() {
        panic!(
            "TESSERA_REQUIRE_ALL=1 but these are missing, so their tests would be skipped: {}",
            missing.join("; ")
        );
    }
}
