//! The ray inspector in the room, where world and cube space differ most visibly: the
//! readout names each vector's space, the box-projected lookup in world and in cube
//! space, and the face as its file with the world side it shows (the issue's row: "Face
//! -Z" beside a wall labelled "+Z"). The numbers are held to the renderer's own lookups
//! in envmap-core (`inspect::tests`); this checks what the window says.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use egui_kittest::kittest::Queryable;
use envmap_core::F0;
use envmap_viewer::{SceneChoices, ViewerOptions};
use support::{click_at, settle, viewer};

#[test]
fn in_the_room_the_readout_names_its_spaces() {
    let Some(mut h) = viewer(ViewerOptions {
        env: Some("builtin:room".into()),
        scene: SceneChoices {
            f0: Some(F0::METAL),
            probe: envmap_core::ProbeChoices { local: Some(true), ..Default::default() },
            ..Default::default()
        },
        fresh: true,
        ..Default::default()
    }) else {
        return;
    };
    settle(&mut h);
    let rect = h.state().view_rect().unwrap();
    click_at(&mut h, rect.center() + egui::vec2(-60.0, -30.0));
    let p = *h.state().probe().expect("a ray on the sphere is inspected");
    // The room's box projection: the lookup is not R.
    assert!((p.lookup - p.r).length() > 1e-3, "box-projected: {} against R {}", p.lookup, p.r);
    assert!(
        p.lookup.dot(p.face_world) > 0.5,
        "{} shows {}, the lookup is {}",
        p.face.file_name(),
        p.face_world,
        p.lookup
    );
    h.get_by_label_contains(", R box-projected");
    h.get_by_label_contains("= (x, y, −z)");
    h.get_by_label_contains(&format!("{}: cube {}, world", p.face.file_name(), p.face.label()));
    h.get_by_label_contains(&format!("{}, the face file read", p.face.file_name()));
    let img = h.render().unwrap();
    let dir = envmap_testkit::snapshot::failure_dir();
    std::fs::create_dir_all(&dir).unwrap();
    img.save(dir.join("viewer-inspect-room.png")).unwrap();
}
