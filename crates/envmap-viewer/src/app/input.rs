//! Keyboard shortcuts (the help window lists them: [`super::windows::SHORTCUTS`]) and
//! dropped files.

use super::ViewerApp;
use envmap_core::{F0, OrbitCamera};

impl ViewerApp {
    /// Handle this frame's drops and shortcuts.
    pub(super) fn handle_input(&mut self, ui: &egui::Ui) {
        self.take_dropped_files(ui);
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let mut reset = false;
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
