//! Wavefront OBJ reading and writing (geometry only).
//!
//! **Reading.** `v x y z [w ...]` adds a vertex (extra values such as `w` or vertex colours are
//! ignored); `f` takes corners written `v`, `v/vt`, `v//vn` or `v/vt/vn`, with 1-based or
//! negative (relative to the vertices read so far) indices; polygons are fan-triangulated from
//! their first corner. Lines may continue with a trailing `\`; `#` starts a comment. `g` and `o`
//! statements name groups: each distinct group name (the statement's full text, so `o body`
//! and `g body` differ) that receives faces gets a tag, numbered in order of first appearance,
//! faces before any `g`/`o` forming the unnamed group. Face tags are set only when at least two
//! groups have faces. `vt`, `vn`, `mtllib`, `usemtl`, `s`, lines, points and free-form
//! statements are ignored (materials are not tags). Positive indices may refer to vertices
//! defined later in the file (checked at the end); faces with fewer than 3 corners are skipped
//! and noted.
//!
//! **Invariant.** The result is not welded; every index is in range and every coordinate
//! finite, or a located [`IoError`] is returned. **Complexity.** O(n) in the file size.
//!
//! **Writing.** `v` lines with Rust's shortest round-trip `f64` text (exact), `f` lines with
//! 1-based indices, and a `g tag_N` line whenever the face tag changes.

use std::io::Write;

use rustc_hash::FxHashMap;
use tessera_mesh::Mesh;

use crate::error::{IoError, Location};
use crate::text::{is_ws, parse_f64, show};
use crate::{Format, Loaded};

const F: &str = "OBJ";

/// Reads an OBJ file.
pub fn read_obj(bytes: &[u8]) -> Result<Loaded, IoError> {
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut tags: Vec<u32> = Vec::new();
    let mut group_ids: FxHashMap<Vec<u8>, u32> = FxHashMap::default();
    let mut current_group: Vec<u8> = Vec::new();
    let mut current_tag: Option<u32> = None;
    let mut polygons = 0usize;
    let mut short_faces = 0usize;
    // Largest positive index seen beyond the vertices defined so far, and its line.
    let mut forward: Option<(i64, usize)> = None;
    let mut corner: Vec<u32> = Vec::new();
    let mut joined: Vec<u8> = Vec::new();

    let mut pos = 0usize;
    let mut line_no = 0usize;
    while pos < bytes.len() {
        // Gather one logical line (joining `\` continuations).
        line_no += 1;
        let start_line = line_no;
        let mut end = memchr_nl(bytes, pos);
        let mut line: &[u8] = trim_cr(&bytes[pos..end]);
        pos = (end + 1).min(bytes.len());
        if line.last() == Some(&b'\\') {
            joined.clear();
            loop {
                let body = &line[..line.len() - 1];
                joined.extend_from_slice(body);
                joined.push(b' ');
                if pos >= bytes.len() {
                    break;
                }
                line_no += 1;
                end = memchr_nl(bytes, pos);
                line = trim_cr(&bytes[pos..end]);
                pos = (end + 1).min(bytes.len());
                if line.last() != Some(&b'\\') {
                    joined.extend_from_slice(line);
                    break;
                }
            }
            line = &joined;
        }
        let line = match line.iter().position(|&b| b == b'#') {
            Some(i) => &line[..i],
            None => line,
        };
        let mut toks = line.split(|&b| is_ws(b)).filter(|t| !t.is_empty());
        let Some(kw) = toks.next() else { continue };
        match kw {
            b"v" => {
                let mut p = [0f64; 3];
                for c in &mut p {
                    let tok = toks.next().ok_or_else(|| {
                        IoError::parse(
                            F,
                            Location::Line(start_line),
                            "a 'v' line needs three coordinates",
                        )
                    })?;
                    *c = parse_f64(tok, F, start_line)?;
                }
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(IoError::NonFinite {
                        file: String::new(),
                        what: format!("vertex {}", positions.len() + 1),
                        location: Location::Line(start_line),
                    });
                }
                positions.push(p);
            }
            b"f" | b"fo" => {
                corner.clear();
                for tok in toks {
                    let v = tok.split(|&b| b == b'/').next().unwrap_or(tok);
                    let i = crate::text::parse_i64(v, F, start_line).map_err(|_| {
                        IoError::parse(
                            F,
                            Location::Line(start_line),
                            format!("expected a vertex index, found {}", show(tok)),
                        )
                    })?;
                    let n = positions.len() as i64;
                    let idx = if i > 0 {
                        let beyond = match forward {
                            Some((m, _)) => i > m,
                            None => true,
                        };
                        if i > n && beyond {
                            forward = Some((i, start_line));
                        }
                        i - 1
                    } else if i < 0 && -i <= n {
                        n + i
                    } else {
                        return Err(IoError::IndexOutOfRange {
                            file: String::new(),
                            index: i,
                            vertices: positions.len(),
                            location: Location::Line(start_line),
                        });
                    };
                    let idx = u32::try_from(idx).map_err(|_| IoError::IndexOutOfRange {
                        file: String::new(),
                        index: i,
                        vertices: positions.len(),
                        location: Location::Line(start_line),
                    })?;
                    corner.push(idx);
                }
                if corner.len() < 3 {
                    short_faces += 1;
                    continue;
                }
                if corner.len() > 3 {
                    polygons += 1;
                }
                let tag = match current_tag {
                    Some(t) => t,
                    None => {
                        let next = group_ids.len() as u32;
                        let t = *group_ids.entry(current_group.clone()).or_insert(next);
                        current_tag = Some(t);
                        t
                    }
                };
                for j in 1..corner.len() - 1 {
                    triangles.push([corner[0], corner[j], corner[j + 1]]);
                    tags.push(tag);
                }
            }
            b"g" | b"o" => {
                current_group.clear();
                current_group.extend_from_slice(line.trim_ascii());
                current_tag = None;
            }
            _ => {}
        }
    }
    if let Some((i, line)) = forward {
        if i > positions.len() as i64 {
            return Err(IoError::IndexOutOfRange {
                file: String::new(),
                index: i,
                vertices: positions.len(),
                location: Location::Line(line),
            });
        }
    }
    if triangles.is_empty() {
        if positions.is_empty() && bytes.iter().all(|&b| is_ws(b)) {
            return Err(IoError::Empty {
                file: String::new(),
            });
        }
        return Err(IoError::NoTriangles {
            file: String::new(),
            format: F.into(),
        });
    }
    let mut notes = Vec::new();
    if polygons > 0 {
        notes.push(format!("{polygons} polygon face(s) fan-triangulated"));
    }
    if short_faces > 0 {
        notes.push(format!(
            "{short_faces} face(s) with fewer than 3 corners skipped"
        ));
    }
    let mut mesh = Mesh::new(positions, triangles);
    if group_ids.len() > 1 {
        notes.push(format!("{} groups kept as face tags", group_ids.len()));
        mesh.face_tags = Some(tags);
    }
    Ok(Loaded {
        input_triangles: mesh.triangles.len(),
        vertices_read: mesh.positions.len(),
        mesh,
        format: Format::Obj.name().into(),
        kind: Format::Obj,
        notes,
    })
}

fn memchr_nl(bytes: &[u8], from: usize) -> usize {
    bytes[from..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(bytes.len(), |i| from + i)
}

fn trim_cr(l: &[u8]) -> &[u8] {
    l.strip_suffix(b"\r").unwrap_or(l)
}

/// Writes `mesh` as OBJ (exact `f64` coordinates; `g tag_N` lines for face tags).
pub fn write_obj(w: &mut impl Write, mesh: &Mesh) -> Result<(), IoError> {
    let os = |e: std::io::Error| IoError::os("", "cannot write", &e);
    writeln!(w, "# written by Tessera").map_err(os)?;
    writeln!(
        w,
        "# {} vertices, {} triangles",
        mesh.positions.len(),
        mesh.triangles.len()
    )
    .map_err(os)?;
    for p in &mesh.positions {
        writeln!(w, "v {} {} {}", p[0], p[1], p[2]).map_err(os)?;
    }
    let mut last_tag = None;
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if let Some(tags) = &mesh.face_tags {
            let tag = tags.get(t).copied();
            if tag != last_tag {
                writeln!(w, "g tag_{}", tag.unwrap_or(0)).map_err(os)?;
                last_tag = tag;
            }
        }
        writeln!(w, "f {} {} {}", tri[0] + 1, tri[1] + 1, tri[2] + 1).map_err(os)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_syntaxes_and_negative_indices() {
        let s = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
                  f 1 2 3\nf 1/1 3/2 4/3\nf -4//1 -3//1 -2//1\nf 1/1/1 3/3/3 4/4/4\n";
        let l = read_obj(s).unwrap();
        assert_eq!(
            l.mesh.triangles,
            vec![[0, 1, 2], [0, 2, 3], [0, 1, 2], [0, 2, 3]]
        );
        assert!(l.mesh.face_tags.is_none());
    }

    #[test]
    fn continuation_comments_groups() {
        let s = b"# c\nv 0 0 0 # origin\nv 1 0 0\nv 1 1 0\nv 0 1 0\no a\nf 1 2 \\\n 3 4\ng b\nf 1 2 3\no a\nf 1 3 4\n";
        let l = read_obj(s).unwrap();
        assert_eq!(l.mesh.triangles.len(), 4);
        assert_eq!(l.mesh.face_tags, Some(vec![0, 0, 1, 0]));
        assert!(l.notes.iter().any(|n| n.contains("1 polygon")));
    }

    #[test]
    fn out_of_range_is_located() {
        let s = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 4\n";
        assert_eq!(
            read_obj(s).unwrap_err(),
            IoError::IndexOutOfRange {
                file: String::new(),
                index: 4,
                vertices: 3,
                location: Location::Line(4)
            }
        );
        let s = b"v 0 0 0\nf -1 -2 -3\n";
        assert!(matches!(
            read_obj(s),
            Err(IoError::IndexOutOfRange { index: -2, .. })
        ));
        assert!(matches!(
            read_obj(b"v 0 0 0\nf 0 1 1\n"),
            Err(IoError::IndexOutOfRange { index: 0, .. })
        ));
    }

    #[test]
    fn forward_references_are_allowed() {
        let l = read_obj(b"f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
        assert_eq!(l.mesh.triangles, vec![[0, 1, 2]]);
    }
}
