//! Crease-angle normals on the shared models: fandisk's hard edges stay
//! sharp, the bunny stays smooth (issue 12 §1).

use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;
use shadelab::mesh::{Mesh, load_obj};

const MODELS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/models/");

fn model(name: &str) -> Mesh {
    let loaded = load_obj(&Path::new(MODELS).join(name)).expect("the shared model loads");
    assert!(!loaded.has_normals, "{name} has no normals of its own");
    loaded.mesh
}

/// The position of a vertex, as a key.
fn key(p: Vec3) -> [u32; 3] {
    (p + Vec3::ZERO).to_array().map(f32::to_bits)
}

/// An edge by its two end positions, sorted.
type Edge = ([u32; 3], [u32; 3]);

/// Every edge two faces share: (dihedral angle in degrees, the angles in
/// degrees between the two faces' vertex normals at its two ends).
fn edges(mesh: &Mesh) -> Vec<(f32, [f32; 2])> {
    // Each face along an edge, with the edge's two vertices in it.
    let mut by_edge: HashMap<Edge, Vec<(usize, [u32; 2])>> = HashMap::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let (ka, kb) = (
                key(mesh.positions[a as usize]),
                key(mesh.positions[b as usize]),
            );
            let (edge, ends) = if ka < kb {
                ((ka, kb), [a, b])
            } else {
                ((kb, ka), [b, a])
            };
            by_edge.entry(edge).or_default().push((t, ends));
        }
    }
    by_edge
        .values()
        .filter(|faces| faces.len() == 2)
        .map(|faces| {
            let [(t1, e1), (t2, e2)] = [faces[0], faces[1]];
            let n = |t: usize| mesh.face_normal(mesh.triangles[t]);
            let degrees = |u: Vec3, v: Vec3| u.dot(v).clamp(-1.0, 1.0).acos().to_degrees();
            let normal = |i: u32| mesh.normals[i as usize];
            (
                degrees(n(t1), n(t2)),
                [0, 1].map(|end| degrees(normal(e1[end]), normal(e2[end]))),
            )
        })
        .collect()
}

/// The angle in degrees between each vertex's normal in `mesh` and the
/// normal at the same place in `smooth` (the mesh smoothed everywhere).
fn departures(mesh: &Mesh, smooth: &Mesh) -> Vec<f32> {
    let by_place: HashMap<[u32; 3], Vec3> = smooth
        .positions
        .iter()
        .zip(&smooth.normals)
        .map(|(&p, &n)| (key(p), n))
        .collect();
    mesh.positions
        .iter()
        .zip(&mesh.normals)
        .map(|(&p, n)| {
            n.dot(by_place[&key(p)])
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees()
        })
        .collect()
}

#[test]
fn fandisk_keeps_its_sharp_edges_at_30_degrees_and_loses_them_at_180() {
    let fandisk = model("fandisk.obj");
    let all = edges(&fandisk);
    let sharp: Vec<[f32; 2]> = all
        .iter()
        .filter(|(d, _)| *d > 30.0)
        .map(|(_, ends)| *ends)
        .collect();
    // Its creases are 70° to 100°; at their ends, where a crease fades into
    // a smooth surface, the faces are joined round the vertex, so an end
    // may share one normal.
    let kept = sharp
        .iter()
        .filter(|ends| ends.iter().all(|&a| a > 20.0))
        .count();
    let smooth_most = all
        .iter()
        .filter(|(d, _)| *d <= 30.0)
        .flat_map(|(_, ends)| *ends)
        .fold(0.0f32, f32::max);
    println!(
        "fandisk: {} edges, {} over 30°, {kept} of them with normals over 20° apart at both \
         ends; across the smooth ones, at most {smooth_most:.3}° apart",
        all.len(),
        sharp.len()
    );
    assert_eq!(sharp.len(), 722);
    assert!(kept * 100 >= sharp.len() * 95, "{kept} of {}", sharp.len());
    assert!(smooth_most < 0.1, "shared normals across smooth edges");
    // At 180° nothing is sharp: one normal on both sides of every edge.
    let smooth = fandisk.with_crease_normals(180.0);
    let most = edges(&smooth)
        .iter()
        .flat_map(|(_, ends)| *ends)
        .fold(0.0f32, f32::max);
    assert!(most < 0.1, "{most}°");
    assert!(smooth.positions.len() < fandisk.positions.len());
}

/// How many of `mesh`'s vertices have a normal more than 5° from the one
/// smoothing everywhere gives, at `crease_deg`.
fn creased_vertices(mesh: &Mesh, crease_deg: f32) -> (usize, usize) {
    let departure = departures(
        &mesh.with_crease_normals(crease_deg),
        &mesh.with_crease_normals(180.0),
    );
    (
        departure.iter().filter(|&&d| d > 5.0).count(),
        departure.len(),
    )
}

#[test]
fn the_bunny_stays_mostly_smooth_at_30_degrees() {
    // The scan's noise (its base, the ear tips) has faces meeting at more
    // than 30°: there the default angle creases it. Measured: 2,039 of
    // 36,022 vertices at 30°, 122 at 60°; the coarse teapot and cow fare
    // worse at 30° (560 of 3,525 and 410 of 3,150) and as well at 60° (7
    // and 14), where fandisk's creases (70° to 100°) are still all sharp.
    let bunny = model("stanford-bunny.obj");
    let (creased, vertices) = creased_vertices(&bunny, 30.0);
    println!("bunny: {creased} of {vertices} vertices over 5° from smooth at 30°");
    assert!(creased * 100 < vertices * 6, "{creased} of {vertices}");
    let (creased, vertices) = creased_vertices(&bunny, 60.0);
    assert!(creased * 100 < vertices, "{creased} of {vertices} at 60°");
}

#[test]
fn a_scene_object_gets_the_normals_it_asks_for() {
    use shadelab::mesh::build_mesh;
    use shadelab::scene::{MeshSource, Normals};
    let source =
        |name: &str, part: Option<&str>, crease_deg: f32, recompute: bool| MeshSource::Obj {
            path: Path::new(MODELS).join(name),
            part: part.map(str::to_owned),
            normals: Normals {
                crease_deg,
                recompute,
            },
        };
    let built = |s: MeshSource| build_mesh(&s).expect("builds");
    // fandisk smoothed everywhere: its crease vertices are no longer split.
    let default = built(source("fandisk.obj", None, 30.0, false));
    assert_eq!(default, model("fandisk.obj"));
    let smooth = built(source("fandisk.obj", None, 180.0, false));
    assert!(smooth.positions.len() < default.positions.len());
    // Suzanne has normals of her own: the crease angle applies only when
    // they are recomputed.
    let own = built(source("suzanne.obj", None, 180.0, false));
    assert!(
        load_obj(&Path::new(MODELS).join("suzanne.obj"))
            .expect("loads")
            .has_normals
    );
    let recomputed = built(source("suzanne.obj", None, 180.0, true));
    assert_eq!(own.triangle_count(), recomputed.triangle_count());
    assert_ne!(own.normals, recomputed.normals);
    // A part is cut from the whole model's normals: the Cornell box's tall
    // block smoothed everywhere has its corners averaged, as in the whole.
    let box_obj = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/presets/cornell-box/cornell-box.obj"
    );
    let block = |crease| {
        build_mesh(&MeshSource::Obj {
            path: box_obj.into(),
            part: Some("tall_block".into()),
            normals: Normals {
                crease_deg: crease,
                recompute: false,
            },
        })
        .expect("the block builds")
    };
    let (sharp, round) = (block(30.0), block(180.0));
    assert_eq!(sharp.triangle_count(), round.triangle_count());
    assert!(
        sharp
            .corners()
            .all(|c| (c.normal - c.face_normal).length() < 1e-6)
    );
    assert!(
        round
            .corners()
            .any(|c| (c.normal - c.face_normal).length() > 0.1)
    );
}

/// The normals of a one-triangle OBJ whose corners all carry `vn n`.
fn file_normals(n: [f32; 3]) -> Vec<Vec3> {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("tri.obj");
    let text = format!(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn {:e} {:e} {:e}\nf 1//1 2//1 3//1\n",
        n[0], n[1], n[2]
    );
    std::fs::write(&path, text).expect("written");
    load_obj(&path).expect("the triangle loads").mesh.normals
}

proptest::proptest! {
    /// A file's normals come out unit and along their direction at every
    /// magnitude: `vn 2.7e-23 0 0` once gave a length of 0.72, since its
    /// squared length is subnormal in f32 (issue 17 §4).
    #[test]
    fn file_normals_are_unit_at_any_magnitude(
        direction in proptest::array::uniform3(-1.0f32..1.0),
        exponent in -44i32..38,
    ) {
        let n = Vec3::from(direction) * 10f32.powi(exponent);
        proptest::prop_assume!(n != Vec3::ZERO && n.is_finite());
        let wanted = n.as_dvec3().normalize();
        for normal in file_normals(n.to_array()) {
            let length = normal.length();
            proptest::prop_assert!((length - 1.0).abs() < 1e-6, "{n:?} -> {normal:?}, length {length}");
            proptest::prop_assert!(normal.as_dvec3().dot(wanted) > 1.0 - 1e-6, "{n:?} -> {normal:?}");
        }
    }
}

#[test]
fn the_reported_tiny_and_huge_normals_are_unit_and_zero_stays_zero() {
    for n in [[2.7e-23, 0.0, 0.0], [1e-30, 1e-30, 0.0], [3e38, -3e38, 0.0]] {
        for normal in file_normals(n) {
            assert!((normal.length() - 1.0).abs() < 1e-6, "{n:?} -> {normal:?}");
        }
    }
    // A zero normal has no direction: the face normal takes its place.
    let zero = file_normals([0.0; 3]);
    assert!(zero.iter().all(|n| *n == Vec3::ZERO), "{zero:?}");
}
