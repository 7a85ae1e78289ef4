// The reflective object's uniforms, bind groups and pipeline constants, and the one
// environment lookup every part of its shader makes: what reflect.wgsl and its parts
// (ibl, dynamic, transmission) share, the twin of envmap_render::uniforms.
// Needs: cube.

struct ObjectUniforms {
    view_proj: mat4x4<f32>,
    model: mat4x4<f32>,
    // Upper 3x3: inverse transpose of the model matrix.
    normal_matrix: mat4x4<f32>,
    eye: vec4<f32>,
    // xyz: unit direction from the surface towards the light.
    light_dir: vec4<f32>,
    light_color: vec4<f32>,
    base_color: vec4<f32>,
    // xy: (cos, sin) of the environment's rotation about +Y.
    env_rot: vec4<f32>,
    // Irradiance / pi as nine SH coefficients (envmap_core::ibl::irradiance_coefficients).
    sh: array<vec4<f32>, 9>,
    shininess: f32,
    specular: f32,
    ambient: f32,
    f0: f32,
    env_mapping: u32,
    _pad2: u32,
    // 1: use the material's F0 (a glTF metallic factor) instead of `f0`.
    f0_from_model: u32,
    // 1: use the material's base colour and texture instead of `base_color`.
    material_from_model: u32,
    roughness: f32,
    // 2^exposure.
    exposure_scale: f32,
    // The roughness's level in the prefiltered chain (envmap_core::ibl::roughness_lod).
    glossy_lod: f32,
    _pad0: u32,
    // World to the shape's unit space, for its exact inner hits.
    world_to_local: mat4x4<f32>,
    // The scene's transmission.
    clear: ClearUniforms,
    // 0: a mesh (the thickness approximation), 1: the unit sphere, 2: the cube.
    shape: u32,
    exact_fresnel: u32,
    // How many of `near` hold bounds; above 8, none are known.
    near_count: u32,
    // With EXACT, this object's index in the scene's list (interreflect.wgsl).
    exact_self: u32,
    // Reflections look up box-projected from the shaded point when it is local (with a
    // dynamic cube: its capture point).
    probe: Probe,
    // With a dynamic cube, the other objects' bounding spheres about the capture point.
    near: array<vec4<f32>, 8>,
    // With a dynamic cube, its capture point.
    capture: vec4<f32>,
}

// Pipeline constants and uniform branches. A feature that is fixed for a whole draw
// and adds texture lookups or a block of arithmetic is a pipeline constant (an override),
// and the renderer builds one pipeline per combination in use: a branch on a uniform would
// do, but a CPU rasterizer such as lavapipe runs fragments in SIMD lanes under masks and
// pays for both sides (measured: the unused SH branch alone cost 14 ms of a 58 ms frame at
// 1280x720). What varies between the draws of one pipeline (a glTF primitive's own
// material and transmission: material_from_model, clear.weight), or costs a few
// instructions (the shape's exact inner hits, exact Fresnel), is a branch on a uniform.
// TONEMAP, ENCODE_SRGB and CAPTURE are output.wgsl's.
//
// Rough surfaces read the prefiltered chain with the split-sum Fresnel.
override GLOSSY: bool = false;
// Ambient light from the SH irradiance instead of a constant.
override DIFFUSE_IBL: bool = false;
// Light through the object (transmission.wgsl).
override TRANSMISSION: bool = false;
// Box-projected lookups from the local probe (cube.wgsl's probe_dir).
override LOCAL_PROBE: bool = false;
// The environment is a dynamic cube captured around the object, distances in alpha:
// reflections are depth-corrected (dynamic.wgsl).
override DYNAMIC: bool = false;
// Reflected rays meet the scene's other built-in objects first (interreflect.wgsl).
override EXACT: bool = false;
// A lookup of one tap is the device's own (cube.wgsl's footprint_lookup; the frame plan's
// DeviceLod step).
override DEVICE_LOD: bool = false;

// One glTF material (or white, for the built-in shapes).
// One transmissive material: the scene's (ObjectUniforms) or a glTF primitive's own
// (MaterialUniforms).
struct ClearUniforms {
    // xyz: each channel's index of refraction (all the same without dispersion).
    iors: vec4<f32>,
    // xyz: each channel's absorption per world unit.
    sigma: vec4<f32>,
    // The transmission weight t; 0: opaque.
    weight: f32,
    // World units of material: a thin wall, or the path through a mesh.
    thickness: f32,
    thin_walled: u32,
    // 1: trace each channel with its own index.
    dispersive: u32,
}

struct MaterialUniforms {
    // Linear RGBA base colour factor.
    base_color: vec4<f32>,
    // 0.04 + 0.96 * metallic.
    f0: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
    // The glTF material's own transmission (KHR_materials_*); weight 0: none, use the
    // scene's.
    clear: ClearUniforms,
}

@group(0) @binding(0) var<uniform> u: ObjectUniforms;
@group(0) @binding(1) var env_tex: texture_cube<f32>;
@group(0) @binding(2) var env_sampler: sampler;
@group(0) @binding(3) var prefiltered_tex: texture_cube<f32>;
// The environment itself: with a dynamic cube in env_tex, what a mirror's rays that meet
// nothing near see.
@group(0) @binding(4) var sky_tex: texture_cube<f32>;
@group(1) @binding(0) var<uniform> material: MaterialUniforms;
@group(1) @binding(1) var base_tex: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;

// Ambient + Lambert + Phong highlight of the scene's light on a surface of normal n seen
// along v, the highlight gated by N.L > 0 (envmap_core::material::phong_with_ambient).
fn phong_with(n: vec3<f32>, v: vec3<f32>, base: vec3<f32>, ambient: vec3<f32>, specular: f32, shininess: f32) -> vec3<f32> {
    let l = u.light_dir.xyz;
    let n_dot_l = dot(n, l);
    var c = ambient * base;
    if n_dot_l > 0.0 {
        let r_l = 2.0 * n_dot_l * n - l;
        let spec = specular * pow(max(dot(r_l, v), 0.0), shininess);
        c += base * u.light_color.rgb * n_dot_l + u.light_color.rgb * spec;
    }
    return c;
}

// World direction d in the environment's cube space.
fn env_cube(d: vec3<f32>) -> vec3<f32> {
    return world_to_cube(env_dir(d, u.env_rot.xy));
}

// The environment along cube-space c, whose neighbouring pixels look along c + dx and
// c + dy: the mirror lookup filtered by that footprint (cube.wgsl's footprint_lookup), or
// with GLOSSY the roughness's level of the chain (below level 1, the mirror lookup
// blended into level 1: envmap_core::ibl::sample_specular). Callable anywhere.
fn env_lookup_at(c: vec3<f32>, dx: vec3<f32>, dy: vec3<f32>) -> vec3<f32> {
    return glossy_mix(c, footprint_lookup_grad(env_tex, env_sampler, c, dx, dy, false, DEVICE_LOD));
}

// With GLOSSY, `sharp` (the mirror lookup along cube-space c) blended into the chain.
fn glossy_mix(c: vec3<f32>, sharp: vec3<f32>) -> vec3<f32> {
    if GLOSSY {
        let lod = u.glossy_lod;
        let glossy = textureSampleLevel(prefiltered_tex, env_sampler, c, max(lod, 1.0)).rgb;
        return mix(sharp, glossy, min(lod, 1.0));
    }
    return sharp;
}

// The environment along world direction d, filtered by the footprint its neighbours'
// directions give. Implicit derivatives: call in uniform control flow.
fn env_lookup(d: vec3<f32>) -> vec3<f32> {
    let c = env_cube(d);
    return glossy_mix(c, footprint_lookup(env_tex, env_sampler, c, dpdx(c), dpdy(c), false, DEVICE_LOD));
}
