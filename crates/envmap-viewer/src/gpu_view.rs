//! The 3D view inside egui: envmap-render drawing through egui-wgpu's paint callback.
//!
//! egui and envmap share one wgpu device. A layered frame (the object's rectangle
//! multisampled in a layer of its own, the sky at one sample) and a frame of the sky alone
//! are drawn straight into egui's render pass: `prepare` records the object's layer into
//! egui's own command encoder, and `paint` draws the sky and lays the layer over it
//! (`Renderer::draw_into`). Other frames (one multisampled pass: depth-tested scenes, an
//! object filling the view, the sky off) render in `prepare` into a texture of exactly the
//! view's pixel size, which `paint` blits into egui's pass. In the browser that blit cost
//! about 10 ms of a 90 ms frame. No second device, and no pixel goes through the CPU.

use crate::frame_sync::FrameSync;
use envmap_core::{Needs, OrbitCamera, PreparedEnvironment, Scene};
use envmap_render::headless::{OFFSCREEN_FORMAT, Offscreen};
use envmap_render::{Blitter, LayerFormat, Picture, RenderError, Renderer, RendererConfig};
use std::sync::{Arc, Mutex};

struct Slot {
    picture: Picture,
    size: (u32, u32),
    texture: Option<(wgpu::TextureView, wgpu::BindGroup)>,
    // The texture behind that view, for the benchmark's one-pixel readback.
    raw: Option<wgpu::Texture>,
    // Rendered this frame; a slot that failed to render is not painted.
    ready: bool,
    // Drawn straight into egui's pass this frame (Renderer::draw_into), not blitted.
    direct: bool,
    // Drawn smaller than its pane, filtered up (the resolution scale).
    scaled: bool,
    // For the benchmark's readback of a frame drawn into egui's pass: the view's middle
    // pixel drawn again, alone, into a texture of egui's format and the view's size.
    probe: Option<wgpu::Texture>,
}

/// Everything the viewer keeps on the GPU, stored in egui-wgpu's callback resources.
pub struct ViewerGpu {
    renderer: Renderer,
    blitter: Blitter,
    slots: Vec<Slot>,
    shot_picture: Picture,
    // Kept for warming up pipeline variants (Renderer::warm_up), one a frame.
    warm_picture: Picture,
    /// Whether variants remain to be warmed up: the app draws another frame while they do.
    pub warming: bool,
    /// Frames of the main view prepared so far: the app asks for a warming frame only
    /// while frames are being painted (a test harness may run the UI without painting).
    pub painted: u64,
    offscreen: Offscreen,
    // The benchmark's readback: one pixel of the main view, and whether it is in use.
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    sync_buffer: wgpu::Buffer,
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    sync_busy: Arc<std::sync::atomic::AtomicBool>,
    // WebGL2 (and GL) resolve buffer maps only when polled.
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    gl: bool,
    // egui's framebuffer format, which frames drawn into its pass are drawn in.
    target_format: wgpu::TextureFormat,
    /// "name (backend, type)" of the adapter.
    pub adapter: String,
    /// Errors from the callbacks and from wgpu, newest last, shown in the status line.
    pub errors: Arc<Mutex<Vec<String>>>,
    /// Why the device was lost, once it has been.
    pub lost: Arc<Mutex<Option<String>>>,
}

/// Frames of the main view drawn before the warm-up begins.
const WARM_AFTER_FRAMES: u64 = 2;

/// The object layer's format: in the browser one that SwiftShader draws faster than the
/// target's sRGB (see `RendererConfig::layers`), native the target's own.
fn layer_format(adapter: &wgpu::Adapter) -> LayerFormat {
    if !cfg!(target_arch = "wasm32") {
        LayerFormat::Target
    } else if adapter.get_info().backend == wgpu::Backend::Gl {
        LayerFormat::HalfFloat
    } else {
        LayerFormat::Samples
    }
}

impl ViewerGpu {
    /// Build the renderer on egui's device; `target_format` is egui's framebuffer format.
    pub fn new(
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target_format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
        let mut renderer = Renderer::new(
            adapter,
            device,
            queue,
            RendererConfig {
                target_format: OFFSCREEN_FORMAT,
                sample_count: Self::SAMPLES,
                layers: layer_format(adapter),
            },
        )?;
        // Interactive frames are layered: a fifth faster on lavapipe, the same picture but
        // for samples lying on edges (envmap_render::renderer).
        renderer.set_layers(true);
        renderer.draw_into_format(device, target_format);
        let blitter = Blitter::new(device, target_format, Blitter::raw_for(adapter, target_format))?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let lost = Arc::new(Mutex::new(None));
        // A GPU error or a lost device must reach the status line, not abort the viewer.
        envmap_render::gpu::watch_device(device, &lost, &errors);
        let shot_picture = renderer.new_picture(device);
        let sync_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("benchmark readback"),
            size: 256,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let warm_picture = renderer.new_picture(device);
        Ok(ViewerGpu {
            warm_picture,
            warming: true,
            painted: 0,
            sync_buffer,
            sync_busy: Arc::default(),
            gl: adapter.get_info().backend == wgpu::Backend::Gl,
            target_format,
            renderer,
            blitter,
            slots: Vec::new(),
            shot_picture,
            offscreen: Offscreen::default(),
            adapter: envmap_render::gpu::describe_adapter(&adapter.get_info()),
            errors,
            lost,
        })
    }

    /// Make the pipelines a first frame of `scene` from `camera` at `size` pixels draws
    /// with, drawing nothing. In the browser the GPU process then compiles them while the
    /// page is still busy with its own first frame (laying it out, compiling the code it
    /// runs for the first time), instead of after that frame is submitted.
    pub fn premake(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        camera: &OrbitCamera,
        size: (u32, u32),
    ) -> Result<(), RenderError> {
        self.renderer.prepare(&mut self.warm_picture, device, queue, scene, camera, size)?;
        self.renderer.prepare_into(&mut self.warm_picture, device, queue);
        Ok(())
    }

    /// Pipelines made so far (for the tests of [`ViewerGpu::premake`]).
    pub fn pipeline_count(&self) -> usize {
        self.renderer.pipeline_count()
    }

    /// Whether the main view's last frame was drawn straight into egui's pass.
    pub fn drawn_into_pass(&self) -> bool {
        self.slots.first().is_some_and(|s| s.ready && s.direct)
    }

    /// Show a prepared environment (or take the new parts of the one on screen); the old
    /// one stays if this fails. Nothing here waits for the GPU.
    pub fn set_environment(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        env: &PreparedEnvironment,
    ) -> Result<(), RenderError> {
        self.renderer.set_environment(device, queue, env).map(|_| ())
    }

    /// Give the renderer the cube maps of the scene's reflection probes (in its order), or
    /// none.
    pub fn set_probes(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        envs: &[&PreparedEnvironment],
    ) -> Result<(), RenderError> {
        self.renderer.set_probes(device, queue, envs)
    }

    /// Draw the probes' weights instead of the shading, or not (see
    /// `Renderer::set_probe_overlay`).
    pub fn set_probe_overlay(&mut self, on: bool) {
        self.renderer.set_probe_overlay(on);
    }

    /// What the CPU must prepare of an environment (HDR or not) to draw `scene` here.
    pub fn cpu_needs(&self, scene: &Scene, hdr: bool) -> Needs {
        self.renderer.cpu_needs(scene, hdr)
    }

    /// Capture the cube maps of `scene`'s probes from the scene on this GPU (faces of
    /// `size.0²`, `size.1²` drawn a texel), submitted, not waited for.
    pub fn capture_probes_unread(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        size: (u32, u32),
    ) -> Result<Vec<envmap_render::renderer::UnreadProbe>, RenderError> {
        scene
            .probes
            .iter()
            .map(|p| self.renderer.capture_probe_unread(device, queue, scene, p.position, size))
            .collect()
    }

    /// Whether this is WebGL2 (or GL), whose buffer maps resolve only when polled.
    #[cfg(target_arch = "wasm32")]
    pub fn is_gl(&self) -> bool {
        self.gl
    }

    /// [`ViewerGpu::capture_probes_unread`], waited for and read back (native).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn capture_probes(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        size: (u32, u32),
    ) -> Result<Vec<envmap_core::CubeMap>, RenderError> {
        scene
            .probes
            .iter()
            .map(|p| self.renderer.capture_probe(device, queue, scene, p.position, size))
            .collect()
    }

    /// The GGX prefilter's time for the environment on screen, once the GPU has done it.
    pub fn prefilter_ms(&self) -> Option<f64> {
        self.renderer.environment()?.prefiltered.as_ref()?.ms()
    }

    /// Upload a glTF model; the old one stays if this fails.
    pub fn set_model(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        model: &envmap_core::model::Model,
    ) -> Result<(), RenderError> {
        self.renderer.set_model(device, queue, Some(model))
    }

    /// Samples a pixel of the viewer's pictures, screenshots included.
    pub const SAMPLES: u32 = 4;

    /// The largest texture side the device allows.
    pub fn max_size(device: &wgpu::Device) -> u32 {
        device.limits().max_texture_dimension_2d
    }

    /// Render `scene` offscreen at `size` and read it back (screenshots, "Render…").
    pub fn render_image(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        camera: &OrbitCamera,
        size: (u32, u32),
    ) -> Result<image::RgbaImage, RenderError> {
        self.offscreen
            .render(
                &mut self.renderer,
                &mut self.shot_picture,
                device,
                queue,
                scene,
                camera,
                size,
                true,
                None,
            )?
            .ok_or_else(|| RenderError::Readback("no image".into()))
    }

    /// Render `scene` offscreen at `size` into a readback buffer, without waiting (the
    /// browser's Save PNG maps it with [`map_for_reading`]); and whether this is WebGL2.
    pub fn render_unread(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        camera: &OrbitCamera,
        size: (u32, u32),
    ) -> Result<(envmap_render::headless::Unread, bool), RenderError> {
        let unread = self.offscreen.render_unread(
            &mut self.renderer,
            &mut self.shot_picture,
            device,
            queue,
            scene,
            camera,
            size,
        )?;
        Ok((unread, self.gl))
    }

    fn note(&self, message: String) {
        if let Ok(mut v) = self.errors.lock()
            && v.last() != Some(&message)
        {
            v.push(message);
        }
    }

    fn prepare_slot(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        cb: &ViewCallback,
    ) -> Result<(), RenderError> {
        while self.slots.len() <= cb.slot {
            let picture = self.renderer.new_picture(device);
            self.slots.push(Slot {
                picture,
                size: (0, 0),
                texture: None,
                raw: None,
                ready: false,
                direct: false,
                scaled: false,
                probe: None,
            });
        }
        let slot = &mut self.slots[cb.slot];
        slot.ready = false;
        self.renderer.set_layers(cb.layers);
        self.renderer.prepare(&mut slot.picture, device, queue, &cb.scene, &cb.camera, cb.size)?;
        if slot.size != cb.size {
            // Textures of another size are of no more use.
            slot.texture = None;
            slot.raw = None;
            slot.probe = None;
            slot.size = cb.size;
        }
        if slot.scaled != cb.scaled {
            // Its blit reads with the other filter.
            slot.texture = None;
            slot.scaled = cb.scaled;
        }
        slot.direct = !cb.scaled && self.renderer.prepare_into(&mut slot.picture, device, queue);
        if slot.direct {
            self.renderer.encode_layer(&slot.picture, encoder)?;
            slot.ready = true;
            if let Some(sync) = &cb.sync {
                let probe = self.probe(cb.slot, device, encoder);
                self.read_back(device, encoder, &probe, cb.size, sync.clone());
            }
            self.after_frame(device, queue, encoder, cb);
            return Ok(());
        }
        let slot = &mut self.slots[cb.slot];
        if slot.texture.is_none() {
            let view_formats = self.blitter.view_formats(OFFSCREEN_FORMAT);
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("3D view"),
                size: wgpu::Extent3d { width: cb.size.0, height: cb.size.1, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: OFFSCREEN_FORMAT,
                // COPY_SRC: the benchmark reads a pixel back.
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &view_formats,
            });
            let view = texture.create_view(&Default::default());
            let bind = self.blitter.bind_filtered(device, &self.blitter.source_view(&texture), cb.scaled);
            slot.texture = Some((view, bind));
            slot.raw = Some(texture);
        }
        let (target, _) = slot.texture.as_ref().expect("created above");
        self.renderer.encode(&slot.picture, encoder, target)?;
        slot.ready = true;
        if let (Some(sync), Some(texture)) = (&cb.sync, &slot.raw) {
            let texture = texture.clone();
            self.read_back(device, encoder, &texture, cb.size, sync.clone());
        }
        self.after_frame(device, queue, encoder, cb);
        Ok(())
    }

    /// The middle pixel of slot `i`'s frame, prepared for egui's pass, drawn alone into
    /// its probe texture (what the benchmark reads back): the same pipelines and format,
    /// so the same value as on screen, for one pixel's work.
    fn probe(
        &mut self,
        i: usize,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
    ) -> wgpu::Texture {
        let format = self.target_format;
        let slot = &mut self.slots[i];
        let (w, h) = slot.size;
        let texture = slot
            .probe
            .get_or_insert_with(|| {
                envmap_render::headless::readable_target(device, "benchmark probe", (w, h), format)
            })
            .clone();
        let view = texture.create_view(&Default::default());
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("benchmark probe"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
                depth_slice: None,
                resolve_target: None,
                // Only the middle pixel is drawn and read.
                ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
            })],
            ..Default::default()
        });
        let middle = [w / 2, h / 2, 1, 1];
        pass.set_scissor_rect(middle[0], middle[1], 1, 1);
        self.renderer.draw_into(&slot.picture, &mut pass, (0, 0), middle);
        drop(pass);
        texture
    }

    /// What follows a slot's frame: counting it, and warming up a pipeline variant.
    fn after_frame(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        cb: &ViewCallback,
    ) {
        // After the frame, so that it never waits for this. A scene that cannot be warmed
        // (a model still loading) is simply not: its variants are made when first drawn.
        if cb.slot == 0 {
            self.painted += 1;
        }
        // Not in the first frames, the first picture: a variant is compiled on the page's
        // thread on WebGL2 (0.1 to 0.4 s each).
        if cb.slot == 0 && cb.warm && self.warming && self.painted > WARM_AFTER_FRAMES {
            self.warming = self
                .renderer
                .warm_up(&mut self.warm_picture, device, queue, encoder, &cb.scene)
                .unwrap_or(false);
        }
    }

    /// Copy the view's middle pixel into the readback buffer, and wait for it once egui has
    /// submitted this frame: the task spawned here runs after the animation-frame callback
    /// that is painting now, so after its submit.
    #[cfg(target_arch = "wasm32")]
    fn read_back(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        size: (u32, u32),
        sync: Arc<FrameSync>,
    ) {
        use std::sync::atomic::Ordering;
        if self.sync_busy.swap(true, Ordering::AcqRel) {
            sync.failed("the last frame's pixel is still being read back".into());
            return;
        }
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d { x: size.0 / 2, y: size.1 / 2, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.sync_buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(256),
                    rows_per_image: Some(1),
                },
            },
            wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
        );
        wasm_bindgen_futures::spawn_local(wait_for_pixel(
            self.sync_buffer.clone(),
            device.clone(),
            self.sync_busy.clone(),
            self.gl,
            sync,
        ));
    }

    /// The benchmark runs in the browser; natively, `envmap bench` measures.
    #[cfg(not(target_arch = "wasm32"))]
    fn read_back(
        &self,
        _device: &wgpu::Device,
        _encoder: &mut wgpu::CommandEncoder,
        _texture: &wgpu::Texture,
        _size: (u32, u32),
        sync: Arc<FrameSync>,
    ) {
        sync.failed("the viewer's benchmark runs in the browser; natively, run `envmap bench`".into());
    }
}

/// Map the readback buffer and hand its pixel to `sync`.
#[cfg(target_arch = "wasm32")]
async fn wait_for_pixel(
    buffer: wgpu::Buffer,
    device: wgpu::Device,
    busy: Arc<std::sync::atomic::AtomicBool>,
    gl: bool,
    sync: Arc<FrameSync>,
) {
    match map_for_reading(&buffer, 4, &device, gl).await {
        Ok(()) => {
            let pixel = match buffer.slice(..4).get_mapped_range() {
                Ok(bytes) => [bytes[0], bytes[1], bytes[2], bytes[3]],
                Err(_) => [0; 4],
            };
            buffer.unmap();
            busy.store(false, std::sync::atomic::Ordering::Release);
            sync.arrived(pixel);
        }
        Err(_) => {
            busy.store(false, std::sync::atomic::Ordering::Release);
            sync.failed("reading back the benchmark's pixel failed".into());
        }
    }
}

/// Map `buffer`'s first `bytes` for reading, without blocking. WebGPU resolves the map by
/// itself; WebGL2 only when wgpu is polled, and its fence moves only between tasks, so
/// there the wait polls once a task.
#[cfg(target_arch = "wasm32")]
pub(crate) async fn map_for_reading(
    buffer: &wgpu::Buffer,
    bytes: u64,
    device: &wgpu::Device,
    gl: bool,
) -> Result<(), String> {
    use std::sync::Mutex;
    use std::task::{Poll, Waker};
    // The map's outcome, and the task to wake when it arrives.
    type Shared = Mutex<(Option<Result<(), wgpu::BufferAsyncError>>, Option<Waker>)>;
    let shared: Arc<Shared> = Arc::default();
    let done = shared.clone();
    buffer.slice(..bytes).map_async(wgpu::MapMode::Read, move |r| {
        if let Ok(mut s) = done.lock() {
            s.0 = Some(r);
            if let Some(w) = s.1.take() {
                w.wake();
            }
        }
    });
    let outcome = loop {
        let _ = device.poll(wgpu::PollType::Poll);
        if gl {
            if let Some(r) = shared.lock().ok().and_then(|mut s| s.0.take()) {
                break Some(r);
            }
            let _ = wasm_bindgen_futures::JsFuture::from(next_task()).await;
        } else {
            // WebGPU calls back by itself, when its promise resolves.
            break std::future::poll_fn(|cx| match shared.lock() {
                Ok(mut s) => match s.0.take() {
                    Some(r) => Poll::Ready(Some(r)),
                    None => {
                        s.1 = Some(cx.waker().clone());
                        Poll::Pending
                    }
                },
                Err(_) => Poll::Ready(None),
            })
            .await;
        }
    };
    match outcome {
        Some(Ok(())) => Ok(()),
        Some(Err(e)) => Err(e.to_string()),
        None => Err("the map's outcome was lost".into()),
    }
}

/// A promise that resolves in a later task (a zero-delay timeout).
#[cfg(target_arch = "wasm32")]
fn next_task() -> js_sys::Promise {
    js_sys::Promise::new(&mut |res, _| {
        if let Some(w) = web_sys::window() {
            let _ = w.set_timeout_with_callback(&res);
        }
    })
}

/// One 3D view in this frame: which slot, what to draw, at what pixel size.
pub struct ViewCallback {
    /// Index of the view (0 for the main view, 0..4 in compare mode).
    pub slot: usize,
    /// The scene.
    pub scene: Scene,
    /// The camera.
    pub camera: OrbitCamera,
    /// Size in physical pixels, each at least 1.
    pub size: (u32, u32),
    /// Layered frames (the renderer's `set_layers`).
    pub layers: bool,
    /// The benchmark's readback, when this frame is one of its frames.
    pub sync: Option<Arc<FrameSync>>,
    /// Warm up a pipeline variant after this frame (not during a benchmark).
    pub warm: bool,
    /// `size` is smaller than the pane (the resolution scale): drawn into a texture and
    /// filtered up, never straight into egui's pass.
    pub scaled: bool,
}

impl egui_wgpu::CallbackTrait for ViewCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(gpu) = resources.get_mut::<ViewerGpu>()
            && let Err(e) = gpu.prepare_slot(device, queue, encoder, self)
        {
            gpu.note(e.to_string());
        }
        Vec::new()
    }

    fn paint(
        &self,
        info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(gpu) = resources.get::<ViewerGpu>() else { return };
        let Some(slot) = gpu.slots.get(self.slot).filter(|s| s.ready && s.size == self.size) else { return };
        if slot.direct {
            // egui has set the viewport on the view and the scissor on its clip.
            let (view, clip) = (info.viewport_in_pixels(), info.clip_rect_in_pixels());
            let px = |v: i32| v.max(0) as u32;
            let clip = [px(clip.left_px), px(clip.top_px), px(clip.width_px), px(clip.height_px)];
            gpu.renderer.draw_into(&slot.picture, pass, (px(view.left_px), px(view.top_px)), clip);
        } else if let Some((_, bind)) = &slot.texture {
            gpu.blitter.draw(pass, bind);
        }
    }
}
