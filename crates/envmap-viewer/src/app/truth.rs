//! The comparison with the ray-traced truth: the view's scene drawn by the CPU reference
//! with distant and with box-projected lookups, beside the ray tracer's picture, and (in
//! the native build) each approximation's ꟻLIP error picture and mean error.
//!
//! It is computed off the UI thread on the desktop (the tracer and the CPU reference take
//! about a second at the window's size); the browser has no threads, so there it runs at
//! a small size in the frame that asks for it. The CPU reference draws no glTF models: for
//! a model's scene (the two rooms, the Fox) the desktop draws the lookups on the GPU when
//! the comparison starts, as `envmap compare` does, and traces the truth with the model.
//! The same comparison on the command line is `envmap compare`.

use super::ViewerApp;
use envmap_core::trace::{self, Surroundings, TraceSettings};
use envmap_core::{Needs, OrbitCamera, PreparedEnvironment, Scene, cpu};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, channel};

/// How far a comparison has come, for the window's bar: the stages done (each lookup, the
/// trace, the error pictures) and the traced rows of the stage that takes most.
pub(crate) struct Progress {
    stage: AtomicUsize,
    // Set once the lookups to draw are known.
    stages: AtomicUsize,
    rows: AtomicUsize,
    height: usize,
    started: web_time::Instant,
}

impl Progress {
    fn new(height: u32) -> Self {
        Progress {
            stage: AtomicUsize::new(0),
            stages: AtomicUsize::new(3),
            rows: AtomicUsize::new(0),
            height: height.max(1) as usize,
            started: web_time::Instant::now(),
        }
    }

    /// The share done, 0 to 1: each stage an equal part, the trace's by its rows.
    pub fn fraction(&self) -> f32 {
        let stages = self.stages.load(Ordering::Relaxed).max(2);
        let stage = self.stage.load(Ordering::Relaxed).min(stages);
        let rows = self.rows.load(Ordering::Relaxed).min(self.height) as f32 / self.height as f32;
        // The trace is the stage before the last (the error pictures).
        let within = if stage == stages - 2 { rows } else { 0.0 };
        ((stage as f32 + within) / stages as f32).min(1.0)
    }

    /// Seconds left at the rate so far, once a tenth is done (before, a guess is noise).
    pub fn seconds_left(&self) -> Option<f32> {
        let f = self.fraction();
        let spent = self.started.elapsed().as_secs_f32();
        (f >= 0.1).then(|| spent / f * (1.0 - f))
    }
}

/// One computed comparison: named pictures and what was measured.
pub(crate) struct Computed {
    /// (caption, picture): distant, box-projected, ray traced, then the error pictures.
    pub pictures: Vec<(String, image::RgbaImage)>,
    /// The mean errors, one line each.
    pub lines: Vec<String>,
    /// Pictures a row: the approximations and the truth.
    pub columns: usize,
}

/// What a comparison was made for: the scene, the camera and the environment.
pub(crate) type View = (Scene, OrbitCamera, Option<String>);

/// The window's state.
#[derive(Default)]
pub(crate) enum Truth {
    /// Closed.
    #[default]
    Closed,
    /// Asked for: started by the next frame, which has the GPU.
    Asked,
    /// Being computed, this far.
    Running(Receiver<Result<Computed, String>>, Arc<Progress>),
    /// Shown: the pictures as textures, and the lines.
    Shown(Vec<(String, egui::TextureHandle)>, Vec<String>, usize),
    /// It could not be done, and why.
    Failed(String),
}

/// Samples a pixel side of every picture: the tracer's rays, and the lookups drawn that
/// much larger and averaged.
const RAYS: u32 = if cfg!(target_arch = "wasm32") { 2 } else { 4 };

/// The size the pictures are computed at: the view's shape, 426 pixels wide on the
/// desktop, 240 in the browser (where it blocks a frame).
fn picture_size(view: Option<egui::Rect>) -> (u32, u32) {
    let width = if cfg!(target_arch = "wasm32") { 240.0 } else { 426.0 };
    let aspect = view.map_or(16.0 / 9.0, |r| r.width() / r.height().max(1.0)).clamp(0.5, 3.0);
    (width as u32, ((width / aspect).round() as u32).max(16))
}

/// Draw `scene` both ways and trace it; with ꟻLIP (the native build), compare each with
/// the truth.
///
/// With `drawn`, the lookups are those pictures (drawn on the GPU, in
/// [`trace::lookup_variants`]' order), and `model` is the main object's model.
pub(crate) fn compute(
    scene: Scene,
    camera: OrbitCamera,
    (mut env, mut probes): (PreparedEnvironment, Vec<PreparedEnvironment>),
    room: bool,
    size: (u32, u32),
    progress: &Progress,
    (drawn, model): (Option<Vec<image::RgbaImage>>, Option<Arc<envmap_core::model::Model>>),
) -> Result<Computed, String> {
    let cube = env.cube().clone();
    let world = if room { Surroundings::Room } else { Surroundings::distant(&cube, &scene) };
    let model = model.as_deref();
    trace::check_scene_with(&scene, world, model).map_err(|e| e.to_string())?;
    let variants = trace::lookup_variants(&scene, world);
    // The lookups, the trace and the error pictures.
    progress.stages.store(variants.len() + 2, Ordering::Relaxed);
    let next = || progress.stage.fetch_add(1, Ordering::Relaxed);
    // Every picture takes the tracer's samples a pixel (RAYS), so that the error is the
    // lookups' own.
    let settings = cpu::RenderSettings { width: size.0, height: size.1, samples: 1 };
    let mut pictures = Vec::new();
    if let Some(drawn) = drawn {
        for ((name, _), img) in variants.iter().zip(drawn) {
            pictures.push((format!("{name} lookup"), img));
            next();
        }
    }
    for (name, s) in variants.iter().skip(pictures.len()) {
        env.prepare(Needs::cpu_render(s));
        // Each variant reads the cubes of its own probes (the probes' are in the scene's order).
        let own =
            envmap_core::probes::sources(&scene.probes, &s.probes).ok_or("a probe's cube is not loaded")?;
        for &i in &own {
            probes[i].prepare(Needs { sh9: false, ..Needs::cpu_render(s) });
        }
        let own: Vec<&PreparedEnvironment> = own.iter().map(|&i| &probes[i]).collect();
        let img = cpu::render_supersampled_probed(s, &camera, (&env, &own), &settings, RAYS)
            .map_err(|e| e.to_string())?;
        pictures.push((format!("{name} lookup"), img));
        next();
    }
    let traced = TraceSettings { width: size.0, height: size.1, samples_per_side: RAYS };
    let linear = trace::render_linear_counted(&scene, &camera, world, &traced, model, Some(&progress.rows))
        .map_err(|e| e.to_string())?;
    let truth = cpu::srgb8_image(size.0, size.1, linear);
    next();
    let mut lines = Vec::new();
    // Over the main object, or where it reflects nothing over the objects that do.
    let reflective = scene.object.is_none() || !scene.material.env_mapping;
    let mask = if reflective {
        trace::reflective_pixels_with(&scene, &camera, size.0, size.1, model)
    } else {
        trace::object_pixels_with(&scene, &camera, size.0, size.1, model)
    };
    let mut errors = Vec::new();
    for ((name, _), (_, img)) in variants.iter().zip(&pictures) {
        let f = envmap_core::flip::flip(&truth, img);
        lines.push(f.summary_over(
            name,
            &mask,
            if reflective { "the reflective objects" } else { "the object" },
        ));
        errors.push((format!("{name}: FLIP error"), f.picture));
    }
    pictures.push(("ray traced (the truth)".into(), truth));
    pictures.extend(errors);
    next();
    Ok(Computed { pictures, lines, columns: variants.len() + 1 })
}

impl ViewerApp {
    /// The view a comparison started now would be made for.
    fn truth_view(&self) -> View {
        (self.settings.scene(), self.settings.camera, self.env.as_ref().map(|e| e.label.clone()))
    }

    /// Whether the environment on show is the room, whose walls the tracer knows as
    /// geometry (any other is traced as an environment at infinity).
    pub(super) fn traced_room(&self) -> bool {
        self.env.as_ref().is_some_and(|e| Surroundings::of_environment(&e.label).is_some())
    }

    /// A model's scene: each lookup drawn on the GPU at [`RAYS`]² samples a pixel
    /// (the probes of each its own), the view's probes given back after; `None` for a
    /// scene of built-in shapes (the CPU reference draws those, off this thread); an error
    /// in the browser (whose readbacks cannot be waited for).
    fn gpu_lookups(
        &mut self,
        rs: Option<&egui_wgpu::RenderState>,
        (scene, camera): (&Scene, &OrbitCamera),
        (size, room): ((u32, u32), bool),
    ) -> Option<Result<Vec<image::RgbaImage>, String>> {
        if scene.object.is_none_or(|o| o.shape != envmap_core::Shape::Model) {
            return None;
        }
        if cfg!(target_arch = "wasm32") {
            return Some(Err(
                "the browser compares built-in shapes only: envmap compare --scene compares a model's scene"
                    .into(),
            ));
        }
        let (Some(rs), Some(env)) = (rs, self.prepared.as_ref()) else {
            return Some(Err("no GPU to draw the model's lookups".into()));
        };
        let world = if room { Surroundings::Room } else { Surroundings::distant(env.cube(), scene) };
        let variants = trace::lookup_variants(scene, world);
        let mut renderer = rs.renderer.write();
        let gpu = renderer.callback_resources.get_mut::<crate::gpu_view::ViewerGpu>()?;
        let (device, queue) = (&rs.device, &rs.queue);
        let mut draw = || -> Result<Vec<image::RgbaImage>, String> {
            let mut out = Vec::new();
            for (_, s) in &variants {
                let own = envmap_core::probes::sources(&scene.probes, &s.probes)
                    .ok_or("a probe's cube is not loaded")?;
                let own: Vec<&PreparedEnvironment> = own.iter().map(|&i| &self.probes.prepared[i]).collect();
                gpu.set_probes(device, queue, &own).map_err(|e| e.to_string())?;
                let big = (size.0 * RAYS, size.1 * RAYS);
                let img = gpu.render_image(device, queue, s, camera, big).map_err(|e| e.to_string())?;
                out.push(envmap_core::color::downsample_srgb8(&img, RAYS));
            }
            Ok(out)
        };
        let drawn = draw();
        let all: Vec<&PreparedEnvironment> = self.probes.prepared.iter().collect();
        if let Err(e) = gpu.set_probes(device, queue, if self.probes.installed { &all } else { &[] }) {
            self.probes.note = Some(format!("probes not drawn: {e}"));
        }
        Some(drawn)
    }

    /// Start the comparison for the current view (by the next frame).
    pub(super) fn start_truth(&mut self) {
        self.truth_for = Some(self.truth_view());
        self.truth = Truth::Asked;
        self.ctx.request_repaint();
    }

    /// Start the comparison asked for, if one is.
    pub(super) fn begin_truth(&mut self, rs: Option<&egui_wgpu::RenderState>) {
        if !matches!(self.truth, Truth::Asked) {
            return;
        }
        let Some(env) = self.prepared.clone() else {
            self.truth = Truth::Failed("the environment is still loading".into());
            return;
        };
        let room = self.traced_room();
        let scene = self.with_drawable_probes(self.settings.scene());
        let probes = if scene.probes.is_empty() { Vec::new() } else { self.probes.prepared.clone() };
        let camera = self.settings.camera;
        let size = picture_size(self.view_rect);
        let drawn = match self.gpu_lookups(rs, (&scene, &camera), (size, room)) {
            Some(Err(e)) => {
                self.truth = Truth::Failed(e);
                return;
            }
            Some(Ok(d)) => Some(d),
            None => None,
        };
        let model = self.pick_model.clone().filter(|_| drawn.is_some());
        let (tx, rx) = channel();
        let progress = Arc::new(Progress::new(size.1));
        let counting = progress.clone();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let ctx = self.ctx.clone();
            let spawned = std::thread::Builder::new().name("truth".into()).spawn(move || {
                let _ = tx.send(compute(scene, camera, (env, probes), room, size, &counting, (drawn, model)));
                ctx.request_repaint();
            });
            if let Err(e) = spawned {
                self.truth = Truth::Failed(format!("cannot start the comparison: {e}"));
                return;
            }
        }
        #[cfg(target_arch = "wasm32")]
        let _ = tx.send(compute(scene, camera, (env, probes), room, size, &counting, (drawn, model)));
        self.truth = Truth::Running(rx, progress);
    }

    /// The window, and the result once it has come.
    pub(super) fn truth_window(&mut self, ctx: &egui::Context) {
        if let Truth::Running(rx, _) = &self.truth
            && let Ok(result) = rx.try_recv()
        {
            self.truth = match result {
                Ok(c) => Truth::Shown(
                    c.pictures
                        .into_iter()
                        .enumerate()
                        .map(|(i, (caption, img))| {
                            let size = [img.width() as usize, img.height() as usize];
                            let color = egui::ColorImage::from_rgba_unmultiplied(size, img.as_raw());
                            (
                                caption,
                                ctx.load_texture(format!("truth-{i}"), color, egui::TextureOptions::LINEAR),
                            )
                        })
                        .collect(),
                    c.lines,
                    c.columns,
                ),
                Err(e) => Truth::Failed(e),
            };
        }
        if matches!(self.truth, Truth::Closed) {
            return;
        }
        let changed = self.truth_for.as_ref() != Some(&self.truth_view());
        if changed && matches!(self.truth, Truth::Failed(_)) {
            // The error was the old view's: the change may have removed its cause (a
            // material the tracer cannot follow, an environment still loading).
            self.start_truth();
        }
        let mut open = true;
        let mut again = false;
        let screen = ctx.content_rect();
        let window = egui::Window::new("Against the ray-traced truth")
            .open(&mut open)
            .resizable(true)
            .default_width(screen.width() * 0.8)
            .max_height(screen.height() * 0.9);
        window.show(ctx, |ui| {
            ui.horizontal(|ui| {
                if !matches!(self.truth, Truth::Running(..) | Truth::Asked)
                    && ui.button("Again, for this view").clicked()
                {
                    again = true;
                }
                if changed && matches!(self.truth, Truth::Shown(..)) {
                    ui.label(egui::RichText::new("the view has changed since these were made").weak());
                }
            });
            match &self.truth {
                Truth::Asked => {
                    ui.label("starting the comparison…");
                }
                Truth::Running(_, progress) => {
                    let f = progress.fraction();
                    let left =
                        progress.seconds_left().map_or(String::new(), |s| format!(", about {s:.0} s left"));
                    ui.label("drawing each lookup and tracing the truth on the CPU…");
                    ui.add(egui::ProgressBar::new(f).text(format!("{:.0} %{left}", f * 100.0)));
                    // The thread moves the bar; the window redraws to show it.
                    ui.ctx().request_repaint_after(std::time::Duration::from_millis(100));
                }
                Truth::Failed(e) => {
                    ui.colored_label(ui.visuals().error_fg_color, e);
                }
                Truth::Shown(pictures, lines, columns) => {
                    for l in lines {
                        ui.label(l);
                    }
                    // A row of the approximations and the truth, their errors under them,
                    // as large as the window allows, never enlarged.
                    let n = *columns as f32;
                    let spacing = ui.spacing().item_spacing.x;
                    let across = ((ui.available_width() - (n - 1.0) * spacing) / n).max(32.0);
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        egui::Grid::new("truth").show(ui, |ui| {
                            for (i, (caption, tex)) in pictures.iter().enumerate() {
                                let full = tex.size_vec2();
                                let size = full * (across / full.x).min(1.0);
                                ui.vertical(|ui| {
                                    ui.add(egui::Image::new((tex.id(), size)));
                                    ui.label(caption);
                                });
                                if i % columns == columns - 1 {
                                    ui.end_row();
                                }
                            }
                        });
                    });
                }
                Truth::Closed => {}
            }
        });
        if !open {
            self.truth = Truth::Closed;
        } else if again {
            self.start_truth();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bar_counts_stages_and_the_traced_rows_and_guesses_only_after_a_tenth() {
        let p = Progress::new(100);
        p.stages.store(4, Ordering::Relaxed); // two lookups, the trace, the errors
        assert_eq!(p.fraction(), 0.0);
        assert!(p.seconds_left().is_none(), "no guess before a tenth is done");
        p.stage.store(2, Ordering::Relaxed);
        assert_eq!(p.fraction(), 0.5, "two lookups drawn, the trace not begun");
        p.rows.store(50, Ordering::Relaxed);
        assert_eq!(p.fraction(), 0.625, "half the trace's rows");
        assert!(p.seconds_left().is_some_and(|s| s >= 0.0));
        p.stage.store(4, Ordering::Relaxed);
        assert_eq!(p.fraction(), 1.0);
        assert_eq!(p.seconds_left(), Some(0.0));
    }
}
