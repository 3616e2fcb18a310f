//! The Cornell box with spheres (presets/cornell-box-spheres.toml) against
//! what geometry says: the mirror sphere shows the red wall where a ray
//! reflected off the true sphere meets the red wall, and the green wall
//! where it meets the green wall.

use std::path::Path;

use glam::DVec3;
use shadelab::geometry::PixelRays;
use shadelab::global::pathtrace::{self, Settings};
use shadelab::jobs::Progress;
use shadelab::mesh::SceneMeshes;
use shadelab::scene::Scene;
use shadelab::scene::preset::{Preset, load_preset};

/// The box's inside, from the preset: x from the green wall (0) to the red
/// wall, y from the floor to the ceiling, z from the open front to the back.
const BOX_MAX: DVec3 = DVec3::new(0.556, 0.5488, 0.5592);
const MIRROR_CENTER: DVec3 = DVec3::new(0.4085, 0.0936, 0.2925);
const GLASS_CENTER: DVec3 = DVec3::new(0.1475, 0.0936, 0.1167);
const RADIUS: f64 = 0.0936;

fn spheres_scene() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("presets/cornell-box-spheres.toml");
    match load_preset(&path) {
        Ok(Preset::Scene(scene)) => scene,
        other => panic!("{}: {other:?}", path.display()),
    }
}

/// The nearer `t > 0` where the ray meets the sphere, if it does.
fn sphere_hit(center: DVec3, radius: f64, origin: DVec3, dir: DVec3) -> Option<f64> {
    let oc = origin - center;
    let b = oc.dot(dir);
    let disc = b * b - (oc.length_squared() - radius * radius);
    (disc >= 0.0).then(|| -b - disc.sqrt()).filter(|&t| t > 0.0)
}

#[derive(Debug, PartialEq)]
enum Wall {
    Red,
    Green,
}

/// Which side wall a ray from inside the box leaves through, if it is one
/// of the two colored walls, well inside it (`margin` from its edges),
/// without passing near the glass sphere.
fn side_wall(origin: DVec3, dir: DVec3, margin: f64) -> Option<Wall> {
    // The exit through each face of the box; the nearest is the one left by.
    let exits = (0..3).flat_map(|axis| {
        let (o, d) = (origin[axis], dir[axis]);
        [0.0, BOX_MAX[axis]]
            .into_iter()
            .map(move |plane| ((plane - o) / d, axis, plane))
    });
    let (t, axis, plane) = exits
        .filter(|(t, _, _)| *t > 1e-9)
        .min_by(|a, b| a.0.total_cmp(&b.0))?;
    let p = origin + t * dir;
    let inside = (0..3)
        .filter(|&a| a != axis)
        .all(|a| p[a] > margin && p[a] < BOX_MAX[a] - margin);
    let clear = sphere_hit(GLASS_CENTER, 1.3 * RADIUS, origin, dir).is_none_or(|s| s > t);
    match (axis, plane > 0.0) {
        (0, true) if inside && clear => Some(Wall::Red),
        (0, false) if inside && clear => Some(Wall::Green),
        _ => None,
    }
}

#[test]
fn the_mirror_sphere_shows_the_red_wall_where_geometry_says() {
    let scene = spheres_scene();
    let meshes = SceneMeshes::build(&scene).expect("meshes");
    let size = (96, 96);
    let settings = Settings {
        samples: 48,
        seed: 7,
        ..Settings::default()
    };
    let image = pathtrace::render(&scene, &meshes, 0.0, settings, size, &Progress::default())
        .expect("path trace")
        .expect("not cancelled");
    let rays = PixelRays::new(&scene.camera, size.0, size.1);
    let (mut red, mut green) = (Vec::new(), Vec::new());
    // The wall the mirror shows at a point of the image, if geometry says.
    let wall_at = |px: f64, py: f64| {
        let (origin, dir) = rays.ray_through(px, py);
        let dir = dir.normalize();
        // Well inside the tessellated sphere's outline, off grazing
        // angles, where its interpolated normals are near the true ones.
        sphere_hit(MIRROR_CENTER, 0.85 * RADIUS, origin, dir)?;
        let t = sphere_hit(MIRROR_CENTER, RADIUS, origin, dir).expect("inside the outline");
        let p = origin + t * dir;
        let n = (p - MIRROR_CENTER) / RADIUS;
        side_wall(p, dir - 2.0 * dir.dot(n) * n, 0.04)
    };
    for y in 0..size.1 {
        for x in 0..size.0 {
            // The path tracer's samples spread over the pixel: its center
            // and its four corners must all show the wall.
            let (cx, cy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
            let wall = wall_at(cx, cy);
            let corners = [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)];
            if corners
                .iter()
                .any(|(dx, dy)| wall_at(cx + dx, cy + dy) != wall)
            {
                continue;
            }
            let pixel = image.pixels[(y * size.0 + x) as usize];
            match wall {
                Some(Wall::Red) => red.push(((x, y), pixel)),
                Some(Wall::Green) => green.push(((x, y), pixel)),
                None => {}
            }
        }
    }
    println!(
        "{} pixels see the red wall, {} the green",
        red.len(),
        green.len()
    );
    assert!(
        red.len() >= 20 && green.len() >= 5,
        "{} pixels see the red wall, {} the green",
        red.len(),
        green.len()
    );
    // The red wall's albedo is (0.63, 0.065, 0.05), the green's (0.14,
    // 0.45, 0.091): what the mirror shows of each keeps its hue.
    for ((x, y), c) in &red {
        assert!(
            c.x > 3.0 * c.y && c.x > 3.0 * c.z && c.x > 0.01,
            "({x}, {y}): {c}"
        );
    }
    for ((x, y), c) in &green {
        assert!(
            c.y > 1.5 * c.x && c.y > 1.5 * c.z && c.y > 0.005,
            "({x}, {y}): {c}"
        );
    }
}
