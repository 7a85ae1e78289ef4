//! The object: sphere, cube, the loaded model or none.

use crate::app::ViewerApp;
use crate::settings::ObjectChoice;

impl ViewerApp {
    pub(super) fn object_section(&mut self, ui: &mut egui::Ui, now: f64) {
        ui.heading("Object");
        let before = self.settings.object;
        ui.horizontal(|ui| {
            for choice in ObjectChoice::ALL {
                if choice == ObjectChoice::Model && self.model.is_none() {
                    continue;
                }
                let r = ui.selectable_value(&mut self.settings.object, choice, choice.label());
                if let (ObjectChoice::Model, Some((label, _, _))) = (choice, &self.model) {
                    r.on_hover_text(label);
                }
            }
            self.open_model_button(ui, now);
        });
        if self.settings.object != before {
            // Each object is framed by the camera at the same angles.
            self.settings.camera = self.framed(self.settings.camera);
        }
    }
}
