//! STL reading (binary and ASCII, with sniffing between them) and writing.
//!
//! **Reading.** Binary STL is an 80-byte header, a little-endian `u32` triangle count and 50
//! bytes per triangle (normal, three corners as `f32`, a 2-byte attribute). Headers that begin
//! with `solid` are common in binary files, so the header is never trusted: the file is read as
//! ASCII only when its first kilobyte is text *and* the ASCII parse succeeds; otherwise the
//! binary layout decides, with up to 49 trailing bytes tolerated (noted). Facet normals are
//! ignored — orientation comes from the corner order. ASCII STL is parsed token by token (any
//! whitespace, CRLF, exponent notation, several `solid` blocks); its numbers are rounded to
//! `f32` like binary STL so both encodings of one model give the same mesh.
//!
//! **Output invariant.** The mesh is *not* welded (three fresh vertices per triangle, in file
//! order) unless [`ReadOptions::weld_exact`](crate::ReadOptions) is set, in which case vertices
//! with bit-identical `f32` coordinates (`-0.0` = `+0.0`) are merged while parsing, numbered in
//! first-appearance order — the same result as reading then `tessera_mesh::weld::weld(m, None)`.
//! Every coordinate is finite (else [`IoError::NonFinite`]) and there is at least one triangle
//! (else [`IoError::NoTriangles`]).
//!
//! **Complexity.** O(n) time; binary parsing makes one pass over the bytes with
//! `chunks_exact(50)` and no per-triangle allocation; welding uses one hash-table lookup per
//! corner (expected O(1)).
//!
//! **Writing.** Binary (normals computed from the corners in f64, attribute 0) or ASCII
//! (shortest round-trip `f32` text), both exact round trips after `f32` conversion.

use std::io::Write;

use tessera_mesh::Mesh;

use crate::error::{IoError, Location};
use crate::text::{parse_f32, show, Tokens};
use crate::{Format, Loaded};

/// Size of the binary header plus count.
const HEADER: usize = 84;
/// Size of one binary record.
const RECORD: usize = 50;

/// True when the bytes look like an ASCII STL: they start (after whitespace) with `solid` and
/// the first kilobyte holds no control bytes.
pub fn looks_ascii(bytes: &[u8]) -> bool {
    let start = bytes
        .iter()
        .position(|&b| !crate::text::is_ws(b))
        .unwrap_or(bytes.len());
    let rest = &bytes[start..];
    if rest.len() < 5 || !rest[..5].eq_ignore_ascii_case(b"solid") {
        return false;
    }
    rest[..rest.len().min(1024)]
        .iter()
        .all(|&b| crate::text::is_ws(b) || (0x20..0x7f).contains(&b) || b >= 0x80)
}

/// True when `bytes` has exactly the size a binary STL with its declared count would have.
pub fn binary_size_matches(bytes: &[u8]) -> bool {
    if bytes.len() < HEADER {
        return false;
    }
    let n = declared_count(bytes) as u64;
    HEADER as u64 + RECORD as u64 * n == bytes.len() as u64
}

fn declared_count(bytes: &[u8]) -> u32 {
    u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]])
}

/// Reads an STL (binary or ASCII, decided by content as described in the module docs).
pub fn read_stl(bytes: &[u8], weld_exact: bool) -> Result<Loaded, IoError> {
    if looks_ascii(bytes) {
        match read_ascii(bytes, weld_exact) {
            Ok(l) => return Ok(l),
            Err(e) => {
                // A binary file with a `solid` header whose first kilobyte happens to be text.
                if bytes.len() >= HEADER {
                    let n = declared_count(bytes) as u64;
                    let need = HEADER as u64 + RECORD as u64 * n;
                    let len = bytes.len() as u64;
                    if n > 0 && len >= need && len - need < RECORD as u64 {
                        return read_binary(bytes, weld_exact);
                    }
                }
                return Err(e);
            }
        }
    }
    read_binary(bytes, weld_exact)
}

/// Reads a binary STL (trusting its layout, whatever the header says), welding exactly while
/// parsing when `weld_exact` (see [`read_stl_welded`]).
pub fn read_binary(bytes: &[u8], weld_exact: bool) -> Result<Loaded, IoError> {
    if bytes.is_empty() {
        return Err(IoError::Empty {
            file: String::new(),
        });
    }
    if bytes.len() < HEADER {
        return Err(IoError::Truncated {
            file: String::new(),
            what: "a binary STL header".into(),
            expected: HEADER as u64,
            got: bytes.len() as u64,
        });
    }
    let n = declared_count(bytes) as u64;
    let need = HEADER as u64 + RECORD as u64 * n;
    let len = bytes.len() as u64;
    if len < need {
        return Err(IoError::Truncated {
            file: String::new(),
            what: format!(
                "binary STL declaring {} triangles",
                crate::error::thousands(n)
            ),
            expected: need,
            got: len,
        });
    }
    if len - need >= RECORD as u64 {
        return Err(IoError::SizeMismatch {
            file: String::new(),
            triangles: n,
            expected: need,
            got: len,
        });
    }
    if n == 0 {
        return Err(IoError::NoTriangles {
            file: String::new(),
            format: Format::StlBinary.name().into(),
        });
    }
    if 3 * n >= u32::MAX as u64 {
        return Err(IoError::TooLarge {
            file: String::new(),
            what: format!("{n} triangles exceed the u32 vertex index range"),
        });
    }
    let n = n as usize;
    let body = &bytes[HEADER..HEADER + RECORD * n];
    let mut notes = Vec::new();
    if bytes[..5].eq_ignore_ascii_case(b"solid") {
        notes.push("binary STL whose header starts with 'solid'".to_string());
    }
    if len > need {
        notes.push(format!(
            "{} trailing byte(s) after the last triangle ignored",
            len - need
        ));
    }
    let mesh = if weld_exact {
        parse_binary_welded(body)?
    } else {
        parse_binary(body)?
    };
    let (zero_normals, attrs) = binary_quirks(body);
    if zero_normals == n {
        notes.push("all facet normals are zero (normals are ignored)".into());
    } else if zero_normals > 0 {
        notes.push(format!(
            "{zero_normals} facet normal(s) are zero (normals are ignored)"
        ));
    }
    if attrs > 0 {
        notes.push(format!(
            "{attrs} triangle(s) with non-zero attribute bytes (ignored)"
        ));
    }
    Ok(Loaded {
        input_triangles: mesh.triangles.len(),
        vertices_read: 3 * n,
        mesh,
        format: Format::StlBinary.name().into(),
        kind: Format::StlBinary,
        notes,
    })
}

/// Reads a binary STL welding bit-identical vertices while parsing (see the module docs).
/// ASCII input is read and welded too.
///
/// ```
/// let mut bytes = vec![0u8; 80];
/// bytes.extend_from_slice(&2u32.to_le_bytes());
/// for tri in [[[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]], [[1., 0., 0.], [1., 1., 0.], [0., 1., 0.]]] {
///     bytes.extend_from_slice(&[0u8; 12]);
///     for p in tri { for c in p { bytes.extend_from_slice(&c.to_le_bytes()); } }
///     bytes.extend_from_slice(&[0u8; 2]);
/// }
/// let loaded = tessera_io::read_stl_welded(&bytes).unwrap();
/// assert_eq!(loaded.mesh.positions.len(), 4);
/// assert_eq!(loaded.mesh.triangles, vec![[0, 1, 2], [1, 3, 2]]);
/// ```
pub fn read_stl_welded(bytes: &[u8]) -> Result<Loaded, IoError> {
    read_stl(bytes, true)
}

#[inline]
fn f32_at(rec: &[u8], o: usize) -> f32 {
    f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]])
}

/// Counts zero normals and non-zero attribute words.
fn binary_quirks(body: &[u8]) -> (usize, usize) {
    let mut zero = 0;
    let mut attrs = 0;
    for rec in body.chunks_exact(RECORD) {
        if rec[..12].iter().all(|&b| b & 0x7f == 0) {
            zero += 1;
        }
        if rec[48] != 0 || rec[49] != 0 {
            attrs += 1;
        }
    }
    (zero, attrs)
}

/// The first non-finite corner coordinate, as an error.
fn non_finite_error(body: &[u8]) -> IoError {
    for (t, rec) in body.chunks_exact(RECORD).enumerate() {
        for k in 0..3 {
            for c in 0..3 {
                let o = 12 + 12 * k + 4 * c;
                if !f32_at(rec, o).is_finite() {
                    return IoError::NonFinite {
                        file: String::new(),
                        what: format!("triangle {t}, corner {}", k + 1),
                        location: Location::Byte((HEADER + RECORD * t + o) as u64),
                    };
                }
            }
        }
    }
    IoError::parse("binary STL", Location::Unknown, "non-finite coordinate")
}

fn parse_binary(body: &[u8]) -> Result<Mesh, IoError> {
    let n = body.len() / RECORD;
    let mut positions: Vec<[f64; 3]> = Vec::with_capacity(3 * n);
    let mut finite = true;
    for rec in body.chunks_exact(RECORD) {
        for k in 0..3 {
            let o = 12 + 12 * k;
            let x = f32_at(rec, o);
            let y = f32_at(rec, o + 4);
            let z = f32_at(rec, o + 8);
            finite &= x.is_finite() & y.is_finite() & z.is_finite();
            positions.push([x as f64, y as f64, z as f64]);
        }
    }
    if !finite {
        return Err(non_finite_error(body));
    }
    let triangles = (0..n as u32)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    Ok(Mesh::new(positions, triangles))
}

/// Key of an `f32` coordinate for exact welding: its bits, with `-0.0` mapped to `+0.0`.
#[inline]
pub(crate) fn weld_bits(x: f32) -> u32 {
    let b = x.to_bits();
    if b == 0x8000_0000 {
        0
    } else {
        b
    }
}

/// Welded vertex table for exact `f32` welding: an open-addressing hash table (linear
/// probing, at most half full) whose 16-byte slots hold the three coordinate keys and the
/// vertex index, so a lookup touches one cache line. Vertices are numbered in order of first
/// appearance.
pub(crate) struct Welder {
    /// `[kx, ky, kz, index + 1]`; `0` in the last word marks a free slot (so the table is
    /// allocated zeroed, without an initialisation pass).
    slots: Vec<[u32; 4]>,
    /// `64 - log2(slots.len())`.
    shift: u32,
    pub(crate) positions: Vec<[f64; 3]>,
}

const EMPTY: u32 = 0;

/// 64-bit hash of a coordinate key; its top bits pick the slot.
#[inline]
fn hash_key(k: [u32; 3]) -> u64 {
    let a = (k[0] as u64) | ((k[1] as u64) << 32);
    let h =
        a.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (k[2] as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    (h ^ (h >> 29)).wrapping_mul(0xBF58_476D_1CE4_E5B9)
}

/// The weld key of a point.
#[inline]
fn key_of(x: f32, y: f32, z: f32) -> [u32; 3] {
    [weld_bits(x), weld_bits(y), weld_bits(z)]
}

impl Welder {
    /// A table sized for about `vertices` distinct vertices (it grows as needed).
    pub(crate) fn with_capacity(vertices: usize) -> Self {
        let cap = (2 * vertices).max(16).next_power_of_two();
        let slots = vec![[0u32; 4]; cap];
        tessera_mesh::memory::advise_huge_pages(&slots);
        let positions = Vec::with_capacity(vertices);
        tessera_mesh::memory::advise_huge_capacity(&positions);
        Welder {
            slots,
            shift: 64 - cap.trailing_zeros(),
            positions,
        }
    }

    fn grow(&mut self) {
        let cap = 2 * self.slots.len();
        let old = std::mem::replace(&mut self.slots, vec![[0u32; 4]; cap]);
        self.shift = 64 - cap.trailing_zeros();
        let mask = cap - 1;
        for s in old.into_iter().filter(|s| s[3] != EMPTY) {
            let mut i = (hash_key([s[0], s[1], s[2]]) >> self.shift) as usize;
            while self.slots[i][3] != EMPTY {
                i = (i + 1) & mask;
            }
            self.slots[i] = s;
        }
    }

    /// Loads the slot a hash starts at (a cheap prefetch: independent loads overlap).
    #[inline]
    fn touch(&self, h: u64) -> u32 {
        self.slots[(h >> self.shift) as usize][3]
    }

    /// The slot of key `k` (hash `h`): the one holding it, or else the free slot where it
    /// would go (linear probing).
    #[inline(always)]
    fn slot_of(&self, k: [u32; 3], h: u64) -> usize {
        let mask = self.slots.len() - 1;
        let mut i = (h >> self.shift) as usize;
        loop {
            let s = self.slots[i];
            if s[3] == EMPTY || (s[0] == k[0] && s[1] == k[1] && s[2] == k[2]) {
                return i;
            }
            i = (i + 1) & mask;
        }
    }

    /// Index of the vertex with key `k`, if it is in the table.
    fn find(&self, k: [u32; 3]) -> Option<u32> {
        let s = self.slots[self.slot_of(k, hash_key(k))];
        (s[3] != EMPTY).then(|| s[3] - 1)
    }

    /// Index of the vertex `(x, y, z)`, adding it when new.
    #[inline]
    pub(crate) fn index(&mut self, x: f32, y: f32, z: f32) -> u32 {
        let k = key_of(x, y, z);
        self.index_hashed(k, hash_key(k), [x, y, z])
    }

    #[inline]
    fn index_hashed(&mut self, k: [u32; 3], h: u64, p: [f32; 3]) -> u32 {
        let i = self.slot_of(k, h);
        if self.slots[i][3] != EMPTY {
            return self.slots[i][3] - 1;
        }
        let idx = self.positions.len() as u32;
        self.slots[i] = [k[0], k[1], k[2], idx + 1];
        self.positions.push([p[0] as f64, p[1] as f64, p[2] as f64]);
        if 2 * self.positions.len() > self.slots.len() {
            self.grow();
        }
        idx
    }
}

/// Records per batch in the welded parse: their slots are loaded first so the cache misses
/// overlap instead of being paid one after another.
const BATCH: usize = 32;

/// Files with at least this many triangles are welded in two halves at once.
const PARALLEL_WELD_MIN: usize = 1 << 17;

fn parse_binary_welded(body: &[u8]) -> Result<Mesh, IoError> {
    parse_binary_welded_with(body, PARALLEL_WELD_MIN)
}

/// The welded parse; with at least `parallel_min` triangles, the two halves of the file are
/// welded on two threads and then merged (see [`merge_halves`]), with the same result.
fn parse_binary_welded_with(body: &[u8], parallel_min: usize) -> Result<Mesh, IoError> {
    let n = body.len() / RECORD;
    let welded = if n >= parallel_min.max(2) {
        let (a, b) = body.split_at(n / 2 * RECORD);
        // the first half's triangles go straight into the final array
        let tris = Vec::with_capacity(n);
        let (first, second) = std::thread::scope(|s| {
            let second = s.spawn(|| weld_records(b, Vec::with_capacity(b.len() / RECORD)));
            let first = weld_records(a, tris);
            (
                first,
                second
                    .join()
                    .unwrap_or_else(|p| std::panic::resume_unwind(p)),
            )
        });
        merge_halves(first, second)
    } else {
        let (w, tris, finite) = weld_records(body, Vec::with_capacity(n));
        finite.then(|| Mesh::new(w.positions, tris))
    };
    welded.ok_or_else(|| non_finite_error(body))
}

/// Welds the records of `body` in order, appending their triangles to `triangles`. Returns
/// the table, the triangles and whether every coordinate was finite.
fn weld_records(body: &[u8], mut triangles: Vec<[u32; 3]>) -> (Welder, Vec<[u32; 3]>, bool) {
    let n = body.len() / RECORD;
    // Closed meshes have about half as many vertices as triangles.
    let mut w = Welder::with_capacity(n / 2 + 16);
    tessera_mesh::memory::advise_huge_capacity(&triangles);
    let mut finite = true;
    let mut pts = [[0f32; 3]; 3 * BATCH];
    let mut keys = [[0u32; 3]; 3 * BATCH];
    let mut hashes = [0u64; 3 * BATCH];
    for block in body.chunks(RECORD * BATCH) {
        let corners = 3 * (block.len() / RECORD);
        for (r, rec) in block.chunks_exact(RECORD).enumerate() {
            for k in 0..3 {
                let o = 12 + 12 * k;
                let p = [f32_at(rec, o), f32_at(rec, o + 4), f32_at(rec, o + 8)];
                finite &= p[0].is_finite() & p[1].is_finite() & p[2].is_finite();
                let key = key_of(p[0], p[1], p[2]);
                pts[3 * r + k] = p;
                keys[3 * r + k] = key;
                hashes[3 * r + k] = hash_key(key);
            }
        }
        let mut t = 0u32;
        for &h in &hashes[..corners] {
            t ^= w.touch(h);
        }
        std::hint::black_box(t);
        for c in (0..corners).step_by(3) {
            let mut tri = [0u32; 3];
            for (k, v) in tri.iter_mut().enumerate() {
                *v = w.index_hashed(keys[c + k], hashes[c + k], pts[c + k]);
            }
            triangles.push(tri);
        }
    }
    (w, triangles, finite)
}

/// Joins two halves welded apart into the mesh the whole file welds to. Every vertex of the
/// first half first appears there, so it keeps its number; a vertex of the second half is
/// looked up in the first half's table, and those not found are numbered after the first
/// half's in the second half's order: exactly the first-appearance numbering of the whole
/// file (and the kept position is each vertex's first occurrence). O(vertices of the second
/// half) lookups plus one pass over its triangles. `None` when a coordinate was not finite.
fn merge_halves(
    (a, mut tris, finite_a): (Welder, Vec<[u32; 3]>, bool),
    (b, tris_b, finite_b): (Welder, Vec<[u32; 3]>, bool),
) -> Option<Mesh> {
    if !(finite_a && finite_b) {
        return None;
    }
    drop(b.slots);
    let na = a.positions.len() as u32;
    let mut fresh = 0u32;
    let map: Vec<u32> = b
        .positions
        .iter()
        .map(|p| {
            let k = key_of(p[0] as f32, p[1] as f32, p[2] as f32);
            a.find(k).unwrap_or_else(|| {
                fresh += 1;
                na + fresh - 1
            })
        })
        .collect();
    let Welder { mut positions, .. } = a;
    positions.reserve_exact(fresh as usize);
    positions.extend(
        b.positions
            .iter()
            .zip(&map)
            .filter(|(_, &m)| m >= na)
            .map(|(p, _)| *p),
    );
    tris.extend(tris_b.iter().map(|t| t.map(|v| map[v as usize])));
    Some(Mesh::new(positions, tris))
}

/// ASCII STL keywords (case-insensitive).
enum Kw {
    Solid,
    EndSolid,
    Facet,
    Outer,
    Vertex,
    EndLoop,
    EndFacet,
    Other,
}

fn keyword(tok: &[u8]) -> Kw {
    const KWS: [(&[u8], Kw); 7] = [
        (b"vertex", Kw::Vertex),
        (b"facet", Kw::Facet),
        (b"outer", Kw::Outer),
        (b"endloop", Kw::EndLoop),
        (b"endfacet", Kw::EndFacet),
        (b"solid", Kw::Solid),
        (b"endsolid", Kw::EndSolid),
    ];
    for (k, v) in KWS {
        if tok.eq_ignore_ascii_case(k) {
            return v;
        }
    }
    Kw::Other
}

/// Reads an ASCII STL (any number of `solid` blocks).
pub fn read_ascii(bytes: &[u8], weld_exact: bool) -> Result<Loaded, IoError> {
    const F: &str = "ASCII STL";
    let mut t = Tokens::new(bytes, 0, 1);
    let mut corners: Vec<[f32; 3]> = Vec::new();
    let mut in_solid = false;
    let mut in_facet = false;
    let mut facet_start = 0usize; // index in `corners`
    let mut facet_line = 0usize;
    let mut solids = 0usize;
    let mut polygons = 0usize;
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let err = |line: usize, msg: String| IoError::parse(F, Location::Line(line), msg);
    while let Some(tok) = t.next_token() {
        let line = t.line();
        match keyword(tok) {
            Kw::Solid if !in_facet => {
                in_solid = true;
                solids += 1;
                t.skip_line(); // the name may contain any words
            }
            Kw::EndSolid if in_solid && !in_facet => {
                in_solid = false;
                t.skip_line();
            }
            Kw::Facet if in_solid && !in_facet => {
                in_facet = true;
                facet_start = corners.len();
                facet_line = line;
                // `normal nx ny nz`: checked for syntax, value ignored.
                match t.next_token() {
                    Some(n) if n.eq_ignore_ascii_case(b"normal") => {
                        for _ in 0..3 {
                            let tok = t.next_token().unwrap_or(b"");
                            parse_f32(tok, F, t.line())?;
                        }
                    }
                    other => {
                        return Err(err(
                            t.line(),
                            format!(
                                "expected 'normal' after 'facet', found {}",
                                show(other.unwrap_or(b"end of file"))
                            ),
                        ))
                    }
                }
            }
            Kw::Outer if in_facet => match t.next_token() {
                Some(l) if l.eq_ignore_ascii_case(b"loop") => {}
                other => {
                    return Err(err(
                        t.line(),
                        format!(
                            "expected 'loop' after 'outer', found {}",
                            show(other.unwrap_or(b"end of file"))
                        ),
                    ))
                }
            },
            Kw::Vertex if in_facet => {
                let mut p = [0f32; 3];
                for c in &mut p {
                    let tok = t.next_token().unwrap_or(b"end of file");
                    *c = parse_f32(tok, F, t.line())?;
                }
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(IoError::NonFinite {
                        file: String::new(),
                        what: format!("vertex {}", corners.len()),
                        location: Location::Line(t.line()),
                    });
                }
                corners.push(p);
            }
            Kw::EndLoop if in_facet => {}
            Kw::EndFacet if in_facet => {
                in_facet = false;
                let k = corners.len() - facet_start;
                if k < 3 {
                    return Err(err(
                        facet_line,
                        format!("facet has {k} vertices; a facet needs 3"),
                    ));
                }
                if k > 3 {
                    polygons += 1;
                }
                for j in 1..k - 1 {
                    triangles.push([
                        facet_start as u32,
                        (facet_start + j) as u32,
                        (facet_start + j + 1) as u32,
                    ]);
                }
            }
            _ => {
                let expected = if !in_solid {
                    "'solid'"
                } else if in_facet {
                    "'vertex', 'endloop' or 'endfacet'"
                } else {
                    "'facet' or 'endsolid'"
                };
                return Err(err(
                    line,
                    format!("expected {expected}, found {}", show(tok)),
                ));
            }
        }
    }
    if in_facet {
        return Err(err(t.line(), "file ends inside a facet".into()));
    }
    let mut notes = Vec::new();
    if in_solid {
        notes.push("last 'solid' block has no 'endsolid'".to_string());
    }
    if solids > 1 {
        notes.push(format!("{solids} 'solid' blocks merged"));
    }
    if polygons > 0 {
        notes.push(format!(
            "{polygons} facet(s) with more than 3 vertices fan-triangulated"
        ));
    }
    if triangles.is_empty() {
        return Err(IoError::NoTriangles {
            file: String::new(),
            format: Format::StlAscii.name().into(),
        });
    }
    if corners.len() > u32::MAX as usize {
        return Err(IoError::TooLarge {
            file: String::new(),
            what: "more than 2^32 vertices".into(),
        });
    }
    let mesh = if weld_exact {
        let mut w = Welder::with_capacity(corners.len() / 6 + 16);
        let map: Vec<u32> = corners.iter().map(|p| w.index(p[0], p[1], p[2])).collect();
        let tris = triangles
            .iter()
            .map(|t| [map[t[0] as usize], map[t[1] as usize], map[t[2] as usize]])
            .collect();
        Mesh::new(w.positions, tris)
    } else {
        Mesh::new(
            corners
                .iter()
                .map(|p| [p[0] as f64, p[1] as f64, p[2] as f64])
                .collect(),
            triangles,
        )
    };
    Ok(Loaded {
        input_triangles: mesh.triangles.len(),
        vertices_read: corners.len(),
        mesh,
        format: Format::StlAscii.name().into(),
        kind: Format::StlAscii,
        notes,
    })
}

/// Unit normal of a triangle computed in f64 (zero for a degenerate one), as f32.
fn facet_normal(m: &Mesh, t: usize) -> [f32; 3] {
    let n = m.triangle_normal(t);
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if l > 0.0 && l.is_finite() {
        [(n[0] / l) as f32, (n[1] / l) as f32, (n[2] / l) as f32]
    } else {
        [0.0; 3]
    }
}

/// Writes `mesh` as STL: binary (80-byte header `"binary STL written by Tessera"`) or ASCII.
/// Coordinates are rounded to `f32`. Fails with [`IoError::TooLarge`] above `u32::MAX`
/// triangles in binary.
pub fn write_stl(w: &mut impl Write, mesh: &Mesh, ascii: bool) -> Result<(), IoError> {
    let os = |e: std::io::Error| IoError::os("", "cannot write", &e);
    if ascii {
        writeln!(w, "solid tessera").map_err(os)?;
        for t in 0..mesh.triangles.len() {
            let n = facet_normal(mesh, t);
            writeln!(w, "  facet normal {} {} {}", n[0], n[1], n[2]).map_err(os)?;
            writeln!(w, "    outer loop").map_err(os)?;
            for p in mesh.corners(t) {
                writeln!(
                    w,
                    "      vertex {} {} {}",
                    p[0] as f32, p[1] as f32, p[2] as f32
                )
                .map_err(os)?;
            }
            writeln!(w, "    endloop").map_err(os)?;
            writeln!(w, "  endfacet").map_err(os)?;
        }
        writeln!(w, "endsolid tessera").map_err(os)?;
        return Ok(());
    }
    let n = u32::try_from(mesh.triangles.len()).map_err(|_| IoError::TooLarge {
        file: String::new(),
        what: "binary STL holds at most 2^32-1 triangles".into(),
    })?;
    let mut header = [b' '; 80];
    let label = b"binary STL written by Tessera";
    header[..label.len()].copy_from_slice(label);
    w.write_all(&header).map_err(os)?;
    w.write_all(&n.to_le_bytes()).map_err(os)?;
    let mut rec = [0u8; RECORD];
    for t in 0..mesh.triangles.len() {
        let nrm = facet_normal(mesh, t);
        for (c, v) in nrm.iter().enumerate() {
            rec[4 * c..4 * c + 4].copy_from_slice(&v.to_le_bytes());
        }
        for (k, p) in mesh.corners(t).iter().enumerate() {
            for (c, v) in p.iter().enumerate() {
                let o = 12 + 12 * k + 4 * c;
                rec[o..o + 4].copy_from_slice(&(*v as f32).to_le_bytes());
            }
        }
        w.write_all(&rec).map_err(os)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri_mesh() -> Mesh {
        Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
    }

    #[test]
    fn binary_round_trip() {
        let m = tri_mesh();
        let mut buf = Vec::new();
        write_stl(&mut buf, &m, false).unwrap();
        assert_eq!(buf.len(), 84 + 4 * 50);
        let l = read_stl(&buf, false).unwrap();
        assert_eq!(l.format, "STL-binary");
        assert_eq!(l.mesh.triangles.len(), 4);
        assert_eq!(
            l.mesh.positions[0..3],
            [[0.0; 3], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
        );
        let w = read_stl(&buf, true).unwrap();
        assert_eq!(w.mesh.positions.len(), 4);
        for t in 0..4 {
            assert_eq!(w.mesh.corners(t), m.corners(t));
        }
    }

    /// Records of `tris` triangles whose corners are drawn from a small pool (so vertices
    /// repeat within and across the halves), with `-0.0` beside `+0.0`.
    fn soup(tris: usize, pool: u32, seed: u64) -> Vec<u8> {
        let mut s = seed | 1;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let mut body = Vec::with_capacity(tris * RECORD);
        for _ in 0..tris {
            body.extend_from_slice(&[0u8; 12]);
            for _ in 0..3 {
                let v = (next() % u64::from(pool)) as u32;
                let zero = if next() % 2 == 0 { 0.0f32 } else { -0.0 };
                for c in [v as f32 * 0.5, zero, (v % 7) as f32 - 3.0] {
                    body.extend_from_slice(&c.to_le_bytes());
                }
            }
            body.extend_from_slice(&[0u8; 2]);
        }
        body
    }

    #[test]
    fn two_half_weld_equals_the_sequential_one() {
        for (case, (tris, pool)) in [
            (2, 3),
            (3, 4),
            (101, 7),
            (1000, 50),
            (5000, 20000),
            (4001, 3),
        ]
        .into_iter()
        .enumerate()
        {
            let body = soup(tris, pool, 77 + case as u64);
            let one = parse_binary_welded_with(&body, usize::MAX).unwrap();
            let two = parse_binary_welded_with(&body, 2).unwrap();
            assert_eq!(one.triangles, two.triangles, "case {case}");
            // bit-identical positions (the first occurrence's sign of zero is kept)
            let bits = |m: &Mesh| -> Vec<[u64; 3]> {
                m.positions.iter().map(|p| p.map(f64::to_bits)).collect()
            };
            assert_eq!(bits(&one), bits(&two), "case {case}");
            // and the same as reading the soup, then welding it
            let mut plain = parse_binary(&body).unwrap();
            tessera_mesh::weld::weld(&mut plain, None);
            assert_eq!(plain.triangles, two.triangles, "case {case}");
        }
        // a non-finite coordinate in either half is still an error naming its byte
        for t in [0usize, 3500] {
            let mut body = soup(4000, 100, 5);
            let o = t * RECORD + 12 + 4;
            body[o..o + 4].copy_from_slice(&f32::NAN.to_le_bytes());
            for min in [2, usize::MAX] {
                let e = parse_binary_welded_with(&body, min)
                    .unwrap_err()
                    .to_string();
                assert!(e.contains(&format!("triangle {t}")), "{e}");
            }
        }
    }

    #[test]
    fn ascii_round_trip_and_weld() {
        let m = tri_mesh();
        let mut buf = Vec::new();
        write_stl(&mut buf, &m, true).unwrap();
        let l = read_stl(&buf, true).unwrap();
        assert_eq!(l.format, "STL-ascii");
        assert_eq!(l.mesh.positions.len(), 4);
        for t in 0..4 {
            assert_eq!(l.mesh.corners(t), m.corners(t));
        }
    }

    #[test]
    fn negative_zero_welds_with_zero() {
        assert_eq!(weld_bits(-0.0), weld_bits(0.0));
        let mut w = Welder::with_capacity(4);
        assert_eq!(w.index(0.0, -0.0, 1.0), 0);
        assert_eq!(w.index(-0.0, 0.0, 1.0), 0);
        assert_eq!(w.index(0.0, 0.0, -1.0), 1);
    }

    #[test]
    fn ascii_facet_with_two_vertices_is_an_error() {
        let s = b"solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n";
        assert!(matches!(
            read_ascii(s, false),
            Err(IoError::Parse {
                location: Location::Line(2),
                ..
            })
        ));
    }
}
