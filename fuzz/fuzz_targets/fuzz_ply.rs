//! Fuzz the PLY reader: it must never panic, and whatever it accepts is a valid mesh.
#![no_main]

use libfuzzer_sys::fuzz_target;

fn check(r: Result<tessera_io::Loaded, tessera_io::IoError>) {
    if let Ok(l) = r {
        assert!(l.mesh.validate().is_ok());
        assert!(!l.mesh.triangles.is_empty());
    }
}

fuzz_target!(|data: &[u8]| {
    check(tessera_io::read_ply(data));
});
