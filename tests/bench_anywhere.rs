//! The benchmark's scenes come from the binary: run from a folder with no
//! `presets/` (issue 17 §4), every one of them loads. One test alone in its
//! binary, since it moves the process's working directory.

use shadelab::bench::{global, rays};

#[test]
fn every_bench_scene_loads_outside_the_repository() {
    let dir = tempfile::tempdir().expect("tempdir");
    std::env::set_current_dir(dir.path()).expect("cd");
    assert!(!std::path::Path::new("presets").exists());
    let workloads = rays::workloads(8).expect("the rays bench's scenes");
    assert_eq!(workloads[0].name, "Cornell box");
    assert!(!workloads[0].triangles.is_empty());
    for (name, preset) in global::SCENES {
        let (scene, meshes) = rays::builtin_scene(preset).expect(name);
        assert_eq!(scene.objects.len(), meshes.0.len(), "{name}");
    }
    let (scene, _) = rays::cornell_box().expect("radiosity's box");
    assert!(
        scene.lights.is_empty(),
        "the built-in box is lit by its quad alone"
    );
}
