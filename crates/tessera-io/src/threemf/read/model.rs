//! One 3MF model part (XML) → its unit, resources (mesh objects, component objects, colour
//! groups) and build items, as read; nothing is resolved or transformed here.
//!
//! Accepted: the core namespace (2015/02, and the 3MF 0.9 namespace 2013/01 with its
//! `<color>` / `<material>` resources), `<basematerials>` and the Material extension's
//! `<m:colorgroup>`, object and triangle properties (`pid`, `pindex`, `p1`), `<components>`
//! with transforms and the Production extension's `p:path`, build `<item>`s, and the
//! `cura:extruder_nr` object metadata. Other elements are skipped.
//!
//! Guarantees on bad input: malformed XML, a second `<model>`, a root element that is not a
//! core `<model>`, an unknown unit, a duplicated resource id, a vertex without x/y/z, a
//! triangle without v1/v2/v3 or with an index past the object's vertices, a component or
//! item without an objectid, a bad number and an unclosed element (a file cut short) are
//! errors naming the model part; never panics. Complexity: O(size of the part).

use std::collections::{HashMap, HashSet};

use quick_xml::events::{BytesStart, BytesText, Event};
use quick_xml::name::QName;
use quick_xml::reader::NsReader;

use super::values::{attr_str, err, is_core, is_ns, number, parse_color, uint, Affine};
use crate::error::{IoError, Location};
use crate::threemf::ns;

/// A reference to an object with a transform: a build `<item>` or a `<component>`.
#[derive(Clone, Debug)]
pub(super) struct ObjectRef {
    pub(super) objectid: u32,
    /// The Production extension's `p:path`: the model part holding the object, when not this one.
    pub(super) path: Option<String>,
    pub(super) transform: Affine,
}

/// A mesh object's geometry as read.
#[derive(Default, Debug)]
pub(super) struct MeshData {
    pub(super) positions: Vec<[f64; 3]>,
    pub(super) triangles: Vec<[u32; 3]>,
    /// Per-triangle (pid, p1), allocated at the first triangle that has one; `p1 == u32::MAX`
    /// for none.
    pub(super) props: Vec<(u32, u32)>,
}

/// What an object is made of.
#[derive(Debug)]
pub(super) enum Shape {
    Mesh(MeshData),
    Components(Vec<ObjectRef>),
    Empty,
}

/// An `<object>` resource.
#[derive(Debug)]
pub(super) struct Object {
    pub(super) name: Option<String>,
    pub(super) pid: Option<u32>,
    pub(super) pindex: Option<u32>,
    pub(super) cura_extruder: Option<u32>,
    pub(super) shape: Shape,
}

/// A colour entry of a property group: sRGB and, for base materials, the name.
pub(super) type PropEntry = (Option<[u8; 3]>, Option<String>);

/// One model part as read.
#[derive(Default)]
pub(super) struct Model {
    /// Millimetres per model unit.
    pub(super) scale: f64,
    pub(super) objects: HashMap<u32, Object>,
    pub(super) groups: HashMap<u32, Vec<PropEntry>>,
    pub(super) items: Vec<ObjectRef>,
}

/// The element being read, for the context of its children.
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

/// The namespace of an element: the core one, the Material extension's, or another.
#[derive(Clone, Copy)]
struct ElementNs {
    core: bool,
    material: bool,
}

/// Parses the model part named `part` (`is_root`: the package's root model, which must have
/// a `<build>`).
pub(super) fn parse_model(bytes: &[u8], part: &str, is_root: bool) -> Result<Model, IoError> {
    let mut r = NsReader::from_reader(bytes);
    let mut p = ModelParser::new(part);
    loop {
        let pos = r.buffer_position();
        let (res, ev) = r
            .read_resolved_event()
            .map_err(|e| p.err(format!("bad XML near byte {pos}: {e}")))?;
        let (e, empty) = match ev {
            Event::Eof => break,
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                let top = p.stack.pop();
                p.end(top)?;
                continue;
            }
            Event::Text(t) => {
                p.text(&t)?;
                continue;
            }
            _ => continue,
        };
        // (the namespace borrows the reader: read what is needed of it first)
        let ens = ElementNs {
            core: is_core(&res),
            material: is_ns(&res, ns::MATERIAL),
        };
        let ctx = p.start(&r, ens, &e)?;
        if empty {
            p.end(Some(ctx))?;
        } else {
            p.stack.push(ctx);
        }
    }
    p.finish(is_root)
}

/// The state of reading one model part: the open elements, the object, mesh, components and
/// colour group being filled, and the ids seen.
struct ModelParser<'p> {
    part: &'p str,
    model: Model,
    stack: Vec<Ctx>,
    seen_model: bool,
    seen_build: bool,
    seen_resources: bool,
    /// The object being read: id and content.
    cur: Option<(u32, Object)>,
    mesh: MeshData,
    comps: Vec<ObjectRef>,
    group: Option<(u32, Vec<PropEntry>)>,
    /// The text of a `cura:extruder_nr` metadata element.
    text: String,
    ids: HashSet<u32>,
    /// 3MF 0.9 (`…/2013/01`): `<color id value>` referenced by `<material colorid>`.
    legacy_colors: HashMap<u32, [u8; 3]>,
}

impl<'p> ModelParser<'p> {
    fn new(part: &'p str) -> Self {
        ModelParser {
            part,
            model: Model {
                scale: 1.0,
                ..Model::default()
            },
            stack: Vec::new(),
            seen_model: false,
            seen_build: false,
            seen_resources: false,
            cur: None,
            mesh: MeshData::default(),
            comps: Vec::new(),
            group: None,
            text: String::new(),
            ids: HashSet::new(),
            legacy_colors: HashMap::new(),
        }
    }

    /// An error naming the model part.
    fn err(&self, m: String) -> IoError {
        err(format!("/{}: {m}", self.part))
    }

    /// Text content: kept only inside a `cura:extruder_nr` metadata element.
    fn text(&mut self, t: &BytesText) -> Result<(), IoError> {
        if self.stack.last() == Some(&Ctx::CuraExtruder) {
            let t = t
                .unescape()
                .map_err(|x| self.err(format!("bad text: {x}")))?;
            self.text.push_str(&t);
        }
        Ok(())
    }

    /// A start (or empty) element `e` in namespace `ens`: records what it holds and returns
    /// its context.
    fn start(
        &mut self,
        r: &NsReader<&[u8]>,
        ens: ElementNs,
        e: &BytesStart,
    ) -> Result<Ctx, IoError> {
        let local = e.local_name();
        let local = local.as_ref();
        let parent = self.stack.last().copied();
        let core = ens.core;
        Ok(match (parent, core, local) {
            (None, true, b"model") => {
                if self.seen_model {
                    return Err(self.err("more than one <model> element".into()));
                }
                self.seen_model = true;
                if let Some(u) = attr_str(e, b"unit")? {
                    self.model.scale = match u.as_str() {
                        "micron" => 0.001,
                        "millimeter" => 1.0,
                        "centimeter" => 10.0,
                        "inch" => 25.4,
                        "foot" => 304.8,
                        "meter" => 1000.0,
                        other => return Err(self.err(format!("unknown unit \"{other}\""))),
                    };
                }
                Ctx::Model
            }
            (None, _, _) => {
                return Err(self.err(format!(
                    "the root element is <{}>, not a 3MF core <model>",
                    String::from_utf8_lossy(e.name().as_ref())
                )))
            }
            (Some(Ctx::Model), true, b"resources") => {
                self.seen_resources = true;
                Ctx::Resources
            }
            (Some(Ctx::Model), true, b"build") => {
                self.seen_build = true;
                Ctx::Build
            }
            (Some(Ctx::Resources), true, b"object") => self.start_object(e)?,
            (Some(Ctx::Resources), true, b"basematerials") => {
                self.start_group(e, "a <basematerials> has no id", "basematerials id")?
            }
            (Some(Ctx::Resources), false, b"colorgroup") if ens.material => {
                self.start_group(e, "a <colorgroup> has no id", "colorgroup id")?
            }
            (Some(Ctx::Resources), true, b"color") => {
                let id = attr_str(e, b"id")?.and_then(|v| v.trim().parse().ok());
                let c = attr_str(e, b"value")?.and_then(|c| parse_color(&c));
                if let (Some(id), Some(c)) = (id, c) {
                    self.legacy_colors.insert(id, c);
                }
                Ctx::Other
            }
            (Some(Ctx::Resources), true, b"material") => {
                let id =
                    attr_str(e, b"id")?.ok_or_else(|| self.err("a <material> has no id".into()))?;
                let id = uint(id.as_bytes(), "material id")?;
                self.new_id(id)?;
                let color = attr_str(e, b"colorid")?
                    .and_then(|v| v.trim().parse::<u32>().ok())
                    .and_then(|c| self.legacy_colors.get(&c).copied());
                self.model
                    .groups
                    .insert(id, vec![(color, attr_str(e, b"name")?)]);
                Ctx::Other
            }
            (Some(Ctx::Group), true, b"base") => {
                let name = attr_str(e, b"name")?;
                let color = attr_str(e, b"displaycolor")?.and_then(|c| parse_color(&c));
                if let Some((_, g)) = &mut self.group {
                    g.push((color, name));
                }
                Ctx::Other
            }
            (Some(Ctx::Group), false, b"color") if ens.material => {
                let color = attr_str(e, b"color")?.and_then(|c| parse_color(&c));
                if let Some((_, g)) = &mut self.group {
                    g.push((color, None));
                }
                Ctx::Other
            }
            (Some(Ctx::Object), true, b"mesh") => Ctx::Mesh,
            (Some(Ctx::Object), true, b"components") => Ctx::Components,
            (Some(Ctx::Object), true, b"metadatagroup") => Ctx::MetadataGroup,
            (Some(Ctx::MetadataGroup), true, b"metadata") => {
                let name = attr_str(e, b"name")?.unwrap_or_default();
                let is_cura = match name.split_once(':') {
                    Some((pre, "extruder_nr")) => {
                        pre == "cura" || is_ns(&r.resolve(QName(pre.as_bytes()), false).0, ns::CURA)
                    }
                    _ => false,
                };
                self.text.clear();
                if is_cura {
                    Ctx::CuraExtruder
                } else {
                    Ctx::Other
                }
            }
            (Some(Ctx::Mesh), true, b"vertices") => Ctx::Vertices,
            (Some(Ctx::Mesh), true, b"triangles") => Ctx::Triangles,
            (Some(Ctx::Vertices), true, b"vertex") => {
                self.vertex(e)?;
                Ctx::Other
            }
            (Some(Ctx::Triangles), true, b"triangle") => {
                self.triangle(e)?;
                Ctx::Other
            }
            (Some(Ctx::Components), true, b"component") => {
                let c = self.object_ref(r, e, "a <component> has no objectid")?;
                self.comps.push(c);
                Ctx::Other
            }
            (Some(Ctx::Build), true, b"item") => {
                let it = self.object_ref(r, e, "a build <item> has no objectid")?;
                self.model.items.push(it);
                Ctx::Other
            }
            _ => Ctx::Other,
        })
    }

    /// Claims resource id `id` (ids are unique across all resources of a part).
    fn new_id(&mut self, id: u32) -> Result<(), IoError> {
        if !self.ids.insert(id) {
            return Err(self.err(format!("resource id {id} is used twice")));
        }
        Ok(())
    }

    /// `<object id pid pindex materialid name>`: starts a new object.
    fn start_object(&mut self, e: &BytesStart) -> Result<Ctx, IoError> {
        let mut id = None;
        let mut obj = Object {
            name: None,
            pid: None,
            pindex: None,
            cura_extruder: None,
            shape: Shape::Empty,
        };
        for a in e.attributes() {
            let a = a.map_err(|x| self.err(format!("bad attribute: {x}")))?;
            match a.key.as_ref() {
                b"id" => id = Some(uint(&a.value, "object id")?),
                b"pid" => obj.pid = Some(uint(&a.value, "pid")?),
                b"pindex" => obj.pindex = Some(uint(&a.value, "pindex")?),
                b"materialid" => obj.pid = Some(uint(&a.value, "materialid")?),
                b"name" => {
                    obj.name = Some(
                        a.unescape_value()
                            .map_err(|x| self.err(format!("bad name: {x}")))?
                            .into_owned(),
                    )
                }
                _ => {}
            }
        }
        let id = id.ok_or_else(|| self.err("an <object> has no id".into()))?;
        self.new_id(id)?;
        self.mesh = MeshData::default();
        self.comps.clear();
        self.cur = Some((id, obj));
        Ok(Ctx::Object)
    }

    /// `<basematerials id>` / `<m:colorgroup id>`: starts a colour group.
    fn start_group(&mut self, e: &BytesStart, no_id: &str, what: &str) -> Result<Ctx, IoError> {
        let id = attr_str(e, b"id")?.ok_or_else(|| self.err(no_id.into()))?;
        let id = uint(id.as_bytes(), what)?;
        self.new_id(id)?;
        self.group = Some((id, Vec::new()));
        Ok(Ctx::Group)
    }

    /// `<vertex x y z>` (the hot path: no duplicate-attribute check, it allocates per element).
    fn vertex(&mut self, e: &BytesStart) -> Result<(), IoError> {
        let mut p = [f64::NAN; 3];
        for a in e.attributes().with_checks(false) {
            let a = a.map_err(|x| self.err(format!("bad attribute: {x}")))?;
            let k = match a.key.as_ref() {
                b"x" => 0,
                b"y" => 1,
                b"z" => 2,
                _ => continue,
            };
            p[k] = number(&a.value)?;
        }
        if p.iter().any(|c| c.is_nan()) {
            return Err(self.err(format!(
                "vertex {} lacks an x, y or z coordinate",
                self.mesh.positions.len()
            )));
        }
        self.mesh.positions.push(p);
        Ok(())
    }

    /// `<triangle v1 v2 v3 pid p1>`: the triangle and its property (the object's `pid` when
    /// only `p1` is given).
    fn triangle(&mut self, e: &BytesStart) -> Result<(), IoError> {
        let mut v = [u32::MAX; 3];
        let mut pid = None;
        let mut p1 = None;
        for a in e.attributes().with_checks(false) {
            let a = a.map_err(|x| self.err(format!("bad attribute: {x}")))?;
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
            return Err(self.err(format!(
                "triangle {} lacks v1, v2 or v3",
                self.mesh.triangles.len()
            )));
        }
        let mesh = &mut self.mesh;
        if pid.is_some() || p1.is_some() {
            if mesh.props.is_empty() {
                mesh.props = vec![(0, u32::MAX); mesh.triangles.len()];
            }
            let obj_pid = self.cur.as_ref().and_then(|(_, o)| o.pid).unwrap_or(0);
            mesh.props
                .push((pid.unwrap_or(obj_pid), p1.unwrap_or(u32::MAX)));
        } else if !mesh.props.is_empty() {
            mesh.props.push((0, u32::MAX));
        }
        mesh.triangles.push(v);
        Ok(())
    }

    /// `<component>` / `<item>`: `objectid`, `transform` and the Production `p:path`.
    fn object_ref(
        &self,
        r: &NsReader<&[u8]>,
        e: &BytesStart,
        no_id: &str,
    ) -> Result<ObjectRef, IoError> {
        let mut c = ObjectRef {
            objectid: u32::MAX,
            path: None,
            transform: Affine::IDENTITY,
        };
        for a in e.attributes() {
            let a = a.map_err(|x| self.err(format!("bad attribute: {x}")))?;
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
            return Err(self.err(no_id.into()));
        }
        Ok(c)
    }

    /// The end of an element of context `top`: moves what it filled into its owner.
    fn end(&mut self, top: Option<Ctx>) -> Result<(), IoError> {
        match top {
            Some(Ctx::Mesh) => {
                if let Some((_, o)) = &mut self.cur {
                    o.shape = Shape::Mesh(std::mem::take(&mut self.mesh));
                }
            }
            Some(Ctx::Components) => {
                if let Some((_, o)) = &mut self.cur {
                    o.shape = Shape::Components(std::mem::take(&mut self.comps));
                }
            }
            Some(Ctx::CuraExtruder) => {
                if let Some((_, o)) = &mut self.cur {
                    o.cura_extruder = self.text.trim().parse::<u32>().ok();
                }
                self.text.clear();
            }
            Some(Ctx::Group) => {
                if let Some((id, g)) = self.group.take() {
                    self.model.groups.insert(id, g);
                }
            }
            Some(Ctx::Object) => {
                if let Some((id, o)) = self.cur.take() {
                    if let Shape::Mesh(m) = &o.shape {
                        let n = m.positions.len();
                        if let Some(&bad) = m.triangles.iter().flatten().find(|&&v| v as usize >= n)
                        {
                            return Err(IoError::parse(
                                "3MF",
                                Location::Unknown,
                                format!(
                                    "/{}: a triangle of object {id} refers to vertex {bad}, \
                                     but the object has only {n} vertices",
                                    self.part
                                ),
                            ));
                        }
                    }
                    self.model.objects.insert(id, o);
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// The end of the part: checks what must be there and returns the model.
    fn finish(self, is_root: bool) -> Result<Model, IoError> {
        if !self.seen_model {
            return Err(self.err("no <model> element".into()));
        }
        if !self.stack.is_empty() {
            return Err(self.err(format!(
                "the XML ends inside {} unclosed element(s) (file cut short?)",
                self.stack.len()
            )));
        }
        if !self.seen_resources {
            return Err(self.err("no <resources> element".into()));
        }
        if !self.seen_build && is_root {
            return Err(self.err("no <build> element".into()));
        }
        Ok(self.model)
    }
}
