// Light through the object (TRANSMISSION): the paths refracted into the built-in shapes,
// bounced inside and out, or through a mesh by its thickness, the twin of
// envmap_core::refract::trace. Part of the object's shader: it reads its uniforms and
// looks the environment up with object.wgsl's env_lookup.
// Needs: cube, refract, object.

// Inner hits always followed, in uniform control flow, each lookup with its own
// derivatives (envmap_core::refract::BOUNCES, set by the renderer); then, while more than
// REFRACT_RESIDUAL of the light is still inside, up to REFRACT_MAX_BOUNCES hits whose
// lookups reuse the last of those footprints (refract::settled).
override REFRACT_BOUNCES: u32 = 6u;
override REFRACT_MAX_BOUNCES: u32 = 64u;
override REFRACT_RESIDUAL: f32 = 0.01;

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
            var last = into;
            for (var b = 0u; b < REFRACT_BOUNCES; b += 1u) {
                let h = inner_hit(pos, dir);
                // A miss (only by rounding) ends the path, as the CPU's does.
                inside = inside && h.w >= 0.0;
                let dist = select(0.0, h.w, inside);
                let reach = thr * exp(-sigma * dist);
                let n_out = h.xyz;
                let f = interface_fresnel(exact, dot(dir, n_out), ior, 1.0);
                let inner = dir - 2.0 * dot(dir, n_out) * n_out;
                let out = refract_dir(dir, -n_out, ior);
                let w = select(vec3<f32>(0.0), reach * (1.0 - f), inside);
                last = select(inner, out.xyz, out.w > 0.5);
                l_t += w * env_lookup(last);
                thr = select(thr, reach * f, inside);
                pos = select(pos, pos + dist * dir, inside);
                dir = select(dir, inner, inside);
            }
            // The last hit's footprint, moved along with each later lookup.
            let c_last = env_cube(last);
            let dx = dpdx(c_last);
            let dy = dpdy(c_last);
            // Non-uniform from here: explicit footprints only.
            var b = REFRACT_BOUNCES;
            loop {
                let rest = (1.0 - f_in) * max(thr.x, max(thr.y, thr.z));
                if !inside || b >= REFRACT_MAX_BOUNCES || rest < REFRACT_RESIDUAL {
                    break;
                }
                let h = inner_hit(pos, dir);
                if h.w < 0.0 {
                    break;
                }
                let reach = thr * exp(-sigma * h.w);
                let n_out = h.xyz;
                let f = interface_fresnel(exact, dot(dir, n_out), ior, 1.0);
                let inner = dir - 2.0 * dot(dir, n_out) * n_out;
                let out = refract_dir(dir, -n_out, ior);
                l_t += reach * (1.0 - f) * env_lookup_at(env_cube(select(inner, out.xyz, out.w > 0.5)), dx, dy);
                thr = reach * f;
                pos += h.w * dir;
                dir = inner;
                b += 1u;
            }
            // What is still inside, looked up along where it is going.
            l_t += thr * env_lookup_at(env_cube(dir), dx, dy);
        }
    }
    return vec4<f32>(l_t, f_in);
}
