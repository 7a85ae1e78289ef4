//! The scene: a reflective object, the other objects beside it, a light, and what
//! surrounds them.
//!
//! [`Scene::object`] and [`Scene::material`] are the main object: the one that can be a
//! glTF model, that the inspector probes, and that a dynamic cube map
//! ([`DynamicReflections`]) serves. [`Scene::props`] are the others (built-in shapes,
//! each with its own material); every renderer draws and shades them as it does the main
//! object. A scene file ([`crate::scene_file`]) lists them all.
//!
//! Each built-in object is defined once, as a [`Builtin`] shape in its own unit space plus
//! a [`Transform`]. The CPU reference renderer intersects the exact analytic shape
//! ([`Builtin::intersect`]); the GPU renderer draws [`Builtin::mesh`], a triangle mesh of
//! the same surface with its exact normals, under the same transform. [`Shape`] names
//! what the scene shows: a built-in, or [`Shape::Model`], the loaded glTF model
//! ([`crate::model`]), whose triangles only the GPU renderer draws.

use crate::material::{DirectionalLight, Material, ParamError};
use glam::{Mat3, Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};

/// A primitive in its own unit space.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Shape {
    /// The unit sphere, radius 1 about the origin.
    Sphere,
    /// The cube `[-1, 1]³`.
    Cube,
    /// The square `[-1, 1]` in x and z at y = 0, facing +Y (a ground plane, scaled).
    Plane,
    /// The glTF model loaded alongside the scene (its geometry lives outside the scene).
    Model,
}

impl Shape {
    /// Parse `sphere`, `cube` or `plane`.
    pub fn parse(text: &str) -> Option<Shape> {
        match text.trim().to_ascii_lowercase().as_str() {
            "sphere" => Some(Shape::Sphere),
            "cube" => Some(Shape::Cube),
            "plane" => Some(Shape::Plane),
            _ => None,
        }
    }

    /// A lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Sphere => "sphere",
            Shape::Cube => "cube",
            Shape::Plane => "plane",
            Shape::Model => "model",
        }
    }

    /// The analytic shape this is, or `None` for the model (whose triangles live outside
    /// the scene).
    pub fn builtin(self) -> Option<Builtin> {
        match self {
            Shape::Sphere => Some(Builtin::Sphere),
            Shape::Cube => Some(Builtin::Cube),
            Shape::Plane => Some(Builtin::Plane),
            Shape::Model => None,
        }
    }

    /// Whether the shape encloses a volume (light can pass through it and out again).
    pub fn is_closed(self) -> bool {
        !matches!(self, Shape::Plane)
    }
}

/// The shapes envmap defines itself: exact for rays (the CPU reference), and a mesh for
/// the GPU, from one definition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Builtin {
    /// The unit sphere.
    Sphere,
    /// The cube `[-1, 1]³`.
    Cube,
    /// The square `[-1, 1]²` in the plane y = 0.
    Plane,
}

impl Builtin {
    /// The shape it is.
    pub fn shape(self) -> Shape {
        match self {
            Builtin::Sphere => Shape::Sphere,
            Builtin::Cube => Shape::Cube,
            Builtin::Plane => Shape::Plane,
        }
    }

    /// Where the line `o + t·d` enters and leaves this shape (unit space): `(t_near,
    /// t_far)`, or `None` where it misses.
    fn span(self, o: Vec3, d: Vec3) -> Option<(f32, f32)> {
        match self {
            Builtin::Sphere => {
                // |o + t d|² = 1, solved with the numerically stable half-b form.
                let a = d.dot(d);
                let hb = o.dot(d);
                let c = o.dot(o) - 1.0;
                let disc = hb * hb - a * c;
                if disc < 0.0 || a == 0.0 {
                    return None;
                }
                let sq = disc.sqrt();
                Some(((-hb - sq) / a, (-hb + sq) / a))
            }
            Builtin::Cube => {
                let (t_near, t_far) = slabs(o, d, Vec3::NEG_ONE, Vec3::ONE);
                // NaN (a ray along a slab's plane) counts as a miss too.
                if t_near.is_nan() || t_far.is_nan() || t_near > t_far {
                    return None;
                }
                Some((t_near, t_far))
            }
            Builtin::Plane => {
                // One crossing of y = 0, inside the square (a flat surface enters and
                // leaves at the same point).
                if d.y == 0.0 {
                    return None;
                }
                let t = -o.y / d.y;
                let p = o + t * d;
                (p.x.abs() <= 1.0 && p.z.abs() <= 1.0).then_some((t, t))
            }
        }
    }

    /// The outward normal at `p` on the surface (not normalised for the sphere's scale).
    fn normal_at(self, p: Vec3) -> Vec3 {
        match self {
            Builtin::Sphere => p,
            Builtin::Cube => cube_normal(p),
            Builtin::Plane => Vec3::Y,
        }
    }

    /// The nearest hit `t > t_min` of the ray `o + t·d` with this shape (unit space), and
    /// the outward unit-space normal there (not normalised for the sphere's scale).
    pub fn intersect(self, o: Vec3, d: Vec3, t_min: f32) -> Option<(f32, Vec3)> {
        let (t0, t1) = self.span(o, d)?;
        let t = if t0 > t_min {
            t0
        } else if t1 > t_min {
            t1
        } else {
            return None;
        };
        Some((t, self.normal_at(o + t * d)))
    }

    /// Where the ray `o + t·d` leaves this shape (unit space): the far hit, if `t > t_min`,
    /// and the outward normal there. For rays inside, such as light refracted in: the far
    /// root always, so that a start on the surface rounded to a hair outside cannot hit
    /// the surface it starts on.
    pub fn exit(self, o: Vec3, d: Vec3, t_min: f32) -> Option<(f32, Vec3)> {
        let (_, t) = self.span(o, d)?;
        (t > t_min).then(|| (t, self.normal_at(o + t * d)))
    }

    /// A triangle mesh of this shape in unit space, counter-clockwise seen from outside.
    pub fn mesh(self) -> Mesh {
        match self {
            Builtin::Sphere => Mesh::uv_sphere(64, 32),
            Builtin::Cube => Mesh::cube(),
            Builtin::Plane => Mesh::plane(),
        }
    }
}

/// The slab test of the line `o + t·d` against the axis-aligned box `lo..hi`: where it
/// enters and leaves the three slabs, `(t_near, t_far)` (a miss when `t_near > t_far`; NaN
/// where the line runs along a slab's plane).
pub(crate) fn slabs(o: Vec3, d: Vec3, lo: Vec3, hi: Vec3) -> (f32, f32) {
    let inv = d.recip();
    let (ta, tb) = ((lo - o) * inv, (hi - o) * inv);
    (ta.min(tb).max_element(), ta.max(tb).min_element())
}

/// The outward normal of the face of `[-1, 1]³` that `p` lies on (its dominant axis).
fn cube_normal(p: Vec3) -> Vec3 {
    let a = p.abs();
    if a.x >= a.y && a.x >= a.z {
        Vec3::new(p.x.signum(), 0.0, 0.0)
    } else if a.y >= a.z {
        Vec3::new(0.0, p.y.signum(), 0.0)
    } else {
        Vec3::new(0.0, 0.0, p.z.signum())
    }
}

/// Translation, rotation and per-axis scale.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Transform {
    /// Where the unit shape's origin goes.
    pub translation: Vec3,
    /// Orientation.
    pub rotation: Quat,
    /// Per-axis scale, each > 0.
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform { translation: Vec3::ZERO, rotation: Quat::IDENTITY, scale: Vec3::ONE }
    }
}

impl Transform {
    /// Check that the translation is finite, the rotation a finite non-zero quaternion and
    /// each scale finite and positive.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !self.translation.is_finite() {
            return Err(ParamError::new("position", "finite", self.translation));
        }
        let q = self.rotation;
        if !q.is_finite() || q.length() < 1e-6 {
            return Err(ParamError::new("rotation", "a finite rotation", q));
        }
        if !self.scale.is_finite() || self.scale.min_element() <= 0.0 {
            return Err(ParamError::new("scale", "finite and above 0 on each axis", self.scale));
        }
        Ok(())
    }

    /// Object-to-world.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }

    /// The matrix that takes object-space normals to world space: the inverse transpose
    /// of the upper 3×3.
    pub fn normal_matrix(&self) -> Mat3 {
        Mat3::from_mat4(self.matrix()).inverse().transpose()
    }
}

/// A shape placed in the world.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneObject {
    /// What it is.
    pub shape: Shape,
    /// Where it is.
    pub transform: Transform,
}

impl SceneObject {
    /// The default placement of `shape`: a unit sphere, or a cube of half-size 0.75
    /// turned so that three faces show.
    pub fn new(shape: Shape) -> Self {
        let transform = match shape {
            Shape::Sphere | Shape::Model => Transform::default(),
            // A floor under the default unit sphere.
            Shape::Plane => Transform {
                translation: Vec3::new(0.0, -1.0, 0.0),
                scale: Vec3::splat(4.0),
                ..Transform::default()
            },
            Shape::Cube => Transform {
                scale: Vec3::splat(0.75),
                rotation: Quat::from_rotation_y(-0.35),
                ..Transform::default()
            },
        };
        SceneObject { shape, transform }
    }

    /// The nearest world-space hit of the ray `o + t·d` (`d` unit): the distance and the
    /// unit world normal. For many rays, [`SceneObject::prepare`] once instead. A model
    /// has no analytic surface: no hit.
    pub fn intersect(&self, o: Vec3, d: Vec3) -> Option<(f32, Vec3)> {
        self.prepare()?.intersect(o, d)
    }

    /// Precompute the matrices that intersection needs (`None` for the model).
    pub fn prepare(&self) -> Option<PreparedObject> {
        Some(PreparedObject {
            shape: self.shape.builtin()?,
            world_to_local: self.transform.matrix().inverse(),
            normal_matrix: self.transform.normal_matrix(),
        })
    }
}

/// A [`SceneObject`] with its inverse transform computed, ready for many rays.
#[derive(Clone, Copy, Debug)]
pub struct PreparedObject {
    shape: Builtin,
    world_to_local: Mat4,
    normal_matrix: Mat3,
}

impl PreparedObject {
    /// Where a ray inside leaves the object ([`Builtin::exit`]), in world space: the
    /// distance and the outward unit normal.
    #[inline]
    pub fn exit(&self, o: Vec3, d: Vec3) -> Option<(f32, Vec3)> {
        let lo = self.world_to_local.transform_point3(o);
        let ld = self.world_to_local.transform_vector3(d);
        let (t, n_local) = self.shape.exit(lo, ld, 1e-4)?;
        Some((t, (self.normal_matrix * n_local).normalize()))
    }

    /// See [`SceneObject::intersect`].
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3) -> Option<(f32, Vec3)> {
        self.intersect_within(o, d, 1e-4, f32::INFINITY)
    }

    /// The nearest hit with `t_min < t <= t_max`, as [`PreparedObject::intersect`]: for a
    /// primary ray, the clip range (where the near plane cuts the surface off, the
    /// surface behind it shows, as on a GPU).
    #[inline]
    pub fn intersect_within(&self, o: Vec3, d: Vec3, t_min: f32, t_max: f32) -> Option<(f32, Vec3)> {
        // The parameter t is the same in both spaces, since d is transformed linearly.
        let lo = self.world_to_local.transform_point3(o);
        let ld = self.world_to_local.transform_vector3(d);
        let (t, n_local) = self.shape.intersect(lo, ld, t_min.max(1e-4))?;
        (t <= t_max).then(|| (t, (self.normal_matrix * n_local).normalize()))
    }
}

/// An indexed triangle mesh with per-vertex normals.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates, one per position.
    pub uvs: Vec<[f32; 2]>,
    /// Triangle list, counter-clockwise from outside.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// A latitude-longitude sphere of radius 1 with `segments` around and `rings` from
    /// pole to pole. Normals are the exact sphere normals.
    pub fn uv_sphere(segments: u32, rings: u32) -> Mesh {
        let (segments, rings) = (segments.max(3), rings.max(2));
        let mut m = Mesh::default();
        for r in 0..=rings {
            let theta = std::f32::consts::PI * r as f32 / rings as f32;
            for s in 0..=segments {
                let phi = std::f32::consts::TAU * s as f32 / segments as f32;
                let p = [theta.sin() * phi.sin(), theta.cos(), theta.sin() * phi.cos()];
                m.positions.push(p);
                m.normals.push(p);
                m.uvs.push([s as f32 / segments as f32, r as f32 / rings as f32]);
            }
        }
        let row = segments + 1;
        for r in 0..rings {
            for s in 0..segments {
                let (a, b) = (r * row + s, (r + 1) * row + s);
                // Ring r is above ring r + 1; phi grows counter-clockwise seen from +Y.
                if r != 0 {
                    m.indices.extend([a, b, a + 1]);
                }
                if r != rings - 1 {
                    m.indices.extend([a + 1, b, b + 1]);
                }
            }
        }
        m
    }

    /// The cube `[-1, 1]³`, four vertices a face so that each face has its flat normal.
    pub fn cube() -> Mesh {
        let mut m = Mesh::default();
        for axis in 0..3 {
            for sign in [1.0f32, -1.0] {
                let mut n = [0.0f32; 3];
                n[axis] = sign;
                let n = Vec3::from_array(n);
                // Two tangents with t1 × t2 = n, so the corners run counter-clockwise.
                let t1 =
                    Vec3::from_array(std::array::from_fn(|k| if k == (axis + 1) % 3 { 1.0 } else { 0.0 }));
                let t2 = n.cross(t1);
                let base = m.positions.len() as u32;
                for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    m.positions.push((n + a * t1 + b * t2).to_array());
                    m.normals.push(n.to_array());
                    m.uvs.push([(a + 1.0) * 0.5, (1.0 - b) * 0.5]);
                }
                m.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
        m
    }

    /// The square `[-1, 1]²` at y = 0 facing +Y, two triangles (texture coordinates
    /// across it once).
    pub fn plane() -> Mesh {
        Mesh {
            positions: vec![[-1.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [-1.0, 0.0, -1.0]],
            normals: vec![[0.0, 1.0, 0.0]; 4],
            uvs: vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]],
            indices: vec![0, 1, 2, 0, 2, 3],
        }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// One of the scene's other objects: a built-in shape with its own material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Prop {
    /// What it is and where (a sphere, a cube or a plane; not the model).
    pub object: SceneObject,
    /// How it looks.
    pub material: Material,
}

/// The main object's reflections from a cube map captured at its centre, of the scene
/// around it (the sky and every other object), instead of the environment: objects then
/// reflect each other.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DynamicReflections {
    /// Capture and use the dynamic cube map.
    pub on: bool,
    /// Its face size in texels.
    pub size: u32,
    /// Faces captured a frame once the cube is whole (1 to 6; the GPU renderer's budget,
    /// the CPU always captures all six).
    pub faces_per_frame: u32,
}

impl DynamicReflections {
    /// The face sizes accepted.
    pub const SIZES: std::ops::RangeInclusive<u32> = 4..=2048;
}

impl Default for DynamicReflections {
    fn default() -> Self {
        DynamicReflections { on: false, size: 256, faces_per_frame: 6 }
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
    pub probe: crate::probe::LocalProbe,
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
            probe: crate::probe::LocalProbe::default(),
        }
    }
}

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
    pub fn apply(&self, p: &mut crate::probe::LocalProbe) {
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
    pub preset: Option<crate::refract::MaterialPreset>,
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
        let mut v: Vec<(String, Scene)> = crate::material::F0Preset::ALL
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

    /// Check the material, the light, the exposure and the rotation.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.material.validate()?;
        DirectionalLight::new(self.light.direction, self.light.color)?;
        crate::material::check_range(
            "exposure",
            "a number of stops in [-20, 20]",
            self.exposure,
            *Self::EXPOSURE_RANGE.start(),
            *Self::EXPOSURE_RANGE.end(),
        )?;
        crate::material::check_range(
            "environment rotation",
            "a finite number of degrees",
            self.env_rotation_deg,
            -1e6,
            1e6,
        )?;
        self.probe.validate()?;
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

    /// Whether the main object reads a dynamic cube map (on, and there is a main object).
    pub fn dynamic_on(&self) -> bool {
        self.dynamic.on && self.object.is_some() && self.material.env_mapping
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

    fn check_mesh_matches_shape(shape: Builtin) {
        let mesh = shape.mesh();
        assert_eq!(mesh.positions.len(), mesh.normals.len());
        assert_eq!(mesh.positions.len(), mesh.uvs.len());
        assert!(mesh.uvs.iter().flatten().all(|t| (0.0..=1.0).contains(t)));
        assert!(mesh.indices.iter().all(|&i| (i as usize) < mesh.positions.len()));
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            let (p, n) = (Vec3::from_array(*p), Vec3::from_array(*n));
            assert!((n.length() - 1.0).abs() < 1e-5);
            // Cube vertices sit on edges, where a ray along the face plane is ambiguous:
            // nudge them into their face (keeping p·n = 1).
            let p = if shape == Builtin::Cube { p * 0.999 + n * 0.001 } else { p };
            // A ray from just outside the vertex, straight in, hits the analytic surface
            // at the vertex with the same normal.
            let (t, na) = shape.intersect(p + n * 0.5, -n, 0.0).expect("hit");
            assert!((t - 0.5).abs() < 1e-4, "{shape:?} {p} t={t}");
            if shape == Builtin::Sphere {
                assert!((na - n).length() < 1e-5);
            } else {
                // At the cube's edges the dominant-axis rule may pick the other face.
                assert!(na.dot(n) >= 0.0);
            }
        }
        // Every triangle winds counter-clockwise seen from outside.
        for tri in mesh.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| Vec3::from_array(mesh.positions[tri[k] as usize]));
            let area = (b - a).cross(c - a);
            let centroid = (a + b + c) / 3.0;
            assert!(area.dot(centroid) > 0.0, "{shape:?} triangle {tri:?} winds clockwise");
        }
    }

    #[test]
    fn meshes_match_analytic_shapes() {
        check_mesh_matches_shape(Builtin::Sphere);
        check_mesh_matches_shape(Builtin::Cube);
        assert_eq!(Builtin::Cube.mesh().triangle_count(), 12);
        assert_eq!(Mesh::uv_sphere(8, 4).triangle_count(), 8 * 4 * 2 - 2 * 8);
    }

    #[test]
    fn transformed_intersection() {
        let obj = SceneObject {
            shape: Shape::Sphere,
            transform: Transform {
                translation: Vec3::new(0.0, 0.0, -5.0),
                scale: Vec3::splat(2.0),
                ..Transform::default()
            },
        };
        let (t, n) = obj.intersect(Vec3::ZERO, Vec3::NEG_Z).unwrap();
        assert!((t - 3.0).abs() < 1e-5);
        assert!((n - Vec3::Z).length() < 1e-5);
        assert!(obj.intersect(Vec3::ZERO, Vec3::Z).is_none());
        assert!(obj.intersect(Vec3::new(0.0, 2.5, 0.0), Vec3::NEG_Z).is_none());

        // A rotated, non-uniformly scaled cube: the normal stays perpendicular to the face.
        let cube = SceneObject {
            shape: Shape::Cube,
            transform: Transform {
                rotation: Quat::from_rotation_y(0.5),
                scale: Vec3::new(1.0, 2.0, 0.5),
                ..Transform::default()
            },
        };
        let (_, n) = cube.intersect(Vec3::new(0.0, 5.0, 0.0), Vec3::NEG_Y).unwrap();
        assert!((n - Vec3::Y).length() < 1e-5);
        let (t, n) = cube.intersect(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z).unwrap();
        let expect = Quat::from_rotation_y(0.5) * Vec3::Z;
        assert!((n - expect).length() < 1e-4, "{n}");
        assert!(t > 4.0 && t < 5.0);
    }

    #[test]
    fn rays_from_inside_hit_the_far_side() {
        let (t, _) = Builtin::Sphere.intersect(Vec3::ZERO, Vec3::X, 1e-4).unwrap();
        assert!((t - 1.0).abs() < 1e-6);
        let (t, n) = Builtin::Cube.intersect(Vec3::ZERO, Vec3::NEG_Y, 1e-4).unwrap();
        assert!((t - 1.0).abs() < 1e-6 && n == Vec3::NEG_Y);
    }
}
