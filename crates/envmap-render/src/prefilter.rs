//! GGX prefiltering on the GPU (`shaders/prefilter.wgsl`): one render pass per face and
//! level, no compute, so it runs on WebGL2 too. The CPU twin is
//! `envmap_core::ibl::prefilter`; both use the same sample points.

use crate::passes::{
    FacePipelines, draw_face, sampler_entry, slot_entry, texture_entry, uniform_entry, uniform_slots,
};
use crate::uniforms::PrefilterUniforms;
use crate::{RenderError, shaders};
use envmap_core::ibl::{level_roughness, prefilter_samples};

/// Labels of the timed levels (timer labels are static).
const LEVEL_LABELS: [&str; 8] = [
    "prefilter level 0 (6 faces)",
    "prefilter level 1 (6 faces)",
    "prefilter level 2 (6 faces)",
    "prefilter level 3 (6 faces)",
    "prefilter level 4 (6 faces)",
    "prefilter level 5 (6 faces)",
    "prefilter level 6 (6 faces)",
    "prefilter level 7 (6 faces)",
];

/// The pipelines (one per texture format) and the fixed resources of prefiltering.
pub struct Prefilterer {
    layout: wgpu::BindGroupLayout,
    pipelines: FacePipelines,
    sampler: wgpu::Sampler,
    samples: wgpu::Buffer,
}

impl Prefilterer {
    /// Compile the prefilter shader and upload the sample points.
    pub fn new(device: &wgpu::Device) -> Result<Self, RenderError> {
        use wgpu::util::DeviceExt;
        let module = shaders::create_module(device, shaders::PREFILTER)?;
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("prefilter"),
            entries: &[
                uniform_entry(0, fragment, true, None),
                texture_entry(1, wgpu::TextureViewDimension::Cube),
                sampler_entry(2),
                uniform_entry(3, fragment, false, None),
            ],
        });
        let pipelines =
            FacePipelines::new(device, "prefilter", module, &layout, "vs_prefilter", "fs_prefilter");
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
        Ok(Prefilterer { layout, pipelines, sampler, samples })
    }

    /// Fill every level of `target` (a cube texture of `levels` mips, face size `base`)
    /// from `source` (a cube view with its whole mip chain, faces of `src_size`), and
    /// submit the work; with a `timer`, each level is timed.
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
        mut timer: Option<&mut crate::PassTimer>,
    ) {
        let blocks: Vec<PrefilterUniforms> = (0..levels)
            .flat_map(|level| {
                (0..6u32).map(move |face| PrefilterUniforms {
                    face,
                    size: (base >> level).max(1),
                    roughness: level_roughness(level, levels),
                    src_size: src_size as f32,
                })
            })
            .collect();
        let (uniforms, stride) = uniform_slots(device, queue, "prefilter uniforms", &blocks);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("prefilter"),
            layout: &self.layout,
            entries: &[
                slot_entry(0, &uniforms),
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(source) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&self.sampler) },
                wgpu::BindGroupEntry { binding: 3, resource: self.samples.as_entire_binding() },
            ],
        });
        let pipeline = self.pipelines.get(device, target.format());
        let mut encoder =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("prefilter") });
        for level in 0..levels {
            let label = LEVEL_LABELS.get(level as usize).copied().unwrap_or("prefilter, a further level");
            let first = timer.as_deref_mut().and_then(|t| t.start(&mut encoder, label));
            for face in 0..6u32 {
                let offset = (level as u64 * 6 + face as u64) * stride;
                draw_face(&mut encoder, "prefilter", target, level, face, pipeline, &bind_group, offset);
            }
            if let (Some(t), Some(first)) = (timer.as_deref_mut(), first) {
                t.end(&mut encoder, first);
            }
        }
        if let Some(t) = timer {
            t.resolve(&mut encoder);
        }
        queue.submit([encoder.finish()]);
    }
}
