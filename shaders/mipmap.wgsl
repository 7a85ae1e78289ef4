// Cube-map mip generation with render passes (no compute, so it runs on WebGL2 too).
// Modules: cube, fullscreen.
//
// Each pass draws one face of level i. The centre of a level-i texel is the corner shared
// by four level-(i-1) texels, so one bilinear tap there is their exact 2x2 average; the
// seamless cube sampler fetches across face edges where the four straddle one.

struct MipUniforms {
    // Cube face, 0..5 in layer order +X, -X, +Y, -Y, +Z, -Z.
    face: u32,
    // Edge length of the level being written, in texels.
    size: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> u: MipUniforms;
// A cube view of the previous level only.
@group(0) @binding(1) var src_tex: texture_cube<f32>;
@group(0) @binding(2) var src_sampler: sampler;

@vertex
fn vs_mip(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return vec4<f32>(fullscreen_ndc(index), 0.0, 1.0);
}

@fragment
fn fs_mip(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    // Fragment positions are texel centres, x + 0.5.
    let uv = position.xy / f32(u.size);
    return textureSampleLevel(src_tex, src_sampler, face_uv_to_dir(u.face, uv), 0.0);
}
