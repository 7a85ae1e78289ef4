//! The viewer driven as a user would, with egui_kittest rendering through wgpu (lavapipe
//! in CI): buttons and sliders change the app state, and the rendered 3D view changes
//! the way the physics says.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use support::{click_at, click_label, dist, scene_options, settle, view_centre, viewer, wait_for_truth};

use envmap_testkit::data as testdata;

use egui_kittest::kittest::Queryable;
use envmap_core::{F0, LoadOptions, OrbitCamera, load_environment};
use envmap_viewer::{SceneChoices, ViewerOptions};

#[test]
fn f0_presets_and_slider_change_state_and_picture() {
    let Some(mut h) = viewer(ViewerOptions::default()) else { return };
    // Look straight at the sphere from the default distance, head-on.
    h.state_mut().settings_mut().camera =
        OrbitCamera { yaw_deg: 0.0, pitch_deg: 10.0, ..OrbitCamera::default() };
    h.run_steps(2);

    click_label(&mut h, "Metal 1");
    h.run_steps(2);
    assert_eq!(h.state().settings().material.f0, F0::METAL);
    let metal = view_centre(&mut h);

    click_label(&mut h, "Dielectric 0.04");
    h.run_steps(2);
    assert_eq!(h.state().settings().material.f0, F0::DIELECTRIC);
    let dielectric = view_centre(&mut h);

    // At the sphere's centre the mirror shows the sky behind the camera.
    let sky = load_environment("builtin:sky", &LoadOptions::default()).unwrap();
    let cam = h.state().settings().camera;
    let behind = envmap_core::color::linear_to_srgb8(sky.sample((cam.eye() - cam.target).normalize()));
    assert!(
        dist(metal, behind) < 0.5 * dist(dielectric, behind),
        "metal {metal:?} should show the environment {behind:?} far more than dielectric {dielectric:?}"
    );
    // The dielectric shows the red base colour.
    assert!(dielectric[0] > dielectric[2] + 50, "{dielectric:?}");

    // The slider sets any value in between.
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "F0").set_value_accesskit(0.5);
    h.run_steps(2);
    assert!(
        (h.state().settings().material.f0.get() - 0.5).abs() < 1e-3,
        "{}",
        h.state().settings().material.f0
    );
    let half = view_centre(&mut h);
    assert!(dist(half, behind) < dist(dielectric, behind) && dist(half, behind) > dist(metal, behind));

    // Keyboard presets.
    h.key_press(egui::Key::Num3);
    h.run_steps(2);
    assert_eq!(h.state().settings().material.f0, F0::METAL);
    // Environment mapping off: Phong only, the red comes back.
    click_label(&mut h, "Environment mapping");
    h.run_steps(2);
    assert!(!h.state().settings().material.env_mapping);
    let off = view_centre(&mut h);
    assert!(off[0] > off[2] + 50, "{off:?}");
}

#[test]
fn bad_file_shows_the_error_and_keeps_the_environment() {
    let Some(mut h) = viewer(ViewerOptions::default()) else { return };
    let before = h.state().environment().cloned().expect("builtin:sky is loaded at start");
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("broken.png");
    std::fs::write(&bad, b"not a png at all").unwrap();
    let ctx = h.ctx.clone();
    h.state_mut().load(&ctx, bad.display().to_string(), 0.0);
    settle(&mut h);
    let err = h.state().last_error().expect("an error is shown").to_string();
    assert!(err.contains("broken.png"), "{err}");
    assert_eq!(h.state().environment(), Some(&before), "the previous environment stays");
    // The message is on screen: in the status line and the toast, not among the controls.
    assert_eq!(h.get_all_by_label_contains("broken.png").count(), 2);

    // A good one replaces it, and the error goes.
    h.state_mut().load(&ctx, "builtin:debug".into(), 0.0);
    settle(&mut h);
    assert_eq!(h.state().environment().unwrap().label, "builtin:debug");
    assert!(h.state().last_error().is_none());
}

#[test]
fn real_environment_loads_and_compare_mode_shows_four_views() {
    let Some(creek) = testdata::data("cubemaps/Creek") else { return };
    let Some(mut h) = viewer(ViewerOptions { env: Some(creek.display().to_string()), ..Default::default() })
    else {
        return;
    };
    settle(&mut h);
    let env = h.state().environment().unwrap().clone();
    assert_eq!((env.size, env.hdr), (512, false), "{env:?}");
    click_label(&mut h, "Compare F0 0.04 / 0.1 / 1.0 / no envmap");
    h.run_steps(2);
    assert!(h.state().settings().compare);
    for label in ["Dielectric F0 0.04", "Moderate F0 0.1", "Metal F0 1", "Environment mapping off"] {
        h.get_by_label(label);
    }
    let img = h.render().unwrap();
    let rect = h.state().view_rect().unwrap();
    let ppp = img.width() as f32 / 1000.0;
    // A 2 × 2 grid: dielectric, moderate / metal, no envmap.
    let pane_centre = |i: usize| {
        let (w, hgt) = (rect.width() / 2.0, rect.height() / 2.0);
        let x = rect.left() + w * ((i % 2) as f32 + 0.5);
        let y = rect.top() + hgt * ((i / 2) as f32 + 0.5);
        let p = img.get_pixel((x * ppp) as u32, (y * ppp) as u32).0;
        [p[0], p[1], p[2]]
    };
    let panes: Vec<[u8; 3]> = (0..4).map(pane_centre).collect();
    // Dielectric and no-envmap are red; metal is not.
    assert!(panes[0][0] > panes[0][2] + 40, "{panes:?}");
    assert!(panes[3][0] > panes[3][2] + 40, "{panes:?}");
    assert!(dist(panes[2], panes[0]) > 40.0, "metal differs from dielectric: {panes:?}");
}

#[test]
fn options_open_the_viewer_in_that_state_and_screenshots_never_overwrite() {
    let tmp = tempfile::tempdir().unwrap();
    let opts = ViewerOptions {
        env: Some("builtin:debug".into()),
        scene: SceneChoices {
            object: Some(Some(envmap_core::Shape::Cube)),
            f0: Some(F0::METAL),
            ..Default::default()
        },
        screenshot_dir: Some(tmp.path().to_path_buf()),
        ..Default::default()
    };
    let Some(mut h) = viewer(opts) else { return };
    settle(&mut h);
    assert_eq!(h.state().environment().unwrap().label, "builtin:debug");
    assert_eq!(h.state().settings().object, envmap_viewer::ObjectChoice::Cube);
    assert_eq!(h.state().settings().material.f0, F0::METAL);
    // Two screenshots: two numbered files of the view's size, the first untouched.
    h.key_press(egui::Key::F12);
    h.run_steps(2);
    let first = tmp.path().join("envmap-0001.png");
    let bytes = std::fs::read(&first).unwrap();
    // The button sits low in the side panel: scroll to it as a user would, and let the
    // scrolling settle before clicking.
    h.get_by_label("Screenshot (F12)").scroll_to_me();
    h.run();
    click_label(&mut h, "Screenshot (F12)");
    h.run();
    let second = tmp.path().join("envmap-0002.png");
    assert!(second.exists());
    assert_eq!(std::fs::read(&first).unwrap(), bytes);
    let img = image::open(&second).unwrap();
    let rect = h.state().view_rect().unwrap();
    assert_eq!((img.width(), img.height()), (rect.width().round() as u32, rect.height().round() as u32));
    // Shrinking the window to nothing does not crash.
    h.set_size(egui::vec2(1.0, 1.0));
    h.run_steps(2);
    h.set_size(egui::vec2(800.0, 500.0));
    h.run_steps(2);
}

#[test]
fn files_handed_over_in_memory_load_as_the_browser_does() {
    // The browser passes picked and dropped files as bytes; the same path runs here.
    let Some(mut h) = viewer(ViewerOptions::default()) else { return };
    let cube = envmap_core::builtin::debug(32);
    let mut png = Vec::new();
    cube.to_layout_image(envmap_core::Layout::VerticalCross)
        .unwrap()
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let ctx = h.ctx.clone();
    let files = envmap_viewer::loader::Source::Files(vec![("cross.png".into(), png)]);
    h.state_mut().load_source(&ctx, files, 0.0);
    settle(&mut h);
    let env = h.state().environment().unwrap();
    assert_eq!((env.label.as_str(), env.size), ("cross.png", 32));
    // Three loose faces are not a cube map: the error says so and the cube stays.
    let face = |name: &str| {
        let mut b = Vec::new();
        cube.face_image(envmap_core::Face::PosX)
            .write_to(&mut std::io::Cursor::new(&mut b), image::ImageFormat::Png)
            .unwrap();
        (name.to_string(), b)
    };
    let three =
        envmap_viewer::loader::Source::Files(vec![face("posx.png"), face("negx.png"), face("posy.png")]);
    h.state_mut().load_source(&ctx, three, 0.0);
    settle(&mut h);
    assert!(h.state().last_error().unwrap().contains("missing cube face -Y"), "{:?}", h.state().last_error());
    assert_eq!(h.state().environment().unwrap().label, "cross.png");
}

#[test]
fn models_open_as_the_object_and_are_framed() {
    let Some(dir) = testdata::data("gltf") else { return };
    let fox = dir.join("Fox/Fox.glb");
    let Some(mut h) = viewer(ViewerOptions { model: Some(fox.display().to_string()), ..Default::default() })
    else {
        return;
    };
    // The load is queued for the first frame; wait for it.
    h.run_steps(2);
    settle(&mut h);
    assert_eq!(h.state().settings().object, envmap_viewer::ObjectChoice::Model);
    assert!(h.state().model_info().unwrap().contains("576 triangles"), "{:?}", h.state().model_info());
    assert!(h.state().settings().material.f0_from_model, "a model suggests its own F0");
    // The camera frames the model: its target is the model's centre, far enough away.
    let m = envmap_core::model::load_model(&fox, &Default::default()).unwrap();
    let cam = h.state().settings().camera;
    assert!((cam.target - m.center()).length() < 1e-3 && cam.distance > 2.0 * m.radius(), "{cam:?}");
    // A preset overrides the model's F0; switching to the sphere re-frames it.
    click_label(&mut h, "Metal 1");
    h.run_steps(2);
    assert!(!h.state().settings().material.f0_from_model);
    click_label(&mut h, "Sphere");
    h.run_steps(2);
    assert_eq!(h.state().settings().camera.target, glam::Vec3::ZERO);
    assert!((h.state().settings().camera.distance - OrbitCamera::default().distance).abs() < 1e-4);
    // A bad model keeps what is on screen.
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("broken.glb");
    std::fs::write(&bad, b"glTF\x02\0\0\0\xff\xff\xff\xff").unwrap();
    let ctx = h.ctx.clone();
    h.state_mut().load_model(&ctx, bad.display().to_string(), 0.0);
    settle(&mut h);
    assert!(h.state().last_error().unwrap().contains("broken.glb"), "{:?}", h.state().last_error());
    assert_eq!(h.state().settings().object, envmap_viewer::ObjectChoice::Sphere);
}

#[test]
fn roughness_exposure_and_tone_mapper_controls_drive_the_picture() {
    let Some(mut h) = viewer(ViewerOptions {
        scene: SceneChoices { f0: Some(F0::METAL), ..Default::default() },
        ..Default::default()
    }) else {
        return;
    };
    h.state_mut().settings_mut().camera =
        OrbitCamera { yaw_deg: 0.0, pitch_deg: 10.0, ..OrbitCamera::default() };
    h.run_steps(2);
    let mirror = view_centre(&mut h);

    h.get_by_role_and_label(egui::accesskit::Role::Slider, "Roughness").set_value_accesskit(0.8);
    h.run_steps(2);
    assert!((h.state().settings().material.roughness - 0.8).abs() < 1e-3);
    let rough = view_centre(&mut h);
    assert!(dist(rough, mirror) > 5.0, "roughness 0.8 {rough:?} looks like the mirror {mirror:?}");

    // −2 EV with no tone mapping: a quarter of the linear radiance.
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "Exposure (EV)").set_value_accesskit(-2.0);
    h.run_steps(2);
    assert_eq!(h.state().settings().exposure, -2.0);
    let dark = view_centre(&mut h);
    let lin = |c: [u8; 3]| envmap_core::color::srgb8_to_linear(c);
    let ratio = lin(dark).element_sum() / lin(rough).element_sum();
    assert!((ratio - 0.25).abs() < 0.03, "−2 EV gave {ratio} of the radiance");

    // The tone mapper menu and the diffuse-IBL toggle reach the scene.
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Tone mapper").click_accesskit();
    h.run_steps(3);
    h.get_by_label_contains("ACES").click();
    h.run_steps(2);
    assert_eq!(h.state().settings().tonemap, envmap_core::tonemap::ToneMapper::AcesFitted);
    assert_eq!(h.state().settings().scene().tonemap, envmap_core::tonemap::ToneMapper::AcesFitted);
    let aces = view_centre(&mut h);
    assert!(dist(aces, dark) > 2.0, "ACES {aces:?} vs none {dark:?}");
    // Below the fold of the side panel since the refraction section came in.
    h.get_by_label("Diffuse light from the environment").scroll_to_me();
    h.run_steps(3);
    click_label(&mut h, "Diffuse light from the environment");
    h.run_steps(2);
    assert!(h.state().settings().scene().diffuse_ibl);
    // The cube-map convention: three.js's turns the environment by a half turn.
    let before = view_centre(&mut h);
    h.get_by_role_and_label(egui::accesskit::Role::ComboBox, "Cube-map convention").click_accesskit();
    h.run_steps(3);
    click_label(&mut h, "three.js");
    h.run_steps(3);
    assert_eq!(h.state().settings().scene().convention, envmap_core::Convention::ThreeJs);
    let turned = view_centre(&mut h);
    assert!(dist(turned, before) > 2.0, "three.js {turned:?} vs envmap {before:?}");
}

/// Diffuse light needs the environment's spherical harmonics, which only the CPU makes:
/// switching it on prepares them off the UI thread, the view draws without them
/// meanwhile, and then shows them, with no error on the way.
#[test]
fn diffuse_light_is_prepared_off_the_ui_thread_then_shown() {
    let Some(mut h) = viewer(ViewerOptions {
        scene: SceneChoices { f0: Some(F0::DIELECTRIC), ..Default::default() },
        ..Default::default()
    }) else {
        return;
    };
    h.state_mut().settings_mut().material.ambient = 1.0;
    h.run_steps(2);
    assert!(!h.state().is_preparing(), "a mirror-model scene needs nothing from the CPU");
    let constant = view_centre(&mut h);
    h.state_mut().settings_mut().diffuse_ibl = true;
    h.run_steps(1);
    assert!(h.state().is_preparing(), "the harmonics are prepared off the UI thread");
    for _ in 0..500 {
        if !h.state().is_preparing() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
        h.run_steps(1);
    }
    assert!(!h.state().is_preparing(), "the preparation finished");
    h.run_steps(2);
    let lit = view_centre(&mut h);
    assert!(dist(lit, constant) > 3.0, "irradiance {lit:?} looks like the constant ambient {constant:?}");
    assert_eq!(h.state().last_error(), None);
}

/// Rows of the hardening issue's review: an environment load and a model load shared one
/// slot, so `envmap --env x --object m.glb` never showed `x`; and a superseded load was
/// never cancelled. One slot per kind now, and the last request of a kind wins.
#[test]
fn environment_and_model_load_side_by_side_and_the_last_request_wins() {
    let (Some(gltf), Some(envs)) = (testdata::data("gltf"), testdata::data("cubemaps")) else { return };
    let fox = gltf.join("Fox/Fox.glb").display().to_string();
    let creek = envs.join("Creek").display().to_string();
    let opts = ViewerOptions { env: Some(creek.clone()), model: Some(fox), ..Default::default() };
    let Some(mut h) = viewer(opts) else { return };
    h.run_steps(2);
    settle(&mut h);
    assert_eq!(h.state().environment().unwrap().label, creek, "the environment asked for shows");
    assert!(h.state().model_info().unwrap().contains("576 triangles"), "{:?}", h.state().model_info());

    // Three environments asked for in a row: the last one shows, the others are dropped.
    let ctx = h.ctx.clone();
    let church = envs.join("SaintLazarusChurch").display().to_string();
    for spec in [church.clone(), "builtin:sky".to_string(), "builtin:debug".to_string()] {
        h.state_mut().load(&ctx, spec, 0.0);
    }
    settle(&mut h);
    assert_eq!(h.state().environment().unwrap().label, "builtin:debug");
    assert!(h.state().last_error().is_none(), "{:?}", h.state().last_error());

    // An environment over the memory budget is refused with a way on; the one shown stays.
    h.state_mut().settings_mut().memory_budget = 256 << 20;
    let tmp = tempfile::tempdir().unwrap();
    for f in ["posx", "negx", "posy", "negy", "posz", "negz"] {
        envmap_testkit::files::png_header_only(&tmp.path().join(format!("{f}.png")), 4096, 4096);
    }
    h.state_mut().load(&ctx, tmp.path().display().to_string(), 0.0);
    settle(&mut h);
    let e = h.state().last_error().unwrap_or_default().to_string();
    assert!(e.contains("over the memory budget of 256 MiB") && e.contains("--face-size 2048"), "{e}");
    assert_eq!(h.state().environment().unwrap().label, "builtin:debug");

    // A file on which the JPEG decoder panics (found by fuzzing): an error, and the
    // environment on screen stays.
    if let Some(crash) = testdata::data("fuzz-regressions/env_image/zune-jpeg-avx2-idct-panic.jpg") {
        let files =
            envmap_viewer::loader::Source::Files(vec![("crash.jpg".into(), std::fs::read(crash).unwrap())]);
        h.state_mut().load_source(&ctx, files, 0.0);
        settle(&mut h);
        // (Where the decoder takes another path than AVX2, the file may decode.)
        match h.state().last_error() {
            Some(e) => {
                assert!(e.starts_with("crash.jpg: cannot decode image"), "{e}");
                assert_eq!(h.state().environment().unwrap().label, "builtin:debug");
            }
            None => assert_eq!(h.state().environment().unwrap().label, "crash.jpg"),
        }
    }
}

/// A review finding of the hardening issue: device loss was not handled. Losing the
/// device (here: destroying it) shows why in the panel, and the view stops drawing
/// instead of failing on every frame.
#[test]
fn a_lost_device_is_reported() {
    let Some((mut h, device)) =
        support::viewer_on_own_device(ViewerOptions::default(), egui::vec2(800.0, 500.0))
    else {
        return;
    };
    h.run_steps(3);
    assert!(h.state().last_error().is_none(), "{:?}", h.state().last_error());
    device.destroy();
    // The loss is reported once the GPU has finished what was submitted before it.
    for _ in 0..100 {
        h.step();
        if h.state().last_error().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let e = h.state().last_error().unwrap_or_default().to_string();
    assert!(e.contains("GPU device was lost") && e.contains("restart the viewer"), "{e}");
}

#[test]
fn material_presets_make_the_sphere_clear_and_opaque_again() {
    let Some(mut h) = viewer(ViewerOptions::default()) else { return };
    h.state_mut().settings_mut().camera =
        OrbitCamera { yaw_deg: 0.0, pitch_deg: 10.0, ..OrbitCamera::default() };
    h.run_steps(2);
    let red = view_centre(&mut h);
    assert!(red[0] > red[2] + 50, "the default sphere is red: {red:?}");
    click_label(&mut h, "Glass");
    h.run_steps(2);
    let t = h.state().settings().material.transmission;
    assert!(t.is_on() && t.ior == 1.5, "{t:?}");
    assert!((h.state().settings().material.f0.get() - 0.04).abs() < 1e-6, "F0 follows the index");
    // Through the ball the world behind shows, turned over: not the red base colour.
    let glass = view_centre(&mut h);
    assert!(dist(glass, red) > 80.0, "glass {glass:?} still looks like the red plastic {red:?}");
    click_label(&mut h, "Water 1.33");
    h.run_steps(2);
    assert_eq!(h.state().settings().material.transmission.ior, 1.33);
    click_label(&mut h, "Plastic");
    h.run_steps(2);
    assert!(!h.state().settings().material.transmission.is_on());
    let back = view_centre(&mut h);
    assert!(back[0] > back[2] + 50, "plastic is opaque and red again: {back:?}");
}

#[test]
fn a_click_on_the_object_inspects_its_ray() {
    let Some(mut h) = viewer(ViewerOptions {
        scene: SceneChoices { f0: Some(F0::MODERATE), ..Default::default() },
        ..Default::default()
    }) else {
        return;
    };
    settle(&mut h);
    let rect = h.state().view_rect().unwrap();
    // Beside the object: nothing is picked, and the status line says why.
    click_at(&mut h, rect.left_top() + egui::vec2(10.0, 10.0));
    assert!(h.state().probe().is_none());
    h.get_by_label_contains("misses the object");
    // On the sphere, up and left of its centre (the readout opens on the right).
    let at = rect.center() + egui::vec2(-90.0, -40.0);
    click_at(&mut h, at);
    let p = *h.state().probe().expect("a ray on the sphere is inspected");
    assert!((p.point.length() - 1.0).abs() < 1e-3, "on the unit sphere: {}", p.point);
    assert!((p.r - (2.0 * p.n.dot(p.v) * p.n - p.v)).length() < 1e-4);
    let schlick = 0.1 + 0.9 * (1.0 - p.cos_theta).powi(5);
    assert!((p.f - schlick).abs() < 1e-4);
    // The readout names the face the lookup reads, as its file and in cube space, with
    // the world side it shows, and F.
    h.get_by_label("Inspect a ray");
    h.get_by_label_contains(&format!("{}: cube {}, world", p.face.file_name(), p.face.label()));
    h.get_by_label_contains("R = 2(N·V)N − V, world");
    h.get_by_label_contains(&format!("{:.4} (Schlick, F0 = 0.1)", p.f));
    // The arrows are drawn: R's magenta near the clicked point.
    let img = h.render().unwrap();
    let ppp = img.width() as f32 / 1000.0;
    let near = |x: f32, y: f32| {
        let mut found = 0;
        for dy in -60..=60 {
            for dx in -60..=60 {
                let (px, py) = ((x * ppp) as i32 + dx, (y * ppp) as i32 + dy);
                if px < 0 || py < 0 || px >= img.width() as i32 || py >= img.height() as i32 {
                    continue;
                }
                let c = img.get_pixel(px as u32, py as u32).0;
                if c[0] > 200 && c[1] < 110 && c[2] > 150 {
                    found += 1;
                }
            }
        }
        found
    };
    // Kept for a person to look at, like a snapshot test's actual image.
    let dir = envmap_testkit::snapshot::failure_dir();
    std::fs::create_dir_all(&dir).unwrap();
    img.save(dir.join("viewer-inspect.png")).unwrap();
    assert!(near(at.x, at.y) > 30, "no R arrow drawn near the click");
    // The numbers follow the material.
    h.state_mut().settings_mut().material.f0 = F0::METAL;
    h.run_steps(3);
    assert!((h.state().probe().unwrap().f - 1.0).abs() < 1e-6);
    // Esc closes it.
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    assert!(h.state().probe().is_none());
}

#[test]
fn the_room_turns_box_projection_on_and_the_toggle_changes_the_reflection() {
    let Some(mut h) = viewer(ViewerOptions::default()) else { return };
    click_label(&mut h, "Metal 1");
    h.run_steps(2);
    assert!(!h.state().settings().probe.local, "distant by default");
    click_label(&mut h, "Room");
    h.run_steps(1);
    settle(&mut h);
    assert_eq!(h.state().environment().unwrap().label, "builtin:room");
    assert_eq!(h.state().settings().probe, envmap_core::LocalProbe::room(), "the room brings its probe");
    assert!(h.get_all_by_label("Captured at").next().is_some());
    let local = h.render().unwrap();
    // The walls move: the sphere shows them where its rays meet them, and the sky is the
    // room around the eye, not around the capture point.
    click_label(&mut h, "Distant");
    h.run_steps(2);
    assert!(!h.state().settings().probe.local);
    let distant = h.render().unwrap();
    // Compared over the 3D view only: the panel scrolls to the buttons clicked.
    let view = h.state().view_rect().unwrap();
    let changed = |a: &image::RgbaImage, b: &image::RgbaImage| {
        let ppp = a.width() as f32 / 1000.0;
        let (x0, y0) = ((view.min.x * ppp) as u32, (view.min.y * ppp) as u32);
        let (x1, y1) = ((view.max.x * ppp) as u32, (view.max.y * ppp) as u32);
        let mut n = 0;
        for y in y0..y1.min(a.height()) {
            for x in x0..x1.min(a.width()) {
                let (p, q) = (a.get_pixel(x, y), b.get_pixel(x, y));
                n += (0..3).any(|k| p[k].abs_diff(q[k]) > 24) as u32;
            }
        }
        n as f32 / ((x1 - x0) * (y1 - y0)) as f32
    };
    assert!(changed(&local, &distant) > 0.2, "{}", changed(&local, &distant));
    click_label(&mut h, "Box-projected");
    h.run_steps(2);
    assert!(h.state().settings().probe.local);
    assert!(changed(&h.render().unwrap(), &local) < 0.001, "back to the same picture");
    // Leaving the room turns the probe off.
    click_label(&mut h, "Sky");
    h.run_steps(1);
    settle(&mut h);
    assert_eq!(h.state().environment().unwrap().label, "builtin:sky");
    assert!(!h.state().settings().probe.local);
}

#[test]
fn the_truth_window_sets_both_lookups_beside_the_ray_tracer_with_their_error() {
    let Some(mut h) = viewer(ViewerOptions { env: Some("builtin:room".into()), ..ViewerOptions::default() })
    else {
        return;
    };
    settle(&mut h);
    click_label(&mut h, "Metal 1");
    h.run_steps(2);
    click_label(&mut h, "Compare with the ray-traced truth");
    h.run_steps(1);
    wait_for_truth(&mut h);
    let (captions, lines) = h.state().truth().expect("the comparison came back").unwrap();
    assert_eq!(captions.len(), 5, "{captions:?}");
    let mean = |name: &str| -> f32 {
        let l = lines.iter().find(|l| l.starts_with(name)).unwrap_or_else(|| panic!("{lines:?}"));
        l.split("mean FLIP ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap()
    };
    assert!(mean("distant") > 3.0 * mean("box-projected"), "{lines:?}");
    h.run_steps(2);
    h.get_by_label("ray traced (the truth)");
    // Again, from another view: it comes back for that one.
    h.state_mut().settings_mut().camera.yaw_deg = -30.0;
    click_label(&mut h, "Again, for this view");
    h.run_steps(1);
    assert!(h.state().truth().is_none(), "being computed again");
    wait_for_truth(&mut h);
    let (_, again) = h.state().truth().expect("the second comparison came back").unwrap();
    assert_ne!(again, lines, "another view measures differently");
}

#[test]
fn a_probe_chosen_at_start_survives_the_room_arriving() {
    let probe = envmap_core::ProbeChoices {
        local: Some(true),
        position: Some(glam::Vec3::new(0.5, 1.0, 0.0)),
        bounds: Some((glam::Vec3::new(-4.0, -1.0, -5.0), glam::Vec3::new(5.0, 4.0, 4.5))),
    };
    let options = ViewerOptions {
        env: Some("builtin:room".into()),
        scene: SceneChoices { probe, ..SceneChoices::default() },
        ..ViewerOptions::default()
    };
    let Some(mut h) = viewer(options) else { return };
    settle(&mut h);
    assert_eq!(h.state().environment().unwrap().label, "builtin:room");
    let p = h.state().settings().probe;
    assert!(p.local && p.min.x == -4.0 && p.max.z == 4.5 && p.position.x == 0.5, "{p:?}");
}

#[test]
fn a_scene_file_opens_its_objects_and_dynamic_reflections_follow_the_orbit() {
    let (file, options) = scene_options("two-spheres.toml");
    let Some(mut h) = viewer(options) else { return };
    settle(&mut h);
    assert_eq!(h.state().settings().props.len(), 1);
    assert!(h.state().settings().dynamic.on);
    click_label(&mut h, "2. sphere");
    h.run_steps(2);
    // The selected object's editor shows; add a cube, then remove it again.
    click_label(&mut h, "+ cube");
    h.run_steps(2);
    assert_eq!(h.state().settings().props.len(), 2);
    assert_eq!(h.state().settings().props[1].object.shape, envmap_core::Shape::Cube);
    click_label(&mut h, "Remove");
    h.run_steps(2);
    assert_eq!(h.state().settings().props.len(), 1);
    // Dynamic reflections off and on again change the mirror (it shows its neighbour).
    let with = h.render().unwrap();
    click_label(&mut h, "Dynamic reflections");
    h.run_steps(3);
    assert!(!h.state().settings().dynamic.on);
    let without = h.render().unwrap();
    let differ = with.pixels().zip(without.pixels()).filter(|(a, b)| a.0 != b.0).count();
    assert!(differ > 200, "dynamic reflections changed {differ} pixels");
    click_label(&mut h, "Dynamic reflections");
    h.run_steps(2);
    // The orbit moves object 2 round the main one, at its distance, and redraws.
    let centre = file.scene.object.unwrap().transform.translation;
    let before = h.state().settings().props[0].object.transform.translation;
    click_label(&mut h, "Orbit: object 2 circles the main one");
    for _ in 0..10 {
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.step();
    }
    let after = h.state().settings().props[0].object.transform.translation;
    assert!((after - before).length() > 1e-3, "{before} -> {after}");
    let r = |p: glam::Vec3| glam::Vec2::new(p.x - centre.x, p.z - centre.z).length();
    assert!((r(after) - r(before)).abs() < 1e-3, "the orbit keeps its radius");
}

#[test]
fn the_truth_window_sets_the_dynamic_lookup_beside_the_others() {
    let (_, options) = scene_options("two-spheres.toml");
    let Some(mut h) = viewer(options) else { return };
    settle(&mut h);
    click_label(&mut h, "Compare with the ray-traced truth");
    h.run_steps(1);
    wait_for_truth(&mut h);
    let (captions, lines) = h.state().truth().expect("the comparison came back").unwrap();
    // Distant, dynamic and exact (no box projection in a distant sky), the truth, three
    // errors.
    assert_eq!(captions.len(), 7, "{captions:?}");
    assert!(captions.iter().any(|c| c.starts_with("dynamic")), "{captions:?}");
    assert!(captions.iter().any(|c| c.starts_with("exact")), "{captions:?}");
    let mean = |name: &str| -> f32 {
        let l = lines.iter().find(|l| l.starts_with(name)).unwrap_or_else(|| panic!("{lines:?}"));
        l.split("mean FLIP ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap()
    };
    assert!(mean("distant") > 1.5 * mean("dynamic"), "{lines:?}");
    assert!(mean("dynamic") > mean("exact"), "{lines:?}");
}
