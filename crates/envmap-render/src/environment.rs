//! The environment on the GPU: a cube texture with a full mip chain, and its sampler.
//!
//! LDR cube maps upload their 8-bit sRGB codes unchanged into `Rgba8UnormSrgb`, so the
//! GPU filters exactly the texels the CPU reference reads; HDR ones become `Rgba16Float`.
//! The mip chain is rendered on the GPU, one render pass per face and level
//! (`shaders/mipmap.wgsl`), which needs no compute shaders or storage textures and so
//! works on WebGL2. Where the format cannot be rendered to (half floats on some WebGL2
//! devices), the core's CPU chain, made the same way, is uploaded instead.

use crate::RenderError;
use crate::passes::{
    FacePipelines, draw_face, sampler_entry, slot_entry, texture_entry, uniform_entry, uniform_slots,
};
use crate::shaders;
use crate::uniforms::MipUniforms;
use envmap_core::CubeMap;
use envmap_core::cubemap::CubeTexels;

/// A cube map resident on the GPU.
pub struct GpuEnvironment {
    /// The cube texture.
    pub texture: wgpu::Texture,
    /// A `Cube` view of all its mips.
    pub view: wgpu::TextureView,
    /// Face size of level 0.
    pub size: u32,
    /// Mip levels.
    pub mip_levels: u32,
    /// `Rgba8UnormSrgb` or `Rgba16Float`.
    pub format: wgpu::TextureFormat,
    /// Where it came from.
    pub label: String,
    /// How the mips were made.
    pub mips_on_gpu: bool,
    /// The GGX-prefiltered chain: level `i` holds roughness `i / (levels − 1)`.
    pub prefiltered: wgpu::Texture,
    /// A `Cube` view of all of it.
    pub prefiltered_view: wgpu::TextureView,
    /// Levels in the prefiltered chain.
    pub prefilter_levels: u32,
    /// Wall time of the prefilter, GPU work included where the platform can wait for it.
    pub prefilter_ms: f64,
    /// Whether the GPU prefiltered (else the CPU did, where the format is not renderable).
    pub prefilter_on_gpu: bool,
    /// Irradiance coefficients for diffuse IBL ([`envmap_core::ibl::irradiance_coefficients`]).
    pub irradiance: [glam::Vec3; 9],
    /// A hash of the texels, for the renderer's cache.
    pub key: u64,
}

/// A content hash of a cube map (FNV-1a over its texels and size), so that the same
/// environment loaded again reuses its upload and prefilter.
pub fn content_key(cube: &CubeMap) -> u64 {
    let bytes: &[u8] = match cube.texels() {
        CubeTexels::Srgb8(d) => d,
        CubeTexels::LinearF32(d) => bytemuck::cast_slice(d),
    };
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ cube.size() as u64;
    for &b in bytes {
        h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

pub use envmap_core::cubemap::mip_count;

/// The texture format a cube map uploads to.
pub fn format_for(cube: &CubeMap) -> wgpu::TextureFormat {
    if cube.is_hdr() { wgpu::TextureFormat::Rgba16Float } else { wgpu::TextureFormat::Rgba8UnormSrgb }
}

/// The pipeline that renders one mip level of one face from the level above.
pub struct MipGenerator {
    layout: wgpu::BindGroupLayout,
    pipelines: FacePipelines,
    sampler: wgpu::Sampler,
}

impl MipGenerator {
    /// Compile the mip shader.
    pub fn new(device: &wgpu::Device) -> Result<Self, RenderError> {
        let module = shaders::create_module(device, shaders::MIPMAP)?;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("mipmap"),
            entries: &[
                uniform_entry(
                    0,
                    wgpu::ShaderStages::FRAGMENT,
                    true,
                    wgpu::BufferSize::new(std::mem::size_of::<MipUniforms>() as u64),
                ),
                texture_entry(1, wgpu::TextureViewDimension::Cube),
                sampler_entry(2),
            ],
        });
        let pipelines = FacePipelines::new(device, "mipmap", module, &layout, "vs_mip", "fs_mip");
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("mipmap source"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Nearest,
            ..Default::default()
        });
        Ok(MipGenerator { layout, pipelines, sampler })
    }

    /// Render levels 1.. of `texture` from level 0, in one command buffer.
    fn generate(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture, size: u32) {
        let levels = mip_count(size);
        if levels < 2 {
            return;
        }
        // One uniform slot per (level, face), selected by dynamic offset.
        let blocks: Vec<MipUniforms> = (1..levels)
            .flat_map(|level| {
                (0..6u32).map(move |face| MipUniforms { face, size: (size >> level).max(1), _pad: [0; 2] })
            })
            .collect();
        let (uniforms, stride) = uniform_slots(device, queue, "mipmap uniforms", &blocks);
        let pipeline = self.pipelines.get(device, texture.format());
        let mut encoder =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("mipmap") });
        for level in 1..levels {
            let src = texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("mipmap source"),
                dimension: Some(wgpu::TextureViewDimension::Cube),
                base_mip_level: level - 1,
                mip_level_count: Some(1),
                ..Default::default()
            });
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("mipmap"),
                layout: &self.layout,
                entries: &[
                    slot_entry(0, &uniforms),
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&src) },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&self.sampler),
                    },
                ],
            });
            for face in 0..6u32 {
                let offset = ((level as u64 - 1) * 6 + face as u64) * stride;
                draw_face(&mut encoder, "mipmap", texture, level, face, pipeline, &bind_group, offset);
            }
        }
        queue.submit([encoder.finish()]);
    }
}

impl GpuEnvironment {
    /// Upload `cube` and build its mip chain. Fails if a face is larger than the device
    /// allows.
    pub fn upload(
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mips: &mut MipGenerator,
        prefilterer: &mut crate::prefilter::Prefilterer,
        cube: &CubeMap,
    ) -> Result<GpuEnvironment, RenderError> {
        let max = device.limits().max_texture_dimension_2d;
        let size = cube.size();
        if size > max {
            return Err(RenderError::EnvironmentTooLarge { label: cube.label().to_string(), size, max });
        }
        let format = format_for(cube);
        let mip_levels = mip_count(size);
        let renderable = adapter
            .get_texture_format_features(format)
            .allowed_usages
            .contains(wgpu::TextureUsages::RENDER_ATTACHMENT);
        // COPY_SRC lets tests read levels back.
        let mut usage = wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_DST
            | wgpu::TextureUsages::COPY_SRC;
        if renderable {
            usage |= wgpu::TextureUsages::RENDER_ATTACHMENT;
        }
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(cube.label()),
            size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 6 },
            mip_level_count: mip_levels,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        });
        if renderable {
            let (bytes, texel_size) = level_bytes(cube, 0);
            write_level(queue, &texture, 0, size, texel_size, &bytes);
            mips.generate(device, queue, &texture, size);
        } else {
            // The core's chain is made the way mipmap.wgsl makes it.
            for level in 0..mip_levels {
                let (bytes, texel_size) = level_bytes(cube, level);
                write_level(
                    queue,
                    &texture,
                    level,
                    envmap_core::cubemap::mip_size(size, level),
                    texel_size,
                    &bytes,
                );
            }
        }
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("environment"),
            dimension: Some(wgpu::TextureViewDimension::Cube),
            ..Default::default()
        });
        // The GGX-prefiltered chain, timed.
        let start = web_time::Instant::now();
        let levels = envmap_core::ibl::prefilter_levels(size);
        let base = envmap_core::ibl::prefilter_base(size);
        let prefiltered = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("prefiltered environment"),
            size: wgpu::Extent3d { width: base, height: base, depth_or_array_layers: 6 },
            mip_level_count: levels,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        });
        if renderable {
            prefilterer.run(device, queue, &view, &prefiltered, size, base, levels);
            // Wait for the GPU, so that the time reported is the work's (a no-op on the web).
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
        } else {
            // The core's chain, made the same way.
            for (i, level) in cube.prefiltered().iter().enumerate() {
                let (bytes, texel) = level_bytes(level, 0);
                write_level(queue, &prefiltered, i as u32, level.size(), texel, &bytes);
            }
        }
        let prefilter_ms = start.elapsed().as_secs_f64() * 1e3;
        let prefiltered_view = prefiltered.create_view(&wgpu::TextureViewDescriptor {
            label: Some("prefiltered environment"),
            dimension: Some(wgpu::TextureViewDimension::Cube),
            ..Default::default()
        });
        Ok(GpuEnvironment {
            texture,
            view,
            size,
            mip_levels,
            format,
            label: cube.label().to_string(),
            mips_on_gpu: renderable,
            prefiltered,
            prefiltered_view,
            prefilter_levels: levels,
            prefilter_ms,
            prefilter_on_gpu: renderable,
            irradiance: envmap_core::ibl::irradiance_coefficients(cube.sh9()),
            key: content_key(cube),
        })
    }
}

/// Mip `level` of `cube` as upload bytes, and bytes a texel.
fn level_bytes(cube: &CubeMap, level: u32) -> (Vec<u8>, u32) {
    match cube.mip_texels(level) {
        CubeTexels::Srgb8(d) => (d.clone(), 4),
        CubeTexels::LinearF32(d) => (f32_to_f16_bytes(d), 8),
    }
}

fn f32_to_f16_bytes(d: &[f32]) -> Vec<u8> {
    // Clamp to the largest finite half so that a very bright sun does not become +inf.
    let h: Vec<half::f16> = d.iter().map(|&v| half::f16::from_f32(v.clamp(-65504.0, 65504.0))).collect();
    bytemuck::cast_slice(&h).to_vec()
}

fn write_level(
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    level: u32,
    size: u32,
    texel: u32,
    bytes: &[u8],
) {
    queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: level,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(size * texel),
            rows_per_image: Some(size),
        },
        wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 6 },
    );
}
