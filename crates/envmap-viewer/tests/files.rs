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

#[test]
fn a_render_over_the_memory_budget_is_refused_before_anything_is_allocated() {
    // Render… takes up to 16384 x 16384: 16 GB of samples and read-back at 4x. The memory
    // budget is checked first, and nothing is written.
    let tmp = tempfile::tempdir().unwrap();
    let opts = ViewerOptions { screenshot_dir: Some(tmp.path().to_path_buf()), ..Default::default() };
    let Some(mut h) = viewer(opts) else { return };
    settle(&mut h);
    let s = h.state_mut().settings_mut();
    s.memory_budget = 64 << 20;
    s.render_size = [4000, 4000];
    click_label(&mut h, "Render…");
    h.run_steps(3);
    h.get_by_role_and_label(egui::accesskit::Role::Button, "Render").click();
    h.run_steps(3);
    let e = h.state().last_error().unwrap_or_default().to_string();
    assert!(
        e.contains("a 4000x4000 picture takes about 915.5 MiB to make, over the memory budget of 64 MiB"),
        "{e}"
    );
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0, "nothing written");
    // Within the budget, the same window writes its picture.
    h.state_mut().settings_mut().render_size = [64, 48];
    click_label(&mut h, "Render…");
    h.run_steps(3);
    h.get_by_role_and_label(egui::accesskit::Role::Button, "Render").click();
    h.run_steps(3);
    let img = image::open(tmp.path().join("envmap-render-0001.png")).unwrap();
    assert_eq!((img.width(), img.height()), (64, 48));
}

#[test]
fn a_scene_files_other_models_load_with_its_first() {
    let boxed = envmap_testkit::data::data("gltf/BoxTextured/BoxTextured.glb").unwrap();
    let text = format!(
        "[[objects]]\nshape = \"model\"\nmodel = {0:?}\nposition = [-1.2, 0.0, 0.0]\n\
         [[objects]]\nshape = \"model\"\nmodel = {0:?}\nposition = [1.2, 0.0, 0.0]\n",
        boxed.display().to_string()
    );
    let file = envmap_core::scene_file::parse(&text, std::path::Path::new(".")).unwrap();
    let options = ViewerOptions {
        fresh: true,
        base_scene: Some(file.scene.clone()),
        model: file.model.as_ref().map(|p| p.display().to_string()),
        more_models: file.more_models.clone(),
        ..Default::default()
    };
    let Some(mut h) = viewer(options) else { return };
    settle(&mut h);
    support::wait_until(&mut h, (600, std::time::Duration::from_millis(20)), "the models", |a| {
        a.settings().object == envmap_viewer::ObjectChoice::Model
    });
    // One mesh of both, each its own primitive: "a.glb + b.glb".
    let info = h.state().model_info().unwrap_or_default().to_string();
    assert_eq!(info.matches("BoxTextured.glb").count(), 2, "{info} ({:?})", h.state().last_error());
}
