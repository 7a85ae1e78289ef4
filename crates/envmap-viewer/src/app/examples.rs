//! The bundled examples: the environments and models of `tests/data`, offered in a menu.
//!
//! On the desktop they are found where the source is (the current folder or one above
//! it, the executable's folders, then the folder the viewer was built from); the menu
//! lists those present. The browser build ships the small ones beside the page
//! (`examples/`, written by `scripts/web-build.sh`) and fetches them from there.

use super::ViewerApp;

/// One bundled example.
pub struct Example {
    /// Its name in the menu.
    pub name: &'static str,
    /// Where it is under `tests/data`: a file, or a folder of six faces.
    pub path: &'static str,
    /// The faces' files, for a folder (the browser fetches each).
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    pub faces: bool,
    /// Whether it is a glTF model (else an environment).
    pub model: bool,
    /// Whether the browser build ships it (the small ones).
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    pub web: bool,
}

const fn env(name: &'static str, path: &'static str, faces: bool, web: bool) -> Example {
    Example { name, path, faces, model: false, web }
}

const fn model(name: &'static str, path: &'static str, web: bool) -> Example {
    Example { name, path, faces: false, model: true, web }
}

/// The examples, environments first.
pub const EXAMPLES: [Example; 9] = [
    env("Creek (six JPEG faces)", "cubemaps/Creek", true, true),
    env("Saint Lazarus Church (six faces)", "cubemaps/SaintLazarusChurch", true, true),
    env("Ryfjallet (a cross)", "cubemaps/single-image/Ryfjallet_cubemap.png", false, false),
    env("Venice sunset (HDR panorama)", "hdri/venice_sunset_1k.hdr", false, true),
    env("Royal esplanade (HDR)", "hdri/royal_esplanade_1k.hdr", false, false),
    env("Dresden square (HDR)", "hdri/dresden_square_1k.hdr", false, false),
    model("Fox (glTF, textured)", "gltf/Fox/Fox.glb", true),
    model("Textured box (glTF)", "gltf/BoxTextured/BoxTextured.glb", true),
    model("Box (glTF)", "gltf/Box/Box.glb", true),
];

/// The face files of a folder example, in the order the loader names them.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
pub const FACE_FILES: [&str; 6] = ["posx.jpg", "negx.jpg", "posy.jpg", "negy.jpg", "posz.jpg", "negz.jpg"];

/// The folder holding the examples (`tests/data`), if one is found: looked for once (the
/// menu is drawn every frame).
#[cfg(not(target_arch = "wasm32"))]
pub fn data_dir() -> Option<std::path::PathBuf> {
    static FOUND: std::sync::OnceLock<Option<std::path::PathBuf>> = std::sync::OnceLock::new();
    FOUND.get_or_init(find_data_dir).clone()
}

#[cfg(not(target_arch = "wasm32"))]
fn find_data_dir() -> Option<std::path::PathBuf> {
    use std::path::PathBuf;
    let mut starts: Vec<PathBuf> = Vec::new();
    if let Ok(dir) = std::env::current_dir() {
        starts.push(dir);
    }
    if let Ok(exe) = std::env::current_exe() {
        starts.extend(exe.parent().map(PathBuf::from));
    }
    // Where the viewer was built from (a `cargo install --path .` keeps its source).
    starts.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    starts
        .iter()
        .flat_map(|s| s.ancestors().take(5))
        .map(|d| d.join("tests/data"))
        .find(|d| d.join("cubemaps/Creek").is_dir())
}

impl Example {
    /// Where this example is here: its path on the desktop, its folder beside the page
    /// in the browser; or why it cannot be opened here.
    fn location(&self) -> Result<String, &'static str> {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let p = data_dir().map(|d| d.join(self.path)).filter(|p| p.exists());
            p.map(|p| p.display().to_string())
                .ok_or("not found: the examples come with the source (tests/data); run from its folder")
        }
        #[cfg(target_arch = "wasm32")]
        {
            if self.web {
                Ok(format!("examples/{}", self.path))
            } else {
                Err("too large to ship with the page: open it from the desktop viewer")
            }
        }
    }
}

impl ViewerApp {
    /// The Examples menu.
    pub(super) fn examples_menu(&mut self, ui: &mut egui::Ui) {
        let r = ui.menu_button("Examples", |ui| {
            ui.set_min_width(240.0);
            for (k, group) in ["Environments", "Models"].into_iter().enumerate() {
                ui.label(egui::RichText::new(group).weak());
                for e in EXAMPLES.iter().filter(|e| e.model == (k == 1)) {
                    let at = e.location();
                    let mut b = ui.add_enabled(at.is_ok(), egui::Button::new(e.name));
                    if let Err(why) = at {
                        b = b.on_disabled_hover_text(why);
                    }
                    if b.clicked() {
                        // Enabled only where it is found.
                        let _ = self.open(e);
                        ui.close();
                    }
                }
            }
        });
        r.response.on_hover_text("The environments and models that come with envmap");
    }

    /// Open the example named `name` (as in the menu), or say why not.
    pub fn open_example(&mut self, name: &str) -> Result<(), String> {
        let e =
            EXAMPLES.iter().find(|e| e.name == name).ok_or_else(|| format!("no example named {name:?}"))?;
        self.open(e).map_err(|why| format!("{name}: {why}"))
    }

    /// Open `e` from where it is here.
    fn open(&mut self, e: &Example) -> Result<(), &'static str> {
        let at = e.location()?;
        let ctx = self.ctx.clone();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let now = ctx.input(|i| i.time);
            self.open_path(&ctx, at, now);
        }
        #[cfg(target_arch = "wasm32")]
        self.fetch_example(&ctx, e, at);
        ctx.request_repaint();
        Ok(())
    }

    /// Open a path: a model by its extension, else an environment.
    pub(super) fn open_path(&mut self, ctx: &egui::Context, path: String, now: f64) {
        if crate::loader::Source::is_model_name(&path) {
            self.settings.material.f0_from_model = true;
            self.load_model(ctx, path, now);
        } else {
            self.load(ctx, path, now);
        }
    }

    /// Fetch a shipped example from `at` beside the page, then load it as a dropped file.
    #[cfg(target_arch = "wasm32")]
    fn fetch_example(&mut self, ctx: &egui::Context, e: &Example, at: String) {
        use crate::loader::Source;
        let (tx, ctx, seq) = (self.incoming_tx.clone(), ctx.clone(), self.request(e.model));
        let (faces, model, name) = (e.faces, e.model, e.name);
        wasm_bindgen_futures::spawn_local(async move {
            let urls: Vec<String> =
                if faces { FACE_FILES.iter().map(|f| format!("{at}/{f}")).collect() } else { vec![at] };
            let mut files = Vec::new();
            let mut failed = None;
            for url in urls {
                match super::files::fetch(&url).await {
                    Ok(bytes) => files.push((url.rsplit('/').next().unwrap_or(&url).to_string(), bytes)),
                    Err(err) => {
                        failed = Some(format!("{name}: cannot fetch {url}: {err}"));
                        break;
                    }
                }
            }
            let source = match failed {
                Some(e) => Source::Failed(e),
                None if model => {
                    let (file, bytes) = files.remove(0);
                    Source::ModelBytes(file, bytes)
                }
                None => Source::Files(files),
            };
            let _ = tx.send(super::files::Incoming { seq, model, source });
            ctx.request_repaint();
        });
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;

    #[test]
    fn every_example_is_in_the_repository_and_the_shipped_ones_are_small() {
        let dir = data_dir().expect("tests/data is found from the source tree");
        let mut shipped = 0;
        for e in &EXAMPLES {
            let p = dir.join(e.path);
            assert!(p.exists(), "{}: {} is missing", e.name, p.display());
            if e.faces {
                for f in FACE_FILES {
                    assert!(p.join(f).is_file(), "{}: no {f}", e.name);
                }
            }
            if e.web {
                shipped += if e.faces {
                    FACE_FILES.iter().map(|f| std::fs::metadata(p.join(f)).unwrap().len()).sum::<u64>()
                } else {
                    std::fs::metadata(&p).unwrap().len()
                };
            }
        }
        // The page's examples download with it on demand: keep them to a few megabytes.
        assert!(shipped < 4 << 20, "the shipped examples take {shipped} bytes");
        // And the web build copies each one it ships.
        let script = std::fs::read_to_string(dir.join("../../scripts/web-build.sh")).unwrap();
        for e in EXAMPLES.iter().filter(|e| e.web) {
            assert!(script.contains(e.path), "scripts/web-build.sh does not ship {}", e.path);
        }
    }
}
