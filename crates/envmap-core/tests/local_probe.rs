//! Box-projected lookups against the ray-traced truth, on the CPU: a mirror sphere away
//! from the centre of `builtin:room`, FLIP over the sphere's pixels.
//!
//! The room's cube map is captured from its centre and its proxy box is the room itself,
//! so the box-projected lookup should reach the traced picture up to the cube map's
//! resolution, where the distant lookup shows the walls in the wrong places.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_core::cpu::{self, RenderSettings};
use envmap_core::trace::{self, Surroundings, TraceSettings};
use envmap_core::{F0, LoadOptions, LocalProbe, Needs, OrbitCamera, PreparedEnvironment, Scene, Shape};
use envmap_testkit::snapshot;
use glam::Vec3;

// The size the targets name: what a viewer's window shows.
const SIZE: (u32, u32) = (1280, 720);

/// The environment-mapped CPU picture of `scene` in the room, at the tracer's 4x4 samples
/// a pixel (so that the comparison measures the lookup, not one filtered sample against
/// sixteen rays).
fn mapped(scene: &Scene, cam: &OrbitCamera, room: &envmap_core::CubeMap) -> image::RgbaImage {
    let env = PreparedEnvironment::with(room.clone(), Needs::cpu_render(scene));
    let settings = RenderSettings { width: SIZE.0, height: SIZE.1, samples: 1 };
    cpu::render_supersampled(scene, cam, &env, &settings, 4).unwrap()
}

/// Mirror spheres at three places in the room, each seen from the default camera.
fn cases() -> Vec<(&'static str, Scene, OrbitCamera)> {
    let mut v = Vec::new();
    for (name, at) in [
        ("on the floor", Vec3::ZERO),
        ("near the +X wall", Vec3::new(2.5, 0.0, -1.0)),
        ("up towards -Z", Vec3::new(-1.0, 1.5, -2.5)),
    ] {
        let mut obj = envmap_core::SceneObject::new(Shape::Sphere);
        obj.transform.translation = at;
        let mut s = Scene { object: Some(obj), probe: LocalProbe::room(), ..Scene::default() };
        s.material.f0 = F0::METAL;
        let cam = OrbitCamera { target: at, ..OrbitCamera::default() };
        v.push((name, s, cam));
    }
    v
}

/// The target. Measured 0.016-0.019 (2026-12-18, both pictures at 4x4 samples a
/// pixel; at one filtered lookup a pixel against the tracer's sixteen rays it was
/// 0.037-0.040, mostly the mip filter's blur of the minified reflection). About 0.005 of
/// what is left is the window, a hole to the infinitely far sky that no box stands in for.
const BOXED_MAX: f32 = 0.03;

#[test]
fn box_projection_reaches_the_ray_traced_room_and_the_distant_lookup_does_not() {
    let room = envmap_core::load_environment("builtin:room", &LoadOptions::default()).unwrap();
    let mut report = Vec::new();
    let mut results = Vec::new();
    for (name, local, cam) in cases() {
        let truth = trace::render(
            &local,
            &cam,
            Surroundings::Room,
            &TraceSettings { width: SIZE.0, height: SIZE.1, samples_per_side: 4 },
        )
        .unwrap();
        let distant = Scene { probe: LocalProbe { local: false, ..local.probe }, ..local.clone() };
        let mask = trace::object_pixels(&local, &cam, SIZE.0, SIZE.1);
        let boxed = snapshot::flip(&truth, &mapped(&local, &cam, &room));
        let far = snapshot::flip(&truth, &mapped(&distant, &cam, &room));
        let (b, f) = (boxed.mean_over(&mask).unwrap(), far.mean_over(&mask).unwrap());
        report.push(format!("{name}: box-projected {b:.4}, distant {f:.4} ({:.1}x)", f / b));
        if b > BOXED_MAX || f < 3.0 * b {
            let tag = format!("local-probe-{}", name.replace(' ', "-"));
            snapshot::keep_failure(&format!("{tag}-truth"), &truth, None);
            snapshot::keep_failure(&format!("{tag}-box"), &mapped(&local, &cam, &room), Some(&boxed.map));
            snapshot::keep_failure(&format!("{tag}-distant"), &mapped(&distant, &cam, &room), Some(&far.map));
        }
        results.push((name, b, f));
    }
    eprintln!("mean FLIP over the sphere against the ray tracer:\n{}", report.join("\n"));
    for (name, b, f) in results {
        assert!(b <= BOXED_MAX, "{name}: box-projected mean FLIP over the sphere {b:.4} > {BOXED_MAX}");
        assert!(f >= 3.0 * b, "{name}: distant {f:.4} is not 3x the box-projected {b:.4}");
    }
}

#[test]
fn a_probe_that_cannot_be_reprojected_is_an_error_not_a_picture() {
    let room = envmap_core::load_environment("builtin:room", &LoadOptions::default()).unwrap();
    let s = Scene {
        probe: LocalProbe::new(Vec3::new(0.0, 9.0, 0.0), Vec3::splat(-1.0), Vec3::splat(1.0)),
        ..Scene::default()
    };
    let env = PreparedEnvironment::with(room, Needs::cpu_render(&s));
    let settings = RenderSettings { width: 8, height: 8, samples: 1 };
    let e = cpu::render(&s, &OrbitCamera::default(), &env, &settings, None).unwrap_err();
    assert!(e.to_string().contains("probe position"), "{e}");
}
