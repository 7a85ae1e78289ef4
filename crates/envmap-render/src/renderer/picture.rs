//! One picture's state: its uniforms, bind groups, render targets, the pipelines and plan
//! of its last prepared frame, and the geometry that frame's steps draw with. One
//! renderer can draw several pictures a frame (the viewer's side-by-side comparison).

use super::dynamic::DynamicCube;
use super::layer::Layer;
use super::pipelines::PipelineId;
use super::plan::{FrameKind, FramePlan};
use super::screen::{RING_VERTICES, SPHERE_VERTICES};
use super::targets::{Targets, uniform_buffer};
use super::variant::Variant;
use crate::uniforms::{ObjectUniforms, SkyUniforms};
use envmap_core::{Builtin, Scene};

/// The pipelines a prepared frame draws with.
#[derive(Clone, Copy, Debug)]
pub(super) struct FramePipelines {
    pub sky: Option<PipelineId>,
    pub object: Option<PipelineId>,
    // The same with back faces culled, for a model's primitives that are not double-sided.
    pub front_only: Option<PipelineId>,
}

/// Vertices or indices a frame's step draws (screen::sky_ring, sphere_hull, grown_hull),
/// and how many of them this frame draws.
pub(super) struct StepBuffer {
    buffer: wgpu::Buffer,
    count: u32,
}

impl StepBuffer {
    fn new(device: &wgpu::Device, label: &str, bytes: usize, usage: wgpu::BufferUsages) -> StepBuffer {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes as u64,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        StepBuffer { buffer, count: 0 }
    }

    /// Hold `data` for this frame (none: the step is not taken).
    pub fn write<T: bytemuck::Pod>(&mut self, queue: &wgpu::Queue, data: &[T]) {
        if !data.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytemuck::cast_slice(data));
        }
        self.count = data.len() as u32;
    }

    /// What this frame draws, if anything.
    pub fn drawn(&self) -> Option<(&wgpu::Buffer, u32)> {
        (self.count > 0).then_some((&self.buffer, self.count))
    }
}

/// One of the scene's other objects in a picture: its uniforms, its bind group (for the
/// environment generation it was made with), its shape and its pipeline.
pub(super) struct PropDraw {
    pub uniforms: wgpu::Buffer,
    pub group: Option<(u64, wgpu::BindGroup)>,
    pub shape: Builtin,
    pub pipeline: PipelineId,
}

/// One picture's state: uniforms, bind groups and render targets.
pub struct Picture {
    pub(super) sky_uniforms: wgpu::Buffer,
    pub(super) object_uniforms: wgpu::Buffer,
    // The objects reflected rays meet, with exact reflections (uniforms::ExactObjects).
    pub(super) exact: wgpu::Buffer,
    // Built for the environment of this generation: the sky's and the object's.
    pub(super) bind_groups: Option<(u64, wgpu::BindGroup, wgpu::BindGroup)>,
    pub(super) targets: Option<Targets>,
    pub(super) plan: FramePlan,
    pub(super) clear: wgpu::Color,
    pub(super) pipelines: FramePipelines,
    pub(super) layer: Option<Layer>,
    // The scene's other objects, drawn after the main one.
    pub(super) props: Vec<PropDraw>,
    // The main object's dynamic cube map, when the scene has dynamic reflections on, and
    // whether this frame reads it.
    pub(super) dynamic: Option<DynamicCube>,
    pub(super) use_dynamic: bool,
    pub(super) ring: StepBuffer,
    pub(super) hull: StepBuffer,
    pub(super) grown_hull: StepBuffer,
    // The size prepared, and the sky's variant.
    pub(super) size: (u32, u32),
    pub(super) sky_variant: Variant,
    // The pipelines draw_into uses, when prepare_into has found it can: the sky's, and
    // for a layered frame the layer's over it.
    pub(super) direct: Option<(PipelineId, Option<PipelineId>)>,
}

impl Picture {
    /// A picture with nothing prepared.
    pub(super) fn new(device: &wgpu::Device) -> Picture {
        let scene = Scene::default();
        let vertex = wgpu::BufferUsages::VERTEX;
        let point = std::mem::size_of::<[f32; 2]>();
        Picture {
            sky_uniforms: uniform_buffer(device, "sky uniforms", std::mem::size_of::<SkyUniforms>()),
            object_uniforms: uniform_buffer(device, "object uniforms", std::mem::size_of::<ObjectUniforms>()),
            exact: super::resources::exact_buffer(device, "objects reflected rays meet"),
            bind_groups: None,
            targets: None,
            plan: FramePlan::reference(&scene, 1),
            clear: wgpu::Color::BLACK,
            pipelines: FramePipelines { sky: None, object: None, front_only: None },
            layer: None,
            props: Vec::new(),
            dynamic: None,
            use_dynamic: false,
            ring: StepBuffer::new(device, "sky ring", RING_VERTICES * point, vertex),
            hull: StepBuffer::new(device, "sphere hull", 3 * SPHERE_VERTICES * 4, wgpu::BufferUsages::INDEX),
            grown_hull: StepBuffer::new(device, "layer over the sky", 3 * SPHERE_VERTICES * point, vertex),
            size: (0, 0),
            sky_variant: Variant::sky(&scene),
            direct: None,
        }
    }

    /// How the last prepared frame is drawn.
    pub fn kind(&self) -> FrameKind {
        self.plan.kind
    }

    /// The plan of the last prepared frame: its kind and every step it takes.
    pub fn plan(&self) -> &FramePlan {
        &self.plan
    }

    /// The dynamic cube map's texture (linear `Rgba16Float`, nearness in alpha), once a
    /// frame with dynamic reflections has been prepared.
    pub fn dynamic_cube(&self) -> Option<&wgpu::Texture> {
        self.dynamic.as_ref().map(|d| &d.texture)
    }

    /// How many faces of the dynamic cube map the last prepared frame captured (0 without
    /// dynamic reflections).
    pub fn captured_faces(&self) -> u32 {
        match (&self.dynamic, self.use_dynamic) {
            (Some(d), true) => d.last_faces,
            _ => 0,
        }
    }

    /// The main object's bind group reading the dynamic cube, when this frame reads one.
    pub(super) fn dynamic_group(&self) -> Option<&wgpu::BindGroup> {
        let d = self.dynamic.as_ref().filter(|_| self.use_dynamic)?;
        d.main_group.as_ref().map(|(_, g)| g)
    }
}
