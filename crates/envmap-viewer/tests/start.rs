//! The start: told the window's size before its first frame (as the browser's page is),
//! the viewer makes that frame's pipelines at once, for the browser's GPU process to
//! compile while the page builds the frame (`ViewerGpu::premake`).

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;

use egui_kittest::Harness;
use envmap_viewer::gpu_view::ViewerGpu;
use envmap_viewer::{ViewerApp, ViewerOptions};
use support::have_gpu;

const SIZE: [f32; 2] = [1000.0, 640.0];

/// A viewer on a render state of its own, which the test reads the pipelines from.
fn started(screen: Option<([f32; 2], f32)>) -> (Harness<'static, ViewerApp>, egui_wgpu::RenderState) {
    let rs = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let options = ViewerOptions { fresh: true, screen, ..Default::default() };
    let h = Harness::builder()
        .with_size(egui::vec2(SIZE[0], SIZE[1]))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs.clone()))
        .build_eframe(move |cc| ViewerApp::new(cc, options));
    (h, rs)
}

fn pipelines(rs: &egui_wgpu::RenderState) -> usize {
    rs.renderer.read().callback_resources.get::<ViewerGpu>().expect("the viewer's GPU state").pipeline_count()
}

#[test]
fn the_first_frames_pipelines_are_made_before_it_and_no_others() {
    if !have_gpu() {
        return;
    }
    let (mut told, told_rs) = started(Some((SIZE, 1.0)));
    let (mut blind, blind_rs) = started(None);
    // Made at the start only when the size is known.
    let early = pipelines(&told_rs);
    assert!(early > 0, "no pipeline made before the first frame");
    assert_eq!(pipelines(&blind_rs), 0, "without a size nothing is made early");
    // The first frame then brings both to the same pipelines: the early ones were among
    // the frame's, none wasted; and it made none of its own (the warm-up waits for the
    // third frame). (A harness paints only when asked to render.)
    told.run_steps(1);
    blind.run_steps(1);
    told.render().unwrap();
    blind.render().unwrap();
    let (after_told, after_blind) = (pipelines(&told_rs), pipelines(&blind_rs));
    assert_eq!(after_told, after_blind, "the early pipelines were not the first frame's");
    assert!(told.state().frames() >= 1);
    assert_eq!(after_told, early, "the first frame made pipelines of its own");
    // The warm-up begins after the first frames.
    for _ in 0..3 {
        told.run_steps(1);
        told.render().unwrap();
    }
    assert!(pipelines(&told_rs) > early, "the warm-up did not begin");
}
