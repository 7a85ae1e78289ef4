//! glTF models on the GPU: their golden snapshots at a dielectric and a metal F0, their
//! materials in the shading, and single-sided materials showing their front faces only.
//!
//! Without an adapter these tests skip with a note, except under CI, where they fail.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use envmap_testkit::data as testdata;
use envmap_testkit::snapshot;
use envmap_testkit::thresholds::*;
use support::{SetCube, differing, env, headless};

use envmap_core::{F0, Material, OrbitCamera, Scene, SceneObject, Shape};
use envmap_render::{Headless, RenderError};

const SIZE: (u32, u32) = (256, 160);

fn camera(yaw_deg: f32, pitch_deg: f32, fov_y_deg: f32) -> OrbitCamera {
    OrbitCamera { yaw_deg, pitch_deg, fov_y_deg, ..OrbitCamera::default() }
}

fn model_scene(f0: F0, from_model: bool) -> Scene {
    Scene {
        object: Some(SceneObject::new(Shape::Model)),
        material: Material { f0, f0_from_model: from_model, ..Material::default() },
        ..Scene::default()
    }
}

/// glTF's `doubleSided`: a single-sided material shows its front faces only. Box.glb is
/// closed and single-sided, so from inside it nothing of it shows (the sky does), and from
/// outside culling its back faces changes no pixel; made double-sided, its inside shows.
#[test]
fn a_single_sided_model_shows_no_back_faces() {
    let Some(mut gpu) = headless() else { return };
    let Some(dir) = testdata::data("gltf") else { return };
    gpu.set_cube(&env("builtin:debug")).unwrap();
    let single = envmap_core::model::load_model(&dir.join("Box/Box.glb"), &Default::default()).unwrap();
    assert!(single.primitives.iter().all(|p| !p.material.double_sided), "Box.glb is single-sided");
    let mut double = single.clone();
    for p in &mut double.primitives {
        p.material.double_sided = true;
    }
    let scene = model_scene(F0::MODERATE, false);
    let size = (160, 100);
    let outside = camera(30.0, 20.0, 50.0).framing(single.center(), single.radius());
    let inside = OrbitCamera { distance: 0.05 * single.radius(), ..outside };
    let sky = gpu.render(&Scene { object: None, ..scene.clone() }, &inside, size).unwrap();
    let mut pictures = Vec::new();
    for model in [&single, &double] {
        gpu.set_model(Some(model)).unwrap();
        pictures
            .push((gpu.render(&scene, &outside, size).unwrap(), gpu.render(&scene, &inside, size).unwrap()));
    }
    let [(single_out, single_in), (double_out, double_in)] = &pictures[..] else { unreachable!() };
    let pixels = size.0 as usize * size.1 as usize;
    let (n, _, max) = differing(single_in, &sky);
    // (The sky alone is drawn at one sample; multisampled, it is the same but for rounding.)
    assert!(
        max <= 1,
        "from inside the single-sided box shows the sky alone: {n} pixels differ, by up to {max}"
    );
    let (n, _, _) = differing(double_in, &sky);
    assert!(n > pixels / 2, "from inside the double-sided box shows its faces: only {n} pixels differ");
    let (n, _, max) = differing(single_out, double_out);
    assert!(n == 0, "from outside culling changes nothing: {n} pixels differ, by up to {max}");
    let (n, _, _) = differing(single_out, &sky);
    assert!(n > pixels / 20, "from outside the box shows: only {n} pixels differ from the sky");
}

#[test]
fn gltf_model_snapshots_at_dielectric_and_metal() {
    let Some(mut gpu) = headless() else { return };
    let Some(dir) = testdata::data("gltf") else { return };
    let fox = envmap_core::model::load_model(&dir.join("Fox/Fox.glb"), &Default::default()).unwrap();
    gpu.set_cube(&env("builtin:sky")).unwrap();
    gpu.set_model(Some(&fox)).unwrap();
    // From the side, framed by its bounds as the CLI and the viewer frame it.
    let cam = camera(90.0, 10.0, 50.0).framing(fox.center(), fox.radius());
    let mut failures = Vec::new();
    for (name, f0) in [("model-fox-f0-0.04", F0::DIELECTRIC), ("model-fox-f0-1", F0::METAL)] {
        let img = gpu.render(&model_scene(f0, false), &cam, SIZE).unwrap();
        if let Err(e) = snapshot::check(name, &img, SNAPSHOT) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn gltf_materials_feed_the_shading() {
    let Some(mut gpu) = headless() else { return };
    let Some(dir) = testdata::data("gltf") else { return };
    gpu.set_cube(&env("builtin:debug")).unwrap();
    let centre = |gpu: &mut Headless, file: &str, scene: &Scene| {
        let m = envmap_core::model::load_model(&dir.join(file), &Default::default()).unwrap();
        gpu.set_model(Some(&m)).unwrap();
        let cam = camera(0.0, 0.0, 20.0).framing(m.center(), m.radius());
        gpu.render(scene, &cam, (65, 65)).unwrap().get_pixel(32, 32).0
    };
    // Box: base colour (0.8, 0, 0), metallic 0, so F0 0.04: red.
    let red = centre(&mut gpu, "Box/Box.glb", &model_scene(F0::MODERATE, true));
    assert!(red[0] > 150 && red[1] < 60 && red[2] < 60, "{red:?}");
    // BoxInterleaved has no metallic factor: glTF's default is 1, a mirror. Head-on it
    // shows what is behind the camera, the debug cube's −Z face (yellow), not red.
    let mirror = centre(&mut gpu, "BoxInterleaved/BoxInterleaved.glb", &model_scene(F0::MODERATE, true));
    let yellow = envmap_core::builtin::DEBUG_COLORS[5];
    let d = (0..3).map(|k| mirror[k].abs_diff(yellow[k])).max().unwrap();
    assert!(d < 40, "metallic 1 should mirror the yellow face: {mirror:?}");
    // The user's F0 overrides the suggestion: dielectric, so red again.
    let over = centre(&mut gpu, "BoxInterleaved/BoxInterleaved.glb", &model_scene(F0::DIELECTRIC, false));
    assert!(over[0] > 150 && over[2] < 80, "{over:?}");
    // The texture feeds the base colour: BoxTextured's face is not uniform.
    let m = envmap_core::model::load_model(&dir.join("BoxTextured/BoxTextured.glb"), &Default::default())
        .unwrap();
    gpu.set_model(Some(&m)).unwrap();
    let cam = camera(0.0, 0.0, 20.0).framing(m.center(), m.radius());
    let img = gpu.render(&model_scene(F0::DIELECTRIC, false), &cam, (129, 129)).unwrap();
    let distinct: std::collections::HashSet<[u8; 4]> = (40..90).map(|x| img.get_pixel(x, 64).0).collect();
    assert!(distinct.len() > 10, "the textured face shows its texture ({} colours)", distinct.len());
    // A scene that shows a model needs one.
    let mut fresh = Headless::new(1).unwrap();
    fresh.set_cube(&env("builtin:sky")).unwrap();
    let e = fresh.render(&model_scene(F0::METAL, false), &OrbitCamera::default(), (8, 8)).unwrap_err();
    assert!(matches!(e, RenderError::NoModel), "{e}");
}
