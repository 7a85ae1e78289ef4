//! `envmap bake-probes` as a user runs it: the two rooms baked on the GPU and traced (the
//! two captures the same picture), the scene file written beside the cubes opening in
//! `render` (the probes drawn), and its mistakes refused with the file named and nothing
//! overwritten.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use std::path::Path;
use support::{envmap, fails, no_gpu_here, stderr};

const TWO_ROOMS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/two-rooms.toml");

fn bake(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args =
        vec!["bake-probes", TWO_ROOMS, "--out", out.to_str().unwrap(), "--size", "16", "--rays", "1"];
    args.extend_from_slice(extra);
    envmap(&args)
}

#[test]
fn the_two_rooms_bake_and_their_scene_opens_with_the_probes() {
    let dir = tempfile::tempdir().unwrap();
    let traced = dir.path().join("traced");
    let o = bake(&traced, &["--backend", "cpu"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // One cube a probe, with its GGX chain in the mips, and the scene naming them.
    for i in 1..=2 {
        let bytes = std::fs::read(traced.join(format!("probe-{i}.ktx2"))).unwrap();
        let reader = ktx2::Reader::new(&bytes[..]).unwrap();
        let h = reader.header();
        assert_eq!((h.pixel_width, h.face_count), (16, 6));
        assert!(h.level_count > 1, "{} levels", h.level_count);
    }
    let file = envmap_core::scene_file::load(&traced.join("scene.toml")).unwrap();
    let cubes: Vec<_> = file.scene.probes.iter().map(|p| p.cube.clone().unwrap()).collect();
    assert_eq!(cubes, vec![traced.join("probe-1.ktx2"), traced.join("probe-2.ktx2")]);
    // The model's path is re-based onto the new folder, and the comments are kept.
    assert!(file.model.as_ref().unwrap().canonicalize().unwrap().ends_with("assets/scenes/two-rooms.glb"));
    assert!(
        std::fs::read_to_string(traced.join("scene.toml"))
            .unwrap()
            .contains("# Two rooms joined by a doorway")
    );
    // The default, the GPU's capture, sees what the tracer sees (the walls are Phong-lit,
    // nothing reflective stays: the spheres move).
    let out = dir.path().join("baked");
    let o = bake(&out, &[]);
    if no_gpu_here(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("texels drawn on the GPU"), "{}", stderr(&o));
    for i in 1..=2 {
        let load = |d: &Path| {
            let spec = d.join(format!("probe-{i}.ktx2")).display().to_string();
            envmap_core::load_environment(&spec, &Default::default()).unwrap()
        };
        let (g, t) = (load(&out), load(&traced));
        let (mut sum, mut far, mut n) = (0.0f64, 0, 0);
        for face in envmap_core::Face::ALL {
            for y in 0..16 {
                for x in 0..16 {
                    let srgb = |c: glam::Vec3| {
                        c.min(glam::Vec3::ONE).to_array().map(envmap_core::color::linear_to_srgb)
                    };
                    let (a, b) = (srgb(g.texel(face, x, y)), srgb(t.texel(face, x, y)));
                    let d = a.iter().zip(&b).map(|(p, q)| (p - q).abs()).fold(0.0f32, f32::max);
                    sum += d as f64;
                    far += (d > 16.0 / 255.0) as usize;
                    n += 1;
                }
            }
        }
        let mean = sum / n as f64 * 255.0;
        assert!(mean < 3.0 && far * 20 < n, "probe {i}: mean {mean:.2}/255, {far} of {n} texels over 16/255");
    }
    // A face drawn past what the GPU capture allows is refused before anything is drawn.
    let o = envmap(&[
        "bake-probes",
        TWO_ROOMS,
        "--out",
        dir.path().join("big").to_str().unwrap(),
        "--size",
        "1024",
        "--rays",
        "8",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("probe 1") && stderr(&o).contains("lower --size or --rays"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("big").exists(), "nothing written");
    // The baked scene renders with its probes: the mirror reads them, not the sky.
    let scene = out.join("scene.toml");
    let png = |name: &str| dir.path().join(name);
    let render = |scene: &Path, name: &str| {
        envmap(&[
            "render",
            "--scene",
            scene.to_str().unwrap(),
            "--size",
            "160x90",
            "--out",
            png(name).to_str().unwrap(),
        ])
    };
    let o = render(&scene, "baked.png");
    if no_gpu_here(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    // Beside the baked scene: its paths are relative to its folder.
    let unprobed = out.join("unprobed.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    let without: String =
        text.split("[[probes]]").next().unwrap().to_string() + &text[text.find("# The rooms").unwrap()..];
    std::fs::write(&unprobed, without).unwrap();
    let o = render(&unprobed, "plain.png");
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) =
        (image::open(png("baked.png")).unwrap().to_rgb8(), image::open(png("plain.png")).unwrap().to_rgb8());
    let differ = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(differ > 100, "the probes changed {differ} pixels");
}

#[test]
fn mistakes_are_refused_and_nothing_is_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    // A scene without probes.
    let plain = dir.path().join("plain.toml");
    std::fs::write(&plain, "[[objects]]\nshape = \"sphere\"\n").unwrap();
    let out = dir.path().join("out");
    let e = fails(&["bake-probes", plain.to_str().unwrap(), "--out", out.to_str().unwrap()], 1, "plain.toml");
    assert!(e.contains("no [[probes]]"), "{e}");
    // A probe whose capture point is outside its proxy box, named with the key.
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "[[probes]]\nposition = [9.0, 0.0, 0.0]\nproxy = [[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]]\n",
    )
    .unwrap();
    let e = fails(&["bake-probes", bad.to_str().unwrap(), "--out", out.to_str().unwrap()], 1, "bad.toml");
    assert!(e.contains("probe 1: position"), "{e}");
    // An output that is a file.
    let file = dir.path().join("file");
    std::fs::write(&file, "mine").unwrap();
    let e = fails(&["bake-probes", TWO_ROOMS, "--out", file.to_str().unwrap()], 1, "not a folder");
    assert!(e.contains("file"), "{e}");
    // A second bake into the same folder is refused without --force, and leaves the first.
    let baked = dir.path().join("baked");
    assert!(bake(&baked, &[]).status.success());
    let before = std::fs::read(baked.join("probe-1.ktx2")).unwrap();
    let o = bake(&baked, &[]);
    assert!(!o.status.success() && stderr(&o).contains("probe-1.ktx2"), "{}", stderr(&o));
    assert_eq!(std::fs::read(baked.join("probe-1.ktx2")).unwrap(), before);
    assert!(bake(&baked, &["--force"]).status.success());
    // An unbaked scene renders its probes only once they are baked: the error says how.
    let o = envmap(&[
        "render",
        "--scene",
        TWO_ROOMS,
        "--size",
        "32x18",
        "--out",
        dir.path().join("x.png").to_str().unwrap(),
    ]);
    assert!(!o.status.success() && stderr(&o).contains("envmap bake-probes"), "{}", stderr(&o));
}

#[test]
fn suggest_places_probes_that_lower_the_error_and_writes_a_scene_that_bakes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("suggested.toml");
    let o = envmap(&[
        "probes",
        "suggest",
        TWO_ROOMS,
        "--count",
        "2",
        "--grid",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The table: the error with none, one and two probes, each addition lowering it.
    let table = String::from_utf8_lossy(&o.stdout).to_string();
    let errors: Vec<f32> = table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| probes"))
        .map(|l| l.split('|').nth(2).unwrap().trim().parse().unwrap())
        .collect();
    assert_eq!(errors.len(), 3, "{table}");
    assert!(errors[1] < 0.5 * errors[0] && errors[2] <= errors[1], "{errors:?}");
    // The scene reads back with the two probes, no cubes yet, and bakes.
    let file = envmap_core::scene_file::load(&out).unwrap();
    assert_eq!(file.scene.probes.len(), 2);
    assert!(file.scene.probes.iter().all(|p| p.cube.is_none()));
    // Searched by depth, as they were judged.
    assert!(file.scene.probes.iter().all(|p| p.parallax == envmap_core::Parallax::Depth));
    assert_eq!(file.scene.props.len(), 2);
    let o = envmap(&[
        "bake-probes",
        out.to_str().unwrap(),
        "--out",
        dir.path().join("b").to_str().unwrap(),
        "--size",
        "8",
        "--rays",
        "1",
        "--backend",
        "cpu",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // It does not overwrite what is there, and refuses a count past the GPU's slots.
    fails(
        &["probes", "suggest", TWO_ROOMS, "--grid", "2", "--out", out.to_str().unwrap()],
        1,
        "suggested.toml",
    );
    fails(&["probes", "suggest", TWO_ROOMS, "--count", "5", "--out", out.to_str().unwrap()], 2, "count");
    fails(
        &["probes", "suggest", TWO_ROOMS, "--parallax", "deep", "--out", out.to_str().unwrap()],
        2,
        "parallax",
    );
    // Box-projected when asked, and written so.
    let boxed = dir.path().join("boxed.toml");
    let o = envmap(
        &["probes", "suggest", TWO_ROOMS, "--count", "1", "--grid", "2", "--parallax", "box", "--out"]
            .into_iter()
            .chain([boxed.to_str().unwrap()])
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let file = envmap_core::scene_file::load(&boxed).unwrap();
    assert_eq!(file.scene.probes[0].parallax, envmap_core::Parallax::Box);
}
