//! Reflection probes in the viewer: a scene file's baked probes load and light the
//! mirror; unbaked ones are left out with a note saying how to bake them.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use envmap_core::{F0, ReflectionProbe, Scene};
use envmap_viewer::ViewerOptions;
use glam::Vec3;
use support::{scene_options, settle, viewer};

/// Two probes over a mirror sphere, their cubes the built-in room and debug maps.
fn probed() -> Scene {
    let room = |x0: f32, x1: f32, cube: &str| ReflectionProbe {
        cube: Some(cube.into()),
        ..ReflectionProbe::in_box(
            Vec3::new((x0 + x1) * 0.5, 1.0, 0.0),
            Vec3::new(x0, -2.0, -5.0),
            Vec3::new(x1, 4.0, 5.0),
            0.0,
        )
    };
    let mut s = Scene {
        probes: vec![room(-5.0, 0.0, "builtin:room"), room(0.0, 5.0, "builtin:debug")],
        ..Scene::default()
    };
    s.material.f0 = F0::METAL;
    s
}

#[test]
fn baked_probes_load_and_light_the_mirror() {
    let options = ViewerOptions { base_scene: Some(probed()), ..ViewerOptions::default() };
    let Some(mut h) = viewer(options) else { return };
    settle(&mut h);
    h.run_steps(3);
    assert!(h.state().probes_drawn(), "{:?}", h.state().probe_note());
    let with = h.render().unwrap();
    // Searched by depth, cubes that keep no distances (the built-in maps) are drawn
    // box-projected, as before, with a note naming the probes.
    assert_eq!(h.state().probe_note(), None);
    for p in &mut h.state_mut().settings_mut().probes {
        p.parallax = envmap_core::Parallax::Depth;
    }
    h.run_steps(3);
    assert!(h.state().probes_drawn());
    let note = h.state().probe_note().unwrap_or_default().to_string();
    assert!(note.contains("probe 1, 2 searched by depth") && note.contains("box-projected"), "{note}");
    let fallback = h.render().unwrap();
    h.state_mut().settings_mut().probes.clear();
    h.run_steps(3);
    let without = h.render().unwrap();
    let count = |a: &image::RgbaImage, b: &image::RgbaImage| {
        a.pixels().zip(b.pixels()).filter(|(a, b)| a.0 != b.0).count()
    };
    let differ = count(&with, &without);
    assert!(differ > 2000, "the probes changed {differ} pixels");
    // The view as box-projected (the panel's note aside).
    let moved = count(&with, &fallback);
    assert!(moved * 20 < differ, "{moved} pixels moved against the {differ} the probes change");
}

#[test]
fn unbaked_probes_are_left_out_with_a_note() {
    let (file, options) = scene_options("two-rooms.toml");
    assert_eq!(file.scene.probes.len(), 2);
    let options = ViewerOptions { model: file.model.as_ref().map(|p| p.display().to_string()), ..options };
    let Some(mut h) = viewer(options) else { return };
    settle(&mut h);
    h.run_steps(3);
    assert!(!h.state().probes_drawn());
    let note = h.state().probe_note().unwrap_or_default().to_string();
    assert!(note.contains("probe 1 has no cube map") && note.contains("bake-probes"), "{note}");
    // The scene is drawn all the same, without them, from the file's camera (its model,
    // once loaded, does not reframe it).
    assert!(h.state().last_error().is_none(), "{:?}", h.state().last_error());
    for _ in 0..200 {
        if h.state().settings().object == envmap_viewer::settings::ObjectChoice::Model {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.step();
    }
    assert_eq!(h.state().settings().object, envmap_viewer::settings::ObjectChoice::Model);
    // The same camera (the panel shows its yaw of -52° as 308°).
    let (got, want) = (h.state().settings().camera.eye(), file.camera.unwrap().eye());
    assert!((got - want).length() < 1e-4, "{got} against {want}");
}

#[test]
fn the_panel_adds_edits_and_removes_probes_and_keeps_them_valid() {
    let Some(mut h) = viewer(ViewerOptions::default()) else { return };
    settle(&mut h);
    support::click_label(&mut h, "+ probe");
    h.run_steps(2);
    assert_eq!(h.state().settings().probes.len(), 1);
    // Not baked: left out of the picture with a note, never an error.
    assert!(!h.state().probes_drawn());
    assert!(h.state().last_error().is_none(), "{:?}", h.state().last_error());
    // An edit that would empty the box is repaired by the panel on its next frame.
    h.state_mut().settings_mut().probes[0].proxy[1] = Vec3::splat(-9.0);
    h.run_steps(2);
    assert!(h.state().settings().probes[0].validate().is_ok(), "{:?}", h.state().settings().probes[0]);
    support::click_label(&mut h, "Remove probe");
    h.run_steps(2);
    assert!(h.state().settings().probes.is_empty());
}

#[test]
fn bake_here_captures_the_probes_on_the_gpu_and_draws_them() {
    let (file, options) = scene_options("two-rooms.toml");
    let options = ViewerOptions { model: file.model.as_ref().map(|p| p.display().to_string()), ..options };
    let Some(mut h) = viewer(options) else { return };
    settle(&mut h);
    support::wait_until(&mut h, (300, std::time::Duration::from_millis(20)), "the model's load", |a| {
        a.settings().object == envmap_viewer::settings::ObjectChoice::Model
    });
    assert!(!h.state().probes_drawn());
    let before = h.render().unwrap();
    support::click_label(&mut h, "Bake probes here");
    support::wait_until(&mut h, (1500, std::time::Duration::from_millis(20)), "the bake", |a| {
        !a.baking_probes()
    });
    h.run_steps(3);
    assert!(h.state().probes_drawn(), "{:?}", h.state().probe_note());
    let after = h.render().unwrap();
    let differ = before.pixels().zip(after.pixels()).filter(|(a, b)| a.0 != b.0).count();
    assert!(differ > 500, "the baked probes changed {differ} pixels");
    // The truth window compares this layout: the rooms are a model, so the lookups are
    // drawn on the GPU and the truth traced with the model.
    h.state_mut().compare_with_truth();
    support::wait_until(&mut h, (3000, std::time::Duration::from_millis(20)), "the comparison", |a| {
        a.truth().is_some()
    });
    let (captions, lines) = h.state().truth().unwrap().unwrap();
    let want = ["distant lookup", "probes lookup", "probe 1 alone lookup", "probe 2 alone lookup"];
    assert_eq!(&captions[..4], &want, "{captions:?}");
    assert!(captions[4].starts_with("ray traced"), "{captions:?}");
    assert_eq!(lines.len(), 4, "{lines:?}");
    eprintln!("{}", lines.join("\n"));
    // The probes read the rooms better than the distant sky does.
    let over = |l: &str| -> f32 {
        l.split(", ").nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap()
    };
    assert!(over(&lines[1]) < 0.5 * over(&lines[0]), "{lines:?}");
}
