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

// The face that cube-space direction c selects (ties X before Y before Z), as the rows
// of the face table: (ma, s, t) of any vector v on it are (dot(ma, v), dot(s, v),
// dot(t, v)) (envmap_core::cube::face_mst). Branch-free: a software rasterizer runs
// both sides of a branch that differs between its lanes.
struct FaceFrame {
    ma: vec3<f32>,
    s: vec3<f32>,
    t: vec3<f32>,
}

fn face_frame(c: vec3<f32>) -> FaceFrame {
    let a = abs(c);
    let on_x = a.x >= a.y && a.x >= a.z;
    let on_y = !on_x && a.y >= a.z;
    let k = select(vec3<f32>(-1.0), vec3<f32>(1.0), c >= vec3<f32>(0.0));
    let ma = select(select(vec3<f32>(0.0, 0.0, k.z), vec3<f32>(0.0, k.y, 0.0), on_y), vec3<f32>(k.x, 0.0, 0.0), on_x);
    let s = select(select(vec3<f32>(k.z, 0.0, 0.0), vec3<f32>(1.0, 0.0, 0.0), on_y), vec3<f32>(0.0, 0.0, -k.x), on_x);
    let t = select(select(vec3<f32>(0.0, -1.0, 0.0), vec3<f32>(0.0, 0.0, k.y), on_y), vec3<f32>(0.0, -1.0, 0.0), on_x);
    return FaceFrame(ma, s, t);
}

// The most taps one lookup takes (envmap_core::footprint::MAX_TAPS).
const MAX_TAPS: u32 = 8u;
// Levels added to a GPU's own level of detail (envmap_core::footprint::BIAS), and 2^BIAS.
const FOOTPRINT_BIAS: f32 = -0.5;
const FOOTPRINT_SCALE: f32 = 0.70710678;

// The taps of a lookup along cube-space c, its neighbours one pixel to the right and one
// down looking along c + dx and c + dy (envmap_core::footprint::footprint): rgb their
// mean, w 1; or w 0 where one tap does and `one` is false (the caller then takes the
// device's own lookup). Along the major axis where the footprint is long; with `two`,
// 2 x 2 where it is round and over a texel wide. Each tap's level is set by gradients
// along the face's own axes, whose length gives it exactly on any sampler: callable
// anywhere.
fn footprint_taps(tex: texture_cube<f32>, samp: sampler, c: vec3<f32>, dx: vec3<f32>, dy: vec3<f32>, two: bool, one: bool) -> vec4<f32> {
    let half = 0.5 * f32(textureDimensions(tex).x);
    let f = face_frame(c);
    let ma = max(dot(f.ma, c), 1e-20);
    let st = vec2<f32>(dot(f.s, c), dot(f.t, c)) / ma;
    // How (s / ma, t / ma) moves, in texels (envmap_core::cube::face_st_derivative).
    let jx = (vec2<f32>(dot(f.s, dx), dot(f.t, dx)) - st * dot(f.ma, dx)) * (half / ma);
    let jy = (vec2<f32>(dot(f.s, dy), dot(f.t, dy)) - st * dot(f.ma, dy)) * (half / ma);
    let ax = length(jx);
    let ay = length(jy);
    let major = max(ax, ay);
    let minor = min(ax, ay);
    let ratio = floor(major / max(minor, 1.0));
    // Neighbours that are no directions (a helper invocation's on a silhouette) take no
    // taps, as the CPU reference's never do; nor does a footprint over half a face (a
    // silhouette's neighbour looking elsewhere).
    let spread = ax <= half && ay <= half;
    let long = spread && ratio >= 2.0;
    let wide = two && spread && !long && minor > 1.0;
    let n = select(select(1u, 2u, wide), u32(min(ratio, f32(MAX_TAPS))), long);
    let m = select(1u, 2u, wide);
    if n * m <= 1u && !one {
        return vec4<f32>(0.0);
    }
    let w = max(major / f32(n), minor / f32(m));
    let g = max(w * FOOTPRINT_SCALE, 1.0) * ma / half;
    let along = select(dy, dx, ax >= ay);
    let across = select(dx, dy, ax >= ay);
    var sum = vec3<f32>(0.0);
    for (var i = 0u; i < n; i += 1u) {
        let a = (f32(i) + 0.5) / f32(n) - 0.5;
        for (var j = 0u; j < m; j += 1u) {
            let b = (f32(j) + 0.5) / f32(m) - 0.5;
            sum += textureSampleGrad(tex, samp, c + along * a + across * b, f.s * g, f.t * g).rgb;
        }
    }
    return vec4<f32>(sum / f32(n * m), 1.0);
}

// The cube map as one pixel sees it along cube-space c (MipChain::sample_footprint), c's
// own derivatives dx and dy: 2 x 2 taps where the footprint is round and wide. With
// `device_lod` (the frame plan's DeviceLod step, on software rasterizers), a single tap is
// the device's own lookup with the bias, and only the `sky` takes 2 x 2 (envmap_core::
// footprint::Spread::Long): a rasterizer that pays every lane's taps in all of a group's
// lanes would pay them over most of a curved mirror. Otherwise every tap takes the exact
// level. Call in uniform control flow.
fn footprint_lookup(tex: texture_cube<f32>, samp: sampler, c: vec3<f32>, dx: vec3<f32>, dy: vec3<f32>, sky: bool, device_lod: bool) -> vec3<f32> {
    var one = vec3<f32>(0.0);
    if device_lod {
        one = textureSampleBias(tex, samp, c, FOOTPRINT_BIAS).rgb;
    }
    let taps = footprint_taps(tex, samp, c, dx, dy, sky || !device_lod, !device_lod);
    return select(one, taps.rgb, taps.w > 0.5);
}

// The same with the neighbours' directions given: callable anywhere.
fn footprint_lookup_grad(tex: texture_cube<f32>, samp: sampler, c: vec3<f32>, dx: vec3<f32>, dy: vec3<f32>, sky: bool, device_lod: bool) -> vec3<f32> {
    var one = vec3<f32>(0.0);
    if device_lod {
        one = textureSampleGrad(tex, samp, c, dx * FOOTPRINT_SCALE, dy * FOOTPRINT_SCALE).rgb;
    }
    let taps = footprint_taps(tex, samp, c, dx, dy, sky || !device_lod, !device_lod);
    return select(one, taps.rgb, taps.w > 0.5);
}
