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

// A local probe (envmap_core::probe::LocalProbe): the capture point (w unused) and the
// proxy box.
struct Probe {
    position: vec4<f32>,
    box_min: vec4<f32>,
    box_max: vec4<f32>,
}

// The direction to look the cube map up in for a ray from world point p along d: d when
// the probe is distant or its box lies behind p, else from the capture point to where the
// ray leaves the box (Lagarde and Zanuttini 2012; envmap_core::probe::LocalProbe::lookup_dir).
// Callers pass their LOCAL_PROBE pipeline constant as `local`, so that a distant lookup
// costs nothing (a select on the uniform cost lavapipe ~3 ms of a 23 ms frame at 1280x720).
fn probe_dir(k: Probe, local: bool, p: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    if !local {
        return d;
    }
    let inv = 1.0 / d;
    let t = max((k.box_max.xyz - p) * inv, (k.box_min.xyz - p) * inv);
    let t_far = min(min(t.x, t.y), t.z);
    return select(d, p + t_far * d - k.position.xyz, t_far > 0.0);
}
