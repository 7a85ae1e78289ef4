// Skybox: the environment seen along each pixel's ray.
// Modules: cube, tonemap, colour, fullscreen.
//
// One full-screen triangle at the far plane (depth 1). Each fragment's NDC is un-projected
// through the inverse view-projection to a point on the far plane; the ray from the eye
// to that point looks up the cube map. Same maths as envmap_core::camera::RayGen::dir.
// The un-projection is done per vertex, in homogeneous coordinates: the triangle has
// w = 1 everywhere, so the interpolated 4-vector divided per fragment is exactly the
// per-fragment un-projection, for a quarter of the arithmetic.

struct SkyUniforms {
    inv_view_proj: mat4x4<f32>,
    // xyz: eye position in world space.
    eye: vec4<f32>,
    // xy: (cos, sin) of the environment's rotation about +Y.
    env_rot: vec4<f32>,
    // Stops: radiance is scaled by 2^exposure before tone mapping.
    exposure: f32,
    // 1: the target is not sRGB, so encode here.
    encode_srgb: u32,
    _pad0: u32,
    _pad1: u32,
    // With a local probe, the sky is the room around the eye, box-projected.
    probe: Probe,
}

// envmap_core::tonemap::ToneMapper::index, a pipeline constant (see reflect.wgsl).
override TONEMAP: u32 = 0u;
// Box-projected lookups from the local probe (cube.wgsl's probe_dir).
override LOCAL_PROBE: bool = false;

@group(0) @binding(0) var<uniform> u: SkyUniforms;
@group(0) @binding(1) var env_tex: texture_cube<f32>;
@group(0) @binding(2) var env_sampler: sampler;

struct SkyOut {
    @builtin(position) position: vec4<f32>,
    // inverse(view_proj) * (ndc, 1, 1): the far-plane point, not yet divided by w.
    @location(0) far: vec4<f32>,
}

@vertex
fn vs_sky(@builtin(vertex_index) index: u32) -> SkyOut {
    let ndc = fullscreen_ndc(index);
    var out: SkyOut;
    out.position = vec4<f32>(ndc, 1.0, 1.0);
    out.far = u.inv_view_proj * vec4<f32>(ndc, 1.0, 1.0);
    return out;
}

@fragment
fn fs_sky(in: SkyOut) -> @location(0) vec4<f32> {
    let dir = normalize(in.far.xyz / in.far.w - u.eye.xyz);
    let look = probe_dir(u.probe, LOCAL_PROBE, u.eye.xyz, dir);
    let hdr = textureSample(env_tex, env_sampler, world_to_cube(env_dir(look, u.env_rot.xy))).rgb;
    var c = expose_and_map(hdr, u.exposure, TONEMAP);
    if u.encode_srgb != 0u {
        c = linear_to_srgb(c);
    }
    // A dynamic capture (TONEMAP 4) keeps one over the distance in alpha: the sky's is 0.
    return vec4<f32>(c, select(1.0, 0.0, TONEMAP == 4u));
}
