//! Refraction on a real adapter against the CPU oracle, and pictures that can only come
//! out one way if the optics are right: a ball lens inverts what is behind it, a clear
//! object in a white world is white, an index of 1 makes the object vanish.
//!
//! Without an adapter these tests skip with a note, except under CI, where they fail.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use envmap_testkit::thresholds::*;
use envmap_testkit::{Agreement, snapshot};
use support::{SetCube, cpu_image, env, headless};

use envmap_core::cpu::RenderSettings;
use envmap_core::{CubeMap, MaterialPreset, OrbitCamera, Scene, SceneObject, Shape, Transmission};
use glam::Vec3;

const SIZE: (u32, u32) = (256, 160);

fn settings() -> RenderSettings {
    RenderSettings { width: SIZE.0, height: SIZE.1, samples: 4 }
}

fn clear(shape: Shape, t: Transmission, roughness: f32) -> Scene {
    let mut s = Scene { object: Some(SceneObject::new(shape)), ..Scene::default() };
    s.material.transmission = Transmission { weight: 1.0, ..t };
    s.material.roughness = roughness;
    s
}

/// The refraction scenes: name, environment spec, scene.
fn scenes() -> Vec<(&'static str, &'static str, Scene)> {
    let glass = Transmission::default();
    let mut diamond = Scene { object: Some(SceneObject::new(Shape::Sphere)), ..Scene::default() };
    MaterialPreset::Diamond.apply(&mut diamond.material);
    diamond.material.transmission.dispersion = 3.0;
    vec![
        ("glass-sphere", "builtin:sky", clear(Shape::Sphere, glass, 0.0)),
        ("glass-cube", "builtin:debug", clear(Shape::Cube, glass, 0.0)),
        (
            "water-sphere-exact",
            "builtin:debug",
            clear(Shape::Sphere, Transmission { ior: 1.33, exact_fresnel: true, ..glass }, 0.0),
        ),
        (
            "bubble",
            "builtin:sky",
            clear(Shape::Sphere, Transmission { thin_walled: true, thickness: 0.05, ..glass }, 0.0),
        ),
        (
            "tinted-glass-cube",
            "builtin:sky",
            clear(
                Shape::Cube,
                Transmission {
                    attenuation_color: Vec3::new(0.3, 0.7, 0.9),
                    attenuation_distance: Some(1.0),
                    ..glass
                },
                0.0,
            ),
        ),
        ("diamond-dispersion", "builtin:debug", diamond),
        ("frosted-glass-sphere", "builtin:sky", clear(Shape::Sphere, glass, 0.3)),
    ]
}

#[test]
fn refraction_matches_goldens_and_the_cpu_oracle() {
    let Some(mut gpu) = headless() else { return };
    let mut agreement = Agreement::new("refract-agreement", REFRACT_AGREEMENT);
    for (name, spec, scene) in scenes() {
        let cube = env(spec);
        gpu.set_cube(&cube).unwrap();
        let cam = OrbitCamera::default();
        let g = gpu.render(&scene, &cam, SIZE).unwrap();
        if let Err(e) = snapshot::check(&format!("refract-{name}"), &g, SNAPSHOT) {
            agreement.fail(e);
        }
        let c = cpu_image(&scene, &cam, &cube, &settings(), None).unwrap();
        agreement.compare(name, &c, &g);
    }
    agreement.finish();
}

#[test]
fn the_agreement_check_sees_a_wrong_index() {
    // Glass rendered where water was expected must fail, or the comparison above means
    // nothing for refraction.
    let Some(mut gpu) = headless() else { return };
    let cube = env("builtin:debug");
    gpu.set_cube(&cube).unwrap();
    let cam = OrbitCamera::default();
    let water = clear(Shape::Sphere, Transmission { ior: 1.33, ..Transmission::default() }, 0.0);
    let glass = clear(Shape::Sphere, Transmission::default(), 0.0);
    let g = gpu.render(&glass, &cam, SIZE).unwrap();
    let c = cpu_image(&water, &cam, &cube, &settings(), None).unwrap();
    let f = snapshot::flip(&c, &g);
    eprintln!("glass for water: mean {:.4} p99 {:.4}", f.mean, f.p99);
    assert!(!f.within(REFRACT_AGREEMENT), "IOR 1.5 vs 1.33 must fail: mean {:.4} p99 {:.4}", f.mean, f.p99);
}

/// Each direction's colour codes it: red, green, blue = (x, y, z + 1) / 2.
fn coordinate_cube() -> CubeMap {
    CubeMap::from_fn_linear(128, "coordinates", false, |d| (d + Vec3::ONE) * 0.5)
}

/// The green (up-down) code of the centre column, top to bottom, in [0, 1].
fn centre_column_green(img: &image::RgbaImage) -> Vec<f32> {
    let x = img.width() / 2;
    (0..img.height()).map(|y| envmap_core::color::srgb8_lut()[img.get_pixel(x, y)[1] as usize]).collect()
}

#[test]
fn a_glass_ball_shows_the_world_behind_it_upside_down() {
    let Some(mut gpu) = headless() else { return };
    let cube = coordinate_cube();
    gpu.set_cube(&cube).unwrap();
    // Level with the ball, so that straight behind it is the horizon (green 0.5).
    let cam = OrbitCamera { pitch_deg: 0.0, ..OrbitCamera::default() };
    let scene = clear(Shape::Sphere, Transmission::default(), 0.0);
    let g = gpu.render(&scene, &cam, SIZE).unwrap();
    let c = cpu_image(&scene, &cam, &cube, &settings(), None).unwrap();
    let mid = SIZE.1 as usize / 2;
    for (who, img) in [("gpu", &g), ("cpu", &c)] {
        let col = centre_column_green(img);
        // Outside the ball (the top rows) the sky above is seen: up is greener.
        assert!(col[2] > 0.6, "{who}: the sky above the ball {:.3}", col[2]);
        // Through the ball, a third of its radius above and below its centre: the world
        // below shows above, and above below.
        let r = (0.36 * SIZE.1 as f32) as usize; // the ball's radius on screen, roughly
        let (above, below) = (col[mid - r / 3], col[mid + r / 3]);
        assert!(above < 0.45 && below > 0.55, "{who}: {above:.3} above the centre, {below:.3} below");
    }
    // Where the picture flips from looking down to looking up: the same row on both.
    let crossing = |img: &image::RgbaImage| {
        let col = centre_column_green(img);
        (mid - 20..mid + 20).find(|&y| col[y] > 0.5).unwrap()
    };
    let (cg, cc) = (crossing(&g), crossing(&c));
    assert!(cg.abs_diff(cc) <= 1, "the image through the lens is centred at row {cg} (GPU), {cc} (CPU)");
}

#[test]
fn a_clear_object_in_a_white_world_is_white() {
    // Reflected and transmitted light sum to one, however many times it bounces inside.
    let Some(mut gpu) = headless() else { return };
    let cube = CubeMap::from_fn_linear(16, "white", false, |_| Vec3::ONE);
    gpu.set_cube(&cube).unwrap();
    let cam = OrbitCamera::default();
    for shape in [Shape::Sphere, Shape::Cube] {
        for exact in [false, true] {
            for thin in [false, true] {
                let t = Transmission { exact_fresnel: exact, thin_walled: thin, ..Transmission::default() };
                let scene = clear(shape, t, 0.0);
                let g = gpu.render(&scene, &cam, SIZE).unwrap();
                let c = cpu_image(&scene, &cam, &cube, &settings(), None).unwrap();
                for (who, img) in [("gpu", &g), ("cpu", &c)] {
                    let darkest = img.pixels().map(|p| p[0].min(p[1]).min(p[2])).min().unwrap();
                    assert!(
                        darkest >= 254,
                        "{who} {shape:?} exact {exact} thin {thin}: a pixel of {darkest}"
                    );
                }
            }
        }
    }
}

#[test]
fn an_index_of_one_makes_the_object_vanish() {
    let Some(mut gpu) = headless() else { return };
    let cube = env("builtin:sky");
    gpu.set_cube(&cube).unwrap();
    let cam = OrbitCamera::default();
    // Each renderer against its own picture of the sky alone.
    let empty = Scene { object: None, ..Scene::default() };
    let sky_gpu = gpu.render(&empty, &cam, SIZE).unwrap();
    let sky_cpu = cpu_image(&empty, &cam, &cube, &settings(), None).unwrap();
    let sky = &sky_gpu;
    for shape in [Shape::Sphere, Shape::Cube] {
        let t = Transmission { ior: 1.0, exact_fresnel: true, ..Transmission::default() };
        let scene = clear(shape, t, 0.0);
        for (who, img, sky) in [
            ("gpu", gpu.render(&scene, &cam, SIZE).unwrap(), &sky_gpu),
            ("cpu", cpu_image(&scene, &cam, &cube, &settings(), None).unwrap(), &sky_cpu),
        ] {
            let f = snapshot::flip(sky, &img);
            assert!(f.mean < 0.01 && f.p99 < 0.1, "{who} {shape:?}: mean {:.4} p99 {:.4}", f.mean, f.p99);
        }
        // Glass does not vanish.
        let glass = gpu.render(&clear(shape, Transmission::default(), 0.0), &cam, SIZE).unwrap();
        assert!(snapshot::flip(sky, &glass).mean > 0.03, "{shape:?}: glass looks like thin air");
    }
}

#[test]
fn a_gltf_material_brings_its_own_transmission() {
    let Some(mut gpu) = headless() else { return };
    let Some(dir) = envmap_testkit::data::data("gltf") else { return };
    let opaque = envmap_core::model::load_model(&dir.join("Box/Box.glb"), &Default::default()).unwrap();
    let water = Transmission { weight: 1.0, ior: 1.33, thickness: 1.0, ..Transmission::default() };
    let mut clear = opaque.clone();
    for p in &mut clear.primitives {
        p.material.transmission = Some(water);
    }
    gpu.set_cube(&env("builtin:debug")).unwrap();
    let cam = OrbitCamera { yaw_deg: 30.0, pitch_deg: 20.0, ..OrbitCamera::default() }
        .framing(opaque.center(), opaque.radius());
    let model = Scene { object: Some(SceneObject::new(Shape::Model)), ..Scene::default() };
    gpu.set_model(Some(&opaque)).unwrap();
    let red = gpu.render(&model, &cam, SIZE).unwrap();
    // The same water laid over the whole scene's material: the same picture as the
    // material's own, pixel for pixel, so the primitive's values reach the shader.
    let mut scene_water = model.clone();
    scene_water.material.transmission = water;
    let by_scene = gpu.render(&scene_water, &cam, SIZE).unwrap();
    gpu.set_model(Some(&clear)).unwrap();
    let own = gpu.render(&model, &cam, SIZE).unwrap();
    let f = snapshot::flip(&by_scene, &own);
    assert!(f.mean < 1e-4, "own vs scene transmission: mean {:.5}", f.mean);
    assert!(snapshot::flip(&red, &own).mean > 0.05, "the box's own water changed nothing");
    if let Err(e) = snapshot::check("refract-model-box-water", &own, SNAPSHOT) {
        panic!("{e}");
    }
}

#[test]
fn a_cube_reflects_totally_inside_beyond_the_critical_angle() {
    // Seen from 40° round to the right, the left part of the cube's front face refracts
    // the view towards its left side face, which it meets at about 55° from the normal:
    // beyond glass's critical angle (41.8°), so the side mirrors it back to the right and
    // out through the back face, and the pixel shows the world to the right (+X). At
    // n = 1.1 the critical angle is 65°, the light leaves through the side, and the pixel
    // shows the world to the left. Red codes x here, so right is red, left is not.
    let Some(mut gpu) = headless() else { return };
    let cube_env = coordinate_cube();
    gpu.set_cube(&cube_env).unwrap();
    let cam = OrbitCamera { yaw_deg: 40.0, pitch_deg: 0.0, ..OrbitCamera::default() };
    let cube = SceneObject { shape: Shape::Cube, transform: Default::default() };
    let at = {
        let aspect = SIZE.0 as f32 / SIZE.1 as f32;
        let ndc = cam.view_proj(aspect).project_point3(Vec3::new(-0.6, 0.0, 1.0));
        (((ndc.x + 1.0) * 0.5 * SIZE.0 as f32) as u32, ((1.0 - ndc.y) * 0.5 * SIZE.1 as f32) as u32)
    };
    let mut red = |ior: f32| -> [f32; 2] {
        let mut s = clear(Shape::Cube, Transmission { ior, ..Transmission::default() }, 0.0);
        s.object = Some(cube);
        let g = gpu.render(&s, &cam, SIZE).unwrap();
        let c = cpu_image(&s, &cam, &cube_env, &settings(), None).unwrap();
        [&g, &c].map(|img| envmap_core::color::srgb8_lut()[img.get_pixel(at.0, at.1)[0] as usize])
    };
    let [tir_gpu, tir_cpu] = red(1.5);
    let [out_gpu, out_cpu] = red(1.1);
    for (who, tir, out) in [("gpu", tir_gpu, out_gpu), ("cpu", tir_cpu, out_cpu)] {
        eprintln!("{who} at {at:?}: red {tir:.3} at n 1.5, {out:.3} at n 1.1");
        assert!(tir > 0.7, "{who}: n 1.5 at {at:?} should see the world to the right: red {tir:.3}");
        assert!(out < 0.3, "{who}: n 1.1 at {at:?} should see the world to the left: red {out:.3}");
    }
}

#[test]
fn absorption_tints_each_channel_by_beer_lambert() {
    // In a white world, straight through the unit ball's centre (2 units of glass) with
    // the attenuation colour c = (0.5, 0.7, 0.9) at distance 2, so each crossing of the
    // ball scales by c. Head-on F is 0.04 at every hit: 4 % reflects white, and of what
    // enters, 0.96·c leaves at the back, 0.96·0.04·c² after one more crossing, and so on.
    let Some(mut gpu) = headless() else { return };
    let cube = CubeMap::from_fn_linear(16, "white", false, |_| Vec3::ONE);
    gpu.set_cube(&cube).unwrap();
    let cam = OrbitCamera { pitch_deg: 0.0, ..OrbitCamera::default() };
    let colour = Vec3::new(0.5, 0.7, 0.9);
    let t = Transmission {
        attenuation_color: colour,
        attenuation_distance: Some(2.0),
        ..Transmission::default()
    };
    let scene = clear(Shape::Sphere, t, 0.0);
    let f = 0.04f32;
    let series: Vec3 = (1..=envmap_core::refract::BOUNCES as i32)
        .map(|k| (1.0 - f) * f.powi(k - 1) * colour.powf(k as f32))
        .sum();
    let want = f + (1.0 - f) * series;
    let (x, y) = (SIZE.0 / 2, SIZE.1 / 2);
    for (who, img) in [
        ("gpu", gpu.render(&scene, &cam, SIZE).unwrap()),
        ("cpu", cpu_image(&scene, &cam, &cube, &settings(), None).unwrap()),
    ] {
        let p = img.get_pixel(x, y);
        let got = Vec3::from_array([0, 1, 2].map(|k| envmap_core::color::srgb8_lut()[p[k] as usize]));
        assert!((got - want).abs().max_element() < 0.01, "{who}: centre {got}, Beer-Lambert says {want}");
    }
}
