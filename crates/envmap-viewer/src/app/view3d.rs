//! The 3D view: one pane, or the compare mode's four, each drawn by the renderer through a
//! paint callback; the camera's mouse and touch input; the inspected ray's arrows and the
//! local probe's box.

use super::ViewerApp;
use crate::gpu_view::{ViewCallback, ViewerGpu};
use envmap_core::OrbitCamera;
use glam::{Mat4, Vec3, Vec4};

/// The status line's height in egui's default style, in points.
const STATUS_LINE_POINTS: f32 = 25.0;

/// The pixels a pane of `size` is drawn at under the resolution scale (fewer, filtered up
/// to the pane).
fn drawn_size(size: (u32, u32), scale: f32) -> (u32, u32) {
    if scale < 0.999 {
        let s = |v: u32| ((v as f32 * scale).round() as u32).max(1);
        (s(size.0), s(size.1))
    } else {
        size
    }
}

/// The part of the world segment `a`–`b` in front of the eye, in `pane`'s screen points
/// under `view_proj`: clipped where it crosses the near plane (w = 0 would divide by
/// nothing), `None` when wholly behind.
fn segment_on_screen(
    view_proj: Mat4,
    pane: egui::Rect,
    a: Vec3,
    b: Vec3,
) -> Option<(egui::Pos2, egui::Pos2)> {
    const NEAR_W: f32 = 1e-3;
    let (mut ca, mut cb) = (view_proj * a.extend(1.0), view_proj * b.extend(1.0));
    if ca.w < NEAR_W && cb.w < NEAR_W {
        return None;
    }
    // Move the end behind the eye to where the segment crosses w = NEAR_W.
    let cut = |p: Vec4, q: Vec4| p + (q - p) * ((NEAR_W - p.w) / (q.w - p.w));
    if ca.w < NEAR_W {
        ca = cut(ca, cb);
    } else if cb.w < NEAR_W {
        cb = cut(cb, ca);
    }
    let screen = |c: Vec4| {
        let ndc = c.truncate() / c.w;
        egui::pos2(
            pane.min.x + (ndc.x * 0.5 + 0.5) * pane.width(),
            pane.min.y + (0.5 - ndc.y * 0.5) * pane.height(),
        )
    };
    Some((screen(ca), screen(cb)))
}

impl ViewerApp {
    /// Have the pipelines of the first frame made now, for a window of `screen` (points,
    /// and pixels per point): the main view's size guessed from it as the layout will
    /// make it (the side panel, if open, and the status line, [`STATUS_LINE_POINTS`]). A
    /// wrong guess costs nothing but the early start: the frame makes what it needs.
    pub(super) fn premake(&self, rs: &egui_wgpu::RenderState, (points, ppp): ([f32; 2], f32)) {
        if self.settings.compare {
            return;
        }
        let panel = if self.settings.side_panel { super::panel::PANEL_WIDTH } else { 0.0 };
        let px = |v: f32| (v * ppp).round().max(0.0) as u32;
        let size = (px(points[0] - panel), px(points[1] - STATUS_LINE_POINTS));
        if size.0 == 0 || size.1 == 0 {
            return;
        }
        let size = drawn_size(size, self.resolution.scale);
        let scene = self.drawable(self.settings.scene());
        let mut renderer = rs.renderer.write();
        if let Some(gpu) = renderer.callback_resources.get_mut::<ViewerGpu>() {
            // A frame that cannot be prepared yet says why when it is drawn.
            let _ = gpu.premake(&rs.device, &rs.queue, &scene, &self.settings.camera, size);
        }
    }

    /// Outline the local probe's box and mark its capture point in `pane`, while the probe
    /// is on and the outline asked for.
    pub(super) fn draw_probe_box(&self, painter: &egui::Painter, pane: egui::Rect) {
        if !self.settings.show_probe_box {
            return;
        }
        let view_proj = self.settings.camera.view_proj(pane.width() / pane.height().max(1.0));
        let painter = painter.with_clip_rect(pane);
        let draw_box = |[lo, hi]: [Vec3; 2], stroke: egui::Stroke| {
            let corner = |i: u32| {
                Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                )
            };
            // The twelve edges: corners one bit apart.
            for i in 0..8u32 {
                for bit in [1, 2, 4] {
                    if i & bit == 0
                        && let Some((a, b)) = segment_on_screen(view_proj, pane, corner(i), corner(i | bit))
                    {
                        painter.line_segment([a, b], stroke);
                    }
                }
            }
        };
        // The capture point: a small axis cross.
        let cross = |at: Vec3, arm: f32| {
            for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
                if let Some((a, b)) = segment_on_screen(view_proj, pane, at - axis * arm, at + axis * arm) {
                    painter
                        .line_segment([a, b], egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 240, 80)));
                }
            }
        };
        let p = &self.settings.probe;
        if p.local {
            draw_box([p.min, p.max], egui::Stroke::new(1.5, egui::Color32::from_rgb(80, 230, 255)));
            cross(p.position, 0.02 * (p.max - p.min).max_element());
        }
        // Each reflection probe: its proxy box solid, its influence box fainter.
        for r in &self.settings.probes {
            draw_box(r.proxy, egui::Stroke::new(1.5, egui::Color32::from_rgb(80, 230, 255)));
            draw_box(
                r.influence,
                egui::Stroke::new(1.0, egui::Color32::from_rgba_unmultiplied(255, 160, 60, 160)),
            );
            cross(r.position, 0.02 * (r.proxy[1] - r.proxy[0]).max_element());
        }
    }

    pub(super) fn controls(&mut self, ui: &egui::Ui, response: &egui::Response) {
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

    pub(super) fn view_3d(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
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
        let panes: Vec<(String, envmap_core::Scene)> =
            if self.settings.compare { base.compare_variants() } else { vec![(String::new(), base)] };
        // One pane, or a 2 × 2 grid: dielectric, moderate / metal, no envmap.
        let (cols, rows) = if panes.len() == 1 { (1, 1) } else { (2, 2) };
        let cell = egui::vec2(rect.width() / cols as f32, rect.height() / rows as f32);
        let hovering_files = ui.input(|i| !i.raw.hovered_files.is_empty());
        for (i, (label, scene)) in panes.into_iter().enumerate() {
            let at = egui::vec2((i % cols) as f32 * cell.x, (i / cols) as f32 * cell.y);
            let pane = egui::Rect::from_min_size(rect.min + at, cell);
            // Rounded as egui-wgpu rounds the callback's viewport (each side on its own), so
            // that a frame drawn into egui's pass fills it pixel for pixel.
            let px = |a: f32, b: f32| ((b * ppp).round() - (a * ppp).round()).max(0.0) as u32;
            let size = (px(pane.min.x, pane.max.x), px(pane.min.y, pane.max.y));
            // A window shrunk to nothing draws nothing, and crashes nothing.
            if size.0 == 0 || size.1 == 0 {
                continue;
            }
            let size = (size.0.min(max), size.1.min(max));
            // The resolution scale: fewer pixels, filtered up to the pane.
            let drawn = drawn_size(size, self.resolution.scale);
            // The benchmark's readback comes from the main view.
            let sync = if i == 0 { self.frame_sync.take() } else { None };
            // Warming up pipeline variants waits while a benchmark runs.
            let warm = self.bench.as_ref().is_none_or(|b| b.result().is_some());
            let cb = ViewCallback {
                slot: i,
                scene,
                camera: self.settings.camera,
                size: drawn,
                layers: self.layers,
                sync,
                warm,
                scaled: drawn != size,
            };
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(pane, cb));
            if cols == 1 {
                // A click (not a drag) on the object inspects its ray; in compare mode the
                // four panes show four materials, and a click picks nothing.
                if response.clicked()
                    && let Some(pos) = response.interact_pointer_pos()
                {
                    self.inspect_click(pane, pos, ppp);
                }
                self.draw_probe_arrows(ui.painter(), pane);
                self.draw_probe_box(ui.painter(), pane);
            }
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_are_cut_at_the_eye_not_flipped_behind_it() {
        let cam = OrbitCamera { yaw_deg: 0.0, pitch_deg: 0.0, ..OrbitCamera::default() };
        let vp = cam.view_proj(1.0);
        let pane = egui::Rect::from_min_size(egui::pos2(0.0, 0.0), egui::vec2(100.0, 100.0));
        // In front: the target lands in the middle.
        let (a, _) = segment_on_screen(vp, pane, Vec3::ZERO, Vec3::X).unwrap();
        assert!((a.x - 50.0).abs() < 1e-3 && (a.y - 50.0).abs() < 1e-3, "{a:?}");
        // Wholly behind the eye (at z = 3.4): nothing.
        assert!(segment_on_screen(vp, pane, Vec3::new(0.0, 0.0, 5.0), Vec3::new(1.0, 0.0, 6.0)).is_none());
        // From in front to behind, to the right of the eye: the cut end goes off to the
        // right, never wraps round to the left.
        let (a, b) =
            segment_on_screen(vp, pane, Vec3::new(0.5, 0.0, 0.0), Vec3::new(0.5, 0.0, 10.0)).unwrap();
        assert!(a.x > 50.0 && b.x > a.x, "{a:?} {b:?}");
    }
}
