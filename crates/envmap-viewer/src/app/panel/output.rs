//! Screenshots and the Render window. Desktop only: reading a frame back needs a
//! blocking wait, which the browser does not allow.

use crate::app::ViewerApp;

impl ViewerApp {
    pub(super) fn output_section(&mut self, ui: &mut egui::Ui) {
        {
            ui.separator();
            ui.heading("Output");
            ui.horizontal(|ui| {
                if ui.button("Screenshot (F12)").clicked() {
                    self.take_screenshot = true;
                }
                if ui.button("Render…").clicked() {
                    self.show_render = true;
                }
            });
        }
    }
}
