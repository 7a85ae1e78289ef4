//! The material (base colour, roughness, Phong) and the light.

use crate::app::ViewerApp;
use envmap_core::{DirectionalLight, Material};

impl ViewerApp {
    pub(super) fn material_section(&mut self, ui: &mut egui::Ui) {
        if super::heading(ui, "Material", "Reset material") {
            // Fresnel and refraction have Reset buttons of their own.
            let (m, d) = (&mut self.settings.material, Material::default());
            (m.base_color, m.roughness, m.shininess, m.specular, m.ambient) =
                (d.base_color, d.roughness, d.shininess, d.specular, d.ambient);
            self.settings.light = Default::default();
        }
        let m = &mut self.settings.material;
        ui.horizontal(|ui| {
            let mut c = m.base_color.to_array();
            egui::color_picker::color_edit_button_rgb(ui, &mut c);
            m.base_color = glam::Vec3::from_array(c).clamp(glam::Vec3::ZERO, glam::Vec3::ONE);
            ui.label("Base colour");
        });
        ui.add(egui::Slider::new(&mut m.roughness, 0.0..=1.0).fixed_decimals(2).text("Roughness"))
            .on_hover_text("GGX roughness of the reflection: 0 is a mirror");
        ui.add(egui::Slider::new(&mut m.shininess, 1.0..=1000.0).logarithmic(true).text("Shininess"));
        ui.add(egui::Slider::new(&mut m.specular, 0.0..=1.0).text("Highlight"));
        ui.add(egui::Slider::new(&mut m.ambient, 0.0..=1.0).text("Ambient"));
        ui.label("Light direction (towards the light)");
        let l = &mut self.settings.light;
        let (mut az, mut el) = l.azimuth_elevation_deg();
        let a = ui.add(egui::Slider::new(&mut az, -180.0..=180.0).text("Azimuth °"));
        let b = ui.add(egui::Slider::new(&mut el, -90.0..=90.0).text("Elevation °"));
        if a.changed() || b.changed() {
            l.direction = DirectionalLight::direction_from_azimuth_elevation_deg(az, el);
        }
    }
}
