//! envmap-viewer: the interactive front end, on the desktop and (later) in the browser.
//!
//! An eframe app whose central area is the 3D view, drawn by envmap-render through
//! egui-wgpu's paint callback on the one device egui already has ([`gpu_view`]). The
//! side panel holds the environment, object, Fresnel (presets and an F0 slider),
//! material, light and camera controls; a compare mode shows F0 0.04, 0.1 and 1.0 and
//! environment mapping off side by side. Environments load on a worker thread while the
//! old one stays on screen, and the settings persist between runs.

pub mod app;
pub mod frame_sync;
pub mod gpu_view;
pub mod loader;
pub mod settings;
#[cfg(target_arch = "wasm32")]
pub mod web;

pub use app::{EnvInfo, ViewerApp, ViewerOptions};
pub use envmap_core::SceneChoices;
pub use settings::{ObjectChoice, Settings};

/// The eframe options the viewer runs with: wgpu, and the device limits envmap needs.
#[cfg(not(target_arch = "wasm32"))]
pub fn native_options() -> eframe::NativeOptions {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = std::sync::Arc::new(|adapter| wgpu::DeviceDescriptor {
        label: Some("envmap viewer"),
        required_limits: envmap_render::gpu::required_limits(adapter),
        ..Default::default()
    });
    eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([1280.0, 800.0]).with_title("envmap"),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: egui_wgpu::WgpuConfiguration {
            wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Open the viewer window and run until it is closed.
#[cfg(not(target_arch = "wasm32"))]
pub fn run_native(options: ViewerOptions) -> Result<(), String> {
    eframe::run_native(
        "envmap",
        native_options(),
        Box::new(move |cc| Ok(Box::new(ViewerApp::new(cc, options)))),
    )
    .map_err(|e| e.to_string())
}
