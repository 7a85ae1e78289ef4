//! Memory: the budget loads work within, and the face size they resample to.

use crate::app::ViewerApp;

impl ViewerApp {
    pub(super) fn memory_section(&mut self, ui: &mut egui::Ui) {
        ui.collapsing("Memory", |ui| {
            if ui.button("Reset memory").clicked() {
                let d = crate::settings::Settings::default();
                (self.settings.memory_budget, self.settings.face_size) = (d.memory_budget, d.face_size);
            }
            let (lo, hi) = crate::settings::Settings::MEMORY_BUDGET_RANGE;
            let mut mib = self.settings.memory_budget >> 20;
            ui.add(egui::DragValue::new(&mut mib).range((lo >> 20)..=(hi >> 20)).suffix(" MiB").speed(16))
                .on_hover_text("Most memory decoded data may take while a file loads (--memory-budget)");
            self.settings.memory_budget = mib << 20;
            let mut reduce = self.settings.face_size.is_some();
            ui.horizontal(|ui| {
                ui.checkbox(&mut reduce, "Face size")
                    .on_hover_text("Resample environments to this face size while they load (--face-size)");
                let mut size = self.settings.face_size.unwrap_or(1024);
                if reduce {
                    ui.add(egui::DragValue::new(&mut size).range(1..=16384));
                }
                self.settings.face_size = reduce.then_some(size);
            });
        });
    }
}
