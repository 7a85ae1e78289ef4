//! The truth window follows the view: an error it showed goes once a change removes its
//! cause (it kept a stale error after the material changed), and pictures made for an
//! older view say so.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use envmap_viewer::ViewerOptions;
use support::{click_label, settle, viewer, wait_for_truth};

#[test]
fn a_stale_error_goes_when_the_view_changes_and_old_pictures_say_so() {
    let Some(mut h) = viewer(ViewerOptions { fresh: true, ..Default::default() }) else { return };
    settle(&mut h);
    // Rough glass: the tracer follows no rough refraction, so the comparison fails.
    h.state_mut().settings_mut().material.transmission.weight = 1.0;
    h.state_mut().settings_mut().material.roughness = 0.3;
    h.run_steps(2);
    click_label(&mut h, "Compare with the ray-traced truth");
    h.run_steps(1);
    wait_for_truth(&mut h);
    let e = h.state().truth().unwrap().unwrap_err();
    assert!(e.contains("rough refraction"), "{e}");
    // Smooth again: the error was the roughness's, and goes without a click.
    h.state_mut().settings_mut().material.roughness = 0.0;
    h.run_steps(2);
    wait_for_truth(&mut h);
    let shown = h.state().truth().unwrap();
    assert!(shown.is_ok(), "the error stayed after the change: {shown:?}");
    // A change after the pictures: they stay, marked as the old view's.
    use egui_kittest::kittest::Queryable;
    assert!(h.query_by_label("the view has changed since these were made").is_none());
    // (Set directly: the window covers the panel's presets.)
    h.state_mut().settings_mut().material.f0 = envmap_core::F0::METAL;
    h.run_steps(2);
    h.get_by_label("the view has changed since these were made");
    assert!(h.state().truth().unwrap().is_ok(), "no new run for a change after a success");
}

#[test]
fn the_window_shows_how_far_the_comparison_has_come() {
    let Some(mut h) = viewer(ViewerOptions { env: Some("builtin:room".into()), ..Default::default() }) else {
        return;
    };
    settle(&mut h);
    h.state_mut().compare_with_truth();
    // A new window's first frame only sizes it.
    h.run_steps(3);
    use egui_kittest::kittest::Queryable;
    // The trace takes a few seconds here (a debug build): the bar is there while it runs.
    let bar = h.query_by_role(egui::accesskit::Role::ProgressIndicator);
    assert!(bar.is_some() || h.state().truth().is_some(), "no progress bar while the comparison runs");
    let dir = envmap_testkit::snapshot::failure_dir();
    std::fs::create_dir_all(&dir).unwrap();
    h.render().unwrap().save(dir.join("viewer-truth-progress.png")).unwrap();
    wait_for_truth(&mut h);
    assert!(h.state().truth().unwrap().is_ok());
    assert!(
        h.query_by_role(egui::accesskit::Role::ProgressIndicator).is_none(),
        "the bar goes with the result"
    );
}
