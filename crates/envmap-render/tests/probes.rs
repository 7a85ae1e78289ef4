//! Reflection probes on the GPU: two rooms' probes blended across a doorway, against a
//! golden and the CPU reference (the twins of `envmap_core::probes`' rule), for a mirror,
//! a rough sphere and another object that reads them too; probes searched by the
//! distances their bakes keep, and the GPU's capture of those distances.
//!
//! Without an adapter these tests skip with a note, except under CI, where they fail.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use envmap_core::cpu::{self, RenderSettings};
use envmap_core::{
    CubeMap, F0, Material, OrbitCamera, PreparedEnvironment, Prop, ReflectionProbe, Scene, SceneObject, Shape,
};
use envmap_render::RenderError;
use envmap_testkit::thresholds::*;
use envmap_testkit::{Agreement, snapshot};
use glam::Vec3;
use support::{SetCube, cpu_env, env, headless};

const SIZE: (u32, u32) = (256, 160);

/// Two rooms along x whose influence boxes overlap over a doorway at x = 0, fading over
/// 0.8; the upper part of each falls off to the sky.
fn probes() -> Vec<ReflectionProbe> {
    let room = |x0: f32, x1: f32, at: f32| {
        let (lo, hi) = (Vec3::new(x0, -1.0, -5.0), Vec3::new(x1, 4.0, 5.0));
        ReflectionProbe {
            influence: [Vec3::new(x0.min(-0.8), -1.0, -5.0), Vec3::new(x1.max(0.8), 2.5, 5.0)],
            blend: Vec3::new(0.8, 0.8, 0.8),
            ..ReflectionProbe::in_box(Vec3::new(at, 1.5, 0.0), lo, hi, 0.0)
        }
    };
    vec![room(-5.0, 0.0, -2.5), room(0.0, 5.0, 2.5)]
}

/// A mirror sphere on the doorway (rough where `roughness` > 0), and a rough metal cube
/// in the right-hand room.
fn scene(roughness: f32) -> Scene {
    let mut s = Scene { probes: probes(), ..Scene::default() };
    s.material.f0 = F0::METAL;
    s.material.roughness = roughness;
    let mut cube = SceneObject::new(Shape::Cube);
    cube.transform.translation = Vec3::new(2.2, -0.3, -0.5);
    cube.transform.scale = Vec3::splat(0.6);
    let material = Material { f0: F0::METAL, roughness: 0.25, ..Material::default() };
    s.props.push(Prop { object: cube, material, moves: false });
    s
}

fn camera() -> OrbitCamera {
    OrbitCamera {
        yaw_deg: 10.0,
        pitch_deg: 8.0,
        distance: 6.0,
        target: Vec3::new(0.8, 0.0, 0.0),
        ..Default::default()
    }
}

#[test]
fn probes_blend_across_the_doorway_as_the_cpu_reference_blends_them() {
    let Some(mut gpu) = headless() else { return };
    let sky = env("builtin:sky");
    let cubes: [CubeMap; 2] = [env("builtin:room"), env("builtin:debug")];
    gpu.set_cube(&sky).unwrap();
    // A rough object reads each probe's own chain: prepared as for the environment.
    let prepared: Vec<PreparedEnvironment> =
        cubes.iter().map(|c| gpu.prepare_for(c.clone(), &scene(0.3))).collect();
    let refs: Vec<&PreparedEnvironment> = prepared.iter().collect();
    gpu.renderer.set_probes(&gpu.gpu.device, &gpu.gpu.queue, &refs).unwrap();
    let mut agreement = Agreement::new("agreement", AGREEMENT);
    let settings = RenderSettings { width: SIZE.0, height: SIZE.1, samples: 4 };
    for (name, roughness) in [("probes-doorway-mirror", 0.0), ("probes-doorway-r0.3", 0.3)] {
        let s = scene(roughness);
        let g = gpu.render(&s, &camera(), SIZE).unwrap();
        if let Err(e) = snapshot::check(name, &g, SNAPSHOT) {
            agreement.fail(e);
        }
        let env = cpu_env(&sky, &s);
        let cpu_cubes: Vec<PreparedEnvironment> = cubes.iter().map(|c| cpu_env(c, &s)).collect();
        let cpu_refs: Vec<&PreparedEnvironment> = cpu_cubes.iter().collect();
        let linear = cpu::render_linear_probed(&s, &camera(), (&env, &cpu_refs), &settings, None).unwrap();
        let c = cpu::srgb8_image(SIZE.0, SIZE.1, linear);
        let tol = if roughness > 0.0 { ROUGH_AGREEMENT } else { AGREEMENT };
        agreement.compare_within(name, &c, &g, tol);
        // The probes changed the picture: without them the same scene reads the sky.
        let plain = gpu.render(&Scene { probes: Vec::new(), ..s.clone() }, &camera(), SIZE).unwrap();
        let (differ, _, _) = support::differing(&plain, &g);
        assert!(differ > 2000, "{name}: only {differ} pixels differ with the probes");
    }
    agreement.finish();
}

#[test]
fn a_scene_with_probes_and_no_cubes_is_refused_by_name() {
    let Some(mut gpu) = headless() else { return };
    gpu.set_cube(&env("builtin:sky")).unwrap();
    let e = gpu.render(&scene(0.0), &camera(), (32, 32)).unwrap_err();
    assert!(matches!(e, RenderError::Probes(_)), "{e}");
    assert!(e.to_string().contains("2 probes and 0 cube maps"), "{e}");
    // Too many cubes for the GPU's slots.
    let one = gpu.prepare_for(env("builtin:sky"), &scene(0.0));
    let five = vec![&one; 5];
    let e = gpu.renderer.set_probes(&gpu.gpu.device, &gpu.gpu.queue, &five).unwrap_err();
    assert!(e.to_string().contains("at most 4"), "{e}");
}

#[test]
fn the_weights_overlay_paints_each_probes_share() {
    let Some(mut gpu) = headless() else { return };
    gpu.set_cube(&env("builtin:sky")).unwrap();
    let cube = gpu.prepare_for(env("builtin:room"), &scene(0.0));
    assert!(!gpu.renderer.set_probe_overlay(true), "no probes yet: nothing to overlay");
    gpu.renderer.set_probes(&gpu.gpu.device, &gpu.gpu.queue, &[&cube, &cube]).unwrap();
    assert!(gpu.renderer.set_probe_overlay(true));
    // The mirror alone, head-on, on the doorway: its left half in the first probe's room.
    let mut s = scene(0.0);
    s.props.clear();
    let cam = OrbitCamera { yaw_deg: 0.0, pitch_deg: 0.0, distance: 3.0, ..Default::default() };
    let img = gpu.render(&s, &cam, (160, 120)).unwrap();
    let at = |x: u32, y: u32| img.get_pixel(x, y).0;
    let (left, right) = (at(44, 60), at(116, 60));
    assert!(
        left[0] > 200 && left[0] as i32 > left[1] as i32 + 60,
        "left {left:?}: mostly the first probe's red"
    );
    assert!(
        right[1] > 200 && right[1] as i32 > right[0] as i32 + 60,
        "right {right:?}: mostly the second's green"
    );
    // Past the doorway, where the first probe fades out over its last 0.8, both: red
    // and green mixed by the rule (at x = 0 the first still takes everything).
    let mid = at(97, 60);
    assert!(mid[0] > 120 && mid[1] > 120, "middle {mid:?}: both probes");
    // Turned off, the mirror is shaded again.
    gpu.renderer.set_probe_overlay(false);
    let shaded = gpu.render(&s, &cam, (160, 120)).unwrap();
    assert_ne!(shaded.get_pixel(44, 60).0, at(44, 60));
}

/// What a probe between a red cube, a mirror sphere and a sphere that moves sees.
fn capture_scene() -> Scene {
    let mut s = Scene { probes: probes(), ..Scene::default() };
    let mut cube = SceneObject::new(Shape::Cube);
    cube.transform.translation = Vec3::new(1.6, 0.0, 0.0);
    cube.transform.scale = Vec3::splat(0.5);
    s.object = Some(cube);
    s.material = Material { env_mapping: false, base_color: Vec3::new(0.8, 0.1, 0.1), ..Material::default() };
    let sphere = |at: Vec3, scale: f32| {
        let mut o = SceneObject::new(Shape::Sphere);
        o.transform.translation = at;
        o.transform.scale = Vec3::splat(scale);
        o
    };
    let mirror = Material { f0: F0::METAL, ..Material::default() };
    s.props.push(Prop { object: sphere(Vec3::new(-1.5, 0.0, 0.6), 0.6), material: mirror, moves: false });
    let green = Material { env_mapping: false, base_color: Vec3::new(0.1, 0.8, 0.1), ..Material::default() };
    s.props.push(Prop { object: sphere(Vec3::new(0.0, 0.0, -1.6), 0.5), material: green, moves: true });
    s
}

#[test]
fn a_probe_captured_on_the_gpu_is_the_traced_capture() {
    use envmap_core::Face;
    use envmap_core::trace::{Surroundings, capture::capture_probe};
    let Some(mut gpu) = headless() else { return };
    let sky = env("builtin:sky");
    gpu.set_cube(&sky).unwrap();
    let s = capture_scene();
    let at = Vec3::new(0.0, 0.3, 0.4);
    let size = 48;
    let g = gpu.capture_probe(&s, at, (size, 2)).unwrap();
    let t = capture_probe(&s, (Surroundings::distant(&sky, &s), None), at, (size, 2), None).unwrap();
    assert!(g.is_hdr() && g.size() == size);
    let srgb = |c: Vec3| c.clamp(Vec3::ZERO, Vec3::ONE).to_array().map(envmap_core::color::linear_to_srgb);
    let (mut sum, mut far, mut n) = (0.0f64, 0usize, 0usize);
    for face in Face::ALL {
        for y in 0..size {
            for x in 0..size {
                let (a, b) = (srgb(g.texel(face, x, y)), srgb(t.texel(face, x, y)));
                let d = a.iter().zip(&b).map(|(p, q)| (p - q).abs()).fold(0.0f32, f32::max);
                sum += d as f64;
                far += (d > 16.0 / 255.0) as usize;
                n += 1;
            }
        }
    }
    let (mean, share) = (sum / n as f64 * 255.0, far as f64 / n as f64);
    eprintln!("GPU against traced probe capture: mean {mean:.2}/255, {:.2} % over 16/255", share * 100.0);
    // Edges alias differently, and the mirror reflects the sky where the tracer follows
    // its ray to the red cube: a few texels apart, the rest the same picture.
    assert!(mean < 3.0 && share < 0.03, "mean {mean:.2}/255, {:.2} % over 16/255", share * 100.0);
    // The red cube is there, in the +x face's middle; the green sphere, which moves, is not.
    let towards = |p: Vec3| g.sample((p - at).normalize());
    let red = towards(Vec3::new(1.6, 0.0, 0.0));
    assert!(red.x > 4.0 * red.y && red.x > 0.04, "the cube, red: {red}");
    let behind = towards(Vec3::new(0.0, 0.0, -1.6));
    let traced = t.sample((Vec3::new(0.0, 0.0, -1.6) - at).normalize());
    assert!(behind.y < 1.2 * behind.x, "the ground, not the green sphere: {behind}");
    assert!((behind - traced).abs().max_element() < 0.02, "{behind} on the GPU, {traced} traced");
    // Both keep one over the distance in alpha: the same distances, but at edges.
    let (mut near, mut m) = (0.0f64, 0usize);
    for face in Face::ALL {
        for y in 0..size {
            for x in 0..size {
                let (a, b) = (g.texel_alpha(face, x, y), t.texel_alpha(face, x, y));
                near += ((a - b).abs() / b.max(0.05)) as f64;
                m += 1;
            }
        }
    }
    let near = near / m as f64;
    eprintln!("GPU against traced nearness: mean relative difference {near:.4}");
    assert!(g.has_alpha() && near < 0.03, "nearness differs by {near:.4} on average");
}

#[test]
fn probes_searched_by_depth_light_the_mirror_as_the_cpu_reference_does() {
    use envmap_core::Parallax;
    use envmap_core::trace::{Surroundings, capture::capture_probe};
    let Some(mut gpu) = headless() else { return };
    let sky = env("builtin:sky");
    gpu.set_cube(&sky).unwrap();
    // Each room's probe traced with its distances, the mirror sphere moved onto the
    // doorway, where both blend and each sees some of what the other cannot (the rule's
    // step 5).
    let mut s = capture_scene();
    s.props[0].object.transform.translation = Vec3::new(0.2, 0.0, 0.6);
    let bakes: Vec<CubeMap> = s
        .probes
        .iter()
        .map(|p| {
            capture_probe(&s, (Surroundings::distant(&sky, &s), None), p.position, (48, 2), None).unwrap()
        })
        .collect();
    assert!(bakes.iter().all(CubeMap::has_alpha), "the bakes keep their distances");
    let prepared: Vec<PreparedEnvironment> = bakes.iter().map(|c| gpu.prepare_for(c.clone(), &s)).collect();
    let refs: Vec<&PreparedEnvironment> = prepared.iter().collect();
    gpu.renderer.set_probes(&gpu.gpu.device, &gpu.gpu.queue, &refs).unwrap();
    let boxed = gpu.render(&s, &camera(), SIZE).unwrap();
    for p in &mut s.probes {
        p.parallax = Parallax::Depth;
    }
    let g = gpu.render(&s, &camera(), SIZE).unwrap();
    let mut agreement = Agreement::new("agreement", AGREEMENT);
    if let Err(e) = snapshot::check("probes-depth-mirror", &g, SNAPSHOT) {
        agreement.fail(e);
    }
    let env = cpu_env(&sky, &s);
    let cpu_cubes: Vec<PreparedEnvironment> = bakes.iter().map(|c| cpu_env(c, &s)).collect();
    let cpu_refs: Vec<&PreparedEnvironment> = cpu_cubes.iter().collect();
    let settings = RenderSettings { width: SIZE.0, height: SIZE.1, samples: 4 };
    let linear = cpu::render_linear_probed(&s, &camera(), (&env, &cpu_refs), &settings, None).unwrap();
    agreement.compare_within("probes-depth-mirror", &cpu::srgb8_image(SIZE.0, SIZE.1, linear), &g, AGREEMENT);
    agreement.finish();
    // The search moved the mirror's reflections of the red cube and the ground.
    let (differ, _, _) = support::differing(&boxed, &g);
    assert!(differ > 300, "only {differ} pixels differ from the box-projected probes");
    // A cube without distances is refused for a depth probe, naming the key.
    let flat = gpu.prepare_for(support::env("builtin:room"), &s);
    gpu.renderer.set_probes(&gpu.gpu.device, &gpu.gpu.queue, &[&flat, &flat]).unwrap();
    let e = gpu.render(&s, &camera(), (32, 32)).unwrap_err();
    assert!(e.to_string().contains("probe 1") && e.to_string().contains("parallax"), "{e}");
}
