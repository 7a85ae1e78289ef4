//! Ray-traced ground truth: what every environment-map approximation tries to reach.
//!
//! Environment mapping reads the surroundings from a picture; this renderer traces them
//! instead. The object is the scene's analytic shape (as in [`crate::cpu`]); the
//! surroundings are geometry with their own radiance, so far the built-in room
//! ([`crate::builtin::room_radiance`]): a primary ray that misses the object meets a wall,
//! and a mirror reflection is traced from the point it leaves the surface to the wall it
//! meets there. Shading is the same as the environment-mapped renderers' (Phong, Schlick,
//! `L_o = F·L_m + (1 − F)·L_d`, exposure and tone mapping per sample), so a difference
//! between this picture and theirs is the lookup's error alone.
//!
//! Each pixel averages `n × n` stratified samples in linear light (no mip filtering: the
//! supersampling filters). A rough surface traces [`GLOSSY_RAYS`] reflection rays a
//! sample, importance-sampled from its GGX lobe (the lobe of *this* view direction, not
//! the prefilter's N = V = R), and takes their BRDF-weighted mean radiance times the
//! renderers' own split-sum Fresnel weight: the Fresnel and energy model is shared, so
//! the comparison measures what the lookups approximate (the prefiltered lobe, the
//! parallax, the filtering), not a different BRDF fit.
//!
//! Traced so far: one object, mirror and glossy reflections, opaque materials, the
//! constant ambient term; refraction, diffuse light from the surroundings, several objects
//! and bounces between them are still to come, and are refused with a clear error.

use crate::camera::{OrbitCamera, RayGen};
use crate::ibl::ggx::{ggx_half_vector, hammersley};
use crate::ibl::specular_fresnel;
use crate::material::{ParamError, SurfacePoint, blend, fresnel, phong_with_ambient};
use crate::probe::LocalProbe;
use crate::scene::{Scene, Shape};
use crate::tonemap::expose_and_map;
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// What surrounds the object, as geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surroundings {
    /// `builtin:room`: its box and walls.
    Room,
}

impl Surroundings {
    /// The surroundings an environment spec stands for, if it has geometry.
    pub fn of_environment(spec: &str) -> Option<Surroundings> {
        (spec.trim() == "builtin:room").then_some(Surroundings::Room)
    }

    /// Linear radiance arriving at `p` from along `d` (towards `p` from `p + t·d`).
    pub fn radiance(self, p: Vec3, d: Vec3) -> Vec3 {
        match self {
            Surroundings::Room => {
                let room = LocalProbe::room();
                match room.exit(p, d) {
                    Some(t) => crate::builtin::room_radiance(p + t * d, d),
                    None => Vec3::ZERO,
                }
            }
        }
    }
}

/// Reflection rays traced from a rough surface for each primary sample.
pub const GLOSSY_RAYS: u32 = 32;

/// The radiance a rough surface at normal `n`, seen along `v`, reflects from `radiance`
/// (arriving from a direction): the mean over `GLOSSY_RAYS` GGX-sampled reflection rays,
/// each weighted by the BRDF over its pdf (Schlick on v·h times Smith's G, Schlick-GGX
/// with k = α/2, over the half vector's pdf), normalised by the weights' sum. The
/// Hammersley set is turned by `shift` (Cranley–Patterson), so that neighbouring samples
/// take different rays.
fn glossy_mean(
    radiance: impl Fn(Vec3) -> Vec3,
    n: Vec3,
    v: Vec3,
    f0: f32,
    roughness: f32,
    shift: Vec2,
) -> Vec3 {
    let alpha = roughness * roughness;
    let k = alpha * 0.5;
    let g1 = |x: f32| x / (x * (1.0 - k) + k);
    let n_dot_v = n.dot(v).max(1e-4);
    let (mut sum, mut weights) = (Vec3::ZERO, 0.0f32);
    for i in 0..GLOSSY_RAYS {
        let xi = (hammersley(i, GLOSSY_RAYS) + shift).fract();
        let (h, n_dot_h) = ggx_half_vector(xi, n, alpha);
        let v_dot_h = v.dot(h);
        let l = 2.0 * v_dot_h * h - v;
        let n_dot_l = n.dot(l);
        if n_dot_l <= 0.0 || v_dot_h <= 0.0 {
            continue;
        }
        let w = crate::material::schlick(f0, v_dot_h) * g1(n_dot_v) * g1(n_dot_l) * v_dot_h
            / (n_dot_h.max(1e-4) * n_dot_v);
        sum += w * radiance(l);
        weights += w;
    }
    if weights > 0.0 { sum / weights } else { radiance(2.0 * n_dot_v * n - v) }
}

/// A well-spread pseudo-random point of [0, 1)² for sample `(x, y, k)`.
fn shift(x: u32, y: u32, k: u32) -> Vec2 {
    let mut h = x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841) ^ k.wrapping_mul(0xcb1a_b31f);
    let mut next = || {
        h ^= h >> 16;
        h = h.wrapping_mul(0x7feb_352d);
        h ^= h >> 15;
        h = h.wrapping_mul(0x846c_a68b);
        h ^= h >> 16;
        h as f32 / 4_294_967_296.0
    };
    Vec2::new(next(), next())
}

/// Image size and samples for the tracer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TraceSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples a pixel side: `n × n` stratified samples a pixel.
    pub samples_per_side: u32,
}

/// Check that the tracer handles `scene`: a built-in shape (or none), opaque, no diffuse
/// light from the environment.
pub fn check_scene(scene: &Scene) -> Result<(), ParamError> {
    scene.validate()?;
    if scene.object.is_some_and(|o| o.shape == Shape::Model) {
        return Err(ParamError::new("object", "a sphere or a cube for the ray tracer", "a glTF model"));
    }
    let m = &scene.material;
    if m.env_mapping && m.transmission.is_on() {
        return Err(ParamError::new(
            "transmission",
            "0 for the ray tracer (refraction is not traced yet)",
            m.transmission.weight,
        ));
    }
    // The traced room stands in the world; a turned or mirrored lookup would no longer be
    // of the same room.
    let (cos, sin) = scene.env_rotation();
    if cos < 0.0 || sin.abs() > 1e-6 {
        return Err(ParamError::new(
            "environment rotation",
            "0 with the envmap convention for the ray tracer (its room does not turn)",
            format!("{}° ({:?})", scene.env_rotation_deg, scene.convention),
        ));
    }
    if scene.diffuse_ibl {
        return Err(ParamError::new(
            "diffuse IBL",
            "off for the ray tracer (it lights the ambient term with the constant)",
            "on",
        ));
    }
    Ok(())
}

/// Linear radiance of one sample at framebuffer position `pos`, before exposure; `seed`
/// turns the glossy rays' sample set.
fn trace_sample(scene: &Scene, world: Surroundings, rays: &RayGen, pos: Vec2, seed: Vec2) -> Vec3 {
    let dir = rays.dir(rays.ndc(pos));
    let (near, far) = rays.clip_range(dir);
    let object = scene.object.and_then(|o| o.prepare());
    if let Some(obj) = object
        && let Some((t, n)) = obj.intersect_within(rays.eye, dir, near, far)
    {
        let v = -dir;
        let n = if n.dot(v) < 0.0 { -n } else { n };
        let p = SurfacePoint { n, v };
        let at = rays.eye + t * dir;
        let m = &scene.material;
        let l_d = phong_with_ambient(m, &scene.light, &p, Vec3::splat(m.ambient));
        // A convex object never sees itself: reflected rays go straight to the walls.
        if m.roughness > 0.0 {
            let l_m = glossy_mean(|l| world.radiance(at, l), p.n, p.v, m.f0.get(), m.roughness, seed);
            return blend(m, specular_fresnel(m.f0.get(), m.roughness, p.n_dot_v()), l_m, l_d);
        }
        let l_m = world.radiance(at, p.reflection());
        return blend(m, fresnel(m, &p), l_m, l_d);
    }
    if scene.skybox { world.radiance(rays.eye, dir) } else { scene.background }
}

/// Trace `scene` from `camera` to linear RGB, row-major from the top.
pub fn render_linear(
    scene: &Scene,
    camera: &OrbitCamera,
    world: Surroundings,
    settings: &TraceSettings,
) -> Result<Vec<Vec3>, ParamError> {
    crate::cpu::RenderSettings { width: settings.width, height: settings.height, samples: 1 }.validate()?;
    if !(1..=16).contains(&settings.samples_per_side) {
        return Err(ParamError::new("samples a side", "between 1 and 16", settings.samples_per_side));
    }
    check_scene(scene)?;
    camera.validate()?;
    let (w, n) = (settings.width as usize, settings.samples_per_side);
    let rays = RayGen::new(camera, settings.width, settings.height);
    let mut out = vec![Vec3::ZERO; w * settings.height as usize];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, px) in row.iter_mut().enumerate() {
            let mut sum = Vec3::ZERO;
            for sy in 0..n {
                for sx in 0..n {
                    let sub = Vec2::new((sx as f32 + 0.5) / n as f32, (sy as f32 + 0.5) / n as f32);
                    let seed = shift(x as u32, y as u32, sy * n + sx);
                    let c = trace_sample(scene, world, &rays, Vec2::new(x as f32, y as f32) + sub, seed);
                    sum += expose_and_map(c, scene.exposure, scene.tonemap);
                }
            }
            *px = sum / (n * n) as f32;
        }
    });
    Ok(out)
}

/// The two ways environment mapping can read `scene`'s cube map, named, for setting beside
/// the traced truth: distant, and box-projected from the scene's probe (turned on, its
/// position and box as they are).
pub fn lookup_variants(scene: &Scene) -> [(&'static str, Scene); 2] {
    let local = LocalProbe { local: true, ..scene.probe };
    [
        ("distant", Scene { probe: LocalProbe { local: false, ..local }, ..*scene }),
        ("box-projected", Scene { probe: local, ..*scene }),
    ]
}

/// The pixels of a `width × height` picture that lie wholly on the object: their centre's
/// primary ray and their eight neighbours' meet it. (A silhouette pixel mixes in the
/// background by each renderer's own sample pattern, which is not what a comparison of
/// lookups measures.) Row-major from the top; all false without an object.
pub fn object_pixels(scene: &Scene, camera: &OrbitCamera, width: u32, height: u32) -> Vec<bool> {
    let rays = RayGen::new(camera, width.max(1), height.max(1));
    let (w, h) = (width as i64, height as i64);
    let object = scene.object.and_then(|o| o.prepare());
    let on: Vec<bool> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let d = rays.dir(rays.ndc(Vec2::new(x as f32 + 0.5, y as f32 + 0.5)));
            let (near, far) = rays.clip_range(d);
            object.is_some_and(|o| o.intersect_within(rays.eye, d, near, far).is_some())
        })
        .collect();
    let at = |x: i64, y: i64| x >= 0 && y >= 0 && x < w && y < h && on[(y * w + x) as usize];
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| (-1..=1).all(|dy| (-1..=1).all(|dx| at(x + dx, y + dy))))
        .collect()
}

/// Trace to an 8-bit sRGB RGBA image.
pub fn render(
    scene: &Scene,
    camera: &OrbitCamera,
    world: Surroundings,
    settings: &TraceSettings,
) -> Result<image::RgbaImage, ParamError> {
    let linear = render_linear(scene, camera, world, settings)?;
    Ok(crate::cpu::srgb8_image(settings.width, settings.height, linear))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_the_capture_point_the_room_is_its_cube_map() {
        // The room's cube map is the traced room seen from its centre: away from edges
        // (tiles, letters, lines, which a texel averages) texel for texel, up to 8 bits.
        let cube = crate::builtin::room(256);
        let room = Surroundings::Room;
        let c = crate::builtin::ROOM.capture;
        let n = 2000;
        let errors: Vec<f32> = (0..n)
            .map(|k| {
                // A spiral over the sphere of directions.
                let y = 1.0 - 2.0 * (k as f32 + 0.5) / n as f32;
                let phi = k as f32 * 2.399_963;
                let r = (1.0 - y * y).sqrt();
                let d = Vec3::new(r * phi.cos(), y, r * phi.sin());
                (cube.sample(d) - room.radiance(c, d)).abs().max_element()
            })
            .collect();
        let close = errors.iter().filter(|&&e| e < 0.02).count();
        let mean = errors.iter().sum::<f32>() / n as f32;
        // About one direction in eight lands within a texel of an edge (grout, panel
        // lines and letters are 0.04-0.05 units wide, a texel up to 0.04).
        assert!(mean < 0.03, "mean {mean}");
        assert!(close as f32 > 0.82 * n as f32, "{close} of {n}");
    }

    #[test]
    fn the_walls_are_where_the_room_says() {
        let room = Surroundings::Room;
        let c = crate::builtin::ROOM.capture;
        // Straight down from the centre: the floor; up: the light panel.
        let floor = room.radiance(c, Vec3::NEG_Y);
        assert!(floor.max_element() < 0.8, "{floor}");
        assert!(room.radiance(c, Vec3::Y).min_element() > 0.9);
        // The +X wall is red, the -X wall green, +Z blue, -Z ochre (off the labels,
        // which sit at the capture height, and off the panel lines).
        let wall = |d: Vec3| room.radiance(c, d.normalize());
        let px = wall(Vec3::new(1.0, -0.3, 0.35));
        assert!(px.x > 2.0 * px.y && px.x > 2.0 * px.z, "+X {px}");
        let nx = wall(Vec3::new(-1.0, -0.3, 0.35));
        assert!(nx.y > 1.5 * nx.x, "-X {nx}");
        let pz = wall(Vec3::new(0.35, -0.3, 1.0));
        assert!(pz.z > 2.0 * pz.x, "+Z {pz}");
        // Through the window (-Z wall, x in 1.5..4, y in 0.2..3) the sky shows.
        let through = Vec3::new(2.2, 0.5, -5.0) - c;
        let sky = room.radiance(c, through.normalize());
        let expect = crate::builtin::sky_radiance(through.normalize(), 0.002);
        assert!((sky - expect).length() < 1e-5, "{sky} vs {expect}");
        // The +X wall's label reads left to right from inside (+Z is to the right there):
        // the X's crossing is ink, the gap between the glyphs is not.
        let on_x = room.radiance(Vec3::new(0.0, 1.5, 0.66), Vec3::X);
        assert!(on_x.max_element() < 0.1, "the X's crossing: {on_x}");
        let gap = room.radiance(Vec3::new(0.0, 1.5, 0.0), Vec3::X);
        assert!(gap.x > 0.3, "between the glyphs: {gap}");
    }

    #[test]
    fn refuses_what_it_does_not_trace() {
        let cam = OrbitCamera::default();
        let s = TraceSettings { width: 8, height: 8, samples_per_side: 2 };
        let mut glass = Scene::default();
        glass.material.transmission.weight = 1.0;
        let e = render_linear(&glass, &cam, Surroundings::Room, &s).unwrap_err();
        assert!(e.to_string().contains("transmission"), "{e}");
        let ibl = Scene { diffuse_ibl: true, ..Scene::default() };
        assert!(render_linear(&ibl, &cam, Surroundings::Room, &s).is_err());
        let turned = Scene { env_rotation_deg: 90.0, ..Scene::default() };
        let e = render_linear(&turned, &cam, Surroundings::Room, &s).unwrap_err();
        assert!(e.to_string().contains("rotation"), "{e}");
        let three = Scene { convention: crate::Convention::ThreeJs, ..Scene::default() };
        assert!(render_linear(&three, &cam, Surroundings::Room, &s).is_err());
        let full_turn = Scene { env_rotation_deg: 360.0, ..Scene::default() };
        assert!(render_linear(&full_turn, &cam, Surroundings::Room, &s).is_ok(), "a whole turn is none");
        let bad = TraceSettings { samples_per_side: 0, ..s };
        assert!(render_linear(&Scene::default(), &cam, Surroundings::Room, &bad).is_err());
        assert_eq!(Surroundings::of_environment("builtin:sky"), None);
    }

    #[test]
    fn glossy_rays_average_the_lobe_around_the_reflection() {
        let n = Vec3::Y;
        let v = Vec3::new(0.6, 0.8, 0.0);
        // A white furnace stays white at every roughness and view.
        for r in [0.05f32, 0.3, 0.7, 1.0] {
            let c = glossy_mean(|_| Vec3::ONE, n, v, 0.04, r, Vec2::new(0.3, 0.6));
            assert!((c - Vec3::ONE).abs().max_element() < 1e-5, "{r}: {c}");
        }
        // A nearly smooth surface sees what the mirror sees.
        let mirror = 2.0 * n.dot(v) * n - v;
        let field = |l: Vec3| Vec3::new(l.x.max(0.0), l.y.max(0.0), (-l.x).max(0.0));
        let smooth = glossy_mean(field, n, v, 0.04, 0.02, Vec2::ZERO);
        assert!((smooth - field(mirror)).abs().max_element() < 0.01, "{smooth} vs {}", field(mirror));
        // A rough one averages: half the sky bright, half dark gives something between,
        // weighted towards the mirror's side.
        let half = |l: Vec3| if l.x < 0.0 { Vec3::ONE } else { Vec3::ZERO };
        let rough = glossy_mean(half, n, v, 0.04, 0.6, Vec2::ZERO).x;
        assert!(rough > 0.5 && rough < 1.0, "{rough}");
        // The sample set turns with the seed (no two pixels share rays), the mean stays.
        let a = glossy_mean(half, n, v, 0.04, 0.6, shift(1, 2, 0)).x;
        let b = glossy_mean(half, n, v, 0.04, 0.6, shift(7, 3, 1)).x;
        assert!(a != b && (a - b).abs() < 0.15, "{a} {b}");
    }

    #[test]
    fn object_pixels_are_the_inside_of_the_silhouette() {
        let cam = OrbitCamera { yaw_deg: 0.0, pitch_deg: 0.0, ..OrbitCamera::default() };
        let mask = object_pixels(&Scene::default(), &cam, 64, 64);
        // The unit sphere seen head-on from 3.4 with a 50° field: a disc about the centre.
        assert!(mask[32 * 64 + 32]);
        assert!(!mask[0] && !mask[32 * 64]);
        let n = mask.iter().filter(|m| **m).count() as f32;
        let radius = (1.0f32 / 3.4).asin().tan() / 25f32.to_radians().tan() * 32.0;
        let disc = std::f32::consts::PI * radius * radius;
        assert!(n < disc && n > 0.8 * disc, "{n} of a disc of {disc}");
        let none = Scene { object: None, ..Scene::default() };
        assert!(!object_pixels(&none, &cam, 8, 8).iter().any(|m| *m));
    }
}
