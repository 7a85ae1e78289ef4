//! Image-based lighting on a real adapter (lavapipe in CI): glossy reflections from the
//! GGX-prefiltered chain, the white furnace, diffuse irradiance, exposure and tone
//! mapping, and the environment's rotation, each against the CPU reference or the maths.
//!
//! Without an adapter these tests skip with a note, except under CI, where they fail.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use envmap_testkit::data as testdata;
use envmap_testkit::thresholds::*;
use envmap_testkit::{Agreement, snapshot};
use support::{SetCube, cpu_image, cpu_linear, env, headless};

use envmap_core::color::{linear_to_srgb8, srgb8_to_linear};
use envmap_core::cpu::RenderSettings;
use envmap_core::tonemap::ToneMapper;
use envmap_core::{CubeMap, DirectionalLight, F0, Face, Material, OrbitCamera, Scene, SceneObject, Shape};
use glam::Vec3;

const SIZE: (u32, u32) = (256, 160);

fn metal(shape: Shape, roughness: f32) -> Scene {
    Scene {
        object: Some(SceneObject::new(shape)),
        material: Material { f0: F0::METAL, roughness, ..Material::default() },
        ..Scene::default()
    }
}

fn venice() -> Option<CubeMap> {
    let p = testdata::data("hdri/venice_sunset_1k.hdr")?;
    Some(env(p.to_str().unwrap()))
}

#[test]
fn glossy_metal_snapshots_on_a_real_hdr_panorama() {
    let Some(mut gpu) = headless() else { return };
    let Some(venice) = venice() else { return };
    gpu.set_cube(&venice).unwrap();
    let cam = OrbitCamera::default();
    let mut failures = Vec::new();
    for (name, r) in [("0", 0.0), ("0.25", 0.25), ("0.5", 0.5), ("1", 1.0)] {
        let scene = Scene { tonemap: ToneMapper::AcesFitted, ..metal(Shape::Sphere, r) };
        let img = gpu.render(&scene, &cam, SIZE).unwrap();
        if let Err(e) = snapshot::check(&format!("glossy-venice-sphere-r{name}"), &img, SNAPSHOT) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// AgX beside ACES on a real sunset: its golden, and the CPU reference's picture held
/// to it.
#[test]
fn agx_snapshot_on_a_real_hdr_panorama() {
    let Some(mut gpu) = headless() else { return };
    let Some(venice) = venice() else { return };
    gpu.set_cube(&venice).unwrap();
    let cam = OrbitCamera::default();
    let scene = Scene { tonemap: ToneMapper::AgX, ..metal(Shape::Sphere, 0.25) };
    let img = gpu.render(&scene, &cam, SIZE).unwrap();
    snapshot::check("glossy-venice-sphere-r0.25-agx", &img, SNAPSHOT).unwrap();
    let settings = RenderSettings { width: SIZE.0, height: SIZE.1, samples: 4 };
    let c = cpu_image(&scene, &cam, &venice, &settings, None).unwrap();
    let f = snapshot::flip(&c, &img);
    assert!(f.within(ROUGH_AGREEMENT), "AgX, CPU against GPU: mean {} p99 {}", f.mean, f.p99);
}

/// A uniform environment of radiance 1, HDR so that nothing rounds it.
fn furnace() -> CubeMap {
    CubeMap::from_fn_linear(64, "white furnace", true, |_| Vec3::ONE)
}

/// Pixels of `img` whose whole 3 × 3 neighbourhood differs from the background, so
/// that MSAA edges (a mix of object and background) are left out.
fn interior(img: &image::RgbaImage, background: [u8; 3]) -> Vec<[u8; 3]> {
    let is_bg = |x: u32, y: u32| img.get_pixel(x, y).0[..3] == background;
    let mut out = Vec::new();
    for y in 1..img.height() - 1 {
        for x in 1..img.width() - 1 {
            if (0..9).all(|k| !is_bg(x + k % 3 - 1, y + k / 3 - 1)) {
                let p = img.get_pixel(x, y).0;
                out.push([p[0], p[1], p[2]]);
            }
        }
    }
    out
}

/// In a uniform environment of radiance 1, a white metal (F0 = 1) reflects 1 at every
/// roughness: the prefilter of a constant is that constant (its weights are normalised)
/// and the energy-compensated split sum is exactly 1 at F0 = 1. The GPU must give 255 on
/// every interior pixel (within one 8-bit step, 0.8 % in linear light) and the CPU 1
/// within 1e-3 in linear light, Phong's share (1 − F) being 0.
#[test]
fn white_furnace_metal_reflects_one_at_every_roughness() {
    let Some(mut gpu) = headless() else { return };
    let cube = furnace();
    gpu.set_cube(&cube).unwrap();
    let cam = OrbitCamera::default();
    let bg = Vec3::splat(0.0);
    for shape in [Shape::Sphere, Shape::Cube] {
        for r in [0.0, 0.1, 0.25, 0.5, 0.75, 1.0] {
            let scene = Scene { skybox: false, background: bg, ..metal(shape, r) };
            let img = gpu.render(&scene, &cam, SIZE).unwrap();
            let px = interior(&img, [0, 0, 0]);
            assert!(px.len() > 2000, "{} r {r}: only {} object pixels", shape.name(), px.len());
            let worst = px.iter().flat_map(|p| p.iter()).map(|c| 255 - c).max().unwrap();
            assert!(worst <= 1, "GPU {} r {r}: a pixel is {worst} codes below 255", shape.name());
            let settings = RenderSettings { width: 64, height: 40, samples: 1 };
            let lin = cpu_linear(&scene, &cam, &cube, &settings, None).unwrap();
            let hits: Vec<Vec3> = lin.into_iter().filter(|c| *c != bg).collect();
            assert!(hits.len() > 100);
            let err = hits.iter().map(|c| (*c - Vec3::ONE).abs().max_element()).fold(0.0, f32::max);
            assert!(err < 1e-3, "CPU {} r {r}: off by {err}", shape.name());
        }
    }
}

/// Diffuse IBL in the furnace: with environment mapping and the light off, `L_o` is
/// `base · E(n)/π`, and the irradiance of radiance 1 is π from every side, so the object
/// shows its base colour exactly. A constant-ambient object would show `0.1 · base`.
#[test]
fn diffuse_irradiance_in_the_furnace_is_the_base_colour() {
    let Some(mut gpu) = headless() else { return };
    let cube = furnace();
    gpu.set_cube(&cube).unwrap();
    let base = Vec3::new(0.5, 0.25, 0.8);
    let scene = Scene {
        object: Some(SceneObject::new(Shape::Sphere)),
        material: Material { base_color: base, env_mapping: false, specular: 0.0, ..Material::default() },
        light: DirectionalLight { color: Vec3::ZERO, ..DirectionalLight::default() },
        skybox: false,
        background: Vec3::ZERO,
        diffuse_ibl: true,
        ..Scene::default()
    };
    let img = gpu.render(&scene, &OrbitCamera::default(), SIZE).unwrap();
    let want = linear_to_srgb8(base);
    let px = interior(&img, [0, 0, 0]);
    assert!(px.len() > 2000);
    for p in &px {
        for k in 0..3 {
            assert!(p[k].abs_diff(want[k]) <= 1, "{p:?} vs {want:?}");
        }
    }
    let cpu = cpu_linear(
        &scene,
        &OrbitCamera::default(),
        &cube,
        &RenderSettings { width: 64, height: 40, samples: 1 },
        None,
    )
    .unwrap();
    let centre = cpu[20 * 64 + 32];
    assert!((centre - base).abs().max_element() < 2e-3, "CPU {centre} vs {base}");
}

/// The glossy path at a roughness just above 0 converges to the mirror path: the first
/// prefiltered level is the environment itself and the split-sum Fresnel starts from
/// Schlick's. (At roughness 0 exactly the mirror shader runs; the canonical goldens,
/// unchanged since before roughness existed, hold it to the mirror model.)
#[test]
fn roughness_zero_is_the_mirror_model() {
    let Some(mut gpu) = headless() else { return };
    let Some(venice) = venice() else { return };
    gpu.set_cube(&venice).unwrap();
    let cam = OrbitCamera::default();
    for shape in [Shape::Sphere, Shape::Cube] {
        let mirror = gpu.render(&metal(shape, 0.0), &cam, SIZE).unwrap();
        let almost = gpu.render(&metal(shape, 1e-4), &cam, SIZE).unwrap();
        // Inside the silhouette: there the mirror's derivatives pick coarser mips (see
        // envmap_core::ibl::sample_specular).
        let inner = |img: &image::RgbaImage| {
            image::imageops::crop_imm(img, SIZE.0 / 2 - 20, SIZE.1 / 2 - 20, 40, 40).to_image()
        };
        let f = snapshot::flip(&inner(&mirror), &inner(&almost));
        eprintln!("{} mirror vs roughness 1e-4 inside: mean {:.4} p99 {:.4}", shape.name(), f.mean, f.p99);
        assert!(f.mean < 0.01 && f.p99 < 0.05, "mean {} p99 {}", f.mean, f.p99);
        // And a real roughness is visibly not the mirror.
        let rough = gpu.render(&metal(shape, 0.5), &cam, SIZE).unwrap();
        assert!(snapshot::flip(&inner(&mirror), &inner(&rough)).mean > 0.05);
    }
}

/// The middle of an image of `SIZE`, where the default camera shows the object: what the
/// rough comparisons look at, so that the identical sky around it cannot dilute them.
fn object_region(img: &image::RgbaImage) -> image::RgbaImage {
    image::imageops::crop_imm(img, SIZE.0 / 2 - 48, SIZE.1 / 2 - 48, 96, 96).to_image()
}

fn cpu(scene: &Scene, cam: &OrbitCamera, env: &CubeMap) -> image::RgbaImage {
    cpu_image(scene, cam, env, &RenderSettings { width: SIZE.0, height: SIZE.1, samples: 4 }, None).unwrap()
}

#[test]
fn gpu_agrees_with_the_cpu_reference_on_rough_surfaces() {
    let Some(mut gpu) = headless() else { return };
    let mut envs = vec![("builtin:sky".to_string(), env("builtin:sky"))];
    if let Some(v) = venice() {
        envs.push(("venice".into(), v));
    }
    let cam = OrbitCamera::default();
    let mut agreement = Agreement::new("rough-agreement", ROUGH_AGREEMENT);
    for (label, cube) in &envs {
        gpu.set_cube(cube).unwrap();
        for shape in [Shape::Sphere, Shape::Cube] {
            for r in [0.25, 0.5, 1.0] {
                for (f0_name, f0) in [("metal", F0::METAL), ("moderate", F0::MODERATE)] {
                    let mut scene = metal(shape, r);
                    scene.material.f0 = f0;
                    scene.tonemap = ToneMapper::AcesFitted;
                    // The dielectric-ish case also takes its ambient light from the SH.
                    scene.diffuse_ibl = f0 == F0::MODERATE;
                    let g = object_region(&gpu.render(&scene, &cam, SIZE).unwrap());
                    let c = object_region(&cpu(&scene, &cam, cube));
                    agreement.compare(&format!("{label} {} r {r} {f0_name}", shape.name()), &c, &g);
                }
            }
        }
    }
    agreement.finish();
    // The limit still tells roughnesses apart.
    let (_, cube) = &envs[envs.len() - 1];
    gpu.set_cube(cube).unwrap();
    let g = object_region(&gpu.render(&metal(Shape::Sphere, 0.5), &cam, SIZE).unwrap());
    let c = object_region(&cpu(&metal(Shape::Sphere, 0.25), &cam, cube));
    let f = snapshot::flip(&c, &g);
    eprintln!("roughness 0.5 against 0.25: mean {:.4} p99 {:.4}", f.mean, f.p99);
    assert!(!f.within(ROUGH_AGREEMENT), "a wrong roughness must fail");
}

/// The GPU's prefiltered chain is the CPU's: same GGX sample points, same tangent
/// frames, same source mip per sample. Compared texel by texel on every level of two
/// faces of the built-in sky (8-bit sRGB, so the only differences are the 8-bit
/// rounding of the source mips and of the result, and the two trilinear filters).
#[test]
fn gpu_prefilter_matches_the_cpu_prefilter() {
    let Some(mut gpu) = headless() else { return };
    let cube = env("builtin:sky");
    gpu.set_cube(&cube).unwrap();
    // A mirror scene makes no prefiltered chain; the first rough surface makes it.
    gpu.render(&metal(Shape::Sphere, 0.0), &OrbitCamera::default(), SIZE).unwrap();
    assert!(gpu.renderer.environment().unwrap().prefiltered.is_none(), "a mirror needs no prefilter");
    gpu.render(&metal(Shape::Sphere, 0.5), &OrbitCamera::default(), SIZE).unwrap();
    let e = gpu.renderer.environment().unwrap();
    let p = e.prefiltered.as_ref().expect("made for the rough sphere");
    assert!(p.on_gpu, "Rgba8UnormSrgb is renderable everywhere");
    assert!(p.ms().is_some_and(|ms| ms > 0.0), "the submitted-work callback reported its time");
    assert_eq!(p.levels, 7);
    let chain = envmap_core::ibl::prefilter(&envmap_core::mips::MipChain::build(cube.clone()));
    assert_eq!(chain.len(), 7);
    let (mut report, mut failures) = (Vec::new(), Vec::new());
    for level in 0..p.levels {
        for face in [Face::PosY, Face::PosZ] {
            let (data, n) = support::read_face(&gpu, &p.texture, level, face);
            assert_eq!(n, chain[level as usize].size());
            let row = envmap_render::headless::padded_row_bytes(n) as usize;
            let (mut worst, mut sum, mut count) = (0u8, 0u64, 0u64);
            for y in 0..n {
                for x in 0..n {
                    let want = linear_to_srgb8(chain[level as usize].texel(face, x, y));
                    let i = y as usize * row + x as usize * 4;
                    for k in 0..3 {
                        let d = data[i + k].abs_diff(want[k]);
                        worst = worst.max(d);
                        sum += d as u64;
                        count += 1;
                    }
                }
            }
            let mean = sum as f64 / count as f64;
            report.push(format!("level {level} {face:?}: worst {worst}, mean {mean:.3} codes"));
            if worst > 6 || mean > 1.5 {
                failures.push(format!("level {level} {face:?}: worst {worst}, mean {mean:.3}"));
            }
        }
    }
    eprintln!("{}", report.join("\n"));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The middle of the picture: the per-channel median of its central ninth, which the
/// debug cube's face labels cannot sway.
fn centre_colour(img: &image::RgbaImage) -> [u8; 3] {
    let (w, h) = img.dimensions();
    let mut ch: [Vec<u8>; 3] = Default::default();
    for y in h / 3..2 * h / 3 {
        for x in w / 3..2 * w / 3 {
            for (c, v) in ch.iter_mut().zip(img.get_pixel(x, y).0) {
                c.push(v);
            }
        }
    }
    ch.map(|mut c| {
        c.sort();
        c[c.len() / 2]
    })
}

/// The environment turns about +Y, counter-clockwise seen from above: turned by 90°, the
/// +X face comes round to where −Z was, ahead of the default camera. Both renderers.
#[test]
fn environment_rotation_turns_the_sky_about_up() {
    let Some(mut gpu) = headless() else { return };
    let debug = env("builtin:debug");
    gpu.set_cube(&debug).unwrap();
    let cam = OrbitCamera { fov_y_deg: 60.0, ..OrbitCamera::default() };
    let colours = envmap_core::builtin::DEBUG_COLORS;
    // The default camera looks along world −Z, which is cube face +Z.
    for (deg, face) in [(0.0, Face::PosZ), (90.0, Face::PosX), (-90.0, Face::NegX), (180.0, Face::NegZ)] {
        let scene = Scene { object: None, env_rotation_deg: deg, ..Scene::default() };
        let want = colours[face.layer()];
        for (backend, img) in [
            ("gpu", gpu.render(&scene, &cam, SIZE).unwrap()),
            (
                "cpu",
                cpu_image(&scene, &cam, &debug, &RenderSettings { width: 96, height: 60, samples: 1 }, None)
                    .unwrap(),
            ),
        ] {
            let got = centre_colour(&img);
            let d = (0..3).map(|k| got[k].abs_diff(want[k])).max().unwrap();
            assert!(d <= 3, "{backend}, rotation {deg}°: {got:?}, want face {face:?} {want:?}");
        }
    }
    // The reflection turns with the sky: a mirror sphere's centre shows what is behind
    // the camera, the face opposite the one ahead.
    let s = Scene { env_rotation_deg: 90.0, ..metal(Shape::Sphere, 0.0) };
    let img = gpu.render(&s, &OrbitCamera::default(), (65, 65)).unwrap();
    let c = img.get_pixel(32, 32).0;
    let want = colours[Face::NegX.layer()];
    assert!((0..3).all(|k| c[k].abs_diff(want[k]) < 40), "{c:?} vs {want:?}");
}

/// Exposure scales radiance by 2^EV before the tone mapper; with "none" and EV 0 an LDR
/// environment comes out exactly as it went in (the canonical goldens, made before
/// exposure existed, check the whole picture; this checks the arithmetic).
#[test]
fn exposure_scales_radiance_and_tone_mappers_compress_it() {
    let Some(mut gpu) = headless() else { return };
    let sky = env("builtin:sky");
    gpu.set_cube(&sky).unwrap();
    let cam = OrbitCamera::default();
    let plain = Scene { object: None, ..Scene::default() };
    let base = gpu.render(&plain, &cam, SIZE).unwrap();
    let brighter = gpu.render(&Scene { exposure: 1.0, ..plain.clone() }, &cam, SIZE).unwrap();
    let mut checked = 0;
    for (a, b) in base.pixels().zip(brighter.pixels()) {
        let (la, lb) = (srgb8_to_linear([a.0[0], a.0[1], a.0[2]]), srgb8_to_linear([b.0[0], b.0[1], b.0[2]]));
        for (la, lb) in la.to_array().into_iter().zip(lb.to_array()) {
            // Away from black (rounding) and from white (clipping).
            if (0.05..0.45).contains(&la) {
                assert!((lb / la - 2.0).abs() < 0.06, "{la} became {lb}, not twice as bright");
                checked += 1;
            }
        }
    }
    assert!(checked > 1000, "only {checked} channels in range");
    // Every mapper keeps dark values roughly as they are and pulls bright ones below 1;
    // "none" clips them. At +3 EV the sun's surroundings are far above 1.
    let hot = Scene { exposure: 3.0, ..plain.clone() };
    let clipped = gpu.render(&hot, &cam, SIZE).unwrap();
    let white = |img: &image::RgbaImage| img.pixels().filter(|p| p.0[..3] == [255, 255, 255]).count();
    // The comparison means something only if "none" does clip a good part of the picture.
    let pixels = (SIZE.0 * SIZE.1) as usize;
    assert!(white(&clipped) * 20 > pixels, "+3 EV should clip over 5 % of the picture: {}", white(&clipped));
    for mapper in [ToneMapper::AcesFitted, ToneMapper::PbrNeutral, ToneMapper::Reinhard, ToneMapper::AgX] {
        let mapped = gpu.render(&Scene { tonemap: mapper, ..hot.clone() }, &cam, SIZE).unwrap();
        assert!(
            white(&mapped) * 4 < white(&clipped),
            "{}: {} white pixels against {} clipped",
            mapper.name(),
            white(&mapped),
            white(&clipped)
        );
        // And the CPU maps the same way.
        let c = cpu(&Scene { tonemap: mapper, ..hot.clone() }, &cam, &sky);
        let f = snapshot::flip(&c, &mapped);
        assert!(f.within(ROUGH_AGREEMENT), "{}: mean {} p99 {}", mapper.name(), f.mean, f.p99);
    }
}

/// The hardening issue's row: a texel of 1e6 in an OpenEXR file (past half float's
/// 65504, the GPU's upload format) lit a glossy sphere differently on the two renderers:
/// its centre 210 on the GPU against 249 on the CPU. The loader now holds every texel to
/// what half floats keep, with a note, so that both draw the same light.
#[test]
fn texels_past_half_float_light_both_renderers_alike() {
    let Some(mut gpu) = headless() else { return };
    // A dim sky with a small, very bright sun behind the camera, in an EXR cross.
    let sun = Vec3::new(0.3, 0.4, 1.0).normalize();
    let cube = CubeMap::from_fn_linear(32, "sun", true, |d| {
        if d.normalize().dot(sun) > 0.995 { Vec3::splat(1e6) } else { Vec3::new(0.2, 0.3, 0.5) }
    });
    let cross = cube.to_layout_image(envmap_core::Layout::HorizontalCross).unwrap();
    let mut exr = Vec::new();
    image::DynamicImage::ImageRgba32F(cross.to_rgba32f())
        .write_to(&mut std::io::Cursor::new(&mut exr), image::ImageFormat::OpenExr)
        .unwrap();
    let files = [("sun.exr".to_string(), exr)];
    let loaded = envmap_core::load::load_files(&files, &envmap_core::LoadOptions::default()).unwrap();
    assert!(
        loaded.notes.iter().any(|n| n.contains("sun.exr") && n.contains("out of range")),
        "{:?}",
        loaded.notes
    );
    let mut brightest = 0.0f32;
    for face in Face::ALL {
        brightest =
            brightest.max(loaded.cube.face_linear_f32(face).unwrap().iter().copied().fold(0.0, f32::max));
    }
    assert_eq!(brightest, 65504.0, "held to half float's largest");
    let cube = loaded.cube;
    gpu.set_cube(&cube).unwrap();
    let cam = OrbitCamera::default();
    let settings = RenderSettings { width: SIZE.0, height: SIZE.1, samples: 4 };
    for roughness in [0.3, 0.6] {
        let scene =
            Scene { exposure: -12.0, tonemap: ToneMapper::AcesFitted, ..metal(Shape::Sphere, roughness) };
        let on_gpu = gpu.render(&scene, &cam, SIZE).unwrap();
        let on_cpu = cpu_image(&scene, &cam, &cube, &settings, None).unwrap();
        let centre = |img: &image::RgbaImage| img.get_pixel(SIZE.0 / 2, SIZE.1 / 2).0;
        let (g, c) = (centre(&on_gpu), centre(&on_cpu));
        assert!(
            (0..3).all(|k| g[k].abs_diff(c[k]) <= 4),
            "roughness {roughness}: centre {g:?} on the GPU, {c:?} on the CPU"
        );
        let (_, far, max) = support::differing(&on_gpu, &on_cpu);
        let n = (SIZE.0 * SIZE.1) as usize;
        assert!(
            far * 200 <= n,
            "roughness {roughness}: {far} of {n} pixels differ by more than 4 (at most {max})"
        );
    }
}
