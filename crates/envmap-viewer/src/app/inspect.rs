//! Inspect a ray: a click on the object shows what the method computed at that point.
//!
//! N, V and R are drawn as arrows from the surface point in the 3D view, and a window
//! reads out the cube face and (u, v) that R hits, cos θ, F, L_m, L_d and L_o
//! ([`envmap_core::inspect`]), with the face itself and the sampled texel marked. The ray
//! picked stays picked while the camera moves (the arrows are in world space); the
//! numbers follow the material, the light and the environment as they change.

use super::ViewerApp;
use envmap_core::inspect::{Intersect, Probe, builtin_intersect, probe_ray};
use envmap_core::{Face, Scene};
use glam::{Vec2, Vec3};

/// The ray being inspected, and what was computed along it for which inputs.
pub(super) struct Inspected {
    eye: Vec3,
    dir: Vec3,
    pixel: Vec2,
    /// The scene and environment the probe was computed for.
    inputs: Option<(Scene, u64)>,
    probe: Option<Probe>,
    /// The inset: the face R hits, as a texture, for the environment it came from.
    inset: Option<(u64, Face, egui::TextureHandle)>,
}

impl ViewerApp {
    /// The probe of the ray being inspected, if the ray meets the object.
    pub fn probe(&self) -> Option<&Probe> {
        self.inspected.as_ref()?.probe.as_ref()
    }

    /// Inspect the ray under a click at `pos` in the single 3D view `pane`.
    pub(super) fn inspect_click(&mut self, pane: egui::Rect, pos: egui::Pos2, ppp: f32) {
        let size =
            (((pane.width() * ppp).round() as u32).max(1), ((pane.height() * ppp).round() as u32).max(1));
        let pixel = Vec2::new((pos.x - pane.min.x) * ppp, (pos.y - pane.min.y) * ppp);
        let rays = envmap_core::camera::RayGen::new(&self.settings.camera, size.0, size.1);
        let dir = rays.dir(rays.ndc(pixel));
        self.inspected =
            Some(Inspected { eye: rays.eye, dir, pixel, inputs: None, probe: None, inset: None });
        self.update_probe();
        if self.probe().is_some() {
            self.status = None;
        } else {
            // A click beside the object picks nothing; say so rather than show stale numbers.
            self.status = Some("that ray misses the object: click on it to inspect a ray".into());
            self.inspected = None;
        }
    }

    /// Compute the probe again if the scene or the environment changed.
    pub(super) fn update_probe(&mut self) {
        let scene = self.drawable(self.settings.scene());
        let Some(env) = self.prepared.clone() else { return };
        let Some(ins) = &mut self.inspected else { return };
        let inputs = Some((scene.clone(), env.key()));
        if ins.inputs == inputs {
            return;
        }
        let model = self.pick_model.clone();
        let intersect: Box<Intersect<'static>> = match (builtin_intersect(&scene), model) {
            (Some(f), _) => Box::new(f),
            (None, Some(m)) if scene.object.is_some() => Box::new(move |o, d| m.intersect(o, d)),
            _ => Box::new(|_, _| None),
        };
        let irradiance = env.irradiance();
        ins.probe =
            probe_ray(&scene, env.cube(), irradiance.as_ref(), ins.eye, ins.dir, ins.pixel, &*intersect);
        ins.inputs = inputs;
    }

    /// Draw N, V and R from the inspected point into the 3D view `pane`.
    pub(super) fn draw_probe_arrows(&self, painter: &egui::Painter, pane: egui::Rect) {
        let Some(p) = self.probe() else { return };
        let camera = &self.settings.camera;
        let view_proj = camera.view_proj(pane.width() / pane.height().max(1.0));
        let to_screen = |w: Vec3| -> Option<egui::Pos2> {
            let c = view_proj * w.extend(1.0);
            if c.w <= 1e-6 {
                return None;
            }
            let ndc = c.truncate() / c.w;
            Some(egui::pos2(
                pane.min.x + (ndc.x * 0.5 + 0.5) * pane.width(),
                pane.min.y + (0.5 - ndc.y * 0.5) * pane.height(),
            ))
        };
        let scale = self.model.as_ref().map_or(0.6, |(_, _, r)| 0.4 * r);
        let Some(origin) = to_screen(p.point) else { return };
        for (name, v, color) in [
            ("N", p.n, egui::Color32::from_rgb(255, 210, 40)),
            ("V", p.v, egui::Color32::from_rgb(235, 235, 235)),
            ("R", p.r, egui::Color32::from_rgb(255, 60, 200)),
        ] {
            let Some(tip) = to_screen(p.point + v * scale) else { continue };
            painter.arrow(origin, tip - origin, egui::Stroke::new(2.5, color));
            painter.text(tip, egui::Align2::LEFT_BOTTOM, name, egui::FontId::proportional(16.0), color);
        }
        painter.circle_filled(origin, 3.5, egui::Color32::BLACK);
        painter.circle_stroke(origin, 3.5, egui::Stroke::new(1.5, egui::Color32::WHITE));
    }

    /// The readout window, while a ray is inspected.
    pub(super) fn probe_window(&mut self, ctx: &egui::Context) {
        self.update_probe();
        let Some(p) = self.probe().copied() else { return };
        let Some(env) = self.prepared.clone() else { return };
        let cube = env.cube();
        let mut open = true;
        let inset = self.inset_texture(ctx, env.key(), cube, p.face);
        egui::Window::new("Inspect a ray")
            .open(&mut open)
            // At the view's right edge, away from the object in its middle; it can be moved.
            .pivot(egui::Align2::RIGHT_TOP)
            .default_pos(self.view_rect.map_or(egui::pos2(990.0, 10.0), |r| r.right_top() + egui::vec2(-10.0, 10.0)))
            .resizable(false)
            .show(ctx, |ui| {
                let v3 = |v: Vec3| format!("({:+.3}, {:+.3}, {:+.3})", v.x, v.y, v.z);
                let rgb = |v: Vec3| format!("({:.3}, {:.3}, {:.3})", v.x, v.y, v.z);
                let m = &self.settings.material;
                egui::Grid::new("probe").num_columns(2).striped(true).show(ui, |ui| {
                    let mut row = |k: &str, v: String| {
                        ui.label(k);
                        ui.label(v);
                        ui.end_row();
                    };
                    row("Pixel", format!("({:.0}, {:.0})", p.pixel.x, p.pixel.y));
                    row("Point, world", v3(p.point));
                    row("N (normal), world", v3(p.n));
                    row("V (to the eye), world", v3(p.v));
                    row("R = 2(N·V)N − V, world", v3(p.r));
                    row("cos θ = N·V", format!("{:.4}", p.cos_theta));
                    let f0 = m.f0.get();
                    let how = if m.roughness > 0.0 { "split-sum, rough" } else { "Schlick" };
                    row("F", format!("{:.4} ({how}, F0 = {f0})", p.f));
                    if self.settings.probe.local {
                        row("Lookup, world", format!("{}, R box-projected", v3(p.lookup)));
                    }
                    let scene = self.settings.scene();
                    let turn = scene.env_rotation_deg + scene.convention.turn_deg();
                    let turned = if turn.rem_euclid(360.0).abs() > 1e-3 {
                        format!("turned {turn:.0}°, ")
                    } else {
                        String::new()
                    };
                    row("Lookup, cube space", format!("{} = {turned}(x, y, −z)", v3(p.r_cube)));
                    row(
                        "Face (largest |c|)",
                        format!("{}: cube {}, world {}", p.face.file_name(), p.face.label(), side(p.face_world)),
                    );
                    row(
                        "(u, v)",
                        format!("({:.4}, {:.4}); texel ({}, {}) of {}²", p.uv.x, p.uv.y, p.texel.0, p.texel.1, cube.size()),
                    );
                    row("L_m (environment)", rgb(p.l_m));
                    row("L_d (Phong)", rgb(p.l_d));
                    let how = if m.env_mapping { "F·L_m + (1 − F)·L_d" } else { "L_d (environment mapping off)" };
                    row("L_o", format!("{} = {how}", rgb(p.l_o)));
                });
                ui.horizontal(|ui| {
                    for (name, c) in [("L_m", p.l_m), ("L_d", p.l_d), ("L_o", p.displayed)] {
                        let [r, g, b] = envmap_core::color::linear_to_srgb8(c);
                        let (rect, _) = ui.allocate_exact_size(egui::vec2(28.0, 18.0), egui::Sense::hover());
                        ui.painter().rect_filled(rect, 2.0, egui::Color32::from_rgb(r, g, b));
                        ui.label(name);
                    }
                });
                ui.label(format!("{}, the face file read, its texel marked:", p.face.file_name()));
                let side = 128.0;
                let (rect, _) = ui.allocate_exact_size(egui::vec2(side, side), egui::Sense::hover());
                if let Some(tex) = &inset {
                    let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
                    ui.painter().image(tex.id(), rect, uv, egui::Color32::WHITE);
                }
                let at = rect.min + egui::vec2(p.uv.x, p.uv.y) * side;
                let texel = side / cube.size() as f32;
                ui.painter().circle_stroke(at, (texel * 0.5).max(5.0), egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 60, 200)));
                ui.painter().circle_filled(at, 1.5, egui::Color32::WHITE);
                ui.small(
                    "World space: right-handed, +Y up. The cube map's space mirrors z\n(turned first by the environment's rotation). L_m is read at level 0\n(bilinear); the picture reads the mip level its footprint asks for.",
                );
            });
        if !open || ctx.input(|i| i.key_pressed(egui::Key::Escape)) {
            self.inspected = None;
        }
    }

    /// The face texture for the inset, made once per environment and face.
    fn inset_texture(
        &mut self,
        ctx: &egui::Context,
        key: u64,
        cube: &envmap_core::CubeMap,
        face: Face,
    ) -> Option<egui::TextureHandle> {
        let ins = self.inspected.as_mut()?;
        if let Some((k, f, tex)) = &ins.inset
            && *k == key
            && *f == face
        {
            return Some(tex.clone());
        }
        // Large faces are shown small: at most 256² texels go to the GPU for the inset.
        let img = cube.face_image(face);
        let img = if img.width() > 256 {
            image::imageops::resize(&img, 256, 256, image::imageops::FilterType::Triangle)
        } else {
            img
        };
        let size = [img.width() as usize, img.height() as usize];
        let color = egui::ColorImage::from_rgba_unmultiplied(size, img.as_raw());
        let tex = ctx.load_texture("inspect-face", color, egui::TextureOptions::NEAREST);
        ins.inset = Some((key, face, tex.clone()));
        Some(tex)
    }
}

/// A world direction as an axis label (`+Z`) where it is one, else its components.
fn side(d: Vec3) -> String {
    for (axis, name) in [(Vec3::X, "X"), (Vec3::Y, "Y"), (Vec3::Z, "Z")] {
        for (sign, s) in [(1.0, "+"), (-1.0, "-")] {
            if (d - sign * axis).length() < 1e-3 {
                return format!("{s}{name}");
            }
        }
    }
    format!("({:+.2}, {:+.2}, {:+.2})", d.x, d.y, d.z)
}
