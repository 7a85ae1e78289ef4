//! Local probes on the GPU: box-projected reflections and skybox in `builtin:room`,
//! against goldens, the CPU reference and the ray tracer.
//!
//! Without an adapter these tests skip with a note, except under CI, where they fail.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use envmap_core::cpu::RenderSettings;
use envmap_core::trace::{self, Surroundings, TraceSettings};
use envmap_core::{CubeMap, F0, LocalProbe, OrbitCamera, Scene, SceneObject, Shape};
use envmap_testkit::thresholds::*;
use envmap_testkit::{Agreement, snapshot};
use glam::Vec3;
use support::{SetCube, cpu_image, env, headless, headless_with};

const SIZE: (u32, u32) = (256, 160);

fn room_scene(shape: Option<Shape>, at: Vec3, local: bool) -> Scene {
    let object = shape.map(|sh| {
        let mut o = SceneObject::new(sh);
        o.transform.translation = at;
        o
    });
    let mut s = Scene { object, probe: LocalProbe { local, ..LocalProbe::room() }, ..Scene::default() };
    s.material.f0 = F0::METAL;
    s
}

/// Named room scenes with their cameras.
fn cases() -> Vec<(&'static str, Scene, OrbitCamera)> {
    let cam = OrbitCamera::default();
    let beside = Vec3::new(2.5, 0.0, -1.0);
    let mut glossy = room_scene(Some(Shape::Sphere), Vec3::ZERO, true);
    glossy.material.roughness = 0.3;
    let mut plastic = room_scene(Some(Shape::Cube), beside, true);
    plastic.material.f0 = F0::MODERATE;
    vec![
        ("room-sphere-local", room_scene(Some(Shape::Sphere), Vec3::ZERO, true), cam),
        ("room-sphere-distant", room_scene(Some(Shape::Sphere), Vec3::ZERO, false), cam),
        (
            "room-sphere-by-the-wall-local",
            room_scene(Some(Shape::Sphere), beside, true),
            OrbitCamera { target: beside, ..cam },
        ),
        ("room-cube-moderate-local", plastic, OrbitCamera { target: beside, ..cam }),
        ("room-sphere-r0.3-local", glossy, cam),
        // The room alone, from a corner: the skybox box-projected from the eye.
        (
            "room-skybox-from-a-corner",
            room_scene(None, Vec3::ZERO, true),
            OrbitCamera { target: Vec3::new(2.5, 1.0, 2.5), yaw_deg: 45.0, pitch_deg: 5.0, ..cam },
        ),
    ]
}

#[test]
fn room_scenes_match_their_goldens_and_the_cpu_reference() {
    let Some(mut gpu) = headless() else { return };
    let room = env("builtin:room");
    gpu.set_cube(&room).unwrap();
    let mut agreement = Agreement::new("agreement", AGREEMENT);
    for (name, scene, cam) in cases() {
        let g = gpu.render(&scene, &cam, SIZE).unwrap();
        if let Err(e) = snapshot::check(name, &g, SNAPSHOT) {
            agreement.fail(e);
        }
        let settings = RenderSettings { width: SIZE.0, height: SIZE.1, samples: 4 };
        let c = cpu_image(&scene, &cam, &room, &settings, None).unwrap();
        let tol = if scene.material.roughness > 0.0 { ROUGH_AGREEMENT } else { AGREEMENT };
        agreement.compare_within(name, &c, &g, tol);
    }
    agreement.finish();
}

#[test]
fn the_box_projection_is_on_the_gpu_too() {
    // The same scene distant and local must differ where the probe matters (the sphere
    // and the walls), and the local one must be the one near the ray tracer. One sample
    // a pixel: the pictures are drawn 4x larger and averaged, as `envmap compare` does.
    let Some(mut gpu) = headless_with(1) else { return };
    let room: CubeMap = env("builtin:room");
    gpu.set_cube(&room).unwrap();
    // The size the targets name (and the CPU's test uses).
    let size = (1280, 720);
    let cam = OrbitCamera::default();
    let local = room_scene(Some(Shape::Sphere), Vec3::ZERO, true);
    let distant = room_scene(Some(Shape::Sphere), Vec3::ZERO, false);
    let truth = trace::render(
        &local,
        &cam,
        Surroundings::Room,
        &TraceSettings { width: size.0, height: size.1, samples_per_side: 4 },
    )
    .unwrap();
    let mask = trace::object_pixels(&local, &cam, size.0, size.1);
    let mut means = Vec::new();
    for scene in [&local, &distant] {
        // At the tracer's 4x4 samples a pixel, each lookup at its own level of detail.
        let big = gpu.render(scene, &cam, (size.0 * 4, size.1 * 4)).unwrap();
        let g = envmap_core::color::downsample_srgb8(&big, 4);
        let f = snapshot::flip(&truth, &g);
        means.push((f.mean_over(&mask).unwrap(), f.mean));
    }
    let ((sphere_local, all_local), (sphere_distant, all_distant)) = (means[0], means[1]);
    eprintln!(
        "GPU against the ray tracer, 1280x720: sphere local {sphere_local:.4} distant {sphere_distant:.4}; \
         whole picture local {all_local:.4} distant {all_distant:.4}"
    );
    // The target, 0.03. Measured 0.017 on lavapipe (the CPU reference: 0.017), since
    // the sphere is shaded where the eye's ray meets it rather than on its mesh's facets
    // (before: 0.043 at 4x4 samples, 0.051 at one).
    assert!(sphere_local <= 0.03, "{sphere_local}");
    assert!(sphere_distant > 3.0 * sphere_local, "{sphere_distant} vs {sphere_local}");
    // The skybox is the room from the eye: box-projected, near the truth everywhere.
    assert!(all_local < 0.06 && all_distant > 3.0 * all_local, "{all_local} vs {all_distant}");
}
