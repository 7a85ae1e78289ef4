//! The CPU reference renderer against the physics it claims: mirror reflection, Schlick
//! Fresnel and the Fresnel blend, checked at pixels whose geometry is known exactly.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_testkit::data as testdata;

use envmap_core::color::{linear_to_srgb8, srgb_to_linear};
use envmap_core::cpu::RenderSettings;
use envmap_core::load_environment;
use envmap_core::{CubeMap, F0, LoadOptions, Material, Needs, OrbitCamera, PreparedEnvironment, Scene};
use glam::Vec3;

/// The CPU reference on `env`, prepared for `scene` as the CLI prepares it.
fn render(scene: &Scene, cam: &OrbitCamera, env: &CubeMap, s: &RenderSettings) -> image::RgbaImage {
    let env = PreparedEnvironment::with(env.clone(), Needs::cpu_render(scene));
    envmap_core::cpu::render(scene, cam, &env, s, None).unwrap()
}

/// An odd image size puts a pixel centre exactly on the optical axis, which passes
/// through the sphere's centre.
const SIDE: u32 = 101;

fn centre_pixel(scene: &Scene, cam: &OrbitCamera, env: &CubeMap) -> [u8; 3] {
    let s = RenderSettings { width: SIDE, height: SIDE, samples: 1 };
    let img = render(scene, cam, env, &s);
    let p = img.get_pixel(SIDE / 2, SIDE / 2).0;
    [p[0], p[1], p[2]]
}

fn environments() -> Vec<CubeMap> {
    let mut envs = vec![load_environment("builtin:sky", &LoadOptions::default()).unwrap()];
    if let Some(d) = testdata::data("cubemaps/Creek") {
        envs.push(load_environment(d.to_str().unwrap(), &LoadOptions::default()).unwrap());
    }
    if let Some(d) = testdata::data("hdri/venice_sunset_1k.hdr") {
        envs.push(load_environment(d.to_str().unwrap(), &LoadOptions::default()).unwrap());
    }
    envs
}

/// Narrow views: the sphere's centre then fills many pixels, the mirror shrinks the
/// environment by less than a texel a pixel, and the lookup is an exact level-0 bilinear
/// read (level of detail below 0) that the test can repeat with `CubeMap::sample`.
fn cameras() -> Vec<OrbitCamera> {
    [(0.0, 0.0), (25.0, 18.0), (-130.0, -40.0), (200.0, 75.0)]
        .into_iter()
        .map(|(yaw_deg, pitch_deg)| OrbitCamera {
            yaw_deg,
            pitch_deg,
            fov_y_deg: 3.0,
            ..OrbitCamera::default()
        })
        .collect()
}

fn close8(a: [u8; 3], b: [u8; 3]) -> bool {
    within(a, b, 1)
}

fn within(a: [u8; 3], b: [u8; 3], codes: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= codes)
}

#[test]
fn metal_sphere_centre_shows_what_is_behind_the_camera() {
    for env in environments() {
        for cam in cameras() {
            let scene =
                Scene { material: Material { f0: F0::METAL, ..Material::default() }, ..Scene::default() };
            // Head-on, N = V, so R = V: the direction from the sphere back to the eye.
            let back = (cam.eye() - cam.target).normalize();
            let want = linear_to_srgb8(env.sample(back));
            let got = centre_pixel(&scene, &cam, &env);
            // Within 3 codes: the mirror's lookup is filtered over the pixel's footprint
            // (under a texel here, but a sharp edge there moves a code or two).
            assert!(
                within(got, want, 3),
                "{} yaw {} pitch {}: {got:?} vs {want:?}",
                env.label(),
                cam.yaw_deg,
                cam.pitch_deg
            );
            // And that is not what the skybox shows straight ahead (the test can fail).
            let ahead = linear_to_srgb8(env.sample(-back));
            if !close8(ahead, want) {
                assert!(!close8(got, ahead));
            }
        }
    }
}

/// Phong at the sphere's centre, written out from the formula: N = V.
fn phong_head_on(m: &Material, light_dir: Vec3, light: Vec3, n: Vec3) -> Vec3 {
    let ndl = n.dot(light_dir);
    let mut c = m.ambient * m.base_color;
    if ndl > 0.0 {
        let r_l = 2.0 * ndl * n - light_dir;
        c += m.base_color * light * ndl + light * m.specular * r_l.dot(n).max(0.0).powf(m.shininess);
    }
    c
}

#[test]
fn dielectric_centre_is_four_percent_mirror() {
    for env in environments() {
        for cam in cameras() {
            // Light from near the camera so that the Phong term is large and varied.
            let n = (cam.eye() - cam.target).normalize();
            let light_dir = (n + Vec3::new(0.3, 0.5, 0.1)).normalize();
            let mut scene = Scene {
                material: Material { f0: F0::DIELECTRIC, shininess: 8.0, ..Material::default() },
                ..Scene::default()
            };
            scene.light.direction = light_dir;
            let m = scene.material;
            let l_m = env.sample(n);
            let l_d = phong_head_on(&m, light_dir, scene.light.color, n);
            let want = linear_to_srgb8(0.04 * l_m + 0.96 * l_d);
            let got = centre_pixel(&scene, &cam, &env);
            assert!(close8(got, want), "{}: {got:?} vs {want:?}", env.label());
            // Environment mapping off: Phong alone.
            scene.material.env_mapping = false;
            let got = centre_pixel(&scene, &cam, &env);
            assert!(close8(got, linear_to_srgb8(l_d)), "{} off: {got:?}", env.label());
        }
    }
}

#[test]
fn fresnel_rises_towards_the_rim_as_schlick_says() {
    // A uniform white environment and a black Phong term leave L_o = F exactly, so every
    // pixel on the sphere reads out Schlick at its own angle.
    let white = CubeMap::from_fn_linear(8, "white", true, |_| Vec3::ONE);
    let mut scene = Scene::default();
    scene.material = Material {
        base_color: Vec3::ZERO,
        specular: 0.0,
        ambient: 0.0,
        f0: F0::DIELECTRIC,
        ..scene.material
    };
    scene.skybox = false;
    let cam = OrbitCamera { yaw_deg: 0.0, pitch_deg: 0.0, distance: 3.0, ..OrbitCamera::default() };
    let s = RenderSettings { width: SIDE, height: SIDE, samples: 1 };
    let img = render(&scene, &cam, &white, &s);
    let rays = envmap_core::camera::RayGen::new(&cam, SIDE, SIDE);
    let mut checked = 0;
    let mut last = 0.0;
    let y = SIDE / 2;
    for x in SIDE / 2..SIDE {
        let ndc = rays.ndc(glam::Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
        let d = rays.dir(ndc);
        // Ray-sphere by hand: |e + t d| = 1.
        let e = rays.eye;
        let b = e.dot(d);
        let disc = b * b - (e.dot(e) - 1.0);
        if disc < 0.0 {
            break;
        }
        let p = e + (-b - disc.sqrt()) * d;
        let cos = p.normalize().dot(-d).max(0.0);
        let f = 0.04 + 0.96 * (1.0 - cos).powi(5);
        let got = srgb_to_linear(img.get_pixel(x, y).0[0] as f32 / 255.0);
        // One 8-bit step of sRGB near the value.
        let step = (srgb_to_linear((linear_to_srgb8(Vec3::splat(f))[0] as f32 + 1.0) / 255.0) - f).abs();
        assert!((got - f).abs() <= step + 1e-4, "x {x}: cos {cos} F {f} got {got}");
        assert!(got + 1e-6 >= last, "F must not fall towards the rim");
        last = got;
        checked += 1;
    }
    assert!(checked > 10, "the sphere should cover many pixels, covered {checked}");
    assert!(last > 0.3, "near the rim F approaches 1, got {last}");
}

#[test]
fn skybox_pixels_are_the_environment_along_the_ray() {
    // Small faces: every pixel is smaller than a texel, so lookups read level 0.
    let env =
        load_environment("builtin:debug", &LoadOptions { face_size: Some(16), ..LoadOptions::default() })
            .unwrap();
    let scene = Scene { object: None, ..Scene::default() };
    for cam in cameras() {
        let s = RenderSettings { width: 64, height: 48, samples: 1 };
        let img = render(&scene, &cam, &env, &s);
        let rays = envmap_core::camera::RayGen::new(&cam, 64, 48);
        for (x, y) in [(0, 0), (63, 47), (20, 30)] {
            let d = rays.dir(rays.ndc(glam::Vec2::new(x as f32 + 0.5, y as f32 + 0.5)));
            let p = img.get_pixel(x, y).0;
            assert_eq!([p[0], p[1], p[2]], linear_to_srgb8(env.sample(d)));
        }
    }
    // Straight ahead at yaw 0 is the +Z face (blue); straight up is +Y (green).
    let look = |yaw_deg: f32, pitch_deg: f32| {
        let cam = OrbitCamera { yaw_deg, pitch_deg, ..OrbitCamera::default() };
        centre_pixel(&scene, &cam, &load_environment("builtin:debug", &LoadOptions::default()).unwrap())
    };
    assert_eq!(look(0.0, 0.0), envmap_core::builtin::DEBUG_COLORS[4]);
    assert_eq!(look(0.0, -90.0), envmap_core::builtin::DEBUG_COLORS[2]);
    assert_eq!(look(-90.0, 0.0), envmap_core::builtin::DEBUG_COLORS[0], "yaw -90 looks towards +X");
}
