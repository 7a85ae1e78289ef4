//! What the viewer's test binaries share: a viewer in a harness (on a GPU, where there is
//! one), waiting for its background work, and reading and clicking its view.

#![allow(dead_code)]

use egui_kittest::Harness;
use envmap_viewer::{ViewerApp, ViewerOptions};

/// Whether a GPU adapter is there; where none is, a visible skip note (a failure under
/// CI) and false.
pub fn have_gpu() -> bool {
    match envmap_render::Gpu::headless() {
        Ok(_) => true,
        Err(e) => {
            envmap_testkit::skip(&e.to_string());
            false
        }
    }
}

/// Step the viewer, `pause` apart, until `done` says its background work has finished,
/// for at most `steps` steps; then two more.
pub fn wait_until(
    h: &mut Harness<'static, ViewerApp>,
    (steps, pause): (u32, std::time::Duration),
    what: &str,
    done: impl Fn(&ViewerApp) -> bool,
) {
    for _ in 0..steps {
        if done(h.state()) {
            break;
        }
        std::thread::sleep(pause);
        h.step();
    }
    assert!(done(h.state()), "{what} did not finish in time");
    h.run_steps(2);
}

/// A fresh viewer of `size` points in a harness on a device of its own, and that device
/// (to count its textures, or to lose it), or `None` where there is no GPU.
pub fn viewer_on_own_device(
    options: ViewerOptions,
    size: egui::Vec2,
) -> Option<(Harness<'static, ViewerApp>, wgpu::Device)> {
    if !have_gpu() {
        return None;
    }
    let rs =
        egui_kittest::wgpu::create_render_state(egui_kittest::wgpu::default_wgpu_setup(), Default::default());
    let device = rs.device.clone();
    let options = ViewerOptions { fresh: true, ..options };
    let mut h = Harness::builder()
        .with_size(size)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_eframe(move |cc| ViewerApp::new(cc, options));
    fixed_resolution(&mut h);
    Some((h, device))
}

/// A viewer in a wgpu-backed harness, or `None` (with a note) where no adapter exists
/// outside CI.
pub fn viewer(options: ViewerOptions) -> Option<Harness<'static, ViewerApp>> {
    if !have_gpu() {
        return None;
    }
    let options = ViewerOptions { fresh: true, ..options };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1000.0, 640.0))
        .wgpu()
        .build_eframe(move |cc| ViewerApp::new(cc, options));
    fixed_resolution(&mut h);
    h.run_steps(3);
    Some(h)
}

/// Every pixel, always: the harness's frames are a quarter of a second apart, which the
/// automatic resolution would take for a slow GPU (tests/resolution.rs tests it).
pub fn fixed_resolution(h: &mut Harness<'static, ViewerApp>) {
    h.state_mut().settings_mut().auto_resolution = false;
}

/// Wait (a bounded number of frames) for a background load to finish.
pub fn settle(h: &mut Harness<'static, ViewerApp>) {
    wait_until(h, (600, std::time::Duration::from_millis(20)), "the environment's load", |a| !a.is_loading());
}

/// The rendered colour at the centre of the 3D view.
pub fn view_centre(h: &mut Harness<'static, ViewerApp>) -> [u8; 3] {
    let img = h.render().unwrap();
    let rect = h.state().view_rect().expect("the view was drawn");
    let ppp = img.width() as f32 / 1000.0;
    let c = rect.center();
    let p = img.get_pixel((c.x * ppp) as u32, (c.y * ppp) as u32).0;
    [p[0], p[1], p[2]]
}

pub fn dist(a: [u8; 3], b: [u8; 3]) -> f32 {
    (0..3).map(|k| (a[k] as f32 - b[k] as f32).powi(2)).sum::<f32>().sqrt()
}

/// Click the primary button at `pos` (points) in the harness.
pub fn click_at(h: &mut Harness<'static, ViewerApp>, pos: egui::Pos2) {
    let button = |pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    h.input_mut().events.push(egui::Event::PointerMoved(pos));
    h.step();
    h.input_mut().events.push(button(true));
    h.step();
    h.input_mut().events.push(button(false));
    h.run_steps(3);
}

/// Wait (a bounded number of frames) for the comparison with the truth to come back.
pub fn wait_for_truth(h: &mut Harness<'static, ViewerApp>) {
    wait_until(h, (1000, std::time::Duration::from_millis(20)), "the truth", |a| a.truth().is_some());
}

/// An example scene file, and the options that open the viewer on it (as `envmap --scene`).
pub fn scene_options(name: &str) -> (envmap_core::scene_file::SceneFile, ViewerOptions) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes").join(name);
    let file = envmap_core::scene_file::load(&path).unwrap();
    let options = ViewerOptions {
        base_scene: Some(file.scene.clone()),
        camera: file.camera,
        env: file.environment.clone(),
        ..ViewerOptions::default()
    };
    (file, options)
}

/// Click the widget labelled `label`, scrolled into view first (the panel scrolls).
pub fn click_label(h: &mut Harness<'static, ViewerApp>, label: &str) {
    use egui_kittest::kittest::Queryable;
    h.get_by_label(label).scroll_to_me();
    // The scroll is animated: let it settle before the click.
    h.run_steps(20);
    h.get_by_label(label).click();
    // The click is taken on the next frame.
    h.run_steps(1);
}
