//! Drawing a picture straight into a caller's render pass (the viewer's egui pass), with
//! no texture of the picture between: a layered or sky-only frame.
//!
//! The object's layer is recorded before the caller's pass ([`encode_layer`]); in it the
//! sky is drawn, then the layer laid over it by a pipeline of the sky's shader that blends
//! in linear light itself (the target need not be sRGB, and blending its encoded values
//! would darken the silhouette), looking the sky up again only where the object covers a
//! pixel in part ([`draw`]). The same picture as [`super::Renderer::encode`] draws, up to
//! the shader's own sRGB rounding (at most 1 of 255). A sphere's layer is laid over its
//! grown silhouette instead of its whole rectangle (the frame plan's GrownHull step).

use super::layer::Compositor;
use super::picture::Picture;
use super::pipelines::{Key, PipelineCache, Program, Target};
use super::plan::{FrameKind, Resolve};
use super::resources::Resources;
use super::variant::Variant;
use crate::RenderError;

/// The pipelines to draw `picture` into a pass of `format`, made now where new: the
/// sky's, and for a layered frame the layer's over it; `None` where the frame cannot be
/// drawn so (one multisampled pass, or no sky to lay the object over).
pub fn pipelines(
    picture: &Picture,
    pipelines: &mut PipelineCache,
    device: &wgpu::Device,
    (format, resolve): (wgpu::TextureFormat, Option<Resolve>),
) -> Option<(super::pipelines::PipelineId, Option<super::pipelines::PipelineId>)> {
    if !picture.plan.sky || picture.bind_groups.is_none() {
        return None;
    }
    let layered = match (picture.plan.kind, resolve) {
        (FrameKind::SkyOnly, _) => None,
        (FrameKind::Layered { .. }, Some(resolve)) => Some(resolve),
        _ => return None,
    };
    let variant = Variant { depth_test: true, ..picture.sky_variant };
    let target = Target::Direct(format);
    let sky = pipelines.id(device, Key { program: Program::Sky, variant, target });
    let over = layered.map(|r| {
        let program = Program::Over { samples: r.frame_sized(), decode: r == Resolve::ShaderDecoding };
        pipelines.id(device, Key { program, variant, target })
    });
    Some((sky, over))
}

/// Record what [`draw`] reads, before the pass it draws into: a layered frame's object
/// layer (a frame at one sample needs nothing).
pub fn encode_layer(
    picture: &Picture,
    encoder: &mut wgpu::CommandEncoder,
    (resources, pipelines, compositor): (&Resources, &PipelineCache, Option<&Compositor>),
) -> Result<(), RenderError> {
    let (Some((_, over)), Some((_, _, object_group))) = (picture.direct, &picture.bind_groups) else {
        return Err(RenderError::NotPrepared);
    };
    if over.is_none() {
        return Ok(());
    }
    let (FrameKind::Layered { rect }, Some(layer), Some(compositor)) =
        (picture.plan.kind, &picture.layer, compositor)
    else {
        return Err(RenderError::NotPrepared);
    };
    let mut pass = compositor.begin(encoder, layer, (picture.plan.depth, rect), None);
    super::object::draw(&mut pass, picture, resources, pipelines, object_group);
    Ok(())
}

/// Draw `picture` into `pass`, whose viewport the caller has set to the picture's pixels:
/// its corner at `origin` in the target, `clip` (left, top, width, height) the target's
/// pixels it may change.
pub fn draw(
    picture: &Picture,
    pass: &mut wgpu::RenderPass<'_>,
    (resources, pipelines): (&Resources, &PipelineCache),
    origin: (u32, u32),
    clip: [u32; 4],
) {
    let (Some((sky, over)), Some((_, sky_group, _))) = (picture.direct, &picture.bind_groups) else {
        return;
    };
    super::sky::draw(pass, resources, pipelines.get(sky), sky_group, picture.ring.drawn());
    let (Some(over), FrameKind::Layered { rect }, Some(layer)) = (over, picture.plan.kind, &picture.layer)
    else {
        return;
    };
    // The rectangle in the target's pixels, within the clip and the picture.
    let (w, h) = picture.size;
    let left = (origin.0 + rect[0]).max(clip[0]);
    let top = (origin.1 + rect[1]).max(clip[1]);
    let right = (origin.0 + (rect[0] + rect[2]).min(w)).min(clip[0] + clip[2]);
    let bottom = (origin.1 + (rect[1] + rect[3]).min(h)).min(clip[1] + clip[3]);
    if right <= left || bottom <= top {
        return;
    }
    pass.set_scissor_rect(left, top, right - left, bottom - top);
    pass.set_pipeline(pipelines.get(over));
    pass.set_bind_group(0, sky_group, &[]);
    pass.set_bind_group(1, layer.group(), &[]);
    // A sphere's layer is laid over its grown silhouette alone: the rectangle's corners,
    // a fifth of it, hold no sample, and SwiftShader paid the shader's every lookup there.
    resources.draw_fullscreen_or(pass, picture.grown_hull.drawn());
}
