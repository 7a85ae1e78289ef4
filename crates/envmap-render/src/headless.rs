//! Offscreen rendering and readback: the path behind `envmap render --backend gpu`, the
//! benchmark and the snapshot tests.

use crate::RenderError;
use crate::gpu::Gpu;
pub use crate::readback::padded_row_bytes;
use crate::readback::readback_buffer;
use crate::renderer::{Picture, Renderer, RendererConfig};
use crate::timing::{PassTime, PassTimer};
use envmap_core::ibl::PreparedEnvironment;
use envmap_core::{CubeMap, OrbitCamera, Scene};

/// Format of offscreen targets: 8-bit sRGB, what a PNG holds.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

struct Target {
    size: (u32, u32),
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
}

/// A one-sample colour target of `format` that can be copied out of (a picture to read
/// back).
pub fn readable_target(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
    crate::renderer::one_sample_texture(device, label, size, format, usage)
}

/// An offscreen colour target with its readback buffer, resized on demand. It works on
/// any device, a window's included (the viewer's screenshots use it).
#[derive(Default)]
pub struct Offscreen {
    target: Option<Target>,
}

impl Target {
    /// Copy the whole target into its readback buffer, rows padded.
    fn copy_to_readback(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            self.texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.size.1),
                },
            },
            wgpu::Extent3d { width: self.size.0, height: self.size.1, depth_or_array_layers: 1 },
        );
    }
}

impl Offscreen {
    fn target(&mut self, device: &wgpu::Device, size: (u32, u32)) -> &Target {
        if self.target.as_ref().is_none_or(|t| t.size != size) {
            let texture = readable_target(device, "offscreen", size, OFFSCREEN_FORMAT);
            let view = texture.create_view(&Default::default());
            let (readback, padded_row) = readback_buffer(device, size);
            self.target = Some(Target { size, texture, view, readback, padded_row });
        }
        self.target.as_ref().expect("created above")
    }

    /// Render one frame of `view` (whose renderer must target [`OFFSCREEN_FORMAT`]) and
    /// wait for the GPU to finish it; with `readback`, also copy it back and return it.
    /// With a `timer`, each pass (and the readback copy) is timed, ready to read when
    /// this returns.
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &mut self,
        renderer: &mut Renderer,
        picture: &mut Picture,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        camera: &OrbitCamera,
        size: (u32, u32),
        readback: bool,
        timer: Option<&mut PassTimer>,
    ) -> Result<Option<image::RgbaImage>, RenderError> {
        let unread = self.submit(renderer, picture, (device, queue), scene, camera, size, readback, timer)?;
        if !readback {
            device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Gpu(e.to_string()))?;
            return Ok(None);
        }
        let img = crate::readback::read_back(device, &unread.buffer, unread.bytes(), "the frame", |data| {
            unread.image(data)
        })??;
        Ok(Some(img))
    }

    /// Render one frame and copy it into the readback buffer, without waiting: where
    /// nothing may block (the browser), the caller maps [`Unread::buffer`] itself.
    #[allow(clippy::too_many_arguments)]
    pub fn render_unread(
        &mut self,
        renderer: &mut Renderer,
        picture: &mut Picture,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        camera: &OrbitCamera,
        size: (u32, u32),
    ) -> Result<Unread, RenderError> {
        self.submit(renderer, picture, (device, queue), scene, camera, size, true, None)
    }

    /// Prepare, encode and submit one frame (with `readback`, its copy into the readback
    /// buffer too), and say where it will be read from; nothing here waits.
    #[allow(clippy::too_many_arguments)]
    fn submit(
        &mut self,
        renderer: &mut Renderer,
        picture: &mut Picture,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        scene: &Scene,
        camera: &OrbitCamera,
        size: (u32, u32),
        readback: bool,
        mut timer: Option<&mut PassTimer>,
    ) -> Result<Unread, RenderError> {
        if renderer.config().target_format != OFFSCREEN_FORMAT {
            return Err(RenderError::Gpu(format!(
                "offscreen rendering needs a renderer for {OFFSCREEN_FORMAT:?}, not {:?}",
                renderer.config().target_format
            )));
        }
        renderer.prepare(picture, device, queue, scene, camera, size)?;
        let t = self.target(device, size);
        let mut encoder =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        if let Some(timer) = timer.as_deref_mut() {
            timer.begin_frame();
        }
        renderer.encode_timed(picture, &mut encoder, &t.view, timer.as_deref_mut())?;
        if readback {
            let copy = |encoder: &mut wgpu::CommandEncoder| t.copy_to_readback(encoder);
            match timer.as_deref_mut() {
                Some(timer) => timer.around(&mut encoder, "readback copy", copy),
                None => copy(&mut encoder),
            }
        }
        if let Some(timer) = timer.as_deref() {
            timer.resolve(&mut encoder);
        }
        queue.submit([encoder.finish()]);
        Ok(Unread { buffer: t.readback.clone(), padded_row: t.padded_row, size })
    }
}

/// Bytes a pixel of a picture takes while it is made and saved: on the CPU the picture,
/// its rows and the PNG encoder's copy; on the GPU each sample's colour and depth and the
/// layer's, then the resolve, the read-back and the PNG encoder's copy. `render` and the
/// viewer's screenshots check it against the memory budget before allocating.
pub fn picture_bytes_per_pixel(gpu: bool, samples: u32) -> u64 {
    if gpu { 12 * samples as u64 + 12 } else { 12 }
}

/// A frame copied into a readback buffer and not yet read.
pub struct Unread {
    /// The buffer: map its first [`Unread::bytes`] for reading.
    pub buffer: wgpu::Buffer,
    padded_row: u32,
    size: (u32, u32),
}

impl Unread {
    /// How many bytes of the buffer hold the frame.
    pub fn bytes(&self) -> u64 {
        self.padded_row as u64 * self.size.1 as u64
    }

    /// The frame from the mapped bytes (rows unpadded).
    pub fn image(&self, data: &[u8]) -> Result<image::RgbaImage, RenderError> {
        let (w, h) = self.size;
        let mut pixels = Vec::with_capacity(w as usize * h as usize * 4);
        for row in data.chunks_exact(self.padded_row as usize).take(h as usize) {
            pixels.extend_from_slice(&row[..w as usize * 4]);
        }
        image::RgbaImage::from_raw(w, h, pixels)
            .ok_or_else(|| RenderError::Readback("wrong number of bytes read back".into()))
    }
}

/// A GPU, a renderer, one picture and an offscreen target.
pub struct Headless {
    /// The device the renderer runs on.
    pub gpu: Gpu,
    /// The renderer.
    pub renderer: Renderer,
    picture: Picture,
    offscreen: Offscreen,
    timer: Option<PassTimer>,
    pass_times: Vec<PassTime>,
}

impl Headless {
    /// Open the default adapter and build a renderer with `sample_count` MSAA samples.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new(sample_count: u32) -> Result<Self, RenderError> {
        Self::with_gpu(Gpu::headless()?, sample_count)
    }

    /// Build a renderer on an existing device.
    pub fn with_gpu(gpu: Gpu, sample_count: u32) -> Result<Self, RenderError> {
        let config =
            RendererConfig { target_format: OFFSCREEN_FORMAT, sample_count, layers: Default::default() };
        Self::with_config(gpu, config)
    }

    /// Build a renderer of `config` (whose target must be [`OFFSCREEN_FORMAT`]) on `gpu`.
    pub fn with_config(gpu: Gpu, config: RendererConfig) -> Result<Self, RenderError> {
        let renderer = Renderer::new(&gpu.adapter, &gpu.device, &gpu.queue, config)?;
        gpu.check()?;
        let picture = renderer.new_picture(&gpu.device);
        Ok(Headless {
            gpu,
            renderer,
            picture,
            offscreen: Offscreen::default(),
            timer: None,
            pass_times: Vec::new(),
        })
    }

    /// Show the environment (upload it, or take its new parts if it is the current one).
    pub fn set_environment(&mut self, env: &PreparedEnvironment) -> Result<(), RenderError> {
        self.renderer.set_environment(&self.gpu.device, &self.gpu.queue, env)?;
        self.gpu.check()
    }

    /// `cube`, prepared with what this renderer needs from the CPU to draw `scene`.
    pub fn prepare_for(&self, cube: CubeMap, scene: &Scene) -> PreparedEnvironment {
        let needs = self.renderer.cpu_needs(scene, cube.is_hdr());
        PreparedEnvironment::with(cube, needs)
    }

    /// Upload a glTF model for scenes that show [`envmap_core::Shape::Model`].
    pub fn set_model(&mut self, model: Option<&envmap_core::model::Model>) -> Result<(), RenderError> {
        self.renderer.set_model(&self.gpu.device, &self.gpu.queue, model)?;
        self.gpu.check()
    }

    /// Time every pass of the frames that follow ([`Headless::pass_times`]); false where
    /// the device has no timestamp queries.
    pub fn time_passes(&mut self) -> bool {
        if self.timer.is_none() {
            self.timer = PassTimer::new(&self.gpu.device, &self.gpu.queue, 8);
        }
        self.timer.is_some()
    }

    /// The GPU time of each pass of the last frame, when [`Headless::time_passes`] is on.
    pub fn pass_times(&self) -> &[PassTime] {
        &self.pass_times
    }

    /// How the last frame was drawn.
    pub fn frame_kind(&self) -> crate::FrameKind {
        self.picture.kind()
    }

    /// The plan of the last frame: its kind and the optional steps it took.
    pub fn frame_plan(&self) -> crate::FramePlan {
        *self.picture.plan()
    }

    /// The dynamic cube map of the last frame with dynamic reflections.
    pub fn dynamic_cube(&self) -> Option<&wgpu::Texture> {
        self.picture.dynamic_cube()
    }

    /// Faces of the dynamic cube map the last frame captured.
    pub fn captured_faces(&self) -> u32 {
        self.picture.captured_faces()
    }

    /// Render one frame and wait for the GPU to finish it; with `readback`, also copy it
    /// back and return the image.
    pub fn render_frame(
        &mut self,
        scene: &Scene,
        camera: &OrbitCamera,
        size: (u32, u32),
        readback: bool,
    ) -> Result<Option<image::RgbaImage>, RenderError> {
        let r = self.offscreen.render(
            &mut self.renderer,
            &mut self.picture,
            &self.gpu.device,
            &self.gpu.queue,
            scene,
            camera,
            size,
            readback,
            self.timer.as_mut(),
        );
        // A lost device or a validation error shows up here, after the frame.
        self.gpu.check()?;
        if let Some(timer) = &self.timer
            && r.is_ok()
        {
            self.pass_times = timer.read(&self.gpu.device)?;
        }
        r
    }

    /// Capture the cube map a reflection probe at `at` sees in `scene`, faces of `size²`
    /// texels, `k × k` drawn a texel ([`Renderer::capture_probe`]).
    pub fn capture_probe(
        &mut self,
        scene: &Scene,
        at: glam::Vec3,
        size: (u32, u32),
    ) -> Result<CubeMap, RenderError> {
        let cube = self.renderer.capture_probe(&self.gpu.device, &self.gpu.queue, scene, at, size);
        self.gpu.check()?;
        cube
    }

    /// Make and draw every pipeline variant one change away from `scene`
    /// ([`Renderer::warm_up`]), and wait for the GPU; returns how many were new.
    pub fn warm_up(&mut self, scene: &Scene) -> Result<usize, RenderError> {
        let device = &self.gpu.device;
        let before = self.renderer.pipeline_count();
        let mut picture = self.renderer.new_picture(device);
        loop {
            let mut encoder = device.create_command_encoder(&Default::default());
            let more = self.renderer.warm_up(&mut picture, device, &self.gpu.queue, &mut encoder, scene)?;
            self.gpu.queue.submit([encoder.finish()]);
            if !more {
                break;
            }
        }
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Gpu(e.to_string()))?;
        self.gpu.check()?;
        Ok(self.renderer.pipeline_count() - before)
    }

    /// Draw one frame as the viewer draws into egui's pass ([`Renderer::draw_into`]):
    /// into a target of `format` larger than `size`, cleared to `margin_colour`, the
    /// picture's viewport at `origin`; and read the whole target back. None where the
    /// frame cannot be drawn so (see [`Renderer::prepare_into`]).
    pub fn render_into(
        &mut self,
        scene: &Scene,
        camera: &OrbitCamera,
        size: (u32, u32),
        format: wgpu::TextureFormat,
        (origin, target_size): ((u32, u32), (u32, u32)),
        margin_colour: wgpu::Color,
    ) -> Result<Option<image::RgbaImage>, RenderError> {
        let (device, queue) = (&self.gpu.device, &self.gpu.queue);
        self.renderer.draw_into_format(device, format);
        self.renderer.prepare(&mut self.picture, device, queue, scene, camera, size)?;
        if !self.renderer.prepare_into(&mut self.picture, device, queue) {
            return Ok(None);
        }
        let texture = readable_target(device, "a caller's target", target_size, format);
        let view = texture.create_view(&Default::default());
        let mut encoder = device.create_command_encoder(&Default::default());
        self.renderer.encode_layer(&self.picture, &mut encoder)?;
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("a caller's pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(margin_colour),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            // As egui-wgpu sets them for a paint callback: the viewport on the picture, the
            // scissor on what it may change.
            let (x, y) = origin;
            pass.set_viewport(x as f32, y as f32, size.0 as f32, size.1 as f32, 0.0, 1.0);
            pass.set_scissor_rect(x, y, size.0, size.1);
            self.renderer.draw_into(&self.picture, &mut pass, origin, [x, y, size.0, size.1]);
        }
        let (readback, padded_row) = readback_buffer(device, target_size);
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(target_size.1),
                },
            },
            texture.size(),
        );
        queue.submit([encoder.finish()]);
        let bytes = padded_row as u64 * target_size.1 as u64;
        let pixels = crate::readback::read_back(device, &readback, bytes, "the frame", |data| {
            data.chunks_exact(padded_row as usize)
                .flat_map(|row| row[..target_size.0 as usize * 4].to_vec())
                .collect::<Vec<u8>>()
        })?;
        self.gpu.check()?;
        image::RgbaImage::from_raw(target_size.0, target_size.1, pixels)
            .map(Some)
            .ok_or_else(|| RenderError::Readback("wrong number of bytes read back".into()))
    }

    /// Render one frame and read it back.
    pub fn render(
        &mut self,
        scene: &Scene,
        camera: &OrbitCamera,
        size: (u32, u32),
    ) -> Result<image::RgbaImage, RenderError> {
        self.render_frame(scene, camera, size, true)?.ok_or_else(|| RenderError::Readback("no image".into()))
    }
}
