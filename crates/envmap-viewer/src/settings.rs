//! What the viewer remembers between runs (eframe persistence).

use envmap_core::tonemap::ToneMapper;
use envmap_core::{DirectionalLight, Material, OrbitCamera, Scene, SceneObject, Shape};
use serde::{Deserialize, Serialize};

/// The reflective object chosen in the UI.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ObjectChoice {
    /// The unit sphere.
    Sphere,
    /// The cube.
    Cube,
    /// The square ground plane.
    Plane,
    /// The loaded glTF model.
    Model,
    /// No object: the skybox alone.
    None,
}

impl ObjectChoice {
    /// Every choice, in menu order.
    pub const ALL: [ObjectChoice; 5] = [
        ObjectChoice::Sphere,
        ObjectChoice::Cube,
        ObjectChoice::Plane,
        ObjectChoice::Model,
        ObjectChoice::None,
    ];

    /// The menu label.
    pub fn label(self) -> &'static str {
        match self {
            ObjectChoice::Sphere => "Sphere",
            ObjectChoice::Cube => "Cube",
            ObjectChoice::Plane => "Plane",
            ObjectChoice::Model => "Model",
            ObjectChoice::None => "None",
        }
    }

    /// The choice for a shape, or none.
    pub fn from_shape(shape: Option<Shape>) -> Self {
        match shape {
            Some(Shape::Sphere) => ObjectChoice::Sphere,
            Some(Shape::Cube) => ObjectChoice::Cube,
            Some(Shape::Plane) => ObjectChoice::Plane,
            Some(Shape::Model) => ObjectChoice::Model,
            None => ObjectChoice::None,
        }
    }

    fn shape(self) -> Option<Shape> {
        match self {
            ObjectChoice::Sphere => Some(Shape::Sphere),
            ObjectChoice::Cube => Some(Shape::Cube),
            ObjectChoice::Plane => Some(Shape::Plane),
            ObjectChoice::Model => Some(Shape::Model),
            ObjectChoice::None => None,
        }
    }
}

/// The viewer's persistent state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The environment: `builtin:...` or a path.
    pub env: String,
    /// The object.
    pub object: ObjectChoice,
    /// The glTF model last opened (shown when `object` is `Model`).
    pub model: Option<String>,
    /// Where the main object stands (its centre).
    pub position: glam::Vec3,
    /// Its material, F0 included.
    pub material: Material,
    /// The other objects of the scene, each with its own material.
    pub props: Vec<envmap_core::Prop>,
    /// The scene file's reflection probes (their cubes named by path).
    #[serde(default)]
    pub probes: Vec<envmap_core::ReflectionProbe>,
    /// Draw which probes light each reflective pixel, and their weights, instead.
    #[serde(default)]
    pub probe_weights: bool,
    /// The main object reflects a cube map captured around it.
    pub dynamic: envmap_core::DynamicReflections,
    /// The second object (the first other one) circles the main object, to show
    /// dynamic reflections moving.
    pub orbit: bool,
    /// The light.
    pub light: DirectionalLight,
    /// The camera.
    pub camera: OrbitCamera,
    /// Draw the environment behind the object.
    pub skybox: bool,
    /// Show F0 0.04, 0.1, 1.0 and no envmap side by side.
    pub compare: bool,
    /// The side panel is open.
    pub side_panel: bool,
    /// Size for "Render…".
    pub render_size: [u32; 2],
    /// Exposure in stops.
    pub exposure: f32,
    /// The tone mapper.
    pub tonemap: ToneMapper,
    /// Rotation of the environment about +Y, in degrees.
    pub env_rotation_deg: f32,
    /// Whose cube-map convention lookups follow.
    pub convention: envmap_core::Convention,
    /// Ambient light from the environment's irradiance.
    pub diffuse_ibl: bool,
    /// The local probe: box-projected lookups, its capture point and box.
    pub probe: envmap_core::LocalProbe,
    /// Outline the probe's box and mark its capture point in the 3D view.
    pub show_probe_box: bool,
    /// Most bytes of decoded data a load may hold (`--memory-budget`).
    pub memory_budget: u64,
    /// Face size environments are resampled to while they load (`--face-size`).
    pub face_size: Option<u32>,
    /// The most of the view's pixels the 3D view is drawn at, 0.25 to 1.
    pub resolution_scale: f32,
    /// Lower the resolution while frames are slow (`app::resolution`).
    pub auto_resolution: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            env: "builtin:sky".into(),
            object: ObjectChoice::Sphere,
            model: None,
            position: glam::Vec3::ZERO,
            material: Material::default(),
            props: Vec::new(),
            probes: Vec::new(),
            probe_weights: false,
            dynamic: envmap_core::DynamicReflections::default(),
            orbit: false,
            light: DirectionalLight::default(),
            camera: OrbitCamera::default(),
            skybox: true,
            compare: false,
            side_panel: true,
            render_size: [1920, 1080],
            exposure: 0.0,
            tonemap: ToneMapper::None,
            env_rotation_deg: 0.0,
            convention: envmap_core::Convention::Envmap,
            diffuse_ibl: false,
            probe: envmap_core::LocalProbe::default(),
            show_probe_box: true,
            memory_budget: envmap_core::load::DEFAULT_MEMORY_BUDGET,
            face_size: None,
            resolution_scale: 1.0,
            auto_resolution: true,
        }
    }
}

impl Settings {
    /// The scene these settings describe.
    pub fn scene(&self) -> Scene {
        Scene {
            object: self.object.shape().map(|s| {
                let mut o = SceneObject::new(s);
                o.transform.translation += self.position;
                o
            }),
            material: self.material,
            props: self.props.clone(),
            probes: self.probes.clone(),
            dynamic: self.dynamic,
            light: self.light,
            skybox: self.skybox,
            exposure: self.exposure,
            tonemap: self.tonemap,
            env_rotation_deg: self.env_rotation_deg,
            convention: self.convention,
            diffuse_ibl: self.diffuse_ibl,
            probe: self.probe,
            ..Scene::default()
        }
    }

    /// Take over what `scene` describes (object, material, light, skybox, exposure, tone
    /// mapper, rotation, convention, diffuse light, probe): the inverse of [`Settings::scene`].
    pub fn set_scene(&mut self, scene: &Scene) {
        self.object = ObjectChoice::from_shape(scene.object.map(|o| o.shape));
        // Relative to the shape's own default placement (a plane sits under the origin).
        self.position = scene.object.map_or(glam::Vec3::ZERO, |o| {
            o.transform.translation - SceneObject::new(o.shape).transform.translation
        });
        self.material = scene.material;
        self.props = scene.props.clone();
        self.probes = scene.probes.clone();
        self.dynamic = scene.dynamic;
        self.light = scene.light;
        self.skybox = scene.skybox;
        self.exposure = scene.exposure;
        self.tonemap = scene.tonemap;
        self.env_rotation_deg = scene.env_rotation_deg;
        self.convention = scene.convention;
        self.diffuse_ibl = scene.diffuse_ibl;
        self.probe = scene.probe;
    }

    /// Repair values a stored file (or a bug) could have made invalid.
    pub fn sanitized(mut self) -> Self {
        let d = Settings::default();
        if self.material.validate().is_err() {
            self.material = d.material;
        }
        if DirectionalLight::new(self.light.direction, self.light.color).is_err() {
            self.light = d.light;
        }
        if self.camera.validate().is_err() {
            self.camera = d.camera;
        }
        if !Scene::EXPOSURE_RANGE.contains(&self.exposure) {
            self.exposure = d.exposure;
        }
        if self.probe.validate().is_err() {
            self.probe = d.probe;
        }
        if !self.position.is_finite() {
            self.position = d.position;
        }
        if envmap_core::probes::validate_all(&self.probes).is_err() {
            self.probes = d.probes.clone();
        }
        let probe = Scene { props: self.props.clone(), dynamic: self.dynamic, ..Scene::default() };
        if probe.validate().is_err() {
            self.props = d.props;
            self.dynamic = d.dynamic;
        }
        if !self.env_rotation_deg.is_finite() {
            self.env_rotation_deg = d.env_rotation_deg;
        }
        self.render_size = [self.render_size[0].clamp(16, 16384), self.render_size[1].clamp(16, 16384)];
        self.memory_budget =
            self.memory_budget.clamp(Self::MEMORY_BUDGET_RANGE.0, Self::MEMORY_BUDGET_RANGE.1);
        self.face_size = self.face_size.filter(|s| (1..=16384).contains(s));
        if !(0.25..=1.0).contains(&self.resolution_scale) {
            self.resolution_scale = d.resolution_scale;
        }
        self
    }

    /// The memory budgets the settings accept: 64 MiB to 64 GiB.
    pub const MEMORY_BUDGET_RANGE: (u64, u64) = (64 << 20, 64 << 30);

    /// How loads may use memory.
    pub fn budget(&self) -> crate::loader::Budget {
        crate::loader::Budget { memory: self.memory_budget, face_size: self.face_size }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// eframe's storage, in memory.
    #[derive(Default)]
    struct Memory(HashMap<String, String>);

    impl eframe::Storage for Memory {
        fn get_string(&self, key: &str) -> Option<String> {
            self.0.get(key).cloned()
        }
        fn set_string(&mut self, key: &str, value: String) {
            self.0.insert(key.to_string(), value);
        }
        fn remove_string(&mut self, key: &str) {
            self.0.remove(key);
        }
        fn flush(&mut self) {}
    }

    #[test]
    fn settings_survive_a_restart() {
        let mut s = Settings {
            env: "/some/where/Creek".into(),
            object: ObjectChoice::Cube,
            compare: true,
            ..Settings::default()
        };
        s.material.f0 = envmap_core::F0::METAL;
        s.material.shininess = 12.0;
        s.camera.yaw_deg = 123.0;
        let mut store = Memory::default();
        eframe::set_value(&mut store, eframe::APP_KEY, &s);
        let back: Settings = eframe::get_value(&store, eframe::APP_KEY).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn stored_nonsense_is_repaired_or_ignored() {
        let mut store = Memory::default();
        // An F0 out of range fails to load, so the defaults are used instead.
        let mut s = Settings::default();
        s.material.f0 = envmap_core::F0::METAL;
        eframe::set_value(&mut store, eframe::APP_KEY, &s);
        let text = eframe::Storage::get_string(&store, eframe::APP_KEY).unwrap();
        assert!(text.contains("f0:1.0"), "{text}");
        let text = text.replace("f0:1.0", "f0:7.0");
        eframe::Storage::set_string(&mut store, eframe::APP_KEY, text);
        assert!(eframe::get_value::<Settings>(&store, eframe::APP_KEY).is_none());
        // Other bad values are repaired field by field.
        let mut s = Settings::default();
        s.camera.distance = -1.0;
        s.material.shininess = f32::NAN;
        s.render_size = [0, 100_000];
        let fixed = s.sanitized();
        assert_eq!(fixed.camera, OrbitCamera::default());
        assert_eq!(fixed.material, Material::default());
        assert_eq!(fixed.render_size, [16, 16384]);
    }
}
