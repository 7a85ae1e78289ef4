//! The camera sliders.

use crate::app::ViewerApp;
use envmap_core::OrbitCamera;

impl ViewerApp {
    pub(super) fn camera_section(&mut self, ui: &mut egui::Ui) {
        if super::heading(ui, "Camera", "Reset camera") {
            self.settings.camera = self.framed(OrbitCamera::default());
        }
        let c = &mut self.settings.camera;
        // The same direction in the slider's range: a slider clamps what lies outside it,
        // and a scene file's yaw of -52° turned the camera to 0°.
        if !(0.0..=360.0).contains(&c.yaw_deg) {
            c.yaw_deg = c.yaw_deg.rem_euclid(360.0);
        }
        ui.add(egui::Slider::new(&mut c.yaw_deg, 0.0..=360.0).text("Yaw °"));
        ui.add(egui::Slider::new(&mut c.pitch_deg, -90.0..=90.0).text("Pitch °"));
        // Distances in units of the object's size.
        let range = c.near * 4.0..=c.far * 0.5;
        ui.add(egui::Slider::new(&mut c.distance, range).logarithmic(true).text("Distance"));
        ui.add(egui::Slider::new(&mut c.fov_y_deg, 10.0..=120.0).text("Field of view °"));

        // Reading frames back needs a blocking wait, which the browser does not allow.
    }
}
