//! What a cut answer carries: the piece list (JSON) and the geometry (binary).
//!
//! A *frame* (`application/x-tessera-frame`, little-endian throughout):
//!
//! ```text
//! "TSR1"  u32 json_len  json (UTF-8, padded with spaces to a multiple of 4)
//! then, when json.geometry == true, all pieces in one mesh (the page draws it as is):
//! "TSG2"  u32 piece_count  u32 vertex_count  u32 triangle_count
//!         u32[piece_count + 1]    each piece's first vertex, then vertex_count
//!         u32[piece_count + 1]    each piece's first triangle, then triangle_count
//!         f32[vertex_count * 3]   positions (mm, the layout applied)
//!         u32[triangle_count * 3] corner indices into all the positions (counter-clockwise
//!                                 from outside)
//!         i32[triangle_count]     cap index per triangle (into json.caps), -1 for the
//!                                 model's own surface
//! then, when the page asked for a stand-in (`?lod=N`) and the pieces hold more than N
//! triangles (json.standin gives its size):
//! "TSL1"  u32 piece_count
//! per piece:  u32 vertex_count  u32 triangle_count
//!             f32[vertex_count * 3]   positions
//!             u32[triangle_count * 3] corner indices
//! ```
//!
//! (the stand-in is the pieces decimated for drawing while something moves, see
//! [`crate::standin`]).
//!
//! Every section starts on a 4-byte boundary, so the page views it as typed arrays without
//! copying. Geometry is sent only when the cut or the layout changed (a new colour sends
//! the JSON alone).

use crate::engine::{self, EngineError, Product};
use crate::standin::StandInPiece;
use serde_json::{json, Value};
use std::collections::HashMap;
use tessera_cut::FaceOrigin;
use tessera_design::Recipe;

/// Cap index per triangle of each piece (-1: surface).
pub fn cap_ids(product: &Product) -> Vec<Vec<i32>> {
    let cut = &product.cut;
    let mut by_key: HashMap<(usize, u32, &[u32]), i32> = HashMap::new();
    let mut by_plane: HashMap<(usize, u32), Vec<i32>> = HashMap::new();
    for (i, c) in cut.caps.iter().enumerate() {
        by_key.insert((c.set, c.plane, c.cell.as_slice()), i as i32);
        by_plane.entry((c.set, c.plane)).or_default().push(i as i32);
    }
    cut.pieces
        .iter()
        .map(|p| {
            p.origins
                .iter()
                .map(|o| match o.unpack() {
                    FaceOrigin::Surface { .. } | FaceOrigin::Connector { .. } => -1,
                    FaceOrigin::Cap { set, plane, .. } => {
                        let set = set as usize;
                        let prefix = &p.cell[..set.min(p.cell.len())];
                        by_key
                            .get(&(set, plane, prefix))
                            .copied()
                            .or_else(|| {
                                by_plane
                                    .get(&(set, plane))
                                    .and_then(|v| (v.len() == 1).then(|| v[0]))
                            })
                            .unwrap_or(-1)
                    }
                })
                .collect()
        })
        .collect()
}

/// The piece list and colour totals for the page (and the `summary` export).
pub fn summary(
    product: &Product,
    recipe: &Recipe,
    rev: u64,
    geometry: bool,
) -> Result<Value, EngineError> {
    let density = recipe.output.density;
    let totals = engine::totals(product, density)?;
    let pieces: Vec<Value> = product
        .cut
        .pieces
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let a = &product.assignments[i];
            let bb = product.shown()[i].bbox();
            let v = product.volumes[i];
            json!({
                "id": i + 1,
                "volume": v,
                "mass_g": v / 1000.0 * density,
                "color": a.color_name,
                "color_hex": a.hex(),
                "group": a.group,
                "slot": a.slot,
                "triangles": p.mesh.triangles.len(),
                "cap_triangles": p.cap_faces(),
                "neighbors": p.neighbors.iter().map(|n| n + 1).collect::<Vec<_>>(),
                "cell": p.cell,
                "bbox": {"min": bb.min, "max": bb.max},
                "plate": product.layout.placements[i].plate + 1,
                "pin": p.pin_of().is_some(),
            })
        })
        .collect();
    let total_volume: f64 = product.volumes.iter().sum();
    Ok(json!({
        "rev": rev,
        "geometry": geometry,
        "pieces": pieces,
        "total_volume": total_volume,
        "colors": totals.iter().map(|t| json!({
            "name": t.color_name, "hex": t.hex, "slot": t.slot, "pieces": t.pieces,
            "volume": t.volume_mm3, "mass_g": t.mass_g,
        })).collect::<Vec<_>>(),
        "density_g_cm3": density,
        "caps": product.cut.caps.iter().map(|c| json!({
            "set": c.set, "plane": c.plane, "normal": c.normal, "area": c.area,
            "triangles": c.triangles, "loops": c.loops.len(),
        })).collect::<Vec<_>>(),
        "plates": product.layout.plates.iter().map(|p| json!({"group": p.group, "number": p.number, "bed": p.bed})).collect::<Vec<_>>(),
        "warnings": product.cut_warnings.iter().chain(&product.warnings).collect::<Vec<_>>(),
        "connectors": product.connectors.connectors.len(),
    }))
}

fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

/// Builds a frame: the JSON, then the geometry when given, then the stand-in when given.
pub fn frame(meta: &Value, product: Option<&Product>, standin: Option<&[StandInPiece]>) -> Vec<u8> {
    let mut text = meta.to_string().into_bytes();
    while text.len() & 3 != 0 {
        text.push(b' ');
    }
    let tris: usize = product
        .map(|p| p.shown().iter().map(|m| m.triangles.len()).sum())
        .unwrap_or(0);
    let verts: usize = product
        .map(|p| p.shown().iter().map(|m| m.positions.len()).sum())
        .unwrap_or(0);
    let mut out = Vec::with_capacity(16 + text.len() + verts * 12 + tris * 16);
    out.extend_from_slice(b"TSR1");
    put_u32(&mut out, text.len() as u32);
    out.extend_from_slice(&text);
    if let Some(p) = product {
        let caps = cap_ids(p);
        let shown = p.shown();
        out.extend_from_slice(b"TSG2");
        put_u32(&mut out, shown.len() as u32);
        put_u32(&mut out, verts as u32);
        put_u32(&mut out, tris as u32);
        let mut first = 0u32;
        for m in shown {
            put_u32(&mut out, first);
            first += m.positions.len() as u32;
        }
        put_u32(&mut out, first);
        let mut first = 0u32;
        for m in shown {
            put_u32(&mut out, first);
            first += m.triangles.len() as u32;
        }
        put_u32(&mut out, first);
        for q in shown.iter().flat_map(|m| &m.positions) {
            for c in q {
                out.extend_from_slice(&(*c as f32).to_le_bytes());
            }
        }
        let mut base = 0u32;
        for m in shown {
            for t in &m.triangles {
                for c in t {
                    put_u32(&mut out, c + base);
                }
            }
            base += m.positions.len() as u32;
        }
        for id in caps.iter().flatten() {
            out.extend_from_slice(&id.to_le_bytes());
        }
        if let Some(st) = standin {
            out.extend_from_slice(b"TSL1");
            put_u32(&mut out, st.len() as u32);
            for (pos, tris) in st {
                put_u32(&mut out, pos.len() as u32);
                put_u32(&mut out, tris.len() as u32);
                for q in pos {
                    for c in q {
                        out.extend_from_slice(&c.to_le_bytes());
                    }
                }
                for t in tris {
                    for c in t {
                        put_u32(&mut out, *c);
                    }
                }
            }
        }
    }
    out
}

/// The stand-in section of a frame (the tests use it), `None` when there is none or it is
/// malformed.
pub fn parse_standin(bytes: &[u8]) -> Option<Vec<StandInPiece>> {
    let u32_at = |o: usize| -> Option<u32> {
        Some(u32::from_le_bytes(bytes.get(o..o + 4)?.try_into().ok()?))
    };
    // skip the JSON and the pieces
    let mut o = 8 + u32_at(4)? as usize;
    if bytes.get(o..o + 4)? != b"TSG2" {
        return None;
    }
    let count = u32_at(o + 4)? as usize;
    let (nv, nt) = (u32_at(o + 8)? as usize, u32_at(o + 12)? as usize);
    o += 16 + 8 * (count + 1) + nv * 12 + nt * 16;
    if bytes.get(o..o + 4)? != b"TSL1" {
        return None;
    }
    let count = u32_at(o + 4)? as usize;
    o += 8;
    let mut out = Vec::with_capacity(count);
    for _ in 0..count {
        let nv = u32_at(o)? as usize;
        let nt = u32_at(o + 4)? as usize;
        o += 8;
        let mut pos = Vec::with_capacity(nv);
        for _ in 0..nv {
            let mut p = [0f32; 3];
            for c in &mut p {
                *c = f32::from_le_bytes(bytes.get(o..o + 4)?.try_into().ok()?);
                o += 4;
            }
            pos.push(p);
        }
        let mut tris = Vec::with_capacity(nt);
        for _ in 0..nt {
            tris.push([u32_at(o)?, u32_at(o + 4)?, u32_at(o + 8)?]);
            o += 12;
        }
        out.push((pos, tris));
    }
    Some(out)
}

/// Reads a frame back (the tests use it): the JSON and per piece (positions, triangles
/// indexing the piece's own positions, caps).
pub type Pieces = Vec<(Vec<[f32; 3]>, Vec<[u32; 3]>, Vec<i32>)>;

/// Parses a frame; `None` when it is malformed.
pub fn parse_frame(bytes: &[u8]) -> Option<(Value, Pieces)> {
    let u32_at = |o: usize| -> Option<u32> {
        Some(u32::from_le_bytes(bytes.get(o..o + 4)?.try_into().ok()?))
    };
    if bytes.get(0..4)? != b"TSR1" {
        return None;
    }
    let n = u32_at(4)? as usize;
    let meta: Value = serde_json::from_slice(bytes.get(8..8 + n)?).ok()?;
    let mut o = 8 + n;
    let mut pieces = Vec::new();
    if o < bytes.len() {
        if bytes.get(o..o + 4)? != b"TSG2" {
            return None;
        }
        let count = u32_at(o + 4)? as usize;
        let (nv, nt) = (u32_at(o + 8)? as usize, u32_at(o + 12)? as usize);
        o += 16;
        let vs: Vec<usize> = (0..=count)
            .map(|i| u32_at(o + 4 * i).map(|v| v as usize))
            .collect::<Option<_>>()?;
        o += 4 * (count + 1);
        let ts: Vec<usize> = (0..=count)
            .map(|i| u32_at(o + 4 * i).map(|v| v as usize))
            .collect::<Option<_>>()?;
        o += 4 * (count + 1);
        let (pos_at, idx_at) = (o, o + nv * 12);
        let cap_at = idx_at + nt * 12;
        let f32_at = |o: usize| -> Option<f32> {
            Some(f32::from_le_bytes(bytes.get(o..o + 4)?.try_into().ok()?))
        };
        for i in 0..count {
            let (v0, v1, t0, t1) = (vs[i], *vs.get(i + 1)?, ts[i], *ts.get(i + 1)?);
            if v1 < v0 || t1 < t0 || v1 > nv || t1 > nt {
                return None;
            }
            let pos = (v0..v1)
                .map(|v| {
                    Some([
                        f32_at(pos_at + v * 12)?,
                        f32_at(pos_at + v * 12 + 4)?,
                        f32_at(pos_at + v * 12 + 8)?,
                    ])
                })
                .collect::<Option<Vec<_>>>()?;
            let tri = (t0..t1)
                .map(|t| {
                    let c = |k: usize| u32_at(idx_at + t * 12 + k * 4)?.checked_sub(v0 as u32);
                    Some([c(0)?, c(1)?, c(2)?])
                })
                .collect::<Option<Vec<_>>>()?;
            let caps = (t0..t1)
                .map(|t| u32_at(cap_at + t * 4).map(|c| c as i32))
                .collect::<Option<Vec<_>>>()?;
            pieces.push((pos, tri, caps));
        }
    }
    Some((meta, pieces))
}
