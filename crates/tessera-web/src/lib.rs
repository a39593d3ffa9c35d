//! Tessera Studio's local web server: a page that edits a recipe live, shows the coloured
//! pieces in 3D and downloads the print.
//!
//! - [`serve`] runs the server until Ctrl-C; [`start`] starts it on a runtime of the caller's
//!   (the tests do, on an ephemeral port) and hands back its address.
//! - A session's state *is* a [`Recipe`]: the page sends the whole recipe (JSON) with every
//!   edit, the server answers with the pieces (JSON) and their geometry (binary, see
//!   [`geometry`]); the recipe exports as TOML for `tessera run` and loads back.
//! - Safety: loopback by default; uploads are limited in size and triangles and a bad one is
//!   a JSON error, never a dead server; every session has its own folder under the server's
//!   own temporary folder, removed when the session ends or the server stops; no request
//!   names a path (uploads are stored under a name the server picks, recipes that name a
//!   file ask the page to open that file).
//! - The newest cut request of a session wins: a newer request cancels the running one's
//!   token, and a request waiting for the running job is answered `409 superseded` without
//!   cutting as soon as a newer one arrives.
//!
//! The front end (web/) is embedded at build time (build.rs); without it the server serves a
//! page that says how to build it.

pub mod caps;
pub mod engine;
pub mod geometry;
pub mod standin;

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{DefaultBodyLimit, Path as UrlPath, Query, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{delete, get, post};
use axum::{Json, Router};
use engine::{CancelToken, EngineError, Input, Product};
use serde::Deserialize;
use serde_json::{json, Value};
use std::collections::HashMap;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tessera_design::recipe::Flavor;
use tessera_design::Recipe;

mod assets {
    include!(concat!(env!("OUT_DIR"), "/assets.rs"));
}

/// How the server runs.
#[derive(Clone, Debug)]
pub struct ServeOptions {
    /// Address to bind (default `127.0.0.1`: this machine only).
    pub host: String,
    /// Port (0: any free port).
    pub port: u16,
    /// Largest upload in bytes (default 256 MiB).
    pub max_upload_bytes: usize,
    /// Most triangles in a model (default 3,000,000).
    pub max_triangles: usize,
    /// Most sessions at once (default 64; the oldest idle one is dropped for a new one).
    pub max_sessions: usize,
    /// A session idle this long is removed with its files (default 2 hours).
    pub session_idle: Duration,
    /// Where the server's temporary folder is made (default: the system's temp folder).
    pub temp_parent: Option<PathBuf>,
    /// How long stopping waits for open connections to finish (default 3 s); connections
    /// still open then (a browser's or a proxy's idle keep-alive) are dropped, so Ctrl-C or
    /// SIGTERM always ends the server.
    pub shutdown_grace: Duration,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            host: "127.0.0.1".into(),
            port: 7878,
            max_upload_bytes: 256 << 20,
            max_triangles: 3_000_000,
            max_sessions: 64,
            session_idle: Duration::from_secs(2 * 3600),
            temp_parent: None,
            shutdown_grace: Duration::from_secs(3),
        }
    }
}

/// Errors starting the server.
#[derive(Debug, thiserror::Error)]
pub enum WebError {
    /// The address could not be bound.
    #[error("cannot listen on {addr}: {source} (is another server using the port? try --port)")]
    Bind {
        /// host:port.
        addr: String,
        /// Why.
        source: std::io::Error,
    },
    /// The temporary folder could not be made.
    #[error("cannot create the server's temporary folder {path}: {source}")]
    Temp {
        /// The folder.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Something else in the runtime.
    #[error("{0}")]
    Runtime(String),
}

/// The server's own temporary folder, removed when dropped.
struct TempRoot(PathBuf);

impl Drop for TempRoot {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn random_hex() -> String {
    use std::hash::{BuildHasher, Hasher};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let mut out = String::new();
    for k in 0..2u64 {
        let mut h = std::collections::hash_map::RandomState::new().build_hasher();
        h.write_u64(COUNTER.fetch_add(1, Ordering::Relaxed));
        h.write_u64(k);
        h.write_u128(
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_nanos())
                .unwrap_or(0),
        );
        out.push_str(&format!("{:016x}", h.finish()));
    }
    out
}

/// Where a session's model came from.
#[derive(Clone, Debug)]
enum Source {
    /// `demo:SPEC`.
    Demo(String),
    /// An upload stored at `path` (inside the session's folder); `name` as the user had it.
    File { path: PathBuf, name: String },
}

impl Source {
    fn spec(&self) -> String {
        match self {
            Source::Demo(d) => format!("demo:{d}"),
            Source::File { path, .. } => path.display().to_string(),
        }
    }
    /// What the recipe's `input.mesh` says (the user's own file name, or the demo).
    fn recipe_name(&self) -> String {
        match self {
            Source::Demo(d) => format!("demo:{d}"),
            Source::File { name, .. } => name.clone(),
        }
    }
    fn title(&self) -> String {
        let n = match self {
            Source::Demo(d) => d.split('?').next().unwrap_or("demo").to_string(),
            Source::File { name, .. } => Path::new(name)
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_else(|| "model".into()),
        };
        let n: String = n
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                    c
                } else {
                    '-'
                }
            })
            .take(60)
            .collect();
        if n.is_empty() {
            "model".into()
        } else {
            n
        }
    }
}

#[derive(Default)]
struct SessionState {
    source: Option<Source>,
    input: Option<Arc<Input>>,
    cut_cache: Option<(String, engine::Cut)>,
    product: Option<Arc<Product>>,
    recipe: Option<Recipe>,
    geometry_rev: u64,
    geometry_key: String,
}

struct Session {
    dir: PathBuf,
    last_used: Mutex<Instant>,
    /// The number of the session's newest request (a watch, so waiting requests see a newer one).
    latest: tokio::sync::watch::Sender<u64>,
    cancel: Mutex<CancelToken>,
    compute: tokio::sync::Mutex<()>,
    state: Mutex<SessionState>,
}

impl Session {
    fn touch(&self) {
        *self.last_used.lock().unwrap() = Instant::now();
    }
    /// A new request: cancels the running one and returns this one's number and token.
    fn begin(&self) -> (u64, CancelToken) {
        let mut gen = 0;
        self.latest.send_modify(|v| {
            *v += 1;
            gen = *v;
        });
        let token = CancelToken::new();
        let old = std::mem::replace(&mut *self.cancel.lock().unwrap(), token.clone());
        old.cancel();
        (gen, token)
    }
    fn is_latest(&self, gen: u64) -> bool {
        *self.latest.borrow() == gen
    }
    /// Waits for the session's compute slot as request `gen`; `None` as soon as a newer
    /// request has begun (before or while waiting), so an overtaken request never queues
    /// behind the running job.
    async fn acquire(&self, gen: u64) -> Option<tokio::sync::MutexGuard<'_, ()>> {
        let mut rx = self.latest.subscribe();
        let guard = tokio::select! {
            g = self.compute.lock() => g,
            // The sender lives as long as the session (we hold it): this ends on a newer request.
            _ = rx.wait_for(|v| *v != gen) => return None,
        };
        self.is_latest(gen).then_some(guard)
    }
}

struct AppState {
    opts: ServeOptions,
    root: Arc<TempRoot>,
    sessions: Mutex<HashMap<String, Arc<Session>>>,
}

/// An error answer: `{"error": "...", "code": "..."}` with a status.
#[derive(Debug)]
struct ApiError {
    status: StatusCode,
    code: &'static str,
    message: String,
}

impl ApiError {
    fn new(status: StatusCode, code: &'static str, message: impl Into<String>) -> Self {
        ApiError {
            status,
            code,
            message: message.into(),
        }
    }
    fn renamed(mut self, from: &str, to: &str) -> Self {
        self.message = self.message.replace(from, to);
        self
    }
    fn bad(message: impl Into<String>) -> Self {
        Self::new(StatusCode::UNPROCESSABLE_ENTITY, "invalid", message)
    }
}

impl From<EngineError> for ApiError {
    fn from(e: EngineError) -> Self {
        match e {
            EngineError::Cancelled => ApiError::new(
                StatusCode::CONFLICT,
                "superseded",
                "a newer request replaced this one",
            ),
            EngineError::Failed(m) => ApiError::bad(m),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (
            self.status,
            Json(json!({ "error": self.message, "code": self.code })),
        )
            .into_response()
    }
}

type ApiResult<T> = Result<T, ApiError>;

/// A running server (from [`start`]).
pub struct Server {
    /// The bound address.
    pub addr: SocketAddr,
    shutdown: Option<tokio::sync::oneshot::Sender<()>>,
    join: tokio::task::JoinHandle<()>,
    reaper: tokio::task::JoinHandle<()>,
    state: Arc<AppState>,
    root: Arc<TempRoot>,
}

impl Server {
    /// `http://host:port/`.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }
    /// The server's temporary folder (every session's files are below it).
    pub fn temp_dir(&self) -> &Path {
        &self.root.0
    }
    /// Stops accepting, lets open requests finish for at most
    /// [`ServeOptions::shutdown_grace`] (then drops the connections still open), cancels the
    /// sessions' jobs and removes the temporary folder.
    pub async fn stop(mut self) {
        if let Some(tx) = self.shutdown.take() {
            let _ = tx.send(());
        }
        let grace = self.state.opts.shutdown_grace;
        if tokio::time::timeout(grace, &mut self.join).await.is_err() {
            self.join.abort();
            let _ = (&mut self.join).await;
        }
        self.reaper.abort();
        let sessions: Vec<_> = self.state.sessions.lock().unwrap().drain().collect();
        for (_, s) in sessions {
            s.cancel.lock().unwrap().cancel();
            let _ = std::fs::remove_dir_all(&s.dir);
        }
        // A request cut off by the grace still holds the state (and so the folder) until
        // the runtime ends: remove the folder now.
        let _ = std::fs::remove_dir_all(&self.root.0);
    }
}

/// Starts the server on the current tokio runtime.
pub async fn start(opts: ServeOptions) -> Result<Server, WebError> {
    let parent = opts.temp_parent.clone().unwrap_or_else(std::env::temp_dir);
    let root = parent.join(format!(
        "tessera-studio-{}-{}",
        std::process::id(),
        &random_hex()[..8]
    ));
    std::fs::create_dir_all(&root).map_err(|e| WebError::Temp {
        path: root.display().to_string(),
        source: e,
    })?;
    let root = Arc::new(TempRoot(root));
    let addr_text = if opts.host.contains(':') && !opts.host.starts_with('[') {
        format!("[{}]:{}", opts.host, opts.port)
    } else {
        format!("{}:{}", opts.host, opts.port)
    };
    let listener = tokio::net::TcpListener::bind(&addr_text)
        .await
        .map_err(|e| WebError::Bind {
            addr: addr_text.clone(),
            source: e,
        })?;
    let addr = listener.local_addr().map_err(|e| WebError::Bind {
        addr: addr_text,
        source: e,
    })?;
    let state = Arc::new(AppState {
        opts,
        root: root.clone(),
        sessions: Mutex::new(HashMap::new()),
    });
    let app = router(state.clone());
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let reaper = {
        let state = state.clone();
        tokio::spawn(async move {
            loop {
                tokio::time::sleep(Duration::from_secs(60)).await;
                reap(&state);
            }
        })
    };
    let join = tokio::spawn(async move {
        let _ = axum::serve(listener, app)
            .with_graceful_shutdown(async move {
                let _ = rx.await;
            })
            .await;
    });
    Ok(Server {
        addr,
        shutdown: Some(tx),
        join,
        reaper,
        state,
        root,
    })
}

/// Runs the server until Ctrl-C (or SIGTERM), then removes its temporary folder. `ready`
/// gets the page's address once it is listening.
pub fn serve(opts: ServeOptions, ready: impl FnOnce(&str)) -> Result<(), WebError> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| WebError::Runtime(e.to_string()))?;
    rt.block_on(async move {
        let server = start(opts).await?;
        ready(&server.url());
        #[cfg(unix)]
        let term = async {
            use tokio::signal::unix::{signal, SignalKind};
            match signal(SignalKind::terminate()) {
                Ok(mut s) => {
                    s.recv().await;
                }
                Err(_) => std::future::pending::<()>().await,
            }
        };
        #[cfg(not(unix))]
        let term = std::future::pending::<()>();
        tokio::select! {
            _ = tokio::signal::ctrl_c() => {}
            _ = term => {}
        }
        server.stop().await;
        Ok(())
    })
}

fn reap(state: &AppState) {
    let idle = state.opts.session_idle;
    let mut gone = Vec::new();
    state.sessions.lock().unwrap().retain(|_, s| {
        let keep = s.last_used.lock().unwrap().elapsed() < idle;
        if !keep {
            gone.push(s.clone());
        }
        keep
    });
    for s in gone {
        s.cancel.lock().unwrap().cancel();
        let _ = std::fs::remove_dir_all(&s.dir);
    }
}

fn router(state: Arc<AppState>) -> Router {
    let limit = state.opts.max_upload_bytes;
    Router::new()
        .route("/api/health", get(|| async { Json(json!({"ok": true})) }))
        .route("/api/info", get(info))
        .route("/api/sessions", post(create_session))
        .route("/api/sessions/{id}", delete(delete_session))
        .route("/api/sessions/{id}/upload", post(upload))
        .route("/api/sessions/{id}/demo", post(load_demo))
        .route("/api/sessions/{id}/cut", post(cut))
        .route("/api/sessions/{id}/recipe", post(load_recipe))
        .route("/api/sessions/{id}/export/{kind}", get(export))
        .route("/api/sessions/{id}/caps/{n}", get(cap_svg))
        .fallback(static_file)
        .layer(DefaultBodyLimit::max(limit.saturating_add(1)))
        .with_state(state)
}

async fn static_file(uri: axum::http::Uri) -> Response {
    let path = uri.path().trim_start_matches('/');
    let path = if path.is_empty() { "index.html" } else { path };
    if path.starts_with("api/") {
        return ApiError::new(StatusCode::NOT_FOUND, "not_found", "no such API endpoint")
            .into_response();
    }
    let found = assets::ASSETS
        .iter()
        .find(|(p, _, _)| *p == path)
        .or_else(|| assets::ASSETS.iter().find(|(p, _, _)| *p == "index.html"));
    match found {
        Some((_, mime, body)) => {
            let mut h = HeaderMap::new();
            h.insert(header::CONTENT_TYPE, HeaderValue::from_static(mime));
            if path.starts_with("assets/") {
                h.insert(
                    header::CACHE_CONTROL,
                    HeaderValue::from_static("public, max-age=31536000, immutable"),
                );
            }
            (h, *body).into_response()
        }
        None => (
            [(header::CONTENT_TYPE, "text/html; charset=utf-8")],
            assets::FALLBACK_PAGE,
        )
            .into_response(),
    }
}

async fn info(State(st): State<Arc<AppState>>) -> Json<Value> {
    let palettes: Vec<Value> = tessera_design::Palette::builtin_names()
        .into_iter()
        .filter_map(|n| {
            let p = tessera_design::Palette::builtin(n).ok()?;
            Some(json!({
                "name": n,
                "colors": p.colors.iter().map(|c| json!({"name": c.name, "hex": c.hex()})).collect::<Vec<_>>(),
            }))
        })
        .collect();
    Json(json!({
        "demos": tessera_mesh::demo::NAMES.iter().map(|(n, d)| json!({"name": n, "about": d})).collect::<Vec<_>>(),
        "palettes": palettes,
        "cut_kinds": tessera_design::recipe::CutKind::ALL.iter().map(|k| k.key()).collect::<Vec<_>>(),
        "limits": {"max_upload_bytes": st.opts.max_upload_bytes, "max_triangles": st.opts.max_triangles},
        "frontend_built": assets::BUILT,
    }))
}

async fn create_session(State(st): State<Arc<AppState>>) -> ApiResult<Json<Value>> {
    let id = random_hex();
    let dir = st.root.0.join(&id);
    std::fs::create_dir_all(&dir).map_err(|e| {
        ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "temp",
            format!("cannot create the session's folder: {e}"),
        )
    })?;
    let session = Arc::new(Session {
        dir,
        last_used: Mutex::new(Instant::now()),
        latest: tokio::sync::watch::Sender::new(0),
        cancel: Mutex::new(CancelToken::new()),
        compute: tokio::sync::Mutex::new(()),
        state: Mutex::new(SessionState::default()),
    });
    let dropped = {
        let mut map = st.sessions.lock().unwrap();
        let mut dropped = None;
        if map.len() >= st.opts.max_sessions {
            if let Some(oldest) = map
                .iter()
                .min_by_key(|(_, s)| *s.last_used.lock().unwrap())
                .map(|(k, _)| k.clone())
            {
                dropped = map.remove(&oldest);
            }
        }
        map.insert(id.clone(), session);
        dropped
    };
    if let Some(s) = dropped {
        s.cancel.lock().unwrap().cancel();
        let _ = std::fs::remove_dir_all(&s.dir);
    }
    Ok(Json(json!({ "id": id })))
}

fn session(st: &AppState, id: &str) -> ApiResult<Arc<Session>> {
    let s = st.sessions.lock().unwrap().get(id).cloned().ok_or_else(|| {
        ApiError::new(
            StatusCode::NOT_FOUND,
            "no_session",
            "this session has ended (the server was restarted or it was idle too long): reload the page",
        )
    })?;
    s.touch();
    Ok(s)
}

async fn delete_session(
    State(st): State<Arc<AppState>>,
    UrlPath(id): UrlPath<String>,
) -> ApiResult<Json<Value>> {
    let s = st.sessions.lock().unwrap().remove(&id);
    match s {
        Some(s) => {
            s.cancel.lock().unwrap().cancel();
            let _ = std::fs::remove_dir_all(&s.dir);
            Ok(Json(json!({"deleted": true})))
        }
        None => Err(ApiError::new(
            StatusCode::NOT_FOUND,
            "no_session",
            "no such session",
        )),
    }
}

/// The input's description for the page.
fn input_json(src: &Source, inp: &Input) -> Value {
    let m = inp.mesh();
    let bb = m.bbox();
    let rep = &inp.loaded.repair;
    json!({
        "name": src.recipe_name(),
        "format": inp.loaded.format,
        "triangles_read": inp.loaded.input_triangles,
        "triangles": m.triangles.len(),
        "vertices": m.positions.len(),
        "volume": m.volume(),
        "bbox": {"min": bb.min, "max": bb.max},
        "repair": rep,
        "repair_lines": rep.lines(),
        "notes": inp.loaded.notes,
        "closed": rep.remaining.is_empty(),
    })
}

/// Loads `src` into the session (after the limits were checked on what could be checked).
async fn open_source(
    st: &AppState,
    s: &Arc<Session>,
    src: Source,
    repair: tessera_repair::RepairOptions,
) -> ApiResult<Value> {
    // Opening a model supersedes any cut still running on the old one.
    let _ = s.begin();
    let _guard = s.compute.lock().await;
    let spec = src.spec();
    let max = st.opts.max_triangles;
    let shown = src.recipe_name();
    let spec2 = spec.clone();
    let shown2 = shown.clone();
    let inp = tokio::task::spawn_blocking(move || engine::load(&spec2, &shown2, &repair))
        .await
        .map_err(|e| ApiError::bad(format!("the model could not be read: {e}")))?
        // Name the user's file, not where the server keeps it.
        .map_err(|e| ApiError::from(e).renamed(&spec, &shown))?;
    if inp.loaded.input_triangles > max {
        return Err(too_many(inp.loaded.input_triangles, max));
    }
    let info = input_json(&src, &inp);
    let mut state = s.state.lock().unwrap();
    if let Some(Source::File { path, .. }) = &state.source {
        if !matches!(&src, Source::File { path: p, .. } if p == path) {
            let _ = std::fs::remove_file(path);
        }
    }
    state.source = Some(src);
    state.input = Some(Arc::new(inp));
    state.cut_cache = None;
    state.product = None;
    state.geometry_key.clear();
    Ok(info)
}

fn too_many(n: usize, max: usize) -> ApiError {
    ApiError::new(
        StatusCode::PAYLOAD_TOO_LARGE,
        "too_many_triangles",
        format!("the model has {n} triangles; this server takes at most {max} (start it with a higher --max-triangles, or simplify the model)"),
    )
}

#[derive(Deserialize)]
struct UploadQuery {
    name: Option<String>,
}

async fn upload(
    State(st): State<Arc<AppState>>,
    UrlPath(id): UrlPath<String>,
    Query(q): Query<UploadQuery>,
    body: Result<Bytes, BytesRejection>,
) -> ApiResult<Json<Value>> {
    let s = session(&st, &id)?;
    let max = st.opts.max_upload_bytes;
    let body = body.map_err(|_| {
        ApiError::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            "too_large",
            format!(
                "the file is larger than this server takes ({} MB; start it with a higher --max-upload-mb)",
                max >> 20
            ),
        )
    })?;
    if body.len() > max {
        return Err(ApiError::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            "too_large",
            format!(
                "the file is {:.1} MB; this server takes at most {} MB",
                body.len() as f64 / 1048576.0,
                max >> 20
            ),
        ));
    }
    if body.is_empty() {
        return Err(ApiError::bad("the file is empty (0 bytes)"));
    }
    let name = q.name.unwrap_or_else(|| "model.stl".into());
    let name: String = Path::new(&name)
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "model.stl".into())
        .chars()
        .filter(|c| !c.is_control())
        .take(120)
        .collect();
    let ext = Path::new(&name)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if !["stl", "obj", "ply", "off", "3mf"].contains(&ext.as_str()) {
        return Err(ApiError::bad(format!(
            "'{name}' is not a mesh file this app reads: open an .stl, .obj, .ply, .off or .3mf file"
        )));
    }
    // A binary STL's header gives its triangle count: refuse a huge one before parsing (when
    // the size agrees with it; otherwise the reader says what is wrong with the file).
    if ext == "stl" && body.len() >= 84 {
        let n = u32::from_le_bytes([body[80], body[81], body[82], body[83]]) as usize;
        if n > st.opts.max_triangles && body.len() as u64 == 84 + 50 * n as u64 {
            return Err(too_many(n, st.opts.max_triangles));
        }
    }
    let path = s.dir.join(format!("upload-{}.{ext}", &random_hex()[..8]));
    std::fs::write(&path, &body).map_err(|e| {
        ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "temp",
            format!("cannot store the upload: {e}"),
        )
    })?;
    let repair = current_repair(&s);
    let src = Source::File {
        path: path.clone(),
        name,
    };
    match open_source(&st, &s, src, repair).await {
        Ok(v) => Ok(Json(v)),
        Err(e) => {
            let _ = std::fs::remove_file(&path);
            Err(e)
        }
    }
}

fn current_repair(s: &Session) -> tessera_repair::RepairOptions {
    s.state
        .lock()
        .unwrap()
        .recipe
        .as_ref()
        .and_then(|r| r.repair.clone())
        .unwrap_or_default()
}

#[derive(Deserialize)]
struct DemoBody {
    /// `vase`, `vase?segments=256`, …
    name: String,
}

/// Checks a demo spec against the triangle limit before building it.
fn check_demo(spec: &str, max: usize) -> ApiResult<()> {
    let (name, query) = spec.split_once('?').unwrap_or((spec, ""));
    if !tessera_mesh::demo::NAMES.iter().any(|(n, _)| *n == name) {
        return Err(ApiError::bad(format!(
            "unknown demo model '{name}'; available: {}",
            tessera_mesh::demo::NAMES
                .iter()
                .map(|n| n.0)
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    for kv in query.split('&') {
        if let Some((k, v)) = kv.split_once('=') {
            let n: usize = v.parse().unwrap_or(0);
            let tris = match k {
                "segments" => tessera_mesh::demo::triangle_count(name, n.min(100_000)),
                "triangles" => n,
                _ => 0,
            };
            if tris > max {
                return Err(too_many(tris, max));
            }
        }
    }
    Ok(())
}

async fn load_demo(
    State(st): State<Arc<AppState>>,
    UrlPath(id): UrlPath<String>,
    body: Result<Json<DemoBody>, axum::extract::rejection::JsonRejection>,
) -> ApiResult<Json<Value>> {
    let s = session(&st, &id)?;
    let Json(b) =
        body.map_err(|e| ApiError::bad(format!("expected {{\"name\": \"vase\"}}: {e}")))?;
    let spec = b.name.trim().trim_start_matches("demo:").to_string();
    check_demo(&spec, st.opts.max_triangles)?;
    let repair = current_repair(&s);
    Ok(Json(
        open_source(&st, &s, Source::Demo(spec), repair).await?,
    ))
}

/// Refuses a Voronoi set that names a seeds file (`seeds=FILE`): parsing it reads that
/// path, and no request may make the server read a path. `voronoi` is each `[[cut]]`'s
/// `voronoi` text, checked before the recipe is parsed (parsing validates the sets).
fn refuse_seed_files<'a>(voronoi: impl IntoIterator<Item = &'a str>) -> ApiResult<()> {
    for text in voronoi {
        let names_file = text
            .split(',')
            .any(|kv| kv.split_once('=').is_some_and(|(k, _)| k.trim() == "seeds"));
        if names_file {
            return Err(ApiError::bad(format!(
                "the Studio does not read seed files (voronoi = \"{text}\"): give count= and seed= \
                 (or run the recipe with `tessera run`, which reads the file)"
            )));
        }
    }
    Ok(())
}

/// Parses the page's recipe (JSON) in words.
fn recipe_from_json(v: Value, s: &Session) -> ApiResult<Recipe> {
    if let Some(cuts) = v.get("cut").and_then(Value::as_array) {
        refuse_seed_files(
            cuts.iter()
                .filter_map(|c| c.get("voronoi").and_then(Value::as_str)),
        )?;
    }
    let mut recipe: Recipe = serde_json::from_value(v)
        .map_err(|e| ApiError::bad(format!("the recipe is not valid: {e}")))?;
    recipe.base_dir = s.dir.clone();
    // The server decides where files go: never a path from the page.
    recipe.output.path = "studio.3mf".into();
    if recipe.input.mesh.trim().is_empty() {
        recipe.input.mesh = "model".into();
    }
    recipe
        .validate()
        .map_err(|e| ApiError::bad(e.to_string()))?;
    Ok(recipe)
}

/// `POST /cut`: the recipe in, the pieces out (see [`geometry::frame`]).
#[derive(Deserialize)]
struct CutQuery {
    /// The geometry revision the page shows: geometry is sent when the current one differs.
    have: Option<u64>,
    /// The page draws a stand-in of at most this many triangles while something moves: send
    /// one with the geometry (see [`standin`]).
    lod: Option<u32>,
}

async fn cut(
    State(st): State<Arc<AppState>>,
    UrlPath(id): UrlPath<String>,
    Query(q): Query<CutQuery>,
    body: Result<Json<Value>, axum::extract::rejection::JsonRejection>,
) -> ApiResult<Response> {
    let t0 = Instant::now();
    let s = session(&st, &id)?;
    let Json(v) = body.map_err(|e| ApiError::bad(format!("expected a recipe as JSON: {e}")))?;
    let (gen, token) = s.begin();
    let recipe = recipe_from_json(v, &s)?;
    // Wait for the running job, unless a newer request comes first: then this one is answered
    // `409 superseded` at once (the page may send an edit per pointer event; none of them
    // queues behind the running job but the newest).
    let Some(_guard) = s.acquire(gen).await else {
        return Err(EngineError::Cancelled.into());
    };
    let waited = t0.elapsed();
    let (input, source, cached, last_geometry_key, last_rev) = {
        let state = s.state.lock().unwrap();
        (
            state.input.clone(),
            state.source.clone(),
            state.cut_cache.clone(),
            state.geometry_key.clone(),
            state.geometry_rev,
        )
    };
    let (Some(mut input), Some(source)) = (input, source) else {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "no_model",
            "open a model first (a file or a demo)",
        ));
    };
    // Repair options changed: load and repair again.
    let repair = recipe.repair.clone().unwrap_or_default();
    let mut reloaded = None;
    if repair != input.repair_options {
        let spec = source.spec();
        let shown = source.recipe_name();
        let r2 = repair.clone();
        let inp = tokio::task::spawn_blocking(move || engine::load(&spec, &shown, &r2))
            .await
            .map_err(|e| ApiError::bad(e.to_string()))??;
        input = Arc::new(inp);
        reloaded = Some(input.clone());
    }
    let key = engine::cut_key(&recipe);
    let hit = cached
        .filter(|(k, _)| *k == key && reloaded.is_none())
        .map(|(_, c)| c);
    let recipe2 = recipe.clone();
    let tok = token.clone();
    let inp2 = input.clone();
    let cut_was_cached = hit.is_some();
    let t1 = Instant::now();
    let (product, cut_arc) = tokio::task::spawn_blocking(move || -> Result<_, EngineError> {
        let p = match hit {
            Some(c) => engine::repaint(&recipe2, c, &tok)?,
            None => engine::build(&recipe2, &inp2, &tok)?,
        };
        let c = p.cached();
        Ok((p, c))
    })
    .await
    .map_err(|e| ApiError::bad(format!("the cut failed: {e}")))??;
    let compute = t1.elapsed();
    if !s.is_latest(gen) {
        // Still cache the cut: the next request may well want the same.
        let mut state = s.state.lock().unwrap();
        state.cut_cache = Some((key, cut_arc));
        return Err(EngineError::Cancelled.into());
    }
    let geometry_key = format!(
        "{key}|{}",
        serde_json::to_string(&recipe.layout).unwrap_or_default()
    );
    let page_is_behind = q.have.is_some_and(|h| h != last_rev);
    let send_geometry = geometry_key != last_geometry_key || reloaded.is_some() || page_is_behind;
    let product = Arc::new(product);
    let rev = {
        let mut state = s.state.lock().unwrap();
        if let Some(i) = reloaded {
            state.input = Some(i);
        }
        state.cut_cache = Some((key, cut_arc));
        state.product = Some(product.clone());
        let mut r = recipe.clone();
        r.input.mesh = source.recipe_name();
        state.recipe = Some(r);
        if send_geometry {
            state.geometry_rev += 1;
            state.geometry_key = geometry_key;
        }
        state.geometry_rev
    };
    let meta = geometry::summary(&product, &recipe, rev, send_geometry)?;
    let mut meta = meta;
    meta["timing_ms"] = json!({
        "waited": waited.as_secs_f64() * 1e3,
        "compute": compute.as_secs_f64() * 1e3,
        "total": t0.elapsed().as_secs_f64() * 1e3,
        "cut_cached": cut_was_cached,
    });
    meta["input"] = input_json(&source, &input);
    let standin = match q.lod {
        Some(budget) if send_geometry => {
            let p = product.clone();
            let t = Instant::now();
            let st =
                tokio::task::spawn_blocking(move || standin::stand_in(p.shown(), budget as usize))
                    .await
                    .map_err(|e| ApiError::bad(format!("the stand-in failed: {e}")))?;
            if let Some(st) = &st {
                meta["standin"] = json!({
                    "triangles": st.iter().map(|(_, t)| t.len()).sum::<usize>(),
                    "ms": t.elapsed().as_secs_f64() * 1e3,
                });
            }
            st
        }
        _ => None,
    };
    meta["timing_ms"]["total"] = json!(t0.elapsed().as_secs_f64() * 1e3);
    let bytes = geometry::frame(
        &meta,
        send_geometry.then_some(&*product),
        standin.as_deref(),
    );
    Ok((
        [(header::CONTENT_TYPE, "application/x-tessera-frame")],
        bytes,
    )
        .into_response())
}

/// `POST /recipe`: a recipe TOML from the page (a saved session) becomes the session's.
async fn load_recipe(
    State(st): State<Arc<AppState>>,
    UrlPath(id): UrlPath<String>,
    body: Result<Bytes, BytesRejection>,
) -> ApiResult<Json<Value>> {
    let s = session(&st, &id)?;
    let body = body.map_err(|e| ApiError::bad(e.to_string()))?;
    let text = std::str::from_utf8(&body)
        .map_err(|_| ApiError::bad("the recipe is not a text file (UTF-8 TOML expected)"))?;
    if let Ok(doc) = text.parse::<toml::Table>() {
        if let Some(cuts) = doc.get("cut").and_then(toml::Value::as_array) {
            refuse_seed_files(
                cuts.iter()
                    .filter_map(|c| c.get("voronoi").and_then(toml::Value::as_str)),
            )?;
        }
    }
    let recipe = Recipe::from_toml_str(text, &s.dir)
        .map_err(|e| ApiError::bad(format!("the recipe cannot be used: {e}")))?;
    let mesh = recipe.input.mesh.clone();
    let mut opened = Value::Null;
    let mut needs = Value::Null;
    if let Some(d) = mesh.strip_prefix("demo:") {
        check_demo(d, st.opts.max_triangles)?;
        let repair = recipe.repair.clone().unwrap_or_default();
        opened = open_source(&st, &s, Source::Demo(d.to_string()), repair).await?;
    } else {
        // Never read a path a request names: the page asks the user for that file.
        let current = s
            .state
            .lock()
            .unwrap()
            .source
            .as_ref()
            .map(Source::recipe_name);
        if current.as_deref() != Some(mesh.as_str()) {
            needs = json!(Path::new(&mesh)
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or(mesh.clone()));
        }
    }
    let recipe_json =
        serde_json::to_value(&recipe).map_err(|e| ApiError::bad(format!("recipe: {e}")))?;
    Ok(Json(
        json!({ "recipe": recipe_json, "input": opened, "needs_model": needs }),
    ))
}

/// Files of a folder export without the folder's name.
fn strip_folder(files: Vec<(String, Vec<u8>)>) -> Vec<(String, Vec<u8>)> {
    files
        .into_iter()
        .map(|(n, b)| (n.rsplit('/').next().unwrap_or(&n).to_string(), b))
        .collect()
}

fn zip_files(files: &[(String, Vec<u8>)]) -> ApiResult<Vec<u8>> {
    use std::io::Write;
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in files {
        w.start_file(name.as_str(), opts)
            .and_then(|_| w.write_all(bytes).map_err(Into::into))
            .map_err(|e| ApiError::bad(format!("zip: {e}")))?;
    }
    Ok(w.finish()
        .map_err(|e| ApiError::bad(format!("zip: {e}")))?
        .into_inner())
}

/// `GET /export/{kind}`: the last cut product as a file.
async fn export(
    State(st): State<Arc<AppState>>,
    UrlPath((id, kind)): UrlPath<(String, String)>,
) -> ApiResult<Response> {
    let s = session(&st, &id)?;
    let (product, recipe, source, input) = {
        let state = s.state.lock().unwrap();
        (
            state.product.clone(),
            state.recipe.clone(),
            state.source.clone(),
            state.input.clone(),
        )
    };
    let (Some(product), Some(recipe), Some(source), Some(input)) = (product, recipe, source, input)
    else {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "nothing_to_export",
            "open a model and cut it first",
        ));
    };
    let title = source.title();
    let dir = s.dir.clone();
    let kind2 = kind.clone();
    let out = tokio::task::spawn_blocking(move || -> ApiResult<(Vec<u8>, &'static str, String)> {
        let name = source.recipe_name();
        let run = |what| engine::export(what, &product, &recipe, &input, &name, &title, &dir);
        let only = |files: Vec<(String, Vec<u8>)>, ext: &str| {
            files
                .into_iter()
                .find(|(n, _)| n.ends_with(ext))
                .map(|(_, b)| b)
                .ok_or_else(|| ApiError::bad(format!("the {ext} file was not written")))
        };
        Ok(match kind2.as_str() {
            // The default 3MF is the universal file (PrusaSlicer, Bambu Studio, OrcaSlicer;
            // docs/slicers.md); `3mf-cura` the standard one Cura splits into parts.
            // `3mf-prusa` is an older name of the universal file.
            "3mf" | "3mf-prusa" | "3mf-cura" => {
                let flavor = if kind2 == "3mf-cura" {
                    Flavor::Standard
                } else {
                    Flavor::Prusa
                };
                let suffix = if flavor == Flavor::Standard { "-cura" } else { "" };
                (
                    only(run(engine::Export::ThreeMf(flavor))?, ".3mf")?,
                    "model/3mf",
                    format!("{title}{suffix}.3mf"),
                )
            }
            "glb" => (
                only(run(engine::Export::Glb)?, ".glb")?,
                "model/gltf-binary",
                format!("{title}.glb"),
            ),
            "stl-zip" => (
                zip_files(&strip_folder(run(engine::Export::StlFolder)?))?,
                "application/zip",
                format!("{title}-pieces.zip"),
            ),
            "obj" => (
                zip_files(&run(engine::Export::Obj)?)?,
                "application/zip",
                format!("{title}-obj.zip"),
            ),
            "png" | "png-exploded" => (
                engine::preview_png(&product, &input, &recipe, kind2 == "png-exploded")?,
                "image/png",
                format!("{title}-preview.png"),
            ),
            "recipe" => {
                let mut r = recipe.clone();
                r.output.path = format!("out/{title}.3mf");
                r.output.flavor = recipe.output.flavor;
                (
                    r.to_toml_string()
                        .map_err(|e| ApiError::bad(e.to_string()))?
                        .into_bytes(),
                    "application/toml",
                    format!("{title}.toml"),
                )
            }
            "summary" => {
                let v = geometry::summary(&product, &recipe, 0, false)?;
                (
                    serde_json::to_vec_pretty(&v).unwrap_or_default(),
                    "application/json",
                    format!("{title}-summary.json"),
                )
            }
            other => {
                return Err(ApiError::new(
                    StatusCode::NOT_FOUND,
                    "unknown_export",
                    format!("unknown export '{other}'; available: 3mf, 3mf-cura, stl-zip, obj, glb, png, png-exploded, recipe, summary"),
                ))
            }
        })
    })
    .await
    .map_err(|e| ApiError::bad(e.to_string()))??;
    let (bytes, mime, filename) = out;
    let mut h = HeaderMap::new();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static(mime));
    if let Ok(v) = HeaderValue::from_str(&format!("attachment; filename=\"{filename}\"")) {
        h.insert(header::CONTENT_DISPOSITION, v);
    }
    Ok((h, bytes).into_response())
}

/// `GET /caps/{n}`: cap `n` (0-based, in the cut's cap list) as an SVG figure.
async fn cap_svg(
    State(st): State<Arc<AppState>>,
    UrlPath((id, n)): UrlPath<(String, String)>,
) -> ApiResult<Response> {
    let s = session(&st, &id)?;
    let n: usize = n
        .trim_end_matches(".svg")
        .parse()
        .map_err(|_| ApiError::bad("a cap number is expected"))?;
    let product = s.state.lock().unwrap().product.clone();
    let Some(product) = product else {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "nothing_cut",
            "cut the model first",
        ));
    };
    let Some(cap) = product.cut.caps.get(n).cloned() else {
        return Err(ApiError::new(
            StatusCode::NOT_FOUND,
            "no_cap",
            format!(
                "there is no cap {n} (the cut has {})",
                product.cut.caps.len()
            ),
        ));
    };
    let fig = tokio::task::spawn_blocking(move || {
        caps::figure(
            &cap,
            &format!("cap of set {} plane {}", cap.set + 1, cap.plane + 1),
        )
    })
    .await
    .map_err(|e| ApiError::bad(e.to_string()))?
    .map_err(ApiError::bad)?;
    let mut h = HeaderMap::new();
    h.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("image/svg+xml"),
    );
    for (k, v) in [
        ("x-cap-points", fig.points),
        ("x-cap-triangles", fig.triangles),
        ("x-cap-voronoi-edges", fig.voronoi_edges),
    ] {
        h.insert(k, HeaderValue::from(v as u64));
    }
    Ok((h, fig.svg).into_response())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn session() -> Arc<Session> {
        Arc::new(Session {
            dir: PathBuf::new(),
            last_used: Mutex::new(Instant::now()),
            latest: tokio::sync::watch::Sender::new(0),
            cancel: Mutex::new(CancelToken::new()),
            compute: tokio::sync::Mutex::new(()),
            state: Mutex::new(SessionState::default()),
        })
    }

    /// A request waiting behind the running job is turned away as soon as a newer one
    /// begins, while the job still holds the slot; the newest gets the slot when it is free.
    #[tokio::test]
    async fn a_waiting_request_is_superseded_while_the_job_runs() {
        let s = session();
        let (g1, t1) = s.begin();
        let running = s
            .acquire(g1)
            .await
            .expect("the first request gets the slot");
        let (g2, _) = s.begin();
        assert!(t1.is_cancelled(), "a newer request cancels the running job");
        let s2 = s.clone();
        let waiting = tokio::spawn(async move { s2.acquire(g2).await.is_some() });
        // Let it start waiting for the slot.
        tokio::time::sleep(Duration::from_millis(50)).await;
        assert!(
            !waiting.is_finished(),
            "the second request waits for the slot"
        );
        let (g3, _) = s.begin();
        let got = tokio::time::timeout(Duration::from_secs(10), waiting)
            .await
            .expect("the overtaken request is answered while the job still runs")
            .expect("the waiting task ends normally");
        assert!(!got, "an overtaken request does not get the slot");
        // The running job ends; the newest request gets the slot, an overtaken one does not.
        drop(running);
        assert!(s.acquire(g2).await.is_none());
        assert!(s.acquire(g3).await.is_some());
    }
}
