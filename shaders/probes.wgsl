// Reflection probes blended per pixel (envmap_core::probes, the rule in its module doc:
// URP's Forward+). The probes come ordered from the CPU (importance down, then the
// smaller influence box); a pixel walks them and the first two with a non-zero factor
// share the weight, the rest going to the distant environment. Each probe's lookup is
// box-projected from the shaded point by its proxy box and reads its own cube, or for a
// rough surface its own prefiltered chain.
// Needs: cube, object.

struct BlendProbe {
    // xyz: the capture point; w: the levels of its prefiltered chain.
    position: vec4<f32>,
    proxy_min: vec4<f32>,
    proxy_max: vec4<f32>,
    influence_min: vec4<f32>,
    influence_max: vec4<f32>,
    // xyz: the blend distance per axis.
    blend: vec4<f32>,
}

struct ProbeSet {
    // x: how many probes (0 to 4).
    count: vec4<u32>,
    probes: array<BlendProbe, 4>,
}

@group(2) @binding(0) var<uniform> probe_set: ProbeSet;
@group(2) @binding(1) var probe0_tex: texture_cube<f32>;
@group(2) @binding(2) var probe0_chain: texture_cube<f32>;
@group(2) @binding(3) var probe1_tex: texture_cube<f32>;
@group(2) @binding(4) var probe1_chain: texture_cube<f32>;
@group(2) @binding(5) var probe2_tex: texture_cube<f32>;
@group(2) @binding(6) var probe2_chain: texture_cube<f32>;
@group(2) @binding(7) var probe3_tex: texture_cube<f32>;
@group(2) @binding(8) var probe3_chain: texture_cube<f32>;

// Reflections blend the scene's probes (the scene has some, and they are given).
override PROBES: bool = false;
// envmap_core::ibl::LEVEL_POWER: level i of n holds roughness (i / (n - 1))^power.
override LEVEL_POWER: f32 = 1.3;

// Probe k's blend factor at p (ReflectionProbe::factor): per axis the distance to the
// nearer influence face over the blend distance, clamped, the smallest; 0 outside.
fn probe_factor(k: BlendProbe, p: vec3<f32>) -> f32 {
    let inside = min(p - k.influence_min.xyz, k.influence_max.xyz - p);
    let b = k.blend.xyz;
    let f = select(vec3<f32>(1.0), min(inside / max(b, vec3<f32>(1e-30)), vec3<f32>(1.0)), b > vec3<f32>(0.0));
    return select(min(min(f.x, f.y), f.z), 0.0, min(min(inside.x, inside.y), inside.z) < 0.0);
}

// The cube-space direction probe k reads for a ray from p along d (probe_dir with its
// proxy box; probes are captured in world space, unturned).
fn probe_cube(k: BlendProbe, p: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    return world_to_cube(probe_dir(Probe(k.position, k.proxy_min, k.proxy_max), true, p, d));
}

// One probe's lookup along cube-space c with neighbours' c + dx and c + dy: the mirror
// footprint, or with GLOSSY the roughness's level of its own chain (glossy_mix's rule,
// at the level its chain gives: envmap_core::ibl::sample_specular). Explicit gradients
// only: callable under the weight's branch.
fn probe_lookup(tex: texture_cube<f32>, chain: texture_cube<f32>, levels: f32, c: vec3<f32>, dx: vec3<f32>, dy: vec3<f32>) -> vec3<f32> {
    let sharp = footprint_lookup_grad(tex, env_sampler, c, dx, dy, false, DEVICE_LOD);
    if GLOSSY {
        let lod = pow(clamp(u.roughness, 0.0, 1.0), 1.0 / LEVEL_POWER) * max(levels - 1.0, 0.0);
        let glossy = textureSampleLevel(chain, env_sampler, c, max(lod, 1.0)).rgb;
        return mix(sharp, glossy, min(lod, 1.0));
    }
    return sharp;
}

// The reflection at p along d, `sky` being the distant environment's: the probes blended
// over it by the rule. Takes derivatives: call in uniform control flow.
fn blend_probes(p: vec3<f32>, d: vec3<f32>, sky: vec3<f32>) -> vec3<f32> {
    let s = probe_set.probes;
    let n = probe_set.count.x;
    // Each probe's direction and its derivatives, in uniform control flow.
    var c: array<vec3<f32>, 4>;
    var dx: array<vec3<f32>, 4>;
    var dy: array<vec3<f32>, 4>;
    for (var i = 0u; i < 4u; i += 1u) {
        c[i] = probe_cube(s[i], p, d);
    }
    dx[0] = dpdx(c[0]);
    dy[0] = dpdy(c[0]);
    dx[1] = dpdx(c[1]);
    dy[1] = dpdy(c[1]);
    dx[2] = dpdx(c[2]);
    dy[2] = dpdy(c[2]);
    dx[3] = dpdx(c[3]);
    dy[3] = dpdy(c[3]);
    var w = vec4<f32>(0.0);
    var taken = 0.0;
    var blended = 0u;
    for (var i = 0u; i < min(n, 4u); i += 1u) {
        if blended == 2u || taken >= 1.0 {
            break;
        }
        let f = probe_factor(s[i], p);
        if f > 0.0 {
            w[i] = min(f, 1.0 - taken);
            taken += w[i];
            blended += 1u;
        }
    }
    var sum = sky * (1.0 - taken);
    if w[0] > 0.0 {
        sum += w[0] * probe_lookup(probe0_tex, probe0_chain, s[0].position.w, c[0], dx[0], dy[0]);
    }
    if w[1] > 0.0 {
        sum += w[1] * probe_lookup(probe1_tex, probe1_chain, s[1].position.w, c[1], dx[1], dy[1]);
    }
    if w[2] > 0.0 {
        sum += w[2] * probe_lookup(probe2_tex, probe2_chain, s[2].position.w, c[2], dx[2], dy[2]);
    }
    if w[3] > 0.0 {
        sum += w[3] * probe_lookup(probe3_tex, probe3_chain, s[3].position.w, c[3], dx[3], dy[3]);
    }
    return sum;
}
