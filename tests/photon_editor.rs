//! Photon mapping as the user meets it in the editor (SPEC.md 8.5, issue 13
//! §2): the window shows the photon mapper's image; the photon maps are
//! built once for the lit scene, so a camera move or a change of k renders
//! again with the same maps and a change of a material builds new ones;
//! View › Show photons draws them over the view, those the eye sees.
//!
//! On the Cornell box in a small window, with 20,000 photons.

mod common;

use std::sync::Arc;

use common::{cornell_box_editor, meshes, pixels_off};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use shadelab::app::{EditorApp, Method};
use shadelab::global::{photon, raytrace};
use shadelab::jobs::Progress;

fn cornell_box() -> Harness<'static, EditorApp> {
    let mut harness = cornell_box_editor();
    let app = harness.state_mut();
    app.shared.method = Method::PhotonMapping;
    app.traced.photon.photons = 20_000;
    harness
}

/// [`common::wait_until`], then three frames: the image is taken in and drawn.
fn wait_until(harness: &mut Harness<'_, EditorApp>, what: &str, done: fn(&mut EditorApp) -> bool) {
    common::wait_until(harness, what, done);
    for _ in 0..3 {
        harness.step();
    }
}

fn maps(app: &EditorApp) -> Arc<shadelab::app::Maps> {
    app.traced.photon_maps().expect("photon maps")
}

#[test]
fn the_window_shows_the_photon_mappers_image() {
    let mut harness = cornell_box();
    wait_until(&mut harness, "the image", EditorApp::traced_ready);
    let viewport = harness.get_by_label("Viewport").rect();
    let frame = harness.render().expect("the window renders");
    let app = harness.state();
    let (w, h) = (viewport.width() as u32, viewport.height() as u32);
    let expected = photon::render(
        &app.shared.scene,
        &meshes(&app.shared.scene),
        app.shared.time,
        &app.traced.photon,
        (w, h),
        &Progress::default(),
    )
    .expect("renders")
    .expect("not cancelled");
    let encoded = expected.encoded(app.shared.scene.encoding);
    let (off, total) = pixels_off(&frame, viewport, &encoded, 0..h - 30);
    println!("{off} of {total} pixels differ from the photon mapper's image");
    assert!(off * 100 < total, "{off} of {total} pixels differ");
}

#[test]
fn the_maps_are_built_for_the_lit_scene_not_for_the_camera_or_k() {
    let mut harness = cornell_box();
    wait_until(&mut harness, "the image", EditorApp::traced_ready);
    let first = maps(harness.state());
    // Orbit: a preview and the full image, from the same maps.
    let center = harness.get_by_label("Viewport").rect().center();
    common::drag(&mut harness, center, center + egui::vec2(60.0, 0.0));
    wait_until(
        &mut harness,
        "the image after a move",
        EditorApp::traced_ready,
    );
    assert!(
        Arc::ptr_eq(&first, &maps(harness.state())),
        "a camera move built the maps again"
    );
    // k is read at the estimate, not in the maps.
    harness.state_mut().traced.photon.k = 20;
    wait_until(
        &mut harness,
        "the image with k = 20",
        EditorApp::traced_ready,
    );
    assert!(
        Arc::ptr_eq(&first, &maps(harness.state())),
        "k built new maps"
    );
    // A wall's color changes where the photons go: new maps.
    harness.state_mut().shared.scene.objects[0]
        .material
        .diffuse
        .x *= 0.5;
    wait_until(
        &mut harness,
        "the image of the new wall",
        EditorApp::traced_ready,
    );
    assert!(
        !Arc::ptr_eq(&first, &maps(harness.state())),
        "a material change kept the old maps"
    );
}

#[test]
fn show_photons_draws_the_stored_photons_over_the_view() {
    let mut harness = cornell_box();
    wait_until(&mut harness, "the image", EditorApp::traced_ready);
    let viewport = harness.get_by_label("Viewport").rect();
    let orange = |harness: &mut Harness<'_, EditorApp>| {
        let frame = harness.render().expect("the window renders");
        let (x0, y0) = (viewport.min.x as u32, viewport.min.y as u32);
        (y0..viewport.max.y as u32 - 50)
            .flat_map(|y| (x0..viewport.max.x as u32).map(move |x| (x, y)))
            .filter(|&(x, y)| frame.get_pixel(x, y).0[..3] == [255, 170, 60])
            .count()
    };
    let before = orange(&mut harness);
    // The menu bar's View comes before the side panel's.
    harness
        .get_all_by_label("View")
        .next()
        .expect("the View menu")
        .click();
    harness.run();
    harness.get_by_label("Show photons").click();
    harness.run();
    assert!(
        harness.state().traced.show_photons,
        "the View menu's toggle"
    );
    let after = orange(&mut harness);
    let stored = maps(harness.state()).maps.len_global();
    println!("{stored} global photons stored; orange pixels {before} -> {after}");
    assert_eq!(before, 0, "no dots before");
    // 2 × 2 dots, some on top of others, fewer than the cap.
    assert!(after > 4 * 1000, "the global photons are drawn: {after}");
    assert!(after <= 4 * 30_000, "at most the cap is drawn: {after}");
}

#[test]
fn show_photons_hides_the_photons_behind_an_object() {
    let mut harness = cornell_box();
    let app = harness.state_mut();
    // The tall block black: no photon lands on it, so a dot inside its
    // silhouette is one on the floor or the back wall behind it.
    let objects = &mut app.shared.scene.objects;
    let block = (objects.iter())
        .position(|o| o.name == "tall block")
        .expect("the tall block");
    let floor = (objects.iter())
        .position(|o| o.name == "floor")
        .expect("the floor");
    objects[block].material.diffuse = glam::Vec3::ZERO;
    objects[block].material.specular = glam::Vec3::ZERO;
    app.traced.show_photons = true;
    wait_until(&mut harness, "the image", EditorApp::traced_ready);
    let viewport = harness.get_by_label("Viewport").rect();
    let frame = harness.render().expect("the window renders");
    let app = harness.state_mut();
    let (w, h) = (viewport.width() as u32, viewport.height() as u32);
    let ids = raytrace::coverage(
        &app.shared.scene,
        &meshes(&app.shared.scene),
        app.shared.time,
        (w, h),
        &Progress::default(),
    )
    .expect("casts")
    .expect("not cancelled");
    // Pixels 2 px inside an object's silhouette: a visible photon at its
    // edge draws a 2 × 2 dot that may cross the edge by a pixel.
    let inside = |x: u32, y: u32, object: usize| {
        (x >= 2 && y >= 2 && x + 2 < w && y + 2 < h)
            && (y - 2..=y + 2)
                .all(|v| (x - 2..=x + 2).all(|u| ids[(v * w + u) as usize] == object as u32))
    };
    let (x0, y0) = (viewport.min.x as u32, viewport.min.y as u32);
    let is_dot = |x: u32, y: u32| {
        let c = &frame.get_pixel(x0 + x, y0 + y).0[..3];
        c == [255, 170, 60] || c == [80, 220, 255]
    };
    // Above the notes at the viewport's foot.
    let pixels = || (0..h - 50).flat_map(|y| (0..w).map(move |x| (x, y)));
    let count = |object: usize| {
        let region: Vec<_> = pixels().filter(|&(x, y)| inside(x, y, object)).collect();
        let dots = region.iter().filter(|&&(x, y)| is_dot(x, y)).count();
        (region.len(), dots)
    };
    let (block_pixels, on_block) = count(block);
    let (floor_pixels, on_floor) = count(floor);
    let (_, traced) = app.traced.latest().expect("an image");
    let dots = traced.dots.as_ref().expect("the photon image's dots");
    println!(
        "{} photons drawn, {} hidden; dot pixels: {on_block} of the block's {block_pixels}, \
         {on_floor} of the visible floor's {floor_pixels}",
        dots.len(),
        dots.hidden()
    );
    assert!(block_pixels > 5_000, "the block is in view: {block_pixels}");
    assert!(dots.hidden() > 0, "the block and the box hide photons");
    assert_eq!(on_block, 0, "photons behind the block drawn over it");
    assert!(on_floor > 1_000, "the visible floor's photons: {on_floor}");
}
