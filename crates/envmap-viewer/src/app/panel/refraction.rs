//! Refraction: the material presets (plastic, metal, glass, water, diamond) and the
//! transmission controls (IOR, thin or solid, absorption, dispersion).

use crate::app::ViewerApp;
use envmap_core::{Material, MaterialPreset};

/// Whether `m` is what preset `p` makes of it.
fn is_preset(m: &Material, p: MaterialPreset) -> bool {
    let mut probe = *m;
    p.apply(&mut probe);
    probe == *m
}

impl ViewerApp {
    pub(super) fn refraction_section(&mut self, ui: &mut egui::Ui) {
        let reset = super::heading(ui, "Refraction", "Reset refraction");
        let m = &mut self.settings.material;
        if reset {
            m.transmission = Material::default().transmission;
        }
        ui.horizontal_wrapped(|ui| {
            for p in MaterialPreset::ALL {
                if ui.selectable_label(is_preset(m, p), p.name()).clicked() {
                    p.apply(m);
                    m.f0_from_model = false;
                }
            }
        });
        ui.add(
            egui::Slider::new(&mut m.transmission.weight, 0.0..=1.0).fixed_decimals(2).text("Transmission"),
        )
        .on_hover_text("Fraction of the unreflected light that passes into the object (0: opaque)");
        ui.add_enabled_ui(m.transmission.is_on(), |ui| {
            let mut ior = m.transmission.ior;
            ui.add(egui::Slider::new(&mut ior, 1.0..=3.0).fixed_decimals(3).text("IOR"))
                .on_hover_text("Index of refraction; F0 = ((n - 1) / (n + 1))²");
            ui.horizontal(|ui| {
                for p in [MaterialPreset::Water, MaterialPreset::Glass, MaterialPreset::Diamond] {
                    let n = p.ior().unwrap_or(1.5);
                    if ui.selectable_label(ior == n, format!("{} {n}", p.name())).clicked() {
                        ior = n;
                    }
                }
            });
            if ior != m.transmission.ior {
                m.set_ior(ior);
            }
            let t = &mut m.transmission;
            ui.checkbox(&mut t.exact_fresnel, "Exact Fresnel equations (not Schlick)");
            ui.checkbox(&mut t.thin_walled, "Thin-walled (a bubble, a window)");
            ui.add(egui::Slider::new(&mut t.thickness, 0.0..=2.0).text("Thickness"))
                .on_hover_text("World units: a thin shell's wall, or the path through a glTF model");
            let mut absorb = t.attenuation_distance.is_some();
            ui.horizontal(|ui| {
                ui.checkbox(&mut absorb, "Absorption");
                let mut c = t.attenuation_color.to_array();
                egui::color_picker::color_edit_button_rgb(ui, &mut c);
                t.attenuation_color =
                    glam::Vec3::from_array(c).clamp(glam::Vec3::splat(0.01), glam::Vec3::ONE);
            });
            let mut d = t.attenuation_distance.unwrap_or(1.0);
            ui.add_enabled(absorb, egui::Slider::new(&mut d, 0.05..=20.0).logarithmic(true).text("Distance"))
                .on_hover_text("World units after which white light has the absorption colour");
            t.attenuation_distance = absorb.then_some(d);
            ui.add(egui::Slider::new(&mut t.dispersion, 0.0..=5.0).fixed_decimals(2).text("Dispersion"))
                .on_hover_text(
                    "20 / Abbe number, as glTF defines it: diamond 0.36; larger shows a rainbow fringe",
                );
        });
    }
}
