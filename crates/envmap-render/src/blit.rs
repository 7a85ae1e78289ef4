//! Drawing a rendered frame into someone else's render pass (`shaders/blit.wgsl`).
//!
//! The viewer renders each 3D view into its own texture with [`crate::Renderer`], then
//! blits that texture into egui's render pass inside the paint callback. Everything
//! stays on the GPU, on the one device egui and envmap share.
//!
//! egui's framebuffer is not sRGB, so the blit would decode each sRGB texel and encode it
//! again; where the device can view an sRGB texture as its plain format (not GL), the
//! source is read through that view instead and its codes copied as they are: the same
//! picture, and in the browser's SwiftShader the blit took 13 ms of a 35 ms empty frame.

use crate::{RenderError, shaders, uniforms::BlitUniforms};
use wgpu::util::DeviceExt;

/// A pipeline that copies a texture to the current viewport of a render pass.
pub struct Blitter {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    linear: wgpu::Sampler,
    uniforms: wgpu::Buffer,
    raw: bool,
}

impl Blitter {
    /// A blitter drawing sRGB sources into targets of `format` (sample count 1). With
    /// `raw` (see [`Blitter::raw_for`]), sources are bound through their plain view
    /// ([`Blitter::source_view`]) and copied code for code.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, raw: bool) -> Result<Self, RenderError> {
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
        // A source smaller than the viewport (the viewer's resolution scale) is filtered up.
        let linear = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("blit, scaled up"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let raw = raw && !format.is_srgb();
        let u = BlitUniforms { encode_srgb: (!format.is_srgb() && !raw) as u32, _pad: [0; 3] };
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("blit uniforms"),
            contents: bytemuck::bytes_of(&u),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        Ok(Blitter { pipeline, layout, sampler, linear, uniforms, raw })
    }

    /// Whether sources may be copied code for code into targets of `format` on `adapter`:
    /// the target is not sRGB, and the device can view a texture in another format.
    pub fn raw_for(adapter: &wgpu::Adapter, format: wgpu::TextureFormat) -> bool {
        !format.is_srgb()
            && adapter.get_downlevel_capabilities().flags.contains(wgpu::DownlevelFlags::VIEW_FORMATS)
    }

    /// The formats a source texture of `format` must allow views in (for
    /// `TextureDescriptor::view_formats`).
    pub fn view_formats(&self, format: wgpu::TextureFormat) -> Vec<wgpu::TextureFormat> {
        if self.raw { vec![format.remove_srgb_suffix()] } else { Vec::new() }
    }

    /// The view of `texture` to bind: its plain format's when copying codes.
    pub fn source_view(&self, texture: &wgpu::Texture) -> wgpu::TextureView {
        let format = self.raw.then(|| texture.format().remove_srgb_suffix());
        texture.create_view(&wgpu::TextureViewDescriptor { format, ..Default::default() })
    }

    /// A bind group that blits from `source`, of the viewport's size.
    pub fn bind(&self, device: &wgpu::Device, source: &wgpu::TextureView) -> wgpu::BindGroup {
        self.bind_filtered(device, source, false)
    }

    /// A bind group that blits from `source`; with `scaled`, a source smaller than the
    /// viewport, filtered up bilinearly (else read nearest, an exact copy).
    pub fn bind_filtered(
        &self,
        device: &wgpu::Device,
        source: &wgpu::TextureView,
        scaled: bool,
    ) -> wgpu::BindGroup {
        let sampler = if scaled { &self.linear } else { &self.sampler };
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blit"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.uniforms.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(source) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(sampler) },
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
