//! The platform differences in opening files. On the desktop, native dialogs (rfd) and
//! drops give paths, loaded on a worker thread; where no dialog can be shown, the path
//! field takes over. In the browser there are no paths: the page's own file chooser (a
//! hidden file input), drops and fetched examples hand over contents, which arrive later
//! through the app's incoming channel ([`ViewerApp::poll_loading`] takes them).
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

/// What files read in the browser load as: a model (the first file), an environment, or
/// why they could not be read.
#[cfg(target_arch = "wasm32")]
fn source_of(read: Result<Vec<(String, Vec<u8>)>, String>, model: bool) -> Source {
    match read {
        Ok(mut files) if model && !files.is_empty() => {
            let (name, bytes) = files.remove(0);
            Source::ModelBytes(name, bytes)
        }
        Ok(files) => Source::Files(files),
        Err(e) => Source::Failed(e),
    }
}

/// A JavaScript error as words.
#[cfg(target_arch = "wasm32")]
fn js_error(e: wasm_bindgen::JsValue) -> String {
    e.as_string().unwrap_or_else(|| format!("{e:?}"))
}

/// The bytes at `url`, relative to the page.
#[cfg(target_arch = "wasm32")]
pub(crate) async fn fetch(url: &str) -> Result<Vec<u8>, String> {
    use wasm_bindgen::JsCast;
    use wasm_bindgen_futures::JsFuture;
    let window = web_sys::window().ok_or("no window")?;
    let response = JsFuture::from(window.fetch_with_str(url)).await.map_err(js_error)?;
    let response: web_sys::Response = response.dyn_into().map_err(js_error)?;
    if !response.ok() {
        return Err(format!("HTTP {}", response.status()));
    }
    let buffer = JsFuture::from(response.array_buffer().map_err(js_error)?).await.map_err(js_error)?;
    Ok(js_sys::Uint8Array::new(&buffer).to_vec())
}

/// How long a native dialog that was really shown takes at least: one that comes back
/// sooner found no portal or zenity to show it (rfd says nothing else).
#[cfg(not(target_arch = "wasm32"))]
const NO_DIALOG: std::time::Duration = std::time::Duration::from_millis(300);

impl ViewerApp {
    /// The buttons that open an environment: a file or a folder on the desktop, one or six
    /// files in the browser.
    pub(super) fn open_environment_buttons(&mut self, ui: &mut egui::Ui, now: f64) {
        #[cfg(target_arch = "wasm32")]
        {
            let r = ui.button("Open files…").on_hover_text("One cross, strip or 2:1 panorama, or six faces");
            self.open_files_rect = Some(r.rect);
            if r.clicked() {
                self.pick_in_browser(ui.ctx(), false);
            }
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            if ui
                .button("Open file…")
                .on_hover_text("A cross, strip or 2:1 panorama image, or a KTX2 cube map")
                .clicked()
            {
                let asked = web_time::Instant::now();
                let picked = rfd::FileDialog::new()
                    .add_filter("environments", &["png", "jpg", "jpeg", "hdr", "exr", "ktx2"])
                    .pick_file();
                self.picked(ui.ctx(), picked, asked, now);
            }
            if ui.button("Open folder…").on_hover_text("Six faces: posx…negz, px…nz or right…back").clicked()
            {
                let asked = web_time::Instant::now();
                let picked = rfd::FileDialog::new().pick_folder();
                self.picked(ui.ctx(), picked, asked, now);
            }
        }
        let _ = now;
    }

    /// Open what a native dialog gave; where none could be shown, say so and hand the
    /// keys to the path field.
    #[cfg(not(target_arch = "wasm32"))]
    fn picked(
        &mut self,
        ctx: &egui::Context,
        picked: Option<std::path::PathBuf>,
        asked: web_time::Instant,
        now: f64,
    ) {
        match picked {
            Some(path) => self.open_path(ctx, path.display().to_string(), now),
            None if asked.elapsed() < NO_DIALOG => {
                self.last_error = Some(
                    "no file dialog can be shown here (no desktop portal or zenity): type or paste \
                     the path in the field under the buttons, or drop the file onto the window"
                        .into(),
                );
                self.focus_path = true;
            }
            // Cancelled.
            None => {}
        }
    }

    /// The button that opens a glTF model.
    pub(super) fn open_model_button(&mut self, ui: &mut egui::Ui, now: f64) {
        #[cfg(not(target_arch = "wasm32"))]
        if ui.button("Open model…").on_hover_text("A glTF model: .gltf or .glb").clicked() {
            let asked = web_time::Instant::now();
            let picked = rfd::FileDialog::new().add_filter("glTF", &["gltf", "glb"]).pick_file();
            self.picked(ui.ctx(), picked, asked, now);
        }
        #[cfg(target_arch = "wasm32")]
        if ui.button("Open model…").on_hover_text("A .glb, or a .gltf with embedded data").clicked() {
            self.pick_in_browser(ui.ctx(), true);
        }
        let _ = now;
    }

    /// Show the browser's own file chooser, with no box of ours in between: a hidden file
    /// input, clicked within the user's click (the browser allows a chooser for a few
    /// seconds after one). The files load as soon as they are chosen.
    #[cfg(target_arch = "wasm32")]
    fn pick_in_browser(&mut self, ctx: &egui::Context, model: bool) {
        use wasm_bindgen::JsCast;
        let (tx, ctx, seq, budget) =
            (self.incoming_tx.clone(), ctx.clone(), self.request(model), self.settings.memory_budget);
        let accept = if model { ".gltf,.glb" } else { ".png,.jpg,.jpeg,.hdr,.exr,.ktx2" };
        let shown = (|| -> Result<(), String> {
            let doc = web_sys::window().and_then(|w| w.document()).ok_or("no document")?;
            let input: web_sys::HtmlInputElement = match doc.get_element_by_id("envmap-file-input") {
                Some(e) => e.dyn_into().map_err(|_| "envmap-file-input is not an input")?,
                None => {
                    let e: web_sys::HtmlInputElement =
                        doc.create_element("input").map_err(js_error)?.dyn_into().map_err(|_| "no input")?;
                    e.set_type("file");
                    e.set_id("envmap-file-input");
                    e.style().set_property("display", "none").map_err(js_error)?;
                    doc.body().ok_or("no body")?.append_child(&e).map_err(js_error)?;
                    e
                }
            };
            input.set_accept(accept);
            input.set_multiple(!model);
            // So that choosing the same file again is a change too.
            input.set_value("");
            let chosen = input.clone();
            let on_change = wasm_bindgen::closure::Closure::once_into_js(move || {
                let Some(list) = chosen.files() else { return };
                let files: Vec<web_sys::File> = (0..list.length()).filter_map(|k| list.get(k)).collect();
                wasm_bindgen_futures::spawn_local(async move {
                    let reads = files
                        .iter()
                        .map(|f| {
                            let read: Read = Box::pin(async move {
                                let buffer = wasm_bindgen_futures::JsFuture::from(f.array_buffer())
                                    .await
                                    .map_err(js_error)?;
                                Ok(js_sys::Uint8Array::new(&buffer).to_vec())
                            });
                            (f.name(), f.size() as u64, read)
                        })
                        .collect();
                    let source = source_of(read_within(reads, budget).await, model);
                    let _ = tx.send(Incoming { seq, model, source });
                    ctx.request_repaint();
                });
            });
            input.set_onchange(Some(on_change.unchecked_ref()));
            input.click();
            Ok(())
        })();
        if let Err(e) = shown {
            self.last_error = Some(format!("cannot show the file chooser: {e}"));
        }
    }

    /// Load what was dropped onto the window this frame: a model, a folder of faces or an
    /// environment image.
    pub(super) fn take_dropped_files(&mut self, ui: &egui::Ui) {
        let (dropped, now) = ui.input(|i| (i.raw.dropped_files.clone(), i.time));
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(file) = dropped.first() {
            // A model, a folder of faces or an environment image: the path says which.
            self.open_path(ui.ctx(), file.path().display().to_string(), now);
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
                let source = source_of(read_within(reads, budget).await, model);
                let _ = tx.send(Incoming { seq, model, source });
                ctx.request_repaint();
            });
            let _ = now;
        }
    }
}
