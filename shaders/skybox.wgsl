// Skybox: the environment seen along each pixel's ray.
// Modules: cube, tonemap, colour.
//
// Triangles at the far plane (depth 1), positions in NDC: the full-screen triangle, or
// the view but the inside of a sphere's silhouette, which the sphere covers (the
// renderer's sky_ring: 3 ms of lavapipe's layered 4x frame at 1280x720). Each fragment's
// NDC is un-projected through the inverse view-projection to a point on the far plane;
// the ray from the eye to that point looks up the cube map. Same maths as
// envmap_core::camera::RayGen::dir, up to the ray's length, which a cube lookup ignores.
// The un-projection is done per vertex: far.xyz / far.w - eye, times |far.w|, is linear
// in NDC, so interpolating it across the triangles (w = 1 everywhere) is exact, and so
// is turning it into the cube's own frame there. Each fragment then only looks up:
// lavapipe spent about 2 ms of the 1280x720 sky on the per-fragment division,
// normalisation and turn.

struct SkyUniforms {
    inv_view_proj: mat4x4<f32>,
    // xyz: eye position in world space.
    eye: vec4<f32>,
    // xy: (cos, sin) of the environment's rotation about +Y.
    env_rot: vec4<f32>,
    // 2^exposure: radiance is scaled by it before tone mapping.
    exposure_scale: f32,
    _pad0: u32,
    _pad2: u32,
    _pad1: u32,
    // With a local probe, the sky is the room around the eye, box-projected.
    probe: Probe,
}

// envmap_core::tonemap::ToneMapper::index, a pipeline constant (see reflect.wgsl).
override TONEMAP: u32 = 0u;
// Box-projected lookups from the local probe (cube.wgsl's probe_dir).
override LOCAL_PROBE: bool = false;
// The target is not sRGB, so encode here (a constant of the renderer's target: as a
// uniform branch it cost lavapipe about 1 ms of the sky at 1280x720).
override ENCODE_SRGB: bool = false;

@group(0) @binding(0) var<uniform> u: SkyUniforms;
@group(0) @binding(1) var env_tex: texture_cube<f32>;
@group(0) @binding(2) var env_sampler: sampler;

struct SkyOut {
    @builtin(position) position: vec4<f32>,
    // The ray, times the far point's |w|: in world space with a local probe (the box is
    // met per fragment), else in the cube's own space.
    @location(0) ray: vec3<f32>,
}

fn sky_vertex(ndc: vec2<f32>) -> SkyOut {
    var out: SkyOut;
    out.position = vec4<f32>(ndc, 1.0, 1.0);
    let far = u.inv_view_proj * vec4<f32>(ndc, 1.0, 1.0);
    let ray = (far.xyz - u.eye.xyz * far.w) * sign(far.w);
    out.ray = select(world_to_cube(env_dir(ray, u.env_rot.xy)), ray, LOCAL_PROBE);
    return out;
}

// The direction the cube is looked up along, in its own space.
fn sky_look(ray: vec3<f32>) -> vec3<f32> {
    if LOCAL_PROBE {
        return world_to_cube(env_dir(probe_dir(u.probe, true, u.eye.xyz, ray), u.env_rot.xy));
    }
    return ray;
}

@vertex
fn vs_sky(@location(0) ndc: vec2<f32>) -> SkyOut {
    return sky_vertex(ndc);
}

@fragment
fn fs_sky(in: SkyOut) -> @location(0) vec4<f32> {
    let hdr = textureSample(env_tex, env_sampler, sky_look(in.ray)).rgb;
    var c = expose_and_map(hdr, u.exposure_scale, TONEMAP);
    if ENCODE_SRGB {
        c = linear_to_srgb(c);
    }
    // A dynamic capture (TONEMAP 4) keeps one over the distance in alpha: the sky's is 0.
    return vec4<f32>(c, select(1.0, 0.0, TONEMAP == 4u));
}

// A layered frame drawn straight into a caller's pass (Renderer::draw_into: the viewer's
// egui pass), with no texture of its own between: the object's layer laid over the sky
// already drawn there, without blending. That target need not be sRGB, and blending its
// encoded values would darken the silhouette; so where the object covers a pixel only in
// part, the sky under it is looked up here and mixed in linear light, as the layer's
// composite over an sRGB target does. Pixels the object leaves out keep the sky.
// Drawn over the frame's viewport, scissored to the object's rectangle.

struct Over {
    // The layer's texel is the frame's pixel minus origin (the rectangle's corner for a
    // layer of the rectangle alone, else 0); size: the frame's, in pixels.
    origin: vec2<f32>,
    size: vec2<f32>,
}

// The layer resolved by its pass (one sample), or its samples, which this resolves.
@group(1) @binding(0) var over_layer: texture_2d<f32>;
@group(1) @binding(1) var over_samples: texture_multisampled_2d<f32>;
@group(1) @binding(2) var<uniform> over: Over;

// The samples were sRGB-encoded by the object's shader into a plain 8-bit layer.
override DECODE_SAMPLES: bool = false;

struct OverOut {
    @builtin(position) position: vec4<f32>,
    @location(0) ray: vec3<f32>,
    // The frame's texture coordinates, rows running down.
    @location(1) uv: vec2<f32>,
}

@vertex
fn vs_sky_over(@location(0) ndc: vec2<f32>) -> OverOut {
    let sky = sky_vertex(ndc);
    return OverOut(sky.position, sky.ray, vec2<f32>(0.5 * ndc.x + 0.5, 0.5 - 0.5 * ndc.y));
}

// The layer's texel under this fragment, within a layer of `dims` texels.
fn over_texel(uv: vec2<f32>, dims: vec2<u32>) -> vec2<i32> {
    let t = floor(uv * over.size) - over.origin;
    return vec2<i32>(clamp(t, vec2<f32>(0.0), vec2<f32>(dims) - 1.0));
}

// `layer` (premultiplied, linear) over the sky along `look`, encoded for the target. The
// sky is looked up with the gradients the sky's own pass had (taken where every fragment
// of the quad runs), since only partly covered pixels need it.
fn over_sky(layer: vec4<f32>, look: vec3<f32>, dx: vec3<f32>, dy: vec3<f32>) -> vec4<f32> {
    var c = layer.rgb;
    if layer.a < 1.0 {
        let hdr = textureSampleGrad(env_tex, env_sampler, look, dx, dy).rgb;
        c += (1.0 - layer.a) * expose_and_map(hdr, u.exposure_scale, TONEMAP);
    }
    if ENCODE_SRGB {
        c = linear_to_srgb(c);
    }
    return vec4<f32>(c, 1.0);
}

@fragment
fn fs_sky_over_layer(in: OverOut) -> @location(0) vec4<f32> {
    let look = sky_look(in.ray);
    let dx = dpdx(look);
    let dy = dpdy(look);
    let layer = textureLoad(over_layer, over_texel(in.uv, textureDimensions(over_layer)), 0);
    if layer.a <= 0.0 {
        discard;
    }
    return over_sky(layer, look, dx, dy);
}

// Not sharing a function with fs_sky_over_layer for the samples: naga's GLSL backend
// writes every function for each entry point, and one reading a multisampled texture
// would stop the WebGL2 entry points from translating (composite.wgsl says the same).
@fragment
fn fs_sky_over_samples(in: OverOut) -> @location(0) vec4<f32> {
    let look = sky_look(in.ray);
    let dx = dpdx(look);
    let dy = dpdy(look);
    let texel = over_texel(in.uv, textureDimensions(over_samples));
    let n = textureNumSamples(over_samples);
    var sum = vec4<f32>(0.0);
    for (var i = 0u; i < n; i += 1u) {
        var s = textureLoad(over_samples, texel, i32(i));
        if DECODE_SAMPLES {
            s = vec4<f32>(srgb_to_linear(s.rgb), s.a);
        }
        sum += s;
    }
    let layer = sum / f32(n);
    if layer.a <= 0.0 {
        discard;
    }
    return over_sky(layer, look, dx, dy);
}
