// Reflection probes blended per pixel (envmap_core::probes, the rule in its module doc:
// URP's Forward+, and a step of envmap's own for probes searched by depth). The probes
// come ordered from the CPU (importance down, then the smaller influence box); a pixel
// walks them and the first two with a non-zero factor share the weight, the rest going to
// the distant environment. Each probe's lookup is box-projected from the shaded point by
// its proxy box, or searched against the distances its cube keeps, and reads its own
// cube, or for a rough surface its own prefiltered chain.
// Needs: cube, object, dynamic.

struct BlendProbe {
    // xyz: the capture point; w: the levels of its prefiltered chain.
    position: vec4<f32>,
    // xyz: the proxy box's lower corner; w: 1 where lookups are searched by depth
    // (Parallax::Depth: the cube's alpha holds the distances), 0 box-projected.
    proxy_min: vec4<f32>,
    proxy_max: vec4<f32>,
    influence_min: vec4<f32>,
    influence_max: vec4<f32>,
    // xyz: the blend distance per axis.
    blend: vec4<f32>,
}

struct ProbeSet {
    // x: how many probes (0 to 4); y: 1 to draw the weights instead (probe_weights_colour).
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
// Some of them are searched by depth (Parallax::Depth): a constant, since the search behind
// a uniform branch alone doubled lavapipe's frame for box-projected probes.
override PROBE_DEPTH: bool = false;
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

// The cube-space direction probe k (its cube `tex`) reads for a ray from p along d (xyz),
// and whether it saw what the ray meets (w: 1, or 0; ReflectionProbe::lookup): box-
// projected by its proxy box, or searched against the distances in the cube's alpha
// (probes are captured in world space, unturned).
fn probe_cube(k: BlendProbe, tex: texture_cube<f32>, p: vec3<f32>, d: vec3<f32>) -> vec4<f32> {
    if PROBE_DEPTH && k.proxy_min.w > 0.5 {
        let hit = depth_search(tex, p - k.position.xyz, d, vec2<f32>(1.0, 0.0));
        return vec4<f32>(world_to_cube(hit.xyz), select(1.0, 0.0, hit.w > 1.5));
    }
    return vec4<f32>(world_to_cube(probe_dir(Probe(k.position, k.proxy_min, k.proxy_max), true, p, d)), 1.0);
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

// Probe slot k's part of the blend at p along d: its weight by the rule, given what the
// probes before it took (`taken`, `blended`), and its lookup times that weight. Each slot
// is its own call with a constant index: an array of probes copied out of the uniform
// block, or indexed in a loop, spilled to memory on lavapipe and tripled the frame.
struct Part {
    // The first and second blended probes: their lookups (rgb) and weights (a).
    first: vec4<f32>,
    second: vec4<f32>,
    // Whether each saw what the ray meets (1 or 0).
    seen: vec2<f32>,
    taken: f32,
    blended: u32,
}

fn no_part() -> Part {
    return Part(vec4<f32>(0.0), vec4<f32>(0.0), vec2<f32>(1.0), 0.0, 0u);
}

fn probe_weight(k: BlendProbe, p: vec3<f32>, at: Part) -> f32 {
    let f = probe_factor(k, p);
    return select(0.0, min(f, 1.0 - at.taken), f > 0.0 && at.blended < 2u && at.taken < 1.0);
}

fn with_part(at: Part, w: f32, lookup: vec3<f32>, seen: f32) -> Part {
    if w <= 0.0 {
        return at;
    }
    var next = at;
    if at.blended == 0u {
        next.first = vec4<f32>(lookup, w);
        next.seen.x = seen;
    } else {
        next.second = vec4<f32>(lookup, w);
        next.seen.y = seen;
    }
    next.taken += w;
    next.blended += 1u;
    return next;
}

// The blended probes' part (Blend::mixed): each lookup times its weight, except that
// where one of two did not see what the ray meets and the other did, the one that did
// takes both weights (the rule's step 5).
fn part_sum(at: Part) -> vec3<f32> {
    if at.blended == 2u && at.seen.x != at.seen.y {
        return select(at.second.rgb, at.first.rgb, at.seen.x > 0.5) * (at.first.a + at.second.a);
    }
    return at.first.rgb * at.first.a + at.second.rgb * at.second.a;
}

// Probe k's part added to `at`: its direction and derivatives (call in uniform control
// flow), its weight by the rule, and its texels read only where that weight is not zero.
fn probe_slot(k: BlendProbe, tex: texture_cube<f32>, chain: texture_cube<f32>, p: vec3<f32>, d: vec3<f32>, at: Part) -> Part {
    let c = probe_cube(k, tex, p, d);
    let dx = dpdx(c.xyz);
    let dy = dpdy(c.xyz);
    let w = probe_weight(k, p, at);
    var l = vec3<f32>(0.0);
    if w > 0.0 {
        l = probe_lookup(tex, chain, k.position.w, c.xyz, dx, dy);
    }
    return with_part(at, w, l, c.w);
}

// The reflection at p along d, `sky` being the distant environment's: the probes blended
// over it by the rule. Takes derivatives (in branches on the probe count, which is
// uniform): call in uniform control flow.
fn blend_probes(p: vec3<f32>, d: vec3<f32>, sky: vec3<f32>) -> vec3<f32> {
    let n = probe_set.count.x;
    var at = no_part();
    if n > 0u {
        at = probe_slot(probe_set.probes[0], probe0_tex, probe0_chain, p, d, at);
    }
    if n > 1u {
        at = probe_slot(probe_set.probes[1], probe1_tex, probe1_chain, p, d, at);
    }
    if n > 2u {
        at = probe_slot(probe_set.probes[2], probe2_tex, probe2_chain, p, d, at);
    }
    if n > 3u {
        at = probe_slot(probe_set.probes[3], probe3_tex, probe3_chain, p, d, at);
    }
    return part_sum(at) + sky * (1.0 - at.taken);
}

// The overlay of which probes light p and how much (the viewer's "Show probe weights"):
// each ordered probe's colour (red, green, blue, yellow) times its weight, the sky's share
// grey. Arithmetic only, a debugging view: callable anywhere.
fn probe_weights_colour(p: vec3<f32>) -> vec3<f32> {
    var at = no_part();
    for (var i = 0u; i < min(probe_set.count.x, 4u); i += 1u) {
        let colour = select(
            select(vec3<f32>(1.0, 0.9, 0.1), vec3<f32>(0.2, 0.3, 1.0), i == 2u),
            select(vec3<f32>(0.1, 1.0, 0.1), vec3<f32>(1.0, 0.1, 0.1), i == 0u),
            i < 2u,
        );
        at = with_part(at, probe_weight(probe_set.probes[i], p, at), colour, 1.0);
    }
    return part_sum(at) + vec3<f32>(0.25) * (1.0 - at.taken);
}
