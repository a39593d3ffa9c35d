//! The 3MF reader: OPC package → root model part → objects, components and build items →
//! world-space parts.
//!
//! What it reads: the StartPart relationship of `_rels/.rels` (falling back to
//! `3D/3dmodel.model`), the model's `unit`, `<basematerials>` and `<m:colorgroup>` colours,
//! mesh objects (vertices, triangles, object and triangle `pid`/`pindex`/`p1`), components at
//! any depth with their transforms (also into other model parts via the Production
//! extension's `p:path`), build items with transforms, and the slicers' side files
//! `Metadata/Slic3r_PE_model.config` (PrusaSlicer volumes: a mesh object is split into one
//! part per triangle range) and `Metadata/model_settings.config` (Bambu/Orca names and
//! extruders), plus `cura:extruder_nr` object metadata.
//!
//! Parts come out in document order: build items in order, each item's mesh leaves depth-first
//! in component order, and within a mesh its PrusaSlicer volumes in order (triangles outside
//! every volume form one more part). A mirroring transform (negative determinant) reverses
//! the triangles so parts stay outward-facing. Everything is scaled to millimetres.
//!
//! Guarantees on bad input: never panics; a broken ZIP, malformed XML, a number that is not a
//! 3MF number (`nan`, `1,5`), an index out of range, a missing or duplicated id, a component
//! cycle, nesting deeper than 64 levels or an instancing explosion beyond
//! 100 million triangles are errors. Complexity: O(input + output).

use std::collections::{HashMap, HashSet};
use std::io::{Cursor, Read};

use quick_xml::events::{BytesStart, Event};
use quick_xml::name::{Namespace, QName, ResolveResult};
use quick_xml::reader::NsReader;
use tessera_mesh::Mesh;

use super::ns;
use crate::error::{IoError, Location};

/// Largest uncompressed package entry read (1 GiB).
const MAX_ENTRY: u64 = 1 << 30;
/// Largest number of triangles the build may expand to (components can instance a mesh many
/// times; this stops a small file from exhausting memory).
const MAX_TRIANGLES: u64 = 100_000_000;
/// Deepest component nesting accepted.
const MAX_DEPTH: usize = 64;

/// One part of a 3MF file as placed by its build: a mesh-object instance (or one PrusaSlicer
/// volume of it) in world coordinates, millimetres.
#[derive(Clone, Debug, PartialEq)]
pub struct ThreeMfPart {
    /// Name: the PrusaSlicer volume name, else the Bambu/Orca part name, else the object's
    /// `name`, else `object_<id>`.
    pub name: String,
    /// The geometry after all component and build transforms, in millimetres.
    pub mesh: Mesh,
    /// The part's colour (object `pid`/`pindex`, else its first triangle's property), sRGB.
    pub color: Option<[u8; 3]>,
    /// The `<base name>` of a base-material colour.
    pub color_name: Option<String>,
    /// 1-based extruder / filament slot from the slicer metadata (`model_settings.config`,
    /// `Slic3r_PE_model.config`, or `cura:extruder_nr` + 1), when the file has one.
    pub extruder: Option<u32>,
    /// The 3MF id of the mesh object this part comes from.
    pub object_id: u32,
}

/// Reads a 3MF package into one mesh: every part of [`read_3mf_parts`] appended in order,
/// with `face_tags` = the part index (0-based, document order).
///
/// ```
/// use tessera_io::colored::ColoredPart;
/// use tessera_io::threemf::{read_3mf, write_3mf, Flavor};
/// let part = |k: u32| ColoredPart {
///     name: format!("cube_{k}"),
///     mesh: tessera_mesh::demo::build("cube").unwrap(),
///     color: [200, 40 * k as u8, 0],
///     color_name: format!("c{k}"),
///     slot: k + 1,
/// };
/// let path = std::env::temp_dir().join(format!("read_3mf_doc_{}.3mf", std::process::id()));
/// write_3mf(&path, &[part(0), part(1)], Flavor::Standard, "doc").unwrap();
/// let mesh = read_3mf(&std::fs::read(&path).unwrap()).unwrap();
/// let per_cube = tessera_mesh::demo::build("cube").unwrap().triangles.len();
/// assert_eq!(mesh.triangles.len(), 2 * per_cube);
/// assert_eq!(mesh.face_tags.as_ref().unwrap()[2 * per_cube - 1], 1);
/// std::fs::remove_file(&path).unwrap();
/// ```
pub fn read_3mf(bytes: &[u8]) -> Result<Mesh, IoError> {
    let parts = read_3mf_parts(bytes)?;
    let mut mesh = Mesh::default();
    let nt: usize = parts.iter().map(|p| p.mesh.triangles.len()).sum();
    let nv: usize = parts.iter().map(|p| p.mesh.positions.len()).sum();
    mesh.positions.reserve(nv);
    mesh.triangles.reserve(nt);
    let mut tags = Vec::with_capacity(nt);
    for (i, p) in parts.iter().enumerate() {
        let off = mesh.positions.len() as u32;
        mesh.positions.extend_from_slice(&p.mesh.positions);
        mesh.triangles.extend(
            p.mesh
                .triangles
                .iter()
                .map(|t| [t[0] + off, t[1] + off, t[2] + off]),
        );
        tags.resize(tags.len() + p.mesh.triangles.len(), i as u32);
    }
    mesh.face_tags = Some(tags);
    Ok(mesh)
}

/// Reads a 3MF package into its parts (see the module documentation for the order and the
/// metadata used).
pub fn read_3mf_parts(bytes: &[u8]) -> Result<Vec<ThreeMfPart>, IoError> {
    let mut pkg = Package::open(bytes)?;
    let root = pkg.root_model_path()?;
    let mut loader = Loader {
        pkg,
        models: HashMap::new(),
        pe: HashMap::new(),
        bambu: HashMap::new(),
        triangles: 0,
        vertices: 0,
        parts: Vec::new(),
        root: root.clone(),
    };
    loader.load_model(&root)?;
    if let Some(b) = loader.pkg.read_opt("Metadata/Slic3r_PE_model.config")? {
        loader.pe = parse_pe_config(&b)?;
    }
    if let Some(b) = loader.pkg.read_opt("Metadata/model_settings.config")? {
        loader.bambu = parse_model_settings(&b)?;
    }
    let items = match loader.models.get(&root) {
        Some(m) => m.items.clone(),
        None => Vec::new(),
    };
    for item in &items {
        let path = match &item.path {
            Some(p) => {
                let p = normalize(p);
                loader.load_model(&p)?;
                p
            }
            None => root.clone(),
        };
        let mut stack = Vec::new();
        loader.emit(
            &path,
            item.objectid,
            item.transform,
            item.objectid,
            &mut stack,
        )?;
    }
    if loader.parts.is_empty() {
        return Err(IoError::NoTriangles {
            file: String::new(),
            format: "3MF".into(),
        });
    }
    let scale = loader.models.get(&root).map_or(1.0, |m| m.scale);
    for p in &mut loader.parts {
        for (v, q) in p.mesh.positions.iter_mut().enumerate() {
            for c in q.iter_mut() {
                *c *= scale;
            }
            // Huge transforms can overflow finite input.
            if !q.iter().all(|c| c.is_finite()) {
                return Err(IoError::NonFinite {
                    file: String::new(),
                    what: format!("vertex {v} of part \"{}\" after its transforms", p.name),
                    location: Location::Unknown,
                });
            }
        }
    }
    Ok(loader.parts)
}

fn err(message: impl Into<String>) -> IoError {
    IoError::parse("3MF", Location::Unknown, message)
}

// ---------------------------------------------------------------------------------------------
// Package

struct Package<'a> {
    zip: zip::ZipArchive<Cursor<&'a [u8]>>,
    /// Normalised (lower-case, no leading '/') entry name → index.
    names: HashMap<String, usize>,
}

impl<'a> Package<'a> {
    fn open(bytes: &'a [u8]) -> Result<Self, IoError> {
        if bytes.is_empty() {
            return Err(IoError::Empty {
                file: String::new(),
            });
        }
        let zip = zip::ZipArchive::new(Cursor::new(bytes))
            .map_err(|e| err(format!("not a readable ZIP package: {e}")))?;
        let mut names = HashMap::new();
        for i in 0..zip.len() {
            if let Some(n) = zip.name_for_index(i) {
                names.entry(normalize(n)).or_insert(i);
            }
        }
        Ok(Package { zip, names })
    }

    /// The entry's bytes, or `None` when the package has no such entry.
    fn read_opt(&mut self, name: &str) -> Result<Option<Vec<u8>>, IoError> {
        let Some(&i) = self.names.get(&normalize(name)) else {
            return Ok(None);
        };
        let f = self
            .zip
            .by_index(i)
            .map_err(|e| err(format!("cannot open package part /{name}: {e}")))?;
        // The declared size is untrusted: preallocate at most 64 MiB.
        let mut out = Vec::with_capacity(f.size().min(1 << 26) as usize);
        let n = f
            .take(MAX_ENTRY + 1)
            .read_to_end(&mut out)
            .map_err(|e| err(format!("cannot decompress package part /{name}: {e}")))?;
        if n as u64 > MAX_ENTRY {
            return Err(IoError::TooLarge {
                file: String::new(),
                what: format!("package part /{name} exceeds {MAX_ENTRY} bytes uncompressed"),
            });
        }
        Ok(Some(out))
    }

    fn read(&mut self, name: &str) -> Result<Vec<u8>, IoError> {
        self.read_opt(name)?
            .ok_or_else(|| err(format!("the package has no part /{name}")))
    }

    /// The StartPart target of `_rels/.rels`, else `3D/3dmodel.model`.
    fn root_model_path(&mut self) -> Result<String, IoError> {
        if let Some(rels) = self.read_opt("_rels/.rels")? {
            let mut r = NsReader::from_reader(rels.as_slice());
            loop {
                match r.read_resolved_event() {
                    Err(e) => return Err(err(format!("_rels/.rels: bad XML: {e}"))),
                    Ok((_, Event::Eof)) => break,
                    Ok((_, Event::Start(e) | Event::Empty(e)))
                        if e.local_name().as_ref() == b"Relationship" =>
                    {
                        let ty = attr_str(&e, b"Type")?;
                        if ty.as_deref() == Some(ns::START_PART) {
                            let target = attr_str(&e, b"Target")?.ok_or_else(|| {
                                err("_rels/.rels: the 3D model relationship has no Target")
                            })?;
                            let t = normalize(&target);
                            if !self.names.contains_key(&t) {
                                return Err(err(format!(
                                    "_rels/.rels names the 3D model part {target}, which the \
                                     package does not contain"
                                )));
                            }
                            return Ok(t);
                        }
                    }
                    Ok(_) => {}
                }
            }
        }
        let fallback = "3d/3dmodel.model".to_string();
        if self.names.contains_key(&fallback) {
            Ok(fallback)
        } else {
            Err(err(
                "no 3D model part: neither a StartPart relationship in _rels/.rels nor \
                 /3D/3dmodel.model",
            ))
        }
    }
}

/// Part name → lookup key: percent-decoded, no leading '/', lower-case (OPC part names are
/// case-insensitive).
fn normalize(name: &str) -> String {
    let b = name.trim().trim_start_matches('/').as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let h = std::str::from_utf8(&b[i + 1..i + 3])
                .ok()
                .and_then(|s| u8::from_str_radix(s, 16).ok());
            if let Some(v) = h {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).to_lowercase()
}

// ---------------------------------------------------------------------------------------------
// Model part

/// An affine map in 3MF's row-vector convention: `p' = p · m + t`, `m[row][col]`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Affine {
    m: [[f64; 3]; 3],
    t: [f64; 3],
}

impl Affine {
    const IDENTITY: Affine = Affine {
        m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        t: [0.0; 3],
    };

    /// `"m00 m01 m02 m10 m11 m12 m20 m21 m22 m30 m31 m32"`.
    fn parse(s: &str) -> Result<Affine, IoError> {
        let v: Vec<&str> = s.split_ascii_whitespace().collect();
        if v.len() != 12 {
            return Err(err(format!(
                "transform \"{s}\" has {} numbers, 12 are required",
                v.len()
            )));
        }
        let mut n = [0.0; 12];
        for (k, x) in v.iter().enumerate() {
            n[k] = number(x.as_bytes())?;
        }
        Ok(Affine {
            m: [[n[0], n[1], n[2]], [n[3], n[4], n[5]], [n[6], n[7], n[8]]],
            t: [n[9], n[10], n[11]],
        })
    }

    fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let m = &self.m;
        let mut o = [0.0; 3];
        for (c, oc) in o.iter_mut().enumerate() {
            *oc = p[0] * m[0][c] + p[1] * m[1][c] + p[2] * m[2][c] + self.t[c];
        }
        o
    }

    /// `self` first, then `outer`.
    fn then(&self, outer: &Affine) -> Affine {
        let mut m = [[0.0; 3]; 3];
        for (r, row) in m.iter_mut().enumerate() {
            for (c, x) in row.iter_mut().enumerate() {
                *x = (0..3).map(|k| self.m[r][k] * outer.m[k][c]).sum();
            }
        }
        Affine {
            m,
            t: outer.apply(self.t),
        }
    }

    fn det(&self) -> f64 {
        let m = &self.m;
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    }
}

#[derive(Clone, Debug)]
struct Item {
    objectid: u32,
    path: Option<String>,
    transform: Affine,
}

#[derive(Clone, Debug)]
struct Component {
    objectid: u32,
    path: Option<String>,
    transform: Affine,
}

#[derive(Default, Debug)]
struct MeshData {
    positions: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    /// Per-triangle (pid, p1), allocated at the first triangle that has one; `p1 == u32::MAX`
    /// for none.
    props: Vec<(u32, u32)>,
}

#[derive(Debug)]
enum Shape {
    Mesh(MeshData),
    Components(Vec<Component>),
    Empty,
}

#[derive(Debug)]
struct Object {
    name: Option<String>,
    pid: Option<u32>,
    pindex: Option<u32>,
    cura_extruder: Option<u32>,
    shape: Shape,
}

/// A colour entry of a property group: sRGB and, for base materials, the name.
type PropEntry = (Option<[u8; 3]>, Option<String>);

#[derive(Default)]
struct Model {
    scale: f64,
    objects: HashMap<u32, Object>,
    groups: HashMap<u32, Vec<PropEntry>>,
    items: Vec<Item>,
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Ctx {
    Model,
    Resources,
    Object,
    Mesh,
    Vertices,
    Triangles,
    Components,
    Group,
    Build,
    MetadataGroup,
    CuraExtruder,
    Other,
}

fn is_core(r: &ResolveResult) -> bool {
    match r {
        ResolveResult::Bound(Namespace(n)) => {
            *n == ns::CORE.as_bytes() || *n == ns::CORE_2013.as_bytes()
        }
        ResolveResult::Unbound => true,
        ResolveResult::Unknown(_) => false,
    }
}

fn is_ns(r: &ResolveResult, uri: &str) -> bool {
    matches!(r, ResolveResult::Bound(Namespace(n)) if *n == uri.as_bytes())
}

/// A strict 3MF number (`ST_Number`: digits, sign, '.', exponent; finite).
fn number(s: &[u8]) -> Result<f64, IoError> {
    let s = s.trim_ascii();
    let ok = !s.is_empty()
        && s.iter()
            .all(|c| c.is_ascii_digit() || matches!(c, b'+' | b'-' | b'.' | b'e' | b'E'));
    let v = if ok {
        std::str::from_utf8(s)
            .ok()
            .and_then(|t| t.parse::<f64>().ok())
    } else {
        None
    };
    match v {
        Some(v) if v.is_finite() => Ok(v),
        _ => Err(err(format!(
            "\"{}\" is not a 3MF number",
            String::from_utf8_lossy(s)
        ))),
    }
}

fn uint(s: &[u8], what: &str) -> Result<u32, IoError> {
    std::str::from_utf8(s.trim_ascii())
        .ok()
        .and_then(|t| t.parse::<u32>().ok())
        .ok_or_else(|| {
            err(format!(
                "{what} \"{}\" is not a non-negative integer",
                String::from_utf8_lossy(s)
            ))
        })
}

/// The unescaped value of the unprefixed attribute `key`.
fn attr_str(e: &BytesStart, key: &[u8]) -> Result<Option<String>, IoError> {
    for a in e.attributes() {
        let a = a.map_err(|x| err(format!("bad attribute: {x}")))?;
        if a.key.as_ref() == key {
            let v = a
                .unescape_value()
                .map_err(|x| err(format!("bad attribute value: {x}")))?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

/// `#RRGGBB` or `#RRGGBBAA` → sRGB (None when malformed: colour is optional information).
fn parse_color(s: &str) -> Option<[u8; 3]> {
    let h = s.trim().strip_prefix('#')?;
    if !(h.len() == 6 || h.len() == 8) || !h.is_ascii() {
        return None;
    }
    let c = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
    Some([c(0)?, c(2)?, c(4)?])
}

fn parse_model(bytes: &[u8], part: &str, is_root: bool) -> Result<Model, IoError> {
    let ctx_err = |m: String| err(format!("/{part}: {m}"));
    let mut r = NsReader::from_reader(bytes);
    let mut stack: Vec<Ctx> = Vec::new();
    let mut model = Model {
        scale: 1.0,
        ..Model::default()
    };
    let mut seen_model = false;
    let mut seen_build = false;
    let mut seen_resources = false;
    // The object being read: id and content.
    let mut cur: Option<(u32, Object)> = None;
    let mut mesh = MeshData::default();
    let mut comps: Vec<Component> = Vec::new();
    let mut group: Option<(u32, Vec<PropEntry>)> = None;
    let mut text = String::new();
    let mut ids: HashSet<u32> = HashSet::new();
    // 3MF 0.9 (`…/2013/01`): `<color id value>` referenced by `<material colorid>`.
    let mut legacy_colors: HashMap<u32, [u8; 3]> = HashMap::new();

    loop {
        let pos = r.buffer_position();
        let (res, ev) = r
            .read_resolved_event()
            .map_err(|e| ctx_err(format!("bad XML near byte {pos}: {e}")))?;
        let (e, empty) = match ev {
            Event::Eof => break,
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                let top = stack.pop();
                end_elem(
                    top, &mut cur, &mut mesh, &mut comps, &mut group, &mut model, &mut text, part,
                )?;
                continue;
            }
            Event::Text(t) => {
                if stack.last() == Some(&Ctx::CuraExtruder) {
                    let t = t
                        .unescape()
                        .map_err(|x| ctx_err(format!("bad text: {x}")))?;
                    text.push_str(&t);
                }
                continue;
            }
            _ => continue,
        };
        let local = e.local_name();
        let local = local.as_ref();
        let parent = stack.last().copied();
        let core = is_core(&res);
        let ctx = match (parent, core, local) {
            (None, true, b"model") => {
                if seen_model {
                    return Err(ctx_err("more than one <model> element".into()));
                }
                seen_model = true;
                if let Some(u) = attr_str(&e, b"unit")? {
                    model.scale = match u.as_str() {
                        "micron" => 0.001,
                        "millimeter" => 1.0,
                        "centimeter" => 10.0,
                        "inch" => 25.4,
                        "foot" => 304.8,
                        "meter" => 1000.0,
                        other => return Err(ctx_err(format!("unknown unit \"{other}\""))),
                    };
                }
                Ctx::Model
            }
            (None, _, _) => {
                return Err(ctx_err(format!(
                    "the root element is <{}>, not a 3MF core <model>",
                    String::from_utf8_lossy(e.name().as_ref())
                )))
            }
            (Some(Ctx::Model), true, b"resources") => {
                seen_resources = true;
                Ctx::Resources
            }
            (Some(Ctx::Model), true, b"build") => {
                seen_build = true;
                Ctx::Build
            }
            (Some(Ctx::Resources), true, b"object") => {
                let mut id = None;
                let mut obj = Object {
                    name: None,
                    pid: None,
                    pindex: None,
                    cura_extruder: None,
                    shape: Shape::Empty,
                };
                for a in e.attributes() {
                    let a = a.map_err(|x| ctx_err(format!("bad attribute: {x}")))?;
                    match a.key.as_ref() {
                        b"id" => id = Some(uint(&a.value, "object id")?),
                        b"pid" => obj.pid = Some(uint(&a.value, "pid")?),
                        b"pindex" => obj.pindex = Some(uint(&a.value, "pindex")?),
                        b"materialid" => obj.pid = Some(uint(&a.value, "materialid")?),
                        b"name" => {
                            obj.name = Some(
                                a.unescape_value()
                                    .map_err(|x| ctx_err(format!("bad name: {x}")))?
                                    .into_owned(),
                            )
                        }
                        _ => {}
                    }
                }
                let id = id.ok_or_else(|| ctx_err("an <object> has no id".into()))?;
                if !ids.insert(id) {
                    return Err(ctx_err(format!("resource id {id} is used twice")));
                }
                mesh = MeshData::default();
                comps.clear();
                cur = Some((id, obj));
                Ctx::Object
            }
            (Some(Ctx::Resources), true, b"basematerials") => {
                let id = attr_str(&e, b"id")?
                    .ok_or_else(|| ctx_err("a <basematerials> has no id".into()))?;
                let id = uint(id.as_bytes(), "basematerials id")?;
                if !ids.insert(id) {
                    return Err(ctx_err(format!("resource id {id} is used twice")));
                }
                group = Some((id, Vec::new()));
                Ctx::Group
            }
            (Some(Ctx::Resources), false, b"colorgroup") if is_ns(&res, ns::MATERIAL) => {
                let id = attr_str(&e, b"id")?
                    .ok_or_else(|| ctx_err("a <colorgroup> has no id".into()))?;
                let id = uint(id.as_bytes(), "colorgroup id")?;
                if !ids.insert(id) {
                    return Err(ctx_err(format!("resource id {id} is used twice")));
                }
                group = Some((id, Vec::new()));
                Ctx::Group
            }
            (Some(Ctx::Resources), true, b"color") => {
                let id = attr_str(&e, b"id")?.and_then(|v| v.trim().parse().ok());
                let c = attr_str(&e, b"value")?.and_then(|c| parse_color(&c));
                if let (Some(id), Some(c)) = (id, c) {
                    legacy_colors.insert(id, c);
                }
                Ctx::Other
            }
            (Some(Ctx::Resources), true, b"material") => {
                let id =
                    attr_str(&e, b"id")?.ok_or_else(|| ctx_err("a <material> has no id".into()))?;
                let id = uint(id.as_bytes(), "material id")?;
                if !ids.insert(id) {
                    return Err(ctx_err(format!("resource id {id} is used twice")));
                }
                let color = attr_str(&e, b"colorid")?
                    .and_then(|v| v.trim().parse::<u32>().ok())
                    .and_then(|c| legacy_colors.get(&c).copied());
                model
                    .groups
                    .insert(id, vec![(color, attr_str(&e, b"name")?)]);
                Ctx::Other
            }
            (Some(Ctx::Group), true, b"base") => {
                let name = attr_str(&e, b"name")?;
                let color = attr_str(&e, b"displaycolor")?.and_then(|c| parse_color(&c));
                if let Some((_, g)) = &mut group {
                    g.push((color, name));
                }
                Ctx::Other
            }
            (Some(Ctx::Group), false, b"color") if is_ns(&res, ns::MATERIAL) => {
                let color = attr_str(&e, b"color")?.and_then(|c| parse_color(&c));
                if let Some((_, g)) = &mut group {
                    g.push((color, None));
                }
                Ctx::Other
            }
            (Some(Ctx::Object), true, b"mesh") => Ctx::Mesh,
            (Some(Ctx::Object), true, b"components") => Ctx::Components,
            (Some(Ctx::Object), true, b"metadatagroup") => Ctx::MetadataGroup,
            (Some(Ctx::MetadataGroup), true, b"metadata") => {
                let name = attr_str(&e, b"name")?.unwrap_or_default();
                let is_cura = match name.split_once(':') {
                    Some((pre, "extruder_nr")) => {
                        pre == "cura" || is_ns(&r.resolve(QName(pre.as_bytes()), false).0, ns::CURA)
                    }
                    _ => false,
                };
                text.clear();
                if is_cura {
                    Ctx::CuraExtruder
                } else {
                    Ctx::Other
                }
            }
            (Some(Ctx::Mesh), true, b"vertices") => Ctx::Vertices,
            (Some(Ctx::Mesh), true, b"triangles") => Ctx::Triangles,
            (Some(Ctx::Vertices), true, b"vertex") => {
                let mut p = [f64::NAN; 3];
                // Hot path: no duplicate-attribute check (it allocates per element).
                for a in e.attributes().with_checks(false) {
                    let a = a.map_err(|x| ctx_err(format!("bad attribute: {x}")))?;
                    let k = match a.key.as_ref() {
                        b"x" => 0,
                        b"y" => 1,
                        b"z" => 2,
                        _ => continue,
                    };
                    p[k] = number(&a.value)?;
                }
                if p.iter().any(|c| c.is_nan()) {
                    return Err(ctx_err(format!(
                        "vertex {} lacks an x, y or z coordinate",
                        mesh.positions.len()
                    )));
                }
                mesh.positions.push(p);
                Ctx::Other
            }
            (Some(Ctx::Triangles), true, b"triangle") => {
                let mut v = [u32::MAX; 3];
                let mut pid = None;
                let mut p1 = None;
                for a in e.attributes().with_checks(false) {
                    let a = a.map_err(|x| ctx_err(format!("bad attribute: {x}")))?;
                    match a.key.as_ref() {
                        b"v1" => v[0] = uint(&a.value, "v1")?,
                        b"v2" => v[1] = uint(&a.value, "v2")?,
                        b"v3" => v[2] = uint(&a.value, "v3")?,
                        b"pid" => pid = Some(uint(&a.value, "pid")?),
                        b"p1" => p1 = Some(uint(&a.value, "p1")?),
                        _ => {}
                    }
                }
                if v.contains(&u32::MAX) {
                    return Err(ctx_err(format!(
                        "triangle {} lacks v1, v2 or v3",
                        mesh.triangles.len()
                    )));
                }
                if pid.is_some() || p1.is_some() {
                    if mesh.props.is_empty() {
                        mesh.props = vec![(0, u32::MAX); mesh.triangles.len()];
                    }
                    let obj_pid = cur.as_ref().and_then(|(_, o)| o.pid).unwrap_or(0);
                    mesh.props
                        .push((pid.unwrap_or(obj_pid), p1.unwrap_or(u32::MAX)));
                } else if !mesh.props.is_empty() {
                    mesh.props.push((0, u32::MAX));
                }
                mesh.triangles.push(v);
                Ctx::Other
            }
            (Some(Ctx::Components), true, b"component") => {
                let mut c = Component {
                    objectid: u32::MAX,
                    path: None,
                    transform: Affine::IDENTITY,
                };
                for a in e.attributes() {
                    let a = a.map_err(|x| ctx_err(format!("bad attribute: {x}")))?;
                    let (rr, l) = r.resolve_attribute(a.key);
                    match (a.key.prefix().is_none(), l.as_ref()) {
                        (true, b"objectid") => c.objectid = uint(&a.value, "objectid")?,
                        (true, b"transform") => {
                            c.transform = Affine::parse(&String::from_utf8_lossy(&a.value))?
                        }
                        (false, b"path") if is_ns(&rr, ns::PRODUCTION) => {
                            c.path = Some(String::from_utf8_lossy(&a.value).into_owned())
                        }
                        _ => {}
                    }
                }
                if c.objectid == u32::MAX {
                    return Err(ctx_err("a <component> has no objectid".into()));
                }
                comps.push(c);
                Ctx::Other
            }
            (Some(Ctx::Build), true, b"item") => {
                let mut it = Item {
                    objectid: u32::MAX,
                    path: None,
                    transform: Affine::IDENTITY,
                };
                for a in e.attributes() {
                    let a = a.map_err(|x| ctx_err(format!("bad attribute: {x}")))?;
                    let (rr, l) = r.resolve_attribute(a.key);
                    match (a.key.prefix().is_none(), l.as_ref()) {
                        (true, b"objectid") => it.objectid = uint(&a.value, "objectid")?,
                        (true, b"transform") => {
                            it.transform = Affine::parse(&String::from_utf8_lossy(&a.value))?
                        }
                        (false, b"path") if is_ns(&rr, ns::PRODUCTION) => {
                            it.path = Some(String::from_utf8_lossy(&a.value).into_owned())
                        }
                        _ => {}
                    }
                }
                if it.objectid == u32::MAX {
                    return Err(ctx_err("a build <item> has no objectid".into()));
                }
                model.items.push(it);
                Ctx::Other
            }
            _ => Ctx::Other,
        };
        if empty {
            end_elem(
                Some(ctx),
                &mut cur,
                &mut mesh,
                &mut comps,
                &mut group,
                &mut model,
                &mut text,
                part,
            )?;
        } else {
            stack.push(ctx);
        }
    }
    if !seen_model {
        return Err(ctx_err("no <model> element".into()));
    }
    if !stack.is_empty() {
        return Err(ctx_err(format!(
            "the XML ends inside {} unclosed element(s) (file cut short?)",
            stack.len()
        )));
    }
    if !seen_resources {
        return Err(ctx_err("no <resources> element".into()));
    }
    if !seen_build && is_root {
        return Err(ctx_err("no <build> element".into()));
    }
    Ok(model)
}

#[allow(clippy::too_many_arguments)]
fn end_elem(
    top: Option<Ctx>,
    cur: &mut Option<(u32, Object)>,
    mesh: &mut MeshData,
    comps: &mut Vec<Component>,
    group: &mut Option<(u32, Vec<PropEntry>)>,
    model: &mut Model,
    text: &mut String,
    part: &str,
) -> Result<(), IoError> {
    match top {
        Some(Ctx::Mesh) => {
            if let Some((_, o)) = cur {
                o.shape = Shape::Mesh(std::mem::take(mesh));
            }
        }
        Some(Ctx::Components) => {
            if let Some((_, o)) = cur {
                o.shape = Shape::Components(std::mem::take(comps));
            }
        }
        Some(Ctx::CuraExtruder) => {
            if let Some((_, o)) = cur {
                o.cura_extruder = text.trim().parse::<u32>().ok();
            }
            text.clear();
        }
        Some(Ctx::Group) => {
            if let Some((id, g)) = group.take() {
                model.groups.insert(id, g);
            }
        }
        Some(Ctx::Object) => {
            if let Some((id, o)) = cur.take() {
                if let Shape::Mesh(m) = &o.shape {
                    let n = m.positions.len();
                    if let Some(&bad) = m.triangles.iter().flatten().find(|&&v| v as usize >= n) {
                        return Err(IoError::parse(
                            "3MF",
                            Location::Unknown,
                            format!(
                                "/{part}: a triangle of object {id} refers to vertex {bad}, \
                                 but the object has only {n} vertices"
                            ),
                        ));
                    }
                }
                model.objects.insert(id, o);
            }
        }
        _ => {}
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Slicer side files

#[derive(Debug, Default, Clone)]
struct PeVolume {
    first: u64,
    last: u64,
    name: Option<String>,
    extruder: Option<u32>,
}

/// `Slic3r_PE_model.config`: mesh object id → volumes.
fn parse_pe_config(bytes: &[u8]) -> Result<HashMap<u32, Vec<PeVolume>>, IoError> {
    let mut out: HashMap<u32, Vec<PeVolume>> = HashMap::new();
    let mut r = quick_xml::Reader::from_reader(bytes);
    let mut obj: Option<u32> = None;
    let mut vol: Option<PeVolume> = None;
    loop {
        let ev = r
            .read_event()
            .map_err(|e| err(format!("Metadata/Slic3r_PE_model.config: bad XML: {e}")))?;
        match ev {
            Event::Eof => break,
            ev @ (Event::Start(_) | Event::Empty(_)) => {
                let (e, empty) = match ev {
                    Event::Start(e) => (e, false),
                    Event::Empty(e) => (e, true),
                    _ => continue,
                };
                match e.name().as_ref() {
                    b"object" => {
                        obj = attr_str(&e, b"id")?.and_then(|s| s.trim().parse().ok());
                        if let Some(id) = obj {
                            out.entry(id).or_default();
                        }
                        if empty {
                            obj = None;
                        }
                    }
                    b"volume" => {
                        let first = attr_str(&e, b"firstid")?.and_then(|s| s.trim().parse().ok());
                        let last = attr_str(&e, b"lastid")?.and_then(|s| s.trim().parse().ok());
                        let v = match (first, last) {
                            (Some(first), Some(last)) if first <= last => PeVolume {
                                first,
                                last,
                                ..PeVolume::default()
                            },
                            _ => {
                                return Err(err(
                                    "Metadata/Slic3r_PE_model.config: a <volume> has a bad \
                                     firstid/lastid range",
                                ))
                            }
                        };
                        if empty {
                            if let Some(id) = obj {
                                out.entry(id).or_default().push(v);
                            }
                        } else {
                            vol = Some(v);
                        }
                    }
                    b"metadata" => {
                        let key = attr_str(&e, b"key")?.unwrap_or_default();
                        let value = attr_str(&e, b"value")?.unwrap_or_default();
                        if let Some(v) = &mut vol {
                            match key.as_str() {
                                "name" => v.name = Some(value),
                                "extruder" => {
                                    v.extruder = value.trim().parse().ok().filter(|&x| x > 0)
                                }
                                _ => {}
                            }
                        }
                    }
                    _ => {}
                }
            }
            Event::End(e) => match e.name().as_ref() {
                b"volume" => {
                    if let (Some(id), Some(v)) = (obj, vol.take()) {
                        out.entry(id).or_default().push(v);
                    }
                }
                b"object" => obj = None,
                _ => {}
            },
            _ => {}
        }
    }
    Ok(out)
}

#[derive(Debug, Default, Clone)]
struct BambuObject {
    name: Option<String>,
    extruder: Option<u32>,
    parts: HashMap<u32, (Option<String>, Option<u32>)>,
}

/// `model_settings.config`: build object id → object name/extruder and parts by mesh id.
fn parse_model_settings(bytes: &[u8]) -> Result<HashMap<u32, BambuObject>, IoError> {
    let mut out: HashMap<u32, BambuObject> = HashMap::new();
    let mut r = quick_xml::Reader::from_reader(bytes);
    let mut obj: Option<u32> = None;
    let mut part: Option<u32> = None;
    loop {
        let ev = r
            .read_event()
            .map_err(|e| err(format!("Metadata/model_settings.config: bad XML: {e}")))?;
        match ev {
            Event::Eof => break,
            ev @ (Event::Start(_) | Event::Empty(_)) => {
                let (e, empty) = match ev {
                    Event::Start(e) => (e, false),
                    Event::Empty(e) => (e, true),
                    _ => continue,
                };
                match e.name().as_ref() {
                    b"object" if !empty => {
                        obj = attr_str(&e, b"id")?.and_then(|s| s.trim().parse().ok());
                    }
                    b"part" | b"volume" if !empty && obj.is_some() => {
                        part = attr_str(&e, b"id")?.and_then(|s| s.trim().parse().ok());
                    }
                    b"metadata" => {
                        let Some(o) = obj else { continue };
                        let key = attr_str(&e, b"key")?.unwrap_or_default();
                        let value = attr_str(&e, b"value")?.unwrap_or_default();
                        let entry = out.entry(o).or_default();
                        let ex = || value.trim().parse::<u32>().ok().filter(|&x| x > 0);
                        match (part, key.as_str()) {
                            (Some(p), "name") => entry.parts.entry(p).or_default().0 = Some(value),
                            (Some(p), "extruder") => entry.parts.entry(p).or_default().1 = ex(),
                            (None, "name") => entry.name = Some(value),
                            (None, "extruder") => entry.extruder = ex(),
                            _ => {}
                        }
                    }
                    _ => {}
                }
            }
            Event::End(e) => match e.name().as_ref() {
                b"part" | b"volume" => part = None,
                b"object" => {
                    obj = None;
                    part = None;
                }
                _ => {}
            },
            _ => {}
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Resolving the build

struct Loader<'a> {
    pkg: Package<'a>,
    models: HashMap<String, Model>,
    pe: HashMap<u32, Vec<PeVolume>>,
    bambu: HashMap<u32, BambuObject>,
    triangles: u64,
    vertices: u64,
    parts: Vec<ThreeMfPart>,
    root: String,
}

impl Loader<'_> {
    fn load_model(&mut self, path: &str) -> Result<(), IoError> {
        if self.models.contains_key(path) {
            return Ok(());
        }
        let bytes = self.pkg.read(path)?;
        let m = parse_model(&bytes, path, path == self.root)?;
        self.models.insert(path.to_string(), m);
        Ok(())
    }

    fn emit(
        &mut self,
        path: &str,
        id: u32,
        tr: Affine,
        build_obj: u32,
        stack: &mut Vec<(String, u32)>,
    ) -> Result<(), IoError> {
        if stack.iter().any(|(p, i)| p == path && *i == id) {
            return Err(err(format!("component cycle through object {id}")));
        }
        if stack.len() >= MAX_DEPTH {
            return Err(err(format!(
                "components nested deeper than {MAX_DEPTH} levels"
            )));
        }
        let children: Vec<Component> = {
            let model = self
                .models
                .get(path)
                .ok_or_else(|| err(format!("model part /{path} is not loaded")))?;
            let obj = model.objects.get(&id).ok_or_else(|| {
                err(format!(
                    "object {id} is referenced but not defined in /{path}"
                ))
            })?;
            match &obj.shape {
                Shape::Components(c) => c.clone(),
                Shape::Empty => return Ok(()),
                Shape::Mesh(_) => Vec::new(),
            }
        };
        let is_mesh = matches!(
            self.models
                .get(path)
                .and_then(|m| m.objects.get(&id))
                .map(|o| &o.shape),
            Some(Shape::Mesh(_))
        );
        if is_mesh {
            return self.emit_mesh(path, id, tr, build_obj);
        }
        stack.push((path.to_string(), id));
        for c in children {
            let cpath = match &c.path {
                Some(p) => {
                    let p = normalize(p);
                    self.load_model(&p)?;
                    p
                }
                None => path.to_string(),
            };
            self.emit(&cpath, c.objectid, c.transform.then(&tr), build_obj, stack)?;
        }
        stack.pop();
        Ok(())
    }

    fn emit_mesh(
        &mut self,
        path: &str,
        id: u32,
        tr: Affine,
        build_obj: u32,
    ) -> Result<(), IoError> {
        let Some(model) = self.models.get(path) else {
            return Ok(());
        };
        let Some(obj) = model.objects.get(&id) else {
            return Ok(());
        };
        let Shape::Mesh(m) = &obj.shape else {
            return Ok(());
        };
        let nt = m.triangles.len() as u64;
        self.triangles += nt;
        self.vertices += m.positions.len() as u64;
        if self.triangles > MAX_TRIANGLES || self.vertices > u64::from(u32::MAX) {
            return Err(IoError::TooLarge {
                file: String::new(),
                what: format!(
                    "the build expands to more than {MAX_TRIANGLES} triangles or 2^32 vertices"
                ),
            });
        }
        // Triangle ranges: PrusaSlicer volumes of a root-model mesh, else the whole mesh.
        let mut ranges: Vec<(u64, u64, Option<&PeVolume>)> = Vec::new();
        if path == self.root {
            if let Some(vols) = self.pe.get(&id).filter(|v| !v.is_empty()) {
                let mut covered = vec![false; m.triangles.len()];
                for v in vols {
                    if v.last >= nt {
                        return Err(err(format!(
                            "Metadata/Slic3r_PE_model.config: volume {}..{} of object {id} \
                             lies outside its {nt} triangles",
                            v.first, v.last
                        )));
                    }
                    for c in &mut covered[v.first as usize..=v.last as usize] {
                        *c = true;
                    }
                    ranges.push((v.first, v.last + 1, Some(v)));
                }
                // Triangles outside every volume (PrusaSlicer drops them) stay one extra part.
                let mut t = 0;
                while t < covered.len() {
                    if covered[t] {
                        t += 1;
                        continue;
                    }
                    let s = t;
                    while t < covered.len() && !covered[t] {
                        t += 1;
                    }
                    ranges.push((s as u64, t as u64, None));
                }
            }
        }
        if ranges.is_empty() {
            ranges.push((0, nt, None));
        }
        let flip = tr.det() < 0.0;
        let bambu_obj = self.bambu.get(&build_obj);
        let bambu_part = bambu_obj.and_then(|b| b.parts.get(&id));
        let color_of = |pid: u32, idx: u32| -> PropEntry {
            model
                .groups
                .get(&pid)
                .and_then(|g| g.get(idx as usize))
                .cloned()
                .unwrap_or((None, None))
        };
        let mut new_parts = Vec::with_capacity(ranges.len());
        // Source vertex → part vertex; reset after each range (only the used entries).
        let mut map = vec![u32::MAX; m.positions.len()];
        let mut used: Vec<u32> = Vec::new();
        for (s, e, vol) in ranges {
            let (s, e) = (s as usize, e as usize);
            let mut mesh = Mesh::default();
            mesh.triangles.reserve(e - s);
            for tri in &m.triangles[s..e] {
                let mut o = [0u32; 3];
                for k in 0..3 {
                    let v = tri[k] as usize;
                    if map[v] == u32::MAX {
                        map[v] = mesh.positions.len() as u32;
                        mesh.positions.push(tr.apply(m.positions[v]));
                        used.push(tri[k]);
                    }
                    o[k] = map[v];
                }
                if flip {
                    o.swap(1, 2);
                }
                mesh.triangles.push(o);
            }
            for v in used.drain(..) {
                map[v as usize] = u32::MAX;
            }
            // Colour: object default, overridden by the range's first triangle's property.
            let mut prop = match obj.pid {
                Some(pid) => color_of(pid, obj.pindex.unwrap_or(0)),
                None => (None, None),
            };
            if let Some(&(pid, p1)) = m.props.get(s) {
                if p1 != u32::MAX && (vol.is_some() || prop.0.is_none()) {
                    prop = color_of(pid, p1);
                }
            }
            let name = vol
                .and_then(|v| v.name.clone())
                .or_else(|| bambu_part.and_then(|p| p.0.clone()))
                .or_else(|| obj.name.clone())
                .unwrap_or_else(|| format!("object_{id}"));
            let extruder = bambu_part
                .and_then(|p| p.1)
                .or_else(|| vol.and_then(|v| v.extruder))
                .or(obj.cura_extruder.and_then(|c| c.checked_add(1)))
                .or_else(|| bambu_obj.and_then(|b| b.extruder));
            new_parts.push(ThreeMfPart {
                name,
                mesh,
                color: prop.0,
                color_name: prop.1,
                extruder,
                object_id: id,
            });
        }
        self.parts.extend(new_parts);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn affine_composition_matches_sequential_application() {
        let a = Affine::parse("0 1 0 -1 0 0 0 0 1 1 2 3").unwrap();
        let b = Affine::parse("2 0 0 0 2 0 0 0 2 10 0 0").unwrap();
        let p = [1.0, 0.5, -2.0];
        let seq = b.apply(a.apply(p));
        let comp = a.then(&b).apply(p);
        for k in 0..3 {
            assert!((seq[k] - comp[k]).abs() < 1e-12);
        }
        assert_eq!(a.apply([1.0, 0.0, 0.0]), [1.0, 3.0, 3.0]);
        assert!((b.det() - 8.0).abs() < 1e-12);
    }

    #[test]
    fn transform_needs_twelve_numbers() {
        assert!(Affine::parse("1 0 0 0 1 0 0 0 1").is_err());
        assert!(Affine::parse("1 0 0 0 1 0 0 0 1 0 0 nan").is_err());
    }

    #[test]
    fn numbers_are_strict() {
        assert_eq!(number(b"1.5e2").unwrap(), 150.0);
        assert_eq!(number(b"-0.25").unwrap(), -0.25);
        for bad in [&b"nan"[..], b"inf", b"1,5", b"", b"0x10", b"1e999"] {
            assert!(number(bad).is_err(), "{:?}", String::from_utf8_lossy(bad));
        }
    }

    #[test]
    fn part_names_are_normalised() {
        assert_eq!(normalize("/3D/3dmodel.model"), "3d/3dmodel.model");
        assert_eq!(normalize("/3D/My%20Model.model"), "3d/my model.model");
        assert_eq!(normalize("%"), "%");
        assert_eq!(normalize("a%4"), "a%4");
    }

    #[test]
    fn colors_parse_with_and_without_alpha() {
        assert_eq!(parse_color("#C8102EFF"), Some([200, 16, 46]));
        assert_eq!(parse_color("#0033a0"), Some([0, 51, 160]));
        assert_eq!(parse_color("red"), None);
        assert_eq!(parse_color("#ÿÿÿ"), None);
    }
}
