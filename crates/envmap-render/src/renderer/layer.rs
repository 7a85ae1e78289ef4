//! The layered frame's object layer and its composite (the frame plan's Layers step).
//!
//! With multisampling, a frame whose object covers a small part of the picture draws the
//! sky at one sample (one smooth full-screen triangle needs no antialiasing) and only the
//! object multisampled, in a layer of its own cleared to transparent black, then lays
//! that over the sky with premultiplied alpha: `shaders/layer.wgsl` reads it for the
//! composite here and for the layer laid over the sky in a caller's pass
//! ([`super::direct`]). Where shaders can read a multisampled texture (not GL), the layer
//! is the frame's size, drawn with the frame's own projection and scissored to the
//! rectangle, and the composite averages its samples: the same samples one pass draws.
//! Where the pass must resolve (GL, half-float layers), the layer is the rectangle alone,
//! drawn through the projection moved onto it (docs/design.md gives the measured cost of
//! each and what rounds differently).

use super::plan::{LayerPlan, Resolve};
use super::targets::{Targets, begin, uniform_buffer};
use crate::passes::{texture_entry, uniform_entry};
use crate::uniforms::LayerMapUniforms;
use crate::{RenderError, shaders};

/// A picture's layer: its targets, the texture its pass writes, and the group the
/// composite and the layer over the sky read it through.
pub struct Layer {
    // With the resolve in the pass: the multisampled colour and depth; with the resolve
    // in the composite's shader, the depth alone (the colour is `written`).
    targets: Targets,
    // What the object's pass leaves: the one-sample texture it resolves into, or the
    // multisampled texture itself, which the composite resolves.
    written: wgpu::TextureView,
    group: wgpu::BindGroup,
    map: wgpu::Buffer,
}

impl Layer {
    /// Its size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.targets.size
    }

    /// The group that reads it (group 1 of the composite's and the layer-over-sky's
    /// pipelines).
    pub fn group(&self) -> &wgpu::BindGroup {
        &self.group
    }
}

/// What every layer of a renderer shares: its format, where it is resolved, the layout it
/// is read through, and the composite's pipeline.
pub struct Compositor {
    /// The layer group's layout.
    pub layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    /// Where the layer's samples are averaged.
    pub resolve: Resolve,
    /// The layer's colour format.
    pub format: wgpu::TextureFormat,
    samples: u32,
}

impl Compositor {
    /// The composite into targets of `format` of a layer of `layer` format at `samples`,
    /// resolved as `resolve` says and read through `layout` ([`layout`]); `env_layout` is
    /// the sky's group, bound beside it.
    pub fn new(
        device: &wgpu::Device,
        (format, samples): (wgpu::TextureFormat, u32),
        (layer, resolve, layout): (wgpu::TextureFormat, Resolve, wgpu::BindGroupLayout),
        env_layout: &wgpu::BindGroupLayout,
    ) -> Result<Self, RenderError> {
        let module = shaders::create_module(device, shaders::COMPOSITE)?;
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("composite"),
            bind_group_layouts: &[Some(env_layout), Some(&layout)],
            immediate_size: 0,
        });
        let constants = layer_constants(resolve, samples);
        let fragment = if resolve.frame_sized() { "fs_composite_samples" } else { "fs_composite" };
        let target = wgpu::ColorTargetState {
            format,
            blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        };
        let pipeline = crate::passes::fullscreen_pipeline_with(
            device,
            "composite",
            (&pipeline_layout, &module),
            ("vs_composite", fragment),
            target,
            &constants,
        );
        Ok(Compositor { layout, pipeline, resolve, format: layer, samples })
    }

    /// A layer of `size` pixels.
    pub fn layer(&self, device: &wgpu::Device, size: (u32, u32)) -> Layer {
        let resolved = self.resolve == Resolve::Pass;
        let written = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("object layer"),
                size: wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: if resolved { 1 } else { self.samples },
                dimension: wgpu::TextureDimension::D2,
                format: self.format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            })
            .create_view(&Default::default());
        let map = uniform_buffer(device, "layer map", std::mem::size_of::<LayerMapUniforms>());
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("object layer"),
            layout: &self.layout,
            entries: &[
                // As `layout` lays it out: resolved at 0, samples at 1.
                wgpu::BindGroupEntry {
                    binding: if resolved { 0 } else { 1 },
                    resource: wgpu::BindingResource::TextureView(&written),
                },
                wgpu::BindGroupEntry { binding: 2, resource: map.as_entire_binding() },
            ],
        });
        let colour = resolved.then_some(self.format);
        let targets = Targets::new(device, size, self.samples, colour);
        Layer { targets, written, group, map }
    }

    /// Point `layer` at the frame's pixels as `plan` lays it, in a frame of `size`.
    pub fn map(&self, queue: &wgpu::Queue, layer: &Layer, plan: &LayerPlan, size: (u32, u32)) {
        let [x, y, _, _] = plan.rect;
        let origin = if plan.resolve.frame_sized() { [0.0; 2] } else { [x as f32, y as f32] };
        let u = LayerMapUniforms { origin, size: [size.0 as f32, size.1 as f32] };
        queue.write_buffer(&layer.map, 0, bytemuck::bytes_of(&u));
    }

    /// Begin the object's pass into `layer`, with a depth buffer when `depth`, limited to
    /// the object's rectangle `rect`.
    pub fn begin<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        layer: &Layer,
        (depth, rect): (bool, [u32; 4]),
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) -> wgpu::RenderPass<'e> {
        let clear = wgpu::Color::TRANSPARENT;
        let mut pass =
            begin("envmap: object layer", encoder, &layer.targets, depth, &layer.written, clear, timestamps);
        if self.resolve.frame_sized() {
            pass.set_scissor_rect(rect[0], rect[1], rect[2], rect[3]);
        }
        pass
    }

    /// Lay `layer` over the sky in `pass` (the frame's own target), within `rect`; the
    /// sky's `env_group` is bound beside it.
    pub fn composite(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        env_group: &wgpu::BindGroup,
        layer: &Layer,
        rect: [u32; 4],
    ) {
        pass.set_scissor_rect(rect[0], rect[1], rect[2], rect[3]);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, env_group, &[]);
        pass.set_bind_group(1, &layer.group, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// The layout a layer resolved as `resolve` says is read through (`layer.wgsl`'s group
/// 1): its texture, resolved (binding 0) or its samples (binding 1), and its map (2).
pub fn layout(device: &wgpu::Device, resolve: Resolve) -> wgpu::BindGroupLayout {
    let texture = if resolve == Resolve::Pass {
        texture_entry(0, wgpu::TextureViewDimension::D2)
    } else {
        wgpu::BindGroupLayoutEntry {
            binding: 1,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: true,
            },
            count: None,
        }
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("object layer"),
        entries: &[texture, uniform_entry(2, wgpu::ShaderStages::FRAGMENT, false, None)],
    })
}

/// The pipeline constants of `layer.wgsl` for a layer resolved as `resolve` says, of
/// `samples` samples a pixel.
pub fn layer_constants(resolve: Resolve, samples: u32) -> [(&'static str, f64); 2] {
    [
        ("DECODE_SAMPLES", (resolve == Resolve::ShaderDecoding) as u32 as f64),
        ("LAYER_SAMPLES", samples as f64),
    ]
}
