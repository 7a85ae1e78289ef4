//! The renderer: the skybox and the reflective object, drawn into any texture view.
//!
//! A [`Renderer`] holds what every picture shares: the pipelines, the environment's cube
//! texture and the objects' draws (built-in shapes and glTF primitives alike, one
//! [`GpuDraw`] type and one draw loop). A [`Picture`] holds what one picture needs: its
//! uniforms and its multisampled colour and depth targets, so one renderer can draw
//! several pictures in a frame (the viewer's side-by-side comparison).
//! [`Renderer::prepare`] writes a picture's uniforms and sizes its targets;
//! [`Renderer::encode`] records the passes that draw the sky, then the object over it,
//! into the caller's `wgpu::TextureView`. The window, the browser and headless snapshots
//! all call these two, so one code path serves them all.
//!
//! With multisampling, a frame whose object covers a small part of the picture is drawn
//! in layers ([`FrameKind::Layered`], [`Renderer::set_layers`]): the sky needs no
//! multisampling (one smooth full-screen triangle), so it is drawn at one sample a pixel,
//! and only the object's screen rectangle is multisampled, resolved, and laid over it
//! with premultiplied alpha. On a CPU rasterizer such as lavapipe every sample costs: the
//! default 1280x720 frame at 4x took 27.9 ms against 42.7 ms in one pass. Where shaders can
//! read a multisampled texture (not GL), the layer is the frame's size, drawn with the
//! frame's own projection and scissored to the rectangle, and the composite averages its
//! samples: the same samples one pass draws (the sky's fragment runs once a pixel there
//! too), averaged in another order, so at most a silhouette pixel in a thousand rounds to
//! the neighbouring code. That is the default, headless pictures and goldens included.
//! Where the pass must resolve (GL, half-float layers), the layer is the rectangle alone,
//! drawn through the projection moved onto it, which rounds vertices otherwise: a sample
//! lying on an edge can fall to its other side (measured: 0.2 to 0.6 % of the pixels,
//! nearly all by 1 of 255; but along the vertical edges of a small glass cube, whose
//! faces refract very different colours, columns of pixels by 10 to 66), so there only
//! the viewer asks for layers. An object that fills the picture, or whose bounds reach
//! behind the eye, is drawn in one multisampled pass. A frame with no object is always
//! drawn at one sample: the sky alone is the same picture so.
//! In the browser ([`RendererConfig::layers`], [`LayerFormat`]) the layer is not sRGB:
//! SwiftShader draws into a multisampled sRGB target far more slowly than into a plain
//! one. On WebGPU it is plain 8-bit, its samples sRGB-encoded by the object's shader and
//! decoded and averaged by the composite (frame 264 to 206 ms with a read-back each,
//! 1280x720); WebGL2 cannot bind a multisampled texture to a shader, so there it is half
//! float, resolved by the pass.
//!
//! A caller with a render pass of its own (the viewer's egui pass) can have a layered or
//! sky-only frame drawn straight into it ([`Renderer::draw_into`]), with no texture of the
//! picture between: [`Renderer::encode_layer`] records the object's layer before that
//! pass, and in it the sky is drawn, then the layer laid over it by a pipeline of the
//! sky's shader that blends in linear light itself (the target there need not be sRGB),
//! looking up the sky again only where the object covers a pixel in part. The same
//! picture up to the shader's own sRGB rounding (at most 1 of 255). A sphere's layer is
//! laid over its silhouette grown by 1.5 px ([`grown_hull`]) instead of its whole
//! rectangle, whose corners hold no sample: SwiftShader pays every lookup of the shader on
//! each pixel it draws, branch or not (read-back frame 202 to 180 ms on WebGPU, 279 to 255
//! ms on WebGL2, medians of interleaved rounds).
//!
//! The sky is drawn first, with no depth test, and the object over it: measured on
//! lavapipe at 4x, testing the sky's depth per sample cost more than the shading it saved
//! under the object (median 63 ms against 65 ms; at 1x the two orders are even). Instead
//! the sky leaves out a polygon inside a sphere's silhouette ([`sky_ring`]), which the
//! sphere covers anyway (one at least 80 px in radius: nearer, the rim's partly covered
//! pixels could fall inside the polygon). A built-in shape's hidden faces are culled ([`Cull`]), and a
//! shape alone is drawn without a depth test or depth buffer. Every pixel these change would be one the
//! CPU reference, which does none of them, disagrees with: a test checks it from outside,
//! from inside and through a near plane that cuts the shape open.

use crate::environment::{GpuEnvironment, MipGenerator};
use crate::model::{
    GpuDraw, MeshArrays, VERTEX_STRIDE, default_material, material_layout, upload_draw, upload_model,
};
use crate::passes::{sampler_entry, texture_entry, uniform_entry};
use crate::timing::PassTimer;
use crate::uniforms::{EnvUniformInfo, ObjectUniforms, SkyUniforms, Viewpoint};
use crate::{RenderError, shaders};
use envmap_core::ibl::{Needs, PreparedEnvironment};
use envmap_core::model::Model;
use envmap_core::{Builtin, Face, OrbitCamera, Scene, Shape};
use glam::{Mat4, Vec3};

/// Depth format: supported everywhere, WebGL2 included.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// What the renderer draws into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RendererConfig {
    /// Format of the views passed to [`Renderer::encode`].
    pub target_format: wgpu::TextureFormat,
    /// MSAA samples: 4, or 1 for none. Lowered to 1 when the format cannot do 4.
    pub sample_count: u32,
    /// The layered frame's object layer. The browser build picks [`LayerFormat::Samples`]
    /// on WebGPU and [`LayerFormat::HalfFloat`] on WebGL2 (faster on SwiftShader); native
    /// frames keep the target's format, which gives one pass's picture.
    pub layers: LayerFormat,
}

/// What a layered frame's multisampled object layer is, and where it is resolved. Every
/// kind averages the samples in linear light; a kind the adapter cannot draw falls back
/// to [`LayerFormat::Target`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LayerFormat {
    /// The target's own format: a layer of the frame's size resolved in the composite's
    /// shader, the same samples one pass draws; on GL, the object's rectangle alone,
    /// resolved by the pass.
    #[default]
    Target,
    /// Half float (linear), resolved by the pass.
    HalfFloat,
    /// Plain 8-bit samples that the object's shader sRGB-encodes, resolved in the
    /// composite's shader (for an sRGB target; a multisampled texture bound to a shader,
    /// which WebGL2 cannot do).
    Samples,
}

impl Default for RendererConfig {
    fn default() -> Self {
        RendererConfig {
            target_format: wgpu::TextureFormat::Rgba8UnormSrgb,
            sample_count: 4,
            layers: LayerFormat::Target,
        }
    }
}

struct Targets {
    size: (u32, u32),
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

/// The object's multisampled rectangle of a layered frame: its targets, the texture its
/// pass writes, and the bind group that lays that over the sky.
struct Layer {
    // With the resolve in the pass: the multisampled colour and depth; with the resolve
    // in the composite's shader, the depth alone (the colour is `written`).
    targets: Targets,
    // What the object's pass leaves: the one-sample texture it resolves into, or the
    // multisampled texture itself, which the composite resolves. Bound by `composite`.
    written: wgpu::TextureView,
    composite: wgpu::BindGroup,
    // Where the frame's pixels fall on it, and the group that reads it for draw_into.
    over: Option<(wgpu::Buffer, wgpu::BindGroup)>,
}

/// The format of a layer resolved in the composite's shader: plain 8-bit, its samples
/// sRGB-encoded by the object's shader, so they hold what an sRGB target would.
const SAMPLES_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The format of a half-float layer (linear, resolved by the pass).
const HALF_FLOAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// How a frame is drawn (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// One pass at the configured sample count: the sky, then the object over it.
    Single,
    /// Multisampling configured, but nothing to antialias: one pass at one sample.
    SkyOnly,
    /// The object's rectangle multisampled and laid over a sky drawn at one sample.
    Layered {
        /// The rectangle in pixels: left, top, width, height.
        rect: [u32; 4],
    },
}

/// A layered frame pays off while the object's rectangle stays below this share of the
/// picture (a full-frame layer costs the single pass plus the composite).
const LAYER_MAX_SHARE: f32 = 0.6;
/// Layer sizes are rounded up to this many pixels, so that an object moving or turning
/// does not make new textures every frame.
const LAYER_STEP: u32 = 64;

/// One picture's state: uniforms, bind groups and render targets.
pub struct Picture {
    sky_uniforms: wgpu::Buffer,
    object_uniforms: wgpu::Buffer,
    // Built for the environment of this generation.
    bind_groups: Option<(u64, wgpu::BindGroup, wgpu::BindGroup)>,
    targets: Option<Targets>,
    // What this frame draws, set by prepare.
    shape: Option<Shape>,
    draw_sky: bool,
    clear: wgpu::Color,
    // The pipelines this frame uses, indices into the renderer's.
    sky_pipeline: usize,
    object_pipeline: usize,
    // The same with back faces culled, for a model's primitives that are not double-sided.
    object_pipeline_front_only: Option<usize>,
    kind: FrameKind,
    layer: Option<Layer>,
    // The scene's other objects, drawn after the main one.
    props: Vec<PropDraw>,
    // The main object's dynamic cube map, when the scene has dynamic reflections on.
    dynamic: Option<crate::dynamic::DynamicCube>,
    // The main object reads the dynamic cube this frame.
    use_dynamic: bool,
    // The sky's triangles when they leave out the inside of the sphere's silhouette
    // (sky_ring), and how many of its vertices this frame draws (0: the full-screen
    // triangle).
    sky_ring: wgpu::Buffer,
    sky_ring_vertices: u32,
    // The built-in sphere drawn as its silhouette (sphere_hull): indices into its mesh's
    // vertices, and how many this frame draws (0: the whole mesh).
    sphere_hull: wgpu::Buffer,
    sphere_hull_indices: u32,
    // That silhouette grown by more than a sample's reach (grown_hull), in NDC, where
    // draw_into lays the layer over the sky (0: the object's whole rectangle).
    over_hull: wgpu::Buffer,
    over_hull_vertices: u32,
    // The object's pass has a depth buffer (something in it is depth-tested).
    depth: bool,
    // The size prepared, and the sky's variant.
    size: (u32, u32),
    sky_variant: Option<Variant>,
    // The pipelines draw_into uses, when prepare_into has found it can: the sky's, and
    // for a layered frame the composite's.
    direct: Option<(usize, Option<usize>)>,
}

/// One of the scene's other objects in a picture: its uniforms, its bind group (for the
/// environment generation it was made with), its shape and its pipeline.
struct PropDraw {
    uniforms: wgpu::Buffer,
    group: Option<(u64, wgpu::BindGroup)>,
    shape: Builtin,
    pipeline: usize,
}

impl Picture {
    /// How the last prepared frame is drawn.
    pub fn kind(&self) -> FrameKind {
        self.kind
    }

    /// The dynamic cube map's texture (linear `Rgba16Float`, nearness in alpha), once a
    /// frame with dynamic reflections has been prepared.
    pub fn dynamic_cube(&self) -> Option<&wgpu::Texture> {
        self.dynamic.as_ref().map(|d| &d.texture)
    }

    /// How many faces of the dynamic cube map the last prepared frame captured (0 without
    /// dynamic reflections).
    pub fn captured_faces(&self) -> u32 {
        match (&self.dynamic, self.use_dynamic) {
            (Some(d), true) => d.last_faces,
            _ => 0,
        }
    }
}

/// `TONEMAP` for a dynamic capture: linear radiance, unclamped (`tonemap.wgsl`).
const LINEAR_TONEMAP: u32 = 4;

/// The sky's full-screen triangle in NDC: it covers the viewport.
const FULLSCREEN: [[f32; 2]; 3] = [[-1.0, -1.0], [3.0, -1.0], [-1.0, 3.0]];

/// Sides of the polygon the sky leaves out inside a sphere's silhouette ([`sky_ring`]).
const RING_SIDES: usize = 32;

/// Vertices of the sky's triangles around that polygon.
const RING_VERTICES: usize = RING_SIDES * 6;

/// Vertices of the built-in sphere's mesh (`Mesh::uv_sphere(64, 32)`): its silhouette has
/// fewer, and a triangulation of it fewer than three indices a vertex.
const SPHERE_VERTICES: usize = 65 * 33;

/// The faces an object's pipeline leaves out.
///
/// A closed convex built-in shape seen from outside shows only its front faces, and from
/// inside only its back faces (which the shader flips), so the rasterizer may skip the
/// others. With none culled, a sphere's hidden half went through the depth test sample
/// by sample: on lavapipe at 4x the default layered frame's object pass took 27.4 ms
/// with it and 15.8 ms without (the picture the same but for 1 pixel in 921 600).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cull {
    /// Every face is drawn: models (their insides may show; their primitives that are not
    /// double-sided are drawn with `Back` instead), and an eye near a built-in shape's
    /// surface, where the near plane may cut it open and show its other side.
    Nothing,
    /// The eye is outside (or the model's material single-sided): back faces are hidden.
    Back,
    /// The eye is inside (for the plane: below it): front faces are hidden.
    Front,
}

impl Cull {
    /// What `object` may leave out, seen from `eye` through a near plane at `near`.
    fn seen_from(object: &envmap_core::SceneObject, eye: Vec3, near: f32) -> Cull {
        let t = &object.transform;
        let p = t.matrix().inverse().transform_point3(eye);
        // Signed distance outside the shape in its own unit space (the plane: above it,
        // where its front faces look).
        let outside = match object.shape {
            Shape::Sphere => p.length() - 1.0,
            Shape::Cube => p.abs().max_element() - 1.0,
            Shape::Plane => p.y,
            Shape::Model => return Cull::Nothing,
        };
        // The sphere's mesh lies inside the unit sphere by up to 0.25 % of its radius
        // (64 x 32 quads): an eye between the two could see either side. And where the
        // near plane cuts the surface, the faces behind the cut show (the CPU reference's
        // rays meet them too): the surface must lie beyond the near plane everywhere in
        // the frustum, which holds when it is 4 near distances away (a corner ray at up
        // to 75° from the view axis). `outside` times the smallest scale is at most the
        // distance in world units.
        const MARGIN: f32 = 0.01;
        let clear_of_near_plane = outside.abs() * t.scale.min_element() > 4.0 * near;
        if outside.abs() <= MARGIN || !clear_of_near_plane {
            Cull::Nothing
        } else if outside > 0.0 {
            Cull::Back
        } else {
            Cull::Front
        }
    }

    fn mode(self) -> Option<wgpu::Face> {
        match self {
            Cull::Nothing => None,
            Cull::Back => Some(wgpu::Face::Back),
            Cull::Front => Some(wgpu::Face::Front),
        }
    }
}

/// What a pipeline is specialised for: the shaders' pipeline constants, and for objects
/// the faces culled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Variant {
    /// `GLOSSY`: the prefiltered chain and split-sum Fresnel (object only).
    glossy: bool,
    /// `DIFFUSE_IBL` (object only).
    diffuse_ibl: bool,
    /// `TONEMAP`.
    tonemap: u32,
    /// `TRANSMISSION` (object only).
    transmission: bool,
    /// `LOCAL_PROBE`: box-projected lookups.
    local: bool,
    /// `DYNAMIC`: depth-corrected lookups in a dynamic cube (object only).
    dynamic: bool,
    /// The faces left out (object only).
    cull: Cull,
    /// Depth-tested, in a pass with a depth buffer. An object drawn alone with its hidden
    /// faces culled covers each pixel once, and the sky lies under it anyway: without the
    /// test the default frame took 0.7 ms less at 1x and 2.5 ms less at 4x (layered) on
    /// lavapipe, and without the depth buffer (whose clear costs even when nothing
    /// tests it) about 2 ms less at 4x in one pass (at 1x, within the noise). The sky's
    /// pipeline for a pass without one has no depth state.
    depth_test: bool,
}

impl Variant {
    fn sky(scene: &Scene) -> Variant {
        Variant {
            glossy: false,
            diffuse_ibl: false,
            tonemap: scene.tonemap.index(),
            transmission: false,
            local: scene.probe.local,
            dynamic: false,
            cull: Cull::Nothing,
            depth_test: true,
        }
    }

    /// `model_transmissive`: the model on show has a primitive with its own transmission.
    fn object(scene: &Scene, model_transmissive: bool) -> Variant {
        let model_clear = model_transmissive
            && scene.material.env_mapping
            && scene.object.is_some_and(|o| o.shape == envmap_core::Shape::Model);
        Variant {
            glossy: scene.glossy(),
            diffuse_ibl: scene.diffuse_from_sh(),
            tonemap: scene.tonemap.index(),
            transmission: scene.transmissive() || model_clear,
            // A dynamic cube is read depth-corrected; what it does not hold, through the
            // probe.
            local: scene.probe.local,
            dynamic: scene.dynamic_on(),
            cull: Cull::Nothing,
            depth_test: true,
        }
    }

    /// One of the other objects, made of `m`.
    fn prop(scene: &Scene, m: &envmap_core::Material) -> Variant {
        Variant {
            glossy: m.env_mapping && m.roughness > 0.0,
            diffuse_ibl: scene.diffuse_ibl,
            tonemap: scene.tonemap.index(),
            transmission: m.env_mapping && m.transmission.is_on(),
            local: scene.probe.local,
            dynamic: false,
            cull: Cull::Nothing,
            depth_test: true,
        }
    }

    /// The same, drawn into a dynamic capture.
    fn captured(self) -> Variant {
        Variant { tonemap: LINEAR_TONEMAP, ..self }
    }

    /// The same, leaving out what `object` hides from `eye` (near plane at `near`).
    fn culled(self, object: &envmap_core::SceneObject, eye: Vec3, near: f32) -> Variant {
        Variant { cull: Cull::seen_from(object, eye, near), ..self }
    }

    /// The same, without the depth test when `alone` (the only object) and culled.
    fn alone(self, alone: bool) -> Variant {
        Variant { depth_test: !(alone && self.cull != Cull::Nothing), ..self }
    }

    /// The pipeline constants, for a target that needs the shader's sRGB encoding or not.
    fn constants(self, object: bool, encode_srgb: bool) -> Vec<(&'static str, f64)> {
        use envmap_core::probe;
        let mut c = vec![
            ("TONEMAP", self.tonemap as f64),
            ("LOCAL_PROBE", self.local as u32 as f64),
            ("ENCODE_SRGB", encode_srgb as u32 as f64),
        ];
        if object {
            c.push(("GLOSSY", self.glossy as u32 as f64));
            c.push(("DIFFUSE_IBL", self.diffuse_ibl as u32 as f64));
            c.push(("TRANSMISSION", self.transmission as u32 as f64));
            c.push(("DYNAMIC", self.dynamic as u32 as f64));
            c.push(("DEPTH_SEARCH_STEPS", probe::DEPTH_SEARCH_STEPS as f64));
            c.push(("DEPTH_REFINE_STEPS", probe::DEPTH_REFINE_STEPS as f64));
            c.push(("DEPTH_SEARCH_NEAR", probe::DEPTH_SEARCH_NEAR as f64));
            c.push(("DEPTH_SEARCH_FAR", probe::DEPTH_SEARCH_FAR as f64));
        }
        c
    }
}

/// A pipeline to warm up: the sky (in the multisampled pass, or at one sample for layered
/// frames) or the object.
#[derive(Clone, Copy)]
enum Warm {
    Sky(bool, Variant),
    Object(Variant),
    // The object into a layer of a format other than the target's.
    Layer(Variant),
    // The sky, and the layer over it, drawn into a caller's pass (Renderer::draw_into).
    Direct(Variant),
}

/// The variants one change away from `scene`'s (its own among them): sky and object
/// under every tone mapper and with the local probe turned the other way, and the object
/// with glossy, diffuse IBL and transmission each turned the other way; with
/// `model_front_only` (the model has single-sided primitives), each object variant with
/// back faces culled too.
fn neighbours(
    scene: &Scene,
    model_transmissive: bool,
    model_front_only: bool,
) -> (Vec<Variant>, Vec<Variant>) {
    let tonemaps = |v: Variant| {
        envmap_core::tonemap::ToneMapper::ALL.into_iter().map(move |t| Variant { tonemap: t.index(), ..v })
    };
    // A built-in shape is most often seen from outside; from inside is a camera move away.
    let outside = match scene.object.map(|o| o.shape) {
        Some(Shape::Model) | None => Cull::Nothing,
        Some(_) => Cull::Back,
    };
    let alone = scene.props.is_empty();
    let object = Variant { cull: outside, ..Variant::object(scene, model_transmissive) }.alone(alone);
    let mut objects: Vec<Variant> = tonemaps(object).collect();
    if outside == Cull::Back {
        objects.push(Variant { cull: Cull::Front, ..object });
    }
    objects.push(Variant { glossy: !object.glossy, ..object });
    objects.push(Variant { diffuse_ibl: !object.diffuse_ibl, ..object });
    objects.push(Variant { transmission: !object.transmission, ..object });
    objects.push(Variant { local: !object.local, ..object });
    if !scene.props.is_empty() {
        // With other objects, dynamic reflections are a toggle away too.
        objects.push(Variant { dynamic: !object.dynamic, ..object });
    }
    if model_front_only && scene.object.is_some_and(|o| o.shape == Shape::Model) {
        let front_only: Vec<Variant> = objects.iter().map(|&v| Variant { cull: Cull::Back, ..v }).collect();
        objects.extend(front_only);
    }
    // The sky in the object's pass has a depth buffer when something there is tested.
    let depth = !alone || (scene.object.is_some() && object.depth_test);
    let sky = Variant { depth_test: depth, ..Variant::sky(scene) };
    let mut skies: Vec<Variant> = tonemaps(sky).collect();
    skies.push(Variant { local: !sky.local, ..sky });
    (skies, objects)
}

/// The modules and layouts pipelines are made from, kept to make new variants.
#[derive(Clone)]
struct PipelineSource {
    sky_module: wgpu::ShaderModule,
    object_module: wgpu::ShaderModule,
    sky_layout: wgpu::PipelineLayout,
    object_layout: wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    sample_count: u32,
    /// The shaders encode sRGB themselves (`ENCODE_SRGB`): the target is not sRGB and
    /// shows what they write (a dynamic capture is linear and is not).
    encode_srgb: bool,
}

impl PipelineSource {
    /// The sky in the object's multisampled pass, drawn before it (`layered` false), or
    /// at one sample with no depth, for sky-only frames and under a layered frame's
    /// object (`layered` true).
    fn sky(&self, device: &wgpu::Device, variant: Variant, layered: bool) -> wgpu::RenderPipeline {
        let constants = variant.constants(false, self.encode_srgb);
        self.sky_module_pipeline(device, variant, layered, &self.sky_layout, ("vs_sky", "fs_sky"), &constants)
    }

    /// The layered frame's object over the sky, drawn into a caller's pass at one sample
    /// ([`Direct`]): `samples` reads the layer's samples (decoded with `decode`), else the
    /// resolved layer.
    fn over(
        &self,
        device: &wgpu::Device,
        variant: Variant,
        layout: &wgpu::PipelineLayout,
        samples: bool,
        decode: bool,
    ) -> wgpu::RenderPipeline {
        let mut constants = variant.constants(false, self.encode_srgb);
        constants.push(("DECODE_SAMPLES", decode as u32 as f64));
        let fragment = if samples { "fs_sky_over_samples" } else { "fs_sky_over_layer" };
        self.sky_module_pipeline(device, variant, true, layout, ("vs_sky_over", fragment), &constants)
    }

    /// A pipeline of the sky's module drawing its triangles in NDC.
    fn sky_module_pipeline(
        &self,
        device: &wgpu::Device,
        variant: Variant,
        layered: bool,
        layout: &wgpu::PipelineLayout,
        (vertex, fragment): (&str, &str),
        constants: &[(&str, f64)],
    ) -> wgpu::RenderPipeline {
        let options = wgpu::PipelineCompilationOptions { constants, ..Default::default() };
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(fragment),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module: &self.sky_module,
                entry_point: Some(vertex),
                compilation_options: options.clone(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<[f32; 2]>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x2],
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            // Drawn first, under everything: a depth test costs more than the shading it
            // saves under the object (measured on lavapipe, see the module docs).
            depth_stencil: (!layered && variant.depth_test).then_some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::Always),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: if layered { 1 } else { self.sample_count },
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &self.sky_module,
                entry_point: Some(fragment),
                compilation_options: options,
                targets: &[Some(wgpu::ColorTargetState::from(self.format))],
            }),
            multiview_mask: None,
            cache: None,
        })
    }

    fn object(&self, device: &wgpu::Device, variant: Variant) -> wgpu::RenderPipeline {
        let constants = variant.constants(true, self.encode_srgb);
        let options = wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() };
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("reflective object"),
            layout: Some(&self.object_layout),
            vertex: wgpu::VertexState {
                module: &self.object_module,
                entry_point: Some("vs_object"),
                compilation_options: options.clone(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: VERTEX_STRIDE,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2],
                })],
            },
            // From inside an object its back faces show, flipped in the shader, as the CPU
            // reference does: only what the eye cannot see is culled (Cull).
            primitive: wgpu::PrimitiveState { cull_mode: variant.cull.mode(), ..Default::default() },
            depth_stencil: variant.depth_test.then_some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState { count: self.sample_count, ..Default::default() },
            fragment: Some(wgpu::FragmentState {
                module: &self.object_module,
                entry_point: Some("fs_object"),
                compilation_options: options,
                targets: &[Some(wgpu::ColorTargetState::from(self.format))],
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}

/// Where a layered frame's samples are averaged, and so what its layer covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Resolve {
    /// By the object's pass. The layer is the object's rectangle alone, drawn through
    /// the frame's projection moved onto it ([`onto_rect`]); a resolve of the whole
    /// frame would cost what the layer saves. That projection rounds vertices otherwise
    /// than the frame's, so samples lying on an edge may fall to its other side.
    Pass,
    /// In the composite's shader, from the samples as the texture reads them (the
    /// target's own format, sRGB decoded). The layer is the frame's size and drawn with
    /// the frame's own projection, scissored to the object's rectangle, so it holds
    /// exactly the samples one multisampled pass draws there.
    Shader,
    /// The same, from samples the object's shader sRGB-encoded into a plain target.
    ShaderDecoding,
}

/// What lays a layered frame's object over its sky: from the resolved layer, or from
/// its samples, resolving them itself.
struct Compositor {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    resolve: Resolve,
    // The layer's colour format.
    format: wgpu::TextureFormat,
}

impl Compositor {
    fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        layer: wgpu::TextureFormat,
        resolve: Resolve,
    ) -> Result<Self, RenderError> {
        let module = shaders::create_module(device, shaders::COMPOSITE)?;
        let entry = layer_entry(resolve != Resolve::Pass);
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("composite"),
            entries: &[entry],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("composite"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let target = wgpu::ColorTargetState {
            format,
            blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        };
        let fragment = match resolve {
            Resolve::Pass => "fs_composite",
            Resolve::Shader => "fs_composite_samples",
            Resolve::ShaderDecoding => "fs_composite_encoded_samples",
        };
        let pipeline = crate::passes::fullscreen_pipeline(
            device,
            "composite",
            &pipeline_layout,
            &module,
            ("vs_composite", fragment),
            target,
        );
        Ok(Compositor { layout, pipeline, resolve, format: layer })
    }

    /// Whether the layer is the frame's size, drawn with the frame's projection.
    fn frame_sized(&self) -> bool {
        self.resolve != Resolve::Pass
    }

    /// The layer `asked` for, where `adapter` can draw it for targets of `format` at
    /// `samples`, else the target's format: its colour format, and where it is resolved.
    fn layer(
        adapter: &wgpu::Adapter,
        asked: LayerFormat,
        format: wgpu::TextureFormat,
        samples: u32,
    ) -> (wgpu::TextureFormat, Resolve) {
        let flags = |f| adapter.get_texture_format_features(f).flags;
        // GLSL ES 3.00 (WebGL2, and wgpu's GL backend) cannot bind a multisampled texture.
        let shader_reads_samples = adapter.get_info().backend != wgpu::Backend::Gl;
        match asked {
            LayerFormat::Samples
                if shader_reads_samples
                    && format.is_srgb()
                    && flags(SAMPLES_FORMAT).sample_count_supported(samples) =>
            {
                (SAMPLES_FORMAT, Resolve::ShaderDecoding)
            }
            LayerFormat::HalfFloat
                if flags(HALF_FLOAT).sample_count_supported(samples)
                    && flags(HALF_FLOAT).contains(wgpu::TextureFormatFeatureFlags::MULTISAMPLE_RESOLVE) =>
            {
                (HALF_FLOAT, Resolve::Pass)
            }
            _ if shader_reads_samples => (format, Resolve::Shader),
            _ => (format, Resolve::Pass),
        }
    }
}

/// What draws a picture straight into a caller's render pass ([`Renderer::draw_into`]):
/// the sky, and the layered frame's object over it, for a target of one format at one
/// sample. The viewer draws so into egui's own pass, with no texture of its own between
/// (in the browser the copy of that texture cost about a tenth of the frame).
struct Direct {
    source: PipelineSource,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    skies: Vec<(Variant, wgpu::RenderPipeline)>,
    overs: Vec<(Variant, wgpu::RenderPipeline)>,
}

impl Direct {
    /// The sky's pipeline for `variant`, and with a layered frame's `resolve` the layer's
    /// over it: indices into `skies` and `overs`, made on first use.
    fn pipelines(
        &mut self,
        device: &wgpu::Device,
        variant: Variant,
        resolve: Option<Resolve>,
    ) -> (usize, Option<usize>) {
        let Direct { source, pipeline_layout, skies, overs, .. } = self;
        let sky = Renderer::pipeline_for(skies, variant, |v| source.sky(device, v, true));
        let over = resolve.map(|r| {
            Renderer::pipeline_for(overs, variant, |v| {
                source.over(device, v, pipeline_layout, r != Resolve::Pass, r == Resolve::ShaderDecoding)
            })
        });
        (sky, over)
    }

    /// The group the object's layer is read through: its texture (binding 0 resolved,
    /// 1 multisampled) and where the frame's pixels fall on it (2).
    fn layer_entries(samples: bool) -> [wgpu::BindGroupLayoutEntry; 2] {
        [layer_entry(samples), uniform_entry(2, wgpu::ShaderStages::FRAGMENT, false, None)]
    }
}

/// How the object's layer is bound: resolved (binding 0), or its samples (binding 1).
fn layer_entry(samples: bool) -> wgpu::BindGroupLayoutEntry {
    if samples {
        wgpu::BindGroupLayoutEntry {
            binding: 1,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: true,
            },
            count: None,
        }
    } else {
        texture_entry(0, wgpu::TextureViewDimension::D2)
    }
}

/// Where a frame's pixels fall on its object's layer (skybox.wgsl's `Over`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct OverUniforms {
    origin: [f32; 2],
    size: [f32; 2],
}

/// Draws a scene with a camera and an environment into a texture view.
pub struct Renderer {
    config: RendererConfig,
    adapter: wgpu::Adapter,
    bind_layout: wgpu::BindGroupLayout,
    source: PipelineSource,
    // Specialised pipelines, made on first use (compiling one takes tens of ms on lavapipe).
    sky_pipelines: Vec<(Variant, wgpu::RenderPipeline)>,
    // The sky at one sample, for layered and sky-only frames.
    layered_sky_pipelines: Vec<(Variant, wgpu::RenderPipeline)>,
    object_pipelines: Vec<(Variant, wgpu::RenderPipeline)>,
    // Dynamic captures: the same shaders into a linear half-float cube face, one sample.
    capture_source: PipelineSource,
    capture_sky_pipelines: Vec<(Variant, wgpu::RenderPipeline)>,
    capture_object_pipelines: Vec<(Variant, wgpu::RenderPipeline)>,
    // With multisampling only.
    compositor: Option<Compositor>,
    // The object in a layer of a format other than the target's.
    layer_source: PipelineSource,
    layer_object_pipelines: Vec<(Variant, wgpu::RenderPipeline)>,
    // Layered frames allowed (off: every frame with an object is one pass).
    layers: bool,
    sampler: wgpu::Sampler,
    mips: MipGenerator,
    prefilterer: crate::prefilter::Prefilterer,
    env: Option<GpuEnvironment>,
    // Environments shown before, newest last, kept to come back to without a new upload.
    cache: Vec<GpuEnvironment>,
    env_generation: u64,
    // The built-in shapes uploaded so far, drawn like a model's primitives.
    builtins: Vec<(Builtin, GpuDraw)>,
    material_layout: wgpu::BindGroupLayout,
    default_material: wgpu::BindGroup,
    model: Option<Vec<GpuDraw>>,
    // The model's bounds in its own space, for the layered frame's rectangle.
    model_bounds: Option<(Vec3, Vec3)>,
    // Whether a primitive of the model brings its own transmission.
    model_transmissive: bool,
    // Whether a primitive of the model is single-sided (glTF's `doubleSided` false).
    model_front_only: bool,
    // The built-in sphere's mesh vertices, once uploaded, for its silhouette (sphere_hull).
    sphere_positions: Vec<Vec3>,
    // The sky's full-screen triangle, in NDC.
    fullscreen: wgpu::Buffer,
    // Pictures drawn straight into callers' passes, once asked for (draw_into_format).
    direct: Option<Direct>,
}

impl Renderer {
    /// Build the pipelines for `config` on `device` (created from `adapter`).
    pub fn new(
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        config: RendererConfig,
    ) -> Result<Self, RenderError> {
        let features = adapter.get_texture_format_features(config.target_format);
        let sample_count =
            if config.sample_count > 1 && features.flags.sample_count_supported(config.sample_count) {
                config.sample_count
            } else {
                1
            };
        let config = RendererConfig { sample_count, ..config };
        let sky_module = shaders::create_module(device, shaders::SKYBOX)?;
        let object_module = shaders::create_module(device, shaders::REFLECT)?;
        let bind_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("envmap"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT, false, None),
                texture_entry(1, wgpu::TextureViewDimension::Cube),
                sampler_entry(2),
                // The GGX-prefiltered chain (the sky leaves it unused).
                texture_entry(3, wgpu::TextureViewDimension::Cube),
                // The environment itself, when 1 is a dynamic cube (a mirror's rays that
                // meet nothing near read it); else the same as 1.
                texture_entry(4, wgpu::TextureViewDimension::Cube),
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("envmap"),
            bind_group_layouts: &[Some(&bind_layout)],
            immediate_size: 0,
        });
        let material_layout = material_layout(device);
        let object_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("reflective object"),
            bind_group_layouts: &[Some(&bind_layout), Some(&material_layout)],
            immediate_size: 0,
        });
        let source = PipelineSource {
            sky_module,
            object_module,
            sky_layout: layout,
            object_layout,
            format: config.target_format,
            sample_count,
            encode_srgb: !config.target_format.is_srgb(),
        };
        // The default look (mirror, constant ambient, no tone mapping) is ready at once.
        let plain = Variant::sky(&Scene::default());
        // The default sphere alone needs no depth buffer.
        let in_pass = Variant { depth_test: false, ..plain };
        let sky_pipelines = vec![(in_pass, source.sky(device, in_pass, false))];
        let layered_sky_pipelines =
            if sample_count > 1 { vec![(plain, source.sky(device, plain, true))] } else { Vec::new() };
        let (layer_format, resolve) =
            Compositor::layer(adapter, config.layers, config.target_format, sample_count);
        let compositor = if sample_count > 1 {
            Some(Compositor::new(device, config.target_format, layer_format, resolve)?)
        } else {
            None
        };
        // Layered frames are the default where they are one pass's picture exactly.
        let layers = compositor.as_ref().is_some_and(|c| c.resolve == Resolve::Shader);
        // The default sphere alone, seen from outside.
        let plain = Variant { cull: Cull::Back, ..Variant::object(&Scene::default(), false) }.alone(true);
        let object_pipelines = vec![(plain, source.object(device, plain))];
        let capture_source = PipelineSource {
            format: crate::dynamic::FORMAT,
            sample_count: 1,
            encode_srgb: false,
            ..source.clone()
        };
        let layer_source = PipelineSource {
            format: layer_format,
            encode_srgb: resolve == Resolve::ShaderDecoding,
            ..source.clone()
        };
        // Trilinear and clamped: the seamless cube filter handles the edges.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("environment"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        Ok(Renderer {
            config,
            adapter: adapter.clone(),
            bind_layout,
            source,
            sky_pipelines,
            layered_sky_pipelines,
            object_pipelines,
            capture_source,
            capture_sky_pipelines: Vec::new(),
            capture_object_pipelines: Vec::new(),
            compositor,
            layer_source,
            layer_object_pipelines: Vec::new(),
            layers,
            sampler,
            mips: MipGenerator::new(device)?,
            prefilterer: crate::prefilter::Prefilterer::new(device)?,
            env: None,
            cache: Vec::new(),
            env_generation: 0,
            builtins: Vec::new(),
            default_material: default_material(device, queue, &material_layout)?,
            material_layout,
            model: None,
            model_bounds: None,
            model_transmissive: false,
            model_front_only: false,
            sphere_positions: Vec::new(),
            fullscreen: {
                use wgpu::util::DeviceExt;
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("full-screen triangle"),
                    contents: bytemuck::cast_slice(&FULLSCREEN),
                    usage: wgpu::BufferUsages::VERTEX,
                })
            },
            direct: None,
        })
    }

    /// Upload a glTF model (or drop the current one), for scenes whose object is
    /// [`Shape::Model`]. The old model stays if this fails.
    pub fn set_model(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        model: Option<&Model>,
    ) -> Result<(), RenderError> {
        self.model = match model {
            Some(m) => Some(crate::gpu::catching(device, &m.label, || {
                upload_model(device, queue, &self.material_layout, m)
            })?),
            None => None,
        };
        self.model_bounds = model.map(|m| m.bounds);
        self.model_transmissive =
            model.is_some_and(|m| m.primitives.iter().any(|p| p.material.transmission.is_some()));
        self.model_front_only = model.is_some_and(|m| m.primitives.iter().any(|p| !p.material.double_sided));
        Ok(())
    }

    /// Allow layered frames, or draw every frame with an object in one pass at the
    /// configured sample count. The default allows them where their layer is the frame's
    /// size ([`LayerFormat::Target`] where shaders read multisampled textures), which
    /// gives one pass's picture; the viewer allows them everywhere.
    pub fn set_layers(&mut self, on: bool) {
        self.layers = on;
    }

    /// Whether a model is uploaded.
    pub fn has_model(&self) -> bool {
        self.model.is_some()
    }

    /// A new picture, to be prepared before it is drawn.
    pub fn new_picture(&self, device: &wgpu::Device) -> Picture {
        let uniform = |label, size| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        Picture {
            sky_uniforms: uniform("sky uniforms", std::mem::size_of::<SkyUniforms>() as u64),
            object_uniforms: uniform("object uniforms", std::mem::size_of::<ObjectUniforms>() as u64),
            bind_groups: None,
            targets: None,
            shape: None,
            draw_sky: false,
            clear: wgpu::Color::BLACK,
            sky_pipeline: 0,
            object_pipeline: 0,
            object_pipeline_front_only: None,
            kind: FrameKind::Single,
            layer: None,
            props: Vec::new(),
            dynamic: None,
            use_dynamic: false,
            sky_ring: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sky ring"),
                size: (RING_VERTICES * std::mem::size_of::<[f32; 2]>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            sky_ring_vertices: 0,
            sphere_hull: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sphere hull"),
                size: (3 * SPHERE_VERTICES * std::mem::size_of::<u32>()) as u64,
                usage: wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            sphere_hull_indices: 0,
            over_hull: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("layer over the sky"),
                size: (3 * SPHERE_VERTICES * std::mem::size_of::<[f32; 2]>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            over_hull_vertices: 0,
            depth: true,
            size: (0, 0),
            sky_variant: None,
            direct: None,
        }
    }

    /// The configuration in effect (the sample count may have been lowered).
    pub fn config(&self) -> RendererConfig {
        self.config
    }

    /// The environment on the GPU, if one was set.
    pub fn environment(&self) -> Option<&GpuEnvironment> {
        self.env.as_ref()
    }

    /// How many environments besides the current one stay on the GPU.
    pub const CACHED_ENVIRONMENTS: usize = 3;

    /// Show a new environment, replacing the old one only on success. One shown before
    /// (the same key) comes back from the cache with what was made from it. Parts that
    /// `env` has and the GPU copy lacks (irradiance, a CPU-prefiltered chain) are taken
    /// over, so calling this again with the same environment, better prepared, adds them.
    /// Nothing here waits for the GPU.
    pub fn set_environment(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        env: &PreparedEnvironment,
    ) -> Result<&GpuEnvironment, RenderError> {
        if let Some(current) = self.env.as_mut().filter(|e| e.key == env.key()) {
            let had = (current.irradiance.is_some(), current.prefiltered.is_some());
            current.take_parts(device, queue, env);
            if had != (current.irradiance.is_some(), current.prefiltered.is_some()) {
                self.env_generation += 1;
            }
            return Ok(self.env.as_ref().expect("checked above"));
        }
        let mut gpu = match self.cache.iter().position(|e| e.key == env.key()) {
            // Shown before: its textures and prefilter are still here.
            Some(i) => self.cache.remove(i),
            None => crate::gpu::catching(device, env.label(), || {
                GpuEnvironment::upload(&self.adapter, device, queue, &mut self.mips, env)
            })?,
        };
        gpu.take_parts(device, queue, env);
        if let Some(old) = self.env.take() {
            self.cache.push(old);
            if self.cache.len() > Self::CACHED_ENVIRONMENTS {
                self.cache.remove(0);
            }
        }
        self.env_generation += 1;
        Ok(self.env.insert(gpu))
    }

    /// What the CPU must prepare of an environment for this renderer to draw `scene`
    /// ([`crate::environment::cpu_needs`]).
    pub fn cpu_needs(&self, scene: &Scene, hdr: bool) -> Needs {
        crate::environment::cpu_needs(&self.adapter, scene, hdr)
    }

    /// Run the GGX prefilter of the current environment again, wait for it, and return its
    /// wall time in milliseconds (for `envmap bench --prefilter`), each level timed by
    /// `timer` when given; `None` without an environment or where the GPU cannot render
    /// to its format (the CPU prefiltered it).
    pub fn prefilter_again(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        timer: Option<&mut PassTimer>,
    ) -> Option<f64> {
        let env = self.env.as_mut().filter(|e| e.can_prefilter_on_gpu())?;
        if env.prefiltered.is_none() {
            env.prefilter_on_gpu(device, queue, &mut self.prefilterer);
            self.env_generation += 1;
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
        }
        let p = env.prefiltered.as_ref()?;
        let start = web_time::Instant::now();
        self.prefilterer.run(
            device,
            queue,
            &env.view,
            &p.texture,
            env.size,
            p.texture.width(),
            p.levels,
            timer,
        );
        // A benchmark may wait: this is the one place that does.
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        Some(start.elapsed().as_secs_f64() * 1e3)
    }

    /// Build the current environment's mip chain again on the GPU, timed by `timer`, and
    /// wait for it; false where its mips came from the CPU (the format is not renderable).
    pub fn mips_again(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, timer: &mut PassTimer) -> bool {
        let Some(env) = self.env.as_ref().filter(|e| e.mips_on_gpu) else {
            return false;
        };
        self.mips.generate(device, queue, &env.texture, env.size, Some(timer));
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        true
    }

    /// The index of the main object's pipeline of `variant`: in the layer's format of its
    /// own (`own_layer`), or the pass's.
    fn main_pipeline(&mut self, device: &wgpu::Device, own_layer: bool, variant: Variant) -> usize {
        if own_layer {
            Self::pipeline_for(&mut self.layer_object_pipelines, variant, |v| {
                self.layer_source.object(device, v)
            })
        } else {
            Self::pipeline_for(&mut self.object_pipelines, variant, |v| self.source.object(device, v))
        }
    }

    /// The index of `variant` in `pipelines`, made with `make` when it is new.
    fn pipeline_for(
        pipelines: &mut Vec<(Variant, wgpu::RenderPipeline)>,
        variant: Variant,
        make: impl FnOnce(Variant) -> wgpu::RenderPipeline,
    ) -> usize {
        if let Some(i) = pipelines.iter().position(|(v, _)| *v == variant) {
            return i;
        }
        pipelines.push((variant, make(variant)));
        pipelines.len() - 1
    }

    /// Pipelines made so far, of every kind (for tests of [`Renderer::warm_up`]).
    pub fn pipeline_count(&self) -> usize {
        self.sky_pipelines.len()
            + self.layered_sky_pipelines.len()
            + self.object_pipelines.len()
            + self.capture_sky_pipelines.len()
            + self.capture_object_pipelines.len()
            + self.layer_object_pipelines.len()
            + self.direct.as_ref().map_or(0, |d| d.skies.len() + d.overs.len())
    }

    /// Make, and draw once into a tiny target, the next pipeline variant that `scene` is one
    /// change away from (another tone mapper; glossy, diffuse IBL or transmission turned
    /// the other way). Returns whether more remain; call it once a frame until it says
    /// none do, so that the first toggle costs no more than any other frame.
    ///
    /// Making the pipeline is not enough: lavapipe, like other drivers, compiles part of a
    /// shader for the draw state at the first draw, so the variant is drawn with the
    /// target format, sample count and depth state of the real frames. `picture` is the
    /// caller's own, kept for warming only.
    pub fn warm_up(
        &mut self,
        picture: &mut Picture,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &Scene,
    ) -> Result<bool, RenderError> {
        let (skies, objects) = neighbours(scene, self.model_transmissive, self.model_front_only);
        let layered = self.config.sample_count > 1;
        let is_new = |job: &Warm| match *job {
            Warm::Sky(false, v) => !self.sky_pipelines.iter().any(|(have, _)| *have == v),
            Warm::Sky(true, v) => !self.layered_sky_pipelines.iter().any(|(have, _)| *have == v),
            Warm::Object(v) => !self.object_pipelines.iter().any(|(have, _)| *have == v),
            Warm::Layer(v) => !self.layer_object_pipelines.iter().any(|(have, _)| *have == v),
            Warm::Direct(v) => self.direct.as_ref().is_some_and(|d| {
                !d.skies.iter().any(|(have, _)| *have == v)
                    || (layered && !d.overs.iter().any(|(have, _)| *have == v))
            }),
        };
        let own = self.own_layer_format();
        let mut jobs = skies
            .iter()
            .map(|&v| Warm::Sky(false, v))
            // At one sample the sky has no depth state whatever the object's pass has.
            .chain(
                skies.iter().filter(|_| layered).map(|&v| Warm::Sky(true, Variant { depth_test: true, ..v })),
            )
            .chain(objects.iter().map(|&v| Warm::Object(v)))
            // A layer holds the main object alone (never depth-tested then, when culled).
            .chain(objects.iter().filter(|_| layered && own).map(|&v| Warm::Layer(v)))
            .chain(skies.iter().map(|&v| Warm::Direct(Variant { depth_test: true, ..v })))
            .filter(is_new)
            .collect::<Vec<_>>()
            .into_iter();
        let Some(job) = jobs.next() else { return Ok(false) };
        // A frame that needs nothing not yet prepared (no chain, no SH), with the sphere on
        // screen, so that the object's pass exists; at 16 px it is one pass, never layered.
        let mut base = scene.clone();
        base.props.clear();
        base.dynamic.on = false;
        base.material.roughness = 0.0;
        base.diffuse_ibl = false;
        base.skybox = true;
        if base.object.is_none() {
            base.object = Scene::default().object;
        }
        let size = (16, 16);
        self.prepare(picture, device, queue, &base, &OrbitCamera::default(), size)?;
        let target = self
            .single_sample(device, "pipeline warm-up", size, wgpu::TextureUsages::RENDER_ATTACHMENT)
            .create_view(&Default::default());
        let (Some((_, sky_group, object_group)), Some(targets)) = (&picture.bind_groups, &picture.targets)
        else {
            return Err(RenderError::NotPrepared);
        };
        match job {
            Warm::Sky(false, v) => {
                let i = Self::pipeline_for(&mut self.sky_pipelines, v, |v| self.source.sky(device, v, false));
                let mut pass = begin(encoder, targets, v.depth_test, &target, picture.clear, None);
                pass.set_pipeline(&self.sky_pipelines[i].1);
                pass.set_bind_group(0, sky_group, &[]);
                self.draw_fullscreen(&mut pass);
            }
            Warm::Sky(true, v) => {
                let i = Self::pipeline_for(&mut self.layered_sky_pipelines, v, |v| {
                    self.source.sky(device, v, true)
                });
                let mut pass = begin_plain(encoder, &target, picture.clear, None);
                pass.set_pipeline(&self.layered_sky_pipelines[i].1);
                pass.set_bind_group(0, sky_group, &[]);
                self.draw_fullscreen(&mut pass);
            }
            Warm::Object(v) => {
                picture.object_pipeline = self.main_pipeline(device, false, v);
                // Every draw with this one variant.
                picture.object_pipeline_front_only = None;
                let mut pass = begin(encoder, targets, v.depth_test, &target, picture.clear, None);
                self.draw_object(&mut pass, picture, object_group, &self.object_pipelines);
            }
            Warm::Layer(v) => {
                picture.object_pipeline = self.main_pipeline(device, true, v);
                picture.object_pipeline_front_only = None;
                let layer = self.create_layer(device, size)?;
                let clear = wgpu::Color::TRANSPARENT;
                let mut pass = begin(encoder, &layer.targets, v.depth_test, &layer.written, clear, None);
                self.draw_object(&mut pass, picture, object_group, &self.layer_object_pipelines);
            }
            Warm::Direct(v) => {
                let layer = if layered { Some(self.create_layer(device, size)?) } else { None };
                let resolve = self.compositor.as_ref().map(|c| c.resolve);
                let direct = self.direct.as_mut().ok_or(RenderError::NotPrepared)?;
                let (sky, over) = direct.pipelines(device, v, resolve.filter(|_| layered));
                let usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
                let target =
                    one_sample_texture(device, "pipeline warm-up", size, direct.source.format, usage)
                        .create_view(&Default::default());
                let direct = self.direct.as_ref().ok_or(RenderError::NotPrepared)?;
                let mut pass = begin_plain(encoder, &target, picture.clear, None);
                pass.set_pipeline(&direct.skies[sky].1);
                pass.set_bind_group(0, sky_group, &[]);
                self.draw_fullscreen(&mut pass);
                if let (Some(over), Some(Layer { over: Some((uniforms, group)), .. })) = (over, &layer) {
                    let u = OverUniforms { origin: [0.0; 2], size: [size.0 as f32, size.1 as f32] };
                    queue.write_buffer(uniforms, 0, bytemuck::bytes_of(&u));
                    pass.set_pipeline(&direct.overs[over].1);
                    pass.set_bind_group(1, group, &[]);
                    self.draw_fullscreen(&mut pass);
                }
            }
        }
        Ok(jobs.next().is_some())
    }

    /// Get `view` ready to draw `scene` from `camera` into a target of `size`: uniforms,
    /// the object's mesh, and the MSAA and depth targets.
    pub fn prepare(
        &mut self,
        picture: &mut Picture,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        camera: &OrbitCamera,
        size: (u32, u32),
    ) -> Result<(), RenderError> {
        scene.validate()?;
        camera.validate()?;
        let Some(env) = &mut self.env else {
            return Err(RenderError::NoEnvironment);
        };
        if scene.reads_prefiltered_env() && env.prefiltered.is_none() {
            // A rough surface is shown for the first time: make its chain now, on the GPU.
            if !env.can_prefilter_on_gpu() {
                return Err(RenderError::NotPreparedPart("the GGX-prefiltered chain"));
            }
            env.prefilter_on_gpu(device, queue, &mut self.prefilterer);
            self.env_generation += 1;
        }
        if scene.diffuse_from_sh() && env.irradiance.is_none() {
            return Err(RenderError::NotPreparedPart("the spherical harmonics"));
        }
        let env = self.env.as_ref().ok_or(RenderError::NoEnvironment)?;
        let max = device.limits().max_texture_dimension_2d;
        if size.0 == 0 || size.1 == 0 || size.0 > max || size.1 > max {
            return Err(RenderError::TargetTooLarge { width: size.0, height: size.1, max });
        }
        if picture.bind_groups.as_ref().is_none_or(|(g, _, _)| *g != self.env_generation) {
            picture.bind_groups = Some((
                self.env_generation,
                self.env_group(device, &picture.sky_uniforms, env, "sky"),
                self.env_group(device, &picture.object_uniforms, env, "object"),
            ));
        }
        let aspect = size.0 as f32 / size.1 as f32;
        let encode = !self.config.target_format.is_srgb();
        queue.write_buffer(
            &picture.sky_uniforms,
            0,
            bytemuck::bytes_of(&SkyUniforms::new(scene, camera, aspect)),
        );
        picture.shape = None;
        let info = EnvUniformInfo {
            irradiance: env.irradiance.unwrap_or_default(),
            prefilter_levels: env.prefiltered.as_ref().map_or(1, |p| p.levels),
        };
        picture.use_dynamic = scene.dynamic_on();
        // A dynamic cube's own chain (the same length as an environment of its size).
        let main_info = if picture.use_dynamic {
            EnvUniformInfo {
                prefilter_levels: envmap_core::ibl::prefilter_levels(scene.dynamic.size),
                ..info
            }
        } else {
            info
        };
        let multisampled = self.config.sample_count > 1;
        let view_proj = camera.view_proj(aspect);
        // The sky alone is the same picture at one sample (its fragment runs once a pixel
        // either way), so every frame without an object is drawn so.
        picture.kind = if multisampled { FrameKind::SkyOnly } else { FrameKind::Single };
        if let (Some(mut u), Some(object)) =
            (ObjectUniforms::new(scene, camera, aspect, &main_info), scene.object)
        {
            if picture.use_dynamic {
                // Depth-corrected lookups measure from the capture point.
                let centre = object.transform.translation;
                u.capture = centre.extend(0.0).to_array();
                match scene.near_bounds(centre) {
                    Some(bounds) => {
                        u.near_count = bounds.len() as u32;
                        for (slot, b) in u.near.iter_mut().zip(&bounds) {
                            *slot = b.to_array();
                        }
                    }
                    None => u.near_count = u32::MAX,
                }
            }
            match object.shape.builtin() {
                None if self.model.is_none() => return Err(RenderError::NoModel),
                None => {}
                Some(b) => self.upload_builtin(device, b)?,
            }
            // Other objects make the frame one pass (a layer holds one object).
            let cover = if multisampled && self.layers && scene.props.is_empty() {
                // Built-in shapes lie in [-1, 1]³ of their own space.
                let bounds = match object.shape.builtin() {
                    Some(_) => Some((Vec3::NEG_ONE, Vec3::ONE)),
                    None => self.model_bounds,
                };
                let local_to_world = object.transform.matrix();
                if object.shape == Shape::Sphere {
                    // The sphere's own silhouette is much tighter than its box's (a layer
                    // of about half the pixels for the default view).
                    let centre = local_to_world.transform_point3(Vec3::ZERO);
                    let m = glam::Mat3::from_mat4(local_to_world);
                    let radius = m.x_axis.length().max(m.y_axis.length()).max(m.z_axis.length());
                    sphere_cover(camera.view(), camera.projection(aspect), centre, radius, size)
                } else {
                    bounds.map_or(Cover::Unbounded, |b| screen_cover(view_proj * local_to_world, b, size))
                }
            } else {
                Cover::Unbounded
            };
            match cover {
                Cover::Offscreen => {}
                Cover::Unbounded => {
                    picture.kind = FrameKind::Single;
                    picture.shape = Some(object.shape);
                }
                Cover::Rect(r) => {
                    let frame_sized = self.frame_sized_layers();
                    let rect = if frame_sized {
                        [r[0], r[1], r[2] - r[0], r[3] - r[1]]
                    } else {
                        layer_rect(r, size)
                    };
                    let share = (rect[2] * rect[3]) as f32 / (size.0 * size.1) as f32;
                    if share > LAYER_MAX_SHARE || rect[2] * rect[3] == 0 {
                        picture.kind = FrameKind::Single;
                    } else {
                        picture.kind = FrameKind::Layered { rect };
                        if !frame_sized {
                            u.view_proj = (onto_rect(rect, size) * view_proj).to_cols_array_2d();
                        }
                    }
                    picture.shape = Some(object.shape);
                }
            }
            queue.write_buffer(&picture.object_uniforms, 0, bytemuck::bytes_of(&u));
        }
        let view = Viewpoint::of(camera, aspect);
        self.prepare_props(picture, device, queue, scene, view, camera.near, &info)?;
        if picture.use_dynamic {
            self.capture(picture, device, queue, scene, &info)?;
        }
        picture.draw_sky = scene.skybox;
        picture.sky_ring_vertices = 0;
        picture.sphere_hull_indices = 0;
        picture.over_hull_vertices = 0;
        // Other objects are depth-tested; the main one alone, only when it is not culled.
        picture.depth = !scene.props.is_empty();
        if let Some(o) = &scene.object {
            let object = Variant::object(scene, self.model_transmissive)
                .culled(o, camera.eye(), camera.near)
                .alone(scene.props.is_empty());
            let own_layer = self.in_own_layer(picture);
            picture.object_pipeline = self.main_pipeline(device, own_layer, object);
            // A model's single-sided primitives show their front faces only; the rest of
            // the model (and a built-in shape, culled by the eye's side) use the above.
            let front_only = picture.shape == Some(Shape::Model) && self.model_front_only;
            picture.object_pipeline_front_only = front_only
                .then(|| self.main_pipeline(device, own_layer, Variant { cull: Cull::Back, ..object }));
            picture.depth |= picture.shape.is_some() && object.depth_test;
            // The sky leaves out what the sphere on show covers: a sphere inside its mesh
            // (which lies within 0.25 % of the unit sphere), seen from outside, clear of
            // the near plane (Cull::Back says so) and nearer than the far plane.
            let t = &o.transform;
            let (forward, _) = camera.basis();
            let reach = (t.translation - camera.eye()).dot(forward) + t.scale.max_element();
            let sphere_drawn = picture.shape == Some(Shape::Sphere) && scene.skybox;
            if sphere_drawn && object.cull == Cull::Back && reach < camera.far {
                let inner = 0.99 * t.scale.min_element();
                // Only where the 1 % left between the hole and the mesh is wider than a
                // pixel's samples reach (0.7 px): a sphere at least 80 px in radius. Nearer
                // the rim a pixel inside the hole could be partly uncovered, and show the
                // background through it.
                let ring = sky_ring(view_proj, camera.eye(), t.translation, inner)
                    .filter(|v| hole_span_px(v, size) >= 160.0);
                if let Some(v) = ring {
                    queue.write_buffer(&picture.sky_ring, 0, bytemuck::cast_slice(&v));
                    picture.sky_ring_vertices = v.len() as u32;
                }
            }
            // Seen from outside with nothing depth-tested, the sphere's mesh is drawn as its
            // silhouette: the same pixels and samples, shaded on the sphere either way.
            let from_outside = picture.shape == Some(Shape::Sphere) && object.cull == Cull::Back;
            if from_outside && !picture.depth {
                let clip_from_local = view_proj * t.matrix();
                if let Some((i, corners)) = sphere_hull(clip_from_local, &self.sphere_positions) {
                    queue.write_buffer(&picture.sphere_hull, 0, bytemuck::cast_slice(&i));
                    picture.sphere_hull_indices = i.len() as u32;
                    // Only draw_into lays the layer over it (a caller's pass).
                    if self.direct.is_some() {
                        let over = grown_hull(&corners, size, OVER_MARGIN_PX);
                        queue.write_buffer(&picture.over_hull, 0, bytemuck::cast_slice(&over));
                        picture.over_hull_vertices = over.len() as u32;
                    }
                }
            }
        }
        let sky = Variant::sky(scene);
        picture.size = size;
        picture.sky_variant = Some(sky);
        picture.direct = None;
        picture.sky_pipeline = if picture.kind == FrameKind::Single {
            let sky = Variant { depth_test: picture.depth, ..sky };
            Self::pipeline_for(&mut self.sky_pipelines, sky, |v| self.source.sky(device, v, false))
        } else {
            Self::pipeline_for(&mut self.layered_sky_pipelines, sky, |v| self.source.sky(device, v, true))
        };
        // The background is exposed and tone-mapped like every other radiance, as the CPU
        // reference does (a property test found the two disagreeing at -17 EV).
        let bg = envmap_core::tonemap::expose_and_map(scene.background, scene.exposure, scene.tonemap);
        picture.clear = if encode {
            let e = envmap_core::color::linear_to_srgb;
            wgpu::Color { r: e(bg.x) as f64, g: e(bg.y) as f64, b: e(bg.z) as f64, a: 1.0 }
        } else {
            wgpu::Color { r: bg.x as f64, g: bg.y as f64, b: bg.z as f64, a: 1.0 }
        };
        let samples = self.config.sample_count;
        match picture.kind {
            FrameKind::Single => {
                if picture.targets.as_ref().is_none_or(|t| t.size != size) {
                    let colour = Some(self.config.target_format);
                    picture.targets = Some(self.create_targets(device, size, samples, colour));
                }
            }
            FrameKind::SkyOnly => {}
            FrameKind::Layered { rect } => {
                let layer_size = if self.frame_sized_layers() { size } else { (rect[2], rect[3]) };
                if picture.layer.as_ref().is_none_or(|l| l.targets.size != layer_size) {
                    picture.layer = Some(self.create_layer(device, layer_size)?);
                }
            }
        }
        Ok(())
    }

    /// A bind group of `uniforms` with `env`'s cube and chain.
    fn env_group(
        &self,
        device: &wgpu::Device,
        uniforms: &wgpu::Buffer,
        env: &GpuEnvironment,
        label: &str,
    ) -> wgpu::BindGroup {
        // Until a rough surface needs the chain, the environment stands in (pipelines
        // without GLOSSY never read it).
        let chain = env.prefiltered.as_ref().map_or(&env.view, |p| &p.view);
        self.group(device, uniforms, &env.view, chain, &env.view, label)
    }

    /// A bind group of `uniforms`, a cube, its prefiltered chain and the environment.
    fn group(
        &self,
        device: &wgpu::Device,
        uniforms: &wgpu::Buffer,
        cube: &wgpu::TextureView,
        chain: &wgpu::TextureView,
        sky: &wgpu::TextureView,
        label: &str,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout: &self.bind_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(cube) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&self.sampler) },
                wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(chain) },
                wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(sky) },
            ],
        })
    }

    /// Upload the mesh of built-in shape `b`, once.
    fn upload_builtin(&mut self, device: &wgpu::Device, b: Builtin) -> Result<(), RenderError> {
        if self.builtins.iter().any(|(have, _)| *have == b) {
            return Ok(());
        }
        let mesh = b.mesh();
        let arrays = MeshArrays {
            positions: &mesh.positions,
            normals: &mesh.normals,
            uvs: &mesh.uvs,
            indices: &mesh.indices,
        };
        let draw = upload_draw(device, b.shape().name(), arrays, self.default_material.clone())?;
        self.builtins.push((b, draw));
        if b == Builtin::Sphere {
            self.sphere_positions = mesh.positions.iter().map(|p| Vec3::from_array(*p)).collect();
        }
        Ok(())
    }

    /// The uploaded mesh of built-in shape `b`.
    fn builtin_draw(&self, b: Builtin) -> Option<&GpuDraw> {
        self.builtins.iter().find(|(have, _)| *have == b).map(|(_, d)| d)
    }

    /// Uniforms, bind groups, meshes and pipelines of the scene's other objects, seen from
    /// `view` through a near plane at `near`.
    #[allow(clippy::too_many_arguments)]
    fn prepare_props(
        &mut self,
        picture: &mut Picture,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        view: Viewpoint,
        near: f32,
        info: &EnvUniformInfo,
    ) -> Result<(), RenderError> {
        let Some(env) = self.env.as_ref() else {
            return Err(RenderError::NoEnvironment);
        };
        let mut shapes = Vec::with_capacity(scene.props.len());
        for p in &scene.props {
            shapes.push(p.object.shape.builtin().ok_or(RenderError::NoModel)?);
        }
        picture.props.truncate(scene.props.len());
        while picture.props.len() < scene.props.len() {
            let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("other object uniforms"),
                size: std::mem::size_of::<ObjectUniforms>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            picture.props.push(PropDraw { uniforms, group: None, shape: Builtin::Sphere, pipeline: 0 });
        }
        for (d, p) in picture.props.iter_mut().zip(&scene.props) {
            let u = ObjectUniforms::of(scene, p.object, &p.material, view, info);
            queue.write_buffer(&d.uniforms, 0, bytemuck::bytes_of(&u));
            if d.group.as_ref().is_none_or(|(g, _)| *g != self.env_generation) {
                d.group =
                    Some((self.env_generation, self.env_group(device, &d.uniforms, env, "other object")));
            }
        }
        for (k, b) in shapes.into_iter().enumerate() {
            self.upload_builtin(device, b)?;
            let p = &scene.props[k];
            let v = Variant::prop(scene, &p.material).culled(&p.object, view.eye, near);
            let pipeline =
                Self::pipeline_for(&mut self.object_pipelines, v, |v| self.source.object(device, v));
            let d = &mut picture.props[k];
            (d.shape, d.pipeline) = (b, pipeline);
        }
        Ok(())
    }

    /// Capture the scene around the main object into the picture's dynamic cube map (the
    /// faces the budget allows), filter it, and make the main object's bind group read it.
    fn capture(
        &mut self,
        picture: &mut Picture,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        info: &EnvUniformInfo,
    ) -> Result<(), RenderError> {
        let Some(object) = scene.object else { return Ok(()) };
        let size = scene.dynamic.size;
        let max = device.limits().max_texture_dimension_2d;
        if size > max {
            return Err(RenderError::TargetTooLarge { width: size, height: size, max });
        }
        if !crate::environment::renderable(&self.adapter, true) {
            return Err(RenderError::Unsupported(
                "dynamic reflections: this GPU cannot render to half-float textures",
            ));
        }
        let props = scene.props.len();
        if picture.dynamic.as_ref().is_none_or(|d| d.size != size || d.slots[0].prop_uniforms.len() != props)
        {
            picture.dynamic = Some(crate::dynamic::DynamicCube::new(device, size, props));
        }
        let sky_variant = Variant::sky(scene).captured();
        let sky_pipeline = Self::pipeline_for(&mut self.capture_sky_pipelines, sky_variant, |v| {
            self.capture_source.sky(device, v, false)
        });
        let mut prop_pipelines = Vec::with_capacity(props);
        let centre = object.transform.translation;
        let (near, far) = envmap_core::cpu::CAPTURE_CLIP;
        for p in &scene.props {
            let v = Variant::prop(scene, &p.material).captured().culled(&p.object, centre, near);
            prop_pipelines.push(Self::pipeline_for(&mut self.capture_object_pipelines, v, |v| {
                self.capture_source.object(device, v)
            }));
        }
        let Some(env) = self.env.as_ref() else {
            return Err(RenderError::NoEnvironment);
        };
        let dynamic = picture.dynamic.as_mut().ok_or(RenderError::NotPrepared)?;
        let faces = dynamic.faces_to_capture(scene.dynamic.faces_per_frame);
        let captured: Vec<u32> = faces.iter().map(|&f| f as u32).collect();
        let to_env = scene.env_matrix();
        let bg = scene.background;
        let clear = wgpu::Color { r: bg.x as f64, g: bg.y as f64, b: bg.z as f64, a: 1.0 };
        let mut encoder =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("dynamic capture") });
        for f in faces {
            let (view_proj, _) = envmap_core::cube::face_camera(Face::ALL[f], centre, to_env, near, far);
            let view = Viewpoint { view_proj, eye: centre };
            let slot = &mut dynamic.slots[f];
            // Linear radiance, as the CPU's capture: no exposure, no tone mapping.
            let sky = SkyUniforms { exposure_scale: 1.0, ..SkyUniforms::from(scene, view) };
            queue.write_buffer(&slot.sky_uniforms, 0, bytemuck::bytes_of(&sky));
            for (k, p) in scene.props.iter().enumerate() {
                let u = ObjectUniforms::of(scene, p.object, &p.material, view, info);
                let u = ObjectUniforms { exposure_scale: 1.0, ..u };
                queue.write_buffer(&slot.prop_uniforms[k], 0, bytemuck::bytes_of(&u));
            }
            if slot.groups.as_ref().is_none_or(|g| g.0 != self.env_generation) {
                let sky_group = self.env_group(device, &slot.sky_uniforms, env, "dynamic sky");
                let prop_groups = slot
                    .prop_uniforms
                    .iter()
                    .map(|b| self.env_group(device, b, env, "dynamic object"))
                    .collect();
                slot.groups = Some((self.env_generation, sky_group, prop_groups));
            }
            let Some((_, sky_group, prop_groups)) = slot.groups.as_ref() else {
                return Err(RenderError::NotPrepared);
            };
            let targets = Targets { size: (size, size), msaa: None, depth: dynamic.depth.clone() };
            let mut pass = begin(&mut encoder, &targets, true, &dynamic.faces[f], clear, None);
            if scene.skybox {
                pass.set_pipeline(&self.capture_sky_pipelines[sky_pipeline].1);
                pass.set_bind_group(0, sky_group, &[]);
                self.draw_fullscreen(&mut pass);
            }
            for (k, p) in scene.props.iter().enumerate() {
                let Some(d) = p.object.shape.builtin().and_then(|b| self.builtin_draw(b)) else { continue };
                pass.set_pipeline(&self.capture_object_pipelines[prop_pipelines[k]].1);
                pass.set_bind_group(0, &prop_groups[k], &[]);
                draw_mesh(&mut pass, d);
            }
        }
        queue.submit([encoder.finish()]);
        dynamic.filter(device, queue, &mut self.mips, &mut self.prefilterer, &captured, scene.glossy());
        let key = self.env_generation * 2 + dynamic.prefiltered.is_some() as u64;
        if dynamic.main_group.as_ref().is_none_or(|(k, _)| *k != key) {
            let chain = dynamic.prefiltered.as_ref().map_or(&dynamic.view, |p| &p.view);
            let group = self.group(
                device,
                &picture.object_uniforms,
                &dynamic.view,
                chain,
                &env.view,
                "dynamic object",
            );
            dynamic.main_group = Some((key, group));
        }
        Ok(())
    }

    /// Depth, and (multisampled) a colour target of format `colour`, at `samples` samples.
    fn create_targets(
        &self,
        device: &wgpu::Device,
        size: (u32, u32),
        samples: u32,
        colour: Option<wgpu::TextureFormat>,
    ) -> Targets {
        let extent = wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 };
        let texture = |label, format| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        Targets {
            size,
            msaa: colour.filter(|_| samples > 1).map(|f| texture("msaa colour", f)),
            depth: texture("depth", DEPTH_FORMAT),
        }
    }

    /// A one-sample texture of the target format.
    fn single_sample(
        &self,
        device: &wgpu::Device,
        label: &str,
        size: (u32, u32),
        usage: wgpu::TextureUsages,
    ) -> wgpu::Texture {
        one_sample_texture(device, label, size, self.config.target_format, usage)
    }

    fn create_layer(&self, device: &wgpu::Device, size: (u32, u32)) -> Result<Layer, RenderError> {
        let compositor = self.compositor.as_ref().ok_or(RenderError::NotPrepared)?;
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let samples = self.config.sample_count;
        let written = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("object layer"),
                size: wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: if compositor.resolve == Resolve::Pass { 1 } else { samples },
                dimension: wgpu::TextureDimension::D2,
                format: compositor.format,
                usage,
                view_formats: &[],
            })
            .create_view(&Default::default());
        // Bound as layer_entry lays it out: resolved at 0, samples at 1.
        let layer_binding = wgpu::BindGroupEntry {
            binding: if compositor.resolve == Resolve::Pass { 0 } else { 1 },
            resource: wgpu::BindingResource::TextureView(&written),
        };
        let composite = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("composite"),
            layout: &compositor.layout,
            entries: std::slice::from_ref(&layer_binding),
        });
        let colour = (compositor.resolve == Resolve::Pass).then_some(compositor.format);
        let targets = self.create_targets(device, size, samples, colour);
        let over = self.direct.as_ref().map(|direct| {
            let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("layer over the sky"),
                size: std::mem::size_of::<OverUniforms>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("layer over the sky"),
                layout: &direct.layout,
                entries: &[
                    layer_binding.clone(),
                    wgpu::BindGroupEntry { binding: 2, resource: uniforms.as_entire_binding() },
                ],
            });
            (uniforms, group)
        });
        Ok(Layer { targets, written, composite, over })
    }

    /// Whether layers have a format of their own, and so pipelines of their own.
    fn own_layer_format(&self) -> bool {
        self.compositor.as_ref().is_some_and(|c| c.format != self.config.target_format)
    }

    /// Whether layers are the frame's size (drawn with its projection, scissored).
    fn frame_sized_layers(&self) -> bool {
        self.compositor.as_ref().is_some_and(Compositor::frame_sized)
    }

    /// Whether `picture`'s object is drawn into a layer of a format of its own.
    fn in_own_layer(&self, picture: &Picture) -> bool {
        matches!(picture.kind, FrameKind::Layered { .. }) && self.own_layer_format()
    }

    /// The draws of the object the picture shows (none, a built-in shape, or the model's
    /// primitives: one draw loop for every object).
    fn draws(&self, picture: &Picture) -> &[GpuDraw] {
        match picture.shape.map(Shape::builtin) {
            None => &[],
            Some(None) => self.model.as_deref().unwrap_or(&[]),
            Some(Some(b)) => self
                .builtins
                .iter()
                .find(|(have, _)| *have == b)
                .map_or(&[], |(_, d)| std::slice::from_ref(d)),
        }
    }

    /// Draw the main object (reading the dynamic cube when the frame uses one) with its
    /// pipeline from `pipelines` (the layer's, or the pass's), then the other objects
    /// (never in a layer) with the pass's.
    fn draw_object(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        picture: &Picture,
        group: &wgpu::BindGroup,
        pipelines: &[(Variant, wgpu::RenderPipeline)],
    ) {
        let draws = self.draws(picture);
        if !draws.is_empty() {
            let group = match (&picture.dynamic, picture.use_dynamic) {
                (Some(crate::dynamic::DynamicCube { main_group: Some((_, g)), .. }), true) => g,
                _ => group,
            };
            let mut bound = None;
            for d in draws {
                let i = match picture.object_pipeline_front_only {
                    Some(i) if d.front_only => i,
                    _ => picture.object_pipeline,
                };
                if bound != Some(i) {
                    pass.set_pipeline(&pipelines[i].1);
                    pass.set_bind_group(0, group, &[]);
                    bound = Some(i);
                }
                match picture.sphere_hull_indices {
                    0 => draw_mesh(pass, d),
                    // The sphere's own vertices, its silhouette's triangles.
                    n => draw_mesh_with(pass, d, (&picture.sphere_hull, n)),
                }
            }
        }
        for p in &picture.props {
            let (Some((_, group)), Some(d)) = (&p.group, self.builtin_draw(p.shape)) else { continue };
            pass.set_pipeline(&self.object_pipelines[p.pipeline].1);
            pass.set_bind_group(0, group, &[]);
            draw_mesh(pass, d);
        }
    }

    /// The picture's sky with `pipeline`: the full-screen triangle, or the ring that leaves
    /// out the sphere's inside.
    fn draw_sky(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        picture: &Picture,
        pipeline: &wgpu::RenderPipeline,
        group: &wgpu::BindGroup,
    ) {
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, group, &[]);
        self.draw_fullscreen_or(pass, &picture.sky_ring, picture.sky_ring_vertices);
    }

    /// Draw the full-screen triangle with the sky pipeline set.
    fn draw_fullscreen(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_vertex_buffer(0, self.fullscreen.slice(..));
        pass.draw(0..FULLSCREEN.len() as u32, 0..1);
    }

    /// Draw the first `n` vertices of `triangles` (NDC) with a pipeline of the sky's
    /// module set, or the full-screen triangle where `n` is 0.
    fn draw_fullscreen_or(&self, pass: &mut wgpu::RenderPass<'_>, triangles: &wgpu::Buffer, n: u32) {
        if n == 0 {
            self.draw_fullscreen(pass);
        } else {
            pass.set_vertex_buffer(0, triangles.slice(..));
            pass.draw(0..n, 0..1);
        }
    }

    /// Record the frame prepared for `view` by [`Renderer::prepare`] into `encoder`,
    /// resolving into `target` (of the configured format and the prepared size).
    pub fn encode(
        &self,
        picture: &Picture,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        self.encode_timed(picture, encoder, target, None)
    }

    /// [`Renderer::encode`], with each pass timed by `timer` (where it has slots left).
    pub fn encode_timed(
        &self,
        picture: &Picture,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        mut timer: Option<&mut PassTimer>,
    ) -> Result<(), RenderError> {
        let Some((_, sky_group, object_group)) = &picture.bind_groups else {
            return Err(RenderError::NotPrepared);
        };
        let sky = |pass: &mut wgpu::RenderPass<'_>, pipelines: &[(Variant, wgpu::RenderPipeline)]| {
            if picture.draw_sky {
                self.draw_sky(pass, picture, &pipelines[picture.sky_pipeline].1, sky_group);
            }
        };
        match picture.kind {
            FrameKind::Single => {
                let targets = picture.targets.as_ref().ok_or(RenderError::NotPrepared)?;
                let timestamps =
                    timer.as_deref_mut().and_then(|t| t.pass("sky, object and resolve, one pass"));
                let mut pass = begin(encoder, targets, picture.depth, target, picture.clear, timestamps);
                sky(&mut pass, &self.sky_pipelines);
                self.draw_object(&mut pass, picture, object_group, &self.object_pipelines);
            }
            FrameKind::SkyOnly => {
                let timestamps = timer.as_deref_mut().and_then(|t| t.pass("sky, one sample"));
                let mut pass = begin_plain(encoder, target, picture.clear, timestamps);
                sky(&mut pass, &self.layered_sky_pipelines);
            }
            FrameKind::Layered { rect } => {
                let (Some(layer), Some(compositor)) = (&picture.layer, &self.compositor) else {
                    return Err(RenderError::NotPrepared);
                };
                let timestamps = timer.as_deref_mut().and_then(|t| t.pass("object layer and resolve"));
                self.encode_layer_pass(picture, encoder, object_group, timestamps)?;
                let timestamps = timer.and_then(|t| t.pass("sky, one sample, and composite"));
                let mut pass = begin_plain(encoder, target, picture.clear, timestamps);
                sky(&mut pass, &self.layered_sky_pipelines);
                if compositor.frame_sized() {
                    pass.set_scissor_rect(rect[0], rect[1], rect[2], rect[3]);
                } else {
                    let [x, y, w, h] = rect.map(|v| v as f32);
                    pass.set_viewport(x, y, w, h, 0.0, 1.0);
                }
                pass.set_pipeline(&compositor.pipeline);
                pass.set_bind_group(0, &layer.composite, &[]);
                pass.draw(0..3, 0..1);
            }
        }
        Ok(())
    }
}

impl Renderer {
    /// The layered frame's object into its layer.
    fn encode_layer_pass(
        &self,
        picture: &Picture,
        encoder: &mut wgpu::CommandEncoder,
        object_group: &wgpu::BindGroup,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) -> Result<(), RenderError> {
        let (FrameKind::Layered { rect }, Some(layer), Some(compositor)) =
            (picture.kind, &picture.layer, &self.compositor)
        else {
            return Err(RenderError::NotPrepared);
        };
        let clear = wgpu::Color::TRANSPARENT;
        let mut pass = begin(encoder, &layer.targets, picture.depth, &layer.written, clear, timestamps);
        if compositor.frame_sized() {
            pass.set_scissor_rect(rect[0], rect[1], rect[2], rect[3]);
        }
        let pipelines =
            if self.in_own_layer(picture) { &self.layer_object_pipelines } else { &self.object_pipelines };
        self.draw_object(&mut pass, picture, object_group, pipelines);
        Ok(())
    }

    /// Let pictures be drawn straight into render passes of `format` at one sample
    /// ([`Renderer::draw_into`]), as well as into views of the configured format.
    pub fn draw_into_format(&mut self, device: &wgpu::Device, format: wgpu::TextureFormat) {
        if self.direct.as_ref().is_some_and(|d| d.source.format == format) {
            return;
        }
        let samples = self.frame_sized_layers();
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("layer over the sky"),
            entries: &Direct::layer_entries(samples),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("layer over the sky"),
            bind_group_layouts: &[Some(&self.bind_layout), Some(&layout)],
            immediate_size: 0,
        });
        let source =
            PipelineSource { format, sample_count: 1, encode_srgb: !format.is_srgb(), ..self.source.clone() };
        self.direct = Some(Direct { source, layout, pipeline_layout, skies: Vec::new(), overs: Vec::new() });
    }

    /// After [`Renderer::prepare`]: whether `picture` can be drawn by
    /// [`Renderer::encode_layer`] and [`Renderer::draw_into`] instead of
    /// [`Renderer::encode`] (a frame at one sample, or a layered one, with its sky on;
    /// [`Renderer::draw_into_format`] called), making the pipelines that needs.
    pub fn prepare_into(
        &mut self,
        picture: &mut Picture,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> bool {
        picture.direct = None;
        let (Some(sky), true) = (picture.sky_variant, picture.draw_sky && picture.bind_groups.is_some())
        else {
            return false;
        };
        let resolve = self.compositor.as_ref().map(|c| c.resolve);
        let layered = match (picture.kind, resolve) {
            (FrameKind::SkyOnly, _) => None,
            (FrameKind::Layered { rect }, Some(resolve)) => Some((rect, resolve)),
            _ => return false,
        };
        if self.direct.is_none() {
            return false;
        }
        if let Some((rect, resolve)) = layered {
            // A layer made before draw_into_format has no group to be read through.
            if picture.layer.as_ref().is_some_and(|l| l.over.is_none()) {
                let size = picture.layer.as_ref().map_or((1, 1), |l| l.targets.size);
                match self.create_layer(device, size) {
                    Ok(layer) => picture.layer = Some(layer),
                    Err(_) => return false,
                }
            }
            let Some((uniforms, _)) = picture.layer.as_ref().and_then(|l| l.over.as_ref()) else {
                return false;
            };
            let origin = if resolve == Resolve::Pass { [rect[0] as f32, rect[1] as f32] } else { [0.0; 2] };
            let size = [picture.size.0 as f32, picture.size.1 as f32];
            queue.write_buffer(uniforms, 0, bytemuck::bytes_of(&OverUniforms { origin, size }));
        }
        let Some(direct) = self.direct.as_mut() else { return false };
        picture.direct = Some(direct.pipelines(device, sky, layered.map(|(_, resolve)| resolve)));
        true
    }

    /// Record what [`Renderer::draw_into`] reads, before the pass it draws into: a
    /// layered frame's object layer (a frame at one sample needs nothing).
    pub fn encode_layer(
        &self,
        picture: &Picture,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<(), RenderError> {
        let (Some((_, over)), Some((_, _, object_group))) = (picture.direct, &picture.bind_groups) else {
            return Err(RenderError::NotPrepared);
        };
        match over {
            Some(_) => self.encode_layer_pass(picture, encoder, object_group, None),
            None => Ok(()),
        }
    }

    /// Draw `picture`, made ready by [`Renderer::prepare_into`] and
    /// [`Renderer::encode_layer`], into `pass` (of [`Renderer::draw_into_format`]'s format,
    /// one sample), whose viewport the caller has set to the picture's pixels: its corner
    /// at `origin` in the target, `clip` (left, top, width, height) the target's pixels it
    /// may change. The picture is the one [`Renderer::encode`] draws, the composite's
    /// blend done in the shader.
    pub fn draw_into(
        &self,
        picture: &Picture,
        pass: &mut wgpu::RenderPass<'_>,
        origin: (u32, u32),
        clip: [u32; 4],
    ) {
        let (Some(direct), Some((sky, over)), Some((_, sky_group, _))) =
            (&self.direct, picture.direct, &picture.bind_groups)
        else {
            return;
        };
        self.draw_sky(pass, picture, &direct.skies[sky].1, sky_group);
        let (Some(over), FrameKind::Layered { rect }, Some(Layer { over: Some((_, group)), .. })) =
            (over, picture.kind, &picture.layer)
        else {
            return;
        };
        // The rectangle in the target's pixels, within the clip and the picture.
        let (w, h) = picture.size;
        let left = (origin.0 + rect[0]).max(clip[0]);
        let top = (origin.1 + rect[1]).max(clip[1]);
        let right = (origin.0 + (rect[0] + rect[2]).min(w)).min(clip[0] + clip[2]);
        let bottom = (origin.1 + (rect[1] + rect[3]).min(h)).min(clip[1] + clip[3]);
        if right <= left || bottom <= top {
            return;
        }
        pass.set_scissor_rect(left, top, right - left, bottom - top);
        pass.set_pipeline(&direct.overs[over].1);
        pass.set_bind_group(0, sky_group, &[]);
        pass.set_bind_group(1, group, &[]);
        // A sphere's layer is laid over its grown silhouette alone: the rectangle's corners,
        // a fifth of it, hold no sample, and SwiftShader paid the shader's every lookup there.
        self.draw_fullscreen_or(pass, &picture.over_hull, picture.over_hull_vertices);
    }
}

/// A 2D texture of one mip level and one sample.
pub(crate) fn one_sample_texture(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// One mesh, with its material.
fn draw_mesh(pass: &mut wgpu::RenderPass<'_>, d: &GpuDraw) {
    draw_mesh_with(pass, d, (&d.indices, d.index_count));
}

/// One mesh's vertices, with its material, drawn as the triangles of `indices` (a buffer
/// and how many it holds).
fn draw_mesh_with(pass: &mut wgpu::RenderPass<'_>, d: &GpuDraw, indices: (&wgpu::Buffer, u32)) {
    pass.set_bind_group(1, &d.material, &[]);
    pass.set_vertex_buffer(0, d.vertices.slice(..));
    pass.set_index_buffer(indices.0.slice(..), wgpu::IndexFormat::Uint32);
    pass.draw_indexed(0..indices.1, 0, 0..1);
}

/// A pass into `targets` (multisampled where they are), resolved into `target`, with their
/// depth buffer when `depth`.
fn begin<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    targets: &Targets,
    depth: bool,
    target: &wgpu::TextureView,
    clear: wgpu::Color,
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    let (color, resolve_target) = match &targets.msaa {
        Some(msaa) => (msaa, Some(target)),
        None => (target, None),
    };
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("envmap"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: color,
            depth_slice: None,
            resolve_target,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                // The multisampled image is only needed until it is resolved.
                store: if resolve_target.is_some() { wgpu::StoreOp::Discard } else { wgpu::StoreOp::Store },
            },
        })],
        depth_stencil_attachment: depth.then_some(wgpu::RenderPassDepthStencilAttachment {
            view: &targets.depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        timestamp_writes,
        ..Default::default()
    })
}

/// A pass straight into `target`, one sample a pixel and no depth.
fn begin_plain<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    clear: wgpu::Color,
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("envmap, one sample"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store },
        })],
        timestamp_writes,
        ..Default::default()
    })
}

/// Where an object lies on screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cover {
    /// Its bounds reach behind the eye: no rectangle bounds it.
    Unbounded,
    /// Wholly outside the picture.
    Offscreen,
    /// Within these pixels: left, top, right, bottom (exclusive), clamped to the picture.
    Rect([u32; 4]),
}

/// The pixels an object with local `bounds` can cover, through `clip_from_local`. The
/// object lies in the convex hull of its bounding box's corners, and while every corner
/// is in front of the eye, the projection of that hull is the hull of the projected
/// corners, so their pixel bounds (grown by a pixel for the samples at the edges) hold it.
fn screen_cover(clip_from_local: Mat4, bounds: (Vec3, Vec3), size: (u32, u32)) -> Cover {
    let (lo, hi) = bounds;
    let (w, h) = (size.0 as f32, size.1 as f32);
    let (mut min, mut max) = (glam::Vec2::splat(f32::INFINITY), glam::Vec2::splat(f32::NEG_INFINITY));
    for i in 0..8 {
        let corner = Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let c = clip_from_local * corner.extend(1.0);
        if !(c.w > 1e-6 && c.is_finite()) {
            return Cover::Unbounded;
        }
        // NDC to pixels, y down.
        let p = glam::Vec2::new((c.x / c.w + 1.0) * 0.5 * w, (1.0 - c.y / c.w) * 0.5 * h);
        min = min.min(p);
        max = max.max(p);
    }
    pixel_cover(min, max, size)
}

/// The cover of pixel bounds `min`..`max` (y down): offscreen, or the bounds grown by a
/// pixel for the samples at the edges and clamped to the picture.
fn pixel_cover(min: glam::Vec2, max: glam::Vec2, size: (u32, u32)) -> Cover {
    let (w, h) = (size.0 as f32, size.1 as f32);
    if max.x <= 0.0 || max.y <= 0.0 || min.x >= w || min.y >= h {
        return Cover::Offscreen;
    }
    let clamp = |v: f32, limit: f32| v.clamp(0.0, limit) as u32;
    Cover::Rect([
        clamp(min.x.floor() - 1.0, w),
        clamp(min.y.floor() - 1.0, h),
        clamp(max.x.ceil() + 1.0, w),
        clamp(max.y.ceil() + 1.0, h),
    ])
}

/// The pixels a sphere (world `centre` and `radius`) can cover. Its projection's extent
/// along each screen axis comes from the two planes through the eye, containing the other
/// screen axis, that touch it: in that axis's plane, the lines from the eye tangent to the
/// circle of the sphere's radius. The built-in sphere's mesh lies inside its sphere.
fn sphere_cover(view: Mat4, proj: Mat4, centre: Vec3, radius: f32, size: (u32, u32)) -> Cover {
    let c = view.transform_point3(centre);
    // Distance in front of the eye (view space looks down -z).
    let d = -c.z;
    let mut ndc = [[0.0f32; 2]; 2];
    for (k, (along, scale)) in [(c.x, proj.x_axis.x), (c.y, proj.y_axis.y)].into_iter().enumerate() {
        let l = along.hypot(d);
        // The eye inside the circle, or a tangent at or behind the eye plane.
        if !(l > radius * 1.000_1 && l.is_finite()) {
            return Cover::Unbounded;
        }
        let (mid, half) = (along.atan2(d), (radius / l).asin());
        let (a, b) = (mid - half, mid + half);
        let limit = std::f32::consts::FRAC_PI_2 - 1e-3;
        if a <= -limit || b >= limit {
            return Cover::Unbounded;
        }
        ndc[k] = [scale * a.tan(), scale * b.tan()];
    }
    let (w, h) = (size.0 as f32, size.1 as f32);
    // NDC to pixels, y down.
    let (x0, x1) = ((ndc[0][0] + 1.0) * 0.5 * w, (ndc[0][1] + 1.0) * 0.5 * w);
    let (y0, y1) = ((1.0 - ndc[1][1]) * 0.5 * h, (1.0 - ndc[1][0]) * 0.5 * h);
    pixel_cover(glam::Vec2::new(x0, y0), glam::Vec2::new(x1, y1), size)
}

/// The built-in sphere's silhouette through `clip_from_local`, as triangles over its mesh's
/// `positions` (indices, counter-clockwise), and its corners in NDC in that order; `None`
/// where a vertex is not in front of the eye.
///
/// The mesh is convex, so the front faces it shows from outside cover exactly the convex
/// hull of its projected vertices, whose edges are the mesh's own silhouette edges: drawn
/// from the same vertices through the same vertex shader, the hull's triangles cover the
/// same pixels and samples. Each fragment is shaded where the eye's ray meets the sphere
/// (reflect.wgsl's on_sphere), which needs only a point of that ray inside the sphere, as
/// every point of the hull's triangles is. On lavapipe the mesh's 2 000 small front
/// triangles cost about 3 ms of a 1280x720 frame beyond what a few large ones do (their
/// edges shade 2x2 quads twice). The triangulation splits the polygon in thirds, then
/// each arc in halves, so that its edges stay short.
fn sphere_hull(clip_from_local: Mat4, positions: &[Vec3]) -> Option<(Vec<u32>, Vec<glam::Vec2>)> {
    if positions.len() > SPHERE_VERTICES || positions.len() < 3 {
        return None;
    }
    let mut points = Vec::with_capacity(positions.len());
    for (i, p) in positions.iter().enumerate() {
        let c = clip_from_local * p.extend(1.0);
        if !(c.w > 1e-6 && c.is_finite()) {
            return None;
        }
        points.push((glam::Vec2::new(c.x / c.w, c.y / c.w), i as u32));
    }
    // Andrew's monotone chain: the lower hull left to right, then the upper right to
    // left, each dropping points that do not turn left (duplicates and collinear ones).
    points.sort_by(|a, b| a.0.x.total_cmp(&b.0.x).then(a.0.y.total_cmp(&b.0.y)));
    let turn = |o: glam::Vec2, a: glam::Vec2, b: glam::Vec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<(glam::Vec2, u32)> = Vec::with_capacity(2 * 64 + 2);
    let mut chain = |ordered: &mut dyn Iterator<Item = &(glam::Vec2, u32)>| {
        let start = hull.len();
        for &p in ordered {
            while hull.len() >= start + 2 && turn(hull[hull.len() - 2].0, hull[hull.len() - 1].0, p.0) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        // The last point starts the other chain.
        hull.pop();
    };
    chain(&mut points.iter());
    chain(&mut points.iter().rev());
    let n = hull.len();
    if n < 3 {
        return None;
    }
    let mut out = Vec::with_capacity(3 * (n - 2));
    let mut tri = |a: usize, b: usize, c: usize| out.extend([hull[a].1, hull[b].1, hull[c % n].1]);
    fn halves(i: usize, j: usize, tri: &mut impl FnMut(usize, usize, usize)) {
        if j - i >= 2 {
            let m = (i + j) / 2;
            tri(i, m, j);
            halves(i, m, tri);
            halves(m, j, tri);
        }
    }
    let (b, c) = (n / 3, 2 * n / 3);
    tri(0, b, c);
    halves(0, b, &mut tri);
    halves(b, c, &mut tri);
    halves(c, n, &mut tri);
    Some((out, hull.iter().map(|h| h.0).collect()))
}

/// How far beyond the object's silhouette, in pixels, draw_into lays the layer over the
/// sky: a pixel holds a covered sample only within 0.71 px of the silhouette (0.4 px for
/// the standard 4x positions); past it the layer is empty and the pass discards.
const OVER_MARGIN_PX: f32 = 1.5;

/// The convex polygon `corners` (NDC, counter-clockwise) with each side moved outward by
/// `margin` pixels of a picture of `size`, as a fan of triangles in NDC: it holds every
/// point within `margin` of the polygon. Each corner goes where its two moved sides meet.
fn grown_hull(corners: &[glam::Vec2], size: (u32, u32), margin: f32) -> Vec<[f32; 2]> {
    let half = 0.5 * glam::Vec2::new(size.0 as f32, size.1 as f32);
    let px: Vec<glam::Vec2> = corners.iter().map(|c| *c * half).collect();
    let n = px.len();
    // Outward normal of the side from corner k to k + 1 (to the right of it, walking
    // counter-clockwise).
    let normal = |k: usize| {
        let d = px[(k + 1) % n] - px[k];
        glam::Vec2::new(d.y, -d.x).normalize_or_zero()
    };
    let grown: Vec<glam::Vec2> = (0..n)
        .map(|k| {
            let (a, b) = (normal((k + n - 1) % n), normal(k));
            // The hull's corners turn by less than a half turn, so 1 + a.b > 0.
            let miter = (a + b) / (1.0 + a.dot(b)).max(1e-3);
            (px[k] + margin * miter) / half
        })
        .collect();
    let mut fan = Vec::with_capacity(3 * n.saturating_sub(2));
    for k in 1..n.saturating_sub(1) {
        fan.extend([grown[0], grown[k], grown[k + 1]].map(|p| p.to_array()));
    }
    fan
}

/// The sky's triangles in NDC: the view, but a polygon inside the silhouette of the sphere
/// of `radius` about `centre` seen from `eye`; `None` where that silhouette is not
/// wholly in front of the eye or lies far off the view.
///
/// The polygon's corners are points of the circle where the tangent rays from the eye
/// touch the sphere: projected, they lie on its silhouette (an ellipse), so the polygon
/// lies inside it. Each corner is joined, along the ray from the projected centre of that
/// circle, to a point far outside the view, and the quadrilaterals between consecutive
/// rays tile the view but the polygon.
fn sky_ring(view_proj: Mat4, eye: Vec3, centre: Vec3, radius: f32) -> Option<Vec<[f32; 2]>> {
    let to_eye = eye - centre;
    let d = to_eye.length();
    if !(d > radius * 1.01 && d.is_finite() && radius > 0.0) {
        return None;
    }
    let u = to_eye / d;
    let circle_centre = centre + u * (radius * radius / d);
    let circle_radius = radius * (1.0 - (radius / d).powi(2)).sqrt();
    let (a, b) = u.any_orthonormal_pair();
    let project = |p: Vec3| {
        let c = view_proj * p.extend(1.0);
        // Within wgpu's clip volume in depth (0..w), so neither plane cuts it.
        (c.is_finite() && c.w > 0.0 && c.z >= 0.0 && c.z <= c.w).then(|| glam::Vec2::new(c.x, c.y) / c.w)
    };
    let mid = project(circle_centre)?;
    if mid.abs().max_element() > 4.0 {
        return None;
    }
    let mut corners = Vec::with_capacity(RING_SIDES);
    for k in 0..RING_SIDES {
        let angle = std::f32::consts::TAU * k as f32 / RING_SIDES as f32;
        corners.push(project(circle_centre + circle_radius * (angle.cos() * a + angle.sin() * b))?);
    }
    // Consecutive corners less than a quarter turn apart about `mid`, all turning the same
    // way: then the outer points, 64 from `mid`, make a polygon whose sides pass at least
    // 45 from it, beyond every corner of the view (at most 4 + 1.5 away).
    let turn = (corners[0] - mid).perp_dot(corners[1] - mid).signum();
    const FAR: f32 = 64.0;
    let mut outer = Vec::with_capacity(RING_SIDES);
    for k in 0..RING_SIDES {
        let (p, q) = (corners[k] - mid, corners[(k + 1) % RING_SIDES] - mid);
        if !(p.perp_dot(q) * turn > 0.0 && p.dot(q) > 0.0) {
            return None;
        }
        outer.push(mid + p.normalize() * FAR);
    }
    let mut v = Vec::with_capacity(RING_VERTICES);
    for k in 0..RING_SIDES {
        let n = (k + 1) % RING_SIDES;
        for p in [corners[k], outer[k], outer[n], corners[k], outer[n], corners[n]] {
            v.push(p.to_array());
        }
    }
    Some(v)
}

/// The smaller side, in pixels of a picture of `size`, of the box around the polygon
/// [`sky_ring`]'s triangles leave out (their inner corners: the first vertex of each of
/// its sides' six).
fn hole_span_px(ring: &[[f32; 2]], size: (u32, u32)) -> f32 {
    let (mut lo, mut hi) = (glam::Vec2::splat(f32::MAX), glam::Vec2::splat(f32::MIN));
    for p in ring.iter().step_by(6) {
        lo = lo.min(glam::Vec2::from(*p));
        hi = hi.max(glam::Vec2::from(*p));
    }
    let span = (hi - lo) * 0.5 * glam::Vec2::new(size.0 as f32, size.1 as f32);
    span.min_element()
}

/// The layer for pixels `[left, top, right, bottom)`: its size rounded up to
/// [`LAYER_STEP`] (at most the picture's), moved inside the picture, at an even left and
/// top, so that its 2x2 quads are the picture's (they give the derivatives, so the mip
/// levels, of every lookup). Left, top, width, height.
fn layer_rect(r: [u32; 4], size: (u32, u32)) -> [u32; 4] {
    let round = |len: u32, limit: u32| len.max(1).div_ceil(LAYER_STEP).saturating_mul(LAYER_STEP).min(limit);
    let fit = |start: u32, end: u32, limit: u32| {
        let start = start & !1;
        let len = round(end - start, limit);
        if start + len <= limit {
            return (start, len);
        }
        // Against the far edge: one pixel longer where the edge would leave an odd start.
        let len = len + (limit - len) % 2;
        (limit - len, len)
    };
    let ((x, w), (y, h)) = (fit(r[0], r[2], size.0), fit(r[1], r[3], size.1));
    [x, y, w, h]
}

/// The clip-space map that takes the picture's pixels `rect` (left, top, width, height)
/// onto a target of the rectangle's size: pixel (left + i, top + j) of the picture is
/// pixel (i, j) of the layer, so the samples fall where they fall in the whole picture.
fn onto_rect(rect: [u32; 4], size: (u32, u32)) -> Mat4 {
    let [x0, y0, w, h] = rect.map(|v| v as f32);
    let (fw, fh) = (size.0 as f32, size.1 as f32);
    let (sx, sy) = (fw / w, fh / h);
    // ndc' = s·ndc + t, in clip space x' = s·x + t·w.
    let tx = sx - 1.0 - 2.0 * x0 / w;
    let ty = 1.0 - sy + 2.0 * y0 / h;
    Mat4::from_translation(Vec3::new(tx, ty, 0.0)) * Mat4::from_scale(Vec3::new(sx, sy, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use envmap_core::{SceneObject, Transform};

    #[test]
    fn the_spheres_silhouette_covers_the_area_its_front_faces_cover() {
        let mesh = Builtin::Sphere.mesh();
        assert_eq!(mesh.positions.len(), SPHERE_VERTICES, "the index buffer's size");
        let positions: Vec<Vec3> = mesh.positions.iter().map(|p| Vec3::from_array(*p)).collect();
        let views = [
            OrbitCamera::default(),
            OrbitCamera { yaw_deg: -70.0, pitch_deg: 40.0, distance: 1.6, ..OrbitCamera::default() },
            OrbitCamera { yaw_deg: 150.0, pitch_deg: -89.0, distance: 30.0, ..OrbitCamera::default() },
        ];
        for cam in views {
            let transform = Transform {
                translation: Vec3::new(0.3, -0.2, 0.1),
                scale: Vec3::new(1.2, 0.8, 1.0),
                ..Default::default()
            };
            let m = cam.view_proj(16.0 / 9.0) * transform.matrix();
            let ndc = |i: u32| {
                let c = m * positions[i as usize].extend(1.0);
                glam::Vec2::new(c.x, c.y) / c.w
            };
            let area = |t: &[u32]| 0.5 * (ndc(t[1]) - ndc(t[0])).perp_dot(ndc(t[2]) - ndc(t[0]));
            let (hull, outline) = sphere_hull(m, &positions).expect("the sphere lies in front of the eye");
            // Counter-clockwise, like the front faces, and n - 2 triangles of n corners.
            assert!(hull.chunks(3).all(|t| area(t) > 0.0), "{:?}", cam);
            let corners: std::collections::BTreeSet<u32> = hull.iter().copied().collect();
            assert_eq!(hull.len() / 3, corners.len() - 2);
            // The mesh is convex: its front faces cover its projection once, as the hull does.
            let front: f32 = mesh.indices.chunks(3).map(area).filter(|a| *a > 0.0).sum();
            let covered: f32 = hull.chunks(3).map(area).sum();
            assert!((covered - front).abs() < 1e-4 * front, "{cam:?}: {covered} against {front}");
            // Grown by the margin, it holds every point that near the silhouette (tried in
            // 16 directions from each corner, and from each side's middle), and little more.
            let size = (1280, 720);
            let fan = grown_hull(&outline, size, OVER_MARGIN_PX);
            let half = 0.5 * glam::Vec2::new(1280.0, 720.0);
            let inside = |p: glam::Vec2| fan.chunks(3).any(|t| inside_triangle(p, t));
            for (k, c) in outline.iter().enumerate() {
                let mid = 0.5 * (*c + outline[(k + 1) % outline.len()]);
                for p in [*c, mid] {
                    for j in 0..16 {
                        let a = std::f32::consts::TAU * j as f32 / 16.0;
                        let near = p + 0.999 * OVER_MARGIN_PX * glam::Vec2::new(a.cos(), a.sin()) / half;
                        assert!(inside(near), "{cam:?}: {near} is within the margin of the silhouette");
                    }
                }
            }
            let px_area = |t: &[[f32; 2]]| {
                let [a, b, c] = [t[0], t[1], t[2]].map(|p| glam::Vec2::from(p) * half);
                0.5 * (b - a).perp_dot(c - a)
            };
            let perimeter: f32 = (0..outline.len())
                .map(|k| ((outline[(k + 1) % outline.len()] - outline[k]) * half).length())
                .sum();
            let (grown, silhouette) = (fan.chunks(3).map(px_area).sum::<f32>(), covered * half.x * half.y);
            let most = silhouette + perimeter * OVER_MARGIN_PX + 4.0 * OVER_MARGIN_PX * OVER_MARGIN_PX;
            assert!(grown > silhouette && grown < most, "{cam:?}: {grown} px², the silhouette {silhouette}");
        }
        // A vertex behind the eye: no silhouette.
        let inside = OrbitCamera { distance: 0.5, ..OrbitCamera::default() };
        assert!(sphere_hull(inside.view_proj(1.0), &positions).is_none());
    }

    fn inside_triangle(p: glam::Vec2, t: &[[f32; 2]]) -> bool {
        let [a, b, c] = [t[0], t[1], t[2]].map(glam::Vec2::from);
        let (d0, d1, d2) = ((b - a).perp_dot(p - a), (c - b).perp_dot(p - b), (a - c).perp_dot(p - c));
        (d0 >= 0.0 && d1 >= 0.0 && d2 >= 0.0) || (d0 <= 0.0 && d1 <= 0.0 && d2 <= 0.0)
    }

    #[test]
    fn the_sky_ring_covers_the_view_but_what_the_sphere_covers() {
        let mut checked = 0;
        for (yaw, pitch, distance, centre, fov) in [
            (0.0, 0.0, 3.0, Vec3::ZERO, 45.0),
            (35.0, 20.0, 2.2, Vec3::ZERO, 45.0),
            (0.0, 0.0, 4.0, Vec3::new(1.4, 0.5, 0.0), 60.0),
            (120.0, -40.0, 1.6, Vec3::ZERO, 90.0),
            (10.0, 5.0, 6.0, Vec3::new(-2.5, 1.0, 0.5), 30.0),
        ] {
            let camera = OrbitCamera {
                yaw_deg: yaw,
                pitch_deg: pitch,
                distance,
                fov_y_deg: fov,
                ..Default::default()
            };
            let aspect = 16.0 / 9.0;
            let view_proj = camera.view_proj(aspect);
            let Some(tris) = sky_ring(view_proj, camera.eye(), centre, 1.0) else { continue };
            checked += 1;
            assert_eq!(tris.len(), RING_VERTICES);
            let eye = camera.eye();
            let unproject = view_proj.inverse();
            for i in 0..=64 {
                for j in 0..=64 {
                    let p = glam::Vec2::new(i as f32 / 32.0 - 1.0, j as f32 / 32.0 - 1.0);
                    let sky = tris.chunks(3).any(|t| inside_triangle(p, t));
                    if sky {
                        continue;
                    }
                    // Left out of the sky: the ray through p must meet the sphere.
                    let far = unproject * p.extend(1.0).extend(1.0);
                    let d = (far.truncate() / far.w - eye).normalize();
                    let q = eye - centre;
                    let (b, c) = (q.dot(d), q.length_squared() - 1.0);
                    assert!(
                        b < 0.0 && b * b - c > 0.0,
                        "camera {yaw} {pitch} {distance}: NDC {p} shows no sky"
                    );
                }
            }
        }
        assert!(checked >= 4, "only {checked} views made a ring");
        // The hole's size on screen: the default view of the unit sphere at 1280x720.
        let camera = OrbitCamera::default();
        let ring = sky_ring(camera.view_proj(16.0 / 9.0), camera.eye(), Vec3::ZERO, 0.99).unwrap();
        let (big, small) = (hole_span_px(&ring, (1280, 720)), hole_span_px(&ring, (128, 72)));
        assert!(big > 300.0 && (small - big / 10.0).abs() < 0.5, "{big} {small} px");
        // The eye inside, or the sphere behind it: no ring.
        let camera = OrbitCamera { distance: 0.5, ..Default::default() };
        assert!(sky_ring(camera.view_proj(1.0), camera.eye(), Vec3::ZERO, 1.0).is_none());
        let camera = OrbitCamera::default();
        let behind = camera.eye() + (camera.eye() - camera.target) * 2.0;
        assert!(sky_ring(camera.view_proj(1.0), camera.eye(), behind, 1.0).is_none());
    }

    #[test]
    fn culling_leaves_out_only_what_cannot_show() {
        let at = |shape, scale: f32| SceneObject {
            shape,
            transform: Transform { scale: Vec3::splat(scale), ..Transform::default() },
        };
        let near = 0.05;
        let sphere = at(Shape::Sphere, 1.0);
        assert_eq!(Cull::seen_from(&sphere, Vec3::new(0.0, 0.0, 3.0), near), Cull::Back);
        assert_eq!(Cull::seen_from(&sphere, Vec3::new(0.0, 0.2, 0.3), near), Cull::Front);
        // Between the mesh and the sphere it approximates, and where the near plane cuts in.
        assert_eq!(Cull::seen_from(&sphere, Vec3::new(0.0, 0.0, 1.005), near), Cull::Nothing);
        assert_eq!(Cull::seen_from(&sphere, Vec3::new(0.0, 0.0, 1.1), near), Cull::Nothing);
        assert_eq!(Cull::seen_from(&sphere, Vec3::new(0.0, 0.0, 0.9), near), Cull::Nothing);
        // Distances are the world's: a large sphere from far inside its own 1 %.
        assert_eq!(Cull::seen_from(&at(Shape::Sphere, 100.0), Vec3::new(0.0, 0.0, 98.0), near), Cull::Front);
        let cube = at(Shape::Cube, 1.0);
        assert_eq!(Cull::seen_from(&cube, Vec3::new(0.9, 3.0, 0.9), near), Cull::Back);
        assert_eq!(Cull::seen_from(&cube, Vec3::new(0.5, -0.5, 0.5), near), Cull::Front);
        let plane = at(Shape::Plane, 4.0);
        assert_eq!(Cull::seen_from(&plane, Vec3::new(9.0, 2.0, 0.0), near), Cull::Back);
        assert_eq!(Cull::seen_from(&plane, Vec3::new(0.0, -2.0, 0.0), near), Cull::Front);
        assert_eq!(Cull::seen_from(&at(Shape::Model, 1.0), Vec3::new(0.0, 0.0, 9.0), near), Cull::Nothing);
    }

    #[test]
    fn the_layer_map_puts_each_pixel_centre_on_its_layer_pixel() {
        let size = (1280, 720);
        let rect = [300, 100, 448, 512];
        let m = onto_rect(rect, size);
        for (px, py) in [(300.5f32, 100.5f32), (747.5, 611.5), (512.25, 400.75)] {
            let ndc = glam::Vec4::new(px / 1280.0 * 2.0 - 1.0, 1.0 - py / 720.0 * 2.0, 0.3, 1.0);
            // Any w: the map is applied in clip space.
            let c = m * (ndc * 2.5);
            let (lx, ly) = ((c.x / c.w + 1.0) * 0.5 * 448.0, (1.0 - c.y / c.w) * 0.5 * 512.0);
            assert!(
                (lx - (px - 300.0)).abs() < 1e-3 && (ly - (py - 100.0)).abs() < 1e-3,
                "{px},{py}: {lx},{ly}"
            );
            assert!((c.z / c.w - 0.3).abs() < 1e-6, "depth is kept");
        }
    }

    #[test]
    fn the_sphere_cover_is_tight_holds_every_point_and_knows_when_it_cannot() {
        let size = (640, 480);
        let aspect = 640.0 / 480.0;
        for (yaw, pitch, distance) in [(25.0, 18.0, 3.4), (-70.0, 60.0, 1.6), (140.0, -30.0, 9.0)] {
            let camera = OrbitCamera { yaw_deg: yaw, pitch_deg: pitch, distance, ..Default::default() };
            let (view, proj) = (camera.view(), camera.projection(aspect));
            // A sphere off the target, so that it is seen off the axis.
            let centre = Vec3::new(0.3, -0.2, 0.1);
            let Cover::Rect(r) = sphere_cover(view, proj, centre, 1.0, size) else {
                panic!("the sphere is on screen from {camera:?}")
            };
            let clip = proj * view;
            let (mut lo, mut hi) = (glam::Vec2::splat(f32::INFINITY), glam::Vec2::splat(f32::NEG_INFINITY));
            for i in 0..4000 {
                let (t, p) = (i as f32 * 0.0371, i as f32 * 0.611);
                let v = centre + Vec3::new(t.sin() * p.cos(), t.cos(), t.sin() * p.sin());
                let c = clip * v.extend(1.0);
                let q = glam::Vec2::new((c.x / c.w + 1.0) * 320.0, (1.0 - c.y / c.w) * 240.0);
                // What lies in the picture lies in the rectangle (which the picture clips).
                let q = q.clamp(glam::Vec2::ZERO, glam::Vec2::new(640.0, 480.0));
                assert!(
                    q.x >= r[0] as f32 && q.x <= r[2] as f32 && q.y >= r[1] as f32 && q.y <= r[3] as f32,
                    "{v} at {q} outside {r:?}"
                );
                (lo, hi) = (lo.min(q), hi.max(q));
            }
            // Tight: within 3 pixels of the points' own extent (the rectangle is grown by
            // one, and the points sample the sphere finely but not exactly to its rim).
            for (have, want) in
                [(r[0] as f32, lo.x), (r[1] as f32, lo.y), (r[2] as f32, hi.x), (r[3] as f32, hi.y)]
            {
                assert!((have - want).abs() <= 3.0, "{r:?} against the points' {lo} {hi}");
            }
            // Never looser than the box around it.
            let Cover::Rect(b) =
                screen_cover(clip * Mat4::from_translation(centre), (Vec3::NEG_ONE, Vec3::ONE), size)
            else {
                panic!("the box is on screen")
            };
            assert!((r[2] - r[0]) * (r[3] - r[1]) <= (b[2] - b[0]) * (b[3] - b[1]), "{r:?} against {b:?}");
        }
        let camera = OrbitCamera::default();
        let (view, proj) = (camera.view(), camera.projection(aspect));
        // The eye inside the sphere, the sphere straddling the eye's plane, and behind it.
        assert_eq!(sphere_cover(view, proj, camera.eye(), 0.5, size), Cover::Unbounded);
        let (forward, _) = camera.basis();
        let right = forward.cross(Vec3::Y).normalize();
        assert_eq!(sphere_cover(view, proj, camera.eye() + right * 1.5, 2.0, size), Cover::Unbounded);
        assert_eq!(sphere_cover(view, proj, camera.eye() - forward * 5.0, 1.0, size), Cover::Unbounded);
        // Far to the side, in front of the eye.
        assert_eq!(
            sphere_cover(view, proj, camera.eye() + forward * 5.0 + right * 60.0, 1.0, size),
            Cover::Offscreen
        );
    }

    #[test]
    fn the_cover_holds_the_unit_sphere_and_knows_when_it_cannot() {
        let camera = OrbitCamera::default();
        let size = (640, 480);
        let clip = camera.view_proj(640.0 / 480.0);
        let Cover::Rect(r) = screen_cover(clip, (Vec3::NEG_ONE, Vec3::ONE), size) else {
            panic!("the default sphere is on screen")
        };
        // Every point of the sphere projects inside the rectangle.
        for i in 0..200 {
            let (t, p) = (i as f32 * 0.37, i as f32 * 0.11);
            let v = Vec3::new(t.sin() * p.cos(), t.cos(), t.sin() * p.sin());
            let c = clip * v.extend(1.0);
            let (x, y) = ((c.x / c.w + 1.0) * 320.0, (1.0 - c.y / c.w) * 240.0);
            assert!(
                x > r[0] as f32 && x < r[2] as f32 && y > r[1] as f32 && y < r[3] as f32,
                "{v} at {x},{y}"
            );
        }
        assert!((r[2] - r[0]) < 640 && (r[3] - r[1]) < 480, "the default sphere leaves sky around it: {r:?}");
        // The eye inside the bounds, and an object behind the eye.
        let inside = Mat4::from_translation(camera.eye());
        assert_eq!(screen_cover(clip * inside, (Vec3::NEG_ONE, Vec3::ONE), size), Cover::Unbounded);
        let behind = Mat4::from_translation(camera.eye() * 3.0);
        assert_eq!(screen_cover(clip * behind, (Vec3::NEG_ONE, Vec3::ONE), size), Cover::Unbounded);
        // Far to the right of the view, in front of the eye.
        let yaw = camera.yaw_deg.to_radians();
        let aside = Mat4::from_translation(Vec3::new(yaw.cos(), 0.0, -yaw.sin()) * 50.0);
        assert_eq!(screen_cover(clip * aside, (Vec3::NEG_ONE, Vec3::ONE), size), Cover::Offscreen);
    }

    #[test]
    fn layers_are_rounded_and_kept_inside_the_picture() {
        assert_eq!(layer_rect([10, 20, 110, 90], (1280, 720)), [10, 20, 128, 128]);
        // Odd starts move down to even ones, still holding the rectangle.
        assert_eq!(layer_rect([11, 21, 139, 85], (1280, 720)), [10, 20, 192, 128]);
        assert_eq!(layer_rect([1250, 700, 1280, 720], (1280, 720)), [1216, 656, 64, 64]);
        // Against an odd far edge: one pixel longer, from an even start.
        assert_eq!(layer_rect([1230, 600, 1279, 719], (1279, 719)), [1214, 590, 65, 129]);
        assert_eq!(layer_rect([0, 0, 1280, 720], (1280, 720)), [0, 0, 1280, 720]);
        assert_eq!(layer_rect([5, 5, 6, 6], (40, 30)), [0, 0, 40, 30]);
        // Every rectangle lies in the picture, holds the pixels and starts even.
        for (i, size) in [(1279u32, 719u32), (320, 200), (65, 63)].into_iter().enumerate() {
            for k in 0..500u32 {
                let a = (k * 37 + i as u32 * 11) % size.0;
                let b = (k * 53 + 7) % size.1;
                let r = [a, b, (a + 1 + k * 13 % size.0).min(size.0), (b + 1 + k * 29 % size.1).min(size.1)];
                let [x, y, w, h] = layer_rect(r, size);
                assert!(x % 2 == 0 && y % 2 == 0, "{r:?} -> {x},{y}");
                assert!(x <= r[0] && y <= r[1] && x + w >= r[2] && y + h >= r[3], "{r:?} -> {x},{y},{w},{h}");
                assert!(x + w <= size.0 && y + h <= size.1, "{r:?} -> {x},{y},{w},{h} in {size:?}");
            }
        }
    }
}
