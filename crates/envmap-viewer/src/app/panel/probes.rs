//! The scene's reflection probes: the list, the one selected (its capture point, proxy
//! and influence boxes, blend distance and importance), adding and removing them. The view
//! draws each probe's boxes (view3d.rs); an edit keeps every probe valid, so that what is
//! drawn is always a scene the renderers take.

use crate::app::ViewerApp;
use envmap_core::probes::MAX_PROBES;
use envmap_core::{Parallax, ReflectionProbe};
use glam::Vec3;

impl ViewerApp {
    pub(super) fn probes_section(&mut self, ui: &mut egui::Ui) {
        ui.label("Reflection probes");
        let id = egui::Id::unique("selected probe");
        let mut selected: usize = ui.data(|d| d.get_temp(id)).unwrap_or(0);
        let probes = &mut self.settings.probes;
        for (k, p) in probes.iter().enumerate() {
            let baked = if p.cube.is_some() { "baked" } else { "not baked" };
            ui.selectable_value(&mut selected, k, format!("probe {} at {:.1} ({baked})", k + 1, p.position));
        }
        ui.horizontal(|ui| {
            let room = probes.len() < MAX_PROBES;
            if ui
                .add_enabled(room, egui::Button::new("+ probe"))
                .on_hover_text("Add a probe at the camera's target")
                .clicked()
            {
                let at = self.settings.camera.target;
                probes.push(ReflectionProbe::in_box(at, at - Vec3::splat(2.0), at + Vec3::splat(2.0), 0.5));
                selected = probes.len() - 1;
            }
            if selected < probes.len() && ui.button("Remove probe").clicked() {
                probes.remove(selected);
                selected = selected.saturating_sub(1);
            }
        });
        if let Some(p) = probes.get_mut(selected) {
            let before = p.clone();
            row(ui, "Capture point", &mut p.position);
            row(ui, "Proxy min", &mut p.proxy[0]);
            row(ui, "Proxy max", &mut p.proxy[1]);
            row(ui, "Influence min", &mut p.influence[0]);
            row(ui, "Influence max", &mut p.influence[1]);
            row(ui, "Blend", &mut p.blend);
            ui.add(egui::DragValue::new(&mut p.importance).prefix("importance ").range(-100..=100));
            let mut depth = p.parallax == Parallax::Depth;
            if ui
                .checkbox(&mut depth, "Search by depth")
                .on_hover_text(
                    "Find what each reflection meets by the distances the bake keeps, not on the proxy box \
                     (parallax = \"depth\"; bakes from envmap bake-probes or Bake probes here)",
                )
                .changed()
            {
                p.parallax = if depth { Parallax::Depth } else { Parallax::Box };
            }
            repair(p);
            // How lookups search needs no new bake; anything else does.
            let moved = ReflectionProbe { parallax: before.parallax, ..p.clone() } != before;
            if moved && p.cube.is_some() {
                // The cube was baked for the old capture point: it stays until baked again.
                ui.small("Moved: bake again (envmap bake-probes) for a cube captured here");
            }
        }
        if probes.is_empty() {
            ui.small("None: add one, or open a scene file with [[probes]]");
        }
        ui.add_enabled_ui(!self.settings.probes.is_empty() && !self.baking_probes(), |ui| {
            if ui
                .button(if self.baking_probes() { "Baking…" } else { "Bake probes here" })
                .on_hover_text(
                    "Capture each probe's cube from the scene as it is now on the GPU (128², not saved: \
                     envmap bake-probes writes them)",
                )
                .clicked()
            {
                self.ask_probe_bake();
            }
        });
        ui.checkbox(&mut self.settings.probe_weights, "Show probe weights").on_hover_text(
            "Colour each reflective pixel by the probes that light it (red, green, blue, yellow in the \
             blending order) times their weights, the environment's share grey",
        );
        ui.data_mut(|d| d.insert_temp(id, selected));
    }
}

/// A labelled row of three drag values.
fn row(ui: &mut egui::Ui, label: &str, v: &mut Vec3) {
    ui.horizontal(|ui| {
        ui.label(label);
        for (c, axis) in [(&mut v.x, "x "), (&mut v.y, "y "), (&mut v.z, "z ")] {
            ui.add(egui::DragValue::new(c).prefix(axis).speed(0.05).range(-1000.0..=1000.0).max_decimals(2));
        }
    });
}

/// Keep `p` valid after an edit: boxes at least 0.1 deep on every axis, the capture point
/// inside its proxy box, the blend at most half the influence box.
pub(crate) fn repair(p: &mut ReflectionProbe) {
    for b in [&mut p.proxy, &mut p.influence] {
        b[1] = b[1].max(b[0] + 0.1);
    }
    p.position = p.position.clamp(p.proxy[0], p.proxy[1]);
    p.blend = p.blend.clamp(Vec3::ZERO, (p.influence[1] - p.influence[0]) * 0.5);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_edit_is_repaired_into_a_valid_probe() {
        let mut p = ReflectionProbe::in_box(Vec3::ZERO, Vec3::splat(-1.0), Vec3::splat(1.0), 0.5);
        p.proxy[1].x = -3.0;
        p.influence[0].y = 5.0;
        p.position = Vec3::new(9.0, 0.0, 0.0);
        p.blend = Vec3::new(-1.0, 50.0, 0.2);
        repair(&mut p);
        assert!(p.validate().is_ok(), "{p:?}");
    }
}
