//! # tessera-io
//!
//! Reading and writing meshes — the first and last steps of Tessera's pipeline
//! (**load** → repair → segment → paint → arrange → **export**).
//!
//! Reading: [`read_path`] / [`read_bytes`] detect the format from the content (the extension
//! is only a hint), parse it into an *unwelded* [`Mesh`] (welding is `tessera_mesh::weld`'s
//! job; [`ReadOptions::weld_exact`] welds binary STL while parsing, for speed) and return a
//! [`Loaded`] with the format name, the triangle count and notes on quirks seen. Bad input is
//! an [`IoError`] naming the file, the problem and where.
//!
//! Writing: [`write_path`] picks the format from the extension and goes through
//! [`atomic_write`] (temporary file + rename), so an existing file is replaced whole or not at
//! all; [`ensure_not_input`] refuses to overwrite an input.
//!
//! Formats, one module each:
//! - [`stl`]: STL binary and ASCII, read and write; [`read_stl_welded`].
//! - [`obj`]: Wavefront OBJ, read and write (groups as face tags).
//! - [`ply`]: PLY ASCII / binary little and big endian, read and write.
//! - [`off`]: OFF (and `COFF`, `NOFF`...), read and write.
//! - [`threemf`]: 3MF, read and write. [`glb`]: binary glTF, write. [`colored`]: coloured
//!   multi-part outputs.
//! - [`sniff`](mod@sniff): format detection. [`atomic`]: safe output. [`error`]: [`IoError`].
//!
//! ```
//! use tessera_io::{read_bytes, write_obj};
//! let m = tessera_mesh::Mesh::new(
//!     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
//!     vec![[0, 1, 2]],
//! );
//! let mut bytes = Vec::new();
//! write_obj(&mut bytes, &m).unwrap();
//! let loaded = read_bytes(&bytes, "tri.obj").unwrap();
//! assert_eq!(loaded.format, "OBJ");
//! assert_eq!(loaded.mesh, m);
//! ```

pub mod atomic;
pub mod colored;
pub mod error;
mod format;
pub mod glb;
pub mod obj;
pub mod off;
pub mod ply;
pub mod sniff;
pub mod stl;
mod text;
pub mod threemf;

use std::io::Write;
use std::path::Path;

pub use atomic::{atomic_write, ensure_not_input};
pub use error::{IoError, Location};
pub use format::{Format, Loaded};
pub use obj::{read_obj, write_obj};
pub use off::{read_off, write_off};
pub use ply::{read_ply, write_ply};
pub use sniff::sniff;
pub use stl::{read_stl, read_stl_welded, write_stl};
pub use tessera_mesh::Mesh;

/// Options for reading.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// For STL: merge bit-identical vertices while parsing (`-0.0` = `+0.0`, first-appearance
    /// order), equal to reading then `tessera_mesh::weld::weld(&mut m, None)` but faster.
    /// Other formats ignore it (their vertex lists are kept as written).
    pub weld_exact: bool,
}

/// Options for writing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// Text output where the format has both (STL, PLY). Default: binary.
    pub ascii: bool,
}

/// Files at least this large are memory-mapped instead of read into a buffer.
const MMAP_THRESHOLD: u64 = 1 << 22;

/// Reads a mesh file (memory-mapped when large); the format is detected from the content (see [`sniff()`]).
pub fn read_path(path: &Path) -> Result<Loaded, IoError> {
    read_path_with(path, &ReadOptions::default())
}

/// [`read_path`] with options.
pub fn read_path_with(path: &Path, opts: &ReadOptions) -> Result<Loaded, IoError> {
    let shown = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| IoError::os(&shown, "cannot open", &e))?;
    if meta.is_dir() {
        return Err(IoError::IsDirectory { file: shown });
    }
    let file = std::fs::File::open(path).map_err(|e| IoError::os(&shown, "cannot open", &e))?;
    if meta.len() >= MMAP_THRESHOLD {
        // SAFETY: the map is only read, and only for the duration of this call. The one hazard
        // of mapping a file is another process truncating it meanwhile (the read would then
        // fault); large meshes are not edited in place while Tessera reads them, and the time
        // saved is the copy of the whole file.
        // `populate`: the kernel maps every page up front (read ahead in big runs) instead of
        // taking one fault per 4 KiB page as the parse walks the file.
        if let Ok(map) = unsafe { memmap2::MmapOptions::new().populate().map(&file) } {
            return read_bytes_with(&map, &shown, opts).map_err(|e| e.with_file(&shown));
        }
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize + 1);
    std::io::Read::read_to_end(&mut &file, &mut bytes)
        .map_err(|e| IoError::os(&shown, "cannot read", &e))?;
    read_bytes_with(&bytes, &shown, opts).map_err(|e| e.with_file(&shown))
}

/// Reads a mesh from bytes; `name_hint` (a file name) is used for the extension hint and in
/// error messages.
pub fn read_bytes(bytes: &[u8], name_hint: &str) -> Result<Loaded, IoError> {
    read_bytes_with(bytes, name_hint, &ReadOptions::default())
}

/// [`read_bytes`] with options.
pub fn read_bytes_with(
    bytes: &[u8],
    name_hint: &str,
    opts: &ReadOptions,
) -> Result<Loaded, IoError> {
    let r = match sniff::sniff(bytes, name_hint) {
        Ok(Format::StlBinary | Format::StlAscii) => stl::read_stl(bytes, opts.weld_exact),
        Ok(Format::Obj) => obj::read_obj(bytes),
        Ok(Format::Ply) => ply::read_ply(bytes),
        Ok(Format::Off) => off::read_off(bytes),
        Ok(Format::ThreeMf) => read_3mf_loaded(bytes),
        Err(e) => Err(e),
    };
    r.map_err(|e| e.with_file(name_hint))
}

fn read_3mf_loaded(bytes: &[u8]) -> Result<Loaded, IoError> {
    let mesh = threemf::read_3mf(bytes)?;
    Ok(Loaded {
        input_triangles: mesh.triangles.len(),
        vertices_read: mesh.positions.len(),
        mesh,
        format: Format::ThreeMf.name().into(),
        kind: Format::ThreeMf,
        notes: Vec::new(),
    })
}

/// Writes `mesh` in `format` to a writer (3MF is not handled here: see [`threemf`]).
pub fn write_to(
    w: &mut impl Write,
    mesh: &Mesh,
    format: Format,
    opts: &WriteOptions,
) -> Result<(), IoError> {
    match format {
        Format::StlBinary => stl::write_stl(w, mesh, opts.ascii),
        Format::StlAscii => stl::write_stl(w, mesh, true),
        Format::Obj => obj::write_obj(w, mesh),
        Format::Ply => ply::write_ply(w, mesh, opts.ascii),
        Format::Off => off::write_off(w, mesh),
        Format::ThreeMf => Err(IoError::Unsupported {
            file: String::new(),
            what: "3MF is written by the threemf module".into(),
        }),
    }
}

/// Writes `mesh` to `path` atomically, the format chosen by the extension (`.stl`, `.obj`,
/// `.ply`, `.off`).
pub fn write_path(path: &Path, mesh: &Mesh, opts: &WriteOptions) -> Result<(), IoError> {
    let format = match Format::from_extension(path) {
        Some(f) if f != Format::ThreeMf => f,
        _ => {
            return Err(IoError::Unsupported {
                file: path.display().to_string(),
                what: "output extension (use .stl, .obj, .ply or .off)".into(),
            })
        }
    };
    atomic_write(path, |w| write_to(w, mesh, format, opts))
}
