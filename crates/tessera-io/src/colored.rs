//! Writers for coloured multi-part models: OBJ + MTL and PLY with face colours, plus the
//! [`ColoredPart`] type shared with the 3MF and GLB writers.
//!
//! A [`ColoredPart`] is one printable piece: a closed mesh already placed in the output frame
//! (the layout applied), its sRGB colour with a human name, and the 1-based filament slot it
//! prints with. Writers never weld or reorder geometry across parts: every part keeps its own
//! vertex block (only the vertices its triangles use, in first-use order), so a part can be
//! recovered from any output exactly.
//!
//! - [`write_obj_mtl`]: `NAME.obj` + `NAME.mtl`, one `newmtl` per distinct colour, an `o`/`g`
//!   pair and a `usemtl` per part, `Kd` = sRGB/255 (the OBJ convention), `Ka 0 0 0`, no `Tr`.
//! - [`number_slots_by_first_use`]: 1-based filament slots by first use of each colour.
//! - [`write_ply_colored`]: binary little-endian PLY, float32 positions, per-face
//!   `uchar red green blue`, one `comment` line per part (name, colour, slot, face range).
//!
//! Invariant: a writer either replaces the target file(s) completely or leaves them untouched
//! (temporary file + rename). Parts are validated first: at least one part,
//! every part non-empty with in-range indices and finite coordinates.
//! Complexity: O(total vertices + triangles) time and O(largest part's vertex count) extra memory.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use tessera_mesh::Mesh;

use crate::error::{IoError, Location};

/// One coloured piece of a multi-part model.
#[derive(Clone, Debug, PartialEq)]
pub struct ColoredPart {
    /// Part name (shown by slicers and viewers), e.g. `"piece_03"`.
    pub name: String,
    /// The piece's closed mesh, already placed (layout applied), in millimetres.
    pub mesh: Mesh,
    /// Display colour, sRGB 0..=255.
    pub color: [u8; 3],
    /// Human name of the colour, e.g. `"Red PLA"` or `"red"`.
    pub color_name: String,
    /// 1-based filament / extruder slot.
    pub slot: u32,
}

/// Numbers the filament slots by first use of each distinct colour (sRGB value): the first
/// part's colour gets slot 1, the next new colour slot 2, and so on. Returns the number of
/// slots used. A convenience for callers without their own filament assignment.
///
/// ```
/// use tessera_io::colored::{number_slots_by_first_use, ColoredPart};
/// let p = |c: [u8; 3]| ColoredPart { name: String::new(), mesh: Default::default(),
///                                    color: c, color_name: String::new(), slot: 0 };
/// let mut parts = vec![p([9, 9, 9]), p([1, 1, 1]), p([9, 9, 9])];
/// assert_eq!(number_slots_by_first_use(&mut parts), 2);
/// assert_eq!(parts.iter().map(|p| p.slot).collect::<Vec<_>>(), [1, 2, 1]);
/// ```
pub fn number_slots_by_first_use(parts: &mut [ColoredPart]) -> u32 {
    let mut seen: HashMap<[u8; 3], u32> = HashMap::new();
    for p in parts.iter_mut() {
        let next = seen.len() as u32 + 1;
        p.slot = *seen.entry(p.color).or_insert(next);
    }
    seen.len() as u32
}

/// Writes `obj_path` and, beside it, `obj_path` with the extension `mtl`: one material per
/// distinct colour (`newmtl` named after the colour), one `o`/`g` pair per part.
///
/// ```
/// use tessera_io::colored::{write_obj_mtl, ColoredPart};
/// use tessera_mesh::Mesh;
/// let tet = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
/// );
/// let part = ColoredPart { name: "tip".into(), mesh: tet, color: [200, 16, 46],
///                          color_name: "red".into(), slot: 1 };
/// let dir = std::env::temp_dir().join(format!("tessera-doc-obj-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// write_obj_mtl(&dir.join("model.obj"), &[part]).unwrap();
/// let mtl = std::fs::read_to_string(dir.join("model.mtl")).unwrap();
/// assert!(mtl.contains("newmtl red"));
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_obj_mtl(obj_path: &Path, parts: &[ColoredPart]) -> Result<(), IoError> {
    check_parts(parts, "OBJ")?;
    let palette = Palette::of(parts);
    let mtl_path = obj_path.with_extension("mtl");
    let mtl_file = mtl_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model.mtl".to_string());
    let names = material_names(&palette);

    let mut mtl = String::new();
    let _ = writeln!(mtl, "# Tessera {} materials", env!("CARGO_PKG_VERSION"));
    for (k, c) in palette.colors.iter().enumerate() {
        let [r, g, b] = c.rgb.map(|v| f32::from(v) / 255.0);
        let _ = writeln!(mtl, "\nnewmtl {}", names[k]);
        let _ = writeln!(mtl, "# colour \"{}\" #{}", one_line(&c.name), hex(c.rgb));
        let _ = writeln!(mtl, "Ka 0 0 0\nKd {r} {g} {b}\nKs 0 0 0\nd 1\nillum 1");
    }
    atomic_write_path(&mtl_path, |w| w.write_all(mtl.as_bytes()))?;

    atomic_write_path(obj_path, |w| {
        writeln!(
            w,
            "# Tessera {} — {} parts",
            env!("CARGO_PKG_VERSION"),
            parts.len()
        )?;
        writeln!(w, "mtllib {mtl_file}")?;
        let mut base = 1u64; // OBJ indices are 1-based and global
        let mut block = VertexBlock::default();
        for (i, p) in parts.iter().enumerate() {
            block.build(&p.mesh);
            let name = obj_name(&p.name, i);
            writeln!(w, "o {name}")?;
            for &v in &block.order {
                let [x, y, z] = p.mesh.positions[v as usize];
                writeln!(w, "v {} {} {}", x as f32, y as f32, z as f32)?;
            }
            writeln!(w, "g {name}")?;
            writeln!(w, "usemtl {}", names[palette.part_color[i]])?;
            for t in &block.triangles {
                writeln!(
                    w,
                    "f {} {} {}",
                    base + u64::from(t[0]),
                    base + u64::from(t[1]),
                    base + u64::from(t[2])
                )?;
            }
            base += block.order.len() as u64;
        }
        Ok(())
    })
}

/// Writes a binary little-endian PLY with float32 vertex positions and per-face colours
/// (`uchar red green blue`). Parts follow each other (own vertex blocks); one `comment` line
/// per part records its name, colour, slot and face range.
///
/// ```
/// use tessera_io::colored::{write_ply_colored, ColoredPart};
/// use tessera_mesh::Mesh;
/// let tet = Mesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
/// );
/// let part = ColoredPart { name: "tip".into(), mesh: tet, color: [200, 16, 46],
///                          color_name: "red".into(), slot: 1 };
/// let path = std::env::temp_dir().join(format!("tessera-doc-{}.ply", std::process::id()));
/// write_ply_colored(&path, &[part]).unwrap();
/// let bytes = std::fs::read(&path).unwrap();
/// assert!(bytes.starts_with(b"ply\nformat binary_little_endian 1.0\n"));
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_ply_colored(path: &Path, parts: &[ColoredPart]) -> Result<(), IoError> {
    check_parts(parts, "PLY")?;
    let mut blocks = Vec::with_capacity(parts.len());
    let mut nv = 0u64;
    let mut nf = 0u64;
    for p in parts {
        let mut b = VertexBlock::default();
        b.build(&p.mesh);
        nv += b.order.len() as u64;
        nf += b.triangles.len() as u64;
        blocks.push(b);
    }
    if nv > u64::from(u32::MAX) || nf > u64::from(u32::MAX) {
        return Err(IoError::TooLarge {
            file: path.display().to_string(),
            what: format!("{nv} vertices / {nf} faces for PLY's int indices"),
        });
    }
    atomic_write_path(path, |w| {
        let mut h = String::new();
        h.push_str("ply\nformat binary_little_endian 1.0\n");
        let _ = writeln!(h, "comment Tessera {}", env!("CARGO_PKG_VERSION"));
        let mut first = 0u64;
        for (i, p) in parts.iter().enumerate() {
            let n = blocks[i].triangles.len() as u64;
            let _ = writeln!(
                h,
                "comment part {i} name={} color=#{} color_name={} slot={} faces={}..{}",
                one_line(&p.name).replace(' ', "_"),
                hex(p.color),
                one_line(&p.color_name).replace(' ', "_"),
                p.slot,
                first,
                first + n
            );
            first += n;
        }
        let _ = writeln!(h, "element vertex {nv}");
        h.push_str("property float x\nproperty float y\nproperty float z\n");
        let _ = writeln!(h, "element face {nf}");
        h.push_str("property list uchar int vertex_indices\n");
        h.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
        h.push_str("end_header\n");
        w.write_all(h.as_bytes())?;
        let mut buf = Vec::with_capacity(1 << 16);
        for (p, b) in parts.iter().zip(&blocks) {
            for &v in &b.order {
                for c in p.mesh.positions[v as usize] {
                    buf.extend_from_slice(&(c as f32).to_le_bytes());
                }
                flush_if_full(w, &mut buf)?;
            }
        }
        let mut base = 0u32;
        for (p, b) in parts.iter().zip(&blocks) {
            for t in &b.triangles {
                buf.push(3);
                for &v in t {
                    // nv <= u32::MAX was checked, so base + v fits; PLY `int` is read as signed
                    // by most tools, which only matters beyond 2^31 vertices.
                    buf.extend_from_slice(&(base + v).to_le_bytes());
                }
                buf.extend_from_slice(&p.color);
                flush_if_full(w, &mut buf)?;
            }
            base += b.order.len() as u32;
        }
        w.write_all(&buf)
    })
}

fn flush_if_full(w: &mut dyn Write, buf: &mut Vec<u8>) -> std::io::Result<()> {
    if buf.len() >= 1 << 16 {
        w.write_all(buf)?;
        buf.clear();
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Shared helpers for the coloured writers (OBJ, PLY, 3MF, GLB).

/// Checks the writers' preconditions: at least one part; every part has triangles, in-range
/// indices and finite coordinates. `format` names the output in messages.
pub(crate) fn check_parts(parts: &[ColoredPart], format: &str) -> Result<(), IoError> {
    if parts.is_empty() {
        return Err(IoError::NoTriangles {
            file: String::new(),
            format: format!("{format} output (no parts were given)"),
        });
    }
    for (i, p) in parts.iter().enumerate() {
        let label = || format!("part {i} \"{}\"", p.name);
        if p.mesh.triangles.is_empty() {
            return Err(IoError::NoTriangles {
                file: String::new(),
                format: format!("{format} output's {}", label()),
            });
        }
        let n = p.mesh.positions.len();
        for t in &p.mesh.triangles {
            if let Some(&v) = t.iter().find(|&&v| v as usize >= n) {
                return Err(IoError::IndexOutOfRange {
                    file: String::new(),
                    index: i64::from(v),
                    vertices: n,
                    location: Location::Unknown,
                });
            }
            for &v in t {
                let q = p.mesh.positions[v as usize];
                if !q.iter().all(|c| c.is_finite() && (*c as f32).is_finite()) {
                    return Err(IoError::NonFinite {
                        file: String::new(),
                        what: format!("vertex {v} of {} ({q:?})", label()),
                        location: Location::Unknown,
                    });
                }
            }
        }
    }
    Ok(())
}

/// A part's vertices compacted to those its triangles use, in first-use order.
#[derive(Default)]
pub(crate) struct VertexBlock {
    /// Original vertex index of each output vertex.
    pub order: Vec<u32>,
    /// Triangles in output vertex numbering.
    pub triangles: Vec<[u32; 3]>,
    map: Vec<u32>,
}

impl VertexBlock {
    /// Rebuilds the block for `mesh` (indices must be in range: see [`check_parts`]).
    pub fn build(&mut self, mesh: &Mesh) {
        self.order.clear();
        self.triangles.clear();
        self.map.clear();
        self.map.resize(mesh.positions.len(), u32::MAX);
        for t in &mesh.triangles {
            let mut o = [0u32; 3];
            for k in 0..3 {
                let slot = &mut self.map[t[k] as usize];
                if *slot == u32::MAX {
                    *slot = self.order.len() as u32;
                    self.order.push(t[k]);
                }
                o[k] = *slot;
            }
            self.triangles.push(o);
        }
    }
}

/// Distinct colours (sRGB + name) in first-use order, and each part's colour index.
pub(crate) struct Palette {
    /// The distinct colours.
    pub colors: Vec<PaletteColor>,
    /// Index into `colors` for each part.
    pub part_color: Vec<usize>,
}

/// One distinct colour of a [`Palette`].
pub(crate) struct PaletteColor {
    /// sRGB.
    pub rgb: [u8; 3],
    /// Human name.
    pub name: String,
}

impl Palette {
    /// The palette of `parts`: two parts share an entry when both colour and name are equal.
    pub fn of(parts: &[ColoredPart]) -> Palette {
        let mut colors: Vec<PaletteColor> = Vec::new();
        let mut index: HashMap<([u8; 3], &str), usize> = HashMap::new();
        let mut part_color = Vec::with_capacity(parts.len());
        for p in parts {
            let k = *index
                .entry((p.color, p.color_name.as_str()))
                .or_insert_with(|| {
                    colors.push(PaletteColor {
                        rgb: p.color,
                        name: p.color_name.clone(),
                    });
                    colors.len() - 1
                });
            part_color.push(k);
        }
        Palette { colors, part_color }
    }
}

/// sRGB 0..=255 to linear 0..=1 (IEC 61966-2-1).
pub(crate) fn srgb_to_linear(v: u8) -> f32 {
    let c = f64::from(v) / 255.0;
    let l = if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    };
    l as f32
}

/// `RRGGBB` in upper-case hex.
pub(crate) fn hex(c: [u8; 3]) -> String {
    format!("{:02X}{:02X}{:02X}", c[0], c[1], c[2])
}

/// The text with control characters (newlines, tabs...) replaced by spaces.
pub(crate) fn one_line(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

/// An OBJ/MTL identifier: no whitespace or control characters, never empty.
fn obj_name(s: &str, i: usize) -> String {
    let n: String = s
        .chars()
        .map(|c| {
            if c.is_whitespace() || c.is_control() {
                '_'
            } else {
                c
            }
        })
        .collect();
    if n.is_empty() {
        format!("part_{i}")
    } else {
        n
    }
}

/// Unique MTL material names, one per palette colour.
fn material_names(p: &Palette) -> Vec<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    p.colors
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let base = obj_name(&c.name, k);
            let n = seen.entry(base.clone()).or_insert(0);
            *n += 1;
            if *n == 1 {
                base
            } else {
                format!("{base}_{}", hex(c.rgb))
            }
        })
        .collect()
}

/// Writes `path` atomically through [`crate::atomic::atomic_write`] (temporary file + rename:
/// the target is replaced completely or left as it was). The closure gets a buffered writer.
pub(crate) fn atomic_write_path(
    path: &Path,
    f: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), IoError> {
    let shown = path.display().to_string();
    crate::atomic::atomic_write(path, |w| {
        f(w).map_err(|e| IoError::os(&shown, "cannot write", &e))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tet(shift: f64) -> Mesh {
        Mesh::new(
            vec![
                [shift, 0.0, 0.0],
                [shift + 1.0, 0.0, 0.0],
                [shift, 1.0, 0.0],
                [shift, 0.0, 1.0],
                [99.0, 99.0, 99.0], // unreferenced: must not be written
            ],
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
    }

    fn part(name: &str, shift: f64, color: [u8; 3], cname: &str, slot: u32) -> ColoredPart {
        ColoredPart {
            name: name.into(),
            mesh: tet(shift),
            color,
            color_name: cname.into(),
            slot,
        }
    }

    #[test]
    fn srgb_linear_endpoints_and_midpoint() {
        assert_eq!(srgb_to_linear(0), 0.0);
        assert!((srgb_to_linear(255) - 1.0).abs() < 1e-7);
        // sRGB 0.5 is about 0.214 linear.
        assert!((srgb_to_linear(128) - 0.2158605).abs() < 1e-5);
    }

    #[test]
    fn palette_dedups_by_colour_and_name_in_first_use_order() {
        let parts = [
            part("a", 0.0, [1, 2, 3], "x", 1),
            part("b", 2.0, [4, 5, 6], "y", 2),
            part("c", 4.0, [1, 2, 3], "x", 1),
        ];
        let p = Palette::of(&parts);
        assert_eq!(p.colors.len(), 2);
        assert_eq!(p.part_color, vec![0, 1, 0]);
    }

    #[test]
    fn vertex_block_drops_unused_and_keeps_first_use_order() {
        let mut b = VertexBlock::default();
        b.build(&tet(0.0));
        assert_eq!(b.order, vec![0, 2, 1, 3]);
        assert_eq!(b.triangles[0], [0, 1, 2]);
    }

    #[test]
    fn bad_parts_are_errors() {
        assert!(matches!(
            check_parts(&[], "OBJ"),
            Err(IoError::NoTriangles { .. })
        ));
        let mut p = part("a", 0.0, [0; 3], "k", 1);
        p.mesh.triangles.push([0, 1, 7]);
        assert!(matches!(
            check_parts(&[p], "OBJ"),
            Err(IoError::IndexOutOfRange { index: 7, .. })
        ));
        let mut p = part("a", 0.0, [0; 3], "k", 1);
        p.mesh.positions[0][1] = f64::NAN;
        assert!(matches!(
            check_parts(&[p], "OBJ"),
            Err(IoError::NonFinite { .. })
        ));
        let mut p = part("a", 0.0, [0; 3], "k", 1);
        p.mesh.positions[0][1] = 1e300; // finite in f64, not in f32
        assert!(check_parts(&[p], "OBJ").is_err());
    }

    #[test]
    fn obj_and_mtl_have_one_material_per_colour() {
        let dir = std::env::temp_dir().join(format!("tessera-colored-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let parts = [
            part("piece 0", 0.0, [200, 16, 46], "Red PLA", 1),
            part("piece_1", 2.0, [0, 51, 160], "Blue PLA", 2),
            part("piece_2", 4.0, [200, 16, 46], "Red PLA", 1),
        ];
        let obj = dir.join("m.obj");
        write_obj_mtl(&obj, &parts).unwrap();
        let o = std::fs::read_to_string(&obj).unwrap();
        let m = std::fs::read_to_string(dir.join("m.mtl")).unwrap();
        assert_eq!(m.matches("newmtl ").count(), 2);
        assert!(m.contains("newmtl Red_PLA\n"));
        assert!(m.contains("Kd 0.78431374 0.0627451 0.18039216"));
        assert!(o.contains("mtllib m.mtl\n"));
        assert!(o.contains("o piece_0\n"));
        assert_eq!(o.matches("\nv ").count(), 12);
        assert_eq!(o.matches("\nf ").count(), 12);
        assert_eq!(o.matches("usemtl Red_PLA").count(), 2);
        // Global 1-based indices: the last part starts at vertex 9.
        assert!(o.contains("f 9 10 11\n"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
