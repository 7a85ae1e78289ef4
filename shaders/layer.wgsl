// A layered frame's object layer, as the passes that lay it over the sky read it: the
// composite into the frame's own target (composite.wgsl) and the layer drawn over the sky
// in a caller's pass (skybox.wgsl's fs_sky_over_*). Written once here for both.
// Needs: colour.
//
// The layer was cleared to transparent black, so once its samples are averaged its colour
// is already multiplied by coverage and its alpha is the coverage: premultiplied, linear.
// Either the object's pass resolved it (layer_resolved, one sample), or its samples are
// averaged here (layer_samples), in linear light as the resolve of an sRGB target does:
// decoded from the sRGB the object's shader wrote into a plain 8-bit layer (DECODE_SAMPLES),
// or as the texture reads them (the target's own format, an sRGB one decoded).

// Where the frame's pixels fall on the layer: the layer's texel is the frame's pixel minus
// `origin` (the rectangle's corner for a layer of the rectangle alone, else 0); `size` is
// the frame's, in pixels.
struct LayerMap {
    origin: vec2<f32>,
    size: vec2<f32>,
}

@group(1) @binding(0) var layer_resolved: texture_2d<f32>;
@group(1) @binding(1) var layer_samples: texture_multisampled_2d<f32>;
@group(1) @binding(2) var<uniform> layer_map: LayerMap;

// The samples were sRGB-encoded by the object's shader into a plain 8-bit layer.
override DECODE_SAMPLES: bool = false;
// Samples a pixel of the layer, the frame's sample count: a constant, since GLSL ES 3.00
// cannot ask a texture (naga's GLSL backend checks every function of a module for what it
// needs, so a textureNumSamples here would stop the WebGL2 entry points translating).
override LAYER_SAMPLES: u32 = 4u;

// The layer's texel under the frame's texture coordinates `uv` (rows running down),
// within a layer of `dims` texels.
fn layer_texel(uv: vec2<f32>, dims: vec2<u32>) -> vec2<i32> {
    let t = floor(uv * layer_map.size) - layer_map.origin;
    return vec2<i32>(clamp(t, vec2<f32>(0.0), vec2<f32>(dims) - 1.0));
}

// The resolved layer under `uv`.
fn layer_resolved_at(uv: vec2<f32>) -> vec4<f32> {
    return textureLoad(layer_resolved, layer_texel(uv, textureDimensions(layer_resolved)), 0);
}

// The mean of the layer's samples under `uv`: a sample the object leaves out adds nothing.
fn layer_samples_at(uv: vec2<f32>) -> vec4<f32> {
    let texel = layer_texel(uv, textureDimensions(layer_samples));
    var sum = vec4<f32>(0.0);
    for (var i = 0u; i < LAYER_SAMPLES; i += 1u) {
        var s = textureLoad(layer_samples, texel, i32(i));
        if DECODE_SAMPLES {
            s = vec4<f32>(srgb_to_linear(s.rgb), s.a);
        }
        sum += s;
    }
    return sum / f32(LAYER_SAMPLES);
}
