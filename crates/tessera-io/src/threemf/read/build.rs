//! Resolving the build of a 3MF package: build items → objects → components at any depth
//! (across model parts by `p:path`) → world-space parts, each mesh split into PrusaSlicer
//! volumes, with names, colours and extruders from the model and the slicers' side files.
//!
//! Order: build items in order, each item's mesh leaves depth-first in component order, and
//! within a mesh its PrusaSlicer volumes in order (triangles outside every volume form one
//! more part). Transforms compose child first ([`Affine::then`]); a mirroring transform
//! (negative determinant) reverses the triangles so parts stay outward-facing; everything is
//! scaled to millimetres by the root model's unit.
//!
//! Guarantees on bad input: a reference to an undefined object, a component cycle, nesting
//! deeper than 64 levels, an expansion beyond 100 million triangles or 2^32 vertices, a
//! PrusaSlicer volume past its object's triangles and a vertex that a transform makes
//! non-finite are errors; never panics. Complexity: O(output triangles + vertices of the
//! instanced meshes).

use std::collections::HashMap;

use tessera_mesh::Mesh;

use super::model::{parse_model, Model, ObjectRef, PropEntry, Shape};
use super::package::{normalize, Package};
use super::slicer::{parse_model_settings, parse_pe_config, BambuObject, PeVolume};
use super::values::{err, Affine};
use crate::error::{IoError, Location};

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

/// The parts of the package `pkg` whose root model part is `root`.
pub(super) fn resolve(pkg: Package<'_>, root: String) -> Result<Vec<ThreeMfPart>, IoError> {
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

/// The package's model parts as loaded, the slicer metadata and the parts emitted so far.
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
        let children: Vec<ObjectRef> = {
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
