//! The side panel, of a fixed width ([`PANEL_WIDTH`]): a header, then one section a file,
//! in the order of use.

mod camera;
mod display;
mod environment;
mod fresnel;
mod material;
mod memory;
mod object;
mod output;
mod probes;
mod refraction;
mod scene;

use super::ViewerApp;
pub(crate) use environment::probe_for;

/// The side panel's width, in points: fixed, so that a long path or message never moves
/// the controls (it was 370 to 415 px wide).
pub(crate) const PANEL_WIDTH: f32 = 372.0;

/// A section's heading with a small Reset button at its right, named `reset` ("Reset
/// material") for screen readers and tests; whether it was clicked.
fn heading(ui: &mut egui::Ui, title: &str, reset: &str) -> bool {
    ui.horizontal(|ui| {
        let h = ui.heading(title).rect;
        // At the panel's right edge (the visible one: a row wider than the panel must
        // not carry the button along).
        let right = ui.clip_rect().right().min(ui.max_rect().right()) - 2.0;
        let button = egui::Button::new("Reset").small().wrap_mode(egui::TextWrapMode::Extend);
        let w = 44.0;
        let y = h.center().y;
        let rect = egui::Rect::from_min_max(egui::pos2(right - w, y - 9.0), egui::pos2(right, y + 9.0));
        let r = ui.put(rect, button).on_hover_text(format!("{reset} to the defaults"));
        r.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, reset));
        r.clicked()
    })
    .inner
}

impl ViewerApp {
    /// The side panel's contents.
    pub(super) fn side_panel(&mut self, ui: &mut egui::Ui) {
        let now = ui.input(|i| i.time);
        ui.horizontal(|ui| {
            ui.strong("envmap");
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                if ui.small_button("<<").on_hover_text("Hide the panel (P)").clicked() {
                    self.settings.side_panel = false;
                }
                if ui.small_button("?").on_hover_text("Help (F1)").clicked() {
                    self.show_help = true;
                }
                self.history_buttons(ui);
            });
        });
        ui.separator();
        egui::ScrollArea::vertical().show(ui, |ui| {
            // Ordered by use: what is changed most comes first. Nothing in these sections
            // appears or goes with a message or a mode (messages go to the status bar and
            // the toast), so a control stays where it was.
            self.environment_section(ui, now);
            ui.separator();
            self.object_section(ui, now);
            ui.separator();
            self.fresnel_section(ui);
            ui.separator();
            self.material_section(ui);
            ui.separator();
            self.display_section(ui);
            ui.separator();
            self.refraction_section(ui);
            ui.separator();
            self.scene_section(ui);
            self.probes_section(ui);
            ui.separator();
            self.camera_section(ui);
            self.output_section(ui);
            ui.separator();
            self.memory_section(ui);
        });
    }
}
