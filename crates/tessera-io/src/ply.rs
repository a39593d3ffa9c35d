//! PLY reading (ASCII, `binary_little_endian`, `binary_big_endian`) and writing.
//!
//! **Reading.** The header is parsed fully; elements are then read in header order, every
//! property of every element by its declared type, so extra properties (colours, normals,
//! confidence...) and unknown elements are skipped correctly. The `vertex` element needs `x`,
//! `y`, `z` (any numeric type). Faces come from the `face` element's list property
//! `vertex_indices` or `vertex_index` (count and index of any integer type), polygons
//! fan-triangulated; a `tristrips` element (list `vertex_indices`, `-1` restarts a strip) is
//! turned into triangles with alternating orientation. Faces with fewer than 3 corners are
//! skipped and noted.
//!
//! **Invariant.** Not welded; indices in range and coordinates finite or a located error
//! (byte offset for binary, line for ASCII). Declared counts never drive an allocation beyond
//! what the file's size can hold, so a lying header cannot exhaust memory.
//! **Complexity.** O(n) in the file size.
//!
//! **Writing.** `binary_little_endian` by default, `ascii` on request, positions as `double`
//! (exact), faces as `list uchar int vertex_indices`.

use std::io::Write;

use tessera_mesh::Mesh;

use crate::error::{thousands, IoError, Location};
use crate::text::{show, Tokens};
use crate::{Format, Loaded};

const F: &str = "PLY";

/// Scalar types of PLY.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Ty {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Ty {
    fn parse(s: &str) -> Option<Ty> {
        Some(match s {
            "char" | "int8" => Ty::I8,
            "uchar" | "uint8" => Ty::U8,
            "short" | "int16" => Ty::I16,
            "ushort" | "uint16" => Ty::U16,
            "int" | "int32" => Ty::I32,
            "uint" | "uint32" => Ty::U32,
            "float" | "float32" => Ty::F32,
            "double" | "float64" => Ty::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Ty::I8 | Ty::U8 => 1,
            Ty::I16 | Ty::U16 => 2,
            Ty::I32 | Ty::U32 | Ty::F32 => 4,
            Ty::F64 => 8,
        }
    }

    fn is_int(self) -> bool {
        !matches!(self, Ty::F32 | Ty::F64)
    }
}

#[derive(Debug)]
enum Prop {
    Scalar(Ty),
    List(Ty, Ty),
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: Prop,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Encoding {
    Ascii,
    Le,
    Be,
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset of the data.
    data: usize,
    /// Line number of the first data line.
    data_line: usize,
}

fn parse_header(bytes: &[u8]) -> Result<Header, IoError> {
    let err = |line: usize, m: String| IoError::parse(F, Location::Line(line), m);
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        if pos >= bytes.len() {
            return Err(err(line_no, "header has no 'end_header' line".into()));
        }
        line_no += 1;
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| pos + i);
        let raw = &bytes[pos..end];
        pos = (end + 1).min(bytes.len());
        let text = String::from_utf8_lossy(raw);
        let mut words = text.split_ascii_whitespace();
        let Some(first) = words.next() else { continue };
        if line_no == 1 {
            if first != "ply" {
                return Err(err(1, "the first line must be 'ply'".into()));
            }
            continue;
        }
        match first {
            "format" => {
                encoding = Some(match words.next() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Le,
                    Some("binary_big_endian") => Encoding::Be,
                    other => {
                        return Err(err(
                            line_no,
                            format!("unknown format {}", show(other.unwrap_or("").as_bytes())),
                        ))
                    }
                });
            }
            "comment" | "obj_info" => {}
            "element" => {
                let name = words.next().unwrap_or("").to_string();
                let count = words
                    .next()
                    .and_then(|c| c.parse::<u64>().ok())
                    .ok_or_else(|| {
                        err(
                            line_no,
                            "an 'element' line needs a name and a count".to_string(),
                        )
                    })?;
                elements.push(Element {
                    name,
                    count,
                    props: Vec::new(),
                });
            }
            "property" => {
                let Some(el) = elements.last_mut() else {
                    return Err(err(line_no, "'property' before any 'element'".into()));
                };
                let t = words.next().unwrap_or("");
                let kind = if t == "list" {
                    let c = words.next().and_then(Ty::parse);
                    let i = words.next().and_then(Ty::parse);
                    match (c, i) {
                        (Some(c), Some(i)) if c.is_int() => Prop::List(c, i),
                        _ => {
                            return Err(err(
                                line_no,
                                "a list property needs an integer count type and an item type"
                                    .into(),
                            ))
                        }
                    }
                } else {
                    Prop::Scalar(Ty::parse(t).ok_or_else(|| {
                        err(
                            line_no,
                            format!("unknown property type {}", show(t.as_bytes())),
                        )
                    })?)
                };
                let name = words.next().unwrap_or("").to_string();
                el.props.push(Property { name, kind });
            }
            "end_header" => break,
            other => {
                return Err(err(
                    line_no,
                    format!(
                        "unknown header line starting with {}",
                        show(other.as_bytes())
                    ),
                ))
            }
        }
    }
    let encoding = encoding.ok_or_else(|| err(2, "the header has no 'format' line".into()))?;
    Ok(Header {
        encoding,
        elements,
        data: pos,
        data_line: line_no + 1,
    })
}

/// A source of values: ASCII tokens or binary bytes.
enum Src<'a> {
    Ascii(Tokens<'a>),
    Bin {
        bytes: &'a [u8],
        pos: usize,
        big: bool,
    },
}

/// What went wrong reading one value.
enum ReadErr {
    /// End of data.
    End,
    /// A malformed or non-integer token.
    Bad(IoError),
}

impl Src<'_> {
    fn location(&self) -> Location {
        match self {
            Src::Ascii(t) => Location::Line(t.line()),
            Src::Bin { pos, .. } => Location::Byte(*pos as u64),
        }
    }

    fn remaining(&self) -> usize {
        match self {
            Src::Ascii(_) => usize::MAX,
            Src::Bin { bytes, pos, .. } => bytes.len() - pos,
        }
    }

    fn raw<const N: usize>(bytes: &[u8], pos: &mut usize, big: bool) -> Result<[u8; N], ReadErr> {
        let s = bytes.get(*pos..*pos + N).ok_or(ReadErr::End)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        if big {
            a.reverse();
        }
        *pos += N;
        Ok(a)
    }

    fn f64(&mut self, ty: Ty) -> Result<f64, ReadErr> {
        match self {
            Src::Ascii(t) => {
                let tok = t.next_token().ok_or(ReadErr::End)?;
                std::str::from_utf8(tok)
                    .ok()
                    .and_then(|s| s.parse::<f64>().ok())
                    .ok_or_else(|| {
                        ReadErr::Bad(IoError::parse(
                            F,
                            Location::Line(t.line()),
                            format!("expected a number, found {}", show(tok)),
                        ))
                    })
            }
            Src::Bin { bytes, pos, big } => {
                let (b, p, g) = (*bytes, pos, *big);
                Ok(match ty {
                    Ty::I8 => i8::from_le_bytes(Self::raw::<1>(b, p, g)?) as f64,
                    Ty::U8 => u8::from_le_bytes(Self::raw::<1>(b, p, g)?) as f64,
                    Ty::I16 => i16::from_le_bytes(Self::raw::<2>(b, p, g)?) as f64,
                    Ty::U16 => u16::from_le_bytes(Self::raw::<2>(b, p, g)?) as f64,
                    Ty::I32 => i32::from_le_bytes(Self::raw::<4>(b, p, g)?) as f64,
                    Ty::U32 => u32::from_le_bytes(Self::raw::<4>(b, p, g)?) as f64,
                    Ty::F32 => f32::from_le_bytes(Self::raw::<4>(b, p, g)?) as f64,
                    Ty::F64 => f64::from_le_bytes(Self::raw::<8>(b, p, g)?),
                })
            }
        }
    }

    /// An integer value (list counts and indices).
    fn int(&mut self, ty: Ty) -> Result<i64, ReadErr> {
        match self {
            Src::Ascii(t) => {
                let tok = t.next_token().ok_or(ReadErr::End)?;
                std::str::from_utf8(tok)
                    .ok()
                    .and_then(|s| s.parse::<i64>().ok())
                    .ok_or_else(|| {
                        ReadErr::Bad(IoError::parse(
                            F,
                            Location::Line(t.line()),
                            format!("expected an integer, found {}", show(tok)),
                        ))
                    })
            }
            Src::Bin { .. } => {
                let loc = self.location();
                let v = self.f64(ty)?;
                if ty.is_int() || (v.fract() == 0.0 && v.abs() < 9.0e15) {
                    Ok(v as i64)
                } else {
                    Err(ReadErr::Bad(IoError::parse(
                        F,
                        loc,
                        format!("expected an integer, found {v}"),
                    )))
                }
            }
        }
    }

    /// Skips one value of a property.
    fn skip(&mut self, p: &Prop) -> Result<(), ReadErr> {
        match (self, p) {
            (Src::Ascii(t), Prop::Scalar(_)) => t.next_token().map(|_| ()).ok_or(ReadErr::End),
            (s @ Src::Ascii(_), Prop::List(c, _)) => {
                let n = s.int(*c)?;
                for _ in 0..n.max(0) {
                    if let Src::Ascii(t) = s {
                        t.next_token().ok_or(ReadErr::End)?;
                    }
                }
                Ok(())
            }
            (Src::Bin { bytes, pos, .. }, Prop::Scalar(ty)) => {
                if bytes.len() - *pos < ty.size() {
                    return Err(ReadErr::End);
                }
                *pos += ty.size();
                Ok(())
            }
            (s @ Src::Bin { .. }, Prop::List(c, i)) => {
                let n = s.int(*c)?.max(0) as u64;
                if let Src::Bin { bytes, pos, .. } = s {
                    let need = n.saturating_mul(i.size() as u64);
                    if ((bytes.len() - *pos) as u64) < need {
                        return Err(ReadErr::End);
                    }
                    *pos += need as usize;
                }
                Ok(())
            }
        }
    }
}

/// Reads a PLY file.
pub fn read_ply(bytes: &[u8]) -> Result<Loaded, IoError> {
    let h = parse_header(bytes)?;
    let format = match h.encoding {
        Encoding::Ascii => "PLY-ascii",
        Encoding::Le => "PLY-binary_little_endian",
        Encoding::Be => "PLY-binary_big_endian",
    };
    let mut src = match h.encoding {
        Encoding::Ascii => Src::Ascii(Tokens::new(bytes, h.data, h.data_line)),
        e => Src::Bin {
            bytes,
            pos: h.data,
            big: e == Encoding::Be,
        },
    };
    let vertex_count = h
        .elements
        .iter()
        .find(|e| e.name == "vertex")
        .map_or(0, |e| e.count);
    if vertex_count > u32::MAX as u64 {
        return Err(IoError::TooLarge {
            file: String::new(),
            what: format!("{vertex_count} vertices exceed the u32 index range"),
        });
    }
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut polygons = 0usize;
    let mut short_faces = 0usize;
    let mut strips = 0usize;
    let mut corner: Vec<u32> = Vec::new();
    let mut extra_elements: Vec<String> = Vec::new();
    let data_len = bytes.len().saturating_sub(h.data);

    for el in &h.elements {
        // Minimum bytes per record, to bound allocations by the file size.
        let min_rec = match h.encoding {
            Encoding::Ascii => 2 * el.props.len().max(1),
            _ => el
                .props
                .iter()
                .map(|p| match p.kind {
                    Prop::Scalar(t) => t.size(),
                    Prop::List(c, _) => c.size(),
                })
                .sum::<usize>()
                .max(1),
        };
        let cap = (el.count as usize).min(data_len / min_rec + 1);
        let ended = |src: &Src, i: u64| -> IoError {
            match src {
                Src::Ascii(t) => IoError::CountMismatch {
                    file: String::new(),
                    what: format!("the PLY header's element '{}'", el.name),
                    declared: el.count,
                    found: i,
                    location: Location::Line(t.line()),
                },
                Src::Bin { bytes, pos, .. } => IoError::Truncated {
                    file: String::new(),
                    what: format!(
                        "binary PLY declaring {} '{}' records: record {}",
                        thousands(el.count),
                        el.name,
                        thousands(i + 1)
                    ),
                    expected: (*pos + min_rec) as u64,
                    got: bytes.len() as u64,
                },
            }
        };
        let lift = |r: ReadErr, src: &Src, i: u64| match r {
            ReadErr::End => ended(src, i),
            ReadErr::Bad(e) => e,
        };
        if el.name == "vertex" {
            let find = |n: &str| {
                el.props
                    .iter()
                    .position(|p| p.name == n && matches!(p.kind, Prop::Scalar(_)))
            };
            let (Some(ix), Some(iy), Some(iz)) = (find("x"), find("y"), find("z")) else {
                return Err(IoError::parse(
                    F,
                    Location::Unknown,
                    "the vertex element needs scalar properties x, y and z",
                ));
            };
            positions.reserve(cap);
            for i in 0..el.count {
                let mut p = [0f64; 3];
                let loc = src.location();
                for (k, prop) in el.props.iter().enumerate() {
                    let slot = if k == ix {
                        Some(0)
                    } else if k == iy {
                        Some(1)
                    } else if k == iz {
                        Some(2)
                    } else {
                        None
                    };
                    match (slot, &prop.kind) {
                        (Some(c), Prop::Scalar(ty)) => {
                            p[c] = src.f64(*ty).map_err(|e| lift(e, &src, i))?
                        }
                        (_, kind) => src.skip(kind).map_err(|e| lift(e, &src, i))?,
                    }
                }
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(IoError::NonFinite {
                        file: String::new(),
                        what: format!("vertex {i}"),
                        location: loc,
                    });
                }
                positions.push(p);
            }
            continue;
        }
        let is_face = el.name == "face";
        let is_strip = el.name == "tristrips";
        let list = el.props.iter().position(|p| {
            (p.name == "vertex_indices" || p.name == "vertex_index")
                && matches!(p.kind, Prop::List(..))
        });
        let Some(list) = list.filter(|_| is_face || is_strip) else {
            extra_elements.push(el.name.clone());
            for i in 0..el.count {
                for prop in &el.props {
                    src.skip(&prop.kind).map_err(|e| lift(e, &src, i))?;
                }
            }
            continue;
        };
        triangles.reserve(cap);
        for i in 0..el.count {
            for (k, prop) in el.props.iter().enumerate() {
                let (Prop::List(ct, it), true) = (&prop.kind, k == list) else {
                    src.skip(&prop.kind).map_err(|e| lift(e, &src, i))?;
                    continue;
                };
                let n = src.int(*ct).map_err(|e| lift(e, &src, i))?;
                if n < 0 || n as u64 > (src.remaining() / it.size()) as u64 {
                    return Err(ended(&src, i));
                }
                corner.clear();
                for _ in 0..n {
                    let loc = src.location();
                    let v = src.int(*it).map_err(|e| lift(e, &src, i))?;
                    if is_strip && v == -1 {
                        corner.push(u32::MAX);
                        continue;
                    }
                    if v < 0 || v as u64 >= vertex_count {
                        return Err(IoError::IndexOutOfRange {
                            file: String::new(),
                            index: v,
                            vertices: vertex_count as usize,
                            location: loc,
                        });
                    }
                    corner.push(v as u32);
                }
                if is_strip {
                    strips += 1;
                    for run in corner.split(|&v| v == u32::MAX) {
                        for j in 2..run.len() {
                            let (a, b, c) = (run[j - 2], run[j - 1], run[j]);
                            triangles.push(if j % 2 == 0 { [a, b, c] } else { [b, a, c] });
                        }
                    }
                } else if corner.len() < 3 {
                    short_faces += 1;
                } else {
                    if corner.len() > 3 {
                        polygons += 1;
                    }
                    for j in 1..corner.len() - 1 {
                        triangles.push([corner[0], corner[j], corner[j + 1]]);
                    }
                }
            }
        }
    }
    if triangles.is_empty() {
        return Err(IoError::NoTriangles {
            file: String::new(),
            format: format.into(),
        });
    }
    let mut notes = Vec::new();
    if polygons > 0 {
        notes.push(format!("{polygons} polygon face(s) fan-triangulated"));
    }
    if strips > 0 {
        notes.push(format!("{strips} triangle strip(s) converted"));
    }
    if short_faces > 0 {
        notes.push(format!(
            "{short_faces} face(s) with fewer than 3 corners skipped"
        ));
    }
    if !extra_elements.is_empty() {
        notes.push(format!("element(s) {} ignored", extra_elements.join(", ")));
    }
    if let Src::Bin { bytes, pos, .. } = &src {
        if *pos < bytes.len() {
            notes.push(format!(
                "{} trailing byte(s) after the last element ignored",
                bytes.len() - pos
            ));
        }
    }
    let mesh = Mesh::new(positions, triangles);
    Ok(Loaded {
        input_triangles: mesh.triangles.len(),
        vertices_read: mesh.positions.len(),
        mesh,
        format: format.into(),
        kind: Format::Ply,
        notes,
    })
}

/// Writes `mesh` as PLY: binary little endian, or ASCII when `ascii`.
pub fn write_ply(w: &mut impl Write, mesh: &Mesh, ascii: bool) -> Result<(), IoError> {
    let os = |e: std::io::Error| IoError::os("", "cannot write", &e);
    let index_ty = if mesh.positions.len() > i32::MAX as usize {
        "uint"
    } else {
        "int"
    };
    write!(
        w,
        "ply\nformat {} 1.0\ncomment written by Tessera\nelement vertex {}\n\
         property double x\nproperty double y\nproperty double z\nelement face {}\n\
         property list uchar {index_ty} vertex_indices\nend_header\n",
        if ascii {
            "ascii"
        } else {
            "binary_little_endian"
        },
        mesh.positions.len(),
        mesh.triangles.len()
    )
    .map_err(os)?;
    if ascii {
        for p in &mesh.positions {
            writeln!(w, "{} {} {}", p[0], p[1], p[2]).map_err(os)?;
        }
        for t in &mesh.triangles {
            writeln!(w, "3 {} {} {}", t[0], t[1], t[2]).map_err(os)?;
        }
        return Ok(());
    }
    let mut buf = [0u8; 24];
    for p in &mesh.positions {
        for c in 0..3 {
            buf[8 * c..8 * c + 8].copy_from_slice(&p[c].to_le_bytes());
        }
        w.write_all(&buf).map_err(os)?;
    }
    let mut rec = [3u8; 13];
    for t in &mesh.triangles {
        for c in 0..3 {
            rec[1 + 4 * c..5 + 4 * c].copy_from_slice(&t[c].to_le_bytes());
        }
        w.write_all(&rec).map_err(os)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_with_extra_properties_and_quads() {
        let s =
            b"ply\r\nformat ascii 1.0\r\ncomment hi\r\nelement vertex 4\r\nproperty float x\r\n\
property uchar red\r\nproperty float y\r\nproperty float z\r\nproperty list uchar int extra\r\n\
element face 1\r\nproperty list uchar uint vertex_index\r\nproperty float q\r\nend_header\r\n\
0 9 0 0 2 5 6\r\n1 9 0 0 0\r\n1 9 1 0 1 7\r\n0 9 1 0 0\r\n4 0 1 2 3 0.5\r\n";
        let l = read_ply(s).unwrap();
        assert_eq!(l.format, "PLY-ascii");
        assert_eq!(l.mesh.positions[2], [1.0, 1.0, 0.0]);
        assert_eq!(l.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn tristrips() {
        let s = b"ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n\
property float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n\
0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 2 0\n6 0 1 2 3 -1 4\n";
        let l = read_ply(s).unwrap();
        assert_eq!(l.mesh.triangles, vec![[0, 1, 2], [2, 1, 3]]);
    }

    #[test]
    fn lying_count_does_not_allocate() {
        let s =
            b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n\
property float y\nproperty float z\nend_header\n\0\0\0\0";
        assert!(matches!(read_ply(s), Err(IoError::Truncated { .. })));
    }
}
