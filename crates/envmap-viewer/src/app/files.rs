//! The platform differences in opening files. On the desktop, native dialogs (rfd) and
//! drops give paths, loaded on a worker thread. In the browser there are no paths: async
//! pickers and drops hand over contents, which arrive later through the app's incoming
//! channel ([`ViewerApp::poll_loading`] takes them).

use super::ViewerApp;
use crate::loader::Source;

impl ViewerApp {
    /// The buttons that open an environment: a file or a folder on the desktop, one or six
    /// files in the browser.
    pub(super) fn open_environment_buttons(&mut self, ui: &mut egui::Ui, now: f64) {
        #[cfg(target_arch = "wasm32")]
        if ui.button("Open files…").on_hover_text("One cross, strip or 2:1 panorama, or six faces").clicked()
        {
            let tx = self.incoming_tx.clone();
            let ctx = ui.ctx().clone();
            wasm_bindgen_futures::spawn_local(async move {
                let picked = rfd::AsyncFileDialog::new()
                    .add_filter("images", &["png", "jpg", "jpeg", "hdr", "exr"])
                    .pick_files()
                    .await;
                if let Some(handles) = picked {
                    let mut files = Vec::new();
                    for h in handles {
                        files.push((h.file_name(), h.read().await));
                    }
                    let _ = tx.send(Source::Files(files));
                    ctx.request_repaint();
                }
            });
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            if ui.button("Open file…").on_hover_text("A cross, strip or 2:1 panorama image").clicked()
                && let Some(path) = rfd::FileDialog::new()
                    .add_filter("images", &["png", "jpg", "jpeg", "hdr", "exr"])
                    .pick_file()
            {
                self.load(ui.ctx(), path.display().to_string(), now);
            }
            if ui.button("Open folder…").on_hover_text("Six faces: posx…negz, px…nz or right…back").clicked()
                && let Some(path) = rfd::FileDialog::new().pick_folder()
            {
                self.load(ui.ctx(), path.display().to_string(), now);
            }
        }
        let _ = now;
    }

    /// The button that opens a glTF model.
    pub(super) fn open_model_button(&mut self, ui: &mut egui::Ui, now: f64) {
        #[cfg(not(target_arch = "wasm32"))]
        if ui.button("Open model…").on_hover_text("A glTF model: .gltf or .glb").clicked()
            && let Some(path) = rfd::FileDialog::new().add_filter("glTF", &["gltf", "glb"]).pick_file()
        {
            self.settings.material.f0_from_model = true;
            self.load_model(ui.ctx(), path.display().to_string(), now);
        }
        #[cfg(target_arch = "wasm32")]
        if ui.button("Open model…").on_hover_text("A .glb, or a .gltf with embedded data").clicked() {
            let tx = self.incoming_tx.clone();
            let ctx = ui.ctx().clone();
            wasm_bindgen_futures::spawn_local(async move {
                if let Some(h) =
                    rfd::AsyncFileDialog::new().add_filter("glTF", &["gltf", "glb"]).pick_file().await
                {
                    let _ = tx.send(Source::ModelBytes(h.file_name(), h.read().await));
                    ctx.request_repaint();
                }
            });
        }
        let _ = now;
    }

    /// Load what was dropped onto the window this frame: a model, a folder of faces or an
    /// environment image.
    pub(super) fn take_dropped_files(&mut self, ui: &egui::Ui) {
        let (dropped, now) = ui.input(|i| (i.raw.dropped_files.clone(), i.time));
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(file) = dropped.first() {
            // A model, a folder of faces or an environment image: the path says which.
            let path = file.path().display().to_string();
            if Source::is_model_name(&path) {
                self.settings.material.f0_from_model = true;
                self.load_model(ui.ctx(), path, now);
            } else {
                self.load(ui.ctx(), path, now);
            }
        }
        #[cfg(target_arch = "wasm32")]
        if !dropped.is_empty() {
            // The browser hands over contents, not paths: read them all, then load.
            let tx = self.incoming_tx.clone();
            let ctx = ui.ctx().clone();
            wasm_bindgen_futures::spawn_local(async move {
                let mut files = Vec::new();
                for f in &dropped {
                    let name = f.path().display().to_string();
                    if let Ok(bytes) = f.bytes_async().await {
                        files.push((name, bytes));
                    }
                }
                let source = match files.as_slice() {
                    [(name, bytes)] if Source::is_model_name(name) => {
                        Source::ModelBytes(name.clone(), bytes.clone())
                    }
                    _ => Source::Files(files),
                };
                let _ = tx.send(source);
                ctx.request_repaint();
            });
            let _ = now;
        }
    }
}
