// The full-screen triangle every pass without geometry draws: vertices 0, 1, 2 at
// uv (0, 0), (2, 0), (0, 2), so NDC (-1, -1), (3, -1), (-1, 3) cover the viewport.

fn fullscreen_uv(index: u32) -> vec2<f32> {
    return vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
}

fn fullscreen_ndc(index: u32) -> vec2<f32> {
    return fullscreen_uv(index) * 2.0 - 1.0;
}

// A full-screen vertex with the texture coordinates of a texture covering the viewport
// (rows run down, NDC y up): what the passes that copy a texture draw.
struct FullscreenTexOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

fn fullscreen_tex_vertex(index: u32) -> FullscreenTexOut {
    let corner = fullscreen_uv(index);
    var out: FullscreenTexOut;
    out.position = vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
    out.uv = vec2<f32>(corner.x, 1.0 - corner.y);
    return out;
}
