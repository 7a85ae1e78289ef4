//! The `envmap` binary on scenes, run as a user would: the built-in room box-projected
//! and ray-traced, the comparison with the ray-traced truth, and scene files.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use support::{envmap, render, stderr};

#[test]
fn the_room_renders_box_projected_and_ray_traced_and_bad_probes_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let size = ["--size", "96x54", "--backend", "cpu", "--f0", "metal"];
    let run = |name: &str, extra: &[&str]| {
        let mut a = size.to_vec();
        a.extend_from_slice(extra);
        render(tmp.path(), name, &a)
    };
    let picture = |name: &str, extra: &[&str]| {
        let (o, out) = run(name, extra);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        image::open(out).unwrap().into_rgb8()
    };
    let diff = |a: &image::RgbImage, b: &image::RgbImage| {
        a.as_raw().iter().zip(b.as_raw()).map(|(x, y)| x.abs_diff(*y) as f64).sum::<f64>()
            / a.as_raw().len() as f64
    };
    // builtin:room is box-projected unless told otherwise, and that is what the ray
    // tracer sees: far nearer the truth than the distant lookup.
    let local = picture("local.png", &["--env", "builtin:room"]);
    let distant = picture("distant.png", &["--env", "builtin:room", "--reflections", "distant"]);
    let traced = picture("traced.png", &["--env", "builtin:room", "--reference", "raytrace", "--rays", "3"]);
    let (near, far) = (diff(&local, &traced), diff(&distant, &traced));
    assert!(near * 3.0 < far, "box-projected {near:.2} vs distant {far:.2} codes from the truth");
    // Moving the object moves its reflection.
    let moved = picture("moved.png", &["--env", "builtin:room", "--position", "1,0,0"]);
    assert!(diff(&moved, &local) > 5.0);

    // Any other environment is traced as infinitely far.
    let (o, _) = run("sky.png", &["--reference", "raytrace", "--rays", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Glass is traced through its surfaces; rough refraction is not, and the ray tracer
    // says so.
    let (o, _) = run(
        "glass.png",
        &["--env", "builtin:room", "--reference", "raytrace", "--rays", "1", "--material", "glass"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let rough =
        ["--env", "builtin:room", "--reference", "raytrace", "--material", "glass", "--roughness", "0.3"];
    let (o, _) = run("rough-glass.png", &rough);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("rough refraction"), "{}", stderr(&o));
    let (o, _) = render(tmp.path(), "gpu.png", &["--env", "builtin:room", "--reference", "raytrace"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--backend cpu"), "{}", stderr(&o));
    // Boxes inside out are usage errors; a capture point outside its box is refused.
    let (o, _) = run("box.png", &["--probe-box", "1,1,1,0,0,0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--probe-box"), "{}", stderr(&o));
    let (o, _) = run("outside.png", &["--env", "builtin:room", "--probe-position", "0,9,0"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("probe position"), "{}", stderr(&o));
    // Vectors whose first number is negative are values, not flags.
    let (o, _) = run(
        "negative.png",
        &[
            "--env",
            "builtin:room",
            "--position",
            "-1,0,0.5",
            "--probe-position",
            "-0.5,1,0",
            "--probe-box",
            "-4,-1,-5,5,4,4.5",
            "--light-dir",
            "-1,1,0",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (o, _) = run("kind.png", &["--reflections", "sideways"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!tmp.path().join("outside.png").exists(), "nothing written on an error");
}

#[test]
fn compare_sets_the_lookups_beside_the_ray_traced_truth_with_their_error() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cmp.png");
    let args =
        ["--env", "builtin:room", "--f0", "metal", "--size", "120x68", "--backend", "cpu", "--rays", "2"];
    let mut a = vec!["compare", "--out", out.to_str().unwrap()];
    a.extend_from_slice(&args);
    let o = envmap(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let mean = |name: &str| -> f32 {
        let line = text.lines().find(|l| l.starts_with(name)).unwrap_or_else(|| panic!("{name}: {text}"));
        line.split("mean FLIP ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap()
    };
    let (distant, boxed) = (mean("distant:"), mean("box-projected:"));
    assert!(distant > 3.0 * boxed && boxed < 0.2, "distant {distant}, box-projected {boxed}");
    // The lookups take the truth's samples a pixel.
    assert!(
        stderr(&o).contains("at 4 rays a pixel") && stderr(&o).contains("the lookups at 4 samples a pixel")
    );
    // Three pictures across, two rows, captions and a title.
    let sheet = image::open(&out).unwrap();
    assert!(sheet.width() > 3 * 120 && sheet.height() > 2 * 68, "{:?}", (sheet.width(), sheet.height()));
    // Never over a file without --force.
    let again = envmap(&a);
    assert_eq!(again.status.code(), Some(1));
    // A distant sky: the distant lookup alone beside the truth (no probe to project).
    let sky = tmp.path().join("sky.png");
    let o = envmap(&["compare", "--out", sky.to_str().unwrap(), "--backend", "cpu", "--size", "80x45"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(text.contains("distant:") && !text.contains("box-projected:"), "{text}");
    assert_eq!(image::open(&sky).unwrap().width(), 2 * 80 + 3 * 10);
    // Memory is checked before anything is drawn.
    let big = tmp.path().join("big.png");
    let o =
        envmap(&["compare", "--out", big.to_str().unwrap(), "--env", "builtin:room", "--size", "8000x4500"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("over the memory budget of 1 GiB; use --size"), "{}", stderr(&o));
    assert!(!big.exists());
    // Where the truth's samples do not fit the budget, the lookups take fewer, and say so.
    let small = tmp.path().join("small.png");
    let o = envmap(&[
        "compare",
        "--out",
        small.to_str().unwrap(),
        "--backend",
        "cpu",
        "--size",
        "320x180",
        "--memory-budget",
        // The pictures 8 MB, the sky's three copies 19 MB: 3x3 samples fit what is left.
        "48MiB",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("drawn at 3x3 samples a pixel, fewer than the truth's 4x4"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn scene_files_render_and_their_mistakes_name_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/two-spheres.toml");
    let base = ["--scene", scene, "--size", "128x72", "--backend", "cpu"];
    let picture = |name: &str, extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        let (o, out) = render(tmp.path(), name, &a);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        image::open(out).unwrap().into_rgb8()
    };
    // The file's two spheres: the red one right of centre; the flags change what it sets.
    let two = picture("two.png", &[]);
    let red = two.pixels().filter(|p| p[0] > 150 && p[1] < 60 && p[2] < 60).count();
    assert!(red > 20, "{red} red pixels");
    let flat = picture("flat.png", &["--reflections", "distant"]);
    assert_ne!(two.as_raw(), flat.as_raw(), "dynamic reflections off changes the mirror");
    let cube = picture("cube.png", &["--object", "cube"]);
    assert_ne!(two.as_raw(), cube.as_raw());
    // The traced truth of the same file, and compare's rows: distant and dynamic.
    picture("traced.png", &["--reference", "raytrace", "--rays", "1"]);
    let sheet = tmp.path().join("sheet.png");
    let o = envmap(
        &["compare", "--scene", scene, "--size", "80x45", "--backend", "cpu", "--rays", "1", "--out"]
            .iter()
            .copied()
            .chain([sheet.to_str().unwrap()])
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(text.contains("distant:") && text.contains("dynamic:"), "{text}");
    // A bad file: exit 1, the file and the key named, nothing written.
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, "[[objects]]\nshape = \"sphere\"\nroughnes = 0.2\n").unwrap();
    let (o, out) = render(tmp.path(), "bad.png", &["--scene", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("bad.toml") && stderr(&o).contains("roughnes"), "{}", stderr(&o));
    assert!(!out.exists());
    let (o, _) = render(tmp.path(), "none.png", &["--scene", tmp.path().join("none.toml").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("none.toml"), "{}", stderr(&o));
    let (o, _) = render(tmp.path(), "faces.png", &["--dynamic-faces", "7"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn a_models_dynamic_cube_is_captured_at_its_centre_not_its_feet() {
    // The teaching-tool issue: compare's "dynamic" column for the Fox matched "distant"
    // to the last digit. The cube was captured at the model's origin, at its feet on the
    // ground plane, which it saw edge-on; now at its bounds' centre, it sees the plane.
    let tmp = tempfile::tempdir().unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/fox-on-a-plane.toml");
    let sheet = tmp.path().join("fox.png");
    let o = envmap(&[
        "compare",
        "--scene",
        scene,
        "--size",
        "160x90",
        "--rays",
        "2",
        "--out",
        sheet.to_str().unwrap(),
    ]);
    if !o.status.success() && stderr(&o).contains("no GPU adapter found") && !envmap_testkit::in_ci() {
        envmap_testkit::skip("no GPU adapter: the Fox's compare");
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    // "NAME: mean FLIP A over the picture, B over the object"
    let object = |name: &str| -> f64 {
        let line =
            text.lines().find(|l| l.starts_with(&format!("{name}:"))).unwrap_or_else(|| panic!("{text}"));
        line.split(", ").nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap()
    };
    let (distant, dynamic, exact) = (object("distant"), object("dynamic"), object("exact"));
    assert!(dynamic < distant * 0.9, "dynamic {dynamic} is no better than distant {distant}:\n{text}");
    assert!((dynamic - exact).abs() < 0.25 * exact, "dynamic {dynamic} against exact {exact}");
}

#[test]
fn a_scene_file_of_several_models_draws_and_traces_each_where_it_is_placed() {
    let tmp = tempfile::tempdir().unwrap();
    let boxed = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/gltf/BoxTextured/BoxTextured.glb");
    let one = format!(
        "[camera]\nyaw = 0.0\npitch = 0.0\ndistance = 5.0\n\
         [[objects]]\nshape = \"model\"\nmodel = \"{boxed}\"\nposition = [-1.2, 0.0, 0.0]\nenv_mapping = false\n"
    );
    // The second box turned and smaller: placed by its own transform, its texture its own.
    let two = format!(
        "{one}[[objects]]\nshape = \"model\"\nmodel = \"{boxed}\"\nposition = [1.2, 0.0, 0.0]\nrotation = [0.0, 30.0, 0.0]\nscale = 0.8\n"
    );
    let write = |name: &str, text: &str| {
        let p = tmp.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let (one, two) = (write("one.toml", &one), write("two.toml", &two));
    let picture = |scene: &std::path::Path, name: &str, extra: &[&str]| {
        let mut a = vec!["--scene", scene.to_str().unwrap(), "--size", "160x90"];
        a.extend_from_slice(extra);
        let (o, out) = render(tmp.path(), name, &a);
        (o.status.success().then(|| image::open(&out).unwrap().into_rgb8()), o)
    };
    let half_differs = |a: &image::RgbImage, b: &image::RgbImage, right: bool| {
        a.enumerate_pixels()
            .filter(|(x, y, p)| {
                (*x >= 80) == right && p.0.iter().zip(b.get_pixel(*x, *y).0).any(|(c, d)| c.abs_diff(d) > 24)
            })
            .count()
    };
    // Traced on the CPU (the CPU reference draws no models), then on the GPU.
    let mut pictures = Vec::new();
    let traced = vec!["--backend", "cpu", "--reference", "raytrace", "--rays", "1"];
    for (what, extra) in [("traced", traced), ("gpu", vec![])] {
        let (a, o) = picture(&one, &format!("one-{what}.png"), &extra);
        if what == "gpu" && support::no_gpu_here(&o) {
            return;
        }
        let a = a.unwrap_or_else(|| panic!("{}", stderr(&o)));
        let (b, o) = picture(&two, &format!("two-{what}.png"), &extra);
        let b = b.unwrap_or_else(|| panic!("{}", stderr(&o)));
        // The second box is drawn on the right; the left, the first box, is as it was.
        let (left, right) = (half_differs(&a, &b, false), half_differs(&a, &b, true));
        assert!(right > 200 && left < 20, "{what}: {right} pixels changed on the right, {left} on the left");
        pictures.push(b);
    }
    // The GPU draws what the tracer sees (Phong-lit, nothing reflective): the grid's and
    // the boxes' edges apart (4 samples a pixel against 1 ray).
    let (g, t) = (&pictures[1], &pictures[0]);
    let sum: u64 = g.as_raw().iter().zip(t.as_raw()).map(|(a, b)| a.abs_diff(*b) as u64).sum();
    let mean = sum as f64 / g.as_raw().len() as f64;
    assert!(mean < 4.0, "the GPU and the tracer differ by {mean:.2} of 255 on average");
}
