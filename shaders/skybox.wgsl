// Skybox: the environment seen along each pixel's ray.
// Modules: cube, tonemap, colour, output, layer.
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

// Box-projected lookups from the local probe (cube.wgsl's probe_dir), a pipeline constant
// (object.wgsl gives the rule). TONEMAP, ENCODE_SRGB and CAPTURE are output.wgsl's.
override LOCAL_PROBE: bool = false;
// The footprint's taps (cube.wgsl's footprint_taps). Off where the renderer's frame plan
// finds every sky pixel magnified and round (its MagnifiedSky step): one tap is then all
// the footprint would take, and the sky is the device's own biased lookup.
override SKY_TAPS: bool = true;
// A single tap is the device's own lookup (cube.wgsl's footprint_lookup; the frame plan's
// DeviceLod step).
override DEVICE_LOD: bool = false;

// The sky along cube-space `look`, whose own derivatives are dx and dy: call in uniform
// control flow.
fn sky_sample(look: vec3<f32>, dx: vec3<f32>, dy: vec3<f32>) -> vec3<f32> {
    if SKY_TAPS || !DEVICE_LOD {
        return footprint_lookup(env_tex, env_sampler, look, dx, dy, true, DEVICE_LOD);
    }
    return textureSampleBias(env_tex, env_sampler, look, FOOTPRINT_BIAS).rgb;
}

// The same with the neighbours' looks given: callable anywhere.
fn sky_sample_grad(look: vec3<f32>, dx: vec3<f32>, dy: vec3<f32>) -> vec3<f32> {
    if SKY_TAPS || !DEVICE_LOD {
        return footprint_lookup_grad(env_tex, env_sampler, look, dx, dy, true, DEVICE_LOD);
    }
    return textureSampleGrad(env_tex, env_sampler, look, dx * FOOTPRINT_SCALE, dy * FOOTPRINT_SCALE).rgb;
}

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
    let look = sky_look(in.ray);
    let hdr = sky_sample(look, dpdx(look), dpdy(look));
    let c = encoded(displayed(hdr, u.exposure_scale));
    // A dynamic capture keeps one over the distance in alpha: the sky's is 0.
    return vec4<f32>(c, select(1.0, 0.0, CAPTURE));
}

// A layered frame drawn straight into a caller's pass (Renderer::draw_into: the viewer's
// egui pass), with no texture of its own between: the object's layer laid over the sky
// already drawn there, without blending. That target need not be sRGB, and blending its
// encoded values would darken the silhouette; so where the object covers a pixel only in
// part, the sky under it is looked up here and mixed in linear light, as the layer's
// composite over an sRGB target does. Pixels the object leaves out keep the sky.
// Drawn over the frame's viewport, scissored to the object's rectangle.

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

// `layer` (premultiplied, linear) over the sky along `look`, encoded for the target. The
// sky is looked up with the footprint the sky's own pass had (taken where every fragment
// of the quad runs), since only partly covered pixels need it.
fn over_sky(layer: vec4<f32>, look: vec3<f32>, dx: vec3<f32>, dy: vec3<f32>) -> vec4<f32> {
    var c = layer.rgb;
    if layer.a < 1.0 {
        let hdr = sky_sample_grad(look, dx, dy);
        c += (1.0 - layer.a) * displayed(hdr, u.exposure_scale);
    }
    return vec4<f32>(encoded(c), 1.0);
}

// `layer` (the layer's texel under this fragment) over the sky: pixels it leaves out keep
// the sky already drawn. The gradients are taken before the discard, where every fragment
// of the quad runs.
fn sky_over(in: OverOut, layer: vec4<f32>) -> vec4<f32> {
    let look = sky_look(in.ray);
    let dx = dpdx(look);
    let dy = dpdy(look);
    if layer.a <= 0.0 {
        discard;
    }
    return over_sky(layer, look, dx, dy);
}

@fragment
fn fs_sky_over_layer(in: OverOut) -> @location(0) vec4<f32> {
    return sky_over(in, layer_resolved_at(in.uv));
}

// The layer's samples, averaged (WebGPU and native only: GLSL ES 3.00 has no multisampled
// textures).
@fragment
fn fs_sky_over_samples(in: OverOut) -> @location(0) vec4<f32> {
    return sky_over(in, layer_samples_at(in.uv));
}
