//! Build script: marks the corpus sweep test ignored (cfg `tessera_no_corpus`) when
//! `../shared/corpus/thingi-dev` is not beside the repository, so a missing corpus shows as
//! "ignored", never as a pass.

fn main() {
    println!("cargo:rustc-check-cfg=cfg(tessera_no_corpus)");
    let manifest = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    let dir = std::path::Path::new(&manifest).join("../../../shared/corpus/thingi-dev");
    println!("cargo:rerun-if-changed={}", dir.display());
    if !dir.is_dir() {
        println!("cargo:rustc-cfg=tessera_no_corpus");
    }
}
