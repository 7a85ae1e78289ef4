//! The environment: built-ins, files, the path field, loading and errors.

use crate::app::ViewerApp;

impl ViewerApp {
    pub(super) fn environment_section(&mut self, ui: &mut egui::Ui, now: f64) {
        ui.heading("Environment");
        ui.horizontal(|ui| {
            for (label, spec) in [("Sky", "builtin:sky"), ("Debug", "builtin:debug")] {
                let on = self.settings.env == spec;
                if ui.selectable_label(on, label).clicked() && !on {
                    self.load(ui.ctx(), spec.into(), now);
                }
            }
            self.open_environment_buttons(ui, now);
        });
        ui.horizontal(|ui| {
            let edit =
                ui.add(egui::TextEdit::singleline(&mut self.env_text).hint_text("path or builtin:NAME"));
            if edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                let spec = self.env_text.trim().to_string();
                self.load(ui.ctx(), spec, now);
            }
        });
        ui.label(egui::RichText::new("Or drop a file or folder onto the window.").weak());
        for l in [&self.loading_env, &self.loading_model].into_iter().flatten() {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label(format!("loading {} ({:.1} s)", l.spec, now - l.started));
            });
        }
        for n in &self.env_notes {
            ui.colored_label(ui.visuals().warn_fg_color, n);
        }
        if let Some(e) = &self.last_error {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
    }
}
