//! Each optional step of the frame plan against the plain path it replaces: the frame is
//! drawn with the step and without it (every other step the same), at a size where the
//! plan takes it, and the test asserts that the one frame took the step and the other did
//! not, then holds the two pictures to the step's own tolerance. The plain path of every
//! frame is `FramePlan::reference`: one multisampled pass, nothing left out.
//!
//! Without an adapter these tests skip with a note, except under CI, where they fail.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use envmap_testkit::data as testdata;
use support::{BROWSER_LAYERS, SetCube, cpu_image, differing, env, headless, layered_into};

use envmap_core::cpu::RenderSettings;
use envmap_core::{F0, Material, OrbitCamera, Scene, SceneObject, Shape};
use envmap_render::{FramePlan, Headless, LayerFormat, Step, Steps};
use envmap_testkit::Agreement;
use envmap_testkit::thresholds::AGREEMENT;

fn sphere(f0: F0, env_mapping: bool) -> Scene {
    Scene { material: Material { f0, env_mapping, ..Material::default() }, ..Scene::default() }
}

/// What a step needs to run beside itself.
fn needs(step: Step) -> Steps {
    let none = Steps::NONE;
    match step {
        Step::SkyAlone | Step::Layers | Step::Cull | Step::SkyRing | Step::DeviceLod => none,
        // Without the device's own lookup the one-tap sky is the sky with its measure.
        Step::MagnifiedSky => none.with(Step::DeviceLod),
        Step::NoDepth => none.with(Step::Cull),
        Step::SphereHull => none.with(Step::Cull).with(Step::NoDepth),
        Step::GrownHull => {
            none.with(Step::Layers).with(Step::Cull).with(Step::NoDepth).with(Step::SphereHull)
        }
    }
}

/// `scene` drawn by `gpu` with `step` and its needs, then with its needs alone: both
/// pictures and plans.
fn with_and_without(
    gpu: &mut Headless,
    step: Step,
    (scene, cam, size): (&Scene, &OrbitCamera, (u32, u32)),
) -> ((image::RgbaImage, FramePlan), (image::RgbaImage, FramePlan)) {
    let base = needs(step);
    gpu.renderer.set_steps(base.with(step));
    let with = gpu.render(scene, cam, size).unwrap();
    let with_plan = gpu.frame_plan();
    gpu.renderer.set_steps(base);
    let without = gpu.render(scene, cam, size).unwrap();
    let without_plan = gpu.frame_plan();
    assert!(with_plan.ran(step), "{step:?} did not run at {size:?}: {with_plan:?}");
    assert!(!without_plan.ran(step), "{step:?} ran though left out: {without_plan:?}");
    ((with, with_plan), (without, without_plan))
}

#[test]
fn with_no_step_every_frame_is_the_reference() {
    let Some(mut gpu) = headless() else { return };
    gpu.set_cube(&env("builtin:sky")).unwrap();
    gpu.renderer.set_steps(Steps::NONE);
    let mut two = sphere(F0::METAL, true);
    two.props.push(envmap_core::Prop {
        object: SceneObject::new(Shape::Cube),
        material: Material::default(),
        moves: false,
    });
    for scene in [sphere(F0::METAL, true), Scene { object: None, ..Scene::default() }, two] {
        gpu.render(&scene, &OrbitCamera::default(), (320, 200)).unwrap();
        assert_eq!(gpu.frame_plan(), FramePlan::reference(&scene, 4));
    }
}

#[test]
fn the_sky_alone_at_one_sample_is_the_multisampled_sky() {
    let Some(mut gpu) = headless() else { return };
    gpu.set_cube(&env("builtin:debug")).unwrap();
    let sky = Scene { object: None, ..Scene::default() };
    let cam = OrbitCamera { yaw_deg: 20.0, pitch_deg: 10.0, fov_y_deg: 90.0, ..OrbitCamera::default() };
    let ((with, plan), (without, _)) = with_and_without(&mut gpu, Step::SkyAlone, (&sky, &cam, (320, 200)));
    assert_eq!(plan.sky_samples, 1);
    // Its fragment runs once a pixel either way: the same picture.
    let (n, _, max) = differing(&with, &without);
    assert!(n == 0 || max <= 1, "sky alone: {n} pixels differ by up to {max}");
}

#[test]
fn a_layered_frame_is_the_one_pass_picture_in_every_layer_format() {
    let Some(mut gpu) = headless() else { return };
    let mut browser = BROWSER_LAYERS.map(layered_into);
    let size = (320, 200);
    let cam = |yaw_deg, pitch_deg, fov_y_deg| OrbitCamera {
        yaw_deg,
        pitch_deg,
        fov_y_deg,
        ..OrbitCamera::default()
    };
    let cube = Scene { object: Some(SceneObject::new(Shape::Cube)), ..sphere(F0::MODERATE, true) };
    let mut cases = vec![
        ("sphere", "builtin:debug", sphere(F0::METAL, true), OrbitCamera::default()),
        ("cube", "builtin:sky", cube, cam(30.0, 20.0, 45.0)),
        (
            "sphere, no sky",
            "builtin:sky",
            Scene { skybox: false, ..sphere(F0::METAL, true) },
            cam(-40.0, 10.0, 70.0),
        ),
    ];
    if let Some(dir) = testdata::data("gltf") {
        let fox = envmap_core::model::load_model(&dir.join("Fox/Fox.glb"), &Default::default()).unwrap();
        gpu.set_model(Some(&fox)).unwrap();
        for b in &mut browser {
            b.set_model(Some(&fox)).unwrap();
        }
        let fox_scene = Scene {
            object: Some(SceneObject::new(Shape::Model)),
            material: Material { f0: F0::DIELECTRIC, ..Material::default() },
            ..Scene::default()
        };
        cases.push((
            "fox",
            "builtin:sky",
            fox_scene,
            cam(90.0, 10.0, 50.0).framing(fox.center(), fox.radius()),
        ));
    }
    let pixels = (size.0 * size.1) as f64;
    for (name, spec, scene, cam) in cases {
        gpu.set_cube(&env(spec)).unwrap();
        // On Vulkan the layer is the frame's size, resolved in the composite's shader.
        let ((layered, plan), (single, _)) = with_and_without(&mut gpu, Step::Layers, (&scene, &cam, size));
        let layer = plan.layer.unwrap();
        assert!(
            layer.rect[2] * layer.rect[3] < size.0 * size.1,
            "{name}: the layer {layer:?} is smaller than the picture"
        );
        // The same samples, averaged in another order: a silhouette pixel may round to the
        // neighbouring code, nothing more.
        let (n, _, max) = differing(&layered, &single);
        eprintln!("{name}: layered against one pass, {n} pixels differ, by up to {max}");
        let creased = support::creased(&layered, &single);
        assert!(
            (max <= 1 || creased <= support::CREASED_PIXELS) && (n as f64) < 0.002 * pixels,
            "{name}: {n} pixels differ, by up to {max}, {creased} by more than 1"
        );
        // The browser's layers. On WebGPU the samples are held sRGB-encoded in a plain
        // 8-bit target and averaged in linear light, as the pass's resolve of an sRGB
        // target does; but the object's shader encodes with its own pow, which rounds to
        // the neighbouring code now and then (measured: 1.3 to 8 % of the pixels, by 1 or
        // 2). A half-float layer is resolved by the pass, unrounded and rounded once, but
        // it is only the object's rectangle, drawn through the projection moved onto it,
        // which rounds vertices otherwise: a sample lying on an edge can fall to its other
        // side (measured: the fox at 320x200, 404 pixels, 0.6 %, of which 18 by more than
        // 4 of 255 and one by 19).
        for (b, layers) in browser.iter_mut().zip(BROWSER_LAYERS) {
            b.set_cube(&env(spec)).unwrap();
            let ((other, plan), _) = with_and_without(b, Step::Layers, (&scene, &cam, size));
            assert_eq!(plan.layer.map(|l| l.resolve.frame_sized()), Some(layers == LayerFormat::Samples));
            let (n, far, max) = differing(&layered, &other);
            eprintln!(
                "{name}: {layers:?} layer: {n} pixels differ from the target's format, {far} by more than 4, by up to {max}"
            );
            if layers == LayerFormat::Samples {
                assert!(max <= 2 && (n as f64) < 0.10 * pixels, "{name}: {n} pixels by up to {max}");
            } else {
                assert!(
                    (n as f64) < 0.10 * pixels && (far as f64) < 0.0005 * pixels,
                    "{name}: {n} pixels, {far} by more than 4, by up to {max}"
                );
            }
        }
    }
    // Close up, the object fills the picture: one pass, even with layers allowed.
    gpu.renderer.set_steps(Steps::all());
    let close = OrbitCamera { distance: 1.3, ..OrbitCamera::default() };
    gpu.render(&sphere(F0::METAL, true), &close, size).unwrap();
    assert!(!gpu.frame_plan().ran(Step::Layers), "a sphere filling the picture is one pass");
}

#[test]
fn culling_leaving_out_the_depth_test_and_the_sky_ring_change_no_picture() {
    let Some(mut gpu) = headless() else { return };
    gpu.set_cube(&env("builtin:sky")).unwrap();
    // 640x400: the default sphere spans about 260 px there, and the ring needs 160.
    let size = (640, 400);
    let cam = OrbitCamera::default();
    let from_inside = OrbitCamera { distance: 0.5, ..OrbitCamera::default() };
    let cube = Scene { object: Some(SceneObject::new(Shape::Cube)), ..sphere(F0::MODERATE, true) };
    let cases = [
        (Step::Cull, sphere(F0::MODERATE, true), cam),
        (Step::Cull, sphere(F0::MODERATE, true), from_inside),
        (Step::Cull, cube.clone(), OrbitCamera { distance: 0.8, ..cam }),
        (Step::NoDepth, sphere(F0::MODERATE, true), cam),
        (Step::NoDepth, cube, cam),
        (Step::SkyRing, sphere(F0::METAL, true), cam),
    ];
    for (step, scene, cam) in cases {
        let ((with, _), (without, _)) = with_and_without(&mut gpu, step, (&scene, &cam, size));
        let (n, _, max) = differing(&with, &without);
        eprintln!("{step:?} at distance {}: {n} pixels differ, by up to {max}", cam.distance);
        // Depth-tested with every face, a back face can take a rim sample from the front
        // face after the rasterizer snaps their vertices (measured: 2 pixels of the
        // sphere's rim at 640x400, by up to 5 of 255); culled, only the front faces the
        // CPU reference's rays meet are drawn. The ring's sky is the same lookup
        // interpolated across other triangles, whose outer corners lie far off the view:
        // the ray rounds otherwise (measured: 84 pixels, 0.03 %, each by 1).
        let pixels = size.0 * size.1;
        let (most, by) = match step {
            Step::Cull => (pixels / 10_000, 255),
            Step::SkyRing => (pixels / 1000, 1),
            _ => (0, 0),
        };
        assert!(n as u32 <= most && max <= by, "{step:?}: {n} pixels differ, by up to {max}");
    }
}

/// The built-in sphere alone, seen from outside, drawn as its silhouette over its mesh's
/// own vertices, against its whole mesh. The two cover the same pixels; at 4x a few samples
/// on the rim differ (measured at 320x200: 22 to 57 pixels, 0.03 to 0.09 %): the rasterizer
/// snaps vertices to its grid, after which the mesh's edge-on triangles along the rim can
/// turn from front to back and leave or take a sample.
#[test]
fn the_spheres_silhouette_covers_what_its_mesh_covers() {
    let Some(mut gpu) = headless() else { return };
    let Some(mut one) = support::headless_with(1) else { return };
    gpu.set_cube(&env("builtin:sky")).unwrap();
    one.set_cube(&env("builtin:sky")).unwrap();
    let size = (320, 200);
    let pixels = (size.0 * size.1) as f64;
    let views = [
        OrbitCamera::default(),
        OrbitCamera { yaw_deg: -70.0, pitch_deg: 40.0, fov_y_deg: 35.0, ..OrbitCamera::default() },
        OrbitCamera {
            yaw_deg: 150.0,
            pitch_deg: -20.0,
            fov_y_deg: 50.0,
            distance: 9.0,
            ..OrbitCamera::default()
        },
    ];
    for (k, cam) in views.into_iter().enumerate() {
        // Phong alone shows coverage; the mirror, the rim's shading too.
        for env_mapping in [false, true] {
            let scene = sphere(F0::METAL, env_mapping);
            for (name, r) in [("4x", &mut gpu), ("1x", &mut one)] {
                let ((hull, _), (mesh, _)) = with_and_without(r, Step::SphereHull, (&scene, &cam, size));
                let (n, far, max) = differing(&hull, &mesh);
                eprintln!(
                    "view {k}, {name}, env mapping {env_mapping}: {n} pixels differ, {far} by more than 4, by up to {max}"
                );
                if env_mapping {
                    // Where the eye's ray grazes the rim the reflection turns fast, and the hit
                    // is found from another point of the same ray (measured: 52 to 445
                    // pixels, 19 to 133 by more than 4; against the CPU reference the
                    // silhouette's rim is the nearer, 696 against 799 pixels off by more than
                    // 2 % at 1280x720).
                    assert!(
                        (n as f64) < 0.01 * pixels && (far as f64) < 0.003 * pixels,
                        "view {k}, {name}: {n} pixels differ, {far} by more than 4"
                    );
                } else if name == "1x" {
                    assert!(max <= 1, "view {k}, {name}, Phong: {n} pixels differ, by up to {max}");
                } else {
                    assert!(
                        (n as f64) < 0.002 * pixels,
                        "view {k}, {name}, Phong: {n} pixels differ, by up to {max}"
                    );
                }
            }
        }
    }
}

#[test]
fn the_layer_laid_over_the_grown_silhouette_is_the_layer_laid_over_its_rectangle() {
    if headless().is_none() {
        return;
    }
    // As in the viewer: egui's pass, not sRGB, the picture's viewport inside it.
    let format = wgpu::TextureFormat::Rgba8Unorm;
    let size = (320, 200);
    let into = ((13, 7), (350, 221));
    let margin = wgpu::Color { r: 1.0, g: 0.0, b: 1.0, a: 1.0 };
    let scene = sphere(F0::METAL, true);
    let cam = OrbitCamera::default();
    for layers in [LayerFormat::Target, LayerFormat::Samples, LayerFormat::HalfFloat] {
        let mut gpu = layered_into(layers);
        gpu.set_cube(&env("builtin:debug")).unwrap();
        let base = needs(Step::GrownHull);
        let mut draw = |steps: Steps| {
            gpu.renderer.set_steps(steps);
            let img = gpu.render_into(&scene, &cam, size, format, into, margin).unwrap().unwrap();
            (img, gpu.frame_plan())
        };
        let (with, plan) = draw(base.with(Step::GrownHull));
        let (without, other) = draw(base);
        assert!(plan.ran(Step::GrownHull) && !other.ran(Step::GrownHull), "{layers:?}: {plan:?}");
        // Past the silhouette's margin the layer holds no sample: exactly the same picture.
        assert!(with.as_raw() == without.as_raw(), "{layers:?}: the grown silhouette changed the picture");
    }
}

/// The renderer culls the faces a built-in shape hides, leaves the depth test out when it
/// is alone, leaves out the sky its sphere covers and draws a sphere as its silhouette:
/// none of it may change a picture, from outside, from inside, or where the near plane
/// cuts the shape open (and its far side shows). The CPU reference, which does none of it,
/// is the judge; each case says which steps its frame must take, at 640x400, where the
/// default sphere spans about 260 px (the sky's ring needs a hole of 160).
#[test]
fn culling_and_the_sky_left_out_change_no_picture() {
    use envmap_render::Step::{Cull, NoDepth, SkyRing, SphereHull};
    let Some(mut gpu) = headless() else { return };
    let cube = env("builtin:sky");
    gpu.set_cube(&cube).unwrap();
    let size = (640, 400);
    let with = |shape: Shape, distance: f32, pitch_deg: f32, steps: &'static [envmap_render::Step]| {
        let cam = OrbitCamera { distance, pitch_deg, ..OrbitCamera::default() };
        (
            format!("{} at {distance}, pitch {pitch_deg}", shape.name()),
            Scene { object: Some(SceneObject::new(shape)), ..sphere(F0::MODERATE, true) },
            cam,
            steps,
        )
    };
    let mut cases = vec![
        with(Shape::Sphere, 3.0, 10.0, &[Cull, NoDepth, SkyRing, SphereHull]),
        with(Shape::Sphere, 0.5, 10.0, &[Cull, NoDepth]),
        // The near plane cuts it open: nothing left out.
        with(Shape::Sphere, 1.03, 0.0, &[]),
        with(Shape::Cube, 3.0, 10.0, &[Cull, NoDepth]),
        with(Shape::Cube, 0.5, 10.0, &[Cull, NoDepth]),
        // The eye within four near distances of the cube's faces: nothing left out.
        with(Shape::Cube, 0.8, 10.0, &[]),
        with(Shape::Cube, 1.03, 0.0, &[]),
        with(Shape::Plane, 3.0, 30.0, &[Cull, NoDepth]),
        with(Shape::Plane, 3.0, -30.0, &[Cull, NoDepth]),
    ];
    // A sphere half off the picture: the sky's ring reaches past the view.
    let mut off = sphere(F0::METAL, true);
    off.object.as_mut().unwrap().transform.translation = glam::Vec3::new(2.2, 0.0, 0.0);
    cases.push((
        "sphere at the edge".into(),
        off,
        OrbitCamera::default(),
        &[Cull, NoDepth, SkyRing, SphereHull],
    ));
    let mut agreement = Agreement::new("culling", AGREEMENT);
    for (name, scene, cam, steps) in cases {
        let g = gpu.render(&scene, &cam, size).unwrap();
        let plan = gpu.frame_plan();
        for step in [Cull, NoDepth, SkyRing, SphereHull] {
            assert_eq!(plan.ran(step), steps.contains(&step), "{name}: {step:?} in {plan:?}");
        }
        let settings = RenderSettings { width: size.0, height: size.1, samples: 4 };
        agreement.compare(&name, &cpu_image(&scene, &cam, &cube, &settings, None).unwrap(), &g);
    }
    agreement.finish();
}

#[test]
fn a_magnified_sky_drawn_with_one_tap_is_the_sky_drawn_with_its_taps() {
    let Some(mut gpu) = headless() else { return };
    gpu.set_cube(&env("builtin:sky")).unwrap();
    gpu.render(&Scene::default(), &OrbitCamera::default(), (64, 40)).unwrap();
    if !gpu.frame_plan().ran(Step::DeviceLod) {
        envmap_testkit::skip::skip("magnified-sky: it needs device-lod, which this adapter never takes");
        return;
    }
    // Faces of 512 under a 60-degree view 720 pixels high: every sky pixel is under half
    // a texel, so the footprint's taps are never taken and the one-tap program may stand in.
    gpu.set_cube(&env("builtin:sky")).unwrap();
    let cam = OrbitCamera { yaw_deg: 35.0, pitch_deg: 25.0, ..OrbitCamera::default() };
    for scene in [Scene { object: None, ..Scene::default() }, sphere(F0::METAL, true)] {
        let ((with, _), (without, _)) =
            with_and_without(&mut gpu, Step::MagnifiedSky, (&scene, &cam, (1280, 720)));
        let (n, _, max) = differing(&with, &without);
        assert!(n == 0 || max <= 1, "magnified sky: {n} pixels differ by up to {max}");
    }
    // At 160x90 a pixel spans several texels: the taps are taken, whatever is allowed.
    gpu.renderer.set_steps(Steps::all());
    gpu.render(&sphere(F0::METAL, true), &cam, (160, 90)).unwrap();
    assert!(!gpu.frame_plan().ran(Step::MagnifiedSky), "{:?}", gpu.frame_plan());
}

/// The device's own level for a lookup of one tap (Step::DeviceLod) against every lookup
/// at its exact level, the CPU reference's twin: held to the GPU's agreement with the
/// CPU reference. It runs on a software rasterizer only; elsewhere the test says so.
#[test]
fn the_devices_own_level_of_detail_keeps_the_gpu_near_the_cpu() {
    let Some(mut gpu) = headless() else { return };
    gpu.set_cube(&env("builtin:sky")).unwrap();
    gpu.render(&Scene::default(), &OrbitCamera::default(), (64, 40)).unwrap();
    if !gpu.frame_plan().ran(Step::DeviceLod) {
        envmap_testkit::skip::skip("device-lod: the adapter is no software rasterizer, and never takes it");
        return;
    }
    let mut agreement = Agreement::new("device-lod", AGREEMENT);
    let cam = OrbitCamera { yaw_deg: 30.0, pitch_deg: 15.0, ..OrbitCamera::default() };
    for (name, spec, scene) in [
        ("plastic sphere, sky", "builtin:sky", Scene::default()),
        ("mirror sphere, debug", "builtin:debug", sphere(F0::METAL, true)),
        (
            "mirror cube, sky",
            "builtin:sky",
            Scene { object: Some(SceneObject::new(Shape::Cube)), ..sphere(F0::METAL, true) },
        ),
    ] {
        gpu.set_cube(&env(spec)).unwrap();
        let ((own, _), (exact, _)) = with_and_without(&mut gpu, Step::DeviceLod, (&scene, &cam, (320, 200)));
        agreement.compare(name, &exact, &own);
    }
    agreement.finish();
}
