//! Reflection probes on the CPU reference, against closed forms: with uniform cube maps
//! every mirror pixel is the rule's weighted sum of the probes' colours and the sky's, the
//! weights taken at the point the pixel's ray meets the sphere.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_core::camera::RayGen;
use envmap_core::cpu::{self, RenderSettings};
use envmap_core::probes::ProbeSet;
use envmap_core::{CubeMap, F0, Needs, OrbitCamera, PreparedEnvironment, ReflectionProbe, Scene};
use glam::{Vec2, Vec3};

fn uniform(c: Vec3) -> PreparedEnvironment {
    let cube = CubeMap::from_fn_linear(8, "uniform", true, move |_| c);
    PreparedEnvironment::with(cube, Needs { mips: true, prefiltered: true, sh9: false })
}

/// Two rooms side by side along x, their influence boxes overlapping over a doorway at
/// x = 0 and each fading over `blend`; a mirror sphere of radius 1 on the doorway, its top
/// above both influence boxes (the sky's).
fn doorway_scene(blend: f32) -> Scene {
    let left = ReflectionProbe {
        influence: [Vec3::new(-5.0, -2.0, -3.0), Vec3::new(0.6, 0.5, 3.0)],
        ..ReflectionProbe::in_box(
            Vec3::new(-2.5, 0.5, 0.0),
            Vec3::new(-5.0, -2.0, -3.0),
            Vec3::new(0.0, 3.0, 3.0),
            blend,
        )
    };
    let right = ReflectionProbe {
        influence: [Vec3::new(-0.6, -2.0, -3.0), Vec3::new(5.0, 0.5, 3.0)],
        ..ReflectionProbe::in_box(
            Vec3::new(2.5, 0.5, 0.0),
            Vec3::new(0.0, -2.0, -3.0),
            Vec3::new(5.0, 3.0, 3.0),
            blend,
        )
    };
    let mut scene = Scene { probes: vec![left, right], skybox: false, ..Scene::default() };
    scene.material.f0 = F0::METAL;
    scene
}

#[test]
fn every_mirror_pixel_is_the_rules_blend_of_the_probes_and_the_sky() {
    let (red, blue, sky) = (Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 1.0, 0.0));
    let (env, envs) = (uniform(sky), [uniform(red), uniform(blue)]);
    let camera = OrbitCamera { yaw_deg: 0.0, pitch_deg: 0.0, distance: 4.0, ..OrbitCamera::default() };
    let settings = RenderSettings { width: 64, height: 48, samples: 1 };
    for (roughness, blend) in [(0.0, 0.6), (0.4, 0.6), (0.0, 0.0)] {
        let mut scene = doorway_scene(blend);
        scene.material.roughness = roughness;
        let img = cpu::render_linear_probed(&scene, &camera, (&env, &[&envs[0], &envs[1]]), &settings, None)
            .unwrap();
        let set = ProbeSet::new(&scene.probes);
        let rays = RayGen::new(&camera, settings.width, settings.height);
        let (mut checked, mut mixed, mut skyward) = (0, 0, 0);
        for y in 0..settings.height {
            for x in 0..settings.width {
                let d = rays.dir(rays.ndc(Vec2::new(x as f32 + 0.5, y as f32 + 0.5)));
                // Where the ray meets the unit sphere at the origin.
                let (o, b) = (rays.eye, rays.eye.dot(d));
                let disc = b * b - (o.dot(o) - 1.0);
                if disc <= 1e-3 {
                    continue;
                }
                let at = o + (-b - disc.sqrt()) * d;
                let w = set.weights(at);
                let mut want = sky * w.sky();
                for (i, wi) in w.probes.into_iter().flatten() {
                    want += wi * if set.source[i] == 0 { red } else { blue };
                }
                let got = img[(y * settings.width + x) as usize];
                // A rough metal's split-sum Fresnel scales the whole reflection.
                let scale = if roughness > 0.0 { got.element_sum() / want.element_sum() } else { 1.0 };
                assert!(
                    (got - want * scale).abs().max_element() < 2e-3,
                    "roughness {roughness}, blend {blend}, pixel ({x}, {y}) at {at}: {got} against {want} x {scale}"
                );
                checked += 1;
                mixed += (w.probes.iter().flatten().count() == 2) as u32;
                skyward += (w.sky() > 0.1) as u32;
            }
        }
        assert!(checked > 300, "{checked} sphere pixels");
        // The doorway's blend shows on the sphere, and a hard edge has none.
        assert_eq!(mixed > 50, blend > 0.0, "{mixed} pixels blend two probes (blend {blend})");
        assert!(skyward > 20, "{skyward} pixels take a tenth or more from the sky");
    }
}

#[test]
fn probes_without_their_cube_maps_are_refused() {
    let scene = doorway_scene(0.5);
    let env = uniform(Vec3::ONE);
    let settings = RenderSettings { width: 8, height: 8, samples: 1 };
    let e = cpu::render_linear(&scene, &OrbitCamera::default(), &env, &settings, None).unwrap_err();
    assert!(e.to_string().contains("2 probes, 0 cube maps"), "{e}");
    // A probe whose cube lacks the chain a rough object reads is named.
    let mut rough = scene.clone();
    rough.material.roughness = 0.5;
    let bare =
        PreparedEnvironment::with(CubeMap::from_fn_linear(8, "bare", true, |_| Vec3::ONE), Needs::NOTHING);
    let full = uniform(Vec3::ONE);
    let e =
        cpu::render_linear_probed(&rough, &OrbitCamera::default(), (&full, &[&full, &bare]), &settings, None)
            .unwrap_err();
    assert!(e.to_string().contains("probe 2"), "{e}");
}
