// Exact reflections of the scene's other objects (EXACT), the twin of
// envmap_core::interreflect: a reflected ray meets the built-in shapes of the scene's
// list, the nearest hit is shaded with that object's material (its Phong term, and its
// own reflection followed one surface further), up to EXACT_DEPTH surfaces, and the rest
// reads the environment along the last direction. Written with selects only, no early
// exits, so that the caller's lookup along that direction stays in uniform control flow.
// Needs: cube, material, object, ibl.

// Objects the list holds at most (envmap_core::interreflect::CAPACITY; the shader test
// checks the two agree).
const EXACT_CAPACITY: u32 = 65u;
// Surfaces a reflected ray meets at most (envmap_core::interreflect::DEPTH, set by the
// renderer).
override EXACT_DEPTH: u32 = 2u;

// One object of the list (envmap_render::uniforms::ExactObject).
struct ExactObject {
    // World to the shape's unit space.
    world_to_local: mat4x4<f32>,
    // Linear base colour (w unused).
    base_color: vec4<f32>,
    // F0 (0 with environment mapping off), shininess, specular, ambient.
    params: vec4<f32>,
    // x: 1 sphere, 2 cube, 3 plane; y: its index in the scene's list.
    shape: vec4<u32>,
}

struct ExactObjects {
    // x: how many of `objects` hold one.
    count: vec4<u32>,
    objects: array<ExactObject, EXACT_CAPACITY>,
}

@group(0) @binding(5) var<uniform> exact: ExactObjects;

// The nearest hit t > 1e-4 of o + t d with a unit shape (1 sphere, 2 cube, 3 the plane
// y = 0 within [-1, 1]) in its own space (envmap_core::Builtin::intersect): xyz the
// outward normal (unnormalised), w t, or w -1 for a miss.
fn unit_hit(shape: u32, o: vec3<f32>, d: vec3<f32>) -> vec4<f32> {
    let t_min = 1e-4;
    let miss = vec4<f32>(0.0, 0.0, 0.0, -1.0);
    // Sphere: the nearer root past t_min, else the farther.
    let a = dot(d, d);
    let hb = dot(o, d);
    let disc = hb * hb - a * (dot(o, o) - 1.0);
    let sq = sqrt(max(disc, 0.0));
    let s0 = (-hb - sq) / a;
    let s = select((-hb + sq) / a, s0, s0 > t_min);
    let sphere = select(miss, vec4<f32>(o + s * d, s), disc >= 0.0 && a != 0.0 && s > t_min);
    // Cube: the slabs' near plane past t_min, else the far one; the normal of the
    // dominant axis there.
    let inv = 1.0 / d;
    let ta = (vec3<f32>(-1.0) - o) * inv;
    let tb = (vec3<f32>(1.0) - o) * inv;
    let lo = min(ta, tb);
    let hi = max(ta, tb);
    let t_near = max(max(lo.x, lo.y), lo.z);
    let t_far = min(min(hi.x, hi.y), hi.z);
    let c = select(t_far, t_near, t_near > t_min);
    let p = abs(o + c * d);
    var n = vec3<f32>(0.0, 0.0, sign((o + c * d).z));
    if p.x >= p.y && p.x >= p.z {
        n = vec3<f32>(sign((o + c * d).x), 0.0, 0.0);
    } else if p.y >= p.z {
        n = vec3<f32>(0.0, sign((o + c * d).y), 0.0);
    }
    let cube = select(miss, vec4<f32>(n, c), t_near <= t_far && c > t_min);
    // Plane: one crossing of y = 0 inside the square.
    let t = -o.y / d.y;
    let q = o + t * d;
    let plane = select(miss, vec4<f32>(0.0, 1.0, 0.0, t), d.y != 0.0 && abs(q.x) <= 1.0 && abs(q.z) <= 1.0 && t > t_min);
    return select(select(plane, cube, shape == 2u), sphere, shape == 1u);
}

// What a reflected ray brings back: add + weight * environment(dir), the environment
// read along dir from `start` (envmap_core::interreflect::Chain).
struct Chain {
    dir: vec3<f32>,
    start: vec3<f32>,
    weight: vec3<f32>,
    add: vec3<f32>,
}

// Follow the ray from `origin` along unit `dir`, leaving the surface of the list's object
// `own`, through the objects it meets (envmap_core::interreflect::follow).
fn follow_exact(own: u32, origin: vec3<f32>, dir: vec3<f32>) -> Chain {
    var c = Chain(dir, origin, vec3<f32>(1.0), vec3<f32>(0.0));
    var skip = own;
    for (var depth = 0u; depth < EXACT_DEPTH; depth += 1u) {
        var best = vec4<f32>(0.0, 0.0, 0.0, 1e30);
        var which = 0u;
        for (var i = 0u; i < exact.count.x; i += 1u) {
            let o = exact.objects[i];
            let h = unit_hit(o.shape.x, (o.world_to_local * vec4<f32>(c.start, 1.0)).xyz, (o.world_to_local * vec4<f32>(c.dir, 0.0)).xyz);
            let nearer = h.w > 0.0 && h.w < best.w && o.shape.y != skip;
            best = select(best, h, nearer);
            which = select(which, i, nearer);
        }
        let met = best.w < 1e29;
        let o = exact.objects[which];
        // The inverse transpose of the model matrix is world_to_local transposed.
        let m = mat3x3<f32>(o.world_to_local[0].xyz, o.world_to_local[1].xyz, o.world_to_local[2].xyz);
        var n = normalize(transpose(m) * best.xyz);
        let v = -c.dir;
        // The side the ray comes from (a plane is seen from both).
        n = select(n, -n, dot(n, v) < 0.0);
        let at = c.start + best.w * c.dir;
        let f = schlick(o.params.x, max(dot(n, v), 0.0));
        var ambient = vec3<f32>(o.params.w);
        if DIFFUSE_IBL {
            ambient = irradiance_over_pi(u.sh, env_dir(n, u.env_rot.xy));
        }
        let l_d = phong_with(n, v, o.base_color.rgb, ambient, o.params.z, o.params.y);
        c.add = select(c.add, c.add + c.weight * (1.0 - f) * l_d, met);
        c.weight = select(c.weight, c.weight * f, met);
        c.start = select(c.start, at, met);
        c.dir = select(c.dir, 2.0 * dot(n, v) * n - v, met);
        skip = select(skip, o.shape.y, met);
    }
    return c;
}
