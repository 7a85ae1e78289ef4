//! What a renderer draws into: its configuration, and the formats of its own targets.

use super::plan::Resolve;

/// Depth format: supported everywhere, WebGL2 included.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// What the renderer draws into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RendererConfig {
    /// Format of the views passed to [`Renderer::encode`].
    pub target_format: wgpu::TextureFormat,
    /// MSAA samples: 4, or 1 for none. Lowered to 1 when the format cannot do 4.
    pub sample_count: u32,
    /// The layered frame's object layer. The browser build picks [`LayerFormat::Samples`]
    /// on WebGPU and [`LayerFormat::HalfFloat`] on WebGL2 (faster on SwiftShader); native
    /// frames keep the target's format, which gives one pass's picture.
    pub layers: LayerFormat,
}

/// What a layered frame's multisampled object layer is, and where it is resolved. Every
/// kind averages the samples in linear light; a kind the adapter cannot draw falls back
/// to [`LayerFormat::Target`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LayerFormat {
    /// The target's own format: a layer of the frame's size resolved in the composite's
    /// shader, the same samples one pass draws; on GL, the object's rectangle alone,
    /// resolved by the pass.
    #[default]
    Target,
    /// Half float (linear), resolved by the pass.
    HalfFloat,
    /// Plain 8-bit samples that the object's shader sRGB-encodes, resolved in the
    /// composite's shader (for an sRGB target; a multisampled texture bound to a shader,
    /// which WebGL2 cannot do).
    Samples,
}

impl Default for RendererConfig {
    fn default() -> Self {
        RendererConfig {
            target_format: wgpu::TextureFormat::Rgba8UnormSrgb,
            sample_count: 4,
            layers: LayerFormat::Target,
        }
    }
}

/// The format of a dynamic cube map: linear HDR, renderable on every backend that can
/// render to half floats.
pub const CAPTURE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The format of a layer resolved in the composite's shader: plain 8-bit, its samples
/// sRGB-encoded by the object's shader, so they hold what an sRGB target would.
pub(crate) const SAMPLES_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The format of a half-float layer (linear, resolved by the pass).
pub(crate) const HALF_FLOAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The layer `asked` for, where `adapter` can draw it for targets of `format` at
/// `samples`, else the target's format: its colour format, and where it is resolved.
pub(crate) fn layer_setup(
    adapter: &wgpu::Adapter,
    asked: LayerFormat,
    format: wgpu::TextureFormat,
    samples: u32,
) -> (wgpu::TextureFormat, Resolve) {
    let flags = |f| adapter.get_texture_format_features(f).flags;
    // GLSL ES 3.00 (WebGL2, and wgpu's GL backend) cannot bind a multisampled texture.
    let shader_reads_samples = adapter.get_info().backend != wgpu::Backend::Gl;
    match asked {
        LayerFormat::Samples
            if shader_reads_samples
                && format.is_srgb()
                && flags(SAMPLES_FORMAT).sample_count_supported(samples) =>
        {
            (SAMPLES_FORMAT, Resolve::ShaderDecoding)
        }
        LayerFormat::HalfFloat
            if flags(HALF_FLOAT).sample_count_supported(samples)
                && flags(HALF_FLOAT).contains(wgpu::TextureFormatFeatureFlags::MULTISAMPLE_RESOLVE) =>
        {
            (HALF_FLOAT, Resolve::Pass)
        }
        _ if shader_reads_samples => (format, Resolve::Shader),
        _ => (format, Resolve::Pass),
    }
}

/// Whether `info` names a software rasterizer: lavapipe and llvmpipe say so; the
/// browser's SwiftShader is named.
pub(crate) fn is_software(info: &wgpu::AdapterInfo) -> bool {
    let name = info.name.to_lowercase();
    info.device_type == wgpu::DeviceType::Cpu
        || ["swiftshader", "llvmpipe", "lavapipe", "softpipe"].iter().any(|s| name.contains(s))
}
