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

@vertex
fn vs_sky(@location(0) ndc: vec2<f32>) -> SkyOut {
    var out: SkyOut;
    out.position = vec4<f32>(ndc, 1.0, 1.0);
    let far = u.inv_view_proj * vec4<f32>(ndc, 1.0, 1.0);
    let ray = (far.xyz - u.eye.xyz * far.w) * sign(far.w);
    out.ray = select(world_to_cube(env_dir(ray, u.env_rot.xy)), ray, LOCAL_PROBE);
    return out;
}

@fragment
fn fs_sky(in: SkyOut) -> @location(0) vec4<f32> {
    var look = in.ray;
    if LOCAL_PROBE {
        look = world_to_cube(env_dir(probe_dir(u.probe, true, u.eye.xyz, in.ray), u.env_rot.xy));
    }
    let hdr = textureSample(env_tex, env_sampler, look).rgb;
    var c = expose_and_map(hdr, u.exposure_scale, TONEMAP);
    if ENCODE_SRGB {
        c = linear_to_srgb(c);
    }
    // A dynamic capture (TONEMAP 4) keeps one over the distance in alpha: the sky's is 0.
    return vec4<f32>(c, select(1.0, 0.0, TONEMAP == 4u));
}
