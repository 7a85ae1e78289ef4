// GGX prefiltering of a cube map with render passes (common.wgsl is prepended).
//
// Each pass draws one face of one level of the prefiltered chain. A texel takes N = V = R
// along its direction and importance-samples GGX of the level's roughness with the
// Hammersley points in `samples`; each sample reads the source at the mip level its pdf
// calls for (filtered importance sampling), which keeps it smooth with few samples.
// Same algorithm, same points, same cube-space frames as envmap_core::ibl::prefilter.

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
    points: array<vec4<f32>, 64>,
}

@group(0) @binding(0) var<uniform> u: PrefilterUniforms;
@group(0) @binding(1) var src_tex: texture_cube<f32>;
@group(0) @binding(2) var src_sampler: sampler;
@group(0) @binding(3) var<uniform> samples: Samples;

const PI: f32 = 3.14159265;
const SAMPLE_COUNT: u32 = 64u;

@vertex
fn vs_prefilter(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// envmap_core::ibl::tangent_frame.
fn tangent(n: vec3<f32>) -> vec3<f32> {
    let up = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), abs(n.z) < 0.999);
    return normalize(cross(up, n));
}

@fragment
fn fs_prefilter(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let n = normalize(face_uv_to_dir(u.face, position.xy / f32(u.size)));
    if u.roughness <= 0.0 {
        // The environment itself, at the mip level matching this level's texel size.
        return textureSampleLevel(src_tex, src_sampler, n, log2(u.src_size / f32(u.size)));
    }
    let alpha = u.roughness * u.roughness;
    let a2 = alpha * alpha;
    let t = tangent(n);
    let b = cross(n, t);
    let omega_p = 4.0 * PI / (6.0 * u.src_size * u.src_size);
    var sum = vec3<f32>(0.0);
    var weight = 0.0;
    for (var i = 0u; i < SAMPLE_COUNT; i++) {
        let xi = samples.points[i].xy;
        let phi = 2.0 * PI * xi.x;
        let cos_t = sqrt(max((1.0 - xi.y) / (1.0 + (a2 - 1.0) * xi.y), 0.0));
        let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
        let h = normalize(t * (sin_t * cos(phi)) + b * (sin_t * sin(phi)) + n * cos_t);
        let l = 2.0 * dot(n, h) * h - n;
        let n_dot_l = dot(n, l);
        if n_dot_l > 0.0 {
            let d = cos_t * cos_t * (a2 - 1.0) + 1.0;
            let pdf = a2 / (PI * d * d) * 0.25;
            let omega_s = 1.0 / (f32(SAMPLE_COUNT) * pdf + 1e-6);
            let lod = max(0.5 * log2(omega_s / omega_p) + 1.0, 0.0);
            sum += textureSampleLevel(src_tex, src_sampler, l, lod).rgb * n_dot_l;
            weight += n_dot_l;
        }
    }
    return vec4<f32>(sum / max(weight, 1e-6), 1.0);
}
