//! The preset parser, TOML or a PNG with one embedded: parsing never panics;
//! an error is located inside the text; and every preset that parses
//! serializes and parses back to the same preset.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use shadelab::scene::preset::{parse_preset_bytes, to_toml};

fuzz_target!(|data: &[u8]| {
    let origin = Path::new("fuzz.toml");
    match parse_preset_bytes(data, origin) {
        Ok(preset) => {
            let text = to_toml(&preset).expect("a preset that parsed serializes");
            let back = parse_preset_bytes(text.as_bytes(), Path::new("roundtrip.toml"))
                .unwrap_or_else(|e| panic!("the written preset does not parse: {e}\n{text}"));
            assert_eq!(back, preset, "{text}");
        }
        Err(error) => {
            assert_eq!(error.path(), origin);
            if let Some(line) = error.line() {
                let lines = data.iter().filter(|&&b| b == b'\n').count() + 1;
                assert!(line <= lines || data.starts_with(b"\x89PNG"), "{error}");
            }
        }
    }
});
