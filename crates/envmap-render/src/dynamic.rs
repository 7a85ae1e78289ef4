//! A dynamic cube map: the scene around the main object, captured at its centre.
//!
//! Each face is drawn like a picture (the sky, then every other object) by the face
//! camera the CPU reference uses too ([`envmap_core::cube::face_camera`]), into a linear
//! `Rgba16Float` cube with no exposure or tone mapping; then the mip chain is built, and
//! for a rough object the GGX-prefiltered chain, with the same passes as an environment's.
//! The main object reads the result as its environment, so objects reflect each other.
//! A face budget captures `k` of the six faces a frame, round robin (the first capture,
//! and any after the cube is made anew, takes all six).

use crate::environment::MipGenerator;
use envmap_core::ibl::{prefilter_base, prefilter_levels};

/// The format of a dynamic cube: linear HDR, renderable on every backend that can render
/// to half floats.
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// One face's uniforms and bind groups: the sky's, then one per other object.
pub(crate) struct FaceSlot {
    pub sky_uniforms: wgpu::Buffer,
    pub prop_uniforms: Vec<wgpu::Buffer>,
    // For the environment generation they were made with: sky, then each object.
    pub groups: Option<(u64, wgpu::BindGroup, Vec<wgpu::BindGroup>)>,
}

/// The GGX-prefiltered chain of a rough object's dynamic cube.
pub(crate) struct Prefiltered {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    pub levels: u32,
}

/// A picture's dynamic cube map and what capturing it needs.
pub(crate) struct DynamicCube {
    pub size: u32,
    pub texture: wgpu::Texture,
    /// The whole cube, every level: what the main object samples.
    pub view: wgpu::TextureView,
    /// Level 0 of each face, as render targets.
    pub faces: Vec<wgpu::TextureView>,
    pub depth: wgpu::TextureView,
    pub prefiltered: Option<Prefiltered>,
    pub slots: Vec<FaceSlot>,
    /// The next face a budgeted frame captures.
    pub next_face: usize,
    /// Every face has been captured at least once.
    pub whole: bool,
    /// The main object's bind group reading this cube, for the generation it was made.
    pub main_group: Option<(u64, wgpu::BindGroup)>,
    /// Faces captured by the last prepared frame.
    pub last_faces: u32,
}

fn uniform(device: &wgpu::Device, label: &str, size: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

impl DynamicCube {
    /// A cube of `size`² faces with room for `props` other objects.
    pub fn new(device: &wgpu::Device, size: u32, props: usize) -> DynamicCube {
        let levels = envmap_core::cubemap::mip_count(size);
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("dynamic cube map"),
            size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 6 },
            mip_level_count: levels,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            // COPY_SRC lets tests read it back.
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("dynamic cube map"),
            dimension: Some(wgpu::TextureViewDimension::Cube),
            ..Default::default()
        });
        let faces = (0..6)
            .map(|layer| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("dynamic cube face"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_mip_level: 0,
                    mip_level_count: Some(1),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let depth = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("dynamic cube depth"),
                size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: crate::renderer::DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default());
        let slots = (0..6)
            .map(|_| FaceSlot {
                sky_uniforms: uniform(
                    device,
                    "dynamic sky uniforms",
                    std::mem::size_of::<crate::uniforms::SkyUniforms>(),
                ),
                prop_uniforms: (0..props)
                    .map(|_| {
                        uniform(
                            device,
                            "dynamic object uniforms",
                            std::mem::size_of::<crate::uniforms::ObjectUniforms>(),
                        )
                    })
                    .collect(),
                groups: None,
            })
            .collect();
        DynamicCube {
            size,
            texture,
            view,
            faces,
            depth,
            prefiltered: None,
            slots,
            next_face: 0,
            whole: false,
            main_group: None,
            last_faces: 0,
        }
    }

    /// The faces the next frame captures with a budget of `budget` a frame: all six until
    /// the cube is whole, then `budget` of them from where the last frame stopped.
    pub fn faces_to_capture(&mut self, budget: u32) -> Vec<usize> {
        let k = if self.whole { budget.clamp(1, 6) as usize } else { 6 };
        let faces: Vec<usize> = (0..k).map(|i| (self.next_face + i) % 6).collect();
        self.next_face = (self.next_face + k) % 6;
        self.whole = true;
        self.last_faces = k as u32;
        faces
    }

    /// Build the mip chains of `faces` from their level 0, and the prefiltered chain (of
    /// every face: each reads them all) when `glossy`.
    pub fn filter(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mips: &mut MipGenerator,
        prefilterer: &mut crate::prefilter::Prefilterer,
        faces: &[u32],
        glossy: bool,
    ) {
        mips.generate_faces(device, queue, &self.texture, self.size, faces, None);
        if !glossy {
            return;
        }
        let size = self.size;
        let p = self.prefiltered.get_or_insert_with(|| {
            let levels = prefilter_levels(size);
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("dynamic prefiltered"),
                size: wgpu::Extent3d {
                    width: prefilter_base(size),
                    height: prefilter_base(size),
                    depth_or_array_layers: 6,
                },
                mip_level_count: levels,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let view = texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("dynamic prefiltered"),
                dimension: Some(wgpu::TextureViewDimension::Cube),
                ..Default::default()
            });
            Prefiltered { texture, view, levels }
        });
        prefilterer.run(device, queue, &self.view, &p.texture, size, p.texture.width(), p.levels, None);
    }
}
