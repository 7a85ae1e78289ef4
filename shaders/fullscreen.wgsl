// The full-screen triangle every pass without geometry draws: vertices 0, 1, 2 at
// uv (0, 0), (2, 0), (0, 2), so NDC (-1, -1), (3, -1), (-1, 3) cover the viewport.

fn fullscreen_uv(index: u32) -> vec2<f32> {
    return vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
}

fn fullscreen_ndc(index: u32) -> vec2<f32> {
    return fullscreen_uv(index) * 2.0 - 1.0;
}
