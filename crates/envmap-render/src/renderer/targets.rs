//! A picture's own render targets (the multisampled colour and the depth buffer) and the
//! two ways every pass of the renderer begins.

use super::config::DEPTH_FORMAT;

/// A picture's multisampled colour (where it has more than one sample) and depth.
pub struct Targets {
    /// Their size in pixels.
    pub size: (u32, u32),
    /// The multisampled colour target, resolved into the caller's view.
    pub msaa: Option<wgpu::TextureView>,
    /// The depth buffer.
    pub depth: wgpu::TextureView,
}

impl Targets {
    /// Depth, and (multisampled) a colour target of format `colour`, at `samples` samples.
    pub fn new(
        device: &wgpu::Device,
        size: (u32, u32),
        samples: u32,
        colour: Option<wgpu::TextureFormat>,
    ) -> Targets {
        let extent = wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 };
        let texture = |label, format| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        Targets {
            size,
            msaa: colour.filter(|_| samples > 1).map(|f| texture("msaa colour", f)),
            depth: texture("depth", DEPTH_FORMAT),
        }
    }
}

/// A 2D texture of one mip level and one sample.
pub fn one_sample_texture(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// A uniform buffer of `size` bytes that the queue writes.
pub fn uniform_buffer(device: &wgpu::Device, label: &str, size: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// A pass into `targets` (multisampled where they are), resolved into `target`, with their
/// depth buffer when `depth`; `label` names it in GPU tools and the browser bench's passes.
pub fn begin<'e>(
    label: &str,
    encoder: &'e mut wgpu::CommandEncoder,
    targets: &Targets,
    depth: bool,
    target: &wgpu::TextureView,
    clear: wgpu::Color,
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    let (color, resolve_target) = match &targets.msaa {
        Some(msaa) => (msaa, Some(target)),
        None => (target, None),
    };
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: color,
            depth_slice: None,
            resolve_target,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                // The multisampled image is only needed until it is resolved.
                store: if resolve_target.is_some() { wgpu::StoreOp::Discard } else { wgpu::StoreOp::Store },
            },
        })],
        depth_stencil_attachment: depth.then_some(wgpu::RenderPassDepthStencilAttachment {
            view: &targets.depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        timestamp_writes,
        ..Default::default()
    })
}

/// A pass straight into `target`, one sample a pixel and no depth.
pub fn begin_plain<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    clear: wgpu::Color,
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("envmap: one sample"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store },
        })],
        timestamp_writes,
        ..Default::default()
    })
}
