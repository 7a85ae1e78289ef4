//! One cache for every render pipeline the renderer makes, keyed by what draws
//! ([`Program`]), its [`Variant`] and the kind of target it draws into ([`Target`]), and
//! handing out typed ids ([`PipelineId`]). Pipelines are made on first use (compiling one
//! takes tens of milliseconds on lavapipe); the warm-up makes the likely next ones ahead
//! of time through the same cache.

use super::config::DEPTH_FORMAT;
use super::variant::Variant;
use crate::model::VERTEX_STRIDE;

/// What a pipeline draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Program {
    /// The sky: `skybox.wgsl`'s full-screen triangle (or ring) at the far plane.
    Sky,
    /// An object: `reflect.wgsl`.
    Object,
    /// A layered frame's layer laid over the sky in a caller's pass, the sky looked up
    /// again under partly covered pixels: from the layer's samples (`samples`, decoded
    /// from sRGB where `decode`), or from the layer resolved by its pass.
    Over {
        /// Reads the multisampled layer.
        samples: bool,
        /// Its samples were sRGB-encoded by the object's shader.
        decode: bool,
    },
}

/// The kind of target a pipeline draws into, which sets its format, its sample count and
/// whether its shaders encode sRGB.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Target {
    /// The frame's pass: the configured format and sample count.
    Pass,
    /// The frame's format at one sample, with no depth (the sky under a layer, or alone).
    OneSample,
    /// A layered frame's object layer, in a format of its own.
    Layer,
    /// A face of a dynamic cube map: linear half float, one sample, depth-tested.
    Capture,
    /// A caller's pass at one sample, of this format ([`super::Renderer::draw_into`]).
    Direct(wgpu::TextureFormat),
}

/// A pipeline in a [`PipelineCache`]: valid for the cache that made it, for as long as
/// the renderer lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineId(u32);

/// What a pipeline is made for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// What it draws.
    pub program: Program,
    /// Its pipeline constants, culling and depth test.
    pub variant: Variant,
    /// Where it draws.
    pub target: Target,
}

/// Format, samples and encoding of one target kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TargetFormat {
    /// The colour format.
    pub format: wgpu::TextureFormat,
    /// Samples a pixel.
    pub samples: u32,
    /// The shaders encode sRGB themselves (`ENCODE_SRGB`): the target is not sRGB and
    /// shows what they write (a dynamic capture is linear and is not).
    pub encode_srgb: bool,
}

/// The shader modules and pipeline layouts pipelines are made from.
pub struct Sources {
    /// `skybox.wgsl`.
    pub sky_module: wgpu::ShaderModule,
    /// `reflect.wgsl`.
    pub object_module: wgpu::ShaderModule,
    /// The sky's layout: the environment group.
    pub sky_layout: wgpu::PipelineLayout,
    /// The objects': the environment group and the material group.
    pub object_layout: wgpu::PipelineLayout,
    /// The layer laid over the sky: the environment group and the layer's group.
    pub over_layout: wgpu::PipelineLayout,
    /// The frame's target.
    pub pass: TargetFormat,
    /// The layer's.
    pub layer: TargetFormat,
}

/// Every pipeline made so far.
pub struct PipelineCache {
    sources: Sources,
    // Each with the DEVICE_LOD it was made with.
    entries: Vec<((Key, bool), wgpu::RenderPipeline)>,
    // Pipelines made from now take the device's own level of detail (Step::DeviceLod).
    device_lod: bool,
}

impl PipelineCache {
    /// An empty cache over `sources`.
    pub fn new(sources: Sources) -> PipelineCache {
        PipelineCache { sources, entries: Vec::new(), device_lod: false }
    }

    /// The pipeline for `key`, made now if it is new.
    pub fn id(&mut self, device: &wgpu::Device, key: Key) -> PipelineId {
        if let Some(id) = self.find(key) {
            return id;
        }
        let pipeline = self.make(device, key);
        self.entries.push(((key, self.device_lod), pipeline));
        PipelineId(self.entries.len() as u32 - 1)
    }

    /// The pipeline for `key`, if it has been made.
    pub fn find(&self, key: Key) -> Option<PipelineId> {
        let key = (key, self.device_lod);
        self.entries.iter().position(|(k, _)| *k == key).map(|i| PipelineId(i as u32))
    }

    /// Whether pipelines from now on take the device's own level of detail for a lookup
    /// of one tap (`DEVICE_LOD`, the frame plan's `Step::DeviceLod`); those made with the
    /// other setting stay.
    pub fn set_device_lod(&mut self, on: bool) {
        self.device_lod = on;
    }

    /// The pipeline `id` names.
    pub fn get(&self, id: PipelineId) -> &wgpu::RenderPipeline {
        &self.entries[id.0 as usize].1
    }

    /// How many pipelines have been made.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Format, samples and encoding of `target`.
    pub fn target(&self, target: Target) -> TargetFormat {
        match target {
            Target::Pass => self.sources.pass,
            Target::OneSample => TargetFormat { samples: 1, ..self.sources.pass },
            Target::Layer => self.sources.layer,
            Target::Capture => {
                TargetFormat { format: super::config::CAPTURE_FORMAT, samples: 1, encode_srgb: false }
            }
            Target::Direct(format) => TargetFormat { format, samples: 1, encode_srgb: !format.is_srgb() },
        }
    }

    fn make(&self, device: &wgpu::Device, key: Key) -> wgpu::RenderPipeline {
        let target = self.target(key.target);
        let s = &self.sources;
        let object = key.program == Program::Object;
        let mut constants = key.variant.constants(object, target.encode_srgb);
        constants.push(("DEVICE_LOD", self.device_lod as u32 as f64));
        let (module, layout, (vertex, fragment)) = match key.program {
            Program::Sky => (&s.sky_module, &s.sky_layout, ("vs_sky", "fs_sky")),
            Program::Object => (&s.object_module, &s.object_layout, ("vs_object", "fs_object")),
            Program::Over { samples, decode } => {
                constants.push(("DECODE_SAMPLES", decode as u32 as f64));
                constants.push(("LAYER_SAMPLES", s.layer.samples as f64));
                let fragment = if samples { "fs_sky_over_samples" } else { "fs_sky_over_layer" };
                (&s.sky_module, &s.over_layout, ("vs_sky_over", fragment))
            }
        };
        let options = wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() };
        let vertex_buffer = if object {
            wgpu::VertexBufferLayout {
                array_stride: VERTEX_STRIDE,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2],
            }
        } else {
            // The sky's triangles, in NDC.
            wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<[f32; 2]>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x2],
            }
        };
        let depth_stencil = match key.program {
            // From inside an object its back faces show, flipped in the shader, as the CPU
            // reference does: only what the eye cannot see is culled (Cull).
            Program::Object => key.variant.depth_test.then_some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            // Drawn first, under everything: a depth test costs more than the shading it
            // saves under the object (measured on lavapipe, see docs/design.md). A pass
            // with a depth buffer needs the state all the same.
            Program::Sky => {
                (depth_pass(key.target) && key.variant.depth_test).then_some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(false),
                    depth_compare: Some(wgpu::CompareFunction::Always),
                    stencil: Default::default(),
                    bias: Default::default(),
                })
            }
            Program::Over { .. } => None,
        };
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(fragment),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some(vertex),
                compilation_options: options.clone(),
                buffers: &[Some(vertex_buffer)],
            },
            primitive: wgpu::PrimitiveState { cull_mode: key.variant.cull.mode(), ..Default::default() },
            depth_stencil,
            multisample: wgpu::MultisampleState { count: target.samples, ..Default::default() },
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(fragment),
                compilation_options: options,
                targets: &[Some(wgpu::ColorTargetState::from(target.format))],
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}

/// Whether passes into `target` may have a depth buffer.
fn depth_pass(target: Target) -> bool {
    matches!(target, Target::Pass | Target::Layer | Target::Capture)
}
