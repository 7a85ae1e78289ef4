//! A steady panel (the teaching-tool issue's rows: an error line, the transmissive note,
//! the room's probe fields or a long model name pushed the controls down or widened the
//! panel from 370 to 415 points, and after one load error the next click on the Metal
//! preset missed). Here every section's controls are found, an error, a note, the room's
//! probe, a transmissive material and a model are brought on, and each control must be
//! where it was, the panel as wide, and the click on Metal must land.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use egui_kittest::kittest::Queryable;
use envmap_testkit::data as testdata;
use envmap_viewer::ViewerOptions;
use support::{click_label, settle, viewer};

/// One control of each section, top to bottom.
const CONTROLS: [&str; 10] = [
    "Sky",
    "Open file…",
    "Sphere",
    "Metal 1",
    "Reset material",
    "Reset display",
    "Plastic",
    "Box-projected",
    "+ cube",
    "Reset camera",
];

/// Where each control is, relative to the panel's first heading (the panel scrolls).
fn places(h: &egui_kittest::Harness<'static, envmap_viewer::ViewerApp>) -> Vec<(String, egui::Vec2)> {
    let top = h.get_by_label("Environment").rect().min;
    CONTROLS.iter().map(|c| (c.to_string(), h.get_by_label(c).rect().min - top)).collect()
}

#[test]
fn controls_stay_where_they_were_whatever_is_said_or_switched() {
    let Some(mut h) = viewer(ViewerOptions { fresh: true, ..Default::default() }) else { return };
    settle(&mut h);
    h.run_steps(2);
    let before = places(&h);
    let w0 = h.state().view_rect().unwrap().min.x;
    let check = |h: &egui_kittest::Harness<'static, envmap_viewer::ViewerApp>, after: &str| {
        let now = places(h);
        for ((name, a), (_, b)) in before.iter().zip(&now) {
            assert!((*a - *b).length() < 0.5, "after {after}, {name} moved from {a:?} to {b:?}");
        }
        let w = h.state().view_rect().unwrap().min.x;
        assert!((w - w0).abs() < 0.5, "after {after}, the panel's edge moved from {w0} to {w}");
    };
    // A load error, with a long path.
    let ctx = h.ctx.clone();
    let missing = format!("/no/such/folder/{}/environment.hdr", "a-rather-long-folder-name".repeat(4));
    h.state_mut().load(&ctx, missing, 0.0);
    settle(&mut h);
    h.run_steps(2);
    assert!(h.state().last_error().is_some());
    check(&h, "a load error");
    // Kept for a person to look at: the error in the status line and the toast.
    let dir = envmap_testkit::snapshot::failure_dir();
    std::fs::create_dir_all(&dir).unwrap();
    h.render().unwrap().save(dir.join("viewer-layout-error.png")).unwrap();
    // The next click on Metal lands.
    click_label(&mut h, "Metal 1");
    h.run_steps(2);
    assert_eq!(h.state().settings().material.f0.get(), 1.0);
    // A transmissive material (the note that F comes from the IOR).
    click_label(&mut h, "Glass");
    h.run_steps(2);
    assert!(h.state().settings().material.transmission.is_on());
    check(&h, "a transmissive material");
    click_label(&mut h, "Plastic");
    // The room, which turns its probe on (its fields are always there, enabled now).
    click_label(&mut h, "Room");
    settle(&mut h);
    h.run_steps(2);
    assert_eq!(
        h.state().environment().map(|e| e.label.as_str()),
        Some("builtin:room"),
        "{:?}",
        h.state().last_error()
    );
    assert!(h.state().settings().probe.local);
    check(&h, "the room's probe");
    // A model, whose name and warnings went under the buttons.
    if let Some(fox) = testdata::data("gltf/Fox/Fox.glb") {
        h.state_mut().load_model(&ctx, fox.display().to_string(), 0.0);
        support::wait_until(&mut h, (600, std::time::Duration::from_millis(20)), "the model", |a| {
            !a.is_loading()
        });
        h.run_steps(2);
        check(&h, "a model");
    }
    // The toast says the error until dismissed; a success clears it.
    click_label(&mut h, "Sky");
    settle(&mut h);
    h.run_steps(2);
    assert!(h.state().last_error().is_none(), "a success clears the error");
    check(&h, "the error cleared");
}

#[test]
fn every_section_in_one_tall_picture() {
    // For a person to look at (target/snapshots/viewer-panel.png): the whole panel, each
    // section with its Reset, in a window tall enough to need no scrolling.
    let Some(mut h) = viewer(ViewerOptions { fresh: true, ..Default::default() }) else { return };
    settle(&mut h);
    h.set_size(egui::vec2(1000.0, 1750.0));
    h.run_steps(4);
    let heading = |h: &egui_kittest::Harness<'static, envmap_viewer::ViewerApp>, name: &str| {
        h.get_by_label(name).rect()
    };
    let names = [
        "Environment",
        "Object",
        "Fresnel",
        "Material",
        "Lighting and display",
        "Refraction",
        "Scene and probes",
        "Camera",
        "Output",
        "Memory",
    ];
    let tops: Vec<f32> = names.iter().map(|n| heading(&h, n).top()).collect();
    assert!(tops.windows(2).all(|w| w[0] < w[1]), "sections out of order: {names:?} at {tops:?}");
    let bottom = h.state().view_rect().unwrap().bottom();
    assert!(*tops.last().unwrap() < bottom, "the Memory section is below the window ({tops:?}, {bottom})");
    let dir = envmap_testkit::snapshot::failure_dir();
    std::fs::create_dir_all(&dir).unwrap();
    h.render().unwrap().save(dir.join("viewer-panel.png")).unwrap();
}
