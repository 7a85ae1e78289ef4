// Reflective object: L_o = F * L_m + (1 - F) * L_d.
// Modules: cube, tonemap, colour, material, refract; REFRACT_BOUNCES from Rust.
//
// Per fragment: N (interpolated, flipped on back faces), V (surface to eye),
// R = 2(N.V)N - V, L_m = the cube map along R, L_d = Phong with one directional light,
// F = Schlick with the material's F0. With environment mapping off, L_o = L_d.
// With a local probe, L_m is read box-projected from the shaded point (probe_dir);
// diffuse IBL and the refracted paths still read the environment as distant.
// Rough surfaces read the GGX-prefiltered chain at roughness * max_lod (below level 1,
// the mirror lookup blended into level 1) with the
// split-sum Fresnel; diffuse IBL takes the ambient light from spherical harmonics.
// Same maths, in the same order, as envmap_core::material, ::ibl and ::cpu.
// A glTF model brings its own base colour (factor times texture) and, optionally, F0
// from its metallic factor, through the material bind group (group 1).
// A transmissive material (TRANSMISSION) splits the unreflected light between Phong and
// the paths through the object (envmap_core::refract):
// L_o = F * L_m + (1 - F) * (t * L_t + (1 - t) * L_d), with F from the IOR.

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
    // Last level of the prefiltered chain (levels - 1).
    max_lod: f32,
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
    _pad1: u32,
    // Reflections look up box-projected from the shaded point when it is local (with a
    // dynamic cube: its capture point).
    probe: Probe,
    // With a dynamic cube, the other objects' bounding spheres about the capture point.
    near: array<vec4<f32>, 8>,
    // With a dynamic cube, its capture point.
    capture: vec4<f32>,
}

// Pipeline constants: the renderer builds one pipeline per combination in use. A branch
// on a uniform would do, but a CPU rasterizer such as lavapipe runs fragments in SIMD
// lanes under masks and pays for both sides (measured: the unused SH branch alone cost
// 14 ms of a 58 ms frame at 1280x720).
// Rough surfaces read the prefiltered chain with the split-sum Fresnel.
override GLOSSY: bool = false;
// Ambient light from the SH irradiance instead of a constant.
override DIFFUSE_IBL: bool = false;
// envmap_core::tonemap::ToneMapper::index.
override TONEMAP: u32 = 0u;
// Light through the object.
override TRANSMISSION: bool = false;
// Box-projected lookups from the local probe (cube.wgsl's probe_dir).
override LOCAL_PROBE: bool = false;
// The target is not sRGB, so encode here (a constant of the renderer's target).
override ENCODE_SRGB: bool = false;
// The environment is a dynamic cube captured at u.probe.position, distances in alpha:
// reflections are depth-corrected (depth_dir). The search's constants are
// envmap_core::probe's, set by the renderer.
override DYNAMIC: bool = false;
override DEPTH_SEARCH_STEPS: u32 = 24u;
override DEPTH_REFINE_STEPS: u32 = 8u;
override DEPTH_SEARCH_NEAR: f32 = 0.02;
override DEPTH_SEARCH_FAR: f32 = 1000.0;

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
    // In the shape's unit space: the point, and the direction from the eye to it (both
    // affine in the world position, so interpolation keeps them exact).
    @location(3) local_pos: vec3<f32>,
    @location(4) local_dir: vec3<f32>,
}

@vertex
fn vs_object(in: VertexIn) -> VertexOut {
    let world = u.model * vec4<f32>(in.position, 1.0);
    var out: VertexOut;
    out.clip = u.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = (u.normal_matrix * vec4<f32>(in.normal, 0.0)).xyz;
    out.uv = in.uv;
    out.local_pos = in.position;
    out.local_dir = in.position - (u.world_to_local * vec4<f32>(u.eye.xyz, 1.0)).xyz;
    return out;
}

// Ambient + Lambert + Phong highlight, the highlight gated by N.L > 0.
fn phong(n: vec3<f32>, v: vec3<f32>, base: vec3<f32>, ambient: vec3<f32>) -> vec3<f32> {
    let l = u.light_dir.xyz;
    let n_dot_l = dot(n, l);
    var c = ambient * base;
    if n_dot_l > 0.0 {
        let r_l = 2.0 * n_dot_l * n - l;
        let spec = u.specular * pow(max(dot(r_l, v), 0.0), u.shininess);
        c += base * u.light_color.rgb * n_dot_l + u.light_color.rgb * spec;
    }
    return c;
}

// Karis' analytic DFG fit: (A, B) with F ~ F0 * A + B (envmap_core::ibl::env_brdf_approx).
fn env_brdf_approx(roughness: f32, n_dot_v: f32) -> vec2<f32> {
    let c0 = vec4<f32>(-1.0, -0.0275, -0.572, 0.022);
    let c1 = vec4<f32>(1.0, 0.0425, 1.04, -0.04);
    let r = roughness * c0 + c1;
    let a004 = min(r.x * r.x, exp2(-9.28 * n_dot_v)) * r.x + r.y;
    return vec2<f32>(-1.04, 1.04) * a004 + r.zw;
}

// Split sum with multiple-scattering compensation (envmap_core::ibl::split_sum).
fn split_sum(f0: f32, roughness: f32, n_dot_v: f32) -> f32 {
    let ab = env_brdf_approx(roughness, n_dot_v);
    let e = max(ab.x + ab.y, 1e-4);
    return (f0 * ab.x + ab.y) * (1.0 + f0 * (1.0 / e - 1.0));
}

// Schlick plus the split sum's change from roughness 0 (envmap_core::ibl::specular_fresnel).
fn specular_fresnel(f0: f32, roughness: f32, n_dot_v: f32) -> f32 {
    let s = schlick(f0, n_dot_v);
    let nv = clamp(n_dot_v, 0.0, 1.0);
    return clamp(s + split_sum(f0, roughness, nv) - split_sum(f0, 0.0, nv), 0.0, 1.0);
}

// E(n) / pi from the nine SH coefficients (envmap_core::ibl::irradiance_over_pi).
fn irradiance_over_pi(n: vec3<f32>) -> vec3<f32> {
    let x = n.x;
    let y = n.y;
    let z = n.z;
    var e = u.sh[0].rgb * 0.282095;
    e += u.sh[1].rgb * (0.488603 * y);
    e += u.sh[2].rgb * (0.488603 * z);
    e += u.sh[3].rgb * (0.488603 * x);
    e += u.sh[4].rgb * (1.092548 * x * y);
    e += u.sh[5].rgb * (1.092548 * y * z);
    e += u.sh[6].rgb * (0.315392 * (3.0 * z * z - 1.0));
    e += u.sh[7].rgb * (1.092548 * x * z);
    e += u.sh[8].rgb * (0.546274 * (x * x - y * y));
    return max(e, vec3<f32>(0.0));
}

// The environment along world direction d: the mirror lookup, or with GLOSSY the
// roughness's level of the chain (below level 1, the mirror lookup blended into level 1:
// envmap_core::ibl::sample_specular). Implicit derivatives: call in uniform control flow.
fn env_lookup(d: vec3<f32>) -> vec3<f32> {
    let c = world_to_cube(env_dir(d, u.env_rot.xy));
    let sharp = textureSample(env_tex, env_sampler, c).rgb;
    if GLOSSY {
        let lod = u.roughness * u.max_lod;
        let glossy = textureSampleLevel(prefiltered_tex, env_sampler, c, max(lod, 1.0)).rgb;
        return mix(sharp, glossy, min(lod, 1.0));
    }
    return sharp;
}

// Where the ray from world point p along world unit d leaves the built-in shape:
// xyz the outward world normal, w the distance (-1: a miss).
fn inner_hit(p: vec3<f32>, d: vec3<f32>) -> vec4<f32> {
    let lo = (u.world_to_local * vec4<f32>(p, 1.0)).xyz;
    let ld = (u.world_to_local * vec4<f32>(d, 0.0)).xyz;
    let h = unit_exit(u.shape, lo, ld);
    return vec4<f32>(normalize((u.normal_matrix * vec4<f32>(h.xyz, 0.0)).xyz), h.w);
}

// What the light entering at p (normal n facing the viewer, v towards the eye) brings
// out along channel ch's path: xyz L_t (all three channels, of which a dispersive
// caller keeps ch), w F at the entry, as envmap_core::refract::trace and the CPU
// reference sum it. Every lookup is made, weighted 0 where unused, so that all stay in
// uniform control flow.
fn transmitted(k: ClearUniforms, ch: u32, p: vec3<f32>, n: vec3<f32>, v: vec3<f32>, r: vec3<f32>) -> vec4<f32> {
    let ior = k.iors[ch];
    // Absorption tints each channel, whichever index's path this is.
    let sigma = k.sigma.xyz;
    let exact = u.exact_fresnel != 0u;
    let cos_v = clamp(dot(n, v), 0.0, 1.0);
    let f_in = interface_fresnel(exact, cos_v, 1.0, ior);
    var l_t = vec3<f32>(0.0);
    if k.thin_walled != 0u {
        // Parallel faces: the series of bounces between them, out the back along -v and
        // out the front along R.
        let sin2_t = (1.0 - cos_v * cos_v) / (ior * ior);
        let cos_t = sqrt(max(1.0 - sin2_t, 1e-4));
        let a = exp(-sigma * k.thickness / cos_t);
        let series = 1.0 / max(vec3<f32>(1.0) - f_in * f_in * a * a, vec3<f32>(1e-6));
        l_t = (1.0 - f_in) * a * series * env_lookup(-v) + (1.0 - f_in) * f_in * a * a * series * env_lookup(r);
    } else {
        let t1 = refract_dir(-v, n, 1.0 / ior);
        let into = select(-v, t1.xyz, t1.w > 0.5);
        if u.shape == 0u {
            l_t = exp(-sigma * k.thickness) * env_lookup(into);
        } else {
            var pos = p;
            var dir = into;
            var thr = vec3<f32>(1.0);
            var inside = true;
            for (var b = 0u; b < REFRACT_BOUNCES; b += 1u) {
                let h = inner_hit(pos, dir);
                // A miss (only by rounding) ends the path, as the CPU's does.
                inside = inside && h.w > 0.0;
                let dist = select(0.0, h.w, inside);
                let reach = thr * exp(-sigma * dist);
                let n_out = h.xyz;
                let f = interface_fresnel(exact, dot(dir, n_out), ior, 1.0);
                let inner = dir - 2.0 * dot(dir, n_out) * n_out;
                let out = refract_dir(dir, -n_out, ior);
                let w = select(vec3<f32>(0.0), reach * (1.0 - f), inside);
                l_t += w * env_lookup(select(inner, out.xyz, out.w > 0.5));
                thr = select(thr, reach * f, inside);
                pos = select(pos, pos + dist * dir, inside);
                dir = select(dir, inner, inside);
            }
            // What is still inside, looked up along where it is going.
            l_t += thr * env_lookup(dir);
        }
    }
    return vec4<f32>(l_t, f_in);
}

// Whether x (from the capture point) lies behind (> 0) or in front of (< 0) what a dynamic
// cube shows in its direction: the cube's alpha holds one over the distance, 0 for the sky.
fn behind(x: vec3<f32>, rot: vec2<f32>) -> f32 {
    return length(x) * textureSampleLevel(env_tex, env_sampler, world_to_cube(env_dir(x, rot)), 0.0).a - 1.0;
}

// The direction to read a dynamic cube in for a reflection from o (relative to the capture
// point) along r: points along the ray, spaced geometrically, against the distances the
// cube stores, the first behind them bisected with the one before, then one secant step
// (envmap_core::probe::depth_corrected, the same steps). w is 0 where the ray meets
// nothing the cube shows but the sky (xyz is r then).
fn depth_dir(o: vec3<f32>, r: vec3<f32>, rot: vec2<f32>) -> vec4<f32> {
    // A ray that meets no other object's bounds misses at once.
    if u.near_count <= 8u {
        var meets = false;
        for (var k = 0u; k < u.near_count; k += 1u) {
            let q = o - u.near[k].xyz;
            let b = dot(q, r);
            let c = dot(q, q) - u.near[k].w * u.near[k].w;
            meets = meets || c <= 0.0 || (b < 0.0 && b * b >= c);
        }
        if !meets {
            return vec4<f32>(r, 0.0);
        }
    }
    let ratio = pow(DEPTH_SEARCH_FAR / DEPTH_SEARCH_NEAR, 1.0 / f32(DEPTH_SEARCH_STEPS));
    var t0 = 0.0;
    var f0 = behind(o, rot);
    var t1 = DEPTH_SEARCH_NEAR;
    var f1 = 0.0;
    var hit = false;
    for (var i = 0u; i < DEPTH_SEARCH_STEPS; i += 1u) {
        let x = o + t1 * r;
        f1 = behind(x, rot);
        if f1 > 0.0 {
            hit = true;
            break;
        }
        t0 = t1;
        f0 = f1;
        t1 *= ratio;
    }
    if !hit {
        return vec4<f32>(r, 0.0);
    }
    var t = t0;
    {
        var a = t0;
        var fa = f0;
        var b = t1;
        var fb = f1;
        for (var j = 0u; j < DEPTH_REFINE_STEPS; j += 1u) {
            let m = 0.5 * (a + b);
            let x = o + m * r;
            let fm = behind(x, rot);
            if fm > 0.0 {
                b = m;
                fb = fm;
            } else {
                a = m;
                fa = fm;
            }
        }
        t = clamp(b - fb * (b - a) / (fb - fa), a, b);
    }
    return vec4<f32>(o + t * r, 1.0);
}

// A shaded point: world position and unit outward normal.
struct Surface {
    pos: vec3<f32>,
    normal: vec3<f32>,
}

// The built-in sphere is drawn as a 64 x 32 mesh whose flat facets lie inside the unit
// sphere. Its point is where the eye's ray through the facet's point meets the sphere
// itself (the nearer meeting for a front face, the farther for a back face), as the CPU
// reference and the ray tracer shade it: near the rim, the facet's own point and
// interpolated normal reflect a visibly different direction (measured against the ray
// tracer at 1280x720, mean FLIP over the mirror: two spheres 0.034 -> 0.028, a mirror
// sphere in builtin:room 0.040-0.043 -> 0.017-0.020).
fn on_sphere(in: VertexOut, n_mesh: vec3<f32>, front: bool) -> Surface {
    // p + s d for the facet's point p: p lies within the sphere, so |p + s d| = 1 has a
    // root on either side of s = 0. The same s moves the world point along its own ray.
    let p = in.local_pos;
    let d = in.local_dir;
    let a = dot(d, d);
    let b = dot(p, d);
    let disc = b * b - a * (dot(p, p) - 1.0);
    if disc <= 0.0 || a <= 0.0 {
        return Surface(in.world_pos, n_mesh);
    }
    let s = (-b + select(sqrt(disc), -sqrt(disc), front)) / a;
    let world = in.world_pos + s * (in.world_pos - u.eye.xyz);
    return Surface(world, normalize((u.normal_matrix * vec4<f32>(p + s * d, 0.0)).xyz));
}

@fragment
fn fs_object(in_mesh: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var in = in_mesh;
    var n_geom = normalize(in.normal);
    if u.shape == 1u {
        let on = on_sphere(in, n_geom, front);
        in.world_pos = on.pos;
        n_geom = on.normal;
    }
    let n = select(-n_geom, n_geom, front);
    let v = normalize(u.eye.xyz - in.world_pos);
    let r = 2.0 * dot(n, v) * n - v;
    // What the reflection reads: R itself, or box-projected from this point, or
    // depth-corrected in a dynamic cube.
    let r_probe = probe_dir(u.probe, LOCAL_PROBE, in.world_pos, r);
    var r_env = r_probe;
    var near = true;
    if DYNAMIC {
        let d = depth_dir(in.world_pos - u.capture.xyz, r, u.env_rot.xy);
        r_env = d.xyz;
        near = d.w > 0.5;
    }
    let n_dot_v = max(dot(n, v), 0.0);
    let rot = u.env_rot.xy;
    let texel = textureSample(base_tex, base_sampler, in.uv).rgb;
    let base = select(u.base_color.rgb, material.base_color.rgb * texel, u.material_from_model != 0u);
    let f0 = select(u.f0, material.f0, u.f0_from_model != 0u);
    var l_m: vec3<f32>;
    var f: f32;
    // A branch on a pipeline constant: the implicit-derivative sample stays in uniform
    // control flow.
    if GLOSSY {
        // The roughness's level of the chain; below level 1, the mirror lookup (filtered
        // by derivatives) blended into level 1 (envmap_core::ibl::sample_specular).
        let c = world_to_cube(env_dir(r_env, rot));
        let lod = u.roughness * u.max_lod;
        let sharp = textureSample(env_tex, env_sampler, c).rgb;
        let glossy = textureSampleLevel(prefiltered_tex, env_sampler, c, max(lod, 1.0)).rgb;
        l_m = mix(sharp, glossy, min(lod, 1.0));
        f = specular_fresnel(f0, u.roughness, n_dot_v);
    } else {
        l_m = textureSample(env_tex, env_sampler, world_to_cube(env_dir(r_env, rot))).rgb;
        if DYNAMIC {
            // Both sampled, so that each lookup's derivatives stay whole across the quad.
            let far = textureSample(sky_tex, env_sampler, world_to_cube(env_dir(r_probe, rot))).rgb;
            l_m = select(far, l_m, near);
        }
        f = schlick(f0, n_dot_v);
    }
    var ambient = vec3<f32>(u.ambient);
    if DIFFUSE_IBL {
        ambient = irradiance_over_pi(env_dir(n, rot));
    }
    let l_d = phong(n, v, base, ambient);
    var c = l_d;
    // The primitive's own transmission, or the scene's (both uniform per draw, so the
    // branch below keeps the lookups in uniform control flow).
    var clear = u.clear;
    if u.material_from_model != 0u && material.clear.weight > 0.0 {
        clear = material.clear;
    }
    if TRANSMISSION && clear.weight > 0.0 {
        // Each channel's path with dispersion; without, the green index's for all. F
        // comes from the index, with the split sum's roughness change (envmap_core::cpu).
        let nv = clamp(n_dot_v, 0.0, 1.0);
        let dispersive = clear.dispersive != 0u;
        for (var i = 0u; i < select(1u, 3u, dispersive); i += 1u) {
            let ch = select(1u, i, dispersive);
            let tr = transmitted(clear, ch, in.world_pos, n, v, r);
            var fc = tr.w;
            if GLOSSY {
                let f0c = f0_from_ior(1.0, clear.iors[ch]);
                fc = clamp(fc + split_sum(f0c, u.roughness, nv) - split_sum(f0c, 0.0, nv), 0.0, 1.0);
            }
            let mixed = fc * l_m + (1.0 - fc) * (clear.weight * tr.xyz + (1.0 - clear.weight) * l_d);
            if dispersive {
                c[i] = mixed[i];
            } else {
                c = mixed;
            }
        }
    } else if u.env_mapping != 0u {
        c = f * l_m + (1.0 - f) * l_d;
    }
    c = expose_and_map(c, u.exposure_scale, TONEMAP);
    if ENCODE_SRGB {
        c = linear_to_srgb(c);
    }
    if TONEMAP == 4u {
        // A dynamic capture: alpha holds one over the distance from the capture point.
        return vec4<f32>(c, 1.0 / max(length(in.world_pos - u.eye.xyz), 1e-6));
    }
    return vec4<f32>(c, 1.0);
}
