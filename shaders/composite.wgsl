// Composite: the object's multisampled layer, resolved, laid over the sky.
// Modules: colour, fullscreen.
//
// A frame whose object covers a small part of the picture draws the sky without
// multisampling and only the object's rectangle with it (envmap_render::renderer). The
// layer was cleared to transparent black, so after the resolve its colour is already
// multiplied by coverage and its alpha is the coverage: premultiplied-alpha blending over
// the sky gives what resolving object and sky together gives.
//
// Resolved by the object's pass (fs_composite), the layer is the object's rectangle and
// this is drawn with the viewport on it, one layer texel a pixel. Resolved here, the layer
// is the frame's size and this is drawn over the whole frame, scissored to the rectangle:
// its samples are read as the texture gives them (fs_composite_samples: the target's own
// format, an sRGB one decoded) or were sRGB-encoded by the object's shader into a plain
// 8-bit target and are decoded here (fs_composite_encoded_samples). Either way each is
// averaged in linear light, as the resolve of an sRGB target does. Browsers' software
// rasterizer (SwiftShader) takes far longer to draw into a multisampled sRGB target than
// into a plain one (see envmap_render::renderer).

@group(0) @binding(0) var layer: texture_2d<f32>;
@group(0) @binding(1) var layer_samples: texture_multisampled_2d<f32>;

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

@fragment
fn fs_composite_encoded_samples(in: FullscreenTexOut) -> @location(0) vec4<f32> {
    let size = vec2<f32>(textureDimensions(layer_samples));
    let texel = vec2<i32>(clamp(floor(in.uv * size), vec2<f32>(0.0), size - 1.0));
    let n = textureNumSamples(layer_samples);
    // Cleared to transparent black: a sample the object leaves out adds nothing, so the
    // mean is the colour times coverage, and its alpha the coverage (premultiplied).
    var sum = vec4<f32>(0.0);
    for (var i = 0u; i < n; i += 1u) {
        let s = textureLoad(layer_samples, texel, i32(i));
        sum += vec4<f32>(srgb_to_linear(s.rgb), s.a);
    }
    return sum / f32(n);
}

// The same loop as fs_composite_encoded_samples, without the decoding. Not a shared
// function: naga's GLSL backend writes every function of the module for each entry point,
// and one that reads a multisampled texture stops the WebGL2 composite (fs_composite)
// from translating (the shader test checks it).
@fragment
fn fs_composite_samples(in: FullscreenTexOut) -> @location(0) vec4<f32> {
    let size = vec2<f32>(textureDimensions(layer_samples));
    let texel = vec2<i32>(clamp(floor(in.uv * size), vec2<f32>(0.0), size - 1.0));
    let n = textureNumSamples(layer_samples);
    var sum = vec4<f32>(0.0);
    for (var i = 0u; i < n; i += 1u) {
        sum += textureLoad(layer_samples, texel, i32(i));
    }
    return sum / f32(n);
}
