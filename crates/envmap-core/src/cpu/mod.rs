//! The CPU reference renderer: the oracle the GPU renderer is tested against.
//!
//! Per pixel it does exactly what the shaders do, in the same order:
//!
//! 1. the primary ray from the eye through the pixel, built from the inverse
//!    view-projection ([`RayGen::dir`]);
//! 2. if the ray hits the object (exact analytic intersection), N and V = −ray give
//!    `R = 2(N·V)N − V`, `L_m` = the cube map along R, `L_d` = Phong, `F` = Schlick, and
//!    `L_o = F·L_m + (1 − F)·L_d` ([`crate::material`]);
//! 3. otherwise the skybox: the cube map along the ray (or the background colour);
//! 4. exposure and tone mapping, per sample; then linear to 8-bit sRGB.
//!
//! Several objects: a primary ray shades the nearest it meets, each with its own
//! material. With dynamic reflections the main object's reflections read a cube map of the
//! scene around it, captured at its centre first ([`capture`], through the same face
//! cameras as the GPU's, [`crate::cube::face_camera`]); the environment itself is not
//! ray traced, so other objects show in reflections only so (see [`crate::trace`]).
//!
//! Rough surfaces read the GGX-prefiltered chain with the split-sum Fresnel, and diffuse
//! image-based lighting takes the ambient term from spherical harmonics ([`crate::ibl`]).
//! With a local probe ([`crate::probe`]), reflections and the skybox look up box-projected
//! directions; diffuse light and refraction still read the environment as distant.
//! Reflection probes ([`crate::probes`]) blend over the environment's reflection per
//! sample, each box-projected by its own box.
//!
//! Every lookup is trilinear from the mip chain at the level of detail a GPU would pick:
//! the lookup directions of the neighbouring pixels (one right, one down) give the
//! footprint, as a GPU's derivatives do ([`crate::CubeMap::lod`]). Without this, a curved mirror
//! that shrinks the environment would alias on the CPU and blur on the GPU.
//!
//! With 4 samples a pixel it uses the standard 4× MSAA sample positions and averages in
//! linear light, as a GPU resolve of an sRGB target does. Rows run in parallel (rayon).
//!
//! The environment comes prepared ([`PreparedEnvironment`], with at least
//! [`Needs::cpu_render`] of the scene), so nothing is built inside the parallel loop.

use crate::camera::{OrbitCamera, RayGen};
use crate::color::linear_to_srgb8;
use crate::cubemap::CubeMap;
use crate::footprint::Spread;
use crate::geometry::{PreparedObject, Shape};
use crate::ibl::{
    Needs, PreparedEnvironment, glossy_fresnel, irradiance_over_pi, sample_specular, specular_fresnel,
};
use crate::interreflect::{Mirror, follow};
use crate::material::Material;
use crate::material::{ParamError, SurfacePoint, blend, fresnel, phong_with_ambient};
use crate::mips::MipChain;
use crate::optics::f0_from_ior;
use crate::probe::{LocalProbe, depth_corrected};
use crate::probes::ProbeSet;
use crate::refract::{BOUNCES, Path, Volume, trace};
use crate::scene::Scene;
use crate::tonemap::expose_and_map;
use glam::{Vec2, Vec3};

use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

mod settings;
pub use settings::{MAX_IMAGE_SIDE, MSAA4_POSITIONS, RenderSettings};

/// What the shading of one sample reads from the prepared environment.
#[derive(Clone, Copy)]
struct EnvParts<'a> {
    mips: &'a MipChain,
    prefiltered: &'a [CubeMap],
    irradiance: Option<[Vec3; 9]>,
}

impl<'a> EnvParts<'a> {
    fn of(env: &'a PreparedEnvironment, scene: &Scene) -> Result<Self, ParamError> {
        Self::with(env, Needs::cpu_render(scene))
    }

    fn with(env: &'a PreparedEnvironment, needs: Needs) -> Result<Self, ParamError> {
        let missing = env.missing(needs);
        let mips = env.mips().filter(|_| missing.is_nothing()).ok_or_else(|| {
            ParamError::new(
                "environment",
                "prepared for this scene (PreparedEnvironment::prepare with Needs::cpu_render)",
                format!("one missing {missing:?}"),
            )
        })?;
        Ok(EnvParts { mips, prefiltered: env.prefiltered().unwrap_or(&[]), irradiance: env.irradiance() })
    }

    /// The reflection along cube-frame direction `d`, its neighbours' `dx` and `dy` giving
    /// the footprint: the mirror lookup, or a rough surface's level of the chain.
    fn reflection(&self, d: Vec3, (dx, dy): (Vec3, Vec3), roughness: f32) -> Vec3 {
        if roughness > 0.0 {
            sample_specular(self.mips, self.prefiltered, d, (dx, dy), roughness)
        } else {
            self.mips.sample_footprint(d, (dx, dy), Spread::Wide)
        }
    }
}

/// One object as it is shaded: its surface, its material, the cube map its reflections
/// read, and the probe they are box-projected with.
#[derive(Clone)]
struct Shaded<'a> {
    obj: PreparedObject,
    material: &'a Material,
    env: EnvParts<'a>,
    probe: LocalProbe,
    // A dynamic cube's distances and its capture point: lookups are depth-corrected.
    depth: Option<(&'a CubeMap, Vec3)>,
    // The bounds of what the capture shows (crate::probe::depth_corrected).
    near: Option<Vec<glam::Vec4>>,
}

/// Everything one picture's samples read: the objects (the main one first) and the sky.
struct Frame<'a> {
    scene: &'a Scene,
    objects: Vec<Shaded<'a>>,
    sky: EnvParts<'a>,
    /// The distance, in pixels, to the neighbours whose lookups give a sample's footprint:
    /// the sample's share of its pixel (one for one sample, a half for four), so that the
    /// samples' footprints tile the pixel as the GPU's one footprint covers it.
    spacing: f32,
    /// With exact reflections, what reflected rays can meet: every object, by its index
    /// in `objects`.
    mirrors: Vec<(usize, Mirror<'a>)>,
    /// The scene's reflection probes in the rule's order, each with its cube map and,
    /// searched by depth, the distances its alpha holds.
    probes: Option<ProbeParts<'a>>,
}

impl<'a> Frame<'a> {
    /// The frame of `scene`: every object reads `env`, except a main object with dynamic
    /// reflections, which reads `dynamic` as a distant environment (it was captured at its
    /// centre). `main` false leaves the main object out (a capture around it).
    fn new(
        scene: &'a Scene,
        env: EnvParts<'a>,
        dynamic: Option<&'a DynamicEnv>,
        main: bool,
    ) -> Result<Frame<'a>, ParamError> {
        let mut objects = Vec::with_capacity(scene.props.len() + 1);
        if main
            && let Some(o) = scene.object
            && let Some(obj) = o.prepare()
        {
            let near = scene.near_bounds(o.transform.translation);
            let (env, probe, depth) = match dynamic {
                // The irradiance stays the environment's: the capture is for reflections.
                Some(d) => (
                    EnvParts { irradiance: env.irradiance, ..EnvParts::with(&d.prepared, Needs::NOTHING)? },
                    // Rays that meet nothing near read the environment as the probe does.
                    scene.probe,
                    Some((&d.depth, o.transform.translation)),
                ),
                None => (env, scene.probe, None),
            };
            objects.push(Shaded { obj, material: &scene.material, env, probe, depth, near });
        }
        for p in &scene.props {
            if let Some(obj) = p.object.prepare() {
                let probe = scene.probe;
                objects.push(Shaded { obj, material: &p.material, env, probe, depth: None, near: None });
            }
        }
        let mirrors = if scene.exact_reflections() {
            objects
                .iter()
                .enumerate()
                .map(|(k, o)| (k, Mirror { object: o.obj, material: o.material }))
                .collect()
        } else {
            Vec::new()
        };
        Ok(Frame { scene, objects, sky: env, spacing: 1.0, mirrors, probes: None })
    }
}

/// What a main object with dynamic reflections reads on the CPU: the scene around it
/// captured at its centre ([`capture`]), with its mip chain and, for a rough object, its
/// prefiltered chain; and the distances the capture saw.
struct DynamicEnv {
    prepared: PreparedEnvironment,
    // One over the distance from the capture point in every channel (the GPU keeps it in
    // alpha).
    depth: CubeMap,
}

/// The main object's dynamic environment, `None` without dynamic reflections.
fn dynamic_env(scene: &Scene, env: EnvParts<'_>) -> Result<Option<DynamicEnv>, ParamError> {
    if !scene.dynamic_on() {
        return Ok(None);
    }
    let (cube, depth) = capture_with(scene, env)?;
    let needs = Needs { mips: true, prefiltered: scene.material.roughness > 0.0, sh9: false };
    Ok(Some(DynamicEnv { prepared: PreparedEnvironment::with(cube, needs), depth }))
}

/// Near and far planes of a dynamic capture: close enough to see a neighbour that
/// touches the object, far enough for any scene.
pub const CAPTURE_CLIP: (f32, f32) = (0.01, 1000.0);

/// The scene around the main object as a linear HDR cube map of
/// `scene.dynamic.size`² faces, captured at its centre: the sky and every other object,
/// shaded as the renderer shades them (one sample a texel, no exposure or tone mapping),
/// looked up by the main object's reflections as its environment. Its alpha channel holds
/// one over the distance from the capture point to what each texel shows (0 for the
/// sky), for depth-corrected lookups ([`crate::probe::depth_corrected`]). Fails without a
/// main object.
pub fn capture(scene: &Scene, env: &PreparedEnvironment) -> Result<CubeMap, ParamError> {
    scene.validate()?;
    Ok(capture_with(scene, EnvParts::of(env, scene)?)?.0)
}

fn capture_with(scene: &Scene, env: EnvParts<'_>) -> Result<(CubeMap, CubeMap), ParamError> {
    let Some(object) = scene.object else {
        return Err(ParamError::new("dynamic reflections", "a main object to capture around", "none"));
    };
    let centre = object.transform.translation;
    let frame = Frame::new(scene, env, None, false)?;
    let n = scene.dynamic.size as usize;
    let to_env = scene.env_matrix();
    let mut data = vec![0.0f32; 6 * n * n * 4];
    let mut depth = vec![0.0f32; 6 * n * n * 4];
    for ((f, g), face) in data.chunks_mut(n * n * 4).zip(depth.chunks_mut(n * n * 4)).zip(crate::Face::ALL) {
        let (near, far) = CAPTURE_CLIP;
        let rays = RayGen::for_face(face, centre, to_env, near, far, scene.dynamic.size);
        f.par_chunks_mut(n * 4).zip(g.par_chunks_mut(n * 4)).enumerate().for_each(|(y, (row, drow))| {
            for (x, (px, dpx)) in row.chunks_mut(4).zip(drow.chunks_mut(4)).enumerate() {
                let pos = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let c = shade_linear(&frame, &rays, pos);
                // How near what the texel shows is to the capture point (the sky: 0).
                let near = nearest(&frame.objects, &rays, rays.dir(rays.ndc(pos)))
                    .map_or(0.0, |(_, at, _)| 1.0 / (at - centre).length().max(1e-6));
                px.copy_from_slice(&[c.x, c.y, c.z, near]);
                dpx.copy_from_slice(&[near, near, near, 1.0]);
            }
        });
    }
    let cube = |data, label| {
        CubeMap::from_linear_f32(scene.dynamic.size, data, label)
            .map_err(|e| ParamError::new("dynamic cube map", "a whole cube", e))
    };
    Ok((cube(data, "dynamic cube map")?, cube(depth, "dynamic cube map distances")?))
}

/// Linear radiance of the pixel sample at framebuffer position `pos` (with dynamic
/// reflections, each call captures the cube map anew: for many samples, render).
pub fn shade_sample(
    scene: &Scene,
    env: &PreparedEnvironment,
    rays: &RayGen,
    pos: Vec2,
) -> Result<Vec3, ParamError> {
    let parts = EnvParts::of(env, scene)?;
    let dynamic = dynamic_env(scene, parts)?;
    let frame = Frame::new(scene, parts, dynamic.as_ref(), true)?;
    Ok(expose_and_map(shade_linear(&frame, rays, pos), scene.exposure, scene.tonemap))
}

/// Where primary ray `dir` from the eye meets `object` between the clip planes: the
/// distance, the point, and the surface there (N facing the viewer).
fn hit(object: &PreparedObject, rays: &RayGen, dir: Vec3) -> Option<(f32, Vec3, SurfacePoint)> {
    let eye = rays.eye;
    let (near, far) = rays.clip_range(dir);
    let (t, n) = object.intersect_within(eye, dir, near, far)?;
    let v = -dir;
    // Seen from inside, the surface faces the other way (the GPU uses front_facing).
    let n = if n.dot(v) < 0.0 { -n } else { n };
    Some((t, eye + t * dir, SurfacePoint { n, v }))
}

/// The nearest object primary ray `dir` meets: its index, the point and the surface.
fn nearest(objects: &[Shaded<'_>], rays: &RayGen, dir: Vec3) -> Option<(usize, Vec3, SurfacePoint)> {
    let mut best: Option<(f32, usize, Vec3, SurfacePoint)> = None;
    for (k, o) in objects.iter().enumerate() {
        if let Some((t, at, p)) = hit(&o.obj, rays, dir)
            && best.as_ref().is_none_or(|b| t < b.0)
        {
            best = Some((t, k, at, p));
        }
    }
    best.map(|(_, k, at, p)| (k, at, p))
}

/// Linear HDR radiance of one sample, before exposure and tone mapping.
fn shade_linear(frame: &Frame<'_>, rays: &RayGen, pos: Vec2) -> Vec3 {
    let scene = frame.scene;
    // Every lookup reads the environment in its own (rotated) frame.
    let e = |d: Vec3| scene.env_dir(d);
    let dir_at = |p: Vec2| rays.dir(rays.ndc(p));
    let dir = dir_at(pos);
    if let Some((k, at, p)) = nearest(&frame.objects, rays, dir) {
        return shade_surface(frame, k, rays, (pos, frame.spacing), at, p);
    }
    if scene.skybox {
        let sky = frame.sky;
        // With a local probe the sky is the room around the eye, box-projected too.
        let look = |d: Vec3| e(scene.probe.lookup_dir(rays.eye, d));
        let (dx, dy) = (Vec2::X * frame.spacing, Vec2::Y * frame.spacing);
        sky.mips.sample_footprint(look(dir), (look(dir_at(pos + dx)), look(dir_at(pos + dy))), Spread::Wide)
    } else {
        scene.background
    }
}

/// Linear HDR radiance of the sample at `pos` whose primary ray meets object `k` of the
/// frame at `at`; its footprint reaches `spacing` pixels to its neighbours.
fn shade_surface(
    frame: &Frame<'_>,
    k: usize,
    rays: &RayGen,
    (pos, spacing): (Vec2, f32),
    at: Vec3,
    p: SurfacePoint,
) -> Vec3 {
    let (scene, object, sky) = (frame.scene, &frame.objects[k], frame.sky);
    let (obj, env, probe, m) = (&object.obj, object.env, &object.probe, object.material);
    let e = |d: Vec3| scene.env_dir(d);
    let dir_at = |p: Vec2| rays.dir(rays.ndc(p));
    // What a neighbouring sample (one pixel over along `step`) sees of the same smooth
    // patch of surface, as a GPU's derivatives do: the hit there, or, past a silhouette or
    // a crease, the hit on the other side (`backward` is true).
    let neighbour_hit = |step: Vec2| -> Option<((Vec3, SurfacePoint), bool)> {
        let on_patch = |q: Vec2| {
            hit(obj, rays, dir_at(q)).filter(|(_, _, pq)| pq.n.dot(p.n) > 0.9).map(|(_, a, pq)| (a, pq))
        };
        on_patch(pos + step).map(|h| (h, false)).or_else(|| on_patch(pos - step).map(|h| (h, true)))
    };
    let (step_x, step_y) = (Vec2::X * spacing, Vec2::Y * spacing);
    let hx = neighbour_hit(step_x);
    let hy = neighbour_hit(step_y);
    // A neighbour's direction from its own (forward) or mirrored (backward) one; with
    // neither, `fallback`.
    let step_dir = |h: &Option<((Vec3, SurfacePoint), bool)>,
                    own: Vec3,
                    of: &dyn Fn(&(Vec3, SurfacePoint)) -> Vec3,
                    fallback: Vec3| match h {
        Some((nh, false)) => of(nh),
        Some((nh, true)) => 2.0 * own - of(nh),
        None => fallback,
    };
    let ambient = if let (true, Some(k)) = (scene.diffuse_ibl, &env.irradiance) {
        irradiance_over_pi(k, e(p.n))
    } else {
        Vec3::splat(m.ambient)
    };
    let l_d = phong_with_ambient(m, &scene.light, &p, ambient);
    // Past a silhouette a GPU extrapolates the triangle: the neighbour's view mirrored in
    // this normal. Reflections read the cube map box-projected from where they start when
    // the probe is local (`probe_dir` in the shaders), the neighbours' from theirs.
    let on_probe = |q: Vec3, r: Vec3| probe.lookup_dir(q, r);
    // With a dynamic cube, the lookup is depth-corrected from its capture point; a ray
    // that meets nothing it shows reads the environment (a mirror) or r (a rough lobe).
    let glossy = m.roughness > 0.0;
    // Where a rough surface's lobe points: towards N from R at grazing angles.
    let lobe_dir = |sp: &SurfacePoint| {
        let r = sp.reflection();
        if glossy { crate::ibl::dominant_dir(sp.n, r, m.roughness) } else { r }
    };
    let look = |q: Vec3, r: Vec3| match object.depth {
        Some((depth, c)) => {
            depth_corrected(q - c, r, object.near.as_deref(), |x| depth.sample(e(x)).x).unwrap_or(r)
        }
        None => on_probe(q, r),
    };
    let reflected = |look: &dyn Fn(Vec3, Vec3) -> Vec3| {
        let local = |h: &(Vec3, SurfacePoint)| look(h.0, lobe_dir(&h.1));
        let r_env = local(&(at, p));
        let beside = |step: Vec2| {
            let r = crate::optics::reflect(p.n, -dir_at(pos + step));
            look(at, if glossy { crate::ibl::dominant_dir(p.n, r, m.roughness) } else { r })
        };
        (r_env, step_dir(&hx, r_env, &local, beside(step_x)), step_dir(&hy, r_env, &local, beside(step_y)))
    };
    // With exact reflections, each reflected ray first meets the other objects
    // (interreflect::follow): the lookup is along the last direction, from where it leaves.
    let exact = !frame.mirrors.is_empty() && m.env_mapping;
    let ambient_of = |hit: &Material, n: Vec3| match (scene.diffuse_ibl, &env.irradiance) {
        (true, Some(k)) => irradiance_over_pi(k, e(n)),
        _ => Vec3::splat(hit.ambient),
    };
    let chain = |q: Vec3, r: Vec3| follow(&frame.mirrors, Some(k), q, r, &scene.light, &ambient_of);
    let (r_env, rx, ry) = if exact {
        reflected(&|q: Vec3, r: Vec3| {
            let c = chain(q, r);
            on_probe(c.from, c.dir)
        })
    } else {
        reflected(&look)
    };
    // Along d, filtered by the footprint its neighbours' directions dx and dy give.
    let lookup = |d: Vec3, dx: Vec3, dy: Vec3| env.reflection(e(d), (e(dx), e(dy)), m.roughness);
    let misses = object.depth.is_some_and(|(depth, c)| {
        depth_corrected(at - c, p.reflection(), object.near.as_deref(), |x| depth.sample(e(x)).x).is_none()
    });
    let l_m = if misses && !glossy {
        // The environment itself, as the scene's probe reads it (the GPU's `sky_tex`).
        let (r_sky, sx, sy) = reflected(&on_probe);
        sky.mips.sample_footprint(e(r_sky), (e(sx), e(sy)), Spread::Wide)
    } else {
        lookup(r_env, rx, ry)
    };
    let l_m = if exact {
        let c = chain(at, lobe_dir(&p));
        c.add + c.weight * l_m
    } else {
        l_m
    };
    // The probes over the environment, by the rule (crate::probes; `blend_probes` in
    // shaders/probes.wgsl): each box-projected from here by its proxy box, in world space.
    let l_m = match &frame.probes {
        Some((set, envs)) if m.env_mapping && object.depth.is_none() => {
            let blend = set.weights(at);
            let mixed = blend.mixed(|i| {
                let (probe, (env, near)) = (&set.ordered[i], &envs[i]);
                let (d, dx, dy) = reflected(&|q: Vec3, r: Vec3| probe.lookup_dir(q, r, near.as_ref()));
                let seen = probe.lookup(at, lobe_dir(&p), near.as_ref()).1;
                // Probes are captured in the world's frame: no environment turn.
                (env.reflection(d, (dx, dy), m.roughness), seen)
            });
            l_m * blend.sky() + mixed
        }
        _ => l_m,
    };
    let t = &m.transmission;
    if !(m.env_mapping && t.is_on()) {
        let f = if glossy { specular_fresnel(m.f0.get(), m.roughness, p.n_dot_v()) } else { fresnel(m, &p) };
        return blend(m, f, l_m, l_d);
    }
    // Refraction: each channel's path (one, without dispersion), every lookup at the level
    // of detail its neighbours' paths give.
    let iors = t.channel_iors();
    let sigma = t.sigma();
    let volume = Volume::Exact(obj);
    let path_of = |h: &(Vec3, SurfacePoint), c: usize| trace(t, volume, h.0, h.1.n, h.1.v, iors[c], sigma).0;
    // Channel c's path: (F at the entry, L_t in all three channels).
    let channel = |c: usize| -> (f32, Vec3) {
        let (path, f_in) = trace(t, volume, at, p.n, p.v, iors[c], sigma);
        let (px, py) = (hx.map(|(h, b)| (path_of(&h, c), b)), hy.map(|(h, b)| (path_of(&h, c), b)));
        let mut l_t = Vec3::ZERO;
        for k in 0..path.len {
            let w = path.weights[k];
            if w == Vec3::ZERO {
                continue;
            }
            let d = path.dirs[k];
            // The neighbours' k-th directions; past the hits every path traces (BOUNCES),
            // the last of those footprints moved along, as the GPU's explicit one is.
            let j = k.min(BOUNCES - 1);
            let nb = |q: &Option<(Path, bool)>| {
                let theirs = match q {
                    Some((qp, false)) => qp.dirs[j],
                    Some((qp, true)) => 2.0 * path.dirs[j] - qp.dirs[j],
                    None => path.dirs[j],
                };
                d + (theirs - path.dirs[j])
            };
            l_t += w * lookup(d, nb(&px), nb(&py));
        }
        let f0 = f0_from_ior(1.0, iors[c]);
        (glossy_fresnel(f_in, f0, m.roughness, p.n_dot_v()), l_t)
    };
    let per = if t.dispersion > 0.0 { [channel(0), channel(1), channel(2)] } else { [channel(1); 3] };
    let mut out = Vec3::ZERO;
    for c in 0..3 {
        let (f, l_t) = per[c];
        out[c] = f * l_m[c] + (1.0 - f) * (t.weight * l_t[c] + (1.0 - t.weight) * l_d[c]);
    }
    out
}

/// Render to linear RGB, row-major from the top. `rows_done` counts finished rows, for
/// progress reporting. A scene with reflection probes needs their cube maps: see
/// [`render_linear_probed`].
pub fn render_linear(
    scene: &Scene,
    camera: &OrbitCamera,
    env: &PreparedEnvironment,
    settings: &RenderSettings,
    rows_done: Option<&AtomicUsize>,
) -> Result<Vec<Vec3>, ParamError> {
    render_linear_probed(scene, camera, (env, &[]), settings, rows_done)
}

/// [`render_linear`] of a scene with reflection probes: `probes` holds each probe's cube
/// map, in the scene's order, prepared with the mip chain (and the prefiltered chain where
/// a rough object reads it: [`Needs::cpu_render`]).
pub fn render_linear_probed(
    scene: &Scene,
    camera: &OrbitCamera,
    (env, probes): (&PreparedEnvironment, &[&PreparedEnvironment]),
    settings: &RenderSettings,
    rows_done: Option<&AtomicUsize>,
) -> Result<Vec<Vec3>, ParamError> {
    settings.validate()?;
    scene.validate()?;
    camera.validate()?;
    if scene.object.is_some_and(|o| o.shape == Shape::Model) {
        return Err(ParamError::new(
            "object",
            "a sphere, a cube or a plane for the CPU renderer (render glTF models with --backend gpu)",
            "a glTF model",
        ));
    }
    let parts = EnvParts::of(env, scene)?;
    let dynamic = dynamic_env(scene, parts)?;
    let offsets = settings.offsets();
    let spacing = 1.0 / (offsets.len() as f32).sqrt();
    let frame = Frame {
        spacing,
        probes: probe_parts(scene, probes)?,
        ..Frame::new(scene, parts, dynamic.as_ref(), true)?
    };
    let (w, h) = (settings.width as usize, settings.height as usize);
    let rays = RayGen::new(camera, settings.width, settings.height);
    let mut out = vec![Vec3::ZERO; w * h];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, px) in row.iter_mut().enumerate() {
            let mut sum = Vec3::ZERO;
            for o in offsets {
                let c = shade_linear(&frame, &rays, Vec2::new(x as f32, y as f32) + *o);
                sum += expose_and_map(c, scene.exposure, scene.tonemap);
            }
            *px = sum / offsets.len() as f32;
        }
        if let Some(r) = rows_done {
            r.fetch_add(1, Ordering::Relaxed);
        }
    });
    Ok(out)
}

/// The scene's probes in the rule's order with their cube maps (given in the scene's
/// order) and depth probes' distances, or `None` without probes.
type ProbeParts<'a> = (ProbeSet, Vec<(EnvParts<'a>, Option<CubeMap>)>);

fn probe_parts<'a>(
    scene: &Scene,
    envs: &[&'a PreparedEnvironment],
) -> Result<Option<ProbeParts<'a>>, ParamError> {
    if scene.probes.is_empty() {
        return Ok(None);
    }
    if envs.len() != scene.probes.len() {
        return Err(ParamError::new(
            "probes",
            "each given its cube map (bake them with envmap bake-probes)",
            format!("{} probes, {} cube maps", scene.probes.len(), envs.len()),
        ));
    }
    let needs = Needs { sh9: false, ..Needs::cpu_render(scene) };
    let set = ProbeSet::new(&scene.probes);
    let parts = set
        .source
        .iter()
        .map(|&i| {
            let within = |e: ParamError| e.within(&format!("probe {}", i + 1));
            let near = crate::probes::nearness_of(&scene.probes[i], envs[i].cube()).map_err(within)?;
            Ok((EnvParts::with(envs[i], needs).map_err(within)?, near))
        })
        .collect::<Result<Vec<_>, ParamError>>()?;
    Ok(Some((set, parts)))
}

/// Render to an 8-bit sRGB RGBA image.
pub fn render(
    scene: &Scene,
    camera: &OrbitCamera,
    env: &PreparedEnvironment,
    settings: &RenderSettings,
    rows_done: Option<&AtomicUsize>,
) -> Result<image::RgbaImage, ParamError> {
    let linear = render_linear(scene, camera, env, settings, rows_done)?;
    Ok(srgb8_image(settings.width, settings.height, linear))
}

/// The most samples a pixel side a supersampled picture takes (its own, or the tracer's).
pub const MAX_SAMPLES_A_SIDE: u32 = 16;

/// Check `n` samples a pixel side: 1 to [`MAX_SAMPLES_A_SIDE`].
pub fn check_samples_a_side(n: u32) -> Result<(), ParamError> {
    if (1..=MAX_SAMPLES_A_SIDE).contains(&n) {
        Ok(())
    } else {
        Err(ParamError::new("samples a side", "between 1 and 16", n))
    }
}

/// Render with `n × n` samples a pixel on a regular grid (`settings.samples` at each):
/// drawn `n` times larger, so that each sample's lookups pick the level of detail of its
/// own footprint, and averaged in linear light ([`crate::color::downsample_linear`]). This
/// is how [`crate::trace`] samples a pixel, so a comparison with the traced picture
/// measures the lookups rather than one filtered sample against many.
pub fn render_supersampled(
    scene: &Scene,
    camera: &OrbitCamera,
    env: &PreparedEnvironment,
    settings: &RenderSettings,
    n: u32,
) -> Result<image::RgbaImage, ParamError> {
    render_supersampled_probed(scene, camera, (env, &[]), settings, n)
}

/// [`render_supersampled`] with the probes' cube maps ([`render_linear_probed`]).
pub fn render_supersampled_probed(
    scene: &Scene,
    camera: &OrbitCamera,
    (env, probes): (&PreparedEnvironment, &[&PreparedEnvironment]),
    settings: &RenderSettings,
    n: u32,
) -> Result<image::RgbaImage, ParamError> {
    check_samples_a_side(n)?;
    let big = RenderSettings {
        width: settings.width.saturating_mul(n),
        height: settings.height.saturating_mul(n),
        ..*settings
    };
    let linear = render_linear_probed(scene, camera, (env, probes), &big, None)?;
    let small = crate::color::downsample_linear(&linear, big.width, big.height, n);
    Ok(srgb8_image(settings.width, settings.height, small))
}

/// A `width × height` picture of linear RGB (row-major from the top) as opaque 8-bit sRGB.
pub fn srgb8_image(width: u32, height: u32, linear: Vec<Vec3>) -> image::RgbaImage {
    let mut img = image::RgbaImage::new(width, height);
    for (px, c) in img.pixels_mut().zip(linear) {
        let [r, g, b] = linear_to_srgb8(c);
        *px = image::Rgba([r, g, b, 255]);
    }
    img
}
