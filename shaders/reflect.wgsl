// Reflective object: L_o = F * L_m + (1 - F) * L_d, the method's main path.
// Modules: cube, tonemap, colour, output, material, refract, object, ibl, interreflect, dynamic, transmission, probes.
//
// Per fragment: N (interpolated, flipped on back faces), V (surface to eye),
// R = 2(N.V)N - V, L_m = the cube map along R, L_d = Phong with one directional light,
// F = Schlick with the material's F0. With environment mapping off, L_o = L_d.
// Same maths, in the same order, as envmap_core::material and ::cpu. The rest are named
// parts, each behind its pipeline constant (object.wgsl lists them and the rule):
// - With a local probe, L_m is read box-projected from the shaded point (cube.wgsl's
//   probe_dir); diffuse IBL and the refracted paths still read the environment as distant.
// - Rough surfaces (GLOSSY) read the GGX-prefiltered chain at the roughness's level (below
//   level 1, the mirror lookup blended into level 1) with the split-sum Fresnel; diffuse
//   IBL takes the ambient light from spherical harmonics (ibl.wgsl).
// - A dynamic cube (DYNAMIC) is read depth-corrected (dynamic.wgsl).
// - Reflection probes (PROBES) blend over L_m per pixel (probes.wgsl).
// - With exact reflections (EXACT), R first meets the scene's other built-in objects
//   (interreflect.wgsl), and the lookup is along where it leaves the last one.
// - A transmissive material (TRANSMISSION) splits the unreflected light between Phong and
//   the paths through the object (transmission.wgsl):
//   L_o = F * L_m + (1 - F) * (t * L_t + (1 - t) * L_d), with F from the IOR.
// A glTF model brings its own base colour (factor times texture) and, optionally, F0
// from its metallic factor, through the material bind group (group 1).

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

// This object's Phong term (object.wgsl's phong_with, with its specular and shininess).
fn phong(n: vec3<f32>, v: vec3<f32>, base: vec3<f32>, ambient: vec3<f32>) -> vec3<f32> {
    return phong_with(n, v, base, ambient, u.specular, u.shininess);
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
    // Where the reflection looks: R, or for a rough surface its lobe's direction.
    var r_lobe = r;
    if GLOSSY {
        r_lobe = dominant_dir(n, r, u.roughness);
    }
    // What the reflection reads: that direction itself, or box-projected from this point,
    // or depth-corrected in a dynamic cube.
    let r_probe = probe_dir(u.probe, LOCAL_PROBE, in.world_pos, r_lobe);
    var r_env = r_probe;
    var near = true;
    if DYNAMIC {
        let d = depth_dir(in.world_pos - u.capture.xyz, r_lobe, u.env_rot.xy);
        r_env = d.xyz;
        near = d.w > 0.5;
    }
    let n_dot_v = max(dot(n, v), 0.0);
    let rot = u.env_rot.xy;
    let texel = textureSample(base_tex, base_sampler, in.uv).rgb;
    let base = select(u.base_color.rgb, material.base_color.rgb * texel, u.material_from_model != 0u);
    let f0 = select(u.f0, material.f0, u.f0_from_model != 0u);
    // What meets R first, with exact reflections: the lookup is along where it leaves.
    var chain = Chain(r_env, in.world_pos, vec3<f32>(1.0), vec3<f32>(0.0));
    if EXACT {
        chain = follow_exact(u.exact_self, in.world_pos, r_lobe);
        r_env = probe_dir(u.probe, LOCAL_PROBE, chain.start, chain.dir);
    }
    // The mirror lookup, or the roughness's level of the chain (env_lookup).
    var l_m = chain.add + chain.weight * env_lookup(r_env);
    var f: f32;
    // A branch on a pipeline constant: the implicit-derivative samples stay in uniform
    // control flow.
    if GLOSSY {
        f = specular_fresnel(f0, u.roughness, n_dot_v);
    } else {
        if DYNAMIC {
            // Both sampled, so that each lookup's derivatives stay whole across the quad.
            let sky = world_to_cube(env_dir(r_probe, rot));
            let far = footprint_lookup(sky_tex, env_sampler, sky, dpdx(sky), dpdy(sky), false, DEVICE_LOD);
            l_m = select(far, l_m, near);
        }
        f = schlick(f0, n_dot_v);
    }
    if PROBES {
        l_m = blend_probes(in.world_pos, r_lobe, l_m);
    }
    var ambient = vec3<f32>(u.ambient);
    if DIFFUSE_IBL {
        ambient = irradiance_over_pi(u.sh, env_dir(n, rot));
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
    if PROBES && probe_set.count.y != 0u {
        // The weights overlay: shown as it is, neither exposed nor tone-mapped.
        c = probe_weights_colour(in.world_pos);
        return vec4<f32>(encoded(c), 1.0);
    }
    c = encoded(displayed(c, u.exposure_scale));
    if CAPTURE {
        // A dynamic capture: alpha holds one over the distance from the capture point.
        return vec4<f32>(c, 1.0 / max(length(in.world_pos - u.eye.xyz), 1e-6));
    }
    return vec4<f32>(c, 1.0);
}
