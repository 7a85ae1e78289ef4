//! A reflection probe's cube map captured on the GPU: what `envmap bake-probes` draws by
//! default (the ray tracer, `--backend cpu`, is its slow reference).
//!
//! Each face is drawn as a dynamic cube's face is ([`super::dynamic`]): by the face camera
//! the CPU reference uses ([`envmap_core::cube::face_camera`], in world space, as a
//! probe's cube is read), linear radiance with no exposure or tone mapping, and one over
//! the distance in alpha (0 for the sky), what a depth probe searches. Unlike a
//! dynamic cube it holds the main object too (a probe is no object's own), and the
//! objects that move (`moves = true`) are left out, as engines bake static geometry only.
//! Reflective objects in it reflect the distant environment, one bounce, where the
//! tracer follows reflections among them: the difference is measured in docs/accuracy.md.
//!
//! Each face is drawn at `size·k` texels a side and averaged `k × k` on the CPU, the
//! tracer's `k × k` rays a texel. [`Renderer::capture_probe_unread`] records and submits
//! the six faces without waiting (the browser maps the buffers itself);
//! [`Renderer::capture_probe`] waits and reads them back. The side is checked before
//! anything is allocated: at most [`MAX_CAPTURE_SIDE`].

use super::Renderer;
use super::config::{CAPTURE_FORMAT, DEPTH_FORMAT};
use super::pipelines::{Key, Program, Target};
use super::plan::Cull;
use super::targets::{Targets, begin, one_sample_texture, uniform_buffer};
use super::variant::Variant;
use crate::RenderError;
use crate::uniforms::{EnvUniformInfo, ObjectUniforms, SkyUniforms, Viewpoint};
use envmap_core::{CubeMap, Face, Scene, SceneObject};
use glam::{Mat3, Vec3};

/// The largest side a face is drawn at (`size·k`): the target and the six faces'
/// readbacks of half floats then take 7 × 32 MiB.
pub const MAX_CAPTURE_SIDE: u32 = 2048;

/// Bytes of one `Rgba16Float` texel.
const TEXEL_BYTES: u32 = 8;

impl Renderer {
    /// Capture the cube map seen from `at` in `scene` (its main object, a model's through
    /// [`Renderer::set_model`], and the props that do not move) with faces of `size²`
    /// texels, each the mean of `k × k` drawn ones, in the current environment. Linear
    /// HDR, in world space: what [`Renderer::set_probes`] takes.
    pub fn capture_probe(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        at: Vec3,
        size: (u32, u32),
    ) -> Result<CubeMap, RenderError> {
        let unread = self.capture_probe_unread(device, queue, scene, at, size)?;
        let mut data = vec![0.0f32; unread.floats()];
        for (f, buffer) in unread.buffers.iter().enumerate() {
            crate::readback::read_back(device, buffer, unread.bytes(), "a probe face", |raw| {
                unread.face_into(f, raw, &mut data)
            })?;
        }
        unread.cube_of(data)
    }

    /// [`Renderer::capture_probe`]'s faces drawn, each copied into one of the returned
    /// buffers, submitted, not waited for: map each and call [`UnreadProbe::cube`].
    pub fn capture_probe_unread(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        at: Vec3,
        (size, k): (u32, u32),
    ) -> Result<UnreadProbe, RenderError> {
        let side = size.checked_mul(k).filter(|&s| size > 0 && k > 0 && s <= MAX_CAPTURE_SIDE);
        let max = device.limits().max_texture_dimension_2d.min(MAX_CAPTURE_SIDE);
        let side = match side {
            Some(s) if s <= max => s,
            _ => {
                return Err(RenderError::Probes(format!(
                    "a probe face of {size}² texels at {k}x{k} samples a texel is drawn at {} texels a side, over the {max} this GPU capture allows; lower --size or --rays",
                    size as u64 * k as u64
                )));
            }
        };
        envmap_core::trace::capture::check_capture_point(at)?;
        if !self.renderable.renders(true) {
            return Err(RenderError::Unsupported(
                "probe capture: this GPU cannot render to half-float textures",
            ));
        }
        let still = scene.still();
        still.validate()?;
        self.envs.ready_for(device, queue, &still)?;
        let objects: Vec<(SceneObject, envmap_core::Material)> = still
            .object
            .map(|o| (o, still.material))
            .into_iter()
            .chain(still.props.iter().map(|p| (p.object, p.material)))
            .collect();
        for (o, _) in &objects {
            match o.shape.builtin() {
                None if self.resources.model.is_none() => return Err(RenderError::NoModel),
                None => {}
                Some(b) => self.resources.upload_builtin(device, b)?,
            }
        }
        let env = self.envs.current().ok_or(RenderError::NoEnvironment)?;
        let info = EnvUniformInfo {
            irradiance: env.irradiance.unwrap_or_default(),
            prefilter_levels: env.prefiltered.as_ref().map_or(1, |p| p.levels),
        };
        let (near, far) = envmap_core::cpu::CAPTURE_CLIP;
        let key = |program, v: Variant| Key { program, variant: v.captured(), target: Target::Capture };
        let sky =
            self.pipelines.id(device, key(Program::Sky, Variant { tonemap: 0, ..Variant::sky(&still) }));
        // Each object's pipeline, and with back faces culled for a model's single-sided
        // primitives.
        let mut pipelines = Vec::with_capacity(objects.len());
        for (o, m) in &objects {
            let v = Variant { tonemap: 0, ..Variant::prop(&still, m) };
            let own = self.pipelines.id(device, key(Program::Object, v.culled(true, o, at, near)));
            let front_only =
                self.pipelines.id(device, key(Program::Object, Variant { cull: Cull::Back, ..v }));
            pipelines.push((own, front_only));
        }

        let sky_uniforms = uniform_buffer(device, "probe sky uniforms", std::mem::size_of::<SkyUniforms>());
        let object_uniforms: Vec<wgpu::Buffer> = objects
            .iter()
            .map(|_| uniform_buffer(device, "probe object uniforms", std::mem::size_of::<ObjectUniforms>()))
            .collect();
        let sky_group = self.resources.env_group(device, &sky_uniforms, env, "probe sky");
        let groups: Vec<wgpu::BindGroup> = object_uniforms
            .iter()
            .map(|b| self.resources.env_group(device, b, env, "probe object"))
            .collect();
        let extent = wgpu::Extent3d { width: side, height: side, depth_or_array_layers: 1 };
        let texture = |label, format, usage| one_sample_texture(device, label, (side, side), format, usage);
        let colour = texture(
            "probe face",
            CAPTURE_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let colour_view = colour.create_view(&Default::default());
        let depth = texture("probe depth", DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT)
            .create_view(&Default::default());
        let padded_row = crate::readback::padded_row_of(side, TEXEL_BYTES);
        let buffers: Vec<wgpu::Buffer> = (0..6)
            .map(|_| crate::readback::readback_buffer_of(device, (side, side), TEXEL_BYTES).0)
            .collect();

        let bg = still.background;
        let clear = wgpu::Color { r: bg.x as f64, g: bg.y as f64, b: bg.z as f64, a: 1.0 };
        for (face, readback) in Face::ALL.into_iter().zip(&buffers) {
            // A probe's cube is in world space: no environment rotation in its camera.
            let (view_proj, _) = envmap_core::cube::face_camera(face, at, Mat3::IDENTITY, near, far);
            let view = Viewpoint { view_proj, eye: at };
            let sky_u = SkyUniforms { exposure_scale: 1.0, ..SkyUniforms::from(&still, view) };
            queue.write_buffer(&sky_uniforms, 0, bytemuck::bytes_of(&sky_u));
            for ((o, m), buffer) in objects.iter().zip(&object_uniforms) {
                let u = ObjectUniforms::of(&still, *o, m, view, &info);
                let u = ObjectUniforms { exposure_scale: 1.0, capture: at.extend(0.0).to_array(), ..u };
                queue.write_buffer(buffer, 0, bytemuck::bytes_of(&u));
            }
            let mut encoder = device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("probe capture") });
            {
                let targets = Targets { size: (side, side), msaa: None, depth: depth.clone() };
                let mut pass =
                    begin("envmap: probe face", &mut encoder, &targets, true, &colour_view, clear, None);
                if still.skybox {
                    pass.set_pipeline(self.pipelines.get(sky));
                    pass.set_bind_group(0, &sky_group, &[]);
                    self.resources.draw_fullscreen(&mut pass);
                }
                for (((o, _), group), (own, front_only)) in objects.iter().zip(&groups).zip(&pipelines) {
                    for d in self.resources.draws(o.shape) {
                        let id = if d.front_only && o.shape.builtin().is_none() { *front_only } else { *own };
                        pass.set_pipeline(self.pipelines.get(id));
                        pass.set_bind_group(0, group, &[]);
                        self.resources.draw_mesh(&mut pass, d, None);
                    }
                }
            }
            encoder.copy_texture_to_buffer(
                colour.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: readback,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded_row),
                        rows_per_image: Some(side),
                    },
                },
                extent,
            );
            // One submission a face: the uniform writes before it are the ones it reads.
            queue.submit([encoder.finish()]);
        }
        Ok(UnreadProbe { size, k, padded_row, buffers, label: format!("probe at {at} (GPU capture)") })
    }
}

/// A probe's six faces drawn and copied into [`UnreadProbe::buffers`], not yet read.
pub struct UnreadProbe {
    size: u32,
    k: u32,
    padded_row: u32,
    /// One a face, in [`Face::ALL`]'s order, each [`UnreadProbe::bytes`] long.
    pub buffers: Vec<wgpu::Buffer>,
    label: String,
}

impl UnreadProbe {
    /// Bytes to map of each buffer.
    pub fn bytes(&self) -> u64 {
        self.padded_row as u64 * (self.size * self.k) as u64
    }

    fn floats(&self) -> usize {
        6 * (self.size * self.size) as usize * 4
    }

    /// Average face `f`'s drawn texels, `raw`, into its place in `data`.
    fn face_into(&self, f: usize, raw: &[u8], data: &mut [f32]) {
        let n = (self.size * self.size) as usize * 4;
        average_face(raw, self.padded_row as usize, (self.size, self.k), &mut data[f * n..(f + 1) * n]);
    }

    fn cube_of(&self, data: Vec<f32>) -> Result<CubeMap, RenderError> {
        CubeMap::from_linear_f32(self.size, data, self.label.clone())
            .map_err(|e| RenderError::Probes(e.to_string()))
    }

    /// The cube map, once every buffer is mapped for reading (`..bytes()`); unmaps them.
    pub fn cube(&self) -> Result<CubeMap, RenderError> {
        let mut data = vec![0.0f32; self.floats()];
        for (f, buffer) in self.buffers.iter().enumerate() {
            {
                let raw = buffer
                    .slice(..self.bytes())
                    .get_mapped_range()
                    .map_err(|e| RenderError::Readback(format!("a probe face: {e}")))?;
                self.face_into(f, &raw, &mut data);
            }
            buffer.unmap();
        }
        self.cube_of(data)
    }
}

/// Average the half-float face in `raw` (rows of `padded_row` bytes, `size·k` a side)
/// `k × k` into `out` (`size²` linear RGBA texels; alpha 1).
fn average_face(raw: &[u8], padded_row: usize, (size, k): (u32, u32), out: &mut [f32]) {
    let (size, k) = (size as usize, k as usize);
    let scale = 1.0 / (k * k) as f32;
    for y in 0..size {
        for x in 0..size {
            // Alpha too: one over the distance, what a depth probe searches.
            let mut sum = [0.0f32; 4];
            for sy in 0..k {
                let row = &raw[(y * k + sy) * padded_row..];
                for sx in 0..k {
                    let at = (x * k + sx) * TEXEL_BYTES as usize;
                    for (c, s) in sum.iter_mut().enumerate() {
                        let b = [row[at + 2 * c], row[at + 2 * c + 1]];
                        *s += half::f16::from_le_bytes(b).to_f32();
                    }
                }
            }
            let t = &mut out[(y * size + x) * 4..][..4];
            t.copy_from_slice(&sum.map(|v| v * scale));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_face_is_averaged_k_by_k_from_its_padded_rows() {
        // 2x2 drawn texels of half floats, rows padded to 24 bytes, averaged to one.
        let padded = 24;
        let mut raw = vec![0u8; padded * 2];
        // Alpha is one over the distance (0 for the sky): averaged as the colour is.
        let values =
            [[1.0, 2.0, 3.0, 0.5], [3.0, 2.0, 1.0, 0.25], [0.5, 0.5, 0.5, 0.0], [2.5, 3.5, 7.5, 0.25]];
        for (i, v) in values.iter().enumerate() {
            let (x, y) = (i % 2, i / 2);
            for (c, &s) in v.iter().enumerate() {
                let b = half::f16::from_f32(s).to_le_bytes();
                let at = y * padded + x * 8 + 2 * c;
                raw[at..at + 2].copy_from_slice(&b);
            }
        }
        let mut out = [0.0f32; 4];
        average_face(&raw, padded, (1, 2), &mut out);
        assert_eq!(out, [7.0 / 4.0, 8.0 / 4.0, 12.0 / 4.0, 1.0 / 4.0]);
    }
}
