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
//! Every object of the scene is traced (spheres, cubes and planes exactly, a glTF model's
//! triangles through a bounding-volume hierarchy, [`crate::bvh`], with its materials'
//! colours and F0 as the GPU has them): a reflected
//! ray that meets another object shades it, and so on up to [`MAX_BOUNCES`] surfaces a
//! path, after which the ray reads the surroundings as if nothing were in the way. Below
//! the first surface a rough object traces [`DEEP_GLOSSY_RAYS`] rays instead of
//! [`GLOSSY_RAYS`], so that the cost stays bounded. The surroundings are the room's
//! geometry, or a distant environment ([`Surroundings::Distant`]): the environment map at
//! infinity, exactly what a distant lookup assumes, so that against it only other objects
//! (and parallax) separate the approximations from the truth.
//!
//! Light through transmissive objects is traced through the real surfaces
//! ([`refraction`]): a solid's inner hits, a thin shell's two walls, a model's triangles.
//!
//! Not traced: rough refraction, a glTF primitive's own transmission, diffuse light from
//! the surroundings, shadows (the renderers have none either); each is refused with a
//! clear error.

pub mod capture;
mod lookups;
pub mod placement;
pub mod refraction;

pub use lookups::{lookup_variants, object_pixels, object_pixels_with, reflective_pixels_with};

use crate::bvh::MeshBvh;
use crate::camera::{OrbitCamera, RayGen};
use crate::cubemap::CubeMap;
use crate::geometry::{PreparedObject, Shape};
use crate::ibl::ggx::{ggx_half_vector, hammersley};
use crate::ibl::specular_fresnel;
use crate::material::{Material, ParamError, SurfacePoint, blend, fresnel, phong_with_ambient};
use crate::model::Model;
use crate::probe::LocalProbe;
use crate::scene::Scene;
use crate::tonemap::expose_and_map;
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// What surrounds the objects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Surroundings<'a> {
    /// `builtin:room`: its box and walls, as geometry.
    Room,
    /// An environment at infinity: the cube map's level 0 along the direction (bilinear;
    /// the supersampling filters), turned into the environment's own frame by `to_env`
    /// ([`Surroundings::distant`]).
    Distant {
        /// The environment.
        cube: &'a CubeMap,
        /// World to environment directions ([`Scene::env_matrix`]).
        to_env: glam::Mat3,
    },
}

impl Surroundings<'_> {
    /// The surroundings an environment spec stands for as geometry, if it has any.
    pub fn of_environment(spec: &str) -> Option<Surroundings<'static>> {
        (spec.trim() == "builtin:room").then_some(Surroundings::Room)
    }

    /// `cube` at infinity, turned as `scene` turns its environment.
    pub fn distant<'c>(cube: &'c CubeMap, scene: &Scene) -> Surroundings<'c> {
        Surroundings::Distant { cube, to_env: scene.env_matrix() }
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
            Surroundings::Distant { cube, to_env } => cube.sample(to_env * d),
        }
    }
}

/// Surfaces a traced path meets at most; past them a ray reads the surroundings.
pub const MAX_BOUNCES: u32 = 4;

/// Glossy rays a sample below the first surface.
pub const DEEP_GLOSSY_RAYS: u32 = 4;

/// Reflection rays traced from a rough surface for each primary sample.
pub const GLOSSY_RAYS: u32 = 32;

/// The radiance a rough surface at normal `n`, seen along `v`, reflects from `radiance`
/// (arriving from a direction): the mean over `rays` GGX-sampled reflection rays,
/// each weighted by the BRDF over its pdf (Schlick on v·h times Smith's G, the exact
/// GGX masking of each direction, over the half vector's pdf), normalised by the weights'
/// sum. (Schlick-GGX's fit, k = α/2, leaned the rim of rough metal 0.5 codes away from a
/// path tracer's; `tests/data/truth`.) The
/// Hammersley set is turned by `shift` (Cranley–Patterson), so that neighbouring samples
/// take different rays.
fn glossy_mean(
    rays: u32,
    radiance: impl Fn(Vec3) -> Vec3,
    n: Vec3,
    v: Vec3,
    f0: f32,
    roughness: f32,
    shift: Vec2,
) -> Vec3 {
    let alpha = roughness * roughness;
    let a2 = alpha * alpha;
    let g1 = |x: f32| 2.0 * x / (x + (a2 + (1.0 - a2) * x * x).sqrt());
    let n_dot_v = n.dot(v).max(1e-4);
    let (mut sum, mut weights) = (Vec3::ZERO, 0.0f32);
    for i in 0..rays {
        let xi = (hammersley(i, rays) + shift).fract();
        let (h, n_dot_h) = ggx_half_vector(xi, n, alpha);
        let v_dot_h = v.dot(h);
        let l = 2.0 * v_dot_h * h - v;
        let n_dot_l = n.dot(l);
        if n_dot_l <= 0.0 || v_dot_h <= 0.0 {
            continue;
        }
        let w = crate::optics::schlick(f0, v_dot_h) * g1(n_dot_v) * g1(n_dot_l) * v_dot_h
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

/// Check that the tracer handles `scene` in `world`: built-in shapes, opaque, no diffuse
/// light from the environment, and for the room no turn or mirror of the environment (the
/// traced room stands in the world; a turned lookup would no longer be of the same room).
pub fn check_scene(scene: &Scene, world: Surroundings<'_>) -> Result<(), ParamError> {
    check_scene_with(scene, world, None)
}

/// [`check_scene`] with the glTF model the main object may be.
pub fn check_scene_with(
    scene: &Scene,
    world: Surroundings<'_>,
    model: Option<&Model>,
) -> Result<(), ParamError> {
    scene.validate()?;
    if scene.object.is_some_and(|o| o.shape == Shape::Model) {
        let Some(model) = model else {
            return Err(ParamError::new("object", "a loaded glTF model for the ray tracer", "no model"));
        };
        if model.primitives.iter().any(|p| p.material.transmission.is_some()) && scene.material.env_mapping {
            return Err(ParamError::new(
                "model",
                "without glTF transmission materials for the ray tracer (a primitive's own \
                 transmission is not traced; the scene's --material is)",
                "a transmissive material",
            ));
        }
    }
    for (_, m) in scene.objects() {
        if m.env_mapping && m.transmission.is_on() && m.roughness > 0.0 {
            return Err(ParamError::new(
                "roughness",
                "0 for a transmissive object in the ray tracer (rough refraction is not traced)",
                m.roughness,
            ));
        }
    }
    let (cos, sin) = scene.env_rotation();
    if world == Surroundings::Room && (cos < 0.0 || sin.abs() > 1e-6) {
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

/// One object's surface: analytic, or a model's triangles.
enum Surface {
    Analytic(PreparedObject),
    Mesh(Box<MeshBvh>),
}

/// Where a ray meets an object: its index, the distance, the unit normal, and on a model
/// the base colour and F0 its material has there.
type Hit = (usize, f32, Vec3, Option<(Vec3, f32)>);

/// The scene's objects, ready for rays.
struct Objects<'a> {
    list: Vec<(Surface, &'a Material)>,
}

impl<'a> Objects<'a> {
    fn of(scene: &'a Scene, model: Option<&Model>) -> Self {
        let surface = |o: crate::SceneObject| match (o.shape, model) {
            (Shape::Model, Some(m)) => Some(Surface::Mesh(Box::new(MeshBvh::build(m, &o.transform)))),
            _ => o.prepare().map(Surface::Analytic),
        };
        Objects { list: scene.objects().filter_map(|(o, m)| Some((surface(o)?, m))).collect() }
    }

    /// The nearest hit with `t_min < t <= t_max`.
    fn nearest(&self, o: Vec3, d: Vec3, t_min: f32, t_max: f32) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for (k, (surface, _)) in self.list.iter().enumerate() {
            let limit = best.map_or(t_max, |b| b.1);
            let hit = match surface {
                Surface::Analytic(obj) => {
                    obj.intersect_within(o, d, t_min, limit).map(|(t, n)| (k, t, n, None))
                }
                Surface::Mesh(bvh) => bvh
                    .intersect(o, d, t_min.max(1e-4), limit)
                    .map(|h| (k, h.t, h.normal, Some((h.base_color, h.f0)))),
            };
            if let Some(h) = hit
                && best.is_none_or(|b| h.1 < b.1)
            {
                best = Some(h);
            }
        }
        best
    }
}

/// What a traced sample reads: the scene, its objects and its surroundings.
struct Tracer<'a> {
    scene: &'a Scene,
    objects: Objects<'a>,
    world: Surroundings<'a>,
}

impl Tracer<'_> {
    /// Linear radiance arriving at `o` from along `d`, having met `depth` surfaces so far.
    fn radiance(&self, o: Vec3, d: Vec3, depth: u32, seed: Vec2) -> Vec3 {
        if depth >= MAX_BOUNCES {
            return self.world.radiance(o, d);
        }
        match self.objects.nearest(o, d, 1e-4, f32::INFINITY) {
            Some((k, t, n, on_mesh)) => self.shade(k, o + t * d, n, on_mesh, -d, depth + 1, seed),
            None => self.world.radiance(o, d),
        }
    }

    /// Linear radiance leaving object `k` at `at` (outward normal `n`) towards `v`, this
    /// being the `depth`-th surface of the path.
    #[allow(clippy::too_many_arguments)]
    fn shade(
        &self,
        k: usize,
        at: Vec3,
        n: Vec3,
        on_mesh: Option<(Vec3, f32)>,
        v: Vec3,
        depth: u32,
        seed: Vec2,
    ) -> Vec3 {
        let scene = self.scene;
        let own = self.objects.list[k].1;
        // On a model, its material's colour and (unless one is chosen) F0, as the GPU has.
        let model_material = on_mesh.map(|(base, f0)| Material {
            base_color: base,
            f0: if own.f0_from_model { crate::F0::new(f0).unwrap_or(own.f0) } else { own.f0 },
            ..*own
        });
        let m = model_material.as_ref().unwrap_or(own);
        // A model's normal already faces the ray (crate::bvh::MeshHit::normal).
        let n = if on_mesh.is_none() && n.dot(v) < 0.0 { -n } else { n };
        let p = SurfacePoint { n, v };
        let l_d = phong_with_ambient(m, &scene.light, &p, Vec3::splat(m.ambient));
        if !m.env_mapping {
            return l_d;
        }
        // Rays leave a hair above the surface, so that they cannot meet it again.
        let from = at + n * 1e-4;
        // Each ray's deeper glossy set turns by its own direction, so that rays differ.
        let incoming = |l: Vec3| {
            let turned = (Vec2::new(seed.y, seed.x) + Vec2::new(l.x, l.z) * 97.0).fract_gl();
            self.radiance(from, l, depth, turned)
        };
        let t = &m.transmission;
        if t.is_on() {
            // Light through the object (refraction.rs): each channel's path, with
            // dispersion; the green index's for all without. As the renderers blend it:
            // F·L_m + (1 − F)·(t·L_t + (1 − t)·L_d), F from the index.
            let l_m = incoming(p.reflection());
            let iors = t.channel_iors();
            let cos_v = p.n_dot_v();
            let channel = |c: usize| {
                let l_t = self.through(k, t, (at, p.n, p.v), iors[c], depth, seed);
                (t.fresnel(cos_v, 1.0, iors[c]), l_t)
            };
            let per = if t.dispersion > 0.0 { [channel(0), channel(1), channel(2)] } else { [channel(1); 3] };
            let mut out = Vec3::ZERO;
            for c in 0..3 {
                let (f, l_t) = per[c];
                out[c] = f * l_m[c] + (1.0 - f) * (t.weight * l_t[c] + (1.0 - t.weight) * l_d[c]);
            }
            return out;
        }
        if m.roughness > 0.0 {
            let rays = if depth == 1 { GLOSSY_RAYS } else { DEEP_GLOSSY_RAYS };
            let l_m = glossy_mean(rays, incoming, p.n, p.v, m.f0.get(), m.roughness, seed);
            return blend(m, specular_fresnel(m.f0.get(), m.roughness, p.n_dot_v()), l_m, l_d);
        }
        blend(m, fresnel(m, &p), incoming(p.reflection()), l_d)
    }

    /// Linear radiance of one sample at framebuffer position `pos`, before exposure;
    /// `seed` turns the glossy rays' sample set.
    fn sample(&self, rays: &RayGen, pos: Vec2, seed: Vec2) -> Vec3 {
        let dir = rays.dir(rays.ndc(pos));
        let (near, far) = rays.clip_range(dir);
        if let Some((k, t, n, on_mesh)) = self.objects.nearest(rays.eye, dir, near, far) {
            return self.shade(k, rays.eye + t * dir, n, on_mesh, -dir, 1, seed);
        }
        let scene = self.scene;
        if !scene.skybox {
            return scene.background;
        }
        self.world.radiance(rays.eye, dir)
    }
}

/// Trace `scene` from `camera` to linear RGB, row-major from the top.
pub fn render_linear(
    scene: &Scene,
    camera: &OrbitCamera,
    world: Surroundings<'_>,
    settings: &TraceSettings,
) -> Result<Vec<Vec3>, ParamError> {
    render_linear_with(scene, camera, world, settings, None)
}

/// [`render_linear`] with the glTF model the main object may be (its triangles through a
/// bounding-volume hierarchy, [`crate::bvh`]).
pub fn render_linear_with(
    scene: &Scene,
    camera: &OrbitCamera,
    world: Surroundings<'_>,
    settings: &TraceSettings,
    model: Option<&Model>,
) -> Result<Vec<Vec3>, ParamError> {
    render_linear_counted(scene, camera, world, settings, model, None)
}

/// [`render_linear_with`], counting finished rows in `rows` (for a progress bar: 64
/// mirrors took 48 s, silently).
pub fn render_linear_counted(
    scene: &Scene,
    camera: &OrbitCamera,
    world: Surroundings<'_>,
    settings: &TraceSettings,
    model: Option<&Model>,
    rows: Option<&std::sync::atomic::AtomicUsize>,
) -> Result<Vec<Vec3>, ParamError> {
    crate::cpu::RenderSettings { width: settings.width, height: settings.height, samples: 1 }.validate()?;
    crate::cpu::check_samples_a_side(settings.samples_per_side)?;
    check_scene_with(scene, world, model)?;
    camera.validate()?;
    let tracer = Tracer { scene, objects: Objects::of(scene, model), world };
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
                    let c = tracer.sample(&rays, Vec2::new(x as f32, y as f32) + sub, seed);
                    sum += expose_and_map(c, scene.exposure, scene.tonemap);
                }
            }
            *px = sum / (n * n) as f32;
        }
        if let Some(r) = rows {
            r.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
    });
    Ok(out)
}

/// Trace to an 8-bit sRGB RGBA image.
pub fn render(
    scene: &Scene,
    camera: &OrbitCamera,
    world: Surroundings<'_>,
    settings: &TraceSettings,
) -> Result<image::RgbaImage, ParamError> {
    render_with(scene, camera, world, settings, None)
}

/// [`render`] with the glTF model the main object may be.
pub fn render_with(
    scene: &Scene,
    camera: &OrbitCamera,
    world: Surroundings<'_>,
    settings: &TraceSettings,
    model: Option<&Model>,
) -> Result<image::RgbaImage, ParamError> {
    let linear = render_linear_with(scene, camera, world, settings, model)?;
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
        let mut frosted = Scene::default();
        frosted.material.transmission.weight = 1.0;
        frosted.material.roughness = 0.3;
        let e = render_linear(&frosted, &cam, Surroundings::Room, &s).unwrap_err();
        assert!(e.to_string().contains("rough refraction"), "{e}");
        frosted.material.roughness = 0.0;
        assert!(render_linear(&frosted, &cam, Surroundings::Room, &s).is_ok(), "smooth glass is traced");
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
            let c = glossy_mean(GLOSSY_RAYS, |_| Vec3::ONE, n, v, 0.04, r, Vec2::new(0.3, 0.6));
            assert!((c - Vec3::ONE).abs().max_element() < 1e-5, "{r}: {c}");
        }
        // A nearly smooth surface sees what the mirror sees.
        let mirror = 2.0 * n.dot(v) * n - v;
        let field = |l: Vec3| Vec3::new(l.x.max(0.0), l.y.max(0.0), (-l.x).max(0.0));
        let smooth = glossy_mean(GLOSSY_RAYS, field, n, v, 0.04, 0.02, Vec2::ZERO);
        assert!((smooth - field(mirror)).abs().max_element() < 0.01, "{smooth} vs {}", field(mirror));
        // A rough one averages: half the sky bright, half dark gives something between,
        // weighted towards the mirror's side.
        let half = |l: Vec3| if l.x < 0.0 { Vec3::ONE } else { Vec3::ZERO };
        let rough = glossy_mean(GLOSSY_RAYS, half, n, v, 0.04, 0.6, Vec2::ZERO).x;
        assert!(rough > 0.5 && rough < 1.0, "{rough}");
        // The sample set turns with the seed (no two pixels share rays), the mean stays.
        let a = glossy_mean(GLOSSY_RAYS, half, n, v, 0.04, 0.6, shift(1, 2, 0)).x;
        let b = glossy_mean(GLOSSY_RAYS, half, n, v, 0.04, 0.6, shift(7, 3, 1)).x;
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
