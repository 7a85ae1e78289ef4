//! Inspecting one ray: what the method computes at the point of the object a pixel sees.
//!
//! For a pixel on the object this gives the surface point, the unit vectors N (the
//! normal, facing the viewer), V (towards the eye) and `R = 2(N·V)N − V`, the cube face
//! and `(u, v)` that R selects by the face table ([`crate::cube`]) and the texel there,
//! `cos θ = N·V`, Schlick's `F`, and the three radiances `L_m` (the cube map along R),
//! `L_d` (Phong) and `L_o = F·L_m + (1 − F)·L_d`: the numbers a student of the method
//! checks by hand. The viewer draws N, V and R as arrows and shows this as a readout.
//!
//! It follows the CPU renderer's maths ([`crate::cpu`]) for a mirror or a glossy
//! surface, with one difference that keeps the numbers easy to check: `L_m` is read from
//! level 0 (bilinear), where the picture reads the mip level its pixel footprint asks
//! for, so on a strongly curved or distant surface the picture's colour is the blurrier.

use crate::camera::{OrbitCamera, RayGen};
use crate::cube::{Face, dir_to_face_uv, world_to_cube};
use crate::cubemap::CubeMap;
use crate::ibl::{irradiance_over_pi, specular_fresnel};
use crate::material::{SurfacePoint, blend, fresnel, phong_with_ambient};
use crate::scene::Scene;
use crate::tonemap::expose_and_map;
use glam::{Vec2, Vec3};

/// An object along a ray: `(origin, unit direction)` to the distance and unit normal of
/// the nearest hit.
pub type Intersect<'a> = dyn Fn(Vec3, Vec3) -> Option<(f32, Vec3)> + 'a;

/// What the method computes along one primary ray that meets the object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probe {
    /// The pixel, in framebuffer pixels from the top left.
    pub pixel: Vec2,
    /// The surface point, in world space.
    pub point: Vec3,
    /// Where the ray starts (the eye), in world space.
    pub eye: Vec3,
    /// The ray's unit direction.
    pub dir: Vec3,
    /// Unit normal, facing the viewer.
    pub n: Vec3,
    /// Unit vector from the point to the eye.
    pub v: Vec3,
    /// Unit reflection vector `R = 2(N·V)N − V`, in world space.
    pub r: Vec3,
    /// The direction the cube map is read along, in world space: R, or with a local
    /// probe the box-projected direction from the capture point to where R from the point
    /// meets the box.
    pub lookup: Vec3,
    /// [`Probe::lookup`] in cube space: turned by the environment's rotation (and the
    /// convention's half turn), then mirrored in z ([`crate::cube`]). The face and `(u, v)`
    /// are this vector's.
    pub r_cube: Vec3,
    /// The face the lookup selects (the file it came from: [`Face::file_name`]).
    pub face: Face,
    /// The world direction the face's centre shows: its cube-space axis taken back to
    /// world space (so `negz` shows world +Z, with no rotation).
    pub face_world: Vec3,
    /// Where on that face, in `[0, 1]²` (u right, v down).
    pub uv: Vec2,
    /// The level-0 texel containing `uv`.
    pub texel: (u32, u32),
    /// `cos θ = N·V`.
    pub cos_theta: f32,
    /// The Fresnel weight (Schlick's, or its split-sum form for a rough surface).
    pub f: f32,
    /// The environment along R, linear RGB (level 0, bilinear).
    pub l_m: Vec3,
    /// Phong shading, linear RGB.
    pub l_d: Vec3,
    /// `F·L_m + (1 − F)·L_d` (or `L_d` with environment mapping off), linear RGB.
    pub l_o: Vec3,
    /// `L_o` after exposure and tone mapping, as the display shows it (linear, `[0, 1]`).
    pub displayed: Vec3,
}

/// Inspect the ray through pixel `pixel` (framebuffer pixels from the top left) of a
/// `size` image; `intersect(origin, dir)` finds the object along a ray (distance and
/// unit normal), so that built-in shapes and meshes alike can be inspected. `None` where
/// the ray misses the object. `irradiance` gives the ambient term when the scene takes
/// diffuse light from the environment.
pub fn probe(
    scene: &Scene,
    camera: &OrbitCamera,
    cube: &CubeMap,
    irradiance: Option<&[Vec3; 9]>,
    size: (u32, u32),
    pixel: Vec2,
    intersect: &Intersect<'_>,
) -> Option<Probe> {
    let rays = RayGen::new(camera, size.0.max(1), size.1.max(1));
    let dir = rays.dir(rays.ndc(pixel));
    probe_ray(scene, cube, irradiance, rays.eye, dir, pixel, intersect)
}

/// [`probe`] for the ray from `eye` along unit `dir` (`pixel` is only recorded), so that a
/// ray picked once can be inspected again after the camera has moved.
pub fn probe_ray(
    scene: &Scene,
    cube: &CubeMap,
    irradiance: Option<&[Vec3; 9]>,
    eye: Vec3,
    dir: Vec3,
    pixel: Vec2,
    intersect: &Intersect<'_>,
) -> Option<Probe> {
    let (t, n) = intersect(eye, dir)?;
    let v = -dir;
    let n = if n.dot(v) < 0.0 { -n } else { n };
    let p = SurfacePoint { n, v };
    let r = p.reflection().normalize();
    let point = eye + t * dir;
    let lookup = scene.probe.lookup_dir(point, r).normalize();
    let r_cube = world_to_cube(scene.env_dir(lookup));
    let (face, uv) = dir_to_face_uv(r_cube);
    // env_dir is a rotation: its inverse is its transpose.
    let face_world = scene.env_matrix().transpose() * crate::cube::cube_to_world(face.axis());
    let s = cube.size();
    let texel = (((uv.x * s as f32) as u32).min(s - 1), ((uv.y * s as f32) as u32).min(s - 1));
    let m = &scene.material;
    let f = if m.roughness > 0.0 {
        specular_fresnel(m.f0.get(), m.roughness, p.n_dot_v())
    } else {
        fresnel(m, &p)
    };
    let l_m = cube.sample_cube(r_cube);
    let ambient = match (scene.diffuse_ibl, irradiance) {
        (true, Some(k)) => irradiance_over_pi(k, scene.env_dir(n)),
        _ => Vec3::splat(m.ambient),
    };
    let l_d = phong_with_ambient(m, &scene.light, &p, ambient);
    let l_o = blend(m, f, l_m, l_d);
    Some(Probe {
        pixel,
        point,
        eye,
        dir,
        n,
        v,
        r,
        lookup,
        r_cube,
        face,
        face_world,
        uv,
        texel,
        cos_theta: n.dot(v),
        f,
        l_m,
        l_d,
        l_o,
        displayed: expose_and_map(l_o, scene.exposure, scene.tonemap),
    })
}

/// The object of `scene` as an intersection function for [`probe`], for the built-in
/// shapes (`None` for no object or a model, which the caller intersects itself).
pub fn builtin_intersect(scene: &Scene) -> Option<impl Fn(Vec3, Vec3) -> Option<(f32, Vec3)> + use<>> {
    let object = scene.object?.prepare()?;
    Some(move |o: Vec3, d: Vec3| object.intersect(o, d))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ibl::{Needs, PreparedEnvironment};
    use crate::material::F0;
    use crate::{Shape, cpu};

    fn sky() -> CubeMap {
        crate::builtin::sky(64)
    }

    #[test]
    fn the_centre_of_a_sphere_reflects_straight_back() {
        let cube = sky();
        let mut scene = Scene::default();
        scene.material.f0 = F0::MODERATE;
        let camera = OrbitCamera::default();
        let hit = builtin_intersect(&scene).unwrap();
        let p = probe(&scene, &camera, &cube, None, (64, 64), Vec2::new(32.0, 32.0), &hit).unwrap();
        // Head-on at the centre: N = V = R, pointing at the eye, and cos θ = 1.
        let to_eye = camera.eye().normalize();
        for (name, vec) in [("N", p.n), ("V", p.v), ("R", p.r)] {
            assert!((vec - to_eye).length() < 0.02, "{name} {vec} vs {to_eye}");
        }
        assert!((p.cos_theta - 1.0).abs() < 1e-3);
        // Schlick at normal incidence is F0.
        assert!((p.f - 0.1).abs() < 1e-3, "{}", p.f);
        // The point is on the unit sphere, on the side facing the eye.
        assert!((p.point.length() - 1.0).abs() < 1e-4 && p.point.dot(to_eye) > 0.99);
        // A pixel in the corner misses it.
        assert!(probe(&scene, &camera, &cube, None, (64, 64), Vec2::new(1.0, 1.0), &hit).is_none());
    }

    #[test]
    fn each_quantity_is_the_method_by_hand() {
        let cube = sky();
        let mut scene = Scene { env_rotation_deg: 30.0, ..Scene::default() };
        scene.material.f0 = F0::DIELECTRIC;
        let camera = OrbitCamera { yaw_deg: -40.0, pitch_deg: 10.0, ..OrbitCamera::default() };
        let hit = builtin_intersect(&scene).unwrap();
        let p = probe(&scene, &camera, &cube, None, (200, 100), Vec2::new(120.0, 40.0), &hit).unwrap();
        assert!((p.n.length() - 1.0).abs() < 1e-5 && (p.v.length() - 1.0).abs() < 1e-5);
        let r = 2.0 * p.n.dot(p.v) * p.n - p.v;
        assert!((r - p.r).length() < 1e-5);
        // The face is the dominant axis of R in cube space; u, v from the face table.
        let c = p.r_cube;
        let ma = c.abs().max_element();
        assert!(ma == c.abs().x || ma == c.abs().y || ma == c.abs().z);
        assert!((crate::cube::face_uv_to_dir(p.face, p.uv).normalize() - c.normalize()).length() < 1e-4);
        let schlick = 0.04 + 0.96 * (1.0 - p.cos_theta).powi(5);
        assert!((p.f - schlick).abs() < 1e-5, "{} {schlick}", p.f);
        assert!((p.l_o - (p.f * p.l_m + (1.0 - p.f) * p.l_d)).length() < 1e-5);
        // With environment mapping off, L_o is Phong alone.
        scene.material.env_mapping = false;
        let off = probe(&scene, &camera, &cube, None, (200, 100), Vec2::new(120.0, 40.0), &hit).unwrap();
        assert_eq!(off.l_o, off.l_d);
    }

    #[test]
    fn it_agrees_with_the_cpu_renderers_pixel() {
        // On a cube, whose flat faces read one mip level close to 0, the probe's L_o is
        // the picture's pixel (one sample a pixel, at the pixel centre).
        let cube = crate::builtin::sky(32);
        for shape in [Shape::Cube, Shape::Sphere] {
            let mut scene = Scene { object: Some(crate::SceneObject::new(shape)), ..Scene::default() };
            scene.material.f0 = F0::MODERATE;
            let camera = OrbitCamera { distance: 2.6, ..OrbitCamera::default() };
            let settings = cpu::RenderSettings { width: 96, height: 64, samples: 1 };
            let env = PreparedEnvironment::with(cube.clone(), Needs::cpu_render(&scene));
            let img = cpu::render_linear(&scene, &camera, &env, &settings, None).unwrap();
            let hit = builtin_intersect(&scene).unwrap();
            let mut checked = 0;
            for (x, y) in [(48, 32), (40, 28), (56, 36), (44, 38)] {
                // The renderer shades at the pixel centre.
                let at = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let Some(p) = probe(&scene, &camera, &cube, None, (96, 64), at, &hit) else { continue };
                let pixel = img[y * 96 + x];
                assert!(
                    (p.displayed - pixel).abs().max_element() < 0.03,
                    "{shape:?} ({x},{y}): {} vs {pixel}",
                    p.displayed
                );
                checked += 1;
            }
            assert!(checked >= 3, "{shape:?}: the pixels should be on the object");
        }
    }

    /// A cube whose every texel says where it is: red u, green v, blue the face's layer
    /// over 5, linear (so that neither sRGB nor a tone mapper moves them).
    fn coordinate_cube(n: u32) -> CubeMap {
        let mut data = Vec::new();
        for face in Face::ALL {
            for y in 0..n {
                for x in 0..n {
                    let (u, v) = ((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
                    data.extend_from_slice(&[u, v, face.layer() as f32 / 5.0, 1.0]);
                }
            }
        }
        CubeMap::from_linear_f32(n, data, "coordinates").unwrap()
    }

    /// The row: in the room the readout said "Face -Z" beside a wall labelled
    /// "+Z", mixing world and cube space. Here the readout is held to what the renderer
    /// read: on a mirror (F0 = 1, so the pixel is L_m) in a cube whose texels encode their
    /// own face and (u, v), the CPU renderer's pixel decodes to the face and (u, v) the
    /// probe names, in the distant sky, turned, in three.js's convention and in the room's
    /// box projection; and the face's world side is where the lookup points.
    #[test]
    fn the_face_and_texel_named_are_the_ones_the_renderer_reads() {
        let cube = coordinate_cube(64);
        let base = Scene { object: Some(crate::SceneObject::new(Shape::Sphere)), ..Scene::default() };
        let mut room = Scene { probe: crate::probe::LocalProbe::room(), ..base.clone() };
        room.object.as_mut().unwrap().transform.translation = Vec3::new(1.0, 0.5, 0.8);
        let cases = [
            ("distant", base.clone()),
            ("turned 30°", Scene { env_rotation_deg: 30.0, ..base.clone() }),
            ("three.js", Scene { convention: crate::Convention::ThreeJs, ..base.clone() }),
            ("room", room),
        ];
        let (w, h) = (160u32, 120u32);
        for (name, mut scene) in cases {
            scene.material.f0 = F0::METAL;
            let camera = OrbitCamera { yaw_deg: 25.0, pitch_deg: 15.0, ..OrbitCamera::default() };
            let settings = cpu::RenderSettings { width: w, height: h, samples: 1 };
            let env = PreparedEnvironment::with(cube.clone(), Needs::cpu_render(&scene));
            let img = cpu::render_linear(&scene, &camera, &env, &settings, None).unwrap();
            let hit = builtin_intersect(&scene).unwrap();
            let (mut checked, mut faces) = (0, std::collections::BTreeSet::new());
            for y in (4..h - 4).step_by(6) {
                for x in (4..w - 4).step_by(6) {
                    let at = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                    let Some(p) = probe(&scene, &camera, &cube, None, (w, h), at, &hit) else { continue };
                    // Away from the face's edges, where the picture's filter mixes faces,
                    // and from the rim, where its footprint is wide.
                    if p.uv.min_element() < 0.1 || p.uv.max_element() > 0.9 || p.cos_theta < 0.4 {
                        continue;
                    }
                    let px = img[(y * w + x) as usize];
                    let face = (px.z * 5.0).round() as usize;
                    assert_eq!(
                        face,
                        p.face.layer(),
                        "{name} ({x}, {y}): the picture read {face}, the readout says {}",
                        p.face.file_name()
                    );
                    let uv = Vec2::new(px.x, px.y);
                    assert!(
                        (uv - p.uv).abs().max_element() < 0.02,
                        "{name} ({x}, {y}): the picture read {uv}, the readout {}",
                        p.uv
                    );
                    // The face shows the world's side the lookup points to.
                    assert!(
                        p.lookup.dot(p.face_world) > 0.5,
                        "{name}: {} shows {} but the lookup is {}",
                        p.face.file_name(),
                        p.face_world,
                        p.lookup
                    );
                    faces.insert(p.face);
                    checked += 1;
                }
            }
            assert!(checked > 40 && faces.len() >= 2, "{name}: {checked} pixels on {} faces", faces.len());
        }
        // The default view's centre: the sphere reflects the eye's direction back, world
        // +Z, which the mirror stores in the cube's negz face.
        let scene = Scene { material: crate::Material { f0: F0::METAL, ..Default::default() }, ..base };
        let hit = builtin_intersect(&scene).unwrap();
        let p = probe(&scene, &OrbitCamera::default(), &cube, None, (64, 64), Vec2::new(32.0, 32.0), &hit)
            .unwrap();
        assert_eq!((p.face, p.face.file_name()), (Face::NegZ, "negz"));
        assert!((p.face_world - Vec3::Z).length() < 1e-6, "{}", p.face_world);
    }
}
