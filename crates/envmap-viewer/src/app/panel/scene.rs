//! The scene's objects: the list, the one selected (its shape, place and material), adding
//! and removing them, an orbit for the second, and dynamic reflections (the main object
//! reflecting the others through a cube map captured at its centre).

use crate::app::ViewerApp;
use envmap_core::{F0, Material, Prop, SceneObject, Shape};
use glam::Vec3;

/// Colours of the objects added, in turn.
const COLOURS: [[f32; 3]; 4] = [[0.75, 0.06, 0.05], [0.1, 0.5, 0.15], [0.1, 0.2, 0.7], [0.8, 0.6, 0.1]];

/// Face sizes offered for the dynamic cube map.
const SIZES: [u32; 4] = [64, 128, 256, 512];

impl ViewerApp {
    pub(super) fn scene_section(&mut self, ui: &mut egui::Ui) {
        if super::heading(ui, "Scene and probes", "Reset the scene") {
            let d = crate::settings::Settings::default();
            let s = &mut self.settings;
            (s.props, s.dynamic, s.orbit, s.probe, s.show_probe_box) =
                (d.props, d.dynamic, d.orbit, d.probe, d.show_probe_box);
            s.position = d.position;
            self.selected = 0;
        }
        self.reflections_ui(ui);
        let main = self.settings.object.label().to_lowercase();
        ui.selectable_value(&mut self.selected, 0, format!("1. {main} (the main object: the panels above)"));
        for (k, p) in self.settings.props.iter().enumerate() {
            ui.selectable_value(&mut self.selected, k + 1, format!("{}. {}", k + 2, p.object.shape.name()));
        }
        ui.horizontal(|ui| {
            let room = self.settings.props.len() < envmap_core::scene::MAX_PROPS;
            for shape in [Shape::Sphere, Shape::Cube, Shape::Plane] {
                let add = egui::Button::new(format!("+ {}", shape.name()));
                if ui.add_enabled(room, add).on_hover_text("Add an object").clicked() {
                    self.add_object(shape);
                }
            }
            if self.selected > 0 && ui.button("Remove").clicked() {
                self.settings.props.remove(self.selected - 1);
                self.selected -= 1;
            }
        });
        self.selected = self.selected.min(self.settings.props.len());
        if self.selected == 0 {
            ui.horizontal(|ui| {
                ui.label("Position");
                vector(ui, &mut self.settings.position, 0.05);
            });
        } else {
            let p = &mut self.settings.props[self.selected - 1];
            object_editor(ui, p);
        }
        ui.add_enabled_ui(!self.settings.props.is_empty(), |ui| {
            ui.checkbox(&mut self.settings.orbit, "Orbit: object 2 circles the main one")
                .on_hover_text("So that the main object's dynamic reflections are seen moving");
        });
        let d = &mut self.settings.dynamic;
        ui.checkbox(&mut d.on, "Dynamic reflections").on_hover_text(
            "The main object reflects a cube map of the scene around it, captured at its centre every \
             frame (depth-corrected, so near objects show where they are); the other objects keep the \
             environment",
        );
        if d.on {
            ui.horizontal(|ui| {
                ui.label("Face size");
                for s in SIZES {
                    ui.selectable_value(&mut d.size, s, s.to_string());
                }
            });
            ui.add(egui::Slider::new(&mut d.faces_per_frame, 1..=6).text("Faces a frame")).on_hover_text(
                "How many of the cube's six faces are captured again each frame (fewer: cheaper, and \
                 reflections follow a moving object a few frames late)",
            );
        }
    }

    /// Add an object of `shape` beside the others, with a colour of its own.
    pub fn add_object(&mut self, shape: Shape) {
        let k = self.settings.props.len();
        let mut object = SceneObject::new(shape);
        if shape != Shape::Plane {
            // Beside the main object, each one further along +X.
            object.transform.translation = self.settings.position + Vec3::new(2.3 * (k + 1) as f32, 0.0, 0.0);
        }
        let material = Material {
            f0: F0::DIELECTRIC,
            base_color: Vec3::from_array(COLOURS[k % COLOURS.len()]),
            ..Material::default()
        };
        self.settings.props.push(Prop { object, material, moves: false });
        self.selected = k + 1;
    }

    /// Move object 2 round the main one when the orbit is on: a full turn in 12 s, at its
    /// distance and height. Returns whether it moved (the view then redraws continuously).
    pub(crate) fn animate(&mut self, dt: f32) -> bool {
        if !self.settings.orbit || self.settings.props.is_empty() {
            return false;
        }
        let centre = self.settings.scene().object.map_or(Vec3::ZERO, |o| o.transform.translation);
        let t = &mut self.settings.props[0].object.transform.translation;
        let arm = Vec3::new(t.x - centre.x, 0.0, t.z - centre.z);
        let radius = arm.length().max(0.5);
        let angle = arm.z.atan2(arm.x) + dt.clamp(0.0, 0.1) * std::f32::consts::TAU / 12.0;
        (t.x, t.z) = (centre.x + radius * angle.cos(), centre.z + radius * angle.sin());
        true
    }
}

/// Three drag values for a vector.
fn vector(ui: &mut egui::Ui, v: &mut Vec3, speed: f64) {
    // The prefixes name each value (for screen readers too).
    for (c, axis) in [(&mut v.x, "x "), (&mut v.y, "y "), (&mut v.z, "z ")] {
        ui.add(egui::DragValue::new(c).prefix(axis).speed(speed).range(-100.0..=100.0).max_decimals(2));
    }
}

/// The selected other object: shape, position, size and material.
fn object_editor(ui: &mut egui::Ui, p: &mut Prop) {
    ui.horizontal(|ui| {
        for shape in [Shape::Sphere, Shape::Cube, Shape::Plane] {
            ui.selectable_value(&mut p.object.shape, shape, shape.name());
        }
    });
    let t = &mut p.object.transform;
    ui.horizontal(|ui| {
        ui.label("Position");
        vector(ui, &mut t.translation, 0.05);
    });
    let mut size = t.scale.max_element();
    if ui.add(egui::Slider::new(&mut size, 0.05..=20.0).logarithmic(true).text("Size")).changed() {
        t.scale = Vec3::splat(size);
    }
    let m = &mut p.material;
    ui.horizontal(|ui| {
        let mut c = m.base_color.to_array();
        egui::color_picker::color_edit_button_rgb(ui, &mut c);
        m.base_color = Vec3::from_array(c).clamp(Vec3::ZERO, Vec3::ONE);
        ui.label("Base colour");
    });
    let mut f0 = m.f0.get();
    if ui.add(egui::Slider::new(&mut f0, 0.0..=1.0).text("F0")).changed()
        && let Ok(v) = F0::new(f0)
    {
        m.f0 = v;
    }
    ui.add(egui::Slider::new(&mut m.roughness, 0.0..=1.0).fixed_decimals(2).text("Roughness"));
    ui.checkbox(&mut m.env_mapping, "Environment mapping");
    // A plane has no inside to let light through.
    if p.object.shape == Shape::Plane {
        m.transmission.weight = 0.0;
    }
}
