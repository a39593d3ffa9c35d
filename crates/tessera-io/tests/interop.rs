//! Export interop tests (the export helper's test binary).
//!
//! - `ours`: our writers read back by our readers — 3MF both flavours (same triangles, colours
//!   and extruders per part), the reference corpus `shared/corpus/3mf/` (must-pass files load
//!   with components and build transforms; must-fail files never panic), GLB (JSON chunk,
//!   accessors, min/max, materials), OBJ + MTL and coloured PLY through the io readers.
//! - `clients`: the files checked by the real programs — lib3mf through
//!   `shared/tools/check3mf.py`, PrusaSlicer's CLI (`prusaslicer_probe.sh` + slicing with a
//!   multi-extruder configuration) and Cura's parser libSavitar (`cura_savitar_probe.py`).
//!   A missing program fails the test with how to install it (`tools/interop/install.sh`),
//!   unless `TESSERA_SKIP_INTEROP=1`, which turns that into a loud skip notice.

// Coordinates are compared per axis by index throughout.
#![allow(clippy::needless_range_loop)]

#[path = "interop/clients.rs"]
mod clients;
#[path = "interop/models.rs"]
mod models;
#[path = "interop/ours.rs"]
mod ours;
