//! Files that open: the Examples menu, the path field (environments and models alike),
//! and, where no native dialog can be shown, a message and the keyboard handed to the
//! path field instead of nothing at all.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use egui_kittest::kittest::Queryable;
use envmap_viewer::ViewerOptions;
use support::{click_label, settle, viewer};

#[test]
fn the_examples_menu_opens_a_bundled_environment_and_model() {
    let Some(mut h) = viewer(ViewerOptions { fresh: true, ..Default::default() }) else { return };
    settle(&mut h);
    click_label(&mut h, "Examples");
    h.run_steps(2);
    h.get_by_label("Creek (six JPEG faces)").click();
    h.run_steps(2);
    settle(&mut h);
    h.run_steps(2);
    let env = h.state().environment().unwrap().label.clone();
    assert!(env.ends_with("cubemaps/Creek"), "{env} {:?}", h.state().last_error());
    click_label(&mut h, "Examples");
    h.run_steps(2);
    h.get_by_label("Box (glTF)").click();
    h.run_steps(2);
    support::wait_until(&mut h, (600, std::time::Duration::from_millis(20)), "the model", |a| {
        !a.is_loading()
    });
    assert!(h.state().model_info().is_some_and(|m| m.contains("Box.glb")), "{:?}", h.state().model_info());
    assert_eq!(h.state().settings().object, envmap_viewer::ObjectChoice::Model);
}

#[test]
fn the_path_field_opens_models_too() {
    let Some(mut h) = viewer(ViewerOptions { fresh: true, ..Default::default() }) else { return };
    settle(&mut h);
    let boxed = envmap_testkit::data::data("gltf/Box/Box.glb").unwrap();
    h.get_by_role(egui::accesskit::Role::TextInput).focus();
    h.run_steps(1);
    // Over what is there (builtin:sky): select all, then type.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run_steps(1);
    h.get_by_role(egui::accesskit::Role::TextInput).type_text(&boxed.display().to_string());
    h.run_steps(1);
    h.key_press(egui::Key::Enter);
    h.run_steps(2);
    support::wait_until(&mut h, (600, std::time::Duration::from_millis(20)), "the model", |a| {
        !a.is_loading()
    });
    assert!(
        h.state().model_info().is_some_and(|m| m.contains("Box.glb")),
        "a .glb typed in the path field opens as a model ({:?}, {:?})",
        h.state().model_info(),
        h.state().last_error()
    );
    assert_eq!(h.state().settings().object, envmap_viewer::ObjectChoice::Model);
    assert_eq!(h.state().environment().unwrap().label, "builtin:sky", "the environment stays");
}

#[test]
fn with_no_file_dialog_the_viewer_says_so_and_offers_the_path_field() {
    // Only where rfd can show nothing (no desktop session bus for the portal, no zenity):
    // elsewhere a real dialog would open and wait for a person.
    let session = std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some();
    let zenity = std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join("zenity").is_file()));
    if session || zenity {
        println!("note: a file dialog could open here (a session bus or zenity); not clicking Open file…");
        return;
    }
    let Some(mut h) = viewer(ViewerOptions { fresh: true, ..Default::default() }) else { return };
    settle(&mut h);
    click_label(&mut h, "Open file…");
    h.run_steps(2);
    let e = h.state().last_error().unwrap_or_default().to_string();
    assert!(e.contains("no file dialog can be shown here"), "{e}");
    assert!(h.ctx.text_edit_focused(), "the keyboard goes to the path field");
}
