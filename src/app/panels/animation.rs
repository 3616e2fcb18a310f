//! The Animation section: play, pause, and the time the orbiting lights are at.

use crate::app::shared::Shared;

pub fn animation_ui(ui: &mut egui::Ui, shared: &mut Shared) {
    ui.horizontal(|ui| {
        let label = if shared.playing { "Pause" } else { "Play" };
        if ui
            .button(label)
            .on_hover_text("Moves the orbiting lights (P)")
            .clicked()
        {
            shared.playing = !shared.playing;
        }
        let end = shared.time.max(60.0);
        ui.add(
            egui::Slider::new(&mut shared.time, 0.0..=end)
                .suffix(" s")
                .text("Time"),
        )
        .on_hover_text("Animation time: where the orbiting lights are");
    });
}
