//! The scene: a reflective object, the other objects beside it, a light, and what
//! surrounds them.
//!
//! [`Scene::object`] and [`Scene::material`] are the main object: the one that can be a
//! glTF model, that the inspector probes, and that a dynamic cube map
//! ([`DynamicReflections`]) serves. [`Scene::props`] are the others (built-in shapes,
//! each with its own material); every renderer draws and shades them as it does the main
//! object. A scene file ([`crate::scene_file`]) lists them all; their shapes and
//! placement are [`crate::geometry`]'s, and what a user chose of a scene on the command
//! line or in the viewer becomes a scene through [`crate::choices`].

use crate::geometry::{SceneObject, Shape};
use crate::material::{DirectionalLight, F0Preset, Material};
use crate::params::{ParamError, check_range};
use crate::probe::LocalProbe;
use glam::{Mat3, Vec3};
use serde::{Deserialize, Serialize};

/// One of the scene's other objects: a built-in shape with its own material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Prop {
    /// What it is and where (a sphere, a cube or a plane; not the model).
    pub object: SceneObject,
    /// How it looks.
    pub material: Material,
    /// It moves: reflection probes are baked without it (`envmap bake-probes`).
    #[serde(default)]
    pub moves: bool,
}

/// Objects that reflect each other: the main object's reflections from a cube map
/// captured at its centre, of the scene around it (the sky and every other object),
/// instead of the environment; or every object's reflected rays traced among the others
/// exactly ([`DynamicMethod::Exact`], [`crate::interreflect`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DynamicReflections {
    /// Objects reflect each other.
    pub on: bool,
    /// How.
    pub method: DynamicMethod,
    /// Its face size in texels.
    pub size: u32,
    /// Faces captured a frame once the cube is whole (1 to 6; the GPU renderer's budget,
    /// the CPU always captures all six).
    pub faces_per_frame: u32,
}

/// How objects reflect each other.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum DynamicMethod {
    /// The main object reads a cube map captured around it (depth-corrected): what a game
    /// engine does, and what a glTF model needs to be seen.
    #[default]
    Cube,
    /// Every object's reflected rays meet the other built-in shapes exactly, one surface
    /// deeper where they meet a mirror.
    Exact,
}

impl DynamicMethod {
    /// The name in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            DynamicMethod::Cube => "cube",
            DynamicMethod::Exact => "exact",
        }
    }
}

impl DynamicReflections {
    /// The face sizes accepted.
    pub const SIZES: std::ops::RangeInclusive<u32> = 4..=2048;
}

impl Default for DynamicReflections {
    fn default() -> Self {
        DynamicReflections { on: false, method: DynamicMethod::Cube, size: 256, faces_per_frame: 6 }
    }
}

/// At most this many other objects (each is a draw and a uniform block on the GPU).
pub const MAX_PROPS: usize = 64;

/// Everything drawn besides the environment and the camera.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Scene {
    /// The main reflective object, or none for the skybox alone.
    pub object: Option<SceneObject>,
    /// Its material.
    pub material: Material,
    /// The other objects, each with its own material.
    pub props: Vec<Prop>,
    /// The main object reflects a cube map captured around it.
    pub dynamic: DynamicReflections,
    /// The light for the Phong term.
    pub light: DirectionalLight,
    /// Draw the environment behind the object; when off, [`Scene::background`] shows.
    pub skybox: bool,
    /// Linear RGB colour where nothing is drawn and the skybox is off.
    pub background: Vec3,
    /// Exposure in stops (EV): radiance is scaled by `2^exposure` before tone mapping.
    pub exposure: f32,
    /// The tone mapper from linear HDR to [0, 1].
    pub tonemap: crate::tonemap::ToneMapper,
    /// Rotation of the environment about +Y, in degrees (counter-clockwise from above).
    pub env_rotation_deg: f32,
    /// Whose world-to-cube mapping the lookups follow (envmap's, or three.js's).
    pub convention: crate::cube::Convention,
    /// Light the ambient part of `L_d` with the environment's irradiance.
    pub diffuse_ibl: bool,
    /// Where the environment was captured and the box around it: when on, reflections
    /// and the skybox look the cube map up box-projected ([`crate::probe`]).
    pub probe: LocalProbe,
    /// Reflection probes, blended per pixel on top of the environment
    /// ([`crate::probes`]); their cube maps travel beside the scene.
    pub probes: Vec<crate::probes::ReflectionProbe>,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            object: Some(SceneObject::new(Shape::Sphere)),
            material: Material::default(),
            props: Vec::new(),
            dynamic: DynamicReflections::default(),
            light: DirectionalLight::default(),
            skybox: true,
            background: Vec3::splat(0.02),
            exposure: 0.0,
            tonemap: crate::tonemap::ToneMapper::None,
            env_rotation_deg: 0.0,
            convention: crate::cube::Convention::Envmap,
            diffuse_ibl: false,
            probe: LocalProbe::default(),
            probes: Vec::new(),
        }
    }
}

impl Scene {
    /// The exposures accepted, in stops: far beyond any real scene's range, but finite.
    pub const EXPOSURE_RANGE: std::ops::RangeInclusive<f32> = -20.0..=20.0;

    /// Whether the object reads the GGX-prefiltered chain: a rough surface, with
    /// environment mapping on.
    pub fn glossy(&self) -> bool {
        self.object.is_some() && self.material.env_mapping && self.material.roughness > 0.0
    }

    /// Whether some object reads the environment's GGX-prefiltered chain: a rough main
    /// object that does not read a dynamic cube instead, or a rough other object.
    pub fn reads_prefiltered_env(&self) -> bool {
        (self.glossy() && !self.dynamic_on())
            || self.props.iter().any(|p| p.material.env_mapping && p.material.roughness > 0.0)
    }

    /// Whether light passes through the object ([`crate::refract`]): a transmissive
    /// material, with environment mapping on.
    pub fn transmissive(&self) -> bool {
        self.object.is_some() && self.material.env_mapping && self.material.transmission.is_on()
    }

    /// Whether the object's ambient light comes from the environment's spherical
    /// harmonics.
    pub fn diffuse_from_sh(&self) -> bool {
        self.object.is_some() && self.diffuse_ibl
    }

    /// The classic comparison from the method's write-up, as labelled variants of `self`:
    /// the object at each F0 preset with environment mapping on, then with it off.
    pub fn compare_variants(&self) -> Vec<(String, Scene)> {
        let mut v: Vec<(String, Scene)> = F0Preset::ALL
            .iter()
            .map(|p| {
                let mut s = self.clone();
                s.material.f0 = p.f0();
                s.material.env_mapping = true;
                (format!("{} F0 {}", p.name(), p.f0()), s)
            })
            .collect();
        let mut off = self.clone();
        off.material.env_mapping = false;
        v.push(("Environment mapping off".into(), off));
        v
    }

    /// `2^exposure`: the factor radiance is scaled by before tone mapping.
    pub fn exposure_scale(&self) -> f32 {
        self.exposure.exp2()
    }

    /// What a reflection probe's bake sees of this scene: the objects that stay (not those
    /// that move, as engines bake static geometry only), no probes, no dynamic cube. The
    /// tracer's bake and the GPU's take the same scene.
    pub fn still(&self) -> Scene {
        Scene {
            props: self.props.iter().filter(|p| !p.moves).copied().collect(),
            probes: Vec::new(),
            dynamic: DynamicReflections { on: false, ..self.dynamic },
            ..self.clone()
        }
    }

    /// Check the material, the light, the exposure and the rotation.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.material.validate()?;
        DirectionalLight::new(self.light.direction, self.light.color)?;
        check_range(
            "exposure",
            "a number of stops in [-20, 20]",
            self.exposure,
            *Self::EXPOSURE_RANGE.start(),
            *Self::EXPOSURE_RANGE.end(),
        )?;
        check_range(
            "environment rotation",
            "a number of degrees from -1e6 to 1e6",
            self.env_rotation_deg,
            -1e6,
            1e6,
        )?;
        self.probe.validate()?;
        crate::probes::validate_all(&self.probes)?;
        if !self.probes.is_empty() && self.dynamic.on {
            // Each would be a second answer for the same reflections; the twins blend
            // probes over the environment only.
            return Err(ParamError::new(
                "probes",
                "used without dynamic reflections (turn [dynamic] off, or remove the probes)",
                format!("{} probes with dynamic reflections on", self.probes.len()),
            ));
        }
        if self.props.len() > MAX_PROPS {
            return Err(ParamError::new("objects", "at most 64 besides the main one", self.props.len()));
        }
        for (i, p) in self.props.iter().enumerate() {
            let name = |what: &str| format!("object {} {what}", i + 2);
            if p.object.shape == Shape::Model {
                return Err(ParamError::new(
                    name("shape"),
                    "a sphere, a cube or a plane (only the first object can be the glTF model)",
                    "a model",
                ));
            }
            p.material.validate().map_err(|e| e.within(&name("material")))?;
            p.object.transform.validate().map_err(|e| e.within(&name("transform")))?;
            if p.material.transmission.is_on() && !p.object.shape.is_closed() {
                return Err(ParamError::new(name("transmission"), "0 for a plane (it has no inside)", "on"));
            }
        }
        if let Some(o) = &self.object {
            o.transform.validate()?;
            if self.material.transmission.is_on() && self.material.env_mapping && !o.shape.is_closed() {
                return Err(ParamError::new("transmission", "0 for a plane (it has no inside)", "on"));
            }
        }
        if !DynamicReflections::SIZES.contains(&self.dynamic.size) {
            return Err(ParamError::new("dynamic cube size", "4 to 2048 texels", self.dynamic.size));
        }
        if !(1..=6).contains(&self.dynamic.faces_per_frame) {
            return Err(ParamError::new("dynamic faces a frame", "1 to 6", self.dynamic.faces_per_frame));
        }
        Ok(())
    }

    /// Every object with its material: the main one first (index 0), then the props.
    pub fn objects(&self) -> impl Iterator<Item = (SceneObject, &Material)> {
        self.object
            .map(|o| (o, &self.material))
            .into_iter()
            .chain(self.props.iter().map(|p| (p.object, &p.material)))
    }

    /// Bounding spheres of the other objects (centre relative to `from`, radius in w), for
    /// a depth-corrected lookup from a capture at `from`; `None` when there are more than
    /// [`crate::probe::MAX_NEAR_BOUNDS`].
    pub fn near_bounds(&self, from: Vec3) -> Option<Vec<glam::Vec4>> {
        if self.props.len() > crate::probe::MAX_NEAR_BOUNDS {
            return None;
        }
        let bound = |p: &Prop| {
            let t = &p.object.transform;
            // The unit shape's own bounding radius, scaled by its largest axis.
            let unit = match p.object.shape {
                Shape::Sphere | Shape::Model => 1.0,
                Shape::Cube => 3f32.sqrt(),
                Shape::Plane => 2f32.sqrt(),
            };
            (t.translation - from).extend(unit * t.scale.max_element() * 1.001)
        };
        Some(self.props.iter().map(bound).collect())
    }

    /// Whether the main object reads a dynamic cube map (on, by a cube, and there is a
    /// main object).
    pub fn dynamic_on(&self) -> bool {
        self.dynamic.on
            && self.dynamic.method == DynamicMethod::Cube
            && self.object.is_some()
            && self.material.env_mapping
    }

    /// Memory the dynamic cube map takes where it is on ([`Scene::dynamic_on`]), so that a
    /// command can check it against its budget before the capture allocates it: on the
    /// CPU, the linear RGBA cube, its distances and its mip chain (and a prefiltered chain
    /// for a rough object); on the GPU, the half-float cube and its chain, a depth face
    /// and the prefiltered chain, upper bounds of what the driver takes (measured: 941 MB
    /// on the CPU, 442 MB on lavapipe for faces of 2048; these give 939 MB and 269 MB of
    /// texels, the rest of lavapipe's being its own).
    pub fn dynamic_bytes(&self, gpu: bool) -> u64 {
        if !self.dynamic_on() {
            return 0;
        }
        let texels = 6 * (self.dynamic.size as u64).pow(2);
        let chain = |bytes: u64| texels * bytes * 4 / 3;
        let rough = self.material.roughness > 0.0;
        if gpu {
            chain(8) + texels / 6 * 4 + if rough { chain(8) } else { 0 }
        } else {
            texels * 16 * 2 + texels * 16 / 3 + if rough { chain(16) } else { 0 }
        }
    }

    /// Whether objects' reflections meet the others exactly ([`crate::interreflect`]).
    pub fn exact_reflections(&self) -> bool {
        self.dynamic.on && self.dynamic.method == DynamicMethod::Exact
    }

    /// `(cos φ, sin φ)` of the environment's rotation φ, the convention's turn included
    /// (so both renderers follow the convention through this one angle).
    pub fn env_rotation(&self) -> (f32, f32) {
        let a = (self.env_rotation_deg + self.convention.turn_deg()).to_radians();
        (a.cos(), a.sin())
    }

    /// [`Scene::env_dir`] as a matrix.
    pub fn env_matrix(&self) -> Mat3 {
        Mat3::from_cols(self.env_dir(Vec3::X), self.env_dir(Vec3::Y), self.env_dir(Vec3::Z))
    }

    /// The direction in the environment's own frame that world direction `d` looks
    /// along: `d` turned by −φ about +Y.
    pub fn env_dir(&self, d: Vec3) -> Vec3 {
        let (c, s) = self.env_rotation();
        Vec3::new(c * d.x - s * d.z, d.y, s * d.x + c * d.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_threejs_convention_is_a_half_turn_of_the_lookup() {
        use crate::cube::{Convention, world_to_cube};
        let scene = Scene { convention: Convention::ThreeJs, ..Scene::default() };
        for d in [
            Vec3::X,
            Vec3::NEG_Z,
            Vec3::new(0.3, -0.5, 0.8).normalize(),
            Vec3::new(-0.7, 0.1, -0.2).normalize(),
        ] {
            let got = world_to_cube(scene.env_dir(d));
            let want = Convention::ThreeJs.world_to_cube(d);
            assert!((got - want).length() < 1e-6, "{d}: {got} vs {want}");
            assert!((Convention::Envmap.world_to_cube(d) - world_to_cube(d)).length() == 0.0);
        }
        // The default camera looks down −Z: envmap sees +Z, three.js −Z.
        assert_eq!(
            crate::cube::dir_to_face_uv(Convention::ThreeJs.world_to_cube(Vec3::NEG_Z)).0,
            crate::Face::NegZ
        );
        assert_eq!(
            crate::cube::dir_to_face_uv(Convention::Envmap.world_to_cube(Vec3::NEG_Z)).0,
            crate::Face::PosZ
        );
    }
}
