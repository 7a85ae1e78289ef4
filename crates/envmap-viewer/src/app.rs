//! The viewer's UI: a side panel of controls, the 3D view, and a status line.

use crate::gpu_view::{ViewCallback, ViewerGpu};
use crate::loader::{Loaded, Loading, Poll, Source};
use crate::settings::{ObjectChoice, Settings};
use envmap_core::tonemap::ToneMapper;
use envmap_core::{F0, F0Preset, Material, Needs, OrbitCamera, PreparedEnvironment, Scene, Shape};
use std::path::PathBuf;

/// How the viewer starts.
#[derive(Clone, Debug, Default)]
pub struct ViewerOptions {
    /// Open this environment instead of the remembered one.
    pub env: Option<String>,
    /// Show this object instead of the remembered one (`None` inside: no object).
    pub object: Option<Option<Shape>>,
    /// Open this glTF model (`.gltf` or `.glb`) as the object.
    pub model: Option<String>,
    /// Use this F0 instead of the remembered one.
    pub f0: Option<F0>,
    /// Use this roughness instead of the remembered one.
    pub roughness: Option<f32>,
    /// Use this exposure (EV) instead of the remembered one.
    pub exposure: Option<f32>,
    /// Use this tone mapper instead of the remembered one.
    pub tonemap: Option<ToneMapper>,
    /// Use this environment rotation (degrees) instead of the remembered one.
    pub env_rotation_deg: Option<f32>,
    /// Close after this many frames (smoke tests).
    pub quit_after_frames: Option<u64>,
    /// Ignore remembered settings.
    pub fresh: bool,
    /// Where screenshots go (default: the current folder).
    pub screenshot_dir: Option<PathBuf>,
}

/// What the status line says about the environment on screen.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvInfo {
    /// Where it came from.
    pub label: String,
    /// Face size.
    pub size: u32,
    /// Linear float texels.
    pub hdr: bool,
}

/// The keyboard and mouse shortcuts, shown in the help window.
pub const SHORTCUTS: [(&str, &str); 10] = [
    ("Left drag", "orbit"),
    ("Right or middle drag", "pan"),
    ("Scroll, pinch", "zoom"),
    ("Double-click, R", "reset the camera"),
    ("1, 2, 3", "F0 presets: dielectric, moderate, metal"),
    ("E", "environment mapping on/off"),
    ("C", "compare the F0 presets side by side"),
    ("F12", "save a screenshot of the 3D view"),
    ("P", "show or hide the side panel"),
    ("F1, H", "this help"),
];

/// The envmap viewer.
pub struct ViewerApp {
    settings: Settings,
    loading: Option<Loading>,
    env: Option<EnvInfo>,
    last_error: Option<String>,
    status: Option<String>,
    gpu_ready: bool,
    frames: u64,
    quit_after: Option<u64>,
    dt_history: Vec<f32>,
    show_help: bool,
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    show_render: bool,
    env_text: String,
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    screenshot_dir: PathBuf,
    view_rect: Option<egui::Rect>,
    take_screenshot: bool,
    // Files picked or dropped in the browser arrive here from async tasks.
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    incoming_tx: std::sync::mpsc::Sender<Source>,
    incoming: std::sync::mpsc::Receiver<Source>,
    // The environment on screen, as prepared so far (a cheap, shared clone): parts a
    // changed scene needs are prepared from it off the UI thread.
    prepared: Option<PreparedEnvironment>,
    // That preparation, when one runs.
    preparing: Option<Loading>,
    backend: String,
    // The adapter, for what the CPU must prepare on it.
    adapter: Option<wgpu::Adapter>,
    ctx: egui::Context,
    // The loaded model's label, centre and radius, for framing the camera.
    model: Option<(String, glam::Vec3, f32)>,
    model_warnings: Vec<String>,
}

impl ViewerApp {
    /// Build the viewer inside eframe: restore settings, set up the GPU side, and load the
    /// environment.
    pub fn new(cc: &eframe::CreationContext<'_>, options: ViewerOptions) -> Self {
        let stored: Option<Settings> =
            if options.fresh { None } else { cc.storage.and_then(|s| eframe::get_value(s, eframe::APP_KEY)) };
        let mut settings = stored.unwrap_or_default().sanitized();
        if let Some(env) = &options.env {
            settings.env = env.clone();
        }
        if let Some(object) = options.object {
            settings.object = ObjectChoice::from_shape(object);
        }
        if let Some(f0) = options.f0 {
            settings.material.f0 = f0;
        }
        settings.material.roughness = options.roughness.unwrap_or(settings.material.roughness);
        settings.exposure = options.exposure.unwrap_or(settings.exposure);
        settings.tonemap = options.tonemap.unwrap_or(settings.tonemap);
        settings.env_rotation_deg = options.env_rotation_deg.unwrap_or(settings.env_rotation_deg);
        // Flags are checked by the CLI; this keeps a caller's nonsense from the renderer.
        let settings = settings.sanitized();
        let (incoming_tx, incoming) = std::sync::mpsc::channel();
        let mut app = ViewerApp {
            incoming_tx,
            incoming,
            prepared: None,
            preparing: None,
            backend: cc
                .wgpu_render_state
                .as_ref()
                .map_or_else(|| "none".into(), |rs| format!("{:?}", rs.adapter.get_info().backend)),
            adapter: cc.wgpu_render_state.as_ref().map(|rs| rs.adapter.clone()),
            ctx: cc.egui_ctx.clone(),
            model: None,
            model_warnings: Vec::new(),
            env_text: settings.env.clone(),
            settings,
            loading: None,
            env: None,
            last_error: None,
            status: None,
            gpu_ready: false,
            frames: 0,
            quit_after: options.quit_after_frames,
            dt_history: Vec::new(),
            show_help: false,
            show_render: false,
            screenshot_dir: options.screenshot_dir.unwrap_or_else(|| PathBuf::from(".")),
            view_rect: None,
            take_screenshot: false,
        };
        match &cc.wgpu_render_state {
            Some(rs) => match ViewerGpu::new(&rs.adapter, &rs.device, &rs.queue, rs.target_format) {
                Ok(gpu) => {
                    rs.renderer.write().callback_resources.insert(gpu);
                    app.gpu_ready = true;
                }
                Err(e) => app.last_error = Some(format!("cannot start the renderer: {e}")),
            },
            None => app.last_error = Some("this viewer needs the wgpu renderer, which did not start".into()),
        }
        if app.gpu_ready {
            // The built-in sky first, so that the view is never empty; then what was asked.
            let wanted = app.settings.env.clone();
            let sky = envmap_core::builtin::sky(512);
            let sky = PreparedEnvironment::with(sky, app.cpu_needs(false));
            app.install(cc.wgpu_render_state.as_ref(), &sky, "builtin:sky");
            if wanted != "builtin:sky" {
                app.load(&cc.egui_ctx, wanted, 0.0);
            }
            // A model asked for, or the one shown last time.
            let model = options.model.clone().or_else(|| {
                (app.settings.object == ObjectChoice::Model).then(|| app.settings.model.clone()).flatten()
            });
            if app.settings.object == ObjectChoice::Model {
                // Until it has loaded, show the sphere.
                app.settings.object = ObjectChoice::Sphere;
            }
            if let Some(path) = model {
                app.queue_model(path, options.f0.is_none());
            }
        }
        app
    }

    /// The current settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Change the settings (the view follows on the next frame).
    pub fn settings_mut(&mut self) -> &mut Settings {
        &mut self.settings
    }

    /// The environment on screen.
    pub fn environment(&self) -> Option<&EnvInfo> {
        self.env.as_ref()
    }

    /// The last error shown to the user.
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// Whether an environment is being loaded.
    pub fn is_loading(&self) -> bool {
        self.loading.is_some()
    }

    /// Where the 3D view was drawn last frame, in points.
    pub fn view_rect(&self) -> Option<egui::Rect> {
        self.view_rect
    }

    /// Frames shown so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Start loading `spec` in the background; the current environment stays meanwhile.
    pub fn load(&mut self, ctx: &egui::Context, spec: String, now: f64) {
        self.load_source(ctx, Source::Spec(spec), now);
    }

    /// Start loading the glTF model at `path`; `model_f0` takes F0 from its materials.
    pub fn load_model(&mut self, ctx: &egui::Context, path: String, now: f64) {
        self.load_source(ctx, Source::ModelPath(path), now);
    }

    /// Queue a model load to start on the next frame (a second load may be running).
    fn queue_model(&mut self, path: String, model_f0: bool) {
        self.settings.material.f0_from_model = model_f0;
        let _ = self.incoming_tx.send(Source::ModelPath(path));
        self.ctx.request_repaint();
    }

    /// The loaded model: label, vertices and triangles.
    pub fn model_info(&self) -> Option<&str> {
        self.model.as_ref().map(|(l, _, _)| l.as_str())
    }

    /// The camera framing the current object, at the current angles.
    fn framed(&self, camera: OrbitCamera) -> OrbitCamera {
        match (&self.model, self.settings.object) {
            (Some((_, c, r)), ObjectChoice::Model) => camera.framing(*c, *r),
            _ => camera.framing(glam::Vec3::ZERO, 1.0),
        }
    }

    /// Ask for a new frame (after a change from outside the UI).
    pub fn request_repaint(&self) {
        self.ctx.request_repaint();
    }

    /// Start loading `spec`, from outside a frame (the page's JavaScript API).
    pub fn request_load(&mut self, spec: String) {
        let (ctx, now) = (self.ctx.clone(), self.ctx.input(|i| i.time));
        self.load(&ctx, spec, now);
    }

    /// Start loading `source` in the background; the current environment stays meanwhile.
    pub fn load_source(&mut self, ctx: &egui::Context, source: Source, now: f64) {
        self.env_text = source.label();
        // The harmonics are prepared with the load when the scene shows diffuse light; what
        // depends on the format (the fallback chains) follows once the file is decoded.
        let needs = Needs { sh9: self.cpu_needs(false).sh9, ..Needs::NOTHING };
        self.loading = Some(Loading::start(source, needs, now, ctx));
    }

    /// The wgpu backend the viewer runs on ("Vulkan", "BrowserWebGpu", "Gl", …).
    pub fn backend(&self) -> &str {
        &self.backend
    }

    /// The colour of the environment straight behind the camera, as 8-bit sRGB: what the
    /// centre of a mirror sphere must show (the browser test's oracle).
    #[cfg(target_arch = "wasm32")]
    pub fn sky_behind_camera(&self) -> Option<[u8; 3]> {
        let cube = self.prepared.as_ref()?.cube();
        let cam = &self.settings.camera;
        Some(envmap_core::color::linear_to_srgb8(cube.sample((cam.eye() - cam.target).normalize())))
    }

    fn install_model(&mut self, rs: Option<&egui_wgpu::RenderState>, model: &envmap_core::model::Model) {
        let Some(rs) = rs else { return };
        let mut renderer = rs.renderer.write();
        let Some(gpu) = renderer.callback_resources.get_mut::<ViewerGpu>() else { return };
        match gpu.set_model(&rs.device, &rs.queue, model) {
            Ok(()) => {
                let label = format!(
                    "{} ({} vertices, {} triangles)",
                    model.label,
                    model.vertex_count(),
                    model.triangle_count()
                );
                self.model = Some((label, model.center(), model.radius()));
                self.model_warnings = model.warnings.clone();
                self.settings.model = Some(model.label.clone());
                self.settings.object = ObjectChoice::Model;
                self.settings.camera = self.framed(self.settings.camera);
                self.last_error = None;
            }
            Err(e) => self.last_error = Some(e.to_string()),
        }
    }

    fn install(&mut self, rs: Option<&egui_wgpu::RenderState>, env: &PreparedEnvironment, spec: &str) {
        let Some(rs) = rs else { return };
        let mut renderer = rs.renderer.write();
        let Some(gpu) = renderer.callback_resources.get_mut::<ViewerGpu>() else { return };
        match gpu.set_environment(&rs.device, &rs.queue, env) {
            Ok(()) => {
                self.prepared = Some(env.clone());
                let cube = env.cube();
                self.env = Some(EnvInfo { label: spec.to_string(), size: cube.size(), hdr: cube.is_hdr() });
                self.settings.env = spec.to_string();
                self.env_text = spec.to_string();
                self.last_error = None;
            }
            Err(e) => self.last_error = Some(e.to_string()),
        }
    }

    /// What the CPU must prepare of an environment (HDR or not) for the current settings,
    /// the compare mode's panes included.
    fn cpu_needs(&self, hdr: bool) -> Needs {
        let Some(adapter) = &self.adapter else { return Needs::NOTHING };
        let mut scene = self.settings.scene();
        let needs = envmap_render::environment::cpu_needs(adapter, &scene, hdr);
        scene.material.env_mapping = true;
        needs.union(envmap_render::environment::cpu_needs(adapter, &scene, hdr))
    }

    /// The scene as it can be drawn this frame: a part of the environment still being
    /// prepared off the UI thread (diffuse light just switched on) is left out until it
    /// arrives, a frame or two later.
    fn drawable(&self, mut scene: Scene) -> Scene {
        let (Some(env), Some(adapter)) = (&self.prepared, &self.adapter) else { return scene };
        let missing =
            env.missing(envmap_render::environment::cpu_needs(adapter, &scene, env.cube().is_hdr()));
        if missing.sh9 {
            scene.diffuse_ibl = false;
        }
        if missing.prefiltered || missing.mips {
            scene.material.roughness = 0.0;
        }
        scene
    }

    /// Start preparing what the settings need and the environment on screen lacks, and
    /// take the result when it is ready.
    fn prepare_missing(&mut self, rs: Option<&egui_wgpu::RenderState>, ctx: &egui::Context, now: f64) {
        if let Some(job) = &mut self.preparing {
            match job.poll() {
                Poll::Pending => return,
                Poll::Done(result) => {
                    self.preparing = None;
                    match result {
                        // Only for the environment still on screen.
                        Ok(Loaded::Env(env))
                            if self.prepared.as_ref().is_some_and(|p| p.key() == env.key()) =>
                        {
                            let spec = self.settings.env.clone();
                            self.install(rs, &env, &spec);
                        }
                        Ok(_) => {}
                        Err(e) => self.last_error = Some(e),
                    }
                }
            }
        }
        let Some(env) = &self.prepared else { return };
        let needs = self.cpu_needs(env.cube().is_hdr());
        if !env.has(needs) {
            let source = Source::Prepare(Box::new(env.clone()));
            self.preparing = Some(Loading::start(source, needs, now, ctx));
        }
    }

    fn poll_loading(&mut self, rs: Option<&egui_wgpu::RenderState>, ctx: &egui::Context, now: f64) {
        if let Ok(source) = self.incoming.try_recv() {
            self.load_source(ctx, source, now);
        }
        self.prepare_missing(rs, ctx, now);
        let Some(loading) = &mut self.loading else { return };
        match loading.poll() {
            Poll::Pending => {}
            Poll::Done(result) => {
                let spec = loading.spec.clone();
                self.loading = None;
                match result {
                    Ok(Loaded::Env(env)) => self.install(rs, &env, &spec),
                    Ok(Loaded::Model(model)) => self.install_model(rs, &model),
                    Err(e) => {
                        // What was on screen stays.
                        self.last_error = Some(e);
                        self.env_text = self.settings.env.clone();
                    }
                }
            }
        }
    }

    fn handle_input(&mut self, ui: &egui::Ui) {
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
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let mut reset = false;
        ui.input(|i| {
            use egui::Key;
            let s = &mut self.settings;
            for (key, f0) in [(Key::Num1, F0::DIELECTRIC), (Key::Num2, F0::MODERATE), (Key::Num3, F0::METAL)]
            {
                if i.key_pressed(key) {
                    s.material.f0 = f0;
                    s.material.f0_from_model = false;
                }
            }
            if i.key_pressed(Key::E) {
                s.material.env_mapping = !s.material.env_mapping;
            }
            if i.key_pressed(Key::C) {
                s.compare = !s.compare;
            }
            if i.key_pressed(Key::R) {
                reset = true;
            }
            if i.key_pressed(Key::P) {
                s.side_panel = !s.side_panel;
            }
            if i.key_pressed(Key::F1) || i.key_pressed(Key::H) {
                self.show_help = !self.show_help;
            }
            if i.key_pressed(Key::F12) {
                self.take_screenshot = true;
            }
        });
        if reset {
            self.settings.camera = self.framed(OrbitCamera::default());
        }
    }

    fn side_panel(&mut self, ui: &mut egui::Ui) {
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
            });
        });
        ui.separator();
        egui::ScrollArea::vertical().show(ui, |ui| {
            ui.heading("Environment");
            ui.horizontal(|ui| {
                for (label, spec) in [("Sky", "builtin:sky"), ("Debug", "builtin:debug")] {
                    let on = self.settings.env == spec;
                    if ui.selectable_label(on, label).clicked() && !on {
                        self.load(ui.ctx(), spec.into(), now);
                    }
                }
                #[cfg(target_arch = "wasm32")]
                if ui
                    .button("Open files…")
                    .on_hover_text("One cross, strip or 2:1 panorama, or six faces")
                    .clicked()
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
                    if ui
                        .button("Open folder…")
                        .on_hover_text("Six faces: posx…negz, px…nz or right…back")
                        .clicked()
                        && let Some(path) = rfd::FileDialog::new().pick_folder()
                    {
                        self.load(ui.ctx(), path.display().to_string(), now);
                    }
                }
            });
            ui.horizontal(|ui| {
                let edit =
                    ui.add(egui::TextEdit::singleline(&mut self.env_text).hint_text("path or builtin:NAME"));
                if edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                    let spec = self.env_text.trim().to_string();
                    self.load(ui.ctx(), spec, now);
                }
            });
            ui.label(egui::RichText::new("Or drop a file or folder onto the window.").weak());
            if let Some(l) = &self.loading {
                ui.horizontal(|ui| {
                    ui.spinner();
                    ui.label(format!("loading {} ({:.1} s)", l.spec, now - l.started));
                });
            }
            if let Some(e) = &self.last_error {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }

            ui.separator();
            ui.heading("Object");
            let before = self.settings.object;
            ui.horizontal(|ui| {
                for choice in ObjectChoice::ALL {
                    if choice == ObjectChoice::Model && self.model.is_none() {
                        continue;
                    }
                    ui.selectable_value(&mut self.settings.object, choice, choice.label());
                }
                #[cfg(not(target_arch = "wasm32"))]
                if ui.button("Open model…").on_hover_text("A glTF model: .gltf or .glb").clicked()
                    && let Some(path) =
                        rfd::FileDialog::new().add_filter("glTF", &["gltf", "glb"]).pick_file()
                {
                    self.settings.material.f0_from_model = true;
                    self.load_model(ui.ctx(), path.display().to_string(), now);
                }
                #[cfg(target_arch = "wasm32")]
                if ui.button("Open model…").on_hover_text("A .glb, or a .gltf with embedded data").clicked()
                {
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
            });
            if self.settings.object != before {
                // Each object is framed by the camera at the same angles.
                self.settings.camera = self.framed(self.settings.camera);
            }
            if let (Some((label, _, _)), ObjectChoice::Model) = (&self.model, self.settings.object) {
                ui.label(egui::RichText::new(label).weak());
                for w in &self.model_warnings {
                    ui.colored_label(ui.visuals().warn_fg_color, w);
                }
            }

            ui.separator();
            ui.heading("Fresnel");
            let m = &mut self.settings.material;
            let model = self.settings.object == ObjectChoice::Model;
            ui.horizontal(|ui| {
                for p in F0Preset::ALL {
                    let text = format!("{} {}", p.name(), p.f0());
                    let on = m.f0 == p.f0() && !(model && m.f0_from_model);
                    if ui.selectable_label(on, text).clicked() {
                        m.f0 = p.f0();
                        m.f0_from_model = false;
                    }
                }
            });
            let mut f0 = m.f0.get();
            if ui.add(egui::Slider::new(&mut f0, 0.0..=1.0).fixed_decimals(2).text("F0")).changed()
                && let Ok(v) = F0::new(f0)
            {
                m.f0 = v;
                m.f0_from_model = false;
            }
            if model {
                ui.checkbox(&mut m.f0_from_model, "F0 from the model (0.04 + 0.96 × metallic)");
            }
            ui.checkbox(&mut m.env_mapping, "Environment mapping");
            ui.checkbox(&mut self.settings.skybox, "Skybox");
            ui.checkbox(&mut self.settings.compare, "Compare F0 0.04 / 0.1 / 1.0 / no envmap");

            ui.separator();
            ui.heading("Material");
            let m = &mut self.settings.material;
            ui.horizontal(|ui| {
                let mut c = m.base_color.to_array();
                egui::color_picker::color_edit_button_rgb(ui, &mut c);
                m.base_color = glam::Vec3::from_array(c).clamp(glam::Vec3::ZERO, glam::Vec3::ONE);
                ui.label("Base colour");
            });
            ui.add(egui::Slider::new(&mut m.roughness, 0.0..=1.0).fixed_decimals(2).text("Roughness"))
                .on_hover_text("GGX roughness of the reflection: 0 is a mirror");
            ui.add(egui::Slider::new(&mut m.shininess, 1.0..=1000.0).logarithmic(true).text("Shininess"));
            ui.add(egui::Slider::new(&mut m.specular, 0.0..=1.0).text("Highlight"));
            ui.add(egui::Slider::new(&mut m.ambient, 0.0..=1.0).text("Ambient"));
            ui.label("Light direction (towards the light)");
            let l = &mut self.settings.light;
            let (mut az, mut el) =
                (l.direction.x.atan2(l.direction.z).to_degrees(), l.direction.y.asin().to_degrees());
            let a = ui.add(egui::Slider::new(&mut az, -180.0..=180.0).text("Azimuth °"));
            let b = ui.add(egui::Slider::new(&mut el, -90.0..=90.0).text("Elevation °"));
            if a.changed() || b.changed() {
                let (az, el) = (az.to_radians(), el.to_radians());
                l.direction = glam::Vec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
            }
            if ui.button("Reset material").clicked() {
                self.settings.material = Material::default();
                self.settings.light = Default::default();
            }

            ui.separator();
            ui.heading("Lighting and display");
            let s = &mut self.settings;
            ui.checkbox(&mut s.diffuse_ibl, "Diffuse light from the environment")
                .on_hover_text("The ambient term from the environment's irradiance (spherical harmonics)");
            ui.add(egui::Slider::new(&mut s.env_rotation_deg, -180.0..=180.0).text("Environment rotation °"));
            ui.add(egui::Slider::new(&mut s.exposure, -8.0..=8.0).fixed_decimals(1).text("Exposure (EV)"));
            egui::ComboBox::from_label("Tone mapper").selected_text(tonemap_label(s.tonemap)).show_ui(
                ui,
                |ui| {
                    for t in ToneMapper::ALL {
                        ui.selectable_value(&mut s.tonemap, t, tonemap_label(t));
                    }
                },
            );
            if ui.button("Reset display").clicked() {
                let d = Settings::default();
                (s.diffuse_ibl, s.env_rotation_deg, s.exposure, s.tonemap) =
                    (d.diffuse_ibl, d.env_rotation_deg, d.exposure, d.tonemap);
            }

            ui.separator();
            ui.heading("Camera");
            let c = &mut self.settings.camera;
            ui.add(egui::Slider::new(&mut c.yaw_deg, 0.0..=360.0).text("Yaw °"));
            ui.add(egui::Slider::new(&mut c.pitch_deg, -90.0..=90.0).text("Pitch °"));
            // Distances in units of the object's size.
            let range = c.near * 4.0..=c.far * 0.5;
            ui.add(egui::Slider::new(&mut c.distance, range).logarithmic(true).text("Distance"));
            ui.add(egui::Slider::new(&mut c.fov_y_deg, 10.0..=120.0).text("Field of view °"));
            if ui.button("Reset camera").clicked() {
                self.settings.camera = self.framed(OrbitCamera::default());
            }

            // Reading frames back needs a blocking wait, which the browser does not allow.
            #[cfg(not(target_arch = "wasm32"))]
            {
                ui.separator();
                ui.heading("Output");
                ui.horizontal(|ui| {
                    if ui.button("Screenshot (F12)").clicked() {
                        self.take_screenshot = true;
                    }
                    if ui.button("Render…").clicked() {
                        self.show_render = true;
                    }
                });
            }
        });
    }

    fn status_line(&self, ui: &mut egui::Ui, frame: &eframe::Frame) {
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

    fn controls(&mut self, ui: &egui::Ui, response: &egui::Response) {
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

    fn view_3d(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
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
        let panes: Vec<(String, envmap_core::Scene)> = if self.settings.compare {
            let mut v: Vec<(String, envmap_core::Scene)> = F0Preset::ALL
                .iter()
                .map(|p| {
                    let mut s = base;
                    s.material.f0 = p.f0();
                    s.material.env_mapping = true;
                    (format!("{} F0 {}", p.name(), p.f0()), s)
                })
                .collect();
            let mut off = base;
            off.material.env_mapping = false;
            v.push(("Environment mapping off".into(), off));
            v
        } else {
            vec![(String::new(), base)]
        };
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
            let cb = ViewCallback { slot: i, scene, camera: self.settings.camera, size };
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(pane, cb));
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

    #[cfg(not(target_arch = "wasm32"))]
    fn screenshot(&mut self, frame: &eframe::Frame, size: (u32, u32), prefix: &str) {
        let Some(rs) = frame.wgpu_render_state() else { return };
        let scene = self.drawable(self.settings.scene());
        let result = {
            let mut renderer = rs.renderer.write();
            match renderer.callback_resources.get_mut::<ViewerGpu>() {
                Some(gpu) => gpu
                    .render_image(&rs.device, &rs.queue, &scene, &self.settings.camera, size)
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

    fn windows(&mut self, ctx: &egui::Context, frame: &eframe::Frame) {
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
        #[cfg(not(target_arch = "wasm32"))]
        self.render_window(ctx, frame);
        #[cfg(target_arch = "wasm32")]
        let _ = frame;
    }

    /// "Render…": a chosen size through the offscreen path.
    #[cfg(not(target_arch = "wasm32"))]
    fn render_window(&mut self, ctx: &egui::Context, frame: &eframe::Frame) {
        let mut open = self.show_render;
        let mut go = false;
        egui::Window::new("Render").open(&mut open).resizable(false).show(ctx, |ui| {
            let [w, h] = &mut self.settings.render_size;
            ui.horizontal(|ui| {
                ui.add(egui::DragValue::new(w).range(16..=16384).suffix(" px"));
                ui.label("×");
                ui.add(egui::DragValue::new(h).range(16..=16384).suffix(" px"));
            });
            ui.label(format!("Saved as envmap-render-NNNN.png in {}", self.screenshot_dir.display()));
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

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.frames += 1;
        let dt = ui.input(|i| i.unstable_dt);
        if dt > 0.0 && dt < 1.0 {
            self.dt_history.push(dt);
            if self.dt_history.len() > 30 {
                self.dt_history.remove(0);
            }
        }
        let now = ui.input(|i| i.time);
        self.poll_loading(frame.wgpu_render_state(), &ui.ctx().clone(), now);
        self.handle_input(ui);
        if let Some(rs) = frame.wgpu_render_state()
            && let Some(gpu) = rs.renderer.read().callback_resources.get::<ViewerGpu>()
            && let Ok(mut errors) = gpu.errors.lock()
            && let Some(e) = errors.pop()
        {
            errors.clear();
            self.last_error = Some(e);
        }

        egui::Panel::bottom("status").show(ui, |ui| self.status_line(ui, frame));
        let mut open = self.settings.side_panel;
        egui::Panel::left("controls").resizable(true).default_size(300.0).show_collapsible(
            ui,
            &mut open,
            |ui| {
                self.side_panel(ui);
            },
        );
        self.settings.side_panel = open;
        egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| {
            self.view_3d(ui, frame);
            if !self.settings.side_panel {
                let r = ui.max_rect();
                if ui
                    .put(
                        egui::Rect::from_min_size(r.min + egui::vec2(6.0, 6.0), egui::vec2(36.0, 24.0)),
                        egui::Button::new(">>"),
                    )
                    .on_hover_text("Show the panel (P)")
                    .clicked()
                {
                    self.settings.side_panel = true;
                }
            }
        });
        let ctx = ui.ctx().clone();
        self.windows(&ctx, frame);

        #[cfg(not(target_arch = "wasm32"))]
        if self.take_screenshot {
            self.take_screenshot = false;
            if let Some(r) = self.view_rect {
                let ppp = ctx.pixels_per_point();
                let size =
                    (((r.width() * ppp).round() as u32).max(1), ((r.height() * ppp).round() as u32).max(1));
                self.screenshot(frame, size, "envmap");
            }
        }
        if self.loading.is_some() || self.preparing.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        if let Some(n) = self.quit_after {
            if self.frames >= n {
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            } else {
                ctx.request_repaint();
            }
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.settings);
    }

    #[cfg(target_arch = "wasm32")]
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(&mut *self)
    }
}

/// The tone mapper's name in the UI.
fn tonemap_label(t: ToneMapper) -> &'static str {
    match t {
        ToneMapper::None => "None (clamp)",
        ToneMapper::AcesFitted => "ACES fitted",
        ToneMapper::PbrNeutral => "Khronos PBR Neutral",
        ToneMapper::Reinhard => "Reinhard",
    }
}
