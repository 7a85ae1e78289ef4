//! Pieces the renderer's passes share: bind-group-layout entries, and what mip generation
//! and GGX prefiltering both do. Those two draw a full-screen triangle into one face of one
//! level of a cube texture, once for each (level, face). Each pass gets a 16-byte uniform
//! block, chosen by dynamic offset, and each target format gets its own pipeline.

/// A uniform buffer at `binding`, visible to `visibility`.
pub fn uniform_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    dynamic: bool,
    min_binding_size: Option<wgpu::BufferSize>,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size,
        },
        count: None,
    }
}

/// A filterable float texture of `dimension` at `binding`, for the fragment stage.
pub fn texture_entry(binding: u32, dimension: wgpu::TextureViewDimension) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: true },
            view_dimension: dimension,
            multisampled: false,
        },
        count: None,
    }
}

/// A filtering sampler at `binding`, for the fragment stage.
pub fn sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

/// One pipeline for each target format, made on first use: full-screen triangle passes with
/// no depth and no multisampling.
pub struct FacePipelines {
    label: &'static str,
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    vertex: &'static str,
    fragment: &'static str,
    pipelines: Vec<(wgpu::TextureFormat, wgpu::RenderPipeline)>,
}

impl FacePipelines {
    /// Pipelines made from `module`'s `vertex` and `fragment` entry points, bound to `bind_layout`.
    pub fn new(
        device: &wgpu::Device,
        label: &'static str,
        module: wgpu::ShaderModule,
        bind_layout: &wgpu::BindGroupLayout,
        vertex: &'static str,
        fragment: &'static str,
    ) -> Self {
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(bind_layout)],
            immediate_size: 0,
        });
        FacePipelines { label, module, layout, vertex, fragment, pipelines: Vec::new() }
    }

    /// The pipeline that renders into `format`.
    pub fn get(&mut self, device: &wgpu::Device, format: wgpu::TextureFormat) -> &wgpu::RenderPipeline {
        let i = match self.pipelines.iter().position(|(f, _)| *f == format) {
            Some(i) => i,
            None => {
                let entry = (self.vertex, self.fragment);
                let pipeline =
                    fullscreen_pipeline(device, self.label, &self.layout, &self.module, entry, format.into());
                self.pipelines.push((format, pipeline));
                self.pipelines.len() - 1
            }
        };
        &self.pipelines[i].1
    }
}

/// A pipeline drawing the full-screen triangle (`shaders/fullscreen.wgsl`) with `module`'s
/// `(vertex, fragment)` entry points into `target` (a format, `.into()`, or one that
/// blends): no vertex buffers, no depth, no multisampling. The mip, prefilter, blit and
/// composite passes are all made by it.
pub fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry_points: (&str, &str),
    target: wgpu::ColorTargetState,
) -> wgpu::RenderPipeline {
    fullscreen_pipeline_with(device, label, (layout, module), entry_points, target, &[])
}

/// [`fullscreen_pipeline`], its fragment stage specialised by pipeline `constants`.
pub fn fullscreen_pipeline_with(
    device: &wgpu::Device,
    label: &str,
    (layout, module): (&wgpu::PipelineLayout, &wgpu::ShaderModule),
    (vertex, fragment): (&str, &str),
    target: wgpu::ColorTargetState,
    constants: &[(&str, f64)],
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vertex),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fragment),
            compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
            targets: &[Some(target)],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Size of each pass's uniform block.
pub const SLOT_BYTES: u64 = 16;

/// A uniform buffer holding `blocks`, one for each pass, at the device's dynamic-offset
/// alignment. Returns the buffer and the stride between blocks.
pub fn uniform_slots<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    blocks: &[T],
) -> (wgpu::Buffer, u64) {
    assert_eq!(std::mem::size_of::<T>() as u64, SLOT_BYTES, "a pass's uniform block is 16 bytes");
    let stride = (device.limits().min_uniform_buffer_offset_alignment as u64).max(SLOT_BYTES);
    let size = (blocks.len() as u64 * stride).max(stride);
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut data = vec![0u8; size as usize];
    for (i, block) in blocks.iter().enumerate() {
        let at = i * stride as usize;
        data[at..at + SLOT_BYTES as usize].copy_from_slice(bytemuck::bytes_of(block));
    }
    queue.write_buffer(&buffer, 0, &data);
    (buffer, stride)
}

/// The bind-group entry at `binding` for a buffer made by [`uniform_slots`]: one block's
/// window, which the dynamic offset moves.
pub fn slot_entry(binding: u32, buffer: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry {
        binding,
        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer,
            offset: 0,
            size: wgpu::BufferSize::new(SLOT_BYTES),
        }),
    }
}

/// Record one pass: clear face `face` of mip `level` of `target`, then draw the full-screen
/// triangle with `pipeline` and `bind_group` at dynamic `offset`.
#[allow(clippy::too_many_arguments)]
pub fn draw_face(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    target: &wgpu::Texture,
    level: u32,
    face: u32,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
    offset: u64,
) {
    let view = target.create_view(&wgpu::TextureViewDescriptor {
        label: Some(label),
        dimension: Some(wgpu::TextureViewDimension::D2),
        base_mip_level: level,
        mip_level_count: Some(1),
        base_array_layer: face,
        array_layer_count: Some(1),
        ..Default::default()
    });
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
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
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind_group, &[offset as u32]);
    pass.draw(0..3, 0..1);
}
