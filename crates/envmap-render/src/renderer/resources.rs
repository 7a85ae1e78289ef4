//! What every pass draws with: the environment's bind-group layout and sampler, the
//! sky's full-screen triangle, and the objects' meshes (built-in shapes and a glTF
//! model's primitives alike, one [`GpuDraw`] type).

use crate::RenderError;
use crate::environment::GpuEnvironment;
use crate::model::{GpuDraw, MeshArrays, upload_draw};
use crate::passes::{sampler_entry, texture_entry, uniform_entry};
use envmap_core::{Builtin, Shape};
use glam::Vec3;

/// The sky's full-screen triangle in NDC: it covers the viewport.
const FULLSCREEN: [[f32; 2]; 3] = [[-1.0, -1.0], [3.0, -1.0], [-1.0, 3.0]];

/// The shared pieces of every pass.
pub struct Resources {
    /// The environment group's layout: uniforms, the cube, its sampler, the prefiltered
    /// chain, the environment itself, and the objects reflected rays can meet.
    pub bind_layout: wgpu::BindGroupLayout,
    /// An empty list of those objects, for the groups of draws that meet none.
    no_objects: wgpu::Buffer,
    /// A glTF primitive's material group's layout.
    pub material_layout: wgpu::BindGroupLayout,
    /// White, for the built-in shapes.
    pub default_material: wgpu::BindGroup,
    sampler: wgpu::Sampler,
    fullscreen: wgpu::Buffer,
    // The built-in shapes uploaded so far, drawn like a model's primitives.
    builtins: Vec<(Builtin, GpuDraw)>,
    /// The model's primitives, once uploaded.
    pub model: Option<Vec<GpuDraw>>,
    /// The built-in sphere's mesh vertices, once uploaded, for its silhouette.
    pub sphere_positions: Vec<Vec3>,
    /// The reflection probes' group's layout (group 2 of the object pipelines).
    pub probe_layout: wgpu::BindGroupLayout,
    /// The probes every object draw binds.
    pub probes: super::probes::ProbeGroup,
}

impl Resources {
    /// The layouts, the sampler and the triangle on `device`.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Resources, RenderError> {
        use wgpu::util::DeviceExt;
        let bind_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("envmap"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT, false, None),
                texture_entry(1, wgpu::TextureViewDimension::Cube),
                sampler_entry(2),
                // The GGX-prefiltered chain (the sky leaves it unused).
                texture_entry(3, wgpu::TextureViewDimension::Cube),
                // The environment itself, when 1 is a dynamic cube (a mirror's rays that
                // meet nothing near read it); else the same as 1.
                texture_entry(4, wgpu::TextureViewDimension::Cube),
                // With exact reflections, the scene's objects (uniforms::ExactObjects).
                uniform_entry(5, wgpu::ShaderStages::FRAGMENT, false, None),
            ],
        });
        let no_objects = exact_buffer(device, "no objects to meet");
        let material_layout = crate::model::material_layout(device);
        // Trilinear and clamped: the seamless cube filter handles the edges.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("environment"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let fullscreen = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("full-screen triangle"),
            contents: bytemuck::cast_slice(&FULLSCREEN),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let probe_layout = super::probes::layout(device);
        Ok(Resources {
            probes: super::probes::ProbeGroup::empty(device, &probe_layout),
            probe_layout,
            default_material: crate::model::default_material(device, queue, &material_layout)?,
            bind_layout,
            no_objects,
            material_layout,
            sampler,
            fullscreen,
            builtins: Vec::new(),
            model: None,
            sphere_positions: Vec::new(),
        })
    }

    /// A bind group of `uniforms` with `env`'s cube and chain, meeting no objects.
    pub fn env_group(
        &self,
        device: &wgpu::Device,
        uniforms: &wgpu::Buffer,
        env: &GpuEnvironment,
        label: &str,
    ) -> wgpu::BindGroup {
        self.env_group_meeting(device, (uniforms, &self.no_objects), env, label)
    }

    /// A bind group of `uniforms` with `env`'s cube and chain, and the `objects`
    /// ([`exact_buffer`]) its reflected rays meet with exact reflections.
    pub fn env_group_meeting(
        &self,
        device: &wgpu::Device,
        (uniforms, objects): (&wgpu::Buffer, &wgpu::Buffer),
        env: &GpuEnvironment,
        label: &str,
    ) -> wgpu::BindGroup {
        // Until a rough surface needs the chain, the environment stands in (pipelines
        // without GLOSSY never read it).
        let chain = env.prefiltered.as_ref().map_or(&env.view, |p| &p.view);
        self.group_meeting(device, (uniforms, objects), (&env.view, chain, &env.view), label)
    }

    /// A bind group of `uniforms`, a cube, its prefiltered chain and the environment.
    pub fn group(
        &self,
        device: &wgpu::Device,
        uniforms: &wgpu::Buffer,
        views: (&wgpu::TextureView, &wgpu::TextureView, &wgpu::TextureView),
        label: &str,
    ) -> wgpu::BindGroup {
        self.group_meeting(device, (uniforms, &self.no_objects), views, label)
    }

    /// The same, with the objects reflected rays meet.
    fn group_meeting(
        &self,
        device: &wgpu::Device,
        (uniforms, objects): (&wgpu::Buffer, &wgpu::Buffer),
        (cube, chain, sky): (&wgpu::TextureView, &wgpu::TextureView, &wgpu::TextureView),
        label: &str,
    ) -> wgpu::BindGroup {
        let view = wgpu::BindingResource::TextureView;
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout: &self.bind_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: view(cube) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&self.sampler) },
                wgpu::BindGroupEntry { binding: 3, resource: view(chain) },
                wgpu::BindGroupEntry { binding: 4, resource: view(sky) },
                wgpu::BindGroupEntry { binding: 5, resource: objects.as_entire_binding() },
            ],
        })
    }

    /// Upload the mesh of built-in shape `b`, once.
    pub fn upload_builtin(&mut self, device: &wgpu::Device, b: Builtin) -> Result<(), RenderError> {
        if self.builtins.iter().any(|(have, _)| *have == b) {
            return Ok(());
        }
        let mesh = b.mesh();
        let arrays = MeshArrays {
            positions: &mesh.positions,
            normals: &mesh.normals,
            uvs: &mesh.uvs,
            indices: &mesh.indices,
        };
        let draw = upload_draw(device, b.shape().name(), arrays, self.default_material.clone())?;
        self.builtins.push((b, draw));
        if b == Builtin::Sphere {
            self.sphere_positions = mesh.positions.iter().map(|p| Vec3::from_array(*p)).collect();
        }
        Ok(())
    }

    /// The uploaded mesh of built-in shape `b`.
    pub fn builtin(&self, b: Builtin) -> Option<&GpuDraw> {
        self.builtins.iter().find(|(have, _)| *have == b).map(|(_, d)| d)
    }

    /// The draws of `shape` (a built-in shape, or the model's primitives: one draw loop
    /// for every object).
    pub fn draws(&self, shape: Shape) -> &[GpuDraw] {
        match shape.builtin() {
            None => self.model.as_deref().unwrap_or(&[]),
            Some(b) => self.builtin(b).map_or(&[], std::slice::from_ref),
        }
    }

    /// One mesh with its material and the scene's probes: its own triangles, or those of
    /// `indices` (a buffer over its vertices, and how many it holds).
    pub fn draw_mesh(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        d: &GpuDraw,
        indices: Option<(&wgpu::Buffer, u32)>,
    ) {
        let (buffer, count) = indices.unwrap_or((&d.indices, d.index_count));
        pass.set_bind_group(1, &d.material, &[]);
        pass.set_bind_group(2, &self.probes.group, &[]);
        pass.set_vertex_buffer(0, d.vertices.slice(..));
        pass.set_index_buffer(buffer.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..count, 0, 0..1);
    }

    /// Draw the full-screen triangle with a pipeline of the sky's module set.
    pub fn draw_fullscreen(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_vertex_buffer(0, self.fullscreen.slice(..));
        pass.draw(0..FULLSCREEN.len() as u32, 0..1);
    }

    /// Draw `triangles` (a buffer of NDC vertices and how many to draw) with a pipeline of
    /// the sky's module set, or the full-screen triangle where there are none.
    pub fn draw_fullscreen_or(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        triangles: Option<(&wgpu::Buffer, u32)>,
    ) {
        match triangles {
            Some((buffer, n)) if n > 0 => {
                pass.set_vertex_buffer(0, buffer.slice(..));
                pass.draw(0..n, 0..1);
            }
            _ => self.draw_fullscreen(pass),
        }
    }
}

/// A uniform buffer for the objects reflected rays meet (`uniforms::ExactObjects`),
/// zeroed: none.
pub fn exact_buffer(device: &wgpu::Device, label: &str) -> wgpu::Buffer {
    super::targets::uniform_buffer(device, label, std::mem::size_of::<crate::uniforms::ExactObjects>())
}
