// Refraction, the twin of envmap_core::refract: Snell's law, the dielectric Fresnel
// equations, and the exact inner hits of the unit sphere and cube.
// Written without early returns or loops that end early, so that the environment
// lookups the caller makes along these directions stay in uniform control flow.

// ((n1 - n2) / (n1 + n2))^2 (envmap_core::refract::f0_from_ior).
fn f0_from_ior(n1: f32, n2: f32) -> f32 {
    let r = (n1 - n2) / (n1 + n2);
    return r * r;
}

// Snell's law for unit d towards the surface and unit n against it, eta = n1 / n2:
// xyz the refracted direction, w 1, or w 0 under total internal reflection
// (envmap_core::refract::refract).
fn refract_dir(d: vec3<f32>, n: vec3<f32>, eta: f32) -> vec4<f32> {
    let cos_i = -dot(n, d);
    let sin2_t = eta * eta * max(1.0 - cos_i * cos_i, 0.0);
    let cos_t = sqrt(max(1.0 - sin2_t, 0.0));
    let t = eta * d + (eta * cos_i - cos_t) * n;
    return select(vec4<f32>(t, 1.0), vec4<f32>(d, 0.0), sin2_t >= 1.0);
}

// Unpolarised exact Fresnel reflectance from n1 to n2 (envmap_core::refract::fresnel_exact).
fn fresnel_exact(cos_in: f32, n1: f32, n2: f32) -> f32 {
    let cos_i = clamp(cos_in, 0.0, 1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    let cos_t = sqrt(max(1.0 - sin2_t, 0.0));
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    return select(0.5 * (rs * rs + rp * rp), 1.0, sin2_t >= 1.0);
}

// Schlick with the cosine on the less dense side (envmap_core::refract::fresnel_schlick).
fn fresnel_schlick_ior(cos_in: f32, n1: f32, n2: f32) -> f32 {
    let cos_i = clamp(cos_in, 0.0, 1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    let c = select(cos_i, sqrt(max(1.0 - sin2_t, 0.0)), n1 > n2);
    // Schlick (material.wgsl's), written out: a module stands on its own.
    let f0 = f0_from_ior(n1, n2);
    let m = 1.0 - c;
    let s = f0 + (1.0 - f0) * m * m * m * m * m;
    return select(s, 1.0, n1 > n2 && sin2_t >= 1.0);
}

fn interface_fresnel(exact: bool, cos_i: f32, n1: f32, n2: f32) -> f32 {
    return select(fresnel_schlick_ior(cos_i, n1, n2), fresnel_exact(cos_i, n1, n2), exact);
}

// Where o + t d leaves the unit sphere (shape 1) or the cube [-1, 1]^3 (shape 2), in
// unit space (envmap_core::Builtin::exit). xyz the outward normal there (unnormalised),
// w the distance, or w -1 for a miss. The sphere: always the far root, t > 1e-4, so that
// a ray that starts on the surface, rounded to a hair outside, cannot hit it again. The
// cube: the slab the ray leaves through gives the normal (at an edge the nearest face
// may be the other one), and a ray on the surface heading out through a face leaves
// there, at 0.
fn unit_exit(shape: u32, o: vec3<f32>, d: vec3<f32>) -> vec4<f32> {
    let t_min = 1e-4;
    if shape == 1u {
        let a = dot(d, d);
        let hb = dot(o, d);
        let c = dot(o, o) - 1.0;
        let disc = hb * hb - a * c;
        let sq = sqrt(max(disc, 0.0));
        let t = (-hb + sq) / a;
        let ok = disc >= 0.0 && a != 0.0 && t > t_min;
        return select(vec4<f32>(0.0, 0.0, 0.0, -1.0), vec4<f32>(o + t * d, t), ok);
    }
    let inv = 1.0 / d;
    let ta = (vec3<f32>(-1.0) - o) * inv;
    let tb = (vec3<f32>(1.0) - o) * inv;
    let lo = min(ta, tb);
    let hi = max(ta, tb);
    var n = vec3<f32>(0.0, 0.0, sign(d.z));
    var t = hi.z;
    if hi.x <= hi.y && hi.x <= hi.z {
        n = vec3<f32>(sign(d.x), 0.0, 0.0);
        t = hi.x;
    } else if hi.y <= hi.z {
        n = vec3<f32>(0.0, sign(d.y), 0.0);
        t = hi.y;
    }
    let slack = 16.0 * t_min;
    // NaN (a ray along a slab's plane, from on it) fails every comparison: a miss.
    let ok = t > -slack && max(max(lo.x, lo.y), lo.z) <= t + slack;
    return select(vec4<f32>(0.0, 0.0, 0.0, -1.0), vec4<f32>(n, select(0.0, t, t > t_min)), ok);
}
