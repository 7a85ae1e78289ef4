// Blit: copy a rendered frame into another render pass (the viewer draws its 3D view into
// egui's pass this way, on the GPU, without a round trip through the CPU).
//
// The source is sRGB, so sampling decodes it to linear; a target that is not sRGB (egui
// draws into a plain UNORM framebuffer) gets the values encoded back here, unless the
// source is bound through a plain view of it (envmap_render::blit), whose codes pass
// through unchanged.
// Modules: colour, fullscreen.

struct BlitUniforms {
    // 1: the target is not sRGB, so encode here.
    encode_srgb: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> u: BlitUniforms;
@group(0) @binding(1) var src_tex: texture_2d<f32>;
@group(0) @binding(2) var src_sampler: sampler;

@vertex
fn vs_blit(@builtin(vertex_index) index: u32) -> FullscreenTexOut {
    return fullscreen_tex_vertex(index);
}

@fragment
fn fs_blit(in: FullscreenTexOut) -> @location(0) vec4<f32> {
    var c = textureSample(src_tex, src_sampler, in.uv).rgb;
    if u.encode_srgb != 0u {
        c = linear_to_srgb(c);
    }
    return vec4<f32>(c, 1.0);
}
