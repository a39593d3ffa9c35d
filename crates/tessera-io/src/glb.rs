//! GLB (binary glTF 2.0) writing of coloured multi-part models, for viewers and the web.
//!
//! Layout: one scene with one root node `"tessera"` whose `matrix` turns Tessera's Z-up
//! millimetres into glTF's Y-up metres ((x, y, z) mm → (x, z, −y) · 0.001 m), and one child
//! node per part (named after the part) with one mesh of one triangle primitive: `POSITION`
//! (`FLOAT` VEC3 with exact `min`/`max`) and `UNSIGNED_INT` indices. No normals are written,
//! so viewers shade flat (the glTF rule for primitives without `NORMAL`). One material per
//! distinct colour, named after it: `pbrMetallicRoughness.baseColorFactor` is the colour in
//! *linear* RGB (converted from sRGB), `metallicFactor` 0, `roughnessFactor` 0.8.
//!
//! Container: 12-byte header (`glTF`, version 2, length), a JSON chunk padded with spaces and
//! a BIN chunk padded with zeros, both 4-byte aligned; every buffer view starts on a 4-byte
//! boundary. Parts keep their own vertex blocks (only the vertices they use).
//!
//! Invariant: the file is written atomically; accessor `min`/`max` are computed from the
//! very `f32` values stored. Complexity: O(vertices + triangles); the whole BIN chunk is built
//! in memory (16 bytes per vertex-index pair and 12 per vertex).

use std::path::Path;

use serde_json::{json, Value};

use crate::colored::{
    atomic_write_path, check_parts, srgb_to_linear, ColoredPart, Palette, VertexBlock,
};
use crate::error::IoError;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const TRIANGLES: u32 = 4;

/// Writes `parts` as a binary glTF 2.0 file (atomically). See the module documentation.
///
/// ```
/// use tessera_io::colored::ColoredPart;
/// use tessera_io::glb::write_glb;
/// use tessera_mesh::Mesh;
/// let tet = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
/// );
/// let part = ColoredPart { name: "tip".into(), mesh: tet, color: [200, 16, 46],
///                          color_name: "red".into(), slot: 1 };
/// let path = std::env::temp_dir().join(format!("tessera-doc-{}.glb", std::process::id()));
/// write_glb(&path, &[part]).unwrap();
/// let bytes = std::fs::read(&path).unwrap();
/// assert_eq!(&bytes[0..4], b"glTF");
/// assert_eq!(bytes.len() % 4, 0);
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_glb(path: &Path, parts: &[ColoredPart]) -> Result<(), IoError> {
    let file = path.display().to_string();
    let bytes = glb_bytes(parts).map_err(|e| e.with_file(&file))?;
    atomic_write_path(path, |w| w.write_all(&bytes))
}

/// The GLB file of [`write_glb`] in memory.
pub fn glb_bytes(parts: &[ColoredPart]) -> Result<Vec<u8>, IoError> {
    check_parts(parts, "GLB")?;
    let palette = Palette::of(parts);
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut meshes = Vec::new();
    let mut nodes = vec![Value::Null]; // root, filled below
    let mut block = VertexBlock::default();
    for (i, p) in parts.iter().enumerate() {
        block.build(&p.mesh);
        // Positions.
        let pos_offset = bin.len();
        let mut min = [f32::INFINITY; 3];
        let mut max = [f32::NEG_INFINITY; 3];
        for &v in &block.order {
            let q = p.mesh.positions[v as usize];
            for k in 0..3 {
                let c = q[k] as f32;
                min[k] = min[k].min(c);
                max[k] = max[k].max(c);
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
        let pos_len = bin.len() - pos_offset;
        // Indices (u32, already 4-aligned since positions are 12 bytes per vertex).
        let idx_offset = bin.len();
        for t in &block.triangles {
            for v in t {
                bin.extend_from_slice(&v.to_le_bytes());
            }
        }
        let idx_len = bin.len() - idx_offset;
        if bin.len() > u32::MAX as usize - 64 {
            return Err(IoError::TooLarge {
                file: String::new(),
                what: "GLB binary chunk beyond 4 GiB".into(),
            });
        }
        let pv = views.len();
        views.push(
            json!({"buffer": 0, "byteOffset": pos_offset, "byteLength": pos_len,
                          "target": ARRAY_BUFFER}),
        );
        views.push(
            json!({"buffer": 0, "byteOffset": idx_offset, "byteLength": idx_len,
                          "target": ELEMENT_ARRAY_BUFFER}),
        );
        let pa = accessors.len();
        accessors.push(json!({
            "bufferView": pv, "componentType": FLOAT, "count": block.order.len(),
            "type": "VEC3",
            "min": min.iter().map(|&x| f64::from(x)).collect::<Vec<_>>(),
            "max": max.iter().map(|&x| f64::from(x)).collect::<Vec<_>>(),
        }));
        accessors.push(json!({
            "bufferView": pv + 1, "componentType": UNSIGNED_INT,
            "count": block.triangles.len() * 3, "type": "SCALAR",
        }));
        meshes.push(json!({
            "name": p.name,
            "primitives": [{
                "attributes": {"POSITION": pa},
                "indices": pa + 1,
                "material": palette.part_color[i],
                "mode": TRIANGLES,
            }],
        }));
        nodes.push(json!({"name": p.name, "mesh": i}));
    }
    let s = 0.001;
    nodes[0] = json!({
        "name": "tessera",
        // Column-major: x → x, y → −z, z → y, scaled from millimetres to metres.
        "matrix": [s, 0.0, 0.0, 0.0,  0.0, 0.0, -s, 0.0,  0.0, s, 0.0, 0.0,  0.0, 0.0, 0.0, 1.0],
        "children": (1..=parts.len()).collect::<Vec<_>>(),
    });
    let materials: Vec<Value> = palette
        .colors
        .iter()
        .map(|c| {
            let [r, g, b] = c.rgb.map(srgb_to_linear);
            json!({
                "name": c.name,
                "pbrMetallicRoughness": {
                    "baseColorFactor": [r, g, b, 1.0],
                    "metallicFactor": 0.0,
                    "roughnessFactor": 0.8,
                },
            })
        })
        .collect();
    let doc = json!({
        "asset": {"version": "2.0", "generator": format!("Tessera {}", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"name": "model", "nodes": [0]}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}],
    });
    let mut js = serde_json::to_vec(&doc).map_err(|e| IoError::Unsupported {
        file: String::new(),
        what: format!("GLB JSON: {e}"),
    })?;
    while js.len() & 3 != 0 {
        js.push(b' ');
    }
    while bin.len() & 3 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + js.len() + 8 + bin.len();
    if total > u32::MAX as usize {
        return Err(IoError::TooLarge {
            file: String::new(),
            what: "GLB file beyond 4 GiB".into(),
        });
    }
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    Ok(out)
}
