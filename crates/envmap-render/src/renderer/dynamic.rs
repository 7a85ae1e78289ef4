//! A dynamic cube map: the scene around the main object, captured at its centre.
//!
//! Each face is drawn like a picture (the sky, then every other object) by the face
//! camera the CPU reference uses too ([`envmap_core::cube::face_camera`]), into a linear
//! `Rgba16Float` cube with no exposure or tone mapping; then the mip chain is built, and
//! for a rough object the GGX-prefiltered chain, with the same passes as an environment's.
//! The main object reads the result as its environment, so objects reflect each other.
//! A face budget captures `k` of the six faces a frame, round robin (the first capture,
//! and any after the cube is made anew, takes all six).

use super::pipelines::{Key, PipelineCache, Program, Target};
use super::resources::Resources;
use super::targets::{Targets, begin, uniform_buffer};
use super::variant::Variant;
use crate::environment::{GpuEnvironment, MipGenerator, cube_texture};
use crate::uniforms::{EnvUniformInfo, ObjectUniforms, SkyUniforms, Viewpoint};
use envmap_core::ibl::{prefilter_base, prefilter_levels};
use envmap_core::{Face, Scene};

/// One face's uniforms and bind groups: the sky's, then one per other object.
pub struct FaceSlot {
    pub sky_uniforms: wgpu::Buffer,
    pub prop_uniforms: Vec<wgpu::Buffer>,
    // For the environment generation they were made with: sky, then each object.
    pub groups: Option<(u64, wgpu::BindGroup, Vec<wgpu::BindGroup>)>,
}

/// The GGX-prefiltered chain of a rough object's dynamic cube.
pub struct Prefiltered {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    pub levels: u32,
}

/// A picture's dynamic cube map and what capturing it needs.
pub struct DynamicCube {
    pub size: u32,
    pub texture: wgpu::Texture,
    /// The whole cube, every level: what the main object samples.
    pub view: wgpu::TextureView,
    /// Level 0 of each face, as render targets.
    pub faces: Vec<wgpu::TextureView>,
    pub depth: wgpu::TextureView,
    pub prefiltered: Option<Prefiltered>,
    pub slots: Vec<FaceSlot>,
    /// The next face a budgeted frame captures.
    pub next_face: usize,
    /// Every face has been captured at least once.
    pub whole: bool,
    /// The main object's bind group reading this cube, for the generation it was made.
    pub main_group: Option<(u64, wgpu::BindGroup)>,
    /// Faces captured by the last prepared frame.
    pub last_faces: u32,
}

/// What a capture draws with, beside the cube itself.
pub struct Capture<'a> {
    /// The pipelines, which the capture's are made in.
    pub pipelines: &'a mut PipelineCache,
    /// The meshes, layouts and sampler.
    pub resources: &'a Resources,
    /// The environment, and the generation its bind groups are made for.
    pub env: (&'a GpuEnvironment, u64),
    /// The mip and prefilter passes.
    pub filters: (&'a mut MipGenerator, &'a mut crate::prefilter::Prefilterer),
    /// The main object's uniforms, which its group reading this cube binds.
    pub object_uniforms: &'a wgpu::Buffer,
    /// The other objects' hidden faces are culled (the frame plan's Cull step).
    pub cull: bool,
    /// Where the cube is captured ([`capture_point`]).
    pub centre: glam::Vec3,
}

/// Where the main object's cube is captured: its centre. A built-in shape's is its
/// translation; a glTF model's origin is often at its feet (the Fox's is), where a
/// capture sees the ground edge-on, so a model's is its bounds' centre.
pub fn capture_point(
    object: &envmap_core::SceneObject,
    model_bounds: Option<(glam::Vec3, glam::Vec3)>,
) -> glam::Vec3 {
    match (object.shape.builtin(), model_bounds) {
        (None, Some((lo, hi))) => object.transform.matrix().transform_point3((lo + hi) * 0.5),
        _ => object.transform.translation,
    }
}

impl DynamicCube {
    /// A cube of `size`² faces with room for `props` other objects.
    pub fn new(device: &wgpu::Device, size: u32, props: usize) -> DynamicCube {
        let levels = envmap_core::cubemap::mip_count(size);
        // COPY_SRC lets tests read it back.
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC;
        let (texture, view) =
            cube_texture(device, "dynamic cube map", (size, levels), super::config::CAPTURE_FORMAT, usage);
        let faces = (0..6)
            .map(|layer| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("dynamic cube face"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_mip_level: 0,
                    mip_level_count: Some(1),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let depth = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("dynamic cube depth"),
                size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: super::config::DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default());
        let slots = (0..6)
            .map(|_| FaceSlot {
                sky_uniforms: uniform_buffer(
                    device,
                    "dynamic sky uniforms",
                    std::mem::size_of::<crate::uniforms::SkyUniforms>(),
                ),
                prop_uniforms: (0..props)
                    .map(|_| {
                        uniform_buffer(
                            device,
                            "dynamic object uniforms",
                            std::mem::size_of::<crate::uniforms::ObjectUniforms>(),
                        )
                    })
                    .collect(),
                groups: None,
            })
            .collect();
        DynamicCube {
            size,
            texture,
            view,
            faces,
            depth,
            prefiltered: None,
            slots,
            next_face: 0,
            whole: false,
            main_group: None,
            last_faces: 0,
        }
    }

    /// The faces the next frame captures with a budget of `budget` a frame: all six until
    /// the cube is whole, then `budget` of them from where the last frame stopped.
    pub fn faces_to_capture(&mut self, budget: u32) -> Vec<usize> {
        let k = if self.whole { budget.clamp(1, 6) as usize } else { 6 };
        let faces: Vec<usize> = (0..k).map(|i| (self.next_face + i) % 6).collect();
        self.next_face = (self.next_face + k) % 6;
        self.whole = true;
        self.last_faces = k as u32;
        faces
    }

    /// Build the mip chains of `faces` from their level 0, and the prefiltered chain (of
    /// every face: each reads them all) when `glossy`.
    pub fn filter(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mips: &mut MipGenerator,
        prefilterer: &mut crate::prefilter::Prefilterer,
        faces: &[u32],
        glossy: bool,
    ) {
        mips.generate_faces(device, queue, &self.texture, self.size, faces, None);
        if !glossy {
            return;
        }
        let size = self.size;
        let p = self.prefiltered.get_or_insert_with(|| {
            let levels = prefilter_levels(size);
            let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
            let format = super::config::CAPTURE_FORMAT;
            let (texture, view) =
                cube_texture(device, "dynamic prefiltered", (prefilter_base(size), levels), format, usage);
            Prefiltered { texture, view, levels }
        });
        prefilterer.run(device, queue, &self.view, &p.texture, size, p.texture.width(), p.levels, None);
    }

    /// Capture the scene around `scene`'s main object into this cube (the faces the
    /// budget allows), filter it, and make the main object's bind group read it.
    pub fn capture(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        info: &EnvUniformInfo,
        ctx: Capture<'_>,
    ) {
        if scene.object.is_none() {
            return;
        }
        let Capture {
            pipelines,
            resources,
            env: (env, generation),
            filters: (mips, prefilterer),
            object_uniforms,
            cull,
            centre,
        } = ctx;
        let (near, far) = envmap_core::cpu::CAPTURE_CLIP;
        let key =
            |program, variant: Variant| Key { program, variant: variant.captured(), target: Target::Capture };
        let sky = pipelines.id(device, key(Program::Sky, Variant { tonemap: 0, ..Variant::sky(scene) }));
        let props: Vec<_> = scene
            .props
            .iter()
            .map(|p| {
                let v = Variant { tonemap: 0, ..Variant::prop(scene, &p.material) }
                    .culled(cull, &p.object, centre, near);
                pipelines.id(device, key(Program::Object, v))
            })
            .collect();
        let faces = self.faces_to_capture(scene.dynamic.faces_per_frame);
        let captured: Vec<u32> = faces.iter().map(|&f| f as u32).collect();
        let to_env = scene.env_matrix();
        let bg = scene.background;
        let clear = wgpu::Color { r: bg.x as f64, g: bg.y as f64, b: bg.z as f64, a: 1.0 };
        let mut encoder =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("dynamic capture") });
        for f in faces {
            let (view_proj, _) = envmap_core::cube::face_camera(Face::ALL[f], centre, to_env, near, far);
            let view = Viewpoint { view_proj, eye: centre };
            let slot = &mut self.slots[f];
            // Linear radiance, as the CPU's capture: no exposure, no tone mapping.
            let sky_u = SkyUniforms { exposure_scale: 1.0, ..SkyUniforms::from(scene, view) };
            queue.write_buffer(&slot.sky_uniforms, 0, bytemuck::bytes_of(&sky_u));
            for (k, p) in scene.props.iter().enumerate() {
                let u = ObjectUniforms::of(scene, p.object, &p.material, view, info);
                let u = ObjectUniforms { exposure_scale: 1.0, ..u };
                queue.write_buffer(&slot.prop_uniforms[k], 0, bytemuck::bytes_of(&u));
            }
            if slot.groups.as_ref().is_none_or(|g| g.0 != generation) {
                let sky_group = resources.env_group(device, &slot.sky_uniforms, env, "dynamic sky");
                let prop_groups = slot
                    .prop_uniforms
                    .iter()
                    .map(|b| resources.env_group(device, b, env, "dynamic object"))
                    .collect();
                slot.groups = Some((generation, sky_group, prop_groups));
            }
            let Some((_, sky_group, prop_groups)) = slot.groups.as_ref() else { continue };
            let targets = Targets { size: (self.size, self.size), msaa: None, depth: self.depth.clone() };
            let mut pass =
                begin("envmap: dynamic cube face", &mut encoder, &targets, true, &self.faces[f], clear, None);
            if scene.skybox {
                pass.set_pipeline(pipelines.get(sky));
                pass.set_bind_group(0, sky_group, &[]);
                resources.draw_fullscreen(&mut pass);
            }
            for (k, p) in scene.props.iter().enumerate() {
                let Some(d) = p.object.shape.builtin().and_then(|b| resources.builtin(b)) else { continue };
                pass.set_pipeline(pipelines.get(props[k]));
                pass.set_bind_group(0, &prop_groups[k], &[]);
                resources.draw_mesh(&mut pass, d, None);
            }
        }
        queue.submit([encoder.finish()]);
        self.filter(device, queue, mips, prefilterer, &captured, scene.glossy());
        let key = generation * 2 + self.prefiltered.is_some() as u64;
        if self.main_group.as_ref().is_none_or(|(k, _)| *k != key) {
            let chain = self.prefiltered.as_ref().map_or(&self.view, |p| &p.view);
            let group =
                resources.group(device, object_uniforms, (&self.view, chain, &env.view), "dynamic object");
            self.main_group = Some((key, group));
        }
    }
}
