// Image-based lighting: the split-sum Fresnel of a rough surface and the diffuse
// irradiance from nine spherical-harmonic coefficients, the twins of envmap_core::ibl.
// Needs: material.

// Karis' analytic DFG fit: (A, B) with F ~ F0 * A + B (envmap_core::ibl::env_brdf_approx).
fn env_brdf_approx(roughness: f32, n_dot_v: f32) -> vec2<f32> {
    let c0 = vec4<f32>(-1.0, -0.0275, -0.572, 0.022);
    let c1 = vec4<f32>(1.0, 0.0425, 1.04, -0.04);
    let r = roughness * c0 + c1;
    let a004 = min(r.x * r.x, exp2(-9.28 * n_dot_v)) * r.x + r.y;
    return vec2<f32>(-1.04, 1.04) * a004 + r.zw;
}

// Where a rough surface's lobe points: R bent towards N by alpha^2
// (envmap_core::ibl::dominant_dir).
fn dominant_dir(n: vec3<f32>, r: vec3<f32>, roughness: f32) -> vec3<f32> {
    let a = roughness * roughness;
    return normalize(mix(r, n, a * a));
}

// Split sum with multiple-scattering compensation (envmap_core::ibl::split_sum).
fn split_sum(f0: f32, roughness: f32, n_dot_v: f32) -> f32 {
    let ab = env_brdf_approx(roughness, n_dot_v);
    let e = max(ab.x + ab.y, 1e-4);
    return (f0 * ab.x + ab.y) * (1.0 + f0 * (1.0 / e - 1.0));
}

// Schlick plus the split sum's change from roughness 0 (envmap_core::ibl::specular_fresnel).
fn specular_fresnel(f0: f32, roughness: f32, n_dot_v: f32) -> f32 {
    let s = schlick(f0, n_dot_v);
    let nv = clamp(n_dot_v, 0.0, 1.0);
    return clamp(s + split_sum(f0, roughness, nv) - split_sum(f0, 0.0, nv), 0.0, 1.0);
}

// E(n) / pi from the nine SH coefficients `sh` (envmap_core::ibl::irradiance_over_pi).
fn irradiance_over_pi(sh: array<vec4<f32>, 9>, n: vec3<f32>) -> vec3<f32> {
    let x = n.x;
    let y = n.y;
    let z = n.z;
    var e = sh[0].rgb * 0.282095;
    e += sh[1].rgb * (0.488603 * y);
    e += sh[2].rgb * (0.488603 * z);
    e += sh[3].rgb * (0.488603 * x);
    e += sh[4].rgb * (1.092548 * x * y);
    e += sh[5].rgb * (1.092548 * y * z);
    e += sh[6].rgb * (0.315392 * (3.0 * z * z - 1.0));
    e += sh[7].rgb * (1.092548 * x * z);
    e += sh[8].rgb * (0.546274 * (x * x - y * y));
    return max(e, vec3<f32>(0.0));
}
