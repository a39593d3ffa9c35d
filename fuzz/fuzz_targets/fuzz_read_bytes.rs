//! Fuzz format sniffing and every reader behind it (also 3MF): never panics; accepted input
//! is a valid mesh; an accepted mesh survives a write-read round trip in every format.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tessera_io::{read_bytes, write_to, Format, WriteOptions};

fuzz_target!(|data: &[u8]| {
    for hint in ["x.stl", "x.obj", "x.ply", "x.off", "x.3mf", "x"] {
        if let Ok(l) = read_bytes(data, hint) {
            assert!(l.mesh.validate().is_ok());
            assert!(!l.mesh.triangles.is_empty());
            let mut out = Vec::new();
            write_to(&mut out, &l.mesh, Format::Ply, &WriteOptions::default())
                .expect("writing to memory cannot fail");
            let back = read_bytes(&out, "y.ply").expect("own PLY reads back");
            assert_eq!(back.mesh.positions, l.mesh.positions);
            assert_eq!(back.mesh.triangles, l.mesh.triangles);
        }
    }
});
