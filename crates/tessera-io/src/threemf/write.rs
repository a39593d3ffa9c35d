//! The 3MF writer: package layout, model XML streamed with `write!`, slicer side files.
//!
//! See the module documentation of [`crate::threemf`] for what each flavour contains.
//! Complexity: O(vertices + triangles); the package is built in memory (deflated) and then
//! written to disk in one atomic step.

use std::io::{Cursor, Write};
use std::path::Path;

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

use super::{ns, Flavor};
use crate::colored::{atomic_write_path, check_parts, hex, ColoredPart, Palette, VertexBlock};
use crate::error::IoError;

/// Deflate level of the model part: 2 is ~4x faster than the default 6 for 1M-triangle models
/// at ~12% larger files (measured: 1.0 s vs 4.1 s CPU, 10.8 vs 9.6 MB).
const LEVEL: i64 = 2;

const CONTENT_TYPES: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
 <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
 <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
 <Default Extension="png" ContentType="image/png"/>
</Types>
"#;

const RELS: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
"#;

/// Writes `parts` as one multi-part, multi-colour 3MF model at `path` (atomically).
///
/// `title` becomes the model's `Title` metadata and the name of the assembled object.
/// Parts must be non-empty with finite coordinates and 1-based `slot`s; they should be closed
/// and outward-facing (3MF requires it of `model` objects; this is not checked here).
///
/// ```
/// use tessera_io::colored::ColoredPart;
/// use tessera_io::threemf::{read_3mf, write_3mf, Flavor};
/// use tessera_mesh::Mesh;
/// let tet = |x: f64| Mesh::new(
///     vec![[x, 0.0, 0.0], [x + 1.0, 0.0, 0.0], [x, 1.0, 0.0], [x, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
/// );
/// let parts = vec![
///     ColoredPart { name: "a".into(), mesh: tet(0.0), color: [200, 16, 46],
///                   color_name: "red".into(), slot: 1 },
///     ColoredPart { name: "b".into(), mesh: tet(2.0), color: [0, 51, 160],
///                   color_name: "blue".into(), slot: 2 },
/// ];
/// let path = std::env::temp_dir().join(format!("tessera-doc-{}.3mf", std::process::id()));
/// write_3mf(&path, &parts, Flavor::Standard, "two tets").unwrap();
/// let mesh = read_3mf(&std::fs::read(&path).unwrap()).unwrap();
/// assert_eq!(mesh.triangles.len(), 8);
/// assert_eq!(mesh.face_tags.unwrap()[4], 1); // the second part
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_3mf(
    path: &Path,
    parts: &[ColoredPart],
    flavor: Flavor,
    title: &str,
) -> Result<(), IoError> {
    let file = path.display().to_string();
    let bytes = write_3mf_to_vec(parts, flavor, title).map_err(|e| e.with_file(&file))?;
    atomic_write_path(path, |w| w.write_all(&bytes))
}

/// Builds the 3MF package of [`write_3mf`] in memory.
pub fn write_3mf_to_vec(
    parts: &[ColoredPart],
    flavor: Flavor,
    title: &str,
) -> Result<Vec<u8>, IoError> {
    check_parts(parts, "3MF")?;
    let object = ThreeMfObject {
        name: title_or_default(title).to_string(),
        parts: (0..parts.len()).collect(),
        translation: placement(parts),
        plate: 0,
    };
    write_3mf_objects_to_vec(parts, &[object], flavor, title)
}

/// One build item of [`write_3mf_objects`]: an object made of some of the parts, moved by a
/// translation, on a plate.
#[derive(Clone, Debug, PartialEq)]
pub struct ThreeMfObject {
    /// The object's name in the slicer.
    pub name: String,
    /// Indices into the parts (each part in exactly one object, none empty).
    pub parts: Vec<usize>,
    /// The build item's translation (the parts' coordinates are kept as given inside it).
    pub translation: [f64; 3],
    /// 0-based plate (Bambu Studio's plate list in `model_settings.config`).
    pub plate: usize,
}

/// Where plate `k` (0-based) starts in a file with several plates of `bed` (x, y in mm):
/// plates in a row along x, one fifth of a bed apart — the gap Bambu Studio and OrcaSlicer
/// leave between their plates (`LOGICAL_PART_PLATE_GAP`), so pieces placed in plate
/// coordinates land on their own plate; on PrusaSlicer's one bed they lie side by side, apart.
pub fn plate_origin(k: usize, bed: [f64; 2]) -> [f64; 3] {
    [k as f64 * bed[0] * 1.2, 0.0, 0.0]
}

/// Writes pieces laid out on plates: every part its own object and build item, plate
/// `plate_of[i]`'s parts moved by [`plate_origin`] (parts given in plate coordinates: each
/// inside `[0, bed]` in x and y, on z = 0), plus the plate list for Bambu Studio in the
/// standard flavour. Nothing of two plates overlaps.
pub fn write_3mf_plates(
    path: &Path,
    parts: &[ColoredPart],
    plate_of: &[usize],
    bed: [f64; 2],
    flavor: Flavor,
    title: &str,
) -> Result<(), IoError> {
    let file = path.display().to_string();
    if plate_of.len() != parts.len() {
        return Err(IoError::Unsupported {
            file,
            what: format!("{} plate numbers for {} parts", plate_of.len(), parts.len()),
        });
    }
    if !(bed[0].is_finite() && bed[0] > 0.0 && bed[1].is_finite() && bed[1] > 0.0) {
        return Err(IoError::Unsupported {
            file,
            what: format!("bed size {} x {} mm", bed[0], bed[1]),
        });
    }
    let mut order: Vec<usize> = (0..parts.len()).collect();
    order.sort_by_key(|&i| (plate_of[i], i));
    let objects: Vec<ThreeMfObject> = order
        .into_iter()
        .map(|i| ThreeMfObject {
            name: part_name(&parts[i], i),
            parts: vec![i],
            translation: plate_origin(plate_of[i], bed),
            plate: plate_of[i],
        })
        .collect();
    write_3mf_objects(path, parts, &objects, flavor, title)
}

/// Writes `parts` grouped into `objects` (one build item each) at `path`, atomically.
pub fn write_3mf_objects(
    path: &Path,
    parts: &[ColoredPart],
    objects: &[ThreeMfObject],
    flavor: Flavor,
    title: &str,
) -> Result<(), IoError> {
    let file = path.display().to_string();
    let bytes =
        write_3mf_objects_to_vec(parts, objects, flavor, title).map_err(|e| e.with_file(&file))?;
    atomic_write_path(path, |w| w.write_all(&bytes))
}

fn title_or_default(title: &str) -> &str {
    if title.trim().is_empty() {
        "model"
    } else {
        title
    }
}

/// Builds the package of [`write_3mf_objects`] in memory.
pub fn write_3mf_objects_to_vec(
    parts: &[ColoredPart],
    objects: &[ThreeMfObject],
    flavor: Flavor,
    title: &str,
) -> Result<Vec<u8>, IoError> {
    check_parts(parts, "3MF")?;
    if let Some((i, p)) = parts.iter().enumerate().find(|(_, p)| p.slot == 0) {
        return Err(IoError::Unsupported {
            file: String::new(),
            what: format!(
                "filament slot 0 for part {i} \"{}\" (slots are 1-based)",
                p.name
            ),
        });
    }
    let mut used = vec![false; parts.len()];
    for (j, o) in objects.iter().enumerate() {
        if o.parts.is_empty() || o.translation.iter().any(|t| !t.is_finite()) {
            return Err(IoError::Unsupported {
                file: String::new(),
                what: format!("3MF object {j} \"{}\" without parts or placement", o.name),
            });
        }
        for &i in &o.parts {
            if i >= parts.len() || std::mem::replace(&mut used[i], true) {
                return Err(IoError::Unsupported {
                    file: String::new(),
                    what: format!("part index {i} of 3MF object {j} (missing or used twice)"),
                });
            }
        }
    }
    if objects.is_empty() {
        return Err(IoError::Unsupported {
            file: String::new(),
            what: "a 3MF without objects".into(),
        });
    }
    let title = title_or_default(title);
    let palette = Palette::of(parts);

    let max_tris: u64 = objects
        .iter()
        .map(|o| {
            o.parts
                .iter()
                .map(|&i| parts[i].mesh.triangles.len() as u64)
                .sum::<u64>()
        })
        .max()
        .unwrap_or(0);
    if flavor == Flavor::Universal && max_tris > u64::from(u32::MAX) {
        return Err(IoError::TooLarge {
            file: String::new(),
            what: format!("{max_tris} triangles in one 3MF mesh object"),
        });
    }
    // Rough uncompressed size of the model part; ZIP64 only when it is needed.
    let estimate: u64 = parts
        .iter()
        .map(|p| p.mesh.triangles.len() as u64 * 110)
        .sum();
    let opts = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .compression_level(Some(LEVEL))
        .large_file(estimate > 3_500_000_000);
    let small = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);

    let zerr = |e: zip::result::ZipError| IoError::Os {
        file: String::new(),
        kind: std::io::ErrorKind::Other,
        message: format!("cannot build the 3MF package: {e}"),
    };
    let ioerr = |e: std::io::Error| IoError::os("", "cannot build the 3MF package", &e);

    let mut zip = ZipWriter::new(Cursor::new(Vec::with_capacity(
        (estimate / 4).min(1 << 30) as usize
    )));
    zip.start_file("[Content_Types].xml", small).map_err(zerr)?;
    zip.write_all(CONTENT_TYPES.as_bytes()).map_err(ioerr)?;
    zip.start_file("_rels/.rels", small).map_err(zerr)?;
    zip.write_all(RELS.as_bytes()).map_err(ioerr)?;

    zip.start_file("3D/3dmodel.model", opts).map_err(zerr)?;
    {
        let mut w = std::io::BufWriter::with_capacity(1 << 16, &mut zip);
        match flavor {
            Flavor::Standard => model_standard(&mut w, parts, objects, &palette, title),
            Flavor::Universal => model_prusa(&mut w, parts, objects, &palette, title),
        }
        .map_err(ioerr)?;
        w.flush().map_err(ioerr)?;
    }
    match flavor {
        Flavor::Standard => {
            zip.start_file("Metadata/model_settings.config", small)
                .map_err(zerr)?;
            zip.write_all(model_settings(parts, objects).as_bytes())
                .map_err(ioerr)?;
        }
        Flavor::Universal => {
            zip.start_file("Metadata/Slic3r_PE_model.config", small)
                .map_err(zerr)?;
            zip.write_all(slic3r_pe_model(parts, objects).as_bytes())
                .map_err(ioerr)?;
        }
    }
    let cursor = zip.finish().map_err(zerr)?;
    Ok(cursor.into_inner())
}

/// Object id of part `i` in the standard flavour (id 1 is the basematerials group).
fn part_id(i: usize) -> usize {
    i + 2
}

/// The build item's translation: moves the model into the positive octant (x, y only when
/// negative) and onto z = 0.
fn placement(parts: &[ColoredPart]) -> [f64; 3] {
    let mut min = [f64::INFINITY; 3];
    for p in parts {
        for t in &p.mesh.triangles {
            for &v in t {
                let q = p.mesh.positions[v as usize];
                for k in 0..3 {
                    // Consumers see f32 coordinates; place what they see.
                    min[k] = min[k].min(f64::from(q[k] as f32));
                }
            }
        }
    }
    [
        if min[0] < 0.0 { 0.0 - min[0] } else { 0.0 },
        if min[1] < 0.0 { 0.0 - min[1] } else { 0.0 },
        0.0 - min[2],
    ]
}

fn header(w: &mut dyn Write, extra_ns: &str) -> std::io::Result<()> {
    writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(
        w,
        r#"<model unit="millimeter" xml:lang="en-US" xmlns="{}" {extra_ns}>"#,
        ns::CORE
    )
}

fn application() -> String {
    format!("Tessera-{}", env!("CARGO_PKG_VERSION"))
}

fn basematerials(w: &mut dyn Write, palette: &Palette) -> std::io::Result<()> {
    writeln!(w, r#"  <basematerials id="1">"#)?;
    for c in &palette.colors {
        writeln!(
            w,
            r##"   <base name="{}" displaycolor="#{}FF"/>"##,
            esc(&c.name),
            hex(c.rgb)
        )?;
    }
    writeln!(w, "  </basematerials>")
}

fn vertices(w: &mut dyn Write, p: &ColoredPart, b: &VertexBlock) -> std::io::Result<()> {
    for &v in &b.order {
        let [x, y, z] = p.mesh.positions[v as usize];
        writeln!(
            w,
            r#"     <vertex x="{}" y="{}" z="{}"/>"#,
            x as f32, y as f32, z as f32
        )?;
    }
    Ok(())
}

fn items(w: &mut dyn Write, ids: &[usize], objects: &[ThreeMfObject]) -> std::io::Result<()> {
    writeln!(w, " <build>")?;
    for (&id, o) in ids.iter().zip(objects) {
        let t = o.translation;
        writeln!(
            w,
            r#"  <item objectid="{id}" transform="1 0 0 0 1 0 0 0 1 {} {} {}"/>"#,
            t[0] as f32, t[1] as f32, t[2] as f32
        )?;
    }
    writeln!(w, " </build>")?;
    writeln!(w, "</model>")
}

/// Id of the components object of object `j` in the standard flavour.
fn assembly_id(parts: usize, j: usize) -> usize {
    part_id(parts) + j
}

fn model_standard(
    w: &mut dyn Write,
    parts: &[ColoredPart],
    objects: &[ThreeMfObject],
    palette: &Palette,
    title: &str,
) -> std::io::Result<()> {
    header(w, &format!(r#"xmlns:cura="{}""#, ns::CURA))?;
    // Title before Application: Bambu/Orca scan every text node after `Application` for the
    // string "PrusaSlicer" to route a file to their PrusaSlicer importer; after it come only
    // numbers here.
    writeln!(w, r#" <metadata name="Title">{}</metadata>"#, esc(title))?;
    writeln!(
        w,
        r#" <metadata name="Application">{}</metadata>"#,
        application()
    )?;
    writeln!(w, " <resources>")?;
    basematerials(w, palette)?;
    let mut b = VertexBlock::default();
    for (i, p) in parts.iter().enumerate() {
        b.build(&p.mesh);
        writeln!(
            w,
            r#"  <object id="{}" type="model" name="{}" pid="1" pindex="{}">"#,
            part_id(i),
            esc(&part_name(p, i)),
            palette.part_color[i]
        )?;
        writeln!(
            w,
            r#"   <metadatagroup><metadata name="cura:extruder_nr">{}</metadata></metadatagroup>"#,
            p.slot - 1
        )?;
        writeln!(w, "   <mesh>\n    <vertices>")?;
        vertices(w, p, &b)?;
        writeln!(w, "    </vertices>\n    <triangles>")?;
        for tri in &b.triangles {
            writeln!(
                w,
                r#"     <triangle v1="{}" v2="{}" v3="{}"/>"#,
                tri[0], tri[1], tri[2]
            )?;
        }
        writeln!(w, "    </triangles>\n   </mesh>\n  </object>")?;
    }
    let mut ids = Vec::with_capacity(objects.len());
    for (j, o) in objects.iter().enumerate() {
        let asm = assembly_id(parts.len(), j);
        ids.push(asm);
        writeln!(
            w,
            r#"  <object id="{asm}" type="model" name="{}">"#,
            esc(&o.name)
        )?;
        writeln!(w, "   <components>")?;
        for &i in &o.parts {
            writeln!(w, r#"    <component objectid="{}"/>"#, part_id(i))?;
        }
        writeln!(w, "   </components>\n  </object>")?;
    }
    writeln!(w, " </resources>")?;
    items(w, &ids, objects)
}

/// The `Application` text of the universal flavour: names the layout, and the word
/// "PrusaSlicer" in it sends the file to Bambu Studio's and OrcaSlicer's PrusaSlicer importer
/// (`PrusaFileParser::check_3mf_from_prusa`).
fn application_universal() -> String {
    format!("{} (PrusaSlicer 3MF layout)", application())
}

fn model_prusa(
    w: &mut dyn Write,
    parts: &[ColoredPart],
    objects: &[ThreeMfObject],
    palette: &Palette,
    title: &str,
) -> std::io::Result<()> {
    header(w, &format!(r#"xmlns:slic3rpe="{}""#, ns::SLIC3RPE))?;
    writeln!(
        w,
        r#" <metadata name="Application">{}</metadata>"#,
        application_universal()
    )?;
    writeln!(w, r#" <metadata name="slic3rpe:Version3mf">1</metadata>"#)?;
    writeln!(w, r#" <metadata name="Title">{}</metadata>"#, esc(title))?;
    writeln!(w, " <resources>")?;
    basematerials(w, palette)?;
    let mut b = VertexBlock::default();
    let mut ids = Vec::with_capacity(objects.len());
    for (j, o) in objects.iter().enumerate() {
        let id = j + 2;
        ids.push(id);
        let default_color = palette.part_color[o.parts[0]];
        writeln!(
            w,
            r#"  <object id="{id}" type="model" name="{}" pid="1" pindex="{default_color}">"#,
            esc(&o.name)
        )?;
        writeln!(w, "   <mesh>\n    <vertices>")?;
        for &i in &o.parts {
            let p = &parts[i];
            b.build(&p.mesh);
            vertices(w, p, &b)?;
        }
        writeln!(w, "    </vertices>\n    <triangles>")?;
        let mut base = 0u64;
        for &i in &o.parts {
            let p = &parts[i];
            b.build(&p.mesh);
            let c = palette.part_color[i];
            let prop = if c == default_color {
                String::new()
            } else {
                format!(r#" pid="1" p1="{c}""#)
            };
            for tri in &b.triangles {
                writeln!(
                    w,
                    r#"     <triangle v1="{}" v2="{}" v3="{}"{prop}/>"#,
                    base + u64::from(tri[0]),
                    base + u64::from(tri[1]),
                    base + u64::from(tri[2])
                )?;
            }
            base += b.order.len() as u64;
        }
        writeln!(w, "    </triangles>\n   </mesh>\n  </object>")?;
    }
    writeln!(w, " </resources>")?;
    items(w, &ids, objects)
}

/// `Metadata/model_settings.config` (Bambu Studio / OrcaSlicer): one object per build item
/// (the components object), parts = its mesh objects, `extruder` 1-based; with more than one
/// plate, the plate list (`plater_id` 1-based, one `model_instance` per object).
fn model_settings(parts: &[ColoredPart], objects: &[ThreeMfObject]) -> String {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<config>\n");
    for (j, o) in objects.iter().enumerate() {
        s += &format!("  <object id=\"{}\">\n", assembly_id(parts.len(), j));
        s += &format!("    <metadata key=\"name\" value=\"{}\"/>\n", esc(&o.name));
        s += &format!(
            "    <metadata key=\"extruder\" value=\"{}\"/>\n",
            parts[o.parts[0]].slot
        );
        for &i in &o.parts {
            let p = &parts[i];
            s += &format!("    <part id=\"{}\" subtype=\"normal_part\">\n", part_id(i));
            s += &format!(
                "      <metadata key=\"name\" value=\"{}\"/>\n",
                esc(&part_name(p, i))
            );
            s += &format!("      <metadata key=\"extruder\" value=\"{}\"/>\n", p.slot);
            s += "    </part>\n";
        }
        s += "  </object>\n";
    }
    let plates = objects.iter().map(|o| o.plate).max().unwrap_or(0) + 1;
    if plates > 1 {
        for k in 0..plates {
            s += "  <plate>\n";
            s += &format!("    <metadata key=\"plater_id\" value=\"{}\"/>\n", k + 1);
            s += &format!(
                "    <metadata key=\"plater_name\" value=\"plate {}\"/>\n",
                k + 1
            );
            s += "    <metadata key=\"locked\" value=\"false\"/>\n";
            for (j, _) in objects.iter().enumerate().filter(|(_, o)| o.plate == k) {
                let id = assembly_id(parts.len(), j);
                s += "    <model_instance>\n";
                s += &format!("      <metadata key=\"object_id\" value=\"{id}\"/>\n");
                s += "      <metadata key=\"instance_id\" value=\"0\"/>\n";
                s += &format!("      <metadata key=\"identify_id\" value=\"{id}\"/>\n");
                s += "    </model_instance>\n";
            }
            s += "  </plate>\n";
        }
    }
    s += "</config>\n";
    s
}

/// `Metadata/Slic3r_PE_model.config` (PrusaSlicer's layout): per mesh object one `<volume>`
/// per part with its inclusive triangle range and `extruder`.
fn slic3r_pe_model(parts: &[ColoredPart], objects: &[ThreeMfObject]) -> String {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<config>\n");
    for (j, o) in objects.iter().enumerate() {
        s += &format!(" <object id=\"{}\" instances_count=\"1\">\n", j + 2);
        s += &format!(
            "  <metadata type=\"object\" key=\"name\" value=\"{}\"/>\n",
            esc(&o.name)
        );
        s += &format!(
            "  <metadata type=\"object\" key=\"extruder\" value=\"{}\"/>\n",
            parts[o.parts[0]].slot
        );
        let mut first = 0u64;
        for &i in &o.parts {
            let p = &parts[i];
            let last = first + p.mesh.triangles.len() as u64 - 1;
            s += &format!("  <volume firstid=\"{first}\" lastid=\"{last}\">\n");
            s += &format!(
                "   <metadata type=\"volume\" key=\"name\" value=\"{}\"/>\n",
                esc(&part_name(p, i))
            );
            s += "   <metadata type=\"volume\" key=\"volume_type\" value=\"ModelPart\"/>\n";
            s += &format!(
                "   <metadata type=\"volume\" key=\"extruder\" value=\"{}\"/>\n",
                p.slot
            );
            s += "  </volume>\n";
            first = last + 1;
        }
        s += " </object>\n";
    }
    s += "</config>\n";
    s
}

fn part_name(p: &ColoredPart, i: usize) -> String {
    if p.name.trim().is_empty() {
        format!("part_{i}")
    } else {
        p.name.clone()
    }
}

/// XML-escapes text for attribute values and character data. Characters XML 1.0 cannot carry
/// (most control characters) become spaces; tab/newline/CR are written as character references
/// so attribute normalisation keeps them.
pub(crate) fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            '\t' => o.push_str("&#9;"),
            '\n' => o.push_str("&#10;"),
            '\r' => o.push_str("&#13;"),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => o.push(' '),
            c => o.push(c),
        }
    }
    o
}
