//! The sky's pass: the environment along each pixel's ray, a full-screen triangle at the
//! far plane (`shaders/skybox.wgsl`), or the ring of triangles that leaves out the inside
//! of a large sphere (the frame plan's SkyRing step). Drawn first, with no depth test:
//! measured on lavapipe at 4x, testing the sky's depth per sample cost more than the
//! shading it saved under the object (median 63 ms against 65 ms; at 1x the two orders
//! are even).

use super::pipelines::{Key, Program, Target};
use super::plan::{FrameKind, FramePlan};
use super::resources::Resources;
use super::variant::Variant;

/// The sky's pipeline for a frame of `plan` whose sky is `variant`: in the objects'
/// multisampled pass (with its depth state), or at one sample.
pub fn key(variant: Variant, plan: &FramePlan) -> Key {
    match plan.kind {
        FrameKind::Single => Key {
            program: Program::Sky,
            variant: Variant { depth_test: plan.depth, ..variant },
            target: Target::Pass,
        },
        // At one sample the sky has no depth state, whatever the objects' pass has.
        FrameKind::SkyOnly | FrameKind::Layered { .. } => Key {
            program: Program::Sky,
            variant: Variant { depth_test: true, ..variant },
            target: Target::OneSample,
        },
    }
}

/// Draw the sky with `pipeline` and the sky's `group`: the full-screen triangle, or the
/// `ring` that leaves out the sphere's inside.
pub fn draw(
    pass: &mut wgpu::RenderPass<'_>,
    resources: &Resources,
    pipeline: &wgpu::RenderPipeline,
    group: &wgpu::BindGroup,
    ring: Option<(&wgpu::Buffer, u32)>,
) {
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, group, &[]);
    resources.draw_fullscreen_or(pass, ring);
}
