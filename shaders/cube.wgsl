// Cube-map directions, the twin of envmap_core::cube (and Scene::env_dir).

// World to cube space: the face table is left-handed, our world right-handed
// (envmap_core::cube::world_to_cube).
fn world_to_cube(d: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(d.x, d.y, -d.z);
}

// (face, u, v) to a cube-space direction by the Vulkan/WebGPU table
// (envmap_core::cube::face_uv_to_dir).
fn face_uv_to_dir(face: u32, uv: vec2<f32>) -> vec3<f32> {
    let s = 2.0 * uv.x - 1.0;
    let t = 2.0 * uv.y - 1.0;
    var d: vec3<f32>;
    switch face {
        case 0u: { d = vec3<f32>(1.0, -t, -s); }
        case 1u: { d = vec3<f32>(-1.0, -t, s); }
        case 2u: { d = vec3<f32>(s, 1.0, t); }
        case 3u: { d = vec3<f32>(s, -1.0, -t); }
        case 4u: { d = vec3<f32>(s, -t, 1.0); }
        default: { d = vec3<f32>(-s, -t, -1.0); }
    }
    return d;
}

// The environment's own frame: world direction d turned by -phi about +Y, with
// rot = (cos phi, sin phi) (envmap_core::Scene::env_dir).
fn env_dir(d: vec3<f32>, rot: vec2<f32>) -> vec3<f32> {
    return vec3<f32>(rot.x * d.x - rot.y * d.z, d.y, rot.y * d.x + rot.x * d.z);
}
