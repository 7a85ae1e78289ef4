// Fresnel, the twin of envmap_core::material::schlick.

// Schlick: F0 + (1 - F0)(1 - cos)^5, cos = max(N.V, 0) (envmap_core::material::schlick).
fn schlick(f0: f32, n_dot_v: f32) -> f32 {
    let m = 1.0 - clamp(n_dot_v, 0.0, 1.0);
    let m2 = m * m;
    return f0 + (1.0 - f0) * m2 * m2 * m;
}
