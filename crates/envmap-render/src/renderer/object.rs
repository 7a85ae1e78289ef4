//! The objects' pass: the main object (a built-in shape, or a glTF model's primitives,
//! one draw loop for both), reading the dynamic cube where the frame has one, then the
//! scene's other objects.

use super::picture::{Picture, PropDraw};
use super::pipelines::{Key, PipelineCache, Program, Target};
use super::resources::Resources;
use super::targets::uniform_buffer;
use super::variant::Variant;
use crate::RenderError;
use crate::environment::GpuEnvironment;
use crate::uniforms::{EnvUniformInfo, ObjectUniforms, Viewpoint};
use envmap_core::Scene;

/// Draw the main object with the picture's pipelines, then the other objects (never in a
/// layer, which holds the main object alone).
pub fn draw(
    pass: &mut wgpu::RenderPass<'_>,
    picture: &Picture,
    resources: &Resources,
    pipelines: &PipelineCache,
    group: &wgpu::BindGroup,
) {
    let main = picture.plan.object.map(|o| (o, picture.pipelines.object));
    if let Some((object, Some(pipeline))) = main {
        let group = picture.dynamic_group().unwrap_or(group);
        let hull = picture.hull.drawn();
        let mut bound = None;
        for d in resources.draws(object.shape) {
            // A model's single-sided primitives show their front faces only.
            let id = match picture.pipelines.front_only {
                Some(id) if d.front_only => id,
                _ => pipeline,
            };
            if bound != Some(id) {
                pass.set_pipeline(pipelines.get(id));
                pass.set_bind_group(0, group, &[]);
                bound = Some(id);
            }
            // The sphere's own vertices, its silhouette's triangles (the SphereHull step).
            resources.draw_mesh(pass, d, hull);
        }
    }
    for p in &picture.props {
        let (Some((_, group)), Some(d)) = (&p.group, resources.builtin(p.shape)) else { continue };
        pass.set_pipeline(pipelines.get(p.pipeline));
        pass.set_bind_group(0, group, &[]);
        resources.draw_mesh(pass, d, None);
    }
}

/// How the scene's other objects are seen this frame.
pub struct PropContext<'a> {
    /// The environment their groups read, and its generation.
    pub env: &'a GpuEnvironment,
    /// The generation of `env`.
    pub generation: u64,
    /// Their hidden faces are culled (the frame plan's Cull step).
    pub cull: bool,
    /// The camera's view.
    pub view: Viewpoint,
    /// Its near plane.
    pub near: f32,
    /// The objects their reflected rays meet (exact reflections).
    pub exact: &'a wgpu::Buffer,
}

/// The uniforms, bind groups, meshes and pipelines of `scene`'s other objects.
pub fn prepare_props(
    props: &mut Vec<PropDraw>,
    (device, queue): (&wgpu::Device, &wgpu::Queue),
    scene: &Scene,
    info: &EnvUniformInfo,
    resources: &mut Resources,
    pipelines: &mut PipelineCache,
    ctx: PropContext<'_>,
) -> Result<(), RenderError> {
    let mut shapes = Vec::with_capacity(scene.props.len());
    for p in &scene.props {
        let b = p.object.shape.builtin().ok_or(RenderError::NoModel)?;
        resources.upload_builtin(device, b)?;
        shapes.push(b);
    }
    props.truncate(scene.props.len());
    for (k, (p, shape)) in scene.props.iter().zip(shapes).enumerate() {
        let v = Variant::prop(scene, &p.material).culled(ctx.cull, &p.object, ctx.view.eye, ctx.near);
        let pipeline =
            pipelines.id(device, Key { program: Program::Object, variant: v, target: Target::Pass });
        if k == props.len() {
            let uniforms =
                uniform_buffer(device, "other object uniforms", std::mem::size_of::<ObjectUniforms>());
            props.push(PropDraw { uniforms, group: None, shape, pipeline });
        }
        let d = &mut props[k];
        (d.shape, d.pipeline) = (shape, pipeline);
        let mut u = ObjectUniforms::of(scene, p.object, &p.material, ctx.view, info);
        // Its index in the scene's list: after the main object, if there is one.
        u.exact_self = (k + scene.object.is_some() as usize) as u32;
        queue.write_buffer(&d.uniforms, 0, bytemuck::bytes_of(&u));
        if d.group.as_ref().is_none_or(|(g, _)| *g != ctx.generation) {
            let group =
                resources.env_group_meeting(device, (&d.uniforms, ctx.exact), ctx.env, "other object");
            d.group = Some((ctx.generation, group));
        }
    }
    Ok(())
}
