// Exposure and tone mapping, the twin of envmap_core::tonemap.

// Hill's ACES fit (envmap_core::tonemap).
fn aces_fitted(c: vec3<f32>) -> vec3<f32> {
    let input = mat3x3<f32>(
        vec3<f32>(0.59719, 0.07600, 0.02840),
        vec3<f32>(0.35458, 0.90834, 0.13383),
        vec3<f32>(0.04823, 0.01566, 0.83777),
    );
    let output = mat3x3<f32>(
        vec3<f32>(1.60475, -0.10208, -0.00327),
        vec3<f32>(-0.53108, 1.10813, -0.07276),
        vec3<f32>(-0.07367, -0.00605, 1.07602),
    );
    let v = input * c;
    let a = v * (v + 0.0245786) - 0.000090537;
    let b = v * (0.983729 * v + 0.432951) + 0.238081;
    return clamp(output * (a / b), vec3<f32>(0.0), vec3<f32>(1.0));
}

// Khronos PBR Neutral (envmap_core::tonemap).
fn pbr_neutral(color: vec3<f32>) -> vec3<f32> {
    let start = 0.8 - 0.04;
    let desaturation = 0.15;
    let x = min(color.r, min(color.g, color.b));
    let offset = select(0.04, x - 6.25 * x * x, x < 0.08);
    var c = color - offset;
    let peak = max(c.r, max(c.g, c.b));
    if peak < start {
        return c;
    }
    let d = 1.0 - start;
    let new_peak = 1.0 - d * d / (peak + d - start);
    c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(c, vec3<f32>(new_peak), g);
}

// Radiance scaled by the exposure, negative values (which no light has) made 0. `scale`
// is 2^EV, raised once on the CPU: an exp2 a pixel cost lavapipe 1.4 ms of the sky's 13 ms
// at 1280x720.
fn exposed(color: vec3<f32>, scale: f32) -> vec3<f32> {
    return max(color * scale, vec3<f32>(0.0));
}

// Exposure then tone mapping; mode as envmap_core::tonemap::ToneMapper::index:
// 0 none (clamp), 1 ACES fitted, 2 PBR Neutral, 3 Reinhard.
fn expose_and_map(color: vec3<f32>, scale: f32, mode: u32) -> vec3<f32> {
    let c = exposed(color, scale);
    switch mode {
        case 1u: { return aces_fitted(c); }
        case 2u: { return pbr_neutral(c); }
        case 3u: { return c / (vec3<f32>(1.0) + c); }
        default: { return min(c, vec3<f32>(1.0)); }
    }
}
