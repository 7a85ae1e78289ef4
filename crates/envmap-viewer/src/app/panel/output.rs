//! Screenshots and the Render window: numbered files on the desktop, downloads in the
//! browser.

use crate::app::ViewerApp;

impl ViewerApp {
    pub(super) fn output_section(&mut self, ui: &mut egui::Ui) {
        {
            ui.separator();
            ui.heading("Output");
            ui.horizontal(|ui| {
                let what = if cfg!(target_arch = "wasm32") { "Save PNG (F12)" } else { "Screenshot (F12)" };
                if ui.button(what).on_hover_text("The 3D view at its size").clicked() {
                    self.take_screenshot = true;
                }
                if ui.button("Render…").clicked() {
                    self.show_render = true;
                }
            });
        }
    }
}
