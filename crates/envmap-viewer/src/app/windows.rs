//! The windows: help (with the shortcuts), screenshots and the Render window. On the
//! desktop a screenshot is a numbered file; in the browser, a download (`export`).

use super::ViewerApp;
use crate::gpu_view::ViewerGpu;

/// The keyboard and mouse shortcuts, shown in the help window.
pub const SHORTCUTS: [(&str, &str); 12] = [
    ("Left drag", "orbit"),
    ("Click the object", "inspect that ray: N, V, R, the face, F and L_o (Esc closes)"),
    ("Right or middle drag", "pan"),
    ("Scroll, pinch", "zoom"),
    ("Double-click, R", "reset the camera"),
    ("1, 2, 3", "F0 presets: dielectric, moderate, metal"),
    ("E", "environment mapping on/off"),
    ("C", "compare the F0 presets side by side"),
    ("F12", "save a PNG of the 3D view (in the browser, a download)"),
    ("P", "show or hide the side panel"),
    ("Ctrl-Z, Ctrl-Shift-Z", "undo, redo a change of the settings (not of the camera)"),
    ("F1, H", "this help"),
];

impl ViewerApp {
    /// Save the view at `size`: a numbered file on the desktop, a download in the browser;
    /// refused before anything is allocated where it would pass the memory budget.
    pub(super) fn screenshot(&mut self, frame: &eframe::Frame, size: (u32, u32), prefix: &str) {
        let scene = self.drawable(self.settings.scene());
        let per_pixel = envmap_render::headless::picture_bytes_per_pixel(true, ViewerGpu::SAMPLES);
        let need = size.0 as u64 * size.1 as u64 * per_pixel + scene.dynamic_bytes(true);
        let budget = self.settings.memory_budget;
        if need > budget {
            let fmt = envmap_core::load::format_bytes;
            self.last_error = Some(format!(
                "a {}x{} picture takes about {} to make, over the memory budget of {}: a smaller size, \
                 or a larger budget in the panel's Memory section",
                size.0,
                size.1,
                fmt(need),
                fmt(budget)
            ));
            return;
        }
        #[cfg(target_arch = "wasm32")]
        {
            let _ = prefix;
            self.save_png(frame, &scene, size);
        }
        #[cfg(not(target_arch = "wasm32"))]
        self.save_file(frame, &scene, size, prefix);
    }

    /// Save the view at `size` as the next free `PREFIX-NNNN.png` in the screenshot folder.
    #[cfg(not(target_arch = "wasm32"))]
    fn save_file(
        &mut self,
        frame: &eframe::Frame,
        scene: &envmap_core::Scene,
        size: (u32, u32),
        prefix: &str,
    ) {
        let Some(rs) = frame.wgpu_render_state() else { return };
        let result = {
            let mut renderer = rs.renderer.write();
            match renderer.callback_resources.get_mut::<ViewerGpu>() {
                Some(gpu) => gpu
                    .render_image(&rs.device, &rs.queue, scene, &self.settings.camera, size)
                    .map_err(|e| e.to_string()),
                None => Err("no renderer".into()),
            }
        };
        match result.and_then(|img| {
            envmap_core::output::write_png_numbered(&img, &self.screenshot_dir, prefix)
                .map_err(|e| e.to_string())
        }) {
            Ok(path) => self.status = Some(format!("saved {}", path.display())),
            Err(e) => self.last_error = Some(e),
        }
    }

    pub(super) fn windows(&mut self, ctx: &egui::Context, frame: &eframe::Frame) {
        self.probe_window(ctx);
        self.truth_window(ctx);
        egui::Window::new("Help")
            .open(&mut self.show_help)
            .resizable(false)
            .anchor(egui::Align2::RIGHT_TOP, egui::vec2(-12.0, 12.0))
            .show(ctx, |ui| {
                ui.label("envmap shows how a cube map lights a reflective object:");
                ui.label("L_o = F·L_m + (1 − F)·L_d, with Schlick's F = F0 + (1 − F0)(1 − cos θ)^5.");
                ui.separator();
                egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                    for (key, what) in SHORTCUTS {
                        ui.strong(key);
                        ui.label(what);
                        ui.end_row();
                    }
                });
            });
        self.render_window(ctx, frame);
    }

    /// "Render…": a chosen size through the offscreen path.
    pub(super) fn render_window(&mut self, ctx: &egui::Context, frame: &eframe::Frame) {
        let mut open = self.show_render;
        let mut go = false;
        egui::Window::new("Render").open(&mut open).resizable(false).show(ctx, |ui| {
            let [w, h] = &mut self.settings.render_size;
            ui.horizontal(|ui| {
                ui.add(egui::DragValue::new(w).range(16..=16384).suffix(" px"));
                ui.label("×");
                ui.add(egui::DragValue::new(h).range(16..=16384).suffix(" px"));
            });
            #[cfg(not(target_arch = "wasm32"))]
            ui.label(format!("Saved as envmap-render-NNNN.png in {}", self.screenshot_dir.display()));
            #[cfg(target_arch = "wasm32")]
            ui.label("Saved as a download, envmap-WxH.png");
            go = ui.button("Render").clicked();
        });
        self.show_render = open && !go;
        if go {
            let [w, h] = self.settings.render_size;
            let max = frame.wgpu_render_state().map_or(8192, |rs| ViewerGpu::max_size(&rs.device));
            if w > max || h > max {
                self.last_error = Some(format!("{w}x{h} exceeds this GPU's largest texture, {max}x{max}"));
            } else {
                self.screenshot(frame, (w, h), "envmap-render");
            }
        }
    }
}
