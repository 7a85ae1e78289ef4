//! The `envmap` binary, run as a user would: files written, exit codes, messages.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_testkit::data as testdata;
use envmap_testkit::snapshot;
use envmap_testkit::thresholds::{AGREEMENT, GL_AGREEMENT};

mod support;
use support::{envmap, no_gpu_here, render, stderr};

use std::process::Command;

#[test]
fn default_render_writes_a_png_of_the_right_size_and_content() {
    let tmp = tempfile::tempdir().unwrap();
    let (o, out) = render(tmp.path(), "default.png", &["--size", "160x90", "--backend", "cpu"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).unwrap().into_rgb8();
    assert_eq!(img.dimensions(), (160, 90));
    // The centre is the red Phong sphere; the top row is blue sky; the bottom is ground.
    let c = img.get_pixel(80, 45).0;
    assert!(c[0] > c[1] + 60 && c[0] > c[2] + 60, "centre should be the red sphere: {c:?}");
    let sky = img.get_pixel(5, 2).0;
    assert!(sky[2] > sky[0] && sky[2] > 150, "top should be sky: {sky:?}");
    let ground = img.get_pixel(5, 88).0;
    assert!(ground[2] < 200 && ground[0] > 50, "bottom should be ground: {ground:?}");
    assert!(stderr(&o).contains("wrote"), "{}", stderr(&o));
}

#[test]
fn options_change_the_picture() {
    let tmp = tempfile::tempdir().unwrap();
    let size = ["--size", "64x64"];
    let pixel = |name: &str, extra: &[&str]| {
        let mut a = size.to_vec();
        a.extend_from_slice(&["--backend", "cpu"]);
        a.extend_from_slice(extra);
        let (o, out) = render(tmp.path(), name, &a);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        image::open(out).unwrap().into_rgb8().get_pixel(32, 32).0
    };
    let metal = pixel("metal.png", &["--f0", "metal"]);
    let dielectric = pixel("dielectric.png", &["--f0", "dielectric"]);
    let off = pixel("off.png", &["--f0", "metal", "--no-envmap"]);
    let green = pixel("green.png", &["--f0", "0.04", "--base-color", "0.1,0.8,0.1"]);
    let none = pixel("none.png", &["--object", "none"]);
    assert_ne!(metal, dielectric);
    assert!(dielectric[0] > dielectric[2], "dielectric shows the red base colour: {dielectric:?}");
    assert!(metal[2] >= metal[0], "metal shows the environment, not red: {metal:?}");
    assert!(off[0] > off[2] + 40, "no envmap: the red Phong colour only: {off:?}");
    assert!(green[1] > green[0], "{green:?}");
    assert_ne!(none, dielectric);
    let (o, out) =
        render(tmp.path(), "noskybox.png", &["--size", "64x64", "--no-skybox", "--object", "none"]);
    assert!(o.status.success());
    let corner = image::open(out).unwrap().into_rgb8().get_pixel(0, 0).0;
    assert!(corner.iter().all(|&v| v < 40), "background without skybox: {corner:?}");
}

#[test]
fn never_overwrites_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("mine.png");
    std::fs::write(&out, b"precious").unwrap();
    let o = envmap(&["render", "--size", "8x8", "--backend", "cpu", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("already exists") && stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    let o =
        envmap(&["render", "--size", "8x8", "--backend", "cpu", "--out", out.to_str().unwrap(), "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(image::open(&out).unwrap().width(), 8);
    // No temporary files are left behind.
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 1, "{left:?}");
}

#[test]
fn usage_errors_exit_2_with_a_message() {
    for (args, needle) in [
        (vec!["render", "--out", "x.png", "--f0", "1.5"], "F0 must be a number in [0, 1]"),
        (vec!["render", "--out", "x.png", "--f0", "NaN"], "F0"),
        (vec!["render", "--out", "x.png", "--size", "0x10"], "between 1 and"),
        (vec!["render", "--out", "x.png", "--object", "teapot"], "teapot"),
        (vec!["render", "--out", "x.png", "--shininess", "nan"], "finite"),
        (vec!["render", "--out", "x.png", "--light-dir", "0,0,0"], "non-zero"),
        (vec!["render", "--out", "x.png", "--pitch", "95"], "outside"),
        (vec!["render", "--out", "x.png", "--backend", "quantum"], "quantum"),
        (vec!["render", "--out", "x.png", "--roughness", "1.5"], "outside [0, 1]"),
        (vec!["render", "--out", "x.png", "--roughness", "NaN"], "roughness"),
        (vec!["render", "--out", "x.png", "--exposure", "40"], "outside [-20, 20]"),
        (vec!["render", "--out", "x.png", "--tonemap", "filmic"], "use none, aces, neutral, reinhard or agx"),
        (vec!["render", "--out", "x.png", "--env-rotation", "inf"], "finite"),
        (vec!["render", "--out", "x.png", "--ior", "0.5"], "outside [1, 4]"),
        (vec!["render", "--out", "x.png", "--ior", "glas"], "--ior"),
        (vec!["render", "--out", "x.png", "--material", "jelly"], "plastic, metal, glass, water or diamond"),
        (vec!["render", "--out", "x.png", "--transmission", "2"], "outside [0, 1]"),
        (vec!["render", "--out", "x.png", "--attenuation", "0.5,0.5,0.5"], "R,G,B@DIST"),
        (vec!["render", "--out", "x.png", "--attenuation", "0,0.5,0.5@1"], "from 1e-6 to 1"),
        (vec!["render", "--out", "x.png", "--attenuation", "0.5,0.5,0.5@-1"], "distance"),
        (vec!["render", "--out", "x.png", "--dispersion", "NaN"], "--dispersion"),
        (vec!["render"], "--out"),
        (vec!["paint"], "paint"),
    ] {
        let o = envmap(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn bad_files_exit_1_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("broken.png");
    std::fs::write(&bad, b"\x89PNG\r\n\x1a\nnot really").unwrap();
    let out = tmp.path().join("o.png");
    let cases: Vec<(String, &str)> = vec![
        (bad.display().to_string(), "broken.png: cannot decode image"),
        (tmp.path().join("missing.hdr").display().to_string(), "missing.hdr: no such file or folder"),
        (tmp.path().display().to_string(), "no cube faces found"),
        ("builtin:nothing".to_string(), "unknown built-in environment"),
    ];
    for (env, needle) in cases {
        let o = envmap(&["render", "--env", &env, "--size", "8x8", "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "{env}: {}", stderr(&o));
        let err = stderr(&o);
        let last = err.lines().last().unwrap_or_default();
        assert!(last.starts_with("error: ") && last.contains(needle), "{env}: {err}");
        assert!(!out.exists(), "no output on failure");
    }
    let o = envmap(&["render", "--out", tmp.path().join("x.jpg").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("must be a .png"), "{}", stderr(&o));
    let o = envmap(&["render", "--out", tmp.path().join("no/such/dir.png").to_str().unwrap()]);
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
}

#[test]
fn real_environments_render() {
    let Some(data) = testdata::data_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    for (i, env) in
        ["cubemaps/Creek", "cubemaps/single-image/Ryfjallet_cubemap.png", "hdri/royal_esplanade_1k.hdr"]
            .iter()
            .enumerate()
    {
        let path = data.join(env);
        let (o, out) = render(
            tmp.path(),
            &format!("{i}.png"),
            &["--env", path.to_str().unwrap(), "--size", "48x32", "--backend", "cpu"],
        );
        assert!(o.status.success(), "{env}: {}", stderr(&o));
        assert_eq!(image::open(out).unwrap().width(), 48);
    }
}

#[test]
fn hdr_options_change_the_picture() {
    let tmp = tempfile::tempdir().unwrap();
    let pixels = |name: &str, extra: &[&str]| {
        let mut a = vec!["--size", "64x64", "--backend", "cpu", "--f0", "metal"];
        a.extend_from_slice(extra);
        let (o, out) = render(tmp.path(), name, &a);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        image::open(out).unwrap().into_rgb8()
    };
    let plain = pixels("plain.png", &[]);
    // Spelling out the defaults changes nothing.
    let same = pixels(
        "same.png",
        &["--roughness", "0", "--exposure", "0", "--tonemap", "none", "--env-rotation", "0"],
    );
    assert_eq!(plain, same);
    let differs = |name: &str, extra: &[&str]| {
        let img = pixels(name, extra);
        let changed = img.pixels().zip(plain.pixels()).filter(|(a, b)| a != b).count();
        assert!(changed > 200, "{extra:?} changed only {changed} pixels");
        img
    };
    // A rough metal is smoother: over the sphere, neighbouring pixels differ less than
    // on the mirror, which shows the ground's grid and the horizon sharply.
    let rough = differs("rough.png", &["--roughness", "0.6"]);
    let variation = |img: &image::RgbImage| -> u32 {
        let mut sum = 0;
        for y in 18..46 {
            for x in 18..46 {
                let (p, r, d) = (img.get_pixel(x, y).0, img.get_pixel(x + 1, y).0, img.get_pixel(x, y + 1).0);
                sum += (0..3).map(|k| (p[k].abs_diff(r[k]) + p[k].abs_diff(d[k])) as u32).sum::<u32>();
            }
        }
        sum
    };
    assert!(variation(&rough) * 2 < variation(&plain), "{} vs {}", variation(&rough), variation(&plain));
    let dark = differs("dark.png", &["--exposure", "-2"]);
    let luma =
        |img: &image::RgbImage| img.pixels().map(|p| p.0.iter().map(|&c| c as u32).sum::<u32>()).sum::<u32>();
    assert!(luma(&dark) < luma(&plain) * 3 / 4);
    differs("aces.png", &["--tonemap", "aces"]);
    differs("turned.png", &["--env-rotation", "120"]);
    let (o, _) = render(
        tmp.path(),
        "ibl.png",
        &["--size", "64x64", "--backend", "cpu", "--diffuse-ibl", "--no-envmap"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn bench_measures_the_prefilter() {
    let o = envmap(&[
        "bench",
        "--prefilter",
        "--frames",
        "2",
        "--warmup",
        "0",
        "--backend",
        "cpu",
        "--env",
        "builtin:debug",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("prefilter time: median") && text.contains("7 levels from 256²"), "{text}");
    let o = envmap(&["bench", "--prefilter", "--frames", "2", "--warmup", "1", "--env", "builtin:debug"]);
    if no_gpu_here(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("prefilter: gpu on ") && text.contains("prefilter time: median"), "{text}");
}

#[test]
fn bench_reports_median_and_p95() {
    let o = envmap(&["bench", "--size", "32x32", "--frames", "5", "--warmup", "1", "--backend", "cpu"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("median") && text.contains("p95") && text.contains("fps"), "{text}");
}

#[test]
fn gpu_and_cpu_backends_give_the_same_picture() {
    let tmp = tempfile::tempdir().unwrap();
    for scene in [
        &["--f0", "metal"][..],
        &["--object", "cube", "--f0", "dielectric", "--yaw", "-60"],
        &["--no-envmap"],
    ] {
        let mut args = vec!["--size", "192x128"];
        args.extend_from_slice(scene);
        let mut gpu_args = args.clone();
        gpu_args.extend_from_slice(&["--backend", "gpu"]);
        let (o, gpu) = render(tmp.path(), "gpu.png", &gpu_args);
        if no_gpu_here(&o) {
            return;
        }
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains("GPU: "), "names the adapter: {}", stderr(&o));
        let mut cpu_args = args.clone();
        cpu_args.extend_from_slice(&["--backend", "cpu"]);
        let (o, cpu) = render(tmp.path(), "cpu.png", &cpu_args);
        assert!(o.status.success(), "{}", stderr(&o));
        let (g, c) = (image::open(&gpu).unwrap().into_rgba8(), image::open(&cpu).unwrap().into_rgba8());
        let f = snapshot::flip(&c, &g);
        // The same limits as the renderer's own agreement test.
        assert!(f.within(AGREEMENT), "{scene:?}: mean {:.4} p99 {:.4}", f.mean, f.p99);
        std::fs::remove_file(gpu).unwrap();
        std::fs::remove_file(cpu).unwrap();
    }
}

#[cfg(target_os = "linux")]
#[test]
fn no_adapter_is_a_clear_error() {
    // Linux has no Metal: asking for it leaves wgpu without an adapter.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x.png");
    let o = Command::new(env!("CARGO_BIN_EXE_envmap"))
        .args(["render", "--size", "8x8", "--out", out.to_str().unwrap()])
        .env("WGPU_BACKEND", "metal")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("error: no GPU adapter found: install mesa-vulkan-drivers, or use --backend cpu"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}

#[test]
fn gpu_bench_names_the_adapter() {
    let o = envmap(&["bench", "--size", "64x64", "--frames", "3", "--warmup", "1", "--backend", "gpu"]);
    if no_gpu_here(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("gpu on ") && text.contains("readback not included") && text.contains("median"),
        "{text}"
    );
}

#[cfg(target_os = "linux")]
#[test]
fn gl_backend_renders_the_same_picture() {
    // The GLES path is the one closest to WebGL2. Mesa's llvmpipe GL picks slightly
    // different mip levels from lavapipe's Vulkan (sharper reflections near the sphere's
    // rim), so the limit on the 99th percentile is looser here; the mean is not.
    let tmp = tempfile::tempdir().unwrap();
    let run = |backend: &str, gl: bool| {
        let out = tmp.path().join(format!("{backend}-{gl}.png"));
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_envmap"));
        cmd.args([
            "render",
            "--size",
            "192x128",
            "--f0",
            "metal",
            "--backend",
            backend,
            "--out",
            out.to_str().unwrap(),
        ]);
        if gl {
            cmd.env("WGPU_BACKEND", "gl");
        }
        (cmd.output().unwrap(), out)
    };
    let (o, gl) = run("gpu", true);
    if no_gpu_here(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("(Gl, "), "ran on GL: {}", stderr(&o));
    let (o, cpu) = run("cpu", false);
    assert!(o.status.success(), "{}", stderr(&o));
    let f = snapshot::flip(&image::open(cpu).unwrap().into_rgba8(), &image::open(gl).unwrap().into_rgba8());
    assert!(f.within(GL_AGREEMENT), "GL vs CPU: mean {:.4} p99 {:.4}", f.mean, f.p99);
}

#[test]
fn gltf_models_render_and_bad_models_fail_clearly() {
    let Some(data) = testdata::data_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let fox = data.join("gltf/Fox/Fox.glb");
    let (o, out) =
        render(tmp.path(), "fox.png", &["--object", fox.to_str().unwrap(), "--size", "96x64", "--yaw", "90"]);
    if no_gpu_here(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("1728 vertices, 576 triangles"), "{}", stderr(&o));
    assert_eq!(image::open(&out).unwrap().width(), 96);
    // The CPU reference draws only its analytic shapes, and says so.
    let o = envmap(&[
        "render",
        "--object",
        fox.to_str().unwrap(),
        "--backend",
        "cpu",
        "--size",
        "8x8",
        "--out",
        tmp.path().join("c.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--backend gpu"), "{}", stderr(&o));
    // A model that does not exist, or is not glTF, is named in the error.
    for (file, needle) in [("missing.glb", "missing.glb"), ("junk.gltf", "junk.gltf: not valid glTF")] {
        let path = tmp.path().join(file);
        if file == "junk.gltf" {
            std::fs::write(&path, b"{ not json").unwrap();
        }
        let o = envmap(&[
            "render",
            "--object",
            path.to_str().unwrap(),
            "--size",
            "8x8",
            "--out",
            tmp.path().join("x.png").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1), "{file}");
        assert!(stderr(&o).contains(needle), "{file}: {}", stderr(&o));
    }
}

/// Rows of the hardening issue's table: arguments that used to panic are usage errors.
#[test]
fn hostile_arguments_are_usage_errors_not_panics() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x.png");
    let out = out.to_str().unwrap();
    for args in [
        // A multi-byte character inside the six "digits" used to slice mid-character.
        &["render", "--base-color", "#a\u{20ac}bc", "--out", out][..],
        &["render", "--base-color", "#12345g", "--out", out],
        // warmup + frames used to overflow, then index an empty list.
        &["bench", "--prefilter", "--warmup", "4294967295", "--frames", "1"],
    ] {
        let o = envmap(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
    }
    assert!(!tmp.path().join("x.png").exists());
}

/// Written PNGs follow the umask like any other tool's output, not tempfile's 0600.
#[cfg(unix)]
#[test]
fn written_pngs_are_readable_by_others_as_the_umask_allows() {
    use std::os::unix::fs::PermissionsExt;
    let tmp = tempfile::tempdir().unwrap();
    let (o, out) = render(tmp.path(), "shared.png", &["--size", "32x16", "--backend", "cpu"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mode = std::fs::metadata(&out).unwrap().permissions().mode() & 0o777;
    // The test process's umask is inherited; with the usual 022 the file is 0644.
    let umask = {
        let probe = tmp.path().join("probe");
        std::fs::write(&probe, b"").unwrap();
        0o666 & !(std::fs::metadata(&probe).unwrap().permissions().mode() & 0o777)
    };
    assert_eq!(mode, 0o666 & !umask, "mode {mode:o} with umask {umask:o}");
    assert_ne!(mode, 0o600, "not tempfile's private default");
}

/// A row of the hardening issue's table, as a user meets it: six 8192x8192 faces used to
/// take 3.2 GB and 30 s before a GPU out-of-memory error. Now one line, at once, with the
/// ways on; `--face-size` is one of them (its budget check passes: the decode itself then
/// fails here, as these files have no pixels).
#[test]
fn faces_over_the_memory_budget_exit_1_with_a_way_on() {
    let tmp = tempfile::tempdir().unwrap();
    for f in ["posx", "negx", "posy", "negy", "posz", "negz"] {
        envmap_testkit::files::png_header_only(&tmp.path().join(format!("{f}.png")), 8192, 8192);
    }
    let out = tmp.path().join("o.png");
    let env = tmp.path().display().to_string();
    let run = |extra: &[&str]| {
        let mut args = vec!["render", "--env", &env, "--backend", "cpu", "--size", "8x8", "--out"];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        envmap(&args)
    };
    let start = std::time::Instant::now();
    let o = run(&[]);
    assert!(start.elapsed() < std::time::Duration::from_secs(10), "{:?}", start.elapsed());
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    let last = err.lines().last().unwrap_or_default();
    assert!(last.contains("over the memory budget of 1 GiB") && last.contains("--face-size 4096"), "{err}");
    // A larger budget moves the refusal on to the decoder, which finds no pixels.
    let o = run(&["--memory-budget", "3GiB"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(!stderr(&o).contains("memory budget"), "{}", stderr(&o));
    let o = envmap(&["render", "--env", &env, "--memory-budget", "lots", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "a bad size is a usage error: {}", stderr(&o));
    assert!(!out.exists());
}

/// A panic on any thread ends `render` with exit 1 and the message, never a hang or a
/// silent death (`ENVMAP_TEST_PANIC` makes the GPU-opening thread panic, in debug builds).
#[test]
fn a_panic_on_a_thread_exits_1_with_the_message() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_envmap"))
        .args(["render", "--size", "8x8", "--out", out.to_str().unwrap()])
        .env("ENVMAP_TEST_PANIC", "1")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while child.try_wait().unwrap().is_none() {
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            panic!("envmap hung after a panic");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("internal error on thread gpu-open") && err.contains("ENVMAP_TEST_PANIC"), "{err}");
    assert!(!out.exists());
}

/// The hardening issue's rows: `render --backend cpu --size 16384x16384` went past 3 GiB,
/// the GPU at 8192² and 4x MSAA to 1.9 GiB, and 12000x12000 at 1x said only "Validation
/// Error". Each is refused at once, before any of it is allocated, with the size, the
/// limit and the way on; nothing is written.
#[test]
fn pictures_over_the_memory_budget_or_the_gpus_limits_are_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    for (args, said) in [
        (&["--backend", "cpu", "--size", "16384x16384"][..], "a 16384x16384 picture takes about 3 GiB"),
        (&["--size", "8192x8192"], "at 4x MSAA takes about 3.8 GiB"),
        (&["--backend", "cpu", "--reference", "raytrace", "--size", "16384x16384"], "over the memory budget"),
    ] {
        let start = std::time::Instant::now();
        let (o, out) = render(tmp.path(), "big.png", args);
        assert!(start.elapsed() < std::time::Duration::from_secs(20), "{:?}", start.elapsed());
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains(said) && err.contains("over the memory budget of 1 GiB"), "{err}");
        assert!(err.contains("--memory-budget"), "the way on: {err}");
        assert!(!out.exists());
    }
    // A larger budget lets the CPU's size through to the GPU's own limit on its read-back.
    let (o, out) =
        render(tmp.path(), "wide.png", &["--size", "12000x12000", "--msaa", "1", "--memory-budget", "8GiB"]);
    if no_gpu_here(&o) {
        return;
    }
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("over this GPU's largest") && err.contains("--backend cpu"), "{err}");
    assert!(!out.exists());
}

/// The hardening issue's row: a scene whose model is scaled or moved, with no `[camera]`,
/// was framed as if untransformed (at scale 0.05 the Fox covered 0.04 % of the picture;
/// moved to x = 40 it was out of view). The default camera frames it where it stands.
#[test]
fn a_placed_model_is_framed_where_it_stands() {
    let Some(gltf) = testdata::data("gltf") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("moved.toml");
    let model = gltf.join("Fox/Fox.glb");
    let text = format!(
        "[[objects]]\nshape = \"model\"\nmodel = {:?}\nscale = 0.05\nposition = [40.0, 0.0, 0.0]\n",
        model.display().to_string()
    );
    std::fs::write(&scene, text).unwrap();
    let (o, out) =
        render(tmp.path(), "moved.png", &["--scene", scene.to_str().unwrap(), "--size", "160x120"]);
    if no_gpu_here(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).unwrap().into_rgb8();
    let fox =
        img.pixels().filter(|p| p[0] as i32 > p[1] as i32 + 40 && p[0] as i32 > p[2] as i32 + 60).count();
    // Framed, it covers 1.5 % (its legs and tail are thin); unframed, none.
    assert!(fox > 160 * 120 / 200, "the fox covers {fox} of {} pixels", 160 * 120);
    // A built-in shape moved by the room's wall (the README's by-the-wall.png had the
    // sphere half out of frame): a metal sphere is as whole in the picture as at the centre.
    let grey = |extra: &[&str]| {
        let mut args =
            vec!["--env", "builtin:debug", "--object", "sphere", "--no-envmap", "--size", "160x120"];
        args.extend_from_slice(extra);
        let (o, out) = render(tmp.path(), "placed.png", &[&args[..], &["--force"]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        image::open(&out).unwrap().into_rgb8().pixels().filter(|p| p[0] > 150 && p[1] < 90).count()
    };
    let (centre, moved) = (grey(&[]), grey(&["--position", "2.5,0,-1"]));
    assert!(
        moved.abs_diff(centre) * 20 < centre,
        "the sphere covers {moved} pixels moved, {centre} at the centre"
    );
}

/// The hardening issue's rows: numbers in range for f32 but absurd for the flag exited 1
/// with "must be finite"; they are usage errors (exit 2) that say the flag's range.
#[test]
fn absurd_numbers_are_usage_errors_that_give_the_range() {
    let tmp = tempfile::tempdir().unwrap();
    for (flag, value, said) in [
        ("--env-rotation", "1e7", "outside [-1000000, 1000000]"),
        ("--distance", "1e-30", "from 0.0001 to 10000"),
        ("--attenuation", "0.9,0.5,1e-45@1", "from 1e-6 to 1"),
    ] {
        let (o, out) = render(tmp.path(), "absurd.png", &["--backend", "cpu", "--size", "8x8", flag, value]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {}", stderr(&o));
        assert!(stderr(&o).contains(said), "{flag} {value}: {}", stderr(&o));
        assert!(!out.exists());
    }
}

/// The hardening issue's row: causes were repeated ("/dev/zero: is not a regular file (a
/// device or a pipe): is not a regular file (a device or a pipe)"). Each is said once.
#[cfg(unix)]
#[test]
fn each_cause_is_said_once() {
    let tmp = tempfile::tempdir().unwrap();
    let (o, _) = render(tmp.path(), "zero.png", &["--backend", "cpu", "--size", "8x8", "--env", "/dev/zero"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert_eq!(err.matches("is not a regular file").count(), 1, "{err}");
    assert!(err.contains("/dev/zero"), "{err}");
}
