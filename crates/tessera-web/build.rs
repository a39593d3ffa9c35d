//! Embeds the built front end (`web/dist`, from `npm ci && npm run build` in `web/`).
//!
//! When `web/dist` is missing and npm is on the PATH, this builds it first (so a fresh clone
//! runs `cargo run --release -- serve`); set `TESSERA_WEB_NO_NPM=1` to skip that. Without a
//! build the server still runs and serves a page saying how to build the front end.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

fn mime(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "svg" => "image/svg+xml",
        "png" => "image/png",
        "json" => "application/json",
        "ico" => "image/x-icon",
        "wasm" => "application/wasm",
        "txt" => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = rd.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            walk(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn try_npm_build(web: &Path) {
    if std::env::var_os("TESSERA_WEB_NO_NPM").is_some() || !web.join("package.json").exists() {
        return;
    }
    let npm = if cfg!(windows) { "npm.cmd" } else { "npm" };
    if Command::new(npm).arg("--version").output().is_err() {
        println!("cargo:warning=web/dist is missing and npm is not installed: Tessera Studio will serve a page saying how to build the front end");
        return;
    }
    let run = |args: &[&str]| {
        Command::new(npm)
            .args(args)
            .current_dir(web)
            .status()
            .map(|s| s.success())
            .unwrap_or(false)
    };
    let installed = web.join("node_modules").exists() || run(&["ci", "--no-audit", "--no-fund"]);
    if !(installed && run(&["run", "build"])) {
        println!("cargo:warning=building the front end (npm ci && npm run build in web/) failed: Tessera Studio will serve a page saying how to build it");
    }
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let web = manifest.join("../../web");
    let dist = web.join("dist");
    println!("cargo:rerun-if-changed={}", dist.display());
    println!(
        "cargo:rerun-if-changed={}",
        dist.join("index.html").display()
    );
    println!("cargo:rerun-if-env-changed=TESSERA_WEB_NO_NPM");
    if !dist.join("index.html").exists() {
        try_npm_build(&web);
    }
    let mut files = Vec::new();
    if dist.join("index.html").exists() {
        walk(&dist, &mut files);
    }
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
    }
    let mut src = String::from("/// (path, mime type, bytes) of every embedded front-end file.\npub static ASSETS: &[(&str, &str, &[u8])] = &[\n");
    for f in &files {
        let rel = f
            .strip_prefix(&dist)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let abs = f.canonicalize().unwrap_or(f.clone());
        let _ = writeln!(
            src,
            "    ({rel:?}, {:?}, include_bytes!({:?})),",
            mime(f),
            abs.display().to_string()
        );
    }
    src.push_str("];\n");
    let _ = writeln!(
        src,
        "/// Whether the front end was built into this binary.\npub const BUILT: bool = {};",
        !files.is_empty()
    );
    src.push_str(
        r#"/// Served when the front end was not built.
pub const FALLBACK_PAGE: &str = "<!doctype html><meta charset=utf-8><title>Tessera Studio</title>
<body style='font-family:sans-serif;max-width:40em;margin:3em auto'>
<h1>Tessera Studio</h1><p>The server is running, but this binary was built without the page.
Build the front end and the binary again:</p>
<pre>cd web && npm ci && npm run build
cd .. && cargo run --release -- serve</pre>
<p>(Node.js 20 and npm are needed once, to build; the built page is embedded in the binary.)
The API is available under <code>/api/</code>.</p></body>";
"#,
    );
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("assets.rs");
    std::fs::write(out, src).unwrap();
}
