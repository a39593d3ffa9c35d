//! No import cycles between the modules of any crate of the workspace.
//!
//! Reads every `src/**/*.rs` of every crate under `crates/` as text and builds the module
//! graph: modules are the files (`a.rs`, `a/mod.rs`) and inline `mod x { … }` blocks; test
//! modules (`#[cfg(test)]`) are left out. An edge `m → n` is a path in `m`'s code that names
//! something in `n`: `crate::…`, `super::…`, `self::…` or a child module's name, with `use`
//! groups (`crate::a::{b, c::D}`) expanded, through re-exports (`pub use x::Y` in `n` sends
//! `n::Y` on to `x`). A re-export itself is not an edge (a module that lists its children's
//! items is their catalogue, not their user). A cycle is a strongly connected component of
//! two or more modules; the test fails naming each one with the edges that close it.
//!
//! `scripts/module_deps.sh` runs this test with `--nocapture`: it prints every crate's edges.
//! The reading is textual (comments and string literals skipped, no macro expansion), which
//! is enough for this workspace's code; complexity O(source size + edges).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path inside a crate (`[]` is the crate root).
type ModPath = Vec<String>;

/// One module's code (test modules removed) and what it re-exports.
#[derive(Default)]
struct Module {
    code: String,
    /// Children declared in it (files or inline blocks).
    children: BTreeSet<String>,
    /// Re-exported name → the absolute path it names (`None`: another crate's item).
    reexports: BTreeMap<String, Option<ModPath>>,
}

/// The source with comments and the contents of string and char literals removed.
fn strip(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c == b'r'
            && (b.get(i + 1) == Some(&b'"') || b.get(i + 1) == Some(&b'#'))
            && (i == 0 || !is_ident(b[i - 1]))
        {
            // raw string r"…" / r#"…"#
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&b'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&b'"') {
                out.push('r');
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == b'"' && (0..hashes).all(|h| b.get(j + 1 + h) == Some(&b'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            out.push_str("\"\"");
            i = j;
        } else if c == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if c == b'\'' {
            // a char literal ('x', '\n', '\u{..}') or a lifetime ('a)
            let rest = &b[i + 1..];
            let len = if rest.first() == Some(&b'\\') {
                rest.iter().skip(1).position(|&x| x == b'\'').map(|p| p + 2)
            } else if rest.len() >= 2 && rest[1] == b'\'' {
                Some(1)
            } else {
                // multi-byte UTF-8 char literal
                let s = std::str::from_utf8(&rest[..rest.len().min(5)]).unwrap_or("");
                s.chars()
                    .next()
                    .filter(|ch| ch.len_utf8() > 1)
                    .map(|ch| ch.len_utf8())
                    .filter(|&l| rest.get(l) == Some(&b'\''))
            };
            match len {
                Some(l) => {
                    out.push_str("' '");
                    i += l + 2;
                }
                None => {
                    out.push('\'');
                    i += 1;
                }
            }
        } else {
            // copy one UTF-8 character
            let ch_len = src[i..].chars().next().map_or(1, |ch| ch.len_utf8());
            out.push_str(&src[i..i + ch_len]);
            i += ch_len;
        }
    }
    out
}

fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// The index just past the `}` matching the `{` at `open`.
fn matching_brace(b: &[u8], open: usize) -> usize {
    let mut depth = 0usize;
    for (i, &c) in b.iter().enumerate().skip(open) {
        match c {
            b'{' => depth += 1,
            b'}' => {
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            _ => {}
        }
    }
    b.len()
}

/// Finds `mod NAME` declarations in `code` (already stripped): returns the code with test
/// modules and inline modules cut out, the file modules declared (not test), and the inline
/// modules (name, code) declared (not test).
fn split_mods(code: &str) -> (String, Vec<String>, Vec<(String, String)>) {
    let b = code.as_bytes();
    let mut out = String::new();
    let mut files = Vec::new();
    let mut inline = Vec::new();
    let mut i = 0;
    let mut last = 0;
    while i < b.len() {
        let at_word = (i == 0 || !is_ident(b[i - 1])) && code[i..].starts_with("mod ");
        if !at_word {
            i += 1;
            continue;
        }
        let name_start = i + 4;
        let name_end = name_start
            + code[name_start..]
                .bytes()
                .take_while(|&c| is_ident(c))
                .count();
        let name = code[name_start..name_end].to_string();
        let after = code[name_end..].trim_start();
        // attributes right before the declaration (same statement)
        let before = &code[..i];
        let stmt_start = before.rfind([';', '}', '{']).map_or(0, |p| p + 1);
        let is_test = code[stmt_start..i].contains("cfg(test)");
        let decl_start = stmt_start;
        if after.starts_with(';') {
            if !is_test {
                files.push(name);
            }
            i = name_end;
        } else if after.starts_with('{') {
            let open = name_end + (code[name_end..].len() - after.len());
            let end = matching_brace(b, open);
            out.push_str(&code[last..decl_start]);
            if !is_test {
                inline.push((name, code[open + 1..end - 1].to_string()));
            }
            last = end;
            i = end;
        } else {
            i = name_end;
        }
    }
    out.push_str(&code[last..]);
    (out, files, inline)
}

/// Reads a crate's modules, keyed by path.
fn read_crate(src: &Path) -> BTreeMap<ModPath, Module> {
    let mut mods = BTreeMap::new();
    let root = if src.join("lib.rs").exists() {
        src.join("lib.rs")
    } else {
        src.join("main.rs")
    };
    read_file(&root, src, Vec::new(), &mut mods);
    mods
}

fn read_file(file: &Path, dir: &Path, path: ModPath, mods: &mut BTreeMap<ModPath, Module>) {
    let src = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    add_module(&strip(&src), dir, path, mods);
}

/// Adds the module `path` with stripped `code`; its file children live in `dir`.
fn add_module(code: &str, dir: &Path, path: ModPath, mods: &mut BTreeMap<ModPath, Module>) {
    let (code, files, inline) = split_mods(code);
    let mut m = Module {
        code,
        ..Module::default()
    };
    for name in files {
        m.children.insert(name.clone());
        let mut p = path.clone();
        p.push(name.clone());
        let flat = dir.join(format!("{name}.rs"));
        let nested = dir.join(&name).join("mod.rs");
        let (f, d) = if flat.exists() {
            (flat, dir.join(&name))
        } else {
            (nested, dir.join(&name))
        };
        if f.exists() {
            read_file(&f, &d, p, mods);
        }
    }
    for (name, body) in inline {
        m.children.insert(name.clone());
        let mut p = path.clone();
        p.push(name.clone());
        add_module(&body, &dir.join(&name), p, mods);
    }
    mods.insert(path, m);
}

/// One path of a `use` tree or expression: its segments and the alias it is imported as.
fn parse_tree(
    b: &[u8],
    mut i: usize,
    prefix: &[String],
    out: &mut Vec<(Vec<String>, String)>,
) -> usize {
    let mut segs: Vec<String> = prefix.to_vec();
    loop {
        while i < b.len() && b[i].is_ascii_whitespace() {
            i += 1;
        }
        if i < b.len() && b[i] == b'{' {
            i += 1;
            loop {
                while i < b.len() && (b[i].is_ascii_whitespace() || b[i] == b',') {
                    i += 1;
                }
                if i >= b.len() || b[i] == b'}' {
                    return i + 1;
                }
                i = parse_tree(b, i, &segs, out);
            }
        }
        if i < b.len() && b[i] == b'*' {
            out.push((segs, "*".into()));
            return i + 1;
        }
        let s = i;
        while i < b.len() && is_ident(b[i]) {
            i += 1;
        }
        if s == i {
            let name = segs.last().cloned().unwrap_or_default();
            out.push((segs, name));
            return i;
        }
        let seg = String::from_utf8_lossy(&b[s..i]).into_owned();
        if seg == "self" && !segs.is_empty() && !prefix.is_empty() && segs.len() == prefix.len() {
            // `a::{self, …}`
            let name = segs.last().cloned().unwrap_or_default();
            out.push((segs, name));
            return i;
        }
        segs.push(seg);
        let mut j = i;
        while j < b.len() && b[j].is_ascii_whitespace() {
            j += 1;
        }
        if b[j..].starts_with(b"::") {
            i = j + 2;
            continue;
        }
        let mut name = segs.last().cloned().unwrap_or_default();
        if b[j..].starts_with(b"as ") {
            let s = j + 3;
            let e = s + b[s..]
                .iter()
                .take_while(|&&c| is_ident(c) || c == b' ')
                .count();
            name = String::from_utf8_lossy(&b[s..e]).trim().to_string();
            out.push((segs, name));
            return e;
        }
        out.push((segs, name));
        return i;
    }
}

/// Makes `segs` (starting with `crate`, `super`, `self` or a child's name) absolute from
/// module `at`.
fn absolute(at: &[String], segs: &[String]) -> ModPath {
    let mut cur: ModPath = at.to_vec();
    let mut k = 0;
    match segs.first().map(String::as_str) {
        Some("crate") => {
            cur.clear();
            k = 1;
        }
        _ => {
            while k < segs.len() && (segs[k] == "super" || segs[k] == "self") {
                if segs[k] == "super" {
                    cur.pop();
                }
                k += 1;
            }
        }
    }
    cur.extend(segs[k..].iter().cloned());
    cur
}

/// The module that defines what the absolute path `p` names, following re-exports; `None`
/// when it leads out of the crate (`pub use tessera_predicates as predicates`).
fn resolve(mods: &BTreeMap<ModPath, Module>, p: &[String], depth: usize) -> Option<ModPath> {
    let mut m: ModPath = Vec::new();
    let mut k = 0;
    while k < p.len() {
        let mut next = m.clone();
        next.push(p[k].clone());
        if mods.contains_key(&next) {
            m = next;
            k += 1;
        } else {
            break;
        }
    }
    if k < p.len() && depth < 16 {
        if let Some(to) = mods.get(&m).and_then(|md| md.reexports.get(&p[k])) {
            let to = to.as_ref()?;
            let mut full = to.clone();
            full.extend(p[k + 1..].iter().cloned());
            return resolve(mods, &full, depth + 1);
        }
    }
    Some(m)
}

/// Whether the statement text before a path (`stmt`) opens a re-export: attributes, then
/// `pub` or `pub(…)`, then `use`.
fn is_reexport(stmt: &str) -> bool {
    let mut s = stmt.trim_start();
    while let Some(rest) = s.strip_prefix("#[") {
        s = rest.split_once(']').map_or("", |(_, r)| r).trim_start();
    }
    let Some(rest) = s.strip_prefix("pub") else {
        return false;
    };
    let rest = rest.trim_start();
    let rest = match rest.strip_prefix('(') {
        Some(r) => r.split_once(')').map_or("", |(_, r)| r).trim_start(),
        None => rest,
    };
    rest.starts_with("use ")
}

/// Every path in module `at`'s code that starts at `crate`, `super`, `self` or a child:
/// (absolute path, imported name, inside a re-export). With `all_reexports`, re-exports of
/// other crates' items too (their path is then `None`-marked by a leading `"::"`).
fn paths(at: &[String], m: &Module, all_reexports: bool) -> Vec<(ModPath, String, bool)> {
    let b = m.code.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if !is_ident(b[i]) || (i > 0 && (is_ident(b[i - 1]) || b[i - 1] == b':')) {
            i += 1;
            continue;
        }
        let e = i + b[i..].iter().take_while(|&&c| is_ident(c)).count();
        let word = &m.code[i..e];
        let ours = matches!(word, "crate" | "super" | "self") || m.children.contains(word);
        let stmt_start = m.code[..i].rfind([';', '{', '}']).map_or(0, |p| p + 1);
        let reexport = is_reexport(&m.code[stmt_start..i]);
        let starts = if ours {
            b[e..].starts_with(b"::")
        } else {
            // another crate's path right after `pub use`
            all_reexports && reexport && m.code[stmt_start..i].trim_end().ends_with("use")
        };
        if !starts {
            i = e;
            continue;
        }
        let mut found = Vec::new();
        let end = parse_tree(b, i, &[], &mut found);
        for (segs, name) in found {
            let p = if ours {
                absolute(at, &segs)
            } else {
                let mut p = vec!["::".to_string()];
                p.extend(segs);
                p
            };
            out.push((p, name, reexport));
        }
        i = end.max(e);
    }
    out
}

/// The crate's module graph: module → modules it uses (self-edges left out).
fn graph(mods: &mut BTreeMap<ModPath, Module>) -> BTreeMap<ModPath, BTreeSet<ModPath>> {
    // re-exports first (they resolve the other paths)
    let keys: Vec<ModPath> = mods.keys().cloned().collect();
    for k in &keys {
        let found = paths(k, &mods[k], true);
        let m = mods.get_mut(k).expect("module");
        for (p, name, reexport) in found {
            if !reexport {
                continue;
            }
            let p = (p.first().map(String::as_str) != Some("::")).then_some(p);
            // (a glob re-export names nothing in particular: its items resolve to `m`)
            if name != "*" {
                m.reexports.insert(name, p);
            }
        }
    }
    let mut g: BTreeMap<ModPath, BTreeSet<ModPath>> = BTreeMap::new();
    for k in &keys {
        let e = g.entry(k.clone()).or_default();
        for (p, _, reexport) in paths(k, &mods[k], false) {
            if reexport {
                continue;
            }
            match resolve(mods, &p, 0) {
                Some(to) if &to != k => {
                    e.insert(to);
                }
                _ => {}
            }
        }
    }
    g
}

/// Strongly connected components with more than one module (Tarjan).
fn cycles(g: &BTreeMap<ModPath, BTreeSet<ModPath>>) -> Vec<Vec<ModPath>> {
    struct T<'a> {
        g: &'a BTreeMap<ModPath, BTreeSet<ModPath>>,
        index: BTreeMap<&'a ModPath, usize>,
        low: BTreeMap<&'a ModPath, usize>,
        stack: Vec<&'a ModPath>,
        on: BTreeSet<&'a ModPath>,
        next: usize,
        out: Vec<Vec<ModPath>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a ModPath) {
        t.index.insert(v, t.next);
        t.low.insert(v, t.next);
        t.next += 1;
        t.stack.push(v);
        t.on.insert(v);
        let g = t.g;
        for w in g.get(v).into_iter().flatten() {
            let Some((w, _)) = g.get_key_value(w) else {
                continue;
            };
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                comp.push(w.clone());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in g.keys() {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
}

fn name(p: &[String]) -> String {
    if p.is_empty() {
        "crate".into()
    } else {
        p.join("::")
    }
}

fn crates_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("crates/")
        .to_path_buf()
}

/// The graph of the crate whose `src` is `dir`, and its cycles.
fn check(dir: &Path) -> (BTreeMap<ModPath, BTreeSet<ModPath>>, Vec<Vec<ModPath>>) {
    let mut mods = read_crate(dir);
    let g = graph(&mut mods);
    let c = cycles(&g);
    (g, c)
}

/// Crates that still have an import cycle (a ratchet: a crate leaves the list when its cycle
/// is gone, and the test fails until it does; no crate may join it). Empty since the last
/// three (tessera-cli, tessera-mesh, tessera-render) were untangled.
const KNOWN_CYCLES: &[&str] = &[];

#[test]
fn no_crate_has_an_import_cycle() {
    let mut crates: Vec<PathBuf> = std::fs::read_dir(crates_dir())
        .expect("crates/")
        .flatten()
        .map(|e| e.path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    crates.sort();
    assert!(crates.len() >= 10, "found only {} crates", crates.len());
    let mut bad = Vec::new();
    let mut cyclic: BTreeSet<String> = BTreeSet::new();
    for src in &crates {
        let krate = src
            .parent()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let (g, cyc) = check(src);
        let edges: usize = g.values().map(BTreeSet::len).sum();
        println!("{krate}: {} modules, {edges} edges", g.len());
        for (m, to) in &g {
            if !to.is_empty() {
                let to: Vec<String> = to.iter().map(|t| name(t)).collect();
                println!("  {} -> {}", name(m), to.join(", "));
            }
        }
        for comp in cyc {
            let set: BTreeSet<&ModPath> = comp.iter().collect();
            let inner: Vec<String> = comp
                .iter()
                .flat_map(|m| {
                    g[m].iter()
                        .filter(|t| set.contains(t))
                        .map(move |t| format!("{} -> {}", name(m), name(t)))
                })
                .collect();
            println!("  CYCLE: {}", inner.join("; "));
            cyclic.insert(krate.clone());
            if !KNOWN_CYCLES.contains(&krate.as_str()) {
                bad.push(format!("{krate}: {}", inner.join("; ")));
            }
        }
    }
    assert!(bad.is_empty(), "import cycles:\n{}", bad.join("\n"));
    let gone: Vec<&&str> = KNOWN_CYCLES
        .iter()
        .filter(|k| !cyclic.contains(**k))
        .collect();
    assert!(
        gone.is_empty(),
        "no cycle left in {gone:?}: take them off KNOWN_CYCLES"
    );
}

/// The checker itself: a cycle through a re-export and a `use` group is found, a re-export
/// alone and a test module are not edges.
#[test]
fn the_cycle_check_sees_cycles_through_groups_and_reexports() {
    let dir = std::env::temp_dir().join(format!("tessera-modcheck-{}", std::process::id()));
    let src = dir.join("src");
    std::fs::create_dir_all(src.join("b")).unwrap();
    let w = |p: &str, s: &str| std::fs::write(src.join(p), s).unwrap();
    w(
        "lib.rs",
        "//! crate::c::X in a comment is no edge\nmod a;\nmod b;\nmod c;\npub use c::X;\n\
         #[cfg(test)]\nmod tests { use crate::a::*; }\n",
    );
    w(
        "a.rs",
        "use crate::{b::{self, Y}, X};\nfn f() { let s = \"crate::c::Z\"; }\n",
    );
    w(
        "b/mod.rs",
        "mod inner { pub fn g() { super::super::a::h(); } }\npub use inner::g;\n\
         pub struct Y;\npub fn k() { inner::g(); }\n",
    );
    w("c.rs", "pub struct X;\n");
    let (g, cyc) = check(&src);
    let p = |s: &str| -> ModPath {
        s.split("::")
            .filter(|x| !x.is_empty())
            .map(String::from)
            .collect()
    };
    assert_eq!(
        g[&p("a")],
        [p("b"), p("c")].into_iter().collect::<BTreeSet<_>>(),
        "a uses b (group) and c (through the root's re-export)"
    );
    assert_eq!(
        g[&p("")],
        BTreeSet::new(),
        "re-exports and test modules are no edges"
    );
    assert_eq!(cyc, vec![vec![p("a"), p("b"), p("b::inner")]]);
    w("b/mod.rs", "pub struct Y;\n");
    let (_, cyc) = check(&src);
    assert!(cyc.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}
