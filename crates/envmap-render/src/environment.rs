//! The environment on the GPU: a cube texture with a full mip chain, and its sampler.
//!
//! LDR cube maps upload their 8-bit sRGB codes unchanged into `Rgba8UnormSrgb`, so the
//! GPU filters exactly the texels the CPU reference reads; HDR ones become `Rgba16Float`.
//! The mip chain is rendered on the GPU, one render pass per face and level
//! (`shaders/mipmap.wgsl`), which needs no compute shaders or storage textures and so
//! works on WebGL2. Where the format cannot be rendered to (half floats on some WebGL2
//! devices), the core's CPU chain, made the same way, is uploaded instead.
//!
//! The upload takes a [`PreparedEnvironment`] and nothing else: the GGX-prefiltered chain
//! is made on the GPU only when a rough surface first needs it
//! ([`GpuEnvironment::prefilter_on_gpu`]), and its time is reported by a submitted-work
//! callback rather than by waiting, so a window keeps drawing meanwhile. What only the
//! CPU makes (the harmonics; the chains where the format is not renderable) is prepared
//! off the UI thread and handed over later ([`GpuEnvironment::take_parts`]).

use crate::RenderError;
use crate::passes::{
    FacePipelines, draw_face, sampler_entry, slot_entry, texture_entry, uniform_entry, uniform_slots,
};
use crate::shaders;
use crate::uniforms::MipUniforms;
use envmap_core::cubemap::{CubeTexels, mip_size};
use envmap_core::ibl::{Needs, PreparedEnvironment, prefilter_base, prefilter_levels};
use envmap_core::{CubeMap, Scene};
use std::sync::{Arc, Mutex};

/// The GGX-prefiltered chain on the GPU.
pub struct GpuPrefiltered {
    /// The cube texture: level `i` holds roughness `i / (levels − 1)`.
    pub texture: wgpu::Texture,
    /// A `Cube` view of all of it.
    pub view: wgpu::TextureView,
    /// Levels in the chain.
    pub levels: u32,
    /// Whether the GPU prefiltered (else the CPU did, where the format is not renderable).
    pub on_gpu: bool,
    /// Milliseconds from submitting the work to the GPU reporting it done (or the CPU's
    /// time); `None` until then. Set by a submitted-work callback, so nobody waits for it.
    timing: Arc<Mutex<Option<f64>>>,
}

impl GpuPrefiltered {
    /// How long the prefilter took, once the GPU has finished it.
    pub fn ms(&self) -> Option<f64> {
        self.timing.lock().ok().and_then(|t| *t)
    }
}

/// A cube map resident on the GPU, with what was made from it so far.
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
    /// How the mips were made (else uploaded from the CPU's chain).
    pub mips_on_gpu: bool,
    /// The GGX-prefiltered chain, made when a rough surface first needs it.
    pub prefiltered: Option<GpuPrefiltered>,
    /// Irradiance coefficients for diffuse IBL
    /// ([`envmap_core::ibl::irradiance_coefficients`]), once the CPU has projected them.
    pub irradiance: Option<[glam::Vec3; 9]>,
    /// The prepared environment's key ([`PreparedEnvironment::key`]), for the cache.
    pub key: u64,
    usage: wgpu::TextureUsages,
}

pub use envmap_core::cubemap::mip_count;

/// The texture format a cube map uploads to.
pub fn format_for(cube: &CubeMap) -> wgpu::TextureFormat {
    format_for_hdr(cube.is_hdr())
}

fn format_for_hdr(hdr: bool) -> wgpu::TextureFormat {
    if hdr { wgpu::TextureFormat::Rgba16Float } else { wgpu::TextureFormat::Rgba8UnormSrgb }
}

/// Whether the GPU can render into cube textures of an environment's format (so make its
/// mips and its GGX prefilter itself).
pub fn renderable(adapter: &wgpu::Adapter, hdr: bool) -> bool {
    adapter
        .get_texture_format_features(format_for_hdr(hdr))
        .allowed_usages
        .contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
}

/// What the CPU must prepare of an environment (HDR or not) for this adapter to draw
/// `scene`: the harmonics for diffuse light always (only the CPU projects them), and the
/// mip and prefiltered chains only where the GPU cannot render to the format.
pub fn cpu_needs(adapter: &wgpu::Adapter, scene: &Scene, hdr: bool) -> Needs {
    Renderable::of(adapter).cpu_needs(scene, hdr)
}

/// [`renderable`] for both formats, asked of the adapter once: a caller that needs it
/// every frame keeps this (in the browser each question crosses into JavaScript and
/// converts the adapter's whole feature list).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Renderable {
    ldr: bool,
    hdr: bool,
}

impl Renderable {
    /// Ask `adapter`.
    pub fn of(adapter: &wgpu::Adapter) -> Self {
        Renderable { ldr: renderable(adapter, false), hdr: renderable(adapter, true) }
    }

    /// [`renderable`] without asking the adapter again.
    pub fn renders(self, hdr: bool) -> bool {
        if hdr { self.hdr } else { self.ldr }
    }

    /// [`cpu_needs`] without asking the adapter again.
    pub fn cpu_needs(self, scene: &Scene, hdr: bool) -> Needs {
        let fallback = !self.renders(hdr);
        Needs { mips: fallback, prefiltered: fallback && scene.glossy(), sh9: scene.diffuse_from_sh() }
    }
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

    /// Render levels 1.. of `texture` from level 0, in one command buffer; with a
    /// `timer`, the whole chain is timed as one span on the encoder.
    pub(crate) fn generate(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        texture: &wgpu::Texture,
        size: u32,
        timer: Option<&mut crate::PassTimer>,
    ) {
        self.generate_faces(device, queue, texture, size, &[0, 1, 2, 3, 4, 5], timer);
    }

    /// [`MipGenerator::generate`] for some faces only: each level of a face is made from
    /// that face's level above alone (a texel's centre is the corner of four texels of
    /// the same face), so a dynamic cube updated a face at a time rebuilds just its chain.
    pub(crate) fn generate_faces(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        texture: &wgpu::Texture,
        size: u32,
        faces: &[u32],
        mut timer: Option<&mut crate::PassTimer>,
    ) {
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
        let first = timer.as_deref_mut().and_then(|t| t.start(&mut encoder, "mip chain, every level"));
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
            for &face in faces {
                let offset = ((level as u64 - 1) * 6 + face as u64) * stride;
                draw_face(&mut encoder, "mipmap", texture, level, face, pipeline, &bind_group, offset);
            }
        }
        if let (Some(t), Some(first)) = (timer, first) {
            t.end(&mut encoder, first);
            t.resolve(&mut encoder);
        }
        queue.submit([encoder.finish()]);
    }
}

impl GpuEnvironment {
    /// Upload `env`'s cube and build its mip chain (on the GPU where the format is
    /// renderable, else from the prepared CPU chain). Nothing waits for the GPU. Fails if
    /// a face is larger than the device allows, or if the CPU chain is needed and missing.
    pub fn upload(
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mips: &mut MipGenerator,
        env: &PreparedEnvironment,
    ) -> Result<GpuEnvironment, RenderError> {
        let cube = env.cube();
        let max = device.limits().max_texture_dimension_2d;
        let size = cube.size();
        if size > max {
            return Err(RenderError::EnvironmentTooLarge { label: cube.label().to_string(), size, max });
        }
        let format = format_for(cube);
        let mip_levels = mip_count(size);
        let renderable = renderable(adapter, cube.is_hdr());
        // COPY_SRC lets tests read levels back.
        let mut usage = wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_DST
            | wgpu::TextureUsages::COPY_SRC;
        if renderable {
            usage |= wgpu::TextureUsages::RENDER_ATTACHMENT;
        }
        let chain = match (renderable, env.mips()) {
            (true, _) => None,
            (false, Some(chain)) => Some(chain),
            (false, None) => return Err(RenderError::NotPreparedPart("the CPU mip chain")),
        };
        let (texture, view) = cube_texture(device, cube.label(), (size, mip_levels), format, usage);
        match chain {
            None => {
                write_level(queue, &texture, 0, size, cube.texels());
                mips.generate(device, queue, &texture, size, None);
            }
            Some(chain) => {
                // The core's chain is made the way mipmap.wgsl makes it.
                for level in 0..mip_levels {
                    write_level(queue, &texture, level, mip_size(size, level), chain.texels(level));
                }
            }
        }
        let mut gpu = GpuEnvironment {
            texture,
            view,
            size,
            mip_levels,
            format,
            label: cube.label().to_string(),
            mips_on_gpu: renderable,
            prefiltered: None,
            irradiance: None,
            key: env.key(),
            usage,
        };
        gpu.take_parts(device, queue, env);
        Ok(gpu)
    }

    /// Take what `env` (the same environment) has prepared since: the irradiance, and a
    /// CPU-prefiltered chain where the GPU cannot make its own.
    pub fn take_parts(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, env: &PreparedEnvironment) {
        debug_assert_eq!(env.key(), self.key, "parts of another environment");
        if self.irradiance.is_none() {
            self.irradiance = env.irradiance();
        }
        if let (None, false, Some(levels)) = (&self.prefiltered, self.mips_on_gpu, env.prefiltered()) {
            let p = self.create_prefiltered(device, false);
            for (i, level) in levels.iter().enumerate() {
                write_level(queue, &p.texture, i as u32, level.size(), level.texels());
            }
            if let Ok(mut t) = p.timing.lock() {
                *t = env.prefilter_ms();
            }
            self.prefiltered = Some(p);
        }
    }

    /// Whether the GPU can make the prefiltered chain itself.
    pub fn can_prefilter_on_gpu(&self) -> bool {
        self.mips_on_gpu
    }

    /// Make the GGX-prefiltered chain on the GPU and submit the work, without waiting:
    /// its time arrives through a submitted-work callback ([`GpuPrefiltered::ms`]). Does
    /// nothing if there is one, or if the GPU cannot render to the format (the CPU's chain
    /// comes through [`GpuEnvironment::take_parts`] then).
    pub fn prefilter_on_gpu(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prefilterer: &mut crate::prefilter::Prefilterer,
    ) {
        if self.prefiltered.is_some() || !self.mips_on_gpu {
            return;
        }
        let p = self.create_prefiltered(device, true);
        let start = web_time::Instant::now();
        prefilterer.run(device, queue, &self.view, &p.texture, self.size, p.texture.width(), p.levels, None);
        let timing = p.timing.clone();
        queue.on_submitted_work_done(move || {
            if let Ok(mut t) = timing.lock() {
                *t = Some(start.elapsed().as_secs_f64() * 1e3);
            }
        });
        self.prefiltered = Some(p);
    }

    fn create_prefiltered(&self, device: &wgpu::Device, on_gpu: bool) -> GpuPrefiltered {
        let levels = prefilter_levels(self.size);
        let base = prefilter_base(self.size);
        let (texture, view) =
            cube_texture(device, "prefiltered environment", (base, levels), self.format, self.usage);
        GpuPrefiltered { texture, view, levels, on_gpu, timing: Arc::new(Mutex::new(None)) }
    }
}

/// A cube texture of `levels` mip levels with faces of `size`², and the cube view of it
/// every level: the environment, its prefiltered chain, a dynamic cube and its chain.
pub(crate) fn cube_texture(
    device: &wgpu::Device,
    label: &str,
    (size, levels): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 6 },
        mip_level_count: levels,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some(label),
        dimension: Some(wgpu::TextureViewDimension::Cube),
        ..Default::default()
    });
    (texture, view)
}

/// Upload one level's texels, face by face: 8-bit texels are borrowed as they are, floats
/// become halves one face at a time, and a large level is flushed after each face, so
/// that the staging copies wgpu makes never hold more than one face at once. (A 4096²
/// cube is 384 MiB; a copy of it, and a staging buffer of it, used to add 768 MiB to the
/// peak.)
fn write_level(queue: &wgpu::Queue, texture: &wgpu::Texture, level: u32, size: u32, texels: &CubeTexels) {
    let face = size as usize * size as usize * 4;
    let texel: u32 = match texels {
        CubeTexels::Srgb8(_) => 4,
        CubeTexels::LinearF32(_) => 8,
    };
    const FLUSH_ABOVE: usize = 16 << 20;
    for layer in 0..6 {
        let bytes: std::borrow::Cow<[u8]> = match texels {
            CubeTexels::Srgb8(d) => std::borrow::Cow::Borrowed(&d[layer * face..(layer + 1) * face]),
            CubeTexels::LinearF32(d) => {
                std::borrow::Cow::Owned(f32_to_f16_bytes(&d[layer * face..(layer + 1) * face]))
            }
        };
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: level,
                origin: wgpu::Origin3d { x: 0, y: 0, z: layer as u32 },
                aspect: wgpu::TextureAspect::All,
            },
            &bytes,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(size * texel),
                rows_per_image: Some(size),
            },
            wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 1 },
        );
        if bytes.len() > FLUSH_ABOVE {
            // Submitting nothing still hands the pending writes over, freeing their staging.
            queue.submit(std::iter::empty());
        }
    }
}

fn f32_to_f16_bytes(d: &[f32]) -> Vec<u8> {
    // Clamp to the largest finite half so that a very bright sun does not become +inf.
    let h: Vec<half::f16> = d.iter().map(|&v| half::f16::from_f32(v.clamp(-65504.0, 65504.0))).collect();
    bytemuck::cast_slice(&h).to_vec()
}
