//! Radiosity against physics (SPEC.md 8.2, 8.6): analytic form factors,
//! the furnace, reciprocity and closed-box row sums, the four solvers
//! against each other, and the delta lights' direct term against the local
//! model's diffuse term.

use glam::{DVec3, Vec3};
use shadelab::global::radiosity::{
    self, FormFactorOptions, FormFactors, Patch, Solver, Surface, add_direct_light, caster,
    form_factors, patches, solve,
};
use shadelab::jobs::Progress;
use shadelab::scene::{Light, Material, MeshSource, Object, Scene, Transform};

/// A quad `a b c d` (counter-clockwise seen from its front) as two triangles.
fn quad(corners: [DVec3; 4], reflectance: f64, emission: f64) -> Vec<Surface> {
    let [a, b, c, d] = corners;
    [[a, b, c], [a, c, d]]
        .into_iter()
        .map(|corners| Surface {
            corners,
            reflectance: DVec3::splat(reflectance),
            emission: DVec3::splat(emission),
            object: 0,
        })
        .collect()
}

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

/// The six faces of the box `[0, 1]³` seen from inside.
fn inward_box(reflectance: f64, emission: f64) -> Vec<Surface> {
    let faces = [
        [v(0., 0., 0.), v(0., 0., 1.), v(1., 0., 1.), v(1., 0., 0.)], // floor, +Y
        [v(0., 1., 0.), v(1., 1., 0.), v(1., 1., 1.), v(0., 1., 1.)], // ceiling, -Y
        [v(0., 0., 0.), v(0., 1., 0.), v(0., 1., 1.), v(0., 0., 1.)], // x = 0, +X
        [v(1., 0., 0.), v(1., 0., 1.), v(1., 1., 1.), v(1., 1., 0.)], // x = 1, -X
        [v(0., 0., 0.), v(1., 0., 0.), v(1., 1., 0.), v(0., 1., 0.)], // z = 0, +Z
        [v(0., 0., 1.), v(0., 1., 1.), v(1., 1., 1.), v(1., 0., 1.)], // z = 1, -Z
    ];
    faces
        .into_iter()
        .flat_map(|f| quad(f, reflectance, emission))
        .collect()
}

/// An axis-aligned block seen from outside.
fn block(min: DVec3, max: DVec3, reflectance: f64) -> Vec<Surface> {
    let (a, b) = (min, max);
    let faces = [
        [
            v(a.x, b.y, a.z),
            v(a.x, b.y, b.z),
            v(b.x, b.y, b.z),
            v(b.x, b.y, a.z),
        ], // top, +Y
        [
            v(a.x, a.y, a.z),
            v(b.x, a.y, a.z),
            v(b.x, a.y, b.z),
            v(a.x, a.y, b.z),
        ], // bottom, -Y
        [
            v(a.x, a.y, a.z),
            v(a.x, a.y, b.z),
            v(a.x, b.y, b.z),
            v(a.x, b.y, a.z),
        ], // -X
        [
            v(b.x, a.y, a.z),
            v(b.x, b.y, a.z),
            v(b.x, b.y, b.z),
            v(b.x, a.y, b.z),
        ], // +X
        [
            v(a.x, a.y, a.z),
            v(a.x, b.y, a.z),
            v(b.x, b.y, a.z),
            v(b.x, a.y, a.z),
        ], // -Z
        [
            v(a.x, a.y, b.z),
            v(b.x, a.y, b.z),
            v(b.x, b.y, b.z),
            v(a.x, b.y, b.z),
        ], // +Z
    ];
    faces
        .into_iter()
        .flat_map(|f| quad(f, reflectance, 0.0))
        .collect()
}

fn factors(patches: &[Patch], options: FormFactorOptions) -> FormFactors {
    form_factors(patches, &caster(patches), options, &Progress::default())
}

/// The form factor from the patches cut from `from` to those cut from `to`.
fn group_factor(patches: &[Patch], f: &FormFactors, from: &[usize], to: &[usize]) -> f64 {
    let area: f64 = patches
        .iter()
        .filter(|p| from.contains(&p.surface))
        .map(|p| p.area)
        .sum();
    let mut sum = 0.0;
    for (i, pi) in patches.iter().enumerate() {
        if !from.contains(&pi.surface) {
            continue;
        }
        for (j, pj) in patches.iter().enumerate() {
            if to.contains(&pj.surface) {
                sum += pi.area * f.get(i, j);
            }
        }
    }
    sum / area
}

const FINE: FormFactorOptions = FormFactorOptions {
    point_levels: 2,
    visibility_rays: 1,
};

/// The form factor from the unit floor square (facing +Y) to `other`.
fn from_the_unit_floor_square_to(other: [DVec3; 4]) -> f64 {
    let mut surfaces = quad(
        [v(0., 0., 0.), v(0., 0., 1.), v(1., 0., 1.), v(1., 0., 0.)],
        0.5,
        0.,
    );
    surfaces.extend(quad(other, 0.5, 0.));
    let patches = patches(&surfaces, 0.5).expect("patches");
    let f = factors(&patches, FINE);
    group_factor(&patches, &f, &[0, 1], &[2, 3])
}

#[test]
fn two_parallel_unit_squares_at_distance_one_have_the_analytic_factor() {
    let factor =
        from_the_unit_floor_square_to([v(0., 1., 0.), v(1., 1., 0.), v(1., 1., 1.), v(0., 1., 1.)]);
    // Howell's catalogue, C-11: 0.19982 for unit squares one apart.
    println!("parallel squares: F = {factor:.5} (analytic 0.19982)");
    assert!((factor - 0.19982).abs() < 0.01 * 0.19982, "{factor}");
}

#[test]
fn two_perpendicular_unit_squares_sharing_an_edge_have_the_analytic_factor() {
    let factor =
        from_the_unit_floor_square_to([v(0., 0., 0.), v(0., 1., 0.), v(0., 1., 1.), v(0., 0., 1.)]);
    // Howell's catalogue, C-14: 0.20004.
    println!("perpendicular squares: F = {factor:.5} (analytic 0.20004)");
    assert!((factor - 0.20004).abs() < 0.01 * 0.20004, "{factor}");
}

#[test]
fn the_furnace_gives_le_over_one_minus_rho_with_every_solver() {
    let patches = patches(&inward_box(0.5, 1.0), 0.05).expect("patches");
    let f = factors(&patches, FormFactorOptions::default());
    for solver in Solver::ALL {
        let solution = solve(&patches, &f, solver, 1e-7, 500, &Progress::default());
        let worst = solution
            .radiance
            .iter()
            .map(|b| (b - DVec3::splat(2.0)).abs().max_element())
            .fold(0.0, f64::max);
        println!(
            "furnace, {solver:?}: |B - 2| <= {worst:.2e} over {} patches",
            patches.len()
        );
        assert!(worst < 0.02, "{solver:?}: B = 2 within 1 %, off by {worst}");
    }
}

/// A box open on one side with a block inside: occlusion everywhere.
fn cornell_like() -> Vec<Surface> {
    let mut surfaces = inward_box(0.6, 0.0);
    // The z = 0 wall is the open front: keep floor, ceiling, three walls.
    surfaces.retain(|s| !s.corners.iter().all(|c| c.z == 0.0));
    for s in surfaces.iter_mut() {
        if s.corners.iter().all(|c| c.x == 0.0) {
            s.reflectance = DVec3::new(0.63, 0.06, 0.04);
        }
        if s.corners.iter().all(|c| c.x == 1.0) {
            s.reflectance = DVec3::new(0.14, 0.45, 0.09);
        }
    }
    // The light: a small quad just under the ceiling, facing down.
    surfaces.extend(quad(
        [
            v(0.4, 0.99, 0.4),
            v(0.6, 0.99, 0.4),
            v(0.6, 0.99, 0.6),
            v(0.4, 0.99, 0.6),
        ],
        0.78,
        10.0,
    ));
    surfaces.extend(block(v(0.2, 0.0, 0.3), v(0.5, 0.35, 0.6), 0.7));
    surfaces
}

#[test]
fn reciprocity_and_closed_box_row_sums_hold_within_the_estimators_error() {
    // The block floats: one standing on the floor would hide the patches
    // under it, whose rows are rightly 0.
    let mut surfaces = inward_box(0.5, 0.0);
    surfaces.extend(block(v(0.3, 0.1, 0.3), v(0.7, 0.5, 0.7), 0.5));
    let patches = patches(&surfaces, 0.04).expect("patches");
    let options = FormFactorOptions {
        point_levels: 2,
        visibility_rays: 4,
    };
    let f = factors(&patches, options);
    let (mut mismatch, mut total) = (0.0, 0.0);
    for i in 0..patches.len() {
        for j in 0..i {
            let (ij, ji) = (patches[i].area * f.get(i, j), patches[j].area * f.get(j, i));
            mismatch += (ij - ji).abs();
            total += ij + ji;
        }
    }
    let reciprocity = mismatch / total;
    let row_error = (0..patches.len())
        .map(|i| (f.row(i).iter().map(|&x| f64::from(x)).sum::<f64>() - 1.0).abs())
        .sum::<f64>()
        / patches.len() as f64;
    println!(
        "{} patches: Σ|A_i F_ij - A_j F_ji| / Σ A_i F_ij = {reciprocity:.4}; mean |Σ_j F_ij - 1| = {row_error:.4}",
        patches.len()
    );
    // Measured: 0.5 % and 0.1 % (src/global/radiosity.rs states them).
    assert!(reciprocity < 0.02, "reciprocity off by {reciprocity}");
    assert!(
        row_error < 0.01,
        "a closed box's rows sum to 1: off by {row_error}"
    );
}

#[test]
fn the_four_solvers_agree_and_the_iterative_ones_converge_as_they_should() {
    let patches = {
        let mut p = patches(&cornell_like(), 0.02).expect("patches");
        let visibility = caster(&p);
        add_direct_light(&mut p, &visibility, &Scene::default(), 0.0);
        p
    };
    let f = factors(&patches, FormFactorOptions::default());
    let direct = solve(&patches, &f, Solver::Lu, 1e-9, 1, &Progress::default());
    let scale = direct
        .radiance
        .iter()
        .map(|b| b.max_element())
        .fold(0.0, f64::max);
    let mut iterations = std::collections::HashMap::new();
    for solver in [Solver::Jacobi, Solver::GaussSeidel, Solver::Progressive] {
        let solution = solve(&patches, &f, solver, 1e-7, 2000, &Progress::default());
        let last = solution.history.last().expect("a history");
        assert!(last.residual <= 1e-7, "{solver:?} converged: {last:?}");
        let worst = solution
            .radiance
            .iter()
            .zip(&direct.radiance)
            .map(|(a, b)| (a - b).abs().max_element())
            .fold(0.0, f64::max)
            / scale;
        println!(
            "{solver:?}: {} sweeps to residual {:.1e}, {:.3} s; differs from LU by {worst:.1e}",
            last.iteration, last.residual, last.seconds
        );
        assert!(
            worst < 1e-4,
            "{solver:?} agrees with LU within 1e-4: {worst}"
        );
        iterations.insert(solver, last.iteration);
        if matches!(solver, Solver::Jacobi | Solver::GaussSeidel) {
            for pair in solution.history.windows(2) {
                assert!(
                    pair[1].residual <= pair[0].residual,
                    "{solver:?}'s residual falls monotonically: {pair:?}"
                );
            }
        }
    }
    assert!(
        iterations[&Solver::GaussSeidel] < iterations[&Solver::Jacobi],
        "Gauss-Seidel needs fewer sweeps than Jacobi: {iterations:?}"
    );
    assert!(
        direct.history[0].residual < 1e-9,
        "LU solves the system: {:?}",
        direct.history
    );
}

#[test]
fn delta_lights_alone_give_the_local_diffuse_term_at_each_centroid_and_shadows() {
    let floor = Object {
        name: "floor".into(),
        mesh: MeshSource::Plane {
            size: 4.0,
            tessellation: 4,
        },
        transform: Transform::default(),
        material: Material {
            diffuse: Vec3::new(0.5, 0.4, 0.3),
            ..Material::default()
        },
    };
    let blocker = Object {
        name: "blocker".into(),
        mesh: MeshSource::Cube { tessellation: 1 },
        transform: Transform::at(Vec3::new(1.0, 1.0, 1.0)),
        material: Material {
            diffuse: Vec3::ZERO,
            ..Material::default()
        },
    };
    let mut light = Light::point(Vec3::new(1.0, 3.0, 1.0), Vec3::new(1.0, 0.9, 0.8));
    light.kl = 0.1;
    light.kq = 0.05;
    let scene = Scene {
        objects: vec![floor, blocker],
        lights: vec![light],
        ..Scene::default()
    };
    let meshes = shadelab::mesh::SceneMeshes::build(&scene).expect("meshes");
    let surfaces = radiosity::surfaces(&scene, &meshes).expect("surfaces");
    let mut patches = patches(&surfaces, 1.0).expect("patches");
    let visibility = caster(&patches);
    add_direct_light(&mut patches, &visibility, &scene, 0.0);
    let lights: Vec<_> = scene
        .lights
        .iter()
        .filter_map(|l| shadelab::shading::ShadingLight::from_light(l, 0.0))
        .collect();
    let (mut lit, mut shadowed) = (0, 0);
    for patch in patches
        .iter()
        .filter(|p| p.normal.y > 0.999 && p.centroid.y.abs() < 1e-9)
    {
        let material =
            shadelab::shading::ShadingMaterial::at(&scene.objects[0].material, DVec3::ONE);
        let terms = shadelab::shading::shade(
            patch.centroid,
            Some(patch.normal),
            scene.camera.eye().as_dvec3(),
            &material,
            &lights,
            scene.specular_model,
        );
        // In the block's shadow: the segment to the light crosses [0.5, 1.5]³.
        let under = segment_meets_box(
            patch.centroid,
            DVec3::new(1.0, 3.0, 1.0),
            DVec3::splat(0.5),
            DVec3::splat(1.5),
        );
        if under {
            assert_eq!(
                patch.emission,
                DVec3::ZERO,
                "in shadow at {}",
                patch.centroid
            );
            shadowed += 1;
        } else {
            let difference = (patch.emission - terms.diffuse).abs().max_element();
            assert!(
                difference < 1e-9,
                "at {}: {} against {}",
                patch.centroid,
                patch.emission,
                terms.diffuse
            );
            lit += 1;
        }
    }
    assert!(
        lit > 10 && shadowed > 0,
        "{lit} lit, {shadowed} shadowed floor patches"
    );
}

/// Whether the segment `a b` passes through the box `[min, max]` (slabs).
fn segment_meets_box(a: DVec3, b: DVec3, min: DVec3, max: DVec3) -> bool {
    let d = b - a;
    let (mut enter, mut leave) = (0.0f64, 1.0f64);
    for k in 0..3 {
        if d[k].abs() < 1e-12 {
            if a[k] < min[k] || a[k] > max[k] {
                return false;
            }
            continue;
        }
        let (t0, t1) = ((min[k] - a[k]) / d[k], (max[k] - a[k]) / d[k]);
        enter = enter.max(t0.min(t1));
        leave = leave.min(t0.max(t1));
    }
    enter <= leave
}

#[test]
fn a_material_that_reflects_more_than_it_receives_is_said_in_words_and_bounded() {
    let mut scene = Scene::default();
    let cube = shadelab::scene::subject::SUBJECT;
    scene.objects[cube].material.diffuse = Vec3::new(1.5, 0.5, 0.5);
    let warnings = radiosity::energy_warnings(&scene);
    // SPEC.md 8.1's rule (Kd + Ks = 2.4 in r), then radiosity's own bound.
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings[0].contains("Kd + Ks + Km + Kt = (2.4, 1.4, 1.4)"));
    assert!(warnings[1].contains(&scene.objects[cube].name) && warnings[1].contains("1.5"));
    let meshes = shadelab::mesh::SceneMeshes::build(&scene).expect("meshes");
    let surfaces = radiosity::surfaces(&scene, &meshes).expect("surfaces");
    assert!(
        surfaces
            .iter()
            .all(|s| s.reflectance.max_element() <= radiosity::MAX_REFLECTANCE)
    );
    // The lecture's cube breaks SPEC.md 8.1's rule (Kd + Ks = 1.8 in r), not radiosity's bound.
    let warnings = radiosity::energy_warnings(&Scene::default());
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(!warnings[0].contains("radiosity uses"), "{warnings:?}");
}

/// `shadelab bench`'s radiosity section at `--quick`'s counts: each count
/// near its aim, every solver at the tolerance, the matrix's size, and the
/// image's error shrinking towards the finest count, the reference.
#[test]
fn the_bench_sweeps_the_cornell_box_from_coarse_to_the_reference() {
    use shadelab::bench::radiosity as bench;
    let (scene, meshes) = shadelab::bench::rays::cornell_box().expect("the Cornell box");
    let cases = bench::sweep(&scene, &meshes, &bench::QUICK_PATCH_COUNTS, 48).expect("a sweep");
    assert_eq!(cases.len(), bench::QUICK_PATCH_COUNTS.len());
    for (case, aim) in cases.iter().zip(bench::QUICK_PATCH_COUNTS) {
        let run = &case.run;
        println!("{run:?} {:?}", case.error);
        assert!(
            run.patches * 2 > aim && run.patches < aim * 2,
            "{} patches for {aim}",
            run.patches
        );
        assert_eq!(run.matrix_bytes, (run.patches * run.patches * 4) as u64);
        assert!(run.visibility_rays > 0 && run.shadow_rays_per_second > 0.0);
        for solver in &run.solvers {
            assert!(
                solver.seconds.is_some_and(|s| s >= 0.0),
                "{solver:?} reached {}",
                bench::TOLERANCE
            );
        }
    }
    let errors: Vec<f64> = cases.iter().map(|c| c.error.rmse).collect();
    assert_eq!(errors[2], 0.0, "the finest is the reference");
    assert!(
        errors[0] > errors[1] && errors[1] > 0.0,
        "finer patches come closer: {errors:?}"
    );
    let csv = bench::csv(&cases);
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 1 + cases.len());
    let columns = rows[0].split(',').count();
    assert!(
        rows.iter().all(|r| r.split(',').count() == columns),
        "{csv}"
    );
}
