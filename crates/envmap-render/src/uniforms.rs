//! Uniform blocks shared with the WGSL, as `#[repr(C)]` bytemuck structs.
//!
//! Each struct mirrors one WGSL struct field for field; a test lays out the WGSL with
//! naga and checks every size and offset against these, and the sizes are also asserted
//! at compile time.

use bytemuck::{Pod, Zeroable};
use envmap_core::{Material, OrbitCamera, Scene, SceneObject, Shape};
use glam::{Mat4, Vec3};

/// `SkyUniforms` in `shaders/skybox.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct SkyUniforms {
    /// Inverse of the view-projection matrix.
    pub inv_view_proj: [[f32; 4]; 4],
    /// Eye position (w unused).
    pub eye: [f32; 4],
    /// `(cos, sin)` of the environment's rotation (zw unused).
    pub env_rot: [f32; 4],
    /// 2^exposure (the exposure in stops), the factor radiance is scaled by.
    pub exposure_scale: f32,
    /// Padding to 16 bytes.
    pub _pad: [u32; 3],
    /// The local probe.
    pub probe: ProbeUniforms,
}

/// `Probe` in `shaders/cube.wgsl`: where the cube map was captured and its proxy box.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct ProbeUniforms {
    /// Capture point (w unused: the pipeline constant `LOCAL_PROBE` says whether lookups
    /// are box-projected).
    pub position: [f32; 4],
    /// The box's lower corner (w unused).
    pub box_min: [f32; 4],
    /// The box's upper corner (w unused).
    pub box_max: [f32; 4],
}

impl ProbeUniforms {
    /// The uniforms of `probe`.
    pub fn new(probe: &envmap_core::LocalProbe) -> Self {
        ProbeUniforms { position: vec4(probe.position), box_min: vec4(probe.min), box_max: vec4(probe.max) }
    }
}

/// `ObjectUniforms` in `shaders/reflect.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct ObjectUniforms {
    /// World to clip.
    pub view_proj: [[f32; 4]; 4],
    /// Object to world.
    pub model: [[f32; 4]; 4],
    /// Inverse transpose of the model matrix, in the upper 3×3.
    pub normal_matrix: [[f32; 4]; 4],
    /// Eye position (w unused).
    pub eye: [f32; 4],
    /// Unit direction towards the light (w unused).
    pub light_dir: [f32; 4],
    /// Light colour (w unused).
    pub light_color: [f32; 4],
    /// Linear base colour (w unused).
    pub base_color: [f32; 4],
    /// `(cos, sin)` of the environment's rotation (zw unused).
    pub env_rot: [f32; 4],
    /// Irradiance / π as nine SH coefficients (w unused).
    pub sh: [[f32; 4]; 9],
    /// Phong exponent.
    pub shininess: f32,
    /// Phong highlight weight.
    pub specular: f32,
    /// Ambient weight.
    pub ambient: f32,
    /// Reflectance at normal incidence.
    pub f0: f32,
    /// 1: environment mapping on.
    pub env_mapping: u32,
    /// Padding (the sRGB encoding is a pipeline constant, `ENCODE_SRGB`).
    pub _pad2: u32,
    /// 1: F0 from the model's material.
    pub f0_from_model: u32,
    /// 1: base colour from the model's material.
    pub material_from_model: u32,
    /// GGX roughness.
    pub roughness: f32,
    /// 2^exposure.
    pub exposure_scale: f32,
    /// The roughness's level in the prefiltered chain (`envmap_core::ibl::roughness_lod`).
    pub glossy_lod: f32,
    /// Padding to 16 bytes.
    pub _pad: u32,
    /// World to the built-in shape's unit space.
    pub world_to_local: [[f32; 4]; 4],
    /// The scene's transmission.
    pub clear: ClearUniforms,
    /// 0: a mesh, 1: the unit sphere, 2: the cube.
    pub shape: u32,
    /// 1: the exact Fresnel equations.
    pub exact_fresnel: u32,
    /// How many of `near` hold bounds; more than 8: none known, always search.
    pub near_count: u32,
    /// With exact reflections, this object's index in the scene's list ([`ExactObjects`]).
    pub exact_self: u32,
    /// The local probe.
    pub probe: ProbeUniforms,
    /// With a dynamic cube, the other objects' bounding spheres about the capture point
    /// (xyz centre, w radius; `envmap_core::probe::depth_corrected`).
    pub near: [[f32; 4]; 8],
    /// With a dynamic cube, its capture point (w unused).
    pub capture: [f32; 4],
}

/// `ClearUniforms` in `shaders/reflect.wgsl`: one transmissive material, the scene's (in
/// [`ObjectUniforms`]) or a glTF primitive's own (in [`MaterialUniforms`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct ClearUniforms {
    /// Each channel's index of refraction (w unused).
    pub iors: [f32; 4],
    /// Each channel's absorption per world unit (w unused).
    pub sigma: [f32; 4],
    /// Transmission weight; 0: opaque.
    pub weight: f32,
    /// World units of material: a thin wall, or the path through a mesh.
    pub thickness: f32,
    /// 1: thin-walled.
    pub thin_walled: u32,
    /// 1: each channel its own index.
    pub dispersive: u32,
}

impl ClearUniforms {
    /// The uniforms of `t`.
    pub fn new(t: &envmap_core::Transmission) -> Self {
        let [r, g, b] = t.channel_iors();
        ClearUniforms {
            iors: [r, g, b, 0.0],
            sigma: vec4(t.sigma()),
            weight: t.weight,
            thickness: t.thickness,
            thin_walled: t.thin_walled as u32,
            dispersive: (t.dispersion > 0.0) as u32,
        }
    }
}

/// `MaterialUniforms` in `shaders/reflect.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct MaterialUniforms {
    /// Linear RGBA base colour factor.
    pub base_color: [f32; 4],
    /// The F0 the metallic factor suggests.
    pub f0: f32,
    /// Padding to 16 bytes.
    pub _pad: [f32; 3],
    /// The material's own transmission (`KHR_materials_*`); weight 0: none, the scene's
    /// applies.
    pub clear: ClearUniforms,
}

impl MaterialUniforms {
    /// A material of `base_color`, the F0 `f0` and, when transmissive, `transmission`.
    pub fn new(base_color: [f32; 4], f0: f32, transmission: Option<&envmap_core::Transmission>) -> Self {
        let clear = transmission.map_or_else(ClearUniforms::zeroed, ClearUniforms::new);
        MaterialUniforms { base_color, f0, _pad: [0.0; 3], clear }
    }
}

/// One reflection probe as `blend_probes` reads it (`BlendProbe` in
/// `shaders/probes.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct BlendProbeUniforms {
    /// xyz: the capture point; w: the levels of its prefiltered chain.
    pub position: [f32; 4],
    /// The proxy box's lower corner; w: 1 where lookups are searched by depth
    /// (`Parallax::Depth`), 0 box-projected.
    pub proxy_min: [f32; 4],
    /// The proxy box's upper corner.
    pub proxy_max: [f32; 4],
    /// The influence box's lower corner.
    pub influence_min: [f32; 4],
    /// The influence box's upper corner.
    pub influence_max: [f32; 4],
    /// xyz: the blend distance per axis.
    pub blend: [f32; 4],
}

/// A scene's probes in the rule's order (`ProbeSet` in `shaders/probes.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct ProbeSetUniforms {
    /// x: how many; y: 1 to draw the weights overlay instead of the shading.
    pub count: [u32; 4],
    /// The probes in the rule's order; those past the count unused.
    pub probes: [BlendProbeUniforms; envmap_core::probes::MAX_PROBES],
}

impl ProbeSetUniforms {
    /// `set`'s probes, each with the levels of its chain (`levels[i]` for ordered probe
    /// `i`).
    pub fn of(set: &envmap_core::probes::ProbeSet, levels: &[u32]) -> Self {
        let mut u = ProbeSetUniforms::zeroed();
        u.count[0] = set.ordered.len() as u32;
        let v = |p: Vec3| p.extend(0.0).to_array();
        for (slot, (p, &l)) in u.probes.iter_mut().zip(set.ordered.iter().zip(levels)) {
            *slot = BlendProbeUniforms {
                position: p.position.extend(l as f32).to_array(),
                proxy_min: p.proxy[0]
                    .extend((p.parallax == envmap_core::Parallax::Depth) as u32 as f32)
                    .to_array(),
                proxy_max: v(p.proxy[1]),
                influence_min: v(p.influence[0]),
                influence_max: v(p.influence[1]),
                blend: v(p.blend),
            };
        }
        u
    }
}

/// `MipUniforms` in `shaders/mipmap.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct MipUniforms {
    /// Face being written.
    pub face: u32,
    /// Edge length of the level being written.
    pub size: u32,
    /// Padding to 16 bytes.
    pub _pad: [u32; 2],
}

/// `PrefilterUniforms` in `shaders/prefilter.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct PrefilterUniforms {
    /// Face being written.
    pub face: u32,
    /// Edge length of the level being written.
    pub size: u32,
    /// Roughness of this level.
    pub roughness: f32,
    /// Edge length of the source's level 0.
    pub src_size: f32,
}

/// `BlitUniforms` in `shaders/blit.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct BlitUniforms {
    /// 1 when the target format is not sRGB.
    pub encode_srgb: u32,
    /// Padding to 16 bytes.
    pub _pad: [u32; 3],
}

const _: () = assert!(std::mem::size_of::<BlitUniforms>() == 16);
const _: () = assert!(std::mem::size_of::<ClearUniforms>() == 48);
const _: () = assert!(std::mem::size_of::<MaterialUniforms>() == 80);
const _: () = assert!(std::mem::size_of::<ProbeUniforms>() == 48);
const _: () = assert!(std::mem::size_of::<SkyUniforms>() == 160);
const _: () = assert!(std::mem::size_of::<ObjectUniforms>() == 784);
const _: () = assert!(std::mem::size_of::<MipUniforms>() == 16);
const _: () = assert!(std::mem::size_of::<PrefilterUniforms>() == 16);
const _: () = assert!(std::mem::size_of::<LayerMapUniforms>() == 16);

fn vec4(v: Vec3) -> [f32; 4] {
    v.extend(0.0).to_array()
}

fn rotation(scene: &Scene) -> [f32; 4] {
    let (c, s) = scene.env_rotation();
    [c, s, 0.0, 0.0]
}

/// Where a picture is seen from: the world-to-clip matrix and the eye.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewpoint {
    /// World to clip.
    pub view_proj: Mat4,
    /// The eye in world space.
    pub eye: Vec3,
}

impl Viewpoint {
    /// `camera`'s, for an image of `aspect` = width / height.
    pub fn of(camera: &OrbitCamera, aspect: f32) -> Self {
        Viewpoint { view_proj: camera.view_proj(aspect), eye: camera.eye() }
    }
}

impl SkyUniforms {
    /// The sky's uniforms for `camera` and an image of `aspect` = width / height.
    pub fn new(scene: &Scene, camera: &OrbitCamera, aspect: f32) -> Self {
        Self::from(scene, Viewpoint::of(camera, aspect))
    }

    /// The sky's uniforms seen from `view`.
    pub fn from(scene: &Scene, view: Viewpoint) -> Self {
        SkyUniforms {
            inv_view_proj: view.view_proj.inverse().to_cols_array_2d(),
            eye: vec4(view.eye),
            env_rot: rotation(scene),
            exposure_scale: scene.exposure_scale(),
            _pad: [0; 3],
            probe: ProbeUniforms::new(&scene.probe),
        }
    }
}

/// What the object's uniforms need from the environment on the GPU.
#[derive(Clone, Copy, Debug)]
pub struct EnvUniformInfo {
    /// [`envmap_core::ibl::irradiance_coefficients`] of the environment.
    pub irradiance: [Vec3; 9],
    /// Levels in the prefiltered chain.
    pub prefilter_levels: u32,
}

impl ObjectUniforms {
    /// The object's uniforms; `None` when the scene has no object.
    pub fn new(scene: &Scene, camera: &OrbitCamera, aspect: f32, env: &EnvUniformInfo) -> Option<Self> {
        Some(Self::of(scene, scene.object?, &scene.material, Viewpoint::of(camera, aspect), env))
    }

    /// The uniforms of `object` made of `m` in `scene`, seen from `view`.
    pub fn of(
        scene: &Scene,
        object: SceneObject,
        m: &Material,
        view: Viewpoint,
        env: &EnvUniformInfo,
    ) -> Self {
        let t = &m.transmission;
        let normal = Mat4::from_mat3(object.transform.normal_matrix());
        ObjectUniforms {
            view_proj: view.view_proj.to_cols_array_2d(),
            model: object.transform.matrix().to_cols_array_2d(),
            normal_matrix: normal.to_cols_array_2d(),
            eye: vec4(view.eye),
            light_dir: vec4(scene.light.direction.normalize()),
            light_color: vec4(scene.light.color),
            base_color: vec4(m.base_color),
            env_rot: rotation(scene),
            sh: env.irradiance.map(vec4),
            shininess: m.shininess,
            specular: m.specular,
            ambient: m.ambient,
            f0: m.f0.get(),
            env_mapping: m.env_mapping as u32,
            _pad2: 0,
            f0_from_model: (m.f0_from_model && object.shape == Shape::Model) as u32,
            material_from_model: (object.shape == Shape::Model) as u32,
            roughness: m.roughness,
            exposure_scale: scene.exposure_scale(),
            glossy_lod: envmap_core::ibl::roughness_lod(m.roughness, env.prefilter_levels),
            _pad: 0,
            world_to_local: object.transform.matrix().inverse().to_cols_array_2d(),
            clear: ClearUniforms::new(t),
            shape: match object.shape {
                Shape::Sphere => 1,
                Shape::Cube => 2,
                // A plane is never transmissive (validated): its mesh is all it needs.
                Shape::Plane | Shape::Model => 0,
            },
            exact_fresnel: t.exact_fresnel as u32,
            near_count: 0,
            exact_self: u32::MAX,
            probe: ProbeUniforms::new(&scene.probe),
            near: [[0.0; 4]; 8],
            capture: [0.0; 4],
        }
    }
}

/// One object a reflected ray can meet: `ExactObject` in `shaders/interreflect.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct ExactObject {
    /// World to the shape's unit space.
    pub world_to_local: [[f32; 4]; 4],
    /// Linear base colour (w unused).
    pub base_color: [f32; 4],
    /// F0 (0 with environment mapping off), shininess, specular, ambient.
    pub params: [f32; 4],
    /// The shape (1 sphere, 2 cube, 3 plane), its index in the scene's list; zw unused.
    pub shape: [u32; 4],
}

/// The scene's built-in objects as reflected rays meet them (`ExactObjects` in
/// `shaders/interreflect.wgsl`; `envmap_core::interreflect`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct ExactObjects {
    /// x: how many of `objects` hold one.
    pub count: [u32; 4],
    /// The main object (index 0) and the props, in the scene's order; a model left out.
    pub objects: [ExactObject; envmap_core::interreflect::CAPACITY],
}

impl ExactObjects {
    /// `scene`'s objects, with exact reflections on; none otherwise.
    pub fn of(scene: &Scene) -> Box<ExactObjects> {
        let mut out: Box<ExactObjects> = Box::new(Zeroable::zeroed());
        if !scene.exact_reflections() {
            return out;
        }
        let mut n = 0;
        for (k, (object, m)) in scene.objects().enumerate().take(envmap_core::interreflect::CAPACITY) {
            let shape = match object.shape {
                Shape::Sphere => 1,
                Shape::Cube => 2,
                Shape::Plane => 3,
                Shape::Model => continue,
            };
            let f0 = if m.env_mapping { m.f0.get() } else { 0.0 };
            out.objects[n] = ExactObject {
                world_to_local: object.transform.matrix().inverse().to_cols_array_2d(),
                base_color: m.base_color.extend(0.0).to_array(),
                params: [f0, m.shininess, m.specular, m.ambient],
                shape: [shape, k as u32, 0, 0],
            };
            n += 1;
        }
        out.count[0] = n as u32;
        out
    }

    /// The bytes a shader reads: the count and the objects it counts (the rest of the
    /// buffer is never read, and writing all 65 objects every frame cost 7 KB a frame).
    pub fn used(&self) -> &[u8] {
        let n = (self.count[0] as usize).min(self.objects.len());
        &bytemuck::bytes_of(self)
            [..std::mem::offset_of!(ExactObjects, objects) + n * std::mem::size_of::<ExactObject>()]
    }
}

/// Where the frame's pixels fall on a layered frame's object layer: `LayerMap` in
/// `shaders/layer.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct LayerMapUniforms {
    /// The layer's texel is the frame's pixel minus this.
    pub origin: [f32; 2],
    /// The frame's size in pixels.
    pub size: [f32; 2],
}
