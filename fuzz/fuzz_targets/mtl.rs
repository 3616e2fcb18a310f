//! The MTL parser, as File › Import MTL reads a file: parsing never panics;
//! an error names a line of the text; and every material that imports
//! exports and imports back to the same material.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use shadelab::scene::mtl::{parse_mtl, to_mtl};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let origin = Path::new("fuzz.mtl");
    match parse_mtl(text, origin) {
        Ok(materials) => {
            for entry in materials {
                let exported = to_mtl(&entry.name, &entry.material);
                let back = parse_mtl(&exported, Path::new("export.mtl")).unwrap_or_else(|e| {
                    panic!("the exported material does not import: {e}\n{exported}")
                });
                assert_eq!(back.len(), 1, "{exported}");
                assert_eq!(back[0].material, entry.material, "{exported}");
            }
        }
        Err(error) => {
            assert_eq!(error.path(), origin);
            let lines = text.lines().count().max(1);
            assert!(error.line().is_some_and(|l| l <= lines), "{error}");
        }
    }
});
