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

// AgX as three.js and Filament implement it (envmap_core::tonemap): Rec.2020, the inset,
// a log2 encoding of [-12.47, 4.03] EV about middle grey, the sigmoid, the outset, a 2.2
// power, back to Rec.709, clamped.
fn agx(color: vec3<f32>) -> vec3<f32> {
    let to_2020 = mat3x3<f32>(
        vec3<f32>(0.6274, 0.0691, 0.0164),
        vec3<f32>(0.3293, 0.9195, 0.0880),
        vec3<f32>(0.0433, 0.0113, 0.8956),
    );
    let from_2020 = mat3x3<f32>(
        vec3<f32>(1.6605, -0.1246, -0.0182),
        vec3<f32>(-0.5876, 1.1329, -0.1006),
        vec3<f32>(-0.0728, -0.0083, 1.1187),
    );
    let inset = mat3x3<f32>(
        vec3<f32>(0.85662715, 0.13731897, 0.11189821),
        vec3<f32>(0.09512124, 0.76124199, 0.07679942),
        vec3<f32>(0.04825161, 0.10143904, 0.81130237),
    );
    let outset = mat3x3<f32>(
        vec3<f32>(1.1271006, -0.14132976, -0.14132976),
        vec3<f32>(-0.11060664, 1.1578237, -0.11060664),
        vec3<f32>(-0.01649394, -0.01649394, 1.2519364),
    );
    let min_ev = -12.47393;
    let max_ev = 4.026069;
    let v = max(inset * (to_2020 * color), vec3<f32>(1e-10));
    let x = clamp((log2(v) - min_ev) / (max_ev - min_ev), vec3<f32>(0.0), vec3<f32>(1.0));
    let x2 = x * x;
    let x4 = x2 * x2;
    let curve = 15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x - 0.00232;
    let display = pow(max(outset * curve, vec3<f32>(0.0)), vec3<f32>(2.2));
    return clamp(from_2020 * display, vec3<f32>(0.0), vec3<f32>(1.0));
}

// Radiance scaled by the exposure, negative values (which no light has) made 0. `scale`
// is 2^EV, raised once on the CPU: an exp2 a pixel cost lavapipe 1.4 ms of the sky's 13 ms
// at 1280x720.
fn exposed(color: vec3<f32>, scale: f32) -> vec3<f32> {
    return max(color * scale, vec3<f32>(0.0));
}

// Exposure then tone mapping; mode as envmap_core::tonemap::ToneMapper::index:
// 0 none (clamp), 1 ACES fitted, 2 PBR Neutral, 3 Reinhard, 4 AgX.
fn expose_and_map(color: vec3<f32>, scale: f32, mode: u32) -> vec3<f32> {
    let c = exposed(color, scale);
    switch mode {
        case 1u: { return aces_fitted(c); }
        case 2u: { return pbr_neutral(c); }
        case 3u: { return c / (vec3<f32>(1.0) + c); }
        case 4u: { return agx(c); }
        default: { return min(c, vec3<f32>(1.0)); }
    }
}
