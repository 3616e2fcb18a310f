//! The properties of the fuzz targets in `fuzz/`, on stable through
//! proptest: inputs built from the statements the loaders act on, sized to
//! reach the budgets (a model's materials, a scene's triangles).

use std::fs;
use std::path::Path;

use proptest::prelude::*;
use shadelab::mesh::mtl::{parse_mtl, to_mtl};
use shadelab::mesh::{MAX_LIBRARY_MATERIALS, SceneMeshes, load_obj};
use shadelab::scene::preset::{parse_preset_bytes, to_toml};
use shadelab::scene::{MeshSource, Object, Scene};

/// A number as files write them, valid or not.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        (-3i32..4).prop_map(|n| n.to_string()),
        any::<f32>().prop_map(|x| x.to_string()),
        prop::sample::select(vec!["nan", "inf", "1e39", "-0", "1e-45", "x", ""])
            .prop_map(str::to_owned),
    ]
}

/// A vertex reference: `v`, `v/vt`, `v//vn`, `v/vt/vn`, in or out of range.
fn reference() -> impl Strategy<Value = String> {
    let index = prop_oneof![4 => 1i32..6, 1 => -6i32..=0];
    (
        index.clone(),
        prop::option::of(index.clone()),
        prop::option::of(index),
    )
        .prop_map(|(v, t, n)| match (t, n) {
            (None, None) => v.to_string(),
            (Some(t), None) => format!("{v}/{t}"),
            (None, Some(n)) => format!("{v}//{n}"),
            (Some(t), Some(n)) => format!("{v}/{t}/{n}"),
        })
}

fn obj_line() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => prop::collection::vec(number(), 2..=7).prop_map(|n| format!("v {}", n.join(" "))),
        1 => prop::collection::vec(number(), 1..=4).prop_map(|n| format!("vn {}", n.join(" "))),
        1 => prop::collection::vec(number(), 1..=3).prop_map(|n| format!("vt {}", n.join(" "))),
        6 => prop::collection::vec(reference(), 0..=6).prop_map(|r| format!("f {}", r.join(" "))),
        1 => prop::collection::vec(reference(), 0..=4).prop_map(|r| format!("l {}", r.join(" "))),
        2 => prop::sample::select(vec!["m0", "m1", "m4095", "m4096", ""])
            .prop_map(|m| format!("usemtl {m}")),
        1 => prop::sample::select(vec!["a.mtl", "b.mtl", "c.mtl", "../a.mtl", "/dev/zero", ""])
            .prop_map(|m| format!("mtllib {m}")),
        1 => prop::sample::select(vec!["o x", "g y", "s 1", "p 1", "# c", ""]).prop_map(str::to_owned),
    ]
}

fn mtl_line() -> impl Strategy<Value = String> {
    let keyword = prop::sample::select(vec![
        "Ka", "Kd", "Ks", "Ke", "Tf", "Ns", "Ni", "d", "illum", "map_Kd", "bump", "x",
    ]);
    prop_oneof![
        1 => (0..4100u32).prop_map(|i| format!("newmtl m{i}")),
        4 => (keyword, prop::collection::vec(number(), 0..=4))
            .prop_map(|(k, n)| format!("{k} {}", n.join(" "))),
    ]
}

/// An MTL: statements, then sometimes a run of materials around the
/// budget of one model's libraries.
fn mtl_text() -> impl Strategy<Value = String> {
    let run = prop_oneof![3 => Just(0usize), 1 => (MAX_LIBRARY_MATERIALS - 2)..=(MAX_LIBRARY_MATERIALS + 2)];
    (prop::collection::vec(mtl_line(), 0..24), run).prop_map(|(lines, run)| {
        let mut text = lines.join("\n");
        for i in 0..run {
            text.push_str(&format!("\nnewmtl m{i}\nKd 0.5 0.5 0.5"));
        }
        text
    })
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(256)
    })]

    #[test]
    fn the_obj_loader_never_panics_and_keeps_its_budgets(
        lines in prop::collection::vec(obj_line(), 0..40),
        mtl in mtl_text(),
    ) {
        let folder = tempfile::tempdir().expect("temporary folder");
        let path = folder.path().join("model.obj");
        fs::write(&path, lines.join("\n")).expect("written");
        fs::write(folder.path().join("a.mtl"), &mtl).expect("written");
        fs::write(folder.path().join("c.mtl"), &mtl).expect("written");
        #[cfg(unix)]
        std::os::unix::fs::symlink("a.mtl", folder.path().join("b.mtl")).expect("link");
        match load_obj(&path) {
            Ok(loaded) => {
                prop_assert!(loaded.materials.len() <= MAX_LIBRARY_MATERIALS);
                let count = loaded.mesh.positions.len();
                prop_assert!(loaded.mesh.triangles.iter().flatten().all(|&i| (i as usize) < count));
                for part in &loaded.parts {
                    prop_assert!(part.mesh.positions.len() <= 3 * part.mesh.triangle_count());
                }
                for warning in &loaded.warnings {
                    prop_assert!(warning.path().starts_with(folder.path()), "{}", warning);
                }
            }
            Err(error) => prop_assert!(error.path().starts_with(folder.path()), "{}", error),
        }
    }

    #[test]
    fn an_imported_material_exports_and_imports_back_the_same(text in mtl_text()) {
        match parse_mtl(&text, Path::new("fuzz.mtl")) {
            Ok(materials) => {
                for entry in materials {
                    let exported = to_mtl(&entry.name, &entry.material);
                    let back = parse_mtl(&exported, Path::new("export.mtl"))
                        .map_err(|e| TestCaseError::fail(format!("{e}\n{exported}")))?;
                    prop_assert_eq!(&back[0].material, &entry.material);
                }
            }
            Err(error) => {
                let lines = text.lines().count().max(1);
                prop_assert!(error.line().is_some_and(|l| l <= lines), "{}", error);
            }
        }
    }

    #[test]
    fn a_preset_that_parses_reads_back_the_same(
        seed in prop::sample::select(vec![
            include_str!("../presets/lecture-scene.toml"),
            include_str!("../presets/gold.toml"),
        ]),
        edits in prop::collection::vec((any::<prop::sample::Index>(), prop::sample::select(vec![
            "", "0", "-1", "1e6", "513", "1e-6", "3e38", "nan", "[", "]", "\n", "=", "\"",
            "\n[[objects]]\nname = \"o\"\nmesh = { type = \"cube\", tessellation = 512 }\n",
        ])), 0..6),
    ) {
        // The seed with a few stretches replaced, as a fuzzer mutates it.
        let mut text = seed.to_owned();
        for (at, insert) in edits {
            let mut at = at.index(text.len() + 1);
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            let end = (at + insert.len().min(2)).min(text.len());
            let end = (end..=text.len()).find(|&e| text.is_char_boundary(e)).unwrap_or(text.len());
            text.replace_range(at..end, insert);
        }
        if let Ok(preset) = parse_preset_bytes(text.as_bytes(), Path::new("fuzz.toml")) {
            let written = to_toml(&preset).expect("serializes");
            let back = parse_preset_bytes(written.as_bytes(), Path::new("roundtrip.toml"))
                .map_err(|e| TestCaseError::fail(format!("{e}\n{written}")))?;
            prop_assert_eq!(back, preset);
        }
    }
}

#[test]
fn a_model_over_what_the_shapes_leave_fails_before_they_are_built() {
    // Six cubes and a sphere at 512 leave 79,104 triangles: fans of 79,104
    // and 79,105 triangles land on each side of the budget, and the one
    // over it is refused before the shapes' 20 million triangles are built.
    let folder = tempfile::tempdir().expect("temporary folder");
    let path = folder.path().join("model.obj");
    let mut objects: Vec<Object> = vec![MeshSource::Cube { tessellation: 512 }; 6]
        .into_iter()
        .chain([MeshSource::Sphere { tessellation: 512 }])
        .map(|mesh| Object {
            name: "shape".into(),
            mesh,
            transform: Default::default(),
            material: Default::default(),
        })
        .collect();
    objects.push(Object {
        name: "model".into(),
        mesh: MeshSource::obj(path.clone(), None),
        transform: Default::default(),
        material: Default::default(),
    });
    let scene = Scene {
        objects,
        ..Scene::default()
    };
    fs::write(
        &path,
        format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2{}\n", " 3".repeat(79_105)),
    )
    .expect("written");
    let error = SceneMeshes::build(&scene).expect_err("over the budget");
    assert!(
        error
            .to_string()
            .ends_with("more triangles than the 79104 left for this model by the scene's budget of 20000000 (procedural shapes and OBJ models together)"),
        "{error}"
    );
}
