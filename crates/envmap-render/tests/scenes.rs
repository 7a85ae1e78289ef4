//! Scenes of several objects on the GPU, and dynamic cube maps: the example scenes against
//! goldens and the CPU reference, and the face budget.
//!
//! Without an adapter these tests skip with a note, except under CI, where they fail.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use envmap_core::cpu::RenderSettings;
use envmap_core::scene_file;
use envmap_core::trace::{self, Surroundings, TraceSettings};
use envmap_core::{OrbitCamera, Scene};
use envmap_testkit::thresholds::*;
use envmap_testkit::{Agreement, snapshot};
use support::{SetCube, cpu_env, cpu_image, env, headless, headless_with, read_face_f16};

const SIZE: (u32, u32) = (256, 144);

fn example(name: &str) -> scene_file::SceneFile {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes").join(name);
    scene_file::load(&path).unwrap()
}

/// The example scenes without a model, and variants: named, with their cameras.
fn cases() -> Vec<(&'static str, String, Scene, OrbitCamera)> {
    let mut v = Vec::new();
    for (name, file) in [("two-spheres", "two-spheres.toml"), ("room-mirror", "room-mirror.toml")] {
        let f = example(file);
        let env = f.environment.clone().unwrap();
        let mut distant = f.scene.clone();
        distant.dynamic.on = false;
        v.push((name, env.clone(), f.scene.clone(), f.camera.unwrap()));
        if name == "two-spheres" {
            v.push(("two-spheres-no-dynamic", env.clone(), distant, f.camera.unwrap()));
            // Rough: the dynamic cube's own prefiltered chain; and a rough floor.
            let mut rough = f.scene.clone();
            rough.material.roughness = 0.3;
            let mut floor = envmap_core::Prop {
                object: envmap_core::SceneObject::new(envmap_core::Shape::Plane),
                material: envmap_core::Material::default(),
                moves: false,
            };
            floor.material.roughness = 0.4;
            floor.material.base_color = glam::Vec3::splat(0.2);
            rough.props.push(floor);
            v.push(("two-spheres-r0.3-on-a-floor", env, rough, f.camera.unwrap()));
        }
    }
    v
}

#[test]
fn example_scenes_match_their_goldens_and_the_cpu_reference() {
    let Some(mut gpu) = headless() else { return };
    let mut agreement = Agreement::new("agreement-scene", AGREEMENT);
    let mut shown = String::new();
    for (name, env_spec, scene, cam) in cases() {
        let cube = env(&env_spec);
        if shown != env_spec {
            gpu.set_cube(&cube).unwrap();
            shown = env_spec.clone();
        }
        let g = gpu.render(&scene, &cam, SIZE).unwrap();
        if scene.dynamic.on {
            assert_eq!(gpu.captured_faces(), 6, "{name}: a first frame captures every face");
        }
        if let Err(e) = snapshot::check(&format!("scene-{name}"), &g, SNAPSHOT) {
            agreement.fail(e);
        }
        let settings = RenderSettings { width: SIZE.0, height: SIZE.1, samples: 4 };
        let c = cpu_image(&scene, &cam, &cube, &settings, None).unwrap();
        let rough = scene.material.roughness > 0.0 || scene.props.iter().any(|p| p.material.roughness > 0.0);
        let tol = match (rough, scene.dynamic.on) {
            (true, _) => ROUGH_AGREEMENT,
            (false, true) => DYNAMIC_AGREEMENT,
            (false, false) => AGREEMENT,
        };
        agreement.compare_within(name, &c, &g, tol);
    }
    agreement.finish();
}

#[test]
fn the_fox_stands_on_its_plane() {
    let Some(mut gpu) = headless() else { return };
    let f = example("fox-on-a-plane.toml");
    let model = envmap_core::model::load_model(f.model.as_ref().unwrap(), &Default::default()).unwrap();
    gpu.set_cube(&env(f.environment.as_deref().unwrap())).unwrap();
    gpu.set_model(Some(&model)).unwrap();
    let g = gpu.render(&f.scene, &f.camera.unwrap(), SIZE).unwrap();
    snapshot::check("scene-fox-on-a-plane", &g, SNAPSHOT).unwrap();
}

#[test]
fn the_dynamic_cube_map_brings_the_gpu_near_the_traced_neighbour() {
    // The target on the GPU: over the mirror of the two-spheres scene at 1280x720,
    // the dynamic lookup within 0.05 mean FLIP of the ray-traced truth and at least 3x
    // nearer than the distant one. Both drawn 4x larger at one sample and averaged, the
    // tracer's 4x4 samples a pixel. Measured on lavapipe (2026-12-18): distant 0.089,
    // dynamic 0.028 (3.2x); before the sphere was shaded where the eye's ray meets it
    // rather than on its mesh's facets, 0.095 and 0.034 (2.8x).
    let Some(mut gpu) = headless_with(1) else { return };
    let f = example("two-spheres.toml");
    let sky = env("builtin:sky");
    gpu.set_cube(&sky).unwrap();
    let cam = f.camera.unwrap();
    let size = (1280, 720);
    let world = Surroundings::distant(&sky, &f.scene);
    let settings = TraceSettings { width: size.0, height: size.1, samples_per_side: 4 };
    let truth = trace::render(&f.scene, &cam, world, &settings).unwrap();
    let mask = trace::object_pixels(&f.scene, &cam, size.0, size.1);
    let mut means = Vec::new();
    for (name, s) in trace::lookup_variants(&f.scene, world) {
        let big = gpu.render(&s, &cam, (size.0 * 4, size.1 * 4)).unwrap();
        let g = envmap_core::color::downsample_srgb8(&big, 4);
        let flip = snapshot::flip(&truth, &g);
        let m = flip.mean_over(&mask).unwrap();
        eprintln!("{name}: mean FLIP over the mirror against the tracer {m:.4}");
        if name == "dynamic" && m > 0.05 {
            snapshot::keep_failure("two-spheres-dynamic-gpu-vs-truth", &g, Some(&flip.map));
            snapshot::keep_failure("two-spheres-traced", &truth, None);
        }
        means.push((name, m));
    }
    let names: Vec<&str> = means.iter().map(|m| m.0).collect();
    assert_eq!(names, ["distant", "dynamic", "exact"]);
    let (distant, dynamic, exact) = (means[0].1, means[1].1, means[2].1);
    assert!(dynamic <= 0.05, "dynamic {dynamic}");
    assert!(distant >= 3.0 * dynamic, "distant {distant} vs dynamic {dynamic}");
    // Measured 0.0095: the neighbour met exactly, its rim and the second bounce included.
    assert!(exact <= 0.02 && exact < dynamic, "exact {exact} vs dynamic {dynamic}");
}

#[test]
fn a_face_budget_catches_up_in_six_frames() {
    let Some(mut gpu) = headless() else { return };
    let f = example("two-spheres.toml");
    gpu.set_cube(&env("builtin:sky")).unwrap();
    let cam = f.camera.unwrap();
    let mut scene = f.scene.clone();
    scene.dynamic.faces_per_frame = 1;
    gpu.render(&scene, &cam, SIZE).unwrap();
    assert_eq!(gpu.captured_faces(), 6, "the first frame makes the cube whole");
    // The neighbour moves from beside the mirror (+X) to in front of it (+Z, the cube's
    // -Z face, the sixth in layer order): one face a frame follows it; after six frames
    // the cube is the fresh capture a new renderer makes at once.
    scene.props[0].object.transform.translation = glam::Vec3::new(-1.15, 0.0, 2.3);
    let mut frames = Vec::new();
    for _ in 0..6 {
        frames.push(gpu.render(&scene, &cam, SIZE).unwrap());
        assert_eq!(gpu.captured_faces(), 1);
    }
    let mut fresh = headless().unwrap();
    fresh.set_cube(&env("builtin:sky")).unwrap();
    let want = fresh.render(&scene, &cam, SIZE).unwrap();
    assert!(frames[5] == want, "six one-face frames make the whole cube again");
    assert!(frames[..5].iter().any(|f| *f != want), "the cube catches up a face at a time");
    // Dynamic reflections off: nothing is captured.
    scene.dynamic.on = false;
    gpu.render(&scene, &cam, SIZE).unwrap();
    assert_eq!(gpu.captured_faces(), 0);
}

#[test]
fn the_gpu_and_the_cpu_capture_the_same_cube() {
    // The cube each renderer captures around the main object, face by face: the colours
    // as sRGB pictures under the agreement thresholds, the nearness (alpha) within a few
    // per cent where both see the same thing.
    let Some(mut gpu) = headless() else { return };
    for file in ["two-spheres.toml", "room-mirror.toml"] {
        let f = example(file);
        let cube = env(f.environment.as_deref().unwrap());
        gpu.set_cube(&cube).unwrap();
        let mut scene = f.scene.clone();
        scene.dynamic.size = 128;
        gpu.render(&scene, &f.camera.unwrap(), (64, 36)).unwrap();
        let texture = gpu.dynamic_cube().expect("a dynamic cube").clone();
        let cpu = envmap_core::cpu::capture(&scene, &cpu_env(&cube, &scene)).unwrap();
        let n = 128u32;
        for face in envmap_core::Face::ALL {
            let g = read_face_f16(&gpu, &texture, face);
            let c = cpu.face_linear_f32(face).unwrap();
            let picture = |t: &[f32]| {
                let mut img = image::RgbaImage::new(n, n);
                for (px, v) in img.pixels_mut().zip(t.chunks(4)) {
                    let [r, g, b] = envmap_core::color::linear_to_srgb8(glam::Vec3::new(v[0], v[1], v[2]));
                    *px = image::Rgba([r, g, b, 255]);
                }
                img
            };
            let flip = snapshot::flip(&picture(c), &picture(&g));
            let name = format!("{file} {face}");
            if !flip.within(AGREEMENT) {
                snapshot::keep_failure(&format!("capture-{file}-{face}-gpu"), &picture(&g), Some(&flip.map));
                snapshot::keep_failure(&format!("capture-{file}-{face}-cpu"), &picture(c), None);
                panic!("{name}: captures disagree: mean {:.4} p99 {:.4}", flip.mean, flip.p99);
            }
            // Nearness: equal where both texels see the same (silhouettes aside).
            let (mut same, mut close) = (0, 0);
            for (a, b) in g.chunks(4).zip(c.chunks(4)) {
                if (a[3] > 0.0) == (b[3] > 0.0) {
                    same += 1;
                    if (a[3] - b[3]).abs() <= 0.02 * b[3].max(1e-3) + 1e-3 {
                        close += 1;
                    }
                }
            }
            let all = (n * n) as usize;
            assert!(same as f32 >= 0.995 * all as f32, "{name}: sky against object in {} texels", all - same);
            assert!(
                close as f32 >= 0.99 * same as f32,
                "{name}: nearness differs in {} texels",
                same - close
            );
        }
    }
}
