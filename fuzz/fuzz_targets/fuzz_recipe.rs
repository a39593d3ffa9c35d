//! Fuzz the recipe reader (TOML, strict keys, every cutting-set spelling): any bytes give a
//! recipe or an error naming the problem, never a panic; an accepted recipe validates or
//! errors, and writes back to TOML that reads again.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let base = std::path::Path::new(".");
    let Ok(r) = tessera_design::Recipe::from_toml_str(text, base) else {
        return;
    };
    let _ = r.validate();
    let _ = r.cut_sets();
    if let Ok(t) = r.to_toml_string() {
        assert!(tessera_design::Recipe::from_toml_str(&t, base).is_ok());
    }
});
