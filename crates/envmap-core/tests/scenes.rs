//! Scenes of several objects on the CPU: the reference renderer, dynamic cube maps and
//! the ray tracer, against each other and against real pictures.
//!
//! The two-spheres scene is the one the issue names: a mirror sphere beside a red diffuse
//! sphere. The distant environment map cannot know the red sphere is there; the dynamic
//! cube map captured at the mirror's centre can, and the ray tracer shows the truth.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_core::cpu::{self, RenderSettings};
use envmap_core::scene_file;
use envmap_core::trace::{self, Surroundings, TraceSettings};
use envmap_core::{CubeMap, F0, Face, LoadOptions, Needs, OrbitCamera, PreparedEnvironment, Prop, Scene};
use envmap_core::{SceneObject, Shape};
use envmap_testkit::snapshot;
use glam::Vec3;

fn sky() -> CubeMap {
    envmap_core::load_environment("builtin:sky", &LoadOptions::default()).unwrap()
}

fn repo_file(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

fn mapped(scene: &Scene, cam: &OrbitCamera, env: &CubeMap, size: (u32, u32)) -> image::RgbaImage {
    let prepared = PreparedEnvironment::with(env.clone(), Needs::cpu_render(scene));
    let settings = RenderSettings { width: size.0, height: size.1, samples: 4 };
    cpu::render(scene, cam, &prepared, &settings, None).unwrap()
}

#[test]
fn a_capture_with_nothing_around_is_the_environment_itself() {
    // The face cameras look where the cube map's texels point: with no other object, the
    // dynamic cube is the environment resampled, texel for texel (up to the mip filter's
    // footprint at the capture's own resolution), and nothing is near.
    let env = sky();
    let mut scene = Scene { env_rotation_deg: 30.0, ..Scene::default() };
    scene.dynamic.on = true;
    scene.dynamic.size = 64;
    scene.object.as_mut().unwrap().transform.translation = Vec3::new(0.4, -0.2, 0.7);
    let prepared = PreparedEnvironment::with(env.clone(), Needs::cpu_render(&scene));
    let cube = cpu::capture(&scene, &prepared).unwrap();
    assert_eq!(cube.size(), 64);
    let texels = cube.face_linear_f32(Face::PosX).unwrap();
    assert!(texels.chunks(4).all(|t| t[3] == 0.0), "nothing near: nearness 0");
    // The capture reads the environment at the level its 64² texels' footprint asks for,
    // about level 3 of the 512² chain: compare with that level.
    let chain = envmap_core::mips::MipChain::build(env.clone());
    let level = &chain.levels()[3];
    assert_eq!(level.size(), 64);
    let mut worst = 0.0f32;
    let mut sum = 0.0f32;
    let n = 2000;
    for k in 0..n {
        let y = 1.0 - 2.0 * (k as f32 + 0.5) / n as f32;
        let phi = k as f32 * 2.399_963;
        let r = (1.0 - y * y).sqrt();
        let d = Vec3::new(r * phi.cos(), y, r * phi.sin());
        // Both read in the environment's own frame: the capture was turned with it.
        let e = scene.env_dir(d);
        let err = (cube.sample(e) - level.sample(e)).abs().max_element();
        worst = worst.max(err);
        sum += err;
    }
    let mean = sum / n as f32;
    // The sky is smooth except along the grid lines, which the 64² capture blurs.
    assert!(mean < 0.01, "mean {mean}");
    assert!(worst < 0.35, "worst {worst}");
}

#[test]
fn objects_hide_what_is_behind_them() {
    // A red sphere in front of a mirror sphere, seen straight on: the red one covers the
    // middle of the picture; move it aside and the mirror shows.
    let env = sky();
    let cam = OrbitCamera { yaw_deg: 0.0, pitch_deg: 0.0, ..OrbitCamera::default() };
    let mut scene = Scene::default();
    scene.material.f0 = F0::METAL;
    let mut red = Prop { object: SceneObject::new(Shape::Sphere), material: scene.material, moves: false };
    red.object.transform.translation = Vec3::new(0.0, 0.0, 1.2);
    red.object.transform.scale = Vec3::splat(0.5);
    red.material.f0 = F0::DIELECTRIC;
    red.material.base_color = Vec3::new(0.8, 0.05, 0.05);
    scene.props.push(red);
    let img = mapped(&scene, &cam, &env, (64, 64));
    let mid = img.get_pixel(32, 32);
    assert!(mid[0] as u32 > 2 * mid[1] as u32 && mid[0] as u32 > 2 * mid[2] as u32, "red in front: {mid:?}");
    scene.props[0].object.transform.translation.x = 3.0;
    let mid = img_pixel(&mapped(&scene, &cam, &env, (64, 64)), 32, 32);
    assert!((mid[0] as u32) < 2 * mid[1] as u32, "the mirror behind it: {mid:?}");
}

fn img_pixel(img: &image::RgbaImage, x: u32, y: u32) -> [u8; 4] {
    img.get_pixel(x, y).0
}

#[test]
fn a_plane_is_a_floor_objects_stand_on() {
    // A dark matte floor under the default sphere, seen from above: the floor shows
    // around the sphere and the sky does not.
    let env = sky();
    let mut scene = Scene::default();
    let mut floor = Prop { object: SceneObject::new(Shape::Plane), material: scene.material, moves: false };
    floor.material.base_color = Vec3::splat(0.1);
    floor.material.env_mapping = false;
    scene.props.push(floor);
    let cam = OrbitCamera { pitch_deg: 60.0, ..OrbitCamera::default() };
    let img = mapped(&scene, &cam, &env, (64, 48));
    // A corner of the picture lands on the floor, inside its 8 x 8 square.
    let c = img_pixel(&img, 2, 46);
    assert!(c[0] < 90 && c[0].abs_diff(c[2]) < 8, "floor {c:?}");
    // Without the floor the same pixel is the sky's ground, brighter.
    let bare = mapped(&Scene::default(), &cam, &env, (64, 48));
    assert!(img_pixel(&bare, 2, 46)[0] > c[0] + 30);
}

/// The two-spheres scene, as shipped.
fn two_spheres() -> (Scene, OrbitCamera) {
    let f = scene_file::load(&repo_file("assets/scenes/two-spheres.toml")).unwrap();
    (f.scene, f.camera.unwrap())
}

#[test]
fn the_traced_mirror_shows_its_neighbour_and_bounces_end() {
    let (mut scene, cam) = two_spheres();
    // Green, a colour the sky has nowhere (it has red and blue lines).
    scene.props[0].material.base_color = Vec3::new(0.05, 0.7, 0.05);
    let env = sky();
    let size = (320, 180);
    let settings = TraceSettings { width: size.0, height: size.1, samples_per_side: 2 };
    let traced = trace::render(&scene, &cam, Surroundings::distant(&env, &scene), &settings).unwrap();
    let mask = trace::object_pixels(&scene, &cam, size.0, size.1);
    let green = |img: &image::RgbaImage| {
        img.pixels()
            .zip(&mask)
            .filter(|(p, on)| {
                let (r, g, b) = (p[0] as u32, p[1] as u32, p[2] as u32);
                **on && 2 * g > 3 * r + 20 && 2 * g > 3 * b + 20
            })
            .count()
    };
    let alone = Scene { props: Vec::new(), ..scene.clone() };
    let without = trace::render(&alone, &cam, Surroundings::distant(&env, &alone), &settings).unwrap();
    // The neighbour covers part of the mirror's reflection in the truth, and none without it.
    let (with, alone) = (green(&traced), green(&without));
    eprintln!("green pixels on the mirror: {with} with its neighbour, {alone} alone");
    assert!(with > 60 && alone == 0, "{with} green pixels on the mirror, {alone} without the neighbour");
    // Two mirrors face to face: the paths between them end after MAX_BOUNCES surfaces.
    let mut hall = scene.clone();
    hall.props[0].material.f0 = F0::METAL;
    let start = std::time::Instant::now();
    trace::render(&hall, &cam, Surroundings::distant(&env, &hall), &settings).unwrap();
    assert!(start.elapsed().as_secs() < 60);
}

/// The targets: the dynamic lookup within 0.05 mean FLIP of the ray-traced truth
/// over the mirror, and at least 3x nearer than the distant lookup. Measured at 640x360
/// (CPU, both drawn at the tracer's 4x4 samples a pixel, 2026-12-18): distant 0.098,
/// dynamic 0.030 (3.3x; at 1280x720 0.086 and 0.025). What is left of the dynamic lookup's error is mostly the rim of the
/// neighbour, which the capture point cannot see.
const DYNAMIC_MAX: f32 = 0.05;
const DISTANT_OVER_DYNAMIC: f32 = 3.0;

#[test]
fn the_dynamic_cube_map_reflects_the_neighbour_the_distant_one_cannot() {
    let (scene, cam) = two_spheres();
    let env = sky();
    let size = (640, 360);
    let truth = trace::render(
        &scene,
        &cam,
        Surroundings::distant(&env, &scene),
        &TraceSettings { width: size.0, height: size.1, samples_per_side: 4 },
    )
    .unwrap();
    let mask = trace::object_pixels(&scene, &cam, size.0, size.1);
    let mut means = Vec::new();
    for (name, s) in trace::lookup_variants(&scene, Surroundings::distant(&env, &scene)) {
        // The tracer's 4x4 samples a pixel: one filtered lookup a pixel against 16 rays
        // measured 0.025 even for an exact lookup (a mirror alone in the sky).
        let prepared = PreparedEnvironment::with(env.clone(), Needs::cpu_render(&s));
        let settings = RenderSettings { width: size.0, height: size.1, samples: 1 };
        let img = cpu::render_supersampled(&s, &cam, &prepared, &settings, 4).unwrap();
        let f = snapshot::flip(&truth, &img);
        let m = f.mean_over(&mask).unwrap();
        eprintln!("{name}: mean FLIP over the mirror {m:.4}");
        if m > DYNAMIC_MAX && name == "dynamic" {
            snapshot::keep_failure("two-spheres-dynamic-cpu", &img, Some(&f.map));
            snapshot::keep_failure("two-spheres-truth", &truth, None);
        }
        means.push((name, m));
    }
    let names: Vec<&str> = means.iter().map(|m| m.0).collect();
    assert_eq!(names, ["distant", "dynamic", "exact"], "no box projection in a distant sky");
    let (distant, dynamic, exact) = (means[0].1, means[1].1, means[2].1);
    assert!(dynamic <= DYNAMIC_MAX, "dynamic {dynamic}");
    assert!(distant >= DISTANT_OVER_DYNAMIC * dynamic, "distant {distant} vs dynamic {dynamic}");
    // Traced among the objects, the neighbour is seen from the reflecting point itself.
    assert!(exact < dynamic, "exact {exact} vs dynamic {dynamic}");
}

#[test]
fn dynamic_reflections_without_neighbours_change_nothing_visible() {
    // A mirror with nothing around it reads the same sky through its dynamic cube as
    // through the environment (the capture is the environment resampled at 256²).
    let env = sky();
    let mut scene = Scene::default();
    scene.material.f0 = F0::METAL;
    let cam = OrbitCamera::default();
    let plain = mapped(&scene, &cam, &env, (160, 100));
    scene.dynamic.on = true;
    let dynamic = mapped(&scene, &cam, &env, (160, 100));
    let f = snapshot::flip(&plain, &dynamic);
    assert!(f.mean < 0.02, "mean FLIP {}", f.mean);
}

#[test]
fn the_example_scenes_load() {
    let dir = repo_file("assets/scenes");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let f = scene_file::load(&path).unwrap_or_else(|e| panic!("{e}"));
            if let Some(m) = &f.model {
                assert!(m.exists(), "{}: model {} is missing", path.display(), m.display());
            }
            names.push(path.file_name().unwrap().to_string_lossy().to_string());
        }
    }
    names.sort();
    assert_eq!(names, ["fox-on-a-plane.toml", "room-mirror.toml", "two-rooms.toml", "two-spheres.toml"]);
}

#[test]
fn the_tracer_follows_a_model_through_its_tree_and_sees_it_in_the_floor() {
    // The Fox on its polished plane: traced, the floor under it shows its orange; with the
    // plane alone, the same pixels are the floor's own blue-grey.
    let f = scene_file::load(&repo_file("assets/scenes/fox-on-a-plane.toml")).unwrap();
    let model = envmap_core::model::load_model(f.model.as_ref().unwrap(), &Default::default()).unwrap();
    let env = sky();
    let cam = f.camera.unwrap();
    let settings = TraceSettings { width: 96, height: 54, samples_per_side: 1 };
    let world = Surroundings::distant(&env, &f.scene);
    assert!(trace::render(&f.scene, &cam, world, &settings).is_err(), "a model needs its triangles");
    let with = trace::render_with(&f.scene, &cam, world, &settings, Some(&model)).unwrap();
    let empty = Scene { object: None, ..f.scene.clone() };
    let without = trace::render(&empty, &cam, world, &settings).unwrap();
    let mask = trace::object_pixels_with(&f.scene, &cam, 96, 54, Some(&model));
    assert!(mask.iter().filter(|m| **m).count() > 40, "the fox covers some pixels");
    // Below the fox's feet (the bottom third of the picture), off the fox itself.
    let warmer = (36..54)
        .flat_map(|y| (0..96).map(move |x| (x, y)))
        .filter(|&(x, y)| !mask[(y * 96 + x) as usize])
        .filter(|&(x, y)| {
            let (a, b) = (with.get_pixel(x, y), without.get_pixel(x, y));
            a[0] as i32 - a[2] as i32 > b[0] as i32 - b[2] as i32 + 6
        })
        .count();
    assert!(warmer > 20, "{warmer} floor pixels take the fox's colour");
}
