//! The status line: frame time, adapter, environment and F0.

use super::ViewerApp;
use crate::gpu_view::ViewerGpu;

impl ViewerApp {
    pub(super) fn status_line(&self, ui: &mut egui::Ui, frame: &eframe::Frame) {
        ui.horizontal(|ui| {
            // Frame-to-frame times of recent back-to-back frames (egui sleeps when nothing
            // changes, and those pauses are not frames).
            if !self.dt_history.is_empty() {
                let dt = self.dt_history.iter().sum::<f32>() / self.dt_history.len() as f32;
                ui.label(format!("{:.1} ms ({:.0} fps)", dt * 1e3, 1.0 / dt))
                    .on_hover_text("Wall time between recent frames while the view changes");
            }
            if let Some(rs) = frame.wgpu_render_state() {
                let info = rs.adapter.get_info();
                ui.separator();
                // Browsers do not name their WebGPU adapter.
                let name = if info.name.is_empty() { "WebGPU".to_string() } else { info.name };
                ui.label(format!("{name} ({:?})", info.backend));
            }
            if let Some(env) = &self.env {
                ui.separator();
                let kind = if env.hdr { "HDR" } else { "LDR" };
                let prefilter = frame
                    .wgpu_render_state()
                    .and_then(|rs| rs.renderer.read().callback_resources.get::<ViewerGpu>()?.prefilter_ms());
                let hover = prefilter.map_or_else(
                    || "GGX prefilter: not needed yet (made when a rough surface shows)".to_string(),
                    |ms| format!("GGX prefilter: {ms:.0} ms"),
                );
                ui.label(format!("{}: 6 × {}² {kind}", env.label, env.size)).on_hover_text(hover);
            }
            ui.separator();
            ui.label(format!("F0 {}", self.settings.material.f0));
            if let Some(s) = &self.status {
                ui.separator();
                ui.label(s);
            }
        });
    }
}
