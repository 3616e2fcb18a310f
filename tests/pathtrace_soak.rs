//! Path tracing in the editor over long use: a finished image is not sent
//! to the GPU again frame after frame, and while the camera orbits and the
//! passes finish, again and again, resident memory holds and the view keeps
//! one texture. Alone in its binary: resident memory is the process's, and
//! another test's images would count.

mod common;

use std::time::Duration;

use common::{cornell_box_editor, resident_kib, wait_until};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use shadelab::app::{EditorApp, Method};

fn cornell_box() -> Harness<'static, EditorApp> {
    let mut harness = cornell_box_editor();
    harness.state_mut().shared.method = Method::PathTracing;
    harness
}

#[test]
fn a_finished_image_is_not_uploaded_again_and_memory_holds_while_orbiting() {
    let mut harness = cornell_box();
    harness.state_mut().traced.path.target = Some(2);
    wait_until(&mut harness, "2 samples", EditorApp::traced_finished);
    // The last pass is taken in by the frame after.
    harness.step();
    let textures =
        |harness: &Harness<'_, EditorApp>| harness.ctx.tex_manager().read().num_allocated();
    let (uploads, allocated) = (harness.state().traced.uploads(), textures(&harness));
    for _ in 0..300 {
        harness.step();
    }
    assert_eq!(
        harness.state().traced.uploads(),
        uploads,
        "nothing new, nothing sent"
    );
    // Orbit in steps (previews while the camera moves), then let the
    // passes finish, again and again: each image replaces the last in the
    // one texture. Memory is read when the passes are done, where each
    // cycle leaves the same images alive.
    let center = harness.get_by_label("Viewport").rect().center();
    let mut warm = 0;
    const CYCLES: usize = 16;
    for cycle in 0..CYCLES {
        if cycle == 4 {
            warm = resident_kib();
        }
        harness.drag_at(center);
        for step in 1..=10 {
            harness.hover_at(center + egui::vec2(4.0 * step as f32, 0.0));
            harness.step();
            std::thread::sleep(Duration::from_millis(20));
        }
        harness.drop_at(center + egui::vec2(40.0, 0.0));
        wait_until(
            &mut harness,
            "the passes after a move",
            EditorApp::traced_finished,
        );
        harness.step();
    }
    let end = resident_kib();
    let growth = (end as f64 / warm as f64 - 1.0) * 100.0;
    let sent = harness.state().traced.uploads() - uploads;
    println!(
        "orbit: {CYCLES} moves, {sent} images sent, resident memory {:.1} MiB -> {:.1} MiB \
         ({growth:+.2} %), textures {allocated} -> {}",
        warm as f64 / 1024.0,
        end as f64 / 1024.0,
        textures(&harness)
    );
    assert!(
        sent >= 3 * CYCLES as u64,
        "a preview and two passes a move: {sent}"
    );
    assert_eq!(textures(&harness), allocated, "one texture for the view");
    assert!(growth <= 5.0, "resident memory grew {growth:.2} %");
}
