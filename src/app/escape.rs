//! One Escape, one action: it closes the innermost thing open, a menu or
//! popup (egui closes those), a dialog (which answers it), or the topmost
//! window; only an Escape that none of them takes stops the job in view
//! (a radiosity solve, the tracing passes).

/// The editor's windows by title, which Escape closes.
const WINDOWS: [&str; 5] = [
    "Keyboard shortcuts",
    "Pixel probe",
    "Form factors",
    "Solver residuals",
    "Patch",
];

/// The id an editor window is made with (`Window::id`), so that Escape
/// finds it among egui's layers.
pub fn window_id(title: &str) -> egui::Id {
    egui::Id::unique(("shadelab window", title))
}

/// What this frame's Escape is for.
pub enum Escape {
    /// Not pressed, or taken by a field, a menu, a popup or a dialog.
    Taken,
    /// It closes the topmost of the editor's windows, this one.
    Close(&'static str),
    /// Nothing else takes it: it stops the job in view.
    Free,
}

/// Decides, before anything is drawn, what this frame's Escape is for:
/// the topmost window among those `open` says are, or the job in view.
/// `modal` tells a dialog holds the keyboard (it answers Escape itself).
pub fn route(ctx: &egui::Context, modal: bool, open: impl Fn(&str) -> bool) -> Escape {
    let pressed = ctx.input(|i| i.key_pressed(egui::Key::Escape));
    // A field gives up focus, a menu or popup closes, a dialog answers:
    // each takes its own Escape.
    if !pressed || ctx.text_edit_focused() || modal || egui::Popup::is_any_open(ctx) {
        return Escape::Taken;
    }
    let layers: Vec<egui::LayerId> = ctx.memory(|m| m.layer_ids().collect());
    let topmost = WINDOWS
        .iter()
        .filter_map(|title| {
            let layer = egui::LayerId::new(egui::Order::Middle, window_id(title));
            let shown = ctx.memory(|m| m.areas().visible_last_frame(&layer));
            let depth = layers.iter().position(|&l| l == layer)?;
            (shown && open(title)).then_some((depth, *title))
        })
        .max();
    ctx.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Escape));
    match topmost {
        Some((_, title)) => Escape::Close(title),
        None => Escape::Free,
    }
}
