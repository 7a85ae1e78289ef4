//! The renderer: the skybox and the reflective object, drawn into any texture view.
//!
//! A [`Renderer`] holds what every picture shares: the pipelines, the environment's cube
//! texture and the objects' draws (built-in shapes and glTF primitives alike, one
//! [`GpuDraw`] type and one draw loop). A [`Picture`] holds what one picture needs: its
//! uniforms and its multisampled colour and depth targets, so one renderer can draw
//! several pictures in a frame (the viewer's side-by-side comparison).
//! [`Renderer::prepare`] writes a picture's uniforms and sizes its targets;
//! [`Renderer::encode`] records one render pass that draws the object, then the sky
//! behind it, and resolves into the caller's `wgpu::TextureView`. The window, the browser
//! and headless snapshots all call these two, so one code path serves them all.

use crate::environment::{GpuEnvironment, MipGenerator};
use crate::model::{
    GpuDraw, MeshArrays, VERTEX_STRIDE, default_material, material_layout, upload_draw, upload_model,
};
use crate::passes::{sampler_entry, texture_entry, uniform_entry};
use crate::uniforms::{EnvUniformInfo, ObjectUniforms, SkyUniforms};
use crate::{RenderError, shaders};
use envmap_core::ibl::{Needs, PreparedEnvironment};
use envmap_core::model::Model;
use envmap_core::{Builtin, OrbitCamera, Scene, Shape};

/// Depth format: supported everywhere, WebGL2 included.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// What the renderer draws into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RendererConfig {
    /// Format of the views passed to [`Renderer::encode`].
    pub target_format: wgpu::TextureFormat,
    /// MSAA samples: 4, or 1 for none. Lowered to 1 when the format cannot do 4.
    pub sample_count: u32,
}

impl Default for RendererConfig {
    fn default() -> Self {
        RendererConfig { target_format: wgpu::TextureFormat::Rgba8UnormSrgb, sample_count: 4 }
    }
}

struct Targets {
    size: (u32, u32),
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

/// One picture's state: uniforms, bind groups and render targets.
pub struct Picture {
    sky_uniforms: wgpu::Buffer,
    object_uniforms: wgpu::Buffer,
    // Built for the environment of this generation.
    bind_groups: Option<(u64, wgpu::BindGroup, wgpu::BindGroup)>,
    targets: Option<Targets>,
    // What this frame draws, set by prepare.
    shape: Option<Shape>,
    draw_sky: bool,
    clear: wgpu::Color,
    // The pipelines this frame uses, indices into the renderer's.
    sky_pipeline: usize,
    object_pipeline: usize,
}

/// What a pipeline is specialised for: the shaders' pipeline constants.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Variant {
    /// `GLOSSY`: the prefiltered chain and split-sum Fresnel (object only).
    glossy: bool,
    /// `DIFFUSE_IBL` (object only).
    diffuse_ibl: bool,
    /// `TONEMAP`.
    tonemap: u32,
    /// `TRANSMISSION` (object only).
    transmission: bool,
}

impl Variant {
    fn sky(scene: &Scene) -> Variant {
        Variant { glossy: false, diffuse_ibl: false, tonemap: scene.tonemap.index(), transmission: false }
    }

    /// `model_transmissive`: the model on show has a primitive with its own transmission.
    fn object(scene: &Scene, model_transmissive: bool) -> Variant {
        let model_clear = model_transmissive
            && scene.material.env_mapping
            && scene.object.is_some_and(|o| o.shape == envmap_core::Shape::Model);
        Variant {
            glossy: scene.glossy(),
            diffuse_ibl: scene.diffuse_from_sh(),
            tonemap: scene.tonemap.index(),
            transmission: scene.transmissive() || model_clear,
        }
    }

    fn constants(self, object: bool) -> Vec<(&'static str, f64)> {
        let mut c = vec![("TONEMAP", self.tonemap as f64)];
        if object {
            c.push(("GLOSSY", self.glossy as u32 as f64));
            c.push(("DIFFUSE_IBL", self.diffuse_ibl as u32 as f64));
            c.push(("TRANSMISSION", self.transmission as u32 as f64));
        }
        c
    }
}

/// The modules and layouts pipelines are made from, kept to make new variants.
struct PipelineSource {
    sky_module: wgpu::ShaderModule,
    object_module: wgpu::ShaderModule,
    sky_layout: wgpu::PipelineLayout,
    object_layout: wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    sample_count: u32,
}

impl PipelineSource {
    fn sky(&self, device: &wgpu::Device, variant: Variant) -> wgpu::RenderPipeline {
        let constants = variant.constants(false);
        let options = wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() };
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("skybox"),
            layout: Some(&self.sky_layout),
            vertex: wgpu::VertexState {
                module: &self.sky_module,
                entry_point: Some("vs_sky"),
                compilation_options: options.clone(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            // Drawn after the object at depth 1: only where nothing is in front.
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState { count: self.sample_count, ..Default::default() },
            fragment: Some(wgpu::FragmentState {
                module: &self.sky_module,
                entry_point: Some("fs_sky"),
                compilation_options: options,
                targets: &[Some(wgpu::ColorTargetState::from(self.format))],
            }),
            multiview_mask: None,
            cache: None,
        })
    }

    fn object(&self, device: &wgpu::Device, variant: Variant) -> wgpu::RenderPipeline {
        let constants = variant.constants(true);
        let options = wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() };
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("reflective object"),
            layout: Some(&self.object_layout),
            vertex: wgpu::VertexState {
                module: &self.object_module,
                entry_point: Some("vs_object"),
                compilation_options: options.clone(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: VERTEX_STRIDE,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2],
                })],
            },
            // No culling: from inside an object its back faces show, flipped in the shader,
            // as the CPU reference does.
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState { count: self.sample_count, ..Default::default() },
            fragment: Some(wgpu::FragmentState {
                module: &self.object_module,
                entry_point: Some("fs_object"),
                compilation_options: options,
                targets: &[Some(wgpu::ColorTargetState::from(self.format))],
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}

/// Draws a scene with a camera and an environment into a texture view.
pub struct Renderer {
    config: RendererConfig,
    adapter: wgpu::Adapter,
    bind_layout: wgpu::BindGroupLayout,
    source: PipelineSource,
    // Specialised pipelines, made on first use (compiling one takes tens of ms on lavapipe).
    sky_pipelines: Vec<(Variant, wgpu::RenderPipeline)>,
    object_pipelines: Vec<(Variant, wgpu::RenderPipeline)>,
    sampler: wgpu::Sampler,
    mips: MipGenerator,
    prefilterer: crate::prefilter::Prefilterer,
    env: Option<GpuEnvironment>,
    // Environments shown before, newest last, kept to come back to without a new upload.
    cache: Vec<GpuEnvironment>,
    env_generation: u64,
    // The built-in shapes uploaded so far, drawn like a model's primitives.
    builtins: Vec<(Builtin, GpuDraw)>,
    material_layout: wgpu::BindGroupLayout,
    default_material: wgpu::BindGroup,
    model: Option<Vec<GpuDraw>>,
    // Whether a primitive of the model brings its own transmission.
    model_transmissive: bool,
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
        let sample_count =
            if config.sample_count > 1 && features.flags.sample_count_supported(config.sample_count) {
                config.sample_count
            } else {
                1
            };
        let config = RendererConfig { sample_count, ..config };
        let sky_module = shaders::create_module(device, shaders::SKYBOX)?;
        let object_module = shaders::create_module(device, shaders::REFLECT)?;
        let bind_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("envmap"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT, false, None),
                texture_entry(1, wgpu::TextureViewDimension::Cube),
                sampler_entry(2),
                // The GGX-prefiltered chain (the sky leaves it unused).
                texture_entry(3, wgpu::TextureViewDimension::Cube),
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("envmap"),
            bind_group_layouts: &[Some(&bind_layout)],
            immediate_size: 0,
        });
        let material_layout = material_layout(device);
        let object_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("reflective object"),
            bind_group_layouts: &[Some(&bind_layout), Some(&material_layout)],
            immediate_size: 0,
        });
        let source = PipelineSource {
            sky_module,
            object_module,
            sky_layout: layout,
            object_layout,
            format: config.target_format,
            sample_count,
        };
        // The default look (mirror, constant ambient, no tone mapping) is ready at once.
        let plain = Variant::sky(&Scene::default());
        let sky_pipelines = vec![(plain, source.sky(device, plain))];
        let plain = Variant::object(&Scene::default(), false);
        let object_pipelines = vec![(plain, source.object(device, plain))];
        // Trilinear and clamped: the seamless cube filter handles the edges.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("environment"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        Ok(Renderer {
            config,
            adapter: adapter.clone(),
            bind_layout,
            source,
            sky_pipelines,
            object_pipelines,
            sampler,
            mips: MipGenerator::new(device)?,
            prefilterer: crate::prefilter::Prefilterer::new(device)?,
            env: None,
            cache: Vec::new(),
            env_generation: 0,
            builtins: Vec::new(),
            default_material: default_material(device, queue, &material_layout)?,
            material_layout,
            model: None,
            model_transmissive: false,
        })
    }

    /// Upload a glTF model (or drop the current one), for scenes whose object is
    /// [`Shape::Model`]. The old model stays if this fails.
    pub fn set_model(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        model: Option<&Model>,
    ) -> Result<(), RenderError> {
        self.model = match model {
            Some(m) => Some(crate::gpu::catching(device, &m.label, || {
                upload_model(device, queue, &self.material_layout, m)
            })?),
            None => None,
        };
        self.model_transmissive =
            model.is_some_and(|m| m.primitives.iter().any(|p| p.material.transmission.is_some()));
        Ok(())
    }

    /// Whether a model is uploaded.
    pub fn has_model(&self) -> bool {
        self.model.is_some()
    }

    /// A new picture, to be prepared before it is drawn.
    pub fn new_picture(&self, device: &wgpu::Device) -> Picture {
        let uniform = |label, size| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        Picture {
            sky_uniforms: uniform("sky uniforms", std::mem::size_of::<SkyUniforms>() as u64),
            object_uniforms: uniform("object uniforms", std::mem::size_of::<ObjectUniforms>() as u64),
            bind_groups: None,
            targets: None,
            shape: None,
            draw_sky: false,
            clear: wgpu::Color::BLACK,
            sky_pipeline: 0,
            object_pipeline: 0,
        }
    }

    /// The configuration in effect (the sample count may have been lowered).
    pub fn config(&self) -> RendererConfig {
        self.config
    }

    /// The environment on the GPU, if one was set.
    pub fn environment(&self) -> Option<&GpuEnvironment> {
        self.env.as_ref()
    }

    /// How many environments besides the current one stay on the GPU.
    pub const CACHED_ENVIRONMENTS: usize = 3;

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
        if let Some(current) = self.env.as_mut().filter(|e| e.key == env.key()) {
            let had = (current.irradiance.is_some(), current.prefiltered.is_some());
            current.take_parts(device, queue, env);
            if had != (current.irradiance.is_some(), current.prefiltered.is_some()) {
                self.env_generation += 1;
            }
            return Ok(self.env.as_ref().expect("checked above"));
        }
        let mut gpu = match self.cache.iter().position(|e| e.key == env.key()) {
            // Shown before: its textures and prefilter are still here.
            Some(i) => self.cache.remove(i),
            None => crate::gpu::catching(device, env.label(), || {
                GpuEnvironment::upload(&self.adapter, device, queue, &mut self.mips, env)
            })?,
        };
        gpu.take_parts(device, queue, env);
        if let Some(old) = self.env.take() {
            self.cache.push(old);
            if self.cache.len() > Self::CACHED_ENVIRONMENTS {
                self.cache.remove(0);
            }
        }
        self.env_generation += 1;
        Ok(self.env.insert(gpu))
    }

    /// What the CPU must prepare of an environment for this renderer to draw `scene`
    /// ([`crate::environment::cpu_needs`]).
    pub fn cpu_needs(&self, scene: &Scene, hdr: bool) -> Needs {
        crate::environment::cpu_needs(&self.adapter, scene, hdr)
    }

    /// Run the GGX prefilter of the current environment again, wait for it, and return its
    /// wall time in milliseconds (for `envmap bench --prefilter`); `None` without an
    /// environment or where the GPU cannot render to its format (the CPU prefiltered it).
    pub fn prefilter_again(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) -> Option<f64> {
        let env = self.env.as_mut().filter(|e| e.can_prefilter_on_gpu())?;
        if env.prefiltered.is_none() {
            env.prefilter_on_gpu(device, queue, &mut self.prefilterer);
            self.env_generation += 1;
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
        }
        let p = env.prefiltered.as_ref()?;
        let start = web_time::Instant::now();
        self.prefilterer.run(device, queue, &env.view, &p.texture, env.size, p.texture.width(), p.levels);
        // A benchmark may wait: this is the one place that does.
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        Some(start.elapsed().as_secs_f64() * 1e3)
    }

    /// The index of `variant` in `pipelines`, made with `make` when it is new.
    fn pipeline_for(
        pipelines: &mut Vec<(Variant, wgpu::RenderPipeline)>,
        variant: Variant,
        make: impl FnOnce(Variant) -> wgpu::RenderPipeline,
    ) -> usize {
        if let Some(i) = pipelines.iter().position(|(v, _)| *v == variant) {
            return i;
        }
        pipelines.push((variant, make(variant)));
        pipelines.len() - 1
    }

    /// Get `view` ready to draw `scene` from `camera` into a target of `size`: uniforms,
    /// the object's mesh, and the MSAA and depth targets.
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
        let Some(env) = &mut self.env else {
            return Err(RenderError::NoEnvironment);
        };
        if scene.glossy() && env.prefiltered.is_none() {
            // A rough surface is shown for the first time: make its chain now, on the GPU.
            if !env.can_prefilter_on_gpu() {
                return Err(RenderError::NotPreparedPart("the GGX-prefiltered chain"));
            }
            env.prefilter_on_gpu(device, queue, &mut self.prefilterer);
            self.env_generation += 1;
        }
        if scene.diffuse_from_sh() && env.irradiance.is_none() {
            return Err(RenderError::NotPreparedPart("the spherical harmonics"));
        }
        let env = &*env;
        let max = device.limits().max_texture_dimension_2d;
        if size.0 == 0 || size.1 == 0 || size.0 > max || size.1 > max {
            return Err(RenderError::TargetTooLarge { width: size.0, height: size.1, max });
        }
        if picture.bind_groups.as_ref().is_none_or(|(g, _, _)| *g != self.env_generation) {
            let group = |buffer: &wgpu::Buffer, label| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(label),
                    layout: &self.bind_layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::TextureView(&env.view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: wgpu::BindingResource::Sampler(&self.sampler),
                        },
                        // Until a rough surface needs the chain, the environment stands in
                        // (pipelines without GLOSSY never read it).
                        wgpu::BindGroupEntry {
                            binding: 3,
                            resource: wgpu::BindingResource::TextureView(
                                env.prefiltered.as_ref().map_or(&env.view, |p| &p.view),
                            ),
                        },
                    ],
                })
            };
            picture.bind_groups = Some((
                self.env_generation,
                group(&picture.sky_uniforms, "sky"),
                group(&picture.object_uniforms, "object"),
            ));
        }
        let aspect = size.0 as f32 / size.1 as f32;
        let encode = !self.config.target_format.is_srgb();
        queue.write_buffer(
            &picture.sky_uniforms,
            0,
            bytemuck::bytes_of(&SkyUniforms::new(scene, camera, aspect, encode)),
        );
        picture.shape = None;
        let info = EnvUniformInfo {
            irradiance: env.irradiance.unwrap_or_default(),
            prefilter_levels: env.prefiltered.as_ref().map_or(1, |p| p.levels),
        };
        if let (Some(u), Some(object)) =
            (ObjectUniforms::new(scene, camera, aspect, encode, &info), scene.object)
        {
            match object.shape.builtin() {
                None if self.model.is_none() => return Err(RenderError::NoModel),
                None => {}
                Some(b) if !self.builtins.iter().any(|(have, _)| *have == b) => {
                    let mesh = b.mesh();
                    let arrays = MeshArrays {
                        positions: &mesh.positions,
                        normals: &mesh.normals,
                        uvs: &mesh.uvs,
                        indices: &mesh.indices,
                    };
                    let draw = upload_draw(device, b.shape().name(), arrays, self.default_material.clone())?;
                    self.builtins.push((b, draw));
                }
                Some(_) => {}
            }
            queue.write_buffer(&picture.object_uniforms, 0, bytemuck::bytes_of(&u));
            picture.shape = Some(object.shape);
        }
        picture.draw_sky = scene.skybox;
        picture.sky_pipeline =
            Self::pipeline_for(&mut self.sky_pipelines, Variant::sky(scene), |v| self.source.sky(device, v));
        picture.object_pipeline = Self::pipeline_for(
            &mut self.object_pipelines,
            Variant::object(scene, self.model_transmissive),
            |v| self.source.object(device, v),
        );
        // The background is exposed and tone-mapped like every other radiance, as the CPU
        // reference does (a property test found the two disagreeing at -17 EV).
        let bg = envmap_core::tonemap::expose_and_map(scene.background, scene.exposure, scene.tonemap);
        picture.clear = if encode {
            let e = envmap_core::color::linear_to_srgb;
            wgpu::Color { r: e(bg.x) as f64, g: e(bg.y) as f64, b: e(bg.z) as f64, a: 1.0 }
        } else {
            wgpu::Color { r: bg.x as f64, g: bg.y as f64, b: bg.z as f64, a: 1.0 }
        };
        if picture.targets.as_ref().is_none_or(|t| t.size != size) {
            picture.targets = Some(self.create_targets(device, size));
        }
        Ok(())
    }

    fn create_targets(&self, device: &wgpu::Device, size: (u32, u32)) -> Targets {
        let extent = wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 };
        let texture = |label, format| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: self.config.sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        Targets {
            size,
            msaa: (self.config.sample_count > 1).then(|| texture("msaa colour", self.config.target_format)),
            depth: texture("depth", DEPTH_FORMAT),
        }
    }

    /// Record the frame prepared for `view` by [`Renderer::prepare`] into `encoder`,
    /// resolving into `target` (of the configured format and the prepared size).
    pub fn encode(
        &self,
        picture: &Picture,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        let (Some(targets), Some((_, sky_group, object_group))) = (&picture.targets, &picture.bind_groups)
        else {
            return Err(RenderError::NotPrepared);
        };
        let (color, resolve_target) = match &targets.msaa {
            Some(msaa) => (msaa, Some(target)),
            None => (target, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("envmap"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(picture.clear),
                    // The multisampled image is only needed until it is resolved.
                    store: if resolve_target.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        // One draw loop for every object: a built-in shape is one draw, a model one a
        // primitive.
        let draws: &[GpuDraw] = match picture.shape.map(Shape::builtin) {
            None => &[],
            Some(None) => self.model.as_deref().unwrap_or(&[]),
            Some(Some(b)) => self
                .builtins
                .iter()
                .find(|(have, _)| *have == b)
                .map_or(&[], |(_, d)| std::slice::from_ref(d)),
        };
        if !draws.is_empty() {
            pass.set_pipeline(&self.object_pipelines[picture.object_pipeline].1);
            pass.set_bind_group(0, object_group, &[]);
        }
        for d in draws {
            pass.set_bind_group(1, &d.material, &[]);
            pass.set_vertex_buffer(0, d.vertices.slice(..));
            pass.set_index_buffer(d.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..d.index_count, 0, 0..1);
        }
        if picture.draw_sky {
            pass.set_pipeline(&self.sky_pipelines[picture.sky_pipeline].1);
            pass.set_bind_group(0, sky_group, &[]);
            pass.draw(0..3, 0..1);
        }
        Ok(())
    }
}
