// sRGB encoding, the twin of envmap_core::color::linear_to_srgb: for targets that are not
// sRGB themselves (egui's framebuffer), where the shader must encode.

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = x * 12.92;
    let hi = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, x <= vec3<f32>(0.0031308));
}

// sRGB decoding, the twin of envmap_core::color::srgb_to_linear: for samples a shader
// encoded itself and now averages (the composite's resolve).
fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}
