//! The viewer's app: its state and `eframe::App`. The rest of the UI is in rooms of its
//! own: `panel` (one file a section of the side panel), `view3d` (the 3D view and
//! camera input), `inspect` (a clicked ray and its readout), `input` (shortcuts and drops), `examples` (the bundled files' menu), `history` (undo and redo), `files` (native dialogs against the
//! browser's async files), `loading` (background loads and preparation), `status`
//! `windows` (help, screenshots, Render) and `truth` (against the ray-traced truth).

mod bench;
mod examples;
#[cfg(target_arch = "wasm32")]
mod export;
mod files;
mod history;
mod input;
mod inspect;
mod loading;
mod panel;
mod probes;
mod resolution;
mod status;
mod truth;
mod view3d;
mod windows;

pub use bench::{BenchResult, FrameSync};
pub use windows::SHORTCUTS;

use crate::gpu_view::ViewerGpu;
use crate::loader::Loading;
use crate::settings::{ObjectChoice, Settings};
use envmap_core::{OrbitCamera, PreparedEnvironment, SceneChoices};
use std::path::PathBuf;

/// The face size of the sky shown while the environment asked for at start loads.
const PLACEHOLDER_SKY: u32 = 96;

/// What the comparison with the ray-traced truth shows: its pictures' captions, and one
/// line of measured error each.
pub type TruthShown = (Vec<String>, Vec<String>);

/// How the viewer starts.
#[derive(Clone, Debug, Default)]
pub struct ViewerOptions {
    /// Open this environment instead of the remembered one.
    pub env: Option<String>,
    /// Start from this scene instead of the remembered one (a scene file's).
    pub base_scene: Option<envmap_core::Scene>,
    /// And from this camera.
    pub camera: Option<envmap_core::OrbitCamera>,
    /// Scene choices laid over the remembered scene (object, F0, roughness, exposure...).
    pub scene: SceneChoices,
    /// Open this glTF model (`.gltf` or `.glb`) as the object.
    pub model: Option<String>,
    /// With `model`, a scene file's other models, placed into its space
    /// (`envmap_core::model::placed`).
    pub more_models: Vec<envmap_core::model::placed::PlacedModel>,
    /// Close after this many frames (smoke tests).
    pub quit_after_frames: Option<u64>,
    /// Append each frame's time to this file.
    pub frame_log: Option<PathBuf>,
    /// Switch between these environments every `cycle_frames` frames, redrawing
    /// continuously (for measuring frame times while environments change).
    pub cycle_envs: Vec<String>,
    /// Frames between switches of `cycle_envs` (0 means 30).
    pub cycle_frames: u64,
    /// Ignore remembered settings.
    pub fresh: bool,
    /// The window's size in points and its pixels per point, where known before the
    /// first frame (the browser's canvas): that frame's pipelines are then made at once,
    /// for the browser's GPU process to compile while the page builds its first frame.
    /// A native device compiles on the calling thread, where that gains nothing.
    pub screen: Option<([f32; 2], f32)>,
    /// Where screenshots go (default: the current folder).
    pub screenshot_dir: Option<PathBuf>,
    /// Memory budget for loads, instead of the remembered one.
    pub memory_budget: Option<u64>,
    /// Face size to resample environments to while they load, instead of the remembered one.
    pub face_size: Option<u32>,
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

/// The envmap viewer.
pub struct ViewerApp {
    settings: Settings,
    // One load per kind: a newer request replaces (and so cancels) the older.
    loading_env: Option<Loading>,
    loading_model: Option<Loading>,
    // What loading the environment on screen changed (resampled, texels replaced).
    env_notes: Vec<String>,
    env: Option<EnvInfo>,
    last_error: Option<String>,
    status: Option<String>,
    /// The messages the toast showed when it was dismissed.
    dismissed: Option<String>,
    gpu_ready: bool,
    frames: u64,
    quit_after: Option<u64>,
    // Frame times go here, with --frame-log.
    frame_log: Option<std::fs::File>,
    last_frame: Option<web_time::Instant>,
    // --cycle-envs: the specs and the frames between switches.
    cycle: Option<(Vec<String>, u64)>,
    // Environments prepared recently, by spec and the file's modification time, so that
    // going back to one is an install, not a load.
    recent: Vec<(String, Option<std::time::SystemTime>, PreparedEnvironment)>,
    // One of those, to be installed on the next frame.
    ready: Option<(String, PreparedEnvironment)>,
    dt_history: Vec<f32>,
    // The status line's frame time and when it was last written (status.rs).
    frame_time: (f64, String),
    show_help: bool,
    // The comparison with the ray-traced truth (its window), and the view it was made for.
    truth: truth::Truth,
    truth_for: Option<truth::View>,
    // The reflection probes' cube maps on the renderer.
    probes: probes::ProbeCubes,
    // The scene file set the camera: the model it names does not reframe it.
    keep_camera: bool,
    // The environment on show only holds the place of the one asked for at start.
    placeholder_env: bool,
    show_render: bool,
    env_text: String,
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    screenshot_dir: PathBuf,
    view_rect: Option<egui::Rect>,
    take_screenshot: bool,
    // Files picked or dropped in the browser arrive here from async tasks.
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    incoming_tx: std::sync::mpsc::Sender<files::Incoming>,
    incoming: std::sync::mpsc::Receiver<files::Incoming>,
    // Numbering of those requests, and the newest one of each kind (environment, model).
    next_request: u64,
    newest_request: [u64; 2],
    // The environment on screen, as prepared so far (a cheap, shared clone): parts a
    // changed scene needs are prepared from it off the UI thread.
    prepared: Option<PreparedEnvironment>,
    // That preparation, when one runs.
    preparing: Option<Loading>,
    backend: String,
    // The status line's adapter: "name (backend)", asked once (in the browser each
    // question crosses into JavaScript).
    adapter_label: Option<String>,
    // What the adapter renders into, for what the CPU must prepare on it.
    renderable: Option<envmap_render::environment::Renderable>,
    ctx: egui::Context,
    // The loaded model's label, centre and radius, for framing the camera.
    model: Option<(String, glam::Vec3, f32)>,
    // The loaded model's geometry, kept on the CPU to pick a ray on a click.
    pick_model: Option<std::sync::Arc<envmap_core::model::Model>>,
    model_warnings: Vec<String>,
    // The ray a click picked, and what the method computes along it.
    inspected: Option<inspect::Inspected>,
    // The browser benchmark's run, and this frame's readback when it is one of its frames.
    bench: Option<bench::Bench>,
    frame_sync: Option<std::sync::Arc<bench::FrameSync>>,
    // Redraw every frame (the browser's frame-rate measurement).
    continuous: bool,
    // Layered frames (the object's rectangle multisampled on its own); off to measure
    // what they save.
    layers: bool,
    // Pipeline variants remain to be warmed up (ViewerGpu::warming), and the frames the
    // GPU side had prepared at the last UI pass.
    warming: bool,
    painted: u64,
    // The main view's last frame was drawn straight into egui's pass (ViewerGpu).
    drawn_into_pass: bool,
    // The object the scene section edits: 0 the main one, k the k-th other.
    selected: usize,
    // Undo and redo of the settings.
    history: history::History,
    // The scale the 3D view is drawn at now (the automatic one follows frame times).
    resolution: resolution::Resolution,
    // Give the keyboard to the path field (no file dialog could be shown).
    focus_path: bool,
    // The browser's Save PNG, while one is being saved.
    #[cfg(target_arch = "wasm32")]
    export: std::sync::Arc<export::Export>,
    // Where the browser's "Open files…" button was drawn (the page's tests click it).
    open_files_rect: Option<egui::Rect>,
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
        if let Some(budget) = options.memory_budget {
            settings.memory_budget = budget;
        }
        if options.face_size.is_some() {
            settings.face_size = options.face_size;
        }
        let mut scene = options.base_scene.clone().unwrap_or_else(|| settings.scene());
        options.scene.apply(&mut scene);
        if let Some(c) = options.camera {
            settings.camera = c;
        }
        settings.set_scene(&scene);
        // Flags are checked by the CLI; this keeps a caller's nonsense from the renderer.
        let settings = settings.sanitized();
        let (incoming_tx, incoming) = std::sync::mpsc::channel();
        let info = cc.wgpu_render_state.as_ref().map(|rs| rs.adapter.get_info());
        let mut app = ViewerApp {
            incoming_tx,
            incoming,
            next_request: 0,
            newest_request: [0; 2],
            prepared: None,
            preparing: None,
            backend: info.as_ref().map_or_else(|| "none".into(), |i| format!("{:?}", i.backend)),
            adapter_label: info.map(|info| {
                // Browsers do not name their WebGPU adapter.
                let name = if info.name.is_empty() { "WebGPU".to_string() } else { info.name };
                format!("{name} ({:?})", info.backend)
            }),
            renderable: cc
                .wgpu_render_state
                .as_ref()
                .map(|rs| envmap_render::environment::Renderable::of(&rs.adapter)),
            ctx: cc.egui_ctx.clone(),
            model: None,
            pick_model: None,
            model_warnings: Vec::new(),
            inspected: None,
            bench: None,
            frame_sync: None,
            continuous: false,
            layers: true,
            warming: true,
            painted: 0,
            drawn_into_pass: false,
            selected: 0,
            history: history::History::default(),
            resolution: Default::default(),
            focus_path: false,
            #[cfg(target_arch = "wasm32")]
            export: Default::default(),
            open_files_rect: None,
            env_text: settings.env.clone(),
            settings,
            loading_env: None,
            loading_model: None,
            env_notes: Vec::new(),
            env: None,
            last_error: None,
            status: None,
            dismissed: None,
            gpu_ready: false,
            frames: 0,
            quit_after: options.quit_after_frames,
            frame_log: None,
            last_frame: None,
            cycle: (!options.cycle_envs.is_empty())
                .then(|| (options.cycle_envs.clone(), options.cycle_frames.max(1))),
            recent: Vec::new(),
            ready: None,
            dt_history: Vec::new(),
            frame_time: (f64::NEG_INFINITY, String::new()),
            show_help: false,
            truth: truth::Truth::default(),
            truth_for: None,
            probes: Default::default(),
            keep_camera: options.camera.is_some(),
            placeholder_env: false,
            show_render: false,
            screenshot_dir: options.screenshot_dir.unwrap_or_else(|| PathBuf::from(".")),
            view_rect: None,
            take_screenshot: false,
        };
        if let Some(path) = &options.frame_log {
            match std::fs::OpenOptions::new().create(true).append(true).open(path) {
                Ok(f) => app.frame_log = Some(f),
                Err(e) => {
                    app.last_error = Some(format!("{}: cannot open the frame log: {e}", path.display()))
                }
            }
        }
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
            // A small built-in sky first, so that the view is never empty and the first
            // picture comes soon (the full sky took a third of a second to make in the
            // browser); then what was asked, the full sky included, loads as any other.
            let wanted = app.settings.env.clone();
            let sky = envmap_core::builtin::sky(PLACEHOLDER_SKY);
            let sky = PreparedEnvironment::with(sky, app.cpu_needs(false));
            app.install(cc.wgpu_render_state.as_ref(), &sky, "builtin:sky");
            if let (Some(screen), Some(rs)) = (options.screen, &cc.wgpu_render_state) {
                app.premake(rs, screen);
            }
            app.load(&cc.egui_ctx, wanted, 0.0);
            // The sky only holds the place: the wanted environment arriving is no switch
            // the probe should follow (it keeps what was remembered or chosen).
            app.placeholder_env = true;
            // A model asked for, or the one shown last time.
            let model = options.model.clone().or_else(|| {
                (app.settings.object == ObjectChoice::Model).then(|| app.settings.model.clone()).flatten()
            });
            if app.settings.object == ObjectChoice::Model {
                // Until it has loaded, show the sphere.
                app.settings.object = ObjectChoice::Sphere;
            }
            if let Some(path) = model {
                let at = options.base_scene.as_ref().and_then(|s| s.object).map(|o| o.transform);
                let more = (options.model.is_some() && !options.more_models.is_empty())
                    .then(|| (at.unwrap_or_default(), options.more_models.clone()));
                app.queue_model(path, options.scene.f0.is_none(), more);
            }
        }
        app
    }

    /// The current settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Open the comparison with the ray-traced truth for the current view, as the panel's
    /// button does (an error in the window where the environment has no geometry).
    pub fn compare_with_truth(&mut self) {
        self.start_truth();
        self.ctx.request_repaint();
    }

    /// Close the comparison's window.
    pub fn close_truth(&mut self) {
        self.truth = truth::Truth::Closed;
        self.ctx.request_repaint();
    }

    /// The comparison with the ray-traced truth: `None` while closed or being computed,
    /// else its pictures' captions and its measured lines, or the error.
    pub fn truth(&self) -> Option<Result<TruthShown, String>> {
        match &self.truth {
            truth::Truth::Shown(pictures, lines, _) => {
                Some(Ok((pictures.iter().map(|(c, _)| c.clone()).collect(), lines.clone())))
            }
            truth::Truth::Failed(e) => Some(Err(e.clone())),
            _ => None,
        }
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

    /// What the status line says (the last success: saved, undone…).
    pub fn status(&self) -> Option<&str> {
        self.status.as_deref()
    }

    /// Where the browser's "Open files…" button was drawn last, in points.
    pub fn open_files_rect(&self) -> Option<egui::Rect> {
        self.open_files_rect
    }

    /// Whether an environment is being loaded.
    pub fn is_loading(&self) -> bool {
        self.loading_env.is_some() || self.loading_model.is_some()
    }

    /// Whether a part of the environment on screen is being prepared off the UI thread.
    pub fn is_preparing(&self) -> bool {
        self.preparing.is_some()
    }

    /// Where the 3D view was drawn last frame, in points.
    pub fn view_rect(&self) -> Option<egui::Rect> {
        self.view_rect
    }

    /// Frames shown so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The loaded model: label, vertices and triangles.
    pub fn model_info(&self) -> Option<&str> {
        self.model.as_ref().map(|(l, _, _)| l.as_str())
    }

    /// Start the benchmark: `frames` frames timed after `warmup` untimed ones (see `bench`).
    pub fn start_bench(&mut self, frames: usize, warmup: usize) {
        self.bench = Some(bench::Bench::new(frames, warmup));
        self.ctx.request_repaint();
    }

    /// The benchmark's result, once a run has finished.
    pub fn bench_result(&self) -> Option<&BenchResult> {
        self.bench.as_ref()?.result()
    }

    /// Redraw every frame, or only on change (the default).
    pub fn set_continuous(&mut self, on: bool) {
        self.continuous = on;
        self.ctx.request_repaint();
    }

    /// Draw the object's rectangle as a layer of its own (the default), or every frame in
    /// one multisampled pass.
    pub fn set_layers(&mut self, on: bool) {
        self.layers = on;
        self.ctx.request_repaint();
    }

    /// Whether the main view's last frame was drawn straight into egui's pass (a layered
    /// or sky-only frame), not rendered into a texture and blitted.
    pub fn drawn_into_pass(&self) -> bool {
        self.drawn_into_pass
    }

    /// The scale the 3D view is drawn at now (1: every pixel).
    pub fn resolution_scale(&self) -> f32 {
        self.resolution.scale
    }

    /// Whether pipeline variants one change away from the scene are still being made.
    pub fn is_warming(&self) -> bool {
        self.warming
    }

    /// The camera framing the current object, at the current angles: a model where the
    /// scene places it.
    fn framed(&self, camera: OrbitCamera) -> OrbitCamera {
        match (&self.model, self.settings.object) {
            (Some((_, c, r)), ObjectChoice::Model) => camera.framing(*c + self.settings.position, *r),
            _ => camera.framing(glam::Vec3::ZERO, 1.0),
        }
    }

    /// Ask for a new frame (after a change from outside the UI).
    pub fn request_repaint(&self) {
        self.ctx.request_repaint();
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
}

impl ViewerApp {
    /// With --frame-log, append this frame's number, the wall time since the last frame
    /// and the environment on screen.
    fn log_frame(&mut self) {
        let now = web_time::Instant::now();
        let dt = self.last_frame.map(|t| (now - t).as_secs_f64() * 1e3);
        self.last_frame = Some(now);
        if let (Some(f), Some(dt)) = (&mut self.frame_log, dt) {
            use std::io::Write;
            let env = self.env.as_ref().map_or("", |e| e.label.as_str());
            let _ = writeln!(f, "{}\t{dt:.3}\t{env}", self.frames);
        }
    }

    /// With --cycle-envs, switch to the next environment every so many frames.
    fn cycle_environments(&mut self, ctx: &egui::Context) {
        let Some((specs, every)) = &self.cycle else { return };
        if self.frames.is_multiple_of(*every) {
            let spec = specs[(self.frames / every) as usize % specs.len()].clone();
            let now = ctx.input(|i| i.time);
            self.load(&ctx.clone(), spec, now);
        }
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.frames += 1;
        self.log_frame();
        let ctx = ui.ctx().clone();
        self.frame_sync = self.bench.as_mut().and_then(|b| b.frame(&ctx));
        self.cycle_environments(ui.ctx());
        let dt = ui.input(|i| i.unstable_dt);
        if dt > 0.0 && dt < 1.0 {
            self.dt_history.push(dt);
            if self.dt_history.len() > 30 {
                self.dt_history.remove(0);
            }
        }
        self.update_resolution();
        let now = ui.input(|i| i.time);
        self.update_frame_time(now);
        let orbiting = self.animate(dt);
        self.poll_loading(frame.wgpu_render_state(), &ui.ctx().clone(), now);
        self.sync_probes(frame.wgpu_render_state());
        self.begin_truth(frame.wgpu_render_state());
        self.handle_input(ui);
        if let Some(rs) = frame.wgpu_render_state()
            && let Some(gpu) = rs.renderer.read().callback_resources.get::<ViewerGpu>()
            && let Ok(mut errors) = gpu.errors.lock()
            && let Some(e) = errors.pop()
        {
            errors.clear();
            self.last_error = Some(e);
        }
        if let Some(rs) = frame.wgpu_render_state() {
            // Without waiting: runs wgpu's callbacks (the device-lost one, the prefilter's
            // timing) even on a frame that submits nothing.
            let _ = rs.device.poll(wgpu::PollType::Poll);
        }
        if let Some(rs) = frame.wgpu_render_state()
            && let Some(gpu) = rs.renderer.read().callback_resources.get::<ViewerGpu>()
        {
            // Another frame warms the next variant, if the last one was painted at all.
            self.warming = gpu.warming && gpu.painted != self.painted;
            self.painted = gpu.painted;
            self.drawn_into_pass = gpu.drawn_into_pass();
        }
        if let Some(rs) = frame.wgpu_render_state()
            && let Some(gpu) = rs.renderer.read().callback_resources.get::<ViewerGpu>()
            && let Some(why) = gpu.lost.lock().ok().and_then(|l| l.clone())
        {
            // Nothing can be drawn on a lost device; say so instead of failing silently.
            self.gpu_ready = false;
            self.last_error = Some(format!(
                "the GPU device was lost ({why}); your settings are kept: restart the viewer to go on"
            ));
        }

        egui::Panel::bottom("status").show(ui, |ui| self.status_line(ui, frame));
        let mut open = self.settings.side_panel;
        egui::Panel::left("controls").resizable(false).exact_size(panel::PANEL_WIDTH).show_collapsible(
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
        self.windows(&ctx, frame);
        self.toast(&ctx);
        self.record_history(&ctx);

        if self.take_screenshot {
            self.take_screenshot = false;
            if let Some(r) = self.view_rect {
                let ppp = ctx.pixels_per_point();
                let size =
                    (((r.width() * ppp).round() as u32).max(1), ((r.height() * ppp).round() as u32).max(1));
                self.screenshot(frame, size, "envmap");
            }
        }
        #[cfg(target_arch = "wasm32")]
        self.poll_export();
        if let Some(sync) = self.frame_sync.take() {
            sync.failed("a frame of the benchmark drew no 3D view to read back".into());
        }
        if self.is_loading() || self.preparing.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        // While pipeline variants remain to be warmed up, one more frame warms the next.
        if self.cycle.is_some() || self.continuous || orbiting || (self.warming && self.gpu_ready) {
            ctx.request_repaint();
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
