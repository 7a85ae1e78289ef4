//! The wgpu renderer on a real adapter (lavapipe in CI): golden snapshots, agreement with
//! the CPU reference, cube-map orientation, the mip chain, and errors.
//!
//! Without an adapter these tests skip with a note, except under CI, where they fail.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use envmap_testkit::data as testdata;
use envmap_testkit::thresholds::*;
use envmap_testkit::{Agreement, snapshot};
use support::{BROWSER_LAYERS, SetCube, cpu_image, differing, env, headless, layered_into};

use envmap_core::cpu::RenderSettings;
use envmap_core::tonemap::ToneMapper;
use envmap_core::{
    CubeMap, F0, Face, LoadOptions, Material, OrbitCamera, Scene, SceneObject, Shape, load_environment,
};
use envmap_render::{Gpu, Headless, RenderError};

const SIZE: (u32, u32) = (256, 160);

fn scene(object: Option<Shape>, f0: F0, env_mapping: bool) -> Scene {
    Scene {
        object: object.map(SceneObject::new),
        material: Material { f0, env_mapping, ..Material::default() },
        ..Scene::default()
    }
}

fn camera(yaw_deg: f32, pitch_deg: f32, fov_y_deg: f32) -> OrbitCamera {
    OrbitCamera { yaw_deg, pitch_deg, fov_y_deg, ..OrbitCamera::default() }
}

/// The canonical scenes: name, environment, scene, camera.
fn canonical() -> Vec<(String, &'static str, Scene, OrbitCamera)> {
    let mut v = Vec::new();
    let default_cam = OrbitCamera::default();
    for (env_name, spec) in [("sky", "builtin:sky"), ("debug", "builtin:debug")] {
        for shape in [Shape::Sphere, Shape::Cube] {
            for (f0_name, f0) in [("f0-0.04", F0::DIELECTRIC), ("f0-0.1", F0::MODERATE), ("f0-1", F0::METAL)]
            {
                v.push((
                    format!("{env_name}-{}-{f0_name}", shape.name()),
                    spec,
                    scene(Some(shape), f0, true),
                    default_cam,
                ));
            }
            v.push((
                format!("{env_name}-{}-no-envmap", shape.name()),
                spec,
                scene(Some(shape), F0::METAL, false),
                default_cam,
            ));
        }
    }
    // The skybox alone, looking along each axis.
    for (axis, yaw, pitch) in [
        ("px", -90.0, 0.0),
        ("nx", 90.0, 0.0),
        ("py", 0.0, -90.0),
        ("ny", 0.0, 90.0),
        ("pz", 180.0, 0.0),
        ("nz", 0.0, 0.0),
    ] {
        v.push((
            format!("skybox-debug-look-{axis}"),
            "builtin:debug",
            scene(None, F0::METAL, true),
            camera(yaw, pitch, 90.0),
        ));
    }
    v
}

#[test]
fn canonical_scenes_match_their_goldens() {
    let Some(mut gpu) = headless() else { return };
    let mut failures = Vec::new();
    let mut last_env = "";
    for (name, spec, scene, cam) in canonical() {
        if spec != last_env {
            gpu.set_cube(&env(spec)).unwrap();
            last_env = spec;
        }
        let img = gpu.render(&scene, &cam, SIZE).unwrap();
        if let Err(e) = snapshot::check(&name, &img, SNAPSHOT) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{} snapshot(s) failed:\n{}", failures.len(), failures.join("\n"));
}

fn cpu(scene: &Scene, cam: &OrbitCamera, env: &CubeMap) -> image::RgbaImage {
    cpu_image(scene, cam, env, &RenderSettings { width: SIZE.0, height: SIZE.1, samples: 4 }, None).unwrap()
}

#[test]
fn gpu_agrees_with_the_cpu_reference() {
    let Some(mut gpu) = headless() else { return };
    let mut agreement = Agreement::new("agreement", AGREEMENT);
    let mut envs: Vec<(String, CubeMap)> =
        vec![("builtin:sky".into(), env("builtin:sky")), ("builtin:debug".into(), env("builtin:debug"))];
    if let Some(d) = testdata::data_dir() {
        for rel in ["cubemaps/Creek", "hdri/venice_sunset_1k.hdr"] {
            let p = d.join(rel);
            envs.push((rel.into(), env(p.to_str().unwrap())));
        }
    }
    for (label, cube) in &envs {
        gpu.set_cube(cube).unwrap();
        for (name, _, scene, cam) in canonical().into_iter().filter(|c| c.1 == "builtin:sky") {
            let g = gpu.render(&scene, &cam, SIZE).unwrap();
            agreement.compare(&format!("{label} {name}"), &cpu(&scene, &cam, cube), &g);
        }
    }
    agreement.finish();
}

#[test]
fn agreement_threshold_catches_real_mistakes() {
    let Some(mut gpu) = headless() else { return };
    let sky = env("builtin:sky");
    gpu.set_cube(&sky).unwrap();
    let cam = OrbitCamera::default();
    // The wrong F0.
    let g = gpu.render(&scene(Some(Shape::Sphere), F0::METAL, true), &cam, SIZE).unwrap();
    let c = cpu(&scene(Some(Shape::Sphere), F0::DIELECTRIC, true), &cam, &sky);
    let f = snapshot::flip(&c, &g);
    eprintln!("wrong F0: mean {:.4} p99 {:.4}", f.mean, f.p99);
    assert!(!f.within(AGREEMENT), "F0 1 vs 0.04 must fail");
    // A mirrored environment (x flipped): what a missing world-to-cube mirror looks like.
    let mirrored = CubeMap::from_fn_linear(256, "mirrored", false, |d| {
        envmap_core::builtin::sky_radiance(
            glam::Vec3::new(-d.x, d.y, d.z),
            std::f32::consts::FRAC_PI_2 / 256.0,
        )
    });
    let debug = env("builtin:debug");
    let s = scene(Some(Shape::Sphere), F0::METAL, true);
    gpu.set_cube(&debug).unwrap();
    let g = gpu.render(&s, &cam, SIZE).unwrap();
    let mirrored_debug = CubeMap::from_fn_linear(64, "mirrored debug", false, |d| {
        debug.sample(glam::Vec3::new(-d.x, d.y, d.z))
    });
    let c = cpu(&s, &cam, &mirrored_debug);
    let f = snapshot::flip(&c, &g);
    eprintln!("mirrored debug cube: mean {:.4} p99 {:.4}", f.mean, f.p99);
    assert!(!f.within(AGREEMENT), "a mirrored debug cube must fail");
    gpu.set_cube(&sky).unwrap();
    let g = gpu.render(&s, &cam, SIZE).unwrap();
    let c = cpu(&s, &cam, &mirrored);
    let f = snapshot::flip(&c, &g);
    eprintln!("mirrored sky: mean {:.4} p99 {:.4}", f.mean, f.p99);
    assert!(!f.within(AGREEMENT), "a mirrored sky must fail");
}

/// Look along a world axis with a 90° square view: the picture is then exactly one face
/// image, unmirrored (see the README's table).
fn face_view(face: Face) -> OrbitCamera {
    let (yaw, pitch) = match face {
        Face::PosX => (-90.0, 0.0),
        Face::NegX => (90.0, 0.0),
        Face::PosY => (0.0, -90.0),
        Face::NegY => (0.0, 90.0),
        Face::PosZ => (0.0, 0.0),
        Face::NegZ => (180.0, 0.0),
    };
    camera(yaw, pitch, 90.0)
}

#[test]
fn real_cube_maps_show_each_face_unmirrored() {
    let Some(mut gpu) = headless() else { return };
    let Some(data) = testdata::data_dir() else { return };
    // Each pixel centre is a texel centre; only MSAA at the 90° view's rim and rounding
    // differ. A mirrored face scores ~0.3.
    let tol = FACE_ON_SCREEN;
    for set in ["Creek", "SaintLazarusChurch"] {
        let dir = data.join("cubemaps").join(set);
        gpu.set_cube(&env(dir.to_str().unwrap())).unwrap();
        for (face, file) in Face::ALL.into_iter().zip(["posx", "negx", "posy", "negy", "posz", "negz"]) {
            // At the face's own resolution each pixel centre is a texel centre.
            let photo = image::open(dir.join(format!("{file}.jpg"))).unwrap().into_rgba8();
            let img =
                gpu.render(&scene(None, F0::METAL, true), &face_view(face), photo.dimensions()).unwrap();
            let straight = snapshot::flip(&photo, &img);
            let mirrored = snapshot::flip(&image::imageops::flip_horizontal(&photo), &img);
            assert!(
                straight.within(tol),
                "{set} {face}: the view does not match {file}.jpg (mean {:.3}, p99 {:.3})",
                straight.mean,
                straight.p99
            );
            assert!(
                mirrored.mean > 2.0 * straight.mean,
                "{set} {face}: cannot tell {file}.jpg from its mirror image ({:.3} vs {:.3})",
                straight.mean,
                mirrored.mean
            );
        }
    }
}

/// Mean absolute step between columns `x` and `x + 1`, over all rows.
fn column_step(img: &image::RgbaImage, x: u32) -> f32 {
    let mut sum = 0.0;
    for y in 0..img.height() {
        let (a, b) = (img.get_pixel(x, y).0, img.get_pixel(x + 1, y).0);
        sum += (0..3).map(|k| (a[k] as f32 - b[k] as f32).abs()).sum::<f32>();
    }
    sum / img.height() as f32
}

#[test]
fn real_cube_map_seams_are_continuous() {
    let Some(mut gpu) = headless() else { return };
    let Some(data) = testdata::data_dir() else { return };
    let dir = data.join("cubemaps/SaintLazarusChurch");
    let cube = env(dir.to_str().unwrap());
    // Yaw 45° (eye towards +X and +Z) looks between world −Z and −X: the +Z/−X seam runs
    // down the middle of the picture. Yaw −45° puts the +Z/+X seam there.
    let step_ratio = |gpu: &mut Headless, cube: &CubeMap, yaw: f32| {
        gpu.set_cube(cube).unwrap();
        let img = gpu.render(&scene(None, F0::METAL, true), &camera(yaw, 0.0, 60.0), (256, 256)).unwrap();
        let seam = column_step(&img, 127).max(column_step(&img, 128));
        let mut others: Vec<f32> =
            (20..236).filter(|x| !(120..136).contains(x)).map(|x| column_step(&img, x)).collect();
        others.sort_by(f32::total_cmp);
        seam / others[others.len() / 2].max(1.0)
    };
    for yaw in [45.0, -45.0, 135.0, -135.0] {
        let r = step_ratio(&mut gpu, &cube, yaw);
        assert!(r < 3.0, "seam at yaw {yaw}: step {r:.1}× the median column step");
    }
    // The same measure sees a broken seam: mirror the +Z face alone.
    let size = cube.size();
    let broken = CubeMap::from_fn_linear(size, "broken", false, |d| {
        let c = envmap_core::cube::world_to_cube(d);
        let (face, uv) = envmap_core::cube::dir_to_face_uv(c);
        let uv = if face == Face::PosZ { glam::Vec2::new(1.0 - uv.x, uv.y) } else { uv };
        let x = ((uv.x * size as f32) as u32).min(size - 1);
        let y = ((uv.y * size as f32) as u32).min(size - 1);
        cube.texel(face, x, y)
    });
    let r = step_ratio(&mut gpu, &broken, 45.0);
    assert!(r > 3.0, "a mirrored face must show a seam (ratio {r:.1})");
}

#[test]
fn mirror_sphere_reflects_the_sky_behind_the_camera() {
    let Some(mut gpu) = headless() else { return };
    let mut envs = vec![env("builtin:sky"), env("builtin:debug")];
    if let Some(d) = testdata::data("cubemaps/Creek") {
        envs.push(env(d.to_str().unwrap()));
    }
    for cube in &envs {
        gpu.set_cube(cube).unwrap();
        for (yaw, pitch) in [(0.0, 10.0), (25.0, 18.0), (-120.0, -30.0), (160.0, 45.0)] {
            // A narrow view fills the picture with the sphere's centre, where the convex
            // mirror shrinks the environment least: its lookup then uses level 0, like
            // the sky's, and the two can be compared texel for texel.
            let cam = camera(yaw, pitch, 8.0);
            let sphere = gpu.render(&scene(Some(Shape::Sphere), F0::METAL, true), &cam, (257, 257)).unwrap();
            // Turn the camera around: the sky straight behind it, at the centre.
            let back = OrbitCamera { yaw_deg: yaw + 180.0, pitch_deg: -pitch, ..cam };
            let sky = gpu.render(&scene(None, F0::METAL, true), &back, (257, 257)).unwrap();
            let (a, b) = (sphere.get_pixel(128, 128).0, sky.get_pixel(128, 128).0);
            let diff = (0..3).map(|k| a[k].abs_diff(b[k])).max().unwrap();
            assert!(diff <= 3, "{} yaw {yaw} pitch {pitch}: sphere {a:?} vs sky {b:?}", cube.label());
        }
    }
}

#[test]
fn mip_chain_is_the_box_filtered_level_above() {
    let Some(mut gpu) = headless() else { return };
    let cube = env("builtin:debug");
    gpu.set_cube(&cube).unwrap();
    let env_gpu = gpu.renderer.environment().unwrap();
    assert_eq!(env_gpu.mip_levels, 9, "256 → 1 is 9 levels");
    assert!(env_gpu.mips_on_gpu);
    let level = 2u32;
    let n = 256 >> level;
    let face = Face::PosZ;
    let (data, read_n) = support::read_face(&gpu, &env_gpu.texture, level, face);
    assert_eq!(read_n, n);
    let row = envmap_render::headless::padded_row_bytes(n);
    let mut worst = 0u8;
    for y in 0..n {
        for x in 0..n {
            // Level 2 texel = the mean of a 4 × 4 block of level 0, in linear light.
            let mut sum = glam::Vec3::ZERO;
            for dy in 0..4 {
                for dx in 0..4 {
                    sum += cube.texel(face, x * 4 + dx, y * 4 + dy);
                }
            }
            let want = envmap_core::color::linear_to_srgb8(sum / 16.0);
            let i = (y * row + x * 4) as usize;
            for k in 0..3 {
                worst = worst.max(data[i + k].abs_diff(want[k]));
            }
        }
    }
    // Two rounds of 8-bit rounding between levels.
    assert!(worst <= 2, "level {level} differs from the box filter by up to {worst} codes");
    // And it is the chain the CPU reference samples.
    let chain = envmap_core::mips::MipChain::build(cube.clone());
    for y in 0..n {
        for x in 0..n {
            let want = envmap_core::color::linear_to_srgb8(chain.texel(level, face, x, y));
            let i = (y * row + x * 4) as usize;
            for k in 0..3 {
                assert!(
                    data[i + k].abs_diff(want[k]) <= 1,
                    "({x},{y}): GPU {:?} vs CPU {want:?}",
                    &data[i..i + 3]
                );
            }
        }
    }
}

#[test]
fn errors_are_reported_not_panicked() {
    let Some(gpu) = headless() else { return };
    // A shader with a mistake: the message names the file and the line.
    use envmap_render::shaders::{self, Shader};
    let bad = Shader {
        path: "shaders/broken.wgsl",
        source: "fn main() {\n  let x = ;\n}\n",
        modules: &[],
        constants: &[],
    };
    let e = shaders::create_module(&gpu.gpu.device, bad).unwrap_err().to_string();
    assert!(e.starts_with("shaders/broken.wgsl:2:"), "{e}");
    // After modules and constants, the line is still the file's own...
    let after = Shader { modules: &[shaders::CUBE, shaders::GGX], constants: &[("N", 3)], ..bad };
    let e = shaders::create_module(&gpu.gpu.device, after).unwrap_err().to_string();
    assert!(e.starts_with("shaders/broken.wgsl:2:"), "{e}");
    // ...and a mistake in a module names the module.
    let broken = shaders::Module {
        path: "shaders/broken-module.wgsl",
        source: "fn f() -> f32 {\n  return 1.0 +;\n}\n",
        needs: &[],
    };
    let fine = Shader {
        source: "fn main() {}\n",
        modules: std::slice::from_ref(Box::leak(Box::new(broken))),
        ..bad
    };
    let e = shaders::create_module(&gpu.gpu.device, fine).unwrap_err().to_string();
    assert!(e.starts_with("shaders/broken-module.wgsl:2:"), "{e}");

    // A device whose textures may be at most 256 on a side refuses a 512 cube map.
    let adapter = gpu.gpu.adapter.clone();
    let small = pollster::block_on(async {
        let limits =
            wgpu::Limits { max_texture_dimension_2d: 256, ..envmap_render::gpu::required_limits(&adapter) };
        Gpu::from_adapter_with_limits(adapter, limits).await
    })
    .unwrap();
    let mut small = Headless::with_gpu(small, 4).unwrap();
    let e = small.set_cube(&env("builtin:sky")).unwrap_err().to_string();
    assert!(e.contains("builtin:sky") && e.contains("512x512") && e.contains("256x256"), "{e}");
    // And the renderer still works with one that fits; oversized targets are refused too.
    small
        .set_cube(
            &load_environment("builtin:sky", &LoadOptions { face_size: Some(128), ..Default::default() })
                .unwrap(),
        )
        .unwrap();
    let e = small.render(&Scene::default(), &OrbitCamera::default(), (300, 100)).unwrap_err().to_string();
    assert!(e.contains("300x100") && e.contains("256x256"), "{e}");
    assert!(small.render(&Scene::default(), &OrbitCamera::default(), (64, 64)).is_ok());

    // A review finding of the hardening issue: a mesh whose vertex buffer is larger than
    // the device allows (256 MiB at WebGL2's limits, over 8.4 M vertices) panicked in
    // create_buffer_init. With a 64 KiB limit, 4096 vertices (128 KiB) show the error.
    let adapter = gpu.gpu.adapter.clone();
    let tight = pollster::block_on(async {
        let limits =
            wgpu::Limits { max_buffer_size: 64 << 10, ..envmap_render::gpu::required_limits(&adapter) };
        Gpu::from_adapter_with_limits(adapter, limits).await
    })
    .unwrap();
    let mut tight = Headless::with_gpu(tight, 1).unwrap();
    let n = 4096;
    let big = envmap_core::model::Model {
        label: "big.glb".into(),
        primitives: vec![envmap_core::model::ModelPrimitive {
            positions: (0..n).map(|i| [i as f32, 0.0, (i % 3) as f32]).collect(),
            normals: vec![[0.0, 1.0, 0.0]; n],
            uvs: vec![[0.0; 2]; n],
            indices: (0..n as u32).collect::<Vec<_>>()[..n / 3 * 3].to_vec(),
            material: Default::default(),
        }],
        textures: Vec::new(),
        bounds: (glam::Vec3::ZERO, glam::Vec3::new(n as f32, 0.0, 2.0)),
        warnings: Vec::new(),
    };
    let e = tight.set_model(Some(&big)).unwrap_err().to_string();
    assert!(e.contains("big.glb") && e.contains("vertex buffer of 128 KiB") && e.contains("64 KiB"), "{e}");

    // A review finding: an error wgpu reported during set_environment (out of memory on a
    // real device) left an invalid texture in place of a good one. Uploads run in error
    // scopes: an error there is an Err, and what was shown stays. (Out of memory cannot be
    // forced on lavapipe; a validation error takes the same path.)
    let e = envmap_render::gpu::catching(&gpu.gpu.device, "bad.hdr", || {
        let _ = gpu.gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size: wgpu::Extent3d { width: 0, height: 0, depth_or_array_layers: 6 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        Ok(())
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("bad.hdr"), "{e}");
    assert!(gpu.gpu.check().is_ok(), "the scoped error did not reach the uncaptured handler");

    // A bad parameter is an error before any GPU work.
    let mut s = Scene::default();
    s.material.shininess = f32::NAN;
    assert!(matches!(small.render(&s, &OrbitCamera::default(), (8, 8)), Err(RenderError::Param(_))));

    // A destroyed device gives an error on the next frame.
    small.gpu.device.destroy();
    let r = small.render(&Scene::default(), &OrbitCamera::default(), (64, 64));
    assert!(r.is_err(), "rendering on a destroyed device must fail");
}

#[test]
fn drawn_into_a_callers_pass_a_frame_is_the_one_encode_draws() {
    use envmap_render::{FrameKind, LayerFormat};
    if headless().is_none() {
        return;
    }
    // As in the viewer: egui's pass, not sRGB, the picture's viewport inside it.
    let format = wgpu::TextureFormat::Rgba8Unorm;
    let size = (320, 200);
    let (origin, target) = ((13, 7), (350, 221));
    let margin = wgpu::Color { r: 1.0, g: 0.0, b: 1.0, a: 1.0 };
    let cases = [
        ("sphere", "builtin:debug", scene(Some(Shape::Sphere), F0::METAL, true), OrbitCamera::default()),
        ("cube", "builtin:sky", scene(Some(Shape::Cube), F0::MODERATE, true), camera(30.0, 20.0, 45.0)),
        ("sky alone", "builtin:debug", scene(None, F0::METAL, true), camera(20.0, 10.0, 90.0)),
    ];
    let pixels = (size.0 * size.1) as f64;
    for layers in [LayerFormat::Target, LayerFormat::Samples, LayerFormat::HalfFloat] {
        let mut gpu = layered_into(layers);
        for (name, spec, scene, cam) in &cases {
            gpu.set_cube(&env(spec)).unwrap();
            let encoded = gpu.render(scene, cam, size).unwrap();
            let kind = gpu.frame_kind();
            assert!(matches!(kind, FrameKind::Layered { .. } | FrameKind::SkyOnly), "{name}: {kind:?}");
            let into = gpu
                .render_into(scene, cam, size, format, (origin, target), margin)
                .unwrap()
                .unwrap_or_else(|| panic!("{name}: a {kind:?} frame is drawn into a pass"));
            assert_eq!(gpu.frame_kind(), kind);
            let inside = |x: u32, y: u32| {
                (origin.0..origin.0 + size.0).contains(&x) && (origin.1..origin.1 + size.1).contains(&y)
            };
            let spilt =
                into.enumerate_pixels().filter(|(x, y, p)| !inside(*x, *y) && p.0 != [255, 0, 255, 255]);
            assert_eq!(spilt.count(), 0, "{name}: {layers:?}: nothing drawn outside the viewport");
            let picture = image::imageops::crop_imm(&into, origin.0, origin.1, size.0, size.1).to_image();
            // The shaders encode sRGB with their own pow, which rounds to the neighbouring
            // code now and then where an sRGB target's encoding does not (measured: the sky
            // alone 6 %, the cube over a half-float layer 15 %, every one by 1); and the sky
            // under a silhouette pixel is mixed in unrounded, not read back from 8 bits.
            let (n, _, max) = differing(&encoded, &picture);
            eprintln!(
                "{name}: {layers:?}: drawn into a pass, {n} pixels differ from encode's, by up to {max}"
            );
            let creased = support::creased(&encoded, &picture);
            assert!(
                (max <= 1 || creased <= support::CREASED_PIXELS) && (n as f64) < 0.25 * pixels,
                "{name}: {layers:?}: {n} pixels by up to {max}, {creased} by more than 1"
            );
        }
        // With no sky to lay the object over, or in one multisampled pass: not drawn so.
        let no_sky = Scene { skybox: false, ..scene(Some(Shape::Sphere), F0::METAL, true) };
        let none = gpu.render_into(&no_sky, &OrbitCamera::default(), size, format, (origin, target), margin);
        assert!(none.unwrap().is_none(), "{layers:?}: no sky");
        gpu.renderer.set_layers(false);
        let one_pass = scene(Some(Shape::Sphere), F0::METAL, true);
        let none =
            gpu.render_into(&one_pass, &OrbitCamera::default(), size, format, (origin, target), margin);
        assert!(none.unwrap().is_none(), "{layers:?}: one pass");
    }
}

#[test]
fn warming_up_makes_each_variant_one_toggle_away_and_changes_no_picture() {
    let Some(mut gpu) = headless() else { return };
    let size = (160, 100);
    gpu.set_cube(&env("builtin:sky")).unwrap();
    gpu.renderer.set_layers(true);
    let base = scene(Some(Shape::Sphere), F0::MODERATE, true);
    let cam = OrbitCamera::default();
    let before = gpu.render(&base, &cam, size).unwrap();
    let made = gpu.warm_up(&base).unwrap();
    // Sky: the 4 other tone mappers and the local probe on, in each of the two passes it
    // is drawn in; object: the 4 other tone mappers, glossy, diffuse IBL, transmission
    // and the local probe each turned on, and the sphere seen from inside (its front faces
    // culled); the sky without its footprint's taps (a resize or zoom that magnifies it),
    // in each pass; and the plain sky of the pass this layered frame did not draw its sky
    // in. The renderer's start makes none: the first frame made the ones it drew with.
    assert_eq!(made, 2 * (4 + 1) + (4 + 5) + 2 + 1, "variants made by the warm-up");
    assert_eq!(gpu.warm_up(&base).unwrap(), 0, "a second warm-up has nothing left to make");
    let count = gpu.renderer.pipeline_count();
    let toggles = [
        Scene { tonemap: ToneMapper::AcesFitted, ..base.clone() },
        Scene { tonemap: ToneMapper::Reinhard, skybox: false, ..base.clone() },
        Scene { object: None, tonemap: ToneMapper::PbrNeutral, ..base.clone() },
        {
            let mut s = base.clone();
            s.material.roughness = 0.4;
            s
        },
        {
            let mut s = base.clone();
            s.material.transmission.weight = 1.0;
            s
        },
        Scene { probe: envmap_core::LocalProbe::room(), ..base.clone() },
    ];
    for (i, s) in toggles.iter().enumerate() {
        for layers in [true, false] {
            gpu.renderer.set_layers(layers);
            gpu.render(s, &cam, size).unwrap();
            assert_eq!(
                gpu.renderer.pipeline_count(),
                count,
                "toggle {i} (layers {layers}) made a new pipeline"
            );
        }
    }
    gpu.renderer.set_layers(true);
    let after = gpu.render(&base, &cam, size).unwrap();
    assert!(before.as_raw() == after.as_raw(), "warming up changed the picture");
    // With the browser's layers, of a format of their own, the object's layer pipelines
    // are warmed too: all 10 object variants where the first frame made none of them. At
    // this size the half-float layer, rounded up to whole steps of 64 pixels, would take
    // too much of the picture, so that frame is one pass; the WebGPU layer is the frame's
    // size, scissored to the sphere's own rectangle, and its first frame made the plain one.
    // With no pipeline made at the start, the plain ones of the passes a first frame does
    // not draw in are the warm-up's too: one more for the one-pass frame (the sky at one
    // sample), two for the layered one (the sky and the object in the multisampled pass).
    for (layers, (layered_first, first)) in BROWSER_LAYERS.into_iter().zip([(true, 9 + 2), (false, 10 + 1)]) {
        let mut browser = layered_into(layers);
        browser.set_cube(&env("builtin:sky")).unwrap();
        let before = browser.render(&base, &cam, size).unwrap();
        let layered = matches!(browser.frame_kind(), envmap_render::FrameKind::Layered { .. });
        assert_eq!(layered, layered_first, "{layers:?}: {:?}", browser.frame_kind());
        assert_eq!(
            browser.warm_up(&base).unwrap(),
            2 * (4 + 1) + (4 + 5) + 2 + first,
            "{layers:?}: variants made by the warm-up"
        );
        let count = browser.renderer.pipeline_count();
        for s in &toggles {
            browser.render(s, &cam, size).unwrap();
            assert_eq!(browser.renderer.pipeline_count(), count, "{layers:?}: a toggle made a new pipeline");
        }
        let after = browser.render(&base, &cam, size).unwrap();
        assert!(before.as_raw() == after.as_raw(), "{layers:?}: warming up changed the picture");
    }
}
