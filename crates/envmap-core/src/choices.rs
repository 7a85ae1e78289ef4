//! What a user chose of a scene, each choice optional: command-line flags, or the
//! viewer's start-up options. [`SceneChoices::apply`] lays them over a scene (the
//! defaults, or what the viewer remembered): the one place where choices become a
//! [`Scene`], for `envmap render`, `envmap bench` and the viewer alike.

use crate::geometry::{SceneObject, Shape};
use crate::material::{Material, MaterialPreset};
use crate::probe::LocalProbe;
use crate::scene::Scene;
use glam::Vec3;

/// What a user chose of a scene, each choice optional: command-line flags, or the
/// viewer's start-up options. [`SceneChoices::apply`] lays them over a scene (the
/// defaults, or what the viewer remembered): the one place where choices become a
/// [`Scene`], for `envmap render`, `envmap bench` and the viewer alike.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SceneChoices {
    /// The object (`Some(None)`: none, the skybox alone).
    pub object: Option<Option<Shape>>,
    /// F0. Unset for a model, its metallic factor suggests one.
    pub f0: Option<crate::material::F0>,
    /// Base colour of the Phong term, linear.
    pub base_color: Option<Vec3>,
    /// Phong exponent.
    pub shininess: Option<f32>,
    /// GGX roughness.
    pub roughness: Option<f32>,
    /// Environment mapping on or off.
    pub env_mapping: Option<bool>,
    /// Direction towards the light, any length but zero.
    pub light_dir: Option<Vec3>,
    /// The skybox on or off.
    pub skybox: Option<bool>,
    /// Exposure in stops.
    pub exposure: Option<f32>,
    /// The tone mapper.
    pub tonemap: Option<crate::tonemap::ToneMapper>,
    /// Rotation of the environment about +Y, in degrees.
    pub env_rotation_deg: Option<f32>,
    /// The cube-map convention.
    pub convention: Option<crate::cube::Convention>,
    /// Diffuse light from the environment's irradiance.
    pub diffuse_ibl: Option<bool>,
    /// Light through the object.
    pub refraction: RefractionChoices,
    /// The local probe.
    pub probe: ProbeChoices,
    /// Where the object stands.
    pub position: Option<Vec3>,
    /// Dynamic reflections on or off.
    pub dynamic: Option<bool>,
    /// How objects reflect each other.
    pub dynamic_method: Option<crate::DynamicMethod>,
    /// The dynamic cube map's face size.
    pub dynamic_size: Option<u32>,
    /// Its faces captured a frame.
    pub dynamic_faces: Option<u32>,
}

/// What a user chose of the local probe, each optional.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProbeChoices {
    /// Box-projected (true) or distant (false) lookups.
    pub local: Option<bool>,
    /// The capture point.
    pub position: Option<Vec3>,
    /// The proxy box: lower and upper corners.
    pub bounds: Option<(Vec3, Vec3)>,
}

impl ProbeChoices {
    /// Lay the choices over `p`.
    pub fn apply(&self, p: &mut LocalProbe) {
        p.local = self.local.unwrap_or(p.local);
        p.position = self.position.unwrap_or(p.position);
        if let Some((min, max)) = self.bounds {
            (p.min, p.max) = (min, max);
        }
    }
}

/// What a user chose of a material's preset and its refraction, each optional.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RefractionChoices {
    /// A material preset (plastic, metal, glass, water, diamond), laid down first.
    pub preset: Option<MaterialPreset>,
    /// Index of refraction; F0 follows from it, and unless a transmission weight is
    /// chosen too, the object becomes fully transmissive.
    pub ior: Option<f32>,
    /// Transmission weight.
    pub transmission: Option<f32>,
    /// A thin shell instead of a solid.
    pub thin_walled: Option<bool>,
    /// Wall thickness, or the path length through a mesh.
    pub thickness: Option<f32>,
    /// Beer–Lambert absorption: the colour light turns after the distance.
    pub attenuation: Option<(Vec3, f32)>,
    /// 20 / the Abbe number.
    pub dispersion: Option<f32>,
    /// The exact Fresnel equations instead of Schlick's approximation.
    pub exact_fresnel: Option<bool>,
}

impl RefractionChoices {
    /// Lay the choices over `m`.
    pub fn apply(&self, m: &mut Material) {
        if let Some(p) = self.preset {
            p.apply(m);
        }
        if let Some(n) = self.ior {
            m.set_ior(n);
            if self.transmission.is_none() {
                m.transmission.weight = 1.0;
            }
        }
        let t = &mut m.transmission;
        t.weight = self.transmission.unwrap_or(t.weight);
        t.thin_walled = self.thin_walled.unwrap_or(t.thin_walled);
        t.thickness = self.thickness.unwrap_or(t.thickness);
        if let Some((c, d)) = self.attenuation {
            t.attenuation_color = c;
            t.attenuation_distance = Some(d);
        }
        t.dispersion = self.dispersion.unwrap_or(t.dispersion);
        t.exact_fresnel = self.exact_fresnel.unwrap_or(t.exact_fresnel);
    }
}

impl SceneChoices {
    /// Lay the choices that were made over `scene`.
    pub fn apply(&self, scene: &mut Scene) {
        if let Some(object) = self.object {
            // Another shape stands where the old one stood (relative to each one's own
            // default placement: a plane lies under the origin).
            let offset = scene.object.map_or(Vec3::ZERO, |o| {
                o.transform.translation - SceneObject::new(o.shape).transform.translation
            });
            scene.object = object.map(|s| {
                let mut o = SceneObject::new(s);
                o.transform.translation += offset;
                o
            });
        }
        if let (Some(p), Some(o)) = (self.position, scene.object.as_mut()) {
            o.transform.translation = p;
        }
        let m = &mut scene.material;
        self.refraction.apply(m);
        if let Some(f0) = self.f0 {
            m.f0 = f0;
        }
        // A model suggests its own F0 unless one is chosen; a chosen F0 always wins.
        if self.object == Some(Some(Shape::Model)) || self.f0.is_some() {
            m.f0_from_model = self.f0.is_none();
        }
        m.base_color = self.base_color.unwrap_or(m.base_color);
        m.shininess = self.shininess.unwrap_or(m.shininess);
        m.roughness = self.roughness.unwrap_or(m.roughness);
        m.env_mapping = self.env_mapping.unwrap_or(m.env_mapping);
        if let Some(d) = self.light_dir {
            scene.light.direction = d.normalize();
        }
        scene.skybox = self.skybox.unwrap_or(scene.skybox);
        scene.exposure = self.exposure.unwrap_or(scene.exposure);
        scene.tonemap = self.tonemap.unwrap_or(scene.tonemap);
        scene.env_rotation_deg = self.env_rotation_deg.unwrap_or(scene.env_rotation_deg);
        scene.convention = self.convention.unwrap_or(scene.convention);
        scene.diffuse_ibl = self.diffuse_ibl.unwrap_or(scene.diffuse_ibl);
        self.probe.apply(&mut scene.probe);
        scene.dynamic.on = self.dynamic.unwrap_or(scene.dynamic.on);
        scene.dynamic.method = self.dynamic_method.unwrap_or(scene.dynamic.method);
        scene.dynamic.size = self.dynamic_size.unwrap_or(scene.dynamic.size);
        scene.dynamic.faces_per_frame = self.dynamic_faces.unwrap_or(scene.dynamic.faces_per_frame);
    }

    /// The default scene with these choices.
    pub fn scene(&self) -> Scene {
        let mut s = Scene::default();
        self.apply(&mut s);
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn choices_lay_over_a_scene_and_leave_the_rest() {
        let mut remembered = Scene { exposure: 1.5, diffuse_ibl: true, ..Scene::default() };
        remembered.material.shininess = 12.0;
        let choices = SceneChoices {
            object: Some(Some(Shape::Cube)),
            roughness: Some(0.25),
            light_dir: Some(Vec3::new(0.0, 2.0, 0.0)),
            ..SceneChoices::default()
        };
        let mut s = remembered;
        choices.apply(&mut s);
        assert_eq!(s.object.map(|o| o.shape), Some(Shape::Cube));
        assert_eq!((s.material.roughness, s.material.shininess), (0.25, 12.0), "unchosen stays");
        assert_eq!((s.exposure, s.diffuse_ibl), (1.5, true));
        assert_eq!(s.light.direction, Vec3::Y, "normalised");
        // A model suggests its F0 unless one is chosen, and a chosen one always wins.
        let model = SceneChoices { object: Some(Some(Shape::Model)), ..SceneChoices::default() }.scene();
        assert!(model.material.f0_from_model);
        let chosen = SceneChoices {
            object: Some(Some(Shape::Model)),
            f0: Some(crate::material::F0::METAL),
            ..SceneChoices::default()
        };
        assert!(!chosen.scene().material.f0_from_model);
        assert_eq!(SceneChoices::default().scene(), Scene::default());
        assert_eq!(SceneChoices { object: Some(None), ..SceneChoices::default() }.scene().object, None);
    }
}
