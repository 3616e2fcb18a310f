//! Every scene that validates builds its meshes, without a panic: the
//! procedural shapes over their whole parameter ranges, with the edges of
//! each allowed range and the values just past them weighted in, and scenes
//! of many objects against the triangle budget.

use proptest::prelude::*;
use shadelab::mesh::{SceneMeshes, build_mesh};
use shadelab::scene::validate::{MAX_SCENE_TRIANGLES, procedural_triangles};
use shadelab::scene::{MeshSource, Object, Scene};

/// The edges of the allowed sizes and radii, values past them, and the
/// ones that crashed the builders (issue 11).
const EDGES: [f32; 12] = [
    1e-3,
    1e6,
    1e-6,
    1e-20,
    1e-21,
    3e38,
    1e38,
    f32::MAX,
    f32::MIN_POSITIVE,
    0.0,
    1.0,
    0.35,
];

/// Any f32 (over bit patterns: every binade, NaN and negatives too), an
/// edge, or a neighbour of an edge.
fn size() -> impl Strategy<Value = f32> + Clone {
    prop_oneof![
        any::<u32>().prop_map(f32::from_bits),
        prop::sample::select(EDGES.to_vec()),
        prop::sample::select(EDGES.to_vec()).prop_map(f32::next_up),
        prop::sample::select(EDGES.to_vec()).prop_map(f32::next_down),
    ]
}

/// A torus tube: any size, or one at the edges set by the major radius.
fn minor_for(major: f32) -> impl Strategy<Value = f32> {
    let edges = [major / 1e3, major, 1e-3]
        .map(|edge| prop::sample::select(vec![edge, edge.next_up(), edge.next_down()]));
    prop_oneof![size(), edges[0].clone(), edges[1].clone(), edges[2].clone()]
}

/// Tessellations from below each shape's minimum to past the maximum; the
/// finest ones rarer, as they cost millions of triangles.
fn tessellation() -> impl Strategy<Value = u32> + Clone {
    prop_oneof![8 => 0..=12u32, 1 => 508..=513u32]
}

fn mesh() -> impl Strategy<Value = MeshSource> {
    prop_oneof![
        tessellation().prop_map(|tessellation| MeshSource::Cube { tessellation }),
        (size(), tessellation())
            .prop_map(|(size, tessellation)| MeshSource::Plane { size, tessellation }),
        tessellation().prop_map(|tessellation| MeshSource::Sphere { tessellation }),
        (
            size().prop_flat_map(|major| (Just(major), minor_for(major))),
            tessellation()
        )
            .prop_map(
                |((major_radius, minor_radius), tessellation)| MeshSource::Torus {
                    major_radius,
                    minor_radius,
                    tessellation,
                }
            ),
    ]
}

fn scene_with(meshes: impl IntoIterator<Item = MeshSource>) -> Scene {
    let objects = meshes
        .into_iter()
        .enumerate()
        .map(|(i, mesh)| Object {
            name: format!("object {i}"),
            mesh,
            transform: Default::default(),
            material: Default::default(),
        })
        .collect();
    Scene {
        objects,
        ..Scene::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(512)
    })]

    #[test]
    fn every_shape_that_validates_builds(source in mesh()) {
        let scene = scene_with([source.clone()]);
        if scene.validate().is_ok() {
            let meshes = SceneMeshes::build(&scene)
                .map_err(|e| TestCaseError::fail(format!("{source:?}: {e}")))?;
            let built = meshes.0[0].triangle_count() as u64;
            prop_assert!(built > 0);
            // The count validation budgets with bounds what is built.
            prop_assert!(built <= procedural_triangles(&source).unwrap_or(0), "{source:?}");
        } else if source_tessellation(&source) <= 513 {
            // Refused shapes are not built by the program; building one
            // anyway is an error or a mesh, never a panic.
            let _ = build_mesh(&source);
        }
    }

    #[test]
    fn a_scene_validates_only_within_the_triangle_budget(
        tessellations in prop::collection::vec(prop_oneof![1..=512u32, 500..=512u32], 1..=12),
    ) {
        let scene = scene_with(tessellations.iter().map(|&tessellation| MeshSource::Cube { tessellation }));
        let total: u64 = scene.objects.iter().filter_map(|o| procedural_triangles(&o.mesh)).sum();
        let result = scene.validate();
        prop_assert_eq!(result.is_ok(), total <= MAX_SCENE_TRIANGLES, "{:?}", result);
        if let Err(error) = result {
            prop_assert!(error.field.ends_with(".mesh.tessellation"), "{}", error);
            prop_assert!(error.rule.contains("over its budget of 20000000"), "{}", error);
            // Refused before anything is built.
            prop_assert!(SceneMeshes::build(&scene).is_err());
        }
    }
}

fn source_tessellation(source: &MeshSource) -> u32 {
    match *source {
        MeshSource::Cube { tessellation }
        | MeshSource::Plane { tessellation, .. }
        | MeshSource::Sphere { tessellation }
        | MeshSource::Torus { tessellation, .. } => tessellation,
        MeshSource::Obj { .. } => 0,
    }
}

#[test]
fn the_shapes_that_crashed_the_builder_are_refused() {
    let cases = [
        (
            MeshSource::Plane {
                size: 1e-6,
                tessellation: 1,
            },
            "objects[0].mesh.size",
        ),
        (
            MeshSource::Torus {
                major_radius: 1e-20,
                minor_radius: 1e-21,
                tessellation: 3,
            },
            "objects[0].mesh.major_radius",
        ),
        (
            MeshSource::Torus {
                major_radius: 3e38,
                minor_radius: 1e38,
                tessellation: 3,
            },
            "objects[0].mesh.major_radius",
        ),
    ];
    for (source, field) in cases {
        let error = scene_with([source.clone()])
            .validate()
            .expect_err("refused");
        assert_eq!(error.field, field, "{source:?}");
    }
}
