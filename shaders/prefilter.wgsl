// GGX prefiltering of a cube map with render passes.
// Modules: cube, fullscreen, ggx; PREFILTER_SAMPLES is written in from Rust
// (envmap_core::ibl::PREFILTER_SAMPLES).
//
// Each pass draws one face of one level of the prefiltered chain. A texel takes N = V = R
// along its direction and importance-samples GGX of the level's roughness with the
// Hammersley points in `samples`; each sample reads the source at the mip level its pdf
// calls for (filtered importance sampling), which keeps it smooth with few samples.
// Same algorithm, same steps (ggx.wgsl), same points and cube-space frames as
// envmap_core::ibl::prefilter_texel.

struct PrefilterUniforms {
    // Face being written, 0..5.
    face: u32,
    // Edge length of the level being written.
    size: u32,
    roughness: f32,
    // Edge length of the source's level 0.
    src_size: f32,
}

struct Samples {
    // xy: Hammersley points (envmap_core::ibl::prefilter_samples).
    points: array<vec4<f32>, PREFILTER_SAMPLES>,
}

@group(0) @binding(0) var<uniform> u: PrefilterUniforms;
@group(0) @binding(1) var src_tex: texture_cube<f32>;
@group(0) @binding(2) var src_sampler: sampler;
@group(0) @binding(3) var<uniform> samples: Samples;

@vertex
fn vs_prefilter(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return vec4<f32>(fullscreen_ndc(index), 0.0, 1.0);
}

@fragment
fn fs_prefilter(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let n = normalize(face_uv_to_dir(u.face, position.xy / f32(u.size)));
    if u.roughness <= 0.0 {
        // The environment itself, at the mip level matching this level's texel size.
        return textureSampleLevel(src_tex, src_sampler, n, log2(u.src_size / f32(u.size)));
    }
    let alpha = u.roughness * u.roughness;
    let omega_texel = texel_solid_angle(u.src_size);
    var sum = vec3<f32>(0.0);
    var weight = 0.0;
    for (var i = 0u; i < PREFILTER_SAMPLES; i++) {
        let hc = ggx_half_vector(samples.points[i].xy, n, alpha);
        let h = hc.xyz;
        let l = 2.0 * dot(n, h) * h - n;
        let n_dot_l = dot(n, l);
        if n_dot_l > 0.0 {
            let lod = filtered_lod(ggx_pdf(hc.w, alpha), PREFILTER_SAMPLES, omega_texel);
            sum += textureSampleLevel(src_tex, src_sampler, l, lod).rgb * n_dot_l;
            weight += n_dot_l;
        }
    }
    return vec4<f32>(sum / max(weight, 1e-6), 1.0);
}
