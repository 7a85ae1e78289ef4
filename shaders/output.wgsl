// What every pixel a picture's shaders write goes through last: exposure and tone mapping,
// then the sRGB encoding a plain target needs; or, drawn into a dynamic cube map, the
// linear radiance itself. The twin of the CPU reference's envmap_core::tonemap::expose_and_map
// and envmap_core::color::linear_to_srgb.
// Needs: tonemap, colour.

// envmap_core::tonemap::ToneMapper::index.
override TONEMAP: u32 = 0u;
// The target is not sRGB, so encode here (a constant of the renderer's target: as a
// uniform branch it cost lavapipe about 1 ms of the sky at 1280x720).
override ENCODE_SRGB: bool = false;
// Drawn into a dynamic cube map: linear radiance, unclamped and not tone-mapped, and one
// over the distance from the capture point in alpha (the sky's: 0).
override CAPTURE: bool = false;

// Radiance `c` as the target shows it, before any sRGB encoding: exposed by `scale` (2^EV)
// and tone-mapped, or for a capture exposed alone.
fn displayed(c: vec3<f32>, scale: f32) -> vec3<f32> {
    if CAPTURE {
        return exposed(c, scale);
    }
    return expose_and_map(c, scale, TONEMAP);
}

// A displayed colour, encoded for the target.
fn encoded(c: vec3<f32>) -> vec3<f32> {
    if ENCODE_SRGB {
        return linear_to_srgb(c);
    }
    return c;
}
