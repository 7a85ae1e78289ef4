//! The comparison with the ray-traced truth: the view's scene drawn by the CPU reference
//! with distant and with box-projected lookups, beside the ray tracer's picture, and (in
//! the native build) each approximation's ꟻLIP error picture and mean error.
//!
//! It is computed off the UI thread on the desktop (the tracer and the CPU reference take
//! about a second at the window's size); the browser has no threads, so there it runs at
//! a small size in the frame that asks for it. The same comparison on the command line is
//! `envmap compare`.

use super::ViewerApp;
use envmap_core::trace::{self, Surroundings, TraceSettings};
use envmap_core::{Needs, OrbitCamera, PreparedEnvironment, Scene, cpu};
use std::sync::mpsc::{Receiver, channel};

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
    /// Being computed.
    Running(Receiver<Result<Computed, String>>),
    /// Shown: the pictures as textures, and the lines.
    Shown(Vec<(String, egui::TextureHandle)>, Vec<String>, usize),
    /// It could not be done, and why.
    Failed(String),
}

/// The size the pictures are computed at: the view's shape, 426 pixels wide on the
/// desktop, 240 in the browser (where it blocks a frame).
fn picture_size(view: Option<egui::Rect>) -> (u32, u32) {
    let width = if cfg!(target_arch = "wasm32") { 240.0 } else { 426.0 };
    let aspect = view.map_or(16.0 / 9.0, |r| r.width() / r.height().max(1.0)).clamp(0.5, 3.0);
    (width as u32, ((width / aspect).round() as u32).max(16))
}

/// Draw `scene` both ways and trace it; with ꟻLIP (the native build), compare each with
/// the truth.
pub(crate) fn compute(
    scene: Scene,
    camera: OrbitCamera,
    mut env: PreparedEnvironment,
    room: bool,
    size: (u32, u32),
) -> Result<Computed, String> {
    let cube = env.cube().clone();
    let world = if room { Surroundings::Room } else { Surroundings::distant(&cube, &scene) };
    trace::check_scene(&scene, world).map_err(|e| e.to_string())?;
    let variants = trace::lookup_variants(&scene, world);
    // Every picture takes the tracer's rays x rays samples a pixel (the lookups drawn that
    // much larger and averaged), so that the error is the lookups' own.
    let rays = if cfg!(target_arch = "wasm32") { 2 } else { 4 };
    let settings = cpu::RenderSettings { width: size.0, height: size.1, samples: 1 };
    let mut pictures = Vec::new();
    for (name, s) in &variants {
        env.prepare(Needs::cpu_render(s));
        let img = cpu::render_supersampled(s, &camera, &env, &settings, rays).map_err(|e| e.to_string())?;
        pictures.push((format!("{name} lookup"), img));
    }
    let truth = trace::render(
        &scene,
        &camera,
        world,
        &TraceSettings { width: size.0, height: size.1, samples_per_side: rays },
    )
    .map_err(|e| e.to_string())?;
    let mut lines = Vec::new();
    let mask = trace::object_pixels(&scene, &camera, size.0, size.1);
    let mut errors = Vec::new();
    for ((name, _), (_, img)) in variants.iter().zip(&pictures) {
        let f = envmap_core::flip::flip(&truth, img);
        lines.push(f.summary(name, &mask));
        errors.push((format!("{name}: FLIP error"), f.picture));
    }
    pictures.push(("ray traced (the truth)".into(), truth));
    pictures.extend(errors);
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

    /// Start the comparison for the current view.
    pub(super) fn start_truth(&mut self) {
        self.truth_for = Some(self.truth_view());
        let Some(env) = self.prepared.clone() else {
            self.truth = Truth::Failed("the environment is still loading".into());
            return;
        };
        let room = self.traced_room();
        let scene = self.settings.scene();
        let camera = self.settings.camera;
        let size = picture_size(self.view_rect);
        let (tx, rx) = channel();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let ctx = self.ctx.clone();
            let spawned = std::thread::Builder::new().name("truth".into()).spawn(move || {
                let _ = tx.send(compute(scene, camera, env, room, size));
                ctx.request_repaint();
            });
            if let Err(e) = spawned {
                self.truth = Truth::Failed(format!("cannot start the comparison: {e}"));
                return;
            }
        }
        #[cfg(target_arch = "wasm32")]
        let _ = tx.send(compute(scene, camera, env, room, size));
        self.truth = Truth::Running(rx);
    }

    /// The window, and the result once it has come.
    pub(super) fn truth_window(&mut self, ctx: &egui::Context) {
        if let Truth::Running(rx) = &self.truth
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
                if !matches!(self.truth, Truth::Running(_)) && ui.button("Again, for this view").clicked() {
                    again = true;
                }
                if changed && matches!(self.truth, Truth::Shown(..)) {
                    ui.label(egui::RichText::new("the view has changed since these were made").weak());
                }
            });
            match &self.truth {
                Truth::Running(_) => {
                    ui.horizontal(|ui| {
                        ui.spinner();
                        ui.label("tracing the room and drawing both lookups on the CPU…");
                    });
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
