//! What the GPU test crates of envmap-render share: a renderer on the default adapter and
//! environment loading (the rest is in envmap-testkit).

#![allow(dead_code)]

use envmap_core::cpu::RenderSettings;
use envmap_core::{
    CubeMap, LoadOptions, Needs, OrbitCamera, ParamError, PreparedEnvironment, Scene, load_environment,
};
use envmap_render::{Gpu, Headless, RenderError};
use std::sync::Mutex;
use std::sync::atomic::AtomicUsize;

/// A renderer on the default adapter, or `None` (with a note) where there is none and
/// this is not CI.
pub fn headless() -> Option<Headless> {
    headless_with(4)
}

/// [`headless`] with `samples` MSAA samples (1 for pictures drawn larger and averaged).
pub fn headless_with(samples: u32) -> Option<Headless> {
    match Headless::new(samples) {
        Ok(h) => Some(h),
        Err(RenderError::NoAdapter) if !envmap_testkit::in_ci() => {
            envmap_testkit::skip(envmap_render::gpu::NO_ADAPTER);
            None
        }
        Err(e) => panic!("GPU unavailable under CI: {e}"),
    }
}

/// Load an environment by its CLI spec, or fail the test with the loader's message.
pub fn env(spec: &str) -> CubeMap {
    load_environment(spec, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// One face of level 0 of an `Rgba16Float` cube texture, read back as linear floats, four
/// a texel, rows unpadded.
pub fn read_face_f16(gpu: &Headless, texture: &wgpu::Texture, face: envmap_core::Face) -> Vec<f32> {
    let n = texture.width();
    let (data, row) = read_texels(gpu, texture, 0, face, 8);
    let mut out = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n as usize {
        let line = &data[y * row as usize..][..n as usize * 8];
        out.extend(line.chunks(2).map(|h| half::f16::from_le_bytes([h[0], h[1]]).to_f32()));
    }
    out
}

/// One face of one mip level of a cube texture with 4-byte texels, read back:
/// the bytes, rows padded to `padded_row_bytes(n)`, and `n`, the level's edge length.
pub fn read_face(
    gpu: &Headless,
    texture: &wgpu::Texture,
    level: u32,
    face: envmap_core::Face,
) -> (Vec<u8>, u32) {
    let n = (texture.width() >> level).max(1);
    (read_texels(gpu, texture, level, face, 4).0, n)
}

/// The bytes of one face of one level with `texel` bytes a texel, and the padded row
/// length (a multiple of 256, as copies want).
fn read_texels(
    gpu: &Headless,
    texture: &wgpu::Texture,
    level: u32,
    face: envmap_core::Face,
    texel: u32,
) -> (Vec<u8>, u32) {
    let n = (texture.width() >> level).max(1);
    let row = (n * texel).div_ceil(256) * 256;
    let buf = gpu.gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: (row * n) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut enc = gpu.gpu.device.create_command_encoder(&Default::default());
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: level,
            origin: wgpu::Origin3d { x: 0, y: 0, z: face.layer() as u32 },
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buf,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(n),
            },
        },
        wgpu::Extent3d { width: n, height: n, depth_or_array_layers: 1 },
    );
    gpu.gpu.queue.submit([enc.finish()]);
    buf.slice(..).map_async(wgpu::MapMode::Read, |r| r.expect("map the readback buffer"));
    gpu.gpu.device.poll(wgpu::PollType::wait_indefinitely()).expect("wait for the GPU");
    let data = buf.slice(..).get_mapped_range().expect("mapped").to_vec();
    (data, row)
}

/// Showing a plain cube map on a headless renderer, prepared with what any test scene
/// needs from the CPU here (the harmonics; the fallback chains where the format is not
/// renderable).
pub trait SetCube {
    /// Prepare `cube` and show it.
    fn set_cube(&mut self, cube: &CubeMap) -> Result<(), RenderError>;
}

impl SetCube for Headless {
    fn set_cube(&mut self, cube: &CubeMap) -> Result<(), RenderError> {
        let mut any = Scene { diffuse_ibl: true, ..Scene::default() };
        any.material.roughness = 0.5;
        let env = self.prepare_for(cube.clone(), &any);
        self.set_environment(&env)
    }
}

/// `cube` prepared for the CPU reference to draw `scene`. Preparations are kept (by
/// content) across calls, so a loop over scenes prefilters an environment once.
pub fn cpu_env(cube: &CubeMap, scene: &Scene) -> PreparedEnvironment {
    static CACHE: Mutex<Vec<PreparedEnvironment>> = Mutex::new(Vec::new());
    let key = envmap_core::ibl::prepared::content_key(cube);
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    let i = match cache.iter().position(|e| e.key() == key) {
        Some(i) => i,
        None => {
            if cache.len() >= 4 {
                cache.remove(0);
            }
            cache.push(PreparedEnvironment::new(cube.clone()));
            cache.len() - 1
        }
    };
    cache[i].prepare(Needs::cpu_render(scene));
    cache[i].clone()
}

/// The CPU reference's 8-bit image of `scene` in `cube`.
pub fn cpu_image(
    scene: &Scene,
    camera: &OrbitCamera,
    cube: &CubeMap,
    settings: &RenderSettings,
    rows: Option<&AtomicUsize>,
) -> Result<image::RgbaImage, ParamError> {
    envmap_core::cpu::render(scene, camera, &cpu_env(cube, scene), settings, rows)
}

/// The CPU reference's linear image of `scene` in `cube`.
pub fn cpu_linear(
    scene: &Scene,
    camera: &OrbitCamera,
    cube: &CubeMap,
    settings: &RenderSettings,
    rows: Option<&AtomicUsize>,
) -> Result<Vec<glam::Vec3>, ParamError> {
    envmap_core::cpu::render_linear(scene, camera, &cpu_env(cube, scene), settings, rows)
}

/// Pixels that differ between two pictures, those that differ by more than 4 of 255, and
/// the largest channel difference.
pub fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> (usize, usize, u8) {
    let (mut n, mut far, mut max) = (0, 0, 0);
    for (p, q) in a.pixels().zip(b.pixels()) {
        let d = (0..3).map(|k| p[k].abs_diff(q[k])).max().unwrap();
        n += (d > 0) as usize;
        far += (d > 4) as usize;
        max = max.max(d);
    }
    (n, far, max)
}

/// How many pixels of `a` and `b` differ by more than one code. Two passes whose quads
/// pair pixels differently (a layer or a viewport at an odd offset) take a lookup's
/// footprint across a cube's crease in one and along a face in the other, at a handful
/// of pixels on its edges (envmap_core::footprint): those may differ by more.
pub fn creased(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    a.pixels().zip(b.pixels()).filter(|(p, q)| (0..3).any(|k| p[k].abs_diff(q[k]) > 1)).count()
}

/// At most this many such pixels.
pub const CREASED_PIXELS: usize = 8;

/// A renderer whose layered frames draw the object into a layer of `layers` (as the
/// browser build's do: resolved in the composite's shader on WebGPU, half float on WebGL2).
pub fn layered_into(layers: envmap_render::LayerFormat) -> Headless {
    let config = envmap_render::RendererConfig {
        target_format: envmap_render::headless::OFFSCREEN_FORMAT,
        sample_count: 4,
        layers,
    };
    let mut gpu = Headless::with_config(Gpu::headless().unwrap(), config).unwrap();
    gpu.renderer.set_layers(true);
    gpu
}

/// The browser's layer formats.
pub const BROWSER_LAYERS: [envmap_render::LayerFormat; 2] =
    [envmap_render::LayerFormat::Samples, envmap_render::LayerFormat::HalfFloat];
