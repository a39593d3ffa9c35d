//! The slicers' side files of a 3MF package: PrusaSlicer's
//! `Metadata/Slic3r_PE_model.config` (volumes: a mesh object's triangle ranges with a name
//! and an extruder each) and Bambu Studio's / OrcaSlicer's `Metadata/model_settings.config`
//! (object and part names and extruders). Cura's `cura:extruder_nr` is object metadata in
//! the model itself (read by the model module).
//!
//! Guarantees on bad input: malformed XML and a volume whose `firstid`/`lastid` range is
//! missing or reversed are errors; an unparsable or zero extruder is `None` (slots are
//! 1-based); never panics. Complexity: O(size of the file).

use std::collections::HashMap;

use quick_xml::events::{BytesStart, Event};

use super::values::{attr_str, err};
use crate::error::IoError;

/// One element boundary of a side file: an opening tag (`empty` for `<x/>`) or a closing one.
enum Tag<'a> {
    Open(&'a BytesStart<'a>, bool),
    Close(&'a [u8]),
}

/// Walks the elements of the side file `file`, handing each tag to `f`; malformed XML is an
/// error naming the file.
fn walk(
    bytes: &[u8],
    file: &str,
    mut f: impl FnMut(Tag<'_>) -> Result<(), IoError>,
) -> Result<(), IoError> {
    let mut r = quick_xml::Reader::from_reader(bytes);
    loop {
        let ev = r
            .read_event()
            .map_err(|e| err(format!("{file}: bad XML: {e}")))?;
        match &ev {
            Event::Eof => return Ok(()),
            Event::Start(e) => f(Tag::Open(e, false))?,
            Event::Empty(e) => f(Tag::Open(e, true))?,
            Event::End(e) => f(Tag::Close(e.name().as_ref()))?,
            _ => {}
        }
    }
}

/// A PrusaSlicer volume: triangles `first..=last` of its object.
#[derive(Debug, Default, Clone)]
pub(super) struct PeVolume {
    pub(super) first: u64,
    pub(super) last: u64,
    pub(super) name: Option<String>,
    pub(super) extruder: Option<u32>,
}

/// `Slic3r_PE_model.config`: mesh object id → volumes.
pub(super) fn parse_pe_config(bytes: &[u8]) -> Result<HashMap<u32, Vec<PeVolume>>, IoError> {
    let mut out: HashMap<u32, Vec<PeVolume>> = HashMap::new();
    let mut obj: Option<u32> = None;
    let mut vol: Option<PeVolume> = None;
    walk(bytes, "Metadata/Slic3r_PE_model.config", |tag| {
        match tag {
            Tag::Open(e, empty) => match e.name().as_ref() {
                b"object" => {
                    obj = attr_str(e, b"id")?.and_then(|s| s.trim().parse().ok());
                    if let Some(id) = obj {
                        out.entry(id).or_default();
                    }
                    if empty {
                        obj = None;
                    }
                }
                b"volume" => {
                    let first = attr_str(e, b"firstid")?.and_then(|s| s.trim().parse().ok());
                    let last = attr_str(e, b"lastid")?.and_then(|s| s.trim().parse().ok());
                    let v = match (first, last) {
                        (Some(first), Some(last)) if first <= last => PeVolume {
                            first,
                            last,
                            ..PeVolume::default()
                        },
                        _ => {
                            return Err(err(
                                "Metadata/Slic3r_PE_model.config: a <volume> has a bad \
                                 firstid/lastid range",
                            ))
                        }
                    };
                    if empty {
                        if let Some(id) = obj {
                            out.entry(id).or_default().push(v);
                        }
                    } else {
                        vol = Some(v);
                    }
                }
                b"metadata" => {
                    let key = attr_str(e, b"key")?.unwrap_or_default();
                    let value = attr_str(e, b"value")?.unwrap_or_default();
                    if let Some(v) = &mut vol {
                        match key.as_str() {
                            "name" => v.name = Some(value),
                            "extruder" => v.extruder = value.trim().parse().ok().filter(|&x| x > 0),
                            _ => {}
                        }
                    }
                }
                _ => {}
            },
            Tag::Close(b"volume") => {
                if let (Some(id), Some(v)) = (obj, vol.take()) {
                    out.entry(id).or_default().push(v);
                }
            }
            Tag::Close(b"object") => obj = None,
            Tag::Close(_) => {}
        }
        Ok(())
    })?;
    Ok(out)
}

/// A Bambu/Orca object: its name and extruder, and its parts' (name, extruder) by mesh id.
#[derive(Debug, Default, Clone)]
pub(super) struct BambuObject {
    pub(super) name: Option<String>,
    pub(super) extruder: Option<u32>,
    pub(super) parts: HashMap<u32, (Option<String>, Option<u32>)>,
}

/// `model_settings.config`: build object id → object name/extruder and parts by mesh id.
pub(super) fn parse_model_settings(bytes: &[u8]) -> Result<HashMap<u32, BambuObject>, IoError> {
    let mut out: HashMap<u32, BambuObject> = HashMap::new();
    let mut obj: Option<u32> = None;
    let mut part: Option<u32> = None;
    walk(bytes, "Metadata/model_settings.config", |tag| {
        match tag {
            Tag::Open(e, empty) => match e.name().as_ref() {
                b"object" if !empty => {
                    obj = attr_str(e, b"id")?.and_then(|s| s.trim().parse().ok());
                }
                b"part" | b"volume" if !empty && obj.is_some() => {
                    part = attr_str(e, b"id")?.and_then(|s| s.trim().parse().ok());
                }
                b"metadata" => {
                    let Some(o) = obj else { return Ok(()) };
                    let key = attr_str(e, b"key")?.unwrap_or_default();
                    let value = attr_str(e, b"value")?.unwrap_or_default();
                    let entry = out.entry(o).or_default();
                    let ex = || value.trim().parse::<u32>().ok().filter(|&x| x > 0);
                    match (part, key.as_str()) {
                        (Some(p), "name") => entry.parts.entry(p).or_default().0 = Some(value),
                        (Some(p), "extruder") => entry.parts.entry(p).or_default().1 = ex(),
                        (None, "name") => entry.name = Some(value),
                        (None, "extruder") => entry.extruder = ex(),
                        _ => {}
                    }
                }
                _ => {}
            },
            Tag::Close(b"part" | b"volume") => part = None,
            Tag::Close(b"object") => {
                obj = None;
                part = None;
            }
            Tag::Close(_) => {}
        }
        Ok(())
    })?;
    Ok(out)
}
