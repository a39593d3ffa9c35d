//! OFF (Object File Format) reading and writing.
//!
//! **Reading.** A header keyword `OFF` with optional prefixes `ST`, `C`, `N`, `4` (e.g. `COFF`,
//! `NOFF`, `CNOFF`; the counts may follow on the same line), then `vertices faces edges`, then
//! one vertex per line (`x y z`, then normal, colour and texture values as the prefixes say:
//! only the first three numbers are used, the rest of the line is skipped), then faces
//! `n i1 ... in [colour]` (polygons fan-triangulated, trailing colour values skipped). `#`
//! starts a comment anywhere. `4OFF` (4D) and binary OFF are rejected as unsupported.
//!
//! **Invariant.** Not welded; indices in range, coordinates finite, declared counts present, or
//! a located error. **Complexity.** O(n) in the file size.
//!
//! **Writing.** `OFF`, counts, vertices with shortest round-trip `f64` text, `3 a b c` faces.

use std::io::Write;

use tessera_mesh::Mesh;

use crate::error::{IoError, Location};
use crate::text::{is_ws, parse_f64, parse_i64, show};
use crate::{Format, Loaded};

const F: &str = "OFF";

/// Line-oriented reader skipping comments and blank lines.
struct Lines<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Lines<'a> {
    /// Next non-empty line (comment removed), with its number.
    fn next_line(&mut self) -> Option<(&'a [u8], usize)> {
        while self.pos < self.bytes.len() {
            let b = self.bytes;
            let end = b[self.pos..]
                .iter()
                .position(|&c| c == b'\n')
                .map_or(b.len(), |i| self.pos + i);
            let mut l = &b[self.pos..end];
            self.pos = (end + 1).min(b.len());
            self.line += 1;
            if let Some(i) = l.iter().position(|&c| c == b'#') {
                l = &l[..i];
            }
            if l.iter().any(|&c| !is_ws(c)) {
                return Some((l, self.line));
            }
        }
        None
    }
}

fn words(l: &[u8]) -> impl Iterator<Item = &[u8]> {
    l.split(|&b| is_ws(b)).filter(|t| !t.is_empty())
}

/// Reads an OFF file.
pub fn read_off(bytes: &[u8]) -> Result<Loaded, IoError> {
    let mut lines = Lines {
        bytes,
        pos: 0,
        line: 0,
    };
    let Some((first, first_no)) = lines.next_line() else {
        return Err(IoError::Empty {
            file: String::new(),
        });
    };
    let mut w = words(first);
    let kw = w.next().unwrap_or(b"");
    let prefix = kw
        .strip_suffix(b"OFF")
        .filter(|p| p.iter().all(|c| b"STCN4n".contains(c)))
        .ok_or_else(|| {
            IoError::parse(
                F,
                Location::Line(first_no),
                format!("expected the keyword 'OFF', found {}", show(kw)),
            )
        })?;
    if prefix.contains(&b'4') || prefix.contains(&b'n') {
        return Err(IoError::Unsupported {
            file: String::new(),
            what: format!(
                "{}-dimensional OFF ('{}')",
                if prefix.contains(&b'n') { "n" } else { "4" },
                String::from_utf8_lossy(kw)
            ),
        });
    }
    let mut rest: Vec<&[u8]> = w.collect();
    if rest.first() == Some(&&b"BINARY"[..]) {
        return Err(IoError::Unsupported {
            file: String::new(),
            what: "binary OFF".into(),
        });
    }
    let mut counts_line = first_no;
    if rest.is_empty() {
        let Some((l, n)) = lines.next_line() else {
            return Err(IoError::parse(
                F,
                Location::Line(first_no),
                "missing the 'vertices faces edges' counts",
            ));
        };
        rest = words(l).collect();
        counts_line = n;
    }
    if rest.len() < 2 {
        return Err(IoError::parse(
            F,
            Location::Line(counts_line),
            "expected the counts 'vertices faces edges'",
        ));
    }
    let nv = parse_i64(rest[0], F, counts_line)?;
    let nf = parse_i64(rest[1], F, counts_line)?;
    if nv < 0 || nf < 0 {
        return Err(IoError::parse(
            F,
            Location::Line(counts_line),
            "negative element count",
        ));
    }
    let (nv, nf) = (nv as u64, nf as u64);
    if nv > u32::MAX as u64 {
        return Err(IoError::TooLarge {
            file: String::new(),
            what: format!("{nv} vertices exceed the u32 index range"),
        });
    }
    // Each line takes at least 2 bytes: bound allocations by the file size.
    let cap = bytes.len() / 2 + 1;
    let mut positions: Vec<[f64; 3]> = Vec::with_capacity((nv as usize).min(cap));
    for i in 0..nv {
        let Some((l, n)) = lines.next_line() else {
            return Err(IoError::CountMismatch {
                file: String::new(),
                what: "the OFF header's vertex count".into(),
                declared: nv,
                found: i,
                location: Location::Line(lines.line),
            });
        };
        let mut p = [0f64; 3];
        let mut w = words(l);
        for c in &mut p {
            let tok = w.next().ok_or_else(|| {
                IoError::parse(F, Location::Line(n), "a vertex needs three coordinates")
            })?;
            *c = parse_f64(tok, F, n)?;
        }
        if !p.iter().all(|c| c.is_finite()) {
            return Err(IoError::NonFinite {
                file: String::new(),
                what: format!("vertex {i}"),
                location: Location::Line(n),
            });
        }
        positions.push(p);
    }
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity((nf as usize).min(cap));
    let mut polygons = 0usize;
    let mut short_faces = 0usize;
    let mut corner: Vec<u32> = Vec::new();
    for i in 0..nf {
        let Some((l, n)) = lines.next_line() else {
            return Err(IoError::CountMismatch {
                file: String::new(),
                what: "the OFF header's face count".into(),
                declared: nf,
                found: i,
                location: Location::Line(lines.line),
            });
        };
        let mut w = words(l);
        let k = parse_i64(w.next().unwrap_or(b""), F, n)?;
        if k < 0 {
            return Err(IoError::parse(
                F,
                Location::Line(n),
                "negative corner count",
            ));
        }
        corner.clear();
        for _ in 0..k {
            let tok = w.next().ok_or_else(|| {
                IoError::parse(
                    F,
                    Location::Line(n),
                    format!("face declares {k} corners but lists fewer"),
                )
            })?;
            let v = parse_i64(tok, F, n)?;
            if v < 0 || v as u64 >= nv {
                return Err(IoError::IndexOutOfRange {
                    file: String::new(),
                    index: v,
                    vertices: nv as usize,
                    location: Location::Line(n),
                });
            }
            corner.push(v as u32);
        }
        if corner.len() < 3 {
            short_faces += 1;
            continue;
        }
        if corner.len() > 3 {
            polygons += 1;
        }
        for j in 1..corner.len() - 1 {
            triangles.push([corner[0], corner[j], corner[j + 1]]);
        }
    }
    if triangles.is_empty() {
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
    if !prefix.is_empty() {
        notes.push(format!(
            "{} variant: extra per-vertex values ignored",
            String::from_utf8_lossy(kw)
        ));
    }
    let mesh = Mesh::new(positions, triangles);
    Ok(Loaded {
        input_triangles: mesh.triangles.len(),
        vertices_read: mesh.positions.len(),
        mesh,
        format: Format::Off.name().into(),
        kind: Format::Off,
        notes,
    })
}

/// Writes `mesh` as OFF (exact `f64` coordinates).
pub fn write_off(w: &mut impl Write, mesh: &Mesh) -> Result<(), IoError> {
    let os = |e: std::io::Error| IoError::os("", "cannot write", &e);
    writeln!(w, "OFF\n# written by Tessera").map_err(os)?;
    writeln!(w, "{} {} 0", mesh.positions.len(), mesh.triangles.len()).map_err(os)?;
    for p in &mesh.positions {
        writeln!(w, "{} {} {}", p[0], p[1], p[2]).map_err(os)?;
    }
    for t in &mesh.triangles {
        writeln!(w, "3 {} {} {}", t[0], t[1], t[2]).map_err(os)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coff_with_comments_and_quads() {
        let s = b"# hello\nCOFF 4 1 0\n0 0 0 255 0 0 255\n1 0 0 255 0 0 255 # c\n\n1 1 0 1 1 1 1\n0 1 0 1 1 1 1\n4 0 1 2 3 255 0 0\n";
        let l = read_off(s).unwrap();
        assert_eq!(l.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(l.mesh.positions[3], [0.0, 1.0, 0.0]);
    }

    #[test]
    fn missing_faces() {
        let s = b"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
        assert!(matches!(
            read_off(s),
            Err(IoError::CountMismatch {
                declared: 2,
                found: 1,
                ..
            })
        ));
    }
}
