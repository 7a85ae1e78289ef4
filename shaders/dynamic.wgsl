// Dynamic reflections: where a reflected ray meets what a dynamic cube map captured around
// the object, found against the distances the cube stores (DYNAMIC), the twin of
// envmap_core::probe::depth_corrected; probes searched by depth (probes.wgsl) take the same
// search. Part of the object's shader: it reads its uniforms and cube (object.wgsl).
// Needs: cube, object.

// The search's constants are envmap_core::probe's, set by the renderer.
override DEPTH_SEARCH_STEPS: u32 = 24u;
override DEPTH_REFINE_STEPS: u32 = 8u;
override DEPTH_SEARCH_NEAR: f32 = 0.02;
override DEPTH_SEARCH_FAR: f32 = 1000.0;
override DEPTH_EDGE: f32 = 10.0;

// Whether x (from the capture point) lies behind (> 0) or in front of (< 0) what cube `tex`
// shows in its direction (turned by rot): its alpha holds one over the distance, 0 for the
// sky (a dynamic cube, or a probe's bake).
fn behind(tex: texture_cube<f32>, x: vec3<f32>, rot: vec2<f32>) -> f32 {
    return length(x) * textureSampleLevel(tex, env_sampler, world_to_cube(env_dir(x, rot)), 0.0).a - 1.0;
}

// The direction to read a dynamic cube in for a reflection from o (relative to the capture
// point) along r: depth_search, after the bounds of the other objects (a ray that meets
// none misses at once).
fn depth_dir(o: vec3<f32>, r: vec3<f32>, rot: vec2<f32>) -> vec4<f32> {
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
    return depth_search(env_tex, o, r, rot);
}

// Where a ray from o (relative to the capture point) along r meets what cube `tex` shows,
// by the distances in its alpha: points along the ray, spaced geometrically, against the
// distances the cube stores, the first behind them bisected with the one before, then one
// secant step (envmap_core::probe::depth_search, the same steps). w is 0 where the ray
// meets nothing the cube shows but the sky (xyz is r then), 1 where the search closed on a
// surface the capture point saw, 2 where it did not (DepthHit::seen: on a jump in the
// stored distance, or from a point hidden from the capture point).
fn depth_search(tex: texture_cube<f32>, o: vec3<f32>, r: vec3<f32>, rot: vec2<f32>) -> vec4<f32> {
    let ratio = pow(DEPTH_SEARCH_FAR / DEPTH_SEARCH_NEAR, 1.0 / f32(DEPTH_SEARCH_STEPS));
    var t0 = 0.0;
    var f0 = behind(tex, o, rot);
    var t1 = DEPTH_SEARCH_NEAR;
    var f1 = 0.0;
    var hit = false;
    for (var i = 0u; i < DEPTH_SEARCH_STEPS; i += 1u) {
        let x = o + t1 * r;
        f1 = behind(tex, x, rot);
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
    var a = t0;
    var fa = f0;
    var b = t1;
    var fb = f1;
    for (var j = 0u; j < DEPTH_REFINE_STEPS; j += 1u) {
        let m = 0.5 * (a + b);
        let x = o + m * r;
        let fm = behind(tex, x, rot);
        if fm > 0.0 {
            b = m;
            fb = fm;
        } else {
            a = m;
            fa = fm;
        }
    }
    let t = clamp(b - fb * (b - a) / (fb - fa), a, b);
    // Seen (DepthHit::seen): a true bracket on one surface, the nearness changing between
    // its ends at most DEPTH_EDGE times the angle between them (on_surface).
    let xa = o + a * r;
    let xb = o + b * r;
    let la = max(length(xa), 1e-20);
    let lb = max(length(xb), 1e-20);
    let na = (fa + 1.0) / la;
    let nb = (fb + 1.0) / lb;
    let one_surface = abs(nb - na) <= DEPTH_EDGE * max(na, nb) * length(xb / lb - xa / la);
    let seen = fa <= 0.0 && one_surface;
    return vec4<f32>(o + t * r, select(2.0, 1.0, seen));
}
