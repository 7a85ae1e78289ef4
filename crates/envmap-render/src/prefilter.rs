//! GGX prefiltering on the GPU (`shaders/prefilter.wgsl`): one render pass per face and
//! level, no compute, so it runs on WebGL2 too. The CPU twin is
//! `envmap_core::ibl::prefilter`; both use the same sample points.

use crate::uniforms::PrefilterUniforms;
use crate::{RenderError, shaders};
use envmap_core::ibl::{level_roughness, prefilter_samples};

/// The pipelines (one per texture format) and the fixed resources of prefiltering.
pub struct Prefilterer {
    module: wgpu::ShaderModule,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    pipelines: Vec<(wgpu::TextureFormat, wgpu::RenderPipeline)>,
    sampler: wgpu::Sampler,
    samples: wgpu::Buffer,
}

impl Prefilterer {
    /// Compile the prefilter shader and upload the sample points.
    pub fn new(device: &wgpu::Device) -> Result<Self, RenderError> {
        use wgpu::util::DeviceExt;
        let module = shaders::create_module(device, shaders::PREFILTER)?;
        let uniform = |binding, dynamic| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: dynamic,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("prefilter"),
            entries: &[
                uniform(0, true),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::Cube,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                uniform(3, false),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("prefilter"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("prefilter source"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let points: Vec<[f32; 4]> = prefilter_samples().iter().map(|p| [p.x, p.y, 0.0, 0.0]).collect();
        let samples = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("prefilter samples"),
            contents: bytemuck::cast_slice(&points),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        Ok(Prefilterer { module, layout, pipeline_layout, pipelines: Vec::new(), sampler, samples })
    }

    fn pipeline(&mut self, device: &wgpu::Device, format: wgpu::TextureFormat) -> usize {
        if let Some(i) = self.pipelines.iter().position(|(f, _)| *f == format) {
            return i;
        }
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("prefilter"),
            layout: Some(&self.pipeline_layout),
            vertex: wgpu::VertexState {
                module: &self.module,
                entry_point: Some("vs_prefilter"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &self.module,
                entry_point: Some("fs_prefilter"),
                compilation_options: Default::default(),
                targets: &[Some(format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        self.pipelines.push((format, pipeline));
        self.pipelines.len() - 1
    }

    /// Fill every level of `target` (a cube texture of `levels` mips, face size `base`)
    /// from `source` (a cube view with its whole mip chain, faces of `src_size`), and
    /// submit the work.
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        source: &wgpu::TextureView,
        target: &wgpu::Texture,
        src_size: u32,
        base: u32,
        levels: u32,
    ) {
        let pipeline = self.pipeline(device, target.format());
        let stride = device.limits().min_uniform_buffer_offset_alignment.max(16) as u64;
        let slots = levels as u64 * 6;
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("prefilter uniforms"),
            size: slots * stride,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut data = vec![0u8; (slots * stride) as usize];
        for level in 0..levels {
            for face in 0..6u32 {
                let at = ((level as u64 * 6 + face as u64) * stride) as usize;
                let u = PrefilterUniforms {
                    face,
                    size: (base >> level).max(1),
                    roughness: level_roughness(level, levels),
                    src_size: src_size as f32,
                };
                data[at..at + 16].copy_from_slice(bytemuck::bytes_of(&u));
            }
        }
        queue.write_buffer(&uniforms, 0, &data);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("prefilter"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &uniforms,
                        offset: 0,
                        size: wgpu::BufferSize::new(16),
                    }),
                },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(source) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&self.sampler) },
                wgpu::BindGroupEntry { binding: 3, resource: self.samples.as_entire_binding() },
            ],
        });
        let mut encoder =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("prefilter") });
        for level in 0..levels {
            for face in 0..6u32 {
                let view = target.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("prefilter target"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_mip_level: level,
                    mip_level_count: Some(1),
                    base_array_layer: face,
                    array_layer_count: Some(1),
                    ..Default::default()
                });
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("prefilter"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    ..Default::default()
                });
                pass.set_pipeline(&self.pipelines[pipeline].1);
                let offset = (level as u64 * 6 + face as u64) * stride;
                pass.set_bind_group(0, &bind_group, &[offset as u32]);
                pass.draw(0..3, 0..1);
            }
        }
        queue.submit([encoder.finish()]);
    }
}
