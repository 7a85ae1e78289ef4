//! Fresnel: the F0 presets and slider, environment mapping, skybox and compare mode.

use crate::app::ViewerApp;
use crate::settings::ObjectChoice;
use envmap_core::{F0, F0Preset};

impl ViewerApp {
    pub(super) fn fresnel_section(&mut self, ui: &mut egui::Ui) {
        if super::heading(ui, "Fresnel", "Reset Fresnel") {
            let d = crate::settings::Settings::default();
            let m = &mut self.settings.material;
            (m.f0, m.f0_from_model, m.env_mapping) = (d.material.f0, false, d.material.env_mapping);
            (self.settings.skybox, self.settings.compare) = (d.skybox, d.compare);
        }
        let m = &mut self.settings.material;
        let model = self.settings.object == ObjectChoice::Model;
        let clear = m.transmission.is_on();
        let why = "Transmissive: F comes from the IOR (Refraction, below)";
        let presets = ui.add_enabled_ui(!clear, |ui| {
            ui.horizontal(|ui| {
                for p in F0Preset::ALL {
                    let text = format!("{} {}", p.name(), p.f0());
                    let on = m.f0 == p.f0() && !(model && m.f0_from_model);
                    if ui.selectable_label(on, text).clicked() {
                        m.f0 = p.f0();
                        m.f0_from_model = false;
                    }
                }
            });
            let mut f0 = m.f0.get();
            if ui.add(egui::Slider::new(&mut f0, 0.0..=1.0).fixed_decimals(2).text("F0")).changed()
                && let Ok(v) = F0::new(f0)
            {
                m.f0 = v;
                m.f0_from_model = false;
            }
            ui.add_enabled(model, egui::Checkbox::new(&mut m.f0_from_model, "F0 from the model"))
                .on_hover_text("0.04 + 0.96 × the glTF model's metallic factor")
                .on_disabled_hover_text("Open a glTF model to take F0 from it");
        });
        if clear {
            presets.response.on_hover_text(why);
        }
        ui.checkbox(&mut m.env_mapping, "Environment mapping");
        ui.checkbox(&mut self.settings.skybox, "Skybox");
        ui.checkbox(&mut self.settings.compare, "Compare F0 0.04 / 0.1 / 1.0 / no envmap");
    }
}
