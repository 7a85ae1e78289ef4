//! The 3D view: one pane, or the compare mode's four, each drawn by the renderer through a
//! paint callback; the camera's mouse and touch input; and the inspected ray's arrows.

use super::ViewerApp;
use crate::gpu_view::{ViewCallback, ViewerGpu};
use envmap_core::OrbitCamera;

impl ViewerApp {
    pub(super) fn controls(&mut self, ui: &egui::Ui, response: &egui::Response) {
        let c = &mut self.settings.camera;
        if response.dragged_by(egui::PointerButton::Primary) {
            let d = response.drag_delta();
            c.orbit(-d.x * 0.3, d.y * 0.3);
        }
        if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            let d = response.drag_delta();
            let h = response.rect.height().max(1.0);
            c.pan(-d.x / h, d.y / h);
        }
        if response.double_clicked() {
            self.settings.camera = self.framed(OrbitCamera::default());
        }
        let c = &mut self.settings.camera;
        if response.hovered() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            if scroll != 0.0 {
                c.zoom((-scroll * 0.002).exp());
            }
            if zoom != 1.0 {
                c.zoom(1.0 / zoom);
            }
        }
    }

    pub(super) fn view_3d(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        self.view_rect = Some(rect);
        self.controls(ui, &response);
        if !self.gpu_ready {
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                self.last_error.as_deref().unwrap_or("no renderer"),
                egui::FontId::proportional(16.0),
                ui.visuals().error_fg_color,
            );
            return;
        }
        let ppp = ui.ctx().pixels_per_point();
        let max = frame.wgpu_render_state().map_or(8192, |rs| ViewerGpu::max_size(&rs.device));
        let base = self.drawable(self.settings.scene());
        let panes: Vec<(String, envmap_core::Scene)> =
            if self.settings.compare { base.compare_variants() } else { vec![(String::new(), base)] };
        // One pane, or a 2 × 2 grid: dielectric, moderate / metal, no envmap.
        let (cols, rows) = if panes.len() == 1 { (1, 1) } else { (2, 2) };
        let cell = egui::vec2(rect.width() / cols as f32, rect.height() / rows as f32);
        let hovering_files = ui.input(|i| !i.raw.hovered_files.is_empty());
        for (i, (label, scene)) in panes.into_iter().enumerate() {
            let at = egui::vec2((i % cols) as f32 * cell.x, (i / cols) as f32 * cell.y);
            let pane = egui::Rect::from_min_size(rect.min + at, cell);
            let size = ((pane.width() * ppp).round() as u32, (pane.height() * ppp).round() as u32);
            // A window shrunk to nothing draws nothing, and crashes nothing.
            if size.0 == 0 || size.1 == 0 {
                continue;
            }
            let size = (size.0.min(max), size.1.min(max));
            // The benchmark's readback comes from the main view.
            let sync = if i == 0 { self.frame_sync.take() } else { None };
            // Warming up pipeline variants waits while a benchmark runs.
            let warm = self.bench.as_ref().is_none_or(|b| b.result().is_some());
            let cb = ViewCallback {
                slot: i,
                scene,
                camera: self.settings.camera,
                size,
                layers: self.layers,
                sync,
                warm,
            };
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(pane, cb));
            if cols == 1 {
                // A click (not a drag) on the object inspects its ray; in compare mode the
                // four panes show four materials, and a click picks nothing.
                if response.clicked()
                    && let Some(pos) = response.interact_pointer_pos()
                {
                    self.inspect_click(pane, pos, ppp);
                }
                self.draw_probe_arrows(ui.painter(), pane);
            }
            if !label.is_empty() {
                let at = egui::Rect::from_min_size(
                    pane.min + egui::vec2(8.0, 8.0),
                    egui::vec2(pane.width() - 16.0, 20.0),
                );
                let text = egui::RichText::new(label)
                    .color(egui::Color32::WHITE)
                    .background_color(egui::Color32::from_black_alpha(140));
                ui.put(at, egui::Label::new(text).selectable(false));
            }
        }
        if hovering_files {
            ui.painter().rect_filled(rect, 0.0, egui::Color32::from_black_alpha(120));
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "Drop to load this environment",
                egui::FontId::proportional(22.0),
                egui::Color32::WHITE,
            );
        }
    }
}
