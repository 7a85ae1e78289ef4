//! The status line (frame time, adapter, environment, F0, what is loading, the last error
//! and the loaders' notes) and the toast that shows those messages until dismissed:
//! messages never go between the panel's controls, where they would move them.

use super::ViewerApp;
use crate::gpu_view::ViewerGpu;

/// How often the status line's frame time is written anew, in seconds.
const FRAME_TIME_EVERY_S: f64 = 0.25;

impl ViewerApp {
    pub(super) fn status_line(&self, ui: &mut egui::Ui, frame: &eframe::Frame) {
        ui.horizontal(|ui| {
            if !self.frame_time.1.is_empty() {
                ui.label(&self.frame_time.1)
                    .on_hover_text("Wall time between recent frames while the view changes");
            }
            if let Some(adapter) = &self.adapter_label {
                ui.separator();
                ui.label(adapter);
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
            if let Some(words) = self.resolution_words() {
                ui.separator();
                ui.label(words).on_hover_text("The resolution scale: Lighting and display");
            }
            ui.separator();
            ui.label(format!("F0 {}", self.settings.material.f0));
            if let Some(s) = &self.status {
                ui.separator();
                ui.label(s);
            }
            let now = ui.input(|i| i.time);
            for l in [&self.loading_env, &self.loading_model].into_iter().flatten() {
                ui.separator();
                ui.spinner();
                ui.label(format!("loading {} ({:.1} s)", short(&l.spec), now - l.started))
                    .on_hover_text(&l.spec);
            }
            if let Some(e) = &self.last_error {
                ui.separator();
                ui.colored_label(ui.visuals().error_fg_color, short(e)).on_hover_text(e);
            }
            let notes = self.notes();
            if !notes.is_empty() {
                ui.separator();
                let s = if notes.len() == 1 { "" } else { "s" };
                ui.colored_label(ui.visuals().warn_fg_color, format!("{} note{s}", notes.len()))
                    .on_hover_text(notes.join("\n"));
            }
        });
    }

    /// Write the frame time anew at most four times a second: readable, and a label that
    /// changes is laid out again (text shaping, on the browser's main thread).
    pub(super) fn update_frame_time(&mut self, now: f64) {
        // Frame-to-frame times of recent back-to-back frames (egui sleeps when nothing
        // changes, and those pauses are not frames).
        if self.dt_history.is_empty() || now - self.frame_time.0 < FRAME_TIME_EVERY_S {
            return;
        }
        let dt = self.dt_history.iter().sum::<f32>() / self.dt_history.len() as f32;
        self.frame_time = (now, format!("{:.1} ms ({:.0} fps)", dt * 1e3, 1.0 / dt));
    }

    /// The loaders' notes on what is on screen: the environment's and the model's.
    pub(super) fn notes(&self) -> Vec<String> {
        let model = self.model.is_some() && self.settings.object == crate::settings::ObjectChoice::Model;
        let probes = self.probes.note.iter().filter(|_| !self.settings.probes.is_empty());
        self.env_notes
            .iter()
            .chain(self.model_warnings.iter().filter(|_| model))
            .chain(probes)
            .cloned()
            .collect()
    }

    /// The last error and the notes over the view's corner, until dismissed (a new message
    /// shows again).
    pub(super) fn toast(&mut self, ctx: &egui::Context) {
        let mut messages: Vec<(bool, String)> = self.last_error.iter().map(|e| (true, e.clone())).collect();
        messages.extend(self.notes().into_iter().map(|n| (false, n)));
        let key = messages.iter().map(|(_, m)| m.as_str()).collect::<Vec<_>>().join("\n");
        if messages.is_empty() || self.dismissed.as_deref() == Some(key.as_str()) {
            return;
        }
        let mut close = false;
        egui::Area::new(egui::Id::unique("messages"))
            .anchor(egui::Align2::RIGHT_BOTTOM, egui::vec2(-12.0, -40.0))
            .order(egui::Order::Foreground)
            .show(ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.set_max_width(420.0);
                    ui.horizontal(|ui| {
                        ui.vertical(|ui| {
                            for (error, m) in &messages {
                                let c = if *error {
                                    ui.visuals().error_fg_color
                                } else {
                                    ui.visuals().warn_fg_color
                                };
                                ui.colored_label(c, m);
                            }
                        });
                        close = ui.small_button("×").on_hover_text("Dismiss").clicked();
                    });
                });
            });
        if close {
            self.dismissed = Some(key);
        }
    }
}

/// `text` cut to fit the status line.
fn short(text: &str) -> String {
    const MOST: usize = 60;
    match text.char_indices().nth(MOST) {
        Some((i, _)) => format!("{}…", &text[..i]),
        None => text.to_string(),
    }
}
