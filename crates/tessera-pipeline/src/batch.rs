//! The batch runner: one recipe over many variants, in parallel, resumable, sharded.
//!
//! The caller gives the variants ([`tessera_design::variants::expand`]), the options and a
//! function that runs one recipe end to end and returns the files it wrote — normally
//! [`run_recipe`], which is [`crate::run`], exactly what `tessera run` does, so a variant's
//! files are byte-identical to `tessera run` of its recipe ([`variant_recipe`]).
//!
//! - Variant `k` (table order, from 0) is run when the shard contains `k`; its outputs go to
//!   `OUTDIR/{name}/` ([`BatchOptions::dir_template`]).
//! - Every variant that ran (or failed) appends one JSON line to the shard's manifest
//!   (`manifest.jsonl`, or `manifest-shard-I-of-N.jsonl`): one `write` of the whole line on a
//!   file opened for appending, then synced, so a kill leaves at most a torn last line (which
//!   readers skip). Outputs are written atomically by the pipeline (temporary name + rename).
//! - A rerun reads every manifest in OUTDIR and skips a variant whose latest `ok` record has the
//!   same recipe hash (the overridden recipe's TOML, and the input mesh's bytes) and whose files
//!   all still have the recorded size and sha256; `force` runs everything.
//! - `batch.json` in OUTDIR lists every variant of the table (all shards write the same bytes),
//!   so [`merge`] can tell which variants are missing.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::fs::OpenOptions;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;
use tessera_design::recipe::{InputSource, OutputFormat};
use tessera_design::variants::{Shard, Variant};
use tessera_design::Recipe;

use crate::{CancelToken, Context, RunOptions, WriteOptions};

/// What a batch run needs besides the variants.
#[derive(Clone, Debug)]
pub struct BatchOptions {
    /// The output folder; each variant gets a folder inside.
    pub out_dir: PathBuf,
    /// A variant's folder inside `out_dir`: `{name}` (default), `{row}` (`0001`, …) and
    /// `{seed}` are replaced, `/` makes subfolders.
    pub dir_template: String,
    /// Variants run at the same time (at least 1).
    pub jobs: usize,
    /// Which variants to run.
    pub shard: Shard,
    /// Run variants even when their outputs match the manifest.
    pub force: bool,
    /// The recipe file (recorded in `batch.json`).
    pub recipe_file: String,
    /// The variants file (recorded in `batch.json`).
    pub variants_file: String,
    /// Once cancelled, no further variant starts (running ones finish, or stop if the
    /// run function watches the same token); the rest stay missing for a rerun.
    pub cancel: CancelToken,
}

/// How a variant ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Ran and wrote its files.
    Ok,
    /// Its row is bad, or the run failed.
    Failed,
    /// Its outputs already matched the manifest (not written to manifests).
    Skipped,
}

/// One written file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileRecord {
    /// Path relative to OUTDIR, with `/`.
    pub path: String,
    /// Lowercase hex.
    pub sha256: String,
    /// Bytes.
    pub size: u64,
}

/// One manifest line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The variant's name.
    pub name: String,
    /// Its row (from 1).
    pub row: usize,
    /// How it ended.
    pub status: Status,
    /// Its seed.
    pub seed: u64,
    /// Its folder, relative to OUTDIR.
    pub dir: String,
    /// The files it wrote (sorted by path).
    #[serde(default)]
    pub files: Vec<FileRecord>,
    /// Wall-clock seconds of the run.
    pub seconds: f64,
    /// The error, for a failed variant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The kind of a row error (`unknown-key`, `bad-value`, `missing-parameter`,
    /// `missing-mesh`, `recipe`), or `run` for a failed run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_kind: Option<String>,
    /// The column a row error blames.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<String>,
    /// sha256 of the overridden recipe (with the output path relative to OUTDIR) and the
    /// input mesh's bytes: a rerun with another recipe or row redoes the variant.
    #[serde(default)]
    pub recipe_sha256: String,
    /// The shard that ran it (`I/N`).
    pub shard: String,
    /// When it finished (seconds since 1970).
    pub finished: f64,
}

/// Progress callbacks (all optional).
pub trait BatchProgress: Send + Sync {
    /// Before the first variant: how many will run and how many were skipped.
    fn begin(&self, _to_run: usize, _skipped: usize) {}
    /// A variant finished (ok or failed).
    fn finished(&self, _record: &Record) {}
}

/// What a run did.
#[derive(Clone, Debug, Default, Serialize)]
pub struct BatchReport {
    /// Variants in the table.
    pub total: usize,
    /// Variants in this shard.
    pub selected: usize,
    /// Ran and succeeded.
    pub ok: usize,
    /// Failed (their records).
    pub failed: Vec<Record>,
    /// Skipped (outputs matched the manifest).
    pub skipped: usize,
    /// The manifest written.
    pub manifest: PathBuf,
    /// Seconds.
    pub seconds: f64,
}

/// Runs one recipe end to end and returns the files it wrote.
pub type RunOne<'a> = dyn Fn(&Recipe) -> Result<Vec<PathBuf>, String> + Sync + 'a;

/// Runs a recipe with [`crate::run`] as `tessera run` does (colour names in per-piece file
/// names, no progress, `cancel` watched) and returns every file it wrote (the summary's
/// `output.files`: the output, an OBJ's `.mtl`, per-piece and plate STL files, the summary
/// and the previews).
pub fn run_recipe(recipe: &Recipe, cancel: &CancelToken) -> Result<Vec<PathBuf>, String> {
    let ctx = Context {
        cancel: cancel.clone(),
        ..Context::quiet()
    };
    let opts = RunOptions {
        write: WriteOptions {
            color_names_in_files: true,
        },
    };
    let out = crate::run(recipe, &opts, &ctx).map_err(|e| {
        let mut s = e.to_string();
        let mut src = std::error::Error::source(&e);
        while let Some(c) = src {
            s.push_str(": ");
            s.push_str(&c.to_string());
            src = c.source();
        }
        s
    })?;
    let dir = &out.written.dir;
    let mut files: Vec<PathBuf> = out
        .written
        .summary
        .output
        .files
        .iter()
        .map(|f| dir.join(f))
        .collect();
    files.sort();
    files.dedup();
    Ok(files)
}

/// The manifest file name of a shard.
pub fn manifest_name(shard: Shard) -> String {
    if shard.count == 1 {
        "manifest.jsonl".into()
    } else {
        format!(
            "manifest-shard-{}-of-{}.jsonl",
            shard.index + 1,
            shard.count
        )
    }
}

/// A variant's folder relative to OUTDIR, from the template.
pub fn variant_dir(template: &str, v: &Variant) -> Result<String, String> {
    let d = template
        .replace("{name}", &v.name)
        .replace("{row}", &format!("{:04}", v.row))
        .replace("{seed}", &v.seed.to_string());
    let ok = !d.is_empty()
        && !d.starts_with('/')
        && d.split('/').all(|p| !p.is_empty() && p != "." && p != "..")
        && !d.contains('\\');
    if !ok || d.contains('{') {
        return Err(format!(
            "--dir-template {template:?} gives {d:?}; a relative folder made of {{name}}, {{row}}, {{seed}} and plain text, no '..'"
        ));
    }
    Ok(d)
}

/// The recipe a variant runs: its recipe with `output.path` in its folder under `out_dir`
/// (the recipe's file name kept; a folder output becomes the variant's folder).
pub fn variant_recipe(recipe: &Recipe, out_dir: &Path, dir: &str) -> Recipe {
    let mut r = recipe.clone();
    let folder = out_dir.join(dir);
    r.output.path = match r.output_format() {
        OutputFormat::Folder => format!("{}/", folder.display()),
        _ => {
            let file = Path::new(&recipe.output.path)
                .file_name()
                .map(|f| f.to_string_lossy().to_string())
                .unwrap_or_else(|| "model.3mf".into());
            folder.join(file).display().to_string()
        }
    };
    r
}

fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(d: &[u8]) -> String {
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// sha256 and size of a file, read in blocks.
pub fn hash_file(path: &Path) -> std::io::Result<(String, u64)> {
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut n = 0u64;
    loop {
        let k = f.read(&mut buf)?;
        if k == 0 {
            break;
        }
        h.update(&buf[..k]);
        n += k as u64;
    }
    Ok((hex(&h.finalize()), n))
}

/// The key that decides whether recorded outputs are still this variant's.
/// `inputs` caches the input meshes' hashes.
fn recipe_key(
    recipe: &Recipe,
    dir: &str,
    inputs: &mut HashMap<PathBuf, String>,
) -> Result<String, String> {
    let rel = variant_recipe(recipe, Path::new(""), dir);
    let mut text = rel.to_toml_string().map_err(|e| e.to_string())?;
    if let InputSource::File(p) = recipe.input_source() {
        let h = match inputs.get(&p) {
            Some(h) => h.clone(),
            None => {
                let (h, _) =
                    hash_file(&p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
                inputs.insert(p.clone(), h.clone());
                h
            }
        };
        text.push_str(&format!("\n# input sha256 {h}\n"));
    }
    Ok(sha256_hex(text.as_bytes()))
}

/// Every record of every manifest in `out_dir` (`manifest*.jsonl`), in file-name order; torn
/// or unreadable lines are skipped.
pub fn read_manifests(out_dir: &Path) -> Vec<Record> {
    let mut files: Vec<PathBuf> = match std::fs::read_dir(out_dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name().is_some_and(|n| {
                    let n = n.to_string_lossy();
                    n.starts_with("manifest") && n.ends_with(".jsonl")
                })
            })
            .collect(),
        Err(_) => return Vec::new(),
    };
    files.sort();
    let mut out = Vec::new();
    for f in files {
        let Ok(text) = std::fs::read_to_string(&f) else {
            continue;
        };
        for line in text.lines() {
            if let Ok(r) = serde_json::from_str::<Record>(line) {
                out.push(r);
            }
        }
    }
    out
}

/// The latest record of each variant (by `finished`, later files winning ties).
pub fn latest_records(records: Vec<Record>) -> HashMap<String, Record> {
    let mut m: HashMap<String, Record> = HashMap::new();
    for r in records {
        match m.get(&r.name) {
            Some(old) if old.finished > r.finished => {}
            _ => {
                m.insert(r.name.clone(), r);
            }
        }
    }
    m
}

fn still_valid(out_dir: &Path, rec: &Record, key: &str) -> bool {
    rec.status == Status::Ok
        && rec.recipe_sha256 == key
        && !rec.files.is_empty()
        && rec.files.iter().all(|f| {
            let p = out_dir.join(&f.path);
            std::fs::metadata(&p).is_ok_and(|m| m.len() == f.size)
                && hash_file(&p).is_ok_and(|(h, _)| h == f.sha256)
        })
}

/// The table's variant list, written to `OUTDIR/batch.json` by every shard (same bytes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BatchInfo {
    /// The recipe file as given.
    pub recipe: String,
    /// The variants file as given.
    pub variants: String,
    /// The folder template.
    pub dir_template: String,
    /// Every variant: name and row.
    pub variants_list: Vec<(String, usize)>,
}

fn now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let shown = path.display().to_string();
    tessera_io::atomic_write(path, |w| {
        w.write_all(bytes)
            .map_err(|e| tessera_io::IoError::os(&shown, "cannot write", &e))
    })
    .map_err(|e| e.to_string())
}

/// Appends one line to a manifest: one write, then a sync.
struct Manifest {
    file: Mutex<std::fs::File>,
}

impl Manifest {
    fn open(path: &Path) -> Result<Manifest, String> {
        let mut file = OpenOptions::new()
            .create(true)
            .append(true)
            .read(true)
            .open(path)
            .map_err(|e| format!("cannot open {}: {e}", path.display()))?;
        // A torn last line (a kill mid-write) gets its line ended, so the next record starts
        // on a line of its own.
        let len = file.metadata().map(|m| m.len()).unwrap_or(0);
        if len > 0 {
            use std::io::{Seek, SeekFrom};
            let mut last = [0u8; 1];
            if file.seek(SeekFrom::Start(len - 1)).is_ok()
                && file.read_exact(&mut last).is_ok()
                && last[0] != b'\n'
            {
                file.write_all(b"\n")
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            }
        }
        Ok(Manifest {
            file: Mutex::new(file),
        })
    }

    fn append(&self, r: &Record) -> Result<(), String> {
        let mut line = serde_json::to_string(r).map_err(|e| e.to_string())?;
        line.push('\n');
        let mut f = self.file.lock().unwrap_or_else(|e| e.into_inner());
        f.write_all(line.as_bytes())
            .and_then(|()| f.sync_data())
            .map_err(|e| format!("cannot append to the manifest: {e}"))
    }
}

/// Runs the variants of `opts.shard`.
pub fn run_batch(
    variants: &[Variant],
    opts: &BatchOptions,
    run_one: &RunOne,
    progress: &dyn BatchProgress,
) -> Result<BatchReport, String> {
    let start = Instant::now();
    std::fs::create_dir_all(&opts.out_dir)
        .map_err(|e| format!("cannot create {}: {e}", opts.out_dir.display()))?;
    // Folders first: a bad template refuses the run before anything is written.
    let dirs: Vec<String> = variants
        .iter()
        .map(|v| variant_dir(&opts.dir_template, v))
        .collect::<Result<_, _>>()?;
    {
        let mut seen: HashMap<String, &str> = HashMap::new();
        for (d, v) in dirs.iter().zip(variants) {
            if let Some(other) = seen.insert(d.to_ascii_lowercase(), &v.name) {
                return Err(format!(
                    "--dir-template {:?} gives the folder {d:?} to both '{other}' and '{}'; include {{name}}",
                    opts.dir_template, v.name
                ));
            }
        }
    }
    let info = BatchInfo {
        recipe: opts.recipe_file.clone(),
        variants: opts.variants_file.clone(),
        dir_template: opts.dir_template.clone(),
        variants_list: variants.iter().map(|v| (v.name.clone(), v.row)).collect(),
    };
    let info_text = serde_json::to_string_pretty(&info).map_err(|e| e.to_string())? + "\n";
    let info_path = opts.out_dir.join("batch.json");
    if std::fs::read(&info_path).ok().as_deref() != Some(info_text.as_bytes()) {
        write_atomic(&info_path, info_text.as_bytes())?;
    }
    let manifest_path = opts.out_dir.join(manifest_name(opts.shard));
    let manifest = Manifest::open(&manifest_path)?;
    let previous = if opts.force {
        HashMap::new()
    } else {
        latest_records(read_manifests(&opts.out_dir))
    };
    let shard_label = opts.shard.label();

    // Which variants run: the shard's, less those whose outputs still match.
    let mut todo: Vec<(usize, String)> = Vec::new();
    let mut skipped = 0;
    let mut selected = 0;
    let mut inputs = HashMap::new();
    for (k, v) in variants.iter().enumerate() {
        if !opts.shard.contains(k) {
            continue;
        }
        selected += 1;
        let key = match &v.recipe {
            Ok(r) => recipe_key(r, &dirs[k], &mut inputs).unwrap_or_default(),
            Err(_) => String::new(),
        };
        if let Some(rec) = previous.get(&v.name) {
            if !key.is_empty() && still_valid(&opts.out_dir, rec, &key) {
                skipped += 1;
                continue;
            }
        }
        todo.push((k, key));
    }
    progress.begin(todo.len(), skipped);

    let next = AtomicUsize::new(0);
    let records: Mutex<Vec<Record>> = Mutex::new(Vec::new());
    let append_error: Mutex<Option<String>> = Mutex::new(None);
    let worker = || loop {
        if opts.cancel.is_cancelled() {
            break;
        }
        let i = next.fetch_add(1, Ordering::Relaxed);
        let Some((k, key)) = todo.get(i) else {
            break;
        };
        let v = &variants[*k];
        let rec = run_variant(v, &dirs[*k], key, opts, run_one, &shard_label);
        if let Err(e) = manifest.append(&rec) {
            *append_error.lock().unwrap_or_else(|e| e.into_inner()) = Some(e);
        }
        progress.finished(&rec);
        records.lock().unwrap_or_else(|e| e.into_inner()).push(rec);
    };
    let jobs = opts.jobs.max(1).min(todo.len().max(1));
    std::thread::scope(|s| {
        for _ in 1..jobs {
            s.spawn(worker);
        }
        worker();
    });
    if let Some(e) = append_error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    let mut records = records.into_inner().unwrap_or_else(|e| e.into_inner());
    records.sort_by_key(|r| r.row);
    let ok = records.iter().filter(|r| r.status == Status::Ok).count();
    Ok(BatchReport {
        total: variants.len(),
        selected,
        ok,
        failed: records
            .into_iter()
            .filter(|r| r.status == Status::Failed)
            .collect(),
        skipped,
        manifest: manifest_path,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Removes the temporary files (`.NAME.tmp-PID-N`) a killed run may have left in a variant's
/// folder.
fn remove_stale_temporaries(dir: &Path) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let n = e.file_name().to_string_lossy().to_string();
        if n.starts_with('.') && n.contains(".tmp-") && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic".into()
    }
}

fn run_variant(
    v: &Variant,
    dir: &str,
    key: &str,
    opts: &BatchOptions,
    run_one: &RunOne,
    shard: &str,
) -> Record {
    let t = Instant::now();
    let mut rec = Record {
        name: v.name.clone(),
        row: v.row,
        status: Status::Failed,
        seed: v.seed,
        dir: dir.to_string(),
        files: Vec::new(),
        seconds: 0.0,
        error: None,
        error_kind: None,
        column: None,
        recipe_sha256: key.to_string(),
        shard: shard.to_string(),
        finished: 0.0,
    };
    let recipe = match &v.recipe {
        Ok(r) => r,
        Err(e) => {
            rec.error = Some(e.to_string());
            rec.error_kind = Some(e.kind().into());
            rec.column = e.column().map(str::to_string);
            rec.finished = now();
            return rec;
        }
    };
    let r = variant_recipe(recipe, &opts.out_dir, dir);
    remove_stale_temporaries(&opts.out_dir.join(dir));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_one(&r)))
        .unwrap_or_else(|p| Err(format!("internal error (a bug): {}", panic_text(&*p))));
    let files = result.and_then(|files| {
        let mut out = Vec::new();
        for f in files {
            let (sha256, size) =
                hash_file(&f).map_err(|e| format!("cannot read back {}: {e}", f.display()))?;
            let rel = f.strip_prefix(&opts.out_dir).unwrap_or(&f);
            let path = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().to_string())
                .collect::<Vec<_>>()
                .join("/");
            out.push(FileRecord { path, sha256, size });
        }
        out.sort_by(|a, b| a.path.cmp(&b.path));
        Ok(out)
    });
    match files {
        Ok(f) => {
            rec.status = Status::Ok;
            rec.files = f;
        }
        Err(e) => {
            rec.error = Some(e);
            rec.error_kind = Some("run".into());
        }
    }
    rec.seconds = t.elapsed().as_secs_f64();
    rec.finished = now();
    rec
}

/// What [`merge`] found.
#[derive(Clone, Debug, Serialize)]
pub struct MergeReport {
    /// Variants in `batch.json`.
    pub total: usize,
    /// With an `ok` record.
    pub ok: usize,
    /// Their latest record failed.
    pub failed: Vec<Record>,
    /// No record at all: (name, row).
    pub missing: Vec<(String, usize)>,
    /// Shard manifests read.
    pub manifests: Vec<String>,
    /// The merged manifest written (one line per variant with a record, in row order).
    pub merged: PathBuf,
}

/// Joins the manifests in `out_dir` into `merged.jsonl` (the latest record per variant, in
/// row order) and reports missing and failed variants against `batch.json`.
pub fn merge(out_dir: &Path) -> Result<MergeReport, String> {
    let info_path = out_dir.join("batch.json");
    let info: BatchInfo =
        serde_json::from_str(&std::fs::read_to_string(&info_path).map_err(|e| {
            format!(
                "cannot read {}: {e} (is this a batch output folder?)",
                info_path.display()
            )
        })?)
        .map_err(|e| format!("{}: {e}", info_path.display()))?;
    let mut manifests: Vec<String> = std::fs::read_dir(out_dir)
        .map_err(|e| format!("cannot read {}: {e}", out_dir.display()))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.starts_with("manifest") && n.ends_with(".jsonl"))
        .collect();
    manifests.sort();
    let latest = latest_records(read_manifests(out_dir));
    let mut lines = String::new();
    let mut ok = 0;
    let mut failed = Vec::new();
    let mut missing = Vec::new();
    for (name, row) in &info.variants_list {
        match latest.get(name) {
            None => missing.push((name.clone(), *row)),
            Some(r) => {
                lines.push_str(&serde_json::to_string(r).map_err(|e| e.to_string())?);
                lines.push('\n');
                if r.status == Status::Ok {
                    ok += 1;
                } else {
                    failed.push(r.clone());
                }
            }
        }
    }
    let merged = out_dir.join("merged.jsonl");
    write_atomic(&merged, lines.as_bytes())?;
    Ok(MergeReport {
        total: info.variants_list.len(),
        ok,
        failed,
        missing,
        manifests,
        merged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use tessera_design::variants::{expand, Template, VariantTable};

    const RECIPE: &str = "[input]\nmesh = \"demo:cube\"\n[[cut]]\nslabs = \"z:2\"\n[output]\npath = \"out/x.3mf\"\npreview = false\n";

    fn variants(csv: &str) -> Vec<Variant> {
        let t = Template::new(RECIPE, ".", "r.toml").unwrap();
        let tab = VariantTable::parse(csv, "v.csv").unwrap();
        expand(&t, &tab, &|_: &Path| true).unwrap()
    }

    /// Writes the recipe's text as its output; `mono` panics, `earth` fails.
    fn fake(r: &Recipe) -> Result<Vec<PathBuf>, String> {
        match &r.paint.palette {
            tessera_design::recipe::PaletteSpec::Named(n) if n == "mono" => panic!("boom"),
            tessera_design::recipe::PaletteSpec::Named(n) if n == "earth" => {
                return Err("no earth today".into())
            }
            _ => {}
        }
        let out = r.output_path();
        std::fs::create_dir_all(out.parent().unwrap()).unwrap();
        std::fs::write(&out, r.to_toml_string().unwrap()).unwrap();
        Ok(vec![out])
    }

    fn opts(dir: &Path) -> BatchOptions {
        BatchOptions {
            out_dir: dir.to_path_buf(),
            dir_template: "{name}".into(),
            jobs: 2,
            shard: Shard::WHOLE,
            force: false,
            recipe_file: "r.toml".into(),
            variants_file: "v.csv".into(),
            cancel: CancelToken::new(),
        }
    }

    #[test]
    fn failures_and_panics_are_recorded_and_torn_lines_skipped() {
        let dir = std::env::temp_dir().join(format!("tessera-runner-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let vs = variants("name,paint.palette\na,bauhaus\nb,mono\nc,earth\nd,ocean\ne,nope\n");
        let rep = run_batch(&vs, &opts(&dir), &fake, &NoBar).unwrap();
        assert_eq!(rep.ok, 2);
        let failed: Vec<(&str, Option<&str>)> = rep
            .failed
            .iter()
            .map(|r| (r.name.as_str(), r.error_kind.as_deref()))
            .collect();
        assert_eq!(
            failed,
            [
                ("b", Some("run")),
                ("c", Some("run")),
                ("e", Some("bad-value"))
            ]
        );
        assert!(rep.failed[0].error.as_deref().unwrap().contains("boom"));
        // A kill mid-append leaves a torn line: it is skipped, and the next record starts on
        // a line of its own.
        let m = dir.join("manifest.jsonl");
        let mut f = OpenOptions::new().append(true).open(&m).unwrap();
        f.write_all(b"{\"name\":\"a\",\"ro").unwrap();
        drop(f);
        let rep = run_batch(&vs, &opts(&dir), &fake, &NoBar).unwrap();
        assert_eq!((rep.ok, rep.skipped, rep.failed.len()), (0, 2, 3));
        let text = std::fs::read_to_string(&m).unwrap();
        assert_eq!(
            text.lines()
                .filter(|l| *l == "{\"name\":\"a\",\"ro")
                .count(),
            1
        );
        assert_eq!(read_manifests(&dir).len(), 5 + 3);
        let merged = merge(&dir).unwrap();
        assert_eq!(
            (merged.ok, merged.failed.len(), merged.missing.len()),
            (2, 3, 0)
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    struct NoBar;
    impl BatchProgress for NoBar {}

    #[test]
    fn dir_templates_stay_inside_outdir() {
        let vs = variants("name\nanna\n");
        assert_eq!(variant_dir("{row}-{name}", &vs[0]).unwrap(), "0001-anna");
        assert_eq!(variant_dir("orders/{name}", &vs[0]).unwrap(), "orders/anna");
        for bad in ["../{name}", "/abs/{name}", "{nme}", "", "a//b"] {
            assert!(variant_dir(bad, &vs[0]).is_err(), "{bad}");
        }
        let dir = std::env::temp_dir().join(format!("tessera-runner-t-{}", std::process::id()));
        let two = variants("name\nanna\nbob\n");
        let mut o = opts(&dir);
        o.dir_template = "same".into();
        assert!(run_batch(&two, &o, &fake, &NoBar)
            .unwrap_err()
            .contains("both"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
