//! The platform differences in opening files. On the desktop, native dialogs (rfd) and
//! drops give paths, loaded on a worker thread. In the browser there are no paths: async
//! pickers and drops hand over contents, which arrive later through the app's incoming
//! channel ([`ViewerApp::poll_loading`] takes them).
//!
//! In the browser each pick or drop is numbered when it starts: a read that finishes
//! after a newer request of its kind was made is dropped, so the last file chosen wins,
//! not the last read to finish. Sizes are checked against the memory budget before a
//! file is read.

use super::ViewerApp;
use crate::loader::Source;

/// A numbered request from an async pick or drop.
pub(crate) struct Incoming {
    /// Its number ([`ViewerApp::request`]).
    pub seq: u64,
    /// Whether it is a model's (else an environment's).
    pub model: bool,
    /// What to load.
    pub source: Source,
}

impl ViewerApp {
    /// Number a new request of one kind (`model` or environment), superseding earlier
    /// ones of that kind.
    pub(super) fn request(&mut self, model: bool) -> u64 {
        self.next_request += 1;
        self.newest_request[model as usize] = self.next_request;
        self.next_request
    }

    /// Whether `incoming` is still the newest request of its kind.
    pub(super) fn is_newest(&self, incoming: &Incoming) -> bool {
        self.newest_request[incoming.model as usize] == incoming.seq
    }
}

/// A browser file's contents, on their way.
#[cfg(target_arch = "wasm32")]
type Read<'a> = std::pin::Pin<Box<dyn std::future::Future<Output = Result<Vec<u8>, String>> + 'a>>;

/// Read browser files whose sizes fit `budget` (a size is known before reading), or
/// say which one does not.
#[cfg(target_arch = "wasm32")]
async fn read_within(
    files: Vec<(String, u64, Read<'_>)>,
    budget: u64,
) -> Result<Vec<(String, Vec<u8>)>, String> {
    let total: u64 = files.iter().map(|(_, size, _)| size).sum();
    if total > budget {
        return Err(format!(
            "{}: {} in all, over the memory budget of {}; raise it in the panel's Memory section",
            files.iter().map(|(n, _, _)| n.as_str()).collect::<Vec<_>>().join(", "),
            envmap_core::load::format_bytes(total),
            envmap_core::load::format_bytes(budget)
        ));
    }
    let mut out = Vec::new();
    for (name, _, read) in files {
        out.push((name.clone(), read.await.map_err(|e| format!("{name}: cannot read the file: {e}"))?));
    }
    Ok(out)
}

impl ViewerApp {
    /// The buttons that open an environment: a file or a folder on the desktop, one or six
    /// files in the browser.
    pub(super) fn open_environment_buttons(&mut self, ui: &mut egui::Ui, now: f64) {
        #[cfg(target_arch = "wasm32")]
        if ui.button("Open files…").on_hover_text("One cross, strip or 2:1 panorama, or six faces").clicked()
        {
            let (tx, ctx, seq, budget) = (
                self.incoming_tx.clone(),
                ui.ctx().clone(),
                self.request(false),
                self.settings.memory_budget,
            );
            wasm_bindgen_futures::spawn_local(async move {
                let picked = rfd::AsyncFileDialog::new()
                    .add_filter("environments", &["png", "jpg", "jpeg", "hdr", "exr", "ktx2"])
                    .pick_files()
                    .await;
                if let Some(handles) = picked {
                    let reads = handles
                        .iter()
                        .map(|h| {
                            let read: Read = Box::pin(async move { Ok(h.read().await) });
                            (h.file_name(), h.inner().size() as u64, read)
                        })
                        .collect();
                    let source = match read_within(reads, budget).await {
                        Ok(files) => Source::Files(files),
                        Err(e) => Source::Failed(e),
                    };
                    let _ = tx.send(Incoming { seq, model: false, source });
                    ctx.request_repaint();
                }
            });
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            if ui
                .button("Open file…")
                .on_hover_text("A cross, strip or 2:1 panorama image, or a KTX2 cube map")
                .clicked()
                && let Some(path) = rfd::FileDialog::new()
                    .add_filter("environments", &["png", "jpg", "jpeg", "hdr", "exr", "ktx2"])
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
            let (tx, ctx, seq, budget) =
                (self.incoming_tx.clone(), ui.ctx().clone(), self.request(true), self.settings.memory_budget);
            wasm_bindgen_futures::spawn_local(async move {
                if let Some(h) =
                    rfd::AsyncFileDialog::new().add_filter("glTF", &["gltf", "glb"]).pick_file().await
                {
                    let read: Read = Box::pin(async { Ok(h.read().await) });
                    let source =
                        match read_within(vec![(h.file_name(), h.inner().size() as u64, read)], budget).await
                        {
                            Ok(mut files) => {
                                let (name, bytes) = files.remove(0);
                                Source::ModelBytes(name, bytes)
                            }
                            Err(e) => Source::Failed(e),
                        };
                    let _ = tx.send(Incoming { seq, model: true, source });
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
            // The browser hands over contents, not paths: check the sizes, read them all,
            // then load (unless a newer drop of the same kind came meanwhile).
            let model = dropped.len() == 1 && Source::is_model_name(&dropped[0].path().display().to_string());
            let (tx, ctx, seq, budget) = (
                self.incoming_tx.clone(),
                ui.ctx().clone(),
                self.request(model),
                self.settings.memory_budget,
            );
            wasm_bindgen_futures::spawn_local(async move {
                let reads = dropped
                    .iter()
                    .map(|f| {
                        let size = f.web_file().map_or(0, |w| w.size() as u64);
                        (f.path().display().to_string(), size, f.bytes_async())
                    })
                    .collect();
                let source = match read_within(reads, budget).await {
                    Ok(mut files) if model => {
                        let (name, bytes) = files.remove(0);
                        Source::ModelBytes(name, bytes)
                    }
                    Ok(files) => Source::Files(files),
                    Err(e) => Source::Failed(e),
                };
                let _ = tx.send(Incoming { seq, model, source });
                ctx.request_repaint();
            });
            let _ = now;
        }
    }
}
