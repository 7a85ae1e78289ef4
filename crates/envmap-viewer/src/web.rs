//! The browser entry point, and a small JavaScript API for pages and tests.
//!
//! `index.html` creates a [`WebHandle`], calls `start(canvas, forceWebgl2, fresh)`, and keeps it
//! as `window.envmap`. WebGPU is used where the browser offers it, WebGL2 otherwise (or
//! always, with `forceWebgl2`). The other methods drive the same app state as the UI:
//!
//! - `state()`: a JSON string `{frames, f0, envMapping, localProbe, truth, env, loading, warming, error, backend,
//!   view: [x, y, w, h] (CSS pixels), skyBehindCamera: [r, g, b], probe}`, where `probe`
//!   is the ray a click on the object inspects (`{face, uv, cosTheta, f, n, v, r, lo}`)
//!   or null;
//! - `setF0(value)`, `setEnvMapping(on)`, `setCamera(yaw, pitch, distance)`,
//!   `loadEnvironment("builtin:debug")`, and `redraw()` (egui draws only on change);
//! - `setSidePanel(shown)`, `setSkybox(on)`, `setObject("sphere" | "cube" | "none")`,
//!   `setContinuous(on)` (redraw every frame), `setLayers(on)`;
//! - `setResolution(scale, auto)`: the resolution scale (the bench page's `&scale=`);
//! - `addProbe(x, y, z, half)`: a reflection probe with a box `half` each way, and
//!   `bakeProbes()`: *Bake probes here* (`state().probes`, `probesDrawn`, `probeNote`);
//! - `openExample(name)`: one of the Examples menu's files, fetched from beside the page
//!   (`state().openFiles` is where the "Open files…" button is, in CSS pixels, for a test
//!   to click it; `state().status` the status line's message);
//! - `startBench(frames, warmup)` and `benchResult()`: the benchmark (see `app::bench`),
//!   its result as JSON `{frames, median_ms, p95_ms, min_ms, max_ms, pixel, error}`, or
//!   null while it runs.

use crate::ViewerApp;
use wasm_bindgen::prelude::*;

/// The viewer running on a canvas.
#[wasm_bindgen]
pub struct WebHandle {
    runner: eframe::WebRunner,
}

#[wasm_bindgen]
impl WebHandle {
    /// A handle that is not yet running.
    #[wasm_bindgen(constructor)]
    #[allow(clippy::new_without_default)]
    pub fn new() -> Self {
        eframe::WebLogger::init(log::LevelFilter::Warn).ok();
        WebHandle { runner: eframe::WebRunner::new() }
    }

    /// Start the viewer on `canvas`; with `force_webgl2`, never use WebGPU; with `fresh`,
    /// ignore the settings remembered from the last visit (the benchmark's default scene).
    pub async fn start(
        &self,
        canvas: web_sys::HtmlCanvasElement,
        force_webgl2: bool,
        fresh: bool,
    ) -> Result<(), JsValue> {
        let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
        setup.instance_descriptor.backends = if force_webgl2 {
            wgpu::Backends::GL
        } else {
            wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL
        };
        setup.device_descriptor = std::sync::Arc::new(|adapter| wgpu::DeviceDescriptor {
            label: Some("envmap viewer"),
            required_limits: envmap_render::gpu::required_limits(adapter),
            ..Default::default()
        });
        let options = eframe::WebOptions {
            wgpu_options: egui_wgpu::WgpuConfiguration {
                wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
                ..Default::default()
            },
            ..Default::default()
        };
        // The canvas's size, so that the first frame's pipelines are made at once.
        let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio()) as f32;
        let screen = ([canvas.client_width() as f32, canvas.client_height() as f32], dpr);
        self.runner
            .start(
                canvas,
                options,
                Box::new(move |cc| {
                    Ok(Box::new(ViewerApp::new(
                        cc,
                        crate::ViewerOptions { fresh, screen: Some(screen), ..Default::default() },
                    )))
                }),
            )
            .await
    }

    /// Whether the app has panicked (the page then shows an error).
    #[wasm_bindgen(js_name = hasPanicked)]
    pub fn has_panicked(&self) -> bool {
        self.runner.has_panicked()
    }

    /// The app's state as JSON (see the module docs).
    pub fn state(&self) -> Result<String, JsValue> {
        let app = self.app()?;
        let s = app.settings();
        let view = app.view_rect().map(|r| [r.min.x, r.min.y, r.width(), r.height()]);
        let json = serde_json::json!({
            "frames": app.frames(),
            "f0": s.material.f0.get(),
            "envMapping": s.material.env_mapping,
            // Reflections and the skybox box-projected from the local probe.
            "localProbe": s.probe.local,
            // Objects in the scene (the main one included), and dynamic reflections.
            "objects": s.props.len() + usize::from(s.object != crate::ObjectChoice::None),
            "dynamic": s.dynamic.on,
            // Reflection probes: how many, and whether their cubes light the scene.
            "probes": s.probes.len(),
            "probesDrawn": app.probes_drawn(),
            "bakingProbes": app.baking_probes(),
            "probeNote": app.probe_note(),
            // The comparison with the ray-traced truth, once computed: its pictures'
            // captions and measured lines, or its error.
            "truth": app.truth().map(|t| match t {
                Ok((captions, lines)) => serde_json::json!({ "captions": captions, "lines": lines }),
                Err(e) => serde_json::json!({ "error": e }),
            }),
            "env": app.environment().map(|e| e.label.clone()),
            "loading": app.is_loading(),
            "warming": app.is_warming(),
            // The 3D view drawn straight into egui's pass (else into a texture, blitted).
            "drawnIntoPass": app.drawn_into_pass(),
            "error": app.last_error(),
            "status": app.status(),
            "resolutionScale": app.resolution_scale(),
            "openFiles": app.open_files_rect().map(|r| [r.center().x, r.center().y]),
            "backend": app.backend(),
            "view": view,
            "skyBehindCamera": app.sky_behind_camera(),
            // The inspected ray (a click on the object), if any.
            "probe": app.probe().map(|p| serde_json::json!({
                "face": p.face.label(),
                "uv": [p.uv.x, p.uv.y],
                "cosTheta": p.cos_theta,
                "f": p.f,
                "n": p.n.to_array(),
                "v": p.v.to_array(),
                "r": p.r.to_array(),
                "lo": p.l_o.to_array(),
            })),
        });
        Ok(json.to_string())
    }

    /// Ask for a new frame (the viewer otherwise draws only when something changes).
    pub fn redraw(&self) -> Result<(), JsValue> {
        self.app()?.request_repaint();
        Ok(())
    }

    /// Set F0 (0 to 1), as the slider does.
    #[wasm_bindgen(js_name = setF0)]
    pub fn set_f0(&self, value: f32) -> Result<(), JsValue> {
        let f0 = envmap_core::F0::new(value).map_err(|e| JsValue::from_str(&e.to_string()))?;
        let mut app = self.app()?;
        app.settings_mut().material.f0 = f0;
        app.request_repaint();
        Ok(())
    }

    /// Turn environment mapping on or off.
    #[wasm_bindgen(js_name = setEnvMapping)]
    pub fn set_env_mapping(&self, on: bool) -> Result<(), JsValue> {
        let mut app = self.app()?;
        app.settings_mut().material.env_mapping = on;
        app.request_repaint();
        Ok(())
    }

    /// Place the camera (degrees, degrees, distance).
    #[wasm_bindgen(js_name = setCamera)]
    pub fn set_camera(&self, yaw: f32, pitch: f32, distance: f32) -> Result<(), JsValue> {
        let mut app = self.app()?;
        let cam =
            envmap_core::OrbitCamera { yaw_deg: yaw, pitch_deg: pitch, distance, ..app.settings().camera };
        cam.validate().map_err(|e| JsValue::from_str(&e.to_string()))?;
        app.settings_mut().camera = cam;
        app.request_repaint();
        Ok(())
    }

    /// Set the memory budget for loads, in bytes (clamped to what the settings accept).
    #[wasm_bindgen(js_name = setMemoryBudget)]
    pub fn set_memory_budget(&self, bytes: f64) -> Result<(), JsValue> {
        let mut app = self.app()?;
        let (lo, hi) = crate::Settings::MEMORY_BUDGET_RANGE;
        app.settings_mut().memory_budget = (bytes.max(0.0) as u64).clamp(lo, hi);
        Ok(())
    }

    /// Load `builtin:sky`, `builtin:debug` or `builtin:room`.
    #[wasm_bindgen(js_name = loadEnvironment)]
    pub fn load_environment(&self, spec: String) -> Result<(), JsValue> {
        self.app()?.request_load(spec);
        Ok(())
    }

    /// Draw the 3D view at `scale` of its pixels (0.25 to 1), and whether to lower it by
    /// itself while frames are slow (the benchmark fixes it).
    #[wasm_bindgen(js_name = setResolution)]
    pub fn set_resolution(&self, scale: f32, auto: bool) -> Result<(), JsValue> {
        let mut app = self.app()?;
        let s = app.settings_mut();
        s.resolution_scale = if scale.is_finite() { scale.clamp(0.25, 1.0) } else { 1.0 };
        s.auto_resolution = auto;
        app.request_repaint();
        Ok(())
    }

    /// Open one of the bundled examples by its name in the Examples menu.
    #[wasm_bindgen(js_name = openExample)]
    pub fn open_example(&self, name: String) -> Result<(), JsValue> {
        self.app()?.open_example(&name).map_err(|e| JsValue::from_str(&e))
    }

    /// Open the comparison with the ray-traced truth (builtin:room), as the panel's button
    /// does; `state().truth` reports it once computed.
    #[wasm_bindgen(js_name = compareWithTruth)]
    pub fn compare_with_truth(&self) -> Result<(), JsValue> {
        self.app()?.compare_with_truth();
        Ok(())
    }

    /// Close the comparison's window.
    #[wasm_bindgen(js_name = closeTruth)]
    pub fn close_truth(&self) -> Result<(), JsValue> {
        self.app()?.close_truth();
        Ok(())
    }

    /// Show or hide the side panel.
    #[wasm_bindgen(js_name = setSidePanel)]
    pub fn set_side_panel(&self, shown: bool) -> Result<(), JsValue> {
        let mut app = self.app()?;
        app.settings_mut().side_panel = shown;
        app.request_repaint();
        Ok(())
    }

    /// The skybox on or off.
    #[wasm_bindgen(js_name = setSkybox)]
    pub fn set_skybox(&self, on: bool) -> Result<(), JsValue> {
        let mut app = self.app()?;
        app.settings_mut().skybox = on;
        app.request_repaint();
        Ok(())
    }

    /// The object: "sphere", "cube" or "none".
    #[wasm_bindgen(js_name = setObject)]
    pub fn set_object(&self, name: String) -> Result<(), JsValue> {
        let choice = match name.as_str() {
            "sphere" => crate::ObjectChoice::Sphere,
            "cube" => crate::ObjectChoice::Cube,
            "none" => crate::ObjectChoice::None,
            other => return Err(JsValue::from_str(&format!("no object {other:?}: sphere, cube or none"))),
        };
        let mut app = self.app()?;
        app.settings_mut().object = choice;
        app.request_repaint();
        Ok(())
    }

    /// Add an object to the scene beside the others: "sphere", "cube" or "plane", as the
    /// Scene section's buttons do.
    #[wasm_bindgen(js_name = addObject)]
    pub fn add_object(&self, name: String) -> Result<(), JsValue> {
        let shape = envmap_core::Shape::parse(&name)
            .ok_or_else(|| JsValue::from_str(&format!("no shape {name:?}: sphere, cube or plane")))?;
        let mut app = self.app()?;
        app.add_object(shape);
        app.request_repaint();
        Ok(())
    }

    /// Add a reflection probe at (x, y, z), its proxy and influence boxes `half` each way,
    /// as the panel's *Add probe* does (its cube not baked yet).
    #[wasm_bindgen(js_name = addProbe)]
    pub fn add_probe(&self, x: f32, y: f32, z: f32, half: f32) -> Result<(), JsValue> {
        let at = glam::Vec3::new(x, y, z);
        let probe = envmap_core::ReflectionProbe::in_box(at, at - half, at + half, 0.0);
        probe.validate().map_err(|e| JsValue::from_str(&e.to_string()))?;
        let mut app = self.app()?;
        app.settings_mut().probes.push(probe);
        app.request_repaint();
        Ok(())
    }

    /// Capture the probes' cube maps on the GPU, as *Bake probes here* does.
    #[wasm_bindgen(js_name = bakeProbes)]
    pub fn bake_probes(&self) -> Result<(), JsValue> {
        let mut app = self.app()?;
        app.ask_probe_bake();
        app.request_repaint();
        Ok(())
    }

    /// Dynamic reflections on or off: the main object reflects the others.
    #[wasm_bindgen(js_name = setDynamic)]
    pub fn set_dynamic(&self, on: bool) -> Result<(), JsValue> {
        let mut app = self.app()?;
        app.settings_mut().dynamic.on = on;
        app.request_repaint();
        Ok(())
    }

    /// Redraw every frame (on), or only on change (off, the default).
    #[wasm_bindgen(js_name = setContinuous)]
    pub fn set_continuous(&self, on: bool) -> Result<(), JsValue> {
        self.app()?.set_continuous(on);
        Ok(())
    }

    /// Layered frames on (the default) or off (every frame one multisampled pass).
    #[wasm_bindgen(js_name = setLayers)]
    pub fn set_layers(&self, on: bool) -> Result<(), JsValue> {
        self.app()?.set_layers(on);
        Ok(())
    }

    /// Time `frames` frames after `warmup` untimed ones; see `benchResult`.
    #[wasm_bindgen(js_name = startBench)]
    pub fn start_bench(&self, frames: u32, warmup: u32) -> Result<(), JsValue> {
        self.app()?.start_bench(frames as usize, warmup as usize);
        Ok(())
    }

    /// The benchmark's result as JSON, or null while it runs (or before it started).
    #[wasm_bindgen(js_name = benchResult)]
    pub fn bench_result(&self) -> Result<Option<String>, JsValue> {
        let app = self.app()?;
        Ok(app.bench_result().map(|r| serde_json::to_string(r).unwrap_or_default()))
    }

    /// Stop the viewer and release the canvas.
    pub fn destroy(&self) {
        self.runner.destroy();
    }

    fn app(&self) -> Result<std::cell::RefMut<'_, ViewerApp>, JsValue> {
        self.runner.app_mut::<ViewerApp>().ok_or_else(|| JsValue::from_str("the viewer is not running"))
    }
}
