//! Undo and redo of the settings, with the keys and the panel's buttons, across an
//! environment's load; and each section's Reset button, which resets its own settings
//! and no other section's.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use egui::{Key, Modifiers};
use envmap_viewer::ViewerOptions;
use support::{click_label, settle, viewer};

/// Press a key with modifiers, and wait for what it started (an environment's load).
fn press(h: &mut egui_kittest::Harness<'static, envmap_viewer::ViewerApp>, modifiers: Modifiers, key: Key) {
    h.key_press_modifiers(modifiers, key);
    h.run_steps(2);
    settle(h);
    h.run_steps(3);
}

#[test]
fn undo_and_redo_walk_the_changes_back_and_forth() {
    let Some(mut h) = viewer(ViewerOptions { fresh: true, ..Default::default() }) else { return };
    settle(&mut h);
    h.run_steps(4);
    assert!(!h.state().can_undo(), "nothing to undo at start");
    let f0 =
        |h: &egui_kittest::Harness<'static, envmap_viewer::ViewerApp>| h.state().settings().material.f0.get();
    let start = f0(&h);
    click_label(&mut h, "Metal 1");
    // A quarter of a second a step: the change settles into an undo point.
    h.run_steps(3);
    click_label(&mut h, "Glass");
    h.run_steps(3);
    click_label(&mut h, "Room");
    settle(&mut h);
    h.run_steps(3);
    assert_eq!(h.state().settings().env, "builtin:room");
    assert!(h.state().settings().probe.local, "the room brings its probe");
    assert!(h.state().can_undo());
    // The camera is not part of the history: orbiting keeps the steps.
    let yaw = h.state().settings().camera.yaw_deg;
    h.state_mut().settings_mut().camera.yaw_deg = yaw + 40.0;
    h.run_steps(3);

    // Back to the sky, with Glass still on.
    press(&mut h, Modifiers::COMMAND, Key::Z);
    assert_eq!(h.state().environment().unwrap().label, "builtin:sky");
    assert!(!h.state().settings().probe.local);
    assert!(h.state().settings().material.transmission.is_on());
    assert_eq!(h.state().settings().camera.yaw_deg, yaw + 40.0, "undo leaves the camera alone");
    // Then Glass goes, then Metal.
    press(&mut h, Modifiers::COMMAND, Key::Z);
    assert!(!h.state().settings().material.transmission.is_on());
    assert_eq!(f0(&h), 1.0);
    click_label(&mut h, "Undo");
    settle(&mut h);
    h.run_steps(3);
    assert_eq!(f0(&h), start);
    assert!(!h.state().can_undo());
    // And forward again: Metal, Glass, the room with its probe.
    press(&mut h, Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    assert_eq!(f0(&h), 1.0);
    click_label(&mut h, "Redo");
    h.run_steps(3);
    assert!(h.state().settings().material.transmission.is_on());
    press(&mut h, Modifiers::COMMAND, Key::Y);
    assert_eq!(h.state().environment().unwrap().label, "builtin:room");
    assert!(h.state().settings().probe.local, "the room's probe comes back with it");
    assert!(!h.state().can_redo());
    // A new change after an undo drops the steps that were undone.
    press(&mut h, Modifiers::COMMAND, Key::Z);
    click_label(&mut h, "Plastic");
    h.run_steps(3);
    assert!(!h.state().can_redo());
}

#[test]
fn each_reset_button_resets_its_own_section() {
    let Some(mut h) = viewer(ViewerOptions { fresh: true, ..Default::default() }) else { return };
    settle(&mut h);
    let changed = |h: &mut egui_kittest::Harness<'static, envmap_viewer::ViewerApp>| {
        let s = h.state_mut().settings_mut();
        s.material.roughness = 0.7;
        s.material.f0 = envmap_core::F0::METAL;
        s.exposure = 2.0;
        s.compare = true;
        s.camera.yaw_deg += 30.0;
        h.run_steps(2);
    };
    let d = envmap_viewer::Settings::default();
    changed(&mut h);
    click_label(&mut h, "Reset display");
    h.run_steps(2);
    let s = h.state().settings();
    assert_eq!(s.exposure, d.exposure);
    assert_eq!((s.material.roughness, s.material.f0.get(), s.compare), (0.7, 1.0, true), "only display");

    changed(&mut h);
    click_label(&mut h, "Reset material");
    h.run_steps(2);
    let s = h.state().settings();
    assert_eq!(s.material.roughness, d.material.roughness);
    assert_eq!((s.material.f0.get(), s.exposure), (1.0, 2.0), "F0 and exposure are other sections'");

    changed(&mut h);
    click_label(&mut h, "Reset Fresnel");
    h.run_steps(2);
    let s = h.state().settings();
    assert_eq!((s.material.f0, s.compare), (d.material.f0, d.compare));
    assert_eq!(s.material.roughness, 0.7);

    changed(&mut h);
    let yaw = h.state().settings().camera.yaw_deg;
    click_label(&mut h, "Reset camera");
    h.run_steps(2);
    assert_ne!(h.state().settings().camera.yaw_deg, yaw);
    assert_eq!(h.state().settings().exposure, 2.0);

    click_label(&mut h, "Glass");
    h.run_steps(2);
    click_label(&mut h, "Reset refraction");
    h.run_steps(2);
    assert!(!h.state().settings().material.transmission.is_on());
    // A reset is a change like any other: it can be undone.
    h.run_steps(3);
    click_label(&mut h, "Undo");
    h.run_steps(3);
    assert!(h.state().settings().material.transmission.is_on(), "the reset was undone");
}

#[test]
fn shortcuts_work_after_a_click_on_the_panel() {
    // A clicked button keeps egui's focus; that focus once swallowed every shortcut.
    let Some(mut h) = viewer(ViewerOptions { fresh: true, ..Default::default() }) else { return };
    settle(&mut h);
    click_label(&mut h, "Metal 1");
    h.run_steps(2);
    assert_eq!(h.state().settings().material.f0.get(), 1.0);
    h.key_press(Key::Num1);
    h.run_steps(2);
    assert_eq!(h.state().settings().material.f0.get(), 0.04, "the 1 key after a click");
    h.key_press(Key::C);
    h.run_steps(2);
    assert!(h.state().settings().compare);
    // A text field keeps its letters.
    use egui_kittest::kittest::Queryable;
    h.get_by_role(egui::accesskit::Role::TextInput).focus();
    h.run_steps(2);
    h.key_press(Key::C);
    h.run_steps(2);
    assert!(h.state().settings().compare, "typing in the path field is not a shortcut");
    let shot = h.render().unwrap();
    let dir = envmap_testkit::snapshot::failure_dir();
    std::fs::create_dir_all(&dir).unwrap();
    shot.save(dir.join("viewer-history.png")).unwrap();
}
