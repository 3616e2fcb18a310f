//! What the user sees: the editor's final composited frame (egui_kittest's
//! wgpu renderer on lavapipe), checked for each visual teaching feature
//! against the viewport's own image underneath it.

mod common;

use common::editor_sized;

/// Smaller than the default, and a viewport of another shape.
const WINDOW: egui::Vec2 = egui::vec2(1024.0, 700.0);

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use glam::Vec3;
use shadelab::app::{Compare, EditorApp, HEATMAP_SCALE};
use shadelab::scene::{Scene, ShadingMode};

/// Steps until every overlay that is on shows the current scene's image
/// (they are computed in the background).
fn wait_for_overlays(harness: &mut Harness<'_, EditorApp>) {
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        harness.step();
        if harness.state_mut().overlays_current() {
            break;
        }
        assert!(Instant::now() < deadline, "the overlays never finished");
        std::thread::sleep(Duration::from_millis(20));
    }
    harness.run();
}

/// The composited window and where the viewport lies in it, in pixels.
struct Frame {
    image: image::RgbaImage,
    viewport: egui::Rect,
}

fn frame(harness: &mut Harness<'_, EditorApp>) -> Frame {
    let viewport = harness.get_by_label("Viewport").rect();
    Frame {
        image: harness.render().expect("the window renders"),
        viewport,
    }
}

impl Frame {
    /// The window's pixel over pixel `(x, y)` of the viewport's image.
    fn over(&self, x: u32, y: u32) -> [u8; 4] {
        let (x0, y0) = (
            self.viewport.min.x.round() as u32,
            self.viewport.min.y.round() as u32,
        );
        self.image.get_pixel(x0 + x, y0 + y).0
    }

    fn at(&self, p: egui::Pos2) -> [u8; 4] {
        self.image
            .get_pixel(p.x.round() as u32, p.y.round() as u32)
            .0
    }
}

fn channel_difference(a: [u8; 4], b: [u8; 4]) -> u8 {
    (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap_or(0)
}

/// The lecture's scene with a light of color 20: the floor burns white.
fn saturating_scene() -> Scene {
    let mut scene = Scene::default();
    scene.lights[0].color = Vec3::splat(20.0);
    scene
}

#[test]
fn the_diagnostics_overlay_tints_the_saturated_pixels_of_the_window() {
    let mut harness = editor_sized(saturating_scene(), WINDOW);
    let raw = harness.state().viewport_image().expect("rendered");
    let off = frame(&mut harness);
    harness.state_mut().shared.show_diagnostics = true;
    wait_for_overlays(&mut harness);
    let on = frame(&mut harness);
    let white: Vec<(u32, u32)> = raw
        .enumerate_pixels()
        .filter(|(x, y, p)| {
            p.0[..3] == [255, 255, 255]
                && *x > 2
                && *y > 2
                && x + 2 < raw.width()
                && y + 2 < raw.height()
        })
        .map(|(x, y, _)| (x, y))
        .collect();
    assert!(
        white.len() > 2000,
        "the light saturates the floor ({})",
        white.len()
    );
    let plain = white
        .iter()
        .filter(|&&(x, y)| off.over(x, y)[..3] == [255, 255, 255])
        .count();
    assert!(
        plain * 10 >= white.len() * 9,
        "without the overlay they show white"
    );
    // The saturation color (255, 40, 40) at alpha 150 over white.
    let tinted = white
        .iter()
        .filter(|&&(x, y)| {
            let p = on.over(x, y);
            p[0] > 230 && p[1] < 190 && p[2] < 190
        })
        .count();
    println!("{tinted} of {} saturated pixels tinted red", white.len());
    assert!(
        tinted * 10 >= white.len() * 9,
        "the overlay lies over the viewport: {tinted} of {} saturated pixels tinted",
        white.len()
    );
}

#[test]
fn the_error_heatmap_changes_the_window_where_flat_shading_errs() {
    let scene = Scene {
        shading: ShadingMode::Flat,
        ..shadelab::bench::sphere_scene(24, 64.0, 2)
    };
    let mut harness = editor_sized(scene.clone(), WINDOW);
    let raw = harness.state().viewport_image().expect("rendered");
    let off = frame(&mut harness);
    harness.state_mut().shared.show_heatmap = true;
    wait_for_overlays(&mut harness);
    let on = frame(&mut harness);
    let (w, h) = (raw.width() / 2, raw.height() / 2);
    let meshes = harness.state().meshes().expect("built").clone();
    let exact = shadelab::reference::render_exact(&scene, &meshes, 0.0, w, h).expect("exact");
    let errors = shadelab::metrics::error_map(&raw, &exact);
    let large: Vec<(u32, u32)> = errors
        .iter()
        .enumerate()
        .filter(|(_, e)| e.is_some_and(|e| e > HEATMAP_SCALE * 0.5))
        .map(|(i, _)| (i as u32 % w * 2, i as u32 / w * 2))
        .collect();
    assert!(
        large.len() > 200,
        "Flat shading errs visibly ({})",
        large.len()
    );
    let changed = large
        .iter()
        .filter(|&&(x, y)| channel_difference(on.over(x, y), off.over(x, y)) > 40)
        .count();
    println!("{changed} of {} large-error pixels changed", large.len());
    assert!(
        changed * 10 >= large.len() * 9,
        "the heatmap is on screen: {changed} of {} large-error pixels changed",
        large.len()
    );
}

#[test]
fn both_default_lights_and_their_orbits_are_drawn_in_the_window() {
    let mut harness = editor_sized(Scene::default(), WINDOW);
    let raw = harness.state().viewport_image().expect("rendered");
    let shown = frame(&mut harness);
    let scene = harness.state().shared.scene.clone();
    for (i, light) in scene.lights.iter().enumerate() {
        let gizmo = harness
            .get_by_label(&format!("Light {} gizmo", i + 1))
            .rect();
        assert!(
            shown.viewport.contains_rect(gizmo),
            "light {} is in view at start",
            i + 1
        );
        let c = (light.color * 255.0).round();
        let expected = [c.x as u8, c.y as u8, c.z as u8, 255];
        let center = shown.at(gizmo.center());
        assert!(
            channel_difference(center, expected) <= 3,
            "light {}'s gizmo shows its color: {center:?} against {expected:?}",
            i + 1
        );
        // Its orbit path: the point a quarter turn on.
        let orbit = light.orbit.as_ref().expect("the default lights orbit");
        let aspect = shown.viewport.width() / shown.viewport.height();
        let clip =
            scene.camera.clip_from_world(aspect) * orbit.at_angle(orbit.phase + 1.5).extend(1.0);
        let ndc = clip.truncate() / clip.w;
        let on_path = shown.viewport.min
            + egui::vec2(
                (ndc.x + 1.0) * 0.5 * shown.viewport.width(),
                (1.0 - ndc.y) * 0.5 * shown.viewport.height(),
            );
        let differs = (-1..=1)
            .flat_map(|dx| (-1..=1).map(move |dy| (dx, dy)))
            .any(|(dx, dy)| {
                let p = on_path + egui::vec2(dx as f32, dy as f32);
                let local = p - shown.viewport.min;
                let under = raw.get_pixel(local.x as u32, local.y as u32).0;
                channel_difference(shown.at(p), under) > 20
            });
        assert!(differs, "light {}'s orbit path is drawn", i + 1);
    }
}

#[test]
fn the_compare_view_labels_each_half_in_the_window() {
    let mut harness = editor_sized(Scene::default(), WINDOW);
    harness.state_mut().shared.compare = Compare::Shading(ShadingMode::Phong);
    harness.run();
    let shown = frame(&mut harness);
    let raw = harness.state().viewport_image().expect("rendered");
    let (half_width, _) = (shown.viewport.width() / 2.0, ());
    for left in [0.0, half_width] {
        // The label's box: white text on the dark background.
        let lettered = (8..180)
            .flat_map(|x| (6..22).map(move |y| (x, y)))
            .filter(|&(x, y)| {
                let p = shown.at(shown.viewport.min + egui::vec2(left + x as f32, y as f32));
                let under = raw.get_pixel(x, y).0;
                p[..3].iter().all(|&c| c > 200) && under[..3].iter().all(|&c| c < 100)
            })
            .count();
        assert!(
            lettered > 40,
            "the half at {left} is labelled ({lettered} text pixels)"
        );
    }
}

#[test]
fn the_probe_draws_its_vectors_at_the_probed_point() {
    // Phong evaluates at the pixel itself, where the glyphs then stand.
    let scene = Scene {
        shading: ShadingMode::Phong,
        ..shadelab::bench::sphere_scene(48, 32.0, 1)
    };
    let mut harness = editor_sized(scene, WINDOW);
    let raw = harness.state().viewport_image().expect("rendered");
    let before = frame(&mut harness);
    let center = (raw.width() / 2, raw.height() / 2);
    harness.state_mut().probe_pixel(center);
    harness.run();
    let after = frame(&mut harness);
    let near = |x: u32, y: u32| x.abs_diff(center.0).max(y.abs_diff(center.1)) <= 40;
    let changed = (0..raw.width())
        .flat_map(|x| (0..raw.height()).map(move |y| (x, y)))
        .filter(|&(x, y)| near(x, y))
        .filter(|&(x, y)| channel_difference(after.over(x, y), before.over(x, y)) > 60)
        .count();
    assert!(
        changed > 60,
        "N, V, L and H are drawn at the point ({changed} pixels changed)"
    );
    let dot = after.over(center.0, center.1);
    assert!(
        dot[..3].iter().all(|&c| c > 240),
        "the probed point is marked: {dot:?}"
    );
}
