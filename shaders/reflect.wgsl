// Reflective object: L_o = F * L_m + (1 - F) * L_d.
//
// Per fragment: N (interpolated, flipped on back faces), V (surface to eye),
// R = 2(N.V)N - V, L_m = the cube map along R, L_d = Phong with one directional light,
// F = Schlick with the material's F0. With environment mapping off, L_o = L_d.
// Same maths, in the same order, as envmap_core::material and envmap_core::cpu.
// A glTF model brings its own base colour (factor times texture) and, optionally, F0
// from its metallic factor, through the material bind group (group 1).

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
    shininess: f32,
    specular: f32,
    ambient: f32,
    f0: f32,
    env_mapping: u32,
    encode_srgb: u32,
    // 1: use the material's F0 (a glTF metallic factor) instead of `f0`.
    f0_from_model: u32,
    // 1: use the material's base colour and texture instead of `base_color`.
    material_from_model: u32,
}

// One glTF material (or white, for the built-in shapes).
struct MaterialUniforms {
    // Linear RGBA base colour factor.
    base_color: vec4<f32>,
    // 0.04 + 0.96 * metallic.
    f0: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
}

@group(0) @binding(0) var<uniform> u: ObjectUniforms;
@group(0) @binding(1) var env_tex: texture_cube<f32>;
@group(0) @binding(2) var env_sampler: sampler;
@group(1) @binding(0) var<uniform> material: MaterialUniforms;
@group(1) @binding(1) var base_tex: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
}

@vertex
fn vs_object(in: VertexIn) -> VertexOut {
    let world = u.model * vec4<f32>(in.position, 1.0);
    var out: VertexOut;
    out.clip = u.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = (u.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz;
    out.uv = in.uv;
    return out;
}

fn world_to_cube(d: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(d.x, d.y, -d.z);
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = x * 12.92;
    let hi = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, x <= vec3<f32>(0.0031308));
}

// Schlick: F0 + (1 - F0)(1 - cos)^5, cos = max(N.V, 0).
fn schlick(f0: f32, n_dot_v: f32) -> f32 {
    let m = 1.0 - clamp(n_dot_v, 0.0, 1.0);
    let m2 = m * m;
    return f0 + (1.0 - f0) * m2 * m2 * m;
}

// Ambient + Lambert + Phong highlight, the highlight gated by N.L > 0.
fn phong(n: vec3<f32>, v: vec3<f32>, base: vec3<f32>) -> vec3<f32> {
    let l = u.light_dir.xyz;
    let n_dot_l = dot(n, l);
    var c = u.ambient * base;
    if n_dot_l > 0.0 {
        let r_l = 2.0 * n_dot_l * n - l;
        let spec = u.specular * pow(max(dot(r_l, v), 0.0), u.shininess);
        c += base * u.light_color.rgb * n_dot_l + u.light_color.rgb * spec;
    }
    return c;
}

@fragment
fn fs_object(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let n_geom = normalize(in.normal);
    let n = select(-n_geom, n_geom, front);
    let v = normalize(u.eye.xyz - in.world_pos);
    let r = 2.0 * dot(n, v) * n - v;
    // Sampled in uniform control flow, so implicit derivatives pick the mip level.
    let l_m = textureSample(env_tex, env_sampler, world_to_cube(r)).rgb;
    let texel = textureSample(base_tex, base_sampler, in.uv).rgb;
    let base = select(u.base_color.rgb, material.base_color.rgb * texel, u.material_from_model != 0u);
    let f0 = select(u.f0, material.f0, u.f0_from_model != 0u);
    let l_d = phong(n, v, base);
    let f = schlick(f0, max(dot(n, v), 0.0));
    var c = l_d;
    if u.env_mapping != 0u {
        c = f * l_m + (1.0 - f) * l_d;
    }
    if u.encode_srgb != 0u {
        c = linear_to_srgb(c);
    }
    return vec4<f32>(c, 1.0);
}
