//! API tests against a real server on an ephemeral port: upload, cut, paint, export (the
//! 3MF read back with tessera-io's reader), bad inputs, concurrent sessions, cancellation,
//! temp-file hygiene. The client is a few lines of HTTP/1.1 over a TcpStream.

use serde_json::{json, Value};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::PathBuf;
use std::time::Duration;
use tessera_web::geometry::parse_frame;
use tessera_web::{ServeOptions, Server};

struct Running {
    rt: tokio::runtime::Runtime,
    server: Option<Server>,
    addr: SocketAddr,
    temp: PathBuf,
}

impl Running {
    fn new(opts: ServeOptions) -> Running {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .unwrap();
        let server = rt.block_on(tessera_web::start(opts)).unwrap();
        let addr = server.addr;
        let temp = server.temp_dir().to_path_buf();
        Running {
            rt,
            server: Some(server),
            addr,
            temp,
        }
    }
    fn default() -> Running {
        Running::new(ServeOptions {
            port: 0,
            ..Default::default()
        })
    }
    fn stop(mut self) -> PathBuf {
        let s = self.server.take().unwrap();
        self.rt.block_on(s.stop());
        self.temp.clone()
    }
}

struct Reply {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

impl Reply {
    fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|_| {
            panic!(
                "not JSON ({}): {}",
                self.status,
                String::from_utf8_lossy(&self.body)
            )
        })
    }
    fn header(&self, k: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(h, _)| h.eq_ignore_ascii_case(k))
            .map(|(_, v)| v.as_str())
    }
}

fn request(addr: SocketAddr, method: &str, path: &str, ctype: &str, body: &[u8]) -> Reply {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\nContent-Type: {ctype}\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).unwrap();
    // The server may answer (413) before reading a big body: ignore a broken pipe then.
    let _ = s.write_all(body);
    let mut raw = Vec::new();
    let _ = s.read_to_end(&mut raw);
    let end = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("no HTTP head");
    let head = String::from_utf8_lossy(&raw[..end]).to_string();
    let mut lines = head.lines();
    let status: u16 = lines
        .next()
        .unwrap()
        .split(' ')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
        .collect();
    let mut body = raw[end + 4..].to_vec();
    let chunked = headers
        .iter()
        .any(|(k, v)| k.eq_ignore_ascii_case("transfer-encoding") && v.contains("chunked"));
    if chunked {
        let mut out = Vec::new();
        let mut rest = &body[..];
        loop {
            let nl = rest.windows(2).position(|w| w == b"\r\n").unwrap();
            let n = usize::from_str_radix(std::str::from_utf8(&rest[..nl]).unwrap().trim(), 16)
                .unwrap();
            if n == 0 {
                break;
            }
            out.extend_from_slice(&rest[nl + 2..nl + 2 + n]);
            rest = &rest[nl + 2 + n + 2..];
        }
        body = out;
    }
    Reply {
        status,
        headers,
        body,
    }
}

fn get(addr: SocketAddr, path: &str) -> Reply {
    request(addr, "GET", path, "text/plain", b"")
}
fn post_json(addr: SocketAddr, path: &str, v: &Value) -> Reply {
    request(
        addr,
        "POST",
        path,
        "application/json",
        v.to_string().as_bytes(),
    )
}
fn session(addr: SocketAddr) -> String {
    let r = request(addr, "POST", "/api/sessions", "text/plain", b"");
    assert_eq!(r.status, 200);
    r.json()["id"].as_str().unwrap().to_string()
}

fn stl_bytes(spec: &str) -> Vec<u8> {
    let m = tessera_mesh::demo::build(spec).unwrap();
    let mut out = Vec::new();
    tessera_io::write_to(
        &mut out,
        &m,
        tessera_io::Format::StlBinary,
        &Default::default(),
    )
    .unwrap();
    out
}

fn recipe(cuts: Value, paint: Value) -> Value {
    json!({ "input": {"mesh": "model"}, "cut": cuts, "paint": paint })
}

fn cut(addr: SocketAddr, id: &str, r: &Value) -> (u16, Value, tessera_web::geometry::Pieces) {
    let rep = post_json(addr, &format!("/api/sessions/{id}/cut"), r);
    if rep.status != 200 {
        return (rep.status, rep.json(), Vec::new());
    }
    assert_eq!(
        rep.header("content-type"),
        Some("application/x-tessera-frame")
    );
    let (meta, pieces) = parse_frame(&rep.body).expect("a well-formed frame");
    (200, meta, pieces)
}

#[test]
fn upload_cut_paint_export() {
    let srv = Running::default();
    let a = srv.addr;
    assert_eq!(get(a, "/api/health").json()["ok"], true);
    let page = get(a, "/");
    assert_eq!(page.status, 200);
    assert!(String::from_utf8_lossy(&page.body).contains("Tessera Studio"));
    let id = session(a);
    let up = request(
        a,
        "POST",
        &format!("/api/sessions/{id}/upload?name=totem.stl"),
        "application/octet-stream",
        &stl_bytes("totem?segments=48"),
    );
    assert_eq!(up.status, 200, "{}", String::from_utf8_lossy(&up.body));
    let info = up.json();
    assert_eq!(info["name"], "totem.stl");
    assert_eq!(info["closed"], true);
    // STL is welded by repair: the report says so in words.
    assert!(
        !info["repair_lines"].as_array().unwrap().is_empty(),
        "{info}"
    );
    let input_volume = info["volume"].as_f64().unwrap();

    let r = recipe(
        json!([{"slabs": "z:3"}]),
        json!({"palette": "bauhaus", "pieces": {"2": "#00aa88"}}),
    );
    let (status, meta, pieces) = cut(a, &id, &r);
    assert_eq!(status, 200, "{meta}");
    assert_eq!(meta["geometry"], true);
    assert_eq!(pieces.len(), 3);
    let ps = meta["pieces"].as_array().unwrap();
    assert_eq!(ps.len(), 3);
    assert_eq!(ps[1]["color_hex"], "#00aa88");
    assert_eq!(ps[0]["color"], "red");
    let total: f64 = ps.iter().map(|p| p["volume"].as_f64().unwrap()).sum();
    assert!((total - input_volume).abs() < 1e-6 * input_volume);
    for p in ps {
        let v = p["volume"].as_f64().unwrap();
        assert!((p["mass_g"].as_f64().unwrap() - v / 1000.0 * 1.24).abs() < 1e-9);
    }
    // Every piece's geometry: indices in range, cap ids in range, some caps.
    let ncaps = meta["caps"].as_array().unwrap().len() as i32;
    assert_eq!(ncaps, 2);
    for (pos, tri, caps) in &pieces {
        assert!(tri.iter().flatten().all(|&i| (i as usize) < pos.len()));
        assert_eq!(caps.len(), tri.len());
        assert!(caps.iter().all(|&c| c >= -1 && c < ncaps));
        assert!(caps.iter().any(|&c| c >= 0), "every slab has a cap face");
    }
    // A colour change re-uses the cut and sends no geometry.
    let r2 = recipe(
        json!([{"slabs": "z:3"}]),
        json!({"palette": "bauhaus", "pieces": {"2": "red"}}),
    );
    let (status, meta2, pieces2) = cut(a, &id, &r2);
    assert_eq!(status, 200);
    assert_eq!(meta2["geometry"], false);
    assert!(pieces2.is_empty());
    assert_eq!(meta2["timing_ms"]["cut_cached"], true);
    assert_eq!(meta2["pieces"][1]["color"], "red");
    // A page that skipped a geometry (it says which revision it shows) gets it again.
    let rep = post_json(a, &format!("/api/sessions/{id}/cut?have=0"), &r2);
    let (meta3, pieces3) = parse_frame(&rep.body).unwrap();
    assert_eq!(meta3["geometry"], true);
    assert_eq!(pieces3.len(), 3);
    let rev = meta3["rev"].as_u64().unwrap();
    let rep = post_json(a, &format!("/api/sessions/{id}/cut?have={rev}"), &r2);
    assert_eq!(parse_frame(&rep.body).unwrap().0["geometry"], false);

    // Exports.
    let base = format!("/api/sessions/{id}/export");
    let m3 = get(a, &format!("{base}/3mf"));
    assert_eq!(m3.status, 200);
    assert!(m3
        .header("content-disposition")
        .unwrap()
        .contains("totem.3mf"));
    let parts = tessera_io::threemf::read_3mf_parts(&m3.body).unwrap();
    assert_eq!(parts.len(), 3);
    assert_eq!(parts[1].color, Some([0xc1, 0x27, 0x2d]));
    for p in &parts {
        assert!(tessera_mesh::topology::TopologyReport::of(&p.mesh).closed);
    }
    // The default 3MF is the universal file (docs/slicers.md): PrusaSlicer's layout with
    // per-part extruders; the Cura one is the standard file without it.
    let names = |b: &[u8]| -> Vec<String> {
        let z = zip::ZipArchive::new(std::io::Cursor::new(b.to_vec())).unwrap();
        z.file_names().map(str::to_string).collect()
    };
    assert!(names(&m3.body).contains(&"Metadata/Slic3r_PE_model.config".to_string()));
    let cura = get(a, &format!("{base}/3mf-cura"));
    assert_eq!(cura.status, 200);
    assert!(cura
        .header("content-disposition")
        .unwrap()
        .contains("totem-cura.3mf"));
    assert!(!names(&cura.body).contains(&"Metadata/Slic3r_PE_model.config".to_string()));
    assert_eq!(
        tessera_io::threemf::read_3mf_parts(&cura.body)
            .unwrap()
            .len(),
        3
    );
    // the older name of the universal file still answers with it
    assert_eq!(get(a, &format!("{base}/3mf-prusa")).body, m3.body);
    let z = get(a, &format!("{base}/stl-zip"));
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(z.body)).unwrap();
    // What `tessera run` writes for a folder output: one STL per piece and summary.json.
    assert_eq!(zip.file_names().filter(|n| n.ends_with(".stl")).count(), 3);
    assert!(zip.file_names().any(|n| n == "summary.json"));
    let mut first = Vec::new();
    zip.by_name("piece-001-red.stl")
        .unwrap()
        .read_to_end(&mut first)
        .unwrap();
    let back = tessera_io::read_bytes(&first, "p.stl").unwrap();
    assert!(!back.mesh.triangles.is_empty());
    let obj = get(a, &format!("{base}/obj"));
    let zip = zip::ZipArchive::new(std::io::Cursor::new(obj.body)).unwrap();
    assert!(zip.file_names().any(|n| n == "totem.obj"));
    assert!(zip.file_names().any(|n| n == "totem.mtl"));
    assert!(get(a, &format!("{base}/glb")).body.starts_with(b"glTF"));
    assert!(get(a, &format!("{base}/png")).body.starts_with(b"\x89PNG"));
    let toml = String::from_utf8(get(a, &format!("{base}/recipe")).body).unwrap();
    let back = tessera_design::Recipe::from_toml_str(&toml, ".").unwrap();
    assert_eq!(back.input.mesh, "totem.stl");
    assert_eq!(back.cuts.len(), 1);
    assert_eq!(back.cuts[0].text, "z:3");
    assert_eq!(back.paint.pieces.get("2").map(String::as_str), Some("red"));
    assert_eq!(get(a, &format!("{base}/nope")).status, 404);
    // The cap figure.
    let svg = get(a, &format!("/api/sessions/{id}/caps/0"));
    assert_eq!(svg.status, 200);
    let text = String::from_utf8(svg.body).unwrap();
    assert!(text.starts_with("<svg") && text.contains("delaunay") && text.contains("voronoi"));
    assert!(get(a, &format!("/api/sessions/{id}/caps/99")).status == 404);

    // The recipe TOML loads back into a session (and a file input is asked for, not read).
    let id2 = session(a);
    let r = request(
        a,
        "POST",
        &format!("/api/sessions/{id2}/recipe"),
        "application/toml",
        toml.as_bytes(),
    );
    assert_eq!(r.status, 200);
    assert_eq!(r.json()["needs_model"], "totem.stl");
    let temp = srv.stop();
    assert!(!temp.exists(), "the server's temp folder is removed");
}

#[test]
fn bad_inputs_leave_the_server_running() {
    let srv = Running::new(ServeOptions {
        port: 0,
        max_upload_bytes: 200_000,
        max_triangles: 5_000,
        ..Default::default()
    });
    let a = srv.addr;
    let id = session(a);
    let up = |name: &str, body: &[u8]| {
        request(
            a,
            "POST",
            &format!("/api/sessions/{id}/upload?name={name}"),
            "application/octet-stream",
            body,
        )
    };
    // Cut before anything is open.
    let (s, e, _) = cut(a, &id, &recipe(json!([{"slabs": "z:2"}]), json!({})));
    assert_eq!((s, e["code"].as_str()), (409, Some("no_model")));
    let cases: Vec<(&str, Vec<u8>, u16, &str)> = vec![
        ("empty.stl", vec![], 422, "empty"),
        (
            "garbage.stl",
            b"\x00\x01garbage that is no mesh at all".repeat(5),
            422,
            "",
        ),
        ("text.obj", b"this is not an obj file\n".to_vec(), 422, ""),
        ("model.docx", b"PK\x03\x04".to_vec(), 422, "not a mesh file"),
        ("big.stl", vec![0u8; 300_000], 413, "larger"),
    ];
    for (name, body, status, words) in cases {
        let r = up(name, &body);
        assert_eq!(
            r.status,
            status,
            "{name}: {}",
            String::from_utf8_lossy(&r.body)
        );
        let msg = r.json()["error"].as_str().unwrap().to_string();
        assert!(msg.contains(words), "{name}: {msg}");
        assert!(!msg.contains(&*srv.temp.to_string_lossy()), "{name}: {msg}");
    }
    // A binary STL claiming a huge triangle count, and a truncated one.
    let mut huge = vec![0u8; 84];
    huge[80..84].copy_from_slice(&4_000_000_000u32.to_le_bytes());
    let r = up("huge.stl", &huge);
    assert_eq!(r.status, 422);
    assert!(r.json()["error"].as_str().unwrap().contains("huge.stl"));
    let mut cut_short = stl_bytes("sphere?segments=16");
    cut_short.truncate(cut_short.len() / 2);
    let r = up("short.stl", &cut_short);
    assert_eq!(r.status, 422, "{}", String::from_utf8_lossy(&r.body));
    // A real model over the triangle limit.
    let r = up("many.stl", &stl_bytes("sphere?segments=96"));
    assert!(r.status == 413, "{}", String::from_utf8_lossy(&r.body));
    // Demo over the limit, unknown demo.
    let d = |name: &str| {
        post_json(
            a,
            &format!("/api/sessions/{id}/demo"),
            &json!({"name": name}),
        )
    };
    assert_eq!(d("vase?triangles=1000000").status, 413);
    assert_eq!(d("teapot").status, 422);
    assert_eq!(d("sphere?segments=24").status, 200);
    // Bad recipes: in words.
    let (s, e, _) = cut(a, &id, &recipe(json!([{"slabs": "q:5"}]), json!({})));
    assert_eq!(s, 422);
    assert!(e["error"].as_str().unwrap().contains("q:5"), "{e}");
    let (s, e, _) = cut(a, &id, &json!({"cut": 5}));
    assert_eq!(s, 422, "{e}");
    let r = request(
        a,
        "POST",
        &format!("/api/sessions/{id}/cut"),
        "application/json",
        b"{not json",
    );
    assert_eq!(r.status, 422);
    let (s, e, _) = cut(
        a,
        &id,
        &recipe(json!([{"plane": "z=1000"}]), json!({"palette": "nope"})),
    );
    assert_eq!(s, 422, "{e}");
    let r = request(
        a,
        "POST",
        &format!("/api/sessions/{id}/recipe"),
        "application/toml",
        b"[input]\nmesh = \"/etc/passwd\"\n[[cut]]\nslabs = \"z:2\"\n",
    );
    assert_eq!(
        r.json()["needs_model"],
        "passwd",
        "a path in a recipe is never read"
    );
    assert_eq!(get(a, "/api/sessions/nope/export/3mf").status, 404);
    // An upload name with a path in it is stored inside the session's folder.
    let r = up("..%2F..%2F..%2Fescape.stl", &stl_bytes("cube"));
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    assert_eq!(r.json()["name"], "escape.stl");
    assert!(!srv.temp.parent().unwrap().join("escape.stl").exists());
    // Errors name the user's file, never where the server keeps it.
    let (s, e, _) = cut(a, &id, &recipe(json!([{"plane": "z=1000"}]), json!({})));
    assert_eq!(s, 422);
    let msg = e["error"].as_str().unwrap();
    assert!(
        msg.contains("escape.stl") && msg.contains("misses"),
        "{msg}"
    );
    assert!(!msg.contains(&*srv.temp.to_string_lossy()), "{msg}");
    // Still alive, still cutting.
    let (s, meta, _) = cut(a, &id, &recipe(json!([{"slabs": "z:2"}]), json!({})));
    assert_eq!(s, 200, "{meta}");
    assert_eq!(meta["pieces"].as_array().unwrap().len(), 2);
    // Every file the server made is under its temp folder; a deleted session's folder goes.
    let dirs: Vec<_> = std::fs::read_dir(&srv.temp).unwrap().flatten().collect();
    assert_eq!(dirs.len(), 1);
    assert_eq!(
        request(
            a,
            "DELETE",
            &format!("/api/sessions/{id}"),
            "text/plain",
            b""
        )
        .status,
        200
    );
    assert_eq!(std::fs::read_dir(&srv.temp).unwrap().count(), 0);
    srv.stop();
}

#[test]
fn sessions_are_isolated_and_run_concurrently() {
    let srv = Running::default();
    let a = srv.addr;
    let ids = [session(a), session(a)];
    let demos = ["vase?segments=64", "torus?segments=48"];
    for (id, d) in ids.iter().zip(demos) {
        let r = post_json(a, &format!("/api/sessions/{id}/demo"), &json!({"name": d}));
        assert_eq!(r.status, 200);
    }
    let handles: Vec<_> = ids
        .iter()
        .enumerate()
        .map(|(k, id)| {
            let id = id.clone();
            std::thread::spawn(move || {
                let sets = if k == 0 {
                    json!([{"slabs": "z:4"}])
                } else {
                    json!([{"grid": "x:2,y:3"}])
                };
                cut(a, &id, &recipe(sets, json!({})))
            })
        })
        .collect();
    let out: Vec<_> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    assert_eq!(out[0].0, 200);
    assert_eq!(out[1].0, 200);
    assert_eq!(out[0].1["pieces"].as_array().unwrap().len(), 4);
    assert_eq!(out[1].1["pieces"].as_array().unwrap().len(), 6);
    assert_eq!(out[0].1["input"]["name"], "demo:vase?segments=64");
    assert_eq!(out[1].1["input"]["name"], "demo:torus?segments=48");
    // Each session exports its own product.
    let n0 = tessera_io::threemf::read_3mf_parts(
        &get(a, &format!("/api/sessions/{}/export/3mf", ids[0])).body,
    )
    .unwrap()
    .len();
    let n1 = tessera_io::threemf::read_3mf_parts(
        &get(a, &format!("/api/sessions/{}/export/3mf", ids[1])).body,
    )
    .unwrap()
    .len();
    assert_eq!((n0, n1), (4, 6));
    srv.stop();
}

#[test]
fn the_newest_cut_request_wins() {
    let srv = Running::default();
    let a = srv.addr;
    let id = session(a);
    let r = post_json(
        a,
        &format!("/api/sessions/{id}/demo"),
        &json!({"name": "vase?segments=384"}),
    );
    assert_eq!(r.status, 200);
    // A slow first request, then a burst; only the last must be answered with pieces.
    let mut handles = Vec::new();
    for k in 0..6 {
        let id = id.clone();
        let sets = if k == 0 {
            json!([{"slabs": "z:9"}, {"radial": "z:12"}])
        } else {
            json!([{"slabs": format!("z:{}", k + 1)}])
        };
        handles.push(std::thread::spawn(move || {
            cut(a, &id, &recipe(sets, json!({})))
        }));
        std::thread::sleep(Duration::from_millis(if k == 0 { 60 } else { 15 }));
    }
    let out: Vec<_> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    let last = out.last().unwrap();
    assert_eq!(last.0, 200, "{}", last.1);
    assert_eq!(last.1["pieces"].as_array().unwrap().len(), 6);
    let superseded = out[..5]
        .iter()
        .filter(|(s, e, _)| *s == 409 && e["code"] == "superseded")
        .count();
    for (s, e, _) in &out[..5] {
        assert!(*s == 200 || *s == 409, "{s}: {e}");
    }
    assert!(
        superseded >= 3,
        "stale requests are cancelled: {superseded} of 5"
    );
    srv.stop();
}

/// The Studio's 3MF is the one `tessera run` writes for the recipe the Studio exports.
#[test]
fn exported_recipe_runs_to_the_same_3mf() {
    let srv = Running::default();
    let a = srv.addr;
    let id = session(a);
    let r = post_json(
        a,
        &format!("/api/sessions/{id}/demo"),
        &json!({"name": "totem?segments=64"}),
    );
    assert_eq!(r.status, 200);
    let rec = json!({
        "input": {"mesh": "ignored: the server names the session's model"},
        "cut": [{"radial": "z:4@10"}, {"spacing": "z:50"}],
        "paint": {"palette": "earth", "rule": "neighbors-differ", "pieces": {"3": "#112233"},
                  "group": [{"name": "base", "pieces": [1, 2]}]},
        "layout": {"mode": "exploded", "gap": 12.0},
        "output": {"path": "/etc/should-not-matter.3mf", "flavor": "prusa"},
    });
    let (s, meta, _) = cut(a, &id, &rec);
    assert_eq!(s, 200, "{meta}");
    let studio = get(a, &format!("/api/sessions/{id}/export/3mf")).body;
    let toml =
        String::from_utf8(get(a, &format!("/api/sessions/{id}/export/recipe")).body).unwrap();
    assert!(toml.contains("mesh = \"demo:totem?segments=64\""), "{toml}");
    let dir = std::env::temp_dir().join(format!("tessera-web-roundtrip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let recipe = tessera_design::Recipe::from_toml_str(&toml, &dir).unwrap();
    assert_eq!(recipe.output.flavor, tessera_design::recipe::Flavor::Prusa);
    let mut recipe = recipe;
    recipe.output.preview = false;
    let out = tessera_pipeline::run(
        &recipe,
        &tessera_pipeline::RunOptions::default(),
        &tessera_pipeline::Context::quiet(),
    )
    .unwrap();
    let cli = std::fs::read(recipe.output_path()).unwrap();
    assert_eq!(
        out.product.cut.pieces.len(),
        meta["pieces"].as_array().unwrap().len()
    );
    assert!(cli == studio, "the Studio's 3MF differs from tessera run's");
    std::fs::remove_dir_all(&dir).unwrap();
    srv.stop();
}

/// A superseded cut stops inside the cutter, not after it: a cut that would run for a long
/// time (hundreds of slabs of a fine torus, many seconds even in release) answers
/// "superseded" soon after a newer request arrives, and the newer request's answer is right.
#[test]
fn a_running_cut_is_interrupted_by_a_newer_request() {
    let srv = Running::default();
    let a = srv.addr;
    let id = session(a);
    let r = post_json(
        a,
        &format!("/api/sessions/{id}/demo"),
        &json!({"name": "torus?segments=256"}),
    );
    assert_eq!(r.status, 200);
    let long = recipe(
        json!([{"slabs": "z:600"}, {"radial": "z:16"}, {"slabs": "x:200"}, {"slabs": "y:200"}]),
        json!({}),
    );
    let id2 = id.clone();
    let first = std::thread::spawn(move || cut(a, &id2, &long));
    // Let the long cut get into the cutter.
    std::thread::sleep(Duration::from_millis(1500));
    let t_new = std::time::Instant::now();
    let (status, meta, _) = cut(a, &id, &recipe(json!([{"slabs": "z:3"}]), json!({})));
    let newer_took = t_new.elapsed();
    let (old_status, old_meta, _) = first.join().unwrap();
    assert_eq!(old_status, 409, "{old_meta}");
    assert_eq!(old_meta["code"], "superseded");
    assert_eq!(status, 200, "{meta}");
    assert_eq!(meta["pieces"].as_array().unwrap().len(), 3);
    // The newer request waits for the old one to stop (one compute at a time per session),
    // which is within one surface cut of the radial set (a family per cell) or, at worst, the
    // rest of the 600-slab family. Had the old cut run to its end, the newer one would have
    // waited for all four sets less the 1.5 s head start. The yardstick, measured here on
    // this machine: the first two sets alone, stopped as the third begins — far more than an
    // interrupted wait, and less than an uninterrupted one (the last two sets cut 9,600
    // cells again).
    struct FirstSetOnly(std::sync::atomic::AtomicBool);
    impl tessera_cut::CutObserver for FirstSetOnly {
        fn progress(&self, set: usize, _done: u64, _total: u64) {
            if set > 1 {
                self.0.store(true, std::sync::atomic::Ordering::Relaxed);
            }
        }
        fn cancelled(&self) -> bool {
            self.0.load(std::sync::atomic::Ordering::Relaxed)
        }
    }
    let first_set = {
        let mesh = tessera_mesh::demo::build("torus?segments=256").unwrap();
        let sets = [
            tessera_cut::CutSet::parse("slabs", "z:600").unwrap(),
            tessera_cut::CutSet::parse("radial", "z:16").unwrap(),
            tessera_cut::CutSet::parse("slabs", "x:200").unwrap(),
            tessera_cut::CutSet::parse("slabs", "y:200").unwrap(),
        ];
        let t = std::time::Instant::now();
        let stop = FirstSetOnly(Default::default());
        let r = tessera_cut::cut_observed(&mesh, &sets, &Default::default(), &stop);
        assert_eq!(r.unwrap_err(), tessera_cut::CutError::Cancelled);
        t.elapsed()
    };
    assert!(
        newer_took < first_set,
        "the newer request took {newer_took:?}, longer than the old cut's first two sets alone \
         ({first_set:?}): the old cut was not interrupted"
    );
    srv.stop();
}

#[test]
fn connectors_and_voronoi_cut_as_the_pipeline_does() {
    let srv = Running::default();
    let a = srv.addr;
    let id = session(a);
    let r = post_json(
        a,
        &format!("/api/sessions/{id}/demo"),
        &json!({"name": "totem"}),
    );
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    let slabs = |connectors: Value| {
        let mut r = recipe(json!([{"slabs": "z:3"}]), json!({}));
        r["connectors"] = connectors;
        r
    };
    let pins = |meta: &Value| {
        meta["pieces"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["pin"] == true)
            .count()
    };
    let (status, plain, _) = cut(a, &id, &slabs(json!([])));
    assert_eq!(status, 200, "{plain}");
    assert_eq!(plain["pieces"].as_array().unwrap().len(), 3);
    assert_eq!(pins(&plain), 0);
    // Adding connectors cuts again (the cached cut has none) and lists the pins.
    let (status, meta, pieces) = cut(a, &id, &slabs(json!([{"kind": "dowel"}])));
    assert_eq!(status, 200, "{meta}");
    assert_eq!(meta["timing_ms"]["cut_cached"], false);
    let want = tessera_pipeline::build(
        &tessera_design::Recipe::from_toml_str(
            "[input]\nmesh = \"demo:totem\"\n[[cut]]\nslabs = \"z:3\"\n[[connectors]]\nkind = \"dowel\"\n",
            ".",
        )
        .unwrap(),
        &tessera_pipeline::Context::quiet(),
    )
    .unwrap();
    let n = want.cut.pieces.len();
    assert!(n > 3, "the pipeline adds pins: {n} pieces");
    assert_eq!(meta["pieces"].as_array().unwrap().len(), n);
    assert_eq!(pins(&meta), n - 3);
    assert_eq!(meta["connectors"], json!(want.connectors.connectors.len()));
    assert_eq!(pieces.len(), n);
    for (i, (pos, tri, _)) in pieces.iter().enumerate() {
        let m =
            tessera_mesh::Mesh::new(pos.iter().map(|p| p.map(f64::from)).collect(), tri.clone());
        assert!(
            tessera_mesh::topology::TopologyReport::of(&m).closed,
            "piece {} is closed as sent",
            i + 1
        );
    }
    // Another diameter is another cut (the cache is keyed on the connectors too).
    let (_, thinner, _) = cut(a, &id, &slabs(json!([{"kind": "dowel", "d": 4}])));
    assert_eq!(thinner["timing_ms"]["cut_cached"], false);
    let vol = |m: &Value, i: usize| m["pieces"][i]["volume"].as_f64().unwrap();
    assert!(vol(&thinner, n - 1) < vol(&meta, n - 1), "a thinner pin");
    // The 3MF holds the pins as parts.
    let m3 = get(a, &format!("/api/sessions/{id}/export/3mf"));
    assert_eq!(m3.status, 200);
    assert_eq!(
        tessera_io::threemf::read_3mf_parts(&m3.body).unwrap().len(),
        n
    );
    // Exploded is a picture: the view's pieces stand apart, the print file stays assembled
    // (as `tessera run` writes it).
    let mut exploded = slabs(json!([{"kind": "dowel", "d": 4}]));
    exploded["layout"] = json!({"mode": "exploded", "gap": 8});
    let (_, ex, ex_pieces) = cut(a, &id, &exploded);
    let zmin = |m: &Value, i: usize| m["pieces"][i]["bbox"]["min"][2].as_f64().unwrap();
    assert!(
        zmin(&ex, 2) > zmin(&thinner, 2) + 1.0,
        "the top slab is lifted: {ex}"
    );
    assert!(ex_pieces[1]
        .0
        .iter()
        .all(|p| f64::from(p[2]) >= zmin(&ex, 1) - 1e-3));
    let print = tessera_io::threemf::read_3mf_parts(
        &get(a, &format!("/api/sessions/{id}/export/3mf")).body,
    )
    .unwrap();
    assert_eq!(print.len(), n);
    assert!(
        (print[2].mesh.bbox().min[2] - zmin(&thinner, 2)).abs() < 1e-3,
        "the 3MF is assembled"
    );
    // Removing the connectors gives the three slabs back.
    let (_, back, _) = cut(a, &id, &slabs(json!([])));
    assert_eq!(back["pieces"].as_array().unwrap().len(), 3);

    // Voronoi cells on the vase: the pieces the pipeline (and `tessera cut`) makes.
    let r = post_json(
        a,
        &format!("/api/sessions/{id}/demo"),
        &json!({"name": "vase"}),
    );
    assert_eq!(r.status, 200);
    let (status, vor, _) = cut(
        a,
        &id,
        &recipe(json!([{"voronoi": "count=8,seed=1"}]), json!({})),
    );
    assert_eq!(status, 200, "{vor}");
    let want = tessera_pipeline::build(
        &tessera_design::Recipe::from_toml_str(
            "[input]\nmesh = \"demo:vase\"\n[[cut]]\nvoronoi = \"count=8,seed=1\"\n",
            ".",
        )
        .unwrap(),
        &tessera_pipeline::Context::quiet(),
    )
    .unwrap();
    let got: Vec<f64> = vor["pieces"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["volume"].as_f64().unwrap())
        .collect();
    let exp: Vec<f64> = want.cut.pieces.iter().map(|p| p.mesh.volume()).collect();
    assert_eq!(got.len(), 8);
    assert_eq!(got, exp, "the same cells as the pipeline");

    // A seeds file is a path: refused in words, from the page's JSON and from a TOML.
    let secret = std::env::temp_dir().join(format!("tessera-seeds-{}.txt", std::process::id()));
    std::fs::write(&secret, "0 0 10\n0 0 50\n").unwrap();
    let spec = format!("seeds={}", secret.display());
    let (status, err, _) = cut(a, &id, &recipe(json!([{ "voronoi": spec }]), json!({})));
    assert_eq!(status, 422, "{err}");
    assert_eq!(err["code"], "invalid");
    assert!(
        err["error"].as_str().unwrap().contains("seed files"),
        "{err}"
    );
    let toml = format!("[input]\nmesh = \"demo:vase\"\n[[cut]]\nvoronoi = \"count=2,{spec}\"\n");
    let r = request(
        a,
        "POST",
        &format!("/api/sessions/{id}/recipe"),
        "application/toml",
        toml.as_bytes(),
    );
    assert_eq!(r.status, 422);
    assert!(r.json()["error"].as_str().unwrap().contains("seed files"));
    let _ = std::fs::remove_file(&secret);
    srv.stop();
}

/// `?lod=N` adds the stand-in to a frame that carries geometry: one entry per piece, within
/// about N triangles, every index inside its piece's stand-in; none without `lod`, none when
/// the pieces are within N, none when the geometry is not sent.
#[test]
fn a_cut_asked_for_a_stand_in_carries_one() {
    use tessera_web::geometry::parse_standin;
    let srv = Running::default();
    let a = srv.addr;
    let id = session(a);
    let r = post_json(
        a,
        &format!("/api/sessions/{id}/demo"),
        &json!({"name": "vase?triangles=20000"}),
    );
    assert_eq!(r.status, 200);
    let rec = recipe(json!([{"slabs": "z:3"}]), json!({}));
    let rep = post_json(a, &format!("/api/sessions/{id}/cut?lod=3000"), &rec);
    assert_eq!(rep.status, 200);
    let (meta, pieces) = parse_frame(&rep.body).expect("a well-formed frame");
    assert_eq!(pieces.len(), 3);
    let st = parse_standin(&rep.body).expect("a stand-in");
    assert_eq!(st.len(), 3);
    let total: usize = st.iter().map(|(_, t)| t.len()).sum();
    assert!((1_500..=3_750).contains(&total), "{total} triangles");
    assert_eq!(meta["standin"]["triangles"], total);
    for (pos, tris) in &st {
        assert!(tris.iter().flatten().all(|&v| (v as usize) < pos.len()));
    }
    // the same cut again: no geometry, so no stand-in
    let rep = post_json(a, &format!("/api/sessions/{id}/cut?lod=3000"), &rec);
    assert_eq!(parse_frame(&rep.body).unwrap().0["geometry"], false);
    assert!(parse_standin(&rep.body).is_none());
    // a new cut without lod, and one within the budget: none
    let rec = recipe(json!([{"slabs": "z:4"}]), json!({}));
    let rep = post_json(a, &format!("/api/sessions/{id}/cut"), &rec);
    assert_eq!(parse_frame(&rep.body).unwrap().1.len(), 4);
    assert!(parse_standin(&rep.body).is_none());
    let rec = recipe(json!([{"slabs": "z:5"}]), json!({}));
    let rep = post_json(a, &format!("/api/sessions/{id}/cut?lod=1000000"), &rec);
    assert!(parse_standin(&rep.body).is_none());
    srv.stop();
}
