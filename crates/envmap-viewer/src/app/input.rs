//! Keyboard shortcuts (the help window lists them: [`super::windows::SHORTCUTS`]) and
//! dropped files.

use super::ViewerApp;
use envmap_core::{F0, OrbitCamera};

impl ViewerApp {
    /// Handle this frame's drops and shortcuts.
    pub(super) fn handle_input(&mut self, ui: &egui::Ui) {
        self.take_dropped_files(ui);
        // Only a text field keeps the keys: a button keeps the focus after a click, and
        // the shortcuts must work after a click on the panel.
        if ui.ctx().text_edit_focused() {
            return;
        }
        let mut reset = false;
        let (undo, redo) = ui.input_mut(|i| {
            use egui::{Key, Modifiers};
            // Ctrl-Shift-Z first: Ctrl-Z's pattern would also take it.
            let redo = i.consume_key(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z)
                || i.consume_key(Modifiers::COMMAND, Key::Y);
            (i.consume_key(Modifiers::COMMAND, Key::Z), redo)
        });
        if undo {
            self.undo();
        }
        if redo {
            self.redo();
        }
        ui.input(|i| {
            use egui::Key;
            let s = &mut self.settings;
            for (key, f0) in [(Key::Num1, F0::DIELECTRIC), (Key::Num2, F0::MODERATE), (Key::Num3, F0::METAL)]
            {
                if i.key_pressed(key) {
                    s.material.f0 = f0;
                    s.material.f0_from_model = false;
                }
            }
            if i.modifiers.command {
                // Ctrl-Z and the like are not the letters' shortcuts.
                return;
            }
            if i.key_pressed(Key::E) {
                s.material.env_mapping = !s.material.env_mapping;
            }
            if i.key_pressed(Key::C) {
                s.compare = !s.compare;
            }
            if i.key_pressed(Key::R) {
                reset = true;
            }
            if i.key_pressed(Key::P) {
                s.side_panel = !s.side_panel;
            }
            if i.key_pressed(Key::F1) || i.key_pressed(Key::H) {
                self.show_help = !self.show_help;
            }
            if i.key_pressed(Key::F12) {
                self.take_screenshot = true;
            }
        });
        if reset {
            self.settings.camera = self.framed(OrbitCamera::default());
        }
    }
}
