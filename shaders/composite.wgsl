// Composite: the object's multisampled rectangle, resolved, laid over the sky.
// Modules: fullscreen.
//
// A frame whose object covers a small part of the picture draws the sky without
// multisampling and only the object's rectangle with it (envmap_render::renderer). The
// rectangle was cleared to transparent black, so after the resolve its colour is already
// multiplied by coverage and its alpha is the coverage: premultiplied-alpha blending over
// the sky gives what resolving object and sky together gives. Drawn with the viewport on
// the rectangle, one layer texel a pixel.

@group(0) @binding(0) var layer: texture_2d<f32>;

@vertex
fn vs_composite(@builtin(vertex_index) index: u32) -> FullscreenTexOut {
    return fullscreen_tex_vertex(index);
}

@fragment
fn fs_composite(in: FullscreenTexOut) -> @location(0) vec4<f32> {
    // uv lands on texel centres, so the floor is the texel (the viewport is the layer's
    // size in pixels).
    let size = vec2<f32>(textureDimensions(layer));
    let texel = vec2<i32>(clamp(floor(in.uv * size), vec2<f32>(0.0), size - 1.0));
    return textureLoad(layer, texel, 0);
}
