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
//! Rough surfaces read the GGX-prefiltered chain with the split-sum Fresnel, and diffuse
//! image-based lighting takes the ambient term from spherical harmonics ([`crate::ibl`]).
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
use crate::ibl::{Needs, PreparedEnvironment, irradiance_over_pi, sample_specular, specular_fresnel};
use crate::material::{ParamError, SurfacePoint, blend, fresnel, phong_with_ambient};
use crate::mips::MipChain;
use crate::scene::{PreparedObject, Scene, Shape};
use crate::tonemap::expose_and_map;
use glam::{Vec2, Vec3};

use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The standard 4× MSAA sample positions (D3D and Vulkan), relative to the pixel's
/// top-left corner.
pub const MSAA4_POSITIONS: [Vec2; 4] =
    [Vec2::new(0.375, 0.125), Vec2::new(0.875, 0.375), Vec2::new(0.125, 0.625), Vec2::new(0.625, 0.875)];

/// The largest image side the renderers accept.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Image size and antialiasing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples a pixel: 1 (the pixel centre) or 4 (the MSAA pattern).
    pub samples: u32,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings { width: 1280, height: 720, samples: 4 }
    }
}

impl RenderSettings {
    /// Check the size (1 to [`MAX_IMAGE_SIDE`] a side) and the sample count (1 or 4).
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if v == 0 || v > MAX_IMAGE_SIDE {
                return Err(ParamError::new(name, "between 1 and 16384 pixels", v));
            }
        }
        if !matches!(self.samples, 1 | 4) {
            return Err(ParamError::new("samples", "1 or 4", self.samples));
        }
        Ok(())
    }

    fn offsets(&self) -> &'static [Vec2] {
        static CENTRE: [Vec2; 1] = [Vec2::new(0.5, 0.5)];
        if self.samples == 4 { &MSAA4_POSITIONS } else { &CENTRE }
    }
}

/// What the shading of one sample reads from the prepared environment.
#[derive(Clone, Copy)]
struct EnvParts<'a> {
    mips: &'a MipChain,
    prefiltered: &'a [CubeMap],
    irradiance: Option<[Vec3; 9]>,
}

impl<'a> EnvParts<'a> {
    fn of(env: &'a PreparedEnvironment, scene: &Scene) -> Result<Self, ParamError> {
        let missing = env.missing(Needs::cpu_render(scene));
        let mips = env.mips().filter(|_| missing.is_nothing()).ok_or_else(|| {
            ParamError::new(
                "environment",
                "prepared for this scene (PreparedEnvironment::prepare with Needs::cpu_render)",
                format!("one missing {missing:?}"),
            )
        })?;
        Ok(EnvParts { mips, prefiltered: env.prefiltered().unwrap_or(&[]), irradiance: env.irradiance() })
    }
}

/// Linear radiance of the pixel sample at framebuffer position `pos`.
pub fn shade_sample(
    scene: &Scene,
    env: &PreparedEnvironment,
    rays: &RayGen,
    pos: Vec2,
) -> Result<Vec3, ParamError> {
    let parts = EnvParts::of(env, scene)?;
    Ok(shade(scene, scene.object.and_then(|o| o.prepare()).as_ref(), parts, rays, pos))
}

/// The mirror direction seen along primary ray `dir` from `eye`, if it hits `object`.
fn reflection(object: &PreparedObject, eye: Vec3, dir: Vec3) -> Option<(Vec3, SurfacePoint)> {
    let (_, n) = object.intersect(eye, dir)?;
    let v = -dir;
    // Seen from inside, the surface faces the other way (the GPU uses front_facing).
    let n = if n.dot(v) < 0.0 { -n } else { n };
    let p = SurfacePoint { n, v };
    Some((p.reflection(), p))
}

fn shade(
    scene: &Scene,
    object: Option<&PreparedObject>,
    env: EnvParts<'_>,
    rays: &RayGen,
    pos: Vec2,
) -> Vec3 {
    let c = shade_linear(scene, object, env, rays, pos);
    expose_and_map(c, scene.exposure, scene.tonemap)
}

/// Linear HDR radiance of one sample, before exposure and tone mapping.
fn shade_linear(
    scene: &Scene,
    object: Option<&PreparedObject>,
    env: EnvParts<'_>,
    rays: &RayGen,
    pos: Vec2,
) -> Vec3 {
    let cube = env.mips.base();
    // Every lookup reads the environment in its own (rotated) frame.
    let e = |d: Vec3| scene.env_dir(d);
    let dir_at = |p: Vec2| rays.dir(rays.ndc(p));
    let dir = dir_at(pos);
    if let Some(obj) = object
        && let Some((r, p)) = reflection(obj, rays.eye, dir)
    {
        // The neighbours' mirror directions, as a GPU's derivatives see them: within one
        // smooth patch of surface. A forward difference where the neighbour is on the
        // same patch, else a backward one (past a silhouette or a crease), else the
        // neighbour's view mirrored in this normal (a GPU extrapolates the triangle).
        let neighbour = |step: Vec2| -> Vec3 {
            let r_of = |q: Vec2| {
                reflection(obj, rays.eye, dir_at(q)).filter(|(_, pq)| pq.n.dot(p.n) > 0.9).map(|(r, _)| r)
            };
            r_of(pos + step)
                .or_else(|| r_of(pos - step).map(|b| 2.0 * r - b))
                .unwrap_or_else(|| crate::material::reflect(p.n, -dir_at(pos + step)))
        };
        let m = &scene.material;
        let ambient = if let (true, Some(k)) = (scene.diffuse_ibl, &env.irradiance) {
            irradiance_over_pi(k, e(p.n))
        } else {
            Vec3::splat(m.ambient)
        };
        let l_d = phong_with_ambient(m, &scene.light, &p, ambient);
        let lod = cube.lod(e(r), e(neighbour(Vec2::X)), e(neighbour(Vec2::Y)));
        let (l_m, f) = if m.roughness > 0.0 {
            (
                sample_specular(env.mips, env.prefiltered, e(r), m.roughness, lod),
                specular_fresnel(m.f0.get(), m.roughness, p.n_dot_v()),
            )
        } else {
            (env.mips.sample_lod(e(r), lod), fresnel(m, &p))
        };
        return blend(m, f, l_m, l_d);
    }
    if scene.skybox {
        let lod = cube.lod(e(dir), e(dir_at(pos + Vec2::X)), e(dir_at(pos + Vec2::Y)));
        env.mips.sample_lod(e(dir), lod)
    } else {
        scene.background
    }
}

/// Render to linear RGB, row-major from the top. `rows_done` counts finished rows, for
/// progress reporting.
pub fn render_linear(
    scene: &Scene,
    camera: &OrbitCamera,
    env: &PreparedEnvironment,
    settings: &RenderSettings,
    rows_done: Option<&AtomicUsize>,
) -> Result<Vec<Vec3>, ParamError> {
    settings.validate()?;
    scene.validate()?;
    camera.validate()?;
    if scene.object.is_some_and(|o| o.shape == Shape::Model) {
        return Err(ParamError::new(
            "object",
            "a sphere or a cube for the CPU renderer (render glTF models with --backend gpu)",
            "a glTF model",
        ));
    }
    let parts = EnvParts::of(env, scene)?;
    let (w, h) = (settings.width as usize, settings.height as usize);
    let rays = RayGen::new(camera, settings.width, settings.height);
    let offsets = settings.offsets();
    let object = scene.object.and_then(|o| o.prepare());
    let mut out = vec![Vec3::ZERO; w * h];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, px) in row.iter_mut().enumerate() {
            let mut sum = Vec3::ZERO;
            for o in offsets {
                sum += shade(scene, object.as_ref(), parts, &rays, Vec2::new(x as f32, y as f32) + *o);
            }
            *px = sum / offsets.len() as f32;
        }
        if let Some(r) = rows_done {
            r.fetch_add(1, Ordering::Relaxed);
        }
    });
    Ok(out)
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
    let mut img = image::RgbaImage::new(settings.width, settings.height);
    for (px, c) in img.pixels_mut().zip(linear) {
        let [r, g, b] = linear_to_srgb8(c);
        *px = image::Rgba([r, g, b, 255]);
    }
    Ok(img)
}
