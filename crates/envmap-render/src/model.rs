//! Objects on the GPU, as one draw type ([`GpuDraw`]) whatever they are: the built-in
//! shapes (with the default white material, their colour coming from the scene) and each
//! primitive of a glTF model (with its own material bind group: factor, base colour
//! texture, sampler).

use crate::RenderError;
use crate::uniforms::MaterialUniforms;
use envmap_core::model::{Model, ModelTexture, Wrap};
use wgpu::util::DeviceExt;

/// Bytes a vertex: position, normal, texture coordinates.
pub const VERTEX_STRIDE: u64 = 32;

/// One draw: a triangle mesh with its material.
pub struct GpuDraw {
    /// Interleaved vertices.
    pub vertices: wgpu::Buffer,
    /// `u32` indices.
    pub indices: wgpu::Buffer,
    /// Number of indices.
    pub index_count: u32,
    /// Group 1 of the object pipeline.
    pub material: wgpu::BindGroup,
    /// A model's primitive whose material is not double-sided: drawn with back faces
    /// culled. (A built-in shape's pipeline culls by the eye's side of it instead.)
    pub front_only: bool,
}

/// The material bind group layout (group 1 of `shaders/reflect.wgsl`).
pub fn material_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("material"),
        entries: &[
            crate::passes::uniform_entry(0, wgpu::ShaderStages::FRAGMENT, false, None),
            crate::passes::texture_entry(1, wgpu::TextureViewDimension::D2),
            crate::passes::sampler_entry(2),
        ],
    })
}

/// Interleave positions, normals and UVs into vertex bytes.
pub fn interleave(positions: &[[f32; 3]], normals: &[[f32; 3]], uvs: &[[f32; 2]]) -> Vec<[f32; 8]> {
    positions
        .iter()
        .zip(normals)
        .zip(uvs)
        .map(|((p, n), t)| [p[0], p[1], p[2], n[0], n[1], n[2], t[0], t[1]])
        .collect()
}

fn address(w: Wrap) -> wgpu::AddressMode {
    match w {
        Wrap::Repeat => wgpu::AddressMode::Repeat,
        Wrap::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
        Wrap::ClampToEdge => wgpu::AddressMode::ClampToEdge,
    }
}

/// Upload an 8-bit sRGB image with a box-filtered mip chain.
pub fn upload_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    image: &image::RgbaImage,
) -> Result<wgpu::TextureView, RenderError> {
    let (w, h) = image.dimensions();
    let max = device.limits().max_texture_dimension_2d;
    if w > max || h > max {
        return Err(RenderError::Gpu(format!(
            "{label}: texture of {w}x{h} exceeds this GPU's largest, {max}x{max}"
        )));
    }
    let levels = 32 - w.max(h).max(1).leading_zeros();
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: levels,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let mut level = image.clone();
    for mip in 0..levels {
        let (lw, lh) = level.dimensions();
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: mip,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            level.as_raw(),
            wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(lw * 4), rows_per_image: Some(lh) },
            wgpu::Extent3d { width: lw, height: lh, depth_or_array_layers: 1 },
        );
        if mip + 1 < levels {
            level = image::imageops::resize(
                &level,
                (lw / 2).max(1),
                (lh / 2).max(1),
                image::imageops::FilterType::Triangle,
            );
        }
    }
    Ok(texture.create_view(&Default::default()))
}

fn material_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    uniforms: &MaterialUniforms,
    texture: &wgpu::TextureView,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("material"),
        contents: bytemuck::bytes_of(uniforms),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("material"),
        layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(texture) },
            wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(sampler) },
        ],
    })
}

/// The arrays of one triangle mesh, a built-in shape's or a glTF primitive's.
pub struct MeshArrays<'a> {
    /// Vertex positions.
    pub positions: &'a [[f32; 3]],
    /// Unit normals, one a vertex.
    pub normals: &'a [[f32; 3]],
    /// Texture coordinates, one a vertex.
    pub uvs: &'a [[f32; 2]],
    /// Triangle list.
    pub indices: &'a [u32],
}

/// Refuse a mesh whose vertex or index buffer is larger than the device allows (256 MiB
/// at WebGL2's limits: about 8.4 million vertices), before anything is created.
pub fn check_mesh_fits(device: &wgpu::Device, label: &str, mesh: &MeshArrays<'_>) -> Result<(), RenderError> {
    let max = device.limits().max_buffer_size;
    let vertex_bytes = mesh.positions.len() as u64 * std::mem::size_of::<[f32; 8]>() as u64;
    let index_bytes = mesh.indices.len() as u64 * 4;
    for (what, bytes) in [("vertex", vertex_bytes), ("index", index_bytes)] {
        if bytes > max {
            return Err(RenderError::Gpu(format!(
                "{label}: a {what} buffer of {} exceeds this GPU's largest buffer, {}; \
                 split the mesh or simplify it",
                envmap_core::load::format_bytes(bytes),
                envmap_core::load::format_bytes(max)
            )));
        }
    }
    Ok(())
}

/// Upload one triangle mesh as a draw with `material`.
pub fn upload_draw(
    device: &wgpu::Device,
    label: &str,
    mesh: MeshArrays<'_>,
    material: wgpu::BindGroup,
) -> Result<GpuDraw, RenderError> {
    check_mesh_fits(device, label, &mesh)?;
    let MeshArrays { positions, normals, uvs, indices } = mesh;
    let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::cast_slice(&interleave(positions, normals, uvs)),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::cast_slice(indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    Ok(GpuDraw {
        vertices,
        indices: index_buffer,
        index_count: indices.len() as u32,
        material,
        front_only: false,
    })
}

/// The white material the built-in shapes use (their colour comes from the scene).
pub fn default_material(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    layout: &wgpu::BindGroupLayout,
) -> Result<wgpu::BindGroup, RenderError> {
    let white = image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4]));
    let view = upload_texture(device, queue, "white", &white)?;
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor::default());
    let u = MaterialUniforms::new([1.0; 4], 0.04, None);
    Ok(material_group(device, layout, &u, &view, &sampler))
}

/// Upload every primitive and texture of `model`.
pub fn upload_model(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    layout: &wgpu::BindGroupLayout,
    model: &Model,
) -> Result<Vec<GpuDraw>, RenderError> {
    // Every mesh is checked before anything is uploaded.
    for p in &model.primitives {
        let mesh =
            MeshArrays { positions: &p.positions, normals: &p.normals, uvs: &p.uvs, indices: &p.indices };
        check_mesh_fits(device, &model.label, &mesh)?;
    }
    // Textures that share an image (under other samplers) share its upload.
    let mut uploaded: Vec<(&std::sync::Arc<image::RgbaImage>, wgpu::TextureView)> = Vec::new();
    let textures: Vec<(wgpu::TextureView, wgpu::Sampler)> = model
        .textures
        .iter()
        .enumerate()
        .map(|(i, ModelTexture { image, wrap })| {
            let view = match uploaded.iter().find(|(im, _)| std::sync::Arc::ptr_eq(im, image)) {
                Some((_, v)) => v.clone(),
                None => {
                    let v = upload_texture(device, queue, &format!("{} texture {i}", model.label), image)?;
                    uploaded.push((image, v.clone()));
                    v
                }
            };
            let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("model texture"),
                address_mode_u: address(wrap[0]),
                address_mode_v: address(wrap[1]),
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter: wgpu::MipmapFilterMode::Linear,
                ..Default::default()
            });
            Ok((view, sampler))
        })
        .collect::<Result<_, RenderError>>()?;
    let white = image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4]));
    let white_view = upload_texture(device, queue, "white", &white)?;
    let white_sampler = device.create_sampler(&wgpu::SamplerDescriptor::default());
    let mut draws = Vec::with_capacity(model.primitives.len());
    // The loader skips primitives without a whole triangle; a Model built by other code
    // must not reach a GPU with an empty index buffer either.
    for p in model.primitives.iter().filter(|p| !p.indices.is_empty()) {
        let u = MaterialUniforms::new(
            p.material.base_color,
            p.material.suggested_f0(),
            p.material.transmission.as_ref(),
        );
        let (view, sampler) = match p.material.texture.and_then(|t| textures.get(t)) {
            Some((v, s)) => (v, s),
            None => (&white_view, &white_sampler),
        };
        let material = material_group(device, layout, &u, view, sampler);
        let mesh =
            MeshArrays { positions: &p.positions, normals: &p.normals, uvs: &p.uvs, indices: &p.indices };
        let draw = upload_draw(device, &model.label, mesh, material)?;
        draws.push(GpuDraw { front_only: !p.material.double_sided, ..draw });
    }
    Ok(draws)
}
