//! The environment: built-ins, files, the path field, loading and errors; and how the
//! cube map is looked up (distant, or box-projected from a local probe).

use crate::app::ViewerApp;
use envmap_core::LocalProbe;
use glam::Vec3;

impl ViewerApp {
    pub(super) fn environment_section(&mut self, ui: &mut egui::Ui, now: f64) {
        if super::heading(ui, "Environment", "Reset the environment") && self.settings.env != "builtin:sky" {
            self.load(ui.ctx(), "builtin:sky".into(), now);
        }
        ui.horizontal(|ui| {
            for (label, spec) in
                [("Sky", "builtin:sky"), ("Debug", "builtin:debug"), ("Room", "builtin:room")]
            {
                let on = self.settings.env == spec;
                if ui.selectable_label(on, label).clicked() && !on {
                    self.load(ui.ctx(), spec.into(), now);
                }
            }
            self.open_environment_buttons(ui, now);
        });
        ui.horizontal(|ui| {
            self.examples_menu(ui);
            let edit = ui.add(
                egui::TextEdit::singleline(&mut self.env_text)
                    .hint_text("path (an environment or a .glb) or builtin:NAME")
                    .desired_width(f32::INFINITY),
            );
            if std::mem::take(&mut self.focus_path) {
                edit.request_focus();
            }
            if edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                let spec = self.env_text.trim().to_string();
                self.open_path(ui.ctx(), spec, now);
            }
        });
        ui.label(egui::RichText::new("Or drop a file or folder onto the window.").weak());
        let compare = ui.button("Compare with the ray-traced truth").on_hover_text(
            "Each lookup (distant; box-projected in builtin:room; dynamic with other objects) beside the \
             ray tracer's picture, with its FLIP error. The tracer knows builtin:room's walls as geometry \
             and any other environment as infinitely far",
        );
        if compare.clicked() {
            self.start_truth();
        }
    }

    /// Distant or box-projected lookups, and the probe's capture point and box.
    pub(super) fn reflections_ui(&mut self, ui: &mut egui::Ui) {
        let p = &mut self.settings.probe;
        ui.horizontal(|ui| {
            ui.label("Reflections");
            ui.selectable_value(&mut p.local, false, "Distant").on_hover_text(
                "The cube map as infinitely far surroundings: the lookup depends on direction alone",
            );
            ui.selectable_value(&mut p.local, true, "Box-projected").on_hover_text(
                "A local probe: each lookup meets the proxy box first and reads the cube map towards that \
                 point from where it was captured (parallax-corrected; exact for builtin:room)",
            );
        });
        // Shown whether on or not, so that nothing below moves when it is switched.
        let local = p.local;
        let edit = |ui: &mut egui::Ui, label: &str, v: &mut Vec3| {
            ui.horizontal(|ui| {
                let name = ui.label(label).id;
                for c in [&mut v.x, &mut v.y, &mut v.z] {
                    ui.add(egui::DragValue::new(c).speed(0.05).range(-1000.0..=1000.0).max_decimals(2))
                        .labelled_by(name);
                }
            });
        };
        let show_box = &mut self.settings.show_probe_box;
        ui.add_enabled_ui(local, |ui| {
            edit(ui, "Captured at", &mut p.position);
            edit(ui, "Box from", &mut p.min);
            edit(ui, "Box to", &mut p.max);
            *p = keep_valid(*p);
            ui.checkbox(show_box, "Show the box in the view").on_hover_text(
                "Outline the proxy box and mark the capture point, to fit the box to the room",
            );
        });
        if ui.button("The room's probe").on_hover_text("builtin:room's box, captured at its centre").clicked()
        {
            *p = LocalProbe::room();
        }
    }
}

/// `p` with each box corner at least a hair below the other and the capture point inside
/// the box, whatever was dragged.
fn keep_valid(mut p: LocalProbe) -> LocalProbe {
    p.max = p.max.max(p.min + Vec3::splat(0.01));
    p.position = p.position.clamp(p.min, p.max);
    p
}

/// Entering `builtin:room` turns box projection on with its own box; leaving it for
/// another environment turns it off (a probe only fits the cube map it came with).
pub(crate) fn probe_for(probe: LocalProbe, from: &str, to: &str) -> LocalProbe {
    let room = |s: &str| s == "builtin:room";
    match (room(from), room(to)) {
        (false, true) => LocalProbe::room(),
        (true, false) => LocalProbe { local: false, ..probe },
        _ => probe,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_room_brings_its_probe_and_takes_it_away() {
        let off = LocalProbe::default();
        assert_eq!(probe_for(off, "builtin:sky", "builtin:room"), LocalProbe::room());
        let moved = LocalProbe { position: Vec3::new(1.0, 1.0, 1.0), ..LocalProbe::room() };
        assert!(!probe_for(moved, "builtin:room", "builtin:sky").local);
        assert_eq!(probe_for(moved, "builtin:room", "builtin:room"), moved, "a reload keeps the edits");
        assert_eq!(probe_for(off, "builtin:sky", "a.hdr"), off);
    }

    #[test]
    fn dragged_probes_stay_valid() {
        let bad = LocalProbe::new(Vec3::splat(9.0), Vec3::ONE, Vec3::NEG_ONE);
        keep_valid(bad).validate().unwrap();
    }
}
