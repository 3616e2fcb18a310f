//! Radiosity keeps what a change leaves valid (issue 20's table): a light
//! or emission change is `E` and a back-substitution with the kept LU
//! factors, a reflectance change a new factorization on the kept F, a
//! geometry change everything; each gives the full solve's answer to 1e-9.

mod common;

use std::sync::Arc;

use glam::Vec3;
use shadelab::global::radiosity::{
    Reuse, Settings, Solved, Solver, solve_scene, solve_scene_after, surfaces,
};
use shadelab::jobs::Progress;
use shadelab::mesh::SceneMeshes;
use shadelab::scene::{MeshSource, Scene};

/// The lecture's scene with a coarser floor: a few hundred patches, quick,
/// and still lit through shadows and interreflection.
fn lecture() -> Scene {
    let mut scene = Scene::default();
    for object in &mut scene.objects {
        match &mut object.mesh {
            MeshSource::Plane { tessellation, .. } | MeshSource::Cube { tessellation } => {
                *tessellation = (*tessellation).min(6)
            }
            _ => {}
        }
    }
    scene
}

/// Patches of a three-hundredth of the scene's surface at most.
fn settings(scene: &Scene, solver: Solver) -> Settings {
    let meshes = SceneMeshes::build(scene).expect("meshes");
    let total: f64 = (surfaces(scene, &meshes).expect("surfaces").iter())
        .map(|s| {
            (s.corners[1] - s.corners[0])
                .cross(s.corners[2] - s.corners[0])
                .length()
                / 2.0
        })
        .sum();
    Settings {
        max_patch_area: Some(total / 300.0),
        solver,
        ..Settings::default()
    }
}

fn solve(scene: &Scene, time: f32, settings: Settings, previous: Option<&Solved>) -> Solved {
    let meshes = SceneMeshes::build(scene).expect("meshes");
    solve_scene_after(
        scene,
        &meshes,
        time,
        settings,
        previous,
        &Progress::default(),
    )
    .expect("solves")
    .expect("not cancelled")
}

fn full(scene: &Scene, time: f32, settings: Settings) -> Solved {
    let meshes = SceneMeshes::build(scene).expect("meshes");
    solve_scene(scene, &meshes, time, settings, &Progress::default())
        .expect("solves")
        .expect("not cancelled")
}

/// The largest difference per channel over the largest radiance.
fn relative_difference(a: &Solved, b: &Solved) -> f64 {
    assert_eq!(a.patches.len(), b.patches.len());
    let scale = (b.solution.radiance.iter())
        .map(|r| r.max_element())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    (a.solution.radiance.iter().zip(&b.solution.radiance))
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0, f64::max)
        / scale
}

/// Asserts that `kept`, a solve after a change, is the full solve of
/// `scene` at `time` to 1e-9 relative.
fn assert_full_solves_answer(
    kept: &Solved,
    (scene, time, settings): (&Scene, f32, Settings),
    what: &str,
) {
    let difference = relative_difference(kept, &full(scene, time, settings));
    assert!(difference <= 1e-9, "{what}: {difference:e}");
}

#[test]
fn a_delta_light_change_is_a_back_substitution_with_the_full_solves_answer() {
    let scene = lecture();
    let settings = settings(&scene, Solver::Lu);
    let first = full(&scene, 0.0, settings);
    assert_eq!(first.reuse, Reuse::Nothing);
    assert!(
        first.lu.is_some(),
        "the factors fit the budget and are kept"
    );
    let mut recolored = scene.clone();
    recolored.lights[0].color = Vec3::new(0.2, 0.9, 0.4);
    let mut attenuated = scene.clone();
    attenuated.lights[1].kl += 0.3;
    attenuated.lights[1].kq += 0.1;
    // The animation's time moves the orbiting lights.
    for (what, changed, time) in [
        ("the lights orbit on", &scene, 0.8),
        ("a light's color", &recolored, 0.0),
        ("a light's attenuation", &attenuated, 0.0),
    ] {
        let kept = solve(changed, time, settings, Some(&first));
        assert_eq!(kept.reuse, Reuse::Factorization, "{what}");
        assert!(Arc::ptr_eq(&kept.factors, &first.factors), "{what}: F kept");
        assert_full_solves_answer(&kept, (changed, time, settings), what);
        assert!(
            relative_difference(&kept, &first) > 1e-3,
            "{what}: the change shows"
        );
    }
}

#[test]
fn an_emission_change_is_a_back_substitution_too() {
    let scene = lecture();
    let settings = settings(&scene, Solver::Lu);
    let first = full(&scene, 0.0, settings);
    let mut glowing = scene.clone();
    glowing.objects[1].material.emissive = Vec3::new(0.3, 0.1, 0.0);
    let kept = solve(&glowing, 0.0, settings, Some(&first));
    assert_eq!(kept.reuse, Reuse::Factorization);
    assert_full_solves_answer(&kept, (&glowing, 0.0, settings), "emission");
}

#[test]
fn a_reflectance_change_keeps_f_and_factors_again() {
    let scene = lecture();
    let settings = settings(&scene, Solver::Lu);
    let first = full(&scene, 0.0, settings);
    let mut repainted = scene.clone();
    repainted.objects[0].material.diffuse = Vec3::new(0.1, 0.6, 0.2);
    let kept = solve(&repainted, 0.0, settings, Some(&first));
    assert_eq!(kept.reuse, Reuse::FormFactors);
    assert!(Arc::ptr_eq(&kept.factors, &first.factors));
    assert!(!Arc::ptr_eq(
        kept.lu.as_ref().expect("kept"),
        first.lu.as_ref().expect("kept")
    ));
    assert_full_solves_answer(&kept, (&repainted, 0.0, settings), "Kd");
}

#[test]
fn a_geometry_or_patch_change_solves_everything_again() {
    let scene = lecture();
    let settings = settings(&scene, Solver::Lu);
    let first = full(&scene, 0.0, settings);
    let mut moved = scene.clone();
    moved.objects[1].transform.translation += Vec3::new(0.25, 0.0, 0.0);
    // A quarter of the area: more patches.
    let finer = Settings {
        max_patch_area: settings.max_patch_area.map(|a| a * 0.25),
        ..settings
    };
    assert!(full(&scene, 0.0, finer).patches.len() > first.patches.len());
    for (what, scene, settings) in [
        ("the cube moved", &moved, settings),
        ("finer patches", &scene, finer),
    ] {
        let kept = solve(scene, 0.0, settings, Some(&first));
        assert_eq!(kept.reuse, Reuse::Nothing, "{what}");
        assert!(!Arc::ptr_eq(&kept.factors, &first.factors), "{what}");
        assert_full_solves_answer(&kept, (scene, 0.0, settings), what);
    }
}

/// Undo changes the scene back: what is kept is decided by the patches, so
/// the solution of the scene undone to is its full solve's.
#[test]
fn undo_gets_the_solution_of_the_scene_it_returns_to() {
    let scene = lecture();
    let settings = settings(&scene, Solver::Lu);
    let original = full(&scene, 0.0, settings);
    let mut repainted = scene.clone();
    repainted.objects[1].material.diffuse = Vec3::splat(0.9);
    let after_edit = solve(&repainted, 0.0, settings, Some(&original));
    let undone = solve(&scene, 0.0, settings, Some(&after_edit));
    assert_eq!(undone.reuse, Reuse::FormFactors);
    assert!(relative_difference(&undone, &original) <= 1e-9);
    let mut relit = scene.clone();
    relit.lights[0].color = Vec3::new(1.0, 0.0, 0.0);
    let after_light = solve(&relit, 0.0, settings, Some(&undone));
    let undone = solve(&scene, 0.0, settings, Some(&after_light));
    assert_eq!(undone.reuse, Reuse::Factorization);
    assert!(relative_difference(&undone, &original) <= 1e-9);
}

/// Gauss-Seidel after a small change of the light starts from the last
/// solution and needs fewer sweeps than from `E`, to the same answer (the
/// Cornell box, whose bright walls take a dozen sweeps from `E`).
#[test]
fn an_iterative_solve_starts_from_the_last_solution() {
    let scene = common::global::builtin("Cornell box");
    let settings = settings(&scene, Solver::GaussSeidel);
    let first = full(&scene, 0.0, settings);
    let mut brighter = scene.clone();
    for object in &mut brighter.objects {
        object.material.emissive *= 1.02;
    }
    let warm = solve(&brighter, 0.0, settings, Some(&first));
    assert_eq!(warm.reuse, Reuse::LastSolution);
    let cold = full(&brighter, 0.0, settings);
    let sweeps = |s: &Solved| s.solution.history.len();
    assert!(
        sweeps(&warm) < sweeps(&cold),
        "{} sweeps warm, {} cold",
        sweeps(&warm),
        sweeps(&cold)
    );
    let exact = full(
        &brighter,
        0.0,
        Settings {
            solver: Solver::Lu,
            ..settings
        },
    );
    assert!(relative_difference(&warm, &exact) < 1e-3);
    assert!(warm.lu.is_none(), "an iterative solve keeps no factors");
}

/// Past the factors' budget only F is kept, and a light change is solved
/// by Gauss-Seidel from the last solution, to the solver's tolerance.
#[test]
fn past_the_budget_a_light_change_sweeps_from_the_last_solution() {
    let scene = lecture();
    let settings = Settings {
        kept_factor_bytes: 0,
        ..settings(&scene, Solver::Lu)
    };
    let first = full(&scene, 0.0, settings);
    assert!(first.lu.is_none(), "no factors kept past the budget");
    let kept = solve(&scene, 0.8, settings, Some(&first));
    assert_eq!(kept.reuse, Reuse::LastSolution);
    assert!(Arc::ptr_eq(&kept.factors, &first.factors));
    let difference = relative_difference(&kept, &full(&scene, 0.8, settings));
    assert!(difference < 1e-3, "{difference:e}");
}

#[test]
fn what_is_kept_is_counted() {
    let scene = lecture();
    let solved = full(&scene, 0.0, settings(&scene, Solver::Lu));
    let n = solved.patches.len();
    let (f, lu) = solved.kept_bytes();
    assert_eq!(f, 4 * n * n, "F in f32");
    // One factorization per class of channels that agree on every patch.
    let same =
        |c: usize, d: usize| (solved.patches.iter()).all(|p| p.reflectance[c] == p.reflectance[d]);
    let groups = (0..3).filter(|&c| (0..c).all(|d| !same(c, d))).count();
    assert_eq!(
        lu,
        groups * 8 * n * n,
        "{groups} factorizations of {n}² f64"
    );
}
