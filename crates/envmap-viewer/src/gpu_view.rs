//! The 3D view inside egui: envmap-render drawing through egui-wgpu's paint callback.
//!
//! egui and envmap share one wgpu device. In the callback's `prepare`, each view renders
//! its scene (4× MSAA, depth, resolve) into a texture of exactly its on-screen pixel size,
//! recorded into egui's own command encoder; in `paint`, that texture is blitted into
//! egui's render pass. No second device, and no pixel goes through the CPU.

use envmap_core::{Needs, OrbitCamera, PreparedEnvironment, Scene};
use envmap_render::headless::{OFFSCREEN_FORMAT, Offscreen};
use envmap_render::{Blitter, Picture, RenderError, Renderer, RendererConfig};
use std::sync::{Arc, Mutex};

struct Slot {
    picture: Picture,
    size: (u32, u32),
    texture: Option<(wgpu::TextureView, wgpu::BindGroup)>,
    // Rendered this frame; a slot that failed to render is not blitted.
    ready: bool,
}

/// Everything the viewer keeps on the GPU, stored in egui-wgpu's callback resources.
pub struct ViewerGpu {
    renderer: Renderer,
    blitter: Blitter,
    slots: Vec<Slot>,
    shot_picture: Picture,
    offscreen: Offscreen,
    /// "name (backend, type)" of the adapter.
    pub adapter: String,
    /// Errors from the callbacks and from wgpu, newest last, shown in the status line.
    pub errors: Arc<Mutex<Vec<String>>>,
    /// Why the device was lost, once it has been.
    pub lost: Arc<Mutex<Option<String>>>,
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
            RendererConfig { target_format: OFFSCREEN_FORMAT, sample_count: 4 },
        )?;
        // Interactive frames are layered: a fifth faster on lavapipe, the same picture but
        // for samples lying on edges (envmap_render::renderer).
        renderer.set_layers(true);
        let blitter = Blitter::new(device, target_format)?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let lost = Arc::new(Mutex::new(None));
        // A GPU error or a lost device must reach the status line, not abort the viewer.
        envmap_render::gpu::watch_device(device, &lost, &errors);
        let shot_picture = renderer.new_picture(device);
        Ok(ViewerGpu {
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

    /// What the CPU must prepare of an environment (HDR or not) to draw `scene` here.
    pub fn cpu_needs(&self, scene: &Scene, hdr: bool) -> Needs {
        self.renderer.cpu_needs(scene, hdr)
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
            self.slots.push(Slot { picture, size: (0, 0), texture: None, ready: false });
        }
        let slot = &mut self.slots[cb.slot];
        slot.ready = false;
        if slot.size != cb.size || slot.texture.is_none() {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("3D view"),
                size: wgpu::Extent3d { width: cb.size.0, height: cb.size.1, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: OFFSCREEN_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let view = texture.create_view(&Default::default());
            let bind = self.blitter.bind(device, &view);
            slot.texture = Some((view, bind));
            slot.size = cb.size;
        }
        self.renderer.prepare(&mut slot.picture, device, queue, &cb.scene, &cb.camera, cb.size)?;
        let (target, _) = slot.texture.as_ref().expect("created above");
        self.renderer.encode(&slot.picture, encoder, target)?;
        slot.ready = true;
        Ok(())
    }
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
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(gpu) = resources.get::<ViewerGpu>() else { return };
        if let Some(Slot { texture: Some((_, bind)), size, ready: true, .. }) = gpu.slots.get(self.slot)
            && *size == self.size
        {
            gpu.blitter.draw(pass, bind);
        }
    }
}
