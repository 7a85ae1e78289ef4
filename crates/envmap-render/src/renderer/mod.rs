//! The renderer: the skybox and the reflective objects, drawn into any texture view.
//!
//! A [`Renderer`] holds what every picture shares: the pipelines (one cache,
//! [`pipelines`]), the environment's cube texture ([`environments`]) and the objects'
//! meshes ([`resources`]). A [`Picture`] holds what one picture needs: its uniforms, its
//! render targets and the plan of its last frame, so one renderer can draw several
//! pictures a frame (the viewer's side-by-side comparison). [`Renderer::prepare`] plans a
//! frame ([`plan`]), writes its uniforms and sizes its targets; [`Renderer::encode`]
//! records its passes into the caller's `wgpu::TextureView`. The window, the browser and
//! headless snapshots all call these two, so one code path serves them all; a caller with
//! a render pass of its own can have a frame drawn straight into it ([`direct`]).
//!
//! The plain frame is one multisampled pass: the sky ([`sky`]), then the objects over it
//! ([`object`]). Every way the renderer departs from it is a named step of the frame plan
//! ([`plan::Step`]): drawing the sky alone at one sample, a layer for a small object
//! ([`layer`]), culling, leaving out the depth test, leaving out the sky a sphere covers,
//! drawing a sphere as its silhouette ([`screen`]). docs/design.md gives the paths and why
//! each exists, with its measured gain. Dynamic reflections capture the scene around the
//! main object into a cube map of the picture's own ([`dynamic`]); the warm-up makes the
//! pipelines a toggle away ahead of time ([`warm`]).

mod config;
mod direct;
mod dynamic;
mod environments;
mod hull;
mod layer;
mod object;
mod picture;
mod pipelines;
pub mod plan;
mod probe_capture;
mod probes;
mod resources;
mod screen;
mod sky;
mod targets;
mod variant;
mod warm;

pub use config::{DEPTH_FORMAT, LayerFormat, RendererConfig};
pub use picture::Picture;
pub use plan::{Cull, FrameKind, FramePlan, Step, Steps};
pub use probe_capture::{MAX_CAPTURE_SIDE, UnreadProbe};
pub(crate) use targets::one_sample_texture;

use crate::environment::GpuEnvironment;
use crate::timing::PassTimer;
use crate::uniforms::{EnvUniformInfo, ExactObjects, ObjectUniforms, SkyUniforms, Viewpoint};
use crate::{RenderError, shaders};
use environments::Environments;
use envmap_core::ibl::{Needs, PreparedEnvironment};
use envmap_core::model::Model;
use envmap_core::{OrbitCamera, Scene, Shape};
use glam::Vec3;
use layer::Compositor;
use pipelines::{Key, PipelineCache, Program, Sources, Target, TargetFormat};
use plan::{Caps, ModelInfo, PlanInput, Resolve};
use resources::Resources;
use targets::{Targets, begin, begin_plain};
use variant::Variant;

/// What the renderer knows of the model on show.
#[derive(Clone, Copy, Debug, Default)]
struct ModelFacts {
    // Its bounds in its own space, for the layered frame's rectangle.
    bounds: Option<(Vec3, Vec3)>,
    // A primitive brings its own transmission.
    transmissive: bool,
    // A primitive is single-sided (glTF's `doubleSided` false).
    front_only: bool,
}

/// Draws a scene with a camera and an environment into a texture view.
pub struct Renderer {
    config: RendererConfig,
    adapter: wgpu::Adapter,
    // What it renders into, asked once: dynamic reflections ask every frame.
    renderable: crate::environment::Renderable,
    pipelines: PipelineCache,
    resources: Resources,
    envs: Environments,
    // With multisampling only.
    compositor: Option<Compositor>,
    // The optional steps frames may take.
    steps: Steps,
    model: ModelFacts,
    // The format of callers' passes frames are drawn into, once asked for.
    direct: Option<wgpu::TextureFormat>,
    // The adapter is a software rasterizer (Step::DeviceLod).
    software: bool,
    // The reflection probes' cube maps, once given.
    probes: Option<probes::GpuProbes>,
}

impl Renderer {
    /// Build the pipelines for `config` on `device` (created from `adapter`).
    pub fn new(
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        config: RendererConfig,
    ) -> Result<Self, RenderError> {
        let features = adapter.get_texture_format_features(config.target_format);
        let multisampled =
            config.sample_count > 1 && features.flags.sample_count_supported(config.sample_count);
        let samples = if multisampled { config.sample_count } else { 1 };
        let config = RendererConfig { sample_count: samples, ..config };
        let resources = Resources::new(device, queue)?;
        let (layer_format, resolve) =
            config::layer_setup(adapter, config.layers, config.target_format, samples);
        let layer_layout = layer::layout(device, resolve);
        let layout = |label, groups: &[Option<&wgpu::BindGroupLayout>]| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: groups,
                immediate_size: 0,
            })
        };
        let env = Some(&resources.bind_layout);
        let pass = TargetFormat {
            format: config.target_format,
            samples,
            encode_srgb: !config.target_format.is_srgb(),
        };
        let sources = Sources {
            sky_module: shaders::create_module(device, shaders::SKYBOX)?,
            object_module: shaders::create_module(device, shaders::REFLECT)?,
            sky_layout: layout("sky", &[env]),
            object_layout: layout(
                "reflective object",
                &[env, Some(&resources.material_layout), Some(&resources.probe_layout)],
            ),
            over_layout: layout("layer over the sky", &[env, Some(&layer_layout)]),
            pass,
            layer: TargetFormat {
                format: layer_format,
                samples,
                encode_srgb: resolve == Resolve::ShaderDecoding,
            },
        };
        let compositor = if multisampled {
            let layer = (layer_format, resolve, layer_layout);
            Some(Compositor::new(device, (config.target_format, samples), layer, &resources.bind_layout)?)
        } else {
            None
        };
        // Layered frames are the default where they are one pass's picture exactly.
        let steps = Steps::all().set(Step::Layers, resolve == Resolve::Shader);
        let mut renderer = Renderer {
            config,
            adapter: adapter.clone(),
            renderable: crate::environment::Renderable::of(adapter),
            pipelines: PipelineCache::new(sources),
            resources,
            envs: Environments::new(device)?,
            compositor,
            steps,
            model: ModelFacts::default(),
            direct: None,
            software: config::is_software(&adapter.get_info()),
            probes: None,
        };
        renderer.pipelines.set_device_lod(renderer.software && steps.contains(Step::DeviceLod));
        // No pipeline is made before a frame asks for it: a caller that knows its first
        // frame can have its pipelines made early by preparing it (the viewer does).
        Ok(renderer)
    }

    /// Upload a glTF model (or drop the current one), for scenes whose object is
    /// [`Shape::Model`]. The old model stays if this fails.
    pub fn set_model(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        model: Option<&Model>,
    ) -> Result<(), RenderError> {
        let layout = &self.resources.material_layout;
        self.resources.model = match model {
            Some(m) => Some(crate::gpu::catching(device, &m.label, || {
                crate::model::upload_model(device, queue, layout, m)
            })?),
            None => None,
        };
        self.model = ModelFacts {
            bounds: model.map(|m| m.bounds),
            transmissive: model
                .is_some_and(|m| m.primitives.iter().any(|p| p.material.transmission.is_some())),
            front_only: model.is_some_and(|m| m.primitives.iter().any(|p| !p.material.double_sided)),
        };
        Ok(())
    }

    /// Allow layered frames ([`Step::Layers`]), or draw every frame with an object in one
    /// pass at the configured sample count. The default allows them where their layer is
    /// the frame's size ([`LayerFormat::Target`] where shaders read multisampled
    /// textures), which gives one pass's picture; the viewer allows them everywhere.
    pub fn set_layers(&mut self, on: bool) {
        self.steps = self.steps.set(Step::Layers, on);
    }

    /// The optional steps frames may take (see [`plan`]); [`Steps::NONE`] draws every
    /// frame by [`FramePlan::reference`].
    pub fn set_steps(&mut self, steps: Steps) {
        self.steps = steps;
    }

    /// The optional steps frames may take.
    pub fn steps(&self) -> Steps {
        self.steps
    }

    /// Whether a model is uploaded.
    pub fn has_model(&self) -> bool {
        self.resources.model.is_some()
    }

    /// A new picture, to be prepared before it is drawn.
    pub fn new_picture(&self, device: &wgpu::Device) -> Picture {
        Picture::new(device)
    }

    /// The configuration in effect (the sample count may have been lowered).
    pub fn config(&self) -> RendererConfig {
        self.config
    }

    /// The environment on the GPU, if one was set.
    pub fn environment(&self) -> Option<&GpuEnvironment> {
        self.envs.current()
    }

    /// How many environments besides the current one stay on the GPU.
    pub const CACHED_ENVIRONMENTS: usize = environments::CACHED_ENVIRONMENTS;

    /// Show a new environment, replacing the old one only on success. One shown before
    /// (the same key) comes back from the cache with what was made from it. Parts that
    /// `env` has and the GPU copy lacks (irradiance, a CPU-prefiltered chain) are taken
    /// over, so calling this again with the same environment, better prepared, adds them.
    /// Nothing here waits for the GPU.
    pub fn set_environment(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        env: &PreparedEnvironment,
    ) -> Result<&GpuEnvironment, RenderError> {
        self.envs.set(&self.adapter, device, queue, env)
    }

    /// What the CPU must prepare of an environment for this renderer to draw `scene`
    /// ([`crate::environment::cpu_needs`]).
    pub fn cpu_needs(&self, scene: &Scene, hdr: bool) -> Needs {
        self.renderable.cpu_needs(scene, hdr)
    }

    /// Pipelines made so far, of every kind (for tests of [`Renderer::warm_up`]).
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.len()
    }

    /// What a frame plan may use of this renderer.
    fn caps(&self) -> Caps {
        Caps {
            samples: self.config.sample_count,
            resolve: self.compositor.as_ref().map(|c| c.resolve),
            direct: self.direct.is_some(),
            software: self.software,
        }
    }

    /// The target the main object is drawn into for a frame of `plan`: its layer's, where
    /// that has pipelines of its own, or the pass's.
    fn object_target(&self, plan: &FramePlan) -> Target {
        let own = self.compositor.as_ref().is_some_and(|c| c.format != self.config.target_format);
        if plan.layer.is_some() && own { Target::Layer } else { Target::Pass }
    }

    /// Make, and draw once into a tiny target, the next pipeline variant that `scene` is one
    /// change away from (another tone mapper; glossy, diffuse IBL or transmission turned
    /// the other way). Returns whether more remain; call it once a frame until it says
    /// none do, so that the first toggle costs no more than any other frame. `picture` is
    /// the caller's own, kept for warming only ([`warm`] says why each is drawn).
    pub fn warm_up(
        &mut self,
        picture: &mut Picture,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &Scene,
    ) -> Result<bool, RenderError> {
        let setup = warm::Setup {
            layered: self.config.sample_count > 1,
            own_layer: self.compositor.as_ref().is_some_and(|c| c.format != self.config.target_format),
            resolve: self.compositor.as_ref().map(|c| c.resolve),
            direct: self.direct,
            model: (self.model.transmissive, self.model.front_only),
            steps: (self.steps.contains(Step::Cull), self.steps.contains(Step::NoDepth)),
        };
        let jobs: Vec<warm::Job> =
            warm::jobs(scene, setup).into_iter().filter(|j| j.is_new(&self.pipelines)).collect();
        let Some(&job) = jobs.first() else { return Ok(false) };
        let more = jobs.len() > 1;
        let base = warm::base_scene(scene);
        self.prepare(picture, device, queue, &base, &OrbitCamera::default(), warm::SIZE)?;
        let ctx = warm::Context {
            resources: &self.resources,
            pipelines: &mut self.pipelines,
            compositor: self.compositor.as_ref(),
            format: self.config.target_format,
        };
        warm::draw(job, picture, (device, queue), encoder, ctx)?;
        Ok(more)
    }

    /// Get `picture` ready to draw `scene` from `camera` into a target of `size`: its plan,
    /// uniforms, the object's mesh, and its render targets.
    pub fn prepare(
        &mut self,
        picture: &mut Picture,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        camera: &OrbitCamera,
        size: (u32, u32),
    ) -> Result<(), RenderError> {
        scene.validate()?;
        camera.validate()?;
        self.envs.ready_for(device, queue, scene)?;
        self.probes_for(device, queue, scene)?;
        let max = device.limits().max_texture_dimension_2d;
        if size.0 == 0 || size.1 == 0 || size.0 > max || size.1 > max {
            return Err(RenderError::TargetTooLarge { width: size.0, height: size.1, max });
        }
        let (env, generation) =
            (self.envs.current().ok_or(RenderError::NoEnvironment)?, self.envs.generation());
        if picture.bind_groups.as_ref().is_none_or(|(g, _, _)| *g != generation) {
            picture.bind_groups = Some((
                generation,
                self.resources.env_group(device, &picture.sky_uniforms, env, "sky"),
                self.resources.env_group_meeting(
                    device,
                    (&picture.object_uniforms, &picture.exact),
                    env,
                    "object",
                ),
            ));
        }
        let aspect = size.0 as f32 / size.1 as f32;
        queue.write_buffer(
            &picture.sky_uniforms,
            0,
            bytemuck::bytes_of(&SkyUniforms::new(scene, camera, aspect)),
        );
        let info = EnvUniformInfo {
            irradiance: env.irradiance.unwrap_or_default(),
            prefilter_levels: env.prefiltered.as_ref().map_or(1, |p| p.levels),
        };
        picture.use_dynamic = scene.dynamic_on();
        // What reflected rays meet, with exact reflections (count 0 without).
        queue.write_buffer(&picture.exact, 0, ExactObjects::of(scene).used());
        if let Some(object) = scene.object {
            match object.shape.builtin() {
                None if self.resources.model.is_none() => return Err(RenderError::NoModel),
                None => {}
                Some(b) => self.resources.upload_builtin(device, b)?,
            }
        }
        let input = PlanInput {
            scene,
            camera,
            size,
            env_size: env.size,
            model: ModelInfo { bounds: self.model.bounds },
            sphere: &self.resources.sphere_positions,
        };
        let (plan, geometry) = plan::plan(&input, &self.caps(), self.steps);
        self.pipelines.set_device_lod(plan.device_lod);
        // A dynamic cube's own chain (the same length as an environment of its size).
        let main_info = if picture.use_dynamic {
            EnvUniformInfo {
                prefilter_levels: envmap_core::ibl::prefilter_levels(scene.dynamic.size),
                ..info
            }
        } else {
            info
        };
        if let Some(mut u) = ObjectUniforms::new(scene, camera, aspect, &main_info) {
            if let (true, Some(object)) = (picture.use_dynamic, scene.object) {
                // Depth-corrected lookups measure from the capture point.
                let centre = dynamic::capture_point(&object, self.model.bounds);
                u.capture = centre.extend(0.0).to_array();
                match scene.near_bounds(centre) {
                    Some(bounds) => {
                        u.near_count = bounds.len() as u32;
                        for (slot, b) in u.near.iter_mut().zip(&bounds) {
                            *slot = b.to_array();
                        }
                    }
                    None => u.near_count = u32::MAX,
                }
            }
            if let Some(onto) = geometry.onto_layer {
                u.view_proj = (onto * camera.view_proj(aspect)).to_cols_array_2d();
            }
            // The main object is the scene's list's first.
            u.exact_self = 0;
            queue.write_buffer(&picture.object_uniforms, 0, bytemuck::bytes_of(&u));
        }
        let view = Viewpoint::of(camera, aspect);
        let props = object::PropContext {
            env,
            generation,
            cull: plan.cull_props,
            view,
            near: camera.near,
            exact: &picture.exact,
        };
        object::prepare_props(
            &mut picture.props,
            (device, queue),
            scene,
            &info,
            &mut self.resources,
            &mut self.pipelines,
            props,
        )?;
        if picture.use_dynamic {
            self.capture(picture, device, queue, scene, &info)?;
        }
        // The pipelines this frame draws with.
        let sky = Variant { sky_taps: !plan.plain_sky, ..Variant::sky(scene) };
        picture.sky_variant = sky;
        picture.pipelines.sky = Some(self.pipelines.id(device, sky::key(sky, &plan)));
        picture.pipelines.object = None;
        picture.pipelines.front_only = None;
        if let Some(o) = plan.object {
            let target = self.object_target(&plan);
            let variant = Variant {
                cull: o.cull,
                depth_test: o.depth_test,
                ..Variant::object(scene, self.model.transmissive)
            };
            let key = |variant| Key { program: Program::Object, variant, target };
            picture.pipelines.object = Some(self.pipelines.id(device, key(variant)));
            // A model's single-sided primitives show their front faces only; the rest of
            // the model (and a built-in shape, culled by the eye's side) use the above.
            if o.shape == Shape::Model && self.model.front_only {
                let front_only = Variant { cull: Cull::Back, ..variant };
                picture.pipelines.front_only = Some(self.pipelines.id(device, key(front_only)));
            }
        }
        picture.ring.write(queue, &geometry.ring);
        picture.hull.write(queue, &geometry.hull);
        picture.grown_hull.write(queue, &geometry.grown_hull);
        // The background is exposed and tone-mapped like every other radiance, as the CPU
        // reference does (a property test found the two disagreeing at -17 EV).
        let bg = envmap_core::tonemap::expose_and_map(scene.background, scene.exposure, scene.tonemap);
        picture.clear = if self.config.target_format.is_srgb() {
            wgpu::Color { r: bg.x as f64, g: bg.y as f64, b: bg.z as f64, a: 1.0 }
        } else {
            let e = envmap_core::color::linear_to_srgb;
            wgpu::Color { r: e(bg.x) as f64, g: e(bg.y) as f64, b: e(bg.z) as f64, a: 1.0 }
        };
        picture.size = size;
        picture.direct = None;
        match (plan.kind, plan.layer, &self.compositor) {
            (FrameKind::Single, _, _) if picture.targets.as_ref().is_none_or(|t| t.size != size) => {
                let colour = Some(self.config.target_format);
                picture.targets = Some(Targets::new(device, size, self.config.sample_count, colour));
            }
            (FrameKind::Layered { .. }, Some(layer), Some(compositor)) => {
                if picture.layer.as_ref().is_none_or(|l| l.size() != layer.size) {
                    picture.layer = Some(compositor.layer(device, layer.size));
                }
                if let Some(l) = &picture.layer {
                    compositor.map(queue, l, &layer, size);
                }
            }
            _ => {}
        }
        picture.plan = plan;
        Ok(())
    }

    /// Capture the scene around the main object into the picture's dynamic cube map.
    fn capture(
        &mut self,
        picture: &mut Picture,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        info: &EnvUniformInfo,
    ) -> Result<(), RenderError> {
        let size = scene.dynamic.size;
        let max = device.limits().max_texture_dimension_2d;
        if size > max {
            return Err(RenderError::TargetTooLarge { width: size, height: size, max });
        }
        if !self.renderable.renders(true) {
            return Err(RenderError::Unsupported(
                "dynamic reflections: this GPU cannot render to half-float textures",
            ));
        }
        let props = scene.props.len();
        if picture.dynamic.as_ref().is_none_or(|d| d.size != size || d.slots[0].prop_uniforms.len() != props)
        {
            picture.dynamic = Some(dynamic::DynamicCube::new(device, size, props));
        }
        let (Some(cube), Some((env, generation, mips, prefilterer))) =
            (picture.dynamic.as_mut(), self.envs.with_filters())
        else {
            return Err(RenderError::NotPrepared);
        };
        let ctx = dynamic::Capture {
            pipelines: &mut self.pipelines,
            resources: &self.resources,
            env: (env, generation),
            filters: (mips, prefilterer),
            object_uniforms: &picture.object_uniforms,
            cull: self.steps.contains(Step::Cull),
            centre: scene.object.map_or(glam::Vec3::ZERO, |o| dynamic::capture_point(&o, self.model.bounds)),
        };
        cube.capture(device, queue, scene, info, ctx);
        Ok(())
    }

    /// Record the frame prepared for `picture` by [`Renderer::prepare`] into `encoder`,
    /// resolving into `target` (of the configured format and the prepared size).
    pub fn encode(
        &self,
        picture: &Picture,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        self.encode_timed(picture, encoder, target, None)
    }

    /// [`Renderer::encode`], with each pass timed by `timer` (where it has slots left).
    pub fn encode_timed(
        &self,
        picture: &Picture,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        mut timer: Option<&mut PassTimer>,
    ) -> Result<(), RenderError> {
        let (Some((_, sky_group, object_group)), Some(sky)) = (&picture.bind_groups, picture.pipelines.sky)
        else {
            return Err(RenderError::NotPrepared);
        };
        let plan = &picture.plan;
        let (resources, pipelines) = (&self.resources, &self.pipelines);
        let draw_sky = |pass: &mut wgpu::RenderPass<'_>| {
            if plan.sky {
                sky::draw(pass, resources, pipelines.get(sky), sky_group, picture.ring.drawn());
            }
        };
        match plan.kind {
            FrameKind::Single => {
                let targets = picture.targets.as_ref().ok_or(RenderError::NotPrepared)?;
                let timestamps =
                    timer.as_deref_mut().and_then(|t| t.pass("sky, object and resolve, one pass"));
                let (label, clear) = ("envmap: one pass", picture.clear);
                let mut pass = begin(label, encoder, targets, plan.depth, target, clear, timestamps);
                draw_sky(&mut pass);
                object::draw(&mut pass, picture, resources, pipelines, object_group);
            }
            FrameKind::SkyOnly => {
                let timestamps = timer.as_deref_mut().and_then(|t| t.pass("sky, one sample"));
                let mut pass = begin_plain(encoder, target, picture.clear, timestamps);
                draw_sky(&mut pass);
            }
            FrameKind::Layered { rect } => {
                let (Some(layer), Some(compositor)) = (&picture.layer, &self.compositor) else {
                    return Err(RenderError::NotPrepared);
                };
                let timestamps = timer.as_deref_mut().and_then(|t| t.pass("object layer and resolve"));
                {
                    let mut pass = compositor.begin(encoder, layer, (plan.depth, rect), timestamps);
                    object::draw(&mut pass, picture, resources, pipelines, object_group);
                }
                let timestamps = timer.and_then(|t| t.pass("sky, one sample, and composite"));
                let mut pass = begin_plain(encoder, target, picture.clear, timestamps);
                draw_sky(&mut pass);
                compositor.composite(&mut pass, sky_group, layer, rect);
            }
        }
        Ok(())
    }

    /// Let pictures be drawn straight into render passes of `format` at one sample
    /// ([`Renderer::draw_into`]), as well as into views of the configured format.
    pub fn draw_into_format(&mut self, _device: &wgpu::Device, format: wgpu::TextureFormat) {
        self.direct = Some(format);
    }

    /// After [`Renderer::prepare`]: whether `picture` can be drawn by
    /// [`Renderer::encode_layer`] and [`Renderer::draw_into`] instead of
    /// [`Renderer::encode`] (a frame at one sample, or a layered one, with its sky on;
    /// [`Renderer::draw_into_format`] called), making the pipelines that needs.
    pub fn prepare_into(
        &mut self,
        picture: &mut Picture,
        device: &wgpu::Device,
        _queue: &wgpu::Queue,
    ) -> bool {
        let Some(format) = self.direct else {
            picture.direct = None;
            return false;
        };
        let resolve = self.compositor.as_ref().map(|c| c.resolve);
        picture.direct = direct::pipelines(picture, &mut self.pipelines, device, (format, resolve));
        picture.direct.is_some()
    }

    /// Record what [`Renderer::draw_into`] reads, before the pass it draws into: a
    /// layered frame's object layer (a frame at one sample needs nothing).
    pub fn encode_layer(
        &self,
        picture: &Picture,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<(), RenderError> {
        direct::encode_layer(picture, encoder, (&self.resources, &self.pipelines, self.compositor.as_ref()))
    }

    /// Draw `picture`, made ready by [`Renderer::prepare_into`] and
    /// [`Renderer::encode_layer`], into `pass` (of [`Renderer::draw_into_format`]'s format,
    /// one sample), whose viewport the caller has set to the picture's pixels: its corner
    /// at `origin` in the target, `clip` (left, top, width, height) the target's pixels it
    /// may change. The picture is the one [`Renderer::encode`] draws, the composite's
    /// blend done in the shader.
    pub fn draw_into(
        &self,
        picture: &Picture,
        pass: &mut wgpu::RenderPass<'_>,
        origin: (u32, u32),
        clip: [u32; 4],
    ) {
        direct::draw(picture, pass, (&self.resources, &self.pipelines), origin, clip);
    }
}
