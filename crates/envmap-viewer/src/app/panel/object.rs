//! The object: sphere, cube, the loaded model or none.

use crate::app::ViewerApp;
use crate::settings::ObjectChoice;

impl ViewerApp {
    pub(super) fn object_section(&mut self, ui: &mut egui::Ui, now: f64) {
        let before = self.settings.object;
        if super::heading(ui, "Object", "Reset the object") {
            self.settings.object = ObjectChoice::Sphere;
            self.settings.position = glam::Vec3::ZERO;
        }
        ui.horizontal(|ui| {
            // Model is always there (disabled until one is open), so that the row keeps
            // its width when one arrives.
            for choice in ObjectChoice::ALL {
                let enabled = choice != ObjectChoice::Model || self.model.is_some();
                let on = self.settings.object == choice;
                let r = ui.add_enabled(enabled, egui::Button::selectable(on, choice.label()));
                if r.clicked() {
                    self.settings.object = choice;
                }
                match (choice, &self.model) {
                    (ObjectChoice::Model, Some((label, _, _))) => drop(r.on_hover_text(label)),
                    (ObjectChoice::Model, None) => drop(r.on_disabled_hover_text("Open a glTF model first")),
                    _ => {}
                }
            }
        });
        self.open_model_button(ui, now);
        if self.settings.object != before {
            // Each object is framed by the camera at the same angles.
            self.settings.camera = self.framed(self.settings.camera);
        }
    }
}
