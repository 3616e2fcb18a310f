//! The OBJ loader with its material libraries: the input is an OBJ, then,
//! after a line `%%mtl`, the MTL it may name as `a.mtl` (also reachable as
//! `b.mtl`, a link to it, and `c.mtl`, a second copy). Loading never panics;
//! an error names one of the files; a model that loads keeps the mesh's
//! invariants and its budgets.
#![no_main]

use std::fs;
use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use shadelab::mesh::{MAX_LIBRARY_MATERIALS, MAX_SCENE_TRIANGLES, load_obj};

/// One folder per process, rewritten for each input.
fn folder() -> &'static PathBuf {
    static FOLDER: OnceLock<PathBuf> = OnceLock::new();
    FOLDER.get_or_init(|| {
        let base =
            std::env::var_os("SHADELAB_FUZZ_TMP").map_or_else(std::env::temp_dir, PathBuf::from);
        let folder = base.join(format!("shadelab-fuzz-obj-{}", std::process::id()));
        fs::create_dir_all(&folder).expect("a temporary folder");
        #[cfg(unix)]
        {
            let _ = std::os::unix::fs::symlink("a.mtl", folder.join("b.mtl"));
        }
        folder
    })
}

fuzz_target!(|data: &[u8]| {
    let (obj, mtl) = match data.windows(6).position(|w| w == b"\n%%mtl") {
        Some(at) => (&data[..at + 1], &data[at + 6..]),
        None => (data, &[][..]),
    };
    let folder = folder();
    let path = folder.join("model.obj");
    fs::write(&path, obj).expect("write the OBJ");
    fs::write(folder.join("a.mtl"), mtl).expect("write the MTL");
    fs::write(folder.join("c.mtl"), mtl).expect("write the copy");
    match load_obj(&path) {
        Ok(loaded) => {
            let mesh = &loaded.mesh;
            assert!(mesh.triangle_count() > 0);
            assert!(mesh.triangle_count() as u64 <= MAX_SCENE_TRIANGLES);
            assert!(loaded.materials.len() <= MAX_LIBRARY_MATERIALS);
            assert!(mesh.positions.iter().all(|p| p.is_finite()));
            assert!(mesh.normals.iter().all(|n| n.is_finite()));
            let count = mesh.positions.len();
            assert!(
                mesh.triangles
                    .iter()
                    .flatten()
                    .all(|&i| (i as usize) < count)
            );
            let in_parts: usize = loaded.parts.iter().map(|p| p.mesh.triangle_count()).sum();
            assert!(in_parts <= mesh.triangle_count());
            for part in &loaded.parts {
                assert!(part.mesh.positions.len() <= 3 * part.mesh.triangle_count());
            }
            for warning in &loaded.warnings {
                assert!(warning.path().starts_with(folder), "{warning}");
            }
        }
        Err(error) => {
            assert!(error.path().starts_with(folder), "{error}");
            assert!(
                error
                    .to_string()
                    .starts_with(&error.path().display().to_string())
            );
        }
    }
});
