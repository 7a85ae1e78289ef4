//! Lighting and display: diffuse light, rotation, the cube-map convention, exposure and
//! the tone mapper.

use crate::app::ViewerApp;
use crate::settings::Settings;
use envmap_core::Convention;
use envmap_core::tonemap::ToneMapper;

impl ViewerApp {
    pub(super) fn display_section(&mut self, ui: &mut egui::Ui) {
        let reset = super::heading(ui, "Lighting and display", "Reset display");
        let s = &mut self.settings;
        if reset {
            let d = Settings::default();
            (s.diffuse_ibl, s.env_rotation_deg, s.convention, s.exposure, s.tonemap) =
                (d.diffuse_ibl, d.env_rotation_deg, d.convention, d.exposure, d.tonemap);
            (s.resolution_scale, s.auto_resolution) = (d.resolution_scale, d.auto_resolution);
        }
        ui.checkbox(&mut s.diffuse_ibl, "Diffuse light from the environment")
            .on_hover_text("The ambient term from the environment's irradiance (spherical harmonics)");
        ui.add(egui::Slider::new(&mut s.env_rotation_deg, -180.0..=180.0).text("Environment rotation °"));
        egui::ComboBox::from_label("Cube-map convention")
            .selected_text(convention_label(s.convention))
            .show_ui(ui, |ui| {
                for c in Convention::ALL {
                    ui.selectable_value(&mut s.convention, c, convention_label(c));
                }
            })
            .response
            .on_hover_text(
                "Whose world-to-cube mapping lookups follow: three.js mirrors x where envmap (and Bevy, \
                 Unity, Babylon.js) mirror z, so its pictures are turned by 180° about +Y",
            );
        ui.add(egui::Slider::new(&mut s.exposure, -8.0..=8.0).fixed_decimals(1).text("Exposure (EV)"));
        ui.horizontal(|ui| {
            let mut pct = s.resolution_scale * 100.0;
            let r = ui
                .add(egui::Slider::new(&mut pct, 25.0..=100.0).step_by(5.0).suffix(" %").text("Resolution"));
            r.on_hover_text("Draw the 3D view at fewer pixels and filter it up: for slow GPUs");
            s.resolution_scale = pct / 100.0;
        });
        ui.checkbox(&mut s.auto_resolution, "Lower it while frames are slow").on_hover_text(format!(
            "Down to {:.0} % while frames take over {:.0} ms, back up when they are under {:.0} ms",
            crate::app::resolution::LOWEST * 100.0,
            crate::app::resolution::SLOW_MS,
            crate::app::resolution::FAST_MS
        ));
        egui::ComboBox::from_label("Tone mapper").selected_text(tonemap_label(s.tonemap)).show_ui(ui, |ui| {
            for t in ToneMapper::ALL {
                ui.selectable_value(&mut s.tonemap, t, tonemap_label(t));
            }
        });
    }
}

/// The convention's name in the UI.
fn convention_label(c: Convention) -> &'static str {
    match c {
        Convention::Envmap => "envmap (Bevy, Unity, Babylon.js)",
        Convention::ThreeJs => "three.js",
    }
}

/// The tone mapper's name in the UI.
fn tonemap_label(t: ToneMapper) -> &'static str {
    match t {
        ToneMapper::None => "None (clamp)",
        ToneMapper::AcesFitted => "ACES fitted",
        ToneMapper::PbrNeutral => "Khronos PBR Neutral",
        ToneMapper::Reinhard => "Reinhard",
        ToneMapper::AgX => "AgX (Blender, three.js)",
    }
}
