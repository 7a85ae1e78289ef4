// Composite: the object's multisampled layer laid over the sky, in the frame's own target.
// Modules: colour, fullscreen, layer.
//
// A frame whose object covers a small part of the picture draws the sky without
// multisampling and only the object's rectangle with it (envmap_render::renderer, the
// frame plan's Layers step). This is drawn over the whole frame, scissored to the
// rectangle, with premultiplied-alpha blending: over the sky it gives what resolving
// object and sky together gives (layer.wgsl says why). Browsers' software rasterizer
// (SwiftShader) takes far longer to draw into a multisampled sRGB target than into a plain
// one, hence the encoded samples (docs/design.md).

@vertex
fn vs_composite(@builtin(vertex_index) index: u32) -> FullscreenTexOut {
    return fullscreen_tex_vertex(index);
}

// The layer resolved by the object's pass.
@fragment
fn fs_composite(in: FullscreenTexOut) -> @location(0) vec4<f32> {
    return layer_resolved_at(in.uv);
}

// The layer's samples, averaged here (WebGPU and native only: GLSL ES 3.00 has no
// multisampled textures).
@fragment
fn fs_composite_samples(in: FullscreenTexOut) -> @location(0) vec4<f32> {
    return layer_samples_at(in.uv);
}
