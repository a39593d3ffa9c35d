//! The OPC package of a 3MF file: the ZIP archive, its part names and the relationships
//! that name the root model part.
//!
//! Part names are looked up case-insensitively after percent-decoding (OPC part names are
//! case-insensitive); the root model part is the target of the StartPart relationship in
//! `_rels/.rels`, else `3D/3dmodel.model`. Content types (`[Content_Types].xml`) are not
//! needed to find the parts and are not read.
//!
//! Guarantees on bad input: a broken ZIP, an entry that does not decompress, an entry
//! larger than 1 GiB uncompressed (the declared size is untrusted: at most 64 MiB is
//! preallocated) and a relationship naming a missing part are errors, never panics.
//! Complexity: O(entries) to open, O(entry size) to read an entry.

use std::collections::HashMap;
use std::io::{Cursor, Read};

use quick_xml::events::Event;
use quick_xml::reader::NsReader;

use super::values::{attr_str, err};
use crate::error::IoError;
use crate::threemf::ns;

/// Largest uncompressed package entry read (1 GiB).
const MAX_ENTRY: u64 = 1 << 30;

pub(super) struct Package<'a> {
    zip: zip::ZipArchive<Cursor<&'a [u8]>>,
    /// Normalised (lower-case, no leading '/') entry name → index.
    names: HashMap<String, usize>,
}

impl<'a> Package<'a> {
    pub(super) fn open(bytes: &'a [u8]) -> Result<Self, IoError> {
        if bytes.is_empty() {
            return Err(IoError::Empty {
                file: String::new(),
            });
        }
        let zip = zip::ZipArchive::new(Cursor::new(bytes))
            .map_err(|e| err(format!("not a readable ZIP package: {e}")))?;
        let mut names = HashMap::new();
        for i in 0..zip.len() {
            if let Some(n) = zip.name_for_index(i) {
                names.entry(normalize(n)).or_insert(i);
            }
        }
        Ok(Package { zip, names })
    }

    /// The entry's bytes, or `None` when the package has no such entry.
    pub(super) fn read_opt(&mut self, name: &str) -> Result<Option<Vec<u8>>, IoError> {
        let Some(&i) = self.names.get(&normalize(name)) else {
            return Ok(None);
        };
        let f = self
            .zip
            .by_index(i)
            .map_err(|e| err(format!("cannot open package part /{name}: {e}")))?;
        // The declared size is untrusted: preallocate at most 64 MiB.
        let mut out = Vec::with_capacity(f.size().min(1 << 26) as usize);
        let n = f
            .take(MAX_ENTRY + 1)
            .read_to_end(&mut out)
            .map_err(|e| err(format!("cannot decompress package part /{name}: {e}")))?;
        if n as u64 > MAX_ENTRY {
            return Err(IoError::TooLarge {
                file: String::new(),
                what: format!("package part /{name} exceeds {MAX_ENTRY} bytes uncompressed"),
            });
        }
        Ok(Some(out))
    }

    pub(super) fn read(&mut self, name: &str) -> Result<Vec<u8>, IoError> {
        self.read_opt(name)?
            .ok_or_else(|| err(format!("the package has no part /{name}")))
    }

    /// The StartPart target of `_rels/.rels`, else `3D/3dmodel.model`.
    pub(super) fn root_model_path(&mut self) -> Result<String, IoError> {
        if let Some(rels) = self.read_opt("_rels/.rels")? {
            let mut r = NsReader::from_reader(rels.as_slice());
            loop {
                match r.read_resolved_event() {
                    Err(e) => return Err(err(format!("_rels/.rels: bad XML: {e}"))),
                    Ok((_, Event::Eof)) => break,
                    Ok((_, Event::Start(e) | Event::Empty(e)))
                        if e.local_name().as_ref() == b"Relationship" =>
                    {
                        let ty = attr_str(&e, b"Type")?;
                        if ty.as_deref() == Some(ns::START_PART) {
                            let target = attr_str(&e, b"Target")?.ok_or_else(|| {
                                err("_rels/.rels: the 3D model relationship has no Target")
                            })?;
                            let t = normalize(&target);
                            if !self.names.contains_key(&t) {
                                return Err(err(format!(
                                    "_rels/.rels names the 3D model part {target}, which the \
                                     package does not contain"
                                )));
                            }
                            return Ok(t);
                        }
                    }
                    Ok(_) => {}
                }
            }
        }
        let fallback = "3d/3dmodel.model".to_string();
        if self.names.contains_key(&fallback) {
            Ok(fallback)
        } else {
            Err(err(
                "no 3D model part: neither a StartPart relationship in _rels/.rels nor \
                 /3D/3dmodel.model",
            ))
        }
    }
}

/// Part name → lookup key: percent-decoded, no leading '/', lower-case (OPC part names are
/// case-insensitive).
pub(super) fn normalize(name: &str) -> String {
    let b = name.trim().trim_start_matches('/').as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let h = std::str::from_utf8(&b[i + 1..i + 3])
                .ok()
                .and_then(|s| u8::from_str_radix(s, 16).ok());
            if let Some(v) = h {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).to_lowercase()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn part_names_are_normalised() {
        assert_eq!(normalize("/3D/3dmodel.model"), "3d/3dmodel.model");
        assert_eq!(normalize("/3D/My%20Model.model"), "3d/my model.model");
        assert_eq!(normalize("%"), "%");
        assert_eq!(normalize("a%4"), "a%4");
    }
}
