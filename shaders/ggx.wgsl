// The steps of GGX importance sampling, each the twin of the function of the same name
// in envmap_core::ibl::ggx (the test suite checks that every function here has one).

const PI: f32 = 3.14159265;

// A tangent frame around unit n: (t, b) with t x b = n.
fn tangent_frame(n: vec3<f32>) -> mat2x3<f32> {
    let up = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), abs(n.z) < 0.999);
    let t = normalize(cross(up, n));
    return mat2x3<f32>(t, cross(n, t));
}

// The GGX half vector for sample xi around n with alpha = roughness^2 (xyz), and
// cos theta_h (w).
fn ggx_half_vector(xi: vec2<f32>, n: vec3<f32>, alpha: f32) -> vec4<f32> {
    let phi = 2.0 * PI * xi.x;
    let a2 = alpha * alpha;
    let cos_t = sqrt(max((1.0 - xi.y) / (1.0 + (a2 - 1.0) * xi.y), 0.0));
    let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    let tb = tangent_frame(n);
    let h = normalize(tb[0] * (sin_t * cos(phi)) + tb[1] * (sin_t * sin(phi)) + n * cos_t);
    return vec4<f32>(h, cos_t);
}

// The GGX distribution D(n.h) for alpha = roughness^2.
fn ggx_d(n_dot_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

// The pdf of a light direction sampled through ggx_half_vector when V = N.
fn ggx_pdf(n_dot_h: f32, alpha: f32) -> f32 {
    return ggx_d(n_dot_h, alpha) * 0.25;
}

// Solid angle of one texel of a source cube of faces `size`.
fn texel_solid_angle(size: f32) -> f32 {
    return 4.0 * PI / (6.0 * size * size);
}

// The source mip level a sample of `pdf` reads, one of `samples`, over texels of solid
// angle omega_texel (filtered importance sampling, one level of bias).
fn filtered_lod(pdf: f32, samples: u32, omega_texel: f32) -> f32 {
    let omega_sample = 1.0 / (f32(samples) * pdf + 1e-6);
    return max(0.5 * log2(omega_sample / omega_texel), 0.0);
}
