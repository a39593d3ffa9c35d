//! Fuzz the cutting-set spellings and the cut behind them: any text for any kind must parse
//! or give an error, never panic; whatever parses is resolved against a small demo model and
//! cut (misses allowed), which must not panic either, and every piece it returns is closed.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tessera_cut::{cut, CutOptions, CutSet};

const KINDS: [&str; 11] = [
    "plane", "slabs", "spacing", "offsets", "radial", "grid", "fit-bed", "cylinder", "sphere",
    "shells", "wave",
];

fuzz_target!(|data: &[u8]| {
    let Some((&k, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let kind = KINDS[k as usize % KINDS.len()];
    let Ok(set) = CutSet::parse(kind, text) else {
        return;
    };
    let mesh = tessera_mesh::demo::cube_grid(20.0, 2);
    // Huge counts are valid but slow (up to 100 000 planes): keep the fuzzer fast.
    let Ok(fams) = set.resolve(&mesh, 0) else {
        return;
    };
    let surfaces: usize = fams
        .iter()
        .map(|f| match f {
            tessera_cut::ResolvedFamily::Parallel(p) => p.planes().len(),
            tessera_cut::ResolvedFamily::Radial(r) => r.count as usize,
            tessera_cut::ResolvedFamily::Curved(c) => tessera_cut::Family::len(c),
        })
        .sum();
    if surfaces > 64 {
        return;
    }
    let opts = CutOptions {
        allow_miss: true,
        // keep curved refinement cheap
        chord_tolerance: 0.5,
        ..CutOptions::default()
    };
    if let Ok(r) = cut(&mesh, &[set], &opts) {
        for p in &r.pieces {
            assert!(tessera_mesh::topology::check_closed(&p.mesh).is_ok());
        }
    }
});
