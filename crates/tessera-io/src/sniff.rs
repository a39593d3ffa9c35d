//! Format detection from content first, the file name's extension as a hint.
//!
//! Order: empty; `ply` magic; `PK\x03\x04` (3MF, a zip); an `OFF`-family keyword; STL (a
//! `solid` text start, or a binary size that matches its declared count exactly); OBJ (the
//! first statement is an OBJ keyword); then the extension (`.stl` files of any content go to
//! the binary STL reader so a truncated file gets a precise error). Anything else is
//! [`IoError::NotAMesh`] with a description of what was seen. O(1) apart from the skipping of
//! leading comments.

use crate::error::IoError;
use crate::format::{extension, Format};
use crate::stl;
use crate::text::is_ws;

/// The format of `bytes`; STL is reported as [`Format::StlBinary`] or [`Format::StlAscii`] by
/// a first look (the STL reader still falls back from ASCII to binary when the ASCII parse
/// fails on a binary file with a text-like start).
pub fn sniff(bytes: &[u8], name_hint: &str) -> Result<Format, IoError> {
    let start = bytes.iter().position(|&b| !is_ws(b)).unwrap_or(bytes.len());
    if start == bytes.len() {
        return Err(IoError::Empty {
            file: String::new(),
        });
    }
    let ext = extension(name_hint);
    if bytes.starts_with(b"ply") && matches!(bytes.get(3), Some(b'\n' | b'\r' | b' ')) {
        return Ok(Format::Ply);
    }
    if bytes.starts_with(b"PK\x03\x04") {
        return Ok(Format::ThreeMf);
    }
    if off_keyword(first_statement(bytes)) {
        return Ok(Format::Off);
    }
    if stl::looks_ascii(bytes) {
        return Ok(Format::StlAscii);
    }
    if stl::binary_size_matches(bytes) {
        return Ok(Format::StlBinary);
    }
    if obj_keyword(first_statement(bytes)) {
        return Ok(Format::Obj);
    }
    match ext.as_str() {
        "stl" => return Ok(Format::StlBinary),
        "obj" if is_text(bytes) => return Ok(Format::Obj),
        "off" if is_text(bytes) => return Ok(Format::Off),
        "3mf" => return Ok(Format::ThreeMf),
        _ => {}
    }
    // Binary files that are an STL by layout but with a few trailing bytes.
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        let need = 84 + 50 * n;
        let len = bytes.len() as u64;
        if n > 0 && len >= need && len - need < 50 && !is_text(bytes) {
            return Ok(Format::StlBinary);
        }
    }
    Err(IoError::NotAMesh {
        file: String::new(),
        seen: describe(bytes),
    })
}

/// The first token of the first line that is not blank or a `#` comment.
fn first_statement(bytes: &[u8]) -> &[u8] {
    let mut pos = 0;
    for _ in 0..10_000 {
        while pos < bytes.len() && is_ws(bytes[pos]) {
            pos += 1;
        }
        if pos >= bytes.len() {
            return b"";
        }
        if bytes[pos] == b'#' {
            while pos < bytes.len() && bytes[pos] != b'\n' {
                pos += 1;
            }
            continue;
        }
        let end = bytes[pos..]
            .iter()
            .position(|&b| is_ws(b) || b == b'#')
            .map_or(bytes.len(), |i| pos + i);
        return &bytes[pos..end];
    }
    b""
}

fn off_keyword(tok: &[u8]) -> bool {
    tok.strip_suffix(b"OFF")
        .is_some_and(|p| p.len() <= 4 && p.iter().all(|c| b"STCN4n".contains(c)))
}

fn obj_keyword(tok: &[u8]) -> bool {
    matches!(
        tok,
        b"v" | b"vt"
            | b"vn"
            | b"vp"
            | b"f"
            | b"g"
            | b"o"
            | b"s"
            | b"mtllib"
            | b"usemtl"
            | b"l"
            | b"p"
    )
}

fn is_text(bytes: &[u8]) -> bool {
    bytes[..bytes.len().min(4096)]
        .iter()
        .all(|&b| is_ws(b) || (0x20..0x7f).contains(&b) || b >= 0x80)
}

/// A short description of unknown content for error messages.
fn describe(bytes: &[u8]) -> String {
    const MAGIC: [(&[u8], &str); 7] = [
        (b"\x1f\x8b", "gzip-compressed data; decompress it first"),
        (b"\x89PNG", "a PNG image"),
        (b"%PDF", "a PDF document"),
        (b"\xff\xd8\xff", "a JPEG image"),
        (
            b"glTF",
            "a binary glTF (GLB) file, which Tessera writes but does not read",
        ),
        (b"Kaydara FBX", "an FBX file"),
        (b"ISO-10303", "a STEP CAD file; export it as STL or 3MF"),
    ];
    for (m, what) in MAGIC {
        if bytes.starts_with(m) {
            return what.to_string();
        }
    }
    if is_text(bytes) {
        let first = bytes
            .split(|&b| b == b'\n')
            .find(|l| l.iter().any(|&b| !is_ws(b)))
            .unwrap_or(b"");
        let s = String::from_utf8_lossy(&first[..first.len().min(60)]);
        format!("text starting with \"{}\"", s.trim())
    } else {
        let head: Vec<String> = bytes[..bytes.len().min(8)]
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        format!(
            "{} bytes of binary data starting with {}",
            crate::error::thousands(bytes.len() as u64),
            head.join(" ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sniffs_by_content() {
        assert_eq!(sniff(b"ply\nformat ascii 1.0\n", "x.stl"), Ok(Format::Ply));
        assert_eq!(sniff(b"# c\n\nOFF\n3 1 0\n", "x"), Ok(Format::Off));
        assert_eq!(sniff(b"COFF 3 1 0\n", "x"), Ok(Format::Off));
        assert_eq!(sniff(b"# c\nv 1 2 3\n", "x.stl"), Ok(Format::Obj));
        assert_eq!(sniff(b"solid x\nfacet", "x.obj"), Ok(Format::StlAscii));
        assert_eq!(sniff(b"PK\x03\x04...", "x"), Ok(Format::ThreeMf));
        assert!(matches!(sniff(b"  \n", "x"), Err(IoError::Empty { .. })));
        assert!(matches!(
            sniff(b"hello world", "x.txt"),
            Err(IoError::NotAMesh { .. })
        ));
        let e = sniff(b"\x89PNG\r\n", "x.txt").unwrap_err();
        assert!(e.to_string().contains("PNG"));
    }
}
