//! One Escape, one action: it closes the innermost thing open, a menu or
//! popup (egui closes those), a dialog (which answers it), or the topmost
//! window; only an Escape that none of them takes stops the job in view
//! (a radiosity solve, the tracing passes).

use super::EditorApp;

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
pub(super) fn window_id(title: &str) -> egui::Id {
    egui::Id::unique(("shadelab window", title))
}

impl EditorApp {
    /// Decides, before anything is drawn, what this frame's Escape is for:
    /// it closes the topmost window here, or it is left free for a job
    /// ([`EditorApp::free_escape`]).
    pub(super) fn route_escape(&mut self, ctx: &egui::Context) {
        self.escape_free = false;
        let pressed = ctx.input(|i| i.key_pressed(egui::Key::Escape));
        // A field gives up focus, a menu or popup closes, a dialog answers:
        // each takes its own Escape.
        if !pressed || ctx.text_edit_focused() || self.modal_open() || egui::Popup::is_any_open(ctx)
        {
            return;
        }
        let layers: Vec<egui::LayerId> = ctx.memory(|m| m.layer_ids().collect());
        let topmost = WINDOWS
            .iter()
            .filter_map(|title| {
                let layer = egui::LayerId::new(egui::Order::Middle, window_id(title));
                let shown = ctx.memory(|m| m.areas().visible_last_frame(&layer));
                let depth = layers.iter().position(|&l| l == layer)?;
                (shown && self.window_open(title)).then_some((depth, *title))
            })
            .max();
        ctx.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Escape));
        match topmost {
            Some((_, title)) => self.close_window(title),
            None => self.escape_free = true,
        }
    }

    /// Whether this frame's Escape is for the job in view: pressed, and
    /// taken by no field, menu, dialog or window.
    pub(super) fn free_escape(&self) -> bool {
        self.escape_free
    }

    fn window_open(&self, title: &str) -> bool {
        match title {
            "Keyboard shortcuts" => self.show_shortcuts,
            "Pixel probe" => self.probe.is_some(),
            "Form factors" => self.teaching.show_form_factors,
            "Solver residuals" => self.teaching.show_residuals,
            "Patch" => self.teaching.probed.is_some(),
            _ => false,
        }
    }

    fn close_window(&mut self, title: &str) {
        match title {
            "Keyboard shortcuts" => self.show_shortcuts = false,
            "Pixel probe" => self.probe = None,
            "Form factors" => self.teaching.show_form_factors = false,
            "Solver residuals" => self.teaching.show_residuals = false,
            "Patch" => self.teaching.probed = None,
            _ => {}
        }
    }
}
