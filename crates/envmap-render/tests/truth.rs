//! envmap against a physically based path tracer that shares none of its code or its
//! approximations: Mitsuba 3's references in `tests/data/truth` (made by
//! `scripts/mitsuba-references.py` from the very scene files read here).
//!
//! Each scene is drawn as a user sees it, at one picture's resolution (the GPU at 4x MSAA,
//! the CPU reference at its four samples) and by envmap's own ray tracer, and each is held
//! to the reference under a named limit: the mean difference in 8-bit sRGB codes over the
//! pixels an object covers wholly (the skybox scenes: every pixel). A scene file that no
//! longer matches the hash its reference was made from fails the test: its reference is
//! stale. On a failure the pictures are kept as montages (envmap | reference | difference
//! x4) under `target/snapshots/` (every one with `ENVMAP_TRUTH_MONTAGES=1`). The table of every case is printed, and docs/accuracy.md
//! gives it.
//!
//! Without an adapter the GPU's rows skip with a note, except under CI, where they fail.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use support::{SetCube, headless};

use envmap_core::camera::RayGen;
use envmap_core::cpu::RenderSettings;
use envmap_core::scene_file::{self, SceneFile};
use envmap_core::trace::{self, Surroundings, TraceSettings};
use envmap_core::{CubeMap, Face, OrbitCamera, Scene, Shape};
use envmap_render::Step;
use envmap_testkit::data as testdata;
use glam::{Vec2, Vec3};
use std::path::{Path, PathBuf};

/// A reference, read with what it was made from.
struct Reference {
    name: String,
    file: SceneFile,
    camera: OrbitCamera,
    size: (u32, u32),
    /// Linear radiance, row-major from the top.
    radiance: Vec<Vec3>,
    /// A rough metal's single-scattering directional albedo, per pixel (a white world).
    albedo: Option<Vec<Vec3>>,
    /// The reference's own noise, in codes.
    noise: f32,
}

/// The 64-bit FNV-1a hash the script wrote beside each reference.
fn fnv1a64(data: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in data {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn read_exr(path: &Path) -> (Vec<Vec3>, (u32, u32)) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).into_rgb32f();
    let size = img.dimensions();
    (img.pixels().map(|p| Vec3::new(p[0], p[1], p[2])).collect(), size)
}

fn references(dir: &Path) -> Vec<Reference> {
    let mut out = Vec::new();
    let mut jsons: Vec<PathBuf> = testdata::files_under(dir)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    jsons.sort();
    assert!(!jsons.is_empty(), "no reference under {}", dir.display());
    for json in jsons {
        let meta: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let name = json.file_stem().unwrap().to_string_lossy().to_string();
        let scene_path = dir.join(meta["scene"].as_str().unwrap());
        let bytes = std::fs::read(&scene_path).unwrap();
        assert_eq!(
            fnv1a64(&bytes),
            meta["scene_fnv1a64"].as_str().unwrap(),
            "{}: the scene file changed since its reference was made; run scripts/mitsuba-references.py {name}",
            scene_path.display()
        );
        let file = scene_file::load(&scene_path).unwrap();
        let camera = file.camera.unwrap_or_default();
        let (radiance, size) = read_exr(&dir.join(format!("{name}.exr")));
        let want = [meta["size"][0].as_u64().unwrap() as u32, meta["size"][1].as_u64().unwrap() as u32];
        assert_eq!([size.0, size.1], want, "{name}: the EXR's size");
        let albedo = meta.get("albedo").map(|_| read_exr(&dir.join(format!("{name}-albedo.exr"))).0);
        let noise = meta["noise_codes"].as_f64().unwrap() as f32;
        out.push(Reference { name, file, camera, size, radiance, albedo, noise });
    }
    out
}

/// An 8-bit sRGB code of linear radiance, unrounded.
fn code(v: f32) -> f32 {
    255.0 * envmap_core::color::linear_to_srgb(v.clamp(0.0, 1.0))
}

/// Which object (0: the main one) and which of its faces (for a cube) each pixel shows,
/// where every one of its 4 x 4 samples meets that same face; `None` elsewhere.
fn coverage(scene: &Scene, camera: &OrbitCamera, size: (u32, u32)) -> Vec<Option<(usize, usize)>> {
    let rays = RayGen::new(camera, size.0, size.1);
    let objects: Vec<_> = scene.objects().map(|(o, _)| (o, o.prepare())).collect();
    let mut out = Vec::with_capacity((size.0 * size.1) as usize);
    for y in 0..size.1 {
        for x in 0..size.0 {
            let mut seen = None;
            let mut whole = true;
            for j in 0..4 {
                for i in 0..4 {
                    let p = Vec2::new(x as f32 + (i as f32 + 0.5) / 4.0, y as f32 + (j as f32 + 0.5) / 4.0);
                    let d = rays.dir(rays.ndc(p));
                    let mut best: Option<(f32, usize, usize)> = None;
                    for (k, (o, prepared)) in objects.iter().enumerate() {
                        let Some((t, n)) = prepared.as_ref().and_then(|p| p.intersect(rays.eye, d)) else {
                            continue;
                        };
                        if best.is_none_or(|b| t < b.0) {
                            let face = if o.shape == Shape::Cube {
                                let local = o.transform.rotation.inverse() * n;
                                Face::ALL.iter().position(|f| f.axis().dot(local) > 0.9).unwrap_or(0)
                            } else {
                                0
                            };
                            best = Some((t, k, face));
                        }
                    }
                    let here = best.map(|(_, k, f)| (k, f));
                    if here.is_none() || (seen.is_some() && seen != here) {
                        whole = false;
                    }
                    seen = seen.or(here);
                }
            }
            out.push(if whole { seen } else { None });
        }
    }
    out
}

/// Mean |envmap − reference| in codes over the pixels `pick` chooses, and how many.
fn mean_codes(img: &image::RgbaImage, reference: &[Vec3], pick: impl Fn(usize) -> bool) -> (f32, usize) {
    let (mut sum, mut n) = (0.0, 0usize);
    for (i, (p, r)) in img.pixels().zip(reference).enumerate() {
        if pick(i) {
            for c in 0..3 {
                sum += (p[c] as f32 - code(r[c])).abs();
            }
            n += 1;
        }
    }
    (if n > 0 { sum / (3 * n) as f32 } else { 0.0 }, n)
}

/// `ENVMAP_TRUTH_MONTAGES=1` keeps every montage, not only the failures'.
fn keep_all() -> bool {
    std::env::var("ENVMAP_TRUTH_MONTAGES").is_ok_and(|v| v == "1")
}

/// envmap | reference | difference (x4), for a person to look at.
fn montage(name: &str, img: &image::RgbaImage, reference: &[Vec3]) -> PathBuf {
    let (w, h) = img.dimensions();
    let mut out = image::RgbImage::new(3 * w, h);
    for (i, (p, r)) in img.pixels().zip(reference).enumerate() {
        let (x, y) = (i as u32 % w, i as u32 / w);
        let rc = [code(r.x), code(r.y), code(r.z)];
        out.put_pixel(x, y, image::Rgb([p[0], p[1], p[2]]));
        out.put_pixel(w + x, y, image::Rgb(rc.map(|c| c.round() as u8)));
        let d = (0..3).map(|c| ((p[c] as f32 - rc[c]).abs() * 4.0).min(255.0) as u8).collect::<Vec<_>>();
        out.put_pixel(2 * w + x, y, image::Rgb([d[0], d[1], d[2]]));
    }
    let dir = envmap_testkit::snapshot::failure_dir();
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("truth-{name}.png"));
    out.save(&path).unwrap();
    path
}

/// The limit a renderer's picture of `name` is held to, in codes over its main object (the
/// skybox scenes: the picture; cubes: their worst face); `who` names the renderer, for
/// objects that reflect each other the method ("gpu exact"), and the GPU's DeviceLod step
/// ("gpu device-lod": lavapipe's own path, one tap on an object's round footprints). The
/// targets where they are met; elsewhere today's value and a margin, so that a change for
/// the worse shows, with the target in a comment (docs/accuracy.md says what is left).
fn limit(name: &str, who: &str) -> f32 {
    let exact = who.contains("exact");
    let gpu = who.starts_with("gpu");
    let device = who.ends_with("device-lod");
    // The CPU reference and the GPU's plain path; the DeviceLod step.
    let pick = |plain: f32, device_limit: f32| if device { device_limit } else { plain };
    match name {
        // Target 1.5: the GPU's sky looking up measures 1.51.
        n if n.starts_with("skybox") => {
            if gpu {
                1.6
            } else {
                1.5
            }
        }
        // Target 4; the DeviceLod step measures 4.74.
        "mirror-sphere" => pick(4.0, 5.0),
        // Target 3.5; the DeviceLod step measures up to 3.02.
        "glass-sphere" | "water-sphere" | "diamond-sphere" => 3.5,
        // Target 3 for the glass cube's worst face: the GPU's water cube measures 3.02, the
        // DeviceLod step 2.7 to 4.1.
        "glass-cube" | "water-cube" | "diamond-cube" | "tinted-glass-cube" => {
            pick(if gpu { 3.25 } else { 3.0 }, 4.5)
        }
        "mirror-cube" => pick(2.0, 3.0),
        "mirror-cube-and-sphere" => pick(1.5, 2.5),
        // A mirror reflecting a mirror neighbour, target 6: the exact reflections meet it
        // (3.1 CPU, 3.9 GPU; 6.4 under DeviceLod); the captured cube map does not (5.9 CPU,
        // 6.4 GPU, 8.6 under DeviceLod).
        "two-mirrors" => match exact {
            true => pick(6.0, 7.0),
            false => pick(7.0, 9.0),
        },
        "three-mirrors" => match exact {
            true => pick(4.5, 7.0),
            false => pick(5.0, 7.5),
        },
        "rough-metal-r0.1" => 4.0,
        // The target is 4: not met at 0.3 (4.4) and 0.6 (5.3).
        "rough-metal-r0.3" => 5.0,
        "rough-metal-r0.6" => 6.0,
        // Far from the truth, and known: a rough dielectric's transmission reads the
        // reflection's prefiltered lobe, and a thin shell's back wall is not crossed.
        "rough-glass-r0.1" => 12.0,
        "rough-glass-r0.3" => 10.0,
        "rough-glass-r0.6" => 25.0,
        "bubble" => 9.5,
        other => panic!("{other}: a reference with no limit; give it one here"),
    }
}

/// The tracer's samples a pixel side: a pixel on a mirror sphere's rim or between two
/// mirrors sweeps much of the sky, and 4 x 4 samples left 1 to 3 codes of aliasing there.
const TRACER_SAMPLES: u32 = 8;

#[test]
fn envmap_matches_the_path_traced_references() {
    let Some(dir) = testdata::data("truth") else { return };
    let refs = references(&dir);
    let mut gpu = headless();
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for r in &refs {
        let scene = &r.file.scene;
        let spec = r.file.environment.clone().unwrap_or_else(|| "builtin:sky".into());
        let cube = support::env(&spec);
        let (w, h) = r.size;
        let covered = coverage(scene, &r.camera, r.size);
        let sky_only = scene.object.is_none();
        // Over the main object; a cube, also each face, the worst one counting.
        let faces: Vec<usize> =
            if scene.object.is_some_and(|o| o.shape == Shape::Cube) { (0..6).collect() } else { vec![0] };
        // A rough metal: the reference divided by its single-scattering albedo, since envmap
        // compensates the energy a single-scattering path tracer loses.
        let reference: Vec<Vec3> = match &r.albedo {
            Some(a) => r.radiance.iter().zip(a).map(|(l, e)| if e.x > 1e-3 { *l / *e } else { *l }).collect(),
            None => r.radiance.clone(),
        };
        let measure = |img: &image::RgbaImage| -> (f32, f32) {
            if sky_only {
                let (m, _) = mean_codes(img, &reference, |_| true);
                return (m, m);
            }
            let (all, _) = mean_codes(img, &reference, |i| covered[i].is_some_and(|(k, _)| k == 0));
            let worst = faces
                .iter()
                .filter_map(|&f| {
                    let (m, n) = mean_codes(img, &reference, |i| covered[i] == Some((0, f)));
                    (n >= 50).then_some(m)
                })
                .fold(0.0f32, f32::max);
            (all, worst)
        };
        let mut row = format!("{:<24} noise {:>4.2}", r.name, r.noise);
        let settings = RenderSettings { width: w, height: h, samples: 4 };
        // Objects that reflect each other: by the scene's own method (the dynamic cube
        // map) and traced exactly among them.
        let mut scenes = vec![("", scene.clone())];
        if scene.dynamic.on {
            let mut exact = scene.clone();
            exact.dynamic.method = envmap_core::DynamicMethod::Exact;
            scenes.push((" exact", exact));
        }
        let mut pictures = Vec::new();
        for (how, s) in &scenes {
            let cpu = support::cpu_image(s, &r.camera, &cube, &settings, None).unwrap();
            pictures.push((format!("cpu{how}"), cpu));
            if let Some(g) = gpu.as_mut() {
                g.set_cube(&cube).unwrap();
                // Every lookup at its exact level, as on a hardware GPU; then, where the
                // adapter is a software rasterizer, with its own level for one tap.
                let steps = g.renderer.steps();
                g.renderer.set_steps(steps.without(Step::DeviceLod));
                pictures.push((format!("gpu{how}"), g.render(s, &r.camera, r.size).unwrap()));
                g.renderer.set_steps(steps);
                let own = g.render(s, &r.camera, r.size).unwrap();
                if g.frame_plan().ran(Step::DeviceLod) {
                    pictures.push((format!("gpu{how} device-lod"), own));
                }
            }
        }
        let traced =
            trace::check_scene(scene, Surroundings::Distant { cube: &cube, to_env: scene.env_matrix() })
                .ok()
                .map(|()| {
                    let settings = TraceSettings { width: w, height: h, samples_per_side: TRACER_SAMPLES };
                    let world = Surroundings::Distant { cube: &cube, to_env: scene.env_matrix() };
                    trace::render(scene, &r.camera, world, &settings).unwrap()
                });
        for (who, img) in &pictures {
            let (mean, worst) = measure(img);
            row += &format!("  {who} {mean:>5.2}");
            if faces.len() > 1 {
                row += &format!(" (worst face {worst:.2})");
            }
            let held = if faces.len() > 1 { worst } else { mean };
            let tag = format!("{}-{}", r.name, who.replace(' ', "-"));
            if keep_all() {
                montage(&tag, img, &reference);
            }
            if held > limit(&r.name, who) {
                let m = montage(&tag, img, &reference);
                failures.push(format!(
                    "{} ({who}): {held:.2} codes, over {}; {}",
                    r.name,
                    limit(&r.name, who),
                    m.display()
                ));
            }
        }
        match &traced {
            Some(img) => {
                let (mean, _) = measure(img);
                row += &format!("  tracer {mean:>5.2}");
                if mean > r.noise + 1.0 {
                    let m = montage(&format!("{}-tracer", r.name), img, &reference);
                    failures.push(format!(
                        "{} (tracer): {mean:.2} codes, over the reference's noise {:.2} + 1; {}",
                        r.name,
                        r.noise,
                        m.display()
                    ));
                }
            }
            None => row += "  tracer -",
        }
        rows.push(row);
    }
    eprintln!("mean |envmap - Mitsuba| in sRGB codes, over the main object\n{}", rows.join("\n"));
    assert!(failures.is_empty(), "envmap is far from the path-traced truth:\n{}", failures.join("\n"));
}

/// The calibration itself: with the lookups supersampled (4 x 4 a pixel, each at its own
/// footprint), the skybox alone is the reference's to within a code and the reference's
/// own noise (measured 0.78-1.14, noise 0.2-0.45), so camera, panorama and convention
/// match and what the test above measures is envmap's own filtering. A camera turned by
/// half a degree is measurably further, a quarter turn of the environment far off.
#[test]
fn the_references_are_calibrated_by_the_skybox_alone() {
    let Some(dir) = testdata::data("truth") else { return };
    for r in references(&dir).iter().filter(|r| r.name.starts_with("skybox")) {
        let cube: CubeMap = support::env(r.file.environment.as_deref().unwrap());
        let env = support::cpu_env(&cube, &r.file.scene);
        let settings = RenderSettings { width: r.size.0, height: r.size.1, samples: 1 };
        let img =
            envmap_core::cpu::render_supersampled(&r.file.scene, &r.camera, &env, &settings, 4).unwrap();
        let (m, _) = mean_codes(&img, &r.radiance, |_| true);
        eprintln!("{}: supersampled {m:.2} codes from the reference", r.name);
        assert!(m <= 1.0 + r.noise, "{}: {m:.2} codes: camera or panorama do not match Mitsuba's", r.name);
        let nudged = OrbitCamera { yaw_deg: r.camera.yaw_deg + 0.5, ..r.camera };
        let img = envmap_core::cpu::render_supersampled(&r.file.scene, &nudged, &env, &settings, 4).unwrap();
        let (m_nudged, _) = mean_codes(&img, &r.radiance, |_| true);
        assert!(m_nudged > m + 0.5, "{}: half a degree off, {m_nudged:.2} codes against {m:.2}", r.name);
        // Turned a quarter turn, it is far off: the test can tell a wrong convention.
        let turned = Scene { env_rotation_deg: 90.0, ..r.file.scene.clone() };
        let img = envmap_core::cpu::render_supersampled(&turned, &r.camera, &env, &settings, 4).unwrap();
        let (m, _) = mean_codes(&img, &r.radiance, |_| true);
        assert!(m > 10.0, "{}: turned 90 degrees, still {m:.2} codes", r.name);
    }
}
