//! Drawing a rendered frame into someone else's render pass (`shaders/blit.wgsl`).
//!
//! The viewer renders each 3D view into its own texture with [`crate::Renderer`], then
//! blits that texture into egui's render pass inside the paint callback. Everything
//! stays on the GPU, on the one device egui and envmap share.

use crate::{RenderError, shaders, uniforms::BlitUniforms};
use wgpu::util::DeviceExt;

/// A pipeline that copies a texture to the current viewport of a render pass.
pub struct Blitter {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    uniforms: wgpu::Buffer,
}

impl Blitter {
    /// A blitter drawing into targets of `format` (sample count 1).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Result<Self, RenderError> {
        let module = shaders::create_module(device, shaders::BLIT)?;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit"),
            entries: &[
                crate::passes::uniform_entry(0, wgpu::ShaderStages::FRAGMENT, false, None),
                crate::passes::texture_entry(1, wgpu::TextureViewDimension::D2),
                crate::passes::sampler_entry(2),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blit"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = crate::passes::fullscreen_pipeline(
            device,
            "blit",
            &pipeline_layout,
            &module,
            ("vs_blit", "fs_blit"),
            format.into(),
        );
        // The source has exactly the viewport's size: nearest is an exact copy.
        let sampler =
            device.create_sampler(&wgpu::SamplerDescriptor { label: Some("blit"), ..Default::default() });
        let u = BlitUniforms { encode_srgb: !format.is_srgb() as u32, _pad: [0; 3] };
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("blit uniforms"),
            contents: bytemuck::bytes_of(&u),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        Ok(Blitter { pipeline, layout, sampler, uniforms })
    }

    /// A bind group that blits from `source`.
    pub fn bind(&self, device: &wgpu::Device, source: &wgpu::TextureView) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blit"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.uniforms.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(source) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&self.sampler) },
            ],
        })
    }

    /// Draw the source of `bind_group` over the pass's current viewport.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, bind_group: &wgpu::BindGroup) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
